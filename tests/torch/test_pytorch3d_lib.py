"""The PyTorch3D adapter (.venvs/torch, pytorch3d installed by hand): conventions, a run, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
``.venvs/torch/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

from functools import partial

import adapter_checks as checks
import numpy as np
import pytest

from reference.precise import evaluate
from verify import autodiff
from verify.targets.libs import pytorch3d_lib as lib

NAME = "pytorch3d"

python = checks.python_fixture(
    lib, "pytorch3d not installed: not on PyPI for Linux, see envs/torch/pytorch3d.txt")
_snippet_output = partial(checks.snippet_output, lib)
_error_eps = partial(checks.error_eps, lib)
_element = partial(checks.element, lib)


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version.startswith("0.7")
    checks.check_torch_runs(python)


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


@pytest.fixture(scope="module")
def derivatives(python, tmp_path_factory):
    """``verify.autodiff`` on SO(3) in float64, the target run in .venvs/torch (named through
    an exec wrapper: both venvs' ``bin/python`` are symlinks to one base interpreter)."""
    return autodiff.check(NAME, groups=["SO3"], dtypes=["float64"],
                          python=checks.exec_wrapper(python, tmp_path_factory))


def test_so3_exp_derivative_uses_the_clamped_angle(derivatives):
    # so3_exp_map clamps θ² at eps = 1e-4: below θ = 1e-2 the coefficients are those of 1e-2
    cell = derivatives.cell("SO3", "exp", "float64", "1e-3")
    assert cell.failed and cell.max_eps > 1e8, autodiff.table(derivatives)
    assert not derivatives.cell("SO3", "exp", "float64", "generic").failed


def test_so3_log_derivative_is_wrong_near_pi(derivatives):
    cell = derivatives.cell("SO3", "log", "float64", "pi-1e-8")
    assert cell.failed and cell.max_eps * 2.0**-52 > 1.0, autodiff.table(derivatives)


def test_so3_exp_clamps_small_angles(python):
    # rot_angles = clamp(θ², eps = 1e-4).sqrt(): at θ = 3e-3, sin θ/θ and (1 − cos θ)/θ² are
    # evaluated at θ = 1e-2
    phi = np.array([1e-3, -2e-3, 2e-3])
    got = _snippet_output(python, "SO3", "exp", [phi])
    assert _error_eps("SO3", "exp", [phi], got) > 1e7
    control = np.array([0.3, -0.4, 1.2])
    assert _error_eps("SO3", "exp", [control],
                      _snippet_output(python, "SO3", "exp", [control])) < 8


def test_so3_log_clamps_the_cosine(python):
    # cos θ is clamped to [−1 + 1e-4, 1 − 1e-4] before acos: every θ below about 0.014 rad is
    # reported as that angle's rotation vector scale, off by up to 100 %
    R = _element("SO3", [1e-3, -2e-3, 2e-3])
    got = _snippet_output(python, "SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) > 1e10


def test_so3_log_collapses_near_pi(python):
    # near π the clamp and (R − Rᵀ)/(2 sin θ) give a rotation vector of norm ~4e-4, not ~π
    R = _element("SO3", [0.0, np.pi - 1e-6, 0.0])
    got = _snippet_output(python, "SO3", "log", [R])
    assert np.linalg.norm(got) < 1e-2
    assert _error_eps("SO3", "log", [R], got) > 1e15


def test_quaternion_to_axis_angle_is_not_principal_for_negative_w(python):
    # 2 atan2(|v|, w) without choosing w ≥ 0: q and −q give different vectors, one past π
    q = np.array([-0.6, 0.0, 0.8, 0.0])
    got = _snippet_output(python, "S3", "log", [q])
    want = evaluate("S3", "log", [q[None, :]], lib._convention()).rounded[0]
    assert np.linalg.norm(want) <= np.pi < np.linalg.norm(got)
