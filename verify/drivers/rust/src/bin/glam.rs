//! lieverify driver for glam's quaternions and 3×3 matrices: `Quat`/`Mat3` (f32) and
//! `DQuat`/`DMat3` (f64).
//!
//! Each op calls glam the way a user would and only copies entries between our flat arrays and
//! glam's types (no arithmetic here):
//! - S³: `from_scaled_axis` (exp: "rotates `v.length()` radians around `v.normalize()`",
//!   i.e. (cos(θ/2), sin(θ/2) u), the catalogue's half-angle tangent), `to_scaled_axis` (log:
//!   2 atan2(|v|, w) along v/|v|, with no w ≥ 0 representative taken, so for w < 0 the angle
//!   is in (π, 2π]; below |v| = 1e-8 it returns 0), `mul_quat` (the Hamilton product),
//!   `inverse` (the conjugate) and `mul_vec3` (act).
//! - SO(3): `Quat::from_mat3` (to_quaternion: DirectXMath's branch on the diagonal, with no
//!   sign normalisation of w) and `Mat3::from_quat` (from_quaternion); and on the matrices
//!   themselves `mul_mat3` (compose), `transpose` (inverse: the group's inverse formula;
//!   glam's `Mat3::inverse` is the general cofactor inverse, which is not offered) and
//!   `mul_vec3` (act). glam has no matrix Exp or Log (`Mat3::from_axis_angle` takes a unit axis
//!   and an angle, not a rotation vector), so SO(3) exp and log are not offered.
//! - Interpolation: `slerp` (S3.interpolate: it negates `end` when the dot is < 0, "the slerp
//!   path between `q` and `end` will be different from the path between `-q` and `end` ...
//!   slerp between `self` and `-end`", so the shorter arc) and `slerp_long` (S3.slerp: "while
//!   this method will take the longer arc", i.e. the arc as given, no negation). Both lerp and
//!   normalise where |dot| > 1 − EPSILON ("to avoid divide by zero"; for `slerp_long` that
//!   includes the nearly antipodal pairs), else sin((1 − s)Ω)/sin Ω, sin(sΩ)/sin Ω with Ω =
//!   `acos_approx(dot)` (f64: `acos` of the dot clamped to [−1, 1]; the f32 `Quat`: DirectXMath's
//!   7-degree minimax polynomial times √(1 − |dot|), and SSE2 sines). s is not clamped.
//! - Axis–angle: `Quat::from_axis_angle` (S3.from_axis_angle: (sin(θ/2) u, cos(θ/2))) and
//!   `Mat3::from_axis_angle` (SO3.from_axis_angle: Rodrigues' matrix), both documented for "a
//!   normalized rotation `axis`" and not normalising it: the sampler's axes, unit to rounding,
//!   go in as they are. `to_axis_angle` is not offered: its angle 2 atan2(|v|, w) takes w with
//!   its sign, so it is in (π, 2π] for w < 0 (no w ≥ 0 representative), and it returns (X, 0)
//!   below |v| = 1e-8.
//! - Euler angles (SO3.from_euler_<seq> / to_euler_<seq>: R = R_i(α) R_j(β) R_k(γ)):
//!   `Mat3::from_euler(EulerRot::<SEQ>, a, b, c)` and `Mat3::to_euler(EulerRot::<SEQ>)` with the
//!   intrinsic variants (euler.rs: "Intrinsic three-axis rotation XYZ", and its doc test
//!   `Mat3::from_euler(EulerRot::XYZ, i, j, k)` = `from_rotation_x(i) * from_rotation_y(j) *
//!   from_rotation_z(k)`); the extrinsic `…Ex` variants are the same ops with the angles
//!   reversed and are not offered a second time. On the matrices, as the element is one (not
//!   `Quat::to_euler`, which goes through `DMat3::from_quat`). to_euler (Shoemake, Graphics
//!   Gems IV): β = atan2(−R_ki, cy) with cy = √(R_ii² + R_ji²) ≥ 0 (Tait–Bryan) or atan2(sy,
//!   R_ii) (proper), α, γ by atan2, all three negated for the even-parity orders: Tait–Bryan β
//!   in [−π/2, π/2] and α, γ in [−π, π] (euler_range = principal); at cy (sy) ≤ 16·EPSILON it
//!   takes the lock branch, γ left at 0 (euler_lock = third_zero). For the even-parity proper
//!   orders XYX, YZY, ZXZ that negation puts β in [−π, 0], neither canonical range: their
//!   to_euler is not offered (from_euler is, for all 12).
//!
//! Quaternions cross as glam stores them (`from_xyzw` / `to_array`): (x, y, z, w). glam's
//! matrices are column-major (`from_cols`, `x_axis`, `y_axis`, `z_axis`): our row-major
//! element R is passed as its columns (R00, R10, R20), (R01, R11, R21), (R02, R12, R22) and read
//! back the same way. The f32 `Quat` is glam's SSE2 implementation (x86_64's baseline; the
//! driver is built for the default target CPU), `DQuat` is scalar.
//!
//! Where each convention comes from (glam 0.34.4's sources, as docs.rs shows them):
//! quaternion_order = xyzw: `Quat::to_array` "Converts `self` to `[x, y, z, w]`" and
//! `from_xyzw` (src/f32/sse2/quat.rs, src/f64/dquat.rs); the half-angle S³ tangent:
//! `from_scaled_axis` "rotates `v.length()` radians around `v.normalize()`" through
//! `from_axis_angle`'s `sin_cos(angle * 0.5)` (same files); column-major matrices: "A 3x3
//! column major matrix." (src/f32/mat3.rs, src/f64/dmat3.rs); the Hamilton product and the
//! active rotation: `mul_quat` and `Mat3::from_quat`'s formulas there. tangent_order,
//! sim3_matrix and rotation_form do not apply to the ops offered: the catalogue's defaults;
//! euler_range and euler_lock are the defaults too (principal, third_zero: see above).

