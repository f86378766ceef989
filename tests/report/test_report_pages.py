"""The pages: Markdown without timings, one self-contained HTML page, figures as PNG."""

import base64
import re

from verify.report import document as d
from verify.report import html, markdown


def test_html_is_self_contained(small_report):
    out, _ = small_report
    page = (out / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    srcs = re.findall(r'src="([^"]*)"', page)
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    hrefs = re.findall(r'href="([^"]*)"', page)
    assert all("://" not in h for h in hrefs)
    assert "<script" not in page and "<link" not in page and "url(" not in page
    png = base64.b64decode(srcs[0].split(",", 1)[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_markdown_has_the_tables_findings_and_figures(small_report):
    out, written = small_report
    md = (out / "report.md").read_text()
    assert "## Findings" in md and "## Accuracy tables" in md and "### SO3 float64" in md
    assert "![SO3.log](plots/SO3.log.png)" in md
    assert (out / "plots" / "SO3.log.png").read_bytes()[:4] == b"\x89PNG"
    # every library finding is listed with its anchor
    lib = [f for f in written.record["findings"] if f["role"] == "library"]
    assert lib and all(f"[F{i}](#f" in md for i in range(1, len(lib) + 1))
    assert "seconds" not in md and " s)" not in md


def test_no_speed_means_no_speed_page(small_report):
    out, _ = small_report
    assert not (out / "speed.md").exists()


def test_inline_markup_escapes_and_keeps_links_local():
    text = "a `x<y` **b** [c](#f1) [d](https://example.org) <e>"
    got = html.inline(text)
    assert "<code>x&lt;y</code>" in got and "<strong>b</strong>" in got
    assert '<a href="#f1">c</a>' in got
    assert "href=\"https" not in got and "&lt;e&gt;" in got


def test_markdown_marks_cells():
    t = d.Table(("a", "b"), ((d.Cell("x"), d.Cell("5.1", "bad")),
                             (d.Cell("y|z"), d.Cell("9", "forced"))))
    text = markdown.render([t])
    assert "| x | **5.1** ‼ |" in text and "y\\|z" in text and "**9** κ" in text


def test_every_local_link_resolves_in_the_folder_written_to(small_report):
    # no speed page (speed=False) and no claims (with_claims=False): linked to neither
    out, _ = small_report
    for name in ("report.md", "report.html"):
        text = (out / name).read_text()
        links = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'href="([^"]+)"', text)
        for link in links:
            path = link.split("#", 1)[0]
            if path and "://" not in path and not path.startswith("data:"):
                assert (out / path).exists(), f"{name}: {link} does not resolve in {out}"
    assert "speed was not measured in this run" in (out / "report.md").read_text()
