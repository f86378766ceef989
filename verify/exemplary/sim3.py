"""Sim(3) in batched numpy, the note's matrix form: element X = [R t; 0 a] (n, 16) row-major
with a = s⁻¹ = e^−λ, tangent [φ, ρ, λ] (n, 7), θ = ‖φ‖.

exp       [R, Wρ; 0 e^−λ], R = Exp_SO3(φ), Wρ = u ρ + W_b φ×ρ + W_c φ(φ·ρ) (u = W_a − θ²W_c;
          φ·ρ summed in twice the precision beyond θ = 2, as in SE(3))
log       λ = −log a, φ = Log_SO3(R), ρ = W⁻¹t = Wi_a t + Wi_b φ×t + Wi_c φ×(φ×t), or where
          that cancels more (near π for λ > 0) (Wi_a − θ²Wi_c) t + Wi_b φ×t + Wi_c φ(φ·t), φ·t
          in twice the precision
V, V_inv  W = W_a I + W_b Φ + W_c Φ² and W⁻¹ (the ``V``/``V_inv`` forms of
          ``reference.symbolic.sim3``), the diagonal through u as in SO(3)'s R
compose   X·Y = [R₁R₂, R₁t₂ + a₂t₁; 0 a₁a₂] (the translation summed in twice the precision)
inverse   [Rᵀ, −Rᵀt/a; 0 1/a]
act       the dehomogenised X·[p; 1]: (Rp + t)/a = s(Rp + t)
adjoint   (X σ^ X⁻¹)^∨ with σ^ = [[φ^, ρ], [0, −λ]] and the inverse above:
          [[cof R, 0, 0], [t^ cof R/a, R/a, −t/a], [0, 0, 1]]
jl        [[J, 0, 0], [Q, M, −Hρ], [0, 0, 1]] (``reference.symbolic.sim3.FORMS['jl']``): J = J_l
          of SO(3), M = φ₁(Φ + λI) = e^λ W, H = φ₂(Φ + λI), Q the two-sided block; Q's and H's
          coefficients by Gauss–Legendre quadrature (``jacobian_parts``)
jl_inv    [[J⁻¹, 0, 0], [−M⁻¹QJ⁻¹, M⁻¹, M⁻¹Hρ], [0, 0, 1]], M⁻¹ = e^−λ W⁻¹
jr, jr_inv  jl(−τ), jl_inv(−τ)

The parts of W = g(Φ), g(x) = (eˣ − e^−λ)/(x + λ), from g(0) and g(iθ) (Lagrange–Sylvester on the
spectrum {0, ±iθ}), rewritten so that nothing cancels on the lines θ = 0 and λ = 0 or at their
crossing: with φ_k(z) = Σ zⁿ/(n + k)! (``coefficients.evaluate_lambda``, measured λ rules) and
the weights w = λ²/(λ² + θ²), w̄ = θ²/(λ² + θ²),

    W_a = φ₁(−λ)                 W_b = w φ₂(−λ) + w̄ (B − λC)
    u   = w φ₁(−λ) + w̄ (A − λB)   W_c = w φ₃(−λ) + w̄ (C − λG),   G = (1/2 − B)/θ²

(W_b's numerator λA + e^−λ − cos θ = λ²φ₂(−λ) + θ²(B − λC) by A = 1 − θ²C, cos θ = 1 − θ²B,
e^−λ = 1 − λ + λ²φ₂(−λ); W_c's likewise), G = C(θ/2)(1 + A(θ/2))/8, since θ²/2 − 2 sin²(θ/2) =
2(h − sin h)(h + sin h), h = θ/2. Each weighted sum is a convex combination of bounded terms: no
0/0 anywhere, and at θ = λ = 0 exactly (or when λ² + θ² underflows) w = 1. Where λ > 0 and θ
is large the weighted terms cancel (B − λC, C − λG, A − λB near λ ≈ 3–4); there the forms over
λ² + θ² do not — W_b = (λA + e^−λ − cos θ)/(λ² + θ²), W_c = (λB + W_a − A)/(λ² + θ²), u =
(λ(cos θ − e^−λ) + θ²A)/(λ² + θ²) — and each point takes the form whose bound on the rounding
(Σ|terms| / |sum|) is the smaller.
W⁻¹ = (1/g)(Φ), from 1/g(0) and 1/g(iθ) likewise. With q = e^−λ, |e^{iθ} − q|² = λ²φ₁(−λ)² +
2qθ²B, so den = |g(iθ)|² = u² + θ²W_b² = w φ₁(−λ)² + w̄ 2qB; and (1/g(0) − Re 1/g(iθ))/θ² =
(2K(λ)B − A)/|e^{iθ} − q|² with K = (λ/2) coth(λ/2) = 1 + λ²K₂, K₂ = D(iλ) (a measured λ rule),
2B − A = 2θ²BD:

    Wi_a = 1/W_a,  Wi_b = −W_b/den,  Wi_c = 2B (w K₂ + w̄ D)/den,  Wi_a − θ²Wi_c = u/den,

every term positive for θ < 2π: nothing cancels (at λ = 0, Wi_c = 2BD/(2B) = D as in SE(3)). Past
π, B·D is taken as (2B − A)/(2θ²) (D's pole at 2π against B's zero; W⁻¹ is finite there for
λ ≠ 0).

The Jacobians' Q (eight words Φ^a P Φ^b with coefficients SQab in ``reference.symbolic``, each
a closed form of some 300–400 operations that cancels on both lines) and H are not evaluated from
those closed forms: their integral representations over e^{uΦ} = I + uA(uθ)Φ + u²B(uθ)Φ² have
positive weights and integrands entire in u, which a 40-point Gauss–Legendre rule integrates to
below 2⁻⁶⁰, the sums taken in twice the precision; A, B, C come from their measured rules, so
nothing cancels near θ = 0, λ = 0 or both. The tests check the result against the symbolic
form with its exact coefficients.

The closed forms are proved equal to the symbolic definitions in the tests.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from verify.exemplary import _rotation as rot
from verify.exemplary import _wide as wide
from verify.exemplary import so3
from verify.exemplary.coefficients import evaluate as coef
from verify.exemplary.coefficients import evaluate_at, evaluate_lambda


def _split(x: np.ndarray):
    m = x.reshape(-1, 4, 4)
    return m[:, :3, :3].reshape(-1, 9), m[:, :3, 3], m[:, 3, 3]


def _element(r, t, a) -> np.ndarray:
    out = np.zeros((r.shape[0], 4, 4), dtype=r.dtype)
    out[:, :3, :3] = r.reshape(-1, 3, 3)
    out[:, :3, 3] = t
    out[:, 3, 3] = a
    return out.reshape(-1, 16)


def compose(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    r1, t1, a1 = _split(x)
    r2, t2, a2 = _split(y)
    t = np.empty_like(t1)
    for i in range(3):
        pairs = [(r1[:, 3 * i + j], t2[:, j]) for j in range(3)] + [(t1[:, i], a2)]
        t[:, i] = rot.dot_accurate(pairs)
    return _element(rot.matmul3(r1, r2), t, a1 * a2)


def inverse(x: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    rt = rot.transpose3(r)
    return _element(rt, -rot.matvec3(rt, t) / a[:, None], 1 / a)


def act(x: np.ndarray, p: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    return rot.affine_accurate(r, p, t) / a[:, None]


def adjoint(x: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    cof = rot.cofactor(r).reshape(-1, 3, 3)
    ia = (1 / a)[:, None, None]
    hat_t = np.zeros((x.shape[0], 3, 3), dtype=x.dtype)
    hat_t[:, 0, 1], hat_t[:, 0, 2], hat_t[:, 1, 2] = -t[:, 2], t[:, 1], -t[:, 0]
    hat_t[:, 1, 0], hat_t[:, 2, 0], hat_t[:, 2, 1] = t[:, 2], -t[:, 1], t[:, 0]
    out = np.zeros((x.shape[0], 7, 7), dtype=x.dtype)
    out[:, :3, :3] = cof
    out[:, 3:6, :3] = wide.matmul(hat_t, cof) / a[:, None, None]
    out[:, 3:6, 3:6] = r.reshape(-1, 3, 3) * ia
    out[:, 3:6, 6] = -t / a[:, None]
    out[:, 6, 6] = 1
    return out.reshape(-1, 49)


SINGULAR_FROM = 2.0
"""From here up φ·ρ is summed in twice the precision (see ``se3.SINGULAR_FROM``)."""


def _weights(theta: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(w, w̄) = (λ², θ²)/(λ² + θ²), scaled by max(θ, |λ|) so that neither underflows."""
    m = np.maximum(theta, np.abs(lam))
    safe = np.where(m > 0, m, 1)
    lt, tt = lam / safe, theta / safe
    l2, t2 = lt * lt, tt * tt
    total = l2 + t2
    zero = total == 0
    total = np.where(zero, 1, total)
    return np.where(zero, 1, l2 / total), np.where(zero, 0, t2 / total)


