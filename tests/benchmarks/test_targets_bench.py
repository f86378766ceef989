"""Speed of every target, operation and dtype, beside what this machine's memory can do.

``make bench`` (or ``pytest tests/benchmarks/test_targets_bench.py --benchmark-only``) times,
for every target that resolves here (the exemplary implementation, the library adapters that are
installed, the driver programs that are built) and every operation and dtype it offers:

- ``latency``: one call on one point (median of many rounds);
- ``batch``: one call on a batch of 10⁵ points; a target that computes per element (a Python
  loop over a library's scalar API) gets the largest power of ten it does in about a second,
  and ``extra_info["points"]`` says how many;
- ``copy``: a plain numpy copy of the same input and output bytes, the memory-bandwidth floor,
  so each batch time reads as a ratio (``extra_info["copy_ratio"]`` is filled in by the batch
  benchmark from the copy measured just before it, in the same run).

Python targets of the main environment are called in this process (``Target.run``); targets in
another interpreter and driver programs are called through the worker protocol, so their
figures include the pipe transfer of the batch (``extra_info["mode"]`` says which; the worker's
own compute time is in ``extra_info["worker_seconds"]``). ``LIEVERIFY_BENCH_TARGETS=a,b``
restricts the targets. Inputs are valid points of the medium regime (reference values, tiled).
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np
import pytest

from reference import ops as catalogue
from verify.errors import UserError
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

N_BATCH = 100_000
N_DISTINCT = 512  # distinct reference points, tiled up to the batch size


def _target_names() -> list[str]:
    chosen = os.environ.get("LIEVERIFY_BENCH_TARGETS")
    if chosen:
        return [t.strip() for t in chosen.split(",") if t.strip()]
    from verify.drivers import drivers
    from verify.targets.libs import adapters

    libs = [a.name for a in adapters().values() if a.env in ("main", "own")]
    return ["exemplary", *libs, *drivers()]


class Refused(RuntimeError):
    """The library raised on these inputs (its own check, say Sophus' SOPHUS_ENSURE on a scale
    below epsilon): nothing to time there. The accuracy run reports it as a finding."""


class Runner:
    """Calls one target: in process when it lives in this interpreter, else via a worker."""

    def __init__(self, name: str):
        from verify.drivers import drivers
        from verify.targets import resolve_target
        from verify.targets.libs import LibraryNotInstalled
        from verify.worker.client import WorkerClient

        self.name, self.client, self.target = name, None, None
        try:
            if name in drivers():
                self.client = WorkerClient.for_target(name, timeout=300)
            else:
                target = resolve_target(name)
                if target.python:
                    self.client = WorkerClient.for_target(name, timeout=300)
                else:
                    self.target = target
        except (UserError, LibraryNotInstalled) as exc:
            self.reason = str(exc)
        else:
            self.reason = None
        if self.client is not None:
            self.info = self.client.info
        elif self.target is not None:
            self.info = self.target.info()
        else:
            self.info = None

    @property
    def mode(self) -> str:
        return "worker" if self.client is not None else "in-process"

    def __call__(self, group, op, inputs, dtype):
        if self.target is not None:
            return self.target.run(group, op, inputs, dtype), None
        res = self.client.call(group, op, inputs, dtype)
        if not res.ok:
            error = Refused if res.kind == "exception" else RuntimeError
            raise error(f"{self.name} {group}.{op} {dtype}: {res.kind}: {res.failure}")
        return res.output, res.worker_seconds

    def close(self):
        if self.client is not None:
            self.client.close()


_RUNNERS: dict[str, Runner] = {}
_INPUTS: dict[tuple, list[np.ndarray]] = {}
_COPY: dict[tuple, float] = {}


def probe(r: Runner, group: str, op: str, inputs: list[np.ndarray], dtype: str):
    """One call on ``inputs``; a library that refuses them is skipped, with its message."""
    try:
        return r(group, op, inputs, dtype)
    except Refused as e:
        pytest.skip(f"refuses the benchmark's inputs: {str(e).splitlines()[0][:200]}")


def runner(name: str) -> Runner:
    if name not in _RUNNERS:
        _RUNNERS[name] = Runner(name)
    r = _RUNNERS[name]
    if r.info is None:
        pytest.skip(f"{name}: {r.reason}")
    return r


@pytest.fixture(scope="module", autouse=True)
def _close_runners():
    yield
    for r in _RUNNERS.values():
        r.close()
    _RUNNERS.clear()


def distinct_inputs(group: str, op: str, dtype: str, convention) -> list[np.ndarray]:
    key = (group, op, dtype, convention)
    if key not in _INPUTS:
        s = sample(Case(group, op, dtype, convention), 4 * N_DISTINCT, seed=3)
        pick = np.flatnonzero(np.isin(s.regimes, ["medium", "input", "t_unit"]))
        if pick.size == 0:
            pick = np.arange(len(s))
        pick = np.resize(pick, N_DISTINCT)
        _INPUTS[key] = [np.ascontiguousarray(a[pick]) for a in s.inputs]
    return _INPUTS[key]


def tiled(arrays: list[np.ndarray], n: int) -> list[np.ndarray]:
    reps = -(-n // arrays[0].shape[0])
    return [np.ascontiguousarray(np.tile(a, (reps, 1))[:n]) for a in arrays]


CASES = [(g, o, d) for (g, o) in catalogue.OPS for d in ("float64", "float32")]


def _offered(r: Runner, group: str, op: str, dtype: str) -> None:
    if not r.info.offers(group, op, dtype):
        pytest.skip(f"{r.name} does not offer {group}.{op} in {dtype}")


@pytest.mark.parametrize("name", _target_names())
@pytest.mark.parametrize("group,op,dtype", CASES, ids=[f"{g}.{o}.{d}" for g, o, d in CASES])
def test_latency(benchmark, name, group, op, dtype):
    r = runner(name)
    _offered(r, group, op, dtype)
    one = [a[:1] for a in distinct_inputs(group, op, dtype, r.info.convention)]
    probe(r, group, op, one, dtype)
    benchmark.group = f"latency {group}.{op} {dtype}"
    benchmark.extra_info.update(target=name, version=r.info.version, mode=r.mode, points=1)
    out, _ = benchmark.pedantic(r, args=(group, op, one, dtype), rounds=200, iterations=1,
                                warmup_rounds=5)
    assert np.asarray(out).shape == (1, catalogue.output_size(group, op, r.info.convention))


def _batch_size(r: Runner, group, op, dtype, base) -> int:
    """10⁵, or the largest power of ten done in about a second by a per-element target."""
    start = time.perf_counter()
    probe(r, group, op, tiled(base, 1000), dtype)
    per_point = (time.perf_counter() - start) / 1000
    n = N_BATCH
    while n > 1000 and n * per_point > 1.0:
        n //= 10
    return n


@pytest.mark.parametrize("name", _target_names())
@pytest.mark.parametrize("group,op,dtype", CASES, ids=[f"{g}.{o}.{d}" for g, o, d in CASES])
def test_batch(benchmark, name, group, op, dtype):
    r = runner(name)
    _offered(r, group, op, dtype)
    base = distinct_inputs(group, op, dtype, r.info.convention)
    n = _batch_size(r, group, op, dtype, base)
    inputs = tiled(base, n)
    size = catalogue.output_size(group, op, r.info.convention)
    copy_seconds = copy_floor(inputs, n, size, dtype)
    worker_seconds: list[float] = []

    def call():
        out, ws = r(group, op, inputs, dtype)
        if ws is not None:
            worker_seconds.append(ws)
        return out

    benchmark.group = f"batch {group}.{op} {dtype}"
    out = benchmark.pedantic(call, rounds=5, iterations=1, warmup_rounds=1)
    median = benchmark.stats.stats.median
    benchmark.extra_info.update(
        target=name, version=r.info.version, mode=r.mode, points=n,
        points_per_second=n / median, copy_seconds=copy_seconds,
        copy_ratio=median / copy_seconds,
        worker_seconds=statistics.median(worker_seconds) if worker_seconds else None)
    assert np.asarray(out).shape == (n, size)


def copy_floor(inputs: list[np.ndarray], n: int, size: int, dtype: str) -> float:
    """Median time of a numpy copy of the batch's input and output bytes on this machine."""
    key = (tuple(a.shape for a in inputs), size, dtype)
    if key not in _COPY:
        src = np.concatenate([a.reshape(n, -1) for a in inputs]
                             + [np.zeros((n, size), dtype)], axis=1)
        dst = np.empty_like(src)
        times = []
        for _ in range(7):
            start = time.perf_counter()
            np.copyto(dst, src)
            times.append(time.perf_counter() - start)
        _COPY[key] = statistics.median(times)
    return _COPY[key]
