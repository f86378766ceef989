"""Render report blocks as one self-contained HTML page: inline CSS and script, every figure
embedded as a ``data:`` URI, nothing fetched from anywhere. Marked cells are coloured; the
leaderboard is a colour matrix.

``page``: the report's page with filters by library, group and operation (plain JavaScript
hiding the elements whose ``data-lib``, ``data-group`` or ``data-op`` do not match; set from the
selects or from the address, ``report.html#lib=gtsam&group=SO3&op=SO3.log``; an element with
``data-op`` and no ``data-group`` is of its op's group). A script error is
written into ``#js-errors`` (shown, and read by the browser test)."""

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
td.lb-c4{background:#bfe6bf}
td.lb-c1e3{background:#fff0a0}
td.lb-c1e8{background:#ffc680}
td.lb-worse{background:#ef7f73;font-weight:bold}
td.lb-fail{background:#8b1a1a;color:#fff;font-weight:bold}
td.lb-fail a{color:#fff}
td.lb-none{background:#f4f4f4}
.hidden{display:none!important}
#filters{position:sticky;top:0;background:#fff;padding:.4em 0;border-bottom:1px solid #ddd;
z-index:1}
#filters label{margin-right:1em}
#js-errors{color:#b00;white-space:pre-wrap}
section.lib{border-top:3px solid #888;margin-top:2em}
"""

SCRIPT = r"""
(function () {
  var box = document.getElementById("js-errors");
  function fail(msg) { box.textContent += msg + "\n"; box.hidden = false; }
  window.addEventListener("error", function (e) { fail("error: " + e.message); });
  try {
    var keys = ["lib", "group", "op"];
    function current() {
      var out = {}, text = location.hash.replace(/^#/, "");
      if (text.indexOf("=") < 0) text = location.search.replace(/^\?/, "");
      text.split("&").forEach(function (kv) {
        var p = kv.split("=");
        if (p.length === 2 && keys.indexOf(p[0]) >= 0 && p[1]) out[p[0]] = decodeURIComponent(p[1]);
      });
      return out;
    }
    function matches(value, wanted) {
      return value === undefined || !wanted || value.split(" ").indexOf(wanted) >= 0;
    }
    function groupOf(el) {  // an element with an op ("SO3.log") and no group: the op's group
      if (el.dataset.group !== undefined || el.dataset.op === undefined) return el.dataset.group;
      return el.dataset.op.split(" ").map(function (o) { return o.split(".")[0]; }).join(" ");
    }
    function apply(f) {
      var shown = 0;
      document.querySelectorAll("[data-lib],[data-group],[data-op]").forEach(function (el) {
        var ok = matches(el.dataset.lib, f.lib) && matches(groupOf(el), f.group) &&
                 matches(el.dataset.op, f.op);
        el.classList.toggle("hidden", !ok);
        if (ok) shown++;
      });
      // a table whose every filterable row is hidden goes too (its header alone says nothing)
      document.querySelectorAll("table").forEach(function (t) {
        var rows = t.querySelectorAll("tr[data-lib],tr[data-group],tr[data-op]");
        var left = t.querySelectorAll("tr[data-lib]:not(.hidden),tr[data-group]:not(.hidden)," +
                                      "tr[data-op]:not(.hidden)");
        t.classList.toggle("hidden", rows.length > 0 && left.length === 0);
      });
      keys.forEach(function (k) { document.getElementById("f-" + k).value = f[k] || ""; });
      document.body.setAttribute("data-filtered", keys.filter(function (k) { return f[k]; })
        .map(function (k) { return k + "=" + f[k]; }).join("&"));
      document.body.setAttribute("data-shown", String(shown));
    }
    keys.forEach(function (k) {
      document.getElementById("f-" + k).addEventListener("change", function () {
        var f = current();
        f[k] = this.value;
        location.hash = keys.filter(function (x) { return f[x]; })
          .map(function (x) { return x + "=" + encodeURIComponent(f[x]); }).join("&") || "top";
      });
    });
    window.addEventListener("hashchange", function () {
      if (location.hash.indexOf("=") >= 0 || location.hash === "#top") apply(current());
    });
    apply(current());
    document.body.setAttribute("data-ready", "1");
  } catch (e) { fail("error: " + e.message); }
})();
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
            out.append(f'<a href="{html.escape(href, quote=True)}">{_label(label)}</a>')
        else:
            out.append(f"{_label(label)} ({html.escape(href)})")
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def _label(text: str) -> str:
    """A link's text: ``code`` and **bold** inside it (it holds no "]", so no nested link)."""
    return inline(text)


def _local(href: str) -> bool:
    return "://" not in href and not href.startswith(("//", "mailto:", "data:", "javascript:"))


def _data(pairs) -> str:
    pairs = list(pairs or ())
    given = dict(pairs)
    if "group" in given and "op" in given and set(str(given["group"]).split()) == {
            o.split(".")[0] for o in str(given["op"]).split()}:
        # the script reads the group off the op ("SO3.log"): 0.2 MB less of the page
        pairs = [(k, v) for k, v in pairs if k != "group"]
    return "".join(f' data-{k}="{html.escape(str(v), quote=True)}"' for k, v in pairs)


def _table(t: d.Table) -> str:
    align = t.align or ("l" + "r" * (len(t.header) - 1))
    cols = list(t.col_data) + [()] * (len(t.header) - len(t.col_data))
    rows = ["<tr>" + "".join(f"<th{_data(c)}>{inline(h)}</th>" for h, c in zip(t.header, cols))
            + "</tr>"]
    for k, row in enumerate(t.rows):
        cells = []
        for a, c, cd in zip(align, row, cols):
            cls = " ".join(x for x in ("r" if a == "r" else "", c.mark) if x)
            attr = f' class="{cls}"' if cls else ""
            cells.append(f"<td{attr}{_data(cd)}>{inline(c.text)}</td>")
        rd = _data(t.row_data[k]) if k < len(t.row_data) else ""
        if k < len(t.row_ids) and t.row_ids[k]:
            rd = f' id="{html.escape(t.row_ids[k], quote=True)}"' + rd
        rows.append(f"<tr{rd}>" + "".join(cells) + "</tr>")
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
        elif isinstance(b, d.Section):
            ident = f' id="{html.escape(b.ident, quote=True)}"' if b.ident else ""
            tag = "section" if b.ident else "div"
            cls = ' class="lib"' if b.ident else ""
            out.append(f"<{tag}{ident}{cls}{_data(b.data)}>")
            if b.collapsed:
                out.append(f"<details><summary>{inline(b.collapsed)}</summary>")
            out += _blocks(b.blocks, images)
            if b.collapsed:
                out.append("</details>")
            out.append(f"</{tag}>")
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


def page(blocks, images: dict[str, bytes] | None = None, title: str = "lieverify report",
         filters: dict[str, list[str]] | None = None) -> str:
    """The report as one page with the filters: ``filters`` maps "lib", "group", "op" to the
    values offered (every element carrying a matching ``data-*`` attribute is filtered)."""
    body = "\n".join(_blocks(blocks, images or {}))
    f = filters or {}
    selects = []
    for key, label in (("lib", "library"), ("group", "group"), ("op", "operation")):
        opts = "".join(f'<option value="{html.escape(v, quote=True)}">{html.escape(v)}</option>'
                       for v in f.get(key, []))
        selects.append(f'<label>{label} <select id="f-{key}"><option value="">all</option>'
                       f"{opts}</select></label>")
    bar = (f'<div id="filters">{"".join(selects)}<a href="#top">clear</a></div>\n'
           '<div id="js-errors" hidden></div>')
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n"
            f'<body id="top">\n{bar}\n{body}\n<script>{SCRIPT}</script>\n</body>\n</html>\n')
