"""Sim(3): tangent [φ, ρ, λ] (note order), s = exp(λ), in either matrix form.

Form ``R_t_sinv``: element [R t; 0 s⁻¹], algebra [φ^ ρ; 0 −λ]. Form ``sR_t_1``: element
[sR t; 0 1], algebra [φ^ + λI ρ; 0 0]. Stored as the 4×4 matrix (16) or as [q, t, s] (8), t
being the top-right column of the convention's matrix form.

Exp(τ) = expm(τ^) (in quaternion form q = Exp_S³(φ), s = e^λ and t from the same expm);
Log(X) = [φ, W⁻¹ t, λ] with φ the principal log of the polar factor of the rotation block,
λ = log s (s as read in ``pose3``) and W = W(φ, λ) the top-right block of expm([[A, I], [0, B]])
for the algebra's diagonal blocks A and B (so that expm([A ρ; 0 B]) has top-right W ρ);
compose (X·Y; in quaternion form q₁ q₂ with t and s read off the same matrix product),
inverse ([R t; 0 s⁻¹]⁻¹ = [Rᵀ, −s Rᵀt; 0 s], [sR t; 0 1]⁻¹ = [Rᵀ/s, −Rᵀt/s; 0 1], q* in
quaternion form), act (X·[p; 1] dehomogenised) and Ad(X) σ = (X σ^ X⁻¹)^∨ (X⁻¹ by that
formula) apply the group formula to the exact input, R = R(q/‖q‖) in quaternion form.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie, matrices, pose3, s3
from reference.precise.mp import quaternion as quat
from reference.precise.mp.matrices import (
    expm,
    eye,
    matmul,
    matmul_exact,
    matvec,
    phi1_block,
    row_major,
    scale,
    solve,
    transpose,
)
from reference.precise.mp.rotation import project, skew, so3_log

DOF = 7
GROUP = "Sim3"


def hat(conv: Convention, tau: Sequence) -> list:
    zero = mpmath.mpf(0)
    lam = mpmath.mpf(tau[6])
    top = skew(tau[:3])
    if conv.sim3_matrix == "sR_t_1":
        top = [[x + (lam if i == j else 0) for j, x in enumerate(row)] for i, row in enumerate(top)]
        corner = zero
    else:
        corner = -lam
    return [top[i] + [mpmath.mpf(tau[3 + i])] for i in range(3)] + [[zero, zero, zero, corner]]


def vee(conv: Convention, m: list) -> list:
    """The coordinates read off the entries that hold them: φ from (m₂₁, m₀₂, m₁₀), ρ from the
    last column, λ from m₀₀ ([φ^ + λI ρ; 0 0]) or −m₃₃ ([φ^ ρ; 0 −λ]). On the algebra this is
    the inverse of ``hat``; off it (X σ^ X⁻¹ for an X not exactly in the group) it is the
    reading that defines Ad there."""
    lam = m[0][0] if conv.sim3_matrix == "sR_t_1" else -m[3][3]
    return [m[2][1], m[0][2], m[1][0], m[0][3], m[1][3], m[2][3], lam]


def w_matrix(conv: Convention, phi: Sequence, lam) -> list:
    """W(φ, λ): the translation part of Exp([φ, ρ, λ]) is W ρ."""
    a = skew(phi)
    if conv.sim3_matrix == "sR_t_1":
        return phi1_block([[x + (lam if i == j else 0) for j, x in enumerate(row)]
                           for i, row in enumerate(a)])
    return phi1_block(a, scale(-lam, eye(3)))


def exp(conv: Convention, tau: Sequence) -> list:
    m = expm(hat(conv, tau))
    form = conv.sim3_matrix
    if conv.rotation_form == "quaternion":
        pose = pose3.Pose(m, form, s3.exp_wxyz(tau[:3]))
        return pose3.to_values(GROUP, conv, pose, s=mpmath.exp(tau[6]))
    return row_major(m)


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    pose = pose3.from_values(GROUP, conv, x)
    if pose.q is not None:
        phi, theta = s3.log_wxyz(pose.q)
    else:
        phi, theta = so3_log(project(pose.top_left))  # the polar factor of sR is R
    lam = pose.log_s
    return phi + solve(w_matrix(conv, phi, lam), pose.t) + [lam], theta


def adjoint(conv: Convention, x: Sequence) -> list:
    pose = pose3.from_values(GROUP, conv, x)
    if pose.form == "sR_t_1" and pose.q is not None:
        # Y = (n/s)·X = [R̃, t n/s; 0, n/s] with R̃ = n R exact (n = |q|²), and
        # Y⁻¹ = n⁻² [R̃ᵀ, −R̃ᵀt; 0, s n]: R̃ A R̃ᵀ is exact, so the reading of λ stays exact
        rq = quat.rotation_matrix_scaled(pose.q)
        n = _exact_norm2(pose.q)
        s = pose.s
        y = [rq[i] + [pose.t[i] * n / s] for i in range(3)] + [[mpmath.mpf(0)] * 3 + [n / s]]
        rqt = transpose(rq)
        t = [-row[0] for row in matmul_exact(rqt, [[c] for c in pose.t])]
        z = [rqt[i] + [t[i]] for i in range(3)] + [[mpmath.mpf(0)] * 3 + [s * n]]
        return row_major(lie.adjoint(hat, vee, conv, DOF, y, z, 1 / n ** 2))
    if pose.form == "sR_t_1":
        # X⁻¹ = s⁻² [Mᵀ, −Mᵀt; 0, s²] (M = sR): the bracket is exact and s⁻² applied last
        m = pose.top_left
        mt = transpose(m)
        t = [-row[0] for row in matmul_exact(mt, [[c] for c in pose.t])]
        z = [mt[i] + [t[i]] for i in range(3)] + [[mpmath.mpf(0)] * 3 + [pose.s ** 2]]
        return row_major(lie.adjoint(hat, vee, conv, DOF, pose.m, z, 1 / pose.s ** 2))
    return row_major(lie.adjoint(hat, vee, conv, DOF, pose.m, _inverse(pose)[0].m))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    a = pose3.from_values(GROUP, conv, x)
    b = pose3.from_values(GROUP, conv, y)
    pose = pose3.Pose(matmul(a.m, b.m), a.form, None)
    if a.q is None:
        return pose3.to_values(GROUP, conv, pose)
    pose.q = quat.product(a.q, b.q)
    return pose3.to_values(GROUP, conv, pose, s=a.s * b.s)


def _exact_norm2(q: Sequence) -> mpmath.mpf:
    total = mpmath.mpf(0)
    for c in q:
        total = mpmath.fadd(total, mpmath.fmul(c, c, exact=True), exact=True)
    return total


def _inverse(pose: pose3.Pose) -> tuple[pose3.Pose, mpmath.mpf]:
    s = pose.s
    rt = transpose(pose.r)
    q = quat.conjugate(pose.q) if pose.q is not None else None
    if pose.form == "sR_t_1":  # [sR t; 0 1]⁻¹ = [Rᵀ/s, −Rᵀt/s; 0 1]
        t = [-c / s for c in matvec(rt, pose.t)]
    else:  # [R t; 0 s⁻¹]⁻¹ = [Rᵀ, −s Rᵀt; 0 s]
        t = [-c * s for c in matvec(rt, pose.t)]
    return pose3.make(rt, t, 1 / s, pose.form, q), 1 / s


def inverse(conv: Convention, x: Sequence) -> list:
    inv, s = _inverse(pose3.from_values(GROUP, conv, x))
    return pose3.to_values(GROUP, conv, inv, s=s)


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    """X · p on homogeneous coordinates: (Rp + t)·s for [R t; 0 s⁻¹], sRp + t for [sR t; 0 1]."""
    pose = pose3.from_values(GROUP, conv, x)
    y = [a + b for a, b in zip(matvec(pose.top_left, [mpmath.mpf(c) for c in p]), pose.t)]
    return [c / pose.m[3][3] for c in y]


def V(conv: Convention, tau: Sequence) -> list:
    return row_major(w_matrix(conv, tau[:3], mpmath.mpf(tau[6])))


def V_inv(conv: Convention, tau: Sequence) -> list:
    return row_major(matrices.inverse(w_matrix(conv, tau[:3], mpmath.mpf(tau[6]))))
