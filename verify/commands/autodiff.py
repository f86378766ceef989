"""``lieverify autodiff TARGET``: check an autodiff target's derivatives of Exp and Log."""

from __future__ import annotations

from reference import ops
from verify.errors import UserError

OPS = ("exp", "log")
"""``verify.autodiff.OPS``, here so that ``--help`` does not import numpy (a test checks that
the two agree)."""


def add_arguments(parser) -> None:
    parser.add_argument("target", help="built-in name, package.module:object or file.py:object")
    parser.add_argument("--group", action="append", choices=list(ops.GROUPS), default=None,
                        help="only these groups (repeatable)")
    parser.add_argument("--op", action="append", choices=list(OPS), default=None,
                        help="only these operations (repeatable; default: exp and log)")
    parser.add_argument("--dtype", action="append", choices=["float64", "float32"],
                        default=None, help="only these dtypes (repeatable)")
    parser.add_argument("--python", default=None,
                        help="compute the target's derivatives under this Python interpreter "
                             "(default: the one the target names)")
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="seconds the target's interpreter may take (default 600)")
    parser.add_argument("--json", dest="json_out", default=None, metavar="PATH",
                        help="also write the result as JSON")


def run(args) -> int:
    from verify import jsonout
    from verify.autodiff import AutodiffError, check, table

    try:
        result = check(args.target, groups=args.group, dtypes=args.dtype,
                       ops=tuple(args.op or OPS), python=args.python, timeout=args.timeout)
    except AutodiffError as exc:
        raise UserError(str(exc)) from None
    print(table(result))
    if args.json_out:
        jsonout.write(args.json_out, result.to_dict(), indent=1)  # strict: non-finite as null
    return 1 if result.failed else 0
