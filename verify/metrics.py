"""Error metrics: float outputs against the unrounded reference, in eps of the target dtype.

The definitions users read (the README's "Error metrics", ``lieverify ops --help``) are one
text, ``verify.catalogue.METRICS``; this docstring adds how each is computed.

Every metric is fractional (0.37 eps is a meaningful value), measured against the reference's
double-double value ``hi + lo``, never against a rounded one:

``normwise``       ‖got − exact‖₂ / ‖exact‖₂ / eps. When the exact value is the zero vector,
                   the absolute error ‖got‖₂ / eps (as if the scale were 1); when it is below
                   the dtype's smallest normal, relative to that smallest normal (a subnormal
                   result has a fixed spacing, so one unit of it counts as at most 1 eps rather
                   than as a huge relative error).
``componentwise``  max over components of |got_i − exact_i| / ulp(exact_i), with each
                   component's ulp floored at ulp(eps · max_j |exact_j|): small entries (the
                   sin θ-sized entries of R at θ = 1e-10) are judged relative to themselves,
                   while an exactly zero entry is judged at 2⁻⁵² below the largest one rather
                   than at the subnormal spacing.
``defect``         the group-constraint defect of the output element: ‖GᵀG − I‖_F / eps for
                   rotation blocks (scale-free for Sim(3)'s sR form), |‖q‖² − 1| / eps for
                   quaternions; computed without rounding (``verify.dd``).
``geodesic``       for rotation-valued outputs, the angle of exactᵀ · got in eps (radians / eps):
                   the rotation error a user sees, free of component bookkeeping.

Double cover and branches. Quaternion outputs are compared with the closer of ±exact; when −exact
is closer the point is flagged ``SIGN_FLIP`` (the same rotation, the other S³ element). Log outputs
whose input lies within rounding of the branch cut (``branch_cut`` from the reference) accept the
antipodal rotation vector φ(1 − 2π/θ) as well (flag ``BRANCH_CUT``); a log output equal to another
valid branch φ + 2πk·u away from the cut is flagged ``OTHER_BRANCH``: valid but not principal,
reported apart from wrong answers and kept out of the error statistics. ⊖ (rminus, lminus) is a
Log of X⁻¹Y and follows the same rules; interpolate's element output at the cut (X⁻¹Y a
half-turn, either way round is right) is flagged ``BRANCH_CUT`` and kept out of the error
statistics (``CUT_ELEMENT_OPS``). An axis–angle output [u, θ] is compared on θ alone where the
exact θ is 0 (any axis is right there) and may take −u at the cut.

Conditioning. ``condition`` (optional; NaN where not computed) is the mixed condition number κ
of the operation at the input — relative change of the output, normwise, when every input
component moves by its own relative amount, componentwise, at first order and in the worst
direction of those moves — so κ·eps is the largest error that rounding each input component
to the dtype forces (floats are rounded component by component: a normwise κ would excuse, say,
an SO(3) Log losing digits in the θ-sized entries of R near the identity, or an SE(3) Exp losing
the rotation when ‖ρ‖ ≫ ‖φ‖); ``excess`` = normwise / max(κ, 1) tells error the implementation
adds apart from error forced by conditioning (where κ is NaN, excess = normwise: an upper
bound). Where κ·eps ≥ ``BEYOND_PRECISION`` = 1 the rounding of the input alone can change the
output by 100 % or more at first order — an input within an ulp or so of a pole (J⁻¹ and V⁻¹
at θ = 2π), where the first-order κ itself no longer bounds what a rounding forces — so no digit
of the output is determined in the dtype: excess is NaN there and the point is flagged
``BEYOND_PRECISION``; a finite output is no wrong answer, a NaN or inf still fails.

κ is not computed here: it is the derivative of the exact operation at the float input,
evaluated by the reference in Arb with a step of 2⁻⁸⁰ of each component, one-sided (the smaller
side, so a branch cut does not count), at high precision (``reference.precise.condition``; the
harness calls it through ``verify.truth.condition_numbers``, cached), so that a pole within an
ulp (J⁻¹ and V⁻¹ at θ = 2π) is measured rather than stepped across.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import IntFlag

import numpy as np

from reference import ops
from reference.conventions import NOTE, Convention
from verify.dd import dd_dot, dd_gram_minus_identity

EPS = {"float64": 2.0**-52, "float32": 2.0**-23}

TWO_PI = 2 * np.pi


class Flag(IntFlag):
    NONE = 0
    SIGN_FLIP = 1
    BRANCH_CUT = 2
    OTHER_BRANCH = 4
    BEYOND_PRECISION = 8  # κ·eps ≥ 1: the input's rounding alone can change every digit


BEYOND_PRECISION = 1.0
"""κ·eps at and past which a point's output is not determined by its input in the dtype."""


