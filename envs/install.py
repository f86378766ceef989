"""Install the libraries under test: ``python envs/install.py [main|own|torch ...]``.

Each file ``envs/<kind>/<name>.txt`` is a pip requirements file for one library:

``main/``   installed together into the running interpreter's environment (the project's
            ``.venv``), under ``envs/constraints.txt`` so nothing there moves the reference's
            own pins (numpy above all);
``own/``    one virtual environment per file, ``.venvs/<name>``, for a library that needs another
            numpy or otherwise cannot share ``.venv``; its target runs there through the worker
            protocol (``verify.targets.libs.envs.python_for``);
``torch/``  the heavy opt-in PyTorch libraries, all in one ``.venvs/torch`` (``make torch``).

Idempotent: an environment whose requirement files are unchanged since it was last installed
(a stamp holds their sha256) is left alone. Runs on the standard library only.

A ``main`` file with a line ``# warm-up: TARGET`` has that target's every operation run once,
in one process, right after its environment is installed (``conformance.check_conventions``):
quaternionic's numba code is compiled then and written to numba's on-disk cache, which later
runs only read. Compiled by several processes at once (two test workers, say), that cache was
written concurrently, came out corrupt, and every later load of it segfaulted.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ENVS = ROOT / "envs"
VENVS = ROOT / ".venvs"


def _digest(files: list[Path]) -> str:
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _pip(python: Path | str, args: list[str]) -> None:
    cmd = [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *args]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def _install(python: Path | str, files: list[Path], stamp: Path, extra: list[str]) -> None:
    digest = _digest(files)
    if stamp.exists() and stamp.read_text().strip() == digest:
        return
    args = [*extra]
    for f in files:
        args += ["-r", str(f)]
    _pip(python, args)
    for name in _warm_ups(files):
        _warm_up(python, name)
    stamp.write_text(digest + "\n")


def _warm_ups(files: list[Path]) -> list[str]:
    """The targets named on "# warm-up: NAME" lines."""
    tag = "# warm-up:"
    return [line[len(tag):].strip() for f in files for line in f.read_text().splitlines()
            if line.startswith(tag)]


_WARM = ("import sys\n"
         "from verify.targets.libs.conformance import check_conventions\n"
         "check_conventions(sys.argv[1])\n")


def _warm_up(python: Path | str, name: str) -> None:
    print(f"+ warm-up: every operation of {name} once", flush=True)
    subprocess.run([str(python), "-c", _WARM, name], check=True)


def _pip_options(f: Path) -> list[str]:
    """Options from a first line "# pip-options: ...", else none."""
    first = f.read_text().splitlines()[:1]
    tag = "# pip-options:"
    return first[0][len(tag):].split() if first and first[0].startswith(tag) else []


def _venv(name: str) -> Path:
    path = VENVS / name
    python = path / "bin" / "python"
    if not python.exists():
        venv.EnvBuilder(with_pip=True, clear=True).create(path)
        _pip(python, ["--upgrade", "pip"])
    return python


def install(kind: str) -> None:
    files = sorted((ENVS / kind).glob("*.txt"))
    if not files:
        return
    if kind == "main":
        stamp = Path(sys.prefix) / ".lieverify-libs"
        _install(sys.executable, files, stamp, ["-c", str(ENVS / "constraints.txt")])
    elif kind == "own":
        for f in files:
            python = _venv(f.stem)
            _install(python, [f], python.parent.parent / ".installed", [])
    elif kind == "torch":
        # One venv; files headed "# pip-options: ..." go after the others, with those options
        # (theseus-ai: --no-deps --no-build-isolation, its setup.py imports torch).
        python = _venv("torch")
        stamp = python.parent.parent / ".installed"
        digest = _digest(files)
        if not (stamp.exists() and stamp.read_text().strip() == digest):
            plain = [a for f in files if not _pip_options(f) for a in ("-r", str(f))]
            if plain:
                _pip(python, plain)
            for f in files:
                if _pip_options(f):
                    _pip(python, [*_pip_options(f), "-r", str(f)])
            stamp.write_text(digest + "\n")
    else:
        raise SystemExit(f"envs/install.py: unknown kind {kind!r}; expected main, own or torch")


if __name__ == "__main__":
    for k in sys.argv[1:] or ["main", "own"]:
        install(k)
