"""Metrics against values computed here with mpmath, independently of the reference."""

import mpmath
import numpy as np
import pytest

from reference.conventions import Convention
from verify.metrics import EPS, Failure, Flag, measure, summarize

mp = mpmath.mp.clone() if hasattr(mpmath.mp, "clone") else mpmath.mp


def _hat(v):
    x, y, z = v
    return mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _dd(values):
    """mpf values -> (hi, lo) float64 arrays."""
    hi = np.array([float(v) for v in values])
    lo = np.array([float(v - mpmath.mpf(h)) for v, h in zip(values, hi)])
    return hi, lo


def _so3_exp_exact(phis):
    with mpmath.workdps(40):
        rows = []
        for phi in phis:
            r = mpmath.expm(_hat([mpmath.mpf(float(c)) for c in phi]))
            rows.append([r[i, j] for i in range(3) for j in range(3)])
    his, los = zip(*(_dd(r) for r in rows))
    return np.array(his), np.array(los)


def _perturb_ulps(x, k):
    return x + k * np.spacing(x)


@pytest.fixture(scope="module")
def so3_exact():
    rng = np.random.default_rng(7)
    phis = rng.standard_normal((40, 3))
    return phis, *_so3_exp_exact(phis)


def test_correctly_rounded_output_measures_below_half_an_eps(so3_exact):
    _, hi, lo = so3_exact
    e = measure("SO3", "exp", hi, hi, lo, dtype="float64")
    assert np.all(e.componentwise <= 0.5 + 1e-9)
    assert np.all(e.normwise < 1.0)
    assert np.all(e.defect < 5) and np.all(e.geodesic < 2)
    assert np.all(e.failure == Failure.OK)


def test_a_k_ulp_error_reads_as_about_k(so3_exact):
    _, hi, lo = so3_exact
    got = hi.copy()
    got[:, 1] = _perturb_ulps(got[:, 1], 8)
    e = measure("SO3", "exp", got, hi, lo, dtype="float64")
    assert np.all(np.abs(e.componentwise - 8) < 0.6)
    # an error in one entry is not a rotation: where that entry is large (δ ≥ 4 eps) the
    # orthogonality defect sees it (‖GᵀG − I‖ ≥ 2|R01|δ ≥ 4 eps, less the rounding's own)
    big = np.abs(hi[:, 1]) > 0.5
    assert big.sum() >= 5 and np.all(e.defect[big] > 2)


def test_float32_units(so3_exact):
    _, hi, lo = so3_exact
    got = hi.astype(np.float32)
    e = measure("SO3", "exp", got, hi, lo, dtype="float32")
    assert np.all(e.componentwise <= 0.5 + 1e-6)
    assert EPS["float32"] == 2.0**-23


def test_geodesic_of_a_small_extra_rotation(so3_exact):
    phis, hi, lo = so3_exact
    delta = 1e-13
    extra = np.array(_so3_exp_exact([[0.0, 0.0, delta]])[0]).reshape(3, 3)
    got = np.einsum("nij,jk->nik", hi.reshape(-1, 3, 3), extra).reshape(-1, 9)
    e = measure("SO3", "exp", got, hi, lo, dtype="float64")
    assert np.allclose(e.geodesic * EPS["float64"], delta, rtol=0.02)


def test_nan_and_inf_are_failures_not_numbers(so3_exact):
    _, hi, lo = so3_exact
    got = hi.copy()
    got[0, 0] = np.nan
    got[1, 4] = np.inf
    e = measure("SO3", "exp", got, hi, lo, dtype="float64")
    assert e.failure[0] == Failure.NAN and e.failure[1] == Failure.INF
    assert np.isnan(e.normwise[0]) and np.isnan(e.normwise[1])
    s = summarize(e, ["a"] * len(e))[0]
    assert s.failures == 2 and s.worst_index == 0


def _quat_exact(phis):
    out = []
    with mpmath.workdps(40):
        for phi in phis:
            v = [mpmath.mpf(float(c)) for c in phi]
            th = mpmath.sqrt(sum(c * c for c in v))
            out.append([mpmath.cos(th / 2)] + [c * mpmath.sin(th / 2) / th for c in v])
    his, los = zip(*(_dd(r) for r in out))
    return np.array(his), np.array(los)


@pytest.mark.parametrize("order", ["wxyz", "xyzw"])
def test_quaternion_sign_is_double_cover_aware(order):
    phis = np.array([[0.3, -1.0, 2.0], [3.0, 1.0, 0.5]])  # second has θ > π: w < 0
    hi, lo = _quat_exact(phis)
    conv = Convention(quaternion_order=order)
    if order == "xyzw":
        hi, lo = hi[:, [1, 2, 3, 0]], lo[:, [1, 2, 3, 0]]
    e = measure("S3", "exp", -hi, hi, lo, dtype="float64", convention=conv)
    assert np.all(e.flags & Flag.SIGN_FLIP)
    assert np.all(e.normwise < 1) and np.all(e.geodesic < 2)
    e2 = measure("S3", "exp", hi, hi, lo, dtype="float64", convention=conv)
    assert not np.any(e2.flags & Flag.SIGN_FLIP)


