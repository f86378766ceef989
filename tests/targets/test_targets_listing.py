"""``lieverify targets``: every built-in target, with the library's version where it runs."""

from __future__ import annotations

import importlib.metadata
import json

import pytest

from verify.cli import main
from verify.drivers import drivers
from verify.targets import BUILTIN_TARGETS, listing
from verify.targets import libs as libs_mod
from verify.targets.libs import adapters


def test_every_built_in_target_is_listed_once():
    entries = listing.listing()
    names = [e["name"] for e in entries]
    assert len(names) == len(set(names))
    assert set(names) == {*BUILTIN_TARGETS, "exemplary", *adapters(), *drivers()}
    for e in entries:
        assert e["available"] == (e["version"] is not None) or e["kind"] == "driver"
        assert e["available"] or e["hint"]


def test_a_library_in_this_environment_has_its_installed_version():
    entries = {e["name"]: e for e in listing.listing()}
    for name, a in adapters().items():
        if a.env != "main":
            continue
        try:
            want = importlib.metadata.version(a.distribution)
        except importlib.metadata.PackageNotFoundError:
            want = None
        assert entries[name]["version"] == want, name
        assert entries[name]["available"] == (want is not None)


def test_a_library_in_its_own_venv_has_the_venvs_version(monkeypatch, tmp_path):
    site = tmp_path / "sophuspy" / "lib" / "python3.11" / "site-packages"
    info = site / "sophuspy-1.2.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: sophuspy\nVersion: 1.2.0\n")
    monkeypatch.setattr(libs_mod, "VENVS", tmp_path)
    entries = {e["name"]: e for e in listing.listing()}
    assert entries["sophuspy"]["version"] == "1.2.0" and entries["sophuspy"]["available"]
    assert entries["geomstats"]["version"] is None and not entries["geomstats"]["available"]
    assert "geomstats==2.8.0" in entries["geomstats"]["hint"]


def test_cli_text_and_strict_json(capsys):
    assert main(["targets"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("target ") and "careful" in text and "scipy" in text
    assert main(["targets", "--json"]) == 0
    data = json.loads(capsys.readouterr().out,
                      parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
    assert data["format"] == "lieverify-targets"
    assert {e["kind"] for e in data["targets"]} == {"specimen", "exemplary", "library", "driver"}
    assert main(["targets", "--available", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert all(e["available"] for e in data["targets"])
