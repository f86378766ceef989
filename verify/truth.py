"""Truth sets: reference values for a sample set, cached on disk, computed in parallel.

A ``TruthSet`` holds, for each point of a ``SampleSet``, the reference value as a double-double
(``value_hi + value_lo``), its correct rounding to the dtype, the bound on the distance from the
exact value, the working precision and a ``Status`` (only ``CERTIFIED`` points may be used).

Cache. Entries live under ``<cache_dir>/truth/`` (``cache_dir``: the argument, else
``$LIEVERIFY_CACHE_DIR``, else ``~/.cache/lieverify``), one ``.npz`` per sample set. The file
name comes from what the values are *of* (sample-set hash, convention, dtype, reference
settings); the entry stores its full key, which adds what they were computed *by*
(``reference.__version__`` and ``REFERENCE_FORMAT``), and a sha256 of its payload. An entry that
cannot be read, fails its checksum or has the wrong shapes is *corrupt*; one whose key differs
is *stale*; both are recomputed and replaced, never used. Entries are written atomically
(``verify.atomic``).

Parallelism goes through ``concurrent.futures.Executor``: a process pool over the local cores
by default (chunks of points per task), or any Executor passed in, such as a ``dask.distributed``
``Client(...).get_executor()``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import multiprocessing
import os
import sys
import threading
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager, nullcontext
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import reference
from reference import ops
from reference.conventions import NOTE, Convention
from reference.precise.types import Status, Truth
from verify import atomic
from verify.sampling import inputs as sampling
from verify.sampling.sampleset import Case, SampleSet

REFERENCE_FORMAT = 3
"""Bump when the meaning or layout of cached reference values changes (2: certified means the
rounding is decided *and* hi + lo is within rel_bound, Ziv's strategy; 3: R(q) as P(q)/‖q‖²,
exact where the rotation is about a coordinate axis)."""

SERIAL_LIMIT = 32
"""Jobs of at most this many points run in this process: a pool costs more than it saves."""

CACHE_ENV = "LIEVERIFY_CACHE_DIR"

_ARRAYS = ("value_hi", "value_lo", "rounded", "radius", "prec", "status", "branch_cut")


@dataclass(frozen=True)
class Settings:
    """Arguments of ``reference.precise.evaluate`` that change the values it returns."""

    backend: str = "arb"
    rel_bound: float = 2.0**-80
    max_prec: int = 4096
    decimal_digits: int = 0

    def kwargs(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class TruthSet:
    """Reference values of every point of ``samples`` (arrays are (n, m), or (n,) per point)."""

    samples: SampleSet
    value_hi: np.ndarray
    value_lo: np.ndarray
    rounded: np.ndarray
    radius: np.ndarray
    status: np.ndarray
    prec: np.ndarray
    branch_cut: np.ndarray
    decimal: np.ndarray | None = None
    reference_version: str = reference.__version__
    settings: Settings = Settings()

    @property
    def case(self) -> Case:
        return self.samples.case

    def __len__(self) -> int:
        return self.samples.n

    @property
    def certified(self) -> np.ndarray:
        return self.status == Status.CERTIFIED

    def counts(self) -> dict[str, int]:
        """Points per status name (Herbie-style: unproven points are counted, not hidden)."""
        return {s.name.lower(): int(np.sum(self.status == s)) for s in Status}


# ---- the cache --------------------------------------------------------------------------------

def default_cache_dir() -> Path:
    env = os.environ.get(CACHE_ENV)
    return Path(env).expanduser() if env else Path.home() / ".cache" / "lieverify"


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _read_entry(path: Path, key: dict[str, object],
                stats: Counter[str]) -> dict[str, np.ndarray] | None:
    """The arrays of the cache entry at ``path`` when it is there, readable, made for ``key``
    and intact (its checksum); else None, counted in ``stats`` as ``miss``, ``corrupt`` or
    ``stale``. What the caller checks beyond that (shapes, dtypes) it counts itself."""
    if not path.exists():
        stats["miss"] += 1
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(bytes(z["meta"]).decode())
            arrays = {name: z[name] for name in z.files if name != "meta"}
    except Exception:  # truncated, not a zip, bad CRC, not JSON: unusable either way
        stats["corrupt"] += 1
        return None
    if meta.get("key") != key:
        stats["stale"] += 1
        return None
    if meta.get("checksum") != _checksum(arrays):
        stats["corrupt"] += 1
        return None
    return arrays


def _write_entry(path: Path, key: dict[str, object], arrays: dict[str, np.ndarray],
                 **meta: object) -> Path:
    """``arrays`` with their key and checksum (and ``meta``) as one ``.npz``, atomically."""
    head = {"key": key, "checksum": _checksum(arrays), **meta}
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(head).encode(), dtype=np.uint8), **arrays)
    return atomic.write_bytes(path, buf.getvalue())


class TruthCache:
    """The on-disk reference cache (see the module docstring). ``stats`` counts outcomes:
    ``hit``, ``miss``, ``corrupt``, ``stale``, ``stored``."""

    def __init__(self, cache_dir: str | os.PathLike | None = None):
        self.root = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
        self.directory = self.root / "truth"
        self.stats: Counter[str] = Counter()

    @staticmethod
    def key(samples: SampleSet, settings: Settings) -> dict[str, object]:
        c = samples.case
        return {
            "samples": samples.content_hash,
            "case": f"{c.group}.{c.op}",
            "convention": c.convention.key(),
            "dtype": c.dtype,
            "settings": settings.kwargs(),
            "reference_version": reference.__version__,
            "reference_format": REFERENCE_FORMAT,
        }

    def path(self, key: dict[str, object]) -> Path:
        slot = {k: v for k, v in key.items() if k not in ("reference_version", "reference_format")}
        digest = hashlib.sha256(json.dumps(slot, sort_keys=True).encode()).hexdigest()[:32]
        return self.directory / f"{key['case']}.{key['dtype']}.{digest}.npz"

    def load(self, samples: SampleSet, settings: Settings) -> TruthSet | None:
        key = self.key(samples, settings)
        arrays = _read_entry(self.path(key), key, self.stats)
        if arrays is None:
            return None
        if not self._shapes_ok(samples, arrays):
            self.stats["corrupt"] += 1
            return None
        self.stats["hit"] += 1
        decimal = arrays.get("decimal")
        return TruthSet(samples, **{a: arrays[a] for a in _ARRAYS}, decimal=decimal,
                        reference_version=str(key["reference_version"]), settings=settings)

    @staticmethod
    def _shapes_ok(samples: SampleSet, arrays: dict[str, np.ndarray]) -> bool:
        n, m = samples.n, samples.case.output_size()
        if any(a not in arrays for a in _ARRAYS):
            return False
        per_point = {"prec", "status", "branch_cut"}
        for a in _ARRAYS:
            want = (n,) if a in per_point else (n, m)
            if arrays[a].shape != want:
                return False
        return arrays["rounded"].dtype == np.dtype(samples.case.dtype)

    def store(self, truth: TruthSet) -> Path:
        key = self.key(truth.samples, truth.settings)
        arrays = {a: np.asarray(getattr(truth, a)) for a in _ARRAYS}
        if truth.decimal is not None:
            arrays["decimal"] = np.asarray(truth.decimal)
        path = _write_entry(self.path(key), key, arrays, n=truth.samples.n)
        self.stats["stored"] += 1
        return path


# ---- computing ---------------------------------------------------------------------------------

Compute = Callable[..., Truth]
"""``reference.precise.evaluate``'s signature: (group, op, inputs, convention, *, dtype, backend,
rel_bound, max_prec, decimal_digits) -> Truth."""

_LOCK = threading.Lock()  # the reference keeps its working precision in process-global state


def _reference_evaluate(*args, **kwargs) -> Truth:
    from reference.precise import evaluate

    return evaluate(*args, **kwargs)


def evaluate_chunk(compute: Compute | None, group: str, op: str, inputs: list[np.ndarray],
                   convention: Convention, dtype: str, settings: Settings) -> Truth:
    """One task: the reference at a chunk of points (module-level so that executors pickle it).
    Serialised within a process so that thread-based executors stay correct."""
    fn = compute or _reference_evaluate
    with _LOCK:
        return fn(group, op, inputs, convention, dtype=dtype, **settings.kwargs())


def _warm_up() -> None:
    import reference.precise  # noqa: F401  (import once per worker, not per task)


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def process_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool over the local cores, its workers started at once.

    On Linux the workers are forked, and forked here, before any progress-bar thread exists (a
    fork copies locks held by other threads); a fork also needs no importable ``__main__``,
    so scripts without an ``if __name__ == "__main__"`` guard work. Elsewhere: spawn.
    """
    method = "fork" if sys.platform.startswith("linux") else None
    ctx = multiprocessing.get_context(method)
    pool = ProcessPoolExecutor(max_workers=workers or default_workers(), mp_context=ctx,
                               initializer=_warm_up)
    pool.submit(_warm_up).result()  # with fork, the first submit starts every worker
    return pool


