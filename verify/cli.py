"""The ``lieverify`` command line: a thin layer over library functions.

Exit codes: 0 success (every claim holds, the gate passes), 1 a failing verdict, 2 bad usage or
bad input (with a message naming the problem).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from verify.errors import UserError

# command name -> module under verify.commands
COMMANDS = {
    "derive": "derive",
    "bch": "bch",
    "claims": "claims",
    "vectors": "vectors",
    "advise": "advise",
    "check": "check",
    "gate": "gate",
    "autodiff": "autodiff",
    "report": "report",
    "ops": "ops",
    "conformance": "conformance",
    "targets": "targets",
    "new-target": "new_target",
}


def _load(name: str):
    return importlib.import_module(f"verify.commands.{COMMANDS[name]}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lieverify",
        description="Numerical verification and benchmarks for Lie-group code.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        try:
            module = _load(name)
        except ModuleNotFoundError as exc:
            if exc.name != f"verify.commands.{COMMANDS[name]}":
                raise
            continue
        extra = ({"epilog": module.epilog,
                  "formatter_class": argparse.RawDescriptionHelpFormatter}
                 if getattr(module, "epilog", None) else {})
        p = sub.add_parser(name, help=module.help, description=module.help, **extra)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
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
