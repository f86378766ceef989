"""Certification of the Arb reference: correct rounding against mpmath at 100 digits, the
radius encloses the exact value, a precision cap too low gives UNCERTIFIED, decimal strings,
branch cuts, and clear errors for bad input."""

from __future__ import annotations

import importlib.util
import math

import arb_expm_reference as ref
import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import ops
from reference.conventions import NOTE
from reference.precise import Status, ball, evaluate

ROTVEC = st.tuples(
    st.floats(-20, 0.9).map(lambda e: 10.0**e),
    st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
        lambda v: sum(x * x for x in v) > 1e-4),
).map(lambda t: [t[0] * x / math.sqrt(sum(y * y for y in t[1])) for x in t[1]])


def correctly_rounded(x: mp.mpf, dtype: str) -> float:
    """Round-to-nearest-even of an mpf to float64 / float32 (normal range)."""
    with mp.workprec(53 if dtype == "float64" else 24):
        return float(+x)


def assert_correctly_rounded(truth, exact_rows, dtype: str) -> None:
    assert (truth.status == Status.CERTIFIED).all()
    with mp.workdps(100):
        _check_rows(truth, exact_rows, dtype)


def _check_rows(truth, exact_rows, dtype: str) -> None:
    for i, row in enumerate(exact_rows):
        for j, x in enumerate(row):
            want = correctly_rounded(x, dtype)
            assert truth.rounded[i, j] == want, (i, j, truth.rounded[i, j], want, x)
            # the double-double and its radius enclose the exact value
            err = abs(mp.mpf(truth.hi[i, j]) + mp.mpf(truth.lo[i, j]) - x)
            assert err <= mp.mpf(truth.radius[i, j]), (i, j, err, truth.radius[i, j])


@settings(max_examples=20, deadline=None)
@given(phis=st.lists(ROTVEC, min_size=1, max_size=4), dtype=st.sampled_from(["float64", "float32"]))
def test_so3_exp_rounds_correctly(phis, dtype):
    """A certified point is correctly rounded (Ziv: the rounding is decided, not only the ball
    tight): ``rounded`` must be the correctly rounded exact value."""
    phi = np.array(phis)
    t = evaluate("SO3", "exp", [phi], dtype=dtype)
    assert t.rounded.dtype == np.dtype(dtype)
    with mp.workdps(100):
        exact = [ref.exp("SO3", NOTE, row) for row in phi]
    assert_correctly_rounded(t, exact, dtype)


@pytest.mark.parametrize(("group", "op"), [("S3", "exp"), ("SE3", "V_inv"), ("SO3", "jr_inv"),
                                           ("SE3", "jl"), ("SO2", "exp")])
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_tangent_ops_round_correctly(group, op, dtype):
    rng = np.random.default_rng(7)
    dof = ops.group(group).dof
    tau = rng.normal(size=(6, dof)) * np.array([1e-9, 1e-3, 0.5, 1, 2, 3])[:, None]
    t = evaluate(group, op, [tau], dtype=dtype)
    with mp.workdps(100):
        if op == "exp":
            exact = [ref.exp(group, NOTE, row) for row in tau]
        elif op == "V_inv":
            exact = []
            for row in tau:
                m = mp.inverse(ref.series_jacobian(ref.skew([mp.mpf(x) for x in row[:3]])))
                exact.append([m[i, j] for i in range(3) for j in range(3)])
        else:
            side, inv = op[1], op.endswith("_inv")
            exact = [ref.jacobian(group, NOTE, row, side, inv) for row in tau]
    assert_correctly_rounded(t, exact, dtype)


def test_log_rounds_correctly_near_pi():
    theta = np.array([math.pi - 2.0**-20, math.nextafter(math.pi, 0), 3.0])
    axis = np.array([0.48, -0.6, 0.64])
    x = evaluate("SO3", "exp", [theta[:, None] * axis]).rounded
    t = evaluate("SO3", "log", [x])
    with mp.workdps(100):
        exact = []
        for row, hi, lo in zip(x, t.hi, t.lo):
            start = [mp.mpf(a) + mp.mpf(b) for a, b in zip(hi, lo)]
            tau, residual = ref.log_newton("SO3", NOTE, row, start, iterations=2)
            assert residual < mp.mpf(10) ** -90
            exact.append(tau)
    assert_correctly_rounded(t, exact, "float64")


