"""Throughput of the certified reference (points/s, reported as extra_info and by the median),
Arb beside the mpmath backend in one run: ``make bench`` or
``pytest tests/benchmarks/test_precise_bench.py --benchmark-only``.

Each case evaluates a fixed, seeded batch of N points (mostly moderate angles, a few tiny and
near π) and checks that every point certified, so a speed-up that breaks certification fails.

On a machine shared with other work, wall-clock rounds mostly measure the other work: time CPU
instead with ``--benchmark-timer time.process_time`` and compare runs made back to back.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from reference import ops
from reference.conventions import NOTE
from reference.precise import Status, evaluate

N = 400
N_MP = 60  # the mpmath backend is ~100× slower: fewer points, the same points/s measure
HAS_MP = importlib.util.find_spec("reference.precise.mp") is not None
CASES = sorted(ops.OPS)  # every operation: none may be slower than 5× its group's Exp


def tangents(group: str, n: int = N) -> np.ndarray:
    rng = np.random.default_rng(11)
    dof = ops.group(group).dof
    tau = rng.normal(size=(n, dof))
    rot = 1 if group in ("SO2", "SE2") else 3
    scale = np.where(rng.random(n) < 0.9, 1.0, 10.0 ** rng.uniform(-12, -3, n))
    tau[:, :rot] *= scale[:, None]
    tau[: n // 50, :rot] *= np.pi / np.linalg.norm(tau[: n // 50, :rot], axis=1, keepdims=True)
    return tau


def inputs(group: str, op: str) -> list[np.ndarray]:
    out = []
    sizes = ops.input_sizes(group, op, NOTE)
    rng = np.random.default_rng(5)
    for kind, size in zip(ops.op(group, op).inputs, sizes):
        if kind == "tangent":
            out.append(tangents(group))
        elif kind == "element":
            out.append(evaluate(group, "exp", [tangents(group)]).rounded)
        elif kind == "quaternion":
            out.append(evaluate("S3", "exp", [tangents("S3")]).rounded)
        elif kind == "scalar":  # an interpolation parameter
            out.append(rng.uniform(0, 1, size=(N, size)))
        elif kind == "angle":
            out.append(rng.uniform(-np.pi, np.pi, size=(N, size)))
        else:  # a point, an axis, Euler angles
            out.append(rng.normal(size=(N, size)))
    if op == "compose":
        out[1] = out[1][::-1].copy()
    return out


@pytest.mark.parametrize("backend", ["arb", "mpmath"])
@pytest.mark.parametrize(("group", "op"), CASES, ids=[f"{g}.{o}" for g, o in CASES])
def test_reference_throughput(benchmark, group, op, backend):
    if backend == "mpmath" and (not HAS_MP or op not in ("exp", "log", "jl")):
        pytest.skip("mpmath beside Arb for exp, log and jl only")
    args = inputs(group, op)
    n = N if backend == "arb" else N_MP
    args = [a[:n] for a in args]
    benchmark.group = f"{group}.{op}"
    truth = benchmark.pedantic(evaluate, args=(group, op, args, NOTE),
                               kwargs={"backend": backend}, rounds=3, iterations=1,
                               warmup_rounds=1)
    assert (truth.status == Status.CERTIFIED).all()
    median = benchmark.stats.stats.median
    benchmark.extra_info["points"] = n
    benchmark.extra_info["points_per_s"] = round(n / median)
