"""Bounds, baseline and speed gate logic (``verify.verdict``)."""

import json
import math
import random
import xml.etree.ElementTree as ET

import pytest

from verify import bounds as bounds_mod
from verify import gate, speed, verdict
from verify.errors import UserError
from verify.metrics import RegimeSummary, Stat


def _summary(regime, mx, failures=0, reasons=None):
    stats = {m: Stat(mx, mx * 0.9, mx * 0.5)
             for m in ("normwise", "componentwise", "geodesic", "excess")}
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
    # plain numbers bound the default metric, excess = error / max(κ, 1)
    assert b.bound("SO3", "exp", "float64", "small") == {"excess": 3}
    assert b.bound("SO3", "exp", "float32", "small") == {"excess": 8}
    assert b.bound("SO3", "log", "float64", "near_pi") == {"excess": 1e8}
    assert b.bound("SO3", "log", "float64", "small") == {"excess": 5}
    assert b.bound("SE3", "exp", "float64", "tiny") == {"normwise": 4, "geodesic": 2}
    p.write_text('default = 3\nmetric = "normwise"\n[bounds]\n"SO3.log.*.*" = 5\n')
    assert bounds_mod.load(p).bound("SO3", "log", "float64", "small") == {"normwise": 5}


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
    with pytest.raises(UserError, match="unknown key.*metrik.*did you mean 'metric'"):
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
    assert f.message.startswith("SO3.exp.float64.near_pi: excess max 12 eps")
    nan = gate.CaseResult("SO3", "log", "float64", (_summary("zero", 0.0, 3, {"nan": 3}),))
    (f,) = gate.judge([nan], b).failures
    assert "NaN at 3 of 100 points" in f.message and f.kind == "NaN" and f.count == 3
    crash = gate.CaseResult("SO3", "log", "float64", error="crash: worker died (signal 11)")
    (f,) = gate.judge([crash], b).failures
    assert "signal 11" in f.message and f.message.startswith("SO3.log.float64: case failed")
    skipped = gate.CaseResult("SO3", "jl", "float64", skipped="not offered")
    res = gate.judge([skipped, _case(small=1.0)], b)
    # a skipped case is listed, never counted as a check
    assert res.passed and [c.case for c in res.skipped] == ["SO3.jl.float64"]
    assert all(c.kind == "bound" for c in res.checks)
    with pytest.raises(UserError, match="nothing was measured"):
        verdict.require_measured([skipped])


def test_strict_metric_bounds_the_raw_error():
    """``metric = "normwise"`` keeps strict bounds: an error forced by conditioning fails."""
    summary = RegimeSummary("near_2pi", 30, 0, 0, 0, 0,
                            {"normwise": Stat(40.0, 30.0, 10.0), "excess": Stat(0.9, 0.8, 0.5)},
                            0, {})
    case = gate.CaseResult("SE3", "jr_inv", "float64", (summary,))
    assert gate.judge([case], bounds_mod.Bounds()).passed
    strict = bounds_mod.Bounds().with_metric("normwise")
    (f,) = gate.judge([case], strict).failures
    assert f.metric == "normwise" and "normwise max 40 eps > bound 4" in f.message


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
    assert len(suite.findall("testcase")) == len(res.checks) + len(res.skipped)
    assert suite.find("testcase/failure").get("message").startswith("SO3.exp.float64.near_pi")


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


def _failing(regime="small", mx=12.0, nan=0, past=3):
    """A cell past the bound at ``past`` points, with ``nan`` NaN points."""
    import numpy as np

    s = _summary(regime, mx, nan, {"nan": nan} if nan else {})
    values = np.array(sorted([mx] * past + [1.0] * (100 - past), reverse=True))
    ev = {regime: {"excess": {"max": mx, "index": 0, "input": [["0x1p-20"] * 3],
                              "normwise": mx, "condition": None, "values": values}}}
    if nan:
        ev[regime]["NaN"] = {"count": nan, "index": 1, "input": [["0x0p+0"] * 3]}
    return gate.CaseResult("SO3", "exp", "float64", (s,), evidence=ev)


