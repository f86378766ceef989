"""Evaluate the closed forms of ``reference.symbolic`` (Form, Product, BlockForm) on Arb
matrices, through the backend-neutral ``reference.symbolic.forms.evaluate``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp
from flint import arb, arb_mat, ctx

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
    """The form as an n-row matrix (n also sizes the identity of the empty word).

    A plain ``Form`` runs from a plan made once per form and precision (its rational
    coefficients as balls, its words), doing exactly the arithmetic of the generic
    ``reference.symbolic.forms.evaluate`` in the same order, with each distinct word product
    computed once; a ``Product`` goes through the generic evaluator."""
    if not isinstance(form, Form):
        return _evaluate(
            form, coefficients, matrices, identity=_eye(n),
            matmul=lambda a, b: a * b, scale=lambda s, m: m * s, add=lambda a, b: a + b,
            rational=_rational,
        )
    plan = _plan(form)
    words: dict[tuple[str, ...], arb_mat] = {}
    total = None
    for c, word in plan:
        if word:
            value = words.get(word)
            if value is None:
                value = matrices[word[0]]
                for name in word[1:]:
                    value = value * matrices[name]
                words[word] = value
        else:
            value = _eye(n)
        value = value * (coefficients[c] if c.__class__ is str else c)
        total = value if total is None else total + value
    if total is None:
        raise ValueError("empty form")
    return total


_PLANS: dict[tuple[int, int], tuple[Form, list]] = {}


def _plan(form: Form) -> list:
    """[(coefficient name or exact-rational ball, word)] of ``form`` at the working precision
    (the form is kept in the cache entry, so its id cannot be reused while cached)."""
    key = (id(form), ctx.prec)
    hit = _PLANS.get(key)
    if hit is None or hit[0] is not form:
        plan = [(t.coefficient if isinstance(t.coefficient, str)
                 else _rational(sp.Rational(t.coefficient)), t.word) for t in form.terms]
        hit = _PLANS[key] = (form, plan)
    return hit[1]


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
