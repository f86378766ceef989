"""SO(2) in batched numpy: tangent θ (n, 1), element R (n, 4) row-major.

exp       [[cos θ, −sin θ], [sin θ, cos θ]] (θ is the input itself: nothing to switch)
log       θ = atan2(R₁₀ − R₀₁, R₀₀ + R₁₁), the angle of R's orthogonal polar factor, in (−π, π]
jl, ...   [1]: the group is abelian
adjoint   (R θJ Rᵀ)^∨/θ = det R (1 for a rotation)
compose   R₁R₂; inverse Rᵀ; act R p
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _wide as wide


def rotation(theta: np.ndarray) -> np.ndarray:
    c, s = wide.cos(theta), wide.sin(theta)
    return np.stack([c, -s, s, c], axis=1)


def angle(r: np.ndarray) -> np.ndarray:
    """The polar factor's angle: M = [[a, −b], [b, a]] + symmetric part, θ = atan2(b, a)."""
    return wide.arctan2(r[:, 2] - r[:, 1], r[:, 0] + r[:, 3])


def exp(theta: np.ndarray) -> np.ndarray:
    return rotation(theta[:, 0])


def log(r: np.ndarray) -> np.ndarray:
    return angle(r)[:, None]


def _one(x: np.ndarray) -> np.ndarray:
    return np.ones((x.shape[0], 1), dtype=x.dtype)


jl = jr = jl_inv = jr_inv = _one
jl_inv_log = jr_inv_log = _one  # J⁻¹ at Log X: [1] as well


def adjoint(r: np.ndarray) -> np.ndarray:
    return (r[:, 0] * r[:, 3] - r[:, 1] * r[:, 2])[:, None]


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return wide.matmul(a.reshape(-1, 2, 2), b.reshape(-1, 2, 2)).reshape(-1, 4)


def inverse(r: np.ndarray) -> np.ndarray:
    return r[:, [0, 2, 1, 3]]


def act(r: np.ndarray, p: np.ndarray) -> np.ndarray:
    out = np.empty_like(p)
    out[:, 0] = r[:, 0] * p[:, 0] + r[:, 1] * p[:, 1]
    out[:, 1] = r[:, 2] * p[:, 0] + r[:, 3] * p[:, 1]
    return out
