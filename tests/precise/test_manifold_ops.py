"""The reference's manifold operations (⊕, ⊖, interpolate, S³ slerp) on the inputs where they
are hard: what they must give exactly, how they relate to each other, and the two backends'
agreement on the sampler's nearby pairs (Y within 1e-300 … 1e-2 of X, half-turns apart,
nearly antipodal quaternions). Both backends are the reference; the exact values asserted
here follow from the definitions, not from either backend."""

from __future__ import annotations

import numpy as np
import pytest

from reference import ops
from reference.conventions import NOTE, Convention
from reference.precise import Status, evaluate
from verify.sampling import Case, sample

GROUPS = list(ops.GROUPS)
QUATERNION_FORM = Convention(rotation_form="quaternion", quaternion_order="xyzw",
                             tangent_order="rho_phi")


def _elements(group: str, conv=NOTE, n: int = 12, seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    tau = rng.normal(size=(n, ops.group(group).dof)) * np.resize([0.1, 1.0, 3.0], (n, 1))
    return evaluate(group, "exp", [tau], conv).rounded


def _conventions(group: str):
    return [NOTE, QUATERNION_FORM] if group in ("SE3", "Sim3") else [NOTE]


@pytest.mark.parametrize("group", GROUPS)
def test_y_minus_itself_is_exactly_zero_and_x_plus_zero_is_x(group):
    for conv in _conventions(group):
        x = _elements(group, conv)
        t = evaluate(group, "rminus", [x, x], conv)  # X⁻¹X: RᵀR (polar factor I), Rᵀt − Rᵀt
        assert (t.status == Status.CERTIFIED).all()
        assert np.all(t.rounded == 0) and np.all(t.hi == 0), (group, conv.key())
        # X X⁻¹ has the translation (I − RRᵀ)t: not 0 for a rounded R, but an ulp of t
        t = evaluate(group, "lminus", [x, x], conv)
        assert (t.status == Status.CERTIFIED).all()
        if group in ("SO2", "SO3", "S3"):
            assert np.all(t.hi == 0), (group, conv.key())
        assert np.abs(t.hi).max() < 1e-14, (group, conv.key())
        zero = np.zeros((len(x), ops.group(group).dof))
        for op in ("rplus", "lplus"):
            t = evaluate(group, op, [x, zero], conv)
            assert np.array_equal(t.rounded, x), (group, op, conv.key())
        t0 = evaluate(group, "interpolate", [x, x[::-1].copy(), np.zeros((len(x), 1))], conv)
        assert np.array_equal(t0.rounded, x), (group, conv.key())


@pytest.mark.parametrize("group", GROUPS)
def test_interpolate_reaches_y_at_one_and_rplus_inverts_rminus(group):
    """X · Exp(Log(X⁻¹Y)) is Y (the polar factor of X⁻¹Y: within an ulp of the rounded Y;
    for S³ ±Y, the principal Log taking the shorter arc) and X ⊕ (Y ⊖ X) the same;
    Y ⊖ X = −(X ⊖ Y) away from the cut."""
    x = _elements(group, seed=1)
    y = _elements(group, seed=2)

    def near_y(z):
        if group == "S3":
            z = np.where((np.sum(z * y, axis=1) < 0)[:, None], -z, z)
        return np.max(np.abs(z - y)) < 1e-14

    assert near_y(evaluate(group, "interpolate", [x, y, np.ones((len(x), 1))]).rounded)
    d = evaluate(group, "rminus", [y, x]).rounded
    assert near_y(evaluate(group, "rplus", [x, d]).rounded), group
    d_rev = evaluate(group, "rminus", [x, y]).rounded
    np.testing.assert_allclose(d_rev, -d, rtol=1e-13, atol=1e-15)


def test_s3_interpolate_is_slerp_along_the_shorter_arc():
    """interpolate (principal Log of q₀⁻¹q₁, w ≥ 0) and slerp (the arc as given) are one
    function where q₀·q₁ ≥ 0 and interpolate(q₀, q₁) = slerp(q₀, −q₁) where it is < 0: two code
    paths (exp ∘ scale ∘ log, and the rotation by (cos tΩ, sin tΩ u))."""
    q0 = _elements("S3", seed=3, n=24)
    q1 = _elements("S3", seed=4, n=24)
    q1[::2] *= -1  # q and −q are one rotation: both hemispheres
    t = np.resize([0.0, 0.25, 0.5, 1.0, -0.5, 1.5], (24, 1))
    flip = np.sum(q0 * q1, axis=1) < 0
    assert flip.any() and (~flip).any()
    shorter = np.where(flip[:, None], -q1, q1)
    a = evaluate("S3", "interpolate", [q0, q1, t])
    b = evaluate("S3", "slerp", [q0, shorter, t])
    assert (a.status == Status.CERTIFIED).all() and (b.status == Status.CERTIFIED).all()
    np.testing.assert_allclose(a.hi, b.hi, rtol=0, atol=4e-16)
    direct = evaluate("S3", "slerp", [q0, q1, t]).hi  # the longer arc where q₀·q₁ < 0
    mid = (t[:, 0] == 0.5) & flip
    assert mid.any() and np.all(np.abs(direct[mid] - a.hi[mid]).max(axis=1) > 0.1)


def test_slerp_of_a_quaternion_with_itself_is_it_and_antipodes_are_undecided():
    q = _elements("S3", n=6)
    t = np.full((6, 1), 0.37)
    same = evaluate("S3", "slerp", [q, q, t])
    assert np.array_equal(same.rounded, q)
    opposite = evaluate("S3", "slerp", [q, -q, t], max_prec=256)
    assert (opposite.status == Status.UNCERTIFIED).all()  # every great circle is an arc
    mp = evaluate("S3", "slerp", [q, -q, t], backend="mpmath")
    assert (mp.status == Status.UNDEFINED).all()


def test_rminus_at_a_half_turn_is_on_the_cut():
    """X⁻¹Y a rotation by exactly π (Y = X·H exactly, H = diag(1, −1, −1): the polar factor of
    XᵀXH is H, though no test of the input shows it): both signs of the axis are the principal
    Log, flagged; Arb certifies one (mpmath's estimate leaves the axis's zero entries, noise
    around 0 there, open)."""
    x = _elements("SO3", n=1)
    half = np.diag([1.0, -1.0, -1.0]).reshape(1, 9)
    y = evaluate("SO3", "compose", [x, half]).rounded
    for backend in ("arb", "mpmath"):
        t = evaluate("SO3", "rminus", [y, x], backend=backend)
        assert backend == "mpmath" or (t.status == Status.CERTIFIED).all()
        assert t.branch_cut.all() and abs(np.linalg.norm(t.hi) - np.pi) < 1e-12, backend
        t = evaluate("SO3", "interpolate", [x, y, np.array([[0.5]])], backend=backend)
        assert t.branch_cut.all(), backend


@pytest.mark.parametrize("group, op", [("SO3", "rminus"), ("SE3", "lminus"),
                                       ("Sim3", "rminus"), ("SE2", "interpolate"),
                                       ("S3", "slerp"), ("S3", "interpolate"),
                                       ("SO3", "from_axis_angle"), ("S3", "to_axis_angle")])
def test_backends_agree_on_the_samplers_nearby_pairs(group, op):
    """The sampler's hard pairs (every angle regime of X⁻¹Y): both backends certify them and
    round them to the same floats."""
    s = sample(Case(group, op), n=40, seed=3)
    a = evaluate(group, op, list(s.inputs))
    b = evaluate(group, op, list(s.inputs), backend="mpmath")
    ok = (a.status == Status.CERTIFIED) & (b.status == Status.CERTIFIED)
    assert ok.sum() >= len(ok) - 1, f"{group}.{op}: {ok.sum()} of {len(ok)} certified by both"
    assert np.array_equal(a.rounded[ok], b.rounded[ok]), f"{group}.{op}"
    assert np.array_equal(a.branch_cut[ok], b.branch_cut[ok]), f"{group}.{op}"
    assert {"zero", "tiny", "small", "medium", "near_pi"} <= set(s.regimes.tolist())


@pytest.mark.parametrize("group", ["SO3", "S3"])
def test_axis_angle_at_the_identity_a_half_turn_and_back(group):
    """to_axis_angle of the identity is [eₓ, 0] exactly (any axis is right there); of a
    half-turn about eᵧ it is θ = π on the cut; and from_axis_angle of (u, θ) for a unit u is
    Exp(θu), which to_axis_angle takes back within an ulp for θ ∈ (0, π)."""
    one = np.eye(3).reshape(1, 9) if group == "SO3" else np.array([[1.0, 0, 0, 0]])
    t = evaluate(group, "to_axis_angle", [one])
    assert t.status[0] == Status.CERTIFIED and np.array_equal(t.rounded, [[1.0, 0, 0, 0]])
    half = (np.diag([-1.0, 1.0, -1.0]).reshape(1, 9) if group == "SO3"
            else np.array([[0.0, 0.0, 1.0, 0.0]]))
    t = evaluate(group, "to_axis_angle", [half])
    assert t.branch_cut[0] and t.rounded[0, 3] == np.pi and abs(t.rounded[0, 1]) == 1.0
    rng = np.random.default_rng(7)
    u = rng.normal(size=(8, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    theta = rng.uniform(1e-3, 3.0, size=(8, 1))
    x = evaluate(group, "from_axis_angle", [u, theta]).rounded
    # θ·u rounded is within an ulp of θ u/‖u‖: the two elements within a few ulps
    np.testing.assert_allclose(x, evaluate(group, "exp", [theta * u]).rounded, rtol=0,
                               atol=2e-15)
    back = evaluate(group, "to_axis_angle", [x]).rounded
    np.testing.assert_allclose(back[:, :3], u, atol=1e-14)
    np.testing.assert_allclose(back[:, 3:], theta, rtol=1e-14)
    with pytest.raises(ValueError, match="axis is zero"):
        evaluate(group, "from_axis_angle", [np.zeros((1, 3)), np.ones((1, 1))])
