"""Findings: every cell of a target that fails, classified, with a reproducer.

A cell (target × group.op.dtype × regime) gives one finding per class it shows:

``wrong answer``   some point's normwise error exceeds ``THRESHOLD_EPS`` beyond what its
                   conditioning forces: error / max(κ, 1) > 4 eps (the ``excess`` metric; κ is
                   computed at every point whose error exceeds 2 eps, so this is exact). A cell
                   whose error is large only where κ is large is marked in the tables, not
                   listed here.
``non-principal``  a Log output that is a valid logarithm but not the principal one, away from
                   the branch cut (at the cut both branches are valid and nothing is listed).
``NaN``, ``inf``   a non-finite output at a finite input where the operation is defined.
``crash``          the worker died (signal, exit) or hung past the per-batch timeout on the
                   case's batch; ``exception``: the library raised; ``bad output``: it returned
                   something of the wrong shape or type.

Each finding carries a reproducer: the input as hex floats, the reference (rounded to the dtype
and as a double-double), the output, the error in eps and relative; for library adapters also
a snippet in the library's own public API (``snippet(group, op, dtype, inputs_hex)`` of the
adapter's module) and the interpreter it runs in; for driver programs the driver module's
``snippet(target_name, group, op, dtype, inputs_hex)``: C++ or Rust source calling the library
as the driver does.
"""

from __future__ import annotations

import importlib
import inspect
import math
from pathlib import Path

import numpy as np

from verify import metrics, reproduce, runner
from verify.verdict import defect

THRESHOLD_EPS = defect.DEFAULT_BOUND
"""eps: the gate's default bound (``[tool.lieverify] default``). A table cell is marked past it;
a point whose excess over conditioning passes it makes a ``wrong answer`` finding."""

CLASSES = ("wrong answer", "non-principal", "NaN", "inf", "crash", "exception", "bad output")

_CASE_CLASS = {"crash": "crash", "timeout": "crash", "malformed": "crash",
               "exception": "exception", "wrong_shape": "bad output", "bad_output": "bad output",
               "bad_request": "bad output", "unsupported": "bad output"}

ROOT = Path(__file__).resolve().parents[2]


def case_failure_class(error: str) -> str:
    """The class of a case that failed as a whole, from the runner's "kind: message"."""
    kind = error.split(":", 1)[0].strip()
    return _CASE_CLASS.get(kind, "crash")


def _regime_index(cr: runner.CaseRun, regime: str) -> np.ndarray:
    return np.flatnonzero(np.asarray(cr.samples.regimes, dtype=object) == regime)


def point_masks(cr: runner.CaseRun) -> dict[str, np.ndarray]:
    """Boolean masks over a measured case's points, one per pointwise finding class: the
    verdict's definition of a defect (``verify.verdict.defect.point_masks``, default bounds)."""
    masks = defect.point_masks(cr.errors)
    return {cls: masks[cls] for cls in ("wrong answer", "non-principal", "NaN", "inf")}


def _finite(x) -> float | None:
    """A number of the record: None when not finite (strict JSON; the finding's class and the
    reproducer's ``failure`` say why)."""
    x = float(x)
    return x if math.isfinite(x) else None


def reproducer(cr: runner.CaseRun, index: int) -> dict:
    """The point's input, reference and output as hex floats, with its errors."""
    r = runner.reproducer(cr, int(index))
    eps = metrics.EPS[cr.case.dtype]
    nw = float(cr.errors.normwise[index])
    out = {"index": int(index), "input": r["input"], "expected": r["expected"],
           "expected_hi": r["expected_hi"], "expected_lo": r["expected_lo"],
           "got": r.get("got"), "error_eps": _finite(nw),
           "relative_error": _finite(nw * eps), "componentwise_ulps":
           _finite(cr.errors.componentwise[index]), "failure": r.get("failure", "")}
    kappa = None if cr.errors.condition is None else float(cr.errors.condition[index])
    if kappa is not None and math.isfinite(kappa):
        out["condition"] = kappa
        out["excess_eps"] = _finite(cr.errors.excess[index])
    theta = _theta(cr, index)
    if theta is not None:
        out["theta"] = float(theta).hex()
    return out


def _theta(cr, index):
    from verify.report.collect import rotation_angles

    th = rotation_angles(cr)
    return None if th is None else th[index]


def adapter_snippet(adapter, group: str, op: str, dtype: str,
                    inputs_hex: list[list[str]]) -> dict:
    """The adapter module's snippet for this input, with the interpreter to run it in."""
    env = adapter.env
    venv = ".venv" if env == "main" else f".venvs/{adapter.env_name or env}"
    out = {"env": env, "python": f"{venv}/bin/python", "distribution": adapter.distribution}
    try:
        module = importlib.import_module(adapter.module)
        make = getattr(module, "snippet", None)
        if make is None:
            out["error"] = f"{adapter.module} defines no snippet()"
            return out
        # a module serving several targets (kornia, symforce and their variants) takes the name
        params = inspect.signature(make).parameters
        kwargs = {k: adapter.name for k in ("target", "name") if k in params}
        out["source"] = make(group, op, dtype, inputs_hex, **kwargs)
    except Exception as exc:  # a finding must not be lost because its snippet is
        out["error"] = f"snippet() raised {type(exc).__name__}: {exc}"
    return out