class Failure:
    """Why a point has no error value (named data, not strings scattered through the code)."""

    OK = ""
    NAN = "nan"
    INF = "inf"
    UNCERTIFIED = "uncertified reference"
    CRASH = "crash"
    OUT_OF_RANGE = "outside the canonical range"
    LOCK_CHOICE = "not the declared choice at the lock"


@dataclass(frozen=True)
class PointErrors:
    """Per-point errors of one case; each array has shape (n,), NaN where not applicable."""

    normwise: np.ndarray
    componentwise: np.ndarray
    defect: np.ndarray
    geodesic: np.ndarray
    excess: np.ndarray
    flags: np.ndarray  # int, Flag bits
    failure: np.ndarray  # object array of Failure strings
    condition: np.ndarray | None = None

    METRICS = ("normwise", "componentwise", "defect", "geodesic", "excess")

    def __len__(self) -> int:
        return len(self.normwise)


# --- where the rotation lives in each kind of value ------------------------------------------

def _quat_perm(convention: Convention) -> list[int]:
    """Indices taking the convention's quaternion order to wxyz."""
    return [0, 1, 2, 3] if convention.quaternion_order == "wxyz" else [3, 0, 1, 2]


def rotation_part(group: str, kind: str, convention: Convention, values: np.ndarray):
    """``("matrix", (n, k, k))``, ``("quaternion", (n, 4) wxyz)``, ``("scaled", …)`` or None."""
    n = values.shape[0]
    if kind == "quaternion" or (kind == "element" and group == "S3"):
        return "quaternion", values[:, _quat_perm(convention)]
    if kind != "element":
        return None
    if group in ("SE3", "Sim3") and convention.rotation_form == "quaternion":
        return "quaternion", values[:, :4][:, _quat_perm(convention)]
    k = ops.GROUPS[group].matrix_dim
    m = values.reshape(n, k, k)
    if group in ("SO2", "SO3"):
        return "matrix", m
    d = ops.GROUPS[group].space_dim
    block = m[:, :d, :d]
    if group == "Sim3" and convention.sim3_matrix == "sR_t_1":
        return "scaled", block
    return "matrix", block


def tangent_rotation_slice(group: str, convention: Convention) -> slice:
    """Where φ (or θ) sits in a tangent vector of ``group``."""
    dof_rot = 1 if group in ("SO2", "SE2") else 3
    if group in ("SO2", "SO3", "S3"):
        return slice(0, dof_rot)
    if convention.tangent_order == "phi_rho":
        return slice(0, dof_rot)
    start = 2 if group == "SE2" else 3
    return slice(start, start + dof_rot)


# --- the metrics --------------------------------------------------------------------------------

def _diff(got: np.ndarray, hi: np.ndarray, lo: np.ndarray) -> np.ndarray:
    # got − hi is exact when they are close (Sterbenz); one rounding remains, relative 2⁻⁵³
    return (got - hi) - lo


def _norm(x: np.ndarray) -> np.ndarray:
    scale = np.max(np.abs(x), axis=-1, keepdims=True)
    safe = np.where(scale > 0, scale, 1.0)
    return (np.sqrt(np.sum((x / safe) ** 2, axis=-1)) * safe[..., 0]).astype(np.float64)


def _normwise(d: np.ndarray, exact: np.ndarray, eps: float, tiny: float) -> np.ndarray:
    ne = _norm(exact)
    nd = _norm(d)
    scale = np.where(ne > 0, np.maximum(ne, tiny), 1.0)
    return nd / scale / eps