use glam::{DMat3, DQuat, DVec3, EulerRot, Mat3, Quat, Vec3};
use lvwp::{main_for, Op, Target, GLAM};

type R = Result<(), String>;

/// The per-dtype glam types behind one set of generic point functions.
trait G: lvwp::Wire {
    type Q: Copy;
    type M: Copy;
    type V: Copy;
    fn quat(x: &[Self]) -> Self::Q;
    fn put_quat(q: Self::Q, out: &mut [Self]);
    fn vec3(x: &[Self]) -> Self::V;
    fn put_vec3(v: Self::V, out: &mut [Self]);
    fn mat3(x: &[Self]) -> Self::M;
    fn put_mat3(m: &Self::M, out: &mut [Self]);
    fn from_scaled_axis(v: Self::V) -> Self::Q;
    fn to_scaled_axis(q: Self::Q) -> Self::V;
    fn mul_quat(a: Self::Q, b: Self::Q) -> Self::Q;
    fn inverse(q: Self::Q) -> Self::Q;
    fn mul_vec3(q: Self::Q, p: Self::V) -> Self::V;
    fn from_mat3(m: &Self::M) -> Self::Q;
    fn mat3_from_quat(q: Self::Q) -> Self::M;
    fn mul_mat3(a: &Self::M, b: &Self::M) -> Self::M;
    fn transpose(m: &Self::M) -> Self::M;
    fn mat_mul_vec3(m: &Self::M, p: Self::V) -> Self::V;
    fn slerp(a: Self::Q, b: Self::Q, t: Self) -> Self::Q;
    fn slerp_long(a: Self::Q, b: Self::Q, t: Self) -> Self::Q;
    fn from_axis_angle(axis: Self::V, angle: Self) -> Self::Q;
    fn mat3_from_axis_angle(axis: Self::V, angle: Self) -> Self::M;
    fn mat3_from_euler(order: EulerRot, a: Self, b: Self, c: Self) -> Self::M;
    fn mat3_to_euler(m: &Self::M, order: EulerRot) -> (Self, Self, Self);
}