def w_parts(theta: np.ndarray, delta: np.ndarray, lam: np.ndarray):
    """(W_a, W_b, W_c, u, A, B) at (θ + δ, λ), δ the rounding error of θ (see the docstring)."""
    a, b, c = evaluate_at(("A", "B", "C"), theta, delta)
    h = theta / 2
    g = coef("C", h) * (1 + coef("A", h)) / 8
    p1, p2, p3 = (evaluate_lambda(n, lam) for n in ("sim3_phi1", "sim3_phi2", "sim3_phi3"))
    w, wbar = _weights(theta, lam)
    al = np.abs(lam)
    cos = so3.cosine(theta, delta, a)
    wb = _better(w * p2 + wbar * (b - lam * c), w * p2 + wbar * (b + al * c),
                 lam * a + (wide.exp(-lam) - cos), al * np.abs(a) + wide.exp(-lam) + 1,
                 theta, lam)
    wc = _better(w * p3 + wbar * (c - lam * g), w * p3 + wbar * (c + al * g),
                 lam * b + (p1 - a), al * b + p1 + np.abs(a), theta, lam)
    t2 = theta * theta
    u = _better(w * p1 + wbar * (a - lam * b), w * p1 + wbar * (np.abs(a) + al * b),
                lam * (cos - wide.exp(-lam)) + t2 * a,
                al * (np.abs(cos) + wide.exp(-lam)) + t2 * np.abs(a), theta, lam)
    return p1, wb, wc, u, a, b


