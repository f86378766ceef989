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

Axis–angle (``RotationConvention.java``: VECTOR_OPERATOR "the rotation moves vectors with respect
to a fixed reference frame", a 90° rotation about Z takes PLUS_I to PLUS_J, "the vector rotates
counterclockwise": the catalogue's Exp(θu); FRAME_TRANSFORM is the same call with −θ):
SO(3) and S³ from_axis_angle are ``new Rotation(Vector3D axis, double angle, VECTOR_OPERATOR)``
(``Rotation.java``: halfAngle = −θ/2 for VECTOR_OPERATOR, coeff = sin(halfAngle) /
axis.getNorm(), so the axis is normalised and a zero norm raises), ``getMatrix()`` / the
quaternion with its vector part negated as everywhere; SO(3) and S³ to_axis_angle are
``getAxis(VECTOR_OPERATOR)`` and ``getAngle()`` of the matrix constructor's rotation / of
``new Rotation(q0, −q1, −q2, −q3, true)``: ``getAngle`` is "between 0 and π" (2 asin(‖v‖) where
|q0| > 0.1, else 2 acos(|q0|)) and ``getAxis`` takes the sign that goes with it (q0 < 0 flips
it), so (u, θ) is the w ≥ 0 representative's, the catalogue's [u, θ]; where
q1² + q2² + q3² is exactly 0 (underflowing below |v| ≈ 1.5e-162) the axis is +x.

Euler angles (``EULER_ORDERS``: all 12 RotationOrders, XYZ … ZYZ): SO(3) from_euler_<seq> is
``new Rotation(RotationOrder.<SEQ>, VECTOR_OPERATOR, α, β, γ).getMatrix()``: "order of rotations
to compose, from left to right (i.e. we will use r1.compose(r2.compose(r3, convention),
convention))", and ``compose(r, VECTOR_OPERATOR)`` applies r first, so the matrix is R1·R2·R3,
the catalogue's intrinsic ``<seq>`` with the angles as given (the conformance check confirms
it; FRAME_TRANSFORM is not offered: one mapping per op). SO(3) to_euler_<seq> is
``getAngles(RotationOrder.<SEQ>, VECTOR_OPERATOR)`` of the matrix constructor's rotation (the
only way from a matrix to a Rotation, as for to_quaternion): its Javadoc's choices are "the
second angle is between -π/2 and π/2" (Cardan, by asin) or "between 0 and π" (Euler, by acos),
the others atan2's, the catalogue's ``principal`` ranges. Where the sine (cosine) of the second
angle it reads is beyond ±0.9999999999 (``SINGULARITY``: β within ~1.4e-5 of the lock, and
for a proper sequence near the identity too) it throws ``CardanEulerSingularityException``;
the kernel catches that exception only, for that point, and returns NaN for it, so the rest of
the batch is measured and the point fails as ``nan`` (the error names no other reason). The
lock choice (``euler_lock``, declared at its default, ``third_zero``) is never put to the
test: the library gives no angles at the lock.

