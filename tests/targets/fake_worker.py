"""A worker written from PROTOCOL.md alone (standard library only), misbehaving on request.

usage: fake_worker.py MODE [STATE_FILE]

MODE: ok, garbage-handshake, wrong-sizes, wrong-version, no-hello, exit, silent,
      garbage-once (garbage instead of the first reply, recorded in STATE_FILE; correct after),
      wrong-id, short-payload, bad-times (offers the optional feature "repeat" and answers
      a repeated call with one time too few).
"""

import json
import os
import struct
import sys
import time

MODE = sys.argv[1]
STATE = sys.argv[2] if len(sys.argv) > 2 else None
out = sys.stdout.buffer
inp = sys.stdin.buffer


def send(header, payload=b""):
    header = dict(header, nbytes=len(payload))
    text = json.dumps(header).encode()
    out.write(b"LVWP" + struct.pack("<I", len(text)) + text + payload)
    out.flush()


def receive():
    prefix = inp.read(8)
    if len(prefix) < 8:
        return None, b""
    (length,) = struct.unpack("<I", prefix[4:])
    header = json.loads(inp.read(length))
    return header, inp.read(header["nbytes"])


CONVENTION = {"tangent_order": "phi_rho", "quaternion_order": "wxyz",
              "sim3_matrix": "R_t_sinv", "rotation_form": "matrix"}
TARGET = {"name": "fake", "version": "1", "convention": CONVENTION, "dtypes": ["float64"],
          "ops": [{"group": "SO3", "op": "exp", "inputs": [3], "output": 9}]}

if MODE == "exit":
    sys.stderr.write("fake worker: giving up at once\n")
    sys.exit(5)
if MODE == "silent":
    time.sleep(60)
if MODE == "garbage-handshake":
    out.write(b"Hello, I am not a protocol message\n")
    out.flush()
    time.sleep(60)
if MODE == "no-hello":
    send({"type": "result", "id": 1})
    time.sleep(60)
if MODE == "wrong-version":
    send({"type": "hello", "protocol": 99, "target": TARGET})
    time.sleep(60)
if MODE == "wrong-sizes":
    bad = dict(TARGET, ops=[{"group": "SO3", "op": "exp", "inputs": [4], "output": 9}])
    send({"type": "hello", "protocol": 1, "target": bad})
    time.sleep(60)

FEATURES = ["repeat"] if MODE == "bad-times" else []
send({"type": "hello", "protocol": 1, "target": TARGET, "worker": {"language": "python-fake"},
      "features": FEATURES})
while True:
    header, payload = receive()
    if header is None or header["type"] == "shutdown":
        sys.exit(0)
    n = header["n"]
    identity = struct.pack("<9d", 1, 0, 0, 0, 1, 0, 0, 0, 1) * n
    reply = {"type": "result", "id": header["id"], "dtype": "float64", "n": n, "m": 9}
    if MODE == "garbage-once" and not os.path.exists(STATE):
        open(STATE, "w").close()
        out.write(b"\x00garbage where a reply should be" * 4)
        out.flush()
        time.sleep(60)
    if MODE == "bad-times" and "repeat" in header:
        reply["times"] = [0.001] * (header["repeat"] - 1)
    if MODE == "wrong-id":
        reply["id"] = header["id"] + 100
    if MODE == "short-payload":
        identity = identity[:-8]
        out.write(b"LVWP")
        text = json.dumps(dict(reply, nbytes=len(identity) + 8)).encode()
        out.write(struct.pack("<I", len(text)) + text + identity)
        out.flush()
        sys.exit(0)
    send(reply, identity)
