"""The pytransform3d adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import dataclasses
import sys
from functools import partial

import numpy as np
import pytest

try:
    import pytransform3d  # noqa: F401
except ImportError:
    pytest.skip("pytransform3d not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import condition_number, hex_rows, normwise_eps, programs_output, run_quietly

from reference.conventions import Convention
from reference.precise import evaluate
from verify.targets.libs import pytransform3d_lib

CONVENTION = Convention()  # phi_rho, wxyz, matrices: the defaults

_run = partial(run_quietly, "pytransform3d")
_programs_output = partial(programs_output, flags=("-W", "ignore"))


def _snippet(group, op, inputs):
    return pytransform3d_lib.snippet(group, op, "float64", hex_rows(inputs))


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("pytransform3d")


def test_target_metadata():
    checks.check_target_metadata(
        "pytransform3d", "3.18.0", CONVENTION, pytransform3d_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    from verdict_agreement import assert_gate_and_report_agree

    from verify import runner
    from verify.metrics import Failure

    run = runner.run("pytransform3d", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(pytransform3d_lib.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        for s in cr.result.summaries:
            # The only failures: to_euler's β a little past ±π/2 within 1e-7 of the lock
            # (asserted in test_euler_defects).
            if cr.case.op.startswith("to_euler_") and s.regime == "near_lock":
                assert set(s.failure_reasons) <= {Failure.OUT_OF_RANGE}, s.failure_reasons
            else:
                assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
    # The report has no finding class for an output outside the canonical range (the gate
    # fails those cells, verify.verdict.gate naming the reason): the verdicts are compared on
    # the other cases.
    out_of_range = {cr.result.name for cr in offered
                    if any(s.failure_reasons for s in cr.result.summaries)}
    assert out_of_range <= {f"SO3.{op}.float64" for _, op in pytransform3d_lib.EXPRESSIONS
                            if op.startswith("to_euler_")}
    assert_gate_and_report_agree(
        dataclasses.replace(run, cases=[cr for cr in run.cases
                                        if cr.result.name not in out_of_range]),
        "pytransform3d")


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(pytransform3d_lib.EXPRESSIONS), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, _programs_output)


def test_quaternion_log_returns_zero_below_two_eps():
    # axis_angle_from_quaternion returns the identity when ‖v‖ < eps, so every rotation below
    # θ = 2 eps ≈ 4.4e-16 comes back as φ = 0. The input is the reference's own Exp of φ.
    for theta in (4e-16, 1e-17):
        phi = np.array([[theta, 0.0, 0.0]])
        q = evaluate("S3", "exp", [phi], CONVENTION).rounded
        truth = evaluate("S3", "log", [q], CONVENTION)
        got = _run("S3", "log", [q])
        assert np.all(got == 0) and truth.rounded[0, 0] > 0
        assert normwise_eps(got, truth) > 1e15
    # Just above the threshold the same function is accurate: the defect is the threshold.
    phi = np.array([[1e-15, 0.0, 0.0]])
    q = evaluate("S3", "exp", [phi], CONVENTION).rounded
    assert normwise_eps(_run("S3", "log", [q]), evaluate("S3", "log", [q], CONVENTION)) < 4


def test_matrix_log_loses_half_the_digits_near_pi():
    # θ = π − 1.1e-6: inside the 1e-6 band where compact_axis_angle_from_matrix reads the axis
    # off the diagonal, sqrt((R_ii + 1)/2), instead of the skew part; the small axis components
    # come out 7 % wrong although the Log is well conditioned there (κ < 1).
    R = np.array([[float.fromhex(h) for h in (
        "0x1.ffffffffebfe7p-1", "0x1.92c04f08509d4p-20", "-0x1.0bf7ea6060a19p-18",
        "0x1.92c0251d5df03p-20", "-0x1.fffffffffd222p-1", "-0x1.405dba8390f52p-21",
        "-0x1.0bf7ee5066d1ap-18", "0x1.405ce7b94d062p-21", "-0x1.ffffffffee13dp-1")]])
    truth = evaluate("SO3", "log", [R], CONVENTION)
    assert not truth.branch_cut[0]
    got = _run("SO3", "log", [R])
    kappa = condition_number("SO3", "log", R, truth, CONVENTION)
    error = normwise_eps(got, truth)
    assert kappa < 2
    assert error > 1e7 * kappa, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert abs(got[0, 1] / truth.rounded[0, 1] - 1) > 0.01
    (again,) = _programs_output([_snippet("SO3", "log", R)])
    assert np.array_equal(again, got[0])


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        pytransform3d_lib.snippet, ("SO3", "compose"), [["0x0p+0"] * 9] * 2, ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "pytransform3d.rotations", None)
    with pytest.raises(LibraryNotInstalled, match=r"pytransform3d==3\.18\.0.*make setup"):
        pytransform3d_lib.target()


def _split(text):
    return [row.split(",") for row in text.split()]


# Defects of the interpolation ops found by `lieverify gate pytransform3d --budget quick --op
# interpolate --op slerp`: the worst inputs (X, Y, t) of the run, with the factor by which the
# error must keep exceeding max(κ, 1) (the run's excess in the comment; the bounds sit below).
INTERPOLATION_DEFECTS = [
    # matrix_slerp near a half-turn: matrix_power takes compact_axis_angle_from_matrix of
    # XᵀY, which near π reads the axis off the diagonal (test above): 4.4e7 eps, κ 2.2.
    ("SO3", "interpolate", _split(
        "0x1.ffffff2718cd4p-1,-0x1.b967e0763022bp-13,0x1.4a4561b39ff2fp-14,"
        "-0x1.bb1f577afe269p-13,-0x1.fff8b5f5e3685p-1,0x1.5981dbf0e3544p-7,"
        "0x1.40f1ba65f2af9p-14,-0x1.5981ff196c7c7p-7,-0x1.fff8b69b05b21p-1 "
        "0x1.ffffff2718cd4p-1,0x1.b967e0762ffc3p-13,-0x1.4a4561b3a0c0fp-14,"
        "-0x1.bb1f577afe269p-13,0x1.fff8b5f5e3671p-1,-0x1.5981dbf1012f8p-7,"
        "0x1.40f1ba65f2afap-14,0x1.5981ff198a57bp-7,0x1.fff8b69b05b0dp-1 "
        "0x1.2da9e6e3e3a45p-1"), 1e6),
    # transform_sclerp near a half-turn, the same rotation Log inside
    # exponential_coordinates_from_transform: 3.4e7 eps, κ 7.2.
    ("SE3", "interpolate", _split(
        "0x1.4af90ac891572p-1,0x1.4568b27fe8226p-1,0x1.b03ff8c1d86acp-2,-0x1.e08331aa0277ep-12,"
        "-0x1.855711db1f606p-1,0x1.29e3f62b3e00ep-1,0x1.276dc38d967cdp-2,-0x1.0724ff1d5f508p-12,"
        "-0x1.fdcfd083563e3p-5,-0x1.03d5c74af2b19p-1,0x1.b804358efd29dp-1,-0x1.5a8fa2a05090ap-13,"
        "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0 "
        "-0x1.4af90ac89157ap-1,0x1.4568b27fe8227p-1,-0x1.b03ff8c1d8694p-2,0x1.ad4673b45721cp+13,"
        "0x1.855711db1f601p-1,0x1.29e3f62b3e00ep-1,-0x1.276dc38d967e8p-2,0x1.584a3deadf7bep+14,"
        "0x1.fdcfd083562f0p-5,-0x1.03d5c74af2b19p-1,-0x1.b804358efd29ep-1,-0x1.236315aa48bf4p+15,"
        "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0 0x1.b677b6268155dp-2"), 1e5),
    # quaternion_slerp(shortest_path=False) of nearly antipodal quaternions (angle 2π − 1.3e-3
    # on S³), t = 5.8e-4: the weights sin((1 − t)Ω)/sin Ω with Ω = 2·atan2(…) near π, where
    # sin Ω has lost the digits Ω's rounding carries: 1.8e4 eps at κ 1.
    ("S3", "slerp", _split(
        "0x1.651101ce5635fp-11,0x1.fffff837de303p-1,-0x1.0a6bf236ee22dp-34,-0x1.a5d7432ebbb2ap-35 "
        "-0x1.5bed86426427cp-11,-0x1.fffff889c1126p-1,-0x1.efcf61cf7b8a0p-15,0x1.f1792d64faa1bp-16 "
        "0x1.3053931956211p-11"), 1e3),
]


def test_interpolation_defects_past_the_condition_number():
    checks.check_defects_past_kappa(pytransform3d_lib.snippet, CONVENTION, _run,
                                    _programs_output, INTERPOLATION_DEFECTS)


# Axis–angle defects, at the quick gate's worst inputs.
AXIS_ANGLE_DEFECTS = [
    # axis_angle_from_matrix within 1e-6 of a half-turn reads the axis off the diagonal,
    # sqrt(½(R_ii + 1)), which loses the digits of the components that are not dominant:
    # 8.4e7 eps, κ 1.3e-6.
    ("SO3", "to_axis_angle", _split(
        "0x1.ffffffffebfe7p-1,0x1.92c04f08509d4p-20,-0x1.0bf7ea6060a19p-18,"
        "0x1.92c0251d5df03p-20,-0x1.fffffffffd222p-1,-0x1.405dba8390f52p-21,"
        "-0x1.0bf7ee5066d1ap-18,0x1.405ce7b94d062p-21,-0x1.ffffffffee13dp-1"), 1e6),
    # A rotation of angle ~1e-306: sin θ is ½‖R − Rᵀ‖ by np.linalg.norm, whose squares
    # underflow to 0, so θ = atan2(0, 1) = 0 and the library returns its identity answer
    # [1, 0, 0, 0]; the axis, which R determines, is lost.
    ("SO3", "to_axis_angle", _split(
        "0x1.0000000000000p+0,0x1.b6e7469df5810p-1017,-0x0.00000012a2fa4p-1022,"
        "-0x1.b6e7469df5810p-1017,0x1.0000000000000p+0,0x0.0000000d5828fp-1022,"
        "0x0.00000012a2fa4p-1022,-0x0.0000000d5828fp-1022,0x1.0000000000000p+0"), 1e14),
    # axis_angle_from_quaternion of a tiny rotation: [1, 0, 0, 0] wherever ‖(x, y, z)‖ < eps
    # (every rotation below 4.4e-16 rad), the axis lost at κ 1.
    ("S3", "to_axis_angle", _split(
        "0x1.0000000000000p+0,0x1.d2bc05f5c709bp-989,-0x1.1b941ce96d4ecp-986,"
        "-0x1.00c28896f6bfbp-986"), 1e14),
]


def test_axis_angle_defects_past_the_condition_number():
    checks.check_defects_past_kappa(pytransform3d_lib.snippet, CONVENTION, _run,
                                    _programs_output, AXIS_ANGLE_DEFECTS)


# Euler angles. general_intrinsic_euler_from_active_matrix takes the gimbal-lock branch
# wherever β is within eps = 1e-7 of the lock (``_constants.eps``): γ = 0 and α from the sum
# (difference) of the first and third angles, which drops a rotation of about β's distance to
# the lock (8e7 and 5e8 eps at the quick gate's worst inputs, κ 1). That branch also skips
# Step 7's "valid_beta" correction, so β = λ + atan2(…) may pass ±π/2: 1.5707963268256
# (π/2 + 3e-11) at the last input, outside the documented [-pi/2, pi/2].
EULER_DEFECTS = [
    ("to_euler_xzy", (
        "-0x1.940c6b1b6ff9bp-28,-0x1.0000000000000p+0,-0x1.1fb847816b22dp-27,0x1.01dd1374c80ecp-3,"
        "0x1.03fe42f483162p-27,-0x1.fbece2ea93bd5p-1,0x1.fbece2ea93bd5p-1,-0x1.d9495acac8ce2p-28,"
        "0x1.01dd1374c80eap-3").split(","), "rebuild", 1e7),
    ("to_euler_yxz", (
        "-0x1.7b0de1d7b3100p-5,-0x1.ff739c39d0bcfp-1,0x1.86c0a1a12934ap-25,-0x1.a9097f0c6c6c8p-25,"
        "-0x1.737bbcfebc827p-25,-0x1.fffffffffffedp-1,0x1.ff739c39d0bcdp-1,-0x1.7b0de1d7b3236p-5,"
        "-0x1.976490f15f2eap-25").split(","), "rebuild", 1e8),
    ("to_euler_xyz", (
        "0x1.0d06412b10e0fp-35,-0x1.bd06af3579d20p-39,0x1.0000000000000p+0,0x1.e07d45a85f0e7p-1,"
        "0x1.61b0671dc3df2p-2,-0x1.e5b898769c38ep-36,-0x1.61b0671dc3df2p-2,0x1.e07d45a85f0e7p-1,"
        "0x1.dc17ca41e5b1ep-37").split(","), "range", 1),
]


def test_euler_defects():
    checks.check_euler_defects(pytransform3d_lib.snippet, CONVENTION, _run, _programs_output,
                               EULER_DEFECTS)


@pytest.mark.parametrize("op", ["to_euler_zyx", "to_euler_zxz"])
def test_euler_angles_at_the_lock_set_the_third_angle_to_zero(op):
    checks.check_euler_at_lock(_run, CONVENTION, op, zero=2)
