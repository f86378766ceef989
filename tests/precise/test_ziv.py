"""Correct rounding always decided, hi + lo within its stated bound (Ziv's strategy in
``reference.precise.certify``), checked against values computed here with mpmath alone.

Regression inputs: θ = fl(2π), where J⁻¹ and V⁻¹ reach −2.6e16 and a ball that already rounds
to one float64 is still far too wide for hi + lo to be within 2⁻⁸⁰; and a float32 subnormal
φ whose J entry is 4.6e-41 units above a rounding tie, which a ball of radius 2⁻²⁶⁸ cannot
decide (a relatively tight ball is no substitute for a decided rounding).
"""

from __future__ import annotations

import arb_expm_reference as ref
import mpmath as mp
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import ops
from reference.conventions import NOTE
from reference.precise import Status, evaluate
from reference.precise.mp import evaluate_mp
from verify.sampling import inputs as sampling
from verify.sampling.sampleset import Case

REL_BOUND = 2.0**-80
TWO_PI = float.fromhex("0x1.921fb54442d18p+2")  # fl(2π), 2.4e-16 below 2π


def so3_jl_inv_closed_form(phi):
    """J_l⁻¹(φ) = I − ½φ^ + (1/θ² − (1 + cos θ)/(2θ sin θ)) φ^², row-major."""
    x, y, z = (mp.mpf(float(v)) for v in phi)
    theta = mp.sqrt(x * x + y * y + z * z)
    c = 1 / theta**2 - (1 + mp.cos(theta)) / (2 * theta * mp.sin(theta))
    h = mp.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    m = mp.eye(3) - h / 2 + c * h * h
    return [m[i, j] for i in range(3) for j in range(3)]


OWN_ERROR = mp.mpf(10) ** -90


def assert_within_the_bound(truth, exact, own=OWN_ERROR):
    """hi + lo within 2⁻⁸⁰ relative of ``exact`` and within the radius (plus ``own``, the
    relative error of ``exact`` itself)."""
    assert truth.status[0] == Status.CERTIFIED
    for j, x in enumerate(exact):
        got = mp.mpf(truth.hi[0, j]) + mp.mpf(truth.lo[0, j])
        if x == 0:
            assert got == 0, (j, got)
            continue
        rel = abs(got - x) / abs(x)
        assert rel <= REL_BOUND, (j, mp.nstr(x, 30), mp.nstr(got, 30), mp.nstr(rel, 5))
        assert abs(got - x) <= mp.mpf(truth.radius[0, j]) + own * abs(x), j


def test_hi_lo_within_the_bound_at_fl_2pi():
    """SO(3) J_l⁻¹ and SE(3) V⁻¹ (its rotation block is J_l⁻¹ of φ) at θ = fl(2π): the
    diagonal is −25653050788007549.1225981…; before, hi + lo was off by 1.35e-22 relative."""
    with mp.workdps(100):
        phi = [0.0, TWO_PI, 0.0]
        exact = so3_jl_inv_closed_form(phi)
        assert abs(exact[0] + mp.mpf("25653050788007549.122598154")) < 1e-8
        assert_within_the_bound(evaluate("SO3", "jl_inv", [np.array([phi])]), exact)
        tau = [TWO_PI, 0.0, 0.0, float.fromhex("-0x1.7b80a82d0c045p-8"),
               float.fromhex("0x1.b58c777f194a1p-9"), float.fromhex("0x1.7bdd5091087b2p-10")]
        exact = so3_jl_inv_closed_form(tau[:3])
        assert_within_the_bound(evaluate("SE3", "V_inv", [np.array([tau])]), exact)


def test_se2_jl_inv_within_the_bound_at_fl_2pi():
    """SE(2) J_l⁻¹ at θ = −fl(2π) with |ρ| ~ 1e3, against the inverse of the series
    Σ adⁿ/(n+1)! at 150 digits (the condition number ~1e31 leaves ~120)."""
    tau = [-TWO_PI, float.fromhex("0x1.8157fe3e92804p+9"), float.fromhex("-0x1.52c452a5e43a8p+10")]
    with mp.workdps(150):
        exact = ref.jacobian("SE2", NOTE, tau, "l", True)
        assert_within_the_bound(evaluate("SE2", "jl_inv", [np.array([tau])]), exact)


