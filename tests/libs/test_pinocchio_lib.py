"""The Pinocchio adapter: declared conventions, a small standard run, the reproducer programs,
and the defects found, each measured against the reference."""

from __future__ import annotations

import sys
from functools import partial

import numpy as np
import pytest

try:
    import pinocchio  # noqa: F401
except ImportError:
    pytest.skip("pin not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import (
    condition_number,
    hex_row,
    hex_rows,
    normwise_eps,
    programs_output,
    run_quietly,
)
from verdict_agreement import assert_gate_and_report_agree

from reference.conventions import Convention
from reference.precise import evaluate
from verify import runner
from verify.targets.libs import pinocchio_lib

CONVENTION = Convention(tangent_order="rho_phi", quaternion_order="xyzw",
                        euler_lock="first_zero")

_run = partial(run_quietly, "pinocchio")


def _snippet(group, op, inputs):
    return pinocchio_lib.snippet(group, op, "float64", hex_rows(inputs))


def _measured(group, op, x):
    """Pinocchio's output at the one point ``x``, its error in eps and the reference's
    condition number there; the snippet is checked to print the same output."""
    truth = evaluate(group, op, [x], CONVENTION)
    got = _run(group, op, [x])
    (again,) = programs_output([_snippet(group, op, x)])
    assert np.array_equal(again, got[0], equal_nan=True)
    return got, normwise_eps(got, truth), condition_number(group, op, x, convention=CONVENTION)


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("pinocchio")


