"""Render report blocks as one self-contained HTML page: inline CSS, every figure embedded as a
``data:`` URI, no script and nothing fetched from anywhere. Marked cells are coloured."""

from __future__ import annotations

import base64
import html
import re

from verify.report import document as d

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:1.5em auto;
max-width:1400px;padding:0 1em;color:#222;line-height:1.4}
h1,h2,h3,h4{margin-top:1.4em}
table{border-collapse:collapse;margin:.6em 0;font-size:.82em}
th,td{border:1px solid #ccc;padding:2px 6px;vertical-align:top}
th{background:#f2f2f2}
td.r{text-align:right;white-space:nowrap}
td.ok{background:#eef8ee}
td.warn{background:#fff6d5}
td.bad{background:#f8c9c4;font-weight:bold}
td.forced{background:#e6e0f6}
td.fail{background:#e36a5f;color:#fff;font-weight:bold}
code,pre{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.85em}
pre{background:#f6f6f6;padding:.6em;overflow-x:auto}
img{max-width:100%}
details{margin:.4em 0}
summary{cursor:pointer}
"""

_INLINE = re.compile(r"`([^`]+)`|\*\*([^*]+)\*\*|\[([^\]]+)\]\(([^)\s]+)\)")


def inline(text: str) -> str:
    """Escape ``text`` and turn ``code``, **bold** and [text](link) into HTML; a link that is
    not local (an anchor or a relative path) is written as text."""
    out, pos = [], 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        code, bold, label, href = m.groups()
        if code is not None:
            out.append(f"<code>{html.escape(code)}</code>")
        elif bold is not None:
            out.append(f"<strong>{html.escape(bold)}</strong>")
        elif _local(href):
            out.append(f'<a href="{html.escape(href, quote=True)}">{html.escape(label)}</a>')
        else:
            out.append(f"{html.escape(label)} ({html.escape(href)})")
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def _local(href: str) -> bool:
    return "://" not in href and not href.startswith(("//", "mailto:", "data:", "javascript:"))


def _table(t: d.Table) -> str:
    align = t.align or ("l" + "r" * (len(t.header) - 1))
    rows = ["<tr>" + "".join(f"<th>{inline(h)}</th>" for h in t.header) + "</tr>"]
    for row in t.rows:
        cells = []
        for a, c in zip(align, row):
            cls = " ".join(x for x in ("r" if a == "r" else "", c.mark) if x)
            attr = f' class="{cls}"' if cls else ""
            cells.append(f"<td{attr}>{inline(c.text)}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return "<table>\n" + "\n".join(rows) + "\n</table>"


def _blocks(blocks, images: dict[str, bytes]) -> list[str]:
    out = []
    for b in blocks:
        if isinstance(b, d.Heading):
            ident = b.anchor or d.anchor(b.text)
            out.append(f'<h{b.level} id="{html.escape(ident, quote=True)}">{inline(b.text)}'
                       f"</h{b.level}>")
        elif isinstance(b, d.Para):
            out.append(f"<p>{inline(b.text)}</p>")
        elif isinstance(b, d.Items):
            out.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, d.Table):
            out.append(_table(b))
        elif isinstance(b, d.Code):
            out.append(f"<pre><code>{html.escape(b.text)}</code></pre>")
        elif isinstance(b, d.Image):
            data = images.get(b.path)
            if data is None:
                out.append(f"<p><em>figure {html.escape(b.path)} not drawn</em></p>")
            else:
                uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
                out.append(f'<p><img alt="{html.escape(b.alt, quote=True)}" src="{uri}"></p>')
        elif isinstance(b, d.Details):
            out.append(f"<details><summary>{inline(b.summary)}</summary>")
            out += _blocks(b.blocks, images)
            out.append("</details>")
        else:  # pragma: no cover
            raise TypeError(f"unknown block {type(b).__name__}")
    return out


def render(blocks, images: dict[str, bytes] | None = None, title: str = "lieverify report"
           ) -> str:
    body = "\n".join(_blocks(blocks, images or {}))
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            f"{body}\n</body>\n</html>\n")