def round_float32(x: mp.mpf) -> float:
    """Round-to-nearest-even of x to float32, subnormals included (by hand, on the 2⁻¹⁴⁹ grid
    below the smallest normal)."""
    if abs(x) < mp.mpf(2) ** -126:
        k = x * mp.mpf(2) ** 149
        n = mp.floor(k)
        frac = k - n
        if frac > 0.5 or (frac == 0.5 and int(n) % 2 == 1):
            n += 1
        return float(n) * 2.0**-149
    with mp.workprec(24):
        return float(+x)


def test_float32_near_tie_is_rounded_correctly():
    """φ = [0x1.2a8p-140, 0x1.d08p-140, 0x1.a6p-142]: J_r[1][2] is (298.5 + 4.58e-41)·2⁻¹⁴⁹,
    just above a tie, so its correct rounding is 0x1.2bp-141 (the reference used to return
    0x1.2ap-141, certified by its relative radius alone)."""
    phi = np.array([[float.fromhex("0x1.2a8p-140"), float.fromhex("0x1.d08p-140"),
                     float.fromhex("0x1.a6p-142")]], dtype=np.float32)
    t = evaluate("SO3", "jr", [phi], dtype="float32")
    assert t.status[0] == Status.CERTIFIED
    assert float(t.rounded[0, 5]) == float.fromhex("0x1.2bp-141")
    with mp.workprec(1200):
        x, y, z = (mp.mpf(float(v)) for v in phi[0])
        theta = mp.sqrt(x * x + y * y + z * z)
        a = (1 - mp.cos(theta)) / theta**2
        b = (theta - mp.sin(theta)) / theta**3
        c = 1 / theta**2 - (1 + mp.cos(theta)) / (2 * theta * mp.sin(theta))
        h = mp.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
        forms = {"jl": mp.eye(3) + a * h + b * h * h, "jr": mp.eye(3) - a * h + b * h * h,
                 "jl_inv": mp.eye(3) - h / 2 + c * h * h}
        k = forms["jr"][1, 2] * mp.mpf(2) ** 149
        assert 0 < k - mp.mpf(298.5) < mp.mpf(10) ** -40  # the input is what it claims
        for op, m in forms.items():
            t = evaluate("SO3", op, [phi], dtype="float32")
            assert t.status[0] == Status.CERTIFIED, op
            want = [round_float32(m[i, j]) for i in range(3) for j in range(3)]
            assert [float(v) for v in t.rounded[0]] == want, op


CASES = [(g, o) for (g, o) in ops.OPS]
DPS_600_BITS = 181  # 600 bits ≈ 180.6 decimal digits


@settings(max_examples=25, deadline=None)
@given(case=st.sampled_from(CASES), dtype=st.sampled_from(["float64", "float32"]),
       seed=st.integers(0, 2**16), pick=st.lists(st.integers(0, 63), min_size=3, max_size=3))
def test_rounded_equals_the_rounding_of_a_600_bit_evaluation(case, dtype, seed, pick):
    """On points of every regime of any operation, the certified ``rounded`` equals the rounding
    of the independent mpmath route at 600 bits."""
    group, op = case
    s = sampling.sample(Case(group, op, dtype), 64, seed=seed)
    idx = sorted({i % s.n for i in pick})
    inputs = [a[idx] for a in s.inputs]
    t = evaluate(group, op, inputs, dtype=dtype)
    m = evaluate_mp(group, op, inputs, NOTE, dtype=dtype, dps=DPS_600_BITS)
    both = (t.status == Status.CERTIFIED) & (m.status == Status.CERTIFIED)
    assert (t.status == Status.CERTIFIED).all(), (s.regimes[idx], t.status)
    a, b = t.rounded[both], m.rounded[both]
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    assert same.all(), (list(s.regimes[idx]), np.argwhere(~same))


