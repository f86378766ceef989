"""The mpmath backend against references computed here from the definitions alone:
mpmath.expm/logm (Padé, inverse scaling and squaring) of the Lie-algebra matrix, finite
differences of Log(Exp(τ + εeᵢ) Exp(τ)⁻¹) for the Jacobians, conjugation for the adjoint, and
mpmath matrix products for compose, inverse and act — in every regime of the probes."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.conventions import NOTE, Convention
from reference.precise.mp import value_mp
from reference.precise.mp.probes import points, tangents_note

DPS = 50
SIM3_FORMS = ("R_t_sinv", "sR_t_1")


def hat(group: str, tau, form: str = "R_t_sinv") -> mpmath.matrix:
    """The Lie-algebra matrix, written out from the definitions in reference.ops."""
    t = [mpmath.mpf(x) for x in tau]
    if group == "SO2":
        return mpmath.matrix([[0, -t[0]], [t[0], 0]])
    if group == "SE2":
        return mpmath.matrix([[0, -t[0], t[1]], [t[0], 0, t[2]], [0, 0, 0]])
    x, y, z = t[:3]
    w = mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    if group == "SO3":
        return w
    m = mpmath.zeros(4, 4)
    m[:3, :3] = w
    for i in range(3):
        m[i, 3] = t[3 + i]
    if group == "Sim3":
        if form == "sR_t_1":
            for i in range(3):
                m[i, i] = t[6]
        else:
            m[3, 3] = -t[6]
    return m


def vee(group: str, m, form: str = "R_t_sinv") -> list:
    if group == "SO2":
        return [m[1, 0]]
    if group == "SE2":
        return [m[1, 0], m[0, 2], m[1, 2]]
    phi = [m[2, 1], m[0, 2], m[1, 0]]
    if group == "SO3":
        return phi
    out = phi + [m[0, 3], m[1, 3], m[2, 3]]
    if group == "Sim3":
        out.append(m[0, 0] if form == "sR_t_1" else -m[3, 3])
    return out


def flat(m) -> list:
    return [m[i, j] for i in range(m.rows) for j in range(m.cols)]


def close(actual, expected, digits: int, *, floor=0) -> list[str]:
    """Entries that differ by more than 10^-digits relative (plus an absolute ``floor``)."""
    tol = mpmath.mpf(10) ** -digits
    bad = []
    for k, (a, b) in enumerate(zip(actual, expected)):
        if abs(a - b) > tol * abs(b) + floor:
            bad.append(f"[{k}] {mpmath.nstr(a, 25)} vs {mpmath.nstr(b, 25)}")
    return bad


def _conv(group: str, form: str) -> Convention:
    return Convention(sim3_matrix=form) if group == "Sim3" else NOTE


GROUP_FORMS = [("SO2", "R_t_sinv"), ("SE2", "R_t_sinv"), ("SO3", "R_t_sinv"),
               ("SE3", "R_t_sinv"), ("Sim3", "R_t_sinv"), ("Sim3", "sR_t_1")]


@pytest.mark.parametrize("group, form", GROUP_FORMS)
def test_exp_is_the_matrix_exponential(group, form):
    note, labels = tangents_note(group)
    with mpmath.workdps(DPS):
        for tau, label in zip(note, labels):
            expected = flat(mpmath.expm(hat(group, tau, form), method="pade"))
            actual = value_mp(group, "exp", [tau.tolist()], _conv(group, form))
            # Padé's own error is relative to the matrix norm; our entries are compared at
            # 40 digits relative, above a floor far below the smallest float
            bad = close(actual, expected, 40, floor=mpmath.mpf(10) ** -(DPS - 2) *
                        mpmath.mnorm(mpmath.matrix(expected), 1) * 1e-300)
            assert not bad, f"{label} τ={tau.tolist()}: {bad[:3]}"


def test_s3_and_quaternion_forms_exp():
    """q = (cos θ/2, sin(θ/2) φ/θ), with mpmath's sin and cos; quaternion-form SE(3) and
    Sim(3) carry the same q and the expm's translation (and s = e^λ)."""
    note, labels = tangents_note("Sim3")
    note, labels = note[1::2], labels[1::2]
    # near θ = π, w = cos(θ/2) ≈ 1e-16 cancels 16 digits in both computations: 30 to spare
    with mpmath.workdps(DPS + 30):
        for tau, label in zip(note, labels):
            phi = [mpmath.mpf(x) for x in tau[:3]]
            theta = mpmath.sqrt(mpmath.fsum(x * x for x in phi))
            k = mpmath.sinc(theta / 2) / 2  # sin(θ/2)/θ, also at θ = 0
            q = [mpmath.cos(theta / 2)] + [k * x for x in phi]
            assert not close(value_mp("S3", "exp", [tau[:3].tolist()]), q, 40), label
            xyzw = Convention(quaternion_order="xyzw")
            assert not close(value_mp("S3", "exp", [tau[:3].tolist()], xyzw), q[1:] + q[:1], 40)
            for form in SIM3_FORMS:
                conv = Convention(rotation_form="quaternion", sim3_matrix=form)
                e = mpmath.expm(hat("Sim3", tau, form), method="pade")
                expected = q + [e[0, 3], e[1, 3], e[2, 3], mpmath.exp(tau[6])]
                actual = value_mp("Sim3", "exp", [tau.tolist()], conv)
                assert not close(actual, expected, 40), (label, form)
            se3 = value_mp("SE3", "exp", [tau[:6].tolist()], Convention(rotation_form="quaternion"))
            e = mpmath.expm(hat("SE3", tau[:6]), method="pade")
            assert not close(se3, q + [e[0, 3], e[1, 3], e[2, 3]], 40), label


