"""J_l⁻¹(Log X) and J_r⁻¹(Log X) of an element (``jl_inv_log``, ``jr_inv_log``) in both reference
backends, against an independent mpmath computation: the principal matrix logarithm
``mpmath.logm`` of the element (its rotation block replaced by its orthogonal polar factor
R (RᵀR)^(−1/2), by ``mpmath.sqrtm``, as the reference's semantics say), then the Bernoulli
series J_l⁻¹(τ) = Σ Bₙ/n! ad(τ)ⁿ (J_r⁻¹: with −ad) with ad written out from the commutator of
the hat matrices here. Nothing of the code under test is used to build the expected values."""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.conventions import Convention
from reference.precise import Status, condition_numbers, evaluate

OPS = ("jl_inv_log", "jr_inv_log")
DOF = {"SO2": 1, "SE2": 3, "SO3": 3, "SE3": 6, "Sim3": 7, "S3": 3}


def _skew(v):
    x, y, z = v
    return mp.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def hat(group, tau):
    """The algebra matrix of a note-order tangent (Sim(3) in the [R t; 0 s⁻¹] form)."""
    if group == "SO2":
        return mp.matrix([[0, -tau[0]], [tau[0], 0]])
    if group in ("SO3", "S3"):
        return _skew(tau)
    if group == "SE2":
        return mp.matrix([[0, -tau[0], tau[1]], [tau[0], 0, tau[2]], [0, 0, 0]])
    m = mp.zeros(4, 4)
    m[0:3, 0:3] = _skew(tau[0:3])
    for i in range(3):
        m[i, 3] = tau[3 + i]
    if group == "Sim3":
        m[3, 3] = -tau[6]
    return m


def vee(group, m):
    if group == "SO2":
        return [m[1, 0]]
    if group in ("SO3", "S3"):
        return [m[2, 1], m[0, 2], m[1, 0]]
    if group == "SE2":
        return [m[1, 0], m[0, 2], m[1, 2]]
    out = [m[2, 1], m[0, 2], m[1, 0], m[0, 3], m[1, 3], m[2, 3]]
    return out + [-m[3, 3]] if group == "Sim3" else out


def ad(group, tau):
    n = DOF[group]
    x = hat(group, tau)
    a = mp.zeros(n, n)
    for j in range(n):
        e = hat(group, [1 if k == j else 0 for k in range(n)])
        col = vee(group, x * e - e * x)
        for i in range(n):
            a[i, j] = col[i]
    return a


def j_inv_series(group, tau, side):
    """Σ Bₙ/n! (±ad)ⁿ, summed until the terms fall below the working precision."""
    a = ad(group, tau) * (1 if side == "l" else -1)
    n = DOF[group]
    total, power = mp.eye(n), mp.eye(n)
    for k in range(1, 400):
        power = power * a
        b = mp.bernoulli(k)
        if b:
            term = power * (b / mp.factorial(k))
            total += term
            if k > 20 and mp.mnorm(term, 1) < mp.mpf(10) ** (-mp.mp.dps - 5):
                break
    return total


def polar(r):
    return r * mp.inverse(mp.sqrtm(r.T * r))


def element_log(group, x):
    """The principal Log (note order) of a float element in the note's layout, by logm."""
    if group == "S3":
        q = [mp.mpf(v) for v in x]
        w, v = q[0], q[1:]
        n = mp.sqrt(sum(c * c for c in q))
        w, v = w / n, [c / n for c in v]
        r = mp.matrix([[1 - 2 * (v[1] ** 2 + v[2] ** 2), 2 * (v[0] * v[1] - w * v[2]),
                        2 * (v[0] * v[2] + w * v[1])],
                       [2 * (v[0] * v[1] + w * v[2]), 1 - 2 * (v[0] ** 2 + v[2] ** 2),
                        2 * (v[1] * v[2] - w * v[0])],
                       [2 * (v[0] * v[2] - w * v[1]), 2 * (v[1] * v[2] + w * v[0]),
                        1 - 2 * (v[0] ** 2 + v[1] ** 2)]])
        return vee(group, mp.logm(r))
    k = {"SO2": 2, "SE2": 3, "SO3": 3, "SE3": 4, "Sim3": 4}[group]
    m = mp.matrix([[mp.mpf(x[i * k + j]) for j in range(k)] for i in range(k)])
    d = 2 if group in ("SO2", "SE2") else 3
    m[0:d, 0:d] = polar(m[0:d, 0:d])
    return vee(group, mp.logm(m))


def rounded_exp(group, tau):
    """A float element near Exp(τ): expm of the algebra matrix at 40 digits, rounded to
    float64 entry by entry (so not exactly in the group); S³ the quaternion (cos θ/2,
    sin(θ/2) u)."""
    with mp.workdps(40):
        if group == "S3":
            theta = mp.sqrt(sum(mp.mpf(t) ** 2 for t in tau))
            q = [mp.cos(theta / 2)] + [mp.sin(theta / 2) * mp.mpf(t) / theta for t in tau]
            return np.array([float(v) for v in q])
        e = mp.expm(hat(group, [mp.mpf(t) for t in tau]))
        return np.array([float(e[i, j]) for i in range(e.rows) for j in range(e.cols)])


def close(truth, i, expected, tol):
    got = [mp.mpf(float(h)) + mp.mpf(float(lo)) for h, lo in zip(truth.hi[i], truth.lo[i])]
    scale = max([mp.mpf(1)] + [abs(e) for e in expected])
    return max(abs(a - b) for a, b in zip(got, expected)) <= tol * scale


