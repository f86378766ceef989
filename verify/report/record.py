"""The JSON record of a report: everything needed to read it and to rerun it.

Top-level keys (``SCHEMA_VERSION`` 2):

``schema_version``  this layout's version
``generator``       lieverify's version and the command that made the record
``settings``        suite, targets, budget, seed, restrictions (groups, ops, dtypes, n), the
                    threshold, the reference's version and settings
``libraries``       versions of the harness's own libraries (numpy, python-flint, mpmath, …)
``targets``         per target: name, kind, role, measured or the reason not, version,
                    description, convention, dtypes, environment (interpreter, numpy), adapter
                    or driver details
``accuracy``        per target × group.op.dtype: status and, per regime, counts, normwise max /
                    p99 / RMS, componentwise / geodesic / defect / excess maxima, marks, the
                    worst input
``findings``        see ``verify.report.findings``; each names its ``defect``
``defects``         the findings grouped by root cause, measured (``verify.report.defects``);
                    schema 2 (a schema-1 record is read with its defects computed from the
                    record alone)
``claims``          the seed note's verdicts (``verify.report.claims``)
``provenance``      git commit (``unknown`` outside git) and the machine: platform, CPU model,
                    cores, CPU features numpy dispatches on, Python, numpy
``speed``           optional, machine-dependent: ``verify.report.timing``

Strict JSON (``verify.jsonout``; schema ``verify/schemas/report.schema.json``): a number that is
not finite is written as ``null``, never as ``NaN``/``Infinity``, and the entry's own fields say
why. A statistic of a regime (``normwise`` max / p99 / RMS, ``componentwise_max``,
``geodesic_max``, ``defect_max``, ``excess_max``) is null when no point of the regime has a value
of that metric: its points failed (``failures``, ``failure_reasons``: NaN, inf, crash), are
``uncertified`` or ``non_principal``, or the metric does not apply (``geodesic`` and ``defect``
exist only for outputs with a rotation part). ``worst.error_eps`` is null when the worst point
failed (the regime's ``failure_reasons``). In a finding, ``max_eps`` and ``excess_max`` (the
regime's) are null as in its cell; the reproducer's ``error_eps``, ``relative_error``,
``componentwise_ulps`` and ``excess_eps`` are null when the output is not finite, and its
``failure`` says which (``nan``, ``inf``). Output hex floats (``got``) stay strings, ``nan``,
``inf`` and ``-inf`` included. Records written before this rule hold the strings ``"nan"``,
``"inf"`` and ``"-inf"`` in those number fields; ``load`` reads them as null (``LEGACY_NUMBERS``).

Everything but ``provenance`` and ``speed`` is a function of the code, the pins and the seed
(``reproducible``): it is what a rerun on another machine with the same pins reproduces.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

import reference
from verify import atomic, jsonout
from verify.budgets import BUDGETS
from verify.metrics import Flag
from verify.report.findings import THRESHOLD_EPS
from verify.truth import Settings

SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)
ROOT = Path(__file__).resolve().parents[2]
MACHINE_DEPENDENT = ("provenance", "speed")
HARNESS_LIBRARIES = ("numpy", "python-flint", "mpmath", "sympy", "matplotlib", "rich")


LEGACY_NUMBERS = frozenset((
    "max", "p99", "rms", "componentwise_max", "geodesic_max", "defect_max", "excess_max",
    "error_eps", "relative_error", "componentwise_ulps", "excess_eps", "max_eps", "condition"))
"""Number fields that records written before strict JSON held as the strings "nan", "inf" or
"-inf"; ``load`` reads those as null."""


def clean(value):
    """JSON-safe (``verify.jsonout.clean``): non-finite floats as None; numpy scalars as Python
    numbers; tuples as lists; dict keys as strings."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    return jsonout.clean(value)


def upgrade(value, key: str | None = None):
    """A record read from disk with the legacy non-finite strings of ``LEGACY_NUMBERS`` fields
    (and any bare NaN/Infinity) as None; everything else unchanged."""
    if isinstance(value, dict):
        return {k: upgrade(v, k) for k, v in value.items()}
    if isinstance(value, list):
        return [upgrade(v, key) for v in value]
    if isinstance(value, str) and key in LEGACY_NUMBERS and value in ("nan", "inf", "-inf"):
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(record: dict) -> str:
    """The record as JSON: small keys indented, each entry of a long list (accuracy, findings,
    speed entries) compact on its own line, so the file stays small and diffs stay local."""
    return _dump(clean(record), 0) + "\n"


def _compact(value) -> str:
    return jsonout.dumps(value, ensure_ascii=False, separators=(",", ":"))


