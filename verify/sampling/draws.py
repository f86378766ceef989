"""Seeded draws of the raw numbers: angles with axes, translations, λ, points.

Everything is drawn in float64 and rounded once to the dtype; the values handed on are float64
arrays holding values of the dtype exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from verify.sampling import regimes as rg

AXIS_MIX = (0.70, 0.15, 0.15)
"""Shares of axes uniform on the sphere, coordinate axes ±eᵢ, and near-coordinate axes
eᵢ + ε·g (ε log-uniform in [1e-12, 1e-1]): branchy code (largest-diagonal quaternion
extraction, near-π log) misbehaves on and next to the coordinate axes."""


def norms(v: np.ndarray) -> np.ndarray:
    """Row norms in float64 without underflow (subnormal components stay meaningful)."""
    v = np.asarray(v, dtype=np.float64)
    if v.ndim == 1:
        return np.abs(v)
    scale = np.max(np.abs(v), axis=1)
    safe = np.where(scale > 0, scale, 1.0)
    return scale * np.sqrt(np.sum((v / safe[:, None]) ** 2, axis=1))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def axes(rng: np.random.Generator, count: int, dim: int,
         on_axis: np.ndarray | None = None) -> np.ndarray:
    """``count`` unit vectors in R^dim mixed as AXIS_MIX; points flagged ``on_axis`` always get
    a coordinate axis (so that a norm built from ordinals stays exact)."""
    kind = rng.choice(3, size=count, p=AXIS_MIX)
    if on_axis is not None:
        kind = np.where(on_axis, 1, kind)
    uniform = _unit(rng.standard_normal((count, dim)))
    coord = np.zeros((count, dim))
    coord[np.arange(count), rng.integers(0, dim, size=count)] = rng.choice([-1.0, 1.0], count)
    eps = np.exp(rng.uniform(math.log(1e-12), math.log(1e-1), size=count))
    near = _unit(coord + eps[:, None] * _unit(rng.standard_normal((count, dim))))
    out = np.where((kind == 1)[:, None], coord, uniform)
    return np.where((kind == 2)[:, None], near, out)


@dataclass(frozen=True)
class Rotations:
    """Rotation parts: (count, 3) rotation vectors, or (count, 1) signed angles in the plane."""

    values: np.ndarray
    theta: np.ndarray  # the norm of each rounded value, float64
    labels: np.ndarray  # angle regime per point


def rotations(rng: np.random.Generator, count: int, dtype, dim: int,
              regimes: tuple[rg.Regime, ...]) -> Rotations:
    """Angles allocated over ``regimes`` and drawn by each regime, times an axis (dim 3) or a
    random sign (dim 1), rounded to the dtype and labelled by their actual norm."""
    parts = [r.draw(rng, k, dtype) for r, k in zip(regimes, rg.allocate(count, regimes))]
    theta = np.concatenate([p.theta for p in parts]) if parts else np.empty(0)
    on_axis = np.concatenate([p.on_axis for p in parts]) if parts else np.empty(0, bool)
    if dim == 1:
        values = (theta * rng.choice([-1.0, 1.0], size=count))[:, None]
    else:
        values = theta[:, None] * axes(rng, count, dim, on_axis)
    values = rg.round_to(values, dtype)
    actual = norms(values) if dim > 1 else np.abs(values[:, 0])
    return Rotations(values, actual, rg.classify(actual, dtype, rg.ANGLE_REGIMES))


@dataclass(frozen=True)
class Vectors:
    values: np.ndarray
    labels: np.ndarray


def scaled_vectors(rng: np.random.Generator, count: int, dtype, dim: int) -> Vectors:
    """Vectors with norms log-uniform over TRANSLATION_RANGE (stratified, then shuffled), a few
    exactly zero; labelled by TRANSLATION_REGIMES."""
    zeros = max(1, round(0.03 * count)) if count >= 8 else 0
    lo, hi = rg.TRANSLATION_RANGE
    scale = np.concatenate([np.zeros(zeros), rg.stratified_log(rng, count - zeros, lo, hi)])
    scale = rng.permutation(scale)
    values = rg.round_to(scale[:, None] * axes(rng, count, dim), dtype)
    return Vectors(values, rg.classify(norms(values), dtype, rg.TRANSLATION_REGIMES))


def lambdas(rng: np.random.Generator, count: int, dtype) -> Vectors:
    """Sim(3) log-scales λ over LAMBDA_REGIMES (stratified within each band, random sign,
    shuffled)."""
    zero, tiny, moderate, large = rg.allocate(count, rg.LAMBDA_REGIMES)
    mag = np.concatenate([
        np.zeros(zero),
        rg.stratified_log(rng, tiny, rg.LAMBDA_TINY_FROM, rg.LAMBDA_TINY),
        rg.stratified_log(rng, moderate, rg.LAMBDA_TINY, rg.LAMBDA_MODERATE),
        rg.stratified_uniform(rng, large, rg.LAMBDA_MODERATE, rg.LAMBDA_LARGE),
    ])
    values = rg.round_to(rng.permutation(mag * rng.choice([-1.0, 1.0], size=count)), dtype)
    return Vectors(values[:, None], rg.classify(np.abs(values), dtype, rg.LAMBDA_REGIMES))


# ---- Euler angles -----------------------------------------------------------------------------

def lock_distance(seq, beta: np.ndarray) -> np.ndarray:
    """|β − nearest lock| in float64 for float β, the lock values taken to double-double (so the
    float nearest π/2 is 6.1e-17 from it, not 0)."""
    beta = np.asarray(beta, np.float64)
    return np.min([np.abs((beta - hi) - lo) for hi, lo in seq.locks_dd()], axis=0)


@dataclass(frozen=True)
class EulerDraw:
    values: np.ndarray  # (count, 3) angles (α, β, γ), float64 holding values of the dtype
    theta: np.ndarray  # the distance of β to the lock
    labels: np.ndarray  # Euler regime per point
    at_lock: np.ndarray  # drawn at the lock


def _signed(rng, values: np.ndarray) -> np.ndarray:
    return values * rng.choice([-1.0, 1.0], size=values.shape)


def euler_angles(rng: np.random.Generator, count: int, dtype, seq,
                 regimes: tuple[rg.Regime, ...]) -> EulerDraw:
    """Angle triples of the sequence ``seq`` (``reference.euler.Sequence``) allocated over
    ``regimes`` (``rg.EULER_REGIMES`` or ``EULER_ROTATIONS``), rounded to the dtype, shuffled."""
    pi = math.pi
    lo_b, hi_b = seq.beta_range()
    parts, names = [], []
    for r, k in zip(regimes, rg.allocate(count, regimes)):
        a = rng.uniform(-pi, pi, (k, 2))
        if r.name == "generic":  # β uniform in its range, away from both locks
            b = rng.uniform(lo_b + rg.LOCK_BAND, hi_b - rg.LOCK_BAND, k)
        elif r.name in ("near_lock", "at_lock"):
            lock = rng.choice(seq.locks, size=k)
            d = (_signed(rng, rg.stratified_log(rng, k, rg.LOCK_FROM, rg.LOCK_BAND))
                 if r.name == "near_lock" else np.zeros(k))
            b = lock + rng.permutation(d)
        elif r.name == "near_identity":
            small = rng.permutation(rg.stratified_log(rng, 2 * k, 1e-12, 1e-2))
            a = _signed(rng, small.reshape(k, 2))
            b = _signed(rng, rg.stratified_log(rng, k, 1e-12, 1e-2))
        elif r.name == "outside_range":
            a = _signed(rng, rng.uniform(pi, 3 * pi, (k, 2)))
            over = rng.uniform(0.0, 2 * pi, k)
            b = np.where(rng.random(k) < 0.5, hi_b + rg.LOCK_BAND + over,
                         lo_b - rg.LOCK_BAND - over)
        else:  # pragma: no cover - EULER_REGIMES has no other regime
            raise ValueError(f"no Euler draw for regime {r.name!r}")
        parts.append(np.column_stack([a[:, 0], b, a[:, 1]]))
        names.append(np.full(k, r.name, dtype="<U13"))
    values = rg.round_to(np.concatenate(parts) if parts else np.empty((0, 3)), dtype)
    labels = np.concatenate(names) if names else np.empty(0, "<U13")
    order = rng.permutation(count)
    values, labels = values[order], labels[order]
    return EulerDraw(values, lock_distance(seq, values[:, 1]), labels, labels == "at_lock")
