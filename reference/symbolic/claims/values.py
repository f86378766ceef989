"""Values of declared symbols: sympy parametrizations for proofs, random points for numbers.

Symbolically a unit 3-vector is (uₓ, u_y, √(1 − uₓ² − u_y²)), so |u| = 1 needs no rewriting; a
3-vector is r·u with r > 0 (so its norm is r); a 3×3 rotation is the Cayley transform
(I + K)(I − K)⁻¹ of K = [a×], which covers every rotation but those by π (a set of measure zero,
so an identity of continuous functions proven there holds everywhere).

Numerically every symbol is drawn at random inside its interval, away from the ends (2 % of the
width), vector norms up to 3 so that identities true only to some order are caught; rotations
are mpmath.expm of a random [φ×] with |φ| < 3.
"""

from __future__ import annotations

import random
from typing import Any

import mpmath
import sympy as sp

from reference.symbolic.claims.format import Claim, Symbol


def symbolic_value(sym: Symbol) -> Any:
    name = sym.name
    if sym.kind == "scalar":
        return sp.Symbol(name, positive=True) if sym.positive else sp.Symbol(name, real=True)
    n = sym.shape[0]
    if sym.kind in ("unit", "vector"):
        if n == 1:
            comps = [sp.Integer(1)] if sym.kind == "unit" else [sp.Symbol(f"{name}_0", real=True)]
            return sp.Matrix(comps)
        head = [sp.Symbol(f"{name}_{i}", real=True) for i in range(n - 1)]
        if sym.kind == "vector" and n != 3:
            return sp.Matrix([*head, sp.Symbol(f"{name}_{n - 1}", real=True)])
        unit = sp.Matrix([*head, sp.sqrt(1 - sum(x**2 for x in head))])
        if sym.kind == "unit":
            return unit
        return sp.Symbol(f"|{name}|", positive=True) * unit
    if sym.kind == "matrix":
        r, c = sym.shape
        return sp.Matrix(r, c, lambda i, j: sp.Symbol(f"{name}_{i}{j}", real=True))
    if sym.kind == "rotation":
        a = [sp.Symbol(f"{name}_a{i}", real=True) for i in range(3)]
        k = sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        eye = sp.eye(3)
        return ((eye + k) * (eye - k).inv(method="ADJ")).applyfunc(sp.cancel)
    raise AssertionError(sym.kind)


def _uniform(rng: random.Random, lo: float, hi: float) -> Any:
    margin = 0.02 * (hi - lo)
    return mpmath.mpf(rng.uniform(lo + margin, hi - margin))


def _direction(rng: random.Random, n: int) -> list[Any]:
    while True:
        v = [mpmath.mpf(rng.gauss(0, 1)) for _ in range(n)]
        norm = mpmath.sqrt(sum(x * x for x in v))
        if norm > 0.1:
            return [x / norm for x in v]


def numeric_value(sym: Symbol, rng: random.Random) -> Any:
    if sym.kind == "scalar":
        return _uniform(rng, *sym.interval)
    n = sym.shape[0]
    if sym.kind == "unit":
        return mpmath.matrix([[x] for x in _direction(rng, n)])
    if sym.kind == "vector":
        lo, hi = sym.interval
        r = _uniform(rng, max(lo, 0.0), hi)
        return mpmath.matrix([[r * x] for x in _direction(rng, n)])
    if sym.kind == "matrix":
        r, c = sym.shape
        lo, hi = sym.interval
        return mpmath.matrix([[_uniform(rng, lo, hi) for _ in range(c)] for _ in range(r)])
    if sym.kind == "rotation":
        angle = _uniform(rng, *sym.interval)
        x, y, z = (angle * d for d in _direction(rng, 3))
        return mpmath.expm(mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]]))
    raise AssertionError(sym.kind)


def sample_point(claim: Claim, rng: random.Random) -> dict[str, Any]:
    return {name: numeric_value(sym, rng) for name, sym in claim.symbols.items()}


def scaled(point: dict[str, Any], small: tuple[str, ...], t: Any) -> dict[str, Any]:
    """The point with each small symbol multiplied by t."""
    return {k: (v * t if k in small else v) for k, v in point.items()}
