"""What makes a float result depend on the machine, and the dispatch levels a test can take.

The same library, at the same version and input, can return different last bits on two
machines: numpy picks its SIMD loops for sin, arccos, arctan2, … when it is imported (AVX-512,
AVX2 or the x86-64-v2 baseline of its wheels), glibc picks its libm variants (FMA or not) when
the program starts, and JIT compilers (XLA, numba) compile for the host's instruction set.

A **dispatch signature** says which of those a worker ran with: the host's instruction-set level,
numpy's version and the SIMD targets it enabled, the C library and the libm features it could
use. Two results are compared bit for bit only where their signatures (and the target's version)
are equal; elsewhere they are compared within a stated factor (``verify.reproduce``).

A **dispatch level** is what a machine of that level runs, as environment variables:
``NPY_DISABLE_CPU_FEATURES`` for numpy (both the 1.x and the 2.x feature names, which each
version ignores where it does not know them), ``GLIBC_TUNABLES`` for glibc's libm and
``OPENBLAS_CORETYPE`` for the OpenBLAS kernel numpy's matrix products run on. On an
x86-64 machine the levels are ``x86-64-v4`` (AVX-512), ``x86-64-v3`` (AVX2 and FMA) and
``x86-64-v2`` (the baseline); a machine can take its own level and every level below it. JIT
libraries still compile for the host, so a lower level is what numpy and libm of such a machine
run, not all of it; the signature keeps the host's level, so their results are compared within
the factor.
"""

from __future__ import annotations

import os
import platform
from functools import cache

LEVELS = ("x86-64-v2", "x86-64-v3", "x86-64-v4")
"""The x86-64 dispatch levels, lowest first."""

_AVX512 = ("X86_V4 AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL "
           "AVX512_ICL AVX512_SPR AVX512_FP16").split()
_AVX2 = "X86_V3 AVX2 FMA3 F16C AVX".split()

DISABLE = {
    "x86-64-v4": (),
    "x86-64-v3": tuple(_AVX512),
    "x86-64-v2": tuple(_AVX2 + _AVX512),
}
"""The numpy features each level disables (numpy 1.x and 2.x names)."""

GLIBC_OFF = {"x86-64-v4": (), "x86-64-v3": ("AVX512F",), "x86-64-v2": ("AVX2", "FMA", "AVX512F")}
"""The glibc hwcaps each level turns off (glibc ≥ 2.33 names)."""

OPENBLAS_CORE = {"x86-64-v4": None, "x86-64-v3": "Haswell", "x86-64-v2": "Nehalem"}
"""The OpenBLAS kernel each level runs (numpy's wheels pick it from the CPU: 3×3 matrix
products round differently with and without FMA); ``OPENBLAS_CORETYPE`` sets it."""

_FLAGS = {"x86-64-v3": ("avx2", "fma", "bmi2", "f16c", "movbe"),
          "x86-64-v4": ("avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl")}


def _cpu_flags() -> frozenset[str]:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


@cache
def host_level() -> str:
    """The host's instruction-set level: an x86-64 level, or the machine name elsewhere."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return platform.machine() or "unknown"
    flags = _cpu_flags()
    if not flags:
        return "x86-64"
    level = "x86-64-v2"
    for name in ("x86-64-v3", "x86-64-v4"):
        if all(f in flags for f in _FLAGS[name]):
            level = name
        else:
            break
    return level


def levels_here() -> list[str]:
    """The levels this machine can take, lowest first (none off x86-64)."""
    host = host_level()
    return list(LEVELS[: LEVELS.index(host) + 1]) if host in LEVELS else []


def lower_levels() -> list[str]:
    """The levels below the host's, highest first: what other machines run."""
    return list(reversed(levels_here()[:-1]))


def level_env(level: str, env: dict[str, str] | None = None) -> dict[str, str]:
    """``env`` (default ``os.environ``) set up to run what a machine of ``level`` runs."""
    if level not in LEVELS:
        raise ValueError(f"unknown dispatch level {level!r}; known: {', '.join(LEVELS)}")
    out = dict(os.environ if env is None else env)
    for key in ("NPY_DISABLE_CPU_FEATURES", "GLIBC_TUNABLES", "OPENBLAS_CORETYPE"):
        out.pop(key, None)
    if OPENBLAS_CORE[level]:
        out["OPENBLAS_CORETYPE"] = OPENBLAS_CORE[level]
    if DISABLE[level]:
        out["NPY_DISABLE_CPU_FEATURES"] = " ".join(DISABLE[level])
    if GLIBC_OFF[level]:
        out["GLIBC_TUNABLES"] = "glibc.cpu.hwcaps=" + ",".join(f"-{h}" for h in GLIBC_OFF[level])
    return out


