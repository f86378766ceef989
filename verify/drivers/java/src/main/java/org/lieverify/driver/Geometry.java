package org.lieverify.driver;

import static org.lieverify.driver.Driver.op;

import java.util.List;

import org.apache.commons.geometry.euclidean.threed.AffineTransformMatrix3D;
import org.apache.commons.geometry.euclidean.threed.Vector3D;
import org.apache.commons.geometry.euclidean.threed.rotation.AxisAngleSequence;
import org.apache.commons.geometry.euclidean.threed.rotation.AxisSequence;
import org.apache.commons.geometry.euclidean.threed.rotation.QuaternionRotation;
import org.apache.commons.numbers.quaternion.Quaternion;

/**
 * The {@code commons-geometry} target of the Java driver: Apache Commons Geometry's
 * {@code org.apache.commons.geometry.euclidean.threed.rotation.QuaternionRotation} and
 * {@code AffineTransformMatrix3D}.
 *
 * <p>Layout: QuaternionRotation.of(w, x, y, z) takes the scalar part first and its quaternion is
 * Hamilton's (Quaternion.multiply is Hamilton's product; toMatrix() row 1 column 0 is
 * 2 (xy + zw), as R(q)); the harness's quaternions (w, x, y, z) pass as they are, with no sign
 * flips. of() normalises its input and takes the w >= 0 representative ("positive polar form"),
 * and so does every QuaternionRotation a call returns. Matrices are the linear part of an
 * AffineTransformMatrix3D (row-major, AffineTransformMatrix3D.of(12 entries), the translation
 * column 0.0), read back from toArray(). The reproducers (verify/drivers/java_targets.py) copy
 * these methods verbatim.
 */
final class Geometry {
  static final String NAME = "commons-geometry";

  private Geometry() {}

  // -------------------------------------------------------------------------------------------
  // Kernels: the inputs in our layout (row-major matrices, wxyz quaternions), the output in it.

  // S³ compose p ⊗ q: QuaternionRotation.multiply (Quaternion.multiply, Hamilton's product) of
  // of(p) and of(q), each normalised; the product is returned in positive polar form (w >= 0).
  static double[] k_s3_compose(double[] p, double[] q) {
    QuaternionRotation a = QuaternionRotation.of(p[0], p[1], p[2], p[3]);
    QuaternionRotation b = QuaternionRotation.of(q[0], q[1], q[2], q[3]);
    Quaternion c = a.multiply(b).getQuaternion();
    return new double[] {c.getW(), c.getX(), c.getY(), c.getZ()};
  }

  // S³ inverse: QuaternionRotation.inverse() (Quaternion.conjugate of the normalised q).
  static double[] k_s3_inverse(double[] q) {
    Quaternion c = QuaternionRotation.of(q[0], q[1], q[2], q[3]).inverse().getQuaternion();
    return new double[] {c.getW(), c.getX(), c.getY(), c.getZ()};
  }

  // S³ act R(q/‖q‖) p: QuaternionRotation.apply(Vector3D) (q p q̄ by two Hamilton products).
  static double[] k_s3_act(double[] q, double[] p) {
    Vector3D v = QuaternionRotation.of(q[0], q[1], q[2], q[3]).apply(Vector3D.of(p[0], p[1], p[2]));
    return new double[] {v.getX(), v.getY(), v.getZ()};
  }

