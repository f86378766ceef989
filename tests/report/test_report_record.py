"""The JSON record: schema, every target present, reproducible part, strict JSON."""

import json

import pytest
from report_targets import MISSING, TARGETS

from verify.errors import UserError
from verify.report import record


def _strict(text):
    def bad(name):
        raise AssertionError(f"non-JSON constant {name}")

    return json.loads(text, parse_constant=bad)


def test_schema_and_every_target(small_report):
    out, written = small_report
    data = _strict((out / "report.json").read_text())
    assert data["schema_version"] == record.SCHEMA_VERSION
    for key in ("generator", "settings", "libraries", "targets", "accuracy", "findings",
                "provenance"):
        assert key in data
    assert [t["name"] for t in data["targets"]] == TARGETS
    s = data["settings"]
    assert (s["budget"], s["seed"], s["restrictions"]["n"]) == ("quick", 0, 40)
    assert s["reference"]["backend"] == "arb"
    m = data["provenance"]["machine"]
    assert m["cores"] >= 1 and m["python"] and m["numpy"]
    assert data["provenance"]["commit"]
    assert data["libraries"]["numpy"] == m["numpy"]


def test_unresolvable_target_is_not_measured_with_its_reason(small_report):
    out, written = small_report
    data = _strict((out / "report.json").read_text())
    t = next(t for t in data["targets"] if t["name"] == MISSING)
    assert t["status"] == "not measured"
    assert "no_such_file.py" in t["reason"] and "not found" in t["reason"]
    md = (out / "report.md").read_text()
    assert "not measured" in md and "no_such_file.py" in md


def test_measured_target_records_version_convention_and_cells(small_report):
    _, written = small_report
    t = next(t for t in written.record["targets"] if t["name"] == "bad-log-acos")
    assert t["status"] == "measured" and t["convention"]["tangent_order"] == "phi_rho"
    assert "pid" not in t["environment"]
    cells = [e for e in written.record["accuracy"] if e["target"] == "bad-log-acos"
             and e["status"] == "measured"]
    assert [e["case"] for e in cells] == ["SO3.log.float64"]
    regimes = {r["regime"]: r for r in cells[0]["regimes"]}
    assert regimes["small"]["past_threshold"]
    assert regimes["small"]["normwise"]["max"] >= regimes["small"]["normwise"]["p99"]


def test_reproducible_part_drops_machine_and_speed():
    rec = {"schema_version": 1, "accuracy": [], "provenance": {"commit": "x"}, "speed": {}}
    assert record.reproducible(rec) == {"schema_version": 1, "accuracy": []}


def test_clean_writes_non_finite_numbers_as_null():
    assert record.clean({"a": float("nan"), "b": [float("inf"), -float("inf"), 1.5], 3: (1,)}) \
        == {"a": None, "b": [None, None, 1.5], "3": [1]}


def test_load_reads_legacy_non_finite_strings_and_tokens_as_null(tmp_path):
    p = tmp_path / "r.json"
    p.write_text('{"schema_version": 2, "defects": [], "accuracy": [{"regimes": '
                 '[{"geodesic_max": "nan", "normwise": {"max": NaN, "p99": Infinity, '
                 '"rms": 1.0}}]}], "findings": '
                 '[{"class": "inf", "max_eps": "inf", "reproducer": {"failure": "nan", '
                 '"got": ["nan", "-inf"], "error_eps": "-inf"}}]}')
    data = record.load(p)
    reg = data["accuracy"][0]["regimes"][0]
    assert reg == {"geodesic_max": None, "normwise": {"max": None, "p99": None, "rms": 1.0}}
    f = data["findings"][0]
    assert f == {"class": "inf", "max_eps": None,
                 "reproducer": {"failure": "nan", "got": ["nan", "-inf"], "error_eps": None}}


def test_load_checks_the_schema_version(tmp_path):
    p = tmp_path / "r.json"
    p.write_text(json.dumps({"schema_version": 99}))
    with pytest.raises(UserError, match="schema_version 99"):
        record.load(p)
    p.write_text("{not json")
    with pytest.raises(UserError, match="not valid JSON"):
        record.load(p)
