"""Dispatch levels and signatures (verify.dispatch), and a gate baseline across runners."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from verify import dispatch
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
SIMD = f"{Path(__file__).with_name('simd_target.py')}:target"
LOWER = dispatch.lower_levels()
needs_lower = pytest.mark.skipif(not LOWER, reason=f"host {dispatch.host_level()} has no "
                                                   f"lower x86-64 dispatch level")


def test_levels_and_their_environment():
    here = dispatch.levels_here()
    assert dispatch.host_level() in (*dispatch.LEVELS, "x86-64") or not here
    assert here == sorted(here, key=dispatch.LEVELS.index)
    env = dispatch.level_env("x86-64-v2", {"NPY_DISABLE_CPU_FEATURES": "X", "PATH": "/bin"})
    assert env["PATH"] == "/bin"
    off = set(env["NPY_DISABLE_CPU_FEATURES"].split())
    assert {"X86_V3", "AVX2", "X86_V4", "AVX512_SKX"} <= off
    assert env["GLIBC_TUNABLES"] == "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"
    assert "NPY_DISABLE_CPU_FEATURES" not in dispatch.level_env("x86-64-v4", {})
    with pytest.raises(ValueError, match="unknown dispatch level 'v9'"):
        dispatch.level_env("v9")
    assert "FMA" not in dispatch.libm({"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}).split()


def test_signature_names_what_moves_last_bits():
    a = dispatch.signature({"numpy": "2.4.6", "numpy_dispatch": ["X86_V3"]}, {})
    b = dispatch.signature({"numpy": "2.4.6", "numpy_dispatch": []}, {})
    assert dispatch.same(a, dict(a)) and not dispatch.same(a, b)
    assert not dispatch.same(None, None)  # unknown is never the same
    assert "numpy 2.4.6 [X86_V3]" in dispatch.describe(a)
    c = dispatch.signature({"language": "c++"}, {})  # a driver: no numpy
    assert "numpy" not in c and c["libm"]


@needs_lower
def test_a_worker_under_a_lower_level_runs_other_simd_loops():
    """The level's environment reaches the worker: numpy there enables fewer SIMD targets,
    and numpy's float32 sin gives other last bits on some of 10⁵ points."""
    phi = np.random.default_rng(0).uniform(-3, 3, (100_000, 3)).astype(np.float32)
    outputs, sigs = [], []
    for env in (None, dispatch.level_env(LOWER[-1])):
        with WorkerClient.for_target(SIMD, env=env) as client:
            sigs.append(client.worker["dispatch"])
            res = client.call("SO3", "exp", [phi], "float32")
            assert res.ok, res.failure
            outputs.append(np.asarray(res.output))
    assert sigs[1]["level"] == LOWER[-1] and sigs[0]["level"] == dispatch.host_level()
    assert set(sigs[1]["numpy_dispatch"]) < set(sigs[0]["numpy_dispatch"])
    assert not dispatch.same(*sigs)
    differ = np.any(outputs[0] != outputs[1], axis=1)
    assert differ.any(), "the lower level gave the same bits everywhere"
    # the same rotations, to float32 accuracy
    assert np.max(np.abs(outputs[0] - outputs[1])) < 1e-5


def _gate(tmp, level, *extra, regressed=False):
    env = dispatch.level_env(level)
    env["PYTHONPATH"] = str(ROOT)
    if regressed:
        env["LIEVERIFY_TEST_REGRESSION"] = "1"
    return subprocess.run([sys.executable, "-m", "verify.cli", "gate", SIMD, "--budget", "quick",
                           "--baseline", str(tmp / "baseline.json"), *extra],
                          cwd=tmp, env=env, capture_output=True, text=True, timeout=300)


@needs_lower
def test_a_baseline_from_another_runner_passes_and_a_regression_still_fails(tmp_path):
    made = _gate(tmp_path, LOWER[-1], "--update-baseline")
    assert made.returncode == 0, made.stdout[-2000:] + made.stderr[-2000:]
    base = json.loads((tmp_path / "baseline.json").read_text())
    assert base["dispatch"]["level"] == LOWER[-1] and base["version"] == "1.0"
    here = _gate(tmp_path, dispatch.host_level())
    assert here.returncode == 0, here.stdout[-3000:]
    worse = _gate(tmp_path, dispatch.host_level(), regressed=True)
    assert worse.returncode == 1, worse.stdout[-3000:]
    assert "vs baseline" in worse.stdout and f"baseline made under {LOWER[-1]}" in worse.stdout
