"""The leaderboard: one row per measured target, one column per group.op, each cell the worst
*excess* error (normwise error / max(κ, 1), in eps; the record's per-regime ``excess_max``) over
the op's dtypes and regimes, in classes. A cell where some output was NaN/inf or the library
crashed is ``fail`` whatever its finite errors; a case the target does not offer is ``none``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

from reference import ops as catalogue

# (class, label, upper bound of the excess in eps)
CLASSES = (("c4", "≤ 4 eps", 4.0), ("c1e3", "≤ 1e3", 1e3), ("c1e8", "≤ 1e8", 1e8),
           ("worse", "worse", math.inf), ("fail", "NaN/crash", None),
           ("none", "not offered", None))
LABEL = {k: lab for k, lab, _ in CLASSES}
SIGN = {"c4": "🟩", "c1e3": "🟨", "c1e8": "🟧", "worse": "🟥", "fail": "✗", "none": "·"}


@dataclass
class Cell:
    klass: str = "none"
    excess: float | None = None  # the worst finite excess (eps)
    failures: int = 0
    non_principal: int = 0
    dtypes: list = field(default_factory=list)


def classify(excess: float | None) -> str:
    if excess is None:
        return "c4"
    for k, _, hi in CLASSES[:4]:
        if excess <= hi:
            return k
    return "worse"


def matrix(record: dict) -> tuple[list[str], list[tuple[str, str]], dict]:
    """(rows: target names, columns: (group, op), cells: (target, group, op) → Cell)."""
    rows = [t["name"] for t in record["targets"] if t["status"] == "measured"]
    cells: dict[tuple[str, str, str], Cell] = defaultdict(Cell)
    offered: set[tuple[str, str]] = set()
    for e in record["accuracy"]:
        if e["status"] == "skipped" or e["target"] not in rows:
            continue
        k = (e["target"], e["group"], e["op"])
        c = cells[k]
        offered.add((e["group"], e["op"]))
        if c.klass == "none":
            c.klass = "c4"
        c.dtypes.append(e["dtype"])
        if e["status"] == "failed":
            c.failures += 1
            continue
        for r in e.get("regimes", []):
            x = _excess(r)
            if x is not None:
                c.excess = x if c.excess is None else max(c.excess, x)
            c.failures += r.get("failures", 0)
            c.non_principal += r.get("non_principal", 0)
    for c in cells.values():
        if c.klass == "none":
            continue
        c.klass = "fail" if c.failures else classify(c.excess)
        if c.non_principal and c.klass in ("c4", "c1e3", "c1e8"):
            c.klass = "worse"  # a valid but non-principal output is a wrong answer
    cols = [k for k in catalogue.OPS if k in offered]
    return rows, cols, dict(cells)


def worst_excess(record: dict) -> dict[str, float]:
    """target → the worst excess over every regime it was measured in (inf where an error
    overflowed)."""
    out: dict[str, float] = {}
    for e in record["accuracy"]:
        for r in e.get("regimes", []) or ():
            x = _excess(r)
            if x is not None:
                out[e["target"]] = max(out.get(e["target"], 0.0), float(x))
    return out


def _excess(regime: dict) -> float | None:
    """A regime's worst excess: inf where it overflowed (``infinite``; null in the JSON), None
    where no point has one."""
    if "excess" in regime.get("infinite", ()):
        return math.inf
    x = regime.get("excess_max")
    return float(x) if isinstance(x, (int, float)) and not math.isnan(x) else None
