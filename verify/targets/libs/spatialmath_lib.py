"""spatialmath-python (Peter Corke's Spatial Maths for Python): SO(2), SE(2), SO(3), SE(3), S³.

Environment: main. spatialmath-python 1.1.19 is pure Python on numpy/scipy and runs with the main
env's numpy 2.4.6 (it pulls scipy, pinned by envs/main/scipy.txt, and two small pure-Python
packages, pinned in envs/main/spatialmath.txt). Every function takes one point, so every op
loops over the batch in Python (that is part of its speed).

What is measured, op by op (each is the public call a user makes; ``x0``, ``x1`` are the
(n, size) input batches, ``m`` one row reshaped to a matrix):

SO2  exp              ``SO2.Exp(θ).A`` (``base.trexp2``: ``rot2(θ)``)
     log              ``SO2(m, check=False).log(twist=True)`` (``base.trlog2``: atan2)
     adjoint          ``base.tr2adjoint2(m)`` (the 1×1 identity)
     compose          ``(SO2(a, check=False) * SO2(b, check=False)).A``
     inverse          ``SO2(m, check=False).inv().A``
     act              ``SO2(m, check=False) * p``
SE2  exp              ``SE2.Exp(τ).A`` (``base.trexp2``, unit twist × θ)
     log              ``SE2(m, check=False).log(twist=True)`` (``base.trlog2``)
     adjoint          ``SE2(m, check=False).Ad()`` (``base.tr2adjoint2``)
     compose, inverse, act as for SO2
SO3  exp              ``SO3.Exp(φ).A`` (``base.trexp`` → Rodrigues with the unit axis)
     log              ``SO3(m, check=False).log(twist=True)`` (``base.trlog``: acos of the
                      trace, a separate branch within 20 eps of trace = −1)
     jl               ``base.exp2jac(φ)``: "Jacobian from exponential coordinate rates to angular
                      velocity", I + (1 − cos θ)/θ² φ^ + (θ − sin θ)/θ³ φ^², our J_l
     jl_inv           ``base.rotvelxform(φ, representation="exp", inverse=True)``: "angular
                      velocity -> analytical rates", the inverse of the above, our J_l⁻¹
     adjoint          ``base.tr2adjoint(m)`` (R itself)
     compose, inverse, act as for SO2
     to_quaternion    ``SO3(m, check=False).UnitQuaternion().vec`` (``base.r2q``, then the
                      constructor's ``qunit``: normalised, w ≥ 0)
     from_quaternion  ``UnitQuaternion(q).R`` (``base.q2r``)
SE3  exp              ``SE3.Exp(τ).A`` (``base.trexp``, unit twist × θ)
     log              ``SE3(m, check=False).log(twist=True)`` (``base.trlog``)
     adjoint          ``SE3(m, check=False).Ad()`` (``base.tr2adjoint``)
     compose, inverse, act as for SO2 (act: ``h2e(T @ e2h(p))``, the division by the
                      homogeneous 1 is exact)
S3   exp              ``UnitQuaternion.EulerVec(φ).vec``: [cos(θ/2), sin(θ/2) φ/θ], the
                      quaternion of rotation vector φ, our S³ Exp
     log              ``2 * UnitQuaternion(q).log().v``: ``Quaternion.log`` returns the pure
                      quaternion (0, φ/2) (atan2 of ‖v‖ and w, times v/‖v‖); the factor 2 is
                      exact (a power of two)
     compose          ``(UnitQuaternion(p) * UnitQuaternion(q)).vec``
     inverse          ``UnitQuaternion(q).inv().vec``
     act              ``UnitQuaternion(q) * v`` (``base.qvmul``)
SO3  from_axis_angle  ``base.angvec2r(θ, u)`` (Rodrigues with ``unitvec(u)``; the identity where
                      ``iszero(θ)``)
     to_axis_angle    ``base.tr2angvec(R)`` → (θ, u), θ = ‖vex(trlog(R))‖ ∈ [0, π], reordered
S3   from_axis_angle  ``UnitQuaternion.AngVec(θ, u).vec`` ([cos(θ/2), sin(θ/2) unitvec(u)])
     to_axis_angle    ``UnitQuaternion(q).angvec()``: ``tr2angvec`` of the quaternion's matrix
                      (θ ∈ [0, π]: the w ≥ 0 representative's axis–angle), reordered
SO3  from_euler_zyx  ``base.rpy2r(e[::-1], order="zyx")``: "rpy2r(⍺, β, γ) ... roll (⍺), pitch
                      (β), yaw (γ) ... 'zyx' [default], rotate by γ about the z-axis, then by β
                      about the new y-axis, then by ⍺ about the new x-axis", the source
                      ``rotz(angles[2]) @ roty(angles[1]) @ rotx(angles[0])``: the catalogue's
                      zyx at (yaw, pitch, roll), so the adapter reverses the three angles
     from_euler_xyz, from_euler_yxz  the same with ``order="xyz"`` (``rotx(γ) roty(β)
                      rotz(⍺)``) and ``order="yxz"`` (``roty(γ) rotx(β) rotz(⍺)``)
     to_euler_zyx, _xyz, _yxz  ``base.tr2rpy(R, order=…)[::-1]`` ((roll, pitch, yaw),
                      reversed)
     from_euler_zyz   ``base.eul2r(e)``: "rotations about the Z, Y, Z axes respectively",
                      ``rotz(φ) roty(θ) rotz(ψ)``, the catalogue's zyz in the same order
     to_euler_zyz     ``base.tr2eul(R)`` (``flip=False``, the default)

Conventions (declared in ``target()``): SE(2)/SE(3) twists are [v, ω], translation first
(``BasePoseMatrix.log`` docstring: "the twist coordinates vector ... containing the unique
elements with translational elements first"; ``trexp``: "t = tw[0:3], w = tw[3:6]"): tangent
order ``rho_phi``; the adjoint is in the same order (``tr2adjoint``: [[R, [t]×R], [0, R]]).
Quaternions are [s, v] = [w, x, y, z] (``Quaternion`` docstring: "s + <v1, v2, v3>";
``UnitQuaternion.vec`` is [s, v]). Elements are matrices (``.A``). Euler angles: every angle
of ``tr2rpy`` and ``tr2eul`` is an ``atan2``/``atan``/``asin`` in the principal ranges
(``euler_range`` ``principal``; the docstrings state none). At the lock the choice differs by
function: ``tr2rpy`` "we arbitrarily set θ_R = 0" (roll, the catalogue's third angle after the
reversal: γ = 0), ``tr2eul`` "we arbitrarily set φ = 0" (its first angle: α = 0); a target
declares one choice, so ``euler_lock`` is ``any`` (not checked) and the tests check each
function's documented choice at the lock.

Constructors: element inputs are wrapped with ``check=False``, which skips spatialmath's
validity test (the matrix is stored as given, never changed, with or without the check); the
ops themselves still run their own checks (``trlog``'s default ``check=True``). ``SE2.Exp`` and
``SO2.Exp`` read a Python list as a list of twists, so they are passed numpy arrays.
``UnitQuaternion(q)`` is the default constructor, which re-normalises q and flips it to
w ≥ 0 (``base.qunit``); a user goes through it, so that rounding is part of what is measured.
The same ``qunit`` runs on every product and on ``EulerVec``'s result, so S³ outputs are
w ≥ 0 (the harness compares quaternions up to sign).

dtypes: float64 only: spatialmath takes θ with ``math.sin``/``math.cos`` and norms in double,
so a float32 case would measure a float64 computation rounded once.

Not offered: the Euler sequences spatialmath has no function for (8 of 12); ``SO3.RPY``,
``SO3.Eul`` and ``.rpy()``, ``.eul()`` (the same functions behind the class); ``flip=True``
(α in quadrants 2 or 3: another range); jr, jr_inv (no function), SE(2)/SE(3) Jacobians,
V, V⁻¹ (none public), Sim(3).
``Twist3``/``Twist2`` wrap the same ``trexp``/``trlog``.

The adapter does no arithmetic: each op is the expression below, evaluated on the input
batches; outputs are only reshaped to (n, size). ``snippet`` prints the same expression as a
stand-alone program.
"""

