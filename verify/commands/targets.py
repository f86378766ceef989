"""``lieverify targets [--json]``: the built-in targets with their library versions.

A thin layer over ``verify.targets.listing``: specimens, the exemplary implementation, every
library adapter (the library's version where it runs, or how to install it) and every driver
(its build, or how to build it). Nothing is imported or started to find the versions.
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print strict JSON")
    parser.add_argument("--available", action="store_true",
                        help="only the targets that can run here")


def run(args: argparse.Namespace) -> int:
    from verify.targets import listing

    entries = listing.listing()
    if args.available:
        entries = [e for e in entries if e["available"]]
    print(listing.dumps(entries) if args.json else listing.render(entries), end="\n"
          if args.json else "")
    return 0
