"""The README's example target and bounds, run as a library author would run them."""

import re
from pathlib import Path

from verify.cli import main

README = Path(__file__).resolve().parents[2] / "README.md"


def _block(name: str) -> str:
    text = README.read_text(encoding="utf-8")
    m = re.search(rf"<!-- example: {re.escape(name)} -->\n```\w*\n(.*?)```", text, re.S)
    assert m, f"README has no example block for {name}"
    return m.group(1)


def test_readme_target_passes_the_gate_with_the_readme_bounds(tmp_path, monkeypatch, cache):
    (tmp_path / "mylib_target.py").write_text(_block("mylib_target.py"))
    (tmp_path / "pyproject.toml").write_text(_block("pyproject.toml"))
    monkeypatch.chdir(tmp_path)
    args = ["--group", "SO3", "--op", "exp", "--cache-dir", str(cache)]
    assert main(["gate", "mylib_target.py:target", *args, "--junit", "gate.xml"]) == 0
    assert (tmp_path / "gate.xml").exists()
    # with the defaults alone (no [tool.lieverify]) the near-π error is what κ forces: pass;
    # with strict normwise bounds it is past 4 eps (at the standard budget's points)
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'mylib'\n")
    assert main(["gate", "mylib_target.py:target", *args, "--budget", "standard"]) == 0
    assert main(["gate", "mylib_target.py:target", *args, "--budget", "standard",
                 "--metric", "normwise"]) == 1
