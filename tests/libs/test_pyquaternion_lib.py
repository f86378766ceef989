"""The pyquaternion adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import subprocess
import sys
from functools import partial

import numpy as np
import pytest

try:
    import pyquaternion  # noqa: F401
except ImportError:
    pytest.skip("pyquaternion not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import (
    condition_number,
    hex_row,
    hex_rows,
    normwise_eps,
    programs_output,
    run_quietly,
)
from verdict_agreement import assert_gate_and_report_agree

from reference.conventions import Convention
from reference.precise import condition_numbers, evaluate
from verify import runner
from verify.targets.libs import pyquaternion_lib

CONVENTION = Convention(euler_lock="any")  # wxyz, the default

_run = partial(run_quietly, "pyquaternion")


def _snippet(group, op, inputs):
    return pyquaternion_lib.snippet(group, op, "float64", hex_rows(inputs))


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("pyquaternion")


def test_target_metadata():
    checks.check_target_metadata("pyquaternion", "0.9.9", CONVENTION,
                                 pyquaternion_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run("pyquaternion", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(pyquaternion_lib.EXPRESSIONS)
    for cr in offered:
        if (cr.case.group, cr.case.op) == ("SO3", "exp"):
            # the axis–angle constructor raises at the zero points (‖φ‖² is 0): the case
            # fails as a whole, naming the exception
            assert cr.result.error is not None and "ZeroDivisionError" in cr.result.error
            continue
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None, cr.result.name
        for s in cr.result.summaries:
            if cr.case.op == "to_euler_xyz" and s.regime in ("near_lock", "at_lock"):
                # the unclamped arcsin's NaN (the test at the end), only there
                assert set(s.failure_reasons) <= {"nan"}, s.failure_reasons
                continue
            assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
    assert_gate_and_report_agree(run, "pyquaternion")


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(pyquaternion_lib.EXPRESSIONS), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, programs_output,
        equal_nan=True)  # to_euler_xyz's sampled point is near the lock, where it is NaN


def test_axis_angle_raises_where_the_squared_axis_length_is_zero():
    from pyquaternion import Quaternion

    # θ = 0 and θ = 1e-170 (‖φ‖² underflows to 0): SO(3) Exp is I and I + [φ]× to double
    # precision; the constructor raises ZeroDivisionError, and so does the adapter.
    for phi in ([0.0, 0.0, 0.0], [1e-170, 0.0, 0.0]):
        x = np.array([phi])
        truth = evaluate("SO3", "exp", [x], CONVENTION)
        assert np.all(np.isfinite(truth.rounded))
        with pytest.raises(ZeroDivisionError, match="no length"):
            _run("SO3", "exp", [x])
        with pytest.raises(ZeroDivisionError, match="no length"):
            Quaternion(axis=x[0], angle=float(np.hypot.reduce(x[0])))
    done = subprocess.run([sys.executable, "-c", _snippet("SO3", "exp", np.zeros((1, 3)))],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode != 0 and "ZeroDivisionError" in done.stderr


def test_axis_angle_leaves_a_nearly_unit_axis_unnormalised():
    # _from_axis_angle normalises the axis only when abs(1 − ‖axis‖²) > 1e-12: the rotation
    # vector of length 1 + 4.5e-13 is taken as a unit axis, its length error kept in the
    # rotation (1400 eps, where SO(3) Exp's condition number is 0.82).
    x = np.array([[(1 + 2.0**-41) / np.sqrt(3)] * 3])
    assert 0 < np.linalg.norm(x) - 1 < 5e-13
    truth = evaluate("SO3", "exp", [x], CONVENTION)
    got = _run("SO3", "exp", [x])
    kappa = condition_number("SO3", "exp", x, truth)
    error = normwise_eps(got, truth)
    assert kappa < 1
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"
    (again,) = programs_output([_snippet("SO3", "exp", x)])
    assert np.array_equal(again, got[0])


def test_log_returns_zero_for_rotations_below_2e_8():
    # Quaternion.log takes the angle as arccos(w/‖q‖): for θ = 2⁻²⁹ ≈ 1.9e-9 the scalar part is
    # 1 and the rotation vector comes back 0, a 100 % error (4.5e15 eps), where Log's condition
    # number is 2.
    x = np.array([[1.0, 0.0, 0.0, 2.0**-30]])
    truth = evaluate("S3", "log", [x], CONVENTION)
    got = _run("S3", "log", [x])
    assert got.tolist() == [[0.0, 0.0, 0.0]]
    assert truth.rounded[0, 2] == 2.0**-29
    kappa = condition_number("S3", "log", x, truth)
    error = normwise_eps(got, truth)
    assert kappa <= 2
    assert error > 4e15, f"error {error:.3g} eps, κ {kappa:.3g}"
    (again,) = programs_output([_snippet("S3", "log", x)])
    assert np.array_equal(again, got[0])


def test_log_is_inaccurate_at_moderate_angles():
    # θ ≈ 0.03: arccos near 1 amplifies the rounding of w by 1/θ; measured above 5000 eps,
    # while the reference's condition number there is below 300.
    x = hex_row(["0x1.fffe590d69497p-1", "-0x1.be88aa268fba2p-9", "-0x1.e32e3f5ec8492p-9",
                 "0x1.ef5555d0c5d7ep-14"])
    truth = evaluate("S3", "log", [x], CONVENTION)
    kappa = condition_number("S3", "log", x, truth)
    error = normwise_eps(_run("S3", "log", [x]), truth)
    assert kappa < 300
    assert error > 5000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        pyquaternion_lib.snippet, ("SO3", "compose"), [["0x0p+0"] * 9] * 2, ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "pyquaternion", None)
    with pytest.raises(LibraryNotInstalled, match=r"pyquaternion==0\.9\.9.*make setup"):
        pyquaternion_lib.target()


@pytest.mark.parametrize("group", ["SO3", "S3"])
def test_from_axis_angle_leaves_a_nearly_unit_axis_unnormalised(group):
    # The same _from_axis_angle as SO(3) Exp above, through the axis–angle op: an axis of
    # length 1 + 4.5e-13 is used as it is, at θ = 2 (κ ≈ 2 for SO(3), 1 for S³).
    axis = np.array([[(1 + 2.0**-41) / np.sqrt(3)] * 3])
    angle = np.array([[2.0]])
    truth = evaluate(group, "from_axis_angle", [axis, angle], CONVENTION)
    got = _run(group, "from_axis_angle", [axis, angle])
    kappa = float(condition_numbers(group, "from_axis_angle", [axis, angle], CONVENTION)[0])
    error = normwise_eps(got, truth)
    assert error > 200 * max(kappa, 1.0), f"error {error:.3g} eps, κ {kappa:.3g}"
    (again,) = programs_output([_snippet(group, "from_axis_angle", [axis[0], angle[0]])])
    assert np.array_equal(again, got[0])


def test_yaw_pitch_roll_loses_as_one_over_the_distance_to_the_lock():
    """``yaw_pitch_roll`` (of ``Quaternion(matrix=R)``) takes yaw and roll as atan2 of
    products that both vanish at the lock and the pitch as an unclamped arcsin: 1/δ eps at δ
    from the lock, NaN where the arcsin argument rounds past 1, the rotation lost at it."""
    checks.check_euler_without_a_lock_branch("pyquaternion", "xyz", pyquaternion_lib.snippet,
                                             programs_output, nan_near=True)
