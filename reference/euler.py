"""Euler angles as data: the 12 axis sequences, their lock, canonical ranges and relabelling.

A sequence ``ijk`` (``zyx``, ``xyz``, …, ``zxz``) names the rotation

    R = R_i(α) · R_j(β) · R_k(γ)

with the angles (α, β, γ) in that order: *intrinsic* rotations, first about i, then about the
new j, then about the twice-new k (z-y′-x″ for ``zyx``). The *extrinsic* sequence with the
axes reversed and the angles reversed is the same rotation — extrinsic x-y-z by (a, b, c) is
R_z(c) R_y(b) R_x(a), the intrinsic ``zyx`` at (c, b, a) — so an adapter of an extrinsic API
only reverses the three angles (scipy's lower-case ``"xyz"`` is the catalogue's ``zyx``).

Tait–Bryan sequences (three different axes) lock at β = ±π/2; proper Euler sequences
(i, j, i) at β = 0 and π. Canonical ranges (the reference's, and the default a target is
checked against): α, γ ∈ [−π, π]; β ∈ [−π/2, π/2] (Tait–Bryan) or [0, π] (proper). At the
lock only α ± γ is determined; the reference takes γ = 0 there (scipy's choice).

Every sequence is a relabelling of ``xyz`` or ``xyx``: with the rotation P (a signed
permutation) taking eₓ, e_y, e_z to e_i, e_j, s·e_k (s = ±1 so that det P = 1; for a proper
sequence k is the remaining axis), R_i(α) R_j(β) R_k(γ) = P · Rx(α) Ry(β) R(γ) · Pᵀ with
R(γ) = Rz(sγ) (Tait–Bryan) or Rx(γ) (proper). ``relabel(seq, R)`` is M = Pᵀ R P, which only
moves and negates entries: M[a][b] = sₐ s_b R[axₐ][ax_b].
"""

from __future__ import annotations

import math
from collections.abc import Sequence as Seq
from dataclasses import dataclass

AXES = "xyz"
PI_LO = 1.2246467991473532e-16
"""π − fl(π): π = math.pi + PI_LO to double-double precision."""

TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
SEQUENCES = TAIT_BRYAN + PROPER


class EulerSequenceError(ValueError):
    """A name that is not one of the 12 axis sequences."""


@dataclass(frozen=True)
class Sequence:
    name: str
    axes: tuple[int, int, int]  # i, j, k (k = i for a proper sequence)
    proper: bool
    relabel_axes: tuple[int, int, int]  # axₐ: where P takes eₓ, e_y, e_z (up to sign)
    relabel_signs: tuple[int, int, int]  # sₐ
    locks: tuple[float, ...]  # the values of β at which the sequence locks

    @property
    def third_sign(self) -> int:
        """Tait–Bryan: γ of the sequence is s·γ′ of the relabelled ``xyz`` (1 for proper)."""
        return 1 if self.proper else self.relabel_signs[2]

    def beta_range(self) -> tuple[float, float]:
        return (0.0, math.pi) if self.proper else (-math.pi / 2, math.pi / 2)

    def lock_distance(self, beta: float) -> float:
        """How far β is from the nearest lock (radians)."""
        return min(abs(beta - b) for b in self.locks)

    def locks_dd(self) -> tuple[tuple[float, float], ...]:
        """The values of β at the lock as double-doubles (hi, lo), hi + lo exact to 2⁻¹⁰⁶: the
        float nearest π/2 is 6.1e-17 from it, not on it."""
        pi, half = (math.pi, PI_LO), (math.pi / 2, PI_LO / 2)
        if self.proper:
            return ((0.0, 0.0), pi, (-pi[0], -pi[1]))
        return (half, (-half[0], -half[1]))


def _parity(p: tuple[int, int, int]) -> int:
    return 1 if p in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1


