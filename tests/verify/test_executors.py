"""Corpus generation through the Executor interface: the local process pool and dask."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from reference.precise import evaluate
from verify import truth as tr
from verify.sampling import Case, sample


def _cases():
    return [sample(Case("SO3", "jl_inv"), n=60, seed=0), sample(Case("SE2", "exp"), n=45, seed=1)]


def _assert_equal_to_direct(sets, truths):
    for s, t in zip(sets, truths):
        d = evaluate(s.case.group, s.case.op, list(s.inputs))
        assert t.samples is s
        assert np.array_equal(t.value_hi, d.hi) and np.array_equal(t.value_lo, d.lo)
        assert np.array_equal(t.rounded, d.rounded) and np.array_equal(t.status, d.status)


def test_process_pool_in_chunks_matches_the_reference(pool):
    sets = _cases()
    truths = tr.truth_sets(sets, executor=pool, chunk_size=8, use_cache=False, progress=False)
    _assert_equal_to_direct(sets, truths)


def test_default_pool_is_made_and_shut_down_for_large_jobs(tmp_path):
    sets = _cases()
    truths = tr.truth_sets(sets, cache_dir=tmp_path, workers=2, progress=False)
    _assert_equal_to_direct(sets, truths)


def test_thread_pools_are_serialised_and_correct():
    sets = _cases()[:1]
    with ThreadPoolExecutor(2) as pool:
        truths = tr.truth_sets(sets, executor=pool, chunk_size=10, use_cache=False,
                               progress=False)
    _assert_equal_to_direct(sets, truths)


def test_a_failing_chunk_names_the_case_and_points(pool):
    s = sample(Case("SO3", "jl"), n=40, seed=0)
    with pytest.raises(ValueError, match=r"SO3\.jl.*points 8–15"):
        tr.truth_sets([s], executor=pool, chunk_size=8, use_cache=False, progress=False,
                      compute=reject_second_chunk)


def reject_second_chunk(group, op, inputs, convention, *, dtype, **settings):
    """A compute function that refuses one chunk, to test error reporting only."""
    if inputs[0][0, 0] == _SECOND_CHUNK_FIRST[0]:
        raise ValueError("rejected")
    return evaluate(group, op, inputs, convention, dtype=dtype, **settings)


_SECOND_CHUNK_FIRST = sample(Case("SO3", "jl"), n=40, seed=0).inputs[0][8]


def test_dask_local_cluster():
    distributed = pytest.importorskip("distributed", reason="dask[distributed] not installed")
    sets = _cases()
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        truths = tr.truth_sets(sets, executor=client.get_executor(), chunk_size=16,
                               use_cache=False, progress=False)
    _assert_equal_to_direct(sets, truths)


def test_a_run_starts_one_shared_pool_from_cold_and_none_from_the_cache(tmp_path, monkeypatch):
    """``runner.run`` without an executor: its reference values, κ and refinement share one
    process pool, started on the first job too large for this process; a rerun that finds
    everything in the cache starts none."""
    from verify import runner

    started = []
    real = tr.process_pool

    def counted(workers=None):
        started.append(workers)
        return real(workers)

    monkeypatch.setattr(tr, "process_pool", counted)
    cold = runner.run("careful", budget="quick", groups=["SO3", "SE3"], ops=["exp", "log"],
                      cache_dir=tmp_path, progress=False)
    assert len(started) == 1, started
    warm = runner.run("careful", budget="quick", groups=["SO3", "SE3"], ops=["exp", "log"],
                      cache_dir=tmp_path, progress=False)
    assert len(started) == 1, started
    for a, b in zip(cold.cases, warm.cases):
        if a.truth is not None:
            assert np.array_equal(a.truth.rounded, b.truth.rounded, equal_nan=True)
            assert np.array_equal(a.outputs, b.outputs, equal_nan=True)
    pool = tr.SharedPool(2)
    assert not pool.started
    assert pool.submit(sum, [1, 2]).result() == 3 and pool.started
    pool.shutdown()
    assert not pool.started
