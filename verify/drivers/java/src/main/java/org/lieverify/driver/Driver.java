package org.lieverify.driver;

import java.io.BufferedInputStream;
import java.io.BufferedOutputStream;
import java.io.ByteArrayOutputStream;
import java.io.FileDescriptor;
import java.io.FileInputStream;
import java.io.FileOutputStream;
import java.io.IOException;
import java.io.InputStream;
import java.io.OutputStream;
import java.io.PrintStream;
import java.io.PrintWriter;
import java.io.StringWriter;
import java.math.BigInteger;
import java.nio.ByteBuffer;
import java.nio.ByteOrder;
import java.nio.CharBuffer;
import java.nio.charset.CharacterCodingException;
import java.nio.charset.CodingErrorAction;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

import org.apache.commons.math3.geometry.euclidean.threed.CardanEulerSingularityException;
import org.apache.commons.math3.geometry.euclidean.threed.Rotation;
import org.apache.commons.math3.geometry.euclidean.threed.RotationConvention;
import org.apache.commons.math3.geometry.euclidean.threed.RotationOrder;
import org.apache.commons.math3.geometry.euclidean.threed.Vector3D;
import org.apache.commons.math3.linear.Array2DRowRealMatrix;

/**
 * The Java driver: Apache Commons Math and Apache Commons Geometry served over the lieverify
 * worker protocol (verify/worker/PROTOCOL.md), two targets: {@code commons-math} (the kernels
 * and op table below) by `java -jar commons-math-driver.jar`, and {@code commons-geometry}
 * (Geometry.java) by `java -jar commons-math-driver.jar --target commons-geometry` (the
 * Makefile writes the launchers ../build/commons-math and ../build/commons-geometry).
 *
 * <p>Layout: the harness sends matrices row-major and quaternions (w, x, y, z), Hamilton's, the
 * rotation R(q) acting on column vectors. Commons Math's Rotation stores (q0, q1, q2, q3), q0 the
 * scalar part, and its getMatrix() and applyTo(Vector3D) act on column vectors; but its
 * quaternion is the conjugate of Hamilton's for the same rotation (getMatrix()[0][1] =
 * 2 (q1 q2 + q0 q3), where R(q)[0][1] = 2 (x y − w z); the axis–angle constructor with
 * VECTOR_OPERATOR sets q0 = cos(θ/2), (q1, q2, q3) = −sin(θ/2) u). So every kernel below
 * negates the vector part of a quaternion going into Commons Math and of one coming out: sign
 * flips, exact. Everything between is Commons Math, in the kernels {@code k_...} below (the
 * reproducers, verify/drivers/java_targets.py, copy these methods verbatim).
 *
 * <p>{@code --build-info} prints the JVM's and the target library's versions as JSON.
 */
public final class Driver {
  static final int PROTOCOL = 1;
  static final int MAX_HEADER = 1 << 20;
  static final long MAX_PAYLOAD = 1L << 30;
  static final int EXIT_FATAL = 3;
  static final String NAME = "commons-math";

  /** One target this driver serves: its name, op table, description (a format of the library's
   * and Java's versions), the library's name and its version key in the build information. */
  record Target(String name, List<Op> ops, String description, String library, String key,
                String version) {}

  /** The target being served (chosen by --target in main). */
  static Target target;

  private Driver() {}

  // -------------------------------------------------------------------------------------------
  // Kernels: the inputs in our layout (row-major matrices, wxyz quaternions), the output in it.

  // SO(3) to_quaternion: the matrix constructor (one or more steps of its orthogonality
  // correction, then Shepperd-style mat2quat), threshold 1e-10 as in the Rotation Javadoc's
  // example; the vector part negated (Commons Math's quaternion is the conjugate), and the
  // whole quaternion negated where q0 < 0 (the catalogue's is the w ≥ 0 representative).
  static double[] k_so3_to_quaternion(double[] m) {
    Rotation r = new Rotation(new double[][] {{m[0], m[1], m[2]}, {m[3], m[4], m[5]},
                                              {m[6], m[7], m[8]}}, 1.0e-10);
    double[] q = {r.getQ0(), -r.getQ1(), -r.getQ2(), -r.getQ3()};
    if (q[0] < 0) {
      q = new double[] {-q[0], -q[1], -q[2], -q[3]};
    }
    return q;
  }

