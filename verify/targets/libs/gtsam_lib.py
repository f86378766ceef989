"""GTSAM's Python wrapper (``gtsam``): Rot2, Rot3, Pose2, Pose3, Similarity3 and ``gtsam.so3``.

Environment: main. The gtsam 4.3.0 wheel installs and imports with the main env's numpy 2.4.6
(checked: ``gtsam.Rot3.Expmap`` returns the right matrix, every op below runs) and pulls in
nothing the main env lacks.

Two targets, because one target has one tangent order and GTSAM has two: ``Pose3`` (and
``Similarity3``) tangents are rotation first, [ω, v] (``Pose3::Expmap``: "Get angular velocity
omega and translational velocity v from twist xi", ``w = xi.head<3>(), v = xi.tail<3>()``;
``Similarity3::wedge``: ``w = xi.head<3>()``, ``u = xi.segment<3>(3)``, ``lambda = xi[6]``),
while ``Pose2`` tangents are translation first (``Pose2.h``: "canonical coordinates [T_x, T_y,
θ]"). ``gtsam`` is everything but SE(2), in ``phi_rho``; ``gtsam-se2`` is SE(2) alone, in
``rho_phi``. ``verify.targets.libs.conformance.check_conventions`` confirms both.

GTSAM computes per element: every op is one library call per point, looped in Python (part of
its speed). ``a``, ``b`` are one point's inputs (1-D float64 arrays, our layout):

SO2   exp, log      ``Rot2.Expmap(a).matrix()``, ``Rot2.Logmap(Rot2.fromCosSin(c, s))``
      adjoint       ``Rot2.fromCosSin(c, s).AdjointMap()`` (1×1)
      compose, inverse, act: ``compose``, ``inverse().matrix()``, ``rotate``
SO3   exp, log      ``Rot3.Expmap(a).matrix()``, ``Rot3.Logmap(Rot3(R))``
      jr, jr_inv    ``Rot3.ExpmapDerivative(a)``, ``Rot3.LogmapDerivative(a)``: what the docs
                    call "Derivative of Expmap" is the right Jacobian (``Pose3.cpp``: "The
                    Jacobian of expmap is given by the right Jacobian of SO(3)"; the conformance
                    check confirms the side), and LogmapDerivative its inverse
      jl, jl_inv    ``so3.DexpFunctor(a).leftJacobian()``, ``f.InvJacobian().left()`` with
                    ``f = so3.DexpFunctor(a)`` kept alive (see "Binding hazard" below)
      adjoint       ``Rot3(R).AdjointMap()``; compose, inverse, act (``rotate``)
      jr_inv_log    ``Rot3.Logmap(Rot3(R), H)``: the wrapper fills the numpy array H with
                    the OptionalJacobian of Logmap, J_r⁻¹ at its own Log (``Rot3.cpp``)
      to_quaternion ``Rot3(R).toQuaternion()`` → [w, x, y, z] (Eigen's matrix → quaternion; w
                    may come out negative: the metric accepts ±q and counts sign flips)
      from_quaternion ``Rot3.Quaternion(w, x, y, z).matrix()``
      from_euler_zyx ``Rot3.Ypr(y, p, r).matrix()``: ``Rot3.h``: ``Ypr(y, p, r)`` is
                    ``RzRyRx(r, p, y)``, R = Rz(y) Ry(p) Rx(r) (``RzRyRx``: "Rotations around
                    Z, Y, then X axes"), our zyx in its own angle order
      to_euler_zyx  ``Rot3(R).ypr()`` ("a vector containing ypr s.t. R = Rot3::Ypr(y,p,r)"):
                    ``xyz()`` reversed, from ``RQ`` (``Rot3.cpp``): x = −atan2(−R₂₁, R₂₂),
                    then y and z by atan2 of the entries of R·Rx(−x) and R·Rx(−x)·Ry(−y), no
                    asin: principal ranges, and at the lock (R₂₁ = R₂₂ = 0) x, the roll, our
                    γ, is −atan2(−0, 0) = 0 (``euler_lock=third_zero``). Not offered otherwise:
                    ``RzRyRx(x, y, z)`` is the same zyx (one mapping per op: ``Ypr``, the
                    catalogue's angle order), ``rpy()``/``xyz()`` the same angles reversed;
                    GTSAM has no other sequence as one call (``Rx``/``Ry``/``Rz`` products are
                    compositions)
SE3   exp, log      ``Pose3.Expmap(a).matrix()``, ``Pose3.Logmap(Pose3(X))``
      jr, jr_inv    ``Pose3.ExpmapDerivative(a)``, ``Pose3.LogmapDerivative(a)`` (right side:
                    the conformance check confirms it)
      jl, jl_inv    ``Pose3.ExpmapDerivative(-a)``, ``Pose3.LogmapDerivative(-a)``: J_l(ξ) =
                    J_r(−ξ) exactly, and negating the input is exact; GTSAM has no left version
      V, V_inv      ``so3.DexpFunctor(φ).leftJacobian()`` and its ``InvJacobian().left()``: the
                    matrix that ``Pose3::Expmap`` applies to v (``Pose3.cpp``:
                    ``local.applyLeftJacobian(v)``)
      adjoint       ``Pose3(X).AdjointMap()``; compose, inverse, act (``transformFrom``)
      jr_inv_log    ``Pose3.Logmap(Pose3(X), H)``: ``Pose3.cpp``: "if (Hpose) *Hpose =
                    LogmapDerivative(xi)" at its own Log ξ (likewise ``Rot2.Logmap(R, H)``,
                    [1], and ``Pose2.Logmap(P, H)``); Similarity3's Logmap has no H
Sim3  exp, log      ``Similarity3.Expmap(a).matrix()``, ``Similarity3.Logmap(Similarity3(X))``
      adjoint       ``Similarity3(X).AdjointMap()``; compose, inverse, act (``transformFrom``)
SE2   (gtsam-se2) exp, log ``Pose2.Expmap(a).matrix()``, ``Pose2.Logmap(P)`` with
                    ``P = Pose2(Rot2.fromCosSin(X00, X10), [X02, X12])``; jr, jr_inv
                    ``Pose2.ExpmapDerivative(a)``, ``Pose2.LogmapDerivative(a)``; jl, jl_inv the
                    same at ``-a``; adjoint, compose, inverse, act (``transformFrom``)

Manifold ops (every group above): rplus ``X.retract(v)``, rminus(Y, X) ``X.localCoordinates(Y)``
(the receiver is the base point); SO3 and SE3 interpolate ``X.slerp(t, Y)``. Their sources and
what is left out (lplus, lminus, Pose3::interpolateRt) are in the comment above their entries.

Conventions (declared in ``target()``): quaternions [w, x, y, z] (``Rot3.Quaternion(w, x, y, z)``
and ``Quaternion.w()``…; we read the four accessors, not ``coeffs()``, which is Eigen's xyzw);
Sim(3) matrices [R t; 0 1/s] (``Similarity3::matrix()``: "T.bottomRows<1>() << 0, 0, 0, 1.0 /
s_"; ``wedge`` is [w^ u; 0 −λ]; ``Expmap`` sets s = exp(λ)): ``R_t_sinv``. Elements are 4×4
matrices (``Pose3::matrix``).

Internal representation: this wheel's Rot3 stores a 3×3 matrix, not a quaternion
(GTSAM_USE_QUATERNIONS off): ``Rot3(M).matrix()`` returns M bit for bit even for a matrix
perturbed off SO(3) by 1e-9, which a quaternion build could not.

Constructors, from our arrays, and what they do: ``Rot3(M)``, ``Pose3(X)`` copy entries;
``Similarity3(X)`` takes s = 1.0 / X₃₃ (``Similarity3.cpp``), and ``matrix()`` writes 1.0 / s
back: both divisions are the library's, so they are part of what is measured; ``Rot2.fromCosSin``
re-normalises only when |c² + s² − 1| > 1e-10 (checked: a pair off the circle by 1e-12 comes
back unchanged), never for our inputs.

Binding hazard (found while writing this adapter, not a numerical defect):
``gtsam.so3.DexpFunctor(w).InvJacobian().left()`` with the functor a temporary returns garbage
(entries near 1e306) — the returned kernel refers to the destroyed functor. With the functor held
in a variable it returns the right matrix; the adapter holds it.

dtypes: float64 only (GTSAM is double precision throughout).

Not offered: SO2 Jacobians (Rot2 has no ExpmapDerivative), S³ (gtsam's
``Quaternion`` has no Expmap/Logmap in Python), Sim(3) Jacobians (``Similarity3::Expmap`` throws
"derivative not implemented"), Sim(3) V (``GetV`` is not wrapped).

The adapter does no arithmetic: each op is the expression below evaluated at one point, its output
only flattened row-major; SE(3) and SE(2) jl/jl_inv negate the input. ``snippet`` prints the same
expression as a stand-alone program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "gtsam==4.3.0"
FILES = "envs/main/gtsam.txt"
HOMEPAGE = "https://gtsam.org"

ADAPTERS = [
    Adapter("gtsam", __name__, "target", "gtsam", env="main",
            description="GTSAM Rot2, Rot3, Pose3, Similarity3 and gtsam.so3 (per element, "
                        "float64); tangents [ω, v], [ω, u, λ]",
            homepage=HOMEPAGE),
    Adapter("gtsam-se2", __name__, "target_se2", "gtsam", env="main",
            description="GTSAM Pose2 (per element, float64); tangent [x, y, θ]",
            homepage=HOMEPAGE),
]

# One point's 3×3 SE(2) matrix ``a`` as a Pose2: the cosine and sine of the rotation block's
# first column and the translation column, picked, no arithmetic.
_POSE2_A = "gtsam.Pose2(gtsam.Rot2.fromCosSin(a[0], a[3]), np.array([a[2], a[5]]))"
_POSE2_B = _POSE2_A.replace("a[", "b[")
_ROT2_A = "gtsam.Rot2.fromCosSin(a[0], a[2])"  # [[c, -s], [s, c]] row-major
_ROT2_B = _ROT2_A.replace("a[", "b[")

# (group, op) -> the library call on one point's inputs a, b (1-D arrays in our layout).
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO2", "exp"): "gtsam.Rot2.Expmap(a).matrix()",
    ("SO2", "log"): f"gtsam.Rot2.Logmap({_ROT2_A})",
    ("SO2", "jr_inv_log"): f"[gtsam.Rot2.Logmap({_ROT2_A}, h := np.zeros((1, 1))), h][1]",
    ("SO2", "adjoint"): f"{_ROT2_A}.AdjointMap()",
    ("SO2", "compose"): f"{_ROT2_A}.compose({_ROT2_B}).matrix()",
    ("SO2", "inverse"): f"{_ROT2_A}.inverse().matrix()",
    ("SO2", "act"): f"{_ROT2_A}.rotate(b)",
    ("SO3", "exp"): "gtsam.Rot3.Expmap(a).matrix()",
    ("SO3", "log"): "gtsam.Rot3.Logmap(gtsam.Rot3(a.reshape(3, 3)))",
    ("SO3", "jr"): "gtsam.Rot3.ExpmapDerivative(a)",
    ("SO3", "jr_inv"): "gtsam.Rot3.LogmapDerivative(a)",
    ("SO3", "jr_inv_log"): "[gtsam.Rot3.Logmap(gtsam.Rot3(a.reshape(3, 3)), "
                           "h := np.zeros((3, 3))), h][1]",
    ("SO3", "jl"): "gtsam.so3.DexpFunctor(a).leftJacobian()",
    ("SO3", "jl_inv"): "(f := gtsam.so3.DexpFunctor(a)).InvJacobian().left()",
    ("SO3", "adjoint"): "gtsam.Rot3(a.reshape(3, 3)).AdjointMap()",
    ("SO3", "compose"): "gtsam.Rot3(a.reshape(3, 3)).compose(gtsam.Rot3(b.reshape(3, 3)))"
                        ".matrix()",
    ("SO3", "inverse"): "gtsam.Rot3(a.reshape(3, 3)).inverse().matrix()",
    ("SO3", "act"): "gtsam.Rot3(a.reshape(3, 3)).rotate(b)",
    ("SO3", "to_quaternion"): "[(q := gtsam.Rot3(a.reshape(3, 3)).toQuaternion()).w(), q.x(), "
                              "q.y(), q.z()]",
    ("SO3", "from_quaternion"): "gtsam.Rot3.Quaternion(a[0], a[1], a[2], a[3]).matrix()",
    # Euler angles: Rot3::Ypr(y, p, r) and Rot3::ypr() (see the module docstring).
    ("SO3", "from_euler_zyx"): "gtsam.Rot3.Ypr(a[0], a[1], a[2]).matrix()",
    ("SO3", "to_euler_zyx"): "gtsam.Rot3(a.reshape(3, 3)).ypr()",
    ("SE3", "exp"): "gtsam.Pose3.Expmap(a).matrix()",
    ("SE3", "log"): "gtsam.Pose3.Logmap(gtsam.Pose3(a.reshape(4, 4)))",
    ("SE3", "jr"): "gtsam.Pose3.ExpmapDerivative(a)",
    ("SE3", "jr_inv"): "gtsam.Pose3.LogmapDerivative(a)",
    ("SE3", "jr_inv_log"): "[gtsam.Pose3.Logmap(gtsam.Pose3(a.reshape(4, 4)), "
                           "h := np.zeros((6, 6))), h][1]",
    ("SE3", "jl"): "gtsam.Pose3.ExpmapDerivative(-a)",
    ("SE3", "jl_inv"): "gtsam.Pose3.LogmapDerivative(-a)",
    ("SE3", "V"): "gtsam.so3.DexpFunctor(a[:3]).leftJacobian()",
    ("SE3", "V_inv"): "(f := gtsam.so3.DexpFunctor(a[:3])).InvJacobian().left()",
    ("SE3", "adjoint"): "gtsam.Pose3(a.reshape(4, 4)).AdjointMap()",
    ("SE3", "compose"): "gtsam.Pose3(a.reshape(4, 4)).compose(gtsam.Pose3(b.reshape(4, 4)))"
                        ".matrix()",
    ("SE3", "inverse"): "gtsam.Pose3(a.reshape(4, 4)).inverse().matrix()",
    ("SE3", "act"): "gtsam.Pose3(a.reshape(4, 4)).transformFrom(b)",
    ("Sim3", "exp"): "gtsam.Similarity3.Expmap(a).matrix()",
    ("Sim3", "log"): "gtsam.Similarity3.Logmap(gtsam.Similarity3(a.reshape(4, 4)))",
    ("Sim3", "adjoint"): "gtsam.Similarity3(a.reshape(4, 4)).AdjointMap()",
    ("Sim3", "compose"): "gtsam.Similarity3(a.reshape(4, 4))"
                         ".compose(gtsam.Similarity3(b.reshape(4, 4))).matrix()",
    ("Sim3", "inverse"): "gtsam.Similarity3(a.reshape(4, 4)).inverse().matrix()",
    ("Sim3", "act"): "gtsam.Similarity3(a.reshape(4, 4)).transformFrom(b)",
    ("SE2", "exp"): "gtsam.Pose2.Expmap(a).matrix()",
    ("SE2", "log"): f"gtsam.Pose2.Logmap({_POSE2_A})",
    ("SE2", "jr"): "gtsam.Pose2.ExpmapDerivative(a)",
    ("SE2", "jr_inv"): "gtsam.Pose2.LogmapDerivative(a)",
    ("SE2", "jr_inv_log"): f"[gtsam.Pose2.Logmap({_POSE2_A}, h := np.zeros((3, 3))), h][1]",
    ("SE2", "jl"): "gtsam.Pose2.ExpmapDerivative(-a)",
    ("SE2", "jl_inv"): "gtsam.Pose2.LogmapDerivative(-a)",
    ("SE2", "adjoint"): f"{_POSE2_A}.AdjointMap()",
    ("SE2", "compose"): f"{_POSE2_A}.compose({_POSE2_B}).matrix()",
    ("SE2", "inverse"): f"{_POSE2_A}.inverse().matrix()",
    ("SE2", "act"): f"{_POSE2_A}.transformFrom(b)",
}

# The manifold operations. ``X.retract(v)`` and ``X.localCoordinates(Y)`` are the chart of
# ``LieGroup`` (``Lie.h``: ``retract`` = ``compose(ChartAtOrigin::Retract(v))``, ``local`` =
# ``ChartAtOrigin::Local(between(g))``); the chart at the origin is Expmap/Logmap for Rot2,
# Pose2, Similarity3 always, and for Rot3 and Pose3 where GTSAM was built with
# GTSAM_ROT3_EXPMAP / GTSAM_POSE3_EXPMAP (the defaults; otherwise Cayley): this wheel's are
# (checked: ``retract`` equals ``expmap`` = ``compose(Expmap(v))`` bit for bit, and the
# conformance check confirms X·Exp(v) and Log(X⁻¹Y)). So ``X.retract(v)`` is rplus(X, v) and
# ``X.localCoordinates(Y)`` is rminus(Y, X) (note the order: the receiver is the base point).
# ``Rot3::slerp(t, other)`` and ``Pose3::slerp(t, other)`` are ``interpolate(*this, other, t)``
# (``Rot3.cpp``, ``Pose3.cpp``), ``Lie.h``: ``Compose(X, Expmap(t * Logmap(Between(X, Y))))``:
# our interpolate(X, Y, t), with t the third input's one entry. Not offered: lplus, lminus
# (GTSAM has no left chart), interpolate of Rot2/Pose2/Similarity3 (no slerp wrapped), and
# ``Pose3::interpolateRt`` (rotation and translation interpolated apart: not X·Exp(t·Log)).
_ROT3 = "gtsam.Rot3({}.reshape(3, 3))"
_POSE3 = "gtsam.Pose3({}.reshape(4, 4))"
_SIM3 = "gtsam.Similarity3({}.reshape(4, 4))"
for _group, _a, _b in (("SO2", _ROT2_A, _ROT2_B), ("SO3", _ROT3.format("a"), _ROT3.format("b")),
                       ("SE3", _POSE3.format("a"), _POSE3.format("b")),
                       ("Sim3", _SIM3.format("a"), _SIM3.format("b")),
                       ("SE2", _POSE2_A, _POSE2_B)):
    EXPRESSIONS[(_group, "rplus")] = f"{_a}.retract(b).matrix()"
    EXPRESSIONS[(_group, "rminus")] = f"{_b}.localCoordinates({_a})"
    if _group in ("SO3", "SE3"):
        EXPRESSIONS[(_group, "interpolate")] = f"{_a}.slerp(t[0], {_b}).matrix()"


IMPORTS = "import gtsam"

# wxyz: Rot3.Quaternion(w, x, y, z); R_t_sinv: Similarity3::matrix() is [R t; 0 1/s];
# tangent order: Pose3/Similarity3 [ω, v(, λ)] (phi_rho), Pose2 [x, y, θ] (rho_phi).
# Euler (Rot3::ypr, RQ in Rot3.cpp): atan2 only, so principal ranges; γ (x, the roll) = 0 at
# the lock, the default choice.
_CONVENTION = {"quaternion_order": "wxyz", "sim3_matrix": "R_t_sinv", "rotation_form": "matrix",
               "euler_range": "principal", "euler_lock": "third_zero"}


def _library(adapter: Adapter, groups: set[str], tangent_order: str) -> Library:
    """``adapter``'s ops (those of ``groups``), one point at a time (GTSAM has no batched
    API): the inputs are a (and b, t)."""
    return Library(adapter, REQUIREMENT, FILES, IMPORTS,
                   {key: e for key, e in EXPRESSIONS.items() if key[0] in groups},
                   convention_fields={**_CONVENTION, "tangent_order": tangent_order},
                   per_point=True, arguments=("a", "b", "t"))


LIBRARIES = {"gtsam": _library(ADAPTERS[0], {"SO2", "SO3", "SE3", "Sim3"}, "phi_rho"),
             "gtsam-se2": _library(ADAPTERS[1], {"SE2"}, "rho_phi")}

target = LIBRARIES["gtsam"].target  # SO(2), SO(3), SE(3), Sim(3): tangents rotation first
target_se2 = LIBRARIES["gtsam-se2"].target  # SE(2) (Pose2): tangent [x, y, θ]


def snippet(group: str, op: str, dtype: str, inputs_hex: list[list[str]]) -> str:
    """A stand-alone program computing ``group.op`` at one point as the adapter does (SE(2)
    tangents [x, y, θ], the others rotation first); see ``Library.snippet``."""
    return LIBRARIES["gtsam-se2" if group == "SE2" else "gtsam"].snippet(group, op, dtype,
                                                                          inputs_hex)
