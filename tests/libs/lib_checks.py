"""What the library adapters' tests share: errors and condition numbers against the reference,
the adapter's reproducer programs run in a fresh interpreter, and the checks several adapters
get (declared conventions, target metadata, a small standard run, snippets that compute what
the adapter computes), each parametrised by the target's name, adapter module or functions.

numpy-quaternion and quaternionic implement the same algorithms (from_rotation_matrix through
scipy.linalg.eigh, np.exp/np.log of quaternions with the same thresholds): the checks of their
shared defects are here once, each test file keeping the thin test that names its library.
Every expected value comes from the reference (``reference.precise.evaluate``), never from a
library.
"""

from __future__ import annotations

import json
import math
import subprocess
from functools import partial

import numpy as np
import pytest
from snippet_programs import programs_output  # noqa: F401  (the tests import it from here)
from verdict_agreement import assert_gate_and_report_agree

from reference.conventions import NOTE
from reference.precise import condition_numbers, evaluate
from reference.precise.types import Status
from verify import metrics, runner
from verify.targets.libs.conformance import check_conventions
from verify.targets.resolve import resolve_target

EPS = 2.0**-52

# --- errors against the reference ------------------------------------------------------------


def normwise_eps(got, truth):
    """The normwise relative error of ``got`` against ``truth`` (hi + lo), in eps."""
    exact = truth.hi + truth.lo
    return float(np.linalg.norm(got - exact) / np.linalg.norm(exact) / EPS)


def condition_number(group, op, x, truth=None, convention=NOTE):
    """The reference's condition number of ``group.op`` at the one point ``x`` (the derivative
    at high precision, ``reference.precise.condition_numbers``; ``truth`` is not needed)."""
    return float(condition_numbers(group, op, [x], convention)[0])


def error_eps(lib, group: str, op: str, inputs: list[np.ndarray], got: np.ndarray) -> float:
    """The harness's normwise error of ``got`` at one point, in eps, against the reference."""
    conv = lib._convention()
    truth = evaluate(group, op, [x[None, :] for x in inputs], conv)
    assert truth.status[0] == Status.CERTIFIED
    e = metrics.measure(group, op, got[None, :], truth.hi, truth.lo, dtype="float64",
                        convention=conv, branch_cut=truth.branch_cut,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0])


def element(lib, group: str, tangent: list[float]) -> np.ndarray:
    """The correctly rounded reference Exp of ``tangent`` (how the harness builds elements)."""
    return evaluate(group, "exp", [np.array([tangent])], lib._convention()).rounded[0]


def hex_row(values):
    """One input row (a batch of one) from its entries as hex."""
    return np.array([[float.fromhex(h) for h in values]])


def hex_rows(inputs):
    """Each row of ``inputs`` as hex, the snippets' input form."""
    return [[float(v).hex() for v in row] for row in inputs]


# --- the reproducer programs -----------------------------------------------------------------