def _componentwise(d: np.ndarray, exact: np.ndarray, dtype: str, eps: float) -> np.ndarray:
    ulp = np.spacing(np.abs(exact).astype(dtype)).astype(np.float64)
    floor = np.spacing((eps * np.max(np.abs(exact), axis=-1, keepdims=True)).astype(dtype))
    ulp = np.maximum(ulp, floor.astype(np.float64))
    ulp = np.where(ulp > 0, ulp, np.finfo(dtype).smallest_subnormal)
    return np.max(np.abs(d) / ulp, axis=-1)


def _rotation_angle_matrix(exact: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Angle of exactᵀ(exact + d), from N = exactᵀ d without forming exactᵀ·got."""
    n_ = np.einsum("nki,nkj->nij", exact, d)
    k = exact.shape[-1]
    if k == 2:
        s = (n_[:, 1, 0] - n_[:, 0, 1]) / 2
        c = 1 + (n_[:, 0, 0] + n_[:, 1, 1]) / 2
        return np.abs(np.arctan2(s, c))
    skew = (n_ - np.transpose(n_, (0, 2, 1))) / 2
    s = np.sqrt(skew[:, 2, 1] ** 2 + skew[:, 0, 2] ** 2 + skew[:, 1, 0] ** 2)
    c = 1 + np.trace(n_, axis1=1, axis2=2) / 2
    return np.arctan2(s, c)


def _quat_conj_mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """conj(p) ⊗ q for wxyz arrays."""
    pw, pv = p[:, 0], -p[:, 1:]
    qw, qv = q[:, 0], q[:, 1:]
    w = pw * qw - np.sum(pv * qv, axis=1)
    v = pw[:, None] * qv + qw[:, None] * pv + np.cross(pv, qv)
    return np.concatenate([w[:, None], v], axis=1)


def _rotation_angle_quat(exact: np.ndarray, d: np.ndarray) -> np.ndarray:
    # conj(e) ⊗ (e + d) = 1 + conj(e) ⊗ d for unit e
    r = _quat_conj_mul(exact, d)
    s = np.sqrt(np.sum(r[:, 1:] ** 2, axis=1))
    c = np.abs(1 + r[:, 0])
    return 2 * np.arctan2(s, c)


def _defect(kind: str, block: np.ndarray) -> np.ndarray:
    if kind == "quaternion":
        hi, lo = dd_dot(block, block)
        return np.abs((hi - 1.0) + lo)
    g = dd_gram_minus_identity(block) if kind == "matrix" else None
    if kind == "scaled":
        # (sR)ᵀ(sR) = s² I: the defect of the Gram matrix relative to its mean diagonal
        gram = dd_gram_minus_identity(block) + np.eye(block.shape[-1])
        s2 = np.trace(gram, axis1=1, axis2=2) / block.shape[-1]
        g = gram / s2[:, None, None] - np.eye(block.shape[-1])
    return np.sqrt(np.sum(g**2, axis=(1, 2)))


def measure(*args, **kwargs) -> PointErrors:
    """Errors of ``got`` (n, m) against the reference ``hi + lo`` for one (group, op).

    ``measure(group, op, got, hi, lo, *, dtype, convention=NOTE, branch_cut=None,
    certified=None, condition=None, is_a_log=None)``; NaN and inf outputs become failures, not
    numbers. ``is_a_log`` (Log only) decides whether an output that lies on another branch is a
    valid Log of the input (``_branches``); the runner and ``verify.reproduce`` pass one that
    asks the reference for Exp of the output (``exp_reproduces``).
    """
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        return _measure(*args, **kwargs)


def _measure(
    group: str,
    op_name: str,
    got: np.ndarray,
    hi: np.ndarray,
    lo: np.ndarray,
    *,
    dtype: str,
    convention: Convention = NOTE,
    branch_cut: np.ndarray | None = None,
    certified: np.ndarray | None = None,
    condition: np.ndarray | None = None,
    is_a_log: IsALog | None = None,
) -> PointErrors:
    eps = EPS[dtype]
    kind = ops.op(group, op_name).output
    got = np.asarray(got, dtype=np.float64).reshape(hi.shape)
    n = hi.shape[0]
    exact = hi + lo  # float64 image, for scales and directions only
    d = _diff(got, hi, lo)
    flags = np.zeros(n, dtype=np.int64)

    q = _quaternion_slice(group, kind, convention)
    if q is not None:
        d_neg = (got[:, q] + hi[:, q]) + lo[:, q]  # got − (−exact) on the quaternion entries
        flip = _norm(d_neg) < _norm(d[:, q])
        flags[flip] |= Flag.SIGN_FLIP
        d[flip, q] = d_neg[flip]
        exact[flip, q] = -exact[flip, q]
    rot = rotation_part(group, kind, convention, exact)

    if kind == "axis_angle":
        d, flags = _axis_angle_choices(got, exact, d, flags, branch_cut)
    if kind == "euler":
        return _measure_euler(op_name, got, hi, lo, dtype, convention, certified)
    if kind == "tangent" and op_name in LOG_OPS:
        d, flags = _branches(group, convention, got, hi, lo, d, flags, branch_cut, is_a_log)
    either_way = np.zeros(n, bool)
    if op_name in CUT_ELEMENT_OPS and branch_cut is not None:
        # X⁻¹Y a half-turn: X·Exp(±tπu) are both right and the reference picks one
        either_way = np.asarray(branch_cut, bool)
        flags[either_way] |= Flag.BRANCH_CUT

    normwise = _normwise(d, exact, eps, float(np.finfo(dtype).tiny))
    componentwise = _componentwise(d, exact, dtype, eps)

    defect = np.full(n, np.nan)
    geodesic = np.full(n, np.nan)
    if rot is not None:
        rkind, exact_block = rot
        _, d_block = rotation_part(group, kind, convention, d)
        _, got_block = rotation_part(group, kind, convention, got)
        defect = _defect(rkind, got_block) / eps
        if rkind == "quaternion":
            geodesic = _rotation_angle_quat(exact_block, d_block) / eps
        elif rkind == "matrix":
            geodesic = _rotation_angle_matrix(exact_block, d_block) / eps

    failure = np.full(n, Failure.OK, dtype=object)
    failure[np.any(np.isinf(got), axis=1)] = Failure.INF
    failure[np.any(np.isnan(got), axis=1)] = Failure.NAN
    if certified is not None:
        failure[~np.asarray(certified, bool)] = Failure.UNCERTIFIED
    bad = failure != Failure.OK
    for arr in (normwise, componentwise, defect, geodesic):
        arr[bad | either_way] = np.nan

    kappa = None if condition is None else np.asarray(condition, np.float64)
    # κ is NaN where it was not computed: there excess = normwise, an upper bound
    excess = normwise / np.fmax(kappa, 1.0) if kappa is not None else normwise.copy()
    if kappa is not None:
        with np.errstate(invalid="ignore"):
            beyond = kappa * eps >= BEYOND_PRECISION
        flags[beyond] |= Flag.BEYOND_PRECISION
        excess[beyond] = np.nan
    return PointErrors(normwise, componentwise, defect, geodesic, excess, flags, failure, kappa)


EULER_SLACK = 4.0
"""How far (eps · π, absolutely) an Euler angle may pass its canonical range's ends, and how
far from 0 the declared zero angle may be at the lock: the ends are themselves rounded
(fl(π/2) < π/2), so an angle an ulp or two past them is the same decomposition."""


FIRST_ORDER_REBUILD = 1e-8
"""Angle differences (radians) up to which the rebuild error is taken at first order: its
relative error is then below about this size."""


def rebuild_errors(op_name: str, got: np.ndarray, hi: np.ndarray, lo: np.ndarray,
                   dtype: str) -> np.ndarray:
    """(n,) the angle between the rotations of the Euler angles ``got`` and of the exact ones
    ``hi + lo``, in eps of ``dtype``; NaN where ``got`` is not finite.

    With d = got − exact (in double-double, so exact to its rounding), R(got) = R(exact)·
    Exp(ω) with, in the frame of R_j(β) R_k(γ), ω = d_α eᵢ + d_β e_j + d_γ R_j(β) e_k to
    first order (R_k(γ) e_k = e_k, R_j(β) e_j = e_j): its norm where every |d| is below
    ``FIRST_ORDER_REBUILD``; elsewhere (a wrong angle, or another decomposition at the lock)
    both rotations from_euler at 40 digits (mpmath) and the angle 2 asin(‖ΔR‖_F / √8)."""
    from reference import euler

    seq = euler.sequence_of_op(op_name)
    got = np.asarray(got, np.float64)
    d = _diff(got, hi, lo)
    beta = np.asarray(hi, np.float64)[:, 1]
    i, j, k = seq.axes
    column = np.zeros((len(beta), 3))  # R_j(β) e_k: k ≠ j, so cos β on e_k, ±sin β on e_m
    column[:, k] = np.cos(beta)
    m = 3 - j - k
    column[:, m] = np.sin(beta) * (1.0 if (j, k, m) in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
                                   else -1.0)
    omega = d[:, 2:3] * column
    omega[:, i] += d[:, 0]
    omega[:, j] += d[:, 1]
    out = _norm(omega)
    finite = np.all(np.isfinite(got), axis=1)
    out[~finite] = np.nan
    far = finite & (np.max(np.abs(d), axis=1) > FIRST_ORDER_REBUILD)
    if far.any():
        out[far] = _rebuild_exactly(seq.name, got[far], hi[far], lo[far])
    return out / EPS[dtype]


def _rebuild_exactly(name: str, got: np.ndarray, hi: np.ndarray, lo: np.ndarray) -> np.ndarray:
    import mpmath

    from reference.precise.mp.euler import from_euler

    out = np.empty(got.shape[0])
    with mpmath.workdps(40):
        root8 = mpmath.sqrt(8)
        for n in range(got.shape[0]):
            r_got = from_euler(name, [mpmath.mpf(float(v)) for v in got[n]])
            r_ref = from_euler(name, [mpmath.mpf(float(a)) + mpmath.mpf(float(b))
                                      for a, b in zip(hi[n], lo[n])])
            diff = mpmath.sqrt(mpmath.fsum((a - b) ** 2 for a, b in zip(r_got, r_ref)))
            out[n] = float(2 * mpmath.asin(min(diff / root8, mpmath.mpf(1))))
    return out


def _measure_euler(op_name, got, hi, lo, dtype, convention, certified) -> PointErrors:
    """to_euler: the error is the rotation the output rebuilds, against the input's (every
    metric but defect, which has no meaning for angles); an output outside the declared
    canonical ranges (``convention.euler_range``) or, exactly at the lock, not the declared
    choice (``convention.euler_lock``) is a failure. Exactly at the lock is where the
    reference's β is ±π/2 (0, π) to its double-double and its γ is 0."""
    from reference import euler

    eps = EPS[dtype]
    seq = euler.sequence_of_op(op_name)
    n = hi.shape[0]
    rebuild = rebuild_errors(op_name, got, hi, lo, dtype)
    failure = np.full(n, Failure.OK, dtype=object)
    slack = EULER_SLACK * eps * math.pi
    with np.errstate(invalid="ignore"):
        for k, (low, high) in enumerate(euler.ranges(seq, convention.euler_range)):
            outside = (got[:, k] < low - slack) | (got[:, k] > high + slack)
            failure[outside] = Failure.OUT_OF_RANGE
        locked = (hi[:, 2] == 0) & (lo[:, 2] == 0) & np.any(
            [(hi[:, 1] == h) & (lo[:, 1] == low) for h, low in seq.locks_dd()], axis=0)
        zero = {"third_zero": 2, "first_zero": 0}.get(convention.euler_lock)
        if zero is not None:
            failure[locked & (np.abs(got[:, zero]) > slack)] = Failure.LOCK_CHOICE
    failure[np.any(np.isinf(got), axis=1)] = Failure.INF
    failure[np.any(np.isnan(got), axis=1)] = Failure.NAN
    if certified is not None:
        failure[~np.asarray(certified, bool)] = Failure.UNCERTIFIED
    # outside the ranges or not the lock choice: a failure that keeps its rebuild error (the
    # report shows how far the rotation is off too); NaN, inf and uncertified have none
    bad = np.isin(failure, (Failure.NAN, Failure.INF, Failure.UNCERTIFIED))
    rebuild[bad] = np.nan
    flags = np.zeros(n, dtype=np.int64)
    kappa = np.ones(n)
    return PointErrors(rebuild, rebuild.copy(), np.full(n, np.nan), rebuild.copy(),
                       rebuild.copy(), flags, failure, kappa)


