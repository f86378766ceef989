"""pytransform3d (``rotations``, ``transformations``): SO(3), S³ (wxyz) and SE(3).

Environment: main. pytransform3d 3.18.0 is pure Python on numpy (and scipy, matplotlib, lxml,
which it pulls in) and runs with the main env's numpy 2.4.6. It computes one point per call,
so every op loops over the batch in Python (that is part of its speed); its
``batch_rotations`` module is not measured.

What is measured, op by op (pr = ``pytransform3d.rotations``, pt =
``pytransform3d.transformations``; φ the rotation vector, τ = [ωθ, vθ] the exponential
coordinates):

SO3  exp              ``pr.matrix_from_compact_axis_angle(φ)``
     log              ``pr.compact_axis_angle_from_matrix(R)``
     jl, jl_inv       ``pr.left_jacobian_SO3(φ)``, ``pr.left_jacobian_SO3_inv(φ)``
     jr, jr_inv       the same at −φ (J_r(φ) = J_l(−φ); negating the input is exact)
     to_quaternion    ``pr.quaternion_from_matrix(R)`` (it does not pick a hemisphere; the
                      harness accepts either sign of a quaternion and counts the flips)
     from_quaternion  ``pr.matrix_from_quaternion(q)``
S3   exp              ``pr.quaternion_from_compact_axis_angle(φ)``
     log              ``pr.compact_axis_angle_from_quaternion(q)``
     compose          ``pr.concatenate_quaternions(p, q)`` (p ⊗ q)
     inverse          ``pr.q_conj(q)``
     act              ``pr.q_prod_vector(q, v)``
SO3, S3 from_axis_angle  ``pr.matrix_from_axis_angle([u, θ])``, ``pr.quaternion_from_axis_angle``
     to_axis_angle    ``pr.axis_angle_from_matrix(R)``, ``pr.axis_angle_from_quaternion(q)``
                      ((u, θ), θ ∈ [0, π] through ``norm_axis_angle``: our layout)
SO3  from_euler_<seq> ``pr.matrix_from_euler(e, i, j, k, extrinsic=False)``, (i, j, k) the axis
                      indices of <seq> ("0: x, 1: y, 2: z"), the 12 sequences: intrinsic, "Rotation
                      angles in radians about the axes i, j, k in this order", the catalogue's
                      <seq>. ``extrinsic=True`` is the same rotations with the axes and the
                      angles reversed (the function swaps them and computes the other): not
                      offered twice
     to_euler_<seq>   ``pr.euler_from_matrix(R, i, j, k, extrinsic=False)`` (Shuster and
                      Markley's method through ``general_intrinsic_euler_from_active_matrix``;
                      ``strict_check`` at its default, as for every op here)
SE3  exp              ``pt.transform_from_exponential_coordinates(τ)``
     log              ``pt.exponential_coordinates_from_transform(X)``
     jl, jl_inv       ``pt.left_jacobian_SE3(τ)``, ``pt.left_jacobian_SE3_inv(τ)``
     jr, jr_inv       the same at −τ (J_r(τ) = J_l(−τ))
     V, V_inv         ``pr.left_jacobian_SO3(ω)``, ``pr.left_jacobian_SO3_inv(ω)`` of the
                      rotation part: ``transform_from_exponential_coordinates`` computes its
                      translation as exactly this matrix times vθ
     adjoint          ``pt.adjoint_from_transform(X)``
     compose          ``pt.concat(Y, X)``: ``concat(A2B, B2C)`` returns B2C·A2B (its source:
                      ``B2C.dot(A2B)``), so X·Y is ``concat(Y, X)``
     inverse          ``pt.invert_transform(X)`` (``np.linalg.inv`` of the 4×4 matrix in 3.18.0,
                      not the rigid-motion formula)
     act              ``pt.transform(X, [p, 1])[:3]`` (homogeneous point; the 1 is appended)

Conventions: exponential coordinates are (ω₁, ω₂, ω₃, v₁, v₂, v₃)·θ, "the first 3 components
are related to rotation" (``left_jacobian_SE3`` docstring): tangent order ``phi_rho``; the SE(3)
left Jacobian is [[J, 0], [Q, J]] in that order (the same docstring, Barfoot and Furgale's Q),
our J_l. Quaternions are (w, x, y, z) ("Unit quaternion to represent rotation: (w, x, y, z)",
``quaternion_from_axis_angle``). Elements are 4×4 matrices. Euler angles (``euler_from_matrix``
docstring): "The first and last angle are normalized to [-pi, pi]. The middle angle is
normalized to either [0, pi] (proper Euler angles) or [-pi/2, pi/2] (Cardan / Tait-Bryan
angles)": ``euler_range`` ``principal``; at the lock "Step 6 - Handle gimbal locks ... gamma =
0.0" (its source), the third angle of the intrinsic sequence: ``euler_lock`` ``third_zero``.

Input checks that change nothing here: ``check_matrix``/``check_transform`` (called by default,
``strict_check=True``) raise for a matrix farther than 1e-6 from orthonormal, which no sampled
element is; they do not modify the matrix. ``check_quaternion`` (unit=True) normalises the
quaternion in ``q_prod_vector``, ``matrix_from_quaternion`` and
``compact_axis_angle_from_quaternion`` — part of what is measured.
``matrix_from_compact_axis_angle`` and ``quaternion_from_compact_axis_angle`` reduce the angle
to [0, π] (``norm_angle``) before use, so past π the quaternion returned is −Exp(φ), the other
sign (same rotation; the harness counts it as a sign flip).

dtypes: float64 only: every ``check_*`` function converts its input with
``np.asarray(..., dtype=np.float64)``.

Not offered: SO(3) compose, inverse, act, adjoint (pytransform3d has no functions for them
beyond numpy's ``@`` and ``.T``), S³ Jacobians and adjoint (those of SO(3)), SO(2), SE(2),
Sim(3); ⊕/⊖ (no functions); ``pq_slerp`` and ``dual_quaternion_sclerp`` (see EXPRESSIONS);
``quaternion_from_euler``/``euler_from_quaternion`` (quaternions; the catalogue's Euler ops are
matrices) and the deprecated per-sequence functions (``matrix_from_euler_xyz``,
``intrinsic_euler_xyz_from_active_matrix``, …: the same rotations, one mapping per op).
"""

