"""verify.autodiff: derivatives of Exp and Log against the mpmath reference.

Specimens here are numpy targets with hand-written derivatives (the exemplary SO(3) code for
the values): a correct one that must pass, one whose Exp derivative is NaN at θ = 0 (the
unguarded (1 − cos θ)/θ² of J_r), one whose Log derivative is J_l⁻¹ = (J_r⁻¹)ᵀ (off by a
transpose). The reference is the mpmath backend, independent of all of them.
"""

from __future__ import annotations

import importlib.util
import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from verify import autodiff
from verify.exemplary import so3 as ex
from verify.metrics import EPS
from verify.targets.base import Target

HERE = Path(__file__).resolve()


def _hat(v: np.ndarray) -> np.ndarray:
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=1).reshape(-1, 3, 3)


def _exp_derivative(jr):
    def d_exp(phi: np.ndarray) -> np.ndarray:  # dR/dφ_i = R (J_r(φ) e_i)^
        r = ex.exp(phi).reshape(-1, 3, 3)
        j = jr(phi).reshape(-1, 3, 3)
        cols = [(r @ _hat(j[:, :, i])).reshape(-1, 9) for i in range(3)]
        return np.stack(cols, axis=2)

    return d_exp


def _naive_jr(phi: np.ndarray) -> np.ndarray:
    theta = np.linalg.norm(phi, axis=1)[:, None, None]
    k = _hat(phi)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (1 - np.cos(theta)) / theta**2
        b = (theta - np.sin(theta)) / theta**3
    return (np.eye(3) - a * k + b * (k @ k)).reshape(-1, 9)


def _specimen(name: str, d_exp, d_log) -> Target:
    t = Target(name, "1", dtypes=("float64", "float32"))
    t.add("SO3", "exp", ex.exp)
    t.add("SO3", "log", ex.log)
    t.add_derivative("SO3", "exp", d_exp)
    t.add_derivative("SO3", "log", d_log)
    return t


careful = _specimen("ad-careful", _exp_derivative(ex.jr),
                    lambda x: ex.jr_inv(ex.log(x)).reshape(-1, 3, 3))
nan_at_zero = _specimen("ad-nan-at-zero", _exp_derivative(_naive_jr),
                        lambda x: ex.jr_inv(ex.log(x)).reshape(-1, 3, 3))
transposed = _specimen("ad-transposed", _exp_derivative(ex.jr),
                       lambda x: ex.jl_inv(ex.log(x)).reshape(-1, 3, 3))

SPEC = f"{HERE}:{{}}"


def _classes(result, op, dtype, group="SO3"):
    return {c.point_class: c for c in result.cells
            if (c.group, c.op, c.dtype) == (group, op, dtype)}


def test_points_stay_inside_the_principal_range():
    for group in ("SO2", "SE2", "SO3", "SE3", "S3", "Sim3"):
        for dtype in ("float64", "float32"):
            tau, labels = autodiff.points(group, dtype, autodiff.Convention())
            theta = autodiff._rotation_angle(group, tau, autodiff.Convention())
            assert tau.dtype == np.dtype(dtype)
            assert np.all(theta < np.pi), (group, dtype)
            assert labels.count("zero") >= 1 and np.all(theta[np.array(labels) == "zero"] == 0)
            for lab, off in autodiff.NEAR_PI[dtype]:
                got = np.pi - theta[np.array(labels) == lab]
                assert np.all((got > off / 2) & (got < 2 * off)), (group, dtype, lab, got)


def test_reference_log_derivative_is_the_inverse_right_jacobian_of_exp():
    # Independent of the formula used: differentiate Log(X Exp(δ)) of the mp reference itself.
    import mpmath

    from reference.precise.mp import value_mp

    conv = autodiff.Convention()
    x = autodiff.elements("SO3", np.array([[0.3, -1.1, 0.7]]), conv, "float64")[0]
    ref = autodiff.reference_derivative("SO3", "log", x, conv)
    with mpmath.workdps(60):
        h = mpmath.mpf("1e-25")
        cols = []
        for i in range(3):
            vals = []
            for s in (1, -1):
                d = [mpmath.mpf(0)] * 3
                d[i] = s * h
                e = value_mp("SO3", "exp", [d], conv)
                xe = value_mp("SO3", "compose", [[mpmath.mpf(float(v)) for v in x], e], conv)
                vals.append(value_mp("SO3", "log", [xe], conv))
            cols.append([float((a - b) / (2 * h)) for a, b in zip(*vals)])
    np.testing.assert_allclose(ref, np.array(cols).T, rtol=0, atol=1e-14)


def test_a_correct_derivative_passes_everywhere():
    result = autodiff.check(SPEC.format("careful"))
    assert not result.failed, autodiff.table(result)
    assert {c.point_class for c in result.cells} >= {"zero", "1e-12", "generic", "pi-1e-8",
                                                      "pi-1e-6"}
    assert all(c.max_eps <= 16 for c in result.cells), autodiff.table(result)