def _chunks(n: int, size: int) -> list[slice]:
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def _progress(enabled: bool | None, total: int, description: str):
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled or total == 0:
        return nullcontext(None)
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TimeElapsedColumn(), TimeRemainingColumn(),
                        console=Console(stderr=True), transient=False)

    @contextmanager
    def run():
        with progress:
            task = progress.add_task(description, total=total)
            yield lambda k: progress.advance(task, k)

    return run()


def _assemble_truth(samples: SampleSet, parts: list[Truth], settings: Settings) -> TruthSet:
    def cat(name):
        return np.concatenate([np.asarray(getattr(p, name)) for p in parts], axis=0)

    decimal = None
    if settings.decimal_digits > 0:
        rows = [row for p in parts for row in (getattr(p, "decimal", None) or [])]
        if len(rows) != samples.n:
            raise ValueError(f"{samples.case}: the reference returned no decimal strings")
        decimal = np.array(rows, dtype=str).reshape(samples.n, samples.case.output_size())
    return TruthSet(samples, cat("hi"), cat("lo"), cat("rounded"), cat("radius"),
                    cat("status").astype(np.int8), cat("prec").astype(np.int32),
                    cat("branch_cut").astype(bool), decimal, reference.__version__, settings)


def truth_sets(sample_sets: Sequence[SampleSet], *, settings: Settings | None = None,
               cache_dir: str | os.PathLike | None = None, cache: TruthCache | None = None,
               use_cache: bool = True, executor: Executor | None = None,
               workers: int | None = None, chunk_size: int | None = None,
               progress: bool | None = None, compute: Compute | None = None,
               description: str = "reference values") -> list[TruthSet]:
    """Truth sets of ``sample_sets`` (in order): from the cache where a valid entry exists, else
    computed in chunks on ``executor`` (default: a process pool over ``workers`` local cores;
    jobs of ≤ SERIAL_LIMIT points run here) and stored. ``compute`` replaces
    ``reference.precise.evaluate`` (it must be picklable for a process pool)."""
    with _Pool(executor, workers) as pool:
        return _truth_sets(sample_sets, settings or Settings(), cache_dir, cache, use_cache,
                           pool, chunk_size, progress, compute, description)


