"""Sim(3): exp/log in both matrix forms, W(θ, λ) and the 7×7 Jacobians, tangent [φ, ρ, λ].

s = e^λ in both forms. ``R_t_sinv`` (the note's): X = [[Φ, ρ], [0, −λ]], exp X = [[R, Wρ],
[0, e^−λ]] with t = Σ_{n≥1} (1/n!) Σ_{i+j=n−1} Φ^i (−λ)^j ρ, i.e. W = g(Φ) for

    g(x) = (eˣ − e^−λ)/(x + λ)          (the divided difference of exp between x and −λ)

``sR_t_1``: X = [[Φ + λI, ρ], [0, 0]], exp X = [[sR, Wρ], [0, 1]] with W = Σ (Φ+λI)^(n−1)/n! ρ,
i.e. g(x) = (e^(x+λ) − 1)/(x + λ) = e^λ · (the first g): W_sR = s W_Rt.

Reduced with Φ³ = −θ²Φ: W = W_a I + W_b Φ + W_c Φ², W⁻¹ = (1/g)(Φ) = Winv_a I + Winv_b Φ +
Winv_c Φ² (names ``sW_*``, ``sWinv_*`` for the second form). Limits (exact, tested): λ → 0 gives
SE(3)'s V = I + BΦ + CΦ² in both forms; θ → 0 gives W = ((1 − e^−λ)/λ) I (resp. (e^λ − 1)/λ);
both → I. W⁻¹ has a pole only at (θ, λ) = (2πk, 0), k ≥ 1.

Jacobians (the same in both matrix forms: they differ by a multiple of the central identity):
ad(ξ) = [[Φ, 0, 0], [P, Φ + λI, −ρ], [0, 0, 0]], so

    J_l = [[J(Φ), 0, 0], [Q, M, −Hρ], [0, 0, 1]],  M = J_l's g at Φ + λI,  H = h(Φ + λI),
    Q = Σ (Φ+λI)^i P Φ^j/(i+j+2)!  (words Φ^a P Φ^b, coefficients SQab),
    J_l⁻¹ = [[J⁻¹, 0, 0], [−M⁻¹ Q J⁻¹, M⁻¹, M⁻¹ Hρ], [0, 0, 1]],
    J_r = J_l(−ξ): Φ → Φᵀ, P → Pᵀ, ρ → −ρ, λ → −λ (coefficients with suffix ``_r``).

Keys of ``FORMS``: ``exp`` (R, both forms), ``scale`` (s = e^λ, 1×1) and ``scale_inv``,
``V``/``V_inv`` (W, W⁻¹ of ``R_t_sinv``), ``V@sR_t_1``/``V_inv@sR_t_1`` (of ``sR_t_1``: there
the linear part is s·R), ``jl``, ``jr``, ``jl_inv``, ``jr_inv``.
Structural matrices: ``Phi``, ``PhiT``, ``Rho``, ``RhoT`` as in SE(3), ``rho`` = ρ (3×1).
Blocks: ``TANGENT_BLOCKS`` = (3, 3, 1). Log: λ = −log(e^−λ) (resp. log s), φ by SO(3)'s Log,
ρ = W⁻¹ t.
"""

from __future__ import annotations

import sympy as sp

from reference.symbolic import coefficients as co
from reference.symbolic import reduction as r
from reference.symbolic import so3
from reference.symbolic.forms import BlockForm, Form, Product, Term

GROUP = "Sim3"
TANGENT_BLOCKS = (3, 3, 1)
ONE = Form((Term(sp.Integer(1)),))
RHO = Form((Term(sp.Integer(1), ("rho",)),))
MINUS = sp.Integer(-1)


def _abc(prefix: str, suffix: str = "") -> tuple[str, str, str]:
    return tuple(f"{prefix}_{x}{suffix}" for x in "abc")


