"""Matrix functions of a skew matrix, reduced to a few words by Cayley–Hamilton.

Every closed form of the groups is f(Φ) (or a two-sided f(Φ; P)) for a power series
f(x) = Σ fₙ xⁿ read off the exponential series:

``EXP``     Σ xⁿ/n!           exp: R = exp(Φ)
``JL``      Σ xⁿ/(n+1)!       J_l = Σ adⁿ/(n+1)! (and V, the ρ-part of exp)
``H``       Σ xⁿ/(n+2)!       the ρ-column of SE(2)'s and Sim(3)'s J_l
``JL_INV``  1/JL = Σ (−1)ⁿ Bₙ xⁿ/n!  (Bernoulli numbers, sympy's B₁ = +1/2 convention)

A 3×3 skew Φ = φ^ with θ = ‖φ‖ has the minimal polynomial x³ + θ²x (Φ³ = −θ²Φ), eigenvalues
0, ±iθ. So f(Φ) = a I + b Φ + c Φ² where, power by power (Φ^(2k+1) = (−θ²)^k Φ,
Φ^(2k+2) = (−θ²)^k Φ²),

    a = f₀,   b = Σ_k f_(2k+1) (−θ²)^k,   c = Σ_k f_(2k+2) (−θ²)^k,

and, interpolating f on the spectrum (Lagrange–Sylvester; f has real coefficients),

    a = f(0),   b = Im f(iθ)/θ,   c = (f(0) − Re f(iθ))/θ².

For a 2×2 generator (Φ = θJ, Φ² = −θ² I, eigenvalues ±iθ): f(Φ) = Re f(iθ) I + Im f(iθ)/θ Φ.

Two-sided sums Σ_{i,j} F_ij Φ^i P Φ^j (SE(3)'s Q block) are F(L, R)(P) with L, R left and right
multiplication by Φ, which commute and have the same minimal polynomial; the coefficient of
Φ^a P Φ^b is the tensor-product interpolation of F(x, y) on the 3 × 3 grid of eigenvalues.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import sympy as sp

from reference.symbolic.forms import Form, Term

THETA = sp.Symbol("theta", positive=True)
"""θ = ‖φ‖ (a norm: positive; signed angles of SO(2)/SE(2) live in the structural matrix θJ)."""
LAM = sp.Symbol("lambda", real=True)
"""λ = log s, the Sim(3) scale coordinate."""

X = sp.Symbol("x")
Y = sp.Symbol("y")
N = sp.Symbol("n", integer=True, nonnegative=True)
K = sp.Symbol("k", integer=True, nonnegative=True)


@dataclass(frozen=True)
class Generating:
    """f(x) = Σₙ term(n) xⁿ, with its closed form (``term`` None where there is no simple one)."""

    name: str
    closed: sp.Expr
    term: sp.Expr | None
    description: str

    def shifted(self, by: sp.Expr, name: str) -> Generating:
        """f(x + by): the function of Φ behind f(Φ + by·I)."""
        return Generating(name, self.closed.subs(X, X + by), None,
                          f"{self.description}, at x + {by}")

    def reciprocal(self, name: str) -> Generating:
        return Generating(name, 1 / self.closed, None, f"1/({self.description})")

    def reflected(self, name: str) -> Generating:
        """f(−x): the right Jacobians, J_r(ξ) = J_l(−ξ)."""
        term = None if self.term is None else (-1) ** N * self.term
        return Generating(name, self.closed.subs(X, -X), term, f"{self.description}, at −x")


EXP = Generating("exp", sp.exp(X), 1 / sp.factorial(N), "Σ xⁿ/n!")
JL = Generating("jl", (sp.exp(X) - 1) / X, 1 / sp.factorial(N + 1), "Σ xⁿ/(n+1)!")
H = Generating("h", (sp.exp(X) - 1 - X) / X**2, 1 / sp.factorial(N + 2), "Σ xⁿ/(n+2)!")
# x/(eˣ − 1) = Σ (−1)ⁿ Bₙ xⁿ/n! with sympy's bernoulli(1) = +1/2 (sympy ≥ 1.12)
JL_INV = Generating("jl_inv", X / (sp.exp(X) - 1), (-1) ** N * sp.bernoulli(N) / sp.factorial(N),
                    "1/Σ xⁿ/(n+1)! = Σ (−1)ⁿ Bₙ xⁿ/n!")
HALF_EXP = Generating("half_exp", sp.exp(X / 2), 1 / (2**N * sp.factorial(N)), "Σ (x/2)ⁿ/n!")
GENERATING = {g.name: g for g in (EXP, JL, H, JL_INV, HALF_EXP)}


def summation_closes(g: Generating) -> bool:
    """Does sympy's sum of Σ term(n) xⁿ give back the closed form? (the generating function)"""
    if g.term is None:
        return False
    total = sp.summation(g.term * X**N, (N, 0, sp.oo))
    if isinstance(total, sp.Sum) or total.has(sp.Sum):
        return False
    return sp.simplify(total - g.closed) == 0


