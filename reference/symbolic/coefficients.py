"""Scalar coefficient functions of the closed forms (A, B, C, D, …).

Each coefficient has a closed-form definition in θ (and λ for Sim(3)); its exact rational
Taylor coefficients, general term and singular points live here. Other layers refer to
coefficients by name only (``reference.symbolic.forms``).

Where the definitions come from: A, B, C, D are the seed note's; every other definition is
computed, not typed: it is a part (a, b, c of f(Φ) = aI + bΦ + cΦ², or a two-sided word
coefficient) of a generating function of ``reference.symbolic.reduction``, obtained by
Lagrange–Sylvester interpolation on the spectrum of Φ. ``reference.symbolic.derive`` proves
that the note's four agree with the derived parts and that every closed form agrees with its
series.

Families: ``so3`` (A, B, C, D, cos, E, the log and near-π ones), ``s3`` (quaternion),
``sim3_W`` (Sim(3)'s W and W⁻¹ in both matrix forms) are built at import;
``se3_Q`` (SE(3)'s Q block) and ``sim3_jl``/``sim3_jr`` (Sim(3)'s Jacobians, 17 each) are built on
first use and cached on disk (``reference.symbolic.diskcache``).

Exact series (``reference.symbolic.series``, exact arithmetic, no sympy.series):

``taylor(name, order) -> list[sympy.Rational]``
    coefficient of θ^k, k = 0..order, of a one-variable coefficient.
``series_in(name, var, order) -> list[sympy.Expr]``
    coefficients of var^k (var = THETA or LAM), exact functions of the other variable.
``bivariate(name, order) -> dict[(i, j), sympy.Rational]``
    rational coefficients of θ^i λ^j, i + j ≤ order, near (0, 0).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from reference.symbolic import diskcache, reduction
from reference.symbolic.reduction import LAM, THETA

K = reduction.K
"""Summation index of general terms: definition = Σ_{k≥0} general_term(k)."""
KP = sp.Symbol("k", integer=True, positive=True)
"""k ≥ 1 in periodic singular points (θ = 2πk)."""


@dataclass(frozen=True)
class Singularity:
    """``variable`` = ``point`` is a removable singularity (a limit exists) or a pole."""

    variable: sp.Symbol
    point: sp.Expr
    kind: str  # "removable" | "pole"
    where: str = ""  # e.g. "λ = 0" for a point of a two-variable function

    def __str__(self) -> str:
        extra = f", {self.where}" if self.where else ""
        return f"{self.variable} = {self.point}{extra} ({self.kind})"


@dataclass(frozen=True)
class Coefficient:
    name: str
    definition: sp.Expr
    variables: tuple[sp.Symbol, ...]
    description: str
    general_term: sp.Expr | None = None
    singularities: tuple[Singularity, ...] = ()
    family: str = "so3"


def _c(name: str, expr: sp.Expr, description: str, variables=(THETA,), *, term=None,
       singular=(), family="so3") -> Coefficient:
    return Coefficient(name, expr, tuple(variables), description, term, tuple(singular), family)


ZERO = Singularity(THETA, sp.Integer(0), "removable")
TWO_PI_K = Singularity(THETA, 2 * sp.pi * KP, "pole")
PI_K = Singularity(THETA, sp.pi * KP, "pole")
LAM_ZERO = Singularity(LAM, sp.Integer(0), "removable")
POLE_AT_ZERO = Singularity(THETA, sp.Integer(0), "pole")
SIM3_POLE = Singularity(THETA, 2 * sp.pi * KP, "pole", "λ = 0")

_A = sp.sin(THETA) / THETA
_B = (1 - sp.cos(THETA)) / THETA**2


def _pythagoras(expr: sp.Expr) -> sp.Expr:
    """Cancel with sin²θ = 1 − cos²θ (cheap, unlike simplify)."""
    return sp.factor(sp.cancel(expr.subs(sp.sin(THETA) ** 2, 1 - sp.cos(THETA) ** 2)))


def _so3() -> list[Coefficient]:
    exp_a, exp_b, exp_c = reduction.skew3_parts(reduction.EXP.closed)
    jli_a, jli_b, jli_c = reduction.skew3_parts(reduction.JL_INV.closed)
    t_exp = reduction.skew3_part_terms(reduction.EXP.term)
    t_jl = reduction.skew3_part_terms(reduction.JL.term)
    t_jli = reduction.skew3_part_terms(reduction.JL_INV.term)
    # R − Rᵀ = 2A Φ  ⇒  Φ = (R − Rᵀ)/(2A)
    log_r = sp.cancel(1 / (2 * exp_b))
    # R + Rᵀ = 2 cos θ I + 2B φφᵀ, φφᵀ = θ² uuᵀ  ⇒  uuᵀ = (R + Rᵀ)/(2θ²B) − cos θ/(θ²B) I
    cos_t = exp_a - THETA**2 * exp_c
    return [
        _c("A", _A, "sin θ/θ: the Φ coefficient of R", term=t_exp[1], singular=(ZERO,)),
        _c("B", _B, "(1 − cos θ)/θ²: the Φ² coefficient of R, the Φ coefficient of V",
           term=t_exp[2], singular=(ZERO,)),
        _c("C", (THETA - sp.sin(THETA)) / THETA**3, "(θ − sin θ)/θ³ = (1 − A)/θ²",
           term=t_jl[2], singular=(ZERO,)),
        _c("D", (1 - _A / (2 * _B)) / THETA**2, "(1 − A/(2B))/θ²: the Φ² coefficient of V⁻¹",
           term=t_jli[2], singular=(ZERO, TWO_PI_K)),
        _c("cos", cos_t, "cos θ = 1 − θ²B: the I coefficient of R = cos θ I + AΦ + B φφᵀ",
           term=reduction.skew2_part_terms(reduction.EXP.term)[0]),
        _c("E", _pythagoras(jli_a - THETA**2 * jli_c),
           "(θ/2) cot(θ/2) = 1 − θ²D: the I coefficient of J_l⁻¹ = E I − Φ/2 + D φφᵀ",
           term=(-1) ** K * sp.bernoulli(2 * K) * THETA ** (2 * K) / sp.factorial(2 * K),
           singular=(ZERO, TWO_PI_K)),
        _c("log_R", log_r, "θ/(2 sin θ) = 1/(2A): Φ = log_R · (R − Rᵀ)",
           singular=(ZERO, PI_K)),
        _c("near_pi_sym", sp.cancel(1 / (2 * THETA**2 * exp_c)),
           "1/(2(1 − cos θ)): uuᵀ = near_pi_sym (R + Rᵀ) + near_pi_I I",
           singular=(POLE_AT_ZERO, TWO_PI_K)),
        _c("near_pi_I", sp.cancel(-cos_t / (THETA**2 * exp_c)),
           "−cos θ/(1 − cos θ): the I coefficient of uuᵀ", singular=(POLE_AT_ZERO, TWO_PI_K)),
    ]


def _s3() -> list[Coefficient]:
    qw, qv = reduction.skew2_parts(reduction.HALF_EXP.closed)
    tw, tv = reduction.skew2_part_terms(reduction.HALF_EXP.term)
    return [
        _c("q_w", qw, "cos(θ/2): the scalar part of Exp(φ) = [cos(θ/2), (sin(θ/2)/θ) φ]",
           term=tw, family="s3"),
        _c("q_v", qv, "sin(θ/2)/θ: the vector part's factor", term=tv, singular=(ZERO,),
           family="s3"),
        _c("q_log", sp.cancel(1 / qv), "θ/sin(θ/2): Log(q) = q_log · v (v the vector part)",
           singular=(ZERO, TWO_PI_K), family="s3"),
    ]


SIM3_W_SOURCES: dict[str, sp.Expr] = {
    # [R t; 0 s⁻¹] = exp([Φ ρ; 0 −λ]):  t = Σ_{n≥1} (1/n!) Σ_{i+j=n−1} Φ^i (−λ)^j ρ
    "W": (sp.exp(reduction.X) - sp.exp(-LAM)) / (reduction.X + LAM),
    # [sR t; 0 1] = exp([Φ+λI ρ; 0 0]):  t = Σ_{n≥1} (Φ + λI)^(n−1)/n! ρ
    "sW": reduction.JL.closed.subs(reduction.X, reduction.X + LAM),
}
"""The generating functions g with t = g(Φ) ρ, one per Sim(3) matrix form."""


def _sim3_w() -> list[Coefficient]:
    out = [
        _c("exp_lam", sp.exp(LAM), "s = e^λ", (LAM,), family="sim3_W"),
        _c("exp_neg_lam", sp.exp(-LAM), "s⁻¹ = e^−λ", (LAM,), family="sim3_W"),
    ]
    for prefix, g in SIM3_W_SOURCES.items():
        form = "[R t; 0 s⁻¹]" if prefix == "W" else "[sR t; 0 1]"
        for inv, fn in (("", g), ("inv", 1 / g)):
            label = f"{prefix}{inv}"
            sing = (ZERO, LAM_ZERO) + ((SIM3_POLE,) if inv else ())
            for part, expr in zip("abc", reduction.skew3_parts(fn)):
                word = {"a": "I", "b": "Φ", "c": "Φ²"}[part]
                what = "W⁻¹" if inv else "W"
                out.append(_c(f"{label}_{part}", expr,
                              f"the {word} coefficient of {what}(θ, λ) in {form}",
                              (THETA, LAM), singular=sing, family="sim3_W"))
    return out


# ------------------------------------------------------------------------- lazily built families

SE3_Q_WORDS = {"Q00": (0, 0), "Q11": (1, 1), "Q21": (2, 1)}
"""The distinct coefficients of Q = Q00 P + C(ΦP + PΦ) + Q11(ΦPΦ + Φ²P + PΦ²)
+ Q21(Φ²PΦ + ΦPΦ²); ``derive`` proves the equalities that let them share names."""


def se3_q_parts() -> dict[tuple[int, int], sp.Expr]:
    """c_ab of Q = Σ Φ^i P Φ^j/(i+j+2)! (J_l's divided difference), Φ²PΦ² folded away."""
    return reduction.fold_phi2_p_phi2(reduction.two_sided_parts(reduction.JL.closed))


def _se3_q() -> list[Coefficient]:
    parts = se3_q_parts()
    what = {"Q00": "P", "Q11": "ΦPΦ, Φ²P and PΦ²", "Q21": "Φ²PΦ and ΦPΦ²"}
    return [_c(name, sp.simplify(parts[ab]), f"the {what[name]} coefficient of SE(3)'s Q",
               singular=(ZERO,), family="se3_Q") for name, ab in SE3_Q_WORDS.items()]


SIM3_JAC_PARTS = ("M", "Mi", "H")
"""Sim(3) J_l = [[J, 0, 0], [Q, M, −Hρ], [0, 0, 1]] with M = J_l(Φ + λI), H = h(Φ + λI);
Mi the parts of M⁻¹; Q = Σ (Φ+λI)^i P Φ^j/(i+j+2)! in words Φ^a P Φ^b (``SQab``)."""
SIM3_Q_WORDS = ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (2, 0), (2, 1))


