"""Sim(3) on Arb balls. Tangent [φ, ρ, λ] internally (the convention may put ρ first; λ is
last), s = exp(λ). Element, by the convention's matrix form:

``R_t_sinv``  [R t; 0 s⁻¹], algebra [[φ^, ρ], [0, −λ]] (the note's)
``sR_t_1``    [sR t; 0 1],  algebra [[φ^ + λI, ρ], [0, 0]]

or [q, t, s] (rotation_form = quaternion), meaning the same matrix of that form.

exp      R = SO(3)'s Exp, t = W ρ, s = e^λ (the corner e^−λ, or the block sR); quaternion form
         q = S³ Exp(φ)
log      scale first: s = 1/X₃₃ ([R t; 0 s⁻¹]), s = det(sR)^(1/3) ([sR t; 0 1]) or s as given;
         φ = Log of the polar factor of the rotation block (or S³ Log of q), λ = log s,
         ρ = W(φ, λ)⁻¹ t
V        W(φ, λ): t = W ρ in exp; V_inv its inverse
jl, ...  the 7×7 block forms [[J, 0, 0], [Q, M, −Hρ], [0, 0, 1]] and their inverses

Where |θ| > 2⁻⁶ and |λ| > 2⁻⁶ these are the closed forms ``reference.symbolic.sim3.FORMS``
with the (θ, λ) coefficients compiled (``coeffs.at2``). Nearer the removable lines θ = 0 or
λ = 0 (where no bivariate tail bound is wired in yet) and at them, the definitions are used
(``GENERIC``): expm of the algebra matrix, W as the top-right block of expm([[A, I], [0, cI]])
with A, c the blocks of the algebra matrix, Σ (±ad τ)ⁿ/(n+1)!, certified inverses.
adjoint  Ad(X) σ = (X σ^ X⁻¹)^∨, X⁻¹ by the group formula below
inverse  [R t; 0 a]⁻¹ = [Rᵀ, −Rᵀt/a; 0, 1/a]; [M t; 0 1]⁻¹ = [Mᵀ/s², −Mᵀt/s²; 0, 1]
         (M = sR, s³ = det M); quaternion form [q̄, t', 1/s] with the same t'
compose  X·Y of the matrices rebuilt from (block, t, s) (the bottom-left zeros as given are
         ignored, as by every op); quaternion form from the same matrix product
act      the dehomogenised X·[p; 1]: s(Rp + t) in [R t; 0 s⁻¹], sRp + t in [sR t; 0 1]
"""

from __future__ import annotations

from collections.abc import Sequence

from flint import arb, arb_mat, ctx

from reference.precise import algebra, coeffs, formeval, fused, s3, se3, so3, taylor
from reference.precise import linalg as la
from reference.precise.layout import (
    Context,
    jacobian_out,
    quat_in,
    quat_out,
    tangent_in,
    tangent_out,
)
from reference.symbolic import sim3 as sym

GROUP = "Sim3"


def _scaled(cx: Context) -> bool:
    return cx.conv.sim3_matrix == "sR_t_1"


def blocks(tau: Sequence[arb], scaled: bool) -> tuple[arb_mat, list[arb], arb]:
    """(A, ρ, c) of the algebra matrix [[A, ρ], [0, c]]."""
    phi, rho, lam = list(tau[:3]), list(tau[3:6]), tau[6]
    a = la.skew(phi)
    if scaled:
        return a + la.eye(3) * lam, rho, arb(0)
    return a, rho, -lam


def hat_of(scaled: bool):
    def hat(tau) -> arb_mat:
        a, rho, c = blocks(tau, scaled)
        return se3.homogeneous(a, rho, c)
    return hat


def vee_of(scaled: bool):
    def vee(m: arb_mat) -> list[arb]:
        lam = m[0, 0] if scaled else -m[3, 3]
        return [m[2, 1], m[0, 2], m[1, 0], m[0, 3], m[1, 3], m[2, 3], lam]
    return vee


ALGEBRAS = {s: algebra.Algebra(7, hat_of(s), vee_of(s)) for s in (False, True)}


def W(tau: Sequence[arb], scaled: bool) -> arb_mat:
    a, _, c = blocks(tau, scaled)
    return algebra.translation_block(a, c)


