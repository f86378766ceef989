"""The claims file: what a note or paper states, as TOML data.

A file has an optional ``title`` and ``source``, a ``[symbols]`` table declaring every symbol
with its assumptions, an optional ``[let]`` table of named expressions (in order, each may use
the ones before), and one ``[[claim]]`` table per statement::

    title = "Rodrigues note"

    [symbols]
    theta = "angle"                 # positive, sampled in (0, 3): moderately large angles
    u = "unit 3-vector"
    rho = "3-vector"

    [let]
    phi = "theta*u"

    [[claim]]
    id = "eq1"
    where = "§3, eq. (1)"
    statement = "R = I + sin θ [u×] + (1 − cos θ) [u×]²"
    kind = "identity"
    lhs = "exp(hat(phi))"
    rhs = "I + sin(theta)*hat(u) + (1 - cos(theta))*hat(u)**2"

Symbol declarations (the string after ``=``):

``real``, ``positive``, ``angle`` — scalars; ``real in (a, b)`` restricts the sampling interval
(``angle`` is ``positive in (0, 3)``, endpoints may use ``pi``); ``N-vector`` (norm sampled in
(0, 3), or ``N-vector in (a, b)`` for the norm); ``unit N-vector``; ``unit quaternion`` (a unit
4-vector, scalar first); ``NxM matrix``; ``3x3 rotation``.

Claim kinds and their fields (besides ``id``, ``where`` — the place in the source: section,
equation, program step —, ``statement`` — the claim in words, as the source puts it —,
``kind``, and the optional per-claim ``[claim.symbols]`` and ``[claim.let]`` tables, whose
entries replace file-level symbols and lets of the same name for that claim):

``identity``       ``lhs``, ``rhs``: equal for every value of the symbols (where defined)
``differs``        ``lhs``, ``rhs``: *not* equal in general (one counterexample proves it)
``approximation``  ``lhs``, ``rhs``, ``small`` (symbol names scaled by t → 0), ``order``:
                   lhs − rhs = O(t^order)
``taylor``         ``expr``, ``variable``, ``series``, ``order``: expr = series + O(var^order)
``limit``          ``expr``, ``variable``, ``value``, optional ``to`` (default "0", from above)

Expressions are written like Python arithmetic and read by ``reference.symbolic.claims.parse``
(never executed): ``+ - * / **``, where ``*`` (or ``@``) between matrices is the matrix
product and ``M**n`` a matrix power; ``I`` is the 3×3 identity and ``pi`` is π; ``M[i, j]``,
``v[i]`` and integer slices ``M[0:3, 3]`` take entries and blocks; decimals are exact
(``0.1`` is 1/10). The functions (hat, vee, exp, log, transpose, inv, det, norm, dot, cross,
block, vec, qmul, qexp, … and the coefficient functions A, B, C, D, … of
``reference.symbolic.coefficients``) are listed in ``reference.symbolic.claims.evaluate``.
"""

from __future__ import annotations

import ast
import math
import re
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from reference.symbolic.claims.evaluate import (
    CONSTANTS,
    FUNCTIONS,
    SCALAR,
    SPECIAL,
    Shape,
    infer_shape,
)
from reference.symbolic.claims.parse import ExprError, names_in, parse_expression

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

SEED_PATH = Path(__file__).resolve().parents[2] / "claims" / "seed.toml"
KINDS = ("identity", "differs", "approximation", "taylor", "limit")
_COMMON = {"id", "where", "statement", "kind", "symbols", "let"}
_FIELDS = {
    "identity": ({"lhs", "rhs"}, set()),
    "differs": ({"lhs", "rhs"}, set()),
    "approximation": ({"lhs", "rhs", "small", "order"}, set()),
    "taylor": ({"expr", "variable", "series", "order"}, set()),
    "limit": ({"expr", "variable", "value"}, {"to"}),
}
_EXPR_FIELDS = ("lhs", "rhs", "expr", "series", "value", "to")


class ClaimsError(ValueError):
    """A bad claims file; the message names the file, the claim id and the problem."""


@dataclass(frozen=True)
class Symbol:
    """A declared symbol: ``kind`` is scalar, vector, unit, matrix or rotation."""

    name: str
    kind: str
    shape: Shape
    interval: tuple[float, float] = (-3.0, 3.0)
    declaration: str = ""

    @property
    def positive(self) -> bool:
        return self.kind == "scalar" and self.interval[0] >= 0