class SharedPool(Executor):
    """One process pool for the many reference calls of a run (its values, each case's κ, the
    refinement's new points), started on the first job too large for this process (a run that
    finds everything in the cache starts none). Without it each of those calls made, forked and
    warmed up a pool of its own: the quick gate of every operation forked 580 processes."""

    def __init__(self, workers: int | None = None):
        self._max_workers = workers or default_workers()
        self._pool: ProcessPoolExecutor | None = None

    @property
    def started(self) -> bool:
        return self._pool is not None

    def submit(self, fn, /, *args, **kwargs):
        if self._pool is None:
            self._pool = process_pool(self._max_workers)
        return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)
            self._pool = None


class _Pool:
    """The executor to use: the caller's, or a local process pool made only if needed."""

    def __init__(self, executor: Executor | None, workers: int | None):
        self.given, self.workers, self.made = executor, workers, None

    def get(self, total: int) -> Executor | None:
        if isinstance(self.given, SharedPool) and not self.given.started \
                and total <= SERIAL_LIMIT:
            return None  # not worth starting the shared pool for
        if self.given is not None:
            return self.given
        if total <= SERIAL_LIMIT:
            return None
        if self.made is None:
            self.made = process_pool(self.workers)
        return self.made

    def __enter__(self) -> _Pool:
        return self

    def __exit__(self, *exc) -> None:
        if self.made is not None:
            self.made.shutdown(cancel_futures=True)


def _truth_sets(sample_sets: Sequence[SampleSet], settings: Settings, cache_dir, cache,
                use_cache: bool, pool: _Pool, chunk_size, progress, compute, description
                ) -> list[TruthSet]:
    if cache is None and use_cache:
        cache = TruthCache(cache_dir)
    results: list[TruthSet | None] = [None] * len(sample_sets)
    todo: dict[str, list[int]] = {}
    for i, s in enumerate(sample_sets):
        hit = cache.load(s, settings) if cache is not None else None
        if hit is not None:
            results[i] = hit
        else:
            todo.setdefault(s.content_hash, []).append(i)
    jobs = [sample_sets[idx[0]] for idx in todo.values()]
    total = sum(s.n for s in jobs)
    if jobs and compute is None and not (isinstance(pool.given, SharedPool)
                                         and pool.given.started):
        _prepare(jobs)
    if jobs:
        computed = _compute(jobs, settings, pool.get(total), chunk_size, progress, compute,
                            total, description)
        for s, ts in zip(jobs, computed):
            if cache is not None:
                cache.store(ts)
            for i in todo[s.content_hash]:
                results[i] = ts if sample_sets[i] is s else TruthSet(
                    sample_sets[i], ts.value_hi, ts.value_lo, ts.rounded, ts.radius, ts.status,
                    ts.prec, ts.branch_cut, ts.decimal, ts.reference_version, settings)
    return results  # type: ignore[return-value]


