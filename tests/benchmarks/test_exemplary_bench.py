"""Throughput of the exemplary implementation: SO(3) and SE(3) exp/log on 1e5 points, float64."""

from __future__ import annotations

import numpy as np
import pytest

from verify.exemplary import se3, so3

N = 100_000


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(0)
    phi = rng.normal(size=(N, 3)) * rng.uniform(0, 1, size=(N, 1))
    tau = np.concatenate([phi, rng.normal(size=(N, 3))], axis=1)
    return {"phi": phi, "tau": tau, "R": so3.exp(phi), "X": se3.exp(tau)}


@pytest.mark.parametrize("name,fn,key", [
    ("SO3.exp", so3.exp, "phi"), ("SO3.log", so3.log, "R"),
    ("SE3.exp", se3.exp, "tau"), ("SE3.log", se3.log, "X"),
])
def test_throughput(benchmark, data, name, fn, key):
    benchmark.group = "exemplary 1e5 float64"
    benchmark.extra_info["points"] = N
    out = benchmark(fn, data[key])
    assert out.shape[0] == N and np.isfinite(out).all()
