"""The BCH disk cache and the ``lieverify bch`` command."""

from __future__ import annotations

import json

import pytest

from reference.symbolic import bch
from verify import cli


@pytest.fixture()
def root(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_cache_dir_follows_the_environment(root):
    assert bch.cache_dir() == root
    assert bch.cache_path(7).parent == root / "bch"


def test_cold_then_warm_gives_the_same_series(root):
    fresh = bch.bch(6, cache=False)
    cold = bch.bch(6)
    files = sorted(p.name for p in (root / "bch").iterdir())
    assert files == [bch.cache_path(n).name for n in range(1, 7)]  # no temporary files left
    assert bch.bch(6) == cold == fresh
    entry = json.loads(bch.cache_path(3).read_text())
    assert entry["version"] == bch.CACHE_VERSION and entry["degree"] == 3
    assert entry["terms"] == [["XXY", "1/12"], ["XYY", "1/12"]]


def test_warm_read_does_not_recompute(root, monkeypatch):
    bch.bch(5)

    def fail(degree):
        raise AssertionError("recomputed although the cache is valid")

    monkeypatch.setattr(bch, "compute", fail)
    assert len(bch.bch(5)) == 12


def _corrupt_variants(path):
    good = path.read_text()
    entry = json.loads(good)
    yield "not json at all {"
    yield good[: len(good) // 2]  # truncated write
    yield ""
    yield json.dumps([1, 2, 3])
    tampered = dict(entry, terms=[[w, "1/7"] for w, _ in entry["terms"]])
    yield json.dumps(tampered)  # coefficients changed, digest stale
    stale = dict(entry, version=bch.CACHE_VERSION - 1)
    yield json.dumps(stale)
    # a hand-made entry with a matching digest but words that are not the basis in order
    bogus_terms = [["XY", "1/2"]]
    bogus = dict(entry, terms=bogus_terms, sha256=bch._digest(entry["degree"], bogus_terms))
    yield json.dumps(bogus)
    swapped = list(reversed(entry["terms"]))
    yield json.dumps(dict(entry, terms=swapped, sha256=bch._digest(entry["degree"], swapped)))
    yield "\udcff".encode("utf-8", "surrogatepass").decode("latin-1")


def test_corrupt_entries_are_detected_and_recomputed(root):
    expected = bch.bch(6, cache=False)
    bch.bch(6)
    path = bch.cache_path(5)  # six terms, so reordering them is a real change
    good = path.read_text()
    for variant in _corrupt_variants(path):
        path.write_text(variant, encoding="latin-1")
        assert bch.bch(6) == expected
        assert path.read_text() == good


def test_unwritable_cache_still_answers(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(blocker))  # a file, not a directory
    assert bch.bch(4) == bch.bch(4, cache=False)


# --- the command ----------------------------------------------------------------------------


def test_cli_json(root, capsys):
    assert cli.main(["bch", "--degree", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"terms": [
        {"coefficient": "1", "bracket": "X"},
        {"coefficient": "1", "bracket": "Y"},
        {"coefficient": "1/2", "bracket": "[X,Y]"},
        {"coefficient": "1/12", "bracket": "[X,[X,Y]]"},
        {"coefficient": "1/12", "bracket": "[[X,Y],Y]"},
    ]}


def test_cli_json_degree_eight_matches_library(root, capsys):
    assert cli.main(["bch", "--degree", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == bch.to_json(bch.bch(8))
    assert all(set(t["bracket"]) <= set("XY[],") for t in out["terms"])


def test_cli_table(root, capsys):
    assert cli.main(["bch", "--degree", "4", "--no-cache"]) == 0
    out = capsys.readouterr().out
    assert "1/24  [X,[[X,Y],Y]]" in out
    assert not (root / "bch").exists()


@pytest.mark.parametrize("bad", ["0", "-3", "21", "1000000", "2.5", "eight", ""])
def test_cli_bad_degree_exits_2(root, capsys, bad):
    with pytest.raises(SystemExit) as exc:
        cli.main(["bch", "--degree", bad])
    assert exc.value.code == 2
    assert "--degree" in capsys.readouterr().err


def test_cli_missing_degree_exits_2(root, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["bch"])
    assert exc.value.code == 2
