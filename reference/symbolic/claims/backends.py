"""Backends: sympy for proofs, mpmath (50 digits) for the numeric checks.

Numerically, matrix exp and log are ``mpmath.expm`` and ``mpmath.logm`` of the matrix itself and
the pure-quaternion exp is expm of its 4×4 left-multiplication matrix — independent of any
closed form. Symbolically, ``exp`` of a 3×3 skew matrix is the derived closed form
``reference.symbolic.so3.FORMS["exp"]`` (when that module exists); exp of a block matrix
[[X, Y], [0, Z]] with X 3×3 skew and Z diagonal has diagonal blocks e^X and e^Z, and for Z = 0
the corner J_l(X) Y from the derived ``so3.FORMS["jl"]`` (the powers of such a matrix are
[[Xⁿ, Xⁿ⁻¹Y], [0, 0]]), otherwise a corner of unknowns; the pure-quaternion exp is the derived
``reference.symbolic.s3.FORMS["exp"]``. Where no symbolic form is available, :class:`NoSymbolic`
is raised and the checker falls back to numbers.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import mpmath
import sympy as sp

from reference.symbolic import coefficients as coeffs
from reference.symbolic.claims.functions import Backend, NoSymbolic, qmul_list


class SympyBackend(Backend):
    symbolic = True

    def __init__(self) -> None:
        self.used: set[str] = set()  # derived closed forms this evaluation relied on

    def number(self, value: Fraction) -> sp.Expr:
        return sp.Rational(value.numerator, value.denominator)

    def matrix(self, rows: list[list[Any]]) -> sp.Matrix:
        return sp.Matrix(rows)

    def is_matrix(self, x: Any) -> bool:
        return isinstance(x, sp.MatrixBase)

    def elementary(self, name: str, x: Any) -> sp.Expr:
        if name == "sqrt":
            return _sqrt(x)
        return {"abs": sp.Abs}.get(name, getattr(sp, name))(x)

    def expm(self, m: sp.Matrix) -> sp.Matrix:
        if m.shape == (1, 1):
            return sp.Matrix([[sp.exp(m[0, 0])]])
        if m.is_diagonal():
            return sp.diag(*[sp.exp(m[i, i]) for i in range(m.rows)])
        if m.shape == (3, 3) and _is_skew(m):
            self.used.add("so3.FORMS['exp']")
            return so3_exp_symbolic(m)
        triangular = m.rows > 3 and m[3:, :3].is_zero_matrix and m[3:, 3:].is_diagonal()
        if triangular and _is_skew(m[:3, :3]):
            x, y, z = m[:3, :3], m[:3, 3:], m[3:, 3:]
            self.used.add("so3.FORMS['exp']")
            if z.is_zero_matrix:
                # [[X, Y], [0, 0]]ⁿ = [[Xⁿ, Xⁿ⁻¹Y], [0, 0]], so exp = [[e^X, J_l(X) Y], [0, I]].
                self.used.add("so3.FORMS['jl']")
                corner = so3_form_symbolic("jl", x) * y
            else:
                # The diagonal blocks of exp of a block-triangular matrix are e^X and e^Z; the
                # corner is left as unknowns, so only claims that do not depend on it can be
                # proven (anything proven with free unknowns holds for the true corner).
                corner = sp.Matrix(3, y.cols, lambda i, j: sp.Dummy(f"corner{i}{j}"))
            top = so3_exp_symbolic(x).row_join(corner)
            bottom = sp.zeros(m.rows - 3, 3).row_join(self.expm(z))
            return top.col_join(bottom)
        raise NoSymbolic(f"no symbolic exp of this {m.rows}×{m.cols} matrix")

    def logm(self, m: sp.Matrix) -> sp.Matrix:
        raise NoSymbolic("no symbolic matrix log")

    def inv(self, m: Any) -> Any:
        if not self.is_matrix(m):
            return 1 / m
        return m.inv(method="ADJ").applyfunc(sp.cancel)

    def det(self, m: sp.Matrix) -> sp.Expr:
        return m.det(method="berkowitz")

    def pi(self) -> sp.Expr:
        return sp.pi

    def coefficient(self, name: str, args: list[Any]) -> sp.Expr:
        c = coeffs.COEFFICIENTS[name]
        return c.definition.subs(dict(zip(c.variables, args)), simultaneous=True)

    def qexp(self, v: sp.Matrix) -> sp.Matrix:
        self.used.add("s3.FORMS['exp']")
        return s3_exp_symbolic(v)


def _sqrt(x: sp.Expr) -> sp.Expr:
    """√x, expanded and factored first: ‖r·u‖² = r²(uₓ² + u_y² + 1 − uₓ² − u_y²) must read r²
    and (θ + x)² must be seen as a square, so that norms come out as r, θ + x."""
    x = sp.expand(x)
    if x.is_Add and sp.count_ops(x) < 200:
        x = sp.factor(x)
    return sp.sqrt(x)


def _is_skew(m: sp.Matrix) -> bool:
    return (m + m.T).applyfunc(sp.expand).is_zero_matrix


def _derived_form(module: str, key: str) -> Any:
    try:
        return importlib.import_module(f"reference.symbolic.{module}").FORMS[key]
    except Exception as exc:  # a missing or broken module only costs the symbolic route
        raise NoSymbolic(f"reference.symbolic.{module}.FORMS[{key!r}] is not available "
                         f"({type(exc).__name__})") from None


def _theta_values(form: Any, theta: sp.Expr) -> dict[str, sp.Expr]:
    return {name: coeffs.COEFFICIENTS[name].definition.subs(coeffs.THETA, theta)
            for name in form.coefficient_names()}


def so3_form_symbolic(key: str, phi_hat: sp.Matrix) -> sp.Matrix:
    """A derived SO(3) closed form (exp, jl, …) at Φ = ``phi_hat``, if it has been derived."""
    from reference.symbolic.forms import evaluate_sympy

    form = _derived_form("so3", key)
    v = [phi_hat[2, 1], phi_hat[0, 2], phi_hat[1, 0]]
    theta = _sqrt(sum(x**2 for x in v))
    phiphi = sp.Matrix(v) * sp.Matrix(v).T
    matrices = {"Phi": phi_hat, "PhiT": phi_hat.T, "phiphiT": phiphi}
    return evaluate_sympy(form, _theta_values(form, theta), matrices, 3)


def so3_exp_symbolic(phi_hat: sp.Matrix) -> sp.Matrix:
    """exp of a 3×3 skew matrix from the derived closed form, if it has been derived."""
    return so3_form_symbolic("exp", phi_hat)


def s3_exp_symbolic(v: sp.Matrix) -> sp.Matrix:
    """exp of the pure quaternion [0, v] = Exp_S³(φ) at φ = 2v, from the derived S³ form."""
    from reference.symbolic.forms import evaluate_sympy

    form = _derived_form("s3", "exp")
    phi = 2 * v
    theta = _sqrt(sum(x**2 for x in phi))
    values = _theta_values(form, theta)
    parts = [evaluate_sympy(row[0], values, {"phi": phi}, 1) for row in form.rows]
    return parts[0].col_join(parts[1])


class MpmathBackend(Backend):
    symbolic = False

    def __init__(self, ctx: Any):
        self.ctx = ctx

    def number(self, value: Fraction) -> Any:
        return self.ctx.mpf(value.numerator) / value.denominator

    def matrix(self, rows: list[list[Any]]) -> Any:
        return self.ctx.matrix(rows)

    def is_matrix(self, x: Any) -> bool:
        return isinstance(x, self.ctx.matrix)

    def elementary(self, name: str, x: Any) -> Any:
        fn = getattr(self.ctx, {"abs": "fabs"}.get(name, name))
        if name in ("sqrt", "log", "asin", "acos") and not isinstance(x, mpmath.mpc):
            # Keep real inputs real: a negative sqrt argument is a domain error, not a mpc.
            if x < 0 or (name in ("asin", "acos") and abs(x) > 1):
                raise ZeroDivisionError(f"{name} of {mpmath.nstr(x, 8)} is outside its domain")
        return fn(x)

    def expm(self, m: Any) -> Any:
        return self.ctx.expm(m)

    def logm(self, m: Any) -> Any:
        out = self.ctx.logm(m)
        # logm returns complex entries with zero imaginary parts for real input.
        return self.ctx.matrix([[_realify(self.ctx, out[i, j]) for j in range(out.cols)]
                                for i in range(out.rows)])

    def inv(self, m: Any) -> Any:
        return self.ctx.inverse(m) if self.is_matrix(m) else 1 / m

    def det(self, m: Any) -> Any:
        return self.ctx.det(m)

    def pi(self) -> Any:
        return +self.ctx.pi

    def coefficient(self, name: str, args: list[Any]) -> Any:
        return _mp_coefficient(name)(*args)

    def qexp(self, v: Any) -> Any:
        # Left multiplication by [0, v] as a 4×4 matrix, built column by column from the
        # product; its exp applied to the unit quaternion [1, 0, 0, 0] is its first column.
        pure = [0, *(v[i, 0] for i in range(3))]
        basis = [[1 if i == j else 0 for i in range(4)] for j in range(4)]
        columns = [qmul_list(pure, e) for e in basis]
        left = self.matrix([[columns[j][i] for j in range(4)] for i in range(4)])
        e = self.ctx.expm(left)
        return self.matrix([[e[i, 0]] for i in range(4)])


def _realify(ctx: Any, x: Any) -> Any:
    if isinstance(x, mpmath.mpc) and abs(x.imag) <= ctx.mpf(10) ** (-ctx.dps + 5):
        return x.real
    return x


_MP_COEFFICIENTS: dict[str, Callable[..., Any]] = {}


def _mp_coefficient(name: str) -> Callable[..., Any]:
    # The closed form of our own coefficient table, translated by sympy into mpmath calls:
    # it comes from reference.symbolic.coefficients, never from a claims file.
    if name not in _MP_COEFFICIENTS:
        c = coeffs.COEFFICIENTS[name]
        _MP_COEFFICIENTS[name] = sp.lambdify(c.variables, c.definition, modules="mpmath")
    return _MP_COEFFICIENTS[name]