def sequence(name: str) -> Sequence:
    """The sequence named ``name`` (lower case, three of x, y, z: ``zyx``, ``zxz``, …)."""
    if name not in SEQUENCES:
        raise EulerSequenceError(
            f"unknown Euler axis sequence {name!r}; known: {', '.join(SEQUENCES)} "
            "(intrinsic, angles in the sequence's order; an extrinsic sequence is the reversed "
            "name with the angles reversed)")
    i, j, k = (AXES.index(c) for c in name)
    proper = i == k
    third = 3 - i - j
    ax = (i, j, third)
    s = _parity(ax)
    locks = (0.0, math.pi) if proper else (math.pi / 2, -math.pi / 2)
    return Sequence(name, (i, j, k), proper, ax, (1, 1, s), locks)


def extrinsic(name: str) -> str:
    """The catalogue's (intrinsic) sequence equal to the extrinsic sequence ``name`` with the
    angles reversed."""
    if name not in SEQUENCES:
        sequence(name)  # raises with the known names
    return name[::-1]


def relabel(seq: Sequence, r: Seq[Seq]) -> list[list]:
    """M = Pᵀ R P (exact: entries moved and negated)."""
    ax, s = seq.relabel_axes, seq.relabel_signs
    return [[r[ax[a]][ax[b]] if s[a] * s[b] > 0 else -r[ax[a]][ax[b]] for b in range(3)]
            for a in range(3)]


def lock_entries(seq: Sequence) -> tuple[tuple[tuple[int, int], ...], tuple[int, int]]:
    """Where R is exactly at lock, in R's own indices: the four entries that are 0 there and
    the one that is ±1 (cos β of ``xyx``, sin β of ``xyz``, relabelled)."""
    ax = seq.relabel_axes
    if seq.proper:  # M01 = M02 = M10 = M20 = 0, M00 = ±1
        zeros = ((0, 1), (0, 2), (1, 0), (2, 0))
        one = (0, 0)
    else:  # M00 = M01 = M12 = M22 = 0, M02 = ±1
        zeros = ((0, 0), (0, 1), (1, 2), (2, 2))
        one = (0, 2)
    return tuple((ax[a], ax[b]) for a, b in zeros), (ax[one[0]], ax[one[1]])


def at_lock(seq: Sequence, r: Seq[Seq]) -> bool:
    """Whether the matrix (floats, exactly as given) is exactly at the lock: its lock entries
    exactly 0 and ±1. Then its orthogonal polar factor is too (the block structure is kept),
    and only α ± γ is determined."""
    zeros, (a, b) = lock_entries(seq)
    return all(r[i][j] == 0 for i, j in zeros) and abs(r[a][b]) == 1


def op_names() -> list[tuple[str, str]]:
    """(from_euler_<seq>, to_euler_<seq>) for every sequence, in catalogue order."""
    return [(f"from_euler_{s}", f"to_euler_{s}") for s in SEQUENCES]


def sequence_of_op(op: str) -> Sequence | None:
    """The sequence of ``from_euler_<seq>`` / ``to_euler_<seq>``; None for any other op."""
    for prefix in ("from_euler_", "to_euler_"):
        if op.startswith(prefix):
            return sequence(op[len(prefix):])
    return None


RANGES = ("principal", "first_in_0_pi")
"""Canonical ranges a target may declare for its to_euler output. ``principal``: α, γ ∈
[−π, π], β ∈ [−π/2, π/2] (Tait–Bryan) or [0, π] (proper); ``first_in_0_pi``: α ∈ [0, π],
β, γ ∈ [−π, π] (Eigen's ``eulerAngles``)."""

LOCK_CHOICES = ("third_zero", "first_zero", "any")
"""What a target returns exactly at lock, where only α ± γ is determined: γ = 0 (scipy's and
the reference's), α = 0, or any pair (not checked)."""


def ranges(seq: Sequence, declared: str = "principal") -> tuple[tuple[float, float], ...]:
    """The closed canonical range of each angle under ``declared``."""
    pi = math.pi
    if declared == "principal":
        return ((-pi, pi), seq.beta_range(), (-pi, pi))
    if declared == "first_in_0_pi":
        return ((0.0, pi), (-pi, pi), (-pi, pi))
    raise EulerSequenceError(f"unknown Euler range {declared!r}; known: {', '.join(RANGES)}")
