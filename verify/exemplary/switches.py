"""Measuring the switch points: where a coefficient's closed form hands over to its series.

For each coefficient f and dtype, each candidate closed form (``coefficients.FORMS``) and the
Taylor series truncated to K = 1 … K_max terms in θ² (exact rational coefficients, evaluated by
Horner in the dtype) are compared with the exact value of f's sympy definition (mpmath, at a
precision raised until two evaluations agree to 2⁻¹¹⁰) on a grid of dtype-representable θ: 60
points per decade from 1e-12 up to the coefficient's domain, 1500 evenly spaced from 0.05 up,
then 400 more around the chosen switch. The error of a triple (form, θ_s, K) is the max over
the grid of the relative error in eps of the piecewise function (series below θ_s, the closed
form from θ_s up); the least max error wins, ties (within ``TIE`` eps) going to the default
form and then to the shorter series, which is cheaper. θ_s is put in the middle (geometrically)
of the range of switch points that achieve it, rounded to two significant digits, and the table
records the error re-measured with the rounded switch.

Regenerate the committed table with ``lieverify advise --remeasure --write``. The errors are
those of the CPU dispatch level the measurement runs under; ``update_table`` (``python -m
verify.exemplary.switches``) re-measures some rules only, and with ``keep_larger`` makes each
claim the max over the levels it has been run under.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import replace
from fractions import Fraction
from functools import cache

import mpmath
import numpy as np
import sympy as sp

from reference.symbolic import coefficients as symbolic
from verify import atomic
from verify.exemplary import coefficients as numeric

THETA = symbolic.THETA
EPS = {"float64": 2.0**-52, "float32": 2.0**-23}
DTYPES = ("float64", "float32")
K_MAX = 24
TIE = 0.05
PER_DECADE = 60
GRID_FROM = 1e-12
REFINE_POINTS = 400
LINEAR_POINTS = 1500

ORDER = ("A", "B", "C", "E", "D", "Q00", "Q11", "Q21")
"""Measured in this order: D, Q00, Q11 and Q21 are evaluated through A, B, C and E."""


def definition(name: str) -> sp.Expr:
    """The sympy definition of coefficient ``name`` in θ (reference.symbolic.coefficients)."""
    return symbolic.coefficient(name).definition


@cache
def series(name: str, terms: int = K_MAX) -> tuple[Fraction, ...]:
    """Exact Taylor coefficients of ``name`` in x = θ²: f = Σ_k c_k x^k, k < ``terms``."""
    coeffs = [sp.Rational(c) for c in symbolic.taylor(name, 2 * terms - 1)]
    if any(c != 0 for c in coeffs[1::2]):
        raise ValueError(f"coefficient {name} is not even in θ; its series has odd terms")
    return tuple(Fraction(int(c.p), int(c.q)) for c in coeffs[0::2][:terms])


def exact(name: str, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(θ) at each (exactly taken) θ as a double-double (hi, lo).

    The definition is evaluated at a working precision that is doubled until two evaluations
    agree to 2⁻¹¹⁰ relative: the closed forms cancel near 0 and, for B, near 2π as well.
    """
    f = sp.lambdify(THETA, definition(name), "mpmath")
    hi = np.empty(len(theta))
    lo = np.empty(len(theta))
    for i, t in enumerate(np.asarray(theta, np.float64)):
        digits = 40 + 6 * max(0, math.ceil(-math.log10(t)))
        with mpmath.workdps(digits):
            v = f(mpmath.mpf(float(t)))
        while True:
            digits *= 2
            with mpmath.workdps(digits):
                w = f(mpmath.mpf(float(t)))
                if abs(w - v) <= abs(w) * mpmath.mpf(2) ** -110:
                    break
            if digits > 4000:
                raise ArithmeticError(f"{name}({t!r}) does not settle by {digits} digits")
            v = w
        with mpmath.workdps(digits):
            hi[i] = float(w)
            lo[i] = float(w - mpmath.mpf(hi[i]))
    return hi, lo


