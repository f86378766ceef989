"""The RoMa adapter (opt-in .venvs/torch): conventions, a standard run, derivatives, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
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
from verify.targets.libs import roma_lib as lib
from verify.targets.libs.conformance import check_conventions

NAME = "roma"


@pytest.fixture(scope="module")
def python():
    try:
        t = lib.target()
    except LibraryNotInstalled:
        pytest.skip("roma not installed: make torch")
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
    assert t.version == "1.8.0"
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
    wrapper = tmp_path_factory.mktemp("torch") / "python"
    wrapper.write_text(f'#!/bin/sh\nexec "{python}" "$@"\n')
    wrapper.chmod(0o755)
    return autodiff.check(NAME, python=str(wrapper))


def test_quaternion_and_log_derivatives_are_accurate(derivatives):
    cells = [c for c in derivatives.cells if (c.group, c.op) != ("SO3", "exp")]
    assert {(c.group, c.op) for c in cells} == {("SO3", "log"), ("S3", "exp"), ("S3", "log")}
    assert not any(c.failed for c in cells), autodiff.table(derivatives)


def test_rotvec_to_rotmat_derivative_cancels_for_small_angles(derivatives):
    # Rodrigues' formula in the unit axis φ/θ: its autograd derivative loses digits at 1e-6
    cell = derivatives.cell("SO3", "exp", "float64", "1e-6")
    assert cell.failed and cell.max_eps > 1e4, autodiff.table(derivatives)
    assert not derivatives.cell("SO3", "exp", "float64", "generic").failed
