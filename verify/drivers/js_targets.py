"""The JavaScript drivers (``verify/drivers/js``): one Node script, ``driver.mjs``, serving two
npm packages, pinned by ``package-lock.json`` and installed by ``npm ci`` (``make drivers``).

``gl-matrix`` serves gl-matrix 3.4.4 in float32 (its default ``ARRAY_TYPE``, Float32Array) and
float64 (after ``glMatrix.setMatrixArrayType(Float64Array)``); the library computes in double
either way and rounds on storing into its arrays. Offered: S³ exp (``quat.exp`` of the pure
quaternion (φ/2, 0)), log (2 ``quat.ln(q)``'s vector part, q → −q where w < 0), compose
(``quat.multiply``), inverse (``quat.invert``), act (``vec3.transformQuat``); SO(3)
to_quaternion (``quat.fromMat3``, negated where w < 0), from_quaternion (``mat3.fromQuat``),
compose (``mat3.multiply``), inverse (``mat3.transpose``), act (``vec3.transformMat3``);
SE(3) compose (``mat4.multiply``), inverse (``mat4.invert``, the general inverse by cofactors; a
zero determinant, where it returns null, is raised), act (``vec3.transformMat4``).

``three`` serves three.js 0.188.0 in float64 (JS numbers; there is no float32 path): SO(3)
to_quaternion (``Quaternion.setFromRotationMatrix`` of the Matrix4 embedding, negated where
w < 0), from_quaternion (``Matrix4.makeRotationFromQuaternion``, its 3×3 block), compose /
inverse / act (``Matrix3.multiply`` / ``transpose``, ``Vector3.applyMatrix3``); SE(3) compose /
inverse / act (``Matrix4.multiply`` / ``invert``, the general inverse, ``Vector3.applyMatrix4``);
S³ compose (``Quaternion.multiply``), inverse (``Quaternion.invert``, the conjugate), act
(``Vector3.applyQuaternion``).

Conventions, declared in the handshake (``quaternion_order = xyzw``, ``rotation_form = matrix``:
SE(3) elements are 4×4 matrices; the tangent order and the Sim(3) form do not apply to these
ops): gl-matrix stores a quat as [x, y, z, w] (``quat.js``: "Quaternion in the format
XYZW", ``quat.fromValues(x, y, z, w)``), three.js's ``Quaternion.toArray`` / ``fromArray`` use
[x, y, z, w] (``src/math/Quaternion.js``). Both store matrices column-major (gl-matrix's
``mat3.fromValues(m00, m01, …)`` "component in column 0, row 1", likewise mat4; three's
``Matrix3.elements`` "in column-major order", likewise Matrix4), so the driver moves a row-major
matrix's bits into column-major order and back; a permutation, no arithmetic.

Not offered (no catalogue op they map onto without the driver's own arithmetic; they wait for
the axis–angle ops): gl-matrix ``quat.setAxisAngle`` / ``getAxisAngle``, three.js
``Quaternion.setFromAxisAngle`` and ``Matrix4.makeRotationAxis``. three.js has no quaternion
exp or log.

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
                 "vec3.transformQuat; SO3 quat.fromMat3, mat3.fromQuat/multiply/transpose, "
                 "vec3.transformMat3; SE3 mat4.multiply/invert, vec3.transformMat4",
    "three": "three.js 0.188.0 (Node), float64: Quaternion.setFromRotationMatrix, "
             "Matrix4.makeRotationFromQuaternion, Matrix3 multiply/transpose, "
             "Vector3.applyMatrix3; Matrix4 multiply/invert, Vector3.applyMatrix4; "
             "Quaternion multiply/invert, Vector3.applyQuaternion",
}
DTYPES = {"gl-matrix": ("float64", "float32"), "three": ("float64",)}
_PREFIX = {"k_glm_": "gl-matrix", "k_three_": "three"}
_SIZES = {"vec3": 3, "quat": 4, "mat3": 9, "mat4": 16}
# a d×d matrix's row-major index k is at column-major index _PERM[kind][k] (and back: a
# transpose is its own inverse)
_PERM = {f"mat{d}": tuple((k % d) * d + k // d for k in range(d * d)) for d in (3, 4)}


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
