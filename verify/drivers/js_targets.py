"""The JavaScript drivers (``verify/drivers/js``): one Node script, ``driver.mjs``, serving two
npm packages, pinned by ``package-lock.json`` and installed by ``npm ci`` (``make drivers``).

``gl-matrix`` serves gl-matrix 3.4.4 in float32 (its default ``ARRAY_TYPE``, Float32Array) and
float64 (after ``glMatrix.setMatrixArrayType(Float64Array)``); the library computes in double
either way and rounds on storing into its arrays. Offered: S³ exp (``quat.exp`` of the pure
quaternion (φ/2, 0)), log (2 ``quat.ln(q)``'s vector part, q → −q where w < 0), compose
(``quat.multiply``), inverse (``quat.invert``), act (``vec3.transformQuat``), interpolate
(``quat.slerp(out, a, b, t)``: b negated where a·b < 0, the shorter arc, so the catalogue's
interpolate, not its slerp; t not clamped; where 1 − a·b ≤ ``glMatrix.EPSILON`` = 1e-6 a linear
interpolation, not normalised), from_axis_angle (``quat.setAxisAngle(out, axis, rad)``: the
axis used as given); SO(3) to_quaternion (``quat.fromMat3``, negated where w < 0),
from_quaternion (``mat3.fromQuat``), compose (``mat3.multiply``), inverse (``mat3.transpose``),
act (``vec3.transformMat3``), from_axis_angle (``mat4.fromRotation(out, rad, axis)``, which
normalises the axis and returns null for one shorter than 1e-6, raised; its upper 3×3 by
``mat3.fromMat4``); SE(3) compose (``mat4.multiply``), inverse (``mat4.invert``, the general
inverse by cofactors; a zero determinant, where it returns null, is raised), act
(``vec3.transformMat4``).

``three`` serves three.js 0.188.0 in float64 (JS numbers; there is no float32 path): SO(3)
to_quaternion (``Quaternion.setFromRotationMatrix`` of the Matrix4 embedding, negated where
w < 0), from_quaternion (``Matrix4.makeRotationFromQuaternion``, its 3×3 block), compose /
inverse / act (``Matrix3.multiply`` / ``transpose``, ``Vector3.applyMatrix3``),
from_axis_angle (``Matrix4.makeRotationAxis(axis, angle)``, "The normalized rotation axis":
used as given; its 3×3 block), to_axis_angle (``Vector4.setAxisAngleFromRotationMatrix`` of the
Matrix4 embedding: (x, y, z) the axis, w = acos((tr − 1)/2) ∈ [0, π], the catalogue's [u, θ];
its thresholds give angle 0 and axis (1, 0, 0) for a skew part below 0.01, and the angle π for
a symmetric part within 0.01); SE(3) compose / inverse / act (``Matrix4.multiply`` / ``invert``,
the general inverse, ``Vector3.applyMatrix4``); S³ compose (``Quaternion.multiply``), inverse
(``Quaternion.invert``, the conjugate), act (``Vector3.applyQuaternion``), interpolate
(``Quaternion.slerpQuaternions(qa, qb, t)`` = ``copy(qa).slerp(qb, t)``: qb negated where the
dot product is negative, the shorter arc; t not clamped, "A value outside the range [0,1] will
extrapolate"; at a dot product of 0.9995 or more a normalised lerp), from_axis_angle
(``Quaternion.setFromAxisAngle(axis, angle)``, "The normalized axis": used as given).
three also serves SO(3) from_euler_<seq> and to_euler_<seq> for its six orders ``XYZ YXZ
ZXY ZYX YZX XZY`` (``THREE_EULER_ORDERS``): ``Matrix4.makeRotationFromEuler(new Euler(x, y, z,
order))`` (its 3×3 block, copied) and ``Euler.setFromRotationMatrix(m, order)`` of the Matrix4
embedding. ``Euler.order``'s documentation: "three.js uses intrinsic rotations … For 'XYZ' …
the rotation matrix Rx * Ry * Rz", so order ``'ABC'`` is the catalogue's ``abc``; Euler holds
each angle by its axis's name (x, y, z), so the kernels move (α, β, γ) into and out of those
slots (a permutation, no arithmetic). setFromRotationMatrix's outputs are asin ∈ [−π/2, π/2]
(its argument clamped to [−1, 1]) and atan2 ∈ [−π, π], the principal ranges; where
|sin β| ≥ 0.9999999 (β within ~4.5e-4 of ±π/2) it takes its lock branch, the third angle 0
(``euler_range = principal``, ``euler_lock = third_zero``, declared in the hello): a lock
cut-off, far wider than the lock, and the asin loses digits just outside it. The lines each
comes from are in ``CONVENTIONS``.

Conventions, declared in the handshake (``quaternion_order = xyzw``, ``rotation_form = matrix``:
SE(3) elements are 4×4 matrices; the tangent order and the Sim(3) form do not apply to these
ops): gl-matrix stores a quat as [x, y, z, w] (``quat.js``: "Quaternion in the format
XYZW", ``quat.fromValues(x, y, z, w)``), three.js's ``Quaternion.toArray`` / ``fromArray`` use
[x, y, z, w] (``src/math/Quaternion.js``). Both store matrices column-major (gl-matrix's
``mat3.fromValues(m00, m01, …)`` "component in column 0, row 1", likewise mat4; three's
``Matrix3.elements`` "in column-major order", likewise Matrix4), so the driver moves a row-major
matrix's bits into column-major order and back; a permutation, no arithmetic. The axis–angle
calls take (axis, angle) except gl-matrix's ``mat4.fromRotation(out, rad, axis)``; every
rotation is counter-clockwise about the axis (right-handed, as Exp(θu): a quarter turn about
+z takes +x to +y, which the tests check). The sampler's axes are unit to rounding, so the
libraries that assume a unit axis are measured on what they document.

Not offered: gl-matrix ``quat.fromEuler(out, x, y, z, order)``, its only Euler-angle call:
it takes degrees ("Angle to rotate around X axis in degrees"; it multiplies by π/360), so an
adapter would convert radians to degrees (θ·180/π, not exact) before the library's own
rounding, and it returns a quaternion, not a matrix (gl-matrix has no quaternion or matrix to
Euler conversion); gl-matrix ``quat.getAxisAngle`` (2 acos(w) ∈ [0, 2π], the angle of q as given,
not of its w ≥ 0 representative; the docstring: "favors" 270° over −90°), three.js
``Vector4.setAxisAngleFromQuaternion`` (2 acos(w) ∈ [0, 2π] likewise), gl-matrix
``mat3.fromRotation`` (a 2-D rotation in homogeneous coordinates, not SO(3)), three.js
``Quaternion.slerpFlat`` (the same algorithm on flat arrays: one call per op is measured,
``slerpQuaternions``); neither library has a slerp along the arc as given
(S3.slerp). three.js has no quaternion exp or log.

``build`` is what ``make drivers`` recorded (node, V8 and the package version) in
``verify/drivers/build/<name>.json``. ``snippet`` turns a worst input into a Node script that
calls the library exactly as the driver does: it carries the driver's own kernel function,
copied out of ``driver.mjs``, and prints the output's entries with their bits.
"""

