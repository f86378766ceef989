"""Small exact-input linear algebra on Arb balls: matrices, quaternions, the polar factor."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache

from flint import arb, arb_mat, ctx

EXACT_BITS = 4400
"""Enough bits to hold exactly any sum of a few products of float64 values (exponents span
2⁻²¹⁴⁸ … 2²⁰⁴⁸)."""


class Undetermined(ArithmeticError):
    """A branch decision (a sign, a comparison) is not decided at this precision."""


class NotInGroup(ValueError):
    """The exact input is too far from the group for the documented projection."""


def mat(n: int, m: int, flat: Sequence[arb]) -> arb_mat:
    return arb_mat(n, m, list(flat))


def eye(n: int) -> arb_mat:
    return arb_mat(n, n, [1 if i == j else 0 for i in range(n) for j in range(n)])


def zeros(n: int, m: int) -> arb_mat:
    return arb_mat(n, m)


_INDICES: dict[tuple[int, int], list[tuple[int, int]]] = {}


def flat(m: arb_mat) -> list[arb]:
    """The entries row by row (indexing them is faster than ``arb_mat.entries``)."""
    shape = (m.nrows(), m.ncols())
    indices = _INDICES.get(shape)
    if indices is None:
        indices = _INDICES[shape] = [(i, j) for i in range(shape[0]) for j in range(shape[1])]
    return [m[k] for k in indices]


def block(rows: Sequence[Sequence[arb_mat]]) -> arb_mat:
    """Assemble a block matrix (every block given, shapes consistent)."""
    widths = [b.ncols() for b in rows[0]]
    entries: list[arb] = []
    height = 0
    for r in rows:
        h = r[0].nrows()
        lists = [flat(b) for b in r]
        for i in range(h):
            for b, w in zip(lists, widths):
                entries.extend(b[i * w:(i + 1) * w])
        height += h
    return arb_mat(height, sum(widths), entries)


def sub(m: arb_mat, i0: int, j0: int, h: int, w: int) -> arb_mat:
    return arb_mat(h, w, [m[i0 + i, j0 + j] for i in range(h) for j in range(w)])


def col(v: Sequence[arb]) -> arb_mat:
    return arb_mat(len(v), 1, list(v))


def skew(v: Sequence[arb]) -> arb_mat:
    """v^: the 3×3 matrix with v^ w = v × w."""
    x, y, z = v
    return arb_mat(3, 3, [_ZERO, -z, y, z, _ZERO, -x, -y, x, _ZERO])


_ZERO = arb(0)


def exactly_symmetric(m: arb_mat) -> bool:
    """Is the square matrix of exact balls exactly symmetric? (The difference of two exact
    balls is an exact zero only when they are equal.)"""
    n = m.nrows()
    return all((m[i, j] - m[j, i]).is_zero() for i in range(n) for j in range(i + 1, n))


def vee3(m: arb_mat) -> list[arb]:
    return [m[2, 1], m[0, 2], m[1, 0]]


def dot(a: Sequence[arb], b: Sequence[arb]) -> arb:
    if not a:
        return arb(0)
    total = a[0] * b[0]  # the same ball as 0 + a₀b₀, one operation fewer
    for x, y in zip(a[1:], b[1:]):
        total += x * y
    return total


def norm(v: Sequence[arb]) -> arb:
    return dot(v, v).sqrt()


def sign(x: arb) -> int:
    """+1, −1, or 0 for an exact zero; Undetermined when the ball straddles zero."""
    if x.is_zero():
        return 0
    if x > 0:
        return 1
    if x < 0:
        return -1
    raise Undetermined("sign not decided at this precision")


def qmul(p: Sequence[arb], q: Sequence[arb]) -> list[arb]:
    """Hamilton product p ⊗ q of quaternions in wxyz order (i² = j² = k² = ijk = −1)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ]


