"""The transforms3d adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference (or exact arithmetic)."""

from __future__ import annotations

import sys
from fractions import Fraction
from functools import partial

import numpy as np
import pytest

try:
    import transforms3d  # noqa: F401
except ImportError:
    pytest.skip("transforms3d not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import hex_rows, normwise_eps, programs_output, run_quietly
from verdict_agreement import assert_gate_and_report_agree

from reference.conventions import Convention
from reference.precise import evaluate
from verify import runner
from verify.targets.libs import transforms3d_lib

CONVENTION = Convention(euler_lock="first_zero")  # wxyz, the default; mat2euler's lock

_run = partial(run_quietly, "transforms3d")
_programs_output = partial(programs_output, flags=("-W", "ignore"))


def _snippet(group, op, inputs):
    return transforms3d_lib.snippet(group, op, "float64", hex_rows(inputs))


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("transforms3d")


def test_target_metadata():
    checks.check_target_metadata("transforms3d", "0.4.2", CONVENTION, transforms3d_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run("transforms3d", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(transforms3d_lib.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None, cr.result.name
        for s in cr.result.summaries:
            # The only failures: SO(3) Exp's NaN where the axis normalisation divides 0 by 0
            # (θ = 0) or underflows (subnormal and the smallest tiny rotation vectors).
            if (cr.case.group, cr.case.op) == ("SO3", "exp") and s.regime in (
                    "zero", "subnormal", "tiny"):
                assert set(s.failure_reasons) <= {"nan"}, s.failure_reasons
            else:
                assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
    assert_gate_and_report_agree(run, "transforms3d")


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(transforms3d_lib.EXPRESSIONS), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, _programs_output,
        equal_nan=True)


def test_quaternion_log_returns_zero_for_small_rotations():
    # qlog takes the angle as arccos(w/‖q‖): for θ = 2·2⁻⁴⁰·… the scalar part rounds to 1
    # and the rotation vector comes back 0, all digits lost.
    q = np.array([[1.0, float.fromhex("-0x1.26a7b782dd47ep-41"), 0.0, 0.0]])
    truth = evaluate("S3", "log", [q], CONVENTION)
    got = _run("S3", "log", [q])
    assert np.all(got == 0) and np.any(truth.rounded != 0)
    assert normwise_eps(got, truth) > 1e15
    (again,) = _programs_output([_snippet("S3", "log", q)])
    assert np.array_equal(again, got[0])


def test_quaternion_log_is_inaccurate_at_moderate_angles():
    # θ ≈ 0.03: arccos near 1 amplifies the rounding of w by 1/θ; measured > 1000 eps, while the
    # reference's own condition number there is below 300.
    q = np.array([[float.fromhex("0x1.fffe590d69497p-1"), float.fromhex("-0x1.be88aa268fba2p-9"),
                   float.fromhex("-0x1.e32e3f5ec8492p-9"), float.fromhex("0x1.ef5555d0c5d7ep-14")]])
    truth = evaluate("S3", "log", [q], CONVENTION)
    assert normwise_eps(_run("S3", "log", [q]), truth) > 1000


def test_axis_normalisation_underflows_to_nan():
    from transforms3d.axangles import axangle2mat

    # A tiny rotation vector: SO(3) Exp is I + [φ]× to double precision, transforms3d gives NaN.
    phi = np.array([[float.fromhex(h) for h in
                     ("-0x1.78a9d6099ae8fp-998", "-0x1.005a184e90c30p-997",
                      "-0x1.6248d8e7a8e7fp-997")]])
    truth = evaluate("SO3", "exp", [phi], CONVENTION)
    assert np.all(np.isfinite(truth.rounded))
    assert np.all(np.isnan(_run("SO3", "exp", [phi])))
    # The same holds for any axis of tiny length with a normal angle: the axis e_x·2⁻⁷⁰⁰ is a
    # valid direction, and the rotation by 0.5 about e_x is finite (the reference's value).
    axis = np.array([[0.5, 0.0, 0.0]])
    want = evaluate("SO3", "exp", [axis], CONVENTION)
    # (With numpy floats x/0 gives inf and NaN; with Python floats, ZeroDivisionError.)
    with np.errstate(all="ignore"):
        assert not np.any(np.isfinite(axangle2mat(np.array([2.0**-700, 0.0, 0.0]), 0.5)))
    with pytest.raises(ZeroDivisionError):
        axangle2mat([2.0**-700, 0.0, 0.0], 0.5)
    assert normwise_eps(axangle2mat([1.0, 0.0, 0.0], 0.5).reshape(1, 9), want) < 4


def test_qinverse_is_wrong_for_non_unit_quaternions():
    from transforms3d.quaternions import qinverse, qmult

    # q⁻¹ = conj(q)/‖q‖², exactly [1, −1, −1, −1]/4 for q = [1, 1, 1, 1] (computed with
    # fractions, not the library); transforms3d 0.4.2 divides by ‖q‖ instead.
    q = [1.0, 1.0, 1.0, 1.0]
    norm2 = sum(Fraction(x) ** 2 for x in q)
    exact = [float(Fraction(x) * s / norm2) for x, s in zip(q, (1, -1, -1, -1))]
    assert exact == [0.25, -0.25, -0.25, -0.25]
    got = qinverse(q)
    assert not np.array_equal(got, exact)
    assert np.array_equal(got, [0.5, -0.5, -0.5, -0.5])
    assert not np.allclose(qmult(q, got), [1.0, 0.0, 0.0, 0.0])


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        transforms3d_lib.snippet, ("SO3", "compose"), [["0x0p+0"] * 9] * 2, ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "transforms3d", None)
    with pytest.raises(LibraryNotInstalled, match=r"transforms3d==0\.4\.2.*make setup"):
        transforms3d_lib.target()


# Euler angles. mat2euler takes the lock branch where cy = ‖(M[i, i], M[j, i])‖ ≤ 4 eps
# (_EPS4), β within about 4 eps of the lock, and drops the rest of the rotation there: a few
# eps (6.4 at the quick gate's worst input, κ 1; the exemplary stays within 2), a small
# cut-off, not a lost digit count.
EULER_DEFECTS = [
    ("to_euler_xyz", (
        "-0x1.007ae61abd76bp-51,-0x1.4bb4b75130bfbp-51,-0x1.0000000000000p+0,"
        "-0x1.9dbfb20ea00b0p-2,0x1.d4584dd1ba28ap-1,-0x1.8f95a06d1594ep-52,"
        "0x1.d4584dd1ba28ap-1,0x1.9dbfb20ea00b0p-2,-0x1.70a34e01dfca1p-51").split(","),
     "rebuild", 5),
]


def test_euler_lock_branch_cuts_off_within_four_eps_of_the_lock():
    checks.check_euler_defects(transforms3d_lib.snippet, CONVENTION, _run, _programs_output,
                               EULER_DEFECTS)


@pytest.mark.parametrize("op", ["to_euler_zyx", "to_euler_zxz"])
def test_euler_angles_at_the_lock_set_the_first_angle_to_zero(op):
    checks.check_euler_at_lock(_run, CONVENTION, op, zero=0)


@pytest.mark.parametrize("seq", transforms3d_lib.NEGATED_BETA)
def test_mat2euler_of_odd_proper_sequences_is_outside_the_canonical_range(seq):
    # Why to_euler of xzx, yxy, zyz is not offered: at the reference's rotation of angles
    # (0.4, 1.1, −0.7), whose β is in [0, π], mat2euler returns a β in [−π, 0] (the same
    # rotation, in another range).
    from transforms3d.euler import euler2mat, mat2euler

    angles = np.array([[0.4, 1.1, -0.7]])
    R = evaluate("SO3", f"from_euler_{seq}", [angles], CONVENTION).rounded
    assert normwise_eps(euler2mat(*angles[0], axes=f"r{seq}").reshape(1, 9),
                        evaluate("SO3", f"from_euler_{seq}", [angles], CONVENTION)) < 4
    alpha, beta, gamma = mat2euler(R[0].reshape(3, 3), axes=f"r{seq}")
    assert -np.pi <= beta < 0
    assert ("SO3", f"to_euler_{seq}") not in transforms3d_lib.EXPRESSIONS
