"""Named scalar coefficients (A, B, C, D, E, …) of ``reference.symbolic.coefficients`` as Arb
balls at an angle θ: the exact Taylor series with its Cauchy tail near θ = 0
(``reference.precise.taylor``), the compiled closed form elsewhere.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

from flint import arb, ctx

from reference.precise import taylor
from reference.precise.compile import Program
from reference.symbolic import coefficients as co

GUARD_BITS = 48
"""Extra bits for closed forms at |θ| > taylor.R_MAX = 2⁻⁶, where (1 − cos θ) and 1 − A/(2B)
cancel at most ~24 bits and SE(3)'s Q21 (θ⁵ in its denominator) ~30."""


@cache
def program(names: tuple[str, ...]) -> Program:
    for n in names:
        if co.coefficient(n).variables != (co.THETA,):
            raise ValueError(f"coefficient {n!r} is not a function of θ alone")
    return Program([co.coefficient(n).definition for n in names], [co.THETA])


@cache
def _has_removable_zero(name: str) -> bool:
    return any(s.kind == "removable" and s.point == 0 for s in co.coefficient(name).singularities)


def at(names: Sequence[str], theta: arb) -> list[arb]:
    """The coefficients ``names`` at θ (a ball with θ ≥ 0)."""
    names = tuple(names)
    if abs(theta) <= R_MAX_BALL:
        near = tuple(n for n in names if _has_removable_zero(n))
        if near:
            rest = tuple(n for n in names if n not in near)
            values = dict(zip(near, taylor.evaluate(near, theta)))
            if rest:
                values.update(zip(rest, _closed(rest, theta)))
            return [values[n] for n in names]
    return _closed(names, theta)


R_MAX_BALL = arb(taylor.R_MAX)  # exact: R_MAX is a power of two


def _closed(names: tuple[str, ...], theta: arb) -> list[arb]:
    saved = ctx.prec
    ctx.prec = saved + GUARD_BITS
    try:
        values = program(names)(theta)
    finally:
        ctx.prec = saved
    return [+v for v in values]


@cache
def program2(names: tuple[str, ...]) -> Program:
    return Program([co.coefficient(n).definition for n in names], [co.THETA, co.LAM])


def at2(names: Sequence[str], theta: arb, lam: arb) -> list[arb]:
    """(θ, λ) coefficients by their closed forms, for |θ|, |λ| > taylor.R_MAX only (the
    removable lines θ = 0 and λ = 0 are left to the caller's other path)."""
    names = tuple(names)
    if not (abs(theta) > taylor.R_MAX and abs(lam) > taylor.R_MAX):
        raise ValueError("closed (θ, λ) forms are used only away from θ = 0 and λ = 0")
    saved = ctx.prec
    ctx.prec = saved + GUARD_BITS
    try:
        values = program2(names)(theta, lam)
    finally:
        ctx.prec = saved
    return [+v for v in values]
