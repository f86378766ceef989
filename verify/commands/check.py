"""``lieverify check TARGET``: measure a target and print its per-regime error table."""

from __future__ import annotations

import json

from verify import atomic, bounds, runner
from verify.errors import UserError
from verify.options import add_run_options, run_kwargs
from verify.table import print_table

help = "measure a target's errors in eps against the reference, per regime, and print the table"


def add_arguments(parser) -> None:
    parser.add_argument("target", help="built-in name, package.module:object or file.py:object")
    add_run_options(parser.add_argument)
    parser.add_argument("--json", dest="json_out", default=None, metavar="PATH",
                        help="also write the results as JSON")


def results_json(run_: runner.Run) -> dict:
    info = run_.target
    cases = []
    for cr in run_.cases:
        r = cr.result
        cases.append({
            "case": r.name, "group": r.group, "op": r.op, "dtype": r.dtype,
            "skipped": r.skipped, "error": r.error, "seconds": cr.seconds,
            "regimes": [
                {"regime": s.regime, "count": s.count, "failures": s.failures,
                 "uncertified": s.uncertified, "non_principal": s.non_principal,
                 "sign_flips": s.sign_flips, "failure_reasons": s.failure_reasons,
                 "stats": {m: st.__dict__ for m, st in s.stats.items()},
                 "worst": r.reproducers.get(s.regime)}
                for s in r.summaries
            ],
        })
    return {"target": info.to_dict() if hasattr(info, "to_dict") else str(info),
            "worker": run_.worker, "cases": cases}


def execute(args) -> tuple[runner.Run, bounds.Bounds]:
    b = bounds.load(args.config)
    try:
        run_ = runner.run(args.target, **run_kwargs(vars(args)))
    except KeyError as exc:
        raise UserError(str(exc.args[0]) if exc.args else str(exc)) from None
    return run_, b


def run(args) -> int:
    run_, b = execute(args)
    print_table(run_.results, b, title=f"{run_.target.name} {run_.target.version}")
    if args.json_out:
        atomic.write_text(args.json_out, json.dumps(results_json(run_), indent=1,
                                                    default=str) + "\n")
    return 0
