"""Adapters for real Lie-group libraries, one module per library.

Each module declares ``ADAPTERS``, a list of ``Adapter`` records (target name, the factory that
builds the ``Target``, the pip distribution, the environment it runs in). Modules import their
library only inside the factory and the op functions, so this package can list every adapter
without any library installed. ``adapters()`` discovers them; ``resolve_target`` accepts each
adapter's name as a built-in target name.

Environments (``envs/``): ``main`` libraries are installed into the project's ``.venv``;
``own`` ones into ``.venvs/<env_name>`` because they need another numpy (their Target names that
interpreter, and the worker protocol runs them there); ``torch`` ones into the opt-in
``.venvs/torch`` (``make torch``).

Adapters permute, negate or pick entries only: they do no float arithmetic on outputs, so every
error measured is the library's own.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import pkgutil
import sys
from dataclasses import dataclass
from pathlib import Path

from verify.hints import default_venvs, in_checkout, install_hint

ROOT = Path(__file__).resolve().parents[3]

VENVS = Path(os.environ.get("LIEVERIFY_VENVS") or default_venvs())
"""Where the libraries that need their own environment (``own``, ``torch``) have their venvs:
``$LIEVERIFY_VENVS``, else ``.venvs/`` of a checkout, else ``~/.local/share/lieverify/venvs``
(``verify.hints.default_venvs``)."""

__all__ = ["VENVS", "Adapter", "LibraryNotInstalled", "adapter_version", "adapters",
           "env_version", "in_checkout", "in_env", "install_hint", "python_for", "version"]


@dataclass(frozen=True)
class Adapter:
    """One library target: ``name`` is what users type (``lieverify check scipy``)."""

    name: str
    module: str  # e.g. "verify.targets.libs.scipy_rotation"
    factory: str  # attribute of module: a Target or a no-argument function returning one
    distribution: str  # pip distribution name, for its version
    env: str = "main"  # "main", "own" or "torch"
    env_name: str = ""  # the venv under .venvs/ for env "own" or "torch"
    description: str = ""
    homepage: str = ""

    @property
    def spec(self) -> str:
        return f"{self.module}:{self.factory}"

    def python(self) -> str | None:
        """The interpreter this adapter runs in; None for this one (env ``main``)."""
        return python_for(self.env_name or self.env) if self.env != "main" else None

    def install_hint(self) -> str:
        """How to install the library: ``verify.hints.install_hint`` on the module's
        ``REQUIREMENT`` (pip pins) and ``FILES`` (its envs/ files), worded for a checkout or an
        installed lieverify; a module without ``FILES`` (pytorch3d: not on PyPI) says it in
        its own ``HINT``."""
        module = importlib.import_module(self.module)
        if not hasattr(module, "FILES") and isinstance(getattr(module, "HINT", None), str):
            return module.HINT
        pins = getattr(module, "REQUIREMENT", self.distribution)
        files = getattr(module, "FILES", "")
        return install_hint(pins, self.env, self.env_name, files)


class LibraryNotInstalled(RuntimeError):
    """The library an adapter wraps is not importable in the environment it runs in."""


def python_for(env_name: str) -> str | None:
    """``.venvs/<env_name>/bin/python`` when it exists, else None."""
    path = VENVS / env_name / "bin" / "python"
    return str(path) if path.exists() else None


def in_env(adapter: Adapter) -> bool:
    """True when this interpreter is the adapter's own environment."""
    if adapter.env == "main":
        return True
    wanted = VENVS / (adapter.env_name or adapter.env)
    return Path(sys.prefix).resolve() == wanted.resolve()


def version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def env_version(distribution: str, env_name: str) -> str | None:
    """``distribution``'s version as installed in the venv ``VENVS/env_name`` (read from its
    metadata, nothing imported), or None when it is not there."""
    paths = [str(p) for p in (VENVS / env_name).glob("lib/python*/site-packages")]
    want = distribution.lower().replace("_", "-")
    for dist in importlib.metadata.distributions(path=paths):
        if (dist.metadata["Name"] or "").lower().replace("_", "-") == want:
            return dist.version
    return None


def adapter_version(adapter: Adapter) -> str | None:
    """The installed version of ``adapter``'s library where it runs (this environment for
    ``main``, its own venv otherwise), or None when it is not installed there."""
    if adapter.env == "main":
        return version(adapter.distribution)
    return env_version(adapter.distribution, adapter.env_name or adapter.env)


def adapters() -> dict[str, Adapter]:
    """Every adapter of every module in this package, by target name."""
    found: dict[str, Adapter] = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_") or info.name == "conformance":
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        for a in getattr(module, "ADAPTERS", ()):
            if a.name in found:
                raise RuntimeError(f"adapter name {a.name!r} declared twice")
            found[a.name] = a
    return found
