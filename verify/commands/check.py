"""``lieverify check TARGET``: measure a target and print its per-regime error table."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from verify.errors import UserError
from verify.verdict.options import add_run_options, run_kwargs

if TYPE_CHECKING:
    from verify import runner, verdict

# The runner, the reference and numpy are imported by the functions that measure, not here:
# ``lieverify check --help`` and ``gate --help`` need only the options.

CHECK_SCHEMA = 1


def add_arguments(parser) -> None:
    parser.add_argument("target", help="built-in name, package.module:object or file.py:object")
    add_run_options(parser.add_argument)
    parser.add_argument("--json", dest="json_out", default=None, metavar="PATH",
                        help="also write the results as strict JSON (schema: verify/schemas/"
                             "check.schema.json; for gate, gate.schema.json)")


def _stat(st) -> dict:
    """A metric's max/p99/RMS; null values with status "infinite" where an error overflowed
    (max inf), "no finite values" where there is none."""
    d = dict(st.__dict__)
    if all(math.isfinite(v) for v in d.values()):
        status = "ok"
    else:
        status = "infinite" if math.isinf(d["max"]) else "no finite values"
    return {**d, "status": status}


def _evidence(ev: dict) -> dict:
    return {k: {f: v for f, v in e.items() if f != "values"} for k, e in ev.items()}


def results_json(run_: runner.Run) -> dict:
    from verify import jsonout

    info = run_.target
    cases = []
    for cr in run_.cases:
        r = cr.result
        status = "skipped" if r.skipped else "failed" if r.error else "measured"
        cases.append({
            "case": r.name, "group": r.group, "op": r.op, "dtype": r.dtype, "status": status,
            "skipped": r.skipped, "error": r.error, "seconds": cr.seconds,
            "regimes": [
                {"regime": s.regime, "count": s.count, "failures": s.failures,
                 "uncertified": s.uncertified, "non_principal": s.non_principal,
                 "sign_flips": s.sign_flips, "failure_reasons": s.failure_reasons,
                 "stats": {m: _stat(st) for m, st in s.stats.items()},
                 "evidence": _evidence(r.evidence.get(s.regime, {})),
                 "worst": r.reproducers.get(s.regime)}
                for s in r.summaries
            ],
        })
    return jsonout.clean({
        "schema": CHECK_SCHEMA,
        "target": info.to_dict() if hasattr(info, "to_dict") else {"name": str(info)},
        "worker": run_.worker, "cases": cases})


def execute(args) -> tuple[runner.Run, verdict.Bounds]:
    from verify import runner, verdict

    kwargs = run_kwargs(vars(args))
    b = verdict.load(args.config).with_metric(args.metric)
    try:
        run_ = runner.run(args.target, **kwargs)
    except KeyError as exc:
        raise UserError(str(exc.args[0]) if exc.args else str(exc)) from None
    b.check_patterns(verdict.offered_cells(run_.target))
    verdict.require_measured(run_.results)
    return run_, b


def run(args) -> int:
    from verify import jsonout
    from verify.table import print_table

    run_, b = execute(args)
    print_table(run_.results, b, title=f"{run_.target.name} {run_.target.version}")
    if args.json_out:
        try:
            jsonout.write(args.json_out, results_json(run_), indent=1, default=str)
        except OSError as exc:
            raise UserError(f"--json {args.json_out}: cannot be written "
                            f"({exc.strerror or exc})") from None
    return 0
