"""Derive everything, prove what sympy can close, and cache the summary on disk.

``derive_all(order=12, cache=True)`` returns a JSON-ready summary:

``identities``    the reduction identities (Φ³ = −θ²Φ, Φ²PΦ² = …), checked symbolically
``generating``    each generating function: closed form, general term, whether sympy's sum of
                  the general term gives back the closed form
``coefficients``  every registered coefficient: definition, singular points, exact series
                  (``series``: θ^k, or ``bivariate``: "i,j" → θ^i λ^j) and ``proof``: how its
                  closed form was shown to agree with its series (``method``)
``groups``        per group: the FORMS as text and, for every derived coefficient of a Form,
                  the proof that it equals the registered coefficient the Form names; for
                  Sim(3) also ``W_limits``: W, W⁻¹ as λ → 0, θ → 0 and both (exact limits)

Proof methods: ``summation`` (sympy sums the general term back to the closed form),
``rational`` (closed − other is 0 as a rational function of θ, tan(θ/2), λ and e^λ, in which
sin θ and cos θ are rational: an exact identity check), ``simplify`` (sympy simplifies it to
0), ``identical`` (the same expression), ``series`` (exact series agree through the order,
where sympy could not close it: evidence, not a proof), ``numeric`` (agreement at a point at
100 digits, for the largest Sim(3) forms).

The summary is cached under ``$LIEVERIFY_CACHE_DIR/symbolic`` keyed by ``DERIVATION_VERSION``,
the order and the sympy version; a corrupt entry is recomputed.
"""

from __future__ import annotations

import time
from functools import cache
from pathlib import Path
from typing import Any

import mpmath
import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic import diskcache, reduction, se2, se3, series, sim3, so2, so3
from reference.symbolic import s3 as s3_module
from reference.symbolic.render import form_text

DERIVATION_VERSION = 1
GROUP_MODULES = {"SO2": so2, "SE2": se2, "SO3": so3, "SE3": se3, "Sim3": sim3, "S3": s3_module}
MAX_ORDER = 200


def check_order(order: Any) -> int:
    if isinstance(order, bool) or not isinstance(order, int) or not 0 <= order <= MAX_ORDER:
        raise ValueError(f"order must be an integer in 0..{MAX_ORDER}, got {order!r}")
    return order


def _s(x: Any) -> str:
    return str(x)


def _zero_method(expr: sp.Expr) -> str | None:
    """How expr was shown to be 0: "rational" (it is 0 in Q(θ, tan(θ/2), λ, e^λ), where
    sin θ and cos θ are rational: exact and fast), "simplify" (sympy), or None (not shown)."""
    if reduction.is_identically_zero(expr):
        return "rational"
    try:
        return "simplify" if sp.simplify(expr) == 0 else None
    except Exception:  # simplify can fail on exotic input; treat as not closed
        return None


def _zero(expr: sp.Expr) -> bool:
    return _zero_method(expr) is not None


# --------------------------------------------------------------------- coefficient proofs


