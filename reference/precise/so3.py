"""SO(3) on Arb balls. Tangent φ (rotation vector, θ = ‖φ‖); element the 3×3 matrix, row-major.

exp, jl, jr, jl_inv, jr_inv
           the derived closed forms ``reference.symbolic.so3.FORMS`` (R = I + AΦ + BΦ², …), the
           coefficients from ``reference.precise.coeffs`` (series with a Cauchy tail near 0);
           ``GENERIC`` holds the same ops from the definitions (expm(φ^), Σ (±ad φ)ⁿ/(n+1)! and
           certified inverses), used by the tests as a second, independent path
log        principal Log of the orthogonal polar factor Q of the input matrix: θ = atan2(s, c)
           with c = (tr Q − 1)/2 (tr R = 1 + 2 cos θ, ``trace_of_exp``) and s = ‖(Q − Qᵀ)^∨‖/2;
           away from π (c > −1/2) ``LOG["phi"]``: Φ = log_R (Q − Qᵀ); near π ``LOG["uuT"]``:
           uuᵀ = near_pi_sym (Q + Qᵀ) + near_pi_I I, u from its largest diagonal entry's
           column, with the sign of u·(Q − Qᵀ)^∨, and φ = θu
adjoint    Ad(R) σ = (R σ^ Rᵀ)^∨ for the exact input (= R when R is orthogonal)
compose    R₁R₂; inverse Rᵀ; act R p (exact input, no projection)
to_quaternion    the unit quaternion of Q with w ≥ 0: S³ Exp of Log(Q)
from_axis_angle  Exp(θ u/‖u‖), the axis normalised exactly; to_axis_angle [φ/θ, θ] of Log
                 (θ = ‖φ‖; [eₓ, 0] at φ = 0 exactly)
from_quaternion  R(q/‖q‖), column j = u ⊗ e_j ⊗ ū
from_euler_<seq>, to_euler_<seq>  ``reference.precise.euler``
"""

from __future__ import annotations

from collections.abc import Sequence

from flint import arb, arb_mat

from reference.precise import algebra, coeffs, formeval, fused
from reference.precise import euler as _euler
from reference.precise import linalg as la
from reference.precise.layout import Context, near_pi, quat_in, quat_out
from reference.symbolic import so3 as sym

ALGEBRA = algebra.Algebra(3, la.skew, la.vee3)


def rotation_matrix(flat: Sequence[arb]) -> arb_mat:
    return la.mat(3, 3, flat)


def project(m: arb_mat, scale: arb | None = None) -> arb_mat:
    """The rotation Log is taken of: the orthogonal polar factor (of m/scale), which must
    have det +1."""
    q = la.polar_factor(m, scale)
    if not m.det() > 0 and la.det_sign(m) <= 0:  # the exact sign where the ball is unsure
        raise la.NotInGroup("rotation block has det ≤ 0 (a reflection, not a rotation)")
    return q


