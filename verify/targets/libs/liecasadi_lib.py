"""liecasadi (``from liecasadi import SO3, SO3Tangent, SE3, SE3Tangent``): SO(3) and SE(3) on
unit quaternions, written in CasADi expressions, evaluated numerically on ``casadi.DM`` as its
users do when they check an MPC model (one point per call).

Environment: main. liecasadi 0.0.7 is pure Python on casadi 3.8.2 (an abi3 wheel) and numpy;
both install and compute with the main env's numpy 2.4.6 (``pip install --dry-run`` moves
nothing else). Every op below is the library's public API on ``cs.DM`` inputs.

What is measured, op by op (``p`` is one row of the first input batch, ``v`` the same row of
the second; ``D(x)`` is ``cs.DM(x)``; the source is ``liecasadi/so3.py`` and ``se3.py``):

SO3  exp              ``SO3Tangent(D(p)).exp().as_matrix()``: θ = ‖φ + eps‖ (eps added to
                      every component, ``cs.np.finfo(np.float64).eps``), q = (φ/θ sin(θ/2),
                      cos(θ/2)); ``as_matrix`` is I + 2w[v]× + 2[v]×²
     log              ``SO3.from_matrix(D(R)).log().vec``: ``from_matrix`` takes each quaternion
                      component as ½ sign(·)·√(1 ± R₀₀ ± R₁₁ ± R₂₂) (the signs from the
                      off-diagonal differences, ``cs.sign``, which is 0 at 0); ``log`` is
                      2 v atan2(n, w)/n with n = ‖v + eps‖
     to_quaternion    ``SO3.from_matrix(D(R)).as_quat().coeffs()`` ([x, y, z, w], w ≥ 0)
     from_quaternion  ``SO3.from_quat(D(q)).as_matrix()``
SE3  exp              ``SE3Tangent(D(τ)).exp()``: [v; ω], rotation as SO3 exp, translation
                      V v with V = I + (1 − cos θ)/θ [u]× + (θ − sin θ)/θ [u]×², u = ω/θ,
                      θ = ‖ω + eps‖; output ``cs.vertcat(X.xyzw, X.pos)``
     log              ``SE3.from_position_quaternion(D(t), D(q)).log().vec``: φ from SO3 log,
                      ρ = ``cs.inv(V)`` t
     adjoint          ``SE3.as_adjoint_transform()``: [[R, [t]×R], [0, R]], the adjoint for
                      [v; ω] tangents
     compose          ``A * B`` (quaternion product, t_A + R_A t_B)
     inverse          ``X.inverse()`` (conjugate quaternion, −R⁻¹t)
S3   exp              ``SO3Tangent(D(φ)).exp().xyzw``
     log              ``SO3.from_quat(D(q)).log().vec``
     compose          ``(SO3.from_quat(D(p)) * SO3.from_quat(D(v))).xyzw`` (``Quaternion.
                      product``)
     inverse          ``SO3.from_quat(D(q)).inverse().xyzw`` (the conjugate: right for unit q)
     act              ``SO3.from_quat(D(q)).act(D(p))``: ``as_matrix() @ p``
     adjoint          ``SO3.from_quat(D(q)).as_matrix()``: R(q), the adjoint of S³ on
                      rotation vectors

Conventions (declared in ``_convention()``; every field checked by ``lieverify conformance
liecasadi``): quaternions [x, y, z, w] (``SO3(xyzw=...)``; ``Identity()`` is
``cs.vertcat(0, 0, 0, 1)``; ``Quaternion.w`` is ``xyzw[3]``); SE(3) tangents [v; ω], translation
first (``SE3Tangent.exp``: ``rot = SO3Tangent(vec[3:]).exp()``, ``trans = V @ vec[:3]``;
``SE3.log`` returns ``cs.vertcat(cs.inv(V) @ self.pos, vec)``): ``tangent_order=rho_phi``;
SE(3) elements are (position, quaternion) (``SE3(pos, xyzw)``, ``from_position_quaternion``),
so ``rotation_form=quaternion``: [q (xyzw), t]; ``SO3Tangent.exp`` takes the rotation vector;
``as_matrix`` acts on column vectors (``act`` is ``as_matrix() @ pos``).

Found (tests/libs/test_liecasadi_lib.py; figures from ``lieverify gate liecasadi --budget
quick``, errors against the reference, κ its condition number):

- ``SO3.from_matrix`` takes every quaternion component from the square root of a cancelling
  sum (√(R₀₀ − R₁₁ − R₂₂ + 1) for x): the small components lose half their digits, 1.5e7 to
  2.1e7 eps for ``to_quaternion`` in every regime (κ < 1). SO(3) Log goes through it: Log is
  exactly 0 for θ ≲ 1e-8 (4.5e15 eps, a 100 % error, κ 2), 1.8e15 eps in the small regime,
  3.4e8 in the medium one, 7.4e6 near π.
- ``SE3Tangent.exp`` and ``SE3.log`` take 1 − cos θ as written in V (no small-angle branch:
  the ``approx`` branch of ``SO3Tangent.exp`` is defined but never called): 1e7 eps in the
  tiny and small regimes (κ 1).
- ``SO3.log`` forms 2 v atan2(n, w) before dividing by n = ‖v + eps‖ ≈ √3 eps: for a subnormal
  or nearly subnormal v the product underflows (1.8e11 eps in the subnormal regime, Log of
  q = (3e-310, 0, 0, 1) is 0; 7.8e3 eps in the tiny one).
- S³ and SE(3) Log of a quaternion with w < 0 is the other branch, ‖φ‖ > π (θ/2 = atan2(n, w)
  ∈ [0, π]): the S³ log of q itself, not of the w ≥ 0 representative the catalogue takes (5
  of the 15 near-π points). A convention difference, valid as a rotation.

dtypes: float64 only (``casadi.DM`` is double).

Not offered: SO(3) compose, inverse and act of matrices (a matrix user would multiply the
matrices; through liecasadi they go ``from_matrix`` → quaternion → ``as_matrix``, which measures
``from_matrix`` again); SE(3) act (no SE3 method acts on a point: ``SE3.act`` does not exist);
``as_coadjoint_transform`` (the catalogue has no coadjoint); Jacobians (liecasadi has none);
``DualQuaternion``; ``SO3.from_euler``/``as_euler``; SO(2), SE(2), Sim(3).

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on each
row, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = ["liecasadi==0.0.7", "casadi==3.8.2"]
FILES = "envs/main/liecasadi.txt"

ADAPTERS = [Adapter(
    "liecasadi", __name__, "target", "liecasadi", env="main",
    description="liecasadi (CasADi Lie groups): SO3/SE3 exp, log, compose, inverse, adjoint, "
                "quaternions (xyzw), evaluated on casadi.DM, float64, one point per call",
    homepage="https://github.com/ami-iit/liecasadi")]

IMPORTS = "import casadi as cs\nfrom liecasadi import SE3, SO3, SE3Tangent, SO3Tangent"

_R = "SO3.from_matrix(cs.DM(p.reshape(3, 3)))"
_Q = "SO3.from_quat(cs.DM(p))"
_X = "SE3.from_position_quaternion(cs.DM(p[4:]), cs.DM(p[:4]))"
_Y = "SE3.from_position_quaternion(cs.DM(v[4:]), cs.DM(v[:4]))"


def _se3(element: str) -> str:
    """The SE3 ``element`` in our quaternion form: [xyzw, t]."""
    return f"cs.vertcat({element}.xyzw, {element}.pos)"


# (group, op) -> the library calls on one row p (and v) of the input batches.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "SO3Tangent(cs.DM(p)).exp().as_matrix()",
    ("SO3", "log"): f"{_R}.log().vec",
    ("SO3", "to_quaternion"): f"{_R}.as_quat().coeffs()",
    ("SO3", "from_quaternion"): f"{_Q}.as_matrix()",
    ("SE3", "exp"): "cs.vertcat(*(lambda X: (X.xyzw, X.pos))(SE3Tangent(cs.DM(p)).exp()))",
    ("SE3", "log"): f"{_X}.log().vec",
    ("SE3", "adjoint"): f"{_X}.as_adjoint_transform()",
    ("SE3", "compose"): _se3(f"({_X} * {_Y})"),
    ("SE3", "inverse"): _se3(f"{_X}.inverse()"),
    ("S3", "exp"): "SO3Tangent(cs.DM(p)).exp().xyzw",
    ("S3", "log"): f"{_Q}.log().vec",
    ("S3", "compose"): f"({_Q} * SO3.from_quat(cs.DM(v))).xyzw",
    ("S3", "inverse"): f"{_Q}.inverse().xyzw",
    ("S3", "act"): f"{_Q}.act(cs.DM(v))",
    ("S3", "adjoint"): f"{_Q}.as_matrix()",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS, per_point=True,
    # [v; ω], xyzw, SE3 as (quaternion, position): see the docstring; casadi.DM is double.
    convention_fields={"tangent_order": "rho_phi", "quaternion_order": "xyzw",
                       "rotation_form": "quaternion"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
