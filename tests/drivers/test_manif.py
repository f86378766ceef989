"""The manif driver (verify/drivers/sophus/manif.cpp: manif 0.0.5+de52f8b) end to end through
the worker protocol.

The binary is built by `make drivers`; the fixture runs the driver's Makefile (incremental: a
no-op when it is built) and skips, saying why, when the C++ toolchain or Eigen cannot be
installed or manif's headers are not there (no registry serves them, GitHub is not reachable:
the Makefile finds MANIF_DIR or the pinned copy in ../shared/vendor). Every expected number
comes from the reference or is exact by construction, never from the driver.
"""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
from pathlib import Path

import driver_checks as checks
import numpy as np
import pytest
from driver_checks import call, frame, session

import verify.drivers as drivers_pkg
from reference import ops as catalogue
from reference.conventions import Convention
from reference.precise import evaluate
from verify.drivers import manif_targets
from verify.drivers.manif_targets import BODIES, NAME, OFFERED, VERSION, snippet
from verify.report.collect import default_targets
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
MAKE_DIR = ROOT / "verify" / "drivers" / "sophus"
CONVENTION = Convention(tangent_order="rho_phi")
EPS = {"float64": 2.0**-52, "float32": 2.0**-23}


@pytest.fixture(scope="module")
def built():
    """The manif binary, built by its Makefile if needed."""
    proc = subprocess.run(["make", "-s", "-C", str(MAKE_DIR), "manif"],
                          capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        missing = [what for what, ok in (("a C++ compiler", shutil.which("g++")),
                                         ("Eigen's headers",
                                          Path("/usr/include/eigen3/Eigen/Geometry").is_file()))
                   if not ok]
        if missing:
            pytest.skip(f"the manif driver cannot be built here: {' and '.join(missing)} "
                        f"missing and not installable ({proc.stdout[-300:]}{proc.stderr[-300:]})")
        pytest.fail(f"make -C {MAKE_DIR} manif failed:\n{proc.stdout[-2000:]}\n"
                    f"{proc.stderr[-2000:]}")
    importlib.reload(manif_targets)
    why = drivers_pkg.skip_reason(NAME)
    if why and not manif_targets.DRIVERS[0].built():
        pytest.skip(f"the manif driver is not built: {why}")
    return checks.built_drivers([NAME])[NAME]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("manif-reference-cache")


def _call(group, op, inputs, dtype):
    with WorkerClient.for_target(NAME) as client:
        res = client.call(group, op, [np.asarray(a, dtype=dtype) for a in inputs], dtype)
    assert res.ok, res.failure
    return res.output


def _errors_eps(group, op, inputs, dtype):
    """Normwise relative error of the driver against the reference, per point, in eps."""
    inputs = [np.asarray(a, dtype=dtype) for a in inputs]
    want = evaluate(group, op, inputs, CONVENTION, dtype=dtype).rounded.astype("float64")
    got = _call(group, op, inputs, dtype).astype("float64")
    return (np.linalg.norm(got - want, axis=1) / np.linalg.norm(want, axis=1)) / EPS[dtype]


def _element(group, tangents, dtype="float64"):
    """Group elements as the reference's correctly rounded Exp of ``tangents``."""
    return evaluate(group, "exp", [np.asarray(tangents, dtype="float64")], CONVENTION,
                    dtype=dtype).rounded


# ----------------------------------------------------------------------------------------------

def test_handshake_declares_the_target_its_build_and_its_ops(built):
    with WorkerClient.for_target(NAME) as client:
        info = client.info
        assert info.name == NAME
        assert info.version == client.worker["manif"] == VERSION
        assert client.worker["eigen"] == "3.4.0"
        assert info.convention == CONVENTION
        assert info.dtypes == ("float64", "float32")
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "c++"
        assert client.worker["flags"] == built.build["flags"] == "-std=c++17 -O2"
        assert client.worker["compiler"] == built.build["compiler"]


def test_declared_conventions_match_what_the_driver_computes(built):
    assert [str(m) for m in check_conventions(NAME)] == []


def test_the_report_measures_it_by_default(built):
    assert NAME in default_targets()


def test_standard_run_has_outputs_for_every_offered_case(built, cache):
    """Four points a regime (the reference's cost)."""
    run_ = checks.check_standard_run(NAME, cache, OFFERED, ("float64", "float32"), n=4)
    assert not {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped} & OFFERED


def test_a_rotation_that_is_not_normalised_gets_manifs_own_error_and_the_driver_keeps_serving(
        built):
    """manif checks that the complex number it is given is normalised (MANIF_ASSERT, a
    manif::invalid_argument): the call fails with manif's message, the next one is answered."""
    bad = np.array([[2.0, 0.0, 0.0, 2.0]])
    good = np.eye(2).reshape(1, 4)
    status, replies, _ = session(built.path, call(1, "SO2", "inverse", "float64", [bad])
                                 + call(2, "SO2", "inverse", "float64", [good]))
    assert status == 0
    (err, _), (res, payload) = replies[1:]
    assert (err["type"], err["id"], err["kind"]) == ("error", 1, "exception")
    assert "not normalized" in err["message"]
    assert (res["type"], res["id"]) == ("result", 2)
    assert np.frombuffer(payload, "<f8").tolist() == [1.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({NAME: built.path}, data, says)


def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built):
    checks.check_malformed_calls(built.path, ("Sim3", "exp", 7, "does not offer Sim3.exp"),
                                 id_says="'id' must be an integer",
                                 ping_says="unknown message type 'ping'")


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(built.path, extra={"nested": [1, {"a": None}]})


# ----------------------------------------------------------------------------------------------
# Findings, each against the reference.

def test_finding_so3_ljac_cancels_just_above_its_switch(built):
    """SO3Tangent::ljac (and rjac, its transpose) switches to I + W/2 only for
    θ² <= Constants::eps = 100 · machine epsilon (θ about 1.5e-7 in double); just above, the
    coefficient (1 − cos θ)/θ² of W has the relative error of 1 − cos θ, about eps/θ², so the
    W/2 term is off by 1e4 eps and more. Below the switch and at θ = 0.5 it is accurate."""
    axis = np.array([2.0, -1.0, 2.0]) / 3.0
    for op in ("jl", "jr"):
        errs = _errors_eps("SO3", op, [np.outer([2e-7, 1e-8, 0.5], axis)], "float64")
        assert errs[0] > 1e4
        assert errs[1:].max() < 8


def test_finding_so3_ljacinv_loses_accuracy_near_pi(built):
    """SO3Tangent::ljacinv's coefficient of W², 1/θ² − (1 + cos θ)/(2θ sin θ), takes
    1 + cos θ and sin θ near π, where both vanish and are computed with absolute (not
    relative) accuracy: at θ = π − 1e-6 the Jacobian is off by far more than its eps (manif
    SE3's log, whose V⁻¹ is this ljacinv, inherits it). At θ = 1 it is accurate."""
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    phi = np.outer([np.pi - 1e-6, 1.0], axis)
    for op in ("jl_inv", "jr_inv"):
        errs = _errors_eps("SO3", op, [phi], "float64")
        assert errs[0] > 1e4 and errs[1] < 16
    X = _element("SE3", np.hstack([[[100.0, -200.0, 50.0]] * 2, phi]))
    errs = _errors_eps("SE3", "log", [X], "float64")
    assert errs[0] > 1e3 and errs[1] < 16


def test_finding_se2_jacobians_divide_a_cancellation_by_theta_squared(built):
    """SE2Tangent::ljac's translation column is (y + θx − y cos θ − x sin θ)/θ², used as
    soon as θ² > 100 · machine epsilon: at θ = 2e-7 the numerator is rounding noise of
    size eps·|ρ| divided by 4e-14, so the column is wrong by a large fraction of |ρ|; rjac
    (from exp's Jacobian), ljacinv and rjacinv likewise. At θ = 0.5 all four are accurate."""
    for op in ("jl", "jr", "jl_inv", "jr_inv"):
        errs = _errors_eps("SE2", op, [[[1000.0, -2000.0, 2e-7], [1000.0, -2000.0, 0.5]]],
                           "float64")
        assert errs[0] > 1e10, op
        assert errs[1] < 64, op


def _rotation_near_pi_and_a_tangent_below_the_switch():
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    X = _element("SO3", np.outer([np.pi - 1e-3, np.pi - 1e-3, 0.5], axis))
    tau = np.outer([1.4e-7, 1e-6, 1.4e-7], [2.0, -1.0, 2.0]) / 3.0
    return X, tau


def test_finding_so3_plus_near_a_half_turn_uses_an_unnormalised_exp(built):
    """SO3Tangent::exp for θ² <= Constants::eps (100 · machine epsilon) returns the quaternion
    (φ/2, 1) without normalising it (squared norm 1 + θ²/4, up to 1 + 25 eps), and compose
    renormalises only when |‖q‖² − 1| > 100 eps: X.rplus(τ) and X.lplus(τ) keep that norm, and
    rotation() (Eigen's formula for a unit quaternion) turns it into an error of about θ²/2 on
    the diagonal when X is near a half-turn: 30 eps and more. With τ above the switch
    (θ = 1e-6, AngleAxis, normalised) it is accurate; interpolate, X.rplus(Y.rminus(X) * t),
    inherits it for nearby X, Y."""
    X, tau = _rotation_near_pi_and_a_tangent_below_the_switch()
    for op in ("rplus", "lplus"):
        errs = _errors_eps("SO3", op, [X, tau], "float64")
        assert errs[0] > 16, op
        assert errs[1] < 4, op


def test_finding_se2_and_se3_plus_and_minus_inherit_exp_and_log(built):
    """rplus, lplus, rminus, lminus and interpolate are manif's exp, log and compose: SE2's
    Exp and Log lose accuracy for θ just above the 100 · epsilon switch (the (1 − cos θ)/θ
    coefficient of V), SE3's Log near π (V⁻¹ is ljacinv, test above). At generic angles they
    are accurate."""
    X = _element("SE2", [[1.0, 2.0, 0.3]] * 2)
    tau = np.array([[1000.0, -2000.0, 2e-7], [1000.0, -2000.0, 0.5]])
    for op in ("rplus", "lplus"):
        errs = _errors_eps("SE2", op, [X, tau], "float64")
        assert errs[0] > 1e4 and errs[1] < 16, op
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    X = _element("SE3", [[1.0, -2.0, 0.5, 0.3, 0.2, -0.1]] * 2)
    delta = np.hstack([[[100.0, -200.0, 50.0]] * 2, np.outer([np.pi - 1e-6, 1.0], axis)])
    Y = evaluate("SE3", "rplus", [X, delta], CONVENTION, dtype="float64").rounded
    for op in ("rminus", "lminus"):
        errs = _errors_eps("SE3", op, [Y, X], "float64")
        assert errs[0] > 1e3 and errs[1] < 16, op


def test_interpolate_extrapolates_outside_0_1_as_manifs_own_expression(built):
    """manif::interpolate refuses t outside [0, 1] (MANIF_CHECK); the driver evaluates its
    expression X.rplus(Y.rminus(X) * t) there, which is accurate at generic points, as inside."""
    X = _element("SO3", [[0.3, -0.2, 0.1]] * 4)
    Y = _element("SO3", [[0.5, 0.4, -0.9]] * 4)
    t = np.array([[-0.75], [1.5], [0.25], [1.0]])
    assert _errors_eps("SO3", "interpolate", [X, Y, t], "float64").max() < 8


SNIPPET_CASES = [
    ("SE2", "jl_inv", "float64", [[[1000.0, -2000.0, 2e-7]]]),
    ("SO3", "jl_inv", "float32", [[[1.5, 1.6, -1.9]]]),
    # a rotation near a half-turn and one 1e-7 from it (inputs drawn when the test runs)
    ("SO3", "interpolate", "float64",
     lambda: [_element("SO3", [[np.pi - 1e-3, 0.0, 0.0]]),
              _element("SO3", [[np.pi - 1e-3, 1e-7, 0.0]]), [[0.9]]]),
]


# ----------------------------------------------------------------------------------------------
# Snippets

@pytest.mark.parametrize("group, op, dtype, inputs", SNIPPET_CASES)
def test_snippet_reproduces_the_drivers_output_bit_for_bit(built, tmp_path, group, op, dtype,
                                                           inputs):
    """The reproducer of a finding, compiled with the driver's flags against the same headers
    and run, prints what the driver returned, bit for bit."""
    inputs = [np.asarray(a, dtype=dtype) for a in (inputs() if callable(inputs) else inputs)]
    got = _call(group, op, inputs, dtype)[0]
    source = snippet(NAME, group, op, dtype, [[float(v).hex() for v in a[0]] for a in inputs])
    (tmp_path / "repro.cpp").write_text(source)
    where = subprocess.run(["make", "-s", "-C", str(MAKE_DIR), "print-MANIF_DIR"],
                           capture_output=True, text=True, check=True, timeout=60).stdout.strip()
    subprocess.run(["g++", *built.build["flags"].split(), "-I/usr/include/eigen3",
                    f"-I{where}/include", f"-I{where}/external/tl", "repro.cpp", "-o", "repro"],
                   cwd=tmp_path, check=True, timeout=300)
    printed = subprocess.run([str(tmp_path / "repro")], capture_output=True, text=True,
                             check=True, timeout=30).stdout.split()
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()


@pytest.mark.parametrize("group, op", sorted(OFFERED))
def test_snippet_has_one_exact_literal_per_input_value(group, op):
    sizes = catalogue.input_sizes(group, op, CONVENTION)
    values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
              for k, s in enumerate(sizes)]
    source = snippet(NAME, group, op, "float64", [[v.hex() for v in vs] for vs in values])
    assert "using T = double;" in source and f"{op}_k<manif::{group}, T>" in source
    for vs in values:
        assert ", ".join(v.hex() for v in vs) in source
    with pytest.raises(KeyError, match="does not offer Sim3.exp"):
        snippet(NAME, "Sim3", "exp", "float64", [["0x0.0p+0"] * 7])
    with pytest.raises(ValueError, match="takes"):
        snippet(NAME, group, op, "float64", [])