def _principal(group: str, tau: np.ndarray) -> bool:
    """Whether τ is its own principal log, away from π (where logm is ill-conditioned)."""
    theta = abs(tau[0]) if group in ("SO2", "SE2") else np.linalg.norm(tau[:3])
    return theta < math.pi - 1e-6


@pytest.mark.parametrize("group, form", GROUP_FORMS)
def test_log_is_the_principal_matrix_logarithm(group, form):
    """Log of an exact group element (expm at 50 digits, not rounded to floats): expm of the
    result gives the element back, its angle is at most π, it is τ itself where τ is
    principal, and it is mpmath.logm where logm is reliable (no scale: SO(2), SE(2), SO(3),
    SE(3))."""
    note, labels = tangents_note(group)
    conv = _conv(group, form)
    checked = 0
    if group in ("SE3", "Sim3"):  # logm of 4×4 is slow: every other probe
        note, labels = note[::2], labels[::2]
    with mpmath.workdps(DPS):
        for tau, label in zip(note, labels):
            theta = abs(tau[0]) if group in ("SO2", "SE2") else np.linalg.norm(tau[:3])
            if abs(math.remainder(theta, 2 * math.pi)) > math.pi - 1e-6:
                continue  # at π both signs are logs; the cross-check covers it
            x = mpmath.expm(hat(group, tau, form), method="pade")
            actual = value_mp(group, "log", [flat(x)], conv)
            back = flat(mpmath.expm(hat(group, actual, form), method="pade"))
            assert not close(back, flat(x), 38, floor=mpmath.mpf(10) ** -45), label
            angle = abs(actual[0]) if group in ("SO2", "SE2") else mpmath.norm(actual[:3])
            assert angle <= mpmath.pi, label
            if _principal(group, tau):
                assert not close(actual, [mpmath.mpf(v) for v in tau], 38,
                                 floor=mpmath.mpf(10) ** -45), label
            if group != "Sim3":
                expected = vee(group, mpmath.logm(x), form)
                assert not close(actual, expected, 38, floor=mpmath.mpf(10) ** -45), label
            checked += 1
    assert checked >= 7


def _polar(m: mpmath.matrix) -> mpmath.matrix:
    return m * mpmath.inverse(mpmath.sqrtm(m.T * m))


