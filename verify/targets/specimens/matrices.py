"""Batched structural matrices of the specimens: φ^, φφᵀ, vee and the layouts of elements.

Every function takes and returns stacks: vectors (n, 3), matrices (n, 3, 3). They keep the
dtype of their input, so the same specimen code runs in float64 and float32.
"""

from __future__ import annotations

import functools

import numpy as np


def hat(phi: np.ndarray) -> np.ndarray:
    """φ^ = [φ×], the skew matrix with φ^ v = φ × v."""
    x, y, z = phi[:, 0], phi[:, 1], phi[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(len(phi), 3, 3)


def vee(m: np.ndarray) -> np.ndarray:
    """(M − Mᵀ)^∨ / 2 for a stack of 3×3 matrices (the axial vector of the skew part)."""
    return 0.5 * np.stack(
        [m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], axis=1
    )


def outer(phi: np.ndarray) -> np.ndarray:
    """φφᵀ."""
    return phi[:, :, None] * phi[:, None, :]


def eye(n: int, dtype) -> np.ndarray:
    return np.broadcast_to(np.eye(3, dtype=dtype), (n, 3, 3))


def scale(c: np.ndarray, m: np.ndarray) -> np.ndarray:
    """c_k · M_k for a stack of scalars and a stack of matrices."""
    return c[:, None, None] * m


def norm(v: np.ndarray) -> np.ndarray:
    """‖v‖ of 3-vectors without under- or overflow of the squares."""
    return np.hypot(np.hypot(v[:, 0], v[:, 1]), v[:, 2])


def flat(m: np.ndarray) -> np.ndarray:
    """Stack of matrices → (n, rows·cols), row-major."""
    return np.ascontiguousarray(m).reshape(m.shape[0], int(np.prod(m.shape[1:])))


def se3_matrix(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    """[R t; 0 1] as (n, 16), row-major."""
    n = r.shape[0]
    out = np.zeros((n, 4, 4), dtype=r.dtype)
    out[:, :3, :3] = r
    out[:, :3, 3] = t
    out[:, 3, 3] = 1
    return flat(out)


def quiet(function):
    """Run a specimen op with floating-point warnings off: NaN at θ = 0 is the point of some."""

    @functools.wraps(function)
    def wrapper(*args):
        with np.errstate(all="ignore"):
            return function(*args)

    return wrapper
