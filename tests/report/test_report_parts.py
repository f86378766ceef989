"""Pieces: target selection, rotation angles for the plots, the claims cache, speed entries."""

import math

import numpy as np
import pytest

from reference.conventions import NOTE
from verify.errors import UserError
from verify.report import claims, collect, timing


def test_default_targets_start_with_the_floor_and_the_context():
    names = collect.default_targets()
    assert names[:3] == ["exemplary", "note-group", "careful"]
    assert len(names) == len(set(names))
    assert not set(names) & set(collect.NOT_BY_DEFAULT)


def test_parse_targets_rejects_unknown_names():
    assert collect.parse_targets("careful, exemplary,careful") == ["careful", "exemplary"]
    with pytest.raises(UserError, match="'nope'"):
        collect.parse_targets("careful,nope")
    with pytest.raises(UserError, match="no target"):
        collect.parse_targets(" , ")


def test_element_angles_of_a_rotation_about_z():
    theta = np.array([0.0, 1e-9, 0.5, 3.0, math.pi])
    c, s = np.cos(theta), np.sin(theta)
    z, o = np.zeros_like(theta), np.ones_like(theta)
    m = np.stack([c, -s, z, s, c, z, z, z, o], axis=1)
    got = collect.element_angles("SO3", "element", NOTE, m)
    assert np.allclose(got, theta, rtol=1e-12, atol=1e-15)
    q = np.stack([np.cos(theta / 2), z, z, np.sin(theta / 2)], axis=1)
    assert np.allclose(collect.element_angles("S3", "element", NOTE, -q), theta, atol=1e-12)


CLAIMS = """
[symbols]
theta = "angle"
[[claim]]
id = "double-angle"
where = "test"
statement = "sin 2θ = 2 sin θ cos θ"
kind = "identity"
lhs = "sin(2*theta)"
rhs = "2*sin(theta)*cos(theta)"
"""


def test_claims_verdicts_are_cached_by_file_content(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CLAIMS)
    first = claims.verdicts(path, cache_dir=tmp_path / "cache")
    assert [c["verdict"] for c in first["claims"]] == ["holds"]
    (entry,) = (tmp_path / "cache" / "claims").iterdir()
    stored = entry.read_text()
    assert claims.verdicts(path, cache_dir=tmp_path / "cache") == first
    path.write_text(CLAIMS.replace('rhs = "2*', 'rhs = "3*'))
    changed = claims.verdicts(path, cache_dir=tmp_path / "cache")
    assert [c["verdict"] for c in changed["claims"]] == ["fails"]
    assert len(list((tmp_path / "cache" / "claims").iterdir())) == 2
    assert entry.read_text() == stored


def test_speed_entry_of_a_case(monkeypatch):
    from verify import runner
    from verify.worker.client import WorkerClient

    monkeypatch.setattr(timing, "BATCH_N", 64)
    monkeypatch.setattr(timing, "PROBE_N", 16)
    run_ = runner.run("careful", budget="quick", groups=["SO3"], ops=["exp"],
                      dtypes=["float64"], n=8, progress=False)
    (cr,) = [c for c in run_.cases if c.result.skipped is None]
    with WorkerClient.for_target("careful") as client:
        e = timing.measure_case(client, cr)
    assert e["batch_n"] == 64 and e["timer"] == "worker"
    assert e["latency_s"] > 0 and e["batch_s"] > 0 and e["copy_s"] > 0
    assert e["points_per_s"] == pytest.approx(64 / e["batch_s"])
    assert e["batch_spread"] >= 0


def test_speed_repeats_in_the_worker_where_it_offers_it(monkeypatch):
    """A worker that repeats the op itself gets one call per measurement (latency, probe,
    batch); one that does not gets a call per run, with the same entry."""
    from verify import runner
    from verify.worker.client import WorkerClient

    monkeypatch.setattr(timing, "BATCH_N", 64)
    monkeypatch.setattr(timing, "PROBE_N", 16)
    run_ = runner.run("careful", budget="quick", groups=["SO3"], ops=["exp"],
                      dtypes=["float64"], n=8, progress=False)
    (cr,) = [c for c in run_.cases if c.result.skipped is None]
    entries, calls = [], []
    for features in (None, frozenset()):
        with WorkerClient.for_target("careful") as client:
            if features is not None:
                client.features = features
            real = client.call

            def counted(*args, _real=real, **kwargs):
                calls.append(kwargs.get("repeat", 1))
                return _real(*args, **kwargs)

            client.call = counted
            entries.append(timing.measure_case(client, cr))
        calls.append(None)
    with_repeat, without = entries
    split = calls.index(None)
    assert calls[:split] == [timing.LATENCY_REPEATS, 1, timing.BATCH_REPEATS]
    assert calls[split + 1:-1] == [1] * (timing.LATENCY_REPEATS + 1 + timing.BATCH_REPEATS)
    for e in entries:
        assert e["timer"] == "worker" and e["batch_n"] == 64 and e["batch_spread"] >= 0
    assert set(with_repeat) == set(without)


def test_speed_ratios_to_the_exemplary_and_to_scipy_are_per_case():
    """vs_exemplary and vs_scipy: time per point over that target's for the same group, op
    and dtype; none where that target did not time the case."""
    def entry(target, op, dtype, batch_s, n=100):
        return {"target": target, "group": "SO3", "op": op, "dtype": dtype,
                "batch_s": batch_s, "batch_n": n}

    entries = [entry("exemplary", "exp", "float64", 1.0), entry("scipy", "exp", "float64", 2.0),
               entry("eigen", "exp", "float64", 3.0, n=50), entry("eigen", "exp", "float32", 1.0),
               entry("exemplary", "exp", "float32", 4.0), {"target": "eigen", "group": "SO3",
                                                           "op": "log", "dtype": "float64",
                                                           "error": "crashed"}]
    for key, name in (("vs_exemplary", "exemplary"), ("vs_scipy", "scipy")):
        timing._relative_to(entries, name, key)
    ex, sp, eig, eig32, ex32, failed = entries
    assert ex["vs_scipy"] == 0.5 and sp["vs_exemplary"] == 2.0 and ex["vs_exemplary"] == 1.0
    assert eig["vs_exemplary"] == 6.0 and eig["vs_scipy"] == 3.0  # 3 s / 50 points
    assert eig32["vs_exemplary"] == 0.25 and "vs_scipy" not in eig32  # scipy: float64 only
    assert "vs_exemplary" not in failed and "vs_scipy" not in failed
