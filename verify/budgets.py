"""Run budgets as named data: which groups, how many points, how much refining."""

from __future__ import annotations

from dataclasses import dataclass

from reference import ops as catalogue


@dataclass(frozen=True)
class Budget:
    """How much a run looks at: which groups, how many points per case, how much refining."""

    name: str
    groups: tuple[str, ...]
    scale: float  # × the default sample count of each case
    refine_rounds: int
    description: str


BUDGETS: dict[str, Budget] = {
    b.name: b
    for b in (
        Budget("quick", ("SO3", "SE3"), 1.0, 0,
               "every SO(3) and SE(3) operation at the default sample count"),
        Budget("standard", tuple(catalogue.GROUPS), 1.0, 1,
               "every group at the default sample count, one refinement round"),
        Budget("full", tuple(catalogue.GROUPS), 4.0, 3,
               "every group at 4× the default sample count, three refinement rounds"),
    )
}
