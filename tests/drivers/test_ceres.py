"""The Ceres Solver driver (verify/drivers/ceres: ceres/rotation.h) end to end through the worker
protocol.

The binary is built by `make drivers`; the fixture runs the driver's own Makefile (incremental,
so a no-op when it is built; it installs libceres-dev when rotation.h is missing) and skips,
saying why, only when the C++ toolchain or Ceres' headers cannot be installed. Every expected
number comes from the reference or is exact by construction (a bit pattern moved), never from
the driver.
"""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
from fractions import Fraction
from pathlib import Path

import driver_checks as checks
import numpy as np
import pytest
from driver_checks import frame

from reference import ops as catalogue
from reference.conventions import Convention
from reference.precise import evaluate
from verify import bounds, gate, runner
from verify.drivers import ceres_targets
from verify.drivers.ceres_targets import CONVENTIONS, FLAGS, LIBS, NOT_OFFERED, snippet
from verify.targets import listing
from verify.targets.libs.conformance import check_conventions
from verify.worker.client import WorkerClient

ROOT = Path(__file__).resolve().parents[2]
CERES_DIR = ROOT / "verify" / "drivers" / "ceres"
HEADER = Path("/usr/include/ceres/rotation.h")
NAME = "ceres"
CONVENTION = Convention(quaternion_order="wxyz")
DTYPES = ("float64", "float32")
OFFERED = {
    ("SO3", "exp"), ("SO3", "log"), ("SO3", "to_quaternion"), ("SO3", "from_quaternion"),
    ("S3", "exp"), ("S3", "log"), ("S3", "compose"), ("S3", "act"),
}
EPS = {"float64": 2.0**-52, "float32": 2.0**-23}
# SO(3) Exp of φ = 0 is the identity (rotation.h:414-423, the first-order branch: exact)
PROBE = checks.Probe("SO3", "exp", (0.0, 0.0, 0.0), checks.IDENTITY)


