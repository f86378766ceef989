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
//! - Interpolation: `Rotation2::slerp` (SO2.interpolate: `self * UnitComplex::new(t · angle of
//!   other / self)`, the principal angle), `Rotation3::slerp` (SO3.interpolate: through
//!   `UnitQuaternion::from(R)` and back) and `UnitQuaternion::slerp` (S3.interpolate).
//!   `UnitQuaternion::try_slerp` negates `other` when `self · other < 0` (quaternion.rs), so
//!   the result runs along the shorter arc: the catalogue's interpolate, not its slerp; then
//!   `Unit<Vector4>::try_slerp` (base/interpolation.rs) returns `self` itself where the dot
//!   rounds to 1, else the weights sin((1 − t)Ω)/s, sin(tΩ)/s with Ω = acos(dot), s =
//!   √(1 − dot²), unnormalised. t is not clamped ("Should be between 0 and 1", unchecked).
//!   `slerp` panics ("ambiguous configuration") only where s ≤ EPSILON, which after the
//!   negation needs dot ≥ 0 with 1 − dot² ≤ EPSILON², i.e. not for unit inputs.
//! - S3.slerp (the arc as given): `Unit<Vector4>::slerp` of the two quaternions' coordinates,
//!   the unit-vector slerp `UnitQuaternion::try_slerp` calls after its negation; where its
//!   `try_slerp` gives `None` (s ≤ EPSILON: the dot rounds to −1) it returns `self` ("TODO: the
//!   result is wrong when self and rhs are collinear with opposite direction").
//! - Axis–angle: `Rotation3::from_axis_angle` and `UnitQuaternion::from_axis_angle` take a
//!   `&Unit<Vector3>` and do not normalise it; the sampler's axes are unit to rounding and go in
//!   through `Unit::new_unchecked` (`Unit::new_normalize` would round once more).
//!   `Rotation3::axis_angle` (axis from R − Rᵀ, `None` when its norm is ≤ EPSILON; angle
//!   acos((tr R − 1)/2)) and `UnitQuaternion::axis_angle` (axis ±v/‖v‖ with the sign of w, so
//!   the w ≥ 0 representative; angle 2 atan2(‖v‖, |w|) ∈ [0, π]; `None` when ‖v‖ = 0) give
//!   SO3/S3.to_axis_angle; their `None`, documented as "Returns `None` if the angle is zero", is
//!   written as [1, 0, 0, 0] (at θ = 0 any unit axis is right).
//! - Euler angles (SO3.from_euler_<seq> / to_euler_<seq>: R = R_i(α) R_j(β) R_k(γ)):
//!   `Rotation3::from_euler_angles(roll, pitch, yaw)` ("The primitive rotations are applied in
//!   order: 1 roll − 2 pitch − 3 yaw", R = Rz(yaw) Ry(pitch) Rx(roll)) is from_euler_zyx at
//!   (γ, β, α) and `euler_angles()` ("The angles are produced in the form (roll, pitch, yaw)")
//!   is to_euler_zyx written reversed; it takes pitch = −asin(R20) while |R20| < 1 and at
//!   |R20| ≥ 1 returns (atan2 of R01, R02, ±π/2, yaw = 0): the catalogue's α = 0 at the lock
//!   (euler_lock = first_zero), pitch in [−π/2, π/2], roll, yaw by atan2 (euler_range =
//!   principal). `euler_angles_ordered(seq, extrinsic)` (rotation_specialization.rs, Shuster
//!   and Markley) gives to_euler of the other Tait–Bryan sequences: called with the axes
//!   [e_k, e_j, e_i] and `extrinsic = true` (R = R_i(c) R_j(b) R_k(a)), its (a, b, c) written
//!   reversed; in that spelling its gimbal-lock branch ("angle1 is initialized to zero") also
//!   zeroes the catalogue's α, as `euler_angles` does, so one lock choice holds for the six
//!   (the intrinsic spelling zeroes γ instead, and shares the arithmetic). It declares the lock
//!   where β' = acos(·) is within 1e-6 of 0 or π, and ranges β to [−π/2, π/2] and the others
//!   to [−π, π] ("ensure all angles are within [-pi, pi]"). Its proper sequences are not
//!   offered: it asserts `n3.dot(n1) == 0` (the doc: "The Euler axes passed to seq must form an
//!   orthonormal basis"), so i-j-i panics. nalgebra has no from_euler for any other sequence.
//! Quaternions cross as nalgebra stores them: (x, y, z, w).

