"""The verdict (``verify.verdict``) end to end: never green on nothing, never red on correct
code, the same cells as the report's findings, strict JSON, baselines to adopt the gate."""

import json

import pytest
from verdict_agreement import assert_gate_and_report_agree

from verify import jsonout, runner, verdict
from verify.cli import main
from verify.targets.specimens import BUILTIN_TARGETS

# an S³-only quaternion library, written as the README describes targets: its acos-based Log
# loses everything below θ ≈ 1e-8 (w rounds to 1)
S3_ONLY = '''
import numpy as np

from verify.targets import Target

target = Target("quatlib", "1.0", dtypes=("float64",))


@target.op("S3", "log")
def log(q):  # (n, 4) wxyz -> (n, 3)
    w, v = np.clip(q[:, 0], -1.0, 1.0), q[:, 1:]
    s = np.sqrt(np.sum(v * v, axis=1))
    sign = np.where(w < 0, -1.0, 1.0)
    theta = 2 * np.arccos(np.abs(w))
    k = np.where(s > 0, theta / np.where(s > 0, s, 1.0), 2.0)
    return (sign * k)[:, None] * v
'''

REGRESSED = S3_ONLY.replace("    return (sign * k)[:, None] * v",
                            "    k = np.where(s > 0, k, np.nan)  # a new NaN at q = 1\n"
                            "    return (sign * k)[:, None] * v")


@pytest.fixture
def s3_only(tmp_path):
    p = tmp_path / "quatlib_target.py"
    p.write_text(S3_ONLY)
    return f"{p}:target"


def _gate(*args, cache):
    return main(["gate", *args, "--cache-dir", str(cache)])


def test_typos_and_not_offered_names_exit_2_with_a_did_you_mean(cache, capsys, s3_only):
    assert _gate("careful", "--op", "expp", cache=cache) == 2
    err = capsys.readouterr().err
    assert "--op 'expp' is not known; did you mean 'exp'" in err
    assert _gate("careful", "--group", "SO4", cache=cache) == 2
    assert "did you mean 'SO3'" in capsys.readouterr().err
    assert _gate("careful", "--dtype", "float46", cache=cache) == 2
    assert "did you mean 'float64'" in capsys.readouterr().err
    assert _gate("careful", "--budget", "quik", cache=cache) == 2
    assert "did you mean 'quick'" in capsys.readouterr().err
    assert _gate("careful", "--metric", "normwis", cache=cache) == 2
    assert "did you mean 'normwise'" in capsys.readouterr().err
    # an explicitly requested group / op / dtype the target does not offer
    assert _gate(s3_only, "--group", "SO3", cache=cache) == 2
    assert "does not offer SO3 (it offers S3)" in capsys.readouterr().err
    assert _gate("careful", "--group", "S3", "--op", "V", cache=cache) == 2
    assert "does not offer V in S3" in capsys.readouterr().err
    assert _gate("careful", "--dtype", "float32", cache=cache) == 2
    assert "does not support float32" in capsys.readouterr().err


def test_nothing_measured_exits_2(cache, capsys, tmp_path):
    p = tmp_path / "empty_target.py"
    p.write_text("from verify.targets import Target\ntarget = Target('empty', '0')\n")
    assert _gate(f"{p}:target", cache=cache) == 2
    assert "nothing was measured" in capsys.readouterr().err
    assert main(["check", f"{p}:target", "--cache-dir", str(cache)]) == 2


def test_quick_measures_an_s3_only_target_and_skips_are_not_checks(cache, capsys, s3_only,
                                                                    tmp_path):
    out = tmp_path / "gate.json"
    assert _gate(s3_only, "--budget", "quick", "--json", str(out), cache=cache) == 1
    text = capsys.readouterr().out
    doc = jsonout.loads_strict(out.read_text())
    measured = [c for c in doc["results"]["cases"] if c["status"] == "measured"]
    assert [c["case"] for c in measured] == ["S3.log.float64"]
    assert doc["n_checks"] > 0 and doc["n_failed"] > 0
    assert all(c["kind"] != "skipped" for c in doc["failures"])
    assert doc["skipped"] and all(s["case"] != "S3.log.float64" for s in doc["skipped"])
    (line,) = [ln for ln in text.splitlines() if ln.startswith("FAIL S3.log.float64.tiny")]
    # the cell, metric, bound, max, p99, n and the argmax input in full hex
    assert "excess max" in line and "> bound 4 eps" in line and "p99" in line and "n=" in line
    assert "argmax input 0x" in line and "…" not in line
    flat = " ".join(text.split())
    assert "not counted as checks): SO2.exp.float64," in flat and "S3.exp.float64," in flat


