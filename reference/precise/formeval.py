"""Evaluate the closed forms of ``reference.symbolic`` (Form, Product, BlockForm) on Arb
matrices, with the arithmetic of the backend-neutral ``reference.symbolic.forms.evaluate`` (the
same operations in the same order, so the same balls)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp
from flint import arb, arb_mat, ctx

from reference.precise import linalg as la
from reference.symbolic.forms import BlockForm, Form, Product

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
    computed once; a ``Product`` multiplies its factors' matrices in the generic evaluator's
    order and scales by its rational coefficient last, as that evaluator does."""
    if not isinstance(form, Form):
        # the generic evaluator's arithmetic for a Product, in its order: the factors
        # multiplied left to right, then scaled by the rational coefficient
        value = matrix(form.factors[0], coefficients, matrices, n)
        for factor in form.factors[1:]:
            value = value * matrix(factor, coefficients, matrices, n)
        return value * _rational_at(form.coefficient)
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
        elif c is None:  # the term 1·I: I times the exact 1 is I itself, made fresh if alone
            value = _eye(n)
            total = value if total is None else total + value
            continue
        else:
            value = _eye(n)
        value = value * (coefficients[c] if c.__class__ is str else c)
        total = value if total is None else total + value
    if total is None:
        raise ValueError("empty form")
    if total is _EYES.get(n):
        return la.eye(n)
    return total


_RATIONALS: dict[tuple[sp.Rational, int], arb] = {}


def _rational_at(r: sp.Rational) -> arb:
    """``_rational(r)`` at the working precision, made once per precision."""
    key = (r, ctx.prec)
    value = _RATIONALS.get(key)
    if value is None:
        value = _RATIONALS[key] = _rational(sp.Rational(r))
    return value


_PLANS: dict[tuple[int, int], tuple[Form, list]] = {}


def _plan(form: Form) -> list:
    """[(coefficient name or exact-rational ball, word)] of ``form`` at the working precision,
    None for the coefficient of the term 1·I (the form is kept in the cache entry, so its id
    cannot be reused while cached)."""
    key = (id(form), ctx.prec)
    hit = _PLANS.get(key)
    if hit is None or hit[0] is not form:
        plan = [(t.coefficient if isinstance(t.coefficient, str)
                 else None if not t.word and sp.Rational(t.coefficient) == 1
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


_NAMES: dict[int, tuple[Form | Product | BlockForm, tuple[str, ...]]] = {}


def coefficient_names(form: Form | Product | BlockForm) -> tuple[str, ...]:
    """The form's coefficient names, sorted (found once per form: the cache keeps the form,
    so its id cannot be reused while cached)."""
    hit = _NAMES.get(id(form))
    if hit is None or hit[0] is not form:
        hit = _NAMES[id(form)] = (form, tuple(sorted(form.coefficient_names())))
    return hit[1]


def matrix_names(form: Form | Product | BlockForm | None) -> frozenset[str]:
    """The structural matrices a form's words use (so callers build only those)."""
    if form is None:
        return frozenset()
    if isinstance(form, BlockForm):
        return frozenset().union(*(matrix_names(b) for row in form.rows for b in row))
    if isinstance(form, Product):
        return frozenset().union(*(matrix_names(f) for f in form.factors))
    return frozenset(name for t in form.terms for name in t.word)