def test_a_precision_cap_too_low_is_uncertified_and_counted():
    phi = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [1.0, -2.0, 0.5]])
    t = evaluate("SO3", "exp", [phi], max_prec=24)
    # transcendental entries cannot be pinned to one float64 with 24 bits; the identity can
    assert list(t.status) == [Status.UNCERTIFIED, Status.CERTIFIED, Status.UNCERTIFIED]
    assert (t.prec == 24).all()
    assert np.isfinite(t.hi).all() and (t.radius[[0, 2]] > 0).all()
    # the same points certify with the default cap
    assert (evaluate("SO3", "exp", [phi]).status == Status.CERTIFIED).all()


def test_precision_rises_until_certified():
    """A value within 2⁻¹⁴⁰ of a float64 rounding boundary needs more than the first 128
    bits: the w-component of a quaternion product,
    1·1 − (−2⁻²⁷)(2⁻²⁶) − (−2⁻¹⁰⁰)(2⁻¹⁰⁰) = 1 + 2⁻⁵³ + 2⁻²⁰⁰, just above a midpoint."""
    a = np.array([[1.0, -(2.0**-27), -(2.0**-100), 0.0]])
    b = np.array([[1.0, 2.0**-26, 2.0**-100, 0.0]])
    t = evaluate("S3", "compose", [a, b])
    assert t.status[0] == Status.CERTIFIED and t.prec[0] == 256
    assert t.rounded[0, 0] == 1.0 + 2.0**-52
    capped = evaluate("S3", "compose", [a, b], max_prec=128)
    assert capped.status[0] == Status.UNCERTIFIED


def test_the_ball_decides_what_the_double_double_cannot():
    """1 + 2⁻⁵³ + 2⁻¹⁰⁵ is exact at 128 bits but its double-double (1 + 2⁻⁵², −2⁻⁵³ + 2⁻¹⁰⁵)
    with its rounding margin touches the midpoint; comparing the ball itself certifies it."""
    a = np.array([[1.0, 2.0**-26 + 2.0**-78, 0.0, 0.0]])
    b = np.array([[1.0, -(2.0**-27), 0.0, 0.0]])
    t = evaluate("S3", "compose", [a, b])
    assert t.status[0] == Status.CERTIFIED and t.prec[0] == 128
    assert t.rounded[0, 0] == 1.0 + 2.0**-52
    tie = evaluate("S3", "compose", [np.array([[1.0, 2.0**-26, 0.0, 0.0]]), b])
    # exactly 1 + 2⁻⁵³: a tie, rounded to even
    assert tie.status[0] == Status.CERTIFIED and tie.rounded[0, 0] == 1.0


def test_decimal_strings_have_the_requested_digits():
    phi = np.array([[0.1, 0.2, 0.3], [1e-12, 0.0, 0.0]])
    t = evaluate("SO3", "exp", [phi], decimal_digits=35)
    assert t.decimal is not None and len(t.decimal) == 2 and len(t.decimal[0]) == 9
    with mp.workdps(100):
        for row, strings in zip(phi, t.decimal):
            for x, s in zip(ref.exp("SO3", NOTE, row), strings):
                if x == 0:
                    assert s == "0"
                    continue
                assert abs(mp.mpf(s) - x) <= abs(x) * mp.mpf(10) ** -34, (s, x)
    assert evaluate("SO3", "exp", [phi]).decimal is None


def test_branch_cut_at_pi():
    x = np.array([[1.0, 0, 0, 0, -1.0, 0, 0, 0, -1.0],  # exactly π about x
                  [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]])
    t = evaluate("SO3", "log", [x])
    assert list(t.branch_cut) == [True, False]
    assert abs(abs(t.hi[0, 0]) - math.pi) < 1e-15 and t.hi[0, 1] == 0 and t.hi[0, 2] == 0
    q = evaluate("S3", "log", [np.array([[0.0, 0.0, 1.0, 0.0], [0.5, 0.5, 0.5, 0.5]])])
    assert list(q.branch_cut) == [True, False]
    s = evaluate("SO2", "log", [np.array([[-1.0, 0.0, 0.0, -1.0]])])
    assert s.branch_cut[0] and s.hi[0, 0] == math.pi


