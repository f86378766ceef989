"""The Go driver (verify/drivers/go: gonum) end to end through the worker protocol.

The binary is built by `make drivers`; the fixture runs the driver's own Makefile (incremental:
a no-op when it is built) and skips, saying why, only when no Go >= 1.24 is there (Debian's
golang-go is too old for gonum 0.17, so there is nothing to install). Every expected number
comes from the reference or is exact by construction (a transpose, a bit pattern), never from
the driver. The snippets are built in a copy of the driver's module (its go.mod and go.sum) with
GOPROXY=off: the module cache the driver's build filled is all they use.
"""

from __future__ import annotations

import importlib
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
from reference.precise import evaluate
from verify import bounds, gate, runner
from verify.drivers import go_targets
from verify.drivers.go_targets import CONVENTION, ops_of, snippet
from verify.report import issues
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
GO_DIR = ROOT / "verify" / "drivers" / "go"
NAME = "gonum"
OFFERED = {("S3", o) for o in ("exp", "log", "compose", "inverse", "act", "adjoint",
                               "from_axis_angle")} | {
    ("SO3", o) for o in ("from_quaternion", "compose", "inverse", "act")}
EPS = np.finfo(float).eps
# the environment the Makefile builds in (so the snippets share its build cache entries)
GO_ENV = {"GOTOOLCHAIN": "local", "GOFLAGS": "-mod=readonly", "CGO_ENABLED": "0"}


def _go() -> str | None:
    found = shutil.which("go") or ("/usr/local/go/bin/go" if Path("/usr/local/go/bin/go")
                                   .is_file() else None)
    if found is None:
        return None
    version = subprocess.run([found, "env", "GOVERSION"], capture_output=True, text=True,
                             timeout=60).stdout.strip()
    m = re.match(r"go1\.(\d+)", version)
    return found if m and int(m.group(1)) >= 24 else None