def qconj(q: Sequence[arb]) -> list[arb]:
    return [q[0], -q[1], -q[2], -q[3]]


def qnormalize(q: Sequence[arb]) -> list[arb]:
    n = norm(q)
    if n.is_zero():
        raise NotInGroup("quaternion is zero")
    return [x / n for x in q]


def rotation_of_quaternion(q: Sequence[arb]) -> arb_mat:
    """R(q): column j is u ⊗ (0, e_j) ⊗ ū for the unit quaternion u = q/‖q‖ (the definition,
    expanded once by sympy from these same ``qmul``/``qconj`` and compiled).

    Evaluated as P(q)/‖q‖², P the same homogeneous quadratic at q itself (P(q) = ‖q‖² R(u)):
    no square root, so where the exact R(u) is rational with a dyadic entry (1 and 0 along the
    axis of a rotation about a coordinate axis) the ball is exact, and an exact tie downstream
    (t₁ + R t₂ of a compose) is decided instead of left open."""
    nn = dot(q, q)
    if nn.is_zero():
        raise NotInGroup("quaternion is zero")
    return arb_mat(3, 3, [p / nn for p in _rotation_program()(*q)])


@cache
def _rotation_program():
    import sympy as sp

    from reference.precise.compile import Program

    u = list(sp.symbols("u_w u_x u_y u_z", real=True))
    uc = qconj(u)
    cols = []
    for j in range(3):
        e = [sp.Integer(0)] * 4
        e[j + 1] = sp.Integer(1)
        cols.append(qmul(qmul(u, e), uc)[1:])
    return Program([sp.expand(cols[j][i]) for i in range(3) for j in range(3)], u)


def polar_factor(m: arb_mat, scale: arb | None = None) -> arb_mat:
    """The orthogonal polar factor Q = M (MᵀM)^(−1/2) of a square matrix M near (``scale``
    times) the orthogonal group, as a certified ball.

    With MᵀM = s²(I + E) (s = ``scale``, default 1) and ε ≥ ‖E‖₂, Q = (M/s)(I + E)^(−1/2)
    and (I + E)^(−1/2) = Σ binom(−1/2, k) Eᵏ. Since |binom(−1/2, k)| ≤ 1 the tail T after K
    terms has ‖T‖₂ ≤ ε^(K+1)/(1 − ε), so each |T_kj| is; T_kj can be non-zero only where some
    power of E is (the closure of E's pattern). Q is then M (S + T) with S the K-term sum (by
    Horner's rule) and T the matrix of balls [0 ± ‖T‖₂] on that pattern, exact 0 off it, so
    ball arithmetic bounds |M_ik T_kj| and exact zeros of a block-structured input stay exact.
    K is chosen from ε so that the tail is below 2^−(prec+16). MᵀM is formed exactly for exact
    input (so a tiny E is not swamped by the rounding of the diagonal's 1 + E).

    Where ε > 1/2 (any other non-singular M: 3·R, 0.5·R, a shear, an ill-conditioned block)
    the matrix is first brought near the group by ``_newton_reduce``: scaled Newton steps
    Q ← (γQ + (γQ)⁻ᵀ)/2 in ball arithmetic, which leave the exact polar factor unchanged, then
    the same series. A singular M (det exactly 0) raises ``NotInGroup``; a ball too wide to
    decide raises ``Undetermined`` (more precision helps).
    """
    n = m.nrows()
    entries = flat(m)
    saved = ctx.prec
    if all(x.is_exact() for x in entries):
        # enough bits that MᵀM (sums of products of the exact entries) is exact: a product of
        # exact balls costs what its operands' mantissas need, not the precision, so the cap
        # (which ``_exact_bits`` never exceeds) is as fast as a tighter count and as exact
        ctx.prec = max(saved, EXACT_BITS)
    try:
        e = m.transpose() * m - _identity(n)  # exact at these bits
    finally:
        ctx.prec = saved
    e = e * _ONE  # rounded to the working precision
    exact_m = m
    if scale is not None:
        inv2 = 1 / (scale * scale)
        e = (e + _identity(n)) * inv2 - _identity(n)
        m = m * (1 / scale)
    pattern = tuple(zero_pattern(e))
    if not any(pattern):
        return m
    eps = _gram_bound(e)
    if not eps <= _HALF:
        # far from the group (or the scaled form too loose): Newton first, scale-free
        m, e, pattern, eps = _newton_reduce(exact_m)
        if not any(pattern):
            return m
    return _series(m, e, pattern, eps)


