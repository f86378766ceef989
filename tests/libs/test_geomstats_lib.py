"""The geomstats adapter (own environment .venvs/geomstats): declared conventions, a small
standard run through the worker protocol, the reproducer programs, and the defects found, each
measured against the reference."""

from __future__ import annotations

import subprocess
from functools import partial

import numpy as np
import pytest

from verify.targets.libs import geomstats_lib as lib

ADAPTER = lib.ADAPTERS[0]
PYTHON = ADAPTER.python()
if PYTHON is None:
    pytest.skip("geomstats not installed: make setup", allow_module_level=True)

import lib_checks as checks  # noqa: E402
from lib_checks import condition_number, hex_row, hex_rows, normwise_eps, programs_output  # noqa: E402

from reference.conventions import NOTE, Convention  # noqa: E402
from reference.precise import evaluate  # noqa: E402
from verify.targets.resolve import resolve_target  # noqa: E402
from verify.worker.client import WorkerClient  # noqa: E402

NAME = "geomstats"
CONVENTION = Convention(euler_lock="any")  # the note's otherwise: phi_rho, wxyz

# Programs run in one interpreter of .venvs/geomstats (one geomstats import for all).
_programs_output = partial(programs_output, python=PYTHON)


def _snippet(group, op, inputs):
    return lib.snippet(group, op, "float64", hex_rows(inputs))


@pytest.fixture(scope="module")
def worker():
    with WorkerClient.for_target(NAME, timeout=120) as client:
        yield client


def _adapter(worker, group, op, *inputs):
    res = worker.call(group, op, list(inputs), "float64")
    assert res.ok, f"{group}.{op}: {res.kind}: {res.failure}"
    return np.asarray(res.output)


def test_declared_conventions_fit():
    checks.check_declared_conventions_fit(NAME)


def test_target_metadata_and_environment(worker):
    t = resolve_target(NAME)
    assert t.python == PYTHON  # the worker runs in .venvs/geomstats
    assert t.version == "2.8.0"
    assert t.dtypes == ("float64",)
    assert t.convention == CONVENTION
    assert set(t.ops) == set(lib.EXPRESSIONS)
    assert worker.info.version == "2.8.0"
    assert set(worker.info.ops) == set(lib.EXPRESSIONS)


def test_own_env_has_the_numpy_geomstats_needs():
    # The reason for the own environment, checked where it applies: the venv's numpy has
    # trapz (2.3.x), which geomstats' numpy backend imports and numpy 2.4 removed.
    done = subprocess.run([PYTHON, "-c", "import numpy; print(numpy.__version__, "
                                         "hasattr(numpy, 'trapz'))"],
                          capture_output=True, text=True, timeout=60, check=True)
    assert done.stdout.split() == ["2.3.5", "True"]
    assert not hasattr(np, "trapz")  # the main env's numpy 2.4


def test_standard_run_gives_outputs_for_every_offered_case():
    checks.check_standard_run(NAME, lib.EXPRESSIONS,
                              nan_near_lock=("to_euler_xyz", "to_euler_zyx"))


def test_snippets_compute_what_the_adapter_computes(worker):
    checks.check_snippets_compute(
        sorted(lib.EXPRESSIONS), NOTE,
        lambda group, op, point: _adapter(worker, group, op, *point)[0],
        _snippet, _programs_output)


def test_jacobian_near_pi_is_wrong_inside_a_batch(worker):
    # jacobian_translation sums its Taylor expansion at π over the whole batch (gs.sum without
    # an axis), so a point within 1e-6 of π gets the other points' terms. Alone it is right.
    a = np.pi - 1e-9
    batch = np.array([[0.6 * a, 0.8 * a, 0.0], [1.0, 0.0, 0.0]])
    for op in ("jr_inv", "jl_inv"):
        truth = evaluate("SO3", op, [batch[:1]], NOTE)
        alone = _adapter(worker, "SO3", op, batch[:1])
        batched = _adapter(worker, "SO3", op, batch)
        assert normwise_eps(alone, truth) < 4
        assert normwise_eps(batched[:1], truth) > 1e14, op
        # The second point is not near π and is unaffected.
        assert normwise_eps(batched[1:], evaluate("SO3", op, [batch[1:]], NOTE)) < 4
    # The same with the library's public API alone.
    program = "import numpy as np\n" + lib.IMPORTS + (
        "\nimport json\n"
        f"x = np.array({[[v.hex() for v in row] for row in batch]!r})\n"
        "x = np.vectorize(float.fromhex)(x)\n"
        "print(json.dumps([float(v).hex() for v in "
        "so3.jacobian_translation(x, left=True)[0].ravel()]))\n")
    got = _programs_output([program])[0]
    assert np.array_equal(got, _adapter(worker, "SO3", "jr_inv", batch)[0])


