"""Run the report's targets: one budget, one seed, every target through ``verify.runner.run``.

``default_targets(suite)`` names what a report covers: the exemplary implementation (the
floor), the note's formulas and ``careful`` (context), every library adapter of the suite's
environments and every driver program. ``collect`` runs each and keeps, per target, the
runner's ``Run`` (per case: samples, reference values, outputs, per-point errors, per-regime
summaries with reproducers) or the concrete reason it could not be measured: a library that
is not installed, a driver not built, a spec that names nothing, a worker that would not
start. A target that fails never stops the report.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from reference import ops as catalogue
from verify import metrics, runner
from verify.errors import UserError
from verify.sampling import draws
from verify.sampling import inputs as sampling

FLOOR = "exemplary"
CONTEXT = ("note-group", "careful")
SUITES = ("default", "torch")
NOT_BY_DEFAULT = {"eigen-broken": "a deliberately broken build, for the gate's own tests"}
"""Targets a default report leaves out (they can still be named with --targets)."""
SUITE_ENVS = {"default": ("main", "own"), "torch": ("torch",)}


@dataclass(frozen=True)
class TargetSpec:
    """A target of the report: its name, what kind of thing it is, and its role."""

    name: str
    kind: str  # "exemplary", "specimen", "library", "driver", "spec"
    role: str  # "floor", "context", "library"
    adapter: object | None = None  # verify.targets.libs.Adapter
    driver: object | None = None  # verify.drivers.Driver


@dataclass
class Measured:
    """One target after its run: ``run`` (a ``verify.runner.Run``) or the ``reason`` it has
    none."""

    spec: TargetSpec
    run: runner.Run | None = None
    reason: str | None = None
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def measured(self) -> bool:
        return self.run is not None


def _libraries():
    from verify.targets.libs import adapters

    return adapters()


def _drivers():
    from verify.drivers import drivers

    return drivers()


def describe(name: str) -> TargetSpec:
    """The ``TargetSpec`` of a target name; ``UserError`` naming it when it is unknown."""
    from verify.targets.resolve import BUILTIN_ALIASES
    from verify.targets.specimens import BUILTIN_TARGETS

    if name == FLOOR:
        return TargetSpec(name, "exemplary", "floor")
    if name in BUILTIN_TARGETS or name in BUILTIN_ALIASES:
        return TargetSpec(name, "specimen", "context")
    libs = _libraries()
    if name in libs:
        return TargetSpec(name, "library", "library", adapter=libs[name])
    drv = _drivers()
    if name in drv:
        return TargetSpec(name, "driver", "library", driver=drv[name])
    if ":" in name:
        return TargetSpec(name, "spec", "library")
    known = sorted({*BUILTIN_TARGETS, *BUILTIN_ALIASES, *libs, *drv})
    raise UserError(f"--targets: unknown target {name!r}; known targets: {', '.join(known)} "
                    f"(or a 'package.module:object' / 'path/to/file.py:object' spec)")


def default_targets(suite: str = "default") -> list[str]:
    """The target names a suite's report covers, floor first."""
    if suite not in SUITES:
        raise UserError(f"--suite {suite!r}; expected one of {', '.join(SUITES)}")
    envs = SUITE_ENVS[suite]
    libs = sorted(n for n, a in _libraries().items() if a.env in envs)
    names = [FLOOR]
    if suite == "default":
        names += [*CONTEXT, *libs, *sorted(d for d in _drivers() if d not in NOT_BY_DEFAULT)]
    else:
        names += libs
    return names


