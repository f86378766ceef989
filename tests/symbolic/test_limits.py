"""Limit checks at every singular point (SymForce-style): value and slope at removable points,
divergence at poles, and the exact Sim(3) limits λ → 0, θ → 0 and both."""

from __future__ import annotations

import mpmath
import pytest
import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic.coefficients import LAM, THETA

ONE_VARIABLE = [n for n in co.COEFFICIENTS.family("so3") + co.COEFFICIENTS.family("s3")]


def _is_zero(expr: sp.Expr) -> bool:
    # λ-series coefficients are written with tan(θ/2); sin θ/(1 + cos θ) lets simplify close
    return sp.simplify(expr.subs(sp.tan(THETA / 2), sp.sin(THETA) / (1 + sp.cos(THETA)))) == 0


def _singular(name, kind, var=THETA):
    return [s for s in co.coefficient(name).singularities if s.kind == kind and s.variable == var]


REMOVABLE_AT_ZERO = [n for n in ONE_VARIABLE
                     if any(s.point == 0 for s in _singular(n, "removable"))]


@pytest.mark.parametrize("name", REMOVABLE_AT_ZERO)
def test_removable_point_at_zero(name):
    f = co.coefficient(name).definition
    assert f.subs(THETA, 0).has(sp.nan, sp.zoo)  # the closed form itself is 0/0 there
    c = co.taylor(name, 2)
    assert sp.limit(f, THETA, 0) == c[0]
    assert sp.limit(sp.diff(f, THETA), THETA, 0) == c[1]


WITH_POLES = [n for n in ONE_VARIABLE if _singular(n, "pole")]


@pytest.mark.parametrize("name", WITH_POLES)
def test_poles_diverge(name):
    f = co.coefficient(name).definition
    for s in _singular(name, "pole"):
        for k in (1, 2):
            point = s.point.subs(co.KP, k)
            if point == 0 and k == 2:
                continue
            g = sp.lambdify(THETA, f, modules="mpmath")
            with mpmath.workdps(50):
                near = [abs(g(mpmath.mpf(sp.N(point, 60)) + d)) for d in (1e-8, -1e-8)]
            assert min(near) > 1e6, (name, point, near)


def test_every_registered_singular_point_is_a_real_singularity_or_removable():
    """No coefficient is silently undefined at a point the registry does not mention."""
    undefined = 0
    for name in ONE_VARIABLE:
        f = co.coefficient(name).definition
        for k in (1, 2, 3):
            for point in (sp.pi * k, 2 * sp.pi * k):
                value = f.subs(THETA, point)
                if value.has(sp.nan, sp.zoo, sp.oo):
                    undefined += 1
                    points = {s.point.subs(co.KP, kk) for s in co.coefficient(name).singularities
                              for kk in (1, 2, 3, 4, 5, 6)}
                    assert point in points, (name, point)
    assert undefined >= 6  # D, E, log_R, q_log, near_pi_* at 2π at least


SIM3_W = co.COEFFICIENTS.family("sim3_W")[2:]
EXPECT_LAM0 = {"a": sp.Integer(1), "b": co.coefficient("B").definition,
               "c": co.coefficient("C").definition}
EXPECT_LAM0_INV = {"a": sp.Integer(1), "b": sp.Rational(-1, 2), "c": co.coefficient("D").definition}


@pytest.mark.parametrize("name", SIM3_W)
def test_sim3_w_limits(name):
    """λ → 0: SE(3)'s V (resp. V⁻¹); θ → 0: the pure-scale value; (0, 0): the identity parts."""
    f = co.coefficient(name).definition
    part = name[-1]
    inverse = "inv" in name
    lam0 = co.series_in(name, LAM, 0)[0]
    expect = (EXPECT_LAM0_INV if inverse else EXPECT_LAM0)[part]
    assert _is_zero(lam0 - expect)
    theta0 = co.series_in(name, THETA, 0)[0]
    assert sp.simplify(theta0 - sp.limit(f, THETA, 0)) == 0
    both = co.bivariate(name, 0)[(0, 0)]
    assert both == {"a": 1, "b": sp.Rational(-1, 2) if inverse else sp.Rational(1, 2),
                    "c": sp.Rational(1, 12) if inverse else sp.Rational(1, 6)}[part]
    assert sp.limit(lam0, THETA, 0) == both


def test_sim3_w_forms_differ_by_the_scale():
    """[sR t; 0 1] vs [R t; 0 s⁻¹]: W_sR = s · W_Rt, part by part (exact)."""
    for x in "abc":
        d = co.coefficient(f"sW_{x}").definition - sp.exp(LAM) * co.coefficient(f"W_{x}").definition
        assert sp.simplify(d) == 0


def test_sim3_jacobian_limits_are_se3():
    """λ → 0: M → J, H → h, Mi → J⁻¹ (θ-series, exact)."""
    order = 8
    pairs = {"M_b": "B", "M_c": "C", "Mi_c": "D", "H_b": "C", "M_b_r": "B", "Mi_c_r": "D"}
    for sim3_name, name in pairs.items():
        biv = co.bivariate(sim3_name, order)
        assert [biv[(k, 0)] for k in range(order + 1)] == co.taylor(name, order), sim3_name
    assert co.bivariate("Mi_b", 3)[(0, 0)] == sp.Rational(-1, 2)


def test_sim3_inverse_pole_only_at_lambda_zero():
    f = sp.lambdify((THETA, LAM), co.coefficient("Winv_b").definition, modules="mpmath")
    with mpmath.workdps(40):
        big = abs(f(2 * mpmath.pi + mpmath.mpf("1e-9"), mpmath.mpf("1e-9")))
        finite = abs(f(2 * mpmath.pi, mpmath.mpf("0.5")))
    assert big > 1e6 and finite < 10


def test_sim3_w_limits_as_derived_data():
    from reference.symbolic import sim3

    lim = sim3.w_limits("V")
    assert lim["both"] == (1, sp.Rational(1, 2), sp.Rational(1, 6))
    for got, name in zip(lim["lambda->0"][1:], ("B", "C")):
        assert sp.simplify(got - co.coefficient(name).definition) == 0
    assert sp.simplify(lim["theta->0"][0] - (1 - sp.exp(-LAM)) / LAM) == 0
