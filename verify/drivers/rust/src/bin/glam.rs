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
//! sim3_matrix and rotation_form do not apply to the ops offered: the catalogue's defaults.

use glam::{DMat3, DQuat, DVec3, Mat3, Quat, Vec3};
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

fn main() {
    let ops = vec![
        both!("S3", "exp", [3], 4, s3_exp),
        both!("S3", "log", [4], 3, s3_log),
        both!("S3", "compose", [4, 4], 4, s3_compose),
        both!("S3", "inverse", [4], 4, s3_inverse),
        both!("S3", "act", [4, 3], 3, s3_act),
        both!("SO3", "to_quaternion", [9], 4, so3_to_quaternion),
        both!("SO3", "from_quaternion", [4], 9, so3_from_quaternion),
        both!("SO3", "compose", [9, 9], 9, so3_compose),
        both!("SO3", "inverse", [9], 9, so3_inverse),
        both!("SO3", "act", [9, 3], 3, so3_act),
    ];
    let target = Target {
        name: "glam",
        version: GLAM.to_string(),
        description: format!(
            "glam {GLAM}, f32 (Quat, Mat3: SSE2) and f64 (DQuat, DMat3: scalar). S3: \
             from_scaled_axis / to_scaled_axis (exp / log; the log takes no w >= 0 \
             representative), mul_quat, inverse, mul_vec3; SO(3): Quat::from_mat3 \
             (to_quaternion, w of either sign), Mat3::from_quat (from_quaternion), Mat3 mul_mat3 / \
             transpose / mul_vec3 (compose, inverse, act). \
             Quaternions as stored, (x, y, z, w); matrices cross as glam's columns. Entries \
             are only copied to and from glam's types."
        ),
        // Only quaternion_order applies to the ops offered (S3 and the SO(3) conversions); the
        // other fields are the catalogue's defaults.
        convention: [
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
