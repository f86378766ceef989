"""Every derived Form against mpmath.expm / logm of the Lie-algebra matrix at 60 digits.

Coefficients come from their closed forms at 200 digits (series near θ = 0 for the
one-variable ones); references come from expm of hat matrices, J_l = Σ adⁿ/(n+1)! as a block of
expm([[ad, I], [0, 0]]) with ad taken from commutators, and matrix inverses — never from the
derived formulas. Points: θ near 0, moderate, near π on both sides, beyond π, near 2π.
"""

from __future__ import annotations

import random

import mpmath
import pytest

from reference.symbolic import s3, se2, se3, sim3, so2, so3
from tests.symbolic import mpforms as m

TOL = mpmath.mpf(10) ** -45  # ≥ 40 correct digits, at 60-digit working precision
PI = mpmath.pi


@pytest.fixture(autouse=True)
def _precision():
    with mpmath.workdps(m.DPS):
        yield


def thetas():
    with mpmath.workdps(m.DPS):
        return [mpmath.mpf("1e-7"), mpmath.mpf("0.02"), mpmath.mpf("0.9"), mpmath.mpf("2.2"),
                PI - mpmath.mpf("1e-9"), PI + mpmath.mpf("1e-6"), PI + mpmath.mpf("0.4"),
                mpmath.mpf("4.9"), 2 * PI - mpmath.mpf("0.05")]


THETA_IDS = ["1e-7", "0.02", "0.9", "2.2", "pi-1e-9", "pi+1e-6", "pi+0.4", "4.9", "2pi-0.05"]


def _axis(seed: int):
    rng = random.Random(seed)
    v = [mpmath.mpf(rng.uniform(-1, 1)) for _ in range(3)]
    n = m.norm(v)
    return [x / n for x in v]


def _vec(seed: int, n: int, scale: float = 1.0):
    rng = random.Random(1000 + seed)
    return [mpmath.mpf(rng.uniform(-scale, scale)) for _ in range(n)]


def so3_mats(phi, rho=None):
    P = m.hat3(phi)
    mats = {"Phi": P, "PhiT": P.T, "phiphiT": m.col(phi) * m.col(phi).T}
    if rho is not None:
        R = m.hat3(rho)
        mats.update(Rho=R, RhoT=R.T, rho=m.col(rho))
    return mats


def check(got, ref, what):
    err = m.max_rel_diff(m.flat(got) if hasattr(got, "rows") else [got],
                         m.flat(ref) if hasattr(ref, "rows") else [ref])
    assert err < TOL, f"{what}: relative difference {mpmath.nstr(err, 5)}"


def coeffs(form, theta, lam=None):
    return m.coefficients_for(form, theta, lam, near_zero_series=1e-3)


def jacobian_refs(ad):
    jl = m.series_jacobian(ad)
    jr = m.series_jacobian(-ad)
    return {"jl": jl, "jr": jr, "jl_inv": mpmath.inverse(jl), "jr_inv": mpmath.inverse(jr)}


# ------------------------------------------------------------------------------------ SO(3)


@pytest.mark.parametrize("k", range(9), ids=THETA_IDS)
def test_so3_exp_and_jacobians(k):
    theta = thetas()[k]
    phi = [theta * x for x in _axis(k)]
    mats = so3_mats(phi)
    R = mpmath.expm(mats["Phi"])
    for key in ("exp", "exp_outer"):
        check(m.eval_form(so3.FORMS[key], coeffs(so3.FORMS[key], theta), mats), R, key)
    ad = m.ad_from_bracket(m.hat3, lambda M: [M[2, 1], M[0, 2], M[1, 0]], phi, 3)
    refs = jacobian_refs(ad)
    refs.update(jl_outer=refs["jl"], jl_inv_outer=refs["jl_inv"])
    for op, ref in refs.items():
        if "inv" in op and abs(theta - 2 * PI) < 0.1:
            continue  # J⁻¹ is singular at 2π; tested at 2π − 0.05 below with a looser budget
        check(m.eval_form(so3.FORMS[op], coeffs(so3.FORMS[op], theta), mats), ref, op)


def test_so3_jacobian_inverse_near_two_pi():
    theta = 2 * PI - mpmath.mpf("0.05")
    phi = [theta * x for x in _axis(3)]
    mats = so3_mats(phi)
    ad = m.ad_from_bracket(m.hat3, lambda M: [M[2, 1], M[0, 2], M[1, 0]], phi, 3)
    for op, ref in jacobian_refs(ad).items():
        check(m.eval_form(so3.FORMS[op], coeffs(so3.FORMS[op], theta), mats), ref, op)


@pytest.mark.parametrize("k", [1, 2, 3], ids=THETA_IDS[1:4])
def test_so3_log_against_logm(k):
    theta = thetas()[k]
    phi = [theta * x for x in _axis(k)]
    R = mpmath.expm(m.hat3(phi))
    mats = {"R_minus_RT": R - R.T}
    got = m.eval_form(so3.LOG["phi"], coeffs(so3.LOG["phi"], theta), mats)
    check(got, mpmath.logm(R), "log")
    assert abs((R[0, 0] + R[1, 1] + R[2, 2]) - (1 + 2 * mpmath.cos(theta))) < TOL


