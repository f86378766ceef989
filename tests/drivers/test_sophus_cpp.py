"""The Sophus 1.24.6 driver (verify/drivers/sophus: sophus-cpp) end to end through the worker
protocol.

The binary is built by `make drivers`; the fixture runs the driver's own Makefile (incremental:
a no-op when it is built) and skips, saying why, when the C++ toolchain or Eigen cannot be
installed or Sophus' headers are not there (no registry serves them, GitHub is not reachable:
the Makefile finds SOPHUS_DIR or the pinned copy in ../shared/vendor). Every expected number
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
from verify.drivers import sophus_targets
from verify.drivers.sophus_targets import BODIES, NAME, OFFERED, snippet
from verify.report.collect import default_targets
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
SOPHUS_DIR = ROOT / "verify" / "drivers" / "sophus"
CONVENTION = Convention(tangent_order="rho_phi", sim3_matrix="sR_t_1")
EPS = {"float64": 2.0**-52, "float32": 2.0**-23}


@pytest.fixture(scope="module")
def built():
    """The sophus-cpp binary, built by its Makefile if needed."""
    proc = subprocess.run(["make", "-s", "-C", str(SOPHUS_DIR), "sophus-cpp"],
                          capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        missing = [what for what, ok in (("a C++ compiler", shutil.which("g++")),
                                         ("Eigen's headers",
                                          Path("/usr/include/eigen3/Eigen/Geometry").is_file()))
                   if not ok]
        if missing:
            pytest.skip(f"the Sophus driver cannot be built here: {' and '.join(missing)} "
                        f"missing and not installable ({proc.stdout[-300:]}{proc.stderr[-300:]})")
        pytest.fail(f"make -C {SOPHUS_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    importlib.reload(sophus_targets)
    why = drivers_pkg.skip_reason(NAME)
    if why and not sophus_targets.DRIVERS[0].built():
        pytest.skip(f"the Sophus driver is not built: {why}")
    found = checks.built_drivers([NAME])
    return found[NAME]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("sophus-reference-cache")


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
        assert info.version == client.worker["sophus"] == "1.24.6"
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
    """Four points a regime (the reference's cost); Sim(3) in float may be refused where a
    sample's scale is beyond 1e5, in double (interpolate, whose Y = X·Exp(δ) compounds two
    scales) beyond 1e10 (tests below)."""
    run_ = checks.check_standard_run(NAME, cache, OFFERED, ("float64", "float32"), n=4,
                                     refused=[("Sim3", "float32", "scale factor must be"),
                                              ("Sim3", "float64", "scale factor must be")])
    assert not {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped} & OFFERED


def test_a_matrix_that_is_not_a_rotation_gets_sophus_own_error_and_the_driver_keeps_serving(
        built):
    """Sophus' matrix constructors check their precondition (SOPHUS_ENSURE, here an
    exception): the call fails with Sophus' message, the next one is answered."""
    bad = np.arange(9.0).reshape(1, 9)
    good = np.eye(3).reshape(1, 9)
    status, replies, _ = session(built.path, call(1, "SO3", "inverse", "float64", [bad])
                                 + call(2, "SO3", "inverse", "float64", [good]))
    assert status == 0
    (err, _), (res, payload) = replies[1:]
    assert (err["type"], err["id"], err["kind"]) == ("error", 1, "exception")
    assert "SOPHUS_ENSURE failed" in err["message"] and "R is not orthogonal" in err["message"]
    assert (res["type"], res["id"]) == ("result", 2)
    assert np.frombuffer(payload, "<f8").tolist() == np.eye(3).ravel().tolist()


def test_finding_sim3_in_float_refuses_scales_beyond_1e5(built):
    """Sophus' RxSO3 requires epsilon <= s < 1/epsilon, and Constants<float>::epsilon() is
    1e-5: a float Sim(3) element of scale e^12 (about 1.6e5) is refused, in double it is fine
    (the reference's Log of the same element is λ = 12 to a few eps)."""
    X = _element("Sim3", [[0.5, -1.0, 2.0, 0.1, 0.2, -0.3, 12.0]])
    with WorkerClient.for_target(NAME) as client:
        res = client.call("Sim3", "log", [X.astype("float32")], "float32")
    assert not res.ok and "Inverse scale factor must be greater-equal epsilon" in res.failure
    assert _errors_eps("Sim3", "log", [X], "float64").max() < 64


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({NAME: built.path}, data, says)


def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built):
    checks.check_malformed_calls(built.path, ("SO3", "jr", 3, "does not offer SO3.jr"),
                                 id_says="'id' must be an integer",
                                 ping_says="unknown message type 'ping'")


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(built.path, extra={"nested": [1, {"a": None}]})


# ----------------------------------------------------------------------------------------------
# Findings, each against the reference.

