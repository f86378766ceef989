"""Does a recorded finding still hold? Bit for bit where the machine matches, within a factor
where it does not.

A finding records the library's output at one input. Run again under the same dispatch
signature (``verify.dispatch``) and the same target version, the output must be the same bits.
Under another signature (another CPU level, numpy, libm or library version) the library's last
bits move, so the finding must **reproduce**: the same class (NaN, inf, non-principal, crash,
exception, wrong answer), and for a wrong answer an error within ``FACTOR`` of the recorded one
(either way). The error is recomputed from the record's certified reference (``expected_hi`` +
``expected_lo``) and κ, so no reference is recomputed here (except Exp of a Log output that lies
on another branch, to tell a valid non-principal Log from a wrong answer).

``FACTOR`` = 4: a transcendental that moves by an ulp or two moves an error that cancellation
amplified by the same few ulps of the cancelling difference; over every finding of the committed
report, moving between AVX-512, AVX2 and the x86-64-v2 baseline changed the error by at most
×2.4 (transforms3d SO(3) Log, medium regime, 25 804 → 10 989 eps).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

FACTOR = 4.0
"""How far a finding's error may move under another dispatch and still reproduce."""

POINTWISE = ("wrong answer", "non-principal", "NaN", "inf")
"""Classes that record an output; the others (crash, exception, timeout, …) record a failure."""

HOW = ("bit for bit", "within the factor", "not reproduced")


@dataclass(frozen=True)
class Outcome:
    how: str  # one of HOW
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.how != "not reproduced"


def norm_hex(values: Iterable) -> list[str]:
    """Hex floats normalised (``float.hex`` of the parsed value; any NaN as ``nan``)."""
    out = []
    for v in values:
        x = float.fromhex(v) if isinstance(v, str) else float(v)
        out.append("nan" if math.isnan(x) else x.hex())
    return out


def lost_level(dtype: str) -> float:
    """The error (in eps of ``dtype``) past which half the digits are gone, 1/√eps (6.7e7 eps
    in float64, 2.9e3 in float32)."""
    return 1 / math.sqrt(float(np.finfo(np.dtype(dtype)).eps))


def within(new: float, old: float, factor: float = FACTOR, *, dtype: str | None = None) -> bool:
    """``new`` within ``factor`` of ``old``, either way (both infinite counts; NaN never).
    With ``dtype``: also where both are at or past ``lost_level`` — a result that has lost half
    its digits on both machines is the same defect however many more it lost, for past that
    point the size is rounding noise that the dispatch changes (an angle taken as the atan2
    of two rounding errors at a gimbal lock: 1.4e16 eps under AVX2, 7.8e13 under AVX-512)."""
    if math.isnan(new) or math.isnan(old):
        return False
    if dtype is not None and min(new, old) >= lost_level(dtype):
        return True
    if math.isinf(new) or math.isinf(old):
        return new == old
    if old == 0 or new == 0:
        return new == old
    return old / factor <= new <= old * factor


def number(x) -> float:
    """A number field of a record as a float: null as NaN; also the strings "nan", "inf" and
    "-inf" that records written before strict JSON (``verify.jsonout``) hold there."""
    if x is None:
        return math.nan
    return float(x)


def classify_output(finding: dict, output, convention: dict | None) -> tuple[str, float]:
    """The class of a fresh ``output`` at the finding's input, and its error in eps, measured
    against the record's certified reference and κ."""
    from reference.conventions import Convention
    from verify import metrics
    from verify.metrics import Failure, Flag
    from verify.report.findings import THRESHOLD_EPS

    r = finding["reproducer"]
    hi = np.array([[float.fromhex(h) for h in r["expected_hi"]]])
    lo = np.array([[float.fromhex(h) for h in r["expected_lo"]]])
    got = np.asarray(output, np.float64).reshape(1, -1)
    if got.shape != hi.shape:
        return f"output of {got.shape[1]} values, not {hi.shape[1]}", math.nan
    conv = Convention.from_dict(convention) if convention else Convention()
    kappa = np.array([number(r.get("condition"))])
    e = metrics.measure(finding["group"], finding["op"], got, hi, lo, dtype=finding["dtype"],
                        convention=conv, condition=kappa, branch_cut=np.array([False]),
                        is_a_log=_is_a_log(finding, conv))
    failure = e.failure[0]
    if failure == Failure.NAN:
        return "NaN", math.nan
    if failure == Failure.INF:
        return "inf", math.inf
    if e.flags[0] & Flag.OTHER_BRANCH:
        return "non-principal", float(e.normwise[0])
    err, excess = float(e.normwise[0]), float(e.excess[0])
    return ("wrong answer" if excess > THRESHOLD_EPS else "within the bound"), err


