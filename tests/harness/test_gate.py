"""Bounds, baseline and speed gate logic."""

import json
import math
import random
import xml.etree.ElementTree as ET

import pytest

from verify import bounds as bounds_mod
from verify import gate, speed
from verify.errors import UserError
from verify.metrics import RegimeSummary, Stat


def _summary(regime, mx, failures=0, reasons=None):
    stats = {m: Stat(mx, mx * 0.9, mx * 0.5) for m in ("normwise", "componentwise", "geodesic")}
    return RegimeSummary(regime, 100, failures, 0, 0, 0, stats, 0, reasons or {})


def _case(op="exp", dtype="float64", **regimes):
    return gate.CaseResult("SO3", op, dtype, tuple(_summary(r, v) for r, v in regimes.items()))


def test_most_specific_pattern_wins(tmp_path):
    p = tmp_path / "lieverify.toml"
    p.write_text(
        'default = 3\n[bounds]\n"*.*.float32.*" = 8\n"SO3.log.float64.near_pi" = 1e8\n'
        '"SO3.log.*.*" = 5\n"SE3.exp.*.*" = { normwise = 4, geodesic = 2 }\n'
    )
    b = bounds_mod.load(p)
    assert b.bound("SO3", "exp", "float64", "small") == {"normwise": 3}
    assert b.bound("SO3", "exp", "float32", "small") == {"normwise": 8}
    assert b.bound("SO3", "log", "float64", "near_pi") == {"normwise": 1e8}
    assert b.bound("SO3", "log", "float64", "small") == {"normwise": 5}
    assert b.bound("SE3", "exp", "float64", "tiny") == {"normwise": 4, "geodesic": 2}


def test_pyproject_table_and_errors_name_the_problem(tmp_path):
    p = tmp_path / "pyproject.toml"
    p.write_text('[project]\nname = "x"\n[tool.lieverify]\ndefault = 2\n')
    assert bounds_mod.load(p).default == 2
    p.write_text('[tool.lieverify]\ndefault = "two"\n')
    with pytest.raises(UserError, match="default.*'two'"):
        bounds_mod.load(p)
    p.write_text('[tool.lieverify.bounds]\n"SO3.exp" = 2\n')
    with pytest.raises(UserError, match="'SO3.exp'.*4 fields"):
        bounds_mod.load(p)
    p.write_text('[tool.lieverify]\nmetrik = "x"\n')
    with pytest.raises(UserError, match="unknown key.*metrik"):
        bounds_mod.load(p)
    p.write_text('[tool.lieverify\n')
    with pytest.raises(UserError, match="not valid TOML"):
        bounds_mod.load(p)


def test_gate_fails_on_bound_failures_and_case_errors():
    b = bounds_mod.Bounds(default=4)
    ok = gate.judge([_case(small=1.0, tiny=3.9)], b)
    assert ok.passed
    bad = gate.judge([_case(small=1.0, near_pi=12.0)], b)
    assert not bad.passed
    (f,) = bad.failures
    assert f.regime == "near_pi" and "12" in f.message and "> bound 4" in f.message
    nan = gate.CaseResult("SO3", "log", "float64", (_summary("zero", 0.0, 3, {"nan": 3}),))
    (f,) = gate.judge([nan], b).failures
    assert "3 of 100 points failed (3 nan)" in f.message
    crash = gate.CaseResult("SO3", "log", "float64", error="worker died (signal 11)")
    (f,) = gate.judge([crash], b).failures
    assert "signal 11" in f.message
    skipped = gate.CaseResult("SO3", "jl", "float64", skipped="not offered")
    assert gate.judge([skipped], b).passed


V3 = {"host": "x86-64-v3", "level": "x86-64-v3", "libm": "glibc 2.36 AVX2 FMA",
      "numpy": "2.4.6", "numpy_dispatch": ["X86_V3"]}
V4 = {"host": "x86-64-v4", "level": "x86-64-v4", "libm": "glibc 2.36 AVX2 FMA AVX512F",
      "numpy": "2.4.6", "numpy_dispatch": ["X86_V3", "X86_V4"]}


