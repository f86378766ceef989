"""BCH on so(3): the half-angle closed form and the first-order forms, against mpmath."""

from __future__ import annotations

import math

import mpmath
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reference.symbolic import bch, bch_so3

DPS = 50


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path / "cache"))


def _skew(v):
    x, y, z = (mpmath.mpf(c) for c in v)
    return mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _norm(v):
    return mpmath.sqrt(sum(mpmath.mpf(c) ** 2 for c in v))


def _logm_compose(a, b):
    """vee(logm(expm(a^) expm(b^))): the reference, independent of the quaternion route."""
    z = mpmath.logm(mpmath.expm(_skew(a)) * mpmath.expm(_skew(b)))
    out = [z[2, 1], z[0, 2], z[1, 0]]
    assert all(abs(mpmath.im(c)) < mpmath.mpf(10) ** (10 - DPS) for c in out), out
    return [mpmath.re(c) for c in out]


def _dist(u, v):
    return max(abs(mpmath.mpf(p) - mpmath.mpf(q)) for p, q in zip(u, v))


vectors = st.lists(st.floats(-2.5, 2.5), min_size=3, max_size=3)


@settings(max_examples=25)
@given(vectors, vectors)
def test_closed_form_matches_logm(a, b):
    with mpmath.workdps(DPS):
        got = bch_so3.compose(a, b)
        # mpmath's logm leaves the real principal branch near angle π (its result turns
        # complex); there the round-trip test below is the check
        assume(_norm(got) < 2.9)
        expected = _logm_compose(a, b)
        assert _dist(got, expected) < mpmath.mpf(10) ** (10 - DPS)


@settings(max_examples=40)
@given(vectors, vectors)
def test_closed_form_is_a_principal_log_of_the_product(a, b):
    with mpmath.workdps(DPS):
        got = bch_so3.compose(a, b)
        assert _norm(got) <= mpmath.pi
        product = mpmath.expm(_skew(a)) * mpmath.expm(_skew(b))
        assert mpmath.mnorm(mpmath.expm(_skew(got)) - product, 1) < mpmath.mpf(10) ** (10 - DPS)


def test_closed_form_past_pi_and_at_zero():
    with mpmath.workdps(DPS):
        a, b = [4.0, 0.5, -1.0], [0.2, 0.3, 0.1]  # ‖a‖ > π, composed angle ≈ 1.94
        got = bch_so3.compose(a, b)
        assert _norm(got) <= mpmath.pi
        assert _dist(got, _logm_compose(a, b)) < mpmath.mpf(10) ** (10 - DPS)
        assert bch_so3.compose([0, 0, 0], [0, 0, 0]) == [0, 0, 0]
        tiny = [1e-30, -2e-30, 3e-30]
        assert _dist(bch_so3.compose(tiny, [0, 0, 0]), tiny) < mpmath.mpf(10) ** (-DPS - 25)


def test_closed_form_at_pi_is_a_valid_log():
    with mpmath.workdps(DPS):
        half = mpmath.pi / 2
        got = bch_so3.compose([half, 0, 0], [half, 0, 0])
        assert abs(_norm(got) - mpmath.pi) < mpmath.mpf(10) ** (5 - DPS)
        rotation = mpmath.expm(_skew(got))
        target = mpmath.expm(_skew([half, 0, 0])) ** 2
        assert mpmath.mnorm(rotation - target, 1) < mpmath.mpf(10) ** (5 - DPS)


def test_closed_form_agrees_with_the_series_near_zero():
    a, b = [0.3, -0.7, 0.5], [-0.4, 0.2, 0.9]
    terms = bch.bch(8)
    with mpmath.workdps(DPS):
        for t in (mpmath.mpf("0.01"), mpmath.mpf("0.001")):
            ta, tb = [t * c for c in a], [t * c for c in b]
            z = bch.bch_eval(terms, _skew(ta), _skew(tb))
            gap = _dist(bch_so3.compose(ta, tb), [z[2, 1], z[0, 2], z[1, 0]])
            assert gap < 10 * t**9


def test_bad_vectors_are_rejected():
    with pytest.raises(ValueError, match="3 components"):
        bch_so3.compose([1, 2], [0, 0, 0])
    with pytest.raises(ValueError, match="side"):
        bch_so3.first_order_series([0, 0, 1], [0, 0, 0], side="middle")


# --- first order --------------------------------------------------------------------------


def _jacobian_inverse_independent(phi, side):
    """(Σ (±ad)^n/(n+1)!)⁻¹ summed to convergence: J_l with +, J_r with −."""
    p = _skew(phi) * (1 if side == "left" else -1)
    j = mpmath.eye(3)
    term = mpmath.eye(3)
    for n in range(1, 120):
        term = term * p / (n + 1)
        j += term
    return mpmath.inverse(j)


@pytest.mark.parametrize("side", bch_so3.SIDES)
@pytest.mark.parametrize("phi", [[0.3, -0.2, 0.1], [0.6, -0.5, 0.4]])
def test_series_jacobian_inverse_matches_inverse_of_the_jacobian(side, phi):
    c = bch_so3.jacobian_inverse_coefficients(side, 20)
    with mpmath.workdps(DPS):
        p = _skew(phi)
        series = mpmath.zeros(3, 3)
        power = mpmath.eye(3)
        for cn in c:
            series += (mpmath.mpf(cn.numerator) / cn.denominator) * power
            power = power * p
        gap = mpmath.mnorm(series - _jacobian_inverse_independent(phi, side), 1)
        # tail of the series: about (θ/2π)^20 relative
        assert gap < 10 * (float(_norm(phi)) / (2 * math.pi)) ** 20


