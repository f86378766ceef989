"""The sophuspy adapter (own venv, numpy 1.26): conventions, a standard run, the defects found.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
``.venvs/sophuspy/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

import subprocess
from functools import partial

import lib_checks as checks
import numpy as np
import pytest
from lib_checks import element, error_eps, snippet_output

from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import sophuspy_lib as lib

NAME = "sophuspy"
PI = float(np.pi)


@pytest.fixture(scope="module")
def python():
    try:
        t = lib.target()
    except LibraryNotInstalled:
        pytest.skip("sophuspy not installed: make setup")
    if t.python is None:  # this interpreter is the adapter's own environment
        import sys

        return sys.executable
    return t.python


_snippet_output = partial(snippet_output, lib)
_error_eps = partial(error_eps, lib)
_element = partial(element, lib)


def test_target_names_its_own_interpreter(python):
    t = lib.target()
    assert t.version == "1.2.0"
    done = subprocess.run([python, "-c", "import numpy; print(numpy.__version__)"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("1."), done.stdout + done.stderr


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run_shapes(NAME, lib.EXPRESSIONS)


def test_se3_exp_cancels_in_one_minus_cos_for_small_angles(python):
    # V = I + (1 − cos θ)/θ² ω^ + …: 1 − cos θ rounds to 0 for θ ≲ 1e-8, so V loses ½ ω^
    tau = np.array([1.0, 2.0, 3.0, 6e-9, 8e-9, 0.0])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) > 1e6


def test_se3_exp_below_1e_10_takes_v_equal_to_r(python):
    # θ < 1e-10: "V = so3.matrix(); // Note: That is an accurate expansion!" — but V = I + ½ω^
    # + …, R = I + ω^ + …: the ω^ ρ term is twice what it should be (relative error θ/2·…)
    tau = np.array([1.0, 2.0, 3.0, 3e-11, 4e-11, 0.0])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) > 1e4


def test_se2_log_cancels_in_cos_minus_one_for_small_angles(python):
    # θ/2 · sin θ / (cos θ − 1) is formed from the stored unit complex number: cos θ − 1 loses
    # digits as θ → 0 until the Taylor branch at |cos θ − 1| < 1e-10
    X = _element("SE2", [1.0, 2.0, 1e-4])
    got = _snippet_output(python, "SE2", "log", [X])
    assert _error_eps("SE2", "log", [X], got) > 1e6


def test_so3_log_returns_pi_within_1e_10_of_the_cut(python):
    # |w| < 1e-10 → 2 atan(n/w)/n is replaced by ±π/n: θ = π exactly for π − 2e-10 < θ < π
    R = _element("SO3", [0.0, PI - 1e-10, 0.0])
    got = _snippet_output(python, "SO3", "log", [R])
    assert abs(np.linalg.norm(got) - PI) < 1e-15  # π, not π − 1e-10
    assert _error_eps("SO3", "log", [R], got) > 1e4


def test_so3_log_is_accurate_at_a_generic_angle(python):
    R = _element("SO3", [0.3, -0.4, 1.2])  # the control for the defects above
    got = _snippet_output(python, "SO3", "log", [R])
    assert _error_eps("SO3", "log", [R], got) < 16
