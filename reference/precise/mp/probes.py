"""Probe inputs that visit every regime of a group, for checking the reference itself.

Not the harness's sampling (that is ``verify.sampling``): a small, fixed, deterministic set per
group and input kind, so that the backends can be compared point by point in every regime:
θ = 0, subnormal, 1e-12 … 1, π ± a few ulps, beyond π, 2π ± a few ulps; translation scales
1e-6 … 1e6; Sim(3) λ = 0, 1e-10, moderate, ±20.
"""

from __future__ import annotations

import math

import numpy as np

from reference import ops
from reference.conventions import Convention

PI = math.pi
TWO_PI = 2 * math.pi


def _ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


ANGLES: list[tuple[str, float]] = [
    ("zero", 0.0),
    ("subnormal", 5e-324 * 7),
    ("tiny", 1e-12),
    ("tiny", 1e-8),
    ("small", 1e-3),
    ("medium", 0.7),
    ("medium", 2.0),
    ("near_pi", _ulps(PI, -3)),
    ("near_pi", PI),
    ("near_pi", _ulps(PI, 2)),
    ("beyond_pi", 4.0),
    ("near_2pi", _ulps(TWO_PI, -2)),
    ("near_2pi", _ulps(TWO_PI, 3)),
    ("beyond_2pi", 7.5),
]
SCALES = [1.0, 1e-6, 1e6, 3.0]
LAMBDAS = [0.0, 1e-10, 0.7, 20.0, -20.0, -1.3]


def _direction(rng: np.random.Generator, dim: int, axis: bool) -> np.ndarray:
    if axis:
        return np.eye(dim)[0]
    u = rng.normal(size=dim)
    return u / np.linalg.norm(u)


def tangents_note(group: str, seed: int = 0) -> tuple[np.ndarray, list[str]]:
    """(points, regime labels) in the note's order [φ, ρ(, λ)] (SE(2): [θ, ρx, ρy])."""
    rng = np.random.default_rng(seed)
    dof = ops.group(group).dof
    rows, labels = [], []
    for k, (label, theta) in enumerate(ANGLES):
        # the near-π and near-2π angles are also taken along an axis, where θ is exact
        for axis in ((False, True) if label.startswith("near") else (False,)):
            row = np.zeros(dof)
            if group in ("SO2", "SE2"):
                row[0] = theta * (-1 if k % 3 == 2 else 1)
            else:
                row[:3] = theta * _direction(rng, 3, axis)
            if group in ("SE2", "SE3", "Sim3"):
                start, n = (1, 2) if group == "SE2" else (3, 3)
                row[start:start + n] = SCALES[k % len(SCALES)] * rng.normal(size=n)
            if group == "Sim3":
                row[6] = LAMBDAS[k % len(LAMBDAS)]
            rows.append(row)
            labels.append(label + ("/axis" if axis else ""))
    return np.array(rows), labels


def to_convention(group: str, note: np.ndarray, conv: Convention) -> np.ndarray:
    """Tangents permuted from the note's order into the convention's."""
    from reference.precise.mp.layout import tangent_permutation

    return note[:, tangent_permutation(group, conv)]


def points(group: str, n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    dim = ops.group(group).space_dim
    scales = np.array([SCALES[i % len(SCALES)] for i in range(n)])[:, None]
    return rng.normal(size=(n, dim)) * scales