tangent_parts = st.tuples(
    st.sampled_from(["SO2", "SE2", "SO3", "SE3", "Sim3", "S3"]),
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: sum(c * c for c in v) > 1e-2),
    st.floats(-7, float(np.log10(3.0))),  # θ up to 3: logm is unreliable at π
    st.tuples(*[st.floats(-5, 5)] * 3),
    st.floats(-1, 1),  # λ: the Bernoulli series of Sim(3) needs |λ ± iθ| < 2π
)


def _tangent(group, u, log_theta, rho, lam):
    u = np.asarray(u) / np.linalg.norm(u)
    theta = 10.0 ** log_theta
    if group in ("SO2", "SE2"):
        rot = [theta * (1 if u[0] >= 0 else -1)]
        return rot + (list(rho[:2]) if group == "SE2" else [])
    rot = list(theta * u)
    if group in ("SO3", "S3"):
        return rot
    return rot + list(rho) + ([lam] if group == "Sim3" else [])


@settings(max_examples=24, deadline=None)
@given(parts=tangent_parts, op=st.sampled_from(OPS))
def test_matches_logm_and_the_bernoulli_series(parts, op):
    group = parts[0]
    tau = _tangent(*parts)
    x = rounded_exp(group, tau)[None, :]
    t = evaluate(group, op, [x])
    assert t.status[0] == Status.CERTIFIED and not t.branch_cut[0]
    with mp.workdps(60):
        j = j_inv_series(group, element_log(group, x[0]), op[1])
        expected = [j[i, k] for i in range(j.rows) for k in range(j.cols)]
        assert close(t, 0, expected, mp.mpf(10) ** -28), (group, op, x.tolist())
    m = evaluate(group, op, [x], backend="mpmath")
    assert m.status[0] == Status.CERTIFIED
    assert np.array_equal(m.rounded, t.rounded)


def test_convention_only_permutes():
    """[ρ, φ] order: the same matrix with rows and columns permuted, in both backends."""
    tau = [0.4, -1.1, 0.7, 2.0, -3.0, 0.5]
    x = rounded_exp("SE3", tau)[None, :]
    conv = Convention(tangent_order="rho_phi")
    perm = [3, 4, 5, 0, 1, 2]
    for op in OPS:
        note = evaluate("SE3", op, [x]).rounded.reshape(6, 6)
        for backend in ("arb", "mpmath"):
            other = evaluate("SE3", op, [x], conv, backend=backend).rounded.reshape(6, 6)
            assert np.array_equal(other, note[np.ix_(perm, perm)]), (op, backend)


@pytest.mark.parametrize("op", OPS)
def test_rotation_by_exactly_pi_is_on_the_branch_cut(op):
    """diag(1, −1, −1) is a rotation by π about x: both Logs ±π e_x are principal, so the
    value is J⁻¹ at one of them and the point is flagged, in both backends."""
    x = np.diag([1.0, -1.0, -1.0]).reshape(1, 9)
    with mp.workdps(60):
        options = []
        for sign in (1, -1):
            j = j_inv_series("SO3", [sign * mp.pi, 0, 0], op[1])
            options.append([j[i, k] for i in range(3) for k in range(3)])
        for backend in ("arb", "mpmath"):
            t = evaluate("SO3", op, [x], backend=backend)
            assert t.status[0] == Status.CERTIFIED and t.branch_cut[0], backend
            assert any(close(t, 0, e, mp.mpf(10) ** -28) for e in options), backend


def test_identity_gives_the_identity_exactly():
    for group, x in (("SO3", np.eye(3).reshape(1, 9)), ("SE3", np.eye(4).reshape(1, 16)),
                     ("S3", np.array([[1.0, 0.0, 0.0, 0.0]]))):
        for op in OPS:
            t = evaluate(group, op, [x])
            assert np.array_equal(t.rounded, np.eye(DOF[group]).reshape(1, -1)), (group, op)
            assert t.status[0] == Status.CERTIFIED


def test_condition_number_is_that_of_the_composition():
    """κ of J_r⁻¹(Log X) at a generic SO(3) element, against a central difference of the
    mpmath value (step 1e-30 relative, 60 digits) with every sign vector of the 9 entries."""
    x = rounded_exp("SO3", [0.3, -0.8, 1.2])
    (kappa,) = condition_numbers("SO3", "jr_inv_log", [x[None, :]])
    with mp.workdps(60):
        def f(row):
            j = j_inv_series("SO3", element_log("SO3", row), "r")
            return mp.matrix([j[i, k] for i in range(3) for k in range(3)])
        y = f(x)
        cols = []
        for k in range(9):
            h = mp.mpf(float(x[k])) * mp.mpf(10) ** -30
            up, down = list(map(mp.mpf, x)), list(map(mp.mpf, x))
            up[k] += h
            down[k] -= h
            cols.append((f(up) - f(down)) * (mp.mpf(float(x[k])) / (2 * h)))
        norm_y = mp.norm(y)
        best = 0
        for bits in range(2 ** 8):
            s = [1] + [1 - 2 * ((bits >> i) & 1) for i in range(8)]
            v = sum((c * si for c, si in zip(cols, s)), mp.zeros(9, 1))
            best = max(best, mp.norm(v) / norm_y)
    assert abs(kappa - float(best)) <= 1e-6 * float(best)
