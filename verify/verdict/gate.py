"""The gate: per-regime error summaries + bounds + baseline → a verdict with messages.

A check fails when a point is a defect (``verify.verdict.defect``: the bounded metric past its
bound, NaN, inf, a non-principal Log) or a case failed as a whole (crash, hang, exception,
wrong shape), or when the max error grew past the checked-in baseline by more than its
tolerance (ratio and slack both exceeded). With a baseline, a failure the baseline records is
known and passes; a new failure kind, more failing points or error growth past the tolerance
fails. Skipped cases (not offered by the target) are listed apart, never counted as checks.

Each check carries a message, not a bool, so CI logs say what broke and where: the cell
``GROUP.OP.DTYPE.REGIME``, the metric, the bound, max, p99, n and the argmax input in full hex;
a NaN, inf, crash or non-principal count with its own first input.

A baseline keeps the dispatch signature (``verify.dispatch``) and the target version it was
made with. Checked under another one — another CI runner's CPU level, numpy or libm — the last
bits of the target's results move, so the wider ``dispatch_tolerance`` and ``dispatch_slack``
apply there (×4 and +2 eps by default: a real regression, a moved switch point or a lost
branch, is far past them), and the message says so.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from xml.sax.saxutils import escape, quoteattr

from verify.errors import UserError
from verify.metrics import RegimeSummary
from verify.verdict import defect
from verify.verdict.bounds import Bounds


@dataclass(frozen=True)
class CaseResult:
    """One (group, op, dtype) of one target: its per-regime summaries, or why it has none."""

    group: str
    op: str
    dtype: str
    summaries: tuple[RegimeSummary, ...] = ()
    error: str | None = None  # the case failed as a whole
    skipped: str | None = None  # not offered by the target
    reproducers: dict[str, dict] = field(default_factory=dict)  # regime -> worst input
    evidence: dict[str, dict[str, dict]] = field(default_factory=dict)  # defect.evidence

    @property
    def name(self) -> str:
        return f"{self.group}.{self.op}.{self.dtype}"


KINDS = ("bound", "NaN", "inf", "crash", "non-principal", "case", "baseline", "speed")


@dataclass(frozen=True)
class Check:
    case: str
    regime: str
    passed: bool
    message: str
    kind: str  # one of KINDS ("skipped" for the listed skipped cases)
    metric: str | None = None
    count: int | None = None  # failing points (bound, NaN, inf, crash, non-principal)
    known: bool = False  # a failure the baseline records: passes

    @property
    def cell(self) -> str:
        return f"{self.case}.{self.regime}"


@dataclass(frozen=True)
class GateResult:
    checks: tuple[Check, ...]
    skipped: tuple[Check, ...] = ()

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    @property
    def failing_cells(self) -> set[tuple[str, str]]:
        """(case, regime) of every failing defect check (not baseline growth or speed)."""
        return {(c.case, c.regime) for c in self.failures if c.kind not in ("baseline", "speed")}

    def to_json(self) -> dict:
        return {
            "passed": self.passed,
            "n_checks": len(self.checks), "n_failed": len(self.failures),
            "checks": [c.__dict__ for c in self.checks],
            "skipped": [{"case": c.case, "reason": c.message} for c in self.skipped],
        }


def _fmt(x: float) -> str:
    return "nan" if math.isnan(x) else f"{x:.3g}"


def _hex(inp) -> str:
    return " ".join(",".join(v) for v in inp)


def require_measured(results: Iterable[CaseResult]) -> None:
    """A UserError ("nothing was measured") when no case of the run was measured."""
    results = list(results)
    if not any(r.skipped is None for r in results):
        skipped = ", ".join(f"{r.name} ({r.skipped})" for r in results[:8])
        raise UserError("nothing was measured: the target offers none of the selected cases"
                        + (f" (skipped: {skipped}{' …' if len(results) > 8 else ''})"
                           if results else ""))


def case_kind(error: str) -> str:
    """The kind of a case failure, from the runner's "kind: message"."""
    return error.split(":", 1)[0].strip() or "crash"


