"""The report as a list of blocks, rendered twice: Markdown (``markdown``) and HTML (``html``).

One description of the content keeps the two pages identical in what they say. Inline text
uses a small Markdown subset that both renderers understand: ``code``, **bold** and
[text](link).
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Items:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Cell:
    text: str
    mark: str = ""  # "", "ok", "warn", "bad", "forced", "fail"


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    align: str = ""  # per column "l" or "r"; default: first left, rest right
    # HTML only: data-* attributes per row and per column (header and cells), for the filters;
    # each a tuple of (name, value) pairs
    row_data: tuple = ()
    col_data: tuple = ()
    row_ids: tuple = ()  # HTML only: an id per row (an anchor on the row itself)


@dataclass(frozen=True)
class Code:
    text: str
    lang: str = ""


@dataclass(frozen=True)
class Image:
    path: str  # relative to the page
    alt: str


@dataclass(frozen=True)
class Details:
    summary: str
    blocks: tuple = field(default_factory=tuple)


@dataclass(frozen=True)
class Section:
    """Blocks the HTML page can filter (a ``<div>`` with ``data-*`` attributes, e.g.
    ``(("lib", "gtsam"), ("group", "SO3"))``, and an id); in Markdown just the blocks."""
    blocks: tuple
    data: tuple = ()
    ident: str = ""
    collapsed: str = ""  # HTML: a <details> with this summary around the blocks


def anchor(text: str) -> str:
    """A heading's anchor, as GitHub makes it (lower case, spaces to hyphens)."""
    out = []
    for ch in text.lower().strip():
        if ch.isalnum() or ch in "-_":
            out.append(ch)
        elif ch == " ":
            out.append("-")
    return "".join(out)
