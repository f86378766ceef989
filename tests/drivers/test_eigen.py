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
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from reference.conventions import Convention
from reference.precise import evaluate
from verify import bounds, gate, runner
from verify.cli import main
from verify.drivers import drivers, eigen_targets
from verify.drivers.eigen_targets import VARIANTS, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient
from verify.worker.protocol import ProtocolError, encode, read_message

ROOT = Path(__file__).resolve().parents[2]
EIGEN_DIR = ROOT / "verify" / "drivers" / "eigen"
NAMES = tuple(VARIANTS)
CONVENTION = Convention(quaternion_order="xyzw")
OFFERED = {
    ("SO3", "exp"), ("SO3", "log"), ("SO3", "to_quaternion"), ("SO3", "from_quaternion"),
    ("SO3", "compose"), ("SO3", "inverse"), ("SO3", "act"),
    ("S3", "compose"), ("S3", "inverse"), ("S3", "act"),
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
    found = drivers()
    for name in NAMES:
        assert found[name].built(), f"{found[name].path} missing after make"
    return found


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("eigen-reference-cache")


# ----------------------------------------------------------------------------------------------
# Raw protocol sessions: bytes in, every reply frame and the exit status out.

def _session(binary: Path, data: bytes, timeout: float = 30):
    proc = subprocess.run([str(binary)], input=data, capture_output=True, timeout=timeout)
    stream, replies = memoryview(proc.stdout), []
    pos = 0

    def read_exact(n):
        nonlocal pos
        if pos >= len(stream):
            raise EOFError
        if pos + n > len(stream):
            raise ProtocolError(f"reply stream ended after {len(stream) - pos} of {n} bytes")
        chunk = bytes(stream[pos:pos + n])
        pos += n
        return chunk

    while True:
        try:
            replies.append(read_message(read_exact))
        except EOFError:
            break
    return proc.returncode, replies, proc.stderr.decode("utf-8", "replace")


def _call(id_, group, op, dtype, arrays, **override):
    payload = b"".join(np.ascontiguousarray(a, dtype="<f8" if dtype == "float64" else "<f4")
                       .tobytes() for a in arrays)
    n = len(arrays[0]) if arrays else 0
    header = {"type": "call", "id": id_, "group": group, "op": op, "dtype": dtype, "n": n,
              "sizes": [a.shape[1] for a in arrays]}
    header.update(override)
    return encode(header, payload)


def _frame(header_bytes: bytes, payload: bytes = b"") -> bytes:
    return b"LVWP" + struct.pack("<I", len(header_bytes)) + header_bytes + payload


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
    run_ = runner.run("eigen-O2", budget="standard", n=16, cache_dir=cache, progress=False)
    ran = [c for c in run_.cases if not c.result.skipped]
    assert {(c.case.group, c.case.op) for c in ran} == OFFERED
    assert {c.case.dtype for c in ran} == {"float64", "float32"}
    for c in ran:
        assert c.result.error is None, f"{c.case.key()}: {c.result.error}"
        assert c.outputs is not None and c.outputs.shape[0] == len(c.samples)
        assert c.outputs.dtype == np.dtype(c.case.dtype)
        assert c.result.summaries
    skipped = {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped}
    assert not skipped & OFFERED


def test_inputs_reach_the_kernel_and_outputs_leave_bit_for_bit(built):
    """SO(3) inverse is a transpose: every bit pattern, NaN payloads and subnormals included,
    must come back moved, never converted, in both dtypes."""
    rng = np.random.default_rng(3)
    for dtype, uint in (("float64", np.uint64), ("float32", np.uint32)):
        bits = rng.integers(0, np.iinfo(uint).max, size=(5, 9), dtype=uint, endpoint=True)
        bits[0, :3] = np.array([1, 0x7FF0000000000001 if uint is np.uint64 else 0x7F800001, 0],
                               dtype=uint)  # smallest subnormal, a signalling NaN, +0
        values = bits.view(dtype)
        with WorkerClient.for_target("eigen-O2") as client:
            res = client.call("SO3", "inverse", [values], dtype)
        assert res.ok, res.failure
        want = bits.reshape(5, 3, 3).transpose(0, 2, 1).reshape(5, 9)
        assert np.array_equal(res.output.view(uint), want)


@pytest.mark.parametrize("name", NAMES)
def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built, name):
    R = np.eye(3).reshape(1, 9)
    good = _call(9, "SO3", "inverse", "float64", [R])
    messages = [
        _call(1, "SO3", "inverse", "float64", [R], sizes=[3]),
        _call(2, "SO3", "inverse", "float64", [R], n=2),
        _call("three", "SO3", "inverse", "float64", [R]),
        _call(4, "SO3", "jl", "float64", [np.zeros((1, 3))]),
        _call(5, "SO3", "inverse", "float16", [R]),
        _call(6, "SO3", "inverse", "float64", [R], n=-1),
        _call(7, "SO3", None, "float64", [R]),
        encode({"type": "ping", "id": 8}),
        good,
        encode({"type": "shutdown"}),
        good,  # after shutdown: never answered
    ]
    status, replies, _ = _session(built[name].path, b"".join(messages))
    assert status == 0
    hello, *answers = replies
    assert hello[0]["type"] == "hello"
    kinds = [(h["type"], h.get("id"), h.get("kind")) for h, _ in answers]
    assert kinds == [
        ("error", 1, "bad_request"), ("error", 2, "bad_request"),
        ("error", "three", "bad_request"), ("error", 4, "unsupported"),
        ("error", 5, "bad_request"), ("error", 6, "bad_request"), ("error", 7, "bad_request"),
        ("error", 8, "bad_request"), ("result", 9, None),
    ]
    text = [h.get("message", "") for h, _ in answers]
    assert "'sizes' = [3]; SO3.inverse takes [9]" in text[0]
    assert "payload has 72 bytes; n = 2" in text[1] and "need 144" in text[1]
    assert "'id' must be an integer" in text[2]
    assert "does not offer SO3.jl" in text[3]
    assert "'dtype' = \"float16\"" in text[4]
    assert "'n' must be a non-negative integer, got -1" in text[5]
    assert "'group' and 'op'" in text[6]
    assert "unknown message type 'ping'" in text[7]
    header, payload = answers[-1]
    assert (header["n"], header["m"], header["dtype"]) == (1, 9, "float64")
    assert np.frombuffer(payload, "<f8").tolist() == np.eye(3).ravel().tolist()