from __future__ import annotations

import math
import re
import struct
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from verify.drivers import Driver, build_record

PACKAGE = "verify/drivers/js"
SOURCE = Path(__file__).resolve().parent / "js" / "driver.mjs"
INSTALL = "npm ci (versions pinned by package-lock.json)"

VERSIONS = {"gl-matrix": "3.4.4", "three": "0.188.0"}
DESCRIPTIONS = {
    "gl-matrix": "gl-matrix 3.4.4 (Node), float32 (Float32Array, its default) and float64 "
                 "(setMatrixArrayType(Float64Array)): S3 quat.exp/ln/multiply/invert, "
                 "vec3.transformQuat, quat.slerp (interpolate), quat.setAxisAngle; SO3 "
                 "quat.fromMat3, mat3.fromQuat/multiply/transpose, vec3.transformMat3, "
                 "mat4.fromRotation (from_axis_angle); SE3 mat4.multiply/invert, "
                 "vec3.transformMat4",
    "three": "three.js 0.188.0 (Node), float64: Quaternion.setFromRotationMatrix, "
             "Matrix4.makeRotationFromQuaternion, Matrix3 multiply/transpose, "
             "Vector3.applyMatrix3; Matrix4 multiply/invert, Vector3.applyMatrix4; "
             "Quaternion multiply/invert, Vector3.applyQuaternion, slerpQuaternions "
             "(interpolate), setFromAxisAngle; Matrix4.makeRotationAxis, "
             "Vector4.setAxisAngleFromRotationMatrix (to_axis_angle); "
             "Matrix4.makeRotationFromEuler, Euler.setFromRotationMatrix (from_euler / "
             "to_euler, orders XYZ YXZ ZXY ZYX YZX XZY)",
}
DTYPES = {"gl-matrix": ("float64", "float32"), "three": ("float64",)}
_PREFIX = {"k_glm_": "gl-matrix", "k_three_": "three"}
_SIZES = {"vec3": 3, "quat": 4, "mat3": 9, "mat4": 16, "scalar": 1, "axis": 3, "angle": 1,
          "axis_angle": 4, "euler": 3}
