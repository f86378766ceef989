"""The worker protocol end to end, through real subprocesses: every failure is a clean case."""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from faulty_target import FAULTS
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.targets import BUILTIN_TARGETS, TargetInputError
from verify.worker import WorkerClient, WorkerStartError
from verify.worker.client import REPO_ROOT
from verify.worker.protocol import MAGIC, ProtocolError, decode_header, encode, read_message

HERE = Path(__file__).parent
FAULTY = f"{HERE / 'faulty_target.py'}:target"
FAKE = [sys.executable, str(HERE / "fake_worker.py")]
EPS = float(np.finfo(np.float64).eps)
PHI = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0], [1e-9, 2e-9, 0.0]])


@pytest.fixture(scope="module")
def careful_worker():
    with WorkerClient("careful", timeout=30) as client:
        yield client


@pytest.fixture(scope="module")
def faulty():
    with WorkerClient(FAULTY, timeout=2.0) as client:
        yield client


def _reader(data: bytes):
    """read_exact over a byte string, EOFError when it runs out."""
    buffer = bytearray(data)

    def read_exact(n):
        if len(buffer) < n:
            raise EOFError
        chunk = bytes(buffer[:n])
        del buffer[:n]
        return chunk

    read_exact.rest = buffer
    return read_exact


def _still_works(client: WorkerClient) -> None:
    after = client.call("SO3", "exp", [PHI])
    assert after.ok, after.failure
    expected = BUILTIN_TARGETS["careful"].run("SO3", "exp", [PHI], "float64")
    np.testing.assert_array_equal(after.output, expected)


def test_handshake_declares_the_target(careful_worker):
    info = careful_worker.info
    target = BUILTIN_TARGETS["careful"]
    assert info == target.info()
    assert info.name == "careful" and info.dtypes == ("float64",)
    assert info.ops[("SE3", "exp")].inputs == (6,) and info.ops[("SE3", "exp")].output == 16
    assert careful_worker.worker["language"] == "python"
    assert info.skipped([("SO3", "exp"), ("SO3", "jl"), ("SE2", "log")]) == [
        ("SO3", "jl"), ("SE2", "log")]


def test_results_are_bit_identical_to_in_process_calls(careful_worker):
    rng = np.random.default_rng(1)
    xi = rng.normal(size=(257, 6))
    for group, op, x in [("SE3", "exp", xi), ("SE3", "V_inv", xi), ("S3", "exp", xi[:, :3])]:
        result = careful_worker.call(group, op, [x])
        assert result.ok, result.failure
        expected = BUILTIN_TARGETS["careful"].run(group, op, [x], "float64")
        assert result.output.shape == expected.shape and result.output.dtype == np.float64
        np.testing.assert_array_equal(result.output, expected)
        assert result.worker_seconds is not None and result.worker_seconds <= result.seconds


def test_a_repeated_call_runs_the_op_on_inputs_sent_once(careful_worker):
    """``repeat``: k runs in one call, each timed, the output that of a single call."""
    assert careful_worker.offers("repeat")
    rng = np.random.default_rng(2)
    xi = rng.normal(size=(300, 6))
    once = careful_worker.call("SE3", "exp", [xi])
    again = careful_worker.call("SE3", "exp", [xi], repeat=4)
    assert once.ok and again.ok, again.failure
    np.testing.assert_array_equal(again.output, once.output)
    assert once.times is None
    assert len(again.times) == 4 and all(t > 0 for t in again.times)
    assert again.worker_seconds == again.times[-1]
    for bad in (0, 1001):
        refused = careful_worker.call("SE3", "exp", [xi], repeat=bad)
        assert refused.kind == "bad_request" and "'repeat'" in refused.failure
    _still_works(careful_worker)


