"""Verdicts: known-good claims hold, wrong ones fail with evidence, orders are measured."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.symbolic.claims import (
    FAILS,
    HOLDS,
    HOLDS_NUMERICALLY,
    WRONG_ORDER,
    check_claim,
    claims_from_data,
    render_markdown,
)
from reference.symbolic.claims.check import Settings

SYMBOLS = {"theta": "angle", "u": "unit 3-vector", "v": "3-vector", "x": "real",
           "R": "3x3 rotation", "t": "3-vector"}
FAST = Settings(points=6, alternative_points=4)


def one(kind: str, **fields) -> object:
    claim = {"id": "c", "where": "test", "statement": "test", "kind": kind, **fields}
    lets = claim.pop("let", {"phi": "theta*u"})
    data = {"symbols": SYMBOLS, "let": lets, "claim": [claim]}
    return check_claim(claims_from_data(data, "test.toml").claims[0], FAST)


def test_rodrigues_holds():
    v = one("identity", lhs="exp(hat(phi))",
            rhs="I + sin(theta)*hat(u) + (1 - cos(theta))*hat(u)**2")
    assert v.verdict in (HOLDS, HOLDS_NUMERICALLY)
    assert "agree to 30 digits" in v.details


def test_algebraic_identity_is_proven_symbolically():
    v = one("identity", lhs="hat(v)**2", rhs="v*transpose(v) - dot(v, v)*I")
    assert v.verdict == HOLDS and "symbolic" in v.method


def test_wrong_identity_fails_with_a_counterexample_that_is_real():
    v = one("identity", lhs="hat(v)**2", rhs="v*transpose(v) + dot(v, v)*I")
    assert v.verdict == FAILS
    ce = v.data["counterexample"]
    # Recompute independently: the diagonal of [v×]² − vvᵀ is −|v|², not +|v|², so the
    # discrepancy is 2|v|² on the diagonal.
    vec = [mpmath.mpf(x) for x in ce["point"]["v"].strip("[]").split(",")]
    assert ce["discrepancy"] == pytest.approx(2 * float(mpmath.fsum(x * x for x in vec)),
                                              rel=1e-6)
    assert v.data["holds_with"] == "the sign of the term `dot(v, v) * I` on the right flipped"


def test_claim_true_only_for_the_transpose_is_reported():
    v = one("identity", lhs="exp(hat(phi))",
            rhs="I - sin(theta)*hat(u) + (1 - cos(theta))*hat(u)**2")
    assert v.verdict == FAILS
    assert v.data["holds_with"].startswith("R replaced by Rᵀ")


def test_transposed_name_is_reported():
    v = one("identity", lhs="M", rhs="transpose(hat(u)) + v*transpose(u)",
            let={"M": "hat(u) + u*transpose(v)"})
    assert v.verdict == FAILS
    assert v.data["holds_with"] == "M replaced by Mᵀ"


def test_rotation_symbols_are_orthogonal_symbolically():
    v = one("identity", lhs="inv(block([[R, t], [zeros(1, 3), 1]]))",
            rhs="block([[transpose(R), -transpose(R)*t], [zeros(1, 3), 1]])")
    assert v.verdict == HOLDS


def test_good_approximation_has_its_order():
    v = one("approximation", lhs="exp(hat(phi))", rhs="I + hat(phi)", small="theta", order=2)
    assert v.verdict in (HOLDS, HOLDS_NUMERICALLY)
    assert abs(v.data["measured_order"] - 2) < 0.05


def test_wrong_order_is_measured():
    v = one("approximation", lhs="exp(hat(phi))", rhs="I + hat(phi)", small="theta", order=3)
    assert v.verdict == WRONG_ORDER
    assert abs(v.data["measured_order"] - 2) < 0.05
    assert "claimed 3" in v.details


def test_approximation_that_does_not_approximate_fails():
    v = one("approximation", lhs="exp(hat(phi))", rhs="2*I", small="theta", order=1)
    assert v.verdict == FAILS and "does not vanish" in v.details


def test_wrong_sign_approximation_holds_for_the_transpose():
    v = one("approximation", lhs="exp(hat(phi))", rhs="I - hat(phi)", small="theta", order=2)
    assert v.verdict == WRONG_ORDER
    assert v.data["holds_with"].startswith("R replaced by Rᵀ")


def test_taylor_wrong_coefficient_gives_the_correct_series():
    v = one("taylor", expr="C(theta)", variable="theta",
            series="1/6 - theta**2/120 + theta**4/720", order=6)
    assert v.verdict == FAILS
    assert "claimed 1/720, true 1/5040" in v.details
    assert "theta**4/5040" in v.data["correct_series"]


def test_taylor_right():
    v = one("taylor", expr="(1 - cos(theta))/theta**2", variable="theta",
            series="1/2 - theta**2/24 + theta**4/720", order=6)
    assert v.verdict == HOLDS


def test_limits():
    assert one("limit", expr="(theta - sin(theta))/theta**3", variable="theta",
               value="1/6").verdict == HOLDS
    bad = one("limit", expr="(1 - cos(theta))/theta**2", variable="theta", value="1")
    assert bad.verdict == FAILS and "1/2" in bad.details


def test_differs():
    assert one("differs", lhs="exp(hat(v))*exp(hat(phi))",
               rhs="exp(hat(v + phi))").verdict == HOLDS
    assert one("differs", lhs="hat(v)*v", rhs="zeros(3, 1)").verdict == FAILS


def test_markdown_report_lists_every_claim():
    v = one("identity", lhs="hat(v)*v", rhs="zeros(3, 1)")
    text = render_markdown([v], title="T")
    assert "# T" in text and "## c" in text and "holds" in text


@settings(max_examples=20, deadline=None)
@given(a=st.integers(-5, 5), b=st.fractions(min_value=-9, max_value=9, max_denominator=7),
       d=st.integers(-3, 3))
def test_polynomial_identities_hold_exactly_when_right(a, b, d):
    """(a x + b)² = a² x² + (2ab + d) x + b² holds iff d = 0."""
    b = Fraction(b)
    rhs = f"{a * a}*x**2 + ({2 * a * b + d})*x + ({b * b})"
    v = one("identity", lhs=f"({a}*x + ({b}))**2", rhs=rhs, let={})
    if d == 0:
        assert v.verdict == HOLDS
    else:
        assert v.verdict == FAILS
        assert v.data["counterexample"]["discrepancy"] > 0


@pytest.mark.parametrize("sign, verdict", [("+", HOLDS), ("-", FAILS)])
def test_quaternion_product_matrix(sign, verdict):
    data = {"symbols": {"p": "4-vector", "q": "4-vector"}, "claim": [{
        "id": "c", "where": "w", "statement": "s", "kind": "identity", "lhs": "qmul(p, q)",
        "rhs": f"block([[p[0], -transpose(p[1:4])], [p[1:4], p[0]*I {sign} hat(p[1:4])]])*q"}]}
    assert check_claim(claims_from_data(data).claims[0], FAST).verdict == verdict


def test_without_derived_forms_exp_claims_fall_back_to_numbers(monkeypatch):
    from reference.symbolic.claims import backends, functions

    def missing(module, key):
        raise functions.NoSymbolic(f"reference.symbolic.{module}.FORMS[{key!r}] is not available")

    monkeypatch.setattr(backends, "_derived_form", missing)
    v = one("identity", lhs="exp(hat(phi))",
            rhs="I + sin(theta)*hat(u) + (1 - cos(theta))*hat(u)**2")
    assert v.verdict == HOLDS_NUMERICALLY
    assert "could not close it" in v.details and "not available" in v.details
    wrong = one("identity", lhs="exp(hat(phi))", rhs="I + hat(phi)")
    assert wrong.verdict == FAILS
