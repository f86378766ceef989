"""Every built-in target with its version: what ``lieverify targets`` lists.

Specimens (``verify.targets.specimens``), the exemplary implementation, the library adapters
(``verify.targets.libs``: the library's installed version where it runs, read from package
metadata, so no library is imported) and the driver programs (``verify.drivers``: built or not,
with their build records). Nothing here starts a worker.
"""

from __future__ import annotations

import json
import sys


def listing() -> list[dict]:
    """One record per built-in target: ``name``, ``kind`` (specimen, exemplary, library,
    driver), ``version`` (None when not installed or not built), ``available``, ``runs_in``,
    ``description``, and for what is not available, ``hint`` (how to install or build it)."""
    from verify.drivers import drivers
    from verify.hints import driver_hint
    from verify.targets.libs import VENVS, adapter_version, adapters
    from verify.targets.resolve import BUILTIN_ALIASES, resolve_target
    from verify.targets.specimens import BUILTIN_TARGETS

    out: list[dict] = []
    for name, t in BUILTIN_TARGETS.items():
        out.append({"name": name, "kind": "specimen", "version": t.version, "available": True,
                    "runs_in": "this interpreter", "description": t.description})
    for name in BUILTIN_ALIASES:
        t = resolve_target(name)
        out.append({"name": name, "kind": "exemplary", "version": t.version, "available": True,
                    "runs_in": "this interpreter", "description": t.description})
    for name, a in sorted(adapters().items()):
        found = adapter_version(a)
        runs_in = ("this interpreter" if a.env == "main"
                   else str(VENVS / (a.env_name or a.env)))
        entry = {"name": name, "kind": "library", "version": found,
                 "available": found is not None, "runs_in": runs_in,
                 "description": a.description, "distribution": a.distribution,
                 "environment": a.env}
        if a.homepage:
            entry["homepage"] = a.homepage
        if found is None:
            entry["hint"] = a.install_hint()
        out.append(entry)
    for name, d in sorted(drivers().items()):
        built = d.built()
        entry = {"name": name, "kind": "driver", "version": _driver_version(d.build),
                 "available": built, "runs_in": str(d.path), "description": d.description,
                 "language": d.language,
                 "build": {k: str(v) for k, v in d.build.items()}}
        if not built:
            entry["version"] = None
            entry["hint"] = driver_hint()
        out.append(entry)
    return out


def _driver_version(build: dict) -> str | None:
    """The driver's library version from its build record (Eigen, Ceres, sophus_lie/nalgebra,
    or a record's ``library``: "name version")."""
    if build.get("library"):
        return str(build["library"])
    if build.get("eigen"):
        return f"Eigen {build['eigen']}"
    if build.get("ceres"):
        return f"Ceres {build['ceres']}"
    return str(build["crates"]) if build.get("crates") else None


def render(entries: list[dict]) -> str:
    rows = [("target", "kind", "version", "runs in / status")]
    for e in entries:
        status = e["runs_in"] if e["available"] else f"not available: {e['hint']}"
        rows.append((e["name"], e["kind"], e["version"] or "–", status))
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r[:3], widths)) + "  " + r[3]
                     for r in rows) + "\n"


def dumps(entries: list[dict]) -> str:
    return json.dumps({"format": "lieverify-targets", "version": 1,
                       "python": sys.executable, "targets": entries},
                      indent=1, ensure_ascii=False, allow_nan=False)
