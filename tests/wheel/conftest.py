"""The wheel's venv and the way its commands run, shared by the tests of this folder.

One venv per test run (shared by the xdist workers through a lock): the wheel is built from a
copy of the package sources (so the checkout gets no build/ or egg-info), installed with its
dependencies from the package registry under envs/constraints.txt (pip's cache makes this fast
after the first time). Commands run with no PYTHONPATH and the venv's ``bin`` first on PATH, so
nothing of the checkout is importable.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _build(where: Path) -> Path:
    """A venv at ``where/venv`` with the wheel (built from a copy of the sources) and pytest."""
    src = where / "src"
    for name in ("pyproject.toml", "README.md"):
        src.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, src / name)
    for package in ("reference", "verify"):
        shutil.copytree(ROOT / package, src / package,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "build"))
    dist = where / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet",
                    "--disable-pip-version-check", "-w", str(dist), str(src)],
                   check=True, capture_output=True, text=True, timeout=600)
    (wheel,) = dist.glob("lieverify-*.whl")
    venv = where / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True)
    done = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet",
                           "--disable-pip-version-check", "-c", str(ROOT / "envs/constraints.txt"),
                           str(wheel), "pytest"],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, f"installing the wheel failed:\n{done.stderr[-3000:]}"
    return venv


@pytest.fixture(scope="session")
def run_folder(tmp_path_factory) -> Path:
    """A folder of this test run shared by its xdist workers: the one that holds their own
    temporary folders, or this process's own without workers (never one of another run, whose
    venv would hold another checkout's wheel)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def venv(run_folder) -> Path:
    shared = run_folder / "lieverify-wheel"  # one for all workers
    shared.mkdir(exist_ok=True)
    with open(shared / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        ready = shared / "ready"
        if not ready.exists():
            t0 = time.monotonic()
            if (shared / "venv").exists():
                shutil.rmtree(shared / "venv")
            for part in ("src", "dist"):
                shutil.rmtree(shared / part, ignore_errors=True)
            _build(shared)
            ready.write_text(f"{time.monotonic() - t0:.1f} s\n")
    return shared / "venv"


@pytest.fixture
def wheel_env(venv) -> dict[str, str]:
    """This process's environment less PYTHONPATH (and any venv or lieverify venvs setting),
    with the venv's ``bin`` first on PATH: ``lieverify``, ``python``, ``pip`` and ``pytest`` are
    the venv's."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "LIEVERIFY_VENVS", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return env


@pytest.fixture
def run(venv, wheel_env, tmp_path):
    """Run a command of the venv (``lieverify``, ``python``) in an empty folder; the result."""
    cwd = tmp_path / "work"
    cwd.mkdir()

    def run_(*argv, timeout=300, expect=(0,)):
        done = subprocess.run([str(venv / "bin" / argv[0]), *argv[1:]], cwd=cwd, env=wheel_env,
                              capture_output=True, text=True, timeout=timeout)
        assert "Traceback" not in done.stderr, done.stderr[-3000:]
        assert done.returncode in expect, (f"{' '.join(argv)} exited {done.returncode}:\n"
                                           f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
        return done

    run_.cwd = cwd
    return run_
