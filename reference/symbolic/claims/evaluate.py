"""Shapes and values of checked expression trees: one walk for shape inference and both backends.

``infer_shape`` runs at load time, so a shape mismatch is reported before anything is computed;
``evaluate`` walks the same tree with a backend (``backends``). ``Options`` holds the variations
the checker tries when a claim fails (every rotation exp(M) transposed, names read as their
transposes).
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from functools import reduce
from typing import Any

from reference.symbolic import coefficients as coeffs
from reference.symbolic.claims.backends import MpmathBackend, SympyBackend
from reference.symbolic.claims.functions import (
    CONSTANTS,
    FUNCTIONS,
    SCALAR,
    SPECIAL,
    Backend,
    Fn,
    NoSymbolic,
    Shape,
    ShapeError,
    _fmt,
    _rule_transpose,
    _scalar_only,
    _square,
    _vector,
    function_names,
)
from reference.symbolic.claims.parse import ExprError, constant_value, literal_fraction

__all__ = [
    "CONSTANTS", "FUNCTIONS", "SCALAR", "SPECIAL", "Backend", "MpmathBackend", "NoSymbolic",
    "Options", "Shape", "ShapeError", "SympyBackend", "Walker", "evaluate", "function_names",
    "infer_shape",
]




@dataclass
class Options:
    """Variations used to find the convention under which a failing claim holds."""

    transpose_exp: bool = False  # every 3×3 exp(M) replaced by exp(M)ᵀ (R → Rᵀ)
    transposed: frozenset[str] = field(default_factory=frozenset)  # names read as transposes


class Walker:
    """Shape inference (``backend=None``) or evaluation of a checked tree."""

    def __init__(self, text: str, env: Mapping[str, Any], backend: Backend | None,
                 options: Options | None = None):
        self.text = text
        self.env = env
        self.b = backend
        self.options = options or Options()

    # shapes are computed in both modes; values only with a backend
    def run(self, node: ast.expr) -> tuple[Shape, Any]:
        method = getattr(self, f"_{type(node).__name__}")
        return method(node)

    def _Constant(self, node: ast.Constant) -> tuple[Shape, Any]:
        value = literal_fraction(node, self.text)
        return SCALAR, (self.b.number(value) if self.b else None)

    def _Name(self, node: ast.Name) -> tuple[Shape, Any]:
        name = node.id
        if name in self.env:
            shape, value = self.env[name]
            if name in self.options.transposed and self.b:
                return _rule_transpose(shape), self.b.transpose(value)
            return shape, value
        if name == "I":
            return (3, 3), (self.b.eye(3) if self.b else None)
        if name == "pi":
            return SCALAR, (self.b.pi() if self.b else None)
        if name in FUNCTIONS or name in SPECIAL or name in coeffs.COEFFICIENTS:
            raise ExprError(f"{name!r} is a function; call it as {name}(...)")
        raise ExprError(f"unknown name {name!r} (not a declared symbol, let or constant I, pi)")

    def _UnaryOp(self, node: ast.UnaryOp) -> tuple[Shape, Any]:
        shape, value = self.run(node.operand)
        if self.b and isinstance(node.op, ast.USub):
            value = -value
        return shape, value

    def _BinOp(self, node: ast.BinOp) -> tuple[Shape, Any]:
        (sa, a), (sb, b) = self.run(node.left), self.run(node.right)
        op = node.op
        if isinstance(op, ast.Add | ast.Sub):
            if sa != sb:
                sym = "+" if isinstance(op, ast.Add) else "-"
                raise ShapeError(f"cannot add {_fmt(sa)} {sym} {_fmt(sb)}")
            return sa, (None if not self.b else a + b if isinstance(op, ast.Add) else a - b)
        if isinstance(op, ast.Mult | ast.MatMult):
            if sa == SCALAR or sb == SCALAR:
                if isinstance(op, ast.MatMult):
                    raise ShapeError(f"@ needs two matrices, got {_fmt(sa)} @ {_fmt(sb)}")
                shape = sb if sa == SCALAR else sa
                return shape, (a * b if self.b else None)
            if sa[1] != sb[0]:
                raise ShapeError(f"cannot multiply {_fmt(sa)} by {_fmt(sb)}")
            shape = (sa[0], sb[1])
            return self._scalarize(shape, a * b if self.b else None)
        if isinstance(op, ast.Div):
            if sb != SCALAR:
                raise ShapeError(f"can only divide by a scalar, not by {_fmt(sb)}")
            return sa, (a / b if self.b else None)
        if isinstance(op, ast.Pow):
            exponent = constant_value(node.right, self.text)
            if sa != SCALAR:
                if sb != SCALAR or exponent is None or exponent.denominator != 1 or exponent < 0:
                    raise ShapeError("a matrix power needs a non-negative integer constant")
                _square(sa, "**")
                if not self.b:
                    return sa, None
                n = int(exponent)
                return sa, (self.b.eye(sa[0]) if n == 0 else reduce(lambda x, y: x * y, [a] * n))
            if sb != SCALAR:
                raise ShapeError(f"exponent must be a scalar, got {_fmt(sb)}")
            if not self.b:
                return SCALAR, None
            return SCALAR, a**b
        raise ExprError(f"operator {type(op).__name__} is not allowed")

    def _scalarize(self, shape: Shape, value: Any) -> tuple[Shape, Any]:
        if shape == (1, 1):
            return SCALAR, (value[0, 0] if self.b else None)
        return shape, value

    def _Subscript(self, node: ast.Subscript) -> tuple[Shape, Any]:
        shape, value = self.run(node.value)
        if shape == SCALAR:
            raise ShapeError("cannot index a scalar")
        parts = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
        if len(parts) == 1:
            if shape[1] != 1:
                raise ShapeError(f"a {_fmt(shape)} matrix needs two indices")
            parts = [parts[0], ast.Constant(0)]
        ranges = [self._range(p, n) for p, n in zip(parts, shape)]
        out_shape = (len(ranges[0]), len(ranges[1]))
        if not self.b:
            return self._scalarize(out_shape, None)
        rows = [[value[i, j] for j in ranges[1]] for i in ranges[0]]
        return self._scalarize(out_shape, self.b.matrix(rows))

    def _range(self, part: ast.AST, n: int) -> range:
        if isinstance(part, ast.Slice):
            lo = 0 if part.lower is None else int(constant_value(part.lower, self.text))
            hi = n if part.upper is None else int(constant_value(part.upper, self.text))
            r = range(n)[lo:hi]
            if not r:
                raise ShapeError(f"empty slice {lo}:{hi} of a dimension of size {n}")
            return r
        i = int(constant_value(part, self.text))
        if not -n <= i < n:
            raise ShapeError(f"index {i} out of range for a dimension of size {n}")
        return range(i % n, i % n + 1)

    def _Call(self, node: ast.Call) -> tuple[Shape, Any]:
        name = node.func.id
        if name in self.env:
            raise ExprError(f"{name!r} is a declared value, not a function")
        if name in SPECIAL:
            return getattr(self, f"_call_{name}")(node)
        if name in FUNCTIONS:  # before coefficients: a coefficient may be named "cos"
            return self._call_table(node, name, FUNCTIONS[name])
        if name in coeffs.COEFFICIENTS:
            c = coeffs.COEFFICIENTS[name]
            return self._call_table(
                node, name, Fn(len(c.variables), _scalar_only(name),
                               lambda b, *xs: b.coefficient(name, list(xs)))
            )
        raise ExprError(
            f"unknown function {name!r}; known: {', '.join(function_names())}"
        )

    def _call_table(self, node: ast.Call, name: str, fn: Fn) -> tuple[Shape, Any]:
        if len(node.args) != fn.arity:
            raise ExprError(f"{name} takes {fn.arity} argument(s), got {len(node.args)}")
        results = [self.run(a) for a in node.args]
        shape = fn.rule(*[s for s, _ in results])
        if not self.b:
            return shape, None
        value = fn.impl(self.b, *[v for _, v in results])
        if name == "exp" and shape == (3, 3) and self.options.transpose_exp:
            value = value.T
        return shape, value

    def _int_args(self, node: ast.Call, count: int) -> list[int]:
        name = node.func.id
        values = [constant_value(a, self.text) for a in node.args]
        if len(values) != count or any(v is None or v.denominator != 1 or not 0 < v <= 64
                                       for v in values):
            raise ExprError(f"{name} takes {count} integer constant(s) between 1 and 64")
        return [int(v) for v in values]

    def _call_eye(self, node: ast.Call) -> tuple[Shape, Any]:
        (n,) = self._int_args(node, 1)
        return self._scalarize((n, n), self.b.eye(n) if self.b else None)

    def _call_zeros(self, node: ast.Call) -> tuple[Shape, Any]:
        r, c = self._int_args(node, 2)
        value = self.b.matrix([[0] * c for _ in range(r)]) if self.b else None
        return self._scalarize((r, c), value)

    def _call_rows(self, node: ast.Call) -> tuple[Shape, Any]:
        return self._dimension(node, 0)

    def _call_cols(self, node: ast.Call) -> tuple[Shape, Any]:
        return self._dimension(node, 1)

    def _dimension(self, node: ast.Call, axis: int) -> tuple[Shape, Any]:
        if len(node.args) != 1:
            raise ExprError(f"{node.func.id} takes 1 argument")
        shape, _ = Walker(self.text, self.env, None, self.options).run(node.args[0])
        n = 1 if shape == SCALAR else shape[axis]
        return SCALAR, (self.b.number(Fraction(n)) if self.b else None)

    def _call_vec(self, node: ast.Call) -> tuple[Shape, Any]:
        if not node.args:
            raise ExprError("vec takes at least one argument")
        rows: list[Any] = []
        n = 0
        for arg in node.args:
            shape, value = self.run(arg)
            if shape == SCALAR:
                n += 1
                rows.append([value])
            else:
                n += _vector(shape, "vec")
                if self.b:
                    rows.extend([value[i, 0]] for i in range(shape[0]))
        return self._scalarize((n, 1), self.b.matrix(rows) if self.b else None)

    def _call_block(self, node: ast.Call) -> tuple[Shape, Any]:
        if len(node.args) != 1 or not isinstance(node.args[0], ast.List) or not all(
            isinstance(r, ast.List) and r.elts for r in node.args[0].elts
        ) or not node.args[0].elts:
            raise ExprError("block takes one list of rows of blocks: block([[X, y], [0, 1]])")
        grid = [[self.run(e) for e in row.elts] for row in node.args[0].elts]
        as_shape = lambda s: (1, 1) if s == SCALAR else s
        widths = [as_shape(s)[1] for s, _ in grid[0]]
        out_rows: list[list[Any]] = []
        for r, row in enumerate(grid):
            heights = {as_shape(s)[0] for s, _ in row}
            if len(heights) != 1:
                raise ShapeError(f"block row {r} mixes heights {sorted(heights)}")
            if [as_shape(s)[1] for s, _ in row] != widths:
                raise ShapeError(f"block row {r} has column widths that differ from row 0")
            (h,) = heights
            if self.b:
                for i in range(h):
                    line: list[Any] = []
                    for s, v in row:
                        line.extend([v] if s == SCALAR else [v[i, j] for j in range(s[1])])
                    out_rows.append(line)
        shape = (sum(as_shape(row[0][0])[0] for row in grid), sum(widths))
        return self._scalarize(shape, self.b.matrix(out_rows) if self.b else None)

    def _List(self, node: ast.List) -> tuple[Shape, Any]:
        raise ExprError("a list literal is allowed only as the argument of block")


def infer_shape(node: ast.expr, text: str, shapes: Mapping[str, Shape]) -> Shape:
    env = {k: (s, None) for k, s in shapes.items()}
    return Walker(text, env, None).run(node)[0]


def evaluate(node: ast.expr, text: str, env: Mapping[str, tuple[Shape, Any]], backend: Backend,
             options: Options | None = None) -> Any:
    return Walker(text, env, backend, options).run(node)[1]

