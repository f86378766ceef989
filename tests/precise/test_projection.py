"""The reference projects any non-singular rotation block onto its orthogonal polar factor.

Far from the group (3·R, 0.5·R, a shear, a condition number of 10⁶) the Arb reference first
takes scaled Newton steps in ball arithmetic, then the certified series
(``reference.precise.linalg.polar_factor``); the mpmath backend runs its own (scaled) Newton
iteration. Both are checked here against an independent polar factor, U·Vᵀ from mpmath's SVD at
50 digits, followed by an independent Log (the angle and axis from the unit quaternion of U·Vᵀ,
the translation through mpmath's ``expm``; mpmath's ``logm`` is not used: near θ = π it returns
a complex, non-principal logarithm), and against each other. The existing refusals stay: a
singular block, a reflection, a non-finite entry.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reference.conventions import NOTE, Convention
from reference.precise import Status, evaluate
from reference.precise import linalg as la

SR = Convention(sim3_matrix="sR_t_1")
DPS = 50
TOL = mpmath.mpf(10) ** -30  # the independent value is good to ~10⁻⁴⁰ here; the ball far better


def _rotation3(v) -> np.ndarray:
    """A float rotation matrix (Rodrigues in float64: not exactly orthogonal)."""
    v = np.asarray(v, float)
    t = np.linalg.norm(v)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]) / t
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def _rotation2(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _exact_det(m: np.ndarray) -> Fraction:
    f = [[Fraction(float(x)) for x in row] for row in m]
    if len(f) == 2:
        return f[0][0] * f[1][1] - f[0][1] * f[1][0]
    return sum(f[0][j] * (f[1][(j + 1) % 3] * f[2][(j + 2) % 3]
                          - f[1][(j + 2) % 3] * f[2][(j + 1) % 3]) for j in range(3))


def _ill_conditioned(n: int) -> np.ndarray:
    """U diag(10³, …, 10⁻³) Vᵀ rounded to floats: condition number 10⁶, det > 0 exactly."""
    if n == 2:
        m = _rotation2(0.7) @ np.diag([1e3, 1e-3]) @ _rotation2(-2.1)
    else:
        u, v = _rotation3([0.3, -1.1, 0.4]), _rotation3([-0.9, 0.2, 1.5])
        m = u @ np.diag([1e3, 1.0, 1e-3]) @ v.T
    assert _exact_det(m) > 0
    return m


R3 = _rotation3([0.3, -0.5, 0.7])
R2 = _rotation2(0.9)
BLOCKS = {
    3: {"3R": 3 * R3, "0.5R": 0.5 * R3,
        "shear": np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        "cond1e6": _ill_conditioned(3)},
    2: {"3R": 3 * R2, "0.5R": 0.5 * R2, "shear": np.array([[1.0, 1.0], [0.0, 1.0]]),
        "cond1e6": _ill_conditioned(2)},
}
T = [0.4, -1.2, 2.5]


def _element(group: str, conv: Convention, block: np.ndarray) -> np.ndarray:
    """The element (one row) with this rotation block."""
    if group in ("SO2", "SO3"):
        return block.reshape(1, -1).copy()
    x = np.eye(4)
    x[:3, :3] = block
    x[:3, 3] = T
    if group == "Sim3" and conv.sim3_matrix == "R_t_sinv":
        x[3, 3] = 0.8
    return x.reshape(1, 16)


def _svd_polar(block: np.ndarray) -> mpmath.matrix:
    """U·Vᵀ of the exact float matrix, from mpmath's SVD (at the caller's precision)."""
    u, _, v = mpmath.svd_r(mpmath.matrix(block.tolist()))  # block = U diag(S) V
    return u * v


def _rotation_log(q: mpmath.matrix) -> list[mpmath.mpf]:
    """φ (‖φ‖ ≤ π) of an orthogonal 3×3 q through its unit quaternion (w ≥ 0), taken by the
    largest of 1 + tr q and 1 + 2q_kk − tr q: θ = 2 atan2(‖v‖, w), φ = θ v/‖v‖."""
    tr = q[0, 0] + q[1, 1] + q[2, 2]
    d = [1 + tr] + [1 + 2 * q[k, k] - tr for k in range(3)]
    k = max(range(4), key=lambda i: d[i])
    h = mpmath.sqrt(d[k]) / 2
    f = 4 * h
    if k == 0:
        w, x, y, z = h, (q[2, 1] - q[1, 2]) / f, (q[0, 2] - q[2, 0]) / f, (q[1, 0] - q[0, 1]) / f
    elif k == 1:
        w, x, y, z = (q[2, 1] - q[1, 2]) / f, h, (q[0, 1] + q[1, 0]) / f, (q[0, 2] + q[2, 0]) / f
    elif k == 2:
        w, x, y, z = (q[0, 2] - q[2, 0]) / f, (q[0, 1] + q[1, 0]) / f, h, (q[1, 2] + q[2, 1]) / f
    else:
        w, x, y, z = (q[1, 0] - q[0, 1]) / f, (q[0, 2] + q[2, 0]) / f, (q[1, 2] + q[2, 1]) / f, h
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    v = mpmath.sqrt(x * x + y * y + z * z)
    if v == 0:
        return [mpmath.mpf(0)] * 3
    theta = 2 * mpmath.atan2(v, w)
    return [theta * c / v for c in (x, y, z)]


def _independent_log(group: str, conv: Convention, x: np.ndarray) -> list[mpmath.mpf]:
    """The tangent (note's order) of the element with its rotation block replaced by U·Vᵀ
    (for [sR t; 0 1], by det(sR)^(1/3)·U·Vᵀ): φ through the quaternion of U·Vᵀ, λ = log s,
    and ρ = W⁻¹ t with W the top-right block of mpmath's expm([[A, I], [0, b I]]) (A = φ^,
    plus λI in [sR t; 0 1]; b = −λ in [R t; 0 s⁻¹], else 0)."""
    with mpmath.workdps(DPS):
        if group == "SO2":
            q = _svd_polar(x.reshape(2, 2))
            return [mpmath.atan2(q[1, 0], q[0, 0])]
        if group == "SO3":
            return _rotation_log(_svd_polar(x.reshape(3, 3)))
        m = x.reshape(4, 4)
        block = m[:3, :3]
        phi = _rotation_log(_svd_polar(block))
        a = mpmath.matrix([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
        b = mpmath.mpf(0)
        lam = mpmath.mpf(0)
        if group == "Sim3" and conv.sim3_matrix == "sR_t_1":
            lam = mpmath.log(mpmath.det(mpmath.matrix(block.tolist()))) / 3
            a = a + lam * mpmath.eye(3)
        elif group == "Sim3":
            lam = -mpmath.log(mpmath.mpf(float(m[3, 3])))
            b = -lam
        big = mpmath.zeros(6, 6)
        for i in range(3):
            big[i, i + 3] = 1
            big[i + 3, i + 3] = b
            for j in range(3):
                big[i, j] = a[i, j]
        e = mpmath.expm(big)
        w = mpmath.matrix([[e[i, j + 3] for j in range(3)] for i in range(3)])
        rho = list(mpmath.lu_solve(w, mpmath.matrix([float(v) for v in m[:3, 3]])))
        return phi + rho + ([lam] if group == "Sim3" else [])


def _ball_value(truth, i: int = 0) -> list[mpmath.mpf]:
    """hi + lo, the double-double midpoint of each component's ball (exact)."""
    return [mpmath.fadd(float(h), float(lo), exact=True)
            for h, lo in zip(truth.hi[i], truth.lo[i])]