from __future__ import annotations

from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library, each_row

REQUIREMENT = "spatialmath-python==1.1.19"
FILES = "envs/main/spatialmath.txt"

ADAPTERS = [Adapter(
    "spatialmath", __name__, "target", "spatialmath-python", env="main",
    description="spatialmath-python SO2/SE2/SO3/SE3 pose classes, UnitQuaternion, base "
                "functions (trexp, trlog, exp2jac, rotvelxform), float64, one point per call",
    homepage="https://github.com/bdaiinstitute/spatialmath-python")]

IMPORTS = ("import spatialmath.base as smb\n"
           "from spatialmath import SE2, SE3, SO2, SO3, UnitQuaternion")


# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO2", "exp"): each_row("SO2.Exp(t).A", "t"),
    ("SO2", "log"): each_row("SO2(m.reshape(2, 2), check=False).log(twist=True)", "m"),
    ("SO2", "adjoint"): each_row("smb.tr2adjoint2(m.reshape(2, 2))", "m"),
    ("SO2", "compose"):
        each_row("(SO2(a.reshape(2, 2), check=False) * SO2(b.reshape(2, 2), check=False)).A",
                 "a", "b"),
    ("SO2", "inverse"): each_row("SO2(m.reshape(2, 2), check=False).inv().A", "m"),
    ("SO2", "act"): each_row("SO2(m.reshape(2, 2), check=False) * p", "m", "p"),
    ("SE2", "exp"): each_row("SE2.Exp(t).A", "t"),
    ("SE2", "log"): each_row("SE2(m.reshape(3, 3), check=False).log(twist=True)", "m"),
    ("SE2", "adjoint"): each_row("SE2(m.reshape(3, 3), check=False).Ad()", "m"),
    ("SE2", "compose"):
        each_row("(SE2(a.reshape(3, 3), check=False) * SE2(b.reshape(3, 3), check=False)).A",
                 "a", "b"),
    ("SE2", "inverse"): each_row("SE2(m.reshape(3, 3), check=False).inv().A", "m"),
    ("SE2", "act"): each_row("SE2(m.reshape(3, 3), check=False) * p", "m", "p"),
    ("SO3", "exp"): each_row("SO3.Exp(v).A", "v"),
    ("SO3", "log"): each_row("SO3(m.reshape(3, 3), check=False).log(twist=True)", "m"),
    ("SO3", "jl"): each_row("smb.exp2jac(v)", "v"),
    ("SO3", "jl_inv"): each_row("smb.rotvelxform(v, representation='exp', inverse=True)", "v"),
    ("SO3", "adjoint"): each_row("smb.tr2adjoint(m.reshape(3, 3))", "m"),
    ("SO3", "compose"):
        each_row("(SO3(a.reshape(3, 3), check=False) * SO3(b.reshape(3, 3), check=False)).A",
                 "a", "b"),
    ("SO3", "inverse"): each_row("SO3(m.reshape(3, 3), check=False).inv().A", "m"),
    ("SO3", "act"): each_row("SO3(m.reshape(3, 3), check=False) * p", "m", "p"),
    ("SO3", "to_quaternion"):
        each_row("SO3(m.reshape(3, 3), check=False).UnitQuaternion().vec", "m"),
    ("SO3", "from_quaternion"): each_row("UnitQuaternion(q).R", "q"),
    ("SE3", "exp"): each_row("SE3.Exp(v).A", "v"),
    ("SE3", "log"): each_row("SE3(m.reshape(4, 4), check=False).log(twist=True)", "m"),
    ("SE3", "adjoint"): each_row("SE3(m.reshape(4, 4), check=False).Ad()", "m"),
    ("SE3", "compose"):
        each_row("(SE3(a.reshape(4, 4), check=False) * SE3(b.reshape(4, 4), check=False)).A",
                 "a", "b"),
    ("SE3", "inverse"): each_row("SE3(m.reshape(4, 4), check=False).inv().A", "m"),
    ("SE3", "act"): each_row("SE3(m.reshape(4, 4), check=False) * p", "m", "p"),
    ("S3", "exp"): each_row("UnitQuaternion.EulerVec(v).vec", "v"),
    ("S3", "log"): each_row("2 * UnitQuaternion(q).log().v", "q"),
    ("S3", "compose"): each_row("(UnitQuaternion(p) * UnitQuaternion(q)).vec", "p", "q"),
    ("S3", "inverse"): each_row("UnitQuaternion(q).inv().vec", "q"),
    ("S3", "act"): each_row("UnitQuaternion(q) * v", "q", "v"),
    # Axis–angle, x0 the axis, x1 the angle. tr2angvec returns (θ, u): reordered to [u, θ]
    # by np.r_ (no arithmetic).
    ("SO3", "from_axis_angle"): each_row("smb.angvec2r(a[0], u)", "u", "a"),
    ("SO3", "to_axis_angle"):
        each_row("np.r_[smb.tr2angvec(m.reshape(3, 3))[::-1]]", "m"),
    ("S3", "from_axis_angle"): each_row("UnitQuaternion.AngVec(a[0], u).vec", "u", "a"),
    ("S3", "to_axis_angle"): each_row("np.r_[UnitQuaternion(q).angvec()[::-1]]", "q"),
    # Euler angles: rpy2r/tr2rpy take and give (roll, pitch, yaw) for R = rotz(yaw) roty(pitch)
    # rotx(roll) ('zyx'), rotx(yaw) roty(pitch) rotz(roll) ('xyz'), roty(yaw) rotx(pitch)
    # rotz(roll) ('yxz'): the catalogue's sequence with the angles reversed ([::-1], a
    # permutation). eul2r/tr2eul: Z(φ) Y(θ) Z(ψ), in order.
    ("SO3", "from_euler_zyx"): each_row("smb.rpy2r(e[::-1], order='zyx')", "e"),
    ("SO3", "to_euler_zyx"): each_row("smb.tr2rpy(m.reshape(3, 3), order='zyx')[::-1]", "m"),
    ("SO3", "from_euler_xyz"): each_row("smb.rpy2r(e[::-1], order='xyz')", "e"),
    ("SO3", "to_euler_xyz"): each_row("smb.tr2rpy(m.reshape(3, 3), order='xyz')[::-1]", "m"),
    ("SO3", "from_euler_yxz"): each_row("smb.rpy2r(e[::-1], order='yxz')", "e"),
    ("SO3", "to_euler_yxz"): each_row("smb.tr2rpy(m.reshape(3, 3), order='yxz')[::-1]", "m"),
    ("SO3", "from_euler_zyz"): each_row("smb.eul2r(e)", "e"),
    ("SO3", "to_euler_zyz"): each_row("smb.tr2eul(m.reshape(3, 3))", "m"),
}

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # [v, ω] twists (translation first); [s, v] quaternions; 4×4 matrices; math.sin/cos in
    # double. Euler angles: atan2/atan/asin outputs in the principal ranges; at the lock tr2rpy
    # sets roll = 0 ("we arbitrarily set θ_R = 0") and tr2eul φ = 0 ("we arbitrarily set
    # φ = 0"), two choices, so none is declared. See the docstring.
    convention_fields={"tangent_order": "rho_phi", "quaternion_order": "wxyz",
                       "rotation_form": "matrix", "euler_range": "principal",
                       "euler_lock": "any"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
