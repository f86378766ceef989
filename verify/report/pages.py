"""The pages of a report, as blocks (``verify.report.document``), built from the record.

``main_blocks``: the page people read first (``report.md``): the targets, the leaderboard, the
defects ranked by severity (one short entry each), the summary, the seed note's claims and the
links to the per-library pages. ``library_blocks``: one target's page (``libs/<target>.md``):
its defects in full, its figure, its findings with their reproducers, its regime tables, the
cases it does not offer. Every number of the record's cells and findings is on some page.

Links differ between the Markdown pages (one file per library) and the one HTML page (one
section per library): ``Links`` says where each thing is, seen from the page being built.
"""

from __future__ import annotations

import math
import re
from collections import Counter, defaultdict
from collections.abc import Callable
from dataclasses import dataclass

from reference import ops as catalogue
from verify.report import content, leaderboard
from verify.report import document as d
from verify.report import ranked as defects_mod
from verify.report.content import _short, num
from verify.report.findings import CLASSES, THRESHOLD_EPS


def slug(name: str) -> str:
    """A target's file name (its page, its figure): a spec naming a file
    (``path/to/file.py:target``) is named by the file's name and the target."""
    base = name.rsplit("/", 1)[-1]
    return re.sub(r"[^A-Za-z0-9._-]", "-", base) or "target"


@dataclass
class Links:
    """Where things are, seen from the page being built."""
    lib: Callable[[str], str]  # target → its page (or section)
    finding: Callable[[str, int], str]  # (target, index in record["findings"]) → href
    defect: Callable[[dict], str]  # a defect → its entry
    main: str = ""  # the main page, "" from the main page itself
    issue: Callable[[dict], str | None] = lambda x: None  # a defect → its issue file, if any
    torch: str | None = None  # the PyTorch report, where there is one


def markdown_links(issue=lambda x: None, torch=None, from_lib: bool = False) -> Links:
    up = "../" if from_lib else ""
    here = "" if from_lib else "libs/"

    def lib(t):
        return f"{here}{slug(t)}.md" if not from_lib else f"{slug(t)}.md"

    def defect(x):
        if _on_main(x):
            return f"{up}report.md#{defects_mod.anchor(x['id'])}" if from_lib else \
                f"#{defects_mod.anchor(x['id'])}"
        return f"{lib(x['target'])}#{defects_mod.anchor(x['id'])}"

    return Links(lib=lib, finding=lambda t, i: f"{lib(t)}#f{i + 1}", defect=defect,
                 main=f"{up}report.md" if from_lib else "",
                 issue=(lambda x: _up(issue(x), up)), torch=_up(torch, up))


def html_links(issue=lambda x: None, torch=None) -> Links:
    def defect(x):
        return f"#{defects_mod.anchor(x['id'])}" if _on_main(x) else \
            f"#lib-{slug(x['target'])}-{defects_mod.anchor(x['id'])}"

    return Links(lib=lambda t: f"#lib-{slug(t)}", finding=lambda t, i: f"#f{i + 1}",
                 defect=defect, main="#top", issue=issue, torch=torch)


def _up(href, up):
    return None if href is None else (href if "://" in href else up + href)


def _on_main(x: dict) -> bool:
    """Library defects are ranked on the main page; the specimens' only on their own pages."""
    return x.get("_role", "library") == "library"


def annotate(record: dict) -> list[dict]:
    """The ranked defects, each told its target's role (``_role``)."""
    roles = {t["name"]: t.get("role", "library") for t in record["targets"]}
    out = []
    for x in defects_mod.of(record):
        x = dict(x)
        x["_role"] = roles.get(x["target"], "library")
        out.append(x)
    return out


# --- the main page -------------------------------------------------------------------------------

