"""The GTSAM adapters (targets ``gtsam`` and ``gtsam-se2``): declared conventions, a small run of
every offered case, the reproducer snippets, and the defects the standard run found."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

try:
    import gtsam  # noqa: F401
except ImportError:
    pytest.skip("gtsam not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import programs_output
from verdict_agreement import assert_gate_and_report_agree

from reference import ops as catalogue
from reference.precise import evaluate
from verify import runner
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case
from verify.targets.libs import adapters, gtsam_lib

NAMES = ("gtsam", "gtsam-se2")
PIN = Path(__file__).resolve().parents[2] / "envs" / "main" / "gtsam.txt"
EPS = np.finfo(np.float64).eps
# inf outputs, a real defect (see NOT_FINITE below): Pose2::LogmapDerivative at θ = ±fl(2π).
KNOWN_FAILURES = {("SE2", "jl_inv"): {"near_2pi"}, ("SE2", "jr_inv"): {"near_2pi"},
                  # Logmap's H is LogmapDerivative at Logmap's value: its defects (DEFECTS)
                  ("SO3", "jr_inv_log"): {"near_pi"},
                  ("SE3", "jr_inv_log"): {"small", "medium", "near_pi"},
                  ("SE2", "jr_inv_log"): {"tiny", "small", "medium"}}


def test_adapters_are_listed_with_the_pinned_version():
    pinned = next(line.split("==")[1].strip() for line in PIN.read_text().splitlines()
                  if line.startswith("gtsam=="))
    found = adapters()
    for name in NAMES:
        assert found[name].module == gtsam_lib.__name__
        made = getattr(gtsam_lib, found[name].factory)()
        assert made.name == name and made.version == pinned


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_fit_the_reference(name):
    checks.check_declared_conventions_fit(name)


@pytest.mark.parametrize("name", NAMES)
def test_a_small_standard_run_gives_outputs_for_every_offered_case(name):
    run = runner.run(name, budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert len(offered) == len(getattr(gtsam_lib, adapters()[name].factory)().ops)
    for cr in offered:
        assert cr.result.error is None, f"{cr.case.key()}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.case.key()
        failed = {s.regime for s in cr.result.summaries if s.failures}
        allowed = KNOWN_FAILURES.get((cr.case.group, cr.case.op), set())
        assert failed <= allowed, f"{cr.case.key()}: failures in {sorted(failed - allowed)}"
    assert_gate_and_report_agree(run, name)


def test_snippets_reproduce_the_adapter_bit_for_bit():
    """Every op's stand-alone snippet prints exactly what the adapter returns at that point."""
    targets = {name: getattr(gtsam_lib, adapters()[name].factory)() for name in NAMES}
    sources, expected = [], []
    for t in targets.values():
        for group, op in t.ops:
            s = sample(Case(group, op, "float64", t.convention), 24, 3)
            i = int(np.flatnonzero(s.regimes == "medium")[0]) if (s.regimes == "medium").any() \
                else 0
            point = [a[i:i + 1] for a in s.inputs]
            expected.append(t.run(group, op, point, "float64")[0])
            sources.append(gtsam_lib.snippet(group, op, "float64",
                                             [[float(v).hex() for v in a[0]] for a in point]))
    for want, got in zip(expected, programs_output(sources)):
        assert np.array_equal(np.asarray(got), want)