def test_se3_exp_past_pi_regularises_the_tangent(worker):
    # exp_from_identity replaces φ by its representative with ‖φ‖ ≤ π before computing
    # V(φ) ρ; the rotation is the same, V is not, so the translation of Exp(τ) is wrong for
    # every ‖φ‖ > π (here θ = 4: 60 % off). κ of SE(3) Exp is moderate here.
    x = np.array([[4.0, 0.0, 0.0, 0.0, 1.0, 0.0]])
    truth = evaluate("SE3", "exp", [x], NOTE)
    got = _adapter(worker, "SE3", "exp", x)
    kappa = condition_number("SE3", "exp", x, truth)
    error = normwise_eps(got, truth)
    assert kappa < 10
    assert error > 1e14, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(_programs_output([_snippet("SE3", "exp", [x[0]])])[0], got[0])


def test_se3_log_cancels_for_small_rotations(worker):
    # _log_translation_transform computes (1 − ψ)/θ² with ψ = θ sin θ / (2(1 − cos θ)) for
    # 1e-8 < θ: at θ = 1.27e-7, 1 − cos θ has only a few correct digits, and V⁻¹ t is off by
    # ~1e-3 relative (2e13 eps) where the problem is perfectly conditioned.
    x = np.array([[1.27e-7, 0.0, 0.0, 1.0, 2.0, 3.0]])
    X = evaluate("SE3", "exp", [x], NOTE).rounded
    truth = evaluate("SE3", "log", [X], NOTE)
    got = _adapter(worker, "SE3", "log", X)
    kappa = condition_number("SE3", "log", X, truth)
    error = normwise_eps(got, truth)
    assert kappa < 10
    assert error > 1e12, f"error {error:.3g} eps, κ {kappa:.3g}"
    assert np.array_equal(_programs_output([_snippet("SE3", "log", [X[0]])])[0], got[0])


def test_so3_log_near_pi(worker):
    # Within 1e-2 of π rotation_vector_from_matrix uses sqrt((I + R)/2)'s diagonal, which is
    # exact only at θ = π (error O((π − θ)²)), and picks the sign of the axis from a row of
    # (I + R)/2, which can give the rotation by −θ: twice the answer's norm off. Below that
    # window, arccos of the trace loses digits. κ < 1 at all three points.
    generic = np.array([[0.3, 0.4, 0.5]]) / np.sqrt(0.5) * (np.pi - 5e-3)
    wrong_sign = hex_row([
        "-0x1.517bcd4cd8620p-3", "0x1.e0027eb86177dp-1", "-0x1.39ca7daf06941p-2",
        "0x1.e078fddbfa1f3p-1", "0x1.b540fcc1cd1adp-5", "-0x1.5d8849040fd47p-2",
        "-0x1.36f1c5f6a0c17p-2", "-0x1.60112afbfb383p-2", "-0x1.c6f4a1653f7bcp-1"])
    acos = hex_row([
        "0x1.998fde72a9ab7p-4", "-0x1.a5d2512b600e0p-1", "0x1.1da3940b8344dp-1",
        "-0x1.aab178715390ap-1", "-0x1.80adac8e3fe3ep-2", "-0x1.9f2062f9d037fp-2",
        "0x1.164f1d46a2826p-1", "-0x1.b295f8389d73fp-2", "-0x1.72c5a1387bafep-1"])
    R = np.concatenate([evaluate("SO3", "exp", [generic], NOTE).rounded, wrong_sign, acos])
    truth = evaluate("SO3", "log", [R], NOTE)
    assert not truth.branch_cut.any()
    got = _adapter(worker, "SO3", "log", R)
    exact = truth.hi + truth.lo
    rows = [evaluate("SO3", "log", [R[i:i + 1]], NOTE) for i in range(3)]
    errors = [normwise_eps(got[i:i + 1], t) for i, t in enumerate(rows)]
    kappas = [condition_number("SO3", "log", R[i:i + 1], t) for i, t in enumerate(rows)]
    assert max(kappas) < 1
    assert errors[0] > 1e9  # O(δ²) at δ = 5e-3
    assert np.allclose(got[1], -exact[1], rtol=1e-4)  # the rotation by −θ
    assert errors[1] > 1e15
    assert errors[2] > 100  # arccos of the trace, θ = 3.13
    printed = _programs_output([_snippet("SO3", "log", [row]) for row in R])
    assert all(np.array_equal(p, g) for p, g in zip(printed, got))


