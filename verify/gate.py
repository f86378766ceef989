"""Moved to ``verify.verdict`` (``verify.verdict.gate`` and ``verify.verdict.baseline``)."""

from verify.verdict.baseline import (  # noqa: F401
    BASELINE_SCHEMA,
    baseline_from,
    load_baseline,
    save_baseline,
)
from verify.verdict.gate import *  # noqa: F401,F403
from verify.verdict.gate import CaseResult, Check, GateResult, judge, junit_xml  # noqa: F401
