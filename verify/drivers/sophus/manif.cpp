// The manif driver (manif 0.0.5+de52f8b, header-only C++): SO(2), SE(2), SO(3) and SE(3) as a
// manif user writes them, served over the lieverify worker protocol (../eigen/protocol.hpp;
// verify/worker/PROTOCOL.md).
//
// Conventions exposed (the handshake declares them; the header lines are manif's):
//   - tangent_order rho_phi: SE(2) [x, y, θ] (impl/se2/SE2Tangent_base.h:110-115: hat() puts
//     angle() in the skew block, x(), y() in the last column; :386-402: x(), y(), angle() are
//     coeffs x, y, z), SE(3) [ρ; θ] (impl/se3/SE3Tangent_base.h:168-175: hat() puts coeffs
//     3..5 in the skew block, 0..2 in the last column; :327-348: lin() is head<3>, ang()
//     tail<3>).
//   - elements as matrices (rotation_form matrix), row-major as the harness sends them:
//     SO2/SO3 rotation(), SE2/SE3 transform() out; in, SO2(real, imag) and SE2(x, y, real,
//     imag) take the matrix entries as they are, SO3(Eigen::Quaternion(R)) and
//     SE3(t, Eigen::Quaternion(R)) (the latter is what SE3(Isometry3) does) convert R to
//     manif's storage, a unit quaternion: that conversion, and rotation() back, are measured.
//   - Jacobians as manif defines them (Solà et al., "A micro Lie theory"): rjac = J_r,
//     ljac = J_l, rjacinv, ljacinv; adj() = Ad(X). Both in the tangent order above.
//   - the manifold operations with manif's argument order mapped onto the catalogue's: our
//     rminus(Y, X) = Log(X⁻¹ Y) is manif's Y.rminus(X) (Y - X), lminus(Y, X) = Log(Y X⁻¹) its
//     Y.lminus(X) (impl/lie_group_base.h); interpolate is manif::interpolate, SLERP.
// manif's constructors check that a quaternion or complex number is normalised (MANIF_ASSERT,
// on unless NDEBUG / MANIF_NO_DEBUG): a manif::invalid_argument, so the call gets an error
// with manif's message and the driver keeps serving.
//
// Every kernel is one template, instantiated for float and double (manif::SO3f, SO3d, ...;
// manif's small-angle thresholds are Constants<T>::eps = 100 · machine epsilon).
//
// `driver --build-info` prints the compiler, flags and versions as JSON (the Makefile stores it
// beside the binary for the report).
#include <manif/SE2.h>
#include <manif/SE3.h>
#include <manif/SO2.h>
#include <manif/SO3.h>
#include <manif/algorithms/interpolation.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "protocol.hpp"

#ifndef LIEVERIFY_NAME
#define LIEVERIFY_NAME "manif"
#endif
#ifndef LIEVERIFY_FLAGS
#define LIEVERIFY_FLAGS "unknown"
#endif
#ifndef LIEVERIFY_MANIF_VERSION
#define LIEVERIFY_MANIF_VERSION "unknown"
#endif

