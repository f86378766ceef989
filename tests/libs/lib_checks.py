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
import subprocess
import sys

import numpy as np
import pytest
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

# Programs run in one interpreter (one library import for all): each source is executed in a
# fresh namespace, and its one printed line is collected.
RUN_SOURCES = """
import contextlib, io, json, sys
out = []
for source in json.load(sys.stdin):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(source, "<snippet>", "exec"), {"__name__": "__main__"})
    out.append(buf.getvalue().strip())
print(json.dumps(out))
"""


def programs_output(sources, python=sys.executable, timeout=120, flags=()):
    """What each of ``sources`` prints (a JSON list of hex floats), run with ``python``."""
    done = subprocess.run([python, *flags, "-c", RUN_SOURCES], input=json.dumps(sources),
                          capture_output=True, text=True, timeout=timeout, check=True)
    return [np.array([float.fromhex(h) for h in json.loads(line)])
            for line in json.loads(done.stdout)]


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


def check_standard_run(name, expressions):
    """A small standard run of ``name`` gives finite outputs for every offered case and no
    failures."""
    run = runner.run(name, budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(expressions)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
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
