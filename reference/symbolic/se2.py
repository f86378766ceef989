"""SE(2): exp, V, V⁻¹ and the 3×3 Jacobians, θ signed, tangent [θ, ρ] (the note's order).

Algebra ξ^ = [[Φ, ρ], [0, 0]] with ``Phi`` = θJ (J² = −I, so Φ² = −θ² I and every coefficient
is even in θ). ad(ξ) = [[0, 0], [−Jρ, Φ]] in [θ, ρ] order. Block-triangular powers give

    exp:  R = f(Φ), t = V ρ,  V = Σ Φⁿ/(n+1)! = A I + B Φ,  V⁻¹ = E I − Φ/2
    J_l = Σ adⁿ/(n+1)! = [[1, 0], [−(B I + C Φ) Jρ, V]]   (h(Φ) = Σ Φⁿ/(n+2)! = B I + C Φ)
    J_r = J_l(−ξ)      = [[1, 0], [(B I + C Φᵀ) Jρ, A I + B Φᵀ]]
    J_l⁻¹ = [[1, 0], [V⁻¹ h(Φ) Jρ, V⁻¹]],  J_r⁻¹ = [[1, 0], [−V_r⁻¹ h(Φᵀ) Jρ, V_r⁻¹]]

Structural matrices: ``Phi`` = θJ (2×2), ``PhiT`` = Φᵀ, ``Jrho`` = Jρ = [−ρ_y, ρ_x]ᵀ (2×1).
Blocks: ``TANGENT_BLOCKS`` = (1, 2); a 1×1 block is evaluated with a 1×1 identity.
Log: θ = atan2(R₁₀, R₀₀), ρ = V⁻¹ t.
"""

from __future__ import annotations

import sympy as sp

from reference.symbolic import reduction as r
from reference.symbolic.forms import BlockForm, Form, Product, Term

GROUP = "SE2"
TANGENT_BLOCKS = (1, 2)
HALF = sp.Rational(1, 2)
ONE = Form((Term(sp.Integer(1)),))
JRHO = Form((Term(sp.Integer(1), ("Jrho",)),))

V = r.skew_form(("A", "B"))
V_INV = r.skew_form(("E", -HALF))
V_R = r.skew_form(("A", "B"), "PhiT")
V_INV_R = r.skew_form(("E", HALF))
H_L = r.skew_form(("B", "C"))
H_R = r.skew_form(("B", "C"), "PhiT")

FORMS: dict[str, Form | BlockForm] = {
    "exp": r.skew_form(("cos", "A")),
    "V": V,
    "V_inv": V_INV,
    "jl": BlockForm(((ONE, None), (Product((H_L, JRHO), sp.Integer(-1)), V))),
    "jr": BlockForm(((ONE, None), (r.skew_form(("B", "C"), "PhiT", ("Jrho",)), V_R))),
    "jl_inv": BlockForm(((ONE, None), (Product((V_INV, H_L, JRHO)), V_INV))),
    "jr_inv": BlockForm(((ONE, None), (Product((V_INV_R, H_R, JRHO), sp.Integer(-1)), V_INV_R))),
}


def derived_parts() -> list[r.Derived]:
    W = r.SKEW2_WORDS
    out = r.parts_of(GROUP, "exp", W, r.skew2_parts(r.EXP.closed), ("cos", "A"))
    out += r.parts_of(GROUP, "V", W, r.skew2_parts(r.JL.closed), ("A", "B"))
    out += r.parts_of(GROUP, "V_inv", W, r.skew2_parts(r.JL_INV.closed), ("E", -HALF))
    out += r.parts_of(GROUP, "h", W, r.skew2_parts(r.H.closed), ("B", "C"))
    a, b = r.skew2_parts(r.JL_INV.reflected("jr_inv").closed)
    out += r.parts_of(GROUP, "V_inv_r", W, (a, b), ("E", HALF))
    return out
