"""The seed note's formulas (shared/seed/rodrigues-note.zh.txt), implemented literally in float.

Each formula is written as printed, with θ = ‖φ‖ = sqrt(φᵀφ) and u = φ/θ, in the note's
convention (``reference.conventions.NOTE``: [φ, ρ], wxyz, 4×4 matrices). They are specimens:
the point is to measure them, not to use them. θ = sqrt(φᵀφ) underflows to 0 for
‖φ‖ ≲ 1e-162, so "NaN at θ = 0" holds there too. What each one gets wrong:

``note-eq1``   (1) R = I + sin θ [u×] + (1 − cos θ)[u×]²: NaN at θ = 0 (u = 0/0).
``note-eq2``   (2) R = cos θ I + sin θ [u×] + (1 − cos θ) uuᵀ: NaN at θ = 0. (4) is (1)/(2)
               with φ = ωΔt: for Δt = 1 the same arithmetic, so it has no specimen of its own.
``note-eq3-raw``  (3) first form R = I + A Φ + B Φ², A = sin θ/θ, B = (1 − cos θ)/θ²;
               (11) first form V = I + B Φ + C Φ², C = (θ − sin θ)/θ³; (12) V⁻¹ =
               I − ½Φ + (1 − A/(2B))/θ² Φ²; SE(3) exp = [R Vρ; 0 1]. NaN at θ = 0; B and C
               cancel catastrophically for small θ (B = 0 once cos θ rounds to 1, θ ≲ 1e-8),
               which V shows (its BΦ term) while R hides it (BΦ² is below rounding).
``note-eq3-outer``  the second forms: (3) R = cos θ I + A Φ + B φφᵀ, (11) V = A I + B Φ + C φφᵀ.
``note-eq5``   (5) as printed, R ≈ I − [φ×] + ½(φφᵀ − ‖φ‖² I): the sign of the first-order
               term is wrong (this is the approximation of Rᵀ), an error ≈ 2θ at every small θ.
``note-eq6``   (6) as printed, R ≈ I − [φ×]: the same sign error.
``note-program-raw``  the step-by-step program of §3 and §6: A, B, C = (1 − A)/θ², R, V,
               exp = [R Vρ; 0 1] (the note prints "Vu"; its own derivation above gives Vρ, which
               is used), and (12) for V⁻¹ with the program's A and B. No Taylor switch.
``note-program-taylor``  the same program with the note's series for A, B, C "when θ² is
               small" (see the switch below) — including its printed C = 1/6 − θ²/120 + θ⁴/720,
               whose θ⁴ coefficient should be 1/5040. V⁻¹ keeps (12), for which the note gives
               no series: NaN at θ = 0, and (12)'s cancellation (with B's) above the switch.
``note-program-taylor-loose``  the same with the looser reading θ² < 1e-2 (θ < 0.1), where
               the printed C coefficient shows: V is off by (1/720 − 1/5040) θ⁴ Φ², ≈ 1e-9 at
               θ = 0.1.
``note-quaternion``  §4's quaternion [cos(θ/2), φ/‖φ‖ sin(θ/2)] as S³ exp: NaN at θ = 0.
``note-quaternion-2nd``  §4's second-order δq = [1 − ‖φ‖²/8, φ/2]: error ≈ θ³/48 in the vector
               part, and not of unit norm.

The switch "当 θ² 为小值时" (when θ² is small) is read as: use the series while the term the
note drops, O(θ⁶), is below rounding, θ⁶ < ε, i.e. θ² < ε^(1/3) (θ < 2.5e-3 in float64,
θ < 0.07 in float32), with ε the machine epsilon of the case's dtype. This is the most
favourable reading of a truncation at θ⁴. There the printed C coefficient is harmless (its
error (1/720 − 1/5040) θ⁴ multiplies Φ² ~ θ², below 1e-19), B = (1 − cos θ)/θ² just above the
switch costs V a few ε, and V⁻¹ by (12) loses up to ~1e4 ε. ``note-program-taylor-loose``
shows the printed coefficient.
"""

from __future__ import annotations

import numpy as np

from reference.conventions import NOTE
from verify.targets.base import Target
from verify.targets.specimens.matrices import eye, flat, hat, outer, quiet, scale, se3_matrix

VERSION = "2022-05-19"
DTYPES = ("float64", "float32")


def _theta(phi: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(phi * phi, axis=1))  # θ = sqrt(φᵀφ), as the program writes it