Not offered: S³/SO(3) exp and log by way of the axis–angle calls (the driver would take φ's
norm and direction, or multiply the angle into the axis); ``getAxis()`` / ``new Rotation(axis,
angle)`` without a convention (deprecated aliases of VECTOR_OPERATOR's). Commons Math 3.6.1 has
no quaternion exp, log or slerp (``complex.Quaternion`` has none), nor SE(3).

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
S³ from_axis_angle is ``QuaternionRotation.fromAxisAngle(axis, angle)`` (its Javadoc: "Rotation
direction follows the right-hand rule"; ``axis.normalize()``, which throws for a zero norm, then
cos(θ/2), sin(θ/2) u, then ``of``: in positive polar form, so again compared with ±q), SO(3)
from_axis_angle its ``toMatrix()``; S³ to_axis_angle is ``getAxis()`` (the vector part
normalised, +x where it cannot be) and ``getAngle()`` (``2 * Math.acos(quat.getW())``, "in the
range [0, pi]" as w ≥ 0), the catalogue's [u, θ] of the w ≥ 0 representative.
SO(3) from_euler_<seq> (the 12 ``AxisSequence`` of the same names) is
``QuaternionRotation.fromAxisAngleSequence(AxisAngleSequence.createRelative(axes, α, β, γ))``
and its ``toMatrix()``: ``AxisReferenceFrame.RELATIVE`` is "intrinsic rotations" (its Javadoc),
the product q1·q2·q3 of the three ``fromAxisAngle`` quaternions, so the catalogue's ``<seq>``
with the angles as given; our element is the matrix ``toMatrix()`` computes from that
product's quaternion (one documented path: there is no Euler-to-matrix call). ABSOLUTE (the
extrinsic spelling, q3·q2·q1) is not offered: one mapping per op, the intrinsic one.
Not offered: to_euler (``toAxisAngleSequence`` starts from a QuaternionRotation, and a matrix
reaches one only through the private matrix conversion, as for to_quaternion below; its
``getAngles`` would show a lock cut-off, ``AXIS_ANGLE_SINGULARITY_THRESHOLD`` = 0.9999999999,
past which it returns ±π/2 (0, π) and the third angle 0), exp (``fromAxisAngle(axis, angle)``
takes an axis and an angle: the driver would split φ), log (``getAxis()`` and ``getAngle()``:
the driver would multiply them), SO(3)
to_quaternion and to_axis_angle (the matrix → quaternion conversion,
``orthogonalRotationMatrixToQuaternion``, is private; ``createBasisRotation`` reaches it only
from two Gram–Schmidt-orthonormalised basis vectors, another function of a matrix that is not
exactly orthogonal), S³ slerp along the arc as given (none), SO(3) interpolate (none), and no
rplus / rminus (no exp or log).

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

AXIS_ANGLE_CONVENTION = "VECTOR_OPERATOR"
"""The RotationConvention the commons-math axis–angle kernels pass: "the rotation moves vectors
with respect to a fixed reference frame … the vector rotates counterclockwise"
(``RotationConvention.java``), i.e. Exp(θu); FRAME_TRANSFORM would be Exp(−θu)."""

CONVENTIONS = {
    # (target, group, op): the library call, its arguments, what it does with the axis and the
    # angle, and the lines of the library's source (commons-math3 3.6.1 /
    # commons-geometry-euclidean 1.0) they are read from
    (NAME, "SO3", "from_axis_angle"): {
        "call": "new Rotation(axis, angle, VECTOR_OPERATOR).getMatrix()",
        "arguments": "axis, angle", "normalises_axis": True, "refuses": "a zero axis",
        "source": (("Rotation.java", "double halfAngle = convention == "
                    "RotationConvention.VECTOR_OPERATOR ? -0.5 * angle : +0.5 * angle;"),
                   ("Rotation.java", "double coeff = FastMath.sin(halfAngle) / norm;"))},
    (NAME, "S3", "from_axis_angle"): {
        "call": "new Rotation(axis, angle, VECTOR_OPERATOR).getQ0..getQ3, conjugated",
        "arguments": "axis, angle", "normalises_axis": True, "refuses": "a zero axis",
        "source": (("Rotation.java", "q1 = coeff * axis.getX();"),)},
    (NAME, "SO3", "to_axis_angle"): {
        "call": "new Rotation(m, 1e-10).getAxis(VECTOR_OPERATOR), getAngle()",
        "angle_range": "[0, π]", "zero_axis": "+x where q1² + q2² + q3² == 0",
        "source": (("Rotation.java", "* @return angle of the rotation (between 0 and &pi;)"),
                   ("Rotation.java", "if (squaredSine == 0) {"))},
    (NAME, "S3", "to_axis_angle"): {
        "call": "new Rotation(q0, -q1, -q2, -q3, true).getAxis(VECTOR_OPERATOR), getAngle()",
        "angle_range": "[0, π]", "zero_axis": "+x where q1² + q2² + q3² == 0",
        "source": (("Rotation.java", "if (q0 < 0) {"),
                   ("Rotation.java", "return 2 * FastMath.asin(FastMath.sqrt(q1 * q1 + q2 * q2 "
                    "+ q3 * q3));"))},
    (GEOMETRY, "S3", "from_axis_angle"): {
        "call": "QuaternionRotation.fromAxisAngle(axis, angle)", "arguments": "axis, angle",
        "normalises_axis": True, "refuses": "a zero or non-finite axis, a non-finite angle",
        "output": "positive polar form (w ≥ 0)",
        "source": (("QuaternionRotation.java", "final Vector3D normAxis = axis.normalize();"),
                   ("QuaternionRotation.java", "return of(w, x, y, z);"))},
    (GEOMETRY, "SO3", "from_axis_angle"): {
        "call": "QuaternionRotation.fromAxisAngle(axis, angle).toMatrix()",
        "arguments": "axis, angle", "normalises_axis": True,
        "source": (("QuaternionRotation.java", "* Rotation direction follows the right-hand "
                    "rule, meaning that if one"),)},
    (GEOMETRY, "S3", "to_axis_angle"): {
        "call": "QuaternionRotation.of(w, x, y, z).getAxis(), getAngle()",
        "angle_range": "[0, π]", "zero_axis": "+x where the vector part cannot be normalised",
        "source": (("QuaternionRotation.java", "return 2 * Math.acos(quat.getW());"),
                   ("QuaternionRotation.java", "Vector3D.Unit.PLUS_X;"))},
}
"""What each axis–angle call of the Java targets assumes, as data, with the source lines it is
read from (``kernel`` comments in Driver.java / Geometry.java say the same; the tests check each
call is the one the driver's hello names, and its behaviour)."""

EULER_ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz",
                "zyz")
