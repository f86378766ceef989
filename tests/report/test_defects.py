"""Defects: grouping of the findings, the measured onset, scaling and diagnosis of the known-bad
specimens against the thresholds in their code, the record's schema, the bug reports."""

import copy
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from verify.errors import UserError
from verify.report import build, defects, issues, record

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "reports" / "report.json"
SCHEMA = ROOT / "verify" / "schemas" / "report.schema.json"

SPECIMENS = ["bad-log-acos", "bad-log-sin-div", "bad-taylor-early", "bad-taylor-late",
             "bad-dropped-term", "bad-v-is-r", "bad-quat-log-sign"]


@pytest.fixture(scope="module")
def committed():
    """The committed record with its defects (from the record alone for a schema-1 record)."""
    if not COMMITTED.is_file():
        pytest.skip("no committed report")
    rec = record.load(COMMITTED)
    if not rec.get("defects"):
        rec["defects"] = defects.defects(rec)
    return rec


@pytest.fixture(scope="module")
def specimens(tmp_path_factory):
    """A report of the known-bad specimens (their groups and ops), defects measured."""
    out = tmp_path_factory.mktemp("defects")
    written = build.make_report(
        SPECIMENS, out=out, budget="standard", seed=0, groups=["SO3", "SE3", "S3"],
        ops=["exp", "log", "V", "V_inv"], speed=False, draw=False, with_claims=False,
        timeout=30.0, progress=False, command="lieverify report (test)", log=lambda s: None)
    return out, written.record


def _ids_of(rec, target, case_prefix, regimes=None, op=None):
    return {f["defect"] for f in rec["findings"]
            if f["target"] == target and f["case"].startswith(case_prefix)
            and (regimes is None or f["regime"] in regimes) and (op is None or f["op"] in op)}


def _one(rec, target):
    ds = [d for d in rec["defects"] if d["target"] == target]
    return ds


def _every_finding_once(rec):
    seen = [i for d in rec["defects"] for i in d["findings"]]
    assert sorted(seen) == list(range(len(rec["findings"])))
    for d in rec["defects"]:
        for i in d["findings"]:
            assert rec["findings"][i]["defect"] == d["id"]
            assert rec["findings"][i]["target"] == d["target"]


# --- the committed record (no measurement) ------------------------------------------------------

def test_committed_every_finding_in_exactly_one_defect(committed):
    _every_finding_once(committed)


def test_committed_at_most_half_as_many_defects_as_findings(committed):
    assert len(committed["defects"]) * 2 <= len(committed["findings"])


def test_committed_gtsam_se3_jacobians_small_are_one_defect(committed):
    ids = _ids_of(committed, "gtsam", "SE3.", {"small"}, {"jl", "jr", "jl_inv", "jr_inv"})
    assert len(ids) == 1


def test_committed_jaxlie_se3_exp_float64_is_one_defect(committed):
    ids = _ids_of(committed, "jaxlie", "SE3.exp.float64")
    assert len(ids) == 1


def test_committed_ids_rank_within_target(committed):
    for target in {d["target"] for d in committed["defects"]}:
        ds = [d for d in committed["defects"] if d["target"] == target]
        assert [d["id"] for d in sorted(ds, key=lambda d: d["severity"]["rank"])] == \
            [f"{target}-{n}" for n in range(1, len(ds) + 1)]
        scores = [d["severity"]["score"] for d in sorted(ds, key=lambda d: d["severity"]["rank"])]
        assert scores == sorted(scores, reverse=True)


def test_committed_record_with_defects_validates(committed):
    jsonschema = pytest.importorskip("jsonschema")
    rec = json.loads(record.dumps(committed))
    rec["schema_version"] = record.SCHEMA_VERSION
    jsonschema.validate(rec, json.loads(SCHEMA.read_text()))


def test_regression_tests_for_python_cpp_and_rust(committed):
    langs = {}
    for d in committed["defects"]:
        lang, source = issues.regression_test(committed, d)
        if source:
            langs.setdefault(lang, source)
    assert {"python", "cpp", "rust"} <= set(langs)
    compile(langs["python"], "regression", "exec")
    assert "def test_" in langs["python"] and "TOLERANCE" in langs["python"]
    assert "assert(" in langs["cpp"] and "int main()" in langs["cpp"]
    assert "#[test]" in langs["rust"] and "fn main()" not in langs["rust"]


def test_issue_markdown_has_every_part(committed):
    d = next(d for d in committed["defects"] if d["snippet"])
    text = issues.markdown(committed, d)
    for part in ("## Versions", "## Reproducer", "expected (certified reference",
                 "observed", "Affected range", "## Suggested fix", "lieverify check",
                 "## Regression test"):
        assert part in text