def test_finding_so3_left_jacobian_loses_its_first_order_term_just_above_its_switch(built):
    """SO3::leftJacobian switches to I + Ω/2 only below θ = epsilon() = 1e-10; just above,
    (1 − cos θ)/θ² is computed with cos θ rounded to 1, so the Ω/2 term is lost: about θ/2
    absolute, 1e7 eps at θ = 1e-8 (at 3e-8, cos θ is 1 − 4 ulp: 7e5 eps); the cancellation
    fades as θ grows (29 eps still at 1e-3). Below the switch, and at θ = 0.5, it is
    accurate."""
    axis = np.array([1.0, -2.0, 2.0]) / 3.0
    errs = _errors_eps("SO3", "jl", [np.outer([1e-8, 3e-8, 1e-11, 0.5], axis)], "float64")
    assert errs[:2].min() > 1e5
    assert errs[2:].max() < 8


def test_finding_se3_left_jacobian_is_garbage_for_small_rotations(built):
    """SE3::jacobianUpperRightBlock (the Q block of leftJacobian and leftJacobianInverse)
    forms c2 = 1/(2θ²) + cos θ/θ⁴ − 1/θ⁴ and c3 with 1/θ⁵: at θ = 1e-8 the 1/θ⁴-sized terms
    cancel to rounding noise times 1e32, and Q, which is about ρ^/2, comes out wrong by many
    orders of magnitude (its switch to ρ^/2 is at θ < 1e-10)."""
    tau = [[1.0, 2.0, -3.0, 1e-8, -2e-8, 0.5e-8]]
    for op in ("jl", "jl_inv"):
        assert _errors_eps("SE3", op, [tau], "float64")[0] > 1e12
    assert _errors_eps("SE3", "jl", [[[1.0, 2.0, -3.0, 0.3, -0.2, 0.1]]], "float64")[0] < 64


def test_finding_se2_log_cancels_in_cos_theta_minus_one(built):
    """SE2::log's V⁻¹ uses θ/2 · sin θ / (1 − cos θ), switching to 1 − θ²/12 only when
    |cos θ − 1| < 1e-10: at θ = 3e-5 (cos θ − 1 ≈ −4.5e-10) the division has relative error
    eps/4.5e-10, about 1e5 eps on the translation part."""
    X = _element("SE2", [[10.0, -20.0, 3e-5]])
    assert _errors_eps("SE2", "log", [X], "float64")[0] > 1e4
    X = _element("SE2", [[10.0, -20.0, 0.3]])
    assert _errors_eps("SE2", "log", [X], "float64")[0] < 64


def test_finding_sim3_exp_cancels_for_small_rotation_and_scale(built):
    """sim_details::calcW, with θ and σ both above epsilon() but small, forms
    B = (C − ((b − 1)σ + aθ)/(θ² + σ²))/θ² (a = s sin θ, b = s cos θ): the difference is
    rounding noise amplified by 1/θ², and the translation of Exp is wrong by far more than
    its eps (at θ = 1e-6, σ = 1e-6)."""
    tau = [[3.0, -1.0, 2.0, 1e-6, 0.0, 0.0, 1e-6]]
    assert _errors_eps("Sim3", "exp", [tau], "float64")[0] > 1e3
    assert _errors_eps("Sim3", "exp", [[[3.0, -1.0, 2.0, 0.3, 0.2, -0.1, 0.2]]],
                       "float64")[0] < 64


def test_so3_log_is_accurate_near_pi(built):
    """Sophus' SO3 Log goes through Eigen's Quaternion(R) and 2·atan2(n, w) (wrapped for
    w < 0): no loss near π, in either dtype."""
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    phis = np.outer([np.pi - 1e-3, np.pi - 1e-6, np.pi - 1e-9], axis)
    for dtype, bound in (("float64", 8), ("float32", 8)):
        R = _element("SO3", phis, dtype)
        assert _errors_eps("SO3", "log", [R], dtype).max() < bound


def test_finding_sim3_interpolate_in_double_refuses_scales_beyond_1e10(built):
    """The same precondition in double (epsilon() = 1e-10): Sim3(Y) of scale e^25 (7e10)
    is refused, so Sim3.interpolate of two such elements fails with Sophus' message; the
    quick gate's sample has such Y (X of large scale times Exp(δ) with its own σ). At scale
    e^5 it is accurate."""
    X = _element("Sim3", [[0.5, -1.0, 2.0, 0.1, 0.2, -0.3, 20.0]] * 2)
    delta = np.array([[0.1, 0.2, 0.3, 0.2, -0.1, 0.3, 5.0]] * 2)
    Y = evaluate("Sim3", "rplus", [X, delta], CONVENTION, dtype="float64").rounded
    t = np.array([[0.5], [0.5]])
    with WorkerClient.for_target(NAME) as client:
        res = client.call("Sim3", "interpolate", [X, Y, t], "float64")
    assert not res.ok and "Inverse scale factor must be greater-equal epsilon" in res.failure
    X = _element("Sim3", [[0.5, -1.0, 2.0, 0.1, 0.2, -0.3, 0.5]] * 2)
    Y = evaluate("Sim3", "rplus", [X, delta], CONVENTION, dtype="float64").rounded
    assert _errors_eps("Sim3", "interpolate", [X, Y, t], "float64").max() < 64


