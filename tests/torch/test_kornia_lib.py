"""The kornia adapters (opt-in .venvs/torch): conventions, standard runs, derivatives.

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
from verify.targets.libs import kornia_lib as lib
from verify.targets.libs.conformance import check_conventions

NAME = "kornia"


@pytest.fixture(scope="module")
def python():
    try:
        t = lib.target()
    except LibraryNotInstalled:
        pytest.skip("kornia not installed: make torch")
    if t.python is None:  # this interpreter is the adapter's own environment
        import sys

        return sys.executable
    return t.python


def _snippet_output(python: str, group: str, op: str, inputs: list[np.ndarray],
                    dtype: str = "float64", target: str = "kornia") -> np.ndarray:
    source = lib.snippet(group, op, dtype, [[float(v).hex() for v in x] for x in inputs],
                         target=target)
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
    assert t.version == "0.9.0"
    done = subprocess.run([python, "-c", "import torch; print(torch.__version__)"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("2."), done.stdout + done.stderr


@pytest.mark.parametrize("name", ["kornia", "kornia-conversions"])
def test_declared_conventions_fit(python, name):
    mismatches = check_conventions(name)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


@pytest.mark.parametrize("name, expressions", [("kornia", lib.EXPRESSIONS),
                                               ("kornia-conversions", lib.CONVERSIONS)])
def test_standard_run_produces_outputs_for_every_offered_case(python, name, expressions):
    run = runner.run(name, budget="standard", n=8, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(expressions)
    assert {cr.case.dtype for cr in measured} == {"float64", "float32"}
    for cr in measured:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name


@pytest.fixture(scope="module")
def wrapper(python, tmp_path_factory):
    """The torch interpreter named through a one-line exec wrapper, for ``verify.autodiff``:
    both venvs' ``bin/python`` are symlinks to one base interpreter, so by real path they
    would look like this one and the target would not be run in .venvs/torch."""
    path = tmp_path_factory.mktemp("torch") / "python"
    path.write_text(f'#!/bin/sh\nexec "{python}" "$@"\n')
    path.chmod(0o755)
    return str(path)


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