def log_rotation(q: arb_mat, dtype: str, *, symmetric: bool = False) -> tuple[list[arb], bool]:
    """Principal Log of an orthogonal Q (ball); also whether θ is on the branch cut.

    ``symmetric``: the exact input block was exactly symmetric, so its polar factor Q is too
    (M = UΛUᵀ gives Q = U sign(Λ) Uᵀ) and Q − Qᵀ = 0 exactly, though its ball is not exact: θ
    is exactly 0 (Q = I) or exactly π, where both signs of the axis are the principal Log."""
    c = (q[0, 0] + q[1, 1] + q[2, 2] - 1) / 2
    if symmetric:
        if c.mid() > -0.5:
            return [arb(0), arb(0), arb(0)], False
        theta = arb.pi()
        return [theta * x for x in pi_axis(q, theta)], True
    minus = q - q.transpose()
    d = la.vee3(minus)  # 2 sin θ · u
    n = _norm_at_least_zero(d)
    if not n > 0 and c < 0:  # atan2 of a y-ball reaching 0 at x < 0 would span ±π
        theta = arb.pi() - arb.atan2(n / 2, -c)
    else:
        theta = arb.atan2(n / 2, c)
    cut = near_pi(theta, dtype)
    if c.mid() > -0.5:
        if all(x.is_zero() for x in d):
            return [arb(0), arb(0), arb(0)], False
        form = sym.LOG["phi"]
        co = dict(zip(formeval.coefficient_names(form),
                      coeffs.at(formeval.coefficient_names(form), theta)))
        return la.vee3(formeval.matrix(form, co, {"R_minus_RT": minus}, 3)), cut
    # near π, log_R = θ/(2 sin θ) blows up: take the axis from the symmetric part instead
    u = pi_axis(q, theta)
    try:
        flip = la.sign(la.dot(u, d)) < 0
    except la.Undetermined:
        # d = (Q − Qᵀ)^∨ not known to be off 0 at any precision: Q a half-turn exactly (the
        # polar factor of X⁻¹·(X·H), say, for H a half-turn), which no test of the input
        # itself shows; on the cut both signs are the principal Log: u as pi_axis gives it
        if not cut:
            raise
        flip = False
    if flip:
        u = [-x for x in u]
    return [theta * x for x in u], cut


def _norm_at_least_zero(v: Sequence[arb]) -> arb:
    """‖v‖ where the balls of v may contain 0: the enclosure [0, √(upper bound of ‖v‖²)] when
    the ball of ‖v‖² reaches below 0 (its square root would be NaN), else ‖v‖ itself. Only a Q
    that is a half-turn within its ball has such a d (see ``log_rotation``)."""
    n2 = la.dot(v, v)
    if n2 > 0 or n2.is_zero():
        return n2.sqrt()
    top = n2.upper().sqrt()
    return arb(top / 2, top / 2)


def pi_axis(q: arb_mat, theta: arb) -> list[arb]:
    """The unit axis u of Q near θ = π up to sign, from ``LOG["uuT"]``: uuᵀ = near_pi_sym
    (Q + Qᵀ) + near_pi_I I, u from the column of its largest diagonal entry (u_k > 0)."""
    form = sym.LOG["uuT"]
    names = formeval.coefficient_names(form)
    co = dict(zip(names, coeffs.at(names, theta)))
    uu = formeval.matrix(form, co, {"R_plus_RT": q + q.transpose()}, 3)
    diag = [float(uu[i, i].mid()) for i in range(3)]
    k = diag.index(max(diag))
    uk = uu[k, k].sqrt()
    return [uk if j == k else uu[j, k] / uk for j in range(3)]


def principal_log(m: arb_mat, dtype: str, scale: arb | None = None) -> tuple[list[arb], bool]:
    """Log of the polar factor of the exact input block ``m`` (of m/scale): the Log every
    matrix-form op uses, with the exactly symmetric case decided on the input itself."""
    return log_rotation(project(m, scale), dtype, symmetric=la.exactly_symmetric(m))


def closed_entries(key: str, phi: Sequence[arb]) -> list[arb]:
    """``reference.symbolic.so3.FORMS[key]`` at φ, row by row (one compiled program,
    ``reference.precise.fused``; its coefficients by ``coeffs.at``)."""
    return fused.entries(_FORMS[key][0], phi, la.norm(phi))


def closed_form(key: str, phi: Sequence[arb]) -> arb_mat:
    """``closed_entries`` as a matrix."""
    return la.mat(3, 3, closed_entries(key, phi))


def matrix_form(key: str, phi: Sequence[arb]) -> arb_mat:
    """The same form evaluated by ``formeval`` (matrices and their products; a second
    evaluation order, for the tests)."""
    form, names, used = _FORMS[key]
    co = dict(zip(names, coeffs.at(names, la.norm(phi))))
    p = la.skew(phi)
    mats = {"Phi": p}
    if "PhiT" in used:
        mats["PhiT"] = p.transpose()
    if "phiphiT" in used:
        mats["phiphiT"] = la.col(phi) * la.col(phi).transpose()
    return formeval.matrix(form, co, mats, 3)


