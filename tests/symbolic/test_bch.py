"""The BCH series: exact coefficients against independent expansions and textbook values."""

from __future__ import annotations

from fractions import Fraction

import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from reference.symbolic import bch, freelie

X, Y = sp.symbols("X Y", commutative=False)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path / "cache"))


# --- an independent word expansion: sympy non-commutative series arithmetic ---------------


def _degree(monomial: sp.Expr) -> int:
    d = 0
    for f in sp.Mul.make_args(monomial):
        if f in (X, Y):
            d += 1
        elif f.is_Pow and f.base in (X, Y):
            d += int(f.exp)
    return d


def _series_mul(a: dict, b: dict, n: int) -> dict:
    out: dict = {}
    for ma, ca in a.items():
        da = _degree(ma)
        for mb, cb in b.items():
            if da + _degree(mb) <= n:
                m = ma * mb
                out[m] = out.get(m, 0) + ca * cb
    return {m: c for m, c in out.items() if c != 0}


def _sympy_log_exp_exp(n: int) -> dict:
    """log(exp X exp Y) up to degree n as {non-commutative monomial: Rational}."""
    ex = {X**i: sp.Rational(1, sp.factorial(i)) for i in range(n + 1)}
    ey = {Y**i: sp.Rational(1, sp.factorial(i)) for i in range(n + 1)}
    w = _series_mul(ex, ey, n)
    w.pop(sp.Integer(1))
    z: dict = {}
    power = {sp.Integer(1): sp.Integer(1)}
    for k in range(1, n + 1):
        power = _series_mul(power, w, n)
        for m, c in power.items():
            z[m] = z.get(m, 0) + sp.Rational((-1) ** (k + 1), k) * c
    return {m: c for m, c in z.items() if c != 0}


def _parse(bracket: str) -> sp.Expr:
    """'[A,B]' -> A*B - B*A on sympy non-commutative symbols, from the string alone."""
    def parse(i: int) -> tuple[sp.Expr, int]:
        if bracket[i] in "XY":
            return (X if bracket[i] == "X" else Y), i + 1
        assert bracket[i] == "[", bracket
        a, i = parse(i + 1)
        assert bracket[i] == ",", bracket
        b, i = parse(i + 1)
        assert bracket[i] == "]", bracket
        return a * b - b * a, i + 1

    expr, end = parse(0)
    assert end == len(bracket), bracket
    return expr


def _as_monomials(expr: sp.Expr) -> dict:
    return {m: c for m, c in sp.expand(expr).as_coefficients_dict().items() if c != 0}


def _series_from_brackets(terms) -> sp.Expr:
    return sp.Add(*[sp.Rational(t.coefficient.numerator, t.coefficient.denominator)
                    * _parse(t.bracket) for t in terms])


def test_bracket_series_expands_to_the_independent_word_series():
    n = 8
    expected = _sympy_log_exp_exp(n)
    got = _as_monomials(_series_from_brackets(bch.bch(n)))
    assert got == expected


def test_word_expansion_of_the_library_agrees_with_sympy():
    n = 7
    expected = _sympy_log_exp_exp(n)
    words = bch.expand(bch.bch(n))
    got = {}
    for w, c in words.items():
        got[sp.Mul(*[X if a == "X" else Y for a in w])] = sp.Rational(c.numerator, c.denominator)
    assert got == expected


# --- textbook coefficients ----------------------------------------------------------------


def _part(n: int) -> sp.Expr:
    return _series_from_brackets([t for t in bch.bch(n) if t.degree == n])


