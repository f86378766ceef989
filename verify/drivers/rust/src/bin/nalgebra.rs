//! lieverify driver for nalgebra's rotations and rigid motions, f32 and f64.
//!
//! Each op calls nalgebra the way a user would and only copies entries between our flat
//! row-major arrays and nalgebra's (column-major) types:
//! - SO(2): `Rotation2::new(θ)`, `Rotation2::angle()` (atan2(R10, R00)), products, inverse, act.
//! - SE(2): `IsometryMatrix2` (Rotation2 + Translation2) from the 3×3 matrix: compose, inverse,
//!   act; `to_homogeneous()` back.
//! - SO(3): `Rotation3::from_scaled_axis` (exp) and `scaled_axis` (log), products, inverse
//!   (transpose), act; `UnitQuaternion::from_rotation_matrix` (to_quaternion) and
//!   `UnitQuaternion::to_rotation_matrix` (from_quaternion).
//! - S³: `UnitQuaternion::from_scaled_axis` (exp: the exponential of the half-angle pure
//!   quaternion, which is how nalgebra computes it) and `scaled_axis` (log: 2 atan2(|v|, |w|)
//!   along ±v, the w ≥ 0 representative; `UnitQuaternion::ln` returns the same vector), products,
//!   inverse, act.
//! - SE(3): `Isometry3` (UnitQuaternion + Translation3, rotation_form = quaternion): compose,
//!   inverse, act. Sim(3): `Similarity3` ([sR t; 0 1], element [q, t, s]): compose, inverse, act.
//! Quaternions cross as nalgebra stores them: (x, y, z, w).

use lvwp::{main_for, Op, PointFn, Target, NALGEBRA};
use nalgebra::{
    Isometry3, IsometryMatrix2, Matrix2, Matrix3, Point2, Point3, Quaternion, RealField, Rotation2,
    Rotation3, Similarity3, Translation2, Translation3, UnitQuaternion, Vector3,
};

type R = Result<(), String>;

trait F: RealField + Copy {}
impl F for f32 {}
impl F for f64 {}

fn put3<T: F>(m: &Matrix3<T>, out: &mut [T]) {
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = m[(i, j)];
        }
    }
}

fn v3<T: F>(x: &[T]) -> Vector3<T> {
    Vector3::new(x[0], x[1], x[2])
}

fn p3<T: F>(x: &[T]) -> Point3<T> {
    Point3::new(x[0], x[1], x[2])
}

fn put_p3<T: F>(p: &Point3<T>, out: &mut [T]) {
    out[..3].copy_from_slice(&[p.x, p.y, p.z]);
}

/// A unit quaternion from (x, y, z, w), as stored; not renormalised.
fn quat<T: F>(x: &[T]) -> UnitQuaternion<T> {
    UnitQuaternion::new_unchecked(Quaternion::new(x[3], x[0], x[1], x[2]))
}

fn put_quat<T: F>(q: &UnitQuaternion<T>, out: &mut [T]) {
    let c = &q.as_ref().coords;
    out[..4].copy_from_slice(&[c[0], c[1], c[2], c[3]]);
}

// --- SO(2): element 2×2 row-major ------------------------------------------------------------

fn rot2<T: F>(x: &[T]) -> Rotation2<T> {
    Rotation2::from_matrix_unchecked(Matrix2::new(x[0], x[1], x[2], x[3]))
}

fn put_rot2<T: F>(r: &Rotation2<T>, out: &mut [T]) {
    let m = r.matrix();
    out[..4].copy_from_slice(&[m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]]);
}

fn so2_exp<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_rot2(&Rotation2::new(a[0][0]), o);
    Ok(())
}
fn so2_log<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    o[0] = rot2(a[0]).angle();
    Ok(())
}
fn so2_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_rot2(&(rot2(a[0]) * rot2(a[1])), o);
    Ok(())
}
fn so2_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_rot2(&rot2(a[0]).inverse(), o);
    Ok(())
}
fn so2_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let p = rot2(a[0]) * Point2::new(a[1][0], a[1][1]);
    o[..2].copy_from_slice(&[p.x, p.y]);
    Ok(())
}

