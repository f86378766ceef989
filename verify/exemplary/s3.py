"""Unit quaternions S³ in batched numpy: tangent φ (n, 3), element q = (w, x, y, z) (n, 4).

exp       q = (cos(θ/2), ½ A(θ/2) φ)                   (A(h) = sin h/h), at θ + δ as SO(3)'s
          (``exp_coefficients``, ``_trig``), in C where the kernel is built (``native``)
log       with w ≥ 0 (q and −q are one rotation): φ = (2 atan2(‖v‖, w)/‖v‖) v, scale-free, so a
          quaternion that is not exactly unit is read as q/‖q‖
jl, ...   those of SO(3): the tangent is the same rotation vector
adjoint   R(q/‖q‖); compose q₁ ⊗ q₂; inverse q̄; act R(q/‖q‖) p
slerp     q₀ ⊗ (cos tΩ, (sin tΩ/‖v‖) v) with (w, v) = q̄₀ ⊗ q₁ and Ω = atan2(‖v‖, w): no
          division by sin Ω, no acos (the classic slerp mistakes), no sign flip
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot
from verify.exemplary import _trig, so3
from verify.exemplary import _wide as wide
from verify.exemplary.coefficients import evaluate as coef


def exp(phi: np.ndarray) -> np.ndarray:
    return so3.by_kernel("S3", phi, exp_numpy, _exp_far)


def exp_numpy(phi: np.ndarray) -> np.ndarray:
    """Exp by numpy's steps (what ``exp`` runs without the C kernel), ``so3.CHUNK`` points at a
    time."""
    return so3.chunked(_exp_numpy, phi, 4)


def _exp_numpy(phi: np.ndarray) -> np.ndarray:
    theta, delta = rot.norm3_split(phi)
    k, cos = exp_coefficients(theta, delta)
    q = np.empty((phi.shape[0], 4), dtype=phi.dtype)
    q[:, 0] = cos
    rot.rows_times(phi, k, out=q[:, 1:])
    so3._fill_far(q, phi, _exp_far, theta)
    return q


def exp_coefficients(theta: np.ndarray, delta: np.ndarray):
    """(½ A(h), cos h) at h = (θ + δ)/2, in θ's dtype: sin and cos of h from ``_trig``
    (float64, rounded once for float32), (sin h)/h by ``_trig.over`` (rounded once);
    ½ and 1 at θ = 0. Meaningless where θ is not ``_trig.small`` (``_exp_far`` there)."""
    t = np.asarray(theta, np.float64)
    d = np.asarray(delta, np.float64)
    h = t * 0.5
    sin, sin_lo, cos, cos_lo = _trig.sin_cos_parts(h, d * 0.5)
    cos += cos_lo
    with np.errstate(divide="ignore", invalid="ignore"):
        k, lo = _trig.over(sin, sin_lo, h, d * 0.5)
        k += lo
    k *= 0.5
    zero = np.logical_not(t > 0)
    np.copyto(k, 0.5, where=zero)
    dtype = theta.dtype
    return k.astype(dtype, copy=False), cos.astype(dtype, copy=False)


def _exp_far(phi: np.ndarray) -> np.ndarray:
    """Exp at θ ≥ ``_trig.LARGE`` (and NaN, ∞): A(θ/2) and cos(θ/2) by numpy's sin and cos,
    θ's rounding corrected to first order."""
    theta, delta, inv = so3.angle(phi)
    half, dh = theta / 2, delta / 2
    a = coef("A", half)
    cos = wide.cos(half)
    # the rounding of θ corrected to first order: cos′ = −sin h = −hA, A′ = (cos h − A)/h
    q = np.empty((phi.shape[0], 4), dtype=phi.dtype)
    t = np.multiply(half, a)
    t *= dh
    np.subtract(cos, t, out=q[:, 0])            # cos − dh (h A)
    k = np.subtract(cos, a, out=cos)
    np.multiply(dh, 2, out=t)
    t *= inv
    k *= t
    k += a
    k /= 2                                      # (A + (2 dh/θ)(cos − A))/2
    rot.rows_times(phi, k, out=q[:, 1:])
    return q


