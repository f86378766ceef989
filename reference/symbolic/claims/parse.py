"""A safe parser for the expressions of a claims file.

A claims file is data, never code: an expression is parsed with :func:`ast.parse` (which only
builds a tree and runs nothing) and then checked node by node against a whitelist. Nothing from
the file is ever passed to ``eval``, ``exec`` or ``sympy.sympify``; the checked tree is walked by
``reference.symbolic.claims.evaluate`` with its own, fixed table of functions.

Allowed: numbers (integers, decimals, read exactly as rationals), names, ``+ - * / ** @``,
unary ``+ -``, calls ``f(x, y)`` of a bare function name, list literals as arguments (for
``block``), and subscripts with integer constants or integer slices (``M[0, 2]``,
``M[0:3, 3]``). Everything else — attribute access, keywords, starred arguments, lambdas,
comprehensions, comparisons, f-strings, strings, dunder or underscore names, huge literals or
exponents — is rejected with a message naming the construct.
"""

from __future__ import annotations

import ast
import math
from fractions import Fraction

MAX_LENGTH = 4000
MAX_NODES = 3000
MAX_INT = 10**15
MAX_EXPONENT = 100
MAX_DEPTH = 100


class ExprError(ValueError):
    """An expression is not in the allowed language (the message says what is wrong)."""


_BINOPS = {
    ast.Add: "+",
    ast.Sub: "-",
    ast.Mult: "*",
    ast.Div: "/",
    ast.Pow: "**",
    ast.MatMult: "@",
}
_UNARY = {ast.USub: "-", ast.UAdd: "+"}

# Human names for constructs people might try, so the error says what was seen.
_FORBIDDEN = {
    ast.Attribute: "attribute access (a.b)",
    ast.Lambda: "lambda",
    ast.ListComp: "a comprehension",
    ast.SetComp: "a comprehension",
    ast.DictComp: "a comprehension",
    ast.GeneratorExp: "a generator expression",
    ast.Compare: "a comparison (write lhs and rhs as separate fields)",
    ast.BoolOp: "and/or",
    ast.IfExp: "a conditional expression",
    ast.JoinedStr: "an f-string",
    ast.Dict: "a dict literal",
    ast.Set: "a set literal",
    ast.Starred: "a starred argument",
    ast.NamedExpr: "an assignment expression (:=)",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
}


def _construct(node: ast.AST) -> str:
    for kind, name in _FORBIDDEN.items():
        if isinstance(node, kind):
            return name
    if isinstance(node, ast.Constant):
        return f"the literal {node.value!r}"
    if isinstance(node, ast.BinOp | ast.UnaryOp):
        return f"the operator {type(node.op).__name__}"
    return f"the construct {type(node).__name__}"


def parse_expression(text: object) -> ast.expr:
    """Parse ``text`` into a checked expression tree (raises :class:`ExprError`)."""
    if not isinstance(text, str):
        raise ExprError(f"expected an expression string, got {type(text).__name__} {text!r}")
    if not text.strip():
        raise ExprError("empty expression")
    if len(text) > MAX_LENGTH:
        raise ExprError(f"expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExprError(f"syntax error in {text!r}: {exc.msg}") from None
    except (RecursionError, MemoryError, ValueError) as exc:
        raise ExprError(f"cannot parse {text!r}: {type(exc).__name__}") from None
    nodes = sum(1 for _ in ast.walk(tree))
    if nodes > MAX_NODES:
        raise ExprError(f"expression has {nodes} nodes (at most {MAX_NODES})")
    if _depth(tree.body) > MAX_DEPTH:
        raise ExprError(f"expression nested deeper than {MAX_DEPTH} levels")
    _check(tree.body, text, in_call=False)
    return tree.body


def _depth(root: ast.AST) -> int:
    deepest, stack = 0, [(root, 1)]
    while stack:
        node, d = stack.pop()
        deepest = max(deepest, d)
        stack.extend((child, d + 1) for child in ast.iter_child_nodes(node))
    return deepest


def _check(node: ast.AST, text: str, *, in_call: bool) -> None:
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ExprError(f"{_construct(node)} is not allowed (numbers only)")
        if isinstance(value, int) and abs(value) > MAX_INT:
            raise ExprError(f"integer literal {value} is too large (at most {MAX_INT})")
        if isinstance(value, float):
            literal_fraction(node, text)  # rejects 1e400 and the like
        return
    if isinstance(node, ast.Name):
        _check_name(node.id)
        return
    if isinstance(node, ast.BinOp):
        if type(node.op) not in _BINOPS:
            raise ExprError(f"{_construct(node)} is not allowed")
        _check(node.left, text, in_call=False)
        _check(node.right, text, in_call=False)
        if isinstance(node.op, ast.Pow):
            _check_exponent(node.right, text)
            value = _constant_float(node)
            if value is not None and not abs(value) <= 1e300:
                raise ExprError("a power of constants is too large (over 1e300)")
        return
    if isinstance(node, ast.UnaryOp):
        if type(node.op) not in _UNARY:
            raise ExprError(f"{_construct(node)} is not allowed")
        _check(node.operand, text, in_call=False)
        return
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise ExprError(
                f"only calls of a plain function name are allowed, not {_construct(node.func)}"
            )
        _check_name(node.func.id)
        if node.keywords:
            raise ExprError(f"keyword arguments are not allowed (in a call of {node.func.id})")
        for arg in node.args:
            _check(arg, text, in_call=True)
        return
    if isinstance(node, ast.List):
        if not in_call:
            raise ExprError("a list literal is allowed only as a function argument (block)")
        for elt in node.elts:
            _check(elt, text, in_call=True)
        return
    if isinstance(node, ast.Subscript):
        _check(node.value, text, in_call=False)
        _check_index(node.slice)
        return
    raise ExprError(f"{_construct(node)} is not allowed")


def _check_name(name: str) -> None:
    if name.startswith("_"):
        raise ExprError(f"names starting with an underscore are not allowed ({name!r})")


def _check_exponent(node: ast.AST, text: str) -> None:
    value = _constant_float(node)
    if value is not None and not abs(value) <= MAX_EXPONENT:
        raise ExprError(f"exponent {value:g} is too large (at most {MAX_EXPONENT} in magnitude)")


def _constant_float(node: ast.AST) -> float | None:
    """The rough value of a tree of numbers (None if it reads a name), to bound powers early:
    ``10**10**10`` must be refused before anything tries to compute it."""
    try:
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.UnaryOp):
            inner = _constant_float(node.operand)
            return None if inner is None else -inner if isinstance(node.op, ast.USub) else inner
        if isinstance(node, ast.BinOp):
            a, b = _constant_float(node.left), _constant_float(node.right)
            if a is None or b is None:
                return None
            if isinstance(node.op, ast.Pow):
                if not abs(b) <= MAX_EXPONENT:
                    return math.inf
                return float(abs(a) ** b) if a != 0 or b >= 0 else math.inf
            ops = {ast.Add: a + b, ast.Sub: a - b, ast.Mult: a * b}
            if type(node.op) in ops:
                return ops[type(node.op)]
            return a / b if b else math.inf
    except (OverflowError, ValueError, ZeroDivisionError):
        return math.inf
    return None


