"""Drivers: programs in other languages that serve a target over the worker protocol.

A driver is an executable speaking ``verify/worker/PROTOCOL.md`` on stdin/stdout (a handshake
declaring its target, then binary float batches both ways). Built by ``make drivers`` into
``verify/drivers/build/``. Each ``verify/drivers/*_targets.py`` module declares ``DRIVERS``, a list
of ``Driver`` records; ``drivers()`` discovers them, and a driver's name is a target name like any
other (``lieverify gate eigen``), run through ``WorkerClient`` with the driver's argv.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path

from verify.errors import UserError
from verify.hints import driver_hint

HERE = Path(__file__).resolve().parent
BUILD = HERE / "build"


class DriverNotBuilt(UserError):
    """The driver's executable is missing: ``make drivers`` builds it (in a checkout)."""


@dataclass(frozen=True)
class Driver:
    """One driver target. ``binary`` is relative to ``verify/drivers/build``."""

    name: str
    language: str  # "C++", "Rust", ...
    binary: str
    args: tuple[str, ...] = ()
    description: str = ""
    build: dict = field(default_factory=dict)  # compiler, flags, crate versions: for the report

    @property
    def path(self) -> Path:
        return BUILD / self.binary

    def built(self) -> bool:
        return self.path.is_file()

    def argv(self) -> list[str]:
        if not self.built():
            why = skip_reason(self.name)
            if why:  # the Makefile said why it could not build it (a library not found)
                raise DriverNotBuilt(f"driver target {self.name!r}: not built: {why}")
            raise DriverNotBuilt(f"driver target {self.name!r}: {self.path} is not built; "
                                 f"{driver_hint()}")
        return [str(self.path), *self.args]


def skip_reason(name: str) -> str | None:
    """Why a driver's Makefile did not build ``name`` (``build/<name>.skip``: its library was
    not found), or None."""
    try:
        return (BUILD / f"{name}.skip").read_text(encoding="utf-8").strip() or None
    except OSError:
        return None


def build_record(name: str, declared: dict, tool: str = "compiler") -> dict:
    """What the report prints of driver ``name``'s build: ``declared`` (language, flags,
    sources) with what the built binary wrote to ``build/<name>.json`` over it; while it is
    not built or its record is unreadable, ``tool`` (the compiler's key: "compiler", "rustc",
    "go", "node", "java") says so, with the Makefile's reason where it left one."""
    import json

    path = BUILD / f"{name}.json"
    try:
        built = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {**declared, tool: f"not built ({skip_reason(name) or driver_hint()})"}
    except (OSError, ValueError) as exc:
        return {**declared, tool: f"unreadable build record {path}: {exc}"}
    if not isinstance(built, dict):
        return {**declared, tool: f"unreadable build record {path}: not a JSON object"}
    return {**declared, **{k: str(v) for k, v in built.items()}}


def drivers() -> dict[str, Driver]:
    """Every driver declared by a ``*_targets`` module of this package, by target name."""
    found: dict[str, Driver] = {}
    for info in pkgutil.iter_modules(__path__):
        if not info.name.endswith("_targets"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        for d in getattr(module, "DRIVERS", ()):
            if d.name in found:
                raise RuntimeError(f"driver name {d.name!r} declared twice")
            found[d.name] = d
    return found