"""The sequences both targets serve, by RotationOrder / AxisSequence of the same name."""

SINGULARITY = 0.9999999999
"""getAngles throws CardanEulerSingularityException where the sine (Cardan) or cosine (Euler)
of the second angle, as it reads it, is beyond ±this: β within ~1.4e-5 of the lock."""

_CARDAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
for _seq in EULER_ORDERS:
    _order = _seq.upper()
    _cardan = _seq in _CARDAN
    CONVENTIONS[(NAME, "SO3", f"from_euler_{_seq}")] = {
        "call": f"new Rotation(RotationOrder.{_order}, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
        "sequence": f"intrinsic {_seq}: R = R1 R2 R3 (VECTOR_OPERATOR)", "angles": "as given",
        "source": (("Rotation.java", "* @param order order of rotations to compose, from left "
                    "to right"),
                   ("Rotation.java", "Rotation composed = r1.compose(r2.compose(r3, "
                    "convention), convention);"),
                   ("RotationConvention.java", "* to a fixed reference frame."))}
    CONVENTIONS[(NAME, "SO3", f"to_euler_{_seq}")] = {
        "call": f"new Rotation(m, 1e-10).getAngles(RotationOrder.{_order}, VECTOR_OPERATOR)",
        "angles": "as given", "euler_range": "principal",
        "euler_lock": "never returned: CardanEulerSingularityException (NaN from the driver)",
        "singularity": f"|{'sin' if _cardan else 'cos'} β| > {SINGULARITY!r}",
        "source": (("Rotation.java", "} else { // last possibility is ZYZ" if _seq == "zyz"
                    else f"if (order == RotationOrder.{_order}) {{" if _seq == "xyz"
                    else f"}} else if (order == RotationOrder.{_order}) {{"),
                   ("Rotation.java", "*   second angle is between -&pi;/2 and &pi;/2 (i.e its "
                    "cosine is" if _cardan else "*   second angle is between 0 and &pi; (i.e its "
                    "sine is positive).</li>"),
                   ("Rotation.java", f"throw new CardanEulerSingularityException("
                    f"{'true' if _cardan else 'false'});"))}
    CONVENTIONS[(GEOMETRY, "SO3", f"from_euler_{_seq}")] = {
        "call": f"QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence."
                f"{_order}, a1, a2, a3)).toMatrix()",
        "sequence": f"intrinsic {_seq} (AxisReferenceFrame.RELATIVE): q1 q2 q3",
        "angles": "as given",
        "source": (("AxisReferenceFrame.java", "* with this type of reference frame are called "
                    "<em>intrinsic rotations</em>."),
                   ("QuaternionRotation.java", "return q1.multiply(q2).multiply(q3);"))}
