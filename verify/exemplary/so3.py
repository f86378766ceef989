"""SO(3) in batched numpy: tangent φ (n, 3), element R (n, 9) row-major, θ = ‖φ‖.

exp       R = I + A Φ + B Φ²                     (A = sin θ/θ, B = (1 − cos θ)/θ²), a diagonal
          entry as cos θ + B φ_i² where φ_i² < θ²/2 (the B term stays ≤ Bθ²/2); A, B and
          cos θ at θ + δ, δ the rounding error of θ, by ``exp_coefficients`` (``_trig``: sin
          and cos of the double-double angle from + − × ÷ alone, the same on every CPU), in C
          where the exemplary's kernel is built (``native``: the same bits)
log       θ = atan2(‖w‖, (tr R − 1)/2), w = (R − Rᵀ)^∨/2; φ = (θ/‖w‖) w while cos θ ≥ 0, and
          for cos θ < 0, where θ/‖w‖ amplifies the rounding of w as 1/sin θ, the axis from the
          symmetric part (1 − cos θ) uuᵀ = (R + Rᵀ)/2 − cos θ I, through its largest diagonal
          entry, with the sign of u·w
jl, jr    I ± B Φ + C Φ²                         (C = (θ − sin θ)/θ³)
jl_inv    I ∓ ½ Φ + D Φ² (jr_inv with +)         (D = (1 − A/(2B))/θ²)
adjoint   cof(R) = (R a^ Rᵀ)^∨ as a matrix (R itself for an orthogonal R)
compose   R₁R₂; inverse Rᵀ; act R p
to_quaternion    Shepperd's method (the largest of 1 + tr R, 1 + 2R_ii − tr R), then w ≥ 0
from_quaternion  R(q/‖q‖) = I + (2/‖q‖²)(w v^ + v^²), quaternion wxyz

The other coefficients come from ``verify.exemplary.coefficients`` (measured switch points).
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot
from verify.exemplary import _trig, native
from verify.exemplary import _wide as wide
from verify.exemplary.coefficients import evaluate_at


def angle(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ, δ, 1/θ): θ = ‖φ‖ rounded, δ its rounding error (θ + δ = ‖φ‖ to ~eps²), 1/θ (0 at 0).

    Coefficients are evaluated at θ and corrected to first order, f(θ + δ) ≈ f + f′δ: without
    it the rounding of θ alone costs up to θ·eps/2 (2.7 eps in R near θ = 2π).
    """
    theta, delta = rot.norm3_split(phi)
    with np.errstate(divide="ignore"):
        inv = np.divide(1, theta)
    np.copyto(inv, 0, where=np.logical_not(theta > 0))   # a few points, if any
    return theta, delta, inv


def coefficients_of(phi: np.ndarray, *names: str) -> list[np.ndarray]:
    """The named coefficients at θ = ‖φ‖, the rounding of θ corrected."""
    theta, delta = rot.norm3_split(phi)             # ``angle`` without 1/θ
    return evaluate_at(names, theta, delta)


def exp(phi: np.ndarray) -> np.ndarray:
    return by_kernel("SO3", phi, exp_numpy, _exp_far)


def by_kernel(group: str, phi: np.ndarray, exp_numpy, exp_far) -> np.ndarray:
    """``group``'s Exp by the C kernel where it is built (``verify.exemplary.native``: the same
    bits as ``exp_numpy``), ``exp_far`` at the points it leaves; else ``exp_numpy``."""
    got = native.exp(group, phi)
    if got is None:
        return exp_numpy(phi)
    out, left = got
    if left:
        _fill_far(out, phi, exp_far)
    return out


CHUNK = 16_384
"""``exp_numpy`` takes a batch this many points at a time: its few hundred steps then work
in blocks of a few MB that stay mapped and in cache (at 10⁵ points in one go the allocator
maps some 40 MB afresh per call, and faulting it in took longer than the arithmetic: 23 ms
against 9 ms in chunks, here). Every step is elementwise, so the chunks change no bit."""


def exp_numpy(phi: np.ndarray) -> np.ndarray:
    """Exp by numpy's steps (what ``exp`` runs without the C kernel), ``CHUNK`` points at a time."""
    return chunked(_exp_numpy, phi, 9)


