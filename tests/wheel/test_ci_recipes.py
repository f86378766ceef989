"""The README's "In your CI" recipes, run as written from the installed wheel.

Every command comes from the README's blocks (``<!-- ci: NAME -->`` before a fenced block), so
the README and this test cannot drift: a recipe whose commands stop working fails here. They run
in a library's repository made the way the README lays it out (a small numpy library whose SO(3)
Log has known defects near 0 and π, its target file, ``pyproject.toml`` with the README's
``[tool.lieverify]`` table, the README's test file) with the baseline made and committed by the
README's baseline block. Where a runner cannot be reproduced here, the test says what it does
instead:

* ``pip install lieverify …``: lieverify is the wheel's venv (``conftest.py``), so the
  ``lieverify`` requirement is dropped from the install line and the rest of it (the library)
  runs as written with the venv's pip;
* ``uses:`` steps are not run: ``actions/checkout`` is a ``git clone`` of the repository,
  ``actions/setup-python`` the venv's Python; the cached path is checked against where lieverify
  looks (``verify.truth.default_cache_dir``) and the cache "restored" from the suite's warm one
  (``$LIEVERIFY_CACHE_DIR`` or ``~/.cache/lieverify``, as in ``test_wheel.py``); the artifacts
  are read where the upload step names them.

The library is installed into the shared venv, so every test here holds one lock while it runs
commands (a reinstall must not race a gate importing the library).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import shlex
import shutil
import string
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import pytest
import yaml

from verify.truth import default_cache_dir

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
ACTIONS = {"actions/checkout@v4", "actions/setup-python@v5", "actions/cache@v4",
           "actions/upload-artifact@v4"}
GITLAB_KEYWORDS = {"default", "include", "stages", "variables", "workflow", "image", "services",
                   "cache", "before_script", "after_script"}

LIBRARY = '''\
"""mylib: SO(3) Exp and Log in numpy."""

import numpy as np

__version__ = "0.1.0"


def hat(phi):
    x, y, z = phi[:, 0], phi[:, 1], phi[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(-1, 3, 3)


def so3_exp(phi):
    """(n, 3) rotation vectors -> (n, 3, 3) rotation matrices."""
    theta = np.sqrt(np.sum(phi * phi, axis=1))[:, None, None]
    a = np.sinc(theta / np.pi)  # sin θ / θ
    b = 0.5 * np.sinc(theta / (2 * np.pi)) ** 2  # (1 − cos θ) / θ²
    k = hat(phi)
    return np.eye(3) + a * k + b * (k @ k)


def so3_log(r):
    """(n, 3, 3) rotation matrices -> (n, 3): θ by acos of the trace, so inaccurate near 0 and
    wrong near π (the known defects the baseline carries)."""
    theta = np.arccos(np.clip((np.trace(r, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))
    s = np.sin(theta)
    k = np.where(s > 0, theta / (2.0 * np.where(s > 0, s, 1.0)), 0.5)
    v = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]],
                 axis=1)
    return k[:, None] * v
'''

TARGET = '''\
import mylib
from verify.targets import Target

target = Target("mylib", mylib.__version__)


@target.op("SO3", "exp")
def so3_exp(phi):
    return mylib.so3_exp(phi).reshape(-1, 9)


@target.op("SO3", "log")
def so3_log(r):
    return mylib.so3_log(r.reshape(-1, 3, 3))
'''

PROJECT = '''\
[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[project]
name = "mylib"
version = "0.1.0"
dependencies = ["numpy"]

[tool.setuptools]
packages = ["mylib"]
'''

GIT_IDENTITY = {"GIT_AUTHOR_NAME": "Maintainer", "GIT_AUTHOR_EMAIL": "maintainer@example.org",
                "GIT_COMMITTER_NAME": "Maintainer",
                "GIT_COMMITTER_EMAIL": "maintainer@example.org",
                "GIT_CONFIG_GLOBAL": os.devnull, "GIT_CONFIG_NOSYSTEM": "1"}


# --- reading the README ---------------------------------------------------------------------

def readme_block(name: str) -> str:
    """The fenced block after ``<!-- ci: NAME -->`` in the README."""
    text = README.read_text(encoding="utf-8")
    found = re.search(rf"<!-- ci: {re.escape(name)} -->\n```\w*\n(.*?)```", text, re.S)
    assert found, f"README has no block marked <!-- ci: {name} -->"
    return found.group(1)


def shell_lines(block: str) -> list[str]:
    """The commands of a shell block: its lines less blanks and comments."""
    return [line for line in block.splitlines() if line.strip() and not line.startswith("#")]


def is_lieverify_install(command: str) -> bool:
    argv = shlex.split(command)
    return argv[:2] == ["pip", "install"] and any(_is_lieverify(a) for a in argv[2:])


def _is_lieverify(argument: str) -> bool:
    return re.fullmatch(r"lieverify(\[[\w,]+\])?([=<>!~].*)?", argument) is not None


def without_lieverify(command: str) -> str | None:
    """An install line with the ``lieverify`` requirement dropped (the wheel's venv has it):
    what remains, or None when nothing does."""
    argv = shlex.split(command)
    rest = [a for a in argv[2:] if not _is_lieverify(a)]
    return shlex.join(argv[:2] + rest) if rest else None


def gate_outputs(commands: list[str]) -> tuple[str, str]:
    """The ``--junit`` and ``--verdict-json`` paths of the one ``lieverify gate`` command."""
    (gate,) = [c for c in commands if shlex.split(c)[:2] == ["lieverify", "gate"]]
    argv = shlex.split(gate)
    return argv[argv.index("--junit") + 1], argv[argv.index("--verdict-json") + 1]


# --- running like a runner -------------------------------------------------------------------

@contextlib.contextmanager
def exclusive(venv: Path):
    """The lock every test here holds while it runs commands (they share the venv)."""
    with open(venv.parent / "ci-recipes.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def sh(command: str, cwd: Path, env: dict[str, str], timeout: float = 600) -> str:
    """Run one line as a runner's shell does (bash, stop on error); its output."""
    done = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", command], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)
    output = done.stdout + done.stderr
    assert "Traceback" not in output, f"{command}:\n{output[-3000:]}"
    assert done.returncode == 0, f"{command} exited {done.returncode}:\n{output[-3000:]}"
    return output


def step(command: str, cwd: Path, env: dict[str, str]) -> str:
    """A job's command; ``pip install lieverify …`` without lieverify (see the docstring)."""
    if is_lieverify_install(command):
        rest = without_lieverify(command)
        return sh(rest, cwd, env) if rest else ""
    return sh(command, cwd, env)


def _write_library(repo: Path) -> None:
    (repo / "mylib").mkdir(parents=True)
    (repo / "mylib" / "__init__.py").write_text(LIBRARY)
    (repo / "mylib_target.py").write_text(TARGET)
    (repo / "pyproject.toml").write_text(PROJECT + "\n" + readme_block("pyproject.toml"))
    (repo / "tests").mkdir()
    (repo / "tests" / "test_lie.py").write_text(readme_block("tests/test_lie.py"))
    (repo / ".gitignore").write_text("*.egg-info/\nbuild/\n__pycache__/\n")


def _make_repository(repo: Path, env: dict[str, str]) -> None:
    """The library's repository, its baseline made and committed by the README's block."""
    _write_library(repo)
    sh("git init -q -b main && git add -A && git commit -q -m mylib", repo, env)
    (install,) = [c for c in github_commands() if is_lieverify_install(c)]
    step(install, repo, env)  # the maintainer's own environment: lieverify and the library
    for command in shell_lines(readme_block("baseline")):
        sh(command, repo, env)
    assert sh("git status --porcelain", repo, env).strip() == ""  # the baseline is committed
    assert sh("git ls-files lieverify-baseline.json", repo, env).strip()


@pytest.fixture
def ci_env(wheel_env) -> dict[str, str]:
    return {**wheel_env, **GIT_IDENTITY}


@pytest.fixture
def repository(venv, ci_env, run_folder) -> Path:
    """The library's repository (made once per test run, shared by the xdist workers)."""
    shared = run_folder / "lieverify-ci-repository"
    with exclusive(venv):
        if not (shared / "ready").exists():
            shutil.rmtree(shared, ignore_errors=True)
            _make_repository(shared / "mylib", ci_env)
            (shared / "ready").write_text("")
    return shared / "mylib"


@pytest.fixture
def checkout(repository, ci_env, tmp_path) -> Path:
    """A fresh clone of the repository: what a runner's checkout step gives the job."""
    sh(f"git clone -q {shlex.quote(str(repository))} checkout", tmp_path, ci_env)
    return tmp_path / "checkout"


# --- what the jobs leave ---------------------------------------------------------------------

def verdict_schema(venv: Path) -> dict:
    """The verdict schema shipped in the installed package."""
    (path,) = venv.glob("lib/python*/site-packages/verify/schemas/verdict.schema.json")
    return json.loads(path.read_text())


def check_reports(junit: Path, verdict: Path, venv: Path) -> None:
    """The JUnit report parses and has no failure; the verdict validates, passes, and passes
    on the baseline's known failures (so the committed baseline was read)."""
    suite = ET.parse(junit).getroot().find("testsuite")
    assert suite is not None and int(suite.get("tests")) > 0
    assert int(suite.get("failures")) == 0
    data = json.loads(verdict.read_text())
    jsonschema.validate(data, verdict_schema(venv))
    assert data["passed"] and data["n_failed"] == 0 and data["n_known"] > 0, data["n_known"]
    assert {c["case"] for c in data["checks"]} >= {"SO3.exp.float64", "SO3.log.float64"}


def github_job() -> dict:
    workflow = yaml.safe_load(readme_block("github"))
    assert workflow.get("on", workflow.get(True)), "the workflow has no 'on' trigger"
    (job,) = workflow["jobs"].values()
    return job


def github_commands() -> list[str]:
    return [s["run"] for s in github_job()["steps"] if "run" in s]


def gitlab_job() -> dict:
    pipeline = yaml.safe_load(readme_block("gitlab"))
    (job,) = [v for k, v in pipeline.items()
              if k not in GITLAB_KEYWORDS and not k.startswith(".")]
    return job


# --- the recipes -----------------------------------------------------------------------------

def test_the_github_actions_job_runs_as_written(venv, ci_env, checkout):
    job = github_job()
    steps = job["steps"]
    assert {s["uses"] for s in steps if "uses" in s} == ACTIONS
    env = {**ci_env, **{k: str(v) for k, v in job.get("env", {}).items()}}
    (cache,) = [s["with"] for s in steps if s.get("uses", "").startswith("actions/cache@")]
    looks = job.get("env", {}).get("LIEVERIFY_CACHE_DIR", "~/.cache/lieverify")
    assert Path(cache["path"]).expanduser() == Path(looks).expanduser(), \
        "the job caches another directory than the one lieverify reads"
    assert cache.get("key") and cache.get("restore-keys")
    commands = [s["run"] for s in steps if "run" in s]
    assert not any("${{" in c for c in commands), "a run step needs an expression evaluated"
    with exclusive(venv):
        for command in commands:
            step(command, checkout, env)
    (upload,) = [s for s in steps if s.get("uses", "").startswith("actions/upload-artifact@")]
    assert upload.get("if") == "always()", "the reports must be kept when the gate fails"
    junit, verdict = gate_outputs(commands)
    assert set(upload["with"]["path"].split()) == {junit, verdict}
    check_reports(checkout / junit, checkout / verdict, venv)


def test_the_gitlab_ci_job_runs_as_written(venv, ci_env, checkout):
    job = gitlab_job()
    env = {**ci_env, "CI_PROJECT_DIR": str(checkout)}
    for name, value in job.get("variables", {}).items():
        env[name] = string.Template(str(value)).substitute(env)  # GitLab expands $VAR there
    (cached,) = job["cache"]["paths"]
    assert Path(env.get("LIEVERIFY_CACHE_DIR", "~/.cache/lieverify")).expanduser() == \
        checkout / cached, "the job caches another directory than the one lieverify reads"
    warm = default_cache_dir()  # the cache, as GitLab restores it before the script
    warm.mkdir(parents=True, exist_ok=True)
    (checkout / cached).parent.mkdir(parents=True, exist_ok=True)
    (checkout / cached).symlink_to(warm, target_is_directory=True)
    commands = list(job["script"])
    with exclusive(venv):
        for command in commands:
            step(command, checkout, env)
    junit, verdict = gate_outputs(commands)
    artifacts = job["artifacts"]
    assert artifacts.get("when") == "always", "the reports must be kept when the gate fails"
    assert set(artifacts["paths"]) == {junit, verdict}
    assert artifacts["reports"]["junit"] == junit
    check_reports(checkout / junit, checkout / verdict, venv)


def test_the_pytest_plugin_example_passes_under_the_venvs_pytest(venv, ci_env, checkout):
    tests = readme_block("tests/test_lie.py").count("\ndef test_")
    assert (checkout / "tests" / "test_lie.py").read_text() == readme_block("tests/test_lie.py")
    (command,) = shell_lines(readme_block("pytest"))
    with exclusive(venv):
        output = step(command, checkout, ci_env)
    assert re.search(rf"\b{tests} passed\b", output) and "failed" not in output, output
    reports = [a.split("=", 1)[1] for a in shlex.split(command) if a.startswith("--junitxml=")]
    for report in reports:
        suite = ET.parse(checkout / report).getroot().find("testsuite")
        assert int(suite.get("tests")) == tests and int(suite.get("failures")) == 0
