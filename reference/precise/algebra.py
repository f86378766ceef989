"""Generic Lie-algebra machinery, straight from the definitions.

Every group supplies hat (τ ↦ τ^, a matrix) and vee (its inverse on the algebra). From these:

``ad(τ)``               ad(τ) σ = [τ^, σ^]^∨, column by column on the basis
``left_jacobian(τ)``    J_l = Σ ad(τ)ⁿ/(n+1)!, the top-right block of expm([[ad(τ), I], [0, 0]])
``right_jacobian(τ)``   J_r(τ) = J_l(−τ)
``adjoint(X, X⁻¹)``     Ad(X) σ = (X σ^ X⁻¹)^∨
``translation_block``   Σ_{n≥1} Σ_{i+j=n−1} Aⁱ cʲ / n!: t = W ρ in expm([[A, ρ], [0, c]]),
                        the top-right block of expm([[A, I], [0, c I]])

Arb's ``arb_mat.exp`` is a certified enclosure of the matrix exponential, so these are certified
too; they serve where no derived closed form is wired in (see each group module). Its error
bound covers every entry, so ``expm`` and ``inverse`` put back the exact zeros the definition
forces: entry (i, j) of Σ Xᵏ/k! (and of X⁻¹, a polynomial in X) can be non-zero only where
i = j or some power of X's zero pattern reaches it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from flint import arb, arb_mat

from reference.precise import linalg as la
from reference.precise.layout import jacobian_out, tangent_in


@dataclass(frozen=True)
class Algebra:
    dof: int
    hat: Callable[[Sequence[arb]], arb_mat]
    vee: Callable[[arb_mat], list[arb]]

    def basis(self) -> list[arb_mat]:
        """hat of each unit tangent: exact 0/1 matrices, made once per algebra (read only)."""
        hit = _BASES.get(id(self))
        if hit is None or hit[0] is not self:
            out = []
            for i in range(self.dof):
                e = [arb(0)] * self.dof
                e[i] = arb(1)
                out.append(self.hat(e))
            hit = _BASES[id(self)] = (self, out)
        return hit[1]


_BASES: dict[int, tuple[Algebra, list[arb_mat]]] = {}


def _reach(m: arb_mat) -> list[int]:
    """Where I or some power of a matrix with m's exact-zero pattern can be non-zero, row i as
    a bit set (bit j: entry (i, j))."""
    n = m.nrows()
    pattern = la.zero_pattern(m)
    return la.closure(pattern, [pattern[i] | (1 << i) for i in range(n)])


def _masked(m: arb_mat, reach: list[int]) -> arb_mat:
    n = m.nrows()
    if all(row == (1 << n) - 1 for row in reach):
        return m
    zero = arb(0)
    entries = la.flat(m)
    return arb_mat(n, n, [entries[i * n + j] if reach[i] >> j & 1 else zero
                          for i in range(n) for j in range(n)])


def expm(x: arb_mat) -> arb_mat:
    """Certified expm(x), with the entries the zero pattern of x forces to 0 exactly 0."""
    return _masked(x.exp(), _reach(x))


def ad(alg: Algebra, tau: Sequence[arb]) -> arb_mat:
    x = alg.hat(tau)
    cols = [alg.vee(x * e - e * x) for e in alg.basis()]
    n = alg.dof
    return arb_mat(n, n, [cols[j][i] for i in range(n) for j in range(n)])


def left_jacobian(alg: Algebra, tau: Sequence[arb]) -> arb_mat:
    n = alg.dof
    big = la.block([[ad(alg, tau), la.eye(n)], [la.zeros(n, n), la.zeros(n, n)]])
    return la.sub(expm(big), 0, n, n, n)


def right_jacobian(alg: Algebra, tau: Sequence[arb]) -> arb_mat:
    return left_jacobian(alg, [-t for t in tau])


def adjoint(alg: Algebra, x: arb_mat, x_inv: arb_mat) -> arb_mat:
    cols = [alg.vee(x * e * x_inv) for e in alg.basis()]
    n = alg.dof
    return arb_mat(n, n, [cols[j][i] for i in range(n) for j in range(n)])


def translation_block(a: arb_mat, c: arb) -> arb_mat:
    n = a.nrows()
    big = la.block([[a, la.eye(n)], [la.zeros(n, n), la.eye(n) * c]])
    return la.sub(expm(big), 0, n, n, n)


def inverse(m: arb_mat) -> arb_mat:
    """The certified inverse; a singular or undecided matrix raises ``Undetermined``."""
    try:
        return _masked(m.inv(), _reach(m))
    except ZeroDivisionError:
        raise la.Undetermined("matrix not provably invertible at this precision") from None


def jacobian_op(group: str, algebra_of: Callable, sign: int, inv: bool) -> Callable:
    """The op J_l (sign +1) or J_r(τ) = J_l(−τ) (sign −1), or its inverse, from the definition
    Σ ad(τ)ⁿ/(n+1)! in ``algebra_of(cx)`` (the generic path shared by the groups)."""

    def fn(args, cx):
        tau = tangent_in(group, cx.conv, args[0])
        if sign < 0:
            tau = [-t for t in tau]
        j = left_jacobian(algebra_of(cx), tau)
        return jacobian_out(group, cx.conv, inverse(j) if inv else j), False

    return fn


def at_log(log_fn: Callable, jacobian_fn: Callable) -> Callable:
    """The op J(Log X) of an element: the group's own certified principal Log (a ball, in the
    convention's tangent order) fed to its own certified Jacobian op, which takes that order;
    the Log's branch-cut flag is kept (J_r⁻¹(−φ) = J_l⁻¹(φ): the two branches differ)."""

    def fn(args, cx):
        tau, cut = log_fn(args, cx)
        j, _ = jacobian_fn([tau], cx)
        return j, cut

    return fn