SUBNORMAL32 = st.integers(-(2**23) + 1, 2**23 - 1).map(lambda k: k * 2.0**-149)


@settings(max_examples=40, deadline=None)
@given(phi=st.tuples(SUBNORMAL32, SUBNORMAL32, SUBNORMAL32),
       op=st.sampled_from(["exp", "jl", "jr", "jl_inv", "jr_inv"]))
def test_float32_subnormal_tangents_round_correctly(phi, op):
    """φ on the float32 subnormal grid, where the Jacobians' ½φ and φφᵀ/6 terms land on or
    next to rounding ties: the certified value is the correct rounding of the exact one
    (from the closed forms at 1200 bits, rounded here by hand); a point left undecided is
    UNCERTIFIED, never rounded wrongly."""
    x = np.array([phi], dtype=np.float32)
    t = evaluate("SO3", op, [x], dtype="float32")
    with mp.workprec(1200):
        a, b, c = (mp.mpf(float(v)) for v in x[0])
        theta2 = a * a + b * b + c * c
        h = mp.matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])
        if theta2 == 0:
            m = mp.eye(3)
        else:
            theta = mp.sqrt(theta2)
            p = (1 - mp.cos(theta)) / theta2
            q = (theta - mp.sin(theta)) / (theta2 * theta)
            r = 1 / theta2 - (1 + mp.cos(theta)) / (2 * theta * mp.sin(theta))
            m = {"exp": mp.eye(3) + mp.sin(theta) / theta * h + p * h * h,
                 "jl": mp.eye(3) + p * h + q * h * h, "jr": mp.eye(3) - p * h + q * h * h,
                 "jl_inv": mp.eye(3) - h / 2 + r * h * h,
                 "jr_inv": mp.eye(3) + h / 2 + r * h * h}[op]
        want = [round_float32(m[i, j]) for i in range(3) for j in range(3)]
    if t.status[0] == Status.CERTIFIED:
        assert [float(v) for v in t.rounded[0]] == want
    else:
        assert t.status[0] == Status.UNCERTIFIED


def test_an_exact_tie_behind_a_quaternion_rotation_is_decided():
    """SE(3) compose in the [q, t] form with q₁ a rotation about x: the x row of R(q₁) is
    exactly (1, 0, 0), so t_x = t₁ₓ + t₂ₓ exactly — here a float64 tie. R(q) = P(q)/‖q‖² keeps
    that row exact (q/‖q‖ with a square root did not, and the tie stayed open at 4096 bits);
    the rounding is the float sum's, ties to even."""
    from reference.conventions import Convention

    conv = Convention("rho_phi", "wxyz", "R_t_sinv", "quaternion")
    a = ["0x1.f2ebb0799b311p-1", "0x1.cbf36a497b8cep-3", "0x0.0p+0", "0x0.0p+0",
         "-0x1.8df324f5141fap-11", "-0x1.0c21aa677a1e5p-1", "-0x1.f794b7cab1ca8p-4"]
    b = ["0x1.ff550229a8ed0p-1", "-0x1.e3c0340a25c09p-8", "-0x1.77ce73498b49fp-8",
         "0x1.9b3d5021ef945p-5", "-0x1.45f3180b59d14p-9", "-0x1.b1db5d31ba787p-12",
         "0x1.e03708492ca63p-10"]
    x = [np.array([[float.fromhex(h) for h in r]]) for r in (a, b)]
    with mp.workprec(200):
        exact = mp.mpf(x[0][0, 4]) + mp.mpf(x[1][0, 4])
        rounded = mp.mpf(float(x[0][0, 4] + x[1][0, 4]))
        ulp = mp.mpf(float(np.spacing(abs(x[0][0, 4] + x[1][0, 4]))))
        assert abs(exact - rounded) == ulp / 2  # a true tie: halfway between two floats
    t = evaluate("SE3", "compose", x, conv)
    assert t.status[0] == Status.CERTIFIED
    assert t.rounded[0, 4] == x[0][0, 4] + x[1][0, 4]
