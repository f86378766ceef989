"""The Eigen driver (verify/drivers/eigen) end to end through the worker protocol.

The binaries are built by `make drivers`; the fixture runs the driver's own Makefile (incremental,
so a no-op when they are built) and skips, saying why, only when the C++ toolchain or Eigen's
headers cannot be installed. Every expected number comes from the reference or is exact by
construction (a transpose, a bit pattern), never from the driver.
"""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
from pathlib import Path

import driver_checks as checks
import numpy as np
import pytest
from driver_checks import frame

from reference import euler
from reference.conventions import Convention
from reference.precise import evaluate
from verify import bounds, gate, metrics, runner
from verify.cli import main
from verify.drivers import eigen_targets
from verify.drivers.eigen_targets import VARIANTS, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
EIGEN_DIR = ROOT / "verify" / "drivers" / "eigen"
NAMES = tuple(VARIANTS)
CONVENTION = Convention(quaternion_order="xyzw", euler_range="first_in_0_pi",
                        euler_lock="first_zero")
SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
OFFERED = {
    *(("SO3", f"{way}_euler_{seq}") for seq in SEQUENCES for way in ("from", "to")),
    ("SO3", "exp"), ("SO3", "log"), ("SO3", "to_quaternion"), ("SO3", "from_quaternion"),
    ("SO3", "compose"), ("SO3", "inverse"), ("SO3", "act"),
    ("SO3", "from_axis_angle"), ("SO3", "to_axis_angle"),
    ("S3", "compose"), ("S3", "inverse"), ("S3", "act"), ("S3", "interpolate"),
    ("S3", "from_axis_angle"), ("S3", "to_axis_angle"),
    ("SE3", "compose"), ("SE3", "inverse"), ("SE3", "act"),
}


