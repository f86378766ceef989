"""The free associative algebra on a few letters, truncated by degree, and its Lyndon basis.

A word is a ``str`` of single-character letters; letters are ordered by code point, so with the
letters ``X`` and ``Y`` we have X < Y and words compare lexicographically as Python strings do.
A polynomial is a ``dict`` mapping words to exact ``Fraction`` coefficients (zero coefficients
are never stored). The empty word ``""`` is the unit.

The Lie bracket is the commutator ``[a, b] = ab − ba``. The free Lie algebra inside the free
associative algebra has the *Lyndon basis*: for every Lyndon word w (a word strictly smaller
than each of its proper non-empty suffixes) one bracket P(w), given by the *standard
bracketing*:

    P(a) = a for a letter a;
    P(w) = [P(u), P(v)] where w = uv and v is the longest proper suffix of w that is a Lyndon
    word (the standard factorisation; u is then Lyndon too).

Examples: P(XY) = [X,Y], P(XXY) = [X,[X,Y]], P(XYY) = [[X,Y],Y], P(XXYY) = [X,[[X,Y],Y]].
Expanded into words, P(w) = w + (a combination of words that are anagrams of w and
lexicographically greater than w) (Reutenauer, *Free Lie algebras*, Thm 5.1). This triangular
shape lets ``lie_coordinates`` read off the coordinates of a Lie polynomial exactly, one Lyndon
word at a time, without solving a dense linear system.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterator
from fractions import Fraction
from functools import cache

Poly = dict[str, Fraction]
"""Coefficients are Fractions; the arithmetic below works unchanged on ints too."""


class NotALiePolynomialError(ValueError):
    """A polynomial handed to ``lie_coordinates`` is not in the free Lie algebra."""


def add_into(target: Poly, other: Poly, scale: Fraction | int = 1) -> None:
    """target += scale · other, dropping coefficients that cancel to zero."""
    for word, c in other.items():
        value = target.get(word, 0) + scale * c
        if value:
            target[word] = value
        else:
            target.pop(word, None)


def mul(a: Poly, b: Poly, max_degree: int | None = None) -> Poly:
    """The product ab (concatenation of words), keeping words of length ≤ ``max_degree``."""
    out: Poly = {}
    for u, cu in a.items():
        room = None if max_degree is None else max_degree - len(u)
        if room is not None and room < 0:
            continue
        for v, cv in b.items():
            if room is not None and len(v) > room:
                continue
            w = u + v
            value = out.get(w, 0) + cu * cv
            if value:
                out[w] = value
            else:
                out.pop(w, None)
    return out


def commutator(a: Poly, b: Poly) -> Poly:
    """[a, b] = ab − ba."""
    out = mul(a, b)
    add_into(out, mul(b, a), -1)
    return out


def is_lyndon(word: str) -> bool:
    """True when ``word`` is non-empty and strictly smaller than each proper suffix."""
    return bool(word) and all(word < word[i:] for i in range(1, len(word)))


def lyndon_words(letters: str, length: int) -> Iterator[str]:
    """All Lyndon words of exactly ``length`` over ``letters``, in increasing lexicographic order.

    Duval's algorithm (1988): it visits the Lyndon words of length ≤ ``length`` in order; we keep
    those of the requested length.
    """
    alphabet = "".join(sorted(set(letters)))
    if length < 1 or not alphabet:
        return
    last = alphabet[-1]
    index = {a: i for i, a in enumerate(alphabet)}
    w = [alphabet[0]]
    while w:
        if len(w) == length:
            yield "".join(w)
        m = len(w)
        while len(w) < length:
            w.append(w[len(w) - m])
        while w and w[-1] == last:
            w.pop()
        if w:
            w[-1] = alphabet[index[w[-1]] + 1]


def standard_factorisation(word: str) -> tuple[str, str]:
    """w = uv with v the longest proper Lyndon suffix of the Lyndon word w (length ≥ 2)."""
    if len(word) < 2 or not is_lyndon(word):
        raise ValueError(f"standard factorisation needs a Lyndon word of length ≥ 2, got {word!r}")
    for i in range(1, len(word)):
        if is_lyndon(word[i:]):
            return word[:i], word[i:]
    raise AssertionError("unreachable: the last letter is always a Lyndon suffix")


@cache
def bracket_string(word: str) -> str:
    """The standard bracketing P(w) written with letters, commas and square brackets."""
    if len(word) == 1:
        return word
    u, v = standard_factorisation(word)
    return f"[{bracket_string(u)},{bracket_string(v)}]"


@cache
def _expand(word: str) -> tuple[tuple[str, int], ...]:
    if len(word) == 1:
        return ((word, 1),)
    u, v = standard_factorisation(word)
    return tuple(sorted(commutator(dict(_expand(u)), dict(_expand(v))).items()))


def expand_lyndon(word: str) -> dict[str, int]:
    """P(w) expanded into words (integer coefficients)."""
    return dict(_expand(word))


def lie_coordinates(poly: Poly) -> list[tuple[str, Fraction]]:
    """Coordinates of the Lie polynomial ``poly`` in the Lyndon basis.

    Returns ``[(lyndon_word, coefficient), …]`` with non-zero coefficients, ordered by degree,
    then lexicographically. Uses the triangularity P(w) = w + (greater words): if
    rest = Σ c_l P(l), its smallest word (shortest first, then lexicographic) is the smallest l
    with c_l ≠ 0, with coefficient c_l; subtract c_l P(l) and repeat. The smallest word only
    grows, so this ends; if it is ever not a Lyndon word, ``poly`` was not a Lie polynomial and
    ``NotALiePolynomialError`` says so, so a wrong input cannot pass silently.
    """
    rest = {w: c for w, c in poly.items() if c}  # Fractions, or ints for integer polynomials
    if "" in rest:
        raise NotALiePolynomialError("a Lie polynomial has no constant term")
    # a heap of (length, word) finds the smallest word; entries of words that have cancelled
    # since they were pushed are skipped when they come up
    heap = [(len(w), w) for w in rest]
    heapq.heapify(heap)
    out: list[tuple[str, Fraction]] = []
    while heap:
        _, word = heapq.heappop(heap)
        c = rest.get(word)
        if not c:
            continue
        if not is_lyndon(word):
            raise NotALiePolynomialError(
                f"not a Lie polynomial: its smallest remaining word {word!r} (coefficient {c}) "
                f"is not a Lyndon word"
            )
        out.append((word, c))
        for u, cu in _expand(word):
            value = rest.get(u, 0) - c * cu
            if value:
                if u not in rest:
                    heapq.heappush(heap, (len(u), u))
                rest[u] = value
            else:
                rest.pop(u, None)
    return out
