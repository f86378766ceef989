"""The truncated BCH series on so(3) matrices: its error falls as t^(N+1) (mpmath, 50 digits)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from reference.symbolic import bch

DPS = 50
A = [0.3, -0.7, 0.5]
B = [-0.4, 0.2, 0.9]
TS = [0.04 * 2.0**-k for k in range(5)]


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LIEVERIFY_CACHE_DIR", str(tmp_path / "cache"))


def _skew(v, ctx):
    x, y, z = (ctx.mpf(c) for c in v)
    return ctx.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _slope(ts, errors):
    xs = [math.log(t) for t in ts]
    ys = [float(mpmath.log(e)) for e in errors]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


@pytest.fixture(scope="module")
def reference_logs():
    """logm(expm(tX) expm(tY)) for each t, computed once at 50 digits."""
    with mpmath.workdps(DPS):
        out = []
        for t in TS:
            x, y = t * _skew(A, mpmath.mp), t * _skew(B, mpmath.mp)
            out.append((x, y, mpmath.logm(mpmath.expm(x) * mpmath.expm(y))))
        return out


@pytest.mark.parametrize("n", range(1, 9))
def test_truncation_error_has_order_n_plus_one(n, reference_logs):
    terms = bch.bch(n)
    with mpmath.workdps(DPS):
        errors = [mpmath.mnorm(z - bch.bch_eval(terms, x, y), 1) for x, y, z in reference_logs]
    assert all(e > mpmath.mpf(10) ** (5 - DPS) for e in errors)  # far above the working noise
    assert _slope(TS, errors) == pytest.approx(n + 1, abs=0.15)


def test_degree_ten_is_closer_than_degree_eight(reference_logs):
    x, y, z = reference_logs[0]
    with mpmath.workdps(DPS):
        e8 = mpmath.mnorm(z - bch.bch_eval(bch.bch(8), x, y), 1)
        e10 = mpmath.mnorm(z - bch.bch_eval(bch.bch(10), x, y), 1)
    # one more order of t = 0.04 per degree, with a generous constant
    assert e10 < e8 * 0.04


def test_numpy_backend_agrees_with_mpmath():
    rng = np.random.default_rng(7)
    terms = bch.bch(8)
    for _ in range(5):
        a, b = rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3
        xf = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        yf = np.array([[0, -b[2], b[1]], [b[2], 0, -b[0]], [-b[1], b[0], 0]])
        got = bch.bch_eval(terms, xf, yf)
        with mpmath.workdps(DPS):
            exact = bch.bch_eval(terms, _skew(a, mpmath.mp), _skew(b, mpmath.mp))
            expected = np.array(exact.tolist(), dtype=float)
        assert np.max(np.abs(got - expected)) < 1e-15


def test_bch_eval_rejects_unknown_types_and_no_terms():
    with pytest.raises(TypeError, match="backend"):
        bch.bch_eval(bch.bch(2), [[0]], [[0]])
    with pytest.raises(ValueError, match="no terms"):
        bch.bch_eval([], np.zeros((3, 3)), np.zeros((3, 3)))


def test_sympy_backend_is_exact_on_nilpotent_matrices():
    # strictly upper triangular 3x3 matrices: every bracket of degree ≥ 3 vanishes, so
    # log(exp X exp Y) = X + Y + [X,Y]/2 exactly, and the series must say so to any degree
    import sympy as sp

    x = sp.Matrix([[0, 1, 2], [0, 0, 3], [0, 0, 0]])
    y = sp.Matrix([[0, 5, -1], [0, 0, 7], [0, 0, 0]])
    z = bch.bch_eval(bch.bch(6), x, y)
    assert z == x + y + (x * y - y * x) / 2
    direct = (sp.eye(3) + x + x**2 / 2) * (sp.eye(3) + y + y**2 / 2) - sp.eye(3)
    assert z == direct - direct**2 / 2  # log(1 + W), W³ = 0