def test_repeat_only_where_the_worker_offers_it(tmp_path):
    with WorkerClient(FAKE + ["ok"], timeout=5) as client:
        assert not client.offers("repeat")
        with pytest.raises(ValueError, match="does not offer 'repeat'"):
            client.call("SO3", "exp", [PHI], repeat=3)
    with WorkerClient(FAKE + ["bad-times"], timeout=5) as client:
        assert client.offers("repeat")
        short = client.call("SO3", "exp", [PHI], repeat=3)
        assert short.kind == "malformed" and "'times'" in short.failure
        assert client.call("SO3", "exp", [PHI]).ok  # restarted


def test_empty_batch_and_unsupported_cases(careful_worker):
    empty = careful_worker.call("SO3", "exp", [np.zeros((0, 3))])
    assert empty.ok and empty.output.shape == (0, 9)
    missing = careful_worker.call("SO2", "exp", [np.zeros((1, 1))])
    assert missing.kind == "unsupported" and "SO2.exp" in missing.failure
    single = careful_worker.call("SO3", "exp", [PHI], dtype="float32")
    assert single.kind == "unsupported" and "float32" in single.failure


def test_harness_side_input_errors_are_raised_not_reported(careful_worker):
    with pytest.raises(TargetInputError, match=r"input 0 must have shape \(n, 3\)"):
        careful_worker.call("SO3", "exp", [np.zeros((2, 4))])


def test_inputs_that_would_be_rounded_are_refused(faulty):
    with pytest.raises(TargetInputError, match="not exactly representable in float32"):
        faulty.call("SO3", "exp", [PHI], dtype="float32")
    exact = faulty.call("SO3", "exp", [np.array([[0.5, 0.25, -1.0]])], dtype="float32")
    assert exact.ok and exact.output.dtype == np.float32


@settings(max_examples=40)
@given(st.sampled_from(["float64", "float32"]), st.integers(0, 40), st.data())
def test_transport_is_bit_exact_both_ways(faulty, dtype, n, data):
    floats = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True,
                       width=64 if dtype == "float64" else 32)
    x = np.array(data.draw(st.lists(floats, min_size=16 * n, max_size=16 * n)),
                 dtype=dtype).reshape(n, 16)
    result = faulty.call(*FAULTS["echo"], [x], dtype=dtype)
    assert result.ok, result.failure
    bits = "<u8" if dtype == "float64" else "<u4"
    np.testing.assert_array_equal(result.output.view(bits), x.view(bits))


def test_float32_round_trip(faulty):
    phi = PHI.astype(np.float32)
    result = faulty.call("SO3", "exp", [phi], dtype="float32")
    assert result.ok, result.failure
    assert result.output.dtype == np.float32
    expected = BUILTIN_TARGETS["careful"].ops[("SO3", "exp")](phi)
    np.testing.assert_array_equal(result.output, expected.astype(np.float32))


@pytest.mark.parametrize(
    "fault, kind, message",
    [
        ("abort", "crash", "died with SIGABRT"),
        ("segfault", "crash", "died with SIGSEGV"),
        ("hang", "timeout", "no reply within 2 s"),
        ("raise", "exception", "SO3.jr raised ValueError: the library under test gave up"),
        ("wrong_shape", "wrong_shape", r"returned shape \(3, 8\) float64, expected \(3, 9\)"),
        ("not_an_array", "bad_output", "not a 2-d float array"),
        ("exit", "exception", "raised SystemExit: 3"),
    ],
)
def test_each_failure_is_a_clean_case_and_the_next_case_runs(faulty, fault, kind, message):
    group, op = FAULTS[fault]
    sizes = faulty.info.ops[(group, op)].inputs
    before = faulty.pid
    result = faulty.call(group, op, [np.zeros((3, s)) for s in sizes])
    assert not result.ok and result.output is None
    assert result.kind == kind
    assert re.search(message, result.failure), result.failure
    _still_works(faulty)
    if kind in ("crash", "timeout"):
        assert faulty.pid != before  # restarted for the next case
    else:
        assert faulty.pid == before  # the worker stayed alive


def test_segfault_message_carries_the_stderr_tail(faulty):
    result = faulty.call(*FAULTS["segfault"], [np.zeros((1, 9))])
    assert result.kind == "crash"
    assert "Segmentation fault" in result.failure  # faulthandler's report, from stderr
    _still_works(faulty)


