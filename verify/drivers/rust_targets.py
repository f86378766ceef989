"""The Rust drivers (``verify/drivers/rust``): one Cargo package, one binary per crate.

``sophus-rs`` serves sophus_lie 0.15.0 (the Rust Sophus) in f64, its only real scalar: SO(2),
SE(2), SO(3), SE(3) (exp, log, the left Jacobians and their inverses, J_r(τ) as J_l(−τ), adjoint,
compose, inverse, act, interpolate (``X.interpolate(&Y, t)``: ``lie_group.rs``'s "self *
Self::exp((self.inverse() * other).log().scaled(w))", the catalogue's), lplus (``X.oplus(&τ)``,
"A ⊕ t := exp(t) * A" in ``lie_group_manifold.rs``) and rminus (``X.ominus(&Y)``, "A ⊖ B :=
log(inv(A) * B)": rminus(Y, X), the receiver the base point), V and V⁻¹, quaternion conversions)
and the S³ operations its Rotation3 maps exactly (log, act, adjoint); the crate has no Sim(3).
Its ⊕ multiplies on the left and its ⊖ on the right, so they are not each other's inverse;
rplus and lminus have no call of their own. ``nalgebra`` serves nalgebra 0.35.0 in
f32 and f64: Rotation2/Rotation3/UnitQuaternion exp and log through ``from_scaled_axis`` and
``scaled_axis``, the quaternion conversions, products, inverses, actions, SO(2)/SO(3)/S³
interpolate (``slerp``: the shorter arc), S³ slerp (``Unit<Vector4>::slerp`` of the
quaternions' coordinates: the arc as given), SO(3)/S³ from_axis_angle (``from_axis_angle`` on
``Unit::new_unchecked`` of the axis) and to_axis_angle (``axis_angle()``, its documented
``None``, "the angle is zero", written [1, 0, 0, 0]), and Isometry2/3 and Similarity3 compose,
inverse and act, and Euler angles: SO3.from_euler_zyx / to_euler_zyx through
``Rotation3::from_euler_angles(roll, pitch, yaw)`` / ``euler_angles()`` (the angles reversed),
to_euler of the five other Tait–Bryan sequences through ``euler_angles_ordered`` of the reversed
axes with ``extrinsic = true`` (the angles reversed; at the lock α = 0 in both, so
``euler_lock = first_zero``; its proper sequences panic on an assertion and are not offered).
``glam`` serves glam 0.34.4 in f32 (``Quat``, ``Mat3``: its SSE2 code on x86_64)
and f64 (``DQuat``, ``DMat3``): the S³ exp and log through ``from_scaled_axis`` and
``to_scaled_axis``, ``mul_quat``, ``inverse``, ``mul_vec3``, interpolate (``slerp``, the
shorter arc), slerp (``slerp_long``, the arc as given) and from_axis_angle
(``Quat::from_axis_angle``), the SO(3) conversions ``Quat::from_mat3`` and ``Mat3::from_quat``,
``Mat3::from_axis_angle``, SO(3) compose, inverse and act on the matrices (``mul_mat3``,
``transpose``: the group's inverse formula, ``mul_vec3``), and ``Mat3::from_euler`` (all 12
sequences) / ``Mat3::to_euler`` (not xyx, yzy, zxz, where its β is in [−π, 0]) with the
intrinsic ``EulerRot`` of each sequence; glam has no matrix Exp or Log and no
rigid motions with an Exp, and its ``to_axis_angle`` takes no w ≥ 0 representative (θ up to
2π), so nothing else maps onto the catalogue.

Conventions, declared in each driver's handshake: sophus-rs uses tangents [ω, υ] (rotation first,
``phi_rho``), quaternions (w, x, y, z) and SE(3) elements as its parameters [q, t]
(``rotation_form = quaternion``); nalgebra uses quaternions as it stores them, (x, y, z, w), SE(3)
as [q, t] (Isometry3) and Sim(3) as [q, t, s] meaning [sR t; 0 1] (Similarity3); glam uses
quaternions as it stores them, (x, y, z, w) (``Quat::from_xyzw``, ``to_array``: "[x, y, z, w]"),
and its column-major matrices cross as their columns (``Mat3::from_cols``), so the flat arrays
stay row-major. glam's ``to_scaled_axis`` is 2 atan2(|v|, w) along v/|v| without taking the
w ≥ 0 representative (for w < 0 it returns the rotation vector of length in (π, 2π], the
principal one plus 2π along its axis: a valid Log the metrics flag ``OTHER_BRANCH``), and
``from_mat3`` returns w of either sign (compared with the closer of ±q, flagged ``SIGN_FLIP``);
there is no convention field for either, and neither is an error.

``build`` is what the binary baked in (rustc, profile, locked crate versions), read from
``verify/drivers/build/<name>.json`` that ``make drivers`` writes. ``snippet`` turns a worst input
into a Rust program that calls the crate exactly as the driver does and prints the output.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from verify.drivers import Driver, build_record

PACKAGE = "verify/drivers/rust"
CARGO = "cargo build --release --locked"

DESCRIPTIONS = {
    "sophus-rs": "sophus_lie 0.15.0 (sophus-rs), f64: SO(2), SE(2), SO(3), SE(3) with "
                 "interpolate, oplus (lplus), ominus (rminus), S3 log/act/adjoint; SO(3) "
                 "elements through Rotation3F64::try_from_mat",
    "nalgebra": "nalgebra 0.35.0, f32 and f64: Rotation2/Rotation3/UnitQuaternion "
                "from_scaled_axis / scaled_axis, quaternion conversions, slerp, "
                "from_axis_angle / axis_angle, Isometry2/Isometry3/Similarity3 compose, "
                "inverse, act; Euler angles from_euler_angles / euler_angles (zyx), "
                "euler_angles_ordered (the other Tait-Bryan sequences)",
    "glam": "glam 0.34.4, f32 (Quat, Mat3; SSE2) and f64 (DQuat, DMat3): S3 from_scaled_axis / "
            "to_scaled_axis, mul_quat, inverse, mul_vec3, slerp / slerp_long, from_axis_angle; "
            "Quat::from_mat3, Mat3::from_quat, Mat3::from_axis_angle; "
            "Mat3 mul_mat3 / transpose / mul_vec3; Mat3::from_euler / to_euler",
}

# What a cargo.toml for a reproducer depends on (the driver's pins).
_DEPENDENCIES = {
    "sophus-rs": ['sophus_lie = "=0.15.0"', 'sophus_autodiff = "=0.15.0"'],
    "nalgebra": ['nalgebra = "=0.35.0"'],
    "glam": ['glam = "=0.34.4"'],
}


def _build(name: str) -> dict:
    declared = {"language": "Rust", "package": PACKAGE, "cargo": CARGO,
                "make": f"make -C {PACKAGE}"}
    return build_record(name, declared, "rustc")


DRIVERS = [
    Driver(name, "Rust", name, description=description, build=_build(name))
    for name, description in DESCRIPTIONS.items()
]

# ----------------------------------------------------------------------------------------------
# Reproducers: the op as the driver calls it, on the exact input, printing the output row-major.

# Input declarations: how the driver turns an input array `{0}_in` into the crate's value.
_S_VEC = "let {0} = VecF64::<{n}>::from_column_slice(&{0}_in);"
_S_SO2 = "let {0} = Rotation2F64::from_params(VecF64::<2>::new({0}_in[0], {0}_in[2]));"
_S_SE2 = ("let {0} = Isometry2F64::from_rotation_and_translation(\n"
          "    Rotation2F64::from_params(VecF64::<2>::new({0}_in[0], {0}_in[3])),\n"
          "    VecF64::<2>::new({0}_in[2], {0}_in[5]),\n);")
_S_SO3 = ("let {0} = Rotation3F64::try_from_mat(MatF64::<3, 3>::from_row_slice(&{0}_in))\n"
          "    .expect(\"Rotation3F64::try_from_mat returned None\");")
_S_S3 = "let {0} = Rotation3F64::from_params(VecF64::<4>::from_column_slice(&{0}_in));"
_S_SE3 = ("let {0} = Isometry3F64::from_rotation_and_translation(\n"
          "    Rotation3F64::from_params(VecF64::<4>::from_column_slice(&{0}_in[..4])),\n"
          "    VecF64::<3>::from_column_slice(&{0}_in[4..7]),\n);  // [q (w, x, y, z), t]")

_S_TYPES = {"SO2": "Rotation2F64", "SE2": "Isometry2F64", "SO3": "Rotation3F64",
            "SE3": "Isometry3F64"}
_S_ELEMENT = {"SO2": _S_SO2, "SE2": _S_SE2, "SO3": _S_SO3, "SE3": _S_SE3}
_S_DOF = {"SO2": 1, "SE2": 3, "SO3": 3, "SE3": 6}
_S_POINT = {"SO2": 2, "SE2": 2, "SO3": 3, "SE3": 3}


def _sophus_ops() -> dict[tuple[str, str], tuple[list[tuple[str, str, int]], str]]:
    """(group, op) → ([(input name, declaration, size)], output expression)."""
    table = {}
    for g, ty in _S_TYPES.items():
        dof, pt, el = _S_DOF[g], _S_POINT[g], _S_ELEMENT[g]
        out_el = ".params()" if g == "SE3" else ".matrix()"
        tan = [("tau", _S_VEC, dof)]
        table[(g, "exp")] = (tan, f"{ty}::exp(tau){out_el}" + (".clone()" if g == "SE3" else ""))
        table[(g, "log")] = ([("x", el, 0)], "x.log()")
        table[(g, "jl")] = (tan, f"{ty}::left_jacobian(tau)")
        table[(g, "jr")] = (tan, f"{ty}::left_jacobian(-tau)  // J_r(tau) = J_l(-tau)")
        table[(g, "jl_inv")] = (tan, f"{ty}::inv_left_jacobian(tau)")
        table[(g, "jr_inv")] = (tan, f"{ty}::inv_left_jacobian(-tau)")
        table[(g, "adjoint")] = ([("x", el, 0)], "x.adj()")
        table[(g, "compose")] = ([("x", el, 0), ("y", el, 0)],
                                 f"x.group_mul(y){out_el}" + (".clone()" if g == "SE3" else ""))
        table[(g, "inverse")] = ([("x", el, 0)],
                                 f"x.inverse(){out_el}" + (".clone()" if g == "SE3" else ""))
        table[(g, "act")] = ([("x", el, 0), ("p", _S_VEC, pt)], "x.transform(p)")
        clone = ".clone()" if g == "SE3" else ""
        table[(g, "interpolate")] = (
            [("x", el, 0), ("y", el, 0), ("t", "let {0} = {0}_in[0];", 0)],
            f"x.interpolate(&y, t){out_el}{clone}  // X * exp(t * log(X^-1 * Y))")
        table[(g, "lplus")] = ([("x", el, 0), ("tau", _S_VEC, dof)],
                               f"x.oplus(&tau){out_el}{clone}  // exp(tau) * X")
        table[(g, "rminus")] = ([("y", el, 0), ("x", el, 0)],
                                "x.ominus(&y)  // log(X^-1 * Y): rminus(Y, X)")
    table[("SO3", "to_quaternion")] = ([("x", _S_SO3, 0)], "x.params().clone()  // (w, x, y, z)")
    table[("SO3", "from_quaternion")] = ([("q", _S_VEC, 4)],
                                         "Rotation3F64::from_params(q).matrix()")
    table[("S3", "log")] = ([("q", _S_S3, 0)], "q.log()")
    table[("S3", "adjoint")] = ([("q", _S_S3, 0)], "q.adj()")
    table[("S3", "act")] = ([("q", _S_S3, 0), ("p", _S_VEC, 3)], "q.transform(p)")
    phi = "VecF64::<3>::new(tau[0], tau[1], tau[2])"
    table[("SE3", "V")] = ([("tau", _S_VEC, 6)], f"Rotation3F64::mat_v({phi})")
    table[("SE3", "V_inv")] = ([("tau", _S_VEC, 6)], f"Rotation3F64::mat_v_inverse({phi})")
    return table


_N_VEC3 = "let {0} = Vector3::new({0}_in[0], {0}_in[1], {0}_in[2]);"
_N_PT3 = "let {0} = Point3::new({0}_in[0], {0}_in[1], {0}_in[2]);"
_N_PT2 = "let {0} = Point2::new({0}_in[0], {0}_in[1]);"
_N_ROT2 = "let {0} = Rotation2::from_matrix_unchecked(Matrix2::from_row_slice(&{0}_in));"
_N_ROT3 = "let {0} = Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&{0}_in));"
_N_QUAT = ("let {0} = UnitQuaternion::new_unchecked(\n"
           "    Quaternion::new({0}_in[3], {0}_in[0], {0}_in[1], {0}_in[2]));  // (x, y, z, w)")
_N_ISO2 = ("let {0} = IsometryMatrix2::from_parts(\n"
           "    Translation2::new({0}_in[2], {0}_in[5]),\n"
           "    Rotation2::from_matrix_unchecked(Matrix2::new({0}_in[0], {0}_in[1], {0}_in[3], "
           "{0}_in[4])),\n);")
_N_ISO3 = ("let {0} = Isometry3::from_parts(\n"
           "    Translation3::new({0}_in[4], {0}_in[5], {0}_in[6]),\n"
           "    UnitQuaternion::new_unchecked(Quaternion::new({0}_in[3], {0}_in[0], {0}_in[1], "
           "{0}_in[2])),\n);  // [q (x, y, z, w), t]")
_N_SIM3 = ("let {0} = Similarity3::from_parts(\n"
           "    Translation3::new({0}_in[4], {0}_in[5], {0}_in[6]),\n"
           "    UnitQuaternion::new_unchecked(Quaternion::new({0}_in[3], {0}_in[0], {0}_in[1], "
           "{0}_in[2])),\n    {0}_in[7],\n);  // [q (x, y, z, w), t, s]: [sR t; 0 1]")

_N_T = "let {0} = {0}_in[0];"
_N_UNIT = ("let {0} = Unit::new_unchecked(Vector3::new({0}_in[0], {0}_in[1], {0}_in[2]));"
           "  // as it comes")
# axis_angle(): None ("Returns None if the angle is zero") written as [1, 0, 0, 0]
_N_AXIS_ANGLE = ("match {0}.axis_angle() {{\n"
                 "    Some((u, theta)) => vec![u.x, u.y, u.z, theta],\n"
                 "    None => vec![1.0, 0.0, 0.0, 0.0],\n"
                 "}}")

_ISO_OUT = ("{{ let g = {0}; let (q, t) = (g.rotation.coords, g.translation.vector);\n"
            "    vec![q[0], q[1], q[2], q[3], t[0], t[1], t[2]] }}")
_SIM_OUT = ("{{ let g = {0}; let (q, t) = (g.isometry.rotation.coords, "
            "g.isometry.translation.vector);\n"
            "    vec![q[0], q[1], q[2], q[3], t[0], t[1], t[2], g.scaling()] }}")

_NALGEBRA_OPS: dict[tuple[str, str], tuple[list[tuple[str, str, int]], str]] = {
    ("SO2", "exp"): ([("theta", "let theta = theta_in[0];", 0)],
                     "row_major(Rotation2::new(theta).matrix())"),
    ("SO2", "log"): ([("r", _N_ROT2, 0)], "vec![r.angle()]"),
    ("SO2", "compose"): ([("a", _N_ROT2, 0), ("b", _N_ROT2, 0)], "row_major((a * b).matrix())"),
    ("SO2", "inverse"): ([("r", _N_ROT2, 0)], "row_major(r.inverse().matrix())"),
    ("SO2", "act"): ([("r", _N_ROT2, 0), ("p", _N_PT2, 0)], "row_major(&(r * p).coords)"),
    ("SO2", "interpolate"): ([("a", _N_ROT2, 0), ("b", _N_ROT2, 0), ("t", _N_T, 0)],
                             "row_major(a.slerp(&b, t).matrix())"),
    ("SE2", "compose"): ([("x", _N_ISO2, 0), ("y", _N_ISO2, 0)],
                         "row_major(&(x * y).to_homogeneous())"),
    ("SE2", "inverse"): ([("x", _N_ISO2, 0)], "row_major(&x.inverse().to_homogeneous())"),
    ("SE2", "act"): ([("x", _N_ISO2, 0), ("p", _N_PT2, 0)],
                     "row_major(&x.transform_point(&p).coords)"),
    ("SO3", "exp"): ([("phi", _N_VEC3, 0)],
                     "row_major(Rotation3::from_scaled_axis(phi).matrix())"),
    ("SO3", "log"): ([("r", _N_ROT3, 0)], "row_major(&r.scaled_axis())"),
    ("SO3", "compose"): ([("a", _N_ROT3, 0), ("b", _N_ROT3, 0)], "row_major((a * b).matrix())"),
    ("SO3", "inverse"): ([("r", _N_ROT3, 0)], "row_major(r.inverse().matrix())"),
    ("SO3", "act"): ([("r", _N_ROT3, 0), ("p", _N_PT3, 0)], "row_major(&(r * p).coords)"),
    ("SO3", "to_quaternion"): ([("r", _N_ROT3, 0)],
                               "row_major(&UnitQuaternion::from_rotation_matrix(&r).coords)"
                               "  // (x, y, z, w)"),
    ("SO3", "from_quaternion"): ([("q", _N_QUAT, 0)],
                                 "row_major(q.to_rotation_matrix().matrix())"),
    ("SO3", "interpolate"): ([("a", _N_ROT3, 0), ("b", _N_ROT3, 0), ("t", _N_T, 0)],
                             "row_major(a.slerp(&b, t).matrix())"),
    ("SO3", "from_axis_angle"): ([("axis", _N_UNIT, 0), ("angle", _N_T, 0)],
                                 "row_major(Rotation3::from_axis_angle(&axis, angle).matrix())"),
    ("SO3", "to_axis_angle"): ([("r", _N_ROT3, 0)], _N_AXIS_ANGLE.format("r")),
    ("S3", "exp"): ([("phi", _N_VEC3, 0)],
                    "row_major(&UnitQuaternion::from_scaled_axis(phi).coords)  // (x, y, z, w)"),
    ("S3", "interpolate"): ([("a", _N_QUAT, 0), ("b", _N_QUAT, 0), ("t", _N_T, 0)],
                            "row_major(&a.slerp(&b, t).coords)  // (x, y, z, w)"),
    ("S3", "slerp"): ([("a", _N_QUAT, 0), ("b", _N_QUAT, 0), ("t", _N_T, 0)],
                      "{ let v = Unit::new_unchecked(a.coords)"
                      ".slerp(&Unit::new_unchecked(b.coords), t);\n"
                      "    vec![v[0], v[1], v[2], v[3]] }  // Unit<Vector4>::slerp, (x, y, z, w)"),
    ("S3", "from_axis_angle"): ([("axis", _N_UNIT, 0), ("angle", _N_T, 0)],
                                "row_major(&UnitQuaternion::from_axis_angle(&axis, angle).coords)"
                                "  // (x, y, z, w)"),
    ("S3", "to_axis_angle"): ([("q", _N_QUAT, 0)], _N_AXIS_ANGLE.format("q")),
    ("S3", "log"): ([("q", _N_QUAT, 0)], "row_major(&q.scaled_axis())"),
    ("S3", "compose"): ([("a", _N_QUAT, 0), ("b", _N_QUAT, 0)], "row_major(&(a * b).coords)"),
    ("S3", "inverse"): ([("q", _N_QUAT, 0)], "row_major(&q.inverse().coords)"),
    ("S3", "act"): ([("q", _N_QUAT, 0), ("p", _N_PT3, 0)], "row_major(&(q * p).coords)"),
    ("SE3", "compose"): ([("x", _N_ISO3, 0), ("y", _N_ISO3, 0)], _ISO_OUT.format("x * y")),
    ("SE3", "inverse"): ([("x", _N_ISO3, 0)], _ISO_OUT.format("x.inverse()")),
    ("SE3", "act"): ([("x", _N_ISO3, 0), ("p", _N_PT3, 0)],
                     "row_major(&x.transform_point(&p).coords)"),
    ("Sim3", "compose"): ([("x", _N_SIM3, 0), ("y", _N_SIM3, 0)], _SIM_OUT.format("x * y")),
    ("Sim3", "inverse"): ([("x", _N_SIM3, 0)], _SIM_OUT.format("x.inverse()")),
    ("Sim3", "act"): ([("x", _N_SIM3, 0), ("p", _N_PT3, 0)],
                      "row_major(&x.transform_point(&p).coords)"),
}

_N_EULER = "let {0} = {0}_in;  // (alpha, beta, gamma)"


def _nalgebra_euler() -> dict[tuple[str, str], tuple[list[tuple[str, str, int]], str]]:
    """nalgebra's Euler angles as the driver calls them: ``from_euler_angles(roll, pitch,
    yaw)`` and ``euler_angles()`` for zyx (the angles reversed), ``euler_angles_ordered`` of the
    reversed axes with ``extrinsic = true`` (the angles reversed) for the other Tait–Bryan
    sequences."""
    from reference import euler

    table = {
        ("SO3", "from_euler_zyx"): ([("e", _N_EULER, 0)],
                                    "row_major(Rotation3::from_euler_angles(e[2], e[1], e[0])"
                                    ".matrix())  // (roll, pitch, yaw) = (gamma, beta, alpha)"),
        ("SO3", "to_euler_zyx"): ([("r", _N_ROT3, 0)],
                                  "{ let (roll, pitch, yaw) = r.euler_angles();\n"
                                  "    vec![yaw, pitch, roll] }  // (alpha, beta, gamma)"),
    }
    for name in ("xyz", "xzy", "yxz", "yzx", "zxy"):
        i, j, k = (euler.AXES.index(c) for c in name)
        table[("SO3", f"to_euler_{name}")] = (
            [("r", _N_ROT3, 0)],
            "{ let e = |k: usize| Unit::new_unchecked(Vector3::ith(k, 1.0));\n"
            f"    let (a, _observable) = r.euler_angles_ordered([e({k}), e({j}), e({i})], true);\n"
            "    vec![a[2], a[1], a[0]] }  // extrinsic (c, b, a) reversed: (alpha, beta, gamma)")
    return table


_NALGEBRA_OPS.update(_nalgebra_euler())

_G_QUAT = "let {0} = Q::from_xyzw({0}_in[0], {0}_in[1], {0}_in[2], {0}_in[3]);  // (x, y, z, w)"
_G_VEC3 = "let {0} = V::new({0}_in[0], {0}_in[1], {0}_in[2]);"
_G_MAT3 = ("let {0} = M::from_cols(  // the row-major input's columns\n"
           "    V::new({0}_in[0], {0}_in[3], {0}_in[6]),\n"
           "    V::new({0}_in[1], {0}_in[4], {0}_in[7]),\n"
           "    V::new({0}_in[2], {0}_in[5], {0}_in[8]),\n);")

_GLAM_OPS: dict[tuple[str, str], tuple[list[tuple[str, str, int]], str]] = {
    ("S3", "exp"): ([("phi", _G_VEC3, 0)],
                    "Q::from_scaled_axis(phi).to_array().to_vec()  // (x, y, z, w)"),
    ("S3", "log"): ([("q", _G_QUAT, 0)], "vec3(q.to_scaled_axis())"),
    ("S3", "compose"): ([("a", _G_QUAT, 0), ("b", _G_QUAT, 0)],
                        "a.mul_quat(b).to_array().to_vec()  // (x, y, z, w)"),
    ("S3", "inverse"): ([("q", _G_QUAT, 0)], "q.inverse().to_array().to_vec()  // (x, y, z, w)"),
    ("S3", "act"): ([("q", _G_QUAT, 0), ("p", _G_VEC3, 0)], "vec3(q.mul_vec3(p))"),
    ("S3", "interpolate"): ([("a", _G_QUAT, 0), ("b", _G_QUAT, 0), ("t", _N_T, 0)],
                            "a.slerp(b, t).to_array().to_vec()  // (x, y, z, w)"),
    ("S3", "slerp"): ([("a", _G_QUAT, 0), ("b", _G_QUAT, 0), ("t", _N_T, 0)],
                      "a.slerp_long(b, t).to_array().to_vec()  // (x, y, z, w)"),
    ("S3", "from_axis_angle"): ([("axis", _G_VEC3, 0), ("angle", _N_T, 0)],
                                "Q::from_axis_angle(axis, angle).to_array().to_vec()"
                                "  // (x, y, z, w)"),
    ("SO3", "from_axis_angle"): ([("axis", _G_VEC3, 0), ("angle", _N_T, 0)],
                                 "row_major(&M::from_axis_angle(axis, angle))"),
    ("SO3", "to_quaternion"): ([("r", _G_MAT3, 0)],
                               "Q::from_mat3(&r).to_array().to_vec()  // (x, y, z, w)"),
    ("SO3", "from_quaternion"): ([("q", _G_QUAT, 0)], "row_major(&M::from_quat(q))"),
    ("SO3", "compose"): ([("a", _G_MAT3, 0), ("b", _G_MAT3, 0)], "row_major(&a.mul_mat3(&b))"),
    ("SO3", "inverse"): ([("r", _G_MAT3, 0)], "row_major(&r.transpose())"),
    ("SO3", "act"): ([("r", _G_MAT3, 0), ("p", _G_VEC3, 0)], "vec3(r.mul_vec3(p))"),
}


def _glam_euler() -> dict[tuple[str, str], tuple[list[tuple[str, str, int]], str]]:
    """``Mat3::from_euler`` / ``Mat3::to_euler`` with the intrinsic ``EulerRot`` of each
    sequence (to_euler not for xyx, yzy, zxz: its β is in [−π, 0] there)."""
    from reference import euler

    table = {}
    for name in euler.SEQUENCES:
        rot = f"EulerRot::{name.upper()}"
        table[("SO3", f"from_euler_{name}")] = (
            [("e", _N_EULER, 0)], f"row_major(&M::from_euler({rot}, e[0], e[1], e[2]))")
        if name not in ("xyx", "yzy", "zxz"):
            table[("SO3", f"to_euler_{name}")] = (
                [("r", _G_MAT3, 0)], f"{{ let (a, b, c) = r.to_euler({rot});\n"
                "    vec![a, b, c] }  // (alpha, beta, gamma)")
    return table


_GLAM_OPS.update(_glam_euler())

_OPS = {"sophus-rs": _sophus_ops(), "nalgebra": _NALGEBRA_OPS, "glam": _GLAM_OPS}

_PRELUDE = {
    "sophus-rs": [
        "#![allow(unused_imports)]",
        "use sophus_autodiff::linalg::{MatF64, VecF64};",
        "use sophus_lie::prelude::*;",
        "use sophus_lie::{Isometry2F64, Isometry3F64, Rotation2F64, Rotation3F64};",
        "",
        "type T = f64;",
        "",
        "fn row_major<const R: usize, const C: usize>(m: &MatF64<R, C>) -> Vec<T> {",
        "    (0..R).flat_map(|i| (0..C).map(move |j| m[(i, j)])).collect()",
        "}",
    ],
    "nalgebra": [
        "#![allow(unused_imports)]",
        "use nalgebra::{",
        "    Isometry3, IsometryMatrix2, Matrix2, Matrix3, Point2, Point3, Quaternion, Rotation2,",
        "    Rotation3, SMatrix, Similarity3, Translation2, Translation3, Unit, UnitQuaternion,",
        "    Vector3,",
        "};",
        "",
        "type T = {ctype};",
        "",
        "fn row_major<const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> Vec<T> {",
        "    (0..R).flat_map(|i| (0..C).map(move |j| m[(i, j)])).collect()",
        "}",
    ],
    "glam": [
        "#![allow(unused_imports)]",
        "use glam::{{ctypes}};",
        "use glam::EulerRot;",
        "",
        "type T = {ctype};",
        "type Q = {Q};",
        "type M = {M};",
        "type V = {V};",
        "",
        "/// glam's matrices are column-major: entry (i, j) is column j's i-th component.",
        "fn row_major(m: &M) -> Vec<T> {",
        "    (0..3).flat_map(|i| (0..3).map(move |j| m.col(j)[i])).collect()",
        "}",
        "",
        "fn vec3(v: V) -> Vec<T> {",
        "    vec![v.x, v.y, v.z]",
        "}",
    ],
}

# glam's type names per dtype.
_GLAM_TYPES = {"float64": {"Q": "DQuat", "M": "DMat3", "V": "DVec3"},
               "float32": {"Q": "Quat", "M": "Mat3", "V": "Vec3"}}


def _literal(text: str, dtype: str) -> str:
    """A Rust expression for the exact value of the hex float ``text`` (Python's float.hex),
    by its bit pattern, with the hex float as a comment."""
    value = float.fromhex(text) if text not in ("inf", "-inf", "nan") else float(text)
    if dtype == "float64":
        bits = int(np.array(value, dtype="<f8").view("<u8"))
        return f"f64::from_bits(0x{bits:016x}) /* {value.hex()} */"
    single = np.float32(value)
    if not (math.isnan(value) or float(single) == value):
        raise ValueError(f"{text} is not a float32 value")
    bits = int(np.array(single, dtype="<f4").view("<u4"))
    return f"f32::from_bits(0x{bits:08x}) /* {value.hex()} */"


def ops_of(target_name: str) -> list[tuple[str, str]]:
    """The (group, op) pairs ``snippet`` can write for a Rust driver target."""
    if target_name not in _OPS:
        raise KeyError(f"{target_name!r} is not a Rust driver target (known: {', '.join(_OPS)})")
    return list(_OPS[target_name])


def snippet(target_name: str, group: str, op: str, dtype: str,
            inputs_hex: Sequence[Sequence[str]]) -> str:
    """Rust source (a ``main.rs``, its Cargo dependencies in the first comment lines)
    reproducing ``group.op`` of the Rust driver ``target_name`` on the exact input
    ``inputs_hex`` (one list of hex floats per input, as the runner's reproducers hold them);
    it prints the output's entries row-major, each in decimal (shortest round trip) and as
    bits."""
    table = _OPS.get(target_name)
    if table is None:
        raise KeyError(f"{target_name!r} is not a Rust driver target (known: {', '.join(_OPS)})")
    if (group, op) not in table:
        raise KeyError(f"the {target_name} driver does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected float64 or float32")
    if target_name == "sophus-rs" and dtype != "float64":
        raise ValueError("sophus-rs offers float64 only (sophus_lie has no f32 scalar)")
    names, expression = table[(group, op)]
    if len(inputs_hex) != len(names):
        raise ValueError(f"{group}.{op} takes {len(names)} input(s), got {len(inputs_hex)}")
    ctype = "f64" if dtype == "float64" else "f32"
    lines = [
        f"// {target_name}: {group}.{op} in {dtype}, as {PACKAGE} calls it.",
        "// Cargo.toml [dependencies]: " + ", ".join(_DEPENDENCIES[target_name]),
        "// cargo run --release",
    ]
    names_of = _GLAM_TYPES[dtype] if target_name == "glam" else {}
    for ln in _PRELUDE[target_name]:
        ln = ln.replace("{ctypes}", ", ".join(names_of.values())).replace("{ctype}", ctype)
        for alias, glam_name in names_of.items():
            ln = ln.replace("{" + alias + "}", glam_name)
        lines.append(ln)
    lines += ["", "fn main() {"]
    for (name, decl, size), values in zip(names, inputs_hex):
        items = ",\n        ".join(_literal(str(v), dtype) for v in values)
        lines.append(f"    let {name}_in: [T; {len(values)}] = [\n        {items},\n    ];")
        if size and size != len(values):
            raise ValueError(f"{group}.{op} input {name!r} has {len(values)} values, "
                             f"expected {size}")
        lines += ["    " + ln for ln in decl.format(name, n=size).splitlines()]
    code, _, comment = expression.partition("  //")
    if target_name == "sophus-rs":
        code = f"row_major(&{code})"
    comment = f"  //{comment}" if comment else ""
    first, *rest = code.splitlines()
    if not rest:
        lines.append(f"    let out: Vec<T> = {first};{comment}")
    else:
        lines.append(f"    let out: Vec<T> = {first}")
        lines += ["    " + ln for ln in rest[:-1]]
        lines.append(f"    {rest[-1]};{comment}")
    width = 18 if dtype == "float64" else 10
    lines += [
        "    for v in &out {",
        f'        println!("{{:?}}  {{:#0{width}x}}", v, v.to_bits());',
        "    }",
        "}",
        "",
    ]
    return "\n".join(lines)
