"""transforms3d (``axangles``, ``quaternions``): rotation matrices and wxyz quaternions.

Environment: main. transforms3d 0.4.2 is pure Python on numpy and runs with the main env's
numpy 2.4.6. It computes one point per call, so every op loops over the batch in Python (that
is part of its speed).

What is measured, op by op (``x0``, ``x1`` are the (n, size) input batches):

SO3  exp              ``axangles.axangle2mat(φ, math.hypot(*φ))``: the axis–angle API with the
                      rotation vector itself as the axis (``is_normalized=False``, the default,
                      so the library normalises the axis) and θ = ‖φ‖ computed by the caller
                      with ``math.hypot``, which scales (no underflow) and is accurate within
                      an ulp, so what is measured is the library's
     log              ``2 * quaternions.qlog(quaternions.mat2quat(R))[1:]``: transforms3d has no
                      matrix → rotation-vector function (``mat2axangle`` returns axis and angle,
                      whose product would be float arithmetic of ours), so the rotation vector
                      comes from the quaternion logarithm, whose vector part is φ/2; the factor
                      2 is exact
     to_quaternion    ``quaternions.mat2quat(R)`` (it returns the w ≥ 0 representative)
     from_quaternion  ``quaternions.quat2mat(q)``
S3   exp              ``quaternions.qexp([0, φ/2])``: the exponential of the pure quaternion
                      (0, φ/2) is the quaternion of rotation vector φ (``qexp`` is
                      exp(w)(cos‖v‖, sin‖v‖ v/‖v‖), checked in its source). Halving is exact for
                      every component except subnormal ones (which may lose their last bit:
                      an absolute change below 2⁻¹⁰⁷⁴, invisible in the normwise error of a
                      unit quaternion)
     log              ``2 * quaternions.qlog(q)[1:]``, q replaced by −q when w < 0: ``qlog`` is
                      the logarithm of the quaternion itself (for w < 0 it would give the
                      rotation vector of angle 2·acos(w) > π), while our S³ Log takes the w ≥ 0
                      representative of the rotation; the sign flip and the factor 2 are exact
     compose          ``quaternions.qmult(p, q)``
     inverse          ``quaternions.qinverse(q)`` (conj(q)/‖q‖ in 0.4.2: right for unit q only)
     act              ``quaternions.rotate_vector(v, q)`` (``is_normalized=True``, the default)

SO3  from_axis_angle  ``axangles.axangle2mat(u, θ)`` (``is_normalized=False``, the default: the
                      library normalises the axis, by ``math.sqrt(x*x + y*y + z*z)``)
S3   from_axis_angle  ``quaternions.axangle2quat(u, θ)`` (the default normalises the axis)

SO3  from_euler_<seq> ``euler.euler2mat(α, β, γ, axes="r<seq>")``, the 12 sequences: "The first
                      character is 'r' (rotating == intrinsic), or 's' (static == extrinsic)"
                      (the ``euler`` module docstring), so "r<seq>" is the catalogue's <seq>
                      with the angles in the same order (checked on every sequence against the
                      reference). The 's' codes are the same 12 rotations with the sequence and
                      the angles reversed (``euler2mat`` itself swaps the first and third angle
                      of an 'r' code and computes the reversed 's' one): not offered twice
     to_euler_<seq>   ``euler.mat2euler(R, axes="r<seq>")``, the 9 sequences whose output is in
                      the canonical ranges (see Not offered)

Conventions: quaternions are [w, x, y, z] (every docstring of ``quaternions``: "w, i, j, k");
``axangle2mat`` and ``quat2mat`` return matrices acting on column vectors ("applied to the left
of coordinate vectors"), ours. Only SO(3) and S³ are offered.
Euler angles: ``mat2euler`` (Gohlke's algorithm) takes every angle by ``math.atan2``: α, γ ∈
[−π, π] and β ∈ [−π/2, π/2] (Tait–Bryan, ``atan2(−M[k, i], cy)`` with cy ≥ 0) or [0, π]
(proper, ``atan2(sy, M[i, i])``): ``euler_range`` ``principal``; where cy (sy) ≤ 4 eps
(``_EPS4``) it sets "``az = 0.0``" of the static sequence it computes, which the final
"``if frame: ax, az = az, ax``" makes the *first* angle of an 'r' code: ``euler_lock``
``first_zero`` (the module documents no range and no lock choice; these are its source's).

dtypes: float64 only. transforms3d follows the input dtype in some functions (``qmult``,
``quat2mat``, ``qexp``, ``qlog``, ``mat2quat``) but not in others: ``qconjugate``/``qinverse``
multiply by a float64 array, ``rotate_vector`` builds a float64 array, ``axangle2mat`` takes
``math.cos``/``math.sin`` in double and ``mat2axangle`` casts to float64; a float32 case would
measure a mixture, so none is offered.

Not offered: SO(3) compose, inverse, act (transforms3d has no functions for them: a user writes
``A @ B``, ``A.T``, ``A @ p`` in numpy), Jacobians, adjoints. ``mat2euler`` of the proper
sequences of odd parity (xzx, yxy, zyz) is not SO3.to_euler: the source negates all three
angles for them ("``if parity: ax, ay, az = -ax, -ay, -az``"), so β ∈ [−π, 0], never the
canonical [0, π] (a valid representation in another range, e.g. (π + α, −β, π + γ)).
``euler2quat``/``quat2euler`` (quaternions) and ``taitbryan`` (extrinsic z-y-x: xyz again) are
not offered either: the catalogue's Euler ops are matrices, one mapping per op.
``axangles.mat2axangle`` is not SO3.to_axis_angle: its axis is an eigenvector of arbitrary sign
(``np.linalg.eig``) and its angle ``atan2(sin, cos)`` is in (−π, π], negative for half the axes.
``quaternions.quat2axangle`` is not S3.to_axis_angle: θ = 2·acos(w) ∈ [0, 2π], the quaternion's
own angle with no w ≥ 0 flip.
"""

