"""Derivatives of Exp and Log of autodiff targets (JAX, PyTorch), against the reference.

A target offers derivatives with ``Target.add_derivative`` (see its docstring for the exact
contract). What is checked:

``exp``  D[k, i] = ∂ Exp(τ)_k / ∂τ_i, shape (n, out_size, dof): every output entry in the
         target's element layout (its convention: matrix or [q, t], quaternion order) with
         respect to every tangent entry (the convention's order). The reference is the forward
         difference of the independent mpmath reference (``reference.precise.mp``) at
         ``DPS`` = 70 digits with step ``STEP`` = 1e-32: truncation error ~ STEP ≈ 1e-32 and
         cancellation ~ 10⁻⁷⁰/STEP = 1e-38 relative, both far below any float eps.
         Differencing the reference's Exp in the target's layout gives the derivative in that
         layout directly (for a matrix Exp(τ)·(J_r(τ) e_i)^, for a quaternion
         q ⊗ (0, J_r(τ) e_i / 2), …) without a per-layout formula.
``log``  D[j, i] = ∂/∂δ_i Log(X · Exp(δ))_j at δ = 0, shape (n, dof, dof), with the target's
         own compose and Exp inside its autodiff, so how the library extends its parameters
         off the manifold does not matter. The reference is J_r⁻¹(Log X) (the reference's
         ``jr_inv`` at its ``log``, both at 70 digits). It is exact under the reference's
         semantics for float inputs: polar(X·R) = polar(X)·R and normalise(q ⊗ p) =
         normalise(q) ⊗ p for a rotation R and a unit p.

Points (``points``): θ = 0 exactly (τ = 0, and for poses φ = 0 with ρ ≠ 0), θ = 1e-12, 1e-6,
1e-3, two generic angles (0.7, 2.5), π − 1e-4, π − 1e-8 and π − 1e-12 (inside the |w| < 1e-10
near-π branches some float64 Logs switch to), along a coordinate axis and two generic axes
(SO(2)/SE(2): both signs of θ); translations ρ = (0.5, −1.25, 2.0), Sim(3) λ = 0.25. π − 1e-8
is not a float32 (the float32 nearest to it is above π), so float32 uses π − 1e-6 (4 float32
ulps below π) instead, labelled ``pi-1e-6``, and has no π − 1e-12. Log is checked at X = the
reference Exp of the same tangents rounded to the dtype, all strictly inside ‖φ‖ < π, so Log
never crosses its cut.

Result per (group, op, dtype, point class): the largest relative error ‖D − D_ref‖_F / ‖D_ref‖_F
in eps of the dtype (``verify.metrics.EPS``), and the count of non-finite derivatives.

Failure: a NaN or inf anywhere, or an error past ``TOLERANCE_EPS`` (64 eps) that conditioning
does not explain. The value ops are gated at a few eps; a derivative obtained by autodiff sums
more rounded terms, so 16× that is allowed, while a wrong derivative (a transpose, a sign, a
Taylor branch differentiated past its range) is off by 1e-7 … 1 relative, 10⁸ eps and more.

Conditioning: the derivative of Log is J_r⁻¹(Log X), smooth in X except at the cut ‖φ‖ = π,
where Log jumps to −φ and the derivative to J_r⁻¹(−φ) = J_r⁻¹(φ)ᵀ; within rounding of π it is
ill-conditioned. So where the error exceeds the tolerance, the normwise condition number of the
reference map x ↦ D_ref(x) is estimated as in the runner: κ = max_k ‖∂D_ref/∂x_k‖_F ‖x‖₂ /
‖D_ref‖_F over the coordinate directions (forward differences of the 70-digit reference at a
step of 4 float64 ulps of ‖x‖, so every perturbed input is a float; a lower bound of the
operator-norm κ within √size; two digits are all it needs). A point with error ≤
``TOLERANCE_EPS`` · κ is *flagged* as forced by conditioning (rounding the input alone costs
κ eps), not failed. κ is computed in decreasing order of error until a point is not explained
by it; over-tolerance points not assessed after that count as failures (only conditioning
excuses an error). The points stay well away from the cut (π − 1e-12 is ~2000 float64 ulps
from it), so there κ is of order one and an error of a large fraction of the derivative is a
wrong derivative, not conditioning.

Where it runs: the target's derivatives are computed in a child process running the target's
own interpreter (``interpreter``: its adapter's environment or ``Target.python``; PyTorch
targets live in ``.venvs/torch``), the reference in this one.
``python -m verify.autodiff SPEC --json`` prints the whole result as JSON (it needs mpmath and
this package's ``reference``); ``--describe`` and ``--derivatives`` (a request on stdin) are the
two halves ``check`` uses to run the target elsewhere, and need only numpy and the target.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reference import ops as catalogue
from reference.conventions import Convention

OPS = ("exp", "log")
DPS = 70
STEP = "1e-32"
TOLERANCE_EPS = 64.0
MARKER = "lieverify-autodiff:"
ROOT = Path(__file__).resolve().parents[1]

AXES3 = ((0.0, 0.0, 1.0), (0.48, -0.6, 0.64), (-0.8, 0.36, 0.48))
AXES1 = ((1.0,), (-1.0,))
RHO = (0.5, -1.25, 2.0)
LAMBDA = 0.25
SMALL = (("1e-12", 1e-12), ("1e-6", 1e-6), ("1e-3", 1e-3))
GENERIC = (("generic", 0.7), ("generic", 2.5))
NEAR_PI = {"float64": (("pi-1e-4", 1e-4), ("pi-1e-8", 1e-8), ("pi-1e-12", 1e-12)),
           "float32": (("pi-1e-4", 1e-4), ("pi-1e-6", 1e-6))}
CLASS_ORDER = ("zero", "1e-12", "1e-6", "1e-3", "generic", "pi-1e-4", "pi-1e-6", "pi-1e-8",
               "pi-1e-12")


class AutodiffError(ValueError):
    """A target's derivatives cannot be checked (bad spec, worker failure); names the cause."""


