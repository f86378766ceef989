"""Sim(3) of the exemplary implementation: its closed forms against the symbolic definitions,
its quadrature rule, exactness at the identity, accuracy against the certified reference, and
the harness's gate (excess metric) over every Sim(3) operation and regime.

Exact values come from ``reference.symbolic`` (sympy definitions evaluated by mpmath at high
precision) and from ``reference.precise`` (certified), neither of which uses
``verify.exemplary``.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
import sympy as sp
from exemplary_cases import errors
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.symbolic import coefficients as symbolic
from reference.symbolic import forms
from reference.symbolic import sim3 as sim3_forms
from verify.cli import main
from verify.exemplary import coefficients, sim3, switches, target

T, L = symbolic.THETA, symbolic.LAM
EPS64 = 2.0**-52
DTYPES = ("float64", "float32")
W_NAMES = ("W_a", "W_b", "W_c", "Winv_a", "Winv_b", "Winv_c")


def _exact(name: str, theta: float, lam: float, dps: int = 80) -> mpmath.mpf:
    """A (θ, λ) coefficient's sympy definition at exactly taken float arguments; ``dps`` covers
    the cancellation of the closed form for θ, |λ| ≥ 1e-6."""
    f = sp.lambdify((T, L), symbolic.coefficient(name).definition, "mpmath")
    with mpmath.workdps(dps):
        return f(mpmath.mpf(theta), mpmath.mpf(lam))


def _rel_eps(got: float, want) -> float:
    with mpmath.workdps(40):
        return float(abs((mpmath.mpf(got) - want) / want) / EPS64)


THETAS = (1e-6, 1e-2, 0.5, 1.5, 3.0, 3.1)
LAMS = (-10.0, -1.5, -1e-6, 1e-6, 0.3, 4.0, 20.0)


@pytest.mark.parametrize("lam", LAMS)
def test_w_parts_are_the_symbolic_coefficients(lam):
    """W and W⁻¹'s parts (the weighted and the numerator forms, chosen per point) against the
    definitions of ``reference.symbolic.coefficients`` (θ ≤ 3.1: W_b has no zero there)."""
    theta = np.asarray(THETAS)
    lams = np.full_like(theta, lam)
    wa, wb, wc, u, a, b = sim3.w_parts(theta, np.zeros_like(theta), lams)
    inv = sim3.w_inv_parts(theta, lams, wa, wb, u, a, b)
    got = dict(zip(W_NAMES, (wa, wb, wc) + inv[:3]))
    for i, t in enumerate(THETAS):
        worst = {n: _rel_eps(float(got[n][i]), _exact(n, t, lam)) for n in W_NAMES}
        # u = Re g(iθ): across φ, W acts as g(iθ) = u + iθW_b, so u's error counts against |g|
        with mpmath.workdps(80):
            want_u = _exact("W_a", t, lam) - mpmath.mpf(t) ** 2 * _exact("W_c", t, lam)
            g = mpmath.sqrt(want_u**2 + (t * _exact("W_b", t, lam)) ** 2)
            worst["u"] = float(abs(mpmath.mpf(float(u[i])) - want_u) / g / EPS64)
        assert max(worst.values()) <= 3.0, (t, lam, worst)


def test_w_parts_at_the_crossing_of_the_lines():
    """θ = λ = 0 exactly, and both subnormal: the limits, with no 0/0."""
    tiny = np.finfo(np.float64).tiny / 64
    for t, lam in ((0.0, 0.0), (tiny, tiny), (tiny, -tiny), (0.0, tiny)):
        theta, lams = np.array([t]), np.array([lam])
        wa, wb, wc, u, a, b = sim3.w_parts(theta, np.zeros(1), lams)
        ia, ib, ic, outer = sim3.w_inv_parts(theta, lams, wa, wb, u, a, b)
        assert (wa[0], wb[0], wc[0], u[0]) == (1.0, 0.5, pytest.approx(1 / 6, rel=1e-15), 1.0)
        assert (ia[0], ib[0], outer[0]) == (1.0, -0.5, 1.0)
        assert ic[0] == pytest.approx(1 / 12, rel=1e-15)


def test_lambda_definitions_are_the_limits_of_w():
    """φ_k(−λ) is W's part at θ = 0 (``reference.symbolic.sim3.w_limits``) and K₂ = D(iλ)."""
    limits = sim3_forms.w_limits("V")["theta->0"]
    for name, want in zip(("sim3_phi1", "sim3_phi2", "sim3_phi3"), limits):
        assert sp.simplify(switches.lambda_definition(name) - want) == 0
    k2 = switches.lambda_definition("sim3_K2")
    assert sp.simplify((k2 - ((L / 2) * sp.coth(L / 2) - 1) / L**2).rewrite(sp.exp)) == 0


