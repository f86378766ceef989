"""The exemplary's SO(3) and S³ Exp in C, for a batch (``exemplarykernel.c``, ``make native``).

The C loop does, point by point, the steps numpy does on the batch in ``so3.exp`` and
``s3.exp`` (θ and δ by Dekker and Knuth, ``_trig``'s reduction and kernels, the quotients and
I + AΦ + BΦ²): each + − × ÷ √ rounds alike, so the bits are the same
(``tests/exemplary/test_exemplary_native.py`` compares them). Points with θ ≥
``_trig.LARGE`` (or NaN) are left to numpy's path. Optional: without the module (from a wheel,
or with ``LIEVERIFY_NATIVE=0``) numpy's path runs.

Each loop is compiled for x86-64-v4 (AVX-512), x86-64-v3 (AVX2) and the compiler's default,
and runs at the highest ``levels()`` the CPU has, or lower where the environment asks for a
lower dispatch level (``verify.dispatch.level_of``: the dispatch passes of ``make test``). The
lanes differ; nothing is fused (``-ffp-contract=off``), so the bits do not.
"""

from __future__ import annotations

import os

import numpy as np

_module = None
_tried = False

_WIDTH = {"SO3": 9, "S3": 4}


def _load():
    global _module, _tried
    if not _tried:
        _tried = True
        try:
            from verify.exemplary.native import _exemplarykernel
        except ImportError:
            _exemplarykernel = None
        _module = _exemplarykernel
    return _module


def available() -> bool:
    """Is the C module built and not turned off (``LIEVERIFY_NATIVE=0``)?"""
    return os.environ.get("LIEVERIFY_NATIVE", "1") != "0" and _load() is not None


def levels() -> list[str]:
    """The instruction-set levels of the loops this CPU runs, best first ([] when not built)."""
    module = _load()
    return list(module.levels()) if module is not None else []


_LEVEL_OF = {"x86-64-v4": "x86-64-v4", "x86-64-v3": "x86-64-v3"}


def level() -> str:
    """The level ``exp`` runs at: the best this CPU runs, at most the environment's dispatch
    level ("default" below x86-64-v3 and off x86-64)."""
    from verify.dispatch import level_of

    here = levels()
    wanted = _LEVEL_OF.get(level_of(), "default")
    order = ["x86-64-v4", "x86-64-v3", "default"]
    return next(name for name in order[order.index(wanted):] if name in here)


def exp(group: str, phi: np.ndarray, at: str | None = None) -> tuple[np.ndarray, int] | None:
    """(out, left): ``group``'s Exp of the (n, 3) batch φ in its dtype, and how many points the
    kernel left unfilled (θ ≥ LARGE or NaN: the caller fills them), by the loops of level
    ``at`` (default ``level()``); None where the kernel does not apply (not built, turned off,
    or φ not a float64/float32 (n, 3) array)."""
    if phi.ndim != 2 or phi.shape[1] != 3 or phi.dtype not in (np.float64, np.float32):
        return None
    if not available():
        return None
    phi = np.ascontiguousarray(phi)
    out = np.empty((phi.shape[0], _WIDTH[group]), dtype=phi.dtype)
    return out, _module.exp(group, phi, out, at or _level())


_chosen: str | None = None


def _level() -> str:
    global _chosen
    if _chosen is None:
        _chosen = level()
    return _chosen
