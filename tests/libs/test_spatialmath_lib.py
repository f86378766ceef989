"""The spatialmath adapter: declared conventions, a standard run, and the defects found.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) in a
fresh interpreter, so they also prove each reproducer reproduces.
"""

from __future__ import annotations

import json
import subprocess
import sys

import lib_checks as checks
import numpy as np
import pytest
from lib_checks import programs_output, run_quietly
from verdict_agreement import assert_gate_and_report_agree

from reference import ops as catalogue
from reference.precise import evaluate
from reference.precise.types import Status
from verify import metrics, runner
from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import spatialmath_lib as lib
from verify.targets.libs.conformance import check_conventions

NAME = "spatialmath"
PI = float(np.pi)
EPS = 2.0**-52

# Cases whose batch raises in the standard run, by a defect asserted below: the library
# raises at a point where the operation is defined (θ = 0 and θ ≤ 20 eps for EulerVec; every
# θ whose cos θ rounds to 1 for rotvelxform).
RAISING = {("S3", "exp"): "ValueError", ("SO3", "jl_inv"): "ZeroDivisionError"}


@pytest.fixture(scope="module")
def target():
    try:
        return lib.target()
    except LibraryNotInstalled:
        pytest.skip("spatialmath not installed: make setup")


def _snippet(group: str, op: str, inputs: list[np.ndarray]) -> subprocess.CompletedProcess:
    source = lib.snippet(group, op, "float64", [[float(v).hex() for v in x] for x in inputs])
    return subprocess.run([sys.executable, "-W", "ignore", "-c", source], capture_output=True,
                          text=True, timeout=120)


def _snippet_output(group: str, op: str, inputs: list[np.ndarray]) -> np.ndarray:
    done = _snippet(group, op, inputs)
    assert done.returncode == 0, done.stderr
    return np.array([float.fromhex(h) for h in json.loads(done.stdout.strip().splitlines()[-1])])


def _truth(group: str, op: str, inputs: list[np.ndarray]):
    truth = evaluate(group, op, [x[None, :] for x in inputs], lib._convention())
    assert truth.status[0] == Status.CERTIFIED
    return truth


def _error_eps(group: str, op: str, inputs: list[np.ndarray], got: np.ndarray) -> float:
    """The harness's normwise error of ``got`` at one point, in eps, against the reference."""
    truth = _truth(group, op, inputs)
    e = metrics.measure(group, op, got[None, :], truth.hi, truth.lo, dtype="float64",
                        convention=lib._convention(), branch_cut=truth.branch_cut,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0])


def _element(group: str, tangent: list[float]) -> np.ndarray:
    """The correctly rounded reference Exp of ``tangent`` (how the harness builds elements)."""
    return evaluate(group, "exp", [np.array([tangent])], lib._convention()).rounded[0]


def test_declared_conventions_fit(target):
    # S³ compose is compared up to sign below: the library returns the w ≥ 0 representative
    # of the product (its constructor's qunit), which the point check here does not allow for.
    ops = [key for key in lib.EXPRESSIONS if key != ("S3", "compose")]
    mismatches = check_conventions(NAME, ops=ops)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_s3_compose_is_the_product_up_to_sign(target):
    p = _element("S3", [0.0, 0.2, 2.0])
    q = _element("S3", [0.1, 0.0, 1.9])  # p q has w < 0
    want = _truth("S3", "compose", [p, q]).rounded[0]
    assert want[0] < 0
    got = _snippet_output("S3", "compose", [p, q])
    assert np.max(np.abs(got + want)) < 1e-15


