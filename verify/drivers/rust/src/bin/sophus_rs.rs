//! lieverify driver for sophus_lie (the Rust Sophus, sophus-rs): SO(2), SE(2), SO(3), SE(3) and
//! the S³ operations its Rotation3 maps exactly, in f64 (the crate's only real scalar).
//!
//! Each op calls the crate the way a user would and only copies entries between our flat
//! row-major arrays and the crate's types:
//! - SO(2)/SE(2) elements arrive as matrices; sophus stores the unit complex (cos, sin) = the
//!   first column of R, so `Rotation2F64::from_params([R00, R10])` (R01, R11 are not read).
//! - SO(3) elements arrive as matrices: `Rotation3F64::try_from_mat(R)` (the crate's
//!   matrix → quaternion conversion, part of what is measured), results via `.matrix()`.
//! - SE(3) elements are the crate's own parameters [q (w, x, y, z), t] (rotation_form =
//!   quaternion): `Isometry3F64::from_rotation_and_translation(Rotation3F64::from_params(q), t)`
//!   and `.params()`.
//! - J_r(τ) is `left_jacobian(-τ)` and J_r⁻¹(τ) is `inv_left_jacobian(-τ)` (the crate offers the
//!   left ones only; negating τ is exact).
//! - S³: sophus' Rotation3 is SO(3) stored as a quaternion with w ≥ 0 (`from_params` flips the
//!   sign), so only what maps exactly is offered: log (the w ≥ 0 representative, as S³ Log
//!   defines), act and adjoint. exp, compose and inverse would return −q past π.
//! - interpolate(X, Y, t) is `X.interpolate(&Y, t)` (`lie_group.rs`: "self *
//!   Self::exp((self.inverse() * other).log().scaled(w))", the catalogue's X·Exp(t·Log(X⁻¹Y))).
//! - The group manifold (`lie_group/lie_group_manifold.rs`: "A ⊕ t := exp(t) * A",
//!   "A ⊖ B := log(inv(A) * B)"): `X.oplus(&τ)` is lplus(X, τ) = Exp(τ)·X, and `X.ominus(&Y)`
//!   is Log(X⁻¹Y), rminus(Y, X) (the receiver is the base point X, the second input). The two
//!   are not each other's inverse (⊕ multiplies on the left, ⊖ on the right); each is measured
//!   as the catalogue op it computes.
//! Where the crate refuses an input (try_from_mat returns None, or from_params' validity
//! assertion panics) that point's output is NaN, which the harness counts as a failure.

use lvwp::{main_for, Op, Target, NALGEBRA, SOPHUS_AUTODIFF, SOPHUS_LIE};
use sophus_autodiff::linalg::{MatF64, VecF64};
use sophus_lie::prelude::*;
use sophus_lie::{Isometry2F64, Isometry3F64, Rotation2F64, Rotation3F64};

type R = Result<(), String>;

fn put<const M: usize, const N: usize>(m: &MatF64<M, N>, out: &mut [f64]) {
    for i in 0..M {
        for j in 0..N {
            out[i * N + j] = m[(i, j)];
        }
    }
}

fn put_vec<const N: usize>(v: &VecF64<N>, out: &mut [f64]) {
    for i in 0..N {
        out[i] = v[i];
    }
}

fn vec<const N: usize>(x: &[f64]) -> VecF64<N> {
    VecF64::<N>::from_column_slice(&x[..N])
}

fn neg<const N: usize>(x: &[f64]) -> VecF64<N> {
    -vec::<N>(x)
}

// --- SO(2): element 2×2 row-major [c, -s; s, c] -------------------------------------------

fn so2(x: &[f64]) -> Rotation2F64 {
    Rotation2F64::from_params(VecF64::<2>::new(x[0], x[2]))
}

fn so2_exp(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation2F64::exp(vec::<1>(a[0])).matrix(), o);
    Ok(())
}
fn so2_log(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so2(a[0]).log(), o);
    Ok(())
}
fn so2_jl(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation2F64::left_jacobian(vec::<1>(a[0])), o);
    Ok(())
}
fn so2_jr(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation2F64::left_jacobian(neg::<1>(a[0])), o);
    Ok(())
}
fn so2_jl_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation2F64::inv_left_jacobian(vec::<1>(a[0])), o);
    Ok(())
}
fn so2_jr_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation2F64::inv_left_jacobian(neg::<1>(a[0])), o);
    Ok(())
}
fn so2_adjoint(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so2(a[0]).adj(), o);
    Ok(())
}
fn so2_compose(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so2(a[0]).group_mul(so2(a[1])).matrix(), o);
    Ok(())
}
fn so2_inverse(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so2(a[0]).inverse().matrix(), o);
    Ok(())
}
fn so2_act(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so2(a[0]).transform(vec::<2>(a[1])), o);
    Ok(())
}