def test_baseline_adopts_known_failures_and_fails_regressions(tmp_path):
    """A library with known defects adopts the gate: the baseline records its NaN and its points
    past the bound; the same run passes against it; a new kind, more points or growth fails."""
    b = bounds_mod.Bounds()
    today = [_failing(nan=1, past=3)]
    assert not gate.judge(today, b).passed
    path = tmp_path / "base.json"
    gate.save_baseline(path, gate.baseline_from(today, "t", bounds=b, dispatch=V3, version="1"))
    base = gate.load_baseline(path)
    entry = base["entries"]["SO3.exp.float64.small"]
    assert entry["counts"]["NaN"] == 1 and entry["failing"]["excess"] == 3
    assert entry["max"]["excess"] == 12.0

    def judge(cases):
        return gate.judge(cases, b, base, dispatch=V3, version="1")

    res = judge(today)
    assert res.passed and {c.kind for c in res.checks if c.known} == {"NaN", "bound"}
    assert all("known (baseline" in c.message for c in res.checks if c.known)
    more = judge([_failing(nan=2, past=3)])
    (f,) = more.failures
    assert f.kind == "NaN" and "more failing points than the baseline's 1" in f.message
    (f,) = judge([_failing(nan=1, past=5)]).failures
    assert f.kind == "bound" and "more failing points" in f.message
    (f,) = judge([_failing(mx=30.0, nan=1, past=3)]).failures
    assert f.kind == "baseline" and "worse than ×1.5" in f.message
    new_kind = _failing(nan=1, past=3)
    new_kind.summaries[0].failure_reasons["inf"] = 1
    (f,) = judge([new_kind]).failures
    assert f.kind == "inf" and "new failure kind" in f.message
    crash = gate.CaseResult("SO3", "log", "float64", error="timeout: no reply in 60 s")
    base2 = gate.baseline_from([crash], "t", bounds=b)
    assert gate.judge([crash], b, base2).passed
    other = gate.CaseResult("SO3", "log", "float64", error="crash: signal 11")
    assert not gate.judge([other], b, base2).passed


def test_bad_baseline_names_the_entry_and_field(tmp_path):
    path = tmp_path / "base.json"
    good = gate.baseline_from([_failing()], "t")
    bad = json.loads(json.dumps(good))
    bad["entries"]["SO3.exp.float64.small"]["counts"]["NaN"] = -1
    path.write_text(json.dumps(bad))
    with pytest.raises(UserError, match=r"'SO3.exp.float64.small'.*counts.NaN.*-1"):
        gate.load_baseline(path)
    bad["entries"]["SO3.exp.float64.small"]["maxx"] = {}
    path.write_text(json.dumps(bad))
    with pytest.raises(UserError, match="maxx: unknown field"):
        gate.load_baseline(path)
    path.write_text('{"schema": 2, "entries": {"a.b.c.d": {"max": {"excess": NaN}}}}')
    with pytest.raises(UserError, match="not valid JSON"):
        gate.load_baseline(path)


def test_config_typos_are_errors_with_a_did_you_mean(tmp_path):
    p = tmp_path / "lieverify.toml"
    p.write_text('[bounds]\n"SO3.exp.*.*" = { max = 8, metric = "normwise" }\n'
                 '"SE3.exp.*.*" = { normwise = 4, geodesic = 2 }\n')
    b = bounds_mod.load(p)
    assert b.bound("SO3", "exp", "float64", "small") == {"normwise": 8}
    assert b.bound("SE3", "exp", "float64", "small") == {"normwise": 4, "geodesic": 2}
    assert b.bound("SE3", "log", "float64", "small") == {"excess": 4}
    for text, match in [
        ('{ max = 8, metrc = "excess" }', "metrc.*did you mean 'metric'"),
        ('{ max = 8, metric = "exess" }', "'exess'.*did you mean 'excess'"),
        ('{ normwis = 8 }', "normwis: unknown field.*did you mean 'normwise'"),
        ('{ metric = "excess" }', "needs max"),
    ]:
        p.write_text(f'[bounds]\n"SO3.exp.*.*" = {text}\n')
        with pytest.raises(UserError, match=match):
            bounds_mod.load(p)
    for text, match in [('defualt = 3\n', "'defualt'.*did you mean 'default'")]:
        p.write_text(text)
        with pytest.raises(UserError, match=match):
            bounds_mod.load(p)
    p.write_text('[bounds]\n"SO3.exp.float64.near_pii" = 8\n')
    b = bounds_mod.load(p)
    cells = [("SO3", "exp", "float64", r) for r in ("small", "near_pi")]
    with pytest.raises(UserError, match="near_pii.*matches no case.*did you mean "
                                        "'SO3.exp.float64.near_pi'"):
        b.check_patterns(cells)
