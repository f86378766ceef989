"""The seed note's claims as a report section: the verdicts of ``lieverify claims``.

The verdicts are the ones ``reports/seed-claims.md`` is made from (``reference.symbolic.claims``
on ``reference/claims/seed.toml``, the same default number of points). Checking every claim
takes a while (sympy), so the verdicts are cached under ``<cache dir>/claims/``, keyed by the
claims file, the checker's source and ``reference.__version__``: a change to either recomputes
them, a warm rerun reads them back.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from pathlib import Path

import reference
from verify import atomic

DEFAULT_POINTS = 12  # lieverify claims --points default
LINK = "seed-claims.md"


def _key(path: Path, points: int) -> str:
    h = hashlib.sha256()
    h.update(Path(path).read_bytes())
    h.update(f"\0{reference.__version__}\0{points}\0".encode())
    src = Path(reference.__file__).resolve().parent / "symbolic"
    for f in sorted(src.rglob("*.py")):
        h.update(f.relative_to(src).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:32]


def verdicts(path=None, *, points: int = DEFAULT_POINTS, cache_dir=None,
             use_cache: bool = True) -> dict:
    """``{"file", "summary", "claims": [{id, where, statement, verdict, details}, …]}``."""
    from reference.symbolic.claims import SEED_PATH, check, load_claims
    from reference.symbolic.claims.report import render_json
    from verify.truth import default_cache_dir

    path = Path(path or SEED_PATH)
    cache = Path(cache_dir) if cache_dir else default_cache_dir()
    entry = cache / "claims" / f"{_key(path, points)}.json"
    if use_cache and entry.is_file():
        try:
            return json.loads(entry.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            pass  # recompute and replace
    claims = load_claims(path)
    data = render_json(check(claims, points=points), path=_display(path))
    data["title"] = claims.title
    data["source"] = claims.source
    keep = ("id", "where", "statement", "verdict", "details", "method")
    data["claims"] = [{k: c.get(k) for k in keep} for c in data["claims"]]
    atomic.write_text(entry, json.dumps(data, ensure_ascii=False, indent=1) + "\n")
    return data


def _display(path: Path) -> str:
    root = Path(reference.__file__).resolve().parent.parent
    try:
        return path.resolve().relative_to(root).as_posix()
    except ValueError:
        return str(path)


def markdown(data: dict, path=None) -> str:
    """The Markdown claims report (as ``lieverify claims --report`` writes it) from the verdicts
    ``verdicts`` returned for the claims file ``path`` (default the seed note's)."""
    from reference.symbolic.claims import SEED_PATH, load_claims
    from reference.symbolic.claims.check import Verdict
    from reference.symbolic.claims.report import render_markdown

    claims = load_claims(Path(path or SEED_PATH))
    by_id = {c.id: c for c in claims}
    results = [Verdict(c["id"], c["verdict"], c.get("details") or "", c.get("method") or "",
                       claim=by_id.get(c["id"])) for c in data["claims"]]
    title = f"Claims: {claims.title}" if claims.title else "Claims"
    return render_markdown(results, title=title, source=claims.source) + "\n"


def failing(data: dict) -> list[dict]:
    return [c for c in data["claims"] if c["verdict"] not in ("holds", "holds numerically")]


def summary_counts(data: dict) -> dict:
    return dict(Counter(c["verdict"] for c in data["claims"]))
