"""Baselines: a library with known defects adopts the gate today, and the gate stops regressions.

The workflow of glibc's libm-test-ulps: ``lieverify gate TARGET --update-baseline`` measures,
writes the baseline atomically and exits 0; review the diff, commit it. Later runs pass on
every failure the baseline records and fail on a regression: a new failure kind in a cell, more
failing points than recorded, or a max error grown past ``baseline_tolerance`` and
``baseline_slack`` (``dispatch_*`` under another dispatch signature).

One entry per cell ``GROUP.OP.DTYPE.REGIME``::

    {"max": {"normwise": 0.8, "excess": 0.8, ...},          # per metric, null if none finite
     "counts": {"NaN": 0, "inf": 0, "crash": 0, "non-principal": 0},
     "failing": {"excess": 0}}                                # points past the bound, per metric

and one per case that failed as a whole, ``GROUP.OP.DTYPE.*``: ``{"case": "timeout"}``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path

from verify import atomic
from verify.errors import UserError
from verify.metrics import PointErrors
from verify.verdict import defect
from verify.verdict.bounds import Bounds
from verify.verdict.gate import CaseResult, case_kind

BASELINE_SCHEMA = 2
COUNTS = (*defect.POINT_KINDS, defect.NON_PRINCIPAL)


def baseline_from(results: Iterable[CaseResult], target: str, *, bounds: Bounds | None = None,
                  dispatch: dict | None = None, version: str | None = None) -> dict:
    """The baseline of a run: per cell its max error per metric, its counts of NaN, inf, crash
    and non-principal points and its points past each bound; with the run's dispatch signature
    and target version."""
    bounds = bounds or Bounds()
    entries: dict[str, dict] = {}
    for case in results:
        if case.skipped is not None:
            continue
        if case.error is not None:
            entries[f"{case.name}.*"] = {"case": case_kind(case.error)}
            continue
        for s in case.summaries:
            ev = case.evidence.get(s.regime, {})
            reasons = s.failure_reasons
            counts = {cls: int(reasons.get(f, 0)) for cls, f in defect.POINT_KINDS.items()}
            counts[defect.NON_PRINCIPAL] = int(ev.get(defect.NON_PRINCIPAL, {}).get("count", 0)
                                               if case.evidence else s.non_principal)
            failing = {}
            for metric, bound in bounds.bound(case.group, case.op, case.dtype,
                                              s.regime).items():
                stat = s.stats.get(metric)
                n = defect.past(ev.get(metric, {}).get("values"), bound)
                if n is None:  # no per-point values: the max decides 0 or 1
                    n = int(stat is not None and not math.isnan(stat.max) and stat.max > bound)
                failing[metric] = n
            entries[f"{case.name}.{s.regime}"] = {
                "max": {m: (None if math.isnan(st.max) else st.max)
                        for m, st in s.stats.items()},
                "counts": counts, "failing": failing}
    return {"schema": BASELINE_SCHEMA, "target": target, "version": version,
            "dispatch": dispatch, "entries": entries}


def _count(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise UserError(f"{where}: expected a count (a non-negative integer), got {value!r}")
    return value


def _entry(key: str, e, where: str) -> None:
    at = f"{where}: entries.{key!r}"
    if not isinstance(e, dict):
        raise UserError(f"{at}: expected a table, got {e!r}")
    if len(key.split(".")) != 4:
        raise UserError(f"{at}: a key is GROUP.OP.DTYPE.REGIME")
    if key.endswith(".*"):
        if set(e) != {"case"} or not isinstance(e["case"], str):
            raise UserError(f"{at}: a case entry is {{\"case\": KIND}}, got {e!r}")
        return
    for f in e:
        if f not in ("max", "counts", "failing"):
            raise UserError(f"{at}.{f}: unknown field (fields: max, counts, failing)")
    for m, v in (e.get("max") or {}).items():
        if m not in PointErrors.METRICS:
            raise UserError(f"{at}.max.{m}: unknown metric")
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
            raise UserError(f"{at}.max.{m}: expected a number of eps or null, got {v!r}")
    for c, v in (e.get("counts") or {}).items():
        if c not in COUNTS:
            raise UserError(f"{at}.counts.{c}: unknown count (known: {', '.join(COUNTS)})")
        _count(v, f"{at}.counts.{c}")
    for m, v in (e.get("failing") or {}).items():
        if m not in PointErrors.METRICS:
            raise UserError(f"{at}.failing.{m}: unknown metric")
        _count(v, f"{at}.failing.{m}")


def load_baseline(path: str | Path) -> dict | None:
    p = Path(path)
    if not p.exists():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"),
                          parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    except (json.JSONDecodeError, UnicodeDecodeError, ValueError) as exc:
        raise UserError(f"{p}: baseline is not valid JSON ({exc}); regenerate it with "
                        f"--update-baseline") from None
    schema = data.get("schema") if isinstance(data, dict) else None
    if schema != BASELINE_SCHEMA:
        raise UserError(f"{p}: baseline schema {schema!r} is not {BASELINE_SCHEMA}; "
                        f"regenerate it with --update-baseline")
    if not isinstance(data.get("entries"), dict):
        raise UserError(f"{p}: baseline has no 'entries' table")
    for key, e in data["entries"].items():
        _entry(key, e, str(p))
    return data


def save_baseline(path: str | Path, data: dict) -> None:
    """Write the baseline atomically (``verify.atomic``): a reader never sees half a file."""
    atomic.write_text(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n")
