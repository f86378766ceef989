"""What the torch adapters' tests share: the interpreter of .venvs/torch, the adapter's snippet
run there, its error at one point against the reference, and the checks every adapter gets.

Each helper takes the adapter module (``verify.targets.libs.<name>_lib``) or the target's name;
a test file binds them to its own adapter (``functools.partial``) and keeps thin test functions.
Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import snippet_programs
from verdict_agreement import assert_gate_and_report_agree

from reference import ops as catalogue
from reference.precise import evaluate
from reference.precise.types import Status
from verify import metrics, runner
from verify.targets.libs import LibraryNotInstalled
from verify.targets.libs.conformance import check_conventions


def python_fixture(lib, missing: str):
    """A module-scoped ``python`` fixture: the interpreter that runs ``lib``'s target, or a
    skip with ``missing`` where the library is not installed."""

    @pytest.fixture(scope="module")
    def python():
        try:
            t = lib.target()
        except LibraryNotInstalled:
            pytest.skip(missing)
        if t.python is None:  # this interpreter is the adapter's own environment
            return sys.executable
        return t.python

    return python


def snippet_output(lib, python: str, group: str, op: str, inputs: list[np.ndarray],
                   dtype: str = "float64", **snippet_options) -> np.ndarray:
    """What ``lib``'s snippet for ``group.op`` at ``inputs`` prints, run with ``python``."""
    source = lib.snippet(group, op, dtype, [[float(v).hex() for v in x] for x in inputs],
                         **snippet_options)
    done = subprocess.run([python, "-c", source], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return np.array([float.fromhex(h) for h in json.loads(done.stdout.strip().splitlines()[-1])])


def error_eps(lib, group: str, op: str, inputs: list[np.ndarray], got: np.ndarray,
              dtype: str = "float64") -> float:
    """The harness's normwise error of ``got`` at one point, in eps, against the reference."""
    conv = lib._convention()
    truth = evaluate(group, op, [x[None, :] for x in inputs], conv, dtype=dtype)
    assert truth.status[0] == Status.CERTIFIED
    e = metrics.measure(group, op, got[None, :], truth.hi, truth.lo, dtype=dtype,
                        convention=conv, branch_cut=truth.branch_cut,
                        certified=truth.status == Status.CERTIFIED)
    return float(e.normwise[0])


def kappa(lib, group: str, op: str, inputs: list[np.ndarray]) -> float:
    """The reference's condition number of ``group.op`` at the one point ``inputs``."""
    from reference.precise import condition_numbers

    return float(condition_numbers(group, op, [x[None, :] for x in inputs],
                                   lib._convention())[0])


def element(lib, group: str, tangent: list[float]) -> np.ndarray:
    """The correctly rounded reference Exp of ``tangent`` (how the harness builds elements)."""
    return evaluate(group, "exp", [np.array([tangent])], lib._convention()).rounded[0]


def exec_wrapper(python: str, tmp_path_factory) -> str:
    """``python`` named through a one-line exec wrapper, for ``verify.autodiff``: both venvs'
    ``bin/python`` are symlinks to one base interpreter, so by real path they would look like
    this one and the target would not be run in .venvs/torch."""
    path = tmp_path_factory.mktemp("torch") / "python"
    path.write_text(f'#!/bin/sh\nexec "{python}" "$@"\n')
    path.chmod(0o755)
    return str(path)


def check_torch_runs(python: str) -> None:
    """``python`` imports torch 2."""
    done = subprocess.run([python, "-c", "import torch; print(torch.__version__)"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("2."), done.stdout + done.stderr


def check_declared_conventions_fit(name: str) -> None:
    mismatches = check_conventions(name)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def check_standard_run(name: str, expressions) -> None:
    """A standard run of target ``name`` measures every offered (group, op) of ``expressions``
    in float64 and float32, without errors, with outputs of the catalogue's size."""
    run = runner.run(name, budget="standard", n=8, progress=False)
    measured = [cr for cr in run.cases if cr.result.skipped is None]
    assert {(cr.case.group, cr.case.op) for cr in measured} == set(expressions)
    assert {cr.case.dtype for cr in measured} == {"float64", "float32"}
    for cr in measured:
        assert cr.result.error is None, f"{cr.result.name}: {cr.result.error}"
        size = catalogue.output_size(cr.case.group, cr.case.op, cr.case.convention)
        assert cr.outputs.shape == (cr.samples.n, size), cr.result.name
        assert cr.result.summaries, cr.result.name
    assert_gate_and_report_agree(run, name)


def programs_output(python: str, sources: list[str], timeout: int = 600) -> list[np.ndarray]:
    """What each of ``sources`` prints, run with ``python`` (the torch venv's) in one
    interpreter: one torch import for all."""
    return snippet_programs.programs_output(sources, python=python, timeout=timeout)


def worker_rows(name: str, group: str, op: str, inputs: list[np.ndarray],
                dtype: str = "float64") -> np.ndarray:
    """Target ``name``'s outputs at the batch ``inputs`` ((n, size) arrays), computed by the
    worker in .venvs/torch (what the harness measures)."""
    from verify.worker.client import WorkerClient

    with WorkerClient.for_target(name, timeout=300) as worker:
        res = worker.call(group, op, [np.ascontiguousarray(x, np.float64) for x in inputs],
                          dtype)
    assert res.ok, f"{group}.{op}: {res.kind}: {res.failure}"
    return np.asarray(res.output, np.float64)


def check_snippets_compute(lib, name: str, python: str, keys, **snippet_options) -> None:
    """At one sampled point of each (group, op) of ``keys`` (float64), the adapter's snippet
    run with ``python`` prints exactly what the worker computes there, bit for bit."""
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case
    from verify.worker.client import WorkerClient

    conv = lib._convention()
    points = []
    for group, op in keys:
        s = sample(Case(group, op, "float64", conv), 32, 3)
        points.append([a[5:6] for a in s.inputs])
    sources = [lib.snippet(group, op, "float64", [[float(v).hex() for v in a[0]] for a in p],
                           **snippet_options) for (group, op), p in zip(keys, points)]
    printed = programs_output(python, sources)
    with WorkerClient.for_target(name, timeout=300) as worker:
        for (group, op), point, got in zip(keys, points, printed):
            res = worker.call(group, op, point, "float64")
            assert res.ok, f"{group}.{op}: {res.kind}: {res.failure}"
            want = np.asarray(res.output, np.float64)[0]
            assert np.array_equal(got, want, equal_nan=True), f"{group}.{op}: {got} != {want}"


def euler_rotations(lib, seq: str, angles) -> np.ndarray:
    """The correctly rounded reference rotations ``from_euler_<seq>`` of the angle triples."""
    return evaluate("SO3", f"from_euler_{seq}", [np.array(angles, dtype=np.float64)],
                    lib._convention()).rounded


def check_euler_at_lock(lib, name: str, op: str, zero: int, n: int = 3) -> None:
    """At ``n`` rotations the sampler draws exactly at the lock of ``op``'s sequence (lock
    entries exactly 0 and ±1), target ``name``'s to_euler output rebuilds R within 4 eps, is
    in the declared ranges and has angle number ``zero`` exactly 0 (its declared choice)."""
    from reference import euler
    from verify.sampling.inputs import sample
    from verify.sampling.sampleset import Case

    conv = lib._convention()
    seq = euler.sequence_of_op(op)
    s = sample(Case("SO3", op, "float64", conv), 64, 5)
    R = s.inputs[0][np.flatnonzero(s.regimes == "at_lock")[:n]]
    assert len(R) == n and all(euler.at_lock(seq, r.reshape(3, 3).tolist()) for r in R)
    got = worker_rows(name, "SO3", op, [R])
    truth = evaluate("SO3", op, [R], conv)
    assert np.all(truth.status == Status.CERTIFIED)
    e = metrics.measure("SO3", op, got, truth.hi, truth.lo, dtype="float64", convention=conv,
                        certified=truth.status == Status.CERTIFIED)
    assert np.all(got[:, zero] == 0), got
    assert all(f == metrics.Failure.OK for f in e.failure), e.failure
    assert np.all(e.normwise <= 4), e.normwise
