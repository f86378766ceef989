"""SE(2): tangent [θ, ρx, ρy] (note order), element the 3×3 matrix [R t; 0 1] (row-major).

Exp(τ) = expm([θJ ρ; 0 0]); Log(X) = [θ, V(θ)⁻¹ t] with θ the angle of the polar factor of
R and V(θ) the top-right block of expm([[θJ, I], [0, 0]]); compose, inverse ([Rᵀ, −Rᵀt]), act
and Ad(X) σ = (X σ^ X⁻¹)^∨ (X⁻¹ by that formula) apply the group formula to the exact input.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie
from reference.precise.mp.matrices import (
    expm,
    from_rows,
    matmul,
    matvec,
    phi1_block,
    row_major,
    solve,
    transpose,
)
from reference.precise.mp.rotation import project, so2_angle

DOF = 3


def hat(conv: Convention, tau: Sequence) -> list:
    th, x, y = (mpmath.mpf(c) for c in tau)
    zero = mpmath.mpf(0)
    return [[zero, -th, x], [th, zero, y], [zero, zero, zero]]


def vee(conv: Convention, m: list) -> list:
    return [(m[1][0] - m[0][1]) / 2, m[0][2], m[1][2]]


def _split(x: Sequence) -> tuple[list, list]:
    m = from_rows(x, 3)
    return [row[:2] for row in m[:2]], [m[0][2], m[1][2]]


def _element(r: list, t: Sequence) -> list:
    zero, one = mpmath.mpf(0), mpmath.mpf(1)
    return [r[0][0], r[0][1], t[0], r[1][0], r[1][1], t[1], zero, zero, one]


def exp(conv: Convention, tau: Sequence) -> list:
    return row_major(expm(hat(conv, tau)))


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    r, t = _split(x)
    theta = so2_angle(project(r))
    zero = mpmath.mpf(0)
    v = phi1_block([[zero, -theta], [theta, zero]])
    return [theta, *solve(v, t)], abs(theta)


def adjoint(conv: Convention, x: Sequence) -> list:
    r, t = _split(x)
    m = from_rows(_element(r, t), 3)
    m_inv = from_rows(inverse(conv, x), 3)
    return row_major(lie.adjoint(hat, vee, conv, DOF, m, m_inv))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    r1, t1 = _split(x)
    r2, t2 = _split(y)
    t = [a + b for a, b in zip(matvec(r1, t2), t1)]
    return _element(matmul(r1, r2), t)


def inverse(conv: Convention, x: Sequence) -> list:
    r, t = _split(x)
    rt = transpose(r)
    return _element(rt, [-c for c in matvec(rt, t)])


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    r, t = _split(x)
    return [a + b for a, b in zip(matvec(r, [mpmath.mpf(c) for c in p]), t)]
