"""The reference cache: hit, miss, corrupt and stale entries, atomic writes, the cache directory.

The cache mechanics are tested with ``counting_reference``, a stand-in compute function that
records its calls and returns arbitrary (not reference) values of the right shapes; the
end-to-end test at the bottom uses the real reference.
"""

import json
import os
import zipfile

import numpy as np
import pytest

import reference
from reference.precise import Status, Truth, evaluate
from verify import truth as tr
from verify.sampling import Case, sample

CALLS: list[int] = []


def counting_reference(group, op, inputs, convention, *, dtype, **settings):
    """Not a reference: row sums of the first input broadcast to the output size."""
    from reference import ops

    CALLS.append(len(inputs[0]))
    n, m = len(inputs[0]), ops.output_size(group, op, convention)
    hi = np.repeat(inputs[0].astype(np.float64).sum(axis=1, keepdims=True), m, axis=1)
    return Truth(hi=hi, lo=np.zeros((n, m)), rounded=hi.astype(dtype), radius=np.zeros((n, m)),
                 prec=np.full(n, 128, np.int32), status=np.zeros(n, np.int8),
                 branch_cut=np.zeros(n, bool))


@pytest.fixture
def samples():
    return sample(Case("SO3", "jl"), n=12, seed=0)


@pytest.fixture(autouse=True)
def _reset():
    CALLS.clear()


def _get(samples, cache):
    return tr.truth_set(samples, cache=cache, compute=counting_reference, progress=False)


def test_miss_then_hit(tmp_path, samples):
    cache = tr.TruthCache(tmp_path)
    a = _get(samples, cache)
    assert CALLS == [12] and cache.stats["miss"] == 1 and cache.stats["stored"] == 1
    b = _get(samples, tr.TruthCache(tmp_path))
    assert CALLS == [12]  # not recomputed
    for name in ("value_hi", "value_lo", "rounded", "radius", "status", "prec", "branch_cut"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert b.samples is samples


def test_a_different_sample_set_misses(tmp_path, samples):
    cache = tr.TruthCache(tmp_path)
    _get(samples, cache)
    _get(sample(Case("SO3", "jl"), n=12, seed=1), cache)
    assert CALLS == [12, 12] and cache.stats["miss"] == 2


def _entry(cache):
    (path,) = list(cache.directory.glob("*.npz"))
    return path


def _assert_recomputed(tmp_path, samples, outcome):
    cache = tr.TruthCache(tmp_path)
    t = _get(samples, cache)
    assert cache.stats[outcome] == 1 and cache.stats["hit"] == 0 and len(CALLS) == 2
    again = tr.TruthCache(tmp_path)
    _get(samples, again)  # the recomputed entry replaced the bad one
    assert again.stats["hit"] == 1 and len(CALLS) == 2
    return t


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_an_unreadable_entry_is_recomputed(tmp_path, samples, damage):
    _get(samples, tr.TruthCache(tmp_path))
    path = _entry(tr.TruthCache(tmp_path))
    data = path.read_bytes()
    path.write_bytes({"truncate": data[: len(data) // 2], "garbage": os.urandom(len(data)),
                      "empty": b""}[damage])
    _assert_recomputed(tmp_path, samples, "corrupt")


def _rewrite(path, change):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    change(arrays)
    np.savez(path, **arrays)


def test_a_payload_that_fails_its_checksum_is_recomputed(tmp_path, samples):
    _get(samples, tr.TruthCache(tmp_path))
    path = _entry(tr.TruthCache(tmp_path))

    def flip(arrays):
        arrays["value_hi"] = arrays["value_hi"].copy()
        arrays["value_hi"].view(np.uint64)[3, 2] ^= 1  # one bit of one value

    _rewrite(path, flip)
    t = _assert_recomputed(tmp_path, samples, "corrupt")
    assert np.array_equal(t.value_hi, counting_reference(
        "SO3", "jl", list(samples.inputs), samples.case.convention, dtype="float64").hi)


def test_a_zip_member_with_a_bad_crc_is_corrupt(tmp_path, samples):
    _get(samples, tr.TruthCache(tmp_path))
    path = _entry(tr.TruthCache(tmp_path))
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("value_hi.npy")
    data = bytearray(path.read_bytes())
    data[info.header_offset + 30 + len(info.filename) + 200] ^= 0xFF  # inside the data
    path.write_bytes(bytes(data))
    _assert_recomputed(tmp_path, samples, "corrupt")


def test_wrong_shapes_with_a_matching_checksum_are_corrupt(tmp_path, samples):
    _get(samples, tr.TruthCache(tmp_path))
    path = _entry(tr.TruthCache(tmp_path))

    def shrink(arrays):
        for k in tr._ARRAYS:
            arrays[k] = arrays[k][:-1]
        meta = json.loads(bytes(arrays["meta"]).decode())
        meta["checksum"] = tr._checksum({k: v for k, v in arrays.items() if k != "meta"})
        arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)

    _rewrite(path, shrink)
    _assert_recomputed(tmp_path, samples, "corrupt")


def test_an_entry_from_another_reference_version_is_stale(tmp_path, samples, monkeypatch):
    _get(samples, tr.TruthCache(tmp_path))
    monkeypatch.setattr(reference, "__version__", reference.__version__ + ".post1")
    _assert_recomputed(tmp_path, samples, "stale")


def test_an_entry_of_another_format_version_is_stale(tmp_path, samples, monkeypatch):
    _get(samples, tr.TruthCache(tmp_path))
    monkeypatch.setattr(tr, "REFERENCE_FORMAT", tr.REFERENCE_FORMAT + 1)
    _assert_recomputed(tmp_path, samples, "stale")


def test_an_entry_whose_stored_key_differs_is_stale(tmp_path, samples):
    _get(samples, tr.TruthCache(tmp_path))
    path = _entry(tr.TruthCache(tmp_path))

    def rekey(arrays):
        meta = json.loads(bytes(arrays["meta"]).decode())
        meta["key"]["samples"] = "0" * 64  # e.g. a file copied in under another name
        arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)

    _rewrite(path, rekey)
    _assert_recomputed(tmp_path, samples, "stale")