def _ab(theta):
    return np.sin(theta) / theta, (1 - np.cos(theta)) / theta**2


def theta_sq_switch(dtype) -> float:
    """The note's "θ² is small", read as θ² < ε^(1/3) (see the module docstring)."""
    return float(np.finfo(dtype).eps) ** (1.0 / 3.0)


LOOSE_THETA_SQ_SWITCH = 1e-2


def _abc_taylor(theta, switch=None):
    """A, B, C of the program with the note's series (printed coefficients) below the switch."""
    t2 = theta * theta
    a_closed, b_closed = _ab(theta)
    c_closed = (1 - a_closed) / t2
    small = t2 < (theta_sq_switch(theta.dtype) if switch is None else switch)
    a = np.where(small, 1 - t2 / 6 + t2 * t2 / 120, a_closed)
    b = np.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, b_closed)
    c = np.where(small, 1.0 / 6 - t2 / 120 + t2 * t2 / 720, c_closed)
    return a, b, c


def _abc_raw(theta):
    a, b = _ab(theta)
    return a, b, (1 - a) / theta**2


def _v_inv_eq12(phi, a, b, theta):
    p = hat(phi)
    d = (1 - a / (2 * b)) / theta**2
    return flat(eye(len(phi), phi.dtype) - 0.5 * p + scale(d, p @ p))


def _rotation_skew(phi, a, b):
    p = hat(phi)
    return eye(len(phi), phi.dtype) + scale(a, p) + scale(b, p @ p)


def _v_skew(phi, b, c):
    p = hat(phi)
    return eye(len(phi), phi.dtype) + scale(b, p) + scale(c, p @ p)


def _split(xi):
    return xi[:, :3], xi[:, 3:]


def _target(name: str, description: str) -> Target:
    return Target(name, VERSION, convention=NOTE, dtypes=DTYPES, description=description)


# (1) and (2): the unit-axis forms.

eq1 = _target("note-eq1", "note eq. (1): R = I + sin θ [u×] + (1 − cos θ)[u×]²")


@eq1.op("SO3", "exp")
@quiet
def _eq1_exp(phi):
    theta = _theta(phi)
    u = hat(phi / theta[:, None])
    return flat(eye(len(phi), phi.dtype) + scale(np.sin(theta), u)
                + scale(1 - np.cos(theta), u @ u))


eq2 = _target("note-eq2", "note eq. (2): R = cos θ I + sin θ [u×] + (1 − cos θ) uuᵀ")


@eq2.op("SO3", "exp")
@quiet
def _eq2_exp(phi):
    theta = _theta(phi)
    u = phi / theta[:, None]
    return flat(scale(np.cos(theta), eye(len(phi), phi.dtype)) + scale(np.sin(theta), hat(u))
                + scale(1 - np.cos(theta), outer(u)))


# (3), (11), (12): the rotation-vector forms.

eq3_raw = _target("note-eq3-raw", "note eqs. (3), (11), (12), first forms, no Taylor switch")


@eq3_raw.op("SO3", "exp")
@quiet
def _eq3_exp(phi):
    theta = _theta(phi)
    return flat(_rotation_skew(phi, *_ab(theta)))


def _c_eq11(theta):
    return (theta - np.sin(theta)) / theta**3


@eq3_raw.op("SE3", "V")
@quiet
def _eq11_v(xi):
    phi, _ = _split(xi)
    theta = _theta(phi)
    return flat(_v_skew(phi, _ab(theta)[1], _c_eq11(theta)))


@eq3_raw.op("SE3", "V_inv")
@quiet
def _eq12_v_inv(xi):
    phi, _ = _split(xi)
    theta = _theta(phi)
    return _v_inv_eq12(phi, *_ab(theta), theta)


@eq3_raw.op("SE3", "exp")
@quiet
def _eq3_se3_exp(xi):
    phi, rho = _split(xi)
    theta = _theta(phi)
    a, b = _ab(theta)
    v = _v_skew(phi, b, _c_eq11(theta))
    return se3_matrix(_rotation_skew(phi, a, b), (v @ rho[:, :, None])[:, :, 0])


eq3_outer = _target("note-eq3-outer", "note eqs. (3) and (11), second forms (with φφᵀ)")


def _rotation_outer(phi, theta):
    a, b = _ab(theta)
    return (scale(np.cos(theta), eye(len(phi), phi.dtype)) + scale(a, hat(phi))
            + scale(b, outer(phi)))