def grid(name: str, dtype: str) -> np.ndarray:
    """θ values representable in ``dtype``: log-spaced from 1e-12 to the domain's upper end,
    and ``LINEAR_POINTS`` evenly spaced over [0.05, top], where the closed forms' rounding
    errors vary fastest and a max needs many samples."""
    top = numeric.DOMAIN[name]
    n = int(PER_DECADE * (math.log10(top) - math.log10(GRID_FROM))) + 1
    theta = np.concatenate([np.geomspace(GRID_FROM, top, n),
                            np.linspace(0.05, top, LINEAR_POINTS)]).astype(dtype)
    return np.unique(theta)


def _errors(got: np.ndarray, hi: np.ndarray, lo: np.ndarray, dtype: str) -> np.ndarray:
    with np.errstate(invalid="ignore", over="ignore"):
        d = (got.astype(np.float64) - hi) - lo
        err = np.abs(d) / np.abs(hi) / EPS[dtype]
    return np.where(np.isfinite(err), err, np.inf)


def _closed(name: str, theta: np.ndarray, form: str = "default") -> np.ndarray:
    with np.errstate(all="ignore"):
        return numeric.FORMS[name][form](theta)


def _best_for_order(se: np.ndarray, ce: np.ndarray) -> tuple[float, float, int, int]:
    """Least max error over switch indices i (series on [:i], closed on [i:]), the mean error
    there (reported, not used to choose), and the run of indices [i0, i1] that achieve the max
    within a small tolerance."""
    prefix = np.concatenate([[0.0], np.maximum.accumulate(se)])
    suffix = np.concatenate([np.maximum.accumulate(ce[::-1])[::-1], [0.0]])
    total = np.maximum(prefix, suffix)
    best = int(np.argmin(total))
    ok = total <= total[best] + 0.01
    i0 = best
    while i0 > 0 and ok[i0 - 1]:
        i0 -= 1
    i1 = best
    while i1 + 1 < len(total) and ok[i1 + 1]:
        i1 += 1
    mid = (i0 + i1) // 2
    mean = float(np.mean(np.concatenate([se[:mid], ce[mid:]])))
    return float(total[best]), mean, i0, i1


def _select(theta: np.ndarray, hi: np.ndarray, lo: np.ndarray, name: str,
            dtype: str) -> tuple[str, int, float, float]:
    """(closed form, K, switch, max error) for the grid ``theta`` (ascending)."""
    x = theta * theta
    exact_series = series(name)
    series_errors = [
        _errors(numeric.horner(tuple(float(c) for c in exact_series[:k]), x), hi, lo, dtype)
        for k in range(1, K_MAX + 1)
    ]
    results = []
    for f, form in enumerate(numeric.FORMS[name]):
        ce = _errors(_closed(name, theta, form), hi, lo, dtype)
        for k, se in enumerate(series_errors, start=1):
            results.append((form, f, k, *_best_for_order(se, ce)))
    least = min(r[3] for r in results)
    # among the least max errors (within TIE eps): the default form, then the shortest series
    form, _, k, err, _, i0, i1 = min((r for r in results if r[3] <= least + TIE),
                                     key=lambda r: (r[1], r[2]))
    # switch index i means θ[i] is the first point on the closed form
    lo_s = theta[max(i0, 0)] if i0 < len(theta) else theta[-1]
    hi_s = theta[min(i1, len(theta) - 1)]
    switch = math.sqrt(float(lo_s) * float(hi_s))
    return form, k, switch, err


def _round2(x: float) -> float:
    return float(f"{x:.2g}")