macro_rules! glam_types {
    ($t:ty, $q:ty, $m:ty, $v:ty) => {
        impl G for $t {
            type Q = $q;
            type M = $m;
            type V = $v;
            /// (x, y, z, w) as stored; not renormalised.
            fn quat(x: &[$t]) -> $q {
                <$q>::from_xyzw(x[0], x[1], x[2], x[3])
            }
            fn put_quat(q: $q, out: &mut [$t]) {
                out[..4].copy_from_slice(&q.to_array());
            }
            fn vec3(x: &[$t]) -> $v {
                <$v>::new(x[0], x[1], x[2])
            }
            fn put_vec3(v: $v, out: &mut [$t]) {
                out[..3].copy_from_slice(&[v.x, v.y, v.z]);
            }
            /// Row-major R → glam's columns.
            fn mat3(x: &[$t]) -> $m {
                <$m>::from_cols(
                    <$v>::new(x[0], x[3], x[6]),
                    <$v>::new(x[1], x[4], x[7]),
                    <$v>::new(x[2], x[5], x[8]),
                )
            }
            /// glam's columns → row-major R.
            fn put_mat3(m: &$m, out: &mut [$t]) {
                let cols = [m.x_axis, m.y_axis, m.z_axis];
                for i in 0..3 {
                    for j in 0..3 {
                        out[3 * i + j] = cols[j][i];
                    }
                }
            }
            fn from_scaled_axis(v: $v) -> $q {
                <$q>::from_scaled_axis(v)
            }
            fn to_scaled_axis(q: $q) -> $v {
                q.to_scaled_axis()
            }
            fn mul_quat(a: $q, b: $q) -> $q {
                a.mul_quat(b)
            }
            fn inverse(q: $q) -> $q {
                q.inverse()
            }
            fn mul_vec3(q: $q, p: $v) -> $v {
                q.mul_vec3(p)
            }
            fn from_mat3(m: &$m) -> $q {
                <$q>::from_mat3(m)
            }
            fn mat3_from_quat(q: $q) -> $m {
                <$m>::from_quat(q)
            }
            fn mul_mat3(a: &$m, b: &$m) -> $m {
                a.mul_mat3(b)
            }
            fn transpose(m: &$m) -> $m {
                m.transpose()
            }
            fn mat_mul_vec3(m: &$m, p: $v) -> $v {
                m.mul_vec3(p)
            }
            fn slerp(a: $q, b: $q, t: $t) -> $q {
                a.slerp(b, t)
            }
            fn slerp_long(a: $q, b: $q, t: $t) -> $q {
                a.slerp_long(b, t)
            }
            fn from_axis_angle(axis: $v, angle: $t) -> $q {
                <$q>::from_axis_angle(axis, angle)
            }
            fn mat3_from_axis_angle(axis: $v, angle: $t) -> $m {
                <$m>::from_axis_angle(axis, angle)
            }
            fn mat3_from_euler(order: EulerRot, a: $t, b: $t, c: $t) -> $m {
                <$m>::from_euler(order, a, b, c)
            }
            fn mat3_to_euler(m: &$m, order: EulerRot) -> ($t, $t, $t) {
                m.to_euler(order)
            }
        }
    };
}

glam_types!(f64, DQuat, DMat3, DVec3);
glam_types!(f32, Quat, Mat3, Vec3);

