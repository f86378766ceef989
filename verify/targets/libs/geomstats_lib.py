"""geomstats (numpy backend): ``SpecialOrthogonal(3)`` and ``SpecialEuclidean(3)``.

Environment: own (``.venvs/geomstats``, numpy 2.3.5). geomstats 2.8.0 installs under the main
env's numpy 2.4.6 but cannot be imported there: ``import geomstats`` raises
``ImportError: cannot import name 'trapz' from 'numpy'`` (its numpy backend,
geomstats/_backend/numpy/__init__.py, imports ``numpy.trapz``, which numpy 2.4 removed). With
numpy 2.3.5, the last release that has ``trapz``, it imports and computes. The backend is
chosen by the environment variable ``GEOMSTATS_BACKEND`` before the first import; the adapter
sets it to ``numpy``.

What is measured, op by op (the public calls a user makes; ``x0``, ``x1`` are the (n, size)
input batches; ``so3`` is ``SpecialOrthogonal(3, point_type="vector")``, ``so3m``
``SpecialOrthogonal(3)`` (matrices), ``se3`` ``SpecialEuclidean(3, point_type="vector")``,
``se3m`` ``SpecialEuclidean(3)`` (4×4 matrices)):

SO3  exp              ``so3.matrix_from_rotation_vector(φ)`` (Rodrigues; it regularises φ to
                      ‖φ‖ ≤ π first)
     log              ``so3.rotation_vector_from_matrix(R)`` (θ from arccos of the trace, a
                      separate formula within 1e-2 of π)
     to_quaternion    ``so3.quaternion_from_matrix(R)`` (through the rotation vector)
     from_quaternion  ``so3.matrix_from_quaternion(q)``
     compose          ``so3m.compose(A, B)``;  inverse ``so3m.inverse(A)`` (the transpose)
     jr_inv           ``so3.jacobian_translation(φ, left=True)``: coef₁ I + coef₂ φφᵀ + φ^/2
                      with coef₁ = (θ/2) cot(θ/2), coef₂ = (1 − coef₁)/θ², which is
                      I + ½φ^ + (1/θ² − (1 + cos θ)/(2θ sin θ)) φ^², our J_r⁻¹(φ)
     jl_inv           ``so3.jacobian_translation(φ, left=False)`` (− φ^/2): our J_l⁻¹(φ)
     from_euler_xyz   ``so3.matrix_from_tait_bryan_angles(e, extrinsic=True, zyx=True)``: its
                      docstring, "If the order is zyx, into the rotation matrix rot_mat:
                      rot_mat = X(angle_1).Y(angle_2).Z(angle_3)" (geomstats' "extrinsic zyx"
                      names the angles in the reverse of the order they are applied in), the
                      catalogue's xyz with the angles in the same order (checked against the
                      reference)
     from_euler_zyx   ``so3.matrix_from_tait_bryan_angles(e, extrinsic=True, zyx=False)``:
                      ``_matrix_from_tait_bryan_angles_extrinsic_xyz``, "rot_mat =
                      Z(angle_1).Y(angle_2).X(angle_3)", the catalogue's zyx
     to_euler_xyz     ``so3.tait_bryan_angles_from_matrix(R, extrinsic=True, zyx=True)`` and
     to_euler_zyx     ``(…, extrinsic=True, zyx=False)``, the inverses of the two above: R
                      becomes a quaternion through the rotation vector
                      (``quaternion_from_matrix``), then two ``gs.arctan2`` of quaternion
                      products and a ``gs.arcsin`` (``_tait_bryan_angles_from_quaternion_
                      intrinsic_xyz`` / ``_zyx``, the result flipped). The ``extrinsic=False``
                      calls are the same functions with the angles flipped (``gs.flip``), the
                      catalogue's zyx and xyz once more, and are not offered a second time
S3   exp              ``so3.quaternion_from_rotation_vector(φ)`` = [cos(θ/2), sin(θ/2)/θ · φ]
                      after regularising φ: our S³ Exp up to the sign of q for θ > π
     log              ``so3.rotation_vector_from_quaternion(q)`` (arccos of w, regularised)
SE3  exp              ``se3.matrix_from_vector(se3.exp_from_identity(τ))``: the group
                      exponential at the identity gives the vector point [φ, V(φ) ρ], which the
                      library's ``matrix_from_vector`` turns into the 4×4 matrix
     log              ``se3.log_from_identity(concatenate(so3.rotation_vector_from_matrix(R),
                      t))``: the vector point of X = [R t; 0 1] (the library has no matrix →
                      vector conversion for SE(3); its vector point is [rotation vector,
                      translation]), then the group logarithm at the identity
     compose          ``se3m.compose(A, B)``;  inverse ``se3m.inverse(X)`` ([Rᵀ, −Rᵀt])

Conventions (declared in ``target()``): SE(3) vectors are [rotation vector, translation]
(special_euclidean.py, ``_SpecialEuclideanVectors``: ``rot_vec = vec[..., :rotations.dim]``,
``trans_vec = vec[..., rotations.dim:]``), and the tangent at the identity is laid out the same
way (``exp_from_identity``): tangent order ``phi_rho``. Quaternions are [w, x, y, z]
(``quaternion_from_rotation_vector`` concatenates cos(θ/2) before the vector part). Elements
are 4×4 matrices. Euler angles: the first and third angle from ``gs.arctan2`` ∈ [−π, π], the
second from ``gs.arcsin`` ∈ [−π/2, π/2] (``euler_range`` ``principal``); there is no branch at
the gimbal lock (both arguments of each arctan2 vanish there), so no angle is set to 0:
``euler_lock`` ``any``.

Constructors that change their input: every ``so3`` function on rotation vectors first
``regularize``s them (angle brought into [0, π], axis flipped when it was in (π, 2π)), which
rounds; ``SpecialEuclidean``'s vector functions regularise both parts.

Found (tests/libs/test_geomstats_lib.py; figures from ``lieverify check geomstats --budget
standard``):

- ``jacobian_translation`` is wrong for a batch that holds a point within 1e-6 of θ = π: its
  Taylor expansion at π is summed with ``gs.sum`` over the whole batch (special_orthogonal.py,
  ``approx_at_pi = gs.sum(gs.array([... delta_angle**k ...]))``), so that point's coefficient
  gets the other points' terms (1e17 eps); the same point alone is right.
- ``exp_from_identity`` regularises the rotation part of the tangent before computing V(φ) ρ,
  so SE(3) Exp has the wrong translation for every ‖φ‖ > π (V(φ) ≠ V of the representative).
- ``_log_translation_transform`` computes (1 − ψ)/θ², ψ = θ sin θ / (2(1 − cos θ)), for
  θ > 1e-8: catastrophic cancellation, SE(3) Log off by up to 6.8e12 eps at θ ~ 1e-7.
- ``rotation_vector_from_matrix`` within 1e-2 of π takes the axis from the diagonal of
  (I + R)/2, exact only at θ = π (O((π − θ)²) error, up to 9e15 eps when the sign it picks
  gives the rotation by −θ); below that window arccos of the trace loses digits (476 eps).
- SE(3) Exp switches from series to closed forms at θ² = 1e-6, where (1 − cos θ)/θ² and
  (θ − sin θ)/θ³ cancel (130 eps at θ = 1.2e-3).

- ``tait_bryan_angles_from_matrix`` has no lock branch: at δ from the gimbal lock both
  arctan2 arguments are O(δ) and carry absolute rounding errors of eps, so the rebuilt
  rotation is off by about 1/δ eps (2e10 eps at δ = 1e-12), and the whole first angle at the
  lock; the arcsin is not clamped (NaN where its argument rounds past 1). Within a few
  hundredths of a half-turn it inherits ``rotation_vector_from_matrix``'s arccos loss (the
  quaternion comes from the rotation vector): 2.4e3 eps at 0.025 rad from π.

Beyond π the SO(3) Jacobians differ by definition, not by rounding: ``jacobian_translation``
takes a group element, so it returns J⁻¹ at the regularised rotation vector.

dtypes: float64 only: the numpy backend builds its constants (``gs.eye``, Taylor coefficients)
in float64, so float32 inputs come back float64 (checked), which would not be a float32
computation.

Not offered: the Jacobians J_l, J_r (the library has only their inverses), V, V⁻¹, adjoints,
act, Sim(3), SO(2), SE(2) (only SO(3) and SE(3) here), Euler angles of the other ten
sequences (only the Tait–Bryan xyz and zyx exist), from_axis_angle (geomstats has rotation
vectors only).

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on the
input batches, its output only reshaped (and, for SE(3) Log, the rotation block and translation
column picked). ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

import os

from verify.targets.libs import Adapter, LibraryNotInstalled
from verify.targets.libs._expressions import Library

REQUIREMENT = ["geomstats==2.8.0", "numpy==2.3.5", "scipy==1.17.1"]
FILES = "envs/own/geomstats.txt"

ADAPTERS = [Adapter(
    "geomstats", __name__, "target", "geomstats", env="own", env_name="geomstats",
    description="geomstats SpecialOrthogonal(3) / SpecialEuclidean(3), numpy backend, float64; "
                "Tait-Bryan xyz and zyx angles",
    homepage="https://geomstats.github.io")]

IMPORTS = """import os

