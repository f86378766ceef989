"""Checking claims: a verdict for each, with the evidence.

Verdicts:

``holds``              proven symbolically (lhs − rhs reduced to zero, or sympy's exact
                       series / limit) — ``details`` says by what
``holds numerically``  symbolic simplification could not close it, but both sides agree at N
                       random points to D digits (mpmath, 50 digits) — said explicitly
``fails``              a counterexample: the point, both sides' values, the discrepancy; for a
                       Taylor claim the correct coefficients; where another convention makes
                       it hold (Rᵀ for R, a transposed matrix, one term's sign), which
``wrong order``        an approximation whose error shrinks more slowly than claimed: the
                       measured order and the fit

Numbers never come from the closed forms under test: matrix exp and log are mpmath.expm and
mpmath.logm of the matrix itself.
"""

from __future__ import annotations

import ast
import copy
import math
import random
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import mpmath
import sympy as sp

from reference.symbolic.claims.evaluate import (
    SCALAR,
    MpmathBackend,
    NoSymbolic,
    Options,
    SympyBackend,
    evaluate,
)
from reference.symbolic.claims.format import Claim, ClaimsFile, Expr
from reference.symbolic.claims.parse import join_terms, names_in, terms
from reference.symbolic.claims.prove import Timeout, is_zero, time_limit
from reference.symbolic.claims.values import sample_point, scaled, symbolic_value

HOLDS = "holds"
HOLDS_NUMERICALLY = "holds numerically"
FAILS = "fails"
WRONG_ORDER = "wrong order"
VERDICTS = (HOLDS, HOLDS_NUMERICALLY, FAILS, WRONG_ORDER)


@dataclass(frozen=True)
class Settings:
    points: int = 12  # random points per numeric check
    dps: int = 50  # working precision
    digits: int = 30  # agreement demanded: relative discrepancy below 10^-digits
    seed: int = 20220519
    symbolic_seconds: float = 20.0  # per claim; beyond it the proof attempt is abandoned
    order_steps: tuple[float, ...] = (2.0, 2.5, 3.0, 3.5, 4.0)  # t = 10^-k
    alternative_points: int = 6


@dataclass
class Verdict:
    id: str
    verdict: str
    details: str
    method: str = ""
    claim: Claim | None = field(default=None, repr=False)
    data: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        c = self.claim
        out: dict[str, Any] = {"id": self.id, "verdict": self.verdict, "details": self.details,
                               "method": self.method}
        if c is not None:
            out.update(where=c.where, statement=c.statement, kind=c.kind,
                       form=machine_form(c))
        out.update(self.data)
        return out


def machine_form(c: Claim) -> str:
    f = c.fields
    if c.kind in ("identity", "approximation", "differs"):
        rel = {"identity": "=", "approximation": "≈", "differs": "≠"}[c.kind]
        text = f"{f['lhs'].text} {rel} {f['rhs'].text}"
        if c.kind == "approximation":
            small = ", ".join(f"{n} → t·{n}" for n in f["small"])
            text += f", error O(t^{f['order']}) with {small}, t → 0"
        return text
    if c.kind == "taylor":
        return f"{f['expr'].text} = {f['series'].text} + O({f['variable']}^{f['order']})"
    return f"lim {f['variable']} → {f['to'].text}⁺ of {f['expr'].text} = {f['value'].text}"


# ---------------------------------------------------------------- evaluation helpers


def _sym_env(claim: Claim, b: SympyBackend,
             scale: dict[str, Any] | None = None) -> dict[str, tuple[Any, Any]]:
    """Symbolic values of symbols and lets; ``scale`` multiplies some symbols (by t)."""
    scale = scale or {}
    env: dict[str, tuple[Any, Any]] = {
        n: (s.shape, scale.get(n, 1) * symbolic_value(s)) for n, s in claim.symbols.items()
    }
    shapes = claim.shapes()
    for name, e in claim.lets:
        env[name] = (shapes[name], evaluate(e.tree, e.text, env, b))
    return env