fn s3_exp<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::from_scaled_axis(T::vec3(a[0])), o);
    Ok(())
}
fn s3_log<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_vec3(T::to_scaled_axis(T::quat(a[0])), o);
    Ok(())
}
fn s3_compose<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::mul_quat(T::quat(a[0]), T::quat(a[1])), o);
    Ok(())
}
fn s3_inverse<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::inverse(T::quat(a[0])), o);
    Ok(())
}
fn s3_act<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_vec3(T::mul_vec3(T::quat(a[0]), T::vec3(a[1])), o);
    Ok(())
}
fn s3_interpolate<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::slerp(T::quat(a[0]), T::quat(a[1]), a[2][0]), o);
    Ok(())
}
fn s3_slerp<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::slerp_long(T::quat(a[0]), T::quat(a[1]), a[2][0]), o);
    Ok(())
}
fn s3_from_axis_angle<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::from_axis_angle(T::vec3(a[0]), a[1][0]), o);
    Ok(())
}
fn so3_from_axis_angle<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_mat3(&T::mat3_from_axis_angle(T::vec3(a[0]), a[1][0]), o);
    Ok(())
}
fn so3_to_quaternion<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_quat(T::from_mat3(&T::mat3(a[0])), o);
    Ok(())
}
fn so3_from_quaternion<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_mat3(&T::mat3_from_quat(T::quat(a[0])), o);
    Ok(())
}

fn so3_compose<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_mat3(&T::mul_mat3(&T::mat3(a[0]), &T::mat3(a[1])), o);
    Ok(())
}
fn so3_inverse<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_mat3(&T::transpose(&T::mat3(a[0])), o);
    Ok(())
}
fn so3_act<T: G>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_vec3(T::mat_mul_vec3(&T::mat3(a[0]), T::vec3(a[1])), o);
    Ok(())
}

/// The intrinsic `EulerRot` of each catalogue sequence, in the catalogue's order (xyz xzy yxz
/// yzx zxy zyx xyx xzx yxy yzy zxz zyz): "Intrinsic three-axis rotation XYZ", with
/// `Mat3::from_euler(EulerRot::XYZ, i, j, k)` = `from_rotation_x(i) * from_rotation_y(j) *
/// from_rotation_z(k)` (euler.rs, the `EulerRot` doc test): R_i(α) R_j(β) R_k(γ).
const ORDERS: [EulerRot; 12] = [
    EulerRot::XYZ,
    EulerRot::XZY,
    EulerRot::YXZ,
    EulerRot::YZX,
    EulerRot::ZXY,
    EulerRot::ZYX,
    EulerRot::XYX,
    EulerRot::XZX,
    EulerRot::YXY,
    EulerRot::YZY,
    EulerRot::ZXZ,
    EulerRot::ZYZ,
];

fn so3_from_euler<T: G, const S: usize>(a: &[&[T]], o: &mut [T]) -> R {
    T::put_mat3(&T::mat3_from_euler(ORDERS[S], a[0][0], a[0][1], a[0][2]), o);
    Ok(())
}
fn so3_to_euler<T: G, const S: usize>(a: &[&[T]], o: &mut [T]) -> R {
    let (x, y, z) = T::mat3_to_euler(&T::mat3(a[0]), ORDERS[S]);
    o[..3].copy_from_slice(&[x, y, z]);
    Ok(())
}

macro_rules! both {
    ($g:literal, $o:literal, $inputs:expr, $out:literal, $f:ident) => {
        Op {
            group: $g,
            op: $o,
            inputs: &$inputs,
            output: $out,
            f64: $f::<f64>,
            f32: Some($f::<f32>),
        }
    };
}

macro_rules! euler {
    ($name:literal, $s:literal) => {
        Op {
            group: "SO3",
            op: $name,
            inputs: &[3],
            output: 9,
            f64: so3_from_euler::<f64, $s>,
            f32: Some(so3_from_euler::<f32, $s>),
        }
    };
    ($name:literal, $s:literal, to) => {
        Op {
            group: "SO3",
            op: $name,
            inputs: &[9],
            output: 3,
            f64: so3_to_euler::<f64, $s>,
            f32: Some(so3_to_euler::<f32, $s>),
        }
    };
}

