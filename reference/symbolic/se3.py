"""SE(3): exp with V, log with V⁻¹, and the 6×6 Jacobians with the Q block, tangent [φ, ρ].

Algebra ξ^ = [[Φ, ρ], [0, 0]], Φ = φ^, P = ρ^, θ = ‖φ‖. In [φ, ρ] order
ad(ξ) = [[Φ, 0], [P, Φ]], and powers of a block-triangular matrix give

    exp:   R = exp(Φ),  t = V ρ,  V = Σ Φⁿ/(n+1)! = J_l(φ) (SO(3)'s),  log: ρ = V⁻¹ t
    J_l = Σ adⁿ/(n+1)! = [[J, 0], [Q, J]],   Q = Σ_{i,j} Φ^i P Φ^j/(i+j+2)!
    J_r = J_l(−ξ)      = [[J_r, 0], [Q(−φ, −ρ), J_r]]
    J_l⁻¹ = [[J⁻¹, 0], [−J⁻¹ Q J⁻¹, J⁻¹]]   (and J_r⁻¹ likewise)

Q is the divided difference of J_l's generating function g(x) = Σ xⁿ/(n+1)! between left and
right multiplication by Φ (``reduction.two_sided_parts``), reduced with Φ³ = −θ²Φ on both sides
and Φ²PΦ² = −θ²(Φ²P + PΦ²) − θ⁴P (``reduction.phi2_p_phi2_identity``). The eight remaining
word coefficients take four distinct values (proved in ``derive``):

    Q = Q00 P + C (ΦP + PΦ) + Q11 (ΦPΦ + Φ²P + PΦ²) + Q21 (Φ²PΦ + ΦPΦ²)

This is not Barfoot's grouping (the words are linearly dependent: ΦPΦ = −(φ·ρ)Φ), but the same
matrix; the tests compare both.

Structural matrices: ``Phi`` = φ^, ``Rho`` = ρ^, ``PhiT`` = Φᵀ = −Φ, ``RhoT`` = Pᵀ = −P (the
right Jacobians: Q(−φ, −ρ) keeps every coefficient name positive), ``phiphiT`` = φφᵀ.
Coefficients: A, B, C, D, E, cos and Q00, Q11, Q21. Blocks: ``TANGENT_BLOCKS`` = (3, 3).
"""

from __future__ import annotations

import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic import reduction as r
from reference.symbolic import so3
from reference.symbolic.forms import BlockForm, Form, Product, Term

GROUP = "SE3"
TANGENT_BLOCKS = (3, 3)

Q_NAMES: dict[tuple[int, int], str] = {
    (0, 0): "Q00", (1, 0): "C", (0, 1): "C", (1, 1): "Q11", (2, 0): "Q11", (0, 2): "Q11",
    (2, 1): "Q21", (1, 2): "Q21",
}
"""The name used for the coefficient of Φ^a P Φ^b (Φ²PΦ² folded away)."""


def q_form(phi: str = "Phi", rho: str = "Rho") -> Form:
    return Form(tuple(Term(name, (phi,) * a + (rho,) + (phi,) * b)
                      for (a, b), name in Q_NAMES.items()))


Q = q_form()
Q_R = q_form("PhiT", "RhoT")
J, JR, J_INV, JR_INV = (so3.FORMS[k] for k in ("jl", "jr", "jl_inv", "jr_inv"))
MINUS = sp.Integer(-1)

FORMS: dict[str, Form | BlockForm] = {
    "exp": so3.FORMS["exp"],
    "V": J,
    "V_inv": J_INV,
    "jl": BlockForm(((J, None), (Q, J))),
    "jr": BlockForm(((JR, None), (Q_R, JR))),
    "jl_inv": BlockForm(((J_INV, None), (Product((J_INV, Q, J_INV), MINUS), J_INV))),
    "jr_inv": BlockForm(((JR_INV, None), (Product((JR_INV, Q_R, JR_INV), MINUS), JR_INV))),
}

LOG: dict[str, Form] = {**so3.LOG, "rho": Form((Term(sp.Integer(1), ("V_inv", "t")),))}
"""SO(3)'s Log for φ, then ρ = V⁻¹ t (``V_inv`` evaluated from FORMS["V_inv"])."""


def derived_parts() -> list[r.Derived]:
    parts = co.se3_q_parts()
    words = tuple(f"Φ^{a} P Φ^{b}" for a, b in Q_NAMES)
    return r.parts_of(GROUP, "Q", words, tuple(parts[ab] for ab in Q_NAMES),
                      tuple(Q_NAMES.values()))
