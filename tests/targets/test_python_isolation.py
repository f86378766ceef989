"""``--python OTHER``: the worker imports the other interpreter's numpy, not this environment's.

A venv with numpy 1.26 (``old_numpy_python`` in tests/conftest.py: made once per session, from
the package registry or pip's cache) runs a built-in target and a probe target through the
WorkerClient and through ``lieverify check --python``; the worker must report numpy 1.26 and
find nothing of this environment on its path. From a wheel: tests/wheel/test_wheel.py.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from verify.worker import WorkerClient
from verify.worker.client import REPO_ROOT, WORKER_PACKAGES, child_env, worker_path

OLD_NUMPY = "1.26.4"  # the old_numpy_python fixture's (tests/conftest.py)
PHI = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0]])

PROBE = textwrap.dedent('''
    import importlib.util
    import json
    import sys

    import numpy

    from verify.targets import Target

    target = Target("probe", description=json.dumps({
        "numpy": numpy.__version__, "numpy_file": numpy.__file__, "sys_path": sys.path,
        "sympy": importlib.util.find_spec("sympy") is not None,
        "hypothesis": importlib.util.find_spec("hypothesis") is not None}))
    target.add("SO3", "exp", lambda phi: phi * 0.0 + 1.0)
''')


def test_the_worker_path_holds_only_lieverifys_own_packages():
    path = Path(worker_path())
    assert sorted(p.name for p in path.iterdir()) == sorted(WORKER_PACKAGES)
    for name in WORKER_PACKAGES:
        assert (path / name).resolve() == (Path(REPO_ROOT) / name).resolve()
    env = child_env({"PYTHONPATH": "/somewhere/else", "HOME": "/h"})
    assert env["PYTHONPATH"].split(os.pathsep) == [str(path), "/somewhere/else"]
    assert REPO_ROOT not in env["PYTHONPATH"].split(os.pathsep)
    assert worker_path() == str(path)  # one per process


def test_a_built_in_target_under_another_python_imports_its_numpy(old_numpy_python):
    with WorkerClient("careful", python=old_numpy_python, timeout=60) as client:
        assert client.worker["numpy"] == OLD_NUMPY
        assert client.worker["python"] and client.worker["language"] == "python"
        result = client.call("SO3", "exp", [PHI])
        assert result.ok, result.failure
    assert np.__version__ != OLD_NUMPY  # the comparison means something


def test_nothing_of_this_environment_is_on_the_workers_path(old_numpy_python, tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text(PROBE)
    # as `make test` and a user's CI may have it: this environment's site-packages on
    # PYTHONPATH is the user's choice and is kept, so leave it out here
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    with WorkerClient(f"{probe}:target", python=old_numpy_python, env=env,
                      cwd=str(tmp_path)) as client:
        seen = json.loads(client.info.description)
        assert client.worker["numpy"] == OLD_NUMPY
    assert seen["numpy"] == OLD_NUMPY
    assert Path(seen["numpy_file"]).resolve().is_relative_to(
        Path(old_numpy_python).parent.parent.resolve())
    assert not seen["sympy"] and not seen["hypothesis"], seen["sys_path"]
    here = {str(Path(p).resolve()) for p in sys.path if p and "site-packages" in p}
    assert not here & {str(Path(p).resolve()) for p in seen["sys_path"] if p}


def test_lieverify_check_python_runs_the_target_under_it(old_numpy_python, tmp_path):
    env = dict(os.environ, PYTHONPATH=REPO_ROOT, LIEVERIFY_CACHE_DIR=str(tmp_path / "cache"))
    done = subprocess.run(
        [sys.executable, "-m", "verify.cli", "check", "careful", "--budget", "quick",
         "--group", "SO3", "--op", "exp", "--n", "20", "--python", old_numpy_python,
         "--json", "out.json"],
        capture_output=True, text=True, env=env, cwd=str(tmp_path), timeout=300)
    assert done.returncode in (0, 1), done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    written = json.loads((tmp_path / "out.json").read_text())
    assert written["worker"]["numpy"] == OLD_NUMPY
    assert written["cases"]
