"""pyquaternion (``from pyquaternion import Quaternion``): a wxyz quaternion class, one point
per call.

Environment: main. pyquaternion 0.9.9 is pure Python on numpy and runs with the main env's
numpy 2.4.6. A ``Quaternion`` is one quaternion, so every op loops over the batch in Python
(that is part of its speed).

What is measured, op by op (``p`` is one row of the first input batch, ``v`` the same row of the
second; every method named is in ``pyquaternion/quaternion.py``):

SO3  exp              ``Quaternion(axis=p, angle=math.hypot(*p)).rotation_matrix``: the
                      axis–angle constructor with the rotation vector itself as the axis and
                      θ = ‖φ‖ computed by the caller with ``math.hypot`` (accurate within an
                      ulp, no underflow), as transforms3d's adapter does. ``_from_axis_angle``
                      raises ZeroDivisionError when ``np.dot(axis, axis) == 0`` (θ = 0, and
                      every θ below 1.5e-162 where the square underflows), and normalises the
                      axis only when ``abs(1 - ‖axis‖²) > 1e-12``: an axis whose length is
                      within 5e-13 of 1 is used as it is
     log              ``2 * Quaternion.log(q).vector`` with ``q = Quaternion(matrix=R)``,
                      replaced by −q when its w < 0 (the trace method returns either sign):
                      pyquaternion has no matrix → rotation-vector function; ``Quaternion.log``
                      is the logarithm of the quaternion itself, whose vector part is φ/2 for
                      the w ≥ 0 representative; the sign flip and the factor 2 are exact
     to_quaternion    ``Quaternion(matrix=R).elements`` (``_from_matrix``'s trace method;
                      its sign as returned; it first checks R Rᵀ ≈ I and det R ≈ 1 with
                      rtol 1e-5, atol 1e-8)
     from_quaternion  ``Quaternion(q).rotation_matrix`` (it normalises q in place when
                      ``abs(1 − ‖q‖²) ≥ 1e-14``, then forms Q(q) Q̄(q)ᵀ)
     to_euler_xyz     ``Quaternion(matrix=R).yaw_pitch_roll[::-1]``: pyquaternion has Euler
                      angles only as this property of a Quaternion, and ``Quaternion(matrix=R)``
                      is its documented constructor from a matrix (as for log and
                      to_quaternion), so the pair is the library's one way. Its docstring calls
                      the angles "intrinsic Tait-Bryan angles following the z-y'-x'' convention"
                      but then says "The resulting rotation_matrix would be R = R_x(roll)
                      R_y(pitch) R_z(yaw)", and the code (pitch = arcsin(2(wy + zx))) is the
                      latter: our xyz at (roll, pitch, yaw), reversed by the adapter (the
                      conformance run confirms it; the z-y′-x″ reading is an O(1) error).
                      Ranges: yaw, roll "in the range [-pi, pi]" (atan2), pitch arcsin
                      (principal); no branch at the lock (``euler_lock=any``). There is no
                      Euler → Quaternion constructor, so no from_euler
S3   exp              ``Quaternion.exp(Quaternion(vector=p / 2)).elements``: ``Quaternion.exp``
                      is the quaternion exponential exp(w)(cos‖v‖, sin‖v‖ v/‖v‖) (its source),
                      so the exponential of the pure quaternion (0, φ/2) is the unit quaternion
                      of rotation vector φ, our S³ Exp; the factor ½ is exact except for
                      subnormal components (an absolute change below 2⁻¹⁰⁷⁴)
     log              ``2 * Quaternion.log(Quaternion(q)).vector``, q replaced by −q when
                      w < 0: ``Quaternion.log`` is (log‖q‖, arccos(w/‖q‖) v/‖v‖), the other
                      branch (angle 2·arccos(w) > π) for w < 0, while our S³ Log takes the
                      w ≥ 0 representative; sign flip and factor 2 exact
     from_axis_angle  ``Quaternion(axis=u, angle=θ).elements`` (``_from_axis_angle``: the axis
                      normalised only when ``abs(1 − ‖u‖²) > 1e-12``, as for SO3 exp); SO3
                      from_axis_angle is its ``.rotation_matrix``
     compose          ``(Quaternion(p) * Quaternion(v)).elements`` (``__mul__``: the 4×4
                      matrix Q(p) times v)
     inverse          ``Quaternion(p).inverse.elements``: conj(q)/‖q‖²
     act              ``Quaternion(p).rotate(v)``: q (0, v) q*, q normalised first when
                      ``abs(1 − ‖q‖²) ≥ 1e-14``
     adjoint          ``Quaternion(p).rotation_matrix``: R(q), the adjoint of S³ acting on
                      rotation vectors

Conventions: quaternions are [w, x, y, z] (``Quaternion(scalar=…, vector=…)`` stores
``np.hstack((scalar, vector))``; ``.scalar`` is ``q[0]``, ``.vector`` ``q[1:4]``);
``rotation_matrix`` acts on column vectors (it equals ``rotate`` of the unit vectors), ours.
Only SO(3) (Exp, Log, quaternion conversions) and S³ are offered.

Found (tests/libs/test_pyquaternion_lib.py; figures from ``lieverify check pyquaternion
--budget quick``, errors against the reference):

- SO(3) Exp raises ZeroDivisionError where ``np.dot(axis, axis)`` is 0: θ = 0 and
  θ < 1.5e-162 (the zero and subnormal regimes, and the smallest tiny point).
- SO(3) Exp of a rotation vector whose length is within 5e-13 of 1 keeps the length error (the
  axis is not normalised): 1400 eps at ‖φ‖ = 1 + 4.5e-13, κ 0.82. The sampled regimes rarely
  land there.
- ``Quaternion.log``'s angle arccos(w/‖q‖): S³ and SO(3) Log of every rotation by θ ≤ 2e-8 is
  0 (4.5e15 eps in the tiny and small regimes, 2e11 in the subnormal one), and it loses 1/θ at
  moderate angles (7.1e3 eps for S³, 7.9e3 for SO(3) in the medium regime; θ ≈ 0.03, κ < 300).

- ``yaw_pitch_roll``: yaw and roll are atan2 of products that both vanish at the lock, so the
  rotation rebuilt is off by about 1/δ eps at δ from the lock (5.7e7 eps at 1e-8, 7e14 near
  1e-15; κ 1); the pitch's arcsin is unclamped, NaN where its argument rounds past 1 (5 of 33
  near-lock points, 3 of 8 at it); exactly at the lock (the test's point) it returns
  (0, π/2, 0), the whole α − γ lost (2.9e15 eps). In the generic regime 8.9 eps at a point
  0.28 from the lock.

An exception the library raises (the axis–angle constructor's zero axis) is not caught: the
case fails as a whole, as with every other adapter, and the report isolates the input that
fails alone (a NaN row would misstate what the library does, and its snippet would not
reproduce it).

dtypes: float64 only: ``Quaternion`` converts every entry with ``float()``.

Not offered: SO(3) compose, inverse, act of matrices (pyquaternion works on quaternions),
Jacobians, SE(3). ``q.axis``/``q.angle`` are not to_axis_angle: ``angle`` is
``_wrap_angle(2·atan2(‖v‖, w))`` in (−π, π], negative for w < 0 (the docstring: "rotation
indicated by the sign"), and ``axis`` is [0, 0, 0] where ‖v‖ < 1e-17.

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on each
row, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "pyquaternion==0.9.9"
FILES = "envs/main/pyquaternion.txt"

ADAPTERS = [Adapter(
    "pyquaternion", __name__, "target", "pyquaternion", env="main",
    description="pyquaternion's Quaternion class: SO(3) exp/log/quaternion conversions, S³ "
                "(wxyz), float64, one point per call",
    homepage="https://kieranwynn.github.io/pyquaternion/")]

IMPORTS = "import math\n\nfrom pyquaternion import Quaternion"

_FROM_R = "(q := Quaternion(matrix=p.reshape(3, 3)))"

# (group, op) -> the library calls on one row p (and v) of the input batches.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "Quaternion(axis=p, angle=math.hypot(*p)).rotation_matrix",
    ("SO3", "log"): f"2 * Quaternion.log(q if {_FROM_R}.scalar >= 0 else -q).vector",
    ("SO3", "to_quaternion"): "Quaternion(matrix=p.reshape(3, 3)).elements",
    ("SO3", "from_quaternion"): "Quaternion(p).rotation_matrix",
    # yaw_pitch_roll of R = Rx(roll) Ry(pitch) Rz(yaw): our xyz, the angles reversed (see
    # the module docstring).
    ("SO3", "to_euler_xyz"): "Quaternion(matrix=p.reshape(3, 3)).yaw_pitch_roll[::-1]",
    ("S3", "exp"): "Quaternion.exp(Quaternion(vector=p / 2)).elements",
    ("S3", "log"): "2 * Quaternion.log(Quaternion(p if p[0] >= 0 else -p)).vector",
    ("S3", "compose"): "(Quaternion(p) * Quaternion(v)).elements",
    ("S3", "inverse"): "Quaternion(p).inverse.elements",
    ("S3", "act"): "Quaternion(p).rotate(v)",
    ("S3", "adjoint"): "Quaternion(p).rotation_matrix",
    # The axis–angle constructor, p the axis, v the angle (see the docstring).
    ("SO3", "from_axis_angle"): "Quaternion(axis=p, angle=v[0]).rotation_matrix",
    ("S3", "from_axis_angle"): "Quaternion(axis=p, angle=v[0]).elements",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS, per_point=True,
    # q = hstack((scalar, vector)); every entry goes through float().
    convention_fields={"quaternion_order": "wxyz",
                       # yaw_pitch_roll: yaw, roll "in the range [-pi, pi]", pitch arcsin;
                       # no branch at the lock (pyquaternion/quaternion.py)
                       "euler_range": "principal", "euler_lock": "any"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
