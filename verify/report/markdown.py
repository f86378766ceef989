"""Render report blocks (``verify.report.document``) as GitHub-flavoured Markdown.

Marked table cells are bold and carry a sign: ``‼`` past the threshold, ``κ`` past it only
where conditioning forces it, ``✗`` failures (NaN, inf, crash) or non-principal outputs.
"""

from __future__ import annotations

from verify.report import document as d

MARKS = {"bad": "‼", "forced": "κ", "fail": "✗"}
# leaderboard classes (``verify.report.leaderboard``): a coloured sign before the text
PREFIX = {"lb-c4": "🟩", "lb-c1e3": "🟨", "lb-c1e8": "🟧", "lb-worse": "🟥", "lb-fail": "✗",
          "lb-none": "·"}


def _cell(c: d.Cell) -> str:
    text = c.text.replace("|", "\\|").replace("\n", " ")
    if c.mark in PREFIX:
        return f"{PREFIX[c.mark]} {text}".rstrip()
    sign = MARKS.get(c.mark)
    if sign and text:
        return f"**{text}** {sign}"
    return text


def _table(t: d.Table) -> list[str]:
    align = t.align or ("l" + "r" * (len(t.header) - 1))
    rule = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(h.replace("|", "\\|") for h in t.header) + " |",
             "|" + "|".join(rule) + "|"]
    for row in t.rows:
        lines.append("| " + " | ".join(_cell(c) for c in row) + " |")
    return lines


def render(blocks) -> str:
    lines: list[str] = []
    for b in blocks:
        if isinstance(b, d.Heading):
            if b.anchor and b.anchor != d.anchor(b.text):
                lines += [f'<a id="{b.anchor}"></a>', ""]
            lines += ["#" * b.level + " " + b.text, ""]
        elif isinstance(b, d.Para):
            lines += [b.text, ""]
        elif isinstance(b, d.Items):
            lines += [f"- {i}" for i in b.items] + [""]
        elif isinstance(b, d.Table):
            lines += _table(b) + [""]
        elif isinstance(b, d.Code):
            fence = "````" if "```" in b.text else "```"
            lines += [fence + b.lang, b.text.rstrip("\n"), fence, ""]
        elif isinstance(b, d.Image):
            lines += [f"![{b.alt}]({b.path})", ""]
        elif isinstance(b, d.Section):
            lines += render(b.blocks).splitlines() + [""]
        elif isinstance(b, d.Details):
            lines += ["<details>", f"<summary>{b.summary}</summary>", ""]
            lines += render(b.blocks).splitlines()
            lines += ["", "</details>", ""]
        else:  # pragma: no cover - every block type is handled above
            raise TypeError(f"unknown block {type(b).__name__}")
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
