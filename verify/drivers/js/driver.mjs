// The JavaScript driver: gl-matrix and three.js served over the lieverify worker protocol
// (verify/worker/PROTOCOL.md), one target per process: `node driver.mjs gl-matrix` or
// `node driver.mjs three` (the Makefile writes launchers ../build/gl-matrix and ../build/three).
//
// Layout: the harness sends matrices row-major and quaternions in the declared order
// (quaternion_order xyzw, the order both libraries store them in). The driver moves bits only:
// it copies each input's bytes (as 32- or 64-bit integers, so no value is converted, NaN
// payloads included) into the library's own storage order, column-major for matrices
// (gl-matrix's mat3/mat4 and three's Matrix3/Matrix4.elements), hands the kernel typed-array
// views of them, and moves the kernel's outputs back the same way. Everything between is the
// kernel: the library calls a user makes, shown in full in each `function k_...` below (the
// reproducers, verify/drivers/js_targets.py, copy these functions verbatim).
//
// gl-matrix computes in double and stores into its ARRAY_TYPE: Float32Array by default (a
// float32 call: the library's default) and Float64Array after
// glMatrix.setMatrixArrayType(Float64Array) (a float64 call). three.js holds plain JS numbers:
// float64 only.
//
// `node driver.mjs TARGET --build-info` prints node's and the library's versions as JSON.

import fs from 'node:fs';

const PROTOCOL = 1;
const MAX_HEADER = 1 << 20;
const MAX_PAYLOAD = 1 << 30;
const EXIT_FATAL = 3;
const HERE = new URL('.', import.meta.url);

// ---------------------------------------------------------------------------------------------
// Kernels. Arguments: the inputs (typed-array views, in the library's storage order), then
// `out`, an array of the current ARRAY_TYPE (gl-matrix) or a Float64Array (three) to fill.

let glMatrix, mat3, mat4, quat, vec3, THREE;

// S³ Exp: gl-matrix has no rotation-vector constructor besides setAxisAngle (which needs an
// axis and an angle); quat.exp is the quaternion exponential exp(w)(cos‖v‖, sin‖v‖ v/‖v‖), so
// the exponential of the pure quaternion (φ/2, 0) is the unit quaternion of rotation vector φ.
// Halving is exact for every component except subnormal ones (they may lose their last bit,
// an absolute change below 2⁻¹⁰⁷⁴ (float64) or 2⁻¹⁴⁹ (float32), invisible in the normwise
// error of a unit quaternion).
function k_glm_s3_exp(phi, out) {
  const v = quat.fromValues(phi[0] * 0.5, phi[1] * 0.5, phi[2] * 0.5, 0);
  quat.exp(out, v);
}

// S³ Log: quat.ln is the quaternion logarithm (log‖q‖, atan2(‖v‖, w) v/‖v‖), so 2·ln(q)'s
// vector part is the rotation vector of a unit q with w ≥ 0; for w < 0 it is the other branch
// (angle > π), so q is replaced by −q there, as the catalogue's Log takes the w ≥ 0
// representative. The sign flip and the factor 2 are exact.
function k_glm_s3_log(q, out) {
  const p = q[3] < 0 ? quat.fromValues(-q[0], -q[1], -q[2], -q[3]) : q;
  const l = quat.ln(quat.create(), p);
  vec3.set(out, 2 * l[0], 2 * l[1], 2 * l[2]);
}

function k_glm_s3_compose(a, b, out) {
  quat.multiply(out, a, b);
}

// quat.invert is conj(q)/‖q‖² (the inverse of any non-zero quaternion; quat.conjugate is the
// cheaper one for unit quaternions).
function k_glm_s3_inverse(q, out) {
  quat.invert(out, q);
}

function k_glm_s3_act(q, p, out) {
  vec3.transformQuat(out, p, q);
}

// Shoemake's method; its w may be negative (branches other than trace > 0), and the catalogue's
// to_quaternion is the w ≥ 0 representative: such a q is negated (sign flips only).
function k_glm_so3_to_quaternion(m, out) {
  quat.fromMat3(out, m);
  if (out[3] < 0) quat.set(out, -out[0], -out[1], -out[2], -out[3]);
}

function k_glm_so3_from_quaternion(q, out) {
  mat3.fromQuat(out, q);
}

function k_glm_so3_compose(a, b, out) {
  mat3.multiply(out, a, b);
}

function k_glm_so3_inverse(m, out) {
  mat3.transpose(out, m);
}

function k_glm_so3_act(m, p, out) {
  vec3.transformMat3(out, p, m);
}

// S³ interpolate: quat.slerp(out, a, b, t) (quat.js). It negates b where the dot product
// a·b < 0, i.e. takes the shorter arc: the catalogue's interpolate (principal Log), not its
// slerp. Where 1 − a·b ≤ glMatrix.EPSILON (1e-6) it interpolates linearly, without
// normalising. t is not clamped (its documentation says "in the range [0-1]"; the code
// extrapolates outside it).
function k_glm_s3_interpolate(a, b, t, out) {
  quat.slerp(out, a, b, t[0]);
}