@dataclass(frozen=True)
class Expr:
    """A checked expression: the source text and its tree."""

    text: str
    tree: ast.expr = field(compare=False, repr=False)


@dataclass(frozen=True)
class Claim:
    id: str
    where: str
    statement: str
    kind: str
    symbols: dict[str, Symbol]
    lets: tuple[tuple[str, Expr], ...]
    fields: dict[str, Any]  # lhs/rhs/expr/series/value/to as Expr; small, order, variable

    def expr(self, name: str) -> Expr:
        return self.fields[name]

    def shapes(self) -> dict[str, Shape]:
        """Shapes of every symbol and let visible to the claim."""
        shapes = {n: s.shape for n, s in self.symbols.items()}
        for name, e in self.lets:
            shapes[name] = infer_shape(e.tree, e.text, shapes)
        return shapes


@dataclass(frozen=True)
class ClaimsFile:
    path: str
    title: str
    source: str
    claims: tuple[Claim, ...]

    def __iter__(self):
        return iter(self.claims)

    def __len__(self) -> int:
        return len(self.claims)

    def select(self, ids: list[str]) -> ClaimsFile:
        known = {c.id for c in self.claims}
        missing = [i for i in ids if i not in known]
        if missing:
            raise ClaimsError(f"{self.path}: no claim with id {', '.join(map(repr, missing))}")
        chosen = tuple(c for c in self.claims if c.id in set(ids))
        return ClaimsFile(self.path, self.title, self.source, chosen)


_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_BOUND = rf"(?:{_NUMBER}\s*\*?\s*pi|{_NUMBER}|-?pi(?:\s*/\s*\d+)?)"
_INTERVAL = rf"\(\s*({_BOUND})\s*,\s*({_BOUND})\s*\)"


def _bound(text: str) -> float:
    text = text.replace(" ", "")
    if "pi" not in text:
        return float(text)
    head, _, tail = text.partition("pi")
    head = head.rstrip("*")
    factor = -1.0 if head == "-" else float(head) if head not in ("", "+") else 1.0
    return factor * math.pi / (float(tail.lstrip("/")) if tail else 1.0)


def parse_symbol(name: str, text: object) -> Symbol:
    """Read one declaration such as ``"unit 3-vector"`` or ``"real in (0, pi)"``."""
    if not isinstance(text, str):
        raise ExprError(f"symbol {name!r}: declaration must be a string, got {text!r}")
    decl = " ".join(text.lower().split())
    interval: tuple[float, float] | None = None
    m = re.fullmatch(rf"(.*?)\s+in\s+{_INTERVAL}", decl)
    if m:
        decl = m.group(1)
        interval = (_bound(m.group(2)), _bound(m.group(3)))
        if not interval[0] < interval[1]:
            raise ExprError(f"symbol {name!r}: empty interval in {text!r}")
    if decl in ("real", "positive", "angle"):
        default = {"real": (-3.0, 3.0), "positive": (0.0, 3.0), "angle": (0.0, 3.0)}[decl]
        interval = interval or default
        if decl != "real" and interval[0] < 0:
            raise ExprError(f"symbol {name!r}: a {decl} symbol needs an interval in (0, ∞)")
        return Symbol(name, "scalar", SCALAR, interval, text)
    m = re.fullmatch(r"(unit )?(\d+)-vector", decl)
    if m:
        n = int(m.group(2))
        if not 1 <= n <= 16:
            raise ExprError(f"symbol {name!r}: vector size {n} out of range")
        if m.group(1) and interval:
            raise ExprError(f"symbol {name!r}: a unit vector takes no interval")
        kind = "unit" if m.group(1) else "vector"
        return Symbol(name, kind, (n, 1), interval or (0.0, 3.0), text)
    if decl == "unit quaternion":
        return Symbol(name, "unit", (4, 1), (1.0, 1.0), text)
    m = re.fullmatch(r"(\d+)\s*[x×]\s*(\d+) (matrix|rotation)", decl)
    if m:
        r, c = int(m.group(1)), int(m.group(2))
        if m.group(3) == "rotation":
            if (r, c) != (3, 3):
                raise ExprError(f"symbol {name!r}: only 3x3 rotations are supported")
            return Symbol(name, "rotation", (3, 3), interval or (0.0, 3.0), text)
        if not (1 <= r <= 8 and 1 <= c <= 8):
            raise ExprError(f"symbol {name!r}: matrix size out of range")
        return Symbol(name, "matrix", (r, c), interval or (-2.0, 2.0), text)
    raise ExprError(
        f"symbol {name!r}: cannot read the declaration {text!r}; expected one of real, positive, "
        "angle, 'real in (a, b)', 'N-vector', 'unit N-vector', 'unit quaternion', "
        "'NxM matrix', '3x3 rotation'"
    )