# a d×d matrix's row-major index k is at column-major index _PERM[kind][k] (and back: a
# transpose is its own inverse)
_PERM = {f"mat{d}": tuple((k % d) * d + k // d for k in range(d * d)) for d in (3, 4)}


CONVENTIONS = {
    # (target, group, op): the library call's conventions, each line of ``source`` a line of the
    # installed package (node_modules/<package>/<file>, the code Node runs) it comes from
    ("gl-matrix", "S3", "interpolate"): {
        "call": "quat.slerp(out, a, b, t)", "arguments": "a, b, t",
        "shorter_arc": True, "clamps_t": False,
        "linear_branch": "1 - a·b <= glMatrix.EPSILON (1e-6): (1 - t) a + t b, not normalised",
        "source": (("esm/quat.js", "if (cosom < 0.0) {"),
                   ("esm/quat.js", "if (1.0 - cosom > glMatrix.EPSILON) {"),
                   ("esm/common.js", "export var EPSILON = 0.000001;"))},
    ("gl-matrix", "S3", "from_axis_angle"): {
        "call": "quat.setAxisAngle(out, axis, rad)", "arguments": "axis, angle",
        "normalises_axis": False,
        "source": (("esm/quat.js", "out[0] = s * axis[0];"),)},
    ("gl-matrix", "SO3", "from_axis_angle"): {
        "call": "mat4.fromRotation(out, rad, axis)", "arguments": "angle, axis",
        "normalises_axis": True, "refuses": "an axis shorter than glMatrix.EPSILON (returns null)",
        "source": (("esm/mat4.js", "export function fromRotation(out, rad, axis) {"),
                   ("esm/mat4.js", "var len = Math.sqrt(x * x + y * y + z * z);"),
                   ("esm/mat4.js", "if (len < glMatrix.EPSILON) {"))},
    ("three", "S3", "interpolate"): {
        "call": "Quaternion.slerpQuaternions(qa, qb, t)", "arguments": "qa, qb, t",
        "shorter_arc": True, "clamps_t": False,
        "linear_branch": "dot >= 0.9995: (1 - t) qa + t qb, normalised",
        "source": (("build/three.core.js", "return this.copy( qa ).slerp( qb, t );"),
                   ("build/three.core.js", "if ( dot < 0 ) {"),
                   ("build/three.core.js", "if ( dot < 0.9995 ) {"),
                   ("build/three.core.js", "this.normalize(); // normalize calls "
                                           "_onChangeCallback()"))},
    ("three", "S3", "from_axis_angle"): {
        "call": "Quaternion.setFromAxisAngle(axis, angle)", "arguments": "axis, angle",
        "normalises_axis": False,
        "source": (("build/three.core.js", "* @param {Vector3} axis - The normalized axis."),
                   ("build/three.core.js", "this._x = axis.x * s;"))},
    ("three", "SO3", "from_axis_angle"): {
        "call": "Matrix4.makeRotationAxis(axis, angle)", "arguments": "axis, angle",
        "normalises_axis": False,
        "source": (("build/three.core.js",
                    "* @param {Vector3} axis - The normalized rotation axis."),
                   ("build/three.core.js", "const x = axis.x, y = axis.y, z = axis.z;"))},
    ("three", "SO3", "to_axis_angle"): {
        "call": "Vector4.setAxisAngleFromRotationMatrix(m)", "output": "x, y, z = u; w = θ",
        "angle_range": "[0, π]",
        "thresholds": "skew part < 0.01 entrywise: within 0.1 of I → (1, 0, 0, 0), else θ = π",
        "source": (("build/three.core.js", "this.w = Math.acos( ( m11 + m22 + m33 - 1 ) / 2 );"),
                   ("build/three.core.js", "const epsilon = 0.01,\t\t// margin to allow for "
                                           "rounding errors"),
                   ("build/three.core.js", "epsilon2 = 0.1,\t\t// margin to distinguish "
                                           "between 0 and 180 degrees"),
                   ("build/three.core.js", "this.set( 1, 0, 0, 0 );"),
                   ("build/three.core.js", "angle = Math.PI;"))},
}
"""What each interpolation and axis–angle call assumes (its arguments, whether it normalises
the axis, takes the shorter arc, clamps t, and its branches), as data, with the lines of the
installed library it is read from (the tests check each line is there)."""

THREE_EULER_ORDERS = ("xyz", "yxz", "zxy", "zyx", "yzx", "xzy")
"""three.js's six Euler orders (lower case: the catalogue's sequence names)."""

_THREE_ASIN = {  # order → setFromRotationMatrix's asin line and its lock test, in three.core.js
    "xyz": ("this._y = Math.asin( clamp( m13, -1, 1 ) );", "m13", "this._z = 0;"),
    "yxz": ("this._x = Math.asin( - clamp( m23, -1, 1 ) );", "m23", "this._z = 0;"),
    "zxy": ("this._x = Math.asin( clamp( m32, -1, 1 ) );", "m32", "this._y = 0;"),
    "zyx": ("this._y = Math.asin( - clamp( m31, -1, 1 ) );", "m31", "this._x = 0;"),
    "yzx": ("this._z = Math.asin( clamp( m21, -1, 1 ) );", "m21", "this._x = 0;"),
    "xzy": ("this._z = Math.asin( - clamp( m12, -1, 1 ) );", "m12", "this._y = 0;"),
}
_THREE_ORDER_DOC = (("build/three.core.js", "* three.js uses intrinsic rotations, meaning each "
                     "rotation is performed around"),
                    ("build/three.core.js", "* which equals the rotation matrix `Rx * Ry * Rz`."))
for _seq in THREE_EULER_ORDERS:
    _order = _seq.upper()
    _angles = f"(α, β, γ) = ({', '.join(_seq)}) of Euler(x, y, z, '{_order}')"
    _first = "if" if _seq == "xyz" else "} else if"
    CONVENTIONS[("three", "SO3", f"from_euler_{_seq}")] = {
        "call": f"Matrix4.makeRotationFromEuler(new Euler(x, y, z, '{_order}'))",
        "order": _order, "sequence": f"intrinsic {_seq}: R = R_{_seq[0]} R_{_seq[1]} R_{_seq[2]}",
        "angles": _angles,
        "source": (*_THREE_ORDER_DOC,
                   ("build/three.core.js", f"{_first} ( euler.order === '{_order}' ) {{"))}
    _asin, _entry, _zero = _THREE_ASIN[_seq]
    CONVENTIONS[("three", "SO3", f"to_euler_{_seq}")] = {
        "call": f"Euler.setFromRotationMatrix(m, '{_order}')",
        "order": _order, "angles": _angles,
        "euler_range": "principal", "euler_lock": "third_zero",
        "lock_cutoff": f"|{_entry}| >= 0.9999999: the lock branch (the third angle 0)",
        "clamps": f"the asin argument {_entry} to [-1, 1]",
        "source": (("build/three.core.js", f"case '{_order}':"),
                   ("build/three.core.js", _asin),
                   ("build/three.core.js", f"if ( Math.abs( {_entry} ) < 0.9999999 ) {{"),
                   ("build/three.core.js", _zero))}
del _seq, _order, _angles, _first, _asin, _entry, _zero


def _build(name: str) -> dict:
    declared = {"language": "JavaScript (Node)", "package": PACKAGE, "install": INSTALL,
                "make": f"make -C {PACKAGE}"}
    return build_record(name, declared, "node")


DRIVERS = [
    Driver(name, "JavaScript", name, description=description, build=_build(name))
    for name, description in DESCRIPTIONS.items()
]

# ----------------------------------------------------------------------------------------------
# The driver's op table and kernels, read from driver.mjs itself (so a reproducer is the code
# the driver runs, not a copy that could drift).

_OP_LINE = re.compile(r"op\('(\w+)', '(\w+)', \[([^\]]*)\], '(\w+)', (k_\w+)\)")


def _source() -> str:
    return SOURCE.read_text(encoding="utf-8")


def _table(target_name: str) -> dict[tuple[str, str], tuple[tuple[str, ...], str, str]]:
    """(group, op) → (input kinds, output kind, kernel function name) of a JS driver target."""
    if target_name not in DESCRIPTIONS:
        raise KeyError(f"{target_name!r} is not a JavaScript driver target "
                       f"(known: {', '.join(DESCRIPTIONS)})")
    table = {}
    for group, op, inputs, output, kernel in _OP_LINE.findall(_source()):
        prefix = next(p for p in _PREFIX if kernel.startswith(p))
        if _PREFIX[prefix] == target_name:
            kinds = tuple(k.strip().strip("'") for k in inputs.split(","))
            table[(group, op)] = (kinds, output, kernel)
    return table


def ops_of(target_name: str) -> list[tuple[str, str]]:
    """The (group, op) pairs ``snippet`` can write for a JavaScript driver target."""
    return list(_table(target_name))


def kernel_source(name: str) -> str:
    """The function ``name`` of driver.mjs with the comment lines right above it."""
    lines = _source().splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith(f"function {name}(")), None)
    if start is None:
        raise KeyError(f"{SOURCE} has no function {name}")
    end = next(i for i in range(start, len(lines)) if lines[i] == "}")
    first = start
    while first > 0 and lines[first - 1].startswith("//"):
        first -= 1
    return "\n".join(lines[first:end + 1])


