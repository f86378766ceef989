"""Per-regime error tables for the terminal (rich) and as plain text."""

from __future__ import annotations

import math
import shutil
import sys

from verify.verdict.bounds import Bounds
from verify.verdict.gate import CaseResult


def _f(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if x == 0:
        return "0"
    if x < 1e-2 or x >= 1e4:
        return f"{x:.1e}"
    return f"{x:.3g}"


COLUMNS = ("case", "regime", "n", "normwise", "p99", "RMS", "excess", "ulps", "geodesic",
           "defect", "fail", "non-principal", "worst input")
"""normwise (its max), p99 and RMS: the normwise error; excess: its max, the error beyond what
conditioning forces (the default bounded metric); ulps: componentwise max; all in eps."""
NUMERIC = ("n", "normwise", "p99", "RMS", "excess", "ulps", "geodesic", "defect")


def rows(results: list[CaseResult], bounds: Bounds,
         show_skipped: bool = False) -> list[tuple[list[str], bool]]:
    """(cells, over_bound) per case × regime (the columns are ``COLUMNS``); a row is
    over when the gate's bounded metric passes its bound or a point failed. No value is cut:
    the terminal table folds long cells."""
    out = []
    for r in results:
        if r.skipped and not show_skipped:
            continue
        if r.skipped:
            out.append(([r.name, "–", "0", *[""] * (len(COLUMNS) - 4), f"skipped: {r.skipped}"],
                        False))
            continue
        if r.error:
            cells = [r.name, "*", *[""] * (len(COLUMNS) - 3), r.error.splitlines()[0]]
            cells[COLUMNS.index("fail")] = "case"
            out.append((cells, True))
            continue
        for s in r.summaries:
            nw = s.stats["normwise"]
            over = s.failures > 0
            worst = ""
            for metric, bound in bounds.bound(r.group, r.op, r.dtype, s.regime).items():
                st = s.stats.get(metric)
                if st is not None and not math.isnan(st.max) and st.max > bound:
                    over = True
                    arg = r.evidence.get(s.regime, {}).get(metric, {}).get("input")
                    worst = worst or " ".join(",".join(x) for x in arg or [])
            if over and not worst:
                repro = r.reproducers.get(s.regime, {})
                worst = " ".join(",".join(x) for x in repro.get("input", []))
            out.append(([
                r.name, s.regime, str(s.count), _f(nw.max), _f(nw.p99), _f(nw.rms),
                _f(s.stats["excess"].max) if "excess" in s.stats else "–",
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
    return (f"{len(skipped)} cases skipped (not offered or dtype not supported; not counted as "
            f"checks): " + ", ".join(skipped))


def print_table(results: list[CaseResult], bounds: Bounds, title: str = "",
                show_skipped: bool = False) -> None:
    """In a terminal, a rich table as wide as the terminal; piped (a CI log, a file), the plain
    text table, whose lines are as long as their values need: nothing folded or cut."""
    if not sys.stdout.isatty():
        if title:
            print(title)
        print(render_text(results, bounds))
        if not show_skipped and skipped_line(results):
            print(skipped_line(results))
        return
    try:
        from rich.console import Console
        from rich.table import Table
    except ImportError:  # pragma: no cover - rich is a dependency
        print(render_text(results, bounds))
        print(skipped_line(results))
        return
    t = Table(title=title or None, show_lines=False)
    for c in COLUMNS:
        t.add_column(c, overflow="fold", justify="right" if c in NUMERIC else "left")
    for cells, over in rows(results, bounds, show_skipped):
        t.add_row(*cells, style="bold red" if over else None)
    console = Console(width=shutil.get_terminal_size().columns)
    console.print(t)
    if not show_skipped and skipped_line(results):
        console.print(skipped_line(results), style="dim")
