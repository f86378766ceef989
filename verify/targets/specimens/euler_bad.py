"""Known-bad specimens of the Euler-angle operations: SO(3) to_euler_zyx (yaw-pitch-roll,
R = Rz(α) Ry(β) Rx(γ)) with one classic mistake each, which a gate must catch where it
breaks and nowhere else.

``bad-euler-asin``  the textbook decomposition β = asin(−R₂₀) (unclamped), α = atan2(R₁₀, R₀₀),
    γ = atan2(R₂₁, R₂₂): asin near ±1 turns the rounding of R₂₀ into an error of about
    ε / cos β in β (1e8 eps within 1e-16 of the lock; 50 eps already 1e-2 from it), and
    exactly at the lock atan2(0, 0) = 0 for both α and γ, which rebuilds another rotation
    unless α = γ; an R₂₀ that rounds past ±1 (a matrix composed in floats) gives NaN. Accurate
    near the identity.
``bad-euler-lock-cutoff``  the exemplary's decomposition, but |R₂₀| > 0.99999 is taken as the
    lock (β = ±π/2, γ = 0, α from the 2×2 block), the cut-off of much graphics code: within
    acos(0.99999) ≈ 4.5e-3 of the lock the rotation it rebuilds is off by up to that angle
    (1e13 eps), right at the lock itself and everywhere else.
"""

from __future__ import annotations

import math

import numpy as np

from reference.conventions import NOTE
from verify.exemplary import euler
from verify.targets.base import Target
from verify.targets.specimens.matrices import quiet

VERSION = "1"
LOCK_CUTOFF = 0.99999


def _to_euler_asin(r):
    m = r.reshape(-1, 3, 3)
    beta = np.arcsin(-m[:, 2, 0])
    alpha = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    gamma = np.arctan2(m[:, 2, 1], m[:, 2, 2])
    return np.stack([alpha, beta, gamma], axis=1)


_exemplary_zyx = euler.to_euler("zyx")


def _to_euler_cutoff(r):
    out = _exemplary_zyx(r)
    m = r.reshape(-1, 3, 3)
    lock = np.abs(m[:, 2, 0]) > LOCK_CUTOFF
    # at the lock R = [[0, −sin(α∓γ)…]]: with γ = 0, α = atan2(−R₀₁, R₁₁)
    out[lock, 0] = np.arctan2(-m[lock, 0, 1], m[lock, 1, 1])
    out[lock, 1] = np.where(m[lock, 2, 0] < 0, math.pi / 2, -math.pi / 2)
    out[lock, 2] = 0.0
    return out


def _target(name: str, description: str, ops: dict) -> Target:
    t = Target(name, VERSION, convention=NOTE, dtypes=("float64",), description=description)
    for (group, op), fn in ops.items():
        t.add(group, op, quiet(fn))
    return t


euler_asin = _target(
    "bad-euler-asin", "SO3 to_euler_zyx by an unclamped asin and atan2 of the first column "
    "and last row: wrong near and at the lock", {("SO3", "to_euler_zyx"): _to_euler_asin})
euler_lock_cutoff = _target(
    "bad-euler-lock-cutoff", "SO3 to_euler_zyx taking |R₂₀| > 0.99999 as the lock: wrong "
    "within 4.5e-3 of it", {("SO3", "to_euler_zyx"): _to_euler_cutoff})

TARGETS = (euler_asin, euler_lock_cutoff)
