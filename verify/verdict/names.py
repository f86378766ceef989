"""Names a user types (groups, ops, dtypes, budgets, metrics, bound patterns): unknown ones are
errors with the known names and a did-you-mean (``difflib``)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from verify.errors import UserError


def did_you_mean(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def check_names(what: str, names: Iterable[str] | None, known: Iterable[str]) -> None:
    """Raise a UserError naming ``what`` for the first of ``names`` not in ``known``."""
    known = list(known)
    for name in names or ():
        if name not in known:
            raise UserError(f"{what} {name!r} is not known{did_you_mean(name, known)} "
                            f"(known: {', '.join(known)})")