def _close(got, want, tol=TOL) -> bool:
    with mpmath.workdps(DPS):
        err = mpmath.sqrt(mpmath.fsum((a - b) ** 2 for a, b in zip(got, want)))
        scale = max(mpmath.sqrt(mpmath.fsum(b * b for b in want)), 1)
        return err <= tol * scale


CASES = [
    pytest.param(group, conv, name, id=f"{group}{'-sR' if conv is SR else ''}-{name}")
    for group, conv in [("SO3", NOTE), ("SO2", NOTE), ("SE3", NOTE), ("Sim3", NOTE), ("Sim3", SR)]
    for name in ("3R", "0.5R", "shear", "cond1e6")
]


@pytest.mark.parametrize("group, conv, name", CASES)
def test_far_blocks_are_certified_and_agree_with_an_independent_polar_factor(group, conv, name):
    block = BLOCKS[2 if group == "SO2" else 3][name]
    x = _element(group, conv, block)
    arb_truth = evaluate(group, "log", [x], conv, dtype="float64")
    assert arb_truth.status[0] == Status.CERTIFIED
    mp_truth = evaluate(group, "log", [x], conv, dtype="float64", backend="mpmath")
    assert mp_truth.status[0] == Status.CERTIFIED
    assert np.array_equal(arb_truth.rounded, mp_truth.rounded), (arb_truth.rounded,
                                                                 mp_truth.rounded)
    want = _independent_log(group, conv, x)
    assert _close(_ball_value(arb_truth), want), (arb_truth.rounded, want)


