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


# Euler angles. to_eulerangles_body<ijk> (SO.cpp) takes β = asin (acos) of the lock entry and
# treats every matrix whose lock entry is within 1e-14 of ±1 as locked ("std::abs(
# this->point(0,2) - 1.0) < 1e-14", then "return {theta1, theta2, 0.0}"): up to δ ≈ 1.41e-7
# from the lock (1 − cos δ < 1e-14) the third angle is dropped with a rotation of about δ.
# Before that, asin/acos of an entry carrying its rounding error loses about eps/δ in β.
@pytest.mark.parametrize("seq, lock", [("zyx", PI / 2), ("zxz", 0.0)])
def test_euler_angles_near_the_lock_lose_digits_then_drop_a_rotation(target, seq, lock):
    op = f"to_euler_{seq}"
    deltas = (1e-2, 1e-6, 1.4e-7)
    betas = [lock - d if lock else d for d in deltas]
    rows = checks.euler_rows(seq, [[0.7, b, -0.4] for b in betas])
    got, truth, rebuild = checks.euler_rebuild_eps(NAME, op, rows)
    assert rebuild[0] < 16, rebuild  # the control, well away from the lock
    assert rebuild[1] > 1e4, rebuild  # asin/acos near ±1: β off by about eps/δ
    assert got[2, 2] == 0 and truth.rounded[2, 2] == pytest.approx(-0.4, abs=1e-9)
    assert rebuild[2] > 1e8, rebuild  # inside the 1e-14 cutoff: γ = 0, a rotation of δ lost
    printed = checks.programs_output(
        [lib.snippet("SO3", op, "float64", checks.hex_rows([r])) for r in rows])
    for row, again in zip(got, printed):
        assert np.array_equal(again, row), (again, row)


@pytest.mark.parametrize("op", ["to_euler_zyx", "to_euler_xzx"])
def test_euler_angles_at_the_lock_set_the_third_angle_to_zero(target, op):
    checks.check_euler_at_lock(
        lambda group, o, x: target.run(group, o, x, "float64"), lib._convention(), op, zero=2)
