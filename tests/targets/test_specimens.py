"""Every built-in specimen, run through a worker, against mpmath at 30 digits (mp_truth).

Each specimen is accurate (≤ 16 ε, normwise per point) where it should be and wrong by its
documented mechanism where it is known to break: NaN at θ = 0, cancellation for tiny θ, a
wrong sign, a wrong coefficient, loss of accuracy near π, a non-principal logarithm.
"""

from __future__ import annotations

from functools import cache

import mp_truth
import numpy as np
import pytest
from mp_truth import EPS, directions, error_eps, reference, rotation_vectors, s3_exp, so3_exp

from verify.targets import BUILTIN_TARGETS, signature
from verify.worker import WorkerClient

PI = float(np.pi)
THETAS = (0.0, 1e-300, 1e-13, 1e-10, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2,
          0.2, 0.6, 1.0, 2.0, 3.0, PI - 1e-6, 3.5, 5.0)
PER_THETA = 3  # directions per θ
LOG_THETAS = (0.0, 1e-300, 1e-13, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 0.2, 1.0, 2.0, 2.5, 3.0,
              PI - 1e-4, PI - 1e-6, PI - 1e-8, PI - 1e-10, PI - 1e-12)


class _Workers(dict):
    def __missing__(self, name):
        client = self[name] = WorkerClient(name, timeout=120)
        return client


@pytest.fixture(scope="module")
def workers():
    pool = _Workers()
    yield pool
    for client in pool.values():
        client.close()


def _call(workers, name, group, op, x, dtype="float64"):
    result = workers[name].call(group, op, [x], dtype=dtype)
    assert result.ok, result.failure
    assert result.output.shape == (len(x), signature(group, op).output)
    assert result.output.dtype == np.dtype(dtype)
    return result.output


@cache
def _grid(thetas=THETAS):
    nominal = np.repeat(thetas, PER_THETA)
    phi = rotation_vectors(nominal)
    rho = directions(len(nominal), seed=11) * 2.0
    return nominal, phi, np.concatenate([phi, rho], axis=1)


@cache
def _truth(group, op):
    _, phi, xi = _grid()
    return reference(group, op, xi if group == "SE3" else phi)


def _inputs(group):
    _, phi, xi = _grid()
    return xi if group == "SE3" else phi


def ok(lo, hi, bound=16.0):
    return ("ok", lo, hi, bound)


def nan(lo, hi):
    return ("nan", lo, hi, None)


def bad(lo, hi, at_least):
    return ("bad", lo, hi, at_least)


NAN_AT_ZERO = [nan(0.0, 1e-300), ok(1e-13, 5.0)]  # θ = sqrt(φᵀφ) underflows at 1e-300
CANCELLING_V = [nan(0.0, 1e-300), bad(1e-8, 1e-8, 1e6), bad(1e-7, 1e-5, 1e3), ok(0.2, 5.0)]
CANCELLING_V_INV = [nan(0.0, 1e-8), bad(1e-7, 1e-4, 1e6), ok(0.6, 5.0)]
EARLY = [ok(0.0, 1e-4), bad(1e-2, 0.2, 1e3), ok(0.6, 5.0)]
LATE_V = [ok(0.0, 1e-13), bad(1e-8, 1e-8, 1e6), ok(0.2, 5.0)]

