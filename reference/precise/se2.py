"""SE(2) on Arb balls. Tangent [θ, ρx, ρy] internally (the convention may put ρ first);
element the 3×3 matrix [R t; 0 1], row-major.

exp      R = SO(2)'s Exp, t = V ρ
log      θ from the polar factor of the R block (see so2), ρ = V⁻¹ t
jl, ...  the block forms of ``reference.symbolic.se2.FORMS`` (evaluated at |θ|, Φ = θJ,
         Jρ = [−ρy, ρx]); ``GENERIC`` has exp, jl… from the definitions (expm of the algebra
         matrix, Σ (±ad τ)ⁿ/(n+1)! and certified inverses)
adjoint  Ad(X) σ = (X σ^ X⁻¹)^∨ with X⁻¹ = [Rᵀ, −Rᵀt; 0, 1]
compose  X·Y; inverse [Rᵀ, −Rᵀt; 0, 1]; act R p + t (exact input; every op reads only R
         and t, never the bottom row as given)
"""

from __future__ import annotations

from flint import arb, arb_mat

from reference.precise import algebra, coeffs, formeval, so2
from reference.precise import linalg as la
from reference.precise.layout import Context, jacobian_out, tangent_in, tangent_out
from reference.symbolic import se2 as sym

GROUP = "SE2"


def hat(tau) -> arb_mat:
    th, x, y = tau
    return arb_mat(3, 3, [0, -th, x, th, 0, y, 0, 0, 0])


def vee(m: arb_mat) -> list[arb]:
    return [m[1, 0], m[0, 2], m[1, 2]]


ALGEBRA = algebra.Algebra(3, hat, vee)


def _x(flat) -> arb_mat:
    """[R t; 0 1] from the flat element; its bottom row as given is ignored."""
    x = la.mat(3, 3, flat)
    x[2, 0], x[2, 1], x[2, 2] = arb(0), arb(0), arb(1)
    return x


def group_inverse(x: arb_mat) -> arb_mat:
    rt = la.sub(x, 0, 0, 2, 2).transpose()
    t = rt * la.sub(x, 0, 2, 2, 1) * -1
    return arb_mat(3, 3, [rt[0, 0], rt[0, 1], t[0, 0], rt[1, 0], rt[1, 1], t[1, 0], 0, 0, 1])


def closed_form(key: str, tau) -> arb_mat:
    form = sym.FORMS[key]
    theta, x, y = tau
    names = formeval.coefficient_names(form)
    co = dict(zip(names, coeffs.at(names, abs(theta))))
    p = so2.hat([theta])
    mats = {"Phi": p, "PhiT": p.transpose(), "Jrho": la.col([-y, x])}
    if hasattr(form, "rows"):
        return formeval.block_matrix(form, co, mats, sym.TANGENT_BLOCKS)
    return formeval.matrix(form, co, mats, 2)


def exp(args, cx: Context):
    tau = tangent_in(GROUP, cx.conv, args[0])
    r = closed_form("exp", tau)
    t = closed_form("V", tau) * la.col(tau[1:])
    zero, one = arb(0), arb(1)
    return [r[0, 0], r[0, 1], t[0, 0], r[1, 0], r[1, 1], t[1, 0], zero, zero, one], False


def generic_exp(args, cx: Context):
    return la.flat(algebra.expm(hat(tangent_in(GROUP, cx.conv, args[0])))), False


def log(args, cx: Context):
    x = _x(args[0])
    theta, cut = so2.angle_of(la.sub(x, 0, 0, 2, 2), cx.dtype)
    rho = closed_form("V_inv", [theta, arb(0), arb(0)]) * la.sub(x, 0, 2, 2, 1)
    return tangent_out(GROUP, cx.conv, [theta, rho[0, 0], rho[1, 0]]), cut


def _form_op(key: str):
    def fn(args, cx: Context):
        m = closed_form(key, tangent_in(GROUP, cx.conv, args[0]))
        return jacobian_out(GROUP, cx.conv, m), False
    fn.__name__ = key
    return fn


def _jac(sign: int, inv: bool):
    return algebra.jacobian_op(GROUP, lambda cx: ALGEBRA, sign, inv)


def adjoint(args, cx: Context):
    x = _x(args[0])
    return jacobian_out(GROUP, cx.conv, algebra.adjoint(ALGEBRA, x, group_inverse(x))), False


def compose(args, cx: Context):
    return la.flat(_x(args[0]) * _x(args[1])), False


def inverse(args, cx: Context):
    return la.flat(group_inverse(_x(args[0]))), False


def act(args, cx: Context):
    x = _x(args[0])
    p = la.sub(x, 0, 0, 2, 2) * la.col(args[1]) + la.sub(x, 0, 2, 2, 1)
    return la.flat(p), False


GENERIC = {
    "exp": generic_exp, "jl": _jac(1, False), "jr": _jac(-1, False), "jl_inv": _jac(1, True),
    "jr_inv": _jac(-1, True),
}

OPS = algebra.with_derived_ops({
    **{k: _form_op(k) for k in ("jl", "jr", "jl_inv", "jr_inv")},
    "exp": exp, "log": log, "adjoint": adjoint, "compose": compose, "inverse": inverse,
    "act": act,
})
