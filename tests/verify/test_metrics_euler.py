"""to_euler's metric: the rotation the output rebuilds, the canonical ranges and the choice at
the lock (``verify.metrics._measure_euler``), against the reference's own angles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference import euler
from reference.conventions import NOTE
from reference.precise import evaluate
from verify.exemplary import euler as ex
from verify.metrics import Failure, measure
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

EPS = 2.0**-52


def _truth(name: str, n: int = 80):
    s = sample(Case("SO3", f"to_euler_{name}"), n, seed=2)
    return s, evaluate("SO3", f"to_euler_{name}", list(s.inputs))


@pytest.mark.parametrize("name", ["zyx", "xzy", "zxz", "yxy"])
def test_the_correct_rounding_and_the_exemplary_rebuild_within_a_few_eps(name):
    s, t = _truth(name)
    op = f"to_euler_{name}"
    exact = measure("SO3", op, t.rounded, t.hi, t.lo, dtype="float64")
    assert np.all(exact.failure == Failure.OK) and np.nanmax(exact.normwise) <= 3.0
    got = ex.to_euler(name)(s.inputs[0])
    e = measure("SO3", op, got, t.hi, t.lo, dtype="float64")
    assert np.all(e.failure == Failure.OK) and np.nanmax(e.normwise) <= 4.0
    assert np.all(e.condition == 1.0)


def test_a_wrong_angle_costs_its_size_and_another_decomposition_is_out_of_range():
    s, t = _truth("zyx")
    op = "to_euler_zyx"
    off = t.rounded.copy()
    off[:, 2] += 1e-12  # γ moved: the rotation moves by 1e-12 (at the lock γ ≠ 0 fails)
    e = measure("SO3", op, off, t.hi, t.lo, dtype="float64")
    lock = s.regimes == "at_lock"
    assert np.allclose(e.normwise[~lock], 1e-12 / EPS, rtol=1e-3)
    assert np.all(e.failure[lock] == Failure.LOCK_CHOICE)
    # (α + π, π − β, γ + π) is the same rotation, outside β ∈ [−π/2, π/2] (off the lock)
    a, b, c = t.rounded.T
    other = np.stack([a + math.pi, math.pi - b, c + math.pi], axis=1)
    generic = s.regimes == "generic"
    e = measure("SO3", op, other, t.hi, t.lo, dtype="float64")
    assert np.all(e.failure[generic] == Failure.OUT_OF_RANGE)
    assert np.nanmax(e.normwise[generic]) < 16  # the same rotation, to rounding
    from verify.verdict.defect import point_masks
    assert np.all(point_masks(e)["wrong answer"][generic])


def test_eigens_ranges_are_a_declared_convention():
    """Eigen's eulerAngles gives α ∈ [0, π]: the same rotation, in range when declared."""
    s, t = _truth("zyx")
    a, b, c = t.rounded.T
    flip = a < 0
    other = np.where(flip[:, None], np.stack([a + math.pi, math.pi - b, c + math.pi], axis=1),
                     t.rounded)
    other[:, 1] = np.where(other[:, 1] > math.pi, other[:, 1] - 2 * math.pi, other[:, 1])
    other[:, 2] = np.where(other[:, 2] > math.pi, other[:, 2] - 2 * math.pi, other[:, 2])
    eigen = NOTE.with_(euler_range="first_in_0_pi", euler_lock="any")
    e = measure("SO3", "to_euler_zyx", other, t.hi, t.lo, dtype="float64", convention=eigen)
    assert np.all(e.failure == Failure.OK) and np.nanmax(e.normwise) < 16
    assert np.any(measure("SO3", "to_euler_zyx", other, t.hi, t.lo,
                          dtype="float64").failure == Failure.OUT_OF_RANGE)


def test_the_choice_at_the_lock_is_checked_as_declared():
    s, t = _truth("zyx")
    lock = s.regimes == "at_lock"
    assert lock.sum() >= 3 and all(euler.at_lock(euler.sequence("zyx"), r.reshape(3, 3))
                                   for r in s.inputs[0][lock])
    # α = 0 and γ = −α_ref rebuilds the same rotation at the lock of zyx (β = ±π/2:
    # R depends on α − γ·sin β only)
    first_zero = t.rounded.copy()
    sign = np.sign(t.rounded[:, 1])
    first_zero[lock, 2] = -sign[lock] * t.rounded[lock, 0]
    first_zero[lock, 0] = 0.0
    op = "to_euler_zyx"
    e = measure("SO3", op, first_zero, t.hi, t.lo, dtype="float64")
    assert np.all(e.failure[lock] == Failure.LOCK_CHOICE) and np.all(e.failure[~lock] ==
                                                                      Failure.OK)
    for declared in ("first_zero", "any"):
        e = measure("SO3", op, first_zero, t.hi, t.lo, dtype="float64",
                    convention=NOTE.with_(euler_lock=declared))
        assert np.all(e.failure == Failure.OK) and np.nanmax(e.normwise[lock]) <= 4.0


def test_nan_and_uncertified_points_fail_or_are_left_out():
    s, t = _truth("zyx", 20)
    got = t.rounded.copy()
    got[0, 1] = np.nan
    cert = np.ones(len(got), bool)
    cert[1] = False
    e = measure("SO3", "to_euler_zyx", got, t.hi, t.lo, dtype="float64", certified=cert)
    assert e.failure[0] == Failure.NAN and e.failure[1] == Failure.UNCERTIFIED
    assert np.isnan(e.normwise[:2]).all() and np.isfinite(e.normwise[2:]).all()


@pytest.mark.parametrize("name", ["zyx", "yzx", "zxz", "xyx"])
def test_the_first_order_rebuild_is_the_exact_one_to_its_order(name):
    """The rebuild error at first order (what the metric uses for angle differences below
    1e-8) against both rotations from_euler at 40 digits, on outputs off by 1e-9 at random."""
    from verify import metrics

    s, t = _truth(name, 60)
    got = t.rounded + np.random.default_rng(3).normal(size=t.rounded.shape) * 1e-9
    fast = metrics.rebuild_errors(f"to_euler_{name}", got, t.hi, t.lo, "float64")
    exact = metrics._rebuild_exactly(name, got, t.hi, t.lo) / EPS
    assert np.all(np.abs(fast - exact) <= 1e-7 * exact)
