"""Every operation × convention × regime of the Arb reference against mpmath expm/logm of the
Lie-algebra matrix (and plain mpmath matrix algebra) at 50 digits: the certified ball must
enclose the independent value."""

from __future__ import annotations

import math
import zlib

import arb_expm_reference as ref
import mpmath as mp
import numpy as np
import pytest

from reference import euler, ops
from reference.conventions import NOTE, Convention
from reference.precise import Status, evaluate
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

PI = math.pi  # the float just below π
TWO_PI = 2 * math.pi
ANGLES = [
    0.0, 5e-324, 1e-300, 1e-12, 1e-6, 0.3, 1.0, 3.0,
    math.nextafter(PI, 0), PI, math.nextafter(PI, 4), math.nextafter(math.nextafter(PI, 4), 4),
    math.nextafter(TWO_PI, 0), math.nextafter(TWO_PI, 7), 5.5,
]
LAMBDAS = [0.0, 1e-12, 0.7, -3.0, 20.0]
RNG = np.random.default_rng(20261214)
AXES = RNG.normal(size=(len(ANGLES), 3))
AXES /= np.linalg.norm(AXES, axis=1, keepdims=True)

CONVENTIONS = {
    "SO2": [NOTE],
    "SE2": [NOTE, NOTE.with_(tangent_order="rho_phi")],
    "SO3": [NOTE, NOTE.with_(quaternion_order="xyzw")],
    "S3": [NOTE, NOTE.with_(quaternion_order="xyzw")],
    "SE3": [NOTE, Convention("rho_phi", "xyzw", "R_t_sinv", "quaternion")],
    "Sim3": [
        NOTE,
        NOTE.with_(sim3_matrix="sR_t_1", tangent_order="rho_phi"),
        Convention("phi_rho", "xyzw", "R_t_sinv", "quaternion"),
        Convention("rho_phi", "wxyz", "sR_t_1", "quaternion"),
    ],
}


def internal_tangents(group: str) -> np.ndarray:
    """Tangents in the note's order, one per regime angle (λ cycling through its regimes)."""
    rng = np.random.default_rng(zlib.crc32(group.encode()))  # the same tangents in every test
    rows = []
    for k, (theta, axis) in enumerate(zip(ANGLES, AXES)):
        if group == "SO2":
            rows.append([theta if k % 2 == 0 else -theta])
            continue
        if group == "SE2":
            rows.append([theta, *rng.normal(size=2)])
            continue
        phi = list(theta * axis) if theta > 1e-300 else [theta, 0.0, 0.0]
        if group in ("SO3", "S3"):
            rows.append(phi)
            continue
        rho = list(rng.normal(size=3) * 10.0 ** rng.integers(-3, 3))
        row = phi + rho
        if group == "Sim3":
            row.append(LAMBDAS[k % len(LAMBDAS)])
        rows.append(row)
    return np.array(rows, dtype=np.float64)


def tangents(group: str, conv: Convention) -> np.ndarray:
    t = internal_tangents(group)
    if conv.tangent_order == "rho_phi" and group in ref.PERM:
        t = t[:, ref.PERM[group]]
    return t


def elements(group: str, conv: Convention) -> np.ndarray:
    """Float elements: Exp of the tangents, rounded (so not exactly in the group)."""
    return evaluate(group, "exp", [tangents(group, conv)], conv).rounded


def points(n: int, dim: int) -> np.ndarray:
    return RNG.normal(size=(n, dim)) * 3


def at_a_tie(x, dtype: str) -> bool:
    """Is x (an mpmath value) halfway between two floats of ``dtype``, to 1e-25 of the spacing?"""
    c = float(x) if dtype == "float64" else float(np.float32(float(x)))
    ftype = np.float64 if dtype == "float64" else np.float32
    for other in (np.nextafter(ftype(c), ftype(-np.inf)), np.nextafter(ftype(c), ftype(np.inf))):
        mid = (mp.mpf(c) + mp.mpf(float(other))) / 2
        if abs(x - mid) <= abs(mp.mpf(c) - mp.mpf(float(other))) * mp.mpf(10) ** -25:
            return True
    return False


def checked_log(group: str, conv: Convention, flat, hi, lo, scale=1):
    """mpmath's principal Log of the element ``flat``: the quaternion's own for S³, else one
    Newton step from the Arb value hi + lo (``ref.log_checked``), its residual max |expm(τ^) −
    X| below 1e-40 · ``scale``."""
    if group == "S3":
        return ref.log(group, conv, flat)
    start = [mp.mpf(a) + mp.mpf(b) for a, b in zip(hi, lo)]
    tau, residual = ref.log_checked(group, conv, flat, start)
    assert residual < mp.mpf(10) ** -40 * scale, (flat, residual)
    return tau


