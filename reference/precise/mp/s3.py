"""S³: unit quaternions; tangent the rotation vector φ (q = e^{φ/2}, so q rotates by ‖φ‖).

Exp(φ) = the first column of expm(L(0, φ/2)), L the left-multiplication matrix; Log(q) =
φ of the representative with w ≥ 0 (‖φ‖ ≤ π), θ = 2 atan2(|v|, w); a non-unit quaternion is
normalised first wherever a rotation is needed (Log, act, Ad), while compose = q₁ q₂ and
inverse = q* act on the exact input; act = R(q/|q|) p, Ad(q) σ = (R σ^ Rᵀ)^∨ = R σ with
R = R(q/|q|); the Jacobians are those of SO(3) (same tangent, same bracket).
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp import lie, so3
from reference.precise.mp import quaternion as quat
from reference.precise.mp.errors import UndefinedError
from reference.precise.mp.layout import quaternion_from_wxyz, quaternion_to_wxyz
from reference.precise.mp.matrices import expm, row_major, transpose

DOF = 3
hat = so3.hat
vee = so3.vee


def _q(conv: Convention, x: Sequence) -> list:
    q = [mpmath.mpf(c) for c in quaternion_to_wxyz(x, conv)]
    if all(c == 0 for c in q):
        raise quat.ZeroQuaternionError("zero quaternion")
    return q


def exp_wxyz(phi: Sequence) -> list:
    half = [mpmath.mpf(0)] + [mpmath.mpf(c) / 2 for c in phi]
    return [row[0] for row in expm(quat.left_matrix(half))]


def log_wxyz(q: Sequence) -> tuple[list, mpmath.mpf]:
    """(φ, θ) of the w ≥ 0 representative of q (any non-zero scale)."""
    if q[0] < 0:
        q = [-c for c in q]
    v = q[1:]
    s = mpmath.sqrt(mpmath.fdot(v, v))
    if s == 0:
        return [mpmath.mpf(0)] * 3, mpmath.mpf(0)
    theta = 2 * mpmath.atan2(s, q[0])
    return [theta / s * c for c in v], theta


def exp(conv: Convention, tau: Sequence) -> list:
    return quaternion_from_wxyz(exp_wxyz(tau), conv)


def log_angle(conv: Convention, x: Sequence) -> tuple[list, mpmath.mpf]:
    return log_wxyz(_q(conv, x))


def adjoint(conv: Convention, x: Sequence) -> list:
    r = quat.rotation_matrix(_q(conv, x))
    return row_major(lie.adjoint(hat, vee, conv, DOF, r, transpose(r)))


def compose(conv: Convention, x: Sequence, y: Sequence) -> list:
    return quaternion_from_wxyz(quat.product(_q(conv, x), _q(conv, y)), conv)


def inverse(conv: Convention, x: Sequence) -> list:
    return quaternion_from_wxyz(quat.conjugate(_q(conv, x)), conv)


def act(conv: Convention, x: Sequence, p: Sequence) -> list:
    return quat.rotate(_q(conv, x), [mpmath.mpf(c) for c in p])


def slerp(conv: Convention, x: Sequence, y: Sequence, t: Sequence) -> list:
    """Shoemake's slerp of the quaternions as given (no sign flip), by the sine-ratio form:
    q₀ sin((1−t)Ω)/sin Ω + q₁ (|q₀|/|q₁|) sin(tΩ)/sin Ω with Ω = ∠(q₀, q₁) ∈ [0, π] from
    atan2 of q₀*q₁ (the Arb backend rotates q₀ by (cos tΩ, sin tΩ u) instead)."""
    q0, q1 = _q(conv, x), _q(conv, y)
    d = quat.product(quat.conjugate(q0), q1)
    n = mpmath.sqrt(mpmath.fdot(d[1:], d[1:]))
    if n == 0:
        if d[0] > 0:
            return quaternion_from_wxyz(q0, conv)
        raise UndefinedError("slerp of antipodal quaternions: every great circle is an arc")
    omega = mpmath.atan2(n, d[0])
    t = mpmath.mpf(t[0])
    a = mpmath.sin((1 - t) * omega) / mpmath.sin(omega)
    b = mpmath.sin(t * omega) / mpmath.sin(omega) * mpmath.sqrt(
        mpmath.fdot(q0, q0) / mpmath.fdot(q1, q1))
    return quaternion_from_wxyz([a * c0 + b * c1 for c0, c1 in zip(q0, q1)], conv)
