// The Eigen 3.4 driver: SO(3), S³ and SE(3) operations as an Eigen user writes them, served
// over the lieverify worker protocol (protocol.hpp; verify/worker/PROTOCOL.md).
//
// Conventions exposed (the handshake declares them): matrices row-major, as the harness sends
// them (copied into Eigen's column-major types by Map, entries only); quaternions in Eigen's
// storage order `coeffs()` = [x, y, z, w] (quaternion_order xyzw; the constructor
// Quaternion(w, x, y, z) is not used, so nothing is permuted); SE(3) elements as 4×4 matrices
// (Isometry3<T>::matrix()). Every kernel is one template, instantiated for float and double.
//
// Built three ways (Makefile): eigen-O2 (-O2), eigen-O3-fastmath (-O3 -ffast-math) and
// eigen-broken (-O2 -DLIEVERIFY_BROKEN), whose SO(3) Log divides by sin θ (see so3_log).
//
// `driver --build-info` prints the compiler, flags and Eigen version as JSON (the Makefile
// stores it beside the binary for the report).
#include <Eigen/Geometry>

#include <cstdio>
#include <cstring>
#include <string>

#include "protocol.hpp"

#ifndef LIEVERIFY_NAME
#define LIEVERIFY_NAME "eigen"
#endif
#ifndef LIEVERIFY_FLAGS
#define LIEVERIFY_FLAGS "unknown"
#endif

// Every kernel is flattened (all of Eigen's code it calls inlined into it), so that the code
// the compiler generates for one op does not depend on which other kernels share this file
// (an Eigen function called from several kernels may otherwise stay out of line in some and
// not in others, and under -ffast-math that changes the results); the reproducers
// (eigen_targets.snippet) declare their kernel the same way.
#define LIEVERIFY_KERNEL __attribute__((flatten))

