"""Rotation blocks shared by the groups: skew matrices, projection onto SO(n), principal logs.

The principal logs read the angle with atan2 from the antisymmetric and symmetric parts of an
exactly orthogonal matrix (no acos near 0, no division by sin θ near π) and, past π/2, the
axis from the symmetric part (Q + Qᵀ)/2 − cos θ·I = (1 − cos θ) u uᵀ.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.precise.mp.errors import NotInGroupError
from reference.precise.mp.matrices import Matrix, det_exact, polar


def skew(v: Sequence) -> Matrix:
    """v^, the matrix of w ↦ v × w."""
    x, y, z = (mpmath.mpf(c) for c in v)
    zero = mpmath.mpf(0)
    return [[zero, -z, y], [z, zero, -x], [-y, x, zero]]


def unskew(m: Matrix) -> list[mpmath.mpf]:
    """The vector of the antisymmetric part of m (exactly v for m = v^)."""
    return [(m[2][1] - m[1][2]) / 2, (m[0][2] - m[2][0]) / 2, (m[1][0] - m[0][1]) / 2]


def project(r: Matrix) -> Matrix:
    """The orthogonal polar factor of any non-singular r, required to be a rotation
    (det r > 0, decided on the exact determinant)."""
    d = det_exact(r)
    if d == 0:
        raise NotInGroupError("rotation block is singular (det = 0)")
    if not d > 0:
        raise NotInGroupError(f"rotation block has det {mpmath.nstr(d, 5)} ≤ 0 "
                              "(a reflection, not a rotation)")
    return polar(r)


def so2_angle(q: Matrix) -> mpmath.mpf:
    """θ ∈ (−π, π] of an exactly orthogonal 2×2 rotation."""
    theta = mpmath.atan2(q[1][0], q[0][0])
    return -theta if theta == -mpmath.pi else theta


def so3_log(q: Matrix) -> tuple[list[mpmath.mpf], mpmath.mpf]:
    """(φ, θ) with exp(φ^) = q, θ = ‖φ‖ ∈ [0, π], for an exactly orthogonal q with det 1.

    At θ = π exactly (q symmetric) both ±φ are logs; the one whose largest component is
    positive is returned.
    """
    a = unskew(q)  # sin θ · u
    s = mpmath.sqrt(mpmath.fdot(a, a))
    c = (q[0][0] + q[1][1] + q[2][2] - 1) / 2
    theta = mpmath.atan2(s, c)
    if theta == 0:
        return [mpmath.mpf(0)] * 3, theta
    if c >= 0:
        return [theta / s * x for x in a], theta
    one_minus_c = 1 - c
    sym = [[(q[i][j] + q[j][i]) / 2 - (c if i == j else 0) for j in range(3)] for i in range(3)]
    k = max(range(3), key=lambda i: sym[i][i])
    norm = mpmath.sqrt(sym[k][k] * one_minus_c)
    u = [sym[i][k] / norm for i in range(3)]  # u_k > 0
    if mpmath.fdot(u, a) < 0:
        u = [-x for x in u]
    return [theta * x for x in u], theta
