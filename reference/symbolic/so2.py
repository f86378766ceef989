"""SO(2): R = exp(θJ) with θ signed, J = [[0, −1], [1, 0]], J² = −I.

The structural matrix ``Phi`` = θJ carries the sign of θ, so every coefficient is an even
function of θ (evaluate them at |θ|). Φ² = −θ² I reduces f(Φ) to Re f(iθ) I + (Im f(iθ)/θ) Φ
(``reduction.skew2_parts``); for f = eˣ:

    R = cos θ I + A Φ         (cos θ I + sin θ J)

SO(2) is abelian: ad = 0, so J_l = J_r = J_l⁻¹ = J_r⁻¹ = 1 (a 1×1 form: evaluate with a 1×1
identity). Log: θ = atan2(R₁₀, R₀₀).
"""

from __future__ import annotations

import sympy as sp

from reference.symbolic import reduction as r
from reference.symbolic.forms import Form, Term

GROUP = "SO2"
ONE = Form((Term(sp.Integer(1)),))

FORMS: dict[str, Form] = {
    "exp": r.skew_form(("cos", "A")),
    "jl": ONE,
    "jr": ONE,
    "jl_inv": ONE,
    "jr_inv": ONE,
}


def derived_parts() -> list[r.Derived]:
    return r.parts_of(GROUP, "exp", r.SKEW2_WORDS, r.skew2_parts(r.EXP.closed), ("cos", "A"))
