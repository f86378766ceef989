"""Convention layouts: where each tangent component and quaternion component sits.

The group modules compute in the note's order ([φ, ρ(, λ)], SE(2) [θ, ρx, ρy], quaternions
wxyz); these exact permutations move values between that order and the requested one.
"""

from __future__ import annotations

from collections.abc import Sequence

from reference.conventions import Convention
from reference.ops import group as group_info


def tangent_permutation(group: str, convention: Convention) -> list[int]:
    """``perm`` with convention_vector[i] = note_vector[perm[i]]."""
    dof = group_info(group).dof
    if convention.tangent_order == "phi_rho" or group in ("SO2", "SO3", "S3"):
        return list(range(dof))
    if group == "SE2":
        return [1, 2, 0]
    if group == "SE3":
        return [3, 4, 5, 0, 1, 2]
    if group == "Sim3":
        return [3, 4, 5, 0, 1, 2, 6]
    raise ValueError(f"no tangent layout for {group}")


def tangent_to_note(group: str, values: Sequence, convention: Convention) -> list:
    perm = tangent_permutation(group, convention)
    out = [None] * len(perm)
    for i, p in enumerate(perm):
        out[p] = values[i]
    return out


def tangent_from_note(group: str, values: Sequence, convention: Convention) -> list:
    return [values[p] for p in tangent_permutation(group, convention)]


def jacobian_from_note(group: str, rows_major: Sequence, convention: Convention) -> list:
    """P J Pᵀ for a dof×dof matrix given row-major in the note's order."""
    perm = tangent_permutation(group, convention)
    n = len(perm)
    return [rows_major[perm[i] * n + perm[j]] for i in range(n) for j in range(n)]


def quaternion_to_wxyz(values: Sequence, convention: Convention) -> list:
    q = list(values)
    return q if convention.quaternion_order == "wxyz" else [q[3], q[0], q[1], q[2]]


def quaternion_from_wxyz(q: Sequence, convention: Convention) -> list:
    q = list(q)
    return q if convention.quaternion_order == "wxyz" else [q[1], q[2], q[3], q[0]]