def judge(
    results: Iterable[CaseResult], bounds: Bounds, baseline: dict | None = None,
    dispatch: dict | None = None, version: str | None = None,
) -> GateResult:
    """The verdict; ``dispatch`` and ``version``: the run's dispatch signature and target
    version, compared with the baseline's to pick its tolerance."""
    from verify import dispatch as dispatch_

    base = (baseline or {}).get("entries", {})
    same = baseline is None or (dispatch_.same(baseline.get("dispatch"), dispatch)
                                and baseline.get("version") == version)
    tolerance = bounds.baseline_tolerance if same else max(bounds.baseline_tolerance,
                                                           bounds.dispatch_tolerance)
    slack = bounds.baseline_slack if same else max(bounds.baseline_slack, bounds.dispatch_slack)
    other = "" if same else (f" (baseline made under {dispatch_.describe(baseline.get('dispatch'))}"
                             f", version {baseline.get('version')}; here "
                             f"{dispatch_.describe(dispatch)}, version {version})")
    checks: list[Check] = []
    skipped: list[Check] = []

    def failed(check: Check, entry: dict | None, base_count: int | None) -> Check:
        """A failing defect check against the baseline entry of its cell."""
        if baseline is None or entry is None:
            return check
        if not base_count:
            return Check(**{**check.__dict__,
                            "message": check.message + " — new failure kind (not in the baseline)"})
        if check.count is not None and check.count > base_count:
            return Check(**{**check.__dict__, "message": check.message
                            + f" — more failing points than the baseline's {base_count}"})
        return Check(**{**check.__dict__, "passed": True, "known": True,
                        "message": check.message + f" — known (baseline: {base_count})"})

    for case in results:
        if case.skipped is not None:
            skipped.append(Check(case.name, "*", True, f"skipped: {case.skipped}", "skipped"))
            continue
        if case.error is not None:
            kind = case_kind(case.error)
            entry = base.get(f"{case.name}.*")
            c = Check(case.name, "*", False, f"{case.name}: case failed ({kind}): "
                      f"{case.error.splitlines()[0] if case.error else ''}", "case", count=1)
            checks.append(failed(c, entry, 1 if entry and entry.get("case") == kind else 0))
            continue
        for s in case.summaries:
            where = f"{case.name}.{s.regime}"
            ev = case.evidence.get(s.regime, {})
            entry = base.get(where)
            counts = (entry or {}).get("counts", {})
            reasons = dict(s.failure_reasons)
            for cls, failure in defect.POINT_KINDS.items():
                n = reasons.pop(failure, 0)
                if n:
                    first = ev.get(cls, {}).get("input")
                    msg = (f"{where}: {cls} at {n} of {s.count} points"
                           + (f"; first input {_hex(first)}" if first else ""))
                    checks.append(failed(Check(case.name, s.regime, False, msg, cls, count=n),
                                         entry, counts.get(cls, 0)))
            for r, n in sorted(reasons.items()):  # a failure kind the gate does not name
                checks.append(failed(Check(case.name, s.regime, False,
                                           f"{where}: {n} of {s.count} points failed ({r})",
                                           "crash", count=n), entry, counts.get("crash", 0)))
            npr = ev.get(defect.NON_PRINCIPAL, {}).get("count") if case.evidence \
                else s.non_principal
            if npr and not bounds.allow_non_principal:
                first = ev.get(defect.NON_PRINCIPAL, {}).get("input")
                msg = (f"{where}: {npr} of {s.count} outputs are a valid but non-principal "
                       f"branch" + (f"; first input {_hex(first)}" if first else ""))
                checks.append(failed(Check(case.name, s.regime, False, msg, "non-principal",
                                           count=npr), entry, counts.get("non-principal", 0)))
            for metric, bound in bounds.bound(case.group, case.op, case.dtype, s.regime).items():
                stat = s.stats.get(metric)
                if stat is None or math.isnan(stat.max):
                    continue
                ok = stat.max <= bound
                arg = ev.get(metric, {})
                n_past = defect.past(arg.get("values"), bound)
                msg = (f"{where}: {metric} max {_fmt(stat.max)} eps "
                       f"{'≤' if ok else '>'} bound {_fmt(bound)} eps"
                       f" (p99 {_fmt(stat.p99)}, RMS {_fmt(stat.rms)}, n={s.count}")
                if not ok:
                    if n_past is not None:
                        msg += f", {n_past} past the bound"
                    msg += ")"
                    if arg.get("input"):
                        msg += f"; argmax input {_hex(arg['input'])}"
                        if metric == "excess":
                            k = arg.get("condition")
                            msg += (f" (normwise {_fmt(arg['normwise'])} eps, κ "
                                    f"{_fmt(k) if k is not None else 'not computed'})")
                else:
                    msg += ")"
                c = Check(case.name, s.regime, ok, msg, "bound", metric=metric,
                          count=None if ok else n_past)
                checks.append(c if ok else failed(
                    c, entry, (entry or {}).get("failing", {}).get(metric, 0)))
                ref = (entry or {}).get("max", {}).get(metric)
                if ref is not None:
                    worse = stat.max > ref * tolerance and stat.max - ref > slack
                    checks.append(Check(
                        case.name, s.regime, not worse,
                        f"{where}: {metric} max {_fmt(stat.max)} eps vs baseline {_fmt(ref)} eps"
                        + (f" — worse than ×{tolerance:g} and +{slack:g} eps{other}"
                           if worse else ""), "baseline", metric=metric))
    return GateResult(tuple(checks), tuple(skipped))


def junit_xml(result: GateResult, suite: str = "lieverify") -> str:
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    fails = len(result.failures)
    lines.append(f"<testsuites><testsuite name={quoteattr(suite)} "
                 f"tests=\"{len(result.checks) + len(result.skipped)}\" "
                 f"failures=\"{fails}\" skipped=\"{len(result.skipped)}\">")
    for c in (*result.checks, *result.skipped):
        name = quoteattr(f"{c.regime} {c.kind}" + (f" {c.metric}" if c.metric else ""))
        lines.append(f"  <testcase classname={quoteattr(c.case)} name={name}>")
        if c.kind == "skipped":
            lines.append(f"    <skipped message={quoteattr(c.message)}/>")
        elif not c.passed:
            msg = quoteattr(c.message)
            lines.append(f"    <failure message={msg}>{escape(c.message)}</failure>")
        lines.append("  </testcase>")
    lines.append("</testsuite></testsuites>")
    return "\n".join(lines) + "\n"
