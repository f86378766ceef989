"""evaluate_mp's contract: the Truth it returns, its statuses and flags, and its errors."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from reference.conventions import NOTE, Convention
from reference.ops import UnknownOpError
from reference.precise import Status, evaluate
from reference.precise.mp import evaluate_mp, value_mp
from reference.precise.mp.matrices import SingularMatrixError, inverse
from reference.precise.mp.rounding import FORMATS, round_to


def test_truth_is_the_value_as_double_double_rounded_with_a_radius():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(4, 6))
    for dtype in ("float64", "float32"):
        t = evaluate_mp("SE3", "jl", [x.astype(dtype)], dtype=dtype)
        assert t.hi.shape == t.lo.shape == t.rounded.shape == t.radius.shape == (4, 36)
        assert t.rounded.dtype == np.dtype(dtype)
        assert (t.status == Status.CERTIFIED).all() and not t.branch_cut.any()
        assert (t.prec >= 60 * 3).all()
        for i in range(4):
            with mpmath.workdps(80):
                v = value_mp("SE3", "jl", [x[i].astype(dtype).tolist()])
                for j in range(36):
                    dd = mpmath.mpf(t.hi[i, j]) + t.lo[i, j]
                    assert abs(dd - v[j]) <= 2.0**-100 * abs(v[j]) + t.radius[i, j]
                    assert t.rounded[i, j] == round_to(v[j], FORMATS[dtype])
                    assert t.radius[i, j] <= 1e-50 * max(abs(t.hi[i, j]), 1e-300)


def test_decimal_strings_when_asked():
    t = evaluate_mp("SO3", "exp", [np.array([[0.1, 0.2, 0.3]])], decimal_digits=45)
    assert t.decimal is not None and len(t.decimal[0]) == 9
    with mpmath.workdps(80):
        v = value_mp("SO3", "exp", [[0.1, 0.2, 0.3]])
        for s, e in zip(t.decimal[0], v):
            assert abs(mpmath.mpf(s) - e) <= mpmath.mpf(10) ** -44 * abs(e)
    assert evaluate_mp("SO3", "exp", [np.array([[0.1, 0.2, 0.3]])]).decimal is None


@pytest.mark.parametrize("group, x", [
    ("SO3", np.diag([1.0, -1.0, -1.0]).reshape(1, 9)),
    ("SO2", np.array([[-1.0, 0.0, 0.0, -1.0]])),
    ("S3", np.array([[0.0, 0.0, 1.0, 0.0]])),
])
def test_rotation_by_exactly_pi_is_on_the_branch_cut(group, x):
    t = evaluate_mp(group, "log", [x])
    assert t.branch_cut.all() and (t.status == Status.CERTIFIED).all()
    assert math.isclose(np.linalg.norm(t.hi[0]), math.pi, rel_tol=1e-15)


def test_branch_cut_is_four_ulps_of_pi_wide():
    def log_of_angle(theta: float, dtype: str):
        c, s = math.cos(theta), math.sin(theta)
        return evaluate_mp("SO2", "log", [np.array([[c, -s, s, c]])], dtype=dtype)

    assert log_of_angle(math.pi, "float64").branch_cut[0]
    assert not log_of_angle(3.0, "float64").branch_cut[0]
    assert not log_of_angle(math.pi - 1e-9, "float64").branch_cut[0]
    assert log_of_angle(math.pi - 1e-9, "float32").branch_cut[0]  # 1e-9 < 4·2⁻²²
    t = evaluate_mp("SO3", "to_quaternion", [np.diag([-1.0, -1.0, 1.0]).reshape(1, 9)])
    assert t.branch_cut[0] and abs(t.hi[0, 0]) == 0.0


def test_exact_inputs_give_exact_zeros():
    """Structural zeros stay zero (the Jacobian inverse keeps its block-triangular form)."""
    t = evaluate_mp("SE3", "jl_inv", [np.array([[0.3, -1.0, 2.0, 1e6, -3.0, 2e-6]])])
    j = t.hi[0].reshape(6, 6)
    assert (j[:3, 3:] == 0).all() and (t.radius[0].reshape(6, 6)[:3, 3:] == 0).all()
    assert (t.status == Status.CERTIFIED).all()


@pytest.mark.parametrize("bad, message", [
    (np.array([[np.nan, 0.0, 0.0]]), "non-finite"),
    (np.array([[np.inf, 0.0, 0.0]]), "non-finite"),
    (np.zeros((1, 4)), r"shape \(n, 3\)"),
    (np.zeros((1, 3), dtype=np.int64), "float64 or float32"),
])
def test_bad_inputs_are_named(bad, message):
    with pytest.raises(ValueError, match=message):
        evaluate_mp("SO3", "exp", [bad])


def test_elements_outside_the_group_are_named():
    with pytest.raises(ValueError, match="point 0.*det"):
        evaluate_mp("SO3", "log", [np.diag([1.0, 1.0, -1.0]).reshape(1, 9)])
    with pytest.raises(ValueError, match="zero quaternion"):
        evaluate_mp("S3", "log", [np.zeros((1, 4))])
    sim3 = np.eye(4)
    sim3[3, 3] = -2.0
    with pytest.raises(ValueError, match="s⁻¹"):
        evaluate_mp("Sim3", "log", [sim3.reshape(1, 16)])
    with pytest.raises(ValueError, match="scale s"):
        evaluate_mp("Sim3", "log", [np.array([[1.0, 0, 0, 0, 0, 0, 0, 0.0]])],
                    Convention(rotation_form="quaternion"))
    with pytest.raises(UnknownOpError, match="'V'"):
        evaluate_mp("SO3", "V", [np.zeros((1, 3))])
    with pytest.raises(ValueError, match="2 input"):
        evaluate_mp("SO3", "compose", [np.eye(3).reshape(1, 9)])
    with pytest.raises(ValueError, match="dtype"):
        evaluate_mp("SO3", "exp", [np.zeros((1, 3))], dtype="float16")


def test_singular_matrices_are_detected():
    with mpmath.workdps(30):
        one, zero = mpmath.mpf(1), mpmath.mpf(0)
        with pytest.raises(SingularMatrixError):
            inverse([[one, 2 * one], [2 * one, 4 * one]])
        assert inverse([[zero, one], [one, zero]]) == [[zero, one], [one, zero]]


def test_uncertain_points_are_escalated_then_certified():
    """θ = 2π − 2 ulps: J_l⁻¹ is huge and cancels ~16 digits; more precision resolves it."""
    theta = math.nextafter(math.nextafter(2 * math.pi, 0), 0)
    t = evaluate_mp("SO3", "jl_inv", [np.array([[theta, 0.0, 0.0]])], decimal_digits=45)
    assert t.status[0] == Status.CERTIFIED and t.prec[0] > 265
    assert abs(t.hi[0]).max() > 1e14


def test_the_public_entry_point_dispatches_here():
    x = np.array([[0.1, -0.2, 0.3, 1.0, 2.0, 3.0]])
    a = evaluate("SE3", "exp", [x], NOTE, backend="mpmath")
    b = evaluate_mp("SE3", "exp", [x])
    assert (a.hi == b.hi).all() and (a.lo == b.lo).all()