def test_snippet_rejects_what_the_adapter_does_not_offer():
    checks.check_snippet_rejects(lib.snippet, ("SO3", "jl"), [["0x0p+0"] * 3], ("SO3", "exp"))


@pytest.mark.parametrize("seq", ["xyz", "zyx"])
def test_tait_bryan_angles_lose_as_one_over_the_distance_to_the_lock(worker, seq):
    """``tait_bryan_angles_from_matrix`` (through the quaternion) takes the first and third
    angle as arctan2 of quaternion products that both vanish at the lock and the second as an
    unclamped arcsin: 1/δ eps at δ from the lock, and at it a rotation 5e14 eps (0.1 rad) or
    more from R (the quaternion comes through the rotation vector, so the two vanishing
    products are rounding noise of another size than pyquaternion's). The arcsin's NaN, where
    its argument rounds past 1, shows at some of the standard run's near_lock points (the
    test above), not at these."""
    checks.check_euler_without_a_lock_branch(
        NAME, seq, lib.snippet, _programs_output, nan_near=False, at_lock_eps=1e14,
        run=lambda group, op, inputs: _adapter(worker, group, op, *inputs))


# Rotations 0.025 and 0.014 rad from a half-turn (the quick gate's worst generic inputs): the
# angles come from the quaternion of so3.rotation_vector_from_matrix(R), whose arccos of the
# trace loses digits there (test_so3_log_near_pi), so the rebuilt rotation is 2.4e3 and 5.2e2
# eps from R (κ 1).
EULER_DEFECTS = [
    ("to_euler_xyz", (
        "0x1.9cdcdf9c90e3ap-1,0x1.269169c592893p-5,-0x1.2e3d971e899bcp-1,0x1.a32315957dca9p-5,"
        "-0x1.ff4ef16d4eb5ap-1,0x1.28dcdf163a6a3p-7,-0x1.2daa5f7085805p-1,-0x1.33449023c655fp-5,"
        "-0x1.9d3f3db05a171p-1").split(","), "rebuild", 1e3),
    ("to_euler_zyx", (
        "-0x1.78c0eea061909p-2,0x1.0e303c14e6091p-1,0x1.87fd841a0487cp-1,0x1.17af5780c26d2p-1,"
        "-0x1.1657987b1a49ap-1,0x1.4642b67029291p-1,0x1.8145a1caf86b3p-1,0x1.4e2adb27fb98dp-1,"
        "-0x1.6979a90293dbfp-4").split(","), "rebuild", 300),
]


def test_tait_bryan_angles_near_a_half_turn_inherit_the_log(worker):
    checks.check_euler_defects(lib.snippet, CONVENTION,
                               lambda group, op, x: _adapter(worker, group, op, *x),
                               _programs_output, EULER_DEFECTS)
    for op, r_hex, _, _ in EULER_DEFECTS:  # the Log at the same R: the digits lost there
        R = hex_row(r_hex)
        assert normwise_eps(_adapter(worker, "SO3", "log", R),
                            evaluate("SO3", "log", [R], NOTE)) > 100, op
