"""The reference against a raw python-flint loop, side by side in one run.

``pytest tests/benchmarks/test_vectors_bench.py --benchmark-only``:

* SO(3) Exp at 20 000 points, group ``SO3.exp reference``: a plain one-core loop over
  python-flint balls computing the same Exp at 120 bits (no Taylor series near 0, no
  certification of the rounding, no decimals; the floor of doing it in Python); the reference's
  certified evaluation in this process on one core (``reference.precise.evaluate``: the C
  kernel where built, ``reference.precise.native``), and the Python path alone; and what
  ``lieverify vectors`` runs (``verify.vectors.sampled``: sampling, the process pool on every
  core, certification, no cache) with and without 32-digit decimals. Aims: the command
  within 3× of the raw loop, the core loop faster than it.
* Points per second per operation, 4 000 points each, group ``reference per op``: every op
  the kernel covers on both paths, and ops it does not cover (their Python path) beside them.
"""

from __future__ import annotations

import numpy as np
import pytest

from reference.conventions import Convention
from reference.precise import native

N = 20_000
PER_OP = 4_000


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


def _sample(group: str, op: str, n: int):
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    return sample(Case(group, op, "float64", Convention()), n, 0)


@pytest.fixture(scope="module")
def phi():
    return _sample("SO3", "exp", N).inputs[0]


def test_raw_flint_loop(benchmark, phi):
    benchmark.group = f"SO3.exp reference, {N} points"
    out = benchmark.pedantic(_raw_flint_exp, args=(phi,), rounds=5, iterations=1)
    assert len(out) == len(phi)


@pytest.mark.parametrize("path", ["kernel", "python"])
def test_reference_core(benchmark, phi, path):
    from reference.precise import evaluate

    if path == "kernel" and not native.available():
        pytest.skip("the reference's C kernel is not built (make native)")
    use = path == "kernel"
    evaluate("SO3", "exp", [phi[:64]], Convention(), native=use)  # programs compiled, untimed
    benchmark.group = f"SO3.exp reference, {N} points"
    benchmark.extra_info["path"] = path
    t = benchmark.pedantic(lambda: evaluate("SO3", "exp", [phi], Convention(), native=use),
                           rounds=5 if use else 2, iterations=1)
    assert (t.status == 0).all()


@pytest.mark.parametrize("digits", [32, 0])
def test_vectors_sampled(benchmark, digits):
    from verify import vectors
    from verify.sampling.sampleset import Case

    case = Case("SO3", "exp", "float64", Convention())
    benchmark.group = f"SO3.exp reference, {N} points"
    benchmark.extra_info["digits"] = digits
    t = benchmark.pedantic(lambda: vectors.sampled(case, N, 0, digits=digits, use_cache=False,
                                                   progress=False), rounds=3, iterations=1)
    assert t.samples.n == N and t.counts()["certified"] == N


_PER_OP = [(g, o, "kernel") for g, o in sorted(native.COVERED)] + \
    [(g, o, "python") for g, o in sorted(native.COVERED)] + \
    [("SO3", "log", "python"), ("SE3", "log", "python"), ("Sim3", "exp", "python")]


@pytest.mark.parametrize("group,op,path", _PER_OP)
def test_reference_per_op(benchmark, group, op, path):
    from reference.precise import evaluate

    if path == "kernel" and not native.available():
        pytest.skip("the reference's C kernel is not built (make native)")
    use = path == "kernel"
    inputs = _sample(group, op, PER_OP).inputs
    evaluate(group, op, [a[:32] for a in inputs], Convention(), native=use)  # compiled
    benchmark.group = f"reference per op, {PER_OP} points, one core"
    benchmark.extra_info.update(path=path, points=PER_OP)
    t = benchmark.pedantic(lambda: evaluate(group, op, inputs, Convention(), native=use),
                           rounds=3, iterations=1)
    assert (t.status == 0).mean() > 0.99
    if benchmark.stats is not None:  # None where benchmarks are disabled (under xdist)
        benchmark.extra_info["points_per_s"] = PER_OP / benchmark.stats.stats.median