def check(truth, expected_rows, *, slack=None, signs=None, dtype="float64"):
    """|hi + lo − expected| ≤ radius (+ the reference's own error) for every component; every
    point certified, except one whose exact value lies on a rounding boundary that the balls
    of the definitions' path (expm, inverses) cannot decide: that one must be UNCERTIFIED,
    never labelled correctly rounded."""
    for i, expected in enumerate(expected_rows):
        if truth.status[i] != Status.CERTIFIED:
            assert truth.status[i] == Status.UNCERTIFIED
            with mp.workdps(120):
                assert any(at_a_tie(x, dtype) for x in expected), (i, truth.hi[i])
    slack = mp.mpf(10) ** -40 if slack is None else slack
    for i, expected in enumerate(expected_rows):
        options = [expected] if signs is None or not signs[i] else [expected,
                                                                   [-x for x in expected]]
        ok = False
        for candidate in options:
            scale = max([1] + [abs(x) for x in candidate])
            errs = [abs(mp.mpf(truth.hi[i, j]) + mp.mpf(truth.lo[i, j]) - x)
                    - mp.mpf(truth.radius[i, j]) for j, x in enumerate(candidate)]
            ok = ok or max(errs) <= slack * scale
        assert ok, (i, truth.hi[i], [mp.nstr(x, 20) for x in expected])


def _cases():
    """Every op × convention, except that ops on tangents with a non-element output see only
    the convention fields that change them (tangent order, Sim(3) matrix form)."""
    out = []
    for g, convs in CONVENTIONS.items():
        for o in ops.ops_of(g):
            seen = set()
            for c in convs:
                if "euler" in (*o.inputs, o.output) and c != NOTE:
                    continue  # no convention field moves an Euler angle or a rotation matrix
                if o.inputs == ("tangent",) and o.output != "element":
                    key = (c.tangent_order, c.sim3_matrix)
                    if key in seen:
                        continue
                    seen.add(key)
                out.append((g, o.name, c))
    return out


CASES = _cases()


@pytest.mark.parametrize(("group", "op", "conv"), CASES,
                         ids=[f"{g}.{o}[{c.key()}]" for g, o, c in CASES])