def targets_table(record: dict, links: Links) -> list:
    blocks = content.targets_section(record)
    table = blocks[1]
    rows = []
    for t, row in zip(record["targets"], table.rows):
        name = (f"[`{t['name']}`]({links.lib(t['name'])})" if t["status"] == "measured"
                else f"`{t['name']}`")
        rows.append((d.Cell(name), *row[1:]))
    return [blocks[0], d.Table(table.header, tuple(rows), align=table.align,
                               row_data=tuple((("lib", t["name"]),) for t in record["targets"]))]


def _fmt_excess(c: leaderboard.Cell) -> str:
    if c.klass == "none":
        return ""
    x = c.excess
    if x is None:
        return "fail" if c.klass == "fail" else "0"
    if x == 0:
        return "0"
    if not math.isfinite(x):  # an error that overflowed
        return num(x)
    if x < 0.1 or x >= 1e4:
        pass
    elif x < 10:
        return f"{x:.1f}"
    else:
        return f"{x:.0f}"
    if x < 0.1:
        return num(x)
    m, e = f"{x:.1e}".split("e")
    return f"{m}e{int(e)}"


def leaderboard_tables(record: dict, ds: list[dict], links: Links,
                       only: str | None = None) -> list:
    """One table per group (a row per target offering some of its operations, a column per
    operation); ``only``: that target's rows alone."""
    rows_, cols, cells = leaderboard.matrix(record)
    if only is not None:
        rows_ = [t for t in rows_ if t == only]
    cell_defects = defects_mod.by_cell(ds)
    roles = {t["name"]: t.get("role") for t in record["targets"]}
    out = []
    for group in catalogue.GROUPS:
        gcols = [(g, o) for g, o in cols if g == group]
        trows = [t for t in rows_ if any((t, g, o) in cells and cells[(t, g, o)].klass != "none"
                                         for g, o in gcols)]
        if not gcols or not trows:
            continue
        rows = []
        for t in trows:
            label = f"[`{t}`]({links.lib(t)})" + ("" if roles.get(t) == "library"
                                                   else f" ({roles.get(t)})")
            row = [d.Cell(label)]
            for g, o in gcols:
                c = cells.get((t, g, o), leaderboard.Cell())
                text = _fmt_excess(c)
                xs = cell_defects.get((t, g, o), [])
                if xs and text:
                    text = f"[{text}]({links.defect(xs[0])})" + "".join(
                        f" [+]({links.defect(x)})" for x in xs[1:3])
                row.append(d.Cell(text, f"lb-{c.klass}"))
            rows.append(tuple(row))
        table = d.Table((group, *(o for _, o in gcols)), tuple(rows),
                        align="l" + "r" * len(gcols),
                        row_data=tuple((("lib", t),) for t in trows),
                        col_data=((),) + tuple((("group", g), ("op", f"{g}.{o}"))
                                               for g, o in gcols))
        out.append(d.Section((table,), (("group", group),)))
    return out


def leaderboard_section(record: dict, ds: list[dict], links: Links) -> list:
    legend = d.Table(("classes", *("" for _ in leaderboard.CLASSES)),
                     ((d.Cell("worst excess"),
                       *(d.Cell(lab, f"lb-{k}") for k, lab, _ in leaderboard.CLASSES)),),
                     align="l" * (1 + len(leaderboard.CLASSES)))
    return [d.Heading(2, "Leaderboard"),
            d.Para("The worst **excess** error of each target and operation: normwise error "
                   "divided by max(κ, 1) (what the input's conditioning forces taken out), in "
                   "eps, over every regime and both dtypes (the worse); one table per group. "
                   "A number links to the defect that explains it (+: further defects of the "
                   "cell)."),
            legend, *leaderboard_tables(record, ds, links)]