// S³ from_axis_angle: quat.setAxisAngle(out, axis, rad): (sin(rad/2) axis, cos(rad/2)), the
// axis used as given (not normalised: the library assumes a unit axis).
function k_glm_s3_from_axis_angle(axis, angle, out) {
  quat.setAxisAngle(out, axis, angle[0]);
}

// SO(3) from_axis_angle: mat4.fromRotation(out, rad, axis) (it normalises the axis, by
// 1 / sqrt(x² + y² + z²), and returns null, leaving out as it was, when that length is below
// glMatrix.EPSILON: raised), its upper 3×3 block by mat3.fromMat4 (copies).
function k_glm_so3_from_axis_angle(axis, angle, out) {
  const m = mat4.create();
  if (mat4.fromRotation(m, angle[0], axis) === null) {
    throw new Error('mat4.fromRotation returned null (axis length below glMatrix.EPSILON)');
  }
  mat3.fromMat4(out, m);
}

// SE(3) as mat4 (column-major 4×4): mat4.multiply; mat4.invert, the general inverse by
// cofactors (it returns null, leaving `out` as it was, for a zero determinant: that is raised);
// vec3.transformMat4, which divides by w = m[3]x + m[7]y + m[11]z + m[15], exactly 1 here.
function k_glm_se3_compose(a, b, out) {
  mat4.multiply(out, a, b);
}

function k_glm_se3_inverse(m, out) {
  if (mat4.invert(out, m) === null) throw new Error('mat4.invert returned null (determinant 0)');
}

function k_glm_se3_act(m, p, out) {
  vec3.transformMat4(out, p, m);
}

// three.js: Quaternion.setFromRotationMatrix takes a Matrix4 (it reads the upper 3×3), so the
// rotation is embedded with setFromMatrix3 (exact: copies, zeros and a one). Negated where
// w < 0, as for gl-matrix.
function k_three_so3_to_quaternion(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const q = new THREE.Quaternion().setFromRotationMatrix(R);
  if (q.w < 0) q.set(-q.x, -q.y, -q.z, -q.w);
  q.toArray(out);
}

// Matrix4.makeRotationFromQuaternion, its upper 3×3 block (setFromMatrix4 copies it).
function k_three_so3_from_quaternion(q, out) {
  const R = new THREE.Matrix4().makeRotationFromQuaternion(new THREE.Quaternion().fromArray(q));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_compose(a, b, out) {
  new THREE.Matrix3().fromArray(a).multiply(new THREE.Matrix3().fromArray(b)).toArray(out);
}

function k_three_so3_inverse(m, out) {
  new THREE.Matrix3().fromArray(m).transpose().toArray(out);
}

function k_three_so3_act(m, p, out) {
  new THREE.Vector3().fromArray(p).applyMatrix3(new THREE.Matrix3().fromArray(m)).toArray(out);
}

// SE(3) as Matrix4: multiply, invert (the general inverse by cofactors; the zero matrix for a
// zero determinant), Vector3.applyMatrix4 (it multiplies by 1 / w, w exactly 1 here).
function k_three_se3_compose(a, b, out) {
  new THREE.Matrix4().fromArray(a).multiply(new THREE.Matrix4().fromArray(b)).toArray(out);
}

function k_three_se3_inverse(m, out) {
  new THREE.Matrix4().fromArray(m).invert().toArray(out);
}

function k_three_se3_act(m, p, out) {
  new THREE.Vector3().fromArray(p).applyMatrix4(new THREE.Matrix4().fromArray(m)).toArray(out);
}

function k_three_s3_compose(a, b, out) {
  new THREE.Quaternion().fromArray(a).multiply(new THREE.Quaternion().fromArray(b)).toArray(out);
}

// Quaternion.invert is the conjugate (its documentation: "The quaternion is assumed to have
// unit length"), which is the catalogue's S³ inverse.
function k_three_s3_inverse(q, out) {
  new THREE.Quaternion().fromArray(q).invert().toArray(out);
}

function k_three_s3_act(q, p, out) {
  new THREE.Vector3().fromArray(p).applyQuaternion(new THREE.Quaternion().fromArray(q))
    .toArray(out);
}

// S³ interpolate: Quaternion.slerpQuaternions(qa, qb, t), i.e. copy(qa).slerp(qb, t). slerp
// negates qb where the dot product is negative (the shorter arc: the catalogue's interpolate,
// not its slerp) and, where the dot product is 0.9995 or more, lerps and normalises. t is not
// clamped ("A value outside the range [0,1] will extrapolate", slerp's documentation).
function k_three_s3_interpolate(a, b, t, out) {
  new THREE.Quaternion().slerpQuaternions(new THREE.Quaternion().fromArray(a),
                                          new THREE.Quaternion().fromArray(b), t[0])
    .toArray(out);
}

// S³ from_axis_angle: Quaternion.setFromAxisAngle(axis, angle) ("@param {Vector3} axis - The
// normalized axis": used as given, not normalised).
function k_three_s3_from_axis_angle(axis, angle, out) {
  new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3().fromArray(axis), angle[0])
    .toArray(out);
}