def test_baseline_regression_needs_ratio_and_slack(tmp_path):
    b = bounds_mod.Bounds(default=100, baseline_tolerance=1.5, baseline_slack=0.5)
    base = gate.baseline_from([_case(small=1.0, medium=10.0)], "t", dispatch=V3, version="1")
    path = tmp_path / "base.json"
    gate.save_baseline(path, base)
    loaded = gate.load_baseline(path)
    assert loaded["dispatch"] == V3 and loaded["version"] == "1"

    def judge(case, baseline):
        return gate.judge([case], b, baseline, dispatch=V3, version="1")

    assert judge(_case(small=1.4, medium=14.0), loaded).passed
    # 1.0 -> 1.45: ratio 1.45 < 1.5 passes; 1.0 -> 1.6: ratio 1.6 but only +0.6 > 0.5 fails
    assert not judge(_case(small=1.6, medium=10.0), loaded).passed
    # small absolute changes never fail, whatever the ratio
    tiny = gate.baseline_from([_case(small=0.01)], "t", dispatch=V3, version="1")
    assert judge(_case(small=0.4), tiny).passed
    path.write_text("{not json")
    with pytest.raises(UserError, match="not valid JSON"):
        gate.load_baseline(path)
    path.write_text(json.dumps({"schema": 99, "entries": {}}))
    with pytest.raises(UserError, match="schema 99"):
        gate.load_baseline(path)


def test_baseline_from_another_runner_allows_dispatch_but_not_regressions():
    """A baseline written on an AVX-512 runner, checked on an AVX2 one: last-bit moves pass,
    a real regression still fails, and the message names both dispatches."""
    b = bounds_mod.Bounds(default=1e9)
    base = gate.baseline_from([_case(small=1.0, medium=1000.0)], "t", dispatch=V4, version="1")
    moved = _case(small=2.2, medium=2300.0)  # what another dispatch does (×2.3, +1.2 eps)
    assert not gate.judge([moved], b, base, dispatch=V4, version="1").passed  # same runner
    assert gate.judge([moved], b, base, dispatch=V3, version="1").passed
    assert gate.judge([moved], b, base, dispatch=V4, version="2").passed  # another version
    regressed = gate.judge([_case(small=1.0, medium=9000.0)], b, base, dispatch=V3,
                           version="1")
    (f,) = regressed.failures
    assert "worse than ×4" in f.message and "x86-64-v4" in f.message and "x86-64-v3" in f.message
    # an old baseline without a signature is never taken as the same dispatch
    old = {k: v for k, v in base.items() if k not in ("dispatch", "version")}
    assert gate.judge([moved], b, old, dispatch=V4, version="1").passed


def test_junit_xml_is_well_formed_and_counts():
    res = gate.judge([_case(small=1.0, near_pi=12.0),
                      gate.CaseResult("SO3", "jl", "float64", skipped="not offered")],
                     bounds_mod.Bounds(default=4))
    root = ET.fromstring(gate.junit_xml(res))
    suite = root.find("testsuite")
    assert suite.get("failures") == "1" and suite.get("skipped") == "1"
    assert len(suite.findall("testcase")) == len(res.checks)
    assert suite.find("testcase/failure").get("message").startswith("SO3.exp.float64 [near_pi]")


def _bench(name, data):
    data = sorted(data)
    n = len(data)
    mean = sum(data) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in data) / (n - 1))
    return {"fullname": name, "stats": {"median": data[n // 2], "mean": mean, "stddev": sd,
                                         "rounds": n, "data": data}}


def test_speed_gate_needs_a_significant_slowdown():
    r = random.Random(3)
    base = [r.gauss(1.0, 0.05) for _ in range(40)]
    slow = [r.gauss(1.5, 0.05) for _ in range(40)]
    same = [r.gauss(1.0, 0.05) for _ in range(40)]
    noisy = [1.0, 3.0, 1.0, 3.0]  # 2x median but 4 wild rounds: not significant
    b = {"benchmarks": [_bench("a", base), _bench("b", base), _bench("c", [1.0, 1.1, 0.9, 1.0])]}
    c = {"benchmarks": [_bench("a", slow), _bench("b", same), _bench("c", noisy)]}
    checks = {k.name: k for k in speed.compare(c, b, max_ratio=1.25, alpha=0.01)}
    assert not checks["a"].passed and checks["a"].ratio > 1.4
    assert checks["b"].passed
    assert checks["c"].passed and checks["c"].p_value > 0.01
    # without raw data the Welch test decides the same way
    for d in (b, c):
        for bench in d["benchmarks"]:
            del bench["stats"]["data"]
    checks = {k.name: k for k in speed.compare(c, b)}
    assert not checks["a"].passed and checks["b"].passed
    with pytest.raises(UserError, match="not a pytest-benchmark"):
        speed.compare({"x": 1}, b)
