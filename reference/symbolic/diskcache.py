"""A small on-disk cache of derived results: JSON entries with a checksum, written atomically.

Root: ``$LIEVERIFY_CACHE_DIR`` (default ``~/.cache/lieverify``). An entry is
``{"format", "key", "sha256", "payload"}``; the key carries the derivation version and the sympy
version, and an entry that does not parse, has another key or fails its checksum is treated as
missing (and later overwritten), never used.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import sympy as sp

from reference import atomic

FORMAT = "lieverify-derived"


def root() -> Path:
    return Path(os.environ.get("LIEVERIFY_CACHE_DIR") or Path.home() / ".cache" / "lieverify")


def full_key(name: str, version: int) -> str:
    return f"{name}|v{version}|sympy-{sp.__version__}"


def _path(name: str, base: Path | None) -> Path:
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return (base or root()) / "symbolic" / f"{safe}.json"


def _digest(key: str, payload: Any) -> str:
    text = json.dumps([key, payload], sort_keys=True, ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()


def load(name: str, version: int, base: Path | None = None) -> Any | None:
    """The cached payload, or None if absent, stale or corrupt."""
    key = full_key(name, version)
    try:
        entry = json.loads(_path(name, base).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(entry, dict) or entry.get("format") != FORMAT or entry.get("key") != key:
        return None
    payload = entry.get("payload")
    if entry.get("sha256") != _digest(key, payload):
        return None
    return payload


def store(name: str, version: int, payload: Any, base: Path | None = None) -> Path:
    key = full_key(name, version)
    path = _path(name, base)
    entry = {"format": FORMAT, "key": key, "sha256": _digest(key, payload), "payload": payload}
    text = json.dumps(entry, sort_keys=True, ensure_ascii=True, indent=1)
    atomic.write_text(path, text)
    return path


def expr_to_json(expr: sp.Expr) -> str:
    return sp.srepr(expr)


def expr_from_json(text: str) -> sp.Expr:
    return sp.sympify(text)