def _first_order_slope(side, phi, d, first_order):
    with mpmath.workdps(DPS):
        scales = [mpmath.mpf(10) ** -k for k in range(3, 8)]
        errors = []
        for s in scales:
            delta = [s * c for c in d]
            exact = bch_so3.compose(phi, delta) if side == "right" else bch_so3.compose(delta, phi)
            errors.append(_dist(exact, first_order(phi, delta, side)))
        xs = [float(mpmath.log(s)) for s in scales]
        ys = [float(mpmath.log(e)) for e in errors]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def _first_order_independent(phi, delta, side):
    with mpmath.workdps(DPS):
        out = mpmath.matrix(phi) + _jacobian_inverse_independent(phi, side) * mpmath.matrix(delta)
        return [out[i] for i in range(3)]


@pytest.mark.parametrize("side", bch_so3.SIDES)
@pytest.mark.parametrize("phi", [[0.3, -0.7, 0.5], [1.5, 2.0, -1.0]])
def test_first_order_error_is_quadratic_in_delta(side, phi):
    d = [0.2, 0.5, -0.3]
    # J⁻¹ computed in this test, independently of the library
    assert _first_order_slope(side, phi, d, _first_order_independent) == pytest.approx(2, abs=0.05)
    if _norm(phi) < 1.5:  # the 20-term series is exact to far below δ² there
        slope = _first_order_slope(side, phi, d, bch_so3.first_order_series)
        assert slope == pytest.approx(2, abs=0.05)


def test_first_order_sides_are_not_interchangeable():
    # the wrong side leaves an O(δ) error: the check above can fail
    phi, d = [0.3, -0.7, 0.5], [0.2, 0.5, -0.3]
    wrong = lambda p, delta, side: _first_order_independent(p, delta, "left")  # noqa: E731
    assert _first_order_slope("right", phi, d, wrong) == pytest.approx(1, abs=0.05)


@pytest.mark.parametrize("side", bch_so3.SIDES)
def test_first_order_with_closed_form_jacobians(side):
    pytest.importorskip("reference.symbolic.so3")
    phi, d = [1.5, 2.0, -1.0], [0.2, 0.5, -0.3]
    assert _first_order_slope(side, phi, d, bch_so3.first_order) == pytest.approx(2, abs=0.05)


# --- the half-angle composition itself, symbolically -----------------------------------------


def test_quaternion_product_is_hamiltons_product():
    import sympy as sp

    wa, xa, ya, za, wb, xb, yb, zb = sp.symbols("wa xa ya za wb xb yb zb", real=True)
    w, v = bch_so3.quaternion_product((wa, [xa, ya, za]), (wb, [xb, yb, zb]))
    expected = sp.Quaternion(wa, xa, ya, za) * sp.Quaternion(wb, xb, yb, zb)
    assert sp.expand(w - expected.a) == 0
    assert [sp.expand(c) for c in v] == [sp.expand(expected.b), sp.expand(expected.c),
                                         sp.expand(expected.d)]


def test_rodrigues_vector_composition_follows_from_the_half_angle_form():
    # dividing the product by w_a w_b: g = (g_a + g_b + g_a × g_b) / (1 − g_a · g_b)
    import sympy as sp

    ga = sp.Matrix(sp.symbols("p q r", real=True))
    gb = sp.Matrix(sp.symbols("s t u", real=True))
    w, v = bch_so3.quaternion_product((sp.Integer(1), list(ga)), (sp.Integer(1), list(gb)))
    g = (ga + gb + ga.cross(gb)) / (1 - ga.dot(gb))
    assert all(sp.simplify(v[i] / w - g[i]) == 0 for i in range(3))


@pytest.mark.parametrize("phi", [[0.3, -0.7, 0.5], [2.0, 1.0, -2.5], [1e-20, 0, 0]])
def test_half_angle_quaternion_rotates_like_expm(phi):
    import sympy as sp

    with mpmath.workdps(DPS):
        w, v = bch_so3.quaternion(phi)
        assert abs(w**2 + sum(c**2 for c in v) - 1) < mpmath.mpf(10) ** (2 - DPS)
        q = sp.Quaternion(*(sp.Float(str(c), DPS) for c in [w, *v]))
        r = mpmath.matrix(q.to_rotation_matrix().evalf(DPS).tolist())
        assert mpmath.mnorm(r - mpmath.expm(_skew(phi)), 1) < mpmath.mpf(10) ** (5 - DPS)


@pytest.mark.parametrize("side", bch_so3.SIDES)
def test_closed_form_jacobians_are_the_bch_series_twin(side):
    pytest.importorskip("reference.symbolic.so3")
    phi, delta = [0.3, -0.7, 0.5], [0.2, 0.5, -0.3]
    with mpmath.workdps(DPS):
        closed = bch_so3.first_order(phi, delta, side)
        series = bch_so3.first_order_series(phi, delta, side, degree=20)
        # both are φ + J⁻¹ δ; they differ by the series tail, about (θ/2π)^20
        assert _dist(closed, series) < 10 * (float(_norm(phi)) / (2 * math.pi)) ** 20