@pytest.mark.parametrize("name", ["3R", "0.5R", "shear", "cond1e6"])
def test_far_blocks_certify_in_float32_too(name):
    x = _element("SO3", NOTE, BLOCKS[3][name])
    t = evaluate("SO3", "log", [x], NOTE, dtype="float32")
    assert t.status[0] == Status.CERTIFIED
    want = np.array([float(v) for v in _independent_log("SO3", NOTE, x)], np.float32)
    assert np.array_equal(t.rounded[0].astype(np.float32), want)


@pytest.mark.parametrize("name", ["3R", "0.5R", "shear", "cond1e6"])
def test_so3_to_quaternion_and_se2_log_of_far_blocks_agree_across_backends(name):
    x2 = np.eye(3)
    x2[:2, :2] = BLOCKS[2][name]
    x2[:2, 2] = [1.5, -0.25]
    for group, op, x in [("SO3", "to_quaternion", BLOCKS[3][name].reshape(1, 9)),
                         ("SE2", "log", x2.reshape(1, 9))]:
        a = evaluate(group, op, [x])
        b = evaluate(group, op, [x], backend="mpmath")
        assert a.status[0] == Status.CERTIFIED and b.status[0] == Status.CERTIFIED
        assert np.array_equal(a.rounded, b.rounded), (group, op, a.rounded, b.rounded)


def test_exact_zeros_of_a_block_structured_far_input_stay_exact():
    """3·R_z: the cofactor form of the Newton step keeps φx = φy = 0 exact, so the point
    certifies at the first precision instead of chasing a [0 ± r] ball."""
    c, s = math.cos(1.0), math.sin(1.0)
    x = (3 * np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])).reshape(1, 9)
    t = evaluate("SO3", "log", [x])
    assert t.status[0] == Status.CERTIFIED and t.prec[0] == 128
    # an exact zero ball: hi = lo = 0, the radius only the floor that rounding up leaves
    assert (t.hi[0, :2] == 0).all() and (t.lo[0, :2] == 0).all()
    assert (t.radius[0, :2] < 1e-320).all()


def test_blocks_near_the_group_never_take_the_newton_steps(monkeypatch):
    """ε ≤ 1/2 keeps the series alone (the path, and its bits, as before)."""
    def refuse(*args, **kwargs):
        raise AssertionError("Newton steps taken for a block with ε ≤ 1/2")

    monkeypatch.setattr(la, "_newton_reduce", refuse)
    rng = np.random.default_rng(11)
    x = np.stack([_rotation3(rng.standard_normal(3)) + 1e-3 * rng.standard_normal((3, 3))
                  for _ in range(20)]).reshape(-1, 9)
    assert (evaluate("SO3", "log", [x]).status == Status.CERTIFIED).all()
    # ‖MᵀM − I‖_F = 0.21·√3 ≈ 0.36: still the series alone
    assert evaluate("SO3", "log", [1.1 * R3.reshape(1, 9)]).status[0] == Status.CERTIFIED


SINGULAR = {
    "SO3": np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
    "SO2": np.array([[1.0, 2.0], [2.0, 4.0]]),
}


