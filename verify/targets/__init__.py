"""Targets: the float implementations under test (see ``verify.targets.base``).

A target is named by a built-in name (``BUILTIN_TARGETS``), ``package.module:object`` or
``path/to/file.py:object``; ``resolve_target`` turns the name into a ``Target``. Targets run in
worker processes (``verify.worker``).
"""

from __future__ import annotations

from verify.targets.base import (
    DTYPES,
    OpSignature,
    Target,
    TargetError,
    TargetInfo,
    TargetInputError,
    check_output,
    signature,
)
from verify.targets.resolve import TargetSpecError, resolve_target
from verify.targets.specimens import BUILTIN_TARGETS

__all__ = [
    "BUILTIN_TARGETS",
    "DTYPES",
    "OpSignature",
    "Target",
    "TargetError",
    "TargetInfo",
    "TargetInputError",
    "TargetSpecError",
    "check_output",
    "resolve_target",
    "signature",
]
