"""Make the report: measure, classify, time, draw, write (every file atomically).

``make_report(...)`` writes into ``out``: ``report.md`` (no timings, no timestamps, no commit:
reproducible from the code, the pins and the seed: the targets, the leaderboard, the defects
ranked, the summary, the claims, links to the rest), ``libs/<target>.md`` (one page per
measured target: its defects, findings, regime tables and figure), ``report.json`` (the record,
``verify.report.record``), ``report.html`` (one self-contained page: everything in the Markdown
pages, one section per target, filters, the speed tables and every figure inline), ``speed.md``
(machine-dependent) and ``plots/<target>.png``; outside a checkout's ``reports/``, also
``seed-claims.md`` (the claims report the page links to), so that every link resolves in
``out``. With ``json_only`` it writes the record alone, to ``json_path``. ``render`` makes every
page of a saved record (``render_record`` writes them, without figures).
"""

from __future__ import annotations

import json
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
    pages,
    plots,
    record,
    timing,
)
from verify.report import ranked as defects_mod
from verify.report.progress import bar


@dataclass
class Written:
    record: dict
    files: list[Path]
    seconds: dict[str, float]


def library_plots(measured_list, defects: list[dict] | None = None, *,
                  progress: bool | None = None) -> dict[str, bytes | str]:
    """One PNG per measured target: small multiples of its error against θ, one panel per
    operation, beside the exemplary floor, with its defects' onsets: ``{"gtsam": png}``."""
    per: dict[str, dict[tuple[str, str], dict[str, dict]]] = defaultdict(
        lambda: defaultdict(dict))
    for m in measured_list:
        if not m.measured:
            continue
        for cr in m.run.cases:
            if cr.errors is None or cr.samples is None:
                continue
            theta = collect.rotation_angles(cr)
            if theta is None:
                continue
            per[m.spec.name][(cr.case.group, cr.case.op)][cr.case.dtype] = plots.thin(
                plots.series_of(cr, theta))
    onsets: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for x in defects or ():
        o = x.get("onset") or {}
        for g, op in defects_mod.parts(x):
            onsets[(x["target"], g, op)] += [v for v in (o.get("theta"), o.get("theta_high"))
                                             if isinstance(v, (int, float))]
    floor = per.get("exemplary", {})
    order = collect.op_order()
    jobs = []
    for name, cases in per.items():
        panels = [(f"{g}.{o}", cases[(g, o)], floor.get((g, o), {}), onsets.get((name, g, o), []))
                  for g, o in order if (g, o) in cases]
        jobs.append((name, panels))
    out = {}
    with _pool(len(jobs)) as pool, bar(len(jobs), "plots", progress) as advance:
        for key, data in (pool.map(_draw, jobs) if pool else map(_draw, jobs)):
            out[key] = data
            advance()
    return out


def _draw(job) -> tuple[str, bytes | str]:
    """A figure's PNG, or why it could not be drawn (a report is not lost to one figure)."""
    key, panels = job
    try:
        return key, plots.png(plots.library_figure(key, panels), dpi=plots.SMALL_DPI,
                             palette=plots.SMALL_PALETTE)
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
    # as it will be saved (strict JSON: null where not finite), so that the pages made now are
    # the pages made from the saved record
    rec = json.loads(record.dumps(rec))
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
        ranked = defects_mod.of(rec)
        for key, data in library_plots(measured, ranked, progress=progress).items():
            if isinstance(data, str):
                say(f"plots: {key} not drawn: {data}")
                continue
            images[f"plots/{pages.slug(key)}.png"] = data
            plot_files[key] = f"plots/{pages.slug(key)}.png"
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
    speed_blocks = (content.speed_blocks(sp, "plots/speed_accuracy.png"
                                         if "plots/speed_accuracy.png" in images else None)
                    if sp is not None else [])
    texts = render(rec, base=base, plot_files=plot_files, claims_link=claims_link,
                   speed_link=speed_link, images=images, extra_html=speed_blocks)
    for rel, data in images.items():
        files.append(atomic.write_bytes(out / rel, data))
    _remove_stale_plots(out / "plots", set(images))
    _remove_stale_pages(out / "libs", {k for k in texts if k.startswith("libs/")})
    files += issues.write_all(out, rec)
    files.append(atomic.write_text(out / "report.md", texts["report.md"]))
    files.append(atomic.write_text(out / "report.json", record.dumps(rec)))
    for rel in sorted(texts):
        if rel.startswith("libs/"):
            files.append(atomic.write_text(out / rel, texts[rel]))
    if json_path is not None and Path(json_path).resolve() != (out / "report.json").resolve():
        files.append(atomic.write_text(json_path, record.dumps(rec)))
    if sp is not None:
        files.append(atomic.write_text(out / "speed.md", markdown.render(speed_blocks)))
    files.append(atomic.write_text(out / "report.html", texts["report.html"]))
    seconds["total"] = time.monotonic() - t0
    return Written(rec, files, seconds)


