"""sympy expressions → straight-line programs on Arb (or Acb) balls, by walking the tree.

``Program`` walks ``sympy.cse`` of the expressions into a list of steps (operation, argument
slots) and turns the steps into one Python function of the variables: one line per step,
``s7 = s3 * s5``, ``s8 = s2.sin_cos()``… A tape of closures would cost a Python call per
operation, which is most of the time of a small formula. The source is built only from slot
names, operators and method names from the fixed table below, never from text of the
expressions, and it is compiled with ``compile`` into a function that sees no globals and no
builtins. The function runs on any ball type with the methods ``sin_cos``, ``exp``, ``log``,
``sqrt``… (``arb`` for real values, ``acb`` for the complex circles of the Cauchy bounds in
``reference.precise.taylor``).
"""

from __future__ import annotations

import types
from collections.abc import Callable, Sequence
from typing import Any

import sympy as sp
from flint import arb, ctx

_FUNCTIONS = {
    sp.tan: "tan", sp.cot: "cot", sp.exp: "exp",
    sp.log: "log", sp.atan: "atan", sp.sinh: "sinh", sp.cosh: "cosh", sp.tanh: "tanh",
    sp.coth: "coth",
}


class UnsupportedExpression(NotImplementedError):
    pass


class Program:
    """Evaluate ``exprs`` (functions of ``variables``) on balls; shared subexpressions once.

    Each step is a line of the compiled function; sin and cos of one argument share one
    ``sin_cos``; rational constants and π are arguments of the function, made once per ball
    type and working precision.
    """

    def __init__(self, exprs: Sequence[sp.Expr], variables: Sequence[sp.Symbol],
                 steps: Sequence[tuple[Sequence[sp.Symbol], Sequence[sp.Expr]]] = ()):
        """``steps``: groups of (symbols, expressions) computed first, in order, each symbol
        then standing for its expression's value in the later groups and in ``exprs`` (an
        intermediate matrix, say, whose entries would otherwise be expanded into every entry
        of a product)."""
        self.variables = tuple(variables)
        self.constants: list[tuple[int, int]] = []
        self.lines: list[str] = []
        self.steps: list[tuple[str, str, tuple[str, ...], int]] = []
        """The lines as data, (slot, operation, argument slots, integer parameter): what
        ``reference.precise.native`` translates into a tape of Arb calls."""
        self._cache: dict[tuple[type, int], list[Any]] = {}
        self._slots: dict[sp.Basic, str] = {v: f"v{i}" for i, v in enumerate(self.variables)}
        for symbols, group in steps:
            for sym, slot in zip(symbols, self._group(group), strict=True):
                self._slots[sym] = slot
        self.outputs = self._group(exprs)
        self._function = self._compile()

    def _group(self, exprs: Sequence[sp.Expr]) -> list[str]:
        taken = set(self._slots)
        names = (sp.Symbol(f"_cse{k}") for k in range(len(self._slots), 10**9))
        replacements, reduced = sp.cse(list(exprs), symbols=(n for n in names if n not in taken),
                                       optimizations="basic")
        for sym, sub in replacements:
            self._slots[sym] = self._emit(sub)
        return [self._emit(e) for e in reduced]

    def _push(self, code: str, op: str, args: Sequence[str], param: int = 0) -> str:
        name = f"s{len(self.lines)}"
        self.lines.append(f"{name} = {code}")
        self.steps.append((name, op, tuple(args), param))
        return name

    def _emit(self, e: sp.Basic) -> str:
        if e in self._slots:
            return self._slots[e]
        slot = self._build(e)
        self._slots[e] = slot
        return slot

    def _constant(self, p: int, q: int) -> str:
        self.constants.append((p, q))
        return f"c{len(self.constants) - 1}"

    def _build(self, e: sp.Basic) -> str:
        if isinstance(e, sp.Rational):
            return self._constant(int(e.p), int(e.q))
        if e is sp.pi:
            return self._constant(0, 0)
        if isinstance(e, (sp.Add, sp.Mul)):
            op = " + " if isinstance(e, sp.Add) else " * "
            # left to right, as a loop over the arguments would combine them
            args = [self._emit(a) for a in e.args]
            return self._push(op.join(args), "add" if op == " + " else "mul", args)
        if isinstance(e, sp.Pow):
            base, ex = e.args
            b = self._emit(base)
            if ex == sp.Rational(1, 2):
                return self._push(f"{b}.sqrt()", "sqrt", [b])
            if ex == sp.Rational(-1, 2):
                return self._push(f"{b}.rsqrt()", "rsqrt", [b])
            if isinstance(ex, sp.Integer):
                n = int(ex)
                if n == 1:
                    return b
                if n == -1:
                    return self._push(f"1 / {b}", "inv", [b])
                if n == 2:
                    return self._push(f"{b} * {b}", "mul", [b, b])
                if n >= 0:
                    return self._push(f"{b} ** {n}", "pow", [b], n)
                return self._push(f"1 / {b} ** {-n}", "invpow", [b], -n)
            e_slot = self._emit(ex)
            return self._push(f"{b} ** {e_slot}", "powx", [b, e_slot])
        if isinstance(e, (sp.sin, sp.cos)):
            a = self._emit(e.args[0])
            key = sp.Function("sin_cos")(e.args[0])
            if key not in self._slots:
                self._slots[key] = self._push(f"{a}.sin_cos()", "sin_cos", [a])
            pair = self._slots[key]
            k = 0 if isinstance(e, sp.sin) else 1
            return self._push(f"{pair}[{k}]", "item", [pair], k)
        for fn, name in _FUNCTIONS.items():
            if isinstance(e, fn):
                a = self._emit(e.args[0])
                return self._push(f"{a}.{name}()", name, [a])
        raise UnsupportedExpression(f"cannot compile {type(e).__name__}: {e}")

    def _compile(self) -> Callable[..., list[Any]]:
        params = [f"v{i}" for i in range(len(self.variables))]
        params += [f"c{k}" for k in range(len(self.constants))]
        body = self.lines + [f"return [{', '.join(self.outputs)}]"]
        source = f"def program({', '.join(params)}):\n" + "".join(f"    {x}\n" for x in body)
        module = compile(source, "<reference.precise.compile>", "exec")
        code = next(c for c in module.co_consts if isinstance(c, types.CodeType))
        return types.FunctionType(code, {"__builtins__": {}}, "program")

    def source(self) -> str:
        """The compiled function's body, one step a line (for reading and debugging)."""
        return "\n".join(self.lines + [f"return [{', '.join(self.outputs)}]"])

    def _constants(self, kind: type) -> list[Any]:
        key = (kind, ctx.prec)
        values = self._cache.get(key)
        if values is None:
            values = [kind.pi() if q == 0 else kind(p) / q for p, q in self.constants]
            self._cache[key] = values
        return values

    def __call__(self, *values: Any, kind: type = arb) -> list[Any]:
        """Run on ``values`` (one per variable); ``kind`` (arb or acb) makes the constants."""
        if len(values) != len(self.variables):
            raise TypeError(f"program takes {len(self.variables)} values, got {len(values)}")
        if self.constants:
            return self._function(*values, *self._constants(kind))
        return self._function(*values)