def log(q: np.ndarray) -> np.ndarray:
    sign = np.where(q[:, 0] < 0, -1, 1).astype(q.dtype)
    w = sign * q[:, 0]
    v = rot.rows_times(q[:, 1:], sign)
    n = rot.norm3(v)
    k = np.divide(2 * wide.arctan2(n, w), n, out=np.zeros_like(n), where=n > 0)
    return rot.rows_times(v, k, out=v)


jl, jr, jl_inv, jr_inv = so3.jl, so3.jr, so3.jl_inv, so3.jr_inv


def adjoint(q: np.ndarray) -> np.ndarray:
    return so3.from_quaternion(q)


def compose(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    pw, px, py, pz = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    qw, qx, qy, qz = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty(np.broadcast_shapes(p.shape, q.shape), dtype=np.result_type(p, q))
    out[:, 0] = pw * qw - px * qx - py * qy - pz * qz
    out[:, 1] = pw * qx + px * qw + py * qz - pz * qy
    out[:, 2] = pw * qy - px * qz + py * qw + pz * qx
    out[:, 3] = pw * qz + px * qy - py * qx + pz * qw
    return out


def inverse(q: np.ndarray) -> np.ndarray:
    out = -q
    out[:, 0] = q[:, 0]
    return out


def act(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    return rot.matvec3(so3.from_quaternion(q), p)


def jl_inv_log(x: np.ndarray) -> np.ndarray:
    """J_l⁻¹(Log X): this module's jl_inv at its own Log (the pole of J⁻¹ is at θ = 2π, out of
    the principal range, so near π the composition only adds the two ops' roundings: up to
    3–3.5 eps in float64 with a large translation). A float32 X is composed in float64 and
    rounded once (``_wide.once``): composed in float32 the two ops' errors reached 4.2 eps."""
    return wide.once(lambda y: jl_inv(log(y)), x)


def jr_inv_log(x: np.ndarray) -> np.ndarray:
    """J_r⁻¹(Log X): jr_inv at this module's Log, as ``jl_inv_log``."""
    return wide.once(lambda y: jr_inv(log(y)), x)


def slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Shoemake's slerp of q₀, q₁ as given (see the module docstring). q̄₀ ⊗ q₁ is a positive
    multiple of (cos Ω, sin Ω u): atan2 reads Ω from it whatever its norm, accurate at every
    angle (acos of the dot product loses half the digits near 0 and π), and sin(tΩ)/‖v‖ has
    no cancellation. At q₁ = −q₀ exactly (v = 0, w < 0) no arc is defined: NaN."""
    return wide.once(_slerp, q0, q1, t)


def _slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    d = compose(inverse(q0), q1)
    n = rot.norm3(d[:, 1:])
    a = t[:, 0] * np.arctan2(n, d[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(n > 0, np.sin(a) / np.where(n > 0, n, 1), np.where(d[:, 0] > 0, 0, np.nan))
    power = np.empty_like(d)
    power[:, 0] = np.where((n > 0) | (d[:, 0] > 0), np.cos(a), np.nan)
    power[:, 1:] = k[:, None] * d[:, 1:]
    return compose(q0, power)


def from_axis_angle(u: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Exp(θ u/‖u‖) = (cos θ/2, sin θ/2 · u/‖u‖) with the angle as given."""
    return wide.once(_from_axis_angle, u, angle)


def _from_axis_angle(u: np.ndarray, angle: np.ndarray) -> np.ndarray:
    h = angle[:, 0] / 2
    q = np.empty((u.shape[0], 4), dtype=u.dtype)
    q[:, 0] = wide.cos(h)
    q[:, 1:] = (wide.sin(h) / rot.norm3(u))[:, None] * u
    return q


def to_axis_angle(x: np.ndarray) -> np.ndarray:
    """[u, θ] of this module's principal Log (θ = ‖φ‖ ∈ [0, π]; [eₓ, 0] at the identity)."""
    return wide.once(_to_axis_angle, x)


def _to_axis_angle(q: np.ndarray) -> np.ndarray:
    out = rot.axis_angle_of(log(q))
    # the axis is q's own vector part (w ≥ 0 representative), scaled: φ/θ from the Log has
    # lost the bits of a subnormal φ
    v = np.where(q[:, :1] < 0, -q[:, 1:], q[:, 1:])
    some = np.any(v != 0, axis=1)
    out[some, :3] = rot.unit(v[some])
    return out