def _better(weighted, weighted_bound, numerator, numerator_bound, theta, lam):
    """Per point, the form of a W part whose rounding bound is the smaller relative to its
    value: the weighted form (``weighted``, with Σ|terms| ``weighted_bound``) or the numerator
    over λ² + θ² (``numerator``, ``numerator_bound``). The weighted form cancels where λ ≈ 3–4
    and θ is large (B − λC, C − λG), the numerator form near either line; the bounds say which
    is safe at each point."""
    with np.errstate(all="ignore"):
        r1 = weighted_bound / np.abs(weighted)
        r2 = numerator_bound / np.abs(numerator)
        direct = numerator / (lam * lam + theta * theta)
    take = np.isfinite(direct) & (r2 < r1)
    return np.where(take, direct, weighted)


def w_inv_parts(theta: np.ndarray, lam: np.ndarray, wa, wb, u, a, b):
    """(Wi_a, Wi_b, Wi_c, Wi_a − θ²Wi_c) of W⁻¹ from W's parts and A, B (as corrected for the
    rounding of θ: near 2π, A and B are the small differences that fix the pole)."""
    w, wbar = _weights(theta, lam)
    q = wide.exp(-lam)
    den = w * (wa * wa) + wbar * (2 * q * b)
    k2 = evaluate_lambda("sim3_K2", lam)
    # B·D, as (2B − A)/(2θ²) past π, where D has its pole at 2π and B its zero
    far = theta > np.pi
    bd = b * coef("D", np.where(far, 0, theta).astype(theta.dtype))
    if far.any():
        tf = theta[far]
        bd[far] = (2 * b[far] - a[far]) / (2 * tf * tf)
    wic = 2 * (w * b * k2 + wbar * bd) / den
    return 1 / wa, -wb / den, wic, u / den


def _tangent(tau: np.ndarray):
    return tau[:, :3], tau[:, 3:6], tau[:, 6]