def _gram_bound(e: arb_mat) -> arb:
    """ε ≥ ‖E‖₂ for the symmetric E = MᵀM − I: the exact E is symmetric, so tr(E·E) =
    Σ E_ij² = ‖E‖_F² ≥ ‖E‖₂²; the ball of the trace may reach below 0 (a scaled or iterated E
    is inexact), its upper end bounds it all the same."""
    return arb((e * e).trace().abs_upper()).sqrt().abs_upper()


def _series(m: arb_mat, e: arb_mat, pattern: tuple[int, ...], eps: arb) -> arb_mat:
    """M (I + E)^(−1/2) by the binomial series with its certified tail (ε ≤ 1/2)."""
    n = m.nrows()
    terms = _series_terms(eps, ctx.prec + 16)
    scaled = _scaled_identities(n, terms)  # binom(−1/2, k) I
    total = e * scaled[terms] + scaled[terms - 1]
    for k in range(terms - 2, -1, -1):
        total = e * total + scaled[k]
    tail = (eps ** (terms + 1) / (1 - eps)).abs_upper()
    return m * (total + _reach_matrix(pattern) * arb(0, tail))


NEWTON_STEPS = 100
"""Cap on the scaled Newton steps of ``_newton_reduce`` (3·R or 0.5·R take 1, a shear 3,
condition numbers 10² … 10¹⁵ take 5; the cap is reached only when the balls stop
shrinking)."""

_NEWTON_TARGET = arb(2) ** -16
"""``_newton_reduce`` stops once ε ≤ 2⁻¹⁶: a few series terms per 16 bits from there."""


def _newton_reduce(m: arb_mat) -> tuple[arb_mat, arb_mat, tuple[int, ...], arb]:
    """(Q, E, pattern, ε) with ε ≤ 1/2 bounding ‖QᵀQ − I‖₂, for a ball Q that contains a
    matrix with the same orthogonal polar factor as the non-singular M.

    Scaled Newton steps Q ← (γQ + (γQ)⁻ᵀ)/2 = (γQ + cof(Q)/(γ det Q))/2: for M = U Σ Vᵀ each
    step maps the exact iterate U D Vᵀ (D diagonal, positive) to U D' Vᵀ, so the polar factor
    U Vᵀ of every exact matrix in the ball is that of M; ball arithmetic keeps one such
    matrix inside each iterate. γ > 0 is an exact dyadic (26 bits of (‖Q⁻¹‖_F/‖Q‖_F)^(1/2),
    Higham's Frobenius scaling; 1 once that is within 2⁻⁶ of 1); Q⁻ᵀ is the cofactor matrix
    over the determinant, so exact zeros of a block-structured M stay exact. Runs until
    ε ≤ 2⁻¹⁶, or ε ≤ 1/2 has stopped shrinking (the balls' width). Raises ``NotInGroup`` for
    a singular M and ``Undetermined`` where a ball is too wide to go on (more bits help)."""
    n = m.nrows()
    if det_sign(m) == 0:
        raise NotInGroup("rotation block is singular (det = 0)")
    q = m
    last = None
    for _ in range(NEWTON_STEPS):
        cof = cofactors(q)
        d = dot(flat(q)[:n], flat(cof)[:n])  # expansion along the first row
        if not (d > 0 or d < 0):
            raise Undetermined("det of a Newton iterate not decided at this precision")
        gamma = _newton_scale(q, cof, d)
        if gamma is None:
            q = (q + cof * (1 / d)) * _HALF
        else:
            q = (q * gamma + cof * (1 / (gamma * d))) * _HALF
        e = q.transpose() * q - _identity(n)
        pattern = tuple(zero_pattern(e))
        if not any(pattern):
            return q, e, pattern, arb(0)
        eps = _gram_bound(e)
        if eps <= _NEWTON_TARGET:
            return q, e, pattern, eps
        if eps <= _HALF and last is not None and not eps * 2 < last:
            return q, e, pattern, eps  # the balls' width, not the iteration, bounds ε now
        last = eps
    if last is not None and last <= _HALF:
        return q, e, pattern, last
    raise Undetermined("Newton steps did not reach ‖QᵀQ − I‖ ≤ 1/2 at this precision")


