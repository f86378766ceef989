"""Make the report: measure, classify, time, draw, write (every file atomically).

``make_report(...)`` writes into ``out``: ``report.md`` (no timings, no timestamps, no commit:
reproducible from the code, the pins and the seed), ``report.json`` (the record,
``verify.report.record``), ``report.html`` (one self-contained page: everything in report.md
plus the speed tables and every figure inline), ``speed.md`` (machine-dependent) and
``plots/*.png``; outside a checkout's ``reports/``, also ``seed-claims.md`` (the claims report
the page links to), so that every link resolves in ``out``. With ``json_only`` it writes the
record alone, to ``json_path``.
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from verify import atomic
from verify.report import claims as claims_mod
from verify.report import (
    collect,
    content,
    defects,
    findings,
    html,
    issues,
    markdown,
    plots,
    record,
    timing,
)
from verify.report.progress import bar


@dataclass
class Written:
    record: dict
    files: list[Path]
    seconds: dict[str, float]


def error_plots(measured_list, *, progress: bool | None = None) -> dict[str, bytes]:
    """One PNG per (group, op) that some measured target offers: ``{"SO3.exp": png}``."""
    names = [m.spec.name for m in measured_list if m.measured]
    colour = plots.colours(names)
    per: dict[tuple[str, str], dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for m in measured_list:
        if not m.measured:
            continue
        for cr in m.run.cases:
            if cr.errors is None or cr.samples is None:
                continue
            theta = collect.rotation_angles(cr)
            if theta is None:
                continue
            per[(cr.case.group, cr.case.op)][cr.case.dtype].append(
                (m.spec.name, plots.series_of(cr, theta)))
    keys = [k for k in collect.op_order() if k in per]
    jobs = [(f"{g}.{o}", dict(per[(g, o)]), colour) for g, o in keys]
    out = {}
    with _pool(len(jobs)) as pool, bar(len(jobs), "plots", progress) as advance:
        for key, data in (pool.map(_draw, jobs) if pool else map(_draw, jobs)):
            out[key] = data
            advance()
    return out


def _draw(job) -> tuple[str, bytes | str]:
    """A figure's PNG, or why it could not be drawn (a report is not lost to one figure)."""
    key, rows, colour = job
    try:
        return key, plots.png(plots.error_figure(key, rows, colour))
    except Exception as exc:
        where = traceback.extract_tb(exc.__traceback__)[-1]
        return key, (f"{type(exc).__name__}: {exc} ({Path(where.filename).name}:"
                     f"{where.lineno})")


@contextmanager
def _pool(jobs: int):
    """Figures are drawn on the local cores (forked workers; none for a handful of jobs)."""
    from verify.truth import default_workers, process_pool

    workers = min(default_workers(), jobs)
    if workers < 2 or jobs < 4:
        yield None
        return
    pool = process_pool(workers)  # every worker started now, before the progress bar's thread
    try:
        yield pool
    finally:
        pool.shutdown()


def speed_plot(rec: dict) -> bytes | None:
    speed = rec.get("speed")
    if not speed or not speed.get("entries"):
        return None
    worst = {}
    for e in rec["accuracy"]:
        vals = [r["normwise"].get("max") for r in e.get("regimes", [])]
        vals = [v for v in vals if isinstance(v, float)]
        if vals:
            worst[(e["target"], e["group"], e["op"], e["dtype"])] = max(vals)
    pts = defaultdict(list)
    for s in speed["entries"]:
        k = (s["target"], s["group"], s["op"], s["dtype"])
        if s.get("points_per_s") and k in worst:
            pts[s["dtype"]].append((s["target"], s["points_per_s"], worst[k]))
    colour = plots.colours([t["name"] for t in rec["targets"] if t["status"] == "measured"])
    return plots.png(plots.speed_accuracy_figure(pts, colour))


