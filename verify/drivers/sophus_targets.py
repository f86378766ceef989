"""The Sophus driver (``verify/drivers/sophus/sophus.cpp``): Sophus 1.24.6, the C++ library.

``sophus-cpp`` serves SO(2), SE(2), SO(3), SE(3) and Sim(3) in float and double (``Sophus::SO3f``,
``SO3d``, ...): ``G::exp(τ).matrix()``, ``G(M).log()``, ``.Adj()``, products, ``inverse()``,
``G * p``, ``Sophus::interpolate(X, Y, t)`` (interpolate.hpp: ``X * G::exp(t * (X.inverse() *
Y).log())``, refused by Sophus for t outside [0, 1], where the driver evaluates that same
expression; Sophus has no ⊕/⊖ of its own: ``ceres_manifold.hpp``'s Plus/Minus need Ceres), and
the left Jacobians SO3/SE3 ``leftJacobian`` / ``leftJacobianInverse`` (Sophus has
no right Jacobian and none for SO2, SE2 or Sim3; ``Dx_exp_x`` differentiates the parameters, not
a catalogue op). Elements travel as their ``matrix()`` and are rebuilt by the matrix
constructors (SO(3) through Eigen's ``Quaternion(R)``, Sophus' storage).

Conventions (declared in the handshake, from Sophus' headers): tangents translation first,
``rho_phi`` (se2.hpp ``hat``: ``a[2]`` is the angle; se3.hpp ``log``: ``head<3>`` υ, ``tail<3>``
ω; sim3.hpp ``hat``: [ν, ω, σ] with σ last, as the catalogue's λ), Sim(3) as ``[sR t; 0 1]``
(``sR_t_1``, sim3.hpp ``matrix``), elements as matrices.

The headers come from ``SOPHUS_DIR`` or the pinned copy in ``../shared/vendor`` (see the
Makefile); without them the driver is not built and ``verify/drivers/build/sophus-cpp.skip``
says why, which is what the driver's error and build record then say. ``snippet`` turns a worst
input into a C++ program that calls Sophus exactly as the driver does.
"""

from __future__ import annotations

from verify.drivers import Driver, build_record
from verify.drivers.eigen_targets import cpp_program

NAME = "sophus-cpp"
SOURCE = "verify/drivers/sophus/sophus.cpp"
MAKE = "make -C verify/drivers/sophus"
FLAGS = "-std=c++17 -O2"
GROUPS = ("SO2", "SE2", "SO3", "SE3", "Sim3")
DOF = {"SO2": 1, "SE2": 3, "SO3": 3, "SE3": 6, "Sim3": 7}
ELEMENT = {"SO2": 4, "SE2": 9, "SO3": 9, "SE3": 16, "Sim3": 16}
POINT = {"SO2": 2, "SE2": 2, "SO3": 3, "SE3": 3, "Sim3": 3}
JACOBIANS = ("SO3", "SE3")


def _ops() -> set[tuple[str, str]]:
    ops = {(g, op) for g in GROUPS
           for op in ("exp", "log", "adjoint", "compose", "inverse", "act", "interpolate")}
    return ops | {(g, op) for g in JACOBIANS for op in ("jl", "jl_inv")}


OFFERED = frozenset(_ops())

DRIVERS = [
    Driver(NAME, "C++", NAME,
                   description="Sophus 1.24.6 (C++), float and double, -O2: SO2/SE2/SO3/SE3/Sim3 "
                               "exp, log, Adj, compose, inverse, act, interpolate; SO3/SE3 "
                               "leftJacobian and leftJacobianInverse",
                   build=build_record(NAME, {"language": "C++17", "flags": FLAGS,
                                             "source": SOURCE, "make": MAKE})),
]

# ----------------------------------------------------------------------------------------------
# Reproducers: the driver's kernel for the op (the same helpers and Sophus calls, in a function
# of its own, as in sophus.cpp), called on the exact input, printing the output in hex.

_HELPERS = """\
// A failed SOPHUS_ENSURE throws (as in the driver).
namespace Sophus {
void ensureFailed(char const* function, char const*, int, char const* description) {
    throw std::domain_error(std::string("SOPHUS_ENSURE failed in ") + function + ": " +
                            description);
}
}  // namespace Sophus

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
"""

