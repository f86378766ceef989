"""Conventions as data, applied exactly: permutations of tangents, Jacobians and quaternions.

Group modules compute in the note's internal order ([φ, ρ(, λ)], quaternions wxyz) and use
these helpers at the boundary; only entries move, no arithmetic happens on them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from flint import arb, arb_mat

from reference.conventions import Convention
from reference.precise import linalg as la

ULP_PI = {"float64": 2.0**-51, "float32": 2.0**-22}
BRANCH_ULPS = 4
"""An angle counts as on the branch cut when π − θ ≤ 4 ulps of π in the target dtype (or its
ball cannot exclude that): there a float input cannot tell the two branches apart."""


@dataclass(frozen=True)
class Context:
    conv: Convention
    dtype: str


def tangent_perm(group: str, conv: Convention) -> list[int] | None:
    """Internal index of each convention slot (None when the order is the note's)."""
    if conv.tangent_order == "phi_rho":
        return None
    if group == "SE2":
        return [1, 2, 0]
    if group == "SE3":
        return [3, 4, 5, 0, 1, 2]
    if group == "Sim3":
        return [3, 4, 5, 0, 1, 2, 6]
    return None


def tangent_in(group: str, conv: Convention, tau: Sequence[arb]) -> list[arb]:
    """Convention order → internal order."""
    perm = tangent_perm(group, conv)
    if perm is None:
        return list(tau)
    out = [arb(0)] * len(tau)
    for slot, internal in enumerate(perm):
        out[internal] = tau[slot]
    return out


def tangent_out(group: str, conv: Convention, tau: Sequence[arb]) -> list[arb]:
    perm = tangent_perm(group, conv)
    if perm is None:
        return list(tau)
    return [tau[i] for i in perm]


def jacobian_out(group: str, conv: Convention, m: arb_mat) -> list[arb]:
    perm = tangent_perm(group, conv)
    n = m.nrows()
    if perm is None:
        return la.flat(m)
    return [m[perm[i], perm[j]] for i in range(n) for j in range(n)]


def quat_in(conv: Convention, q: Sequence[arb]) -> list[arb]:
    """Convention order → wxyz."""
    return list(q) if conv.quaternion_order == "wxyz" else [q[3], q[0], q[1], q[2]]


def quat_out(conv: Convention, q: Sequence[arb]) -> list[arb]:
    return list(q) if conv.quaternion_order == "wxyz" else [q[1], q[2], q[3], q[0]]


def near_pi(theta: arb, dtype: str) -> bool:
    """The branch-cut criterion of the module docstring, on a ball θ ≤ π."""
    return not (arb.pi() - theta > BRANCH_ULPS * ULP_PI[dtype])
