"""The Theseus adapter (opt-in .venvs/torch): conventions, a standard run, derivatives, defects.

Every expected value comes from the reference (``reference.precise.evaluate``), never from the
library. The defect tests run the adapter's ``snippet`` (the library's public API only) with
``.venvs/torch/bin/python``, so they also prove each reproducer reproduces there.
"""

from __future__ import annotations

from functools import partial

import adapter_checks as checks
import numpy as np
import pytest

from reference.precise import evaluate
from verify import autodiff
from verify.targets.libs import theseus_lib as lib

NAME = "theseus"

python = checks.python_fixture(lib, "theseus not installed: make torch")
_snippet_output = partial(checks.snippet_output, lib)
_error_eps = partial(checks.error_eps, lib)
_element = partial(checks.element, lib)


def test_target_runs_in_the_torch_venv(python):
    t = lib.target()
    assert t.version == "0.2.3"
    checks.check_torch_runs(python)


def test_declared_conventions_fit(python):
    checks.check_declared_conventions_fit(NAME)


def test_standard_run_produces_outputs_for_every_offered_case(python):
    checks.check_standard_run(NAME, lib.EXPRESSIONS)


def test_so3_exp_truncates_its_series_too_early(python):
    # below theseus's near-zero switch the series of sin θ/θ and (1 − cos θ)/θ² are cut short:
    # at θ = 3e-3 Exp is off by about 2e-9 relative
    phi = np.array([1e-3, -2e-3, 2e-3])
    got = _snippet_output(python, "SO3", "exp", [phi])
    assert _error_eps("SO3", "exp", [phi], got) > 1e6
    control = np.array([0.3, -0.4, 1.2])
    assert _error_eps("SO3", "exp", [control],
                      _snippet_output(python, "SO3", "exp", [control])) < 8


def test_so3_jr_truncates_its_series_too_early(python):
    phi = np.array([1e-3, -2e-3, 2e-3])
    got = _snippet_output(python, "SO3", "jr", [phi])
    assert _error_eps("SO3", "jr", [phi], got) > 1e8


def test_se3_exp_truncates_its_series_too_early(python):
    tau = np.array([1.0, 2.0, 3.0, 1e-3, -2e-3, 2e-3])
    got = _snippet_output(python, "SE3", "exp", [tau])
    assert _error_eps("SE3", "exp", [tau], got) > 1e8


def test_se2_jr_is_wrong_for_small_angles(python):
    # at θ = 1e-6 the exp_map Jacobian is off by about 5e-5 relative
    tau = np.array([1.0, 2.0, 1e-6])
    got = _snippet_output(python, "SE2", "jr", [tau])
    assert _error_eps("SE2", "jr", [tau], got) > 1e9


def test_se2_log_loses_digits_near_pi(python):
    X = _element("SE2", [1.0, 2.0, np.pi - 1e-8])
    got = _snippet_output(python, "SE2", "log", [X])
    assert _error_eps("SE2", "log", [X], got) > 1e5


def test_so3_to_quaternion_loses_digits_near_pi(python):
    # to_quaternion takes w = ½ √(1 + tr R) and divides the skew part by it: near π, w → 0
    R = _element("SO3", [0.0, np.pi - 1e-4, 0.0])
    got = _snippet_output(python, "SO3", "to_quaternion", [R])
    assert _error_eps("SO3", "to_quaternion", [R], got) > 1e5


@pytest.fixture(scope="module")
def derivatives(python, tmp_path_factory):
    """``verify.autodiff`` on SO(3) and SE(2) in float64, the target run in .venvs/torch.

    The interpreter is named through a one-line exec wrapper: both venvs' ``bin/python`` are
    symlinks to one base interpreter, so by real path they would look like this one."""
    return autodiff.check(NAME, groups=["SO3", "SE2"], dtypes=["float64"],
                          python=checks.exec_wrapper(python, tmp_path_factory))


def test_so3_log_derivative_is_accurate_everywhere(derivatives):
    cells = [c for c in derivatives.cells if (c.group, c.op) == ("SO3", "log")]
    assert cells and not any(c.failed for c in cells), autodiff.table(derivatives)


def test_so3_exp_derivative_differentiates_the_short_series(derivatives):
    cell = derivatives.cell("SO3", "exp", "float64", "1e-3")
    assert cell.failed and cell.max_eps > 1e6, autodiff.table(derivatives)
    assert not derivatives.cell("SO3", "exp", "float64", "generic").failed


def test_se2_log_derivative_is_wrong_near_pi(derivatives):
    # 1e-8 below π (far from the cut: κ ≈ 0.7) d Log(X · Exp(δ))/dδ is off by O(1)
    cell = derivatives.cell("SE2", "log", "float64", "pi-1e-8")
    assert cell.failed and cell.max_eps * 2.0**-52 > 0.1, autodiff.table(derivatives)


MANIFOLD_OPS = sorted(k for k in lib.EXPRESSIONS if k[1] in ("rplus", "rminus"))


def _rplus(group: str, X: np.ndarray, delta: list[float]) -> np.ndarray:
    """The correctly rounded reference X · Exp(δ) (how the harness builds Y near X)."""
    return evaluate(group, "rplus", [X[None, :], np.array([delta])], lib._convention()).rounded[0]


def test_snippets_of_rplus_and_rminus_compute_what_the_worker_computes(python):
    assert len(MANIFOLD_OPS) == 8
    checks.check_snippets_compute(lib, NAME, python, MANIFOLD_OPS)


