"""The reference's C kernel against its Python path: the same certified values, bit for bit.

``reference.precise.native`` runs the closed forms of some ops on Arb balls in C; every other
test of the reference (against expm, against mpmath to 40 digits, the certification tests)
runs through it too where it is built. Here: on the standard corpus's inputs and on the
points where the path's choices change (θ = 0, subnormal θ, the series' edge 2⁻⁶, near π and
2π, large θ) both paths give the same rounded value of every component, the same status and
precision, enclosures that overlap and the same decimals; a kernel with one wrong instruction
is caught by the same comparison; bad tapes and buffers are refused by name.

``make test`` builds the kernel (``make native``); under CI a missing kernel fails here rather
than leaving the comparison unrun.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.conventions import NOTE, Convention
from reference.precise import evaluate, native
from verify.sampling.inputs import sample
from verify.sampling.sampleset import Case

if not native.available():
    if os.environ.get("CI") and os.environ.get("LIEVERIFY_NATIVE", "1") != "0":
        pytest.fail("the reference's C kernel is not built (make native)", pytrace=False)
    pytest.skip("the reference's C kernel is not built (make native) or is turned off",
                allow_module_level=True)

R_MAX = 2.0**-6
COVERED = sorted(native.COVERED)
CONVENTIONS = {
    "S3": [NOTE, Convention(quaternion_order="xyzw")],
    "SE3": [NOTE, Convention(tangent_order="rho_phi"), Convention(rotation_form="quaternion"),
            Convention(rotation_form="quaternion", quaternion_order="xyzw",
                       tangent_order="rho_phi")],
}


def _edges() -> np.ndarray:
    """Tangents where the kernel's choices change: θ = 0, subnormal, the series' edge, π, past
    π, large θ."""
    u = np.array([0.48, -0.6, 0.64])  # a unit vector, exactly representable components' ratio
    thetas = [0.0, 5e-324, 1e-310, 1e-160, 1e-20, 1e-8,
              math.nextafter(R_MAX, 0), R_MAX, math.nextafter(R_MAX, 1), 0.02,
              math.nextafter(math.pi, 0), math.pi, math.nextafter(math.pi, 4), 3.0,
              6.0, 10.0, 1e3]
    # (not 2π itself: the inverse Jacobians' pole, uncertified after 4096 bits on both paths,
    # a minute of the Python path's time for nothing the kernel does differently)
    rows = [t * u for t in thetas] + [[t, 0.0, 0.0] for t in thetas] + [[0.0, -t, 0.0]
                                                                       for t in thetas]
    return np.array(rows, dtype=np.float64)


def _edge_inputs(group: str) -> np.ndarray:
    """``_edges`` as tangents of ``group``: SE(3)'s with ρ = 0, a subnormal ρ and a generic ρ."""
    phi = _edges()
    if group != "SE3":
        return phi
    rhos = [np.zeros(3), np.array([5e-324, 0.0, -1e-300]), np.array([0.3, -1.7, 2.5])]
    return np.concatenate([np.hstack([phi, np.tile(r, (len(phi), 1))]) for r in rhos])


def _bits(x: np.ndarray) -> np.ndarray:
    return x.view(np.uint64 if x.dtype == np.float64 else np.uint32)


def differences(group: str, op: str, inputs, conv: Convention, dtype: str, **kw) -> list[str]:
    """Where the C kernel and the Python path disagree (nothing, when they agree)."""
    a = evaluate(group, op, inputs, conv, dtype=dtype, **kw)
    b = evaluate(group, op, inputs, conv, dtype=dtype, native=False, **kw)
    out = []
    if not np.array_equal(a.status, b.status):
        out.append(f"status differs at {np.flatnonzero(a.status != b.status)[:5]}")
    certified = (a.status == 0) & (b.status == 0)
    same = _bits(a.rounded) == _bits(b.rounded)
    if not same[certified].all():
        rows = np.flatnonzero(~same.all(axis=1) & certified)
        out.append(f"rounded differs at points {rows[:5]}: {a.rounded[rows[0]]} against "
                   f"{b.rounded[rows[0]]}")
    if not np.array_equal(a.branch_cut, b.branch_cut):
        out.append("branch_cut differs")
    gap = np.abs((a.hi - b.hi) + (a.lo - b.lo))
    apart = ~(gap <= a.radius + b.radius) & certified[:, None]
    if apart.any():
        out.append(f"enclosures apart at points {np.flatnonzero(apart.any(axis=1))[:5]}")
    if kw.get("decimal_digits"):
        if a.decimal != b.decimal:
            out.append("decimals differ")
    return out


def _cases():
    return [(g, o, c, d) for g, o in COVERED for c in CONVENTIONS.get(g, [NOTE])
            for d in ("float64", "float32")]


@pytest.mark.parametrize("group,op,conv,dtype", _cases(),
                         ids=lambda v: v.key() if isinstance(v, Convention) else str(v))
def test_the_kernel_gives_the_python_paths_values_on_the_sampled_points(group, op, conv,
                                                                        dtype):
    s = sample(Case(group, op, dtype, conv), 600 if group == "SE3" else 1500, 7)
    assert differences(group, op, s.inputs, conv, dtype) == []


