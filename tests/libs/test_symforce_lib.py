"""The SymForce runtime adapters (targets ``symforce`` and ``symforce-eps``): declared
conventions, a small run of every offered case, the reproducer snippets, why SE(n) exp/log are
not offered, and the defects the standard run found."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

try:
    import sym
except ImportError:
    pytest.skip("symforce-sym not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import programs_output
from verdict_agreement import assert_gate_and_report_agree

from reference import ops as catalogue
from reference.conventions import Convention
from reference.precise import evaluate
from verify import runner
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case
from verify.targets.libs import adapters, symforce_lib

NAMES = ("symforce", "symforce-eps")
PIN = Path(__file__).resolve().parents[2] / "envs" / "main" / "symforce.txt"
EPS = np.finfo(np.float64).eps
CONVENTION = Convention(tangent_order="phi_rho", quaternion_order="xyzw",
                        rotation_form="quaternion", euler_lock="any")


def _target(name):
    return getattr(symforce_lib, adapters()[name].factory)()


def test_adapters_are_listed_with_the_pinned_version():
    pinned = next(line.split("==")[1].strip() for line in PIN.read_text().splitlines()
                  if line.startswith("symforce-sym=="))
    for name in NAMES:
        made = _target(name)
        assert adapters()[name].module == symforce_lib.__name__
        assert made.name == name and made.version == pinned
        assert made.convention == CONVENTION


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_fit_the_reference(name):
    checks.check_declared_conventions_fit(name)


@pytest.mark.parametrize("name", NAMES)
def test_a_small_standard_run_gives_outputs_for_every_offered_case(name):
    run = runner.run(name, budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert len(offered) == len(_target(name).ops)
    for cr in offered:
        assert cr.result.error is None, f"{cr.case.key()}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.case.key()
        crashed = [s.regime for s in cr.result.summaries if s.failures]
        assert not crashed, f"{cr.case.key()}: failures in {crashed}"
    assert_gate_and_report_agree(run, name)


@pytest.mark.parametrize("name", NAMES)
def test_snippets_reproduce_the_adapter_bit_for_bit(name):
    t = _target(name)
    sources, expected = [], []
    for group, op in t.ops:
        s = sample(Case(group, op, "float64", t.convention), 24, 3)
        medium = np.flatnonzero(s.regimes == "medium")
        i = int(medium[0]) if medium.size else 0
        point = [a[i:i + 1] for a in s.inputs]
        expected.append(t.run(group, op, point, "float64")[0])
        sources.append(symforce_lib.snippet(group, op, "float64",
                                            [[float(v).hex() for v in a[0]] for a in point],
                                            name=name))
    for want, got in zip(expected, programs_output(sources)):
        assert np.array_equal(np.asarray(got), want)


def test_pose3_from_tangent_is_not_the_se3_exponential():
    """Why SE3.exp is not offered: Pose3.from_tangent keeps the tangent's translation part as
    the translation (SO(3) × R³), while Exp(τ) translates by V(φ)ρ."""
    tau = np.array([[0.4, -0.3, 0.5, 1.0, 2.0, -0.5]])
    exact = evaluate("SE3", "exp", [tau], CONVENTION).rounded[0]
    got = np.asarray(sym.Pose3.from_tangent(tau[0], epsilon=sym.epsilon).to_storage())
    assert np.allclose(got[:4], exact[:4], rtol=0, atol=1e-15)  # the rotation agrees
    assert np.linalg.norm(got[4:] - exact[4:]) > 0.1 * np.linalg.norm(exact[4:])


# Defects found by `lieverify check symforce --budget standard` (and symforce-eps): the worst
# inputs of the runs, as hex, with the error (normwise, in eps, against the reference) each must
# keep showing; the runs' measured errors are in the comments, the bounds sit well below them.
SO2_MEDIUM = [["0x1.fff83d6cc3787p-1", "-0x1.6490150ca3988p-7", "0x1.6490150ca3988p-7",
               "0x1.fff83d6cc3787p-1"]]
DEFECTS = [
    # Rot2.to_tangent() = atan2(s, c + copysign(1e-8, c)): every angle off by about 1e-8 of
    # itself: 4.5e7 eps at θ = 0.0109 (κ = 0.5), and the same across tiny … medium.
    ("symforce", "SO2", "log", SO2_MEDIUM, 1e7),
    # Rot3.to_tangent() clamps |w| to 1 − 1e-8, i.e. every θ below about 2.8e-4 gets the
    # factor of θ = 2.8e-4: 1.6e7 eps at θ = 7.4e-12 (κ = 0.5).
    ("symforce", "SO3", "log", [[
        "0x1.0000000000000p+0", "0x0.0p+0", "0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0",
        "-0x1.04a391c95d625p-37", "0x0.0p+0", "0x1.04a391c95d625p-37",
        "0x1.0000000000000p+0"]], 1e7),
    # With epsilon = sym.epsilon the clamp is harmless, but the factor
    # 2·acos(w)/sqrt(1 − w²) takes the angle from w alone: 7.2e6 eps at θ = 1.9e-4 (κ = 1).
    ("symforce-eps", "S3", "log", [["-0x1.8dc6e35b97f08p-15", "0x1.49c0d2bd5e270p-14",
                                    "0x1.13923afb97036p-14", "0x1.ffffffc9416b5p-1"]], 1e6),
    # … and so for rotation matrices (through from_rotation_matrix): 7.6e6 eps at θ = 2.2e-4.
    ("symforce-eps", "SO3", "log", [[
        "0x1.ffffff76227f7p-1", "-0x1.200f6ce8302f6p-13", "-0x1.e27959be18f1cp-14",
        "0x1.20189631cf89bp-13", "0x1.ffffff506c6b0p-1", "0x1.371ccdc61c4a7p-13",
        "0x1.e26377e63cd14p-14", "-0x1.3725494dc41a5p-13", "0x1.ffffff68a56d2p-1"]], 1e6),
    # … still 4.6e3 eps at θ = 0.0136 (medium, κ = 1), with either epsilon.
    ("symforce", "S3", "log", [["-0x1.be88aa268fba2p-9", "-0x1.e32e3f5ec8492p-9",
                                "0x1.ef5555d0c5d7ep-14", "0x1.fffe590d69497p-1"]], 1e3),
]


def _eps_error(group, op, inputs_hex, got):
    inputs = [np.array([[float.fromhex(h) for h in values]]) for values in inputs_hex]
    truth = evaluate(group, op, inputs, CONVENTION)
    exact = truth.hi[0] + truth.lo[0]
    return np.linalg.norm(np.asarray(got) - exact) / np.linalg.norm(exact) / EPS


def test_defects_reproduce_through_the_public_api():
    """Each defect's snippet (the library's public API alone, run as its own program) still
    shows an error of at least the stated size against the reference."""
    sources = [symforce_lib.snippet(g, o, "float64", x, name=n) for n, g, o, x, _ in DEFECTS]
    for (name, group, op, inputs_hex, at_least), got in zip(DEFECTS, programs_output(sources)):
        err = _eps_error(group, op, inputs_hex, got)
        assert err >= at_least, f"{name} {group}.{op}: {err:.3g} eps, expected ≥ {at_least:g}"


def test_the_default_epsilon_is_what_biases_rot2_to_tangent():
    """The same SO(2) point with epsilon = sym.epsilon: the error drops from ≥ 1e7 eps to the
    size of sym.epsilon itself (10 eps), so the default argument is the cause."""
    (got,) = programs_output([symforce_lib.snippet("SO2", "log", "float64", SO2_MEDIUM,
                                                 name="symforce-eps")])
    assert _eps_error("SO2", "log", SO2_MEDIUM, got) <= 16


@pytest.mark.parametrize("name", NAMES)
def test_to_yaw_pitch_roll_loses_as_one_over_the_distance_to_the_lock(name):
    """``Rot3.to_yaw_pitch_roll`` takes yaw and roll as atan2 of quaternion products that both
    vanish at the lock (no branch there; the pitch's asin argument is clamped, so no NaN):
    1/δ eps at δ from it, the whole α − γ lost exactly at it (it returns (0, π/2, 0))."""
    checks.check_euler_without_a_lock_branch(
        name, "zyx", lambda *a: symforce_lib.snippet(*a, name=name), programs_output,
        nan_near=False)
