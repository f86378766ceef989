"""Lielab (Sandia National Laboratories): SO(2), SE(2), SO(3), SE(3) with dexp/dexpinv and Ad.

Environment: main. lielab 0.5.2 ships a manylinux wheel of its C++/Eigen core (pybind11) that
imports and computes with the main env's numpy 2.4.6 (checked: exp, log, dexp, Ad of so(3) and
se(3) at generic points agree with the reference). Every function takes one element, so every
op loops over the batch in Python (that is part of its speed).

What is measured, op by op (``x0``, ``x1`` the (n, size) input batches, one row at a time;
``D`` is ``lielab.domain``, ``F`` is ``lielab.functions``; ``alg`` is ``D.so`` or ``D.se`` and
``G`` is ``D.SO`` or ``D.SE``):

all  exp      ``F.exp(alg.from_vector(τ)).get_matrix()``
     log      ``F.log(G(X)).get_vector()``
     jl       ``F.dexp(alg.from_vector(τ)).get_matrix()``: Σ ad_τ^k/(k+1)! in closed form
              (``dexp.cpp``: Iserles et al. for so(3), Eade's "Derivative of the exponential
              map" for se(2), se(3)), our left Jacobian J_l
     jl_inv   ``F.dexpinv(alg.from_vector(τ)).get_matrix()``, our J_l⁻¹
     adjoint  column i is ``F.Ad(G(X), alg.basis(i, n)).get_vector()``: Lielab's Ad maps an
              algebra element, X τ^ X⁻¹; applied to the library's own basis elements it gives
              the columns of the matrix Ad(X) (no arithmetic of ours: the columns are stacked)
     compose  ``(G(A) * G(B)).get_matrix()``
     inverse  ``G(A).inverse().get_matrix()``
SO3  to_quaternion    ``D.SO(R).to_quaternion()``
     from_quaternion  ``D.SO.from_quaternion(w, x, y, z).get_matrix()``
     from_euler_<seq> ``D.SO.from_eulerangles_body<ijk>(α, β, γ).get_matrix()``, the 12
                      sequences, ``<ijk>`` the axes as digits (1 = x, 2 = y, 3 = z:
                      ``body321`` is zyx). "body" is the intrinsic sequence, the catalogue's
                      ``<seq>`` with the angles in the same order (checked: ``body321(α, β, γ)``
                      is Rz(α) Ry(β) Rx(γ) to an ulp at generic angles, and
                      ``space<ijk>(γ, β, α)`` is ``body<kji>(α, β, γ)``, the extrinsic
                      spelling, not offered a second time)
     to_euler_<seq>   ``D.SO(R).to_eulerangles_body<ijk>()`` (``SO.cpp``): β = asin of the
                      lock entry (Tait–Bryan, e.g. ``std::asin(this->point(0,2))`` for 123) or
                      acos of it (proper), α and γ by ``std::atan2`` of the entries divided by
                      cos β (sin β); where the lock entry is within 1e-14 of ±1 it returns
                      ``{theta1, theta2, 0.0}``

The constructors ``D.SO(matrix)``, ``D.SE(matrix)`` store the matrix as given (no check, no
re-orthogonalisation: checked with a non-orthogonal matrix); ``from_vector`` copies the vector.

Conventions (declared in ``target()``): se(3) vectors are [x, w], translation first
(``exp.cpp``/``dexp.cpp``: ``xbar = ybar(seqN(0, 3))``, ``theta`` from ``ybar(3..5)``), se(2)
[x, y, θ]: tangent order ``rho_phi``; dexp, dexpinv and Ad act on vectors in that order.
Quaternions are [w, x, y, z] (``to_quaternion`` of a small rotation about x returns
[≈1, ≈θ/2, 0, 0]; ``from_quaternion(w, x, y, z)`` inverts it). Elements are matrices.
Euler angles (``SO.cpp``, ``to_eulerangles_body*``): α, γ from ``std::atan2`` ∈ [−π, π], β
from ``std::asin`` ∈ [−π/2, π/2] (Tait–Bryan) or ``std::acos`` ∈ [0, π] (proper):
``euler_range`` ``principal``; at the lock the third angle is the literal ``0.0`` of
``return {theta1, theta2, 0.0}``: ``euler_lock`` ``third_zero``. Found
(tests/libs/test_lielab_lib.py): near the lock asin/acos of the lock entry lose about eps/δ
in β (2e5 eps at δ = 1e-6), and the 1e-14 cut treats every β within about 1.4e-7 of the lock
as locked, dropping a rotation of δ (2.5e8 eps at δ = 1.4e-7).

dtypes: float64 only (the library's Eigen types are double).

Not offered: jr, jr_inv (Lielab has only the left-trivialised dexp, and dlog/dloginv are the
same maps of the opposite element), V, V⁻¹ (not exposed apart from dexp), act (Lielab's actions
are of a group on a manifold, ``left_Lie_group_action`` on ``CompositeManifold``, not on points
of R²/R³), S³ (Lielab has SU(2); its su(2) coordinates were not mapped onto our rotation vector
here), Sim(3), SO3 from_axis_angle (``from_rodriguesvector`` takes a Gibbs vector
u·tan(θ/2), not an axis and an angle; ``to_gibbs`` likewise).

The adapter does no arithmetic: each op is the expression below, evaluated on the input
batches; outputs are only reshaped to (n, size). ``snippet`` prints the same expression as a
stand-alone program.
"""

