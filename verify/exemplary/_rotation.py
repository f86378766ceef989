"""Shared pieces of the rotation groups: norms without underflow, I + aΦ + bΦ², cofactors.

Arrays are batched: a vector batch is (n, 3), a matrix batch (n, 9) row-major, as in
``reference.ops``. Everything computes in the dtype of its input. The long chains (θ and its
rounding error, I + aΦ + bΦ²) write their steps into the rows of one work block (``scratch``,
``columns``) and pick between two forms by the bits (``select_into``): the same operations in
the same order as written out, without a fresh array per step or a branch per element.
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _wide as wide

_UNDERFLOW = {"float64": 1e-150, "float32": 1e-18}
"""Below this norm the sum of squares may have lost bits to underflow."""


def norm3(v: np.ndarray) -> np.ndarray:
    """‖v‖ for a batch (n, 3) without underflow: sqrt of the sum of squares, and hypot (slow
    but scaled) where that is small enough to have lost bits to subnormal squares."""
    out = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
    low = out < _UNDERFLOW[v.dtype.name]
    if low.any():
        w = v[low]
        out[low] = wide.hypot(wide.hypot(w[:, 0], w[:, 1]), w[:, 2])
    return out


_SPLIT = {"float64": 2.0**27 + 1, "float32": 2.0**12 + 1}


def scratch(rows: int, like: np.ndarray) -> np.ndarray:
    """``rows`` contiguous work vectors of len(like) in its dtype, as one allocation.

    A batch op of a few dozen numpy steps otherwise allocates a fresh array per step: at 10⁵
    points each is 0.8 MB, which the allocator maps afresh and the kernel faults in page by
    page (``norm3_split`` at 10⁵ points in float64: 9.5 ms with an array per step, 2.0 ms in
    one block). One block of several megabytes is mapped once (numpy asks for huge pages from
    4 MB) and the steps write into its rows with ``out=``."""
    return np.empty((rows, like.shape[0]), dtype=like.dtype)


def columns(v: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """The columns of a batch (n, k) as k contiguous rows (into ``rows`` when given): a strided
    column costs every later step on it half as much again."""
    out = np.empty((v.shape[1], v.shape[0]), dtype=v.dtype) if rows is None else rows
    np.copyto(out, v.T)
    return out


def rows_times(v: np.ndarray, k: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """k_i v_i for a batch v (n, m) and k (n,), one column at a time: the broadcast
    ``k[:, None] * v`` runs numpy's inner loop along each row of m, once per point (into
    S³'s (n, 3) vector part at 10⁵ points: 0.52 ms broadcast, 0.20 ms by columns). ``out``
    may be v."""
    out = np.empty_like(v) if out is None else out
    for j in range(v.shape[1]):
        np.multiply(v[:, j], k, out=out[:, j])
    return out


def _two_square_into(a, p, e, t, u):
    """a² = p + e exactly (Dekker's product, no FMA needed), into p and e; t, u are work."""
    np.multiply(a, _SPLIT[a.dtype.name], out=t)
    np.subtract(t, a, out=u)
    ah = np.subtract(t, u, out=t)
    al = np.subtract(a, ah, out=u)
    np.multiply(a, a, out=p)
    np.multiply(ah, ah, out=e)
    np.subtract(e, p, out=e)
    np.multiply(ah, al, out=ah)
    ah *= 2
    e += ah
    np.multiply(al, al, out=al)
    e += al


def _two_sum_into(a, b, s, f, t, u):
    """a + b = s + f exactly (Knuth's two-sum), into s and f (s may be a); t, u are work."""
    np.add(a, b, out=t)                    # s
    bb = np.subtract(t, a, out=f)          # bb = s − a
    np.subtract(t, bb, out=u)              # s − bb
    np.subtract(a, u, out=u)               # a − (s − bb)
    np.subtract(b, bb, out=f)              # b − bb
    np.add(u, f, out=f)
    np.copyto(s, t)


def _two_sum(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def norm3_split(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ, δ) with θ = fl(‖v‖) and θ + δ = ‖v‖ to about eps²: the rounding of θ itself costs
    up to θ·eps/2 in every function of θ, which at θ near 2π is more than an eps of the result.
    Where the squares underflow (subnormal φ) θ comes out 0: every coefficient there equals its
    value at 0 to well within rounding, so only callers that need θ itself use ``norm3``.

    The steps are Dekker's squares (``_two_square_into``) and Knuth's sums (``_two_sum_into``,
    the same steps as ``_two_sum``), written into the rows of one block (``scratch``); θ and δ
    are two of its rows."""
    w = scratch(12, v)
    x = columns(v, w[:3])
    p, e, t, u = w[3:6], w[6:9], w[9], w[10]
    for i in range(3):
        _two_square_into(x[i], p[i], e[i], t, u)
    f1, f2 = x[0], x[1]                    # the components are no longer needed
    s = p[0]
    _two_sum_into(p[0], p[1], s, f1, t, u)
    _two_sum_into(s, p[2], s, f2, t, u)
    err = e[0]
    err += e[1]
    e[2] += f1
    err += e[2]
    err += f2                              # ((e0 + e1) + (e2 + f1)) + f2
    theta, delta = w[11], w[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        np.sqrt(s, out=theta)
        t2, te = p[1], p[2]
        _two_square_into(theta, t2, te, t, u)
        np.subtract(s, t2, out=delta)
        delta -= te
        delta += err
        np.multiply(theta, 2, out=t)
        delta /= t                         # ((s − t²) − te + err) / (2θ)
    np.copyto(delta, 0, where=np.logical_not(theta > 0))
    return theta, delta


def two_product_into(a, b, p, e, w):
    """a·b = p + e exactly (Dekker, no FMA; a and b not near overflow), into the rows p and e
    (distinct from a and b), with w four work rows::

        c = a·s;  ah = c − (c − a);  al = a − ah;  d = b·s;  bh = d − (d − b);  bl = b − bh
        p = a·b;  e = (((ah·bh − p) + ah·bl) + al·bh) + al·bl          (s: ``_SPLIT``)
    """
    split = _SPLIT[np.result_type(a, b).name]
    ah, al, t, acc = w[:4]
    np.multiply(a, split, out=t)
    np.subtract(t, a, out=ah)
    np.subtract(t, ah, out=ah)                   # c − (c − a)
    np.subtract(a, ah, out=al)
    np.multiply(b, split, out=t)
    np.subtract(t, b, out=e)
    np.subtract(t, e, out=t)                     # bh = d − (d − b)
    np.subtract(b, t, out=e)                     # bl
    np.multiply(a, b, out=p)
    np.multiply(ah, t, out=acc)                  # ah·bh
    acc -= p
    ah *= e                                      # ah·bl
    acc += ah
    t *= al                                      # al·bh
    acc += t
    al *= e                                      # al·bl
    np.add(acc, al, out=e)
    return p, e


def _two_product(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """a·b = p + e exactly (Dekker, no FMA); a and b must not be near overflow."""
    shape = np.broadcast_shapes(np.shape(a), np.shape(b))
    w = np.empty((6, *shape), dtype=np.result_type(a, b))
    return two_product_into(a, b, w[0], w[1], w[2:])


def dot3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a·b for batches (n, 3)."""
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def dot_accurate(pairs, addend: np.ndarray | None = None) -> np.ndarray:
    """Σ aᵢbᵢ (+ addend) over ``pairs`` of arrays, as if computed in twice the precision and
    rounded once (Ogita, Rump and Oishi's Dot2): no loss when the terms cancel."""
    s, err = None, None
    for a, b in pairs:
        p, e = _two_product(a, b)
        if s is None:
            s, err = p, e
        else:
            s, f = _two_sum(s, p)
            err = err + (e + f)
    if addend is not None:
        s, f = _two_sum(s, addend)
        err = err + f
    return s + err


def dot3_accurate(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a·b for batches (n, 3) by ``dot_accurate``."""
    return dot_accurate([(a[:, j], b[:, j]) for j in range(3)])


def affine_accurate(m: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """M v + t for row-major M (n, k·k), v and t (n, k), each row by ``dot_accurate``: the
    translation of X·Y and of X·p, where R t₂ and t₁ may cancel (X·Y near the identity)."""
    k = v.shape[1]
    out = np.empty_like(t)
    for i in range(k):
        out[:, i] = dot_accurate([(m[:, i * k + j], v[:, j]) for j in range(k)], t[:, i])
    return out


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for batches (n, 3)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


_BITS = {"float64": np.int64, "float32": np.int32}


def select_into(mask: np.ndarray, a: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """out ← where(mask, a, out), by the bits (out ^= (a ^ out) & −mask): ``np.where`` and
    masked copies branch per element, and on a mask with no pattern (a random axis picks the
    diagonal form) the mispredictions cost 15× this. ``work`` is a row of the same size."""
    select_bits(bit_mask(mask, work), a, out)


def bit_mask(mask: np.ndarray, work: np.ndarray) -> np.ndarray:
    """−mask as integers as wide as ``work``'s floats (all ones where mask), in ``work``: for
    ``select_bits``, once for several selects on one mask."""
    m = work.view(_BITS[work.dtype.name])
    np.copyto(m, mask)
    np.negative(m, out=m)
    return m


def select_bits(m: np.ndarray, a: np.ndarray, out: np.ndarray) -> None:
    """out ← a where the ``bit_mask`` m is set, out elsewhere."""
    bits = m.dtype
    d = np.bitwise_xor(a.view(bits), out.view(bits))
    d &= m
    np.bitwise_xor(out.view(bits), d, out=out.view(bits))


def polynomial_in_phi(phi: np.ndarray, c0, c1, c2, outer=None,
                      out: np.ndarray | None = None) -> np.ndarray:
    """c0·I + c1·Φ + c2·Φ² (Φ = φ^), row-major (n, 9); c0 and c1 may be scalars.

    The diagonal of Φ² is taken as −(φ_j² + φ_k²), not φ_i² − θ², which would cancel. With
    ``outer`` = c0 − c2θ² given (cos θ for R), a diagonal entry whose φ_i² is the smaller part
    of θ² is taken as outer + c2 φ_i² instead, so the c2 term on the diagonal never exceeds
    c2θ²/2 (near θ = π, c2(φ_j² + φ_k²) reaches 2 and carries the rounding of c2 twice over).
    ``out``, an (n, 3, 3) array (a view into a larger element, say), receives the matrix.

    The entries are formed from contiguous rows of one block (``scratch``) and written into
    the matrix as they come: the same operations, one at a time, as on the columns of φ.
    """
    w = scratch(9, phi)
    x, y, z = columns(phi, w[:3])
    squares = w[3:6]
    np.multiply(x, x, out=squares[0])
    np.multiply(y, y, out=squares[1])
    np.multiply(z, z, out=squares[2])
    t, u = w[6], w[7]
    m = np.empty((phi.shape[0], 3, 3), dtype=phi.dtype) if out is None else out
    for i, (j, k) in enumerate(((1, 2), (0, 2), (0, 1))):
        rest = np.add(squares[j], squares[k], out=t)
        if outer is not None:
            # outer + c2 φ_i² where φ_i² < the rest, else c0 − c2·rest
            mask = squares[i] < rest
        np.multiply(c2, rest, out=t)
        ii = np.subtract(c0, t, out=t)
        if outer is not None:
            np.multiply(c2, squares[i], out=u)
            u += outer
            select_into(mask, u, ii, w[8])
        m[:, i, i] = ii
    # the pairs c2·(ab) ± c1·c at (plus, minus): m10, m01 from xy and z; m02, m20 from xz
    # and y; m21, m12 from yz and x
    for a, b, c, plus, minus in ((x, y, z, (1, 0), (0, 1)), (x, z, y, (0, 2), (2, 0)),
                                 (y, z, x, (2, 1), (1, 2))):
        np.multiply(a, b, out=t)
        t *= c2
        np.multiply(c1, c, out=u)
        np.add(t, u, out=m[:, plus[0], plus[1]])
        np.subtract(t, u, out=m[:, minus[0], minus[1]])
    return m.reshape(-1, 9) if out is None else out


def cofactor(m: np.ndarray) -> np.ndarray:
    """cof(M) = det(M) M⁻ᵀ for a batch (n, 9): (M a^ Mᵀ)^∨ = cof(M) a, which is M itself when M
    is orthogonal with det +1. Row i is the cross product of rows i+1 and i+2."""
    r = m.reshape(-1, 3, 3)
    out = np.empty_like(r)
    out[:, 0] = cross(r[:, 1], r[:, 2])
    out[:, 1] = cross(r[:, 2], r[:, 0])
    out[:, 2] = cross(r[:, 0], r[:, 1])
    return out.reshape(-1, 9)


def matmul3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A·B for row-major batches (n, 9)."""
    return wide.matmul(a.reshape(-1, 3, 3), b.reshape(-1, 3, 3)).reshape(-1, 9)


def matvec3(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A·v for a row-major batch (n, 9) and vectors (n, 3)."""
    return np.einsum("nij,nj->ni", a.reshape(-1, 3, 3), v)


def transpose3(a: np.ndarray) -> np.ndarray:
    return a.reshape(-1, 3, 3).transpose(0, 2, 1).reshape(-1, 9)


def axis_angle_of(phi: np.ndarray) -> np.ndarray:
    """[φ/θ, θ] (n, 4) of rotation vectors, θ = ‖φ‖; [eₓ, 0] where φ = 0 (any axis is right
    there)."""
    theta = norm3(phi)
    out = np.zeros((phi.shape[0], 4), dtype=phi.dtype)
    out[:, 0] = 1
    some = theta > 0
    out[some, :3] = phi[some] / theta[some, None]
    out[:, 3] = theta
    return out


def unit(v: np.ndarray) -> np.ndarray:
    """v/‖v‖ for non-zero rows, first scaled by a power of two (exact) so that the largest
    component is in [1, 2): a subnormal v keeps every bit of its direction."""
    top = np.max(np.abs(v), axis=1)
    _, e = np.frexp(np.where(top > 0, top, 1))
    w = np.ldexp(v, (1 - e)[:, None])
    return w / norm3(w)[:, None]
