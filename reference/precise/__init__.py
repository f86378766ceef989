"""The certified reference: every operation of ``reference.ops`` on Arb balls (python-flint).

Semantics, applied everywhere:

* Inputs are floats taken exactly: each float64/float32 is a dyadic rational and becomes an
  exact ball. The reference answers for that exact input, never for a nearby intended value.
* Log of a matrix that is not exactly in the group is the Log of the orthogonal polar factor
  Q = M (MᵀM)^(−1/2) of its rotation block (a certified series, see ``linalg.polar_factor``;
  a block with ‖MᵀM − I‖ > 1/2 — 3·R, 0.5·R, a shear — is first brought near the group by
  scaled Newton steps in ball arithmetic, which keep the exact polar factor); the block may be
  any non-singular matrix with det > 0, else ``ValueError`` (naming a singular block or a
  reflection; det is decided exactly). For Sim(3) the scale is separated per matrix form:
  [R t; 0 s⁻¹] takes s = 1/X₃₃ and the polar factor of the R block; [sR t; 0 1] takes
  s = det(sR)^(1/3) and the polar factor of sR; the quaternion form takes s as given. A
  quaternion that is not exactly unit is normalised exactly (in Arb) before Log, the adjoint
  and the action.
* compose, inverse and act apply the group formula to the exact input, without projection:
  X·Y, (R, t)⁻¹ = (Rᵀ, −Rᵀt), q̄ for quaternions, X·p; quaternion products are not normalised;
  where a rotation matrix of a quaternion is needed it is that of q/‖q‖.
* jl_inv_log and jr_inv_log are J_l⁻¹ and J_r⁻¹ at the principal Log of the element: the
  Log's ball (the same semantics as Log) fed to the Jacobian inverse on balls
  (``algebra.at_log``), so the enclosure, the rounding decision and ``branch_cut`` are Log's.
* Principal branch: ‖φ‖ ≤ π. ``Truth.branch_cut`` is set when π − θ ≤ 4 ulps of π in the
  target dtype, or the ball of θ cannot exclude that (``layout.near_pi``); either sign is
  valid there. S³ Log takes the representative with w ≥ 0, so ‖φ‖ ≤ π as well. An exactly
  symmetric rotation block has an exactly symmetric polar factor: its Log is exactly 0, or
  θ = π exactly (on the cut; the axis with its largest component positive), decided on the
  exact input rather than on a ball around Q − Qᵀ = 0 (``so3.principal_log``).
* Conventions are data: inputs are permuted into the note's order and outputs back (only
  entries move). Sim(3) in the [sR t; 0 1] form is computed from its own algebra
  [φ^ + λI, ρ; 0, 0], not converted from the other form.
* Certification (Ziv's strategy): a component is certified when every point of its ball
  rounds to the same value of the target dtype **and** the ball's relative radius is at most
  ``rel_bound`` (or, for a ball that contains 0, its radius is below 2⁻¹¹⁰⁰ absolutely:
  ``ball.NEGLIGIBLE_ZERO_EXP``), so ``rounded`` is the correct rounding and ``hi + lo`` is
  within rel_bound of the exact value; with ``decimal_digits``, also below half a unit of the
  last digit. The test runs vectorised on the double-double; what that cannot decide (a value
  within ~2⁻¹⁰⁶ of a rounding boundary, an exact tie, a radius below the float range) is
  decided on the ball itself (``ball.round_exactly``: an exact ball on a tie rounds to even).
  The working precision starts at 128 bits and doubles up to ``max_prec``; a point not
  certified by then (a rounding still open — an exact tie inside an inexact ball — or a ball
  still too wide) is ``Status.UNCERTIFIED``, counted, and its value must not be used.
* Formulas: the closed forms of ``reference.symbolic`` (``FORMS``/``LOG`` of each group, the
  named coefficients compiled from their sympy definitions, exact Taylor series with a
  Cauchy tail bound for |θ| ≤ 2⁻⁶). Sim(3)'s (θ, λ) coefficients are used only where
  |θ|, |λ| > 2⁻⁶; nearer those lines, and for SO(3)/SE(3) as a test-only second path
  (``GENERIC`` in each group module), the definitions are evaluated: expm of the algebra
  matrix (``arb_mat.exp``), Σ adⁿ/(n+1)! as a block of an expm, certified inverses. Each
  closed form of SO(3), S³, SE(3) and Sim(3) runs as one compiled program of the tangent and
  its coefficients (``fused``, ``compile``): the derived form, evaluated in another order.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence

import numpy as np

from reference import ops
from reference.conventions import NOTE, Convention
from reference.precise.types import Status, Truth

__all__ = ["Status", "Truth", "evaluate", "condition_numbers", "GROUP_MODULES"]

GROUP_MODULES = {
    "SO2": "so2", "SE2": "se2", "SO3": "so3", "SE3": "se3", "Sim3": "sim3", "S3": "s3",
}


def validate(group: str, op: str, inputs: Sequence[np.ndarray],
             convention: Convention) -> tuple[list[np.ndarray], int]:
    """Check shapes, dtypes and finiteness; return the inputs as float64 and the batch size."""
    kinds = ops.op(group, op).inputs
    sizes = ops.input_sizes(group, op, convention)
    if len(inputs) != len(kinds):
        raise ValueError(
            f"{group}.{op} takes {len(kinds)} input(s) ({', '.join(kinds)}), got {len(inputs)}"
        )
    out: list[np.ndarray] = []
    n = None
    for k, (x, kind, size) in enumerate(zip(inputs, kinds, sizes)):
        x = np.asarray(x)
        if x.dtype not in (np.float64, np.float32):
            raise ValueError(f"input {k} ({kind}) has dtype {x.dtype}; expected float64/float32")
        if x.ndim != 2 or x.shape[1] != size:
            raise ValueError(
                f"input {k} ({kind}) has shape {x.shape}; expected (n, {size}) for "
                f"{group}.{op} under {convention.key()}"
            )
        if n is None:
            n = x.shape[0]
        elif x.shape[0] != n:
            raise ValueError(f"input {k} ({kind}) has {x.shape[0]} points; input 0 has {n}")
        bad = np.argwhere(~np.isfinite(x))
        if bad.size:
            i, j = bad[0]
            raise ValueError(
                f"input {k} ({kind}), point {i}, component {j}: non-finite value {float(x[i, j])!r}"
            )
        out.append(x.astype(np.float64))
    return out, int(n or 0)


def evaluate(group: str, op: str, inputs: Sequence[np.ndarray],
             convention: Convention = NOTE, *, dtype: str = "float64",
             backend: str = "arb", rel_bound: float = 2.0**-80, max_prec: int = 4096,
             decimal_digits: int = 0, native: bool = True) -> Truth:
    """Reference values of ``group.op`` at each of n points (see the module docstring).
    ``native``: run the op's closed form in C where ``reference.precise.native`` covers it
    and is built (the same programs and certification; False: the Python path only)."""
    ops.op(group, op)
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected 'float64' or 'float32'")
    if backend == "mpmath":
        try:
            mp = importlib.import_module("reference.precise.mp")
        except ImportError as e:
            raise ValueError(f"backend 'mpmath' is not available: {e}") from None
        return mp.evaluate_mp(group, op, inputs, convention, dtype=dtype,
                              decimal_digits=decimal_digits)
    if backend != "arb":
        raise ValueError(f"unknown backend {backend!r}; expected 'arb' or 'mpmath'")
    if max_prec < 2:
        raise ValueError(f"max_prec = {max_prec}; expected at least 2 bits")
    arrays, n = validate(group, op, inputs, convention)
    module = importlib.import_module(f"reference.precise.{GROUP_MODULES[group]}")
    fn = module.OPS[op]
    from reference.precise.certify import run

    kernel = None
    if native:
        from reference.precise.native import kernel as native_kernel

        kernel = native_kernel(group, op, convention)
    return run(fn, arrays, n, ops.output_size(group, op, convention), convention,
               dtype=dtype, rel_bound=rel_bound, max_prec=max_prec,
               decimal_digits=decimal_digits, kernel=kernel)


def condition_numbers(group: str, op: str, inputs: Sequence[np.ndarray],
                      convention: Convention = NOTE) -> np.ndarray:
    """κ of ``group.op`` at each of n points from the derivative, by the op's own Arb function
    at high precision (``reference.precise.condition``); NaN where undecided.

    An Euler-angle output (to_euler) is judged by the rotation it rebuilds, not angle by angle
    (``verify.metrics``), and that rotation moves by the input's own rounding, about an eps:
    its κ is 1 at every point, the lock included (where the angles themselves are not
    determined at all)."""
    if ops.op(group, op).output == "euler":
        _, n = validate(group, op, inputs, convention)
        return np.ones(n)
    from reference.precise.condition import condition_numbers as kappa

    return kappa(group, op, inputs, convention)