def test_finding_se2_interpolate_inherits_log_and_exp_for_nearby_elements(built):
    """Sophus::interpolate is X * exp(t * (X.inverse() * Y).log()): for Y = X·Exp(δ) with δ's
    angle 3e-5, SE2::log's cancellation in 1 − cos θ (test above) is in Log(X⁻¹Y), and the
    interpolated translation is off by 1e3 eps and more; at a generic δ it is accurate, and
    outside [0, 1] (which Sophus refuses; the driver evaluates the same expression) too."""
    X = _element("SE2", [[10.0, -20.0, 0.3]] * 4)
    delta = np.array([[10.0, -20.0, 3e-5], [1.0, 2.0, 0.7], [1.0, 2.0, 0.7], [1.0, 2.0, 0.7]])
    Y = evaluate("SE2", "rplus", [X, delta], CONVENTION, dtype="float64").rounded
    t = np.array([[0.5], [0.5], [-0.75], [1.5]])
    errs = _errors_eps("SE2", "interpolate", [X, Y, t], "float64")
    assert errs[0] > 1e3
    assert errs[1:].max() < 16


# ----------------------------------------------------------------------------------------------
# Snippets

@pytest.mark.parametrize("group, op, dtype, inputs", [
    ("SE3", "jl", "float64", [[[1.0, 2.0, -3.0, 1e-8, -2e-8, 0.5e-8]]]),
    ("SO3", "jl", "float32", [[[1e-4, -2e-4, 2e-4]]]),
    ("SE2", "interpolate", "float64",  # inputs drawn when the test runs
     lambda: [_element("SE2", [[10.0, -20.0, 0.3]]),
              _element("SE2", [[20.0, -40.0, 0.3 + 3e-5]]), [[0.5]]]),
])
def test_snippet_reproduces_the_drivers_output_bit_for_bit(built, tmp_path, group, op, dtype,
                                                           inputs):
    """The reproducer of a finding, compiled with the driver's flags against the same headers
    and run, prints what the driver returned, bit for bit."""
    inputs = [np.asarray(a, dtype=dtype) for a in (inputs() if callable(inputs) else inputs)]
    got = _call(group, op, inputs, dtype)[0]
    source = snippet(NAME, group, op, dtype, [[float(v).hex() for v in a[0]] for a in inputs])
    (tmp_path / "repro.cpp").write_text(source)
    include = subprocess.run(["make", "-s", "-C", str(SOPHUS_DIR), "print-SOPHUS_DIR"],
                             capture_output=True, text=True, check=True, timeout=60).stdout.strip()
    subprocess.run(["g++", *built.build["flags"].split(), "-I/usr/include/eigen3",
                    f"-I{include}", "repro.cpp", "-o", "repro"],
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
    assert "using T = double;" in source and f"{op}_k<Sophus::{group}, T>" in source
    for vs in values:
        assert ", ".join(v.hex() for v in vs) in source
    with pytest.raises(KeyError, match="does not offer SO3.jr"):
        snippet(NAME, "SO3", "jr", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="takes"):
        snippet(NAME, group, op, "float64", [])


def test_snippet_kernels_are_the_drivers_word_for_word():
    text = (SOPHUS_DIR / "sophus.cpp").read_text()
    for op, body in BODIES.items():
        indented = "\n".join("    " + line for line in body.splitlines())
        assert f"void {op}_k(const T* const* in, T* out) {{\n{indented}\n}}" in text
    helpers = sophus_targets._HELPERS.split("// Flat row-major", 1)[1]
    assert helpers in text


# ----------------------------------------------------------------------------------------------
# The build

def test_build_is_incremental_and_its_record_is_the_binarys_own(built):
    assert subprocess.run(["make", "-q", "-C", str(SOPHUS_DIR), "sophus-cpp"],
                          capture_output=True, timeout=60).returncode == 0
    record = json.loads((built.path.parent / f"{NAME}.json").read_text())
    assert record["flags"] == built.build["flags"]
    assert record["sophus"] == "1.24.6"


def test_without_the_headers_the_target_is_skipped_saying_why(tmp_path):
    proc = subprocess.run(["make", "-s", "-C", str(SOPHUS_DIR), "sophus-cpp",
                           f"BUILD={tmp_path}", "SOPHUS_DIR=/nonexistent",
                           "ROOT=/nonexistent/repo"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    why = (tmp_path / "sophus-cpp.skip").read_text()
    assert "SOPHUS_DIR" in why and "GitHub is not reachable" in why
    assert not (tmp_path / "sophus-cpp").exists()