@pytest.mark.parametrize("name", coefficients.LAMBDA_NAMES)
def test_lambda_series_agree_with_sympy(name):
    """The table's λ series (from ``bivariate`` / D's Taylor series) against sympy's own
    series of the definition: two derivations."""
    definition = switches.lambda_definition(name)
    want = sp.series(definition, L, 0, 10).removeO()
    got = switches.lambda_series(name, 10)
    for j in range(10):
        assert sp.Rational(got[j].numerator, got[j].denominator) == want.coeff(L, j), (name, j)


@pytest.mark.parametrize("name,form", [(n, f) for n, fs in coefficients.LAMBDA_FORMS.items()
                                       for f in fs])
def test_lambda_closed_forms_equal_the_definitions(name, form):
    lam = np.array([-15.0, -3.0, -0.7, 0.7, 3.0, 15.0])
    f = sp.lambdify(L, switches.lambda_definition(name), "mpmath")
    with mpmath.workdps(50):
        want = np.array([float(f(mpmath.mpf(x))) for x in lam])
    got = coefficients.LAMBDA_FORMS[name][form](lam)
    assert np.allclose(got, want, rtol=1e-12, atol=0), (name, form, got / want - 1)


def test_gauss_legendre_rule():
    """Nodes symmetric on [0, 1], weights summing to 1, and the rule exact (to rounding) for
    every power up to 2n − 1."""
    u, w = sim3._gauss_legendre(sim3.QUADRATURE_NODES)
    assert np.all(np.diff(u) > 0) and 0 < u[0] and u[-1] < 1
    assert np.array_equal(u + u[::-1], np.ones_like(u))
    assert abs(w.sum() - 1) <= 2 * EPS64
    for k in range(2 * sim3.QUADRATURE_NODES):
        assert abs(np.sum(w * u**k) * (k + 1) - 1) <= 8 * EPS64, k


def _hat(v):
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], dtype=object)


@pytest.mark.parametrize("theta,lam", [(0.4, -1.5), (1.3, 0.3), (2.5, 4.0), (3.0, -10.0),
                                       (5.0, 2.0)])
def test_jacobian_row_is_the_symbolic_form(theta, lam):
    """J_l's middle block row [Q, M, −Hρ] (Q, H by quadrature, nine words; M = e^λ W) against
    ``reference.symbolic.sim3.FORMS['jl']`` (eight-word Q) with its exact coefficients SQab,
    M_*, H_* evaluated by mpmath."""
    rng = np.random.default_rng(int(10 * theta))
    axis = rng.normal(size=3)
    phi = theta * axis / np.linalg.norm(axis)
    rho = rng.normal(size=3) * 10
    got = sim3.jl(np.concatenate([phi, rho, [lam]])[None, :]).reshape(7, 7)
    row = sim3_forms.FORMS["jl"].rows[1]
    names = set().union(*(block.coefficient_names() for block in row))
    th = float(np.sqrt(np.sum(phi * phi)))
    with mpmath.workdps(60):
        coeffs = {n: _exact(n, th, lam, dps=60) for n in names}
        p = [mpmath.mpf(float(x)) for x in phi]
        r = [mpmath.mpf(float(x)) for x in rho]
        mats = {"Phi": mpmath.matrix(_hat(p).tolist()), "Rho": mpmath.matrix(_hat(r).tolist()),
                "rho": mpmath.matrix(r)}
        kw = dict(identity=mpmath.eye(3), matmul=lambda a, b: a * b, scale=lambda s, m: s * m,
                  add=lambda a, b: a + b, rational=lambda q: mpmath.mpf(q.p) / q.q)
        want = [forms.evaluate(block, coeffs, mats, **kw) for block in row]
        want = np.hstack([np.array([[float(m[i, j]) for j in range(m.cols)]
                                    for i in range(3)]) for m in want])
    assert want.shape == (3, 7)
    for cols in (slice(0, 3), slice(3, 6), slice(6, 7)):
        w, g = want[:, cols], got[3:6, cols]
        assert np.abs(g - w).max() <= 8 * EPS64 * np.abs(w).max(), (cols, g - w)


