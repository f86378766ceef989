"""Hamilton quaternions [w, x, y, z] of ``mpf``: product, conjugate, rotation matrix, and back.

The rotation of a unit quaternion q is v ↦ q v q* (v a pure quaternion), the convention of the
seed note and of every library this suite targets; ``rotation_matrix`` builds it column by
column from exactly that product, so the matrix is defined by the quaternion algebra rather
than by a typed formula.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.precise.mp.errors import NotInGroupError
from reference.precise.mp.matrices import Matrix, transpose

Quaternion = list[mpmath.mpf]


class ZeroQuaternionError(NotInGroupError):
    """A zero quaternion was given where a rotation is needed."""


def product(p: Sequence, q: Sequence) -> Quaternion:
    """The Hamilton product p q."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        mpmath.fdot([pw, -px, -py, -pz], [qw, qx, qy, qz]),
        mpmath.fdot([pw, px, py, pz], [qx, qw, qz, -qy]),
        mpmath.fdot([pw, -px, py, pz], [qy, qz, qw, qx]),
        mpmath.fdot([pw, px, -py, pz], [qz, qy, qx, qw]),
    ]


def _exact_dot(a: Sequence, b: Sequence) -> mpmath.mpf:
    total = mpmath.mpf(0)
    for x, y in zip(a, b):
        total = mpmath.fadd(total, mpmath.fmul(x, y, exact=True), exact=True)
    return total


def product_exact(p: Sequence, q: Sequence) -> Quaternion:
    """p q without rounding."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        _exact_dot([pw, -px, -py, -pz], [qw, qx, qy, qz]),
        _exact_dot([pw, px, py, pz], [qx, qw, qz, -qy]),
        _exact_dot([pw, -px, py, pz], [qy, qz, qw, qx]),
        _exact_dot([pw, px, -py, pz], [qz, qy, qx, qw]),
    ]


def rotation_matrix_scaled(q: Sequence) -> Matrix:
    """|q|² R(q/|q|), exactly: column i is the vector part of q eᵢ q*. Its rows are exactly
    orthogonal with norm |q|², so products with it keep exact zeros."""
    zero, one = mpmath.mpf(0), mpmath.mpf(1)
    cols = [product_exact(product_exact(q, [zero] + [one if i == j else zero for j in range(3)]),
                          conjugate(q))[1:] for i in range(3)]
    return transpose(cols)


def conjugate(q: Sequence) -> Quaternion:
    return [q[0], -q[1], -q[2], -q[3]]


def norm(q: Sequence) -> mpmath.mpf:
    return mpmath.sqrt(mpmath.fdot(q, q))


def normalized(q: Sequence) -> Quaternion:
    n = norm(q)
    if n == 0:
        raise ZeroQuaternionError("zero quaternion")
    return [x / n for x in q]


def left_matrix(q: Sequence) -> Matrix:
    """L(q), the 4×4 real matrix of p ↦ q p; L is an algebra homomorphism, so
    expm(L(p)) = L(e^p) and the first column of L(q) is q."""
    w, x, y, z = q
    return [[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]]


def rotate(q: Sequence, v: Sequence) -> list[mpmath.mpf]:
    """The vector part of q v q* / |q|² (the rotation of the normalised q applied to v)."""
    n2 = mpmath.fdot(q, q)
    if n2 == 0:
        raise ZeroQuaternionError("zero quaternion")
    r = product(product(q, [mpmath.mpf(0), *v]), conjugate(q))
    return [c / n2 for c in r[1:]]


def rotation_matrix(q: Sequence) -> Matrix:
    """R(q/|q|): column i is the rotation of the i-th unit vector."""
    one, zero = mpmath.mpf(1), mpmath.mpf(0)
    cols = [rotate(q, [one if i == j else zero for j in range(3)]) for i in range(3)]
    return transpose(cols)


def from_rotation(r: Matrix) -> Quaternion:
    """The unit quaternion of an orthogonal rotation matrix, w ≥ 0 (Shepperd's method: the
    largest of 4w², 4x², 4y², 4z² is taken from the diagonal, so no division by a small
    number, and the other three from the off-diagonal sums and differences)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r
    one = mpmath.mpf(1)
    squares = [
        one + r00 + r11 + r22,
        one + r00 - r11 - r22,
        one - r00 + r11 - r22,
        one - r00 - r11 + r22,
    ]  # 4w², 4x², 4y², 4z²
    k = max(range(4), key=lambda i: squares[i])
    big = mpmath.sqrt(squares[k])  # 2·|component k|
    pairs = {  # 4·(product of component k with each component)
        0: [None, r21 - r12, r02 - r20, r10 - r01],
        1: [r21 - r12, None, r01 + r10, r02 + r20],
        2: [r02 - r20, r01 + r10, None, r12 + r21],
        3: [r10 - r01, r02 + r20, r12 + r21, None],
    }[k]
    q = [big / 2 if i == k else pairs[i] / (2 * big) for i in range(4)]
    if q[0] < 0:
        q = [-c for c in q]
    return q
