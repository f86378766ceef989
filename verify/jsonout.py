"""Strict JSON for every document a machine reads (report record, vectors, gate outputs).

``json.dumps`` writes a non-finite float as the bare tokens ``NaN``, ``Infinity`` and
``-Infinity``, which are not JSON (RFC 8259): ``JSON.parse``, ``jq``, serde and most other
parsers reject them. Every writer of lieverify's machine-read output goes through ``dumps`` or
``write`` here: a non-finite number becomes ``null``, and each document carries a field saying
why (a status, a failure reason, a count: see the document's schema in ``verify/schemas/``).

``clean(obj)``         the value with every non-finite float (Python or numpy) replaced by None
                       and numpy scalars as Python numbers; everything else unchanged
``dumps(obj, **kw)``   ``json.dumps(clean(obj), allow_nan=False, **kw)``
``loads_strict(text)`` ``json.loads`` that refuses ``NaN``, ``Infinity`` and ``-Infinity``
``write(path, obj)``   ``dumps`` to a file, atomically (``verify.atomic``), newline-terminated
``schema(name)``       the JSON Schema ``verify/schemas/NAME.schema.json`` shipped in the package
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from verify import atomic

NONFINITE_TOKENS = ("NaN", "Infinity", "-Infinity")
SCHEMAS = Path(__file__).resolve().parent / "schemas"


def clean(obj):
    """``obj`` with non-finite floats (``float`` and numpy floating scalars) as None, recursively
    through dicts, lists and tuples (a tuple comes back as a list); numpy integer and bool
    scalars as Python ``int`` and ``bool``. Dict keys and every other value are left alone."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def dumps(obj, **kw) -> str:
    """Strict JSON text of ``obj`` (after ``clean``); ``kw`` as for ``json.dumps``."""
    return json.dumps(clean(obj), allow_nan=False, **kw)


def _refuse(token: str):
    raise ValueError(f"non-JSON constant {token!r} (strict JSON has no NaN or Infinity)")


def loads_strict(text: str | bytes):
    """``json.loads`` refusing ``NaN``, ``Infinity`` and ``-Infinity`` (ValueError, as
    ``json.JSONDecodeError`` is for any other malformed text)."""
    return json.loads(text, parse_constant=_refuse)


def write(path: str | os.PathLike, obj, **kw) -> Path:
    """``dumps(obj, **kw)`` and a newline, written to ``path`` atomically."""
    return atomic.write_text(path, dumps(obj, **kw) + "\n")


def schema(name: str) -> dict:
    """The shipped JSON Schema ``NAME.schema.json`` (``report``, ``vectors``, …)."""
    return loads_strict((SCHEMAS / f"{name}.schema.json").read_text(encoding="utf-8"))


__all__ = ["NONFINITE_TOKENS", "SCHEMAS", "clean", "dumps", "loads_strict", "schema", "write"]
