"""The shipped transcription of the seed note: it parses, and known items get known verdicts."""

from __future__ import annotations

import re

import pytest

from reference.symbolic.claims import (
    FAILS,
    HOLDS,
    HOLDS_NUMERICALLY,
    SEED_PATH,
    WRONG_ORDER,
    check,
    load_claims,
)


@pytest.fixture(scope="module")
def seed():
    return load_claims(SEED_PATH)


def test_seed_parses_and_covers_every_numbered_equation(seed):
    ids = [c.id for c in seed]
    assert len(ids) == len(set(ids)) > 80
    for n in range(1, 13):
        assert any(re.fullmatch(rf"eq{n}[a-z-]*.*", i) for i in ids), f"eq. ({n}) missing"
    wheres = " ".join(c.where for c in seed)
    for place in ("program for R", "program for T", "Taylor series of C", "power reduction",
                  "inverse of T", "composition", "BCH", "quaternion product"):
        assert place in wheres
    assert all(c.statement and c.where for c in seed)


# Textbook facts, independent of the note: C = (θ − sin θ)/θ³ = 1/6 − θ²/120 + θ⁴/5040 − …;
# Exp(φ) = I + [φ×] + O(θ²) (so the note's I − [φ×] is Rᵀ's); the pure quaternion exp uses
# the full angle; V ρ, not V u, is the translation of Exp; φ = ωΔt is a 3-vector.
EXPECTED = {
    "s6-taylor-C": FAILS,
    "s3-taylor-A": HOLDS,
    "s6-taylor-B": HOLDS,
    "s6-limit-C": HOLDS,
    "eq2-from-eq1": HOLDS,
    "s5-power-3": HOLDS,
    "s4-product-left": HOLDS,
    "s6-V-step3": HOLDS,
    "eq6": WRONG_ORDER,
    "s5-bch-left": WRONG_ORDER,
    "s6-VT-display-a": FAILS,
    "s3-program-dimension": FAILS,
    "s5-quaternion-exp": FAILS,
    "s6-program-exp": FAILS,
    "s7-compose": HOLDS,
}


@pytest.fixture(scope="module")
def verdicts(seed):
    return {v.id: v for v in check(seed.select(list(EXPECTED)), points=6,
                                   alternative_points=4)}


@pytest.mark.parametrize("ident", list(EXPECTED))
def test_known_verdicts(verdicts, ident):
    assert verdicts[ident].verdict == EXPECTED[ident], verdicts[ident].details


def test_wrong_items_say_what_is_right(verdicts):
    assert "claimed 1/720, true 1/5040" in verdicts["s6-taylor-C"].details
    assert verdicts["eq6"].data["holds_with"].startswith("R replaced by Rᵀ")
    assert verdicts["s5-bch-left"].data["holds_with"].startswith("R replaced by Rᵀ")
    assert verdicts["s6-VT-display-a"].data["holds_with"] == "V replaced by Vᵀ"
    assert "lhs = 3" in verdicts["s3-program-dimension"].details


def test_exp_claims_hold(seed):
    (v,) = check(seed.select(["eq1"]), points=4)
    assert v.verdict in (HOLDS, HOLDS_NUMERICALLY)


def test_shipped_report_lists_every_seed_claim(seed):
    """reports/seed-claims.md is regenerated (`make report`) whenever seed.toml changes."""
    from pathlib import Path

    report = Path(__file__).resolve().parents[2] / "reports" / "seed-claims.md"
    text = report.read_text(encoding="utf-8")
    listed = re.findall(r"^## (\S+)$", text, flags=re.M)
    assert listed == [c.id for c in seed]
