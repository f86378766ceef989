"""SymForce's generated Python runtime package ``sym``: Rot2, Rot3, Pose2, Pose3.

Environment: main. ``sym`` is the distribution ``symforce-sym`` (0.12.0, the runtime half of
symforce 0.12.0: the generated geometry classes, which need only numpy). It installs and imports
with the main env's numpy 2.4.6. The symbolic ``symforce`` package (code generation, sympy,
scipy, clang-format) is not needed to run the generated code and is not installed.

Two targets, the same calls with two choices of ``epsilon``, SymForce's singularity guard:

``symforce``      every method at its default argument, which is what ``Rot3.from_tangent(v)``
                  and ``R.to_tangent()`` give a user: ``epsilon=1e-8`` for ``from_tangent`` and
                  ``to_tangent`` (``def from_tangent(cls, vec, epsilon: float = 1e-8)`` in
                  ``sym/rot3.py``, ``rot2.py``), ``epsilon=0.0`` for
                  ``Rot3.from_rotation_matrix``;
``symforce-eps``  every method given ``epsilon=sym.epsilon``, the package's numeric epsilon
                  (``sym/__init__.py``: ``epsilon = 2.220446049250313e-15``, 10 × machine
                  epsilon, symforce's ``numeric_epsilon``).

The epsilon enters the formulas themselves, so it costs accuracy away from the singularity:
``Rot3.to_tangent`` computes ``2·acos(min(|w|, 1 − ε)) / sqrt(1 − min(|w|, 1 − ε)²)``, so every
rotation with |w| > 1 − ε (θ below about 2.8e-4 for ε = 1e-8) gets the factor of the clamped
angle; ``Rot2.to_tangent`` is ``atan2(s, c + copysign(ε, c))``, which shifts every angle by about
ε·sin θ; ``from_tangent`` uses ``sqrt(ε² + θ²)`` as the angle.

SymForce computes per element (scalar ``math`` code): each op is one call per point, looped.
``a``, ``b`` are one point's inputs (1-D float64 arrays, our layout; E is the epsilon argument):

SO2   exp, log    ``Rot2.from_tangent(a, E).to_rotation_matrix()``, ``Rot2([c, s]).to_tangent(E)``
      compose, inverse, act: ``Rot2 * Rot2``, ``inverse()``, ``Rot2 * p``
SO3   exp, log    ``Rot3.from_tangent(a, E).to_rotation_matrix()``,
                  ``Rot3.from_rotation_matrix(R, E).to_tangent(E)``
      to_quaternion ``Rot3.from_rotation_matrix(R, E).to_storage()`` (Shepperd's method; w may
                  come out negative: the metric accepts ±q and counts sign flips)
      from_quaternion ``Rot3(q).to_rotation_matrix()``
      from_euler_zyx ``Rot3.from_yaw_pitch_roll(y, p, r).to_rotation_matrix()`` ("Construct
                  from yaw, pitch, and roll Euler angles"; the generated code is the quaternion
                  product of the three half-angle rotations about z, y, x: R = Rz(y) Ry(p)
                  Rx(r), our zyx in its own angle order, checked by the conformance run)
      to_euler_zyx ``Rot3.from_rotation_matrix(R, E).to_yaw_pitch_roll()``: yaw and roll
                  atan2 of quaternion products, pitch −asin of a clamped one (principal
                  ranges); there is no branch at the lock ("the yaw and roll angles are not
                  uniquely defined, so the returned values are not unique in this case"), so
                  no lock choice is declared (``euler_lock=any``)
      compose, inverse, act: through ``Rot3.from_rotation_matrix`` and back with
                  ``to_rotation_matrix``: a matrix user has no other way, so the conversions
                  are part of what is measured
S3    exp, log    ``Rot3.from_tangent(a, E).to_storage()``, ``Rot3(q).to_tangent(E)``: SymForce's
                  Rot3 is a unit quaternion and its tangent the rotation vector, our S³
                  (``to_tangent`` takes ``copysign(1, w)``: the w ≥ 0 representative)
      compose, inverse, act on quaternions
SE2   compose, inverse, act: ``Pose2(Rot2([X00, X10]), [X02, X12])``, out through
                  ``to_homogenous_matrix()``
SE3   compose, inverse, act on the storage [qx, qy, qz, qw, x, y, z] (``Pose3.from_storage``)

Not SE(2)/SE(3) exp and log: ``Pose3.from_tangent`` is the decoupled SO(3) × R³ retraction, not
the SE(3) exponential. The ``sym.Pose3`` docstring says so ("This class is on the PRODUCT
manifold ... There is no hat operator, because from_tangent/to_tangent is not the matrix
exp/log"; the generated ``ops/pose3/lie_group_ops.py`` copies ``vec[3:6]`` into the translation
and ``to_tangent`` returns the translation as is), and ``Pose2`` is built the same way, so
neither is declared as our Exp/Log (``test_pose3_from_tangent_is_not_the_se3_exponential``
measures the difference). SymForce's SE(3) exponential is the symbolic ``Pose3_SE3``, which
has no runtime equivalent (its docstring).

Conventions (declared in ``target()``): quaternions [x, y, z, w] (``sym.Rot3``: "Backed by a
quaternion with (x, y, z, w) storage"; ``from_rotation_matrix`` returns ``from_storage([x, y, z,
w])``); SE(3) elements in quaternion form, [q, t] with q in that order (``sym.Pose3``: "The
storage is a quaternion (x, y, z, w) for rotation followed by position (x, y, z)"):
``rotation_form="quaternion"``; tangent order rotation first (``Pose3``: "3 elements for
rotation followed by 3 elements for translation") — only the layouts of elements and points
matter here, since no SE(n) tangent op is offered.

Constructors, from our arrays: ``Rot2([c, s])``, ``Rot3(q)``, ``Pose3.from_storage`` copy the
entries (no normalisation); ``Rot3.from_rotation_matrix`` converts the matrix to a quaternion
(part of what is measured, as said above).

Found (tests/libs/test_symforce_lib.py; ``lieverify gate symforce --budget quick --op
to_euler_zyx``): ``to_yaw_pitch_roll``'s two atan2 take quotients of products that both vanish
at the lock, so the rotation it rebuilds is off by about 1/δ eps at δ from the lock (4.7e7 eps
at 1e-8, 1.5e14 at 1e-15; κ 1), and exactly at the lock both are atan2(0, 0) = 0: (0, π/2, 0),
the whole α − γ lost (1e16 eps). The same law reaches the generic regime: 8 eps at a point
0.07 from the lock. Both targets alike (the epsilon does not enter it).

Not offered: Jacobians, V, V⁻¹, adjoints (the runtime package has none: only
``*_with_jacobians`` variants of compose/between/inverse), SE(2)/SE(3) exp and log (above),
Sim(3) (no such class). dtypes: float64 only (``math`` on Python floats).

The adapter does no arithmetic: each op is the expression below evaluated at one point, its
output only flattened. ``snippet`` prints the same expression as a stand-alone program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "symforce-sym==0.12.0"
FILES = "envs/main/symforce.txt"
HOMEPAGE = "https://symforce.org"

ADAPTERS = [
    Adapter("symforce", __name__, "target", "symforce-sym", env="main",
            description="SymForce runtime sym.Rot2/Rot3/Pose2/Pose3, methods at their default "
                        "epsilon (1e-8 for tangent maps); per element, float64",
            homepage=HOMEPAGE),
    Adapter("symforce-eps", __name__, "target_eps", "symforce-sym", env="main",
            description="SymForce runtime sym.Rot2/Rot3/Pose2/Pose3 with epsilon=sym.epsilon "
                        "(2.2e-15); per element, float64",
            homepage=HOMEPAGE),
]

_ROT2_A = "sym.Rot2([a[0], a[2]])"  # [[c, -s], [s, c]] row-major: storage [c, s]
_ROT2_B = _ROT2_A.replace("a[", "b[")
_ROT3_A = "sym.Rot3.from_rotation_matrix(a.reshape(3, 3){e1})"
_ROT3_B = _ROT3_A.replace("a.", "b.")
_POSE2_A = "sym.Pose2(sym.Rot2([a[0], a[3]]), [a[2], a[5]])"  # 3×3 matrix: c, s and t picked
_POSE2_B = _POSE2_A.replace("a[", "b[")

# (group, op) -> the call on one point's inputs a, b; {e1} is ", epsilon=…" or nothing, {e0}
# "epsilon=…" or nothing (the epsilon argument; see the module docstring).
TEMPLATES: dict[tuple[str, str], str] = {
    ("SO2", "exp"): "sym.Rot2.from_tangent(a{e1}).to_rotation_matrix()",
    ("SO2", "log"): f"{_ROT2_A}.to_tangent({{e0}})",
    ("SO2", "compose"): f"({_ROT2_A} * {_ROT2_B}).to_rotation_matrix()",
    ("SO2", "inverse"): f"{_ROT2_A}.inverse().to_rotation_matrix()",
    ("SO2", "act"): f"{_ROT2_A} * b",
    ("SO3", "exp"): "sym.Rot3.from_tangent(a{e1}).to_rotation_matrix()",
    ("SO3", "log"): f"{_ROT3_A}.to_tangent({{e0}})",
    ("SO3", "to_quaternion"): f"{_ROT3_A}.to_storage()",
    ("SO3", "from_quaternion"): "sym.Rot3(a).to_rotation_matrix()",
    ("SO3", "compose"): f"({_ROT3_A} * {_ROT3_B}).to_rotation_matrix()",
    ("SO3", "inverse"): f"{_ROT3_A}.inverse().to_rotation_matrix()",
    ("SO3", "act"): f"{_ROT3_A} * b",
    # Euler angles: Rot3.from_yaw_pitch_roll(yaw, pitch, roll) and to_yaw_pitch_roll(), our
    # zyx in its own angle order (see the module docstring).
    ("SO3", "from_euler_zyx"): "sym.Rot3.from_yaw_pitch_roll(a[0], a[1], a[2])"
                               ".to_rotation_matrix()",
    ("SO3", "to_euler_zyx"): f"{_ROT3_A}.to_yaw_pitch_roll()",
    ("S3", "exp"): "sym.Rot3.from_tangent(a{e1}).to_storage()",
    ("S3", "log"): "sym.Rot3(a).to_tangent({e0})",
    ("S3", "compose"): "(sym.Rot3(a) * sym.Rot3(b)).to_storage()",
    ("S3", "inverse"): "sym.Rot3(a).inverse().to_storage()",
    ("S3", "act"): "sym.Rot3(a) * b",
    ("SE2", "compose"): f"({_POSE2_A} * {_POSE2_B}).to_homogenous_matrix()",
    ("SE2", "inverse"): f"{_POSE2_A}.inverse().to_homogenous_matrix()",
    ("SE2", "act"): f"{_POSE2_A} * b",
    ("SE3", "compose"): "(sym.Pose3.from_storage(a) * sym.Pose3.from_storage(b)).to_storage()",
    ("SE3", "inverse"): "sym.Pose3.from_storage(a).inverse().to_storage()",
    ("SE3", "act"): "sym.Pose3.from_storage(a) * b",
}

EPSILON_ARGUMENTS = {
    "symforce": {"e1": "", "e0": ""},
    "symforce-eps": {"e1": ", epsilon=sym.epsilon", "e0": "epsilon=sym.epsilon"},
}


def expressions(name: str) -> dict[tuple[str, str], str]:
    """The per-point expressions of target ``name`` (``symforce`` or ``symforce-eps``)."""
    if name not in EPSILON_ARGUMENTS:
        raise ValueError(f"no symforce target {name!r}; known: {', '.join(EPSILON_ARGUMENTS)}")
    return {key: t.format(**EPSILON_ARGUMENTS[name]) for key, t in TEMPLATES.items()}


# xyzw: Rot3 storage [qx, qy, qz, qw]; SE(3) elements are Pose3's storage [q, t];
# phi_rho: Pose3 tangent [rot, trans] (no SE(n) tangent op is offered, though).
LIBRARIES = {
    adapter.name: Library(
        adapter, REQUIREMENT, FILES, "import sym", expressions(adapter.name),
        convention_fields={"tangent_order": "phi_rho", "quaternion_order": "xyzw",
                           "rotation_form": "quaternion",
                           # to_yaw_pitch_roll: yaw, roll from atan2, pitch −asin of a
                           # clamped argument; no branch at the lock (sym/rot3.py)
                           "euler_range": "principal", "euler_lock": "any"},
        per_point=True, arguments=("a", "b"), label="sym (SymForce's runtime package)")
    for adapter in ADAPTERS}

target = LIBRARIES["symforce"].target  # every method at its default epsilon argument
target_eps = LIBRARIES["symforce-eps"].target  # every method given epsilon=sym.epsilon
_convention = LIBRARIES["symforce"].convention


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]],
            name: str = "symforce") -> str:
    """A stand-alone program computing ``group.op`` at one point as target ``name`` does
    (quaternions xyzw, SE(3) elements [q, t]); see ``Library.snippet``."""
    if name not in LIBRARIES:
        raise ValueError(f"no symforce target {name!r}; known: {', '.join(LIBRARIES)}")
    return LIBRARIES[name].snippet(group, op, dtype, inputs_hex)
