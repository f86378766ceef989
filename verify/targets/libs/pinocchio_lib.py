"""Pinocchio (pip ``pin``, ``import pinocchio as pin``): SO(3), SE(3) and unit quaternions from
its spatial-algebra module (``pinocchio/spatial/explog.hpp``), one point per call.

Environment: main. pin 4.1.0 (a cmeel wheel of the C++ library with its eigenpy/Boost.Python
bindings; it pulls libpinocchio, coal, eigenpy and cmeel-boost) installs with the main env's
numpy 2.4.6 and imports and computes there: checked by running every op below on numpy 2.4.6.
The bindings take one element per call, so every op loops over the batch in Python.

What is measured, op by op (``p`` is one row of the first input batch, ``v`` the same row of
the second; ``M(p)`` is ``pin.SE3(p.reshape(4, 4))``, ``Q(p)`` is ``pin.Quaternion(p)``; the
C++ is in ``include/pinocchio/src/spatial/explog.hxx``, ``log.hxx`` and
``explog-quaternion.hxx`` of the wheel):

SO3  exp              ``pin.exp3(p)``: Rodrigues' formula with θ² = ‖φ‖² + eps², Taylor
                      expansions below ``TaylorSeriesExpansion::precision<3>()``
     log              ``pin.log3(R)``: R is first re-orthonormalised by columns
                      (``renormalize_rotation_matrix``), θ from ``acos((tr R − 1)/2)`` in the
                      middle range and a square-root expansion near 0 and π, plus a separate
                      axis branch near π
     jr               ``pin.Jexp3(p)``: the right Jacobian J_r(φ) = sinθ/θ I − (1 − cosθ)/θ²
                      [φ]× + (1 − sinθ/θ)/θ² φφᵀ (its documented formula, "right
                      differentiation ... unless otherwise specified")
     jr_inv_log       ``pin.Jlog3(R)``: "the right derivative of log3" (``explog.hxx``),
                      J_r⁻¹ at Pinocchio's own log3(R): (θ sin θ/(2(1 − cos θ))) I + ½[log]×
                      + (1/θ² − sin θ/(2θ(1 − cos θ))) log logᵀ, a Taylor expansion below
                      ``precision<3>()``
     to_quaternion    ``Q(R).coeffs()``: Eigen's matrix → quaternion; [x, y, z, w] storage;
                      its sign as Eigen returns it
     from_quaternion  ``Q(q).toRotationMatrix()``: Eigen's formula for a unit quaternion (no
                      normalisation)
     from_euler_zyx   ``pin.rpy.rpyToMatrix(e[2], e[1], e[0])``: ``src/math/rpy.hxx``: "Given
                      r, p, y, the rotation is given as R = R_z(y)R_y(p)R_x(r)", our zyx with
                      the angles reversed by the adapter; computed as the product of three
                      ``AngleAxis`` (quaternions), then ``toRotationMatrix``
     to_euler_zyx     ``pin.rpy.matrixToRpy(R)[::-1]`` (reversed back to (y, p, r)): Eigen's
                      ``R.eulerAngles(2, 1, 0).reverse()``, then moved into the ranges that
                      ``rpy.hxx`` guarantees, "r∈[−π,π] p∈[−π/2,π/2] y∈[−π,π], unlike Eigen's
                      eulerAngles() function" (``euler_range=principal``); at the lock Eigen
                      takes its first angle, the yaw, as atan2(R₁₀, R₀₀) of two zeros, 0, and
                      puts the whole rotation in the roll: our α = 0, ``euler_lock=first_zero``
SE3  exp              ``pin.exp6(p).homogeneous``: the tangent is a ``Motion`` [v; ω], linear
                      part first: ``tangent_order=rho_phi``
     log              ``pin.log6(M(p)).vector`` ([v; ω])
     jr               ``pin.Jexp6(p)``: the right Jacobian of exp6 in [v; ω] order ("Derivative
                      of exp6"; Pinocchio's Jacobians are right ones), built from ``Jexp3`` and
                      the closed form of its off-diagonal block
     jr_inv_log       ``pin.Jlog6(M(p))``: "the right derivative of log6" (``explog.hxx``),
                      J_r⁻¹ at log6(M) in [v; ω] order, [[Jlog3, J·Jlog3], [0, Jlog3]]
     adjoint          ``M(p).action``: the 6×6 action matrix of the SE(3) element on motions,
                      [[R, [t]×R], [0, R]] in [v; ω] order, our Ad(X)
     compose          ``(M(p) * M(v)).homogeneous``
     inverse          ``M(p).inverse().homogeneous`` (Rᵀ, −Rᵀt)
     act              ``M(p).act(v)``: R v + t
S3   exp              ``pin.exp3_quat(p)``: the unit quaternion of rotation vector φ, as
                      [x, y, z, w]
     log              ``pin.log3(q)`` on the 4-vector q ([x, y, z, w]): the quaternion overload,
                      which takes the w ≥ 0 representative itself (``pos_neg`` in
                      ``explog-quaternion.hxx``) and θ/2 = atan2(‖v‖, |w|)
     compose          ``(Q(p) * Q(v)).coeffs()``
     inverse          ``Q(p).inverse().coeffs()``: Eigen's conj(q)/‖q‖²
     act              ``Q(p)._transformVector(v)``: Eigen's rotation of a vector by a quaternion
                      (public in Eigen despite the underscore; it assumes a unit q)
     adjoint          ``Q(p).toRotationMatrix()``: R(q), the adjoint of S³ acting on rotation
                      vectors

Found (tests/libs/test_pinocchio_lib.py; figures from ``lieverify check pinocchio --budget
quick``, errors against the reference, κ its condition number at the point):

- ``Jexp6`` is NaN at ω = 2π (6 of the 8 near-2π points): its β has the factor
  1/(2(1 − cos θ)), while J_r itself is finite there (κ 1.4).
- ``Jexp6`` loses ten digits at small angles: above the Taylor threshold eps^(1/4) = 1.2e-4,
  β′/θ = −2/θ⁴ + … cancels (3e10 eps at θ = 1.5e-4, κ 1; 1.9e5 eps at θ = 0.016, κ 0.95).
- ``Jexp3`` and ``exp6`` take (1 − cos θ)/θ² and (1 − sin θ/θ)/θ² as written above the same
  threshold: 660 eps for J_r at θ = 2.2e-4 (κ < 1e-4), 715 eps for SE(3) Exp at θ = 3.4e-4 with
  ‖ρ‖ = 2.8e5 (κ 1).
- ``log3`` (and ``log6`` through it): for tr R > 3 − eps^(1/3) (θ < 2.5e-3) θ is taken as
  √(2(1 − cos θ)) = 2 sin(θ/2), whose error θ²/24 reaches θ/sin θ as θ⁴/72 (1500 eps at
  θ = 2.2e-3, κ 2); just below π, acos((tr R − 1)/2) near −1 and the factor θ/sin θ amplify
  the trace's rounding (550 eps for SO(3) at θ ≈ 3.11, 3200 eps for SE(3) at θ ≈ 3.13, κ below
  0.6). ``Jlog3``/``Jlog6`` keep it (J_r⁻¹ at log3's value): 668 and 3950 eps, κ below 0.6.
- ``Jlog3`` (and ``Jlog6`` through it) above its Taylor threshold: sin θ/(1 − cos θ) carries
  the rounding of 1 − cos θ, eps/θ² relative, into the diagonal (≈ 1) and into
  1/θ² − sin θ/(2θ(1 − cos θ)) (≈ 1/12, which cancels): 6.8e6 eps for SO(3) at θ = 1.5e-4
  (κ 1e-4), 1.1e11 eps for SE(3) at θ = 1.6e-4 with ‖t‖ ≈ 50 (κ 1).

Conventions (declared in ``target()``; every field checked by ``lieverify conformance
pinocchio``): tangent [v; ω] (``Motion``: "linear" then "angular"), ``tangent_order=rho_phi``;
quaternions [x, y, z, w] (the ``pin.Quaternion(vec4)`` docstring: "a 4D vector representing
quaternion coefficients in the order xyzw"; ``coeffs()`` returns the same order); SE(3) elements
are 4×4 homogeneous matrices (``SE3(H)``, ``.homogeneous``), matrices act on column vectors.

dtypes: float64 only (the bindings are compiled for double; float32 input is converted).

Not offered: ``jr_inv`` (Pinocchio's J_r⁻¹ is ``Jlog3``/``Jlog6`` of an element, offered as
``jr_inv_log``; measuring them as ``jr_inv`` would mean feeding them ``exp3(φ)``, Pinocchio's own
rounding of the input); S³ ``jr_inv_log`` (the Python ``Jlog3`` takes a matrix only). SO(3)
compose, inverse and act (numpy matrix arithmetic in
Python), SO(3)/SE(3) left Jacobians and their inverses (Pinocchio has none), SE(3) V,
Sim(3), SO(2), SE(2) (Pinocchio's SE(2) lives in its Lie-group module on configuration
vectors, not as a spatial-algebra type). Of the manifold ops only SE(3) and S³ interpolate
(``SE3.Interpolate``, ``Quaternion.slerp``); the Lie-group module's ``integrate``/``difference``
work on configuration vectors ([t, q xyzw] for SE(3)) and its SO(3) ``difference`` treats q
and −q alike (an SO(3) ⊖, not S³'s), so they are left out.

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on each
row, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "pin==4.1.0"
FILES = "envs/main/pin.txt"

ADAPTERS = [Adapter(
    "pinocchio", __name__, "target", "pin", env="main",
    description="Pinocchio spatial algebra: SO(3) exp3/log3/Jexp3/Jlog3, SE(3) "
                "exp6/log6/Jexp6/Jlog6 and "
                "SE3 methods, quaternions (xyzw), float64, one point per call",
    homepage="https://github.com/stack-of-tasks/pinocchio")]

IMPORTS = "import pinocchio as pin"

_M = "pin.SE3(p.reshape(4, 4))"

# (group, op) -> the library calls on one row p (and v, t) of the input batches.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "pin.exp3(p)",
    ("SO3", "log"): "pin.log3(p.reshape(3, 3))",
    ("SO3", "jr"): "pin.Jexp3(p)",
    ("SO3", "jr_inv_log"): "pin.Jlog3(p.reshape(3, 3))",
    ("SO3", "to_quaternion"): "pin.Quaternion(p.reshape(3, 3)).coeffs()",
    ("SO3", "from_quaternion"): "pin.Quaternion(p).toRotationMatrix()",
    # Euler angles: pinocchio.rpy, R = Rz(y) Ry(p) Rx(r) from (r, p, y): our zyx with the
    # angles reversed (see the module docstring).
    ("SO3", "from_euler_zyx"): "pin.rpy.rpyToMatrix(p[2], p[1], p[0])",
    ("SO3", "to_euler_zyx"): "pin.rpy.matrixToRpy(p.reshape(3, 3))[::-1]",
    ("SE3", "exp"): "pin.exp6(p).homogeneous",
    ("SE3", "log"): f"pin.log6({_M}).vector",
    ("SE3", "jr"): "pin.Jexp6(p)",
    ("SE3", "jr_inv_log"): f"pin.Jlog6({_M})",
    ("SE3", "adjoint"): f"{_M}.action",
    ("SE3", "compose"): f"({_M} * pin.SE3(v.reshape(4, 4))).homogeneous",
    ("SE3", "inverse"): f"{_M}.inverse().homogeneous",
    ("SE3", "act"): f"{_M}.act(v)",
    ("S3", "exp"): "pin.exp3_quat(p)",
    ("S3", "log"): "pin.log3(p)",
    ("S3", "compose"): "(pin.Quaternion(p) * pin.Quaternion(v)).coeffs()",
    ("S3", "inverse"): "pin.Quaternion(p).inverse().coeffs()",
    ("S3", "act"): "pin.Quaternion(p)._transformVector(v)",
    ("S3", "adjoint"): "pin.Quaternion(p).toRotationMatrix()",
    # Interpolation, t the third input's one entry. SE3::Interpolate(A, B, alpha)
    # (spatial/se3-tpl.hpp, defined in spatial/explog.hpp): A * exp6(alpha * log6(A.actInv(B))),
    # X·Exp(t·Log(X⁻¹Y)): our interpolate. Quaternion.slerp(t, other) is Eigen's
    # QuaternionBase::slerp (Geometry/Quaternion.h): the sine-ratio weights of acos(|d|),
    # d = q0·q1, the second weight negated where d < 0 (the shorter arc: our interpolate),
    # and (1 − t, t) where |d| ≥ 1 − epsilon (Eigen 3.3 on; not dummy_precision).
    ("SE3", "interpolate"):
        f"pin.SE3.Interpolate({_M}, pin.SE3(v.reshape(4, 4)), t[0]).homogeneous",
    ("S3", "interpolate"): "pin.Quaternion(p).slerp(t[0], pin.Quaternion(v)).coeffs()",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS, per_point=True, label="Pinocchio",
    # Motion [v; ω]; Quaternion coeffs xyzw; the bindings are compiled for double.
    convention_fields={"tangent_order": "rho_phi", "quaternion_order": "xyzw",
                       # matrixToRpy: "r∈[−π,π] p∈[−π/2,π/2] y∈[−π,π]" (src/math/rpy.hxx);
                       # at the lock Eigen's eulerAngles(2, 1, 0) sets its first angle, the
                       # yaw, to 0
                       "euler_range": "principal", "euler_lock": "first_zero"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
