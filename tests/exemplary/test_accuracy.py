"""Every op the exemplary target offers, in float64 and float32, against the certified
reference at points across regimes: normwise error in eps (verify.metrics.measure).

The aim is ≤ 2 eps everywhere. Where the implementation does not reach it the bound below is
the figure it does reach (worst over seeds 0–3 and over the CPU dispatch levels it was run
under, rounded up to the next 0.5 eps), with the reason, so that a regression past it fails.
The float32 figures are the same on every CPU: what the CPU would decide (the elementary
functions, matrix products, the Q blocks' sums of words) is evaluated in float64 and rounded
once (``verify.exemplary._wide``); they were taken on AVX2 and the x86-64-v2 baseline, with
OpenBLAS's Haswell, Sandybridge and Nehalem kernels. The float64 paths round as numpy's float64
loops and the BLAS kernel do on the CPU; their figures were set on AVX-512 and are raised to
what AVX2 and the x86-64-v2 baseline (OpenBLAS's Nehalem kernel, no FMA) reach.
"""

from __future__ import annotations

import numpy as np
import pytest
from exemplary_cases import by_regime, errors, inputs_for
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.exemplary import target

pytestmark = pytest.mark.dispatch  # make test runs these again under each lower dispatch level

AIM = 2.0

SHORTFALL: dict[tuple[str, str, str], tuple[float, str]] = {
    ("S3", "act", "float32"): (2.5, "R(q/‖q‖) then R p: two roundings of the rotation"),
    ("SE3", "jl", "float64"): (4.5, "beyond π with |ρ| ≫ 1: the Q block's four terms reach "
                               "1.5 |Q| and each carries ~1.5 eps; 4.24 over the seeds with "
                               "OpenBLAS's Nehalem kernel (x86-64-v2)"),
    ("SE3", "jl", "float32"): (2.5, "near π with |ρ| ≫ 1: the rounding of Q's coefficients; 2.0 at "
                               "the seeds, 2.2 at points test_se3_any_point samples"),
    ("SE3", "jr", "float64"): (4.5, "as jl"),
    ("SE3", "jl_inv", "float64"): (2.5, "−J⁻¹QJ⁻¹: three rounded matrix products; 2.37 with "
                                   "OpenBLAS's Nehalem kernel (x86-64-v2), whose products "
                                   "do not fuse"),
    ("SE3", "jl_inv", "float32"): (2.5, "−J⁻¹QJ⁻¹: Q and two rounded matrix products"),
    ("SE3", "jr_inv", "float64"): (2.5, "as jl_inv"),
    ("SE3", "jr_inv", "float32"): (2.5, "as jl_inv"),
    ("Sim3", "exp", "float64"): (2.5, "near π with λ = 4: uρ + W_b φ×ρ + W_c φ(φ·ρ), three rounded "
                                 "coefficients"),
    ("Sim3", "exp", "float32"): (2.5, "as in float64"),
    ("Sim3", "log", "float64"): (2.5, "near π with λ = 4: W⁻¹t at the θ the Log rounds"),
    ("Sim3", "log", "float32"): (6.0, "at the branch cut with λ = 4: ρ = W⁻¹t cancels along φ "
                                 "and inherits the rounding of θ (one ulp of θ moves the worst "
                                 "point between 1.7 and 5.6 eps) and of Wi_c (2.4 eps)"),
    ("Sim3", "jl", "float64"): (3.5, "beyond π with |ρ| ≫ 1: Q's nine words, as SE(3)"),
    ("Sim3", "jl", "float32"): (5.0, "beyond π with |ρ| ≫ 1 and λ = 4: Q's nine words cancel; "
                                "the rounding of their coefficients alone makes 3.7 eps"),
    ("Sim3", "jr", "float64"): (3.0, "as jl"),
    ("Sim3", "jr", "float32"): (2.5, "as jl"),
    ("Sim3", "jl_inv", "float64"): (3.5, "−M⁻¹QJ⁻¹: three rounded matrix products"),
    ("Sim3", "jl_inv", "float32"): (3.5, "−M⁻¹QJ⁻¹: Q and two rounded matrix products"),
    ("Sim3", "jr_inv", "float64"): (5.0, "−M⁻¹QJ⁻¹ near π with λ = −10 and |ρ| = 1e6"),
    ("Sim3", "jr_inv", "float32"): (3.0, "as jl_inv"),
    ("Sim3", "V_inv", "float32"): (2.5, "near π with λ = 4: Wi_c = 2(wBK₂ + w̄BD)/den rounds "
                                   "to 2.2 eps"),
    ("SO3", "from_axis_angle", "float64"): (3.0, "near π R ≈ 2uuᵀ − I: the entries cancel "
                                              "(−1 + 2x²) after the axis's normalisation and "
                                              "c·x² each rounded: 2.86 at the seeds"),
    # J⁻¹(Log X) composed in float64: Log's error in ρ (|ρ| ≫ 1, near π) goes through the Q
    # block of J⁻¹ and adds to J⁻¹'s own; figures over seeds 0–3 on AVX2 only, + 0.5 eps
    ("SE3", "jl_inv_log", "float64"): (3.5, "Log then J_l⁻¹ near π with |ρ| = 1e6: 3.04"),
    ("SE3", "jr_inv_log", "float64"): (3.5, "Log then J_r⁻¹ near π with |ρ| = 1e6: 2.96"),
    ("Sim3", "jl_inv_log", "float64"): (3.5, "Log then J_l⁻¹ near π with λ = 4: 3.02"),
    ("Sim3", "jr_inv_log", "float64"): (4.0, "Log then J_r⁻¹ near π with λ = 4: 3.41"),
}