# Defects found by `lieverify check gtsam --budget standard` (and gtsam-se2): the worst inputs of
# the run, as hex, with the error (normwise, in eps, against the reference) each must keep
# showing. The run's measured errors are in the comments; the bounds sit well below them.
DEFECTS = [
    # so3::DexpFunctor's near-π branch (δ² < 1e-6) replaces D(θ) by its first-order Taylor
    # polynomial about π: 4.6e6 eps at θ = π − 5.8e-4 (κ = 1.7).
    ("gtsam", "SO3", "jr_inv", [["-0x1.9219ca70063c6p+1", "0x0.0p+0", "0x0.0p+0"]], 1e6),
    # Pose3::Logmap applies the same kernel's left inverse to t: 2.3e7 eps (κ = 881).
    ("gtsam", "SE3", "log", [[
        "-0x1.4ecedbbbdc50cp-2", "-0x1.39bbe7743ec33p-1", "-0x1.705cc76cc3fbcp-1",
        "0x1.3cea6a963faa0p+11", "-0x1.3a007a06e88bdp-1", "-0x1.c43d6d7dc466fp-2",
        "0x1.4f492c17086e0p-1", "-0x1.f892b17a7c4a9p+9", "-0x1.7022553054142p-1",
        "0x1.4f89572512eb4p-1", "-0x1.d9e755a6e3441p-3", "0x1.2d4a589056ac6p+7",
        "0x0.0p+0", "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"]], 1e7),
    # J_r⁻¹ at θ = fl(2π) (y axis): the exact value is finite (entries −6.3e16), GTSAM's has
    # entries 2.3e32: 3.7e31 eps (κ = 2.2e14).
    ("gtsam", "SO3", "jr_inv", [["0x0.0p+0", "0x1.921fb54442d18p+2", "0x0.0p+0"]], 1e25),
    # Similarity3::GetV for |λ| ≤ 3.2e-5 sets alpha = 0 instead of 1/(1 + θ²/λ²) ≈ λ²/θ²:
    # 7.7e4 eps at θ = 3.1, λ = −1.1e-5 (κ = 95).
    ("gtsam", "Sim3", "exp", [[
        "-0x1.9295a8ac4d4efp+0", "-0x1.9344cf45133e8p+0", "0x1.15b2523ec51d3p+1",
        "0x1.535794c437f49p+6", "-0x1.51eb938a462aep+5", "0x1.1b64f9c0d1e26p+7",
        "-0x1.736313f404813p-17"]], 1e4),
    # Pose2::Expmap computes t = (v⊥ − R v⊥)/θ: cancellation, relative error ≈ eps/θ:
    # 3.7e9 eps at θ = −1.1e-10 (κ = 4.7).
    ("gtsam-se2", "SE2", "exp",
     [["0x1.19e8ca8be2d6dp+3", "-0x1.64ff82a8c6d3ep+1", "-0x1.f4452d1311f21p-34"]], 1e9),
    # Pose2::Logmap, the same cancellation: 2.1e9 eps at θ = 1.7e-10 (κ = 211).
    ("gtsam-se2", "SE2", "log", [[
        "0x1.0000000000000p+0", "-0x1.7086d23af9391p-33", "0x1.30f51eec22c92p+9",
        "0x1.7086d23af9391p-33", "0x1.0000000000000p+0", "-0x1.226ac6afe3d94p+9",
        "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"]], 1e9),
    # Pose2::ExpmapDerivative returns the θ = 0 Jacobian up to |θ| ≈ 1e-5 (off-diagonal ±θ/2
    # and the θ terms of the last column dropped): 1.7e10 eps at θ = 9.1e-6 (κ = 1e-5).
    ("gtsam-se2", "SE2", "jr",
     [["-0x1.a901a4aacf33bp-16", "0x1.abb2d18df8d0cp-20", "0x1.322c9f0766039p-17"]], 1e10),
    # Pose2::LogmapDerivative at θ = −1e-5 and |ρ| = 5e4: the diagonal comes out 1 + 1e-5:
    # 7.5e14 eps (κ = 1.2e4).
    ("gtsam-se2", "SE2", "jr_inv",
     [["0x1.c0e31cfb2915ep+15", "-0x1.73b20032044d5p+15", "-0x1.56a2998c6aeabp-17"]], 1e14),
]

