"""The public Hypothesis strategies: bands respected, arguments validated, shrinking useful."""

import math

import numpy as np
import pytest
from hypothesis import find, given, settings
from hypothesis.errors import InvalidArgument

from reference.conventions import Convention
from verify import strategies as lst
from verify.sampling import regimes as rg


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize("regime", lst.ANGLE_REGIMES)
def test_rotation_vectors_lie_in_their_band(regime, dtype):
    @settings(max_examples=30)
    @given(lst.rotation_vectors(regime=regime, dtype=dtype))
    def check(phi):
        assert phi.dtype == np.dtype(dtype) and phi.shape == (3,)
        theta = math.hypot(*phi.astype(np.float64).tolist())
        assert rg.classify(np.array([theta]), dtype)[0] == regime

    check()


def test_failures_near_pi_shrink_to_one_ulp_on_an_axis():
    # no example database: the search and its shrinking start from scratch on every machine
    phi = find(lst.rotation_vectors(regime="near_pi"), lambda v: np.linalg.norm(v) > math.pi,
               settings=settings(database=None))
    assert np.count_nonzero(phi) == 1
    assert abs(phi).max() == np.nextafter(math.pi, 4.0)


@given(lst.tangents("SE3", convention=Convention(tangent_order="rho_phi")))
def test_tangent_layout_follows_the_convention(tau):
    assert tau.shape == (6,)


@given(lst.tangents("Sim3", lam="lam_large", translation="t_zero"))
def test_sim3_tangent_has_lambda_last(tau):
    assert tau.shape == (7,) and 2 < abs(tau[6]) <= 20 and not tau[3:6].any()


def test_bad_arguments_are_named():
    with pytest.raises(InvalidArgument, match="regime='near_pie'"):
        lst.angles(regime="near_pie")
    with pytest.raises(InvalidArgument, match="dtype='float16'"):
        lst.angles(dtype="float16")
    with pytest.raises(InvalidArgument, match="group='SO4'"):
        lst.tangents("SO4")
    with pytest.raises(InvalidArgument, match="lam='huge'"):
        lst.elements("Sim3", lam="huge")