TIGHTER: dict[tuple[str, str], tuple[float, str]] = {
    ("SO3", "exp"): (1.0, "sin and cos of θ + δ to 0.75 ulp and the quotients A, (sin h)/h "
                     "rounded once (verify.exemplary._trig): 0.70 eps at worst over seeds 0–3, "
                     "the same bits on every CPU"),
    ("S3", "exp"): (1.0, "as SO(3): 0.63 eps at worst"),
}
"""Ops held below the aim, both dtypes: what they reach, so that a regression shows."""

BY_EXCESS = ("rplus", "lplus", "rminus", "lminus", "interpolate", "slerp", "to_axis_angle")
"""Judged by their excess over κ, not by a normwise bound: ⊖ of nearby elements is
ill-conditioned (κ ≈ 1/‖Y ⊖ X‖), and so is the axis of a small rotation (κ ≈ 1/θ), so no
code reaches 2 eps normwise there. The quick gate holds them to 4 eps of excess in every
regime (``tests/harness/test_runner.py::test_exemplary_passes_the_quick_gate_everywhere``)."""

CASES = [(g, o, d) for (g, o) in target.ops if o not in BY_EXCESS
         for d in ("float64", "float32")]


@pytest.mark.parametrize("group,op,dtype", CASES, ids=[f"{g}.{o}-{d}" for g, o, d in CASES])
def test_error_within_bound(group, op, dtype):
    rng = np.random.default_rng(0)
    inputs, labels = inputs_for(group, op, dtype, rng)
    got = target.run(group, op, inputs, dtype)
    assert got.dtype == np.dtype(dtype), f"computed in {got.dtype}, not the input's {dtype}"
    e = errors(group, op, got, inputs, dtype)
    limit = bound(group, op, dtype)
    worst = {k: round(v, 2) for k, v in by_regime(e, labels).items() if v > limit}
    assert not worst, f"{group}.{op} {dtype}: max normwise error over {limit} eps in {worst}"


def test_shortfalls_are_real():
    """Every listed shortfall names an offered op, and exceeds the aim."""
    for (group, op, dtype), (bound, why) in SHORTFALL.items():
        assert target.offers(group, op) and dtype in target.dtypes, (group, op, dtype)
        assert bound > AIM and why


def bound(group: str, op: str, dtype: str) -> float:
    if (group, op) in TIGHTER:
        return TIGHTER[(group, op)][0]
    return SHORTFALL.get((group, op, dtype), (AIM, ""))[0]


@settings(max_examples=30)
@given(
    u=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: sum(x * x for x in v) > 1e-2),
    log_theta=st.floats(-12, float(np.log10(np.pi))),
    rho=st.tuples(*[st.floats(-1, 1)] * 3),
    log_scale=st.floats(-6, 6),
    dtype=st.sampled_from(["float64", "float32"]),
)
def test_se3_any_point(u, log_theta, rho, log_scale, dtype):
    """SE(3) exp, log and J_l at an arbitrary rotation and translation, against the reference."""
    u = np.asarray(u) / np.linalg.norm(u)
    tau = np.concatenate([10.0**log_theta * u, 10.0**log_scale * np.asarray(rho)])
    tau = tau[None, :].astype(dtype)
    x = target.run("SE3", "exp", [tau], dtype)
    for op, inputs in (("exp", [tau]), ("jl", [tau]), ("log", [x])):
        e = errors("SE3", op, target.run("SE3", op, inputs, dtype), inputs, dtype)
        assert np.nanmax(e, initial=0) <= bound("SE3", op, dtype), (op, e)
