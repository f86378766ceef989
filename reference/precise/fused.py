"""Closed forms of a rotation vector (and translation), as one straight-line program each.

A form such as R = I + A Φ + B Φ² is evaluated by ``reference.symbolic.forms.evaluate_sympy``
on symbolic structural matrices of φ = (φ_x, φ_y, φ_z) (Φ = φ^, Φᵀ, φφᵀ, the column φ) and of
ρ (P = ρ^, Pᵀ, the column ρ: SE(3), Sim(3)), with symbols for its coefficients; the entries,
as sympy expressions in the tangent and the coefficients, are compiled once by
``compile.Program`` (shared subexpressions once). A point then costs its coefficients
(``coeffs``: closed forms, or the exact series near θ = 0) and one run of that program,
rather than building matrices and multiplying them one Python call at a time.

The formula is the derived one, unchanged: only the order of the exact operations differs from
``formeval``'s (sympy collects the terms of each entry), so the balls differ, never the value
they contain.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from flint import arb, arb_mat

from reference.precise import coeffs
from reference.precise.compile import Program
from reference.precise.formeval import coefficient_names, matrix_names
from reference.symbolic.forms import BlockForm, Form, Product, evaluate_sympy

PHI = sp.symbols("phi_x phi_y phi_z", real=True)
RHO = sp.symbols("rho_x rho_y rho_z", real=True)
_OF_RHO = frozenset({"Rho", "RhoT", "rho"})


def _skew(v: Sequence[sp.Symbol]) -> sp.Matrix:
    x, y, z = v
    return sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _structures() -> dict[str, sp.Matrix]:
    phi, rho = sp.Matrix(PHI), sp.Matrix(RHO)
    return {"Phi": _skew(PHI), "PhiT": _skew(PHI).T, "phiphiT": phi * phi.T, "phi": phi,
            "Rho": _skew(RHO), "RhoT": _skew(RHO).T, "rho": rho}


class _Steps:
    """Intermediate matrices of a Product, as fresh symbols bound to their entries: each factor
    (and each partial product) is one step of the program, so a product's entries are sums of
    products of symbols rather than the expanded expressions of its factors."""

    def __init__(self) -> None:
        self.groups: list[tuple[list[sp.Symbol], list[sp.Expr]]] = []

    def bind(self, m: sp.Matrix) -> sp.Matrix:
        k = len(self.groups)
        symbols = [sp.Symbol(f"_step{k}_{i}", real=True) for i in range(len(m))]
        self.groups.append((symbols, list(m)))
        return sp.Matrix(m.rows, m.cols, symbols)


def _evaluate(form: Form | Product | BlockForm, coefficients: dict[str, sp.Expr],
              matrices: dict[str, sp.Matrix], sizes: Sequence[int], steps: _Steps) -> sp.Matrix:
    if isinstance(form, BlockForm):
        rows = []
        for i, row in enumerate(form.rows):
            blocks = [sp.zeros(sizes[i], sizes[j]) if entry is None
                      else _evaluate(entry, coefficients, matrices, (sizes[i],), steps)
                      for j, entry in enumerate(row)]
            rows.append(sp.Matrix.hstack(*blocks))
        return sp.Matrix.vstack(*rows)
    if isinstance(form, Product):
        # the generic evaluator's order: the factors left to right, the rational last
        value = steps.bind(evaluate_sympy(form.factors[0], coefficients, matrices, sizes[0]))
        for factor in form.factors[1:]:
            right = steps.bind(evaluate_sympy(factor, coefficients, matrices, sizes[0]))
            value = steps.bind(value * right)
        return value * sp.Rational(form.coefficient)
    return evaluate_sympy(form, coefficients, matrices, sizes[0])


def program(form: Form | Product | BlockForm, sizes: tuple[int, ...] = (3,)) -> Program:
    """``_program``, compiled once per form and looked up by the form's identity (hashing a
    form walks all its terms; the entry keeps the form, so its id cannot be reused while
    cached)."""
    key = (id(form), sizes)
    hit = _PROGRAMS.get(key)
    if hit is None or hit[0] is not form:
        hit = _PROGRAMS[key] = (form, _program(form, sizes))
    return hit[1]


_PROGRAMS: dict[tuple[int, tuple[int, ...]], tuple[object, Program]] = {}


def _program(form: Form | Product | BlockForm, sizes: tuple[int, ...]) -> Program:
    """The program of ``form``'s entries (row-major) in the variables φ_x, φ_y, φ_z, then
    ρ_x, ρ_y, ρ_z if the form uses ρ (``uses_rho``), then its coefficients in
    ``formeval.coefficient_names`` order; ``sizes`` are the block sizes of a BlockForm (a plain
    form is ``sizes[0]`` rows)."""
    structures = _structures()
    missing = matrix_names(form) - set(structures)
    if missing:
        raise ValueError(f"no symbolic structural matrix for {sorted(missing)}")
    names = coefficient_names(form)
    symbols = [sp.Symbol(f"coefficient_{n}", real=True) for n in names]
    matrices = {k: structures[k] for k in matrix_names(form)}
    steps = _Steps()
    value = _evaluate(form, dict(zip(names, symbols)), matrices, sizes, steps)
    tangent = [*PHI, *RHO] if uses_rho(form) else [*PHI]
    return Program(list(value), [*tangent, *symbols], steps.groups)


def uses_rho(form: Form | Product | BlockForm) -> bool:
    return bool(matrix_names(form) & _OF_RHO)


def run(form: Form | Product | BlockForm, tangent: Sequence[arb],
        coefficients: Sequence[arb], sizes: tuple[int, ...] = (3,)) -> list[arb]:
    """The form's entries (row-major) at the tangent (φ, then ρ if the form uses it) with the
    coefficient values given in ``formeval.coefficient_names`` order."""
    return program(form, sizes)(*tangent, *coefficients)


def matrix(form: Form | Product | BlockForm, tangent: Sequence[arb],
           coefficients: Sequence[arb], sizes: tuple[int, ...] = (3,)) -> arb_mat:
    """``run`` as a matrix: sum(sizes) square for a BlockForm, else sizes[0] rows."""
    out = run(form, tangent, coefficients, sizes)
    rows = sum(sizes) if isinstance(form, BlockForm) else sizes[0]
    return arb_mat(rows, len(out) // rows, out)


def entries(form: Form | Product | BlockForm, phi: Sequence[arb], theta: arb,
            sizes: tuple[int, ...] = (3,)) -> list[arb]:
    """The entries of a form of φ alone with coefficients of θ = ‖φ‖ (a ball with θ ≥ 0)."""
    values = coeffs.at(coefficient_names(form), theta)
    return program(form, sizes)(phi[0], phi[1], phi[2], *values)
