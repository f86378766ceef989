"""The lielab adapter: declared conventions, a standard run, and the defects found.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) in a
fresh interpreter, so they also prove each reproducer reproduces.
"""

from __future__ import annotations

import sys
from functools import partial

import lib_checks as checks
import numpy as np
import pytest
from lib_checks import element, error_eps, snippet_output

from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs import lielab_lib as lib

NAME = "lielab"
PI = float(np.pi)


@pytest.fixture(scope="module")
def target():
    try:
        return lib.target()
    except LibraryNotInstalled:
        pytest.skip("lielab not installed: make setup")


_snippet_output = partial(snippet_output, lib, sys.executable)
_error_eps = partial(error_eps, lib)
_element = partial(element, lib)


def test_declared_conventions_fit(target):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(target):
    checks.check_standard_run_shapes(NAME, lib.EXPRESSIONS)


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
