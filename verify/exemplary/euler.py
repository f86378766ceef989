"""Euler angles of SO(3): from_euler and to_euler for the 12 sequences of ``reference.euler``.

from_euler  R_i(α) R_j(β) R_k(γ), the three axis rotations multiplied (a few eps)
to_euler    relabelled to M = Pᵀ R P = Rx(α) Ry(β) R(γ) (``reference.euler``, exact), then
            α from the row or column that vanishes at the lock, β by atan2 against a hypot
            (never asin or acos: near the lock asin(1 − δ) has lost half the digits), and γ
            from the 2×2 block that undoing α leaves, so that α and γ are consistent however
            ill-determined each is near the lock (M. Day, "Extracting Euler angles from a
            rotation matrix"): Tait–Bryan α = atan2(−M₁₂, M₂₂), β = atan2(M₀₂, hypot(M₀₀, M₀₁)),
            γ′ = atan2(c M₁₀ + s M₂₀, c M₁₁ + s M₂₁); proper α = atan2(M₁₀, −M₂₀),
            β = atan2(hypot(M₀₁, M₀₂), M₀₀), γ = atan2(−(c M₁₂ + s M₂₂), c M₁₁ + s M₂₁)
            (c, s = cos α, sin α). Exactly at the lock (that hypot 0) γ = 0 and
            α = atan2(M₂₁, M₁₁): the catalogue's choice.
"""

from __future__ import annotations

import numpy as np

from reference import euler
from verify.exemplary import _wide as wide


def _axis_rotations(axis: int, angle: np.ndarray) -> np.ndarray:
    c, s = wide.cos(angle), wide.sin(angle)
    out = np.zeros((angle.shape[0], 3, 3), dtype=angle.dtype)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    out[:, axis, axis] = 1
    out[:, i, i], out[:, i, j], out[:, j, i], out[:, j, j] = c, -s, s, c
    return out


def _relabel(seq: euler.Sequence, m: np.ndarray) -> np.ndarray:
    ax = list(seq.relabel_axes)
    s = np.array(seq.relabel_signs, dtype=m.dtype)
    return m[:, ax][:, :, ax] * (s[:, None] * s[None, :])


def from_euler(name: str):
    seq = euler.sequence(name)

    def f(angles: np.ndarray) -> np.ndarray:
        a, b, c = (_axis_rotations(k, angles[:, n]) for n, k in enumerate(seq.axes))
        return wide.matmul(wide.matmul(a, b), c).reshape(-1, 9)

    f.__name__ = f"from_euler_{name}"
    f.__doc__ = f"R_{name[0]}(α) R_{name[1]}(β) R_{name[2]}(γ)"
    return f


def _to_euler(seq: euler.Sequence, r: np.ndarray) -> np.ndarray:
    m = _relabel(seq, r.reshape(-1, 3, 3))
    if seq.proper:
        alpha = np.arctan2(m[:, 1, 0], -m[:, 2, 0])
        side = np.hypot(m[:, 0, 1], m[:, 0, 2])
        beta = np.arctan2(side, m[:, 0, 0])
    else:
        alpha = np.arctan2(-m[:, 1, 2], m[:, 2, 2])
        side = np.hypot(m[:, 0, 0], m[:, 0, 1])
        beta = np.arctan2(m[:, 0, 2], side)
    locked = side == 0
    alpha = np.where(locked, np.arctan2(m[:, 2, 1], m[:, 1, 1]), alpha)
    c, s = np.cos(alpha), np.sin(alpha)
    row = c[:, None] * m[:, 1, :] + s[:, None] * m[:, 2, :]  # row 1 of Rx(α)ᵀ M
    gamma = (np.arctan2(-row[:, 2], row[:, 1]) if seq.proper
             else np.arctan2(seq.third_sign * row[:, 0], row[:, 1]))
    gamma = np.where(locked, 0.0, gamma)
    return np.stack([alpha, beta, gamma], axis=1)


def to_euler(name: str):
    seq = euler.sequence(name)

    def f(r: np.ndarray) -> np.ndarray:
        return wide.once(lambda x: _to_euler(seq, x), r)

    f.__name__ = f"to_euler_{name}"
    f.__doc__ = f"(α, β, γ) of R = R_{name[0]}(α) R_{name[1]}(β) R_{name[2]}(γ)"
    return f


def ops() -> dict[str, object]:
    """Every from_euler_<seq> and to_euler_<seq>."""
    out = {}
    for a, b in euler.op_names():
        out[a] = from_euler(a[len("from_euler_"):])
        out[b] = to_euler(b[len("to_euler_"):])
    return out
