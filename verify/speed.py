"""The speed gate: current pytest-benchmark timings against a saved baseline.

A benchmark fails when it is slower than the baseline by more than ``max_ratio`` (on the median)
AND the slowdown is statistically significant (one-sided, level ``alpha``), as asv does: noise
alone on a shared machine must not fail CI, and a real regression must not hide in it.
Significance uses the raw timings when both runs saved them (``--benchmark-save-data``):
a Mann–Whitney U test; otherwise Welch's t-test on the saved mean, stddev and rounds.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import mpmath

from verify.errors import UserError


@dataclass(frozen=True)
class SpeedCheck:
    name: str
    ratio: float
    p_value: float
    passed: bool
    message: str


def _welch_p(m1, s1, n1, m2, s2, n2) -> float:
    """One-sided p-value for mean1 > mean2."""
    v1, v2 = s1 * s1 / n1, s2 * s2 / n2
    if v1 + v2 == 0:
        return 0.0 if m1 > m2 else 1.0
    t = (m1 - m2) / math.sqrt(v1 + v2)
    df = (v1 + v2) ** 2 / ((v1 * v1 / (n1 - 1) if n1 > 1 else 0) +
                           (v2 * v2 / (n2 - 1) if n2 > 1 else 0) or 1e-300)
    df = max(df, 1.0)
    # P(T > t) for Student's t with df degrees of freedom
    x = df / (df + t * t)
    tail = 0.5 * float(mpmath.betainc(df / 2, 0.5, 0, x, regularized=True))
    return tail if t > 0 else 1 - tail


def _mann_whitney_p(a: list[float], b: list[float]) -> float:
    """One-sided p-value that a is stochastically larger than b (normal approximation)."""
    pooled = sorted([(x, 0) for x in a] + [(x, 1) for x in b])
    ranks = [0.0] * len(pooled)
    i = 0
    ties = 0.0
    while i < len(pooled):
        j = i
        while j + 1 < len(pooled) and pooled[j + 1][0] == pooled[i][0]:
            j += 1
        r = (i + j) / 2 + 1
        for k in range(i, j + 1):
            ranks[k] = r
        t = j - i + 1
        ties += t**3 - t
        i = j + 1
    n1, n2 = len(a), len(b)
    r1 = sum(r for r, (_, g) in zip(ranks, pooled) if g == 0)
    u = r1 - n1 * (n1 + 1) / 2
    mu = n1 * n2 / 2
    n = n1 + n2
    sigma = math.sqrt(n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1)))) if n > 1 else 0
    if sigma == 0:
        return 0.0 if u > mu else 1.0
    z = (u - mu - 0.5) / sigma
    return 0.5 * math.erfc(z / math.sqrt(2))


def _index(data: dict, source: str) -> dict[str, dict]:
    try:
        return {b["fullname"]: b["stats"] for b in data["benchmarks"]}
    except (KeyError, TypeError):
        raise UserError(
            f"{source}: not a pytest-benchmark JSON file (no benchmarks[].stats)"
        ) from None


def load(path: str | Path) -> dict:
    p = Path(path)
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserError(f"{p}: no such benchmark file") from None
    except json.JSONDecodeError as exc:
        raise UserError(f"{p}: not valid JSON ({exc})") from None


def compare(current: dict, baseline: dict, *, max_ratio: float = 1.25, alpha: float = 0.01,
            current_name: str = "current", baseline_name: str = "baseline") -> list[SpeedCheck]:
    cur = _index(current, current_name)
    base = _index(baseline, baseline_name)
    checks = []
    for name in sorted(cur):
        if name not in base:
            continue
        c, b = cur[name], base[name]
        ratio = c["median"] / b["median"] if b["median"] > 0 else math.inf
        if c.get("data") and b.get("data"):
            p = _mann_whitney_p(list(c["data"]), list(b["data"]))
            test = "Mann–Whitney"
        else:
            p = _welch_p(c["mean"], c["stddev"], c["rounds"], b["mean"], b["stddev"], b["rounds"])
            test = "Welch"
        slow = ratio > max_ratio and p < alpha
        msg = (f"{name}: median {c['median']:.3g} s vs {b['median']:.3g} s (×{ratio:.2f}, "
               f"{test} p = {p:.2g})")
        if slow:
            msg += f" — slower than ×{max_ratio} and significant at {alpha}"
        checks.append(SpeedCheck(name, ratio, p, not slow, msg))
    return checks
