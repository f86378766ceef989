"""The runner: sample sets → reference values → a target's outputs → errors → per-regime tables.

``run(target)`` starts the target in a worker process (``verify.worker``), asks it what it
offers, builds or loads from the cache the sample sets and reference values of every case it
offers (``verify.truth``), sends each case's inputs as one batch, measures the outputs
(``verify.metrics``) and summarises them per regime. A crash, hang, exception or wrong shape in
the target fails that case with its message; the run goes on. ``refine`` then searches around
the worst points for worse ones, within a budget.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from reference import ops as catalogue
from verify import metrics
from verify.errors import UserError
from verify.sampling import inputs as sampling
from verify.sampling.sampleset import Case, SampleSet
from verify.truth import SharedPool, TruthSet, condition_numbers, sample_sets, truth_sets
from verify.verdict import defect
from verify.verdict.budgets import BUDGETS, Budget  # noqa: F401
from verify.verdict.budgets import budget as budget_named
from verify.verdict.gate import CaseResult
from verify.worker.client import WorkerClient


@dataclass
class CaseRun:
    case: Case
    result: CaseResult
    samples: SampleSet | None = None
    truth: TruthSet | None = None
    outputs: np.ndarray | None = None
    errors: metrics.PointErrors | None = None
    seconds: float | None = None  # the target's time for the batch, as the worker measured it


@dataclass
class Run:
    target: object  # TargetInfo
    cases: list[CaseRun] = field(default_factory=list)
    worker: dict = field(default_factory=dict)

    @property
    def results(self) -> list[CaseResult]:
        return [c.result for c in self.cases]


def _hex(values: np.ndarray) -> list[str]:
    return [float(v).hex() for v in np.asarray(values, np.float64).ravel()]


def reproducer(cr: CaseRun, index: int) -> dict:
    """The worst input of a regime as hex floats with the expected and the produced output."""
    s, t = cr.samples, cr.truth
    out = {
        "case": cr.case.key(),
        "index": int(index),
        "input": [_hex(a[index]) for a in s.inputs],
        "expected": _hex(t.rounded[index]),
        "expected_hi": _hex(t.value_hi[index]),
        "expected_lo": _hex(t.value_lo[index]),
    }
    if cr.outputs is not None:
        out["got"] = _hex(cr.outputs[index])
    if cr.errors is not None:
        out["errors_eps"] = {
            m: float(getattr(cr.errors, m)[index]) for m in metrics.PointErrors.METRICS
        }
        out["failure"] = str(cr.errors.failure[index])
        out["flags"] = int(cr.errors.flags[index])
    return out


def condition(cr: CaseRun, index: np.ndarray | None = None, *, cache_dir=None,
              executor=None) -> np.ndarray:
    """κ at the case's points (or at ``index``): the derivative of the exact operation at each
    float input, computed by the reference at high precision (``reference.precise.condition``
    through ``verify.truth.condition_numbers``: in parallel, cached on disk)."""
    idx = np.arange(cr.samples.n) if index is None else np.asarray(index)
    return condition_numbers(cr.samples, idx, cache_dir=cache_dir, executor=executor,
                             progress=False)


def is_a_log(cr: CaseRun, *, cache_dir=None, executor=None) -> metrics.IsALog:
    """For ``metrics.measure``: does the reference Exp of each (non-principal candidate) output
    reproduce the case's input element? One cached reference job of Exp at the outputs."""
    case = Case(cr.case.group, "exp", "float64", cr.case.convention)

    def check(idx: np.ndarray, outputs: np.ndarray) -> np.ndarray:
        job = sampling.from_inputs(case, [np.asarray(outputs, np.float64)],
                                   spec={"log_check_of": cr.samples.content_hash})
        (t,) = truth_sets([job], cache_dir=cache_dir, executor=executor, progress=False,
                          description="Exp of non-principal Logs")
        return metrics.exp_reproduces(cr.case.group, cr.case.convention,
                                      cr.samples.inputs[0][idx], t.value_hi, t.value_lo,
                                      cr.case.dtype, t.certified)

    return check