def sim3_jac_names(side: str) -> list[str]:
    suffix = "" if side == "l" else "_r"
    names = [f"{p}_{x}{suffix}" for p in SIM3_JAC_PARTS for x in "abc"]
    return names + [f"SQ{a}{b}{suffix}" for a, b in SIM3_Q_WORDS]


def _sim3_jac(side: str) -> list[Coefficient]:
    lam = LAM if side == "l" else -LAM
    suffix = "" if side == "l" else "_r"
    family = f"sim3_j{side}"
    X = reduction.X
    sources = {"M": reduction.JL, "Mi": reduction.JL_INV, "H": reduction.H}
    out = []
    for part in SIM3_JAC_PARTS:
        g = sources[part].closed.subs(X, X + lam)
        sing = (ZERO, LAM_ZERO) + ((SIM3_POLE,) if part == "Mi" else ())
        for x, expr in zip("abc", reduction.skew3_parts(g)):
            out.append(_c(f"{part}_{x}{suffix}", expr,
                          f"{x}-part of {part}(Φ + {lam}·I) in Sim(3)'s J_{side}",
                          (THETA, LAM), singular=sing, family=family))
    q = reduction.fold_phi2_p_phi2(reduction.two_sided_parts(reduction.JL.closed, lam))
    for a, b in SIM3_Q_WORDS:
        out.append(_c(f"SQ{a}{b}{suffix}", q[(a, b)],
                      f"the Φ^{a} P Φ^{b} coefficient of Sim(3)'s Q in J_{side}",
                      (THETA, LAM), singular=(ZERO, LAM_ZERO), family=family))
    return out


