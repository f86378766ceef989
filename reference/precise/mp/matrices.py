"""Dense real matrices of ``mpf`` as lists of rows, and the few matrix functions the groups need.

``expm`` sums the exponential series after scaling by a power of two and squares back
(scaling and squaring, with the series itself rather than a Padé approximant); ``polar`` is the
Newton iteration X ← (X + X⁻ᵀ)/2 for the orthogonal polar factor (scaled far from the group);
``det_exact`` is the exact determinant of a small matrix; ``inverse`` is Gauss–Jordan
elimination with partial pivoting. All run at the caller's mpmath precision (raised inside
where the algorithm itself loses bits), so the caller controls accuracy with ``workdps``.
"""

from __future__ import annotations

from collections.abc import Sequence

import mpmath

from reference.precise.mp.errors import NotConvergedError, UndefinedError

Matrix = list[list[mpmath.mpf]]


class SingularMatrixError(UndefinedError):
    """A matrix that has to be inverted is exactly singular at the working precision."""


def zeros(rows: int, cols: int | None = None) -> Matrix:
    return [[mpmath.mpf(0)] * (rows if cols is None else cols) for _ in range(rows)]


def eye(n: int) -> Matrix:
    m = zeros(n)
    for i in range(n):
        m[i][i] = mpmath.mpf(1)
    return m


def from_rows(values: Sequence, rows: int, cols: int | None = None) -> Matrix:
    """A matrix from its row-major entries."""
    cols = rows if cols is None else cols
    if len(values) != rows * cols:
        raise ValueError(f"{len(values)} values for a {rows}×{cols} matrix")
    return [[mpmath.mpf(values[i * cols + j]) for j in range(cols)] for i in range(rows)]


def row_major(m: Matrix) -> list[mpmath.mpf]:
    return [x for row in m for x in row]


def transpose(m: Matrix) -> Matrix:
    return [list(col) for col in zip(*m)]


def matmul(a: Matrix, b: Matrix) -> Matrix:
    bt = transpose(b)
    return [[mpmath.fdot(row, col) for col in bt] for row in a]


def matmul_exact(a: Matrix, b: Matrix) -> Matrix:
    """A·B without rounding (exact sums of exact products): symmetric or skew results stay
    exactly symmetric or skew, and cancellation to zero gives zero."""
    bt = transpose(b)
    out = []
    for row in a:
        out_row = []
        for col in bt:
            total = mpmath.mpf(0)
            for x, y in zip(row, col):
                total = mpmath.fadd(total, mpmath.fmul(x, y, exact=True), exact=True)
            out_row.append(total)
        out.append(out_row)
    return out


def matvec(a: Matrix, v: Sequence[mpmath.mpf]) -> list[mpmath.mpf]:
    return [mpmath.fdot(row, v) for row in a]


