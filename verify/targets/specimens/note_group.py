"""``note-group``: the note's group operations of §6 and §7, literally, in float.

SE(3) (§6), T = [R t; 0 1]:  T⁻¹ = [Rᵀ −Rᵀt; 0 1],  T₁T₂ = [R₁R₂ R₁t₂ + t₁; 0 1],
                              T·p = Rp + t.
Sim(3) (§7), T = [R t; 0 s⁻¹]:  T⁻¹ = [Rᵀ −sRᵀt; 0 s],
                              T₁T₂ = [R₁R₂ R₁t₂ + s₂⁻¹t₁; 0 (s₁s₂)⁻¹],
                              T·p ≃ s(Rp + t)  (the homogeneous [Rp + t; s⁻¹] rescaled).
SO(3): R⁻¹ = Rᵀ, R₁R₂, Rp.

These formulas are right (unlike some of the note's small-angle forms) and plain products, so
the specimen should be accurate to a few ε everywhere; it is the note's reading of
``compose``, ``inverse`` and ``act`` in its convention (4×4 matrices, [R t; 0 s⁻¹]).
"""

from __future__ import annotations

import numpy as np

from reference.conventions import NOTE
from verify.targets.base import Target
from verify.targets.specimens.matrices import flat, quiet

VERSION = "2022-05-19"


def _blocks(m):
    t = m.reshape(-1, 4, 4)
    return t[:, :3, :3], t[:, :3, 3], t[:, 3, 3]  # R, t, s⁻¹ (1 for SE(3))


def _matrix(r, t, corner):
    out = np.zeros((len(r), 4, 4), dtype=r.dtype)
    out[:, :3, :3] = r
    out[:, :3, 3] = t
    out[:, 3, 3] = corner
    return flat(out)


def _apply(r, v):
    return (r @ v[:, :, None])[:, :, 0]


def _transpose(r):
    return np.swapaxes(r, 1, 2)


def se3_inverse(m):
    r, t, _ = _blocks(m)
    return _matrix(_transpose(r), -_apply(_transpose(r), t), 1)


def se3_compose(a, b):
    r1, t1, _ = _blocks(a)
    r2, t2, _ = _blocks(b)
    return _matrix(r1 @ r2, _apply(r1, t2) + t1, 1)


def se3_act(m, p):
    r, t, _ = _blocks(m)
    return _apply(r, p) + t


def sim3_inverse(m):
    r, t, s_inv = _blocks(m)
    s = 1 / s_inv
    return _matrix(_transpose(r), -s[:, None] * _apply(_transpose(r), t), s)


def sim3_compose(a, b):
    r1, t1, s1_inv = _blocks(a)
    r2, t2, s2_inv = _blocks(b)
    return _matrix(r1 @ r2, _apply(r1, t2) + s2_inv[:, None] * t1, s1_inv * s2_inv)


def sim3_act(m, p):
    r, t, s_inv = _blocks(m)
    return (_apply(r, p) + t) / s_inv[:, None]


def so3_inverse(m):
    return flat(_transpose(m.reshape(-1, 3, 3)))


def so3_compose(a, b):
    return flat(a.reshape(-1, 3, 3) @ b.reshape(-1, 3, 3))


def so3_act(m, p):
    return _apply(m.reshape(-1, 3, 3), p)


group = Target("note-group", VERSION, convention=NOTE, dtypes=("float64", "float32"),
               description="the note's inverse, compose and act for SO3, SE3 (§6), Sim3 (§7)")
for _name, _fn in [
    ("SO3", (so3_inverse, so3_compose, so3_act)),
    ("SE3", (se3_inverse, se3_compose, se3_act)),
    ("Sim3", (sim3_inverse, sim3_compose, sim3_act)),
]:
    for _op, _f in zip(("inverse", "compose", "act"), _fn):
        group.add(_name, _op, quiet(_f))
del _name, _fn, _op, _f

TARGETS = (group,)