_FORMS = {k: (f, formeval.coefficient_names(f), formeval.matrix_names(f))
          for k, f in sym.FORMS.items()}


def _form_op(key: str):
    def fn(args, cx: Context):
        return closed_entries(key, args[0]), False
    fn.__name__ = key
    return fn


def exp(args, cx: Context):
    (phi,) = args
    return la.flat(algebra.expm(ALGEBRA.hat(phi))), False


def log(args, cx: Context):
    (r,) = args
    return principal_log(rotation_matrix(r), cx.dtype)


def jl(args, cx: Context):
    return la.flat(algebra.left_jacobian(ALGEBRA, args[0])), False


def jr(args, cx: Context):
    return la.flat(algebra.right_jacobian(ALGEBRA, args[0])), False


def jl_inv(args, cx: Context):
    return la.flat(algebra.inverse(algebra.left_jacobian(ALGEBRA, args[0]))), False


def jr_inv(args, cx: Context):
    return la.flat(algebra.inverse(algebra.right_jacobian(ALGEBRA, args[0]))), False


def adjoint(args, cx: Context):
    r = rotation_matrix(args[0])
    return la.flat(algebra.adjoint(ALGEBRA, r, r.transpose())), False


def compose(args, cx: Context):
    return la.flat(rotation_matrix(args[0]) * rotation_matrix(args[1])), False


def inverse(args, cx: Context):
    return la.flat(rotation_matrix(args[0]).transpose()), False


def act(args, cx: Context):
    return la.flat(rotation_matrix(args[0]) * la.col(args[1])), False


def to_quaternion(args, cx: Context):
    from reference.precise import s3

    m = rotation_matrix(args[0])
    q = project(m)
    symmetric = la.exactly_symmetric(m)
    if symmetric and not (q[0, 0] + q[1, 1] + q[2, 2] + 1).mid() > 0:
        # θ = π exactly: q = (cos π/2, sin(π/2) u) = (0, u) exactly, either sign
        return quat_out(cx.conv, [arb(0)] + pi_axis(q, arb.pi())), True
    phi, cut = log_rotation(q, cx.dtype, symmetric=symmetric)
    return quat_out(cx.conv, s3.exp_quaternion(phi)), cut


def from_axis_angle(args, cx: Context):
    """Exp(θ u/‖u‖) with the axis normalised exactly (a zero axis is no rotation axis)."""
    return exp([axis_times_angle(args)], cx)[0], False


def axis_times_angle(args) -> list[arb]:
    u, (theta,) = args
    n = la.norm(u)
    if n.is_zero():
        raise la.NotInGroup("the rotation axis is zero")
    return [theta * x / n for x in u]


def axis_angle_of(phi: Sequence[arb]) -> list[arb]:
    """[u, θ] of a rotation vector: θ = ‖φ‖, u = φ/θ; at φ = 0 exactly [eₓ, 0]."""
    if all(x.is_zero() for x in phi):
        return [arb(1), arb(0), arb(0), arb(0)]
    theta = _norm_at_least_zero(phi)
    return [x / theta for x in phi] + [theta]


def to_axis_angle(args, cx: Context):
    phi, cut = log(args, cx)
    return axis_angle_of(phi), cut


def from_quaternion(args, cx: Context):
    return la.flat(la.rotation_of_quaternion(quat_in(cx.conv, args[0]))), False


GENERIC = {
    "exp": exp, "jl": jl, "jr": jr, "jl_inv": jl_inv, "jr_inv": jr_inv,
}
"""The tangent ops straight from their definitions (expm, Σ adⁿ/(n+1)!, inverses)."""

OPS = algebra.with_derived_ops({
    **{k: _form_op(k) for k in ("exp", "jl", "jr", "jl_inv", "jr_inv")},
    "log": log, "adjoint": adjoint, "compose": compose, "inverse": inverse, "act": act,
    "to_quaternion": to_quaternion, "from_quaternion": from_quaternion,
    "from_axis_angle": from_axis_angle, "to_axis_angle": to_axis_angle,
})
OPS.update(_euler.OPS)
