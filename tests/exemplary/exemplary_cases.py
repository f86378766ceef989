"""Inputs across regimes and their reference values, for the exemplary implementation's tests.

Reference values come from ``reference.precise.evaluate`` (Arb balls, certified), which uses no
code of ``verify.exemplary``.
"""

from __future__ import annotations

import math

import numpy as np

from reference import ops
from reference.precise import evaluate
from reference.precise.types import Status
from verify.metrics import Failure, measure
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

PI = math.pi


def _ulps(x: float, k: int, dtype: str) -> list[float]:
    v = np.asarray(x, dtype)
    out = [float(v)]
    up, down = v, v
    for _ in range(k):
        up = np.nextafter(up, np.asarray(np.inf, dtype))
        down = np.nextafter(down, np.asarray(0, dtype))
        out += [float(up), float(down)]
    return out


def angles(dtype: str, *, beyond_pi: bool = False) -> dict[str, list[float]]:
    """θ values by regime (values of ``dtype``)."""
    tiny = np.finfo(dtype).tiny
    out = {
        "zero": [0.0],
        "subnormal": [float(tiny) / 8, float(tiny) / 1024],
        "tiny": [1e-12, 3e-11, 1e-10, 1e-9, 1e-8],
        "small": [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2],
        "medium": [0.05, 0.2, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, PI - 1e-2],
        "near_pi": [PI - 1e-3, PI - 1e-5, PI - 1e-7, *_ulps(PI, 3, dtype)],
    }
    if beyond_pi:
        out["near_pi"] += [PI + 1e-3, PI + 1e-6]
        out["beyond_pi"] = [3.5, 4.5, 5.5, 6.0]
        out["near_2pi"] = [2 * PI - 1e-3, 2 * PI - 1e-6, *_ulps(2 * PI, 2, dtype)]
    if dtype == "float32":
        out["near_pi"] = [t for t in out["near_pi"] if abs(t - PI) > 1e-7 or t in
                          _ulps(PI, 3, dtype)]
    return {k: [float(np.asarray(t, dtype)) for t in v] for k, v in out.items()}


def rotation_vectors(dtype: str, rng: np.random.Generator, per: int = 3,
                     beyond_pi: bool = False) -> tuple[np.ndarray, list[str]]:
    """φ (n, 3) in ``dtype``, ``per`` directions per θ; ordinals put on an axis so ‖φ‖ = θ."""
    rows, labels = [], []
    for regime, thetas in angles(dtype, beyond_pi=beyond_pi).items():
        for t in thetas:
            for j in range(per):
                if regime in ("near_pi", "near_2pi") and j == 0:
                    u = np.zeros(3)
                    u[rng.integers(3)] = rng.choice([-1.0, 1.0])
                else:
                    u = rng.normal(size=3)
                    u /= np.linalg.norm(u)
                rows.append(t * u)
                labels.append(regime)
    return np.asarray(rows).astype(dtype), labels


def translations(n: int, dtype: str, rng: np.random.Generator) -> tuple[np.ndarray, list[str]]:
    """ρ (n, 3) with scales 0, 1e-6 … 1e6 (cycled)."""
    scales = [0.0, 1e-6, 1e-2, 1.0, 1e2, 1e6]
    s = np.asarray([scales[i % len(scales)] for i in range(n)])
    v = rng.normal(size=(n, 3)) * s[:, None]
    return v.astype(dtype), [f"scale {x:g}" for x in s]


def truth(group: str, op: str, inputs, dtype: str):
    """(hi, lo, branch_cut, certified) of the reference at ``inputs``; nearly all certified."""
    t = evaluate(group, op, inputs, dtype=dtype)
    certified = t.status == Status.CERTIFIED
    assert certified.mean() >= 0.9, f"reference for {group}.{op}: {certified.sum()} certified"
    return t.hi, t.lo, t.branch_cut, certified


def rounded(group: str, op: str, inputs, dtype: str) -> np.ndarray:
    """The reference value rounded to ``dtype``: exact floats to feed other operations."""
    hi, lo, _, certified = truth(group, op, inputs, dtype)
    assert certified.all(), f"uncertified reference values for {group}.{op} inputs"
    return (hi + lo).astype(dtype)