def exp(tau: np.ndarray) -> np.ndarray:
    phi, rho, lam = _tangent(tau)
    theta, delta, _ = so3.angle(phi)
    wa, wb, wc, u, a, b = w_parts(theta, delta, lam)
    out = np.zeros((tau.shape[0], 4, 4), dtype=tau.dtype)
    rot.polynomial_in_phi(phi, 1, a, b, outer=so3.cosine(theta, delta, a), out=out[:, :3, :3])
    along = rot.dot3(phi, rho)
    far = theta > SINGULAR_FROM
    if far.any():
        along[far] = rot.dot3_accurate(phi[far], rho[far])
    pr = rot.cross(phi, rho)
    out[:, :3, 3] = u[:, None] * rho + wb[:, None] * pr + (wc * along)[:, None] * phi
    out[:, 3, 3] = wide.exp(-lam)
    return out.reshape(-1, 16)


def log(x: np.ndarray) -> np.ndarray:
    r, t, a = _split(x)
    phi, theta = so3.log_with_angle(r)
    lam = -wide.log(a)
    wa, wb, _, u, a, b = w_parts(theta, np.zeros_like(theta), lam)
    ia, ib, ic, outer = w_inv_parts(theta, lam, wa, wb, u, a, b)
    pt = rot.cross(phi, t)
    # per point the form whose rounding bound is the smaller for this t: W⁻¹ is Wi_a along φ and
    # Wi_a − θ²Wi_c across it. The across form (Wi_a t + Wi_b φ×t + Wi_c φ×(φ×t)) rounds Wi_a
    # against the whole of t and cancels Wi_a against θ²Wi_c on t's part across φ; the along
    # form ((Wi_a − θ²Wi_c) t + Wi_b φ×t + Wi_c (φ·t) φ) the other way round, on t's part along
    # φ. Which cancels depends on how t lies, not only on the coefficients. Wi_a = 1/W_a is
    # rounded once, Wi_a − θ²Wi_c = u/den several times: its term counts twice
    t2c = np.abs(ic) * (theta * theta)
    with np.errstate(all="ignore"):  # a heuristic: inf or NaN bounds pick the across form
        tn = np.sqrt(rot.dot3(t, t))
        t_across = np.sqrt(rot.dot3(pt, pt)) / theta
        t_along = np.abs(rot.dot3(phi, t)) / theta
        across_bound = np.abs(ia) * tn + t2c * t_across
        along_bound = 2 * np.abs(outer) * tn + t2c * t_along
    along_form = along_bound < across_bound
    out = np.empty((x.shape[0], 7), dtype=x.dtype)
    out[:, :3] = phi
    out[:, 3:6] = ia[:, None] * t + ib[:, None] * pt + ic[:, None] * rot.cross(phi, pt)
    if along_form.any():
        sel = along_form
        along = rot.dot3_accurate(phi[sel], t[sel])
        out[sel, 3:6] = (outer[sel, None] * t[sel] + ib[sel, None] * pt[sel]
                         + (ic[sel] * along)[:, None] * phi[sel])
    out[:, 6] = lam
    return out


def V(tau: np.ndarray) -> np.ndarray:
    phi, _, lam = _tangent(tau)
    theta, delta, _ = so3.angle(phi)
    wa, wb, wc, u, _, _ = w_parts(theta, delta, lam)
    return rot.polynomial_in_phi(phi, wa, wb, wc, outer=u)


def V_inv(tau: np.ndarray) -> np.ndarray:
    phi, _, lam = _tangent(tau)
    theta, delta, _ = so3.angle(phi)
    wa, wb, _, u, a, b = w_parts(theta, delta, lam)
    ia, ib, ic, outer = w_inv_parts(theta, lam, wa, wb, u, a, b)
    return rot.polynomial_in_phi(phi, ia, ib, ic, outer=outer)


# ------------------------------------------------------------------------------ the Jacobians

QUADRATURE_NODES = 40
"""Gauss–Legendre nodes on [0, 1] for the integrals below. Their integrands are entire in u, of
exponential type ≤ |λ| + θ; with 40 nodes the quadrature error for |λ| + θ ≤ 27 (λ up to 20, θ
up to 2π) is below 2⁻⁶⁰ relative (the rule is exact for degree 79; the remainder is of the order
of (|λ| + θ)^80/80!), so what remains is the rounding of the sum."""


