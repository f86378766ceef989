"""Proving a scalar expression is identically zero, by polynomial reduction.

The expression is turned into a polynomial: each family of trigonometric functions of one
argument becomes two symbols S, C with S² + C² = 1 (after writing sin(kη), cos(kη) as
polynomials in sin η, cos η), each square root √b becomes a symbol P with P² = b, each
exp(kλ) becomes Eᵏ, and any other function is an independent symbol. The numerator of the
result is reduced modulo the Gröbner basis of those relations: remainder zero proves the
identity wherever both sides are defined (treating leftover functions as free symbols only
makes the test stricter). A non-zero remainder proves nothing; the caller then turns to
numbers.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from fractions import Fraction
from math import gcd, lcm

import sympy as sp


class Timeout(Exception):
    pass


@contextmanager
def time_limit(seconds: float):
    """Raise :class:`Timeout` after ``seconds`` (only in the main thread; else unlimited)."""
    if seconds <= 0 or threading.current_thread() is not threading.main_thread() or not hasattr(
        signal, "setitimer"
    ):
        yield
        return

    def handler(signum, frame):
        raise Timeout()

    previous = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _split(arg: sp.Expr) -> tuple[Fraction, sp.Expr]:
    coeff, rest = arg.as_coeff_Mul()
    if isinstance(coeff, sp.Rational):
        return Fraction(int(coeff.p), int(coeff.q)), rest
    return Fraction(1), arg


def _unit(coeffs: list[Fraction]) -> Fraction:
    num = 0
    den = 1
    for c in coeffs:
        num = gcd(num, abs(c.numerator))
        den = lcm(den, c.denominator)
    return Fraction(num, den)


def polynomialize(expr: sp.Expr) -> tuple[sp.Expr, list[sp.Expr], list[sp.Symbol]]:
    """(expression in new symbols, relations that vanish, the symbols to eliminate first)."""
    relations: list[sp.Expr] = []
    eliminate: list[sp.Symbol] = []
    expr = expr.rewrite(sp.cos, sp.sin) if expr.has(sp.tan, sp.cot) else expr
    expr = expr.replace(lambda e: isinstance(e, sp.tan), lambda e: sp.sin(e.args[0]) / sp.cos(
        e.args[0]))
    # trigonometric families; sin(a + b) is first expanded so that a and b are families
    expr = expr.replace(lambda e: isinstance(e, sp.sin | sp.cos) and sp.expand(e.args[0]).is_Add,
                        lambda e: sp.expand_trig(type(e)(sp.expand(e.args[0]))))
    trig = [e for e in expr.atoms(sp.sin, sp.cos)]
    families: dict[sp.Expr, list[Fraction]] = {}
    for e in trig:
        c, base = _split(e.args[0])
        families.setdefault(base, []).append(c)
    for base, cs in families.items():
        unit = _unit(cs)
        eta = sp.Dummy("eta")
        s, c = sp.Dummy("S"), sp.Dummy("C")
        mapping = {}
        for e in trig:
            k, b = _split(e.args[0])
            if b == base:
                n = int(k / unit)
                inner = sp.expand_trig(type(e)(n * eta))
                mapping[e] = inner.subs({sp.sin(eta): s, sp.cos(eta): c})
        expr = expr.xreplace(mapping)
        relations.append(s**2 + c**2 - 1)
        eliminate += [s]
    # exponentials
    exps = list(expr.atoms(sp.exp))
    groups: dict[sp.Expr, list[Fraction]] = {}
    for e in exps:
        c, base = _split(e.args[0])
        groups.setdefault(base, []).append(c)
    for base, cs in groups.items():
        unit = _unit(cs)
        x = sp.Dummy("E", positive=True)
        mapping = {}
        for e in exps:
            k, b = _split(e.args[0])
            if b == base:
                mapping[e] = x ** int(k / unit)
        expr = expr.xreplace(mapping)
    # square roots (and other half-integer powers)
    roots = [p for p in expr.atoms(sp.Pow) if isinstance(p.exp, sp.Rational) and p.exp.q == 2]
    bases: dict[sp.Expr, sp.Symbol] = {}
    mapping = {}
    for p in roots:
        if p.base not in bases:
            bases[p.base] = sp.Dummy("P")
        mapping[p] = bases[p.base] ** int(p.exp * 2)
    expr = expr.xreplace(mapping)
    for base, sym in bases.items():
        relations.append(sym**2 - base)
        eliminate.append(sym)
    # anything else is an independent symbol
    others = {f: sp.Dummy("F") for f in expr.atoms(sp.Function)}
    expr = expr.xreplace(others)
    return expr, relations, eliminate


def is_zero(expr: sp.Expr) -> bool:
    """True when ``expr`` is proven identically zero (see the module docstring)."""
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    poly_expr, relations, eliminate = polynomialize(expr)
    numer, _ = sp.together(poly_expr).as_numer_denom()
    numer = sp.expand(numer)
    if numer == 0:
        return True
    if numer.atoms(sp.Function) or any(not p.exp.is_Integer for p in numer.atoms(sp.Pow)):
        return False
    if not relations:
        return False
    symbols = numer.free_symbols.union(*(r.free_symbols for r in relations))
    others = sorted(symbols - set(eliminate), key=str)
    gens = [*eliminate, *others]
    basis = sp.groebner(relations, *gens, order="lex")
    _, remainder = basis.reduce(numer)
    return sp.expand(remainder) == 0
