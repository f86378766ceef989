"""The pytransform3d adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

try:
    import pytransform3d  # noqa: F401
except ImportError:
    pytest.skip("pytransform3d not installed: make setup", allow_module_level=True)

from reference.conventions import Convention
from reference.precise import evaluate
from verify import metrics, runner
from verify.targets.libs import pytransform3d_lib
from verify.targets.libs.conformance import check_conventions
from verify.targets.resolve import resolve_target

EPS = 2.0**-52
CONVENTION = Convention()  # phi_rho, wxyz, matrices: the defaults

# Runs each program given as a JSON list on stdin in a fresh namespace; prints their lines.
RUN_ALL = """
import contextlib, io, json, sys
for source in json.load(sys.stdin):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        exec(compile(source, "<snippet>", "exec"), {"__name__": "__main__"})
    print(buffer.getvalue().strip())
"""


def _hex_rows(inputs):
    return [[float(v).hex() for v in row] for row in inputs]


def _run_snippets(sources):
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", RUN_ALL],
                          input=json.dumps(sources), capture_output=True, text=True,
                          timeout=120, check=True)
    return [np.array([float.fromhex(h) for h in json.loads(line)])
            for line in done.stdout.strip().splitlines()]


def _normwise_eps(got, truth):
    exact = truth.hi + truth.lo
    return float(np.linalg.norm(got - exact) / np.linalg.norm(exact) / EPS)


def _run(group, op, inputs):
    with np.errstate(all="ignore"):
        return np.asarray(resolve_target("pytransform3d").run(group, op, inputs, "float64"))


def _kappa(group, op, x, truth):
    def values_at(moved):
        out = []
        for m in moved:
            t = evaluate(group, op, m, CONVENTION)
            out.append((t.hi, t.lo, np.ones(len(t), bool)))
        return out

    return float(metrics.condition_numbers(values_at, [x], truth.hi + truth.lo)[0])


def test_declared_conventions_fit():
    mismatches = check_conventions("pytransform3d")
    assert not mismatches, "\n".join(map(str, mismatches))


def test_target_metadata():
    t = resolve_target("pytransform3d")
    assert t.version == "3.18.0"
    assert t.dtypes == ("float64",)
    assert t.convention == CONVENTION
    assert set(t.ops) == set(pytransform3d_lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run("pytransform3d", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(pytransform3d_lib.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        failures = sum(s.failures for s in cr.result.summaries)
        assert failures == 0, f"{cr.result.name}: {failures} failures"


def test_snippets_compute_what_the_adapter_computes():
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    keys = sorted(pytransform3d_lib.EXPRESSIONS)
    sources, expected = [], []
    for group, op in keys:
        s = sample(Case(group, op, "float64", CONVENTION), 32, 3)
        point = [a[5:6] for a in s.inputs]
        expected.append(_run(group, op, point)[0])
        sources.append(pytransform3d_lib.snippet(group, op, "float64",
                                                 _hex_rows([a[0] for a in point])))
    got = _run_snippets(sources)
    assert len(got) == len(keys)
    for (group, op), g, want in zip(keys, got, expected):
        assert np.array_equal(g, want), f"{group}.{op}: {g} != {want}"


def test_quaternion_log_returns_zero_below_two_eps():
    # axis_angle_from_quaternion returns the identity when ‖v‖ < eps, so every rotation below
    # θ = 2 eps ≈ 4.4e-16 comes back as φ = 0. The input is the reference's own Exp of φ.
    for theta in (4e-16, 1e-17):
        phi = np.array([[theta, 0.0, 0.0]])
        q = evaluate("S3", "exp", [phi], CONVENTION).rounded
        truth = evaluate("S3", "log", [q], CONVENTION)
        got = _run("S3", "log", [q])
        assert np.all(got == 0) and truth.rounded[0, 0] > 0
        assert _normwise_eps(got, truth) > 1e15
    # Just above the threshold the same function is accurate: the defect is the threshold.
    phi = np.array([[1e-15, 0.0, 0.0]])
    q = evaluate("S3", "exp", [phi], CONVENTION).rounded
    assert _normwise_eps(_run("S3", "log", [q]), evaluate("S3", "log", [q], CONVENTION)) < 4


def test_matrix_log_loses_half_the_digits_near_pi():
    # θ = π − 1.1e-6: inside the 1e-6 band where compact_axis_angle_from_matrix reads the axis
    # off the diagonal, sqrt((R_ii + 1)/2), instead of the skew part; the small axis components
    # come out 7 % wrong although the Log is well conditioned there (κ < 1).
    R = np.array([[float.fromhex(h) for h in (
        "0x1.ffffffffebfe7p-1", "0x1.92c04f08509d4p-20", "-0x1.0bf7ea6060a19p-18",
        "0x1.92c0251d5df03p-20", "-0x1.fffffffffd222p-1", "-0x1.405dba8390f52p-21",
        "-0x1.0bf7ee5066d1ap-18", "0x1.405ce7b94d062p-21", "-0x1.ffffffffee13dp-1")]])
    truth = evaluate("SO3", "log", [R], CONVENTION)
    assert not truth.branch_cut[0]
    got = _run("SO3", "log", [R])
    kappa = _kappa("SO3", "log", R, truth)
    error = _normwise_eps(got, truth)
    assert kappa < 2
    assert error > 1e7 * kappa, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert abs(got[0, 1] / truth.rounded[0, 1] - 1) > 0.01
    (again,) = _run_snippets([pytransform3d_lib.snippet("SO3", "log", "float64", _hex_rows(R))])
    assert np.array_equal(again, got[0])


def test_snippet_rejects_what_the_adapter_does_not_offer():
    with pytest.raises(ValueError, match="does not offer SO3.compose"):
        pytransform3d_lib.snippet("SO3", "compose", "float64", [["0x0p+0"] * 9] * 2)
    with pytest.raises(ValueError, match="float64 only"):
        pytransform3d_lib.snippet("S3", "exp", "float32", [["0x0p+0"] * 3])


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "pytransform3d.rotations", None)
    with pytest.raises(LibraryNotInstalled, match=r"pytransform3d==3\.18\.0.*make setup"):
        pytransform3d_lib.target()
