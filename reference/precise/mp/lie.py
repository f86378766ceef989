"""What every matrix Lie group shares: ad from the bracket, the Jacobians from its series.

ad(τ) is read off the commutator of the group's own hat matrices, column by column:
ad(τ) eᵢ = ([τ^, eᵢ^])^∨. The left Jacobian Σ ad(τ)ⁿ/(n+1)! is φ₁(ad) (``matrices.phi1``,
equal to the top-right block of expm([[ad, I], [0, 0]])); the right Jacobian is the same with
−ad; the inverses are matrix inverses. No closed form of any Jacobian is used.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mpmath

from reference.conventions import Convention
from reference.precise.mp.matrices import (
    Matrix,
    inverse,
    matmul,
    matmul_exact,
    phi1,
    sub,
    transpose,
)

Hat = Callable[[Convention, Sequence], Matrix]
Vee = Callable[[Convention, Matrix], list]


def ad(hat: Hat, vee: Vee, conv: Convention, tau: Sequence) -> Matrix:
    t = hat(conv, tau)
    dof = len(tau)
    cols = []
    for i in range(dof):
        e = hat(conv, [mpmath.mpf(int(i == j)) for j in range(dof)])
        cols.append(vee(conv, sub(matmul(t, e), matmul(e, t))))
    return transpose(cols)


def jl(hat: Hat, vee: Vee, conv: Convention, tau: Sequence) -> Matrix:
    return phi1(ad(hat, vee, conv, tau))


def jr(hat: Hat, vee: Vee, conv: Convention, tau: Sequence) -> Matrix:
    return phi1(ad(hat, vee, conv, [-x for x in tau]))


def jl_inv(hat: Hat, vee: Vee, conv: Convention, tau: Sequence) -> Matrix:
    return inverse(jl(hat, vee, conv, tau))


def jr_inv(hat: Hat, vee: Vee, conv: Convention, tau: Sequence) -> Matrix:
    return inverse(jr(hat, vee, conv, tau))


def adjoint(hat: Hat, vee: Vee, conv: Convention, dof: int, x: Matrix, x_inv: Matrix,
            factor=1) -> Matrix:
    """Ad(X) σ = (X σ^ X⁻¹)^∨, column by column on the basis, with X⁻¹ = ``factor``·``x_inv``
    as the caller gives it (the group's inverse formula on the exact input, so Ad = R only for
    an orthogonal R). The products are exact and ``factor`` is applied last, so a block that
    is skew or symmetric in exact arithmetic is so in the result, and its zeros are zeros."""
    cols = []
    for i in range(dof):
        e = hat(conv, [mpmath.mpf(int(i == j)) for j in range(dof)])
        m = matmul_exact(matmul_exact(x, e), x_inv)
        cols.append([+(factor * c) for c in vee(conv, m)])
    return transpose(cols)
