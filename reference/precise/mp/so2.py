"""SO(2): tangent θ, element the 2×2 rotation matrix (row-major).

Exp(θ) = expm(θ J) with J = [[0, −1], [1, 0]]; Log(R) = the angle of the polar factor of R in
(−π, π]; compose, inverse (Rᵀ), act and Ad(R) σ = (R σ^ Rᵀ)^∨ (= det R) apply the group formula to
the exact input.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie
from reference.precise.mp.matrices import expm, from_rows, matmul, matvec, row_major, transpose
from reference.precise.mp.rotation import project, so2_angle

DOF = 1


def hat(conv: Convention, tau: Sequence) -> list:
    zero, t = mpmath.mpf(0), mpmath.mpf(tau[0])
    return [[zero, -t], [t, zero]]


def vee(conv: Convention, m: list) -> list:
    return [(m[1][0] - m[0][1]) / 2]


def exp(conv: Convention, tau: Sequence) -> list:
    return row_major(expm(hat(conv, tau)))


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    theta = so2_angle(project(from_rows(x, 2)))
    return [theta], abs(theta)


def adjoint(conv: Convention, x: Sequence) -> list:
    r = from_rows(x, 2)
    return row_major(lie.adjoint(hat, vee, conv, DOF, r, transpose(r)))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    return row_major(matmul(from_rows(x, 2), from_rows(y, 2)))


def inverse(conv: Convention, x: Sequence) -> list:
    return row_major(transpose(from_rows(x, 2)))


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    return matvec(from_rows(x, 2), [mpmath.mpf(c) for c in p])
