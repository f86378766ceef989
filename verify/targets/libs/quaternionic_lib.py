"""quaternionic: numba-compiled quaternion arrays (``quaternionic.array``), SO(3) and S³.

Environment: main. quaternionic 1.0.18 needs numba (≥ 0.61); pip resolves numba 0.68.1 with
llvmlite 0.50.0 under the main env's numpy 2.4.6, and both import and compile there: checked by
running every op below on numpy 2.4.6 (no ImportError, no crash, finite outputs). The ufuncs are
compiled on first use (numba's ``cache=True`` keeps them in ``__pycache__`` afterwards).

What is measured, op by op (the public calls a user makes; ``x0``, ``x1`` are the (n, size)
input batches; ``A`` is ``quaternionic.array``, whose constructor views the (n, 4) floats as n
quaternions without changing them):

SO3  exp              ``A.from_rotation_vector(φ).to_rotation_matrix``
     log              ``A.from_rotation_matrix(R).to_rotation_vector``
     to_quaternion    ``A.from_rotation_matrix(R).ndarray`` (sign as the library returns it)
     from_quaternion  ``A(q).to_rotation_matrix``
S3   exp              ``A.from_rotation_vector(φ).ndarray``: the library halves φ itself and
                      takes ``np.exp`` of the pure quaternion (0, φ/2) (its source:
                      ``quats[..., 1:] = 0.5 * vec[...]; return np.exp(cls(quats))``), which is
                      exactly our S³ Exp (reference/precise/s3.py); no rescaling in the adapter
     log              ``A(q).to_rotation_vector`` = ``2 * np.log(q.normalized).vector``; no
                      w ≥ 0 representative is taken, so for w < 0 the output is the other
                      branch (‖φ‖ > π), reported by the harness as valid but not principal
     compose          ``(A(p) * A(q)).ndarray``
     inverse          ``np.conjugate(A(q)).ndarray``: the conjugate, our S³ inverse (exact)
     act              ``A(q_i).rotate(v_i)`` per point (``rotate`` of two batches is an outer
                      product, so the adapter loops in Python)
     adjoint          ``A(q).to_rotation_matrix``: R(q/‖q‖) (it divides by ‖q‖²), the adjoint
                      of S³ on rotation vectors

Conventions (declared in ``target()``): scalar-first [w, x, y, z] (properties.py: ``w`` is
"The first (scalar) component of the quaternion", ``self.ndarray[..., 0]``; the README lists
``scalar``, ``vector`` as "equivalent to `w`, [`x`, `y`, `z`]"); ``to_rotation_matrix``
multiplies column vectors from the left (its docstring: "v' = ℛ * v"). No SE(3)/Sim(3): the
other convention fields are defaults.

Constructors that change their input: ``from_rotation_matrix`` (default ``nonorthogonal=True``)
takes the nearest unit quaternion by Bar-Itzhack's method (an eigenvector from
``scipy.linalg.eigh``, sign as eigh returns it); ``to_rotation_vector`` normalises first.

Found (tests/libs/test_quaternionic_lib.py; figures from ``lieverify check quaternionic
--budget standard``):

- ``np.exp`` of a quaternion drops the vector part when its norm is ≤ 1e-14
  (``_quaternion_resolution = 10 * np.finfo(float).resolution``) and
  ``np.log`` when it is ≤ 1e-14·|w|: S³ Exp of θ ≤ 2e-14 is exactly 1 (43 eps at
  θ = 1.9e-14, κ < 1), S³ and SO(3) Log of such rotations exactly 0 (a 100 % error,
  4.5e15 eps).
- ``from_rotation_matrix`` returns w < 0 for about half the inputs (the sign ``eigh`` gives),
  and ``as_rotation_vector`` keeps it, so SO(3) Log returns the other branch, ‖φ‖ > π, about
  half the time (71 of 144 small, 44 of 80 medium, 26 of 60 near π); for a rotation by
  θ < 2e-14 that comes back as q ≈ −1 it returns [2π, 0, 0], a full turn about x.
- SO(3) Log is accurate only in absolute terms for small θ: the eigenvector has errors of
  order eps in its small components, so the relative error grows as eps/θ (7.3e7 eps at
  θ ≈ 2e-8; within 2κ for the normwise κ ≈ 1/θ, which the runner reports as forced by
  conditioning; 106 eps at θ ≈ 1.8e-2, κ 48, not forced).

The code is numpy-quaternion's, ported to numba, and the standard run's table is
identical to numpy-quaternion's, cell by cell.

dtypes: float64 only: the ufuncs are compiled for float64 and ``quaternionic.array`` of a
float32 array holds float64 (checked), so float32 is not computed.

Not offered: Jacobians, SE(3), Sim(3), SO(2), SE(2) (none in the library); SO(3) compose,
inverse and act of matrices (the library works on quaternions). Of the manifold ops only S³
slerp (``quaternionic.slerp``, the arc as given); no ⊕/⊖.

Euler angles: SO3 from_euler_zyz is
``quaternionic.array.from_euler_angles(e).to_rotation_matrix``: its docstring says
"R = exp(alpha*z/2) * exp(beta*y/2) * exp(gamma*z/2)", R = Rz(α) Ry(β) Rz(γ), our zyz in its
own angle order. The library makes quaternions, and the conversion to a matrix is its
documented way there, as for SO3 exp and from_quaternion above. It passes the quick gate
(within 2 eps of the reference's rotation in every regime). to_euler_zyz is not offered:
``to_euler_angles`` returns α = atan2(z, w) + atan2(−x, y) and
γ = atan2(z, w) − atan2(−x, y), each in [−2π, 2π], not the canonical [−π, π] (the docstring
states no range;
``test_as_euler_angles_is_outside_the_canonical_range`` shows one), so it is not our op.

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on the
input batches, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "quaternionic==1.0.18"
FILES = "envs/main/quaternionic.txt"

ADAPTERS = [Adapter(
    "quaternionic", __name__, "target", "quaternionic", env="main",
    description="quaternionic's numba quaternion arrays: SO(3) conversions and S³, float64",
    homepage="https://github.com/moble/quaternionic")]

IMPORTS = "import quaternionic"

_A0 = "quaternionic.array(x0)"
_A1 = "quaternionic.array(x1)"
_R0 = "quaternionic.array.from_rotation_matrix(x0.reshape(-1, 3, 3))"

# (group, op) -> the library call on the input batches x0, x1, reshaped to (n, output size).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"):
        "quaternionic.array.from_rotation_vector(x0).to_rotation_matrix.reshape(-1, 9)",
    ("SO3", "log"): f"{_R0}.to_rotation_vector",
    ("SO3", "to_quaternion"): f"{_R0}.ndarray",
    ("SO3", "from_quaternion"): f"{_A0}.to_rotation_matrix.reshape(-1, 9)",
    # from_euler_angles: "R = exp(alpha*z/2) * exp(beta*y/2) * exp(gamma*z/2)", our zyz
    # (see the module docstring).
    ("SO3", "from_euler_zyz"):
        "quaternionic.array.from_euler_angles(x0).to_rotation_matrix.reshape(-1, 9)",
    ("S3", "exp"): "quaternionic.array.from_rotation_vector(x0).ndarray",
    ("S3", "log"): f"{_A0}.to_rotation_vector",
    ("S3", "compose"): f"({_A0} * {_A1}).ndarray",
    ("S3", "inverse"): f"np.conjugate({_A0}).ndarray",
    ("S3", "act"): "np.array([quaternionic.array(q).rotate(v) for q, v in zip(x0, x1)])"
                   ".reshape(-1, 3)",
    ("S3", "adjoint"): f"{_A0}.to_rotation_matrix.reshape(-1, 9)",
    # quaternionic/interpolation.py: slerp(R1, R2, tau) is "(R2 / R1) ** tau * R1"
    # (np.float_power(R2 / R1, tau) * R1; "values outside of the range [0, 1] ... correspond to
    # extrapolation"), with no sign flip: the principal power of R2 R1⁻¹ follows the arc as
    # given, our slerp (q₀ (q₀⁻¹ q₁)^t in exact arithmetic); x2 holds t.
    ("S3", "slerp"): f"quaternionic.slerp({_A0}, {_A1}, x2[:, 0]).ndarray",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # [w, x, y, z] (quaternionic.array's order); ufuncs compiled for float64 only.
    # from_rotation_matrix does np.array(rot, copy=False), which numpy 2 allows only when no
    # copy is needed: the inputs are C-contiguous float64 rows.
    convention_fields={"quaternion_order": "wxyz"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
