"""``lieverify claims [FILE] [--json] [--report PATH.md] [--strict] [--only ID ...]``.

Checks every claim of a claims file (default: the shipped transcription of the seed note) and
prints one line per claim, or JSON with ``--json``. Exit status: 0 when every claim holds
(``holds`` or ``holds numerically``), 1 when any fails or has the wrong order, 2 for a bad
file. With ``--report`` the Markdown report is written atomically and the exit status is 0
once it is written (the verdicts are in the report); add ``--strict`` to keep 1 for failures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import reference
from verify.errors import UserError

SEED_PATH = Path(reference.__file__).resolve().parent / "claims" / "seed.toml"
"""``reference.symbolic.claims.SEED_PATH``, here so that ``--help`` does not import the
symbolic layer (sympy; a test checks that the two agree)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", nargs="?", default=str(SEED_PATH),
                        help="claims file (TOML); default: the shipped seed.toml")
    parser.add_argument("--json", action="store_true", help="print the verdicts as JSON")
    parser.add_argument("--report", metavar="PATH.md", help="write the Markdown report")
    parser.add_argument("--strict", action="store_true",
                        help="with --report, still exit 1 when a claim fails")
    parser.add_argument("--only", nargs="+", metavar="ID", help="check only these claim ids")
    parser.add_argument("--points", type=int, default=12,
                        help="random points per numeric check (default 12)")


def run(args: argparse.Namespace) -> int:
    from reference.symbolic.claims import (
        HOLDS,
        HOLDS_NUMERICALLY,
        ClaimsError,
        check,
        load_claims,
        render_markdown,
    )
    from reference.symbolic.claims.report import dumps, write_atomic

    if args.points < 1:
        raise UserError(f"--points must be at least 1, got {args.points}")
    try:
        claims = load_claims(args.file)
        if args.only:
            claims = claims.select(args.only)
    except ClaimsError as exc:
        raise UserError(str(exc)) from None
    results = check(claims, points=args.points)
    if args.json:
        print(dumps(results, path=claims.path))
    else:
        width = max(len(v.id) for v in results)
        for v in results:
            print(f"{v.id:<{width}}  {v.verdict:<17}  {v.details}")
    all_hold = all(v.verdict in (HOLDS, HOLDS_NUMERICALLY) for v in results)
    if args.report:
        title = f"Claims: {claims.title}" if claims.title else "Claims"
        try:
            write_atomic(args.report, render_markdown(results, title=title, source=claims.source)
                         + "\n")
        except OSError as exc:
            raise UserError(f"cannot write the report {args.report}: {exc}") from None
        print(f"report written to {args.report}", file=sys.stderr)
        return 1 if (args.strict and not all_hold) else 0
    return 0 if all_hold else 1
