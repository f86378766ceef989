"""The Java driver (``verify/drivers/java``): two targets, Apache Commons Math 3.6.1
(``commons-math``: ``commons-math3``) and Apache Commons Geometry 1.0 (``commons-geometry``:
``commons-geometry-euclidean``), both pinned in ``pom.xml`` and built by Maven into one jar,
float64 only (Java doubles; neither library has a float path).

``commons-math`` serves ``org.apache.commons.math3.geometry.euclidean.threed.Rotation``: SO(3)
to_quaternion (the matrix constructor ``new Rotation(double[][] m, 1e-10)``: its iterative
orthogonality correction, then ``mat2quat``), SO(3) from_quaternion and S³ adjoint
(``new Rotation(q0, q1, q2, q3, true).getMatrix()``: needsNormalization = true, as the
catalogue's R(q/‖q‖)), S³ compose (``applyTo(Rotation)``, i.e. ``compose(r,
VECTOR_OPERATOR)``), inverse (``revert()``) and act (``applyTo(Vector3D)``); and, from
``org.apache.commons.math3.linear``, SO(3) compose / inverse / act by
``Array2DRowRealMatrix.multiply`` / ``transpose`` / ``operate``. ``_table()`` is the mapping,
as data, read from ``Driver.java`` itself; the kernels there are what the driver runs.

Conventions (declared in the driver's hello; ``CONVENTION`` and ``QUATERNION_SENSE`` here):
``Rotation(q0, q1, q2, q3, …)`` puts the scalar part first ("We put the scalar part as the
first component", its Javadoc), so quaternion_order = wxyz, and ``getMatrix()`` is the matrix
acting on column vectors as ``applyTo(Vector3D)`` does (both in ``Rotation.java``: row 0 of
getMatrix is (2(q0²+q1²)−1, 2(q1q2+q0q3), 2(q1q3−q0q2)), the x of applyTo the same sum). But
for one rotation its quaternion is the conjugate of Hamilton's, the catalogue's:
``getMatrix()[0][1] = 2 (q1 q2 + q0 q3)`` where Hamilton's R(q)[0][1] = 2 (x y − w z), and the
axis–angle constructor with ``VECTOR_OPERATOR`` sets (q1, q2, q3) = −sin(θ/2) u. Its product
(``composeInternal``: r ⊗ this in Hamilton's formula) is therefore the conjugate one:
conj(q) ⊗ conj(p) = conj(p ⊗ q). So the driver negates the vector part of each quaternion going
into Commons Math and of each coming out (``QUATERNION_SENSE``): sign flips, exact; matrices
are passed as they are (``double[][]`` rows, row-major). ``revert()`` is (−q0, q1, q2, q3),
the inverse rotation as −q̄: the driver negates it whole, so S³ inverse is sign flips only (it
tests that bits pass). ``to_quaternion``'s output is negated where q0 < 0 (``mat2quat``'s
branches other than trace > −0.19 may give q0 < 0; the catalogue's is w ≥ 0). The matrix
constructor's threshold is 1e-10 (``THRESHOLD``), the value of the example in Rotation's class
Javadoc; for a rotation rounded to float64 the correction's squared Frobenius norm is ~1e-32,
so one step of the correction is taken for any threshold above that.

Not offered (no catalogue op they map onto without the driver's own arithmetic; they wait for
the axis–angle ops): ``new Rotation(Vector3D axis, double angle, RotationConvention)``,
``getAxis(RotationConvention)``, ``getAngle()`` (S³/SO(3) exp and log would need the driver to
take φ's norm and direction, or multiply the angle into the axis). Commons Math 3.6.1 has no
quaternion exp or log (``complex.Quaternion`` has none), nor SE(3).

``commons-geometry`` serves ``org.apache.commons.geometry.euclidean.threed.rotation.
QuaternionRotation`` (kernels and op table in ``Geometry.java``): S³ compose (``multiply``),
inverse (``inverse()``), act (``apply(Vector3D)``), adjoint and SO(3) from_quaternion
(``toMatrix()``, the linear part of the AffineTransformMatrix3D it returns) and S³ interpolate
(``slerp(end).apply(t)``: commons-numbers' ``Slerp`` negates the end when the dot product is
negative, the shorter arc, so it is the catalogue's interpolate, not its slerp); SO(3) compose,
inverse and act are ``AffineTransformMatrix3D`` ``multiply`` / ``linearTranspose`` /
``applyVector`` on the matrix (translation 0). Its quaternion is Hamilton's
(``Quaternion.multiply``'s formula, ``QuaternionRotation.toMatrix()``'s m10 = 2 (xy + zw)), scalar
first (``QuaternionRotation.of(w, x, y, z)``), so quaternions pass as they are
(``GEOMETRY_SENSE``); ``of`` normalises and takes the w ≥ 0 representative ("positive polar
form", ``Quaternion.positivePolarForm``), as does every QuaternionRotation returned, so an S³
output may be −q of the catalogue's (compared with the closer of ±q, flagged ``SIGN_FLIP``).
Not offered: exp (``fromAxisAngle(axis, angle)`` takes an axis and an angle: the driver would
split φ), log (``getAxis()`` and ``getAngle()``: the driver would multiply them), SO(3)
to_quaternion (the matrix → quaternion conversion, ``orthogonalRotationMatrixToQuaternion``, is
private; ``createBasisRotation`` reaches it only from two Gram–Schmidt-orthonormalised basis
vectors, another function of a matrix that is not exactly orthogonal), S³ slerp along the arc
as given (none), SO(3) interpolate (none), and no rplus / rminus (no exp or log).

``build`` is what ``make drivers`` recorded (the JVM and the library version) in
``verify/drivers/build/<target>.json``. ``snippet`` turns a worst input into a Java program
(``Repro.java``) that calls Commons Math exactly as the driver does: it carries the driver's
kernel method, copied out of ``Driver.java``, and prints each output entry with its bits.
"""