# --------------------------------------------------------------------------------------------
# Points


def _tangent(group: str, phi, rho, conv: Convention) -> list[float]:
    """A tangent in ``conv``'s order from its rotation part φ and translation part ρ."""
    if group in ("SO2", "SO3", "S3"):
        return list(phi)
    rot, trans = list(phi), list(rho[: 2 if group == "SE2" else 3])
    body = trans + rot if conv.tangent_order == "rho_phi" else rot + trans
    return body + ([LAMBDA] if group == "Sim3" else [])


def points(group: str, dtype: str, conv: Convention) -> tuple[np.ndarray, list[str]]:
    """The tangents (n, dof) in ``dtype`` and their class labels (see the module docstring)."""
    catalogue.group(group)
    planar = group in ("SO2", "SE2")
    axes = AXES1 if planar else AXES3
    rows: list[list[float]] = []
    labels: list[str] = []
    zero = [0.0] * (1 if planar else 3)
    rows.append(_tangent(group, zero, [0.0] * 3, conv))
    labels.append("zero")
    if group not in ("SO2", "SO3", "S3"):
        rows.append(_tangent(group, zero, RHO, conv))
        labels.append("zero")
    classes = [*SMALL, *GENERIC, *((lab, math.pi - d) for lab, d in NEAR_PI[dtype])]
    for axis in axes:
        norm = math.sqrt(sum(a * a for a in axis))
        for label, theta in classes:
            rows.append(_tangent(group, [theta * a / norm for a in axis], RHO, conv))
            labels.append(label)
    tau = np.array(rows, dtype=np.float64).astype(dtype)
    return tau, labels


def _rotation_angle(group: str, tau: np.ndarray, conv: Convention) -> np.ndarray:
    """‖φ‖ of float tangents (for the tests that keep every point inside (0, π))."""
    t = tau.astype(np.float64)
    if group in ("SO2", "SO3", "S3"):
        return np.linalg.norm(t, axis=1)
    d = 1 if group == "SE2" else 3
    if conv.tangent_order == "rho_phi":
        start = 2 if group == "SE2" else 3
        return np.linalg.norm(t[:, start:start + d], axis=1)
    return np.linalg.norm(t[:, :d], axis=1)


