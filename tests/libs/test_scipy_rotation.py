"""The scipy adapter: declared conventions, a small standard run, the reproducer programs, and
the defect found (SE(3) Exp's Taylor switch at θ = 1e-3), measured against the reference."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

try:
    import scipy.spatial.transform  # noqa: F401
except ImportError:
    pytest.skip("scipy not installed: make setup", allow_module_level=True)

from reference.conventions import Convention
from reference.precise import evaluate
from verify import metrics, runner
from verify.targets.libs import scipy_rotation
from verify.targets.libs.conformance import check_conventions
from verify.targets.resolve import resolve_target

EPS = 2.0**-52
CONVENTION = Convention(quaternion_order="xyzw")


def _snippet_output(group, op, inputs):
    source = scipy_rotation.snippet(group, op, "float64", [[float(v).hex() for v in row]
                                                            for row in inputs])
    done = subprocess.run([sys.executable, "-c", source], capture_output=True, text=True,
                          timeout=60, check=True)
    return np.array([float.fromhex(h) for h in json.loads(done.stdout)])


def _normwise_eps(got, truth):
    exact = truth.hi + truth.lo
    return float(np.linalg.norm(got - exact) / np.linalg.norm(exact) / EPS)


def test_declared_conventions_fit():
    mismatches = check_conventions("scipy")
    assert not mismatches, "\n".join(map(str, mismatches))


def test_target_metadata():
    t = resolve_target("scipy")
    assert t.version == "1.17.1"
    assert t.dtypes == ("float64",)
    assert t.convention == CONVENTION
    assert set(t.ops) == set(scipy_rotation.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    run = runner.run("scipy", budget="standard", n=16, progress=False)
    offered = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in offered} == set(scipy_rotation.EXPRESSIONS)
    for cr in offered:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        assert cr.outputs is not None and np.all(np.isfinite(cr.outputs)), cr.result.name
        failures = sum(s.failures for s in cr.result.summaries)
        assert failures == 0, f"{cr.result.name}: {failures} failures"


# Runs each program given as a JSON list on stdin in a fresh namespace; prints their lines.
RUN_ALL = """
import contextlib, io, json, sys
for source in json.load(sys.stdin):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        exec(compile(source, "<snippet>", "exec"), {"__name__": "__main__"})
    print(buffer.getvalue().strip())
