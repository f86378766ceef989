"""The defects of a record as the pages rank, link and explain them (``verify.report.defects``
makes them).

A record of schema 2 carries ``record["defects"]`` (one per distinct bug: a diagnosis, an
onset, a fix, a severity, the findings it explains). An older record has findings only; then
each (target, group.op) with findings is one defect, named ``<target>-<n>`` in catalogue order,
its severity the worst excess over its findings (NaN, inf, a crash or a non-principal output
counts as worse than any finite error), so that the pages read the same either way.
"""

from __future__ import annotations

import math
from collections import defaultdict

from reference import ops as catalogue

FAILING = ("NaN", "inf", "crash", "exception", "bad output", "hang")
# what a failure (no finite error) counts as when ranking: past every finite excess
FAILURE_EXCESS = math.inf


def of(record: dict) -> list[dict]:
    """The record's defects, ranked (severity rank 1 first); derived from the findings when
    the record has none."""
    ds = record.get("defects")
    if ds is None:
        ds = derived(record)
    return sorted(ds, key=lambda x: (x.get("severity", {}).get("rank") or 10**9, x["id"]))


def derived(record: dict) -> list[dict]:
    """One defect per (target, group.op) with findings (every role), in the ranked shape."""
    op_index = {k: i for i, k in enumerate(catalogue.OPS)}
    per: dict[tuple[str, str, str], list[int]] = defaultdict(list)
    for i, f in enumerate(record.get("findings", [])):
        per[(f["target"], f["group"], f["op"])].append(i)
    order = {t["name"]: i for i, t in enumerate(record.get("targets", []))}
    keys = sorted(per, key=lambda k: (order.get(k[0], 999), op_index.get((k[1], k[2]), 999)))
    out, count = [], defaultdict(int)
    for target, group, op in keys:
        idx = per[(target, group, op)]
        fs = [record["findings"][i] for i in idx]
        count[target] += 1
        classes = sorted({f["class"] for f in fs}, key=lambda c: [f["class"] for f in fs].index(c))
        excess = [_excess(f) for f in fs]
        worst = max(excess)
        pts = sum(f.get("points") or 0 for f in fs)
        tot = sum(f.get("of") or 0 for f in fs)
        worst_f = fs[excess.index(worst)]
        finite = [float(f["excess_max"]) for f in fs
                  if isinstance(f.get("excess_max"), (int, float))]
        out.append({
            "id": f"{target}-{count[target]}", "target": target,
            "title": f"{group}.{op}: {', '.join(classes)}",
            "diagnosis": None,
            "evidence": f"{len(fs)} finding(s) in " + ", ".join(
                sorted({f"{f['dtype']} {f['regime']}" for f in fs})),
            "cases": sorted({f["case"] for f in fs}),
            "regimes": sorted({f["regime"] for f in fs}),
            "findings": idx, "onset": None, "scaling": None, "fix": None,
            "severity": {"rank": None, "score": _score(worst),
                         "excess_max": max(finite) if finite else None,
                         "coverage": pts / tot if tot else 1.0,
                         "failing": math.isinf(worst)},
            "reproducer": worst_f.get("reproducer"), "snippet": None, "issue_file": None,
            "derived": True,
        })
    out.sort(key=lambda x: (-x["severity"]["score"], -x["severity"]["coverage"], x["id"]))
    for k, x in enumerate(out, 1):
        x["severity"]["rank"] = k
    return out


def _excess(f: dict) -> float:
    if f["class"] in ("wrong answer",):
        x = f.get("excess_max")
        return float(x) if isinstance(x, (int, float)) else FAILURE_EXCESS
    return FAILURE_EXCESS


def _score(excess: float) -> float:
    return 1e3 if math.isinf(excess) else math.log10(max(excess, 1.0))


def parts(defect: dict) -> set[tuple[str, str]]:
    """The (group, op) pairs a defect's cases name ("SE3.jl.float64" → ("SE3", "jl"))."""
    out = set()
    for c in defect.get("cases") or ():
        bits = c.split(".")
        if len(bits) >= 2:
            out.add((bits[0], bits[1]))
    return out


def by_cell(defects: list[dict]) -> dict[tuple[str, str, str], list[dict]]:
    """(target, group, op) → the defects touching that leaderboard cell, ranked."""
    out: dict[tuple[str, str, str], list[dict]] = defaultdict(list)
    for x in defects:
        for g, o in sorted(parts(x)):
            out[(x["target"], g, o)].append(x)
    return out


def anchor(defect_id: str) -> str:
    """The defect's anchor on every page (GitHub's anchor of a heading that is the id)."""
    from verify.report import document as d

    return d.anchor(defect_id)