def test_target_metadata():
    checks.check_target_metadata("pinocchio", "4.1.0", CONVENTION, pinocchio_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run("pinocchio", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(pinocchio_lib.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None, cr.result.name
        for s in cr.result.summaries:
            # The only failures: Jexp6's NaN at a full turn (1/(1 − cos θ) in its formula), and
            # Jlog3/Jlog6's lost digits at small angles and through log3 (tests below).
            if (cr.case.group, cr.case.op) == ("SE3", "jr") and s.regime == "near_2pi":
                assert set(s.failure_reasons) <= {"nan"}, s.failure_reasons
            elif cr.case.op == "jr_inv_log" and s.regime in ("small", "medium"):
                assert "nan" not in s.failure_reasons, s.failure_reasons
            else:
                assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
    assert_gate_and_report_agree(run, "pinocchio")


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(pinocchio_lib.EXPRESSIONS), CONVENTION,
        lambda group, op, point: _run(group, op, point)[0], _snippet, programs_output)


def test_jexp6_is_nan_at_a_full_turn():
    # ω = (2π, 0, 0) to double precision: J_r is finite there (an entire function of ad ξ), but
    # Jexp6's β has the factor 1/(2(1 − cos θ)), which is infinite, and the block comes out NaN.
    x = hex_row(["-0x1.7b80a82d0c045p-8", "0x1.b58c777f194a1p-9", "0x1.7bdd5091087b2p-10",
                 "0x1.921fb54442d18p+2", "0x0.0p+0", "0x0.0p+0"])
    truth = evaluate("SE3", "jr", [x], CONVENTION)
    assert np.all(np.isfinite(truth.rounded))
    got, _, kappa = _measured("SE3", "jr", x)
    assert np.any(np.isnan(got))
    assert kappa < 2


def test_jexp6_loses_ten_digits_at_small_angles():
    # θ = 1.5e-4, above the Taylor threshold: β′/θ = −2/θ⁴ + (1 + sinθ/θ)/(θ² 2(1 − cosθ))
    # cancels catastrophically (eps/θ⁴ relative); measured 3e10 eps where κ is 1.
    x = hex_row(["-0x1.491f8bb81fde8p-18", "0x1.2e9fcc8206ad4p+7", "0x1.5a6bd3b4fb232p-14",
                 "0x1.43a5140fc8e8ap-13", "0x1.67757121abb63p-35", "0x1.53faed0d77d9dp-34"])
    _, error, kappa = _measured("SE3", "jr", x)
    assert kappa < 2
    assert error > 1e9, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_jexp3_loses_digits_at_small_angles():
    # θ = 2.2e-4: (1 − cos θ)/θ² and (1 − sinθ/θ)/θ² cancel; 660 eps where κ is below 1.
    x = hex_row(["0x1.c91d97da73177p-21", "-0x1.0e8487182b330p-13", "-0x1.79504129ad76bp-13"])
    _, error, kappa = _measured("SO3", "jr", x)
    assert kappa < 1
    assert error > 300, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_log3_loses_digits_above_its_taylor_threshold():
    # θ ≈ 2.2e-3, where tr R > 3 − eps^(1/3): log3 takes θ as √(2(1 − cos θ)) = 2 sin(θ/2), a
    # first-order expansion of acos whose error θ²/24 reaches the factor θ/sin θ as θ⁴/72:
    # 1500 eps where κ is 2.
    x = hex_row(["0x1.ffffacab49c8bp-1", "-0x1.261f82acc4478p-10", "0x1.f8caa73d9fc6bp-10",
                 "0x1.2619722fc757dp-10", "0x1.ffffead83224ep-1", "0x1.92b8629141e82p-15",
                 "-0x1.f8ce2fc4b7b61p-10", "-0x1.8098c9bd9fe04p-15", "0x1.ffffc1c02ce9fp-1"])
    _, error, kappa = _measured("SO3", "log", x)
    assert kappa <= 2
    assert error > 700, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_exp6_translation_loses_digits_at_small_angles():
    # θ = 3.4e-4 with ‖ρ‖ = 2.8e5: (1 − cos θ)/θ² and (1 − sinθ/θ)/θ² cancel and multiply ρ;
    # 715 eps where κ is 1.
    x = hex_row(["0x1.b80e5b99df833p+17", "-0x1.0db23080ca7f7p+17", "-0x1.8bd39e75b0164p+16",
                 "0x1.774a79dce0c24p-13", "0x1.f36819a9a095dp-13", "0x1.6a5338126a9cfp-13"])
    _, error, kappa = _measured("SE3", "exp", x)
    assert kappa < 2
    assert error > 300, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_log6_loses_digits_at_a_generic_point():
    # θ ≈ 3.13, 0.012 below π: log3's θ = acos((tr R − 1)/2) near −1 carries the trace's
    # rounding amplified by 1/sin θ, and the factor θ/sin θ amplifies it again: 3200 eps where
    # κ is 0.56.
    x = hex_row(["0x1.94be94fa97f71p-1", "0x1.ef9dfe2f54f81p-2", "0x1.804669ebd04f9p-2",
                 "-0x1.47141c4ac4ef2p-2", "0x1.ead7f07bfc928p-2", "-0x1.bd9ec8df60b88p-1",
                 "0x1.cdfa7df09bb18p-4", "-0x1.ad78600618ac4p-7", "0x1.865aa6fac3c39p-2",
                 "0x1.73974d1b560e2p-4", "-0x1.d70df91035650p-1", "0x1.6fae6337ee79bp-3",
                 "0x0.0p+0", "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"])
    _, error, kappa = _measured("SE3", "log", x)
    assert kappa < 1
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_jlog3_loses_digits_above_its_taylor_threshold():
    # θ = 1.5e-4: Jlog3's sin θ/(1 − cos θ) carries the rounding of 1 − cos θ ≈ θ²/2, eps/θ²
    # relative, into its diagonal θ sin θ/(2(1 − cos θ)) ≈ 1 and into 1/θ² − sin θ/(2θ(1 − cos
    # θ)) ≈ 1/12, which cancels: millions of eps where κ is below 1e-3.
    x = hex_row(["0x1.ffffffa009c16p-1", "0x1.c77f1e5167495p-38", "0x1.3978f297fd61ep-13",
                 "-0x1.c7ff474a53513p-38", "0x1.0000000000000p+0", "0x1.a2a5d69616569p-35",
                 "-0x1.3978f297fd61ep-13", "-0x1.a2a804a62d29bp-35", "0x1.ffffffa009c16p-1"])
    _, error, kappa = _measured("SO3", "jr_inv_log", x)
    assert kappa < 1e-3
    assert error > 1e6, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_jlog6_loses_digits_above_the_taylor_threshold():
    # θ = 1.6e-4 with ‖t‖ ≈ 50: Jlog3's lost digits (above) are multiplied by the translation
    # in the block J·Jlog3: 1e11 eps where κ is 1.
    x = hex_row(["0x1.ffffff97cd6aep-1", "0x0.0p+0", "-0x1.46a5a87669be4p-13",
                 "-0x1.2741860c09434p+3", "0x0.0p+0", "0x1.0000000000000p+0", "0x0.0p+0",
                 "-0x1.7b0d04c4786b3p+5", "0x1.46a5a87669be4p-13", "0x0.0p+0",
                 "0x1.ffffff97cd6aep-1", "-0x1.705a53022d6b1p+4", "0x0.0p+0", "0x0.0p+0",
                 "0x0.0p+0", "0x1.0000000000000p+0"])
    _, error, kappa = _measured("SE3", "jr_inv_log", x)
    assert kappa < 2
    assert error > 1e10, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_jlog6_inherits_log3_below_pi():
    # the point of test_log6_loses_digits_at_a_generic_point (θ ≈ 3.13): Jlog6 is J_r⁻¹ at
    # log6's value, whose lost digits it keeps: thousands of eps where κ is below 1.
    x = hex_row(["0x1.94be94fa97f71p-1", "0x1.ef9dfe2f54f81p-2", "0x1.804669ebd04f9p-2",
                 "-0x1.47141c4ac4ef2p-2", "0x1.ead7f07bfc928p-2", "-0x1.bd9ec8df60b88p-1",
                 "0x1.cdfa7df09bb18p-4", "-0x1.ad78600618ac4p-7", "0x1.865aa6fac3c39p-2",
                 "0x1.73974d1b560e2p-4", "-0x1.d70df91035650p-1", "0x1.6fae6337ee79bp-3",
                 "0x0.0p+0", "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0"])
    _, error, kappa = _measured("SE3", "jr_inv_log", x)
    assert kappa < 1
    assert error > 1000, f"error {error:.3g} eps, κ {kappa:.3g}"


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        pinocchio_lib.snippet, ("SO3", "compose"), [["0x0p+0"] * 9] * 2, ("S3", "exp"))


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "pinocchio", None)
    with pytest.raises(LibraryNotInstalled, match=r"pin==4\.1\.0.*make setup"):
        pinocchio_lib.target()


