"""Hints that say how to install or build something, worded for where lieverify runs.

In a checkout of lieverify's repository (``in_checkout``) the hint names the ``envs/`` file and
the make target that sets it up (``make setup``, ``make torch``, ``make drivers``); installed
from a wheel there is no Makefile, so it gives the ``pip install`` line instead. Every
missing-library and missing-driver message goes through here. Standard library only: worker
processes import it.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

MAKE_TARGETS = {"main": "make setup", "own": "make setup", "torch": "make torch"}


def in_checkout(root: Path = ROOT) -> bool:
    """True when lieverify runs from its repository (its Makefile and ``envs/`` beside the
    packages), False when it is installed (a wheel in some site-packages)."""
    return (root / "Makefile").is_file() and (root / "envs" / "install.py").is_file()


def install_hint(pins: str | Sequence[str], env: str = "main", env_name: str = "",
                 files: str = "", checkout: bool | None = None) -> str:
    """How to install a library adapter's requirement.

    ``pins``: the pip requirements (``"scipy==1.17.1"`` or a list); ``env``/``env_name``: the
    adapter's environment (``main``, ``own``, ``torch``); ``files``: its ``envs/`` file(s).
    In a checkout: ``install scipy==1.17.1 (envs/main/scipy.txt) with `make setup```.
    Installed: ``install it with `PYTHON -m pip install 'scipy==1.17.1'``` into this
    interpreter's environment for ``main``; for ``own``/``torch`` the commands that create the
    library's own venv (under ``verify.targets.libs.VENVS``) and install into it.
    """
    pins = [pins] if isinstance(pins, str) else list(pins)
    if in_checkout() if checkout is None else checkout:
        where = ", ".join(x for x in (files, f".venvs/{env_name or env}" if env != "main" else "")
                          if x)
        return (f"install {', '.join(pins)}{f' ({where})' if where else ''} with "
                f"`{MAKE_TARGETS.get(env, 'make setup')}`")
    quoted = " ".join(f"'{p}'" for p in pins)
    if env == "main":
        return f"install it with `{sys.executable} -m pip install {quoted}`"
    from verify.targets.libs import VENVS

    venv = VENVS / (env_name or env)
    return (f"create its environment with `python3 -m venv {venv} && {venv}/bin/python -m pip "
            f"install {quoted}` (LIEVERIFY_VENVS sets where these environments live)")


def driver_hint(checkout: bool | None = None) -> str:
    """How to get the driver programs (C++, Rust) built."""
    if in_checkout() if checkout is None else checkout:
        return "run `make drivers`"
    return ("the driver targets are built from the sources in lieverify's repository "
            "(verify/drivers/), which an installed lieverify does not include: build them in a "
            "clone of the repository, or use the Python targets")


def default_venvs() -> Path:
    """Where library environments live unless ``LIEVERIFY_VENVS`` says: ``.venvs/`` of a
    checkout, else ``$XDG_DATA_HOME/lieverify/venvs`` (``~/.local/share/lieverify/venvs``)."""
    if in_checkout():
        return ROOT / ".venvs"
    data = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local",
                                                           "share")
    return Path(data) / "lieverify" / "venvs"
