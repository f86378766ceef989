"""The central check of the reference: the mpmath backend (series, Newton polar factor,
Gauss–Jordan) and the Arb backend (certified balls) agree to 40 significant digits on every
operation × convention × regime, including inputs that are not exactly in the group."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from reference import ops
from reference.conventions import NOTE, Convention
from reference.precise import Status, evaluate
from reference.precise.mp import evaluate_mp
from reference.precise.mp.probes import points, tangents_note, to_convention
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

DIGITS = 45
AGREE = mpmath.mpf(10) ** -40
NEGLIGIBLE = mpmath.mpf(2) ** -1074 * mpmath.mpf(10) ** -20  # far below any float

TANGENT_CONVENTIONS = {
    "SO2": [NOTE], "SO3": [NOTE], "S3": [NOTE],
    "SE2": [NOTE, Convention(tangent_order="rho_phi")],
    "SE3": [NOTE, Convention(tangent_order="rho_phi")],
    "Sim3": [NOTE, Convention(tangent_order="rho_phi", sim3_matrix="sR_t_1")],
}
ELEMENT_CONVENTIONS = {
    "SO2": [NOTE],
    "SO3": [NOTE, Convention(quaternion_order="xyzw")],
    "S3": [NOTE, Convention(quaternion_order="xyzw")],
    "SE2": [NOTE, Convention(tangent_order="rho_phi")],
    "SE3": [NOTE, Convention(tangent_order="rho_phi"), Convention(rotation_form="quaternion"),
            Convention(rotation_form="quaternion", quaternion_order="xyzw",
                       tangent_order="rho_phi")],
    "Sim3": [NOTE, Convention(sim3_matrix="sR_t_1"), Convention(rotation_form="quaternion"),
             Convention(rotation_form="quaternion", sim3_matrix="sR_t_1",
                        quaternion_order="xyzw", tangent_order="rho_phi"),
             Convention(tangent_order="rho_phi")],
}


MANIFOLD_OPS = ("rplus", "lplus", "rminus", "lminus", "interpolate", "slerp")


def _cases():
    for (g, name), o in ops.OPS.items():
        tangent_only = all(k == "tangent" for k in o.inputs) and o.output != "element"
        convs = (TANGENT_CONVENTIONS if tangent_only else ELEMENT_CONVENTIONS)[g]
        if "euler" in (*o.inputs, o.output):
            convs = [NOTE]  # no convention field moves an Euler angle or a rotation matrix
        for conv in convs:
            yield pytest.param(g, name, conv, id=f"{g}-{name}-{conv.key()}")


def _tangents(group: str, conv: Convention) -> np.ndarray:
    note, labels = tangents_note(group)
    if conv != NOTE:
        # every regime is covered in the note's convention; the others, which only move
        # entries, are checked on the regimes where a slip shows most
        keep = [i for i, lab in enumerate(labels) if lab.split("/")[0] in
                ("subnormal", "medium", "near_pi", "beyond_pi")]
        note = note[keep]
    return to_convention(group, note, conv)


def _elements(group: str, conv: Convention) -> np.ndarray:
    """exp of every probe tangent (rounded), plus a rotation by exactly π."""
    x = evaluate(group, "exp", [_tangents(group, conv)], conv).rounded
    return np.vstack([x, _exact_pi(group, conv)])


def _exact_pi(group: str, conv: Convention) -> np.ndarray:
    """A rotation by exactly π (about x), as a float input."""
    if group == "SO2":
        return np.array([[-1.0, 0.0, 0.0, -1.0]])
    if group == "SE2":
        return np.array([[-1.0, 0.0, 0.5, 0.0, -1.0, 2.0, 0.0, 0.0, 1.0]])
    if group == "SO3":
        return _with_block(group, conv, np.diag([1.0, -1.0, -1.0]))
    q = [0.0, 1.0, 0.0, 0.0] if conv.quaternion_order == "wxyz" else [1.0, 0.0, 0.0, 0.0]
    if group == "S3":
        return np.array([q])
    if conv.rotation_form == "quaternion":
        return np.array([q + [0.25, -1.0, 3.0] + ([2.0] if group == "Sim3" else [])])
    return _with_block(group, conv, np.diag([1.0, -1.0, -1.0]))


def _with_block(group: str, conv: Convention, r: np.ndarray) -> np.ndarray:
    if group == "SO3":
        return r.reshape(1, 9)
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = [0.25, -1.0, 3.0]
    if group == "Sim3":
        if conv.sim3_matrix == "sR_t_1":
            m[:3, :3] *= 2.0
        else:
            m[3, 3] = 0.5
    return m.reshape(1, 16)


def inputs_for(group: str, op: str, conv: Convention) -> list[np.ndarray]:
    kinds = ops.op(group, op).inputs
    if op.startswith(("from_euler_", "to_euler_")):
        # the sampler's regimes (generic, near and exactly at the lock, near the identity,
        # outside the ranges), 40 points; to_euler's rotations are the Arb reference's
        # from_euler of its draw, which the backends are compared on here in turn
        return list(sample(Case(group, op), 40, seed=3).inputs)
    if kinds == ("tangent",):
        return [_tangents(group, conv)]
    if kinds == ("axis", "angle"):
        # each probe's rotation vector as an axis (off unit by its rounding) and its angle
        tau = _tangents(group, conv)
        theta = np.linalg.norm(tau, axis=1, keepdims=True)
        axis = np.where(theta > 0, tau / np.where(theta > 0, theta, 1), [[0.0, 0.0, 1.0]])
        return [axis, theta * np.resize([1.0, -1.0], (len(theta), 1))]
    if kinds == ("quaternion",):
        q = evaluate("S3", "exp", [_tangents("S3", conv)], conv).rounded
        return [np.vstack([q, 3.7 * q[2:4], (1 + 2**-30) * q[5:6]])]
    x = _elements(group, conv)
    if op in ("jl_inv_log", "jr_inv_log"):
        # Log and J⁻¹ are compared on every probe on their own: every third element checks
        # that the two backends compose them alike
        return [x[::3]]
    if op in MANIFOLD_OPS:
        # exp, log, compose and inverse are compared on every probe on their own; every
        # fourth element (with the exact half-turn) checks that the backends compose them
        # alike, with a second element equal, reversed or the first's neighbour
        x = np.vstack([x[::4], x[-1:]])
        if kinds == ("element", "tangent"):
            return [x, _tangents(group, conv)[::-1][:len(x)]]
        y = np.vstack([x[:2], x[::-1][2:]])  # Y = X for the first two points
        if kinds == ("element", "element"):
            return [y, x]
        t = np.resize([0.0, 1.0, 0.3, -0.5, 1.7, 1e-10], (len(x), 1))
        return [x, y, t]
    if kinds == ("element",):
        return [x]
    if kinds == ("element", "element"):
        return [x, x[::-1].copy()]
    return [x, points(group, len(x))]


def _agree(a: str, b: str) -> bool:
    x, y = mpmath.mpf(a), mpmath.mpf(b)
    diff = abs(x - y)
    return diff <= AGREE * max(abs(x), abs(y)) or diff <= NEGLIGIBLE


def compare(group: str, op: str, inputs, conv: Convention) -> tuple[int, list[str]]:
    """(number of points compared, descriptions of disagreements)."""
    with mpmath.workdps(60):
        arb = evaluate(group, op, inputs, conv, decimal_digits=DIGITS)
        mp = evaluate_mp(group, op, inputs, conv, decimal_digits=DIGITS)
        compared, bad = 0, []
        for i in range(len(inputs[0])):
            if arb.status[i] != Status.CERTIFIED or mp.status[i] != Status.CERTIFIED:
                continue
            compared += 1
            if arb.branch_cut[i] != mp.branch_cut[i]:
                bad.append(f"point {i}: branch_cut arb={arb.branch_cut[i]} mp={mp.branch_cut[i]}")
            if arb.branch_cut[i] and op in MANIFOLD_OPS:
                # X⁻¹Y within rounding of a half-turn that neither input shows exactly: both
                # branches are the principal Log and each backend may take either (mpmath's
                # polar iteration does not keep a 1e-323 sine's sign)
                continue
            for j, (a, b) in enumerate(zip(arb.decimal[i], mp.decimal[i])):
                if not _agree(a, b):
                    hexes = [[float(v).hex() for v in arr[i]] for arr in inputs]
                    bad.append(f"point {i} component {j}: arb {a} mp {b}; input {hexes}")
    return compared, bad


@pytest.mark.parametrize("group, op, conv", list(_cases()))
def test_backends_agree_to_40_digits(group, op, conv):
    inputs = inputs_for(group, op, conv)
    compared, bad = compare(group, op, inputs, conv)
    n = len(inputs[0])
    # both must certify nearly every probe, or the comparison would say little
    assert compared >= n - 2, f"only {compared} of {n} points certified by both backends"
    assert not bad, "\n".join(bad[:10])


def _perturbed(group: str, x: np.ndarray, eps: float, seed: int) -> np.ndarray:
    """x with its rotation (or sR) block moved off the group by about eps; the bottom row
    [0 … 0 1] of a homogeneous matrix is left as it is."""
    rng = np.random.default_rng(seed)
    dim = ops.group(group).matrix_dim
    rows = dim if group in ("SO2", "SO3") else dim - 1
    m = x.reshape(len(x), dim, dim).copy()
    m[:, :rows, :rows] += eps * rng.normal(size=(len(x), rows, rows))
    return m.reshape(x.shape)


def _non_orthogonal_cases():
    for eps in (1e-12, 1e-3):
        for op in ("log", "adjoint", "compose", "inverse", "act"):
            for group, conv in [("SO2", NOTE), ("SO3", NOTE), ("SE2", NOTE), ("SE3", NOTE),
                                ("Sim3", NOTE), ("Sim3", Convention(sim3_matrix="sR_t_1"))]:
                yield pytest.param(group, conv, op, eps, id=f"{group}-{op}-{conv.key()}-{eps}")


@pytest.mark.parametrize("group, conv, op, eps", list(_non_orthogonal_cases()))
def test_non_orthogonal_matrices_have_the_same_meaning(group, conv, op, eps):
    """A float matrix off the group: both backends take the same polar factor, scale and
    group formula (see the semantics in reference.precise and reference.precise.mp)."""
    x = _elements(group, conv)
    x = _perturbed(group, x[[i % len(x) for i in (3, 5, 6, 8, 11)]], eps, seed=7)
    kinds = ops.op(group, op).inputs
    inputs = {1: [x], 2: [x, x[::-1].copy()]}[len(kinds)] if "point" not in kinds else \
        [x, points(group, len(x))]
    compared, bad = compare(group, op, inputs, conv)
    assert compared == len(x), f"only {compared} of {len(x)} points certified by both"
    assert not bad, "\n".join(bad[:10])


@pytest.mark.parametrize("group, op, conv", [
    ("S3", op, conv) for op in ("log", "adjoint", "compose", "inverse", "act")
    for conv in (NOTE, Convention(quaternion_order="xyzw"))
] + [
    (g, op, Convention(rotation_form="quaternion")) for g in ("SE3", "Sim3")
    for op in ("log", "adjoint", "compose", "inverse", "act")
] + [("SO3", "from_quaternion", NOTE)])
def test_non_unit_quaternions_have_the_same_meaning(group, op, conv):
    base = inputs_for(group, op, conv)
    x = base[0].copy()
    qs = slice(0, 4)
    x[:, qs] *= np.array([3.7, 0.25, 1 + 2**-40, 1 - 2**-20] * len(x))[: len(x), None]
    compared, bad = compare(group, op, [x] + base[1:], conv)
    assert compared >= len(x) - 2
    assert not bad, "\n".join(bad[:10])


@pytest.mark.parametrize("group", ["SE2", "SE3"])
def test_compose_ignores_the_bottom_row_as_every_other_op_does(group):
    x = _elements(group, NOTE)[[3, 5]].copy()
    x[:, -1] = 1 + 2**-20  # not [0 … 0 1]: not an element, but a float input all the same
    compared, bad = compare(group, "compose", [x, x[::-1].copy()], NOTE)
    assert compared == 2 and not bad, "\n".join(bad[:4])


def test_the_probes_visit_every_regime():
    _, labels = tangents_note("SE3")
    for regime in ("zero", "subnormal", "tiny", "near_pi", "beyond_pi", "near_2pi"):
        assert any(label.startswith(regime) for label in labels)
    note, _ = tangents_note("Sim3")
    assert {0.0, 1e-10, 20.0, -20.0} <= set(note[:, 6].tolist())
    assert min(abs(math.pi - np.linalg.norm(r[:3])) for r in note) < 1e-15


ANGLE = st.one_of(
    st.floats(-40, 0.9).map(lambda e: 10.0**e),  # 1e-40 … 8: every scale of θ
    st.sampled_from([math.pi, math.nextafter(math.pi, 0), 2 * math.pi, 0.0, 5e-324]),
)
UNIT = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda u: 0.1 < math.hypot(*u))


@settings(max_examples=25, deadline=None)
@given(ANGLE, UNIT, st.tuples(*[st.floats(-1e3, 1e3)] * 3),
       st.sampled_from(["exp", "log", "jl", "jr_inv", "adjoint", "V_inv"]))
@example(5e-324, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), "jr_inv")
@example(5e-324, (0.6, 0.8, 0.0), (1.0, -2.0, 3.0), "V_inv")
def test_backends_agree_at_random_points(theta, u, rho, op):
    n = math.hypot(*u)
    tau = np.array([[theta * c / n for c in u] + list(rho)])
    x = evaluate("SE3", "exp", [tau], NOTE).rounded if op in ("log", "adjoint") else tau
    if op in ("jr_inv", "V_inv") and 5e-324 in np.abs(tau[0, :3]):
        # J⁻¹ and V⁻¹ are I ∓ Φ/2 + …: an entry φ_k/2 = 2⁻¹⁰⁷⁵ (where the Φ² term is 0) is
        # exactly a rounding tie. The mpmath backend estimates radii, so it can never settle an
        # exact tie in a series op and leaves the point UNCERTIFIED (documented in
        # reference.precise.mp); Arb's exact balls decide it (ties to even: 0).
        arb = evaluate("SE3", op, [x], NOTE, decimal_digits=DIGITS)
        mp = evaluate_mp("SE3", op, [x], NOTE)
        assert arb.status[0] == Status.CERTIFIED and mp.status[0] == Status.UNCERTIFIED
        tie = mpmath.ldexp(mpmath.mpf(1), -1075)
        half = np.array([abs(abs(mpmath.mpf(d)) - tie) <= tie * AGREE for d in arb.decimal[0]])
        assert half.any() and (arb.rounded[0][half] == 0).all()
        return
    compared, bad = compare("SE3", op, [x], NOTE)
    assert compared == 1 and not bad, bad


SYMMETRIC_PI = np.array([float.fromhex(h) for h in (
    "0x1.11ca3ap-1", "-0x1.7e85dp-1", "0x1.94463ep-2", "-0x1.7e85dp-1", "-0x1.45c9b2p-1",
    "-0x1.899a08p-3", "0x1.94463ep-2", "-0x1.899a08p-3", "-0x1.cc0088p-1")]).reshape(3, 3)
"""An exactly symmetric rotation block, about a non-coordinate axis (a near-π float64 rotation
cast to float32): its polar factor is exactly symmetric, so θ = π exactly."""


SYMMETRIC_CASES = [("SO3", "log", NOTE), ("SO3", "to_quaternion", NOTE), ("SE3", "log", NOTE),
                   ("Sim3", "log", NOTE), ("Sim3", "log", Convention(sim3_matrix="sR_t_1"))]


@pytest.mark.parametrize("group, op, conv", SYMMETRIC_CASES)
def test_log_of_an_exactly_symmetric_rotation_is_certified(group, op, conv):
    """At θ = π exactly either sign of the axis is principal: both backends certify the point,
    flag the branch cut, and their answers are one of the two, to 40 digits."""
    x = _with_block(group, conv, SYMMETRIC_PI)
    assert (SYMMETRIC_PI == SYMMETRIC_PI.T).all()
    assert np.count_nonzero(SYMMETRIC_PI) == 9  # not about a coordinate axis
    for dtype in ("float64", "float32"):
        arb = evaluate(group, op, [x], conv, dtype=dtype, decimal_digits=DIGITS)
        mp = evaluate_mp(group, op, [x], conv, dtype=dtype, decimal_digits=DIGITS)
        assert arb.status[0] == mp.status[0] == Status.CERTIFIED
        assert arb.branch_cut[0] and mp.branch_cut[0]
    # both take the axis with its largest component positive, so the answers coincide
    compared, bad = compare(group, op, [x], conv)
    assert compared == 1 and not bad, bad


@pytest.mark.parametrize("group, conv", [("SO3", NOTE), ("SE3", NOTE),
                                         ("Sim3", Convention(sim3_matrix="sR_t_1"))])
def test_log_of_a_symmetric_positive_definite_block_is_exactly_zero(group, conv):
    """A symmetric block off the group with polar factor I: the rotation part is exactly 0."""
    x = _with_block(group, conv, np.diag([1.0, 1.0 + 2**-30, 1.0 - 2**-40]))
    arb = evaluate(group, "log", [x], conv, decimal_digits=DIGITS)
    assert arb.status[0] == Status.CERTIFIED and not arb.branch_cut[0]
    rot = slice(0, 3)
    assert (arb.hi[0, rot] == 0).all() and (arb.lo[0, rot] == 0).all()
    assert arb.decimal[0][rot] == ["0"] * 3
    compared, bad = compare(group, "log", [x], conv)
    assert compared == 1 and not bad, bad


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize("group", list(ops.GROUPS))
@pytest.mark.parametrize("op", ["exp", "log", "adjoint", "act"])
def test_both_backends_round_to_the_same_floats(group, op, dtype):
    """The correctly rounded values, the double-doubles and the branch flags coincide."""
    inputs = [a.astype(dtype) for a in inputs_for(group, op, NOTE)]
    arb = evaluate(group, op, inputs, NOTE, dtype=dtype)
    mp = evaluate_mp(group, op, inputs, NOTE, dtype=dtype)
    assert (mp.status == Status.CERTIFIED).sum() >= len(mp.status) - 2
    both = (arb.status == Status.CERTIFIED) & (mp.status == Status.CERTIFIED)
    assert both.sum() >= len(both) - 2
    assert arb.rounded.dtype == mp.rounded.dtype == np.dtype(dtype)
    np.testing.assert_array_equal(arb.rounded[both], mp.rounded[both])
    # hi + lo is within each backend's radius of the value (Arb stops once the rounding is
    # settled, so its lo, and for float32 even its hi, may hold only what that needs)
    slack = arb.radius[both] + mp.radius[both] + np.abs(arb.hi[both]) * 2.0**-104
    gap = np.abs((arb.hi[both] - mp.hi[both]) + (arb.lo[both] - mp.lo[both]))
    assert (gap <= slack).all()
    np.testing.assert_array_equal(arb.branch_cut[both], mp.branch_cut[both])


NEAR_IDENTITY = np.array([[float.fromhex(h) for h in (
    "0x1.ffffef390876cp-1", "-0x1.0624da5218a62p-10", "0", "0x1.0624da5218a62p-10",
    "0x1.ffffef390876cp-1", "0", "0x1.f33acab89e173p-50", "0", "1")]])
"""A near-identity block whose exact zeros become ~1e-21 in the polar factor (products of its
small entries): the mpmath Newton iteration once never settled them at ≥ 80 digits."""


@pytest.mark.parametrize("dps", [30, 80, 120])
def test_the_mpmath_polar_iteration_settles_entries_near_zero(dps):
    from reference.precise.mp import matrices

    with mpmath.workdps(dps):
        a = [[mpmath.mpf(float(v)) for v in NEAR_IDENTITY[0, 3 * i:3 * i + 3]] for i in range(3)]
        q = matrices.polar(a)
        qtq = [[mpmath.fsum(q[k][i] * q[k][j] for k in range(3)) for j in range(3)]
               for i in range(3)]
        off = max(abs(qtq[i][j] - (1 if i == j else 0)) for i in range(3) for j in range(3))
        assert off < mpmath.mpf(10) ** -(dps - 2)
        assert q[0][2] != 0  # the exact zero of the input is a tiny non-zero entry of Q


def test_both_backends_certify_the_log_of_a_block_with_tiny_polar_entries():
    compared, bad = compare("SO3", "log", [NEAR_IDENTITY], NOTE)
    assert compared == 1 and not bad, bad
