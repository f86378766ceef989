"""The quaternionic adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import numpy as np
import pytest

try:
    import quaternionic  # noqa: F401
except ImportError:
    pytest.skip("quaternionic not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import hex_rows, programs_output

from reference.conventions import NOTE
from verify.targets.libs import quaternionic_lib as lib
from verify.targets.resolve import resolve_target

NAME = "quaternionic"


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


def _snippet(group, op, inputs):
    return lib.snippet(group, op, "float64", hex_rows(inputs))


def _snippet_output(group, op, inputs):
    return programs_output([_snippet(group, op, inputs)])[0]


def test_declared_conventions_fit():
    checks.check_conventions_but_double_cover(NAME)


def test_double_cover_ops_agree_up_to_sign_and_branch():
    checks.check_double_cover_ops(_run)


def test_target_metadata():
    checks.check_target_metadata(NAME, "1.0.18", NOTE, lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(lib.EXPRESSIONS), NOTE, lambda group, op, point: _run(group, op, *point)[0],
        _snippet, programs_output)


def test_s3_exp_drops_the_vector_part_below_1e_14():
    # np.exp of the pure quaternion (0, φ/2) returns exactly 1 when ‖φ/2‖ ≤ 1e-14
    # (algebra.py: _quaternion_resolution = 10 * np.finfo(float).resolution), though
    # sin(θ/2)/θ · φ is representable: 43 eps off at θ = 1.9e-14, where S³ Exp is perfectly
    # conditioned (κ < 1).
    checks.check_s3_exp_drops_the_vector_part(_run, _snippet_output)


def test_s3_log_returns_zero_for_rotations_below_2e_14():
    checks.check_s3_log_returns_zero(_run, _snippet_output)


def test_so3_log_of_a_tiny_rotation_is_a_full_turn():
    # from_rotation_matrix's eigenvector comes back as q ≈ −1 here, and np.log(−1 + tiny v)
    # is π·x (algebra.py's log, branch q[0] < 0), so Log(Exp(φ)) for θ = 8.2e-15 is [2π, 0, 0]:
    # a full turn about x instead of φ.
    checks.check_so3_log_of_a_tiny_rotation_is_a_full_turn(_run, _snippet_output)


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(lib.snippet, ("SO3", "jl"), [["0x0p+0"] * 3], ("S3", "exp"))


def test_slerp_of_nearly_antipodal_quaternions_errs_past_the_condition_number():
    """`lieverify gate quaternionic --budget quick --op slerp`'s worst input: q₁ = −q₀ to
    1e-11, t = 0.65 (the arc as given is then ill-conditioned, κ 3e11): slerp's
    (R2 / R1) ** tau takes the axis of R2 / R1 ≈ −1 from its tiny vector part, an error
    1.8e4 times what κ explains (5.2e15 eps)."""
    checks.check_defects_past_kappa(
        lib.snippet, NOTE, lambda group, op, inputs: _run(group, op, *inputs), programs_output,
        [("S3", "slerp", [
            ["-0x1.2d1a2a9466741p-16", "-0x1.fffffffe9dd97p-1", "-0x1.0337fef0e544cp-30",
             "-0x1.1ac6a0af0cf32p-29"],
            ["0x1.2d1a2a945eb2cp-16", "0x1.fffffffe9dd97p-1", "0x1.0337fef0e2ac9p-30",
             "0x1.1ac69f94aa8ffp-29"],
            ["0x1.4c3eab215bdd9p-1"]], 1e3)])


def test_as_euler_angles_is_outside_the_canonical_range():
    import quaternionic

    checks.check_as_euler_angles_is_outside_the_canonical_range(
        lambda R: quaternionic.array.from_rotation_matrix(R.reshape(-1, 3, 3)).to_euler_angles)
