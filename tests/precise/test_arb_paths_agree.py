"""The derived closed forms (reference.symbolic FORMS, series near 0) and the definitions
(expm of the algebra matrix, Σ adⁿ/(n+1)!, certified inverses) are two independent Arb paths
to the same exact value: their balls must overlap, at every regime."""

from __future__ import annotations

import importlib
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.conventions import NOTE
from reference.precise import GROUP_MODULES, ball
from reference.precise.layout import Context

ANGLE = st.one_of(
    st.sampled_from([0.0, 5e-324, 1e-300, 2.0**-6, math.pi, 2 * math.pi,
                     math.nextafter(math.pi, 4)]),
    st.floats(-30, 1).map(lambda e: 10.0**e),
    st.floats(0, 7),
)
UNIT = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
    lambda v: sum(x * x for x in v) > 1e-6)
RHO = st.lists(st.floats(-10, 10), min_size=3, max_size=3)
LAMBDA = st.one_of(st.sampled_from([0.0, 1e-12, 2.0**-6, -(2.0**-6)]), st.floats(-25, 25))
CONVENTIONS = [NOTE, NOTE.with_(tangent_order="rho_phi"), NOTE.with_(sim3_matrix="sR_t_1")]
GROUPS = ["SO2", "SE2", "SO3", "S3", "SE3", "Sim3"]


def tangent(group: str, theta: float, axis, rho, lam: float = 0.7) -> list[float]:
    n = math.sqrt(sum(x * x for x in axis))
    phi = [theta * x / n for x in axis]
    return {
        "SO2": [theta], "SE2": [theta, rho[0], rho[1]], "SO3": phi, "S3": phi,
        "SE3": phi + list(rho), "Sim3": phi + list(rho) + [lam],
    }[group]


def agree(group: str, op: str, tau: list[float], conv) -> None:
    module = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}")
    cx = Context(conv, "float64")
    with ball.working_precision(256):
        args = [[ball.exact(x) for x in tau]]
        got, _ = module.OPS[op](args, cx)
        ref, _ = module.GENERIC[op](args, cx)
    for k, (a, b) in enumerate(zip(got, ref)):
        assert a.overlaps(b), (group, op, tau, k, a, b)
        # the closed form is tight (at 256 bits, even beside the pole at 2π: at θ = fl(2π),
        # J⁻¹ ~ 1e16, and SE(3)'s J⁻¹QJ⁻¹ cancels ~155 bits), so overlapping is a real check
        assert float(a.rad()) <= 1e-20 * max(1.0, abs(float(a))), (group, op, tau, k, a)


@settings(max_examples=40, deadline=None)
@given(group=st.sampled_from(GROUPS), theta=ANGLE, axis=UNIT, rho=RHO, lam=LAMBDA,
       conv=st.sampled_from(CONVENTIONS), data=st.data())
def test_closed_forms_agree_with_definitions(group, theta, axis, rho, lam, conv, data):
    module = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}")
    op = data.draw(st.sampled_from(sorted(module.GENERIC)))
    tau = tangent(group, theta, axis, rho, lam)
    if conv.tangent_order == "rho_phi" and group in ("SE2", "SE3", "Sim3"):
        k = 1 if group == "SE2" else 3
        tau = tau[3:6] + tau[:3] + tau[6:] if group == "Sim3" else tau[k:] + tau[:k]
    agree(group, op, tau, conv)


def test_every_regime_of_the_series_switch():
    """Just below, at and above the series/closed-form switch 2⁻⁶, and at exact zero."""
    for theta in (0.0, math.nextafter(2.0**-6, 0), 2.0**-6, math.nextafter(2.0**-6, 1)):
        for group in GROUPS:
            module = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}")
            for op in module.GENERIC:
                agree(group, op, tangent(group, theta, [0.6, -0.8, 0.0], [1.0, 2.0, -3.0]),
                      NOTE)


def test_generic_and_closed_forms_cover_the_same_ops():
    for group in GROUPS:
        module = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}")
        assert set(module.GENERIC) <= set(module.OPS)
        assert np.all([callable(f) for f in module.OPS.values()])


def test_compiled_forms_and_the_matrix_evaluation_agree():
    """``fused`` (one compiled program per form) and ``formeval`` (matrices and their products)
    evaluate the same derived form in another order: overlapping tight balls, on both sides of
    the series switch."""
    from reference.precise import s3, so3

    with ball.working_precision(128):
        for theta in (0.0, 1e-300, 1e-8, 2.0**-7, math.nextafter(2.0**-6, 1), 0.3, 3.0,
                      math.nextafter(math.pi, 0), 6.0):
            phi = [ball.exact(theta * c) for c in (0.6, -0.8, 0.0)]
            for key in so3._FORMS:
                for a, b in zip(so3.closed_entries(key, phi), la_flat(so3.matrix_form(key, phi))):
                    assert a.overlaps(b)
                    assert float(a.rad()) <= 1e-30 * max(1.0, abs(float(a))), (key, theta, a)
            for a, b in zip(s3.exp_quaternion(phi), s3.matrix_exp_quaternion(phi)):
                assert a.overlaps(b) and float(a.rad()) <= 1e-30, (theta, a)


def la_flat(m):
    from reference.precise import linalg

    return linalg.flat(m)


def test_a_fused_form_needs_its_structural_matrices():
    import pytest

    from reference.precise import fused
    from reference.symbolic.forms import Form, Term

    with pytest.raises(ValueError, match="R_minus_RT"):
        fused.program(Form((Term("log_R", ("R_minus_RT",)),)))
