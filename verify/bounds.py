"""Moved to ``verify.verdict.bounds`` (the bounds table and its documentation)."""

from verify.verdict.bounds import *  # noqa: F401,F403
from verify.verdict.bounds import METRICS, Bounds, load, parse  # noqa: F401
