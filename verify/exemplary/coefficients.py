"""The scalar coefficient functions of the closed forms, in batched numpy, switch by table.

Each coefficient f(θ) is an even function of θ, named and defined as in
``reference.symbolic.coefficients``. Above its switch point θ_s it is evaluated by a closed form
written to avoid cancellation where one exists (B = ½ (sin(θ/2)/(θ/2))², never
(1 − cos θ)/θ²); below θ_s by its Taylor series in x = θ² (the exact rational coefficients of
``reference.symbolic.coefficients.taylor``), truncated to the order in the table and evaluated
by Horner. Switch points and orders are measured per dtype (``verify.exemplary.switches``),
stored in ``switch_table.json`` and read here; nothing is re-measured at run time.

The closed forms, in terms of each other (θ > 0; D and E have a pole at θ = 2π):

``A``    sin θ/θ                     ``B``    ½ (sin h/h)², h = θ/2
``C``    (θ − sin θ)/θ³              ``E``    h cos h/sin h = (θ/2) cot(θ/2)
``D``    (1 − E)/θ²                  ``Q00``  (4B − A)/2
``Q11``  (B − A/2)/θ²                ``Q21``  (3C − B)/(2θ²)

``FORMS`` lists further candidates (B = 2 sin²(θ/2)/θ², Q11 as its definition); the measurement
picks among them per dtype, and the table names the form it chose.

``evaluate_at(name, θ, δ)`` adds the first-order term f′(θ)δ, with δ the rounding error of θ:
the slopes below follow from the definitions by differentiation (checked symbolically in the
tests) and are used for θ ≥ ``SLOPE_FROM`` only, where they matter and do not cancel:
A′ = (cos θ − A)/θ, B′ = (A − 2B)/θ, C′ = (B − 3C)/θ, E′ = (E − 1/(2B))/θ,
D′ = −E′/θ² − 2D/θ, Q00′ = (4B′ − A′)/2, Q11′ = (B′ − A′/2)/θ² − 2Q11/θ,
Q21′ = (3C′ − B′)/(2θ²) − 2Q21/θ.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from verify.exemplary import _wide as wide

TABLE_PATH = Path(__file__).with_name("switch_table.json")

if TYPE_CHECKING:  # annotations only: the worker may run this under Python 3.8
    from collections.abc import Callable

    Closed = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Rule:
    """How one coefficient is evaluated in one dtype: series of ``order`` terms in θ² below
    ``switch``, the closed form ``form`` (a key of ``FORMS``) at and above it; ``max_error`` is
    the measured max relative error in eps over the measurement grid, which spans ``grid``."""

    name: str
    dtype: str
    switch: float
    order: int
    series: tuple[Fraction, ...]
    max_error: float
    grid: tuple[float, float]
    form: str = "default"

    @property
    def terms(self) -> tuple[float, ...]:
        """The series coefficients in use, as floats (rounded once from the exact values)."""
        return tuple(float(c) for c in self.series[: self.order])

    def to_dict(self) -> dict:
        return {
            "switch": self.switch, "order": self.order, "max_error_eps": self.max_error,
            "series": [f"{c.numerator}/{c.denominator}" for c in self.series],
            "grid": list(self.grid), "form": self.form,
        }


def _a(theta):
    return wide.sin(theta) / theta


def _b(theta):
    h = theta / 2
    s = wide.sin(h) / h
    return (s * s) / 2


def _c(theta):
    return (theta - wide.sin(theta)) / (theta * theta * theta)


def _e(theta):
    h = theta / 2
    return h * wide.cos(h) / wide.sin(h)


def _d(theta):
    return (1 - evaluate("E", theta)) / (theta * theta)


def _q00(theta):
    return (4 * evaluate("B", theta) - evaluate("A", theta)) / 2


def _q11(theta):
    return (evaluate("B", theta) - evaluate("A", theta) / 2) / (theta * theta)


def _q21(theta):
    return (3 * evaluate("C", theta) - evaluate("B", theta)) / (2 * theta * theta)


def _b_sin2(theta):
    s = wide.sin(theta / 2)
    return 2 * (s * s) / (theta * theta)


def _q11_direct(theta):
    t2 = theta * theta
    return ((1 - wide.cos(theta)) - theta * wide.sin(theta) / 2) / (t2 * t2)


FORMS: dict[str, dict[str, Closed]] = {
    "A": {"default": _a},
    "B": {"default": _b, "2sin²(θ/2)/θ²": _b_sin2},
    # (1 − A)/θ² rounds less as a coefficient (1.17 against 1.44 eps in float64) yet made
    # SO(3)'s J_l worse (2.2 against 2.0 eps in float32), so it is not offered
    "C": {"default": _c},
    "E": {"default": _e},
    "D": {"default": _d},
    "Q00": {"default": _q00},
    "Q11": {"default": _q11, "definition": _q11_direct},
    # the definition's form rounds less at its worst point in float32 (2.0 against 2.7 eps) but
    # more near θ = 2π, where it made SE(3)'s J_l worse (3.4 against 2.2 eps): not offered
    "Q21": {"default": _q21},
}
"""Candidate closed forms per coefficient, all exact rewritings of the definition (checked in
the tests); the measurement picks the one whose rounding is least and the table records it."""

CLOSED: dict[str, Closed] = {name: forms["default"] for name, forms in FORMS.items()}
"""The default closed form of each coefficient, valid for θ > 0 (and θ < 2π for D and E)."""

DOMAIN: dict[str, float] = {**{name: 2 * np.pi for name in CLOSED}, "D": 6.0, "E": 6.0}
"""The upper end of the θ range the switch is measured on (D and E have a pole at 2π)."""

SLOPE_FROM = 0.25
"""Below this θ the first-order correction f′δ is under 0.02 eps for every coefficient here."""


_SLOPE_DEPS: dict[str, tuple[str, ...]] = {
    "A": ("A", "B"), "B": ("A", "B"), "C": ("B", "C"), "E": ("B", "E"), "D": ("B", "E", "D"),
    "Q00": ("A", "B"), "Q11": ("A", "B", "Q11"), "Q21": ("A", "B", "C", "Q21"),
}


def _slopes(names, theta: np.ndarray, v: dict[str, np.ndarray],
            inv: np.ndarray) -> dict[str, np.ndarray]:
    """f′(θ) for each of ``names`` from the values ``v`` of the coefficients they need
    (``_SLOPE_DEPS``) and ``inv`` = 1/θ (0 where no slope is wanted, which keeps it finite)."""
    inv2 = inv * inv
    d: dict[str, np.ndarray] = {}

    def a1():
        if "A" not in d:
            d["A"] = ((1 - theta * theta * v["B"]) - v["A"]) * inv  # cos θ = 1 − θ²B
        return d["A"]

    def b1():
        if "B" not in d:
            d["B"] = (v["A"] - 2 * v["B"]) * inv
        return d["B"]

    def c1():
        if "C" not in d:
            d["C"] = (v["B"] - 3 * v["C"]) * inv
        return d["C"]

    def e1():
        if "E" not in d:
            d["E"] = (v["E"] - 1 / (2 * v["B"])) * inv
        return d["E"]

    rules = {
        "A": a1, "B": b1, "C": c1, "E": e1,
        "D": lambda: -e1() * inv2 - 2 * v["D"] * inv,
        "Q00": lambda: (4 * b1() - a1()) / 2,
        "Q11": lambda: (b1() - a1() / 2) * inv2 - 2 * v["Q11"] * inv,
        "Q21": lambda: (3 * c1() - b1()) * inv2 / 2 - 2 * v["Q21"] * inv,
    }
    return {n: rules[n]() for n in names}


def _values(names, theta: np.ndarray) -> dict[str, np.ndarray]:
    needed = set(names) | {d for n in names for d in _SLOPE_DEPS[n]}
    return {n: evaluate(n, theta) for n in sorted(needed)}


def slope(name: str, theta: np.ndarray) -> np.ndarray:
    """f′(θ) for θ ≥ SLOPE_FROM (see the module docstring)."""
    return _slopes((name,), theta, _values((name,), theta), 1 / theta)[name]


def evaluate_at(names, theta: np.ndarray, delta: np.ndarray) -> list[np.ndarray]:
    """f(θ + δ) ≈ f(θ) + f′(θ)δ for each name, δ the rounding error of θ (|δ| ≤ ulp(θ)/2);
    the slope term only for θ ≥ SLOPE_FROM."""
    v = _values(names, theta)
    big = theta >= SLOPE_FROM
    if not big.any():
        return [v[n] for n in names]
    # 1/θ and δ where big, 0 elsewhere (a product with the mask: no per-element branch)
    inv = np.divide(big, np.maximum(theta, SLOPE_FROM / 2))
    step = np.multiply(delta, big)
    slopes = _slopes(names, theta, v, inv)
    out = []
    for n in names:
        term = slopes[n]
        term *= step
        term += v[n]
        out.append(term)
    return out


def horner(coefficients, x: np.ndarray) -> np.ndarray:
    """Σ c_k x^k by Horner's rule, in the dtype of ``x``."""
    out = np.full_like(x, coefficients[-1])
    for c in coefficients[-2::-1]:
        out = out * x + c
    return out


