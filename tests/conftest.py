import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_report_header(config):
    """The dispatch this run's numpy and libm take (``NPY_DISABLE_CPU_FEATURES``,
    ``GLIBC_TUNABLES``): tests marked ``dispatch`` run again under each lower level."""
    from verify import dispatch

    return (f"lieverify dispatch: {dispatch.level_of()} (host {dispatch.host_level()}; "
            f"{dispatch.libm()})")


def pytest_terminal_summary(terminalreporter):
    """How the committed findings reproduced: bit for bit, within the factor, or not."""
    from verify import reproduce

    hows = []
    for key in ("passed", "failed"):
        for rep in terminalreporter.stats.get(key, []):
            if getattr(rep, "when", "call") != "call":
                continue
            for name, value in getattr(rep, "user_properties", ()):
                if name == "reproduced":
                    hows += value
    if hows:
        from verify import dispatch

        outcomes = [reproduce.Outcome(h) for h in hows]
        terminalreporter.write_line(
            f"committed findings at {dispatch.level_of()}: {reproduce.summary(outcomes)}")


OLD_NUMPY = "1.26.4"


@pytest.fixture(scope="session")
def old_numpy_python(tmp_path_factory) -> str:
    """The python of a fresh venv holding numpy 1.26.4 and nothing else (another numpy than
    this environment's: a target run under it must import this one). One per test run, shared
    by the xdist workers through a lock. Skips when pip cannot install it (no registry, no
    wheel for this Python)."""
    import fcntl

    shared = tmp_path_factory.getbasetemp().parent / "lieverify-numpy126"
    shared.mkdir(exist_ok=True)
    venv = shared / "venv"
    python = str(venv / "bin" / "python")
    with open(shared / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if (shared / "failed").exists():
            pytest.skip((shared / "failed").read_text())
        if not (shared / "ready").exists():
            subprocess.run([sys.executable, "-m", "venv", "--clear", str(venv)], check=True,
                           capture_output=True)
            done = subprocess.run([python, "-m", "pip", "install", "--quiet",
                                   "--disable-pip-version-check", f"numpy=={OLD_NUMPY}"],
                                  capture_output=True, text=True, timeout=600)
            if done.returncode != 0:
                reason = (f"pip could not install numpy=={OLD_NUMPY} into a fresh venv (no "
                          f"registry or no wheel for this Python): "
                          f"{done.stderr.strip()[-300:]}")
                (shared / "failed").write_text(reason)
                pytest.skip(reason)
            (shared / "ready").write_text("")
    return python
