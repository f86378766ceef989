"""Start-up of the command line, as a user's shell pays it: ``lieverify --help`` and the
``--help`` of the commands CI runs most, in a fresh interpreter each round (aim: --help ≤ 0.3 s).
``entry-point`` is the installed ``lieverify`` script itself ([project.scripts] in
pyproject.toml: ``verify.cli:main``), where this interpreter's environment has one.

``make bench``, or ``pytest tests/benchmarks/test_startup_bench.py --benchmark-only`` (``make
test`` leaves tests/benchmarks out). What each command imports is checked, deterministically,
by tests/verify/test_cli_startup.py.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODULE = [sys.executable, "-m", "verify.cli"]
ARGV = {"help": ["--help"], "gate-help": ["gate", "--help"], "check-help": ["check", "--help"],
        "vectors-help": ["vectors", "--help"], "report-help": ["report", "--help"],
        "ops-help": ["ops", "--help"]}


def _entry_point() -> str | None:
    """The ``lieverify`` script of this interpreter's environment, if it is installed there."""
    here = Path(sys.executable).parent / "lieverify"
    return str(here) if here.exists() else shutil.which("lieverify")


def _time(benchmark, argv: list[str]) -> None:
    def start():
        return subprocess.run(argv, capture_output=True, check=True, cwd=ROOT)

    done = benchmark.pedantic(start, rounds=10, iterations=1, warmup_rounds=1)
    assert done.stdout.startswith(b"usage: lieverify")


@pytest.mark.parametrize("name", list(ARGV))
def test_startup(benchmark, name):
    _time(benchmark, [*MODULE, *ARGV[name]])


def test_startup_entry_point(benchmark):
    script = _entry_point()
    if script is None:
        pytest.skip("no installed `lieverify` script next to this interpreter nor on PATH "
                    "(pip install -e . installs it)")
    _time(benchmark, [script, "--help"])