from __future__ import annotations

from reference.euler import SEQUENCES
from verify.targets.libs import Adapter
from verify.targets.libs._expressions import Library

REQUIREMENT = "pytransform3d==3.18.0"
FILES = "envs/main/pytransform3d.txt"

ADAPTERS = [Adapter(
    "pytransform3d", __name__, "target", "pytransform3d", env="main",
    description="pytransform3d rotations/transformations: SO(3), S³ (wxyz), SE(3) with "
                "Jacobians and adjoint, float64, one point per call",
    homepage="https://dfki-ric.github.io/pytransform3d/")]

IMPORTS = "import pytransform3d.rotations as pr\nimport pytransform3d.transformations as pt"

# (group, op) -> the library calls on the input batches x0, x1 (x2), one point (row) at a time.
EXPRESSIONS: dict[tuple[str, str], str] = {
    ("SO3", "exp"): "[pr.matrix_from_compact_axis_angle(v) for v in x0]",
    ("SO3", "log"): "[pr.compact_axis_angle_from_matrix(m.reshape(3, 3)) for m in x0]",
    ("SO3", "jl"): "[pr.left_jacobian_SO3(v) for v in x0]",
    ("SO3", "jr"): "[pr.left_jacobian_SO3(-v) for v in x0]",
    ("SO3", "jl_inv"): "[pr.left_jacobian_SO3_inv(v) for v in x0]",
    ("SO3", "jr_inv"): "[pr.left_jacobian_SO3_inv(-v) for v in x0]",
    ("SO3", "to_quaternion"): "[pr.quaternion_from_matrix(m.reshape(3, 3)) for m in x0]",
    ("SO3", "from_quaternion"): "[pr.matrix_from_quaternion(q) for q in x0]",
    ("S3", "exp"): "[pr.quaternion_from_compact_axis_angle(v) for v in x0]",
    ("S3", "log"): "[pr.compact_axis_angle_from_quaternion(q) for q in x0]",
    ("S3", "compose"): "[pr.concatenate_quaternions(p, q) for p, q in zip(x0, x1)]",
    ("S3", "inverse"): "[pr.q_conj(q) for q in x0]",
    ("S3", "act"): "[pr.q_prod_vector(q, v) for q, v in zip(x0, x1)]",
    ("SE3", "exp"): "[pt.transform_from_exponential_coordinates(v) for v in x0]",
    ("SE3", "log"): "[pt.exponential_coordinates_from_transform(m.reshape(4, 4)) for m in x0]",
    ("SE3", "jl"): "[pt.left_jacobian_SE3(v) for v in x0]",
    ("SE3", "jr"): "[pt.left_jacobian_SE3(-v) for v in x0]",
    ("SE3", "jl_inv"): "[pt.left_jacobian_SE3_inv(v) for v in x0]",
    ("SE3", "jr_inv"): "[pt.left_jacobian_SE3_inv(-v) for v in x0]",
    ("SE3", "V"): "[pr.left_jacobian_SO3(v[:3]) for v in x0]",
    ("SE3", "V_inv"): "[pr.left_jacobian_SO3_inv(v[:3]) for v in x0]",
    ("SE3", "adjoint"): "[pt.adjoint_from_transform(m.reshape(4, 4)) for m in x0]",
    ("SE3", "compose"):
        "[pt.concat(b.reshape(4, 4), a.reshape(4, 4)) for a, b in zip(x0, x1)]",
    ("SE3", "inverse"): "[pt.invert_transform(m.reshape(4, 4)) for m in x0]",
    ("SE3", "act"):
        "[pt.transform(m.reshape(4, 4), np.append(p, 1.0))[:3] for m, p in zip(x0, x1)]",
    # Interpolation, x2 holding t. rotations/_slerp.py: matrix_slerp(start, end, t) is
    # "R_WA Exp(t ω_AB)" with ω_AB = Log(R_WA⁻¹ R_WB) (np.dot(start, matrix_power(start.T @ end,
    # t)), matrix_power through compact_axis_angle_from_matrix): our interpolate.
    ("SO3", "interpolate"):
        "[pr.matrix_slerp(a.reshape(3, 3), b.reshape(3, 3), t[0]) for a, b, t in zip(x0, x1, x2)]",
    # quaternion_slerp(start, end, t, shortest_path): the sine-ratio weights of the angle
    # between the two 4-vectors; shortest_path=True first replaces end by -end where that is
    # closer ("Resolve sign ambiguity ... to find the shortest path"): the shorter arc, our
    # interpolate; shortest_path=False (the default) keeps the arc as given: our slerp.
    ("S3", "interpolate"):
        "[pr.quaternion_slerp(p, q, t[0], shortest_path=True) for p, q, t in zip(x0, x1, x2)]",
    ("S3", "slerp"):
        "[pr.quaternion_slerp(p, q, t[0], shortest_path=False) for p, q, t in zip(x0, x1, x2)]",
    # transformations/_transform_operations.py: transform_sclerp(start, end, t) is
    # start · transform_power(invert_transform(start) · end, t), transform_power the
    # exponential coordinates scaled by t and mapped back: X·Exp(t·Log(X⁻¹Y)), our
    # interpolate (screw linear interpolation). Not offered: pq_slerp (rotation and position
    # apart), dual_quaternion_sclerp (dual quaternions, not our layout); pytransform3d has no
    # ⊕/⊖.
    ("SE3", "interpolate"):
        "[pt.transform_sclerp(a.reshape(4, 4), b.reshape(4, 4), t[0]) "
        "for a, b, t in zip(x0, x1, x2)]",
    # Axis–angle, x0 the axis, x1 the angle: the library's (x, y, z, angle) layout is the two
    # inputs concatenated (no arithmetic). check_axis_angle (norm_axis_angle) normalises the
    # axis and reduces the angle to [0, π]; the outputs are (u, θ) with θ ∈ [0, π], ours.
    ("SO3", "from_axis_angle"): "[pr.matrix_from_axis_angle(np.r_[u, a]) for u, a in zip(x0, x1)]",
    ("SO3", "to_axis_angle"): "[pr.axis_angle_from_matrix(m.reshape(3, 3)) for m in x0]",
    ("S3", "from_axis_angle"):
        "[pr.quaternion_from_axis_angle(np.r_[u, a]) for u, a in zip(x0, x1)]",
    ("S3", "to_axis_angle"): "[pr.axis_angle_from_quaternion(q) for q in x0]",
}
# Euler angles: the general functions with the sequence's axis indices, intrinsic.
for _seq in SEQUENCES:
    _axes = ", ".join(str("xyz".index(c)) for c in _seq)
    EXPRESSIONS[("SO3", f"from_euler_{_seq}")] = (
        f"[pr.matrix_from_euler(e, {_axes}, extrinsic=False) for e in x0]")
    EXPRESSIONS[("SO3", f"to_euler_{_seq}")] = (
        f"[pr.euler_from_matrix(m.reshape(3, 3), {_axes}, extrinsic=False) for m in x0]")

LIBRARY = Library(
    ADAPTERS[0], REQUIREMENT, FILES, IMPORTS, EXPRESSIONS,
    # phi_rho: (omega, v) theta; wxyz: (w, x, y, z); 4x4 matrices; every check_* converts to
    # float64. Euler angles: euler_from_matrix's "normalized to [-pi, pi] ... [0, pi] ...
    # [-pi/2, pi/2]" and "gamma = 0.0" at the lock. See the docstring.
    convention_fields={"tangent_order": "phi_rho", "quaternion_order": "wxyz",
                       "rotation_form": "matrix", "euler_range": "principal",
                       "euler_lock": "third_zero"})
target, snippet, _convention = LIBRARY.target, LIBRARY.snippet, LIBRARY.convention
