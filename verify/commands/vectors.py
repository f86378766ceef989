"""``lieverify vectors``: certified test vectors for one operation, for any language."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from verify.errors import UserError

FORMATS = ("jsonl", "csv", "npz")
"""``verify.vectors.FORMATS``, here so that ``--help`` does not import the reference (a test
checks that the two agree)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("group", metavar="GROUP", help="SO2, SE2, SO3, SE3, Sim3 or S3")
    parser.add_argument("op", metavar="OP", help="an operation of reference/ops.py, e.g. log")
    src = parser.add_mutually_exclusive_group()
    src.add_argument("--n", type=int, default=None,
                     help="number of sampled points (default: the standard corpus count)")
    src.add_argument("--inputs", type=Path, default=None, metavar="FILE",
                     help="JSON Lines file whose \"input\" fields are the points to answer")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    parser.add_argument("--convention", default="", metavar="K=V,...",
                        help="e.g. tangent_order=rho_phi,quaternion_order=xyzw")
    parser.add_argument("--dtype", default="float64", choices=["float64", "float32"])
    parser.add_argument("--format", choices=list(FORMATS), default=None,
                        help="output format (default: from the --out suffix)")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE")
    parser.add_argument("--cache-dir", type=Path, default=None,
                        help="reference cache (default $LIEVERIFY_CACHE_DIR or ~/.cache/lieverify)")
    parser.add_argument("--no-cache", action="store_true", help="neither read nor write it")
    parser.add_argument("--workers", type=int, default=None, help="local processes")
    parser.add_argument("--digits", type=int, default=32, metavar="N",
                        help="significant digits of output_decimal, each certified (default "
                             "32; 0: no decimals, which is most of the time of a cheap op)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from verify import vectors

    case = vectors.case_of(args.group, args.op, args.dtype, args.convention)
    fmt = args.format or vectors.format_of(args.out)
    if args.n is not None and args.n < 1:
        raise UserError(f"--n {args.n}: expected at least 1 point")
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers {args.workers}: expected at least 1 process")
    if not 0 <= args.digits <= 200:
        raise UserError(f"--digits {args.digits}: expected 0 (no decimals) to 200")
    kw = dict(cache_dir=args.cache_dir, use_cache=not args.no_cache, workers=args.workers,
              progress=False if args.quiet else None, digits=args.digits)
    if args.inputs is not None:
        inputs, where = vectors.read_inputs(args.inputs, case)
        truth = vectors.given(case, inputs, where=where, **kw)
    else:
        truth = vectors.sampled(case, args.n, args.seed, **kw)
    vectors.write(truth, args.out, fmt)
    counts = ", ".join(f"{v} {k}" for k, v in truth.counts().items() if v)
    if not args.quiet:
        print(f"{args.out}: {truth.samples.n} points of {case} ({counts})", file=sys.stderr)
    return 0