from __future__ import annotations

from reference.euler import SEQUENCES
from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "transforms3d==0.4.2"
FILES = "envs/main/transforms3d.txt"

ADAPTERS = [Adapter(
    "transforms3d", __name__, "target", "transforms3d", env="main",
    description="transforms3d axangles/quaternions: SO(3) exp/log/quaternion conversions, "
                "S³ (wxyz), float64, one point per call",
    homepage="https://matthew-brett.github.io/transforms3d/")]

IMPORTS = "import math\n\nfrom transforms3d import axangles, euler, quaternions"

# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"):
        "np.array([axangles.axangle2mat(v, math.hypot(*v)).ravel() for v in x0])",
    ("SO3", "log"):
        "np.array([2 * quaternions.qlog(quaternions.mat2quat(m.reshape(3, 3)))[1:] "
        "for m in x0])",
    ("SO3", "to_quaternion"):
        "np.array([quaternions.mat2quat(m.reshape(3, 3)) for m in x0])",
    ("SO3", "from_quaternion"): "np.array([quaternions.quat2mat(q).ravel() for q in x0])",
    ("S3", "exp"):
        "np.array([quaternions.qexp(np.concatenate(([0.0], v / 2))) for v in x0])",
    ("S3", "log"):
        "np.array([2 * quaternions.qlog(q if q[0] >= 0 else -q)[1:] for q in x0])",
    ("S3", "compose"): "np.array([quaternions.qmult(p, q) for p, q in zip(x0, x1)])",
    ("S3", "inverse"): "np.array([quaternions.qinverse(q) for q in x0])",
    ("S3", "act"): "np.array([quaternions.rotate_vector(v, q) for q, v in zip(x0, x1)])",
    ("SO3", "from_axis_angle"):
        "np.array([axangles.axangle2mat(u, a[0]).ravel() for u, a in zip(x0, x1)])",
    ("S3", "from_axis_angle"):
        "np.array([quaternions.axangle2quat(u, a[0]) for u, a in zip(x0, x1)])",
}
# Euler angles by the 'r' (rotating = intrinsic) codes; β ∈ [−π, 0] from mat2euler for the
# proper sequences of odd parity, whose to_euler is therefore not offered.
NEGATED_BETA = ("xzx", "yxy", "zyz")
for _seq in SEQUENCES:
    EXPRESSIONS[("SO3", f"from_euler_{_seq}")] = (
        f"np.array([euler.euler2mat(*e, axes='r{_seq}').ravel() for e in x0])")
    if _seq not in NEGATED_BETA:
        EXPRESSIONS[("SO3", f"to_euler_{_seq}")] = (
            f"np.array([euler.mat2euler(m.reshape(3, 3), axes='r{_seq}') for m in x0])")

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # "w, i, j, k" in quaternions.py; float64 only: some functions promote float32 to float64.
    # mat2euler: atan2 for every angle; "az = 0.0" at the lock, swapped to the first angle of
    # an 'r' code ("if frame: ax, az = az, ax").
    convention_fields={"quaternion_order": "wxyz", "euler_range": "principal",
                       "euler_lock": "first_zero"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
