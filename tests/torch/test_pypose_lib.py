"""The PyPose adapter (opt-in .venvs/torch): conventions, a standard run, derivatives, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (PyPose's public API only) with
``.venvs/torch/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from reference import ops as catalogue
from reference.precise import evaluate
from reference.precise.types import Status
from verify import autodiff, metrics, runner
from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import pypose_lib as lib
from verify.targets.libs.conformance import check_conventions

NAME = "pypose"


@pytest.fixture(scope="module")
def python():
    try:
        t = lib.target()
    except LibraryNotInstalled:
        pytest.skip("pypose not installed: make torch")
    if t.python is None:  # this interpreter is the adapter's own environment
        import sys

        return sys.executable
    return t.python


def _snippet_output(python: str, group: str, op: str, inputs: list[np.ndarray],
                    dtype: str = "float64") -> np.ndarray:
    source = lib.snippet(group, op, dtype, [[float(v).hex() for v in x] for x in inputs])
    done = subprocess.run([python, "-c", source], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return np.array([float.fromhex(h) for h in json.loads(done.stdout.strip().splitlines()[-1])])


def _error_eps(group: str, op: str, inputs: list[np.ndarray], got: np.ndarray,
               dtype: str = "float64") -> float:
    """The harness's normwise error of ``got`` at one point, in eps, against the reference."""
    conv = lib._convention()
    truth = evaluate(group, op, [x[None, :] for x in inputs], conv, dtype=dtype)
    assert truth.status[0] == Status.CERTIFIED
    e = metrics.measure(group, op, got[None, :], truth.hi, truth.lo, dtype=dtype,
                        convention=conv, branch_cut=truth.branch_cut,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0])


def _element(group: str, tangent: list[float]) -> np.ndarray:
    """The correctly rounded reference Exp of ``tangent`` (how the harness builds elements)."""
    return evaluate(group, "exp", [np.array([tangent])], lib._convention()).rounded[0]


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version == "0.9.5"
    done = subprocess.run([python, "-c", "import torch; print(torch.__version__)"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("2."), done.stdout + done.stderr


def test_declared_conventions_fit(python):
    mismatches = check_conventions(NAME)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    run = runner.run(NAME, budget="standard", n=8, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(lib.EXPRESSIONS)
    assert {cr.case.dtype for cr in measured} == {"float64", "float32"}
    for cr in measured:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name


@pytest.fixture(scope="module")
def derivatives(python, tmp_path_factory):
    """``verify.autodiff`` on SO(3), S³ and Sim(3) in float64, the target run in .venvs/torch.

    The interpreter is named through a one-line exec wrapper: both venvs' ``bin/python`` are
    symlinks to one base interpreter, so by real path they would look like this one."""
    wrapper = tmp_path_factory.mktemp("torch") / "python"
    wrapper.write_text(f'#!/bin/sh\nexec "{python}" "$@"\n')
    wrapper.chmod(0o755)
    return autodiff.check(NAME, groups=["SO3", "S3", "Sim3"], dtypes=["float64"],
                          python=str(wrapper))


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
