"""SE(3): tangent [φ, ρ] (note order), element [R t; 0 1] (16, row-major) or [q, t] (7).

Exp(τ) = expm([φ^ ρ; 0 0]) (in quaternion form q = Exp_S³(φ) and t from the same expm);
Log(X) = [φ, V(φ)⁻¹ t], φ the principal log of the polar factor of R (of q, w ≥ 0, in
quaternion form); V(φ) = top-right block of expm([[φ^, I], [0, 0]]); compose, inverse
([Rᵀ, −Rᵀt]; q* in quaternion form), act and Ad(X) σ = (X σ^ X⁻¹)^∨ (X⁻¹ by that formula)
apply the group formula to the exact input, R = R(q/‖q‖) in quaternion form.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie, matrices, pose3, s3
from reference.precise.mp import quaternion as quat
from reference.precise.mp.matrices import (
    expm,
    matmul,
    matvec,
    phi1_block,
    row_major,
    solve,
    transpose,
)
from reference.precise.mp.rotation import project, skew, so3_log, unskew

DOF = 6
GROUP = "SE3"


def hat(conv: Convention, tau: Sequence) -> list:
    zero = mpmath.mpf(0)
    phi = skew(tau[:3])
    return [phi[i] + [mpmath.mpf(tau[3 + i])] for i in range(3)] + [[zero] * 4]


def vee(conv: Convention, m: list) -> list:
    return unskew([row[:3] for row in m[:3]]) + [m[i][3] for i in range(3)]


def v_matrix(phi: Sequence) -> list:
    return phi1_block(skew(phi))


def exp(conv: Convention, tau: Sequence) -> list:
    m = expm(hat(conv, tau))
    q = s3.exp_wxyz(tau[:3]) if conv.rotation_form == "quaternion" else None
    return pose3.to_values(GROUP, conv, pose3.Pose(m, pose3.FORM_SE3, q))


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    pose = pose3.from_values(GROUP, conv, x)
    if pose.q is not None:
        phi, theta = s3.log_wxyz(pose.q)
    else:
        phi, theta = so3_log(project(pose.r))
    return phi + solve(v_matrix(phi), pose.t), theta


def adjoint(conv: Convention, x: Sequence) -> list:
    pose = pose3.from_values(GROUP, conv, x)
    return row_major(lie.adjoint(hat, vee, conv, DOF, pose.m, _inverse(pose).m))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    a = pose3.from_values(GROUP, conv, x)
    b = pose3.from_values(GROUP, conv, y)
    q = quat.product(a.q, b.q) if a.q is not None else None
    return pose3.to_values(GROUP, conv, pose3.Pose(matmul(a.m, b.m), a.form, q))


def _inverse(pose: pose3.Pose) -> pose3.Pose:
    rt = transpose(pose.r)
    q = quat.conjugate(pose.q) if pose.q is not None else None
    t = [-c for c in matvec(rt, pose.t)]
    return pose3.make(rt, t, 1, pose.form, q)


def inverse(conv: Convention, x: Sequence) -> list:
    return pose3.to_values(GROUP, conv, _inverse(pose3.from_values(GROUP, conv, x)))


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    pose = pose3.from_values(GROUP, conv, x)
    return [a + b for a, b in zip(matvec(pose.r, [mpmath.mpf(c) for c in p]), pose.t)]


def V(conv: Convention, tau: Sequence) -> list:
    return row_major(v_matrix(tau[:3]))


def V_inv(conv: Convention, tau: Sequence) -> list:
    return row_major(matrices.inverse(v_matrix(tau[:3])))