from __future__ import annotations

from reference.euler import SEQUENCES
from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library, each_row

REQUIREMENT = "lielab==0.5.2"
FILES = "envs/main/lielab.txt"

ADAPTERS = [Adapter(
    "lielab", __name__, "target", "lielab", env="main",
    description="Lielab (Sandia): SO2/SE2/SO3/SE3 exp, log, dexp (J_l), dexpinv, Ad, compose, "
                "inverse, SO(3) quaternions and Euler angles (12 body sequences); float64, "
                "one point per call",
    homepage="https://github.com/sandialabs/Lielab")]

IMPORTS = "import lielab\nD = lielab.domain\nF = lielab.functions"


# group -> (algebra class, group class, matrix size, basis size parameter n, dof)
_GROUPS = {"SO2": ("D.so", "D.SO", 2, 2, 1), "SE2": ("D.se", "D.SE", 3, 2, 3),
           "SO3": ("D.so", "D.SO", 3, 3, 3), "SE3": ("D.se", "D.SE", 4, 3, 6)}

# (group, op) -> the library calls on the input batches x0, x1, one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {}
for _g, (_alg, _grp, _d, _n, _dof) in _GROUPS.items():
    _X = f"{_grp}(m.reshape({_d}, {_d}))"
    EXPRESSIONS[(_g, "exp")] = each_row(f"F.exp({_alg}.from_vector(v)).get_matrix()", "v")
    EXPRESSIONS[(_g, "log")] = each_row(f"F.log({_X}).get_vector()", "m")
    EXPRESSIONS[(_g, "jl")] = each_row(f"F.dexp({_alg}.from_vector(v)).get_matrix()", "v")
    EXPRESSIONS[(_g, "jl_inv")] = each_row(f"F.dexpinv({_alg}.from_vector(v)).get_matrix()", "v")
    EXPRESSIONS[(_g, "adjoint")] = each_row(
        f"np.column_stack([F.Ad({_X}, {_alg}.basis(i, {_n})).get_vector() "
        f"for i in range({_dof})])", "m")
    EXPRESSIONS[(_g, "compose")] = each_row(
        f"({_grp}(a.reshape({_d}, {_d})) * {_grp}(b.reshape({_d}, {_d}))).get_matrix()",
        "a", "b")
    EXPRESSIONS[(_g, "inverse")] = each_row(f"{_X}.inverse().get_matrix()", "m")
del _g, _alg, _grp, _d, _n, _dof, _X
EXPRESSIONS[("SO3", "to_quaternion")] = each_row("D.SO(m.reshape(3, 3)).to_quaternion()", "m")
EXPRESSIONS[("SO3", "from_quaternion")] = each_row(
    "D.SO.from_quaternion(*(float(c) for c in q)).get_matrix()", "q")
# Euler angles by the intrinsic ("body") functions, the axes as digits (1 = x, 2 = y, 3 = z).
for _seq in SEQUENCES:
    _ijk = "".join(str("xyz".index(c) + 1) for c in _seq)
    EXPRESSIONS[("SO3", f"from_euler_{_seq}")] = each_row(
        f"D.SO.from_eulerangles_body{_ijk}(*(float(c) for c in e)).get_matrix()", "e")
    EXPRESSIONS[("SO3", f"to_euler_{_seq}")] = each_row(
        f"D.SO(m.reshape(3, 3)).to_eulerangles_body{_ijk}()", "m")
del _seq, _ijk

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # [x, w] (translation first) se vectors; [w, x, y, z]; matrices; Eigen double throughout.
    # Euler: atan2 / asin / acos ranges, and "return {theta1, theta2, 0.0}" at the lock.
    convention_fields={"tangent_order": "rho_phi", "quaternion_order": "wxyz",
                       "rotation_form": "matrix", "euler_range": "principal",
                       "euler_lock": "third_zero"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