fn so2_interpolate(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so2(a[0]).interpolate(&so2(a[1]), a[2][0]).matrix(), o);
    Ok(())
}
fn so2_lplus(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so2(a[0]).oplus(&vec::<1>(a[1])).matrix(), o);
    Ok(())
}
fn so2_rminus(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so2(a[1]).ominus(&so2(a[0])), o);
    Ok(())
}

// --- SE(2): tangent [θ, ρx, ρy]; element 3×3 row-major ---------------------------------------

fn se2(x: &[f64]) -> Isometry2F64 {
    Isometry2F64::from_rotation_and_translation(
        Rotation2F64::from_params(VecF64::<2>::new(x[0], x[3])),
        VecF64::<2>::new(x[2], x[5]),
    )
}

fn se2_exp(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry2F64::exp(vec::<3>(a[0])).matrix(), o);
    Ok(())
}
fn se2_log(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se2(a[0]).log(), o);
    Ok(())
}
fn se2_jl(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry2F64::left_jacobian(vec::<3>(a[0])), o);
    Ok(())
}
fn se2_jr(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry2F64::left_jacobian(neg::<3>(a[0])), o);
    Ok(())
}
fn se2_jl_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry2F64::inv_left_jacobian(vec::<3>(a[0])), o);
    Ok(())
}
fn se2_jr_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry2F64::inv_left_jacobian(neg::<3>(a[0])), o);
    Ok(())
}
fn se2_adjoint(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se2(a[0]).adj(), o);
    Ok(())
}
fn se2_compose(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se2(a[0]).group_mul(se2(a[1])).matrix(), o);
    Ok(())
}
fn se2_inverse(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se2(a[0]).inverse().matrix(), o);
    Ok(())
}
fn se2_act(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se2(a[0]).transform(vec::<2>(a[1])), o);
    Ok(())
}

fn se2_interpolate(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se2(a[0]).interpolate(&se2(a[1]), a[2][0]).matrix(), o);
    Ok(())
}
fn se2_lplus(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se2(a[0]).oplus(&vec::<3>(a[1])).matrix(), o);
    Ok(())
}
fn se2_rminus(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se2(a[1]).ominus(&se2(a[0])), o);
    Ok(())
}

// --- SO(3): element 3×3 row-major --------------------------------------------------------

fn so3(x: &[f64]) -> Result<Rotation3F64, String> {
    Rotation3F64::try_from_mat(MatF64::<3, 3>::from_row_slice(&x[..9]))
        .ok_or_else(|| "Rotation3F64::try_from_mat returned None".to_string())
}

fn so3_exp(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::exp(vec::<3>(a[0])).matrix(), o);
    Ok(())
}
fn so3_log(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so3(a[0])?.log(), o);
    Ok(())
}
fn so3_jl(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::left_jacobian(vec::<3>(a[0])), o);
    Ok(())
}
fn so3_jr(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::left_jacobian(neg::<3>(a[0])), o);
    Ok(())
}
fn so3_jl_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::inv_left_jacobian(vec::<3>(a[0])), o);
    Ok(())
}
fn so3_jr_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::inv_left_jacobian(neg::<3>(a[0])), o);
    Ok(())
}
fn so3_adjoint(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so3(a[0])?.adj(), o);
    Ok(())
}
fn so3_compose(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so3(a[0])?.group_mul(so3(a[1])?).matrix(), o);
    Ok(())
}
fn so3_inverse(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so3(a[0])?.inverse().matrix(), o);
    Ok(())
}
fn so3_act(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so3(a[0])?.transform(vec::<3>(a[1])), o);
    Ok(())
}
fn so3_to_quaternion(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(so3(a[0])?.params(), o);
    Ok(())
}
fn so3_from_quaternion(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::from_params(vec::<4>(a[0])).matrix(), o);
    Ok(())
}

fn so3_interpolate(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so3(a[0])?.interpolate(&so3(a[1])?, a[2][0]).matrix(), o);
    Ok(())
}
fn so3_lplus(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&so3(a[0])?.oplus(&vec::<3>(a[1])).matrix(), o);
    Ok(())
}
fn so3_rminus(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&so3(a[1])?.ominus(&so3(a[0])?), o);
    Ok(())
}