def test_se3_interpolate_inherits_log6():
    """`lieverify gate pinocchio --budget quick --op interpolate`'s worst input: SE3::Interpolate
    is A · exp6(α · log6(A⁻¹B)), and log6 loses digits at a generic point (above): 219 eps at
    κ 1.3, a rotation of 0.25 rad between the poses."""
    checks.check_defects_past_kappa(
        pinocchio_lib.snippet, CONVENTION, _run, programs_output,
        [("SE3", "interpolate", [row.split(",") for row in (
            "0x1.fc1a3e4a3414ep-1,-0x1.f86f11c7b4e01p-4,0x1.3458b4b4cb7e8p-30,"
            "0x1.14f65f454c8a4p-14,0x1.f86f11c7b4e00p-4,0x1.fc1a3e4a3414ep-1,"
            "0x1.6486ae811a201p-30,-0x1.bb1b4e1a48083p-12,-0x1.5de80ebb6ba10p-30,"
            "-0x1.3bd6a0a0a3b9dp-30,0x1.0000000000000p+0,-0x1.f5416845c2e22p-11,0x0.0p+0,"
            "0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0",
            "-0x1.fbe445fc8eb7bp-1,-0x1.f86f11c7b4dffp-4,-0x1.d4545d28d28a9p-6,"
            "-0x1.27076b4097f61p-13,-0x1.f8397d39bf478p-4,0x1.fc1a3e4a3414ep-1,"
            "-0x1.d0f2beb87db55p-9,-0x1.284fe4a4fc791p-11,0x1.d7ec04f360900p-6,"
            "-0x1.3bd6a0a95b462p-30,-0x1.ffc99db75bdcep-1,-0x1.bb35f0e9fc23dp-11,0x0.0p+0,"
            "0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0",
            "0x1.a104af8a9fae6p-3")], 50)])


def test_matrix_to_rpy_is_accurate_to_the_lock_and_zeroes_the_yaw_there():
    """``matrixToRpy`` (Eigen's eulerAngles(2, 1, 0), atan2 of the entries) rebuilds the
    rotation within 2 eps up to 1e-15 from the lock; exactly at it the yaw, our α, is 0
    (``euler_lock=first_zero``: Eigen's first angle), the roll carrying α − γ."""
    checks.check_euler_accurate_to_the_lock("pinocchio", "zyx", zero=0)
