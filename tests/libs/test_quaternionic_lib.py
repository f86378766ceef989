"""The quaternionic adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

try:
    import quaternionic  # noqa: F401
except ImportError:
    pytest.skip("quaternionic not installed: make setup", allow_module_level=True)

from reference.conventions import NOTE
from reference.precise import evaluate
from verify import metrics, runner
from verify.targets.libs import quaternionic_lib as lib
from verify.targets.libs.conformance import check_conventions
from verify.targets.resolve import resolve_target

NAME = "quaternionic"
EPS = 2.0**-52
# Outputs that are correct only up to the double cover: from_rotation_matrix returns ±q as
# scipy.linalg.eigh does, and Log of −q is the other branch φ(1 − 2π/θ).
DOUBLE_COVER = {("SO3", "to_quaternion"), ("SO3", "log")}
# A rotation by θ = 8.2e-15 whose quaternion from_rotation_matrix returns with w = −1.
TINY_PHI = ["-0x1.2d44bfedaba55p-48", "-0x1.f18891071c6e9p-48", "-0x1.7537788ba0de6p-50"]


_CLIENTS = []


def _run(group, op, *inputs):
    """The adapter's output, computed in a worker process: numba's compiled code shares its
    process with nothing else (LLVM of another library loaded in the test process, jaxlib's
    say, can crash it), as in every run of the harness."""
    from verify.worker.client import WorkerClient

    if not _CLIENTS:
        resolve_target(NAME)  # LibraryNotInstalled here, not a worker start failure
        _CLIENTS.append(WorkerClient.for_target(NAME, timeout=300))
    res = _CLIENTS[0].call(group, op, [np.asarray(a, np.float64) for a in inputs], "float64")
    assert res.ok, f"{group}.{op}: {res.kind}: {res.failure}"
    return np.asarray(res.output)


@pytest.fixture(scope="module", autouse=True)
def _close_worker():
    yield
    while _CLIENTS:
        _CLIENTS.pop().close()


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


def _programs_output(sources):
    done = subprocess.run([sys.executable, "-c", RUN_SOURCES], input=json.dumps(sources),
                          capture_output=True, text=True, timeout=120, check=True)
    return [np.array([float.fromhex(h) for h in json.loads(line)])
            for line in json.loads(done.stdout)]


def _snippet_output(group, op, inputs):
    source = lib.snippet(group, op, "float64", [[float(v).hex() for v in row] for row in inputs])
    return _programs_output([source])[0]


def _normwise_eps(got, truth):
    exact = truth.hi + truth.lo
    return float(np.linalg.norm(got - exact) / np.linalg.norm(exact) / EPS)


def _kappa(group, op, x, truth):
    def values_at(moved):
        out = []
        for m in moved:
            t = evaluate(group, op, m, NOTE)
            out.append((t.hi, t.lo, np.ones(len(t), bool)))
        return out

    return float(metrics.condition_numbers(values_at, [x], truth.hi + truth.lo)[0])


def _hex_row(values):
    return np.array([[float.fromhex(h) for h in values]])


def test_declared_conventions_fit():
    mismatches = check_conventions(NAME)
    others = [m for m in mismatches if (m.group, m.op) not in DOUBLE_COVER]
    assert not others, "\n".join(map(str, others))


def test_double_cover_ops_agree_up_to_sign_and_branch():
    # The two ops the convention check cannot match entry by entry: at generic points the
    # quaternion is ±(the reference's) and the Log is the principal φ or φ(1 − 2π/θ).
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    s = sample(Case("SO3", "to_quaternion", "float64", NOTE), 64, 7)
    pick = np.flatnonzero(s.regimes == "medium")[:8]
    R = s.inputs[0][pick]
    q_ref = evaluate("SO3", "to_quaternion", [R], NOTE).rounded
    q = _run("SO3", "to_quaternion", R)
    sign = np.sign(np.sum(q * q_ref, axis=1))[:, None]
    assert np.max(np.abs(q - sign * q_ref)) < 1e-13
    phi_ref = evaluate("SO3", "log", [R], NOTE).rounded
    theta = np.linalg.norm(phi_ref, axis=1)[:, None]
    phi = _run("SO3", "log", R)
    branch = np.where(sign > 0, phi_ref, phi_ref * (1 - 2 * np.pi / theta))
    assert np.max(np.abs(phi - branch)) < 1e-12
    assert np.all((sign > 0) == (np.linalg.norm(phi, axis=1) <= np.pi)[:, None])


def test_target_metadata():
    t = resolve_target(NAME)
    assert t.version == "1.0.18"
    assert t.dtypes == ("float64",)
    assert t.convention == NOTE
    assert set(t.ops) == set(lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run(NAME, budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(lib.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        failures = sum(s.failures for s in cr.result.summaries)
        assert failures == 0, f"{cr.result.name}: {failures} failures"


def test_snippets_compute_what_the_adapter_computes():
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    keys = sorted(lib.EXPRESSIONS)
    points, sources = [], []
    for group, op in keys:
        s = sample(Case(group, op, "float64", NOTE), 32, 3)
        point = [a[5:6] for a in s.inputs]
        points.append(point)
        sources.append(lib.snippet(group, op, "float64",
                                   [[float(v).hex() for v in a[0]] for a in point]))
    for (group, op), point, got in zip(keys, points, _programs_output(sources)):
        assert np.array_equal(got, _run(group, op, *point)[0]), f"{group}.{op}"


def test_s3_exp_drops_the_vector_part_below_1e_14():
    # np.exp of the pure quaternion (0, φ/2) returns exactly 1 when ‖φ/2‖ ≤ 1e-14
    # (algebra.py: _quaternion_resolution = 10 * np.finfo(float).resolution), though
    # sin(θ/2)/θ · φ is representable: 43 eps off at θ = 1.9e-14, where S³ Exp is perfectly
    # conditioned (κ < 1).
    x = np.array([[0.0, 0.0, 1.9e-14]])
    truth = evaluate("S3", "exp", [x], NOTE)
    got = _run("S3", "exp", x)
    assert got.tolist() == [[1.0, 0.0, 0.0, 0.0]]
    assert truth.rounded[0, 3] == pytest.approx(0.95e-14, rel=1e-12)
    kappa = _kappa("S3", "exp", x, truth)
    error = _normwise_eps(got, truth)
    assert kappa < 2
    assert error > 20 * max(kappa, 1), f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(_snippet_output("S3", "exp", [x[0]]), got[0])


def test_s3_log_returns_zero_for_rotations_below_2e_14():
    # np.log drops the vector part when ‖v‖ ≤ 1e-14·|w|: the rotation by θ = 1.6e-14 comes
    # back as φ = 0, a 100 % error (4.5e15 eps), far beyond what conditioning forces.
    x = np.array([[1.0, 0.0, 0.0, float.fromhex("0x1.2p-47")]])
    truth = evaluate("S3", "log", [x], NOTE)
    got = _run("S3", "log", x)
    assert got.tolist() == [[0.0, 0.0, 0.0]]
    assert truth.rounded[0, 2] == 2 * x[0, 3]  # φ = 2 v to first order, exactly representable
    kappa = _kappa("S3", "log", x, truth)
    error = _normwise_eps(got, truth)
    assert error > 10 * kappa, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(_snippet_output("S3", "log", [x[0]]), got[0])


def test_so3_log_of_a_tiny_rotation_is_a_full_turn():
    # from_rotation_matrix's eigenvector comes back as q ≈ −1 here, and np.log(−1 + tiny v)
    # is π·x (algebra.py's log, branch q[0] < 0), so Log(Exp(φ)) for θ = 8.2e-15 is [2π, 0, 0]:
    # a full turn about x instead of φ.
    phi = _hex_row(TINY_PHI)
    R = evaluate("SO3", "exp", [phi], NOTE).rounded
    truth = evaluate("SO3", "log", [R], NOTE)
    assert np.linalg.norm(truth.rounded) < 1e-14
    got = _run("SO3", "log", R)
    assert got.tolist() == [[2 * np.pi, 0.0, 0.0]]
    assert np.array_equal(_snippet_output("SO3", "log", [R[0]]), got[0])


def test_snippet_rejects_what_the_adapter_does_not_offer():
    with pytest.raises(ValueError, match="does not offer SO3.jl"):
        lib.snippet("SO3", "jl", "float64", [["0x0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        lib.snippet("S3", "exp", "float32", [["0x0p+0"] * 3])
