"""numpy-quaternion (``import quaternion``): the ``np.quaternion`` dtype and its conversions.

Environment: main. numpy-quaternion 2024.0.13 installs with the main env's numpy 2.4.6 (its only
other dependency is scipy, used by ``from_rotation_matrix``) and imports and computes there:
checked by running every op below on numpy 2.4.6 (no ImportError, no crash, finite outputs).

What is measured, op by op (the public calls a user makes; ``x0``, ``x1`` are the (n, size)
input batches, ``Q(x)`` is ``quaternion.from_float_array(x)``, an (n,) array of quaternions
viewing the same floats, ``F(q)`` is ``quaternion.as_float_array(q)``):

SO3  exp              ``as_rotation_matrix(from_rotation_vector(φ))``
     log              ``as_rotation_vector(from_rotation_matrix(R))``
     to_quaternion    ``F(from_rotation_matrix(R))`` (sign as the library returns it)
     from_quaternion  ``as_rotation_matrix(Q(q))``
S3   exp              ``F(from_rotation_vector(φ))``: the library halves φ itself and takes
                      ``np.exp`` of the pure quaternion (0, φ/2) (its source:
                      ``quats[..., 1:] = rot[...]/2; return np.exp(quats)``), which is exactly
                      our S³ Exp (reference/precise/s3.py: exp of the pure quaternion (0, φ/2));
                      no rescaling in the adapter
     log              ``as_rotation_vector(Q(q))`` = ``2 * np.log(np.normalized(q))[1:]``: the
                      rotation vector, our S³ Log's tangent; the library does not pick the
                      w ≥ 0 representative, so for w < 0 it returns the other branch
                      (‖φ‖ > π), which the harness reports as valid but not principal
     compose          ``F(Q(p) * Q(q))``
     inverse          ``F(np.conjugate(Q(q)))``: the conjugate, our S³ inverse (exact: signs)
     act              ``quaternion.rotate_vectors(q_i, v_i)`` per point (``rotate_vectors``
                      of two batches is an outer product, so the adapter loops in Python)
     adjoint          ``as_rotation_matrix(Q(q))``: R(q/‖q‖), the adjoint of S³ acting on
                      rotation vectors (``as_rotation_matrix`` divides by ‖q‖², so it
                      normalises, as our definition does)

Conventions (declared in ``target()``): quaternions are scalar-first [w, x, y, z]
(``as_float_array`` docstring: "The components along this last dimension correspond to ...
each quaternion in that order: `w`, `x`, `y`, `z`"); matrices multiply column vectors from the
left (``as_rotation_matrix`` docstring: "m @ v.vec == q * v * q.conjugate()"). No SE(3)/Sim(3)
here, so the tangent order and the Sim(3) form do not apply; the defaults are declared.

Constructors that change their input: ``from_rotation_matrix`` (default ``nonorthogonal=True``,
scipy present) finds the nearest unit quaternion by Bar-Itzhack's method, an eigenvector of a
4×4 symmetric matrix from ``scipy.linalg.eigh``; its sign is whatever ``eigh`` returns.
``as_rotation_vector`` normalises the quaternion first; ``as_rotation_matrix`` divides by ‖q‖².

Found (tests/libs/test_numpy_quaternion_lib.py; figures from ``lieverify check numpy-quaternion
--budget standard``):

- ``np.exp`` of a quaternion drops the vector part when its norm is ≤ 1e-14
  (``_QUATERNION_EPS = 1e-14`` in its C source) and ``np.log`` when it is ≤ 1e-14·|w|:
  S³ Exp of θ ≤ 2e-14 is exactly 1 (43 eps at θ = 1.9e-14, κ < 1), S³ and SO(3) Log of
  such rotations exactly 0 (a 100 % error, 4.5e15 eps).
- ``from_rotation_matrix`` returns w < 0 for about half the inputs (the sign ``eigh`` gives),
  and ``as_rotation_vector`` keeps it, so SO(3) Log returns the other branch, ‖φ‖ > π, about
  half the time (71 of 144 small, 44 of 80 medium, 26 of 60 near π); for a rotation by
  θ < 2e-14 that comes back as q ≈ −1 it returns [2π, 0, 0], a full turn about x.
- SO(3) Log is accurate only in absolute terms for small θ: the eigenvector has errors of
  order eps in its small components, so the relative error grows as eps/θ (7.3e7 eps at
  θ ≈ 2e-8; within 2κ for the normwise κ ≈ 1/θ, which the runner reports as forced by
  conditioning; 106 eps at θ ≈ 1.8e-2, κ 48, not forced).

dtypes: float64 only (the ``quaternion`` dtype holds four float64; float32 is not computed).

Not offered: Jacobians, SE(3), Sim(3), SO(2), SE(2) (the library has none); SO(3) compose,
inverse and act of matrices (the library works on quaternions, not matrices). Of the manifold
ops only S³ interpolate (``slerp_evaluate``, which flips to the shorter arc); no ⊕/⊖, and
``quaternion.slerp`` is a time-series resampler (``slerp(R1, R2, t1, t2, t_out)``), the same
function on other arguments.

Euler angles: SO3 from_euler_zyz is
``quaternion.as_rotation_matrix(quaternion.from_euler_angles(e))``: its docstring says
"R = exp(alpha*z/2) * exp(beta*y/2) * exp(gamma*z/2)", R = Rz(α) Ry(β) Rz(γ), our zyz in its
own angle order. The library makes quaternions, and the conversion to a matrix is its
documented way there, as for SO3 exp and from_quaternion above. It passes the quick gate
(within 2 eps of the reference's rotation in every regime). to_euler_zyz is not offered:
``as_euler_angles`` returns α = atan2(z, w) + atan2(−x, y) and
γ = atan2(z, w) − atan2(−x, y), each in [−2π, 2π], not the canonical [−π, π] (the docstring
states no range;
``test_as_euler_angles_is_outside_the_canonical_range`` shows one), so it is not our op.

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on the
input batches, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "numpy-quaternion==2024.0.13"
FILES = "envs/main/numpy-quaternion.txt"

ADAPTERS = [Adapter(
    "numpy-quaternion", __name__, "target", "numpy-quaternion", env="main",
    description="numpy-quaternion's np.quaternion dtype: SO(3) conversions and S³, float64",
    homepage="https://github.com/moble/quaternion")]

IMPORTS = "import quaternion"

_Q0 = "quaternion.from_float_array(x0)"
_Q1 = "quaternion.from_float_array(x1)"
_R0 = "quaternion.from_rotation_matrix(x0.reshape(-1, 3, 3))"

# (group, op) -> the library call on the input batches x0, x1, reshaped to (n, output size).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"):
        "quaternion.as_rotation_matrix(quaternion.from_rotation_vector(x0)).reshape(-1, 9)",
    ("SO3", "log"): f"quaternion.as_rotation_vector({_R0})",
    ("SO3", "to_quaternion"): f"quaternion.as_float_array({_R0})",
    ("SO3", "from_quaternion"): f"quaternion.as_rotation_matrix({_Q0}).reshape(-1, 9)",
    # from_euler_angles: "R = exp(alpha*z/2) * exp(beta*y/2) * exp(gamma*z/2)", our zyz
    # (see the module docstring).
    ("SO3", "from_euler_zyz"):
        "quaternion.as_rotation_matrix(quaternion.from_euler_angles(x0)).reshape(-1, 9)",
    ("S3", "exp"): "quaternion.as_float_array(quaternion.from_rotation_vector(x0))",
    ("S3", "log"): f"quaternion.as_rotation_vector({_Q0})",
    ("S3", "compose"): f"quaternion.as_float_array({_Q0} * {_Q1})",
    ("S3", "inverse"): f"quaternion.as_float_array(np.conjugate({_Q0}))",
    ("S3", "act"): f"np.array([quaternion.rotate_vectors(q, v) for q, v in zip({_Q0}, x1)])"
                   ".reshape(-1, 3)",
    ("S3", "adjoint"): f"quaternion.as_rotation_matrix({_Q0}).reshape(-1, 9)",
    # slerp_evaluate(q1, q2, tau), the ufunc of src/quaternion.c quaternion_slerp_evaluate:
    # (q2 / q1)^tau · q1 where the rotor chordal distance |q2 − q1| ≤ √2 (q1·q2 ≥ 0), else
    # the same with −q2: the shorter arc, our interpolate; x2 holds t. A scalar tau only:
    # one call per point.
    ("S3", "interpolate"): "[quaternion.as_float_array(quaternion.slerp_evaluate("
                           "quaternion.from_float_array(p), quaternion.from_float_array(q), "
                           "t[0])) for p, q, t in zip(x0, x1, x2)]",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS, label="numpy-quaternion",
    # wxyz: as_float_array's documented order (w, x, y, z); the quaternion dtype is four
    # float64 (from_float_array views the floats: the inputs are C-contiguous float64 rows).
    convention_fields={"quaternion_order": "wxyz"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