FAMILY_VERSION = 1


@dataclass(frozen=True)
class _Family:
    name: str
    names: tuple[str, ...]
    build: Callable[[], list[Coefficient]]
    lazy: bool


def _cached_build(family: _Family) -> list[Coefficient]:
    payload = diskcache.load(f"coefficients-{family.name}", FAMILY_VERSION)
    if isinstance(payload, list):
        try:
            return [_decode(item) for item in payload]
        except Exception:  # a corrupt entry is rebuilt, never used
            pass
    built = family.build()
    diskcache.store(f"coefficients-{family.name}", FAMILY_VERSION, [_encode(c) for c in built])
    return built


def _encode(c: Coefficient) -> dict:
    s = diskcache.expr_to_json
    return {
        "name": c.name, "definition": s(c.definition), "variables": [s(v) for v in c.variables],
        "description": c.description,
        "general_term": None if c.general_term is None else s(c.general_term),
        "singularities": [[s(x.variable), s(x.point), x.kind, x.where] for x in c.singularities],
        "family": c.family,
    }


def _decode(d: dict) -> Coefficient:
    p = diskcache.expr_from_json
    return Coefficient(
        d["name"], p(d["definition"]), tuple(p(v) for v in d["variables"]), d["description"],
        None if d["general_term"] is None else p(d["general_term"]),
        tuple(Singularity(p(v), p(pt), kind, where) for v, pt, kind, where in d["singularities"]),
        d["family"],
    )


