"""``verify.exemplary._trig``: sin and cos of a double-double angle, against mpmath.

The reduction constants against π/2 from mpmath; sin(x + dx) and cos(x + dx) within 0.8 ulp
of the exact value (mpmath at 200 bits, no code of ``_trig``) on [0, 7), on [0, LARGE), near
multiples of π/2 (where x + dx may cancel to anything), near 0 and at π/4, the kernels'
edge; a reduction that rounds its tail before the cancellation (the obvious way to write it)
fails the same test; ``over`` keeps num/(x + dx) to ~eps².
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.exemplary import _trig

mpmath.mp.prec = 200
ULP_BOUND = 0.8


def _ulp_error(got: float, exact: mpmath.mpf) -> float:
    return float(abs(mpmath.mpf(got) - exact) / mpmath.mpf(np.spacing(abs(float(exact)))))


def _worst(x: np.ndarray, dx: np.ndarray, sin_cos=_trig.sin_cos) -> tuple[float, float]:
    s, c = sin_cos(x, dx)
    ws = wc = 0.0
    for xi, di, si, ci in zip(x.tolist(), dx.tolist(), s.tolist(), c.tolist()):
        a = mpmath.mpf(xi) + mpmath.mpf(di)
        ws = max(ws, _ulp_error(si, mpmath.sin(a)))
        wc = max(wc, _ulp_error(ci, mpmath.cos(a)))
    return ws, wc


def _tails(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """dx uniform in ±ulp(x)/2: θ's rounding error, as ``norm3_split`` gives it."""
    return rng.uniform(-0.5, 0.5, x.size) * np.spacing(x)


def _near_half_turns(rng: np.random.Generator, n: int) -> np.ndarray:
    k = rng.integers(1, 9, n)
    scale = rng.choice([1e-8, 1e-14, 1e-16], n)
    return np.abs(k * (np.pi / 2) + rng.normal(size=n) * scale)


def test_constants_are_half_pi_in_three_parts():
    half_pi = mpmath.pi / 2
    total = mpmath.mpf(_trig.P1) + mpmath.mpf(_trig.P2) + mpmath.mpf(_trig.P3)
    assert abs(total - half_pi) / half_pi < mpmath.mpf(2) ** -120
    for part in (_trig.P1, _trig.P2):                   # 33 bits: n·P exact for n < 2²⁰
        m, _ = math.frexp(part)
        assert (m * 2**33).is_integer(), part
    assert _trig.LARGE * _trig.TWO_OVER_PI < 2**20
    assert abs(mpmath.mpf(_trig.TWO_OVER_PI) - 2 / mpmath.pi) < mpmath.mpf(2) ** -53


@pytest.mark.parametrize("where", ["[0, 7)", "[0, LARGE)", "near k pi/2", "tiny", "pi/4"])
def test_sin_cos_within_an_ulp(where):
    rng = np.random.default_rng(7)
    n = 1500
    x = {
        "[0, 7)": lambda: rng.uniform(0, 7, n),
        "[0, LARGE)": lambda: rng.uniform(0, _trig.LARGE, n),
        "near k pi/2": lambda: _near_half_turns(rng, n),
        "tiny": lambda: 10 ** rng.uniform(-300, 0, n),
        "pi/4": lambda: rng.uniform(np.pi / 4 - 1e-3, np.pi / 4 + 1e-3, n),
    }[where]()
    ws, wc = _worst(x, _tails(x, rng))
    assert ws <= ULP_BOUND and wc <= ULP_BOUND, (where, ws, wc)


def test_exact_points():
    x = np.array([0.0, 5e-324, np.pi / 2, np.pi, 2 * np.pi, 3 * np.pi / 2, 1e6])
    ws, wc = _worst(x, np.zeros_like(x))
    assert ws <= ULP_BOUND and wc <= ULP_BOUND
    s, c = _trig.sin_cos(np.array([0.0]), np.array([0.0]))
    assert s[0] == 0.0 and c[0] == 1.0


@settings(max_examples=200, deadline=None)
@given(x=st.floats(0, _trig.LARGE, exclude_max=True), frac=st.floats(-0.5, 0.5))
def test_sin_cos_any_angle(x, frac):
    xs = np.array([x])
    ws, wc = _worst(xs, np.array([frac * float(np.spacing(x))]))
    assert ws <= ULP_BOUND and wc <= ULP_BOUND, (x, frac, ws, wc)


def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _naive_reduce(x, dx, w=None):
    """The reduction with its tail rounded as it is summed, before y₀ + y₁ cancels."""
    n = np.rint(x * _trig.TWO_OVER_PI)
    r1 = x - n * _trig.P1
    hi, lo = _two_sum(r1, -(n * _trig.P2))
    lo = (lo - n * _trig.P3) + dx
    y0, y1 = _two_sum(hi, lo)
    return n - 4 * np.floor(n * 0.25), y0, y1


def test_a_reduction_that_rounds_its_tail_fails(monkeypatch):
    rng = np.random.default_rng(7)
    x = _near_half_turns(rng, 1500)
    dx = _tails(x, rng)
    monkeypatch.setattr(_trig, "reduce", _naive_reduce)
    ws, wc = _worst(x, dx)
    assert max(ws, wc) > 10 * ULP_BOUND, (ws, wc)


@pytest.mark.parametrize("share", [0.0, 1e-9, 0.17])
def test_over_keeps_the_quotient(share):
    """(num + num_lo)/(x + dx) to ~eps², num_lo up to the share a kernel's tail takes."""
    rng = np.random.default_rng(3)
    x = rng.uniform(1e-3, 1e3, 400)
    dx = _tails(x, rng)
    num = rng.uniform(-1, 1, 400)
    num_lo = num * rng.uniform(-share, share, 400)
    hi, lo = _trig.over(num, num_lo, x, dx)
    for h, lo_, nu, nl, xi, di in zip(hi, lo, num, num_lo, x, dx):
        exact = ((mpmath.mpf(float(nu)) + mpmath.mpf(float(nl)))
                 / (mpmath.mpf(float(xi)) + mpmath.mpf(float(di))))
        got = mpmath.mpf(float(h)) + mpmath.mpf(float(lo_))
        assert abs(got - exact) <= abs(exact) * mpmath.mpf(2) ** -100


def test_small_angle_quotients_are_rounded_once():
    """sin(x + dx)/(x + dx) near 1 from the kernel's unrounded pair: within half an ulp and a
    little (the rounded sin would carry dx's share of its rounding: up to an ulp of 1)."""
    rng = np.random.default_rng(5)
    x = 10 ** rng.uniform(-12, -4, 2000)
    dx = _tails(x, rng)
    sin, sin_lo, _, _ = _trig.sin_cos_parts(x, dx)
    hi, lo = _trig.over(sin, sin_lo, x, dx)
    worst = max(_ulp_error(float(h + l_), mpmath.sin(a) / a) for h, l_, a in
                zip(hi, lo, (mpmath.mpf(float(xi)) + mpmath.mpf(float(di))
                             for xi, di in zip(x, dx))))
    assert worst <= 0.55, worst
    rounded, _ = _trig.over(sin + sin_lo, np.zeros_like(x), x, dx)
    rounded += _trig.over(sin + sin_lo, np.zeros_like(x), x, dx)[1]
    worse = max(_ulp_error(float(v), mpmath.sin(a) / a) for v, a in
                zip(rounded, (mpmath.mpf(float(xi)) + mpmath.mpf(float(di))
                              for xi, di in zip(x, dx))))
    assert worse > 0.9, worse
