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
from verify.drivers.js_targets import SOURCE, kernel_source, ops_of, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
JS_DIR = ROOT / "verify" / "drivers" / "js"
NAMES = ("gl-matrix", "three")
CONVENTION = Convention(quaternion_order="xyzw")
_COMMON = ({("SO3", o) for o in ("to_quaternion", "from_quaternion", "compose", "inverse", "act")}
           | {(g, o) for g in ("SE3", "S3") for o in ("compose", "inverse", "act")})
OFFERED = {"gl-matrix": _COMMON | {("S3", "exp"), ("S3", "log")}, "three": _COMMON}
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
    """The reproducer of the quat.ln finding, and of ops with matrices both ways and both
    dtypes, run under node, print what the driver returned, bit for bit."""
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
    rotation fails it, an accurate S³ Exp passes it (expected values from the reference)."""
    cases = {"defect": ("S3", "log", [np.array([[1e-200, -3e-201, 0.0, 1.0]])], "tiny"),
             "accurate": ("S3", "exp", [np.array([[0.3, -1.2, 0.7]])], "medium")}
    status = {}
    for stem, (group, op, inputs, regime) in cases.items():
        lang, source = _regression_test("gl-matrix", group, op, inputs, regime)
        assert lang == "javascript" and "console.log" not in source
        where = tmp_path / stem
        where.mkdir()
        (where / "node_modules").symlink_to(JS_DIR / "node_modules", target_is_directory=True)
        (where / "repro.test.mjs").write_text(source)
        proc = subprocess.run(["node", "--test", "repro.test.mjs"], cwd=where,
                              capture_output=True, text=True, timeout=60)
        status[stem] = (proc.returncode, proc.stdout + proc.stderr)
    assert status["accurate"][0] == 0, status["accurate"][1]
    assert status["defect"][0] == 1, status["defect"][1]
    assert "relative error 1 above" in status["defect"][1]
