"""The pytransform3d adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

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
    checks.check_standard_run("pytransform3d", pytransform3d_lib.EXPRESSIONS)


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