// SO(3) from_axis_angle: Matrix4.makeRotationAxis(axis, angle) ("The normalized rotation
// axis": used as given; t = 1 − cos θ, entries t·x·y ± s·z), its upper 3×3 block.
function k_three_so3_from_axis_angle(axis, angle, out) {
  const R = new THREE.Matrix4().makeRotationAxis(new THREE.Vector3().fromArray(axis), angle[0]);
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

// SO(3) to_axis_angle: Vector4.setAxisAngleFromRotationMatrix of the Matrix4 embedding (it
// reads the upper 3×3): x, y, z the axis, w = acos((trace − 1)/2) ∈ [0, π]; with the library's
// own thresholds (0.01 on the skew part, 0.1 from the identity: angle 0, axis (1, 0, 0); else
// the angle π and an axis from the diagonal).
function k_three_so3_to_axis_angle(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  new THREE.Vector4().setAxisAngleFromRotationMatrix(R).toArray(out);
}

// SO(3) from_euler_<seq> / to_euler_<seq> for three's six orders: Euler(x, y, z, order) holds
// the angle about each axis by the axis's name, and order 'ABC' is R = R_A · R_B · R_C
// (Matrix4.makeRotationFromEuler: for 'XYZ' te[8] = m13 = sin y; Euler.setFromRotationMatrix's
// 'XYZ' branch: y = asin(clamp(m13)), x = atan2(−m23, m33), z = atan2(−m12, m11)), the
// catalogue's intrinsic `abc` with (α, β, γ) the angles about a, b, c: the kernels only move
// the three angles between the sequence's order and Euler's (x, y, z) slots. from_euler's
// matrix is the Matrix4's upper 3×3 block (Matrix3.setFromMatrix4 copies it); to_euler takes
// the Matrix4 embedding (setFromMatrix3: copies, zeros and a one). setFromRotationMatrix
// clamps the asin argument to [−1, 1] and, where |sin β| ≥ 0.9999999, takes the lock branch
// (the third angle 0, the first from the other two entries): the outputs are in the
// principal ranges, the third angle 0 at the lock.

function k_three_so3_from_euler_xyz(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[0], a[1], a[2], 'XYZ'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_from_euler_yxz(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[1], a[0], a[2], 'YXZ'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_from_euler_zxy(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[1], a[2], a[0], 'ZXY'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_from_euler_zyx(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[2], a[1], a[0], 'ZYX'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_from_euler_yzx(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[2], a[0], a[1], 'YZX'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_from_euler_xzy(a, out) {
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(a[0], a[2], a[1], 'XZY'));
  new THREE.Matrix3().setFromMatrix4(R).toArray(out);
}

function k_three_so3_to_euler_xyz(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'XYZ');
  out[0] = e.x; out[1] = e.y; out[2] = e.z;
}

function k_three_so3_to_euler_yxz(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'YXZ');
  out[0] = e.y; out[1] = e.x; out[2] = e.z;
}

function k_three_so3_to_euler_zxy(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'ZXY');
  out[0] = e.z; out[1] = e.x; out[2] = e.y;
}

function k_three_so3_to_euler_zyx(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'ZYX');
  out[0] = e.z; out[1] = e.y; out[2] = e.x;
}

function k_three_so3_to_euler_yzx(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'YZX');
  out[0] = e.y; out[1] = e.z; out[2] = e.x;
}

function k_three_so3_to_euler_xzy(m, out) {
  const R = new THREE.Matrix4().setFromMatrix3(new THREE.Matrix3().fromArray(m));
  const e = new THREE.Euler().setFromRotationMatrix(R, 'XZY');
  out[0] = e.x; out[1] = e.z; out[2] = e.y;
}

// Value kinds: how many floats, and where the harness's entry k goes in the library's storage
// (null: nowhere else). Matrices: row-major index → column-major index, a transpose (its own
// inverse, so the same table moves outputs back).
const transpose = (d) => Array.from({ length: d * d }, (_, k) => (k % d) * d + Math.floor(k / d));
const KIND = { vec3: [3, null], quat: [4, null], mat3: [9, transpose(3)], mat4: [16, transpose(4)],
               scalar: [1, null], axis: [3, null], angle: [1, null], axis_angle: [4, null],
               euler: [3, null] };

const op = (group, name, inputs, output, kernel) => ({ group, name, inputs, output, kernel });

