"""``lieverify ops [GROUP] [--convention K=V,…] [--json]``: the operation catalogue.

A thin layer over ``verify.catalogue``: every operation with its definition, its inputs' and
output's kinds and sizes in the chosen convention, and the convention fields that apply to it.
``--json`` is strict JSON (``verify/schemas/ops.schema.json``). The help ends with the one
definition of the error metrics (``verify.catalogue.METRICS``).
"""

from __future__ import annotations

import argparse

from reference import ops as catalogue_ops
from reference.conventions import ConventionError
from verify import catalogue
from verify.errors import UserError

epilog = "Error metrics (the README's \"Error metrics\" section is this text):\n\n" + \
    catalogue.METRICS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("group", nargs="?", choices=list(catalogue_ops.GROUPS), metavar="GROUP",
                        help=f"only this group ({', '.join(catalogue_ops.GROUPS)})")
    parser.add_argument("--convention", default=None, metavar="K=V,...",
                        help="sizes and fields in this convention, e.g. "
                             "tangent_order=rho_phi,rotation_form=quaternion (default: the "
                             "note's, " + catalogue.NOTE.key() + ")")
    parser.add_argument("--json", action="store_true",
                        help="print strict JSON (schema: verify/schemas/ops.schema.json)")


def run(args: argparse.Namespace) -> int:
    try:
        convention = catalogue.parse_convention(args.convention)
    except ConventionError as exc:
        raise UserError(f"--convention: {exc}") from None
    data = catalogue.listing(args.group, convention)
    print(catalogue.dumps(data) if args.json else catalogue.render(data), end="" if not
          args.json else "\n")
    return 0
