"""Closed forms as data: sums of coefficient × word over a group's structural matrices.

A derived closed form such as R = I + A(θ) Φ + B(θ) Φ² is stored as a ``Form``: a tuple of
``Term(coefficient, word)``, where ``coefficient`` is the name of a scalar coefficient function
in ``reference.symbolic.coefficients`` (or an exact rational) and ``word`` is a product of
structural matrices named by strings (``()`` is the identity). Block matrices (SE(3)'s 6×6
Jacobians, say) are a ``BlockForm`` of Forms, ``None`` standing for a zero block.

The symbolic layer derives these from the exponential series; ``reference.precise`` evaluates
them with its own number type through ``evaluate``. Nothing downstream retypes a formula.

Structural matrices used by the groups (each module documents its own):

``Phi``   φ^, the 3×3 skew matrix of the rotation vector (``J`` for the 2×2 generator of SO(2))
``Rho``   ρ^, the 3×3 skew matrix of the translation part
``rho``   ρ as a 3×1 column
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import sympy as sp


@dataclass(frozen=True)
class Term:
    coefficient: str | sp.Rational
    word: tuple[str, ...] = ()

    def __str__(self) -> str:
        word = "·".join(self.word) if self.word else "I"
        return f"{self.coefficient}·{word}"


@dataclass(frozen=True)
class Form:
    terms: tuple[Term, ...]

    def coefficient_names(self) -> set[str]:
        return {t.coefficient for t in self.terms if isinstance(t.coefficient, str)}

    def __str__(self) -> str:
        return " + ".join(str(t) for t in self.terms) or "0"


@dataclass(frozen=True)
class Product:
    """``coefficient`` · factors[0] · factors[1] · … (e.g. −J⁻¹ Q J⁻¹ in SE(3)'s J_l⁻¹)."""

    factors: tuple[Form, ...]
    coefficient: sp.Rational = sp.Integer(1)

    def coefficient_names(self) -> set[str]:
        return set().union(*(f.coefficient_names() for f in self.factors))

    def __str__(self) -> str:
        return f"{self.coefficient}·" + "·".join(f"({f})" for f in self.factors)


@dataclass(frozen=True)
class BlockForm:
    rows: tuple[tuple[Form | Product | None, ...], ...]

    def coefficient_names(self) -> set[str]:
        names: set[str] = set()
        for row in self.rows:
            for block in row:
                if block is not None:
                    names |= block.coefficient_names()
        return names


def evaluate(
    form: Form | Product,
    coefficients: Mapping[str, Any],
    matrices: Mapping[str, Any],
    *,
    identity: Any,
    matmul: Callable[[Any, Any], Any],
    scale: Callable[[Any, Any], Any],
    add: Callable[[Any, Any], Any],
    rational: Callable[[sp.Rational], Any],
) -> Any:
    """Evaluate ``form`` with any number type.

    ``coefficients`` maps coefficient names to scalar values, ``matrices`` maps structural
    names to matrices; ``identity`` is the identity of the right size (used for the empty word;
    a form whose words are all non-empty never needs it to be square); the callables supply the
    arithmetic of the backend (sympy, mpmath, Arb, numpy…).
    """
    if isinstance(form, Product):
        kw = dict(identity=identity, matmul=matmul, scale=scale, add=add, rational=rational)
        value = evaluate(form.factors[0], coefficients, matrices, **kw)
        for factor in form.factors[1:]:
            value = matmul(value, evaluate(factor, coefficients, matrices, **kw))
        return scale(rational(sp.Rational(form.coefficient)), value)
    total = None
    for term in form.terms:
        if term.word:
            value = matrices[term.word[0]]
            for name in term.word[1:]:
                value = matmul(value, matrices[name])
        else:
            value = identity
        c = term.coefficient
        scalar = coefficients[c] if isinstance(c, str) else rational(sp.Rational(c))
        value = scale(scalar, value)
        total = value if total is None else add(total, value)
    if total is None:
        raise ValueError("empty form")
    return total


def evaluate_sympy(form: Form | Product, coefficients: Mapping[str, sp.Expr],
                   matrices: Mapping[str, sp.Matrix], n: int) -> sp.Matrix:
    """``evaluate`` with sympy matrices (exact, for symbolic checks)."""
    return evaluate(
        form, coefficients, matrices,
        identity=sp.eye(n),
        matmul=lambda a, b: a * b,
        scale=lambda s, m: s * m,
        add=lambda a, b: a + b,
        rational=lambda r: r,
    )