_SCALE_BITS = 26
_SCALE_OFF = 2.0**-6


def _newton_scale(q: arb_mat, cof: arb_mat, d: arb) -> arb | None:
    """γ = (‖Q⁻¹‖_F/‖Q‖_F)^(1/2) = (‖cof Q‖_F/(|det Q| ‖Q‖_F))^(1/2), from the midpoints,
    as an exact dyadic of ``_SCALE_BITS`` bits; None (no scaling) where it is within
    ``_SCALE_OFF`` of 1. Any γ > 0 is valid: it only steers the convergence."""
    mids = [x.mid() for x in flat(q)]
    cmids = [x.mid() for x in flat(cof)]
    nq2, nc2 = dot(mids, mids), dot(cmids, cmids)
    dm = d.mid()
    if not (nq2 > 0 and nc2 > 0 and not dm.is_zero()):
        raise Undetermined("Newton scale not decided at this precision")
    g = (nc2 / (nq2 * dm * dm)).sqrt().sqrt().mid()
    if abs(float(g - 1)) < _SCALE_OFF:
        return None
    man, exp = g.man_exp()
    man, exp = int(man), int(exp)
    shift = max(0, man.bit_length() - _SCALE_BITS)
    return arb(man >> shift) * _TWO ** (exp + shift)


_TWO = arb(2)


def cofactors(m: arb_mat) -> arb_mat:
    """The cofactor matrix C (C_ij = (−1)^(i+j) times the minor), so m⁻ᵀ = C / det m and
    det m = Σ_j m_0j C_0j; a product with an exact zero stays an exact zero. Closed forms for
    n ≤ 3 (for 3×3 row i of C is row i+1 × row i+2), det · m⁻ᵀ otherwise."""
    n = m.nrows()
    if n == 1:
        return arb_mat(1, 1, [1])
    if n == 2:
        return arb_mat(2, 2, [m[1, 1], -m[1, 0], -m[0, 1], m[0, 0]])
    if n == 3:
        a = flat(m)
        out = []
        for i in range(3):
            r1, r2 = 3 * ((i + 1) % 3), 3 * ((i + 2) % 3)
            for j in range(3):
                j1, j2 = (j + 1) % 3, (j + 2) % 3
                out.append(a[r1 + j1] * a[r2 + j2] - a[r1 + j2] * a[r2 + j1])
        return arb_mat(3, 3, out)
    return m.inv().transpose() * m.det()


def det_sign(m: arb_mat) -> int:
    """The sign of det m: of the exact determinant when every entry is exact (cofactor
    expansion at enough bits for sums of products of three float64 values), else of its
    ball (``Undetermined`` where that straddles 0)."""
    n = m.nrows()
    entries = flat(m)
    if n <= 3 and all(x.is_exact() for x in entries):
        saved = ctx.prec
        ctx.prec = max(saved, 2 * EXACT_BITS)
        try:
            d = dot(entries[:n], flat(cofactors(m))[:n])
        finally:
            ctx.prec = saved
        return sign(d)
    return sign(m.det())


