"""SE(3) on Arb balls. Tangent [φ, ρ] internally (the convention may put ρ first); element the
4×4 matrix [R t; 0 1] row-major, or [q, t] (rotation_form = quaternion).

exp      R = SO(3)'s Exp, t = V ρ; in quaternion form q = S³ Exp(φ)
log      φ = Log of the polar factor of R (matrix form) or S³ Log of q (w ≥ 0), ρ = V⁻¹ t
V        V(φ) = J_l(φ) of SO(3), the block that multiplies ρ; V_inv its inverse
jl, ...  the block forms [[J, 0], [Q, J]], [[J⁻¹, 0], [−J⁻¹QJ⁻¹, J⁻¹]] (and the right ones)

All closed forms are ``reference.symbolic.se3.FORMS`` (coefficients A…E and Q00, Q11, Q21);
``GENERIC`` holds exp, V, V_inv and the Jacobians from the definitions (expm of the algebra
matrix, Σ (±ad τ)ⁿ/(n+1)!, certified inverses) as a second path for the tests.
adjoint  Ad(X) σ = (X σ^ X⁻¹)^∨ with X⁻¹ = [Rᵀ, −Rᵀt; 0, 1] (R = R(q/‖q‖) in quaternion form)
compose  X·Y of [R t; 0 1] (the bottom rows as given are ignored, as by every op);
         quaternion form [q₁ ⊗ q₂, R(q₁)t₂ + t₁]
inverse  [Rᵀ, −Rᵀt]; quaternion form [q̄, −R(q)ᵀt]
act      R p + t
"""

from __future__ import annotations

from collections.abc import Sequence

from flint import arb, arb_mat

from reference.precise import algebra, coeffs, formeval, fused, s3, so3
from reference.precise import linalg as la
from reference.precise.layout import (
    Context,
    jacobian_out,
    quat_in,
    quat_out,
    tangent_in,
    tangent_out,
)
from reference.symbolic import se3 as sym
from reference.symbolic.forms import BlockForm

GROUP = "SE3"


def hat(tau) -> arb_mat:
    m = arb_mat(4, 4)
    phi = la.skew(tau[:3])
    for i in range(3):
        for j in range(3):
            m[i, j] = phi[i, j]
        m[i, 3] = tau[3 + i]
    return m


def vee(m: arb_mat) -> list[arb]:
    return [m[2, 1], m[0, 2], m[1, 0], m[0, 3], m[1, 3], m[2, 3]]


ALGEBRA = algebra.Algebra(6, hat, vee)


def homogeneous(r: arb_mat, t: Sequence[arb], corner) -> arb_mat:
    """[r t; 0 corner] for a 3×3 block r."""
    m = arb_mat(4, 4)
    for i in range(3):
        for j in range(3):
            m[i, j] = r[i, j]
        m[i, 3] = t[i]
    m[3, 3] = corner
    return m


def parts(flat: Sequence[arb], cx: Context) -> tuple[arb_mat, list[arb], list[arb] | None]:
    """(rotation block, t, q) of an element; q (wxyz) only in quaternion form."""
    if cx.conv.rotation_form == "quaternion":
        q = quat_in(cx.conv, flat[:4])
        return la.rotation_of_quaternion(q), list(flat[4:7]), q
    x = la.mat(4, 4, flat)
    return la.sub(x, 0, 0, 3, 3), [x[i, 3] for i in range(3)], None


def matrix(flat: Sequence[arb], cx: Context) -> arb_mat:
    r, t, _ = parts(flat, cx)
    return homogeneous(r, t, 1)


def rotation_log(r: arb_mat, q, dtype: str) -> tuple[list[arb], bool]:
    if q is not None:
        return s3.log_quaternion(q, dtype)
    return so3.principal_log(r, dtype)


def closed_form(key: str, tau: Sequence[arb]) -> arb_mat:
    """``reference.symbolic.se3.FORMS[key]`` at an internal-order tangent (one compiled
    program, ``reference.precise.fused``; its coefficients by ``coeffs.at``)."""
    form = sym.FORMS[key]
    values = coeffs.at(formeval.coefficient_names(form), la.norm(tau[:3]))
    tangent = tau[:6] if fused.uses_rho(form) else tau[:3]
    sizes = sym.TANGENT_BLOCKS if isinstance(form, BlockForm) else (3,)
    return fused.matrix(form, tangent, values, sizes)