def summary_section(record: dict, links: Links) -> list:
    cells = defaultdict(int)
    forced = defaultdict(int)
    for e in record["accuracy"]:
        for r in e.get("regimes", []) or ():
            if r["past_threshold"]:
                cells[e["target"]] += 1
                forced[e["target"]] += bool(r["forced_by_conditioning"])
    worst = leaderboard.worst_excess(record)
    raw: dict[str, float] = {}
    for e in record["accuracy"]:
        for r in e.get("regimes", []) or ():
            mx = r["normwise"].get("max")
            if isinstance(mx, float) and not math.isnan(mx):
                raw[e["target"]] = max(raw.get(e["target"], 0.0), mx)
    by_class = defaultdict(Counter)
    for f in record["findings"]:
        by_class[f["target"]][f["class"]] += 1
    n_def = Counter(x["target"] for x in annotate(record))
    rows = []
    for t in record["targets"]:
        if t["status"] != "measured":
            continue
        n = t["name"]
        fc = by_class.get(n, Counter())
        fin = ", ".join(f"{fc[c]} {c}" for c in CLASSES if fc[c]) or (
            "– (floor)" if t["role"] == "floor" else "none")
        marked = str(cells.get(n, 0)) + (f" ({forced[n]} κ)" if forced.get(n) else "")
        rows.append((d.Cell(f"[`{n}`]({links.lib(n)})"),
                     d.Cell(marked, "bad" if cells.get(n) else ""),
                     d.Cell(str(n_def.get(n, 0))), d.Cell(fin),
                     d.Cell(num(worst.get(n)), "bad" if worst.get(n, 0) > THRESHOLD_EPS
                            else ""),
                     d.Cell(num(raw.get(n)))))
    return [d.Heading(2, "Summary"),
            d.Para("Worst excess: normwise error / max(κ, 1) in eps, the largest over every "
                   "cell; the raw normwise error beside it includes what conditioning forces "
                   "(an error of 1e15 eps at a point with κ = 1e15 is the best a float "
                   "answer can do)."),
            d.Table(("target", "cells marked (of them forced by κ)", "defects", "findings",
                     "worst excess (eps)", "worst normwise error (eps)"),
                    tuple(rows), align="lrrlrr",
                    row_data=tuple((("lib", t["name"]),) for t in record["targets"]
                                   if t["status"] == "measured"))]


def _onset(x: dict) -> str:
    o = x.get("onset") or {}
    if o.get("text"):
        return o["text"]
    th, side, hi = o.get("theta"), o.get("side"), o.get("theta_high")
    if th is None:
        return ""
    if side == "between" and hi is not None:
        return f"{num(th)} < θ < {num(hi)}"
    return f"θ {'<' if side == 'below' else '>'} {num(th)}" if side else f"θ ≈ {num(th)}"


def _severity(x: dict) -> str:
    s = x.get("severity") or {}
    bits = [f"rank {s.get('rank')}"]
    if s.get("failing") or (s and s.get("excess_max") is None):
        bits.append("NaN/inf/crash/branch")
    if s.get("excess_max") is not None:
        bits.append(f"worst excess {num(s['excess_max'])} eps")
    if s.get("coverage") is not None:
        bits.append(f"{100 * s['coverage']:.0f}% of the regime's points")
    return ", ".join(bits)


