"""SO(2) on Arb balls. Tangent θ; element the 2×2 rotation matrix, row-major.

exp      ``reference.symbolic.so2.FORMS["exp"]``: cos θ I + A Φ with Φ = θJ, J = [[0, −1],
         [1, 0]] (coefficients at |θ|); ``GENERIC`` has expm(θJ)
log      θ = atan2(Q₁₀, Q₀₀) ∈ (−π, π] of the orthogonal polar factor Q of the input
jl, ...  ad = 0, so all four are [1]; adjoint [1] (the group is abelian): computed from the
         definitions all the same
compose  R₁R₂; inverse Rᵀ; act R p (exact input)
"""

from __future__ import annotations

from flint import arb, arb_mat

from reference.precise import algebra, coeffs, formeval
from reference.precise import linalg as la
from reference.precise.layout import Context, near_pi
from reference.symbolic import so2 as sym


def hat(tau) -> arb_mat:
    return arb_mat(2, 2, [0, -tau[0], tau[0], 0])


def vee(m: arb_mat) -> list[arb]:
    return [m[1, 0]]


ALGEBRA = algebra.Algebra(1, hat, vee)


def angle_of(m: arb_mat, dtype: str) -> tuple[arb, bool]:
    """Principal angle of the polar factor of a 2×2 block (det > 0) and the branch-cut flag."""
    q = la.polar_factor(m)
    if not m.det() > 0 and la.det_sign(m) <= 0:  # the exact sign where the ball is unsure
        raise la.NotInGroup("rotation block has det ≤ 0 (a reflection, not a rotation)")
    if q[0, 0] < 0:
        la.sign(q[1, 0])  # the two sides of ±π are different answers: wait until decided
    theta = arb.atan2(q[1, 0], q[0, 0])
    return theta, near_pi(abs(theta), dtype)


def _m(flat) -> arb_mat:
    return la.mat(2, 2, flat)


def closed_form(key: str, theta: arb) -> arb_mat:
    form = sym.FORMS[key]
    names = formeval.coefficient_names(form)
    co = dict(zip(names, coeffs.at(names, abs(theta))))
    p = hat([theta])
    return formeval.matrix(form, co, {"Phi": p, "PhiT": p.transpose()}, 2)


def exp(args, cx: Context):
    return la.flat(closed_form("exp", args[0][0])), False


def generic_exp(args, cx: Context):
    return la.flat(algebra.expm(hat(args[0]))), False


def log(args, cx: Context):
    theta, cut = angle_of(_m(args[0]), cx.dtype)
    return [theta], cut


def _jac(sign: int, inv: bool):
    def fn(args, cx: Context):
        tau = args[0] if sign > 0 else [-x for x in args[0]]
        j = algebra.left_jacobian(ALGEBRA, tau)
        return la.flat(algebra.inverse(j) if inv else j), False
    return fn


def adjoint(args, cx: Context):
    r = _m(args[0])
    return la.flat(algebra.adjoint(ALGEBRA, r, r.transpose())), False


def compose(args, cx: Context):
    return la.flat(_m(args[0]) * _m(args[1])), False


def inverse(args, cx: Context):
    return la.flat(_m(args[0]).transpose()), False


def act(args, cx: Context):
    return la.flat(_m(args[0]) * la.col(args[1])), False


GENERIC = {"exp": generic_exp}

OPS = algebra.with_derived_ops({
    "exp": exp, "log": log, "jl": _jac(1, False), "jr": _jac(-1, False),
    "jl_inv": _jac(1, True), "jr_inv": _jac(-1, True), "adjoint": adjoint,
    "compose": compose, "inverse": inverse, "act": act,
})
