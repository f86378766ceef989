"""The Baker–Campbell–Hausdorff series Z = log(exp X exp Y) with exact rational coefficients.

Z = Σ_n Z_n, Z_n homogeneous of degree n in X and Y, each Z_n a Lie polynomial. We write Z_n in
the Lyndon basis over X < Y with the standard bracketing (``reference.symbolic.freelie``), so
the series is canonical and unique:

    Z = X + Y + 1/2 [X,Y] + 1/12 [X,[X,Y]] + 1/12 [[X,Y],Y] + 1/24 [X,[[X,Y],Y]] + …

(1/12 [[X,Y],Y] is the textbook −1/12 [Y,[X,Y]]; 1/24 [X,[[X,Y],Y]] is −1/24 [Y,[X,[X,Y]]].)
The bracket is the commutator [A, B] = AB − BA.

How: the homogeneous parts of Z are computed in the free associative algebra truncated at the
degree, from exp X exp Y = Σ X^i Y^j / (i! j!) and log(1 + W) = Σ_k (−1)^{k+1} W^k / k, in
exact integer arithmetic over one denominator per degree (``scaled_log_exp_x_exp_y``); each
Z_n is then reduced to Lyndon coordinates by the triangular elimination of
``freelie.lie_coordinates``, which fails loudly if anything is left over. Degree 8 takes
milliseconds, 10 about 0.1 s, 12 about a second, 14 several seconds; the cost grows about
fourfold to eightfold per degree beyond (2^n words of degree n).

Each homogeneous part is cached on disk, one JSON file per degree, in ``$LIEVERIFY_CACHE_DIR``
(default ``~/.cache/lieverify``) under ``bch/``. Entries carry a format version and a SHA-256
of their content; an entry that does not parse or does not verify is recomputed and replaced.
Files are written atomically (temporary file in the same directory, then ``os.replace``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from reference import atomic
from reference.symbolic import freelie

LETTERS = "XY"
CACHE_VERSION = 1
CACHE_FORMAT = "lieverify-bch-homogeneous-part"
MAX_DEGREE = 20
"""Largest degree accepted (the free algebra has 2^n words of degree n)."""


@dataclass(frozen=True)
class BCHTerm:
    """coefficient · P(word): one term of the BCH series in the Lyndon basis."""

    coefficient: Fraction
    bracket: str  # e.g. "[X,[X,Y]]"; degree-1 terms are "X" and "Y"
    degree: int
    word: str  # the Lyndon word whose standard bracketing is ``bracket``

    def __str__(self) -> str:
        return f"{self.coefficient} {self.bracket}"


def check_degree(degree: Any) -> int:
    """``degree`` as an int in 1..MAX_DEGREE, or a ValueError that names the value."""
    if isinstance(degree, bool) or not isinstance(degree, int):
        raise ValueError(f"BCH degree must be an integer, got {degree!r}")
    if not 1 <= degree <= MAX_DEGREE:
        raise ValueError(f"BCH degree must be between 1 and {MAX_DEGREE}, got {degree}")
    return degree


# --- the series in the free associative algebra -------------------------------------------

Graded = list[freelie.Poly]  # index d holds the homogeneous part of degree d


def _within(word: str, at_most: tuple[str, int] | None) -> bool:
    return at_most is None or word.count(at_most[0]) <= at_most[1]


def _scaled_w(degree: int, at_most: tuple[str, int] | None) -> list[dict[str, int]]:
    """d! · W_d = Σ_{i+j=d} binom(d, i) X^i Y^j: the parts of W = exp X exp Y − 1, as integers."""
    s: list[dict[str, int]] = [{} for _ in range(degree + 1)]
    for d in range(1, degree + 1):
        for i in range(d + 1):
            word = "X" * i + "Y" * (d - i)
            if _within(word, at_most):
                s[d][word] = math.comb(d, i)
    return s


def scaled_log_exp_x_exp_y(
    degree: int, at_most: tuple[str, int] | None = None
) -> list[tuple[dict[str, int], int]]:
    """(integer word polynomial, denominator) for each Z_n, n = 0 … degree, Z_n = poly / den.

    log(1 + W) = Σ_{k=1}^{degree} (−1)^{k+1} W^k / k; W has no constant term, so W^k starts at
    degree k and the sum can stop at k = degree. Exact integer arithmetic instead of fractions
    (several times faster): T_{k,n} = n! · (W^k)_n is an integer polynomial (its coefficients
    are multinomials) with T_{1,n} = n! W_n and T_{k+1,n} = Σ_a binom(n, a) T_{k,a} · T_{1,n−a};
    then n! · lcm(1..n) · Z_n = Σ_k (−1)^{k+1} (lcm(1..n)/k) T_{k,n}.

    With ``at_most = (letter, m)`` only words with at most m of that letter are kept: the series
    is graded by the number of each letter, so the parts kept are exact.
    """
    degree = check_degree(degree)
    s = _scaled_w(degree, at_most)
    lcm = [1] * (degree + 1)
    for n in range(2, degree + 1):
        lcm[n] = math.lcm(lcm[n - 1], n)
    z: list[dict[str, int]] = [{} for _ in range(degree + 1)]
    power = s
    for k in range(1, degree + 1):
        for n in range(k, degree + 1):
            freelie.add_into(z[n], power[n], (1 if k % 2 else -1) * (lcm[n] // k))
        if k == degree:
            break
        nxt: list[dict[str, int]] = [{} for _ in range(degree + 1)]
        for n in range(k + 1, degree + 1):
            for a in range(k, n):
                if not power[a]:
                    continue
                product = freelie.mul(power[a], s[n - a])
                if at_most is not None:
                    product = {w: c for w, c in product.items() if _within(w, at_most)}
                freelie.add_into(nxt[n], product, math.comb(n, a))
        power = nxt
    return [(z[n], math.factorial(n) * lcm[n]) for n in range(degree + 1)]


def log_exp_x_exp_y(degree: int, at_most: tuple[str, int] | None = None) -> Graded:
    """The homogeneous parts Z_0 … Z_degree of log(exp X exp Y) as word polynomials (Fractions)."""
    return [
        {w: Fraction(c, den) for w, c in poly.items()}
        for poly, den in scaled_log_exp_x_exp_y(degree, at_most)
    ]


def homogeneous_part(z_n: dict[str, int], denominator: int, n: int) -> list[BCHTerm]:
    """The Lyndon-basis terms of one homogeneous Lie polynomial z_n / denominator of degree n.

    P(w) has integer coefficients and leading coefficient 1, so the reduction stays in
    integers and only the coordinates are divided at the end.
    """
    return [
        BCHTerm(Fraction(c, denominator), freelie.bracket_string(word), n, word)
        for word, c in freelie.lie_coordinates(z_n)
    ]


def compute(degree: int) -> list[list[BCHTerm]]:
    """Homogeneous parts 1..degree (index 0 is empty), computed from scratch, no cache."""
    z = scaled_log_exp_x_exp_y(degree)
    return [[]] + [homogeneous_part(*z[n], n) for n in range(1, degree + 1)]


def bch_linear(letter: str, degree: int) -> list[BCHTerm]:
    """The terms of the series of degree exactly 1 in ``letter`` ("X" or "Y"), up to ``degree``.

    Linear in Y it is Σ_n c_n P(X^n Y) = Σ_n c_n ad_X^n Y; linear in X, Σ_n c_n P(X Y^n) with
    P(X Y^n) = [[X,Y],…,Y] = (−1)^n ad_Y^n X. Only words with at most one ``letter`` are
    computed, so this is cheap up to ``MAX_DEGREE`` (not cached).
    """
    if letter not in LETTERS:
        raise ValueError(f"letter must be 'X' or 'Y', got {letter!r}")
    z = scaled_log_exp_x_exp_y(degree, at_most=(letter, 1))
    terms: list[BCHTerm] = []
    for n in range(1, len(z)):
        poly, den = z[n]
        terms += homogeneous_part({w: c for w, c in poly.items() if w.count(letter) == 1}, den, n)
    return terms


# --- disk cache ------------------------------------------------------------------------------


def cache_dir() -> Path:
    """``$LIEVERIFY_CACHE_DIR`` or ``~/.cache/lieverify``: the root of the on-disk caches."""
    root = os.environ.get("LIEVERIFY_CACHE_DIR")
    return Path(root) if root else Path.home() / ".cache" / "lieverify"


def cache_path(n: int, root: Path | None = None) -> Path:
    return (root or cache_dir()) / "bch" / f"v{CACHE_VERSION}-degree-{n:02d}.json"


def _digest(degree: int, terms: list[list[str]]) -> str:
    payload = json.dumps([CACHE_FORMAT, CACHE_VERSION, degree, terms], separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()


def _encode(n: int, part: list[BCHTerm]) -> str:
    terms = [[t.word, str(t.coefficient)] for t in part]
    entry = {
        "format": CACHE_FORMAT,
        "version": CACHE_VERSION,
        "degree": n,
        "terms": terms,
        "sha256": _digest(n, terms),
    }
    return json.dumps(entry, indent=1) + "\n"


def _decode(n: int, text: str) -> list[BCHTerm] | None:
    """The cached part, or None when the entry is corrupt, stale or not for degree n."""
    try:
        entry = json.loads(text)
        if not isinstance(entry, dict) or entry.get("format") != CACHE_FORMAT:
            return None
        if entry.get("version") != CACHE_VERSION or entry.get("degree") != n:
            return None
        terms = entry["terms"]
        if entry.get("sha256") != _digest(n, terms):
            return None
        order = {w: i for i, w in enumerate(freelie.lyndon_words(LETTERS, n))}
        part = []
        last = -1
        for word, coefficient in terms:
            # a digest can be recomputed by hand; the words must still be the basis, in order
            if order.get(word, -1) <= last:
                return None
            last = order[word]
            c = Fraction(coefficient)
            if not c:
                return None
            part.append(BCHTerm(c, freelie.bracket_string(word), n, word))
        return part
    except (ValueError, TypeError, KeyError, ZeroDivisionError):
        return None


def _write_atomic(path: Path, text: str) -> None:
    atomic.write_text(path, text)


def _read_cached(n: int, root: Path) -> list[BCHTerm] | None:
    try:
        text = cache_path(n, root).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    return _decode(n, text)


# --- public API ------------------------------------------------------------------------------


def bch_parts(degree: int, *, cache: bool = True, root: Path | None = None) -> list[list[BCHTerm]]:
    """Homogeneous parts Z_1 … Z_degree (list index = degree; index 0 is empty).

    With ``cache`` the parts are read from, and missing or corrupt ones written to, the disk
    cache under ``root`` (default ``cache_dir()``).
    """
    degree = check_degree(degree)
    if not cache:
        return compute(degree)
    root = root or cache_dir()
    parts: list[list[BCHTerm] | None] = [[]] + [_read_cached(n, root) for n in range(1, degree + 1)]
    missing = [n for n in range(1, degree + 1) if parts[n] is None]
    if missing:
        # the log needs every degree below the highest missing one anyway
        fresh = compute(max(missing))
        for n in missing:
            parts[n] = fresh[n]
            try:
                _write_atomic(cache_path(n, root), _encode(n, fresh[n]))
            except OSError:
                pass  # an unwritable cache costs time, not correctness
    return [p if p is not None else [] for p in parts]


def bch(degree: int, *, cache: bool = True, root: Path | None = None) -> list[BCHTerm]:
    """The BCH series log(exp X exp Y) truncated after degree ``degree``, in the Lyndon basis.

    Terms with non-zero coefficient, ordered by degree, then by Lyndon word (X < Y).
    """
    return [t for part in bch_parts(degree, cache=cache, root=root) for t in part]


def expand(terms: Sequence[BCHTerm]) -> freelie.Poly:
    """The series written out as a polynomial in words (for checks against word expansions)."""
    out: freelie.Poly = {}
    for t in terms:
        freelie.add_into(out, freelie.expand_lyndon(t.word), t.coefficient)
    return out


# --- evaluation on matrices -----------------------------------------------------------------


@dataclass(frozen=True)
class Backend:
    """The arithmetic ``bch_eval`` needs: a bracket, scalar × matrix by a Fraction, a sum."""

    bracket: Callable[[Any, Any], Any]
    scale: Callable[[Fraction, Any], Any]
    add: Callable[[Any, Any], Any]


def _numpy_backend() -> Backend:
    return Backend(
        bracket=lambda a, b: a @ b - b @ a,
        scale=lambda c, m: float(c) * m,  # float(Fraction) is correctly rounded
        add=lambda a, b: a + b,
    )


def _mpmath_backend() -> Backend:
    import mpmath

    return Backend(
        bracket=lambda a, b: a * b - b * a,
        scale=lambda c, m: (mpmath.mpf(c.numerator) / c.denominator) * m,
        add=lambda a, b: a + b,
    )


def _sympy_backend() -> Backend:
    import sympy

    return Backend(
        bracket=lambda a, b: a * b - b * a,
        scale=lambda c, m: sympy.Rational(c.numerator, c.denominator) * m,
        add=lambda a, b: a + b,
    )


def backend_for(x: Any) -> Backend:
    """The backend for numpy arrays, mpmath matrices or sympy matrices."""
    module = type(x).__module__.split(".")[0]
    if module == "numpy":
        return _numpy_backend()
    if module == "mpmath":
        return _mpmath_backend()
    if module == "sympy":
        return _sympy_backend()
    raise TypeError(
        f"bch_eval: no backend for {type(x).__name__}; pass backend=Backend(bracket, scale, add)"
    )


def bch_eval(terms: Sequence[BCHTerm], X: Any, Y: Any, *, backend: Backend | None = None) -> Any:
    """Σ coefficient · P(word)(X, Y): the truncated series evaluated on two matrices.

    P(word) is built from the standard factorisation with ``backend.bracket``; brackets shared
    between terms are computed once.
    """
    if not terms:
        raise ValueError("bch_eval: no terms to evaluate")
    be = backend or backend_for(X)
    values: dict[str, Any] = {"X": X, "Y": Y}

    def value(word: str) -> Any:
        if word not in values:
            u, v = freelie.standard_factorisation(word)
            values[word] = be.bracket(value(u), value(v))
        return values[word]

    total = None
    for t in terms:
        term = be.scale(t.coefficient, value(t.word))
        total = term if total is None else be.add(total, term)
    return total


def to_json(terms: Sequence[BCHTerm]) -> dict[str, list[dict[str, str]]]:
    """``{"terms": [{"coefficient": "1/12", "bracket": "[X,[X,Y]]"}, …]}``."""
    return {"terms": [{"coefficient": str(t.coefficient), "bracket": t.bracket} for t in terms]}