"""


def test_snippets_compute_what_the_adapter_computes():
    # One interpreter runs every op's program (each in its own namespace), to keep this fast.
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    target = resolve_target("scipy")
    sources, expected = [], []
    for group, op in sorted(scipy_rotation.EXPRESSIONS):
        s = sample(Case(group, op, "float64", CONVENTION), 32, 3)
        point = [a[5:6] for a in s.inputs]
        expected.append(np.asarray(target.run(group, op, point, "float64"))[0])
        sources.append(scipy_rotation.snippet(
            group, op, "float64", [[float(v).hex() for v in a[0]] for a in point]))
    done = subprocess.run([sys.executable, "-c", RUN_ALL], input=json.dumps(sources),
                          capture_output=True, text=True, timeout=120, check=True)
    lines = done.stdout.strip().splitlines()
    assert len(lines) == len(sources)
    for (group, op), line, want in zip(sorted(scipy_rotation.EXPRESSIONS), lines, expected):
        got = np.array([float.fromhex(h) for h in json.loads(line)])
        assert np.array_equal(got, want), f"{group}.{op}: {got} != {want}"


def test_se3_exp_loses_digits_just_above_its_taylor_switch():
    # θ = 1.1e-3 > 1e-3, where scipy switches from the series to (1 − cos θ)/θ² and
    # (θ − sin θ)/θ³, which cancel: the translation's z = (1 − cos θ)/θ · ρ_y is off by
    # ~2e5 ulps. κ of SE(3) Exp is O(1) here, so the error is the library's, not the problem's.
    x = np.array([[float.fromhex("0x1.2p-10"), 0.0, 0.0, 0.0, 1.0, 0.0]])
    truth = evaluate("SE3", "exp", [x], CONVENTION)
    got = np.asarray(resolve_target("scipy").run("SE3", "exp", [x], "float64"))

    def values_at(moved):
        out = []
        for m in moved:
            t = evaluate("SE3", "exp", m, CONVENTION)
            out.append((t.hi, t.lo, np.ones(len(t), bool)))
        return out

    kappa = metrics.condition_numbers(values_at, [x], truth.hi + truth.lo)[0]
    error = _normwise_eps(got, truth)
    assert kappa < 2
    assert error > 20 * kappa, f"error {error:.3g} eps, κ {kappa:.3g}"
    ulps = abs(got[0, 11] - truth.rounded[0, 11]) / np.spacing(truth.rounded[0, 11])
    assert ulps > 1e5
    # The reproducer prints the same wrong value with scipy's public API alone.
    assert np.array_equal(_snippet_output("SE3", "exp", [x[0]]), got[0])


def test_se3_exp_well_below_and_above_the_switch_is_accurate():
    # The control: the same direction at θ = 1e-4 (series) and θ = 0.5 (closed form, no
    # cancellation) is within a few eps, so the defect is the switch point, not the adapter.
    for theta in (1e-4, 0.5):
        x = np.array([[theta, 0.0, 0.0, 0.0, 1.0, 0.0]])
        truth = evaluate("SE3", "exp", [x], CONVENTION)
        got = np.asarray(resolve_target("scipy").run("SE3", "exp", [x], "float64"))
        assert _normwise_eps(got, truth) < 4


def test_snippet_rejects_what_the_adapter_does_not_offer():
    with pytest.raises(ValueError, match="does not offer SO3.jl"):
        scipy_rotation.snippet("SO3", "jl", "float64", [["0x0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        scipy_rotation.snippet("SO3", "exp", "float32", [["0x0p+0"] * 3])


def test_float32_input_is_computed_in_float64():
    # Why the target declares float64 only: scipy's numpy backend promotes float32 input.
    from scipy.spatial.transform import RigidTransform, Rotation

    phi = np.array([[0.1, 0.2, 0.3]], np.float32)
    assert Rotation.from_rotvec(phi).as_matrix().dtype == np.float64
    assert Rotation.from_rotvec(phi).as_quat().dtype == np.float64
    assert RigidTransform.from_exp_coords(np.zeros((1, 6), np.float32)).as_matrix().dtype \
        == np.float64


def test_missing_library_is_named_with_its_pin(monkeypatch):
    from verify.targets.libs import LibraryNotInstalled

    monkeypatch.setitem(sys.modules, "scipy.spatial.transform", None)
    with pytest.raises(LibraryNotInstalled, match=r"scipy==1\.17\.1.*make setup"):
        scipy_rotation.target()


def test_from_matrix_reorthogonalises_through_a_quaternion():
    # What the docstring says the element constructors do: every SO(3)/SE(3) op on an element
    # first replaces R by Rotation.from_matrix(R).as_matrix(), which moves some entries of a
    # correctly rounded rotation by an ulp or so; RigidTransform.from_matrix does the same.
    from scipy.spatial.transform import RigidTransform, Rotation

    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    (x,) = sample(Case("SE3", "log", "float64", CONVENTION), 64, 5).inputs
    X = x.reshape(-1, 4, 4)
    rebuilt = RigidTransform.from_matrix(X).as_matrix()
    assert np.array_equal(rebuilt[:, :3, :3], Rotation.from_matrix(X[:, :3, :3]).as_matrix())
    assert np.array_equal(rebuilt[:, :3, 3], X[:, :3, 3])
    moved = rebuilt[:, :3, :3] != X[:, :3, :3]
    assert moved.any()
    assert np.max(np.abs(rebuilt - X)[:, :3, :3]) < 1e-14
