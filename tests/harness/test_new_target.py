"""``lieverify new-target``: the file it writes runs as written, declares every convention field
and lists every other operation of the catalogue as a stub with its layout."""

from __future__ import annotations

import re
from dataclasses import fields

import pytest

from reference import conventions as cv
from reference import ops as catalogue
from reference.conventions import NOTE, Convention
from verify import newtarget
from verify.cli import main
from verify.targets import resolve_target

STUB = re.compile(r'^# (@target\.op\("(\w+)", "(\w+)"\)\n(?:# .*\n)*?'
                  r'#     raise NotImplementedError)$', re.M)
"""A commented-out stub: group(1) is its text after the first '# ', then the group and op."""


@pytest.fixture
def written(tmp_path, monkeypatch, capsys):
    """``lieverify new-target mylib`` run in an empty folder: the file's path."""
    monkeypatch.chdir(tmp_path)
    assert main(["new-target", "mylib"]) == 0
    return tmp_path / "mylib_target.py"


def _uncommented(text: str) -> str:
    """The file with every stub uncommented, as a maintainer would wire them."""
    return STUB.sub(lambda m: re.sub(r"^# ?", "", m.group(1), flags=re.M), text)


def test_the_file_passes_check_and_the_quick_gate_as_written(written, cache, capsys):
    assert sorted(p.name for p in written.parent.iterdir()) == ["mylib_target.py"]  # no temp
    assert "next: lieverify check mylib_target.py:target" in capsys.readouterr().out
    args = ["mylib_target.py:target", "--cache-dir", str(cache)]
    assert main(["check", *args]) == 0
    assert main(["gate", *args, "--budget", "quick"]) == 0
    out = capsys.readouterr().out
    assert "SO3.exp.float64" in out and "gate: PASS" in out


def test_every_convention_field_is_declared_with_its_allowed_values(written):
    text = written.read_text()
    allowed = {"tangent_order": cv.TANGENT_ORDERS, "quaternion_order": cv.QUATERNION_ORDERS,
               "sim3_matrix": cv.SIM3_MATRICES, "rotation_form": cv.ROTATION_FORMS,
               "euler_range": cv.EULER_RANGES, "euler_lock": cv.EULER_LOCKS}
    assert set(allowed) == {f.name for f in fields(Convention)}
    for name, values in allowed.items():
        assert f'    {name}="{getattr(NOTE, name)}",' in text
        assert f"    # {name}: {' | '.join(values)} (default {getattr(NOTE, name)})" in text
    target = resolve_target(f"{written}:target")
    assert target.name == "mylib" and target.convention == NOTE
    assert list(target.ops) == [newtarget.WIRED]


def test_every_other_operation_is_a_stub_with_the_catalogues_layout(written):
    text = written.read_text()
    stubs = {(m.group(2), m.group(3)): m.group(1) for m in STUB.finditer(text)}
    assert set(stubs) == set(catalogue.OPS) - {newtarget.WIRED}
    for (group, op), stub in stubs.items():
        o = catalogue.op(group, op)
        sizes = catalogue.input_sizes(group, op, NOTE)
        ins = ", ".join(f"{k} (n, {s})" for k, s in zip(o.inputs, sizes))
        out = f"{o.output} (n, {catalogue.output_size(group, op, NOTE)})"
        assert f"# in: {ins}; out: {out}" in stub, (group, op)
        assert o.definition in stub
    # uncommented, every stub is a function the target offers (and raises until wired)
    wired = written.with_name("wired_target.py")
    wired.write_text(_uncommented(text))
    target = resolve_target(f"{wired}:target")
    assert set(target.ops) == set(catalogue.OPS)
    with pytest.raises(NotImplementedError):
        target.ops[("SE3", "compose")](None, None)


def test_an_existing_file_is_kept_unless_forced(written, capsys):
    written.write_text("# mine\n")
    assert main(["new-target", "mylib"]) == 2
    err = capsys.readouterr().err
    assert "mylib_target.py exists; pass --force to overwrite it" in err
    assert written.read_text() == "# mine\n"
    assert main(["new-target", "mylib", "--force"]) == 0
    assert "SO3" in written.read_text()


@pytest.mark.parametrize("name", ["9lib", "my lib", "", "a/b", "lib.py", "x" * 65])
def test_a_bad_name_exits_2_saying_what_a_name_is(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["new-target", name]) == 2
    err = capsys.readouterr().err
    assert f"name {name!r} is not a target name" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_output_names_the_file_and_bad_outputs_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["new-target", "quat-lib", "--output", "gates/quat.py"]) == 0
    text = (tmp_path / "gates" / "quat.py").read_text()
    assert "    lieverify gate gates/quat.py:target\n" in text and '    "quat-lib",' in text
    capsys.readouterr()
    assert main(["new-target", "quat-lib", "--output", "quat.txt"]) == 2
    assert "--output quat.txt: a target file must end in .py" in capsys.readouterr().err
    (tmp_path / "dir.py").mkdir()
    assert main(["new-target", "quat-lib", "--output", "dir.py"]) == 2
    assert "dir.py is a directory" in capsys.readouterr().err