def parts(flat: Sequence[arb], cx: Context):
    """(block, t, s, q): block is R ([R t; 0 s⁻¹]) or sR ([sR t; 0 1]); q only in quaternion
    form, where the block is R(q/‖q‖) scaled as the matrix form says."""
    if cx.conv.rotation_form == "quaternion":
        q = quat_in(cx.conv, flat[:4])
        r = la.rotation_of_quaternion(q)
        s = flat[7]
        return (r * s if _scaled(cx) else r), list(flat[4:7]), s, q
    x = la.mat(4, 4, flat)
    m = la.sub(x, 0, 0, 3, 3)
    t = [x[i, 3] for i in range(3)]
    if _scaled(cx):
        d = m.det()
        if not d > 0:
            sign = la.det_sign(m)  # exact: a far block's tiny det may straddle 0 here
            if sign == 0:
                raise la.NotInGroup("sR block is singular (det = 0)")
            if sign < 0:
                raise la.NotInGroup("sR block has det ≤ 0")
            raise la.Undetermined("det of the sR block not decided at this precision")
        return m, t, d.root(3), None
    if not x[3, 3] > 0:
        raise la.NotInGroup(f"bottom-right entry s⁻¹ = {float(x[3, 3])} is not positive")
    return m, t, 1 / x[3, 3], None


def matrix(block: arb_mat, t: Sequence[arb], s: arb, cx: Context) -> arb_mat:
    return se3.homogeneous(block, t, 1 if _scaled(cx) else 1 / s)


def group_inverse(block: arb_mat, t: Sequence[arb], s: arb, cx: Context):
    """(block', t', s') of X⁻¹ by the group formula."""
    bt = block.transpose()
    if _scaled(cx):
        bi = bt * (1 / (s * s))
        return bi, la.flat(bi * la.col(t) * -1), 1 / s
    return bt, la.flat(bt * la.col(t) * (-s)), 1 / s


def _partition(names: Sequence[str]) -> tuple[list[str], list[str], list[str]]:
    """The coefficient names by their variables: (θ only, θ and λ, λ only)."""
    one = [n for n in names if coeffs.co.coefficient(n).variables == (coeffs.co.THETA,)]
    two = [n for n in names if n not in one]
    lam_names = [n for n in two if coeffs.co.coefficient(n).variables == (coeffs.co.LAM,)]
    both = [n for n in two if n not in lam_names]
    return one, both, lam_names


_FORMS = {k: (f, formeval.coefficient_names(f)) for k, f in sym.FORMS.items()}
_PARTS = {k: _partition(names) for k, (f, names) in _FORMS.items()}


def closed_ok(tau: Sequence[arb]) -> bool:
    """Are the closed (θ, λ) forms used at this tangent (see the module docstring)?"""
    theta = la.norm(tau[:3])
    return bool(abs(theta) > taylor.R_MAX and abs(tau[6]) > taylor.R_MAX)


def closed_form(key: str, tau: Sequence[arb], scaled: bool) -> arb_mat:
    """``reference.symbolic.sim3.FORMS[key]`` (``key@sR_t_1`` where that form differs): one
    compiled program (``reference.precise.fused``) on the closed (θ, λ) coefficients."""
    if scaled and f"{key}@sR_t_1" in _FORMS:
        key = f"{key}@sR_t_1"
    form, names = _FORMS[key]
    one, both, lam_names = _PARTS[key]
    phi, rho, lam = tau[:3], tau[3:6], tau[6]
    theta = la.norm(phi)
    co = dict(zip(one, coeffs.at(one, theta))) if one else {}
    if both:
        co.update(zip(both, coeffs.at2(both, theta, lam)))
    for n in lam_names:
        (co[n],) = coeffs.program2((n,))(theta, lam)
    values = [co[n] for n in names]
    tangent = list(phi) + list(rho) if fused.uses_rho(form) else phi
    sizes = sym.TANGENT_BLOCKS if isinstance(form, formeval.BlockForm) else (3,)
    return fused.matrix(form, tangent, values, sizes)


def generic_exp(args, cx: Context):
    tau = tangent_in(GROUP, cx.conv, args[0])
    e = algebra.expm(ALGEBRAS[_scaled(cx)].hat(tau))
    if cx.conv.rotation_form == "quaternion":
        q = s3.generic_exp_quaternion(tau[:3])
        return quat_out(cx.conv, q) + [e[i, 3] for i in range(3)] + [tau[6].exp()], False
    return la.flat(e), False


def exp(args, cx: Context):
    tau = tangent_in(GROUP, cx.conv, args[0])
    if not closed_ok(tau):
        return generic_exp(args, cx)
    scaled = _scaled(cx)
    t = la.flat(closed_form("V", tau, scaled) * la.col(tau[3:6]))
    s = tau[6].exp()
    if cx.conv.rotation_form == "quaternion":
        return quat_out(cx.conv, s3.exp_quaternion(tau[:3])) + t + [s], False
    r = so3.closed_form("exp", tau[:3])
    if scaled:
        return la.flat(se3.homogeneous(r * s, t, 1)), False
    return la.flat(se3.homogeneous(r, t, (-tau[6]).exp())), False


