"""Per-regime error tables for the terminal (rich) and as plain text."""

from __future__ import annotations

import math

from verify.bounds import Bounds
from verify.gate import CaseResult


def _f(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if x == 0:
        return "0"
    if x < 1e-2 or x >= 1e4:
        return f"{x:.1e}"
    return f"{x:.3g}"


COLUMNS = ("case", "regime", "n", "max", "p99", "RMS", "ulps", "geodesic", "defect", "fail",
           "non-principal", "worst input")


def rows(results: list[CaseResult], bounds: Bounds,
         show_skipped: bool = False) -> list[tuple[list[str], bool]]:
    """(cells, over_bound) per case × regime; the error columns are normwise in eps."""
    out = []
    for r in results:
        if r.skipped and not show_skipped:
            continue
        if r.skipped:
            out.append(([r.name, "–", "0", "", "", "", "", "", "", "", "", f"skipped: {r.skipped}"],
                        False))
            continue
        if r.error:
            out.append(([r.name, "*", "", "", "", "", "", "", "", "case", "", r.error[:80]], True))
            continue
        for s in r.summaries:
            nw = s.stats["normwise"]
            bound = bounds.bound(r.group, r.op, r.dtype, s.regime).get("normwise", math.inf)
            over = (not math.isnan(nw.max) and nw.max > bound) or s.failures > 0
            repro = r.reproducers.get(s.regime, {})
            worst = " ".join(",".join(x) for x in repro.get("input", []))
            if len(worst) > 64:
                worst = worst[:63] + "…"
            out.append(([
                r.name, s.regime, str(s.count), _f(nw.max), _f(nw.p99), _f(nw.rms),
                _f(s.stats["componentwise"].max), _f(s.stats["geodesic"].max),
                _f(s.stats["defect"].max), str(s.failures) if s.failures else "",
                str(s.non_principal) if s.non_principal else "",
                worst if over else "",
            ], over))
    return out


def render_text(results: list[CaseResult], bounds: Bounds) -> str:
    table = rows(results, bounds)
    widths = [max(len(c), *(len(row[i]) for row, _ in table)) if table else len(c)
              for i, c in enumerate(COLUMNS[:-1])]
    lines = ["  ".join(c.ljust(w) for c, w in zip(COLUMNS, widths)) + "  " + COLUMNS[-1]]
    for cells, over in table:
        mark = " !" if over else ""
        lines.append("  ".join(c.ljust(w) for c, w in zip(cells, widths)) + "  "
                     + cells[-1] + mark)
    return "\n".join(lines)


def skipped_line(results: list[CaseResult]) -> str:
    skipped = [r.name for r in results if r.skipped]
    if not skipped:
        return ""
    return f"{len(skipped)} cases skipped (not offered or dtype not supported): " + ", ".join(
        skipped)


def print_table(results: list[CaseResult], bounds: Bounds, title: str = "",
                show_skipped: bool = False) -> None:
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:  # pragma: no cover - rich is a dependency
        print(render_text(results, bounds))
        print(skipped_line(results))
        return
    t = Table(title=title or None, show_lines=False)
    for c in COLUMNS:
        t.add_column(c, overflow="fold", justify="right" if c in ("n", "max", "p99", "RMS",
                                                                  "ulps", "geodesic",
                                                                  "defect") else "left")
    for cells, over in rows(results, bounds, show_skipped):
        t.add_row(*cells, style="bold red" if over else None)
    console = Console(width=200)
    console.print(t)
    if not show_skipped and skipped_line(results):
        console.print(skipped_line(results), style="dim")