def elements(group: str, tau: np.ndarray, conv: Convention, dtype: str) -> np.ndarray:
    """The reference Exp of ``tau``, correctly rounded to ``dtype`` (Arb, certified)."""
    from reference.precise import evaluate

    truth = evaluate(group, "exp", [tau], conv, dtype=dtype)
    return np.asarray(truth.rounded).astype(dtype)


# --------------------------------------------------------------------------------------------
# The reference derivatives (mpmath, main interpreter)


def _mp_value(group: str, op: str, args, conv: Convention) -> list:
    from reference.precise.mp import value_mp

    return value_mp(group, op, args, conv)


def _reference_mp(group: str, op: str, x, conv: Convention) -> list[list]:
    """D_ref at one input point, as mpf rows (out, dof), at the caller's precision."""
    import mpmath

    if op == "exp":
        h = mpmath.mpf(STEP)
        base = [mpmath.mpf(v) for v in x]
        f0 = _mp_value(group, "exp", [base], conv)
        cols = []
        for i in range(len(base)):
            plus = list(base)
            plus[i] += h
            fp = _mp_value(group, "exp", [plus], conv)
            cols.append([(a - b) / h for a, b in zip(fp, f0)])
        return [list(r) for r in zip(*cols)]
    dof = catalogue.group(group).dof
    tangent = _mp_value(group, "log", [[mpmath.mpf(v) for v in x]], conv)
    flat = _mp_value(group, "jr_inv", [tangent], conv)
    return [flat[j * dof:(j + 1) * dof] for j in range(dof)]


def reference_derivative(group: str, op: str, x: np.ndarray, conv: Convention) -> np.ndarray:
    """D_ref (out, dof) at one point ``x`` (a float tangent for exp, an element for log)."""
    import mpmath

    with mpmath.workdps(DPS):
        rows = _reference_mp(group, op, [float(v) for v in x], conv)
        return np.array([[float(v) for v in r] for r in rows], dtype=np.float64)


def condition(group: str, op: str, x: np.ndarray, conv: Convention) -> float:
    """Normwise κ of x ↦ D_ref(x) at ``x`` (module docstring), by forward differences.

    The step is 4 float64 ulps of ‖x‖ on each coordinate, so every perturbed input is a float
    (exact, like the inputs the reference is built for); NaN where the reference cannot be
    evaluated at a perturbed input.
    """
    import mpmath

    from reference.precise.mp.errors import NotConvergedError, UndefinedError

    x = np.asarray(x, dtype=np.float64)
    norm_x = float(np.linalg.norm(x))
    if norm_x == 0:
        return 1.0
    h = 4 * float(np.spacing(norm_x))
    try:
        with mpmath.workdps(DPS):
            d0 = _reference_mp(group, op, [float(v) for v in x], conv)
            norm_d = mpmath.sqrt(sum(v * v for r in d0 for v in r))
            worst = mpmath.mpf(0)
            for k in range(x.size):
                plus = x.copy()
                plus[k] += h
                step = mpmath.mpf(float(plus[k])) - mpmath.mpf(float(x[k]))
                dp = _reference_mp(group, op, [float(v) for v in plus], conv)
                slope = mpmath.sqrt(sum(((a - b) / step) ** 2
                                        for rp, r0 in zip(dp, d0) for a, b in zip(rp, r0)))
                worst = max(worst, slope)
    except (NotConvergedError, UndefinedError):
        return math.nan
    return float(worst * mpmath.mpf(norm_x) / norm_d) if norm_d else math.inf


# --------------------------------------------------------------------------------------------
# The target's derivatives (its own interpreter)


def _hex(a: np.ndarray) -> list:
    return [[float(v).hex() for v in row] for row in np.asarray(a, np.float64).reshape(
        a.shape[0], -1)]


def _unhex(rows, dtype: str) -> np.ndarray:
    return np.array([[float.fromhex(v) for v in row] for row in rows], dtype=np.float64
                    ).astype(dtype)


def expected_shape(group: str, op: str, conv: Convention, n: int) -> tuple[int, int, int]:
    dof = catalogue.group(group).dof
    out = catalogue.output_size(group, "exp", conv) if op == "exp" else dof
    return (n, out, dof)


