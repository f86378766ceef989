"""The command line imports only what the command being run needs: listing the commands imports
none of them, and only derive, claims and bch import sympy (timings: tests/benchmarks/
test_startup_bench.py)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from verify.cli import COMMANDS

PROBE = """
import contextlib, io, json, sys
from verify.cli import main
with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
    main(sys.argv[1:])
print(json.dumps(sorted(m for m in sys.modules
                        if m == "sympy" or m.startswith("verify.commands."))))
"""


def _imported(*argv: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.splitlines()[-1])


def test_listing_the_commands_imports_none_of_them():
    assert _imported("--help") == []


@pytest.mark.parametrize("command", ["gate", "check", "ops", "targets", "report", "derive"])
def test_a_command_imports_its_own_module_and_sympy_only_where_it_derives(command):
    got = set(_imported(command, "--help"))
    mine = f"verify.commands.{COMMANDS[command][0]}"
    assert mine in got
    assert ("sympy" in got) == (command in ("derive", "claims", "bch")), got
    # gate reuses check's options; nothing else of the other commands comes in
    allowed = {"verify.commands", mine} | ({"verify.commands.check"} if command == "gate"
                                           else set())
    assert got - {"sympy"} <= allowed, got


def test_every_command_still_has_its_help():
    for name, (_, text) in COMMANDS.items():
        done = subprocess.run([sys.executable, "-m", "verify.cli", name, "--help"],
                              capture_output=True, text=True, check=True)
        assert done.stdout.startswith(f"usage: lieverify {name}"), name
        assert text.split()[0] in done.stdout, name
