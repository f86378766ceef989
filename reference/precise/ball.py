"""Arb balls ↔ floats: exact input, double-double output, certified rounding.

A float is a dyadic rational, so ``arb(x)`` holds it exactly. An output ball [m ± r] is handed
over as ``hi + lo`` (``hi`` the float64 nearest m, ``lo`` the float64 nearest m − hi) with a
radius that bounds |exact − (hi + lo)|: the ball radius, the rounding of m − hi, and the
rounding of lo (≤ spacing(lo)/2), all rounded upwards.

A component is *certified* for a target dtype when every point of its ball rounds to the same
value of that dtype (``decided``, else ``round_exactly``) **and** its relative radius is at
most ``rel_bound`` (``tight``, else ``relatively_tight``; a ball known to be 0 within
2^``NEGLIGIBLE_ZERO_EXP``: ``negligible_zero``), so that both the rounded value and hi + lo
carry what the record says they do.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np
from flint import arb, ctx

_UP = 1.0 + 2.0**-50  # covers the relative rounding error of one or two float operations
DTYPES = {"float64": np.float64, "float32": np.float32}


@contextmanager
def working_precision(bits: int) -> Iterator[None]:
    """Arb's precision is global; set it for a block and restore it afterwards."""
    saved = ctx.prec
    ctx.prec = bits
    try:
        yield
    finally:
        ctx.prec = saved


def exact(x: float) -> arb:
    """The float ``x`` as an exact ball (every finite float is a dyadic rational)."""
    return arb(float(x))


def split(ball: arb) -> tuple[float, float, float]:
    """(hi, lo, rad) of one ball: hi = fl(m), lo = fl(m − hi), rad ≥ |ball − hi − lo|."""
    if not ball.is_finite():
        return float("nan"), 0.0, float("inf")
    hi = float(ball)
    rest = ball - hi  # ball arithmetic: its radius covers the input radius and any rounding
    lo = float(rest)
    rad = rest.rad()
    r = float(rad)  # exact (a radius has a 30-bit mantissa) unless out of the float range
    if r == 0.0 and not rad.is_zero():
        r = 5e-324  # a radius below the float range is still not an exact ball
    return hi, lo, r


def split_all(balls: Sequence[arb]) -> tuple[list[float], list[float], list[float]]:
    """``split`` of each ball (inlined: this loop runs for every output entry of every point).

    A ball that is not finite has a non-finite midpoint or an infinite radius, so the float
    results show it (hi not finite, or an infinite radius): only then is ``is_finite`` asked,
    and the ball takes ``split``'s own path."""
    his: list[float] = []
    los: list[float] = []
    rads: list[float] = []
    inf = math.inf
    for b in balls:
        hi = float(b)
        rest = b - hi
        rad = rest.rad()
        r = float(rad)
        if not (r < inf and hi - hi == 0):  # r is inf or nan, or hi is inf or nan
            hi, lo, r = split(b)
            his.append(hi)
            los.append(lo)
            rads.append(r)
            continue
        if r == 0.0 and not rad.is_zero():
            r = 5e-324
        his.append(hi)
        los.append(float(rest))
        rads.append(r)
    return his, los, rads


def total_radius(lo: np.ndarray, rad: np.ndarray) -> np.ndarray:
    """Upper bound of |exact − (hi + lo)|: ball radius plus the rounding of lo (≤ half its
    spacing; a whole spacing so that a subnormal lo is covered too), rounded up."""
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        return np.nextafter((rad + np.spacing(np.abs(lo))) * _UP, np.inf)


def round_to(hi: np.ndarray, lo: np.ndarray, dtype: str) -> np.ndarray:
    """hi + lo correctly rounded to ``dtype`` (ties to even), without double rounding."""
    if dtype == "float64":
        return hi.copy()
    f = hi.astype(np.float32)
    fd = f.astype(np.float64)
    down = np.nextafter(f, np.float32(-np.inf)).astype(np.float64)
    up = np.nextafter(f, np.float32(np.inf)).astype(np.float64)
    with np.errstate(invalid="ignore"):
        # hi exactly halfway between two float32: lo decides (rounding hi alone would tie)
        go_down = (hi == (fd + down) / 2) & (lo < 0)
        go_up = (hi == (fd + up) / 2) & (lo > 0)
    f = np.where(go_down, np.nextafter(f, np.float32(-np.inf)), f)
    f = np.where(go_up, np.nextafter(f, np.float32(np.inf)), f)
    return f


def decided(
    hi: np.ndarray,
    lo: np.ndarray,
    radius: np.ndarray,
    rounded: np.ndarray,
) -> np.ndarray:
    """Per component: does every point of hi + lo ± radius round to ``rounded`` (of its dtype)?

    Conservative: a value within ~2⁻¹⁰⁶ of a rounding boundary, an exact tie or a radius below
    the float range is left undecided here and is decided, or not, by ``round_exactly`` on the
    ball itself."""
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        fd = rounded.astype(np.float64)
        ftype = rounded.dtype.type
        inf = ftype(np.inf)
        up_gap = (np.nextafter(rounded, inf).astype(np.float64) - fd) * 0.5
        down_gap = (fd - np.nextafter(rounded, -inf).astype(np.float64)) * 0.5
        d = hi - fd  # exact: hi and fd are within half an ulp of the target dtype
        slack = (np.abs(d) + np.abs(lo) + radius) * 2.0**-50
        inside = (d + lo + radius + slack < up_gap) & (d + lo - radius - slack > -down_gap)
        # near zero the half gap underflows; compare in units of the smallest subnormal
        tiny = np.abs(fd) < 2.0**-1000
        scale = 1074 if rounded.dtype == np.float64 else 149
        tiny_ok = np.ldexp((np.abs(hi) + np.abs(lo) + radius) * _UP, scale) < 0.5
        inside = np.where(tiny & (fd == 0), tiny_ok, inside)
        return inside & np.isfinite(hi) & np.isfinite(radius)


