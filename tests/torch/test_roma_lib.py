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
