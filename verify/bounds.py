"""Accuracy bounds in eps, per operation, dtype and regime, read from TOML.

Bounds live in ``[tool.lieverify]`` of a ``pyproject.toml`` or at the top level of a
``lieverify.toml``::

    [tool.lieverify]
    default = 4.0                  # eps; the bound wherever nothing more specific applies
    metric = "normwise"            # the metric bounded by plain numbers below
    baseline = "lieverify-baseline.json"
    baseline_tolerance = 1.5       # fail when max error grows past 1.5 × the baseline …
    baseline_slack = 0.5           # … and by more than 0.5 eps
    dispatch_tolerance = 4.0       # the same two, where the baseline was made under another
    dispatch_slack = 2.0           # dispatch (CPU level, numpy, libm or target version)
    allow_non_principal = false    # a valid but non-principal Log fails the gate unless true

    [tool.lieverify.bounds]
    "SO3.log.float64.near_pi" = 1e8          # GROUP.OP.DTYPE.REGIME, fnmatch wildcards
    "*.*.float32.*" = 8
    "SE3.exp.*.*" = { normwise = 4, geodesic = 2 }

The most specific pattern wins (fewest wildcard fields; among equals, the one written last).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from verify.errors import UserError
from verify.metrics import PointErrors

METRICS = PointErrors.METRICS


@dataclass(frozen=True)
class Bounds:
    default: float = 4.0
    metric: str = "normwise"
    rules: tuple[tuple[str, dict[str, float]], ...] = ()
    baseline: str | None = None
    baseline_tolerance: float = 1.5
    baseline_slack: float = 0.5
    dispatch_tolerance: float = 4.0
    dispatch_slack: float = 2.0
    allow_non_principal: bool = False
    source: str = "<defaults>"
    extra: dict = field(default_factory=dict)

    def bound(self, group: str, op: str, dtype: str, regime: str) -> dict[str, float]:
        """{metric: bound in eps} for one cell; always includes ``self.metric``."""
        key = (group, op, dtype, regime)
        best: tuple[int, int] | None = None
        chosen: dict[str, float] = {}
        for order, (pattern, values) in enumerate(self.rules):
            fields_ = pattern.split(".")
            if all(fnmatchcase(k, f) for k, f in zip(key, fields_)):
                specificity = sum(1 for f in fields_ if not any(c in f for c in "*?["))
                rank = (specificity, order)
                if best is None or rank > best:
                    best, chosen = rank, values
        return {self.metric: self.default} | chosen if self.metric not in chosen else chosen


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise UserError(f"{where}: expected a number of eps, got {value!r}")
    if isinstance(value, str):
        if value.strip().lower() not in ("inf", "infinity"):
            raise UserError(f"{where}: expected a number of eps (or \"inf\"), got {value!r}")
        return math.inf
    if value < 0 or math.isnan(value):
        raise UserError(f"{where}: a bound must be a non-negative number of eps, got {value!r}")
    return float(value)


def _flag(value, where: str) -> bool:
    if not isinstance(value, bool):
        raise UserError(f"{where}: expected true or false, got {value!r}")
    return value


def parse(table: dict, source: str) -> Bounds:
    known = {"default", "metric", "bounds", "baseline", "baseline_tolerance", "baseline_slack",
             "dispatch_tolerance", "dispatch_slack", "allow_non_principal"}
    unknown = sorted(set(table) - known)
    if unknown:
        raise UserError(f"{source}: unknown key(s) {', '.join(unknown)} in [tool.lieverify]; "
                        f"known: {', '.join(sorted(known))}")
    metric = table.get("metric", "normwise")
    if metric not in METRICS:
        raise UserError(f"{source}: metric = {metric!r}; expected one of {', '.join(METRICS)}")
    rules = []
    for pattern, value in (table.get("bounds") or {}).items():
        where = f"{source}: bounds.{pattern!r}"
        if len(pattern.split(".")) != 4:
            raise UserError(f"{where}: a pattern is GROUP.OP.DTYPE.REGIME (4 fields, "
                            f"wildcards allowed), got {len(pattern.split('.'))} field(s)")
        if isinstance(value, dict):
            for m in value:
                if m not in METRICS:
                    raise UserError(f"{where}: unknown metric {m!r}; known: {', '.join(METRICS)}")
            values = {m: _number(v, f"{where}.{m}") for m, v in value.items()}
        else:
            values = {metric: _number(value, where)}
        rules.append((pattern, values))
    return Bounds(
        default=_number(table.get("default", 4.0), f"{source}: default"),
        metric=metric,
        rules=tuple(rules),
        baseline=table.get("baseline"),
        baseline_tolerance=_number(table.get("baseline_tolerance", 1.5),
                                   f"{source}: baseline_tolerance"),
        baseline_slack=_number(table.get("baseline_slack", 0.5), f"{source}: baseline_slack"),
        dispatch_tolerance=_number(table.get("dispatch_tolerance", 4.0),
                                   f"{source}: dispatch_tolerance"),
        dispatch_slack=_number(table.get("dispatch_slack", 2.0), f"{source}: dispatch_slack"),
        allow_non_principal=_flag(table.get("allow_non_principal", False),
                                  f"{source}: allow_non_principal"),
        source=source,
    )


def load(path: str | Path | None = None) -> Bounds:
    """Bounds from ``path`` (a pyproject.toml or lieverify.toml), or found in the working
    directory (lieverify.toml first, then pyproject.toml), or the defaults."""
    candidates = [Path(path)] if path else [Path("lieverify.toml"), Path("pyproject.toml")]
    for p in candidates:
        if not p.exists():
            if path:
                raise UserError(f"{p}: no such bounds file")
            continue
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise UserError(f"{p}: not valid TOML: {exc}") from None
        if p.name == "pyproject.toml" or "tool" in data:
            table = data.get("tool", {}).get("lieverify")
            if table is None:
                if path:
                    raise UserError(f"{p}: has no [tool.lieverify] table")
                continue
        else:
            table = data
        return parse(table, str(p))
    return Bounds()
