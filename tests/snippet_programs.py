"""Run many reproducer snippets in one interpreter (one library import for all): each source
is executed in a fresh namespace and its one printed line (a JSON list of hex floats) read
back. Shared by the library tests (tests/libs) and the PyTorch ones (tests/torch)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

RUN_SOURCES = """
import contextlib, io, json, sys
out = []
for source in json.load(sys.stdin):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(source, "<snippet>", "exec"), {"__name__": "__main__"})
    out.append(buf.getvalue().strip())
print(json.dumps(out))
"""


def programs_output(sources, python=sys.executable, timeout=120, flags=()):
    """What each of ``sources`` prints (a JSON list of hex floats), run with ``python``."""
    done = subprocess.run([python, *flags, "-c", RUN_SOURCES], input=json.dumps(sources),
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr
    return [np.array([float.fromhex(h) for h in json.loads(line)])
            for line in json.loads(done.stdout)]
