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

import numpy as np
from flint import arb

from reference.conventions import Convention
from reference.precise import ball
from reference.precise.layout import Context
from reference.precise.linalg import NotInGroup, Undetermined
from reference.precise.types import Status, Truth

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
        dtype: str, rel_bound: float, max_prec: int, decimal_digits: int) -> Truth:
    cx = Context(conv, dtype)
    rows = [a.tolist() for a in arrays]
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
        with ball.working_precision(bits):
            for i in pending:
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
        if got:
            where = np.array(got, dtype=np.intp)
            hi[where], lo[where], rad[where] = his, los, rads
            cut[where] = cuts
        radius = ball.total_radius(lo[idx], rad[idx])
        rnd = ball.round_to(hi[idx], lo[idx], dtype)
        # Ziv: a component counts only when its rounding is decided *and* hi + lo is within
        # rel_bound; the floats decide most components, the balls the rest, and a point with
        # any component left open is evaluated again at twice the precision
        decided = ball.decided(hi[idx], lo[idx], radius, rnd)
        tight = ball.tight(hi[idx], rad[idx], rel_bound)
        if decimal_digits > 0:
            digits_ok = ball.digits_ok(hi[idx], rad[idx], decimal_digits)
        else:
            digits_ok = np.ones_like(decided)
        open_rows = np.flatnonzero(~(decided.all(axis=1) & tight.all(axis=1)
                                     & digits_ok.all(axis=1)))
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
                if text is not None:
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


def _describe(rows: Sequence[list[list[float]]], i: int) -> str:
    return "; ".join(f"{k}: {r[i]}" for k, r in enumerate(rows))
