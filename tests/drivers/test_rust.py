"""The Rust drivers (verify/drivers/rust: sophus-rs, nalgebra and glam) end to end through the
worker protocol.

The binaries are built by `make drivers`; the fixture runs the package's own Makefile
(incremental: a no-op when they are built) and skips, saying why, only when no Rust toolchain is
there (Debian's rustc is too old for these crates, so there is nothing to install). Every
expected number comes from the reference or is exact by construction (a negation, a transpose,
a bit pattern), never from the driver.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import driver_checks as checks
import numpy as np
import pytest
from driver_checks import call, frame, session

from reference import euler
from reference import ops as catalogue
from reference.conventions import Convention
from reference.precise import condition_numbers, evaluate
from verify import bounds, gate, metrics, runner
from verify.drivers import drivers
from verify.drivers.rust_targets import ops_of, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
RUST_DIR = ROOT / "verify" / "drivers" / "rust"
NAMES = ("sophus-rs", "nalgebra", "glam")
CRATES = {"sophus-rs": "sophus_lie", "nalgebra": "nalgebra", "glam": "glam"}
CONVENTIONS = {
    "sophus-rs": Convention(tangent_order="phi_rho", quaternion_order="wxyz",
                            rotation_form="quaternion"),
    "nalgebra": Convention(quaternion_order="xyzw", sim3_matrix="sR_t_1",
                           rotation_form="quaternion", euler_lock="first_zero"),
    "glam": Convention(quaternion_order="xyzw"),
}
SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
_COMMON = ("exp", "log", "jl", "jr", "jl_inv", "jr_inv", "adjoint", "compose", "inverse", "act")
OFFERED = {
    "sophus-rs": {(g, o) for g in ("SO2", "SE2", "SO3", "SE3")
                  for o in (*_COMMON, "interpolate", "lplus", "rminus")}
    | {("SO3", "to_quaternion"), ("SO3", "from_quaternion"), ("SE3", "V"), ("SE3", "V_inv"),
       ("S3", "log"), ("S3", "adjoint"), ("S3", "act")},
    "nalgebra": {("SO2", o) for o in ("exp", "log", "compose", "inverse", "act", "interpolate")}
    | {(g, o) for g in ("SE2", "SE3", "Sim3") for o in ("compose", "inverse", "act")}
    | {("SO3", o) for o in ("exp", "log", "compose", "inverse", "act", "to_quaternion",
                            "from_quaternion", "interpolate", "from_axis_angle",
                            "to_axis_angle")}
    | {("S3", o) for o in ("exp", "log", "compose", "inverse", "act", "interpolate", "slerp",
                           "from_axis_angle", "to_axis_angle")}
    | {("SO3", "from_euler_zyx")} | {("SO3", f"to_euler_{s}") for s in SEQUENCES[:6]},
    "glam": {("S3", o) for o in ("exp", "log", "compose", "inverse", "act", "interpolate",
                                 "slerp", "from_axis_angle")}
    | {("SO3", o) for o in ("to_quaternion", "from_quaternion", "compose", "inverse", "act",
                            "from_axis_angle")}
    | {("SO3", f"from_euler_{s}") for s in SEQUENCES}
    | {("SO3", f"to_euler_{s}") for s in SEQUENCES if s not in ("xyx", "yzy", "zxz")},
}
DTYPES = {"sophus-rs": ("float64",), "nalgebra": ("float64", "float32"),
          "glam": ("float64", "float32")}


def _cargo() -> str | None:
    found = shutil.which("cargo")
    home = Path.home() / ".cargo" / "bin" / "cargo"
    return found or (str(home) if home.is_file() else None)


@pytest.fixture(scope="module")
def built():
    """The two Rust binaries, built by their Makefile if needed."""
    if _cargo() is None:
        pytest.skip("the Rust drivers cannot be built here: no cargo on PATH or in "
                    "~/.cargo/bin (rustup's Rust >= 1.89 is needed; Debian's is too old)")
    proc = subprocess.run(["make", "-s", "-C", str(RUST_DIR)], capture_output=True, text=True,
                          timeout=1800)
    if proc.returncode != 0:
        pytest.fail(f"make -C {RUST_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return checks.built_drivers(NAMES)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("rust-reference-cache")


def _locked(crate: str) -> list[str]:
    """The versions of ``crate`` that Cargo.lock pins (read here, not from the binaries)."""
    text = (RUST_DIR / "Cargo.lock").read_text()
    return re.findall(rf'name = "{crate}"\nversion = "([^"]+)"', text)


def _own(crate: str) -> str:
    """The version of ``crate`` the package itself depends on, from its dependency list in
    Cargo.lock ("glam 0.34.4" there, as the lock also holds the glams nalgebra converts to)."""
    text = (RUST_DIR / "Cargo.lock").read_text()
    block = text.split('name = "lieverify-rust-drivers"\n', 1)[1].split("\n\n", 1)[0]
    named = re.search(rf'"{crate}(?: ([^"]+))?"', block)
    assert named, f"{crate} is not a dependency of the package"
    return named.group(1) or _locked(crate)[-1]


def _reference(group, op, inputs, name, dtype="float64"):
    return evaluate(group, op, inputs, CONVENTIONS[name], dtype=dtype).rounded


def _relerr(got, want):
    return float(np.linalg.norm(got - want) / np.linalg.norm(want))


# ----------------------------------------------------------------------------------------------
# The handshake, the conventions, a standard run

@pytest.mark.parametrize("name", NAMES)
def test_handshake_declares_the_target_its_build_and_its_ops(built, name):
    crate = CRATES[name]
    with WorkerClient.for_target(name) as client:
        info = client.info
        assert info.name == name
        assert info.version == _own(crate)
        assert info.convention == CONVENTIONS[name]
        assert info.dtypes == DTYPES[name]
        assert set(info.ops) == OFFERED[name]
        assert client.worker["language"] == "rust"
        assert client.worker["glibc"]
        # what the report shows is what the binary says it was built with
        for key in ("rustc", "crates", "profile"):
            assert client.worker[key] == built[name].build[key]
    rustc = subprocess.run([str(Path(_cargo()).with_name("rustc")), "--version"],
                           capture_output=True, text=True, check=True).stdout.strip()
    assert built[name].build["rustc"] == rustc
    assert f"{crate} {_own(crate)}" in built[name].build["crates"]
    assert "opt-level=3" in built[name].build["profile"]


def test_snippets_cover_exactly_the_offered_ops():
    for name in NAMES:
        assert set(ops_of(name)) == OFFERED[name]


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_match_what_the_driver_computes(built, name):
    assert [str(m) for m in check_conventions(name)] == []


@pytest.mark.parametrize("name", NAMES)
def test_standard_run_has_outputs_for_every_offered_case(built, cache, name):
    run_ = checks.check_standard_run(name, cache, OFFERED[name], DTYPES[name])
    skipped = {(c.case.group, c.case.op, c.case.dtype): c.result.skipped for c in run_.cases
               if c.result.skipped}
    for (group, op, dtype), why in skipped.items():
        if (group, op) in OFFERED[name]:
            assert dtype not in DTYPES[name] and why == f"{dtype} not supported"
        else:
            assert why == "not offered by the target"


# ----------------------------------------------------------------------------------------------
# Transport: inputs reach the crate and outputs leave it bit for bit

@pytest.mark.parametrize("name", ["nalgebra", "glam"])
def test_so3_inverse_moves_every_bit_pattern_unchanged(built, name):
    """Rotation3::inverse and glam's Mat3::transpose are transposes: every bit pattern, NaN
    payloads and subnormals included, must come back moved, never converted, in both dtypes
    (for glam this also checks the row-major ↔ column-major copies)."""
    checks.check_so3_inverse_moves_every_bit_pattern(name, seed=5, n=6)


def test_glam_quaternion_inverse_flips_exactly_the_vector_sign_bits(built):
    """glam's inverse is the conjugate (−x, −y, −z, w) (an XOR of the sign bits in the SSE2
    Quat): from any bit patterns, NaN payloads and subnormals included, the driver must return
    the same bits with the sign bits of x, y, z flipped, in both dtypes."""
    rng = np.random.default_rng(11)
    for dtype, uint, sign in (("float64", np.uint64, 1 << 63), ("float32", np.uint32, 1 << 31)):
        bits = rng.integers(0, np.iinfo(uint).max, size=(6, 4), dtype=uint, endpoint=True)
        nan = 0x7FF0000000000001 if uint is np.uint64 else 0x7F800001
        bits[0] = np.array([1, nan, 0, nan], dtype=uint)
        with WorkerClient.for_target("glam") as client:
            res = client.call("S3", "inverse", [bits.view(dtype)], dtype)
        assert res.ok, res.failure
        want = bits.copy()
        want[:, :3] ^= uint(sign)
        assert np.array_equal(res.output.view(uint), want)


def test_sophus_so2_inverse_negates_exactly(built):
    """Rotation2 inverse is the conjugate (c, −s): from a unit complex number's matrix the
    driver must return [c, s; −s, c] with the very same bits, subnormal sines included."""
    theta = np.array([0.3, -2.0, 3.0, 1e-310, 2.0**-1074, np.pi])
    c, s = np.cos(theta), np.sin(theta)
    X = np.stack([c, -s, s, c], axis=1)
    with WorkerClient.for_target("sophus-rs") as client:
        res = client.call("SO2", "inverse", [X])
    assert res.ok, res.failure
    want = np.stack([c, s, -s, c], axis=1)
    assert res.output.view(np.uint64).tolist() == want.view(np.uint64).tolist()


def test_a_point_the_crate_refuses_is_nan_and_the_others_are_answered(built):
    """sophus' from_params asserts a unit norm: that panic is caught per point, the point's
    output is NaN (a failure for the harness) and the rest of the batch is computed."""
    good = _reference("SO2", "exp", [np.array([[0.5]])], "sophus-rs")
    bad = np.array([[2.0, 0.0, 0.0, 2.0]])  # 2·I: not a rotation
    status, replies, stderr = session(
        built["sophus-rs"].path, call(1, "SO2", "log", "float64", [np.vstack([good, bad])]))
    assert status == 0
    (header, payload), = replies[1:]
    out = np.frombuffer(payload, "<f8")
    assert header["type"] == "result" and out.shape == (2,)
    assert abs(out[0] - 0.5) <= 2 * np.finfo(float).eps and np.isnan(out[1])
    assert "SO2.log: point 1 refused, output NaN: panicked: Invalid parameters" in stderr


# ----------------------------------------------------------------------------------------------
# Malformed input: clear errors, fatal messages, clean exits

@pytest.mark.parametrize("name", NAMES)
def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built, name):
    R = np.eye(3).reshape(1, 9)
    header = checks.check_malformed_calls(
        built[name].path, ("Sim3", "exp", 7, f"target '{name}' does not offer Sim3.exp"),
        id_says="'id' must be an integer, got \"three\"",
        ping_says="unknown message type \"ping\"",
        extra=[(call(9, "SO3", "inverse", "float64", [R], sizes=[9.0]), "'sizes' = [9.0]")])
    assert isinstance(header["seconds"], float)


def test_float32_is_refused_by_the_f64_only_crate(built):
    status, replies, _ = session(
        built["sophus-rs"].path, call(1, "SO3", "exp", "float32", [np.zeros((1, 3))]))
    assert status == 0
    (header, _), = replies[1:]
    assert header["kind"] == "unsupported"
    assert "does not support float32 (supports float64)" in header["message"]


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (b"definitely not a frame", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", (1 << 20) + 1), "header length 1048577 outside"),
    (frame(b'{"type": "\xff", "nbytes": 0}'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "nbytes": -1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 99999999999}'), "more than the 1073741824 accepted"),
    (b"LVWP\x10\x00", "stream ended after 6 of 8 bytes"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({name: built[name].path for name in NAMES}, data, says)


def test_unknown_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    for name in NAMES:
        checks.check_unknown_fields_and_end_of_input(built[name].path, **checks.ODD_FIELDS)


def test_command_line_build_info_and_usage(built):
    for name in NAMES:
        checks.check_build_info_and_usage(built[name].path, name)


def test_build_is_incremental(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(RUST_DIR)], capture_output=True,
                          timeout=60).returncode == 0


# ----------------------------------------------------------------------------------------------
# Findings, against the reference

def _nalgebra(group, op, inputs, dtype="float64"):
    with WorkerClient.for_target("nalgebra") as client:
        res = client.call(group, op, inputs, dtype)
    assert res.ok, res.failure
    return res.output


@pytest.mark.parametrize("dtype, theta", [("float64", 1e-8), ("float64", 1e-12),
                                          ("float32", 1e-4), ("float32", 2.0**-40)])
def test_finding_nalgebra_rotation3_scaled_axis_is_zero_for_small_angles(built, dtype, theta):
    """Rotation3::scaled_axis takes the angle as acos((tr R − 1)/2): below θ ≈ 2e-8 (f64) or
    4e-4 (f32) the argument rounds to 1, acos gives 0 and the Log of a rotation by θ is the
    zero vector, a relative error of 1."""
    phi = np.array([[0.0, 0.0, theta]], dtype=dtype)
    R = _reference("SO3", "exp", [phi], "nalgebra", dtype)
    want = _reference("SO3", "log", [R], "nalgebra", dtype)
    assert want[0, 2] > 0
    got = _nalgebra("SO3", "log", [R], dtype)
    assert np.all(got == 0)


def test_finding_nalgebra_rotation3_scaled_axis_loses_digits_near_pi(built):
    """Near π the axis comes from R − Rᵀ, whose entries are 2 sin θ·u, and the angle from acos
    near −1: at θ = π − 1e-9 half the digits are gone (the reference's Log is well conditioned
    there: θ = atan2 of the skew part's norm and the trace)."""
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    R = _reference("SO3", "exp", [(np.pi - 1e-9) * axis[None, :]], "nalgebra")
    want = _reference("SO3", "log", [R], "nalgebra")
    got = _nalgebra("SO3", "log", [R])
    assert _relerr(got, want) > 1e-9


def test_finding_nalgebra_rotation3_scaled_axis_of_a_half_turn_is_zero(built):
    """A rotation by exactly π about z (an exact matrix): R − Rᵀ = 0, the axis is None and
    scaled_axis returns 0 instead of (0, 0, ±π)."""
    R = np.array([[-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]])
    want = _reference("SO3", "log", [R], "nalgebra")
    assert abs(abs(want[0, 2]) - np.pi) < 1e-15 and want[0, 0] == want[0, 1] == 0
    assert np.all(_nalgebra("SO3", "log", [R]) == 0)


def test_finding_nalgebra_rotation3_scaled_axis_acos_costs_thousands_of_eps(built):
    """Even at θ = 0.01 the acos route loses about 1e3 eps (the careful route is ≤ 1 eps)."""
    phi = np.array([[0.006, -0.008, 0.0]])
    R = _reference("SO3", "exp", [phi], "nalgebra")
    want = _reference("SO3", "log", [R], "nalgebra")
    got = _nalgebra("SO3", "log", [R])
    assert _relerr(got, want) > 100 * np.finfo(float).eps


@pytest.mark.parametrize("dtype, v", [("float64", 1e-170), ("float64", 1e-300),
                                      ("float32", 1e-24), ("float32", 1e-30)])
def test_finding_nalgebra_unit_quaternion_scaled_axis_underflows_to_zero(built, dtype, v):
    """UnitQuaternion::scaled_axis normalises the vector part with a norm that squares it: for
    |v| below about 1.5e-162 (f64) or 2.6e-23 (f32) the squares underflow to 0, the axis is
    None and the Log is 0, though 2v is exactly representable."""
    q = np.array([[v, -v, 0.0, 1.0]], dtype=dtype)  # (x, y, z, w)
    want = _reference("S3", "log", [q], "nalgebra", dtype)
    assert want[0, 0] != 0
    got = _nalgebra("S3", "log", [q], dtype)
    assert np.all(got == 0)


def _glam(group, op, inputs, dtype="float64"):
    with WorkerClient.for_target("glam") as client:
        res = client.call(group, op, inputs, dtype)
    assert res.ok, res.failure
    return res.output


@pytest.mark.parametrize("dtype, v", [("float64", 5e-9), ("float64", 1e-15),
                                      ("float32", 5e-9), ("float32", 1e-20)])
def test_finding_glam_to_scaled_axis_is_zero_below_a_vector_part_of_1e_8(built, dtype, v):
    """Quat/DQuat::to_scaled_axis goes through to_axis_angle, which returns (X, 0) when
    |v| < 1e-8 (one EPSILON for both f32 and f64): the Log of a rotation by any θ < 2e-8 is
    the zero vector, a relative error of 1, though 2v/w is the answer to the last bit."""
    q = np.array([[v, -v, 0.0, 1.0]], dtype=dtype)  # (x, y, z, w); |v| = 1.41 v < 1e-8
    want = _reference("S3", "log", [q], "glam", dtype)
    assert want[0, 0] > 0 and want[0, 1] < 0
    assert np.all(_glam("S3", "log", [q], dtype) == 0)


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_glam_to_scaled_axis_is_accurate_just_above_its_switch(built, dtype):
    """Just above |v| = 1e-8 the atan2 route is right to an eps or so: the switch, not the
    formula, is what loses the small rotations."""
    q = np.array([[2e-8, -2e-8, 1e-8, 1.0]], dtype=dtype)
    want = _reference("S3", "log", [q], "glam", dtype)
    got = _glam("S3", "log", [q], dtype)
    assert _relerr(got.astype(float), want.astype(float)) < 4 * np.finfo(dtype).eps


@pytest.mark.parametrize("dtype, tol", [("float64", 1e-14), ("float32", 1e-5)])
def test_finding_glam_to_scaled_axis_is_not_the_principal_log_for_w_below_0(built, dtype, tol):
    """to_scaled_axis takes the angle 2 atan2(|v|, w) with the sign of w as it comes, so for a
    quaternion with w < 0 (−q for q = Exp(φ), the same rotation) it returns φ − 2πφ/θ, of
    length 2π − θ > π: a valid Log, but not the principal one (‖φ‖ ≤ π, the catalogue's w ≥ 0
    representative); the gate counts such outputs as non-principal."""
    phi = np.array([[0.3, -0.4, 1.2]])  # θ = 1.3
    q = -_reference("S3", "exp", [phi], "glam")  # w = −cos(0.65) < 0
    q = q.astype(dtype)
    want = _reference("S3", "log", [q], "glam", dtype).astype(float)
    theta = np.linalg.norm(want)
    assert abs(theta - 1.3) < 1e-5 and q[0, 3] < 0
    got = _glam("S3", "log", [q], dtype).astype(float)
    assert np.linalg.norm(got) > np.pi
    assert _relerr(got, want * (1 - 2 * np.pi / theta)) < tol


def test_glam_from_mat3_returns_either_sign_of_w(built):
    """Quat::from_mat3 (DirectXMath's branches on the diagonal) does not normalise the sign:
    for a rotation by 3 rad about (1, 2, −3)/√14 the x branch gives w < 0, the negative of the
    catalogue's w ≥ 0 quaternion (the same rotation; compared with ±q and flagged SIGN_FLIP,
    not an error), to a few eps."""
    axis = np.array([1.0, 2.0, -3.0]) / np.sqrt(14.0)
    R = _reference("SO3", "exp", [3.0 * axis[None, :]], "glam")
    want = _reference("SO3", "to_quaternion", [R], "glam")
    assert want[0, 3] > 0
    got = _glam("SO3", "to_quaternion", [R])
    assert got[0, 3] < 0 and _relerr(got, -want) < 8 * np.finfo(float).eps


def _nearby_quaternions(name, angles, t, dtype="float64"):
    """q0 and q1 = q0 ⊕ δ (the reference's, rounded) with |δ| = ``angles``, and t."""
    q0 = _reference("S3", "exp", [np.array([[0.3, -0.5, 0.4]] * len(angles))], name, dtype)
    delta = np.outer(angles, [2.0, 1.0, -2.0]) / 3.0
    q1 = _reference("S3", "rplus", [q0, delta], name, dtype)
    return q0, q1, np.asarray(t, dtype=dtype).reshape(-1, 1)


_EPS = np.finfo(float).eps


def test_nalgebra_slerp_is_the_shorter_arc_and_extrapolates(built):
    """UnitQuaternion::slerp negates q1 when q0·q1 < 0: q1 and −q1 give the very same output
    (the negation is exact), the catalogue's interpolate (the shorter arc); t outside [0, 1]
    is not clamped. Rotation2::slerp and Rotation3::slerp are SO(2) and SO(3) interpolate.
    At angles of 1 and 4 (q0·q1 < 0) they are within a few eps of the reference."""
    t = [0.3, -0.5, 1.5, 0.8]
    q0, q1, tt = _nearby_quaternions("nalgebra", [1.0, 1.0, 4.0, 4.0], t)
    want = _reference("S3", "interpolate", [q0, q1, tt], "nalgebra")
    got = _nalgebra("S3", "interpolate", [q0, q1, tt])
    assert np.array_equal(_nalgebra("S3", "interpolate", [q0, -q1, tt]), got)
    assert np.max(np.linalg.norm(got - want, axis=1)) < 8 * _EPS
    R0, R1 = (_reference("SO3", "from_quaternion", [q], "nalgebra") for q in (q0, q1))
    want = _reference("SO3", "interpolate", [R0, R1, tt], "nalgebra")
    got = _nalgebra("SO3", "interpolate", [R0, R1, tt])
    assert np.max(np.linalg.norm(got - want, axis=1)) < 16 * _EPS
    theta = np.array([[0.5], [-3.0], [2.0], [3.1]])
    a, b = (_reference("SO2", "exp", [x], "nalgebra") for x in (theta, -theta[::-1]))
    want = _reference("SO2", "interpolate", [a, b, tt], "nalgebra")
    assert np.max(np.abs(_nalgebra("SO2", "interpolate", [a, b, tt]) - want)) < 8 * _EPS


@pytest.mark.parametrize("t", [0.5, 2.0, -1.0])
def test_finding_nalgebra_slerp_returns_q0_where_the_dot_rounds_to_1(built, t):
    """Unit::try_slerp (base/interpolation.rs) returns `self` as it is when q0·q1 ≥ 1: for
    quaternions 2e-9 rad apart the dot rounds to 1 and the output is q0, whatever t, off the
    reference by about |t|·|δ|/2 (a relative error of 5e-10 at t = 0.5, 2e6 eps)."""
    q0, q1, tt = _nearby_quaternions("nalgebra", [2e-9], [t])
    want = _reference("S3", "interpolate", [q0, q1, tt], "nalgebra")
    got = _nalgebra("S3", "interpolate", [q0, q1, tt])
    assert np.array_equal(got, q0)
    assert _relerr(got, want) > 0.9 * abs(t) * 1e-9


def test_finding_nalgebra_slerp_sine_from_sqrt_1_minus_dot_squared(built):
    """try_slerp divides by s = √(1 − c·c), c = q0·q1, instead of sin(acos c): c·c near 1 is
    rounded to half an ulp (1.1e-16 / 2) and 1 − c·c ≈ Ω² (Ω the half-angle between q0 and
    q1) keeps that as a relative error ulp/(2Ω²) (once (1 − c)² is past half an ulp), so s is
    off by about 1e-9 relative near Ω = 1e-4: about 5e6 eps at |δ| = 2e-4, though the arc is
    perfectly conditioned (Eigen's and glam's slerp are within an eps there). Rotation3::slerp,
    which goes through UnitQuaternion, inherits it."""
    q0, q1, tt = _nearby_quaternions("nalgebra", [2e-4, 2e-4], [0.5, 0.3])
    want = _reference("S3", "interpolate", [q0, q1, tt], "nalgebra")
    got = _nalgebra("S3", "interpolate", [q0, q1, tt])
    errs = np.linalg.norm(got - want, axis=1) / _EPS
    assert np.all(errs > 1e6)
    glam = _glam("S3", "interpolate", [q0, q1, tt])
    assert np.max(np.linalg.norm(glam - want, axis=1)) < 4 * _EPS
    R0, R1 = (_reference("SO3", "from_quaternion", [q], "nalgebra") for q in (q0, q1))
    want = _reference("SO3", "interpolate", [R0, R1, tt], "nalgebra")
    got = _nalgebra("SO3", "interpolate", [R0, R1, tt])
    assert np.all(np.linalg.norm(got - want, axis=1) / np.sqrt(3) > 1e5 * _EPS)


def test_finding_nalgebra_unit_vector_slerp_near_antipodal_quaternions(built):
    """Unit<Vector4>::slerp of the coordinates is Shoemake's slerp along the arc as given
    (−q1 gives the long arc, within an eps or two at angles 1 and 4), with
    Ω = acos(c), c = q0·q1. Near q1 = −q0 that angle is off by δc/sin Ω (δc ≈ eps/2, the
    dot's rounding) and the weights, of order 1/sin Ω, cancel: a relative error of about
    eps/sin²Ω, 1e11 eps 1e-6 from the antipode, where the arc is well conditioned. Where the dot
    rounds to −1 (2e-9 from it) try_slerp gives None and slerp returns q0 itself ("TODO: the
    result is wrong when self and rhs are collinear with opposite direction"): an O(1) error;
    as it does where the dot rounds to +1."""
    q0, q1, tt = _nearby_quaternions("nalgebra", [1.0, 4.0], [0.3, 1.5])
    for other in (q1, -q1):
        want = _reference("S3", "slerp", [q0, other, tt], "nalgebra")
        got = _nalgebra("S3", "slerp", [q0, other, tt])
        assert np.max(np.linalg.norm(got - want, axis=1)) < 4 * _EPS
    q0, q1, tt = _nearby_quaternions("nalgebra", [2e-6, 2e-9, 2e-9], [0.3, 0.3, 0.3])
    q1[:2] = -q1[:2]
    want = _reference("S3", "slerp", [q0, q1, tt], "nalgebra")
    got = _nalgebra("S3", "slerp", [q0, q1, tt])
    errs = np.linalg.norm(got - want, axis=1)
    assert errs[0] > 1e9 * _EPS
    assert np.array_equal(got[1:], q0[1:]) and errs[1] > 0.5 and errs[2] > 0.2e-9


@pytest.mark.parametrize("dtype, v", [("float64", 1e-170), ("float32", 1e-24)])
def test_finding_nalgebra_quaternion_axis_angle_is_none_for_tiny_vector_parts(built, dtype, v):
    """UnitQuaternion::axis_angle normalises v with a norm that squares it: below about 1.5e-162
    (f64) or 2.6e-23 (f32) the squares underflow, the axis is None ("the angle is zero", written
    [1, 0, 0, 0]), though θ = 2‖v‖ and the axis (1, −1, 0)/√2 are representable."""
    q = np.array([[v, -v, 0.0, 1.0]], dtype=dtype)
    want = _reference("S3", "to_axis_angle", [q], "nalgebra", dtype)
    assert want[0, 3] > 0 and abs(want[0, 0] - np.sqrt(0.5)) < 1e-6
    assert _nalgebra("S3", "to_axis_angle", [q], dtype).tolist() == [[1.0, 0.0, 0.0, 0.0]]


def test_finding_nalgebra_rotation3_axis_angle_half_turn_small_and_near_pi(built):
    """Rotation3::axis_angle: the axis from R − Rᵀ is None at a half-turn (R − Rᵀ = 0), which
    the driver writes as "the angle is zero" as documented, so a rotation by π about z comes out
    as no rotation; below θ ≈ 2e-8 the axis is right but acos((tr R − 1)/2) gives θ = 0; near π
    the axis from R − Rᵀ ≈ 2 sin θ·u loses half the digits at θ = π − 1e-9."""
    R = np.array([[-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]])
    want = _reference("SO3", "to_axis_angle", [R], "nalgebra")
    assert abs(abs(want[0, 2]) - 1) < 1e-15 and abs(want[0, 3] - np.pi) < 1e-15
    assert _nalgebra("SO3", "to_axis_angle", [R]).tolist() == [[1.0, 0.0, 0.0, 0.0]]
    R = _reference("SO3", "exp", [np.array([[0.0, 0.0, 1e-9]])], "nalgebra")
    want = _reference("SO3", "to_axis_angle", [R], "nalgebra")
    got = _nalgebra("SO3", "to_axis_angle", [R])
    assert want[0, 3] > 0.9e-9 and got[0, 3] == 0 and np.allclose(got[0, :3], want[0, :3])
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    R = _reference("SO3", "exp", [(np.pi - 1e-9) * axis[None, :]], "nalgebra")
    want = _reference("SO3", "to_axis_angle", [R], "nalgebra")
    assert _relerr(_nalgebra("SO3", "to_axis_angle", [R]), want) > 1e-9


@pytest.mark.parametrize("name", ["nalgebra", "glam"])
def test_from_axis_angle_takes_the_unit_axis_as_it_comes(built, name):
    """Rotation3/UnitQuaternion::from_axis_angle (nalgebra, the axis through
    Unit::new_unchecked) and glam's Mat3/Quat::from_axis_angle do not normalise the axis:
    on unit axes (to rounding), for angles of any sign and size, they are within a few eps."""
    axes = np.array([[1.0, 2.0, -2.0], [0.0, 0.6, 0.8], [-0.48, 0.6, 0.64]]) / [[3.0], [1], [1]]
    angles = np.array([[0.7], [-4.0], [1e3]])
    for group in ("SO3", "S3"):
        want = _reference(group, "from_axis_angle", [axes, angles], name)
        with WorkerClient.for_target(name) as client:
            got = client.call(group, "from_axis_angle", [axes, angles], "float64").output
        if group == "S3":  # ±q: the same rotation
            got = got * np.sign(np.sum(got * want, axis=1, keepdims=True))
        assert np.max(np.linalg.norm(got - want, axis=1)) < 16 * _EPS


def test_glam_slerp_takes_the_shorter_arc_and_slerp_long_the_arc_as_given(built):
    """Quat::slerp negates `end` when the dot is < 0 (S3.interpolate: q1 and −q1 give the same
    rotation path); slerp_long does not (S3.slerp, Shoemake's along the arc as given, so −q1
    gives the long arc), both to a few eps at angles 2.5 and 4 and t in and outside [0, 1]."""
    q0, q1, tt = _nearby_quaternions("glam", [2.5, 4.0, 4.0], [0.3, 1.5, -0.4])
    for other in (q1, -q1):
        for op in ("interpolate", "slerp"):
            want = _reference("S3", op, [q0, other, tt], "glam")
            got = _glam("S3", op, [q0, other, tt])
            assert np.max(np.linalg.norm(got - want, axis=1)) < 4 * _EPS, (op, other)
    long = _reference("S3", "slerp", [q0, -q1, tt], "glam")
    short = _reference("S3", "interpolate", [q0, -q1, tt], "glam")
    assert np.min(np.abs(np.sum(long * short, axis=1))) < 0.99  # different rotations


@pytest.mark.parametrize("dtype, angle", [("float64", 2e-9), ("float32", 1e-4)])
def test_finding_glam_slerp_long_lerps_nearly_antipodal_quaternions(built, dtype, angle):
    """slerp_long falls back to the normalised lerp where |dot| > 1 − EPSILON ("to avoid divide
    by zero"), which also takes q1 ≈ −q0: there (1 − s) q0 + s q1 ≈ (1 − 2s) q0 is q0 or −q0,
    while the arc as given is half a turn long, well defined and well conditioned enough that
    s = 0.25 and 0.7 are off by O(1) (0.77 and 0.91 relative)."""
    q0, q1, tt = _nearby_quaternions("glam", [angle, angle], [0.25, 0.7], dtype)
    q1 = -q1
    assert np.all(np.sum(q0.astype(float) * q1, axis=1) < -1 + np.finfo(dtype).eps)
    want = _reference("S3", "slerp", [q0, q1, tt], "glam", dtype).astype(float)
    got = _glam("S3", "slerp", [q0, q1, tt], dtype).astype(float)
    errs = np.linalg.norm(got - want, axis=1)
    assert np.all(errs > 0.7)
    assert np.max(np.abs(np.abs(np.sum(got * q0, axis=1)) - 1)) < 1e-3  # ±q0


def _sophus(group, op, x):
    x = np.atleast_2d(np.asarray(x, dtype=float))
    with WorkerClient.for_target("sophus-rs") as client:
        res = client.call(group, op, [x])
    assert res.ok, res.failure
    return res.output, _reference(group, op, [x], "sophus-rs")


def _hat(phi):
    x, y, z = phi
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@pytest.mark.parametrize("op, sign", [("jl", -1.0), ("jl_inv", +1.0)])
def test_finding_sophus_so3_jacobians_flip_the_first_order_term_below_1e_3(built, op, sign):
    """Rotation3's left_jacobian switches at θ² ≤ 1e-6 to I − ½φ^ and inv_left_jacobian to
    I + ½φ^: the signs of J_l = I + ½φ^ + … and J_l⁻¹ = I − ½φ^ + … are swapped, so below
    θ = 1e-3 the Jacobian is wrong by about θ (up to 3.6e12 eps), while just above the switch
    the closed form is right. SE(3)'s Jacobians, built on these, inherit it."""
    phi = np.array([0.0, 3e-4, 4e-4])  # θ = 5e-4
    got, want = _sophus("SO3", op, [phi])
    assert got.reshape(3, 3).tolist() == (np.eye(3) + sign * 0.5 * _hat(phi)).tolist()
    assert _relerr(got, want) > 1e-4
    got, want = _sophus("SO3", op, [2.2 * phi])  # θ = 1.1e-3: just past the switch
    assert _relerr(got, want) < 1e-12
    got, want = _sophus("SE3", op, [np.r_[phi, 1.0, 2.0, 3.0]])
    assert _relerr(got, want) > 1e-4


def test_finding_sophus_so3_mat_v_is_first_order_below_1e_3(built):
    """Rotation3::mat_v (SE(3)'s V, and so its Exp) uses I + ½φ^ for θ² ≤ 1e-6: it drops the
    φ^²/6 term, an error of θ²/6 (5e8 eps at θ = 9e-4) where the next order costs nothing."""
    got, want = _sophus("SE3", "V", [0.0, 0.0, 9e-4, 1.0, 2.0, 3.0])
    assert 0.5 * 9e-4**2 / 6 < _relerr(got, want) < 2 * 9e-4**2 / 6
    got, want = _sophus("SE3", "exp", [0.0, 0.0, 9e-4, 1.0, 2.0, 3.0])
    assert _relerr(got, want) > 1e-8


def test_finding_sophus_se2_v_inverse_takes_the_zero_series_near_2pi(built):
    """Rotation2's mat_v_inverse switches on |cos θ − 1| ≤ 1e-6, which holds near θ = 2π as
    well as near 0: there it returns the θ ≈ 0 series 1 − θ²/12 instead of (θ/2) cot(θ/2),
    which is large. SE(2)'s Jacobian inverses (and Log past π) are wrong by O(1)."""
    got, want = _sophus("SE2", "jl_inv", [2 * np.pi - 1e-4, 1.0, 2.0])
    assert _relerr(got, want) > 0.5
    got, want = _sophus("SE2", "jl_inv", [2 * np.pi - 2e-3, 1.0, 2.0])
    assert _relerr(got, want) < 1e-9


def test_finding_sophus_se2_v_cancels_for_small_angles(built):
    """Rotation2's mat_v computes (1 − cos θ)/θ directly above |θ| = 1e-6: at θ = 2e-6 the
    SE(2) Exp is off by about 6e4 eps."""
    got, want = _sophus("SE2", "exp", [2e-6, 1.0, 1.0])
    assert _relerr(got, want) > 1e4 * np.finfo(float).eps


def _sophus_small_step(theta):
    """X, Y = X·Exp(δ) (the reference's, rounded) and δ = [0, 0, θ, 1, 2, 3] ([φ, ρ])."""
    X = _reference("SE3", "exp", [np.array([[1.0, 0.5, -0.3, 2.0, 0.0, 1.0]])], "sophus-rs")
    delta = np.array([[0.0, 0.0, theta, 1.0, 2.0, 3.0]])
    Y = _reference("SE3", "compose", [X, _reference("SE3", "exp", [delta], "sophus-rs")],
                   "sophus-rs")
    return X, Y, delta


def test_finding_sophus_interpolate_and_oplus_inherit_the_first_order_v(built):
    """``interpolate`` (X·Exp(t·Log(X⁻¹Y))) and ``oplus`` (Exp(τ)·X) go through SE(3) Exp, so
    both inherit mat_v's I + ½φ^ below θ = 1e-3 (the finding above): 4e7 and 3e8 eps where
    κ < 1.6 (Y = X·Exp(δ), θ = 9e-4, t = 1/2; rminus, the step's Log through
    mat_v_inverse, is right: 2.4 eps, κ 3.5). Just past the switch (θ = 2.2e-3) both are
    within 100 eps."""
    conv = CONVENTIONS["sophus-rs"]
    eps = np.finfo(float).eps
    for theta, low, high in ((9e-4, 1e6, np.inf), (2.2e-3, 0.0, 100.0)):
        X, Y, delta = _sophus_small_step(theta)
        cases = {"interpolate": [X, Y, np.array([[0.5]])], "lplus": [X, delta],
                 "rminus": [Y, X]}
        with WorkerClient.for_target("sophus-rs") as client:
            got = {op: client.call("SE3", op, ins) for op, ins in cases.items()}
        for op, ins in cases.items():
            assert got[op].ok, got[op].failure
            truth = evaluate("SE3", op, ins, conv)
            exact = truth.hi + truth.lo
            kappa = float(condition_numbers("SE3", op, ins, conv)[0])
            error = float(np.linalg.norm(got[op].output - exact) / np.linalg.norm(exact) / eps)
            assert kappa < 4, (op, kappa)
            if op == "rminus":
                assert error < 8, (theta, op, error)
            else:
                assert low * max(kappa, 1) < error < high, (theta, op, error, kappa)
    # SE(2)'s ⊕ likewise inherits Exp's (1 − cos θ)/θ (the SE(2) finding above): 3.8e4 eps
    # at θ = 2e-6, κ 0.96.
    ins = [_reference("SE2", "exp", [np.array([[1.0, 2.0, 0.0]])], "sophus-rs"),
           np.array([[2e-6, 1.0, 1.0]])]
    with WorkerClient.for_target("sophus-rs") as client:
        res = client.call("SE2", "lplus", ins)
    assert res.ok, res.failure
    truth = evaluate("SE2", "lplus", ins, conv)
    exact = truth.hi + truth.lo
    kappa = float(condition_numbers("SE2", "lplus", ins, conv)[0])
    error = float(np.linalg.norm(res.output - exact) / np.linalg.norm(exact) / eps)
    assert error > 1e4 * max(kappa, 1), (error, kappa)


def test_finding_sophus_so3_inv_left_jacobian_cancels_near_pi(built):
    """inv_left_jacobian's 1/θ² − (1 + cos θ)/(2θ sin θ) divides two vanishing quantities
    near π (where J_l⁻¹ is well conditioned): about 1.6e5 eps at θ = π − 1e-7."""
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    got, want = _sophus("SO3", "jl_inv", [(np.pi - 1e-7) * axis])
    assert _relerr(got, want) > 1e4 * np.finfo(float).eps


def test_gate_fails_nalgebra_so3_log_in_the_small_regimes_and_passes_its_s3_log_there(built,
                                                                                      cache):
    run_ = runner.run("nalgebra", budget="quick", groups=["SO3", "S3"], ops=["log"],
                      dtypes=["float64"], n=64, cache_dir=cache, progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case.split(".")[0], c.regime) for c in verdict.failures}
    passed = {(c.case.split(".")[0], c.regime) for c in verdict.checks
              if c.passed and c.kind == "bound"}
    assert {("SO3", "tiny"), ("SO3", "small"), ("SO3", "medium")} <= failed
    assert {("S3", "small"), ("S3", "medium"), ("S3", "near_pi")} <= passed - failed