namespace {

template <class T> using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T> using Vec4 = Eigen::Matrix<T, 4, 1>;
template <class T> using Mat3 = Eigen::Matrix<T, 3, 3>;
template <class T> using Mat3RowMajor = Eigen::Matrix<T, 3, 3, Eigen::RowMajor>;
template <class T> using Mat4RowMajor = Eigen::Matrix<T, 4, 4, Eigen::RowMajor>;

// Flat arrays <-> Eigen types: copies of entries, nothing else.
template <class T> Vec3<T> vec3(const T* p) { return Eigen::Map<const Vec3<T>>(p); }
template <class T> Mat3<T> mat3(const T* p) { return Eigen::Map<const Mat3RowMajor<T>>(p); }
template <class T> Eigen::Quaternion<T> quat(const T* p) {  // p = [x, y, z, w]
    Eigen::Quaternion<T> q;
    q.coeffs() = Eigen::Map<const Vec4<T>>(p);
    return q;
}
template <class T> Eigen::Transform<T, 3, Eigen::Isometry> isometry(const T* p) {
    Eigen::Transform<T, 3, Eigen::Isometry> X;
    X.matrix() = Eigen::Map<const Mat4RowMajor<T>>(p);
    return X;
}
template <class T> void put_vec3(const Vec3<T>& v, T* out) {
    Eigen::Map<Vec3<T>> o(out);
    o = v;
}
template <class T> void put_mat3(const Mat3<T>& m, T* out) {
    Eigen::Map<Mat3RowMajor<T>> o(out);
    o = m;
}
template <class T> void put_quat(const Eigen::Quaternion<T>& q, T* out) {  // [x, y, z, w]
    Eigen::Map<Vec4<T>> o(out);
    o = q.coeffs();
}
template <class T> void put_isometry(const Eigen::Transform<T, 3, Eigen::Isometry>& X, T* out) {
    Eigen::Map<Mat4RowMajor<T>> o(out);
    o = X.matrix();
}

// SO(3) Exp: AngleAxis needs (angle, unit axis); from the rotation vector φ that is
// (φ.norm(), φ.normalized()). normalized() returns φ itself when its squared norm is 0, so
// φ = 0 gives the identity with no special case. This arithmetic is part of what is measured.
template <class T> LIEVERIFY_KERNEL void so3_exp(const T* const* in, T* out) {
    Vec3<T> phi = vec3(in[0]);
    put_mat3<T>(Eigen::AngleAxis<T>(phi.norm(), phi.normalized()).toRotationMatrix(), out);
}

// SO(3) Log: AngleAxis(R) (Eigen goes through Quaternion(R), then 2·atan2(‖v‖, |w|)), and
// φ = angle · axis.
template <class T> LIEVERIFY_KERNEL void so3_log(const T* const* in, T* out) {
    Eigen::AngleAxis<T> aa(mat3(in[0]));
#ifndef LIEVERIFY_BROKEN
    put_vec3<T>(aa.angle() * aa.axis(), out);
#else
    // The deliberately broken variant: the textbook φ = θ / (2 sin θ) · (R − Rᵀ)^∨ with θ from
    // AngleAxis. R − Rᵀ vanishes like sin θ as θ → π, so its rounding error is amplified by
    // 1/sin θ: all accuracy is lost near π, while θ → 0 (θ / sin θ → 1) stays accurate.
    Mat3<T> R = mat3(in[0]);
    T theta = aa.angle();
    Vec3<T> w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    if (theta == T(0)) w.setZero();
    else w *= theta / (T(2) * std::sin(theta));
    put_vec3<T>(w, out);
#endif
}

// SO(3) → quaternion: Quaternion(R) (Shoemake's method). Eigen may return w < 0; the op is
// defined with w ≥ 0, so such a q is negated (sign flips only: q and −q are one rotation).
template <class T> LIEVERIFY_KERNEL void so3_to_quaternion(const T* const* in, T* out) {
    Eigen::Quaternion<T> q(mat3(in[0]));
    if (q.w() < T(0)) q.coeffs() = -q.coeffs();
    put_quat<T>(q, out);
}

template <class T> LIEVERIFY_KERNEL void so3_from_quaternion(const T* const* in, T* out) {
    put_mat3<T>(quat(in[0]).toRotationMatrix(), out);
}

template <class T> LIEVERIFY_KERNEL void so3_compose(const T* const* in, T* out) {
    put_mat3<T>(mat3(in[0]) * mat3(in[1]), out);
}

template <class T> LIEVERIFY_KERNEL void so3_inverse(const T* const* in, T* out) {
    put_mat3<T>(mat3(in[0]).transpose(), out);
}

template <class T> LIEVERIFY_KERNEL void so3_act(const T* const* in, T* out) {
    put_vec3<T>(mat3(in[0]) * vec3(in[1]), out);
}

// S³: Quaternion products; the inverse of a unit quaternion is its conjugate (Eigen's
// inverse() also divides by the squared norm; its documentation recommends conjugate() for
// normalised quaternions); q * v is Quaternion::_transformVector.
template <class T> LIEVERIFY_KERNEL void s3_compose(const T* const* in, T* out) {
    put_quat<T>(quat(in[0]) * quat(in[1]), out);
}

template <class T> LIEVERIFY_KERNEL void s3_inverse(const T* const* in, T* out) {
    put_quat<T>(quat(in[0]).conjugate(), out);
}

template <class T> LIEVERIFY_KERNEL void s3_act(const T* const* in, T* out) {
    put_vec3<T>(quat(in[0]) * vec3(in[1]), out);
}

// S³ interpolate: q0.slerp(t, q1) (Quaternion.h, QuaternionBase::slerp). Eigen negates q1's
// weight when q0·q1 < 0, so the result runs along the shorter arc: X · Exp(t · Log(X⁻¹ Y)) with
// the principal (w ≥ 0) Log, the catalogue's interpolate, not its slerp (the arc as given).
// Where |q0·q1| ≥ 1 − NumTraits<T>::epsilon() it takes the weights 1 − t, t (linear
// interpolation, not normalised), else sin((1 − t)Ω)/sin Ω, sin(tΩ)/sin Ω with Ω = acos|q0·q1|.
// Its documentation says t in [0; 1] but nothing checks it; the formula extrapolates outside.
template <class T> LIEVERIFY_KERNEL void s3_interpolate(const T* const* in, T* out) {
    put_quat<T>(quat(in[0]).slerp(in[2][0], quat(in[1])), out);
}

// Axis–angle. AngleAxis(angle, axis) takes "an axis which must be normalized" and stores it as
// given (AngleAxis.h); the sampler's axes are unit to rounding and go in as they are.
// toRotationMatrix() is Rodrigues' formula on them (SO3.from_axis_angle); Quaternion(aa) is
// (cos(angle/2), sin(angle/2) axis) (Quaternion.h, operator=(const AngleAxisType&):
// S3.from_axis_angle). AngleAxis(q) (operator=(const QuaternionBase&)) gives angle =
// 2 atan2(‖v‖, |w|) ∈ [0, π] ("the computed angle is in the [0,pi] range") and axis v/‖v‖
// negated when w < 0, the w ≥ 0 representative; ‖v‖ is norm(), stableNorm() below epsilon(),
// and at ‖v‖ = 0 it is (eₓ, 0) (S3.to_axis_angle). AngleAxis(R) is AngleAxis(Quaternion(R))
// (SO3.to_axis_angle). The output is [axis(), angle()].
template <class T> LIEVERIFY_KERNEL void so3_from_axis_angle(const T* const* in, T* out) {
    put_mat3<T>(Eigen::AngleAxis<T>(in[1][0], vec3(in[0])).toRotationMatrix(), out);
}

template <class T> LIEVERIFY_KERNEL void s3_from_axis_angle(const T* const* in, T* out) {
    put_quat<T>(Eigen::Quaternion<T>(Eigen::AngleAxis<T>(in[1][0], vec3(in[0]))), out);
}

template <class T> void put_axis_angle(const Eigen::AngleAxis<T>& aa, T* out) {
    put_vec3<T>(aa.axis(), out);
    out[3] = aa.angle();
}

template <class T> LIEVERIFY_KERNEL void so3_to_axis_angle(const T* const* in, T* out) {
    put_axis_angle<T>(Eigen::AngleAxis<T>(mat3(in[0])), out);
}

template <class T> LIEVERIFY_KERNEL void s3_to_axis_angle(const T* const* in, T* out) {
    put_axis_angle<T>(Eigen::AngleAxis<T>(quat(in[0])), out);
}

// SE(3) as Isometry3: product, inverse() (Isometry mode: transposed rotation), X * p.
template <class T> LIEVERIFY_KERNEL void se3_compose(const T* const* in, T* out) {
    put_isometry<T>(isometry(in[0]) * isometry(in[1]), out);
}

template <class T> LIEVERIFY_KERNEL void se3_inverse(const T* const* in, T* out) {
    put_isometry<T>(isometry(in[0]).inverse(), out);
}

template <class T> LIEVERIFY_KERNEL void se3_act(const T* const* in, T* out) {
    put_vec3<T>(isometry(in[0]) * vec3(in[1]), out);
}

// Euler angles. R.eulerAngles(a0, a1, a2) (EulerAngles.h) returns (α, β, γ) with "mat ==
// AngleAxisf(ea[0], Vector3f::UnitZ()) * AngleAxisf(ea[1], Vector3f::UnitX()) *
// AngleAxisf(ea[2], Vector3f::UnitZ())" for (2, 0, 2): R = R_a0(α) R_a1(β) R_a2(γ), the
// catalogue's intrinsic sequence a0 a1 a2 with the angles in its order (SO3.to_euler_<seq>),
// "in the ranges [0:pi]x[-pi:pi]x[-pi:pi]" (euler_range = first_in_0_pi). It has no lock
// branch: α = atan2 of two entries (R_jk, R_kk for Tait–Bryan, R_ji, R_ki for proper), folded
// into [0, π] by ±π, then γ from α; exactly at the lock those entries are ±0, so α is 0 or π
// by their signs: 0 where they are +0, as the sampler's exact lock has them (euler_lock =
// first_zero), π for atan2(+0, −0). from_euler is that documented product of AngleAxis
// (a Quaternion product, assigned to the matrix through toRotationMatrix()).
template <class T, int A0, int A1, int A2>
LIEVERIFY_KERNEL void so3_to_euler(const T* const* in, T* out) {
    put_vec3<T>(mat3(in[0]).eulerAngles(A0, A1, A2), out);
}

template <class T, int A0, int A1, int A2>
LIEVERIFY_KERNEL void so3_from_euler(const T* const* in, T* out) {
    Mat3<T> m;
    m = Eigen::AngleAxis<T>(in[0][0], Vec3<T>::Unit(A0)) *
        Eigen::AngleAxis<T>(in[0][1], Vec3<T>::Unit(A1)) *
        Eigen::AngleAxis<T>(in[0][2], Vec3<T>::Unit(A2));
    put_mat3<T>(m, out);
}

lvwp::Op op(const char* group, const char* name, std::vector<int> inputs, int output,
            lvwp::Kernel<double> f64, lvwp::Kernel<float> f32) {
    return lvwp::Op{group, name, std::move(inputs), output, f64, f32};
}

#define LIEVERIFY_OP(group, name, kernel, inputs, output) \
    op(group, name, inputs, output, &kernel<double>, &kernel<float>)

// SO3.from_euler_<seq> and to_euler_<seq> for the axes (a0, a1, a2) of <seq>.
#define LIEVERIFY_EULER(seq, a0, a1, a2)                                                   \
    op("SO3", "from_euler_" seq, {3}, 9, &so3_from_euler<double, a0, a1, a2>,            \
       &so3_from_euler<float, a0, a1, a2>),                                                 \
        op("SO3", "to_euler_" seq, {9}, 3, &so3_to_euler<double, a0, a1, a2>,            \
           &so3_to_euler<float, a0, a1, a2>)

using lvwp::compiler;

std::string eigen_version() {
    return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
           "." + std::to_string(EIGEN_MINOR_VERSION);
}

lvwp::Target eigen_target() {
    lvwp::Target t;
    t.name = LIEVERIFY_NAME;
    t.version = eigen_version();
    t.quaternion_order = "xyzw";  // Eigen's coeffs() order
    // eulerAngles: "The returned angles are in the ranges [0:pi]x[-pi:pi]x[-pi:pi]"
    // (EulerAngles.h); no lock branch: at the lock α = atan2(+0, +0) = 0 (π if an entry is −0).
    t.euler_range = "first_in_0_pi";
    t.euler_lock = "first_zero";
    t.description =
        std::string("Eigen ") + eigen_version() + " (" + compiler() + ", " + LIEVERIFY_FLAGS +
        "): SO3 exp = AngleAxis(phi.norm(), phi.normalized()).toRotationMatrix(), log = "
        "AngleAxis(R) -> angle()*axis() (the norm, normalisation and product are part of what "
        "is measured), to_quaternion = Quaternion(R) negated when w < 0, from_quaternion = "
        "toRotationMatrix(), compose/inverse/act = Matrix3 product/transpose/R*p; S3 Quaternion "
        "product, conjugate(), q*v, interpolate = q0.slerp(t, q1) (the shorter arc); SO3/S3 "
        "from_axis_angle = AngleAxis(angle, axis).toRotationMatrix() / Quaternion(AngleAxis(angle, "
        "axis)) (the axis as given), to_axis_angle = [axis(), angle()] of AngleAxis(R) / "
        "AngleAxis(q) (angle in [0, pi], the w >= 0 representative); SO3 to_euler_<seq> = "
        "R.eulerAngles(a0, a1, a2) (intrinsic, ranges [0:pi]x[-pi:pi]x[-pi:pi], no lock "
        "branch), from_euler_<seq> = AngleAxis(a, e_a0) * AngleAxis(b, e_a1) * AngleAxis(c, "
        "e_a2) assigned to a Matrix3 (eulerAngles' documented identity), all 12 sequences; SE3 "
        "Isometry3 product, inverse(), X*p. Quaternions xyzw "
        "(coeffs()), matrices row-major."
#ifdef LIEVERIFY_BROKEN
        " DELIBERATELY BROKEN: SO3 log = theta/(2 sin theta)*(R - R^T)^vee."
#endif
        ;
    t.ops = {
        LIEVERIFY_OP("SO3", "exp", so3_exp, {3}, 9),
        LIEVERIFY_OP("SO3", "log", so3_log, {9}, 3),
        LIEVERIFY_OP("SO3", "to_quaternion", so3_to_quaternion, {9}, 4),
        LIEVERIFY_OP("SO3", "from_quaternion", so3_from_quaternion, {4}, 9),
        LIEVERIFY_OP("SO3", "compose", so3_compose, (std::vector<int>{9, 9}), 9),
        LIEVERIFY_OP("SO3", "inverse", so3_inverse, {9}, 9),
        LIEVERIFY_OP("SO3", "act", so3_act, (std::vector<int>{9, 3}), 3),
        LIEVERIFY_OP("SO3", "from_axis_angle", so3_from_axis_angle, (std::vector<int>{3, 1}), 9),
        LIEVERIFY_OP("SO3", "to_axis_angle", so3_to_axis_angle, {9}, 4),
        LIEVERIFY_EULER("xyz", 0, 1, 2), LIEVERIFY_EULER("xzy", 0, 2, 1),
        LIEVERIFY_EULER("yxz", 1, 0, 2), LIEVERIFY_EULER("yzx", 1, 2, 0),
        LIEVERIFY_EULER("zxy", 2, 0, 1), LIEVERIFY_EULER("zyx", 2, 1, 0),
        LIEVERIFY_EULER("xyx", 0, 1, 0), LIEVERIFY_EULER("xzx", 0, 2, 0),
        LIEVERIFY_EULER("yxy", 1, 0, 1), LIEVERIFY_EULER("yzy", 1, 2, 1),
        LIEVERIFY_EULER("zxz", 2, 0, 2), LIEVERIFY_EULER("zyz", 2, 1, 2),
        LIEVERIFY_OP("S3", "compose", s3_compose, (std::vector<int>{4, 4}), 4),
        LIEVERIFY_OP("S3", "inverse", s3_inverse, {4}, 4),
        LIEVERIFY_OP("S3", "act", s3_act, (std::vector<int>{4, 3}), 3),
        LIEVERIFY_OP("S3", "interpolate", s3_interpolate, (std::vector<int>{4, 4, 1}), 4),
        LIEVERIFY_OP("S3", "from_axis_angle", s3_from_axis_angle, (std::vector<int>{3, 1}), 4),
        LIEVERIFY_OP("S3", "to_axis_angle", s3_to_axis_angle, {4}, 4),
        LIEVERIFY_OP("SE3", "compose", se3_compose, (std::vector<int>{16, 16}), 16),
        LIEVERIFY_OP("SE3", "inverse", se3_inverse, {16}, 16),
        LIEVERIFY_OP("SE3", "act", se3_act, (std::vector<int>{16, 3}), 3),
    };
    t.worker = lvwp::Json::object();
    t.worker.add("language", lvwp::Json::of("c++"))
        .add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("eigen", lvwp::Json::of(eigen_version()))
#ifdef LIEVERIFY_BROKEN
        .add("broken", lvwp::Json::of(true))
#endif
        ;
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    lvwp::Json info = lvwp::Json::object();
    info.add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("eigen", lvwp::Json::of(eigen_version()));
    return lvwp::run(argc, argv, LIEVERIFY_NAME, info, eigen_target);
}
