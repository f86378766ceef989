"""One definition of a defect, checked on every measured library: the default gate's failing
cells are the report's findings' cells, on the same run (the library tests' small standard
runs). Imported by the library, driver and torch adapter tests."""

from __future__ import annotations

from types import SimpleNamespace

from verify import verdict
from verify.report import findings


def assert_gate_and_report_agree(run, name: str, *, kind: str = "library") -> None:
    """``lieverify gate``'s default verdict and ``lieverify report``'s findings fail the same
    (case, regime) cells of ``run``."""
    result = verdict.decide(run, verdict.Bounds())
    spec = SimpleNamespace(name=name, kind=kind, role="target", adapter=None, driver=None)
    measured = SimpleNamespace(spec=spec, run=run, measured=True, extra={})
    found = findings.target_findings(measured, budget="standard", seed=0)
    cells = {(f["case"], f["regime"]) for f in found}
    gate_only = sorted(result.failing_cells - cells)
    report_only = sorted(cells - result.failing_cells)
    assert not gate_only and not report_only, (
        f"{name}: the gate fails {gate_only} that the report does not list; "
        f"the report lists {report_only} that the gate passes")