def at_zero(f: sp.Expr, var: sp.Symbol = X) -> sp.Expr:
    value = f.subs(var, 0)
    if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        value = sp.limit(f, var, 0)
    return value


_T = sp.Symbol("T_half", real=True)
_E = sp.Symbol("E_lambda", positive=True)


def as_rational_function(expr: sp.Expr):
    """expr in Q(θ, T, λ, E) with T = tan(θ/2) (sin θ, cos θ rational in T) and E = e^λ.

    θ, tan(θ/2), λ and e^λ are algebraically independent, so an expression is identically 0
    exactly when its image here is 0: an exact, fast zero test (``is_identically_zero``).
    Raises ValueError for anything else (other arguments of sin/cos/exp, other functions).
    """
    def trig(f, a):
        if sp.expand(a - THETA) != 0:
            raise ValueError(f"{f.__name__}({a}) is not a function of θ")
        return 2 * _T / (1 + _T**2) if f is sp.sin else (1 - _T**2) / (1 + _T**2)

    def ex(a):
        n = sp.expand(a / LAM)
        if not n.is_integer:
            raise ValueError(f"exp({a}) is not a power of e^λ")
        return _E**n

    e = sp.sympify(expr)
    e = e.replace(sp.sin, lambda a: trig(sp.sin, a)).replace(sp.cos, lambda a: trig(sp.cos, a))
    e = e.replace(sp.exp, ex)
    try:
        return sp.QQ.frac_field(THETA, _T, LAM, _E).from_sympy(e)
    except Exception as exc:  # CoercionFailed and relatives
        raise ValueError(f"{expr} is not rational in θ, sin θ, cos θ, λ, e^λ") from exc


def is_identically_zero(expr: sp.Expr) -> bool | None:
    """True/False when ``as_rational_function`` applies, None when it does not."""
    try:
        return not as_rational_function(expr)
    except ValueError:
        return None


