"""The vocabulary of a claims file: each function's shape rule and backend-neutral value.

Values are scalars or matrices (vectors are n×1 matrices; a 1×1 product is a scalar). A
:class:`Backend` supplies the arithmetic of one number type (``backends``: sympy for proofs,
mpmath for numbers); the functions below are written once for both.

Functions (the whole vocabulary of a claims file; the coefficient functions A, B, C, D, … of
``reference.symbolic.coefficients`` are added by name):

=====================  ===============================================================
sin cos tan asin acos  scalar functions; ``exp`` and ``log`` of a square matrix are the
atan sqrt abs exp log  matrix exponential and the principal matrix logarithm
hat(v)                 3-vector → 3×3 skew matrix [v×]; scalar θ → 2×2 [[0, −θ], [θ, 0]]
vee(M)                 3×3 skew matrix → 3-vector (inverse of hat)
norm(v) dot(a, b)      Euclidean norm, inner product
cross(a, b) outer(a,b) a × b, a bᵀ
transpose inv det      matrix transpose, inverse, determinant, trace
trace
eye(n) zeros(r, c)     identity and zero matrices (integer arguments); ``I`` is eye(3)
block([[X, y], [0, 1]])  block matrix from rows of blocks (scalars are 1×1 blocks)
vec(a, b, …)           stack scalars and column vectors into one column
rows(M) cols(M)        the number of rows or columns
qmul(p, q) qconj(q)    Hamilton product and conjugate of quaternions [w, x, y, z]
qexp(v)                exp of the pure quaternion [0, v] (numerically: expm of its 4×4
                       left-multiplication matrix, applied to the unit quaternion;
                       symbolically: the derived ``reference.symbolic.s3.FORMS["exp"]``)
qrot(q, v)             the vector part of q·[0, v]·q*
=====================  ===============================================================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from functools import reduce
from typing import Any

from reference.symbolic import coefficients as coeffs
from reference.symbolic.claims.parse import ExprError

Shape = tuple[int, ...]  # () for a scalar, (rows, cols) for a matrix
SCALAR: Shape = ()


class ShapeError(ExprError):
    """Operands whose shapes do not fit (the message names both shapes)."""


class NoSymbolic(Exception):
    """This expression has no symbolic value here (e.g. a matrix log); use numbers."""


def _fmt(shape: Shape) -> str:
    return "scalar" if shape == SCALAR else f"{shape[0]}×{shape[1]}"


# ---------------------------------------------------------------- shape rules


def _scalar_only(name: str) -> Callable[..., Shape]:
    def rule(*shapes: Shape) -> Shape:
        for s in shapes:
            if s != SCALAR:
                raise ShapeError(f"{name} takes scalars, got {_fmt(s)}")
        return SCALAR

    return rule


def _scalar_or_square(name: str) -> Callable[[Shape], Shape]:
    def rule(s: Shape) -> Shape:
        if s != SCALAR and s[0] != s[1]:
            raise ShapeError(f"{name} takes a scalar or a square matrix, got {_fmt(s)}")
        return s

    return rule


def _vector(s: Shape, name: str, n: int | None = None) -> int:
    if s == SCALAR or s[1] != 1 or (n is not None and s[0] != n):
        want = f"a {n}-vector" if n else "a column vector"
        raise ShapeError(f"{name} takes {want}, got {_fmt(s)}")
    return s[0]


def _square(s: Shape, name: str) -> int:
    if s == SCALAR or s[0] != s[1]:
        raise ShapeError(f"{name} takes a square matrix, got {_fmt(s)}")
    return s[0]


def _rule_hat(s: Shape) -> Shape:
    if s == SCALAR:
        return (2, 2)
    _vector(s, "hat", 3)
    return (3, 3)


def _rule_vee(s: Shape) -> Shape:
    if s != (3, 3):
        raise ShapeError(f"vee takes a 3×3 skew matrix, got {_fmt(s)}")
    return (3, 1)


def _rule_dot(a: Shape, b: Shape) -> Shape:
    if _vector(a, "dot") != _vector(b, "dot"):
        raise ShapeError(f"dot of vectors of different sizes {_fmt(a)} and {_fmt(b)}")
    return SCALAR


def _rule_cross(a: Shape, b: Shape) -> Shape:
    _vector(a, "cross", 3), _vector(b, "cross", 3)
    return (3, 1)


def _rule_outer(a: Shape, b: Shape) -> Shape:
    return (_vector(a, "outer"), _vector(b, "outer"))


def _rule_transpose(s: Shape) -> Shape:
    return s if s == SCALAR else (s[1], s[0])


def _rule_square_scalar(name: str) -> Callable[[Shape], Shape]:
    def rule(s: Shape) -> Shape:
        _square(s, name)
        return SCALAR

    return rule


def _rule_inv(s: Shape) -> Shape:
    return s if s == SCALAR else (_square(s, "inv"),) * 2


def _rule_qmul(p: Shape, q: Shape) -> Shape:
    _vector(p, "qmul", 4), _vector(q, "qmul", 4)
    return (4, 1)


def _rule_qconj(q: Shape) -> Shape:
    _vector(q, "qconj", 4)
    return (4, 1)


def _rule_qexp(v: Shape) -> Shape:
    _vector(v, "qexp", 3)
    return (4, 1)


def _rule_qrot(q: Shape, v: Shape) -> Shape:
    _vector(q, "qrot", 4), _vector(v, "qrot", 3)
    return (3, 1)


# ---------------------------------------------------------------- generic implementations


def _entries(m: Any) -> list[Any]:
    return [m[i, 0] for i in range(m.rows)]


def _hat(b: Backend, v: Any) -> Any:
    if not b.is_matrix(v):
        return b.matrix([[0, -v], [v, 0]])
    x, y, z = _entries(v)
    return b.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _vee(b: Backend, m: Any) -> Any:
    return b.matrix([[m[2, 1]], [m[0, 2]], [m[1, 0]]])


def _dot(b: Backend, u: Any, v: Any) -> Any:
    return reduce(lambda s, t: s + t, (x * y for x, y in zip(_entries(u), _entries(v))))


def _cross(b: Backend, u: Any, v: Any) -> Any:
    ux, uy, uz = _entries(u)
    vx, vy, vz = _entries(v)
    return b.matrix([[uy * vz - uz * vy], [uz * vx - ux * vz], [ux * vy - uy * vx]])


def qmul_list(p: list[Any], q: list[Any]) -> list[Any]:
    # Hamilton product, scalar first: (p0 q0 − p·q, p0 q + q0 p + p × q).
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = q
    return [
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    ]


def _qmul(b: Backend, p: Any, q: Any) -> Any:
    return b.matrix([[x] for x in qmul_list(_entries(p), _entries(q))])


def _qconj(b: Backend, q: Any) -> Any:
    w, x, y, z = _entries(q)
    return b.matrix([[w], [-x], [-y], [-z]])


def _qrot(b: Backend, q: Any, v: Any) -> Any:
    qc = _entries(_qconj(b, q))
    out = qmul_list(qmul_list(_entries(q), [0, *_entries(v)]), qc)
    return b.matrix([[x] for x in out[1:]])


def _qexp(b: Backend, v: Any) -> Any:
    return b.qexp(v)


def _norm(b: Backend, v: Any) -> Any:
    return b.elementary("sqrt", _dot(b, v, v))


def _outer(b: Backend, u: Any, v: Any) -> Any:
    return u * b.transpose(v)


@dataclass(frozen=True)
class Fn:
    arity: int
    rule: Callable[..., Shape]
    impl: Callable[..., Any]


def _elementary(name: str) -> Fn:
    return Fn(1, _scalar_only(name), lambda b, x: b.elementary(name, x))


def _exp_impl(b: Backend, x: Any) -> Any:
    return b.expm(x) if b.is_matrix(x) else b.elementary("exp", x)


def _log_impl(b: Backend, x: Any) -> Any:
    return b.logm(x) if b.is_matrix(x) else b.elementary("log", x)


FUNCTIONS: dict[str, Fn] = {
    **{n: _elementary(n) for n in ("sin", "cos", "tan", "asin", "acos", "atan", "sqrt", "abs")},
    "exp": Fn(1, _scalar_or_square("exp"), _exp_impl),
    "log": Fn(1, _scalar_or_square("log"), _log_impl),
    "hat": Fn(1, _rule_hat, _hat),
    "vee": Fn(1, _rule_vee, _vee),
    "norm": Fn(1, lambda s: (_vector(s, "norm"), SCALAR)[1], _norm),
    "dot": Fn(2, _rule_dot, _dot),
    "cross": Fn(2, _rule_cross, _cross),
    "outer": Fn(2, _rule_outer, _outer),
    "transpose": Fn(1, _rule_transpose, lambda b, m: b.transpose(m)),
    "inv": Fn(1, _rule_inv, lambda b, m: b.inv(m)),
    "det": Fn(1, _rule_square_scalar("det"), lambda b, m: b.det(m)),
    "trace": Fn(
        1, _rule_square_scalar("trace"),
        lambda b, m: reduce(lambda s, t: s + t, (m[i, i] for i in range(m.rows))),
    ),
    "qmul": Fn(2, _rule_qmul, _qmul),
    "qconj": Fn(1, _rule_qconj, _qconj),
    "qexp": Fn(1, _rule_qexp, _qexp),
    "qrot": Fn(2, _rule_qrot, _qrot),
}
SPECIAL = ("eye", "zeros", "block", "vec", "rows", "cols")
CONSTANTS = ("I", "pi")


def function_names() -> list[str]:
    return sorted([*FUNCTIONS, *SPECIAL, *coeffs.COEFFICIENTS])




class Backend:
    """Arithmetic of one number type; the walk itself is shared."""

    symbolic: bool

    def number(self, value: Fraction) -> Any: ...
    def matrix(self, rows: list[list[Any]]) -> Any: ...
    def is_matrix(self, x: Any) -> bool: ...
    def elementary(self, name: str, x: Any) -> Any: ...
    def expm(self, m: Any) -> Any: ...
    def logm(self, m: Any) -> Any: ...
    def inv(self, m: Any) -> Any: ...
    def det(self, m: Any) -> Any: ...
    def pi(self) -> Any: ...
    def coefficient(self, name: str, args: list[Any]) -> Any: ...
    def qexp(self, v: Any) -> Any: ...

    def transpose(self, m: Any) -> Any:
        return m.T if self.is_matrix(m) else m

    def eye(self, n: int) -> Any:
        return self.matrix([[1 if i == j else 0 for j in range(n)] for i in range(n)])