def chunked(f, phi: np.ndarray, width: int) -> np.ndarray:
    """f on ``CHUNK`` rows of φ at a time, into one (n, width) result."""
    if phi.shape[0] <= CHUNK:
        return f(phi)
    out = np.empty((phi.shape[0], width), dtype=phi.dtype)
    for start in range(0, phi.shape[0], CHUNK):
        out[start:start + CHUNK] = f(phi[start:start + CHUNK])
    return out


def _exp_numpy(phi: np.ndarray) -> np.ndarray:
    theta, delta = rot.norm3_split(phi)             # ``angle`` without 1/θ
    a, b, cos = exp_coefficients(theta, delta)
    r = rot.polynomial_in_phi(phi, 1, a, b, outer=cos)
    _fill_far(r, phi, _exp_far, theta)
    return r


def _fill_far(out: np.ndarray, phi: np.ndarray, far_exp, theta: np.ndarray | None = None):
    """out[i] ← far_exp(φ[i]) where θ is not ``_trig.small``."""
    if theta is None:
        theta = rot.norm3_split(phi)[0]
    far = np.logical_not(_trig.small(theta))
    if far.any():
        out[far] = far_exp(phi[far])


def exp_coefficients(theta: np.ndarray, delta: np.ndarray):
    """(A, B, cos) at θ + δ, in θ's dtype: sin and cos of θ + δ and sin of h + δ/2 (h = θ/2)
    from ``_trig`` (float64, rounded once for float32); A = sin/(θ + δ) and u = (sin h)/(h + δ/2)
    by ``_trig.over`` from the kernels' unrounded sums (each quotient rounded once), B = ½u²
    with the square's rounding error kept; A = 1, B = ½ at θ = 0. Meaningless where θ is not
    ``_trig.small`` (the caller takes ``_exp_far`` there)."""
    t = np.asarray(theta, np.float64)
    d = np.asarray(delta, np.float64)
    sin, sin_lo, cos, cos_lo = _trig.sin_cos_parts(t, d)
    cos += cos_lo
    h = t * 0.5
    dh = d * 0.5
    sin_h, sin_h_lo, _, _ = _trig.sin_cos_parts(h, dh, cos=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        a, lo = _trig.over(sin, sin_lo, t, d)
        a += lo
        u, lo = _trig.over(sin_h, sin_h_lo, h, dh)
    p, e = rot._two_product(u, u)
    lo *= 2
    lo *= u
    lo += e
    b = np.add(p, lo, out=p)                       # u² + 2u·lo, rounded once
    b *= 0.5
    zero = np.logical_not(t > 0)
    np.copyto(a, 1.0, where=zero)
    np.copyto(b, 0.5, where=zero)
    dtype = theta.dtype
    return a.astype(dtype, copy=False), b.astype(dtype, copy=False), cos.astype(dtype, copy=False)


def _exp_far(phi: np.ndarray) -> np.ndarray:
    """Exp at θ ≥ ``_trig.LARGE`` (and NaN, ∞): the coefficients by numpy's sin and cos
    (``coefficients``), θ's rounding corrected to first order."""
    theta, delta = rot.norm3_split(phi)
    a, b = evaluate_at(("A", "B"), theta, delta)
    return rot.polynomial_in_phi(phi, 1, a, b, outer=cosine(theta, delta, a))


def cosine(theta: np.ndarray, delta: np.ndarray, a: np.ndarray) -> np.ndarray:
    """cos(θ + δ) ≈ cos θ − δ sin θ, sin θ = θA."""
    return wide.cos(theta) - delta * (theta * a)


def log_with_angle(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(φ, θ): the principal Log of R and its angle (callers reuse θ for their coefficients).
    R is (n, 9), or (n, 3, 3) (a view of the rotation block of a larger element, which is not
    copied out first).

    φ = (θ/‖w‖) w is formed at every point and overwritten where cos θ < 0 (``_log_near_pi``):
    picking out the points with cos θ ≥ 0 first copied most of the batch twice."""
    m = r.reshape(-1, 3, 3)
    w = np.empty((m.shape[0], 3), dtype=m.dtype)
    np.subtract(m[:, 2, 1], m[:, 1, 2], out=w[:, 0])
    np.subtract(m[:, 0, 2], m[:, 2, 0], out=w[:, 1])
    np.subtract(m[:, 1, 0], m[:, 0, 1], out=w[:, 2])
    w /= 2
    s = rot.norm3(w)
    c = m[:, 0, 0] + m[:, 1, 1]
    c += m[:, 2, 2]
    c -= 1
    c /= 2
    theta = wide.arctan2(s, c)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.divide(theta, s)
    np.copyto(k, 1, where=np.logical_not(s > 0))          # θ/‖w‖ → 1 at w = 0 (θ = 0)
    phi = rot.rows_times(w, k)
    far = c < 0
    if far.any():
        phi[far] = _log_near_pi(m[far], c[far], theta[far], w[far])
    return phi, theta


def _log_near_pi(m, c, theta, w):
    """The axis from the symmetric part's column through its largest diagonal entry (see the
    module docstring), R as (n, 3, 3); only that column of (R + Rᵀ)/2 is formed."""
    diag = np.empty((m.shape[0], 3), dtype=m.dtype)
    for i in range(3):
        np.subtract(m[:, i, i], c, out=diag[:, i])     # R_ii − cos θ
    k = _first_largest(diag)
    idx = np.arange(m.shape[0])
    column = (m[idx, :, k] + m[idx, k, :]) / 2
    column[idx, k] = diag[idx, k]
    norm = np.sqrt(diag[idx, k] * (1 - c))
    u = np.empty_like(column)
    for j in range(3):
        np.divide(column[:, j], norm, out=u[:, j])
    along = (u[:, 0] * w[:, 0] + u[:, 1] * w[:, 1]) + u[:, 2] * w[:, 2]     # u·w
    sign = np.where(along < 0, -1, 1).astype(m.dtype)
    return rot.rows_times(u, sign * theta, out=u)


def _first_largest(d: np.ndarray) -> np.ndarray:
    """``argmax(d, axis=1)`` of an (n, 3) batch by comparisons (argmax along rows of three
    took 0.7 ms at 45 000 points); argmax itself where a NaN is present (it picks the NaN)."""
    if np.isnan(d).any():
        return np.argmax(d, axis=1)
    d0, d1, d2 = d[:, 0], d[:, 1], d[:, 2]
    not_first = (d0 < d1) | (d0 < d2)              # 0 unless something beats d0
    later = 2 - (d1 >= d2).astype(np.intp)        # the first largest of d1, d2
    return later * not_first


def log(r: np.ndarray) -> np.ndarray:
    return log_with_angle(r)[0]


def jl(phi: np.ndarray) -> np.ndarray:
    b, c = coefficients_of(phi, "B", "C")
    return rot.polynomial_in_phi(phi, 1, b, c)


def jr(phi: np.ndarray) -> np.ndarray:
    b, c = coefficients_of(phi, "B", "C")
    return rot.polynomial_in_phi(phi, 1, -b, c)


def jl_inv(phi: np.ndarray) -> np.ndarray:
    (d,) = coefficients_of(phi, "D")
    return rot.polynomial_in_phi(phi, 1, -0.5, d)


def jr_inv(phi: np.ndarray) -> np.ndarray:
    (d,) = coefficients_of(phi, "D")
    return rot.polynomial_in_phi(phi, 1, 0.5, d)


def adjoint(r: np.ndarray) -> np.ndarray:
    return rot.cofactor(r)


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return rot.matmul3(a, b)


def inverse(r: np.ndarray) -> np.ndarray:
    return rot.transpose3(r)


def act(r: np.ndarray, p: np.ndarray) -> np.ndarray:
    return rot.matvec3(r, p)


def from_quaternion(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    s = 2 / (w * w + x * x + y * y + z * z)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    out = np.empty((q.shape[0], 9), dtype=q.dtype)
    out[:, 0] = 1 - s * (yy + zz)
    out[:, 1] = s * (xy - wz)
    out[:, 2] = s * (xz + wy)
    out[:, 3] = s * (xy + wz)
    out[:, 4] = 1 - s * (xx + zz)
    out[:, 5] = s * (yz - wx)
    out[:, 6] = s * (xz - wy)
    out[:, 7] = s * (yz + wx)
    out[:, 8] = 1 - s * (xx + yy)
    return out


def to_quaternion(r: np.ndarray) -> np.ndarray:
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (r[:, i] for i in range(9))
    trace = r00 + r11 + r22
    pivot = np.argmax(np.stack([trace, r00, r11, r22], axis=1), axis=1)
    q = np.empty((r.shape[0], 4), dtype=r.dtype)
    # per pivot: the component found by a square root, then the others as (sums of pairs)/(2r)
    cases = (
        (0, lambda: 1 + trace, (0, 1, 2, 3), lambda: (r21 - r12, r02 - r20, r10 - r01)),
        (1, lambda: 1 + r00 - r11 - r22, (1, 0, 2, 3), lambda: (r21 - r12, r01 + r10, r02 + r20)),
        (2, lambda: 1 + r11 - r00 - r22, (2, 0, 1, 3), lambda: (r02 - r20, r01 + r10, r12 + r21)),
        (3, lambda: 1 + r22 - r00 - r11, (3, 0, 1, 2), lambda: (r10 - r01, r02 + r20, r12 + r21)),
    )
    for p, radicand, slots, others in cases:
        sel = pivot == p
        if not sel.any():
            continue
        root = np.sqrt(radicand()[sel])
        q[sel, slots[0]] = root / 2
        for slot, value in zip(slots[1:], others()):
            q[sel, slot] = value[sel] / (2 * root)
    return np.where((q[:, :1] < 0), -q, q)


def jl_inv_log(x: np.ndarray) -> np.ndarray:
    """J_l⁻¹(Log X): this module's jl_inv at its own Log (the pole of J⁻¹ is at θ = 2π, out of
    the principal range, so near π the composition only adds the two ops' roundings: up to
    3–3.5 eps in float64 with a large translation). A float32 X is composed in float64 and
    rounded once (``_wide.once``): composed in float32 the two ops' errors reached 4.2 eps."""
    return wide.once(lambda y: jl_inv(log(y)), x)