const TARGETS = {
  'gl-matrix': {
    package: 'gl-matrix',
    dtypes: ['float64', 'float32'],
    description:
      'gl-matrix {version} (Node {node}): float32 with its default Float32Array, float64 after ' +
      'glMatrix.setMatrixArrayType(Float64Array). S3 exp = quat.exp of (phi/2, 0), log = ' +
      '2 quat.ln(q).xyz with q -> -q where w < 0, compose = quat.multiply, inverse = ' +
      'quat.invert, act = vec3.transformQuat; SO3 to_quaternion = quat.fromMat3 negated where ' +
      'w < 0, from_quaternion = mat3.fromQuat, compose = mat3.multiply, inverse = ' +
      'mat3.transpose, act = vec3.transformMat3; SE3 compose = mat4.multiply, inverse = ' +
      'mat4.invert, act = vec3.transformMat4; S3 interpolate = quat.slerp (the shorter arc), ' +
      'S3 from_axis_angle = quat.setAxisAngle, SO3 from_axis_angle = mat4.fromRotation ' +
      '(upper 3x3). Quaternions xyzw, mat3/mat4 column-major.',
    load: async () => {
      ({ glMatrix, mat3, mat4, quat, vec3 } = await import('gl-matrix'));
    },
    arrayType: (dtype) => {
      glMatrix.setMatrixArrayType(dtype === 'float64' ? Float64Array : Float32Array);
      return glMatrix.ARRAY_TYPE;
    },
    ops: [
      op('S3', 'exp', ['vec3'], 'quat', k_glm_s3_exp),
      op('S3', 'log', ['quat'], 'vec3', k_glm_s3_log),
      op('S3', 'compose', ['quat', 'quat'], 'quat', k_glm_s3_compose),
      op('S3', 'inverse', ['quat'], 'quat', k_glm_s3_inverse),
      op('S3', 'act', ['quat', 'vec3'], 'vec3', k_glm_s3_act),
      op('SO3', 'to_quaternion', ['mat3'], 'quat', k_glm_so3_to_quaternion),
      op('SO3', 'from_quaternion', ['quat'], 'mat3', k_glm_so3_from_quaternion),
      op('SO3', 'compose', ['mat3', 'mat3'], 'mat3', k_glm_so3_compose),
      op('SO3', 'inverse', ['mat3'], 'mat3', k_glm_so3_inverse),
      op('SO3', 'act', ['mat3', 'vec3'], 'vec3', k_glm_so3_act),
      op('SE3', 'compose', ['mat4', 'mat4'], 'mat4', k_glm_se3_compose),
      op('SE3', 'inverse', ['mat4'], 'mat4', k_glm_se3_inverse),
      op('SE3', 'act', ['mat4', 'vec3'], 'vec3', k_glm_se3_act),
      op('S3', 'interpolate', ['quat', 'quat', 'scalar'], 'quat', k_glm_s3_interpolate),
      op('S3', 'from_axis_angle', ['axis', 'angle'], 'quat', k_glm_s3_from_axis_angle),
      op('SO3', 'from_axis_angle', ['axis', 'angle'], 'mat3', k_glm_so3_from_axis_angle),
    ],
  },
  three: {
    package: 'three',
    dtypes: ['float64'],
    description:
      'three.js r{revision} ({version}, Node {node}), float64 (JS numbers): SO3 to_quaternion ' +
      '= Quaternion.setFromRotationMatrix(Matrix4.setFromMatrix3(R)) negated where w < 0, ' +
      'from_quaternion = Matrix4.makeRotationFromQuaternion (upper 3x3), compose/inverse/act = ' +
      'Matrix3.multiply/transpose, Vector3.applyMatrix3; S3 compose = Quaternion.multiply, ' +
      'inverse = Quaternion.invert (the conjugate), act = Vector3.applyQuaternion; SE3 ' +
      'compose/inverse/act = Matrix4.multiply/invert, Vector3.applyMatrix4; S3 interpolate = ' +
      'Quaternion.slerpQuaternions (the shorter arc), S3 from_axis_angle = ' +
      'Quaternion.setFromAxisAngle, SO3 from_axis_angle = Matrix4.makeRotationAxis (upper ' +
      '3x3), SO3 to_axis_angle = Vector4.setAxisAngleFromRotationMatrix; SO3 from_euler_<seq> = ' +
      'Matrix4.makeRotationFromEuler(new Euler(x, y, z, order)) (upper 3x3), to_euler_<seq> = ' +
      'Euler.setFromRotationMatrix(m, order), for the orders XYZ YXZ ZXY ZYX YZX XZY (order ' +
      "'ABC' = R_A R_B R_C, the catalogue's intrinsic abc; the angles moved between the " +
      "sequence's order and Euler's x, y, z). Quaternions xyzw, Matrix3/Matrix4.elements " +
      'column-major.',
    // to_euler's outputs: asin in [-pi/2, pi/2], atan2 in [-pi, pi]; the third angle 0 at the
    // lock (Euler.setFromRotationMatrix's lock branches)
    euler: { euler_range: 'principal', euler_lock: 'third_zero' },
    load: async () => {
      THREE = await import('three');
    },
    arrayType: () => Float64Array,
    ops: [
      op('SO3', 'to_quaternion', ['mat3'], 'quat', k_three_so3_to_quaternion),
      op('SO3', 'from_quaternion', ['quat'], 'mat3', k_three_so3_from_quaternion),
      op('SO3', 'compose', ['mat3', 'mat3'], 'mat3', k_three_so3_compose),
      op('SO3', 'inverse', ['mat3'], 'mat3', k_three_so3_inverse),
      op('SO3', 'act', ['mat3', 'vec3'], 'vec3', k_three_so3_act),
      op('SE3', 'compose', ['mat4', 'mat4'], 'mat4', k_three_se3_compose),
      op('SE3', 'inverse', ['mat4'], 'mat4', k_three_se3_inverse),
      op('SE3', 'act', ['mat4', 'vec3'], 'vec3', k_three_se3_act),
      op('S3', 'compose', ['quat', 'quat'], 'quat', k_three_s3_compose),
      op('S3', 'inverse', ['quat'], 'quat', k_three_s3_inverse),
      op('S3', 'act', ['quat', 'vec3'], 'vec3', k_three_s3_act),
      op('S3', 'interpolate', ['quat', 'quat', 'scalar'], 'quat', k_three_s3_interpolate),
      op('S3', 'from_axis_angle', ['axis', 'angle'], 'quat', k_three_s3_from_axis_angle),
      op('SO3', 'from_axis_angle', ['axis', 'angle'], 'mat3', k_three_so3_from_axis_angle),
      op('SO3', 'to_axis_angle', ['mat3'], 'axis_angle', k_three_so3_to_axis_angle),
      op('SO3', 'from_euler_xyz', ['euler'], 'mat3', k_three_so3_from_euler_xyz),
      op('SO3', 'from_euler_yxz', ['euler'], 'mat3', k_three_so3_from_euler_yxz),
      op('SO3', 'from_euler_zxy', ['euler'], 'mat3', k_three_so3_from_euler_zxy),
      op('SO3', 'from_euler_zyx', ['euler'], 'mat3', k_three_so3_from_euler_zyx),
      op('SO3', 'from_euler_yzx', ['euler'], 'mat3', k_three_so3_from_euler_yzx),
      op('SO3', 'from_euler_xzy', ['euler'], 'mat3', k_three_so3_from_euler_xzy),
      op('SO3', 'to_euler_xyz', ['mat3'], 'euler', k_three_so3_to_euler_xyz),
      op('SO3', 'to_euler_yxz', ['mat3'], 'euler', k_three_so3_to_euler_yxz),
      op('SO3', 'to_euler_zxy', ['mat3'], 'euler', k_three_so3_to_euler_zxy),
      op('SO3', 'to_euler_zyx', ['mat3'], 'euler', k_three_so3_to_euler_zyx),
      op('SO3', 'to_euler_yzx', ['mat3'], 'euler', k_three_so3_to_euler_yzx),
      op('SO3', 'to_euler_xzy', ['mat3'], 'euler', k_three_so3_to_euler_xzy),
    ],
  },
};