def defect_entry(x: dict, links: Links, *, full: bool = False, record: dict | None = None,
                 ident: str = "") -> list:
    """A defect: heading (its id), title, diagnosis, onset, fix, severity, links; ``full``
    adds the evidence, the scaling, the reproducer and the snippet."""
    head = d.Heading(4 if not full else 3, x["id"], anchor=ident or defects_mod.anchor(x["id"]))
    lines = [f"**{x['title']}**: `{x['target']}`, {_severity(x)}."]
    items = []
    # the overview (not ``full``) leaves out the cases and regimes: its title names the ops,
    # the dtypes and the regimes
    if x.get("diagnosis"):
        items.append(f"diagnosis: **{x['diagnosis']}**")
    on = _onset(x)
    if on:
        items.append(f"onset: {on}")
    fix = x.get("fix") or {}
    if fix.get("text"):
        items.append(f"fix: {fix['text']}" + (
            f" (the exemplary implementation: {num(fix['exemplary_error_eps'])} eps)"
            if fix.get("exemplary_error_eps") is not None else ""))
    cases = x.get("cases") or []
    if full:
        items.append("cases: " + ", ".join(f"`{c}`" for c in cases[:8])
                     + (f" and {len(cases) - 8} more" if len(cases) > 8 else "")
                     + (f"; regimes {', '.join(x.get('regimes') or [])}" if x.get("regimes")
                        else ""))
    where = []
    iss = links.issue(x)
    if iss:
        where.append(f"[issue]({iss})")
    if not full:
        where.append(f"[library page]({links.lib(x['target'])}#{defects_mod.anchor(x['id'])})"
                     if not links.lib(x["target"]).startswith("#")
                     else f"[library section]({links.lib(x['target'])})")
    fi = x.get("findings") or []
    if fi:
        where.append("findings " + ", ".join(f"[F{i + 1}]({links.finding(x['target'], i)})"
                                             for i in fi[:6]) + (" …" if len(fi) > 6 else ""))
    items.append(" · ".join(where))
    if full:
        if x.get("evidence"):
            items.append(f"evidence: {x['evidence']}")
        sc = x.get("scaling") or {}
        if sc.get("kind"):
            items.append(f"scaling: {sc['kind']}" + (f", slope {num(sc['slope'])}"
                                                     if sc.get("slope") is not None else ""))
    blocks = [head, d.Para(lines[0]), d.Items(tuple(items))]
    if full:
        r = x.get("reproducer")
        if r and r.get("input") is not None:
            blocks.append(d.Code("input     " + content._inputs(r["input"])
                                 + ("\nreference " + content._hexlist(r["expected"])
                                    if r.get("expected") else "")
                                 + ("\ngot       " + content._hexlist(r.get("got"))
                                    if "got" in r else "")))
        if isinstance(x.get("snippet"), str) and x["snippet"]:
            blocks.append(d.Code(x["snippet"]))
    g = sorted(defects_mod.parts(x))
    data = (("lib", x["target"]), ("group", " ".join(sorted({a for a, _ in g}))),
            ("op", " ".join(f"{a}.{b}" for a, b in g)))
    return [d.Section(tuple(blocks), data, collapsed="" if full else
                      f"{x['id']}: {x['title']} ({_severity(x)})")]


def defects_section(record: dict, ds: list[dict], links: Links) -> list:
    lib = [x for x in ds if _on_main(x)]
    ctx = [x for x in ds if not _on_main(x)]
    derived = any(x.get("derived") for x in ds)
    out = [d.Heading(2, "Defects"),
           d.Para("Each defect is one cause, ranked by severity (the worst excess over "
                  "conditioning and how much of the regime it covers; NaN, inf, crashes and "
                  "non-principal outputs first), with where it starts and how to fix it; its "
                  "findings, reproducers and snippets are on the library's page."
                  + (" This record has no diagnosed defects: each (target, operation) with "
                     "findings is one entry." if derived else ""))]
    if not lib:
        out.append(d.Para("No library target has a defect."))
    for x in lib:
        out += defect_entry(x, links)
    if ctx:
        out.append(d.Heading(3, "Context targets"))
        out.append(d.Para("The built-in specimens (the note's formulas implemented literally, "
                          "`note-group`; the careful control, `careful`; the known-bad "
                          "variants) are not libraries; their defects, for comparison:"))
        rows = tuple((d.Cell(f"[{x['id']}]({links.defect(x)})"), d.Cell(f"`{x['target']}`"),
                      d.Cell(x["title"]), d.Cell(x.get("diagnosis") or "–"),
                      d.Cell(_onset(x) or "–"), d.Cell(_severity(x)))
                     for x in ctx)
        out.append(d.Table(("defect", "target", "title", "diagnosis", "onset", "severity"),
                           rows, align="llllll",
                           row_data=tuple((("lib", x["target"]),) for x in ctx)))
    return out


