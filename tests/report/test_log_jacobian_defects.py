"""Defects of J⁻¹(Log X) (``jl_inv_log``, ``jr_inv_log``): grouped with the Log and with the
Jacobians, and measured along the direction of the element's reference Log."""

from __future__ import annotations

import math

import numpy as np

from reference.conventions import NOTE, Convention
from reference.precise import evaluate
from verify.report import defects


def _finding(group, op, x, regime="medium", dtype="float64"):
    return {"target": "t", "case": f"{group}.{op}.{dtype}", "group": group, "op": op,
            "dtype": dtype, "regime": regime, "class": "wrong answer", "points": 1, "of": 10,
            "reproducer": {"input": [[float(v).hex() for v in x]]}}


def test_families_meet_the_log_and_the_jacobians():
    fs = [{"target": "t", "case": f"SO3.{op}.float64", "group": "SO3", "op": op,
           "dtype": "float64", "regime": "small", "class": "wrong answer", "points": 1, "of": 9}
          for op in ("log", "jr_inv_log", "jl")]
    # log and jl share no code path; J⁻¹(Log X) runs both, so the three are one defect
    assert sorted(map(sorted, defects.group_findings(fs))) == [[0, 1, 2]]
    assert sorted(map(sorted, defects.group_findings([fs[0], fs[2]]))) == [[0], [1]]


def test_direction_is_the_exp_of_the_reference_log_scaled():
    conv = Convention(tangent_order="rho_phi")
    tau = np.array([[0.5, -2.0, 3.0, 0.3, -0.4, 1.1]])  # [ρ, φ]
    x = evaluate("SE3", "exp", [tau], conv).rounded[0]
    log = evaluate("SE3", "log", [x[None, :]], conv)
    phi = (log.hi + log.lo)[0, 3:]
    for op in ("jl_inv_log", "jr_inv_log"):
        d = defects.direction(_finding("SE3", op, x), conv)
        assert d is not None and d.op == op
        assert math.isclose(d.theta0, float(np.linalg.norm(phi)), rel_tol=1e-15)
        assert d.max_theta == math.pi  # principal angles only, as for log
        (got,) = d.inputs([0.25])
        t = (log.hi + log.lo).copy()
        t[0, 3:] = 0.25 * phi / np.linalg.norm(phi)
        want = evaluate("SE3", "exp", [t], conv).rounded
        assert np.array_equal(got, want)


def test_the_log_of_an_element_input_is_taken_only_for_log_ops():
    x = np.eye(3).ravel()
    assert defects.element_log(_finding("SO3", "adjoint", x), NOTE) is None
    got = defects.element_log(_finding("SO3", "jr_inv_log", x), NOTE)
    assert np.array_equal(got, np.zeros(3))
    assert defects.direction(_finding("SO3", "jr_inv_log", x), NOTE) is None  # θ = 0: none


def test_coefficients_are_the_logs_and_the_jacobian_inverses():
    for group in ("SO3", "SE3", "SE2"):
        for op in ("jl_inv_log", "jr_inv_log"):
            both = set(defects.COEFFICIENTS[(group, "log")]) | set(
                defects.COEFFICIENTS[(group, op.removesuffix("_log"))])
            assert set(defects.COEFFICIENTS[(group, op)]) == both, (group, op)
