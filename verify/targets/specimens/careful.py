"""``careful``: a float implementation written to be accurate everywhere (the control specimen).

The known-bad specimens (``known_bad``) are this implementation with one piece replaced, so
each defect is isolated. Pieces (θ = ‖φ‖ computed without under/overflow):

A = sin θ/θ                 series 1 − θ²/6 + θ⁴/120 for θ < 1e-4 (only θ = 0 needs it)
B = (1 − cos θ)/θ²          computed as 2 sin²(θ/2)/θ², which does not cancel; series for θ < 1e-4
C = (θ − sin θ)/θ³          cancels like ε/θ²: series Σ (−1)^k θ^(2k)/(2k+3)!, k ≤ 4, for θ < 0.1
D = (1 − A/(2B))/θ²         cancels too: series 1/12 + θ²/720 + θ⁴/30240 + … for θ < 0.1

SO(3) exp R = I + A Φ + B Φ²; SE(3) V = I + B Φ + C Φ², V⁻¹ = I − ½Φ + D Φ², exp = [R Vρ; 0 1].
SO(3) log: θ = atan2(‖w‖, (tr R − 1)/2) with w = (R − Rᵀ)^∨/2 = sin θ u; φ = (θ/sin θ) w away
from π; for (tr R − 1)/2 < −½ the axis comes from the symmetric part (R + Rᵀ)/2 − cos θ I =
(1 − cos θ) uuᵀ, its largest column, with the sign of w. S³ exp [cos(θ/2), sin(θ/2)/θ · φ];
S³ log 2 atan2(‖v‖, w)/‖v‖ · v after replacing q by −q when w < 0 (principal, ‖φ‖ ≤ π).

The thresholds are where the series error (first omitted term) and the closed form's
rounding error are both below a few ε; the test suite measures them against mpmath.
"""

from __future__ import annotations

from fractions import Fraction
from math import factorial

# typing, not collections.abc: Coefficient is subscripted at run time (Python 3.8).
from typing import Callable, Sequence  # noqa: UP035

import numpy as np

from reference.conventions import NOTE
from verify.targets.base import Target
from verify.targets.specimens.matrices import (
    eye,
    flat,
    hat,
    norm,
    quiet,
    scale,
    se3_matrix,
    vee,
)

VERSION = "1"

Coefficient = Callable[[np.ndarray], np.ndarray]


def series(t2: np.ndarray, coefficients: Sequence[Fraction]) -> np.ndarray:
    """Σ c_k (θ²)^k by Horner's rule."""
    total = np.zeros_like(t2) + float(coefficients[-1])
    for c in reversed(coefficients[:-1]):
        total = total * t2 + float(c)
    return total


def switched(theta, below: float, coefficients, closed: Coefficient) -> np.ndarray:
    """``coefficients`` as a series in θ² for θ < ``below``, ``closed(θ)`` elsewhere."""
    return np.where(theta < below, series(theta * theta, coefficients), closed(theta))


A_SERIES = [Fraction((-1) ** k, factorial(2 * k + 1)) for k in range(3)]
B_SERIES = [Fraction((-1) ** k, factorial(2 * k + 2)) for k in range(3)]
C_SERIES = [Fraction((-1) ** k, factorial(2 * k + 3)) for k in range(5)]
D_SERIES = [Fraction(1, 12), Fraction(1, 720), Fraction(1, 30240), Fraction(1, 1209600),
            Fraction(1, 47900160)]


def a_closed(theta):
    return np.sin(theta) / theta


def b_closed(theta):
    h = np.sin(theta / 2) / theta
    return 2 * h * h


def c_closed(theta):
    return (theta - np.sin(theta)) / theta**3


def a_coef(theta):
    return switched(theta, 1e-4, A_SERIES, a_closed)


def b_coef(theta):
    return switched(theta, 1e-4, B_SERIES, b_closed)


def c_coef(theta):
    return switched(theta, 0.1, C_SERIES, c_closed)


def d_coef(theta):
    return switched(theta, 0.1, D_SERIES,
                    lambda t: (1 - a_closed(t) / (2 * b_closed(t))) / t**2)


def _split(xi):
    return xi[:, :3], xi[:, 3:]


def rotation(phi, a: Coefficient, b: Coefficient):
    theta = norm(phi)
    p = hat(phi)
    return eye(len(phi), phi.dtype) + scale(a(theta), p) + scale(b(theta), p @ p)


def v_matrix(phi, b: Coefficient, c: Coefficient):
    theta = norm(phi)
    p = hat(phi)
    return eye(len(phi), phi.dtype) + scale(b(theta), p) + scale(c(theta), p @ p)


