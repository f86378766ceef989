"""Exact truncated power series: Taylor coefficients of the closed forms without sympy.series.

A ``Series`` is Σ_{i<n} c_i x^(v+i) + O(x^(v+n)) over an exact coefficient ring: ``QQ`` (Python
``Fraction``) for one-variable coefficients, or a field of rational functions in the other
variable for the two-variable (θ, λ) coefficients of Sim(3):

``LambdaField``  coefficients in Q(λ, E) with E standing for e^λ (transcendental over Q(λ)), so
                 a θ-series of a Sim(3) coefficient has exact functions of λ as coefficients and
                 zero-testing is exact;
``ThetaField``   coefficients in Q(θ, T) with T = tan(θ/2), so sin θ = 2T/(1 + T²) and
                 cos θ = (1 − T²)/(1 + T²) are rational and zero-testing is again exact.

``expand(expr, var, order, ring)`` walks a sympy expression (+, ×, integer powers, exp, sin, cos,
tan, cot; anything free of ``var`` goes to the ring) with exact series arithmetic, raising the
working precision until the requested order is reached. A negative power left in the result is
a pole, reported as ``SingularError``; a removable singularity (sin θ/θ at 0) is fine.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import sympy as sp


class SingularError(ValueError):
    """The expression has a pole (not a removable singularity) at the expansion point."""


class UnsupportedError(ValueError):
    """The expression uses a function or constant the series arithmetic does not handle."""


class _PrecisionError(ArithmeticError):
    """A series was zero to the working precision where a unit was needed; retry with more."""


# ---------------------------------------------------------------------------- coefficient rings


class QQ:
    """Exact rationals (``Fraction``); the only constants allowed inside exp/sin/cos are 0."""

    zero = Fraction(0)
    one = Fraction(1)

    def convert(self, expr: sp.Expr) -> Fraction:
        expr = sp.sympify(expr)
        if not expr.is_Rational:
            raise UnsupportedError(f"{expr} is not a rational number")
        return Fraction(int(expr.p), int(expr.q))

    @staticmethod
    def is_zero(c: Any) -> bool:
        return c == 0

    def exp_const(self, c: Fraction) -> Fraction:
        return self._at_zero(c, Fraction(1), "exp")

    def sin_const(self, c: Fraction) -> Fraction:
        return self._at_zero(c, Fraction(0), "sin")

    def cos_const(self, c: Fraction) -> Fraction:
        return self._at_zero(c, Fraction(1), "cos")

    @staticmethod
    def _at_zero(c: Fraction, value: Fraction, name: str) -> Fraction:
        if c != 0:
            raise UnsupportedError(f"{name}({c}) is not rational")
        return value

    @staticmethod
    def to_sympy(c: Fraction) -> sp.Rational:
        return sp.Rational(c.numerator, c.denominator)


class _FieldRing:
    """Rational functions over Q in two generators (a sympy polys fraction field)."""

    def __init__(self, gens: tuple[sp.Symbol, sp.Symbol]):
        self.field = sp.QQ.frac_field(*gens)
        self.zero = self.field.zero
        self.one = self.field.one

    def is_zero(self, c: Any) -> bool:
        return not c

    def _from(self, expr: sp.Expr) -> Any:
        try:
            return self.field.from_sympy(sp.sympify(expr))
        except Exception as exc:  # sympy raises CoercionFailed and relatives
            raise UnsupportedError(f"{expr} is not a rational function of {self.field}") from exc

    def exp_const(self, c: Any) -> Any:
        if not c:
            return self.one
        raise UnsupportedError(f"exp({self.field.to_sympy(c)}) is not in {self.field}")

    def sin_const(self, c: Any) -> Any:
        raise UnsupportedError(f"sin({self.field.to_sympy(c)}) is not in {self.field}")

    def cos_const(self, c: Any) -> Any:
        raise UnsupportedError(f"cos({self.field.to_sympy(c)}) is not in {self.field}")


E_SYM = sp.Symbol("E_lambda", positive=True)
T_SYM = sp.Symbol("T_half", real=True)


class LambdaField(_FieldRing):
    """Q(λ, E), E = e^λ: coefficients of θ-series of the Sim(3) coefficients."""

    def __init__(self, lam: sp.Symbol):
        super().__init__((lam, E_SYM))
        self.lam = lam

    def _exp_to_E(self, arg: sp.Expr) -> sp.Expr:
        n = sp.simplify(arg / self.lam)
        if not n.is_integer:
            raise UnsupportedError(f"exp({arg}) is not a power of exp({self.lam})")
        return E_SYM**n

    def convert(self, expr: sp.Expr) -> Any:
        return self._from(sp.sympify(expr).replace(sp.exp, self._exp_to_E))

    def exp_const(self, c: Any) -> Any:
        return self.convert(sp.exp(self.field.to_sympy(c))) if c else self.one

    def to_sympy(self, c: Any) -> sp.Expr:
        return sp.factor(self.field.to_sympy(c)).subs(E_SYM, sp.exp(self.lam))


class ThetaField(_FieldRing):
    """Q(θ, T), T = tan(θ/2): coefficients of λ-series of the Sim(3) coefficients."""

    def __init__(self, theta: sp.Symbol):
        super().__init__((theta, T_SYM))
        self.theta = theta
        self._sin = 2 * T_SYM / (1 + T_SYM**2)
        self._cos = (1 - T_SYM**2) / (1 + T_SYM**2)

    def _trig(self, f: type, arg: sp.Expr) -> sp.Expr:
        if sp.simplify(arg - self.theta) != 0:
            raise UnsupportedError(f"{f.__name__}({arg}): only sin θ, cos θ are in Q(θ, tan θ/2)")
        return self._sin if f is sp.sin else self._cos

    def convert(self, expr: sp.Expr) -> Any:
        expr = sp.sympify(expr)
        expr = expr.replace(sp.sin, lambda a: self._trig(sp.sin, a))
        expr = expr.replace(sp.cos, lambda a: self._trig(sp.cos, a))
        return self._from(expr)

    def to_sympy(self, c: Any) -> sp.Expr:
        return sp.factor(self.field.to_sympy(c)).subs(T_SYM, sp.tan(self.theta / 2))


class PairField(_FieldRing):
    """Q(u, w): coefficients of the t-series of f(t·u, t·w) (bivariate series by total degree).

    The coefficient of t^k is the homogeneous degree-k part Σ_{i+j=k} c_ij u^i w^j of the
    Taylor series of f at (0, 0), exactly.
    """

    def __init__(self, u: sp.Symbol, w: sp.Symbol):
        super().__init__((u, w))
        self.gens = (u, w)

    def convert(self, expr: sp.Expr) -> Any:
        return self._from(expr)

    def monomials(self, c: Any) -> dict[tuple[int, int], sp.Rational]:
        num, den = self.field.to_sympy(c).as_numer_denom()
        if den.free_symbols:
            raise SingularError(f"{num}/{den}: not a polynomial (singular at the origin)")
        poly = sp.Poly(num / den, *self.gens)
        return {m: sp.Rational(v) for m, v in zip(poly.monoms(), poly.coeffs())}


# ---------------------------------------------------------------------------------- the series


@dataclass(frozen=True)
class Series:
    """Σ_i coef[i] x^(val+i) + O(x^(val+len(coef))) over ``ring``."""

    ring: Any
    val: int
    coef: tuple[Any, ...]

    @property
    def prec(self) -> int:
        """Absolute precision: the series is known modulo x^prec."""
        return self.val + len(self.coef)

    @classmethod
    def constant(cls, ring: Any, c: Any, prec: int) -> Series:
        if prec <= 0:
            return cls(ring, prec, ())
        return cls(ring, 0, (c,) + (ring.zero,) * (prec - 1))

    @classmethod
    def variable(cls, ring: Any, prec: int) -> Series:
        return cls(ring, 1, (ring.one,) + (ring.zero,) * max(prec - 2, 0))

    def normalized(self) -> Series:
        coef = list(self.coef)
        val = self.val
        while coef and self.ring.is_zero(coef[0]):
            coef.pop(0)
            val += 1
        return Series(self.ring, val, tuple(coef))

    def coefficient(self, k: int) -> Any:
        if k >= self.prec:
            raise _PrecisionError(k)
        i = k - self.val
        return self.coef[i] if i >= 0 else self.ring.zero

    def __add__(self, other: Series) -> Series:
        val = min(self.val, other.val)
        prec = min(self.prec, other.prec)
        coef = tuple(self.coefficient(k) + other.coefficient(k) for k in range(val, prec))
        return Series(self.ring, val, coef)

    def __neg__(self) -> Series:
        return Series(self.ring, self.val, tuple(-c for c in self.coef))

    def __sub__(self, other: Series) -> Series:
        return self + (-other)

    def __mul__(self, other: Series) -> Series:
        a, b = self.normalized(), other.normalized()
        n = min(len(a.coef), len(b.coef))
        zero = self.ring.zero
        coef = []
        for k in range(n):
            s = zero
            for i in range(k + 1):
                s = s + a.coef[i] * b.coef[k - i]
            coef.append(s)
        return Series(self.ring, a.val + b.val, tuple(coef))

    def inverse(self) -> Series:
        a = self.normalized()
        if not a.coef:
            raise _PrecisionError("division by a series that is zero to the working precision")
        inv0 = self.ring.one / a.coef[0]
        out = [inv0]
        for k in range(1, len(a.coef)):
            s = self.ring.zero
            for i in range(1, k + 1):
                s = s + a.coef[i] * out[k - i]
            out.append(-s * inv0)
        return Series(self.ring, -a.val, tuple(out))

    def __pow__(self, n: int) -> Series:
        if n < 0:
            return self.inverse() ** (-n)
        result = Series.constant(self.ring, self.ring.one, max(len(self.normalized().coef), 1))
        base = self
        while n:
            if n & 1:
                result = result * base
            base = base * base
            n >>= 1
        return result

    def _split_constant(self, name: str) -> tuple[Any, Series]:
        """(constant term, the rest with zero constant term); poles are an error."""
        a = self.normalized()
        if a.val < 0:
            raise SingularError(f"{name} of a series with a pole")
        c0 = a.coefficient(0) if a.prec > 0 else self.ring.zero
        rest = [a.coefficient(k) for k in range(a.prec)]
        if rest:
            rest[0] = self.ring.zero
        return c0, Series(self.ring, 0, tuple(rest))

    def exp(self) -> Series:
        c0, s = self._split_constant("exp")
        out = [self.ring.one]
        for k in range(1, len(s.coef)):
            acc = self.ring.zero
            for j in range(1, k + 1):
                acc = acc + j * s.coef[j] * out[k - j]
            out.append(acc / k)
        e0 = self.ring.exp_const(c0)
        return Series(self.ring, 0, tuple(e0 * c for c in out))

    def sincos(self) -> tuple[Series, Series]:
        c0, s = self._split_constant("sin/cos")
        sn, cs = [self.ring.zero], [self.ring.one]
        for k in range(1, len(s.coef)):
            a = b = self.ring.zero
            for j in range(1, k + 1):
                a = a + j * s.coef[j] * cs[k - j]
                b = b + j * s.coef[j] * sn[k - j]
            sn.append(a / k)
            cs.append(-b / k)
        S = Series(self.ring, 0, tuple(sn))
        C = Series(self.ring, 0, tuple(cs))
        if self.ring.is_zero(c0):
            return S, C
        s0, k0 = self.ring.sin_const(c0), self.ring.cos_const(c0)
        n = len(s.coef)
        s0s, k0s = Series.constant(self.ring, s0, n), Series.constant(self.ring, k0, n)
        return s0s * C + k0s * S, k0s * C - s0s * S


# -------------------------------------------------------------------------- expression → series


def _walk(expr: sp.Expr, var: sp.Symbol, prec: int, ring: Any) -> Series:
    if not expr.has(var):
        return Series.constant(ring, ring.convert(expr), prec)
    if expr == var:
        return Series.variable(ring, prec)
    if expr.is_Add:
        parts = [_walk(a, var, prec, ring) for a in expr.args]
        total = parts[0]
        for p in parts[1:]:
            total = total + p
        return total
    if expr.is_Mul:
        parts = [_walk(a, var, prec, ring) for a in expr.args]
        total = parts[0]
        for p in parts[1:]:
            total = total * p
        return total
    if expr.is_Pow:
        base, e = expr.args
        if not e.is_Integer:
            raise UnsupportedError(f"non-integer power in {expr}")
        return _walk(base, var, prec, ring) ** int(e)
    if isinstance(expr, sp.exp):
        return _walk(expr.args[0], var, prec, ring).exp()
    if isinstance(expr, (sp.sin, sp.cos, sp.tan, sp.cot)):
        s, c = _walk(expr.args[0], var, prec, ring).sincos()
        if isinstance(expr, sp.sin):
            return s
        if isinstance(expr, sp.cos):
            return c
        return s * c.inverse() if isinstance(expr, sp.tan) else c * s.inverse()
    raise UnsupportedError(f"no exact series for {expr.func.__name__} in {expr}")


def expand(expr: sp.Expr, var: sp.Symbol, order: int, ring: Any | None = None) -> list[Any]:
    """Coefficients of var^k, k = 0..order, of ``expr`` at var = 0 (exact, in ``ring``)."""
    ring = QQ() if ring is None else ring
    extra = 4
    for _ in range(12):
        try:
            s = _walk(sp.sympify(expr), var, order + 1 + extra, ring).normalized()
        except _PrecisionError:
            extra = 2 * extra + 4
            continue
        if s.val < 0 and s.prec > s.val:
            raise SingularError(f"{expr} has a pole of order {-s.val} at {var} = 0")
        if s.prec > order:
            return [s.coefficient(k) for k in range(order + 1)]
        extra += order + 1 - s.prec + 2
    raise _PrecisionError(f"could not reach order {order} for {expr}")


def expand_bivariate(expr: sp.Expr, x: sp.Symbol, y: sp.Symbol, order: int
                     ) -> dict[tuple[int, int], sp.Rational]:
    """Rational Taylor coefficients of x^i y^j, i + j ≤ order, of ``expr`` at (0, 0)."""
    u, w, t = sp.Symbol("u_", positive=True), sp.Symbol("w_", real=True), sp.Symbol("t_")
    ring = PairField(u, w)
    scaled = sp.sympify(expr).subs({x: t * u, y: t * w}, simultaneous=True)
    out = {}
    for k, c in enumerate(expand(scaled, t, order, ring)):
        mono = ring.monomials(c)
        for i in range(k + 1):
            out[(i, k - i)] = mono.get((i, k - i), sp.Integer(0))
    return out


def expand_rational(expr: sp.Expr, var: sp.Symbol, order: int) -> list[sp.Rational]:
    """``expand`` over Q, returned as sympy Rationals."""
    return [QQ.to_sympy(c) for c in expand(expr, var, order, QQ())]
