"""The kornia adapters (opt-in .venvs/torch): conventions, standard runs, derivatives.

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
from verify.targets.libs import kornia_lib as lib

NAME = "kornia"

python = checks.python_fixture(lib, "kornia not installed: make torch")
_snippet_output = partial(checks.snippet_output, lib, target=NAME)
_error_eps = partial(checks.error_eps, lib)
_element = partial(checks.element, lib)


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version == "0.9.0"
    checks.check_torch_runs(python)


@pytest.mark.parametrize("name", ["kornia", "kornia-conversions"])
def test_declared_conventions_fit(python, name):
    checks.check_declared_conventions_fit(name)


@pytest.mark.parametrize("name, expressions", [("kornia", lib.EXPRESSIONS),
                                               ("kornia-conversions", lib.CONVERSIONS)])
def test_standard_run_produces_outputs_for_every_offered_case(python, name, expressions):
    checks.check_standard_run(name, expressions)


@pytest.fixture(scope="module")
def wrapper(python, tmp_path_factory):
    """The torch interpreter named through a one-line exec wrapper, for ``verify.autodiff``:
    both venvs' ``bin/python`` are symlinks to one base interpreter, so by real path they
    would look like this one and the target would not be run in .venvs/torch."""
    return checks.exec_wrapper(python, tmp_path_factory)


def test_liegroup_derivatives_are_accurate(wrapper):
    result = autodiff.check("kornia", groups=["SO3", "SE3"], dtypes=["float64"], python=wrapper)
    assert result.cells and not result.failed, autodiff.table(result)
    assert max(c.max_eps for c in result.cells) < 16, autodiff.table(result)


def test_conversion_derivatives_are_accurate_but_at_the_taylor_branch(wrapper):
    result = autodiff.check("kornia-conversions", python=wrapper)
    branch = [c for c in result.cells if (c.group, c.op, c.point_class) == ("SO3", "exp", "1e-3")]
    others = [c for c in result.cells if c not in branch]
    assert others and not any(c.failed for c in others), autodiff.table(result)
    # axis_angle_to_rotation_matrix keeps its coefficients' series to θ² for θ ≤ 1e-3: the
    # value is exact to rounding there, its derivative off by ~θ³/30 (about 110 eps at 1e-3)
    assert branch and all(c.failed and c.max_eps < 1e3 for c in branch), autodiff.table(result)


def test_so3_log_is_accurate_at_tiny_angles_and_near_pi(python):
    # the atan2 form of quaternion_to_axis_angle (So3.log): no acos, no 1/sin θ
    for phi in ([1e-9, -2e-9, 2e-9], [0.0, np.pi - 1e-9, 0.0]):
        R = _element("SO3", phi)
        assert _error_eps("SO3", "log", [R], _snippet_output(python, "SO3", "log", [R])) < 8


def test_snippets_of_interpolation_and_euler_angles_compute_what_the_worker_computes(python):
    checks.check_snippets_compute(lib, "kornia", python, [("S3", "interpolate")],
                                  target="kornia")
    checks.check_snippets_compute(lib, "kornia-conversions", python,
                                  [("SO3", "from_euler_zyx"), ("SO3", "to_euler_zyx")],
                                  target="kornia-conversions")


def test_to_euler_zyx_at_the_lock_sets_roll_to_zero(python):
    checks.check_euler_at_lock(lib, "kornia-conversions", "to_euler_zyx", zero=2)


def test_to_euler_zyx_takes_the_pitch_from_asin_and_snaps_it_within_3e_8_of_the_lock(python):
    # euler_from_quaternion: pitch = asin(2 (w y − z x)), whose rounding asin amplifies by
    # 1/cos β (about 1e4 eps at 1e-4 from the lock), and where cos β < 2 √eps = 3e-8 the pitch
    # is snapped to π/2 and roll to 0, dropping a rotation of β's distance to the lock; the
    # reference's rotation is perfectly conditioned there (κ = 1)
    op = "to_euler_zyx"
    snippet = partial(checks.snippet_output, lib, target="kornia-conversions")
    for delta, low, high, snapped in ((1e-4, 3e3, 3e4, False), (2e-8, 5e7, 2e8, True)):
        R = checks.euler_rotations(lib, "zyx", [[0.7, np.pi / 2 - delta, -0.4]])[0]
        got = snippet(python, "SO3", op, [R])
        assert (got[1] == np.pi / 2 and got[2] == 0) == snapped, got
        assert low < _error_eps("SO3", op, [R], got) < high
        assert np.array_equal(got, checks.worker_rows("kornia-conversions", "SO3", op,
                                                      [R[None]])[0])
    R = checks.euler_rotations(lib, "zyx", [[0.7, 1.1, -0.4]])[0]  # far from the lock
    assert _error_eps("SO3", op, [R], snippet(python, "SO3", op, [R])) < 4


@pytest.mark.parametrize("matrix, low, high", [
    # cos β ≈ 3.4e-4 < 2 √eps = 6.9e-4 (float32): snapped to the pole
    ("0x1.bd165a0000000p-14,0x1.bc2fea0000000p-1,0x1.fd47ea0000000p-2,-0x1.17dc8a0000000p-12,"
     "-0x1.fd47e80000000p-2,0x1.bc2fea0000000p-1,0x1.fffffe0000000p-1,-0x1.d771920000000p-13,"
     "0x1.76e8920000000p-13", 1e3, 1e4),
    # β ≈ −1.50, cos β ≈ 0.07: asin's 1/cos β
    ("-0x1.8458640000000p-6,-0x1.ff09ec0000000p-1,0x1.cea6360000000p-5,0x1.1c215e0000000p-4,"
     "0x1.c0365a0000000p-5,0x1.fdff760000000p-1,-0x1.fe9f5a0000000p-1,0x1.c303380000000p-6,"
     "0x1.1648f40000000p-4", 8, 64),
])
def test_float32_to_euler_zyx_snaps_and_takes_asin_the_same_way(python, matrix, low, high):
    # the quick check's worst float32 inputs (eps of float32; κ = 1)
    R = np.array([float.fromhex(h) for h in matrix.split(",")])
    snippet = partial(checks.snippet_output, lib, target="kornia-conversions")
    got = snippet(python, "SO3", "to_euler_zyx", [R], dtype="float32")
    assert low < _error_eps("SO3", "to_euler_zyx", [R], got, dtype="float32") < high
    assert np.array_equal(got, checks.worker_rows("kornia-conversions", "SO3", "to_euler_zyx",
                                                  [R[None]], "float32")[0])