@pytest.mark.parametrize("group", ["SO3", "SE3", "Sim3"])
def test_log_of_a_non_orthogonal_matrix_is_the_log_of_its_polar_factor(group):
    rng = np.random.default_rng(3)
    with mpmath.workdps(DPS):
        for scale in (1e-15, 1e-9, 1e-3):
            tau = rng.normal(size={"SO3": 3, "SE3": 6, "Sim3": 7}[group])
            x = np.array([float(v) for v in flat(mpmath.expm(hat(group, tau)))])
            n = 3
            dim = 3 if group == "SO3" else 4
            x = x.reshape(dim, dim)
            x[:n, :n] += scale * rng.normal(size=(n, n))
            m = mpmath.matrix(x.tolist())
            q = _polar(m[:n, :n])
            fixed = m.copy()
            fixed[:n, :n] = q
            expected = vee(group, mpmath.logm(fixed))
            actual = value_mp(group, "log", [x.ravel().tolist()])
            assert not close(actual, expected, 38), (scale, close(actual, expected, 38))


def _fd_jacobian(group: str, tau, side: str, form: str) -> mpmath.matrix:
    """Columns d/dε Log(Exp(τ+εeᵢ) Exp(τ)⁻¹) (left) or Log(Exp(τ)⁻¹ Exp(τ+εeᵢ)) (right), by
    central differences with ε = 10⁻²⁵ at 90 digits (error ≈ ε² = 10⁻⁵⁰)."""
    n = len(tau)
    eps = mpmath.mpf(10) ** -25
    base_inv = mpmath.expm(-hat(group, tau, form))
    out = mpmath.zeros(n, n)
    for i in range(n):
        cols = []
        for sign in (1, -1):
            t = [mpmath.mpf(v) for v in tau]
            t[i] += sign * eps
            e = mpmath.expm(hat(group, t, form))
            prod = e * base_inv if side == "left" else base_inv * e
            cols.append(vee(group, mpmath.logm(prod), form))
        for j in range(n):
            out[j, i] = (cols[0][j] - cols[1][j]) / (2 * eps)
    return out


@pytest.mark.parametrize("group, form", GROUP_FORMS)
def test_jacobians_are_derivatives_of_exp(group, form):
    note, labels = tangents_note(group)
    conv = _conv(group, form)
    picks = [i for i, lab in enumerate(labels) if lab in ("tiny", "medium", "beyond_pi")]
    picks = picks[::2] + [i for i, lab in enumerate(labels) if lab == "near_2pi"][:1]
    if len(note[0]) > 3:  # 6×6 and 7×7: the finite differences cost 4n logm each
        picks = picks[1::2]
    with mpmath.workdps(90):
        for i in picks:
            tau = note[i].tolist()
            for side, op in (("left", "jl"), ("right", "jr")):
                fd = _fd_jacobian(group, tau, side, form)
                actual = value_mp(group, op, [tau], conv, dps=DPS)
                scale = mpmath.mnorm(fd, 1)
                assert not close(actual, flat(fd), 40, floor=scale * mpmath.mpf(10) ** -40), \
                    (labels[i], op)


@pytest.mark.parametrize("group, form", GROUP_FORMS)
def test_inverse_jacobians_invert(group, form):
    note, labels = tangents_note(group)
    conv = _conv(group, form)
    n = len(note[0])
    with mpmath.workdps(DPS):
        for tau, label in list(zip(note, labels))[::3]:
            for op in ("jl", "jr"):
                j = mpmath.matrix(n, n)
                jv = value_mp(group, op, [tau.tolist()], conv)
                ji = value_mp(group, op + "_inv", [tau.tolist()], conv)
                j = mpmath.matrix([jv[r * n:(r + 1) * n] for r in range(n)])
                k = mpmath.matrix([ji[r * n:(r + 1) * n] for r in range(n)])
                err = mpmath.mnorm(j * k - mpmath.eye(n), 1)
                assert err < mpmath.mpf(10) ** -40 * mpmath.mnorm(j, 1) * mpmath.mnorm(k, 1), \
                    (label, op)


