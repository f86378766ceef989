"""Run budgets as named data: how many points and how much worst-case search — never which groups.

Every budget measures every operation the target offers (``--group``/``--op`` narrow a run
explicitly); a budget only scales the sample count of each case, picks the share of those
points measured, and sets the refinement rounds. ``quick`` measures every 4th point of each
regime of the standard sample set (at least one per regime): its points are a subset of
``standard``'s, so it never fails where ``standard`` passes, and the two share one reference
cache.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Budget:
    """How much a run looks at: how many points per case, how much refining."""

    name: str
    scale: float  # × the default sample count of each case (the points drawn)
    refine_rounds: int
    description: str
    fraction: float = 1.0  # share of each regime's drawn points measured (≥ 1 per regime)


BUDGETS: dict[str, Budget] = {
    b.name: b
    for b in (
        Budget("quick", 1.0, 0,
               "every operation the target offers at every 4th point of each regime of the "
               "standard sample set, no worst-case search", fraction=0.25),
        Budget("standard", 1.0, 1,
               "every operation at the default sample count, one refinement round"),
        Budget("full", 4.0, 3,
               "every operation at 4× the default sample count, three refinement rounds"),
    )
}


def budget(name: str) -> Budget:
    """The named budget; a UserError with the known names and a did-you-mean otherwise."""
    from verify.verdict.names import check_names

    check_names("--budget", [name], BUDGETS)
    return BUDGETS[name]
