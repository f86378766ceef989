"""The shared implementation of the table adapters (``verify.targets.libs._expressions``): the
Target it builds computes each expression exactly (batched and per point), a missing library is
reported with its hint, the snippet prints what the Target computed, and outside its own
environment the Target names that interpreter. The "library" here is numpy and ``math``
themselves, so the expected values are computed in the test by the same calls, bit for bit."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from verify.targets.libs import Adapter, LibraryNotInstalled
from verify.targets.libs._expressions import Library, each_row

ADAPTER = Adapter("table-test", __name__, "target", "numpy")

BATCHED = {
    ("SO2", "exp"): "np.stack([np.cos(x0[:, 0]), -np.sin(x0[:, 0]), np.sin(x0[:, 0]), "
                    "np.cos(x0[:, 0])], axis=1)",
    ("SO2", "log"): "np.arctan2(x0[:, 2], x0[:, 0])",
    ("SO2", "act"): each_row("m.reshape(2, 2) @ p", "m", "p"),
    # three inputs (element, element, scalar t), not a real interpolation: numpy's own
    ("SO2", "interpolate"): "x0 + x2 * (x1 - x0)",
    ("SO2", "compose"): each_row("(a.reshape(2, 2) @ b.reshape(2, 2)).ravel() * s[0]",
                                 "a", "b", "s"),
}
PER_POINT = {
    ("SO2", "exp"): "[math.cos(p[0]), -math.sin(p[0]), math.sin(p[0]), math.cos(p[0])]",
    ("SO2", "log"): "math.atan2(p[2], p[0])",
    ("SO2", "act"): "p.reshape(2, 2) @ v",
    ("SO2", "interpolate"): "p + t[0] * (v - p)",
}


def _library(per_point: bool, **kw) -> Library:
    return Library(ADAPTER, "numpy", "", "import math", PER_POINT if per_point else BATCHED,
                   per_point=per_point, **kw)


def _inputs():
    theta = np.array([[0.0], [1e-300], [0.5], [3.0], [-np.pi]])
    c, s = np.cos(theta[:, 0]), np.sin(theta[:, 0])
    rotations = np.stack([c, -s, s, c], axis=1)
    points = np.array([[1.0, 2.0], [3.0, -1.0], [0.5, 0.25], [-2.0, 7.0], [1e-310, 1.0]])
    return theta, rotations, points


def _three(rotations):
    """A second element and a parameter t per point, for the three-input ops."""
    return rotations[::-1].copy(), np.array([[0.0], [1.0], [0.25], [-0.5], [1e-300]])


@pytest.mark.parametrize("per_point", [False, True], ids=["batched", "per-point"])
def test_the_target_computes_each_expression_exactly(per_point):
    theta, rotations, points = _inputs()
    t = _library(per_point).target()
    assert t.name == "table-test" and t.dtypes == ("float64",)
    exp = t._ops[("SO2", "exp")](theta)
    assert exp.shape == (5, 4) and exp.dtype == np.float64
    assert np.array_equal(exp, rotations)
    assert np.array_equal(t._ops[("SO2", "log")](rotations),
                          np.arctan2(rotations[:, 2:3], rotations[:, :1]))
    act = t._ops[("SO2", "act")](rotations, points)
    assert np.array_equal(act, np.einsum("nij,nj->ni", rotations.reshape(-1, 2, 2), points))
    other, t_ = _three(rotations)
    assert np.array_equal(t._ops[("SO2", "interpolate")](rotations, other, t_),
                          rotations + t_ * (other - rotations))
    if not per_point:  # each_row over three inputs
        want = np.einsum("nij,njk->nik", rotations.reshape(-1, 2, 2),
                         other.reshape(-1, 2, 2)).reshape(-1, 4) * t_
        assert np.array_equal(t._ops[("SO2", "compose")](rotations, other, t_), want)
    # float32 or non-contiguous input reaches the expression as C-contiguous float64
    theta32 = np.asfortranarray(theta.astype(np.float32))
    assert np.array_equal(t._ops[("SO2", "exp")](theta32),
                          t._ops[("SO2", "exp")](theta32.astype(np.float64)))


@pytest.mark.parametrize("per_point", [False, True], ids=["batched", "per-point"])
def test_the_snippet_prints_what_the_target_computed(per_point):
    lib = _library(per_point)
    t = lib.target()
    theta, rotations, points = _inputs()
    other, t_ = _three(rotations)
    for (group, op), inputs in {("SO2", "exp"): [theta], ("SO2", "log"): [rotations],
                                ("SO2", "act"): [rotations, points],
                                ("SO2", "interpolate"): [rotations, other, t_]}.items():
        want = t._ops[(group, op)](*inputs)
        for i in range(len(theta)):
            source = lib.snippet(group, op, "float64",
                                 [[float(v).hex() for v in x[i]] for x in inputs])
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(compile(source, "<snippet>", "exec"), {})
            got = [float.fromhex(h) for h in json.loads(out.getvalue())]
            assert np.array_equal(got, want[i]), (op, i, source)


def test_the_inputs_take_the_adapters_own_names():
    lib = Library(ADAPTER, "numpy", "", "", {("SO2", "interpolate"): "a + s[0] * (b - a)"},
                  per_point=True, arguments=("a", "b", "s"))
    _, rotations, _ = _inputs()
    other, t_ = _three(rotations)
    got = lib.target()._ops[("SO2", "interpolate")](rotations, other, t_)
    assert np.array_equal(got, rotations + t_ * (other - rotations))
    source = lib.snippet("SO2", "interpolate", "float64",
                         [[float(v).hex() for v in x[2]] for x in (rotations, other, t_)])
    assert "a = np.array(" in source and "s = np.array(" in source
    with pytest.raises(ValueError, match=r"4 inputs, but the expressions name only 3"):
        lib.snippet("SO2", "interpolate", "float64", [["0x0p+0"]] * 4)
    with pytest.raises(ValueError, match=r"4 inputs, but the expressions name only 3"):
        lib.target()._ops[("SO2", "interpolate")](rotations, other, t_, t_)


def test_the_snippet_refuses_what_the_adapter_does_not_offer():
    lib = _library(False)
    with pytest.raises(ValueError, match=r"table-test adapter does not offer SO3\.exp"):
        lib.snippet("SO3", "exp", "float64", [["0x0p+0"] * 3])
    with pytest.raises(ValueError, match=r"float64 only, not 'float32'"):
        lib.snippet("SO2", "exp", "float32", [["0x0p+0"]])


def test_a_library_that_does_not_import_is_reported_with_its_hint():
    lib = Library(ADAPTER, "lieverify-no-such-library==1.0", "envs/main/none.txt",
                  "import lieverify_no_such_library", BATCHED, label="No Such Library")
    with pytest.raises(LibraryNotInstalled) as info:
        lib.target()
    text = str(info.value)
    assert "No Such Library is not importable" in text
    assert "lieverify_no_such_library" in text and "lieverify-no-such-library==1.0" in text


def test_the_check_runs_before_the_imports():
    def refuse():
        raise LibraryNotInstalled("backend FOO is not the one measured")

    lib = Library(ADAPTER, "numpy", "", "import lieverify_no_such_library", BATCHED,
                  check=refuse)
    with pytest.raises(LibraryNotInstalled, match="backend FOO"):
        lib.target()


def test_outside_its_own_environment_the_target_names_that_interpreter(tmp_path, monkeypatch):
    import verify.targets.libs as libs
    import verify.targets.libs._expressions as expressions

    own = Adapter("table-own", __name__, "target", "numpy", env="own", env_name="tableenv")
    lib = Library(own, "numpy==9.9", "envs/own/tableenv.txt", "import math", PER_POINT,
                  per_point=True)
    monkeypatch.setattr(libs, "VENVS", tmp_path)
    monkeypatch.setattr(expressions, "VENVS", tmp_path)
    with pytest.raises(LibraryNotInstalled, match=r"runs in its own environment .*tableenv, "
                                                  r"which does not exist"):
        lib.target()
    python = tmp_path / "tableenv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text("")
    t = lib.target()
    assert t.python == str(python) and set(t.ops) == set(PER_POINT)  # listed here
    with pytest.raises(LibraryNotInstalled, match="through the worker protocol"):
        t._ops[("SO2", "exp")](np.zeros((1, 1)))  # the worker protocol runs them there
