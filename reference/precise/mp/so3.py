"""SO(3): tangent the rotation vector φ, element the 3×3 rotation matrix (row-major).

Exp(φ) = expm(φ^); Log(R) = the principal log (‖φ‖ ≤ π) of the polar factor of R;
compose, inverse (Rᵀ), act and Ad(R) σ = (R σ^ Rᵀ)^∨ apply the group formula to the exact
input (Ad = R for an orthogonal R, the cofactor matrix of R in general);
to_quaternion(R) = the quaternion (w ≥ 0) of the polar factor of R; from_quaternion(q) =
R(q/|q|).
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie
from reference.precise.mp import quaternion as quat
from reference.precise.mp.layout import quaternion_from_wxyz, quaternion_to_wxyz
from reference.precise.mp.matrices import expm, from_rows, matmul, matvec, row_major, transpose
from reference.precise.mp.rotation import project, skew, so3_log, unskew

DOF = 3


def hat(conv: Convention, tau: Sequence) -> list:
    return skew(tau)


def vee(conv: Convention, m: list) -> list:
    return unskew(m)


def exp(conv: Convention, tau: Sequence) -> list:
    return row_major(expm(hat(conv, tau)))


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    return so3_log(project(from_rows(x, 3)))


def adjoint(conv: Convention, x: Sequence) -> list:
    r = from_rows(x, 3)
    return row_major(lie.adjoint(hat, vee, conv, DOF, r, transpose(r)))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    return row_major(matmul(from_rows(x, 3), from_rows(y, 3)))


def inverse(conv: Convention, x: Sequence) -> list:
    return row_major(transpose(from_rows(x, 3)))


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    return matvec(from_rows(x, 3), [mpmath.mpf(c) for c in p])


def to_quaternion_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    q = quat.from_rotation(project(from_rows(x, 3)))
    theta = 2 * mpmath.atan2(mpmath.sqrt(mpmath.fdot(q[1:], q[1:])), q[0])
    return quaternion_from_wxyz(q, conv), theta


def to_quaternion(conv: Convention, x: Sequence) -> list:
    return to_quaternion_angle(conv, x)[0]


def from_quaternion(conv: Convention, q: Sequence) -> list:
    wxyz = [mpmath.mpf(c) for c in quaternion_to_wxyz(q, conv)]
    return row_major(quat.rotation_matrix(wxyz))
