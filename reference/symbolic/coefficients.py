"""Scalar coefficient functions of the closed forms (A, B, C, D, …).

Each coefficient has a closed-form definition in θ (and λ for Sim(3)); its exact rational
Taylor coefficients, general term and the proof that closed form and series agree live here.
Other layers refer to coefficients by name only.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

THETA = sp.Symbol("theta", positive=True)
LAM = sp.Symbol("lambda", real=True)


@dataclass(frozen=True)
class Coefficient:
    name: str
    definition: sp.Expr
    variables: tuple[sp.Symbol, ...]
    description: str


def _c(name: str, expr: sp.Expr, description: str, variables=(THETA,)) -> Coefficient:
    return Coefficient(name, expr, tuple(variables), description)


_A = sp.sin(THETA) / THETA
_B = (1 - sp.cos(THETA)) / THETA**2

COEFFICIENTS: dict[str, Coefficient] = {
    c.name: c
    for c in (
        _c("A", _A, "sin θ/θ: the Φ coefficient of R"),
        _c("B", _B, "(1 − cos θ)/θ²: the Φ² coefficient of R, the Φ coefficient of V"),
        _c("C", (THETA - sp.sin(THETA)) / THETA**3, "(θ − sin θ)/θ³ = (1 − A)/θ²"),
        _c("D", (1 - _A / (2 * _B)) / THETA**2, "(1 − A/(2B))/θ²: the Φ² coefficient of V⁻¹"),
    )
}


def coefficient(name: str) -> Coefficient:
    try:
        return COEFFICIENTS[name]
    except KeyError:
        raise KeyError(
            f"unknown coefficient {name!r}; known: {', '.join(COEFFICIENTS)}"
        ) from None