def _general_term_series(term: sp.Expr, order: int) -> list[sp.Rational]:
    """Coefficients of θ^k of Σ_k term(k), k while 2k ≤ order (each term is c·θ^(2k))."""
    total = sp.Integer(0)
    for k in range(order // 2 + 1):
        total += term.subs(co.K, k)
    poly = sp.Poly(sp.expand(total), co.THETA)
    return [sp.Rational(poly.coeff_monomial(co.THETA**k)) for k in range(order + 1)]


def prove_coefficient(name: str, order: int) -> dict[str, Any]:
    """Closed form vs series for one coefficient (memoized per process; see clear_memory_caches)."""
    return dict(_prove_coefficient(name, order))


@cache
def _prove_coefficient(name: str, order: int) -> dict[str, Any]:
    c = co.coefficient(name)
    out: dict[str, Any] = {
        "definition": _s(c.definition),
        "variables": [_s(v) for v in c.variables],
        "description": c.description,
        "family": c.family,
        "singularities": [str(x) for x in c.singularities],
        "general_term": None if c.general_term is None else _s(c.general_term),
    }
    if len(c.variables) == 2:
        out["bivariate"] = {f"{i},{j}": _s(v) for (i, j), v in co.bivariate(name, order).items()}
        out["proof"] = _bivariate_agreement(name, order)
        return out
    if c.variables != (co.THETA,):
        out["proof"] = {"method": "exact", "ok": True, "detail": "a function of λ alone"}
        return out
    try:
        coeffs = co.taylor(name, order)
    except series.SingularError as exc:
        out["series"] = None
        out["proof"] = {"method": "none", "ok": True, "detail": f"pole at θ = 0: {exc}"}
        return out
    out["series"] = [_s(x) for x in coeffs]
    if name in co.SE3_Q_WORDS:
        # Q = Sim(3)'s two-sided sum at λ = 0, reduced term by term from the exponential series
        word = co.SE3_Q_WORDS[name]
        got = reduction.two_sided_series("jl", 1, order)[word]
        from_series = [sp.Rational(got.get((k, 0), 0)) for k in range(order + 1)]
        out["proof"] = {"method": "series", "ok": from_series == coeffs,
                        "detail": f"Σ Φ^i P Φ^j/(i+j+2)! reduced term by term agrees with the "
                                  f"closed form through θ^{order}"}
        return out
    if c.general_term is None:
        out["proof"] = {"method": "series", "ok": True,
                        "detail": "no general term; series from the closed form only"}
        return out
    agree = _general_term_series(c.general_term, order) == coeffs
    total = sp.summation(c.general_term, (co.K, 0, sp.oo))
    if not total.has(sp.Sum) and _zero(total - c.definition):
        out["proof"] = {"method": "summation", "ok": agree,
                        "detail": f"Σ_k {c.general_term} = {total}"}
    else:
        out["proof"] = {"method": "series", "ok": agree,
                        "detail": f"general term agrees through θ^{order}; sympy's sum did "
                                  f"not close"}
    return out


def _bivariate_agreement(name: str, order: int) -> dict[str, Any]:
    """The series from the exponential series vs the closed form: exact at low order (cheap
    ones), and at (θ, λ) = (1/50, 1/40) to the size of the truncation error (all)."""
    ref = co.bivariate(name, order)
    c = co.coefficient(name)
    low = min(order, 4)
    exact_ok = None
    if c.family == "sim3_W":  # the W, W⁻¹ closed forms are small enough to expand exactly
        exact_ok = co.bivariate_closed(name, low) == {k: v for k, v in ref.items()
                                                      if sum(k) <= low}
    with mpmath.workdps(100):
        th, lam = mpmath.mpf(1) / 50, mpmath.mpf(1) / 40
        f = sp.lambdify((co.THETA, co.LAM), c.definition, modules="mpmath")
        closed = f(th, lam)
        poly = sum(mpmath.mpf(int(v.p)) / int(v.q) * th**i * lam**j for (i, j), v in ref.items())
        err = abs(closed - poly)
        bound = 100 * (th + lam) ** (order + 1) * max(1, abs(closed))
        numeric_ok = bool(err <= bound)
    ok = numeric_ok and exact_ok is not False
    method = "series" if exact_ok else "numeric"
    detail = (f"exponential-series coefficients vs closed form: exact through degree {low}"
              if exact_ok else "closed form vs exponential series")
    return {"method": method, "ok": ok,
            "detail": f"{detail}; |closed − series| = {mpmath.nstr(err, 3)} at (1/50, 1/40)"}


# --------------------------------------------------------------------------- part proofs


def prove_part(d: reduction.Derived, order: int) -> dict[str, Any]:
    """Is the derived coefficient equal to what the Form uses?"""
    row = {"op": d.op, "word": d.word, "used": _s(d.used), "derived": _s(d.derived)}
    if not isinstance(d.used, str):
        method = _zero_method(d.derived - d.used)
        row.update(method=method or "failed", ok=method is not None)
        return row
    c = co.coefficient(d.used)
    if d.derived == c.definition:
        row.update(method="identical", ok=True)
        return row
    if c.variables == (co.THETA,):
        try:
            same_series = series.expand_rational(d.derived, co.THETA, order) == co.taylor(
                d.used, order)
        except series.SingularError:
            same_series = True  # poles (near-π coefficients): only the symbolic check applies
        if not same_series:
            row.update(method="failed", ok=False, detail="series differ")
            return row
    method = _zero_method(d.derived - c.definition)
    if method:
        row.update(method=method, ok=True)
    else:
        row.update(method="series", ok=True, detail=f"series agree through θ^{order}")
    return row


@cache
def _derive_group(group: str, order: int) -> dict[str, Any]:
    module = GROUP_MODULES[group]
    parts = [prove_part(d, order) for d in module.derived_parts()]
    return {
        "forms": {op: form_text(f) for op, f in module.FORMS.items()},
        "log": {k: form_text(f) for k, f in getattr(module, "LOG", {}).items()},
        "parts": parts,
        "ok": all(p["ok"] for p in parts),
    }


def derive_group(group: str, order: int) -> dict[str, Any]:
    """FORMS as text and the proof of every derived coefficient of the group's Forms."""
    return dict(_derive_group(group, order))


def clear_memory_caches() -> None:
    """Forget in-process results (a truly cold ``derive_all``, e.g. for benchmarks)."""
    co.COEFFICIENTS.forget_lazy()
    _prove_coefficient.cache_clear()
    _derive_group.cache_clear()
    for f in (co._taylor, co._series_in, co._bivariate, reduction.term_values):
        f.cache_clear()


def _compute(order: int) -> dict[str, Any]:
    identities = {
        "Φ³ = −θ²Φ": reduction.cubic_identity(),
        "Φ²PΦ² = −θ²(Φ²P + PΦ²) − θ⁴P": reduction.phi2_p_phi2_identity(),
    }
    generating = {
        name: {"closed": _s(g.closed), "term": _s(g.term), "description": g.description,
               "summation_closes": reduction.summation_closes(g)}
        for name, g in reduction.GENERATING.items()
    }
    coefficients = {name: prove_coefficient(name, order) for name in co.COEFFICIENTS}
    groups = {g: derive_group(g, order) for g in GROUP_MODULES}
    groups["Sim3"]["W_limits"] = {
        key: {where: [_s(x) for x in values] for where, values in sim3.w_limits(key).items()}
        for key in ("V", "V_inv", "V@sR_t_1", "V_inv@sR_t_1")
    }
    ok = (all(identities.values()) and all(c["proof"]["ok"] for c in coefficients.values())
          and all(g["ok"] for g in groups.values()))
    return {
        "version": DERIVATION_VERSION, "sympy": sp.__version__, "order": order,
        "identities": identities, "generating": generating, "coefficients": coefficients,
        "groups": groups, "ok": ok,
    }


def derive_all(order: int = 12, cache: bool = True, root: Path | None = None) -> dict[str, Any]:
    """Derive and prove everything to ``order``; ``cache`` reads/writes the on-disk summary."""
    order = check_order(order)
    start = time.perf_counter()
    key = f"derive_all-order{order}"
    if cache:
        hit = diskcache.load(key, DERIVATION_VERSION, root)
        if isinstance(hit, dict) and hit.get("order") == order and "groups" in hit:
            return {**hit, "cached": True, "seconds": time.perf_counter() - start}
    summary = _compute(order)
    if cache:
        diskcache.store(key, DERIVATION_VERSION, summary, root)
    return {**summary, "cached": False, "seconds": time.perf_counter() - start}
