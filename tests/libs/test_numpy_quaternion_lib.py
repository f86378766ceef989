"""The numpy-quaternion adapter: declared conventions, a small standard run, the reproducer
programs, and the defects found, each measured against the reference."""

from __future__ import annotations

import numpy as np
import pytest

try:
    import quaternion  # noqa: F401
except ImportError:
    pytest.skip("numpy-quaternion not installed: make setup", allow_module_level=True)

import lib_checks as checks
from lib_checks import hex_rows, programs_output

from reference.conventions import NOTE
from verify.targets.libs import numpy_quaternion_lib as lib
from verify.targets.resolve import resolve_target

NAME = "numpy-quaternion"


def _run(group, op, *inputs):
    return np.asarray(resolve_target(NAME).run(group, op, list(inputs), "float64"))


def _snippet(group, op, inputs):
    return lib.snippet(group, op, "float64", hex_rows(inputs))


def _snippet_output(group, op, inputs):
    return programs_output([_snippet(group, op, inputs)])[0]


def test_declared_conventions_fit():
    checks.check_conventions_but_double_cover(NAME)


def test_double_cover_ops_agree_up_to_sign_and_branch():
    checks.check_double_cover_ops(_run)


def test_target_metadata():
    checks.check_target_metadata(NAME, "2024.0.13", NOTE, lib.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


def test_snippets_compute_what_the_adapter_computes():
    checks.check_snippets_compute(
        sorted(lib.EXPRESSIONS), NOTE, lambda group, op, point: _run(group, op, *point)[0],
        _snippet, programs_output)


def test_s3_exp_drops_the_vector_part_below_1e_14():
    # np.exp of the pure quaternion (0, φ/2) returns exactly 1 when ‖φ/2‖ ≤ 1e-14 (its C
    # source's _QUATERNION_EPS), though sin(θ/2)/θ · φ is representable: 43 eps off at
    # θ = 1.9e-14, where S³ Exp is perfectly conditioned (κ < 1).
    checks.check_s3_exp_drops_the_vector_part(_run, _snippet_output)


def test_s3_log_returns_zero_for_rotations_below_2e_14():
    checks.check_s3_log_returns_zero(_run, _snippet_output)


def test_so3_log_of_a_tiny_rotation_is_a_full_turn():
    # from_rotation_matrix's eigenvector comes back as q ≈ −1 here, and np.log(−1 + tiny v)
    # is π·x (its "no unique logarithm" branch), so Log(Exp(φ)) for θ = 8.2e-15 is [2π, 0, 0]:
    # a full turn about x instead of φ.
    checks.check_so3_log_of_a_tiny_rotation_is_a_full_turn(_run, _snippet_output)


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(lib.snippet, ("SO3", "jl"), [["0x0p+0"] * 3], ("S3", "exp"))


def test_slerp_evaluate_at_t_one_is_not_the_end_quaternion():
    """`lieverify gate numpy-quaternion --budget quick --op interpolate`'s worst input: at
    t = 1 slerp_evaluate((q2 / q1)^1 · q1, with q2 flipped to −q2, q1·q2 < 0) does not return
    −q2 but a quaternion 8.5 eps off it (κ 1.35): the power and the products round."""
    checks.check_defects_past_kappa(
        lib.snippet, NOTE, lambda group, op, inputs: _run(group, op, *inputs), programs_output,
        [("S3", "interpolate", [
            ["0x1.7904de00c9143p-46", "-0x1.af2ab2048f6eep-1", "0x1.46a41746b8b23p-2",
             "0x1.bd444bb1f9f07p-2"],
            ["-0x1.86a9fa71d280cp-46", "0x1.af2ab2048f6e7p-1", "-0x1.46a41746b8b23p-2",
             "-0x1.bd444bb1f9f23p-2"],
            ["0x1.0000000000000p+0"]], 5)])


def test_as_euler_angles_is_outside_the_canonical_range():
    import quaternion

    checks.check_as_euler_angles_is_outside_the_canonical_range(
        lambda R: quaternion.as_euler_angles(quaternion.from_rotation_matrix(R.reshape(-1, 3, 3))))
