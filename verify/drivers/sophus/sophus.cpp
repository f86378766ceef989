// The Sophus 1.24.6 driver (sophus-cpp): SO(2), SE(2), SO(3), SE(3) and Sim(3) as a Sophus user
// writes them, served over the lieverify worker protocol (../eigen/protocol.hpp;
// verify/worker/PROTOCOL.md).
//
// Conventions exposed (the handshake declares them; the header lines are Sophus 1.24.6's):
//   - tangent_order rho_phi: SE(2) [a1, a2, θ] (se2.hpp:682-688: hat() puts a[2] in the
//     rotation block, head<2> in the translation column), SE(3) [υ, ω] (se3.hpp:237-253: log()
//     fills head<3> = V⁻¹ t and tail<3> = ω; se3.hpp:597-600: leftJacobian() reads head<3> as
//     υ, tail<3> as ω), Sim(3) [ν, ω, σ] (sim3.hpp:691-697: hat() puts head<3> in the
//     translation column, tail<4> through RxSO3::hat, which is ω^ + σ I, rxso3.hpp:726-733).
//   - sim3_matrix sR_t_1: Sim3::matrix() is [sR t; 0 1] (sim3.hpp:168-178: "| s*R t |,
//     | o 1 |"), s = exp(σ).
//   - elements as their matrix() (rotation_form matrix), row-major as the harness sends them;
//     an element is built from it by the group's matrix constructor (SO2(Matrix2),
//     SE2(Matrix3), SO3(Matrix3), SE3(Matrix4), Sim3(Matrix4)), which checks orthogonality
//     (SOPHUS_ENSURE: here an exception, so the call gets an error naming the check).
// SO(3) is stored as a unit quaternion (SO3(R) runs Eigen's Quaternion(R)); that conversion,
// and the one back in matrix(), are part of what is measured, as for any Sophus user.
//
// Every kernel is one template, instantiated for float and double (Sophus::SO3f, ...: Sophus'
// thresholds are Constants<float>::epsilon() = 1e-5 and Constants<double>::epsilon() = 1e-10).
// The Jacobians offered are the ones Sophus has: SO3/SE3 leftJacobian and leftJacobianInverse
// (no right Jacobian, none for SO2, SE2, Sim3; Dx_exp_x is a derivative of the parameters, not
// a catalogue op).
//
// `driver --build-info` prints the compiler, flags and versions as JSON (the Makefile stores it
// beside the binary for the report).
#define SOPHUS_ENABLE_ENSURE_HANDLER
#include <sophus/interpolate.hpp>
#include <sophus/se2.hpp>
#include <sophus/se3.hpp>
#include <sophus/sim3.hpp>
#include <sophus/so2.hpp>
#include <sophus/so3.hpp>

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "protocol.hpp"

#ifndef LIEVERIFY_NAME
#define LIEVERIFY_NAME "sophus-cpp"
#endif
#ifndef LIEVERIFY_FLAGS
#define LIEVERIFY_FLAGS "unknown"
#endif
#ifndef LIEVERIFY_SOPHUS_VERSION
#define LIEVERIFY_SOPHUS_VERSION "unknown"
#endif

// A failed SOPHUS_ENSURE (a non-orthogonal input matrix, a scale out of range, ...) throws: the
// call gets an error of kind "exception" with Sophus' own message and the driver keeps serving.
namespace Sophus {
void ensureFailed(char const* function, char const*, int, char const* description) {
    throw std::domain_error(std::string("SOPHUS_ENSURE failed in ") + function + ": " +
                            description);
}
}  // namespace Sophus

