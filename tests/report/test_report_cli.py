"""``lieverify report``: bad targets exit 2, --json writes the record alone, atomic writes."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from report_targets import PICKY

from verify import cli, dispatch, reproduce
from verify.report import build

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def report_cli():
    return cli.main


def test_unknown_target_exits_2_naming_it(report_cli, capsys, tmp_path):
    code = report_cli(["report", "--targets", "exemplary,no-such-library", "--out",
                       str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert "'no-such-library'" in err and "known targets" in err
    assert list(tmp_path.iterdir()) == []


def test_json_alone(report_cli, tmp_path):
    path = tmp_path / "sub" / "record.json"
    code = report_cli(["report", "--targets", "bad-no-zero-guard", "--budget", "quick",
                       "--group", "SO3", "--op", "exp", "--n", "20", "--no-claims",
                       "--no-speed", "--json", str(path), "--out", str(tmp_path / "pages")])
    assert code == 0
    data = json.loads(path.read_text())
    assert [t["name"] for t in data["targets"]] == ["bad-no-zero-guard"]
    assert data["generator"]["command"].startswith("lieverify report --targets "
                                                   "bad-no-zero-guard --budget quick")
    assert not (tmp_path / "pages").exists()
    assert sorted(p.name for p in path.parent.iterdir()) == ["record.json"]


def test_a_failed_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    (tmp_path / "report.json").write_text("old record\n")

    def fail(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(OSError, match="disk full"):
        build.make_report([PICKY], out=tmp_path, budget="quick", groups=["SO3"], ops=["exp"],
                          n=8, speed=False, draw=False, with_claims=False, progress=False,
                          log=lambda s: None)
    assert (tmp_path / "report.json").read_text() == "old record\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_check_compares_the_remade_report(report_cli, tmp_path, capsys):
    args = ["report", "--targets", "careful,bad-no-zero-guard", "--budget", "quick",
            "--group", "SO3", "--op", "exp", "--n", "20", "--no-claims", "--no-speed",
            "--out", str(tmp_path)]
    assert report_cli(args) == 0
    assert report_cli([*args, "--check"]) == 0
    md = tmp_path / "report.md"
    md.write_text(md.read_text().replace("bad-no-zero-guard", "bad-no-zero-guard!", 1))
    data = json.loads((tmp_path / "report.json").read_text())
    data["settings"]["seed"] = 7
    (tmp_path / "report.json").write_text(json.dumps(data))
    capsys.readouterr()
    assert report_cli([*args, "--check"]) == 1
    err = capsys.readouterr().err
    assert "record.settings.seed: committed 7, remade 0" in err
    assert "report.md differs" in err


@pytest.mark.skipif(not dispatch.lower_levels(),
                    reason=f"host {dispatch.host_level()} has no lower dispatch level")
def test_check_under_another_dispatch_compares_within_the_factor(report_cli, tmp_path):
    """A report made here, checked as a machine of a lower level runs it: the findings
    reproduce within the factor (and it says how many); a committed finding ten times worse
    than what the code gives does not."""
    args = ["report", "--targets", "careful,bad-log-acos", "--budget", "quick",
            "--group", "SO3", "--op", "exp", "--op", "log", "--n", "20", "--no-claims",
            "--no-speed", "--no-plots", "--out", str(tmp_path)]
    assert report_cli(args) == 0
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["findings"], "bad-log-acos has findings"
    env = dispatch.level_env(dispatch.lower_levels()[-1])
    env["PYTHONPATH"] = str(ROOT)

    def check():
        return subprocess.run([sys.executable, "-m", "verify.cli", *args, "--check"], env=env,
                              cwd=ROOT, capture_output=True, text=True, timeout=600)

    done = check()
    assert done.returncode == 0, done.stderr[-3000:]
    assert "ran under another dispatch" in done.stderr
    assert f"findings {len(data['findings'])} bit for bit" in done.stderr or \
        "within ×4" in done.stderr
    # one whose error keeps half the digits: past that, ×10 is noise (reproduce.lost_level)
    f = next(f for f in data["findings"] if f["class"] == "wrong answer"
             and f["max_eps"] < reproduce.lost_level(f["dtype"]))
    f["max_eps"] *= 10
    (tmp_path / "report.json").write_text(json.dumps(data))
    done = check()
    assert done.returncode == 1
    assert f"finding {f['target']} {f['case']} {f['regime']} (wrong answer)" in done.stderr
    assert "beyond ×4" in done.stderr
