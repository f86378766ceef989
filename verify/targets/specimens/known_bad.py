"""Known-bad specimens: ``careful`` with one defect each, which a gate must catch.

``bad-log-acos``  SO(3) log as axis-angle, θ = acos((tr R − 1)/2) (argument clipped to [−1, 1]),
    u = w/‖w‖, φ = θu. Breaks near 0: acos at 1 − θ²/2 turns the argument's rounding into a
    relative error ≈ ε/θ² in θ (1e-4 at θ = 1e-6; θ = 0 once the argument rounds to 1). Breaks
    near π: acos′ → ∞ and w = sin θ u is all rounding, errors ≈ ε/(π − θ).
``bad-log-sin-div``  SO(3) log φ = θ/(2 sin θ) (R − Rᵀ)^∨ everywhere, with θ = atan2 and a
    series near 0 (fine there). Breaks near π: the division by sin θ → 0 amplifies the rounding
    of R − Rᵀ, error ≈ ε/(π − θ).
``bad-no-zero-guard``  SO(3) exp, SE(3) V and S³ exp with the closed forms sin θ/θ,
    2 sin²(θ/2)/θ², sin(θ/2)/θ and no series: accurate for every θ > 0 (θ is computed without
    underflow), NaN at exactly θ = 0.
``bad-taylor-early``  SO(3) exp, SE(3) exp and V with two-term series A = 1 − θ²/6,
    B = ½ − θ²/24, C = 1/6 − θ²/120 below θ = 0.5: truncation error ≈ θ⁴/120 in A, visible from
    θ ≈ 2e-3 (R error ≈ θ⁵/120, 1e-4 at θ = 0.4) up to the switch.
``bad-taylor-late``  SO(3) exp, SE(3) exp, V and V⁻¹ with the cancelling closed forms
    B = (1 − cos θ)/θ², C = (θ − sin θ)/θ³ and D from them, and the series only below
    θ = 1e-12. Breaks for tiny θ (1e-12 … 1e-4): B loses ε/θ², so V (its BΦ term) is off by up to
    θ·½ once cos θ rounds to 1 (θ ≲ 1e-8), and V⁻¹ becomes inf/NaN there (B = 0). R hides it:
    BΦ² is below rounding.
``bad-dropped-term``  SE(3) V and exp with the C series missing its θ² term (C = 1/6 + θ⁴/5040
    − …) below θ = 0.1: an error θ²/120 · Φ² ≈ θ⁴/120, visible for 1e-3 ≲ θ < 0.1.
``bad-v-is-r``  SE(3) V taken as R below θ = 1e-3 (B ← A = sin θ/θ, C ← B = (1 − cos θ)/θ², a
    shortcut a library may take for "V ≈ R near 0"): V − R = −½Φ + O(θ²), an error of first
    order, ≈ θ/2 relative, wrong from θ ≈ 2e-15 up to the switch.
``bad-quat-log-sign``  S³ log 2 atan2(‖v‖, w)/‖v‖ · v without replacing q by −q when w < 0:
    for w < 0 it returns the non-principal vector, ‖φ‖ ∈ (π, 2π], instead of the principal one
    (a valid logarithm of the quaternion but not of the principal branch the ops define). Only
    where ‖v‖ < 1e-4 (q ≈ −1) its series 2/w · v happens to give the principal vector.
"""

from __future__ import annotations

from fractions import Fraction
from math import factorial

import numpy as np

from verify.targets.specimens import careful as c
from verify.targets.specimens.matrices import norm, vee


def _log_acos(m):
    r = m.reshape(-1, 3, 3)
    w = vee(r)
    s = norm(w)
    theta = np.arccos(np.clip(0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1), -1.0, 1.0))
    u = np.where((s > 0)[:, None], w / s[:, None], 0.0)
    return theta[:, None] * u


def _log_sin_div(m):
    r = m.reshape(-1, 3, 3)
    w = vee(r)
    s = norm(w)
    theta = np.arctan2(s, 0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1))
    k = np.where(theta < 1e-4, 1 + theta**2 / 6, theta / np.sin(theta))
    return k[:, None] * w


def _s3_exp_unguarded(phi):
    theta = norm(phi)
    return c.quaternion(np.cos(theta / 2), (np.sin(theta / 2) / theta)[:, None] * phi)


def _s3_log_unsigned(q):
    return c.s3_log_vector(*c.quaternion_parts(q))


def _two_terms(k0: int):
    return [Fraction((-1) ** k, factorial(2 * k + k0)) for k in range(2)]


def _b_cancelling(theta):
    return (1 - np.cos(theta)) / theta**2


def _late(theta, series, closed):
    return c.switched(theta, 1e-12, series, closed)


log_acos = c.build("bad-log-acos", "SO3 log via acos: loses accuracy near 0 and near π",
                   [("SO3", "log")], so3_log=_log_acos)

log_sin_div = c.build("bad-log-sin-div", "SO3 log θ/(2 sin θ)(R − Rᵀ)^∨: fails near π",
                      [("SO3", "log")], so3_log=_log_sin_div)

no_zero_guard = c.build(
    "bad-no-zero-guard", "closed forms without a θ = 0 guard: NaN at exactly zero",
    [("SO3", "exp"), ("SE3", "V"), ("S3", "exp")],
    a=c.a_closed, b=c.b_closed, s3_exp=_s3_exp_unguarded,
)

taylor_early = c.build(
    "bad-taylor-early", "two-term series below θ = 0.5: truncation error for small θ",
    [("SO3", "exp"), ("SE3", "exp"), ("SE3", "V")],
    a=lambda t: c.switched(t, 0.5, _two_terms(1), c.a_closed),
    b=lambda t: c.switched(t, 0.5, _two_terms(2), c.b_closed),
    c=lambda t: c.switched(t, 0.5, _two_terms(3), c.c_closed),
)

taylor_late = c.build(
    "bad-taylor-late", "cancelling closed forms down to θ = 1e-12: errors for tiny θ",
    [("SO3", "exp"), ("SE3", "exp"), ("SE3", "V"), ("SE3", "V_inv")],
    a=lambda t: _late(t, c.A_SERIES, c.a_closed),
    b=lambda t: _late(t, c.B_SERIES, _b_cancelling),
    c=lambda t: _late(t, c.C_SERIES, c.c_closed),
    d=lambda t: _late(t, c.D_SERIES, lambda u: (1 - c.a_closed(u) / (2 * _b_cancelling(u)))
                      / u**2),
)

dropped_term = c.build(
    "bad-dropped-term", "C series without its θ² term below θ = 0.1",
    [("SE3", "exp"), ("SE3", "V")],
    c=lambda t: c.switched(t, 0.1, [c.C_SERIES[0], Fraction(0), *c.C_SERIES[2:]],
                           c.c_closed),
)

v_is_r = c.build(
    "bad-v-is-r", "SE3 V taken as R below θ = 1e-3: a first-order error θ/2",
    [("SE3", "V")],
    b=lambda t: c.switched(t, 1e-3, c.A_SERIES, c.b_closed),
    c=lambda t: c.switched(t, 1e-3, c.B_SERIES, c.c_closed),
)

quat_log_sign = c.build("bad-quat-log-sign", "S3 log ignoring the sign of w: non-principal "
                        "for w < 0", [("S3", "log")], s3_log=_s3_log_unsigned)

TARGETS = (log_acos, log_sin_div, no_zero_guard, taylor_early, taylor_late, dropped_term,
           v_is_r, quat_log_sign)