def test_library_output_on_stdout_cannot_corrupt_the_protocol(faulty):
    result = faulty.call(*FAULTS["prints"], [PHI])
    assert result.ok, result.failure
    np.testing.assert_array_equal(result.output, np.tile(np.eye(3).ravel(), (3, 1)))
    deadline = time.monotonic() + 5  # stderr is read by a thread: give it a moment
    while "library chatter" not in faulty.stderr_tail() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert "library chatter on sys.stdout" in faulty.stderr_tail()
    _still_works(faulty)


def test_garbage_on_the_protocol_stream_fails_the_case_and_recovers(tmp_path):
    state = tmp_path / "garbage-sent"
    with WorkerClient(FAKE + ["garbage-once", str(state)], timeout=5) as client:
        assert client.info.name == "fake"
        bad = client.call("SO3", "exp", [PHI])
        assert bad.kind == "malformed"
        assert "expected the magic b'LVWP'" in bad.failure
        good = client.call("SO3", "exp", [PHI])
        assert good.ok, good.failure
        np.testing.assert_array_equal(good.output, np.tile(np.eye(3).ravel(), (3, 1)))
        assert client.restarts == 1


@pytest.mark.parametrize(
    "mode, kind, message",
    [
        ("wrong-id", "malformed", "has id 101, expected 1"),
        ("short-payload", "malformed", "stream ended after"),
    ],
)
def test_malformed_replies(mode, kind, message):
    with WorkerClient(FAKE + [mode], timeout=5) as client:
        result = client.call("SO3", "exp", [PHI])
        assert result.kind == kind and message in result.failure, result.failure


@pytest.mark.parametrize(
    "mode, message",
    [
        ("garbage-handshake", "malformed handshake: expected the magic b'LVWP'"),
        ("wrong-sizes", "declares inputs [4] -> output 9, but reference.ops gives inputs [3]"),
        ("wrong-version", "speaks protocol version 99; this harness speaks 1"),
        ("no-hello", "expected a 'hello' message, got 'result'"),
        ("exit", "exited with status 5 before its handshake"),
        ("silent", "no handshake within 1 s"),
    ],
)
def test_malformed_handshake_is_a_clear_error(mode, message):
    with pytest.raises(WorkerStartError) as info:
        WorkerClient(FAKE + [mode], start_timeout=1.0 if mode == "silent" else 60.0)
    assert message in str(info.value)
    if mode == "exit":
        assert "giving up at once" in str(info.value)  # the stderr tail


@pytest.mark.parametrize(
    "spec, message",
    [
        ("no-such-target", "not a built-in target"),
        ("no_such_module_xyz:target", "module 'no_such_module_xyz' not found"),
        ("missing/file.py:target", "file 'missing/file.py' not found"),
        (f"{HERE / 'faulty_target.py'}:nothing", "has no attribute 'nothing'; targets defined "
                                                 "there: target"),
        (f"{HERE / 'faulty_target.py'}:not_a_target", "not_a_target is a int, not a Target"),
    ],
)
def test_bad_target_spec_fails_the_start_with_the_spec_named(spec, message):
    with pytest.raises(WorkerStartError) as info:
        WorkerClient(spec)
    assert "the worker could not start" in str(info.value)
    assert message in str(info.value)


def test_worker_runs_in_another_interpreter_without_lieverify_installed(tmp_path):
    """An interpreter with no site-packages at all, only numpy on its path: the worker needs
    neither an installed lieverify nor sympy, mpmath, flint or rich."""
    numpy_dir = Path(np.__file__).parent
    only_numpy = tmp_path / "only-numpy"
    only_numpy.mkdir()
    for entry in numpy_dir.parent.iterdir():
        if entry.name == "numpy" or entry.name.startswith("numpy.libs"):
            (only_numpy / entry.name).symlink_to(entry)
    python = tmp_path / "bare-python"
    python.write_text(f'#!/bin/sh\nexec {sys.executable} -S "$@"\n')
    python.chmod(0o755)
    env = dict(os.environ, PYTHONPATH=str(only_numpy))
    probe = subprocess.run([str(python), "-c", "import sympy"], env=env, capture_output=True)
    assert probe.returncode != 0  # sympy is really out of reach there
    with WorkerClient("careful", python=str(python), env=env, cwd=str(tmp_path)) as client:
        result = client.call("SO3", "log", [np.eye(3).reshape(1, 9)])
        assert result.ok, result.failure
        np.testing.assert_array_equal(result.output, np.zeros((1, 3)))