def piecewise_errors(name: str, dtype: str, theta: np.ndarray, switch: float, k: int,
                     hi: np.ndarray, lo: np.ndarray, form: str = "default") -> np.ndarray:
    """Errors in eps of the rule (form, switch, k) at ``theta``, without changing the rules in
    force."""
    terms = tuple(float(c) for c in series(name)[:k])
    small = theta < np.asarray(switch, dtype)
    got = np.empty_like(theta)
    got[small] = numeric.horner(terms, theta[small] * theta[small])
    got[~small] = _closed(name, theta[~small], form)
    return _errors(got, hi, lo, dtype)


def _measurement_grid(name: str, dtype: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ, hi, lo) that ``measure`` chooses and records the error on: ``grid`` and
    ``REFINE_POINTS`` more around the switch a first choice on ``grid`` makes, ascending."""
    theta = grid(name, dtype)
    hi, lo = exact(name, theta)
    _, _, switch, _ = _select(theta, hi, lo, name, dtype)
    around = np.geomspace(switch / 3, min(3 * switch, numeric.DOMAIN[name]), REFINE_POINTS)
    extra = np.setdiff1d(np.unique(around.astype(dtype)), theta)
    ehi, elo = exact(name, extra)
    theta_all = np.concatenate([theta, extra])
    order = np.argsort(theta_all)
    return (theta_all[order], np.concatenate([hi, ehi])[order],
            np.concatenate([lo, elo])[order])


def measure(name: str, dtype: str) -> numeric.Rule:
    """The rule for ``name`` in ``dtype`` (see the module docstring). Coefficients it is
    evaluated through must already be in force."""
    theta_all, hi_all, lo_all = _measurement_grid(name, dtype)
    form, k, switch, _ = _select(theta_all, hi_all, lo_all, name, dtype)
    switch = _round2(switch)
    err = float(np.max(piecewise_errors(name, dtype, theta_all, switch, k, hi_all, lo_all,
                                        form)))
    return numeric.Rule(name, dtype, switch, k, series(name), err,
                        (float(theta_all[0]), float(theta_all[-1])), form)


def measure_all(dtypes: Sequence[str] = DTYPES, names: Sequence[str] = ORDER,
                lambda_names: Sequence[str] | None = None) -> dict[tuple[str, str], numeric.Rule]:
    """Measure every rule, putting each in force before the ones evaluated through it; the λ
    rules of Sim(3) (``lambda_names``, default all of ``LAMBDA_ORDER``) after the θ rules."""
    out = {}
    for dtype in dtypes:
        for name in names:
            rule = measure(name, dtype)
            numeric.use(rule)
            out[(name, dtype)] = rule
        out.update(measure_all_lambda(
            (dtype,), LAMBDA_ORDER if lambda_names is None else lambda_names))
    return out


def to_json(rules: dict[tuple[str, str], numeric.Rule]) -> str:
    data: dict = {
        "generated_by": "lieverify advise --remeasure --write",
        "grid": {"from": GRID_FROM, "per_decade": PER_DECADE, "linear_points": LINEAR_POINTS,
                 "refine_points": REFINE_POINTS},
        "rules": {},
    }
    for (name, dtype), rule in rules.items():
        data["rules"].setdefault(dtype, {})[name] = rule.to_dict()
    return json.dumps(data, indent=1, sort_keys=False) + "\n"


def write(rules: dict[tuple[str, str], numeric.Rule], path=numeric.TABLE_PATH) -> None:
    """Write the table atomically (a temporary file in the same directory, then rename)."""
    atomic.write_text(path, to_json(rules))


# ------------------------------------------------------------ Sim(3): the λ functions, measured

LAMBDA_ORDER = numeric.LAMBDA_NAMES
LAMBDA_K_MAX = 44
"""Series of the λ functions are in λ (not λ²), so up to twice ``K_MAX`` terms are tried: the
even D(iλ) converges as (λ/2π)², and its closed form cancels up to |λ| = 2."""
"""φ₁(−λ), φ₂(−λ), φ₃(−λ), measured in this order (a form of φ₃ is evaluated through φ₂)."""

_LAMBDA_SOURCE = {"sim3_phi1": "W_a", "sim3_phi2": "W_b", "sim3_phi3": "W_c"}
"""Each λ function is the part of Sim(3)'s W on the line θ = 0."""


