"""A target whose float32 results come from numpy's SIMD sin and cos (for the dispatch tests).

SO(3) Exp by Rodrigues' formula, all in float32: numpy picks its float32 sin/cos loops by CPU
level, so its last bits differ between dispatch levels. ``LIEVERIFY_TEST_REGRESSION=1`` makes
it a regressed version: A = sin θ/θ is rounded to 12 bits, some hundred eps wrong.
"""

import os

import numpy as np

from verify.targets import Target

target = Target("simd-rodrigues", "1.0", dtypes=("float32",))


@target.op("SO3", "exp")
def _exp(phi):
    phi = np.asarray(phi, np.float32)
    theta = np.sqrt(np.sum(phi * phi, axis=1))
    small = theta < np.float32(1e-3)
    t = np.where(small, np.float32(1), theta)
    a = np.where(small, np.float32(1) - theta * theta / np.float32(6), np.sin(t) / t)
    b = np.where(small, np.float32(0.5) - theta * theta / np.float32(24),
                 (np.float32(1) - np.cos(t)) / (t * t))
    if os.environ.get("LIEVERIFY_TEST_REGRESSION") == "1":
        m, e = np.frexp(a)
        a = np.ldexp(np.round(m * 4096) / 4096, e).astype(np.float32)
    k = np.zeros((len(phi), 3, 3), np.float32)
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -phi[:, 2], phi[:, 1], -phi[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = phi[:, 2], -phi[:, 1], phi[:, 0]
    r = np.eye(3, dtype=np.float32) + a[:, None, None] * k + b[:, None, None] * (k @ k)
    return r.reshape(len(phi), 9).astype(np.float32)
