"""The precision loop (Ziv's strategy): evaluate, split into double-double, certify, raise
precision.

Every point starts at ``FIRST_PREC`` bits (enough for nearly all points away from singular
inputs). A point is certified when every output component (1) rounds to one value of the target
dtype over its whole ball and (2) has a ball whose relative radius is at most ``rel_bound`` (or
that is known to be 0 within 2⁻¹¹⁰⁰), so that both ``rounded`` and ``hi + lo`` are what the
record says. Points not certified are evaluated again at twice the precision, up to the cap;
what the cap leaves open is ``UNCERTIFIED``, never labelled correctly rounded. Exact values on
a rounding boundary are decided exactly where the arithmetic was exact (an exact ball: ties to
even, exact zeros, exactly representable results); an inexact ball around a tie stays open.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from flint import arb

from reference.conventions import Convention
from reference.precise import ball
from reference.precise.layout import Context
from reference.precise.linalg import NotInGroup, Undetermined
from reference.precise.types import Status, Truth

if TYPE_CHECKING:
    from reference.precise.native import Kernel

FIRST_PREC = 128

OpFn = Callable[[list[list[arb]], Context], tuple[list[arb], bool]]


def schedule(max_prec: int) -> list[int]:
    precs = []
    p = min(FIRST_PREC, max_prec)
    while True:
        precs.append(p)
        if p >= max_prec:
            return precs
        p = min(2 * p, max_prec)


def run(fn: OpFn, arrays: Sequence[np.ndarray], n: int, m: int, conv: Convention, *,
        dtype: str, rel_bound: float, max_prec: int, decimal_digits: int,
        kernel: Kernel | None = None) -> Truth:
    """``kernel`` (``reference.precise.native``): the same op's programs run in C for all the
    pending points of a round; a point whose floats leave a component open is evaluated
    again by ``fn`` at that precision, and decided on its balls as without a kernel."""
    cx = Context(conv, dtype)
    rows = [a.tolist() for a in arrays]
    if kernel is not None:
        flat = np.concatenate([np.asarray(a, dtype=np.float64) for a in arrays], axis=1)
    hi = np.full((n, m), np.nan)
    lo = np.zeros((n, m))
    rad = np.full((n, m), np.inf)
    prec = np.zeros(n, dtype=np.int32)
    done = np.zeros(n, dtype=bool)
    cut = np.zeros(n, dtype=bool)
    exact_rounded = np.full((n, m), np.nan)  # set where only the balls decide the rounding
    text: list[list[str]] | None = [[] for _ in range(n)] if decimal_digits > 0 else None
    pending = list(range(n))
    for bits in schedule(max_prec):
        balls: dict[int, list[arb]] = {}
        # the rows evaluated this round, written into the arrays at once afterwards
        got: list[int] = []
        his: list[list[float]] = []
        los: list[list[float]] = []
        rads: list[list[float]] = []
        cuts: list[bool] = []
        split_all = ball.split_all
        kernel_text: dict[int, list[str]] = {}
        with ball.working_precision(bits):
            for i in (pending if kernel is None else ()):
                args = [[arb(x) for x in r[i]] for r in rows]
                try:
                    out, on_cut = fn(args, cx)
                except (Undetermined, ZeroDivisionError):
                    continue
                except NotInGroup as e:
                    raise ValueError(f"point {i}: {e} (input {_describe(rows, i)})") from None
                h, low, r = split_all(out)
                got.append(i)
                his.append(h)
                los.append(low)
                rads.append(r)
                cuts.append(on_cut)
                balls[i] = out
        idx = np.array(pending, dtype=np.intp)
        prec[idx] = bits
        if kernel is not None:
            hi[idx], lo[idx], rad[idx], exact, text_k = kernel(flat[idx], bits,
                                                               decimal_digits)
            cut[idx] = False
            if text_k is not None:
                kernel_text = dict(zip(pending, text_k))
        if got:
            where = np.array(got, dtype=np.intp)
            hi[where], lo[where], rad[where] = his, los, rads
            cut[where] = cuts
        decided, tight, digits_ok = _checks(hi[idx], lo[idx], rad[idx], dtype, rel_bound,
                                            decimal_digits)
        if kernel is not None:
            # a ball that is exactly the float hi rounds as hi does (round_to: ties to even),
            # which is what round_exactly would find on it
            decided |= exact
        open_rows = np.flatnonzero(~(decided.all(axis=1) & tight.all(axis=1)
                                     & digits_ok.all(axis=1)))
        if kernel is not None and open_rows.size:
            # the floats leave these open: the Python path's balls at this precision decide
            # (as they would without a kernel), its floats replacing the kernel's
            again = [pending[row] for row in open_rows.tolist()]
            with ball.working_precision(bits):
                for i in again:
                    kernel_text.pop(i, None)
                    try:
                        out, on_cut = fn([[arb(x) for x in r[i]] for r in rows], cx)
                    except (Undetermined, ZeroDivisionError):
                        hi[i], lo[i], rad[i] = np.nan, 0.0, np.inf
                        continue
                    hi[i], lo[i], rad[i] = split_all(out)
                    cut[i] = on_cut
                    balls[i] = out
            rows_again = np.array(again, dtype=np.intp)
            d, t, g = _checks(hi[rows_again], lo[rows_again], rad[rows_again], dtype,
                              rel_bound, decimal_digits)
            decided[open_rows], tight[open_rows], digits_ok[open_rows] = d, t, g
        for row in open_rows.tolist():
            i = pending[row]
            if i not in balls:
                continue
            with ball.working_precision(bits):
                for j in np.flatnonzero(~decided[row]):
                    # a boundary within the double-double's reach, an exact tie, a radius
                    # below the float range: compare the ball with the exact boundaries
                    value = ball.round_exactly(balls[i][j], dtype)
                    if value is not None:
                        decided[row, j] = True
                        exact_rounded[i, j] = value
                for j in np.flatnonzero(~tight[row]):
                    b = balls[i][j]
                    tight[row, j] = ball.relatively_tight(b, rel_bound) or ball.negligible_zero(b)
                for j in np.flatnonzero(~digits_ok[row]):
                    b = balls[i][j]
                    digits_ok[row, j] = (ball.relatively_tight(b, 0.5 * 10.0**-decimal_digits)
                                         or ball.negligible_zero(b))
        ok = decided & tight
        ok = ok.all(axis=1) & digits_ok.all(axis=1)
        for i, good in zip(pending, ok):
            if good:
                done[i] = True
                if text is not None and i in kernel_text:
                    text[i] = kernel_text[i]
                elif text is not None:
                    with ball.working_precision(bits):
                        text[i] = [ball.decimal(b, decimal_digits) for b in balls[i]]
        pending = [i for i in pending if not done[i]]
        if not pending:
            break
    if text is not None:
        for i in pending:
            text[i] = ["nan"] * m
    radius = ball.total_radius(lo, rad)
    status = np.where(done, Status.CERTIFIED, Status.UNCERTIFIED).astype(np.int8)
    rounded = ball.round_to(hi, lo, dtype)
    decided = ~np.isnan(exact_rounded)
    rounded[decided] = exact_rounded[decided]
    return Truth(hi=hi, lo=lo, rounded=rounded, radius=radius, prec=prec,
                 status=status, branch_cut=cut, decimal=text)


def _checks(hi: np.ndarray, lo: np.ndarray, rad: np.ndarray, dtype: str, rel_bound: float,
            decimal_digits: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per component, on the floats: is the rounding decided, the ball within rel_bound, and
    (with decimals) tight enough for them?"""
    radius = ball.total_radius(lo, rad)
    rnd = ball.round_to(hi, lo, dtype)
    # Ziv: a component counts only when its rounding is decided *and* hi + lo is within
    # rel_bound; the floats decide most components, the balls the rest, and a point with
    # any component left open is evaluated again at twice the precision
    decided = ball.decided(hi, lo, radius, rnd)
    tight = ball.tight(hi, rad, rel_bound)
    if decimal_digits > 0:
        digits_ok = ball.digits_ok(hi, rad, decimal_digits)
    else:
        digits_ok = np.ones_like(decided)
    return decided, tight, digits_ok


def _describe(rows: Sequence[list[list[float]]], i: int) -> str:
    return "; ".join(f"{k}: {r[i]}" for k, r in enumerate(rows))