DEFECTS += [
    # Rot3.Logmap(R, H) at θ ≈ π − 1e-3: H = LogmapDerivative of the Log, through the same
    # near-π Taylor branch of so3::DexpFunctor as jr_inv: 2.5e7 eps (κ = 0.52).
    ("gtsam", "SO3", "jr_inv_log", [[
        "-0x1.d3d7a8ce7b17cp-1", "0x1.584a74ccc6efbp-2", "-0x1.d30c8c6882877p-3",
        "0x1.57d12fdb49122p-2", "0x1.3c59c01df3d60p-2", "-0x1.c799c91c47637p-1",
        "-0x1.d47159c4c9d06p-3", "-0x1.c782e38451538p-1", "-0x1.94aa62a19978ap-2"]], 1e6),
    # Pose3.Logmap(X, H) at θ = 1e-3 with |t| = 1.2e5: the Q block of Pose3's
    # LogmapDerivative at small θ: 611 eps (κ ≤ 1).
    ("gtsam", "SE3", "jr_inv_log", [[
        "0x1.ffffeef21a690p-1", "-0x1.1ff3de9f5bf85p-15", "0x1.08257f23513b6p-10",
        "-0x1.566a15934bb40p+16", "0x1.20212cdfa66aap-15", "0x1.fffffff90da47p-1",
        "-0x1.5efa20b98d4bdp-16", "-0x1.5dfbee2e7645cp+16", "-0x1.082572c975a75p-10",
        "0x1.5f8ebb3dcda41p-16", "0x1.ffffeef548cb1p-1", "-0x1.9e15e651cc451p+16",
        "0x0.0p+0", "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"]], 100),
    # Pose2.Logmap(P, H) at θ = 1e-5 with |t| = 2.9e5: Pose2::LogmapDerivative's small-θ
    # branch (as jr_inv above): 4.9e14 eps (κ = 1).
    ("gtsam-se2", "SE2", "jr_inv_log", [[
        "0x1.ffffffff8d24ap-1", "-0x1.56f2ba07f3aa7p-17", "-0x1.1f58911ed1974p+18",
        "0x1.56f2ba07f3aa7p-17", "0x1.ffffffff8d24ap-1", "-0x1.80f0c467ccac4p+0",
        "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"]], 1e13),
]

# Outputs that are not finite where the reference is: Pose2::LogmapDerivative at θ = −fl(2π).
NOT_FINITE = [
    ("gtsam-se2", "SE2", "jr_inv",
     [["0x1.8157fe3e92804p+9", "-0x1.52c452a5e43a8p+10", "-0x1.921fb54442d18p+2"]]),
]


def _convention(name):
    return getattr(gtsam_lib, adapters()[name].factory)().convention


def _eps_error(name, group, op, inputs_hex, got):
    inputs = [np.array([[float.fromhex(h) for h in values]]) for values in inputs_hex]
    truth = evaluate(group, op, inputs, _convention(name))
    exact = truth.hi[0] + truth.lo[0]
    return np.linalg.norm(np.asarray(got) - exact) / np.linalg.norm(exact) / EPS, exact


def test_defects_reproduce_through_the_public_api():
    """Each defect's snippet (the library's public API alone, run as its own program) still
    shows an error of at least the stated size against the reference."""
    sources = [gtsam_lib.snippet(g, o, "float64", x) for _, g, o, x, _ in DEFECTS]
    for (name, group, op, inputs_hex, at_least), got in zip(DEFECTS, programs_output(sources)):
        err, _ = _eps_error(name, group, op, inputs_hex, got)
        assert err >= at_least, f"{name} {group}.{op}: {err:.3g} eps, expected ≥ {at_least:g}"


def test_pose2_logmap_derivative_is_infinite_at_float_two_pi():
    sources = [gtsam_lib.snippet(g, o, "float64", x) for _, g, o, x in NOT_FINITE]
    for (name, group, op, inputs_hex), got in zip(NOT_FINITE, programs_output(sources)):
        _, exact = _eps_error(name, group, op, inputs_hex, got)
        assert np.all(np.isfinite(exact))
        assert not np.all(np.isfinite(got))