class Registry(Mapping):
    """name → Coefficient; lazy families are built (or read from the disk cache) on first use."""

    def __init__(self, families: list[_Family]):
        self._families = {f.name: f for f in families}
        self._family_of = {n: f.name for f in families for n in f.names}
        self._built: dict[str, Coefficient] = {}
        for f in families:
            if not f.lazy:
                self._add(f, f.build())

    def _add(self, family: _Family, coefficients: list[Coefficient]) -> None:
        got = [c.name for c in coefficients]
        if tuple(got) != family.names:
            raise RuntimeError(f"family {family.name} built {got}, declared {family.names}")
        self._built.update({c.name: c for c in coefficients})

    def __getitem__(self, name: str) -> Coefficient:
        if name not in self._built:
            family = self._families[self._family_of[name]]  # KeyError for unknown names
            self._add(family, _cached_build(family))
        return self._built[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._family_of)

    def __len__(self) -> int:
        return len(self._family_of)

    def forget_lazy(self) -> None:
        """Drop the lazily built families from memory (they are rebuilt or re-read on use)."""
        for f in self._families.values():
            if f.lazy:
                for n in f.names:
                    self._built.pop(n, None)

    def family(self, name: str) -> tuple[str, ...]:
        return self._families[name].names

    def families(self) -> tuple[str, ...]:
        return tuple(self._families)


COEFFICIENTS: Registry = Registry([
    _Family("so3", ("A", "B", "C", "D", "cos", "E", "log_R", "near_pi_sym", "near_pi_I"),
            _so3, lazy=False),
    _Family("s3", ("q_w", "q_v", "q_log"), _s3, lazy=False),
    _Family("sim3_W", ("exp_lam", "exp_neg_lam") + tuple(
        f"{p}{i}_{x}" for p in ("W", "sW") for i in ("", "inv") for x in "abc"),
        _sim3_w, lazy=False),
    _Family("se3_Q", tuple(SE3_Q_WORDS), _se3_q, lazy=True),
    _Family("sim3_jl", tuple(sim3_jac_names("l")), lambda: _sim3_jac("l"), lazy=True),
    _Family("sim3_jr", tuple(sim3_jac_names("r")), lambda: _sim3_jac("r"), lazy=True),
])


def coefficient(name: str) -> Coefficient:
    try:
        return COEFFICIENTS[name]
    except KeyError:
        raise KeyError(
            f"unknown coefficient {name!r}; known: {', '.join(COEFFICIENTS)}"
        ) from None


