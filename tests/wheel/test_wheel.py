"""lieverify as a user gets it: the wheel, installed in a fresh venv, run from an empty folder.

The venv and the ``run`` fixture are in ``conftest.py`` (one venv per test run, shared by the
xdist workers through a lock). Every command runs from an empty temporary directory with no
PYTHONPATH, so nothing of the checkout is importable. The reference cache is the user's default
(``$LIEVERIFY_CACHE_DIR`` or ``~/.cache/lieverify``), shared with the rest of the suite so that the
claims' verdicts and the truth come from it warm.
"""

from __future__ import annotations

import json
import re
import textwrap
from pathlib import Path
from urllib.parse import unquote, urlparse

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
            "autodiff", "ops", "conformance", "targets", "new-target"} <= set(commands), text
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