// ---------------------------------------------------------------------------------------------
// JSON: JSON.parse cannot tell 9 from 9.0, and the protocol's integer fields must be integers,
// so headers are parsed here. A number written with a fraction or an exponent, or an integer
// beyond 2^53, becomes a JsonNumber (its text kept); integers become JS numbers.

class JsonNumber {
  constructor(text) {
    this.text = text;
    this.value = Number(text);
  }
  toJSON() {
    return this.value;
  }
}

class JsonError extends Error {}

function parseJson(text) {
  let pos = 0;
  const fail = (what) => {
    throw new JsonError(`${what} at character ${pos}`);
  };
  const ws = () => {
    while (pos < text.length && ' \t\n\r'.includes(text[pos])) pos++;
  };
  const value = (depth) => {
    if (depth > 256) fail('JSON nested too deeply');
    ws();
    if (pos >= text.length) fail('expected a JSON value, found the end of the header');
    const c = text[pos];
    if (c === '{') return object(depth);
    if (c === '[') return array(depth);
    if (c === '"') return string();
    for (const [word, v] of [['true', true], ['false', false], ['null', null]]) {
      if (text.startsWith(word, pos)) {
        pos += word.length;
        return v;
      }
    }
    if (c === '-' || (c >= '0' && c <= '9')) return number();
    fail(`unexpected character ${JSON.stringify(c)} (NaN and Infinity are not JSON)`);
  };
  const object = (depth) => {
    const out = {};
    pos++;
    ws();
    if (text[pos] === '}') {
      pos++;
      return out;
    }
    for (;;) {
      ws();
      if (text[pos] !== '"') fail('expected a string key in a JSON object');
      const key = string();
      ws();
      if (text[pos] !== ':') fail("expected ':' after a JSON object key");
      pos++;
      const v = value(depth + 1);
      Object.defineProperty(out, key, { value: v, enumerable: true, writable: true,
                                        configurable: true });
      ws();
      if (text[pos] === ',') {
        pos++;
        continue;
      }
      if (text[pos] === '}') {
        pos++;
        return out;
      }
      fail("expected ',' or '}' in a JSON object");
    }
  };
  const array = (depth) => {
    const out = [];
    pos++;
    ws();
    if (text[pos] === ']') {
      pos++;
      return out;
    }
    for (;;) {
      out.push(value(depth + 1));
      ws();
      if (text[pos] === ',') {
        pos++;
        continue;
      }
      if (text[pos] === ']') {
        pos++;
        return out;
      }
      fail("expected ',' or ']' in a JSON array");
    }
  };
  const string = () => {
    const start = pos;
    pos++;
    for (;;) {
      if (pos >= text.length) fail('unterminated JSON string');
      const c = text.charCodeAt(pos);
      if (c === 0x22) break;
      if (c < 0x20) fail('control character in a JSON string');
      if (c === 0x5c) {
        const e = text[pos + 1];
        if (e === 'u') {
          if (!/^[0-9a-fA-F]{4}$/.test(text.slice(pos + 2, pos + 6))) fail('invalid \\u escape');
          pos += 6;
        } else if (e !== undefined && '"\\/bfnrt'.includes(e)) {
          pos += 2;
        } else {
          fail('invalid escape in a JSON string');
        }
      } else {
        pos++;
      }
    }
    pos++;
    return JSON.parse(text.slice(start, pos));
  };
  const number = () => {
    const m = /^-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?/.exec(text.slice(pos, pos + 400));
    if (!m) fail('invalid JSON number');
    pos += m[0].length;
    if (m[2] === undefined && m[3] === undefined && Number.isSafeInteger(Number(m[0]))) {
      return Number(m[0]);
    }
    return new JsonNumber(m[0]);
  };
  const v = value(0);
  ws();
  if (pos !== text.length) fail('extra data after the JSON value');
  return v;
}