def _bits(text: str, dtype: str) -> int:
    value = float.fromhex(text) if text not in ("inf", "-inf", "nan") else float(text)
    if dtype == "float64":
        return struct.unpack("<Q", struct.pack("<d", value))[0]
    single = np.float32(value)
    if not (math.isnan(value) or float(single) == value):
        raise ValueError(f"{text} is not a float32 value")
    return int(np.array(single, dtype="<f4").view("<u4"))


def snippet(target_name: str, group: str, op: str, dtype: str,
            inputs_hex: Sequence[Sequence[str]]) -> str:
    """A Node ES module reproducing ``group.op`` of the JavaScript driver ``target_name`` on the
    exact input ``inputs_hex`` (one list of hex floats per input, row-major as the runner's
    reproducers hold them); it prints the output's entries row-major, each as a JS number and
    as its bits in hex."""
    table = _table(target_name)
    if (group, op) not in table:
        raise KeyError(f"the {target_name} driver does not offer {group}.{op}")
    if dtype not in ("float64", "float32"):
        raise ValueError(f"dtype {dtype!r}; expected float64 or float32")
    if dtype not in DTYPES[target_name]:
        raise ValueError(f"{target_name} offers float64 only (three.js computes in JS numbers)")
    kinds, output, kernel = table[(group, op)]
    if len(inputs_hex) != len(kinds):
        raise ValueError(f"{group}.{op} takes {len(kinds)} input(s), got {len(inputs_hex)}")
    f64 = dtype == "float64"
    width = 16 if f64 else 8
    lines = [f"// {target_name}: {group}.{op} in {dtype}, as {PACKAGE}/driver.mjs calls it.",
             f"// npm install {target_name}@{VERSIONS[target_name]} && node repro.mjs"]
    if target_name == "gl-matrix":
        lines.append("import { glMatrix, mat3, mat4, quat, vec3 } from 'gl-matrix';")
        lines += ["", "glMatrix.setMatrixArrayType(Float64Array);" if f64 else
                  "glMatrix.setMatrixArrayType(Float32Array);  // gl-matrix's default"]
        array = "glMatrix.ARRAY_TYPE"
    else:
        lines += ["import * as THREE from 'three';", ""]
        array = "Float64Array"
    float, uint = ("Float64Array", "BigUint64Array") if f64 else ("Float32Array", "Uint32Array")
    lines.append(f"const exact = (...bits) => new {float}(new {uint}(bits).buffer);")
    lines.append("")
    names = []
    for k, (kind, values) in enumerate(zip(kinds, inputs_hex)):
        if len(values) != _SIZES[kind]:
            raise ValueError(f"{group}.{op} input {k} has {_SIZES[kind]} values, "
                             f"got {len(values)}")
        order = _PERM.get(kind, range(len(values)))
        items = [(str(values[j]), _bits(str(values[j]), dtype)) for j in order]
        note = (" (column-major, as the library stores it)" if kind in _PERM else "")
        lines.append(f"// input {k}: {kind}{note}")
        body = "\n".join(f"  0x{b:0{width}x}{'n' if f64 else ''},  // {h}" for h, b in items)
        lines += [f"const in{k} = exact(\n{body}\n);"]
        names.append(f"in{k}")
    lines += ["", *kernel_source(kernel).splitlines(), ""]
    lines.append(f"const out = new {array}({_SIZES[output]});")
    lines.append(f"{kernel}({', '.join(names)}, out);")
    order = list(_PERM.get(output, range(_SIZES[output])))
    lines += [f"const bits = new {uint}(out.buffer);",
              f"for (const i of {order}) {{  // the entries, row-major",
              f"  console.log(`${{out[i]}}  0x${{bits[i].toString(16).padStart({width}, '0')}}`);",
              "}", ""]
    return "\n".join(lines)