def test_rot3_logmap_returns_zero_below_about_1e_minus_162():
    """Rot3.Logmap of an exact rotation by θ = 1e-170 about x returns exactly zero (the run's
    SO3.log subnormal/tiny cells, 4.5e15 eps, are this); at 1e-160 it is right."""
    import gtsam

    for theta, zero in ((1e-170, True), (1e-160, False)):
        R = np.eye(3)
        R[2, 1], R[1, 2] = theta, -theta  # cos θ rounds to 1: this is the rounded Exp
        exact = evaluate("SO3", "exp", [np.array([[theta, 0.0, 0.0]])], _convention("gtsam"))
        assert np.array_equal(exact.rounded[0], R.ravel())
        got = gtsam.Rot3.Logmap(gtsam.Rot3(R))
        assert np.array_equal(got, np.zeros(3)) == zero


def _split(text):
    return [row.split(",") for row in text.split()]


# Two poses a near-half-turn apart (X, Y), the worst SE3.rminus and SE3.interpolate input.
_SE3_NEAR_PI = (
    "-0x1.bd8575c1213fdp-1,-0x1.be464bcd29499p-5,-0x1.f5813c84ed324p-2,-0x1.afea9cac50df2p-19,"
    "-0x1.80fe79da835dep-2,-0x1.235d831d1d490p-1,0x1.766d2c01291dcp-1,-0x1.04d71e4e228f6p-18,"
    "-0x1.46301c82422cdp-2,0x1.a416082f12659p-1,0x1.e6184a054d7a7p-2,-0x1.941def8dccb32p-19,"
    "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0 "
    "-0x1.9a81e0ec92458p-2,0x1.bb475f031b398p-2,0x1.9d63b8ae50951p-1,0x1.d8d0d8ad6587fp-11,"
    "-0x1.33f6c732f7848p-2,0x1.8a63c22c2a125p-1,-0x1.1fe8242248541p-1,-0x1.6229b4fcf7bebp-11,"
    "-0x1.bb10075dca55ep-1,-0x1.df7c7862cf8dep-2,-0x1.6dcae889f1d57p-3,0x1.41e0a5d61f77ep-12,"
    "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0")