IDENTITY = np.eye(4).reshape(1, 16)


@pytest.mark.parametrize("dtype", DTYPES)
def test_exact_at_the_identity(dtype):
    zero = np.zeros((2, 7), dtype)
    e = np.repeat(IDENTITY, 2, axis=0).astype(dtype)
    assert np.array_equal(target.run("Sim3", "exp", [zero], dtype), e)
    out = target.run("Sim3", "log", [e], dtype)
    assert out.dtype == np.dtype(dtype) and np.array_equal(out, np.zeros((2, 7), dtype))
    for op in ("jl", "jr", "jl_inv", "jr_inv"):
        out = target.run("Sim3", op, [zero], dtype)
        assert out.dtype == np.dtype(dtype)
        assert np.array_equal(out, np.repeat(np.eye(7, dtype=dtype).reshape(1, 49), 2, 0)), op
    for op in ("V", "V_inv"):
        assert np.array_equal(target.run("Sim3", op, [zero], dtype),
                              np.repeat(np.eye(3, dtype=dtype).reshape(1, 9), 2, 0))


SIM3_BOUNDS = {
    # (op, dtype): normwise eps at arbitrary points, principal angles
    ("exp", "float64"): 2.5, ("exp", "float32"): 2.5,
    ("log", "float64"): 2.5, ("log", "float32"): 3.5,
    ("V_inv", "float64"): 2.5, ("V_inv", "float32"): 2.5,
    ("jl", "float64"): 3.5, ("jl", "float32"): 3.5,
}


@settings(max_examples=25, deadline=None)
@given(
    u=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: sum(x * x for x in v) > 1e-2),
    log_theta=st.floats(-12, float(np.log10(3.1))),
    rho=st.tuples(*[st.floats(-1, 1)] * 3),
    log_scale=st.floats(-6, 6),
    lam=st.one_of(st.floats(-20, 20), st.floats(-1e-6, 1e-6)),
    dtype=st.sampled_from(DTYPES),
)
def test_sim3_any_point(u, log_theta, rho, log_scale, lam, dtype):
    """Sim(3) exp, log, W⁻¹ and J_l at an arbitrary (φ, ρ, λ), against the reference."""
    u = np.asarray(u) / np.linalg.norm(u)
    tau = np.concatenate([10.0**log_theta * u, 10.0**log_scale * np.asarray(rho), [lam]])
    tau = tau[None, :].astype(dtype)
    x = target.run("Sim3", "exp", [tau], dtype)
    for op, inputs in (("exp", [tau]), ("V_inv", [tau]), ("jl", [tau]), ("log", [x])):
        e = errors("Sim3", op, target.run("Sim3", op, inputs, dtype), inputs, dtype)
        assert np.nanmax(e, initial=0) <= SIM3_BOUNDS[(op, dtype)], (op, e)


GATE_POINTS = 60
"""Points per case for the gate below: every Sim(3) op × dtype × regime, kept small because
the reference's Jacobians of Sim(3) are its slowest operation."""


def test_exemplary_sim3_passes_the_gate(tmp_path):
    """Every Sim(3) operation, float64 and float32, every regime the harness samples: at most 4
    eps beyond what conditioning forces (the ``excess`` metric), as SO(3) and SE(3) are held in
    ``tests/harness/test_runner.py``, with no exception: J_l⁻¹ and W⁻¹ near their poles at
    θ = 2π stay within it too (their A and B are corrected for the rounding of θ)."""
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('metric = "excess"\ndefault = 4\n')
    assert main(["gate", "exemplary", "--group", "Sim3", "--budget", "quick",
                 "--n", str(GATE_POINTS), "--cache-dir", str(tmp_path / "cache"),
                 "--config", str(cfg)]) == 0