os.environ["GEOMSTATS_BACKEND"] = "numpy"

from geomstats.geometry.special_euclidean import SpecialEuclidean
from geomstats.geometry.special_orthogonal import SpecialOrthogonal

so3 = SpecialOrthogonal(3, point_type="vector")
so3m = SpecialOrthogonal(3)
se3 = SpecialEuclidean(3, point_type="vector")
se3m = SpecialEuclidean(3)"""

_M3 = "x0.reshape(-1, 3, 3)"
_M4 = "x0.reshape(-1, 4, 4)"

# (group, op) -> the library call on the input batches x0, x1, reshaped to (n, output size).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "so3.matrix_from_rotation_vector(x0).reshape(-1, 9)",
    ("SO3", "log"): f"so3.rotation_vector_from_matrix({_M3})",
    ("SO3", "to_quaternion"): f"so3.quaternion_from_matrix({_M3})",
    ("SO3", "from_quaternion"): "so3.matrix_from_quaternion(x0).reshape(-1, 9)",
    ("SO3", "compose"): f"so3m.compose({_M3}, x1.reshape(-1, 3, 3)).reshape(-1, 9)",
    ("SO3", "inverse"): f"so3m.inverse({_M3}).reshape(-1, 9)",
    ("SO3", "jr_inv"): "so3.jacobian_translation(x0, left=True).reshape(-1, 9)",
    ("SO3", "jl_inv"): "so3.jacobian_translation(x0, left=False).reshape(-1, 9)",
    ("S3", "exp"): "so3.quaternion_from_rotation_vector(x0)",
    ("S3", "log"): "so3.rotation_vector_from_quaternion(x0)",
    ("SO3", "from_euler_xyz"):
        "so3.matrix_from_tait_bryan_angles(x0, extrinsic=True, zyx=True).reshape(-1, 9)",
    ("SO3", "from_euler_zyx"):
        "so3.matrix_from_tait_bryan_angles(x0, extrinsic=True, zyx=False).reshape(-1, 9)",
    ("SO3", "to_euler_xyz"):
        f"so3.tait_bryan_angles_from_matrix({_M3}, extrinsic=True, zyx=True)",
    ("SO3", "to_euler_zyx"):
        f"so3.tait_bryan_angles_from_matrix({_M3}, extrinsic=True, zyx=False)",
    ("SE3", "exp"): "se3.matrix_from_vector(se3.exp_from_identity(x0)).reshape(-1, 16)",
    ("SE3", "log"):
        f"se3.log_from_identity(np.concatenate([so3.rotation_vector_from_matrix("
        f"np.ascontiguousarray({_M4}[:, :3, :3])), {_M4}[:, :3, 3]], axis=1))",
    ("SE3", "compose"): f"se3m.compose({_M4}, x1.reshape(-1, 4, 4)).reshape(-1, 16)",
    ("SE3", "inverse"): f"se3m.inverse({_M4}).reshape(-1, 16)",
}


def _numpy_backend() -> None:
    """The numpy backend is what is measured: refuse another one set by the user."""
    backend = os.environ.get("GEOMSTATS_BACKEND", "numpy")
    if backend != "numpy":
        raise LibraryNotInstalled(f"the geomstats adapter measures the numpy backend, but "
                                  f"GEOMSTATS_BACKEND={backend!r}; unset it or set it to numpy")


LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS, check=_numpy_backend,
    # phi_rho: SE(3) vectors are [rot_vec, translation]; wxyz: cos(θ/2) first; the numpy
    # backend's constants are float64. Euler: arctan2/arcsin ranges, no lock branch.
    convention_fields={"tangent_order": "phi_rho", "quaternion_order": "wxyz",
                       "rotation_form": "matrix", "euler_range": "principal",
                       "euler_lock": "any"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
