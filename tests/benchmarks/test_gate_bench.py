"""The quick gate of a target offering every catalogue operation (exemplary), warm and cold.

``pytest tests/benchmarks/test_gate_bench.py --benchmark-only``: for the warm figure the first,
untimed run fills the reference cache (``$LIEVERIFY_CACHE_DIR`` or ``~/.cache/lieverify``:
sample sets, reference values, κ) where it is cold; the timed rounds are what CI pays on every
run once its cache is restored. The cold figure is a user's first CI run: every reference value
computed, from an empty cache folder, on the machine's cores. Aim: ≤ 60 s on a 2-core machine.
"""

from __future__ import annotations

import pytest

from reference import ops as catalogue
from verify import runner, verdict


@pytest.fixture(scope="module")
def warm():
    cache = None  # the user's cache: warm wherever lieverify has run
    run_ = runner.run("exemplary", budget="quick", cache_dir=cache, progress=False)
    offered = {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped is None}
    assert offered == set(catalogue.OPS), "exemplary should offer every catalogue operation"
    return run_


def test_quick_gate_exemplary_warm(benchmark, warm):
    def gate():
        run_ = runner.run("exemplary", budget="quick", progress=False)
        return verdict.decide(run_, verdict.Bounds())

    benchmark.group = "gate quick exemplary (warm cache)"
    result = benchmark.pedantic(gate, rounds=2, iterations=1)
    assert result.passed, [c.message for c in result.failures]
    benchmark.extra_info["checks"] = len(result.checks)


def test_quick_gate_exemplary_cold(benchmark, tmp_path, request):
    if not request.config.getoption("benchmark_only", False):
        pytest.skip("the from-cold gate runs only under --benchmark-only")
    rounds = iter(range(100))

    def setup():
        return (), {"cache": tmp_path / f"cold-{next(rounds)}"}

    def gate(cache):
        run_ = runner.run("exemplary", budget="quick", cache_dir=cache, progress=False)
        return verdict.decide(run_, verdict.Bounds())

    benchmark.group = "gate quick exemplary (empty cache)"
    result = benchmark.pedantic(gate, setup=setup, rounds=1, iterations=1)
    assert result.passed, [c.message for c in result.failures]
    benchmark.extra_info["checks"] = len(result.checks)
