"""mrob (Skoltech Mobile Robotics, ``import mrob``; ``mrob.geometry``): the pybind11 binding of
its C++ SO(3)/SE(3) classes on 3×3 and 4×4 matrices (``src/geometry/SO3.cpp``, ``SE3.cpp``).

Environment: own (``.venvs/mrob``, numpy 1.26.4; envs/own/mrob.txt). Measured with the main
env's numpy 2.4.6 (mrob 0.0.17, CPython 3.11): ``import mrob`` succeeds and
``mrob.geometry.SO3().R()`` returns the identity, but the first call that passes a numpy array
into the binding, ``mrob.geometry.SO3(np.array([0.1, 0.2, 0.3]))``, dies with SIGSEGV (exit
status 139, faulthandler "Fatal Python error: Segmentation fault" at that line): its
pybind11/Eigen casters were built against the numpy 1 C API. With numpy 1.26.4 every op below
runs. So the library runs in its own venv, through the worker protocol.

What is measured, op by op (``x0``, ``x1`` the (n, size) input batches, one row at a time;
``g`` is ``mrob.geometry``; the C++ is ``src/geometry/SO3.cpp`` and ``SE3.cpp`` of
MobileRoboticsSkoltech/mrob):

SO3  exp              ``g.SO3(φ).R()``: Rodrigues, sin θ/θ and (1 − cos θ)/θ² as written for
                      θ ≥ 1e-5, second-order Taylor below
     log              ``g.SO3(R).Ln()``: θ = acos((tr R − 1)/2); for (tr R − 1)/2 > 0
                      (θ < π/2) φ = ½ θ/sin θ (R − Rᵀ)^∨ (Taylor below θ = 1e-5); otherwise
                      (the test is ``tr > -1.0 + 1e0``) the axis from the largest row of
                      R − cos θ I scaled to θ (θ = π exactly within 6e-8 of π), its sign chosen
                      by comparing R with I ± φ^
     adjoint          ``g.SO3(R).adj()`` (R)
     compose          ``g.SO3(A).mul(g.SO3(B)).R()`` (the matrix product)
     inverse          ``g.SO3(R).inv().R()`` (Rᵀ)
     to_quaternion    ``g.so3_to_quat(R)``: Eigen's ``Quaternion(Matrix3)``, returned as
                      [q.x(), q.y(), q.z(), q.w()]; its sign as Eigen returns it
     from_quaternion  ``g.quat_to_so3(q)``: Eigen's ``q.normalized().toRotationMatrix()``
SE3  exp              ``g.SE3(τ).T()``: τ = [ω; v]; t = V v with (1 − cos θ)/θ² and
                      (θ − sin θ)/θ³ as written for θ > 1e-3, second-order Taylor below
     log              ``g.SE3(T).Ln()``: SO(3) Log, then v = V⁻¹ t with
                      k₁ = (1 − ½ sin θ/((1 − cos θ)/θ))/θ² for θ > 5e-3, Taylor below
     adjoint          ``g.SE3(T).adj()``: [[R, 0], [[t]×R, R]], the adjoint for [ω; v]
     compose          ``g.SE3(A).mul(g.SE3(B)).T()``
     inverse          ``g.SE3(T).inv().T()`` ([Rᵀ, −Rᵀt])
     act              ``g.SE3(T).transform(p)`` (R p + t)

Conventions (declared in ``_convention()``; every field checked by ``lieverify conformance
mrob``): SE(3) tangents [ω; v], rotation first (``SE3::exp``: "Calculating xi = [w, v]",
``w = xi.head<3>()``; ``vee6`` puts the rotation entries first; the ``SE3(xi)`` docstring
"Given a vector xi in R^6, creates a RBT with the exponential mapping"): ``tangent_order=
phi_rho``; quaternions [x, y, z, w] (``so3_to_quat``: "quaternion q = [qx, qy, qz, qw](Eigen
convention)"); elements are the matrices (``R()``, ``T()``: "Matrix constructor, requires a 4x4
RBT matrix"), acting on column vectors (``transform``: R()*p + t()).

Found (tests/libs/test_mrob_lib.py; figures from ``lieverify gate mrob --budget quick``,
errors against the reference, κ its condition number):

- SO(3) and SE(3) Log near π: θ = π exactly within 6e-8 of π, and θ = acos((tr R − 1)/2)
  near −1 amplifies the trace's rounding (525 eps at θ = π − 9e-5): up to 7.4e6 eps for SO(3)
  and 6.2e6 for SE(3) in the near-π regime (κ < 0.6).
- SE(3) Log: k₁ = (1 − ½ sin θ/((1 − cos θ)/θ))/θ² cancels above its Taylor threshold 5e-3:
  1.1e3 eps in the small regime, 560 in the medium one (κ 1).
- SE(3) Exp: (1 − cos θ)/θ² and (θ − sin θ)/θ³ as written above 1e-3: 29 eps (small regime),
  13 (medium).
- SO(3) Exp, compose, inverse, adjoint, quaternions and SE(3) act, compose, inverse, adjoint
  pass the gate.

dtypes: float64 only (``matData_t`` is double; the binding takes ``float64`` arrays).

Not offered: SO(3) act (the Python SO3 has no method acting on a point), Jacobians (none bound),
``SE3Cov``/``SE3vel``, ``distance``, SO(2), SE(2), Sim(3), S³.

The adapter does no arithmetic: each op is the expression below, evaluated on the input
batches; outputs are only reshaped to (n, size). ``snippet`` prints the same expression as a
stand-alone program (run it with ``.venvs/mrob/bin/python``).
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library, each_row

REQUIREMENT = ["mrob==0.0.17", "numpy==1.26.4"]
FILES = "envs/own/mrob.txt"

ADAPTERS = [Adapter(
    "mrob", __name__, "target", "mrob", env="own", env_name="mrob",
    description="mrob (Skoltech; pybind11 binding of its C++ geometry): SO3/SE3 exp, log, "
                "adjoint, compose, inverse, SE3 act, quaternions (xyzw); float64; own venv "
                "(numpy 1.26: it segfaults on numpy 2)",
    homepage="https://github.com/MobileRoboticsSkoltech/mrob")]

IMPORTS = "import mrob\n\ng = mrob.geometry"


_R, _T = "g.SO3(m.reshape(3, 3))", "g.SE3(m.reshape(4, 4))"

# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): each_row("g.SO3(v).R()", "v"),
    ("SO3", "log"): each_row(f"{_R}.Ln()", "m"),
    ("SO3", "adjoint"): each_row(f"{_R}.adj()", "m"),
    ("SO3", "compose"): each_row("g.SO3(a.reshape(3, 3)).mul(g.SO3(b.reshape(3, 3))).R()",
                                 "a", "b"),
    ("SO3", "inverse"): each_row(f"{_R}.inv().R()", "m"),
    ("SO3", "to_quaternion"): each_row("g.so3_to_quat(m.reshape(3, 3))", "m"),
    ("SO3", "from_quaternion"): each_row("g.quat_to_so3(q)", "q"),
    ("SE3", "exp"): each_row("g.SE3(v).T()", "v"),
    ("SE3", "log"): each_row(f"{_T}.Ln()", "m"),
    ("SE3", "adjoint"): each_row(f"{_T}.adj()", "m"),
    ("SE3", "compose"): each_row("g.SE3(a.reshape(4, 4)).mul(g.SE3(b.reshape(4, 4))).T()",
                                 "a", "b"),
    ("SE3", "inverse"): each_row(f"{_T}.inv().T()", "m"),
    ("SE3", "act"): each_row(f"{_T}.transform(p)", "m", "p"),
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # [ω; v] (SE3::exp, vee6); so3_to_quat's [qx, qy, qz, qw]; matrices; matData_t is double.
    convention_fields={"tangent_order": "phi_rho", "quaternion_order": "xyzw",
                       "rotation_form": "matrix"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
