"""What the compiled drivers' tests share: raw protocol sessions with a driver binary, and the
checks every driver gets (a standard run, bits moved unchanged, malformed calls, broken
streams, unknown fields and end of input), parametrised by the driver's target name or binary
and by what that driver's messages say.

Each test file (test_eigen.py, test_rust.py) keeps its thin test functions and the expectations
that differ per driver; every expected number is exact by construction, never the driver's.
"""

from __future__ import annotations

import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from verdict_agreement import assert_gate_and_report_agree

from verify import runner
from verify.drivers import drivers
from verify.worker.client import WorkerClient
from verify.worker.protocol import ProtocolError, encode, read_message

# ----------------------------------------------------------------------------------------------
# Raw protocol sessions: bytes in, every reply frame, the exit status and stderr out.


def session(binary: Path, data: bytes, timeout: float = 30):
    proc = subprocess.run([str(binary)], input=data, capture_output=True, timeout=timeout)
    stream, replies, pos = memoryview(proc.stdout), [], 0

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


def call(id_, group, op, dtype, arrays, **override):
    """A call message; ``override`` replaces (or adds) header fields."""
    payload = b"".join(np.ascontiguousarray(a, dtype="<f8" if dtype == "float64" else "<f4")
                       .tobytes() for a in arrays)
    header = {"type": "call", "id": id_, "group": group, "op": op, "dtype": dtype,
              "n": len(arrays[0]) if arrays else 0, "sizes": [a.shape[1] for a in arrays]}
    header.update(override)
    return encode(header, payload)


def frame(header_bytes: bytes, payload: bytes = b"") -> bytes:
    """A frame around header bytes that need not be a valid header."""
    return b"LVWP" + struct.pack("<I", len(header_bytes)) + header_bytes + payload


# Streams that are not frames, each with what every driver's fatal message says about it (each
# test file adds the streams, or the wordings, that are its driver's own).
NOT_FRAMES = [
    (b"LVWX" + struct.pack("<I", 2) + b"{}", "expected the magic b'LVWP'"),
    (b"LVWP" + struct.pack("<I", 1) + b"{", "header length 1 outside 2..1048576"),
    (frame(b'{"type": "call", "nbytes": 0'), "header is not UTF-8 JSON"),
    (frame(b'{"type": "call", "id": NaN, "nbytes": 0}'), "header is not UTF-8 JSON"),
    (frame(b'[1, 2]'), "header must be a JSON object"),
    (frame(b'{"nbytes": 0}'), "no string field 'type'"),
    (frame(b'{"type": "call", "nbytes": 1.5}'), "'nbytes' must be a non-negative integer"),
    (frame(b'{"type": "call", "nbytes": 16}', b"12345678"), "stream ended inside a message"),
]


# ----------------------------------------------------------------------------------------------
# Checks every driver gets


def built_drivers(names):
    """The drivers, each of ``names`` asserted built (for a fixture, once its Makefile ran)."""
    found = drivers()
    for name in names:
        assert found[name].built(), f"{found[name].path} missing after make"
    return found


def check_standard_run(name, cache, offered, dtypes, n=16, refused=()):
    """A standard run of target ``name`` (``n`` points a regime) has outputs of its dtype for
    every case of ``offered`` in each of ``dtypes``; the run, for the caller's checks of what it
    skipped. ``refused``: (group, dtype, what the error says) of cases the library may refuse
    by a documented precondition of its own (such a case either has outputs or fails saying
    that)."""
    run_ = runner.run(name, budget="standard", n=n, cache_dir=cache, progress=False)
    ran = [c for c in run_.cases if not c.result.skipped]
    assert {(c.case.group, c.case.op) for c in ran} == offered
    assert {c.case.dtype for c in ran} == set(dtypes)
    allowed = {(group, dtype): says for group, dtype, says in refused}
    for c in ran:
        says = allowed.get((c.case.group, c.case.dtype))
        if c.result.error is not None and says is not None:
            assert says in c.result.error, f"{c.case.key()}: {c.result.error}"
            continue
        assert c.result.error is None, f"{c.case.key()}: {c.result.error}"
        assert c.outputs is not None and c.outputs.shape[0] == len(c.samples)
        assert c.outputs.dtype == np.dtype(c.case.dtype)
        assert c.result.summaries
    assert_gate_and_report_agree(run_, name, kind="driver")
    return run_


def check_so3_inverse_moves_every_bit_pattern(name, seed, n):
    """SO(3) inverse is a transpose: every bit pattern of ``n`` random rotations' entries, NaN
    payloads and subnormals included, must come back moved, never converted, in both
    dtypes."""
    rng = np.random.default_rng(seed)
    for dtype, uint in (("float64", np.uint64), ("float32", np.uint32)):
        bits = rng.integers(0, np.iinfo(uint).max, size=(n, 9), dtype=uint, endpoint=True)
        nan = 0x7FF0000000000001 if uint is np.uint64 else 0x7F800001
        bits[0, :3] = np.array([1, nan, 0], dtype=uint)  # smallest subnormal, a signalling NaN, +0
        with WorkerClient.for_target(name) as client:
            res = client.call("SO3", "inverse", [bits.view(dtype)], dtype)
        assert res.ok, res.failure
        want = bits.reshape(n, 3, 3).transpose(0, 2, 1).reshape(n, 9)
        assert np.array_equal(res.output.view(uint), want)


@dataclass(frozen=True)
class Probe:
    """A one-input op a driver offers, one point of it and its output, exact by construction:
    the good call of ``check_malformed_calls`` and ``check_unknown_fields_and_end_of_input``."""

    group: str
    op: str
    point: tuple[float, ...]
    output: tuple[float, ...]

    def input(self):
        return np.array([self.point])


