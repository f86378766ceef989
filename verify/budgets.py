"""Moved to ``verify.verdict.budgets``."""

from verify.verdict.budgets import BUDGETS, Budget, budget  # noqa: F401