// A header value as JSON text, for messages (a JsonNumber keeps its own spelling).
function dump(v) {
  if (v instanceof JsonNumber) return v.text;
  if (Array.isArray(v)) return `[${v.map(dump).join(', ')}]`;
  if (v !== null && typeof v === 'object') {
    return `{${Object.entries(v).map(([k, x]) => `${JSON.stringify(k)}: ${dump(x)}`).join(', ')}}`;
  }
  return v === undefined ? 'None' : JSON.stringify(v);
}

const isNonNegInt = (v) => typeof v === 'number' && Number.isSafeInteger(v) && v >= 0;

function excerpt(bytes, limit = 80) {
  let s = "b'";
  for (const b of bytes.subarray(0, limit)) {
    if (b === 0x27 || b === 0x5c) s += '\\' + String.fromCharCode(b);
    else if (b >= 0x20 && b < 0x7f) s += String.fromCharCode(b);
    else s += '\\x' + b.toString(16).padStart(2, '0');
  }
  return s + (bytes.length > limit ? "'..." : "'");
}

// ---------------------------------------------------------------------------------------------
// Frames over fds 0 and 1. Library output cannot reach fd 1: console and process.stdout are
// pointed at stderr before anything is loaded.

class StreamError extends Error {}
class EndOfInput extends Error {}

const pause = new Int32Array(new SharedArrayBuffer(4));

function readSome(n) {
  // n bytes, fewer only at end of input
  const buf = Buffer.alloc(n);
  let done = 0;
  while (done < n) {
    let got;
    try {
      got = fs.readSync(0, buf, done, n - done, null);
    } catch (e) {
      if (e.code === 'EAGAIN') {
        Atomics.wait(pause, 0, 0, 1);
        continue;
      }
      if (e.code === 'EINTR') continue;
      if (e.code === 'EOF') break;
      throw new StreamError(`cannot read stdin: ${e.message}`);
    }
    if (got === 0) break;
    done += got;
  }
  return done === n ? buf : buf.subarray(0, done);
}

function writeAll(buf) {
  let done = 0;
  while (done < buf.length) {
    try {
      done += fs.writeSync(1, buf, done, buf.length - done);
    } catch (e) {
      if (e.code === 'EAGAIN') {
        Atomics.wait(pause, 0, 0, 1);
        continue;
      }
      throw e;
    }
  }
}

function send(header, payload = null) {
  const nbytes = payload ? payload.length : 0;
  const text = Buffer.from(JSON.stringify({ ...header, nbytes }), 'utf8');
  const prefix = Buffer.alloc(8);
  prefix.write('LVWP', 0, 'latin1');
  prefix.writeUInt32LE(text.length, 4);
  writeAll(payload && nbytes ? Buffer.concat([prefix, text, payload]) : Buffer.concat([prefix, text]));
}

const utf8 = new TextDecoder('utf-8', { fatal: true });