def _q(suffix: str, phi: str, rho: str) -> Form:
    return Form(tuple(Term(f"SQ{a}{b}{suffix}", (phi,) * a + (rho,) + (phi,) * b)
                      for a, b in co.SIM3_Q_WORDS))


def _jacobians() -> dict[str, BlockForm]:
    J, JR, JI, JRI = (so3.FORMS[k] for k in ("jl", "jr", "jl_inv", "jr_inv"))
    M, Mi, H = (r.skew_form(_abc(p)) for p in ("M", "Mi", "H"))
    Mr, Mir = (r.skew_form(_abc(p, "_r"), "PhiT") for p in ("M", "Mi"))
    Hr_rho = r.skew_form(_abc("H", "_r"), "PhiT", ("rho",))
    Q, Qr = _q("", "Phi", "Rho"), _q("_r", "PhiT", "RhoT")
    return {
        "jl": BlockForm(((J, None, None), (Q, M, Product((H, RHO), MINUS)),
                         (None, None, ONE))),
        "jr": BlockForm(((JR, None, None), (Qr, Mr, Hr_rho), (None, None, ONE))),
        "jl_inv": BlockForm(((JI, None, None),
                             (Product((Mi, Q, JI), MINUS), Mi, Product((Mi, H, RHO))),
                             (None, None, ONE))),
        "jr_inv": BlockForm(((JRI, None, None),
                             (Product((Mir, Qr, JRI), MINUS), Mir, Product((Mir, Hr_rho), MINUS)),
                             (None, None, ONE))),
    }


FORMS: dict[str, Form | BlockForm] = {
    "exp": so3.FORMS["exp"],
    "scale": Form((Term("exp_lam"),)),
    "scale_inv": Form((Term("exp_neg_lam"),)),
    "V": r.skew_form(_abc("W")),
    "V_inv": r.skew_form(_abc("Winv")),
    "V@sR_t_1": r.skew_form(_abc("sW")),
    "V_inv@sR_t_1": r.skew_form(_abc("sWinv")),
    **_jacobians(),
}


def w_generating(matrix_form: str) -> sp.Expr:
    """g with t = g(Φ) ρ for ``R_t_sinv`` or ``sR_t_1``."""
    return co.SIM3_W_SOURCES["W" if matrix_form == "R_t_sinv" else "sW"]


def derived_parts() -> list[r.Derived]:
    out = []
    for form, key, prefix in (("R_t_sinv", "V", "W"), ("sR_t_1", "V@sR_t_1", "sW")):
        g = w_generating(form)
        out += r.parts_of(GROUP, key, r.SKEW3_WORDS, r.skew3_parts(g), _abc(prefix))
        inv_key = key.replace("V", "V_inv")
        out += r.parts_of(GROUP, inv_key, r.SKEW3_WORDS, r.skew3_parts(1 / g), _abc(prefix + "inv"))
    return out


def _tidy(expr: sp.Expr) -> sp.Expr:
    # λ-series coefficients come written with tan(θ/2); back to sin θ, cos θ
    return sp.simplify(expr.subs(sp.tan(co.THETA / 2), sp.sin(co.THETA) / (1 + sp.cos(co.THETA))))


def w_limits(key: str = "V") -> dict[str, tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """Exact limits of the (I, Φ, Φ²) coefficients of ``FORMS[key]`` (``V``, ``V_inv``,
    ``V@sR_t_1``, ``V_inv@sR_t_1``): λ → 0 (functions of θ), θ → 0 (functions of λ), and both.

    They are the constant terms of the exact series (``coefficients.series_in``/``bivariate``),
    i.e. limits, not substitutions (every closed form is 0/0 there).
    """
    names = [t.coefficient for t in FORMS[key].terms]
    return {
        "lambda->0": tuple(_tidy(co.series_in(n, co.LAM, 0)[0]) for n in names),
        "theta->0": tuple(sp.simplify(co.series_in(n, co.THETA, 0)[0]) for n in names),
        "both": tuple(co.bivariate(n, 0)[(0, 0)] for n in names),
    }
