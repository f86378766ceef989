"""The gate: per-regime error summaries + bounds + baseline → a verdict with messages.

A check fails when a bounded metric's max crosses its bound, when any point failed (NaN, inf) or
a case failed as a whole (crash, hang, exception, wrong shape), or when the max error grew past
the checked-in baseline by more than its tolerance (ratio and slack both exceeded). Each check
returns a message, not a bool, so CI logs say what broke and where.

A baseline keeps the dispatch signature (``verify.dispatch``) and the target version it was
made with. Checked under another one — another CI runner's CPU level, numpy or libm — the last
bits of the target's results move, so the wider ``dispatch_tolerance`` and ``dispatch_slack``
apply there (×4 and +2 eps by default: a real regression, a moved switch point or a lost
branch, is far past them), and the message says so.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from verify import atomic
from verify.bounds import Bounds
from verify.errors import UserError
from verify.metrics import RegimeSummary

BASELINE_SCHEMA = 1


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

    @property
    def name(self) -> str:
        return f"{self.group}.{self.op}.{self.dtype}"


@dataclass(frozen=True)
class Check:
    case: str
    regime: str
    passed: bool
    message: str
    kind: str  # "bound", "failures", "branch", "baseline", "case", "skipped", "speed"


@dataclass(frozen=True)
class GateResult:
    checks: tuple[Check, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def to_json(self) -> dict:
        return {
            "passed": self.passed,
            "checks": [c.__dict__ for c in self.checks],
        }


def _fmt(x: float) -> str:
    return "nan" if math.isnan(x) else f"{x:.3g}"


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
    for case in results:
        if case.skipped is not None:
            checks.append(Check(case.name, "*", True, f"skipped: {case.skipped}", "skipped"))
            continue
        if case.error is not None:
            checks.append(Check(case.name, "*", False, f"case failed: {case.error}", "case"))
            continue
        for s in case.summaries:
            where = f"{case.name} [{s.regime}]"
            repro = case.reproducers.get(s.regime)
            hint = f"; worst input {repro['input']}" if repro and "input" in repro else ""
            if s.failures:
                reasons = ", ".join(f"{n} {r}" for r, n in sorted(s.failure_reasons.items()))
                checks.append(Check(case.name, s.regime, False,
                                    f"{where}: {s.failures} of {s.count} points failed "
                                    f"({reasons}){hint}", "failures"))
            if s.non_principal and not bounds.allow_non_principal:
                checks.append(Check(case.name, s.regime, False,
                                    f"{where}: {s.non_principal} of {s.count} outputs are a valid "
                                    f"but non-principal branch{hint}", "branch"))
            for metric, bound in bounds.bound(case.group, case.op, case.dtype, s.regime).items():
                stat = s.stats.get(metric)
                if stat is None or math.isnan(stat.max):
                    continue
                ok = stat.max <= bound
                checks.append(Check(
                    case.name, s.regime, ok,
                    f"{where}: {metric} max {_fmt(stat.max)} eps "
                    f"{'≤' if ok else '>'} bound {_fmt(bound)} eps"
                    f" (p99 {_fmt(stat.p99)}, RMS {_fmt(stat.rms)}, n={s.count})"
                    + ("" if ok else hint), "bound"))
                ref = base.get(f"{case.name}.{s.regime}", {}).get(metric)
                if ref is not None:
                    worse = stat.max > ref * tolerance and stat.max - ref > slack
                    checks.append(Check(
                        case.name, s.regime, not worse,
                        f"{where}: {metric} max {_fmt(stat.max)} eps vs baseline {_fmt(ref)} eps"
                        + (f" — worse than ×{tolerance:g} and +{slack:g} eps{other}"
                           if worse else ""), "baseline"))
    return GateResult(tuple(checks))


def baseline_from(results: Iterable[CaseResult], target: str, *, dispatch: dict | None = None,
                  version: str | None = None) -> dict:
    """The baseline of a run: every cell's max per metric, with the run's dispatch signature
    and target version."""
    entries: dict[str, dict[str, float]] = {}
    for case in results:
        for s in case.summaries:
            entries[f"{case.name}.{s.regime}"] = {
                m: st.max for m, st in s.stats.items() if not math.isnan(st.max)
            }
    return {"schema": BASELINE_SCHEMA, "target": target, "version": version,
            "dispatch": dispatch, "entries": entries}


def load_baseline(path: str | Path) -> dict | None:
    p = Path(path)
    if not p.exists():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise UserError(f"{p}: baseline is not valid JSON ({exc}); regenerate it with "
                        f"--update-baseline") from None
    schema = data.get("schema") if isinstance(data, dict) else None
    if schema != BASELINE_SCHEMA:
        raise UserError(f"{p}: baseline schema {schema!r} is not {BASELINE_SCHEMA}; "
                        f"regenerate it with --update-baseline")
    if not isinstance(data.get("entries"), dict):
        raise UserError(f"{p}: baseline has no 'entries' table")
    return data


def save_baseline(path: str | Path, data: dict) -> None:
    atomic.write_text(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def junit_xml(result: GateResult, suite: str = "lieverify") -> str:
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    fails = len(result.failures)
    skipped = sum(1 for c in result.checks if c.kind == "skipped")
    lines.append(f"<testsuites><testsuite name={quoteattr(suite)} tests=\"{len(result.checks)}\" "
                 f"failures=\"{fails}\" skipped=\"{skipped}\">")
    for c in result.checks:
        name = quoteattr(f"{c.regime} {c.kind}")
        lines.append(f"  <testcase classname={quoteattr(c.case)} name={name}>")
        if c.kind == "skipped":
            lines.append(f"    <skipped message={quoteattr(c.message)}/>")
        elif not c.passed:
            msg = quoteattr(c.message)
            lines.append(f"    <failure message={msg}>{escape(c.message)}</failure>")
        lines.append("  </testcase>")
    lines.append("</testsuite></testsuites>")
    return "\n".join(lines) + "\n"