@pytest.mark.parametrize("data, says", [
    (b"LVWX" + struct.pack("<I", 2) + b"{}", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", 1) + b"{", "header length 1 outside 2..1048576"),
    (_frame(b'{"type": "call", "nbytes": 0'), "header is not UTF-8 JSON"),
    (_frame(b'{"type": "call", "id": NaN, "nbytes": 0}'), "header is not UTF-8 JSON"),
    (_frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (_frame(b'[1, 2]'), "header must be a JSON object"),
    (_frame(b'{"nbytes": 0}'), "no string field 'type'"),
    (_frame(b'{"type": "call", "nbytes": 1.5}'), "'nbytes' must be a non-negative integer"),
    (_frame(b'{"type": "call", "nbytes": 16}', b"12345678"), "stream ended inside a message"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    for name in NAMES:
        status, replies, _ = _session(built[name].path, data)
        assert status == 3, name
        assert [h["type"] for h, _ in replies] == ["hello", "fatal"], name
        assert "malformed message from the harness" in replies[1][0]["message"]
        assert says in replies[1][0]["message"], name


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    R = np.eye(3).reshape(1, 9)
    status, replies, _ = _session(
        built["eigen-O2"].path,
        _call(1, "SO3", "inverse", "float64", [R], extra={"nested": [1, {"a": None}]},
              note="caf\u00e9 \\\"q\\\""))
    assert status == 0
    assert [h["type"] for h, _ in replies] == ["hello", "result"]
    status, replies, _ = _session(built["eigen-O2"].path, b"")  # no call at all
    assert status == 0 and [h["type"] for h, _ in replies] == ["hello"]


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
    assert "FAIL SO3.log.float64 [near_pi]" in out
    assert "FAIL SO3.log.float64 [small]" not in out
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
    (tmp_path / "repro.cpp").write_text(source)
    flags = built[name].build["flags"].replace("-DLIEVERIFY_BROKEN", "").split()
    subprocess.run(["g++", *flags, "-I/usr/include/eigen3", "repro.cpp", "-o", "repro"],
                   cwd=tmp_path, check=True, timeout=300)
    printed = subprocess.run([str(tmp_path / "repro")], capture_output=True, text=True,
                             check=True, timeout=30).stdout.split()
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()
    want = evaluate("SO3", "log", [R], CONVENTION, dtype=dtype).rounded[0]
    assert np.linalg.norm(got - want) / np.linalg.norm(want) > 1e-7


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
