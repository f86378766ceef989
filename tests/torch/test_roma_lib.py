"""The RoMa adapter (opt-in .venvs/torch): conventions, a standard run, derivatives, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
``.venvs/torch/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

from functools import partial

import adapter_checks as checks
import numpy as np
import pytest

from verify import autodiff
from verify.targets.libs import roma_lib as lib

NAME = "roma"

python = checks.python_fixture(lib, "roma not installed: make torch")
_snippet_output = partial(checks.snippet_output, lib)
_error_eps = partial(checks.error_eps, lib)
_element = partial(checks.element, lib)


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version == "1.8.0"
    checks.check_torch_runs(python)


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


def test_rotvec_to_rotmat_is_first_order_below_1e_6(python):
    # rotvec_to_rotmat(epsilon=1e-6) returns I + φ^ for θ < 1e-6, dropping the ½ φ^² term:
    # relative error θ²/2, about 1800 eps at θ = 9e-7
    phi = np.array([3e-7, -6e-7, 6e-7])
    got = _snippet_output(python, "SO3", "exp", [phi])
    assert _error_eps("SO3", "exp", [phi], got) > 500
    control = np.array([3e-6, -6e-6, 6e-6])  # Rodrigues' formula, just above the switch
    assert _error_eps("SO3", "exp", [control],
                      _snippet_output(python, "SO3", "exp", [control])) < 8


@pytest.fixture(scope="module")
def derivatives(python, tmp_path_factory):
    """``verify.autodiff`` on every offered exp/log, the target run in .venvs/torch.

    The interpreter is named through a one-line exec wrapper: both venvs' ``bin/python`` are
    symlinks to one base interpreter, so by real path they would look like this one."""
    return autodiff.check(NAME, python=checks.exec_wrapper(python, tmp_path_factory))


def test_quaternion_and_log_derivatives_are_accurate(derivatives):
    cells = [c for c in derivatives.cells if (c.group, c.op) != ("SO3", "exp")]
    assert {(c.group, c.op) for c in cells} == {("SO3", "log"), ("S3", "exp"), ("S3", "log")}
    assert not any(c.failed for c in cells), autodiff.table(derivatives)


def test_rotvec_to_rotmat_derivative_cancels_for_small_angles(derivatives):
    # Rodrigues' formula in the unit axis φ/θ: its autograd derivative loses digits at 1e-6
    cell = derivatives.cell("SO3", "exp", "float64", "1e-6")
    assert cell.failed and cell.max_eps > 1e4, autodiff.table(derivatives)
    assert not derivatives.cell("SO3", "exp", "float64", "generic").failed


NEW_OPS = sorted(k for k in lib.EXPRESSIONS if k[1] in ("interpolate", "slerp")
                 or k[1].startswith(("from_euler_", "to_euler_")))


def test_snippets_of_interpolation_and_euler_angles_compute_what_the_worker_computes(python):
    assert len(NEW_OPS) == 3 + 24
    checks.check_snippets_compute(lib, NAME, python, NEW_OPS)


@pytest.mark.parametrize("seq, lock", [("zyx", np.pi / 2), ("zxz", 0.0)])
def test_to_euler_treats_beta_within_1e_7_of_the_lock_as_locked(python, seq, lock):
    # unitquat_to_euler (adapted from scipy) takes β within epsilon = 1e-7 of the lock as
    # locked: γ = 0 and α = 2·atan2 of the half sum, dropping a rotation of about β's
    # distance to the lock, where the reference's rotation is perfectly conditioned (κ = 1)
    op = f"to_euler_{seq}"
    for delta, low, high in ((9e-8, 1e8, 1e9), (3e-8, 3e7, 1e8)):
        beta = lock - delta if lock else delta
        R = checks.euler_rotations(lib, seq, [[0.7, beta, -0.4]])[0]
        got = _snippet_output(python, "SO3", op, [R])
        assert got[2] == 0
        assert low < _error_eps("SO3", op, [R], got) < high
        assert np.array_equal(got, checks.worker_rows(NAME, "SO3", op, [R[None]])[0])
    # 1e-6 from the lock, outside the window: the decomposition is right
    R = checks.euler_rotations(lib, seq, [[0.7, lock - 1e-6 if lock else 1e-6, -0.4]])[0]
    assert _error_eps("SO3", op, [R], _snippet_output(python, "SO3", op, [R])) < 4


@pytest.mark.parametrize("op", ["to_euler_zyx", "to_euler_xzx"])
def test_to_euler_at_the_lock_sets_the_third_angle_to_zero(python, op):
    checks.check_euler_at_lock(lib, NAME, op, zero=2)


def test_slerp_of_nearly_antipodal_quaternions_loses_more_than_kappa(python):
    # shortest_arc=False keeps q1 ≈ −q0; sin Ω is the norm of the rejection q1 − (q0·q1) q0,
    # which cancels to ~1e-11 with an absolute error of eps: the weights sin((1 − t)Ω)/sin Ω and
    # sin(tΩ)/sin Ω come out wrong and the result is O(1) off, 7e3 times what κ (3e11) allows
    q0, q1, t = ([float.fromhex(h) for h in row.split(",")] for row in (
        "-0x1.fffffffe9dd97p-1,-0x1.0337fef0e544cp-30,-0x1.1ac6a0af0cf32p-29,"
        "-0x1.2d1a2a9466741p-16",
        "0x1.fffffffe9dd97p-1,0x1.0337fef0e2ac9p-30,0x1.1ac69f94aa8ffp-29,0x1.2d1a2a945eb2cp-16",
        "0x1.4c3eab215bdd9p-1"))
    inputs = [np.array(q0), np.array(q1), np.array(t)]
    got = _snippet_output(python, "S3", "slerp", inputs)
    kappa = checks.kappa(lib, "S3", "slerp", inputs)
    assert kappa > 1e11
    assert _error_eps("S3", "slerp", inputs, got) > 1e3 * kappa
    assert np.array_equal(got, checks.worker_rows(NAME, "S3", "slerp",
                                                  [x[None] for x in inputs])[0])
    # 1e-6 from antipodal the error is what κ (1.3e6) allows
    a = _element("S3", [0.3, -0.4, 1.2])
    b = -_element("S3", [0.3, -0.4, 1.2 + 1e-6])
    inputs = [a, b, np.array([0.25])]
    kappa = checks.kappa(lib, "S3", "slerp", inputs)
    assert _error_eps("S3", "slerp", inputs,
                      _snippet_output(python, "S3", "slerp", inputs)) < 4 * kappa


@pytest.mark.parametrize("op, matrix", [
    ("to_euler_zyz", "-0x1.f84c020000000p-2,0x1.bd9b440000000p-1,0x0.0p+0,-0x1.bd9b440000000p-1,"
                     "-0x1.f84c020000000p-2,0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0"),
    ("to_euler_xzx", "-0x1.837d1e0000000p-2,-0x1.540c6a0000000p-1,0x1.4a1cc00000000p-1,"
                     "-0x1.cf3eac0000000p-1,0x1.e4b3060000000p-4,-0x1.a2f0500000000p-2,"
                     "0x1.903a2e0000000p-3,-0x1.79f12a0000000p-1,-0x1.4a98160000000p-1"),
])
def test_float32_to_euler_rebuilds_a_little_past_4_eps(python, op, matrix):
    # float32: the matrix -> quaternion -> angles chain (and the wrap) keeps the rebuilt
    # rotation within 8 eps but past 4 eps, where the quick check flags it (its worst inputs:
    # exactly at the lock of zyz, a generic xzx rotation)
    R = np.array([float.fromhex(h) for h in matrix.split(",")])
    got = _snippet_output(python, "SO3", op, [R], dtype="float32")
    assert 4 < _error_eps("SO3", op, [R], got, dtype="float32") < 8
    assert np.array_equal(got, checks.worker_rows(NAME, "SO3", op, [R[None]], "float32")[0])


def test_float32_slerp_of_nearly_antipodal_quaternions_loses_more_than_kappa(python):
    # the same cancellation in sin Ω in float32 (the quick check's worst input: 219·κ)
    q0, q1, t = ([float.fromhex(h) for h in row.split(",")] for row in (
        "-0x1.fffff80000000p-1,-0x1.0337fa0000000p-30,-0x1.1ac69c0000000p-29,"
        "-0x1.7555dc0000000p-11",
        "0x1.fffff80000000p-1,0x1.1454940000000p-30,0x1.80508c0000000p-24,0x1.755a200000000p-11",
        "0x1.4c3eac0000000p-1"))
    inputs = [np.array(q0), np.array(q1), np.array(t)]
    got = _snippet_output(python, "S3", "slerp", inputs, dtype="float32")
    kappa = checks.kappa(lib, "S3", "slerp", inputs)
    assert _error_eps("S3", "slerp", inputs, got, dtype="float32") > 50 * kappa
    assert np.array_equal(got, checks.worker_rows(NAME, "S3", "slerp",
                                                  [x[None] for x in inputs], "float32")[0])