def test_standard_run_produces_outputs_for_every_offered_case(target):
    run = runner.run(NAME, budget="standard", n=16, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(lib.EXPRESSIONS)
    for cr in measured:
        key = (cr.case.group, cr.case.op)
        if cr.result.error is not None:
            # a failed batch must be one of the library's raising defects, nothing else
            assert key in RAISING and RAISING[key] in cr.result.error, \
                f"{cr.result.name}: {cr.result.error}"
            continue
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name
    assert_gate_and_report_agree(run, NAME)


@pytest.mark.parametrize("theta", [1e-12, 1e-9])
def test_so3_log_returns_zero_below_1e_8(target, theta):
    # trlog: θ = acos((tr R − 1)/2); (tr R − 1)/2 rounds to 1 once θ ≲ 1e-8, so θ = 0,
    # sin θ = 0 and the function returns the zero vector: a relative error of 1.
    R = _element("SO3", [0.6 * theta, 0.8 * theta, 0.0])
    got = _snippet_output("SO3", "log", [R])
    assert np.all(got == 0)
    assert _error_eps("SO3", "log", [R], got) > 0.99 / EPS


def test_so3_log_near_pi_loses_most_digits(target):
    # acos near −1 and (R − Rᵀ)/(2 sin θ) with sin θ ~ 1e-7: relative error ~ 4e-4
    R = _element("SO3", [0.0, PI - 1e-7, 0.0])
    got = _snippet_output("SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) > 1e11


def test_so3_log_is_accurate_at_a_generic_angle(target):
    R = _element("SO3", [0.3, -0.4, 1.2])  # the control for the two defects above
    got = _snippet_output("SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) < 16


@pytest.mark.parametrize("theta", [0.0, 1e-9])
def test_so3_jl_inv_raises_where_cos_theta_rounds_to_one(target, theta):
    # rotvelxform(..., "exp", inverse=True) divides by 1 − cos θ (and by θ²) without a guard
    phi = np.array([0.6 * theta, 0.8 * theta, 0.0])
    _truth("SO3", "jl_inv", [phi])  # defined (J_l⁻¹(0) = I) and certified
    done = _snippet("SO3", "jl_inv", [phi])
    assert done.returncode != 0 and "ZeroDivisionError" in done.stderr


def test_so3_jl_inv_cancels_catastrophically_for_small_angles(target):
    # 1 − (θ/2) sin θ / (1 − cos θ) ≈ θ²/12 is formed by cancellation, then divided by θ²
    phi = np.array([6e-8, 8e-8, 0.0])
    got = _snippet_output("SO3", "jl_inv", [phi])
    assert _error_eps("SO3", "jl_inv", [phi], got) > 1e11


@pytest.mark.parametrize("theta", [0.0, 1e-16])
def test_s3_exp_raises_for_a_zero_or_tiny_rotation_vector(target, theta):
    # EulerVec uses unitvec(w), which raises for ‖w‖ ≤ 20 eps (the zero rotation included)
    phi = np.array([theta, 0.0, 0.0])
    want = _truth("S3", "exp", [phi]).rounded[0]  # defined: [1, θ/2, 0, 0] rounded
    assert want[0] == 1.0 and want[1] == theta / 2
    done = _snippet("S3", "exp", [phi])
    assert done.returncode != 0 and "zero norm vector" in done.stderr


def test_se3_exp_loses_the_first_order_term_for_small_angles(target):
    # trexp: V = θI + (1 − cos θ)ω^ + (θ − sin θ)ω^² on the unit twist; 1 − cos θ rounds to 0
    # for θ ≲ 1e-8, so V misses ½ φ^ (relative error ≈ θ/2 ≫ eps)
    tau = np.array([1.0, 2.0, 3.0, 6e-9, 8e-9, 0.0])
    got = _snippet_output("SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) > 1e6


def _split(text):
    return [row.split(",") for row in text.split()]


# Axis–angle defects, at the quick gate's worst inputs (`lieverify gate spatialmath --budget
# quick --op from_axis_angle --op to_axis_angle`). tr2angvec is ‖vex(trlog(R))‖ and its unit
# vector, so it carries trlog's defects, and its own: where trlog returns 0 it returns the
# axis [0, 0, 0], not a unit axis.
AXIS_ANGLE_DEFECTS = [
    # θ ≈ 1.1e-12: trlog returns 0 (test above), the axis comes back [0, 0, 0] at κ 1.4e-8.
    ("SO3", "to_axis_angle", _split(
        "0x1.0000000000000p+0,0x1.1bb7966d85b84p-68,-0x1.e162bf5ad1feep-69,"
        "-0x1.1bb7966d86d7ap-68,0x1.0000000000000p+0,-0x1.31a766f47f668p-40,"
        "0x1.e162bf5acf596p-69,0x1.31a766f47f668p-40,0x1.0000000000000p+0"), 1e14),
    # θ just below π: trlog's branch near trace = −1 loses the sign of the axis, 2.7e15 eps
    # at κ 0.28.
    ("SO3", "to_axis_angle", _split(
        "-0x1.7cf5e09f92664p-2,-0x1.aafe16fd52f2fp-1,-0x1.a151806021e0dp-2,"
        "-0x1.aafe171dab509p-1,0x1.b8853f14d9547p-4,0x1.151bd1281cda1p-1,"
        "-0x1.a1517fdbc099fp-2,0x1.151bd159f3f12p-1,-0x1.7895b792d1f77p-1"), 1e14),
    # The acos of the trace at θ ≈ 0.03: 432 eps, κ 6.4e-3.
    ("SO3", "to_axis_angle", _split(
        "0x1.ffffff2718cd4p-1,-0x1.b967e0763022bp-13,0x1.4a4561b39ff2fp-14,"
        "-0x1.bb1f577afe269p-13,-0x1.fff8b5f5e3685p-1,0x1.5981dbf0e3544p-7,"
        "0x1.40f1ba65f2af9p-14,-0x1.5981ff196c7c7p-7,-0x1.fff8b69b05b21p-1"), 100),
    # UnitQuaternion.angvec goes through the matrix: the zero axis for θ ≈ 9e-13 …
    ("S3", "to_axis_angle", _split("0x1.0000000000000p+0,-0x1.26a7b782dd47ep-41,0x0.0p+0,0x0.0p+0"),
     1e14),
    # … and the axis +x for q = (−1.4e-9, 1, 0, 0), whose w ≥ 0 representative has the
    # axis −x at θ = π − 2.8e-9.
    ("S3", "to_axis_angle", _split("-0x1.7f80cae59d9cdp-30,0x1.0000000000000p+0,0x0.0p+0,0x0.0p+0"),
     1e14),
]


def test_axis_angle_defects_past_the_condition_number(target):
    checks.check_defects_past_kappa(
        lib.snippet, lib._convention(), lambda *a: run_quietly(NAME, *a),
        lambda sources: programs_output(sources, flags=("-W", "ignore")), AXIS_ANGLE_DEFECTS)


@pytest.mark.parametrize("group", ["SO3", "S3"])
def test_from_axis_angle_snippet_computes_what_the_adapter_computes(target, group):
    # A generic point, and θ beyond π with an axis that is not unit: accurate, the control.
    inputs = [np.array([0.3, -1.2, 0.5]), np.array([4.1])]
    got = run_quietly(NAME, group, "from_axis_angle", [x[None, :] for x in inputs])[0]
    assert np.array_equal(_snippet_output(group, "from_axis_angle", inputs), got)
    assert _error_eps(group, "from_axis_angle", inputs, got) < 16


# Euler angles, at the quick gate's worst inputs. tr2rpy takes the lock branch where
# |1 − |R[2, 0]|| < 20 eps (tol=20): 1 − sin β ≈ δ²/2, so every β within δ ≈ 9.4e-8 of ±π/2
# is treated as locked (roll = 0, yaw from two entries), dropping a rotation of about δ:
# 4e7 and 5e8 eps, κ 1. tr2eul's test is on |R[0, 2]|, |R[1, 2]| < 20 eps, sin β itself, so
# its cut-off drops at most ~20 eps: 14 eps at the worst input, and near θ = π it can give a
# θ outside [0, π].
EULER_DEFECTS = [
    ("to_euler_zyx", _split(
        "-0x1.e1febe3e418eep-28,-0x1.769f19b273ff0p-4,0x1.fddaa40520e38p-1,"
        "-0x1.9ff295cec403bp-28,0x1.fddaa40520e38p-1,0x1.769f19b273fedp-4,"
        "-0x1.0000000000000p+0,-0x1.721eedff25d12p-28,-0x1.0302414266d52p-27")[0], "rebuild", 1e7),
    ("to_euler_yxz", _split(
        "-0x1.7b0de1d7b3100p-5,-0x1.ff739c39d0bcfp-1,0x1.86c0a1a12934ap-25,"
        "-0x1.a9097f0c6c6c8p-25,-0x1.737bbcfebc827p-25,-0x1.fffffffffffedp-1,"
        "0x1.ff739c39d0bcdp-1,-0x1.7b0de1d7b3236p-5,-0x1.976490f15f2eap-25")[0], "rebuild", 1e8),
    ("to_euler_zyz", _split(
        "-0x1.1c3af8f01478ap-1,-0x1.a9dc44d631b6ep-1,0x1.8ade17ccc9246p-50,"
        "-0x1.a9dc44d631b6ep-1,0x1.1c3af8f01478ap-1,-0x1.c536befce36f3p-49,"
        "0x1.0b5c95d1581c1p-49,-0x1.9fd02f2224bd2p-49,-0x1.0000000000000p+0")[0], "rebuild", 8),
    # tr2eul's lock branch sets φ = 0 and takes θ = atan2(R[0, 2], R[2, 2]) with no sign
    # correction: at the reference's rotation of (3, π − 1e-15, 0.5), where R[0, 2] =
    # cos φ sin θ is −1e-15 (cos 3 < 0), θ comes back −π + 1e-15, outside [0, π].
    ("to_euler_zyz", _split(
        "0x1.9a2f7ef858b7dp-1,-0x1.326af0dcfcab1p-1,-0x1.2062041244635p-50,"
        "-0x1.326af0dcfcab1p-1,-0x1.9a2f7ef858b7dp-1,0x1.48dd2597d7d62p-53,"
        "-0x1.ff46b2898a9efp-51,0x1.174fba8afb147p-51,-0x1.0000000000000p+0")[0], "range", 1),
]


def test_euler_lock_cutoffs(target):
    checks.check_euler_defects(
        lib.snippet, lib._convention(), lambda *a: run_quietly(NAME, *a),
        lambda sources: programs_output(sources, flags=("-W", "ignore")), EULER_DEFECTS)


@pytest.mark.parametrize("op, zero", [("to_euler_zyx", 2), ("to_euler_xyz", 2),
                                      ("to_euler_yxz", 2), ("to_euler_zyz", 0)])
def test_euler_angles_at_the_lock_are_the_documented_choice(target, op, zero):
    # tr2rpy: "we arbitrarily set θ_R = 0" (roll, γ after the reversal); tr2eul: "we
    # arbitrarily set φ = 0" (α). The two differ, so the target declares euler_lock=any.
    checks.check_euler_at_lock(lambda *a: run_quietly(NAME, *a), lib._convention(), op, zero)


def test_euler_snippets_compute_what_the_adapter_computes(target):
    keys = sorted(key for key in lib.EXPRESSIONS if "euler" in key[1])
    checks.check_snippets_compute(
        keys, lib._convention(), lambda group, op, point: run_quietly(NAME, group, op, point)[0],
        lambda group, op, rows: lib.snippet(group, op, "float64", checks.hex_rows(rows)),
        lambda sources: programs_output(sources, flags=("-W", "ignore")))
