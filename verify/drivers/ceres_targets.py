"""The Ceres Solver driver (``verify/drivers/ceres``): ``ceres/rotation.h`` of Ceres 2.1, -O2.

``ceres`` serves the rotation conversions of Ceres' header-only ``rotation.h`` (Debian
``libceres-dev``) in float64 and float32: SO(3) exp/log (AngleAxisToRotationMatrix,
RotationMatrixToAngleAxis), the quaternion conversions (RotationMatrixToQuaternion negated
when w < 0, QuaternionToRotation) and S³ exp/log/compose/act (AngleAxisToQuaternion,
QuaternionToAngleAxis, QuaternionProduct, QuaternionRotatePoint).

Conventions (``CONVENTIONS``: each with the lines of ``/usr/include/ceres/rotation.h``, Ceres
2.1.0, it comes from): quaternions [w, x, y, z]; the default matrix functions take and give
column-major arrays, QuaternionToRotation a row-major one; angle-axis is the rotation vector.
``NOT_OFFERED`` lists rotation.h's functions that match no catalogue op exactly, and why.

``build`` is what the binary baked in (compiler, flags, Ceres version), read from
``verify/drivers/build/ceres.json`` that ``make drivers`` writes. ``snippet`` turns a worst
input into a C++ program that calls rotation.h exactly as the driver does.
"""

from __future__ import annotations

from verify.drivers import Driver, build_record
from verify.drivers.eigen_targets import checked_op, cpp_program

SOURCE = "verify/drivers/ceres/driver.cpp"
HEADER = "/usr/include/ceres/rotation.h"
FLAGS = "-std=c++17 -O2"
LIBS = "-lglog"  # rotation.h includes glog/logging.h for its DCHECKs

CONVENTIONS: dict[str, tuple[str, str]] = {
    # what: (the convention, where rotation.h (Ceres 2.1.0) says or does it)
    "quaternion_order": ("wxyz", "rotation.h:36-43: q[0] the scalar part, q[1..3] the "
                                 "coefficients of i, j, k, with i*j = k (Hamilton)"),
    "matrix layout": ("column-major for RotationMatrixToQuaternion, RotationMatrixToAngleAxis "
                      "and AngleAxisToRotationMatrix; row-major for QuaternionToRotation. The "
                      "driver gives the column-major calls transposed copies (entries moved "
                      "only)",
                      "rotation.h:99-124 ('in column major order'), 322-325, 366-369, 380-383 "
                      "(ColumnMajorAdapter3x3); 157, 168 ('WARNING: The rotation matrix is ROW "
                      "MAJOR'), 497-500 (RowMajorAdapter3x3)"),
    "angle-axis": ("the rotation vector φ: its norm the angle, its direction the axis",
                   "rotation.h:81-84"),
    "S3.exp": ("AngleAxisToQuaternion(φ) = [cos(θ/2), sin(θ/2)/θ · φ]: the catalogue's S3 Exp "
               "(tangent the rotation vector, half angle θ/2)", "rotation.h:248-275"),
    "S3.log": ("QuaternionToAngleAxis(q) = 2 atan2(|v|, w) v/|v|, w < 0 mapped to −q: the "
               "catalogue's principal Log with w ≥ 0. It does not normalise q but is invariant "
               "to |q| (only where |v|² underflows to 0 does it return 2v)",
               "rotation.h:90-97, 277-320"),
    "SO3.to_quaternion": ("RotationMatrixToQuaternion (Shoemake) may return w < 0; the driver "
                          "negates such a q, exactly, for the catalogue's w ≥ 0",
                          "rotation.h:327-359 (w = (R(k,j) − R(j,k))·t, line 355)"),
    "SO3.from_quaternion": ("QuaternionToRotation(q) = R(q)/|q|² = R(q/|q|), the catalogue's "
                            "definition", "rotation.h:165-174, 502-515"),
    "S3.compose": ("QuaternionProduct(z, w) = z ⊗ w", "rotation.h:198-204, 558-569"),
    "S3.act": ("QuaternionRotatePoint(q, p) normalises q, then rotates: R(q/|q|) p, the "
               "catalogue's definition", "rotation.h:190-196, 539-556"),
}

