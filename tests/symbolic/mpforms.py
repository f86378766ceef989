"""Independent high-precision references and an mpmath evaluator of derived Forms.

The references are mpmath.expm of Lie-algebra matrices, J_l = Σ adⁿ/(n+1)! as the top-right
block of expm([[ad, I], [0, 0]]), and ad itself from commutators of hat matrices — none of it
uses the derived formulas.
"""

from __future__ import annotations

from functools import cache

import mpmath
import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic.forms import BlockForm, Form, Product, evaluate

DPS = 60


def hat3(v):
    return mpmath.matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def col(v):
    return mpmath.matrix([[x] for x in v])


def norm(v):
    return mpmath.sqrt(sum(x * x for x in v))


def max_rel_diff(a, b):
    scale = max(max(abs(x) for x in b), mpmath.mpf(1))
    return max(abs(x - y) for x, y in zip(a, b)) / scale


@cache
def _fn(name: str):
    c = co.coefficient(name)
    return sp.lambdify(c.variables, c.definition, modules="mpmath")


def coefficient_value(name: str, theta, lam=None, *, dps: int = 200):
    """The closed form at ``dps`` digits (enough to beat the cancellation near θ = 0)."""
    c = co.coefficient(name)
    with mpmath.workdps(dps):
        args = [mpmath.mpf(theta)] if len(c.variables) == 1 else [mpmath.mpf(theta)]
        if c.variables == (co.LAM,):
            args = [mpmath.mpf(lam)]
        elif len(c.variables) == 2:
            args = [mpmath.mpf(theta), mpmath.mpf(lam)]
        return +_fn(name)(*args)


def series_value(name: str, theta, order: int = 40):
    coeffs = co.taylor(name, order)
    return sum(mpmath.mpf(int(r.p)) / int(r.q) * mpmath.mpf(theta) ** k
               for k, r in enumerate(coeffs))


def coefficients_for(form, theta, lam=None, *, near_zero_series: float = 0.0, dps: int = 200):
    out = {}
    for name in form.coefficient_names():
        c = co.coefficient(name)
        if c.variables == (co.THETA,) and abs(theta) < near_zero_series:
            out[name] = series_value(name, abs(theta))
        else:
            out[name] = coefficient_value(name, abs(theta), lam, dps=dps)
    return out


def _eval(form: Form | Product, coeffs, mats, n: int):
    return evaluate(
        form, coeffs, mats,
        identity=mpmath.eye(n),
        matmul=lambda a, b: a * b,
        scale=lambda s, m: s * m,
        add=lambda a, b: a + b,
        rational=lambda r: mpmath.mpf(int(r.p)) / int(r.q),
    )


def eval_form(form, coeffs, mats, n: int = 3):
    return _eval(form, coeffs, mats, n)


def eval_block(form: BlockForm, coeffs, mats, sizes: tuple[int, ...]):
    total = sum(sizes)
    out = mpmath.zeros(total, total)
    r0 = 0
    for i, row in enumerate(form.rows):
        c0 = 0
        for j, block in enumerate(row):
            if block is not None:
                value = _eval(block, coeffs, mats, sizes[i])
                for p in range(sizes[i]):
                    for q in range(sizes[j]):
                        out[r0 + p, c0 + q] = value[p, q] if hasattr(value, "rows") else value
            c0 += sizes[j]
        r0 += sizes[i]
    return out


def series_jacobian(ad):
    """Σ adⁿ/(n+1)! as the top-right block of expm([[ad, I], [0, 0]])."""
    n = ad.rows
    big = mpmath.zeros(2 * n, 2 * n)
    for i in range(n):
        big[i, n + i] = 1
        for j in range(n):
            big[i, j] = ad[i, j]
    e = mpmath.expm(big)
    return mpmath.matrix([[e[i, n + j] for j in range(n)] for i in range(n)])


def ad_from_bracket(hat, vee, xi, dof: int):
    """ad(ξ) column by column: ad(ξ) e_k = vee([ξ^, e_k^]) (commutators of hat matrices)."""
    X = hat(xi)
    out = mpmath.zeros(dof, dof)
    for k in range(dof):
        e = [mpmath.mpf(0)] * dof
        e[k] = mpmath.mpf(1)
        E = hat(e)
        v = vee(X * E - E * X)
        for i in range(dof):
            out[i, k] = v[i]
    return out


def flat(m):
    return [m[i, j] for i in range(m.rows) for j in range(m.cols)]
