"""rowan (``import rowan``): wxyz quaternions as numpy arrays, batched.

Environment: main. rowan 1.3.2 is pure Python on numpy (its only dependency) and runs with the
main env's numpy 2.4.6. Its functions are vectorised over the leading axes, so every op is one
call on the whole batch.

What is measured, op by op (``x0``, ``x1`` are the (n, size) input batches; every function
named is in ``rowan/functions.py``):

SO3  to_quaternion    ``rowan.from_matrix(R)``: Bar-Itzhack's method, the eigenvector of the
                      largest eigenvalue of a symmetric 4×4 matrix K/3 built from R, by
                      ``np.linalg.eigh``; its sign is whatever ``eigh`` returns (w < 0 for
                      some inputs: valid only up to the double cover). ``require_orthogonal``
                      stays at its default (True): it only checks det R ≈ 1
     from_quaternion  ``rowan.to_matrix(q)`` (``require_unit=True``, the default: it checks
                      ‖q‖ ≈ 1 with ``np.allclose``; entry (0, 0) divides by ‖q‖, the others
                      do not)
S3   exp              ``rowan.exp([0, φ/2])``: ``rowan.exp`` is the quaternion exponential
                      exp(w)(cos‖v‖, sin‖v‖ v/‖v‖) (its source), so the exponential of the pure
                      quaternion (0, φ/2) is the unit quaternion of rotation vector φ, our S³
                      Exp. Halving is exact for every component except subnormal ones (which
                      may lose their last bit: an absolute change below 2⁻¹⁰⁷⁴, invisible in
                      the normwise error of a unit quaternion)
     log              ``2 * rowan.log(q)[1:]``, q replaced by −q when w < 0: ``rowan.log`` is
                      the logarithm of the quaternion itself, (log‖q‖, arccos(w/‖q‖) v/‖v‖), so
                      its vector part is φ/2 for a unit q with w ≥ 0; for w < 0 it would be the
                      other branch (angle 2·arccos(w) > π), while our S³ Log takes the w ≥ 0
                      representative. The sign flip and the factor 2 are exact
     compose          ``rowan.multiply(p, q)``
     inverse          ``rowan.inverse(q)``: conj(q)/‖q‖² (right for any non-zero q)
     act              ``rowan.rotate(q, v)``: the vector part of q (0, v) q* (two ``multiply``
                      and a ``conjugate``; no normalisation, so right for unit q only)
     adjoint          ``rowan.to_matrix(q)``: R(q), the adjoint of S³ acting on rotation
                      vectors

Conventions: quaternions are [w, x, y, z] (rowan's package docstring: "quaternions are
represented as NumPy arrays ... with the real part first"; ``multiply`` takes ``q[..., 0]`` as
the scalar part); ``to_matrix`` returns the matrix acting on column vectors (it equals
``rotate`` applied to the unit vectors), ours. Only SO(3) conversions and S³ are offered.

Found (tests/libs/test_rowan_lib.py; figures from ``lieverify check rowan --budget quick``,
errors against the reference):

- ``exp`` sets the vector part to 0 where ``np.isclose(‖v‖, 0)``, whose default ``atol`` is
  1e-8: S³ Exp of every rotation by θ ≤ 2e-8 is exactly the identity (3.4e7 eps in the small
  regime; 2.2e7 eps at θ = 1e-8, κ < 2).
- ``log`` does the same: S³ Log of those rotations is exactly 0, a 100 % error (4.5e15 eps in the
  tiny and small regimes, 1.8e11 in the subnormal one).
- ``log``'s angle arccos(w/‖q‖) loses 1/θ at moderate angles: 7.1e3 eps in the medium regime
  (θ ≈ 0.03, κ < 300).
- ``from_matrix`` returns w < 0 for about half the inputs (the sign ``eigh`` gives): correct up
  to the double cover.

dtypes: float64 only: ``exp``, ``log``, ``to_matrix`` and ``inverse`` allocate float64 arrays
(``np.empty(shape)``, ``dtype=float``) whatever the input; a float32 case would measure float64.

Not offered: SO(3) Exp, Log, compose, inverse, act of matrices (rowan works on quaternions; a
user converts with ``from_matrix``/``to_matrix``), Jacobians, SE(3). ``to_axis_angle`` is not
S3.to_axis_angle: its angle is 2·arccos(w) ∈ [0, 2π] with no w ≥ 0 flip (the quaternion's own
angle), and at angle 0 it returns the axis 0, not a unit axis. ``from_euler``/``to_euler``
(12 sequences, intrinsic or extrinsic) convert between Euler angles and *quaternions*, while
the catalogue's SO3.from_euler/to_euler are Euler angles ↔ matrices: offering them would
compose two functions (``to_matrix(from_euler(…))``, ``to_euler(from_matrix(R))``, the latter
through ``eigh``), which rowan does not document as its matrix route, so they are not offered.
(``to_euler`` itself reads a proper sequence's β by ``arccos`` of a matrix entry, locked where
``np.isclose(sin β, 0, atol=1e-3)``.)

The adapter does no arithmetic: each op is the expression in ``EXPRESSIONS``, evaluated on the
input batches, its output only reshaped. ``snippet`` prints the same expression as a program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "rowan==1.3.2"
FILES = "envs/main/rowan.txt"

ADAPTERS = [Adapter(
    "rowan", __name__, "target", "rowan", env="main",
    description="rowan: SO(3) quaternion conversions and S³ (wxyz), float64, batched",
    homepage="https://github.com/glotzerlab/rowan")]

IMPORTS = "import rowan"

# (group, op) -> the library call on the input batches x0, x1, reshaped to (n, output size).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "to_quaternion"): "rowan.from_matrix(x0.reshape(-1, 3, 3))",
    ("SO3", "from_quaternion"): "rowan.to_matrix(x0).reshape(-1, 9)",
    ("S3", "exp"): "rowan.exp(np.concatenate((np.zeros((len(x0), 1)), x0 / 2), axis=1))",
    ("S3", "log"): "2 * rowan.log(np.where(x0[:, :1] < 0, -x0, x0))[:, 1:]",
    ("S3", "compose"): "rowan.multiply(x0, x1)",
    ("S3", "inverse"): "rowan.inverse(x0)",
    ("S3", "act"): "rowan.rotate(x0, x1)",
    ("S3", "adjoint"): "rowan.to_matrix(x0).reshape(-1, 9)",
    # from_axis_angle(axes, angles): [cos(θ/2), sin(θ/2) u/‖u‖] (``_normalize_vec``), the
    # angles as a 1-D batch.
    ("S3", "from_axis_angle"): "rowan.from_axis_angle(x0, x1[:, 0])",
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # real part first (package docstring); its functions allocate float64 outputs.
    convention_fields={"quaternion_order": "wxyz"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