def driver_snippet(driver, group: str, op: str, dtype: str, inputs_hex: list[list[str]]
                   ) -> dict:
    """The snippet of the ``verify.drivers`` module declaring ``driver``: a program in the
    driver's language calling the library as the driver does."""
    import pkgutil

    import verify.drivers as drivers_pkg

    out = {"language": driver.language, "build": dict(driver.build)}
    for info in pkgutil.iter_modules(drivers_pkg.__path__):
        if not info.name.endswith("_targets"):
            continue
        module = importlib.import_module(f"{drivers_pkg.__name__}.{info.name}")
        if not any(d.name == driver.name for d in getattr(module, "DRIVERS", ())):
            continue
        make = getattr(module, "snippet", None)
        if make is None:
            out["error"] = f"{module.__name__} defines no snippet()"
            return out
        try:
            out["source"] = make(driver.name, group, op, dtype, inputs_hex)
        except Exception as exc:
            out["error"] = f"snippet() raised {type(exc).__name__}: {exc}"
        return out
    out["error"] = f"no verify.drivers module declares {driver.name!r}"
    return out


def _command(name: str, budget: str, seed: int, cr: runner.CaseRun) -> str:
    c = cr.case
    return (f"lieverify check {name} --budget {budget} --seed {seed} --group {c.group} "
            f"--op {c.op} --dtype {c.dtype}")


def target_findings(measured, *, budget: str, seed: int) -> list[dict]:
    """The findings of one measured target (``collect.Measured``), in catalogue order."""
    if not measured.measured:
        return []
    spec = measured.spec
    out = []
    for cr in measured.run.cases:
        r = cr.result
        if r.skipped is not None:
            continue
        base = {"target": spec.name, "kind": spec.kind, "role": spec.role,
                "case": r.name, "group": r.group, "op": r.op, "dtype": r.dtype,
                "command": _command(spec.name, budget, seed, cr)}
        if r.error is not None:
            f = {**base, "regime": "*", "class": case_failure_class(r.error),
                 "points": cr.samples.n if cr.samples is not None else None,
                 "of": cr.samples.n if cr.samples is not None else None,
                 "message": r.error.splitlines()[0][:500]}
            iso = measured.extra.get("isolated", {}).get(r.name)
            if iso is not None:
                f["reproducer"] = iso
                _attach_snippet(f, spec)
            out.append(f)
            continue
        if cr.errors is None:
            continue
        masks = point_masks(cr)
        for s in r.summaries:
            idx = _regime_index(cr, s.regime)
            for cls, mask in masks.items():
                hits = idx[mask[idx]]
                if hits.size == 0:
                    continue
                if cls == "wrong answer":
                    pick = hits[int(np.argmax(cr.errors.excess[hits]))]
                else:
                    pick = hits[0]
                f = {**base, "regime": s.regime, "class": cls, "points": int(hits.size),
                     "of": int(idx.size), "max_eps": _finite(s.stats["normwise"].max),
                     "excess_max": _finite(s.stats["excess"].max),
                     "reproducer": reproducer(cr, pick)}
                _attach_snippet(f, spec)
                out.append(f)
    return out


def _attach_snippet(finding: dict, spec) -> None:
    inputs = finding.get("reproducer", {}).get("input")
    if not inputs:
        return
    args = (finding["group"], finding["op"], finding["dtype"], inputs)
    if spec.adapter is not None:
        finding["snippet"] = adapter_snippet(spec.adapter, *args)
    elif spec.driver is not None:
        finding["snippet"] = driver_snippet(spec.driver, *args)


def all_findings(measured_list, *, budget: str, seed: int) -> list[dict]:
    """Findings of every target except the floor."""
    out = []
    for m in measured_list:
        if m.spec.role != "floor":
            out += target_findings(m, budget=budget, seed=seed)
    return out


def confirm_alone(found: list[dict], timeout: float = 60.0) -> None:
    """Send each finding's input alone to its target again. Where the output differs from the
    one the batch gave (a result that depends on the other points of the batch), record it as
    ``got_alone`` and mark the finding ``batch_dependent``: the snippet reproduces the output
    for the input alone."""
    from verify.worker.client import WorkerClient

    by_target: dict[str, list[dict]] = {}
    for f in found:
        r = f.get("reproducer")
        if r and r.get("got") is not None and f["class"] in ("wrong answer", "non-principal",
                                                              "NaN", "inf"):
            by_target.setdefault(f["target"], []).append(f)
    for name, fs in by_target.items():
        try:
            client = WorkerClient.for_target(name, timeout=timeout)
        except Exception:
            continue
        try:
            for f in fs:
                r = f["reproducer"]
                dt = np.dtype(f["dtype"])
                inputs = [np.array([[float.fromhex(h) for h in v]]).astype(dt)
                          for v in r["input"]]
                res = client.call(f["group"], f["op"], inputs, f["dtype"])
                if not res.ok:
                    f["alone"] = f"{res.kind}: {(res.failure or '').splitlines()[0][:300]}"
                    continue
                alone = [float(x).hex() for x in np.asarray(res.output, np.float64).ravel()]
                if reproduce.norm_hex(alone) != reproduce.norm_hex(r["got"]):
                    r["got_alone"] = alone
                    f["batch_dependent"] = True
        finally:
            client.close()


