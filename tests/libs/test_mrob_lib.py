"""The mrob adapter (own venv, numpy 1.26): conventions, a standard run, the reproducer
programs, the defects found.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
``.venvs/mrob/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

import subprocess
from functools import partial

import lib_checks as checks
import numpy as np
import pytest
from lib_checks import (
    condition_number,
    element,
    error_eps,
    hex_rows,
    programs_output,
    snippet_output,
)

from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import mrob_lib as lib
from verify.worker.client import WorkerClient

NAME = "mrob"
PI = float(np.pi)


@pytest.fixture(scope="module")
def python():
    try:
        t = lib.target()
    except LibraryNotInstalled:
        pytest.skip("mrob not installed: make setup (it needs .venvs/mrob)")
    if t.python is None:  # this interpreter is the adapter's own environment
        import sys

        return sys.executable
    return t.python


_snippet_output = partial(snippet_output, lib)
_error_eps = partial(error_eps, lib)
_element = partial(element, lib)


def _kappa(group, op, x):
    return condition_number(group, op, x[None, :], convention=lib._convention())


def test_target_names_its_own_interpreter(python):
    t = lib.target()
    assert t.version == "0.0.17"
    assert t.dtypes == ("float64",)
    done = subprocess.run([python, "-c", "import numpy; print(numpy.__version__)"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("1."), done.stdout + done.stderr


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run_shapes(NAME, lib.EXPRESSIONS)


def _worker_row(worker, group, op, point):
    res = worker.call(group, op, list(point), "float64")
    assert res.ok, f"{group}.{op}: {res.kind}: {res.failure}"
    return np.asarray(res.output)[0]


def test_snippets_compute_what_the_worker_computes(python):
    with WorkerClient.for_target(NAME, timeout=120) as worker:
        checks.check_snippets_compute(
            sorted(lib.EXPRESSIONS), lib._convention(), partial(_worker_row, worker),
            lambda group, op, rows: lib.snippet(group, op, "float64", hex_rows(rows)),
            partial(programs_output, python=python))


def test_so3_log_snaps_to_pi_within_6e_8_of_the_cut(python):
    # SO3::ln: "M_PI - o < 6e-8 → o = M_PI": the rotation by θ = π − 3e-8 comes back with
    # θ = π exactly, an error of 3e-8/π (1e5 eps and more) where κ is below 1.
    R = _element("SO3", [0.0, PI - 3e-8, 0.0])
    got = _snippet_output(python, "SO3", "log", [R])
    assert np.linalg.norm(got) == PI
    assert _kappa("SO3", "log", R) < 1
    assert _error_eps("SO3", "log", [R], got) > 1e4


def test_so3_log_takes_the_angle_from_acos_near_pi(python):
    # θ = acos((tr R − 1)/2) at an argument near −1 amplifies the trace's rounding by 1/sin θ:
    # 525 eps at θ = π − 9e-5 where κ is 0.55 (1 eps at θ = 3.1).
    u = np.array([0.48, -0.6, 0.64]) / np.linalg.norm([0.48, -0.6, 0.64])
    R = _element("SO3", list(3.1415 * u))
    got = _snippet_output(python, "SO3", "log", [R])
    assert _kappa("SO3", "log", R) < 1
    assert _error_eps("SO3", "log", [R], got) > 100


def test_se3_log_cancels_in_k1_just_above_its_threshold(python):
    # θ = 5.1e-3 > 5e-3: k₁ = (1 − ½ sin θ/((1 − cos θ)/θ))/θ² ≈ 1/12 from a difference of
    # two numbers near 1; 2300 eps where κ is 1.
    X = _element("SE3", [0.003, -0.004, 0.001, 100.0, 2.0, 3.0])
    got = _snippet_output(python, "SE3", "log", [X])
    assert _kappa("SE3", "log", X) < 2
    assert _error_eps("SE3", "log", [X], got) > 1000


def test_se3_exp_cancels_just_above_its_threshold(python):
    # θ = 1.1e-3 > 1e-3: (θ − sin θ)/θ³ and (1 − cos θ)/θ² as written; 139 eps where κ is 0.9
    # (below the threshold, θ = 0.9e-3, the Taylor branch gives 0.14 eps).
    tau = np.array([0.0011, 0.0, 0.0, 1.0, 2.0, 3.0])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _kappa("SE3", "exp", tau) < 1
    assert _error_eps("SE3", "exp", [tau], got) > 50
    tau = np.array([0.0009, 0.0, 0.0, 1.0, 2.0, 3.0])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) < 4


def test_so3_log_is_accurate_at_a_generic_angle(python):
    R = _element("SO3", [0.3, -0.4, 1.2])  # the control for the defects above
    got = _snippet_output(python, "SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) < 4


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        lib.snippet, ("SO3", "act"), [["0x0p+0"] * 9, ["0x0p+0"] * 3], ("SO3", "exp"))
