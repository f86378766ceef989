"""Correct rounding of mpmath values to float64/float32, checked against exact rationals."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from reference.precise.mp.rounding import (
    FORMATS,
    double_double,
    round_to,
    round_up_abs,
    rounds_to_one_value,
)

F64, F32 = FORMATS["float64"], FORMATS["float32"]


def _mpf(man: int, exp: int) -> mpmath.mpf:
    with mpmath.workprec(max(man.bit_length(), 1) + 10):
        return mpmath.ldexp(mpmath.mpf(man), exp)


def _nearest_f32(x: Fraction) -> float:
    """The float32 nearest to x, ties to even, by exact comparison with both neighbours."""
    guess = np.float32(float(x))
    best = None
    for c in (np.nextafter(guess, np.float32(-np.inf)), guess,
              np.nextafter(guess, np.float32(np.inf))):
        if not np.isfinite(c):
            continue
        d = abs(Fraction(float(c)) - x)
        even = (np.frombuffer(np.float32(c).tobytes(), np.uint32)[0] & 1) == 0
        key = (d, not even)
        if best is None or key < best[0]:
            best = (key, float(c))
    return best[1]


@given(st.integers(1, 2**120), st.integers(-1200, 900), st.booleans())
def test_float64_rounding_is_correct(man, exp, negative):
    x = _mpf(-man if negative else man, exp)
    exact = Fraction(-man if negative else man) * Fraction(2) ** exp
    try:
        expected = float(exact)  # Python rounds a Fraction correctly (half to even)
    except OverflowError:
        expected = math.copysign(math.inf, exact)
    assert round_to(x, F64) == expected


@given(st.integers(1, 2**80), st.integers(-230, 60))
def test_float32_rounding_is_correct_without_double_rounding(man, exp):
    x = _mpf(man, exp)
    exact = Fraction(man) * Fraction(2) ** exp
    if exact > Fraction(float(np.finfo(np.float32).max)) * (1 + Fraction(1, 2**24)):
        assert round_to(x, F32) == math.inf
        return
    assert round_to(x, F32) == _nearest_f32(exact)


def test_ties_go_to_even_and_double_rounding_is_avoided():
    one = mpmath.mpf(1)
    with mpmath.workprec(200):
        assert round_to(one + mpmath.ldexp(one, -53), F64) == 1.0  # tie: to even
        assert round_to(one + 3 * mpmath.ldexp(one, -53), F64) == 1 + 2**-51
        # 1 + 2⁻²⁴ + 2⁻⁶⁰ rounds up in float32, but via float64 it would tie and go down
        x = one + mpmath.ldexp(one, -24) + mpmath.ldexp(one, -60)
        assert round_to(x, F32) == float(np.float32(1) + np.float32(2**-23))
        assert float(np.float32(float(x))) == 1.0
        # subnormals round at the fixed quantum 2⁻¹⁰⁷⁴
        assert round_to(mpmath.ldexp(mpmath.mpf(3), -1076), F64) == 5e-324
        assert round_to(mpmath.ldexp(one, -1075), F64) == 0.0


def test_double_double_and_radius():
    with mpmath.workdps(50):
        x = mpmath.pi
        hi, lo = double_double(x)
        assert hi == math.pi
        assert abs(mpmath.mpf(hi) + lo - x) < mpmath.mpf(2) ** -104
        assert abs(lo) <= math.ulp(hi) / 2
        r = round_up_abs(mpmath.mpf(1) / 3)
        assert mpmath.mpf(r) >= mpmath.mpf(1) / 3 and r == math.nextafter(1 / 3, 1)
        assert rounds_to_one_value(x, mpmath.mpf(10) ** -30, F64)
        half = mpmath.mpf(1) + mpmath.ldexp(mpmath.mpf(1), -53)  # the midpoint above 1
        assert not rounds_to_one_value(half, mpmath.mpf(10) ** -30, F64)
