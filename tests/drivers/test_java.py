"""The Java driver (verify/drivers/java: Apache Commons Math, target commons-math, and Apache
Commons Geometry, target commons-geometry) end to end through the worker protocol.

The launcher is written by `make drivers`; the fixture runs the driver's own Makefile
(incremental: a no-op when it is built; Maven fetches the pinned library and plugins the first
time) and skips, saying why, only when java or mvn is missing. Every expected number comes from
the reference or is exact by construction (a transpose, sign flips, a bit pattern), never from
the driver. The snippets are compiled with javac against the library's jars (commons-math3's
from the local Maven repository, where the driver's build put it; Commons Geometry's and its
dependencies' from the build's target/lib) and run.
"""

from __future__ import annotations

import importlib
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
from reference.precise import evaluate
from verify import bounds, gate, runner
from verify.drivers import java_targets
from verify.drivers.java_targets import CONVENTION, SOURCE, THRESHOLD, ops_of, snippet
from verify.report import collect, issues
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
JAVA_DIR = ROOT / "verify" / "drivers" / "java"
NAME = "commons-math"
AXIS_ANGLE = {(g, o) for g in ("SO3", "S3") for o in ("from_axis_angle", "to_axis_angle")}
SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
FROM_EULER = {("SO3", f"from_euler_{q}") for q in SEQUENCES}
EULER = FROM_EULER | {("SO3", f"to_euler_{q}") for q in SEQUENCES}
OFFERED = ({("SO3", o) for o in ("to_quaternion", "from_quaternion", "compose", "inverse", "act")}
           | {("S3", o) for o in ("compose", "inverse", "act", "adjoint")} | AXIS_ANGLE | EULER)
U = np.array([[1.0, -2.0, 2.0]]) / 3.0  # a unit axis (to rounding)
EPS = np.finfo(float).eps
# the gate's worst S3.act input (small regime): q, p
ACT_Q = [float.fromhex(h) for h in ("0x1.ffffd3defe7e9p-1", "-0x1.47431039eae1ap-10",
                                    "0x1.cc13d74c9ac36p-11", "-0x1.1ffc016efb2e1p-11")]
ACT_P = [float.fromhex(h) for h in ("0x1.0e2dcb8c900aep-16", "-0x1.d1ebdbc1d30b6p-21",
                                    "-0x1.11a63809af639p-18")]


def _tools() -> list[str]:
    return [tool for tool in ("java", "javac", "mvn") if shutil.which(tool) is None]