from __future__ import annotations

import math
import re
import struct
from collections.abc import Sequence
from pathlib import Path

from reference import ops as catalogue
from reference.conventions import Convention
from verify.drivers import Driver, build_record

PACKAGE = "verify/drivers/java"
_SOURCES = (Path(__file__).resolve().parent / "java" / "src" / "main" / "java" / "org"
            / "lieverify" / "driver")
SOURCE = _SOURCES / "Driver.java"
GEOMETRY_SOURCE = _SOURCES / "Geometry.java"
POM = Path(__file__).resolve().parent / "java" / "pom.xml"
NAME = "commons-math"
GEOMETRY = "commons-geometry"
INSTALL = ("mvn -q -B package (commons-math3, commons-geometry-euclidean and every plugin "
           "pinned by pom.xml)")

CONVENTION = Convention(quaternion_order="wxyz")
"""Rotation(q0, q1, q2, q3): the scalar part first; matrices are double[][] rows."""

QUATERNION_SENSE = "conjugate"
"""Commons Math's quaternion of a rotation is the conjugate of Hamilton's (the catalogue's):
the driver negates (q1, q2, q3) on the way in and out."""

GEOMETRY_CONVENTION = Convention(quaternion_order="wxyz")
"""QuaternionRotation.of(w, x, y, z): "@param w quaternion scalar component" (its Javadoc, in
commons-geometry-euclidean's ``threed/rotation/QuaternionRotation.java``); matrices are the
row-major linear part of ``AffineTransformMatrix3D.of(double...)`` / ``toArray()`` ("arr[0],
arr[1], arr[2], arr[3]" the first row, its Javadoc)."""

GEOMETRY_SENSE = "hamilton"
"""Commons Geometry's QuaternionRotation quaternion is Hamilton's, passed as it is:
commons-numbers' ``Quaternion.multiply`` (``Quaternion.java``: w = q1a q2a − q1b q2b − …,
x = q1a q2b + q1b q2a + q1c q2d − q1d q2c) and ``QuaternionRotation.toMatrix()``
(m10 = 2 (xy + zw), as Hamilton's R(q)); the conformance check confirms it."""

SLERP_LINEAR_DOT = 0.9995
"""commons-numbers' ``Slerp.MAX_DOT_THRESHOLD`` (``quaternion/Slerp.java``): above this dot
product of the ends (after the sign flip) it interpolates linearly and normalises, i.e. for
ends less than 2 acos(0.9995) ≈ 0.0632 rad of rotation apart."""

