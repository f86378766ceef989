"""The Eigen 3.4 driver (``verify/drivers/eigen``): one C++17 source built three ways.

``eigen-O2`` (``-O2``), ``eigen-O3-fastmath`` (``-O3 -ffast-math``: what fast-math costs in
accuracy beside the plain build) and ``eigen-broken`` (``-O2 -DLIEVERIFY_BROKEN``: SO(3) Log as
θ / (2 sin θ) · (R − Rᵀ)^∨, deliberately wrong near π, for the gate's tests). Each binary writes
its compiler, flags and Eigen version to ``verify/drivers/build/<name>.json`` when built; ``build``
holds them (or the declared flags while the driver is not built).

Euler angles (SO3.from_euler_<seq> / to_euler_<seq>, all 12 sequences): ``R.eulerAngles(a0,
a1, a2)``, documented as intrinsic (``mat == AngleAxisf(ea[0], UnitZ()) * AngleAxisf(ea[1],
UnitX()) * AngleAxisf(ea[2], UnitZ())`` for (2, 0, 2)) with "the returned angles ... in the
ranges [0:pi]x[-pi:pi]x[-pi:pi]" (``euler_range = first_in_0_pi``) and, having no lock branch,
α = atan2(+0, +0) = 0 exactly at the lock (``euler_lock = first_zero``; a −0 there gives π for
the odd sequences); from_euler is that documented AngleAxis product.

``snippet`` turns a worst input into a C++ program that calls Eigen exactly as the driver does.
"""

from __future__ import annotations

import math

from verify.drivers import Driver, build_record

SOURCE = "verify/drivers/eigen/driver.cpp"
STD = "-std=c++17"

VARIANTS = {
    "eigen-O2": ("-O2", "Eigen 3.4 built with -O2"),
    "eigen-O3-fastmath": ("-O3 -ffast-math", "Eigen 3.4 built with -O3 -ffast-math"),
    "eigen-broken": ("-O2 -DLIEVERIFY_BROKEN",
                     "Eigen 3.4, -O2, with a deliberately broken SO3 log "
                     "(theta / (2 sin theta) * (R - R^T)^vee: wrong near pi)"),
}


def _build(name: str, flags: str) -> dict:
    declared = {"language": "C++17", "flags": f"{STD} {flags}", "source": SOURCE,
                "make": "make -C verify/drivers/eigen"}
    return build_record(name, declared, "compiler")


DRIVERS = [
    Driver(name, "C++", name, description=description, build=_build(name, flags))
    for name, (flags, description) in VARIANTS.items()
]

# ----------------------------------------------------------------------------------------------
# Reproducers: the driver's kernel for the op (the same Eigen calls, the same conversions, in a
# function of its own as in driver.cpp, so the compiler generates the same code), called on the
# exact input, printing the output in hex.

_HELPERS = """\
using Vec3 = Eigen::Matrix<T, 3, 1>;
using Vec4 = Eigen::Matrix<T, 4, 1>;
using Mat3 = Eigen::Matrix<T, 3, 3>;
using Mat3RowMajor = Eigen::Matrix<T, 3, 3, Eigen::RowMajor>;
using Mat4RowMajor = Eigen::Matrix<T, 4, 4, Eigen::RowMajor>;
using Isometry = Eigen::Transform<T, 3, Eigen::Isometry>;

// Flat row-major arrays <-> Eigen types, entries copied; quaternions as coeffs() = [x, y, z, w].
Vec3 vec3(const T* p) { return Eigen::Map<const Vec3>(p); }
Mat3 mat3(const T* p) { return Eigen::Map<const Mat3RowMajor>(p); }
Eigen::Quaternion<T> quat(const T* p) {
    Eigen::Quaternion<T> q;
    q.coeffs() = Eigen::Map<const Vec4>(p);
    return q;
}
Isometry isometry(const T* p) {
    Isometry X;
    X.matrix() = Eigen::Map<const Mat4RowMajor>(p);
    return X;
}
void put_vec3(const Vec3& v, T* out) { Eigen::Map<Vec3> o(out); o = v; }
void put_mat3(const Mat3& m, T* out) { Eigen::Map<Mat3RowMajor> o(out); o = m; }
void put_quat(const Eigen::Quaternion<T>& q, T* out) { Eigen::Map<Vec4> o(out); o = q.coeffs(); }
void put_isometry(const Isometry& X, T* out) { Eigen::Map<Mat4RowMajor> o(out); o = X.matrix(); }
"""

