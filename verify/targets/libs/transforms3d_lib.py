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

Conventions: quaternions are [w, x, y, z] (every docstring of ``quaternions``: "w, i, j, k");
``axangle2mat`` and ``quat2mat`` return matrices acting on column vectors ("applied to the left
of coordinate vectors"), ours. Only SO(3) and S³ are offered.

dtypes: float64 only. transforms3d follows the input dtype in some functions (``qmult``,
``quat2mat``, ``qexp``, ``qlog``, ``mat2quat``) but not in others: ``qconjugate``/``qinverse``
multiply by a float64 array, ``rotate_vector`` builds a float64 array, ``axangle2mat`` takes
``math.cos``/``math.sin`` in double and ``mat2axangle`` casts to float64; a float32 case would
measure a mixture, so none is offered.

Not offered: SO(3) compose, inverse, act (transforms3d has no functions for them: a user writes
``A @ B``, ``A.T``, ``A @ p`` in numpy), Jacobians, adjoints; ``euler`` maps onto none of our ops.
``axangles.mat2axangle`` is not SO3.to_axis_angle: its axis is an eigenvector of arbitrary sign
(``np.linalg.eig``) and its angle ``atan2(sin, cos)`` is in (−π, π], negative for half the axes.
``quaternions.quat2axangle`` is not S3.to_axis_angle: θ = 2·acos(w) ∈ [0, 2π], the quaternion's
own angle with no w ≥ 0 flip.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "transforms3d==0.4.2"
FILES = "envs/main/transforms3d.txt"

ADAPTERS = [Adapter(
    "transforms3d", __name__, "target", "transforms3d", env="main",
    description="transforms3d axangles/quaternions: SO(3) exp/log/quaternion conversions, "
                "S³ (wxyz), float64, one point per call",
    homepage="https://matthew-brett.github.io/transforms3d/")]

IMPORTS = "import math\n\nfrom transforms3d import axangles, quaternions"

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

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # "w, i, j, k" in quaternions.py; float64 only: some functions promote float32 to float64.
    convention_fields={"quaternion_order": "wxyz"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