def _check_index(node: ast.AST) -> None:
    parts = node.elts if isinstance(node, ast.Tuple) else [node]
    if not 1 <= len(parts) <= 2:
        raise ExprError("a subscript takes one or two indices")
    for part in parts:
        if isinstance(part, ast.Slice):
            if part.step is not None:
                raise ExprError("slices with a step are not allowed")
            for bound in (part.lower, part.upper):
                if bound is not None:
                    _check_int_index(bound)
        else:
            _check_int_index(part)


def _check_int_index(node: ast.AST) -> None:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    if not (isinstance(node, ast.Constant) and type(node.value) is int and node.value < 1000):
        raise ExprError("indices must be small integer constants")


def literal_fraction(node: ast.Constant, text: str) -> Fraction:
    """The exact value of a numeric literal as written (``0.1`` is 1/10, not the double)."""
    if isinstance(node.value, int):
        return Fraction(node.value)
    source = ast.get_source_segment(text.strip(), node) or repr(node.value)
    try:
        value = Fraction(source.replace("_", ""))
    except (ValueError, ZeroDivisionError):
        raise ExprError(f"cannot read the number {source!r} exactly") from None
    if value != 0 and not (Fraction(1, MAX_INT) <= abs(value) <= MAX_INT):
        raise ExprError(f"number {source!r} is out of range")
    return value


def constant_value(node: ast.AST, text: str) -> Fraction | None:
    """The value of a constant (possibly negated or a quotient of constants), else None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return literal_fraction(node, text)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        inner = constant_value(node.operand, text)
        if inner is None:
            return None
        return -inner if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
        a, b = constant_value(node.left, text), constant_value(node.right, text)
        if a is not None and b:
            return a / b
    return None


def names_in(node: ast.AST) -> set[str]:
    """Every bare name read by the expression (function names excluded)."""
    called = {id(n.func) for n in ast.walk(node) if isinstance(n, ast.Call)}
    return {
        n.id for n in ast.walk(node) if isinstance(n, ast.Name) and id(n) not in called
    }


def terms(node: ast.expr) -> list[tuple[int, ast.expr]]:
    """Split a top-level sum ``a - b + c`` into signed terms [(+1, a), (−1, b), (+1, c)]."""
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add | ast.Sub):
        sign = 1 if isinstance(node.op, ast.Add) else -1
        return terms(node.left) + [(sign * s, t) for s, t in terms(node.right)]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return [(-s, t) for s, t in terms(node.operand)]
    return [(1, node)]


def join_terms(parts: list[tuple[int, ast.expr]]) -> ast.expr:
    """Rebuild a sum from signed terms (inverse of :func:`terms`)."""
    sign, first = parts[0]
    out: ast.expr = first if sign > 0 else ast.UnaryOp(op=ast.USub(), operand=first)
    for sign, term in parts[1:]:
        out = ast.BinOp(left=out, op=ast.Add() if sign > 0 else ast.Sub(), right=term)
    return out