def level_of(env: dict[str, str] | None = None) -> str:
    """The dispatch level an environment asks for: the host's, or the lower one its
    ``NPY_DISABLE_CPU_FEATURES`` names (as ``level_env`` writes it)."""
    env = os.environ if env is None else env
    off = set((env.get("NPY_DISABLE_CPU_FEATURES") or "").replace(",", " ").split())
    host = host_level()
    if host not in LEVELS:
        return host
    if off & {"X86_V3", "AVX2"}:
        return "x86-64-v2"
    if off & {"X86_V4", "AVX512F", "AVX512_SKX"} and host == "x86-64-v4":
        return "x86-64-v3"
    return host


def libm(env: dict[str, str] | None = None) -> str:
    """The C library and the libm variants it can pick (``glibc 2.36 AVX2 FMA``): glibc's
    ``sin``, ``exp``, ``atan2``, … have FMA and AVX2 variants chosen at start-up, which
    ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,…`` turns off."""
    env = os.environ if env is None else env
    lib, version = platform.libc_ver()
    if not lib:
        return platform.system() or "unknown"
    flags = _cpu_flags()
    usable = [name for name, flag in (("AVX2", "avx2"), ("FMA", "fma"), ("AVX512F", "avx512f"))
              if flag in flags]
    tunables = env.get("GLIBC_TUNABLES") or ""
    for part in tunables.split(":"):
        key, _, value = part.partition("=")
        if key == "glibc.cpu.hwcaps":
            off = {v[1:] for v in value.split(",") if v.startswith("-")}
            usable = [u for u in usable if u not in off]
    return " ".join([f"{lib} {version}", *usable])


def signature(worker: dict, env: dict[str, str] | None = None) -> dict:
    """The dispatch signature of a worker: its handshake's ``worker`` dict (a Python worker
    names its numpy and the SIMD targets numpy enabled) and the environment it was started
    with (libm's variants)."""
    env = os.environ if env is None else env
    sig = {"host": host_level(), "level": level_of(env), "libm": libm(env)}
    if env.get("OPENBLAS_CORETYPE"):
        sig["openblas"] = env["OPENBLAS_CORETYPE"]
    if worker.get("numpy") is not None:
        sig["numpy"] = str(worker["numpy"])
        if worker.get("numpy_dispatch") is not None:
            sig["numpy_dispatch"] = sorted(worker["numpy_dispatch"])
    return sig


def same(a: dict | None, b: dict | None) -> bool:
    """Whether two signatures make the same float results (unknown never does)."""
    return bool(a) and bool(b) and a == b


def describe(sig: dict | None) -> str:
    """One line: ``x86-64-v3 (host x86-64-v4), numpy 2.4.6 [X86_V3], glibc 2.36 AVX2 FMA``."""
    if not sig:
        return "unknown dispatch"
    host = sig.get("host")
    level = sig.get("level", host)
    parts = [level + (f" (host {host})" if host != level else "")]
    if "numpy" in sig:
        parts.append(f"numpy {sig['numpy']} [{' '.join(sig.get('numpy_dispatch', [])) or '-'}]")
    parts.append(str(sig.get("libm")))
    return ", ".join(parts)


def main(argv: list[str] | None = None) -> int:
    """``python -m verify.dispatch [--lower | --env LEVEL | --run LEVEL -- COMMAND…]``: the
    levels this machine can take (with ``--lower``, those below the host's, highest first),
    one level's environment as shell assignments, or a command run under a level."""
    import shlex
    import sys

    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["--env"] and len(args) == 2:
        env = level_env(args[1], {})
        print(" ".join(f"{k}={shlex.quote(v)}" for k, v in sorted(env.items())))
        return 0
    if args[:1] == ["--run"] and len(args) >= 4 and args[2] == "--":
        os.execvpe(args[3], args[3:], level_env(args[1]))
    if args == ["--lower"]:
        print(" ".join(lower_levels()))
        return 0
    if not args:
        print(" ".join(levels_here()))
        return 0
    print("usage: python -m verify.dispatch [--lower | --env LEVEL | --run LEVEL -- COMMAND...]",
          file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
