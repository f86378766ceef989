"""BCH on so(3): the closed form log(exp(a^) exp(b^)) and its first-order forms.

Closed form, from the half-angle (unit quaternion) form of a rotation: the rotation vector φ
with angle θ = ‖φ‖ and axis n is the quaternion q(φ) = (cos(θ/2), sin(θ/2) n), and
exp(a^) exp(b^) is the rotation of the quaternion product q(a) q(b):

    w = w_a w_b − v_a · v_b,        v = w_a v_b + w_b v_a + v_a × v_b.

Back to a rotation vector: with q and −q the same rotation, take w ≥ 0 so the angle
2 atan2(‖v‖, w) lies in [0, π] (the principal Log), and φ = 2 atan2(‖v‖, w) v / ‖v‖.
Dividing v by w gives the Rodrigues (Gibbs) vector composition
g = (g_a + g_b + g_a × g_b) / (1 − g_a · g_b), g = tan(θ/2) n, which breaks down when the
composed angle reaches π; the quaternion route does not.

First order in a small increment δ (the Y-linear and X-linear parts of the BCH series):

    Log(Exp(φ) Exp(δ)) = φ + J_r⁻¹(φ) δ + O(‖δ‖²),
    Log(Exp(δ) Exp(φ)) = φ + J_l⁻¹(φ) δ + O(‖δ‖²).

``first_order_series`` evaluates J⁻¹ from the BCH series itself (the coefficients of the Lyndon
words X^n Y and X Y^n, i.e. of ad_X^n Y and (−1)^n ad_Y^n X), so it is an independent twin of
the closed forms ``reference.symbolic.so3.FORMS["jr_inv"/"jl_inv"]`` that ``first_order``
evaluates. The series converges for θ < 2π.

Numbers are mpmath numbers of the context ``ctx`` (``mpmath.mp`` by default, at its precision).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from functools import cache
from typing import Any

import mpmath

from reference.symbolic import bch as bch_series

SIDES = ("right", "left")


def hat(v: Sequence[Any], ctx: Any = mpmath.mp) -> Any:
    """v^: the skew matrix with v^ w = v × w."""
    x, y, z = (ctx.mpf(c) for c in v)
    return ctx.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def vee(m: Any) -> list[Any]:
    """The inverse of ``hat`` (reads the skew part; m is assumed skew)."""
    return [m[2, 1], m[0, 2], m[1, 0]]


def _check3(name: str, v: Sequence[Any]) -> None:
    if len(v) != 3:
        raise ValueError(f"{name} must have 3 components, got {len(v)}")


def quaternion(phi: Sequence[Any], ctx: Any = mpmath.mp) -> tuple[Any, list[Any]]:
    """q(φ) = (cos(θ/2), sin(θ/2)/θ · φ), θ = ‖φ‖; sin(θ/2)/θ → 1/2 as θ → 0."""
    _check3("phi", phi)
    p = [ctx.mpf(c) for c in phi]
    theta = ctx.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)
    half = theta / 2
    s = ctx.sinc(half) / 2  # sin(θ/2)/θ without dividing by θ
    return ctx.cos(half), [s * c for c in p]


def quaternion_product(
    qa: tuple[Any, list[Any]], qb: tuple[Any, list[Any]]
) -> tuple[Any, list[Any]]:
    """(w_a w_b − v_a·v_b, w_a v_b + w_b v_a + v_a × v_b): the rotation R(qa) R(qb)."""
    wa, (ax, ay, az) = qa
    wb, (bx, by, bz) = qb
    w = wa * wb - (ax * bx + ay * by + az * bz)
    v = [
        wa * bx + wb * ax + (ay * bz - az * by),
        wa * by + wb * ay + (az * bx - ax * bz),
        wa * bz + wb * az + (ax * by - ay * bx),
    ]
    return w, v


def log_quaternion(q: tuple[Any, list[Any]], ctx: Any = mpmath.mp) -> list[Any]:
    """The principal rotation vector of the unit quaternion q (angle in [0, π]).

    At angle exactly π (w = 0) both ±φ are valid; this returns the one along v.
    """
    w, v = q
    if w < 0:
        w, v = -w, [-c for c in v]
    s = ctx.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    if s == 0:
        return [ctx.zero, ctx.zero, ctx.zero]
    factor = 2 * ctx.atan2(s, w) / s
    return [factor * c for c in v]


def compose(a: Sequence[Any], b: Sequence[Any], ctx: Any = mpmath.mp) -> list[Any]:
    """log(exp(a^) exp(b^))^∨, principal (‖result‖ ≤ π), through the half-angle form."""
    _check3("a", a)
    _check3("b", b)
    return log_quaternion(quaternion_product(quaternion(a, ctx), quaternion(b, ctx)), ctx)


def _check_side(side: str) -> None:
    if side not in SIDES:
        raise ValueError(f"side must be one of {', '.join(SIDES)}, got {side!r}")


@cache
def jacobian_inverse_coefficients(side: str, degree: int) -> tuple[Fraction, ...]:
    """c_0 … c_{degree−1} with J⁻¹(φ) = Σ c_n (φ^)^n, read off the BCH series.

    Right: the coefficient of P(X^n Y) = ad_X^n Y (X = φ, Y = δ). Left: that of
    P(X Y^n) = [[X,Y],…,Y] = (−1)^n ad_Y^n X (Y = φ, X = δ), hence the sign (−1)^n. On so(3)
    ad_φ acts on vectors as φ^.
    """
    _check_side(side)
    coefficients = [Fraction(0)] * degree
    for t in bch_series.bch_linear("Y" if side == "right" else "X", degree):
        n = t.degree - 1
        if side == "right" and t.word == "X" * n + "Y":
            coefficients[n] = t.coefficient
        elif side == "left" and t.word == "X" + "Y" * n:
            coefficients[n] = t.coefficient * (-1) ** n
        else:
            raise AssertionError(f"unexpected linear term {t}")
    return tuple(coefficients)


def first_order_series(
    phi: Sequence[Any], delta: Sequence[Any], side: str = "right", degree: int = 20,
    ctx: Any = mpmath.mp,
) -> list[Any]:
    """φ + J⁻¹(φ) δ with J⁻¹ the BCH series truncated after ``degree`` (θ < 2π)."""
    _check3("phi", phi)
    _check3("delta", delta)
    c = jacobian_inverse_coefficients(side, degree)
    p = hat(phi, ctx)
    term = ctx.matrix([ctx.mpf(x) for x in delta])
    total = ctx.matrix([ctx.mpf(x) for x in phi])
    for n, cn in enumerate(c):
        if n:
            term = p * term
        if cn:
            total += (ctx.mpf(cn.numerator) / cn.denominator) * term
    return [total[i] for i in range(3)]


def first_order(
    phi: Sequence[Any], delta: Sequence[Any], side: str = "right", ctx: Any = mpmath.mp
) -> list[Any]:
    """φ + J⁻¹(φ) δ with J⁻¹ the closed form ``reference.symbolic.so3.FORMS["jr_inv"/"jl_inv"]``.

    Coefficient functions are evaluated from their definitions in
    ``reference.symbolic.coefficients`` (so θ must stay away from their removable
    singularities at 0 at the working precision; use ``first_order_series`` there).
    """
    _check3("phi", phi)
    _check3("delta", delta)
    _check_side(side)
    import sympy as sp

    from reference.symbolic import coefficients, forms

    name = "jr_inv" if side == "right" else "jl_inv"
    try:
        from reference.symbolic import so3

        form = so3.FORMS[name]
    except (ImportError, AttributeError, KeyError) as exc:
        raise RuntimeError(
            f"first_order needs reference.symbolic.so3.FORMS[{name!r}] ({exc}); "
            "first_order_series gives the same from the BCH series"
        ) from exc
    p = [ctx.mpf(x) for x in phi]
    theta = ctx.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)
    values = {}
    for name in form.coefficient_names():
        coefficient = coefficients.coefficient(name)
        f = sp.lambdify(coefficient.variables, coefficient.definition, modules="mpmath")
        values[name] = ctx.mpf(f(theta))
    jinv = forms.evaluate(
        form, values, {"Phi": hat(phi, ctx)},
        identity=ctx.eye(3),
        matmul=lambda a, b: a * b,
        scale=lambda s, m: s * m,
        add=lambda a, b: a + b,
        rational=lambda r: ctx.mpf(r.p) / r.q,
    )
    out = ctx.matrix(p) + jinv * ctx.matrix([ctx.mpf(x) for x in delta])
    return [out[i] for i in range(3)]