def test_settings_are_part_of_the_key(tmp_path, samples):
    cache = tr.TruthCache(tmp_path)
    _get(samples, cache)
    tr.truth_set(samples, cache=cache, compute=counting_reference, progress=False,
                 settings=tr.Settings(rel_bound=2.0**-100))
    assert len(CALLS) == 2 and len(list(cache.directory.glob("*.npz"))) == 2


def test_an_interrupted_store_keeps_the_old_entry(tmp_path, samples, monkeypatch):
    cache = tr.TruthCache(tmp_path)
    _get(samples, cache)
    path = _entry(cache)
    before = path.read_bytes()
    t = _get(samples, cache)
    other = tr.TruthSet(samples, t.value_hi + 1, t.value_lo, t.rounded, t.radius, t.status,
                        t.prec, t.branch_cut)

    def crash(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", crash)
    with pytest.raises(OSError, match="disk full"):
        cache.store(other)
    assert path.read_bytes() == before
    assert [p.name for p in cache.directory.iterdir()] == [path.name]  # no temporary left
    monkeypatch.undo()
    cache.store(other)
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    m = os.umask(0)
    os.umask(m)
    return m


def test_the_cache_directory_comes_from_the_argument_then_the_environment(
        tmp_path, monkeypatch, samples, user_default_cache_dir):
    monkeypatch.setattr(tr, "default_cache_dir", user_default_cache_dir)
    monkeypatch.setenv(tr.CACHE_ENV, str(tmp_path / "env"))
    assert tr.TruthCache().root == tmp_path / "env"
    _get(samples, None)  # cache=None, use_cache: the environment's directory
    assert len(list((tmp_path / "env" / "truth").glob("*.npz"))) == 1
    tr.truth_set(samples, cache_dir=tmp_path / "arg", compute=counting_reference,
                 progress=False)
    assert len(list((tmp_path / "arg" / "truth").glob("*.npz"))) == 1
    monkeypatch.delenv(tr.CACHE_ENV)
    assert tr.default_cache_dir() == tr.Path.home() / ".cache" / "lieverify"


def test_use_cache_false_neither_reads_nor_writes(samples, _private_cache):
    tr.truth_set(samples, use_cache=False, compute=counting_reference, progress=False)
    tr.truth_set(samples, use_cache=False, compute=counting_reference, progress=False)
    assert len(CALLS) == 2 and not _private_cache.exists()


def test_cached_values_are_the_reference_values(tmp_path):
    s = sample(Case("SE3", "jr"), n=20, seed=5)
    cold = tr.truth_set(s, cache_dir=tmp_path, progress=False)
    warm = tr.truth_set(s, cache_dir=tmp_path, progress=False)
    direct = evaluate("SE3", "jr", list(s.inputs))
    for t in (cold, warm):
        assert np.array_equal(t.value_hi, direct.hi) and np.array_equal(t.value_lo, direct.lo)
        assert np.array_equal(t.rounded, direct.rounded)
        assert np.array_equal(t.radius, direct.radius)
        assert np.array_equal(t.status, direct.status)
    assert (cold.status == Status.CERTIFIED).all()


def test_progress_bar_only_when_asked_or_on_a_terminal(samples, capsys):
    tr.truth_set(samples, use_cache=False, compute=counting_reference, progress=True,
                 description="reference: test job")
    assert "reference: test job" in capsys.readouterr().err
    tr.truth_set(samples, use_cache=False, compute=counting_reference)  # stderr is no TTY
    assert capsys.readouterr().err == ""
