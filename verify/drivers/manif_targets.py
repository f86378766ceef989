"""The manif driver (``verify/drivers/sophus/manif.cpp``): manif 0.0.5+de52f8b, header-only C++.

``manif`` serves SO(2), SE(2), SO(3), SE(3) in float and double (``manif::SO3f``, ``SO3d``, ...):
``Tangent(v).exp()``, ``X.log()``, the four Jacobians ``rjac``, ``ljac``, ``rjacinv``,
``ljacinv`` (J_r, J_l and their inverses, as in Solà et al.), ``adj()``, ``compose``,
``inverse``, ``act``, and the manifold operations ``X.rplus(τ)`` (= ``X + τ``), ``X.lplus(τ)``,
``Y.rminus(X)`` (= ``Y - X`` = Log(X⁻¹Y), the catalogue's rminus(Y, X)), ``Y.lminus(X)``
(Log(YX⁻¹)) and ``manif::interpolate(X, Y, t)`` (SLERP: ``X.rplus(Y.rminus(X) * t)``, which manif
refuses for t outside [0, 1]; there the driver evaluates that same expression). Elements travel
as matrices: in through ``SO2(real, imag)``, ``SE2(x, y, real, imag)`` (the entries as they are),
``SO3(Eigen::Quaternion(R))`` and ``SE3(t, Eigen::Quaternion(R))`` (manif stores a unit
quaternion), out as ``rotation()`` / ``transform()``.

Conventions (declared in the handshake, from manif's headers): tangents translation first,
``rho_phi`` (impl/se2/SE2Tangent_base.h: x, y, angle; impl/se3/SE3Tangent_base.h: ``lin()`` is
``head<3>``, ``ang()`` ``tail<3>``), elements as matrices. manif has no Sim(3) (its SGal3 and
SE_2(3) are not catalogue groups).

Built by the same Makefile as sophus-cpp (``verify/drivers/sophus``); the headers come from
``MANIF_DIR`` or the pinned copy in ``../shared/vendor``, else the driver is skipped and
``verify/drivers/build/manif.skip`` says why. ``snippet`` turns a worst input into a C++ program
that calls manif exactly as the driver does.
"""

from __future__ import annotations

from verify.drivers import Driver, build_record
from verify.drivers.eigen_targets import cpp_program

NAME = "manif"
VERSION = "0.0.5+de52f8b"
SOURCE = "verify/drivers/sophus/manif.cpp"
MAKE = "make -C verify/drivers/sophus manif"
FLAGS = "-std=c++17 -O2"
GROUPS = ("SO2", "SE2", "SO3", "SE3")
OPS = ("exp", "log", "jr", "jl", "jr_inv", "jl_inv", "adjoint", "compose", "inverse", "act",
       "rplus", "lplus", "rminus", "lminus", "interpolate")
DOF = {"SO2": 1, "SE2": 3, "SO3": 3, "SE3": 6}
ELEMENT = {"SO2": 4, "SE2": 9, "SO3": 9, "SE3": 16}
POINT = {"SO2": 2, "SE2": 2, "SO3": 3, "SE3": 3}
OFFERED = frozenset((g, op) for g in GROUPS for op in OPS)

DRIVERS = [
    Driver(NAME, "C++", NAME,
                   description=f"manif {VERSION} (C++), float and double, -O2: SO2/SE2/SO3/SE3 "
                               "exp, log, rjac, ljac, rjacinv, ljacinv, adj, compose, inverse, "
                               "act, rplus, lplus, rminus, lminus, interpolate (slerp)",
                   build=build_record(NAME, {"language": "C++17", "flags": FLAGS,
                                             "source": SOURCE, "make": MAKE})),
]

# ----------------------------------------------------------------------------------------------
# Reproducers: the driver's helpers and kernel for the op, as in manif.cpp, on the exact input.

_HELPERS = """\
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
"""

# Each group's element from the row-major matrix, and its matrix(), as in manif.cpp.
_ELEMENTS = {
    "SO2": """\
template <class T> manif::SO2<T> element(const T* p, manif::SO2<T>*) {
    return manif::SO2<T>(p[0], p[2]);  // real = R(0, 0), imag = R(1, 0)
}
""",
    "SE2": """\
template <class T> manif::SE2<T> element(const T* p, manif::SE2<T>*) {
    return manif::SE2<T>(p[2], p[5], p[0], p[3]);  // x, y, real, imag
}
""",
    "SO3": """\
template <class T> manif::SO3<T> element(const T* p, manif::SO3<T>*) {
    return manif::SO3<T>(Eigen::Quaternion<T>(load<Eigen::Matrix<T, 3, 3>>(p)));
}
""",
    "SE3": """\
template <class T> manif::SE3<T> element(const T* p, manif::SE3<T>*) {
    const Eigen::Matrix<T, 4, 4> X = load<Eigen::Matrix<T, 4, 4>>(p);
    const Eigen::Matrix<T, 3, 3> R = X.template topLeftCorner<3, 3>();
    return manif::SE3<T>(Eigen::Matrix<T, 3, 1>(X.template topRightCorner<3, 1>()),
                         Eigen::Quaternion<T>(R));  // as SE3(Isometry3) does
}
""",
}
_MATRIX = {"SO2": "rotation", "SO3": "rotation", "SE2": "transform", "SE3": "transform"}

