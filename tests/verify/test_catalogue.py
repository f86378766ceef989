"""Every (group, op) of the catalogue samples and gets reference values, in both dtypes and in
non-default conventions, end to end through the real reference."""

import numpy as np
import pytest

from reference import ops
from reference.conventions import Convention
from verify import truth as tr
from verify.sampling import Case
from verify.sampling import regimes as rg

CONVENTIONS = [
    Convention(),
    Convention(tangent_order="rho_phi", quaternion_order="xyzw", rotation_form="quaternion",
               sim3_matrix="sR_t_1"),
]


@pytest.mark.parametrize("convention", CONVENTIONS, ids=["note", "other"])
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_every_operation_samples_and_is_certified(dtype, convention, tmp_path, pool):
    cases = [Case(g, o, dtype, convention) for (g, o) in ops.OPS]
    kw = dict(cache_dir=tmp_path, progress=False, executor=pool)
    sets = tr.sample_sets([(c, 9) for c in cases], seed=11, **kw)
    truths = tr.truth_sets(sets, **kw)
    for c, s, t in zip(cases, sets, truths):
        assert s.n == 9, c
        assert [x.shape[1] for x in s.inputs] == c.input_sizes(), c
        assert all(x.dtype == np.dtype(dtype) for x in s.inputs), c
        assert t.rounded.shape == (9, c.output_size()) and t.rounded.dtype == np.dtype(dtype)
        assert t.certified.all(), (c, t.counts())
        assert set(s.regimes) <= {r.name for r in rg.ANGLE_REGIMES + rg.EULER_REGIMES}, c


def test_standard_corpus_plumbing_at_a_small_count(tmp_path, monkeypatch, pool):
    from reference.precise import evaluate
    from verify.sampling import inputs

    monkeypatch.setattr(inputs, "default_count", lambda group, op: 9)
    cache = tr.TruthCache(tmp_path)
    corpus = tr.standard_corpus(executor=pool, cache=cache, progress=False)
    assert list(corpus) == list(ops.OPS)
    assert cache.stats["hit"] == 0 and cache.stats["stored"] > len(ops.OPS)
    for (g, o), t in corpus.items():
        assert len(t) == 9 and t.case == Case(g, o)
    for key in [("SO3", "log"), ("Sim3", "compose"), ("SE3", "V_inv")]:
        t = corpus[key]
        d = evaluate(*key, list(t.samples.inputs))
        assert np.array_equal(t.value_hi, d.hi) and np.array_equal(t.rounded, d.rounded)
    # log, adjoint and inverse of a group share their elements (one Exp, computed once)
    assert np.array_equal(corpus[("SE3", "log")].samples.inputs[0],
                          corpus[("SE3", "inverse")].samples.inputs[0])
    # per group element.0, compose's element.1 and the offset element of ⊖, interpolate and
    # slerp (one draw for all four); SO3's quaternions; to_euler's rotations, from_euler of
    # each sequence's own draw
    sources = 6 * 3 + 1 + 12
    assert cache.stats["stored"] == len(ops.OPS) + sources
    again = tr.TruthCache(tmp_path)
    tr.standard_corpus(executor=pool, cache=again, progress=False)
    assert again.stats["miss"] == 0 and again.stats["hit"] == cache.stats["miss"]