@pytest.mark.parametrize("group, tangent, delta, low", [
    # X.compose(exp_map(δ)): the short series of exp_map (above) at θ = 3e-3 and 1e-6
    ("SO3", [0.3, -0.4, 1.2], [1e-3, -2e-3, 2e-3], 1e6),
    ("SE3", [1.0, 2.0, 3.0, 0.3, -0.4, 1.2], [1.0, 2.0, 3.0, 1e-3, -2e-3, 2e-3], 1e8),
    ("SE2", [0.5, -0.2, 0.4], [1.0, 2.0, 1e-6], 1e4),
])
def test_retract_inherits_exp_map_for_small_angles(python, group, tangent, delta, low):
    X, d = _element(group, tangent), np.array(delta)
    got = _snippet_output(python, group, "rplus", [X, d])
    assert _error_eps(group, "rplus", [X, d], got) > low * max(checks.kappa(
        lib, group, "rplus", [X, d]), 1.0)
    assert np.array_equal(got, checks.worker_rows(NAME, group, "rplus",
                                                  [X[None], d[None]])[0])


@pytest.mark.parametrize("group, tangent, delta, factor", [
    # X.local(Y) = between(X, Y).log_map(): log_map's own loss at a small angle between
    # them (past what κ ≈ 1/‖Y ⊖ X‖ allows), and SE2's near π (above)
    ("SO3", [0.3, -0.4, 1.2], [1e-3, -2e-3, 2e-3], 10),
    ("SE3", [1.0, 2.0, 3.0, 0.3, -0.4, 1.2], [1.0, 2.0, 3.0, 1e-3, -2e-3, 2e-3], 10),
    ("SE2", [0.5, -0.2, 0.4], [1.0, 2.0, np.pi - 1e-8], 1e5),
])
def test_local_loses_more_than_kappa(python, group, tangent, delta, factor):
    X = _element(group, tangent)
    Y = _rplus(group, X, delta)
    got = _snippet_output(python, group, "rminus", [Y, X])
    kappa = checks.kappa(lib, group, "rminus", [Y, X])
    assert _error_eps(group, "rminus", [Y, X], got) > factor * max(kappa, 1.0)
    assert np.array_equal(got, checks.worker_rows(NAME, group, "rminus",
                                                  [Y[None], X[None]])[0])


@pytest.mark.parametrize("group, op, a, b, factor", [
    ("SE2", "rminus",
     "0x1.d0048c0000000p-5,0x1.ff2d900000000p-1,0x1.4134940000000p+11,-0x1.ff2d900000000p-1,"
     "0x1.d0048c0000000p-5,-0x1.2f7faa0000000p+11,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0",
     "-0x1.d0077a0000000p-5,-0x1.ff2d8e0000000p-1,0x1.fcdeb40000000p+12,0x1.ff2d8e0000000p-1,"
     "-0x1.d0077a0000000p-5,-0x1.a777600000000p+11,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0", 1e4),
    ("SE3", "rplus",
     "0x1.0000000000000p+0,0x1.6ffb560000000p-13,-0x1.05b6be0000000p-13,-0x1.21ed220000000p-16,"
     "-0x1.6fdd440000000p-13,0x1.fffffc0000000p-1,0x1.d681500000000p-12,-0x1.74ec8e0000000p-18,"
     "0x1.05e1000000000p-13,-0x1.d67b6e0000000p-12,0x1.fffffc0000000p-1,-0x1.4c4d700000000p-17,"
     "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0",
     "0x0.0p+0,-0x1.10a36e0000000p-1,0x0.0p+0,0x1.8224e60000000p-11,-0x1.8948dc0000000p-9,"
     "0x1.fc4f620000000p-8", 4),
    ("SE3", "rminus",
     "0x1.ffffd20000000p-1,-0x1.cc370c0000000p-11,0x1.7552380000000p-10,0x1.0f3cfa0000000p-28,"
     "0x1.ccca8e0000000p-11,0x1.ffffea0000000p-1,-0x1.945bd40000000p-11,-0x1.25e4320000000p-29,"
     "-0x1.7524b80000000p-10,0x1.9503ae0000000p-11,0x1.ffffd40000000p-1,0x1.7406740000000p-18,"
     "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0",
     "0x1.ffa31e0000000p-1,-0x1.3421500000000p-5,0x1.7552380000000p-10,-0x1.6e14740000000p-5,"
     "0x1.3423ac0000000p-5,0x1.ffa3340000000p-1,-0x1.945bd40000000p-11,-0x1.70239a0000000p-4,"
     "-0x1.6d73c20000000p-10,0x1.b028280000000p-11,0x1.ffffd40000000p-1,0x1.729b2c0000000p-3,"
     "0x0.0p+0,0x0.0p+0,0x0.0p+0,0x1.0000000000000p+0", 30),
])
def test_float32_retract_and_local_lose_more_than_kappa(python, group, op, a, b, factor):
    # the quick check's worst float32 inputs: SE2 local near π, SE3 retract at a small angle
    # (exp_map's series), SE3 local at a small angle between them (log_map), each past
    # max(κ, 1)
    inputs = [np.array([float.fromhex(h) for h in x.split(",")]) for x in (a, b)]
    got = _snippet_output(python, group, op, inputs, dtype="float32")
    kappa = checks.kappa(lib, group, op, inputs)
    assert _error_eps(group, op, inputs, got, dtype="float32") > factor * max(kappa, 1.0)
    assert np.array_equal(got, checks.worker_rows(NAME, group, op, [x[None] for x in inputs],
                                                  "float32")[0])
