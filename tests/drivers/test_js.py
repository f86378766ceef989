"""The JavaScript drivers (verify/drivers/js: gl-matrix and three.js under Node) end to end
through the worker protocol.

The launchers are written by `make drivers`; the fixture runs the driver's own Makefile
(incremental: a no-op when they are built; `npm ci` installs the locked packages the first time)
and skips, saying why, only when node or npm is missing. Every expected number comes from the
reference or is exact by construction (a transpose, a bit pattern), never from the driver.
"""

from __future__ import annotations

import json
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
from verify.drivers.js_targets import CONVENTIONS, SOURCE, _table, kernel_source, ops_of, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
JS_DIR = ROOT / "verify" / "drivers" / "js"
NAMES = ("gl-matrix", "three")
CONVENTION = Convention(quaternion_order="xyzw")
_COMMON = ({("SO3", o) for o in ("to_quaternion", "from_quaternion", "compose", "inverse", "act")}
           | {(g, o) for g in ("SE3", "S3") for o in ("compose", "inverse", "act")})
_INTERPOLATION = {("S3", "interpolate"), ("S3", "from_axis_angle"), ("SO3", "from_axis_angle")}
THREE_ORDERS = ("xyz", "yxz", "zxy", "zyx", "yzx", "xzy")
EULER = {("SO3", f"{d}_euler_{q}") for d in ("from", "to") for q in THREE_ORDERS}
OFFERED = {"gl-matrix": _COMMON | _INTERPOLATION | {("S3", "exp"), ("S3", "log")},
           "three": _COMMON | _INTERPOLATION | {("SO3", "to_axis_angle")} | EULER}
EPS = np.finfo(float).eps
DTYPES = {"gl-matrix": ("float64", "float32"), "three": ("float64",)}


