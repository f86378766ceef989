"""Accuracy bounds in eps, per operation, dtype and regime, read from TOML.

Bounds live in ``[tool.lieverify]`` of a ``pyproject.toml`` or at the top level of a
``lieverify.toml``::

    [tool.lieverify]
    default = 4.0                  # eps; the bound wherever nothing more specific applies
    metric = "excess"              # the metric bounded by plain numbers below (the default):
                                   # error / max(κ, 1), what the code adds beyond what the
                                   # problem's conditioning forces; "normwise" for strict bounds
    baseline = "lieverify-baseline.json"
    baseline_tolerance = 1.5       # fail when max error grows past 1.5 × the baseline …
    baseline_slack = 0.5           # … and by more than 0.5 eps
    dispatch_tolerance = 4.0       # the same two, where the baseline was made under another
    dispatch_slack = 2.0           # dispatch (CPU level, numpy, libm or target version)
    allow_non_principal = false    # a valid but non-principal Log fails the gate unless true

    [tool.lieverify.bounds]
    "SO3.log.float64.near_pi" = 1e8                   # GROUP.OP.DTYPE.REGIME, fnmatch wildcards
    "*.*.float32.*" = 8
    "SE3.exp.*.*" = { normwise = 4, geodesic = 2 }    # several metrics, each with its bound
    "SE3.jr_inv.*.near_2pi" = { max = 8, metric = "excess" }   # one bound on a named metric

A value is a number of eps (or ``"inf"``: unbounded), or an inline table in one of the two forms
above: metric names as keys (``normwise``, ``componentwise``, ``defect``, ``geodesic``,
``excess``), or ``max`` with an optional ``metric`` (default: the table's ``metric``). Every
unknown key or field is an error naming it, with a did-you-mean; so is a pattern that matches
no case the target offers (``Bounds.check_patterns``).

The most specific pattern wins (fewest wildcard fields; among equals, the one written last),
and its table is the whole of the cell's bounds: ``{ max = 8, metric = "excess" }`` in a
``metric = "normwise"`` config bounds that cell's excess only.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from verify.errors import UserError
from verify.metrics import PointErrors
from verify.verdict.defect import DEFAULT_BOUND, DEFAULT_METRIC
from verify.verdict.names import did_you_mean

METRICS = PointErrors.METRICS

KEYS = ("default", "metric", "bounds", "baseline", "baseline_tolerance", "baseline_slack",
        "dispatch_tolerance", "dispatch_slack", "allow_non_principal")


@dataclass(frozen=True)
class Bounds:
    default: float = DEFAULT_BOUND
    metric: str = DEFAULT_METRIC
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
        """{metric: bound in eps} for one cell: the most specific rule's table (the whole of
        the cell's bounds), else ``{self.metric: self.default}``."""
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
        return dict(chosen) if chosen else {self.metric: self.default}

    def with_metric(self, metric: str | None) -> Bounds:
        """These bounds with plain numbers bounding ``metric`` (``--metric``)."""
        if metric is None:
            return self
        _metric(metric, "--metric")
        from dataclasses import replace

        old = self.metric
        rules = tuple((p, {metric if m == old else m: v for m, v in vals.items()})
                      for p, vals in self.rules)
        return replace(self, metric=metric, rules=rules)

    def check_patterns(self, cells: Iterable[tuple[str, str, str, str]]) -> None:
        """Raise a UserError naming the first pattern that matches none of ``cells`` (the
        (group, op, dtype, regime) the target offers), with the closest cell names."""
        names = [".".join(c) for c in cells]
        for pattern, _ in self.rules:
            if not any(fnmatchcase(n, pattern) for n in names):
                raise UserError(f"{self.source}: bounds.{pattern!r} matches no case the target "
                                f"offers{did_you_mean(pattern, names)}")


def _metric(value, where: str) -> str:
    if value not in METRICS:
        hint = did_you_mean(value, METRICS) if isinstance(value, str) else ""
        raise UserError(f"{where}: metric {value!r} is not known{hint} "
                        f"(known: {', '.join(METRICS)})")
    return value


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


def _inline(value: dict, where: str, metric: str) -> dict[str, float]:
    fields_ = set(value)
    if fields_ & {"max", "metric"}:
        extra = sorted(fields_ - {"max", "metric"})
        if extra:
            raise UserError(f"{where}.{extra[0]}: unknown field beside max/metric"
                            f"{did_you_mean(extra[0], ('max', 'metric'))}; the form is "
                            f"{{ max = 8, metric = \"excess\" }}")
        if "max" not in value:
            raise UserError(f"{where}: {{ metric = … }} needs max = <eps>")
        m = _metric(value.get("metric", metric), f"{where}.metric")
        return {m: _number(value["max"], f"{where}.max")}
    out = {}
    for m, v in value.items():
        if m not in METRICS:
            raise UserError(f"{where}.{m}: unknown field{did_you_mean(m, (*METRICS, 'max'))} "
                            f"(fields: metric names {', '.join(METRICS)}, or max and metric)")
        out[m] = _number(v, f"{where}.{m}")
    if not out:
        raise UserError(f"{where}: an empty table bounds nothing")
    return out


def parse(table: dict, source: str) -> Bounds:
    if not isinstance(table, dict):
        raise UserError(f"{source}: [tool.lieverify] must be a table")
    for key in table:
        if key not in KEYS:
            raise UserError(f"{source}: unknown key {key!r} in [tool.lieverify]"
                            f"{did_you_mean(key, KEYS)} (known: {', '.join(KEYS)})")
    metric = _metric(table.get("metric", DEFAULT_METRIC), f"{source}: metric")
    rules = []
    raw = table.get("bounds") or {}
    if not isinstance(raw, dict):
        raise UserError(f"{source}: bounds must be a table of \"GROUP.OP.DTYPE.REGIME\" = eps")
    for pattern, value in raw.items():
        where = f"{source}: bounds.{pattern!r}"
        if len(pattern.split(".")) != 4:
            raise UserError(f"{where}: a pattern is GROUP.OP.DTYPE.REGIME (4 fields, "
                            f"wildcards allowed), got {len(pattern.split('.'))} field(s)")
        if isinstance(value, dict):
            values = _inline(value, where, metric)
        else:
            values = {metric: _number(value, where)}
        rules.append((pattern, values))
    baseline = table.get("baseline")
    if baseline is not None and not isinstance(baseline, str):
        raise UserError(f"{source}: baseline: expected a path, got {baseline!r}")
    return Bounds(
        default=_number(table.get("default", DEFAULT_BOUND), f"{source}: default"),
        metric=metric,
        rules=tuple(rules),
        baseline=baseline,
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
                raise UserError(f"--config {p}: no such bounds file")
            continue
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise UserError(f"{p}: not valid TOML: {exc}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise UserError(f"{p}: cannot be read: {exc}") from None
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
