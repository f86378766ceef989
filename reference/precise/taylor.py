"""Coefficient functions near their removable singularity at θ = 0, by exact Taylor series
with a rigorous truncation bound.

The closed forms (1 − cos θ)/θ² and the like cancel catastrophically near 0; their series
Σ c_k θᵏ (exact rationals from ``reference.symbolic.coefficients.taylor``) do not. The tail is
bounded by Cauchy's estimate: f is analytic in |z| < R (its nearest pole, from the
coefficient's declared singularities, is at least π away), so with ρ < R and
M ≥ max_{|z|=ρ} |f(z)|, |c_k| ≤ M/ρᵏ and for |θ| ≤ r < ρ

    |Σ_{k>N} c_k θᵏ| ≤ M (r/ρ)^(N+1) / (1 − r/ρ).

M is computed once per coefficient with Acb: the compiled closed form on 256 complex balls
that cover the circle |z| = ρ (none contains 0, where the closed form is 0/0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache

import sympy as sp
from flint import acb, arb, ctx

from reference.precise.compile import Program
from reference.symbolic import coefficients as co

RHO = 1
"""Radius of the Cauchy circle: below every pole of the θ-coefficients (π, 2π)."""
R_MAX = 2.0**-6
"""Series used for |θ| ≤ R_MAX (closed form above, where the cancellation costs ≤ ~30 bits)."""
ARCS = 256


def nearest_pole(name: str) -> float:
    """|nearest pole| of the coefficient (k = 1 for periodic poles); inf if entire."""
    best = math.inf
    for s in co.coefficient(name).singularities:
        if s.kind == "pole":
            point = s.point.subs(co.KP, 1)
            best = min(best, abs(float(point)))
    return best


@cache
def cauchy_bound(name: str) -> arb:
    """M ≥ max |f| on |z| = RHO, certified (computed at 64 bits, an upper bound at any)."""
    if not nearest_pole(name) > RHO:
        raise ValueError(f"coefficient {name!r} has a pole within |θ| ≤ {RHO}")
    program = Program([co.coefficient(name).definition], [co.THETA])
    saved = ctx.prec
    ctx.prec = 64
    try:
        half = arb.pi() / ARCS  # half the angle of one arc
        # a disc about ρe^{iα} of radius ρ·2 sin(half/2)·(1+) covers the arc α ± half
        radius = (2 * (half / 2).sin() * RHO * arb(1.0001)).abs_upper()
        best = arb(0)
        for k in range(ARCS):
            alpha = 2 * arb.pi() * k / ARCS
            mid = acb(alpha.cos() * RHO, alpha.sin() * RHO)
            z = acb(arb(mid.real.mid(), radius), arb(mid.imag.mid(), radius))
            z = acb(z.real + arb(0, mid.real.rad()), z.imag + arb(0, mid.imag.rad()))
            (value,) = program(z, kind=acb)
            if not value.is_finite():
                raise ValueError(f"coefficient {name!r} is not bounded on |θ| = {RHO}")
            best = best.max(abs(value).abs_upper())
        return best.abs_upper()
    finally:
        ctx.prec = saved


_EXPANDED: dict[str, tuple[sp.Rational, ...]] = {}


def _rationals(name: str, order: int, bits: int | None = None) -> tuple[sp.Rational, ...]:
    """c_0..c_order of ``name``'s exact series: a prefix of the longest expansion made so far,
    which grows at least twofold (up to what ``bits`` can need at R_MAX) when a longer one is
    asked for. The orders asked for climb with the precision and the point (16, 32, 48 … 336
    for Sim(3)'s log_R as points go to 2048 bits); expanded afresh each time they cost 5.4 s of
    exact arithmetic for that one coefficient, 5 s more than the longest alone. The prefix of a
    longer exact expansion is the shorter one."""
    have = _EXPANDED.get(name)
    if have is None or len(have) <= order:
        grow = order if have is None else max(order, 2 * (len(have) - 1))
        if bits is not None:
            grow = min(grow, max(order, terms_needed(bits + 8)))
        have = _EXPANDED[name] = tuple(co.taylor(name, grow))
    return have[:order + 1]


def terms_needed(bits: int) -> int:
    """N with (R_MAX/RHO)^(N+1) ≤ 2^−bits."""
    return max(2, math.ceil(bits / -math.log2(R_MAX / RHO)))


_COEFFS: dict[tuple[str, int, int], tuple[list[arb], bool, arb]] = {}


def _prepared(name: str, bits: int, order: int) -> tuple[list[arb], bool, arb]:
    """(coefficients c_0..c_order at this precision, whether f is even, M)."""
    key = (name, bits, order)
    cached = _COEFFS.get(key)
    if cached is None:
        rationals = _rationals(name, order, bits)
        even = all(c == 0 for c in rationals[1::2])
        cached = ([arb(int(c.p)) / int(c.q) for c in rationals], even, cauchy_bound(name))
        _COEFFS[key] = cached
    return cached


def order_for(bits: int, log_r: float) -> int:
    """The series order to prepare for |θ| ≤ 2^log_r at ``bits``: the fewest terms whose tail
    is below 2^−(bits+8) there, rounded up to a multiple of 16 (few distinct expansions, each
    exact and cached) and never more than the worst case |θ| = R_MAX needs. The exact rational
    series is costly to expand (the order-684 one that 4096 bits need at R_MAX took minutes),
    while a tiny θ needs only a handful of terms at any precision."""
    worst = terms_needed(bits + 8)
    need = math.ceil((bits + 8) / -log_r) if log_r < 0 else worst
    return min(worst, max(16, -(-need // 16) * 16))


def evaluate(names: Sequence[str], theta: arb) -> list[arb]:
    """f(θ) for each coefficient, |θ| ≤ R_MAX: the series to N terms plus the Cauchy tail as
    radius (N the fewest terms whose tail bound is below 2^−(prec+8) at this |θ|)."""
    r = abs(theta).abs_upper()
    if not r <= R_MAX:
        raise ValueError(f"series for {', '.join(names)} used at |θ| = {theta} > {R_MAX}")
    bits = ctx.prec
    if r.is_zero():
        return [_prepared(name, bits, 2)[0][0] for name in names]
    rf = float(r)
    log_r = math.log2(rf) if rf > 0 else -1075.0
    order = order_for(bits, log_r)
    prepared = [_prepared(name, bits, order) for name in names]
    q = r / RHO
    t2 = theta * theta
    out = []
    for cs, even, m in prepared:
        n = min(len(cs) - 1, math.ceil((bits + 8) / -log_r))
        if even:  # odd coefficients vanish: Horner in θ² over c_0, c_2, …, c_(≤N)
            evens = cs[0:n + 1:2]
            total = evens[-1]
            for c in reversed(evens[:-1]):
                total = total * t2 + c
        else:
            total = cs[n]
            for c in reversed(cs[:n]):
                total = total * theta + c
        tail = (m * q ** (n + 1) / (1 - q)).abs_upper()
        out.append(total + arb(0, tail))
    return out
