"""End to end: built-in specimens through a worker, the reference, the metrics and the gate.

Every known-bad specimen must fail the gate in the regime where it breaks, and pass where it
does not; `careful` passes where its formulas are sound.
"""

import json

import pytest

from verify import bounds, gate, runner
from verify.cli import main


def _verdict(target, cache, *, group, op, budget="quick", **kw):
    run_ = runner.run(target, budget=budget, groups=[group], ops=[op], dtypes=["float64"],
                      cache_dir=cache, progress=False, **kw)
    v = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {c.regime for c in v.failures}
    passed = {c.regime for c in v.checks if c.passed and c.kind == "bound"}
    return failed, passed - failed, run_


@pytest.mark.parametrize("target, group, op, breaks, holds", [
    ("bad-log-acos", "SO3", "log", {"tiny", "small", "near_pi"}, {"zero"}),
    ("bad-log-sin-div", "SO3", "log", {"near_pi"}, {"zero", "tiny", "small"}),
    ("bad-no-zero-guard", "SO3", "exp", {"zero"}, {"small", "medium", "near_pi"}),
    ("bad-taylor-early", "SO3", "exp", {"small"}, {"zero", "tiny", "near_pi"}),
    ("bad-taylor-late", "SE3", "V", {"tiny", "small"}, {"near_pi", "beyond_pi"}),
    ("bad-dropped-term", "SE3", "V", {"small"}, {"zero", "tiny", "near_pi"}),
    ("bad-v-is-r", "SE3", "V", {"tiny", "small"}, {"zero", "near_pi"}),
    ("bad-quat-log-sign", "S3", "log", {"near_pi"}, {"zero", "tiny", "small"}),
    # the regimes of ⊖ and slerp are those of the angle between the two elements
    ("bad-slerp-unguarded", "S3", "slerp", {"zero", "near_2pi"},
     {"tiny", "small", "medium", "near_pi"}),
    ("bad-slerp-nlerp", "S3", "slerp", {"small", "medium"},
     {"zero", "tiny", "near_pi", "near_2pi"}),
    ("bad-slerp-acos", "S3", "slerp", {"tiny", "small", "near_2pi"},
     {"zero", "medium", "near_pi"}),
    ("bad-rminus-log-difference", "SO3", "rminus", {"tiny", "small", "medium", "near_pi"},
     {"zero", "subnormal"}),
    # acos and ÷ sin θ break at both ends, and the medium regime reaches π − 1e-2
    ("bad-axis-angle-acos", "SO3", "to_axis_angle",
     {"zero", "subnormal", "tiny", "small", "near_pi"}, set()),
    # the regimes of to_euler are those of β's distance to the lock
    ("bad-euler-asin", "SO3", "to_euler_zyx", {"near_lock", "at_lock"}, {"near_identity"}),
    ("bad-euler-lock-cutoff", "SO3", "to_euler_zyx", {"near_lock"},
     {"generic", "near_identity", "at_lock"}),
])
def test_known_bad_specimens_fail_in_the_regime_they_break(cache, target, group, op, breaks,
                                                           holds):
    failed, passed, _ = _verdict(target, cache, group=group, op=op)
    assert breaks <= failed, f"{target} should fail in {breaks - failed}"
    assert holds <= passed, f"{target} should pass in {holds - passed}"


def test_careful_passes_so3_exp_and_log_everywhere(cache):
    for op in ("exp", "log"):
        failed, passed, run_ = _verdict("careful", cache, group="SO3", op=op)
        assert not failed and {"zero", "tiny", "small", "medium", "near_pi"} <= passed


def test_reproducer_names_the_worst_input_exactly(cache):
    _, _, run_ = _verdict("bad-log-acos", cache, group="SO3", op="log")
    (cr,) = [c for c in run_.cases if c.result.summaries]
    rep = cr.result.reproducers["tiny"]
    # the hex input is the exact float the target saw
    i = rep["index"]
    assert [float.fromhex(h) for h in rep["input"][0]] == cr.samples.inputs[0][i].tolist()
    assert rep["errors_eps"]["normwise"] > 1e6