def with_log_jacobians(table: dict[str, Callable]) -> dict[str, Callable]:
    """``table`` with jl_inv_log = J_l⁻¹(Log X) and jr_inv_log = J_r⁻¹(Log X) added."""
    return {**table, "jl_inv_log": at_log(table["log"], table["jl_inv"]),
            "jr_inv_log": at_log(table["log"], table["jr_inv"])}


def manifold_ops(table: dict[str, Callable]) -> dict[str, Callable]:
    """⊕, ⊖ and interpolation (``reference.ops``) from the group's own certified exp, log,
    compose and inverse, on balls: nothing is rounded between the steps, so the result is
    certified like each step. Elements, tangents and the scalar t are in the convention's
    layout throughout (scaling a tangent by t moves no entry); Log's branch-cut flag is kept
    (rminus and interpolate are on the cut where X⁻¹Y is a half-turn)."""
    exp, log, compose, inverse = (table[k] for k in ("exp", "log", "compose", "inverse"))

    def rplus(args, cx):
        x, tau = args
        return compose([x, exp([tau], cx)[0]], cx)[0], False

    def lplus(args, cx):
        x, tau = args
        return compose([exp([tau], cx)[0], x], cx)[0], False

    def rminus(args, cx):
        y, x = args
        return log([compose([inverse([x], cx)[0], y], cx)[0]], cx)

    def lminus(args, cx):
        y, x = args
        return log([compose([y, inverse([x], cx)[0]], cx)[0]], cx)

    def interpolate(args, cx):
        x, y, (t,) = args
        tau, cut = rminus([y, x], cx)
        return compose([x, exp([[t * c for c in tau]], cx)[0]], cx)[0], cut

    return {"rplus": rplus, "lplus": lplus, "rminus": rminus, "lminus": lminus,
            "interpolate": interpolate}


def with_derived_ops(table: dict[str, Callable]) -> dict[str, Callable]:
    """``table`` with the Log Jacobians at an element and the manifold operations added."""
    table = with_log_jacobians(table)
    return {**table, **manifold_ops(table)}