def _dump(value, depth: int) -> str:
    pad = " " * (depth + 1)
    if isinstance(value, dict) and depth < 2:
        if not value:
            return "{}"
        items = [f"{pad}{jsonout.dumps(k)}: {_dump(v, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * depth + "}"
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return "[\n" + ",\n".join(pad + _compact(v) for v in value) + "\n" + " " * depth + "]"
    return _compact(value)


def write(path, record: dict) -> None:
    atomic.write_text(path, dumps(record))


def reproducible(record: dict) -> dict:
    """The record without its machine-dependent keys."""
    return {k: v for k, v in record.items() if k not in MACHINE_DEPENDENT}


# --- provenance -----------------------------------------------------------------------------------

def lieverify_version() -> str:
    try:
        return importlib.metadata.version("lieverify")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def git_commit(root: Path = ROOT) -> dict:
    """``{"commit": sha, "dirty": bool}``, or ``{"commit": "unknown"}`` outside git or outside
    a checkout of lieverify (installed in a venv that sits in some other repository, the commit
    would be that repository's)."""
    from verify.hints import in_checkout

    if not in_checkout(Path(root)):
        return {"commit": "unknown"}
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, timeout=10)
        if sha.returncode != 0:
            return {"commit": "unknown"}
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                cwd=root, capture_output=True, text=True, timeout=10)
        return {"commit": sha.stdout.strip(), "dirty": bool(status.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown"}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _cpu_features() -> list[str]:
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:  # numpy 1.x
        try:
            from numpy.core._multiarray_umath import __cpu_features__ as feats
        except ImportError:
            return []
    return sorted(k for k, v in feats.items() if v)


def machine() -> dict:
    return {"platform": platform.platform(), "machine": platform.machine(),
            "cpu": _cpu_model(), "cores": os.cpu_count(),
            "cpu_features": _cpu_features(), "python": platform.python_version(),
            "numpy": np.__version__}


def libraries() -> dict:
    out = {"python": platform.python_version()}
    for name in HARNESS_LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


# --- targets and accuracy -------------------------------------------------------------------------

def target_entry(m) -> dict:
    """One target of the record (``m``: ``collect.Measured``)."""
    spec = m.spec
    out = {"name": spec.name, "kind": spec.kind, "role": spec.role,
           "status": "measured" if m.measured else "not measured", "reason": m.reason}
    if spec.adapter is not None:
        a = spec.adapter
        out["adapter"] = {"module": a.module, "distribution": a.distribution, "env": a.env,
                          "env_name": a.env_name, "homepage": a.homepage,
                          "description": a.description}
    if spec.driver is not None:
        d = spec.driver
        out["driver"] = {"language": d.language, "binary": d.binary, "args": list(d.args),
                         "description": d.description, "build": dict(d.build)}
    if m.measured:
        info = m.run.target
        worker = {k: v for k, v in m.run.worker.items() if k != "pid"}
        cases = [cr.result for cr in m.run.cases]
        out.update({
            "version": info.version, "description": info.description,
            "convention": info.convention.to_dict(), "dtypes": list(info.dtypes),
            "environment": worker,
            "cases": {"measured": sum(1 for r in cases if r.skipped is None and not r.error),
                      "failed": sum(1 for r in cases if r.error),
                      "skipped": sum(1 for r in cases if r.skipped is not None)},
        })
    return out


def _stat(stats, name) -> dict:
    s = stats.get(name)
    return {"max": s.max, "p99": s.p99, "rms": s.rms} if s is not None else {}


def regime_entry(cr, s) -> dict:
    """One regime of one case: counts, statistics, marks and the worst input."""
    nw = s.stats["normwise"]
    ex = s.stats["excess"]
    past = bool(nw.max > THRESHOLD_EPS)  # an infinite error (it overflowed) is past it too
    forced = bool(past and math.isfinite(ex.max) and ex.max <= THRESHOLD_EPS)
    cut = other_np = 0
    if cr.errors is not None:
        reg = np.asarray(cr.samples.regimes, dtype=object) == s.regime
        flags = cr.errors.flags[reg]
        cut = int(np.sum((flags & Flag.BRANCH_CUT) != 0))
        other_np = int(np.sum(((flags & Flag.OTHER_BRANCH) != 0)
                              & ((flags & Flag.BRANCH_CUT) == 0)))
    worst = cr.result.reproducers.get(s.regime)
    entry = {
        "regime": s.regime, "count": s.count, "failures": s.failures,
        "failure_reasons": dict(sorted(s.failure_reasons.items())),
        "uncertified": s.uncertified, "non_principal": other_np, "branch_cut": cut,
        "sign_flips": s.sign_flips,
        "normwise": _stat(s.stats, "normwise"),
        "componentwise_max": s.stats["componentwise"].max,
        "geodesic_max": s.stats["geodesic"].max, "defect_max": s.stats["defect"].max,
        "excess_max": ex.max,
        "past_threshold": past or s.failures > 0 or other_np > 0,
        "forced_by_conditioning": forced,
    }
    infinite = sorted(m for m, st in s.stats.items() if math.isinf(st.max))
    if infinite:  # their maxima are null in the JSON: an error overflowed, not "no value"
        entry["infinite"] = infinite
    if worst is not None:
        # the input and its error; the reference and the output are in the findings
        entry["worst"] = {k: worst[k] for k in ("input", "condition", "forced_by_conditioning")
                          if k in worst}
        entry["worst"]["error_eps"] = worst.get("errors_eps", {}).get("normwise")
    return entry


def accuracy_entries(m) -> list[dict]:
    if not m.measured:
        return []
    out = []
    for cr in m.run.cases:
        r = cr.result
        e = {"target": m.spec.name, "case": r.name, "group": r.group, "op": r.op,
             "dtype": r.dtype}
        if r.skipped is not None:
            e.update(status="skipped", reason=r.skipped)
        elif r.error is not None:
            e.update(status="failed", reason=r.error.splitlines()[0][:500],
                     count=cr.samples.n if cr.samples is not None else None)
        else:
            e.update(status="measured", count=cr.samples.n,
                     regimes=[regime_entry(cr, s) for s in r.summaries])
        out.append(e)
    return out


def build(measured_list, findings: list[dict], *, suite: str, budget: str, seed: int,
          command: str, claims: dict | None = None, restrictions: dict | None = None,
          speed: dict | None = None) -> dict:
    """The whole record."""
    b = BUDGETS[budget]
    record = {
        "schema_version": SCHEMA_VERSION,
        "generator": {"name": "lieverify", "version": lieverify_version(), "command": command},
        "settings": {
            "suite": suite, "targets": [m.spec.name for m in measured_list],
            "budget": budget, "budget_description": b.description, "seed": seed,
            "restrictions": restrictions or {},
            "threshold_eps": THRESHOLD_EPS,
            "finding_metric": "excess: normwise error / max(κ, 1)",
            "reference": {"version": reference.__version__, **Settings().kwargs()},
        },
        "libraries": libraries(),
        "targets": [target_entry(m) for m in measured_list],
        "accuracy": [e for m in measured_list for e in accuracy_entries(m)],
        "findings": findings,
        "defects": [],
        "claims": claims,
        "provenance": {**git_commit(), "machine": machine(),
                       "executable": os.path.relpath(sys.executable, ROOT)
                       if sys.executable.startswith(str(ROOT)) else sys.executable},
    }
    if speed is not None:
        record["speed"] = speed
    return record


def differences(a, b, where: str = "record") -> list[str]:
    """Where two JSON values differ (paths such as ``record.accuracy[3].regimes[0]``)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in dict.fromkeys([*a, *b]):
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in the {'remade' if k in b else 'committed'} one")
            else:
                out += differences(a[k], b[k], f"{where}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} entries committed, {len(b)} remade"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{where}[{i}]")
        return out
    return [] if a == b else [f"{where}: committed {a!r}, remade {b!r}"]


def load(path) -> dict:
    """A record from disk, checked for its schema version; non-finite numbers as None, whether
    written as null, as the legacy strings (``upgrade``) or as bare NaN/Infinity tokens. A
    schema-1 record gains its ``defects`` from the record alone (``defects.defects``)."""
    from verify.errors import UserError

    p = Path(path)
    try:
        data = upgrade(json.loads(p.read_text(encoding="utf-8"),
                                  parse_constant=lambda token: None))
    except FileNotFoundError:
        raise UserError(f"{p}: no such report record") from None
    except json.JSONDecodeError as exc:
        raise UserError(f"{p}: not valid JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("schema_version") not in READABLE_VERSIONS:
        got = data.get("schema_version") if isinstance(data, dict) else None
        raise UserError(f"{p}: schema_version {got!r}, expected {SCHEMA_VERSION}")
    if data["schema_version"] == 1:
        from verify.report import defects

        try:
            data["defects"] = defects.defects(data)  # from the record alone: nothing measured
        except UserError as exc:
            raise UserError(f"{p}: {exc}") from None
        data["schema_version"] = SCHEMA_VERSION
    return data
