"""Regimes as named data: bands of θ, of the translation scale and of Sim(3)'s λ.

Every report and gate threshold is per regime. A regime is a band (``contains``) and a way to
draw points in it (``draw``); labels are always assigned by ``classify`` from the value the input
actually has after rounding to the dtype, never from what the sampler aimed at.

Angle bands (θ = ‖φ‖, or |θ| for SO(2)/SE(2); ``ν`` is the smallest normal of the dtype):

``zero``        θ = 0 exactly
``subnormal``   0 < θ < ν
``tiny``        ν ≤ θ ≤ 1e-8 (dense from 1e-12 up, sparse below)
``small``       1e-8 < θ ≤ 1e-2
``medium``      1e-2 < θ, |θ − π| > 1e-2 and θ < π (log-spaced in θ and in π − θ)
``near_pi``     |θ − π| ≤ 1e-2, both sides, down to the float ordinals around π
``beyond_pi``   θ > π + 1e-2 away from 2π (drawn up to 4π)
``near_2pi``    |θ − 2π| ≤ 1e-2, both sides, down to the float ordinals around 2π
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

PI = math.pi
TWO_PI = 2 * math.pi
BAND = 1e-2
"""Half-width of the near-π and near-2π bands."""
TINY = 1e-8
DENSE_FROM = 1e-12
"""θ is sampled at the full density from here up; below it (down to ν) sparsely."""
SMALL = 1e-2

TRANSLATION_RANGE = (1e-6, 1e6)
LAMBDA_TINY = 1e-8
LAMBDA_TINY_FROM = 1e-20
LAMBDA_MODERATE = 2.0
LAMBDA_LARGE = 20.0
LOCK_BAND = 1e-2
LOCK_FROM = 1e-16

Draw = Callable[[np.random.Generator, int, np.dtype], "AngleDraw"]


@dataclass(frozen=True)
class AngleDraw:
    """θ values (float64 holding values of the dtype) and whether each sits on a coordinate axis.

    Points drawn by float ordinal (π ± k ulps) are put on a coordinate axis so that ‖φ‖ is
    exactly the ordinal; a general axis would move the norm by about an ulp.
    """

    theta: np.ndarray
    on_axis: np.ndarray


@dataclass(frozen=True)
class Regime:
    name: str
    axis: str  # "angle", "translation" or "lambda"
    description: str
    weight: int
    """Points of this regime in the default sample (the default count is the sum of weights)."""
    contains: Callable[[np.ndarray, np.dtype], np.ndarray]
    draw: Callable[..., object] | None = None

    def __str__(self) -> str:
        return self.name


# ---- float helpers -------------------------------------------------------------------------

def _finfo(dtype) -> np.finfo:
    return np.finfo(np.dtype(dtype))


def round_to(values: np.ndarray, dtype) -> np.ndarray:
    """Values rounded to ``dtype`` (round to nearest), returned as float64."""
    return np.asarray(values, dtype=np.float64).astype(np.dtype(dtype)).astype(np.float64)


def ordinals(center: float, count: int, dtype) -> np.ndarray:
    """``center`` rounded to the dtype, then its neighbours by ordinal: 0, +1, −1, +2, −2, …

    Walking the float line by ordinal reaches the values a few ulps from π that a uniform draw
    essentially never hits.
    """
    dt = np.dtype(dtype)
    if count <= 0:
        return np.empty(0)
    x0 = dt.type(center)
    out = [x0]
    up = down = x0
    while len(out) < count:
        up = np.nextafter(up, dt.type(np.inf))
        out.append(up)
        if len(out) < count:
            down = np.nextafter(down, dt.type(0))
            out.append(down)
    return np.array(out, dtype=dt).astype(np.float64)


def stratified_log(rng: np.random.Generator, count: int, lo: float, hi: float) -> np.ndarray:
    """``count`` points log-uniform on [lo, hi), one in each of ``count`` equal log-strata.

    Stratification guarantees the density (points per decade) that plain log-uniform draws
    only reach on average.
    """
    if count <= 0:
        return np.empty(0)
    u = (np.arange(count) + rng.random(count)) / count
    return np.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))


def stratified_uniform(rng: np.random.Generator, count: int, lo: float, hi: float) -> np.ndarray:
    if count <= 0:
        return np.empty(0)
    u = (np.arange(count) + rng.random(count)) / count
    return lo + u * (hi - lo)


def _split(count: int, fractions: tuple[float, ...]) -> list[int]:
    """Split ``count`` by ``fractions`` (largest remainder); every part gets a point if it can."""
    raw = [count * f for f in fractions]
    parts = [int(math.floor(r)) for r in raw]
    order = sorted(range(len(raw)), key=lambda i: raw[i] - parts[i], reverse=True)
    for i in order[: count - sum(parts)]:
        parts[i] += 1
    for i, p in enumerate(parts):  # a non-empty stratum is worth more than an extra point
        if p == 0 and count >= len(parts):
            j = max(range(len(parts)), key=lambda k: parts[k])
            parts[j] -= 1
            parts[i] = 1
    return parts


def _off_axis(count: int) -> np.ndarray:
    return np.zeros(count, dtype=bool)


# ---- angle regimes -------------------------------------------------------------------------

def _draw_zero(rng, count, dtype) -> AngleDraw:
    return AngleDraw(np.zeros(count), _off_axis(count))


def _draw_subnormal(rng, count, dtype) -> AngleDraw:
    fi = _finfo(dtype)
    # well inside the band: above the very last subnormals so that a general axis keeps
    # every component representable, below ν so that the norm stays subnormal
    lo, hi = float(fi.smallest_subnormal) * 2.0**8, float(fi.smallest_normal) / 2
    return AngleDraw(round_to(stratified_log(rng, count, lo, hi), dtype), _off_axis(count))


def _draw_tiny(rng, count, dtype) -> AngleDraw:
    dense, sparse = _split(count, (0.92, 0.08))
    nu = float(_finfo(dtype).smallest_normal)
    theta = np.concatenate([
        stratified_log(rng, dense, DENSE_FROM, TINY),
        stratified_log(rng, sparse, nu * 4, DENSE_FROM),
    ])
    return AngleDraw(round_to(theta, dtype), _off_axis(count))


def _draw_small(rng, count, dtype) -> AngleDraw:
    return AngleDraw(round_to(stratified_log(rng, count, TINY, SMALL), dtype), _off_axis(count))


def _draw_medium(rng, count, dtype) -> AngleDraw:
    by_theta, by_gap = _split(count, (0.75, 0.25))
    theta = np.concatenate([
        stratified_log(rng, by_theta, SMALL, PI - BAND),
        PI - stratified_log(rng, by_gap, BAND, 1.0),  # π − θ log-spaced: the approach to π
    ])
    return AngleDraw(round_to(theta, dtype), _off_axis(count))


def _draw_near(center: float, n_ordinals: int):
    def draw(rng, count, dtype) -> AngleDraw:
        k = min(count, n_ordinals)
        exact = ordinals(center, k, dtype)
        above, below = _split(count - k, (0.5, 0.5))
        ulp = float(np.spacing(np.dtype(dtype).type(center)))
        theta = np.concatenate([
            exact,
            round_to(center + stratified_log(rng, above, ulp, BAND), dtype),
            round_to(center - stratified_log(rng, below, ulp, BAND), dtype),
        ])
        on_axis = np.concatenate([np.ones(k, dtype=bool), _off_axis(count - k)])
        return AngleDraw(theta, on_axis)

    return draw


def _draw_beyond_pi(rng, count, dtype) -> AngleDraw:
    first, second = _split(count, (0.8, 0.2))
    theta = np.concatenate([
        stratified_uniform(rng, first, PI + BAND, TWO_PI - BAND),
        stratified_uniform(rng, second, TWO_PI + BAND, 2 * TWO_PI),
    ])
    return AngleDraw(round_to(theta, dtype), _off_axis(count))


def _in(lo: float | None, hi: float | None, *, lo_open=False, hi_open=False):
    def contains(theta: np.ndarray, dtype) -> np.ndarray:
        ok = np.ones(np.shape(theta), dtype=bool)
        if lo is not None:
            ok &= (theta > lo) if lo_open else (theta >= lo)
        if hi is not None:
            ok &= (theta < hi) if hi_open else (theta <= hi)
        return ok

    return contains


def _is_zero(theta, dtype):
    return np.asarray(theta) == 0


def _is_subnormal(theta, dtype):
    return (np.asarray(theta) > 0) & (np.asarray(theta) < float(_finfo(dtype).smallest_normal))


def _is_tiny(theta, dtype):
    return (np.asarray(theta) >= float(_finfo(dtype).smallest_normal)) & (np.asarray(theta) <= TINY)


def _is_medium(theta, dtype):
    theta = np.asarray(theta)
    return (theta > SMALL) & (theta < PI - BAND)


def _is_near(center):
    def contains(theta, dtype):
        return np.abs(np.asarray(theta) - center) <= BAND

    return contains


def _is_beyond_pi(theta, dtype):
    theta = np.asarray(theta)
    return (theta > PI + BAND) & (np.abs(theta - TWO_PI) > BAND)


ANGLE_REGIMES: tuple[Regime, ...] = (
    Regime("zero", "angle", "θ = 0 exactly", 2, _is_zero, _draw_zero),
    Regime("subnormal", "angle", "0 < θ < smallest normal", 6, _is_subnormal, _draw_subnormal),
    Regime("tiny", "angle", "smallest normal ≤ θ ≤ 1e-8", 104, _is_tiny, _draw_tiny),
    Regime("small", "angle", "1e-8 < θ ≤ 1e-2", 144, _in(TINY, SMALL, lo_open=True), _draw_small),
    Regime("medium", "angle", "1e-2 < θ < π − 1e-2", 80, _is_medium, _draw_medium),
    Regime("near_pi", "angle", "|θ − π| ≤ 1e-2, both sides, by ordinals", 60,
           _is_near(PI), _draw_near(PI, 17)),
    Regime("beyond_pi", "angle", "θ > π + 1e-2, away from 2π (to 4π)", 24,
           _is_beyond_pi, _draw_beyond_pi),
    Regime("near_2pi", "angle", "|θ − 2π| ≤ 1e-2, both sides, by ordinals", 30,
           _is_near(TWO_PI), _draw_near(TWO_PI, 9)),
)

PRINCIPAL = ("zero", "subnormal", "tiny", "small", "medium", "near_pi")
"""Angle regimes used to generate elements: a rotation by θ ∈ (π, 2π) is a rotation by
2π − θ about −u, so elements are generated from principal angles only (near π from both
sides, which exercises both signs of the axis at the branch cut)."""


# ---- translation and λ regimes ---------------------------------------------------------------

TRANSLATION_REGIMES: tuple[Regime, ...] = (
    Regime("t_zero", "translation", "‖ρ‖ = 0", 3, _is_zero),
    Regime("t_small", "translation", "0 < ‖ρ‖ < 1e-2 (drawn from 1e-6)", 33,
           _in(0, 1e-2, lo_open=True, hi_open=True)),
    Regime("t_unit", "translation", "1e-2 ≤ ‖ρ‖ ≤ 1e2", 33, _in(1e-2, 1e2)),
    Regime("t_large", "translation", "1e2 < ‖ρ‖ ≤ 1e6", 33, _in(1e2, None, lo_open=True)),
)
"""Translation scale bands (also used for the points a group acts on); weights are shares."""

LAMBDA_REGIMES: tuple[Regime, ...] = (
    Regime("lam_zero", "lambda", "λ = 0", 8, _is_zero),
    Regime("lam_tiny", "lambda", "0 < |λ| ≤ 1e-8", 20, _in(0, LAMBDA_TINY, lo_open=True)),
    Regime("lam_moderate", "lambda", "1e-8 < |λ| ≤ 2", 47,
           _in(LAMBDA_TINY, LAMBDA_MODERATE, lo_open=True)),
    Regime("lam_large", "lambda", "2 < |λ| ≤ 20", 25, _in(LAMBDA_MODERATE, None, lo_open=True)),
)
"""Sim(3) scale bands, s = exp(λ); weights are shares."""

REGIMES: dict[str, Regime] = {
    r.name: r for r in ANGLE_REGIMES + TRANSLATION_REGIMES + LAMBDA_REGIMES
}


def regime(name: str) -> Regime:
    try:
        return REGIMES[name]
    except KeyError:
        raise KeyError(f"unknown regime {name!r}; known: {', '.join(REGIMES)}") from None


def classify(values: np.ndarray, dtype, regimes: tuple[Regime, ...] = ANGLE_REGIMES) -> np.ndarray:
    """The name of the first regime (in registry order) whose band holds each value.

    Values are magnitudes (θ, ‖ρ‖ or |λ|) as float64; a value in no band (NaN, or a negative
    value) is labelled ``"other"``.
    """
    values = np.asarray(values, dtype=np.float64)
    width = max(len(r.name) for r in regimes)
    out = np.full(values.shape, "other", dtype=f"<U{max(width, 5)}")
    free = np.ones(values.shape, dtype=bool)
    for r in regimes:
        hit = free & r.contains(values, dtype)
        out[hit] = r.name
        free &= ~hit
    return out


def allocate(count: int, regimes: tuple[Regime, ...]) -> list[int]:
    """Points per regime for a sample of ``count``: proportional to the weights (largest
    remainder), at least one per regime whenever ``count`` allows."""
    total = sum(r.weight for r in regimes)
    return _split(count, tuple(r.weight / total for r in regimes))


# ---- Euler-angle regimes -----------------------------------------------------------------------

def _lock_distance(lo: float, hi: float | None):
    def contains(d, dtype):
        d = np.asarray(d)
        return (d > lo) & (d <= hi) if hi is not None else d > lo
    return contains


EULER_REGIMES: tuple[Regime, ...] = (
    Regime("generic", "euler", "β more than 1e-2 from the lock, α, γ anywhere in [−π, π]", 90,
           _lock_distance(LOCK_BAND, None)),
    Regime("near_lock", "euler", "β within 1e-16 … 1e-2 of the lock (±π/2 Tait–Bryan, 0 and π "
           "proper), both sides", 130, _lock_distance(0.0, LOCK_BAND)),
    Regime("at_lock", "euler", "β at the lock: to_euler's matrix exactly at it (its lock entries "
           "0 and ±1); from_euler's β the float nearest it", 30, lambda d, dt: np.asarray(d) == 0),
    Regime("near_identity", "euler", "every angle 1e-12 … 1e-2 in size, either sign (for a "
           "proper sequence near the lock too)", 50, lambda d, dt: np.zeros(np.shape(d), bool)),
    Regime("outside_range", "euler", "from_euler only: α, γ beyond ±π, β beyond its canonical "
           "range (up to ±3π)", 30, lambda d, dt: np.zeros(np.shape(d), bool)),
)
"""Euler-angle inputs: the distance of β to the lock is the axis of these regimes (``theta`` of
an Euler point); near_identity and outside_range are drawn, never classified."""

EULER_ROTATIONS = tuple(r for r in EULER_REGIMES if r.name != "outside_range")
"""The regimes of to_euler's rotations (a rotation has no "outside the range")."""

REGIMES.update({r.name: r for r in EULER_REGIMES})
