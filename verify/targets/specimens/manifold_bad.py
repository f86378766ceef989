"""Known-bad specimens of the manifold and axis–angle operations: the exemplary's slerp, ⊖
and axis–angle with one classic mistake each, which a gate must catch where it breaks and
nowhere else.

``bad-slerp-unguarded``  S³ slerp by the sine-ratio form (sin((1 − t)Ω) q₀ + sin(tΩ) q₁)/sin Ω
    with Ω = atan2(‖v‖, w) of q̄₀q₁ (accurate at every angle) and no guard for sin Ω = 0: NaN
    where q₁ = q₀ exactly (q̄₀q₀ has v = 0 exactly, so Ω = 0), and near q₁ = −q₀ (rotation
    angle between them near 2π) its two terms, each ≈ 1/sin Ω, cancel: 1e4 eps past what the
    inputs force. Accurate everywhere else.
``bad-slerp-nlerp``  S³ slerp that switches to the normalised linear interpolation
    (1 − t) q₀ + t q₁, normalised, when cos Ω > 0.9995 (the cut-off of much graphics code):
    nlerp is off the arc by O(Ω³), about 1e-5 relative just below the cut-off (rotation angle
    2Ω ≈ 0.063), so it is wrong for rotation angles between X and Y from ≈ 1e-5 up to the
    cut-off, accurate below (Ω³ under the rounding) and above it.
``bad-slerp-acos``  S³ slerp by the sine-ratio form with Ω = acos(q₀·q₁) (the dot clipped to
    [−1, 1]; q₀ returned where sin Ω = 0): acos near ±1 turns the rounding of the dot into an
    error ≈ ε/Ω in Ω, so for nearby quaternions (rotation angles between them below ≈ 1e-2)
    and nearly antipodal ones the interpolant is off far beyond what the inputs force (and at
    rotation angles below ≈ 3e-8 the dot rounds to 1: q₀ whatever t). Accurate in between.
``bad-rminus-log-difference``  SO(3) Y ⊖ X as Log(Y) − Log(X): the two are equal only when X
    and Y commute (X near the identity, Y about X's axis); otherwise the difference is
    J_r⁻¹-shaped, off by O(θ_X) relative for nearby X and Y, so it is wrong in every regime of
    the distance X⁻¹Y wherever X is not near the identity.
``bad-axis-angle-acos``  SO(3) to_axis_angle as θ = acos((tr R − 1)/2) (clipped to [−1, 1]) and
    u = (R − Rᵀ)^∨/(2 sin θ): NaN at the identity (0/0), acos at 1 − θ²/2 turns the trace's
    rounding into an error ≈ ε/θ² in θ and so in sin θ and u for small θ (θ = 0 and NaN
    once the argument rounds to 1, below θ ≈ 1e-8), and toward π the division by sin θ → 0
    amplifies the rounding of R − Rᵀ (3e3 eps at π − 1e-2 already).
"""

from __future__ import annotations

import numpy as np

from reference.conventions import NOTE
from verify.exemplary import s3, so3
from verify.targets.base import Target
from verify.targets.specimens.matrices import quiet

VERSION = "1"
NLERP_COS = 0.9995


def _slerp_unguarded(q0, q1, t):
    d = s3.compose(s3.inverse(q0), q1)
    omega = np.arctan2(np.linalg.norm(d[:, 1:], axis=1), d[:, 0])[:, None]
    return (np.sin((1 - t) * omega) * q0 + np.sin(t * omega) * q1) / np.sin(omega)


def _slerp_nlerp(q0, q1, t):
    out = s3.slerp(q0, q1, t)
    cos = np.sum(q0 * q1, axis=1) / (np.linalg.norm(q0, axis=1) * np.linalg.norm(q1, axis=1))
    near = cos > NLERP_COS
    lerp = (1 - t) * q0 + t * q1
    out[near] = (lerp / np.linalg.norm(lerp, axis=1)[:, None])[near]
    return out


def _slerp_acos(q0, q1, t):
    dot = np.clip(np.sum(q0 * q1, axis=1), -1.0, 1.0)[:, None]
    omega = np.arccos(dot)
    s = np.sin(omega)
    safe = np.where(s == 0, 1.0, s)
    out = (np.sin((1 - t) * omega) * q0 + np.sin(t * omega) * q1) / safe
    return np.where(s == 0, q0, out)


def _rminus_log_difference(y, x):
    return so3.log(y) - so3.log(x)


def _to_axis_angle_acos(r):
    m = r.reshape(-1, 3, 3)
    theta = np.arccos(np.clip((np.trace(m, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0))
    w = np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]],
                 axis=1)
    return np.concatenate([w / (2 * np.sin(theta))[:, None], theta[:, None]], axis=1)


def _target(name: str, description: str, ops: dict) -> Target:
    t = Target(name, VERSION, convention=NOTE, dtypes=("float64",), description=description)
    for (group, op), fn in ops.items():
        t.add(group, op, quiet(fn))
    return t


slerp_unguarded = _target(
    "bad-slerp-unguarded", "S3 slerp dividing by sin Ω unguarded: NaN for equal quaternions",
    {("S3", "slerp"): _slerp_unguarded})
slerp_nlerp = _target(
    "bad-slerp-nlerp", "S3 slerp as normalised lerp when cos Ω > 0.9995: O(Ω³) off the arc",
    {("S3", "slerp"): _slerp_nlerp})
slerp_acos = _target(
    "bad-slerp-acos", "S3 slerp with Ω = acos(q₀·q₁): wrong for nearby and nearly antipodal "
    "quaternions", {("S3", "slerp"): _slerp_acos})
rminus_log_difference = _target(
    "bad-rminus-log-difference", "SO3 Y ⊖ X as Log(Y) − Log(X): wrong unless X, Y commute",
    {("SO3", "rminus"): _rminus_log_difference})

axis_angle_acos = _target(
    "bad-axis-angle-acos", "SO3 to_axis_angle by acos and a division by sin θ: fails near 0 "
    "and near π", {("SO3", "to_axis_angle"): _to_axis_angle_acos})

TARGETS = (slerp_unguarded, slerp_nlerp, slerp_acos, rminus_log_difference, axis_angle_acos)