namespace {

// Flat row-major arrays <-> Eigen types: entries copied.
template <class M, class T> M load(const T* p) {
    M m;
    for (int i = 0; i < M::RowsAtCompileTime; ++i)
        for (int j = 0; j < M::ColsAtCompileTime; ++j)
            m(i, j) = p[i * M::ColsAtCompileTime + j];
    return m;
}
template <class D> void store(const Eigen::MatrixBase<D>& e, typename D::Scalar* out) {
    const typename D::PlainObject m = e;
    for (int i = 0; i < m.rows(); ++i)
        for (int j = 0; j < m.cols(); ++j) out[i * m.cols() + j] = m(i, j);
}

// Elements from the row-major matrix, and back.
template <class T> manif::SO2<T> element(const T* p, manif::SO2<T>*) {
    return manif::SO2<T>(p[0], p[2]);  // real = R(0, 0), imag = R(1, 0)
}
template <class T> manif::SE2<T> element(const T* p, manif::SE2<T>*) {
    return manif::SE2<T>(p[2], p[5], p[0], p[3]);  // x, y, real, imag
}
template <class T> manif::SO3<T> element(const T* p, manif::SO3<T>*) {
    return manif::SO3<T>(Eigen::Quaternion<T>(load<Eigen::Matrix<T, 3, 3>>(p)));
}
template <class T> manif::SE3<T> element(const T* p, manif::SE3<T>*) {
    const Eigen::Matrix<T, 4, 4> X = load<Eigen::Matrix<T, 4, 4>>(p);
    const Eigen::Matrix<T, 3, 3> R = X.template topLeftCorner<3, 3>();
    return manif::SE3<T>(Eigen::Matrix<T, 3, 1>(X.template topRightCorner<3, 1>()),
                         Eigen::Quaternion<T>(R));  // as SE3(Isometry3) does
}
template <template <class> class G, class T> G<T> element(const T* p) {
    return element(p, static_cast<G<T>*>(nullptr));
}
template <class T> auto matrix(const manif::SO2<T>& X) { return X.rotation(); }
template <class T> auto matrix(const manif::SO3<T>& X) { return X.rotation(); }
template <class T> auto matrix(const manif::SE2<T>& X) { return X.transform(); }
template <class T> auto matrix(const manif::SE3<T>& X) { return X.transform(); }
template <template <class> class G, class T> typename G<T>::Tangent tangent(const T* p) {
    return typename G<T>::Tangent(load<typename G<T>::Tangent::DataType>(p));
}

// The kernels, one per op, each the manif call a user writes.
template <template <class> class G, class T> void exp_k(const T* const* in, T* out) {
    store(matrix(tangent<G>(in[0]).exp()), out);
}
template <template <class> class G, class T> void log_k(const T* const* in, T* out) {
    store(element<G>(in[0]).log().coeffs(), out);
}
template <template <class> class G, class T> void jr_k(const T* const* in, T* out) {
    store(tangent<G>(in[0]).rjac(), out);
}
template <template <class> class G, class T> void jl_k(const T* const* in, T* out) {
    store(tangent<G>(in[0]).ljac(), out);
}
template <template <class> class G, class T> void jr_inv_k(const T* const* in, T* out) {
    store(tangent<G>(in[0]).rjacinv(), out);
}
template <template <class> class G, class T> void jl_inv_k(const T* const* in, T* out) {
    store(tangent<G>(in[0]).ljacinv(), out);
}
template <template <class> class G, class T> void adjoint_k(const T* const* in, T* out) {
    store(element<G>(in[0]).adj(), out);
}
template <template <class> class G, class T> void compose_k(const T* const* in, T* out) {
    store(matrix(element<G>(in[0]).compose(element<G>(in[1]))), out);
}
template <template <class> class G, class T> void inverse_k(const T* const* in, T* out) {
    store(matrix(element<G>(in[0]).inverse()), out);
}
template <template <class> class G, class T> void act_k(const T* const* in, T* out) {
    store(element<G>(in[0]).act(load<typename G<T>::Vector>(in[1])), out);
}

// The manifold operations (lie_group_base.h): X.rplus(τ) = X.compose(τ.exp()) (what X + τ
// calls), X.lplus(τ) = τ.exp().compose(X); Y.rminus(X) = (X.inverse().compose(Y)).log() (what
// Y - X calls), which is the catalogue's rminus(Y, X) = Log(X⁻¹ Y), and Y.lminus(X) =
// Y.compose(X.inverse()).log() = Log(Y X⁻¹), the catalogue's lminus(Y, X).
template <template <class> class G, class T> void rplus_k(const T* const* in, T* out) {
    store(matrix(element<G>(in[0]).rplus(tangent<G>(in[1]))), out);
}
template <template <class> class G, class T> void lplus_k(const T* const* in, T* out) {
    store(matrix(element<G>(in[0]).lplus(tangent<G>(in[1]))), out);
}
template <template <class> class G, class T> void rminus_k(const T* const* in, T* out) {
    store(element<G>(in[0]).rminus(element<G>(in[1])).coeffs(), out);
}
template <template <class> class G, class T> void lminus_k(const T* const* in, T* out) {
    store(element<G>(in[0]).lminus(element<G>(in[1])).coeffs(), out);
}
// manif::interpolate(X, Y, t) (algorithms/interpolation.h; INTERP_METHOD::SLERP, the default)
// is interpolate_slerp: X.rplus(Y.rminus(X) * t) = X · Exp(t · Log(X⁻¹ Y)). It refuses t outside
// [0, 1] (MANIF_CHECK throws), so there the kernel evaluates that same expression itself.
template <template <class> class G, class T> void interpolate_k(const T* const* in, T* out) {
    const G<T> X = element<G>(in[0]), Y = element<G>(in[1]);
    const T t = in[2][0];
    store(matrix(t >= T(0) && t <= T(1) ? manif::interpolate(X, Y, t)
                                        : X.rplus(Y.rminus(X) * t)), out);
}

template <template <class> class G> constexpr int kDoF = G<double>::DoF;
template <template <class> class G> constexpr int kDim = G<double>::Dim;
template <template <class> class G> constexpr int kElem =  // entries of matrix(X)
    decltype(matrix(std::declval<G<double>>()))::SizeAtCompileTime;

#define LIEVERIFY_OP(G, name, inputs, output) \
    lvwp::Op{#G, #name, inputs, output, &name##_k<manif::G, double>, &name##_k<manif::G, float>}
#define LIEVERIFY_GROUP(G)                                                                \
    LIEVERIFY_OP(G, exp, {kDoF<manif::G>}, kElem<manif::G>),                              \
    LIEVERIFY_OP(G, log, {kElem<manif::G>}, kDoF<manif::G>),                              \
    LIEVERIFY_OP(G, jr, {kDoF<manif::G>}, kDoF<manif::G> * kDoF<manif::G>),               \
    LIEVERIFY_OP(G, jl, {kDoF<manif::G>}, kDoF<manif::G> * kDoF<manif::G>),               \
    LIEVERIFY_OP(G, jr_inv, {kDoF<manif::G>}, kDoF<manif::G> * kDoF<manif::G>),           \
    LIEVERIFY_OP(G, jl_inv, {kDoF<manif::G>}, kDoF<manif::G> * kDoF<manif::G>),           \
    LIEVERIFY_OP(G, adjoint, {kElem<manif::G>}, kDoF<manif::G> * kDoF<manif::G>),         \
    LIEVERIFY_OP(G, compose, (std::vector<int>{kElem<manif::G>, kElem<manif::G>}),        \
                 kElem<manif::G>),                                                        \
    LIEVERIFY_OP(G, inverse, {kElem<manif::G>}, kElem<manif::G>),                         \
    LIEVERIFY_OP(G, act, (std::vector<int>{kElem<manif::G>, kDim<manif::G>}), kDim<manif::G>), \
    LIEVERIFY_OP(G, rplus, (std::vector<int>{kElem<manif::G>, kDoF<manif::G>}),          \
                 kElem<manif::G>),                                                        \
    LIEVERIFY_OP(G, lplus, (std::vector<int>{kElem<manif::G>, kDoF<manif::G>}),          \
                 kElem<manif::G>),                                                        \
    LIEVERIFY_OP(G, rminus, (std::vector<int>{kElem<manif::G>, kElem<manif::G>}),        \
                 kDoF<manif::G>),                                                         \
    LIEVERIFY_OP(G, lminus, (std::vector<int>{kElem<manif::G>, kElem<manif::G>}),        \
                 kDoF<manif::G>),                                                         \
    LIEVERIFY_OP(G, interpolate,                                                          \
                 (std::vector<int>{kElem<manif::G>, kElem<manif::G>, 1}), kElem<manif::G>)

using lvwp::compiler;

std::string eigen_version() {
    return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
           "." + std::to_string(EIGEN_MINOR_VERSION);
}

lvwp::Target manif_target() {
    lvwp::Target t;
    t.name = LIEVERIFY_NAME;
    t.version = LIEVERIFY_MANIF_VERSION;
    t.tangent_order = "rho_phi";  // SE2 [x, y, theta], SE3 [rho; theta]
    t.description =
        std::string("manif ") + LIEVERIFY_MANIF_VERSION + " (C++, Eigen " + eigen_version() +
        ", " + compiler() + ", " + LIEVERIFY_FLAGS +
        "), float and double: SO2/SE2/SO3/SE3 Tangent(v).exp(), X.log(), rjac/ljac/rjacinv/"
        "ljacinv, adj(), compose, inverse, act, X.rplus(t), X.lplus(t), Y.rminus(X), "
        "Y.lminus(X), interpolate(X, Y, t) (SLERP; t outside [0, 1], which manif refuses, as "
        "its own X.rplus(Y.rminus(X) * t)); elements in as SO2(real, imag), SE2(x, y, "
        "real, imag), SO3(Quaternion(R)), SE3(t, Quaternion(R)), out as rotation()/"
        "transform(); tangents [rho, theta].";
    t.ops = {LIEVERIFY_GROUP(SO2), LIEVERIFY_GROUP(SE2), LIEVERIFY_GROUP(SO3),
             LIEVERIFY_GROUP(SE3)};
    t.worker = lvwp::Json::object();
    t.worker.add("language", lvwp::Json::of("c++"))
        .add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("manif", lvwp::Json::of(LIEVERIFY_MANIF_VERSION))
        .add("eigen", lvwp::Json::of(eigen_version()));
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    lvwp::Json info = lvwp::Json::object();
    info.add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("manif", lvwp::Json::of(LIEVERIFY_MANIF_VERSION))
        .add("eigen", lvwp::Json::of(eigen_version()));
    return lvwp::run(argc, argv, LIEVERIFY_NAME, info, manif_target);
}