def make_report(names, *, suite: str = "default", out: str | os.PathLike = "reports",
                budget: str = "standard", seed: int = 0, json_path=None,
                json_only: bool = False, speed: bool = True, draw: bool = True,
                with_claims: bool = True, groups=None, ops=None, dtypes=None, n=None,
                cache_dir=None, timeout: float = 60.0, progress: bool | None = None,
                command: str = "lieverify report", log=None,
                links_from: str | os.PathLike | None = None,
                measure_defects: bool = True) -> Written:
    """``links_from``: the folder the page's links to other reports are relative to (default
    ``out``; ``--check`` builds in a temporary folder but links as from the committed one).
    ``measure_defects``: bisect each defect's onset through its target's worker
    (``verify.report.defects.measured_defects``); without it, the defects of the record alone."""
    t0 = time.monotonic()
    seconds = {}
    measured = collect.collect(names, budget=budget, seed=seed, groups=groups, ops=ops,
                               dtypes=dtypes, n=n, cache_dir=cache_dir, timeout=timeout,
                               progress=progress, log=log)
    seconds["measure"] = time.monotonic() - t0
    found = findings.all_findings(measured, budget=budget, seed=seed)
    findings.confirm_alone(found, timeout=timeout)
    t = time.monotonic()
    verdicts = claims_mod.verdicts(cache_dir=cache_dir) if with_claims else None
    seconds["claims"] = time.monotonic() - t
    t = time.monotonic()
    say = log or (lambda text: print(text, file=sys.stderr, flush=True))
    sp = timing.measure(measured, progress=progress, log=say) if speed else None
    seconds["speed"] = time.monotonic() - t
    restrictions = {"groups": list(groups) if groups else None,
                    "ops": list(ops) if ops else None,
                    "dtypes": list(dtypes) if dtypes else None, "n": n}
    rec = record.build(measured, found, suite=suite, budget=budget, seed=seed,
                       command=command, claims=verdicts, restrictions=restrictions, speed=sp)
    t = time.monotonic()
    rec["defects"] = (defects.measured_defects(rec, timeout=timeout, log=say)
                      if measure_defects else defects.defects(rec))
    seconds["defects"] = time.monotonic() - t
    files: list[Path] = []
    if json_only:
        record.write(json_path, rec)
        seconds["total"] = time.monotonic() - t0
        return Written(rec, [Path(json_path)], seconds)
    out = Path(out)
    t = time.monotonic()
    images: dict[str, bytes] = {}
    plot_files: dict[str, str] = {}
    if draw:
        for key, data in error_plots(measured, progress=progress).items():
            if isinstance(data, str):
                say(f"plots: {key} not drawn: {data}")
                continue
            images[f"plots/{key}.png"] = data
            plot_files[key] = f"plots/{key}.png"
        sp_png = speed_plot(rec)
        if sp_png is not None:
            images["plots/speed_accuracy.png"] = sp_png
    seconds["plots"] = time.monotonic() - t
    claims_link = claims_mod.LINK
    committed = record.ROOT / "reports" / claims_mod.LINK
    base = Path(links_from or out).resolve()
    if links_from is not None or (committed.is_file()
                                  and base.is_relative_to(committed.parent.resolve())):
        # inside a checkout's reports/ (or told where the page will live): link the committed
        # claims report
        claims_link = Path(os.path.relpath(committed, base)).as_posix()
    elif verdicts is not None:
        # anywhere else (a user's folder, outside any checkout): the claims report goes next
        # to the page, so that the link resolves in the folder it was written to
        files.append(atomic.write_text(out / claims_mod.LINK, claims_mod.markdown(verdicts)))
    # link the speed page only where there is one: written now, or already beside the page
    speed_link = "speed.md" if sp is not None or (base / "speed.md").is_file() else None
    blocks = content.report_blocks(rec, plot_files, claims_link, speed_link)
    speed_blocks = (content.speed_blocks(sp, "plots/speed_accuracy.png"
                                         if "plots/speed_accuracy.png" in images else None)
                    if sp is not None else [])
    for rel, data in images.items():
        files.append(atomic.write_bytes(out / rel, data))
    _remove_stale_plots(out / "plots", set(images))
    files += issues.write_all(out, rec)
    files.append(atomic.write_text(out / "report.md", markdown.render(blocks)))
    files.append(atomic.write_text(out / "report.json", record.dumps(rec)))
    if json_path is not None and Path(json_path).resolve() != (out / "report.json").resolve():
        files.append(atomic.write_text(json_path, record.dumps(rec)))
    if sp is not None:
        files.append(atomic.write_text(out / "speed.md", markdown.render(speed_blocks)))
    title = blocks[0].text if blocks else "lieverify report"
    files.append(atomic.write_text(out / "report.html",
                                   html.render(blocks + speed_blocks, images, title=title)))
    seconds["total"] = time.monotonic() - t0
    return Written(rec, files, seconds)


def _remove_stale_plots(folder: Path, written: set[str]) -> None:
    """PNGs left in ``folder`` by an earlier run that this one did not draw."""
    if not folder.is_dir():
        return
    for p in folder.glob("*.png"):
        if f"plots/{p.name}" not in written:
            p.unlink()
