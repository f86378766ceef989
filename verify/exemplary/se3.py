"""SE(3) in batched numpy, the note's convention: tangent [φ, ρ] (n, 6), element the 4×4 matrix
[R t; 0 1] (n, 16) row-major, θ = ‖φ‖.

exp       [R, Vρ; 0 1], R = Exp_SO3(φ), Vρ = Aρ + B φ×ρ + C φ(φ·ρ)   (V = J_l of SO(3),
          I + CΦ² = A I + C φφᵀ: the Φ² form cancels near θ = 2π, where V⊥ ≈ A → 0; φ·ρ is
          summed in twice the precision for the same reason)
log       φ = Log_SO3(R), ρ = V⁻¹t = t − ½ φ×t + D φ×(φ×t)
jl        [[J, 0], [Q, J]], J = J_l(φ) of SO(3), P = ρ^,
          Q = Q00 P + C (ΦP + PΦ) + Q11 (ΦPΦ + Φ²P + PΦ²) + Q21 (Φ²PΦ + ΦPΦ²)
          (the words and coefficients of ``reference.symbolic.se3``)
jr        jl(−τ)
jl_inv    [[J⁻¹, 0], [−J⁻¹QJ⁻¹, J⁻¹]];  jr_inv = jl_inv(−τ)
V, V_inv  J_l(φ) and J_l(φ)⁻¹ of SO(3)
adjoint   (X τ^ X⁻¹)^∨ with X⁻¹ = [Rᵀ, −Rᵀt]: [[cof R, 0], [t^ cof R, R]]
compose   [R₁R₂, R₁t₂ + t₁]; inverse [Rᵀ, −Rᵀt]; act Rp + t; the translations R₁t₂ + t₁ and
          Rp + t summed in twice the precision (they cancel for X·Y near the identity)
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot
from verify.exemplary import _wide as wide
from verify.exemplary import so3
from verify.exemplary.coefficients import evaluate as coef
from verify.exemplary.coefficients import evaluate_at

SINGULAR_FROM = 2.0
"""From here up φ·ρ is summed in twice the precision: its rounding reaches t amplified by
Cθ²/|A + iθB| (|A + iθB| is V's smallest singular value), 0.65 at θ = 2, 2.6 at θ = 4, and
unbounded at 2π."""


def _split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = x.reshape(-1, 4, 4)
    return m[:, :3, :3].reshape(-1, 9), m[:, :3, 3]


def _element(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros((r.shape[0], 4, 4), dtype=r.dtype)
    out[:, :3, :3] = r.reshape(-1, 3, 3)
    out[:, :3, 3] = t
    out[:, 3, 3] = 1
    return out.reshape(-1, 16)


def exp(tau: np.ndarray) -> np.ndarray:
    phi, rho = tau[:, :3], tau[:, 3:]
    theta, delta = rot.norm3_split(phi)             # ``so3.angle`` without 1/θ
    a, b, c = evaluate_at(("A", "B", "C"), theta, delta)
    out = np.empty((tau.shape[0], 4, 4), dtype=tau.dtype)
    rot.polynomial_in_phi(phi, 1, a, b, outer=so3.cosine(theta, delta, a), out=out[:, :3, :3])
    pr = rot.cross(phi, rho)
    along = rot.dot3(phi, rho)
    # near θ = 2π, V is nearly singular across φ: with φ ⟂ ρ, t ≪ ρ leaves no room to cancel
    far = theta > SINGULAR_FROM
    if far.any():
        along[far] = rot.dot3_accurate(phi[far], rho[far])
    t = rot.rows_times(rho, a)
    t += rot.rows_times(pr, b, out=pr)
    along *= c
    t += rot.rows_times(phi, along, out=pr)         # Aρ + B φ×ρ + (C φ·ρ) φ
    for j in range(3):                             # column by column (``rot.rows_times``)
        out[:, j, 3] = t[:, j]
        out[:, 3, j] = 0
    out[:, 3, 3] = 1
    return out.reshape(-1, 16)


def log(x: np.ndarray) -> np.ndarray:
    m = x.reshape(-1, 4, 4)
    t = m[:, :3, 3]
    phi, theta = so3.log_with_angle(m[:, :3, :3])
    d = coef("D", theta)
    pt = rot.cross(phi, t)
    ppt = rot.cross(phi, pt)
    rot.rows_times(ppt, d, out=ppt)
    pt /= 2
    out = np.empty((x.shape[0], 6), dtype=x.dtype)
    for j in range(3):                             # column by column (``rot.rows_times``)
        out[:, j] = phi[:, j]
        rho = np.subtract(t[:, j], pt[:, j], out=out[:, 3 + j])
        rho += ppt[:, j]                           # t − ½ φ×t + D φ×(φ×t)
    return out


def _hat(v: np.ndarray) -> np.ndarray:
    m = np.zeros((v.shape[0], 3, 3), dtype=v.dtype)
    m[:, 0, 1], m[:, 0, 2], m[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    m[:, 1, 0], m[:, 2, 0], m[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return m


def q_block(tau: np.ndarray) -> np.ndarray:
    """Q(φ, ρ) (n, 3, 3), the lower-left block of SE(3)'s left Jacobian, in the words of
    ``reference.symbolic.se3.Q``: Q00 P + C (ΦP + PΦ) + Q11 (ΦPΦ + Φ²P + PΦ²) + Q21 (Φ²PΦ +
    ΦPΦ²), P = ρ^. (Reducing the words to vectors by a^b^ = baᵀ − (a·b)I was measured to round
    worse in float32, and no better in float64.) Beyond π the terms reach 1.5 |Q|: in float32
    the words and their sum are one operation rounded once (``wide.once``), which leaves the
    rounding of the four coefficients, whatever BLAS kernel forms the products."""
    phi, rho = tau[:, :3], tau[:, 3:]
    coefficients = so3.coefficients_of(phi, "Q00", "C", "Q11", "Q21")
    return wide.once(_q_words, phi, rho, *coefficients)


def _q_words(phi, rho, q00, c, q11, q21) -> np.ndarray:
    q00, c, q11, q21 = (v[:, None, None] for v in (q00, c, q11, q21))
    p, r = _hat(phi), _hat(rho)
    pr = p @ r
    rp = r @ p
    prp = pr @ p
    return (q00 * r + c * (pr + rp) + q11 * (prp + p @ pr + rp @ p)
            + q21 * (p @ prp + prp @ p))


def _blocks(diag: np.ndarray, lower: np.ndarray) -> np.ndarray:
    out = np.zeros((diag.shape[0], 6, 6), dtype=diag.dtype)
    d = diag.reshape(-1, 3, 3)
    out[:, :3, :3] = d
    out[:, 3:, 3:] = d
    out[:, 3:, :3] = lower
    return out.reshape(-1, 36)


def jl(tau: np.ndarray) -> np.ndarray:
    return _blocks(so3.jl(tau[:, :3]), q_block(tau))


def jr(tau: np.ndarray) -> np.ndarray:
    return jl(-tau)


def jl_inv(tau: np.ndarray) -> np.ndarray:
    j_inv = so3.jl_inv(tau[:, :3]).reshape(-1, 3, 3)
    return _blocks(j_inv, -wide.matmul(wide.matmul(j_inv, q_block(tau)), j_inv))


def jr_inv(tau: np.ndarray) -> np.ndarray:
    return jl_inv(-tau)


def V(tau: np.ndarray) -> np.ndarray:
    return so3.jl(tau[:, :3])


def V_inv(tau: np.ndarray) -> np.ndarray:
    return so3.jl_inv(tau[:, :3])


def adjoint(x: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    cof = rot.cofactor(r).reshape(-1, 3, 3)
    out = np.zeros((x.shape[0], 6, 6), dtype=x.dtype)
    out[:, :3, :3] = cof
    out[:, 3:, 3:] = r.reshape(-1, 3, 3)
    out[:, 3:, :3] = wide.matmul(_hat(t), cof)
    return out.reshape(-1, 36)


def compose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r1, t1 = _split(x)
    r2, t2 = _split(y)
    return _element(rot.matmul3(r1, r2), rot.affine_accurate(r1, t2, t1))


def inverse(x: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    rt = rot.transpose3(r)
    return _element(rt, -rot.matvec3(rt, t))


def act(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    return rot.affine_accurate(r, p, t)


def jl_inv_log(x: np.ndarray) -> np.ndarray:
    """J_l⁻¹(Log X): this module's jl_inv at its own Log (the pole of J⁻¹ is at θ = 2π, out of
    the principal range, so near π the composition only adds the two ops' roundings: up to
    3–3.5 eps in float64 with a large translation). A float32 X is composed in float64 and
    rounded once (``_wide.once``): composed in float32 the two ops' errors reached 4.2 eps."""
    return wide.once(lambda y: jl_inv(log(y)), x)


def jr_inv_log(x: np.ndarray) -> np.ndarray:
    """J_r⁻¹(Log X): jr_inv at this module's Log, as ``jl_inv_log``."""
    return wide.once(lambda y: jr_inv(log(y)), x)
