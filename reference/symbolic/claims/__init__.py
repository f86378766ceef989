"""Checking what a note or paper claims: identities, Taylor series, limits, approximations.

``load_claims(path)`` reads a TOML claims file (format: ``reference.symbolic.claims.format``),
``check(claims)`` gives one :class:`Verdict` per claim (``holds``, ``holds numerically``,
``fails`` or ``wrong order``, with ``details``), ``render_markdown(verdicts)`` the report.
The shipped transcription of the seed note is ``SEED_PATH``.
"""

from reference.symbolic.claims.check import (
    FAILS,
    HOLDS,
    HOLDS_NUMERICALLY,
    VERDICTS,
    WRONG_ORDER,
    Settings,
    Verdict,
    check,
    check_claim,
)
from reference.symbolic.claims.format import (
    SEED_PATH,
    Claim,
    ClaimsError,
    ClaimsFile,
    claims_from_data,
    load_claims,
)
from reference.symbolic.claims.report import render_json, render_markdown

__all__ = [
    "FAILS",
    "HOLDS",
    "HOLDS_NUMERICALLY",
    "SEED_PATH",
    "VERDICTS",
    "WRONG_ORDER",
    "Claim",
    "ClaimsError",
    "ClaimsFile",
    "Settings",
    "Verdict",
    "check",
    "check_claim",
    "claims_from_data",
    "load_claims",
    "render_json",
    "render_markdown",
]