def jr_inv_log(x: np.ndarray) -> np.ndarray:
    """J_r⁻¹(Log X): jr_inv at this module's Log, as ``jl_inv_log``."""
    return wide.once(lambda y: jr_inv(log(y)), x)


def from_axis_angle(u: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Exp(θ u/‖u‖) by Rodrigues with the angle as given, R = I + sin θ K + 2 sin²(θ/2) K²
    (K = [u/‖u‖]×): forming θu first rounds each component again, which beyond π cost
    3 eps."""
    return wide.once(_from_axis_angle, u, angle)


def _from_axis_angle(u: np.ndarray, angle: np.ndarray) -> np.ndarray:
    x, y, z = (u / rot.norm3(u)[:, None]).T
    t = angle[:, 0]
    s, h = wide.sin(t), wide.sin(t / 2)
    c = 2 * h * h
    out = np.empty((u.shape[0], 9), dtype=u.dtype)
    out[:, 0] = 1 - c * (y * y + z * z)
    out[:, 4] = 1 - c * (x * x + z * z)
    out[:, 8] = 1 - c * (x * x + y * y)
    out[:, 1] = c * x * y - s * z
    out[:, 3] = c * x * y + s * z
    out[:, 2] = c * x * z + s * y
    out[:, 6] = c * x * z - s * y
    out[:, 5] = c * y * z - s * x
    out[:, 7] = c * y * z + s * x
    return out


def to_axis_angle(x: np.ndarray) -> np.ndarray:
    """[u, θ] of this module's principal Log (θ = ‖φ‖ ∈ [0, π]; [eₓ, 0] at the identity)."""
    return wide.once(_to_axis_angle, x)


def _to_axis_angle(r: np.ndarray) -> np.ndarray:
    out = rot.axis_angle_of(log(r))
    # below θ = 0.5 the axis is read off R − Rᵀ = 2 sin θ [u]× itself (its entries are exact
    # differences near the identity), scaled: φ/θ from the Log has lost the bits of a
    # subnormal φ
    m = r.reshape(-1, 3, 3)
    w = np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]],
                 axis=1)
    small = (out[:, 3] < 0.5) & np.any(w != 0, axis=1)
    out[small, :3] = rot.unit(w[small])
    return out