def _prepare(jobs: Sequence[SampleSet]) -> None:
    """The reference's C kernels of these jobs' ops (``reference.precise.native``), made and
    prepared here before a pool forks from this process: each worker inherits them rather than
    translating the same programs again (0.2 s an op, as long as a 20 000-point SO(3) Exp
    takes) and making the same series."""
    from reference.precise import native

    for s in jobs:
        k = native.kernel(s.case.group, s.case.op, s.case.convention)
        if k is not None:
            k.prepare()


def _compute(jobs: list[SampleSet], settings: Settings, executor: Executor | None,
             chunk_size: int | None, progress: bool | None, compute: Compute | None,
             total: int, description: str) -> list[TruthSet]:
    if chunk_size is None and executor is None:
        chunk_size = max(s.n for s in jobs)  # in this process a chunk only costs calls
    if chunk_size is None:
        workers = getattr(executor, "_max_workers", None) or default_workers()
        chunk_size = int(min(4096, max(64, math.ceil(total / (8 * workers)))))
    tasks = [(j, sl) for j, s in enumerate(jobs) for sl in _chunks(s.n, chunk_size)]
    parts: dict[tuple[int, int], Truth] = {}
    futures = {} if executor is None else {  # submitted before any progress thread starts
        executor.submit(evaluate_chunk, compute, jobs[j].case.group, jobs[j].case.op,
                        [a[sl] for a in jobs[j].inputs], jobs[j].case.convention,
                        jobs[j].case.dtype, settings): (j, sl)
        for j, sl in tasks
    }
    with _progress(progress, total, description) as advance:
        if executor is None:
            for j, sl in tasks:
                parts[(j, sl.start)] = _run_chunk(compute, jobs[j], sl, settings)
                if advance:
                    advance(sl.stop - sl.start)
        for fut in as_completed(futures):
            j, sl = futures[fut]
            try:
                parts[(j, sl.start)] = fut.result()
            except ValueError as e:
                for other in futures:
                    other.cancel()
                raise ValueError(f"{jobs[j].case}, points {sl.start}–{sl.stop - 1}: {e}"
                                 ) from None
            if advance:
                advance(sl.stop - sl.start)
    return [
        _assemble_truth(s, [parts[(j, sl.start)] for sl in _chunks(s.n, chunk_size)], settings)
        for j, s in enumerate(jobs)
    ]


def _run_chunk(compute, s: SampleSet, sl: slice, settings: Settings) -> Truth:
    try:
        return evaluate_chunk(compute, s.case.group, s.case.op, [a[sl] for a in s.inputs],
                              s.case.convention, s.case.dtype, settings)
    except ValueError as e:
        raise ValueError(f"{s.case}, points {sl.start}–{sl.stop - 1}: {e}") from None


def truth_set(samples: SampleSet, **kwargs) -> TruthSet:
    """The truth set of one sample set (see ``truth_sets`` for the options)."""
    return truth_sets([samples], **kwargs)[0]


# ---- sample sets whose inputs need the reference, and the standard corpus ----------------------

def _finite_rows(values: Iterable[np.ndarray], n: int) -> np.ndarray:
    ok = np.ones(n, dtype=bool)
    for v in values:
        ok &= np.all(np.isfinite(v), axis=1)
    return ok


def _assemble(case: Case, n: int, seed: int, src: list[SampleSet], exp: list[TruthSet]
              ) -> SampleSet:
    # a point whose Exp the reference could not evaluate has no element input: drop it
    # (counted in the spec) rather than hand a NaN on
    rounded = [t.rounded for t in exp]
    s = sampling.assemble(case, n, seed, rounded, src)
    ok = _finite_rows(s.inputs, s.n)
    if ok.all():
        return s
    kept = s.take(np.flatnonzero(ok))
    return SampleSet(kept.case, kept.inputs, kept.regimes, kept.labels, kept.theta, kept.seed,
                     {**s.spec, "dropped": int((~ok).sum())})