use lvwp::{main_for, Op, PointFn, Target, NALGEBRA};
use nalgebra::{
    Isometry3, IsometryMatrix2, Matrix2, Matrix3, Point2, Point3, Quaternion, RealField, Rotation2,
    Rotation3, Similarity3, Translation2, Translation3, Unit, UnitQuaternion, Vector3,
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

/// The sampler's axis as nalgebra's `Unit` as it comes (`Unit::new_unchecked`): the axes are
/// unit to rounding, and `Unit::new_normalize` would add a rounding of its own.
fn unit3<T: F>(x: &[T]) -> Unit<Vector3<T>> {
    Unit::new_unchecked(v3(x))
}

/// `axis_angle()`'s answer as [u, θ]. `None` is documented as "the angle is zero" ("Returns
/// `None` if the angle is zero", rotation_specialization.rs and quaternion.rs): written as
/// (eₓ, 0), where any unit axis is right.
fn put_axis_angle<T: F>(aa: Option<(Unit<Vector3<T>>, T)>, out: &mut [T]) {
    match aa {
        Some((u, theta)) => out[..4].copy_from_slice(&[u.x, u.y, u.z, theta]),
        None => out[..4].copy_from_slice(&[T::one(), T::zero(), T::zero(), T::zero()]),
    }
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
fn so2_interpolate<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_rot2(&rot2(a[0]).slerp(&rot2(a[1]), a[2][0]), o);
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
fn so3_interpolate<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(rot3(a[0]).slerp(&rot3(a[1]), a[2][0]).matrix(), o);
    Ok(())
}
fn so3_from_axis_angle<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(
        Rotation3::from_axis_angle(&unit3(a[0]), a[1][0]).matrix(),
        o,
    );
    Ok(())
}
fn so3_to_axis_angle<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_axis_angle(rot3(a[0]).axis_angle(), o);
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

// --- SO(3) Euler angles: R = R_i(α) R_j(β) R_k(γ) for the sequence ijk, angles (α, β, γ) -----