def _num_env(claim: Claim, point: dict[str, Any], options: Options) -> dict[str, Any]:
    b = MpmathBackend(mpmath.mp)
    shapes = claim.shapes()
    env: dict[str, tuple[Any, Any]] = {n: (claim.symbols[n].shape, v) for n, v in point.items()}
    for name, e in claim.lets:
        env[name] = (shapes[name], evaluate(e.tree, e.text, env, b, options))
    return env


def _num(claim: Claim, e: Expr, env: dict[str, Any], options: Options) -> Any:
    return evaluate(e.tree, e.text, env, MpmathBackend(mpmath.mp), options)


def _flat(x: Any) -> list[Any]:
    if isinstance(x, mpmath.matrix):
        return [x[i, j] for i in range(x.rows) for j in range(x.cols)]
    return [x]


def _discrepancy(a: Any, b: Any) -> tuple[Any, Any]:
    """(max |a − b|, max(1, |a|, |b|)) over entries."""
    fa, fb = _flat(a), _flat(b)
    diff = max(abs(x - y) for x, y in zip(fa, fb))
    scale = max([mpmath.mpf(1)] + [abs(x) for x in fa + fb])
    return diff, scale


def _show(x: Any, digits: int = 8) -> str:
    if isinstance(x, mpmath.matrix):
        if x.cols == 1:
            return "[" + ", ".join(_show(v, digits) for v in _flat(x)) + "]"
        rows = ("[" + ", ".join(_show(x[i, j], digits) for j in range(x.cols)) + "]"
                for i in range(x.rows))
        return "[" + ", ".join(rows) + "]"
    if isinstance(x, mpmath.mpc) and x.imag == 0:
        x = x.real
    return mpmath.nstr(x, digits)


