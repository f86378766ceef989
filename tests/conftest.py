import os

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