# --- grouping rules -----------------------------------------------------------------------------

def _f(op, regime, cls="wrong answer", group="SE3", dtype="float64", theta=None):
    f = {"target": "t", "case": f"{group}.{op}.{dtype}", "group": group, "op": op,
         "dtype": dtype, "regime": regime, "class": cls, "points": 1, "of": 10}
    if theta is not None:
        f["reproducer"] = {"theta": float(theta).hex()}
    return f


def test_grouping_by_code_path_regime_and_class():
    fs = [_f("jl", "small"), _f("jr_inv", "medium", theta=0.02),      # one: Jacobians, neighbours
          _f("jl_inv", "near_pi", theta=3.1),                         # near π: another side
          _f("exp", "small"), _f("V", "small", dtype="float32"),      # Exp with V, both dtypes
          _f("jl", "tiny", cls="NaN"),                                # another class family
          _f("log", "tiny"), _f("log", "medium", theta=0.5)]          # not neighbours
    groups = defects.group_findings(fs)
    as_sets = sorted(sorted(g) for g in groups)
    # V bridges Exp and the Jacobians: exp, V, jl, jr_inv are one code path here
    assert [0, 1, 3, 4] in as_sets
    assert [2] in as_sets and [5] in as_sets and [6] in as_sets and [7] in as_sets


def test_onsets_coincide_merge_across_groups_of_a_family():
    fs = [_f("exp", "small", group="SO3"), _f("exp", "small", group="SE3"),
          _f("exp", "small", group="SE2")]
    groups = defects.group_findings(fs)
    assert len(groups) == 3
    on = defects.Onset(2.6e-3, "between", 0.5, "")
    merged = defects.merge_by_onset(fs, groups, [on, defects.Onset(2.7e-3, "between", 0.5, ""),
                                                 on])
    assert sorted(map(sorted, merged)) == [[0, 1], [2]]
    far = defects.Onset(1e-1, "between", 0.5, "")
    assert len(defects.merge_by_onset(fs, groups, [on, far, on])) == 3


def test_bad_input_is_a_clear_error():
    with pytest.raises(UserError, match="no list of findings"):
        defects.defects({"findings": None})
    with pytest.raises(UserError, match="finding 0 lacks"):
        defects.defects({"findings": [{"target": "t"}]})


def test_schema_1_records_gain_their_defects_on_load(tmp_path, committed):
    old = copy.deepcopy(committed)
    old["schema_version"] = 1
    old.pop("defects")
    for f in old["findings"]:
        f.pop("defect", None)
    p = tmp_path / "report.json"
    p.write_text(record.dumps(old))
    again = record.load(p)
    assert again["schema_version"] == record.SCHEMA_VERSION
    _every_finding_once(again)


# --- the specimens, measured --------------------------------------------------------------------

def _defect(rec, target, cls=None, near_pi=None):
    ds = [d for d in rec["defects"] if d["target"] == target
          and (cls is None or rec["findings"][d["findings"][0]]["class"] == cls)]
    if near_pi is not None:
        ds = [d for d in ds if (float.fromhex(d["reproducer"]["theta"]) > 1) == near_pi]
    assert ds, f"no defect of {target}"
    return ds[0]


def _ulps_from(x, want, n=8):
    return abs(x - want) <= n * math.ulp(want)


def test_specimens_report_valid_and_every_finding_once(specimens):
    out, rec = specimens
    _every_finding_once(rec)
    jsonschema = pytest.importorskip("jsonschema")
    data = json.loads((out / "report.json").read_text())
    jsonschema.validate(data, json.loads(SCHEMA.read_text()))
    for d in rec["defects"]:
        assert (out / d["issue_file"]).is_file()


def test_taylor_early_switch_at_half(specimens):
    d = _defect(specimens[1], "bad-taylor-early")
    assert d["diagnosis"] == "switch too early"
    assert d["onset"]["side"] == "between"
    assert _ulps_from(d["onset"]["theta_high"], 0.5)  # switched(t, 0.5, …) in known_bad
    assert 1e-3 < d["onset"]["theta"] < 5e-3  # "visible from θ ≈ 2e-3"
    assert 4 <= d["scaling"]["slope"] <= 6
    assert d["fix"]["exemplary_error_eps"] < defects.BOUND


def test_dropped_term_switch_at_a_tenth(specimens):
    d = _defect(specimens[1], "bad-dropped-term")
    assert d["diagnosis"] in ("switch too early", "truncated series")
    assert _ulps_from(d["onset"]["theta_high"], 0.1)  # switched(t, 0.1, …)
    assert 1e-4 < d["onset"]["theta"] < 1e-2  # "visible for 1e-3 ≲ θ"
    assert d["scaling"]["slope"] > 3


