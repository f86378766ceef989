"""The rowan adapter: declared conventions, a small standard run, the reproducer programs, and
the defects found, each measured against the reference."""

from __future__ import annotations

import sys
from functools import partial

import numpy as np
import pytest

try:
    import rowan  # noqa: F401
except ImportError:
    pytest.skip("rowan not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import (
    condition_number,
    hex_row,
    hex_rows,
    normwise_eps,
    programs_output,
    run_quietly,
)

from reference.conventions import Convention
from reference.precise import evaluate
from verify.targets.libs import rowan_lib

CONVENTION = Convention()  # wxyz, the default

_run = partial(run_quietly, "rowan")


def _snippet(group, op, inputs):
    return rowan_lib.snippet(group, op, "float64", hex_rows(inputs))


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("rowan")


def test_target_metadata():
    checks.check_target_metadata("rowan", "1.3.2", CONVENTION, rowan_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    checks.check_standard_run("rowan", rowan_lib.EXPRESSIONS)


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(rowan_lib.EXPRESSIONS), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, programs_output)


def test_exp_drops_the_vector_part_of_rotations_below_2e_8():
    # rowan.exp sets the vector part to 0 where np.isclose(‖v‖, 0), whose default atol is 1e-8:
    # the rotation by θ = 1e-8 (‖v‖ = 5e-9) comes back as the identity, 2.2e7 eps off where
    # S³ Exp is perfectly conditioned.
    x = np.array([[0.0, 0.0, 1e-8]])
    truth = evaluate("S3", "exp", [x], CONVENTION)
    got = _run("S3", "exp", [x])
    assert got.tolist() == [[1.0, 0.0, 0.0, 0.0]]
    assert truth.rounded[0, 3] == pytest.approx(5e-9, rel=1e-12)
    kappa = condition_number("S3", "exp", x, truth)
    error = normwise_eps(got, truth)
    assert kappa < 2
    assert error > 1e7, f"error {error:.3g} eps, κ {kappa:.3g}"
    (again,) = programs_output([_snippet("S3", "exp", x)])
    assert np.array_equal(again, got[0])


def test_log_returns_zero_for_rotations_below_2e_8():
    # rowan.log sets the vector part to 0 where np.isclose(‖v‖, 0): the rotation by
    # θ = 2⁻²⁹ ≈ 1.9e-9 comes back as φ = 0, a 100 % error (4.5e15 eps), where Log's condition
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
    # θ ≈ 0.03: the angle is arccos(w/‖q‖), and arccos near 1 amplifies the rounding of w by
    # 1/θ; measured above 5000 eps, while the reference's condition number there is below 300.
    x = hex_row(["0x1.fffe590d69497p-1", "-0x1.be88aa268fba2p-9", "-0x1.e32e3f5ec8492p-9",
                 "0x1.ef5555d0c5d7ep-14"])
    truth = evaluate("S3", "log", [x], CONVENTION)
    kappa = condition_number("S3", "log", x, truth)
    error = normwise_eps(_run("S3", "log", [x]), truth)
    assert kappa < 300
    assert error > 5000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_from_matrix_returns_either_sign():
    # from_matrix takes the eigenvector that np.linalg.eigh returns, of either sign: at generic
    # points it is ±(the reference's w ≥ 0 quaternion), with w < 0 for a good part of them.
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    s = sample(Case("SO3", "to_quaternion", "float64", CONVENTION), 64, 7)
    R = s.inputs[0][np.flatnonzero(s.regimes == "medium")[:16]]
    q_ref = evaluate("SO3", "to_quaternion", [R], CONVENTION).rounded
    q = _run("SO3", "to_quaternion", [R])
    sign = np.sign(np.sum(q * q_ref, axis=1))[:, None]
    assert np.max(np.abs(q - sign * q_ref)) < 1e-14
    assert 0 < np.sum(q[:, 0] < 0) < len(q)


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        rowan_lib.snippet, ("SO3", "exp"), [["0x0p+0"] * 3], ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "rowan", None)
    with pytest.raises(LibraryNotInstalled, match=r"rowan==1\.3\.2.*make setup"):
        rowan_lib.target()
