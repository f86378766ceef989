"""Euler angles of SO(3) on Arb balls (``reference.euler`` for the sequences and conventions).

from_euler  R_i(α) R_j(β) R_k(γ): the three axis rotations multiplied exactly on balls
to_euler    of the orthogonal polar factor Q of the input (``so3.project``), relabelled
            exactly to M = Pᵀ Q P = Rx(α) Ry(β) R(γ) (``euler.relabel``):
            Tait–Bryan (``xyz``): β = atan2(M₀₂, hypot(M₀₀, M₀₁)), α = atan2(−M₁₂, M₂₂),
            γ = atan2(−s·M₀₁, M₀₀) (= s·atan2(−M₀₁, M₀₀) but π, not −π, on the cut);
            proper (``xyx``): β = atan2(hypot(M₀₁, M₀₂), M₀₀), α = atan2(M₁₀, −M₂₀),
            γ = atan2(M₀₁, M₀₂).
            At the lock (decided on the exact input: its lock entries exactly 0 and ±1, which
            its polar factor keeps, ``euler.at_lock``) β is exactly ±π/2 (0 or π) and γ = 0,
            α = atan2(M₂₁, M₁₁). Off the lock cos β > 0 exactly, and more precision decides
            every atan2; an exact zero of the matrix that is not a lock entry (a rotation about
            a coordinate axis built by hand) can leave an atan2 of a ball around 0 at x < 0
            undecided: that point is UNCERTIFIED, never guessed.
"""

from __future__ import annotations

from collections.abc import Sequence

from flint import arb, arb_mat

from reference import euler
from reference.precise import linalg as la
from reference.precise.layout import Context


def axis_rotation(axis: int, angle: arb) -> arb_mat:
    c, s = angle.cos(), angle.sin()
    i, j = (axis + 1) % 3, (axis + 2) % 3
    m = [[arb(0)] * 3 for _ in range(3)]
    m[axis][axis] = arb(1)
    m[i][i], m[i][j], m[j][i], m[j][j] = c, -s, s, c
    return la.mat(3, 3, [x for row in m for x in row])


def from_euler_op(name: str):
    seq = euler.sequence(name)

    def from_euler(args, cx: Context):
        a, b, c = args[0]
        r = axis_rotation(seq.axes[0], a) * axis_rotation(seq.axes[1], b) \
            * axis_rotation(seq.axes[2], c)
        return la.flat(r), False

    from_euler.__name__ = f"from_euler_{name}"
    return from_euler


def _hypot(x: arb, y: arb) -> arb:
    return (x * x + y * y).sqrt()


def angles(seq: euler.Sequence, q: arb_mat, locked: bool) -> list[arb]:
    """(α, β, γ) of an orthogonal Q (ball) in the canonical ranges, γ = 0 at the lock."""
    m = euler.relabel(seq, [[q[i, j] for j in range(3)] for i in range(3)])
    if locked:
        alpha = arb.atan2(m[2][1], m[1][1])
        if seq.proper:
            beta = arb(0) if m[0][0] > 0 else arb.pi()
        else:
            beta = arb.pi() / 2 if m[0][2] > 0 else -arb.pi() / 2
        return [alpha, beta, arb(0)]
    if seq.proper:
        beta = arb.atan2(_hypot(m[0][1], m[0][2]), m[0][0])
        alpha = arb.atan2(m[1][0], -m[2][0])
        gamma = arb.atan2(m[0][1], m[0][2])
    else:
        beta = arb.atan2(m[0][2], _hypot(m[0][0], m[0][1]))
        alpha = arb.atan2(-m[1][2], m[2][2])
        # s·atan2(y, x) = atan2(s·y, x) but at y = 0, x < 0, where this gives π, not −π
        gamma = arb.atan2(-m[0][1] * seq.third_sign, m[0][0])
    return [alpha, beta, gamma]


def to_euler_op(name: str):
    seq = euler.sequence(name)

    def to_euler(args, cx: Context):
        from reference.precise.so3 import project

        flat: Sequence[arb] = args[0]
        m = la.mat(3, 3, flat)
        locked = euler.at_lock(seq, [[float(flat[3 * i + j].mid()) for j in range(3)]
                                     for i in range(3)])
        return angles(seq, project(m), locked), False

    to_euler.__name__ = f"to_euler_{name}"
    return to_euler


OPS = {}
for _from, _to in euler.op_names():
    OPS[_from] = from_euler_op(_from[len("from_euler_"):])
    OPS[_to] = to_euler_op(_to[len("to_euler_"):])
del _from, _to