@pytest.mark.parametrize("group,op", COVERED)
def test_the_kernel_gives_the_python_paths_values_where_its_choices_change(group, op):
    x = _edge_inputs(group)
    assert differences(group, op, [x], NOTE, "float64") == []
    assert differences(group, op, [x.astype(np.float32)], NOTE, "float32") == []


@pytest.mark.parametrize("group,op", [("SO3", "exp"), ("S3", "exp"), ("SO3", "jl_inv"),
                                      ("SE3", "exp"), ("SE3", "jr")])
def test_the_kernel_agrees_at_higher_precisions_and_in_decimals(group, op):
    """A tight relative bound forces every point through 256 … 1024 bits (longer series, the
    series' order prepared per round), and the decimals come from the kernel's balls."""
    x = np.concatenate([_edge_inputs(group),
                        sample(Case(group, op, "float64", NOTE), 200, 3).inputs[0]])
    assert differences(group, op, [x], NOTE, "float64", rel_bound=2.0**-600,
                       decimal_digits=40) == []


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_subnormal=True), min_size=6, max_size=6),
       st.sampled_from(COVERED))
def test_the_kernel_agrees_at_any_tangent(tau, key):
    group, op = key
    x = np.array([tau[:6 if group == "SE3" else 3]], dtype=np.float64)
    assert differences(group, op, [x], NOTE, "float64") == []


def test_the_standard_corpus_is_the_same_bit_for_bit():
    """Every covered op's sample set of the standard corpus (the inputs every gate and report
    measures on), both paths."""
    from verify import truth as tr

    cases = [c for c in tr.standard_cases() if (c.group, c.op) in native.COVERED]
    assert {(c.group, c.op) for c in cases} == set(native.COVERED)
    for case in cases:
        s = sample(case, 2000, 0)
        assert differences(case.group, case.op, s.inputs, case.convention, case.dtype) == [], \
            case


def test_a_kernel_with_one_wrong_instruction_is_caught():
    """The comparison can fail: the SO(3) Exp tape with its first product turned into a sum
    gives other values, which the same check reports."""
    from reference.precise import certify
    from reference.precise.so3 import OPS

    good = native.kernel("SO3", "exp", NOTE)
    tape = native.Tape(good.tape.inputs)
    tape.__dict__.update({k: (list(v) if isinstance(v, list) else v)
                          for k, v in good.tape.__dict__.items()})
    first_mul = next(k for k, ins in enumerate(tape.body) if ins[0] == native._OPS["mul"]
                     and k > 6)
    op, dst, a, b, extra = tape.body[first_mul]
    tape.body[first_mul] = (native._OPS["add"], dst, a, b, extra)
    bad = native.Kernel("SO3.exp (wrong)", tape, np.frombuffer(good.outputs, np.int32))
    x = sample(Case("SO3", "exp", "float64", NOTE), 300, 1).inputs[0]
    wrong = certify.run(OPS["exp"], [x], len(x), 9, NOTE, dtype="float64", rel_bound=2.0**-80,
                        max_prec=4096, decimal_digits=0, kernel=bad)
    right = evaluate("SO3", "exp", [x], NOTE, native=False)
    assert (_bits(wrong.rounded) != _bits(right.rounded)).any()


def test_bad_tapes_and_buffers_are_refused_by_name():
    from reference.precise.native import _arbkernel

    k = native.kernel("SO3", "exp", NOTE)
    x = np.zeros((2, 3))
    hi, lo, rad = np.empty((2, 9)), np.empty((2, 9)), np.empty((2, 9))
    exact = np.empty((2, 9), dtype=np.uint8)
    args = [k.prologue, k.body, k.tape.slots, k.tape.constants, [], x, 3, k.outputs, 128,
            hi, lo, rad, exact, 0]
    with pytest.raises(ValueError, match="multiple of 5"):
        _arbkernel.run(*[k.prologue, k.body[:-4], *args[2:]])
    bad_slot = np.frombuffer(k.body, np.int32).copy()
    bad_slot[1] = 10_000
    with pytest.raises(ValueError, match="bad instruction 0"):
        _arbkernel.run(*[k.prologue, bad_slot.tobytes(), *args[2:]])
    with pytest.raises(ValueError, match="hi holds"):
        _arbkernel.run(*args[:9], np.empty((2, 8)), *args[10:])
    with pytest.raises(ValueError, match="precision"):
        _arbkernel.run(*args[:8], 1, *args[9:])
    with pytest.raises(ValueError, match="series index"):
        _arbkernel.run(*args)  # the tape has series, none given


def test_the_kernel_can_be_turned_off(monkeypatch):
    monkeypatch.setenv("LIEVERIFY_NATIVE", "0")
    assert native.kernel("SO3", "exp", NOTE) is None
    monkeypatch.delenv("LIEVERIFY_NATIVE")
    assert native.kernel("SO3", "exp", NOTE) is not None
    assert native.kernel("SO3", "log", NOTE) is None  # not a tape: the Python path