/// `Rotation3::from_euler_angles(roll, pitch, yaw)`: "The primitive rotations are applied in
/// order: 1 roll − 2 pitch − 3 yaw", i.e. R = Rz(yaw) Ry(pitch) Rx(roll) (its matrix in
/// rotation_specialization.rs): the catalogue's zyx at (yaw, pitch, roll), the angles reversed.
fn so3_from_euler_zyx<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put3(
        Rotation3::from_euler_angles(a[0][2], a[0][1], a[0][0]).matrix(),
        o,
    );
    Ok(())
}
/// `euler_angles()` → (roll, pitch, yaw), written (yaw, pitch, roll): pitch = −asin(R20) while
/// |R20| < 1, else the lock branch (atan2 of R01, R02 for roll, pitch = ±π/2, yaw = 0).
fn so3_to_euler_zyx<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let (roll, pitch, yaw) = rot3(a[0]).euler_angles();
    o[..3].copy_from_slice(&[yaw, pitch, roll]);
    Ok(())
}
/// `euler_angles_ordered([e_K, e_J, e_I], true)`: extrinsic rotations about e_K, e_J, e_I by
/// (a, b, c), i.e. R = R_I(c) R_J(b) R_K(a), the catalogue's I J K at (c, b, a): the angles
/// are written reversed. (The extrinsic spelling, as `euler_angles` is: its gimbal-lock branch
/// zeroes the angle of the first extrinsic axis, the catalogue's α, as `euler_angles` does.)
fn so3_to_euler_ordered<T: F, const I: usize, const J: usize, const K: usize>(
    a: &[&[T]],
    o: &mut [T],
) -> R {
    let e = |k: usize| Unit::new_unchecked(Vector3::ith(k, T::one()));
    let (angles, _observable) = rot3(a[0]).euler_angles_ordered([e(K), e(J), e(I)], true);
    o[..3].copy_from_slice(&[angles[2], angles[1], angles[0]]);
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
fn s3_interpolate<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&quat(a[0]).slerp(&quat(a[1]), a[2][0]), o);
    Ok(())
}
/// S³ slerp along the arc as given: `Unit<Vector4>::slerp` of the quaternions' coordinates
/// (base/interpolation.rs; what `UnitQuaternion::try_slerp` calls after its negation).
fn s3_slerp<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    let (p, q) = (quat(a[0]), quat(a[1]));
    let v = Unit::new_unchecked(p.coords).slerp(&Unit::new_unchecked(q.coords), a[2][0]);
    o[..4].copy_from_slice(&[v[0], v[1], v[2], v[3]]);
    Ok(())
}
fn s3_from_axis_angle<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_quat(&UnitQuaternion::from_axis_angle(&unit3(a[0]), a[1][0]), o);
    Ok(())
}
fn s3_to_axis_angle<T: F>(a: &[&[T]], o: &mut [T]) -> R {
    put_axis_angle(quat(a[0]).axis_angle(), o);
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

macro_rules! ordered {
    ($name:literal, $i:literal, $j:literal, $k:literal) => {
        op(
            "SO3",
            $name,
            &[9],
            3,
            so3_to_euler_ordered::<f64, $i, $j, $k>,
            so3_to_euler_ordered::<f32, $i, $j, $k>,
        )
    };
}

fn main() {
    let ops = vec![
        both!("SO2", "exp", [1], 4, so2_exp),
        both!("SO2", "log", [4], 1, so2_log),
        both!("SO2", "compose", [4, 4], 4, so2_compose),
        both!("SO2", "inverse", [4], 4, so2_inverse),
        both!("SO2", "act", [4, 2], 2, so2_act),
        both!("SO2", "interpolate", [4, 4, 1], 4, so2_interpolate),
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
        both!("SO3", "interpolate", [9, 9, 1], 9, so3_interpolate),
        both!("SO3", "from_axis_angle", [3, 1], 9, so3_from_axis_angle),
        both!("SO3", "to_axis_angle", [9], 4, so3_to_axis_angle),
        both!("SO3", "from_euler_zyx", [3], 9, so3_from_euler_zyx),
        both!("SO3", "to_euler_zyx", [9], 3, so3_to_euler_zyx),
        ordered!("to_euler_xyz", 0, 1, 2),
        ordered!("to_euler_xzy", 0, 2, 1),
        ordered!("to_euler_yxz", 1, 0, 2),
        ordered!("to_euler_yzx", 1, 2, 0),
        ordered!("to_euler_zxy", 2, 0, 1),
        both!("S3", "exp", [3], 4, s3_exp),
        both!("S3", "log", [4], 3, s3_log),
        both!("S3", "compose", [4, 4], 4, s3_compose),
        both!("S3", "inverse", [4], 4, s3_inverse),
        both!("S3", "act", [4, 3], 3, s3_act),
        both!("S3", "interpolate", [4, 4, 1], 4, s3_interpolate),
        both!("S3", "slerp", [4, 4, 1], 4, s3_slerp),
        both!("S3", "from_axis_angle", [3, 1], 4, s3_from_axis_angle),
        both!("S3", "to_axis_angle", [4], 4, s3_to_axis_angle),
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
            Isometry3 [q, t]; Sim(3): Similarity3 [q, t, s] = [sR t; 0 1]. Interpolate: \
            Rotation2/Rotation3/UnitQuaternion::slerp (the shorter arc, t not clamped); S3 \
            slerp: Unit<Vector4>::slerp of the coordinates (the arc as given). \
            from_axis_angle: Rotation3/UnitQuaternion::from_axis_angle(&Unit::new_unchecked(u), \
            angle); to_axis_angle: Rotation3/UnitQuaternion::axis_angle(), None (documented: \
            the angle is zero) written as [1, 0, 0, 0]. Euler angles: from_euler_zyx = \
            Rotation3::from_euler_angles(roll, pitch, yaw) at (gamma, beta, alpha), \
            to_euler_zyx = euler_angles() written (yaw, pitch, roll); to_euler of xyz, xzy, \
            yxz, yzx, zxy = euler_angles_ordered([e_k, e_j, e_i], true) reversed (the \
            extrinsic spelling); ranges principal, alpha = 0 at the lock. Quaternions as \
            stored, (x, y, z, w). Entries are only copied to and from nalgebra's types."
            .to_string(),
        convention: &[
            ("tangent_order", "phi_rho"),
            ("quaternion_order", "xyzw"),
            ("sim3_matrix", "sR_t_1"),
            ("rotation_form", "quaternion"),
            ("euler_lock", "first_zero"),
        ],
        dtypes: &["float64", "float32"],
        ops,
        crates: format!("nalgebra {}", NALGEBRA.rsplit(" and ").next().unwrap_or("")),
    };
    main_for(target);
}