def test_for_target_uses_the_interpreter_the_target_names(tmp_path):
    target_file = tmp_path / "pinned.py"
    target_file.write_text(textwrap.dedent(f"""
        from verify.targets import BUILTIN_TARGETS, Target
        target = Target("pinned", "1", python={str(tmp_path / 'py')!r})
        target.add("SO3", "exp", BUILTIN_TARGETS["careful"].ops[("SO3", "exp")])
    """))
    marker = tmp_path / "ran"
    (tmp_path / "py").write_text(f'#!/bin/sh\ntouch {marker}\nexec {sys.executable} "$@"\n')
    (tmp_path / "py").chmod(0o755)
    with WorkerClient.for_target(f"{target_file}:target") as client:
        assert client.call("SO3", "exp", [PHI]).ok
    assert marker.exists()


SERVER_SIDE = [
    "verify/__init__.py", "verify/errors.py", "verify/worker/__init__.py",
    "verify/worker/__main__.py", "verify/worker/server.py", "verify/worker/protocol.py",
    "verify/targets/__init__.py", "verify/targets/base.py", "verify/targets/resolve.py",
    *sorted(str(p.relative_to(REPO_ROOT)) for p in
            (Path(REPO_ROOT) / "verify/targets/specimens").glob("*.py")),
    "reference/__init__.py", "reference/ops.py", "reference/conventions.py",
]


@pytest.mark.parametrize("path", SERVER_SIDE)
def test_worker_side_modules_parse_as_python_3_8(path):
    ast.parse((Path(REPO_ROOT) / path).read_text(), filename=path, feature_version=(3, 8))


