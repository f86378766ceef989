"""``lieverify gate TARGET``: exit 0 when within bounds (and baseline), 1 when not, 2 bad usage.

The verdict is ``verify.verdict.decide``: the same definition of a defect as the report's
findings and the pytest plugin. ``--update-baseline`` records every check's failures as known
(written atomically) and exits 0; later runs fail only on regressions.
"""

from __future__ import annotations

from verify.commands.check import add_arguments as add_check_arguments
from verify.commands.check import execute, results_json
from verify.errors import UserError

# What measures and judges (numpy, the reference) is imported by ``run``, and the speed
# comparison (mpmath) only for --bench: ``lieverify gate --help`` needs only the options.

GATE_SCHEMA = 1


def add_arguments(parser) -> None:
    add_check_arguments(parser)
    parser.add_argument("--baseline", default=None, metavar="PATH",
                        help="baseline of known failures and observed errors (default: the "
                             "config's 'baseline')")
    parser.add_argument("--update-baseline", action="store_true",
                        help="write this run's failures and errors as the new baseline "
                             "(atomically) and exit 0; review the diff and commit it")
    parser.add_argument("--junit", default=None, metavar="PATH", help="write JUnit XML")
    parser.add_argument("--verdict-json", default=None, metavar="PATH",
                        help="write the verdict (every check and its message) as JSON "
                             "(schema: verify/schemas/verdict.schema.json)")
    parser.add_argument("--bench", default=None, metavar="CURRENT.json",
                        help="pytest-benchmark JSON of this revision, compared with "
                             "--bench-baseline")
    parser.add_argument("--bench-baseline", default=None, metavar="BASELINE.json",
                        help="saved pytest-benchmark JSON to compare --bench with")
    parser.add_argument("--max-ratio", type=float, default=1.25,
                        help="slowdown ratio (median) past which a significant change fails")
    parser.add_argument("--alpha", type=float, default=0.01,
                        help="significance level for the speed comparison")


def _documents(run_, b, result, baseline_path) -> tuple[dict, dict]:
    from verify import jsonout

    results = results_json(run_)
    head = {"schema": GATE_SCHEMA, "target": run_.target.name, "version": run_.target.version,
            "passed": result.passed, "n_checks": len(result.checks),
            "n_failed": len(result.failures),
            "n_known": sum(1 for c in result.checks if c.known)}
    skipped = [{"case": c.case, "reason": c.message} for c in result.skipped]
    gate_doc = {**head, "failures": [c.__dict__ for c in result.failures], "skipped": skipped,
                "results": results}
    verdict_doc = {**head, "checks": [c.__dict__ for c in result.checks], "skipped": skipped,
                   "bounds": {"source": b.source, "metric": b.metric, "default": b.default},
                   "baseline": str(baseline_path) if baseline_path else None,
                   "results": results}
    return jsonout.clean(gate_doc), jsonout.clean(verdict_doc)


def _write(option: str, path, write) -> None:
    """Write an output (atomically, by ``write``); an unwritable path is bad input naming the
    option."""
    try:
        write()
    except OSError as exc:
        raise UserError(f"{option} {path}: cannot be written ({exc.strerror or exc})") from None


def run(args) -> int:
    if bool(args.bench) != bool(args.bench_baseline):
        raise UserError("--bench and --bench-baseline go together")
    from verify import atomic, jsonout, verdict
    from verify.table import print_table

    run_, b = execute(args)
    baseline_path = args.baseline or b.baseline
    if args.update_baseline and not baseline_path:
        raise UserError("--update-baseline needs --baseline PATH or 'baseline' in the config")
    dispatch, version = run_.worker.get("dispatch"), run_.target.version
    if args.update_baseline:
        data = verdict.baseline_from(run_.results, run_.target.name, bounds=b,
                                     dispatch=dispatch, version=version)
        _write("--baseline", baseline_path, lambda: verdict.save_baseline(baseline_path, data))
        print(f"baseline written to {baseline_path}: review the diff and commit it")
    baseline = verdict.load_baseline(baseline_path) if baseline_path else None
    result = verdict.decide(run_, b, baseline)
    if args.bench:
        from verify import speed

        speed_checks = speed.compare(speed.load(args.bench), speed.load(args.bench_baseline),
                                     max_ratio=args.max_ratio, alpha=args.alpha,
                                     current_name=args.bench, baseline_name=args.bench_baseline)
        result = verdict.GateResult(result.checks + tuple(
            verdict.Check(c.name, "speed", c.passed, c.message, "speed")
            for c in speed_checks), result.skipped)
    print_table(run_.results, b, title=f"{run_.target.name} {run_.target.version}")
    for c in result.failures:
        print(f"FAIL {c.message}")
    known = [c for c in result.checks if c.known]
    for c in known:
        print(f"KNOWN {c.message}")
    n_fail = len(result.failures)
    print(f"gate: {'PASS' if result.passed else 'FAIL'} — {len(result.checks)} checks, "
          f"{n_fail} failed" + (f", {len(known)} known from the baseline" if known else "")
          + f" (metric {b.metric}, bounds from {b.source}"
          + (f", baseline {baseline_path}" if baseline else "") + ")")
    gate_doc, verdict_doc = _documents(run_, b, result, baseline_path if baseline else None)
    if args.junit:
        xml = verdict.junit_xml(result, suite=f"lieverify {run_.target.name}")
        _write("--junit", args.junit, lambda: atomic.write_text(args.junit, xml))
    if args.verdict_json:
        _write("--verdict-json", args.verdict_json,
               lambda: jsonout.write(args.verdict_json, verdict_doc, indent=1, default=str))
    if args.json_out:
        _write("--json", args.json_out,
               lambda: jsonout.write(args.json_out, gate_doc, indent=1, default=str))
    if args.update_baseline:
        return 0
    return 0 if result.passed else 1
