// The Ceres Solver driver: the rotation conversions of ceres/rotation.h (Ceres 2.1, header-only
// templates) served over the lieverify worker protocol (../eigen/protocol.hpp, included by path;
// verify/worker/PROTOCOL.md). Every kernel is one template, instantiated for float and double.
//
// Conventions, from /usr/include/ceres/rotation.h (Ceres 2.1.0, Debian libceres-dev):
//   - quaternions are [w, x, y, z] (lines 36-43: "q[0] scalar part", i*j = k: Hamilton);
//   - the default RotationMatrixToQuaternion / RotationMatrixToAngleAxis /
//     AngleAxisToRotationMatrix take and give COLUMN-MAJOR 3x3 arrays (lines 99-124; they call
//     ColumnMajorAdapter3x3, lines 322-325, 366-369, 380-383), while QuaternionToRotation gives a
//     ROW-MAJOR array (lines 157, 168, 497-500: RowMajorAdapter3x3). The harness sends and
//     expects row-major matrices, so the column-major calls get a transposed copy (entries
//     moved, no arithmetic) and QuaternionToRotation writes the output directly;
//   - angle-axis = the rotation vector φ (norm = angle, direction = axis: lines 81-84).
//
// Ops and the catalogue ops they are (reference/ops.py):
//   SO3.exp             AngleAxisToRotationMatrix (lines 380-425)
//   SO3.log             RotationMatrixToAngleAxis (lines 366-378: Shoemake's quaternion, then
//                       QuaternionToAngleAxis)
//   SO3.to_quaternion   RotationMatrixToQuaternion (lines 322-359), negated when w < 0: the
//                       catalogue's op returns w >= 0, and Shoemake's trace < 0 branch may give
//                       w < 0 (line 355); q and -q are one rotation, the negation is exact
//   SO3.from_quaternion QuaternionToRotation (lines 497-515: R(q) / |q|^2 = R(q/|q|), the
//                       catalogue's definition; QuaternionToScaledRotation is R(q), unnormalised,
//                       and is not offered)
//   S3.exp              AngleAxisToQuaternion (lines 248-275): [cos(θ/2), sin(θ/2)/θ · φ], the
//                       catalogue's S3 Exp of the rotation vector φ
//   S3.log              QuaternionToAngleAxis (lines 277-320): 2·atan2(|v|, w) (w < 0 mapped to
//                       the representative -q, as the catalogue's w >= 0) times v/|v|
//   S3.compose          QuaternionProduct (lines 558-569): z ⊗ w
//   S3.act              QuaternionRotatePoint (lines 539-556): normalises q first, as the
//                       catalogue's R(q/|q|) p
// Not offered (no exact catalogue op): AngleAxisRotatePoint (the catalogue's SO3.act takes a
// matrix, not a rotation vector), UnitQuaternionRotatePoint (assumes |q| = 1), EulerAngles*.
//
// `driver --build-info` prints the compiler, flags and Ceres version as JSON (the Makefile
// stores it beside the binary for the report).
#include <ceres/rotation.h>
#include <ceres/version.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "protocol.hpp"

#ifndef LIEVERIFY_NAME
#define LIEVERIFY_NAME "ceres"
#endif
#ifndef LIEVERIFY_FLAGS
#define LIEVERIFY_FLAGS "unknown"
#endif

namespace {

// Row-major (the harness) <-> column-major (Ceres' default matrix functions): a transpose,
// entries copied.
template <class T> void transpose3(const T* from, T* to) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) to[3 * j + i] = from[3 * i + j];
}

template <class T> void so3_exp(const T* const* in, T* out) {
    T R[9];  // column-major
    ceres::AngleAxisToRotationMatrix(in[0], R);
    transpose3(R, out);
}

template <class T> void so3_log(const T* const* in, T* out) {
    T R[9];  // column-major
    transpose3(in[0], R);
    ceres::RotationMatrixToAngleAxis(static_cast<const T*>(R), out);
}

template <class T> void so3_to_quaternion(const T* const* in, T* out) {
    T R[9];  // column-major
    transpose3(in[0], R);
    ceres::RotationMatrixToQuaternion(static_cast<const T*>(R), out);
    if (out[0] < T(0))  // w >= 0 (sign flips only)
        for (int i = 0; i < 4; ++i) out[i] = -out[i];
}

template <class T> void so3_from_quaternion(const T* const* in, T* out) {
    ceres::QuaternionToRotation(in[0], out);  // row-major output
}

template <class T> void s3_exp(const T* const* in, T* out) {
    ceres::AngleAxisToQuaternion(in[0], out);
}

template <class T> void s3_log(const T* const* in, T* out) {
    ceres::QuaternionToAngleAxis(in[0], out);
}

template <class T> void s3_compose(const T* const* in, T* out) {
    ceres::QuaternionProduct(in[0], in[1], out);
}

template <class T> void s3_act(const T* const* in, T* out) {
    ceres::QuaternionRotatePoint(in[0], in[1], out);
}

lvwp::Op op(const char* group, const char* name, std::vector<int> inputs, int output,
            lvwp::Kernel<double> f64, lvwp::Kernel<float> f32) {
    return lvwp::Op{group, name, std::move(inputs), output, f64, f32};
}

#define LIEVERIFY_OP(group, name, kernel, inputs, output) \
    op(group, name, inputs, output, &kernel<double>, &kernel<float>)

using lvwp::compiler;

std::string ceres_version() { return CERES_VERSION_STRING; }

lvwp::Target ceres_target() {
    lvwp::Target t;
    t.name = LIEVERIFY_NAME;
    t.version = ceres_version();
    t.quaternion_order = "wxyz";  // rotation.h: q[0] is the scalar part
    t.description =
        std::string("Ceres Solver ") + ceres_version() + " ceres/rotation.h (" + compiler() +
        ", " + LIEVERIFY_FLAGS +
        "): SO3 exp = AngleAxisToRotationMatrix, log = RotationMatrixToAngleAxis, "
        "to_quaternion = RotationMatrixToQuaternion negated when w < 0, from_quaternion = "
        "QuaternionToRotation; S3 exp = AngleAxisToQuaternion, log = QuaternionToAngleAxis, "
        "compose = QuaternionProduct, act = QuaternionRotatePoint. Quaternions wxyz; the "
        "column-major matrix functions get transposed copies of the row-major matrices.";
    t.ops = {
        LIEVERIFY_OP("SO3", "exp", so3_exp, {3}, 9),
        LIEVERIFY_OP("SO3", "log", so3_log, {9}, 3),
        LIEVERIFY_OP("SO3", "to_quaternion", so3_to_quaternion, {9}, 4),
        LIEVERIFY_OP("SO3", "from_quaternion", so3_from_quaternion, {4}, 9),
        LIEVERIFY_OP("S3", "exp", s3_exp, {3}, 4),
        LIEVERIFY_OP("S3", "log", s3_log, {4}, 3),
        LIEVERIFY_OP("S3", "compose", s3_compose, (std::vector<int>{4, 4}), 4),
        LIEVERIFY_OP("S3", "act", s3_act, (std::vector<int>{4, 3}), 3),
    };
    t.worker = lvwp::Json::object();
    t.worker.add("language", lvwp::Json::of("c++"))
        .add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("ceres", lvwp::Json::of(ceres_version()));
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    lvwp::Json info = lvwp::Json::object();
    info.add("compiler", lvwp::Json::of(compiler()))
        .add("flags", lvwp::Json::of(LIEVERIFY_FLAGS))
        .add("ceres", lvwp::Json::of(ceres_version()));
    return lvwp::run(argc, argv, LIEVERIFY_NAME, info, ceres_target);
}