def describe_local(target) -> dict[str, Any]:
    return {"target": target.info().to_dict(),
            "derivatives": [list(k) for k in target.derivatives if k[1] in OPS]}


def derivatives_local(target, request: dict[str, Any]) -> dict[str, Any]:
    """Answer a ``--derivatives`` request: each case's derivative batch as hex, or an error."""
    results = []
    for case in request.get("cases", []):
        group, op, dtype = case["group"], case["op"], case["dtype"]
        x = _unhex(case["input"], dtype)
        fn = target.derivatives.get((group, op))
        if fn is None:
            results.append({"error": f"no derivative of {group}.{op}"})
            continue
        try:
            d = np.asarray(fn(x))
        except Exception as exc:  # noqa: BLE001 - the target's failure is the finding
            results.append({"error": f"{type(exc).__name__}: {exc}"})
            continue
        want = expected_shape(group, op, target.convention, x.shape[0])
        if tuple(d.shape) != want:
            results.append({"error": f"returned shape {tuple(d.shape)}, expected {want}"})
            continue
        if d.dtype.kind != "f":
            results.append({"error": f"returned dtype {d.dtype}, expected {dtype}"})
            continue
        results.append({"dtype": str(d.dtype), "derivative": _hex(d)})
    return {"results": results}


def _child_env() -> dict[str, str]:
    """The child's environment: lieverify's own packages and nothing else of this environment
    on its path (``verify.worker.client.worker_path``), so that another interpreter imports
    its own numpy and libraries."""
    from verify.worker.client import child_env

    return child_env()


def _remote(python: str, spec: str, mode: str, request: dict | None, timeout: float) -> dict:
    from verify.worker.client import command_line, module_argv

    argv = module_argv(python, "verify.autodiff", spec, mode)
    command = command_line(argv)
    try:
        proc = subprocess.run(argv, input=json.dumps(request or {}), capture_output=True,
                              text=True, timeout=timeout, env=_child_env())
    except subprocess.TimeoutExpired:
        raise AutodiffError(f"target {spec!r}: {command} ran past {timeout:g} s") from None
    except OSError as exc:
        raise AutodiffError(f"target {spec!r}: cannot run {python!r}: {exc}") from None
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith(MARKER):
            return json.loads(line[len(MARKER):])
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-5:]
    raise AutodiffError(f"target {spec!r}: {command} exited {proc.returncode} without a "
                        f"result: {' | '.join(tail) or 'no output'}")


def interpreter(spec: str, python: str | None = None) -> str:
    """The Python that computes ``spec``'s derivatives: ``python`` if given, else the one its
    adapter's environment or its Target names, else this one. A library adapter is looked up
    without building its target, so its library (jax, torch) is never imported here."""
    if python:
        return python
    from verify.targets.libs import adapters
    from verify.targets.resolve import resolve_target

    adapter = adapters().get(spec.strip()) if isinstance(spec, str) else None
    if adapter is not None:
        if adapter.env == "main":
            return sys.executable
        found = adapter.python()
        if found is None:
            from verify.targets.libs import VENVS

            venv = VENVS / (adapter.env_name or adapter.env)
            raise AutodiffError(f"target {spec!r} runs in {venv}, which does not exist: "
                                f"{adapter.install_hint()}")
        return found
    return resolve_target(spec).python or sys.executable


class _Side:
    """The target's side: always a child process (``--describe``, ``--derivatives``), so a
    library that crashes, hangs or starts threads stays out of this one."""

    def __init__(self, spec: str, python: str | None, timeout: float) -> None:
        where, colon, attr = spec.strip().rpartition(":")
        if colon and (where.endswith(".py") or "/" in where):  # absolute, whatever the cwd
            spec = f"{os.path.abspath(os.path.expanduser(where))}:{attr}"
        self.spec, self.timeout = spec, timeout
        self.python = interpreter(spec, python)

    def describe(self) -> dict:
        return _remote(self.python, self.spec, "--describe", None, self.timeout)

    def derivatives(self, request: dict) -> dict:
        return _remote(self.python, self.spec, "--derivatives", request, self.timeout)


# --------------------------------------------------------------------------------------------
# Results