@pytest.fixture(scope="module")
def built():
    """The three Eigen binaries, built by their Makefile if needed."""
    proc = subprocess.run(["make", "-s", "-C", str(EIGEN_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        missing = [what for what, ok in (("a C++ compiler", shutil.which("g++")),
                                         ("Eigen's headers",
                                          Path("/usr/include/eigen3/Eigen/Geometry").is_file()))
                   if not ok]
        if missing:
            pytest.skip(f"the Eigen driver cannot be built here: {' and '.join(missing)} missing "
                        f"and not installable ({proc.stdout[-300:]}{proc.stderr[-300:]})")
        pytest.fail(f"make -C {EIGEN_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    # build records are read when the module is imported: again, now that the binaries exist
    importlib.reload(eigen_targets)
    return checks.built_drivers(NAMES)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("eigen-reference-cache")


# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_handshake_declares_the_target_its_build_and_its_ops(built, name):
    with WorkerClient.for_target(name) as client:
        info = client.info
        assert info.name == name
        assert info.version == client.worker["eigen"] == "3.4.0"
        assert info.convention == CONVENTION
        assert info.dtypes == ("float64", "float32")
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "c++"
        # what the report shows is what the binary says it was built with
        assert client.worker["flags"] == built[name].build["flags"]
        assert client.worker["compiler"] == built[name].build["compiler"]
        assert built[name].build["flags"].endswith(VARIANTS[name][0])
        assert ("DELIBERATELY BROKEN" in info.description) == (name == "eigen-broken")


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_match_what_the_driver_computes(built, name):
    assert [str(m) for m in check_conventions(name)] == []


def test_standard_run_has_outputs_for_every_offered_case(built, cache):
    run_ = checks.check_standard_run("eigen-O2", cache, OFFERED, ("float64", "float32"))
    skipped = {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped}
    assert not skipped & OFFERED


def test_inputs_reach_the_kernel_and_outputs_leave_bit_for_bit(built):
    """SO(3) inverse is a transpose: every bit pattern, NaN payloads and subnormals included,
    must come back moved, never converted, in both dtypes."""
    checks.check_so3_inverse_moves_every_bit_pattern("eigen-O2", seed=3, n=5)


@pytest.mark.parametrize("name", NAMES)
def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built, name):
    """Besides the common ones, calls of the three-input S3.interpolate without its t, and
    with sizes that promise a t the payload lacks."""
    q = np.array([[0.0, 0.0, 0.0, 1.0]])
    checks.check_malformed_calls(
        built[name].path, ("SO3", "jl", 3, "does not offer SO3.jl"),
        id_says="'id' must be an integer", ping_says="unknown message type 'ping'",
        extra=[(checks.call(9, "S3", "interpolate", "float64", [q, q]),
                "'sizes' = [4,4]; S3.interpolate takes [4,4,1]"),
               (checks.call(10, "S3", "interpolate", "float64", [q, q], sizes=[4, 4, 1]),
                "payload has 64 bytes; n = 1 points of sizes [4,4,1] in float64 need 72")])


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({name: built[name].path for name in NAMES}, data, says)


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(
        built["eigen-O2"].path, **checks.ODD_FIELDS)


def _verdict(name, cache, dtype="float64"):
    run_ = runner.run(name, budget="quick", groups=["SO3"], ops=["log"], dtypes=[dtype],
                      cache_dir=cache, progress=False)
    v = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {c.regime for c in v.failures}
    passed = {c.regime for c in v.checks if c.passed and c.kind == "bound"}
    return failed, passed - failed, run_


def test_gate_fails_the_broken_variant_near_pi_only_and_passes_eigen(built, cache, tmp_path,
                                                                     capsys):
    failed, passed, run_ = _verdict("eigen-broken", cache)
    assert "near_pi" in failed
    assert {"zero", "tiny", "small"} <= passed
    (cr,) = [c for c in run_.cases if c.result.summaries]
    worst = cr.result.reproducers["near_pi"]
    assert worst["errors_eps"]["normwise"] > 1e4
    failed, passed, _ = _verdict("eigen-O2", cache)
    assert {"zero", "tiny", "small", "medium", "near_pi"} <= passed
    # The CLI: the same verdicts as exit codes. Subnormal rotations are exempted here: there
    # Eigen's Log is one subnormal ulp off (test below), which the normwise metric inflates.
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('default = 4\n[bounds]\n"SO3.log.*.subnormal" = "inf"\n')
    args = ["--group", "SO3", "--op", "log", "--dtype", "float64", "--cache-dir", str(cache),
            "--config", str(cfg)]
    assert main(["gate", "eigen-broken", *args]) == 1
    out = capsys.readouterr().out
    assert "FAIL SO3.log.float64.near_pi:" in out
    assert "FAIL SO3.log.float64.small:" not in out
    assert main(["gate", "eigen-O2", *args]) == 0


def test_finding_so3_log_of_a_subnormal_rotation_is_one_subnormal_ulp_off(built):
    """Eigen's Quaternion(R) scales R − Rᵀ by 0.25 in the subnormal range, dropping low bits;
    the reference (correctly rounded) differs from the driver by one unit of 2⁻¹⁰⁷⁴."""
    tiny = 2.0**-1074
    R = np.array([[1.0, 0x2a21 * tiny, 0xaae * tiny, -0x2a21 * tiny, 1.0, 0x8c8 * tiny,
                   -0xaae * tiny, -0x8c8 * tiny, 1.0]])
    want = evaluate("SO3", "log", [R], CONVENTION, dtype="float64").rounded
    with WorkerClient.for_target("eigen-O2") as client:
        got = client.call("SO3", "log", [R], "float64").output
    off = np.abs(got - want) / tiny
    assert off.max() == 1.0 and np.count_nonzero(off) == 1


@pytest.mark.parametrize("dtype, a", [("float32", 2.0**-64), ("float32", 2.0**-124),
                                      ("float64", 2.0**-1030)])
def test_finding_fast_math_zeroes_so3_log_of_tiny_rotations(built, dtype, a):
    """A rotation about z by θ = 2a: the -O3 -ffast-math build returns Log = 0.
    float32, θ below about 1e-19 (normal floats throughout): g++ reassociates the last
    component of Eigen's angle · (v / ‖v‖) so that a product of two θ-sized numbers underflows
    and is flushed to zero. float64, subnormal entries: fast-math's start-up code sets
    flush-to-zero and denormals-are-zero, so the entries are read as 0. The -O2 build returns
    the correctly rounded reference value in both cases."""
    R = np.array([[1.0, a, 0.0, -a, 1.0, 0.0, 0.0, 0.0, 1.0]], dtype=dtype)
    want = evaluate("SO3", "log", [R], CONVENTION, dtype=dtype).rounded
    assert want[0, 2] != 0
    with WorkerClient.for_target("eigen-O2") as client:
        assert client.call("SO3", "log", [R], dtype).output.tolist() == want.tolist()
    with WorkerClient.for_target("eigen-O3-fastmath") as client:
        fast = client.call("SO3", "log", [R], dtype).output
    assert np.all(fast == 0)


def _near_pi_rotation():
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    return evaluate("SO3", "exp", [(np.pi - 1e-9) * axis[None, :]], CONVENTION,
                    dtype="float64").rounded


def _tiny_rotation_float32():
    a = 2.0**-64
    return np.array([[1.0, a, 0.0, -a, 1.0, 0.0, 0.0, 0.0, 1.0]], dtype="float32")


def _compile_and_run(tmp_path, source: str, flags: list[str]) -> list[str]:
    """The snippet ``source`` compiled with ``flags`` against Debian's Eigen and run: what it
    prints, split on whitespace."""
    (tmp_path / "repro.cpp").write_text(source)
    subprocess.run(["g++", *flags, "-I/usr/include/eigen3", "repro.cpp", "-o", "repro"],
                   cwd=tmp_path, check=True, timeout=300)
    return subprocess.run([str(tmp_path / "repro")], capture_output=True, text=True,
                          check=True, timeout=30).stdout.split()


@pytest.mark.parametrize("name, dtype, make_input", [
    ("eigen-broken", "float64", _near_pi_rotation),
    ("eigen-O3-fastmath", "float32", _tiny_rotation_float32),
])
def test_snippet_reproduces_the_drivers_wrong_output(built, tmp_path, name, dtype, make_input):
    """The reproducer of each finding in SO(3) Log, compiled with the target's flags and run,
    prints what the driver returned, bit for bit, and that is far from the reference."""
    R = make_input()
    with WorkerClient.for_target(name) as client:
        got = client.call("SO3", "log", [R], dtype).output[0]
    source = snippet(name, "SO3", "log", dtype, [[float(v).hex() for v in R[0]]])
    flags = built[name].build["flags"].replace("-DLIEVERIFY_BROKEN", "").split()
    printed = _compile_and_run(tmp_path, source, flags)
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()
    want = evaluate("SO3", "log", [R], CONVENTION, dtype=dtype).rounded[0]
    assert np.linalg.norm(got - want) / np.linalg.norm(want) > 1e-7


def _nearby_quaternions(angles, t, dtype="float64"):
    """q0 and q1 = q0 ⊕ δ (the reference's, rounded) with |δ| = ``angles``, and t."""
    q0 = evaluate("S3", "exp", [np.array([[0.3, -0.5, 0.4]] * len(angles))], CONVENTION,
                  dtype=dtype).rounded
    delta = np.outer(angles, [2.0, 1.0, -2.0]) / 3.0
    q1 = evaluate("S3", "rplus", [q0, delta], CONVENTION, dtype=dtype).rounded
    return q0, q1, np.asarray(t, dtype=dtype).reshape(-1, 1)


def test_s3_interpolate_is_slerp_along_the_shorter_arc_and_accurate_for_nearby_quaternions(
        built):
    """Eigen 3.4's Quaternion::slerp negates q1's weight when q0·q1 < 0, so q1 and −q1 give
    the same result, the shorter arc (the catalogue's interpolate, not its slerp). It takes
    the weights 1 − t, t (an unnormalised chord) only where |q0·q1| >= 1 − epsilon() (the
    angle between the quaternions below about 2e-8 in double), where the chord is off the arc
    by t(1 − t)Ω²/2, under an eps; elsewhere Ω = acos|q0·q1| loses accuracy for small Ω, but
    the weights sin((1 − t)Ω)/sin Ω and sin(tΩ)/sin Ω do not depend on it to first order. At
    |δ| = 2e-6, where a switch at 1 − dummy_precision (1e-12) would give about 500 eps, and at
    2e-9 (the chord), for t inside and outside [0, 1], it is within a few eps."""
    t = [0.5, 0.25, -1.0, 2.0] * 2
    q0, q1, t = _nearby_quaternions([2e-6] * 4 + [2e-9] * 4, t)
    for other in (q1, -q1):
        want = evaluate("S3", "interpolate", [q0, other, t], CONVENTION,
                        dtype="float64").rounded
        with WorkerClient.for_target("eigen-O2") as client:
            got = client.call("S3", "interpolate", [q0, other, t], "float64").output
        errs = np.linalg.norm(got - want, axis=1) / 2.0**-52
        assert errs.max() < 4


@pytest.mark.parametrize("dtype, angle, t", [("float64", 2e-9, 0.3), ("float32", 1e-2, 2.0)])
def test_snippet_reproduces_s3_interpolate_bit_for_bit(built, tmp_path, dtype, angle, t):
    """The three-input reproducer (q0, q1, t), in the chord branch and in the sine one."""
    q0, q1, tt = _nearby_quaternions([angle], [t], dtype)
    with WorkerClient.for_target("eigen-O2") as client:
        got = client.call("S3", "interpolate", [q0, q1, tt], dtype).output[0]
    source = snippet("eigen-O2", "S3", "interpolate", dtype,
                     [[float(v).hex() for v in a[0]] for a in (q0, q1, tt)])
    printed = _compile_and_run(tmp_path, source, built["eigen-O2"].build["flags"].split())
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()


_EPS = np.finfo(float).eps


def _eigen(group, op, inputs, dtype="float64", name="eigen-O2"):
    with WorkerClient.for_target(name) as client:
        res = client.call(group, op, inputs, dtype)
    assert res.ok, res.failure
    return res.output


def test_axis_angle_is_the_principal_one_and_accurate(built):
    """AngleAxis(angle, axis) takes the unit axis as given: toRotationMatrix() and
    Quaternion(aa) are within a few eps for angles of any sign and size. AngleAxis(q) gives
    θ = 2 atan2(‖v‖, |w|) ∈ [0, π] and the axis of the w ≥ 0 representative (−q gives the same
    [u, θ]), (eₓ, 0) at the identity; AngleAxis(R) goes through Quaternion(R)."""
    axes = np.array([[1.0, 2.0, -2.0], [0.0, 0.6, 0.8], [-0.48, 0.6, 0.64]]) / [[3.0], [1], [1]]
    angles = np.array([[0.7], [-4.0], [1e3]])
    for group in ("SO3", "S3"):
        want = evaluate(group, "from_axis_angle", [axes, angles], CONVENTION).rounded
        got = _eigen(group, "from_axis_angle", [axes, angles])
        if group == "S3":  # ±q: the same rotation
            got = got * np.sign(np.sum(got * want, axis=1, keepdims=True))
        assert np.max(np.linalg.norm(got - want, axis=1)) < 16 * _EPS
    phi = np.array([[0.3, -0.4, 1.2], [2.0, 1.0, -2.0], [0.0, 0.0, 0.0]])
    q = evaluate("S3", "exp", [phi], CONVENTION).rounded
    want = evaluate("S3", "to_axis_angle", [q], CONVENTION).rounded
    got = _eigen("S3", "to_axis_angle", [q])
    assert np.array_equal(_eigen("S3", "to_axis_angle", [-q]), got)
    assert got[2].tolist() == [1.0, 0.0, 0.0, 0.0] and want[2, 3] == 0
    assert np.max(np.linalg.norm(got[:2] - want[:2], axis=1)) < 4 * _EPS
    R = evaluate("SO3", "exp", [phi[:2]], CONVENTION).rounded
    want = evaluate("SO3", "to_axis_angle", [R], CONVENTION).rounded
    assert np.max(np.linalg.norm(_eigen("SO3", "to_axis_angle", [R]) - want, axis=1)) < 8 * _EPS


# ----------------------------------------------------------------------------------------------
# Euler angles: eulerAngles(a0, a1, a2) and the AngleAxis product


def test_euler_angles_pass_the_gate_in_every_regime(built, cache):
    """eulerAngles has no lock branch (β = atan2 of an entry and a hypot, α = atan2 of two
    entries folded into [0, π], γ from α): its rotation is within 2 eps (rebuilt) in every
    regime, the lock included; the AngleAxis product (a quaternion product, then its matrix)
    within 4 eps, the outside_range angles included; in both builds. Its outputs lie in its
    documented [0:π]×[−π:π]×[−π:π], not the principal ranges (a Tait–Bryan β past ±π/2 where
    α was folded by π)."""
    for name in ("eigen-O2", "eigen-O3-fastmath"):
        for ops, bound in ((("to_euler_zyx", "to_euler_xzx"), 2.02),
                           (("from_euler_yzx", "from_euler_zyz"), 4.5)):
            run_ = runner.run(name, budget="quick", groups=["SO3"], ops=list(ops),
                              dtypes=["float64"], n=48, cache_dir=cache, progress=False)
            verdict = gate.judge(run_.results, bounds.Bounds(default=bound))
            assert verdict.failures == []
            regimes = {c.regime for c in verdict.checks if c.kind == "bound"}
            assert {"generic", "near_lock", "at_lock", "near_identity"} <= regimes
    R = evaluate("SO3", "from_euler_zyx", [np.array([[-2.5, 0.4, 1.0], [1.0, -0.3, -2.0]])],
                 CONVENTION).rounded
    got = _eigen("SO3", "to_euler_zyx", [R])
    assert np.all((got[:, 0] >= 0) & (got[:, 0] <= np.pi))
    assert abs(got[0, 1]) > np.pi / 2  # α = −2.5 + π, β = π − 0.4: outside the principal range
    ref = evaluate("SO3", "to_euler_zyx", [R], CONVENTION)
    assert metrics.rebuild_errors("to_euler_zyx", got, ref.hi, ref.lo, "float64").max() < 2


def _at_lock(seq, alpha=0.7, gamma=-0.4):
    """R_i(α) R_j(β) R_k(γ) at the lock β (the first of the sequence's), rounded and put
    exactly on it (its lock entries 0 and ±1), as the sampler's at_lock points are."""
    s = euler.sequence(seq)
    R = evaluate("SO3", f"from_euler_{seq}", [np.array([[alpha, s.locks[0], gamma]])],
                 CONVENTION).rounded
    zeros, (a, b) = euler.lock_entries(s)
    for i, j in zeros:
        R[0, 3 * i + j] = 0.0
    R[0, 3 * a + b] = np.sign(R[0, 3 * a + b])
    return R, zeros


@pytest.mark.parametrize("seq, entry", [("zyx", (0, 0)), ("yxz", (2, 2)), ("zyz", (0, 2))])
def test_finding_euler_angles_at_the_lock_alpha_is_pi_where_a_zero_is_negative(built, seq,
                                                                               entry):
    """Exactly at the lock eulerAngles takes α = atan2 of two lock entries, both zero: with
    +0 (as the sampler's lock has them) α = 0, the declared first_zero; where one of them is
    −0 (what a product such as Rz(α)·Ry(β) can leave there) the odd sequences (zyx, yxz, zyz,
    ...) get atan2(+0, −0) = π and keep it, so the same rotation comes back as α = π: still the
    rotation (within an eps of the reference's), but not the choice at the lock."""
    R, zeros = _at_lock(seq)
    assert entry in zeros
    ref = evaluate("SO3", f"to_euler_{seq}", [R], CONVENTION)
    assert ref.hi[0, 2] == 0  # the reference's γ = 0 there
    plus = _eigen("SO3", f"to_euler_{seq}", [R])
    minus_R = R.copy()
    minus_R[0, 3 * entry[0] + entry[1]] = -0.0
    minus = _eigen("SO3", f"to_euler_{seq}", [minus_R])
    assert plus[0, 0] == 0 and minus[0, 0] == np.float64(np.pi)
    for got in (plus, minus):
        assert metrics.rebuild_errors(f"to_euler_{seq}", got, ref.hi, ref.lo, "float64")[0] < 2
    errors = metrics.measure("SO3", f"to_euler_{seq}", np.vstack([plus, minus]),
                             np.vstack([ref.hi] * 2), np.vstack([ref.lo] * 2),
                             dtype="float64", convention=CONVENTION)
    assert list(errors.failure) == [metrics.Failure.OK, metrics.Failure.LOCK_CHOICE]


def _zyx_lock_with_minus_zero():
    R, _ = _at_lock("zyx")
    R[0, 0] = -0.0
    return R


@pytest.mark.parametrize("name, op, dtype, make_input", [
    ("eigen-O2", "to_euler_zyx", "float64", _zyx_lock_with_minus_zero),
    ("eigen-O3-fastmath", "from_euler_zxz", "float32",
     lambda: np.array([[2.5, np.pi - 1e-3, -7.0]], "float32")),
])
def test_snippet_reproduces_the_euler_ops_bit_for_bit(built, tmp_path, name, op, dtype,
                                                       make_input):
    """The reproducers of the lock finding (−0 in R00 at zyx's lock: α = π) and of a
    from_euler near the proper sequence's lock, angles outside the ranges, under fast-math."""
    x = make_input()
    got = _eigen("SO3", op, [x], dtype, name=name)[0]
    source = snippet(name, "SO3", op, dtype, [[float(v).hex() for v in x[0]]])
    printed = _compile_and_run(tmp_path, source, built[name].build["flags"].split())
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()
    if op == "to_euler_zyx":
        assert got[0] == np.float64(np.pi)


_SUBNORMAL_R = np.array([[1.0, 0x2a21 * 2.0**-1074, 0xaae * 2.0**-1074, -0x2a21 * 2.0**-1074,
                          1.0, 0x8c8 * 2.0**-1074, -0xaae * 2.0**-1074, -0x8c8 * 2.0**-1074,
                          1.0]])
_SUBNORMAL_Q = np.array([[float.fromhex(h) for h in (
    "-0x0.00006c483123fp-1022", "0x0.0000a43163333p-1022", "0x0.0001054e4b8dfp-1022",
    "0x1.0000000000000p+0")]])


def test_finding_to_axis_angle_of_subnormal_rotations_loses_the_axis_digits(built):
    """A rotation by a subnormal angle: AngleAxis normalises the quaternion's vector part v
    by its norm, itself subnormal (stableNorm, since the squares underflow), so the unit axis
    keeps only as many digits as ‖v‖ has: for R (v = 0.25·(R − Rᵀ)^∨, one entry rounded by
    half a subnormal ulp, ‖v‖ ≈ 6000 ulps) the axis is off by about 3e-5 relative (1e11 eps),
    for q (‖v‖ ≈ 2⁻¹⁰³⁹, 35 bits) by thousands of eps, where the axis is exact (the reference's,
    from the exact inputs). The angle, 2‖v‖, is within a subnormal ulp or two."""
    tiny = 2.0**-1074
    for group, x, at_least in (("SO3", _SUBNORMAL_R, 1e-5), ("S3", _SUBNORMAL_Q, 1e3 * _EPS)):
        want = evaluate(group, "to_axis_angle", [x], CONVENTION, dtype="float64").rounded
        got = _eigen(group, "to_axis_angle", [x])
        assert np.linalg.norm(got[0, :3] - want[0, :3]) > at_least
        assert 0 < want[0, 3] < 2.0**-1022 and abs(got[0, 3] - want[0, 3]) <= 2 * tiny


def test_finding_fast_math_reads_subnormal_rotations_as_the_identity_in_to_axis_angle(built):
    """The -O3 -ffast-math build runs with denormals-are-zero: the subnormal entries of R
    and q are read as 0, the vector part is 0 and AngleAxis gives (eₓ, 0), no rotation, where
    the reference's angle is a (subnormal) nonzero number about another axis."""
    for group, x in (("SO3", _SUBNORMAL_R), ("S3", _SUBNORMAL_Q)):
        want = evaluate(group, "to_axis_angle", [x], CONVENTION, dtype="float64").rounded
        assert want[0, 3] > 0 and abs(want[0, 0]) < 0.5
        got = _eigen(group, "to_axis_angle", [x], name="eigen-O3-fastmath")
        assert got.tolist() == [[1.0, 0.0, 0.0, 0.0]]


@pytest.mark.parametrize("group, op, dtype, inputs", [
    ("SO3", "to_axis_angle", "float64", [_SUBNORMAL_R]),
    ("S3", "from_axis_angle", "float32", [np.array([[0.0, 0.6, 0.8]], "float32"),
                                          np.array([[-4.0]], "float32")]),
])
def test_snippet_reproduces_the_axis_angle_ops_bit_for_bit(built, tmp_path, group, op, dtype,
                                                           inputs):
    """The reproducer of the subnormal-axis finding, and of the two-input from_axis_angle."""
    got = _eigen(group, op, inputs, dtype)[0]
    source = snippet("eigen-O2", group, op, dtype, [[float(v).hex() for v in a[0]]
                                                    for a in inputs])
    printed = _compile_and_run(tmp_path, source, built["eigen-O2"].build["flags"].split())
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()


@pytest.mark.parametrize("group, op", sorted(OFFERED))
def test_snippet_has_one_exact_literal_per_input_value(group, op):
    from reference import ops as catalogue

    sizes = catalogue.input_sizes(group, op, CONVENTION)
    values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
              for k, s in enumerate(sizes)]
    source = snippet("eigen-O3-fastmath", group, op, "float64", [[v.hex() for v in vs]
                                                                 for vs in values])
    assert "-O3 -ffast-math" in source and "using T = double;" in source
    for vs in values:
        assert ", ".join(v.hex() for v in vs) in source
    with pytest.raises(KeyError, match="does not offer SO3.jl"):
        snippet("eigen-O2", "SO3", "jl", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="takes"):
        snippet("eigen-O2", group, op, "float64", [])


def test_build_is_incremental_and_its_records_are_the_binaries_own(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(EIGEN_DIR)], capture_output=True,
                          timeout=60).returncode == 0
    for name in NAMES:
        record = json.loads((built[name].path.parent / f"{name}.json").read_text())
        assert record["flags"] == built[name].build["flags"]
        assert record["eigen"] == "3.4.0"
