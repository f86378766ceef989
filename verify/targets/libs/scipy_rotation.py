"""SciPy's ``scipy.spatial.transform``: ``Rotation`` (SO(3), S³) and ``RigidTransform`` (SE(3)).

Environment: main. scipy 1.17.1 installs and imports with the main env's numpy 2.4.6 and needs
nothing else.

What is measured, op by op (each is the one public call a user makes; ``x0``, ``x1`` are the
(n, size) input batches; every Rotation and RigidTransform here holds a stack of n):

SO3  exp              ``Rotation.from_rotvec(φ).as_matrix()``
     log              ``Rotation.from_matrix(R).as_rotvec()``
     to_quaternion    ``Rotation.from_matrix(R).as_quat(canonical=True)`` (w ≥ 0)
     from_quaternion  ``Rotation.from_quat(q).as_matrix()``
     compose          ``(Rotation.from_matrix(A) * Rotation.from_matrix(B)).as_matrix()``
     inverse          ``Rotation.from_matrix(A).inv().as_matrix()``
     act              ``Rotation.from_matrix(A).apply(p)``
S3   exp              ``Rotation.from_rotvec(φ).as_quat()``: the quaternion of rotation vector φ,
                      [sin(θ/2) u, cos(θ/2)], which is our S³ Exp (tangent = rotation vector)
     log              ``Rotation.from_quat(q).as_rotvec()``: scipy takes the w ≥ 0
                      representative, as our S³ Log does
     compose          ``(Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()``
     inverse          ``Rotation.from_quat(q).inv().as_quat()``
     act              ``Rotation.from_quat(q).apply(v)``
SO3  from_euler_<seq> ``Rotation.from_euler("<SEQ>", angles).as_matrix()``, for the 12
                      sequences; the upper-case name is scipy's intrinsic sequence ("{'X', 'Y',
                      'Z'} for intrinsic rotations", the ``from_euler`` docstring), the
                      catalogue's ``<seq>`` with the angles in the same order. The lower-case
                      (extrinsic) spellings are the same rotations with the angles reversed and
                      are not offered a second time
     to_euler_<seq>   ``Rotation.from_matrix(R).as_euler("<SEQ>", suppress_warnings=True)``:
                      the matrix becomes a quaternion (as for every op on an element) and the
                      angles come from it by Bernardes and Viollet's method (the ``as_euler``
                      docstring). ``suppress_warnings=True`` only silences the "Gimbal lock
                      detected" ``UserWarning`` (the computation is the same; a warning per
                      batch would be noise, and under ``-W error`` an exception)
SE3  exp              ``RigidTransform.from_exp_coords(τ).as_matrix()``
     log              ``RigidTransform.from_matrix(X).as_exp_coords()``
     compose          ``(RigidTransform.from_matrix(A) * RigidTransform.from_matrix(B))``
                      ``.as_matrix()``
     inverse          ``RigidTransform.from_matrix(X).inv().as_matrix()``
     act              ``RigidTransform.from_matrix(X).apply(p)``

Conventions (declared in ``target()``): quaternions are scalar-last [x, y, z, w] — the
``Rotation.from_quat``/``as_quat`` docstrings: "scalar-last (x, y, z, w) format" unless
``scalar_first=True``, which we leave at its default. SE(3) exponential coordinates are
[rx, ry, rz, vx, vy, vz], rotation first (``RigidTransform.from_exp_coords`` docstring: "The
first 3 encode rotation ... the last 3 encode translation"): tangent order ``phi_rho``, and its
map is expm of the 4×4 algebra matrix, our SE(3) Exp. Elements are 4×4 matrices.
Euler angles (``as_euler`` docstring): "First angle belongs to [-180, 180] degrees (both
inclusive) ... Second angle belongs to: [-90, 90] degrees if all axes are different (like xyz),
[0, 180] degrees if first and third axes are the same": ``euler_range`` ``principal``; at the
gimbal lock "the third angle is set to zero": ``euler_lock`` ``third_zero`` (of the intrinsic
sequence as given: ``_get_angles`` leaves the third angle of the intrinsic result at 0).

Constructors that change their input (part of what is measured, since a user goes through
them): ``Rotation.from_matrix`` orthogonalises its input (its docstring: "an approximation is
created by orthogonalizing the input matrix"; internally the matrix becomes a quaternion by
Markley's method and is normalised), so every SO(3) op on an element first converts the matrix
to a quaternion, and ``as_matrix`` converts back. ``Rotation.from_quat`` normalises the
quaternion. ``RigidTransform.from_matrix`` re-orthonormalises the rotation block (its docstring;
in 1.17 the block becomes ``Rotation.from_matrix(R).as_matrix()``, checked bit for bit, the
round trip through a quaternion); ``Rotation.from_matrix(..., assume_valid=True)`` and
``RigidTransform(matrix, normalize=False)`` would skip that but are not what the docs lead a
user to, so we do not use them.

dtypes: float64 only. With numpy arrays scipy 1.17 computes in its Cython backend in float64:
float32 inputs come back as float64 (checked: ``Rotation.from_rotvec(float32 array).as_matrix()``
has dtype float64; the same for ``as_rotvec``, ``as_quat`` and ``RigidTransform``), so a
float32 case would measure a float64 computation rounded once; it is not offered.

Not offered: Jacobians, V, V⁻¹, adjoints (scipy has none), SO(2), SE(2), Sim(3).

The adapter does no arithmetic: each op is the expression below, evaluated on the input
batches, its output only reshaped to (n, size). ``snippet`` prints the same expression as a
stand-alone program.
"""

