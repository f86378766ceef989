"""The Python worker: serve one Target over stdin/stdout (PROTOCOL.md).

Runs as ``python -m verify.worker TARGET_SPEC``, possibly under another interpreter, so it
imports only the standard library, numpy, the light contract modules and the target (Python
≥ 3.8, numpy 1.x or 2.x). The protocol streams are private duplicates of fds 0 and 1; fd 1 then
points at stderr and fd 0 at /dev/null, so a library that prints or reads cannot corrupt them.
"""

from __future__ import annotations

import faulthandler
import os
import platform
import sys
import time
import traceback
from typing import Any, BinaryIO

import numpy as np

from verify.targets.base import DTYPES, Target, TargetInputError, signature
from verify.worker.protocol import (
    ITEMSIZE,
    PROTOCOL_VERSION,
    ProtocolError,
    as_payload,
    encode_parts,
    from_bytes,
    read_message,
)

EXIT_FATAL = 3
FEATURES = ("repeat",)
"""Optional parts of the protocol this worker speaks (PROTOCOL.md, "Optional features")."""
MAX_REPEAT = 1000


def _read_exact(stream: BinaryIO):
    def read(n: int) -> bytes:
        data = stream.read(n)
        if data is None or len(data) < n:
            if not data:
                raise EOFError
            raise ProtocolError(f"stream ended after {len(data)} of {n} bytes")
        return data

    return read


class _Channel:
    def __init__(self) -> None:
        self.incoming = os.fdopen(os.dup(0), "rb")
        self.outgoing = os.fdopen(os.dup(1), "wb")
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.close(null)
        sys.stdout.flush()
        os.dup2(2, 1)

    def send(self, header: dict, payload=b"") -> None:
        for part in encode_parts(header, [payload]):
            self.outgoing.write(part)
        self.outgoing.flush()

    def receive(self):
        return read_message(_read_exact(self.incoming))


def _numpy_dispatch() -> list:
    """The SIMD targets numpy enabled in this process (after ``NPY_DISABLE_CPU_FEATURES``)."""
    try:
        from numpy._core import _multiarray_umath as m
    except ImportError:  # numpy 1.x
        from numpy.core import _multiarray_umath as m
    feats = getattr(m, "__cpu_features__", {})
    return sorted(d for d in getattr(m, "__cpu_dispatch__", []) if feats.get(d))


def _worker_info() -> dict:
    return {"language": "python", "implementation": platform.python_implementation(),
            "python": platform.python_version(), "numpy": np.__version__,
            "numpy_dispatch": _numpy_dispatch(), "pid": os.getpid()}


def _error(call_id: Any, kind: str, message: str, tb: str = "") -> dict:
    header = {"type": "error", "id": call_id, "kind": kind, "message": message}
    if tb:
        header["traceback"] = tb
    return header


def _parse_call(target: Target, header: dict, payload: bytes):
    """The call's arrays, or an ``error`` header (bad_request / unsupported)."""
    call_id = header.get("id")
    if not isinstance(call_id, int) or isinstance(call_id, bool):
        return _error(call_id, "bad_request", f"call field 'id' must be an integer, "
                                              f"got {call_id!r}")
    group, op, dtype, n = (header.get(k) for k in ("group", "op", "dtype", "n"))
    if not isinstance(group, str) or not isinstance(op, str):
        return _error(call_id, "bad_request", "call needs string fields 'group' and 'op'")
    if dtype not in DTYPES:
        return _error(call_id, "bad_request", f"call field 'dtype' = {dtype!r}; expected one "
                                              f"of {', '.join(DTYPES)}")
    if not isinstance(n, int) or isinstance(n, bool) or n < 0:
        return _error(call_id, "bad_request", f"call field 'n' must be a non-negative "
                                              f"integer, got {n!r}")
    if not target.offers(group, op):
        return _error(call_id, "unsupported", f"target {target.name!r} does not offer "
                                              f"{group}.{op}")
    if dtype not in target.dtypes:
        return _error(call_id, "unsupported", f"target {target.name!r} does not support "
                                              f"{dtype} (supports {', '.join(target.dtypes)})")
    sizes = list(signature(group, op, target.convention).inputs)
    if header.get("sizes") != sizes:
        return _error(call_id, "bad_request", f"call field 'sizes' = {header.get('sizes')!r}; "
                                              f"{group}.{op} takes {sizes}")
    expected = n * sum(sizes) * ITEMSIZE[dtype]
    if len(payload) != expected:
        return _error(call_id, "bad_request", f"payload has {len(payload)} bytes; n = {n} "
                                              f"points of sizes {sizes} in {dtype} need "
                                              f"{expected}")
    arrays, offset = [], 0
    for size in sizes:
        length = n * size * ITEMSIZE[dtype]
        arrays.append(from_bytes(payload[offset:offset + length], dtype, n, size))
        offset += length
    return arrays


