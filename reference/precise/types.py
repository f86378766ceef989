"""Types the precise reference hands to the harness (shared by the Arb and mpmath backends)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np


class Status(IntEnum):
    """Per-point status of a reference value (Herbie-style: nothing unproven is used silently)."""

    CERTIFIED = 0
    """Every output component provably rounds to one value of the target dtype (``rounded`` is
    its correct rounding) and its ball's relative radius is at most the bound (``hi + lo`` is
    within it of the exact value), or it is known to be 0 within 2⁻¹¹⁰⁰."""
    UNCERTIFIED = 1
    """The precision cap was reached first (the rounding still undecided, or the ball still too
    wide): the value is reported but must not be used, and is never labelled correctly
    rounded."""
    UNDEFINED = 2
    """The operation is not defined at this input (e.g. J_l⁻¹ at θ = 2π, non-finite input)."""


@dataclass(frozen=True)
class Truth:
    """Reference values for a batch of n points of one (group, op, convention, dtype).

    ``hi + lo`` is the value as a double-double (|lo| ≤ ulp(hi)/2), so errors of float results
    can be measured to a small fraction of an ulp; ``rounded`` is the value correctly rounded to
    the target dtype; ``radius`` bounds |exact − (hi + lo)| (certified for the Arb backend,
    estimated for mpmath); ``prec`` is the working precision in bits that achieved it;
    ``branch_cut`` marks inputs (Log only) within rounding of the principal branch cut ‖φ‖ = π,
    where either branch is a valid answer; ``decimal`` (only when asked for) holds each
    component's value as a decimal string, row by row.
    """

    hi: np.ndarray  # (n, m) float64
    lo: np.ndarray  # (n, m) float64
    rounded: np.ndarray  # (n, m) target dtype
    radius: np.ndarray  # (n, m) float64
    prec: np.ndarray  # (n,) int32
    status: np.ndarray  # (n,) int8, values of Status
    branch_cut: np.ndarray  # (n,) bool
    decimal: list[list[str]] | None = None  # (n, m) decimal strings, when asked for

    def __len__(self) -> int:
        return self.hi.shape[0]