@lru_cache(maxsize=8)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss–Legendre rule on [0, 1], correctly rounded to
    float64: Newton's method on Pₙ at 40 digits (numpy's ``leggauss`` is off by ~1e-14 in the
    weights at n = 40, which showed as 80 eps in J_l)."""
    import mpmath  # sympy's dependency, imported on first use only

    nodes, weights = [], []
    with mpmath.workdps(40):
        for k in range(1, n + 1):
            x = mpmath.cos(mpmath.pi * (k - mpmath.mpf(1) / 4) / (n + mpmath.mpf(1) / 2))
            for _ in range(100):
                p0, p1 = mpmath.mpf(1), x
                for m in range(2, n + 1):
                    p0, p1 = p1, ((2 * m - 1) * x * p1 - (m - 1) * p0) / m
                dp = n * (x * p1 - p0) / (x * x - 1)
                step = p1 / dp
                x -= step
                if abs(step) < mpmath.mpf(10) ** -35:
                    break
            nodes.append(float((1 - x) / 2))
            weights.append(float(1 / ((1 - x * x) * dp * dp)))
    return np.asarray(nodes), np.asarray(weights)


def _nodes(dtype) -> tuple[np.ndarray, np.ndarray]:
    u, w = _gauss_legendre(QUADRATURE_NODES)
    return u.astype(dtype), w.astype(dtype)


def _hat(v: np.ndarray) -> np.ndarray:
    m = np.zeros((v.shape[0], 3, 3), dtype=v.dtype)
    m[:, 0, 1], m[:, 0, 2], m[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    m[:, 1, 0], m[:, 2, 0], m[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return m


def jacobian_parts(theta: np.ndarray, lam: np.ndarray):
    """(Q's word coefficients c_ij, i, j ∈ {0, 1, 2}, as an (n, 3, 3) array; H's parts
    (n, 3)) by Gauss–Legendre quadrature of their integral representations.

    With e^{uΦ} = I + uA(uθ)Φ + u²B(uθ)Φ² (α_0 = 1, α_1 = uA(uθ), α_2 = u²B(uθ)) and its
    integrals β_0(x) = x, β_1(x) = x²B(xθ), β_2(x) = x³C(xθ) (∫₀ˣ α_j):

        Q = ∫∫_{u+v≤1} e^{λu} e^{uΦ} P e^{vΦ} du dv = Σ_ij c_ij Φ^i P Φ^j,
            c_ij = ∫₀¹ e^{λu} α_i(u) β_j(1 − u) du
        H = φ₂(Φ + λI) = ∫₀¹ (1 − u) e^{λu} e^{uΦ} du,  H_i = ∫₀¹ (1 − u) e^{λu} α_i(u) du

    (Q is the lower-left block of φ₁([[Φ, 0], [P, Φ + λI]]) = ∫₀¹ exp(τ·), which is the
    Σ (Φ+λI)^i P Φ^j/(i+j+2)! of ``reference.symbolic.sim3``, there reduced to eight words).
    """
    u, wq = _nodes(theta.dtype)
    x = u[::-1]  # 1 − u on the symmetric nodes
    ut = theta[:, None] * u[None, :]
    xt = theta[:, None] * x[None, :]
    alpha = (np.ones_like(ut), u * coef("A", ut), (u * u) * coef("B", ut))
    beta = (np.broadcast_to(x, ut.shape), (x * x) * coef("B", xt), (x * x * x) * coef("C", xt))
    with np.errstate(over="ignore"):
        e = wide.exp(lam[:, None] * u[None, :]) * wq
    c = np.empty((theta.shape[0], 3, 3), dtype=theta.dtype)
    h = np.empty((theta.shape[0], 3), dtype=theta.dtype)
    for i in range(3):
        ea = e * alpha[i]
        for j in range(3):
            c[:, i, j] = _sum(ea, beta[j])
        h[:, i] = _sum(ea, np.broadcast_to(x, ea.shape))
    return c, h


def _sum(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Σ_k f[:, k] g[:, k] in twice the precision (``rot.dot_accurate``): the quadrature sums
    rounded once, which was worth 1.9 eps of J_l in float32."""
    return rot.dot_accurate([(f[:, k], g[:, k]) for k in range(f.shape[1])])


