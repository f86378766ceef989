"""The standard corpus: from cold (target ≤ 120 s on 2 cores) and from the cache (≤ 5 s).

The cold benchmark runs only under ``--benchmark-only`` (``make bench``): it computes every
reference value of the corpus. The warm one reads the cache the cold one filled (or fills it
first, untimed).
"""

from __future__ import annotations

import pytest

from reference import ops
from verify import truth as tr
from verify.sampling import regimes as rg


@pytest.fixture(scope="module")
def corpus_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("corpus-cache")


def _regimes(key) -> set[str]:
    """The regimes every corpus sample set of ``key`` covers: the Euler ops' own (a from_euler
    also draws angles outside the canonical ranges), else the principal angle regimes — but
    for the S³ ops of two elements drawn apart by an angle (⊖, interpolate, slerp) a subnormal
    angle between the two quaternions, which rounding to unit quaternions cannot give."""
    if key[1].startswith(("to_euler", "from_euler")):
        names = {r.name for r in rg.EULER_REGIMES}
        return names if key[1].startswith("from_euler") else names - {"outside_range"}
    if key[0] == "S3" and key[1] in ("rminus", "lminus", "interpolate", "slerp"):
        return set(rg.PRINCIPAL) - {"subnormal"}
    return set(rg.PRINCIPAL)


def _check(corpus, cache):
    assert set(corpus) == set(ops.OPS)
    for key, t in corpus.items():
        assert len(t) >= 300, key
        assert set(t.samples.regimes) >= _regimes(key), key
        assert t.counts()["uncertified"] <= len(t) // 100, (key, t.counts())
    return cache.stats


def test_standard_corpus_from_cold(benchmark, corpus_dir, request):
    if not request.config.getoption("benchmark_only", False):
        pytest.skip("from-cold corpus generation runs only under --benchmark-only")
    rounds = iter(range(100))

    def setup():
        cache = tr.TruthCache(corpus_dir / f"cold-{next(rounds)}")
        return (), {"cache": cache}

    def cold(cache):
        return _check(tr.standard_corpus(cache=cache, progress=False), cache)

    stats = benchmark.pedantic(cold, setup=setup, rounds=1, iterations=1)
    assert stats["hit"] == 0 and stats["stored"] > 0
    (corpus_dir / "cold-0").rename(corpus_dir / "warm")


def test_standard_corpus_from_cache(benchmark, corpus_dir):
    warm = corpus_dir / "warm"
    if not warm.exists():
        tr.standard_corpus(cache_dir=warm, progress=False)  # untimed: fill the cache

    def from_cache():
        cache = tr.TruthCache(warm)
        return _check(tr.standard_corpus(cache=cache, progress=False), cache)

    stats = benchmark.pedantic(from_cache, rounds=5, iterations=1)
    assert stats["miss"] == 0 and stats["stored"] == 0 and stats["hit"] > 0