@cache
def lambda_definition(name: str) -> sp.Expr:
    """The exact function of λ: for φ_k(−λ) the θ⁰ coefficient of ``_LAMBDA_SOURCE[name]``'s
    series in θ (``reference.symbolic.coefficients.series_in``), i.e. its limit at θ = 0; for
    ``sim3_K2`` SO(3)'s D at θ = iλ, written with exponentials."""
    if name == "sim3_K2":
        d = definition("D").subs(THETA, sp.I * symbolic.LAM)
        return sp.simplify(d.rewrite(sp.exp))
    return symbolic.series_in(_LAMBDA_SOURCE[name], THETA, 0)[0]


@cache
def lambda_series(name: str, terms: int = LAMBDA_K_MAX) -> tuple[Fraction, ...]:
    """Exact Taylor coefficients in λ: f = Σ_j c_j λʲ, j < ``terms`` (the (0, j) coefficients of
    ``bivariate``; for ``sim3_K2`` D's series in θ with θ² → −λ²)."""
    if name == "sim3_K2":
        d = symbolic.taylor("D", terms - 1)
        out = [sp.Rational(c) * (sp.I ** j) for j, c in enumerate(d)]
        if any(not c.is_rational for c in out):
            raise ValueError("D(iλ) has a non-real Taylor coefficient: D is not even")
    else:
        coeffs = symbolic.bivariate(_LAMBDA_SOURCE[name], terms - 1)
        out = [sp.Rational(coeffs[(0, j)]) for j in range(terms)]
    return tuple(Fraction(int(c.p), int(c.q)) for c in out)