def _show_point(point: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {_show(v, 6)}" for k, v in point.items())


_NUMERIC_ERRORS = (ZeroDivisionError, ValueError, ArithmeticError, TypeError)


@dataclass
class _Numeric:
    used: int
    skipped: int
    worst: tuple[Any, dict[str, Any], Any, Any, Any] | None  # rel, point, lhs, rhs, abs diff


def _compare_sides(claim: Claim, lhs: Expr, rhs: Expr, settings: Settings, options: Options,
                   n: int, salt: str = "") -> _Numeric:
    used = skipped = 0
    worst = None
    rng = random.Random(f"{settings.seed}:{claim.id}:{salt}")
    with mpmath.workdps(settings.dps):
        attempts = 0
        while used < n and attempts < 5 * n:
            attempts += 1
            point = sample_point(claim, rng)
            try:
                env = _num_env(claim, point, options)
                a, b = _num(claim, lhs, env, options), _num(claim, rhs, env, options)
                diff, scale = _discrepancy(a, b)
                if not (mpmath.isfinite(diff) and mpmath.isfinite(scale)):
                    raise ValueError("non-finite value")
            except _NUMERIC_ERRORS:
                skipped += 1
                continue
            used += 1
            rel = diff / scale
            if worst is None or rel > worst[0]:
                worst = (rel, point, a, b, diff)
    return _Numeric(used, skipped, worst)


def _tolerance(settings: Settings) -> Any:
    return mpmath.mpf(10) ** (-settings.digits)


# ---------------------------------------------------------------- symbolic proof


def _prove_equal(claim: Claim, lhs: Expr, rhs: Expr, settings: Settings) -> tuple[bool, str]:
    """(proven, the derived forms it used, or the reason when not proven)."""
    b = SympyBackend()
    try:
        with time_limit(settings.symbolic_seconds):
            env = _sym_env(claim, b)
            a = evaluate(lhs.tree, lhs.text, env, b)
            c = evaluate(rhs.tree, rhs.text, env, b)
            diff = a - c
            entries = list(diff) if isinstance(diff, sp.MatrixBase) else [diff]
            for entry in entries:
                if not is_zero(entry):
                    return False, "polynomial reduction of lhs − rhs left a non-zero remainder"
            return True, _used(b)
    except NoSymbolic as exc:
        return False, f"no symbolic form ({exc})"
    except Timeout:
        return False, f"symbolic simplification gave up after {settings.symbolic_seconds:g} s"
    except (sp.PolynomialError, sp.GeneratorsNeeded, NotImplementedError, ValueError,
            ZeroDivisionError, TypeError) as exc:
        return False, f"symbolic simplification failed ({type(exc).__name__})"


PROOF = ("symbolic: every entry of lhs − rhs reduced to zero modulo sin² + cos² = 1, "
         "|u| = 1 and the defining relations of the square roots")


def _used(b: SympyBackend) -> str:
    if not b.used:
        return ""
    return "; symbolic exp from the derived closed form(s) " + ", ".join(sorted(b.used))


# ---------------------------------------------------------------- alternatives


@dataclass(frozen=True)
class _Variant:
    description: str
    lhs: Expr
    rhs: Expr
    options: Options


def _variants(claim: Claim) -> list[_Variant]:
    lhs, rhs = claim.fields["lhs"], claim.fields["rhs"]
    trees = [lhs.tree, rhs.tree] + [e.tree for _, e in claim.lets]
    calls = {n.func.id for t in trees for n in ast.walk(t) if isinstance(n, ast.Call)}
    rotations = frozenset(n for n, s in claim.symbols.items() if s.kind == "rotation")
    out: list[_Variant] = []
    if "exp" in calls or rotations:
        out.append(_Variant("R replaced by Rᵀ (every rotation exp(M) by exp(M)ᵀ = exp(−M), "
                            "i.e. φ → −φ)", lhs, rhs, Options(True, rotations)))
    shapes = claim.shapes()
    used = sorted(names_in(lhs.tree) | names_in(rhs.tree))
    for name in used:
        s = shapes.get(name, SCALAR)
        if s != SCALAR and s[0] == s[1] and s[0] > 1:
            out.append(_Variant(f"{name} replaced by {name}ᵀ", lhs, rhs,
                                Options(False, frozenset({name}))))
    for side, e in (("right", rhs), ("left", lhs)):
        parts = terms(e.tree)
        if len(parts) < 2:
            continue
        for i, (sign, term) in enumerate(parts):
            flipped = list(parts)
            flipped[i] = (-sign, term)
            new = Expr(e.text, join_terms(flipped))
            desc = f"the sign of the term `{ast.unparse(term)}` on the {side} flipped"
            pair = (lhs, new) if side == "right" else (new, rhs)
            out.append(_Variant(desc, pair[0], pair[1], Options()))
    # on the claimed (right) side, a vector read as another of the same size (Vu for Vρ)
    visible = [*claim.symbols, *(n for n, _ in claim.lets)]
    for name in sorted(names_in(rhs.tree)):
        s = shapes.get(name, SCALAR)
        if s == SCALAR or s[1] != 1:
            continue
        for other in visible:
            if other != name and shapes.get(other) == s:
                out.append(_Variant(f"{name} on the right replaced by {other}", lhs,
                                    _renamed(rhs, name, other), Options()))
    return out


def _renamed(e: Expr, old: str, new: str) -> Expr:
    class Rename(ast.NodeTransformer):
        def visit_Name(self, node: ast.Name) -> ast.Name:
            return ast.Name(id=new, ctx=node.ctx) if node.id == old else node

    return Expr(e.text, Rename().visit(copy.deepcopy(e.tree)))


# ---------------------------------------------------------------- kinds


def _identity(claim: Claim, settings: Settings) -> Verdict:
    lhs, rhs = claim.fields["lhs"], claim.fields["rhs"]
    tol = _tolerance(settings)
    numeric = _compare_sides(claim, lhs, rhs, settings, Options(), settings.points)
    if numeric.used == 0:
        return Verdict(claim.id, FAILS, "no point in the declared ranges where both sides are "
                       f"defined ({numeric.skipped} tried)", "numeric", claim)
    rel, point, a, b, diff = numeric.worst
    if rel > tol:
        details = (f"counterexample at {_show_point(point)}: lhs = {_show(a)}, rhs = {_show(b)}, "
                   f"max |lhs − rhs| = {_show(diff, 3)} (relative {_show(rel, 3)})")
        data = {"counterexample": {"point": {k: _show(v, 17) for k, v in point.items()},
                                   "lhs": _show(a, 17), "rhs": _show(b, 17),
                                   "discrepancy": float(diff), "relative": float(rel)}}
        alt = _find_alternative(claim, settings)
        if alt:
            details += f". Holds with {alt}"
            data["holds_with"] = alt
        return Verdict(claim.id, FAILS, details, "numeric", claim, data)
    proven, why = _prove_equal(claim, lhs, rhs, settings)
    checked = (f"{numeric.used} random points agree to {settings.digits} digits "
               f"(worst relative discrepancy {_show(rel, 3)}, {settings.dps}-digit mpmath)")
    if proven:
        return Verdict(claim.id, HOLDS, f"proven symbolically; cross-checked: {checked}",
                       PROOF + why, claim)
    return Verdict(claim.id, HOLDS_NUMERICALLY,
                   f"symbolic simplification could not close it ({why}); numerically: {checked}",
                   "numeric", claim)


def _find_alternative(claim: Claim, settings: Settings) -> str | None:
    tol = _tolerance(settings)
    for v in _variants(claim):
        r = _compare_sides(claim, v.lhs, v.rhs, settings, v.options,
                           settings.alternative_points, "alt")
        if r.used and r.worst[0] <= tol:
            return v.description
    return None


def _differs(claim: Claim, settings: Settings) -> Verdict:
    lhs, rhs = claim.fields["lhs"], claim.fields["rhs"]
    numeric = _compare_sides(claim, lhs, rhs, settings, Options(), settings.points)
    tol = _tolerance(settings)
    if numeric.worst and numeric.worst[0] > tol * 10**10:
        rel, point, a, b, diff = numeric.worst
        return Verdict(claim.id, HOLDS,
                       f"proven by a counterexample to equality at {_show_point(point)}: "
                       f"lhs = {_show(a)}, rhs = {_show(b)}, max |lhs − rhs| = {_show(diff, 3)}",
                       "counterexample (50-digit mpmath)", claim)
    return Verdict(claim.id, FAILS, f"the sides agree at all {numeric.used} random points to "
                   f"{settings.digits} digits: they look equal", "numeric", claim)


def _order_fit(claim: Claim, lhs: Expr, rhs: Expr, settings: Settings, options: Options,
               bases: int = 3) -> dict[str, Any] | None:
    """Measured order of lhs − rhs as the small symbols shrink (the smallest over bases)."""
    small = claim.fields["small"]
    rng = random.Random(f"{settings.seed}:{claim.id}:order")
    best: dict[str, Any] | None = None
    with mpmath.workdps(settings.dps):
        found = attempts = 0
        while found < bases and attempts < 5 * bases:
            attempts += 1
            base = sample_point(claim, rng)
            logs: list[tuple[float, float]] = []
            errors: list[Any] = []
            try:
                for k in settings.order_steps:
                    t = mpmath.mpf(10) ** (-k)
                    point = scaled(base, small, t)
                    env = _num_env(claim, point, options)
                    diff, _ = _discrepancy(_num(claim, lhs, env, options),
                                           _num(claim, rhs, env, options))
                    errors.append(diff)
                    logs.append((-k, float(mpmath.log10(diff)) if diff > 0 else -math.inf))
            except _NUMERIC_ERRORS:
                continue
            found += 1
            floor = -(settings.dps - 8)
            if all(y < floor for _, y in logs):
                fit = {"order": math.inf, "slope": math.inf, "base": base, "errors": errors}
            else:
                xs = [x for x, y in logs]
                ys = [max(y, floor) for _, y in logs]
                mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
                slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum(
                    (x - mx) ** 2 for x in xs)
                fit = {"order": slope, "slope": slope, "base": base, "errors": errors}
            if best is None or fit["order"] < best["order"]:
                best = fit
    return best


def _prove_order(claim: Claim, settings: Settings) -> tuple[bool, str]:
    """Whether lhs − rhs = O(t^order) symbolically, the small symbols scaled by t."""
    lhs, rhs, order = claim.fields["lhs"], claim.fields["rhs"], claim.fields["order"]
    t = sp.Dummy("t", positive=True)
    b = SympyBackend()
    try:
        with time_limit(settings.symbolic_seconds):
            env = _sym_env(claim, b, {n: t for n in claim.fields["small"]})
            diff = evaluate(lhs.tree, lhs.text, env, b) - evaluate(rhs.tree, rhs.text, env, b)
            entries = list(diff) if isinstance(diff, sp.MatrixBase) else [diff]
            for entry in entries:
                head = sp.series(entry, t, 0, order).removeO()
                if not is_zero(head):
                    return False, "a term below the claimed order did not reduce to zero"
            return True, _used(b)
    except NoSymbolic as exc:
        return False, f"no symbolic form ({exc})"
    except Timeout:
        return False, f"gave up after {settings.symbolic_seconds:g} s"
    except (sp.PolynomialError, NotImplementedError, ValueError, TypeError) as exc:
        return False, f"symbolic series failed ({type(exc).__name__})"


def _describe_fit(fit: dict[str, Any], settings: Settings) -> str:
    steps = settings.order_steps
    errs = ", ".join(_show(e, 3) for e in fit["errors"])
    if fit["order"] == math.inf:
        return "the difference is zero to working precision at every t"
    return (f"least-squares slope of log‖lhs − rhs‖ against log t = {fit['slope']:.3f} over "
            f"t = 1e-{steps[0]:g} … 1e-{steps[-1]:g} (errors {errs})")


def _approximation(claim: Claim, settings: Settings) -> Verdict:
    lhs, rhs, order = claim.fields["lhs"], claim.fields["rhs"], claim.fields["order"]
    fit = _order_fit(claim, lhs, rhs, settings, Options())
    if fit is None:
        return Verdict(claim.id, FAILS, "no base point where both sides are defined", "numeric",
                       claim)
    measured = fit["order"]
    how = _describe_fit(fit, settings)
    data = {"claimed_order": order,
            "measured_order": None if measured == math.inf else round(measured, 3)}
    if measured >= order - 0.2:
        proven, why = _prove_order(claim, settings)
        if proven:
            return Verdict(claim.id, HOLDS, f"proven: every entry of lhs − rhs has a sympy "
                           f"series in t starting at t^{order} or later; numerically {how}",
                           "sympy series in t of lhs − rhs with the small symbols scaled by t"
                           + why, claim, data)
        return Verdict(claim.id, HOLDS_NUMERICALLY,
                       f"error O(t^{order}) confirmed numerically; symbolic series could not "
                       f"close it ({why}): {how}", "numeric order fit", claim, data)
    alt = None
    for v in _variants(claim):
        f = _order_fit(claim, v.lhs, v.rhs, settings, v.options, bases=2)
        if f is not None and f["order"] >= order - 0.2:
            alt = v.description
            break
    base = _show_point(fit["base"]) + " (before scaling by t)"
    if measured < 0.5:
        verdict, text = FAILS, (f"the error does not vanish as t → 0 (measured order "
                                f"{measured:.2f}; {how}; base point {base})")
    else:
        verdict, text = WRONG_ORDER, (f"measured order {measured:.2f}, claimed {order}: {how}; "
                                      f"base point {base}")
    if alt:
        text += f". Holds to the claimed order with {alt}"
        data["holds_with"] = alt
    return Verdict(claim.id, verdict, text, "numeric order fit", claim, data)


def _power_series(expr: sp.Expr, var: sp.Symbol, order: int) -> str:
    parts = []
    poly = sp.expand(expr)
    for k in range(order):
        c = sp.nsimplify(poly.coeff(var, k))
        if c == 0:
            continue
        if k == 0 or not c.is_Rational:
            body = f"{c}" if k == 0 else f"({c})*{var}**{k}"
            parts.append(("+", body))
            continue
        sign = "-" if c < 0 else "+"
        p, q = abs(c.p), c.q
        body = (f"{p}*" if p != 1 else "") + (f"{var}**{k}" if k > 1 else f"{var}")
        parts.append((sign, body + (f"/{q}" if q != 1 else "")))
    if not parts:
        return f"0 + O({var}**{order})"
    text = ("-" if parts[0][0] == "-" else "") + parts[0][1]
    text += "".join(f" {s} {b}" for s, b in parts[1:])
    return f"{text} + O({var}**{order})"


def _taylor(claim: Claim, settings: Settings) -> Verdict:
    f = claim.fields
    order = f["order"]
    b = SympyBackend()
    try:
        with time_limit(settings.symbolic_seconds):
            env = _sym_env(claim, b)
            expr = evaluate(f["expr"].tree, f["expr"].text, env, b)
            claimed = sp.expand(evaluate(f["series"].tree, f["series"].text, env, b))
            var = env[f["variable"]][1]
            true = sp.expand(sp.series(expr, var, 0, order).removeO())
    except (NoSymbolic, Timeout) as exc:
        return Verdict(claim.id, FAILS, f"cannot expand the expression symbolically ({exc})",
                       "sympy series", claim)
    if not claimed.is_polynomial(var):
        return Verdict(claim.id, FAILS, f"the claimed series {f['series'].text} is not a "
                       f"polynomial in {var}", "sympy series", claim)
    wrong = []
    table = []
    for k in range(order):
        ct, cc = sp.nsimplify(true.coeff(var, k)), sp.simplify(claimed.coeff(var, k))
        table.append({"power": k, "claimed": str(cc), "true": str(ct)})
        if sp.simplify(ct - cc) != 0:
            wrong.append(f"{var}^{k}: claimed {cc}, true {ct}")
    correct = _power_series(true, var, order)
    data = {"coefficients": table, "correct_series": correct}
    if not wrong:
        return Verdict(claim.id, HOLDS, f"proven: the sympy series of {f['expr'].text} is "
                       f"{correct}", "sympy series of the closed form", claim, data)
    return Verdict(claim.id, FAILS, "wrong coefficient(s) — " + "; ".join(wrong)
                   + f". Correct series: {correct}", "sympy series of the closed form", claim,
                   data)


def _limit(claim: Claim, settings: Settings) -> Verdict:
    f = claim.fields
    b = SympyBackend()
    try:
        with time_limit(settings.symbolic_seconds):
            env = _sym_env(claim, b)
            expr = evaluate(f["expr"].tree, f["expr"].text, env, b)
            to = evaluate(f["to"].tree, f["to"].text, env, b)
            value = evaluate(f["value"].tree, f["value"].text, env, b)
            var = env[f["variable"]][1]
            true = sp.limit(expr, var, to, "+")
            ok = sp.simplify(true - value) == 0
    except (NoSymbolic, Timeout, NotImplementedError) as exc:
        return Verdict(claim.id, FAILS, f"cannot take the limit symbolically ({exc})",
                       "sympy limit", claim)
    if ok:
        return Verdict(claim.id, HOLDS, f"proven: sympy's limit is {true}", "sympy limit", claim)
    return Verdict(claim.id, FAILS, f"the limit is {true}, not {f['value'].text}", "sympy limit",
                   claim, {"true_limit": str(true)})


_KINDS = {"identity": _identity, "differs": _differs, "approximation": _approximation,
          "taylor": _taylor, "limit": _limit}


def check_claim(claim: Claim, settings: Settings | None = None) -> Verdict:
    return _KINDS[claim.kind](claim, settings or Settings())


def check(claims: ClaimsFile | Iterable[Claim], settings: Settings | None = None,
          **overrides: Any) -> list[Verdict]:
    """A verdict per claim, in file order (``overrides`` replace fields of ``Settings``)."""
    settings = replace(settings or Settings(), **overrides)
    return [check_claim(c, settings) for c in claims]
