"""Condition numbers from the derivative: κ of every operation at exact float inputs, in Arb.

κ is the mixed condition number of ``group.op`` at x — relative change of the output,
normwise, when every input component moves by its own relative amount, componentwise —
at first order and in the worst case over the directions of those moves:

    κ = max over signs s ∈ {±1}ⁿ of ‖Σ_j s_j x_j ∂f/∂x_j‖₂ / ‖f(x)‖₂
                                           (‖f(x)‖ = 0: absolute, ‖Σ_j s_j x_j ∂f/∂x_j‖₂)

so κ·eps is the largest error that rounding each input component to the dtype forces (each
component is rounded, and their effects add: with one component at a time, the max over j
of |x_j| ‖∂f/∂x_j‖, a pole reached along a direction several components share — θ = 2π for
J⁻¹ and V⁻¹, approached along φ — was under-counted up to n times, and correct code failed).
The maximum of the convex function s ↦ ‖Σ_j s_j c_j‖ over the cube |s_j| ≤ 1 is at a vertex,
so the signs are searched exhaustively (2^(n−1) vertices, s and −s alike) up to ``EXACT_SIGNS``
moving components; beyond that κ is the upper bound ‖Σ_j |c_j|‖₂ (elementwise absolute values).
It is a property of the exact function at the float input (taken exactly, as everywhere in the
reference), so the op runs in the float64 context whatever dtype the input came from.

The derivative is a one-sided difference far below a float ulp, evaluated by the op's own Arb
function (``OPS[op]`` of the group module, the function ``evaluate`` certifies):

* y = f(x) and, for each input component x_j ≠ 0, y± = f(x ± h_j e_j) with
  h_j = |x_j|·2^-``STEP_BITS``, exactly (a dyadic: x_j ± h_j needs 53 + 80 bits, below the
  working precision, so the perturbed input is exact too);
* c_j = (y± − y)·2^STEP_BITS / ‖y‖₂ from the side with the smaller ‖y± − y‖ (≈ ± x_j ∂f/∂x_j
  / ‖y‖; the sign is free, the search covers both); κ from the c_j as above.

Why 2^-80: the step must stay far inside the neighbourhood on which f is smooth around the
input, yet be a true difference (the old two-ulp central difference on float inputs jumped
across the pole of J⁻¹ and V⁻¹ at θ = 2π and reported 4e11–1e15 there, or overshot, where κ
is 1e16–3.5e17). The singular sets a float input can be near — θ = 2π for J⁻¹ and V⁻¹, the
cut at θ = π for the Log — lie at a relative distance d of the order of an ulp (2^-53), rarely
much less; or the input is on them in the reference's own sense (``Truth.branch_cut``: within
4 ulps of π, or exactly on it). A step 2^-27 of an ulp cannot reach the former, and its
relative error as a derivative, about 1.5·2^-80/d next to a double pole, is ~2^-27 one ulp
away and below 1 % down to d = 2^-73. At a branch cut the side that crosses jumps by the
branch's gap (‖c_j‖ ≈ gap·2^80 ≈ 1e24) and the other side is the one-sided derivative, the change
a rounding on that side can make: hence the min; next to a pole both sides agree. A relative
step never moves a component across 0, and exact zeros are skipped: they are not rounded, so
they force no error (κ = 0 when every component is 0).

Arithmetic: the evaluations, the differences, ‖y‖ and the c_j are in Arb; the sign search runs
on the c_j's midpoints in float64 (they are tight balls: converting them costs 2^-53 relative),
and the working precision starts at ``FIRST_PREC`` and doubles up to ``MAX_PREC`` until κ is
relatively tight (its error bound — the 2-norm of the elementwise sum of the c_j's radii, which
bounds the error of every signed sum — at most κ/64) or κ plus that bound is below
``NEGLIGIBLE`` (far below the 1 that ``excess = error / max(κ, 1)`` compares it with; then the
upper bound is returned). A point whose evaluation fails (``NotInGroup``) or stays undecided
(``Undetermined``, a division by a ball containing 0, a ball still loose at the cap) gets NaN.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Sequence

import numpy as np
from flint import arb

from reference.conventions import NOTE, Convention
from reference.precise import ball
from reference.precise.layout import Context
from reference.precise.linalg import NotInGroup

STEP_BITS = 80
"""h_j = |x_j|·2^-STEP_BITS: 27 bits below a float64 ulp (see the module docstring)."""

FIRST_PREC = 256
MAX_PREC = 4096
TIGHT = 64
"""κ is accepted when its ball's radius is at most |mid|/TIGHT."""

EXACT_SIGNS = 16
"""Up to this many moving components (SE(3)/Sim(3) compose in the [q, t] form: 14–16) the
worst signs are searched exhaustively (2^15 vectors)."""

NEGLIGIBLE = 2.0**-40
"""A κ whose ball lies below this is returned as that ball's upper bound, however loose."""

_STEP = arb(2.0**-STEP_BITS)  # exact (from a float; arb(2) ** -80 would be a rounded ball)
_SCALE = arb(2.0**STEP_BITS)