@lru_cache(maxsize=1)
def _load() -> dict[tuple[str, str], Rule]:
    data = json.loads(TABLE_PATH.read_text(encoding="utf-8"))
    rules = {}
    for dtype, entries in data["rules"].items():
        for name, e in entries.items():
            series = tuple(Fraction(s) for s in e["series"])
            rules[(name, dtype)] = Rule(name, dtype, float(e["switch"]), int(e["order"]), series,
                                        float(e["max_error_eps"]), tuple(e["grid"]),
                                        e.get("form", "default"))
    return rules


def rules() -> dict[tuple[str, str], Rule]:
    """The measured table: (name, dtype) → Rule."""
    return dict(_load())


_ACTIVE: dict[tuple[str, str], tuple[tuple[float, ...], float, Closed]] = {}
"""Rules in force, (name, dtype) → (series terms, switch, closed form); filled from the table on
first use, or set by ``use`` while a new table is being measured."""


def use(rule: Rule) -> None:
    """Put ``rule`` in force for its (name, dtype) (the measurement does this in turn)."""
    _ACTIVE[(rule.name, rule.dtype)] = (rule.terms, rule.switch, FORMS[rule.name][rule.form])


def _rule(name: str, dtype: str) -> tuple[tuple[float, ...], float, Closed]:
    key = (name, dtype)
    if key not in _ACTIVE:
        try:
            rule = _load()[key]
        except KeyError:
            raise KeyError(f"no rule for coefficient {name!r} in {dtype} in {TABLE_PATH}; "
                           "regenerate it with `lieverify advise --remeasure --write`") from None
        use(rule)
    return _ACTIVE[key]