// --- SE(2): element 3×3 row-major ------------------------------------------------------------

fn iso2<T: F>(x: &[T]) -> IsometryMatrix2<T> {
    IsometryMatrix2::from_parts(
        Translation2::new(x[2], x[5]),
        Rotation2::from_matrix_unchecked(Matrix2::new(x[0], x[1], x[3], x[4])),
    )
}

fn put_iso2<T: F>(g: &IsometryMatrix2<T>, out: &mut [T]) {
    let m = g.to_homogeneous();
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = m[(i, j)];
        }
    }
}

fn se2_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_iso2(&(iso2(a[0]) * iso2(a[1])), o);
    Ok(())
}
fn se2_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_iso2(&iso2(a[0]).inverse(), o);
    Ok(())
}
fn se2_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let p = iso2(a[0]).transform_point(&Point2::new(a[1][0], a[1][1]));
    o[..2].copy_from_slice(&[p.x, p.y]);
    Ok(())
}

// --- SO(3): element 3×3 row-major ------------------------------------------------------------

fn rot3<T: F>(x: &[T]) -> Rotation3<T> {
    Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&x[..9]))
}

fn so3_exp<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(Rotation3::from_scaled_axis(v3(a[0])).matrix(), o);
    Ok(())
}
fn so3_log<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let v = rot3(a[0]).scaled_axis();
    o[..3].copy_from_slice(&[v.x, v.y, v.z]);
    Ok(())
}
fn so3_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3((rot3(a[0]) * rot3(a[1])).matrix(), o);
    Ok(())
}
fn so3_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(rot3(a[0]).inverse().matrix(), o);
    Ok(())
}
fn so3_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_p3(&(rot3(a[0]) * p3(a[1])), o);
    Ok(())
}
fn so3_to_quaternion<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&UnitQuaternion::from_rotation_matrix(&rot3(a[0])), o);
    Ok(())
}
fn so3_from_quaternion<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(quat(a[0]).to_rotation_matrix().matrix(), o);
    Ok(())
}

// --- S³: quaternion (x, y, z, w) -------------------------------------------------------------

fn s3_exp<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&UnitQuaternion::from_scaled_axis(v3(a[0])), o);
    Ok(())
}
fn s3_log<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let v = quat(a[0]).scaled_axis();
    o[..3].copy_from_slice(&[v.x, v.y, v.z]);
    Ok(())
}
fn s3_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&(quat(a[0]) * quat(a[1])), o);
    Ok(())
}
fn s3_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&quat(a[0]).inverse(), o);
    Ok(())
}
fn s3_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_p3(&(quat(a[0]) * p3(a[1])), o);
    Ok(())
}

// --- SE(3): element [q (x, y, z, w), t] ------------------------------------------------------

fn iso3<T: F>(x: &[T]) -> Isometry3<T> {
    Isometry3::from_parts(Translation3::new(x[4], x[5], x[6]), quat(x))
}

fn put_iso3<T: F>(g: &Isometry3<T>, out: &mut [T]) {
    put_quat(&g.rotation, out);
    let t = &g.translation.vector;
    out[4..7].copy_from_slice(&[t.x, t.y, t.z]);
}

fn se3_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_iso3(&(iso3(a[0]) * iso3(a[1])), o);
    Ok(())
}
fn se3_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_iso3(&iso3(a[0]).inverse(), o);
    Ok(())
}
fn se3_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_p3(&iso3(a[0]).transform_point(&p3(a[1])), o);
    Ok(())
}

// --- Sim(3): element [q (x, y, z, w), t, s], meaning [sR t; 0 1] ------------------------------

fn sim3<T: F>(x: &[T]) -> Similarity3<T> {
    Similarity3::from_parts(Translation3::new(x[4], x[5], x[6]), quat(x), x[7])
}

fn put_sim3<T: F>(g: &Similarity3<T>, out: &mut [T]) {
    put_quat(&g.isometry.rotation, out);
    let t = &g.isometry.translation.vector;
    out[4..7].copy_from_slice(&[t.x, t.y, t.z]);
    out[7] = g.scaling();
}