def test_v_taken_as_r_is_a_wrong_first_order_term_up_to_its_switch(specimens):
    d = _defect(specimens[1], "bad-v-is-r")
    assert d["diagnosis"] == "truncated series"
    assert "first order" in d["evidence"]
    assert d["onset"]["side"] == "between"
    assert _ulps_from(d["onset"]["theta_high"], 1e-3)  # switched(t, 1e-3, …) in known_bad
    # ½θ/ε passes the bound of 4 ε at θ ≈ 8 ε ≈ 1.8e-15 (the input's own rounding aside)
    assert 5e-16 < d["onset"]["theta"] < 5e-15
    assert 0.8 <= d["scaling"]["slope"] <= 1.2
    assert d["fix"]["exemplary_error_eps"] < defects.BOUND


def test_taylor_late_nan_above_its_switch(specimens):
    d = _defect(specimens[1], "bad-taylor-late", cls="NaN", near_pi=False)
    assert d["diagnosis"] == "switch too late"
    assert _ulps_from(d["onset"]["theta"], 1e-12)  # _late: series below θ = 1e-12
    wrong = _defect(specimens[1], "bad-taylor-late", cls="wrong answer", near_pi=False)
    assert wrong["diagnosis"] == "switch too late" and wrong["scaling"]["slope"] < -1


def test_log_acos_near_zero_and_near_pi(specimens):
    small = _defect(specimens[1], "bad-log-acos", near_pi=False)
    assert small["diagnosis"] == "acos/asin near ±1"
    assert small["onset"]["side"] == "below" and -2.5 < small["scaling"]["slope"] < -1.5
    pole = _defect(specimens[1], "bad-log-acos", near_pi=True)
    assert pole["diagnosis"] == "acos/asin near ±1" and pole["onset"]["side"] == "above"


def test_log_sin_div_near_pi(specimens):
    d = _defect(specimens[1], "bad-log-sin-div")
    assert d["diagnosis"] == "division by sin θ near π"
    assert d["onset"]["side"] == "above" and d["onset"]["theta"] > 2.5
    assert -1.5 < d["scaling"]["slope"] < -0.5  # ε/(π − θ)


def test_quat_log_sign_non_principal_until_its_series(specimens):
    d = _defect(specimens[1], "bad-quat-log-sign")
    assert d["diagnosis"] == "non-principal branch"
    # the series takes over where ‖v‖ = sin(θ/2) < 1e-4, that is θ > 2π − 2 asin(1e-4)
    assert d["onset"]["side"] == "between"
    assert math.isclose(d["onset"]["theta_high"], 2 * math.pi - 2 * math.asin(1e-4),
                        rel_tol=1e-9)


def test_issue_file_of_a_path_spec_target_stays_in_issues():
    rec = {"targets": [], "accuracy": [],
           "findings": [_f("exp", "small") | {"target": "tests/x/targets.py:picky"}]}
    (d,) = defects.defects(rec)
    assert d["id"] == "tests/x/targets.py:picky-1"
    assert d["issue_file"] == "issues/tests_x_targets.py_picky-1.md"


# --- along |λ| and ‖ρ‖: a real library's λ switch ------------------------------------------------

GTSAM_LAMBDA_SWITCH = math.sqrt(1e-9)
"""gtsam's Similarity3::GetV takes its closed λ forms, β = (e^−λ − 1 + λ)/λ² and
μ = (1 − λ + λ²/2 − e^−λ)/λ³, where λ² > 1e-9, and its λ series below."""


@pytest.fixture(scope="module")
def gtsam_sim3(committed):
    pytest.importorskip("gtsam")
    rec = copy.deepcopy(committed)
    # Exp and Log, whose λ switch (Similarity3::GetV) this is about; ⊕/⊖ inherit it
    rec["findings"] = [f for f in rec["findings"] if f["target"] == "gtsam"
                       and f["group"] == "Sim3" and f["op"] in ("exp", "log")]
    if not rec["findings"]:
        pytest.skip("the committed report has no gtsam Sim(3) findings")
    rec.pop("defects", None)
    return rec, defects.measured_defects(rec)


