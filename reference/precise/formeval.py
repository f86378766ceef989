"""Evaluate the closed forms of ``reference.symbolic`` (Form, Product, BlockForm) on Arb
matrices, through the backend-neutral ``reference.symbolic.forms.evaluate``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp
from flint import arb, arb_mat

from reference.precise import linalg as la
from reference.symbolic.forms import BlockForm, Form, Product
from reference.symbolic.forms import evaluate as _evaluate

_EYES: dict[int, arb_mat] = {}


def _eye(n: int) -> arb_mat:
    if n not in _EYES:
        _EYES[n] = la.eye(n)
    return _EYES[n]


def _rational(r: sp.Rational) -> arb:
    return arb(int(r.p)) / int(r.q) if r.q != 1 else arb(int(r.p))


def matrix(form: Form | Product, coefficients: Mapping[str, arb],
           matrices: Mapping[str, arb_mat], n: int) -> arb_mat:
    """The form as an n-row matrix (n also sizes the identity of the empty word)."""
    return _evaluate(
        form, coefficients, matrices, identity=_eye(n),
        matmul=lambda a, b: a * b, scale=lambda s, m: m * s, add=lambda a, b: a + b,
        rational=_rational,
    )


def block_matrix(form: BlockForm, coefficients: Mapping[str, arb],
                 matrices: Mapping[str, arb_mat], sizes: Sequence[int]) -> arb_mat:
    """The block form assembled; block (i, j) is sizes[i] × sizes[j], None a zero block."""
    rows = []
    for i, row in enumerate(form.rows):
        blocks = []
        for j, entry in enumerate(row):
            if entry is None:
                blocks.append(la.zeros(sizes[i], sizes[j]))
            else:
                blocks.append(matrix(entry, coefficients, matrices, sizes[i]))
        rows.append(blocks)
    return la.block(rows)


def coefficient_names(form: Form | Product | BlockForm) -> tuple[str, ...]:
    return tuple(sorted(form.coefficient_names()))


def matrix_names(form: Form | Product | BlockForm | None) -> frozenset[str]:
    """The structural matrices a form's words use (so callers build only those)."""
    if form is None:
        return frozenset()
    if isinstance(form, BlockForm):
        return frozenset().union(*(matrix_names(b) for row in form.rows for b in row))
    if isinstance(form, Product):
        return frozenset().union(*(matrix_names(f) for f in form.factors))
    return frozenset(name for t in form.terms for name in t.word)