  // SO(3) from_quaternion and S³ adjoint: R(q/‖q‖) by getMatrix() of the rotation built with
  // needsNormalization = true (the catalogue normalises q too), from the conjugate of q.
  static double[] k_so3_from_quaternion(double[] q) {
    double[][] m = new Rotation(q[0], -q[1], -q[2], -q[3], true).getMatrix();
    return new double[] {m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2],
                         m[2][0], m[2][1], m[2][2]};
  }

  // SO(3) compose, inverse, act: the linear package's Array2DRowRealMatrix multiply, transpose
  // and operate (each entry a sum from 0 over k, left to right).
  static double[] k_so3_compose(double[] a, double[] b) {
    Array2DRowRealMatrix x = new Array2DRowRealMatrix(new double[][] {
        {a[0], a[1], a[2]}, {a[3], a[4], a[5]}, {a[6], a[7], a[8]}});
    Array2DRowRealMatrix y = new Array2DRowRealMatrix(new double[][] {
        {b[0], b[1], b[2]}, {b[3], b[4], b[5]}, {b[6], b[7], b[8]}});
    double[][] m = x.multiply(y).getData();
    return new double[] {m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2],
                         m[2][0], m[2][1], m[2][2]};
  }

  static double[] k_so3_inverse(double[] a) {
    Array2DRowRealMatrix x = new Array2DRowRealMatrix(new double[][] {
        {a[0], a[1], a[2]}, {a[3], a[4], a[5]}, {a[6], a[7], a[8]}});
    double[][] m = x.transpose().getData();
    return new double[] {m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2],
                         m[2][0], m[2][1], m[2][2]};
  }

  static double[] k_so3_act(double[] a, double[] p) {
    Array2DRowRealMatrix x = new Array2DRowRealMatrix(new double[][] {
        {a[0], a[1], a[2]}, {a[3], a[4], a[5]}, {a[6], a[7], a[8]}});
    return x.operate(new double[] {p[0], p[1], p[2]});
  }

  // S³ compose p ⊗ q: Rotation.applyTo(Rotation), i.e. compose(r, VECTOR_OPERATOR) (first r,
  // then the instance), on the conjugates: its product is conj(q) ⊗ conj(p) = conj(p ⊗ q).
  static double[] k_s3_compose(double[] p, double[] q) {
    Rotation a = new Rotation(p[0], -p[1], -p[2], -p[3], false);
    Rotation b = new Rotation(q[0], -q[1], -q[2], -q[3], false);
    Rotation c = a.applyTo(b);
    return new double[] {c.getQ0(), -c.getQ1(), -c.getQ2(), -c.getQ3()};
  }

  // S³ inverse: revert() is (−q0, q1, q2, q3), the inverse rotation as −q̄; negated whole, so
  // the output is the catalogue's q̄ (sign flips only: no arithmetic is done).
  static double[] k_s3_inverse(double[] q) {
    Rotation r = new Rotation(q[0], -q[1], -q[2], -q[3], false).revert();
    return new double[] {-r.getQ0(), r.getQ1(), r.getQ2(), r.getQ3()};
  }

  // S³ act R(q/‖q‖) p: applyTo(Vector3D) of the rotation built with needsNormalization = true.
  static double[] k_s3_act(double[] q, double[] p) {
    Rotation r = new Rotation(q[0], -q[1], -q[2], -q[3], true);
    Vector3D v = r.applyTo(new Vector3D(p[0], p[1], p[2]));
    return new double[] {v.getX(), v.getY(), v.getZ()};
  }

  // SO(3) from_axis_angle: new Rotation(axis, angle, VECTOR_OPERATOR) (it divides sin(−θ/2) by
  // axis.getNorm(), so the axis is normalised, and raises for a zero norm), getMatrix().
  // VECTOR_OPERATOR: the rotation turns vectors by θ about the axis (RotationConvention's
  // Javadoc: a quarter turn about +z takes +x to +y), the catalogue's Exp(θ u/‖u‖).
  static double[] k_so3_from_axis_angle(double[] u, double[] angle) {
    Rotation r = new Rotation(new Vector3D(u[0], u[1], u[2]), angle[0],
                              RotationConvention.VECTOR_OPERATOR);
    double[][] m = r.getMatrix();
    return new double[] {m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2],
                         m[2][0], m[2][1], m[2][2]};
  }

  // S³ from_axis_angle: the same constructor, whose quaternion is (cos(θ/2), −sin(θ/2) u/‖u‖),
  // the conjugate of Hamilton's: the vector part negated.
  static double[] k_s3_from_axis_angle(double[] u, double[] angle) {
    Rotation r = new Rotation(new Vector3D(u[0], u[1], u[2]), angle[0],
                              RotationConvention.VECTOR_OPERATOR);
    return new double[] {r.getQ0(), -r.getQ1(), -r.getQ2(), -r.getQ3()};
  }

  // SO(3) to_axis_angle: the matrix constructor (as for to_quaternion), then
  // getAxis(VECTOR_OPERATOR) (the vector part over its norm, its sign chosen for q0 ≥ 0; +x
  // where the vector part is exactly 0) and getAngle() ("between 0 and π": 2 asin(‖v‖) where
  // |q0| > 0.1, else 2 acos(|q0|)).
  static double[] k_so3_to_axis_angle(double[] m) {
    Rotation r = new Rotation(new double[][] {{m[0], m[1], m[2]}, {m[3], m[4], m[5]},
                                              {m[6], m[7], m[8]}}, 1.0e-10);
    Vector3D u = r.getAxis(RotationConvention.VECTOR_OPERATOR);
    return new double[] {u.getX(), u.getY(), u.getZ(), r.getAngle()};
  }

  // S³ to_axis_angle: getAxis(VECTOR_OPERATOR) and getAngle() of the rotation of the conjugate
  // of q, built with needsNormalization = true (as for act). getAxis takes the sign that makes
  // the angle ≤ π, so q and −q give the same (u, θ): the w ≥ 0 representative's.
  static double[] k_s3_to_axis_angle(double[] q) {
    Rotation r = new Rotation(q[0], -q[1], -q[2], -q[3], true);
    Vector3D u = r.getAxis(RotationConvention.VECTOR_OPERATOR);
    return new double[] {u.getX(), u.getY(), u.getZ(), r.getAngle()};
  }


  // SO(3) from_euler_<seq>: new Rotation(order, VECTOR_OPERATOR, α, β, γ) ("order of rotations
  // to compose, from left to right (i.e. we will use r1.compose(r2.compose(r3, convention),
  // convention))"; compose(r, VECTOR_OPERATOR) applies r first, then the instance, so the
  // matrix is R1 · R2 · R3 with each R_i = new Rotation(axis_i, α_i, VECTOR_OPERATOR), the
  // catalogue's Exp(α_i e_i)): the catalogue's intrinsic sequence with the angles as given,
  // RotationOrder.XYZ for `xyz` and so on; the matrix by getMatrix() of its quaternion.
  static double[] k_so3_from_euler(double[] a, RotationOrder order) {
    double[][] m = new Rotation(order, RotationConvention.VECTOR_OPERATOR, a[0], a[1], a[2])
        .getMatrix();
    return new double[] {m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2],
                         m[2][0], m[2][1], m[2][2]};
  }

  // SO(3) to_euler_<seq>: getAngles(order, VECTOR_OPERATOR) of the matrix constructor's rotation
  // (as for to_quaternion): atan2 / asin (Cardan) or acos (Euler) of the rotated axes' entries,
  // "the second angle is between -π/2 and π/2" (Cardan) or "between 0 and π" (Euler), the
  // others atan2's [−π, π]. Within 1e-10 of the lock (the sine, cosine of the second angle
  // beyond ±0.9999999999) it throws CardanEulerSingularityException: for that point, and that
  // point only, the output is NaN (the library gives no angles; the other points of the batch
  // are still measured).
  static double[] k_so3_to_euler(double[] m, RotationOrder order) {
    Rotation r = new Rotation(new double[][] {{m[0], m[1], m[2]}, {m[3], m[4], m[5]},
                                              {m[6], m[7], m[8]}}, 1.0e-10);
    try {
      return r.getAngles(order, RotationConvention.VECTOR_OPERATOR);
    } catch (CardanEulerSingularityException e) {
      return new double[] {Double.NaN, Double.NaN, Double.NaN};
    }
  }

  // -------------------------------------------------------------------------------------------
  // The op table

  interface Kernel {
    double[] apply(double[][] in);
  }

  record Op(String group, String op, int[] sizes, int output, String call, Kernel kernel) {}

  static Op op(String group, String name, int[] sizes, int output, String call, Kernel k) {
    return new Op(group, name, sizes, output, call, k);
  }

  static final int[] QUAT = {4};
  static final int[] MAT = {9};
  static final int[] EULER = {3};
  static final List<Op> OPS = List.of(
      op("SO3", "to_quaternion", MAT, 4, "new Rotation(m, 1e-10).getQ0..getQ3, conjugated",
         in -> k_so3_to_quaternion(in[0])),
      op("SO3", "from_quaternion", QUAT, 9, "new Rotation(q0, -q1, -q2, -q3, true).getMatrix()",
         in -> k_so3_from_quaternion(in[0])),
      op("SO3", "compose", new int[] {9, 9}, 9, "Array2DRowRealMatrix.multiply",
         in -> k_so3_compose(in[0], in[1])),
      op("SO3", "inverse", MAT, 9, "Array2DRowRealMatrix.transpose",
         in -> k_so3_inverse(in[0])),
      op("SO3", "act", new int[] {9, 3}, 3, "Array2DRowRealMatrix.operate",
         in -> k_so3_act(in[0], in[1])),
      op("S3", "compose", new int[] {4, 4}, 4, "Rotation.applyTo(Rotation), conjugated",
         in -> k_s3_compose(in[0], in[1])),
      op("S3", "inverse", QUAT, 4, "-Rotation.revert(), conjugated",
         in -> k_s3_inverse(in[0])),
      op("S3", "act", new int[] {4, 3}, 3, "new Rotation(q0, -q1, -q2, -q3, true).applyTo(p)",
         in -> k_s3_act(in[0], in[1])),
      op("S3", "adjoint", QUAT, 9, "new Rotation(q0, -q1, -q2, -q3, true).getMatrix()",
         in -> k_so3_from_quaternion(in[0])),
      op("SO3", "from_axis_angle", new int[] {3, 1}, 9,
         "new Rotation(axis, angle, VECTOR_OPERATOR).getMatrix()",
         in -> k_so3_from_axis_angle(in[0], in[1])),
      op("S3", "from_axis_angle", new int[] {3, 1}, 4,
         "new Rotation(axis, angle, VECTOR_OPERATOR).getQ0..getQ3, conjugated",
         in -> k_s3_from_axis_angle(in[0], in[1])),
      op("SO3", "to_axis_angle", MAT, 4,
         "new Rotation(m, 1e-10).getAxis(VECTOR_OPERATOR), getAngle()",
         in -> k_so3_to_axis_angle(in[0])),
      op("S3", "to_axis_angle", QUAT, 4,
         "new Rotation(q0, -q1, -q2, -q3, true).getAxis(VECTOR_OPERATOR), getAngle()",
         in -> k_s3_to_axis_angle(in[0])),
      op("SO3", "from_euler_xyz", EULER, 9,
         "new Rotation(RotationOrder.XYZ, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.XYZ)),
      op("SO3", "from_euler_xzy", EULER, 9,
         "new Rotation(RotationOrder.XZY, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.XZY)),
      op("SO3", "from_euler_yxz", EULER, 9,
         "new Rotation(RotationOrder.YXZ, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.YXZ)),
      op("SO3", "from_euler_yzx", EULER, 9,
         "new Rotation(RotationOrder.YZX, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.YZX)),
      op("SO3", "from_euler_zxy", EULER, 9,
         "new Rotation(RotationOrder.ZXY, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.ZXY)),
      op("SO3", "from_euler_zyx", EULER, 9,
         "new Rotation(RotationOrder.ZYX, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.ZYX)),
      op("SO3", "from_euler_xyx", EULER, 9,
         "new Rotation(RotationOrder.XYX, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.XYX)),
      op("SO3", "from_euler_xzx", EULER, 9,
         "new Rotation(RotationOrder.XZX, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.XZX)),
      op("SO3", "from_euler_yxy", EULER, 9,
         "new Rotation(RotationOrder.YXY, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.YXY)),
      op("SO3", "from_euler_yzy", EULER, 9,
         "new Rotation(RotationOrder.YZY, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.YZY)),
      op("SO3", "from_euler_zxz", EULER, 9,
         "new Rotation(RotationOrder.ZXZ, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.ZXZ)),
      op("SO3", "from_euler_zyz", EULER, 9,
         "new Rotation(RotationOrder.ZYZ, VECTOR_OPERATOR, a1, a2, a3).getMatrix()",
         in -> k_so3_from_euler(in[0], RotationOrder.ZYZ)),
      op("SO3", "to_euler_xyz", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.XYZ, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.XYZ)),
      op("SO3", "to_euler_xzy", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.XZY, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.XZY)),
      op("SO3", "to_euler_yxz", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.YXZ, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.YXZ)),
      op("SO3", "to_euler_yzx", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.YZX, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.YZX)),
      op("SO3", "to_euler_zxy", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.ZXY, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.ZXY)),
      op("SO3", "to_euler_zyx", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.ZYX, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.ZYX)),
      op("SO3", "to_euler_xyx", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.XYX, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.XYX)),
      op("SO3", "to_euler_xzx", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.XZX, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.XZX)),
      op("SO3", "to_euler_yxy", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.YXY, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.YXY)),
      op("SO3", "to_euler_yzy", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.YZY, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.YZY)),
      op("SO3", "to_euler_zxz", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.ZXZ, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.ZXZ)),
      op("SO3", "to_euler_zyz", MAT, 3,
         "new Rotation(m, 1e-10).getAngles(RotationOrder.ZYZ, VECTOR_OPERATOR)",
         in -> k_so3_to_euler(in[0], RotationOrder.ZYZ)));

  static final String DESCRIPTION =
      "Apache Commons Math %s (Java %s), float64: org.apache.commons.math3.geometry.euclidean."
      + "threed.Rotation: SO3 to_quaternion = new Rotation(double[][], 1e-10) (q0 >= 0 "
      + "representative), from_quaternion and S3 adjoint = getMatrix() (needsNormalization = "
      + "true), S3 compose = applyTo(Rotation), inverse = -revert(), act = applyTo(Vector3D); "
      + "Rotation's quaternion is the conjugate of Hamilton's (vector parts negated on the way "
      + "in and out). SO3 compose/inverse/act = linear.Array2DRowRealMatrix multiply/transpose/"
      + "operate. SO3/S3 from_axis_angle = new Rotation(axis, angle, VECTOR_OPERATOR) "
      + "(getMatrix(), the quaternion), to_axis_angle = getAxis(VECTOR_OPERATOR), getAngle() of "
      + "the matrix / quaternion constructor's rotation. SO3 from_euler_<seq> = new Rotation("
      + "RotationOrder, VECTOR_OPERATOR, a1, a2, a3).getMatrix() (R1 R2 R3, the intrinsic "
      + "sequence), to_euler_<seq> = getAngles(RotationOrder, VECTOR_OPERATOR) of the matrix "
      + "constructor's rotation, NaN for a point where it throws "
      + "CardanEulerSingularityException, for the 12 orders XYZ .. ZYZ.";

  // -------------------------------------------------------------------------------------------
  // JSON: integers must be told from other numbers (9 from 9.0), so headers are parsed here.
  // A number keeps its text; integer() is its value when it is an integer literal.

  static final class JsonNumber {
    final String text;

    JsonNumber(String text) {
      this.text = text;
    }

    BigInteger integer() {
      return text.matches("-?(0|[1-9][0-9]*)") ? new BigInteger(text) : null;
    }
  }

  static final class JsonError extends Exception {
    private static final long serialVersionUID = 1L;

    JsonError(String message) {
      super(message);
    }
  }

  static final class Parser {
    final String text;
    int pos;

    Parser(String text) {
      this.text = text;
    }

    JsonError fail(String what) {
      return new JsonError(what + " at character " + pos);
    }

    void ws() {
      while (pos < text.length() && " \t\n\r".indexOf(text.charAt(pos)) >= 0) {
        pos++;
      }
    }

    Object parse() throws JsonError {
      Object v = value(0);
      ws();
      if (pos != text.length()) {
        throw fail("extra data after the JSON value");
      }
      return v;
    }

    Object value(int depth) throws JsonError {
      if (depth > 256) {
        throw fail("JSON nested too deeply");
      }
      ws();
      if (pos >= text.length()) {
        throw fail("expected a JSON value, found the end of the header");
      }
      char c = text.charAt(pos);
      if (c == '{') {
        return object(depth);
      }
      if (c == '[') {
        return array(depth);
      }
      if (c == '"') {
        return string();
      }
      if (text.startsWith("true", pos)) {
        pos += 4;
        return Boolean.TRUE;
      }
      if (text.startsWith("false", pos)) {
        pos += 5;
        return Boolean.FALSE;
      }
      if (text.startsWith("null", pos)) {
        pos += 4;
        return JSON_NULL;
      }
      if (c == '-' || (c >= '0' && c <= '9')) {
        return number();
      }
      throw fail("unexpected character " + quote(String.valueOf(c))
                 + " (NaN and Infinity are not JSON)");
    }

    Map<String, Object> object(int depth) throws JsonError {
      Map<String, Object> out = new LinkedHashMap<>();
      pos++;
      ws();
      if (pos < text.length() && text.charAt(pos) == '}') {
        pos++;
        return out;
      }
      for (;;) {
        ws();
        if (pos >= text.length() || text.charAt(pos) != '"') {
          throw fail("expected a string key in a JSON object");
        }
        String key = string();
        ws();
        if (pos >= text.length() || text.charAt(pos) != ':') {
          throw fail("expected ':' after a JSON object key");
        }
        pos++;
        out.put(key, value(depth + 1));
        ws();
        if (pos < text.length() && text.charAt(pos) == ',') {
          pos++;
          continue;
        }
        if (pos < text.length() && text.charAt(pos) == '}') {
          pos++;
          return out;
        }
        throw fail("expected ',' or '}' in a JSON object");
      }
    }

    List<Object> array(int depth) throws JsonError {
      List<Object> out = new ArrayList<>();
      pos++;
      ws();
      if (pos < text.length() && text.charAt(pos) == ']') {
        pos++;
        return out;
      }
      for (;;) {
        out.add(value(depth + 1));
        ws();
        if (pos < text.length() && text.charAt(pos) == ',') {
          pos++;
          continue;
        }
        if (pos < text.length() && text.charAt(pos) == ']') {
          pos++;
          return out;
        }
        throw fail("expected ',' or ']' in a JSON array");
      }
    }

    String string() throws JsonError {
      StringBuilder out = new StringBuilder();
      pos++;
      for (;;) {
        if (pos >= text.length()) {
          throw fail("unterminated JSON string");
        }
        char c = text.charAt(pos);
        if (c == '"') {
          pos++;
          return out.toString();
        }
        if (c < 0x20) {
          throw fail("control character in a JSON string");
        }
        if (c != '\\') {
          out.append(c);
          pos++;
          continue;
        }
        char e = pos + 1 < text.length() ? text.charAt(pos + 1) : 0;
        switch (e) {
          case '"', '\\', '/' -> out.append(e);
          case 'b' -> out.append('\b');
          case 'f' -> out.append('\f');
          case 'n' -> out.append('\n');
          case 'r' -> out.append('\r');
          case 't' -> out.append('\t');
          case 'u' -> {
            String hex = pos + 6 <= text.length() ? text.substring(pos + 2, pos + 6) : "";
            if (!hex.matches("[0-9a-fA-F]{4}")) {
              throw fail("invalid \\u escape");
            }
            out.append((char) Integer.parseInt(hex, 16));
            pos += 4;
          }
          default -> throw fail("invalid escape in a JSON string");
        }
        pos += 2;
      }
    }

    JsonNumber number() throws JsonError {
      java.util.regex.Matcher m = NUMBER.matcher(text);
      m.region(pos, text.length());
      if (!m.lookingAt()) {
        throw fail("invalid JSON number");
      }
      pos = m.end();
      return new JsonNumber(m.group());
    }
  }

  static final java.util.regex.Pattern NUMBER =
      java.util.regex.Pattern.compile("-?(0|[1-9][0-9]*)(\\.[0-9]+)?([eE][+-]?[0-9]+)?");
  static final Object JSON_NULL = new Object() {
    @Override
    public String toString() {
      return "null";
    }
  };

  /** A header value as JSON text, for messages (a number keeps its own spelling). */
  static String dump(Object v) {
    if (v == null) {
      return "None";
    }
    if (v instanceof JsonNumber n) {
      return n.text;
    }
    if (v instanceof String s) {
      return quote(s);
    }
    if (v instanceof List<?> list) {
      StringBuilder b = new StringBuilder("[");
      for (int i = 0; i < list.size(); i++) {
        b.append(i > 0 ? ", " : "").append(dump(list.get(i)));
      }
      return b.append(']').toString();
    }
    if (v instanceof Map<?, ?> map) {
      StringBuilder b = new StringBuilder("{");
      boolean first = true;
      for (Map.Entry<?, ?> e : map.entrySet()) {
        b.append(first ? "" : ", ").append(quote((String) e.getKey())).append(": ")
            .append(dump(e.getValue()));
        first = false;
      }
      return b.append('}').toString();
    }
    return v.toString();  // true, false, null
  }

  static String quote(String s) {
    StringBuilder b = new StringBuilder("\"");
    for (int i = 0; i < s.length(); i++) {
      char c = s.charAt(i);
      switch (c) {
        case '"' -> b.append("\\\"");
        case '\\' -> b.append("\\\\");
        case '\n' -> b.append("\\n");
        case '\r' -> b.append("\\r");
        case '\t' -> b.append("\\t");
        default -> {
          if (c < 0x20 || c > 0x7e) {
            b.append(String.format("\\u%04x", (int) c));
          } else {
            b.append(c);
          }
        }
      }
    }
    return b.append('"').toString();
  }

  /** An integer field's value when it is a non-negative integer literal below 2^63. */
  static long nonNegative(Object v) {
    if (v instanceof JsonNumber n) {
      BigInteger i = n.integer();
      if (i != null && i.signum() >= 0 && i.bitLength() < 63) {
        return i.longValue();
      }
    }
    return -1;
  }

  static String excerpt(byte[] bytes, int length) {
    StringBuilder s = new StringBuilder("b'");
    int limit = Math.min(length, 80);
    for (int i = 0; i < limit; i++) {
      int c = bytes[i] & 0xff;
      if (c == '\'' || c == '\\') {
        s.append('\\').append((char) c);
      } else if (c >= 0x20 && c < 0x7f) {
        s.append((char) c);
      } else {
        s.append(String.format("\\x%02x", c));
      }
    }
    return s.append(length > 80 ? "'..." : "'").toString();
  }

  // -------------------------------------------------------------------------------------------
  // Frames

  static final class StreamError extends Exception {
    private static final long serialVersionUID = 1L;

    StreamError(String message) {
      super(message);
    }
  }

  static final class EndOfInput extends Exception {
    private static final long serialVersionUID = 1L;
  }

  record Message(Map<String, Object> header, byte[] payload) {}

  /** Up to n bytes (fewer only at end of input), read in chunks: a payload announced but never
   * sent is not allocated up front. */
  static byte[] readSome(InputStream in, long n) throws StreamError {
    ByteArrayOutputStream out = new ByteArrayOutputStream((int) Math.min(n, 1 << 16));
    byte[] chunk = new byte[(int) Math.min(n, 1 << 20)];
    long left = n;
    try {
      while (left > 0) {
        int got = in.read(chunk, 0, (int) Math.min(left, chunk.length));
        if (got < 0) {
          break;
        }
        out.write(chunk, 0, got);
        left -= got;
      }
    } catch (IOException e) {
      throw new StreamError("cannot read stdin: " + e.getMessage());
    }
    return out.toByteArray();
  }

  static Message receive(InputStream in) throws StreamError, EndOfInput {
    byte[] prefix = readSome(in, 8);
    if (prefix.length == 0) {
      throw new EndOfInput();
    }
    if (prefix.length < 8) {
      throw new StreamError("stream ended inside a message (after " + prefix.length
                            + " of 8 bytes)");
    }
    if (!(prefix[0] == 'L' && prefix[1] == 'V' && prefix[2] == 'W' && prefix[3] == 'P')) {
      throw new StreamError("expected the magic b'LVWP' at the start of a message, got "
                            + excerpt(prefix, prefix.length)
                            + " (did something else write to the stream?)");
    }
    long h = ByteBuffer.wrap(prefix, 4, 4).order(ByteOrder.LITTLE_ENDIAN).getInt() & 0xffffffffL;
    if (h < 2 || h > MAX_HEADER) {
      throw new StreamError("header length " + h + " outside 2.." + MAX_HEADER);
    }
    byte[] raw = readSome(in, h);
    if (raw.length < h) {
      throw new StreamError("stream ended inside a message (after " + raw.length + " of the "
                            + h + " header bytes)");
    }
    Object parsed;
    try {
      CharBuffer chars = StandardCharsets.UTF_8.newDecoder()
          .onMalformedInput(CodingErrorAction.REPORT)
          .onUnmappableCharacter(CodingErrorAction.REPORT).decode(ByteBuffer.wrap(raw));
      parsed = new Parser(chars.toString()).parse();
    } catch (CharacterCodingException e) {
      throw new StreamError("header is not UTF-8 JSON (invalid UTF-8): " + excerpt(raw, raw.length));
    } catch (JsonError e) {
      throw new StreamError("header is not UTF-8 JSON (" + e.getMessage() + "): "
                            + excerpt(raw, raw.length));
    }
    if (!(parsed instanceof Map<?, ?>)) {
      throw new StreamError("header must be a JSON object, got " + excerpt(raw, raw.length));
    }
    @SuppressWarnings("unchecked")
    Map<String, Object> header = (Map<String, Object>) parsed;
    if (!(header.get("type") instanceof String type)) {
      throw new StreamError("header has no string field 'type': " + excerpt(raw, raw.length));
    }
    long nbytes = nonNegative(header.get("nbytes"));
    if (nbytes < 0) {
      Object v = header.get("nbytes");
      BigInteger big = v instanceof JsonNumber n ? n.integer() : null;
      if (big == null || big.signum() < 0) {
        throw new StreamError("header field 'nbytes' must be a non-negative integer, got "
                              + dump(v));
      }
      nbytes = Long.MAX_VALUE;  // an integer beyond 2^63: more than accepted
    }
    if (nbytes > MAX_PAYLOAD) {
      throw new StreamError("'" + type + "' message announces " + dump(header.get("nbytes"))
                            + " payload bytes, more than the " + MAX_PAYLOAD + " accepted");
    }
    byte[] payload = readSome(in, nbytes);
    if (payload.length < nbytes) {
      throw new StreamError("stream ended inside a message (after " + payload.length
                            + " of the " + nbytes + " payload bytes)");
    }
    return new Message(header, payload);
  }

  /** Writes one frame; the header's entries are JSON text already (values dumped). */
  static void send(OutputStream out, Map<String, String> fields, byte[] payload)
      throws IOException {
    StringBuilder b = new StringBuilder("{");
    for (Map.Entry<String, String> e : fields.entrySet()) {
      b.append(quote(e.getKey())).append(": ").append(e.getValue()).append(", ");
    }
    b.append("\"nbytes\": ").append(payload == null ? 0 : payload.length).append('}');
    byte[] text = b.toString().getBytes(StandardCharsets.UTF_8);
    ByteBuffer prefix = ByteBuffer.allocate(8).order(ByteOrder.LITTLE_ENDIAN);
    prefix.put(new byte[] {'L', 'V', 'W', 'P'}).putInt(text.length);
    out.write(prefix.array());
    out.write(text);
    if (payload != null) {
      out.write(payload);
    }
    out.flush();
  }

  // -------------------------------------------------------------------------------------------
  // Calls

  record Reply(Map<String, String> header, byte[] payload) {}

  static Reply error(Object id, String kind, String message, String traceback) {
    Map<String, String> h = new LinkedHashMap<>();
    h.put("type", quote("error"));
    h.put("id", id == null ? "null" : id == JSON_NULL ? "null" : jsonOf(id));
    h.put("kind", quote(kind));
    h.put("message", quote(message));
    if (traceback != null) {
      h.put("traceback", quote(traceback));
    }
    return new Reply(h, null);
  }

  /** A parsed value back as JSON (numbers in their own spelling). */
  static String jsonOf(Object v) {
    if (v instanceof JsonNumber n) {
      return n.text;
    }
    if (v instanceof String s) {
      return quote(s);
    }
    if (v instanceof List<?> list) {
      StringBuilder b = new StringBuilder("[");
      for (int i = 0; i < list.size(); i++) {
        b.append(i > 0 ? ", " : "").append(jsonOf(list.get(i)));
      }
      return b.append(']').toString();
    }
    if (v instanceof Map<?, ?> map) {
      StringBuilder b = new StringBuilder("{");
      boolean first = true;
      for (Map.Entry<?, ?> e : map.entrySet()) {
        b.append(first ? "" : ", ").append(quote((String) e.getKey())).append(": ")
            .append(jsonOf(e.getValue()));
        first = false;
      }
      return b.append('}').toString();
    }
    return String.valueOf(v);
  }

  static String sizesText(int[] sizes) {
    StringBuilder b = new StringBuilder("[");
    for (int i = 0; i < sizes.length; i++) {
      b.append(i > 0 ? ", " : "").append(sizes[i]);
    }
    return b.append(']').toString();
  }

  static Reply answer(Map<String, Object> call, byte[] payload) {
    Object id = call.get("id");
    BigInteger idValue = id instanceof JsonNumber n ? n.integer() : null;
    if (idValue == null) {
      return error(id, "bad_request", "call field 'id' must be an integer, got " + dump(id), null);
    }
    if (!(call.get("group") instanceof String group) || !(call.get("op") instanceof String name)) {
      return error(id, "bad_request", "call needs string fields 'group' and 'op'", null);
    }
    Object dtype = call.get("dtype");
    if (!"float64".equals(dtype) && !"float32".equals(dtype)) {
      return error(id, "bad_request", "call field 'dtype' = " + dump(dtype)
                   + "; expected one of float64, float32", null);
    }
    long n = nonNegative(call.get("n"));
    if (n < 0) {
      return error(id, "bad_request", "call field 'n' must be a non-negative integer, got "
                   + dump(call.get("n")), null);
    }
    String what = group + "." + name;
    Op o = null;
    for (Op candidate : target.ops()) {
      if (candidate.group().equals(group) && candidate.op().equals(name)) {
        o = candidate;
      }
    }
    if (o == null) {
      return error(id, "unsupported", "target '" + target.name() + "' does not offer " + what, null);
    }
    if (!"float64".equals(dtype)) {
      return error(id, "unsupported", "target '" + target.name() + "' does not support " + dtype
                   + " for " + what + " (supports float64)", null);
    }
    boolean sizesOk = call.get("sizes") instanceof List<?> given
        && given.size() == o.sizes().length;
    if (sizesOk) {
      List<?> given = (List<?>) call.get("sizes");
      for (int k = 0; k < o.sizes().length; k++) {
        BigInteger s = given.get(k) instanceof JsonNumber num ? num.integer() : null;
        sizesOk &= s != null && s.equals(BigInteger.valueOf(o.sizes()[k]));
      }
    }
    if (!sizesOk) {
      return error(id, "bad_request", "call field 'sizes' = " + dump(call.get("sizes")) + "; "
                   + what + " takes " + sizesText(o.sizes()), null);
    }
    long per = 0;
    for (int s : o.sizes()) {
      per += s;
    }
    BigInteger want = BigInteger.valueOf(n).multiply(BigInteger.valueOf(per * 8));
    if (!want.equals(BigInteger.valueOf(payload.length))) {
      return error(id, "bad_request", "payload has " + payload.length + " bytes; n = " + n
                   + " points of sizes " + sizesText(o.sizes()) + " in float64 need " + want,
                   null);
    }
    long outBytes = n * o.output() * 8;
    if (outBytes > Integer.MAX_VALUE - 8) {
      return error(id, "bad_request", "n = " + n + " points: the output, " + outBytes
                   + " bytes, is more than this driver returns in one result (2^31 - 9); "
                   + "send smaller batches", null);
    }
    int points = (int) n;
    byte[] result = new byte[(int) outBytes];
    long start = System.nanoTime();
    try {
      ByteBuffer src = ByteBuffer.wrap(payload).order(ByteOrder.LITTLE_ENDIAN);
      ByteBuffer dst = ByteBuffer.wrap(result).order(ByteOrder.LITTLE_ENDIAN);
      int[] offsets = new int[o.sizes().length];
      for (int k = 1; k < offsets.length; k++) {
        offsets[k] = offsets[k - 1] + points * o.sizes()[k - 1] * 8;
      }
      double[][] in = new double[o.sizes().length][];
      for (int i = 0; i < points; i++) {
        for (int k = 0; k < in.length; k++) {
          int size = o.sizes()[k];
          in[k] = new double[size];
          for (int j = 0; j < size; j++) {
            in[k][j] = src.getDouble(offsets[k] + (i * size + j) * 8);
          }
        }
        double[] out = o.kernel().apply(in);
        for (int j = 0; j < o.output(); j++) {
          dst.putDouble((i * o.output() + j) * 8, out[j]);
        }
      }
    } catch (RuntimeException e) {
      StringWriter trace = new StringWriter();
      e.printStackTrace(new PrintWriter(trace));
      return error(id, "exception", what + " raised " + e.getClass().getName() + ": "
                   + e.getMessage(), trace.toString());
    }
    double seconds = (System.nanoTime() - start) * 1e-9;
    Map<String, String> h = new LinkedHashMap<>();
    h.put("type", quote("result"));
    h.put("id", jsonOf(id));
    h.put("dtype", quote("float64"));
    h.put("n", Long.toString(n));
    h.put("m", Integer.toString(o.output()));
    h.put("seconds", Double.toString(seconds));
    return new Reply(h, result);
  }

  // -------------------------------------------------------------------------------------------
  // Hello, build information, the loop

  static String libraryVersion() {
    String v = Rotation.class.getPackage().getImplementationVersion();
    return v == null ? "unknown" : v;
  }

  static Target commonsMath() {
    return new Target(NAME, OPS, DESCRIPTION, "Apache Commons Math", "commons-math3",
                      libraryVersion());
  }

  static Target commonsGeometry() {
    return new Target(Geometry.NAME, Geometry.OPS, Geometry.DESCRIPTION,
                      "Apache Commons Geometry", "commons-geometry-euclidean",
                      Geometry.libraryVersion());
  }

  static Map<String, String> buildInfo() {
    Map<String, String> b = new LinkedHashMap<>();
    b.put("java", quote(System.getProperty("java.runtime.version")));
    b.put("jvm", quote(System.getProperty("java.vm.name") + " "
                       + System.getProperty("java.vm.version")));
    b.put("java.vendor", quote(System.getProperty("java.vendor")));
    b.put(target.key(), quote(target.version()));
    b.put("library", quote(target.library() + " " + target.version()));
    return b;
  }

  static String object(Map<String, String> fields) {
    StringBuilder b = new StringBuilder("{");
    boolean first = true;
    for (Map.Entry<String, String> e : fields.entrySet()) {
      b.append(first ? "" : ", ").append(quote(e.getKey())).append(": ").append(e.getValue());
      first = false;
    }
    return b.append('}').toString();
  }

  static Map<String, String> hello() {
    StringBuilder ops = new StringBuilder("[");
    List<Op> table = target.ops();
    for (int i = 0; i < table.size(); i++) {
      Op o = table.get(i);
      ops.append(i > 0 ? ", " : "").append("{\"group\": ").append(quote(o.group()))
          .append(", \"op\": ").append(quote(o.op())).append(", \"inputs\": ")
          .append(sizesText(o.sizes())).append(", \"output\": ").append(o.output())
          .append(", \"call\": ").append(quote(o.call())).append('}');
    }
    ops.append(']');
    Map<String, String> t = new LinkedHashMap<>();
    t.put("name", quote(target.name()));
    t.put("version", quote(target.version()));
    t.put("description", quote(String.format(target.description(), target.version(),
                                                  System.getProperty("java.version"))));
    // euler_range principal: getAngles' second angle in [-π/2, π/2] (asin, Cardan) or [0, π]
    // (acos, Euler), the others atan2's; euler_lock third_zero is the default and is never put
    // to the test: getAngles throws near and at the lock (those points are NaN).
    t.put("convention", "{\"tangent_order\": \"phi_rho\", \"quaternion_order\": \"wxyz\", "
               + "\"sim3_matrix\": \"R_t_sinv\", \"rotation_form\": \"matrix\", "
               + "\"euler_range\": \"principal\", \"euler_lock\": \"third_zero\"}");
    t.put("dtypes", "[\"float64\"]");
    t.put("ops", ops.toString());
    Map<String, String> worker = new LinkedHashMap<>();
    worker.put("language", quote("java"));
    worker.put("pid", Long.toString(ProcessHandle.current().pid()));
    worker.putAll(buildInfo());
    Map<String, String> h = new LinkedHashMap<>();
    h.put("type", quote("hello"));
    h.put("protocol", Integer.toString(PROTOCOL));
    h.put("target", object(t));
    h.put("worker", object(worker));
    return h;
  }

  static int serve(InputStream in, OutputStream out) throws IOException {
    send(out, hello(), null);
    for (;;) {
      Message m;
      try {
        m = receive(in);
      } catch (EndOfInput e) {
        return 0;
      } catch (StreamError e) {
        Map<String, String> fatal = new LinkedHashMap<>();
        fatal.put("type", quote("fatal"));
        fatal.put("message", quote("malformed message from the harness: " + e.getMessage()));
        try {
          send(out, fatal, null);
        } catch (IOException gone) {
          // the harness is gone
        }
        return EXIT_FATAL;
      }
      String type = (String) m.header().get("type");
      if (type.equals("shutdown")) {
        return 0;
      }
      Reply r = type.equals("call") ? answer(m.header(), m.payload())
          : error(m.header().get("id"), "bad_request", "unknown message type " + dump(type)
                  + "; expected call or shutdown", null);
      send(out, r.header(), r.payload());
    }
  }

  public static void main(String[] args) throws IOException {
    // the protocol's streams are fds 0 and 1; whatever the library prints goes to stderr
    OutputStream out = new BufferedOutputStream(new FileOutputStream(FileDescriptor.out), 1 << 16);
    InputStream in = new BufferedInputStream(new FileInputStream(FileDescriptor.in), 1 << 16);
    System.setOut(new PrintStream(new FileOutputStream(FileDescriptor.err), true,
                                  StandardCharsets.UTF_8));
    System.setIn(InputStream.nullInputStream());
    target = commonsMath();
    if (args.length >= 2 && args[0].equals("--target")) {
      if (args[1].equals(Geometry.NAME)) {
        target = commonsGeometry();
      } else if (!args[1].equals(NAME)) {
        System.err.println("--target " + args[1] + ": expected " + NAME + " or "
                           + Geometry.NAME);
        System.exit(2);
      }
      args = java.util.Arrays.copyOfRange(args, 2, args.length);
    }
    if (args.length == 1 && args[0].equals("--build-info")) {
      out.write((object(buildInfo()) + "\n").getBytes(StandardCharsets.UTF_8));
      out.flush();
      System.exit(0);
    }
    if (args.length != 0) {
      System.err.println("usage: " + target.name() + " [--build-info]\nServe the target "
                         + "over stdin/stdout; see verify/worker/PROTOCOL.md.");
      System.exit(2);
    }
    System.exit(serve(in, out));
  }
}
