"""The jaxlie adapter: declared conventions, float32 really float32, a small standard run, the
reproducer programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

if importlib.util.find_spec("jaxlie") is None:
    pytest.skip("jaxlie not installed: make setup", allow_module_level=True)
os.environ.setdefault("JAX_PLATFORMS", "cpu")

import lib_checks as checks
from lib_checks import EPS, condition_number, normwise_eps, programs_output
from verdict_agreement import assert_gate_and_report_agree

from reference.precise import evaluate
from verify import runner
from verify.targets.libs import jaxlie_lib
from verify.targets.resolve import resolve_target

CONVENTION = jaxlie_lib.CONVENTION


@pytest.fixture(scope="module")
def target():
    return resolve_target("jaxlie")


def _snippet_output(group, op, dtype, inputs):
    source = jaxlie_lib.snippet(group, op, dtype, [[float(v).hex() for v in row]
                                                   for row in inputs])
    done = subprocess.run([sys.executable, "-c", source], capture_output=True, text=True,
                          timeout=120, check=True)
    return np.array([float.fromhex(h) for h in json.loads(done.stdout)])


def test_standard_run_gives_outputs_for_every_offered_case():
    # First, and with python= so that jax is not imported into this process (resolving the
    # target would) before the runner forks its reference pool: JAX is multithreaded.
    run = runner.run("jaxlie", budget="standard", n=16, progress=False, python=sys.executable)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == {
        (g, o) for g in jaxlie_lib.GROUPS for o in jaxlie_lib.GROUP_OPS} | {
        ("SO3", "to_quaternion"), ("SO3", "from_quaternion"), ("SO3", "from_euler_zyx"),
        ("SO3", "to_euler_zyx")}
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        if cr.case.op == "to_euler_zyx":
            # the unclamped arcsin's NaN near and at the lock (the test at the end), only there
            for s in cr.result.summaries:
                if s.regime not in ("near_lock", "at_lock"):
                    assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
                assert set(s.failure_reasons) <= {"nan"}, s.failure_reasons
            continue
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        failures = sum(s.failures for s in cr.result.summaries)
        assert failures == 0, f"{cr.result.name}: {failures} failures"
        assert sum(s.non_principal for s in cr.result.summaries) == 0, cr.result.name
    assert_gate_and_report_agree(run, "jaxlie")


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("jaxlie")


def test_target_metadata(target):
    assert target.version == "1.5.0"
    assert target.dtypes == ("float64", "float32")
    assert target.convention == CONVENTION
    assert {g for g, _ in target.ops} == set(jaxlie_lib.GROUPS)
    assert set(target.derivatives) == {(g, o) for g in jaxlie_lib.GROUPS for o in ("exp", "log")}


def test_float32_is_computed_in_float32(target):
    import jax
    import jaxlie

    x = np.array([[0.5, -1.25, 2.0, 0.3, 0.2, -0.1]], dtype=np.float32)
    assert target.run("SE3", "exp", [x], "float32").dtype == np.float32
    assert target.derivatives[("SE3", "exp")](x).dtype == np.float32
    # Why the adapter switches 64-bit mode per call: with it on, jaxlie's default-dtype
    # constants (jnp.eye, jnp.zeros) promote a float32 computation to float64.
    with jax.enable_x64(True):
        promoted = jaxlie.SE3.exp(jax.numpy.asarray(x[0])).as_matrix()
    assert promoted.dtype == np.float64
    assert target.run("SE3", "exp", [x.astype(np.float64)], "float64").dtype == np.float64


def test_snippets_compute_what_the_adapter_computes(target):
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    keys = [(g, o, "float64") for g, o in sorted(target.ops)]
    keys += [("SE3", "exp", "float32"), ("SO3", "log", "float32")]
    sources, expected = [], []
    for group, op, dtype in keys:
        s = sample(Case(group, op, dtype, CONVENTION), 32, 3)
        point = [a[5:6] for a in s.inputs]
        expected.append(np.asarray(target.run(group, op, point, dtype))[0])
        sources.append(jaxlie_lib.snippet(
            group, op, dtype, [[float(v).hex() for v in a[0]] for a in point]))
    printed = programs_output(sources, timeout=300)
    assert len(printed) == len(sources)
    for key, got, want in zip(keys, printed, expected):
        assert np.array_equal(got, want.astype(np.float64)), f"{key}: {got} != {want}"


def test_snippet_rejects_what_the_adapter_does_not_offer():
    with pytest.raises(ValueError, match="offers no SO3.jl"):
        jaxlie_lib.snippet("SO3", "jl", "float64", [["0x0p+0"] * 3])
    with pytest.raises(ValueError, match="offers no Sim3.exp"):
        jaxlie_lib.snippet("Sim3", "exp", "float64", [["0x0p+0"] * 7])


# --- defects ---------------------------------------------------------------------------------


def test_se3_exp_takes_the_rotation_matrix_for_V_below_its_switch(target):
    # SE3.exp computes t = V(φ) ρ with V = _SO3_jac_left(φ, R), which returns R itself where
    # θ² < 1e-10: V = I + φ^/2 + … but R = I + φ^ + …, so t is off by ~θ/2 ‖φ̂ × ρ‖. At
    # θ = 1e-6 that is 5e-7 relative, ~1e9 eps, with κ of order one.
    x = np.array([[1.0, 2.0, 3.0, 0.0, 0.0, 1e-6]])
    truth = evaluate("SE3", "exp", [x], CONVENTION)
    got = np.asarray(target.run("SE3", "exp", [x], "float64"))
    kappa = condition_number("SE3", "exp", x, truth, CONVENTION)
    error = normwise_eps(got, truth)
    assert kappa < 4 and error > 1e8, f"error {error:.3g} eps, κ {kappa:.3g}"
    # the translation is what R ρ would give: R from the reference SO(3) Exp
    r = evaluate("SO3", "exp", [x[:, 3:]], CONVENTION).rounded.reshape(3, 3)
    np.testing.assert_allclose(got[0, 4:], r @ x[0, :3], rtol=0, atol=8 * EPS)
    assert np.array_equal(_snippet_output("SE3", "exp", "float64", [x[0]]), got[0])
    # control: above the switch (θ = 0.5) it is accurate, so the adapter is not the cause
    y = np.array([[1.0, 2.0, 3.0, 0.0, 0.0, 0.5]])
    assert normwise_eps(np.asarray(target.run("SE3", "exp", [y], "float64")),
                        evaluate("SE3", "exp", [y], CONVENTION)) < 4


def test_se2_exp_and_log_cancel_in_one_minus_cos(target):
    # SE2's V uses (1 − cos θ)/θ above |θ| = 1e-10 and V⁻¹ divides by cos θ − 1 above
    # |cos θ − 1| = 1e-10: both lose all but a few digits of 1 − cos θ for small θ (here
    # θ = 1e-7 and 1e-4, past those switches).
    x = np.array([[0.0, 1.0, 1e-7]])
    truth = evaluate("SE2", "exp", [x], CONVENTION)
    got = np.asarray(target.run("SE2", "exp", [x], "float64"))
    assert condition_number("SE2", "exp", x, truth, CONVENTION) < 4
    assert normwise_eps(got, truth) > 1e4
    assert np.array_equal(_snippet_output("SE2", "exp", "float64", [x[0]]), got[0])
    t = np.array([[3.0, -2.0, 1e-4]])
    element = evaluate("SE2", "exp", [t], CONVENTION).rounded
    truth = evaluate("SE2", "log", [element], CONVENTION)
    got = np.asarray(target.run("SE2", "log", [element], "float64"))
    assert condition_number("SE2", "log", element, truth, CONVENTION) < 4
    assert normwise_eps(got, truth) > 1e5


def test_so3_log_returns_exactly_pi_inside_its_near_pi_branch(target):
    # SO3.log switches to ±π/‖v‖ · v when |w| < 1e-10, i.e. π − θ < 2e-10: the angle comes
    # out as π whatever it is. At θ = π − 4e-11 that is 4e-11 off, ~5e4 eps relative.
    axis = np.array([0.48, -0.6, 0.64])
    theta = math.pi - 4e-11
    element = evaluate("SO3", "exp", [np.array([theta * axis])], CONVENTION).rounded
    truth = evaluate("SO3", "log", [element], CONVENTION)
    got = np.asarray(target.run("SO3", "log", [element], "float64"))
    assert abs(np.linalg.norm(truth.hi[0]) - theta) < 1e-15
    assert abs(np.linalg.norm(got[0]) - math.pi) < 4 * EPS
    assert condition_number("SO3", "log", element, truth, CONVENTION) < 4
    assert normwise_eps(got, truth) > 1e4
    assert np.array_equal(_snippet_output("SO3", "log", "float64", [element[0]]), got[0])


def test_subnormal_angles_are_flushed_to_zero_by_xla(target):
    import jax

    # Not jaxlie's doing: XLA's CPU code flushes subnormal results to zero (a product, an
    # atan2), so the Log of a rotation by a subnormal angle is 0, a relative error of 1.
    x = np.array([[1e-310, 0.0, 0.0]])
    element = evaluate("SO3", "exp", [x], CONVENTION).rounded
    truth = evaluate("SO3", "log", [element], CONVENTION)
    got = np.asarray(target.run("SO3", "log", [element], "float64"))
    assert truth.rounded[0, 0] == 1e-310 and np.all(got == 0)
    with jax.enable_x64(True):
        product = jax.jit(lambda a, b: a * b)(np.array([1e-310]), np.array([2.0]))
    assert np.all(np.asarray(product) == 0) and 1e-310 * 2.0 != 0


def _split(text):
    return [row.split(",") for row in text.split()]


# Defects of rplus and rminus found by `lieverify gate jaxlie --budget quick --op rplus --op
# rminus`: the worst float64 inputs of the run, with the factor by which the normwise error must
# keep exceeding max(κ, 1) (the run's numbers in the comments). manifold.rplus is X @ exp(δ)
# and rminus (X⁻¹ @ Y).log(), so each inherits an exp/log defect tested above.
MANIFOLD_DEFECTS = [
    # SE3 rplus by |ω| = 2e-6: SE3.exp's V = R below its switch: 5.0e9 eps, κ 1.
    ("SE3", "rplus", _split(
        "0x1.fffffffffff81p-1,-0x1.89563e811ff52p-24,-0x1.1f02d6b5e302cp-23,"
        "0x1.721ea58700d1bp-25,-0x1.644c872bde272p-17,-0x1.cbd4d33b12319p-20,"
        "-0x1.892870b6d7dfap-20 "
        "0x1.1f4cafac6fb2cp+4,0x1.4040534c73c46p+5,0x1.b38e1459e0547p+4,0x1.242a62ea925eap-20,"
        "0x1.a8ae111f5fd24p-21,-0x1.e052d227d412bp-20"), 1e8),
    # SE2 rplus by θ = 4.4e-9: SE2.exp's 1 − cos θ: 1.0e7 eps, κ 2.
    ("SE2", "rplus", _split(
        "0x1.0000000000000p+0,-0x1.a51f21224a0fap-30,-0x1.4d1fbff9c482bp-10,"
        "0x1.a51f21224a0fap-30,0x1.0000000000000p+0,-0x1.023069174a3dbp-12,0x0.0p+0,"
        "0x0.0p+0,0x1.0000000000000p+0 "
        "0x1.159df52ae1cdbp+13,-0x1.a71ce4f2b04b7p+7,0x1.30f0070e368c3p-28"), 1e6),
    # SE2 rminus of poses 2.4e-5 apart in angle: SE2.log's cos θ − 1: 6.2e8 eps, κ 2.
    ("SE2", "rminus", _split(
        "0x1.fffffffff6eb3p-1,-0x1.81babd3468977p-19,0x1.28809aec55458p-16,"
        "0x1.81babd3468977p-19,0x1.fffffffff6eb3p-1,-0x1.2dbc5fe1006bap-15,0x0.0p+0,"
        "0x0.0p+0,0x1.0000000000000p+0 "
        "0x1.fffffffd6e21dp-1,0x1.9a6208b14d90cp-16,-0x1.009046eee038dp+9,"
        "-0x1.9a6208b14d90cp-16,0x1.fffffffd6e21dp-1,0x1.73991801f79a0p+9,0x0.0p+0,"
        "0x0.0p+0,0x1.0000000000000p+0"), 1e7),
    # SO3 rminus of rotations a near-half-turn apart: SO3.log's near-π branch (as above):
    # 2.7e5 eps, κ 1.3.
    ("SO3", "rminus", _split(
        "0x1.3887f49d66268p-2,-0x1.cf4bfdf5009ffp-1,0x1.2fd972fa34942p-2,-0x1.c9efecdd2c114p-1,"
        "-0x1.8476a20ea4153p-2,-0x1.e52a339e4f47cp-3,0x1.4ec66e36aab17p-2,-0x1.8b74ad75ccc67p-3,"
        "-0x1.d9a84ae38b263p-1 "
        "-0x1.286ed09168775p-1,0x1.90f44299f1aefp-6,-0x1.a145369f537b9p-1,0x1.1a1c322cd274cp-1,"
        "-0x1.7336d612292c1p-1,-0x1.a71f05aee575cp-2,-0x1.33b5c038fee0bp-1,-0x1.6066db6b1492ap-1,"
        "0x1.a0094daf0cb48p-2"), 1e4),
]


def test_manifold_defects_past_the_condition_number(target):
    checks.check_defects_past_kappa(
        jaxlie_lib.snippet, CONVENTION,
        lambda group, op, inputs: np.asarray(target.run(group, op, inputs, "float64")),
        lambda sources: programs_output(sources, timeout=300), MANIFOLD_DEFECTS)


def test_as_rpy_radians_loses_as_one_over_the_distance_to_the_lock():
    """``as_rpy_radians`` (of ``SO3.from_matrix(R)``) takes roll and yaw as arctan2 of
    products that both vanish at the lock and the pitch as an unclamped arcsin: 1/δ eps at δ
    from the lock, NaN where the arcsin argument rounds past 1, the rotation lost at it. XLA
    compiles for the host CPU: under AVX2 the argument rounds past 1 at δ = 1e-8, under
    AVX-512 it did not at these points (``nan_near=None``: NaN allowed, not required)."""
    checks.check_euler_without_a_lock_branch(
        "jaxlie", "zyx", jaxlie_lib.snippet,
        lambda sources: programs_output(sources, timeout=300), nan_near=None)