THRESHOLD = 1.0e-10
"""The matrix constructor's convergence threshold (Rotation's Javadoc example)."""

DESCRIPTION = ("Apache Commons Math 3.6.1 (Java), float64: geometry.euclidean.threed.Rotation "
               "SO3 to_quaternion (new Rotation(double[][], 1e-10)), from_quaternion and S3 "
               "adjoint (getMatrix()), S3 compose (applyTo(Rotation)), inverse (revert()), act "
               "(applyTo(Vector3D)); SO3 compose/inverse/act (linear.Array2DRowRealMatrix "
               "multiply/transpose/operate)")

GEOMETRY_DESCRIPTION = (
    "Apache Commons Geometry 1.0 (Java), float64: euclidean.threed.rotation.QuaternionRotation "
    "S3 compose (multiply), inverse (inverse()), act (apply(Vector3D)), adjoint and SO3 "
    "from_quaternion (toMatrix()), interpolate (slerp(end).apply(t), the shorter arc); SO3 "
    "compose/inverse/act (AffineTransformMatrix3D multiply/linearTranspose/applyVector)")

_OP = re.compile(r'op\("(\w+)", "(\w+)", [^;]*?in -> (k_\w+)\(', re.S)


def _path(target_name: str) -> Path:
    """The source file holding ``target_name``'s kernels and op table."""
    if target_name not in _TARGETS:
        raise KeyError(f"{target_name!r} is not a Java driver target (known: "
                       f"{', '.join(_TARGETS)})")
    return _TARGETS[target_name]["source"]


def _source(target_name: str = NAME) -> str:
    path = _path(target_name)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: the Java driver's source is not in this "
                                "installation (a wheel carries no driver sources)") from None


def pinned_version(target_name: str = NAME) -> str:
    """The library version pom.xml pins for ``target_name`` (commons-math3's by default)."""
    prop = _TARGETS[target_name]["property"]
    m = re.search(rf"<{re.escape(prop)}>([^<]+)</{re.escape(prop)}>",
                  POM.read_text(encoding="utf-8"))
    if m is None:
        raise RuntimeError(f"{POM} pins no {prop}")
    return m.group(1)


def _build(name: str) -> dict:
    declared = {"language": "Java", "package": PACKAGE, "install": INSTALL,
                "make": f"make -C {PACKAGE}"}
    return build_record(name, declared, "java")


_TARGETS = {
    NAME: {"source": SOURCE, "property": "commons-math3.version",
           "library": "Apache Commons Math", "jars": ("commons-math3-{v}.jar",),
           "imports": ("org.apache.commons.math3.geometry.euclidean.threed.Rotation",
                       "org.apache.commons.math3.geometry.euclidean.threed.Vector3D",
                       "org.apache.commons.math3.linear.Array2DRowRealMatrix"),
           "note": ["Quaternions (w, x, y, z) are",
                    "// Hamilton's; Rotation's quaternion is their conjugate, hence the sign "
                    "flips."]},
    GEOMETRY: {"source": GEOMETRY_SOURCE, "property": "commons-geometry.version",
               "library": "Apache Commons Geometry",
               # and what it depends on, at the versions its pom fixes (commons-numbers 1.0)
               "jars": ("commons-geometry-euclidean-{v}.jar", "commons-geometry-core-{v}.jar",
                        "commons-numbers-core-1.0.jar", "commons-numbers-arrays-1.0.jar",
                        "commons-numbers-angle-1.0.jar", "commons-numbers-quaternion-1.0.jar"),
               "imports": ("org.apache.commons.geometry.euclidean.threed."
                           "AffineTransformMatrix3D",
                           "org.apache.commons.geometry.euclidean.threed.Vector3D",
                           "org.apache.commons.geometry.euclidean.threed.rotation."
                           "QuaternionRotation",
                           "org.apache.commons.numbers.quaternion.Quaternion"),
               "note": ["Quaternions (w, x, y, z) are",
                        "// Hamilton's, as QuaternionRotation's: they pass as they are."]},
}