@dataclass
class Cell:
    """One (group, op, dtype, point class): errors in eps of the dtype."""

    group: str
    op: str
    dtype: str
    point_class: str
    n: int = 0
    max_eps: float = 0.0
    nonfinite: int = 0
    over: int = 0  # points past TOLERANCE_EPS
    conditioned: int = 0  # of those, within TOLERANCE_EPS · κ: flagged, not failed
    kappa: float | None = None  # the largest κ computed in this cell
    worst_input: list[str] = field(default_factory=list)
    error: str = ""  # the target failed the whole case (exception, shape)

    @property
    def failures(self) -> int:
        if self.error:
            return self.n or 1
        return self.nonfinite + self.over - self.conditioned

    @property
    def failed(self) -> bool:
        return self.failures > 0


@dataclass
class AutodiffResult:
    target: str
    version: str
    convention: str
    cells: list[Cell]
    missing: list[str]  # exp/log ops the target offers without a derivative

    @property
    def failed(self) -> bool:
        return any(c.failed for c in self.cells)

    def cell(self, group: str, op: str, dtype: str, point_class: str) -> Cell:
        for c in self.cells:
            if (c.group, c.op, c.dtype, c.point_class) == (group, op, dtype, point_class):
                return c
        raise KeyError(f"no cell {group}.{op}.{dtype}.{point_class}")

    def to_dict(self) -> dict[str, Any]:
        return {"target": self.target, "version": self.version, "convention": self.convention,
                "tolerance_eps": TOLERANCE_EPS, "failed": self.failed, "missing": self.missing,
                "cells": [{**asdict(c), "failures": c.failures} for c in self.cells]}


def _relative_errors(d: np.ndarray, ref: np.ndarray) -> np.ndarray:
    d = d.astype(np.float64)
    num = np.sqrt(np.sum((d - ref) ** 2, axis=(1, 2)))
    den = np.sqrt(np.sum(ref ** 2, axis=(1, 2)))
    return num / den


def check(spec: str, *, groups=None, dtypes=None, ops=OPS, python: str | None = None,
          timeout: float = 600.0) -> AutodiffResult:
    """Check the derivatives of ``spec`` (a target spec) at ``points``; see the module docs."""
    from verify.metrics import EPS

    side = _Side(spec, python, timeout)
    described = side.describe()
    info = described["target"]
    conv = Convention.from_dict(info["convention"])
    offered = {(g, o) for g, o in described["derivatives"]}
    declared = [(e["group"], e["op"]) for e in info["ops"]]
    missing = [f"{g}.{o}" for g, o in declared if o in ops and (g, o) not in offered
               and (not groups or g in groups)]
    if not offered:
        raise AutodiffError(f"target {info['name']!r} offers no derivatives (an autodiff "
                            f"target registers them with Target.add_derivative)")
    cases = []
    for g, o in declared:
        if (g, o) not in offered or o not in ops or (groups and g not in groups):
            continue
        for dtype in info["dtypes"]:
            if dtypes and dtype not in dtypes:
                continue
            tau, labels = points(g, dtype, conv)
            x = tau if o == "exp" else elements(g, tau, conv, dtype)
            cases.append((g, o, dtype, x, labels))
    request = {"cases": [{"group": g, "op": o, "dtype": d, "input": _hex(x)}
                         for g, o, d, x, _ in cases]}
    answers = side.derivatives(request)["results"]
    cells: list[Cell] = []
    for (g, o, dtype, x, labels), answer in zip(cases, answers):
        order = [c for c in CLASS_ORDER if c in labels]
        by_class = {c: Cell(g, o, dtype, c, n=labels.count(c)) for c in order}
        cells.extend(by_class.values())
        if "error" in answer:
            for c in by_class.values():
                c.error = answer["error"]
            continue
        d = _unhex(answer["derivative"], "float64").reshape(
            expected_shape(g, o, conv, x.shape[0]))
        ref = np.stack([reference_derivative(g, o, row, conv) for row in x])
        finite = np.all(np.isfinite(d), axis=(1, 2))
        err = np.where(finite, _relative_errors(np.where(np.isfinite(d), d, 0), ref), np.inf)
        err_eps = err / EPS[dtype]
        for label, c in by_class.items():
            idx = [i for i, lab in enumerate(labels) if lab == label]
            worst = max(idx, key=lambda i: err_eps[i])  # a non-finite point is the worst
            c.worst_input = [float(v).hex() for v in x[worst].astype(np.float64)]
            c.nonfinite = int(np.sum(~finite[idx]))
            finite_err = [float(err_eps[i]) for i in idx if finite[i]]
            c.max_eps = max(finite_err, default=0.0)
            over = sorted((i for i in idx if finite[i] and err_eps[i] > TOLERANCE_EPS),
                          key=lambda i: -err_eps[i])
            c.over = len(over)
            # κ in decreasing order of error, until a point is not explained by it: the points
            # not assessed after that count as failures (only conditioning excuses an error).
            for i in over:
                kappa = condition(g, o, x[i], conv)
                if not math.isnan(kappa):
                    c.kappa = kappa if c.kappa is None else max(c.kappa, kappa)
                if not err_eps[i] <= TOLERANCE_EPS * max(1.0, kappa):  # also for κ = NaN
                    break
                c.conditioned += 1
    return AutodiffResult(info["name"], info["version"], conv.key(), cells, missing)


