"""The command line imports only what the command being run needs: listing the commands imports
none of them, a command's ``--help`` imports neither numpy nor the reference (sympy, flint,
mpmath) nor matplotlib, and measuring (gate, check, report) never imports sympy nor matplotlib
(timings: tests/benchmarks/test_startup_bench.py). Deterministic: each check reads
``sys.modules`` of a fresh interpreter after the command."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from verify.cli import COMMANDS

ROOT = Path(__file__).resolve().parents[2]

PROBE = """
import contextlib, io, json, sys
from verify.cli import main
with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
    main(sys.argv[1:])
print(json.dumps(sorted(m for m in sys.modules
                        if m in ("sympy", "matplotlib", "flint", "mpmath", "numpy")
                        or m.startswith(("verify.commands.", "reference.symbolic",
                                         "reference.precise")))))
"""

HEAVY = {"sympy", "matplotlib", "flint", "mpmath", "numpy"}


def _imported(*argv: str, cwd: Path = ROOT) -> set[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    done = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True,
                          check=True, cwd=cwd, env=env)
    return set(json.loads(done.stdout.splitlines()[-1]))


def test_listing_the_commands_imports_none_of_them():
    assert _imported("--help") == set()


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_commands_help_imports_no_heavy_library(command):
    got = _imported(command, "--help")
    assert not got & HEAVY, got
    assert not {m for m in got if m.startswith("reference.precise")}, got
    if command != "bch":  # bch's degree check is reference.symbolic.bch (no sympy)
        assert not {m for m in got if m.startswith("reference.symbolic")}, got


@pytest.mark.parametrize("command", ["gate", "check", "ops", "targets", "report", "derive"])
def test_a_command_imports_its_own_module_only(command):
    got = {m for m in _imported(command, "--help") if m.startswith("verify.commands.")}
    mine = f"verify.commands.{COMMANDS[command][0]}"
    assert mine in got
    # gate reuses check's options; nothing else of the other commands comes in
    allowed = {mine} | ({"verify.commands.check"} if command == "gate" else set())
    assert got <= allowed, got


def test_deriving_imports_sympy():
    """The symbolic commands do import it once they run (and the probe sees it)."""
    got = _imported("derive", "taylor", "A", "--order", "4")
    assert {"sympy", "verify.commands.derive"} <= got, got


QUICK = ["careful", "--budget", "quick", "--group", "SO3", "--op", "exp", "--dtype", "float64",
         "--n", "8"]


@pytest.mark.parametrize("argv", [
    ["gate", *QUICK],
    ["check", *QUICK],
    ["report", "--targets", "careful", "--budget", "quick", "--group", "SO3", "--op", "exp",
     "--dtype", "float64", "--n", "8", "--no-speed", "--no-plots", "--no-claims",
     "--json", "record.json"],
], ids=["gate", "check", "report"])
def test_measuring_imports_neither_sympy_nor_matplotlib(argv, tmp_path):
    """gate, check and a report without figures nor claims compute values (numpy, the Arb
    reference) but never import sympy, nor matplotlib, nor mpmath (gate's speed comparison
    needs it only with --bench)."""
    got = _imported(*argv, cwd=tmp_path)
    assert "numpy" in got  # it did measure
    assert not got & {"sympy", "matplotlib", "mpmath"}, got


def test_the_light_copies_agree_with_the_library():
    """Option choices the commands declare without importing the module that uses them."""
    from reference import ops
    from reference.symbolic import claims, derive
    from verify import autodiff, vectors
    from verify.commands import autodiff as autodiff_command
    from verify.commands import claims as claims_command
    from verify.commands import vectors as vectors_command

    assert vectors_command.FORMATS == vectors.FORMATS
    assert autodiff_command.OPS == autodiff.OPS
    assert claims_command.SEED_PATH == claims.SEED_PATH
    assert list(derive.GROUP_MODULES) == list(ops.GROUPS)  # derive --help lists ops.GROUPS


def test_every_command_still_has_its_help():
    for name, (_, text) in COMMANDS.items():
        done = subprocess.run([sys.executable, "-m", "verify.cli", name, "--help"],
                              capture_output=True, text=True, check=True, cwd=ROOT)
        assert done.stdout.startswith(f"usage: lieverify {name}"), name
        assert text.split()[0] in done.stdout, name