_RESERVED = set(FUNCTIONS) | set(SPECIAL) | set(CONSTANTS)  # A, B, … may be let names
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def _check_identifier(name: object, what: str) -> str:
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ExprError(f"{what} name {name!r} is not an identifier (letters, digits, _)")
    if name in _RESERVED:
        raise ExprError(f"{what} name {name!r} clashes with a function or constant")
    return name


def _symbols(table: object, base: dict[str, Symbol]) -> dict[str, Symbol]:
    if not isinstance(table, dict):
        raise ExprError("'symbols' must be a table of name = \"declaration\"")
    out = dict(base)
    for name, decl in table.items():
        out[_check_identifier(name, "symbol")] = parse_symbol(name, decl)
    return out


def _lets(table: object, taken: set[str]) -> list[tuple[str, Expr]]:
    if not isinstance(table, dict):
        raise ExprError("'let' must be a table of name = \"expression\"")
    out = []
    for name, text in table.items():
        _check_identifier(name, "let")
        if name in taken:
            raise ExprError(f"let {name!r} redefines a symbol or an earlier let")
        try:
            out.append((name, Expr(text, parse_expression(text))))
        except ExprError as exc:
            raise ExprError(f"let {name!r}: {exc}") from None
        taken.add(name)
    return out


def load_claims(path: str | Path) -> ClaimsFile:
    """Read and check a claims file; raises :class:`ClaimsError` naming file, claim and problem."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ClaimsError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ClaimsError(f"{path}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ClaimsError(f"{path}: TOML syntax error: {exc}") from None
    return claims_from_data(data, str(path))


def claims_from_data(data: dict[str, Any], path: str = "<claims>") -> ClaimsFile:
    known = {"title", "source", "symbols", "let", "claim"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ClaimsError(f"{path}: unknown top-level key(s) {', '.join(unknown)}; "
                          f"known: {', '.join(sorted(known))}")
    try:
        symbols = _symbols(data.get("symbols", {}), {})
        lets = _lets(data.get("let", {}), set(symbols))
    except ExprError as exc:
        raise ClaimsError(f"{path}: {exc}") from None
    raw = data.get("claim")
    if not isinstance(raw, list) or not raw:
        raise ClaimsError(f"{path}: no claims (expected one or more [[claim]] tables)")
    claims: list[Claim] = []
    seen: set[str] = set()
    for i, item in enumerate(raw):
        ident = item.get("id") if isinstance(item, dict) else None
        label = f"claim {ident!r}" if isinstance(ident, str) and ident else f"claim #{i + 1}"
        try:
            claim = _claim(item, symbols, lets)
        except ExprError as exc:
            raise ClaimsError(f"{path}: {label}: {exc}") from None
        if claim.id in seen:
            raise ClaimsError(f"{path}: {label}: duplicate id")
        seen.add(claim.id)
        claims.append(claim)
    return ClaimsFile(path, str(data.get("title", "")), str(data.get("source", "")),
                      tuple(claims))


def _text(item: dict[str, Any], key: str) -> str:
    if key not in item:
        raise ExprError(f"missing field {key!r}")
    value = item[key]
    if not isinstance(value, str) or not value.strip():
        raise ExprError(f"field {key!r} must be a non-empty string, got {value!r}")
    return value


def _claim(item: object, symbols: dict[str, Symbol], lets: list[tuple[str, Expr]]) -> Claim:
    if not isinstance(item, dict):
        raise ExprError("a claim must be a table")
    ident = _text(item, "id")
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.:-]*", ident):
        raise ExprError(f"id {ident!r} must be letters, digits and _ . : -")
    kind = _text(item, "kind")
    if kind not in KINDS:
        raise ExprError(f"field 'kind' = {kind!r}; expected one of {', '.join(KINDS)}")
    required, optional = _FIELDS[kind]
    allowed = _COMMON | required | optional
    unknown = sorted(set(item) - allowed)
    if unknown:
        raise ExprError(f"unknown field(s) {', '.join(unknown)} for a {kind} claim; "
                        f"allowed: {', '.join(sorted(allowed))}")
    for key in ("where", "statement", *sorted(required)):
        if key not in item:
            raise ExprError(f"missing field {key!r}")
    where, statement = _text(item, "where"), _text(item, "statement")
    own_table = item.get("symbols", {})
    own = _symbols(own_table, symbols)
    let_table = item.get("let", {})
    if not isinstance(let_table, dict):
        raise ExprError("'let' must be a table of name = \"expression\"")
    # A claim's own let replaces a file-level symbol or let of the same name.
    both = sorted(set(let_table) & set(own_table))
    if both:
        raise ExprError(f"{', '.join(map(repr, both))} both declared as a symbol and a let")
    own = {n: s for n, s in own.items() if n not in let_table}
    kept = [(n, e) for n, e in lets if n not in let_table and n not in own_table]
    all_lets = kept + _lets(let_table, set(own) | {n for n, _ in kept})
    fields: dict[str, Any] = {}
    for key in _EXPR_FIELDS:
        if key in item:
            try:
                fields[key] = Expr(item[key], parse_expression(item[key]))
            except ExprError as exc:
                raise ExprError(f"field {key!r}: {exc}") from None
    if kind == "limit" and "to" not in fields:
        fields["to"] = Expr("0", parse_expression("0"))
    if "order" in required:
        order = item["order"]
        if type(order) is not int or not 1 <= order <= 12:
            raise ExprError(f"field 'order' must be an integer from 1 to 12, got {order!r}")
        fields["order"] = order
    if "variable" in required:
        var = _text(item, "variable")
        if var not in own or own[var].kind != "scalar":
            raise ExprError(f"field 'variable' = {var!r} is not a declared scalar symbol")
        fields["variable"] = var
    if "small" in required:
        small = item["small"]
        small = [small] if isinstance(small, str) else small
        if not isinstance(small, list) or not small or not all(
            isinstance(s, str) and s in own and own[s].kind in ("scalar", "vector") for s in small
        ):
            raise ExprError(f"field 'small' = {item['small']!r} must name declared scalar or "
                            "vector symbols")
        fields["small"] = tuple(small)
    claim = _needed(Claim(ident, where, statement, kind, own, tuple(all_lets), fields))
    _check_shapes(claim)
    return claim


def _needed(claim: Claim) -> Claim:
    """The claim with only the symbols and lets its fields use (directly or through lets)."""
    needed: set[str] = set()
    for key in _EXPR_FIELDS:
        if key in claim.fields:
            needed |= names_in(claim.fields[key].tree)
    needed |= set(claim.fields.get("small", ())) | {claim.fields.get("variable", "")}
    lets = []
    for name, e in reversed(claim.lets):
        if name in needed:
            needed |= names_in(e.tree)
            lets.append((name, e))
    unknown = sorted(needed - set(claim.symbols) - {n for n, _ in claim.lets} - set(CONSTANTS)
                     - {""})
    if unknown:
        raise ExprError(f"unknown name(s) {', '.join(map(repr, unknown))} (declare them under "
                        "[symbols] or [let])")
    symbols = {n: s for n, s in claim.symbols.items() if n in needed}
    return replace(claim, symbols=symbols, lets=tuple(reversed(lets)))


def _check_shapes(claim: Claim) -> None:
    visible = set(claim.symbols)
    for name, e in claim.lets:
        for used in sorted(names_in(e.tree) - visible - set(CONSTANTS)):
            raise ExprError(f"let {name!r}: unknown name {used!r}")
        visible.add(name)
    try:
        shapes = claim.shapes()
    except ExprError as exc:
        raise ExprError(f"in a let: {exc}") from None
    out: dict[str, Shape] = {}
    for key in _EXPR_FIELDS:
        if key in claim.fields:
            e = claim.fields[key]
            try:
                out[key] = infer_shape(e.tree, e.text, shapes)
            except ExprError as exc:
                raise ExprError(f"field {key!r}: {exc}") from None
    for a, b in (("lhs", "rhs"), ("expr", "series"), ("expr", "value")):
        if a in out and b in out and out[a] != out[b]:
            raise ExprError(f"shape mismatch: {a} is {_fmt(out[a])}, {b} is {_fmt(out[b])}")
    for key in ("expr", "series", "value", "to"):
        if claim.kind in ("taylor", "limit") and key in out and out[key] != SCALAR:
            raise ExprError(f"field {key!r} of a {claim.kind} claim must be a scalar")


def _fmt(shape: Shape) -> str:
    return "scalar" if shape == SCALAR else f"{shape[0]}×{shape[1]}"