def test_nan_at_theta_zero_fails_there():
    result = autodiff.check(SPEC.format("nan_at_zero"), dtypes=["float64"])
    cells = _classes(result, "exp", "float64")
    assert result.failed
    assert cells["zero"].nonfinite == 1 and cells["zero"].failed
    # θ = 1e-12: (1 − cos θ)/θ² rounds to 0 instead of 1/2, so J_r loses its −φ^/2 term, of
    # relative size ~θ/2 = 5e-13 ≈ 2000 eps: finite, and past the tolerance
    assert cells["1e-12"].nonfinite == 0 and cells["1e-12"].failed
    assert cells["1e-12"].max_eps > 10 * autodiff.TOLERANCE_EPS
    assert not cells["generic"].failed and cells["generic"].max_eps < 16
    assert not any(c.failed for c in _classes(result, "log", "float64").values())


def test_a_transposed_log_derivative_fails_away_from_zero():
    result = autodiff.check(SPEC.format("transposed"), dtypes=["float64"])
    cells = _classes(result, "log", "float64")
    assert cells["zero"].max_eps == 0 and not cells["zero"].failed  # J = I there
    for label in ("1e-6", "1e-3", "generic", "pi-1e-4", "pi-1e-8"):
        assert cells[label].failed, label
        assert cells[label].conditioned == 0, label  # κ is of order one: not excused
    assert cells["generic"].max_eps > 1e14


def test_runs_the_target_in_the_interpreter_given(tmp_path):
    # As for a target in .venvs/<name>: the --describe/--derivatives child runs under the
    # interpreter named (here a wrapper script around this one).
    wrapper = tmp_path / "python"
    wrapper.write_text(f"#!/bin/sh\nexec {sys.executable} \"$@\"\n")
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IEXEC)
    remote = autodiff.check(SPEC.format("nan_at_zero"), dtypes=["float64"], ops=("exp",),
                            python=str(wrapper))
    local = autodiff.check(SPEC.format("nan_at_zero"), dtypes=["float64"], ops=("exp",))
    assert autodiff.interpreter(SPEC.format("nan_at_zero")) == sys.executable
    assert [(c.point_class, c.max_eps, c.nonfinite, c.failures) for c in remote.cells] == \
           [(c.point_class, c.max_eps, c.nonfinite, c.failures) for c in local.cells]
    assert remote.failed


