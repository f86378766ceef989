"""`lieverify claims`: exit codes 0/1/2, JSON shape, the report file."""

from __future__ import annotations

import json
import textwrap

from verify.cli import main

GOOD = """
[symbols]
v = "3-vector"

[[claim]]
id = "power-3"
where = "test"
statement = "[v×]³ = −|v|²[v×]"
kind = "identity"
lhs = "hat(v)**3"
rhs = "-norm(v)**2*hat(v)"
"""

BAD_CLAIM = """
[[claim]]
id = "wrong-sign"
where = "test"
statement = "[v×]³ = |v|²[v×]"
kind = "identity"
lhs = "hat(v)**3"
rhs = "norm(v)**2*hat(v)"
"""


def _write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def test_exit_0_and_json_shape(tmp_path, capsys):
    assert main(["claims", _write(tmp_path, GOOD), "--json", "--points", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"file", "summary", "claims"}
    (claim,) = out["claims"]
    assert claim["id"] == "power-3" and claim["verdict"] == "holds"
    assert {"details", "where", "statement", "kind", "form", "method"} <= set(claim)
    assert out["summary"]["holds"] == 1


def test_exit_1_when_a_claim_fails(tmp_path, capsys):
    path = _write(tmp_path, GOOD + BAD_CLAIM)
    assert main(["claims", path, "--json", "--points", "3"]) == 1
    out = json.loads(capsys.readouterr().out)
    verdicts = {c["id"]: c for c in out["claims"]}
    assert verdicts["wrong-sign"]["verdict"] == "fails"
    assert verdicts["wrong-sign"]["counterexample"]["discrepancy"] > 0


def test_exit_2_for_a_bad_file(tmp_path, capsys):
    path = _write(tmp_path, GOOD.replace('"hat(v)**3"', '"v.__class__"'))
    assert main(["claims", path]) == 2
    err = capsys.readouterr().err
    assert "power-3" in err and path in err and "attribute" in err


def test_report_is_written_and_exits_0_unless_strict(tmp_path, capsys):
    path = _write(tmp_path, GOOD + BAD_CLAIM)
    report = tmp_path / "out" / "report.md"
    assert main(["claims", path, "--report", str(report), "--points", "3"]) == 0
    text = report.read_text(encoding="utf-8")
    assert "## wrong-sign" in text and "fails" in text and "## power-3" in text
    assert not [p for p in report.parent.iterdir() if p.name != "report.md"]  # no temp left
    assert main(["claims", path, "--report", str(report), "--strict", "--points", "3"]) == 1


def test_default_file_is_the_seed(capsys):
    assert main(["claims", "--only", "s6-taylor-C", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["file"].endswith("seed.toml")
    assert out["claims"][0]["verdict"] == "fails"


def test_unknown_id_is_a_usage_error(capsys):
    assert main(["claims", "--only", "no-such-claim"]) == 2
    assert "no-such-claim" in capsys.readouterr().err
