"""Small exact-input linear algebra on Arb balls: matrices, quaternions, the polar factor."""

from __future__ import annotations

from collections.abc import Sequence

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


def vee3(m: arb_mat) -> list[arb]:
    return [m[2, 1], m[0, 2], m[1, 0]]


def dot(a: Sequence[arb], b: Sequence[arb]) -> arb:
    total = arb(0)
    for x, y in zip(a, b):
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


def frobenius_upper(m: arb_mat) -> arb:
    """An exact upper bound of the Frobenius norm (hence of the spectral norm)."""
    total = arb(0)
    for e in flat(m):
        a = e.abs_upper()
        total += a * a  # the same ball as a ** 2 (Arb squares by one multiplication)
    return total.sqrt().abs_upper()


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
    """R(q): column j is q ⊗ (0, e_j) ⊗ q̄ for the unit quaternion q/‖q‖ (the definition)."""
    u = qnormalize(q)
    uc = qconj(u)
    cols = []
    for j in range(3):
        e = [arb(0), arb(0), arb(0), arb(0)]
        e[j + 1] = arb(1)
        cols.append(qmul(qmul(u, e), uc)[1:])
    return arb_mat(3, 3, [cols[j][i] for i in range(3) for j in range(3)])


def polar_factor(m: arb_mat, scale: arb | None = None) -> arb_mat:
    """The orthogonal polar factor Q = M (MᵀM)^(−1/2) of a square matrix M near (``scale``
    times) the orthogonal group, as a certified ball.

    With MᵀM = s²(I + E) (s = ``scale``, default 1) and ε ≥ ‖E‖₂, Q = (M/s)(I + E)^(−1/2)
    and (I + E)^(−1/2) = Σ binom(−1/2, k) Eᵏ. Since |binom(−1/2, k)| ≤ 1 the tail T after K
    terms has ‖T‖₂ ≤ ε^(K+1)/(1 − ε); T_kj can be non-zero only where some power of E is
    (the closure of E's pattern), so |(M T)_ij| ≤ Σ_k |M_ik| ‖T‖₂ over those k, and exact zeros
    of a block-structured input stay exact. MᵀM is formed exactly for exact input (so a tiny E
    is not swamped by the rounding of the diagonal's 1 + E). Requires ε ≤ 1/2.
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
        mtm = m.transpose() * m
    finally:
        ctx.prec = saved
    mtm = arb_mat(n, n, [+x for x in flat(mtm)])
    if scale is not None:
        mtm = mtm * (1 / (scale * scale))
        m = m * (1 / scale)
    e = mtm - _identity(n)
    if all(x.is_zero() for x in flat(e)):
        return m
    eps = frobenius_upper(e)
    if not eps <= arb(0.5):
        raise NotInGroup(f"‖MᵀM − I‖ ≥ {float(eps):.3g} (must be ≤ 1/2 to project)")
    bits = ctx.prec + 16
    below, above = arb(2) ** -(bits + 1), arb(2) ** -(bits - 1)  # exact powers of two
    total = power = _identity(n)  # read only: each step below makes a new matrix
    coeff = arb(1)
    k = 0
    bound = arb(1)
    while True:
        k += 1
        coeff = coeff * (arb(-1) / 2 - (k - 1)) / k
        power = power * e
        total = total + power * coeff
        bound = bound * eps
        if bound.is_zero():
            break
        upper = bound.abs_upper()
        # log₂(upper) < −bits, its float read only when upper is within a factor 2 of 2^−bits
        # (further out the comparisons with the exact powers of two decide it alike)
        if upper < below:
            break
        if not upper > above and float(upper.log_base(2)) < -bits:
            break
        if k > 4 * bits:
            raise Undetermined("polar series did not converge")
    tail = (bound * eps / (1 - eps)).abs_upper()
    pattern = zero_pattern(e)
    reach = closure(pattern, pattern)
    q = m * total
    # |M_ik|·‖T‖₂ per (i, k), summed over the k that reach column j (in k order)
    terms = [x.abs_upper() * tail for x in flat(m)]
    columns = [sum(1 << k for k in range(n) if reach[k] >> j & 1) for j in range(n)]
    errors: dict[tuple[int, int], arb | None] = {}  # the error ball, None when exactly 0
    out = []
    values = flat(q)
    for i in range(n):
        for j in range(n):
            value = values[i * n + j]
            key = (i, columns[j])
            if key not in errors:
                err = arb(0)
                for k in range(n):
                    if columns[j] >> k & 1:
                        err += terms[i * n + k]
                errors[key] = None if err.is_zero() else arb(0, err.abs_upper())
            spread = errors[key]
            out.append(value if spread is None else value + spread)
    return arb_mat(n, n, out)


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