def test_worker_side_imports_no_heavy_modules():
    code = ("import sys, verify.worker.server, verify.targets; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & "
            "{'sympy', 'mpmath', 'flint', 'rich', 'hypothesis', 'verify.worker.client'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=REPO_ROOT, check=True).stdout
    assert out.strip() == "[]"


def test_frames_round_trip_and_reject_garbage():
    payload = np.arange(6, dtype="<f8").tobytes()
    data = encode({"type": "result", "id": 3, "n": 2, "m": 3}, payload)
    assert data[:4] == MAGIC
    read_exact = _reader(data)
    header, body = read_message(read_exact)
    assert header["nbytes"] == len(payload) and body == payload
    with pytest.raises(EOFError):
        read_message(read_exact)  # clean end between messages
    with pytest.raises(ProtocolError, match="'nbytes' must be a non-negative integer"):
        decode_header(b'{"type": "call", "nbytes": -1}')
    with pytest.raises(ProtocolError, match="not UTF-8 JSON"):
        decode_header(b"\xff\xfe")
    with pytest.raises(ProtocolError, match="more than the 8 expected"):
        read_message(_reader(data), max_payload=8)
    with pytest.raises(ProtocolError, match="stream ended inside a message"):
        read_message(_reader(data[:-1]))


def test_a_worker_written_in_c_from_the_protocol_alone(tmp_path):
    compiler = shutil.which("cc")
    if compiler is None:
        pytest.skip("no C compiler")
    exe = tmp_path / "c_worker"
    subprocess.run([compiler, "-O1", "-o", str(exe), str(HERE / "c_worker.c"), "-lm"],
                   check=True, capture_output=True)
    with WorkerClient([str(exe)], timeout=10) as client:
        assert client.info.name == "c-so2"
        # what the worker said, and the dispatch signature the client adds (no numpy)
        assert {k: v for k, v in client.worker.items() if k != "dispatch"} == \
            {"language": "c"}
        # (and OpenBLAS's kernel where the environment forces one: OPENBLAS_CORETYPE)
        forced = {"openblas"} if os.environ.get("OPENBLAS_CORETYPE") else set()
        assert set(client.worker["dispatch"]) == {"host", "level", "libm"} | forced
        theta = np.array([[0.0], [0.5], [-3.0], [1e-300]])
        result = client.call("SO2", "exp", [theta])
        assert result.ok, result.failure
        c, s = np.cos(theta[:, 0]), np.sin(theta[:, 0])
        np.testing.assert_allclose(result.output, np.stack([c, -s, s, c], axis=1),
                                   rtol=4 * EPS, atol=0)
        assert client.call("SO3", "exp", [PHI]).kind == "unsupported"


def test_worker_command_line_usage_and_clean_end_of_input():
    env = dict(os.environ, PYTHONPATH=REPO_ROOT)
    usage = subprocess.run([sys.executable, "-m", "verify.worker"], capture_output=True,
                           text=True, env=env, timeout=60)
    assert usage.returncode == 2 and "usage: python -m verify.worker TARGET_SPEC" in usage.stderr
    # hello, then end of input: exit status 0, and nothing but the hello on stdout
    done = subprocess.run([sys.executable, "-m", "verify.worker", "note-eq6"], input=b"",
                          capture_output=True, env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    read_exact = _reader(done.stdout)
    header, _ = read_message(read_exact)
    assert header["type"] == "hello" and header["target"]["name"] == "note-eq6"
    assert not read_exact.rest


def test_garbage_sent_to_the_worker_gets_a_fatal_message():
    env = dict(os.environ, PYTHONPATH=REPO_ROOT)
    done = subprocess.run([sys.executable, "-m", "verify.worker", "careful"],
                          input=b"definitely not a frame", capture_output=True, env=env,
                          timeout=60)
    assert done.returncode == 3
    read_exact = _reader(done.stdout)
    assert read_message(read_exact)[0]["type"] == "hello"
    fatal, _ = read_message(read_exact)
    assert fatal["type"] == "fatal" and "malformed message from the harness" in fatal["message"]


DECOY = "raise ImportError('the working directory shadowed the real {name}')\n"


def _decoy_packages(where: Path, *names: str) -> None:
    """Packages named like the worker's imports that raise when imported: a user's repository
    with a ``numpy/`` or ``verify/`` folder in it."""
    for name in names:
        (where / name).mkdir()
        (where / name / "__init__.py").write_text(DECOY.format(name=name))


def test_decoy_packages_in_the_working_directory_do_not_shadow_the_worker(tmp_path):
    """... while a package of the repository that nothing installed still imports."""
    _decoy_packages(tmp_path, "numpy", "verify", "reference")
    (tmp_path / "mylib_in_repo").mkdir()
    (tmp_path / "mylib_in_repo" / "__init__.py").write_text("NAME = 'careful'\n")
    (tmp_path / "mytarget.py").write_text("from mylib_in_repo import NAME\n"
                                          "from verify.targets import BUILTIN_TARGETS\n"
                                          "target = BUILTIN_TARGETS[NAME]\n")
    for spec in ("careful", "mytarget.py:target"):  # a target file is still loaded by path
        with WorkerClient(spec, timeout=30, cwd=str(tmp_path)) as client:
            result = client.call("SO3", "exp", [PHI])
            assert result.ok, result.failure
            assert client.worker["numpy"] == np.__version__


def test_python_m_verify_worker_puts_the_working_directory_last_on_its_path(tmp_path):
    _decoy_packages(tmp_path, "numpy")
    env = dict(os.environ, PYTHONPATH=REPO_ROOT)
    done = subprocess.run([sys.executable, "-m", "verify.worker", "careful"], input=b"",
                          capture_output=True, env=env, cwd=tmp_path, timeout=60)
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    header, _ = read_message(_reader(done.stdout))
    assert header["type"] == "hello" and header["target"]["name"] == "careful"
