"""Non-principal means valid: a Log output on another branch is flagged non-principal only if
Exp of it reproduces the input; one that is merely nearer another branch is a wrong answer."""

from __future__ import annotations

import math

import numpy as np

from reference.conventions import NOTE
from reference.precise import Status, evaluate
from verify import metrics
from verify.metrics import Flag
from verify.reproduce import classify_output


def is_a_log(group, element, dtype="float64"):
    def check(idx, outputs):
        t = evaluate(group, "exp", [np.asarray(outputs, np.float64)])
        return metrics.exp_reproduces(group, NOTE, element[idx], t.hi, t.lo, dtype,
                                      t.status == Status.CERTIFIED)
    return check


def near_pi_about_minus_x():
    """A rotation by θ = π − 2.1e-15 (4.8 ulps of π below it, outside the cut's 4 ulps) about
    −eₓ, rounded; its reference Log and the other branch's Log."""
    theta = math.pi - 2.1e-15
    phi = np.array([[-theta, 0.0, 0.0]])
    x = evaluate("SO3", "exp", [phi]).rounded
    t = evaluate("SO3", "log", [x])
    assert not t.branch_cut[0] and t.status[0] == Status.CERTIFIED
    return x, t


def test_a_clamped_angle_on_the_antipodal_axis_is_a_wrong_answer():
    """+π·eₓ for a rotation by π − 2.1e-15 about −eₓ is within 3 eps of the other branch's
    (π + 2.1e-15)·eₓ, but Exp(+π·eₓ) is a rotation by π, 8 eps from the input: not a Log."""
    x, t = near_pi_about_minus_x()
    got = np.array([[math.pi, 0.0, 0.0]])
    loose = metrics.measure("SO3", "log", got, t.hi, t.lo, dtype="float64",
                            branch_cut=t.branch_cut)
    assert loose.flags[0] & Flag.OTHER_BRANCH  # the old criterion: within 1e-6 of a branch
    e = metrics.measure("SO3", "log", got, t.hi, t.lo, dtype="float64",
                        branch_cut=t.branch_cut, is_a_log=is_a_log("SO3", x))
    assert not e.flags[0] & Flag.OTHER_BRANCH
    assert e.normwise[0] > 1e15  # measured against the principal −(π − 2.1e-15)·eₓ


def test_a_valid_log_of_the_other_branch_is_non_principal():
    x, t = near_pi_about_minus_x()
    phi = t.hi[0] + t.lo[0]
    theta = np.linalg.norm(phi)
    other = (phi - 2 * math.pi * phi / theta)[None, :]  # (π + 2.1e-15)·eₓ, rounded
    e = metrics.measure("SO3", "log", other, t.hi, t.lo, dtype="float64",
                        branch_cut=t.branch_cut, is_a_log=is_a_log("SO3", x))
    assert e.flags[0] & Flag.OTHER_BRANCH


def test_se3_log_on_the_other_branch_needs_its_translation_too():
    """SE(3): the other branch's ρ differs (ρ = V⁻¹(φ)t); the rotation part alone on the other
    branch with the principal ρ is not a Log of the element."""
    tau = np.array([[0.0, 0.0, 3.0, 0.3, -0.2, 0.5]])
    x = evaluate("SE3", "exp", [tau]).rounded
    t = evaluate("SE3", "log", [x])
    y = t.hi + t.lo
    phi = y[0, :3]
    theta = np.linalg.norm(phi)
    alt_phi = phi - 2 * math.pi * phi / theta
    wrong = np.concatenate([alt_phi, y[0, 3:]])[None, :]
    e = metrics.measure("SE3", "log", wrong, t.hi, t.lo, dtype="float64",
                        is_a_log=is_a_log("SE3", x))
    assert not e.flags[0] & Flag.OTHER_BRANCH
    # the true other-branch Log: ρ' = V(φ')⁻¹ t
    v = evaluate("SE3", "V_inv", [np.concatenate([alt_phi, [0, 0, 0]])[None, :]])
    t_vec = x[0].reshape(4, 4)[:3, 3]
    rho = (v.hi + v.lo).reshape(3, 3) @ t_vec
    valid = np.concatenate([alt_phi, rho])[None, :]
    e = metrics.measure("SE3", "log", valid, t.hi, t.lo, dtype="float64",
                        is_a_log=is_a_log("SE3", x))
    assert e.flags[0] & Flag.OTHER_BRANCH


def test_reproduce_classifies_with_the_same_rule():
    x, t = near_pi_about_minus_x()

    def finding(got):
        return {"group": "SO3", "op": "log", "dtype": "float64", "class": "wrong answer",
                "reproducer": {"input": [[v.hex() for v in x[0]]],
                               "expected_hi": [v.hex() for v in t.hi[0]],
                               "expected_lo": [v.hex() for v in t.lo[0]],
                               "condition": 1.0}}

    cls, err = classify_output(finding(None), [math.pi, 0.0, 0.0], None)
    assert cls == "wrong answer" and err > 1e15
    phi = t.hi[0] + t.lo[0]
    other = phi - 2 * math.pi * phi / np.linalg.norm(phi)
    cls, _ = classify_output(finding(None), list(other), None)
    assert cls == "non-principal"


def test_a_large_translation_does_not_hide_a_wrong_rotation():
    """SE(3) with ‖t‖ ~ 150 (a finding of the committed report): φ = +fl(π)·eₓ for a rotation by
    π − 2.7e-15 about −eₓ, with ρ = V(φ)⁻¹t consistent with it. Normwise over the whole 4×4 the
    wrong rotation is 0.2 eps; its rotation block alone is off by ~10 eps: not a Log."""
    tau = np.array([[-(math.pi - 2.7e-15), 0.0, 0.0, 7.1, 84.0, -129.0]])
    x = evaluate("SE3", "exp", [tau]).rounded
    t = evaluate("SE3", "log", [x])
    phi = np.array([math.pi, 0.0, 0.0])
    v = evaluate("SE3", "V_inv", [np.concatenate([phi, [0.0, 0.0, 0.0]])[None, :]])
    rho = (v.hi + v.lo).reshape(3, 3) @ x[0].reshape(4, 4)[:3, 3]
    got = np.concatenate([phi, rho])[None, :]
    e = metrics.measure("SE3", "log", got, t.hi, t.lo, dtype="float64",
                        branch_cut=t.branch_cut, is_a_log=is_a_log("SE3", x))
    assert not e.flags[0] & Flag.OTHER_BRANCH