def exp(args, cx: Context):
    tau = tangent_in(GROUP, cx.conv, args[0])
    t = la.flat(closed_form("V", tau) * la.col(tau[3:6]))
    if cx.conv.rotation_form == "quaternion":
        return quat_out(cx.conv, s3.exp_quaternion(tau[:3])) + t, False
    return la.flat(homogeneous(so3.closed_form("exp", tau[:3]), t, 1)), False


def log(args, cx: Context):
    r, t, q = parts(args[0], cx)
    phi, cut = rotation_log(r, q, cx.dtype)
    rho = closed_form("V_inv", phi + [arb(0)] * 3) * la.col(t)
    return tangent_out(GROUP, cx.conv, phi + la.flat(rho)), cut


def _form_op(key: str):
    def fn(args, cx: Context):
        m = closed_form(key, tangent_in(GROUP, cx.conv, args[0]))
        if key in ("V", "V_inv"):
            return la.flat(m), False
        return jacobian_out(GROUP, cx.conv, m), False
    fn.__name__ = key
    return fn


def generic_exp(args, cx: Context):
    tau = tangent_in(GROUP, cx.conv, args[0])
    e = algebra.expm(hat(tau))
    if cx.conv.rotation_form == "quaternion":
        q = s3.generic_exp_quaternion(tau[:3])
        return quat_out(cx.conv, q) + [e[i, 3] for i in range(3)], False
    return la.flat(e), False


def generic_V(args, cx: Context):
    phi = tangent_in(GROUP, cx.conv, args[0])[:3]
    return la.flat(algebra.left_jacobian(so3.ALGEBRA, phi)), False


def generic_V_inv(args, cx: Context):
    phi = tangent_in(GROUP, cx.conv, args[0])[:3]
    return la.flat(algebra.inverse(algebra.left_jacobian(so3.ALGEBRA, phi))), False


def _jac(sign: int, inv: bool):
    return algebra.jacobian_op(GROUP, lambda cx: ALGEBRA, sign, inv)


def _inverse_parts(r: arb_mat, t: Sequence[arb]) -> tuple[arb_mat, list[arb]]:
    rt = r.transpose()
    return rt, la.flat(rt * la.col(t) * -1)


def adjoint(args, cx: Context):
    r, t, _ = parts(args[0], cx)
    ri, ti = _inverse_parts(r, t)
    ad = algebra.adjoint(ALGEBRA, homogeneous(r, t, 1), homogeneous(ri, ti, 1))
    return jacobian_out(GROUP, cx.conv, ad), False


def compose(args, cx: Context):
    if cx.conv.rotation_form == "quaternion":
        r1, t1, q1 = parts(args[0], cx)
        _, t2, q2 = parts(args[1], cx)
        t = la.flat(r1 * la.col(t2))
        return quat_out(cx.conv, la.qmul(q1, q2)) + [a + b for a, b in zip(t, t1)], False
    return la.flat(matrix(args[0], cx) * matrix(args[1], cx)), False


def inverse(args, cx: Context):
    r, t, q = parts(args[0], cx)
    ri, ti = _inverse_parts(r, t)
    if q is not None:
        return quat_out(cx.conv, la.qconj(q)) + ti, False
    return la.flat(homogeneous(ri, ti, 1)), False


def act(args, cx: Context):
    r, t, _ = parts(args[0], cx)
    p = la.flat(r * la.col(args[1]))
    return [a + b for a, b in zip(p, t)], False


GENERIC = {
    "exp": generic_exp, "V": generic_V, "V_inv": generic_V_inv, "jl": _jac(1, False),
    "jr": _jac(-1, False), "jl_inv": _jac(1, True), "jr_inv": _jac(-1, True),
}
"""exp, V, V_inv and the Jacobians straight from their definitions."""

OPS = algebra.with_derived_ops({
    **{k: _form_op(k) for k in ("jl", "jr", "jl_inv", "jr_inv", "V", "V_inv")},
    "exp": exp, "log": log, "adjoint": adjoint, "compose": compose, "inverse": inverse,
    "act": act,
})
