"""Start-up of the command line, as a user's shell pays it: ``lieverify --help`` and
``lieverify gate --help`` in a fresh interpreter each round (aim: --help ≤ 0.3 s).

``pytest tests/benchmarks/test_startup_bench.py --benchmark-only``.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

ARGV = {"help": ["--help"], "gate-help": ["gate", "--help"], "ops-help": ["ops", "--help"]}


@pytest.mark.parametrize("name", list(ARGV))
def test_startup(benchmark, name):
    argv = [sys.executable, "-m", "verify.cli", *ARGV[name]]

    def start():
        return subprocess.run(argv, capture_output=True, check=True)

    done = benchmark.pedantic(start, rounds=7, iterations=1, warmup_rounds=1)
    assert done.stdout.startswith(b"usage: lieverify")
