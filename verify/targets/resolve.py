"""Naming a target: a built-in name, ``package.module:object`` or ``path/to/file.py:object``.

``object`` may be a dotted attribute path; it must be a ``Target`` or a callable with no
arguments that returns one (a factory, so that a module can build its target lazily).
Light imports only: this runs inside worker processes.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
from typing import Any

from verify.errors import UserError
from verify.targets.base import Target

BUILTIN_ALIASES = {"exemplary": "verify.exemplary.target:target"}
"""Built-in names of targets that live elsewhere in the package, imported only when named."""


class TargetSpecError(UserError):
    """A target spec names nothing usable; the message quotes the spec."""


def resolve_target(spec: str) -> Target:
    """The ``Target`` named by ``spec`` (see the module docstring)."""
    if not isinstance(spec, str) or not spec.strip():
        raise TargetSpecError(f"target spec must be a non-empty string, got {spec!r}")
    spec = spec.strip()
    from verify.targets.specimens import BUILTIN_TARGETS

    if spec in BUILTIN_TARGETS:
        return BUILTIN_TARGETS[spec]
    if spec in BUILTIN_ALIASES:
        return resolve_target(BUILTIN_ALIASES[spec])
    if ":" not in spec:
        from verify.targets.libs import adapters

        libraries = adapters()
        if spec in libraries:
            return resolve_target(libraries[spec].spec)
        raise TargetSpecError(
            f"target {spec!r} is not a built-in target and not of the form "
            f"'package.module:object' or 'path/to/file.py:object'; built-in targets: "
            f"{', '.join(sorted({*BUILTIN_TARGETS, *BUILTIN_ALIASES}))}; library targets: "
            f"{', '.join(sorted(libraries)) or 'none'}"
        )
    where, _, attr = spec.rpartition(":")
    if not where or not attr:
        raise TargetSpecError(f"target {spec!r}: both the module/file and the object name "
                              f"are needed, as in 'package.module:object'")
    module = _load_file(spec, where) if _is_path(where) else _load_module(spec, where)
    obj: Any = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            found = sorted(k for k, v in vars(module).items() if isinstance(v, Target))
            hint = f"; targets defined there: {', '.join(found)}" if found else ""
            raise TargetSpecError(f"target {spec!r}: {where} has no attribute {attr!r}"
                                  f"{hint}") from None
    if isinstance(obj, Target):
        return obj
    if callable(obj) and not isinstance(obj, type):
        try:
            made = obj()
        except TypeError as exc:
            raise TargetSpecError(f"target {spec!r}: {attr} is callable but calling it with "
                                  f"no arguments failed: {exc}") from None
        if isinstance(made, Target):
            return made
        raise TargetSpecError(f"target {spec!r}: {attr}() returned {type(made).__name__}, "
                              f"not a Target")
    raise TargetSpecError(f"target {spec!r}: {attr} is a {type(obj).__name__}, not a Target "
                          f"(or a function returning one)")


def _is_path(where: str) -> bool:
    return where.endswith(".py") or os.sep in where or "/" in where


def _load_file(spec: str, path: str):
    full = os.path.abspath(os.path.expanduser(path))
    if not os.path.isfile(full):
        raise TargetSpecError(f"target {spec!r}: file {path!r} not found")
    # A name unique to the path, so two target files with the same base name do not collide.
    digest = hashlib.sha1(full.encode()).hexdigest()[:12]
    name = f"lieverify_target_{digest}"
    if name in sys.modules:
        return sys.modules[name]
    module_spec = importlib.util.spec_from_file_location(name, full)
    if module_spec is None or module_spec.loader is None:
        raise TargetSpecError(f"target {spec!r}: {path!r} cannot be loaded as a Python file")
    module = importlib.util.module_from_spec(module_spec)
    sys.modules[name] = module
    try:
        module_spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise TargetSpecError(f"target {spec!r}: running {path!r} raised "
                              f"{type(exc).__name__}: {exc}") from exc
    return module


def _load_module(spec: str, name: str):
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (name == exc.name or name.startswith(exc.name + ".")):
            raise TargetSpecError(f"target {spec!r}: module {name!r} not found") from None
        raise TargetSpecError(f"target {spec!r}: importing {name!r} failed: {exc}") from exc
    except Exception as exc:
        raise TargetSpecError(f"target {spec!r}: importing {name!r} raised "
                              f"{type(exc).__name__}: {exc}") from exc