_GENERIC = """\
template <template <class> class G, class T> G<T> element(const T* p) {
    return element(p, static_cast<G<T>*>(nullptr));
}
template <template <class> class G, class T> typename G<T>::Tangent tangent(const T* p) {
    return typename G<T>::Tangent(load<typename G<T>::Tangent::DataType>(p));
}
"""

# The kernels' bodies as in manif.cpp (test_manif checks that each one is the driver's).
BODIES = {
    "exp": "store(matrix(tangent<G>(in[0]).exp()), out);",
    "log": "store(element<G>(in[0]).log().coeffs(), out);",
    "jr": "store(tangent<G>(in[0]).rjac(), out);",
    "jl": "store(tangent<G>(in[0]).ljac(), out);",
    "jr_inv": "store(tangent<G>(in[0]).rjacinv(), out);",
    "jl_inv": "store(tangent<G>(in[0]).ljacinv(), out);",
    "adjoint": "store(element<G>(in[0]).adj(), out);",
    "compose": "store(matrix(element<G>(in[0]).compose(element<G>(in[1]))), out);",
    "inverse": "store(matrix(element<G>(in[0]).inverse()), out);",
    "act": "store(element<G>(in[0]).act(load<typename G<T>::Vector>(in[1])), out);",
    "rplus": "store(matrix(element<G>(in[0]).rplus(tangent<G>(in[1]))), out);",
    "lplus": "store(matrix(element<G>(in[0]).lplus(tangent<G>(in[1]))), out);",
    "rminus": "store(element<G>(in[0]).rminus(element<G>(in[1])).coeffs(), out);",
    "lminus": "store(element<G>(in[0]).lminus(element<G>(in[1])).coeffs(), out);",
    "interpolate": ("const G<T> X = element<G>(in[0]), Y = element<G>(in[1]);\n"
                    "const T t = in[2][0];\n"
                    "store(matrix(t >= T(0) && t <= T(1) ? manif::interpolate(X, Y, t)\n"
                    "                                    : X.rplus(Y.rminus(X) * t)), out);"),
}


def sizes(group: str, op: str) -> tuple[tuple[int, ...], int]:
    """(floats per point of each input, of the output) of ``group.op`` as the driver serves it."""
    d, e, p = DOF[group], ELEMENT[group], POINT[group]
    if op in ("jr", "jl", "jr_inv", "jl_inv"):
        return (d,), d * d
    return {"exp": ((d,), e), "log": ((e,), d), "adjoint": ((e,), d * d),
            "compose": ((e, e), e), "inverse": ((e,), e), "act": ((e, p), p),
            "rplus": ((e, d), e), "lplus": ((e, d), e), "rminus": ((e, e), d),
            "lminus": ((e, e), d), "interpolate": ((e, e, 1), e)}[op]


def snippet(target_name: str, group: str, op: str, dtype: str, inputs_hex) -> str:
    """C++17 source reproducing ``group.op`` of ``manif`` on the exact input ``inputs_hex`` (one
    list of hex floats per input, as the runner's reproducers hold them); it prints the output's
    entries in hex, row-major, one per line."""
    if target_name != NAME:
        raise KeyError(f"{target_name!r} is not the manif driver target ({NAME})")
    if (group, op) not in OFFERED:
        raise KeyError(f"the manif driver does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected float64 or float32")
    inputs, output = sizes(group, op)
    if len(inputs_hex) != len(inputs):
        raise ValueError(f"{group}.{op} takes {len(inputs)} input(s), got {len(inputs_hex)}")
    for k, (values, size) in enumerate(zip(inputs_hex, inputs)):
        if len(values) != size:
            raise ValueError(f"{group}.{op} input {k} has {size} values, got {len(values)}")
    head = [
        f"// {target_name}: {group}.{op} in {dtype}, manif {VERSION}, as {SOURCE} calls it.",
        f"// g++ {FLAGS} -I/usr/include/eigen3 -I$MANIF_DIR/include -I$MANIF_DIR/external/tl "
        "repro.cpp -o repro && ./repro",
        "// (MANIF_DIR: the folder holding include/manif, e.g. shared/vendor/manif-0.0.5+de52f8b)",
        f"#include <manif/{group}.h>",
        *(["#include <manif/algorithms/interpolation.h>"] if op == "interpolate" else []),
        "",
        "#include <cstdio>",
        "#include <limits>",
    ]
    templates = "\n".join([
        *_HELPERS.splitlines(),
        "",
        *_ELEMENTS[group].splitlines(),
        f"template <class T> auto matrix(const manif::{group}<T>& X) "
        f"{{ return X.{_MATRIX[group]}(); }}",
        *_GENERIC.splitlines(),
        "",
        f"template <template <class> class G, class T> void {op}_k(const T* const* in, "
        f"T* out) {{",
        *("    " + line for line in BODIES[op].splitlines()),
        "}",
    ])
    return cpp_program(head, "", f"{group}.{op}", dtype, inputs, output,
                       f"{op}_k<manif::{group}, T>(in, out);", inputs_hex, templates)
