"""The liecasadi adapter: declared conventions, a small standard run, the reproducer programs,
and the defects found, each measured against the reference (never against the library)."""

from __future__ import annotations

import sys
from functools import partial

import numpy as np
import pytest

try:
    import casadi  # noqa: F401
    import liecasadi  # noqa: F401
except ImportError:
    pytest.skip("liecasadi not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import condition_number, hex_rows, normwise_eps, programs_output, run_quietly

from reference.conventions import Convention
from reference.precise import evaluate
from verify.targets.libs import liecasadi_lib

CONVENTION = Convention(tangent_order="rho_phi", quaternion_order="xyzw",
                        rotation_form="quaternion")

_run = partial(run_quietly, "liecasadi")


def _snippet(group, op, inputs):
    return liecasadi_lib.snippet(group, op, "float64", hex_rows(inputs))


def _measured(group, op, x):
    """liecasadi's output at the one point ``x``, its error in eps and the reference's condition
    number there; the snippet is checked to print the same output."""
    truth = evaluate(group, op, [x], CONVENTION)
    got = _run(group, op, [x])
    (again,) = programs_output([_snippet(group, op, x)])
    assert np.array_equal(again, got[0], equal_nan=True)
    return got, normwise_eps(got, truth), condition_number(group, op, x, convention=CONVENTION)


def _exp(group, tangent):
    """The correctly rounded reference Exp of ``tangent``: how the harness builds elements."""
    return evaluate(group, "exp", [np.array([tangent])], CONVENTION).rounded


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("liecasadi")


def test_target_metadata():
    checks.check_target_metadata("liecasadi", "0.0.7", CONVENTION, liecasadi_lib.EXPRESSIONS)


def test_standard_run_measures_every_offered_case():
    checks.check_standard_run_shapes("liecasadi", liecasadi_lib.EXPRESSIONS)


# Sampling these two cases in this convention takes 10-30 s each (verify.sampling.inputs):
# their snippets are checked at fixed points instead.
_SLOW_TO_SAMPLE = {("S3", "act"), ("SE3", "compose")}


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(set(liecasadi_lib.EXPRESSIONS) - _SLOW_TO_SAMPLE), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, programs_output)


def test_snippets_compute_what_the_adapter_computes_at_fixed_points():
    points = {
        ("S3", "act"): [_exp("S3", [0.3, -0.4, 1.2]), np.array([[1.5, -2.0, 0.25]])],
        ("SE3", "compose"): [_exp("SE3", [1.0, 2.0, 3.0, 0.3, -0.4, 1.2]),
                             _exp("SE3", [-0.5, 0.7, 2.0, 1.1, 0.2, -0.6])],
    }
    assert set(points) == _SLOW_TO_SAMPLE
    keys = sorted(points)
    printed = programs_output([_snippet(g, op, [x[0] for x in points[(g, op)]]) for g, op in keys])
    for (group, op), got in zip(keys, printed):
        assert np.array_equal(got, _run(group, op, points[(group, op)])[0]), f"{group}.{op}"


def test_so3_log_of_a_tiny_rotation_is_zero():
    # from_matrix takes qx = ½ sign(R₂₁ − R₁₂) √(R₀₀ − R₁₁ − R₂₂ + 1): for θ = 3.7e-11 the
    # diagonal rounds to 1 and the square root is of 0, so q = (0, 0, 0, 1) and Log is 0, a
    # 100 % error where κ is 2.
    R = _exp("SO3", [1e-11, 2e-11, -3e-11])
    got, error, kappa = _measured("SO3", "log", R)
    assert np.all(got == 0)
    assert kappa <= 2
    assert error > 1e15, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_so3_to_quaternion_loses_half_the_digits_at_small_angles():
    # The same square roots of cancelling sums: at θ = 3.7e-5 the vector part carries an absolute
    # error ~ √eps·θ; 3500 eps in the quaternion, whose κ is 4e-5; SO(3) Log through it 1.9e8 eps.
    R = _exp("SO3", [1e-5, 2e-5, -3e-5])
    _, error, kappa = _measured("SO3", "to_quaternion", R)
    assert kappa < 1e-4
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"
    _, error, kappa = _measured("SO3", "log", R)
    assert kappa <= 2
    assert error > 1e7, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_se3_exp_cancels_in_one_minus_cos_at_small_angles():
    # V = I + (1 − cos θ)/θ [u]× + …, 1 − cos θ as written: at θ = 2.2e-5 it keeps a few digits;
    # 3200 eps where κ is 1.
    x = np.array([[1.0, 2.0, 3.0, 1e-5, 2e-5, 0.0]])
    _, error, kappa = _measured("SE3", "exp", x)
    assert kappa < 2
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_se3_log_cancels_in_one_minus_cos_at_small_angles():
    # log inverts the same V (cs.inv): 3300 eps at θ = 2.2e-5 where κ is 1.
    X = _exp("SE3", [1.0, 2.0, 3.0, 1e-5, 2e-5, 0.0])
    _, error, kappa = _measured("SE3", "log", X)
    assert kappa < 2
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_s3_log_underflows_for_a_subnormal_vector_part():
    # 2 v atan2(n, w) / n with n = ‖v + eps‖ ≈ √3 eps: v · atan2(n, w) underflows before the
    # division, so Log of q = (3e-310, 0, 0, 1) is 0, where the reference's is 6e-310.
    x = np.array([[3e-310, 0.0, 0.0, 1.0]])
    truth = evaluate("S3", "log", [x], CONVENTION)
    assert truth.rounded[0, 0] == 6e-310
    got = _run("S3", "log", [x])
    assert np.all(got == 0)
    (again,) = programs_output([_snippet("S3", "log", x)])
    assert np.array_equal(again, got[0])


def test_s3_log_takes_the_other_branch_for_negative_w():
    # θ/2 = atan2(‖v‖, w) ∈ [0, π]: for w < 0 it returns the S³ log of q itself, ‖φ‖ > π, not
    # the catalogue's w ≥ 0 representative: φ(1 − 2π/θ) with φ the reference's.
    q = -_exp("S3", [0.0, 0.0, 3.0])
    phi = evaluate("S3", "log", [q], CONVENTION).rounded
    got = _run("S3", "log", [q])
    assert np.linalg.norm(got) > np.pi
    assert np.allclose(got, phi * (1 - 2 * np.pi / np.linalg.norm(phi)), rtol=0, atol=1e-14)


def test_so3_exp_is_accurate_at_a_generic_angle():
    _, error, kappa = _measured("SO3", "exp", np.array([[0.3, -0.4, 1.2]]))  # the control
    assert error < 4 * max(kappa, 1)


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        liecasadi_lib.snippet, ("SE3", "act"), [["0x0p+0"] * 7, ["0x0p+0"] * 3], ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "liecasadi", None)
    with pytest.raises(LibraryNotInstalled, match=r"liecasadi==0\.0\.7.*make setup"):
        liecasadi_lib.target()