def test_gate_fails_glam_s3_log_below_1e_8_and_past_w_0_and_passes_it_elsewhere(built, cache):
    run_ = runner.run("glam", budget="quick", groups=["S3"], ops=["log"],
                      dtypes=["float64", "float32"], cache_dir=cache, progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    passed = {(c.case, c.regime) for c in verdict.checks if c.passed and c.kind == "bound"}
    for dtype in ("float64", "float32"):
        case = f"S3.log.{dtype}"
        assert {(case, "tiny"), (case, "near_pi")} <= failed
        assert (case, "medium") in passed - failed


# ----------------------------------------------------------------------------------------------
# Euler angles

def _euler_rotations(name, seq, rows, dtype="float64"):
    """R_i(α) R_j(β) R_k(γ) of each (α, β, γ) row, the reference's, rounded; rows whose β is a
    lock of the sequence put exactly on it (its lock entries 0 and ±1), as the sampler's
    at_lock points are."""
    s = euler.sequence(seq)
    angles = np.array(rows, dtype=dtype)
    R = _reference("SO3", f"from_euler_{seq}", [angles], name, dtype)
    zeros, (a, b) = euler.lock_entries(s)
    for r, row in enumerate(rows):
        if row[1] in s.locks:
            for i, j in zeros:
                R[r, 3 * i + j] = 0
            R[r, 3 * a + b] = np.sign(R[r, 3 * a + b])
    return R


def _euler_errors(name, seq, R, dtype="float64"):
    """(output, rebuild error in eps) of the target's to_euler_<seq> at R, against the
    reference's decomposition of R."""
    with WorkerClient.for_target(name) as client:
        res = client.call("SO3", f"to_euler_{seq}", [R], dtype)
    assert res.ok, res.failure
    ref = evaluate("SO3", f"to_euler_{seq}", [R], CONVENTIONS[name], dtype=dtype)
    return res.output, metrics.rebuild_errors(f"to_euler_{seq}", res.output, ref.hi, ref.lo,
                                              dtype)


def test_finding_nalgebra_euler_angles_takes_pitch_as_the_asin_of_r20(built):
    """Rotation3::euler_angles (to_euler_zyx, written (yaw, pitch, roll)) takes pitch =
    −asin(R20) while |R20| < 1: near the lock asin loses half the digits (1e5 eps at 1e-7 from
    it), where the reference's atan2 of R20 and a hypot does not. Exactly at the lock (R20 =
    ±1) its branch is right, yaw = 0 (the catalogue's α: euler_lock = first_zero), and away
    from it, it is within a few eps."""
    h = np.pi / 2
    got, err = _euler_errors("nalgebra", "zyx", _euler_rotations(
        "nalgebra", "zyx", [[0.7, h - 1e-7, -0.4], [0.7, -h + 1e-7, -0.4], [0.7, h, -0.4],
                            [0.7, -h, -0.4], [0.7, 1.0, -0.4], [-2.5, -0.3, 3.0]]))
    assert err[0] > 1e4 and err[1] > 1e4
    assert err[2:].max() < 4
    assert got[2, 0] == 0 and got[3, 0] == 0


# the lock of each sequence at which euler_angles_ordered's gimbal-lock branch is wrong
_FLIPPED = {"xyz": 1, "yzx": 1, "zxy": 1, "xzy": -1, "yxz": -1}


@pytest.mark.parametrize("seq", sorted(_FLIPPED))
def test_finding_nalgebra_euler_angles_ordered_gimbal_lock_branch_and_1e_6_cutoff(built, seq):
    """Rotation3::euler_angles_ordered (the five other Tait–Bryan sequences): exactly at one
    of the two locks (β = +π/2 for xyz, yzx, zxy; −π/2 for xzy, yxz) its gimbal-lock branch
    returns α = 0 with γ of the wrong sign (R_x(α + γ) R_y(π/2) taken as R_y(π/2) R_z(−(α + γ))
    for xyz), another rotation: 0.6 rad off here (2.7e15 eps), the "sign flip at lock" its users
    report; at the other lock it is right. It declares the lock where acos of the matrix entry
    is within 1e-6 of 0 or π, so at 1e-7 from the good lock it returns that lock's answer, 1e-7
    rad (1e8 eps) off; at 1e-5 it does not, but acos near ±1 still costs thousands of eps."""
    bad = _FLIPPED[seq] * np.pi / 2
    good = -bad
    inward = -np.sign(good)
    got, err = _euler_errors("nalgebra", seq, _euler_rotations(
        "nalgebra", seq, [[0.7, bad, -0.4], [0.7, good, -0.4], [0.7, good + inward * 1e-7, -0.4],
                          [0.7, good + inward * 1e-5, -0.4], [0.7, 1.0, -0.4]]))
    assert err[0] > 1e14
    assert err[1] < 2 and got[1, 0] == 0
    assert err[2] > 1e7 and got[2, 0] == 0
    assert 1e2 < err[3] < 1e5 and got[3, 0] != 0
    assert err[4] < 4


@pytest.mark.parametrize("dtype, near, far", [("float64", 3e-15, 1e-14),
                                              ("float32", 1.5e-6, 6e-6)])
@pytest.mark.parametrize("seq", ["xyz", "zyz", "xzx"])
def test_finding_glam_to_euler_takes_the_lock_where_cos_beta_is_below_16_epsilon(built, dtype,
                                                                                  near, far,
                                                                                  seq):
    """Mat3::to_euler takes the gimbal-lock branch (γ = 0, α from the other two entries) where
    cos β (sin β for proper sequences) is at most 16·EPSILON: at β that close to the lock the
    rotation it returns is off by about the distance, over 8 eps here; a few times farther it
    is within 2 eps. (The reference's decomposition is exact to its rounding there.)"""
    s = euler.sequence(seq)
    lock = s.locks[0]
    inward = 1.0 if lock == 0 else -1.0
    rows = [[0.7, lock + inward * near, 1.0], [0.7, lock + inward * far, 1.0]]
    got, err = _euler_errors("glam", seq, _euler_rotations("glam", seq, rows, dtype), dtype)
    assert got[0, 2] == 0 and err[0] > 8
    assert got[1, 2] != 0 and err[1] < 2


def test_gate_on_the_euler_ops_fails_nalgebra_and_glam_near_the_lock_only(built, cache):
    """The quick gate: nalgebra's to_euler_zyx and glam's to_euler_xyz fail near_lock (asin;
    the 16 eps cut-off), pass generic and at_lock; both libraries' from_euler pass everywhere
    within 2 eps."""
    for name, ops in (("nalgebra", ["to_euler_zyx", "from_euler_zyx"]),
                      ("glam", ["to_euler_xyz", "from_euler_zxz"])):
        run_ = runner.run(name, budget="quick", groups=["SO3"], ops=ops, dtypes=["float64"],
                          n=48, cache_dir=cache, progress=False)
        verdict = gate.judge(run_.results, bounds.Bounds(default=2))
        failed = {(c.case.split(".")[1], c.regime) for c in verdict.failures}
        passed = {(c.case.split(".")[1], c.regime) for c in verdict.checks
                  if c.passed and c.kind == "bound"}
        to, fro = ops
        assert (to, "near_lock") in failed
        assert {(to, "generic"), (to, "at_lock")} <= passed - failed
        assert not {f for f in failed if f[0] == fro}
        assert {(fro, r) for r in ("generic", "near_lock", "at_lock", "outside_range")} <= passed


# ----------------------------------------------------------------------------------------------
# Reproducers

def test_snippet_has_one_exact_literal_per_input_value():
    for name in NAMES:
        conv = CONVENTIONS[name]
        for group, op in sorted(OFFERED[name]):
            sizes = catalogue.input_sizes(group, op, conv)
            values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
                      for k, s in enumerate(sizes)]
            source = snippet(name, group, op, "float64", [[v.hex() for v in vs]
                                                          for vs in values])
            assert "fn main()" in source and "type T = f64;" in source
            for vs in values:
                for v in vs:
                    bits = int(np.array(v).view(np.uint64))
                    assert f"f64::from_bits(0x{bits:016x}) /* {v.hex()} */" in source
    assert "f32::from_bits(0x3f800000)" in snippet("nalgebra", "SO3", "exp", "float32",
                                                   [["0x1p+0", "0x0p+0", "0x0p+0"]])
    with pytest.raises(KeyError, match="does not offer SO3.jl"):
        snippet("nalgebra", "SO3", "jl", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        snippet("sophus-rs", "SO3", "exp", "float32", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="not a float32 value"):
        snippet("nalgebra", "SO3", "exp", "float32", [["0x1.0000000000001p+0"] * 3])
    with pytest.raises(ValueError, match="takes 1 input"):
        snippet("sophus-rs", "SO3", "log", "float64", [])


def _run_snippets(tmp_path: Path, sources: dict[str, str]) -> dict[str, list[str]]:
    """Build each source as an example of a copy of the driver package (so the compiled
    crates in verify/drivers/build/cargo-target are reused) and return what each prints."""
    pkg = tmp_path / "pkg"
    shutil.copytree(RUST_DIR, pkg, ignore=shutil.ignore_patterns("target"))
    (pkg / "examples").mkdir()
    for stem, source in sources.items():
        (pkg / "examples" / f"{stem}.rs").write_text(source)
    target = drivers()["nalgebra"].path.parent / "cargo-target"
    env = dict(os.environ, CARGO_TARGET_DIR=str(target))
    subprocess.run([_cargo(), "build", "--release", "--locked", "--offline", "--quiet",
                    "--examples"], cwd=pkg, env=env, check=True, timeout=1800)
    return {stem: subprocess.run([str(target / "release" / "examples" / stem)],
                                 capture_output=True, text=True, check=True,
                                 timeout=30).stdout.split()
            for stem in sources}


def _glam_R(theta):
    axis = np.array([[1.0, 2.0, -3.0]]) / np.sqrt(14.0)
    return _reference("SO3", "exp", [theta * axis], "glam")


def test_snippets_reproduce_the_drivers_outputs_bit_for_bit(built, tmp_path):
    """The reproducers of the nalgebra and glam findings, of other glam ops in both dtypes
    (the row-major ↔ column-major copies included), and of a sophus-rs Log, compiled against
    the locked crates and run, print what the driver returned, bit for bit."""
    cases = {
        "nalgebra_so3_log": ("nalgebra", "SO3", "log", "float64",
                             [_reference("SO3", "exp", [np.array([[0.0, 0.0, 1e-9]])],
                                         "nalgebra")]),
        "nalgebra_s3_log_f32": ("nalgebra", "S3", "log", "float32",
                                [np.array([[1e-20, -1e-20, 0.0, 1.0]], dtype="float32")]),
        "sophus_se3_log": ("sophus-rs", "SE3", "log", "float64",
                           [_reference("SE3", "exp", [np.array([[0.5, -1.0, 2.5, 1.0, 2.0,
                                                                 3.0]])], "sophus-rs")]),
        "sophus_se3_interpolate": ("sophus-rs", "SE3", "interpolate", "float64",
                                   [*_sophus_small_step(9e-4)[:2], np.array([[0.5]])]),
        "sophus_so2_lplus": ("sophus-rs", "SO2", "lplus", "float64",
                             [_reference("SO2", "exp", [np.array([[3.0]])], "sophus-rs"),
                              np.array([[0.5]])]),
        "sophus_se2_rminus": ("sophus-rs", "SE2", "rminus", "float64",
                              [_reference("SE2", "exp", [np.array([[1e-3, 1.0, 2.0]])],
                                          "sophus-rs"),
                               _reference("SE2", "exp", [np.array([[-2.0, 0.5, -1.0]])],
                                          "sophus-rs")]),
        "sophus_so3_interpolate": ("sophus-rs", "SO3", "interpolate", "float64",
                                   [_reference("SO3", "exp", [np.array([[0.1, 0.2, -0.3]])],
                                               "sophus-rs"),
                                    _reference("SO3", "exp", [np.array([[-1.0, 0.5, 2.0]])],
                                               "sophus-rs"),
                                    np.array([[1.25]])]),
        "glam_s3_log": ("glam", "S3", "log", "float64", [np.array([[5e-9, -5e-9, 0.0, 1.0]])]),
        "glam_s3_log_f32": ("glam", "S3", "log", "float32",
                            [-_reference("S3", "exp", [np.array([[0.3, -0.4, 1.2]])], "glam")
                             .astype("float32")]),
        "glam_so3_to_quaternion": ("glam", "SO3", "to_quaternion", "float64", [_glam_R(3.0)]),
        "glam_so3_from_quaternion_f32": ("glam", "SO3", "from_quaternion", "float32",
                                         [np.array([[0.48, -0.6, 0.64, 0.0]], "float32")]),
        "glam_s3_act_f32": ("glam", "S3", "act", "float32",
                            [np.array([[0.5, 0.5, -0.5, 0.5]], "float32"),
                             np.array([[1.5, -2.25, 3.0]], "float32")]),
        "glam_so3_compose": ("glam", "SO3", "compose", "float64", [_glam_R(1.0), _glam_R(2.5)]),
        # the findings on interpolation and axis-angle, and the other new ops in both dtypes
        "nalgebra_s3_interpolate": ("nalgebra", "S3", "interpolate", "float64",
                                    list(_nearby_quaternions("nalgebra", [2e-4], [0.3]))),
        "nalgebra_s3_slerp": ("nalgebra", "S3", "slerp", "float64",
                              [q if k != 1 else -q for k, q in
                               enumerate(_nearby_quaternions("nalgebra", [2e-6], [0.3]))]),
        "nalgebra_so3_interpolate_f32": (
            "nalgebra", "SO3", "interpolate", "float32",
            [_reference("SO3", "exp", [np.array([[0.1, 0.2, -0.3]])], "nalgebra", "float32"),
             _reference("SO3", "exp", [np.array([[-1.0, 0.5, 2.0]])], "nalgebra", "float32"),
             np.array([[1.25]], "float32")]),
        "nalgebra_so2_interpolate": ("nalgebra", "SO2", "interpolate", "float64",
                                     [_reference("SO2", "exp", [np.array([[3.0]])], "nalgebra"),
                                      _reference("SO2", "exp", [np.array([[-3.0]])], "nalgebra"),
                                      np.array([[0.5]])]),
        "nalgebra_so3_to_axis_angle": ("nalgebra", "SO3", "to_axis_angle", "float64",
                                       [np.array([[-1.0, 0, 0, 0, -1, 0, 0, 0, 1]])]),
        "nalgebra_s3_to_axis_angle_f32": ("nalgebra", "S3", "to_axis_angle", "float32",
                                          [np.array([[0.48, -0.6, 0.0, -0.64]], "float32")]),
        "nalgebra_so3_from_axis_angle_f32": ("nalgebra", "SO3", "from_axis_angle", "float32",
                                             [np.array([[0.0, 0.6, 0.8]], "float32"),
                                              np.array([[-4.0]], "float32")]),
        "glam_s3_slerp": ("glam", "S3", "slerp", "float64",
                          [q if k != 1 else -q for k, q in
                           enumerate(_nearby_quaternions("glam", [2e-9], [0.25]))]),
        "glam_s3_interpolate_f32": ("glam", "S3", "interpolate", "float32",
                                    list(_nearby_quaternions("glam", [2.5], [1.5], "float32"))),
        "glam_s3_from_axis_angle": ("glam", "S3", "from_axis_angle", "float64",
                                    [np.array([[0.0, 0.6, 0.8]]), np.array([[7.0]])]),
        "glam_so3_from_axis_angle_f32": ("glam", "SO3", "from_axis_angle", "float32",
                                         [np.array([[-0.48, 0.6, 0.64]], "float32"),
                                          np.array([[2.0]], "float32")]),
        # the Euler findings and the Euler ops in both dtypes
        "nalgebra_to_euler_zyx": ("nalgebra", "SO3", "to_euler_zyx", "float64",
                                  [_euler_rotations("nalgebra", "zyx",
                                                    [[0.7, np.pi / 2 - 1e-7, -0.4]])]),
        "nalgebra_to_euler_xyz_f32": ("nalgebra", "SO3", "to_euler_xyz", "float32",
                                      [_euler_rotations("nalgebra", "xyz",
                                                        [[0.7, np.pi / 2, -0.4]], "float32")]),
        "nalgebra_from_euler_zyx_f32": ("nalgebra", "SO3", "from_euler_zyx", "float32",
                                        [np.array([[2.5, -1.2, 7.0]], "float32")]),
        "glam_to_euler_zyz": ("glam", "SO3", "to_euler_zyz", "float64",
                              [_euler_rotations("glam", "zyz", [[0.7, 3e-15, 1.0]])]),
        "glam_to_euler_yxz_f32": ("glam", "SO3", "to_euler_yxz", "float32",
                                  [_euler_rotations("glam", "yxz", [[-2.0, 0.5, 3.0]],
                                                    "float32")]),
        "glam_from_euler_xzx_f32": ("glam", "SO3", "from_euler_xzx", "float32",
                                    [np.array([[2.5, np.pi - 1e-3, -7.0]], "float32")]),
    }
    sources, expected = {}, {}
    for stem, (name, group, op, dtype, inputs) in cases.items():
        with WorkerClient.for_target(name) as client:
            res = client.call(group, op, inputs, dtype)
        assert res.ok, res.failure
        expected[stem] = res.output[0]
        sources[stem] = snippet(name, group, op, dtype,
                                [[float(v).hex() for v in a[0]] for a in inputs])
    printed = _run_snippets(tmp_path, sources)
    for stem, got in expected.items():
        words = printed[stem]
        bits = [int(w, 16) for w in words[1::2]]
        uint = np.uint64 if got.dtype == np.float64 else np.uint32
        assert bits == got.view(uint).tolist(), stem