EXPECTATIONS = {
    ("careful", "SO3", "exp"): [ok(0.0, 5.0)],
    ("careful", "SE3", "exp"): [ok(0.0, 5.0)],
    ("careful", "SE3", "V"): [ok(0.0, 5.0)],
    ("careful", "SE3", "V_inv"): [ok(0.0, 5.0)],
    ("careful", "S3", "exp"): [ok(0.0, 5.0)],
    ("note-eq1", "SO3", "exp"): NAN_AT_ZERO,
    ("note-eq2", "SO3", "exp"): NAN_AT_ZERO,
    ("note-eq3-raw", "SO3", "exp"): NAN_AT_ZERO,
    ("note-eq3-raw", "SE3", "V"): CANCELLING_V,
    ("note-eq3-raw", "SE3", "exp"): CANCELLING_V,
    ("note-eq3-raw", "SE3", "V_inv"): CANCELLING_V_INV,
    ("note-eq3-outer", "SO3", "exp"): NAN_AT_ZERO,
    ("note-eq3-outer", "SE3", "V"): CANCELLING_V,
    ("note-eq3-outer", "SE3", "exp"): CANCELLING_V,
    ("note-program-raw", "SO3", "exp"): NAN_AT_ZERO,
    ("note-program-raw", "SE3", "V"): CANCELLING_V,
    ("note-program-raw", "SE3", "exp"): CANCELLING_V,
    ("note-program-raw", "SE3", "V_inv"): CANCELLING_V_INV,
    # The series below θ² < ε^(1/3) (θ < 2.5e-3) removes the NaN and the cancellation of V;
    # B = (1 − cos θ)/θ² above the switch costs V a few ε only, but (12) still cancels.
    ("note-program-taylor", "SO3", "exp"): [ok(0.0, 5.0)],
    ("note-program-taylor", "SE3", "V"): [ok(0.0, 1e-3), ok(3e-3, 3e-2, 64.0), ok(0.2, 5.0)],
    ("note-program-taylor", "SE3", "exp"): [ok(0.0, 1e-3), ok(3e-3, 3e-2, 64.0), ok(0.2, 5.0)],
    ("note-program-taylor", "SE3", "V_inv"): [nan(0.0, 1e-300), ok(1e-13, 1e-3),
                                              bad(3e-3, 3e-2, 100.0), ok(0.6, 5.0)],
    ("note-program-taylor-loose", "SE3", "V"): [ok(0.0, 1e-3), bad(3e-2, 3e-2, 1e3),
                                                ok(0.6, 5.0)],
    ("note-quaternion", "S3", "exp"): NAN_AT_ZERO,
    ("note-quaternion-2nd", "S3", "exp"): [ok(0.0, 1e-6), bad(1e-3, 5.0, 1e4)],
    ("bad-no-zero-guard", "SO3", "exp"): [nan(0.0, 0.0), ok(1e-300, 5.0)],
    ("bad-no-zero-guard", "SE3", "V"): [nan(0.0, 0.0), ok(1e-300, 5.0)],
    ("bad-no-zero-guard", "S3", "exp"): [nan(0.0, 0.0), ok(1e-300, 5.0)],
    ("bad-taylor-early", "SO3", "exp"): EARLY,
    ("bad-taylor-early", "SE3", "exp"): EARLY,
    ("bad-taylor-early", "SE3", "V"): EARLY,
    ("bad-taylor-late", "SO3", "exp"): [ok(0.0, 5.0)],  # R hides B's cancellation: BΦ² ≪ ε
    ("bad-taylor-late", "SE3", "V"): LATE_V,
    ("bad-taylor-late", "SE3", "exp"): LATE_V,
    ("bad-taylor-late", "SE3", "V_inv"): [ok(0.0, 1e-13), nan(1e-10, 1e-8),
                                          bad(1e-7, 1e-4, 1e6), ok(0.6, 5.0)],
    ("bad-dropped-term", "SE3", "V"): [ok(0.0, 1e-4), bad(3e-3, 3e-2, 100.0), ok(0.2, 5.0)],
    ("bad-dropped-term", "SE3", "exp"): [ok(0.0, 1e-4), bad(3e-3, 3e-2, 100.0), ok(0.2, 5.0)],
    # V − R = −½Φ + O(θ²): θ/2 relative, 2250 ε at θ = 1e-12
    ("bad-v-is-r", "SE3", "V"): [ok(0.0, 1e-16), bad(1e-12, 5e-4, 1e3), ok(0.2, 5.0)],
}