# ------------------------------------------------------------------------------ exact series


def _check_order(order: object) -> int:
    if isinstance(order, bool) or not isinstance(order, int) or order < 0:
        raise ValueError(f"order must be a non-negative integer, got {order!r}")
    return order


@lru_cache(maxsize=512)
def _taylor(name: str, order: int) -> tuple[sp.Rational, ...]:
    from reference.symbolic import series

    c = coefficient(name)
    if c.variables != (THETA,):
        raise ValueError(f"coefficient {name!r} depends on {c.variables}; use series_in/bivariate")
    return tuple(series.expand_rational(c.definition, THETA, order))


def taylor(name: str, order: int) -> list[sp.Rational]:
    """Exact rational coefficients of θ^k, k = 0..order, of the coefficient ``name``."""
    return list(_taylor(name, _check_order(order)))


@lru_cache(maxsize=512)
def _series_in(name: str, var: sp.Symbol, order: int) -> tuple[sp.Expr, ...]:
    from reference.symbolic import series

    c = coefficient(name)
    if var not in c.variables:
        raise ValueError(f"coefficient {name!r} does not depend on {var}")
    if c.variables == (var,):
        return tuple(series.expand_rational(c.definition, var, order))
    ring = series.LambdaField(LAM) if var == THETA else series.ThetaField(THETA)
    return tuple(ring.to_sympy(x) for x in series.expand(c.definition, var, order, ring))


def series_in(name: str, var: sp.Symbol, order: int) -> list[sp.Expr]:
    """Coefficients of var^k, k = 0..order, each an exact function of the other variable."""
    return list(_series_in(name, var, _check_order(order)))


def _series_source(name: str) -> tuple[str, object] | None:
    """How the exponential series gives ``name``'s bivariate series, or None (closed form)."""
    base, _, rest = name.partition("_")
    side = -1 if name.endswith("_r") else 1
    shifted = {"W": ("jl", 1, -1), "Winv": ("jl_inv", 1, 1), "sW": ("jl", 1, 0),
               "sWinv": ("jl_inv", 1, 0), "M": ("jl", side, 0), "Mi": ("jl_inv", side, 0),
               "H": ("h", side, 0)}
    if base in shifted and rest[:1] in ("a", "b", "c"):
        return "skew3", (*shifted[base], "abc".index(rest[0]))
    if name.startswith("SQ"):
        return "two_sided", (side, (int(name[2]), int(name[3])))
    return None


@lru_cache(maxsize=256)
def _bivariate(name: str, order: int) -> tuple[tuple[tuple[int, int], sp.Rational], ...]:
    from reference.symbolic import series

    c = coefficient(name)
    source = _series_source(name) if c.variables == (THETA, LAM) else None
    if source is None:
        got = series.expand_bivariate(c.definition, THETA, LAM, order)
    elif source[0] == "skew3":
        fname, sign, exp_sign, part = source[1]
        g = reduction.shifted_coefficient(fname, sign, exp_sign, order + 4)
        got = reduction.skew3_series(g, order)[part]
    else:
        sign, word = source[1]
        got = reduction.two_sided_series("jl", sign, order)[word]
    keys = [(i, k - i) for k in range(order + 1) for i in range(k + 1)]
    return tuple((key, sp.Rational(got.get(key, 0))) for key in keys)


def bivariate_closed(name: str, order: int) -> dict[tuple[int, int], sp.Rational]:
    """``bivariate`` computed from the closed form (slow for the big ones; for cross-checks)."""
    from reference.symbolic import series

    return series.expand_bivariate(coefficient(name).definition, THETA, LAM, order)


def bivariate(name: str, order: int) -> dict[tuple[int, int], sp.Rational]:
    """Rational coefficients of θ^i λ^j (i + j ≤ order) of a (θ, λ) coefficient near (0, 0).

    For the Sim(3) families they come from the exponential series reduced term by term
    (``reduction.skew3_series``, ``reduction.two_sided_series``), exact and fast; otherwise
    from the closed form (``series.expand_bivariate``). The tests check that both agree.
    """
    return dict(_bivariate(name, _check_order(order)))