// --- S³: quaternion (w, x, y, z) -----------------------------------------------------------

fn s3_log(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&Rotation3F64::from_params(vec::<4>(a[0])).log(), o);
    Ok(())
}
fn s3_adjoint(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::from_params(vec::<4>(a[0])).adj(), o);
    Ok(())
}
fn s3_act(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(
        &Rotation3F64::from_params(vec::<4>(a[0])).transform(vec::<3>(a[1])),
        o,
    );
    Ok(())
}

// --- SE(3): tangent [φ, ρ]; element [q (w, x, y, z), t] -------------------------------------

fn se3(x: &[f64]) -> Isometry3F64 {
    Isometry3F64::from_rotation_and_translation(
        Rotation3F64::from_params(vec::<4>(x)),
        vec::<3>(&x[4..7]),
    )
}

fn se3_exp(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(Isometry3F64::exp(vec::<6>(a[0])).params(), o);
    Ok(())
}
fn se3_log(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se3(a[0]).log(), o);
    Ok(())
}
fn se3_jl(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry3F64::left_jacobian(vec::<6>(a[0])), o);
    Ok(())
}
fn se3_jr(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry3F64::left_jacobian(neg::<6>(a[0])), o);
    Ok(())
}
fn se3_jl_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry3F64::inv_left_jacobian(vec::<6>(a[0])), o);
    Ok(())
}
fn se3_jr_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Isometry3F64::inv_left_jacobian(neg::<6>(a[0])), o);
    Ok(())
}
fn se3_adjoint(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&se3(a[0]).adj(), o);
    Ok(())
}
fn se3_compose(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(se3(a[0]).group_mul(se3(a[1])).params(), o);
    Ok(())
}
fn se3_inverse(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(se3(a[0]).inverse().params(), o);
    Ok(())
}
fn se3_act(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se3(a[0]).transform(vec::<3>(a[1])), o);
    Ok(())
}
fn se3_v(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::mat_v(vec::<3>(a[0])), o);
    Ok(())
}
fn se3_v_inv(a: &[&[f64]], o: &mut [f64]) -> R {
    put(&Rotation3F64::mat_v_inverse(vec::<3>(a[0])), o);
    Ok(())
}

fn se3_interpolate(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(se3(a[0]).interpolate(&se3(a[1]), a[2][0]).params(), o);
    Ok(())
}
fn se3_lplus(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(se3(a[0]).oplus(&vec::<6>(a[1])).params(), o);
    Ok(())
}
fn se3_rminus(a: &[&[f64]], o: &mut [f64]) -> R {
    put_vec(&se3(a[1]).ominus(&se3(a[0])), o);
    Ok(())
}

macro_rules! op {
    ($g:literal, $o:literal, $inputs:expr, $out:literal, $f:ident) => {
        Op {
            group: $g,
            op: $o,
            inputs: &$inputs,
            output: $out,
            f64: $f,
            f32: None,
        }
    };
}

