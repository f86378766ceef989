"""BCH to degree 8: cold (empty disk cache, empty in-process memo) and warm (disk cache)."""

from __future__ import annotations

import itertools

import pytest

from reference.symbolic import bch, freelie

DEGREE = 8


@pytest.fixture()
def cache_root(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path / "unused"))
    return tmp_path


def test_bch8_cold(benchmark, cache_root):
    counter = itertools.count()

    def setup():
        freelie.bracket_string.cache_clear()
        freelie._expand.cache_clear()
        return (DEGREE,), {"root": cache_root / f"cold-{next(counter)}"}

    terms = benchmark.pedantic(bch.bch, setup=setup, rounds=20, iterations=1)
    assert len(terms) == 52 and terms == bch.bch(DEGREE, cache=False)


def test_bch8_warm(benchmark, cache_root):
    root = cache_root / "warm"
    expected = bch.bch(DEGREE, root=root)
    terms = benchmark(bch.bch, DEGREE, root=root)
    assert terms == expected