def test_gtsam_sim3_defects_bounded_by_lambda_are_read_from_lambda(gtsam_sim3):
    rec, ds = gtsam_sim3
    by_lambda = [d for d in ds if d["onset"]["side"] is None]
    assert by_lambda, [d["onset"]["text"] for d in ds]
    for d in by_lambda:
        (lam,) = [a for a in d["onset"]["along"] if a["axis"] == "|λ|"]
        # wrong from below the switch (where its series is short) up to where the
        # cancelling closed form's ε/λ² falls under the bound
        assert lam["side"] == "between"
        assert 1e-12 < lam["low"] < GTSAM_LAMBDA_SWITCH < lam["high"] < 1.0
        assert d["diagnosis"] == "switch too late", d["evidence"]
        assert d["scaling"]["kind"] == "grows as |λ| shrinks" and d["scaling"]["slope"] < -0.5
        assert "|λ|" in d["onset"]["text"] and "θ does not bound it" in d["evidence"]


def test_secondary_directions_move_only_their_own_component(committed):
    from reference.conventions import Convention

    f = next((f for f in committed["findings"] if f["group"] == "Sim3"
              and f["op"] == "exp" and f["reproducer"].get("input")), None)
    if f is None:
        pytest.skip("no Sim(3) Exp finding committed")
    tau = [float.fromhex(h) for h in f["reproducer"]["input"][0]]
    axes = {d.axis: d for d in defects.secondary_directions(f, Convention())}
    assert set(axes) == {"|λ|", "‖ρ‖"}
    (x,) = axes["|λ|"].inputs([0.25])
    assert x[0].tolist() == tau[:6] + [math.copysign(0.25, tau[6])]
    (y,) = axes["‖ρ‖"].inputs([2.0])
    assert y[0, :3].tolist() == tau[:3] and y[0, 6] == tau[6]
    assert math.isclose(float(np.linalg.norm(y[0, 3:6])), 2.0, rel_tol=1e-15)
    # V and V⁻¹ do not depend on ρ; SO(3) has neither axis
    assert [d.axis for d in defects.secondary_directions(f | {"op": "V"}, Convention())] \
        == ["|λ|"]


def test_the_onset_of_a_pair_op_is_measured_along_the_distance_between_the_elements(tmp_path):
    """bad-slerp-nlerp takes the normalised lerp where cos Ω > 0.9995, i.e. for rotation
    angles between q₀ and q₁ below 2·acos(0.9995) ≈ 0.0632; nlerp is O(Ω³) off the arc, so
    it is wrong from where Ω³ passes the rounding (≈ 1e-5) up to that cut-off: the onset is
    measured with q₁ moved along the geodesic from q₀ (``defects._offset_direction``)."""
    import math

    written = build.make_report(
        ["bad-slerp-nlerp"], out=tmp_path, budget="quick", seed=0, groups=["S3"],
        ops=["slerp"], speed=False, draw=False, with_claims=False, timeout=60.0,
        progress=False, command="lieverify report (test)", log=lambda s: None)
    rec = written.record
    _every_finding_once(rec)
    (d,) = [d for d in rec["defects"] if d["target"] == "bad-slerp-nlerp"]
    onset = d["onset"]
    cut = 2 * math.acos(0.9995)
    assert abs(onset["theta_high"] - cut) <= 1e-3 * cut, onset
    assert 1e-6 <= onset["theta"] <= 1e-3, onset


def test_euler_and_pair_op_specimens_get_the_diagnosis_of_their_mistake(tmp_path):
    """bad-euler-asin and bad-euler-lock-cutoff break near and at the lock; ⊖ as
    Log(Y) − Log(X) is wrong at every distance between the elements: their defects say so,
    with the exemplary's remedy, and every finding is in one defect."""
    written = build.make_report(
        ["bad-euler-asin", "bad-euler-lock-cutoff", "bad-rminus-log-difference"],
        out=tmp_path, budget="quick", seed=0, groups=["SO3"],
        ops=["to_euler_zyx", "rminus"], speed=False, draw=False, with_claims=False,
        timeout=60.0, progress=False, command="lieverify report (test)", log=lambda s: None)
    rec = written.record
    _every_finding_once(rec)
    by = defaultdict(list)
    for d in rec["defects"]:
        by[d["target"]].append(d)
    for name in ("bad-euler-asin", "bad-euler-lock-cutoff"):
        assert by[name] and all(d["diagnosis"] == "gimbal lock unhandled" for d in by[name])
        assert all(set(d["regimes"]) <= {"near_lock", "at_lock"} for d in by[name])
        assert all("hypot" in d["fix"]["text"] for d in by[name])
    assert {r for d in by["bad-euler-asin"] for r in d["regimes"]} == {"near_lock", "at_lock"}
    assert by["bad-rminus-log-difference"]
    assert all(d["diagnosis"] == "not through X⁻¹Y" for d in by["bad-rminus-log-difference"])