def test_against_independent_mpmath(group, op, conv):
    with mp.workdps(50):
        kinds = ops.op(group, op).inputs
        tau = tangents(group, conv)
        if op == "exp":
            t = evaluate(group, op, [tau], conv)
            check(t, [ref.exp(group, conv, row) for row in tau])
        elif op in ("jl", "jr", "jl_inv", "jr_inv"):
            t = evaluate(group, op, [tau], conv)
            side = op[1]
            inv = op.endswith("_inv")
            expected = [ref.jacobian(group, conv, row, side, inv) for row in tau]
            # near 2π J is nearly singular: the reference loses ~16 of its 50 digits there
            check(t, expected, slack=mp.mpf(10) ** -25 if inv else mp.mpf(10) ** -40)
        elif op in ("V", "V_inv"):
            t = evaluate(group, op, [tau], conv)
            if group == "SE3":
                phi = [ref.to_internal(group, conv, row)[:3] for row in tau]
                mats = [ref.series_jacobian(ref.skew(p)) for p in phi]
            else:
                mats = [mp.matrix(3, 3) for _ in tau]
                for m, row in zip(mats, tau):
                    flat = ref.V(group, conv, row)
                    for k in range(9):
                        m[k // 3, k % 3] = flat[k]
            if op == "V_inv":
                mats = [mp.inverse(m) for m in mats]
            check(t, [[m[i, j] for i in range(3) for j in range(3)] for m in mats],
                  slack=mp.mpf(10) ** -25)
        elif op in ("log", "to_quaternion"):
            x = elements("SO3" if op == "to_quaternion" else group, conv)
            t = evaluate(group, op, [x], conv)
            if op == "log" and group == "S3":
                expected = [ref.log(group, conv, row) for row in x]
            elif op == "log":
                expected = []
                for row, hi, lo in zip(x, t.hi, t.lo):
                    start = [mp.mpf(a) + mp.mpf(b) for a, b in zip(hi, lo)]
                    tau, residual = ref.log_checked(group, conv, row, start)
                    assert residual < mp.mpf(10) ** -40, (row, residual)
                    phi = ref.to_internal(group, conv, tau)[: 1 if group == "SO2" else
                                                            (1 if group == "SE2" else 3)]
                    assert mp.sqrt(sum(p * p for p in phi)) <= mp.pi + mp.mpf(10) ** -40
                    expected.append(tau)
            else:
                expected = [ref.to_quaternion(conv, row) for row in x]
            # at θ within rounding of π either branch is valid
            check(t, expected, slack=mp.mpf(10) ** -30, signs=t.branch_cut)
            assert t.branch_cut.sum() >= (1 if group != "SO2" else 0)
        elif op in ("jl_inv_log", "jr_inv_log"):
            # J⁻¹ of the checked principal Log (Newton on expm(τ^) = X from the Arb Log, or the
            # quaternion's own Log), by the series Σ adⁿ/(n+1)! and mpmath's inverse
            # the op is the certified Log (checked above on every element) fed to J⁻¹ (checked
            # above on every tangent): every third element and each on the branch cut check
            # the composition, at a third of the mpmath series' cost
            x = elements(group, conv)
            cut = evaluate(group, "log", [x], conv).branch_cut
            keep = np.zeros(len(x), bool)
            keep[::3] = True
            x = x[keep | cut]
            t = evaluate(group, op, [x], conv)
            logs = evaluate(group, "log", [x], conv)
            assert (t.branch_cut == logs.branch_cut).all()
            expected = []
            for row, hi, lo in zip(x, logs.hi, logs.lo):
                tau = checked_log(group, conv, row, hi, lo)
                # at the mpmath τ itself (ref.jacobian rounds its tangent to floats)
                j = mp.inverse(ref._series(group, conv, tuple(tau), op[1], mp.mp.dps))
                expected.append(ref.jac_out(group, conv, j))
            check(t, expected, slack=mp.mpf(10) ** -25)
        elif op == "from_quaternion":
            q = elements("S3", conv)
            t = evaluate(group, op, [q], conv)
            check(t, [ref.from_quaternion(conv, row) for row in q])
        elif op == "adjoint":
            x = elements(group, conv)
            t = evaluate(group, op, [x], conv)
            check(t, [ref.adjoint(group, conv, row) for row in x])
        elif op == "inverse":
            x = elements(group, conv)
            t = evaluate(group, op, [x], conv)
            check(t, [ref.inverse(group, conv, row) for row in x])
        elif op == "compose":
            x = elements(group, conv)
            y = x[::-1].copy()
            t = evaluate(group, op, [x, y], conv)
            check(t, [ref.compose(group, conv, a, b) for a, b in zip(x, y)])
        elif op == "act":
            x = elements(group, conv)
            p = points(len(x), ops.group(group).space_dim)
            t = evaluate(group, op, [x, p], conv)
            check(t, [ref.act(group, conv, a, b) for a, b in zip(x, p)])
        elif op == "from_axis_angle":
            # expm((θ u/‖u‖)^) by the series, the axis normalised in mpmath
            tau = tangents(group, conv)
            theta = np.linalg.norm(tau, axis=1, keepdims=True)
            u = np.where(theta > 0, tau / np.where(theta > 0, theta, 1), [[0.0, 1.0, 0.0]])
            t = evaluate(group, op, [u, -theta], conv)
            expected = []
            for row, (a,) in zip(u, -theta):
                n = mp.sqrt(sum(mp.mpf(c) ** 2 for c in row))
                expected.append(ref.exp(group, conv, [mp.mpf(a) * mp.mpf(c) / n for c in row]))
            check(t, expected)
        elif op == "to_axis_angle":
            # [τ/θ, θ] of the checked principal Log (the quaternion's own for S³)
            x = elements(group, conv)
            t = evaluate(group, op, [x], conv)
            logs = evaluate(group, "log", [x], conv)
            expected = []
            for row, hi, lo in zip(x, logs.hi, logs.lo):
                tau = checked_log(group, conv, row, hi, lo)
                theta = mp.sqrt(sum(c * c for c in tau))
                expected.append([1, 0, 0, 0] if theta == 0 else [c / theta for c in tau] + [theta])
            # at θ within rounding of π either sign of the axis is right (θ the same): the
            # expected axis takes the sign the reference chose there
            for i in np.flatnonzero(t.branch_cut):
                if sum(float(a) * float(b) for a, b in zip(t.hi[i, :3], expected[i][:3])) < 0:
                    expected[i] = [-c for c in expected[i][:3]] + [expected[i][3]]
            check(t, expected, slack=mp.mpf(10) ** -30)
            assert t.branch_cut.any() or group != "SO3"
        elif op.startswith("from_euler_"):
            # the product of expm(α e_i^), expm(β e_j^), expm(γ e_k^): the series, where both
            # backends use cos and sin (on 3×3 products and on quaternions)
            seq = euler.sequence(op[len("from_euler_"):])
            a = sample(Case(group, op), 40, seed=5).inputs[0]
            t = evaluate(group, op, [a], conv)
            rows = [ref.euler_rotation(seq.axes, row) for row in a]
            check(t, [[m[i, j] for i in range(3) for j in range(3)] for m in rows])
        elif op.startswith("to_euler_"):
            # Gauss–Newton from the Arb value to the angles whose expm product is the polar
            # factor (γ held at 0 on an input exactly at the lock), residual below 1e-45; the
            # angles in the canonical ranges. Near the lock α and γ are ill-conditioned (1/cos β
            # up to 1e16), so they are compared to 1e-30 rather than 1e-40
            seq = euler.sequence(op[len("to_euler_"):])
            x = sample(Case(group, op), 40, seed=5).inputs[0]
            t = evaluate(group, op, [x], conv)
            expected = []
            for row, hi, lo in zip(x, t.hi, t.lo):
                locked = euler.at_lock(seq, row.reshape(3, 3))
                start = [mp.mpf(a) + mp.mpf(b) for a, b in zip(hi, lo)]
                angles, residual = ref.euler_newton(seq.axes, row, start, locked=locked)
                assert residual < mp.mpf(10) ** -45, (row, residual)
                for value, (low, high) in zip(angles, euler.ranges(seq)):
                    # the ends are floats: fl(π) < π, and π itself is in the range
                    assert low - 1e-15 <= value <= high + 1e-15, (row, angles)
                if locked:
                    assert t.hi[len(expected), 2] == 0 and t.lo[len(expected), 2] == 0
                expected.append(angles)
            assert any(euler.at_lock(seq, row.reshape(3, 3)) for row in x)
            check(t, expected, slack=mp.mpf(10) ** -30)
        elif op in ("rplus", "lplus"):
            # X · expm(τ^) (Exp(τ) · X) by the series and mpmath's products; every fourth
            # element (exp and compose are checked above on every one)
            x = elements(group, conv)[::4]
            tau = tangents(group, conv)[::-1][: len(x)]
            t = evaluate(group, op, [x, tau], conv)
            expected = [ref.compose(group, conv, a, ref.exp(group, conv, b)) if op == "rplus"
                        else ref.compose(group, conv, ref.exp(group, conv, b), a)
                        for a, b in zip(x, tau)]
            check(t, expected)
        elif op in ("rminus", "lminus", "interpolate"):
            # the checked principal Log (Newton on expm(τ^) = the product, from the Arb value)
            # of mpmath's X⁻¹Y (Y X⁻¹), then for interpolate X · expm(t τ^)
            x = elements(group, conv)[::4]
            y = np.vstack([x[:1], x[::-1][1:]])  # Y = X at the first point
            pairs = [ref.compose(group, conv, ref.inverse(group, conv, a), b) if op != "lminus"
                     else ref.compose(group, conv, b, ref.inverse(group, conv, a))
                     for a, b in zip(x, y)]
            d = evaluate(group, "lminus" if op == "lminus" else "rminus", [y, x], conv)
            # Sim(3)'s residual scales with s, up to e¹⁰
            taus = [checked_log(group, conv, prod, hi, lo,
                                scale=max(1, max(abs(mp.mpf(v)) for v in prod)))
                    for prod, hi, lo in zip(pairs, d.hi, d.lo)]
            if op == "interpolate":
                ts = np.resize([0.3, 1.0, -0.5, 1.7, 1e-10], (len(x), 1))
                t = evaluate(group, op, [x, y, ts], conv)
                expected = [ref.compose(group, conv, a, ref.exp(group, conv,
                                                               [mp.mpf(float(c)) * v for v in tau]))
                            for a, tau, (c,) in zip(x, taus, ts)]
            else:
                t, expected = d, taus
            check(t, expected, slack=mp.mpf(10) ** -30, signs=t.branch_cut)
        elif op == "slerp":
            # q₀ ⊗ Exp(t φ) with φ the quaternion q₀*q₁'s own rotation vector (angle in [0, 2π]:
            # no sign flip), from mpmath's product
            q0 = elements(group, conv)[::4]
            q1 = -np.vstack([q0[1:], q0[:1]])  # the longer arc at some points
            ts = np.resize([0.3, 1.0, -0.5, 1.7, 1e-10], (len(q0), 1))
            t = evaluate(group, op, [q0, q1, ts], conv)
            expected = []
            for a, b, (c,) in zip(q0, q1, ts):
                d = ref.qmul(ref.q_in(conv, ref.inverse(group, conv, a)), ref.q_in(conv, b))
                v = mp.sqrt(sum(x * x for x in d[1:]))
                phi = [2 * mp.atan2(v, d[0]) / v * x for x in d[1:]]
                expected.append(ref.compose(group, conv, a, ref.exp(
                    group, conv, [mp.mpf(float(c)) * x for x in phi])))
            check(t, expected)
        else:
            pytest.fail(f"untested op {group}.{op} with inputs {kinds}")