def _quaternion_slice(group: str, kind: str, convention: Convention) -> slice | None:
    if kind == "quaternion" or (kind == "element" and group == "S3"):
        return slice(0, 4)
    if kind == "element" and group in ("SE3", "Sim3") and convention.rotation_form == "quaternion":
        return slice(0, 4)
    return None


IsALog = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(indices, outputs (k, m) float64) → (k,) bool: does Exp of each output reproduce the input?"""

VALID_LOG_EPS = 4.0
"""A Log output on another branch is *non-principal* (a valid Log, kept out of the error
statistics) only when Exp of it reproduces the input element within this many eps, normwise
(‖Exp(y) − X‖_F / ‖X‖_F; either sign of a quaternion): what the rounding of a valid Log and of
the input leave is about one eps. An output near the cut that is merely *closer* to another
branch but whose Exp is another element (say +π·eₓ for a rotation by π − 2e-15 about −eₓ:
8 eps) is a wrong answer, measured against the principal value."""


def exp_reproduces(group: str, convention: Convention, element: np.ndarray,
                   exp_hi: np.ndarray, exp_lo: np.ndarray, dtype: str,
                   certified: np.ndarray | None = None) -> np.ndarray:
    """(k,) bool: is Exp(y) = ``exp_hi + exp_lo`` within ``VALID_LOG_EPS`` of ``element``, as a
    whole and in its rotation part alone (so a large translation does not hide a wrong
    rotation), normwise; either sign of a quaternion?"""
    x = np.asarray(element, np.float64)
    e = np.asarray(exp_hi, np.float64) + np.asarray(exp_lo, np.float64)
    q = _quaternion_slice(group, "element", convention)
    candidates = [e]
    if q is not None:  # q and −q are one rotation
        other = e.copy()
        other[:, q] = -other[:, q]
        candidates.append(other)
    n = x.shape[0]
    best = np.full(n, np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        for c in candidates:
            worst = _relative(c - x, x)
            rot = rotation_part(group, "element", convention, c)
            if rot is not None and group not in ("SO2", "SO3", "S3"):
                _, rc = rot
                _, rx = rotation_part(group, "element", convention, x)
                worst = np.maximum(worst, _relative((rc - rx).reshape(n, -1), rx.reshape(n, -1)))
            best = np.minimum(best, worst)
    ok = best / EPS[dtype] <= VALID_LOG_EPS
    return ok if certified is None else ok & np.asarray(certified, bool)


def _relative(d: np.ndarray, x: np.ndarray) -> np.ndarray:
    scale = _norm(x)
    return _norm(d) / np.where(scale > 0, scale, 1.0)


def _axis_angle_choices(got, exact, d, flags, branch_cut):
    """[u, θ] outputs: where the exact angle is 0 any axis is right (only θ is compared); at
    the cut (θ within rounding of π) −u is right too (flag ``BRANCH_CUT``)."""
    d = d.copy()
    d[exact[:, 3] == 0, :3] = 0.0
    if branch_cut is not None:
        alt = got[:, :3] + exact[:, :3]
        flip = np.asarray(branch_cut, bool) & (_norm(alt) < _norm(d[:, :3]))
        d[flip, :3] = alt[flip]
        flags[flip] |= Flag.BRANCH_CUT
    return d, flags


LOG_OPS = frozenset({"log", "rminus", "lminus"})
"""Ops whose output is a principal Log (of X, X⁻¹Y or Y X⁻¹): the branch rules below apply."""

CUT_ELEMENT_OPS = frozenset({"interpolate"})
"""Ops whose element output goes through a principal Log: where the reference puts the input
on the cut, the two half-turns give two right answers, so the point is flagged ``BRANCH_CUT``
and its errors are NaN, kept out of the statistics (a NaN or inf output there still fails)."""


def _branches(group, convention, got, hi, lo, d, flags, branch_cut, is_a_log=None):
    """Accept the other branch at the cut; flag other valid branches elsewhere.

    A rotation vector φ and φ + 2πk·u (u = φ/θ) give the same rotation. At the cut (θ within
    rounding of π) the output may take either: for SO(2), SO(3) and S³ the error is measured
    against the branch it took; for the groups with a translation part the other branch's ρ
    differs too, so such a point is flagged and kept out of the statistics if it is a valid
    Log of that branch. Away from the cut an output nearer another branch is flagged
    non-principal only if it is a valid Log:
    ``is_a_log`` (Exp of it reproduces the input, ``VALID_LOG_EPS``); without one, any output
    within 1e-6 of another branch is taken as one. Otherwise it is a wrong answer, its error
    measured against the principal value.
    """
    sl = tangent_rotation_slice(group, convention)
    phi = (hi + lo)[:, sl]
    theta = _norm(phi)
    u = phi / np.where(theta > 0, theta, 1.0)[:, None]
    cut = np.zeros(len(theta), bool) if branch_cut is None else np.asarray(branch_cut, bool)
    rotation_only = group in ("SO2", "SO3", "S3")
    d = d.copy()
    for k in (-1.0, 1.0):
        alt = phi + k * TWO_PI * u
        d_alt = got[:, sl] - alt
        closer = (_norm(d_alt) < _norm(d[:, sl])) & (theta > 0)
        at_cut = closer & cut
        flags[at_cut] |= Flag.BRANCH_CUT
        if rotation_only:
            d[at_cut] = d_alt[at_cut]
            candidate = closer & ~cut
        else:
            candidate = closer  # the other branch's ρ must come with it, at the cut too
        candidate &= _norm(d_alt) < 1e-6 * np.maximum(theta, 1.0)
        idx = np.flatnonzero(candidate)
        if idx.size and is_a_log is not None:
            idx = idx[np.asarray(is_a_log(idx, got[idx]), bool)]
        flags[idx] |= Flag.OTHER_BRANCH
    return d, flags


# --- summaries per regime -----------------------------------------------------------------------

@dataclass(frozen=True)
class Stat:
    max: float
    p99: float
    rms: float


@dataclass(frozen=True)
class RegimeSummary:
    regime: str
    count: int
    failures: int
    uncertified: int
    non_principal: int
    sign_flips: int
    stats: dict[str, Stat]
    worst_index: int | None  # index into the case's points, by normwise error (or a failure)
    failure_reasons: dict[str, int] = field(default_factory=dict)


def _stat(values: np.ndarray) -> Stat:
    """max / p99 / RMS over the values that are not NaN. An infinite error (a finite output
    whose error overflows, as a huge output where the exact one is subnormal) counts: the max
    is then inf, and so are the RMS and, when it reaches them, the p99."""
    v = values[~np.isnan(values)]
    if v.size == 0:
        return Stat(float("nan"), float("nan"), float("nan"))
    top = float(v.max())
    if math.isinf(top):
        big = np.finfo(np.float64).max
        p99 = float(np.percentile(np.where(np.isinf(v), big, v), 99))
        return Stat(top, math.inf if p99 >= big else p99, math.inf)
    rms = top * float(np.sqrt(np.mean((v / top) ** 2))) if top > 0 and np.isfinite(top) else top
    return Stat(top, float(np.percentile(v, 99)), rms)  # RMS scaled by the max: no overflow


def summarize(errors: PointErrors, regimes: Sequence[str]) -> list[RegimeSummary]:
    """Per-regime max / p99 / RMS of every metric, counts, and the worst point."""
    regimes = np.asarray(regimes, dtype=object)
    out = []
    for regime in dict.fromkeys(regimes.tolist()):
        idx = np.flatnonzero(regimes == regime)
        fail = errors.failure[idx]
        uncert = fail == Failure.UNCERTIFIED
        real_fail = (fail != Failure.OK) & ~uncert
        other = (errors.flags[idx] & Flag.OTHER_BRANCH) != 0
        keep = idx[(fail == Failure.OK) & ~other]
        stats = {m: _stat(getattr(errors, m)[keep]) for m in PointErrors.METRICS}
        if np.any(real_fail):
            worst = int(idx[np.flatnonzero(real_fail)[0]])
        elif keep.size and not np.isnan(errors.normwise[keep]).all():
            worst = int(keep[np.nanargmax(errors.normwise[keep])])
        else:
            worst = None
        reasons: dict[str, int] = {}
        for r in fail[real_fail]:
            reasons[r] = reasons.get(r, 0) + 1
        out.append(RegimeSummary(
            regime=str(regime), count=int(idx.size), failures=int(real_fail.sum()),
            uncertified=int(uncert.sum()), non_principal=int(other.sum()),
            sign_flips=int(((errors.flags[idx] & Flag.SIGN_FLIP) != 0).sum()),
            stats=stats, worst_index=worst, failure_reasons=reasons,
        ))
    return out
