"""SO(3): R = exp(φ^), its Jacobians and what its Log needs, derived by power reduction.

Tangent: the rotation vector φ, θ = ‖φ‖. With Φ = φ^ (Φ³ = −θ²Φ, ``reduction``), every op is
f(Φ) = a I + b Φ + c Φ² for a generating function f read off the exponential series:

    exp     f = Σ xⁿ/n!             R = I + A Φ + B Φ²       = cos θ I + A Φ + B φφᵀ
    jl      f = Σ xⁿ/(n+1)!         J_l = V = I + B Φ + C Φ² = A I + B Φ + C φφᵀ
    jr      f(−x)                   J_r = J_l(−φ) = I + B Φᵀ + C Φ²
    jl_inv  f = Σ (−1)ⁿBₙxⁿ/n!      J_l⁻¹ = I − Φ/2 + D Φ²   = E I − Φ/2 + D φφᵀ
    jr_inv  f(−x)                   J_r⁻¹ = I + Φ/2 + D Φ²

(the φφᵀ forms use Φ² = φφᵀ − θ² I, so the I coefficient is a − θ² c).

Structural matrices: ``Phi`` = φ^, ``PhiT`` = Φᵀ = −Φ, ``phiphiT`` = φφᵀ; for the Log
``R_minus_RT`` = R − Rᵀ and ``R_plus_RT`` = R + Rᵀ.
Coefficients: A, B, C, D, cos, E, log_R, near_pi_sym, near_pi_I (``coefficients``).

Log (``LOG``): R − Rᵀ = 2A Φ gives Φ = log_R (R − Rᵀ) with log_R = θ/(2 sin θ), cos θ =
(tr R − 1)/2 (``trace_of_exp``). Near π, sin θ → 0 and the axis comes from the symmetric part:
R + Rᵀ = 2 cos θ I + 2B φφᵀ and φφᵀ = θ² uuᵀ give uuᵀ = (R + Rᵀ − 2 cos θ I)/(2(1 − cos θ)) =
near_pi_sym (R + Rᵀ) + near_pi_I I (``near_pi_axis``).
"""

from __future__ import annotations

import sympy as sp

from reference.symbolic import reduction as r
from reference.symbolic.forms import Form, Term

GROUP = "SO3"
HALF = sp.Rational(1, 2)

EXP = ("1", "A", "B")
JL = ("1", "B", "C")
JL_INV = ("1", -HALF, "D")


def _f(parts, phi="Phi"):
    return r.skew_form(tuple(sp.Integer(1) if p == "1" else p for p in parts), phi)


def _outer(i_coef, phi_coef, outer_coef) -> Form:
    phi = Term(phi_coef, ("Phi",))
    return Form((Term(i_coef), phi, Term(outer_coef, ("phiphiT",))))


def _jr(parts) -> Form:
    """f(−Φ): odd powers of Φ become powers of Φᵀ = −Φ (keeps names positive)."""
    a, b, c = (sp.Integer(1) if p == "1" else p for p in parts)
    terms = [Term(a)]
    terms.append(Term(-b, ("Phi",)) if not isinstance(b, str) else Term(b, ("PhiT",)))
    terms.append(Term(c, ("Phi", "Phi")))
    return Form(tuple(terms))


FORMS: dict[str, Form] = {
    "exp": _f(EXP),
    "exp_outer": _outer("cos", "A", "B"),
    "jl": _f(JL),
    "jl_outer": _outer("A", "B", "C"),
    "jr": _jr(JL),
    "jl_inv": _f(JL_INV),
    "jl_inv_outer": _outer("E", -HALF, "D"),
    "jr_inv": _jr(JL_INV),
}

LOG: dict[str, Form] = {
    "phi": Form((Term("log_R", ("R_minus_RT",)),)),
    "uuT": Form((Term("near_pi_sym", ("R_plus_RT",)), Term("near_pi_I"))),
}
"""Φ = log_R (R − Rᵀ) away from θ = π; uuᵀ (so u up to sign) near π."""


def trace_of_exp() -> sp.Expr:
    """tr R from the derived R = I + AΦ + BΦ² (tr Φ = 0, tr Φ² = −2θ²): 1 + 2 cos θ."""
    a, _, c = r.skew3_parts(r.EXP.closed)
    return sp.simplify(3 * a - 2 * r.THETA**2 * c)


def near_pi_axis() -> tuple[sp.Expr, sp.Expr]:
    """(k, m) with uuᵀ = k (R + Rᵀ) + m I, solved from R + Rᵀ = 2a I + 2c Φ² (derived a, c)."""
    a, _, c = r.skew3_parts(r.EXP.closed)
    t2 = r.THETA**2
    # R + Rᵀ = 2a I + 2c (φφᵀ − θ² I) = 2(a − θ²c) I + 2cθ² uuᵀ
    k = 1 / (2 * c * t2)
    m = -(a - t2 * c) / (c * t2)
    return sp.simplify(k), sp.simplify(m)


def derived_parts() -> list[r.Derived]:
    """Every coefficient of FORMS and LOG, as derived, with the name the Form uses."""
    ex, jl, jli = (r.skew3_parts(g.closed) for g in (r.EXP, r.JL, r.JL_INV))
    t2 = r.THETA**2
    out = []
    out += r.parts_of(GROUP, "exp", r.SKEW3_WORDS, ex, (1, "A", "B"))
    out += r.parts_of(GROUP, "exp_outer", ("I",), (ex[0] - t2 * ex[2],), ("cos",))
    out += r.parts_of(GROUP, "jl", r.SKEW3_WORDS, jl, (1, "B", "C"))
    out += r.parts_of(GROUP, "jl_outer", ("I",), (jl[0] - t2 * jl[2],), ("A",))
    jr = r.skew3_parts(r.JL.reflected("jr").closed)
    out += r.parts_of(GROUP, "jr", ("I", "Φᵀ", "Φ²"), (jr[0], -jr[1], jr[2]), (1, "B", "C"))
    out += r.parts_of(GROUP, "jl_inv", r.SKEW3_WORDS, jli, (1, -HALF, "D"))
    out += r.parts_of(GROUP, "jl_inv_outer", ("I",), (jli[0] - t2 * jli[2],), ("E",))
    jri = r.skew3_parts(r.JL_INV.reflected("jr_inv").closed)
    out += r.parts_of(GROUP, "jr_inv", r.SKEW3_WORDS, jri, (1, HALF, "D"))
    out += r.parts_of(GROUP, "log", ("R − Rᵀ",), (1 / (2 * ex[1]),), ("log_R",))
    k, m = near_pi_axis()
    out += r.parts_of(GROUP, "near_pi", ("R + Rᵀ", "I"), (k, m), ("near_pi_sym", "near_pi_I"))
    return out