def sample_sets(requests: Sequence[tuple[Case, int | None]], seed: int = 0, **kwargs
                ) -> list[SampleSet]:
    """Sample sets of ``(case, n)`` (n None: the default count), with element and quaternion
    inputs from the cached reference Exp (``kwargs`` as for ``truth_sets``)."""
    plans = []
    for case, n in requests:
        n = sampling.default_count(case.group, case.op) if n is None else n
        if n < 1:
            raise ValueError(f"{case}: sample size {n}; expected at least 1")
        plans.append((case, n, sampling.sources(case, n, seed)))
    flat = [s for _, _, src in plans for s in src]
    exp = truth_sets(flat, description="element inputs", **kwargs) if flat else []
    out, k = [], 0
    for case, n, src in plans:
        out.append(_assemble(case, n, seed, src, exp[k:k + len(src)]))
        k += len(src)
    return out


def standard_cases(dtype: str = "float64", convention: Convention = NOTE) -> list[Case]:
    """Every (group, op) of the catalogue, in catalogue order."""
    return [Case(g, o, dtype, convention) for (g, o) in ops.OPS]


def standard_corpus(dtype: str = "float64", executor: Executor | None = None,
                    cache_dir: str | os.PathLike | None = None, *, seed: int = 0,
                    convention: Convention = NOTE, progress: bool | None = None,
                    workers: int | None = None, cache: TruthCache | None = None,
                    settings: Settings | None = None) -> dict[tuple[str, str], TruthSet]:
    """Truth sets of every group and operation at its default count: the standard corpus.

    Two stages on one executor: the reference Exp that makes element inputs together with
    every tangent-input op, then every op with element or quaternion inputs.
    """
    cache = cache or TruthCache(cache_dir)
    cases = standard_cases(dtype, convention)
    count = {c: sampling.default_count(c.group, c.op) for c in cases}
    direct = [c for c in cases if not sampling.needs_reference(c)]
    sourced = [c for c in cases if sampling.needs_reference(c)]
    with _Pool(executor, workers) as pool:
        run = dict(cache_dir=None, cache=cache, use_cache=True, pool=pool, chunk_size=None,
                   progress=progress, compute=None, settings=settings or Settings())
        src = {c: sampling.sources(c, count[c], seed) for c in sourced}
        first_sets = [sampling.sample(c, count[c], seed) for c in direct]
        first_sets += [s for c in sourced for s in src[c]]
        first = _truth_sets(first_sets, description="reference: tangent inputs", **run)
        out = {(c.group, c.op): t for c, t in zip(direct, first)}
        exp = iter(first[len(direct):])
        second_sets = [_assemble(c, count[c], seed, src[c], [next(exp) for _ in src[c]])
                       for c in sourced]
        second = _truth_sets(second_sets, description="reference: element inputs", **run)
        out.update({(c.group, c.op): t for c, t in zip(sourced, second)})
    return {(c.group, c.op): out[(c.group, c.op)] for c in cases}


# ---- condition numbers: κ from the reference's derivative, cached, in parallel ----------------

CONDITION_FORMAT = 2
"""Bump when the meaning or layout of cached condition numbers changes (2: the worst over the
signs of every component's move, not the max over single components)."""


def _condition_chunk(group: str, op: str, inputs: list[np.ndarray],
                     convention: Convention) -> np.ndarray:
    """One task: κ at a chunk of points (module-level so that executors pickle it);
    serialised within a process like ``evaluate_chunk`` (Arb's precision is global)."""
    from reference.precise import condition_numbers as kappa

    with _LOCK:
        return kappa(group, op, inputs, convention)