fn main() {
    let ops = vec![
        op!("SO2", "exp", [1], 4, so2_exp),
        op!("SO2", "log", [4], 1, so2_log),
        op!("SO2", "jl", [1], 1, so2_jl),
        op!("SO2", "jr", [1], 1, so2_jr),
        op!("SO2", "jl_inv", [1], 1, so2_jl_inv),
        op!("SO2", "jr_inv", [1], 1, so2_jr_inv),
        op!("SO2", "adjoint", [4], 1, so2_adjoint),
        op!("SO2", "compose", [4, 4], 4, so2_compose),
        op!("SO2", "inverse", [4], 4, so2_inverse),
        op!("SO2", "act", [4, 2], 2, so2_act),
        op!("SO2", "interpolate", [4, 4, 1], 4, so2_interpolate),
        op!("SO2", "lplus", [4, 1], 4, so2_lplus),
        op!("SO2", "rminus", [4, 4], 1, so2_rminus),
        op!("SE2", "exp", [3], 9, se2_exp),
        op!("SE2", "log", [9], 3, se2_log),
        op!("SE2", "jl", [3], 9, se2_jl),
        op!("SE2", "jr", [3], 9, se2_jr),
        op!("SE2", "jl_inv", [3], 9, se2_jl_inv),
        op!("SE2", "jr_inv", [3], 9, se2_jr_inv),
        op!("SE2", "adjoint", [9], 9, se2_adjoint),
        op!("SE2", "compose", [9, 9], 9, se2_compose),
        op!("SE2", "inverse", [9], 9, se2_inverse),
        op!("SE2", "act", [9, 2], 2, se2_act),
        op!("SE2", "interpolate", [9, 9, 1], 9, se2_interpolate),
        op!("SE2", "lplus", [9, 3], 9, se2_lplus),
        op!("SE2", "rminus", [9, 9], 3, se2_rminus),
        op!("SO3", "exp", [3], 9, so3_exp),
        op!("SO3", "log", [9], 3, so3_log),
        op!("SO3", "jl", [3], 9, so3_jl),
        op!("SO3", "jr", [3], 9, so3_jr),
        op!("SO3", "jl_inv", [3], 9, so3_jl_inv),
        op!("SO3", "jr_inv", [3], 9, so3_jr_inv),
        op!("SO3", "adjoint", [9], 9, so3_adjoint),
        op!("SO3", "compose", [9, 9], 9, so3_compose),
        op!("SO3", "inverse", [9], 9, so3_inverse),
        op!("SO3", "act", [9, 3], 3, so3_act),
        op!("SO3", "interpolate", [9, 9, 1], 9, so3_interpolate),
        op!("SO3", "lplus", [9, 3], 9, so3_lplus),
        op!("SO3", "rminus", [9, 9], 3, so3_rminus),
        op!("SO3", "to_quaternion", [9], 4, so3_to_quaternion),
        op!("SO3", "from_quaternion", [4], 9, so3_from_quaternion),
        op!("S3", "log", [4], 3, s3_log),
        op!("S3", "adjoint", [4], 9, s3_adjoint),
        op!("S3", "act", [4, 3], 3, s3_act),
        op!("SE3", "exp", [6], 7, se3_exp),
        op!("SE3", "log", [7], 6, se3_log),
        op!("SE3", "jl", [6], 36, se3_jl),
        op!("SE3", "jr", [6], 36, se3_jr),
        op!("SE3", "jl_inv", [6], 36, se3_jl_inv),
        op!("SE3", "jr_inv", [6], 36, se3_jr_inv),
        op!("SE3", "adjoint", [7], 36, se3_adjoint),
        op!("SE3", "compose", [7, 7], 7, se3_compose),
        op!("SE3", "inverse", [7], 7, se3_inverse),
        op!("SE3", "act", [7, 3], 3, se3_act),
        op!("SE3", "interpolate", [7, 7, 1], 7, se3_interpolate),
        op!("SE3", "lplus", [7, 6], 7, se3_lplus),
        op!("SE3", "rminus", [7, 7], 6, se3_rminus),
        op!("SE3", "V", [6], 9, se3_v),
        op!("SE3", "V_inv", [6], 9, se3_v_inv),
    ];
    let target = Target {
        name: "sophus-rs",
        version: SOPHUS_LIE.to_string(),
        description: "sophus_lie 0.15.0 (sophus-rs), f64 only (the crate's one real scalar). \
            SO(2)/SE(2) from the matrix's first column (Rotation2F64::from_params([R00, R10])); \
            SO(3) elements through Rotation3F64::try_from_mat (its matrix-to-quaternion \
            conversion is part of what is measured) and .matrix(); SE(3) elements are the \
            crate's parameters [q (w,x,y,z), t]; tangents [omega, upsilon]; J_r(t) = \
            left_jacobian(-t), J_r^-1(t) = inv_left_jacobian(-t); SE(3) V = \
            Rotation3F64::mat_v, V^-1 = mat_v_inverse; S3 log/act/adjoint through \
            Rotation3F64::from_params (w >= 0 representative); interpolate(X, Y, t) = \
            X.interpolate(&Y, t), lplus(X, t) = X.oplus(&t) (exp(t) * X), rminus(Y, X) = \
            X.ominus(&Y) (log(inv(X) * Y)). No Sim(3) in the crate. \
            A point the crate refuses (try_from_mat None, a panic) is NaN."
            .to_string(),
        convention: &[
            ("tangent_order", "phi_rho"),
            ("quaternion_order", "wxyz"),
            ("sim3_matrix", "R_t_sinv"),
            ("rotation_form", "quaternion"),
        ],
        dtypes: &["float64"],
        ops,
        crates: format!(
            "sophus_lie {} (sophus_autodiff {}, nalgebra {})",
            SOPHUS_LIE,
            SOPHUS_AUTODIFF,
            NALGEBRA.split(" and ").next().unwrap_or("")
        ),
    };
    main_for(target);
}
