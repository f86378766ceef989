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

from reference import ops as catalogue
from reference.conventions import Convention
from reference.precise import evaluate
from verify import bounds, gate, runner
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
                           rotation_form="quaternion"),
    "glam": Convention(quaternion_order="xyzw"),
}
_COMMON = ("exp", "log", "jl", "jr", "jl_inv", "jr_inv", "adjoint", "compose", "inverse", "act")
OFFERED = {
    "sophus-rs": {(g, o) for g in ("SO2", "SE2", "SO3", "SE3") for o in _COMMON}
    | {("SO3", "to_quaternion"), ("SO3", "from_quaternion"), ("SE3", "V"), ("SE3", "V_inv"),
       ("S3", "log"), ("S3", "adjoint"), ("S3", "act")},
    "nalgebra": {("SO2", o) for o in ("exp", "log", "compose", "inverse", "act")}
    | {(g, o) for g in ("SE2", "SE3", "Sim3") for o in ("compose", "inverse", "act")}
    | {("SO3", o) for o in ("exp", "log", "compose", "inverse", "act", "to_quaternion",
                            "from_quaternion")}
    | {("S3", o) for o in ("exp", "log", "compose", "inverse", "act")},
    "glam": {("S3", o) for o in ("exp", "log", "compose", "inverse", "act")}
    | {("SO3", o) for o in ("to_quaternion", "from_quaternion", "compose", "inverse", "act")},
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
