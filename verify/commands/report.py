"""``lieverify report``: the accuracy and speed report of the default targets (or chosen ones).

    lieverify report [--targets a,b,...] [--suite default|torch] [--budget standard]
                     [--seed 0] [--out reports/] [--json PATH] [--no-speed] [--no-plots]

Writes ``report.md``, ``libs/<target>.md``, ``report.json``, ``report.html``, ``speed.md`` and
``plots/`` into ``--out`` (default ``reports/``, ``reports/torch/`` for ``--suite torch``);
``--json PATH`` alone writes only the JSON record, to PATH. A target that cannot be measured
(library not installed, driver not built, a spec naming nothing) is in the report with the
reason. Exit 0 once written; 2 for bad usage (an unknown target name, say). ``--check`` remakes
the report in a temporary folder and exits 1 when its reproducible part (report.md, the library
pages, the record less ``provenance`` and ``speed``) differs from the one in ``--out``: bit for
bit for each target measured with the committed dispatch signature and version, within a factor
for the others (``verify.report.compare``); it says how many findings reproduced which way.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from reference import ops
from verify.budgets import BUDGETS
from verify.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--targets", default=None, metavar="A,B,...",
                        help="comma-separated target names (default: the suite's targets: "
                             "exemplary, note-group, careful, every library and driver)")
    parser.add_argument("--suite", default="default", choices=["default", "torch"],
                        help="default: the libraries of .venv and .venvs/<own>; torch: the "
                             "PyTorch libraries of .venvs/torch (written under reports/torch)")
    parser.add_argument("--budget", default="standard", choices=list(BUDGETS),
                        help="how much each target is measured (default standard)")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output folder (default reports/, or reports/torch/)")
    parser.add_argument("--json", dest="json_path", default=None, metavar="PATH",
                        help="write only the JSON record, to PATH")
    parser.add_argument("--no-speed", action="store_true", help="skip the speed measurements")
    parser.add_argument("--no-plots", action="store_true", help="draw no figures")
    parser.add_argument("--check", action="store_true",
                        help="remake the report in a temporary folder and compare it with the "
                             "one in --out (report.md and the JSON record less its machine-"
                             "dependent parts): exit 1 when they differ")
    parser.add_argument("--no-claims", action="store_true",
                        help="leave out the seed note's claims section")
    parser.add_argument("--group", action="append", choices=list(ops.GROUPS), default=None,
                        help="only these groups (repeatable; default: every group)")
    parser.add_argument("--op", action="append", default=None,
                        help="only these operations (repeatable)")
    parser.add_argument("--dtype", action="append", choices=["float64", "float32"],
                        default=None, help="only these dtypes (repeatable)")
    parser.add_argument("--n", type=int, default=None, help="points per case (default: the "
                                                            "budget's)")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="per-batch timeout in seconds (default 60)")
    parser.add_argument("--cache-dir", default=None,
                        help="reference cache directory (default $LIEVERIFY_CACHE_DIR or "
                             "~/.cache/lieverify)")


def command_line(args) -> str:
    """The canonical command that makes this report (recorded in it)."""
    parts = ["lieverify", "report"]
    if args.targets:
        parts += ["--targets", args.targets]
    if args.suite != "default":
        parts += ["--suite", args.suite]
    parts += ["--budget", args.budget, "--seed", str(args.seed)]
    for flag, values in (("--group", args.group), ("--op", args.op), ("--dtype", args.dtype)):
        for v in values or ():
            parts += [flag, v]
    if args.n is not None:
        parts += ["--n", str(args.n)]
    if args.no_speed:
        parts.append("--no-speed")
    if args.no_plots:
        parts.append("--no-plots")
    if args.no_claims:
        parts.append("--no-claims")
    return " ".join(parts)


def run(args) -> int:
    from verify.report import build, collect

    if args.n is not None and args.n < 1:
        raise UserError(f"--n must be at least 1, got {args.n}")
    if args.timeout <= 0:
        raise UserError(f"--timeout must be positive, got {args.timeout}")
    known_ops = sorted({o for (_, o) in ops.OPS})
    for o in args.op or ():
        if o not in known_ops:
            raise UserError(f"--op {o!r}: no such operation; known: {', '.join(known_ops)}")
    names = (collect.parse_targets(args.targets) if args.targets
             else collect.default_targets(args.suite))
    out = args.out or ("reports" if args.suite == "default" else "reports/torch")
    if args.check:
        return check(args, names, Path(out))
    from verify.report import record

    git = record.git_commit()
    if git.get("dirty"):
        print(f"report: the work tree has uncommitted changes to tracked files (git status): "
              f"the record says dirty: true and commit {git['commit'][:12]} does not reproduce "
              f"it; commit first for a report that does", file=sys.stderr)
    written = build.make_report(
        names, suite=args.suite, out=out, budget=args.budget, seed=args.seed,
        json_path=args.json_path, json_only=args.json_path is not None,
        speed=not args.no_speed, draw=not args.no_plots, with_claims=not args.no_claims,
        groups=args.group, ops=args.op, dtypes=args.dtype, n=args.n,
        cache_dir=args.cache_dir, timeout=args.timeout, command=command_line(args))
    s = written.seconds
    print(f"report: {len(written.files)} files written "
          f"({', '.join(str(p) for p in written.files if p.suffix != '.png')}"
          f"{', plots/' if any(p.suffix == '.png' for p in written.files) else ''}) in "
          f"{s['total']:.1f} s (measuring {s['measure']:.1f} s, claims {s['claims']:.1f} s, "
          f"speed {s['speed']:.1f} s, defects {s.get('defects', 0.0):.1f} s, plots "
          f"{s.get('plots', 0.0):.1f} s)", file=sys.stderr)
    return 0


def check(args, names, out: Path) -> int:
    """Remake the report and compare its reproducible part with the one in ``out``."""
    from verify import reproduce
    from verify.report import build, record

    committed_md = out / "report.md"
    committed = record.load(out / "report.json")
    if not committed_md.is_file():
        raise UserError(f"{committed_md}: no such report")
    with tempfile.TemporaryDirectory(prefix="lieverify-report-") as tmp:
        build.make_report(
            names, suite=args.suite, out=tmp, budget=args.budget, seed=args.seed,
            speed=False, draw=False, with_claims=not args.no_claims, groups=args.group,
            ops=args.op, dtypes=args.dtype, n=args.n, cache_dir=args.cache_dir,
            timeout=args.timeout, command=committed["generator"]["command"], links_from=out)
        fresh_md = (Path(tmp) / "report.md").read_text(encoding="utf-8")
        fresh_libs = {p.name: p.read_text(encoding="utf-8")
                      for p in sorted((Path(tmp) / "libs").glob("*.md"))}
        fresh = record.load(Path(tmp) / "report.json")
    from verify.report import compare

    result = compare.compare(committed, fresh)
    problems = list(result.problems)
    if not result.other_dispatch:
        old_md = committed_md.read_text(encoding="utf-8")
        if _without_figures(old_md) != _without_figures(fresh_md):
            problems.append(f"{committed_md} differs from the remade page")
        old_libs = {p.name: p.read_text(encoding="utf-8")
                    for p in sorted((out / "libs").glob("*.md"))}
        for name in sorted(set(old_libs) | set(fresh_libs)):
            if name not in old_libs or name not in fresh_libs:
                problems.append(f"{out / 'libs' / name}: "
                                + ("not in the remade report" if name in old_libs
                                   else "missing (the remade report has it)"))
            elif _without_figures(old_libs[name]) != _without_figures(fresh_libs[name]):
                problems.append(f"{out / 'libs' / name} differs from the remade page")
    for name, why in result.other_dispatch.items():
        print(f"report check: {name} ran under another dispatch ({why}): its cells and "
              f"findings compared within ×{reproduce.FACTOR:g}", file=sys.stderr)
    if result.other_dispatch:
        print(f"report check: {committed_md} not compared line by line "
              f"({len(result.other_dispatch)} target(s) under another dispatch); the record "
              f"was compared instead", file=sys.stderr)
    for p in problems[:20]:
        print(p, file=sys.stderr)
    if len(problems) > 20:
        print(f"… and {len(problems) - 20} more", file=sys.stderr)
    print(f"report check: findings {reproduce.summary(result.outcomes)}", file=sys.stderr)
    if problems:
        print(f"report check: {len(problems)} difference(s) from {out}", file=sys.stderr)
        return 1
    print(f"report check: {out} matches the remade report", file=sys.stderr)
    return 0


def _without_figures(md: str) -> str:
    """The page without its figures section (the check draws none): from its heading to the
    next heading of the same level."""
    out, skip = [], None
    for line in md.split("\n"):
        level = len(line) - len(line.lstrip("#")) if line.startswith("#") else 0
        if level and line[level:].strip() == "Error against θ":
            skip = level
            continue
        if skip is not None:
            if level and level <= skip:
                skip = None
            else:
                continue
        out.append(line)
    return "\n".join(out).rstrip("\n")
