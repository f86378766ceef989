"""The ``lieverify`` command line: a thin layer over library functions.

Exit codes: 0 success (every claim holds, the gate passes), 1 a failing verdict, 2 bad usage or
bad input (with a message naming the problem).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from verify.errors import UserError

# command name -> (module under verify.commands, the one-line help ``lieverify --help`` lists and
# the command's own --help opens with). Only the module of the command being run is imported, so
# ``lieverify --help`` imports none and ``lieverify gate`` never imports sympy.
COMMANDS: dict[str, tuple[str, str]] = {
    "derive": (
        "derive",
        "exact Taylor coefficients (taylor NAME --order N) and derived closed forms (GROUP, "
        "all)",
    ),
    "bch": (
        "bch",
        "print log(exp X exp Y) to degree N with exact rational coefficients, in the Lyndon "
        "basis (X < Y, standard bracketing, [A,B] = AB - BA)",
    ),
    "claims": (
        "claims",
        "check the formulas a note or paper claims (default: the seed note's transcription)",
    ),
    "vectors": (
        "vectors",
        "write certified reference test vectors (JSON Lines, CSV or NPZ) for one operation",
    ),
    "advise": (
        "advise",
        "print the measured Taylor switch points: for each coefficient function and dtype, "
        "the θ below which its series is used, the series order (terms in θ²) and the max "
        "error in eps",
    ),
    "check": (
        "check",
        "measure a target's errors in eps against the reference, per regime, and print the "
        "table",
    ),
    "gate": (
        "gate",
        "gate a target: exit 0 within bounds and baseline, 1 past them, 2 for bad usage",
    ),
    "autodiff": (
        "autodiff",
        "check an autodiff target's derivatives of Exp and Log against the reference at θ = "
        "0, small θ, generic θ and near π (exit 1 on NaN/inf or an error past the tolerance)",
    ),
    "report": (
        "report",
        "measure the default targets (or --targets) and write the accuracy and speed report",
    ),
    "ops": (
        "ops",
        "list every operation of the catalogue: definition, input and output kinds and sizes "
        "in a convention, the convention fields that apply",
    ),
    "conformance": (
        "conformance",
        "check that a target computes in the convention it declares: per op, the fields that "
        "apply and, where the outputs disagree, which declared field is wrong",
    ),
    "targets": (
        "targets",
        "list the built-in targets: specimens, exemplary, libraries (with the installed "
        "version, or how to install) and drivers",
    ),
    "new-target": (
        "new_target",
        "write a commented target file to start from: the conventions, SO3 exp wired, every "
        "other operation of the catalogue a stub with its layout",
    ),
}


def _load(name: str):
    return importlib.import_module(f"verify.commands.{COMMANDS[name][0]}")


def _command_in(argv: list[str]) -> str | None:
    """The command ``argv`` names (its first word that is not an option), if it is one."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in COMMANDS else None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser: every command listed with its help; ``command``'s module imported and its
    arguments added (None: every command's, as documentation tools want)."""
    parser = argparse.ArgumentParser(
        prog="lieverify",
        description="Numerical verification and benchmarks for Lie-group code.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, (module_name, text) in COMMANDS.items():
        if command is not None and name != command:
            sub.add_parser(name, help=text, description=text)
            continue
        try:
            module = _load(name)
        except ModuleNotFoundError as exc:
            if exc.name != f"verify.commands.{module_name}":
                raise
            continue
        extra = ({"epilog": module.epilog,
                  "formatter_class": argparse.RawDescriptionHelpFormatter}
                 if getattr(module, "epilog", None) else {})
        p = sub.add_parser(name, help=text, description=text, **extra)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command_in(argv) or "")
    args = parser.parse_args(argv)  # argparse exits 2 on bad usage
    try:
        return int(args._run(args) or 0)
    except UserError as exc:
        print(f"lieverify {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `lieverify derive SO3 | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