def log(args, cx: Context):
    block, t, s, q = parts(args[0], cx)
    if q is not None:
        if not s > 0:
            raise la.NotInGroup(f"scale s = {float(s)} is not positive")
        phi, cut = s3.log_quaternion(q, cx.dtype)
    else:
        phi, cut = so3.principal_log(block, cx.dtype, s if _scaled(cx) else None)
    lam = s.log()
    tau = phi + [arb(0)] * 3 + [lam]
    if closed_ok(tau):
        w_inv = closed_form("V_inv", tau, _scaled(cx))
    else:
        w_inv = algebra.inverse(W(tau, _scaled(cx)))
    rho = w_inv * la.col(t)
    return tangent_out(GROUP, cx.conv, phi + la.flat(rho) + [lam]), cut


def V(args, cx: Context):
    return la.flat(W(tangent_in(GROUP, cx.conv, args[0]), _scaled(cx))), False


def V_inv(args, cx: Context):
    w = W(tangent_in(GROUP, cx.conv, args[0]), _scaled(cx))
    return la.flat(algebra.inverse(w)), False


def _jac(sign: int, inv: bool):
    return algebra.jacobian_op(GROUP, lambda cx: ALGEBRAS[_scaled(cx)], sign, inv)


def adjoint(args, cx: Context):
    block, t, s, _ = parts(args[0], cx)
    x = matrix(block, t, s, cx)
    alg = ALGEBRAS[_scaled(cx)]
    if not _scaled(cx):
        xi = matrix(*group_inverse(block, t, s, cx), cx)
        return jacobian_out(GROUP, cx.conv, algebra.adjoint(alg, x, xi)), False
    # X⁻¹ = Y/s² with Y = [Mᵀ, −Mᵀt; 0, s²]: form X E Y exactly where the input is exact, then
    # divide, so that entries that vanish identically (the λ-row of the φ-columns, (M Φ Mᵀ)₀₀)
    # are exact zeros rather than tiny balls
    mt = block.transpose()
    y = se3.homogeneous(mt, la.flat(mt * la.col(t) * -1), s * s)
    saved = ctx.prec
    if all(v.is_exact() for v in x.entries()):
        ctx.prec = max(saved, min(2 * la._exact_bits(x.entries()), 3 * la.EXACT_BITS))
    try:
        ad = algebra.adjoint(alg, x, y)
    finally:
        ctx.prec = saved
    ad = arb_mat(7, 7, [+v for v in ad.entries()]) * (1 / (s * s))
    return jacobian_out(GROUP, cx.conv, ad), False


def _element_out(block, t, s, q, cx: Context) -> list[arb]:
    if q is not None:
        return quat_out(cx.conv, q) + list(t) + [s]
    return la.flat(matrix(block, t, s, cx))


def compose(args, cx: Context):
    b1, t1, s1, q1 = parts(args[0], cx)
    b2, t2, s2, q2 = parts(args[1], cx)
    x = matrix(b1, t1, s1, cx) * matrix(b2, t2, s2, cx)
    if q1 is None:
        return la.flat(x), False
    t = [x[i, 3] for i in range(3)]
    return _element_out(None, t, s1 * s2, la.qmul(q1, q2), cx), False


def inverse(args, cx: Context):
    block, t, s, q = parts(args[0], cx)
    if q is None:
        return la.flat(matrix(*group_inverse(block, t, s, cx), cx)), False
    _, ti, si = group_inverse(block, t, s, cx)
    return _element_out(None, ti, si, la.qconj(q), cx), False


def act(args, cx: Context):
    block, t, s, _ = parts(args[0], cx)
    p = la.flat(block * la.col(args[1]))
    if _scaled(cx):
        return [a + b for a, b in zip(p, t)], False
    return [(a + b) * s for a, b in zip(p, t)], False


def _hybrid(key: str, generic):
    def fn(args, cx: Context):
        tau = tangent_in(GROUP, cx.conv, args[0])
        if not closed_ok(tau):
            return generic(args, cx)
        m = closed_form(key, tau, _scaled(cx))
        if key in ("V", "V_inv"):
            return la.flat(m), False
        return jacobian_out(GROUP, cx.conv, m), False
    fn.__name__ = key
    return fn


GENERIC = {
    "exp": generic_exp, "V": V, "V_inv": V_inv, "jl": _jac(1, False), "jr": _jac(-1, False),
    "jl_inv": _jac(1, True), "jr_inv": _jac(-1, True),
}
"""exp, V, V_inv and the Jacobians straight from their definitions."""

OPS = algebra.with_derived_ops({
    **{k: _hybrid(k, GENERIC[k]) for k in ("V", "V_inv", "jl", "jr", "jl_inv", "jr_inv")},
    "exp": exp, "log": log, "adjoint": adjoint, "compose": compose, "inverse": inverse,
    "act": act,
})