def add(a: Matrix, b: Matrix) -> Matrix:
    return [[x + y for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]


def sub(a: Matrix, b: Matrix) -> Matrix:
    return [[x - y for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]


def scale(c, a: Matrix) -> Matrix:
    return [[c * x for x in row] for row in a]


def norm_inf(a: Matrix) -> mpmath.mpf:
    return max((mpmath.fsum(abs(x) for x in row) for row in a), default=mpmath.mpf(0))


def max_abs(a: Matrix) -> mpmath.mpf:
    """The largest |entry| (a cheap norm for convergence tests)."""
    return max((abs(x) for row in a for x in row), default=mpmath.mpf(0))


def block(rows: Sequence[Sequence[Matrix]]) -> Matrix:
    """Assemble a block matrix from a grid of matrices (each block row of equal heights)."""
    out: Matrix = []
    for block_row in rows:
        for i in range(len(block_row[0])):
            out.append([x for m in block_row for x in m[i]])
    return out


def sub_block(m: Matrix, r0: int, r1: int, c0: int, c1: int) -> Matrix:
    return [row[c0:c1] for row in m[r0:r1]]


def expm(a: Matrix) -> Matrix:
    """e^A = Σ Aⁿ/n!, by the series of A/2ᵏ squared k times."""
    n = len(a)
    norm = norm_inf(a)
    if norm == 0:
        return eye(n)
    # scale to ‖A/2ᵏ‖ ≤ 2⁻⁶: few series terms, and the k squarings cost k bits at most
    k = max(0, int(mpmath.floor(mpmath.log(norm, 2))) + 7)
    with mpmath.extraprec(k + 20):
        b = [[mpmath.ldexp(x, -k) for x in row] for row in a]
        total = add(eye(n), b)
        term = b
        tol = mpmath.ldexp(mpmath.mpf(1), -mpmath.mp.prec - 8)
        j = 1
        below = 0
        while below < 2:  # two terms in a row under the tolerance: the tail is negligible
            j += 1
            term = scale(mpmath.mpf(1) / j, matmul(term, b))
            total = add(total, term)
            below = below + 1 if max_abs(term) <= tol * max_abs(total) else 0
            if j > 10_000:
                raise NotConvergedError("exponential series did not converge")
        for _ in range(k):
            total = matmul(total, total)
        return [[+x for x in row] for row in total]


def phi1(a: Matrix) -> Matrix:
    """φ₁(A) = Σ Aⁿ/(n+1)! = ∫₀¹ e^{sA} ds, by the series of A/2ᵏ and k doublings
    φ₁(2B) = φ₁(B)(I + e^B)/2, e^{2B} = (e^B)², with e^B = I + B φ₁(B) (the same matrix as the
    top-right block of expm([[A, I], [0, 0]]), at a quarter of the cost)."""
    n = len(a)
    norm = norm_inf(a)
    if norm == 0:
        return eye(n)
    k = max(0, int(mpmath.floor(mpmath.log(norm, 2))) + 7)
    with mpmath.extraprec(k + 20):
        b = [[mpmath.ldexp(x, -k) for x in row] for row in a]
        total = eye(n)
        term = eye(n)
        tol = mpmath.ldexp(mpmath.mpf(1), -mpmath.mp.prec - 8)
        j = 1
        below = 0
        while below < 2:
            j += 1
            term = scale(mpmath.mpf(1) / j, matmul(term, b))
            total = add(total, term)
            below = below + 1 if max_abs(term) <= tol * max_abs(total) else 0
            if j > 10_000:
                raise NotConvergedError("φ₁ series did not converge")
        e = add(eye(n), matmul(b, total))
        half = mpmath.mpf(1) / 2
        for _ in range(k):
            total = scale(half, matmul(total, add(eye(n), e)))
            e = matmul(e, e)
        return [[+x for x in row] for row in total]


def phi1_block(a: Matrix, b: Matrix | None = None) -> Matrix:
    """The top-right block of expm([[A, I], [0, B]]) (B = 0 when omitted).

    For B = 0 this is Σ Aⁿ/(n+1)!; in general it is ∫₀¹ e^{(1−s)A} e^{sB} ds, the matrix that
    maps the translation part of a Lie-algebra element [A ρ; 0 B] to that of its exponential.
    """
    n = len(a)
    m = len(a[0]) if b is None else len(b)
    lower = zeros(m) if b is None else b
    big = block([[a, [[mpmath.mpf(int(i == j)) for j in range(m)] for i in range(n)]],
                 [zeros(m, n), lower]])
    return sub_block(expm(big), 0, n, n, n + m)


def inverse(a: Matrix, *, partial_pivoting: bool = False) -> Matrix:
    """A⁻¹ by Gauss–Jordan elimination, pivoting on the diagonal where it is not tiny.

    Keeping the diagonal pivot keeps exact zeros exact: the inverse of a block-triangular
    Jacobian is block-triangular to the last bit, not merely to the working precision. A row
    exchange happens only when the diagonal entry is below 2^(−prec/4) of its column, so the
    growth it allows costs at most a quarter of the working digits, which the caller's
    two-precision estimate sees. ``partial_pivoting``: always the largest entry of the column
    (``polar``, whose iteration must settle to 2⁸ units of its precision: a rotation with a
    1e-10 diagonal entry, near an Euler lock, would lose 32 bits to a kept pivot).
    """
    n = len(a)
    with mpmath.extraprec(10 + 2 * n):
        work = [list(row) + [mpmath.mpf(int(i == j)) for j in range(n)]
                for i, row in enumerate(a)]
        threshold = mpmath.ldexp(mpmath.mpf(1), -(mpmath.mp.prec // 4))
        for col in range(n):
            pivot = max(range(col, n), key=lambda r: abs(work[r][col]))
            if work[pivot][col] == 0:
                raise SingularMatrixError("singular matrix")
            if not partial_pivoting and abs(work[col][col]) >= threshold * abs(work[pivot][col]):
                pivot = col
            work[col], work[pivot] = work[pivot], work[col]
            p = work[col][col]
            work[col] = [x / p for x in work[col]]
            for r in range(n):
                if r != col and work[r][col] != 0:
                    f = work[r][col]
                    work[r] = [x - f * y for x, y in zip(work[r], work[col])]
        return [[+x for x in row[n:]] for row in work]


def solve(a: Matrix, v: Sequence[mpmath.mpf]) -> list[mpmath.mpf]:
    return matvec(inverse(a), v)


def det(a: Matrix) -> mpmath.mpf:
    """The determinant by elimination with partial pivoting (exactly 0 for a singular A)."""
    n = len(a)
    with mpmath.extraprec(10 + 2 * n):
        work = [list(row) for row in a]
        d = mpmath.mpf(1)
        for col in range(n):
            pivot = max(range(col, n), key=lambda r: abs(work[r][col]))
            if work[pivot][col] == 0:
                return mpmath.mpf(0)
            if pivot != col:
                work[col], work[pivot] = work[pivot], work[col]
                d = -d
            p = work[col][col]
            d *= p
            for r in range(col + 1, n):
                f = work[r][col] / p
                work[r] = [x - f * y for x, y in zip(work[r], work[col])]
        return +d


def det_exact(a: Matrix) -> mpmath.mpf:
    """The exact determinant of a 1×1, 2×2 or 3×3 matrix (cofactor expansion with exact
    products and sums, whatever the working precision): exactly 0 only for a singular one."""
    n = len(a)

    def mul(*xs):
        out = mpmath.mpf(1)
        for x in xs:
            out = mpmath.fmul(out, x, exact=True)
        return out

    def total(*xs):
        out = mpmath.mpf(0)
        for x in xs:
            out = mpmath.fadd(out, x, exact=True)
        return out

    if n == 1:
        return a[0][0]
    if n == 2:
        return total(mul(a[0][0], a[1][1]), -mul(a[0][1], a[1][0]))
    if n == 3:
        return total(*(mul(a[0][j], total(mul(a[1][(j + 1) % 3], a[2][(j + 2) % 3]),
                                          -mul(a[1][(j + 2) % 3], a[2][(j + 1) % 3])))
                       for j in range(3)))
    raise ValueError(f"det_exact takes at most 3×3, got {n}×{n}")


POLAR_SCALE_OFF = mpmath.mpf(2) ** -6
"""``polar`` scales its Newton steps only while the Frobenius scale is off 1 by more than this
(so an input near the orthogonal group takes the unscaled iteration)."""


def polar(a: Matrix) -> Matrix:
    """The orthogonal factor Q of the polar decomposition A = Q H (H symmetric positive).

    Newton's iteration X ← (X + X⁻ᵀ)/2 converges quadratically to Q for any non-singular A;
    it runs 20 bits above the working precision and stops when no entry changes by more than
    2⁸ units of that precision, relative to itself or absolutely (Q's entries are at most 1).
    So Q is accurate to the working precision relatively in every entry above 2⁻¹², and
    absolutely to 2⁻¹² of it in the smaller ones: an entry near zero (a product of an input's
    small entries, say) carries the iteration's rounding noise, which a relative test alone
    would never see settle. The callers' precision loops (``_estimate``) raise the precision
    until the digits they hand out are settled.

    Far from the group (3·R, 10⁻³⁰⁰·R, a condition number of 10¹⁵) the step is the scaled one
    X ← (γX + (γX)⁻ᵀ)/2 with Higham's γ = (‖X⁻¹‖_F/‖X‖_F)^(1/2), which has the same limit (for
    X = U D Vᵀ it maps D to (γD + (γD)⁻¹)/2) and takes a few steps where the unscaled one
    would take about log₂ of the scale; once γ is within ``POLAR_SCALE_OFF`` of 1 the steps
    are unscaled again.
    """
    x = a
    with mpmath.extraprec(20):
        tol = mpmath.ldexp(mpmath.mpf(1), -mpmath.mp.prec + 8)
        scaling = True
        for _ in range(200):
            inv_t = transpose(inverse(x, partial_pivoting=True))
            if scaling:
                gamma = mpmath.sqrt(mpmath.sqrt(_frob2(inv_t) / _frob2(x)))
                scaling = abs(gamma - 1) > POLAR_SCALE_OFF
            if scaling:
                nxt = scale(mpmath.mpf(1) / 2, add(scale(gamma, x), scale(1 / gamma, inv_t)))
                x = nxt
                continue
            nxt = scale(mpmath.mpf(1) / 2, add(x, inv_t))
            done = all(
                abs(u - v) <= tol * max(abs(v), 1)
                for ru, rv in zip(x, nxt)
                for u, v in zip(ru, rv)
            )
            x = nxt
            if done:
                return [[+v for v in row] for row in x]
    raise NotConvergedError("polar iteration did not converge")


def _frob2(a: Matrix) -> mpmath.mpf:
    return mpmath.fsum(x * x for row in a for x in row)
