"""The PyPose adapter (opt-in .venvs/torch): conventions, a standard run, derivatives, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (PyPose's public API only) with
``.venvs/torch/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

from functools import partial

import adapter_checks as checks
import numpy as np
import pytest

from reference.precise import evaluate
from verify import autodiff
from verify.targets.libs import pypose_lib as lib

NAME = "pypose"

python = checks.python_fixture(lib, "pypose not installed: make torch")
_snippet_output = partial(checks.snippet_output, lib)
_error_eps = partial(checks.error_eps, lib)
_element = partial(checks.element, lib)


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version == "0.9.5"
    checks.check_torch_runs(python)


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


@pytest.fixture(scope="module")
def derivatives(python, tmp_path_factory):
    """``verify.autodiff`` on SO(3), S³ and Sim(3) in float64, the target run in .venvs/torch.

    The interpreter is named through a one-line exec wrapper: both venvs' ``bin/python`` are
    symlinks to one base interpreter, so by real path they would look like this one."""
    return autodiff.check(NAME, groups=["SO3", "S3", "Sim3"], dtypes=["float64"],
                          python=checks.exec_wrapper(python, tmp_path_factory))


def test_so3_log_derivative_is_accurate_everywhere(derivatives):
    cells = [c for c in derivatives.cells if (c.group, c.op) == ("SO3", "log")]
    assert cells and not any(c.failed for c in cells), autodiff.table(derivatives)


def test_so3_exp_derivative_cancels_in_jl_for_small_angles(derivatives):
    # so3_Exp.backward multiplies by so3_Jl, whose (1 − cos θ)/θ² is evaluated in closed form
    # for every θ > eps: at θ = 1e-6 it keeps about 4 of 16 digits
    small = derivatives.cell("SO3", "exp", "float64", "1e-6")
    assert small.failed and small.max_eps > 1e4, autodiff.table(derivatives)
    assert not derivatives.cell("SO3", "exp", "float64", "generic").failed


def test_sim3_log_derivative_is_wrong_at_generic_points(derivatives):
    # Sim3_Log.backward (sim3_Jl_inv of the output) is off by about 2 % relative at θ = 0.7
    cell = derivatives.cell("Sim3", "log", "float64", "generic")
    assert cell.failed and cell.max_eps * 2.0**-52 > 1e-3, autodiff.table(derivatives)


def test_s3_exp_autograd_is_a_tangent_space_gradient(derivatives):
    # so3_Exp.backward returns grad[..., :-1] @ Jl: the gradient with respect to the stored
    # quaternion is read as a tangent gradient, so d q / d φ is O(1) off by design
    cell = derivatives.cell("S3", "exp", "float64", "generic")
    assert cell.failed and cell.max_eps * 2.0**-52 > 0.1, autodiff.table(derivatives)


def test_so3_jr_cancels_in_one_minus_cos_for_small_angles(python):
    # Jr = I − (1 − cos θ)/θ² K + (θ − sin θ)/θ³ K² in closed form for every θ > eps
    phi = np.array([1e-6, -2e-6, 2e-6])
    got = _snippet_output(python, "SO3", "jr", [phi])
    assert _error_eps("SO3", "jr", [phi], got) > 1e4
    control = np.array([0.3, -0.4, 1.2])
    assert _error_eps("SO3", "jr", [control], _snippet_output(python, "SO3", "jr", [control])) < 8


def test_se3_exp_cancels_in_jl_for_small_angles(python):
    # t = so3_Jl(φ) ρ with the same closed-form coefficients
    tau = np.array([1.0, 2.0, 3.0, 1e-6, -2e-6, 2e-6])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) > 1e4


def test_sim3_exp_loses_all_digits_as_lambda_goes_to_zero(python):
    # the scale terms of the translation Jacobian switch to their series only at |σ| < eps:
    # at σ = 1e-12 (θ = 1.3) the translation is wrong in the fifth digit
    tau = np.array([1.0, 2.0, 3.0, 0.3, -0.4, 1.2, 1e-12])
    got = _snippet_output(python, "Sim3", "exp", [tau])
    assert _error_eps("Sim3", "exp", [tau], got) > 1e10
    control = np.array([1.0, 2.0, 3.0, 0.3, -0.4, 1.2, 0.5])
    assert _error_eps("Sim3", "exp", [control],
                      _snippet_output(python, "Sim3", "exp", [control])) < 8


def test_sim3_log_cancels_for_small_angles_and_scales(python):
    X = _element("Sim3", [1.0, 2.0, 3.0, 1e-6, -2e-6, 2e-6, 1e-9])
    got = _snippet_output(python, "Sim3", "log", [X])
    assert _error_eps("Sim3", "log", [X], got) > 1e3


NEW_OPS = sorted(k for k in lib.EXPRESSIONS if k[1] == "lplus" or "euler" in k[1])


def test_snippets_of_lplus_and_euler_angles_compute_what_the_worker_computes(python):
    assert len(NEW_OPS) == 4 + 2
    checks.check_snippets_compute(lib, NAME, python, NEW_OPS)


def test_to_euler_zyx_treats_beta_within_0_02_of_the_lock_as_locked(python):
    # LieTensor.euler(eps=2e-4): |sin β| ≥ 1 − 2e-4 (β within about 0.02 rad of π/2) takes
    # roll = 0 and yaw = −2·atan2(x, w), the lock's formula, for rotations that are not
    # locked: the rebuilt rotation is off by about β's distance to the lock (κ = 1)
    op = "to_euler_zyx"
    for delta, low in ((0.019, 1e13), (1e-3, 1e12)):
        R = checks.euler_rotations(lib, "zyx", [[0.7, np.pi / 2 - delta, -0.4]])[0]
        got = _snippet_output(python, "SO3", op, [R])
        assert got[2] == 0
        assert _error_eps("SO3", op, [R], got) > low
        assert np.array_equal(got, checks.worker_rows(NAME, "SO3", op, [R[None]])[0])
    # outside the window the decomposition is right, but for asin's 1/cos β
    R = checks.euler_rotations(lib, "zyx", [[0.7, np.pi / 2 - 0.03, -0.4]])[0]
    assert _error_eps("SO3", op, [R], _snippet_output(python, "SO3", op, [R])) < 64
    R = checks.euler_rotations(lib, "zyx", [[0.7, 1.1, -0.4]])[0]
    assert _error_eps("SO3", op, [R], _snippet_output(python, "SO3", op, [R])) < 4


def test_to_euler_zyx_at_the_lock_takes_the_pitch_from_asin(python):
    # exactly at the lock (R₂₀ = −1) mat2SO3's quaternion gives t2 one ulp below 1, and pitch
    # = asin(t2) is π/2 − 1.5e-8: 6.7e7 eps, though roll is 0 and yaw right (the lock branch)
    R = np.array([float.fromhex(h) for h in (
        "0x0.0p+0,0x1.726fefc5f5025p-2,-0x1.dd52e805603dep-1,0x0.0p+0,"
        "-0x1.dd52e805603dep-1,-0x1.726fefc5f5025p-2,-0x1.0000000000000p+0,0x0.0p+0,"
        "0x0.0p+0").split(",")])
    got = _snippet_output(python, "SO3", "to_euler_zyx", [R])
    want = evaluate("SO3", "to_euler_zyx", [R[None]], lib._convention()).rounded[0]
    assert got[2] == 0 and want[1] == np.pi / 2
    assert 1e-8 < want[1] - got[1] < 2e-8
    assert _error_eps("SO3", "to_euler_zyx", [R], got) > 1e7
    assert np.array_equal(got, checks.worker_rows(NAME, "SO3", "to_euler_zyx", [R[None]])[0])


def test_se3_lplus_inherits_exp_cancellation_for_small_angles(python):
    # Retr is Exp(τ) · X: SE3 Exp's so3_Jl cancels at θ = 1e-6 (above), and so does lplus
    X = _element("SE3", [1.0, 2.0, 3.0, 0.3, -0.4, 1.2])
    tau = np.array([1.0, 2.0, 3.0, 1e-6, -2e-6, 2e-6])
    assert _error_eps("SE3", "lplus", [X, tau],
                      _snippet_output(python, "SE3", "lplus", [X, tau])) > 1e4


def test_sim3_lplus_inherits_exp_at_small_scale_parameter(python):
    X = _element("Sim3", [1.0, 2.0, 3.0, 0.3, -0.4, 1.2, 0.5])
    tau = np.array([1.0, 2.0, 3.0, 0.3, -0.4, 1.2, 1e-12])
    assert _error_eps("Sim3", "lplus", [X, tau],
                      _snippet_output(python, "Sim3", "lplus", [X, tau])) > 1e10
    control = np.array([1.0, 2.0, 3.0, 0.3, -0.4, 1.2, 0.5])
    assert _error_eps("Sim3", "lplus", [X, control],
                      _snippet_output(python, "Sim3", "lplus", [X, control])) < 8


@pytest.mark.parametrize("matrix, low, high", [
    # sin β = 1 − 2.3e-5 > 1 − 2e-4: taken as locked, β 6.8e-3 from the lock
    ("-0x1.f631940000000p-10,0x1.ead3ec0000000p-1,0x1.236af80000000p-2,0x1.ed41460000000p-10,"
     "0x1.236be20000000p-2,-0x1.ead3cc0000000p-1,-0x1.ffff880000000p-1,-0x1.550d5c0000000p-10,"
     "-0x1.33e3900000000p-9", 1e4, 1e5),
    # β ≈ −1.50, cos β ≈ 0.07, outside the window: asin's 1/cos β
    ("-0x1.8458640000000p-6,-0x1.ff09ec0000000p-1,0x1.cea6360000000p-5,0x1.1c215e0000000p-4,"
     "0x1.c0365a0000000p-5,0x1.fdff760000000p-1,-0x1.fe9f5a0000000p-1,0x1.c303380000000p-6,"
     "0x1.1648f40000000p-4", 4, 16),
])
def test_float32_to_euler_zyx_window_and_asin(python, matrix, low, high):
    # the quick check's worst float32 inputs (eps of float32; κ = 1)
    R = np.array([float.fromhex(h) for h in matrix.split(",")])
    got = _snippet_output(python, "SO3", "to_euler_zyx", [R], dtype="float32")
    assert low < _error_eps("SO3", "to_euler_zyx", [R], got, dtype="float32") < high
    assert np.array_equal(got, checks.worker_rows(NAME, "SO3", "to_euler_zyx", [R[None]],
                                                  "float32")[0])


@pytest.mark.parametrize("group, x, tau, factor", [
    # SE3 at θ ≈ 4e-4 (Exp's so3_Jl), Sim3 at σ ≈ 1.5e-7 (Exp's scale terms)
    ("SE3", "0x1.592d440000000p-17,0x1.a3c9680000000p-17,-0x1.0669f00000000p-20,"
            "0x1.0000000000000p+0,-0x1.5978fc0000000p+2,-0x1.26fa640000000p-4,"
            "0x1.065ea40000000p+2",
     "-0x1.fdf8e60000000p+18,0x1.0f10a00000000p+17,0x1.bef3a20000000p+16,0x0.0p+0,0x0.0p+0,"
     "0x1.a955d80000000p-12", 100),
    ("Sim3", "0x1.ee8cb00000000p-9,0x1.63b3ea0000000p-11,0x1.cec65a0000000p-8,"
             "0x1.fffbc40000000p-1,-0x1.d278600000000p-3,-0x1.63a6280000000p+0,"
             "-0x1.e7e6040000000p-1,0x1.00002a0000000p+0",
     "-0x1.6aa0dc0000000p-17,-0x1.dd7b9a0000000p+8,0x1.68ab640000000p-13,-0x1.32a1540000000p-2,"
     "-0x1.fcd9800000000p-3,0x1.5995100000000p-3,0x1.4b3d340000000p-23", 1e5),
])
def test_float32_lplus_inherits_exp(python, group, x, tau, factor):
    # the quick check's worst float32 inputs, each past max(κ, 1)
    inputs = [np.array([float.fromhex(h) for h in v.split(",")]) for v in (x, tau)]
    got = _snippet_output(python, group, "lplus", inputs, dtype="float32")
    kappa = checks.kappa(lib, group, "lplus", inputs)
    assert _error_eps(group, "lplus", inputs, got, dtype="float32") > factor * max(kappa, 1.0)
    assert np.array_equal(got, checks.worker_rows(NAME, group, "lplus", [v[None] for v in inputs],
                                                  "float32")[0])