def libraries_section(record: dict, links: Links) -> list:
    items = [f"[`{t['name']}`]({links.lib(t['name'])}) ({t['role']})"
             for t in record["targets"] if t["status"] == "measured"]
    out = [d.Heading(2, "Per-library pages"),
           d.Para("Each target's regime tables (max / p99 / RMS of the normwise error per θ "
                  "regime), its findings with the worst input, the reference, the output and "
                  "a snippet, its defects in full and its error against θ:"),
           d.Items(tuple(items))]
    if links.torch:
        out.append(d.Para(f"The PyTorch libraries have their own report, in the same layout: "
                          f"[{links.torch.rsplit('/', 2)[-2]}/{links.torch.rsplit('/', 1)[-1]}]"
                          f"({links.torch})."))
    return out


def main_blocks(record: dict, links: Links, claims_link: str,
                speed_link: str | None = "speed.md") -> list:
    ds = annotate(record)
    return [*content.intro(record, speed_link), *targets_table(record, links),
            *leaderboard_section(record, ds, links), *defects_section(record, ds, links),
            *summary_section(record, links), *content.claims_section(record, claims_link),
            *libraries_section(record, links)]


# --- one library's page -------------------------------------------------------------------------

def library_blocks(record: dict, target: str, links: Links, plot: str | None = None,
                   prefix: str = "", level: int = 1, compact: bool = False) -> list:
    """``prefix``: prepended to the page's own anchors (the HTML page holds every library);
    ``level``: the heading level of the page's title; ``compact``: each finding as its row of
    the findings table only, its reproducer and snippet on the library's Markdown page (the
    one HTML page; each defect there keeps its worst input and snippet)."""
    t = next(t for t in record["targets"] if t["name"] == target)
    ds = [x for x in annotate(record) if x["target"] == target]
    h = lambda k: level + k - 1  # noqa: E731
    out = [d.Heading(h(1), f"`{target}`", anchor=f"{prefix}top" if prefix else "")]
    back = f"[the report]({links.main})" if links.main else "the report"
    out.append(d.Para(f"{t['kind']} ({t['role']}), version {t.get('version', '–')}; "
                      f"{content._env(t)}. Part of {back}; errors in eps of the case's dtype "
                      f"against the certified reference."))
    out += leaderboard_tables(record, ds, links, only=target)
    out.append(d.Heading(h(2), "Defects", anchor=f"{prefix}defects" if prefix else ""))
    if not ds:
        out.append(d.Para("None."))
    for x in ds:
        out += defect_entry(x, links, full=True, record=record,
                            ident=f"{prefix}{defects_mod.anchor(x['id'])}" if prefix else "")
    if plot:
        out.append(d.Heading(h(2), "Error against θ", anchor=f"{prefix}plot" if prefix else ""))
        out.append(d.Para("Normwise error in eps against θ, one panel per operation: the "
                          "library's points and their moving maximum (float64 blue, float32 "
                          "orange), the exemplary implementation's moving maximum in black "
                          "(the floor), θ < 1e-16 and θ = 0 on the left edge; × NaN/inf and "
                          "▲ non-principal along the top; red dotted lines: defect onsets."))
        out.append(d.Image(plot, f"{target}: error against θ"))
    out += _findings(record, target, links, h(2), prefix, compact)
    out += _tables(record, target, h(2), prefix)
    out += _skipped(record, target, h(2), prefix)
    return out


def _own_defect(links: Links, target: str, ident: str) -> str:
    """A defect's entry on its target's own page."""
    return links.defect({"id": ident, "target": target, "_role": "own"})


