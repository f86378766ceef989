"""The pages: Markdown without timings, one self-contained HTML page, figures as PNG."""

import base64
import re

from verify.report import document as d
from verify.report import html, markdown, pages


def test_html_is_self_contained(small_report):
    out, _ = small_report
    page = (out / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert len(page.encode()) <= 3 * 2**20
    srcs = re.findall(r'src="([^"]*)"', page)
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    hrefs = re.findall(r'href="([^"]*)"', page)
    assert all("://" not in h for h in hrefs)
    # the script is inline; nothing is fetched
    assert "<script src" not in page and "<link" not in page and "url(" not in page
    assert "fetch(" not in page and "XMLHttpRequest" not in page
    png = base64.b64decode(srcs[0].split(",", 1)[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    # one section per measured target, the leaderboard as a colour matrix, the filters
    for t in written_targets(small_report):
        assert f'id="lib-{pages.slug(t)}"' in page
    assert 'class="r lb-' in page and 'id="f-lib"' in page and 'id="js-errors"' in page


def written_targets(small_report):
    _, written = small_report
    return [t["name"] for t in written.record["targets"] if t["status"] == "measured"]


def test_markdown_has_the_leaderboard_defects_and_library_pages(small_report):
    out, written = small_report
    md = (out / "report.md").read_text()
    assert "## Leaderboard" in md and "## Defects" in md and "## Per-library pages" in md
    assert "## Accuracy tables" not in md and "![" not in md  # moved to the library pages
    for t in written_targets(small_report):
        page = (out / "libs" / f"{pages.slug(t)}.md").read_text()
        assert f"(libs/{pages.slug(t)}.md)" in md
        assert "## Accuracy tables" in page and "## Findings" in page
        assert f"![{t}: error against θ](../plots/{pages.slug(t)}.png)" in page
        assert (out / "plots" / f"{pages.slug(t)}.png").read_bytes()[:4] == b"\x89PNG"
    assert "### SO3 float64" in (out / "libs" / "exemplary.md").read_text()
    # every finding is on its target's page with its anchor, and linked from a defect
    for i, f in enumerate(written.record["findings"], 1):
        page = (out / "libs" / f"{pages.slug(f['target'])}.md").read_text()
        assert f'<a id="f{i}"></a>' in page and f"[F{i}](#f{i})" in page
        assert f"[F{i}](libs/{pages.slug(f['target'])}.md#f{i})" in md or f["role"] != "library"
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
    names = ["report.md", "report.html"] + [f"libs/{p.name}" for p in (out / "libs").glob("*.md")]
    for name in names:
        text = (out / name).read_text()
        links = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'href="([^"]+)"', text)
        for link in links:
            path = link.split("#", 1)[0]
            if path and "://" not in path and not path.startswith("data:"):
                where = (out / name).parent / path
                assert where.exists(), f"{name}: {link} does not resolve in {out}"
    assert "speed was not measured in this run" in (out / "report.md").read_text()


def test_html_anchors_are_unique_and_every_fragment_resolves(small_report):
    out, _ = small_report
    page = (out / "report.html").read_text()
    ids = re.findall(r' id="([^"]+)"', page)
    assert len(ids) == len(set(ids))
    for frag in re.findall(r'href="#([^"]+)"', page):
        assert frag in ids, frag


def test_the_committed_record_renders_small_pages_keeping_every_cell(tmp_path):
    """The committed record's pages: report.md under 300 KB (one entry per defect: with 35
    targets and the 137 operations, Euler angles included, 271 defects: 240 KB), the HTML
    text under 3 MB (966 findings, each a row of its library's table: 2.85 MB; the figures
    add 1.6 MB), and every regime cell and finding on its library's page."""
    import json

    import pytest

    from verify.report import build, content, record

    path = record.ROOT / "reports" / "report.json"
    if not path.is_file():
        pytest.skip(f"{path}: no committed record")
    rec = json.loads(path.read_text(encoding="utf-8"))
    texts = build.render(rec, base=tmp_path, claims_link="seed-claims.md")
    assert len(texts["report.md"].encode()) <= 300_000
    assert len(texts["report.html"].encode()) <= 3_000_000
    for e in rec["accuracy"]:
        if e["status"] != "measured":
            continue
        page = texts[f"libs/{pages.slug(e['target'])}.md"]
        for r in e["regimes"]:
            assert content.cell_text(r) in page, (e["case"], e["target"], r["regime"])
    for i, f in enumerate(rec["findings"], 1):
        assert f'<a id="f{i}"></a>' in texts[f"libs/{pages.slug(f['target'])}.md"]