del _seq, _order, _cardan

THRESHOLD = 1.0e-10
"""The matrix constructor's convergence threshold (Rotation's Javadoc example)."""

DESCRIPTION = ("Apache Commons Math 3.6.1 (Java), float64: geometry.euclidean.threed.Rotation "
               "SO3 to_quaternion (new Rotation(double[][], 1e-10)), from_quaternion and S3 "
               "adjoint (getMatrix()), S3 compose (applyTo(Rotation)), inverse (revert()), act "
               "(applyTo(Vector3D)); SO3 compose/inverse/act (linear.Array2DRowRealMatrix "
               "multiply/transpose/operate); SO3/S3 from_axis_angle (new Rotation(axis, angle, "
               "VECTOR_OPERATOR)), to_axis_angle (getAxis(VECTOR_OPERATOR), getAngle()); SO3 "
               "from_euler / to_euler for the 12 RotationOrders (new Rotation(order, "
               "VECTOR_OPERATOR, a1, a2, a3).getMatrix(), getAngles(order, VECTOR_OPERATOR), "
               "NaN where it throws CardanEulerSingularityException)")

GEOMETRY_DESCRIPTION = (
    "Apache Commons Geometry 1.0 (Java), float64: euclidean.threed.rotation.QuaternionRotation "
    "S3 compose (multiply), inverse (inverse()), act (apply(Vector3D)), adjoint and SO3 "
    "from_quaternion (toMatrix()), interpolate (slerp(end).apply(t), the shorter arc), S3/SO3 "
    "from_axis_angle (fromAxisAngle(axis, angle), toMatrix()), S3 to_axis_angle (getAxis(), "
    "getAngle()); SO3 compose/inverse/act (AffineTransformMatrix3D multiply/linearTranspose/"
    "applyVector); SO3 from_euler for the 12 AxisSequences (fromAxisAngleSequence of the "
    "RELATIVE sequence, toMatrix())")

_OP = re.compile(r'op\("(\w+)", "(\w+)", [^;]*?in -> (k_\w+)\(([^()]*)\)', re.S)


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
           "imports": ("org.apache.commons.math3.geometry.euclidean.threed."
                       "CardanEulerSingularityException",
                       "org.apache.commons.math3.geometry.euclidean.threed.Rotation",
                       "org.apache.commons.math3.geometry.euclidean.threed.RotationConvention",
                       "org.apache.commons.math3.geometry.euclidean.threed.RotationOrder",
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
                           "AxisAngleSequence",
                           "org.apache.commons.geometry.euclidean.threed.rotation."
                           "AxisSequence",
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
    return {(g, o): k for g, o, k, _ in _OP.findall(_source(target_name))}


def _arguments(target_name: str = NAME) -> dict[tuple[str, str], str]:
    """(group, op) → the arguments the op table passes its kernel, as Java text with the
    inputs named ``in0``, ``in1``, … (the Euler kernels take the order as a constant too:
    ``in0, RotationOrder.XYZ``)."""
    return {(g, o): re.sub(r"in\[(\d+)\]", r"in\1", args)
            for g, o, _, args in _OP.findall(_source(target_name))}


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
    for k, (size, values) in enumerate(zip(sizes, inputs_hex)):
        if len(values) != size:
            raise ValueError(f"{group}.{op} input {k} has {len(values)} values, "
                             f"expected {size}")
        items = "".join(f"        {_literal(str(v))},\n" for v in values)
        lines.append(f"    double[] in{k} = {{\n{items}    }};")
    lines += [
        f"    double[] out = {kernel}({_arguments(target_name)[(group, op)]});",
        "    for (double v : out) {",
        '      System.out.println(v + "  " + String.format("0x%016x", '
        "Double.doubleToRawLongBits(v)));",
        "    }",
        "  }",
        "}",
        "",
    ]
    return "\n".join(lines)