def test_crash_hang_and_exception_fail_their_case_and_the_run_goes_on(cache, tmp_path):
    src = tmp_path / "flaky.py"
    src.write_text(
        "import os, time\n"
        "import numpy as np\n"
        "from verify.targets import Target\n"
        "target = Target('flaky', '1')\n"
        "@target.op('SO3', 'exp')\n"
        "def exp(phi):\n    os.abort()\n"
        "@target.op('SO3', 'log')\n"
        "def log(R):\n    time.sleep(30)\n"
        "@target.op('SO3', 'jl')\n"
        "def jl(phi):\n    raise RuntimeError('boom')\n"
        "@target.op('SO3', 'jr')\n"
        "def jr(phi):\n    return np.zeros((len(phi), 4))\n"
        "@target.op('SO3', 'inverse')\n"
        "def inverse(R):\n    return R.reshape(-1, 3, 3).transpose(0, 2, 1).reshape(-1, 9)\n"
    )
    run_ = runner.run(f"{src}:target", groups=["SO3"], dtypes=["float64"], cache_dir=cache,
                      timeout=3, progress=False, n=40)
    by_op = {c.case.op: c.result for c in run_.cases if not c.result.skipped}
    assert "crash" in by_op["exp"].error
    assert "timeout" in by_op["log"].error
    assert "boom" in by_op["jl"].error
    assert "wrong_shape" in by_op["jr"].error
    assert by_op["inverse"].error is None and by_op["inverse"].summaries


def test_gate_cli_exit_codes_and_reports(cache, tmp_path, capsys):
    junit, verdict = tmp_path / "g.xml", tmp_path / "v.json"
    args = ["--group", "SO3", "--op", "log", "--dtype", "float64", "--cache-dir", str(cache)]
    assert main(["gate", "bad-log-acos", *args, "--junit", str(junit),
                 "--verdict-json", str(verdict)]) == 1
    out = capsys.readouterr().out
    assert "FAIL SO3.log.float64.tiny: excess max" in out
    assert "<failure" in junit.read_text()
    assert json.loads(verdict.read_text())["passed"] is False
    assert main(["gate", "careful", *args]) == 0
    assert main(["gate", "no-such-target", *args]) == 2
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('[bounds]\n"SO3.log.*.*" = "inf"\n')
    assert main(["gate", "bad-log-acos", *args, "--config", str(cfg)]) == 0


def test_baseline_update_then_regression(cache, tmp_path):
    base = tmp_path / "baseline.json"
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('default = "inf"\n')
    args = ["--group", "SO3", "--op", "log", "--dtype", "float64", "--cache-dir", str(cache),
            "--config", str(cfg), "--baseline", str(base)]
    assert main(["gate", "careful", *args, "--update-baseline"]) == 0
    assert main(["gate", "careful", *args]) == 0
    # a worse implementation of the same op regresses against that baseline
    assert main(["gate", "bad-log-sin-div", *args]) == 1


def test_condition_envelope_tells_forced_error_from_added_error(cache, tmp_path):
    """V⁻¹ is singular at θ = 2π: `careful` loses 1e15 eps there, and κ says all of it is
    forced; bounding the excess (error / κ, the default) passes it while the bad Taylor switch
    still fails; strict normwise bounds (``--metric normwise``) fail it."""
    args = ["--group", "SE3", "--op", "V_inv", "--dtype", "float64", "--cache-dir", str(cache)]
    # normwise: near_2pi is past any bound
    assert main(["gate", "careful", *args, "--metric", "normwise"]) == 1
    assert main(["gate", "careful", *args]) == 0
    assert main(["gate", "bad-taylor-late", *args]) == 1
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('metric = "excess"\ndefault = 4\n')
    # κ is computed where the error exceeds 2 eps, so bounding the excess needs no --condition
    assert main(["gate", "careful", *args, "--config", str(cfg)]) == 0
    assert main(["gate", "bad-taylor-late", *args, "--config", str(cfg)]) == 1
    _, _, run_ = _verdict("careful", cache, group="SE3", op="V_inv")
    (cr,) = [c for c in run_.cases if c.result.summaries]
    rep = cr.result.reproducers["near_2pi"]
    assert rep["errors_eps"]["normwise"] > 1e10 and rep["condition"] > 1e12
    assert rep["forced_by_conditioning"]


def test_exemplary_passes_the_quick_gate_everywhere(cache, tmp_path, monkeypatch):
    """Every operation of every group, float64 and float32, every regime, with no config: the
    exemplary implementation adds at most 4 eps beyond what conditioning forces."""
    monkeypatch.chdir(tmp_path)  # no lieverify.toml or pyproject.toml to find
    assert main(["gate", "exemplary", "--budget", "quick", "--cache-dir", str(cache)]) == 0