namespace {

// Flat row-major arrays <-> Sophus' Eigen types (and SO2's scalar tangent): entries copied.
template <class M, class T> M load(const T* p) {
    if constexpr (std::is_floating_point_v<M>) {
        return *p;
    } else {
        M m;
        for (int i = 0; i < M::RowsAtCompileTime; ++i)
            for (int j = 0; j < M::ColsAtCompileTime; ++j)
                m(i, j) = p[i * M::ColsAtCompileTime + j];
        return m;
    }
}
template <class T> std::enable_if_t<std::is_floating_point_v<T>> store(T v, T* out) { *out = v; }
template <class D> void store(const Eigen::MatrixBase<D>& e, typename D::Scalar* out) {
    const typename D::PlainObject m = e;
    for (int i = 0; i < m.rows(); ++i)
        for (int j = 0; j < m.cols(); ++j) out[i * m.cols() + j] = m(i, j);
}
template <template <class> class G, class T> G<T> element(const T* p) {
    return G<T>(load<typename G<T>::Transformation>(p));
}

// The kernels, one per op, each the Sophus call a user writes.
template <template <class> class G, class T> void exp_k(const T* const* in, T* out) {
    store(G<T>::exp(load<typename G<T>::Tangent>(in[0])).matrix(), out);
}
template <template <class> class G, class T> void log_k(const T* const* in, T* out) {
    store(element<G>(in[0]).log(), out);
}
template <template <class> class G, class T> void jl_k(const T* const* in, T* out) {
    store(G<T>::leftJacobian(load<typename G<T>::Tangent>(in[0])), out);
}
template <template <class> class G, class T> void jl_inv_k(const T* const* in, T* out) {
    store(G<T>::leftJacobianInverse(load<typename G<T>::Tangent>(in[0])), out);
}
template <template <class> class G, class T> void adjoint_k(const T* const* in, T* out) {
    store(element<G>(in[0]).Adj(), out);
}
template <template <class> class G, class T> void compose_k(const T* const* in, T* out) {
    store((element<G>(in[0]) * element<G>(in[1])).matrix(), out);
}
template <template <class> class G, class T> void inverse_k(const T* const* in, T* out) {
    store(element<G>(in[0]).inverse().matrix(), out);
}
template <template <class> class G, class T> void act_k(const T* const* in, T* out) {
    store(element<G>(in[0]) * load<typename G<T>::Point>(in[1]), out);
}

// Sophus::interpolate(foo_T_bar, foo_T_baz, p) (interpolate.hpp) is
// foo_T_bar * G::exp(p * (foo_T_bar.inverse() * foo_T_baz).log()) = X · Exp(t · Log(X⁻¹ Y)).
// It refuses p outside [0, 1] (SOPHUS_ENSURE), so there the kernel evaluates that same
// expression itself.
template <template <class> class G, class T> void interpolate_k(const T* const* in, T* out) {
    const G<T> X = element<G>(in[0]), Y = element<G>(in[1]);
    const T t = in[2][0];
    store((t >= T(0) && t <= T(1) ? Sophus::interpolate(X, Y, t)
                                  : X * G<T>::exp(t * (X.inverse() * Y).log())).matrix(), out);
}

template <template <class> class G> constexpr int kDoF = G<double>::DoF;
template <template <class> class G> constexpr int kElem = G<double>::N * G<double>::N;
template <template <class> class G> constexpr int kPoint = G<double>::Point::RowsAtCompileTime;

#define LIEVERIFY_OP(G, name, inputs, output) \
    lvwp::Op{#G, #name, inputs, output, &name##_k<Sophus::G, double>, &name##_k<Sophus::G, float>}

// The ops every group offers, then the left Jacobians SO3 and SE3 have.
#define LIEVERIFY_GROUP(G)                                                              \
    LIEVERIFY_OP(G, exp, {kDoF<Sophus::G>}, kElem<Sophus::G>),                          \
    LIEVERIFY_OP(G, log, {kElem<Sophus::G>}, kDoF<Sophus::G>),                          \
    LIEVERIFY_OP(G, adjoint, {kElem<Sophus::G>}, kDoF<Sophus::G> * kDoF<Sophus::G>),    \
    LIEVERIFY_OP(G, compose, (std::vector<int>{kElem<Sophus::G>, kElem<Sophus::G>}),    \
                 kElem<Sophus::G>),                                                     \
    LIEVERIFY_OP(G, inverse, {kElem<Sophus::G>}, kElem<Sophus::G>),                     \
    LIEVERIFY_OP(G, act, (std::vector<int>{kElem<Sophus::G>, kPoint<Sophus::G>}),       \
                 kPoint<Sophus::G>),                                                    \
    LIEVERIFY_OP(G, interpolate,                                                        \
                 (std::vector<int>{kElem<Sophus::G>, kElem<Sophus::G>, 1}), kElem<Sophus::G>)
#define LIEVERIFY_JACOBIANS(G)                                                          \
    LIEVERIFY_OP(G, jl, {kDoF<Sophus::G>}, kDoF<Sophus::G> * kDoF<Sophus::G>),          \
    LIEVERIFY_OP(G, jl_inv, {kDoF<Sophus::G>}, kDoF<Sophus::G> * kDoF<Sophus::G>)

using lvwp::compiler;

std::string eigen_version() {
    return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
           "." + std::to_string(EIGEN_MINOR_VERSION);
}

lvwp::Target sophus_target() {
    lvwp::Target t;
    t.name = LIEVERIFY_NAME;
    t.version = LIEVERIFY_SOPHUS_VERSION;
    t.tangent_order = "rho_phi";  // SE2 [a, theta], SE3 [upsilon, omega], Sim3 [nu, omega, sigma]
    t.sim3_matrix = "sR_t_1";     // Sim3::matrix() = [sR t; 0 1]
    t.description =
        std::string("Sophus ") + LIEVERIFY_SOPHUS_VERSION + " (C++, Eigen " + eigen_version() +
        ", " + compiler() + ", " + LIEVERIFY_FLAGS +
        "), float and double: SO2/SE2/SO3/SE3/Sim3 G::exp(tangent).matrix(), "
        "G(matrix).log(), .Adj(), products, inverse(), G * point, Sophus::interpolate(X, Y, t) "
        "(t outside [0, 1], which Sophus refuses, as its own X * G::exp(t * (X.inverse() * "
        "Y).log())); SO3/SE3 leftJacobian and "
        "leftJacobianInverse. Elements built by the matrix constructors (SO3 through Eigen's "
        "Quaternion(R)); tangents [rho, phi] (Sim3 [nu, omega, sigma]), Sim3 [sR t; 0 1].";
    t.ops = {
        LIEVERIFY_GROUP(SO2), LIEVERIFY_GROUP(SE2),
        LIEVERIFY_GROUP(SO3), LIEVERIFY_JACOBIANS(SO3),
        LIEVERIFY_GROUP(SE3), LIEVERIFY_JACOBIANS(SE3),
        LIEVERIFY_GROUP(Sim3),
    };
    t.worker = lvwp::Json::object();
    t.worker.add("language", lvwp::Json::of("c++"))
        .add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("sophus", lvwp::Json::of(LIEVERIFY_SOPHUS_VERSION))
        .add("eigen", lvwp::Json::of(eigen_version()));
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    lvwp::Json info = lvwp::Json::object();
    info.add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("sophus", lvwp::Json::of(LIEVERIFY_SOPHUS_VERSION))
        .add("eigen", lvwp::Json::of(eigen_version()));
    return lvwp::run(argc, argv, LIEVERIFY_NAME, info, sophus_target);
}
