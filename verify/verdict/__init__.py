"""The verdict: one place that decides pass or fail, for ``lieverify gate``/``check``, the
report's findings and the pytest plugin.

``defect``    what a defect is (the bounded metric — ``excess`` by default — past its bound,
              NaN, inf, crash, hang, wrong shape, a non-principal Log) and the evidence per cell
``bounds``    the bounds table (TOML), its patterns checked against what the target offers
``budgets``   how many points and how much search (never which groups)
``baseline``  known defects recorded per cell; later runs fail only on regressions
``gate``      summaries + bounds + baseline → checks with messages (``judge``), JUnit XML
``options``   the run options shared by the CLI and the pytest plugin, with name checks
``names``     did-you-mean for every name a user types

``decide(run_, bounds, baseline)`` is what the gate, check and the plugin call.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from verify.verdict import defect  # noqa: F401
    from verify.verdict.baseline import (  # noqa: F401
        BASELINE_SCHEMA,
        baseline_from,
        load_baseline,
        save_baseline,
    )
    from verify.verdict.bounds import Bounds, load  # noqa: F401
    from verify.verdict.budgets import BUDGETS, Budget  # noqa: F401
    from verify.verdict.gate import (  # noqa: F401
        CaseResult,
        Check,
        GateResult,
        judge,
        junit_xml,
        require_measured,
    )

# name -> the submodule that defines it. They are imported on first use (PEP 562), so that
# ``verify.verdict.budgets`` and ``verify.verdict.options`` (what ``lieverify gate --help`` and
# ``report --help`` need) come without numpy and the metrics.
_LAZY = {
    "BASELINE_SCHEMA": "baseline", "baseline_from": "baseline", "load_baseline": "baseline",
    "save_baseline": "baseline",
    "Bounds": "bounds", "load": "bounds",
    "BUDGETS": "budgets", "Budget": "budgets",
    "CaseResult": "gate", "Check": "gate", "GateResult": "gate", "judge": "gate",
    "junit_xml": "gate", "require_measured": "gate",
}
_SUBMODULES = ("defect", "baseline", "bounds", "budgets", "gate", "options", "names")


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY, *_SUBMODULES})


def offered_cells(info) -> list[tuple[str, str, str, str]]:
    """Every (group, op, dtype, regime) a target (its ``TargetInfo``) offers."""
    from reference import ops as catalogue
    from verify.sampling import inputs as sampling
    from verify.sampling.sampleset import Case

    cells = []
    for (g, o) in catalogue.OPS:
        if (g, o) not in info.ops:
            continue
        first = sampling.roles(Case(g, o))[0]
        regimes = first.regimes if isinstance(first, sampling.Role) else sampling._ALL
        for dt in info.dtypes:
            cells += [(g, o, dt, r.name) for r in regimes]
    return cells


def decide(run_, bounds: Bounds, baseline: dict | None = None) -> GateResult:
    """The verdict of a run (``verify.runner.Run``): bound patterns must match a case the
    target offers, something must have been measured, then ``judge``."""
    from verify.verdict.gate import judge, require_measured

    bounds.check_patterns(offered_cells(run_.target))
    require_measured(run_.results)
    return judge(run_.results, bounds, baseline, dispatch=run_.worker.get("dispatch"),
                 version=run_.target.version)