def _findings(record, target, links, level, prefix, compact: bool = False) -> list:
    fs = [(i, f) for i, f in enumerate(record["findings"]) if f["target"] == target]
    out = [d.Heading(level, "Findings", anchor=f"{prefix}findings" if prefix else "")]
    if not fs:
        return out + [d.Para("No finding.")]
    out.append(d.Para(f"Every cell where some output is wrong by more than {THRESHOLD_EPS:g} "
                      f"eps beyond what the input's conditioning forces, is NaN or inf, is a "
                      f"valid but non-principal Log, or where the target crashed, hung or "
                      f"raised; each with its worst input as hex floats (`float.fromhex`), the "
                      f"certified reference, the output"
                      + ("; here each finding is its row, with its defect, whose worst input "
                         "and snippet are above; every finding's own are on "
                         f"[libs/{slug(target)}.md](libs/{slug(target)}.md)." if compact else
                         ", and a snippet in the library's language that prints the same "
                         "output.")))
    page = f"libs/{slug(target)}.md"
    rows = tuple((d.Cell(f"[F{i + 1}]({page}#f{i + 1})" if compact else f"[F{i + 1}](#f{i + 1})"),
                  d.Cell(f"{f['group']}.{f['op']}"),
                  d.Cell(f["dtype"]), d.Cell(f["regime"]), d.Cell(f["class"], "fail"),
                  d.Cell(f"{f['points']}/{f['of']}" if f.get("points") is not None else "–"),
                  d.Cell(num(f.get("max_eps")) if f.get("max_eps") is not None else "–"),
                  d.Cell(num(f.get("excess_max")) if f.get("excess_max") is not None else "–"),
                  d.Cell(f"[{f['defect']}]({_own_defect(links, target, f['defect'])})"
                         if f.get("defect") else ""))
                 for i, f in fs)
    out.append(d.Table(("#", "op", "dtype", "regime", "class", "points", "max (eps)",
                        "excess (eps)", "defect"), rows, align="lllllrrrl",
                       row_data=tuple((("lib", target), ("group", f["group"]),
                                       ("op", f"{f['group']}.{f['op']}")) for _, f in fs)
                       if compact else (),
                       row_ids=tuple(f"f{i + 1}" for i, _ in fs) if compact else ()))
    if compact:
        return out
    for i, f in fs:
        blocks = content._finding_blocks(i + 1, f)
        blocks[0] = d.Heading(level + 1, blocks[0].text, anchor=f"f{i + 1}")
        out.append(d.Section(tuple(blocks), (("lib", target), ("group", f["group"]),
                                             ("op", f"{f['group']}.{f['op']}")),
                             collapsed=blocks[0].text))
    return out


def _tables(record, target, level, prefix) -> list:
    out = [d.Heading(level, "Accuracy tables", anchor=f"{prefix}tables" if prefix else ""),
           d.Para("Per group and dtype: one row per operation, one column per θ regime (for the "
                  "Euler angles, a table of their own: one column per regime of β's distance "
                  "to the lock); each "
                  "cell is max / p99 / RMS of the normwise error in eps (‼ past "
                  f"{THRESHOLD_EPS:g} eps, κ past it only where conditioning forces it, ✗ "
                  "NaN/inf, crash or non-principal).")]
    op_index = {k: i for i, k in enumerate(catalogue.OPS)}
    entries = defaultdict(list)
    for e in record["accuracy"]:
        if e["target"] == target and e["status"] != "skipped":
            entries[(e["group"], e["dtype"])].append(e)
    tables = []
    for group in catalogue.GROUPS:
        for dt in ("float64", "float32"):
            es = sorted(entries.get((group, dt), []),
                        key=lambda e: op_index.get((e["group"], e["op"]), 999))
            # the Euler ops' columns are β's distance to the lock: a table of their own
            euler = [e for e in es if "euler" in e["op"]]
            tables.append((group, f"{group} {dt}", content.REGIMES,
                           [e for e in es if "euler" not in e["op"]]))
            tables.append((group, f"{group} {dt}, Euler angles", content.EULER_REGIMES, euler))
    for group, title, order, es in tables:
        if not es:
            continue
        present = {r["regime"] for e in es for r in e.get("regimes", []) or ()}
        cols = [r for r in order if r in present]
        rows, marked = [], []
        for e in es:
            cells = [d.Cell(e["op"])]
            if e["status"] == "failed":
                cells.append(d.Cell(f"failed: {_short(e['reason'], 120)}", "fail"))
                cells += [d.Cell("")] * (len(cols) - 1)
            else:
                by = {r["regime"]: r for r in e["regimes"]}
                for c in cols:
                    r = by.get(c)
                    if r is None:
                        cells.append(d.Cell(""))
                        continue
                    mark = content.cell_mark(r)
                    cells.append(d.Cell(content.cell_text(r), mark))
                    if mark in ("bad", "fail") and r.get("worst"):
                        marked.append((e, r))
            rows.append(tuple(cells))
        blocks = [d.Heading(level + 1, title,
                            anchor=f"{prefix}{d.anchor(title)}" if prefix else ""),
                  d.Table(("op", *cols), tuple(rows), align="l" + "r" * len(cols),
                          row_data=tuple((("group", group), ("op", f"{group}.{e['op']}"))
                                         for e in es))]
        if marked:
            items = tuple(f"{e['op']} {r['regime']}: {num(r['worst'].get('error_eps'))} "
                          f"eps at {content._inputs(r['worst']['input'])}"
                          for e, r in marked)
            blocks.append(d.Details(f"worst inputs of the {len(marked)} marked cells",
                                    (d.Items(items),)))
        out.append(d.Section(tuple(blocks), (("group", group),)))
    return out