def _v_outer(phi, theta):
    a, b = _ab(theta)
    return (scale(a, eye(len(phi), phi.dtype)) + scale(b, hat(phi))
            + scale(_c_eq11(theta), outer(phi)))


@eq3_outer.op("SO3", "exp")
@quiet
def _eq3_outer_exp(phi):
    return flat(_rotation_outer(phi, _theta(phi)))


@eq3_outer.op("SE3", "V")
@quiet
def _eq11_outer_v(xi):
    phi, _ = _split(xi)
    return flat(_v_outer(phi, _theta(phi)))


@eq3_outer.op("SE3", "exp")
@quiet
def _eq3_outer_se3_exp(xi):
    phi, rho = _split(xi)
    theta = _theta(phi)
    v = _v_outer(phi, theta)
    return se3_matrix(_rotation_outer(phi, theta), (v @ rho[:, :, None])[:, :, 0])


# (5) and (6): the small-angle forms, as printed.

eq5 = _target("note-eq5", "note eq. (5) as printed: R ≈ I − [φ×] + ½(φφᵀ − ‖φ‖² I)")


@eq5.op("SO3", "exp")
@quiet
def _eq5_exp(phi):
    i = eye(len(phi), phi.dtype)
    return flat(i - hat(phi) + 0.5 * (outer(phi) - scale(np.sum(phi * phi, axis=1), i)))


eq6 = _target("note-eq6", "note eq. (6) as printed: R ≈ I − [φ×]")


@eq6.op("SO3", "exp")
@quiet
def _eq6_exp(phi):
    return flat(eye(len(phi), phi.dtype) - hat(phi))


# The step-by-step programs of §3 and §6.


def _program(name: str, abc, description: str) -> Target:
    target = _target(name, description)

    @quiet
    def so3_exp(phi):
        a, b, _ = abc(_theta(phi))
        return flat(_rotation_skew(phi, a, b))

    @quiet
    def se3_exp(xi):
        phi, rho = _split(xi)
        a, b, c = abc(_theta(phi))
        v = _v_skew(phi, b, c)
        return se3_matrix(_rotation_skew(phi, a, b), (v @ rho[:, :, None])[:, :, 0])

    @quiet
    def se3_v(xi):
        phi, _ = _split(xi)
        _, b, c = abc(_theta(phi))
        return flat(_v_skew(phi, b, c))

    @quiet
    def se3_v_inv(xi):
        phi, _ = _split(xi)
        theta = _theta(phi)
        a, b, _ = abc(theta)
        return _v_inv_eq12(phi, a, b, theta)

    target.add("SO3", "exp", so3_exp)
    target.add("SE3", "exp", se3_exp)
    target.add("SE3", "V", se3_v)
    target.add("SE3", "V_inv", se3_v_inv)
    return target


program_raw = _program("note-program-raw", _abc_raw,
                       "the note's program: A, B, C = (1 − A)/θ², R, V, exp; (12) for V⁻¹")
program_taylor = _program("note-program-taylor", _abc_taylor,
                          "the note's program with its series for θ² < ε^(1/3) "
                          "(printed C coefficients)")
program_taylor_loose = _program("note-program-taylor-loose",
                                lambda t: _abc_taylor(t, LOOSE_THETA_SQ_SWITCH),
                                "the note's program with its series for θ² < 1e-2 "
                                "(printed C coefficients)")


# §4: quaternions (S³ tangent φ, half angle).


def _quaternion(w, v, convention=NOTE):
    if convention.quaternion_order == "wxyz":
        return np.concatenate([w[:, None], v], axis=1)
    return np.concatenate([v, w[:, None]], axis=1)


quaternion = _target("note-quaternion", "note §4: q = [cos(θ/2), φ/‖φ‖ sin(θ/2)]")


@quaternion.op("S3", "exp")
@quiet
def _quaternion_exp(phi):
    theta = _theta(phi)
    return _quaternion(np.cos(theta / 2), phi / theta[:, None] * np.sin(theta / 2)[:, None])


quaternion_2nd = _target("note-quaternion-2nd", "note §4: δq = [1 − ‖φ‖²/8, φ/2]")


@quaternion_2nd.op("S3", "exp")
@quiet
def _quaternion_2nd_exp(phi):
    return _quaternion(1 - np.sum(phi * phi, axis=1) / 8, phi / 2)


TARGETS = (eq1, eq2, eq3_raw, eq3_outer, eq5, eq6, program_raw, program_taylor,
           program_taylor_loose, quaternion, quaternion_2nd)