def _measure(cr: CaseRun, *, kappa: np.ndarray | None = None, cache_dir=None,
             executor=None) -> None:
    case, t = cr.case, cr.truth
    cr.errors = metrics.measure(
        case.group, case.op, cr.outputs, t.value_hi, t.value_lo, dtype=case.dtype,
        convention=case.convention, branch_cut=t.branch_cut, certified=t.certified,
        condition=kappa, is_a_log=is_a_log(cr, cache_dir=cache_dir, executor=executor),
    )
    summaries = metrics.summarize(cr.errors, cr.samples.regimes)
    worst = np.array([s.worst_index for s in summaries if s.worst_index is not None], int)
    kappa = np.full(cr.samples.n, np.nan) if kappa is None else kappa.copy()
    missing = worst[np.isnan(kappa[worst])] if worst.size else worst
    if missing.size:  # every reproducer carries κ
        kappa[missing] = condition(cr, missing, cache_dir=cache_dir, executor=executor)
    kappa_at = {i: k for i, k in enumerate(kappa.tolist()) if np.isfinite(k)}
    repro = {}
    for s in summaries:
        if s.worst_index is None:
            continue
        r = reproducer(cr, s.worst_index)
        k = kappa_at.get(s.worst_index)
        if k is not None:
            r["condition"] = k
            nw = r.get("errors_eps", {}).get("normwise")
            if nw is not None and np.isfinite(nw):
                # error within 2κ eps is what the input's own rounding can force
                r["forced_by_conditioning"] = bool(nw <= 2 * max(k, 1.0))
        repro[s.regime] = r
    cr.result = CaseResult(case.group, case.op, case.dtype, tuple(summaries),
                           reproducers=repro,
                           evidence=defect.evidence(cr.errors, cr.samples.regimes,
                                                    cr.samples.inputs))


CONDITION_FROM = 2.0
"""κ is computed (lazily) at every point whose normwise error exceeds this many eps: elsewhere
error / κ ≤ error ≤ 2 eps already, so the ``excess`` metric is exact for gating at any bound
≥ 2 without paying for κ at every point."""


def _call(client: WorkerClient, cr: CaseRun, *, full_condition: bool = False,
          cache_dir=None, executor=None) -> None:
    res = client.call(cr.case.group, cr.case.op, list(cr.samples.inputs), cr.case.dtype)
    cr.seconds = res.worker_seconds
    if not res.ok:
        cr.result = CaseResult(cr.case.group, cr.case.op, cr.case.dtype,
                               error=f"{res.kind}: {res.failure}")
        return
    cr.outputs = np.asarray(res.output)
    _measure_with_condition(cr, full_condition=full_condition, cache_dir=cache_dir,
                            executor=executor)


def _measure_with_condition(cr: CaseRun, *, full_condition: bool = False, cache_dir=None,
                            executor=None) -> None:
    if full_condition:
        kappa = condition(cr, cache_dir=cache_dir, executor=executor)
    else:
        t = cr.truth
        first = metrics.measure(cr.case.group, cr.case.op, cr.outputs, t.value_hi, t.value_lo,
                                dtype=cr.case.dtype, convention=cr.case.convention,
                                branch_cut=t.branch_cut, certified=t.certified)
        idx = np.flatnonzero(np.isfinite(first.normwise) & (first.normwise > CONDITION_FROM))
        kappa = np.full(cr.samples.n, np.nan)
        if idx.size:
            kappa[idx] = condition(cr, idx, cache_dir=cache_dir, executor=executor)
    _measure(cr, kappa=kappa, cache_dir=cache_dir, executor=executor)


def plan(info, *, groups: Sequence[str] | None = None, ops: Sequence[str] | None = None,
         dtypes: Sequence[str] | None = None) -> tuple[list[Case], list[CaseResult]]:
    """The cases to run for a target, and the catalogue entries it does not offer (skipped)."""
    cases, skipped = [], []
    for (g, o) in catalogue.OPS:
        if groups and g not in groups or ops and o not in ops:
            continue
        for dt in dtypes or ("float64", "float32"):
            if (g, o) not in info.ops:
                skipped.append(CaseResult(g, o, dt, skipped="not offered by the target"))
            elif dt not in info.dtypes:
                skipped.append(CaseResult(g, o, dt, skipped=f"{dt} not supported"))
            else:
                cases.append(Case(g, o, dt, info.convention))
    return cases, skipped