def _answer(target: Target, header: dict, payload: bytes) -> tuple:
    parsed = _parse_call(target, header, payload)
    if isinstance(parsed, dict):
        return parsed, b""
    call_id, group, op, dtype = header["id"], header["group"], header["op"], header["dtype"]
    repeat = header.get("repeat", 1)
    if not isinstance(repeat, int) or isinstance(repeat, bool) or not 1 <= repeat <= MAX_REPEAT:
        return _error(call_id, "bad_request", f"call field 'repeat' must be an integer in "
                                              f"1..{MAX_REPEAT}, got {repeat!r}"), b""
    times = []
    for k in range(repeat):
        # each run on its own copy of the inputs (made outside the timing): a library that
        # writes into its arguments must not change the next run's inputs
        inputs = parsed if k == repeat - 1 else [a.copy() for a in parsed]
        start = time.perf_counter()
        try:
            result = target.run(group, op, inputs, dtype)
        except TargetInputError as exc:
            return _error(call_id, "bad_request", str(exc)), b""
        except (Exception, SystemExit) as exc:
            return _error(call_id, "exception", f"{group}.{op} raised {type(exc).__name__}: "
                                                f"{exc}", traceback.format_exc(limit=-20)), b""
        times.append(time.perf_counter() - start)
    seconds = times[-1]
    try:
        array = np.asarray(result)
        if array.dtype.kind not in "fiub" or array.ndim != 2:
            raise TypeError(f"{array.ndim}-d array of dtype {array.dtype}")
        data = as_payload(array, dtype)
    except Exception as exc:
        return _error(call_id, "bad_output", f"{group}.{op} returned {type(result).__name__} "
                                             f"that is not a 2-d float array: {exc}"), b""
    rows, cols = array.shape
    reply = {"type": "result", "id": call_id, "dtype": dtype, "n": rows, "m": cols,
             "seconds": seconds}
    if "repeat" in header:
        reply["times"] = times
    return reply, data


def serve(spec: str) -> int:
    """Resolve ``spec``, send the handshake, answer calls until shutdown or end of input."""
    channel = _Channel()
    faulthandler.enable(file=sys.stderr)
    try:
        from verify.targets.resolve import resolve_target

        target = resolve_target(spec)
    except Exception as exc:
        channel.send({"type": "fatal", "message": str(exc) or type(exc).__name__})
        return EXIT_FATAL
    channel.send({"type": "hello", "protocol": PROTOCOL_VERSION,
                  "target": target.info().to_dict(), "worker": _worker_info(),
                  "features": list(FEATURES)})
    while True:
        try:
            header, payload = channel.receive()
        except EOFError:
            return 0
        except ProtocolError as exc:
            channel.send({"type": "fatal", "message": f"malformed message from the harness: "
                                                      f"{exc}"})
            return EXIT_FATAL
        kind = header["type"]
        if kind == "shutdown":
            return 0
        if kind == "call":
            reply, data = _answer(target, header, payload)
            channel.send(reply, data)
        else:
            channel.send(_error(header.get("id"), "bad_request",
                                f"unknown message type {kind!r}; expected call or shutdown"))


def main(argv: list | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or args[0] in ("-h", "--help"):
        print("usage: python -m verify.worker TARGET_SPEC\n"
              "Serve one target over stdin/stdout; see verify/worker/PROTOCOL.md.",
              file=sys.stderr)
        return 2
    return serve(args[0])


__all__ = ["main", "serve"]
