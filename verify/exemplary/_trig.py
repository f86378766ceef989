"""sin and cos of a double-double angle x + dx in float64, from + − × ÷ alone.

SO(3) and S³ Exp need sin and cos of θ + δ, θ = fl(‖φ‖) and δ its rounding error. numpy's
float64 ``sin`` and ``cos`` take θ alone (δ then costs a first-order correction of every
coefficient), take 0.7 ms per 10⁵ points each, and round as the CPU's SIMD loops do. Here:

reduction   x + dx = n·π/2 + (y₀ + y₁), |y₀ + y₁| ≲ π/4, n = rint(x·2/π), by π/2 in three parts
            (Cody and Waite): P₁ and P₂ of 33 bits, so n·P₁ and n·P₂ are exact for n < 2²⁰,
            and x − n·P₁ is exact (Sterbenz); −n·P₂, −n·P₃ and dx are added by exact
            two-sums and their errors summed into y₁ (x + dx may lie as close to a multiple
            of π/2 as it likes: the cancellation is exact). P₁ + P₂ + P₃ is π/2 to 2⁻¹²⁰
            relative (checked against mpmath in the tests): the reduced angle is good to far
            below θ's own rounding.
kernels     sin and cos of y₀ + y₁ on |y| ≤ π/4 by the minimax polynomials of fdlibm's
            ``__kernel_sin`` and ``__kernel_cos`` (their error below 2⁻⁵⁸ on that range, the
            tail y₁ taken to first order), then the quadrant n mod 4 picks ± sin or ± cos.

Valid for 0 ≤ x < ``LARGE`` = 2²⁰ (n < 2²⁰) with |dx| ≤ ulp(x); ``small(x)`` says where. The
callers take numpy's path at the other points (rotation vectors longer than 10⁶, ∞, NaN).

Every step is an IEEE-rounded + − × ÷ or an exact rint, the same on every CPU, and the C
kernel (``verify.exemplary.native``) does the same steps in the same order: both give the
same bits. The quadrant picks go by the bits, not by branches.
"""

from __future__ import annotations

import numpy as np

from verify.exemplary import _rotation as rot

LARGE = 2.0**20
"""The reduction is exact for x below this (n < 2²⁰)."""

TWO_OVER_PI = 6.36619772367581382433e-01
P1 = 1.57079632673412561417e+00     # π/2 to 33 bits
P2 = 6.07710050630396597660e-11     # the next 33 bits
P3 = 2.02226624879595063154e-21     # π/2 − P1 − P2, rounded

# fdlibm's k_sin.c and k_cos.c (FreeBSD msun), |x| ≤ π/4
S1 = -1.66666666666666324348e-01
S2 = 8.33333333332248946124e-03
S3 = -1.98412698298579493134e-04
S4 = 2.75573137070700676789e-06
S5 = -2.50507602534068634195e-08
S6 = 1.58969099521155010221e-10
C1 = 4.16666666666666019037e-02
C2 = -1.38888888888741095749e-03
C3 = 2.48015872894767294178e-05
C4 = -2.75573143513906633035e-07
C5 = 2.08757232129817482790e-09
C6 = -1.13596475577881948265e-11


def small(x: np.ndarray) -> np.ndarray:
    """Where the reduction is exact: 0 ≤ x < LARGE (False at NaN)."""
    return x < LARGE


# Every function below writes its steps with ``out=`` into the rows of one work block
# (``_rotation.scratch``): at 10⁵ points a fresh array per step is 0.8 MB that the allocator
# maps and the kernel faults in afresh, which cost more than the arithmetic. The steps are the
# expressions in the comments, in their order; the C kernel writes them as expressions.

def reduce(x: np.ndarray, dx: np.ndarray, w: np.ndarray | None = None):
    """(q, y₀, y₁): x + dx = n·π/2 + y₀ + y₁ with q = n mod 4 (as floats 0..3); rows of ``w``
    (12 rows, or a fresh block)::

        n = rint(x·(2/π));  r₁ = x − n·P₁ (exact)
        hi, e₁ = two_sum(r₁, −(n·P₂));  hi, e₂ = two_sum(hi, −(n·P₃));  hi, e₃ = two_sum(hi, dx)
        y₀, y₁ = two_sum(hi, (e₁ + e₂) + e₃);  q = n − 4·⌊n·¼⌋
    """
    w = rot.scratch(12, x) if w is None else w
    n, t, r1, hi, e1, u, e2, e3, y0, y1, q, v = w[:12]
    np.multiply(x, TWO_OVER_PI, out=n)
    np.rint(n, out=n)
    np.multiply(n, P1, out=t)
    np.subtract(x, t, out=r1)
    np.multiply(n, P2, out=t)
    np.negative(t, out=t)
    rot._two_sum_into(r1, t, hi, e1, u, v)
    np.multiply(n, P3, out=t)
    np.negative(t, out=t)
    rot._two_sum_into(hi, t, r1, e2, u, v)       # hi now in r1
    rot._two_sum_into(r1, dx, hi, e3, u, v)      # and back in hi
    e1 += e2
    e1 += e3
    rot._two_sum_into(hi, e1, y0, y1, u, v)
    np.multiply(n, 0.25, out=q)
    np.floor(q, out=q)
    q *= 4
    np.subtract(n, q, out=q)
    return q, y0, y1


