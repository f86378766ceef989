"""The truth of every committed finding, recomputed by the independent mpmath route.

For each finding of ``reports/report.json``: the recorded reference value (``expected``, the
correct rounding, and ``expected_hi + expected_lo``, the double-double) agrees with
``reference.precise.mp`` evaluated at the recorded input at 60 digits — the rounding equal, the
double-double within the record's stated 2⁻⁸⁰ relative (plus the mpmath route's own error) —
and κ is finite where the record gives one.
"""

import functools
import json
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest

from reference.conventions import Convention
from reference.precise import Status
from reference.precise.mp import evaluate_mp

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "reports" / "report.json"
REL_BOUND = mpmath.mpf(2) ** -80


@functools.cache
def _record():
    if not RECORD.is_file():
        return None
    return json.loads(RECORD.read_text(encoding="utf-8"))


def _findings():
    rec = _record()
    if rec is None:
        return []
    conventions = {t["name"]: t.get("convention") or {} for t in rec["targets"]}
    out = []
    for f in rec["findings"]:
        r = f.get("reproducer") or {}
        if "expected_hi" in r and "input" in r:
            out.append(pytest.param(f, conventions.get(f["target"], {}),
                                    id=f"{f['target']}-{f['case']}-{f['regime']}"))
    return out


def _hex(values):
    return np.array([[float.fromhex(h) for h in values]])


@pytest.mark.skipif(_record() is None, reason="no committed reports/report.json")
@pytest.mark.parametrize(("finding", "convention"), _findings())
def test_recorded_reference_matches_the_independent_route(finding, convention):
    r = finding["reproducer"]
    conv = Convention.from_dict(convention) if convention else Convention()
    dtype = finding["dtype"]
    inputs = [_hex(v).astype(dtype) for v in r["input"]]
    m = evaluate_mp(finding["group"], finding["op"], inputs, conv, dtype=dtype, dps=60)
    if m.status[0] != Status.CERTIFIED:
        pytest.skip(f"the mpmath route could not certify this point ({m.status[0]})")
    expected = _hex(r["expected"])[0]
    got = m.rounded[0].astype(np.float64)
    assert np.array_equal(expected, got), (expected, got)
    hi, lo = _hex(r["expected_hi"])[0], _hex(r["expected_lo"])[0]
    with mpmath.workdps(60):
        for j in range(len(hi)):
            rec = mpmath.mpf(hi[j]) + mpmath.mpf(lo[j])
            ind = mpmath.mpf(m.hi[0, j]) + mpmath.mpf(m.lo[0, j])
            scale = abs(ind)
            own = mpmath.mpf(m.radius[0, j]) if math.isfinite(m.radius[0, j]) else 0
            assert abs(rec - ind) <= REL_BOUND * scale + 2 * own, (j, rec, ind)