def _check(nominal, err, out, expectations, label):
    for kind, lo, hi, bound in expectations:
        sel = (nominal >= lo) & (nominal <= hi)
        assert sel.any(), f"{label}: no sample in [{lo}, {hi}]"
        where = f"{label}, θ in [{lo:g}, {hi:g}]"
        if kind == "ok":
            worst = np.max(err[sel])
            assert worst <= bound, f"{where}: error {worst:.3g} ε > {bound} ε"
        elif kind == "nan":
            finite = np.all(np.isfinite(out[sel]), axis=1)
            assert not finite.any(), f"{where}: finite output where NaN/inf is documented"
        else:
            worst = np.max(err[sel])
            assert worst >= bound, f"{where}: error {worst:.3g} ε, expected ≥ {bound} ε"


@pytest.mark.parametrize("name, group, op", sorted(EXPECTATIONS))
def test_specimen_is_accurate_or_wrong_as_documented(workers, name, group, op):
    nominal, _, _ = _grid()
    out = _call(workers, name, group, op, _inputs(group))
    _check(nominal, error_eps(out, _truth(group, op)), out, EXPECTATIONS[(name, group, op)],
           f"{name} {group}.{op}")


def test_every_specimen_op_is_covered():
    covered = {(n, g, o) for n, g, o in EXPECTATIONS} | {
        ("note-eq5", "SO3", "exp"), ("note-eq6", "SO3", "exp"),
        ("note-program-taylor-loose", "SO3", "exp"), ("note-program-taylor-loose", "SE3", "exp"),
        ("note-program-taylor-loose", "SE3", "V_inv")} | {
        ("note-group", g, o) for g in ("SO3", "SE3", "Sim3") for o in ("compose", "inverse",
                                                                      "act")} | {
        (n, g, o) for n, t in BUILTIN_TARGETS.items() for g, o in t.ops if o == "log"} | {
        # the manifold specimens: their regimes are the distance between two elements, which
        # this θ grid does not draw; tests/harness/test_runner.py gates them per regime
        ("bad-slerp-unguarded", "S3", "slerp"), ("bad-slerp-nlerp", "S3", "slerp"),
        ("bad-slerp-acos", "S3", "slerp"),
        ("bad-rminus-log-difference", "SO3", "rminus"),
        ("bad-axis-angle-acos", "SO3", "to_axis_angle"),
        # and those of to_euler are the distance to the lock: test_runner.py too
        ("bad-euler-asin", "SO3", "to_euler_zyx"), ("bad-euler-lock-cutoff", "SO3", "to_euler_zyx")}
    offered = {(n, g, o) for n, t in BUILTIN_TARGETS.items() for g, o in t.ops}
    assert offered <= covered, sorted(offered - covered)


@pytest.mark.parametrize("name, order", [("note-eq5", 3), ("note-eq6", 2)])
def test_small_angle_forms_as_printed_have_the_sign_of_r_transposed(workers, name, order):
    thetas = (0.0, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2)
    nominal = np.repeat(thetas, PER_THETA)
    phi = rotation_vectors(nominal)
    out = _call(workers, name, "SO3", "exp", phi)
    r = np.array([so3_exp(p) for p in phi])
    r_t = r.reshape(-1, 3, 3).transpose(0, 2, 1).reshape(-1, 9)
    err_r = np.max(np.abs(out - r), axis=1)
    err_rt = np.max(np.abs(out - r_t), axis=1)
    assert np.all(out[nominal == 0] == np.eye(3).ravel())
    big = nominal >= 1e-6
    # wrong by ≈ 2θ (the first-order term) against R, right to order θ^order against Rᵀ
    assert np.all(err_r[big] > 0.5 * nominal[big])
    assert np.all(err_rt[big] < nominal[big] ** order + 4 * EPS)