# Defects of the manifold ops found by `lieverify gate gtsam --budget quick --op rplus --op
# rminus --op interpolate` (and gtsam-se2): the worst inputs of the run, with the factor by
# which the normwise error must keep exceeding max(κ, 1) (the run's numbers in the comments).
# retract, localCoordinates and slerp are Expmap/Logmap composed with the group operations,
# so each inherits a defect of Expmap/Logmap (DEFECTS above) at the element X⁻¹Y or Exp(τ).
MANIFOLD_DEFECTS = {
    "gtsam": [
        # Similarity3 retract by τ with λ = −1.1e-5 at a half-turn: Similarity3::Expmap's
        # GetV with alpha = 0 for small λ (the Sim3.exp defect): 1.7e4 eps, κ 2.4.
        ("Sim3", "rplus", _split(
            "0x1.0000000000000p+0,0x0.0p+0,0x0.0p+0,0x1.627e2f1eb386dp-12,0x0.0p+0,"
            "-0x1.0000000000000p+0,0x1.1a62633145c07p-53,0x1.a7d8dae36bcf6p-11,0x0.0p+0,"
            "-0x1.1a62633145c07p-53,-0x1.0000000000000p+0,-0x1.6417b9f2c380dp-13,0x0.0p+0,"
            "0x0.0p+0,0x0.0p+0,0x1.fffebf1e04fb2p-1 "
            "0x1.a5736e900638ap-1,0x1.3a363c41834fap+0,-0x1.62da24088f7a0p+1,"
            "-0x1.219329e9f7fcfp-1,-0x1.9166d746ef811p-1,0x1.0e77120d0c462p-1,"
            "-0x1.735b98ebbf9c8p-17"), 1e3),
        # Similarity3 localCoordinates (Similarity3::Logmap of X⁻¹Y, scales 1 − 1e-5 apart):
        # 1.9e4 eps, κ 7.
        ("Sim3", "rminus", _split(
            "0x1.26b6b9d81547dp-1,0x1.8058844cd9bfep-5,0x1.a1fbf19a036d6p-1,0x1.6c2c2e2bca4a7p+16,"
            "0x1.8058844cda012p-5,-0x1.ff48e278d3ec1p-1,0x1.8e489b681b5c9p-6,0x1.61a607b7b2d68p+17,"
            "0x1.a1fbf19a036d2p-1,0x1.8e489b681c587p-6,-0x1.276dd75f415bbp-1,0x1.daea086921e23p+16,"
            "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.ffff86fc6592ep-1 "
            "0x1.42f644d3028e2p-2,-0x1.a62c5d173711bp-1,-0x1.e0fd2d1dda684p-2,0x1.1f60f07b4463ap+18,"
            "-0x1.961c42890d787p-2,0x1.57317d13722b0p-2,-0x1.b591d2cee6c82p-1,-0x1.e8ae35636e277p+15,"
            "0x1.b9672134933c2p-1,0x1.d2c4d5065fd87p-2,-0x1.c53dc3a41d77cp-3,0x1.e17875e2f4a90p+17,"
            "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.fffe906e6b4b0p-1"), 5e2),
        # Pose3 localCoordinates and slerp of poses a near-half-turn apart: Pose3::Logmap's
        # near-π kernel (the SE3.log defect): 4.4e3 eps (κ 1.3) and 4.3e3 eps (κ 4.3).
        ("SE3", "rminus", _split(_SE3_NEAR_PI), 5e2),
        ("SE3", "interpolate", _split(_SE3_NEAR_PI + " 0x1.bbcaf0b4c0dccp-1"), 1e2),
    ],
    "gtsam-se2": [
        # Pose2 retract at θ = 1.3e-9: Pose2::Expmap's (v⊥ − R v⊥)/θ cancellation (the SE2.exp
        # defect): 7.4e8 eps, κ 2.
        ("SE2", "rplus", _split(
            "0x1.0000000000000p+0,0x1.4bde8451ab152p-33,0x1.b7c9b4f6800cfp-4,"
            "-0x1.4bde8451ab152p-33,0x1.0000000000000p+0,-0x1.e4ca76fd04d60p+0,0x0.0p+0,"
            "0x0.0p+0,0x1.0000000000000p+0 "
            "-0x1.33e203b253d60p+19,-0x1.4bb7836fe0cb0p+19,0x1.68e6d0d96b7efp-32"), 1e7),
        # Pose2 localCoordinates of poses 4e-10 apart in angle: Pose2::Logmap's cancellation
        # (the SE2.log defect): 5.3e8 eps, κ 2.
        ("SE2", "rminus", _split(
            "0x1.0000000000000p+0,-0x1.b3980a88c03f7p-33,0x1.3f808229512c1p-19,"
            "0x1.b3980a88c03f7p-33,0x1.0000000000000p+0,-0x1.6bc686b801df9p-16,0x0.0p+0,"
            "0x0.0p+0,0x1.0000000000000p+0 "
            "0x1.0000000000000p+0,0x1.0206d262014d6p-32,0x1.7e3ae1a53a8f9p-8,"
            "-0x1.0206d262014d6p-32,0x1.0000000000000p+0,-0x1.a59d196a6f249p-8,0x0.0p+0,"
            "0x0.0p+0,0x1.0000000000000p+0"), 1e7),
    ],
}


@pytest.mark.parametrize("name", NAMES)
def test_manifold_defects_past_the_condition_number(name):
    t = getattr(gtsam_lib, adapters()[name].factory)()
    checks.check_defects_past_kappa(
        gtsam_lib.snippet, t.convention,
        lambda group, op, inputs: t.run(group, op, inputs, "float64"), programs_output,
        MANIFOLD_DEFECTS[name])


def test_ypr_is_accurate_to_the_lock_and_zeroes_the_roll_there():
    """``Rot3::ypr`` (RQ: atan2 of the entries, no asin) rebuilds the rotation within 2 eps up
    to 1e-15 from the lock; exactly at it the roll, our γ, is 0 (``euler_lock=third_zero``)."""
    checks.check_euler_accurate_to_the_lock("gtsam", "zyx", zero=2)