def condition_numbers(group: str, op: str, inputs: Sequence[np.ndarray],
                      convention: Convention = NOTE) -> np.ndarray:
    """κ of ``group.op`` at each of the n points of ``inputs`` (one (n, size) float array per
    input of the op, in the convention's layout), as an (n,) float64 array; NaN where it could
    not be decided (see the module docstring)."""
    from reference.precise import GROUP_MODULES, validate

    arrays, n = validate(group, op, inputs, convention)
    fn = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}").OPS[op]
    cx = Context(convention, "float64")
    rows = [a.tolist() for a in arrays]
    return np.array([kappa_at(fn, [r[i] for r in rows], cx) for i in range(n)],
                    dtype=np.float64)


def kappa_at(fn: Callable, point: list[list[float]], cx: Context, *,
             first_prec: int = FIRST_PREC, max_prec: int = MAX_PREC) -> float:
    """κ of the Arb op ``fn`` at one point (one list of floats per input)."""
    moves = [(k, j) for k, xs in enumerate(point) for j, v in enumerate(xs) if v != 0.0]
    bits = max(first_prec, 2 * STEP_BITS)  # x ± h exact: 53 + STEP_BITS bits
    while True:
        with ball.working_precision(bits):
            try:
                value = _attempt(fn, point, moves, cx)
            except NotInGroup:
                return math.nan
            except ArithmeticError:  # Undetermined, ZeroDivisionError: more bits may decide
                value = None
        if value is not None:
            return value
        if bits >= max_prec:
            return math.nan
        bits = min(2 * bits, max_prec)


def _attempt(fn: Callable, point: list[list[float]], moves: list[tuple[int, int]],
             cx: Context) -> float | None:
    """κ at the current precision, or None when it is not tight enough yet."""
    args = [[arb(v) for v in xs] for xs in point]
    y, _ = fn(args, cx)
    diffs = []  # per moving component, y± − y from the side with the smaller norm
    for k, j in moves:
        x = args[k][j]
        h = x * _STEP
        best = best_d2 = None
        for moved_x in (x + h, x - h):
            row = list(args[k])
            row[j] = moved_x
            moved = list(args)
            moved[k] = row
            ys, _ = fn(moved, cx)
            d = [a - b for a, b in zip(ys, y)]
            d2 = _sum_of_squares(d)
            if best is None or d2 < best_d2:  # overlapping balls (next to a pole): the first
                best, best_d2 = d, d2
        diffs.append(best)
    y2 = _sum_of_squares(y)
    if y2.is_zero():
        scale = _SCALE  # ‖y‖ = 0: absolute
    elif y2 > 0:
        scale = _SCALE / y2.sqrt()
    else:
        return None  # ‖y‖ not known to be nonzero, nor exactly zero
    if not diffs:
        return 0.0
    mids = np.empty((len(diffs), len(y)))
    rads = np.empty_like(mids)
    for i, d in enumerate(diffs):
        for m, v in enumerate(d):
            c = v * scale
            if not c.is_finite():
                return None
            mids[i, m], rads[i, m] = float(c.mid()), float(c.rad())
    kappa = worst_signed_norm(mids)
    error = math.hypot(*rads.sum(axis=0)) * (1 + 1e-12) + 1e-13 * kappa  # hypot: no underflow
    if not math.isfinite(kappa) or not math.isfinite(error):
        return None
    if error * TIGHT <= kappa:
        return kappa
    if kappa + error <= NEGLIGIBLE:
        return kappa + error
    return None


def worst_signed_norm(c: np.ndarray) -> float:
    """max over s ∈ {±1}ⁿ of ‖Σ_j s_j c_j‖₂ for the rows c_j of ``c`` (n × p): exhaustive over
    the 2^(n−1) sign vectors with s₀ = +1 up to ``EXACT_SIGNS`` rows, else the upper bound
    ‖Σ_j |c_j|‖₂."""
    n = c.shape[0]
    top = float(np.abs(c).max()) if c.size else 0.0
    if top == 0.0 or not math.isfinite(top):
        return top
    c = c / top  # squares neither underflow (κ = |θ| at θ = 2^-1000) nor overflow
    if n > EXACT_SIGNS:
        return top * float(np.linalg.norm(np.abs(c).sum(axis=0)))
    signs = _signs(n)
    worst = 0.0
    for start in range(0, signs.shape[0], 4096):
        sums = signs[start:start + 4096] @ c
        worst = max(worst, float(np.sqrt(np.einsum("ij,ij->i", sums, sums).max())))
    return top * worst


_SIGN_TABLES: dict[int, np.ndarray] = {}


def _signs(n: int) -> np.ndarray:
    """The 2^(n−1) sign vectors of length n with first entry +1, as rows."""
    if n not in _SIGN_TABLES:
        bits = (np.arange(2 ** (n - 1))[:, None] >> np.arange(n - 1)[None, :]) & 1
        _SIGN_TABLES[n] = np.hstack([np.ones((bits.shape[0], 1)), 1.0 - 2.0 * bits])
    return _SIGN_TABLES[n]


def _sum_of_squares(v: Sequence[arb]) -> arb:
    total = arb(0)
    for a in v:
        total += a * a  # not a ** 2: arb's power of a ball around 0 is NaN
    return total
