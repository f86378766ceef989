"""Regimes: every draw lands in its own band, allocation, float ordinals."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from verify.sampling import regimes as rg

DTYPES = ["float64", "float32"]


@pytest.mark.parametrize("dtype", DTYPES)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 60))
def test_each_angle_regime_draws_inside_its_own_band(dtype, seed, count):
    rng = np.random.default_rng(seed)
    for r in rg.ANGLE_REGIMES:
        d = r.draw(rng, count, dtype)
        assert d.theta.shape == (count,)
        # the values are values of the dtype
        assert np.array_equal(d.theta.astype(dtype).astype(np.float64), d.theta)
        labels = rg.classify(d.theta, dtype)
        assert set(labels) == {r.name}, (r.name, d.theta[labels != r.name])


@given(count=st.integers(0, 2000))
def test_allocation_sums_to_the_count_and_covers_every_regime(count):
    for regimes in (rg.ANGLE_REGIMES, rg.TRANSLATION_REGIMES, rg.LAMBDA_REGIMES):
        parts = rg.allocate(count, regimes)
        assert sum(parts) == count and min(parts) >= 0
        if count >= len(regimes):
            assert min(parts) >= 1


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("center", [math.pi, 2 * math.pi])
def test_ordinals_walk_the_float_line_one_ulp_at_a_time(dtype, center):
    values = rg.ordinals(center, 9, dtype)
    x0 = np.dtype(dtype).type(center)
    assert values[0] == x0
    up, down = x0, x0
    for k in range(1, 5):
        up = np.nextafter(up, np.dtype(dtype).type(np.inf))
        down = np.nextafter(down, np.dtype(dtype).type(0))
        assert values[2 * k - 1] == up and values[2 * k] == down
    assert len(set(values.tolist())) == 9


@pytest.mark.parametrize("dtype", DTYPES)
def test_classify_bands(dtype):
    nu = float(np.finfo(dtype).smallest_normal)
    cases = {
        0.0: "zero", nu / 4: "subnormal", nu: "tiny", 1e-8: "tiny", 2e-8: "small",
        1e-2: "small", 0.5: "medium", math.pi - 0.02: "medium", math.pi: "near_pi",
        math.pi + 0.009: "near_pi", 4.0: "beyond_pi", 2 * math.pi - 0.005: "near_2pi",
        2 * math.pi + 0.5: "beyond_pi", 20.0: "beyond_pi", math.nan: "other", -1.0: "other",
    }
    got = rg.classify(np.array(list(cases)), dtype)
    assert got.tolist() == list(cases.values())


def test_registry_names_are_unique_and_looked_up_by_name():
    assert len(rg.REGIMES) == len(rg.ANGLE_REGIMES + rg.TRANSLATION_REGIMES + rg.LAMBDA_REGIMES
                                  + rg.EULER_REGIMES)
    assert rg.regime("near_lock").axis == "euler"
    assert rg.regime("near_pi").axis == "angle"
    with pytest.raises(KeyError, match="unknown regime 'near_tau'"):
        rg.regime("near_tau")