class ConditionCache:
    """κ on disk, under ``<cache_dir>/condition/``: one ``.npz`` per (sample set, indices),
    its key adding what computed it (``reference.__version__``, ``CONDITION_FORMAT``, the
    step); checked and replaced like ``TruthCache`` entries. ``stats`` as there."""

    def __init__(self, cache_dir: str | os.PathLike | None = None):
        self.root = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
        self.directory = self.root / "condition"
        self.stats: Counter[str] = Counter()

    @staticmethod
    def key(samples: SampleSet, index: np.ndarray) -> dict[str, object]:
        from reference.precise.condition import STEP_BITS

        idx = np.ascontiguousarray(index, dtype="<i8")
        return {
            "samples": samples.content_hash,
            "case": f"{samples.case.group}.{samples.case.op}",
            "convention": samples.case.convention.key(),
            "index": hashlib.sha256(idx.tobytes()).hexdigest(),
            "count": int(idx.size),
            "step_bits": STEP_BITS,
            "reference_version": reference.__version__,
            "condition_format": CONDITION_FORMAT,
        }

    def path(self, key: dict[str, object]) -> Path:
        slot = {k: v for k, v in key.items()
                if k not in ("reference_version", "condition_format", "step_bits")}
        digest = hashlib.sha256(json.dumps(slot, sort_keys=True).encode()).hexdigest()[:32]
        return self.directory / f"{key['case']}.{digest}.npz"

    def load(self, samples: SampleSet, index: np.ndarray) -> np.ndarray | None:
        key = self.key(samples, index)
        arrays = _read_entry(self.path(key), key, self.stats)
        if arrays is None:
            return None
        kappa, idx = arrays.get("kappa"), arrays.get("index")
        if (kappa is None or idx is None
                or kappa.shape != (len(index),) or kappa.dtype != np.float64
                or not np.array_equal(idx, np.asarray(index, np.int64))):
            self.stats["corrupt"] += 1
            return None
        self.stats["hit"] += 1
        return kappa

    def store(self, samples: SampleSet, index: np.ndarray, kappa: np.ndarray) -> Path:
        key = self.key(samples, index)
        arrays = {"kappa": np.asarray(kappa, np.float64),
                  "index": np.asarray(index, np.int64)}
        path = _write_entry(self.path(key), key, arrays)
        self.stats["stored"] += 1
        return path


def condition_numbers(samples: SampleSet, index: np.ndarray | Sequence[int] | None = None, *,
                      cache_dir: str | os.PathLike | None = None,
                      cache: ConditionCache | None = None, use_cache: bool = True,
                      executor: Executor | None = None, workers: int | None = None,
                      chunk_size: int | None = None, progress: bool | None = None,
                      description: str = "condition numbers") -> np.ndarray:
    """κ at the points ``index`` of ``samples`` (default: all), as ``reference.precise.
    condition_numbers`` computes it (the derivative of the exact function at the float input,
    by the reference at high precision): from the cache where a valid entry exists, else in
    chunks on ``executor`` (default: a process pool over ``workers`` local cores; jobs of
    ≤ SERIAL_LIMIT evaluations run here) and stored."""
    idx = (np.arange(samples.n) if index is None
           else np.asarray(index, dtype=np.int64).reshape(-1))
    if idx.size == 0:
        return np.zeros(0)
    if cache is None and use_cache:
        cache = ConditionCache(cache_dir)
    hit = cache.load(samples, idx) if cache is not None else None
    if hit is not None:
        return hit.copy()
    case = samples.case
    inputs = [np.asarray(a[idx], np.float64) for a in samples.inputs]
    # each point costs 1 + 2·(nonzero components) evaluations of the op
    evaluations = int(idx.size + 2 * sum(np.count_nonzero(a) for a in inputs))
    with _Pool(executor, workers) as pool:
        ex = pool.get(evaluations)
        if chunk_size is None:
            if ex is None:
                chunk_size = idx.size
            else:
                w = getattr(ex, "_max_workers", None) or default_workers()
                chunk_size = int(min(16, max(1, math.ceil(idx.size / (4 * w)))))
        slices = _chunks(idx.size, chunk_size)
        parts: dict[int, np.ndarray] = {}
        futures = {} if ex is None else {
            ex.submit(_condition_chunk, case.group, case.op, [a[sl] for a in inputs],
                      case.convention): sl
            for sl in slices
        }
        with _progress(progress, idx.size, description) as advance:
            if ex is None:
                for sl in slices:
                    parts[sl.start] = _condition_chunk(case.group, case.op,
                                                       [a[sl] for a in inputs], case.convention)
                    if advance:
                        advance(sl.stop - sl.start)
            for fut in as_completed(futures):
                sl = futures[fut]
                try:
                    parts[sl.start] = fut.result()
                except ValueError as e:
                    for other in futures:
                        other.cancel()
                    raise ValueError(f"{case}, condition numbers at points {sl.start}–"
                                     f"{sl.stop - 1}: {e}") from None
                if advance:
                    advance(sl.stop - sl.start)
    kappa = np.concatenate([np.asarray(parts[sl.start], np.float64) for sl in slices])
    if cache is not None:
        cache.store(samples, idx, kappa)
    return kappa