def _q_block(phi: np.ndarray, rho: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Σ_ij c_ij Φ^i P Φ^j; in float32 the nine words and their sum are one operation rounded
    once (``wide.once``): the terms cancel beyond π, as in SE(3)."""
    return wide.once(_q_words, phi, rho, c)


def _q_words(phi: np.ndarray, rho: np.ndarray, c: np.ndarray) -> np.ndarray:
    p, r = _hat(phi), _hat(rho)
    pw = (np.broadcast_to(np.eye(3, dtype=phi.dtype), p.shape), p, p @ p)
    out = np.zeros_like(p)
    for i in range(3):
        left = r if i == 0 else pw[i] @ r
        for j in range(3):
            word = left if j == 0 else left @ pw[j]
            out += c[:, i, j, None, None] * word
    return out


def _m_parts(theta, delta, lam):
    """M = φ₁(Φ + λI) = e^λ W and M⁻¹ = e^−λ W⁻¹: (M_a, M_b, M_c, M_a − θ²M_c) and the same
    four of M⁻¹."""
    wa, wb, wc, u, a, b = w_parts(theta, delta, lam)
    ia, ib, ic, outer = w_inv_parts(theta, lam, wa, wb, u, a, b)
    s = wide.exp(lam)
    m = (evaluate_lambda("sim3_phi1", -lam), s * wb, s * wc, s * u)
    mi = (1 / m[0], ib / s, ic / s, outer / s)
    return m, mi


def _blocks(j, q, m, col) -> np.ndarray:
    n = j.shape[0]
    out = np.zeros((n, 7, 7), dtype=j.dtype)
    out[:, :3, :3] = j.reshape(-1, 3, 3)
    out[:, 3:6, :3] = q
    out[:, 3:6, 3:6] = m.reshape(-1, 3, 3)
    out[:, 3:6, 6] = col
    out[:, 6, 6] = 1
    return out.reshape(-1, 49)


def _matrix(phi, parts) -> np.ndarray:
    a, b, c, outer = parts
    return rot.polynomial_in_phi(phi, a, b, c, outer=outer)


def _apply(phi, v, parts) -> np.ndarray:
    """(a I + b Φ + c Φ²) v = (a − θ²c) v + b φ×v + c φ(φ·v)."""
    _, b, c, outer = parts
    return (outer[:, None] * v + b[:, None] * rot.cross(phi, v)
            + (c * rot.dot3_accurate(phi, v))[:, None] * phi)


def jl(tau: np.ndarray) -> np.ndarray:
    phi, rho, lam = _tangent(tau)
    theta, delta, _ = so3.angle(phi)
    c, h = jacobian_parts(theta, lam)
    m, _ = _m_parts(theta, delta, lam)
    hparts = (h[:, 0], h[:, 1], h[:, 2], h[:, 0] - (theta * theta) * h[:, 2])
    return _blocks(so3.jl(phi), _q_block(phi, rho, c), _matrix(phi, m), -_apply(phi, rho, hparts))


def jr(tau: np.ndarray) -> np.ndarray:
    return jl(-tau)


def jl_inv(tau: np.ndarray) -> np.ndarray:
    phi, rho, lam = _tangent(tau)
    theta, delta, _ = so3.angle(phi)
    c, h = jacobian_parts(theta, lam)
    _, mi = _m_parts(theta, delta, lam)
    hparts = (h[:, 0], h[:, 1], h[:, 2], h[:, 0] - (theta * theta) * h[:, 2])
    j_inv = so3.jl_inv(phi).reshape(-1, 3, 3)
    m_inv = _matrix(phi, mi).reshape(-1, 3, 3)
    q = _q_block(phi, rho, c)
    col = _apply(phi, _apply(phi, rho, hparts), mi)
    return _blocks(j_inv, -wide.matmul(wide.matmul(m_inv, q), j_inv), m_inv, col)


def jr_inv(tau: np.ndarray) -> np.ndarray:
    return jl_inv(-tau)


def jl_inv_log(x: np.ndarray) -> np.ndarray:
    """J_l⁻¹(Log X): this module's jl_inv at its own Log (the pole of J⁻¹ is at θ = 2π, out of
    the principal range, so near π the composition only adds the two ops' roundings: up to
    3–3.5 eps in float64 with a large translation). A float32 X is composed in float64 and
    rounded once (``_wide.once``): composed in float32 the two ops' errors reached 4.2 eps."""
    return wide.once(lambda y: jl_inv(log(y)), x)


def jr_inv_log(x: np.ndarray) -> np.ndarray:
    """J_r⁻¹(Log X): jr_inv at this module's Log, as ``jl_inv_log``."""
    return wide.once(lambda y: jr_inv(log(y)), x)
