"""Euler angles in mpmath, by routes other than the Arb backend's (``reference.precise.euler``).

from_euler  the rotation matrix of the quaternion product q_i(α) q_j(β) q_k(γ), q_a(θ) =
            (cos θ/2, sin θ/2 eₐ) (the Arb backend multiplies 3×3 axis rotations)
to_euler    of the polar factor Q, relabelled to M = Pᵀ Q P (``reference.euler.relabel``);
            α and β as in the Arb backend, γ from the 2×2 block that is left after undoing α
            (N = Rx(α)ᵀ M = Ry(β) R(γ): γ′ = atan2(N₁₀, N₁₁) for ``xyz``, atan2(−N₁₂, N₁₁) for
            ``xyx``) rather than from the first row; at the lock (exact input, ``at_lock``)
            β = ±π/2 or 0, π and γ = 0, α = atan2(M₂₁, M₁₁)
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference import euler
from reference.precise.mp import quaternion as quat
from reference.precise.mp.matrices import from_rows, row_major
from reference.precise.mp.rotation import project


def from_euler(name: str, angles: Sequence) -> list:
    seq = euler.sequence(name)
    q = [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0)]
    for axis, theta in zip(seq.axes, angles):
        half = mpmath.mpf(theta) / 2
        f = [mpmath.cos(half), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0)]
        f[1 + axis] = mpmath.sin(half)
        q = quat.product(q, f)
    return row_major(quat.rotation_matrix(q))


def to_euler(name: str, x: Sequence) -> list:
    seq = euler.sequence(name)
    rows = from_rows([mpmath.mpf(v) for v in x], 3)
    m = euler.relabel(seq, project(rows))
    if euler.at_lock(seq, from_rows(list(x), 3)):
        alpha = mpmath.atan2(m[2][1], m[1][1])
        if seq.proper:
            beta = mpmath.mpf(0) if m[0][0] > 0 else +mpmath.pi
        else:
            beta = +mpmath.pi / 2 if m[0][2] > 0 else -mpmath.pi / 2
        return [alpha, beta, mpmath.mpf(0)]
    if seq.proper:
        alpha = mpmath.atan2(m[1][0], -m[2][0])
        beta = mpmath.atan2(mpmath.hypot(m[0][1], m[0][2]), m[0][0])
    else:
        alpha = mpmath.atan2(-m[1][2], m[2][2])
        beta = mpmath.atan2(m[0][2], mpmath.hypot(m[0][0], m[0][1]))
    c, s = mpmath.cos(alpha), mpmath.sin(alpha)
    n1 = [c * m[1][j] + s * m[2][j] for j in range(3)]  # row 1 of Rx(α)ᵀ M
    if seq.proper:
        gamma = mpmath.atan2(-n1[2], n1[1])
    else:  # s·γ′ with γ′ = atan2(N₁₀, N₁₁), in (−π, π]
        gamma = mpmath.atan2(seq.third_sign * n1[0], n1[1])
    return [alpha, beta, gamma]
