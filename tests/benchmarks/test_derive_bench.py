"""Benchmarks: deriving everything cold (empty cache directory, in-process caches cleared) and
warm (the on-disk summary), and, where it exists, BCH to degree 8."""

from __future__ import annotations

import pytest

from reference.symbolic import derive

ORDER = 12


def _cold(tmp_path_factory):
    root = tmp_path_factory.mktemp("derive-cold")
    derive.clear_memory_caches()
    return root


def test_derive_all_cold(benchmark, tmp_path_factory, monkeypatch):
    def setup():
        monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(_cold(tmp_path_factory)))
        return (), {}

    result = benchmark.pedantic(lambda: derive.derive_all(ORDER, cache=True), setup=setup,
                                rounds=1, iterations=1)
    assert result["ok"] and not result["cached"]


def test_derive_all_warm(benchmark, tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path))
    derive.derive_all(ORDER, cache=True)
    result = benchmark(lambda: derive.derive_all(ORDER, cache=True))
    assert result["ok"] and result["cached"]


def test_bch_degree_8_cold(benchmark, tmp_path):
    bch = pytest.importorskip("reference.symbolic.bch")
    terms = benchmark.pedantic(lambda: bch.bch(8, cache=False), rounds=3, iterations=1)
    assert len(terms) > 0
