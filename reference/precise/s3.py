"""Unit quaternions S³ on Arb balls. Tangent φ, the rotation vector (the quaternion's half
angle is θ/2); element q in the convention's order.

exp        ``reference.symbolic.s3.FORMS["exp"]``: [q_w, q_v φ] (cos(θ/2), sin(θ/2)/θ);
           ``GENERIC_EXP`` is exp of the pure quaternion (0, φ/2) from the definition, the first
           column of expm(L(0, φ/2)) with L(p) the matrix of q ↦ p ⊗ q
log        q is first normalised exactly, then the representative with w ≥ 0 is taken (q and −q
           are one rotation), so ‖φ‖ ≤ π: θ = 2 atan2(‖v‖, w) and ``LOG["phi"]``: φ = q_log v.
           At w = 0 (θ = π) both signs are valid: branch cut
jl, ...    those of SO(3) (the tangent is the same rotation vector)
adjoint    R(q/‖q‖), the rotation acting on the rotation vector
compose    q₁ ⊗ q₂ of the exact inputs; inverse the conjugate q̄; act R(q/‖q‖) p
slerp      q₀ ⊗ (cos tΩ, sin tΩ u) from q₀⁻¹q₁ ∝ (cos Ω, sin Ω u), Ω ∈ [0, π], no sign flip
           (``interpolate``, from ``algebra.manifold_ops``, is the shortest arc)
from_axis_angle, to_axis_angle  those of SO(3) on this group's exp and log
"""

from __future__ import annotations

from collections.abc import Sequence

from flint import arb, arb_mat

from reference.precise import algebra, coeffs, formeval, fused, so3
from reference.precise import linalg as la
from reference.precise.layout import Context, near_pi, quat_in, quat_out
from reference.symbolic import s3 as sym


def left_matrix(p: Sequence[arb]) -> arb_mat:
    cols = []
    for j in range(4):
        e = [arb(0)] * 4
        e[j] = arb(1)
        cols.append(la.qmul(p, e))
    return arb_mat(4, 4, [cols[j][i] for i in range(4) for j in range(4)])


def generic_exp_quaternion(phi: Sequence[arb]) -> list[arb]:
    e = algebra.expm(left_matrix([arb(0)] + [x / 2 for x in phi]))
    return [e[i, 0] for i in range(4)]


def exp_quaternion(phi: Sequence[arb]) -> list[arb]:
    """``FORMS["exp"]`` at φ (one compiled program, ``reference.precise.fused``)."""
    return fused.entries(sym.FORMS["exp"], phi, la.norm(phi), (1, 3))


def matrix_exp_quaternion(phi: Sequence[arb]) -> list[arb]:
    """The same form evaluated by ``formeval`` (a second evaluation order, for the tests)."""
    form = sym.FORMS["exp"]
    names = formeval.coefficient_names(form)
    co = dict(zip(names, coeffs.at(names, la.norm(phi))))
    return la.flat(formeval.block_matrix(form, co, {"phi": la.col(phi)}, (1, 3)))


def log_quaternion(q: Sequence[arb], dtype: str) -> tuple[list[arb], bool]:
    u = la.qnormalize(q)
    sgn = la.sign(u[0])
    if sgn < 0:
        u = [-x for x in u]
    v = u[1:]
    n = la.norm(v)
    if n.is_zero():
        return [arb(0), arb(0), arb(0)], False
    theta = 2 * arb.atan2(n, u[0])
    form = sym.LOG["phi"]
    names = formeval.coefficient_names(form)
    co = dict(zip(names, coeffs.at(names, theta)))
    phi = la.flat(formeval.matrix(form, co, {"v": la.col(v)}, 3))
    return phi, sgn == 0 or near_pi(theta, dtype)


def exp(args, cx: Context):
    return quat_out(cx.conv, exp_quaternion(args[0])), False


def log(args, cx: Context):
    return log_quaternion(quat_in(cx.conv, args[0]), cx.dtype)


def compose(args, cx: Context):
    p, q = (quat_in(cx.conv, a) for a in args)
    return quat_out(cx.conv, la.qmul(p, q)), False


def inverse(args, cx: Context):
    return quat_out(cx.conv, la.qconj(quat_in(cx.conv, args[0]))), False


def adjoint(args, cx: Context):
    return la.flat(la.rotation_of_quaternion(quat_in(cx.conv, args[0]))), False


def act(args, cx: Context):
    r = la.rotation_of_quaternion(quat_in(cx.conv, args[0]))
    return la.flat(r * la.col(args[1])), False


def slerp(args, cx: Context):
    """Shoemake's slerp of q₀, q₁ as given: q₀ ⊗ (cos tΩ, sin tΩ u), where q₀⁻¹q₁ (the
    conjugate, exact) is a positive multiple of (cos Ω, sin Ω u) with Ω = atan2(‖v‖, w) ∈
    [0, π] (atan2 and u = v/‖v‖ do not depend on that multiple); no sign flip. At q₁ = −q₀
    every great circle is an arc: undecidable at any precision (``Undetermined``)."""
    q0, q1 = (quat_in(cx.conv, a) for a in args[:2])
    (t,) = args[2]
    d = la.qmul(la.qconj(q0), q1)
    v = d[1:]
    n = la.norm(v)
    if n.is_zero():
        if d[0] > 0:
            return quat_out(cx.conv, list(q0)), False
        if d[0].is_zero():
            raise la.NotInGroup("zero quaternion")
        raise la.Undetermined("slerp of antipodal quaternions: every great circle is an arc")
    a = t * arb.atan2(n, d[0])
    s = a.sin() / n
    return quat_out(cx.conv, la.qmul(q0, [a.cos()] + [s * x for x in v])), False


def from_axis_angle(args, cx: Context):
    return exp([so3.axis_times_angle(args)], cx)[0], False


def to_axis_angle(args, cx: Context):
    phi, cut = log(args, cx)
    return so3.axis_angle_of(phi), cut


def generic_exp(args, cx: Context):
    return quat_out(cx.conv, generic_exp_quaternion(args[0])), False


GENERIC = {**so3.GENERIC, "exp": generic_exp}

OPS = algebra.with_derived_ops({
    "exp": exp, "log": log, **{k: so3.OPS[k] for k in ("jl", "jr", "jl_inv", "jr_inv")},
    "adjoint": adjoint, "compose": compose, "inverse": inverse,
    "act": act, "slerp": slerp,
    "from_axis_angle": from_axis_angle, "to_axis_angle": to_axis_angle,
})