IDENTITY = tuple(np.eye(3).ravel().tolist())
SO3_INVERSE = Probe("SO3", "inverse", IDENTITY, IDENTITY)
"""The default probe: the transpose of the identity."""


def check_malformed_calls(binary, unsupported, id_says, ping_says, extra=(), probe=SO3_INVERSE):
    """Malformed calls each get an error reply (``bad_request``, or ``unsupported`` for an op
    the driver does not offer) and the driver keeps serving: the good call after them gets its
    result, and nothing after a shutdown is answered.

    ``unsupported``: (group, op, input size, what its error says) of an op not offered;
    ``id_says``, ``ping_says``: what the errors for the id "three" and for an unknown message
    type say; ``extra``: (message, what its error says) for further malformed calls, with ids
    9, 10, …; ``probe``: the op the calls are made to (SO(3) inverse unless the driver lacks
    it). Returns the good call's result header."""
    R = probe.input()
    g, o, size = probe.group, probe.op, R.shape[1]
    wrong = 3 if size != 3 else 9
    group, op, size_unsupported, unsupported_says = unsupported
    bad = [
        (call(1, g, o, "float64", [R], sizes=[wrong]),
         [f"'sizes' = [{wrong}]; {g}.{o} takes [{size}]"]),
        (call(2, g, o, "float64", [R], n=2),
         [f"payload has {8 * size} bytes; n = 2", f"need {16 * size}"]),
        (call("three", g, o, "float64", [R]), [id_says]),
        (call(4, group, op, "float64", [np.zeros((1, size_unsupported))]), [unsupported_says]),
        (call(5, g, o, "float16", [R]), ["'dtype' = \"float16\""]),
        (call(6, g, o, "float64", [R], n=-1),
         ["'n' must be a non-negative integer, got -1"]),
        (call(7, g, None, "float64", [R]), ["'group' and 'op'"]),
        (encode({"type": "ping", "id": 8}), [ping_says]),
        *((message, [says]) for message, says in extra),
    ]
    good_id = len(bad) + 1
    good = call(good_id, g, o, "float64", [R])
    messages = [m for m, _ in bad] + [good, encode({"type": "shutdown"}),
                                      good]  # after shutdown: never answered
    status, replies, _ = session(binary, b"".join(messages))
    assert status == 0
    hello, *answers = replies
    assert hello[0]["type"] == "hello"
    kinds = [(h["type"], h.get("id"), h.get("kind")) for h, _ in answers]
    assert kinds == [
        ("error", 1, "bad_request"), ("error", 2, "bad_request"),
        ("error", "three", "bad_request"), ("error", 4, "unsupported"),
        ("error", 5, "bad_request"), ("error", 6, "bad_request"), ("error", 7, "bad_request"),
        ("error", 8, "bad_request"),
        *(("error", i, "bad_request") for i in range(9, good_id)),
        ("result", good_id, None),
    ]
    text = [h.get("message", "") for h, _ in answers]
    for (_, says), message in zip(bad, text):
        for part in says:
            assert part in message, f"{part!r} not in {message!r}"
    header, payload = answers[-1]
    assert (header["n"], header["m"], header["dtype"]) == (1, len(probe.output), "float64")
    assert np.frombuffer(payload, "<f8").tolist() == list(probe.output)
    return header


def check_not_frames_are_fatal(binaries, data, says):
    """Each of ``binaries`` (name: path) answers a stream ``data`` that is not frames with its
    hello, one fatal message that says ``says``, and exit status 3."""
    for name, binary in binaries.items():
        status, replies, _ = session(binary, data)
        assert status == 3, name
        assert [h["type"] for h, _ in replies] == ["hello", "fatal"], name
        assert "malformed message from the harness" in replies[1][0]["message"]
        assert says in replies[1][0]["message"], name


def check_unknown_fields_and_end_of_input(binary, *, probe=SO3_INVERSE, **fields):
    """A call (to ``probe``'s op) with the unknown header ``fields`` is answered as if they
    were not there, and end of input before any call is a clean exit after the hello."""
    status, replies, _ = session(binary, call(1, probe.group, probe.op, "float64",
                                              [probe.input()], **fields))
    assert status == 0
    assert [h["type"] for h, _ in replies] == ["hello", "result"]
    assert np.frombuffer(replies[1][1], "<f8").tolist() == list(probe.output)
    status, replies, _ = session(binary, b"")  # no call at all
    assert status == 0 and [h["type"] for h, _ in replies] == ["hello"]


ODD_FIELDS = {"extra": {"nested": [1, {"a": None}]},
              "note": "caf\u00e9 \\\"q\\\" \ud83d\ude00", "big": 1e308, "small": -1.5e-300}
"""Unknown header fields of every JSON kind (escapes, a surrogate pair, extreme numbers): a
driver must skip them."""


def check_build_info_and_usage(binary: Path, name: str):
    """``--build-info`` prints exactly the build record ``make`` wrote; an unknown option is
    a usage error (exit status 2, nothing on stdout)."""
    import json

    info = subprocess.run([str(binary), "--build-info"], capture_output=True, text=True,
                          timeout=30, check=True).stdout
    assert json.loads(info) == json.loads((binary.parent / f"{name}.json").read_text())
    usage = subprocess.run([str(binary), "--bogus"], capture_output=True, text=True,
                           timeout=30)
    assert usage.returncode == 2 and "usage:" in usage.stderr and usage.stdout == ""