def subset(s: SampleSet, t: TruthSet, fraction: float) -> tuple[SampleSet, TruthSet]:
    """Every ``1/fraction``-th point of each regime of ``s`` (at least one per regime), with
    its reference values: a budget's smaller sample drawn from the standard one."""
    step = max(1, round(1 / fraction))
    regimes = np.asarray(s.regimes, dtype=object)
    idx = np.sort(np.concatenate([np.flatnonzero(regimes == r)[::step]
                                  for r in dict.fromkeys(regimes.tolist())]
                                 or [np.zeros(0, int)]))
    sub = SampleSet(s.case, tuple(a[idx] for a in s.inputs), np.asarray(s.regimes)[idx],
                    {k: np.asarray(v)[idx] for k, v in s.labels.items()},
                    None if s.theta is None else np.asarray(s.theta)[idx], s.seed,
                    {**s.spec, "subset": f"every {step}th point of each regime"})
    return sub, TruthSet(sub, t.value_hi[idx], t.value_lo[idx], t.rounded[idx], t.radius[idx],
                         t.status[idx], t.prec[idx], t.branch_cut[idx],
                         None if t.decimal is None else t.decimal[idx], t.reference_version,
                         t.settings)


def check_offered(info, groups: Sequence[str] | None, ops: Sequence[str] | None,
                  dtypes: Sequence[str] | None) -> None:
    """A UserError for an explicitly requested group, op or dtype the target does not offer
    (a run restricted to it would measure nothing and pass on nothing)."""
    offered = [(g, o) for (g, o) in catalogue.OPS if (g, o) in info.ops]
    have_groups = list(dict.fromkeys(g for g, _ in offered))
    for g in groups or ():
        if g not in have_groups:
            raise UserError(f"--group {g}: target {info.name} does not offer {g} (it offers "
                            f"{', '.join(have_groups) or 'nothing'})")
    for o in ops or ():
        if not any(op == o and (not groups or g in groups) for g, op in offered):
            where = f" in {', '.join(groups)}" if groups else ""
            have = sorted({op for g, op in offered if not groups or g in groups})
            raise UserError(f"--op {o}: target {info.name} does not offer {o}{where} (it "
                            f"offers {', '.join(have) or 'nothing'})")
    for dt in dtypes or ():
        if dt not in info.dtypes:
            raise UserError(f"--dtype {dt}: target {info.name} does not support {dt} (it "
                            f"supports {', '.join(info.dtypes)})")


def run(target: str, *, budget: str = "quick", groups: Sequence[str] | None = None,
        ops: Sequence[str] | None = None, dtypes: Sequence[str] | None = None, seed: int = 0,
        n: int | None = None, cache_dir=None, executor=None, python: str | None = None,
        timeout: float = 60.0, progress: bool | None = None,
        full_condition: bool = False, strict: bool = False) -> Run:
    """Run ``target`` over every case it offers (or those of ``groups``/``ops``/``dtypes``) at
    the budget's sample count and refinement. ``full_condition`` computes κ at every point;
    otherwise at every point whose normwise error exceeds ``CONDITION_FROM`` and at each
    regime's worst point. ``strict`` (the gate, check and the plugin): a requested group, op or
    dtype the target does not offer is a UserError (``check_offered``)."""
    b = budget_named(budget)
    shared = SharedPool() if executor is None else None  # one pool for all the run's calls
    executor = executor if shared is None else shared
    try:
        return _run(target, b, groups, ops, dtypes, seed, n, cache_dir, executor, python,
                    timeout, progress, full_condition, strict)
    finally:
        if shared is not None:
            shared.shutdown(cancel_futures=True)


