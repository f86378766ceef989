"""``lieverify conformance TARGET [--group G …] [--op O …] [--json] [--python PY]``.

A thin layer over ``verify.targets.libs.conformance.check_conformance``: per op the target
offers, the convention fields that apply, their declared values and whether the outputs agree
with the reference in that convention; where they do not, which declared field (or Jacobian
side) disagrees and what the library computes instead, with the evidence. ``--json`` is strict
JSON (``verify/schemas/conformance.schema.json``). Exit 0 when every op measured conforms, 1
when one disagrees or fails, 2 for bad usage.
"""

from __future__ import annotations

import argparse

from verify.verdict.options import (
    add_selection_options,
    add_worker_options,
    validate_selection,
    validate_worker,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", help="built-in name, package.module:object or file.py:object")
    add_selection_options(parser.add_argument)
    add_worker_options(parser.add_argument)
    parser.add_argument("--json", action="store_true",
                        help="print strict JSON (schema: verify/schemas/conformance.schema.json)")


def run(args: argparse.Namespace) -> int:
    from verify import jsonout
    from verify.targets.libs import conformance

    values = vars(args)
    validate_selection(values)
    validate_worker(values)
    result = conformance.check_conformance(args.target, groups=args.group, ops=args.op,
                                           python=args.python, timeout=args.timeout,
                                           strict=True)
    if not result.ops:
        from verify.errors import UserError

        raise UserError(f"target {result.target} offers no operation of the catalogue: "
                        "nothing to check")
    if args.json:
        print(jsonout.dumps(conformance.to_dict(result), indent=1, ensure_ascii=False))
    else:
        print(conformance.render(result), end="")
    return 0 if result.passed else 1