@pytest.mark.parametrize("backend", ["arb", "mpmath"])
@pytest.mark.parametrize("group, conv", [("SO3", NOTE), ("SO2", NOTE), ("SE3", NOTE),
                                         ("Sim3", NOTE), ("Sim3", SR)])
def test_a_singular_block_is_named(group, conv, backend):
    block = SINGULAR["SO2" if group == "SO2" else "SO3"]
    x = _element(group, conv, block)
    with pytest.raises(ValueError, match=r"point 0.*singular \(det = 0\)"):
        evaluate(group, "log", [x], conv, backend=backend)


@pytest.mark.parametrize("backend", ["arb", "mpmath"])
@pytest.mark.parametrize("group, block", [
    ("SO3", np.diag([1.0, 1.0, -1.0])),          # on the orthogonal group
    ("SO3", np.diag([3.0, 0.5, -2.0])),          # far from it
    ("SO3", -3 * R3),
    ("SO2", np.array([[1.0, 2.0], [3.0, 4.0]])),
    ("SE3", np.diag([3.0, 0.5, -2.0])),
])
def test_a_reflection_is_named(group, block, backend):
    with pytest.raises(ValueError, match=r"point 0.*reflection"):
        evaluate(group, "log", [_element(group, NOTE, block)], NOTE, backend=backend)


@pytest.mark.parametrize("backend", ["arb", "mpmath"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_entry_is_the_existing_error(bad, backend):
    x = (3 * R3).reshape(1, 9).copy()
    x[0, 4] = bad
    with pytest.raises(ValueError, match="non-finite value"):
        evaluate("SO3", "log", [x], backend=backend)


_entries = st.floats(min_value=-8.0, max_value=8.0, allow_nan=False, allow_infinity=False,
                     allow_subnormal=False, width=64)


@settings(max_examples=30, deadline=None)
@given(st.lists(_entries, min_size=9, max_size=9),
       st.lists(st.integers(min_value=-12, max_value=12), min_size=3, max_size=3))
def test_any_nonsingular_block_with_positive_det(values, exponents):
    """Random entries, columns scaled by 2^k (|k| ≤ 12: condition numbers up to ~10⁹ and
    more), det > 0 exactly."""
    m = np.array(values, float).reshape(3, 3) * np.exp2(np.array(exponents, float))
    assume(_exact_det(m) > 0)
    sv = np.linalg.svd(m, compute_uv=False)
    assume(sv[-1] > 0 and sv[0] / sv[-1] < 1e10)
    u, _, vt = np.linalg.svd(m)
    q = u @ vt
    theta = math.acos(max(-1.0, min(1.0, (np.trace(q) - 1) / 2)))
    assume(theta < math.pi - 1e-3)  # mpmath's logm and the principal branch agree off π
    x = m.reshape(1, 9)
    t = evaluate("SO3", "log", [x], NOTE)
    assert t.status[0] == Status.CERTIFIED
    mp_t = evaluate("SO3", "log", [x], NOTE, backend="mpmath")
    assert mp_t.status[0] == Status.CERTIFIED
    assert np.array_equal(t.rounded, mp_t.rounded)
    assert _close(_ball_value(t), _independent_log("SO3", NOTE, x), tol=mpmath.mpf(10) ** -25)


def test_scipy_projects_these_blocks_onto_the_polar_factor_too():
    """scipy 1.17's ``Rotation.from_matrix`` orthogonalises a matrix that fails its
    orthogonality test by the SVD (Procrustes, U·Vᵀ: the polar factor for det > 0), so on these
    inputs it agrees with the reference to a few eps and needs no projection convention."""
    rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(3)
    blocks = [3 * R3, 0.5 * R3, BLOCKS[3]["shear"], R3 + 1e-8 * rng.standard_normal((3, 3))]
    x = np.stack(blocks).reshape(-1, 9)
    want = evaluate("SO3", "log", [x], NOTE).rounded
    got = rotation.from_matrix(x.reshape(-1, 3, 3)).as_rotvec()
    assert np.abs(got - want).max() <= 8 * np.finfo(np.float64).eps * np.abs(want).max()