def _run(target, b, groups, ops, dtypes, seed, n, cache_dir, executor, python, timeout,
         progress, full_condition, strict) -> Run:
    client = (WorkerClient(target, python=python, timeout=timeout) if python
              else WorkerClient.for_target(target, timeout=timeout))
    try:
        info = client.info
        if strict:
            check_offered(info, groups, ops, dtypes)
        cases, skipped = plan(info, groups=groups, ops=ops, dtypes=dtypes)
        requests = [(c, n or max(1, round(b.scale * sampling.default_count(c.group, c.op))))
                    for c in cases]
        kw = dict(cache_dir=cache_dir, executor=executor, progress=progress)
        kw_cond = dict(cache_dir=cache_dir, executor=executor)
        sets = sample_sets(requests, seed, **kw)
        truths = truth_sets(sets, description="reference values", **kw)
        if b.fraction < 1 and n is None:
            pairs = [subset(s, t, b.fraction) for s, t in zip(sets, truths)]
            sets, truths = [p[0] for p in pairs], [p[1] for p in pairs]
        out = Run(info, worker=dict(client.worker))
        for case, s, t in zip(cases, sets, truths):
            cr = CaseRun(case, CaseResult(case.group, case.op, case.dtype), s, t)
            _call(client, cr, full_condition=full_condition, **kw_cond)
            out.cases.append(cr)
        for r in range(b.refine_rounds):
            refine(client, out, cache_dir=cache_dir, executor=executor, seed=seed + 1 + r)
        out.cases.extend(CaseRun(Case(sk.group, sk.op, sk.dtype, info.convention), sk)
                         for sk in skipped)
        return out
    finally:
        client.close()


# --- worst-case search --------------------------------------------------------------------------

REFINE_WORST = 8  # points per case whose neighbourhoods are searched
REFINE_NEIGHBOURS = 16  # new points around each


def _neighbours(x: np.ndarray, rng: np.random.Generator, dtype: str) -> np.ndarray:
    """Points near x: every component moved by a few ulps up to a relative 2⁻¹⁰ (chunk search
    over scale and direction at once: θ and the axis both move)."""
    k = REFINE_NEIGHBOURS
    rel = 2.0 ** -rng.uniform(10, 50, size=(k, 1))
    step = rel * rng.standard_normal((k, x.size)) * np.maximum(np.abs(x), np.finfo(dtype).tiny)
    ulps = rng.integers(-4, 5, size=(k, x.size)) * np.spacing(np.abs(x).astype(dtype))
    y = (x[None, :] + np.where(rng.random((k, 1)) < 0.5, step, ulps)).astype(dtype)
    return y


def refine(client: WorkerClient, run_: Run, *, cache_dir=None, executor=None,
           seed: int = 1) -> None:
    """Search around each tangent-input case's worst points; merge worse points into the case.

    Only cases whose inputs are tangents are refined (perturbing an element would take it off
    the group and change the question asked)."""
    rng = np.random.default_rng(seed)
    for cr in run_.cases:
        if cr.errors is None or cr.case.spec.inputs != ("tangent",):
            continue
        err = np.where(np.isfinite(cr.errors.normwise), cr.errors.normwise, -1.0)
        worst = np.argsort(err)[::-1][:REFINE_WORST]
        if worst.size == 0 or err[worst[0]] <= 0:
            continue
        base = cr.samples.inputs[0]
        cand = np.concatenate([_neighbours(base[i].astype(np.float64), rng, cr.case.dtype)
                               for i in worst])
        cand = cand[np.all(np.isfinite(cand), axis=1)]
        new = sampling.from_inputs(cr.case, [cand], spec={"refined_from": cr.samples.content_hash,
                                                           "seed": seed})
        (t,) = truth_sets([new], cache_dir=cache_dir, executor=executor, progress=False,
                          description="refinement")
        trial = CaseRun(cr.case, cr.result, new, t)
        _call(client, trial, cache_dir=cache_dir, executor=executor)
        if trial.errors is None:
            continue
        merged_inputs = [np.concatenate([a, b]) for a, b in zip(cr.samples.inputs, new.inputs)]
        merged = SampleSet(cr.case, tuple(merged_inputs),
                           np.concatenate([cr.samples.regimes, new.regimes]),
                           {}, None, cr.samples.seed,
                           {**cr.samples.spec, "refined": int(len(new))})
        cr.samples = merged
        cr.truth = _concat_truth(merged, cr.truth, t)
        cr.outputs = np.concatenate([cr.outputs, trial.outputs])
        _measure_with_condition(cr, cache_dir=cache_dir, executor=executor)


def _concat_truth(samples: SampleSet, a: TruthSet, b: TruthSet) -> TruthSet:
    def cat(name):
        return np.concatenate([getattr(a, name), getattr(b, name)])

    return TruthSet(samples, cat("value_hi"), cat("value_lo"), cat("rounded"), cat("radius"),
                    cat("status"), cat("prec"), cat("branch_cut"), None,
                    a.reference_version, a.settings)