DRIVERS = [Driver(NAME, "Java", NAME, description=DESCRIPTION, build=_build(NAME)),
           Driver(GEOMETRY, "Java", GEOMETRY, description=GEOMETRY_DESCRIPTION,
                  build=_build(GEOMETRY))]


def _table(target_name: str = NAME) -> dict[tuple[str, str], str]:
    """(group, op) → the kernel method of the target's source (Driver.java for commons-math,
    Geometry.java for commons-geometry) serving it (its comment says which library call); read
    when asked, so that an installation without the driver's source (a wheel) still imports
    this module."""
    return {(g, o): k for g, o, k in _OP.findall(_source(target_name))}


def ops_of(target_name: str) -> list[tuple[str, str]]:
    """The (group, op) pairs ``snippet`` can write for the Java driver target."""
    return list(_table(target_name))


def kernel_source(name: str, target_name: str = NAME) -> str:
    """The method ``name`` of the target's source with the comment lines right above it."""
    lines = _source(target_name).splitlines()
    start = next((i for i, ln in enumerate(lines)
                  if ln.startswith(f"  static double[] {name}(")), None)
    if start is None:
        raise KeyError(f"{_path(target_name)} has no method {name}")
    end = next(i for i in range(start, len(lines)) if lines[i] == "  }")
    first = start
    while first > 0 and lines[first - 1].startswith("  //"):
        first -= 1
    return "\n".join(lines[first:end + 1])


def _literal(text: str) -> str:
    """A Java expression for the exact double of the hex float ``text`` (Python's float.hex),
    by its bit pattern, with the hex float as a comment."""
    value = float.fromhex(text) if text not in ("inf", "-inf", "nan") else float(text)
    bits = struct.unpack("<Q", struct.pack("<d", value))[0]
    shown = value.hex() if math.isfinite(value) else text
    return f"Double.longBitsToDouble(0x{bits:016x}L) /* {shown} */"


def snippet(target_name: str, group: str, op: str, dtype: str,
            inputs_hex: Sequence[Sequence[str]]) -> str:
    """Java source (``Repro.java``, compiled against the library's jars) reproducing
    ``group.op`` of the Java driver target on the exact input ``inputs_hex`` (one list of hex
    floats per input, row-major as the runner's reproducers hold them); it prints the output's
    entries, one a line, each as Java prints the double and as its bits."""
    table = _table(target_name)
    spec = _TARGETS[target_name]
    if (group, op) not in table:
        raise KeyError(f"the {target_name} driver does not offer {group}.{op}")
    if dtype != "float64":
        raise ValueError(f"{spec['library']} offers float64 only, not {dtype!r}")
    sizes = catalogue.input_sizes(group, op, CONVENTION)
    if len(inputs_hex) != len(sizes):
        raise ValueError(f"{group}.{op} takes {len(sizes)} input(s), got {len(inputs_hex)}")
    kernel = table[(group, op)]
    version = pinned_version(target_name)
    jars = ":".join(j.format(v=version) for j in spec["jars"])
    lines = [
        f"// {spec['library']} {version}: {group}.{op} in float64, as {PACKAGE} calls it",
        f"// (the kernel below is copied from its {_path(target_name).name}). "
        + spec["note"][0],
        spec["note"][1],
        f"// javac -cp {jars} Repro.java && java -cp {jars}:. Repro",
        *(f"import {name};" for name in spec["imports"]),
        "",
        "public final class Repro {",
        kernel_source(kernel, target_name),
        "",
        "  public static void main(String[] args) {",
    ]
    names = []
    for k, (size, values) in enumerate(zip(sizes, inputs_hex)):
        if len(values) != size:
            raise ValueError(f"{group}.{op} input {k} has {len(values)} values, "
                             f"expected {size}")
        items = "".join(f"        {_literal(str(v))},\n" for v in values)
        lines.append(f"    double[] in{k} = {{\n{items}    }};")
        names.append(f"in{k}")
    lines += [
        f"    double[] out = {kernel}({', '.join(names)});",
        "    for (double v : out) {",
        '      System.out.println(v + "  " + String.format("0x%016x", '
        "Double.doubleToRawLongBits(v)));",
        "    }",
        "  }",
        "}",
        "",
    ]
    return "\n".join(lines)