  // SO(3) from_quaternion and S³ adjoint: R(q/‖q‖) by QuaternionRotation.toMatrix(), the linear
  // part of its AffineTransformMatrix3D (toArray() is row-major, 3 rows of 4).
  static double[] k_so3_from_quaternion(double[] q) {
    double[] m = QuaternionRotation.of(q[0], q[1], q[2], q[3]).toMatrix().toArray();
    return new double[] {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  }

  // S³ interpolate: QuaternionRotation.slerp(end).apply(t) (commons-numbers' Slerp: both ends in
  // positive polar form, the end negated when their dot product is negative, i.e. the shorter
  // arc; a normalised linear interpolation when the dot product is above 0.9995).
  static double[] k_s3_interpolate(double[] q0, double[] q1, double[] t) {
    QuaternionRotation a = QuaternionRotation.of(q0[0], q0[1], q0[2], q0[3]);
    QuaternionRotation b = QuaternionRotation.of(q1[0], q1[1], q1[2], q1[3]);
    Quaternion c = a.slerp(b).apply(t[0]).getQuaternion();
    return new double[] {c.getW(), c.getX(), c.getY(), c.getZ()};
  }

  // S³ from_axis_angle: QuaternionRotation.fromAxisAngle(axis, angle) (axis.normalize(), which
  // raises for a zero or non-finite norm; cos(θ/2), sin(θ/2) u/‖u‖, then of(): normalised again
  // and in positive polar form, so the output may be −q of the catalogue's).
  static double[] k_s3_from_axis_angle(double[] u, double[] angle) {
    Quaternion c = QuaternionRotation.fromAxisAngle(Vector3D.of(u[0], u[1], u[2]), angle[0])
        .getQuaternion();
    return new double[] {c.getW(), c.getX(), c.getY(), c.getZ()};
  }

  // SO(3) from_axis_angle: the same rotation's toMatrix(), its linear part.
  static double[] k_so3_from_axis_angle(double[] u, double[] angle) {
    double[] m = QuaternionRotation.fromAxisAngle(Vector3D.of(u[0], u[1], u[2]), angle[0])
        .toMatrix().toArray();
    return new double[] {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  }

  // S³ to_axis_angle: getAxis() (the vector part normalised; +x where it cannot be) and
  // getAngle() (2 acos(w), "in the range [0, pi]": w ≥ 0 in positive polar form) of of(q).
  static double[] k_s3_to_axis_angle(double[] q) {
    QuaternionRotation r = QuaternionRotation.of(q[0], q[1], q[2], q[3]);
    Vector3D u = r.getAxis();
    return new double[] {u.getX(), u.getY(), u.getZ(), r.getAngle()};
  }

  // SO(3) compose, inverse, act: AffineTransformMatrix3D multiply (each entry one
  // Vectors.linearCombination: an extended-precision sum of the three products),
  // linearTranspose() (entries copied), applyVector(Vector3D) (linearCombination again).
  static double[] k_so3_compose(double[] a, double[] b) {
    AffineTransformMatrix3D x = AffineTransformMatrix3D.of(
        a[0], a[1], a[2], 0.0, a[3], a[4], a[5], 0.0, a[6], a[7], a[8], 0.0);
    AffineTransformMatrix3D y = AffineTransformMatrix3D.of(
        b[0], b[1], b[2], 0.0, b[3], b[4], b[5], 0.0, b[6], b[7], b[8], 0.0);
    double[] m = x.multiply(y).toArray();
    return new double[] {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  }

  static double[] k_so3_inverse(double[] a) {
    AffineTransformMatrix3D x = AffineTransformMatrix3D.of(
        a[0], a[1], a[2], 0.0, a[3], a[4], a[5], 0.0, a[6], a[7], a[8], 0.0);
    double[] m = x.linearTranspose().toArray();
    return new double[] {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  }

  static double[] k_so3_act(double[] a, double[] p) {
    AffineTransformMatrix3D x = AffineTransformMatrix3D.of(
        a[0], a[1], a[2], 0.0, a[3], a[4], a[5], 0.0, a[6], a[7], a[8], 0.0);
    Vector3D v = x.applyVector(Vector3D.of(p[0], p[1], p[2]));
    return new double[] {v.getX(), v.getY(), v.getZ()};
  }


  // SO(3) from_euler_<seq>: QuaternionRotation.fromAxisAngleSequence of the RELATIVE sequence
  // (AxisReferenceFrame.RELATIVE: "intrinsic rotations", each axis of the rotated frame; the
  // product q1 · q2 · q3 of fromAxisAngle(axis_i, α_i), right-handed), AxisSequence.XYZ for
  // `xyz` and so on, the angles as given; its toMatrix() (the matrix of the product's
  // quaternion, as for from_quaternion), the linear part.
  static double[] k_so3_from_euler(double[] a, AxisSequence axes) {
    double[] m = QuaternionRotation.fromAxisAngleSequence(
        AxisAngleSequence.createRelative(axes, a[0], a[1], a[2])).toMatrix().toArray();
    return new double[] {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  }

  // -------------------------------------------------------------------------------------------
  // The op table

  static final int[] QUAT = {4};
  static final int[] MAT = {9};
  static final List<Driver.Op> OPS = List.of(
      op("SO3", "from_quaternion", QUAT, 9, "QuaternionRotation.of(w, x, y, z).toMatrix()",
         in -> k_so3_from_quaternion(in[0])),
      op("SO3", "compose", new int[] {9, 9}, 9, "AffineTransformMatrix3D.multiply",
         in -> k_so3_compose(in[0], in[1])),
      op("SO3", "inverse", MAT, 9, "AffineTransformMatrix3D.linearTranspose",
         in -> k_so3_inverse(in[0])),
      op("SO3", "act", new int[] {9, 3}, 3, "AffineTransformMatrix3D.applyVector",
         in -> k_so3_act(in[0], in[1])),
      op("S3", "compose", new int[] {4, 4}, 4, "QuaternionRotation.multiply",
         in -> k_s3_compose(in[0], in[1])),
      op("S3", "inverse", QUAT, 4, "QuaternionRotation.inverse",
         in -> k_s3_inverse(in[0])),
      op("S3", "act", new int[] {4, 3}, 3, "QuaternionRotation.apply(Vector3D)",
         in -> k_s3_act(in[0], in[1])),
      op("S3", "adjoint", QUAT, 9, "QuaternionRotation.of(w, x, y, z).toMatrix()",
         in -> k_so3_from_quaternion(in[0])),
      op("S3", "interpolate", new int[] {4, 4, 1}, 4, "QuaternionRotation.slerp(end).apply(t)",
         in -> k_s3_interpolate(in[0], in[1], in[2])),
      op("S3", "from_axis_angle", new int[] {3, 1}, 4,
         "QuaternionRotation.fromAxisAngle(axis, angle)",
         in -> k_s3_from_axis_angle(in[0], in[1])),
      op("SO3", "from_axis_angle", new int[] {3, 1}, 9,
         "QuaternionRotation.fromAxisAngle(axis, angle).toMatrix()",
         in -> k_so3_from_axis_angle(in[0], in[1])),
      op("S3", "to_axis_angle", QUAT, 4, "QuaternionRotation.of(w, x, y, z).getAxis(), getAngle()",
         in -> k_s3_to_axis_angle(in[0])),
      op("SO3", "from_euler_xyz", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.XYZ, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.XYZ)),
      op("SO3", "from_euler_xzy", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.XZY, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.XZY)),
      op("SO3", "from_euler_yxz", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.YXZ, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.YXZ)),
      op("SO3", "from_euler_yzx", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.YZX, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.YZX)),
      op("SO3", "from_euler_zxy", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.ZXY, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.ZXY)),
      op("SO3", "from_euler_zyx", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.ZYX, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.ZYX)),
      op("SO3", "from_euler_xyx", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.XYX, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.XYX)),
      op("SO3", "from_euler_xzx", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.XZX, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.XZX)),
      op("SO3", "from_euler_yxy", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.YXY, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.YXY)),
      op("SO3", "from_euler_yzy", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.YZY, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.YZY)),
      op("SO3", "from_euler_zxz", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.ZXZ, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.ZXZ)),
      op("SO3", "from_euler_zyz", new int[] {3}, 9,
         "QuaternionRotation.fromAxisAngleSequence(createRelative(AxisSequence.ZYZ, a1, a2, a3))"
         + ".toMatrix()",
         in -> k_so3_from_euler(in[0], AxisSequence.ZYZ)));

  static final String DESCRIPTION =
      "Apache Commons Geometry %s (Java %s), float64: org.apache.commons.geometry.euclidean."
      + "threed.rotation.QuaternionRotation (Hamilton's quaternions, normalised by of(w, x, y, "
      + "z), w >= 0): S3 compose = multiply, inverse = inverse(), act = apply(Vector3D), "
      + "adjoint and SO3 from_quaternion = toMatrix(), interpolate = slerp(end).apply(t) (the "
      + "shorter arc), S3/SO3 from_axis_angle = fromAxisAngle(axis, angle) (toMatrix()), S3 "
      + "to_axis_angle = getAxis(), getAngle(). SO3 compose/inverse/act = "
      + "AffineTransformMatrix3D multiply/linearTranspose/applyVector. SO3 from_euler_<seq> = "
      + "fromAxisAngleSequence(AxisAngleSequence.createRelative(AxisSequence, a1, a2, a3))"
      + ".toMatrix() (RELATIVE: intrinsic), for the 12 sequences XYZ .. ZYZ.";

  static String libraryVersion() {
    String v = QuaternionRotation.class.getPackage().getImplementationVersion();
    return v == null ? "unknown" : v;
  }
}