# (floats per point of each input, of the output; the kernel's body, as in driver.cpp)
_OPS: dict[tuple[str, str], tuple[tuple[int, ...], int, str]] = {
    ("SO3", "exp"): ((3,), 9, "Vec3 phi = vec3(in[0]);\n"
                     "put_mat3(Eigen::AngleAxis<T>(phi.norm(), phi.normalized())"
                     ".toRotationMatrix(), out);"),
    ("SO3", "log"): ((9,), 3, "Eigen::AngleAxis<T> aa(mat3(in[0]));\n"
                     "put_vec3(aa.angle() * aa.axis(), out);"),
    ("SO3", "to_quaternion"): ((9,), 4, "Eigen::Quaternion<T> q(mat3(in[0]));\n"
                               "if (q.w() < T(0)) q.coeffs() = -q.coeffs();  // w >= 0\n"
                               "put_quat(q, out);"),
    ("SO3", "from_quaternion"): ((4,), 9, "put_mat3(quat(in[0]).toRotationMatrix(), out);"),
    ("SO3", "compose"): ((9, 9), 9, "put_mat3(mat3(in[0]) * mat3(in[1]), out);"),
    ("SO3", "inverse"): ((9,), 9, "put_mat3(mat3(in[0]).transpose(), out);"),
    ("SO3", "act"): ((9, 3), 3, "put_vec3(mat3(in[0]) * vec3(in[1]), out);"),
    ("S3", "compose"): ((4, 4), 4, "put_quat(quat(in[0]) * quat(in[1]), out);"),
    ("S3", "inverse"): ((4,), 4, "put_quat(quat(in[0]).conjugate(), out);"),
    ("S3", "act"): ((4, 3), 3, "put_vec3(quat(in[0]) * vec3(in[1]), out);"),
    ("S3", "interpolate"): ((4, 4, 1), 4,
                            "put_quat(quat(in[0]).slerp(in[2][0], quat(in[1])), out);"),
    ("SO3", "from_axis_angle"): ((3, 1), 9,
                                 "put_mat3(Eigen::AngleAxis<T>(in[1][0], vec3(in[0]))"
                                 ".toRotationMatrix(), out);"),
    ("SO3", "to_axis_angle"): ((9,), 4, "Eigen::AngleAxis<T> aa(mat3(in[0]));\n"
                               "put_vec3(aa.axis(), out);\n"
                               "out[3] = aa.angle();  // [axis, angle]"),
    ("S3", "from_axis_angle"): ((3, 1), 4,
                                "put_quat(Eigen::Quaternion<T>(Eigen::AngleAxis<T>(in[1][0], "
                                "vec3(in[0]))), out);"),
    ("S3", "to_axis_angle"): ((4,), 4, "Eigen::AngleAxis<T> aa(quat(in[0]));\n"
                              "put_vec3(aa.axis(), out);\n"
                              "out[3] = aa.angle();  // [axis, angle]"),
    ("SE3", "compose"): ((16, 16), 16, "put_isometry(isometry(in[0]) * isometry(in[1]), out);"),
    ("SE3", "inverse"): ((16,), 16, "put_isometry(isometry(in[0]).inverse(), out);"),
    ("SE3", "act"): ((16, 3), 3, "put_vec3(isometry(in[0]) * vec3(in[1]), out);"),
}


def _euler_ops() -> dict[tuple[str, str], tuple[tuple[int, ...], int, str]]:
    """SO3.from_euler_<seq> / to_euler_<seq> as driver.cpp's so3_from_euler / so3_to_euler
    instantiate them for the axes (a0, a1, a2) of <seq>."""
    from reference import euler

    table = {}
    for name in euler.SEQUENCES:
        a = [euler.AXES.index(c) for c in name]
        table[("SO3", f"from_euler_{name}")] = (
            (3,), 9, "Mat3 m;  // eulerAngles' documented product of AngleAxis\n"
            f"m = Eigen::AngleAxis<T>(in[0][0], Vec3::Unit({a[0]})) *\n"
            f"    Eigen::AngleAxis<T>(in[0][1], Vec3::Unit({a[1]})) *\n"
            f"    Eigen::AngleAxis<T>(in[0][2], Vec3::Unit({a[2]}));\n"
            "put_mat3(m, out);")
        table[("SO3", f"to_euler_{name}")] = (
            (9,), 3, f"put_vec3(mat3(in[0]).eulerAngles({a[0]}, {a[1]}, {a[2]}), out);")
    return table


_OPS.update(_euler_ops())

_BROKEN_LOG = (
    "// eigen-broken's deliberate bug: theta / (2 sin theta) * (R - R^T)^vee, exact near 0,\n"
    "// but R - R^T vanishes like sin theta near pi, so its rounding error is amplified\n"
    "Eigen::AngleAxis<T> aa(mat3(in[0]));\n"
    "Mat3 R = mat3(in[0]);\n"
    "T theta = aa.angle();\n"
    "Vec3 w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));\n"
    "if (theta == T(0)) w.setZero();\n"
    "else w *= theta / (T(2) * std::sin(theta));\n"
    "put_vec3(w, out);"
)