def errors(group: str, op: str, got: np.ndarray, inputs, dtype: str) -> np.ndarray:
    """Normwise errors in eps (verify.metrics.measure) of ``got`` at ``inputs``; NaN where the
    reference could not be certified (those points are left out, never passed)."""
    hi, lo, cut, certified = truth(group, op, inputs, dtype)
    assert got.shape == hi.shape and got.dtype == np.dtype(dtype), (got.shape, got.dtype)
    e = measure(group, op, got, hi, lo, dtype=dtype, branch_cut=cut, certified=certified)
    bad = set(e.failure[(e.failure != Failure.OK) & (e.failure != Failure.UNCERTIFIED)])
    assert not bad, f"{group}.{op}: failures {bad}"
    return e.normwise



def planar_angles(dtype: str, rng: np.random.Generator, per: int = 2,
                  beyond_pi: bool = False) -> tuple[np.ndarray, list[str]]:
    """Signed θ (n, 1) in ``dtype``, both signs of every regime's values."""
    rows, labels = [], []
    for regime, thetas in angles(dtype, beyond_pi=beyond_pi).items():
        for t in thetas:
            for j in range(per):
                rows.append(t if j % 2 == 0 else -t)
                labels.append(regime)
    return np.asarray(rows)[:, None].astype(dtype), labels


def _tangents(group: str, dtype: str, rng, beyond_pi: bool):
    if group in ("SO2", "SE2"):
        theta, labels = planar_angles(dtype, rng, beyond_pi=beyond_pi)
        if group == "SO2":
            return theta, labels
        rho, scales = translations(len(theta), dtype, rng)
        tau = np.concatenate([theta, rho[:, :2]], axis=1)
        return tau, [f"{a}, {b}" for a, b in zip(labels, scales)]
    phi, labels = rotation_vectors(dtype, rng, beyond_pi=beyond_pi)
    if group == "Sim3":
        rho, scales = translations(len(phi), dtype, rng)
        lams = [0.0, 1e-9, 0.3, -1.5, 4.0, -10.0]
        lam = np.asarray([lams[i % len(lams)] for i in range(len(phi))], dtype)[:, None]
        tau = np.concatenate([phi, rho, lam], axis=1)
        return tau, [f"{a}, {b}, λ {c:g}" for a, b, c in zip(labels, scales, lam[:, 0])]
    if group == "SE3":
        rho, scales = translations(len(phi), dtype, rng)
        return np.concatenate([phi, rho], axis=1), [f"{a}, {b}" for a, b in zip(labels, scales)]
    return phi, labels


BEYOND_PI_OPS = ("exp", "jl", "jr", "V")
"""Tangent ops defined for every θ; the inverse Jacobians have poles at θ = 2π."""


def inputs_for(group: str, op: str, dtype: str, rng: np.random.Generator):
    """(inputs, regime labels) for ``group.op`` across regimes, in ``dtype``."""
    kinds = ops.op(group, op).inputs
    if op.startswith(("from_euler_", "to_euler_")):
        # the sampler's Euler regimes (near and exactly at the lock, outside the ranges)
        s = sample(Case(group, op, dtype), 200, seed=int(rng.integers(2**31)))
        return list(s.inputs), [str(r) for r in s.regimes]
    if kinds == ("tangent",):
        tau, labels = _tangents(group, dtype, rng, op in BEYOND_PI_OPS)
        return [tau], labels
    if kinds == ("quaternion",):
        phi, labels = rotation_vectors(dtype, rng)
        return [rounded("S3", "exp", [phi], dtype)], labels
    if kinds == ("axis", "angle"):
        # each rotation vector's direction (rounded, so off unit by an ulp) and signed norm
        phi, labels = rotation_vectors(dtype, rng, beyond_pi=True)
        theta = np.linalg.norm(phi.astype(np.float64), axis=1, keepdims=True)
        u = np.where(theta > 0, phi / np.where(theta > 0, theta, 1), [[0.0, 0.0, 1.0]])
        sign = np.resize([1.0, -1.0], theta.shape)
        return [u.astype(dtype), (sign * theta).astype(dtype)], labels
    tau, labels = _tangents(group, dtype, rng, False)
    x = rounded(group, "exp", [tau], dtype)
    if kinds == ("element",):
        return [x], labels
    if kinds == ("element", "element"):
        return [x, x[rng.permutation(len(x))]], labels
    if kinds == ("element", "point"):
        p, scales = translations(len(x), dtype, rng)
        p = p[:, : ops.GROUPS[group].space_dim]
        return [x, p], [f"{a}, point {b}" for a, b in zip(labels, scales)]
    raise AssertionError(f"no inputs for {group}.{op} ({kinds})")


def by_regime(errors: np.ndarray, labels) -> dict[str, float]:
    out: dict[str, float] = {}
    for label, e in zip(labels, errors):
        if np.isfinite(e):
            out[label] = max(out.get(label, 0.0), float(e))
    return out