function receive() {
  const prefix = readSome(8);
  if (prefix.length === 0) throw new EndOfInput();
  if (prefix.length < 8) {
    throw new StreamError(`stream ended inside a message (after ${prefix.length} of 8 bytes)`);
  }
  if (prefix.toString('latin1', 0, 4) !== 'LVWP') {
    throw new StreamError(`expected the magic b'LVWP' at the start of a message, got ` +
                          `${excerpt(prefix)} (did something else write to the stream?)`);
  }
  const h = prefix.readUInt32LE(4);
  if (h < 2 || h > MAX_HEADER) throw new StreamError(`header length ${h} outside 2..${MAX_HEADER}`);
  const raw = readSome(h);
  if (raw.length < h) {
    throw new StreamError(`stream ended inside a message (after ${raw.length} of the ${h} ` +
                          'header bytes)');
  }
  let header;
  try {
    header = parseJson(utf8.decode(raw));
  } catch (e) {
    const why = e instanceof JsonError ? e.message : 'invalid UTF-8';
    throw new StreamError(`header is not UTF-8 JSON (${why}): ${excerpt(raw)}`);
  }
  if (header === null || typeof header !== 'object' || Array.isArray(header)) {
    throw new StreamError(`header must be a JSON object, got ${excerpt(raw)}`);
  }
  if (typeof header.type !== 'string') {
    throw new StreamError(`header has no string field 'type': ${excerpt(raw)}`);
  }
  if (!isNonNegInt(header.nbytes)) {
    throw new StreamError("header field 'nbytes' must be a non-negative integer, got " +
                          dump(header.nbytes));
  }
  if (header.nbytes > MAX_PAYLOAD) {
    throw new StreamError(`'${header.type}' message announces ${header.nbytes} payload bytes, ` +
                          `more than the ${MAX_PAYLOAD} accepted`);
  }
  const payload = readSome(header.nbytes);
  if (payload.length < header.nbytes) {
    throw new StreamError(`stream ended inside a message (after ${payload.length} of the ` +
                          `${header.nbytes} payload bytes)`);
  }
  return [header, payload];
}

// ---------------------------------------------------------------------------------------------
// Calls

function errorReply(id, kind, message, traceback) {
  const e = { type: 'error', id: id === undefined ? null : id, kind, message };
  if (traceback) e.traceback = traceback;
  return [e, null];
}

// Bit-exact copies between the payload and the library's arrays: integer views, so no float is
// converted on the way (a float32 NaN read into a JS number and stored back may change).
const UINT = { 8: BigUint64Array, 4: Uint32Array };

function runOp(target, o, dtype, n, payload) {
  const itemsize = dtype === 'float64' ? 8 : 4;
  const Float = dtype === 'float64' ? Float64Array : Float32Array;
  const Bits = UINT[itemsize];
  const Stored = target.arrayType(dtype);
  // the inputs, each n × size, laid out in the library's order, in aligned buffers
  const inputs = [];
  let offset = 0;
  for (const kind of o.inputs) {
    const [size, perm] = KIND[kind];
    const src = new Bits(payload.buffer.slice(payload.byteOffset + offset,
                                              payload.byteOffset + offset + n * size * itemsize));
    offset += n * size * itemsize;
    const dst = perm ? new Bits(n * size) : src;
    if (perm) {
      for (let i = 0; i < n; i++) {
        for (let k = 0; k < size; k++) dst[i * size + perm[k]] = src[i * size + k];
      }
    }
    inputs.push([new Float(dst.buffer), size]);
  }
  const [outSize, outPerm] = KIND[o.output];
  const result = new Bits(n * outSize);
  const out = new Stored(outSize);
  const outBits = new Bits(out.buffer);
  const args = new Array(inputs.length + 1);
  args[inputs.length] = out;
  const start = process.hrtime.bigint();
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < inputs.length; k++) {
      const [values, size] = inputs[k];
      args[k] = values.subarray(i * size, (i + 1) * size);
    }
    o.kernel(...args);
    for (let k = 0; k < outSize; k++) {
      result[i * outSize + (outPerm ? outPerm[k] : k)] = outBits[k];
    }
  }
  const seconds = Number(process.hrtime.bigint() - start) * 1e-9;
  return [Buffer.from(result.buffer), seconds];
}