def render(rec: dict, *, base: str | os.PathLike, plot_files: dict[str, str] | None = None,
           claims_link: str = claims_mod.LINK, speed_link: str | None = None,
           images: dict[str, bytes] | None = None, extra_html=()) -> dict[str, str]:
    """Every page of a record, as text: ``{"report.md": …, "libs/<target>.md": …,
    "report.html": …}``. ``base``: the folder the pages will be in (the PyTorch report is linked
    where it exists, seen from there; each measured defect's issue file, written beside the
    pages, always); ``plot_files``: ``{"gtsam":
    "plots/gtsam.png"}``, relative to ``base``; ``images``: the PNGs the HTML page embeds
    (keyed by those paths); ``extra_html``: blocks appended to the HTML page (the speed
    tables)."""
    base = Path(base).resolve()
    plot_files = {k: v for k, v in (plot_files or {}).items() if k != "speed_accuracy"}

    def issue(x):
        # a measured defect's bug report is written beside the pages (``make_report``,
        # ``render_record``): linked whether or not it is there yet, so that a page does not
        # depend on what an earlier run left in the folder
        return x.get("issue_file") or None

    torch = torch_html = None
    if rec["settings"].get("suite") == "default" and (base / "torch" / "report.md").is_file():
        torch = torch_html = "torch/report.md"
        if (base / "torch" / "report.html").is_file():
            torch_html = "torch/report.html"
    md = pages.markdown_pages(rec, claims_link=claims_link, speed_link=speed_link,
                              plots=plot_files, issue=issue, torch=torch)
    out = {rel: markdown.render(blocks) for rel, blocks in md.items()}
    blocks, filters = pages.html_blocks(rec, claims_link=claims_link, speed_link=speed_link,
                                        plots=plot_files, issue=issue, torch=torch_html)
    title = blocks[0].text if blocks else "lieverify report"
    out["report.html"] = html.page(blocks + list(extra_html), images or {}, title=title,
                                   filters=filters)
    return out


def render_record(rec: dict, out: str | os.PathLike, *, claims_link: str = claims_mod.LINK,
                  speed_link: str | None = None) -> list[Path]:
    """Write the Markdown and HTML pages of a saved record into ``out`` (no figures: they need
    the measured points)."""
    out = Path(out)
    texts = render(rec, base=out, claims_link=claims_link, speed_link=speed_link)
    _remove_stale_pages(out / "libs", {k for k in texts if k.startswith("libs/")})
    files = issues.write_all(out, rec)
    return files + [atomic.write_text(out / rel, text) for rel, text in sorted(texts.items())]


def _remove_stale_pages(folder: Path, written: set[str]) -> None:
    """Library pages left in ``folder`` by an earlier run of other targets."""
    if not folder.is_dir():
        return
    for p in folder.glob("*.md"):
        if f"libs/{p.name}" not in written:
            p.unlink()


def _remove_stale_plots(folder: Path, written: set[str]) -> None:
    """PNGs left in ``folder`` by an earlier run that this one did not draw."""
    if not folder.is_dir():
        return
    for p in folder.glob("*.png"):
        if f"plots/{p.name}" not in written:
            p.unlink()