@pytest.fixture(scope="module")
def built():
    """The gonum driver, built by its Makefile if needed."""
    if _go() is None:
        pytest.skip("the Go driver cannot be built here: no Go >= 1.24 on PATH or in "
                    "/usr/local/go/bin (gonum 0.17 needs it; Debian's golang-go is too old)")
    proc = subprocess.run(["make", "-s", "-C", str(GO_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        pytest.fail(f"make -C {GO_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    # the build record is read when the module is imported: again, now that the binary exists
    importlib.reload(go_targets)
    return checks.built_drivers([NAME])[NAME]


def _pinned() -> str:
    """The gonum version go.mod requires (read here, not from the binary)."""
    m = re.search(r"^require gonum\.org/v1/gonum (v\S+)$", (GO_DIR / "go.mod").read_text(),
                  re.MULTILINE)
    assert m, "go.mod requires no gonum"
    return m.group(1)


def _reference(group, op, inputs):
    return evaluate(group, op, inputs, CONVENTION).rounded


def _gonum(group, op, *inputs):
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
        assert info.version == _pinned().removeprefix("v")
        assert info.convention == CONVENTION
        assert info.dtypes == ("float64",)
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "go"
        # what the report shows is what the binary says it was built with
        for key in ("go", "gonum", "settings"):
            assert client.worker[key] == built.build[key]
    go_version = subprocess.run([_go(), "env", "GOVERSION"], capture_output=True, text=True,
                                check=True).stdout.strip()
    assert built.build["go"] == go_version
    assert built.build["gonum"] == _pinned()
    assert built.build["library"] == f"gonum {_pinned()}"
    assert "-trimpath=true" in built.build["settings"]
    assert "CGO_ENABLED=0" in built.build["settings"]


def test_the_hello_names_the_gonum_call_of_every_op(built):
    status, replies, _ = session(built.path, b"")
    assert status == 0
    (hello, _), = replies
    calls = {(o["group"], o["op"]): o["call"] for o in hello["target"]["ops"]}
    assert calls[("S3", "exp")].startswith("quat.Exp(quat.Number{Imag: φ[0]/2")
    assert calls[("S3", "log")] == "2 × (Imag, Jmag, Kmag) of quat.Log(q)"
    assert calls[("S3", "inverse")] == "quat.Inv(q)"
    assert calls[("SO3", "from_quaternion")] == calls[("S3", "adjoint")] == "r3.Rotation(q).Mat()"


def test_snippets_cover_exactly_the_offered_ops():
    assert set(ops_of(NAME)) == OFFERED


def test_declared_conventions_match_what_the_driver_computes(built):
    assert [str(m) for m in check_conventions(NAME)] == []


def test_standard_run_has_outputs_for_every_offered_case(built):
    # the user's reference cache, as tests/libs use it (these S3/SO3 cases in wxyz are shared
    # with the Python quaternion targets)
    run_ = checks.check_standard_run(NAME, None, OFFERED, ("float64",))
    for c in run_.cases:
        if c.result.skipped:
            if (c.case.group, c.case.op) in OFFERED:
                assert c.case.dtype == "float32" and c.result.skipped == "float32 not supported"
            else:
                assert c.result.skipped == "not offered by the target"


# ----------------------------------------------------------------------------------------------
# Transport: inputs reach gonum and outputs leave it bit for bit


def test_so3_inverse_moves_every_bit_pattern_unchanged(built):
    """r3.Mat's T() is a view and CloneFrom copies: every bit pattern, NaN payloads and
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


def test_s3_act_by_the_identity_returns_the_point_itself(built):
    """Rotation.Rotate returns p unchanged when q == 1 (its isIdentity test): the point's bits,
    a subnormal and −0 included, come back as sent."""
    p = np.array([[2.0**-1074, -0.0, 1.0 + EPS], [3.5, -1e300, 7e-310]])
    q = np.tile([1.0, 0.0, 0.0, 0.0], (2, 1))
    out = _gonum("S3", "act", q, p)
    assert out.view(np.uint64).tolist() == p.view(np.uint64).tolist()


# ----------------------------------------------------------------------------------------------
# Malformed input: clear errors, fatal messages, clean exits


def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built):
    R = np.eye(3).reshape(1, 9)
    header = checks.check_malformed_calls(
        built.path, ("Sim3", "exp", 7, "target 'gonum' does not offer Sim3.exp"),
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
    status, replies, _ = session(built.path, call(1, "S3", "log", "float32", [np.zeros((1, 4))]))
    assert status == 0
    (header, _), = replies[1:]
    assert header["kind"] == "unsupported"
    assert header["message"] == "target 'gonum' does not support float32 (supports float64)"


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (b"definitely not a frame", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", (1 << 20) + 1), "header length 1048577 outside"),
    (frame(b'{"type": "\xff", "nbytes": 0}'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "nbytes": 0} {}'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "nbytes": -1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 2e1}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 99999999999}'), "more than the 1073741824 accepted"),
    (frame(b'{"type": "call", "nbytes": 1073741824}'), "stream ended inside a message"),
    (b"LVWP\x10\x00", "stream ended after 6 of 8 bytes"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({NAME: built.path}, data, says)


def test_unknown_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(built.path, **checks.ODD_FIELDS)


def test_command_line_build_info_and_usage(built):
    checks.check_build_info_and_usage(built.path, NAME)


def test_build_is_incremental(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(GO_DIR)], capture_output=True,
                          timeout=60).returncode == 0


def test_without_a_go_new_enough_the_makefile_says_why_and_builds_nothing(built, tmp_path):
    old_go = tmp_path / "go"
    old_go.write_text("#!/bin/sh\necho go1.19.8\n")  # what `go env GOVERSION` prints on bookworm
    old_go.chmod(0o755)
    for go in ("", str(old_go)):
        proc = subprocess.run(["make", "-C", str(GO_DIR), f"GO={go}", "-W", "main.go"],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0
        assert "go driver: no Go >= 1.24 found" in proc.stdout and "not built" in proc.stdout
        assert "go build" not in proc.stdout


def test_go_mod_and_go_sum_pin_everything_the_build_needs(built):
    """With the proxy off and go.mod/go.sum read-only, the go command resolves every package
    the driver imports: nothing is left to download or to add to go.sum."""
    env = dict(os.environ, GOPROXY="off", **GO_ENV)
    proc = subprocess.run([_go(), "list", "-deps", "."], cwd=GO_DIR, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert {"gonum.org/v1/gonum/num/quat", "gonum.org/v1/gonum/spatial/r3"} <= set(
        proc.stdout.split())


# ----------------------------------------------------------------------------------------------
# Findings, against the reference


def test_finding_quat_log_of_a_negative_real_part_is_the_branch_beyond_pi(built):
    """quat.Log takes no representative: for w < 0 its angle atan2(|v|, w) is above π/2, so
    the S³ Log is a rotation vector longer than π (θ' = 2π − θ about −u), valid (its Exp is q)
    but not the principal one, which is the Log of −q."""
    q = np.array([[-0.6, 0.8, 0.0, 0.0], [-0.01, 0.6, 0.0, 0.8], [-0.99, 0.1, -0.1, 0.0]])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    want = _reference("S3", "log", [q])
    got = _gonum("S3", "log", q)
    assert np.all(np.linalg.norm(want, axis=1) <= np.pi)
    assert np.all(np.linalg.norm(got, axis=1) > np.pi)
    assert np.abs(_reference("S3", "exp", [got]) - q).max() < 8 * EPS  # a valid Log of q
    assert np.all(np.linalg.norm(got - want, axis=1) > 1)


def test_finding_quat_log_near_minus_one_overflows_to_inf_and_nan(built):
    """Near q = −1 with |v| below π/DBL_MAX ≈ 1.75e-308, Log's atan2(|v|, w)/|v| = π/|v|
    overflows: the vector part is ±Inf where v has a component and NaN (Inf · 0) where it is 0.
    The principal Log is the tiny −2v (the Log of −q), and even gonum's own branch is finite
    (2π along v)."""
    q = np.array([[-1.0, 2.0**-1074, 0.0, 0.0], [-1.0, 1e-308, -1e-308, 0.0]])
    want = _reference("S3", "log", [q])
    assert np.all(np.isfinite(want)) and np.all(np.abs(want) < 1e-300)
    got = _gonum("S3", "log", q)
    assert got[0, 0] == np.inf and np.isnan(got[0, 1:]).all()
    assert (got[1, 0], got[1, 1]) == (np.inf, -np.inf) and np.isnan(got[1, 2])
    # just above the threshold the output is gonum's branch, finite
    assert np.isfinite(_gonum("S3", "log", [-1.0, 3e-308, 0.0, 0.0])).all()


def test_quat_log_near_the_identity_is_accurate(built):
    """Near q = 1, atan2(|v|, w)/|v| stays 1 (to an ulp) down to subnormal |v|: the S³ Log is
    2v, within a few eps of the reference, for |v| from 1e-3 to 2⁻¹⁰⁷⁴."""
    v = np.array([1e-3, 1e-8, 1e-100, 1e-310, 2.0**-1074])
    q = np.stack([np.sqrt(1 - v * v), v, -v / 2, 0 * v], axis=1)
    want = _reference("S3", "log", [q])
    got = _gonum("S3", "log", q)
    scale = np.abs(want).max(axis=1, keepdims=True)  # norms of subnormal vectors underflow
    err = np.linalg.norm((got - want) / scale, axis=1) / np.linalg.norm(want / scale, axis=1)
    assert err.max() <= 4 * EPS, err


def test_gate_fails_gonum_s3_log_near_pi_on_the_other_branch_only(built):
    run_ = runner.run(NAME, budget="quick", groups=["S3"], ops=["log", "exp"],
                      dtypes=["float64"], progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case, c.regime) for c in verdict.failures}
    assert failed == {("S3.log.float64", "near_pi")}
    assert all("non-principal" in c.message for c in verdict.failures)


# ----------------------------------------------------------------------------------------------
# Reproducers


def test_snippet_has_one_exact_literal_per_input_value():
    for group, op in sorted(OFFERED):
        sizes = catalogue.input_sizes(group, op, CONVENTION)
        values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
                  for k, s in enumerate(sizes)]
        source = snippet(NAME, group, op, "float64", [[v.hex() for v in vs] for vs in values])
        assert "func main()" in source and "gonum.org/v1/gonum/num/quat" in source
        for vs in values:
            for v in vs:
                bits = int(np.array(v).view(np.uint64))
                assert f"math.Float64frombits(0x{bits:016x}) /* {v.hex()} */" in source
    with pytest.raises(KeyError, match="does not offer SO3.exp"):
        snippet(NAME, "SO3", "exp", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="float64 only"):
        snippet(NAME, "S3", "log", "float32", [["0x0.0p+0"] * 4])
    with pytest.raises(ValueError, match="takes 2 input"):
        snippet(NAME, "S3", "act", "float64", [["0x0.0p+0"] * 4])
    with pytest.raises(ValueError, match="has 3 values, expected 4"):
        snippet(NAME, "S3", "log", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(KeyError, match="not a Go driver target"):
        snippet("eigen-O2", "S3", "log", "float64", [["0x0.0p+0"] * 4])


def _run_snippets(tmp_path: Path, sources: dict[str, str]) -> dict[str, list[str]]:
    """Build each source as a command of a copy of the driver's module (its go.mod and go.sum:
    with GOPROXY=off nothing is downloaded) and return what each prints."""
    module = tmp_path / "snippets"
    module.mkdir()
    for name in ("go.mod", "go.sum"):
        shutil.copy(GO_DIR / name, module / name)
    for stem, source in sources.items():
        (module / stem).mkdir()
        (module / stem / "main.go").write_text(source)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    env = dict(os.environ, GOPROXY="off", **GO_ENV)
    proc = subprocess.run([_go(), "build", "-trimpath", "-buildvcs=false", "-o", str(bin_dir),
                           "./..."], cwd=module, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    return {stem: subprocess.run([str(bin_dir / stem)], capture_output=True, text=True,
                                 check=True, timeout=30).stdout.split()
            for stem in sources}


def test_snippets_reproduce_the_drivers_outputs_bit_for_bit(built, tmp_path):
    """The reproducers of the Log findings and of an op of each other kind, compiled against
    the pinned gonum and run, print what the driver returned, bit for bit."""
    axis = np.array([1.0, -2.0, 2.0]) / 3.0
    q = _reference("S3", "exp", [2.5 * axis[None, :]])
    R = _reference("SO3", "exp", [np.array([[0.3, -0.2, 0.9]])])
    cases = {
        "s3_log_near_minus_one": ("S3", "log", [np.array([[-1.0, 1e-308, -1e-308, 0.0]])]),
        "s3_log_other_branch": ("S3", "log", [-q]),
        "s3_exp": ("S3", "exp", [2.5 * axis[None, :]]),
        "s3_compose": ("S3", "compose", [q, q[:, [0, 2, 3, 1]]]),
        "s3_inverse": ("S3", "inverse", [q]),
        "s3_act": ("S3", "act", [q, np.array([[1.0, 2.0, -3.0]])]),
        "so3_from_quaternion": ("SO3", "from_quaternion", [q]),
        "so3_compose": ("SO3", "compose", [R, R.reshape(3, 3).T.reshape(1, 9).copy()]),
        "so3_act": ("SO3", "act", [R, np.array([[1.0, 2.0, -3.0]])]),
        "s3_from_axis_angle": ("S3", "from_axis_angle", [axis[None, :], np.array([[2.5]])]),
    }
    sources, expected = {}, {}
    for stem, (group, op, inputs) in cases.items():
        with WorkerClient.for_target(NAME) as client:
            res = client.call(group, op, inputs)
        assert res.ok, res.failure
        expected[stem] = res.output[0]
        sources[stem] = snippet(NAME, group, op, "float64",
                                [[float(v).hex() for v in a[0]] for a in inputs])
    printed = _run_snippets(tmp_path, sources)
    for stem, got in expected.items():
        words = printed[stem]
        bits = [int(w, 16) for w in words[1::2]]
        assert bits == got.view(np.uint64).tolist(), stem
    assert printed["s3_log_near_minus_one"][0::2] == ["+Inf", "-Inf", "NaN"]


def _regression_test(group, op, inputs, regime):
    """The report's Go regression test (verify.report.issues) for a finding at ``inputs``, the
    expected value the reference's."""
    want = _reference(group, op, inputs)[0]
    rep = {"expected_hi": [float(v).hex() for v in want], "condition": 1.0}
    case = f"{group}.{op}.float64"
    record = {"targets": [{"name": NAME, "driver": {"language": "Go"}}],
              "findings": [{"reproducer": rep, "case": case, "regime": regime,
                            "dtype": "float64"}]}
    source = snippet(NAME, group, op, "float64", [[float(v).hex() for v in a[0]]
                                                  for a in inputs])
    defect = {"snippet": source, "reproducer": rep, "findings": [0], "cases": [case],
              "regimes": [regime], "target": NAME}
    return issues.regression_test(record, defect)


def test_the_reports_go_regression_test_fails_on_the_defect_and_passes_where_gonum_is_right(
        built, tmp_path):
    """`go test` on the bug report's regression test: the Inf/NaN Log near −1 fails it, an
    accurate S³ Exp passes it (both expected values from the reference)."""
    module = tmp_path / "regression"
    module.mkdir()
    for name in ("go.mod", "go.sum"):
        shutil.copy(GO_DIR / name, module / name)
    cases = {"defect": ("S3", "log", [np.array([[-1.0, 1e-308, -1e-308, 0.0]])], "near_pi"),
             "accurate": ("S3", "exp", [np.array([[0.3, -1.2, 0.7]])], "medium")}
    for stem, (group, op, inputs, regime) in cases.items():
        lang, source = _regression_test(group, op, inputs, regime)
        assert lang == "go" and "func main()" not in source and '"fmt"' not in source
        (module / stem).mkdir()
        (module / stem / "main_test.go").write_text(source)
    env = dict(os.environ, GOPROXY="off", **GO_ENV)
    proc = subprocess.run([_go(), "test", "-vet=off", "-trimpath", "-buildvcs=false", "./defect",
                           "./accurate"], cwd=module, env=env, capture_output=True, text=True,
                          timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 1, out
    assert re.search(r"^ok\s+\S+/accurate", out, re.MULTILINE), out
    assert re.search(r"^FAIL\s+\S+/defect", out, re.MULTILINE), out
    assert "output 0 is +Inf" in out


def test_new_rotation_is_s3_from_axis_angle_normalising_the_axis(built):
    """r3.NewRotation(θ, u) takes any non-zero axis (its norm is divided out) and any angle;
    against the reference, within 2 eps, and the identity at θ = 0 exactly."""
    u = np.array([[3.0, -4.0, 12.0], [1e-200, 0.0, 0.0], [0.0, 1.0, 0.0]])
    theta = np.array([[0.7], [-2.0], [0.0]])
    with WorkerClient.for_target(NAME) as client:
        res = client.call("S3", "from_axis_angle", [u, theta])
    assert res.ok, res.failure
    got = res.output
    want = _reference("S3", "from_axis_angle", [u, theta])
    assert np.max(np.abs(got - want)) <= 2 * 2.0**-52
    assert got[2].tolist() == [1.0, 0.0, 0.0, 0.0]
