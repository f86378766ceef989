"""Framing of the worker protocol (PROTOCOL.md): magic, header length, JSON header, payload.

Shared by the worker (server) and the harness (client) side; standard library and numpy only,
Python ≥ 3.8.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Callable

import numpy as np

MAGIC = b"LVWP"
PROTOCOL_VERSION = 1
MAX_HEADER_BYTES = 1 << 20
PREFIX_BYTES = 8
DTYPE_CODES = {"float64": "<f8", "float32": "<f4"}
ITEMSIZE = {"float64": 8, "float32": 4}


class ProtocolError(Exception):
    """Bytes on a protocol stream that are not a well-formed message."""


def encode(header: dict, payload: bytes = b"") -> bytes:
    """One message: ``header`` (``nbytes`` is set here) followed by ``payload``."""
    return _head(header, len(payload)) + payload


def encode_parts(header: dict, parts) -> list:
    """One message as buffers to write in turn: the prefix and header, then ``parts`` (arrays
    or bytes, the payload in order) as they are, never joined into one copy."""
    parts = [_bytes_view(p) for p in parts]
    return [_head(header, sum(len(p) for p in parts)), *parts]


def _bytes_view(part) -> memoryview:
    view = memoryview(part)
    return view.cast("B") if view.nbytes else memoryview(b"")


def _head(header: dict, nbytes: int) -> bytes:
    header = dict(header)
    header["nbytes"] = nbytes
    text = json.dumps(header, separators=(",", ":"), allow_nan=False).encode("utf-8")
    return MAGIC + struct.pack("<I", len(text)) + text


def header_length(prefix: bytes) -> int:
    """The header length from the 8-byte prefix; ``ProtocolError`` says what was seen instead."""
    if prefix[:4] != MAGIC:
        raise ProtocolError(f"expected the magic {MAGIC!r} at the start of a message, got "
                            f"{bytes(prefix)!r} (did something else write to the stream?)")
    (length,) = struct.unpack("<I", prefix[4:8])
    if not 2 <= length <= MAX_HEADER_BYTES:
        raise ProtocolError(f"header length {length} outside 2..{MAX_HEADER_BYTES}")
    return length


def decode_header(raw: bytes) -> dict:
    try:
        header = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise ProtocolError(f"header is not UTF-8 JSON ({exc}): {raw[:200]!r}") from None
    if not isinstance(header, dict):
        raise ProtocolError(f"header must be a JSON object, got {raw[:200]!r}")
    if not isinstance(header.get("type"), str):
        raise ProtocolError(f"header has no string field 'type': {raw[:200]!r}")
    nbytes = header.get("nbytes")
    if not isinstance(nbytes, int) or isinstance(nbytes, bool) or nbytes < 0:
        raise ProtocolError(f"header field 'nbytes' must be a non-negative integer, got "
                            f"{nbytes!r}")
    return header


def read_message(
    read_exact: Callable[[int], bytes], max_payload: int | None = None
) -> tuple[dict, bytes]:
    """Read one message with ``read_exact(n)`` (exactly n bytes, or ``EOFError``).

    ``EOFError`` before the first byte means a clean end of stream; an end inside a message is a
    ``ProtocolError``.
    """
    prefix = read_exact(PREFIX_BYTES)
    try:
        header = decode_header(read_exact(header_length(prefix)))
        nbytes = header["nbytes"]
        if max_payload is not None and nbytes > max_payload:
            raise ProtocolError(f"{header['type']!r} message announces {nbytes} payload bytes, "
                                f"more than the {max_payload} expected")
        payload = read_exact(nbytes) if nbytes else b""
    except EOFError:
        raise ProtocolError("stream ended inside a message") from None
    return header, payload


def as_payload(array: np.ndarray, dtype: str) -> np.ndarray:
    """``array`` as the row-major little-endian ``dtype`` array whose bytes are the payload
    (the array itself where it already is one: no copy)."""
    return np.ascontiguousarray(array, dtype=DTYPE_CODES[dtype])


def from_bytes(data: bytes, dtype: str, rows: int, cols: int) -> np.ndarray:
    """An owned, writable, native-endian (rows, cols) array from little-endian bytes."""
    array = np.frombuffer(data, dtype=DTYPE_CODES[dtype], count=rows * cols)
    return array.astype(dtype).reshape(rows, cols)
