"""``report --check``: a committed record against one remade now, honest across machines.

Everything that does not come from a target's float results (settings, reference, claims, the
targets' conventions) must be equal. A target measured with the committed record's dispatch
signature and version (``verify.dispatch``) must give the same cells and findings, bit for bit.
A target measured under another signature (another CPU level, numpy, libm or version) is
compared within ``verify.reproduce.FACTOR``: each committed finding must reproduce (the same
class, its max error within the factor), each cell's normwise max, p99 and RMS must stay within
the factor or within ``SLACK`` eps, a cell that had failing points must have some again. Not
compared there: sample counts (refinement searches around the worst point the target gave), the
componentwise, geodesic and defect maxima (the componentwise error of a component that is
nearly zero moves by orders of magnitude when one rounding moves: ×2 500 000 for
numpy-quaternion's SO(3) Log between AVX-512 and AVX2) and the excess over κ (κ's own estimate
moves with the output near the poles of J⁻¹); a finding's excess is judged with the finding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from verify import dispatch, reproduce
from verify.report import record

SLACK = 2.0
"""eps: cell statistics this close are equal whatever their ratio (errors of an eps or two move
by more than the factor when one rounding moves)."""



@dataclass
class Comparison:
    problems: list[str] = field(default_factory=list)
    outcomes: list[reproduce.Outcome] = field(default_factory=list)
    other_dispatch: dict[str, str] = field(default_factory=dict)  # target -> what differs

    @property
    def ok(self) -> bool:
        return not self.problems


def _by_name(entries):
    return {e["name"]: e for e in entries}


def _exact(a: dict, b: dict) -> bool:
    return (dispatch.same((a.get("environment") or {}).get("dispatch"),
                          (b.get("environment") or {}).get("dispatch"))
            and a.get("version") == b.get("version"))


def _why(a: dict, b: dict) -> str:
    da = (a.get("environment") or {}).get("dispatch")
    db = (b.get("environment") or {}).get("dispatch")
    parts = []
    if a.get("version") != b.get("version"):
        parts.append(f"version {a.get('version')} → {b.get('version')}")
    if not dispatch.same(da, db):
        parts.append(f"{dispatch.describe(da)} → {dispatch.describe(db)}")
    return "; ".join(parts)


def _close(a, b, dtype: str) -> bool:
    a, b = reproduce.number(a), reproduce.number(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return reproduce.within(b, a, dtype=dtype) or abs(a - b) <= SLACK


def _cells_within(c: dict, f: dict, where: str) -> list[str]:
    out = []
    if c.get("status") != f.get("status"):
        return [f"{where}: committed {c.get('status')}, remade {f.get('status')}"]
    regimes = {r["regime"]: r for r in f.get("regimes", [])}
    for rc in c.get("regimes", []):
        rf = regimes.get(rc["regime"])
        at = f"{where} [{rc['regime']}]"
        if rf is None:
            out.append(f"{at}: not in the remade report")
            continue
        for key in ("failures", "non_principal"):
            if bool(rc.get(key)) != bool(rf.get(key)):
                out.append(f"{at}: {key} committed {rc.get(key)}, remade {rf.get(key)}")
        pairs = [(f"normwise {k}", (rc.get("normwise") or {}).get(k),
                  (rf.get("normwise") or {}).get(k)) for k in ("max", "p99", "rms")]
        for name, a, b in pairs:
            if not _close(a, b, c["dtype"]):
                out.append(f"{at}: {name} committed {a}, remade {b}: beyond "
                           f"×{reproduce.FACTOR:g} and {SLACK:g} eps")
    return out


def _defects_differences(committed: list, fresh: list, exact: dict) -> list[str]:
    """Defects of a target measured under the record's dispatch: bit for bit; under another:
    the same ids over the same cases, onsets within ``reproduce.FACTOR``."""
    def by_id(ds):
        return {d["id"]: d for d in ds}

    a, b = by_id(committed), by_id(fresh)
    out = []
    for key in dict.fromkeys([*a, *b]):
        where = f"record.defects[{key}]"
        if key not in a or key not in b:
            out.append(f"{where}: only in the {'remade' if key in b else 'committed'} one")
            continue
        if exact.get(a[key]["target"], True):
            out += record.differences(a[key], b[key], where)
            continue
        if a[key]["cases"] != b[key]["cases"]:
            out.append(f"{where}: cases {a[key]['cases']} committed, {b[key]['cases']} remade")
        for end in ("theta", "theta_high"):
            x, y = a[key]["onset"].get(end), b[key]["onset"].get(end)
            if (x is None) != (y is None) or (x is not None and not reproduce.within(y, x)):
                out.append(f"{where}.onset.{end}: committed {x!r}, remade {y!r}")
    return out


def compare(committed: dict, fresh: dict) -> Comparison:
    """Where the remade record ``fresh`` departs from ``committed``, and how each committed
    finding reproduced."""
    out = Comparison()
    skip = {"targets", "accuracy", "findings", "defects"}
    out.problems += record.differences(
        {k: v for k, v in record.reproducible(committed).items() if k not in skip},
        {k: v for k, v in record.reproducible(fresh).items() if k not in skip})

    ct, ft = _by_name(committed.get("targets", [])), _by_name(fresh.get("targets", []))
    if list(ct) != list(ft):
        out.problems.append(f"record.targets: committed {list(ct)}, remade {list(ft)}")
    exact = {}
    for name in ct:
        if name not in ft:
            continue
        a, b = ct[name], ft[name]
        exact[name] = _exact(a, b)
        if exact[name]:
            out.problems += record.differences(a, b, f"record.targets[{name}]")
        else:
            out.other_dispatch[name] = _why(a, b)
            keep = {"environment", "version"}
            out.problems += record.differences({k: v for k, v in a.items() if k not in keep},
                                               {k: v for k, v in b.items() if k not in keep},
                                               f"record.targets[{name}]")

    def cells(rec):
        return {(e["target"], e["case"]): e for e in rec.get("accuracy", [])}

    cc, fc = cells(committed), cells(fresh)
    for key in dict.fromkeys([*cc, *fc]):
        where = f"record.accuracy[{key[0]} {key[1]}]"
        if key not in cc or key not in fc:
            out.problems.append(f"{where}: only in the {'remade' if key in fc else 'committed'} "
                                f"one")
        elif exact.get(key[0], True):
            out.problems += record.differences(cc[key], fc[key], where)
        else:
            out.problems += _cells_within(cc[key], fc[key], where)

    out.problems += _defects_differences(committed.get("defects") or [],
                                         fresh.get("defects") or [], exact)

    def regime_cell(rec_cells, f):
        e = rec_cells.get((f["target"], f["case"])) or {}
        return next((r for r in e.get("regimes", []) if r["regime"] == f["regime"]), None)

    def key_of(f):
        return (f["target"], f["case"], f["regime"], f["class"])

    remade = {key_of(f): f for f in fresh.get("findings", [])}
    seen = set()
    for f in committed.get("findings", []):
        k = key_of(f)
        seen.add(k)
        o = reproduce.judge_remade(f, remade.get(k), exact=exact.get(f["target"], True),
                                   cell=regime_cell(fc, f))
        out.outcomes.append(o)
        if not o.ok:
            out.problems.append(f"finding {f['target']} {f['case']} {f['regime']} "
                                f"({f['class']}): {o.message}")
    for k, f in remade.items():
        if k in seen:
            continue
        cell = regime_cell(cc, f)
        old = (cell or {}).get("normwise", {}).get("max")
        if (not exact.get(f["target"], True) and f["class"] == "wrong answer" and old is not None
                and reproduce.within(reproduce.number(f.get("max_eps")), float(old),
                                     dtype=f["dtype"])):
            continue  # past the bound here, within the factor of the committed cell
        out.problems.append(f"finding {f['target']} {f['case']} {f['regime']} ({f['class']}): "
                            f"only in the remade report")
    return out