def v_inverse(phi, d: Coefficient):
    p = hat(phi)
    return eye(len(phi), phi.dtype) - 0.5 * p + scale(d(norm(phi)), p @ p)


def log_generic(w, s, theta):
    """φ = (θ/sin θ) w with w = sin θ u, s = ‖w‖; series 1 + θ²/6 + 7θ⁴/360 near 0."""
    k = np.where(theta < 1e-4, series(theta * theta, [Fraction(1), Fraction(1, 6),
                                                      Fraction(7, 360)]), theta / s)
    return k[:, None] * w


def log_near_pi(r, w, c, theta):
    """φ = θ u with u from (R + Rᵀ)/2 − cos θ I = (1 − cos θ) uuᵀ, signed like w."""
    n = len(r)
    sym = 0.5 * (r + np.swapaxes(r, 1, 2)) - scale(c, eye(n, r.dtype))
    j = np.argmax(np.diagonal(sym, axis1=1, axis2=2), axis=1)
    rows = np.arange(n)
    column = sym[rows, :, j]
    u = column / np.sqrt(sym[rows, j, j] * (1 - c))[:, None]
    sign = np.where(np.sum(u * w, axis=1) < 0, -1.0, 1.0)
    return (theta * sign)[:, None] * u


def so3_log_careful(m):
    r = m.reshape(-1, 3, 3)
    w = vee(r)
    s = norm(w)
    c = 0.5 * (r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2] - 1)
    theta = np.arctan2(s, c)
    return np.where((c < -0.5)[:, None], log_near_pi(r, w, c, theta),
                    log_generic(w, s, theta))


def quaternion_parts(q, convention=NOTE):
    if convention.quaternion_order == "wxyz":
        return q[:, 0], q[:, 1:]
    return q[:, 3], q[:, :3]


def quaternion(w, v, convention=NOTE):
    if convention.quaternion_order == "wxyz":
        return np.concatenate([w[:, None], v], axis=1)
    return np.concatenate([v, w[:, None]], axis=1)


def s3_exp_careful(phi):
    theta = norm(phi)
    k = switched(theta, 1e-4, [Fraction(1, 2), Fraction(-1, 48), Fraction(1, 3840)],
                 lambda t: np.sin(t / 2) / t)
    return quaternion(np.cos(theta / 2), k[:, None] * phi)


def s3_log_vector(w, v):
    """2 atan2(‖v‖, w)/‖v‖ · v, with the series 2/w (1 − x²/3 + x⁴/5), x = ‖v‖/w, near 0."""
    n = norm(v)
    x2 = (n / w) ** 2
    k = np.where(n < 1e-4, 2 / w * series(x2, [Fraction(1), Fraction(-1, 3), Fraction(1, 5)]),
                 2 * np.arctan2(n, w) / n)
    return k[:, None] * v


def s3_log_careful(q):
    w, v = quaternion_parts(q)
    flip = np.where(w < 0, -1.0, 1.0)
    return s3_log_vector(w * flip, v * flip[:, None])


def build(
    name: str,
    description: str,
    ops: Sequence[tuple[str, str]],
    *,
    a: Coefficient = a_coef,
    b: Coefficient = b_coef,
    c: Coefficient = c_coef,
    d: Coefficient = d_coef,
    so3_log=so3_log_careful,
    s3_exp=s3_exp_careful,
    s3_log=s3_log_careful,
) -> Target:
    """A target offering ``ops`` from these pieces (the defaults are the careful ones)."""

    def so3_exp(phi):
        return flat(rotation(phi, a, b))

    def se3_exp(xi):
        phi, rho = _split(xi)
        t = (v_matrix(phi, b, c) @ rho[:, :, None])[:, :, 0]
        return se3_matrix(rotation(phi, a, b), t)

    def se3_v(xi):
        return flat(v_matrix(_split(xi)[0], b, c))

    def se3_v_inv(xi):
        return flat(v_inverse(_split(xi)[0], d))

    available = {
        ("SO3", "exp"): so3_exp,
        ("SO3", "log"): so3_log,
        ("SE3", "exp"): se3_exp,
        ("SE3", "V"): se3_v,
        ("SE3", "V_inv"): se3_v_inv,
        ("S3", "exp"): s3_exp,
        ("S3", "log"): s3_log,
    }
    target = Target(name, VERSION, convention=NOTE, dtypes=("float64",), description=description)
    for key in ops:
        target.add(*key, quiet(available[key]))
    return target


ALL_OPS = (("SO3", "exp"), ("SO3", "log"), ("SE3", "exp"), ("SE3", "V"), ("SE3", "V_inv"),
           ("S3", "exp"), ("S3", "log"))

careful = build("careful", "accurate float code: guarded series, atan2 log, π branch", ALL_OPS)

TARGETS = (careful,)