def kernel_sin(y0, y1, w: np.ndarray | None = None):
    """sin(y₀ + y₁) = y₀ + lo, unrounded (fdlibm's sum, its last addition left to the caller);
    rows of ``w`` (4)::

        z = y₀²;  v = z·y₀;  r = S₂ + z(S₃ + z(S₄ + z(S₅ + z·S₆)))
        lo = −((z·(½y₁ − v·r) − y₁) − v·S₁)
    """
    w = rot.scratch(4, y0) if w is None else w
    z, v, r, lo = w[:4]
    np.multiply(y0, y0, out=z)
    np.multiply(z, y0, out=v)
    np.multiply(z, S6, out=r)
    for c in (S5, S4, S3):
        r += c
        r *= z
    r += S2
    np.multiply(y1, 0.5, out=lo)
    r *= v                                       # v·r
    lo -= r
    lo *= z
    lo -= y1
    np.multiply(v, S1, out=v)
    lo -= v
    np.negative(lo, out=lo)
    return y0, lo


def kernel_cos(y0, y1, w: np.ndarray | None = None):
    """cos(y₀ + y₁) = hi + lo, unrounded (as ``kernel_sin``); rows of ``w`` (5)::

        z = y₀²;  w = z²;  r = z(C₁ + z(C₂ + z·C₃)) + (w·w)(C₄ + z(C₅ + z·C₆))
        hz = ½z;  hi = 1 − hz;  lo = ((1 − hi) − hz) + (z·r − y₀·y₁)
    """
    w = rot.scratch(5, y0) if w is None else w
    z, p, r, hi, lo = w[:5]
    np.multiply(y0, y0, out=z)
    np.multiply(z, C3, out=r)
    r += C2
    r *= z
    r += C1
    r *= z                                       # z(C₁ + z(C₂ + z·C₃))
    np.multiply(z, C6, out=p)
    p += C5
    p *= z
    p += C4
    np.multiply(z, z, out=lo)                    # w
    lo *= lo                                     # w·w
    p *= lo
    r += p
    np.multiply(z, 0.5, out=p)                   # hz
    np.subtract(1.0, p, out=hi)
    np.subtract(1.0, hi, out=lo)
    lo -= p                                      # (1 − hi) − hz
    r *= z                                       # z·r
    np.multiply(y0, y1, out=p)
    r -= p
    lo += r
    return hi, lo


def sin_cos_parts(x: np.ndarray, dx: np.ndarray, cos: bool = True):
    """(sin_hi, sin_lo, cos_hi, cos_lo): sin(x + dx) = sin_hi + sin_lo and cos likewise, each
    pair the kernel's before its last rounding, for float64 x in [0, LARGE) (cos_hi and cos_lo
    None unless ``cos``). A quotient sin/(x + dx) near 1 (small x) takes the pair (``over``):
    rounded first, sin would carry dx's share of its rounding into the quotient, up to an ulp
    of 1. The quadrant q picks (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s)."""
    w = rot.scratch(27, x)
    with np.errstate(invalid="ignore", over="ignore"):    # the points past LARGE, ∞, NaN
        q, y0, y1 = reduce(x, dx, w[:12])
        sh, sl = kernel_sin(y0, y1, w[12:16])
        ch, cl = kernel_cos(y0, y1, w[16:21])
    odd = rot.bit_mask((q == 1) | (q == 3), w[21])          # picks by the bits, not branches
    sign, out = w[22], w[23:27]

    def pick(k, a, b):                                      # out[k] = b where q is odd, else a
        np.copyto(out[k], a)
        rot.select_bits(odd, b, out[k])
        out[k] *= sign

    np.multiply(q >= 2, -2.0, out=sign)                     # + + − −
    sign += 1.0
    pick(0, sh, ch)                                         # s, c, s, c
    pick(1, sl, cl)
    if not cos:
        return out[0], out[1], None, None
    np.multiply((q == 1) | (q == 2), -2.0, out=sign)        # + − − +
    sign += 1.0
    pick(2, ch, sh)                                         # c, s, c, s
    pick(3, cl, sl)
    return out[0], out[1], out[2], out[3]


def sin_cos(x: np.ndarray, dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sin(x + dx), cos(x + dx)) for float64 x in [0, LARGE) (see the module docstring)."""
    sh, sl, ch, cl = sin_cos_parts(x, dx)
    return sh + sl, ch + cl


def over(num: np.ndarray, num_lo: np.ndarray, x: np.ndarray,
         dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(num + num_lo)/(x + dx) as hi + lo, hi = fl((num + num_lo)/x) and lo its correction to
    first order in dx: the remainder num + num_lo − hi·x is formed exactly (Dekker's product;
    num − p and its sum with num_lo cancel exactly, by Sterbenz), so hi + lo carries no
    rounding of its own beyond ~eps² (|num_lo| ≤ |num|/4, x > 0, finite, not near overflow)::

        hi = (num + num_lo)/x;  p, e = two_product(hi, x)
        lo = ((((num − p) + num_lo) − e) − hi·dx)/x
    """
    w = rot.scratch(8, x)
    hi, lo, p, e = w[:4]
    np.add(num, num_lo, out=hi)
    hi /= x
    rot.two_product_into(hi, x, p, e, w[4:8])
    np.subtract(num, p, out=lo)
    lo += num_lo
    lo -= e
    np.multiply(hi, dx, out=p)
    lo -= p
    lo /= x
    return hi, lo