def _skipped(record, target, level, prefix) -> list:
    es = [e for e in record["accuracy"] if e["target"] == target and e["status"] == "skipped"]
    if not es:
        return []
    reasons = Counter(e["reason"] for e in es)
    ops_ = sorted({f"{e['group']}.{e['op']}" for e in es},
                  key=lambda k: list(catalogue.OPS).index(tuple(k.split("."))))
    return [d.Heading(level, "Not offered", anchor=f"{prefix}not-offered" if prefix else ""),
            d.Para(f"{len(es)} cases (" + "; ".join(f"{k}: {v}" for k, v in reasons.items())
                   + "): " + ", ".join(ops_) + ".")]


# --- every page, from a record -------------------------------------------------------------------

def measured(record: dict) -> list[str]:
    return [t["name"] for t in record["targets"] if t["status"] == "measured"]


def markdown_pages(record: dict, *, claims_link: str, speed_link: str | None = "speed.md",
                   plots: dict[str, str] | None = None, issue=lambda x: None,
                   torch: str | None = None) -> dict[str, list]:
    """``{"report.md": blocks, "libs/<target>.md": blocks, …}``; ``plots``: target → its
    figure, relative to the report's folder; ``issue``: a defect → its issue file, relative to
    the report's folder, or None."""
    plots = plots or {}
    out = {"report.md": main_blocks(record, markdown_links(issue, torch), claims_link,
                                    speed_link)}
    lib_links = markdown_links(issue, torch, from_lib=True)
    for t in measured(record):
        out[f"libs/{slug(t)}.md"] = library_blocks(record, t, lib_links,
                                             plot=f"../{plots[t]}" if t in plots else None)
    return out


def html_blocks(record: dict, *, claims_link: str, speed_link: str | None = "speed.md",
                plots: dict[str, str] | None = None, issue=lambda x: None,
                torch: str | None = None) -> tuple[list, dict[str, list[str]]]:
    """The one HTML page's blocks (the main page, then one section per target) and the values
    its filters offer."""
    plots = plots or {}
    links = html_links(issue, torch)
    blocks = main_blocks(record, links, claims_link, speed_link)
    for t in measured(record):
        blocks.append(d.Section(tuple(library_blocks(record, t, links, plot=plots.get(t),
                                                     prefix=f"lib-{slug(t)}-", level=2,
                                                     compact=True)),
                                (("lib", t),), ident=f"lib-{slug(t)}"))
    _, cols, _ = leaderboard.matrix(record)
    filters = {"lib": measured(record),
               "group": [g for g in catalogue.GROUPS if any(c[0] == g for c in cols)],
               "op": [f"{g}.{o}" for g, o in cols]}
    return blocks, filters
