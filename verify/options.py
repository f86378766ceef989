"""Moved to ``verify.verdict.options``."""

from verify.verdict.options import add_run_options, run_kwargs, validate  # noqa: F401