function answer(target, call, payload) {
  const id = call.id;
  if (typeof id !== 'number' || !Number.isSafeInteger(id)) {
    return errorReply(id, 'bad_request', `call field 'id' must be an integer, got ${dump(id)}`);
  }
  if (typeof call.group !== 'string' || typeof call.op !== 'string') {
    return errorReply(id, 'bad_request', "call needs string fields 'group' and 'op'");
  }
  const dtype = call.dtype;
  if (dtype !== 'float64' && dtype !== 'float32') {
    return errorReply(id, 'bad_request',
                      `call field 'dtype' = ${dump(dtype)}; expected one of float64, float32`);
  }
  if (!isNonNegInt(call.n)) {
    return errorReply(id, 'bad_request',
                      `call field 'n' must be a non-negative integer, got ${dump(call.n)}`);
  }
  const o = target.ops.find((x) => x.group === call.group && x.name === call.op);
  const what = `${call.group}.${call.op}`;
  if (!o) return errorReply(id, 'unsupported', `target '${target.name}' does not offer ${what}`);
  if (!target.dtypes.includes(dtype)) {
    return errorReply(id, 'unsupported', `target '${target.name}' does not support ${dtype} ` +
                      `for ${what} (supports ${target.dtypes.join(', ')})`);
  }
  const sizes = o.inputs.map((k) => KIND[k][0]);
  const given = call.sizes;
  const sizesOk = Array.isArray(given) && given.length === sizes.length &&
    given.every((s, k) => typeof s === 'number' && s === sizes[k]);
  if (!sizesOk) {
    return errorReply(id, 'bad_request',
                      `call field 'sizes' = ${dump(given)}; ${what} takes ${dump(sizes)}`);
  }
  const itemsize = dtype === 'float64' ? 8 : 4;
  const want = call.n * sizes.reduce((a, b) => a + b, 0) * itemsize;
  if (payload.length !== want) {
    return errorReply(id, 'bad_request',
                      `payload has ${payload.length} bytes; n = ${call.n} points of sizes ` +
                      `${dump(sizes)} in ${dtype} need ${want}`);
  }
  let result, seconds;
  try {
    [result, seconds] = runOp(target, o, dtype, call.n, payload);
  } catch (e) {
    const name = e && e.constructor ? e.constructor.name : typeof e;
    return errorReply(id, 'exception', `${what} raised ${name}: ${e && e.message}`,
                      e && e.stack);
  }
  return [{ type: 'result', id, dtype, n: call.n, m: KIND[o.output][0], seconds }, result];
}

function hello(target) {
  return {
    type: 'hello',
    protocol: PROTOCOL,
    target: {
      name: target.name,
      version: target.version,
      description: target.description,
      convention: { tangent_order: 'phi_rho', quaternion_order: 'xyzw', sim3_matrix: 'R_t_sinv',
                    rotation_form: 'matrix', ...(target.euler || {}) },
      dtypes: target.dtypes,
      ops: target.ops.map((o) => ({ group: o.group, op: o.name,
                                    inputs: o.inputs.map((k) => KIND[k][0]),
                                    output: KIND[o.output][0] })),
    },
    worker: { language: 'javascript', pid: process.pid, ...buildInfo(target) },
  };
}

function buildInfo(target) {
  return { node: process.version, v8: process.versions.v8, package: target.package,
           [target.package]: target.version };
}

function serve(target) {
  send(hello(target));
  for (;;) {
    let header, payload;
    try {
      [header, payload] = receive();
    } catch (e) {
      if (e instanceof EndOfInput) return 0;
      const message = e instanceof StreamError ? e.message : String(e);
      try {
        send({ type: 'fatal', message: `malformed message from the harness: ${message}` });
      } catch {
        // the harness is gone
      }
      return EXIT_FATAL;
    }
    if (header.type === 'shutdown') return 0;
    if (header.type === 'call') {
      const [reply, result] = answer(target, header, payload);
      send(reply, result);
    } else {
      send(errorReply(header.id, 'bad_request', `unknown message type ${dump(header.type)}; ` +
                      'expected call or shutdown')[0]);
    }
  }
}

async function main(argv) {
  const usage = () => {
    process.stderr.write(`usage: node driver.mjs {${Object.keys(TARGETS).join('|')}} ` +
                         '[--build-info]\nServe the target over stdin/stdout; see ' +
                         'verify/worker/PROTOCOL.md.\n');
    return 2;
  };
  const name = argv[0];
  if (!Object.hasOwn(TARGETS, name) || argv.length > 2 ||
      (argv.length === 2 && argv[1] !== '--build-info')) {
    return usage();
  }
  const target = { name, ...TARGETS[name] };
  const pkg = JSON.parse(fs.readFileSync(new URL(`node_modules/${target.package}/package.json`,
                                                 HERE), 'utf8'));
  target.version = pkg.version;
  if (argv[1] === '--build-info') {
    fs.writeSync(1, JSON.stringify(buildInfo(target)) + '\n');
    return 0;
  }
  // stdout is the protocol's: whatever the libraries print goes to stderr
  const toStderr = (...args) => process.stderr.write(args.map(String).join(' ') + '\n');
  for (const k of ['log', 'info', 'debug', 'warn']) console[k] = toStderr;
  process.stdout.write = process.stderr.write.bind(process.stderr);
  if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) {
    send({ type: 'fatal', message: 'this worker needs a little-endian host' });
    return EXIT_FATAL;
  }
  try {
    await target.load();
  } catch (e) {
    send({ type: 'fatal', message: `cannot load ${target.package}: ${e && e.message}` });
    return EXIT_FATAL;
  }
  target.description = target.description.replace('{version}', target.version)
    .replace('{node}', process.version)
    .replace('{revision}', THREE ? THREE.REVISION : '');
  return serve(target);
}

process.exitCode = await main(process.argv.slice(2));
