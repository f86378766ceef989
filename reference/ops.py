"""The operation catalogue: every group, every operation, its inputs and its output.

This is the contract between the reference, the harness, the test-vector files and every
target. Values cross it as flat float arrays: matrices row-major, vectors in the convention's
order (see ``reference.conventions``).

Kinds of value:

``tangent``     the group's tangent vector (dof numbers, in the convention's order)
``element``     a group element (its size depends on the group and the convention)
``point``       a point of the space the group acts on (2 or 3 numbers)
``quaternion``  a unit quaternion (4, in the convention's quaternion order)
``jacobian``    a dof×dof matrix (Jacobians and the adjoint), row-major
``block``       a 3×3 matrix (V and V⁻¹ of SE(3) and Sim(3)), row-major
``scalar``      one real number (the parameter t of interpolate and slerp)
``axis``        a rotation axis u (3 numbers; normalised exactly by the reference)
``angle``       a rotation angle θ in radians (one number, any sign and size)
``axis_angle``  [u, θ]: the unit axis and the angle of the principal Log, θ = ‖φ‖ ∈ [0, π]
                (4 numbers); at θ = 0 any unit axis is right (the reference gives eₓ), at θ = π
                both ±u
``euler``       Euler angles (α, β, γ) of one axis sequence, in the sequence's order
                (``reference.euler``: R = R_i(α) R_j(β) R_k(γ), intrinsic; 3 numbers)

The manifold operations (⊕/⊖ and interpolation) are defined by the group operations on the
exact inputs, without rounding in between: rplus(X, τ) = X · Exp(τ) (GTSAM's retract at its
default chart, manif's rplus, Sophus' ``X * Exp(τ)``), lplus(X, τ) = Exp(τ) · X, rminus(Y, X)
= Log(X⁻¹ · Y) (localCoordinates, manif's rminus ``Y - X``), lminus(Y, X) = Log(Y · X⁻¹), and
interpolate(X, Y, t) = X · Exp(t · Log(X⁻¹ · Y)) with the principal Log (for S³ the w ≥ 0
representative: the shortest arc, slerp with the sign flip). ``S3.slerp`` is Shoemake's slerp
of the quaternions as given, q₀ (q₀⁻¹ q₁)^t along the arc of angle Ω = ∠(q₀, q₁) ∈ [0, π]
(no sign flip: q₁ and −q₁ give the two arcs); undefined at q₁ = −q₀ exactly.

Euler angles: ``SO3.from_euler_<seq>`` and ``SO3.to_euler_<seq>`` for the 12 sequences of
``reference.euler`` (``zyx`` … ``zxz``). to_euler's value is the decomposition in the canonical
ranges (γ = 0 at the lock); a to_euler output is judged by the rotation it rebuilds, not angle
by angle (``verify.metrics``).
"""

from __future__ import annotations

from dataclasses import dataclass

from reference import euler
from reference.conventions import NOTE, Convention


@dataclass(frozen=True)
class Group:
    name: str
    dof: int
    space_dim: int
    matrix_dim: int | None  # None for S3, whose elements are quaternions
    description: str


GROUPS: dict[str, Group] = {
    g.name: g
    for g in (
        Group("SO2", 1, 2, 2, "planar rotations; tangent θ; element the 2×2 matrix"),
        Group("SE2", 3, 2, 3, "planar rigid motions; tangent [θ, ρ] or [ρ, θ]; element 3×3"),
        Group("SO3", 3, 3, 3, "rotations; tangent the rotation vector φ; element the 3×3 matrix"),
        Group("SE3", 6, 3, 4, "rigid motions; tangent [φ, ρ] or [ρ, φ]; element 4×4 or q, t"),
        Group("Sim3", 7, 3, 4, "similarities; tangent [φ, ρ, λ] or [ρ, φ, λ]; s = exp(λ)"),
        Group("S3", 3, 3, None, "unit quaternions; tangent the rotation vector φ (half angle)"),
    )
}


@dataclass(frozen=True)
class Op:
    group: str
    name: str
    inputs: tuple[str, ...]
    output: str
    definition: str


def _common(group: str) -> list[Op]:
    return [
        Op(group, "exp", ("tangent",), "element", "Exp(τ) = expm(τ^)"),
        Op(group, "log", ("element",), "tangent", "principal Log(X) = logm(X)^∨, ‖φ‖ ≤ π"),
        Op(group, "jl", ("tangent",), "jacobian", "left Jacobian Σ ad(τ)^n/(n+1)!"),
        Op(group, "jr", ("tangent",), "jacobian", "right Jacobian Σ (−ad(τ))^n/(n+1)!"),
        Op(group, "jl_inv", ("tangent",), "jacobian", "inverse of the left Jacobian"),
        Op(group, "jr_inv", ("tangent",), "jacobian", "inverse of the right Jacobian"),
        Op(group, "jl_inv_log", ("element",), "jacobian", "J_l⁻¹(Log X), at the principal Log"),
        Op(group, "jr_inv_log", ("element",), "jacobian", "J_r⁻¹(Log X), at the principal Log"),
        Op(group, "adjoint", ("element",), "jacobian", "Ad(X): Ad(X) τ = (X τ^ X⁻¹)^∨"),
        Op(group, "compose", ("element", "element"), "element", "X · Y"),
        Op(group, "inverse", ("element",), "element", "X⁻¹ by the group's inverse formula"),
        Op(group, "act", ("element", "point"), "point", "X · p"),
        Op(group, "rplus", ("element", "tangent"), "element", "X ⊕ τ = X · Exp(τ)"),
        Op(group, "lplus", ("element", "tangent"), "element", "τ ⊕ X = Exp(τ) · X"),
        Op(group, "rminus", ("element", "element"), "tangent", "Y ⊖ X = Log(X⁻¹ · Y)"),
        Op(group, "lminus", ("element", "element"), "tangent", "Y ⊖ X = Log(Y · X⁻¹), left"),
        Op(group, "interpolate", ("element", "element", "scalar"), "element",
           "X · Exp(t · Log(X⁻¹ · Y)), principal Log"),
    ]


