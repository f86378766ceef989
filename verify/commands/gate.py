"""``lieverify gate TARGET``: exit 0 when within bounds (and baseline), 1 when not, 2 bad usage."""

from __future__ import annotations

import json

from verify import atomic, gate, speed
from verify.commands.check import add_arguments as add_check_arguments
from verify.commands.check import execute, results_json
from verify.errors import UserError
from verify.table import print_table

help = "gate a target: exit 0 within bounds and baseline, 1 past them, 2 for bad usage"


def add_arguments(parser) -> None:
    add_check_arguments(parser)
    parser.add_argument("--baseline", default=None, metavar="PATH",
                        help="baseline of observed errors (default: the config's 'baseline')")
    parser.add_argument("--update-baseline", action="store_true",
                        help="write the observed errors as the new baseline and pass")
    parser.add_argument("--junit", default=None, metavar="PATH", help="write JUnit XML")
    parser.add_argument("--verdict-json", default=None, metavar="PATH",
                        help="write the verdict (every check and its message) as JSON")
    parser.add_argument("--bench", default=None, metavar="CURRENT.json",
                        help="pytest-benchmark JSON of this revision, compared with "
                             "--bench-baseline")
    parser.add_argument("--bench-baseline", default=None, metavar="BASELINE.json",
                        help="saved pytest-benchmark JSON to compare --bench with")
    parser.add_argument("--max-ratio", type=float, default=1.25,
                        help="slowdown ratio (median) past which a significant change fails")
    parser.add_argument("--alpha", type=float, default=0.01,
                        help="significance level for the speed comparison")


def run(args) -> int:
    if bool(args.bench) != bool(args.bench_baseline):
        raise UserError("--bench and --bench-baseline go together")
    run_, b = execute(args)
    baseline_path = args.baseline or b.baseline
    if args.update_baseline:
        if not baseline_path:
            raise UserError("--update-baseline needs --baseline PATH or 'baseline' in the config")
        gate.save_baseline(baseline_path, gate.baseline_from(
            run_.results, run_.target.name, dispatch=run_.worker.get("dispatch"),
            version=run_.target.version))
        print(f"baseline written to {baseline_path}")
    baseline = gate.load_baseline(baseline_path) if baseline_path else None
    verdict = gate.judge(run_.results, b, baseline, dispatch=run_.worker.get("dispatch"),
                         version=run_.target.version)
    speed_checks = []
    if args.bench:
        speed_checks = speed.compare(speed.load(args.bench), speed.load(args.bench_baseline),
                                     max_ratio=args.max_ratio, alpha=args.alpha,
                                     current_name=args.bench, baseline_name=args.bench_baseline)
        verdict = gate.GateResult(verdict.checks + tuple(
            gate.Check(c.name, "speed", c.passed, c.message, "speed") for c in speed_checks))
    print_table(run_.results, b, title=f"{run_.target.name} {run_.target.version}")
    for c in verdict.failures:
        print(f"FAIL {c.message}")
    n_fail = len(verdict.failures)
    print(f"gate: {'PASS' if verdict.passed else 'FAIL'} — {len(verdict.checks)} checks, "
          f"{n_fail} failed (bounds from {b.source})")
    if args.junit:
        suite = f"lieverify {run_.target.name}"
        atomic.write_text(args.junit, gate.junit_xml(verdict, suite=suite))
    if args.verdict_json:
        atomic.write_text(args.verdict_json, json.dumps(
            {**verdict.to_json(), "results": results_json(run_)}, indent=1, default=str) + "\n")
    if args.json_out:
        atomic.write_text(args.json_out, json.dumps(results_json(run_), indent=1,
                                                    default=str) + "\n")
    return 0 if verdict.passed else 1