def _literal(text: str, ctype: str) -> str:
    """A C++ expression for the exact value of the hex float ``text`` (Python's float.hex)."""
    value = float.fromhex(text) if text not in ("inf", "-inf", "nan") else float(text)
    if math.isnan(value):
        return f"std::numeric_limits<{ctype}>::quiet_NaN()"
    if math.isinf(value):
        return ("-" if value < 0 else "") + f"std::numeric_limits<{ctype}>::infinity()"
    return value.hex()  # a C++17 hexadecimal floating literal, exact in T for T's own values


def checked_op(ops: dict, driver: str, group: str, op: str, dtype: str, inputs_hex):
    """(sizes, output size, kernel body) of ``group.op`` in a C++ driver's table ``ops``, the
    dtype and the inputs' counts checked."""
    if (group, op) not in ops:
        raise KeyError(f"the {driver} driver does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected float64 or float32")
    sizes, output, body = ops[(group, op)]
    if len(inputs_hex) != len(sizes):
        raise ValueError(f"{group}.{op} takes {len(sizes)} input(s), got {len(inputs_hex)}")
    for k, (values, size) in enumerate(zip(inputs_hex, sizes)):
        if len(values) != size:
            raise ValueError(f"{group}.{op} input {k} has {size} values, got {len(values)}")
    return sizes, output, body


def cpp_program(head: list[str], helpers: str, group: str, dtype: str, sizes, output: int,
                body: str, inputs_hex, templates: str = "",
                attributes: str = "noinline") -> str:
    """A C++17 reproducer: ``head`` (comment and #include lines), ``templates`` (code that
    does not use T), ``using T``, ``helpers``, the op's ``body`` in a ``kernel(in, out)``
    declared with the GNU ``attributes`` (noinline; the Eigen driver's kernels are flattened
    too), and a ``main`` that reads the exact inputs through volatile (so the call cannot be
    folded) and prints each output entry in hex."""
    ctype = "double" if dtype == "float64" else "float"
    lines = [
        *head,
        "",
        *([*templates.splitlines(), ""] if templates else []),
        f"using T = {ctype};",
        *helpers.splitlines(),
        "",
        f"// {group}: in[k] points at input k, out at the {output} output values",
        f"__attribute__(({attributes})) void kernel(const T* const* in, T* out) {{",
        *("    " + ln for ln in body.splitlines()),
        "}",
        "",
        "int main() {",
        "    // the inputs, read through volatile so that the compiler cannot fold the call",
    ]
    for k, values in enumerate(inputs_hex):
        items = ", ".join(_literal(str(v), ctype) for v in values)
        lines += [f"    static volatile T exact{k}[{len(values)}] = {{{items}}};",
                  f"    T in{k}[{len(values)}];",
                  f"    for (int i = 0; i < {len(values)}; ++i) in{k}[i] = exact{k}[i];"]
    lines += [
        f"    const T* in[{len(sizes)}] = {{{', '.join(f'in{k}' for k in range(len(sizes)))}}};",
        f"    T out[{output}];",
        "    kernel(in, out);",
        f"    for (int i = 0; i < {output}; ++i)",
        "        std::printf(\"%a\\n\", static_cast<double>(out[i]));",
        "}",
    ]
    return "\n".join(lines) + "\n"


def snippet(target_name: str, group: str, op: str, dtype: str, inputs_hex) -> str:
    """C++17 source reproducing ``group.op`` of the Eigen driver ``target_name`` on the exact
    input ``inputs_hex`` (one list of hex floats per input, as the runner's reproducers hold
    them); it prints the output's entries in hex, row-major, one per line."""
    if target_name not in VARIANTS:
        raise KeyError(f"{target_name!r} is not an Eigen driver target "
                       f"(known: {', '.join(VARIANTS)})")
    sizes, output, body = checked_op(_OPS, "Eigen", group, op, dtype, inputs_hex)
    if target_name == "eigen-broken" and (group, op) == ("SO3", "log"):
        body = _BROKEN_LOG
    flags = f"{STD} {VARIANTS[target_name][0]}".replace(" -DLIEVERIFY_BROKEN", "")
    head = [f"// {target_name}: {group}.{op} in {dtype}, Eigen 3.4, as {SOURCE} calls it.",
            f"// g++ {flags} -I/usr/include/eigen3 repro.cpp -o repro && ./repro",
            "#include <Eigen/Geometry>", "#include <cmath>", "#include <cstdio>",
            "#include <limits>"]
    return cpp_program(head, _HELPERS, f"{group}.{op}", dtype, sizes, output, body,
                       inputs_hex, attributes="noinline, flatten")  # as driver.cpp's kernels