@pytest.mark.parametrize("theta", [0.03, 0.05, 0.08])
def test_loose_switch_shows_the_printed_c_coefficient(workers, theta):
    phi = rotation_vectors([theta] * PER_THETA)
    xi = np.concatenate([phi, np.zeros_like(phi)], axis=1)
    out = _call(workers, "note-program-taylor-loose", "SE3", "V", xi)
    diff = (out - reference("SE3", "V", xi)).reshape(-1, 3, 3)
    # The printed θ⁴/720 instead of θ⁴/5040: V is off by (1/720 − 1/5040) θ⁴ Φ², symmetric;
    # the truncation of B's series (θ⁶/40320 Φ) is in the antisymmetric part.
    symmetric = 0.5 * (diff + diff.transpose(0, 2, 1))
    hat = np.array([[[0, -z, y], [z, 0, -x], [-y, x, 0]] for x, y, z in phi])
    predicted = (1 / 720 - 1 / 5040) * theta**4 * (hat @ hat)
    np.testing.assert_allclose(symmetric, predicted, rtol=0.05,
                               atol=1e-3 * np.max(abs(predicted)))


def test_dropped_term_error_is_the_missing_term(workers):
    theta = 0.03
    phi = rotation_vectors([theta] * PER_THETA)
    xi = np.concatenate([phi, np.zeros_like(phi)], axis=1)
    diff = _call(workers, "bad-dropped-term", "SE3", "V", xi) - reference("SE3", "V", xi)
    hat = np.array([[[0, -z, y], [z, 0, -x], [-y, x, 0]] for x, y, z in phi])
    predicted = (theta**2 / 120 * (hat @ hat)).reshape(-1, 9)
    np.testing.assert_allclose(diff, predicted, rtol=0.05, atol=1e-3 * np.max(abs(predicted)))


def test_second_order_quaternion_error_is_third_order(workers):
    theta = 1e-2
    phi = rotation_vectors([theta] * PER_THETA)
    diff = _call(workers, "note-quaternion-2nd", "S3", "exp", phi) - reference("S3", "exp", phi)
    vector_error = np.linalg.norm(diff[:, 1:], axis=1)
    np.testing.assert_allclose(vector_error, theta**3 / 48, rtol=0.01)
    np.testing.assert_allclose(np.abs(diff[:, 0]), theta**4 / 384, rtol=0.01)


def _log_grid():
    nominal = np.repeat(LOG_THETAS, PER_THETA)
    return nominal, rotation_vectors(nominal, seed=5)


def _log_error(out, phi):
    scale = np.maximum(np.max(np.abs(phi), axis=1), 1e-300)
    err = np.max(np.abs(out - phi), axis=1) / (scale * EPS)
    return np.where(np.all(np.isfinite(out), axis=1), err, np.inf)


LOG_EXPECTATIONS = {
    "careful": [ok(0.0, PI)],
    "bad-log-acos": [ok(0.0, 0.0), bad(1e-300, 1e-6, 1e6), ok(0.2, 2.5),
                     bad(PI - 1e-10, PI - 1e-12, 1e-8 / EPS)],
    "bad-log-sin-div": [ok(0.0, 2.5), bad(PI - 1e-10, PI - 1e-12, 1e-8 / EPS)],
}


@pytest.mark.parametrize("name", sorted(LOG_EXPECTATIONS))
def test_so3_log(workers, name):
    """Inputs are the rotation matrices of exact φ rounded to float; φ is the reference (the
    log is well conditioned away from ‖φ‖ = π, so rounding R moves it by O(ε))."""
    nominal, phi = _log_grid()
    r = np.array([so3_exp(p) for p in phi])
    out = _call(workers, name, "SO3", "log", r)
    _check(nominal, _log_error(out, phi), out, LOG_EXPECTATIONS[name], f"{name} SO3.log")