def snippet_output(lib, python: str, group: str, op: str,
                   inputs: list[np.ndarray]) -> np.ndarray:
    """What ``lib``'s float64 snippet for ``group.op`` at ``inputs`` prints, run alone."""
    source = lib.snippet(group, op, "float64", hex_rows(inputs))
    done = subprocess.run([python, "-c", source], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return np.array([float.fromhex(h) for h in json.loads(done.stdout.strip().splitlines()[-1])])


def run_quietly(name, group, op, inputs):
    """Target ``name``'s float64 output, floating-point warnings silenced."""
    with np.errstate(all="ignore"):
        return np.asarray(resolve_target(name).run(group, op, inputs, "float64"))


# --- checks several adapters share -----------------------------------------------------------


def check_declared_conventions_fit(name, **options):
    """``check_conventions(name, **options)`` finds no mismatch."""
    mismatches = check_conventions(name, **options)
    assert not mismatches, "\n".join(map(str, mismatches))


def check_target_metadata(name, version, convention, expressions):
    """Target ``name`` is float64 only, of this version and convention, offering
    ``expressions``."""
    t = resolve_target(name)
    assert t.version == version
    assert t.dtypes == ("float64",)
    assert t.convention == convention
    assert set(t.ops) == set(expressions)


def check_standard_run(name, expressions, nan_near_lock=()):
    """A small standard run of ``name`` gives finite outputs for every offered case and no
    failures; the to_euler ops in ``nan_near_lock`` (an unclamped arcsin) may return NaN in
    the near_lock and at_lock regimes, and fail there for that reason only."""
    run = runner.run(name, budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(expressions)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        if cr.case.op in nan_near_lock:
            for s in cr.result.summaries:
                if s.regime not in ("near_lock", "at_lock"):
                    assert s.failures == 0, f"{cr.result.name} {s.regime}: {s.failure_reasons}"
                assert set(s.failure_reasons) <= {"nan"}, s.failure_reasons
            continue
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        failures = sum(s.failures for s in cr.result.summaries)
        assert failures == 0, f"{cr.result.name}: {failures} failures"
    assert_gate_and_report_agree(run, name)


def check_standard_run_shapes(name, expressions):
    """A small standard run of ``name`` measures every offered case without errors, with
    outputs of the catalogue's size."""
    from reference import ops as catalogue

    run = runner.run(name, budget="standard", n=16, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(expressions)
    for cr in measured:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name
    assert_gate_and_report_agree(run, name)


def check_snippets_compute(keys, convention, adapter_row, snippet_source, run_programs,
                           equal_nan=False):
    """At one sampled point of each (group, op) of ``keys``, the program
    ``snippet_source(group, op, rows)`` run by ``run_programs`` prints exactly
    ``adapter_row(group, op, point)``, the adapter's output."""
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    points, sources = [], []
    for group, op in keys:
        s = sample(Case(group, op, "float64", convention), 32, 3)
        point = [a[5:6] for a in s.inputs]
        points.append(point)
        sources.append(snippet_source(group, op, [a[0] for a in point]))
    printed = run_programs(sources)
    assert len(printed) == len(keys)
    for (group, op), point, got in zip(keys, points, printed):
        want = adapter_row(group, op, point)
        assert np.array_equal(got, want, equal_nan=equal_nan), f"{group}.{op}: {got} != {want}"


def check_snippet_rejects(snippet, missing, missing_inputs, float32_op):
    """``snippet`` raises for the op ``missing`` (group, op), which it does not offer, and for
    float32 inputs of ``float32_op``."""
    group, op = missing
    with pytest.raises(ValueError, match=f"does not offer {group}.{op}"):
        snippet(group, op, "float64", missing_inputs)
    with pytest.raises(ValueError, match="float64 only"):
        snippet(*float32_op, "float32", [["0x0p+0"] * 3])


# --- numpy-quaternion and quaternionic: the same algorithms, the same defects ---------------

# Outputs that are correct only up to the double cover: from_rotation_matrix returns ±q as
# scipy.linalg.eigh does, and Log of −q is the other branch φ(1 − 2π/θ).
DOUBLE_COVER = {("SO3", "to_quaternion"), ("SO3", "log")}
# A rotation by θ = 8.2e-15 whose quaternion from_rotation_matrix returns with w = −1.
TINY_PHI = ["-0x1.2d44bfedaba55p-48", "-0x1.f18891071c6e9p-48", "-0x1.7537788ba0de6p-50"]


def check_conventions_but_double_cover(name):
    """Every op but the double-cover ones fits the declared conventions entry by entry."""
    mismatches = check_conventions(name)
    others = [m for m in mismatches if (m.group, m.op) not in DOUBLE_COVER]
    assert not others, "\n".join(map(str, others))


def check_double_cover_ops(run):
    """The two ops the convention check cannot match entry by entry (``DOUBLE_COVER``): at
    generic points the quaternion is ±(the reference's) and the Log is the principal φ or
    φ(1 − 2π/θ), with ``run(group, op, *inputs)`` the adapter's output."""
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    s = sample(Case("SO3", "to_quaternion", "float64", NOTE), 64, 7)
    pick = np.flatnonzero(s.regimes == "medium")[:8]
    R = s.inputs[0][pick]
    q_ref = evaluate("SO3", "to_quaternion", [R], NOTE).rounded
    q = run("SO3", "to_quaternion", R)
    sign = np.sign(np.sum(q * q_ref, axis=1))[:, None]
    assert np.max(np.abs(q - sign * q_ref)) < 1e-13
    phi_ref = evaluate("SO3", "log", [R], NOTE).rounded
    theta = np.linalg.norm(phi_ref, axis=1)[:, None]
    phi = run("SO3", "log", R)
    branch = np.where(sign > 0, phi_ref, phi_ref * (1 - 2 * np.pi / theta))
    assert np.max(np.abs(phi - branch)) < 1e-12
    assert np.all((sign > 0) == (np.linalg.norm(phi, axis=1) <= np.pi)[:, None])


def check_s3_exp_drops_the_vector_part(run, snippet_output):
    """np.exp of the pure quaternion (0, φ/2) returns exactly 1 when ‖φ/2‖ ≤ 1e-14: 43 eps off
    at θ = 1.9e-14, where S³ Exp is perfectly conditioned (κ < 1)."""
    x = np.array([[0.0, 0.0, 1.9e-14]])
    truth = evaluate("S3", "exp", [x], NOTE)
    got = run("S3", "exp", x)
    assert got.tolist() == [[1.0, 0.0, 0.0, 0.0]]
    assert truth.rounded[0, 3] == pytest.approx(0.95e-14, rel=1e-12)
    kappa = condition_number("S3", "exp", x, truth)
    error = normwise_eps(got, truth)
    assert kappa < 2
    assert error > 20 * max(kappa, 1), f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(snippet_output("S3", "exp", [x[0]]), got[0])


def check_s3_log_returns_zero(run, snippet_output):
    """np.log drops the vector part when ‖v‖ ≤ 1e-14·|w|: the rotation by θ = 1.6e-14 comes
    back as φ = 0, a 100 % error (4.5e15 eps), far beyond what conditioning forces."""
    x = np.array([[1.0, 0.0, 0.0, float.fromhex("0x1.2p-47")]])
    truth = evaluate("S3", "log", [x], NOTE)
    got = run("S3", "log", x)
    assert got.tolist() == [[0.0, 0.0, 0.0]]
    assert truth.rounded[0, 2] == 2 * x[0, 3]  # φ = 2 v to first order, exactly representable
    kappa = condition_number("S3", "log", x, truth)
    error = normwise_eps(got, truth)
    assert error > 10 * kappa, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(snippet_output("S3", "log", [x[0]]), got[0])


def check_so3_log_of_a_tiny_rotation_is_a_full_turn(run, snippet_output):
    """Log(Exp(φ)) for θ = 8.2e-15 (``TINY_PHI``) is [2π, 0, 0], a full turn about x."""
    phi = hex_row(TINY_PHI)
    R = evaluate("SO3", "exp", [phi], NOTE).rounded
    truth = evaluate("SO3", "log", [R], NOTE)
    assert np.linalg.norm(truth.rounded) < 1e-14
    got = run("SO3", "log", R)
    assert got.tolist() == [[2 * np.pi, 0.0, 0.0]]
    assert np.array_equal(snippet_output("SO3", "log", [R[0]]), got[0])


# --- the manifold operations (rplus, rminus, interpolate, slerp) -----------------------------


def check_defects_past_kappa(snippet, convention, run, run_programs, defects):
    """Each defect (group, op, inputs as hex lists, factor): the adapter's normwise error at
    that point, ``run(group, op, inputs)``, is at least ``factor`` times max(κ, 1), with κ the
    reference's condition number there (an error that κ does not explain), and the program
    ``snippet(group, op, "float64", inputs_hex)`` prints exactly that output."""
    sources, outputs = [], []
    for group, op, inputs_hex, factor in defects:
        inputs = [hex_row(values) for values in inputs_hex]
        truth = evaluate(group, op, inputs, convention)
        assert truth.status[0] == Status.CERTIFIED, (group, op)
        got = np.asarray(run(group, op, inputs))
        kappa = float(condition_numbers(group, op, inputs, convention)[0])
        error = normwise_eps(got, truth)
        assert error >= factor * max(kappa, 1.0), \
            f"{group}.{op}: {error:.3g} eps, κ {kappa:.3g}, expected ≥ {factor:g}·max(κ, 1)"
        sources.append(snippet(group, op, "float64", inputs_hex))
        outputs.append(got[0])
    for (group, op, _, _), got, want in zip(defects, run_programs(sources), outputs):
        assert np.array_equal(got, want), f"{group}.{op}: the snippet printed {got}, not {want}"


# --- Euler angles --------------------------------------------------------------------------


def euler_measure(op: str, R: np.ndarray, got: np.ndarray, convention):
    """The harness's measure of the to_euler output ``got`` (1, 3) at the rotation ``R``
    (1, 9) against the reference: (rebuild error in eps, failure reason, the reference's
    rounded angles)."""
    truth = evaluate("SO3", op, [R], convention)
    assert truth.status[0] == Status.CERTIFIED, op
    e = metrics.measure("SO3", op, np.asarray(got, np.float64), truth.hi, truth.lo,
                        dtype="float64", convention=convention,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0]), e.failure[0], truth.rounded[0]


def check_euler_defects(snippet, convention, run, run_programs, defects):
    """Each defect (op, R as hex, kind, bound) of a to_euler op, ``run("SO3", op, [R])`` the
    adapter's output at the rotation R (a rebuild error's κ is 1):

    - ``"rebuild"``: the angles rebuild a rotation at least ``bound`` eps from R;
    - ``"range"``: angle number ``bound`` is outside the declared canonical range (past the
      harness's slack), the reference's inside it, and the harness says so;

    and the program ``snippet("SO3", op, "float64", [R_hex])`` prints exactly that output."""
    from reference import euler

    slack = metrics.EULER_SLACK * EPS * np.pi
    sources, outputs = [], []
    for op, r_hex, kind, bound in defects:
        R = hex_row(r_hex)
        got = np.asarray(run("SO3", op, [R]))
        error, failure, want = euler_measure(op, R, got, convention)
        if kind == "rebuild":
            assert failure == metrics.Failure.OK, (op, failure)
            assert error >= bound, f"{op}: rebuild error {error:.3g} eps, expected ≥ {bound:g}"
        elif kind == "range":
            low, high = euler.ranges(euler.sequence_of_op(op), convention.euler_range)[bound]
            assert not low - slack <= got[0, bound] <= high + slack, (op, got[0])
            assert low <= want[bound] <= high, (op, want)
            assert failure == metrics.Failure.OUT_OF_RANGE, (op, failure)
        else:
            raise ValueError(f"unknown kind {kind!r}")
        sources.append(snippet("SO3", op, "float64", [r_hex]))
        outputs.append(got[0])
    for (op, *_), got, want in zip(defects, run_programs(sources), outputs):
        assert np.array_equal(got, want), f"SO3.{op}: the snippet printed {got}, not {want}"


def check_euler_at_lock(run, convention, op, zero, n=3):
    """At ``n`` rotations the sampler draws exactly at the lock of ``op``'s sequence (lock
    entries exactly 0 and ±1), the adapter's to_euler output rebuilds R within 4 eps, is in
    the declared ranges and has angle number ``zero`` exactly 0 (the library's documented
    choice), with Python warnings turned into errors (an adapter must not warn)."""
    import warnings

    from reference import euler
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    seq = euler.sequence_of_op(op)
    s = sample(Case("SO3", op, "float64", convention), 64, 5)
    R = s.inputs[0][np.flatnonzero(s.regimes == "at_lock")[:n]]
    assert len(R) == n and all(euler.at_lock(seq, r.reshape(3, 3).tolist()) for r in R)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = np.asarray(run("SO3", op, [R]))
    for i in range(n):
        error, failure, _ = euler_measure(op, R[i:i + 1], got[i:i + 1], convention)
        assert got[i, zero] == 0, got[i]
        assert failure == metrics.Failure.OK, failure
        assert error <= 4, error


# --- Euler angles near and at the lock, per library ---------------------------------------------

# A rotation exactly at the zyx lock (R₀₀ = R₁₀ = R₂₁ = R₂₂ = 0, R₂₀ = −1: β = π/2) whose
# α − γ is −2.238 (the reference: α = −2.238, γ = 0), and one at the xyz lock (R₀₂ = 1).
ZYX_AT_LOCK = ["0x0.0p+0", "0x1.9231b4990ff8ep-1", "-0x1.3cd588868e39dp-1",
               "0x0.0p+0", "-0x1.3cd588868e39dp-1", "-0x1.9231b4990ff8ep-1",
               "-0x1.0000000000000p+0", "0x0.0p+0", "0x0.0p+0"]
XYZ_AT_LOCK = ["0x0.0p+0", "0x0.0p+0", "0x1.0000000000000p+0",
               "0x1.3333333333333p-1", "0x1.999999999999ap-1", "0x0.0p+0",
               "-0x1.999999999999ap-1", "0x1.3333333333333p-1", "0x0.0p+0"]


def euler_rows(seq: str, angles) -> np.ndarray:
    """The correctly rounded reference rotations ``from_euler_<seq>`` of the angle triples."""
    return evaluate("SO3", f"from_euler_{seq}", [np.array(angles, dtype=np.float64)],
                    NOTE).rounded


def euler_rebuild_eps(name: str, op: str, rows: np.ndarray, run=None):
    """Target ``name``'s ``SO3.op`` (a to_euler) at the matrices ``rows`` (through
    ``run(group, op, inputs)`` where given: a worker of a target in its own environment):
    its output, the reference's, and the angle (eps) between the rotation the output rebuilds
    and the input's, as the harness measures it (``metrics.rebuild_errors``)."""
    got = np.asarray((run or partial(run_quietly, name))("SO3", op, [rows]))
    truth = evaluate("SO3", op, [rows], resolve_target(name).convention)
    assert np.all(truth.status == Status.CERTIFIED)
    return got, truth, metrics.rebuild_errors(op, got, truth.hi, truth.lo, "float64")


def check_euler_without_a_lock_branch(name: str, seq: str, snippet, run_programs,
                                      nan_near: bool | None, run=None, at_lock_eps=1e15):
    """A to_euler from the quaternion (two atan2 of products that both vanish at the lock, no
    branch there) loses as 1/δ eps at δ from the lock, where the reference's rotation is
    perfectly conditioned (κ 1): at δ = 1e-12 the rebuilt rotation is off by more than 1e10
    eps, at δ = 1e-4 by more than 1e3 eps; exactly at the lock it is off by the whole first
    angle (above ``at_lock_eps``, 1e15 eps unless given). With an unclamped arcsin
    (``nan_near``) the pitch is NaN where its argument rounds past 1, as at δ = 1e-15
    (pyquaternion) or 1e-8 (jaxlie under AVX2); ``nan_near`` None: whether it rounds past 1
    there depends on the machine (a JIT compiling for the host CPU), so NaN is allowed but not
    required. ``run(group, op, inputs)``, where given, is the target's output (a worker's, for
    a target in its own environment). The snippets print the same, bit for bit (NaN
    included)."""
    op = f"to_euler_{seq}"
    beta = math.pi / 2
    rows = euler_rows(seq, [[0.7, beta - d, -0.4] for d in (1e-4, 1e-8, 1e-12, 1e-15)])
    lock = hex_row(ZYX_AT_LOCK if seq == "zyx" else XYZ_AT_LOCK)
    rows = np.vstack([rows, lock])
    got, truth, rebuild = euler_rebuild_eps(name, op, rows, run)
    assert np.all(np.isfinite(truth.rounded))
    assert 1e3 < rebuild[0] < 1e6, rebuild  # δ = 1e-4: about 1/δ eps
    if not np.isnan(rebuild[2]):
        assert rebuild[2] > 1e10, rebuild  # δ = 1e-12
    assert np.isnan(rebuild[4]) or rebuild[4] > at_lock_eps, rebuild  # at the lock
    nan = np.isnan(got[:, 1])
    if nan_near is not None:
        assert nan.any() == nan_near, got
    assert not np.isnan(got[0]).any()
    printed = run_programs([snippet("SO3", op, "float64", hex_rows([r])) for r in rows])
    for row, again in zip(got, printed):
        assert np.array_equal(again, row, equal_nan=True), (again, row)


def check_euler_accurate_to_the_lock(name: str, seq: str, zero: int):
    """A to_euler that decomposes the matrix by atan2 of its entries (no asin) rebuilds the
    rotation within 2 eps at δ = 1e-4 … 1e-15 from the lock and exactly at it, where angle
    ``zero`` (0: α, 2: γ) is the one it sets to 0, the other carrying the reference's α − γ."""
    op = f"to_euler_{seq}"
    rows = euler_rows(seq, [[0.7, math.pi / 2 - d, -0.4] for d in (1e-4, 1e-8, 1e-12, 1e-15)])
    rows = np.vstack([rows, hex_row(ZYX_AT_LOCK if seq == "zyx" else XYZ_AT_LOCK)])
    got, truth, rebuild = euler_rebuild_eps(name, op, rows)
    assert np.all(rebuild <= 2), rebuild
    assert got[4, zero] == 0
    assert truth.rounded[4, 2] == 0  # the reference's γ = 0: α carries α − γ
    other = 2 - zero
    assert abs(got[4, other]) == pytest.approx(abs(truth.rounded[4, 0]), abs=4 * EPS)


def check_as_euler_angles_is_outside_the_canonical_range(to_euler):
    """Why to_euler_zyz is not offered: ``as_euler_angles`` (``to_euler(R)``, the library's
    zyz angles of the matrix R) returns γ = atan2(z, w) − atan2(−x, y), which leaves [−π, π]:
    at the reference's rotation zyz(0.7, 1.1, −2.5) it gives γ = −2.5 + 2π, the same rotation
    (within 4 eps, rebuilt as the harness does) but outside the canonical range."""
    rows = euler_rows("zyz", [[0.7, 1.1, -2.5]])
    truth = evaluate("SO3", "to_euler_zyz", [rows], NOTE)
    got = np.asarray(to_euler(rows), dtype=np.float64).reshape(1, 3)
    assert truth.rounded[0, 2] == pytest.approx(-2.5, abs=1e-14)
    assert got[0, 2] > math.pi
    assert got[0, 2] == pytest.approx(truth.rounded[0, 2] + 2 * math.pi, abs=1e-14)
    assert metrics.rebuild_errors("to_euler_zyz", got, truth.hi, truth.lo, "float64")[0] < 4
