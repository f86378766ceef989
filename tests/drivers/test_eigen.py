"""The Eigen driver (verify/drivers/eigen) end to end through the worker protocol.

The binaries are built by `make drivers`; the fixture runs the driver's own Makefile (incremental,
so a no-op when they are built) and skips, saying why, only when the C++ toolchain or Eigen's
headers cannot be installed. Every expected number comes from the reference or is exact by
construction (a transpose, a bit pattern), never from the driver.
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
from driver_checks import frame

from reference.conventions import Convention
from reference.precise import evaluate
from verify import bounds, gate, runner
from verify.cli import main
from verify.drivers import eigen_targets
from verify.drivers.eigen_targets import VARIANTS, snippet
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
EIGEN_DIR = ROOT / "verify" / "drivers" / "eigen"
NAMES = tuple(VARIANTS)
CONVENTION = Convention(quaternion_order="xyzw")
OFFERED = {
    ("SO3", "exp"), ("SO3", "log"), ("SO3", "to_quaternion"), ("SO3", "from_quaternion"),
    ("SO3", "compose"), ("SO3", "inverse"), ("SO3", "act"),
    ("S3", "compose"), ("S3", "inverse"), ("S3", "act"), ("S3", "interpolate"),
    ("SE3", "compose"), ("SE3", "inverse"), ("SE3", "act"),
}


@pytest.fixture(scope="module")
def built():
    """The three Eigen binaries, built by their Makefile if needed."""
    proc = subprocess.run(["make", "-s", "-C", str(EIGEN_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        missing = [what for what, ok in (("a C++ compiler", shutil.which("g++")),
                                         ("Eigen's headers",
                                          Path("/usr/include/eigen3/Eigen/Geometry").is_file()))
                   if not ok]
        if missing:
            pytest.skip(f"the Eigen driver cannot be built here: {' and '.join(missing)} missing "
                        f"and not installable ({proc.stdout[-300:]}{proc.stderr[-300:]})")
        pytest.fail(f"make -C {EIGEN_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    # build records are read when the module is imported: again, now that the binaries exist
    importlib.reload(eigen_targets)
    return checks.built_drivers(NAMES)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("eigen-reference-cache")


# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_handshake_declares_the_target_its_build_and_its_ops(built, name):
    with WorkerClient.for_target(name) as client:
        info = client.info
        assert info.name == name
        assert info.version == client.worker["eigen"] == "3.4.0"
        assert info.convention == CONVENTION
        assert info.dtypes == ("float64", "float32")
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "c++"
        # what the report shows is what the binary says it was built with
        assert client.worker["flags"] == built[name].build["flags"]
        assert client.worker["compiler"] == built[name].build["compiler"]
        assert built[name].build["flags"].endswith(VARIANTS[name][0])
        assert ("DELIBERATELY BROKEN" in info.description) == (name == "eigen-broken")


@pytest.mark.parametrize("name", NAMES)
def test_declared_conventions_match_what_the_driver_computes(built, name):
    assert [str(m) for m in check_conventions(name)] == []


def test_standard_run_has_outputs_for_every_offered_case(built, cache):
    run_ = checks.check_standard_run("eigen-O2", cache, OFFERED, ("float64", "float32"))
    skipped = {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped}
    assert not skipped & OFFERED


def test_inputs_reach_the_kernel_and_outputs_leave_bit_for_bit(built):
    """SO(3) inverse is a transpose: every bit pattern, NaN payloads and subnormals included,
    must come back moved, never converted, in both dtypes."""
    checks.check_so3_inverse_moves_every_bit_pattern("eigen-O2", seed=3, n=5)


@pytest.mark.parametrize("name", NAMES)
def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built, name):
    """Besides the common ones, calls of the three-input S3.interpolate without its t, and
    with sizes that promise a t the payload lacks."""
    q = np.array([[0.0, 0.0, 0.0, 1.0]])
    checks.check_malformed_calls(
        built[name].path, ("SO3", "jl", 3, "does not offer SO3.jl"),
        id_says="'id' must be an integer", ping_says="unknown message type 'ping'",
        extra=[(checks.call(9, "S3", "interpolate", "float64", [q, q]),
                "'sizes' = [4,4]; S3.interpolate takes [4,4,1]"),
               (checks.call(10, "S3", "interpolate", "float64", [q, q], sizes=[4, 4, 1]),
                "payload has 64 bytes; n = 1 points of sizes [4,4,1] in float64 need 72")])


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({name: built[name].path for name in NAMES}, data, says)


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(
        built["eigen-O2"].path, **checks.ODD_FIELDS)


def _verdict(name, cache, dtype="float64"):
    run_ = runner.run(name, budget="quick", groups=["SO3"], ops=["log"], dtypes=[dtype],
                      cache_dir=cache, progress=False)
    v = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {c.regime for c in v.failures}
    passed = {c.regime for c in v.checks if c.passed and c.kind == "bound"}
    return failed, passed - failed, run_


def test_gate_fails_the_broken_variant_near_pi_only_and_passes_eigen(built, cache, tmp_path,
                                                                     capsys):
    failed, passed, run_ = _verdict("eigen-broken", cache)
    assert "near_pi" in failed
    assert {"zero", "tiny", "small"} <= passed
    (cr,) = [c for c in run_.cases if c.result.summaries]
    worst = cr.result.reproducers["near_pi"]
    assert worst["errors_eps"]["normwise"] > 1e4
    failed, passed, _ = _verdict("eigen-O2", cache)
    assert {"zero", "tiny", "small", "medium", "near_pi"} <= passed
    # The CLI: the same verdicts as exit codes. Subnormal rotations are exempted here: there
    # Eigen's Log is one subnormal ulp off (test below), which the normwise metric inflates.
    cfg = tmp_path / "lieverify.toml"
    cfg.write_text('default = 4\n[bounds]\n"SO3.log.*.subnormal" = "inf"\n')
    args = ["--group", "SO3", "--op", "log", "--dtype", "float64", "--cache-dir", str(cache),
            "--config", str(cfg)]
    assert main(["gate", "eigen-broken", *args]) == 1
    out = capsys.readouterr().out
    assert "FAIL SO3.log.float64.near_pi:" in out
    assert "FAIL SO3.log.float64.small:" not in out
    assert main(["gate", "eigen-O2", *args]) == 0


def test_finding_so3_log_of_a_subnormal_rotation_is_one_subnormal_ulp_off(built):
    """Eigen's Quaternion(R) scales R − Rᵀ by 0.25 in the subnormal range, dropping low bits;
    the reference (correctly rounded) differs from the driver by one unit of 2⁻¹⁰⁷⁴."""
    tiny = 2.0**-1074
    R = np.array([[1.0, 0x2a21 * tiny, 0xaae * tiny, -0x2a21 * tiny, 1.0, 0x8c8 * tiny,
                   -0xaae * tiny, -0x8c8 * tiny, 1.0]])
    want = evaluate("SO3", "log", [R], CONVENTION, dtype="float64").rounded
    with WorkerClient.for_target("eigen-O2") as client:
        got = client.call("SO3", "log", [R], "float64").output
    off = np.abs(got - want) / tiny
    assert off.max() == 1.0 and np.count_nonzero(off) == 1


@pytest.mark.parametrize("dtype, a", [("float32", 2.0**-64), ("float32", 2.0**-124),
                                      ("float64", 2.0**-1030)])
def test_finding_fast_math_zeroes_so3_log_of_tiny_rotations(built, dtype, a):
    """A rotation about z by θ = 2a: the -O3 -ffast-math build returns Log = 0.
    float32, θ below about 1e-19 (normal floats throughout): g++ reassociates the last
    component of Eigen's angle · (v / ‖v‖) so that a product of two θ-sized numbers underflows
    and is flushed to zero. float64, subnormal entries: fast-math's start-up code sets
    flush-to-zero and denormals-are-zero, so the entries are read as 0. The -O2 build returns
    the correctly rounded reference value in both cases."""
    R = np.array([[1.0, a, 0.0, -a, 1.0, 0.0, 0.0, 0.0, 1.0]], dtype=dtype)
    want = evaluate("SO3", "log", [R], CONVENTION, dtype=dtype).rounded
    assert want[0, 2] != 0
    with WorkerClient.for_target("eigen-O2") as client:
        assert client.call("SO3", "log", [R], dtype).output.tolist() == want.tolist()
    with WorkerClient.for_target("eigen-O3-fastmath") as client:
        fast = client.call("SO3", "log", [R], dtype).output
    assert np.all(fast == 0)


def _near_pi_rotation():
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    return evaluate("SO3", "exp", [(np.pi - 1e-9) * axis[None, :]], CONVENTION,
                    dtype="float64").rounded


def _tiny_rotation_float32():
    a = 2.0**-64
    return np.array([[1.0, a, 0.0, -a, 1.0, 0.0, 0.0, 0.0, 1.0]], dtype="float32")


@pytest.mark.parametrize("name, dtype, make_input", [
    ("eigen-broken", "float64", _near_pi_rotation),
    ("eigen-O3-fastmath", "float32", _tiny_rotation_float32),
])
def test_snippet_reproduces_the_drivers_wrong_output(built, tmp_path, name, dtype, make_input):
    """The reproducer of each finding in SO(3) Log, compiled with the target's flags and run,
    prints what the driver returned, bit for bit, and that is far from the reference."""
    R = make_input()
    with WorkerClient.for_target(name) as client:
        got = client.call("SO3", "log", [R], dtype).output[0]
    source = snippet(name, "SO3", "log", dtype, [[float(v).hex() for v in R[0]]])
    (tmp_path / "repro.cpp").write_text(source)
    flags = built[name].build["flags"].replace("-DLIEVERIFY_BROKEN", "").split()
    subprocess.run(["g++", *flags, "-I/usr/include/eigen3", "repro.cpp", "-o", "repro"],
                   cwd=tmp_path, check=True, timeout=300)
    printed = subprocess.run([str(tmp_path / "repro")], capture_output=True, text=True,
                             check=True, timeout=30).stdout.split()
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()
    want = evaluate("SO3", "log", [R], CONVENTION, dtype=dtype).rounded[0]
    assert np.linalg.norm(got - want) / np.linalg.norm(want) > 1e-7


def _nearby_quaternions(angles, t, dtype="float64"):
    """q0 and q1 = q0 ⊕ δ (the reference's, rounded) with |δ| = ``angles``, and t."""
    q0 = evaluate("S3", "exp", [np.array([[0.3, -0.5, 0.4]] * len(angles))], CONVENTION,
                  dtype=dtype).rounded
    delta = np.outer(angles, [2.0, 1.0, -2.0]) / 3.0
    q1 = evaluate("S3", "rplus", [q0, delta], CONVENTION, dtype=dtype).rounded
    return q0, q1, np.asarray(t, dtype=dtype).reshape(-1, 1)


def test_s3_interpolate_is_slerp_along_the_shorter_arc_and_accurate_for_nearby_quaternions(
        built):
    """Eigen 3.4's Quaternion::slerp negates q1's weight when q0·q1 < 0, so q1 and −q1 give
    the same result, the shorter arc (the catalogue's interpolate, not its slerp). It takes
    the weights 1 − t, t (an unnormalised chord) only where |q0·q1| >= 1 − epsilon() (the
    angle between the quaternions below about 2e-8 in double), where the chord is off the arc
    by t(1 − t)Ω²/2, under an eps; elsewhere Ω = acos|q0·q1| loses accuracy for small Ω, but
    the weights sin((1 − t)Ω)/sin Ω and sin(tΩ)/sin Ω do not depend on it to first order. At
    |δ| = 2e-6, where a switch at 1 − dummy_precision (1e-12) would give about 500 eps, and at
    2e-9 (the chord), for t inside and outside [0, 1], it is within a few eps."""
    t = [0.5, 0.25, -1.0, 2.0] * 2
    q0, q1, t = _nearby_quaternions([2e-6] * 4 + [2e-9] * 4, t)
    for other in (q1, -q1):
        want = evaluate("S3", "interpolate", [q0, other, t], CONVENTION,
                        dtype="float64").rounded
        with WorkerClient.for_target("eigen-O2") as client:
            got = client.call("S3", "interpolate", [q0, other, t], "float64").output
        errs = np.linalg.norm(got - want, axis=1) / 2.0**-52
        assert errs.max() < 4


@pytest.mark.parametrize("dtype, angle, t", [("float64", 2e-9, 0.3), ("float32", 1e-2, 2.0)])
def test_snippet_reproduces_s3_interpolate_bit_for_bit(built, tmp_path, dtype, angle, t):
    """The three-input reproducer (q0, q1, t), in the chord branch and in the sine one."""
    q0, q1, tt = _nearby_quaternions([angle], [t], dtype)
    with WorkerClient.for_target("eigen-O2") as client:
        got = client.call("S3", "interpolate", [q0, q1, tt], dtype).output[0]
    source = snippet("eigen-O2", "S3", "interpolate", dtype,
                     [[float(v).hex() for v in a[0]] for a in (q0, q1, tt)])
    (tmp_path / "repro.cpp").write_text(source)
    subprocess.run(["g++", *built["eigen-O2"].build["flags"].split(), "-I/usr/include/eigen3",
                    "repro.cpp", "-o", "repro"], cwd=tmp_path, check=True, timeout=300)
    printed = subprocess.run([str(tmp_path / "repro")], capture_output=True, text=True,
                             check=True, timeout=30).stdout.split()
    assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == got.tobytes()


@pytest.mark.parametrize("group, op", sorted(OFFERED))
def test_snippet_has_one_exact_literal_per_input_value(group, op):
    from reference import ops as catalogue

    sizes = catalogue.input_sizes(group, op, CONVENTION)
    values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
              for k, s in enumerate(sizes)]
    source = snippet("eigen-O3-fastmath", group, op, "float64", [[v.hex() for v in vs]
                                                                 for vs in values])
    assert "-O3 -ffast-math" in source and "using T = double;" in source
    for vs in values:
        assert ", ".join(v.hex() for v in vs) in source
    with pytest.raises(KeyError, match="does not offer SO3.jl"):
        snippet("eigen-O2", "SO3", "jl", "float64", [["0x0.0p+0"] * 3])
    with pytest.raises(ValueError, match="takes"):
        snippet("eigen-O2", group, op, "float64", [])


def test_build_is_incremental_and_its_records_are_the_binaries_own(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(EIGEN_DIR)], capture_output=True,
                          timeout=60).returncode == 0
    for name in NAMES:
        record = json.loads((built[name].path.parent / f"{name}.json").read_text())
        assert record["flags"] == built[name].build["flags"]
        assert record["eigen"] == "3.4.0"