_REACH: dict[tuple[int, ...], arb_mat] = {}


def _reach_matrix(pattern: tuple[int, ...]) -> arb_mat:
    """The exact 0/1 matrix of the entries where some power Eᵏ (k ≥ 1) of a matrix with this
    pattern can be non-zero (``closure``), made once per pattern."""
    hit = _REACH.get(pattern)
    if hit is None:
        n = len(pattern)
        reach = closure(list(pattern), list(pattern))
        hit = _REACH[pattern] = arb_mat(
            n, n, [1 if reach[k] >> j & 1 else 0 for k in range(n) for j in range(n)])
    return hit


_ONE = arb(1)
_HALF = arb(0.5)


def _series_terms(eps: arb, bits: int) -> int:
    """The K for which ε^(K+1)/(1 − ε) ≤ 2^−bits (ε ≤ 1/2): read from ε's float, with a
    term to spare; at least 1. A K that falls short only widens the certified ball."""
    f = float(eps)
    if f <= 0.0:  # below the float range: ε^2 is far below 2^−bits for any working precision
        return 1
    return max(1, int(bits / -math.log2(f)) + 1)


_SCALED: dict[tuple[int, int, int], list[arb_mat]] = {}


def _scaled_identities(n: int, k: int) -> list[arb_mat]:
    """binom(−1/2, j) · I (n × n) for j = 0 … k, as balls at the working precision (made once
    per size, count and precision; read only)."""
    key = (n, k, ctx.prec)
    hit = _SCALED.get(key)
    if hit is None:
        c = arb(1)
        hit = [_identity(n) * c]
        for j in range(1, k + 1):
            c = c * (arb(-1) / 2 - (j - 1)) / j
            hit.append(_identity(n) * c)
        _SCALED[key] = hit
    return hit


_IDENTITIES: dict[int, arb_mat] = {}


def _identity(n: int) -> arb_mat:
    """A shared n×n identity, for read-only use (``eye`` makes a fresh one)."""
    if n not in _IDENTITIES:
        _IDENTITIES[n] = eye(n)
    return _IDENTITIES[n]


def _exact_bits(entries: Sequence[arb]) -> int:
    """Bits that hold exactly any sum of a few pairwise products of these exact values and 1:
    twice the span from their lowest to their highest bit, plus guard (≤ EXACT_BITS)."""
    low, high = 0, 1  # the 1 of the identity
    for x in entries:
        if x.is_zero():
            continue
        man, exp = x.man_exp()
        low = min(low, int(exp))
        high = max(high, int(exp) + int(man).bit_length())
    return min(EXACT_BITS, 2 * (high - low) + 16)


def zero_pattern(m: arb_mat) -> list[int]:
    """Row i of m's non-zero pattern as a bit set: bit j is set unless entry (i, j) is an exact
    zero."""
    n, w = m.nrows(), m.ncols()
    entries = flat(m)
    rows = []
    for i in range(n):
        bits = 0
        for j in range(w):
            if not entries[i * w + j].is_zero():
                bits |= 1 << j
        rows.append(bits)
    return rows


def closure(pattern: list[int], start: list[int]) -> list[int]:
    """The least bit-set rows containing ``start`` and closed under reach ← reach · pattern
    (row i gains row k of the pattern for every bit k it holds): from ``start`` = pattern, the
    entries where some power Eᵏ (k ≥ 1) can be non-zero."""
    full = (1 << len(pattern)) - 1
    if all(row == full for row in start):
        return list(start)  # nothing left to reach
    reach = list(start)
    changed = True
    while changed:
        changed = False
        for i, row in enumerate(reach):
            grown = row
            bits = row
            k = 0
            while bits:
                if bits & 1:
                    grown |= pattern[k]
                bits >>= 1
                k += 1
            if grown != row:
                reach[i] = grown
                changed = True
    return reach
