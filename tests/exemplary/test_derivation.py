"""The exemplary code against reference.symbolic: slopes by differentiation, closed forms equal
to the definitions, and the SE(3) Q block equal to the symbolic form evaluated in numpy (a
derived twin: the words must give the same matrix)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from reference.symbolic import coefficients as symbolic
from reference.symbolic import forms
from reference.symbolic import se3 as se3_forms
from verify.exemplary import coefficients, se3

T = symbolic.THETA
DEF = {n: symbolic.coefficient(n).definition for n in coefficients.CLOSED}
H = T / 2


def _slope_identities():
    a, b, c, e, d = (DEF[n] for n in ("A", "B", "C", "E", "D"))
    a1, b1, c1 = (sp.cos(T) - a) / T, (a - 2 * b) / T, (b - 3 * c) / T
    e1 = (e - 1 / (2 * b)) / T
    return {
        "A": a1, "B": b1, "C": c1, "E": e1, "D": -e1 / T**2 - 2 * d / T,
        "Q00": (4 * b1 - a1) / 2,
        "Q11": (b1 - a1 / 2) / T**2 - 2 * DEF["Q11"] / T,
        "Q21": (3 * c1 - b1) / (2 * T**2) - 2 * DEF["Q21"] / T,
    }


@pytest.mark.parametrize("name", sorted(coefficients.CLOSED))
def test_slope_is_the_derivative(name):
    identity = _slope_identities()[name]
    diff = sp.diff(DEF[name], T) - identity
    for t in (sp.Rational(3, 10), sp.Rational(17, 10), sp.Rational(29, 10), sp.Rational(5)):
        assert abs(sp.N(diff.subs(T, t), 40)) < 1e-30, (name, t)


def test_slope_numerically():
    theta = np.linspace(0.3, 5.5, 50)
    for name in coefficients.CLOSED:
        f = sp.lambdify(T, sp.diff(DEF[name], T), "mpmath")
        want = np.array([float(f(t)) for t in theta])
        got = coefficients.slope(name, theta)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12), name


SYMPY_FORMS = {
    ("A", "default"): sp.sin(T) / T,
    ("B", "default"): (sp.sin(H) / H) ** 2 / 2,
    ("B", "2sin²(θ/2)/θ²"): 2 * sp.sin(H) ** 2 / T**2,
    ("C", "default"): (T - sp.sin(T)) / T**3,
    ("E", "default"): H * sp.cos(H) / sp.sin(H),
    ("D", "default"): (1 - DEF["E"]) / T**2,
    ("Q00", "default"): (4 * DEF["B"] - DEF["A"]) / 2,
    ("Q11", "default"): (DEF["B"] - DEF["A"] / 2) / T**2,
    ("Q11", "definition"): ((1 - sp.cos(T)) - T * sp.sin(T) / 2) / T**4,
    ("Q21", "default"): (3 * DEF["C"] - DEF["B"]) / (2 * T**2),
}
"""What each numpy closed form computes, written in sympy."""


def test_every_form_has_a_sympy_twin():
    assert set(SYMPY_FORMS) == {(n, f) for n, fs in coefficients.FORMS.items() for f in fs}


@pytest.mark.parametrize("name,form", sorted(SYMPY_FORMS))
def test_closed_form_equals_the_definition(name, form):
    closed = SYMPY_FORMS[(name, form)]
    for t in (sp.Rational(1, 3), sp.Rational(2), sp.Rational(9, 2)):
        assert abs(sp.N((closed - DEF[name]).subs(T, t), 40)) < 1e-30
    theta = np.array([0.5, 2.0, 4.5])
    f = sp.lambdify(T, DEF[name], "mpmath")
    assert np.allclose(coefficients.FORMS[name][form](theta), [float(f(t)) for t in theta],
                       rtol=1e-14)


def _numpy_form(form, coeffs, mats, n):
    return forms.evaluate(
        form, coeffs, mats, identity=np.eye(n), matmul=lambda a, b: a @ b,
        scale=lambda s, m: np.asarray(s, float)[..., None, None] * m if np.ndim(s) else s * m,
        add=lambda a, b: a + b, rational=lambda r: float(r),
    )


def _hat(v):
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def test_se3_q_block_is_the_symbolic_form():
    rng = np.random.default_rng(5)
    for _ in range(20):
        tau = rng.normal(size=6) * np.array([1, 1, 1, 10, 10, 10])
        theta = np.linalg.norm(tau[:3])
        coeffs = {n: float(coefficients.evaluate(n, np.array([theta]))[0])
                  for n in se3_forms.Q.coefficient_names()}
        mats = {"Phi": _hat(tau[:3]), "Rho": _hat(tau[3:])}
        want = _numpy_form(se3_forms.Q, coeffs, mats, 3)
        got = se3.q_block(tau[None, :])[0]
        assert np.allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())
