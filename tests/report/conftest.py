import pytest
from report_targets import TARGETS

from verify.report import build


@pytest.fixture(scope="session")
def small_report(tmp_path_factory):
    """A small report (SO(3) exp and log, S³ log, 40 points per case, quick budget) of the
    floor, two known-bad specimens, a target with defects at known inputs and a target file that
    does not exist; written into a temporary folder."""
    out = tmp_path_factory.mktemp("report")
    written = build.make_report(
        TARGETS, out=out, budget="quick", seed=0, groups=["SO3", "S3"],
        ops=["exp", "log"], n=40, speed=False, draw=True, with_claims=False,
        timeout=30.0, progress=False, command="lieverify report (test)", log=lambda s: None)
    return out, written