def test_log_at_the_cut_accepts_either_branch_and_flags_other_branches():
    theta = np.pi - 1e-17  # within rounding of π: the float is π's nearest double
    u = np.array([0.0, 0.6, 0.8])
    with mpmath.workdps(40):
        th = mpmath.mpf(theta)
        exact = [th * mpmath.mpf(float(c)) for c in u]
        alt = [(th - 2 * mpmath.pi) * mpmath.mpf(float(c)) for c in u]
    hi, lo = _dd(exact)
    ahi, _ = _dd(alt)
    hi, lo, ahi = hi[None], lo[None], ahi[None]
    e = measure("SO3", "log", ahi, hi, lo, dtype="float64", branch_cut=np.array([True]))
    assert e.flags[0] & Flag.BRANCH_CUT and e.normwise[0] < 1
    e = measure("SO3", "log", ahi, hi, lo, dtype="float64", branch_cut=np.array([False]))
    assert e.flags[0] & Flag.OTHER_BRANCH
    s = summarize(e, ["near_pi"])[0]
    assert s.non_principal == 1 and np.isnan(s.stats["normwise"].max)


def test_uncertified_reference_points_are_counted_and_unused(so3_exact):
    _, hi, lo = so3_exact
    certified = np.ones(len(hi), bool)
    certified[3] = False
    e = measure("SO3", "exp", hi, hi, lo, dtype="float64", certified=certified)
    s = summarize(e, ["x"] * len(hi))[0]
    assert s.uncertified == 1 and s.failures == 0 and s.count == len(hi)


def test_normwise_error_of_a_subnormal_result_is_relative_to_the_smallest_normal():
    tiny = np.finfo(np.float64).tiny
    exact = np.array([[3 * 2.0**-1074, 0.0, 0.0]])  # a subnormal result
    got = exact + np.array([[2.0**-1074, 0.0, 0.0]])  # one unit of the subnormal spacing off
    e = measure("SO3", "log", got, exact, np.zeros_like(exact), dtype="float64")
    assert e.normwise[0] == pytest.approx(2.0**-1074 / tiny / 2.0**-52)
    assert e.normwise[0] <= 1.0


def test_summary_statistics_per_regime(so3_exact):
    _, hi, lo = so3_exact
    got = hi.copy()
    got[:20, 0] = _perturb_ulps(got[:20, 0], 3)
    e = measure("SO3", "exp", got, hi, lo, dtype="float64")
    s = {r.regime: r for r in summarize(e, ["a"] * 20 + ["b"] * 20)}
    assert s["a"].count == 20 and s["b"].count == 20
    assert s["a"].stats["componentwise"].max > 2.4 > s["b"].stats["componentwise"].max
    assert s["a"].stats["componentwise"].rms <= s["a"].stats["componentwise"].max
    assert 0 <= s["a"].worst_index < 20


def test_an_error_that_overflows_is_infinite_and_counted():
    """A finite output far off a subnormal exact one: the error overflows to inf. It is a
    wrong answer — the max is inf, not dropped as if no point were measured."""
    from verify.verdict.defect import WRONG, point_masks

    exact = np.array([[3 * 2.0**-1074, 0.0, 0.0], [1.0, 0.0, 0.0]])
    got = np.array([[1e300, 0.0, 0.0], [1.0, 0.0, 0.0]])
    e = measure("SO3", "log", got, exact, np.zeros_like(exact), dtype="float64")
    assert np.isinf(e.normwise[0]) and e.failure[0] == Failure.OK
    (s,) = summarize(e, ["r", "r"])
    assert np.isinf(s.stats["normwise"].max) and np.isinf(s.stats["excess"].max)
    assert point_masks(e)[WRONG].tolist() == [True, False]


def test_beyond_precision_points_are_not_judged_for_accuracy_but_nan_still_fails(so3_exact):
    """Where κ·eps ≥ 1 the input's rounding alone can change every digit: a finite output is
    no wrong answer there (excess NaN, flagged); the same error at κ·eps < 1 is one; a NaN
    output fails wherever it is."""
    from verify.verdict.defect import WRONG, point_masks

    _, hi, lo = so3_exact
    hi, lo = hi[:4], lo[:4]
    got = hi * 4  # 3 relative: 1.35e16 eps, six times κ eps at κ = 0.5/eps
    got[3, 0] = np.nan
    kappa = np.array([2.0 / EPS["float64"], 0.5 / EPS["float64"], np.nan, 2.0 / EPS["float64"]])
    e = measure("SO3", "exp", got, hi, lo, dtype="float64", condition=kappa)
    beyond = (e.flags & Flag.BEYOND_PRECISION) != 0
    assert beyond.tolist() == [True, False, False, True]
    assert np.isnan(e.excess[0]) and e.excess[1] > 4 and e.excess[2] == e.normwise[2]
    masks = point_masks(e)
    assert masks[WRONG].tolist() == [False, True, True, False]
    assert masks["NaN"].tolist() == [False, False, False, True]
    assert e.normwise[0] > 1e16  # the strict metric still sees it
    assert point_masks(e, metric="normwise")[WRONG][0]
