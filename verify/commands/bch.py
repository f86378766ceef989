"""``lieverify bch --degree N [--json]``: the BCH series in the Lyndon basis, exact coefficients."""

from __future__ import annotations

import argparse
import json
import sys

from reference.symbolic import bch as bch_series
from verify.errors import UserError

SLOW_DEGREE = 14
"""Degree 14 takes seconds; each further degree costs roughly four to eight times more."""


def _degree(text: str) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--degree must be an integer, got {text!r}") from None
    try:
        return bch_series.check_degree(value)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--degree", type=_degree, required=True, metavar="N",
        help=f"highest degree kept, 1..{bch_series.MAX_DEGREE}",
    )
    parser.add_argument(
        "--json", action="store_true",
        help='print {"terms": [{"coefficient": "1/12", "bracket": "[X,[X,Y]]"}, ...]}',
    )
    parser.add_argument(
        "--no-cache", action="store_true",
        help="compute from scratch; do not read or write the cache",
    )


def table(terms: list[bch_series.BCHTerm]) -> str:
    """A plain-text table: degree, coefficient, bracket."""
    rows = [("degree", "coefficient", "bracket")]
    rows += [(str(t.degree), str(t.coefficient), t.bracket) for t in terms]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    lines = [f"{a:>{w0}}  {b:>{w1}}  {c}" for a, b, c in rows]
    lines.insert(1, f"{'-' * w0}  {'-' * w1}  {'-' * max(len(r[2]) for r in rows)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    try:
        degree = bch_series.check_degree(args.degree)
    except ValueError as exc:
        raise UserError(f"--degree: {exc}") from None
    if degree > SLOW_DEGREE:
        print(
            f"lieverify bch: note: degree {degree} > {SLOW_DEGREE} takes minutes to hours and "
            "gigabytes of memory unless already cached (the free algebra has 2^N words)",
            file=sys.stderr,
        )
    terms = bch_series.bch(degree, cache=not getattr(args, "no_cache", False))
    if args.json:
        print(json.dumps(bch_series.to_json(terms), indent=2))
    else:
        print(f"log(exp X exp Y) to degree {degree}: {len(terms)} non-zero terms")
        print("Lyndon basis over X < Y, standard bracketing, [A,B] = AB - BA")
        print()
        print(table(terms))
    return 0