def test_s3_log_takes_the_w_nonnegative_representative():
    q = np.array([[0.5, 0.5, 0.5, 0.5], [-0.5, -0.5, -0.5, -0.5]])
    t = evaluate("S3", "log", [q])
    assert np.array_equal(t.hi[0], t.hi[1]) and np.linalg.norm(t.hi[0]) <= math.pi


def test_round_to_float32_avoids_double_rounding():
    hi = np.array([1.0 + 2.0**-24] * 3)  # halfway between the float32 values 1 and 1 + 2⁻²³
    lo = np.array([2.0**-80, -(2.0**-80), 0.0])
    got = ball.round_to(hi, lo, "float32")
    assert list(got) == [np.float32(1 + 2.0**-23), np.float32(1.0), np.float32(1.0)]


def test_a_ball_across_a_rounding_boundary_is_not_decided():
    hi = np.array([1.0, 1.0])
    lo = np.array([2.0**-53 - 2.0**-70, 2.0**-60])
    radius = np.array([2.0**-69, 2.0**-69])
    rounded = ball.round_to(hi, lo, "float64")
    assert list(ball.decided(hi, lo, radius, rounded)) == [False, True]
    # a relatively tight ball is no substitute for a decided rounding (Ziv): both are needed
    assert list(ball.tight(hi, radius, 2.0**-60)) == [True, True]
    assert list(ball.tight(hi, radius, 2.0**-80)) == [False, False]


@pytest.mark.parametrize(("args", "match"), [
    (("SO4", "exp", [np.zeros((1, 3))]), "unknown group"),
    (("SO3", "expm", [np.zeros((1, 3))]), "unknown operation"),
])
def test_unknown_group_or_op(args, match):
    with pytest.raises(ops.UnknownOpError, match=match):
        evaluate(*args)


@pytest.mark.parametrize(("inputs", "match"), [
    ([np.zeros((2, 4))], r"input 0 \(tangent\) has shape \(2, 4\)"),
    ([np.zeros((2, 3)), np.zeros((2, 3))], "takes 1 input"),
    ([np.array([[0.0, 1.0, 0.0], [0.0, np.nan, 0.0]])], r"input 0 \(tangent\), point 1, "
                                                          r"component 1: non-finite value nan"),
    ([np.array([[0.0, np.inf, 0.0]])], "non-finite value inf"),
    ([np.zeros((2, 3), dtype=np.int64)], "dtype int64"),
])
def test_bad_input_is_a_clear_value_error(inputs, match):
    with pytest.raises(ValueError, match=match):
        evaluate("SO3", "exp", inputs)


def test_mismatched_point_counts():
    with pytest.raises(ValueError, match="input 1 .* 3 points; input 0 has 2"):
        evaluate("SO3", "act", [np.zeros((2, 9)), np.zeros((3, 3))])


def test_log_of_a_non_rotation_names_the_point():
    x = np.array([np.eye(3).ravel(), np.diag([1.0, 1.0, -1.0]).ravel(),
                  np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).ravel()])
    with pytest.raises(ValueError, match=r"point 1: .*det"):
        evaluate("SO3", "log", [x[:2]])
    with pytest.raises(ValueError, match=r"point 1: .*singular"):
        evaluate("SO3", "log", [x[[0, 2]]])
    # far from the group but non-singular: projected (tests/precise/test_projection.py)
    assert evaluate("SO3", "log", [(2 * np.eye(3)).reshape(1, 9)]).status[0] == Status.CERTIFIED


def test_bad_options():
    with pytest.raises(ValueError, match="dtype"):
        evaluate("SO3", "exp", [np.zeros((1, 3))], dtype="float16")
    with pytest.raises(ValueError, match="backend"):
        evaluate("SO3", "exp", [np.zeros((1, 3))], backend="flint")


@pytest.mark.skipif(importlib.util.find_spec("reference.precise.mp") is None,
                    reason="the mpmath backend is not present")
def test_mpmath_backend_dispatch():
    phi = np.array([[0.1, 0.2, 0.3]])
    a = evaluate("SO3", "exp", [phi])
    b = evaluate("SO3", "exp", [phi], backend="mpmath")
    assert np.array_equal(a.rounded, b.rounded)


def test_empty_batch():
    t = evaluate("SE3", "exp", [np.zeros((0, 6))])
    assert t.hi.shape == (0, 16) and len(t) == 0
