"""``lieverify new-target NAME [--output PATH] [--force]``: write a target file to start from.

A thin layer over ``verify.newtarget``: the conventions declared, SO3 exp wired (it passes the
gate as written) and every other operation of the catalogue a commented-out stub with its
layout. Refuses to overwrite a file without ``--force``; writes atomically.
"""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from verify import newtarget


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("name", metavar="NAME",
                        help="the target's name: a letter or '_', then letters, digits, '_' "
                             "or '-'")
    parser.add_argument("--output", "-o", default=None, metavar="PATH",
                        help="the file to write (a .py file; default ./NAME_target.py)")
    parser.add_argument("--force", action="store_true", help="overwrite PATH if it exists")


def run(args: argparse.Namespace) -> int:
    name = newtarget.check_name(args.name)
    path = Path(args.output) if args.output else newtarget.default_output(name)
    newtarget.write(path, newtarget.render(name, str(path)), force=args.force)
    spec = shlex.quote(f"{path}:target")
    print(f"wrote {path}: target {name!r} with {'.'.join(newtarget.WIRED)} wired and every "
          f"other operation a stub to fill in")
    print(f"next: lieverify check {spec}, then lieverify gate {spec}")
    return 0