def test_library_targets_are_not_imported_here():
    # The parent only looks the adapter up; the library (jax) is imported in the child alone.
    probe = ("import sys; from verify import autodiff; "
             "print(autodiff.interpreter('jaxlie') == sys.executable, 'jax' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120, check=True, cwd=str(HERE.parents[2]))
    assert done.stdout.split() == ["True", "False"]


def test_a_worker_that_fails_is_named(tmp_path):
    broken = tmp_path / "python"
    broken.write_text("#!/bin/sh\necho boom >&2\nexit 3\n")
    broken.chmod(broken.stat().st_mode | stat.S_IEXEC)
    with pytest.raises(autodiff.AutodiffError, match="boom"):
        autodiff.check(SPEC.format("careful"), python=str(broken))


def test_a_target_without_derivatives_is_bad_usage():
    with pytest.raises(autodiff.AutodiffError, match="'careful' offers no derivatives"):
        autodiff.check("careful")


def test_wrong_shape_is_a_failure_of_the_case():
    t = Target("ad-shape", "1", dtypes=("float64",))
    t.add("SO3", "exp", ex.exp)
    t.add_derivative("SO3", "exp", lambda phi: np.zeros((phi.shape[0], 3, 9)))
    answer = autodiff.derivatives_local(t, {"cases": [
        {"group": "SO3", "op": "exp", "dtype": "float64", "input": [["0x0.0p+0"] * 3]}]})
    assert "expected (1, 9, 3)" in answer["results"][0]["error"]


def test_command_line(capsys, tmp_path):
    from verify.commands import autodiff as command

    parser = __import__("argparse").ArgumentParser()
    command.add_arguments(parser)
    out = tmp_path / "r.json"
    rc = command.run(parser.parse_args([SPEC.format("transposed"), "--dtype", "float64",
                                        "--op", "log", "--json", str(out)]))
    printed = capsys.readouterr().out
    assert rc == 1 and "FAIL" in printed and "SO3.log.float64" in printed
    data = json.loads(out.read_text())
    assert data["failed"] and {c["op"] for c in data["cells"]} == {"log"}
    rc = command.run(parser.parse_args([SPEC.format("careful"), "--dtype", "float32"]))
    assert rc == 0 and "no failures" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------
# jaxlie's real derivatives (reverse mode), asserted as measured against the reference.

HAS_JAXLIE = importlib.util.find_spec("jaxlie") is not None


@pytest.fixture(scope="module")
def jaxlie_result():
    """jaxlie's SO(3) in both dtypes and SE(3) in float64 (SE(3)'s reference is the slow one)."""
    if not HAS_JAXLIE:
        pytest.skip("jaxlie not installed: make setup")
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    so3 = autodiff.check("jaxlie", groups=["SO3"])
    se3 = autodiff.check("jaxlie", groups=["SE3"], dtypes=["float64"])
    so3.cells += se3.cells
    return so3


def test_jaxlie_derivatives_are_never_nan(jaxlie_result):
    # jaxlie guards every division of its Taylor switches ("shim to avoid NaNs"): finite at
    # θ = 0 exactly, in both dtypes, in every cell
    assert {(c.group, c.dtype) for c in jaxlie_result.cells} == {
        ("SO3", "float64"), ("SO3", "float32"), ("SE3", "float64")}
    assert not jaxlie_result.missing
    assert all(c.nonfinite == 0 and not c.error for c in jaxlie_result.cells)


def test_jaxlie_so3_exp_derivative_is_accurate_everywhere(jaxlie_result):
    for dtype in ("float64", "float32"):
        cells = _classes(jaxlie_result, "exp", dtype)
        assert cells and not any(c.failed for c in cells.values()), autodiff.table(
            jaxlie_result)


def test_jaxlie_log_derivative_is_wrong_inside_its_near_pi_branch(jaxlie_result):
    # SO3.log switches to θ = ±π/‖v‖ · v when |w| < 1e-10 (float64) / 1e-5 (float32): a value
    # independent of w, so its derivative along the rotation axis is 0 instead of 1.
    # π − 1e-12 (float64) and π − 1e-6 (float32) are inside that branch, π − 1e-8 and
    # π − 1e-4 are not.
    for group in ("SO3", "SE3"):
        for dtype, inside, outside in (("float64", "pi-1e-12", ("pi-1e-4", "pi-1e-8")),
                                       ("float32", "pi-1e-6", ("pi-1e-4",))):
            cells = _classes(jaxlie_result, "log", dtype, group)
            if not cells:
                continue  # SE3 float32 is not in the fixture
            bad = cells[inside]
            assert bad.failed and bad.failures == bad.n, (group, dtype)
            assert bad.kappa is not None and bad.kappa < 10  # well-conditioned: not excused
            assert bad.max_eps * EPS[dtype] > 0.1  # a wrong derivative
            for label in outside:
                assert not cells[label].failed, (group, dtype, label)
            for label in ("zero", "1e-12", "1e-6", "generic"):
                assert not cells[label].failed, (group, dtype, label)


def test_jaxlie_se3_exp_derivative_uses_R_for_V_near_zero(jaxlie_result):
    # SE3.exp takes V = R(φ) where θ² < 1e-10 (float64) / 1e-5 (float32), so the derivative
    # of t = Vρ along φ is −ρ^ instead of −ρ^/2 there, even at φ = 0 exactly.
    conv = autodiff.Convention.parse(jaxlie_result.convention)
    tau = np.array([*autodiff.RHO, 0.0, 0.0, 0.0])
    ref = autodiff.reference_derivative("SE3", "exp", tau, conv)
    half_hat_rho = np.linalg.norm(_hat(np.array([autodiff.RHO]))[0] / 2)
    predicted = half_hat_rho / np.linalg.norm(ref)
    for dtype, inside in (("float64", ("zero", "1e-12", "1e-6")),):
        cells = _classes(jaxlie_result, "exp", dtype, "SE3")
        zero = cells["zero"]
        assert zero.failed and zero.failures == 1  # τ = 0 is right, τ = (ρ, 0) is not
        assert zero.max_eps * EPS[dtype] == pytest.approx(predicted, rel=1e-5)
        for label in inside:
            assert cells[label].failed and cells[label].kappa < 10, (dtype, label)
        for label in ("generic", "pi-1e-4"):
            assert not cells[label].failed, (dtype, label)


def test_jaxlie_failing_cells_are_exactly_the_explained_ones(jaxlie_result):
    # The two defects above, plus θ = 1e-3 in float64, where the derivatives of the closed
    # forms (1 − cos θ)/θ², (θ − sin θ)/θ³ (SE3.exp's V) and 1 − (θ/2) cot(θ/2) (SE3.log's
    # V⁻¹) are differences of terms ~1/θ³ that nearly cancel: a few hundred to 1e5 eps.
    failing = {(c.group, c.op, c.dtype, c.point_class) for c in jaxlie_result.cells
               if c.failed}
    expected = {("SO3", "log", "float64", "pi-1e-12"), ("SO3", "log", "float32", "pi-1e-6"),
                ("SE3", "log", "float64", "pi-1e-12"), ("SE3", "log", "float64", "1e-3")}
    expected |= {("SE3", "exp", "float64", c) for c in ("zero", "1e-12", "1e-6", "1e-3")}
    assert failing == expected, autodiff.table(jaxlie_result)
    assert not any(c.conditioned for c in jaxlie_result.cells)