@pytest.mark.parametrize("group, form", GROUP_FORMS)
def test_adjoint_is_conjugation_and_group_ops_are_matrix_ops(group, form):
    note, labels = tangents_note(group)
    conv = _conv(group, form)
    n = len(note[0])
    pts = points(group, len(note))
    with mpmath.workdps(DPS):
        elements = [mpmath.expm(hat(group, tau, form)) for tau in note]
        for k, (x, label) in enumerate(zip(elements, labels)):
            xi = mpmath.inverse(x)
            ad = value_mp(group, "adjoint", [flat(x)], conv)
            for i in range(n):
                e = [0] * n
                e[i] = 1
                col = vee(group, x * hat(group, e, form) * xi, form)
                assert not close([ad[r * n + i] for r in range(n)], col, 40,
                                 floor=mpmath.mpf(10) ** -45), (label, i)
            assert not close(value_mp(group, "inverse", [flat(x)], conv), flat(xi), 40,
                             floor=mpmath.mpf(10) ** -45), label
            # compose and act on float inputs: exact products of the given matrices
            y = np.array([float(v) for v in flat(elements[-1 - k])])
            xf = np.array([float(v) for v in flat(x)])
            dim = x.rows
            prod = mpmath.matrix(xf.reshape(dim, dim).tolist()) * \
                mpmath.matrix(y.reshape(dim, dim).tolist())
            assert not close(value_mp(group, "compose", [xf, y], conv), flat(prod), 45), label
            if group in ("SO2", "SO3"):
                continue
            p = pts[k].tolist() + [1.0]
            hom = mpmath.matrix(xf.reshape(dim, dim).tolist()) * mpmath.matrix(p)
            expected = [hom[i] / hom[dim - 1] for i in range(dim - 1)]
            assert not close(value_mp(group, "act", [xf, pts[k]], conv), expected, 45), label


def test_quaternion_conversions():
    note, labels = tangents_note("SO3")
    with mpmath.workdps(DPS):
        for tau, label in zip(note, labels):
            phi = [mpmath.mpf(x) for x in tau]
            theta = mpmath.sqrt(mpmath.fsum(x * x for x in phi))
            r = mpmath.expm(hat("SO3", tau), method="pade")
            q = [mpmath.cos(theta / 2)] + [mpmath.sinc(theta / 2) / 2 * x for x in phi]
            if q[0] < 0:
                q = [-c for c in q]
            if abs(q[0]) > mpmath.mpf(10) ** -30:  # w ≈ 0: both signs are right
                assert not close(value_mp("SO3", "to_quaternion", [flat(r)]), q, 40,
                                 floor=mpmath.mpf(10) ** -45), label
            # R = I + 2w v^ + 2 (v^)² for a unit quaternion, scaled: q/|q| is what counts
            w, v = q[0], q[1:]
            vh = hat("SO3", v)
            expected = flat(mpmath.eye(3) + 2 * w * vh + 2 * vh * vh)
            scaled = [3 * c for c in q]
            assert not close(value_mp("SO3", "from_quaternion", [scaled]), expected, 40,
                             floor=mpmath.mpf(10) ** -45), label


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6),
       st.sampled_from(["SE3", "SO3", "SE2"]))
def test_log_exp_round_trip(tau, group):
    tau = np.array(tau[: {"SE3": 6, "SO3": 3, "SE2": 3}[group]])
    with mpmath.workdps(DPS):
        x = value_mp(group, "exp", [tau.tolist()])
        back = value_mp(group, "log", [x])
        if _principal(group, tau):
            assert not close(back, [mpmath.mpf(v) for v in tau], 40,
                             floor=mpmath.mpf(10) ** -45)
        again = value_mp(group, "exp", [back])
        assert not close(again, x, 40, floor=mpmath.mpf(10) ** -45)