# The kernels' bodies as in sophus.cpp, G the Sophus group template (test_sophus_cpp checks
# that each one is the driver's, word for word).
BODIES = {
    "exp": "store(G<T>::exp(load<typename G<T>::Tangent>(in[0])).matrix(), out);",
    "log": "store(element<G>(in[0]).log(), out);",
    "jl": "store(G<T>::leftJacobian(load<typename G<T>::Tangent>(in[0])), out);",
    "jl_inv": "store(G<T>::leftJacobianInverse(load<typename G<T>::Tangent>(in[0])), out);",
    "adjoint": "store(element<G>(in[0]).Adj(), out);",
    "compose": "store((element<G>(in[0]) * element<G>(in[1])).matrix(), out);",
    "inverse": "store(element<G>(in[0]).inverse().matrix(), out);",
    "act": "store(element<G>(in[0]) * load<typename G<T>::Point>(in[1]), out);",
    "interpolate": ("const G<T> X = element<G>(in[0]), Y = element<G>(in[1]);\n"
                    "const T t = in[2][0];\n"
                    "store((t >= T(0) && t <= T(1) ? Sophus::interpolate(X, Y, t)\n"
                    "                              : X * G<T>::exp(t * (X.inverse() * Y).log()))"
                    ".matrix(), out);"),
}


def sizes(group: str, op: str) -> tuple[tuple[int, ...], int]:
    """(floats per point of each input, of the output) of ``group.op`` as the driver serves it."""
    d, e, p = DOF[group], ELEMENT[group], POINT[group]
    return {"exp": ((d,), e), "log": ((e,), d), "jl": ((d,), d * d), "jl_inv": ((d,), d * d),
            "adjoint": ((e,), d * d), "compose": ((e, e), e), "inverse": ((e,), e),
            "act": ((e, p), p), "interpolate": ((e, e, 1), e)}[op]


def snippet(target_name: str, group: str, op: str, dtype: str, inputs_hex) -> str:
    """C++17 source reproducing ``group.op`` of ``sophus-cpp`` on the exact input ``inputs_hex``
    (one list of hex floats per input, as the runner's reproducers hold them); it prints the
    output's entries in hex, row-major, one per line."""
    if target_name != NAME:
        raise KeyError(f"{target_name!r} is not the Sophus driver target ({NAME})")
    if (group, op) not in OFFERED:
        raise KeyError(f"the Sophus driver does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected float64 or float32")
    inputs, output = sizes(group, op)
    if len(inputs_hex) != len(inputs):
        raise ValueError(f"{group}.{op} takes {len(inputs)} input(s), got {len(inputs_hex)}")
    for k, (values, size) in enumerate(zip(inputs_hex, inputs)):
        if len(values) != size:
            raise ValueError(f"{group}.{op} input {k} has {size} values, got {len(values)}")
    header = group.lower()
    head = [
        f"// {target_name}: {group}.{op} in {dtype}, Sophus 1.24.6, as {SOURCE} calls it.",
        f"// g++ {FLAGS} -I/usr/include/eigen3 -I$SOPHUS_DIR repro.cpp -o repro && ./repro",
        "// (SOPHUS_DIR: the folder holding sophus/, e.g. shared/vendor/sophus-1.24.6)",
        "#define SOPHUS_ENABLE_ENSURE_HANDLER",
        *(["#include <sophus/interpolate.hpp>"] if op == "interpolate" else []),
        f"#include <sophus/{header}.hpp>",
        "",
        "#include <cstdio>",
        "#include <limits>",
        "#include <stdexcept>",
        "#include <string>",
        "#include <type_traits>",
    ]
    templates = "\n".join([
        *_HELPERS.splitlines(),
        "",
        f"template <template <class> class G, class T> void {op}_k(const T* const* in, "
        f"T* out) {{",
        *("    " + line for line in BODIES[op].splitlines()),
        "}",
    ])
    return cpp_program(head, "", f"{group}.{op}", dtype, inputs, output,
                       f"{op}_k<Sophus::{group}, T>(in, out);", inputs_hex, templates)