@pytest.fixture(scope="module")
def built():
    """The two launchers, written by the driver's Makefile if needed."""
    missing = [tool for tool in ("node", "npm") if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"the JavaScript drivers cannot be built here: {' and '.join(missing)} "
                    f"not on PATH (Node.js >= 18 with npm is needed)")
    proc = subprocess.run(["make", "-s", "-C", str(JS_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        pytest.fail(f"make -C {JS_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return checks.built_drivers(NAMES)


@pytest.fixture(scope="module")
def cache():
    """The default reference cache, shared as the library tests share it (tests/libs): the S³
    Log's reference at subnormal and tiny points is the slow part of a cold run."""
    return None


def _locked(package: str) -> str:
    """The version of ``package`` that package-lock.json pins (read here, not from the driver)."""
    lock = json.loads((JS_DIR / "package-lock.json").read_text())
    return lock["packages"][f"node_modules/{package}"]["version"]


def _reference(group, op, inputs, dtype="float64"):
    return evaluate(group, op, inputs, CONVENTION, dtype=dtype).rounded


def _relerr(got, want):
    return float(np.linalg.norm(got - want) / np.linalg.norm(want))


def _call(name, group, op, inputs, dtype="float64"):
    with WorkerClient.for_target(name) as client:
        res = client.call(group, op, inputs, dtype)
    assert res.ok, res.failure
    return res.output


# ----------------------------------------------------------------------------------------------
# The handshake, the conventions, a standard run

@pytest.mark.parametrize("name", NAMES)
def test_handshake_declares_the_target_its_build_and_its_ops(built, name):
    with WorkerClient.for_target(name) as client:
        info = client.info
        assert info.name == name
        assert info.version == _locked(name)
        assert info.convention == CONVENTION
        assert info.dtypes == DTYPES[name]
        assert set(info.ops) == OFFERED[name]
        assert client.worker["language"] == "javascript"
        assert client.worker[name] == _locked(name)
        node = subprocess.run(["node", "--version"], capture_output=True, text=True,
                              check=True).stdout.strip()
        assert client.worker["node"] == node
    # what the report shows is what the launcher's node says
    assert built[name].build["node"] == node
    assert built[name].build[name] == _locked(name)


def test_packages_are_pinned_exactly_and_node_modules_is_not_committed():
    package = json.loads((JS_DIR / "package.json").read_text())
    assert package["dependencies"] == {n: _locked(n) for n in NAMES}
    ignored = subprocess.run(["git", "check-ignore", "-q", str(JS_DIR / "node_modules")],
                             cwd=ROOT, timeout=30)
    assert ignored.returncode == 0


def test_snippets_cover_exactly_the_offered_ops():
    for name in NAMES:
        assert set(ops_of(name)) == OFFERED[name]


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_match_what_the_driver_computes(built, name):
    assert [str(m) for m in check_conventions(name)] == []


@pytest.mark.parametrize("name", NAMES)
def test_standard_run_has_outputs_for_every_offered_case(built, cache, name):
    run_ = checks.check_standard_run(name, cache, OFFERED[name], DTYPES[name])
    for c in run_.cases:
        why = c.result.skipped
        if why and (c.case.group, c.case.op) in OFFERED[name]:
            assert c.case.dtype not in DTYPES[name] and why == f"{c.case.dtype} not supported"
        elif why:
            assert why == "not offered by the target"


# ----------------------------------------------------------------------------------------------
# Transport: the driver moves bits; what the library does with a NaN is JavaScript's

def _transpose_bits(bits):
    n = len(bits)
    return bits.reshape(n, 3, 3).transpose(0, 2, 1).reshape(n, 9)


def _random_bits(seed, n, uint):
    rng = np.random.default_rng(seed)
    bits = rng.integers(0, np.iinfo(uint).max, size=(n, 9), dtype=uint, endpoint=True)
    if uint is np.uint64:
        bits[0] = [1, 0x7FF0000000000001, 0, 0xFFF8000000000123, 0x7FF4000000000001,
                   0x8000000000000000, 0x000FFFFFFFFFFFFF, 0x7FF0000000000000, 0xFFEFFFFFFFFFFFFF]
    else:
        bits[0] = [1, 0x7F800001, 0, 0xFFC00123, 0x7FA00001, 0x80000000, 0x007FFFFF,
                   0x7F800000, 0xFF7FFFFF]
    return bits


def test_gl_matrix_float64_moves_every_bit_pattern_unchanged(built):
    """mat3.transpose on Float64Arrays: every bit pattern, signalling NaNs and subnormals
    included, comes back moved, never converted (the driver copies bits into the library's
    column-major arrays and back)."""
    bits = _random_bits(3, 8, np.uint64)
    out = _call("gl-matrix", "SO3", "inverse", [bits.view("float64")])
    assert out.view(np.uint64).tolist() == _transpose_bits(bits).tolist()


@pytest.mark.parametrize("name, dtype", [("gl-matrix", "float32"), ("three", "float64")])
def test_every_value_moves_unchanged_and_nans_stay_nans(built, name, dtype):
    """gl-matrix's Float32Array and three's plain arrays pass a value through a JS number
    (a double): every value that is not NaN comes back bit for bit (subnormals, ±0, ±inf);
    a NaN stays a NaN of its sign, but V8 may quiet a signalling NaN (float32 → double sets the
    quiet bit; three's arrays of doubles canonicalise some), which ECMAScript allows."""
    uint = np.uint64 if dtype == "float64" else np.uint32
    bits = _random_bits(4, 8, uint)
    out = _call(name, "SO3", "inverse", [bits.view(dtype)], dtype)
    want = _transpose_bits(bits)
    got = out.view(uint)
    nan = np.isnan(want.view(dtype))
    assert nan.any() and (~nan).sum() > 50
    assert got[~nan].tolist() == want[~nan].tolist()
    assert np.isnan(got.view(dtype)[nan]).all()
    assert (np.signbit(got.view(dtype)[nan]) == np.signbit(want.view(dtype)[nan])).all()


# ----------------------------------------------------------------------------------------------
# Malformed input: clear errors, fatal messages, clean exits

@pytest.mark.parametrize("name", NAMES)
def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built, name):
    R = np.eye(3).reshape(1, 9)
    header = checks.check_malformed_calls(
        built[name].path, ("Sim3", "exp", 7, f"target '{name}' does not offer Sim3.exp"),
        id_says="'id' must be an integer, got \"three\"",
        ping_says="unknown message type \"ping\"; expected call or shutdown",
        extra=[(call(9, "SO3", "inverse", "float64", [R], sizes=[9.0]), "'sizes' = [9.0]"),
               (call(10, "SO3", "inverse", "float64", [R], n=1.0),
                "'n' must be a non-negative integer, got 1.0"),
               (call(11, "SO3", "inverse", "float64", [R], sizes=[9, 9]),
                "'sizes' = [9, 9]; SO3.inverse takes [9]")])
    assert isinstance(header["seconds"], float)


def test_float32_is_refused_by_three(built):
    status, replies, _ = session(
        built["three"].path, call(1, "SO3", "inverse", "float32", [np.eye(3).reshape(1, 9)]))
    assert status == 0
    (header, _), = replies[1:]
    assert header["kind"] == "unsupported"
    assert "does not support float32 for SO3.inverse (supports float64)" in header["message"]


def test_a_singular_matrix_that_mat4_invert_refuses_is_an_exception_naming_it(built):
    """mat4.invert returns null for a zero determinant and leaves its output as it was; the
    driver raises that, so no stale output is returned, and keeps serving."""
    X = np.eye(4).reshape(1, 16)
    messages = [call(1, "SE3", "inverse", "float64", [np.vstack([X, np.zeros((1, 16))])]),
                call(2, "SE3", "inverse", "float64", [X])]
    status, replies, _ = session(built["gl-matrix"].path, b"".join(messages))
    assert status == 0
    (error, _), (result, payload) = replies[1:]
    assert (error["type"], error["id"], error["kind"]) == ("error", 1, "exception")
    assert error["message"] == ("SE3.inverse raised Error: mat4.invert returned null "
                                "(determinant 0)")
    assert "k_glm_se3_inverse" in error["traceback"]
    assert result["type"] == "result"
    assert np.frombuffer(payload, "<f8").tolist() == np.eye(4).ravel().tolist()


def test_a_zero_axis_that_mat4_from_rotation_refuses_is_an_exception_naming_it(built):
    """mat4.fromRotation returns null (leaving its output as it was) for an axis shorter than
    glMatrix.EPSILON; the driver raises that, and keeps serving."""
    axes = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    messages = [call(1, "SO3", "from_axis_angle", "float64", [axes[:1], np.array([[0.5]])]),
                call(2, "SO3", "from_axis_angle", "float64", [axes[1:], np.array([[0.0]])])]
    status, replies, _ = session(built["gl-matrix"].path, b"".join(messages))
    assert status == 0
    (error, _), (result, payload) = replies[1:]
    assert (error["type"], error["id"], error["kind"]) == ("error", 1, "exception")
    assert error["message"] == ("SO3.from_axis_angle raised Error: mat4.fromRotation returned "
                                "null (axis length below glMatrix.EPSILON)")
    assert result["type"] == "result"
    assert np.frombuffer(payload, "<f8").tolist() == np.eye(3).ravel().tolist()


def test_an_empty_batch_is_answered(built):
    status, replies, _ = session(built["gl-matrix"].path,
                                 call(1, "S3", "exp", "float32", [np.zeros((0, 3))]))
    assert status == 0
    (header, payload), = replies[1:]
    assert (header["type"], header["n"], header["m"], payload) == ("result", 0, 4, b"")


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (b"definitely not a frame", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", (1 << 20) + 1), "header length 1048577 outside"),
    (frame(b'{"type": "\xff", "nbytes": 0}'), "header is not UTF-8 JSON (invalid UTF-8)"),
    (frame(b'{"type": "call", "nbytes": -1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 8.0}'), "'nbytes' must be a non-negative integer, "
                                                "got 8.0"),
    (frame(b'{"type": "call", "nbytes": 99999999999}'), "more than the 1073741824 accepted"),
    (frame(b'{"type": "call", "nbytes": 0} x'), "extra data after the JSON value"),
    (b"LVWP\x10\x00", "after 6 of 8 bytes"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({name: built[name].path for name in NAMES}, data, says)


def test_unknown_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    for name in NAMES:
        checks.check_unknown_fields_and_end_of_input(built[name].path, **checks.ODD_FIELDS)


def test_command_line_build_info_and_usage(built):
    for name in NAMES:
        checks.check_build_info_and_usage(built[name].path, name)
    usage = subprocess.run(["node", str(SOURCE), "babylon"], capture_output=True, text=True,
                           timeout=30)
    assert usage.returncode == 2 and "{gl-matrix|three}" in usage.stderr


def test_build_is_incremental(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(JS_DIR)], capture_output=True,
                          timeout=60).returncode == 0


# ----------------------------------------------------------------------------------------------
# Findings, against the reference

@pytest.mark.parametrize("v", [1e-170, 1e-250, 1e-300, 2.0**-1060])
def test_finding_gl_matrix_quat_ln_is_zero_when_the_squares_underflow(built, v):
    """quat.ln takes r = sqrt(x² + y² + z²) and returns 0 when r = 0: below |v| ≈ 1.5e-162 the
    squares underflow, r is 0 and the S³ Log of a rotation by θ = 2|v| (exactly representable)
    is the zero vector, a relative error of 1 (the gate's subnormal and tiny regimes)."""
    q = np.array([[v, -v, 0.0, 1.0]])  # (x, y, z, w)
    want = _reference("S3", "log", [q])
    assert want[0, 0] > 0 and want[0, 1] < 0
    got = _call("gl-matrix", "S3", "log", [q])
    assert np.all(got == 0)


def test_gl_matrix_quat_ln_in_float32_computes_in_double_and_does_not_underflow(built):
    """The same Log in float32: gl-matrix's arithmetic is JS doubles, so the squares of a
    float32 vector part cannot underflow, and the result is accurate down to subnormals."""
    q = np.array([[1e-30, -1e-30, 0.0, 1.0], [1e-42, 0.0, 1e-42, 1.0]], dtype="float32")
    want = _reference("S3", "log", [q], "float32")
    got = _call("gl-matrix", "S3", "log", [q], "float32")
    assert (got != 0).sum() == 4
    for g, w in zip(got, want):
        assert _relerr(g.astype(float), w.astype(float)) <= 2 * np.finfo(np.float32).eps


def test_gate_fails_gl_matrix_s3_log_in_float64_below_1e_162_only(built, cache):
    run_ = runner.run("gl-matrix", budget="quick", groups=["S3"], ops=["log"],
                      cache_dir=cache, progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == {("S3.log.float64", "subnormal"), ("S3.log.float64", "tiny")}
    passed = {(c.case, c.regime) for c in verdict.checks if c.passed and c.kind == "bound"}
    assert {("S3.log.float32", r) for r in ("subnormal", "tiny", "small", "near_pi")} <= passed


# ----------------------------------------------------------------------------------------------
# Interpolation and axis–angle: what they are, and their findings, against the reference

U = np.array([[1.0, -2.0, 2.0]]) / 3.0  # a unit axis (to rounding)
Q0 = [0.3, -1.2, 0.7]  # the rotation vector of the first end of the interpolations below


def _ends(angle, t):
    """(q0, q1, t) with q1 = q0 · Exp(angle·u): ends a rotation of ``angle`` apart."""
    q0 = _reference("S3", "exp", [np.array([Q0])])
    q1 = _reference("S3", "compose", [q0, _reference("S3", "exp", [angle * U])])
    return [q0, q1, np.array([[t]])]


def test_the_declared_call_conventions_are_read_from_the_installed_libraries(built):
    """Every line CONVENTIONS cites is a line of the installed package's code (the files Node
    loads), every new op has its entry, and each entry's call is the one its kernel makes."""
    for (name, group, op), conv in CONVENTIONS.items():
        assert (group, op) in OFFERED[name]
        for path, line in conv["source"]:
            text = (JS_DIR / "node_modules" / name / path).read_text(encoding="utf-8")
            assert line in {ln.strip() for ln in text.splitlines()}, (name, path, line)
        kernel = _table(name)[(group, op)][2]
        method = conv["call"].split("(")[0].split(".")[-1]
        assert f".{method}(" in kernel_source(kernel), (name, group, op)
    assert {(n, g, o) for n in NAMES for g, o in OFFERED[n] & (_INTERPOLATION | EULER | {
        ("SO3", "to_axis_angle")})} == set(CONVENTIONS)


@pytest.mark.parametrize("name", NAMES)
def test_slerp_takes_the_shorter_arc_so_it_is_interpolate_not_slerp(built, name):
    """quat.slerp and Quaternion.slerpQuaternions negate the end where the dot product is
    negative: with q1 replaced by −q1 the output is the reference's interpolate (the shorter
    arc), far from its slerp (the arc as given)."""
    inputs = _ends(2.0, 0.25)
    inputs[1] = -inputs[1]
    got = _call(name, "S3", "interpolate", inputs)[0]
    assert _relerr(got, _reference("S3", "interpolate", inputs)[0]) < 4 * EPS
    assert _relerr(got, _reference("S3", "slerp", inputs)[0]) > 0.1


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("t", [-2.5, 3.0, 0.0, 1.0, 1e-300])
def test_slerp_extrapolates_t_outside_0_1_so_t_is_not_clamped(built, name, t):
    """Neither library clamps t (three's documentation: "A value outside the range [0,1] will
    extrapolate"; gl-matrix says "in the range [0-1]" but its code does not clamp): outside
    [0, 1] the output is the reference's X·Exp(t·Log(X⁻¹Y)), in the spherical branch."""
    inputs = _ends(1.0, t)
    got = _call(name, "S3", "interpolate", inputs)[0]
    assert _relerr(got, _reference("S3", "interpolate", inputs)[0]) < 4 * EPS


def test_finding_gl_matrix_slerp_is_an_unnormalised_lerp_when_1_minus_the_dot_is_below_1e_6(
        built):
    """quat.slerp interpolates linearly, without normalising, when 1 − q0·q1 ≤ glMatrix.EPSILON
    = 1e-6, i.e. for ends less than 4·asin(sqrt(5e-7)) ≈ 2.8e-3 rad of rotation apart: the
    output is short of unit length by t(1 − t)(1 − cos Ω) (Ω the half angle), 1.2e8 eps at ends
    1e-3 apart and t = 0.3; at 3e-3 apart (the spherical branch) it is accurate."""
    errs = {}
    for angle in (1e-3, 2e-3, 3e-3):
        inputs = _ends(angle, 0.3)
        want = _reference("S3", "interpolate", inputs)[0]
        errs[angle] = _relerr(_call("gl-matrix", "S3", "interpolate", inputs)[0], want) / EPS
    assert errs[3e-3] < 4, errs
    for angle in (1e-3, 2e-3):
        short = 0.3 * 0.7 * (1 - np.cos(angle / 2)) / EPS  # the lerp's lost length
        assert 1e8 < errs[angle] == pytest.approx(short, rel=1e-3), errs


def test_finding_three_slerp_is_a_normalised_lerp_below_an_angle_of_0_063(built):
    """Quaternion.slerp lerps and normalises when the dot product is 0.9995 or more, i.e. for
    ends less than 2·acos(0.9995) ≈ 0.063 rad of rotation apart: the error is O(Ω³), up to
    ~1e9 eps (2e-7 relative), where the spherical branch is accurate."""
    errs = {}
    for angle in (0.2, 0.05, 0.03, 0.01):
        inputs = _ends(angle, 0.3)
        want = _reference("S3", "interpolate", inputs)[0]
        errs[angle] = _relerr(_call("three", "S3", "interpolate", inputs)[0], want) / EPS
    assert errs[0.2] < 4, errs  # dot = cos(0.1) < 0.9995: spherical
    assert 1e8 < errs[0.05] < 1e10, errs  # dot = cos(0.025) > 0.9995: lerp
    assert 1e8 < errs[0.03] < errs[0.05], errs
    assert 1e6 < errs[0.01] < errs[0.03], errs


@pytest.mark.parametrize("name", NAMES)
def test_from_axis_angle_turns_vectors_by_the_angle_about_the_axis(built, name):
    """A quarter turn about +z takes +x to +y (the matrix's (1, 0) entry is +1) and is the
    quaternion (0, 0, √½, √½) (xyzw); the axis is used as given (both libraries assume a unit
    axis), and with a unit axis the output is the reference's to a few eps at every angle."""
    z, quarter = np.array([[0.0, 0.0, 1.0]]), np.array([[np.pi / 2]])
    R = _call(name, "SO3", "from_axis_angle", [z, quarter]).reshape(3, 3)
    assert abs(R[1, 0] - 1) < 2 * EPS and abs(R[0, 1] + 1) < 2 * EPS
    h = np.sqrt(0.5)
    q = _call(name, "S3", "from_axis_angle", [z, quarter])[0]
    assert np.abs(q - [0.0, 0.0, h, h]).max() < 2 * EPS
    angles = np.array([[-7.0], [1e-300], [0.3], [3.0], [np.pi], [5.0]])
    axes = np.repeat(U, len(angles), axis=0)
    for group in ("SO3", "S3"):
        want = _reference(group, "from_axis_angle", [axes, angles])
        got = _call(name, group, "from_axis_angle", [axes, angles])
        assert np.all(_relerr_rows(got, want) < 4 * EPS), group


def _relerr_rows(got, want):
    return np.linalg.norm(got - want, axis=1) / np.linalg.norm(want, axis=1)


def test_three_does_not_normalise_the_axis_but_gl_matrix_mat4_from_rotation_does(built):
    """Quaternion.setFromAxisAngle, Matrix4.makeRotationAxis and quat.setAxisAngle use the axis
    as given ("The normalized axis"): an axis of length 2 scales the vector part by 2, an O(1)
    error against the reference (which normalises); mat4.fromRotation normalises it."""
    axis, angle = np.array([[0.0, 0.0, 2.0]]), np.array([[1.0]])
    want = _reference("S3", "from_axis_angle", [axis, angle])[0]
    assert want[2] == pytest.approx(np.sin(0.5))
    for name in NAMES:
        got = _call(name, "S3", "from_axis_angle", [axis, angle])[0]
        assert got[2] == pytest.approx(2 * np.sin(0.5)) and got[3] == pytest.approx(np.cos(0.5))
    R = _reference("SO3", "from_axis_angle", [axis, angle])
    assert _relerr(_call("gl-matrix", "SO3", "from_axis_angle", [axis, angle]), R) < 4 * EPS
    assert _relerr(_call("three", "SO3", "from_axis_angle", [axis, angle]), R) > 0.1


@pytest.mark.parametrize("theta", [1e-3, 4e-3])
def test_finding_three_axis_angle_of_a_matrix_is_the_identity_below_its_0_01_threshold(
        built, theta):
    """Vector4.setAxisAngleFromRotationMatrix takes a matrix whose skew part is below 0.01
    entrywise (and within 0.1 of the identity) for the identity: angle 0, axis (1, 0, 0),
    whatever the rotation (here θ about (1, −2, 2)/3: |R₀₁ − R₁₀| = 2 sin θ · 2/3 < 0.01)."""
    R = _reference("SO3", "exp", [theta * U])
    want = _reference("SO3", "to_axis_angle", [R])[0]
    assert want[3] == pytest.approx(theta, rel=1e-15)
    assert np.abs(want[:3] - U[0]).max() < 2 * EPS
    assert _call("three", "SO3", "to_axis_angle", [R])[0].tolist() == [1.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize("delta", [1e-3, 4e-3])
def test_finding_three_axis_angle_of_a_matrix_is_pi_within_its_0_01_threshold_of_pi(
        built, delta):
    """A rotation by π − δ whose matrix is symmetric to 0.01 entrywise takes the branch for
    θ = π: the angle is Math.PI exactly, an error of δ in the angle (the reference's is
    π − δ), and the axis comes from the diagonal as if θ were π."""
    R = _reference("SO3", "exp", [(np.pi - delta) * U])
    want = _reference("SO3", "to_axis_angle", [R])[0]
    assert want[3] == pytest.approx(np.pi - delta, rel=1e-15)
    got = _call("three", "SO3", "to_axis_angle", [R])[0]
    assert got[3] == np.pi
    assert _relerr(got, want) > 0.25 * delta


def test_three_axis_angle_of_a_matrix_is_accurate_away_from_its_thresholds(built):
    """Between its thresholds (θ from ~0.02 to π − 0.02) the acos formula: a few eps where θ is
    not small, the catalogue's [u, θ] with θ ∈ [0, π]."""
    phis = np.array([[0.5, -1.0, 0.25], [-2.0, 0.3, 1.1], [0.1, 0.2, -0.3]])
    R = _reference("SO3", "exp", [phis])
    want = _reference("SO3", "to_axis_angle", [R])
    got = _call("three", "SO3", "to_axis_angle", [R])
    assert np.all(_relerr_rows(got, want) < 4 * EPS)


def test_gate_on_the_interpolation_and_axis_angle_ops(built, cache):
    """The quick gate on the new ops: gl-matrix fails S³ interpolate in float64 where the
    unnormalised lerp is taken (small; near 2π, after the sign flip the ends are close), not in
    float32 nor from_axis_angle; three fails interpolate where the normalised lerp is taken
    (ends under 0.063 apart: small, medium, near 2π) and to_axis_angle below its identity
    threshold (subnormal, tiny, small), by the acos loss (medium) and at its π threshold."""
    want = {"gl-matrix": {("S3.interpolate.float64", r) for r in ("small", "near_2pi")},
            "three": ({("S3.interpolate.float64", r) for r in ("small", "medium", "near_2pi")}
                      | {("SO3.to_axis_angle.float64", r)
                         for r in ("subnormal", "tiny", "small", "medium", "near_pi")})}
    for name in NAMES:
        ops = sorted({op for _, op in OFFERED[name] & (_INTERPOLATION
                                                       | {("SO3", "to_axis_angle")})})
        run_ = runner.run(name, budget="quick", ops=ops, cache_dir=cache, progress=False)
        verdict = gate.judge(run_.results, bounds.Bounds(default=4))
        failed = {(c.case, c.regime) for c in verdict.failures}
        assert failed == want[name], name
        measured = {c.case for c in verdict.checks}
        assert len(measured) == (6 if name == "gl-matrix" else 4), measured  # float32 too


# ----------------------------------------------------------------------------------------------
# three.js Euler angles (Matrix4.makeRotationFromEuler, Euler.setFromRotationMatrix)

ANGLES = np.array([[0.4, -1.1, 2.9], [-2.5, 0.7, -0.3], [1.3, 1.2, -3.0]])


def _rebuild_eps(op, got, matrix):
    """The angle between the rotation ``got`` rebuilds and the reference's to_euler of
    ``matrix`` (verify.metrics: both rebuilt at 40 digits), in eps."""
    from verify.metrics import rebuild_errors

    ref = evaluate("SO3", op, [matrix], CONVENTION, dtype="float64")
    return rebuild_errors(op, got, ref.hi, ref.lo, "float64")


def test_three_order_abc_is_the_intrinsic_sequence_abc_both_ways(built):
    """Euler(x, y, z, 'ABC') is R_A R_B R_C ("three.js uses intrinsic rotations … Rx * Ry *
    Rz"): from_euler_<abc> with the angles moved into Euler's x, y, z slots is the reference's
    to a few eps (outside the canonical ranges too: no reduction), and to_euler of the matrix
    rebuilds it to a few eps, in the principal ranges (β = asin ∈ [−π/2, π/2])."""
    with WorkerClient.for_target("three") as client:
        for seq in THREE_ORDERS:
            want = _reference("SO3", f"from_euler_{seq}", [ANGLES])
            got = client.call("SO3", f"from_euler_{seq}", [ANGLES], "float64").output
            assert np.all(_relerr_rows(got, want) < 4 * EPS), seq
            back = client.call("SO3", f"to_euler_{seq}", [want], "float64").output
            assert np.all(_rebuild_eps(f"to_euler_{seq}", back, want) < 4), seq
            assert np.all(np.abs(back[:, 1]) <= np.pi / 2) and np.all(np.abs(back) <= np.pi)
    # a quarter turn about x alone, order XYZ: the (2, 1) entry is +1 (right-handed)
    R = _call("three", "SO3", "from_euler_xyz", [np.array([[np.pi / 2, 0.0, 0.0]])])
    assert abs(R.reshape(3, 3)[2, 1] - 1) < 2 * EPS


@pytest.mark.parametrize("seq", ["xyz", "zyx"])
def test_finding_three_takes_its_lock_branch_within_4_5e_4_of_the_lock(built, seq):
    """setFromRotationMatrix takes |sin β| ≥ 0.9999999 for the lock: at β = π/2 − 1e-4
    (sin β = 1 − 5e-9) it returns the third angle exactly 0 and a rotation 1e-4·|sin γ|-ish
    away from the input's: above 1e11 eps, where the reference decomposes it exactly (its
    third angle is the −0.7 the matrix was built with)."""
    angles = np.array([[0.3, np.pi / 2 - 1e-4, -0.7]])
    R = _reference("SO3", f"from_euler_{seq}", [angles])
    want = _reference("SO3", f"to_euler_{seq}", [R])[0]
    assert want[2] == pytest.approx(-0.7, rel=1e-12)
    got = _call("three", "SO3", f"to_euler_{seq}", [R])
    assert got[0, 2] == 0.0
    assert _rebuild_eps(f"to_euler_{seq}", got, R)[0] > 1e11


def test_three_at_the_exact_lock_returns_the_third_angle_zero(built):
    """Exactly at the lock (R = Rx(α) Ry(π/2): m13 = 1, m11 = m12 = m23 = m33 = 0) the lock
    branch is the declared choice, euler_lock = third_zero: (α, π/2, 0), α = atan2(m32, m22),
    the reference's decomposition to an eps."""
    c, s = 0.6, 0.8
    R = np.array([[0.0, 0.0, 1.0, s, c, 0.0, -c, s, 0.0]])
    want = _reference("SO3", "to_euler_xyz", [R])[0]
    assert want[1] == np.pi / 2 and want[2] == 0.0
    got = _call("three", "SO3", "to_euler_xyz", [R])[0]
    assert got[1] == np.pi / 2 and got[2] == 0.0
    assert abs(got[0] - want[0]) <= 2 * EPS


def test_gate_fails_three_to_euler_near_the_lock_only(built, cache):
    """The quick gate on from_euler_zyx and to_euler_zyx: only to_euler's near_lock regime
    fails (the lock branch within 4.5e-4 of the lock, the asin's lost digits just outside it,
    1e12 eps at worst); at the exact lock, near the identity, generic, and from_euler in every
    regime (outside the ranges too) within 4 eps."""
    run_ = runner.run("three", budget="quick", ops=["from_euler_zyx", "to_euler_zyx"],
                      cache_dir=cache, progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    assert {(c.case, c.regime) for c in verdict.failures} == {
        ("SO3.to_euler_zyx.float64", "near_lock")}
    assert {c.regime for c in verdict.checks if c.case == "SO3.from_euler_zyx.float64"} == {
        "generic", "near_lock", "at_lock", "near_identity", "outside_range"}


# ----------------------------------------------------------------------------------------------
# Reproducers

def test_snippet_kernels_are_the_drivers_functions_and_inputs_are_exact_literals():
    text = SOURCE.read_text()
    for name in NAMES:
        for group, op in sorted(OFFERED[name]):
            sizes = catalogue.input_sizes(group, op, CONVENTION)
            values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
                      for k, s in enumerate(sizes)]
            source = snippet(name, group, op, "float64", [[v.hex() for v in vs]
                                                          for vs in values])
            kernel = re.search(r"^function (k_\w+)\(", source, re.M).group(1)
            assert kernel_source(kernel) in source and kernel_source(kernel) in text
            assert f"{kernel}({', '.join(f'in{k}' for k in range(len(sizes)))}, out);" in source
            for vs in values:
                for v in vs:
                    bits = struct.unpack("<Q", struct.pack("<d", v))[0]
                    assert f"0x{bits:016x}n,  // {v.hex()}" in source
    assert "0x3f800000,  // 0x1p+0" in snippet(
        "gl-matrix", "S3", "exp", "float32", [["0x1p+0", "0x0p+0", "0x0p+0"]])
    with pytest.raises(KeyError, match="does not offer S3.exp"):
        snippet("three", "S3", "exp", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        snippet("three", "S3", "act", "float32", [["0x0.0p+0"] * 4, ["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="not a float32 value"):
        snippet("gl-matrix", "S3", "exp", "float32", [["0x1.0000000000001p+0"] * 3])
    with pytest.raises(ValueError, match="takes 1 input"):
        snippet("gl-matrix", "S3", "log", "float64", [])
    with pytest.raises(KeyError, match="not a JavaScript driver target"):
        snippet("babylon", "S3", "log", "float64", [["0x0.0p+0"] * 4])


def _run_snippet(tmp_path: Path, stem: str, source: str) -> list[str]:
    """Run a reproducer beside a link to the driver's node_modules (the locked packages)."""
    where = tmp_path / stem
    where.mkdir()
    (where / "node_modules").symlink_to(JS_DIR / "node_modules", target_is_directory=True)
    (where / "repro.mjs").write_text(source)
    return subprocess.run(["node", "repro.mjs"], cwd=where, capture_output=True, text=True,
                          check=True, timeout=60).stdout.split()


def test_snippets_reproduce_the_drivers_outputs_bit_for_bit(built, tmp_path):
    """The reproducers of the quat.ln, slerp and axis–angle findings, and of ops with matrices
    both ways, scalars, axes and angles, and both dtypes, run under node, print what the driver
    returned, bit for bit."""
    R = _reference("SO3", "exp", [np.array([[0.4, -1.1, 2.9]])])
    q = _reference("S3", "exp", [np.array([[0.4, -1.1, 2.9]])])
    X = _reference("SE3", "exp", [np.array([[0.4, -1.1, 2.9, 3.0, -0.25, 7.5]])])
    cases = {
        "glm_s3_log": ("gl-matrix", "S3", "log", "float64", [np.array([[1e-200, 0, 0, 1.0]])]),
        "glm_s3_exp_f32": ("gl-matrix", "S3", "exp", "float32",
                           [np.array([[0.5, -2.0, 1e-40]], dtype="float32")]),
        "glm_to_quaternion_f32": ("gl-matrix", "SO3", "to_quaternion", "float32",
                                  [R.astype("float32")]),
        "glm_from_quaternion": ("gl-matrix", "SO3", "from_quaternion", "float64", [q]),
        "three_to_quaternion": ("three", "SO3", "to_quaternion", "float64", [R]),
        "three_compose": ("three", "SO3", "compose", "float64", [R, R.T.reshape(1, 9).copy()]),
        "three_s3_act": ("three", "S3", "act", "float64", [q, np.array([[1.0, -2.0, 0.5]])]),
        "glm_se3_inverse_f32": ("gl-matrix", "SE3", "inverse", "float32", [X.astype("float32")]),
        "glm_interpolate_finding": ("gl-matrix", "S3", "interpolate", "float64",
                                    _ends(1e-3, 0.3)),
        "glm_interpolate_f32": ("gl-matrix", "S3", "interpolate", "float32",
                                [a.astype("float32") for a in _ends(1.0, -2.5)]),
        "glm_s3_from_axis_angle": ("gl-matrix", "S3", "from_axis_angle", "float64",
                                   [U, np.array([[2.5]])]),
        "glm_so3_from_axis_angle_f32": ("gl-matrix", "SO3", "from_axis_angle", "float32",
                                        [U.astype("float32"), np.array([[-2.5]], "float32")]),
        "three_interpolate_finding": ("three", "S3", "interpolate", "float64",
                                      _ends(0.05, 0.3)),
        "three_s3_from_axis_angle": ("three", "S3", "from_axis_angle", "float64",
                                     [U, np.array([[2.5]])]),
        "three_so3_from_axis_angle": ("three", "SO3", "from_axis_angle", "float64",
                                      [U, np.array([[-2.5]])]),
        "three_to_axis_angle_near_pi": ("three", "SO3", "to_axis_angle", "float64",
                                        [_reference("SO3", "exp", [(np.pi - 1e-3) * U])]),
        "three_to_axis_angle": ("three", "SO3", "to_axis_angle", "float64", [R]),
        "three_from_euler_zxy": ("three", "SO3", "from_euler_zxy", "float64", [ANGLES[:1]]),
        "three_to_euler_lock_branch": ("three", "SO3", "to_euler_zyx", "float64", [
            _reference("SO3", "from_euler_zyx", [np.array([[0.3, np.pi / 2 - 1e-4, -0.7]])])]),
        "three_to_euler_yzx": ("three", "SO3", "to_euler_yzx", "float64", [R]),
        "three_se3_compose": ("three", "SE3", "compose", "float64", [X, X]),
    }
    for stem, (name, group, op, dtype, inputs) in cases.items():
        got = _call(name, group, op, inputs, dtype)[0]
        source = snippet(name, group, op, dtype, [[float(v).hex() for v in a[0]] for a in inputs])
        words = _run_snippet(tmp_path, stem, source)
        bits = [int(w, 16) for w in words[1::2]]
        uint = np.uint64 if dtype == "float64" else np.uint32
        assert bits == got.view(uint).tolist(), stem
    assert len(set(got.tolist())) > 3  # a matrix with entries in every place


def _regression_test(name, group, op, inputs, regime):
    """The report's Node regression test (verify.report.issues) for a finding at ``inputs``,
    the expected value the reference's."""
    from verify.report import issues

    want = _reference(group, op, inputs)[0]
    rep = {"expected_hi": [float(v).hex() for v in want], "condition": 1.0}
    case = f"{group}.{op}.float64"
    record = {"targets": [{"name": name, "driver": {"language": "JavaScript"}}],
              "findings": [{"reproducer": rep, "case": case, "regime": regime,
                            "dtype": "float64"}]}
    source = snippet(name, group, op, "float64", [[float(v).hex() for v in a[0]]
                                                  for a in inputs])
    defect = {"snippet": source, "reproducer": rep, "findings": [0], "cases": [case],
              "regimes": [regime], "target": name}
    return issues.regression_test(record, defect)


def test_the_reports_node_regression_test_fails_on_the_defect_and_passes_where_right(
        built, tmp_path):
    """`node --test` on the bug report's regression test: quat.ln's zero Log of a tiny
    rotation, three's π for a rotation by π − 1e-3 and its slerp's lerp branch fail it; an
    accurate S³ Exp and three's slerp in its spherical branch pass it (expected values from
    the reference)."""
    R = _reference("SO3", "exp", [(np.pi - 1e-3) * U])
    cases = {"defect": ("gl-matrix", "S3", "log", [np.array([[1e-200, -3e-201, 0.0, 1.0]])],
                        "tiny"),
             "accurate": ("gl-matrix", "S3", "exp", [np.array([[0.3, -1.2, 0.7]])], "medium"),
             "axis_angle_defect": ("three", "SO3", "to_axis_angle", [R], "near_pi"),
             "slerp_defect": ("three", "S3", "interpolate", _ends(0.05, 0.3), "medium"),
             "slerp_accurate": ("three", "S3", "interpolate", _ends(0.2, 0.3), "medium")}
    status = {}
    for stem, (name, group, op, inputs, regime) in cases.items():
        lang, source = _regression_test(name, group, op, inputs, regime)
        assert lang == "javascript" and "console.log" not in source
        where = tmp_path / stem
        where.mkdir()
        (where / "node_modules").symlink_to(JS_DIR / "node_modules", target_is_directory=True)
        (where / "repro.test.mjs").write_text(source)
        proc = subprocess.run(["node", "--test", "repro.test.mjs"], cwd=where,
                              capture_output=True, text=True, timeout=60)
        status[stem] = (proc.returncode, proc.stdout + proc.stderr)
    for stem in ("accurate", "slerp_accurate"):
        assert status[stem][0] == 0, status[stem][1]
    for stem in ("defect", "axis_angle_defect", "slerp_defect"):
        assert status[stem][0] == 1, status[stem][1]
    assert "relative error 1 above" in status["defect"][1]