NOT_OFFERED = {
    "AngleAxisRotatePoint": "rotates a point by a rotation vector; the catalogue's SO3.act "
                            "takes a matrix and S3.act a quaternion: no exact op",
    "UnitQuaternionRotatePoint": "assumes |q| = 1 (rotation.h:176-188); the catalogue's S3.act "
                                 "is R(q/|q|) p",
    "QuaternionToScaledRotation": "R(q) unnormalised, |q|² R(q/|q|) (rotation.h:153-159)",
    "EulerAnglesToRotationMatrix": "no Euler-angle op in the catalogue",
    "SO3.compose/inverse/act, S3.inverse": "rotation.h has no matrix product, transpose or "
                                           "quaternion conjugate",
}

DESCRIPTION = ("Ceres Solver 2.1 ceres/rotation.h, -O2, f32 and f64: AngleAxisToRotationMatrix, "
               "RotationMatrixToAngleAxis, RotationMatrixToQuaternion, QuaternionToRotation, "
               "AngleAxisToQuaternion, QuaternionToAngleAxis, QuaternionProduct, "
               "QuaternionRotatePoint")


def _build() -> dict:
    declared = {"language": "C++17", "flags": FLAGS, "libs": LIBS, "source": SOURCE,
                "make": "make -C verify/drivers/ceres"}
    return build_record("ceres", declared, "compiler")


DRIVERS = [Driver("ceres", "C++", "ceres", description=DESCRIPTION, build=_build())]

# ----------------------------------------------------------------------------------------------
# Reproducers: the driver's kernel for the op (the same rotation.h calls, the same transposes,
# in a function of its own as in driver.cpp), called on the exact input, printing the output in
# hex.

_HELPERS = """\
// Row-major (the harness's layout) <-> column-major (Ceres' default matrix functions).
void transpose3(const T* from, T* to) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) to[3 * j + i] = from[3 * i + j];
}
"""

# (floats per point of each input, of the output; the kernel's body, as in driver.cpp)
_OPS: dict[tuple[str, str], tuple[tuple[int, ...], int, str]] = {
    ("SO3", "exp"): ((3,), 9, "T R[9];  // column-major\n"
                     "ceres::AngleAxisToRotationMatrix(in[0], R);\n"
                     "transpose3(R, out);"),
    ("SO3", "log"): ((9,), 3, "T R[9];  // column-major\n"
                     "transpose3(in[0], R);\n"
                     "ceres::RotationMatrixToAngleAxis(static_cast<const T*>(R), out);"),
    ("SO3", "to_quaternion"): ((9,), 4, "T R[9];  // column-major\n"
                               "transpose3(in[0], R);\n"
                               "ceres::RotationMatrixToQuaternion(static_cast<const T*>(R), "
                               "out);\n"
                               "if (out[0] < T(0))  // w >= 0 (sign flips only)\n"
                               "    for (int i = 0; i < 4; ++i) out[i] = -out[i];"),
    ("SO3", "from_quaternion"): ((4,), 9, "ceres::QuaternionToRotation(in[0], out);  "
                                 "// row-major output"),
    ("S3", "exp"): ((3,), 4, "ceres::AngleAxisToQuaternion(in[0], out);"),
    ("S3", "log"): ((4,), 3, "ceres::QuaternionToAngleAxis(in[0], out);"),
    ("S3", "compose"): ((4, 4), 4, "ceres::QuaternionProduct(in[0], in[1], out);"),
    ("S3", "act"): ((4, 3), 3, "ceres::QuaternionRotatePoint(in[0], in[1], out);"),
}


def snippet(target_name: str, group: str, op: str, dtype: str, inputs_hex) -> str:
    """C++17 source reproducing ``group.op`` of the Ceres driver on the exact input
    ``inputs_hex`` (one list of hex floats per input, as the runner's reproducers hold them);
    it prints the output's entries in hex, row-major, one per line."""
    if target_name != "ceres":
        raise KeyError(f"{target_name!r} is not a Ceres driver target (known: ceres)")
    sizes, output, body = checked_op(_OPS, "Ceres", group, op, dtype, inputs_hex)
    head = [f"// {target_name}: {group}.{op} in {dtype}, Ceres Solver 2.1 ceres/rotation.h, "
            f"as {SOURCE} calls it.",
            f"// g++ {FLAGS} repro.cpp -o repro {LIBS} && ./repro",
            "#include <ceres/rotation.h>", "#include <cstdio>", "#include <limits>"]
    return cpp_program(head, _HELPERS, f"{group}.{op}", dtype, sizes, output, body,
                       inputs_hex)
