"""Independent references for the specimen tests: mpmath matrix exponentials at 30 digits.

Nothing here uses a closed form: SO(3)/SE(3) exp are ``mpmath.expm`` of the Lie-algebra matrix,
V is its defining series Σ φ^ⁿ/(n+1)! summed to convergence, V⁻¹ its mpmath inverse,
and S³ exp the first column of expm of the left-multiplication matrix of the pure quaternion
(0, φ/2). Inputs are taken as exact binary floats.
"""

from __future__ import annotations

import mpmath
import numpy as np

DPS = 30
EPS = float(np.finfo(np.float64).eps)


def _hat(x, y, z):
    return [[0, -z, y], [z, 0, -x], [-y, x, 0]]


def _mp(v):
    return [mpmath.mpf(float(a)) for a in v]


def _floats(m, rows, cols):
    return np.array([[float(m[i, j]) for j in range(cols)] for i in range(rows)]).ravel()


def so3_exp(phi) -> np.ndarray:
    with mpmath.workdps(DPS):
        return _floats(mpmath.expm(mpmath.matrix(_hat(*_mp(phi)))), 3, 3)


def se3_exp(xi) -> np.ndarray:
    with mpmath.workdps(DPS):
        x, y, z, a, b, c = _mp(xi)
        h = _hat(x, y, z)
        m = mpmath.matrix([h[0] + [a], h[1] + [b], h[2] + [c], [0, 0, 0, 0]])
        return _floats(mpmath.expm(m), 4, 4)


def _v_mp(phi):
    """V = Σ φ^ⁿ/(n+1)!, summed until the terms are below the working precision."""
    h = mpmath.matrix(_hat(*_mp(phi)))
    total = mpmath.eye(3)
    term = mpmath.eye(3)
    tiny = mpmath.mpf(10) ** (-DPS - 5)
    n = 0
    while True:
        n += 1
        term = term * h / (n + 1)
        total += term
        if mpmath.mnorm(term, 1) < tiny and n > 2:
            return total


def se3_v(phi) -> np.ndarray:
    with mpmath.workdps(DPS):
        return _floats(_v_mp(phi), 3, 3)


def se3_v_inv(phi) -> np.ndarray:
    with mpmath.workdps(DPS):
        return _floats(mpmath.inverse(_v_mp(phi)), 3, 3)


def s3_exp(phi) -> np.ndarray:
    """[w, x, y, z] of exp((0, φ/2))."""
    with mpmath.workdps(DPS):
        a, b, c = (v / 2 for v in _mp(phi))
        left = mpmath.matrix([[0, -a, -b, -c], [a, 0, -c, b], [b, c, 0, -a], [c, -b, a, 0]])
        e = mpmath.expm(left)
        return np.array([float(e[i, 0]) for i in range(4)])


REFERENCE = {
    ("SO3", "exp"): so3_exp,
    ("SE3", "exp"): se3_exp,
    ("SE3", "V"): lambda xi: se3_v(xi[:3]),
    ("SE3", "V_inv"): lambda xi: se3_v_inv(xi[:3]),
    ("S3", "exp"): s3_exp,
}


def reference(group: str, op: str, inputs: np.ndarray) -> np.ndarray:
    return np.array([REFERENCE[(group, op)](row) for row in inputs])


def error_eps(out: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per point: max |out − ref| / (max |ref| · ε); NaN or inf outputs count as inf."""
    diff = np.max(np.abs(out - ref), axis=1) / (np.max(np.abs(ref), axis=1) * EPS)
    return np.where(np.all(np.isfinite(out), axis=1), diff, np.inf)


def directions(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def rotation_vectors(thetas, seed: int = 7) -> np.ndarray:
    """One float rotation vector per θ, along fixed random directions."""
    thetas = np.asarray(thetas, dtype=float)
    return thetas[:, None] * directions(len(thetas), seed)


def _square(flat_values, dim):
    return mpmath.matrix([[mpmath.mpf(float(flat_values[i * dim + j])) for j in range(dim)]
                          for i in range(dim)])


def compose(a, b, dim: int) -> np.ndarray:
    """The exact product of two float matrices, rounded."""
    with mpmath.workdps(DPS):
        return _floats(_square(a, dim) * _square(b, dim), dim, dim)


def inverse(m, dim: int) -> np.ndarray:
    """The matrix inverse of the exact float matrix, rounded."""
    with mpmath.workdps(DPS):
        return _floats(mpmath.inverse(_square(m, dim)), dim, dim)


def act(m, p, dim: int) -> np.ndarray:
    """M·p for SO(3) (dim 3); the dehomogenised M·[p; 1] for 4×4 matrices."""
    with mpmath.workdps(DPS):
        mat = _square(m, dim)
        if dim == 3:
            return _floats(mat * mpmath.matrix(_mp(p)), 3, 1)
        y = mat * mpmath.matrix(_mp(p) + [mpmath.mpf(1)])
        return np.array([float(y[i] / y[3]) for i in range(3)])