def evaluate(name: str, theta: np.ndarray) -> np.ndarray:
    """f(θ) for θ ≥ 0, in the dtype of ``theta``, by the rule in force."""
    series, switch, closed = _rule(name, theta.dtype.name)
    small = theta < switch
    count = np.count_nonzero(small)
    if count == small.size:
        return horner(series, theta * theta)
    if count == 0:
        return closed(theta)
    if count <= small.size // FEW:
        return _closed_then_series(series, closed, theta, small)
    # the series (a few products per term) at every point, the closed form picked out where it
    # applies: each boolean pick of a mixed mask costs about as much as a dozen products
    with np.errstate(over="ignore", invalid="ignore"):
        out = horner(series, theta * theta)
    big = ~small
    out[big] = closed(theta[big])
    return out


FEW = 8
"""Where at most 1/FEW of the points are below the switch, the closed form is evaluated at all
points and the few overwritten by the series (the same values): picking out the many above
the switch would copy them twice. Otherwise the series is evaluated at all points and
overwritten above the switch."""


def _closed_then_series(series, closed, theta: np.ndarray, small: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out = closed(theta)              # 0/0 at θ = 0, overwritten below
    ts = theta[small]
    out[small] = horner(series, ts * ts)
    return out


# ------------------------------------------------------------------ Sim(3): functions of λ alone

# Sim(3)'s W(θ, λ) = W_a I + W_b Φ + W_c Φ² is, on the line θ = 0, ((1 − e^−λ)/λ) I and its
# higher parts are the φ-functions of −λ (φ_k(z) = Σ_n zⁿ/(n + k)!):
#     W_a = φ₁(−λ),  W_b(0, λ) = φ₂(−λ),  W_c(0, λ) = φ₃(−λ)
# (``reference.symbolic.sim3.w_limits``). Their closed forms cancel as λ → 0, so below |λ|_s
# they are evaluated by their Taylor series in λ (not in λ²: they are not even), the exact
# rational coefficients of ``reference.symbolic.coefficients.bivariate`` on the line θ = 0.
# The rules share the table and ``Rule`` with the θ coefficients; ``switch`` is then a bound
# on |λ| and the series is in powers of λ.

def _phi1_neg(lam):
    return -wide.expm1(-lam) / lam


def _phi2_neg(lam):
    return (wide.expm1(-lam) + lam) / (lam * lam)


def _phi3_neg(lam):
    return -((wide.expm1(-lam) + lam) - lam * lam / 2) / (lam * lam * lam)


def _phi3_neg_recurrence(lam):
    return (0.5 - evaluate_lambda("sim3_phi2", lam)) / lam


def _k2(lam):
    # even in λ; with x = |λ|, q = e^−x: (h coth h − 1) = (h − 1 + q(h + 1))/(1 − q), h = x/2,
    # whose two terms have one sign from x = 2 up
    x = np.abs(lam)
    h = x / 2
    q = wide.exp(-x)
    return ((h - 1) + q * (h + 1)) / (-wide.expm1(-x) * (x * x))


def _k2_tanh(lam):
    h = lam / 2
    return (h / wide.tanh(h) - 1) / (lam * lam)


def _k2_from_phi(lam):
    p1, p2, p3 = (evaluate_lambda(n, lam) for n in ("sim3_phi1", "sim3_phi2", "sim3_phi3"))
    return (p2 - 2 * p3) / (2 * p1)


LAMBDA_FORMS: dict[str, dict[str, Closed]] = {
    "sim3_phi1": {"default": _phi1_neg},
    "sim3_phi2": {"default": _phi2_neg},
    "sim3_phi3": {"default": _phi3_neg, "(1/2 − φ₂(−λ))/λ": _phi3_neg_recurrence},
    "sim3_K2": {"default": _k2, "((λ/2) coth(λ/2) − 1)/λ²": _k2_tanh,
                "(φ₂ − 2φ₃)/(2φ₁)": _k2_from_phi},
}
"""Candidate closed forms of the λ functions (exact rewritings, checked in the tests).
``sim3_K2`` is D(iλ) = ((λ/2) coth(λ/2) − 1)/λ², the λ analogue of SO(3)'s D in W⁻¹."""

LAMBDA_NAMES = tuple(LAMBDA_FORMS)
"""Names of the λ rules in the table: φ₁(−λ), φ₂(−λ), φ₃(−λ), D(iλ) (measured in this order)."""

LAMBDA_DOMAIN = 20.0
"""|λ| up to which the λ rules are measured (the harness's ``lam_large`` reaches 20)."""


def use_lambda(rule: Rule) -> None:
    """Put a λ rule in force (the measurement does this in turn)."""
    _ACTIVE[(rule.name, rule.dtype)] = (rule.terms, rule.switch,
                                        LAMBDA_FORMS[rule.name][rule.form])


def _lambda_rule(name: str, dtype: str) -> tuple[tuple[float, ...], float, Closed]:
    key = (name, dtype)
    if key not in _ACTIVE:
        try:
            rule = _load()[key]
        except KeyError:
            raise KeyError(f"no rule for the λ function {name!r} in {dtype} in {TABLE_PATH}; "
                           "regenerate it with `lieverify advise --remeasure --write`") from None
        use_lambda(rule)
    return _ACTIVE[key]


def evaluate_lambda(name: str, lam: np.ndarray) -> np.ndarray:
    """φ_k(−λ) for any real λ (``name`` one of ``LAMBDA_NAMES``), in the dtype of ``lam``: the
    series Σ c_j λʲ by Horner where |λ| < switch, the closed form elsewhere."""
    series, switch, closed = _lambda_rule(name, lam.dtype.name)
    small = np.abs(lam) < switch
    if small.all():
        return horner(series, lam)
    out = np.empty_like(lam)
    out[small] = horner(series, lam[small])
    big = ~small
    with np.errstate(over="ignore"):
        out[big] = closed(lam[big])
    return out