@pytest.mark.parametrize("delta", ["-1e-3", "-1e-12", "0", "1e-6"])
def test_so3_near_pi_axis(delta):
    theta = PI + mpmath.mpf(delta)
    u = _axis(7)
    R = mpmath.expm(m.hat3([theta * x for x in u]))
    got = m.eval_form(so3.LOG["uuT"], coeffs(so3.LOG["uuT"], theta), {"R_plus_RT": R + R.T})
    check(got, m.col(u) * m.col(u).T, "uuT")


def test_so3_trace_of_exp_is_one_plus_two_cos():
    import sympy as sp

    from reference.symbolic.coefficients import THETA

    assert sp.simplify(so3.trace_of_exp() - (1 + 2 * sp.cos(THETA))) == 0


# --------------------------------------------------------------------------------------- S³


def quat_matrix(q):
    """Left multiplication by q = (w, x, y, z) as a 4×4 matrix (Hamilton product)."""
    w, x, y, z = q
    return mpmath.matrix([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


@pytest.mark.parametrize("k", [0, 1, 2, 3, 5, 7], ids=[THETA_IDS[i] for i in (0, 1, 2, 3, 5, 7)])
def test_s3_exp_is_expm_of_the_pure_quaternion(k):
    theta = thetas()[k]
    phi = [theta * x for x in _axis(k)]
    ref = mpmath.expm(quat_matrix([0] + [x / 2 for x in phi]))
    q_ref = [ref[i, 0] for i in range(4)]
    f = s3.FORMS["exp"]
    c = coeffs(f, theta)
    w = m.eval_form(f.rows[0][0], c, {}, 1)
    v = m.eval_form(f.rows[1][0], c, {"phi": m.col(phi)}, 3)
    check(mpmath.matrix([w[0, 0], v[0], v[1], v[2]]), mpmath.matrix(q_ref), "S3 exp")
    if theta < PI:
        phi_back = m.eval_form(s3.LOG["phi"], coeffs(s3.LOG["phi"], theta),
                               {"v": m.col(q_ref[1:])})
        check(phi_back, m.col(phi), "S3 log")


# ----------------------------------------------------------------------------- SO(2), SE(2)


def hat_se2(x):
    th, px, py = x
    return mpmath.matrix([[0, -th, px], [th, 0, py], [0, 0, 0]])


def vee_se2(M):
    return [M[1, 0], M[0, 2], M[1, 2]]


@pytest.mark.parametrize("theta", ["-2.9", "-1e-6", "0.4", "3.1", "4.4", "-6.2"])
def test_so2_se2(theta):
    th = mpmath.mpf(theta)
    J = mpmath.matrix([[0, -1], [1, 0]])
    rho = _vec(3, 2, 2.0)
    mats = {"Phi": th * J, "PhiT": (th * J).T, "Jrho": J * m.col(rho)}
    ref = mpmath.expm(hat_se2([th] + rho))
    R = mpmath.matrix([[ref[0, 0], ref[0, 1]], [ref[1, 0], ref[1, 1]]])
    check(m.eval_form(so2.FORMS["exp"], coeffs(so2.FORMS["exp"], th), mats, 2), R, "SO2 exp")
    check(m.eval_form(se2.FORMS["exp"], coeffs(se2.FORMS["exp"], th), mats, 2), R, "SE2 R")
    V = m.eval_form(se2.FORMS["V"], coeffs(se2.FORMS["V"], th), mats, 2)
    check(V * m.col(rho), m.col([ref[0, 2], ref[1, 2]]), "SE2 t = Vρ")
    Vi = m.eval_form(se2.FORMS["V_inv"], coeffs(se2.FORMS["V_inv"], th), mats, 2)
    check(Vi * V, mpmath.eye(2), "SE2 V⁻¹V")
    refs = jacobian_refs(m.ad_from_bracket(hat_se2, vee_se2, [th] + rho, 3))
    for op, r in refs.items():
        f = se2.FORMS[op]
        check(m.eval_block(f, coeffs(f, th), mats, se2.TANGENT_BLOCKS), r, f"SE2 {op}")
        assert m.eval_form(so2.FORMS[op], {}, {}, 1)[0, 0] == 1


# --------------------------------------------------------------------------------- SE(3)


def hat_se3(x):
    M = mpmath.zeros(4, 4)
    P = m.hat3(x[:3])
    for i in range(3):
        for j in range(3):
            M[i, j] = P[i, j]
        M[i, 3] = x[3 + i]
    return M


def vee_se3(M):
    return [M[2, 1], M[0, 2], M[1, 0], M[0, 3], M[1, 3], M[2, 3]]


@pytest.mark.parametrize("k", range(9), ids=THETA_IDS)
def test_se3(k):
    theta = thetas()[k]
    phi = [theta * x for x in _axis(k)]
    rho = _vec(k, 3, 3.0)
    mats = so3_mats(phi, rho)
    T = mpmath.expm(hat_se3(phi + rho))
    R = mpmath.matrix([[T[i, j] for j in range(3)] for i in range(3)])
    t = m.col([T[i, 3] for i in range(3)])
    check(m.eval_form(se3.FORMS["exp"], coeffs(se3.FORMS["exp"], theta), mats), R, "R")
    V = m.eval_form(se3.FORMS["V"], coeffs(se3.FORMS["V"], theta), mats)
    check(V * m.col(rho), t, "t = Vρ")
    near_2pi = abs(theta - 2 * PI) < 0.1
    Vi = m.eval_form(se3.FORMS["V_inv"], coeffs(se3.FORMS["V_inv"], theta), mats)
    if not near_2pi:
        check(Vi * t, m.col(rho), "ρ = V⁻¹t")
    if theta < 2.5:
        L = mpmath.logm(T)
        check(Vi * t, m.col([L[i, 3] for i in range(3)]), "V⁻¹t = logm(T) ρ")
    for op, r in jacobian_refs(m.ad_from_bracket(hat_se3, vee_se3, phi + rho, 6)).items():
        if near_2pi and "inv" in op:
            continue
        f = se3.FORMS[op]
        check(m.eval_block(f, coeffs(f, theta), mats, se3.TANGENT_BLOCKS), r, op)


def test_se3_q_equals_barfoot():
    """Barfoot (State Estimation for Robotics, eq. 7.86): a textbook form of the same Q."""
    theta = mpmath.mpf("1.3")
    phi = [theta * x for x in _axis(11)]
    rho = _vec(11, 3)
    mats = so3_mats(phi, rho)
    P, F = mats["Rho"], mats["Phi"]
    s, c = mpmath.sin(theta), mpmath.cos(theta)
    barfoot = (P / 2 + (theta - s) / theta**3 * (F * P + P * F + F * P * F)
               + (theta**2 + 2 * c - 2) / (2 * theta**4) * (F * F * P + P * F * F - 3 * F * P * F)
               + (2 * theta - 3 * s + theta * c) / (2 * theta**5) * (F * P * F * F + F * F * P * F))
    got = m.eval_form(se3.Q, coeffs(se3.Q, theta), mats)
    check(got, barfoot, "Q vs Barfoot")


# --------------------------------------------------------------------------------- Sim(3)


def hat_sim3(x, form):
    M = hat_se3(x[:6])
    lam = x[6]
    if form == "R_t_sinv":
        M[3, 3] = -lam
    else:
        for i in range(3):
            M[i, i] += lam
    return M


def vee_sim3(M):
    return vee_se3(M) + [-M[3, 3]]


SIM3_POINTS = [("0.02", "0.6"), ("1e-7", "-1.3"), ("0.9", "1e-9"), ("2.2", "-0.3"),
               ("3.14159", "2.5"), ("4.9", "0.7"), ("1.1", "-6")]


@pytest.mark.parametrize("theta, lam", SIM3_POINTS)
def test_sim3(theta, lam):
    theta, lam = mpmath.mpf(theta), mpmath.mpf(lam)
    phi = [theta * x for x in _axis(5)]
    rho = _vec(5, 3, 2.0)
    mats = so3_mats(phi, rho)
    for form, key in (("R_t_sinv", "V"), ("sR_t_1", "V@sR_t_1")):
        T = mpmath.expm(hat_sim3(phi + rho + [lam], form))
        t = m.col([T[i, 3] for i in range(3)])
        W = m.eval_form(sim3.FORMS[key], coeffs(sim3.FORMS[key], theta, lam), mats)
        check(W * m.col(rho), t, f"{form}: t = Wρ")
        inv = key.replace("V", "V_inv")
        Wi = m.eval_form(sim3.FORMS[inv], coeffs(sim3.FORMS[inv], theta, lam), mats)
        check(Wi * t, m.col(rho), f"{form}: ρ = W⁻¹t")
        R = m.eval_form(sim3.FORMS["exp"], coeffs(sim3.FORMS["exp"], theta), mats)
        block = mpmath.matrix([[T[i, j] for j in range(3)] for i in range(3)])
        if form == "R_t_sinv":
            check(R, block, "R")
            s_inv = m.coefficient_value("exp_neg_lam", 0, lam)
            check(s_inv, T[3, 3], "s⁻¹")
        else:
            check(m.coefficient_value("exp_lam", 0, lam) * R, block, "sR")
    # the Jacobians do not depend on the matrix form: both give the same ad
    ad = m.ad_from_bracket(lambda x: hat_sim3(x, "R_t_sinv"), vee_sim3, phi + rho + [lam], 7)
    ad2 = m.ad_from_bracket(lambda x: hat_sim3(x, "sR_t_1"),
                            lambda M: vee_se3(M) + [(M[0, 0] + M[1, 1] + M[2, 2]) / 3],
                            phi + rho + [lam], 7)
    check(ad2, ad, "ad in both matrix forms")
    for op, r in jacobian_refs(ad).items():
        f = sim3.FORMS[op]
        check(m.eval_block(f, coeffs(f, theta, lam), mats, sim3.TANGENT_BLOCKS), r, op)
