"""Reference vectors against a raw python-flint loop, side by side in one run.

``pytest tests/benchmarks/test_vectors_bench.py --benchmark-only``: certified SO(3) Exp at 20 000
points through ``verify.vectors.sampled`` (what ``lieverify vectors`` runs: sampling, the
process pool on every core, certification of the rounding, no cache), with and without the
32-digit decimals, beside a plain one-core loop over python-flint balls computing the same Exp
at 120 bits (no certification of the rounding, no decimals). Aim (issue: reference
throughput): the command within 3× of the raw loop.
"""

from __future__ import annotations

import numpy as np
import pytest

N = 20_000


def _raw_flint_exp(phi: np.ndarray) -> list[list[float]]:
    from flint import arb, ctx

    ctx.prec = 120
    out = []
    for x, y, z in phi.tolist():
        a, b, c = arb(x), arb(y), arb(z)
        th2 = a * a + b * b + c * c
        th = th2.sqrt()
        s, k = th.sin() / th, (1 - th.cos()) / th2
        r = [1 - k * (b * b + c * c), k * a * b - s * c, k * a * c + s * b,
             k * a * b + s * c, 1 - k * (a * a + c * c), k * b * c - s * a,
             k * a * c - s * b, k * b * c + s * a, 1 - k * (a * a + b * b)]
        out.append([float(v.mid()) for v in r])
    return out


@pytest.fixture(scope="module")
def phi():
    from reference.conventions import Convention
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    s = sample(Case("SO3", "exp", "float64", Convention()), N, 0)
    return s.inputs[0]


def test_raw_flint_loop(benchmark, phi):
    benchmark.group = f"SO3.exp reference, {N} points"
    out = benchmark.pedantic(_raw_flint_exp, args=(phi,), rounds=3, iterations=1)
    assert len(out) == len(phi)


@pytest.mark.parametrize("digits", [32, 0])
def test_vectors_sampled(benchmark, digits):
    from reference.conventions import Convention
    from verify import vectors
    from verify.sampling.sampleset import Case

    case = Case("SO3", "exp", "float64", Convention())
    benchmark.group = f"SO3.exp reference, {N} points"
    benchmark.extra_info["digits"] = digits
    t = benchmark.pedantic(lambda: vectors.sampled(case, N, 0, digits=digits, use_cache=False,
                                                   progress=False), rounds=3, iterations=1)
    assert t.samples.n == N and t.counts()["certified"] == N