def _real_imag(f: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    return sp.expand_complex(f.subs(X, sp.I * THETA)).as_real_imag()


def skew3_parts(f: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(a, b, c) with f(Φ) = a I + b Φ + c Φ² for a 3×3 skew Φ, θ = ‖φ‖ (closed forms)."""
    a = at_zero(f)
    re, im = _real_imag(f)
    return a, im / THETA, (a - re) / THETA**2


def skew2_parts(f: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """(α, β) with f(Φ) = α I + β Φ for Φ = θJ, J the 2×2 generator."""
    re, im = _real_imag(f)
    return re, im / THETA


def skew3_part_terms(term: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """General terms (in k) of a, b, c from the general term fₙ: a is the k = 0 term only."""
    minus = (-1) ** K * THETA ** (2 * K)
    return (sp.Piecewise((term.subs(N, 0), sp.Eq(K, 0)), (0, True)),
            term.subs(N, 2 * K + 1) * minus, term.subs(N, 2 * K + 2) * minus)


def skew2_part_terms(term: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    minus = (-1) ** K * THETA ** (2 * K)
    return term.subs(N, 2 * K) * minus, term.subs(N, 2 * K + 1) * minus


# ----------------------------------------------------------------- two-sided: Σ Φ^i P Φ^j words


def divided_difference(g: sp.Expr) -> sp.Expr:
    """F(x, y) = (g(x) − g(y))/(x − y): Σₙ gₙ Σ_{i+j=n−1} x^i y^j, the two-sided sum of g."""
    return (g - g.subs(X, Y)) / (X - Y)


def _node_values(g: sp.Expr, nodes: list[sp.Expr], left_shift: sp.Expr) -> sp.Matrix:
    """F(μ_p + shift, μ_q) for F the divided difference of g; g′ on the diagonal of F."""
    dg = sp.diff(g, X)

    def value(u: sp.Expr, v: sp.Expr) -> sp.Expr:
        if sp.expand(u - v) == 0:
            w = dg.subs(X, u)
            return at_zero(dg.subs(X, X + u)) if w.has(sp.nan, sp.zoo) else w
        gu, gv = g.subs(X, u), g.subs(X, v)
        if gu.has(sp.nan, sp.zoo):
            gu = at_zero(g.subs(X, X + u))
        if gv.has(sp.nan, sp.zoo):
            gv = at_zero(g.subs(X, X + v))
        return (gu - gv) / (u - v)

    return sp.Matrix(3, 3, lambda p, q: value(nodes[p] + left_shift, nodes[q]))


def two_sided_parts(g: sp.Expr, left_shift: sp.Expr = 0) -> dict[tuple[int, int], sp.Expr]:
    """c_ab with Σₙ gₙ Σ_{i+j=n−1} (Φ+shift)^i P Φ^j = Σ_{a,b≤2} c_ab Φ^a P Φ^b (closed forms).

    Interpolation on the grid {0, iθ, −iθ}²: c = V⁻¹ F V⁻ᵀ with the Vandermonde V_pa = μ_p^a.
    """
    nodes = [sp.Integer(0), sp.I * THETA, -sp.I * THETA]
    V = sp.Matrix(3, 3, lambda p, a: nodes[p] ** a)
    Vinv = V.inv()
    F = _node_values(g, nodes, left_shift)
    C = Vinv * F * Vinv.T
    out = {}
    for a in range(3):
        for b in range(3):
            re, im = sp.expand_complex(C[a, b]).as_real_imag()
            if im != 0 and not is_identically_zero(im):
                raise ArithmeticError(f"two-sided coefficient ({a},{b}) is not real: {im}")
            out[(a, b)] = re
    return out


def fold_phi2_p_phi2(c: dict[tuple[int, int], sp.Expr]) -> dict[tuple[int, int], sp.Expr]:
    """Remove the word Φ²PΦ² = −θ²(Φ²P + PΦ²) − θ⁴P (see ``phi2_p_phi2_identity``)."""
    c = dict(c)
    c22 = c.pop((2, 2))
    c[(2, 0)] = c[(2, 0)] - THETA**2 * c22
    c[(0, 2)] = c[(0, 2)] - THETA**2 * c22
    c[(0, 0)] = c[(0, 0)] - THETA**4 * c22
    return c


Part = str | sp.Rational | None
"""A coefficient in a Form: a registered name, an exact rational, or None for zero."""


def skew_form(parts: tuple[Part, ...], phi: str = "Phi", tail: tuple[str, ...] = (),
              head: tuple[str, ...] = ()) -> Form:
    """Σ_k parts[k] · head·phi^k·tail: the Form of f(Φ) = a I + b Φ + c Φ² (or α I + β Φ)."""
    terms = []
    for k, c in enumerate(parts):
        if c is None or (not isinstance(c, str) and sp.Rational(c) == 0):
            continue
        word = head + (phi,) * k + tail
        terms.append(Term(c if isinstance(c, str) else sp.Rational(c), word))
    return Form(tuple(terms))


@dataclass(frozen=True)
class Derived:
    """One derived coefficient of a Form and the name (or rational) the Form uses for it.

    ``reference.symbolic.derive`` proves ``derived`` equal to the registered definition of
    ``used`` (or to the rational), and its series to the series of the general term.
    """

    group: str
    op: str
    word: str
    derived: sp.Expr
    used: Part


def parts_of(group: str, op: str, words: tuple[str, ...], derived: tuple[sp.Expr, ...],
             used: tuple[Part, ...]) -> list[Derived]:
    return [Derived(group, op, w, d, u) for w, d, u in zip(words, derived, used)]


SKEW3_WORDS = ("I", "Φ", "Φ²")
SKEW2_WORDS = ("I", "Φ")


def hat(v: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


@cache
def phi2_p_phi2_identity() -> bool:
    """Φ²PΦ² + θ²(Φ²P + PΦ²) + θ⁴P = 0 for Φ = φ^, P = ρ^, θ² = φᵀφ, checked symbolically.

    Why: Φ² = φφᵀ − θ²I and φᵀPφ = φ·(ρ × φ) = 0.
    """
    phi = sp.Matrix(sp.symbols("p1:4", real=True))
    rho = sp.Matrix(sp.symbols("r1:4", real=True))
    F, P = hat(phi), hat(rho)
    t2 = (phi.T * phi)[0]
    residual = F * F * P * F * F + t2 * (F * F * P + P * F * F) + t2**2 * P
    return residual.expand() == sp.zeros(3, 3)


@cache
def cubic_identity() -> bool:
    """Φ³ = −θ²Φ for Φ = φ^ (the power reduction), checked symbolically."""
    phi = sp.Matrix(sp.symbols("p1:4", real=True))
    F = hat(phi)
    return (F**3 + (phi.T * phi)[0] * F).expand() == sp.zeros(3, 3)




# ------------------------------------------- exact bivariate series from the exponential series
#
# The same reductions, done on the power series instead of the closed forms: the coefficient of
# θ^i λ^j of every Sim(3) coefficient as an exact rational, independent of the interpolation.

Bivariate = dict[tuple[int, int], Fraction]


@cache
def term_values(name: str, count: int) -> tuple[Fraction, ...]:
    """fₙ, n < count, of the generating function ``name`` as Fractions."""
    term = GENERATING[name].term
    out = []
    for n in range(count):
        v = sp.Rational(term.subs(N, n))
        out.append(Fraction(int(v.p), int(v.q)))
    return tuple(out)


def shifted_coefficient(name: str, sign: int, exp_sign: int, count: int):
    """g(n, m): coefficient of xⁿ λᵐ of e^(exp_sign·λ) f(x + sign·λ), f = GENERATING[name]."""
    f = term_values(name, count + 1)

    @cache
    def g(n: int, m: int) -> Fraction:
        total = Fraction(0)
        for j in range(m + 1):  # λ^j from f(x + sλ), λ^(m−j) from the exponential
            shifted = f[n + j] * math.comb(n + j, n) * sign**j if n + j < len(f) else None
            if shifted is None:
                raise ValueError("not enough terms")
            if exp_sign:
                e = Fraction(exp_sign ** (m - j), math.factorial(m - j))
            else:
                e = Fraction(1) if m == j else Fraction(0)
            total += shifted * e
        return total

    return g


def _reduce_power(r: int) -> tuple[int, int, int]:
    """Φ^r = sign · θ^deg · Φ^word (word 0, 1 or 2), from Φ³ = −θ²Φ."""
    if r == 0:
        return 0, 0, 1
    word = 1 if r % 2 else 2
    k = (r - word) // 2
    return word, 2 * k, (-1) ** k


def skew3_series(g, order: int) -> tuple[Bivariate, Bivariate, Bivariate]:
    """(a, b, c) of g(Φ) as exact θ^i λ^j coefficients, i + j ≤ order (g(n, m) as above)."""
    parts: tuple[Bivariate, Bivariate, Bivariate] = ({}, {}, {})
    for n in range(order + 3):
        word, deg, sign = _reduce_power(n)
        for m in range(order + 1 - deg):
            key = (deg, m)
            parts[word][key] = parts[word].get(key, Fraction(0)) + sign * g(n, m)
    return tuple({k: v for k, v in p.items() if k[0] + k[1] <= order} for p in parts)


def two_sided_series(name: str, sign: int, order: int) -> dict[tuple[int, int], Bivariate]:
    """c_ab of Σₙ fₙ Σ_{p+q=n−1} (Φ + sign·λ)^p P Φ^q as exact θ^i λ^j series, Φ²PΦ² folded."""
    f = term_values(name, order + 8)
    out: dict[tuple[int, int], Bivariate] = {(a, b): {} for a in range(3) for b in range(3)}
    for n in range(1, order + 6):
        for p in range(n):
            q = n - 1 - p
            wb, db, sb = _reduce_power(q)
            for r in range(p + 1):  # (Φ + sλ)^p = Σ C(p, r) Φ^r (sλ)^(p−r)
                wa, da, sa = _reduce_power(r)
                i, j = da + db, p - r
                if i + j > order + 4:
                    continue
                c = f[n] * math.comb(p, r) * sign ** (p - r) * sa * sb
                cell = out[(wa, wb)]
                cell[(i, j)] = cell.get((i, j), Fraction(0)) + c
    # Φ²PΦ² = −θ²(Φ²P + PΦ²) − θ⁴P
    c22 = out.pop((2, 2))
    for (i, j), v in c22.items():
        for word, shift in (((2, 0), 2), ((0, 2), 2), ((0, 0), 4)):
            cell = out[word]
            cell[(i + shift, j)] = cell.get((i + shift, j), Fraction(0)) - v
    return {w: {k: v for k, v in s.items() if k[0] + k[1] <= order} for w, s in out.items()}
