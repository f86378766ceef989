"""Exact Taylor coefficients vs independent computations (sympy.series, mpmath, textbooks)."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from reference.symbolic import coefficients as co
from reference.symbolic import reduction, series
from reference.symbolic.coefficients import LAM, THETA

ONE_VARIABLE = [n for n in co.COEFFICIENTS.family("so3") + co.COEFFICIENTS.family("s3")
                if not n.startswith("near_pi")]


@pytest.mark.parametrize("name", ONE_VARIABLE)
def test_taylor_matches_sympy_series(name):
    order = 10
    expected = sp.series(co.coefficient(name).definition, THETA, 0, order + 1).removeO()
    poly = sp.Poly(expected, THETA)
    assert co.taylor(name, order) == [poly.coeff_monomial(THETA**k) for k in range(order + 1)]


@pytest.mark.parametrize("name", ONE_VARIABLE)
def test_taylor_polynomial_approximates_the_closed_form(name):
    """At θ = 10⁻², the degree-24 Taylor polynomial and the closed form (80 digits) agree to the
    size of the next term, which an off-by-anything coefficient would exceed by far."""
    coeffs = co.taylor(name, 24)
    f = sp.lambdify(THETA, co.coefficient(name).definition, modules="mpmath")
    with mpmath.workdps(80):
        x = mpmath.mpf(1) / 100
        poly = sum(mpmath.mpf(int(c.p)) / int(c.q) * x**k for k, c in enumerate(coeffs))
        assert abs(f(x) - poly) < mpmath.mpf(10) ** -48


def test_textbook_coefficients():
    # textbook facts; the seed note's C θ⁴ coefficient 1/720 is wrong (it is 1/5040)
    assert co.taylor("A", 4) == [1, 0, sp.Rational(-1, 6), 0, sp.Rational(1, 120)]
    assert co.taylor("B", 4) == [sp.Rational(1, 2), 0, sp.Rational(-1, 24), 0,
                                 sp.Rational(1, 720)]
    assert co.taylor("C", 4)[4] == sp.Rational(1, 5040) != sp.Rational(1, 720)
    assert co.taylor("D", 4) == [sp.Rational(1, 12), 0, sp.Rational(1, 720), 0,
                                 sp.Rational(1, 30240)]
    # D's general term: −(−1)^k B_{2k+2}/(2k+2)! … from (θ/2)cot(θ/2) = Σ (−1)^k B_2k θ^2k/(2k)!
    k = 5
    assert co.taylor("D", 2 * k)[2 * k] == (-1) ** k * sp.bernoulli(2 * k + 2) / sp.factorial(
        2 * k + 2)
    assert co.taylor("q_w", 2) == [1, 0, sp.Rational(-1, 8)]


def test_general_terms_reproduce_the_series():
    for name in ONE_VARIABLE:
        term = co.coefficient(name).general_term
        if term is None:
            continue
        got = [sp.Integer(0)] * 13
        for k in range(7):
            t = sp.expand(term.subs(co.K, k))
            got[2 * k] = sp.Poly(t, THETA).coeff_monomial(THETA ** (2 * k))
        assert got == co.taylor(name, 12), name


def test_taylor_rejects_bad_input():
    with pytest.raises(ValueError, match="order"):
        co.taylor("A", -1)
    with pytest.raises(ValueError, match="order"):
        co.taylor("A", 2.5)
    with pytest.raises(KeyError, match="'Z'"):
        co.taylor("Z", 3)
    with pytest.raises(series.SingularError, match="pole"):
        co.taylor("near_pi_sym", 3)
    with pytest.raises(ValueError, match="series_in"):
        co.taylor("W_b", 3)


# ----------------------------------------------------------------------- series arithmetic


@given(st.lists(st.fractions(max_denominator=50), min_size=1, max_size=6),
       st.lists(st.fractions(max_denominator=50), min_size=1, max_size=6))
def test_product_of_polynomials(p, q):
    x = THETA
    P = sum(sp.Rational(c.numerator, c.denominator) * x**i for i, c in enumerate(p))
    Q = sum(sp.Rational(c.numerator, c.denominator) * x**i for i, c in enumerate(q))
    order = len(p) + len(q)
    want = sp.Poly(sp.expand(P * Q), x)
    got = series.expand_rational(P * Q, x, order)
    assert got == [want.coeff_monomial(x**k) for k in range(order + 1)]


@given(st.fractions(min_value=-5, max_value=5, max_denominator=20))
def test_exp_and_sin_of_a_multiple(a):
    r = sp.Rational(a.numerator, a.denominator)
    ex = series.expand(sp.exp(r * THETA), THETA, 8)
    assert ex == [Fraction(a) ** k / sp.factorial(k) for k in range(9)]
    sn = series.expand(sp.sin(r * THETA) * sp.cos(r * THETA), THETA, 7)
    s2 = series.expand(sp.sin(2 * r * THETA) / 2, THETA, 7)
    assert sn == s2


def test_series_in_lambda_and_theta():
    # θ-series with exact functions of λ: the θ⁰ term of W_a, W_b at θ → 0
    c0 = co.series_in("W_b", THETA, 2)
    assert sp.simplify(c0[0] - (sp.exp(-LAM) - 1 + LAM) / LAM**2) == 0
    assert c0[1] == 0
    # λ-series with exact functions of θ: λ → 0 of Sim(3)'s W is SE(3)'s V
    for name, se3_name in (("W_b", "B"), ("W_c", "C"), ("sW_b", "B"), ("sW_c", "C")):
        lam0 = co.series_in(name, LAM, 0)[0]
        assert sp.simplify(lam0 - co.coefficient(se3_name).definition) == 0, name


@pytest.mark.parametrize("name", ["W_b", "Winv_c", "sW_a", "M_c", "H_b_r", "Mi_b"])
def test_bivariate_from_the_exponential_series_equals_the_closed_form(name):
    """Two independent routes: the power-reduced exponential series vs the closed form."""
    assert co.bivariate(name, 4) == co.bivariate_closed(name, 4)


@pytest.mark.parametrize("name", ["SQ00", "SQ12", "SQ21_r", "SQ11_r"])
def test_bivariate_q_against_the_closed_form_numerically(name):
    ref = co.bivariate(name, 12)
    f = sp.lambdify((THETA, LAM), co.coefficient(name).definition, modules="mpmath")
    with mpmath.workdps(120):
        th, lam = mpmath.mpf(3) / 1000, mpmath.mpf(-7) / 1000
        poly = sum(mpmath.mpf(int(v.p)) / int(v.q) * th**i * lam**j for (i, j), v in ref.items())
        assert abs(f(th, lam) - poly) < mpmath.mpf(10) ** -29


def test_sim3_q_at_lambda_zero_is_se3_q():
    order = 10
    for word, name in (((0, 0), "Q00"), ((1, 0), "C"), ((0, 1), "C"), ((1, 1), "Q11"),
                       ((2, 0), "Q11"), ((0, 2), "Q11"), ((2, 1), "Q21"), ((1, 2), "Q21")):
        biv = co.bivariate(f"SQ{word[0]}{word[1]}", order)
        assert [biv[(k, 0)] for k in range(order + 1)] == co.taylor(name, order), word


def test_reduction_identities_hold():
    assert reduction.cubic_identity()
    assert reduction.phi2_p_phi2_identity()


def test_generating_functions_sum_to_their_closed_forms():
    for name in ("exp", "jl", "h", "half_exp"):
        assert reduction.summation_closes(reduction.GENERATING[name]), name
    # x/(eˣ − 1): the Bernoulli general term vs the series of the closed form
    g = reduction.JL_INV
    want = series.expand_rational(g.closed, reduction.X, 12)
    assert want == [g.term.subs(reduction.N, n) for n in range(13)]
