"""The one definition of a defect, used by ``lieverify gate``/``check``, the report's findings
and the pytest plugin.

A point is a defect when its output is

``wrong``          past the bound on the bounded metric — by default ``excess`` = normwise error
                   / max(κ, 1) > 4 eps, the error the implementation adds beyond what the
                   problem's conditioning forces (κ from the reference's derivative,
                   ``verify.runner.condition``, computed lazily at every point whose normwise
                   error exceeds ``verify.runner.CONDITION_FROM`` = 2 eps, so this is exact for
                   any bound ≥ 2 and costs nothing at correct points; where κ·eps ≥ 1 no
                   digit of the output is determined and excess is not defined: a finite
                   output there is not wrong). ``metric = "normwise"``
                   bounds the raw error instead (strict). At a Log's branch cut the error is
                   measured against the branch the output took (``verify.metrics``), so a wrong
                   answer there is a wrong answer here;
``NaN``, ``inf``   a non-finite output at a finite input;
``non-principal``  a valid Log on another branch, away from the cut (unless allowed).

A case is a defect as a whole when the target crashed, hung, raised or returned the wrong shape.
``point_masks`` gives the pointwise classes over one case's points; ``evidence`` summarises them
per regime (counts, the argmax input of each metric and the first input of each failure kind,
in full hex) for the gate's checks, its FAIL lines and its baselines.
"""

from __future__ import annotations

import numpy as np

from verify.metrics import Failure, Flag, PointErrors

DEFAULT_BOUND = 4.0
"""eps: the bound wherever the configuration sets none (``[tool.lieverify] default``)."""

DEFAULT_METRIC = "excess"
"""The metric plain bounds apply to (``[tool.lieverify] metric``, ``--metric``)."""

POINT_KINDS = {"NaN": Failure.NAN, "inf": Failure.INF, "crash": Failure.CRASH}
"""Pointwise failure kinds: a class name per ``metrics.Failure`` value."""

NON_PRINCIPAL = "non-principal"
WRONG = "wrong answer"
WRONG_FAILURES = (Failure.OUT_OF_RANGE, Failure.LOCK_CHOICE)
"""Failures that are wrong answers (a finite output that breaks the op's declared contract)."""


def point_masks(errors: PointErrors, *, metric: str = DEFAULT_METRIC,
                bound: float = DEFAULT_BOUND) -> dict[str, np.ndarray]:
    """Boolean masks over a measured case's points, one per pointwise defect class:
    ``wrong answer`` (``metric`` past ``bound``), ``non-principal`` (away from the cut),
    ``NaN``, ``inf``, ``crash``."""
    e = errors
    ok = e.failure == Failure.OK
    other = (e.flags & Flag.OTHER_BRANCH) != 0
    cut = (e.flags & Flag.BRANCH_CUT) != 0
    with np.errstate(invalid="ignore"):
        wrong = ok & ~other & (np.nan_to_num(getattr(e, metric), nan=0.0) > bound)
    # a to_euler output outside the declared ranges, or not the declared choice at the lock,
    # is a wrong answer whatever rotation it rebuilds (its error is kept for the report)
    wrong |= np.isin(e.failure, WRONG_FAILURES)
    out = {WRONG: wrong, NON_PRINCIPAL: ok & other & ~cut}
    for cls, failure in POINT_KINDS.items():
        out[cls] = e.failure == failure
    return out


def _hex_input(inputs, index: int) -> list[list[str]]:
    return [[float(v).hex() for v in np.asarray(a[index], np.float64).ravel()] for a in inputs]


def evidence(errors: PointErrors, regimes, inputs) -> dict[str, dict[str, dict]]:
    """Per regime: for each metric its max, argmax point (index, input in full hex, normwise
    error and κ there) and its values that are not NaN sorted descending (``values``, to count
    the points past any bound); for each failure kind and ``non-principal`` its count and
    first point."""
    regimes = np.asarray(regimes, dtype=object)
    masks = point_masks(errors)
    ok = errors.failure == Failure.OK
    other = (errors.flags & Flag.OTHER_BRANCH) != 0
    keep_all = ok & ~other
    kappa = errors.condition
    out: dict[str, dict[str, dict]] = {}
    for regime in dict.fromkeys(regimes.tolist()):
        idx = np.flatnonzero(regimes == regime)
        cell: dict[str, dict] = {}
        keep = idx[keep_all[idx]]
        for m in PointErrors.METRICS:
            v = getattr(errors, m)[keep]
            fin = ~np.isnan(v)  # an infinite error (it overflowed) counts, as in the stats
            if not fin.any():
                continue
            i = int(keep[fin][int(np.argmax(v[fin]))])
            k = None if kappa is None else float(kappa[i])
            cell[m] = {"max": float(getattr(errors, m)[i]), "index": i,
                       "input": _hex_input(inputs, i),
                       "normwise": float(errors.normwise[i]),
                       "condition": k if k is not None and np.isfinite(k) else None,
                       "values": np.sort(v[fin])[::-1]}
        for cls in (*POINT_KINDS, NON_PRINCIPAL):
            hits = idx[masks[cls][idx]]
            if hits.size:
                cell[cls] = {"count": int(hits.size), "index": int(hits[0]),
                             "input": _hex_input(inputs, int(hits[0]))}
        out[str(regime)] = cell
    return out


def past(values: np.ndarray | None, bound: float) -> int | None:
    """How many of a metric's sorted values exceed ``bound`` (None when unknown)."""
    if values is None:
        return None
    return int(np.count_nonzero(np.asarray(values) > bound))