def test_snippet_code_is_the_drivers_word_for_word():
    text = (MAKE_DIR / "manif.cpp").read_text()
    for op, body in BODIES.items():
        indented = "\n".join("    " + line for line in body.splitlines())
        assert f"void {op}_k(const T* const* in, T* out) {{\n{indented}\n}}" in text
    for part in (manif_targets._HELPERS, manif_targets._GENERIC.split("template", 2)[1],
                 *manif_targets._ELEMENTS.values()):
        assert part in text
    for group, method in manif_targets._MATRIX.items():
        assert (f"template <class T> auto matrix(const manif::{group}<T>& X) "
                f"{{ return X.{method}(); }}") in text


# ----------------------------------------------------------------------------------------------
# The build

def test_build_is_incremental_and_its_record_is_the_binarys_own(built):
    assert subprocess.run(["make", "-q", "-C", str(MAKE_DIR), "manif"],
                          capture_output=True, timeout=60).returncode == 0
    record = json.loads((built.path.parent / f"{NAME}.json").read_text())
    assert record["flags"] == built.build["flags"]
    assert record["manif"] == VERSION


def test_without_the_headers_the_target_is_skipped_saying_why(tmp_path):
    proc = subprocess.run(["make", "-s", "-C", str(MAKE_DIR), "manif", f"BUILD={tmp_path}",
                           "MANIF_DIR=/nonexistent"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    why = (tmp_path / "manif.skip").read_text()
    assert "MANIF_DIR" in why and "GitHub is not reachable" in why
    assert not (tmp_path / "manif").exists()
