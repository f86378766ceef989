"""The lielab adapter: declared conventions, a standard run, and the defects found.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) in a
fresh interpreter, so they also prove each reproducer reproduces.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from reference import ops as catalogue
from reference.precise import evaluate
from reference.precise.types import Status
from verify import metrics, runner
from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import lielab_lib as lib
from verify.targets.libs.conformance import check_conventions

NAME = "lielab"
PI = float(np.pi)


@pytest.fixture(scope="module")
def target():
    try:
        return lib.target()
    except LibraryNotInstalled:
        pytest.skip("lielab not installed: make setup")


def _snippet_output(group: str, op: str, inputs: list[np.ndarray]) -> np.ndarray:
    source = lib.snippet(group, op, "float64", [[float(v).hex() for v in x] for x in inputs])
    done = subprocess.run([sys.executable, "-c", source], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return np.array([float.fromhex(h) for h in json.loads(done.stdout.strip().splitlines()[-1])])


def _error_eps(group: str, op: str, inputs: list[np.ndarray], got: np.ndarray) -> float:
    """The harness's normwise error of ``got`` at one point, in eps, against the reference."""
    conv = lib._convention()
    truth = evaluate(group, op, [x[None, :] for x in inputs], conv)
    assert truth.status[0] == Status.CERTIFIED
    e = metrics.measure(group, op, got[None, :], truth.hi, truth.lo, dtype="float64",
                        convention=conv, branch_cut=truth.branch_cut,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0])


def _element(group: str, tangent: list[float]) -> np.ndarray:
    """The correctly rounded reference Exp of ``tangent`` (how the harness builds elements)."""
    return evaluate(group, "exp", [np.array([tangent])], lib._convention()).rounded[0]


def test_declared_conventions_fit(target):
    mismatches = check_conventions(NAME)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_standard_run_produces_outputs_for_every_offered_case(target):
    run = runner.run(NAME, budget="standard", n=16, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(lib.EXPRESSIONS)
    for cr in measured:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name


@pytest.mark.parametrize("delta", [1e-9, 1e-12])
def test_so3_log_near_pi_is_wrong_by_orders_of_magnitude(target, delta):
    # log: θ = acos((tr R − 1)/2), then θ/(2 sin θ)·(R − Rᵀ): near π both factors lose every
    # digit (sin θ ~ δ, R − Rᵀ ~ δ carry absolute rounding errors of eps).
    R = _element("SO3", [PI - delta, 0.0, 0.0])
    got = _snippet_output("SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) > 1e6


def test_se3_log_near_pi_inherits_the_so3_defect(target):
    X = _element("SE3", [0.5, -1.0, 2.0, 0.0, PI - 1e-9, 0.0])
    got = _snippet_output("SE3", "log", [X])
    assert _error_eps("SE3", "log", [X], got) > 1e6


def test_so3_log_is_accurate_at_a_generic_angle(target):
    # the control for the defect above: the same code path is fine well inside (0, π)
    R = _element("SO3", [0.3, -0.4, 1.2])
    got = _snippet_output("SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) < 16
