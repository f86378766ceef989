"""Correct rounding of mpmath numbers to binary floats, double-doubles and ulps.

Everything here is exact integer arithmetic on the mantissa and exponent of an ``mpf``: no
intermediate float, so float32 results are not double-rounded through float64, and subnormal
results are rounded at their fixed quantum as IEEE 754 prescribes (round half to even). The
value is never passed through ``mpmath.mpf(x)`` or arithmetic, which would round it to the
caller's working precision first (a second rounding that breaks ties the wrong way).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mpmath
import numpy as np
from mpmath import libmp


@dataclass(frozen=True)
class FloatFormat:
    """An IEEE 754 binary format: ``precision`` bits of significand (with the hidden bit),
    normal numbers down to 2**``emin``, finite numbers below 2**(``emax`` + 1)."""

    name: str
    precision: int
    emin: int
    emax: int
    numpy_type: type

    @property
    def quantum_min(self) -> int:
        """Exponent of the smallest subnormal, the fixed spacing of the subnormal range."""
        return self.emin - self.precision + 1

    @property
    def eps(self) -> float:
        return math.ldexp(1.0, 1 - self.precision)


FORMATS: dict[str, FloatFormat] = {
    "float64": FloatFormat("float64", 53, -1022, 1023, np.float64),
    "float32": FloatFormat("float32", 24, -126, 127, np.float32),
}


def float_format(dtype: str) -> FloatFormat:
    try:
        return FORMATS[str(np.dtype(dtype))]
    except (KeyError, TypeError):
        raise ValueError(
            f"unsupported dtype {dtype!r}; supported: {', '.join(FORMATS)}"
        ) from None


def _round_half_even(man: int, shift: int) -> int:
    """man / 2**shift rounded to the nearest integer, ties to even (man ≥ 0, shift > 0)."""
    q = man >> shift
    rem = man - (q << shift)
    half = 1 << (shift - 1)
    if rem > half or (rem == half and q & 1):
        q += 1
    return q


def _raw(x) -> tuple:
    """The exact (sign, mantissa, exponent, bitcount) of an mpf, int or float."""
    if isinstance(x, mpmath.mpf):
        return x._mpf_
    with mpmath.workprec(max(64, int(x).bit_length() if isinstance(x, int) else 0)):
        return mpmath.mpf(x)._mpf_  # a float or an int fits exactly


def round_to(x, fmt: FloatFormat = FORMATS["float64"]) -> float:
    """``x`` correctly rounded (to nearest, ties to even) to ``fmt``, as a Python float."""
    raw = _raw(x)
    sign, man, exp, bc = raw
    if man == 0:
        if raw == libmp.fnan:
            return math.nan
        if raw in (libmp.finf, libmp.fninf):
            return -math.inf if raw == libmp.fninf else math.inf
        return 0.0
    top = exp + bc - 1  # x = ±1.xxx · 2**top
    quantum = max(top - fmt.precision + 1, fmt.quantum_min)
    n = man << (exp - quantum) if exp >= quantum else _round_half_even(man, quantum - exp)
    if n == 0:
        return -0.0 if sign else 0.0
    if n.bit_length() + quantum > fmt.emax + 1:
        return -math.inf if sign else math.inf
    value = math.ldexp(float(n), quantum)  # n < 2**53 bits, so exact; float32 values too
    return -value if sign else value


def round_up_abs(x) -> float:
    """The smallest float64 ≥ |x| (for a radius that must not shrink)."""
    a = mpmath.mp.make_mpf((0,) + _raw(x)[1:])  # |x| from its exact parts, no rounding
    r = round_to(a)
    if mpmath.mpf(r) < a:  # mpf comparisons are exact
        r = math.nextafter(r, math.inf)
    return r


def double_double(x: mpmath.mpf) -> tuple[float, float]:
    """(hi, lo) with hi = round(x), lo = round(x − hi): x to about 106 bits."""
    hi = round_to(x)
    if not math.isfinite(hi):
        return hi, 0.0
    lo = round_to(mpmath.fsub(x, hi, exact=True))
    return hi, lo


def rounds_to_one_value(x: mpmath.mpf, radius: mpmath.mpf, fmt: FloatFormat) -> bool:
    """Whether every number in [x − radius, x + radius] rounds to the same value of ``fmt``."""
    low = round_to(mpmath.fsub(x, radius, exact=True), fmt)
    high = round_to(mpmath.fadd(x, radius, exact=True), fmt)
    # ±0 are one value for this purpose; the sign of a zero result is not a rounding question
    return low == high or (low == 0.0 and high == 0.0)