def _br(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    return a * b - b * a


def test_textbook_low_degrees():
    # Z = X + Y + 1/2[X,Y] + 1/12[X,[X,Y]] − 1/12[Y,[X,Y]] − 1/24[Y,[X,[X,Y]]] + …
    R = sp.Rational
    assert sp.expand(_part(1) - (X + Y)) == 0
    assert sp.expand(_part(2) - R(1, 2) * _br(X, Y)) == 0
    assert sp.expand(_part(3) - R(1, 12) * _br(X, _br(X, Y)) + R(1, 12) * _br(Y, _br(X, Y))) == 0
    assert sp.expand(_part(4) + R(1, 24) * _br(Y, _br(X, _br(X, Y)))) == 0


def test_textbook_degree_five():
    R = sp.Rational
    b = _br
    z5 = (
        -R(1, 720) * (b(Y, b(Y, b(Y, b(Y, X)))) + b(X, b(X, b(X, b(X, Y)))))
        + R(1, 360) * (b(X, b(Y, b(Y, b(Y, X)))) + b(Y, b(X, b(X, b(X, Y)))))
        + R(1, 120) * (b(Y, b(X, b(Y, b(X, Y)))) + b(X, b(Y, b(X, b(Y, X)))))
    )
    assert sp.expand(_part(5) - z5) == 0


def test_lyndon_coordinates_of_the_first_terms():
    terms = {t.bracket: t.coefficient for t in bch.bch(4)}
    assert terms == {
        "X": 1, "Y": 1, "[X,Y]": Fraction(1, 2), "[X,[X,Y]]": Fraction(1, 12),
        "[[X,Y],Y]": Fraction(1, 12), "[X,[[X,Y],Y]]": Fraction(1, 24),
    }


def test_linear_part_in_y_is_bernoulli():
    # Z = X + ad_X / (1 − exp(−ad_X)) Y + O(Y²): the coefficient of ad_X^n Y is the n-th Taylor
    # coefficient of x / (1 − e^{−x})
    n = 14
    x = sp.Symbol("x")
    taylor = sp.series(x / (1 - sp.exp(-x)), x, 0, n).removeO()
    expected = [taylor.coeff(x, k) for k in range(n)]
    linear = {t.word: t.coefficient for t in bch.bch_linear("Y", n)}
    got = [linear.get("X" * k + "Y", 0) for k in range(n)]
    assert [sp.Rational(c) for c in got] == expected
    assert set(linear) <= {"X" * k + "Y" for k in range(n)}
    # and the same numbers as in the full series
    full = {t.word: t.coefficient for t in bch.bch(8) if t.word.count("Y") == 1}
    assert full == {w: c for w, c in linear.items() if len(w) <= 8}


def test_linear_part_in_x_matches_full_series():
    full = {t.word: t.coefficient for t in bch.bch(9) if t.word.count("X") == 1}
    linear = {t.word: t.coefficient for t in bch.bch_linear("X", 9)}
    assert linear == full


def test_ordering_is_degree_then_lyndon_order():
    terms = bch.bch(9)
    keys = [(t.degree, t.word) for t in terms]
    assert keys == sorted(keys)
    assert all(freelie.is_lyndon(t.word) and len(t.word) == t.degree for t in terms)
    assert all(t.coefficient != 0 for t in terms)
    assert all(freelie.bracket_string(t.word) == t.bracket for t in terms)


def test_degree_ten_runs():
    terms = bch.bch(10, cache=False)
    assert max(t.degree for t in terms) == 10
    # the series is a Lie polynomial: reducing its word expansion gives back the terms
    coords = freelie.lie_coordinates(bch.expand(terms))
    assert [(t.word, t.coefficient) for t in terms] == coords


def test_word_coefficients_have_the_symmetries_of_log_exp_exp():
    # e^{−Y} e^{−X} = (e^X e^Y)^{−1}: Z(−Y, −X) = −Z(X, Y), so c(swap w) = (−1)^{|w|+1} c(w);
    # reversing products maps e^X e^Y to e^Y e^X: c(reversed w) = c(swap w)
    words = bch.expand(bch.bch(10))
    swap = str.maketrans("XY", "YX")
    for w, c in words.items():
        assert words.get(w.translate(swap)) == (-1) ** (len(w) + 1) * c
        assert words.get(w[::-1]) == words.get(w.translate(swap))


@pytest.mark.parametrize("bad", [0, -1, 21, 2.0, "3", True, None])
def test_bad_degree(bad):
    with pytest.raises(ValueError, match="degree"):
        bch.bch(bad)


# --- the Lyndon basis -----------------------------------------------------------------------


def _witt(n: int, k: int = 2) -> int:
    """Number of Lyndon words of length n on k letters: (1/n) Σ_{d | n} μ(d) k^(n/d)."""
    return sum(sp.mobius(d) * k ** (n // d) for d in sp.divisors(n)) // n


@pytest.mark.parametrize("n", range(1, 13))
def test_lyndon_word_count_is_witts_formula(n):
    words = list(freelie.lyndon_words("XY", n))
    assert len(words) == _witt(n)
    assert words == sorted(set(words))
    brute = sorted(
        w for w in ("".join("XY"[(m >> i) & 1] for i in reversed(range(n))) for m in range(2**n))
        if all(w < w[i:] for i in range(1, n))
    )
    assert words == brute


def test_standard_bracketing_examples():
    assert freelie.bracket_string("XY") == "[X,Y]"
    assert freelie.bracket_string("XXY") == "[X,[X,Y]]"
    assert freelie.bracket_string("XYY") == "[[X,Y],Y]"
    assert freelie.bracket_string("XXYY") == "[X,[[X,Y],Y]]"
    assert freelie.bracket_string("XXYXY") == "[[X,[X,Y]],[X,Y]]"
    with pytest.raises(ValueError, match="Lyndon"):
        freelie.standard_factorisation("YX")


@pytest.mark.parametrize("n", range(2, 9))
def test_bracket_is_leading_word_plus_greater_words(n):
    for w in freelie.lyndon_words("XY", n):
        p = freelie.expand_lyndon(w)
        assert p[w] == 1
        assert all(u >= w and sorted(u) == sorted(w) for u in p)


lie_combination = st.lists(
    st.tuples(
        st.integers(1, 7).flatmap(lambda n: st.sampled_from(list(freelie.lyndon_words("XY", n)))),
        st.fractions(max_denominator=50).filter(lambda c: c != 0),
    ),
    min_size=1, max_size=8, unique_by=lambda t: t[0],
)


@given(lie_combination)
def test_lie_coordinates_recovers_random_combinations(combination):
    poly: freelie.Poly = {}
    for w, c in combination:
        freelie.add_into(poly, freelie.expand_lyndon(w), c)
    expected = sorted(combination, key=lambda t: (len(t[0]), t[0]))
    assert freelie.lie_coordinates(poly) == expected


@given(lie_combination, st.text("XY", min_size=2, max_size=6), st.integers(1, 5))
def test_lie_coordinates_rejects_non_lie_polynomials(combination, word, c):
    poly: freelie.Poly = {}
    for w, k in combination:
        freelie.add_into(poly, freelie.expand_lyndon(w), k)
    # a single word of length ≥ 2 is never a Lie polynomial; nor is a Lie polynomial plus one
    freelie.add_into(poly, {word: Fraction(c)})
    with pytest.raises(freelie.NotALiePolynomialError):
        freelie.lie_coordinates(poly)