# --------------------------------------------------------------------------------------------
# Table and command line


def _num(x: float | None) -> str:
    if x is None:
        return "–"
    if x == 0:
        return "0"
    return f"{x:.3g}" if 1e-2 <= x < 1e4 else f"{x:.2e}"


def table(result: AutodiffResult) -> str:
    """A plain-text table: one row per (group, op, dtype, point class)."""
    head = ("case", "points", "n", "max eps", "NaN/inf", "over tol", "κ-flagged", "κ max",
            "verdict", "worst input")
    rows = [head]
    for c in result.cells:
        verdict = "FAIL" if c.failed else ("flag" if c.conditioned else "ok")
        detail = c.error[:70] if c.error else " ".join(c.worst_input)
        rows.append((f"{c.group}.{c.op}.{c.dtype}", c.point_class, str(c.n),
                     "–" if c.error else _num(c.max_eps), str(c.nonfinite), str(c.over),
                     str(c.conditioned), _num(c.kappa), verdict, detail))
    widths = [max(len(r[k]) for r in rows) for k in range(len(head) - 1)]
    lines = [f"autodiff {result.target} {result.version} ({result.convention}); tolerance "
             f"{TOLERANCE_EPS:g} eps, or {TOLERANCE_EPS:g}·κ eps where flagged"]
    for r in rows:
        lines.append("  ".join(v.ljust(w) for v, w in zip(r, widths)) + "  " + r[-1])
    if result.missing:
        lines.append(f"no derivative offered: {', '.join(result.missing)}")
    failed = sum(c.failures for c in result.cells)
    lines.append(f"{failed} failing point(s)" if failed else "no failures")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m verify.autodiff",
                                     description="check a target's derivatives of Exp and Log")
    parser.add_argument("target")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--json", action="store_true", help="print the result as JSON")
    mode.add_argument("--describe", action="store_true",
                      help="print the target and the derivatives it offers (JSON)")
    mode.add_argument("--derivatives", action="store_true",
                      help="read a request (JSON) on stdin, print the target's derivatives")
    parser.add_argument("--group", action="append", dest="groups")
    parser.add_argument("--dtype", action="append", dest="dtypes")
    args = parser.parse_args(argv)
    from verify.errors import UserError

    try:
        if args.describe or args.derivatives:
            from verify.targets.resolve import resolve_target

            target = resolve_target(args.target)
            out = (describe_local(target) if args.describe
                   else derivatives_local(target, json.loads(sys.stdin.read() or "{}")))
            print(MARKER + json.dumps(out), flush=True)
            return 0
        result = check(args.target, groups=args.groups, dtypes=args.dtypes)
    except (UserError, AutodiffError) as exc:
        print(f"verify.autodiff: error: {exc}", file=sys.stderr)
        return 2
    from verify import jsonout

    print(jsonout.dumps(result.to_dict(), indent=1) if args.json else table(result))
    return 1 if result.failed else 0


if __name__ == "__main__":
    sys.exit(main())
