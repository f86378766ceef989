"""An independent reference backend in mpmath: every operation of ``reference.ops`` evaluated
from the exponential series and matrix algebra at raised precision, without the closed forms.

Routes (chosen to differ from the Arb backend's, which evaluates the derived closed forms of
``reference.symbolic`` where they are wired in):

- Exp: the exponential series of the Lie-algebra matrix, summed after scaling by 2⁻ᵏ and
  squared back (``matrices.expm``); S³ through the 4×4 left-multiplication matrix.
- Log: the polar factor of the rotation block by Newton's iteration, the angle by atan2 of its
  antisymmetric and symmetric parts, the axis past π/2 from the symmetric part, and the
  translation by solving W ρ = t with W read off a block exponential; to_quaternion by
  Shepperd's method on the polar factor.
- Jacobians: φ₁(ad) = Σ ad(τ)ⁿ/(n+1)! by its own scaling-and-doubling series, ad from the
  commutator of hat matrices; the inverses by Gauss–Jordan elimination.
- compose, inverse, act, adjoint: the group formula applied to the exact input.

Semantics (the same as the Arb backend's, see ``reference.precise``): input floats are taken
exactly; Log of a matrix not exactly in the group is the Log of the orthogonal polar factor of
its rotation block (Sim(3): s = 1/m₃₃ in [R t; 0 s⁻¹], s = det(sR)^(1/3) in [sR t; 0 1]);
compose, inverse and act apply the group formula to the exact input (quaternion products and
conjugates are not normalised; a rotation matrix of a quaternion is that of q/‖q‖); Ad(X) σ =
(X σ^ X⁻¹)^∨ with X⁻¹ by the group's inverse formula; S³'s Log returns the w ≥ 0
representative; ``branch_cut`` marks Log, to_quaternion and J⁻¹(Log X) inputs with
π − θ ≤ 4 ulps of π.
Non-finite inputs, wrong shapes or dtypes, and elements outside the group's domain (a rotation
block with det ≤ 0, a zero quaternion, s ≤ 0) raise ``ValueError`` naming the point; an exactly
singular Jacobian or V is Status.UNDEFINED.

Error estimate, not a bound: mpmath has no certified error bounds, so each point is evaluated
twice, at ``dps`` and at ``dps + GUARD_DPS`` digits; the radius is the difference of the two
plus one unit in the last digit of the more precise value, which is reported. This fails only
where both evaluations lose the same digits (cancellation that 20 more digits do not resolve).
A point is CERTIFIED only when every component's [value ± radius] rounds to one value of the
target dtype (and, with ``decimal_digits``, the radius is below half a unit of that many
significant digits, and ``Truth.decimal`` holds the strings); otherwise the precision is
doubled, up to ``MAX_DPS``, and then the point is UNCERTIFIED. A value within the estimate of
a rounding midpoint is thus resolved by more digits, never by a tie rule. (A value that is
exactly a midpoint stays UNCERTIFIED; for products of floats that has probability ~2⁻⁵⁰.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mpmath
import numpy as np

from reference import ops
from reference.conventions import NOTE, Convention
from reference.precise.mp import euler as mp_euler
from reference.precise.mp import layout, lie, s3, se2, se3, sim3, so2, so3
from reference.precise.mp.errors import NotConvergedError, NotInGroupError, UndefinedError
from reference.precise.mp.matrices import row_major
from reference.precise.mp.rounding import (
    FloatFormat,
    double_double,
    float_format,
    round_to,
    round_up_abs,
    rounds_to_one_value,
)
from reference.precise.types import Status, Truth

__all__ = [
    "evaluate_mp", "value_mp", "angle_mp", "GUARD_DPS", "MAX_DPS", "BRANCH_CUT_ULPS",
]

GUARD_DPS = 20
"""Extra digits of the second evaluation that the error estimate compares against."""

MAX_DPS = 1000
"""Precision cap (digits) of the first evaluation; beyond it a point is UNCERTIFIED."""

BRANCH_CUT_ULPS = 4
"""Log (and to_quaternion) inputs with π − θ ≤ 4 ulps of π in the target dtype are flagged
``branch_cut``: at that distance a float input cannot tell the branches apart, and both are
valid answers."""



MODULES = {"SO2": so2, "SE2": se2, "SO3": so3, "SE3": se3, "Sim3": sim3, "S3": s3}
JACOBIANS = {"jl": lie.jl, "jr": lie.jr, "jl_inv": lie.jl_inv, "jr_inv": lie.jr_inv}
ANGLE_OPS = {"log": "log_angle", "to_quaternion": "to_quaternion_angle"}
"""Ops whose output sits on a branch: they also return the rotation angle θ ∈ [0, π]."""
LOG_JACOBIANS = {"jl_inv_log": lie.jl_inv, "jr_inv_log": lie.jr_inv}
"""J⁻¹(Log X): the Jacobian inverse (series and elimination) at the group's own principal Log
of the element (in the note's order, as ``log_angle`` gives it); on Log's branch too."""


MANIFOLD_OPS = {"rplus", "lplus", "rminus", "lminus", "interpolate"}
"""⊕ (exp, then compose), ⊖ and interpolation (the group's own log_angle of X⁻¹Y or Y X⁻¹,
on Log's branch too), on the exact inputs, nothing rounded between the steps."""


def _manifold(module, op: str, conv: Convention, values) -> tuple[list, mpmath.mpf | None]:
    if op == "rplus":
        return module.compose(conv, values[0], module.exp(conv, values[1])), None
    if op == "lplus":
        return module.compose(conv, module.exp(conv, values[1]), values[0]), None
    if op == "lminus":
        return module.log_angle(conv, module.compose(conv, values[0],
                                                     module.inverse(conv, values[1])))
    x, y = (values[1], values[0]) if op == "rminus" else values[:2]
    tau, theta = module.log_angle(conv, module.compose(conv, module.inverse(conv, x), y))
    if op == "rminus":
        return tau, theta
    (t,) = values[2]
    return module.compose(conv, x, module.exp(conv, [t * c for c in tau])), theta


def _axis_angle(module, op: str, conv: Convention, values) -> tuple[list, mpmath.mpf | None]:
    """from_axis_angle: the group's exp of θ u/‖u‖; to_axis_angle: [φ/θ, θ] of its log_angle
    ([eₓ, 0] at φ = 0), on Log's branch."""
    if op == "from_axis_angle":
        u, (theta,) = values
        n = mpmath.sqrt(mpmath.fdot(u, u))
        if n == 0:
            raise NotInGroupError("the rotation axis is zero")
        return module.exp(conv, [theta * c / n for c in u]), None
    tau, theta = module.log_angle(conv, values[0])
    if theta == 0:
        return [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0), mpmath.mpf(0)], theta
    return [c / theta for c in tau] + [theta], theta


def _compute(group: str, op: str, args: Sequence[Sequence], convention: Convention):
    spec = ops.op(group, op)
    sizes = ops.input_sizes(group, op, convention)
    if len(args) != len(sizes):
        raise ValueError(f"{group}.{op} takes {len(sizes)} input(s) ({', '.join(spec.inputs)}), "
                         f"got {len(args)}")
    values = []
    for kind, n, a in zip(spec.inputs, sizes, args):
        if len(a) != n:
            raise ValueError(f"{group}.{op}: a {kind} has {n} numbers here, got {len(a)}")
        a = [mpmath.mpf(v) for v in a]
        values.append(layout.tangent_to_note(group, a, convention) if kind == "tangent" else a)
    module = MODULES[group]
    theta = None
    if op in JACOBIANS:
        out = row_major(JACOBIANS[op](module.hat, module.vee, convention, values[0]))
    elif op in ANGLE_OPS:
        out, theta = getattr(module, ANGLE_OPS[op])(convention, values[0])
    elif op in LOG_JACOBIANS:
        tau, theta = module.log_angle(convention, values[0])
        out = row_major(LOG_JACOBIANS[op](module.hat, module.vee, convention, tau))
    elif op in MANIFOLD_OPS:
        out, theta = _manifold(module, op, convention, values)
    elif op in ("from_axis_angle", "to_axis_angle"):
        out, theta = _axis_angle(module, op, convention, values)
    elif op.startswith("from_euler_"):
        out = mp_euler.from_euler(op[len("from_euler_"):], values[0])
    elif op.startswith("to_euler_"):
        out = mp_euler.to_euler(op[len("to_euler_"):], values[0])
    else:
        out = getattr(module, op)(convention, *values)
    if spec.output == "tangent":
        out = layout.tangent_from_note(group, out, convention)
    elif spec.output == "jacobian":
        out = layout.jacobian_from_note(group, out, convention)
    return [+mpmath.mpf(v) for v in out], theta


def value_mp(group: str, op: str, args: Sequence[Sequence], convention: Convention = NOTE, *,
             dps: int | None = None) -> list[mpmath.mpf]:
    """The value of ``group.op`` at one point, as mpf numbers in the convention's layout.

    ``args`` holds one sequence per input kind (floats or mpf, taken exactly). Computed at
    ``dps`` digits, or at the caller's mpmath precision when ``dps`` is None. Raises
    ``UndefinedError`` where the operation is not defined.
    """
    if dps is None:
        return _compute(group, op, args, convention)[0]
    with mpmath.workdps(dps):
        return _compute(group, op, args, convention)[0]


def angle_mp(group: str, args: Sequence[Sequence], convention: Convention = NOTE, *,
             dps: int = 60) -> mpmath.mpf:
    """‖φ‖ (|θ| for SO(2)/SE(2)) of the principal Log of one element."""
    with mpmath.workdps(dps):
        return _compute(group, "log", args, convention)[1]


EXACT_OPS = {"compose", "inverse", "act", "adjoint"}


def _span_digits(args) -> int:
    """Decimal digits between the largest and the smallest non-zero input magnitude."""
    mags = [abs(v) for a in args for v in a if v != 0]
    return int(math.log10(max(mags)) - math.log10(min(mags))) + 1 if mags else 0


def _short(x: mpmath.mpf, dps: int) -> bool:
    """Whether x has far fewer bits than a value rounded at ``dps`` digits would."""
    return x._mpf_[3] < int(dps * math.log2(10)) - 16


def _estimate(group, op, args, convention, d, fmt: FloatFormat):
    with mpmath.workdps(d):
        coarse, _ = _compute(group, op, args, convention)
    with mpmath.workdps(d + GUARD_DPS):
        fine, theta = _compute(group, op, args, convention)
        last_digit = mpmath.mpf(10) ** -(d + GUARD_DPS)
        radius = [abs(mpmath.fsub(a, b, exact=True)) + abs(b) * last_digit
                  for a, b in zip(coarse, fine)]
    # In the algebraic ops (sums of products of the inputs) a component both evaluations give
    # as the same short dyadic is likely exact, and may sit exactly on a rounding midpoint,
    # where no radius > 0 can settle it. It counts as exact only if an evaluation with four
    # times the digits, plus twice the decimal span of the inputs' magnitudes, reproduces it.
    # Series ops are left alone: there a tie can hide a correction of relative size θ (1e-323
    # for a subnormal θ), and such a point rightly stays UNCERTIFIED.
    maybe_exact = [
        k for k, (a, b, r) in enumerate(zip(coarse, fine, radius))
        if op in EXACT_OPS and a == b and b != 0 and _short(b, d)
        and not rounds_to_one_value(b, r, fmt)
    ]
    if maybe_exact:
        with mpmath.workdps(4 * (d + GUARD_DPS) + 2 * _span_digits(args)):
            deep, _ = _compute(group, op, args, convention)
        for k in maybe_exact:
            if deep[k] == fine[k]:
                radius[k] = mpmath.mpf(0)
    return fine, radius, theta


def _settled(values, radius, fmt: FloatFormat, decimal_digits: int) -> bool:
    for v, r in zip(values, radius):
        if not rounds_to_one_value(v, r, fmt):
            return False
        if decimal_digits and r > abs(v) * mpmath.mpf(10) ** -decimal_digits / 2:
            return False
    return True


def _ulp_pi(fmt: FloatFormat) -> mpmath.mpf:
    return mpmath.ldexp(mpmath.mpf(1), 2 - fmt.precision)  # π ∈ [2, 4)


def _point(group, op, args, convention, fmt, dps, decimal_digits):
    """(values, radius, digits, status, branch_cut) for one point."""
    d = max(dps, decimal_digits + 10)
    while True:
        try:
            values, radius, theta = _estimate(group, op, args, convention, d, fmt)
            settled = _settled(values, radius, fmt, decimal_digits)
        except NotInGroupError:
            raise
        except UndefinedError:
            return None, None, 0, Status.UNDEFINED, False
        except NotConvergedError:
            values, settled = None, False
        if settled or 2 * d > MAX_DPS:
            break
        d *= 2
    if values is None:
        return None, None, d + GUARD_DPS, Status.UNCERTIFIED, False
    cut = False
    if theta is not None:
        with mpmath.workdps(d + GUARD_DPS):
            cut = bool(mpmath.pi - theta <= BRANCH_CUT_ULPS * _ulp_pi(fmt))
    status = Status.CERTIFIED if settled else Status.UNCERTIFIED
    return values, radius, d + GUARD_DPS, status, cut


def _check_inputs(group: str, op: str, inputs: Sequence[np.ndarray], convention: Convention):
    spec = ops.op(group, op)
    sizes = ops.input_sizes(group, op, convention)
    if len(inputs) != len(sizes):
        raise ValueError(f"{group}.{op} takes {len(sizes)} input array(s) "
                         f"({', '.join(spec.inputs)}), got {len(inputs)}")
    arrays = [np.asarray(a) for a in inputs]
    n = arrays[0].shape[0] if arrays and arrays[0].ndim == 2 else None
    for kind, size, a in zip(spec.inputs, sizes, arrays):
        if a.ndim != 2 or a.shape[1] != size or a.shape[0] != n:
            raise ValueError(f"{group}.{op}: the {kind} input must have shape (n, {size}) with "
                             f"one n for all inputs; got {a.shape}")
        if a.dtype not in (np.float64, np.float32):
            raise ValueError(f"{group}.{op}: the {kind} input must be float64 or float32, "
                             f"got dtype {a.dtype}")
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            i, j = bad[0]
            raise ValueError(f"{group}.{op}: the {kind} input, point {i}, component {j}: "
                             f"non-finite value {a[i, j]!r}")
    return arrays, n


def evaluate_mp(group: str, op: str, inputs: Sequence[np.ndarray],
                convention: Convention = NOTE, *, dtype: str = "float64",
                dps: int = 60, decimal_digits: int = 0) -> Truth:
    """Reference values of ``group.op`` at n points, by the mpmath routes described above.

    ``inputs``: one float array of shape (n, size) per input kind of the op (see
    ``reference.ops``), in the convention's layout. Returns a ``Truth`` whose ``radius`` is an
    estimate (see the module docstring), not a certified bound.
    """
    fmt = float_format(dtype)
    if dps < 20:
        raise ValueError(f"dps = {dps}: at least 20 digits are needed for a float64 reference")
    arrays, n = _check_inputs(group, op, inputs, convention)
    m = ops.output_size(group, op, convention)
    hi = np.full((n, m), np.nan)
    lo = np.full((n, m), np.nan)
    rounded = np.full((n, m), np.nan, dtype=fmt.numpy_type)
    radius = np.full((n, m), np.inf)
    prec = np.zeros(n, dtype=np.int32)
    status = np.zeros(n, dtype=np.int8)
    branch_cut = np.zeros(n, dtype=bool)
    text: list[list[str]] | None = [] if decimal_digits > 0 else None
    for i in range(n):
        args = [[float(v) for v in a[i]] for a in arrays]
        try:
            values, rad, digits, st, cut = _point(group, op, args, convention, fmt, dps,
                                                  decimal_digits)
        except NotInGroupError as e:
            raise ValueError(f"{group}.{op}, point {i}: {e} (input {args})") from None
        status[i] = st
        branch_cut[i] = cut
        prec[i] = int(digits * math.log2(10))
        if text is not None:
            text.append(["nan"] * m if values is None or st != Status.CERTIFIED else
                        [mpmath.nstr(v, decimal_digits, strip_zeros=False) for v in values])
        if values is None:
            continue
        for j, (v, r) in enumerate(zip(values, rad)):
            hi[i, j], lo[i, j] = double_double(v)
            rounded[i, j] = round_to(v, fmt)
            radius[i, j] = round_up_abs(r)
    return Truth(hi, lo, rounded, radius, prec, status, branch_cut, decimal=text)