@pytest.fixture(scope="module")
def built():
    """The commons-math launcher, written by the driver's Makefile if needed."""
    missing = _tools()
    if missing:
        pytest.skip(f"the Java driver cannot be built here: {' and '.join(missing)} not on "
                    f"PATH (a JDK >= 17 and Maven are needed)")
    proc = subprocess.run(["make", "-s", "-C", str(JAVA_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        pytest.fail(f"make -C {JAVA_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    # the build record is read when the module is imported: again, now that the launcher exists
    importlib.reload(java_targets)
    return checks.built_drivers([NAME])[NAME]


def _reference(group, op, inputs):
    return evaluate(group, op, inputs, CONVENTION).rounded


def _relerr(got, want):
    return np.linalg.norm(got - want, axis=-1) / np.linalg.norm(want, axis=-1)


def _call(group, op, *inputs):
    with WorkerClient.for_target(NAME) as client:
        res = client.call(group, op, [np.atleast_2d(np.asarray(x, dtype=float))
                                      for x in inputs])
    assert res.ok, res.failure
    return res.output


# ----------------------------------------------------------------------------------------------
# The handshake, the conventions, a standard run


def test_handshake_declares_the_target_its_build_and_its_ops(built):
    with WorkerClient.for_target(NAME) as client:
        info = client.info
        assert info.name == NAME
        assert info.version == java_targets.pinned_version() == "3.6.1"
        assert info.convention == CONVENTION
        assert info.dtypes == ("float64",)
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "java"
        for key in ("java", "jvm", "commons-math3", "library"):
            assert client.worker[key] == built.build[key]
    assert built.build["commons-math3"] == java_targets.pinned_version()
    assert built.build["library"] == f"Apache Commons Math {java_targets.pinned_version()}"
    # the JVM that serves is the one on PATH that the launcher names
    version = subprocess.run(["java", "-version"], capture_output=True, text=True,
                             timeout=60).stderr
    assert built.build["java"] in version
    assert shutil.which("java") in built.path.read_text()


def test_the_hello_names_the_commons_math_call_of_every_op(built):
    status, replies, _ = session(built.path, b"")
    assert status == 0
    (hello, _), = replies
    calls = {(o["group"], o["op"]): o["call"] for o in hello["target"]["ops"]}
    assert calls[("SO3", "to_quaternion")].startswith("new Rotation(m, 1e-10)")
    assert calls[("SO3", "from_quaternion")] == calls[("S3", "adjoint")]
    assert calls[("S3", "compose")] == "Rotation.applyTo(Rotation), conjugated"
    assert calls[("SO3", "compose")] == "Array2DRowRealMatrix.multiply"


def test_snippets_cover_exactly_the_offered_ops():
    assert set(ops_of(NAME)) == OFFERED


def test_declared_conventions_match_what_the_driver_computes(built):
    assert [str(m) for m in check_conventions(NAME)] == []


def test_quaternions_are_hamiltons_although_rotations_are_their_conjugates(built):
    """Rotation's quaternion is the conjugate of Hamilton's; the driver's sign flips make each
    op Hamilton's: a quarter turn about z takes x to y by S³ act and by the matrix of the
    quaternion, whose (1, 0) entry is +1."""
    h = np.sqrt(0.5)
    q = np.array([[h, 0.0, 0.0, h]])
    assert np.abs(_call("S3", "act", q, [1.0, 0.0, 0.0]) - [0.0, 1.0, 0.0]).max() < 2 * EPS
    R = _call("SO3", "from_quaternion", q).reshape(3, 3)
    assert abs(R[1, 0] - 1) < 2 * EPS and abs(R[0, 1] + 1) < 2 * EPS
    assert np.abs(_call("SO3", "to_quaternion", R.reshape(1, 9)) - q).max() < 2 * EPS


def test_standard_run_has_outputs_for_every_offered_case(built):
    run_ = checks.check_standard_run(NAME, None, OFFERED, ("float64",))
    for c in run_.cases:
        if c.result.skipped:
            if (c.case.group, c.case.op) in OFFERED:
                assert c.case.dtype == "float32" and c.result.skipped == "float32 not supported"
            else:
                assert c.result.skipped == "not offered by the target"


# ----------------------------------------------------------------------------------------------
# Transport: inputs reach Commons Math and outputs leave it bit for bit


def test_so3_inverse_moves_every_bit_pattern_unchanged(built):
    """Array2DRowRealMatrix.transpose copies entries: every bit pattern, NaN payloads and
    subnormals included, must come back transposed, never converted."""
    rng = np.random.default_rng(11)
    bits = rng.integers(0, np.iinfo(np.uint64).max, size=(6, 9), dtype=np.uint64,
                        endpoint=True)
    bits[0, :4] = np.array([1, 0x7FF0000000000001, 0, 0x8000000000000000], dtype=np.uint64)
    with WorkerClient.for_target(NAME) as client:
        res = client.call("SO3", "inverse", [bits.view(np.float64)])
    assert res.ok, res.failure
    want = bits.reshape(6, 3, 3).transpose(0, 2, 1).reshape(6, 9)
    assert np.array_equal(res.output.view(np.uint64), want)


def test_s3_inverse_is_the_conjugate_by_sign_flips_only(built):
    """revert() is (−q0, q1, q2, q3) of Rotation's (conjugated) quaternion, negated whole by
    the driver: the output is q̄ exactly, −0 and subnormals included (finite values: a NaN's
    sign after negation is the JVM's business)."""
    rng = np.random.default_rng(5)
    bits = rng.integers(0, 0x7FEFFFFFFFFFFFFF, size=(8, 4), dtype=np.uint64)
    bits[0] = [0, 0x8000000000000000, 1, 0x8000000000000001]
    bits[1:] |= rng.integers(0, 2, size=(7, 4), dtype=np.uint64) << np.uint64(63)
    got = _call("S3", "inverse", bits.view(np.float64)).view(np.uint64)
    want = bits ^ np.array([0, 1, 1, 1], dtype=np.uint64) << np.uint64(63)
    assert np.array_equal(got, want)


# ----------------------------------------------------------------------------------------------
# Bad input: clear errors; malformed calls and streams


def test_a_matrix_that_is_no_rotation_is_refused_naming_why(built):
    """The matrix constructor throws NotARotationMatrixException: for a reflection (the closest
    orthogonal matrix has determinant −1) and for a NaN matrix (its correction never
    converges); the call's error names the exception and its message."""
    reflection = np.diag([1.0, 1.0, -1.0]).reshape(1, 9)
    messages = [call(1, "SO3", "to_quaternion", "float64", [reflection]),
                call(2, "SO3", "to_quaternion", "float64", [np.full((1, 9), np.nan)]),
                call(3, "SO3", "to_quaternion", "float64", [np.eye(3).reshape(1, 9)])]
    status, replies, _ = session(built.path, b"".join(messages))
    assert status == 0
    (det, _), (nan, _), (result, payload) = replies[1:]
    exception = "SO3.to_quaternion raised " \
        "org.apache.commons.math3.geometry.euclidean.threed.NotARotationMatrixException: "
    assert (det["type"], det["id"], det["kind"]) == ("error", 1, "exception")
    assert det["message"] == exception + "the closest orthogonal matrix has a negative " \
        "determinant -1"
    assert "k_so3_to_quaternion" in det["traceback"]
    assert (nan["type"], nan["id"], nan["kind"]) == ("error", 2, "exception")
    assert nan["message"] == exception + "unable to orthogonalize matrix in 10 iterations"
    # the worker keeps serving
    assert result["type"] == "result"
    assert np.frombuffer(payload, "<f8").tolist() == [1.0, 0.0, 0.0, 0.0]


def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built):
    R = np.eye(3).reshape(1, 9)
    header = checks.check_malformed_calls(
        built.path, ("Sim3", "exp", 7, "target 'commons-math' does not offer Sim3.exp"),
        id_says="'id' must be an integer, got \"three\"",
        ping_says="unknown message type \"ping\"",
        extra=[(call(9, "SO3", "inverse", "float64", [R], sizes=[9.0]), "'sizes' = [9.0]"),
               (call(10, "S3", "act", "float64", [np.zeros((1, 4))], sizes=[4]),
                "'sizes' = [4]; S3.act takes [4, 3]")])
    assert isinstance(header["seconds"], float)


def test_an_id_that_is_not_an_integer_literal_is_refused_and_echoed(built):
    R = np.eye(3).reshape(1, 9)
    status, replies, _ = session(built.path, call(1.0, "SO3", "inverse", "float64", [R]))
    assert status == 0
    (header, _), = replies[1:]
    assert (header["type"], header["id"], header["kind"]) == ("error", 1.0, "bad_request")
    assert header["message"] == "call field 'id' must be an integer, got 1.0"


def test_float32_is_refused_by_the_float64_only_library(built):
    status, replies, _ = session(built.path,
                                 call(1, "S3", "act", "float32", [np.zeros((1, 4)),
                                                                  np.zeros((1, 3))]))
    assert status == 0
    (header, _), = replies[1:]
    assert header["kind"] == "unsupported"
    assert header["message"] == ("target 'commons-math' does not support float32 for S3.act "
                                 "(supports float64)")


def test_an_empty_batch_is_answered(built):
    status, replies, _ = session(built.path, call(3, "S3", "compose", "float64",
                                                  [np.zeros((0, 4)), np.zeros((0, 4))]))
    assert status == 0
    (header, payload), = replies[1:]
    assert (header["type"], header["n"], header["m"], payload) == ("result", 0, 4, b"")


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (b"definitely not a frame", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", (1 << 20) + 1), "header length 1048577 outside"),
    (frame(b'{"type": "\xff", "nbytes": 0}'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "nbytes": 0} {}'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "nbytes": -1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 2e1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 99999999999}'), "more than the 1073741824 accepted"),
    (frame(b'{"type": "call", "nbytes": 99999999999999999999999}'),
     "more than the 1073741824 accepted"),
    (frame(b'{"type": "call", "nbytes": 1073741824}'), "stream ended inside a message"),
    (b"LVWP\x10\x00", "stream ended inside a message (after 6 of 8 bytes)"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({NAME: built.path}, data, says)


def test_unknown_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(
        built.path, extra={"nested": [1, {"a": None}]},
        note="caf\u00e9 \\\"q\\\" \ud83d\ude00", big=1e308, small=-1.5e-300)


def test_command_line_build_info_and_usage(built):
    info = subprocess.run([str(built.path), "--build-info"], capture_output=True, text=True,
                          timeout=60, check=True).stdout
    assert json.loads(info) == json.loads((built.path.parent / f"{NAME}.json").read_text())
    usage = subprocess.run([str(built.path), "--bogus"], capture_output=True, text=True,
                           timeout=60)
    assert usage.returncode == 2 and "usage:" in usage.stderr and usage.stdout == ""


# ----------------------------------------------------------------------------------------------
# The build


def test_build_is_incremental(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(JAVA_DIR)], capture_output=True,
                          timeout=60).returncode == 0


def test_without_java_or_mvn_the_makefile_says_why_and_builds_nothing(built):
    """JAVA and MVN emptied, and apt-get replaced by `false` (so nothing is installed): the
    Makefile says what is missing, that it could not install it, and runs no mvn."""
    proc = subprocess.run(["make", "-C", str(JAVA_DIR), "JAVA=", "MVN=", "APTGET=false"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert "java driver: java/mvn not found" in proc.stdout
    assert "could not install java and maven; not built." in proc.stdout
    assert "mvn" not in proc.stdout.replace("java/mvn", "").replace("MVN=", "")


def test_pom_pins_the_library_and_every_plugin():
    pom = (JAVA_DIR / "pom.xml").read_text()
    plugins = re.findall(r"<plugin>(.*?)</plugin>", pom, re.S)
    assert len(plugins) >= 4
    for p in plugins:
        assert re.search(r"<version>\d+(\.\d+)+</version>", p), p
    assert "<commons-math3.version>3.6.1</commons-math3.version>" in pom
    # nothing built is committed
    tracked = subprocess.run(["git", "ls-files", str(JAVA_DIR)], capture_output=True, text=True,
                             cwd=ROOT, timeout=60).stdout.split()
    assert not [t for t in tracked if "/target/" in t or t.endswith(".jar")]


# ----------------------------------------------------------------------------------------------
# Findings, against the reference


def test_finding_s3_act_with_normalisation_is_past_4_eps_near_the_identity(built):
    """applyTo(Vector3D) of new Rotation(q, needsNormalization = true) (the catalogue's
    R(q/‖q‖) p): at the gate's worst small-angle input the output is 4.7 eps from the
    reference, past the default bound of 4 eps (the normalisation's rounding, then
    2 (q0 (x q0 − …) + s q1) − x)."""
    want = _reference("S3", "act", [np.array([ACT_Q]), np.array([ACT_P])])
    got = _call("S3", "act", ACT_Q, ACT_P)
    err = _relerr(got, want)[0] / EPS
    assert 4 < err < 6, err


def test_gate_fails_commons_math_only_on_s3_act_in_the_small_regime(built):
    run_ = runner.run(NAME, budget="quick", groups=["S3"], ops=["act", "compose"],
                      dtypes=["float64"], progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == {("S3.act.float64", "small")}


def test_to_quaternion_near_pi_takes_the_w_nonnegative_representative(built):
    """Near θ = π mat2quat takes another branch (trace ≤ −0.19), whose q0 may come out
    negative; the driver's output is the catalogue's w ≥ 0 representative, accurate."""
    axis = np.array([[1.0, -2.0, 2.0], [0.0, 0.6, -0.8], [-3.0, 0.0, 4.0]])
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    phi = axis * (np.pi - np.array([[1e-3], [0.3], [1e-6]]))
    R = _reference("SO3", "exp", [phi])
    want = _reference("SO3", "to_quaternion", [R])
    got = _call("SO3", "to_quaternion", R)
    assert np.all(got[:, 0] >= 0)
    assert np.all(_relerr(got, want) < 4 * EPS)


def _rows(got, want):
    return np.linalg.norm(got - want, axis=1) / np.linalg.norm(want, axis=1)


def _calls(target, *calls):
    """The outputs of several calls (group, op, *inputs) made in one worker session (one JVM
    start, not one a call)."""
    out = []
    with WorkerClient.for_target(target) as client:
        for group, op, *inputs in calls:
            res = client.call(group, op, [np.atleast_2d(np.asarray(x, dtype=float))
                                          for x in inputs])
            assert res.ok, res.failure
            out.append(res.output)
    return out


def test_axis_angle_is_vector_operator_and_hamiltons_after_the_sign_flips(built):
    """new Rotation(axis, angle, VECTOR_OPERATOR) turns vectors by the angle about the axis: a
    quarter turn about +z takes +x to +y (the matrix's (1, 0) entry is +1) and, its vector part
    negated, is Hamilton's (√½, 0, 0, √½); the constructor normalises the axis (length 2 gives
    the same); getAxis(VECTOR_OPERATOR)/getAngle() give the w ≥ 0 representative's (u, θ), so
    −q gives (0, 0, 1, π/2) too."""
    h = np.sqrt(0.5)
    z = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    quarter = np.full((2, 1), np.pi / 2)
    R, q, aa = _calls(NAME, ("SO3", "from_axis_angle", z, quarter),
                      ("S3", "from_axis_angle", z, quarter),
                      ("S3", "to_axis_angle", [[h, 0.0, 0.0, h], [-h, 0.0, 0.0, -h]]))
    for m in R.reshape(2, 3, 3):
        assert abs(m[1, 0] - 1) < 2 * EPS and abs(m[0, 1] + 1) < 2 * EPS
    assert np.abs(q - [h, 0.0, 0.0, h]).max() < 2 * EPS
    assert np.abs(aa - [0.0, 0.0, 1.0, np.pi / 2]).max() < 2 * EPS


def test_axis_angle_ops_are_accurate_at_generic_angles(built):
    """From and to axis–angle at angles of every size away from 0 (from: any sign and beyond
    2π; to: θ ∈ [0, π] from the reference's to_axis_angle), to a few eps."""
    angles = np.array([[-7.0], [0.3], [3.0], [np.pi], [5.0], [1e-150]])
    axes = np.repeat(U, len(angles), axis=0)
    phis = np.array([[0.5, -1.0, 0.25], [-2.0, 0.3, 1.1], [1e-3, 2e-3, -3e-3], [1e-150, 0, 0]])
    X = {group: _reference(group, "exp", [phis]) for group in ("SO3", "S3")}
    calls = [(g, "from_axis_angle", axes, angles) for g in ("SO3", "S3")]
    calls += [(g, "to_axis_angle", X[g]) for g in ("SO3", "S3")]
    for (group, op, *inputs), got in zip(calls, _calls(NAME, *calls)):
        want = _reference(group, op, inputs)
        assert np.all(_rows(got, want) < 4 * EPS), (group, op)


def test_finding_get_axis_is_plus_x_when_the_squared_sine_underflows(built):
    """getAxis tests q1² + q2² + q3² == 0 and returns +x (getAngle then 2 asin(0) = 0): below
    |v| ≈ 1.5e-162 the squares underflow and the axis of a rotation by θ = 1e-170, 1e-200,
    1e-300 about u = (1, −2, 2)/3 is lost (the reference's is u, θ kept), a relative error of
    ‖u − eₓ‖ = 2/√3; at θ = 1e-150 the squares are normal and the output is the reference's."""
    thetas = np.array([[1e-170], [1e-200], [1e-300], [1e-150]])
    X = {g: _reference(g, "exp", [thetas * U]) for g in ("SO3", "S3")}
    outs = _calls(NAME, *((g, "to_axis_angle", X[g]) for g in ("SO3", "S3")))
    for group, got in zip(("SO3", "S3"), outs):
        want = _reference(group, "to_axis_angle", [X[group]])
        assert np.abs(want[:, :3] - U).max() < 2 * EPS
        assert want[:, 3] == pytest.approx(thetas[:, 0], rel=1e-9)
        assert got[:3].tolist() == [[1.0, 0.0, 0.0, 0.0]] * 3, group
        assert _rows(got[3:], want[3:])[0] < 4 * EPS
        assert _rows(got[:3], want[:3]) == pytest.approx([2 / np.sqrt(3)] * 3)


def test_the_declared_axis_angle_conventions_are_the_calls_the_driver_makes(built):
    """java_targets.CONVENTIONS has an entry for every axis–angle op of both targets, and its
    call is the one the driver's hello names for that op."""
    calls = {}
    for name in (NAME, java_targets.GEOMETRY):
        status, replies, _ = session(checks.built_drivers([name])[name].path, b"")
        assert status == 0
        calls |= {(name, o["group"], o["op"]): o["call"] for o in replies[0][0]["target"]["ops"]}
    axis_angle = {k for k in calls if k[2] in ("from_axis_angle", "to_axis_angle")
                  or "_euler_" in k[2]}
    assert set(java_targets.CONVENTIONS) == axis_angle
    for key, conv in java_targets.CONVENTIONS.items():
        assert conv["call"] == calls[key], key
        assert all(path.endswith(".java") and line for path, line in conv["source"])
    assert java_targets.AXIS_ANGLE_CONVENTION in java_targets.kernel_source(
        "k_so3_from_axis_angle")


def test_the_declared_axis_angle_source_lines_are_in_the_libraries_sources():
    """Each line CONVENTIONS cites is a line of the pinned library's source, read from its
    -sources.jar in the local Maven repository (fetched by `mvn dependency:sources`; skipped,
    saying so, where that jar is not there: the driver's build does not need it)."""
    import zipfile

    m2 = Path.home() / ".m2" / "repository" / "org" / "apache" / "commons"
    jars = {NAME: m2 / "commons-math3" / "3.6.1" / "commons-math3-3.6.1-sources.jar",
            java_targets.GEOMETRY: (m2 / "commons-geometry-euclidean" / "1.0"
                                    / "commons-geometry-euclidean-1.0-sources.jar")}
    missing = [str(j) for j in jars.values() if not j.is_file()]
    if missing:
        pytest.skip(f"no sources jar to read the cited lines from: {', '.join(missing)}")
    for (name, *_), conv in java_targets.CONVENTIONS.items():
        with zipfile.ZipFile(jars[name]) as z:
            for path, line in conv["source"]:
                member, = (n for n in z.namelist() if n.endswith("/" + path))
                text = z.read(member).decode("utf-8")
                assert line in {ln.strip() for ln in text.splitlines()}, (name, path, line)


def test_a_zero_axis_is_refused_naming_why(built):
    """new Rotation(axis, angle, …) throws MathIllegalArgumentException for an axis of norm 0;
    the call's error says so, and the worker keeps serving."""
    messages = [call(1, "SO3", "from_axis_angle", "float64",
                     [np.zeros((1, 3)), np.array([[0.5]])]),
                call(2, "S3", "from_axis_angle", "float64",
                     [np.array([[0.0, 0.0, 1.0]]), np.array([[0.0]])])]
    status, replies, _ = session(built.path, b"".join(messages))
    assert status == 0
    (error, _), (result, payload) = replies[1:]
    assert (error["type"], error["id"], error["kind"]) == ("error", 1, "exception")
    assert error["message"].startswith("SO3.from_axis_angle raised org.apache.commons.math3."
                                       "exception.MathIllegalArgumentException: ")
    assert "zero norm for rotation axis" in error["message"]
    assert np.frombuffer(payload, "<f8").tolist() == [1.0, -0.0, -0.0, -0.0]


def test_gate_fails_commons_math_axis_angle_only_where_the_squares_underflow(built):
    run_ = runner.run(NAME, budget="quick", ops=["from_axis_angle", "to_axis_angle"],
                      progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == {(f"{g}.to_axis_angle.float64", r) for g in ("SO3", "S3")
                      for r in ("subnormal", "tiny")}
    assert len({c.case for c in verdict.checks}) == 4


# ----------------------------------------------------------------------------------------------
# Euler angles: new Rotation(RotationOrder, VECTOR_OPERATOR, a1, a2, a3), getAngles

ANGLES = np.array([[0.4, -1.1, 2.9], [-2.5, 0.7, -0.3], [1.3, 1.2, -3.0]])


def _rebuild_eps(op, got, matrix):
    """The angle between the rotation ``got`` rebuilds and the reference's to_euler of
    ``matrix`` (verify.metrics: both rebuilt at 40 digits), in eps."""
    from verify.metrics import rebuild_errors

    ref = evaluate("SO3", op, [matrix], CONVENTION, dtype="float64")
    return rebuild_errors(op, got, ref.hi, ref.lo, "float64")


def test_euler_orders_are_the_intrinsic_sequences_with_vector_operator(built):
    """new Rotation(RotationOrder.ABC, VECTOR_OPERATOR, a1, a2, a3) is R_A(a1) R_B(a2) R_C(a3)
    (r1.compose(r2.compose(r3))): the reference's from_euler_abc to a few eps, for all 12
    orders and angles outside the canonical ranges; getAngles of the matrix rebuilds it (to
    16 eps: the matrix constructor's correction and the quaternion lie between), in the
    principal ranges (β ∈ [−π/2, π/2] Cardan, [0, π] Euler)."""
    with WorkerClient.for_target(NAME) as client:
        for seq in SEQUENCES:
            want = _reference("SO3", f"from_euler_{seq}", [ANGLES])
            got = client.call("SO3", f"from_euler_{seq}", [ANGLES]).output
            assert np.all(_relerr(got, want) < 4 * EPS), seq
            back = client.call("SO3", f"to_euler_{seq}", [want]).output
            assert np.all(_rebuild_eps(f"to_euler_{seq}", back, want) < 16), seq
            low, high = (0.0, np.pi) if seq[0] == seq[2] else (-np.pi / 2, np.pi / 2)
            assert np.all((back[:, 1] >= low) & (back[:, 1] <= high)), seq
            assert np.all(np.abs(back) <= np.pi), seq


def test_finding_get_angles_throws_within_1e_10_of_the_lock_a_nan_for_that_point_only(built):
    """getAngles throws CardanEulerSingularityException where |sin β| > 0.9999999999 (β within
    ~1.4e-5 of ±π/2) and, for a proper sequence, |cos β| beyond it (β near 0, the identity
    included): the driver returns NaN for those points and the others of the batch are
    measured. The reference decomposes each of them (finite angles, rebuilding the input)."""
    cases = {"zyx": np.array([[0.3, np.pi / 2 - 1e-5, -0.7], [0.3, 1.0, -0.7],
                              [-2.0, -np.pi / 2, 0.4]]),
             "zxz": np.array([[0.3, 1e-6, -0.7], [0.3, 1.0, -0.7], [1.0, np.pi - 1e-7, 2.0]])}
    for seq, angles in cases.items():
        R = _reference("SO3", f"from_euler_{seq}", [angles])
        want = _reference("SO3", f"to_euler_{seq}", [R])
        assert np.all(np.isfinite(want))
        got = _call("SO3", f"to_euler_{seq}", R)
        assert np.isnan(got[[0, 2]]).all(), seq
        assert _rebuild_eps(f"to_euler_{seq}", got[1:2], R[1:2])[0] < 4, seq
    # the identity is a lock of every proper sequence
    assert np.isnan(_call("SO3", "to_euler_zxz", np.eye(3).reshape(1, 9))).all()


def test_finding_get_angles_loses_digits_by_asin_just_outside_its_threshold(built):
    """Just past its 1e-10 threshold (β = π/2 − 2e-5 … 1e-4) getAngles answers, by asin of
    the rotated axis's entry, whose rounding is divided by cos β: rebuild errors of 1e3 to 1e5
    eps against the reference's decomposition."""
    angles = np.array([[0.3, np.pi / 2 - 2e-5, -0.7], [1.0, np.pi / 2 - 3e-5, 2.0],
                       [-2.0, -np.pi / 2 + 1e-4, 0.4]])
    R = _reference("SO3", "from_euler_zyx", [angles])
    got = _call("SO3", "to_euler_zyx", R)
    errors = _rebuild_eps("to_euler_zyx", got, R)
    assert np.all(np.isfinite(got))
    assert np.all((errors > 1e3) & (errors < 1e5)), errors


def test_gate_fails_commons_math_to_euler_near_and_at_the_lock(built):
    """The quick gate on from_euler and to_euler of zyx and zxz: from_euler passes in every
    regime; to_euler fails near and at the lock (NaN where getAngles throws, 1e3–1e4 eps by
    asin / acos just past its threshold), zxz near the identity too (a lock of a proper
    sequence), and zyx once past 4 eps in the generic regime (11 eps: matrix → quaternion →
    rotated axes → atan2)."""
    run_ = runner.run(NAME, budget="quick", ops=[f"{d}_euler_{q}" for d in ("from", "to")
                                                 for q in ("zyx", "zxz")], progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == ({("SO3.to_euler_zyx.float64", r) for r in ("near_lock", "at_lock",
                                                                 "generic")}
                      | {("SO3.to_euler_zxz.float64", r) for r in ("near_lock", "at_lock",
                                                                   "near_identity")})
    assert {c.kind for c in verdict.failures} == {"NaN", "bound"}


# ----------------------------------------------------------------------------------------------
# Reproducers


def test_snippet_kernels_are_the_drivers_methods_and_inputs_are_exact_literals():
    source = SOURCE.read_text()
    for group, op in sorted(OFFERED):
        sizes = catalogue.input_sizes(group, op, CONVENTION)
        values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
                  for k, s in enumerate(sizes)]
        text = snippet(NAME, group, op, "float64", [[v.hex() for v in vs] for vs in values])
        kernel = java_targets._table()[(group, op)]
        method = java_targets.kernel_source(kernel)
        assert method in text and method in source
        assert "public final class Repro" in text and "public static void main" in text
        for vs in values:
            for v in vs:
                bits = struct.unpack("<Q", struct.pack("<d", v))[0]
                assert f"Double.longBitsToDouble(0x{bits:016x}L) /* {v.hex()} */" in text
    assert f"{THRESHOLD!r}" in java_targets.kernel_source("k_so3_to_quaternion")
    with pytest.raises(KeyError, match="does not offer SO3.exp"):
        snippet(NAME, "SO3", "exp", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        snippet(NAME, "S3", "act", "float32", [["0x0.0p+0"] * 4, ["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="takes 2 input"):
        snippet(NAME, "S3", "act", "float64", [["0x0.0p+0"] * 4])
    with pytest.raises(ValueError, match="has 3 values, expected 4"):
        snippet(NAME, "S3", "inverse", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(KeyError, match="not a Java driver target"):
        snippet("gonum", "S3", "inverse", "float64", [["0x0.0p+0"] * 4])


def _library_jar() -> Path:
    """commons-math3's jar in the local Maven repository (where the driver's build got it), or
    the copy the build put beside the driver's jar where Maven's repository is elsewhere."""
    version = java_targets.pinned_version()
    name = f"commons-math3-{version}.jar"
    jar = (Path.home() / ".m2" / "repository" / "org" / "apache" / "commons" / "commons-math3"
           / version / name)
    if not jar.is_file():
        jar = JAVA_DIR / "target" / "lib" / name
    assert jar.is_file(), f"{jar} missing after the driver's build"
    return jar


def _compile(tmp_path: Path, sources: dict[str, str]) -> str:
    """Compile every snippet (each class renamed after its stem) with one javac against the
    library's jar; the class path to run them with."""
    src, classes = tmp_path / "src", tmp_path / "classes"
    src.mkdir()
    classes.mkdir()
    files = []
    for stem, source in sources.items():
        path = src / f"Repro_{stem}.java"
        path.write_text(source.replace("public final class Repro {",
                                       f"public final class Repro_{stem} {{"))
        files.append(str(path))
    jar = str(_library_jar())
    proc = subprocess.run(["javac", "-Xlint:all", "-Werror", "-cp", jar, "-d", str(classes),
                           *files], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return f"{jar}:{classes}"


def _run_snippets(tmp_path: Path, sources: dict[str, str]) -> dict[str, list[str]]:
    """Compile the snippets, run each, and return what each prints."""
    classpath = _compile(tmp_path, sources)
    return {stem: subprocess.run(["java", "-cp", classpath, f"Repro_{stem}"],
                                 capture_output=True, text=True, check=True,
                                 timeout=60).stdout.split()
            for stem in sources}


def test_snippets_reproduce_the_drivers_outputs_bit_for_bit(built, tmp_path):
    """The reproducer of the S³ act finding and of every other op, compiled against the pinned
    commons-math3 and run, print what the driver returned, bit for bit."""
    axis = np.array([1.0, -2.0, 2.0]) / 3.0
    q = _reference("S3", "exp", [2.5 * axis[None, :]])
    R = _reference("SO3", "exp", [np.array([[0.3, -0.2, 0.9]])])
    R_pi = _reference("SO3", "exp", [(np.pi - 1e-3) * axis[None, :]])
    cases = {
        "s3_act_finding": ("S3", "act", [np.array([ACT_Q]), np.array([ACT_P])]),
        "s3_compose": ("S3", "compose", [q, q[:, [0, 2, 3, 1]]]),
        "s3_inverse": ("S3", "inverse", [q]),
        "s3_adjoint": ("S3", "adjoint", [q]),
        "so3_to_quaternion": ("SO3", "to_quaternion", [R]),
        "so3_to_quaternion_near_pi": ("SO3", "to_quaternion", [R_pi]),
        "so3_from_quaternion": ("SO3", "from_quaternion", [q]),
        "so3_compose": ("SO3", "compose", [R, R.reshape(3, 3).T.reshape(1, 9).copy()]),
        "so3_inverse": ("SO3", "inverse", [R]),
        "so3_act": ("SO3", "act", [R, np.array([[1.0, 2.0, -3.0]])]),
        "so3_from_axis_angle": ("SO3", "from_axis_angle", [U, np.array([[-2.5]])]),
        "s3_from_axis_angle": ("S3", "from_axis_angle", [U, np.array([[2.5]])]),
        "so3_to_axis_angle": ("SO3", "to_axis_angle", [R]),
        "so3_to_axis_angle_finding": ("SO3", "to_axis_angle",
                                      [_reference("SO3", "exp", [1e-170 * U])]),
        "s3_to_axis_angle": ("S3", "to_axis_angle", [-q]),
        "s3_to_axis_angle_finding": ("S3", "to_axis_angle",
                                     [_reference("S3", "exp", [1e-200 * U])]),
        "so3_from_euler_zxz": ("SO3", "from_euler_zxz", [ANGLES[:1]]),
        "so3_to_euler_yxz": ("SO3", "to_euler_yxz", [R]),
        "so3_to_euler_asin_finding": ("SO3", "to_euler_zyx", [_reference(
            "SO3", "from_euler_zyx", [np.array([[0.3, np.pi / 2 - 2e-5, -0.7]])])]),
        "so3_to_euler_singular": ("SO3", "to_euler_zyx", [_reference(
            "SO3", "from_euler_zyx", [np.array([[0.3, np.pi / 2 - 1e-5, -0.7]])])]),
    }
    sources, expected = {}, {}
    with WorkerClient.for_target(NAME) as client:
        for stem, (group, op, inputs) in cases.items():
            res = client.call(group, op, inputs)
            assert res.ok, res.failure
            expected[stem] = res.output[0]
            sources[stem] = snippet(NAME, group, op, "float64",
                                    [[float(v).hex() for v in a[0]] for a in inputs])
    printed = _run_snippets(tmp_path, sources)
    assert set(printed) == set(expected)
    for stem, got in expected.items():
        words = printed[stem]
        bits = [int(w, 16) for w in words[1::2]]
        assert bits == got.view(np.uint64).tolist(), stem
        assert [float(w) for w in words[0::2]] == got.tolist() or np.isnan(got).all(), stem
    assert printed["so3_to_euler_singular"][0::2] == ["NaN"] * 3


def _regression_test(group, op, inputs, regime):
    """The report's Java regression test (verify.report.issues) for a finding at ``inputs``,
    the expected value the reference's."""
    want = _reference(group, op, inputs)[0]
    rep = {"expected_hi": [float(v).hex() for v in want], "condition": 1.0}
    case = f"{group}.{op}.float64"
    record = {"targets": [{"name": NAME, "driver": {"language": "Java"}}],
              "findings": [{"reproducer": rep, "case": case, "regime": regime,
                            "dtype": "float64"}]}
    source = snippet(NAME, group, op, "float64", [[float(v).hex() for v in a[0]]
                                                  for a in inputs])
    defect = {"snippet": source, "reproducer": rep, "findings": [0], "cases": [case],
              "regimes": [regime], "target": NAME}
    return issues.regression_test(record, defect)


def test_the_reports_java_regression_test_fails_on_the_defect_and_passes_where_right(
        built, tmp_path):
    """The bug report's regression test, compiled and run: the S³ act finding and the lost axis
    of a rotation by 1e-200 fail it (exit 1, saying why), an accurate SO(3) from_quaternion and
    to_axis_angle pass it (every expected value from the reference)."""
    q = _reference("S3", "exp", [np.array([[0.3, -1.2, 0.7]])])
    cases = {"defect": ("S3", "act", [np.array([ACT_Q]), np.array([ACT_P])], "small"),
             "accurate": ("SO3", "from_quaternion", [q], "medium"),
             "axis_angle_defect": ("S3", "to_axis_angle",
                                   [_reference("S3", "exp", [1e-200 * U])], "tiny"),
             "axis_angle_accurate": ("SO3", "to_axis_angle",
                                     [_reference("SO3", "exp", [0.7 * U])], "medium")}
    sources = {}
    for stem, (group, op, inputs, regime) in cases.items():
        lang, source = _regression_test(group, op, inputs, regime)
        assert lang == "java" and "System.out.println(v " not in source
        sources[stem] = source
    classpath = _compile(tmp_path, sources)
    ran = {stem: subprocess.run(["java", "-cp", classpath, f"Repro_{stem}"],
                                capture_output=True, text=True, timeout=60)
           for stem in sources}
    for stem in ("accurate", "axis_angle_accurate"):
        assert (ran[stem].returncode, ran[stem].stdout) == (0, "ok\n"), stem
    for stem in ("defect", "axis_angle_defect"):
        assert ran[stem].returncode == 1, stem
        assert ran[stem].stdout.startswith("FAIL: relative error "), stem
    assert "above 8.88" in ran["defect"].stdout


# ==============================================================================================
# The second target: Apache Commons Geometry's QuaternionRotation (Geometry.java)

GEOMETRY = java_targets.GEOMETRY
GEOMETRY_OFFERED = ({("SO3", o) for o in ("from_quaternion", "compose", "inverse", "act",
                                            "from_axis_angle")}
                    | {("S3", o) for o in ("compose", "inverse", "act", "adjoint",
                                           "interpolate", "from_axis_angle", "to_axis_angle")}
                    | FROM_EULER)
GEOMETRY_JARS = ("commons-geometry-euclidean-1.0.jar", "commons-geometry-core-1.0.jar",
                 "commons-numbers-core-1.0.jar", "commons-numbers-arrays-1.0.jar",
                 "commons-numbers-angle-1.0.jar", "commons-numbers-quaternion-1.0.jar")


@pytest.fixture(scope="module")
def geometry(built):
    """The commons-geometry launcher (the same Makefile run and jar as commons-math's)."""
    return checks.built_drivers([GEOMETRY])[GEOMETRY]


def _gcall(group, op, *inputs):
    with WorkerClient.for_target(GEOMETRY) as client:
        res = client.call(group, op, [np.atleast_2d(np.asarray(x, dtype=float))
                                      for x in inputs])
    assert res.ok, res.failure
    return res.output


def _near(q0, angle, t):
    """(q0, q1, t) with q1 = q0 ⊕ angle·u (u a fixed unit axis), as the sampler draws them."""
    q1 = _reference("S3", "rplus", [q0, np.array([[0.6, 0.0, 0.8]]) * angle])
    return [q0, q1, np.array([[t]])]


Q0 = [0.3, -0.2, 0.5]  # the rotation vector of the first end of the interpolations below


def test_geometry_handshake_declares_the_target_its_build_and_its_ops(geometry):
    with WorkerClient.for_target(GEOMETRY) as client:
        info = client.info
        assert info.name == GEOMETRY
        assert info.version == java_targets.pinned_version(GEOMETRY) == "1.0"
        assert info.convention == java_targets.GEOMETRY_CONVENTION == CONVENTION
        assert info.dtypes == ("float64",)
        assert set(info.ops) == GEOMETRY_OFFERED
        assert client.worker["language"] == "java"
        for key in ("java", "jvm", "commons-geometry-euclidean", "library"):
            assert client.worker[key] == geometry.build[key]
    assert geometry.build["library"] == "Apache Commons Geometry 1.0"
    assert "commons-math3" not in geometry.build
    assert "--target commons-geometry" in geometry.path.read_text()


def test_geometry_hello_names_the_call_of_every_op(geometry):
    status, replies, _ = session(geometry.path, b"")
    assert status == 0
    (hello, _), = replies
    calls = {(o["group"], o["op"]): o["call"] for o in hello["target"]["ops"]}
    assert calls[("S3", "interpolate")] == "QuaternionRotation.slerp(end).apply(t)"
    assert calls[("S3", "compose")] == "QuaternionRotation.multiply"
    assert calls[("SO3", "from_quaternion")] == calls[("S3", "adjoint")]
    assert calls[("SO3", "inverse")] == "AffineTransformMatrix3D.linearTranspose"


def test_geometry_snippets_cover_exactly_the_offered_ops():
    assert set(ops_of(GEOMETRY)) == GEOMETRY_OFFERED


def test_both_targets_are_in_the_default_report():
    assert {NAME, GEOMETRY} <= set(collect.default_targets())


def test_geometry_declared_conventions_match_what_the_driver_computes(geometry):
    assert [str(m) for m in check_conventions(GEOMETRY)] == []


def test_geometry_quaternions_are_hamiltons_and_pass_as_they_are(geometry):
    """QuaternionRotation's quaternion is Hamilton's, (w, x, y, z): a quarter turn about z
    takes x to y, its matrix's (1, 0) entry is +1, two of them compose to the half turn
    (0, 0, 0, 1); of() takes the w ≥ 0 representative, so −q's inverse is q̄ (not −q̄)."""
    h = np.sqrt(0.5)
    q = np.array([[h, 0.0, 0.0, h]])
    assert np.abs(_gcall("S3", "act", q, [1.0, 0.0, 0.0]) - [0.0, 1.0, 0.0]).max() < 2 * EPS
    R = _gcall("SO3", "from_quaternion", q).reshape(3, 3)
    assert abs(R[1, 0] - 1) < 2 * EPS and abs(R[0, 1] + 1) < 2 * EPS
    assert np.abs(_gcall("S3", "compose", q, q) - [0.0, 0.0, 0.0, 1.0]).max() < 2 * EPS
    p = np.array([[0.5, 0.5, -0.5, 0.5]])  # exactly unit: normalising changes nothing
    assert _gcall("S3", "inverse", -p).tolist() == [[0.5, -0.5, 0.5, -0.5]]


def test_geometry_standard_run_has_outputs_for_every_offered_case(geometry):
    run_ = checks.check_standard_run(GEOMETRY, None, GEOMETRY_OFFERED, ("float64",))
    for c in run_.cases:
        if c.result.skipped:
            if (c.case.group, c.case.op) in GEOMETRY_OFFERED:
                assert c.case.dtype == "float32" and c.result.skipped == "float32 not supported"
            else:
                assert c.result.skipped == "not offered by the target"


def test_geometry_so3_inverse_moves_every_bit_pattern_unchanged(geometry):
    """AffineTransformMatrix3D.of and linearTranspose copy entries: every bit pattern, NaN
    payloads and subnormals included, comes back transposed."""
    rng = np.random.default_rng(12)
    bits = rng.integers(0, np.iinfo(np.uint64).max, size=(6, 9), dtype=np.uint64,
                        endpoint=True)
    bits[0, :4] = np.array([1, 0x7FF0000000000001, 0, 0x8000000000000000], dtype=np.uint64)
    with WorkerClient.for_target(GEOMETRY) as client:
        res = client.call("SO3", "inverse", [bits.view(np.float64)])
    assert res.ok, res.failure
    want = bits.reshape(6, 3, 3).transpose(0, 2, 1).reshape(6, 9)
    assert np.array_equal(res.output.view(np.uint64), want)


def test_geometry_a_quaternion_that_cannot_be_normalised_is_refused_naming_why(geometry):
    """of(w, x, y, z) throws IllegalStateException for a zero or NaN norm; the call's error
    names it, and the worker keeps serving."""
    messages = [call(1, "S3", "compose", "float64", [np.zeros((1, 4)), np.ones((1, 4))]),
                call(2, "S3", "act", "float64", [np.full((1, 4), np.nan), np.ones((1, 3))]),
                call(3, "S3", "inverse", "float64", [np.array([[1.0, 0.0, 0.0, 0.0]])])]
    status, replies, _ = session(geometry.path, b"".join(messages))
    assert status == 0
    (zero, _), (nan, _), (result, payload) = replies[1:]
    for header, id_, what in ((zero, 1, "S3.compose"), (nan, 2, "S3.act")):
        assert (header["type"], header["id"], header["kind"]) == ("error", id_, "exception")
        assert header["message"].startswith(f"{what} raised java.lang.IllegalStateException: ")
        assert "norm" in header["message"]
        assert "Geometry.k_" in header["traceback"]
    assert result["type"] == "result"
    assert np.frombuffer(payload, "<f8").tolist() == [1.0, 0.0, 0.0, 0.0]


def test_geometry_malformed_calls_get_errors_and_the_driver_keeps_serving(geometry):
    R = np.eye(3).reshape(1, 9)
    header = checks.check_malformed_calls(
        geometry.path, ("SO3", "exp", 3, "target 'commons-geometry' does not offer SO3.exp"),
        id_says="'id' must be an integer, got \"three\"",
        ping_says="unknown message type \"ping\"",
        extra=[(call(9, "SO3", "inverse", "float64", [R], sizes=[9.0]), "'sizes' = [9.0]"),
               (call(10, "S3", "interpolate", "float64", [np.zeros((1, 4))] * 2, sizes=[4, 4]),
                "'sizes' = [4, 4]; S3.interpolate takes [4, 4, 1]")])
    assert isinstance(header["seconds"], float)
    status, replies, _ = session(geometry.path,
                                 call(1, "S3", "act", "float32", [np.zeros((1, 4)),
                                                                  np.zeros((1, 3))]))
    assert status == 0
    assert replies[1][0]["message"] == ("target 'commons-geometry' does not support float32 "
                                        "for S3.act (supports float64)")


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (b"LVWP" + struct.pack("<I", (1 << 20) + 1), "header length 1048577 outside"),
    (frame(b'{"type": "call", "nbytes": 99999999999}'), "more than the 1073741824 accepted"),
])
def test_geometry_a_stream_that_is_not_frames_gets_a_fatal_message(geometry, data, says):
    checks.check_not_frames_are_fatal({GEOMETRY: geometry.path}, data, says)


def test_geometry_unknown_fields_are_ignored_and_end_of_input_is_a_clean_exit(geometry):
    checks.check_unknown_fields_and_end_of_input(geometry.path, **checks.ODD_FIELDS)


def test_geometry_command_line_build_info_usage_and_an_unknown_target(geometry):
    checks.check_build_info_and_usage(geometry.path, GEOMETRY)
    jar = JAVA_DIR / "target" / "commons-math-driver.jar"
    proc = subprocess.run(["java", "-jar", str(jar), "--target", "gonum"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert "--target gonum: expected commons-math or commons-geometry" in proc.stderr


def test_pom_pins_commons_geometry():
    pom = (JAVA_DIR / "pom.xml").read_text()
    assert "<commons-geometry.version>1.0</commons-geometry.version>" in pom
    assert "<artifactId>commons-geometry-euclidean</artifactId>" in pom


# ----------------------------------------------------------------------------------------------
# Findings of commons-geometry, against the reference


def test_finding_geometry_slerp_is_a_normalised_lerp_below_an_angle_of_0_063(geometry):
    """commons-numbers' Slerp takes its Linear branch (normalised lerp) when the ends' dot
    product is above 0.9995, i.e. when they are less than 2 acos(0.9995) ≈ 0.063 rad of
    rotation apart: there the error is O(Ω³), up to ~1e9 eps (2e-7 relative), where the
    Spherical branch is accurate; the reference's interpolate says so."""
    errs = {}
    for angle in (0.2, 0.05, 0.03, 0.01):  # rotation vector of q0⁻¹ q1 (half angle on S³)
        inputs = _near(_reference("S3", "exp", [np.array([Q0])]), angle, 0.3)
        want = _reference("S3", "interpolate", inputs)
        errs[angle] = _relerr(_gcall("S3", "interpolate", *inputs), want)[0] / EPS
    assert 2 * np.arccos(java_targets.SLERP_LINEAR_DOT) == pytest.approx(0.0632, abs=1e-4)
    assert errs[0.2] < 4, errs  # dot = cos(0.1) < 0.9995: spherical
    assert 1e8 < errs[0.05] < 1e10, errs  # dot = cos(0.025) > 0.9995: lerp
    assert 1e8 < errs[0.03] < errs[0.05], errs
    assert 1e6 < errs[0.01] < errs[0.03], errs


def test_geometry_slerp_takes_the_shorter_arc_so_it_is_interpolate_not_slerp(geometry):
    """Two quaternions with w ≥ 0 and a negative dot product: Slerp negates the end, so the
    output is the reference's interpolate (the shorter arc), far from its slerp."""
    c = np.sqrt(1 - 0.01)
    inputs = [np.array([[0.1, c, 0.0, 0.0]]), np.array([[0.1, -c, 0.0, 0.0]]),
              np.array([[0.25]])]
    got = _gcall("S3", "interpolate", *inputs)
    assert _relerr(got, _reference("S3", "interpolate", inputs))[0] < 4 * EPS
    assert _relerr(got, _reference("S3", "slerp", inputs))[0] > 0.1


def test_geometry_axis_angle_turns_vectors_by_the_angle_in_positive_polar_form(geometry):
    """fromAxisAngle: a quarter turn about +z takes +x to +y, is (√½, 0, 0, √½), and the axis is
    normalised (length 2 gives the same); beyond π its quaternion is the w ≥ 0 representative
    (−q of the catalogue's (cos θ/2, sin θ/2 u), compared with the closer of ±q, as the
    harness does); getAxis/getAngle of ±q give (u, θ) with θ ∈ [0, π]."""
    h = np.sqrt(0.5)
    z = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    quarter = np.full((2, 1), np.pi / 2)
    angles = np.array([[-7.0], [0.3], [3.0], [5.0]])
    axes = np.repeat(U, len(angles), axis=0)
    R, q, aa, got, Rs = _calls(
        GEOMETRY, ("SO3", "from_axis_angle", z, quarter), ("S3", "from_axis_angle", z, quarter),
        ("S3", "to_axis_angle", [[h, 0.0, 0.0, h], [-h, 0.0, 0.0, -h]]),
        ("S3", "from_axis_angle", axes, angles), ("SO3", "from_axis_angle", axes, angles))
    for m in R.reshape(2, 3, 3):
        assert abs(m[1, 0] - 1) < 2 * EPS and abs(m[0, 1] + 1) < 2 * EPS
    assert np.abs(q - [h, 0.0, 0.0, h]).max() < 2 * EPS
    assert np.abs(aa - [0.0, 0.0, 1.0, np.pi / 2]).max() < 2 * EPS
    want = _reference("S3", "from_axis_angle", [axes, angles])
    assert np.all(got[:, 0] >= 0) and np.any(want[:, 0] < 0)
    sign = np.where(want[:, 0] < 0, -1.0, 1.0)[:, None]
    assert np.all(_relerr(got, sign * want) < 4 * EPS)
    assert np.all(_relerr(Rs, _reference("SO3", "from_axis_angle", [axes, angles])) < 4 * EPS)


def test_finding_geometry_get_angle_is_2_acos_w_which_loses_small_angles(geometry):
    """getAngle() is 2 acos(w): near w = 1 acos amplifies w's rounding (w = cos(θ/2) holds
    θ²/8 in its last bits), so a rotation by θ = 1e-5 comes back ~1e-11 off (1.9e3 eps of
    [u, θ]) and one by 1e-9, whose w rounds to 1, has angle 0 (the reference's θ is 1e-9);
    at θ = 0.5 it is accurate."""
    thetas = np.array([[1e-9], [1e-5], [0.5]])
    q = _reference("S3", "exp", [thetas * U])
    want = _reference("S3", "to_axis_angle", [q])
    assert want[:, 3] == pytest.approx(thetas[:, 0], rel=1e-15)
    got = _gcall("S3", "to_axis_angle", q)
    errs = dict(zip(thetas[:, 0], _relerr(got, want) / EPS))
    assert got[0, 3] == 0.0 and q[0, 0] == 1.0
    assert errs[0.5] < 4, errs
    assert 1e3 < errs[1e-5] < 1e4, errs
    assert errs[1e-9] == pytest.approx(1e-9 / EPS, rel=1e-6), errs


def test_geometry_a_zero_axis_is_refused_naming_why(geometry):
    """fromAxisAngle normalises the axis (Vector3D.normalize), which throws
    IllegalArgumentException for a zero norm; the call's error names it."""
    status, replies, _ = session(geometry.path, call(1, "S3", "from_axis_angle", "float64",
                                                     [np.zeros((1, 3)), np.array([[0.5]])]))
    assert status == 0
    (error, _), = replies[1:]
    assert (error["type"], error["kind"]) == ("error", "exception")
    assert error["message"].startswith("S3.from_axis_angle raised "
                                       "java.lang.IllegalArgumentException: ")
    assert "norm" in error["message"]


# ----------------------------------------------------------------------------------------------
# Reproducers of commons-geometry


def _geometry_classpath() -> str:
    lib = JAVA_DIR / "target" / "lib"
    jars = [lib / j for j in GEOMETRY_JARS]
    for jar in jars:
        assert jar.is_file(), f"{jar} missing after the driver's build"
    return ":".join(map(str, jars))


def test_geometry_snippet_kernels_are_the_drivers_methods():
    source = java_targets.GEOMETRY_SOURCE.read_text()
    for group, op in sorted(GEOMETRY_OFFERED):
        sizes = catalogue.input_sizes(group, op, CONVENTION)
        text = snippet(GEOMETRY, group, op, "float64", [["0x1.0p-1"] * s for s in sizes])
        method = java_targets.kernel_source(java_targets._table(GEOMETRY)[(group, op)],
                                            GEOMETRY)
        assert method in text and method in source
        assert f"Double.longBitsToDouble(0x3fe0000000000000L) /* {0.5.hex()} */" in text
        assert ":".join(GEOMETRY_JARS) in text
    with pytest.raises(KeyError, match="does not offer S3.slerp"):
        snippet(GEOMETRY, "S3", "slerp", "float64", [["0x0.0p+0"] * 4] * 2 + [["0x0.0p+0"]])
    with pytest.raises(ValueError, match="Commons Geometry offers float64 only"):
        snippet(GEOMETRY, "S3", "act", "float32", [["0x0.0p+0"] * 4, ["0x0.0p+0"] * 3])


def _run_geometry_snippets(tmp_path: Path, sources: dict[str, str], check=True):
    src, classes = tmp_path / "src", tmp_path / "classes"
    src.mkdir()
    classes.mkdir()
    files = []
    for stem, source in sources.items():
        path = src / f"Repro_{stem}.java"
        path.write_text(source.replace("public final class Repro {",
                                       f"public final class Repro_{stem} {{"))
        files.append(str(path))
    cp = _geometry_classpath()
    proc = subprocess.run(["javac", "-Xlint:all", "-Werror", "-cp", cp, "-d", str(classes),
                           *files], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return {stem: subprocess.run(["java", "-cp", f"{cp}:{classes}", f"Repro_{stem}"],
                                 capture_output=True, text=True, check=check, timeout=60)
            for stem in sources}


def test_geometry_snippets_reproduce_the_drivers_outputs_bit_for_bit(geometry, tmp_path):
    """The reproducer of the slerp finding and of every other op, compiled against the pinned
    Commons Geometry and run, print what the driver returned, bit for bit."""
    q = _reference("S3", "exp", [np.array([[0.3, -1.2, 0.7]])])
    R = _reference("SO3", "exp", [np.array([[0.3, -0.2, 0.9]])])
    cases = {
        "s3_interpolate_finding": ("S3", "interpolate",
                                   _near(_reference("S3", "exp", [np.array([Q0])]), 0.05, 0.3)),
        "s3_interpolate": ("S3", "interpolate", [q, q[:, [0, 2, 3, 1]], np.array([[0.7]])]),
        "s3_compose": ("S3", "compose", [q, -q[:, [0, 2, 3, 1]]]),
        "s3_inverse": ("S3", "inverse", [q]),
        "s3_act": ("S3", "act", [q, np.array([[1.0, 2.0, -3.0]])]),
        "s3_adjoint": ("S3", "adjoint", [q]),
        "so3_from_quaternion": ("SO3", "from_quaternion", [q]),
        "so3_compose": ("SO3", "compose", [R, R.reshape(3, 3).T.reshape(1, 9).copy()]),
        "so3_inverse": ("SO3", "inverse", [R]),
        "so3_act": ("SO3", "act", [R, np.array([[1.0, 2.0, -3.0]])]),
        "s3_from_axis_angle": ("S3", "from_axis_angle", [U, np.array([[5.0]])]),
        "so3_from_axis_angle": ("SO3", "from_axis_angle", [U, np.array([[-2.5]])]),
        "s3_to_axis_angle": ("S3", "to_axis_angle", [-q]),
        "s3_to_axis_angle_finding": ("S3", "to_axis_angle",
                                     [_reference("S3", "exp", [1e-5 * U])]),
        "so3_from_euler_yxy": ("SO3", "from_euler_yxy", [ANGLES[1:2]]),
        "so3_from_euler_xzy": ("SO3", "from_euler_xzy", [ANGLES[2:]]),
    }
    sources, expected = {}, {}
    with WorkerClient.for_target(GEOMETRY) as client:
        for stem, (group, op, inputs) in cases.items():
            res = client.call(group, op, inputs)
            assert res.ok, res.failure
            expected[stem] = res.output[0]
            sources[stem] = snippet(GEOMETRY, group, op, "float64",
                                    [[float(v).hex() for v in a[0]] for a in inputs])
    ran = _run_geometry_snippets(tmp_path, sources)
    assert set(ran) == set(expected)
    for stem, got in expected.items():
        words = ran[stem].stdout.split()
        bits = [int(w, 16) for w in words[1::2]]
        assert bits == got.view(np.uint64).tolist(), stem
        assert [float(w) for w in words[0::2]] == got.tolist(), stem


def test_geometry_regression_test_fails_on_the_slerp_defect_and_passes_where_right(
        geometry, tmp_path):
    """The bug report's regression test for commons-geometry, compiled and run: the slerp
    finding fails it, the Spherical branch (ends 0.2 apart) passes it; both expected values
    from the reference."""
    q0 = _reference("S3", "exp", [np.array([Q0])])
    cases = {"defect": _near(q0, 0.05, 0.3), "accurate": _near(q0, 0.2, 0.3)}
    sources = {}
    for stem, inputs in cases.items():
        want = _reference("S3", "interpolate", inputs)[0]
        rep = {"expected_hi": [float(v).hex() for v in want], "condition": 1.0}
        case = "S3.interpolate.float64"
        record = {"targets": [{"name": GEOMETRY, "driver": {"language": "Java"}}],
                  "findings": [{"reproducer": rep, "case": case, "regime": "small",
                                "dtype": "float64"}]}
        source = snippet(GEOMETRY, "S3", "interpolate", "float64",
                         [[float(v).hex() for v in a[0]] for a in inputs])
        defect = {"snippet": source, "reproducer": rep, "findings": [0], "cases": [case],
                  "regimes": ["small"], "target": GEOMETRY}
        lang, sources[stem] = issues.regression_test(record, defect)
        assert lang == "java"
    ran = _run_geometry_snippets(tmp_path, sources, check=False)
    assert (ran["accurate"].returncode, ran["accurate"].stdout) == (0, "ok\n")
    assert ran["defect"].returncode == 1
    assert ran["defect"].stdout.startswith("FAIL: relative error ")


def test_gate_fails_commons_geometry_only_on_s3_interpolate_and_to_axis_angle(geometry):
    """The quick gate on every S³ op commons-geometry offers and SO(3) from_axis_angle:
    interpolate fails in the regimes whose ends are within the Linear branch's reach (small,
    medium under 0.063 rad) and near 2π (nearly antipodal ends: the end negated, then again
    less than 0.063 apart); to_axis_angle fails where 2 acos(w) loses the angle (tiny, small,
    medium); from_axis_angle passes."""
    run_ = runner.run(GEOMETRY, budget="quick", groups=["S3"], dtypes=["float64"],
                      progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == ({("S3.interpolate.float64", r) for r in ("small", "medium", "near_2pi")}
                      | {("S3.to_axis_angle.float64", r) for r in ("tiny", "small", "medium")})
    run_ = runner.run(GEOMETRY, budget="quick", groups=["SO3"], ops=["from_axis_angle"],
                      progress=False)
    assert gate.judge(run_.results, bounds.Bounds(default=4)).failures == []


def test_geometry_from_euler_is_the_relative_intrinsic_sequence_and_passes_the_gate(geometry):
    """fromAxisAngleSequence(createRelative(AxisSequence.ABC, a1, a2, a3)).toMatrix() is
    R_A(a1) R_B(a2) R_C(a3) (RELATIVE: "intrinsic rotations", q1 q2 q3): the reference's
    from_euler_abc to a few eps for all 12 sequences, and the quick gate passes from_euler_zyx
    and from_euler_zxz in every regime (outside the canonical ranges too)."""
    with WorkerClient.for_target(GEOMETRY) as client:
        for seq in SEQUENCES:
            want = _reference("SO3", f"from_euler_{seq}", [ANGLES])
            got = client.call("SO3", f"from_euler_{seq}", [ANGLES]).output
            assert np.all(_relerr(got, want) < 4 * EPS), seq
    run_ = runner.run(GEOMETRY, budget="quick", ops=["from_euler_zyx", "from_euler_zxz"],
                      progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    assert verdict.failures == [] and len(verdict.checks) == 10