def tight(hi: np.ndarray, ball_radius: np.ndarray, rel_bound: float) -> np.ndarray:
    """Per component: is the ball's relative radius at most ``rel_bound``, so that hi + lo is
    within rel_bound (plus the double-double's own 2⁻¹⁰⁶) of the exact value?

    Reads the ball's radius, not the double-double's: lo's own rounding (a subnormal lo carries
    nothing) is part of the total radius but says nothing about how well the value is known.
    Conservative: a ball that contains 0 is left to ``negligible_zero``, one with a radius below
    the float range to ``relatively_tight``."""
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        magnitude = np.abs(hi) * (1 - 2.0**-50)
        ok = (ball_radius <= rel_bound * magnitude) | (ball_radius == 0)
        return ok & np.isfinite(hi) & np.isfinite(ball_radius)


NEGLIGIBLE_ZERO_EXP = -1100
"""A ball that contains 0 with a radius below 2^NEGLIGIBLE_ZERO_EXP (far below the smallest
subnormal, so every dtype rounds it to zero) is certified to decimal digits as "0": it is known
to be 0 to within its radius. Such balls are exact zeros whose ball is not exact (the polar
factor's error bound lies on every entry, so e.g. (Q − Qᵀ)^∨ of a block with an exact symmetry
is [0 ± 2⁻ᵖʳᵉᶜ]), which no precision can make relatively tight; 1100 bits reach the bound."""


def digits_ok(hi: np.ndarray, ball_radius: np.ndarray, decimal_digits: int) -> np.ndarray:
    """Is the ball tight enough for ``decimal_digits`` significant digits? (The double-double
    carries only ~106 bits, so this reads the ball's own radius.) A zero ball whose radius is
    below the float range is left to ``negligible_zero`` on the ball itself."""
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        magnitude = np.abs(hi) * (1 - 2.0**-50)
        tight = ball_radius <= 0.5 * 10.0**-decimal_digits * magnitude
        return (tight | (ball_radius == 0)) & np.isfinite(hi)


def negligible_zero(b: arb) -> bool:
    """Does the ball contain 0 with a radius below 2^``NEGLIGIBLE_ZERO_EXP``?"""
    return bool(b.is_finite() and b.contains(0) and b.rad() < arb(2) ** NEGLIGIBLE_ZERO_EXP)


def decimal(ball: arb, digits: int) -> str:
    """The ball's midpoint to ``digits`` significant decimal digits; "0" for a ball that
    contains 0 (certified only when ``negligible_zero``: the value is 0 to within its
    radius)."""
    if ball.contains(0):
        return "0"
    return ball.mid().str(digits, radius=False, more=True)


def _neighbours(c: float, dtype: str) -> tuple[float, float]:
    if dtype == "float64":
        return math.nextafter(c, -math.inf), math.nextafter(c, math.inf)
    f = np.float32(c)
    return (float(np.nextafter(f, np.float32(-np.inf))),
            float(np.nextafter(f, np.float32(np.inf))))


def _is_even(c: float, dtype: str) -> bool:
    bits = np.array([c], dtype=DTYPES[dtype]).view(np.uint64 if dtype == "float64" else np.uint32)
    return int(bits[0]) % 2 == 0


def round_exactly(b: arb, dtype: str) -> float | None:
    """The value of ``dtype`` that every point of the ball rounds to (ties to even), found by
    comparing the ball with the exact rounding boundaries; None if the ball straddles one.

    This decides the points the double-double cannot: a value within ~2⁻¹⁰⁶ of a boundary.
    """
    if not b.is_finite():
        return None
    c = float(b)  # nearest float64 of the midpoint
    if dtype == "float32":
        c = float(np.float32(c))
    for _ in range(3):
        if not math.isfinite(c):
            return None
        down, up = _neighbours(c, dtype)
        lower = (arb(c) + arb(down)) / 2  # exact: a half-sum of two floats is dyadic
        upper = (arb(c) + arb(up)) / 2
        if b > lower and b < upper:
            return c
        if b.is_exact() and (b == lower or b == upper):
            other = down if b == lower else up
            return c if _is_even(c, dtype) else other
        if b < lower:
            c = down
        elif b > upper:
            c = up
        else:
            return None
    return None


def relatively_tight(b: arb, bound: float) -> bool:
    """rad(b) ≤ bound · |b| for every point of b, decided in Arb (radii below the float range
    included); an exact ball is tight."""
    if b.is_exact():
        return True
    if bound <= 0 or not b.is_finite():
        return False
    return bool(b.rad() <= arb(bound) * abs(b).abs_lower())