def _is_a_log(finding: dict, conv):
    """``metrics.IsALog`` at the finding's input: the reference Exp of the output (one point;
    the only reference value computed here, and only for a Log output on another branch)."""
    from reference.precise import Status, evaluate
    from verify import metrics

    def check(idx, outputs):
        element = np.array([[float.fromhex(h) for h in finding["reproducer"]["input"][0]]])
        t = evaluate(finding["group"], "exp", [np.asarray(outputs, np.float64)], conv)
        return metrics.exp_reproduces(finding["group"], conv, element[idx], t.hi, t.lo,
                                      finding["dtype"], t.status == Status.CERTIFIED)

    return check


def judge_output(finding: dict, *, ok: bool, output=None, failure: str = "",
                 exact: bool, convention: dict | None = None) -> Outcome:
    """A fresh run of the finding's input alone: ``ok`` and ``output`` (or ``failure``).
    ``exact``: the run had the record's dispatch signature and target version, so anything
    but the recorded bits is a difference."""
    cls = finding["class"]
    r = finding["reproducer"]
    if cls not in POINTWISE:  # the library failed on this input alone
        if ok:
            return Outcome("not reproduced", f"recorded as {cls}, but the input alone succeeded")
        return Outcome("bit for bit")
    if not ok:
        return Outcome("not reproduced", f"recorded as {cls}, the input alone failed: {failure}")
    want = r.get("got_alone", r["got"])  # batch_dependent: the batch gave r["got"]
    got_hex = [float(x).hex() for x in np.asarray(output, np.float64).ravel()]
    if norm_hex(got_hex) == norm_hex(want):
        return Outcome("bit for bit")
    if exact:
        return Outcome("not reproduced", "output differs from the record under the same "
                                         "dispatch and version")
    new_cls, err = classify_output(finding, output, convention)
    old = number(r.get("error_eps"))
    if cls == "wrong answer":
        if new_cls not in ("wrong answer", "within the bound"):
            return Outcome("not reproduced", f"recorded as a wrong answer ({old:.3g} eps), now "
                                             f"{new_cls}")
        if not within(err, old, dtype=finding["dtype"]):
            return Outcome("not reproduced", f"error {err:.3g} eps, recorded {old:.3g} eps: "
                                             f"beyond ×{FACTOR:g}")
        note = "" if new_cls == "wrong answer" else ", within the bound here"
        return Outcome("within the factor", f"error {err:.3g} eps, recorded {old:.3g} eps{note}")
    if new_cls != cls:
        return Outcome("not reproduced", f"recorded as {cls}, now {new_cls}")
    return Outcome("within the factor", f"{cls} again, other bits")


def judge_remade(committed: dict, remade: dict | None, *, exact: bool,
                 cell: dict | None = None) -> Outcome:
    """A committed finding against the remade report's finding for the same target, case,
    regime and class (``remade``; None when the remade report has none there, then ``cell``
    is the remade accuracy cell of that regime)."""
    if remade is not None and _core(remade) == _core(committed):
        return Outcome("bit for bit")
    if exact:
        why = "no such finding in the remade report" if remade is None else \
            "the remade finding differs under the same dispatch and version"
        return Outcome("not reproduced", why)
    old = number(committed.get("max_eps"))
    if committed["class"] not in POINTWISE:
        return (Outcome("within the factor", "the same failure, another message")
                if remade is not None else
                Outcome("not reproduced", f"recorded as {committed['class']}, the remade case "
                                          f"did not fail"))
    if remade is not None:
        new = number(remade.get("max_eps"))
        if committed["class"] != "wrong answer" or within(new, old, dtype=committed["dtype"]):
            return Outcome("within the factor", f"max {new:.3g} eps, recorded {old:.3g} eps")
        return Outcome("not reproduced", f"max {new:.3g} eps, recorded {old:.3g} eps: beyond "
                                         f"×{FACTOR:g}")
    if committed["class"] == "wrong answer" and cell is not None:
        new = number((cell.get("normwise") or {}).get("max"))
        if within(new, old, dtype=committed["dtype"]):
            return Outcome("within the factor", f"max {new:.3g} eps, recorded {old:.3g} eps, "
                                                f"within the bound here")
    return Outcome("not reproduced", "no such finding in the remade report")


def _core(f: dict) -> dict:
    """A finding less what does not depend on the library's output (its snippet's paths)."""
    return {k: v for k, v in f.items() if k != "snippet"}


def summary(outcomes: Iterable[Outcome]) -> str:
    """``283 bit for bit, 21 within ×4, 0 not reproduced``."""
    counts = dict.fromkeys(HOW, 0)
    for o in outcomes:
        counts[o.how] += 1
    return (f"{counts['bit for bit']} bit for bit, {counts['within the factor']} within "
            f"×{FACTOR:g}, {counts['not reproduced']} not reproduced")