def test_s3_log_principal_for_both_signs(workers):
    nominal, phi = _log_grid()
    q = np.array([s3_exp(p) for p in phi])
    for sign in (1, -1):
        out = _call(workers, "careful", "S3", "log", sign * q)
        _check(nominal, _log_error(out, phi), out, [ok(0.0, PI)], f"careful S3.log q·{sign}")


def test_quaternion_log_ignoring_the_sign_of_w_is_non_principal(workers):
    nominal, phi = _log_grid()
    q = np.array([s3_exp(p) for p in phi])
    good = _call(workers, "bad-quat-log-sign", "S3", "log", q)
    _check(nominal, _log_error(good, phi), good, [ok(0.0, PI)], "w ≥ 0")
    out = _call(workers, "bad-quat-log-sign", "S3", "log", -q)
    wide = nominal >= 1e-2  # ‖v‖ ≥ 1e-4: past its series, which happens to be sign-correct
    norms = np.linalg.norm(out[wide], axis=1)
    assert np.all((norms > PI) & (norms <= 2 * PI))
    back = np.array([s3_exp(p) for p in out[wide]])
    np.testing.assert_allclose(back, -q[wide], atol=64 * EPS)  # a logarithm of −q, not principal
    _check(nominal, _log_error(out, phi), out, [ok(0.0, 1e-4), bad(1e-2, PI, 1e10)], "w < 0")


def test_note_specimens_in_float32(workers):
    nominal, phi, _ = _grid((0.0, 1e-3, 0.05, 0.1, 1.0, 3.0))
    out = _call(workers, "note-program-taylor", "SO3", "exp", phi.astype(np.float32),
                dtype="float32")
    ref = np.array([so3_exp(p) for p in phi.astype(np.float32)])
    err = error_eps(out.astype(np.float64), ref) * EPS / float(np.finfo(np.float32).eps)
    assert np.max(err) <= 16
    xi = np.concatenate([phi, phi], axis=1).astype(np.float32)
    v_inv = _call(workers, "note-program-taylor", "SE3", "V_inv", xi, dtype="float32")
    assert not np.isfinite(v_inv[nominal == 0]).all(axis=1).any()  # (12) has no series: NaN


def _elements(group, n, seed):
    """Float group elements in the note's layout: rounded exps of random tangents."""
    rng = np.random.default_rng(seed)
    phi = rotation_vectors(rng.uniform(0, 3.1, n), seed=seed)
    r = np.array([so3_exp(p) for p in phi]).reshape(-1, 3, 3)
    if group == "SO3":
        return r.reshape(n, 9)
    m = np.zeros((n, 4, 4))
    m[:, :3, :3] = r
    m[:, :3, 3] = rng.normal(size=(n, 3)) * 10
    m[:, 3, 3] = 1.0 if group == "SE3" else np.exp(-rng.uniform(-3, 3, n))  # s⁻¹
    return m.reshape(n, 16)


@pytest.mark.parametrize("group", ["SO3", "SE3", "Sim3"])
def test_note_group_operations_are_accurate(workers, group):
    n, dim = 12, 3 if group == "SO3" else 4
    a, b = _elements(group, n, 1), _elements(group, n, 2)
    p = np.random.default_rng(3).normal(size=(n, 3)) * 5
    refs = {
        "compose": np.array([mp_truth.compose(x, y, dim) for x, y in zip(a, b)]),
        "inverse": np.array([mp_truth.inverse(x, dim) for x in a]),
        "act": np.array([mp_truth.act(x, q, dim) for x, q in zip(a, p)]),
    }
    inputs = {"compose": [a, b], "inverse": [a], "act": [a, p]}
    for op, ref in refs.items():
        result = workers["note-group"].call(group, op, inputs[op])
        assert result.ok, result.failure
        assert result.output.shape == ref.shape
        err = error_eps(result.output, ref)
        # the inverse formula [Rᵀ −Rᵀt] is exact only for orthogonal R: rounded R is off by ε
        assert np.max(err) <= 16, f"note-group {group}.{op}: {np.max(err):.3g} ε"