OPS: dict[tuple[str, str], Op] = {}
for _g in GROUPS:
    for _op in _common(_g):
        OPS[(_g, _op.name)] = _op
for _op in (
    Op("S3", "slerp", ("element", "element", "scalar"), "element",
       "q₀ (q₀⁻¹ q₁)^t along the arc as given, no sign flip"),
    Op("SO3", "from_axis_angle", ("axis", "angle"), "element",
       "Exp(θ u/‖u‖): the rotation by θ about u"),
    Op("SO3", "to_axis_angle", ("element",), "axis_angle",
       "(u, θ) of the principal Log φ = θu, θ ∈ [0, π]"),
    Op("S3", "from_axis_angle", ("axis", "angle"), "element",
       "Exp(θ u/‖u‖) = (cos θ/2, sin θ/2 · u/‖u‖)"),
    Op("S3", "to_axis_angle", ("element",), "axis_angle",
       "(u, θ) of the principal Log (the w ≥ 0 representative), θ ∈ [0, π]"),
    Op("SO3", "to_quaternion", ("element",), "quaternion", "matrix → quaternion with w ≥ 0"),
    Op("SO3", "from_quaternion", ("quaternion",), "element", "quaternion → rotation matrix"),
    Op("SE3", "V", ("tangent",), "block", "V(φ) = J_l(φ), the matrix that multiplies ρ"),
    Op("SE3", "V_inv", ("tangent",), "block", "V(φ)⁻¹"),
    Op("Sim3", "V", ("tangent",), "block", "W(φ, λ): t = W ρ, in the convention's matrix form"),
    Op("Sim3", "V_inv", ("tangent",), "block", "W(φ, λ)⁻¹"),
):
    OPS[(_op.group, _op.name)] = _op
for _seq in euler.SEQUENCES:
    _a, _b, _c = _seq
    OPS[("SO3", f"from_euler_{_seq}")] = Op(
        "SO3", f"from_euler_{_seq}", ("euler",), "element",
        f"R_{_a}(α) R_{_b}(β) R_{_c}(γ): intrinsic {_a}-{_b}′-{_c}″ (extrinsic "
        f"{_seq[::-1]} with the angles reversed)")
    OPS[("SO3", f"to_euler_{_seq}")] = Op(
        "SO3", f"to_euler_{_seq}", ("element",), "euler",
        f"(α, β, γ) of R = R_{_a}(α) R_{_b}(β) R_{_c}(γ), canonical ranges, γ = 0 at the lock")
del _g, _op, _seq, _a, _b, _c


class UnknownOpError(KeyError):
    def __str__(self) -> str:  # KeyError quotes its argument; we want the message
        return str(self.args[0])


def group(name: str) -> Group:
    try:
        return GROUPS[name]
    except KeyError:
        raise UnknownOpError(
            f"unknown group {name!r}; known groups: {', '.join(GROUPS)}"
        ) from None


def op(group_name: str, op_name: str) -> Op:
    group(group_name)
    try:
        return OPS[(group_name, op_name)]
    except KeyError:
        names = ", ".join(o for g, o in OPS if g == group_name)
        raise UnknownOpError(
            f"unknown operation {op_name!r} for {group_name}; known: {names}"
        ) from None


def ops_of(group_name: str) -> list[Op]:
    group(group_name)
    return [o for (g, _), o in OPS.items() if g == group_name]


def size(group_name: str, kind: str, convention: Convention = NOTE) -> int:
    """Number of floats in one value of ``kind`` for ``group_name`` under ``convention``."""
    g = group(group_name)
    if kind == "tangent":
        return g.dof
    if kind == "point":
        return g.space_dim
    if kind == "quaternion":
        return 4
    if kind == "jacobian":
        return g.dof * g.dof
    if kind == "block":
        return 9
    if kind in ("scalar", "angle"):
        return 1
    if kind == "axis":
        return 3
    if kind == "axis_angle":
        return 4
    if kind == "euler":
        return 3
    if kind == "element":
        if g.name == "S3":
            return 4
        if g.name in ("SE3", "Sim3") and convention.rotation_form == "quaternion":
            return 7 if g.name == "SE3" else 8
        assert g.matrix_dim is not None
        return g.matrix_dim * g.matrix_dim
    raise ValueError(f"unknown kind of value {kind!r}")


def input_sizes(group_name: str, op_name: str, convention: Convention = NOTE) -> list[int]:
    return [size(group_name, k, convention) for k in op(group_name, op_name).inputs]


def output_size(group_name: str, op_name: str, convention: Convention = NOTE) -> int:
    return size(group_name, op(group_name, op_name).output, convention)
