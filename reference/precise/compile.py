"""sympy expressions → straight-line programs on Arb (or Acb) balls, by walking the tree.

No source text is generated or evaluated: ``Program`` holds a tape of (operation, argument
slots) built from ``sympy.cse`` of the expressions, and runs it on any ball type with the
methods ``sin``, ``cos``, ``exp``, ``log``, ``sqrt``… (``arb`` for real values, ``acb`` for
the complex circles of the Cauchy bounds in ``reference.precise.taylor``).
"""

from __future__ import annotations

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

    Each tape entry is a closure reading earlier slots; sin and cos of one argument share one
    ``sin_cos``; rational constants are cached per working precision.
    """

    def __init__(self, exprs: Sequence[sp.Expr], variables: Sequence[sp.Symbol]):
        self.variables = tuple(variables)
        self.tape: list[Callable[[list[Any]], Any]] = []
        self.constants: list[tuple[int, int]] = []
        self._cache: dict[tuple[type, int], list[Any]] = {}
        self._current: list[Any] = []
        self._slots: dict[sp.Basic, int] = {v: i for i, v in enumerate(self.variables)}
        replacements, reduced = sp.cse(list(exprs), optimizations="basic")
        for sym, sub in replacements:
            self._slots[sym] = self._emit(sub)
        self.outputs = [self._emit(e) for e in reduced]

    def _push(self, fn: Callable[[list[Any]], Any]) -> int:
        self.tape.append(fn)
        return len(self.variables) + len(self.tape) - 1

    def _emit(self, e: sp.Basic) -> int:
        if e in self._slots:
            return self._slots[e]
        slot = self._build(e)
        self._slots[e] = slot
        return slot

    def _constant(self, p: int, q: int) -> int:
        k = len(self.constants)
        self.constants.append((p, q))
        return self._push(lambda s, k=k: self._current[k])

    def _build(self, e: sp.Basic) -> int:
        if isinstance(e, sp.Rational):
            return self._constant(int(e.p), int(e.q))
        if e is sp.pi:
            return self._constant(0, 0)
        if isinstance(e, (sp.Add, sp.Mul)):
            args = [self._emit(a) for a in e.args]
            first, rest = args[0], args[1:]
            if len(rest) == 1:  # the loops below, unrolled for the common two-term case
                (second,) = rest
                if isinstance(e, sp.Add):
                    return self._push(lambda s, a=first, b=second: s[a] + s[b])
                return self._push(lambda s, a=first, b=second: s[a] * s[b])
            if isinstance(e, sp.Add):
                def add(s, first=first, rest=rest):
                    v = s[first]
                    for a in rest:
                        v = v + s[a]
                    return v
                return self._push(add)

            def mul(s, first=first, rest=rest):
                v = s[first]
                for a in rest:
                    v = v * s[a]
                return v
            return self._push(mul)
        if isinstance(e, sp.Pow):
            base, ex = e.args
            b = self._emit(base)
            if ex == sp.Rational(1, 2):
                return self._push(lambda s, b=b: s[b].sqrt())
            if ex == sp.Rational(-1, 2):
                return self._push(lambda s, b=b: s[b].rsqrt())
            if isinstance(ex, sp.Integer):
                n = int(ex)
                if n == 1:
                    return b
                if n == -1:
                    return self._push(lambda s, b=b: 1 / s[b])
                if n == 2:
                    return self._push(lambda s, b=b: s[b] * s[b])
                if n >= 0:
                    return self._push(lambda s, b=b, n=n: s[b] ** n)
                return self._push(lambda s, b=b, n=-n: 1 / s[b] ** n)
            c = self._emit(ex)
            return self._push(lambda s, b=b, c=c: s[b] ** s[c])
        if isinstance(e, (sp.sin, sp.cos)):
            a = self._emit(e.args[0])
            key = sp.Function("sin_cos")(e.args[0])
            if key not in self._slots:
                self._slots[key] = self._push(lambda s, a=a: s[a].sin_cos())
            pair = self._slots[key]
            k = 0 if isinstance(e, sp.sin) else 1
            return self._push(lambda s, pair=pair, k=k: s[pair][k])
        for fn, name in _FUNCTIONS.items():
            if isinstance(e, fn):
                a = self._emit(e.args[0])
                return self._push(lambda s, a=a, name=name: getattr(s[a], name)())
        raise UnsupportedExpression(f"cannot compile {type(e).__name__}: {e}")

    def _constants(self, kind: type) -> list[Any]:
        key = (kind, ctx.prec)
        values = self._cache.get(key)
        if values is None:
            values = [kind.pi() if q == 0 else kind(p) / q for p, q in self.constants]
            self._cache[key] = values
        return values

    def __call__(self, *values: Any, kind: type = arb) -> list[Any]:
        """Run on ``values`` (one per variable); ``kind`` (arb or acb) makes the constants."""
        slots = list(values)
        self._current = self._constants(kind)
        append = slots.append
        for fn in self.tape:
            append(fn(slots))
        return [slots[i] for i in self.outputs]
