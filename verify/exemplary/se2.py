"""SE(2) in batched numpy, the note's convention: tangent [θ, ρx, ρy] (n, 3), element the 3×3
matrix [R t; 0 1] (n, 9) row-major. The forms of ``reference.symbolic.se2``, with Φ = θJ,
J = [[0, −1], [1, 0]] and Jρ = (−ρy, ρx):

exp       [R(θ), Vρ; 0 1],  V = A I + B Φ
log       θ = atan2(R₁₀ − R₀₁, R₀₀ + R₁₁) (the polar factor's angle), ρ = V⁻¹t, V⁻¹ = E I − Φ/2
jl        [[1, 0], [−(B I + C Φ) Jρ, V]];  jr = jl(−τ)
jl_inv    [[1, 0], [V⁻¹ (B I + C Φ) Jρ, V⁻¹]];  jr_inv = jl_inv(−τ)
adjoint   (X τ^ X⁻¹)^∨ with X⁻¹ = [Rᵀ, −Rᵀt]: [[d, 0], [d (t_y, −t_x)ᵀ, R]], d = det R
compose   [R₁R₂, R₁t₂ + t₁]; inverse [Rᵀ, −Rᵀt]; act Rp + t; R₁t₂ + t₁ and Rp + t
          summed in twice the precision (they cancel for X·Y near the identity)

θ is an input, exact: the coefficients need no correction for a rounded θ.
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot
from verify.exemplary import _wide as wide
from verify.exemplary import so2
from verify.exemplary.coefficients import evaluate as coef


def _skew_apply(a, b, v):
    """(a I + b J) v for v (n, 2)."""
    out = np.empty_like(v)
    out[:, 0] = a * v[:, 0] - b * v[:, 1]
    out[:, 1] = a * v[:, 1] + b * v[:, 0]
    return out


def _element(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros((r.shape[0], 9), dtype=r.dtype)
    out[:, [0, 1, 3, 4]] = r
    out[:, [2, 5]] = t
    out[:, 8] = 1
    return out


def _split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return x[:, [0, 1, 3, 4]], x[:, [2, 5]]


def exp(tau: np.ndarray) -> np.ndarray:
    theta = tau[:, 0]
    mag = np.abs(theta)
    t = _skew_apply(coef("A", mag), coef("B", mag) * theta, tau[:, 1:])
    return _element(so2.rotation(theta), t)


def log(x: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    theta = so2.angle(r)
    out = np.empty((x.shape[0], 3), dtype=x.dtype)
    out[:, 0] = theta
    out[:, 1:] = _skew_apply(coef("E", np.abs(theta)), -theta / 2, t)
    return out


def _j_rho(tau: np.ndarray) -> np.ndarray:
    return np.stack([-tau[:, 2], tau[:, 1]], axis=1)


def jl(tau: np.ndarray) -> np.ndarray:
    theta = tau[:, 0]
    mag = np.abs(theta)
    a, b, c = coef("A", mag), coef("B", mag), coef("C", mag)
    lower = -_skew_apply(b, c * theta, _j_rho(tau))
    out = np.zeros((tau.shape[0], 3, 3), dtype=tau.dtype)
    out[:, 0, 0] = 1
    out[:, 1:, 0] = lower
    out[:, 1, 1], out[:, 1, 2], out[:, 2, 1], out[:, 2, 2] = a, -b * theta, b * theta, a
    return out.reshape(-1, 9)


def jr(tau: np.ndarray) -> np.ndarray:
    return jl(-tau)


def jl_inv(tau: np.ndarray) -> np.ndarray:
    theta = tau[:, 0]
    mag = np.abs(theta)
    b, c, e = coef("B", mag), coef("C", mag), coef("E", mag)
    half = theta / 2
    # V⁻¹ h(Φ) = (E I − θ/2 J)(B I + Cθ J) = (EB + θ²C/2) I + θ(EC − B/2) J
    lower = _skew_apply(e * b + theta * half * c, theta * (e * c - b / 2), _j_rho(tau))
    out = np.zeros((tau.shape[0], 3, 3), dtype=tau.dtype)
    out[:, 0, 0] = 1
    out[:, 1:, 0] = lower
    out[:, 1, 1], out[:, 1, 2], out[:, 2, 1], out[:, 2, 2] = e, half, -half, e
    return out.reshape(-1, 9)


def jr_inv(tau: np.ndarray) -> np.ndarray:
    return jl_inv(-tau)


def adjoint(x: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    d = r[:, 0] * r[:, 3] - r[:, 1] * r[:, 2]
    out = np.zeros((x.shape[0], 9), dtype=x.dtype)
    out[:, 0] = d
    out[:, 3], out[:, 6] = d * t[:, 1], -d * t[:, 0]
    out[:, [4, 5, 7, 8]] = r
    return out


def compose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r1, t1 = _split(x)
    r2, t2 = _split(y)
    return _element(so2.compose(r1, r2), rot.affine_accurate(r1, t2, t1))


def inverse(x: np.ndarray) -> np.ndarray:
    r, t = _split(x)
    rt = so2.inverse(r)
    return _element(rt, -so2.act(rt, t))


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