def test_bound_pattern_matching_nothing_exits_2(cache, capsys, s3_only, tmp_path):
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('[bounds]\n"S3.log.float64.tiny" = 1e20\n"S3.log.float64.smal" = 1e20\n')
    assert _gate(s3_only, "--config", str(cfg), cache=cache) == 2
    err = capsys.readouterr().err
    assert "'S3.log.float64.smal' matches no case the target offers" in err
    assert "did you mean 'S3.log.float64.small'" in err


def test_known_defects_adopt_the_gate_and_a_regression_fails(cache, capsys, s3_only, tmp_path):
    base = tmp_path / "lieverify-baseline.json"
    assert _gate(s3_only, "--baseline", str(base), cache=cache) == 1
    assert _gate(s3_only, "--baseline", str(base), "--update-baseline", cache=cache) == 0
    data = json.loads(base.read_text())
    entry = data["entries"]["S3.log.float64.tiny"]
    assert entry["failing"]["excess"] > 0 and entry["counts"]["NaN"] == 0
    capsys.readouterr()
    assert _gate(s3_only, "--baseline", str(base), cache=cache) == 0
    out = capsys.readouterr().out
    assert "KNOWN S3.log.float64.tiny" in out and "gate: PASS" in out
    regressed = tmp_path / "quatlib_regressed.py"
    regressed.write_text(REGRESSED)
    assert _gate(f"{regressed}:target", "--baseline", str(base), cache=cache) == 1
    out = capsys.readouterr().out
    assert "FAIL S3.log.float64.zero: NaN at" in out and "new failure kind" in out
    # a broken baseline is bad input: exit 2 naming the field, nothing written
    base.write_text(base.read_text().replace('"NaN": 0', '"NaN": -3', 1))
    assert _gate(s3_only, "--baseline", str(base), cache=cache) == 2
    assert "counts.NaN" in capsys.readouterr().err


def test_json_outputs_are_strict_and_validate(cache, s3_only, tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    paths = {k: tmp_path / f"{k}.json" for k in ("gate", "verdict", "check")}
    assert _gate(s3_only, "--json", str(paths["gate"]), "--verdict-json",
                 str(paths["verdict"]), cache=cache) == 1
    assert main(["check", s3_only, "--json", str(paths["check"]), "--cache-dir",
                 str(cache)]) == 0
    for name, path in paths.items():
        text = path.read_text()
        doc = jsonout.loads_strict(text)  # no NaN / Infinity token
        schema = jsonout.schema(name)
        jsonschema.Draft202012Validator.check_schema(schema)
        jsonschema.Draft202012Validator(schema).validate(doc)
    # a regime with no finite error says so instead of a bare NaN
    doc = jsonout.loads_strict(paths["check"].read_text())
    stats = [st for c in doc["cases"] for r in c["regimes"] for st in r["stats"].values()]
    assert all((st["max"] is None) == (st["status"] != "ok") for st in stats)


SPECIMENS = ["careful", *sorted(n for n in BUILTIN_TARGETS if n.startswith("bad-"))]


@pytest.mark.parametrize("target", SPECIMENS + ["exemplary"])
def test_gate_and_report_findings_fail_the_same_cells(cache, target):
    """One definition of a defect: the default gate's failing cells are the report's findings'
    cells, on every built-in specimen (and exemplary: none)."""
    run_ = runner.run(target, budget="quick", dtypes=["float64"], cache_dir=cache,
                      progress=False)
    assert_gate_and_report_agree(run_, target, kind="specimen")
    result = verdict.decide(run_, verdict.Bounds())
    if target in ("careful", "exemplary"):
        assert result.passed, [c.message for c in result.failures]
    else:
        assert not result.passed


def test_nan_and_non_principal_lines_point_at_their_own_points(cache, capsys):
    """Each failure kind's line gives its own first input: the NaN line a NaN point, the
    non-principal line a non-principal point (not the regime's worst normwise point)."""
    from verify.metrics import Failure, Flag

    assert _gate("bad-no-zero-guard", "--group", "SO3", "--op", "exp", cache=cache) == 1
    out = capsys.readouterr().out
    (line,) = [ln for ln in out.splitlines() if ln.startswith("FAIL SO3.exp.float64.zero: NaN")]
    assert "first input 0x0.0p+0,0x0.0p+0,0x0.0p+0" in line
    run_ = runner.run("bad-quat-log-sign", groups=["S3"], ops=["log"], cache_dir=cache,
                      progress=False)
    (cr,) = [c for c in run_.cases if c.result.summaries]
    result = verdict.decide(run_, verdict.Bounds())
    npr = [c for c in result.failures if c.kind == "non-principal"]
    assert npr
    for c in npr:
        ev = cr.result.evidence[c.regime]["non-principal"]
        i = ev["index"]
        assert cr.errors.flags[i] & Flag.OTHER_BRANCH and cr.errors.failure[i] == Failure.OK
        assert f"{ev['count']} of" in c.message and "first input " + ",".join(
            ev["input"][0]) in c.message