def lambda_exact(name: str, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """φ_k(−λ) at each (exactly taken) λ as a double-double (hi, lo), at a precision doubled
    until two evaluations agree to 2⁻¹¹⁰ relative (the closed form cancels near λ = 0)."""
    f = sp.lambdify(symbolic.LAM, lambda_definition(name), "mpmath")
    hi = np.empty(len(lam))
    lo = np.empty(len(lam))
    for i, x in enumerate(np.asarray(lam, np.float64)):
        if x == 0:
            hi[i], lo[i] = float(lambda_series(name)[0]), 0.0
            continue
        digits = 40 + 6 * max(0, math.ceil(-math.log10(abs(x))))
        with mpmath.workdps(digits):
            v = f(mpmath.mpf(float(x)))
        while True:
            digits *= 2
            with mpmath.workdps(digits):
                w = f(mpmath.mpf(float(x)))
                if abs(w - v) <= abs(w) * mpmath.mpf(2) ** -110:
                    break
            if digits > 4000:
                raise ArithmeticError(f"{name}({x!r}) does not settle by {digits} digits")
            v = w
        with mpmath.workdps(digits):
            hi[i] = float(w)
            lo[i] = float(w - mpmath.mpf(hi[i]))
    return hi, lo


def lambda_grid(dtype: str) -> np.ndarray:
    """λ values of ``dtype``, both signs: log-spaced |λ| from 1e-12 to ``LAMBDA_DOMAIN`` and
    ``LINEAR_POINTS`` evenly spaced over [0.05, LAMBDA_DOMAIN], sorted by |λ|."""
    top = numeric.LAMBDA_DOMAIN
    n = int(PER_DECADE * (math.log10(top) - math.log10(GRID_FROM))) + 1
    mag = np.concatenate([np.geomspace(GRID_FROM, top, n), np.linspace(0.05, top, LINEAR_POINTS)])
    lam = np.unique(np.concatenate([mag, -mag]).astype(dtype))
    return lam[np.argsort(np.abs(lam), kind="stable")]


def _lambda_closed(name: str, lam: np.ndarray, form: str) -> np.ndarray:
    with np.errstate(all="ignore"):
        return numeric.LAMBDA_FORMS[name][form](lam)


def _lambda_select(lam, hi, lo, name, dtype) -> tuple[str, int, float, float]:
    """(closed form, K, |λ| switch, max error) for ``lam`` sorted by |λ|: as ``_select``, with
    the series in λ and the switch on |λ|."""
    exact_series = lambda_series(name)
    series_errors = [
        _errors(numeric.horner(tuple(float(c) for c in exact_series[:k]), lam), hi, lo, dtype)
        for k in range(1, LAMBDA_K_MAX + 1)
    ]
    results = []
    for f, form in enumerate(numeric.LAMBDA_FORMS[name]):
        ce = _errors(_lambda_closed(name, lam, form), hi, lo, dtype)
        for k, se in enumerate(series_errors, start=1):
            results.append((form, f, k, *_best_for_order(se, ce)))
    least = min(r[3] for r in results)
    form, _, k, err, _, i0, i1 = min((r for r in results if r[3] <= least + TIE),
                                     key=lambda r: (r[1], r[2]))
    mag = np.abs(lam)
    lo_s = mag[max(i0, 0)] if i0 < len(mag) else mag[-1]
    hi_s = mag[min(i1, len(mag) - 1)]
    return form, k, math.sqrt(float(lo_s) * float(hi_s)), err


def lambda_piecewise_errors(name: str, dtype: str, lam: np.ndarray, switch: float, k: int,
                            hi: np.ndarray, lo: np.ndarray, form: str = "default") -> np.ndarray:
    """Errors in eps of the λ rule (form, switch, k) at ``lam``."""
    terms = tuple(float(c) for c in lambda_series(name)[:k])
    small = np.abs(lam) < np.asarray(switch, dtype)
    got = np.empty_like(lam)
    got[small] = numeric.horner(terms, lam[small])
    got[~small] = _lambda_closed(name, lam[~small], form)
    return _errors(got, hi, lo, dtype)


def _lambda_measurement_grid(name: str,
                             dtype: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(λ, hi, lo) that ``measure_lambda`` records the error on, sorted by |λ|."""
    lam = lambda_grid(dtype)
    hi, lo = lambda_exact(name, lam)
    _, _, switch, _ = _lambda_select(lam, hi, lo, name, dtype)
    around = np.geomspace(switch / 3, min(3 * switch, numeric.LAMBDA_DOMAIN), REFINE_POINTS // 2)
    extra = np.setdiff1d(np.unique(np.concatenate([around, -around]).astype(dtype)), lam)
    ehi, elo = lambda_exact(name, extra)
    lam_all = np.concatenate([lam, extra])
    order = np.argsort(np.abs(lam_all), kind="stable")
    return (lam_all[order], np.concatenate([hi, ehi])[order],
            np.concatenate([lo, elo])[order])


def measure_lambda(name: str, dtype: str) -> numeric.Rule:
    """The rule for the λ function ``name`` in ``dtype``: as ``measure``, on ``lambda_grid``
    refined around the chosen |λ| switch (both signs)."""
    lam_all, hi_all, lo_all = _lambda_measurement_grid(name, dtype)
    form, k, switch, _ = _lambda_select(lam_all, hi_all, lo_all, name, dtype)
    switch = _round2(switch)
    err = float(np.max(lambda_piecewise_errors(name, dtype, lam_all, switch, k, hi_all, lo_all,
                                               form)))
    return numeric.Rule(name, dtype, switch, k, lambda_series(name), err,
                        (float(np.min(lam_all)), float(np.max(lam_all))), form)


def measure_all_lambda(dtypes: Sequence[str] = DTYPES,
                       names: Sequence[str] = LAMBDA_ORDER) -> dict[tuple[str, str], numeric.Rule]:
    """Measure every λ rule, putting each in force before the ones evaluated through it."""
    out = {}
    for dtype in dtypes:
        for name in names:
            rule = measure_lambda(name, dtype)
            numeric.use_lambda(rule)
            out[(name, dtype)] = rule
    return out


# ------------------------------------------------- the table over several CPU dispatch levels

def error_here(rule: numeric.Rule) -> float:
    """The max error of ``rule`` as it stands (its switch, order and form), measured again in
    this process, on the grid ``measure`` or ``measure_lambda`` records its error on. Rules it
    is evaluated through must be in force (the table's, unless ``use`` says otherwise)."""
    name, dtype = rule.name, rule.dtype
    if name in LAMBDA_ORDER:
        lam, hi, lo = _lambda_measurement_grid(name, dtype)
        e = lambda_piecewise_errors(name, dtype, lam, rule.switch, rule.order, hi, lo, rule.form)
    else:
        theta, hi, lo = _measurement_grid(name, dtype)
        e = piecewise_errors(name, dtype, theta, rule.switch, rule.order, hi, lo, rule.form)
    return float(np.max(e))


def update_table(dtypes: Sequence[str] = DTYPES, names: Sequence[str] | None = None, *,
                 keep_larger: bool = False, path=numeric.TABLE_PATH
                 ) -> dict[tuple[str, str], tuple[float, float]]:
    """Measure the rules ``names`` (default all) in ``dtypes`` in this process and write them
    into the table at ``path``, every other rule left as it is; returns (old, new) max error
    per rule written.

    numpy's float64 loops (and whatever else the coefficients call) may round differently
    under another CPU dispatch level (AVX-512, AVX2, the x86-64-v2 baseline; numpy's
    ``NPY_DISABLE_CPU_FEATURES`` and glibc's ``GLIBC_TUNABLES=glibc.cpu.hwcaps=…`` select a
    lower one), so a claim should be the max over the levels it is to hold on. Without
    ``keep_larger`` each rule is chosen afresh (``measure_all``) and replaces the table's; with
    it the table's rule is kept as it stands and its max error becomes the larger of the
    claim and ``error_here``. Measure once at one level, then once with ``keep_larger`` under
    each other level: ``python -m verify.exemplary.switches --help``."""
    table = numeric.rules()
    theta_names = [n for n in ORDER if names is None or n in names]
    lambda_names = [n for n in LAMBDA_ORDER if names is None or n in names]
    if keep_larger:
        new = {}
        for dtype in dtypes:
            for name in theta_names + lambda_names:
                rule = table[(name, dtype)]
                new[(name, dtype)] = replace(rule, max_error=max(rule.max_error,
                                                                 error_here(rule)))
    else:
        new = measure_all(dtypes, theta_names, lambda_names)
    changes = {key: (table[key].max_error, rule.max_error) for key, rule in new.items()}
    table.update(new)
    write(table, path)
    numeric._load.cache_clear()
    return changes


def main(argv: Sequence[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m verify.exemplary.switches",
        description="Measure some rules of the switch table and write them into it (all "
        "others kept). To make each claim the max over CPU dispatch levels, run it once, then "
        "with --keep-larger under each other level, e.g. the x86-64-v2 baseline with "
        "NPY_DISABLE_CPU_FEATURES='X86_V3 AVX2 FMA3 F16C AVX X86_V4 AVX512F …' "
        "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F.")
    parser.add_argument("--dtype", choices=DTYPES, action="append",
                        help="only this dtype (repeatable; default both)")
    parser.add_argument("--name", choices=ORDER + LAMBDA_ORDER, action="append",
                        help="only this rule (repeatable; default all)")
    parser.add_argument("--keep-larger", action="store_true",
                        help="keep each rule as the table has it; its max error becomes the "
                        "larger of the table's and the one measured now")
    args = parser.parse_args(argv)
    changes = update_table(tuple(args.dtype or DTYPES), args.name, keep_larger=args.keep_larger)
    for (name, dtype), (old, new) in changes.items():
        print(f"{dtype:8s} {name:10s} max error {old:.3f} -> {new:.3f} eps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
