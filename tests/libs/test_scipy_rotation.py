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

import lib_checks as checks
from lib_checks import condition_number, hex_rows, normwise_eps, programs_output

from reference.conventions import Convention
from reference.precise import evaluate
from verify.targets.libs import scipy_rotation
from verify.targets.resolve import resolve_target

CONVENTION = Convention(quaternion_order="xyzw")


def _snippet_output(group, op, inputs):
    source = scipy_rotation.snippet(group, op, "float64", hex_rows(inputs))
    done = subprocess.run([sys.executable, "-c", source], capture_output=True, text=True,
                          timeout=60, check=True)
    return np.array([float.fromhex(h) for h in json.loads(done.stdout)])


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit("scipy")


def test_target_metadata():
    checks.check_target_metadata("scipy", "1.17.1", CONVENTION, scipy_rotation.EXPRESSIONS)


def test_standard_run_gives_outputs_for_every_offered_case():
    checks.check_standard_run("scipy", scipy_rotation.EXPRESSIONS)


def test_snippets_compute_what_the_adapter_computes():
    # One interpreter runs every op's program (each in its own namespace), to keep this fast.
    target = resolve_target("scipy")
    checks.check_snippets_compute(
        sorted(scipy_rotation.EXPRESSIONS), CONVENTION,
        lambda group, op, point: np.asarray(target.run(group, op, point, "float64"))[0],
        lambda group, op, rows: scipy_rotation.snippet(group, op, "float64", hex_rows(rows)),
        programs_output)


def test_se3_exp_loses_digits_just_above_its_taylor_switch():
    # θ = 1.1e-3 > 1e-3, where scipy switches from the series to (1 − cos θ)/θ² and
    # (θ − sin θ)/θ³, which cancel: the translation's z = (1 − cos θ)/θ · ρ_y is off by
    # ~2e5 ulps. κ of SE(3) Exp is O(1) here, so the error is the library's, not the problem's.
    x = np.array([[float.fromhex("0x1.2p-10"), 0.0, 0.0, 0.0, 1.0, 0.0]])
    truth = evaluate("SE3", "exp", [x], CONVENTION)
    got = np.asarray(resolve_target("scipy").run("SE3", "exp", [x], "float64"))
    kappa = condition_number("SE3", "exp", x, truth, CONVENTION)
    error = normwise_eps(got, truth)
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
        assert normwise_eps(got, truth) < 4


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(
        scipy_rotation.snippet, ("SO3", "jl"), [["0x0p+0"] * 3], ("SO3", "exp"))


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


# Euler angles. _get_angles treats every β within 1e-7 of the lock ("eps = 1e-7") as locked:
# the third angle set to 0 and the first to 2·atan2 of the half sum (difference), which drops
# a rotation of about β's distance to the lock. The quick gate's worst inputs: 8e7 and 4.9e8
# eps from the rotation (κ 1), and every sequence alike.
EULER_DEFECTS = [
    ("to_euler_zyx", (
        "-0x1.e1febe3e418eep-28,-0x1.769f19b273ff0p-4,0x1.fddaa40520e38p-1,-0x1.9ff295cec403bp-28,"
        "0x1.fddaa40520e38p-1,0x1.769f19b273fedp-4,-0x1.0000000000000p+0,-0x1.721eedff25d12p-28,"
        "-0x1.0302414266d52p-27").split(","), "rebuild", 1e7),
    ("to_euler_zxz", (
        "0x1.8993985050eb1p-1,-0x1.477a3ca0fdfe7p-1,0x1.f17d975b9fb78p-25,-0x1.477a3ca0fdff4p-1,"
        "-0x1.8993985050ebap-1,0x1.fbd58b207d098p-28,0x1.55d24c3018a43p-25,-0x1.6efe75c6d936dp-25,"
        "-0x1.ffffffffffff1p-1").split(","), "rebuild", 1e8),
]


def test_euler_angles_near_the_lock_are_those_of_another_rotation():
    checks.check_euler_defects(scipy_rotation.snippet, CONVENTION,
                               lambda group, op, x: resolve_target("scipy").run(
                                   group, op, x, "float64"),
                               programs_output, EULER_DEFECTS)


@pytest.mark.parametrize("op", ["to_euler_zyx", "to_euler_xzx"])
def test_euler_angles_at_the_lock_set_the_third_angle_to_zero_without_a_warning(op):
    checks.check_euler_at_lock(
        lambda group, o, x: resolve_target("scipy").run(group, o, x, "float64"),
        CONVENTION, op, zero=2)