@pytest.fixture(scope="module")
def built():
    """The Ceres driver binary, built by its Makefile if needed."""
    proc = subprocess.run(["make", "-s", "-C", str(CERES_DIR)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        missing = [what for what, ok in (("a C++ compiler", shutil.which("g++")),
                                         ("Ceres' rotation.h", HEADER.is_file()))
                   if not ok]
        if missing:
            pytest.skip(f"the Ceres driver cannot be built here: {' and '.join(missing)} "
                        f"missing and not installable ({proc.stdout[-300:]}{proc.stderr[-300:]})")
        pytest.fail(f"make -C {CERES_DIR} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    # the build record is read when the module is imported: again, now that the binary exists
    importlib.reload(ceres_targets)
    return checks.built_drivers((NAME,))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("ceres-reference-cache")


def _reference(group, op, inputs, dtype="float64"):
    return evaluate(group, op, inputs, CONVENTION, dtype=dtype).rounded


def _call(group, op, inputs, dtype="float64"):
    with WorkerClient.for_target(NAME) as client:
        res = client.call(group, op, inputs, dtype)
    assert res.ok, res.failure
    return res.output


def _normwise_eps(got, want, dtype="float64"):
    return float(np.linalg.norm(got - want) / np.linalg.norm(want) / EPS[dtype])


# ----------------------------------------------------------------------------------------------
# The handshake, the conventions, a standard run

def test_handshake_declares_the_target_its_build_and_its_ops(built):
    with WorkerClient.for_target(NAME) as client:
        info = client.info
        assert info.name == NAME
        assert info.version == client.worker["ceres"] == "2.1.0"
        assert info.convention == CONVENTION
        assert info.convention.quaternion_order == CONVENTIONS["quaternion_order"][0]
        assert info.dtypes == DTYPES
        assert set(info.ops) == OFFERED
        assert client.worker["language"] == "c++"
        # what the report shows is what the binary says it was built with
        assert client.worker["flags"] == built[NAME].build["flags"] == FLAGS
        assert client.worker["compiler"] == built[NAME].build["compiler"]
    # every rotation.h function the catalogue has no exact op for is named, and none is served
    assert {"AngleAxisRotatePoint", "UnitQuaternionRotatePoint",
            "QuaternionToScaledRotation"} <= set(NOT_OFFERED)
    assert {("SO3", "act"), ("SO3", "inverse"), ("S3", "inverse")}.isdisjoint(OFFERED)


def test_declared_conventions_match_what_the_driver_computes(built):
    assert [str(m) for m in check_conventions(NAME)] == []


def test_standard_run_has_outputs_for_every_offered_case(built, cache):
    run_ = checks.check_standard_run(NAME, cache, OFFERED, DTYPES)
    skipped = {(c.case.group, c.case.op) for c in run_.cases if c.result.skipped}
    assert not skipped & OFFERED


# ----------------------------------------------------------------------------------------------
# The protocol

@pytest.mark.parametrize("dtype, uint, top", [("float64", np.uint64, 1023 - 29),
                                              ("float32", np.uint32, 127 - 29)])
def test_inputs_reach_the_kernel_and_outputs_leave_bit_for_bit(built, dtype, uint, top):
    """rotation.h has no pure move (no transpose, no conjugate), but its SO(3) Exp below
    θ² = 2⁻⁵² is R = I + φ^ (rotation.h:413-424): entries of φ moved, or negated (the sign bit
    flipped), and the driver's transpose moves them again. Random bit patterns of magnitude
    below 2⁻²⁸ (subnormals included), ±0 and a signalling NaN (θ² is NaN, the comparison false:
    the same branch) must come back as those bits, in both dtypes."""
    rng = np.random.default_rng(11)
    bits_per = 64 if uint is np.uint64 else 32
    mant = 52 if uint is np.uint64 else 23
    n = 8
    mantissa = rng.integers(0, 2**mant, size=(n, 3), dtype=np.uint64)
    exponent = rng.integers(0, top + 1, size=(n, 3), dtype=np.uint64)
    sign = rng.integers(0, 2, size=(n, 3), dtype=np.uint64)
    bits = ((sign << np.uint64(bits_per - 1)) | (exponent << np.uint64(mant)) | mantissa)
    bits = bits.astype(uint)
    snan = 0x7FF0000000000001 if uint is np.uint64 else 0x7F800001
    sign_bit = uint(1) << uint(bits_per - 1)
    bits[0] = [1, 0, sign_bit]  # the smallest subnormal, +0, -0
    bits[1] = [snan, 5, 0]
    out = _call("SO3", "exp", [bits.view(dtype)], dtype).view(uint)
    one = np.array(1.0, dtype=dtype).view(uint)
    x, y, z = bits[:, 0], bits[:, 1], bits[:, 2]
    want = np.stack([np.full(n, one), z ^ sign_bit, y,
                     z, np.full(n, one), x ^ sign_bit,
                     y ^ sign_bit, x, np.full(n, one)], axis=1)
    assert np.array_equal(out, want)


def test_malformed_calls_get_errors_and_the_driver_keeps_serving(built):
    checks.check_malformed_calls(built[NAME].path, ("SO3", "inverse", 9,
                                                    "does not offer SO3.inverse"),
                                 id_says="'id' must be an integer",
                                 ping_says="unknown message type 'ping'", probe=PROBE)


@pytest.mark.parametrize("data, says", [
    *checks.NOT_FRAMES,
    (frame(b'{"type": "\xff", "nbytes": 0}'), "invalid UTF-8"),
    (b"LVWP\x10\x00", "stream ended inside a message"),
])
def test_a_stream_that_is_not_frames_gets_a_fatal_message_and_exit_status_3(built, data, says):
    checks.check_not_frames_are_fatal({NAME: built[NAME].path}, data, says)


def test_unknown_header_fields_are_ignored_and_end_of_input_is_a_clean_exit(built):
    checks.check_unknown_fields_and_end_of_input(
        built[NAME].path, probe=PROBE, **checks.ODD_FIELDS)


def test_command_line_build_info_and_usage(built):
    info = subprocess.run([str(built[NAME].path), "--build-info"], capture_output=True,
                          text=True, check=True, timeout=30)
    assert json.loads(info.stdout) == {"compiler": built[NAME].build["compiler"],
                                       "flags": FLAGS, "ceres": "2.1.0"}
    usage = subprocess.run([str(built[NAME].path), "--frobnicate"], capture_output=True,
                           text=True, timeout=30)
    assert usage.returncode == 2 and "usage:" in usage.stderr


def test_build_is_incremental_and_its_record_is_the_binarys_own(built):
    # `make -q` exits 0 only when every target is up to date: nothing would be rebuilt
    assert subprocess.run(["make", "-q", "-C", str(CERES_DIR)], capture_output=True,
                          timeout=60).returncode == 0
    record = json.loads((built[NAME].path.parent / f"{NAME}.json").read_text())
    assert record["flags"] == built[NAME].build["flags"] == FLAGS
    assert record["ceres"] == "2.1.0"
    # `lieverify targets` reads the version from the record
    (entry,) = [e for e in listing.listing() if e["name"] == NAME]
    assert (entry["kind"], entry["version"]) == ("driver", "Ceres 2.1.0")


# ----------------------------------------------------------------------------------------------
# Conventions the driver applies: the layouts and the sign of the quaternion

def test_column_major_functions_see_the_transposed_copy_and_quaternion_to_rotation_is_row_major(
        built):
    """A rotation with no symmetry (so a transposed layout would be a different rotation):
    SO(3) Exp, Log and both quaternion conversions agree with the reference in the harness's
    row-major layout to a few eps."""
    phi = np.array([[0.3, -1.1, 0.7]])
    R = _reference("SO3", "exp", [phi])
    q = _reference("S3", "exp", [phi])
    assert _normwise_eps(_call("SO3", "exp", [phi]), R) < 4
    assert _normwise_eps(_call("SO3", "log", [R]), _reference("SO3", "log", [R])) < 4
    assert _normwise_eps(_call("SO3", "from_quaternion", [q]),
                         _reference("SO3", "from_quaternion", [q])) < 4
    assert _normwise_eps(_call("SO3", "to_quaternion", [R]),
                         _reference("SO3", "to_quaternion", [R])) < 4


def test_to_quaternion_negates_shoemakes_negative_w(built):
    """Trace < 0 and the axis' largest component negative: Shoemake's branch (rotation.h:
    340-358) makes q[1] = t/2 > 0 and w = (R(2,1) − R(1,2))·t < 0; the catalogue's quaternion
    has w ≥ 0, which the driver's negation gives (without it the output would be −q)."""
    phi = 2.5 * np.array([[-0.9, 0.3, 0.3]]) / np.sqrt(0.99)
    R = _reference("SO3", "exp", [phi])
    assert np.trace(R.reshape(3, 3)) < 0
    want = _reference("SO3", "to_quaternion", [R])
    assert want[0, 0] > 0 and want[0, 1] < 0
    got = _call("SO3", "to_quaternion", [R])
    assert _normwise_eps(got, want) < 4


# ----------------------------------------------------------------------------------------------
# The gate and the findings

# Worst inputs of S3.act (float64, medium regime) that the quick and the standard gate report:
# near half-turns about x and about z, with points of size 10².
HALF_TURNS = [
    ("0x1.a94a51d8114a5p-7,0x1.fff4e6fc3c52ap-1,0x1.e5c184725a175p-13,-0x1.dcbb739633a71p-11",
     "0x1.4bc216bc9af0fp+8,-0x1.c5ddb64ab9087p+9,-0x1.5733a86b3fda4p+5"),
    ("0x1.85513dbb3a907p-7,0x1.14a5ebae51abbp-21,-0x1.5de44db370fcdp-20,0x1.fff6bfaa9abf9p-1",
     "-0x1.186e877732bd7p+10,-0x1.25c2d02f2cf0dp+10,0x1.c165b7b2651bbp+5"),
]


def _hex_row(text):
    return np.array([[float.fromhex(v) for v in text.split(",")]])


def test_gate_fails_s3_act_in_the_medium_regime_and_passes_the_logs_near_pi_and_zero(built,
                                                                                     cache):
    """Ceres 2.1's RotationMatrixToAngleAxis goes through Shoemake's quaternion and
    QuaternionToAngleAxis's atan2 (rotation.h:366-378), so the classic trouble spots, SO(3) Log
    near π and the quaternion Log near 0, pass; S3 act (QuaternionRotatePoint) does not."""
    run_ = runner.run(NAME, budget="quick", groups=["SO3", "S3"], ops=["log", "act"],
                      dtypes=["float64"], cache_dir=cache, progress=False)
    verdict = gate.judge(run_.results, bounds.Bounds(default=4))
    failed = {(c.case.split(".")[0], c.case.split(".")[1], c.regime) for c in verdict.failures}
    passed = {(c.case.split(".")[0], c.case.split(".")[1], c.regime) for c in verdict.checks
              if c.passed and c.kind == "bound"}
    assert failed == {("S3", "act", "medium")}
    assert {("SO3", "log", r) for r in ("zero", "tiny", "small", "medium", "near_pi")} <= passed
    assert {("S3", "log", r) for r in ("zero", "subnormal", "tiny", "small", "near_pi")} <= passed


@pytest.mark.parametrize("q_hex, p_hex", HALF_TURNS)
def test_finding_quaternion_rotate_point_normalises_a_unit_quaternion_off_the_sphere(built, q_hex,
                                                                                     p_hex):
    """QuaternionRotatePoint (rotation.h:539-556) scales q by 1/sqrt(|q|²) before the unit
    formula p + 2w(v × p) + 2v × (v × p) (lines 517-537). For these q, unit to 0.1 eps, the
    float sum |q|² rounds to 1 − 2⁻⁵³, the scale to 1 + 2⁻⁵², and the scaled q is 2 eps off
    the unit sphere; near a half-turn the formula's 2v × (v × p) ≈ −2|v|²p turns that into an
    error of about 4 eps · |p|: more than 4 eps normwise, against the reference R(q/|q|) p."""
    q, p = _hex_row(q_hex), _hex_row(p_hex)
    exact = [Fraction(v) for v in q[0]]
    tenth = Fraction(1, 10 * 2**52)  # eps / 10
    assert abs(sum(v * v for v in exact) - 1) < tenth
    # rotation.h:544-553 in IEEE double arithmetic (Python floats), each step rounded
    s = q[0, 0] * q[0, 0] + q[0, 1] * q[0, 1] + q[0, 2] * q[0, 2] + q[0, 3] * q[0, 3]
    scale = 1.0 / np.sqrt(s)
    assert (s, scale) == (1 - 2.0**-53, 1 + 2.0**-52)
    unit = [Fraction(scale * v) for v in q[0]]
    assert abs(sum(v * v for v in unit) - 1 - Fraction(2, 2**52)) < tenth
    want = _reference("S3", "act", [q, p])
    assert _normwise_eps(_call("S3", "act", [q, p]), want) > 4.5


# ----------------------------------------------------------------------------------------------
# Reproducers

@pytest.mark.parametrize("group, op", sorted(OFFERED))
def test_snippet_has_one_exact_literal_per_input_value(group, op):
    sizes = catalogue.input_sizes(group, op, CONVENTION)
    values = [[(k + 1) * 2.0**-1074 * (-1) ** j + j for j in range(s)]
              for k, s in enumerate(sizes)]
    source = snippet(NAME, group, op, "float64", [[v.hex() for v in vs] for vs in values])
    assert f"g++ {FLAGS} repro.cpp -o repro {LIBS}" in source
    assert "#include <ceres/rotation.h>" in source and "using T = double;" in source
    for vs in values:
        assert ", ".join(v.hex() for v in vs) in source
    with pytest.raises(KeyError, match="does not offer SO3.inverse"):
        snippet(NAME, "SO3", "inverse", "float64", [["0x0.0p+0"] * 9])
    with pytest.raises(KeyError, match="not a Ceres driver target"):
        snippet("eigen-O2", group, op, "float64", [])
    with pytest.raises(ValueError, match="takes"):
        snippet(NAME, group, op, "float64", [])


def test_snippets_reproduce_the_drivers_outputs_bit_for_bit(built, tmp_path):
    """The reproducers of the S3 act finding, of SO(3) Log near π in float32 and of SO(3) Exp
    in its first-order branch, compiled with the driver's flags and run, print what the driver
    returned, bit for bit."""
    axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
    near_pi = _reference("SO3", "exp", [(np.pi - 1e-3) * axis[None, :]], "float32")
    cases = {
        "s3_act": ("S3", "act", "float64", [_hex_row(h) for h in HALF_TURNS[0]]),
        "so3_log_f32": ("SO3", "log", "float32", [near_pi]),
        "so3_exp": ("SO3", "exp", "float64", [np.array([[1e-9, -2e-9, 3e-9]])]),
    }
    for stem, (group, op, dtype, inputs) in cases.items():
        got = _call(group, op, inputs, dtype)[0]
        source = snippet(NAME, group, op, dtype, [[float(v).hex() for v in a[0]] for a in inputs])
        (tmp_path / f"{stem}.cpp").write_text(source)
        subprocess.run(["g++", *FLAGS.split(), f"{stem}.cpp", "-o", stem, *LIBS.split()],
                       cwd=tmp_path, check=True, timeout=300)
        printed = subprocess.run([str(tmp_path / stem)], capture_output=True, text=True,
                                 check=True, timeout=30).stdout.split()
        assert len(printed) == got.size, stem
        assert np.array([float.fromhex(s) for s in printed], dtype=dtype).tobytes() == \
            got.tobytes(), stem
