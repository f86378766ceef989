"""lieverify as a user gets it: the wheel, installed in a fresh venv, run from an empty folder.

One venv per test run (shared by the xdist workers through a lock): the wheel is built from a
copy of the package sources (so the checkout gets no build/ or egg-info), installed with its
dependencies from the package registry under envs/constraints.txt (pip's cache makes this fast
after the first time). Every command runs from an empty temporary directory with no PYTHONPATH,
so nothing of the checkout is importable. The reference cache is the user's default
(``$LIEVERIFY_CACHE_DIR`` or ``~/.cache/lieverify``), shared with the rest of the suite so that the
claims' verdicts and the truth come from it warm.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

ROOT = Path(__file__).resolve().parents[2]
OLD_NUMPY = "1.26.4"  # tests/conftest.py's old_numpy_python

AD_TARGET = '''
import numpy as np

from verify.exemplary import so3 as ex
from verify.targets import Target


def _hat(v):
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(-1, 3, 3)


def d_exp(phi):  # dR/dphi_i = R (J_r(phi) e_i)^
    r = ex.exp(phi).reshape(-1, 3, 3)
    j = ex.jr(phi).reshape(-1, 3, 3)
    return np.stack([(r @ _hat(j[:, :, i])).reshape(-1, 9) for i in range(3)], axis=2)


target = Target("ad-numpy", "1")
target.add("SO3", "exp", ex.exp)
target.add_derivative("SO3", "exp", d_exp)
'''

PLUGIN_TESTS = '''
import numpy as np
from hypothesis import given, settings

from verify.strategies import rotation_vectors


def test_lie_accuracy(lieverify_gate):
    verdict = lieverify_gate("careful", group=["SO3"], op=["exp"], n=20)
    assert verdict.passed


@settings(max_examples=25, deadline=None)
@given(rotation_vectors(regime="near_pi"))
def test_rotation_vectors_near_pi(phi):
    assert phi.shape == (3,) and abs(np.linalg.norm(phi) - np.pi) < 0.1
'''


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
def venv(tmp_path_factory) -> Path:
    shared = tmp_path_factory.getbasetemp().parent / "lieverify-wheel"  # one for all workers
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
def run(venv, tmp_path):
    """Run a command of the venv (``lieverify``, ``python``) in an empty folder; the result."""
    cwd = tmp_path / "work"
    cwd.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "LIEVERIFY_VENVS", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"

    def run_(*argv, timeout=300, expect=(0,)):
        done = subprocess.run([str(venv / "bin" / argv[0]), *argv[1:]], cwd=cwd, env=env,
                              capture_output=True, text=True, timeout=timeout)
        assert "Traceback" not in done.stderr, done.stderr[-3000:]
        assert done.returncode in expect, (f"{' '.join(argv)} exited {done.returncode}:\n"
                                           f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
        return done

    run_.cwd = cwd
    return run_


def test_it_imports_the_installed_package_not_the_checkout(run, venv):
    out = run("python", "-c", "import verify, reference; print(verify.__file__); "
                              "print(reference.__file__)").stdout.split()
    for path in out:
        assert Path(path).resolve().is_relative_to(venv.resolve()), out
        assert not Path(path).resolve().is_relative_to(ROOT), out


def test_help_of_every_command(run):
    text = run("lieverify", "--help").stdout
    commands = re.findall(r"^    ([\w-]+)(?: |$)", text, re.M)
    assert {"check", "gate", "report", "vectors", "claims", "derive", "bch", "advise",
            "autodiff", "ops", "targets", "new-target"} <= set(commands), text
    # every command's --help, in one process (each a separate one would take ~2 s)
    code = ("import contextlib, io, sys\nfrom verify.cli import main\n"
            "for c in sys.argv[1:]:\n    out = io.StringIO()\n"
            "    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):\n"
            "        main([c, '--help'])\n"
            "    assert out.getvalue().startswith('usage: lieverify ' + c), c\n"
            "    print(c, 'ok')\n")
    done = run("python", "-c", code, *commands)
    assert done.stdout.split() == [w for c in commands for w in (c, "ok")], done.stdout


def test_check_and_gate(run):
    check = run("lieverify", "check", "careful", "--budget", "quick", "--group", "SO3",
                "--op", "exp")
    assert "SO3.exp.float64" in check.stdout
    gate = run("lieverify", "gate", "careful", "--budget", "quick", "--group", "SO3",
               "--op", "exp", expect=(0, 1))
    assert "gate:" in gate.stdout + gate.stderr


def test_new_target_writes_a_file_that_passes_check_and_gate(run):
    run("lieverify", "new-target", "mylib")
    assert "SO3.exp.float64" in run("lieverify", "check", "mylib_target.py:target").stdout
    gate = run("lieverify", "gate", "mylib_target.py:target", "--budget", "quick")
    assert "gate: PASS" in gate.stdout


def test_vectors(run):
    run("lieverify", "vectors", "SO3", "exp", "--n", "5", "--out", "x.jsonl")
    header, *lines = (run.cwd / "x.jsonl").read_text().splitlines()
    assert json.loads(header)["format"] == "lieverify-vectors"
    assert len(lines) == 5 and all("input" in json.loads(line) for line in lines)


def test_claims_derive_bch_advise(run):
    claims = run("lieverify", "claims", "--only", "s7-inverse", "s6-taylor-C", expect=(1,))
    assert "s7-inverse" in claims.stdout and "fails" in claims.stdout  # s6-taylor-C is wrong
    assert "theta^4: 1/120" in run("lieverify", "derive", "taylor", "A", "--order", "6").stdout
    run("lieverify", "derive", "SO3")
    assert "[X,[X,Y]]" in run("lieverify", "bch", "--degree", "3").stdout
    advice = json.loads(run("lieverify", "advise", "--json").stdout)
    assert advice


def test_ops_and_its_shipped_schema(run):
    data = json.loads(run("lieverify", "ops", "--json").stdout)
    assert data["format"] == "lieverify-ops" and len(data["ops"]) > 60
    schema = run("python", "-c", "from verify import catalogue; print(catalogue.SCHEMA)")
    path = Path(schema.stdout.strip())
    assert path.is_file() and json.loads(path.read_text())["title"] == "lieverify ops --json"


def test_autodiff(run):
    (run.cwd / "ad.py").write_text(AD_TARGET)
    done = run("lieverify", "autodiff", "ad.py:target", "--op", "exp")
    assert "no failures" in done.stdout


def test_report_links_resolve_in_the_folder_it_was_written_to(run):
    run("lieverify", "report", "--targets", "careful", "--budget", "quick", "--group", "SO3",
        "--op", "exp", "--n", "10", "--out", "rep", "--no-speed", "--no-plots", timeout=600)
    out = run.cwd / "rep"
    record = json.loads((out / "report.json").read_text())
    assert record["provenance"]["commit"] == "unknown"  # not the commit of a repo around it
    assert "speed was not measured" in (out / "report.md").read_text()  # --no-speed
    assert (out / "seed-claims.md").is_file()
    assert "# Claims" in (out / "seed-claims.md").read_text()
    links = []
    for name in ("report.md", "report.html"):
        text = (out / name).read_text()
        links += re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'href="([^"]+)"', text)
    local = [unquote(urlparse(x).path) for x in links
             if not urlparse(x).scheme and not x.startswith("#") and urlparse(x).path]
    assert "seed-claims.md" in local
    for link in local:
        assert (out / link).exists(), f"{link} does not resolve in {out}"


def test_missing_library_hints_say_pip_install_never_make(run):
    done = run("lieverify", "check", "scipy", "--group", "SO3", "--op", "exp", expect=(2,))
    assert "pip install 'scipy==1.17.1'" in done.stderr, done.stderr
    done = run("lieverify", "check", "sophuspy", "--group", "SO3", "--op", "exp", expect=(2,))
    assert "-m pip install 'sophuspy==1.2.0' 'numpy==1.26.4'" in done.stderr, done.stderr
    done = run("lieverify", "check", "eigen-O2", expect=(2,))
    assert not re.search(r"\bmake\b", done.stderr), done.stderr
    listed = json.loads(run("lieverify", "targets", "--json").stdout)["targets"]
    hints = {e["name"]: e.get("hint", "") for e in listed}
    assert "pip install 'scipy==1.17.1'" in hints["scipy"]
    for name, hint in hints.items():
        assert not re.search(r"\bmake\b", hint), (name, hint)


def test_python_other_imports_its_own_numpy_from_a_wheel(run, old_numpy_python):
    run("lieverify", "check", "careful", "--budget", "quick", "--group", "SO3", "--op", "exp",
        "--n", "20", "--python", old_numpy_python, "--json", "out.json")
    written = json.loads((run.cwd / "out.json").read_text())
    assert written["worker"]["numpy"] == OLD_NUMPY


def test_the_pytest_plugin_and_strategies_in_a_librarys_own_tests(run):
    (run.cwd / "test_mylib.py").write_text(textwrap.dedent(PLUGIN_TESTS))
    done = run("python", "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_mylib.py")
    assert "2 passed" in done.stdout, done.stdout
    done = run("python", "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_mylib.py",
               "--lieverify", "careful", "--lieverify-group", "SO3", "--lieverify-op", "exp",
               "--lieverify-n", "20")
    assert re.search(r"\b([3-9]|\d\d+) passed", done.stdout), done.stdout
