"""Error-free transformations in numpy (double-double arithmetic, vectorised).

The metrics measure errors to a small fraction of an ulp, so quantities such as RᵀR − I or
‖q‖² − 1 are formed without rounding error in the leading part: products by Veltkamp/Dekker
splitting, sums by Knuth's two-sum. Inputs are float64 arrays (float32 values are exact in
float64); results are (hi, lo) pairs with hi + lo equal to the exact value to ~2⁻¹⁰⁶ relative.
"""

from __future__ import annotations

import numpy as np

_SPLIT = 134217729.0  # 2**27 + 1


def two_sum(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s = a + b
    bb = s - a
    err = (a - (s - bb)) + (b - bb)
    return s, err


def _split(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def two_prod(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    err = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, err


def dd_add(x: tuple[np.ndarray, np.ndarray], y: tuple[np.ndarray, np.ndarray]):
    s, e = two_sum(x[0], y[0])
    e = e + (x[1] + y[1])
    return two_sum(s, e)


def dd_dot(a: np.ndarray, b: np.ndarray, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Σ a·b along ``axis`` as a double-double."""
    a, b = np.broadcast_arrays(np.asarray(a, np.float64), np.asarray(b, np.float64))
    a = np.moveaxis(a, axis, -1)
    b = np.moveaxis(b, axis, -1)
    p, e = two_prod(a[..., 0], b[..., 0])
    acc = (p, e)
    for k in range(1, a.shape[-1]):
        acc = dd_add(acc, two_prod(a[..., k], b[..., k]))
    return acc


def dd_gram_minus_identity(m: np.ndarray) -> np.ndarray:
    """MᵀM − I for a batch of k×k matrices (…, k, k), leading part accurate to ~2⁻¹⁰⁶."""
    m = np.asarray(m, np.float64)
    k = m.shape[-1]
    out = np.empty(m.shape, np.float64)
    eye = np.eye(k)
    for i in range(k):
        for j in range(k):
            hi, lo = dd_dot(m[..., :, i], m[..., :, j])
            hi, lo = dd_add((hi, lo), (np.full_like(hi, -eye[i, j]), np.zeros_like(hi)))
            out[..., i, j] = hi + lo
    return out