fn main() {
    let ops = vec![
        both!("S3", "exp", [3], 4, s3_exp),
        both!("S3", "log", [4], 3, s3_log),
        both!("S3", "compose", [4, 4], 4, s3_compose),
        both!("S3", "inverse", [4], 4, s3_inverse),
        both!("S3", "act", [4, 3], 3, s3_act),
        both!("S3", "interpolate", [4, 4, 1], 4, s3_interpolate),
        both!("S3", "slerp", [4, 4, 1], 4, s3_slerp),
        both!("S3", "from_axis_angle", [3, 1], 4, s3_from_axis_angle),
        both!("SO3", "from_axis_angle", [3, 1], 9, so3_from_axis_angle),
        both!("SO3", "to_quaternion", [9], 4, so3_to_quaternion),
        both!("SO3", "from_quaternion", [4], 9, so3_from_quaternion),
        both!("SO3", "compose", [9, 9], 9, so3_compose),
        both!("SO3", "inverse", [9], 9, so3_inverse),
        both!("SO3", "act", [9, 3], 3, so3_act),
        euler!("from_euler_xyz", 0),
        euler!("from_euler_xzy", 1),
        euler!("from_euler_yxz", 2),
        euler!("from_euler_yzx", 3),
        euler!("from_euler_zxy", 4),
        euler!("from_euler_zyx", 5),
        euler!("from_euler_xyx", 6),
        euler!("from_euler_xzx", 7),
        euler!("from_euler_yxy", 8),
        euler!("from_euler_yzy", 9),
        euler!("from_euler_zxz", 10),
        euler!("from_euler_zyz", 11),
        euler!("to_euler_xyz", 0, to),
        euler!("to_euler_xzy", 1, to),
        euler!("to_euler_yxz", 2, to),
        euler!("to_euler_yzx", 3, to),
        euler!("to_euler_zxy", 4, to),
        euler!("to_euler_zyx", 5, to),
        euler!("to_euler_xzx", 7, to),
        euler!("to_euler_yxy", 8, to),
        euler!("to_euler_zyz", 11, to),
        // to_euler_xyx, _yzy, _zxz are not offered: for those (even-parity) sequences glam
        // negates all three angles after β = atan2(√(·), R_ii) ∈ [0, π], so its β is in
        // [−π, 0], neither canonical range.
    ];
    let target = Target {
        name: "glam",
        version: GLAM.to_string(),
        description: format!(
            "glam {GLAM}, f32 (Quat, Mat3: SSE2) and f64 (DQuat, DMat3: scalar). S3: \
             from_scaled_axis / to_scaled_axis (exp / log; the log takes no w >= 0 \
             representative), mul_quat, inverse, mul_vec3; SO(3): Quat::from_mat3 \
             (to_quaternion, w of either sign), Mat3::from_quat (from_quaternion), Mat3 mul_mat3 / \
             transpose / mul_vec3 (compose, inverse, act); S3 interpolate = slerp (the \
             shorter arc), slerp = slerp_long (the arc as given), from_axis_angle = \
             Quat::from_axis_angle; SO(3) from_axis_angle = Mat3::from_axis_angle (the axis \
             passed as it comes); SO(3) from_euler_<seq> = Mat3::from_euler(EulerRot::<SEQ>, \
             a, b, c) (intrinsic, all 12), to_euler_<seq> = Mat3::to_euler(EulerRot::<SEQ>) \
             (not xyx, yzy, zxz: beta in [-pi, 0] there; gamma = 0 below cos beta = 16 eps). \
             Quaternions as stored, (x, y, z, w); matrices cross as glam's columns. Entries \
             are only copied to and from glam's types."
        ),
        // Only quaternion_order applies to the ops offered (S3 and the SO(3) conversions) with
        // a value of its own; the other fields are the catalogue's defaults, euler_range
        // (principal) and euler_lock (third_zero) included: what Mat3::to_euler gives.
        convention: &[
            ("tangent_order", "phi_rho"),
            ("quaternion_order", "xyzw"),
            ("sim3_matrix", "R_t_sinv"),
            ("rotation_form", "matrix"),
        ],
        dtypes: &["float64", "float32"],
        ops,
        crates: format!("glam {GLAM}"),
    };
    main_for(target);
}
