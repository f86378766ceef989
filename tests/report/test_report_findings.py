"""Findings: known defects at known inputs are found and classified."""

import math

import numpy as np
from report_targets import PICKY, finding

from verify.report.findings import THRESHOLD_EPS


def test_nan_at_zero_of_the_unguarded_closed_form(small_report):
    _, written = small_report
    f = finding(written.record, "bad-no-zero-guard", "SO3.exp.float64", "zero", "NaN")
    assert f is not None, [x["case"] + x["regime"] for x in written.record["findings"]]
    r = f["reproducer"]
    assert [float.fromhex(h) for h in r["input"][0]] == [0.0, 0.0, 0.0]
    assert any(math.isnan(float.fromhex(h)) for h in r["got"])
    # the reference of Exp(0) is the identity
    assert [float.fromhex(h) for h in r["expected"]] == list(np.eye(3).ravel())


def test_acos_log_is_a_wrong_answer_for_small_angles(small_report):
    _, written = small_report
    f = finding(written.record, "bad-log-acos", "SO3.log.float64", "small", "wrong answer")
    assert f is not None
    r = f["reproducer"]
    assert r["error_eps"] > 1e3  # acos at 1 − θ²/2 loses about ε/θ² relative
    assert r["excess_eps"] > THRESHOLD_EPS
    assert math.isclose(r["relative_error"], r["error_eps"] * 2.0**-52)
    assert f["points"] >= 1 and f["of"] >= f["points"]
    # the reported output really is that far from the reported reference
    got = np.array([float.fromhex(h) for h in r["got"]])
    ref = np.array([float.fromhex(h) for h in r["expected"]])
    assert np.linalg.norm(got - ref) / np.linalg.norm(ref) > 1e3 * 2.0**-52


def test_the_floor_has_no_findings(small_report):
    _, written = small_report
    assert not [f for f in written.record["findings"] if f["target"] == "exemplary"]


def test_crash_is_isolated_to_the_input_that_causes_it(small_report):
    _, written = small_report
    f = finding(written.record, PICKY, "SO3.exp.float64", "*", "crash")
    assert f is not None
    assert "SIGABRT" in f["message"]
    r = f["reproducer"]
    assert [float.fromhex(h) for h in r["input"][0]] == [0.0, 0.0, 0.0]
    assert r["failure"] == "crash"


def test_exception_is_isolated_to_a_rotation_near_pi(small_report):
    _, written = small_report
    f = finding(written.record, PICKY, "SO3.log.float64", "*", "exception")
    assert f is not None
    m = np.array([float.fromhex(h) for h in f["reproducer"]["input"][0]]).reshape(3, 3)
    assert np.trace(m) < -0.9
    assert "refuses" in f["reproducer"]["message"]


def test_non_principal_log_is_its_own_class(small_report):
    _, written = small_report
    hits = [x for x in written.record["findings"]
            if x["target"] == PICKY and x["case"] == "S3.log.float64"]
    assert hits and {x["class"] for x in hits} == {"non-principal"}
    r = hits[0]["reproducer"]
    got = np.array([float.fromhex(h) for h in r["got"]])
    ref = np.array([float.fromhex(h) for h in r["expected"]])
    # got = φ + 2π φ/‖φ‖: parallel to the principal vector, 2π longer
    assert math.isclose(np.linalg.norm(got) - np.linalg.norm(ref), 2 * math.pi, rel_tol=1e-12)
