"""Whether a recorded finding holds: bit for bit under the record's dispatch, within the factor
elsewhere (verify.reproduce)."""

import math

import numpy as np
import pytest

from verify import reproduce

EPS = 2.0**-52
EYE = np.eye(3).ravel()


def _finding(error_eps=100.0, cls="wrong answer"):
    """SO(3) Exp at φ = 0, whose exact value is I: an output off by δ in one entry has the
    normwise error |δ| / √3 / eps."""
    got = _off(error_eps)
    return {"target": "t", "case": "SO3.exp.float64", "group": "SO3", "op": "exp",
            "dtype": "float64", "regime": "zero", "class": cls, "max_eps": error_eps,
            "reproducer": {"input": [["0x0.0p+0"] * 3],
                           "expected_hi": [float(v).hex() for v in EYE],
                           "expected_lo": ["0x0.0p+0"] * 9,
                           "got": [float(v).hex() for v in got], "error_eps": error_eps,
                           "excess_eps": error_eps, "condition": 1.0}}


def _off(error_eps):
    out = EYE.copy()
    out[0] += error_eps * math.sqrt(3) * EPS
    return out


def test_the_recorded_bits_reproduce_bit_for_bit():
    f = _finding()
    o = reproduce.judge_output(f, ok=True, output=_off(100.0), exact=True)
    assert o.how == "bit for bit"


def test_other_bits_under_the_same_dispatch_do_not_reproduce():
    o = reproduce.judge_output(_finding(), ok=True, output=_off(90.0), exact=True)
    assert o.how == "not reproduced" and "same dispatch" in o.message


@pytest.mark.parametrize("now,how", [(30.0, "within the factor"), (390.0, "within the factor"),
                                     (20.0, "not reproduced"), (500.0, "not reproduced"),
                                     (3.0, "not reproduced")])
def test_under_another_dispatch_the_error_must_stay_within_the_factor(now, how):
    o = reproduce.judge_output(_finding(), ok=True, output=_off(now), exact=False)
    assert o.how == how, o.message
    if how == "within the factor":
        assert f"error {now:.3g} eps" in o.message


@pytest.mark.parametrize("now,how", [(1e8, "within the factor"), (3e12, "within the factor"),
                                     (1e7, "not reproduced")])
def test_past_half_the_digits_on_both_machines_the_size_is_noise(now, how):
    """Recorded at 1e10 eps (float64: past 1/√eps = 6.7e7, half the digits gone): another
    dispatch's 1e8 or 3e12 eps is the same defect, its 1e7 eps (half the digits kept) is not."""
    assert reproduce.lost_level("float64") == pytest.approx(2.0**26)
    assert reproduce.lost_level("float32") == pytest.approx(2.0**11.5)
    o = reproduce.judge_output(_finding(1e10), ok=True, output=_off(now), exact=False)
    assert o.how == how, o.message


def test_a_borderline_finding_under_the_bound_here_says_so():
    o = reproduce.judge_output(_finding(4.5), ok=True, output=_off(3.5), exact=False)
    assert o.how == "within the factor" and "within the bound here" in o.message


def test_the_class_must_be_the_same():
    nan = EYE.copy()
    nan[4] = math.nan
    assert reproduce.judge_output(_finding(), ok=True, output=nan, exact=False).how == \
        "not reproduced"
    f = _finding(cls="NaN")
    f["reproducer"]["got"] = [float(v).hex() for v in nan]
    other_nan = EYE.copy()
    other_nan[2] = math.nan
    assert reproduce.judge_output(f, ok=True, output=other_nan, exact=False).how == \
        "within the factor"
    assert reproduce.judge_output(f, ok=True, output=_off(100.0), exact=False).how == \
        "not reproduced"
    crash = _finding(cls="crash")
    assert reproduce.judge_output(crash, ok=False, failure="signal 11", exact=False).ok
    assert not reproduce.judge_output(crash, ok=True, output=EYE, exact=False).ok
    assert not reproduce.judge_output(_finding(), ok=False, failure="timeout", exact=False).ok


def test_a_remade_report_finding():
    f = _finding()
    assert reproduce.judge_remade(f, dict(f), exact=True).how == "bit for bit"
    moved = {**f, "max_eps": 230.0}
    assert reproduce.judge_remade(f, moved, exact=True).how == "not reproduced"
    assert reproduce.judge_remade(f, moved, exact=False).how == "within the factor"
    assert reproduce.judge_remade(f, {**f, "max_eps": 900.0}, exact=False).how == \
        "not reproduced"
    cell = {"normwise": {"max": 60.0}}
    assert reproduce.judge_remade(f, None, exact=False, cell=cell).how == "within the factor"
    assert reproduce.judge_remade(f, None, exact=False, cell=None).how == "not reproduced"
    assert reproduce.judge_remade(f, None, exact=True, cell=cell).how == "not reproduced"


def test_summary_counts():
    outs = [reproduce.Outcome("bit for bit")] * 3 + [reproduce.Outcome("within the factor")]
    assert reproduce.summary(outs) == "3 bit for bit, 1 within ×4, 0 not reproduced"