def parse_targets(text: str) -> list[str]:
    """``a,b,c`` → names, checked (``UserError`` names an unknown one), duplicates dropped."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise UserError(f"--targets {text!r}: no target named")
    for n in names:
        describe(n)
    return list(dict.fromkeys(names))


def _reason(exc: BaseException) -> str:
    name = type(exc).__name__
    text = str(exc).strip() or name
    first = text.splitlines()[0]
    return first if name in ("UserError",) else f"{name}: {first}"


def measure_target(spec: TargetSpec, *, budget: str, seed: int, groups=None, ops=None,
                   dtypes=None, n=None, cache_dir=None, executor=None, timeout: float = 60.0,
                   progress: bool | None = None) -> Measured:
    """Run one target; any failure to start it becomes the ``reason`` it was not measured."""
    start = time.monotonic()
    try:
        if spec.driver is not None:
            spec.driver.argv()  # DriverNotBuilt says how to build it
        run_ = runner.run(spec.name, budget=budget, groups=groups, ops=ops, dtypes=dtypes,
                          seed=seed, n=n, cache_dir=cache_dir, executor=executor,
                          timeout=timeout, progress=progress)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # not installed, not built, bad spec, worker would not start
        return Measured(spec, reason=_reason(exc), seconds=time.monotonic() - start)
    return Measured(spec, run=run_, seconds=time.monotonic() - start)


def collect(names: Sequence[str], *, budget: str = "standard", seed: int = 0, groups=None,
            ops=None, dtypes=None, n=None, cache_dir=None, timeout: float = 60.0,
            progress: bool | None = None, log=None) -> list[Measured]:
    """Measure every target of ``names`` (in order), sharing one process pool for the
    reference values."""
    from verify.truth import process_pool

    say = log or (lambda text: print(text, file=sys.stderr, flush=True))
    specs = [describe(nm) for nm in names]
    out: list[Measured] = []
    pool = process_pool()  # before any progress-bar thread exists (see verify.truth)
    try:
        for i, spec in enumerate(specs, 1):
            say(f"[{i}/{len(specs)}] {spec.name}: measuring ({budget} budget, seed {seed})")
            m = measure_target(spec, budget=budget, seed=seed, groups=groups, ops=ops,
                               dtypes=dtypes, n=n, cache_dir=cache_dir, executor=pool,
                               timeout=timeout, progress=progress)
            isolate_failures(m)
            say(f"[{i}/{len(specs)}] {spec.name}: "
                + (f"{len(m.run.cases)} cases in {m.seconds:.1f} s" if m.measured
                   else f"not measured: {m.reason}"))
            out.append(m)
    finally:
        pool.shutdown(cancel_futures=True)
    return out


# --- per-point rotation angles, for the plots ----------------------------------------------------

def rotation_angles(cr: runner.CaseRun) -> np.ndarray | None:
    """θ of each point of a case: the norm of the tangent's rotation part, or the angle of the
    (first) element or quaternion input (from the sampler where it kept it)."""
    s = cr.samples
    if s is None:
        return None
    kind = cr.case.spec.inputs[0]
    if kind == "tangent":
        rot = sampling.rotation_part(cr.case.group, np.asarray(s.inputs[0], np.float64),
                                     cr.case.convention)
        return draws.norms(rot)
    if s.theta is not None and len(s.theta) == s.n:
        return np.abs(np.asarray(s.theta, np.float64))
    return element_angles(cr.case.group, kind, cr.case.convention,
                          np.asarray(s.inputs[0], np.float64))


def element_angles(group: str, kind: str, convention, values: np.ndarray) -> np.ndarray | None:
    """The rotation angle of element or quaternion values, in float64 (for plotting)."""
    part = metrics.rotation_part(group, kind, convention, values)
    if part is None:
        return None
    form, block = part
    if form == "quaternion":
        return 2 * np.arctan2(draws.norms(block[:, 1:]), np.abs(block[:, 0]))
    if form == "scaled":
        s = np.cbrt(np.linalg.det(block))
        block = block / s[:, None, None]
    if block.shape[-1] == 2:
        return np.abs(np.arctan2(block[:, 1, 0], block[:, 0, 0]))
    w = np.stack([block[:, 2, 1] - block[:, 1, 2], block[:, 0, 2] - block[:, 2, 0],
                  block[:, 1, 0] - block[:, 0, 1]], axis=1) / 2
    c = (np.trace(block, axis1=1, axis2=2) - 1) / 2
    return np.arctan2(draws.norms(w), c)


def op_order() -> list[tuple[str, str]]:
    """Every (group, op) of the catalogue, in catalogue order."""
    return list(catalogue.OPS)


# --- one failing point for a case that failed as a whole ----------------------------------------

ISOLATE_CALLS = 24
ISOLATE_TIMEOUT = 10.0


def isolate_failure(client, cr: runner.CaseRun, *, max_calls: int = ISOLATE_CALLS) -> dict | None:
    """Bisect a failing batch down to one input point that fails alone (a crash, an exception,
    a hang): its reproducer, or None when no single point fails within ``max_calls`` calls."""
    s, c = cr.samples, cr.case
    if s is None or s.n == 0:
        return None
    cur = np.arange(s.n)
    calls = 0

    def fails(index):
        nonlocal calls
        calls += 1
        res = client.call(c.group, c.op, [a[index] for a in s.inputs], c.dtype)
        return None if res.ok else res

    while cur.size > 1 and calls < max_calls:
        first, second = cur[: cur.size // 2], cur[cur.size // 2:]
        if fails(first) is not None:
            cur = first
        elif calls < max_calls and fails(second) is not None:
            cur = second
        else:
            return None  # the batch fails only as a whole
    if cur.size != 1 or calls >= max_calls + 1:
        return None
    res = fails(cur)
    if res is None:
        return None
    i = int(cur[0])
    t = cr.truth
    return {"index": i, "input": [runner._hex(a[i]) for a in s.inputs],
            "expected": runner._hex(t.rounded[i]), "expected_hi": runner._hex(t.value_hi[i]),
            "expected_lo": runner._hex(t.value_lo[i]), "got": None,
            "failure": res.kind, "message": (res.failure or "").splitlines()[0][:500]}


def isolate_failures(measured: Measured, *, timeout: float = ISOLATE_TIMEOUT) -> None:
    """``isolate_failure`` for every case of ``measured`` that failed as a whole; the results
    go to ``measured.extra["isolated"]`` by case name."""
    if not measured.measured:
        return
    failed = [cr for cr in measured.run.cases
              if cr.result.error is not None and cr.samples is not None]
    if not failed:
        return
    from verify.worker.client import WorkerClient

    found = measured.extra.setdefault("isolated", {})
    try:
        client = WorkerClient.for_target(measured.spec.name, timeout=timeout)
    except Exception:  # the worker started for the run; if it cannot now, keep the batch
        return
    try:
        for cr in failed:
            r = isolate_failure(client, cr)
            if r is not None:
                found[cr.result.name] = r
    finally:
        client.close()
