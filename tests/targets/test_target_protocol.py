"""The Target protocol and target names, in process."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reference import ops
from reference.conventions import (
    QUATERNION_ORDERS,
    ROTATION_FORMS,
    SIM3_MATRICES,
    TANGENT_ORDERS,
    Convention,
)
from verify.errors import UserError
from verify.targets import (
    BUILTIN_TARGETS,
    Target,
    TargetError,
    TargetInfo,
    TargetInputError,
    TargetSpecError,
    check_output,
    resolve_target,
)

HERE = Path(__file__).parent


def test_registration_checks_names_and_metadata():
    t = Target("demo", "1")
    with pytest.raises(TargetError, match="unknown operation 'expp' for SO3"):
        t.add("SO3", "expp", lambda x: x)
    with pytest.raises(TargetError, match="unknown group 'SO4'"):
        t.add("SO4", "exp", lambda x: x)
    t.add("SO3", "exp", lambda x: x)
    with pytest.raises(TargetError, match="SO3.exp registered twice"):
        t.add("SO3", "exp", lambda x: x)
    with pytest.raises(TargetError, match="unknown dtype 'float16'"):
        Target("demo", dtypes=("float16",))
    with pytest.raises(TargetError, match="non-empty string"):
        Target("")
    with pytest.raises(TargetError, match="convention must be a Convention"):
        Target("demo", convention="phi_rho")


def test_decorator_registration_and_run_checks_the_batch():
    t = Target("demo", "1", dtypes=("float64", "float32"))

    @t.op("SO2", "exp")
    def so2_exp(theta):
        c, s = np.cos(theta[:, 0]), np.sin(theta[:, 0])
        return np.stack([c, -s, s, c], axis=1)

    out = t.run("SO2", "exp", [np.array([[0.0], [np.pi / 2]])], "float64")
    np.testing.assert_allclose(out, [[1, 0, 0, 1], [0, -1, 1, 0]], atol=1e-16)
    with pytest.raises(TargetInputError, match=r"input 0 must have shape \(n, 1\), got \(2, 2\)"):
        t.run("SO2", "exp", [np.zeros((2, 2))], "float64")
    with pytest.raises(TargetInputError, match="takes 1 input array"):
        t.run("SO2", "exp", [], "float64")
    with pytest.raises(TargetError, match="does not offer SO2.log"):
        t.run("SO2", "log", [np.zeros((1, 4))], "float64")
    t32 = Target("only64", "1")
    t32.add("SO2", "exp", so2_exp)
    with pytest.raises(TargetError, match="does not support dtype 'float32'"):
        t32.run("SO2", "exp", [np.zeros((1, 1), np.float32)], "float32")


def test_two_inputs_must_agree_on_n():
    t = Target("demo")
    t.add("SO3", "act", lambda r, p: p)
    with pytest.raises(TargetInputError, match=r"input 1 must have shape \(2, 3\)"):
        t.run("SO3", "act", [np.zeros((2, 9)), np.zeros((3, 3))], "float64")


def test_check_output_names_the_problem():
    assert check_output(np.zeros((2, 9)), 2, 9, "float64") is None
    assert "shape (2, 8)" in check_output(np.zeros((2, 8)), 2, 9, "float64")
    assert "not an array" in check_output([1, 2], 2, 9, "float64")
    assert "dtype <U1" in check_output(np.array([["a"] * 9] * 2), 2, 9, "float64")


def test_info_sizes_follow_the_convention():
    quat = Convention(rotation_form="quaternion")
    t = Target("q", convention=quat)
    t.add("SE3", "exp", lambda xi: xi)
    t.add("Sim3", "compose", lambda a, b: a)
    info = t.info()
    assert info.ops[("SE3", "exp")].output == 7
    assert info.ops[("Sim3", "compose")].inputs == (8, 8)
    assert info.skipped(list(ops.OPS)[:3]) == list(ops.OPS)[:3]


conventions = st.builds(
    Convention,
    tangent_order=st.sampled_from(TANGENT_ORDERS),
    quaternion_order=st.sampled_from(QUATERNION_ORDERS),
    sim3_matrix=st.sampled_from(SIM3_MATRICES),
    rotation_form=st.sampled_from(ROTATION_FORMS),
)


@given(conventions, st.sets(st.sampled_from(sorted(ops.OPS))),
       st.sampled_from([("float64",), ("float32",), ("float64", "float32")]))
def test_handshake_info_round_trips(convention, keys, dtypes):
    t = Target("prop", "2.0", convention=convention, dtypes=dtypes, description="x")
    for key in sorted(keys):
        t.add(*key, lambda *a: a[0])
    info = t.info()
    assert TargetInfo.from_dict(info.to_dict()) == info


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.pop("name"), "'name' must be a non-empty string"),
        (lambda d: d.update(convention={"tangent_order": "phi_first"}), "'phi_first'"),
        (lambda d: d.update(convention={"order": "wxyz"}), "unknown convention field"),
        (lambda d: d.update(dtypes=["float16"]), "unknown dtype 'float16'"),
        (lambda d: d.update(dtypes=[]), "non-empty list"),
        (lambda d: d["ops"].append({"group": "SO3", "op": "expp", "inputs": [3], "output": 9}),
         "unknown operation 'expp'"),
        (lambda d: d["ops"].append({"group": "SO3", "op": "exp", "inputs": [3], "output": 9}),
         "declared twice"),
        (lambda d: d["ops"][0].update(output=16), r"ops gives inputs \[3\] -> output 9"),
        (lambda d: d["ops"][0].update(inputs="3"), "list of positive integers"),
        (lambda d: d.update(ops={}), "'ops' must be a list"),
    ],
)
def test_malformed_target_declarations_are_named(change, message):
    data = BUILTIN_TARGETS["careful"].info().to_dict()
    change(data)
    with pytest.raises(TargetError, match=message):
        TargetInfo.from_dict(data)


def test_resolve_builtin_module_file_and_factory():
    assert resolve_target("careful") is BUILTIN_TARGETS["careful"]
    assert resolve_target(" note-eq1 ").name == "note-eq1"
    assert resolve_target("verify.targets.specimens.careful:careful").name == "careful"
    assert resolve_target("verify.targets.specimens.note:eq3_raw").name == "note-eq3-raw"
    spec = f"{HERE / 'faulty_target.py'}:target"
    assert resolve_target(spec).name == "faulty"
    assert resolve_target(spec) is resolve_target(spec)  # one module per file
    assert resolve_target(f"{HERE / 'faulty_target.py'}:make_target").name == "made"


@pytest.mark.parametrize(
    "spec, message",
    [
        ("", "non-empty string"),
        ("nothing-like-this", "not a built-in target.*built-in targets: bad-axis-angle-acos, "
                              "bad-dropped-term"),
        ("no_such_module_xyz:target", "'no_such_module_xyz:target': module 'no_such_module_xyz' "
                                      "not found"),
        ("verify.targets.specimens.careful:nope", "has no attribute 'nope'; targets defined "
                                                  "there: careful"),
        ("verify.targets.specimens.careful:build", "calling it with no arguments failed"),
        ("verify.targets.specimens.careful:VERSION", "VERSION is a str, not a Target"),
        ("does/not/exist.py:target", "file 'does/not/exist.py' not found"),
        ("verify.targets.specimens:", "both the module/file and the object name"),
    ],
)
def test_resolve_errors_name_the_spec(spec, message):
    with pytest.raises(TargetSpecError, match=message):
        resolve_target(spec)


def test_resolve_errors_are_user_errors_and_name_exceptions_in_the_file(tmp_path):
    broken = tmp_path / "broken.py"
    broken.write_text("raise RuntimeError('cannot load the library')\n")
    with pytest.raises(UserError, match="running .*broken.py' raised RuntimeError: cannot load"):
        resolve_target(f"{broken}:target")


def test_builtin_aliases_resolve_lazily():
    pytest.importorskip("verify.exemplary.target")
    assert resolve_target("exemplary").name == "exemplary"


def test_builtin_targets_are_registered_under_their_names():
    assert {"careful", "note-eq3-raw", "note-program-taylor", "bad-log-acos",
            "bad-quat-log-sign"} <= set(BUILTIN_TARGETS)
    for name, target in BUILTIN_TARGETS.items():
        assert target.name == name and target.ops and target.description