from __future__ import annotations

from reference.euler import SEQUENCES
from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "scipy==1.17.1"
FILES = "envs/main/scipy.txt"

ADAPTERS = [Adapter(
    "scipy", __name__, "target", "scipy", env="main",
    description="scipy.spatial.transform Rotation (SO(3), S³) and RigidTransform (SE(3)), "
                "float64",
    homepage="https://docs.scipy.org/doc/scipy/reference/spatial.transform.html")]

IMPORTS = "from scipy.spatial.transform import RigidTransform, Rotation"

# (group, op) -> the library call on the input batches x0, x1, reshaped to (n, output size).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "Rotation.from_rotvec(x0).as_matrix().reshape(-1, 9)",
    ("SO3", "log"): "Rotation.from_matrix(x0.reshape(-1, 3, 3)).as_rotvec()",
    ("SO3", "to_quaternion"):
        "Rotation.from_matrix(x0.reshape(-1, 3, 3)).as_quat(canonical=True)",
    ("SO3", "from_quaternion"): "Rotation.from_quat(x0).as_matrix().reshape(-1, 9)",
    ("SO3", "compose"):
        "(Rotation.from_matrix(x0.reshape(-1, 3, 3)) * Rotation.from_matrix(x1.reshape(-1, 3, 3)))"
        ".as_matrix().reshape(-1, 9)",
    ("SO3", "inverse"): "Rotation.from_matrix(x0.reshape(-1, 3, 3)).inv().as_matrix()"
                        ".reshape(-1, 9)",
    ("SO3", "act"): "Rotation.from_matrix(x0.reshape(-1, 3, 3)).apply(x1)",
    ("S3", "exp"): "Rotation.from_rotvec(x0).as_quat()",
    ("S3", "log"): "Rotation.from_quat(x0).as_rotvec()",
    ("S3", "compose"): "(Rotation.from_quat(x0) * Rotation.from_quat(x1)).as_quat()",
    ("S3", "inverse"): "Rotation.from_quat(x0).inv().as_quat()",
    ("S3", "act"): "Rotation.from_quat(x0).apply(x1)",
    ("SE3", "exp"): "RigidTransform.from_exp_coords(x0).as_matrix().reshape(-1, 16)",
    ("SE3", "log"): "RigidTransform.from_matrix(x0.reshape(-1, 4, 4)).as_exp_coords()",
    ("SE3", "compose"):
        "(RigidTransform.from_matrix(x0.reshape(-1, 4, 4))"
        " * RigidTransform.from_matrix(x1.reshape(-1, 4, 4))).as_matrix().reshape(-1, 16)",
    ("SE3", "inverse"):
        "RigidTransform.from_matrix(x0.reshape(-1, 4, 4)).inv().as_matrix().reshape(-1, 16)",
    ("SE3", "act"): "RigidTransform.from_matrix(x0.reshape(-1, 4, 4)).apply(x1)",
}
# Euler angles, the 12 sequences by scipy's intrinsic (upper-case) names.
for _seq in SEQUENCES:
    EXPRESSIONS[("SO3", f"from_euler_{_seq}")] = (
        f"Rotation.from_euler({_seq.upper()!r}, x0).as_matrix().reshape(-1, 9)")
    EXPRESSIONS[("SO3", f"to_euler_{_seq}")] = (
        f"Rotation.from_matrix(x0.reshape(-1, 3, 3)).as_euler({_seq.upper()!r}, "
        "suppress_warnings=True)")

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # xyzw: Rotation.as_quat default (scalar_first=False); phi_rho: from_exp_coords order.
    # float64 only: the Cython backend returns float64 for float32 input. Euler angles: the
    # as_euler docstring's ranges ("First angle belongs to [-180, 180] degrees ...") and
    # "the third angle is set to zero" at the gimbal lock.
    convention_fields={"tangent_order": "phi_rho", "quaternion_order": "xyzw",
                       "rotation_form": "matrix", "euler_range": "principal",
                       "euler_lock": "third_zero"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
