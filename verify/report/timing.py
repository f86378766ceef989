"""Speed of the report's targets, measured through the worker, with two yardsticks.

Per target, group.op and dtype (the cases its accuracy run measured):

- single-call latency: one point per call, the median over ``LATENCY_REPEATS`` calls of the
  target's own compute time as the worker reports it (``CallResult.worker_seconds``; the
  round trip through the pipe where a worker reports none, said so in ``timer``);
- batched throughput: ``BATCH_N`` points per call where the target batches; where a probe
  (``PROBE_N`` points, fewer when one point already takes long) says a call would take longer
  than ``BATCH_SECONDS`` (a per-element library), as many as fit in it, with the count
  recorded; the median of ``BATCH_REPEATS`` calls;
- beside them, the exemplary implementation's figure for the same case (``vs_exemplary``,
  time per point relative to it), scipy's (``vs_scipy``, where the scipy target measured the
  case: the yardstick of a Python user) and a plain numpy copy of as many bytes as the batch's
  inputs and output (``vs_copy``: how many memory copies of the data the computation costs).

Inputs are the accuracy run's sample points, repeated up to the batch size. Timings depend on
the machine and its load: they are reported with the machine, never in the accuracy report.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from verify.report.progress import bar

BATCH_N = 100_000
PROBE_N = 1_000
BATCH_SECONDS = 0.05
BATCH_REPEATS = 3
LATENCY_REPEATS = 7
COPY_REPEATS = 5

METHOD = (f"latency: 1 point per call, median of {LATENCY_REPEATS} calls; throughput: "
          f"{BATCH_N} points per call (fewer, as many as fit in {BATCH_SECONDS:g} s, where a "
          f"probe says a call would take longer), median of {BATCH_REPEATS} runs (spread: "
          f"(slowest − fastest) / median); where the worker repeats the op itself (protocol "
          f"feature `repeat`) the runs of a case are one call on inputs sent once, else one call "
          f"each; times are the "
          f"target's compute time as its worker reports it; vs_copy: batch time / time of a "
          f"numpy copy of the batch's input and output bytes (median of {COPY_REPEATS}); "
          f"vs_exemplary: time per point / the exemplary implementation's; vs_scipy: time "
          f"per point / scipy's, where the scipy target measured the case")


def _tile(inputs, n: int):
    idx = np.arange(n) % inputs[0].shape[0]
    return [np.ascontiguousarray(a[idx]) for a in inputs]


def _times(client, case, inputs, k: int) -> tuple[list[float] | None, str, str | None]:
    """``k`` timings of the op on ``inputs``: in one call where the worker repeats it itself
    (``repeat``: the inputs sent once, no round trips between the runs), else ``k`` calls."""
    if k > 1 and client.offers("repeat"):
        res = client.call(case.group, case.op, inputs, case.dtype, repeat=k)
        if not res.ok:
            return None, "", f"{res.kind}: {(res.failure or '').splitlines()[0][:300]}"
        return [float(t) for t in res.times], "worker", None
    out, timer = [], ""
    for _ in range(k):
        t, timer, err = _time(client, case, inputs)
        if t is None:
            return None, "", err
        out.append(t)
    return out, timer, None


def _time(client, case, inputs) -> tuple[float | None, str, str | None]:
    res = client.call(case.group, case.op, inputs, case.dtype)
    if not res.ok:
        return None, "", f"{res.kind}: {(res.failure or '').splitlines()[0][:300]}"
    if res.worker_seconds is not None:
        return float(res.worker_seconds), "worker", None
    return float(res.seconds), "round trip", None


def copy_seconds(nbytes: int, repeats: int = COPY_REPEATS) -> float:
    """Median time of a numpy copy of ``nbytes`` bytes (a memory-bandwidth yardstick)."""
    src = np.ones(max(1, nbytes // 8), np.float64)
    dst = np.empty_like(src)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        np.copyto(dst, src)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _round2(x: float) -> int:
    return int(float(f"{x:.2g}"))


def measure_case(client, cr) -> dict:
    """The speed entry of one measured case."""
    case, s = cr.case, cr.samples
    out = {"group": case.group, "op": case.op, "dtype": case.dtype}
    lat, timer, err = _times(client, case, _tile(s.inputs, 1), LATENCY_REPEATS)
    if lat is None:
        return {**out, "error": err}
    t1 = max(statistics.median(lat), 1e-9)
    probe_n = PROBE_N if t1 * PROBE_N <= BATCH_SECONDS else max(1, int(BATCH_SECONDS / t1))
    t_probe, _, err = _time(client, case, _tile(s.inputs, probe_n))
    if t_probe is None:
        return {**out, "error": err}
    per_point = max(t_probe, 1e-9) / probe_n
    n = BATCH_N
    if per_point * BATCH_N > BATCH_SECONDS:  # a per-element library: fewer points
        n = min(BATCH_N, max(probe_n, _round2(BATCH_SECONDS / per_point)))
    times, _, err = _times(client, case, _tile(s.inputs, n), BATCH_REPEATS)
    if times is None:
        return {**out, "error": err}
    bt = statistics.median(times)
    itemsize = np.dtype(case.dtype).itemsize
    nbytes = n * (sum(case.input_sizes()) + case.output_size()) * itemsize
    cp = copy_seconds(nbytes)
    return {**out, "timer": timer, "latency_s": statistics.median(lat), "batch_n": n,
            "batch_s": bt, "batch_spread": (max(times) - min(times)) / bt if bt > 0 else None,
            "points_per_s": n / bt if bt > 0 else None, "copy_s": cp,
            "vs_copy": bt / cp if cp > 0 else None}


def measure_target(m, *, progress: bool | None = None) -> dict:
    """Speed entries of one measured target (``collect.Measured``): ``{"entries": […]}`` or
    ``{"error": …}`` when its worker cannot be started again."""
    from verify.worker.client import WorkerClient

    cases = [cr for cr in m.run.cases
             if cr.result.skipped is None and cr.result.error is None and cr.samples is not None]
    try:
        client = WorkerClient.for_target(m.spec.name, timeout=120.0)
    except Exception as exc:
        return {"target": m.spec.name, "error": f"{type(exc).__name__}: {exc}", "entries": []}
    entries = []
    try:
        with bar(len(cases), f"speed: {m.spec.name}", progress) as advance:
            for cr in cases:
                entries.append({"target": m.spec.name, **measure_case(client, cr)})
                advance()
    finally:
        client.close()
    return {"target": m.spec.name, "entries": entries}


def measure(measured_list, *, progress: bool | None = None, log=None) -> dict:
    """The ``speed`` part of the record: every measured target, the machine, the method."""
    from verify.report.record import machine

    load = _load()
    per_target = []
    for m in measured_list:
        if not m.measured:
            continue
        start = time.monotonic()
        per_target.append(measure_target(m, progress=progress))
        if log is not None:
            log(f"speed: {m.spec.name}: {len(per_target[-1]['entries'])} cases timed in "
                f"{time.monotonic() - start:.1f} s")
    entries = [e for t in per_target for e in t["entries"]]
    for key, name in (("vs_exemplary", "exemplary"), ("vs_scipy", "scipy")):
        _relative_to(entries, name, key)
    errors = {t["target"]: t["error"] for t in per_target if t.get("error")}
    return {"machine": machine(), "method": METHOD, "entries": entries,
            "errors": errors, "load_average": load}


def _relative_to(entries: list[dict], target: str, key: str) -> None:
    """``key`` of every timed entry: its time per point over ``target``'s for the same case."""
    base = {(e["group"], e["op"], e["dtype"]): e for e in entries
            if e["target"] == target and "batch_s" in e}
    for e in entries:
        f = base.get((e["group"], e["op"], e["dtype"]))
        if f is not None and "batch_s" in e:
            e[key] = (e["batch_s"] / e["batch_n"]) / (f["batch_s"] / f["batch_n"])


def _load():
    try:
        import os

        return list(os.getloadavg())
    except (OSError, AttributeError):
        return None
