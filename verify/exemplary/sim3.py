"""Sim(3) in batched numpy, the note's matrix form: element X = [R t; 0 a] (n, 16) row-major
with a = s⁻¹, tangent [φ, ρ, λ], s = e^λ. Only the operations that need no coefficient of
(θ, λ) are here; exp, log, the Jacobians and W, W⁻¹ are not implemented.

compose   X·Y = [R₁R₂, R₁t₂ + a₂t₁; 0 a₁a₂] (the translation summed in twice the precision)
inverse   [Rᵀ, −Rᵀt/a; 0 1/a]
act       the dehomogenised X·[p; 1]: (Rp + t)/a = s(Rp + t)
adjoint   (X σ^ X⁻¹)^∨ with σ^ = [[φ^, ρ], [0, −λ]] and the inverse above:
          [[cof R, 0, 0], [t^ cof R/a, R/a, −t/a], [0, 0, 1]]
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot


def _split(x: np.ndarray):
    m = x.reshape(-1, 4, 4)
    return m[:, :3, :3].reshape(-1, 9), m[:, :3, 3], m[:, 3, 3]


def _element(r, t, a) -> np.ndarray:
    out = np.zeros((r.shape[0], 4, 4), dtype=r.dtype)
    out[:, :3, :3] = r.reshape(-1, 3, 3)
    out[:, :3, 3] = t
    out[:, 3, 3] = a
    return out.reshape(-1, 16)


def compose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r1, t1, a1 = _split(x)
    r2, t2, a2 = _split(y)
    t = np.empty_like(t1)
    for i in range(3):
        pairs = [(r1[:, 3 * i + j], t2[:, j]) for j in range(3)] + [(t1[:, i], a2)]
        t[:, i] = rot.dot_accurate(pairs)
    return _element(rot.matmul3(r1, r2), t, a1 * a2)


def inverse(x: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    rt = rot.transpose3(r)
    return _element(rt, -rot.matvec3(rt, t) / a[:, None], 1 / a)


def act(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    return rot.affine_accurate(r, p, t) / a[:, None]


def adjoint(x: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    cof = rot.cofactor(r).reshape(-1, 3, 3)
    ia = (1 / a)[:, None, None]
    hat_t = np.zeros((x.shape[0], 3, 3), dtype=x.dtype)
    hat_t[:, 0, 1], hat_t[:, 0, 2], hat_t[:, 1, 2] = -t[:, 2], t[:, 1], -t[:, 0]
    hat_t[:, 1, 0], hat_t[:, 2, 0], hat_t[:, 2, 1] = t[:, 2], -t[:, 1], t[:, 0]
    out = np.zeros((x.shape[0], 7, 7), dtype=x.dtype)
    out[:, :3, :3] = cof
    out[:, 3:6, :3] = (hat_t @ cof) / a[:, None, None]
    out[:, 3:6, 3:6] = r.reshape(-1, 3, 3) * ia
    out[:, 3:6, 6] = -t / a[:, None]
    out[:, 6, 6] = 1
    return out.reshape(-1, 49)