fn sim3_compose<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_sim3(&(sim3(a[0]) * sim3(a[1])), o);
    Ok(())
}
fn sim3_inverse<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_sim3(&sim3(a[0]).inverse(), o);
    Ok(())
}
fn sim3_act<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_p3(&sim3(a[0]).transform_point(&p3(a[1])), o);
    Ok(())
}

fn op(
    group: &'static str,
    name: &'static str,
    inputs: &'static [usize],
    output: usize,
    f64: PointFn<f64>,
    f32: PointFn<f32>,
) -> Op {
    Op {
        group,
        op: name,
        inputs,
        output,
        f64,
        f32: Some(f32),
    }
}

macro_rules! both {
    ($g:literal, $o:literal, $inputs:expr, $out:literal, $f:ident) => {
        op($g, $o, &$inputs, $out, $f::<f64>, $f::<f32>)
    };
}

fn main() {
    let ops = vec![
        both!("SO2", "exp", [1], 4, so2_exp),
        both!("SO2", "log", [4], 1, so2_log),
        both!("SO2", "compose", [4, 4], 4, so2_compose),
        both!("SO2", "inverse", [4], 4, so2_inverse),
        both!("SO2", "act", [4, 2], 2, so2_act),
        both!("SE2", "compose", [9, 9], 9, se2_compose),
        both!("SE2", "inverse", [9], 9, se2_inverse),
        both!("SE2", "act", [9, 2], 2, se2_act),
        both!("SO3", "exp", [3], 9, so3_exp),
        both!("SO3", "log", [9], 3, so3_log),
        both!("SO3", "compose", [9, 9], 9, so3_compose),
        both!("SO3", "inverse", [9], 9, so3_inverse),
        both!("SO3", "act", [9, 3], 3, so3_act),
        both!("SO3", "to_quaternion", [9], 4, so3_to_quaternion),
        both!("SO3", "from_quaternion", [4], 9, so3_from_quaternion),
        both!("S3", "exp", [3], 4, s3_exp),
        both!("S3", "log", [4], 3, s3_log),
        both!("S3", "compose", [4, 4], 4, s3_compose),
        both!("S3", "inverse", [4], 4, s3_inverse),
        both!("S3", "act", [4, 3], 3, s3_act),
        both!("SE3", "compose", [7, 7], 7, se3_compose),
        both!("SE3", "inverse", [7], 7, se3_inverse),
        both!("SE3", "act", [7, 3], 3, se3_act),
        both!("Sim3", "compose", [8, 8], 8, sim3_compose),
        both!("Sim3", "inverse", [8], 8, sim3_inverse),
        both!("Sim3", "act", [8, 3], 3, sim3_act),
    ];
    let target = Target {
        name: "nalgebra",
        version: NALGEBRA.rsplit(" and ").next().unwrap_or("").to_string(),
        description: "nalgebra 0.35.0, f32 and f64. SO(3): Rotation3::from_scaled_axis / \
            scaled_axis (exp / log), products, inverse, act, UnitQuaternion::\
            from_rotation_matrix / to_rotation_matrix; S3: UnitQuaternion::from_scaled_axis \
            (the exponential of the half-angle pure quaternion) / scaled_axis (= ln), products, \
            inverse, act; SO(2): Rotation2::new / angle; SE(2): IsometryMatrix2; SE(3): \
            Isometry3 [q, t]; Sim(3): Similarity3 [q, t, s] = [sR t; 0 1]. Quaternions as \
            stored, (x, y, z, w). Entries are only copied to and from nalgebra's types."
            .to_string(),
        convention: [
            ("tangent_order", "phi_rho"),
            ("quaternion_order", "xyzw"),
            ("sim3_matrix", "sR_t_1"),
            ("rotation_form", "quaternion"),
        ],
        dtypes: &["float64", "float32"],
        ops,
        crates: format!("nalgebra {}", NALGEBRA.rsplit(" and ").next().unwrap_or("")),
    };
    main_for(target);
}
