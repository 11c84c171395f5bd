/* att.c — attitude helpers.
 *
 * Conventions (docs/physics.md, "Frames and conventions"): Hamilton
 * quaternions, scalar first, q = (w, x, y, z), rotating body vectors into
 * LVLH (v_L = q (x) v_B (x) q*);
 * Euler angles [roll, pitch, yaw] intrinsic z-y-x, R_LVLH<-B = Rz(yaw) Ry(pitch) Rx(roll).
 * Pure functions: no state, no allocation.
 */
#include "att.h"

#include <math.h>

void att_quat_mul(const double a[4], const double b[4], double out[4]) {
  /* Hamilton product: (a0 b0 - av.bv, a0 bv + b0 av + av x bv). */
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

void att_quat_conj(const double q[4], double out[4]) {
  out[0] = q[0];
  out[1] = -q[1];
  out[2] = -q[2];
  out[3] = -q[3];
}

void att_quat_normalize(double q[4]) {
  const double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0.0) || !isfinite(n)) {
    /* No attitude can be recovered from a zero or non-finite quaternion;
     * the identity is the documented fallback (callers check inputs). */
    q[0] = 1.0;
    q[1] = q[2] = q[3] = 0.0;
    return;
  }
  q[0] /= n;
  q[1] /= n;
  q[2] /= n;
  q[3] /= n;
}

void att_quat_from_euler(const double rpy[3], double q[4]) {
  /* q = qz(yaw) (x) qy(pitch) (x) qx(roll), the quaternion of Rz Ry Rx. */
  const double cr = cos(0.5 * rpy[0]), sr = sin(0.5 * rpy[0]);
  const double cp = cos(0.5 * rpy[1]), sp = sin(0.5 * rpy[1]);
  const double cy = cos(0.5 * rpy[2]), sy = sin(0.5 * rpy[2]);
  q[0] = cy * cp * cr + sy * sp * sr;
  q[1] = cy * cp * sr - sy * sp * cr;
  q[2] = cy * sp * cr + sy * cp * sr;
  q[3] = sy * cp * cr - cy * sp * sr;
}

void att_euler_from_quat(const double q[4], double rpy[3]) {
  double R[3][3];
  att_dcm_from_quat(q, R);
  /* R = Rz(y) Ry(p) Rx(r):  R20 = -sin p,  R21 = cos p sin r,  R22 = cos p cos r,
   *                         R10 = cos p sin y,  R00 = cos p cos y. */
  const double cp = sqrt(R[2][1] * R[2][1] + R[2][2] * R[2][2]);
  rpy[1] = atan2(-R[2][0], cp); /* atan2 rather than asin: well conditioned near +-pi/2 */
  if (cp > 1e-9) {
    rpy[0] = atan2(R[2][1], R[2][2]);
    rpy[2] = atan2(R[1][0], R[0][0]);
  } else {
    /* Gimbal lock (pitch = +-pi/2): only roll -+ yaw is defined.  Choose
     * roll = 0; then R01 = -sin y and R11 = cos y for either sign of pitch. */
    rpy[0] = 0.0;
    rpy[2] = atan2(-R[0][1], R[1][1]);
  }
}

void att_dcm_from_quat(const double q[4], double R[3][3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0][0] = 1.0 - 2.0 * (y * y + z * z);
  R[0][1] = 2.0 * (x * y - w * z);
  R[0][2] = 2.0 * (x * z + w * y);
  R[1][0] = 2.0 * (x * y + w * z);
  R[1][1] = 1.0 - 2.0 * (x * x + z * z);
  R[1][2] = 2.0 * (y * z - w * x);
  R[2][0] = 2.0 * (x * z - w * y);
  R[2][1] = 2.0 * (y * z + w * x);
  R[2][2] = 1.0 - 2.0 * (x * x + y * y);
}

void att_rotate(const double q[4], const double v[3], double out[3]) {
  /* v' = v + 2 w (u x v) + 2 u x (u x v), u = vector part: q (x) v (x) q*
   * for a unit q, without building the matrix. */
  const double u[3] = {q[1], q[2], q[3]};
  double t[3], ut[3];
  vec_cross(u, v, t);
  t[0] *= 2.0;
  t[1] *= 2.0;
  t[2] *= 2.0;
  vec_cross(u, t, ut);
  out[0] = v[0] + q[0] * t[0] + ut[0];
  out[1] = v[1] + q[0] * t[1] + ut[1];
  out[2] = v[2] + q[0] * t[2] + ut[2];
}

void att_rotate_inv(const double q[4], const double v[3], double out[3]) {
  double qc[4];
  att_quat_conj(q, qc);
  att_rotate(qc, v, out);
}

void att_rotvec_from_quat(const double q[4], double rv[3]) {
  /* Shortest arc: q and -q are the same rotation; pick w >= 0 so the angle
   * 2 atan2(|v|, w) lies in [0, pi]. */
  const double sgn = q[0] < 0.0 ? -1.0 : 1.0;
  const double w = sgn * q[0];
  const double v[3] = {sgn * q[1], sgn * q[2], sgn * q[3]};
  const double n = vec_norm(v);
  double k;
  if (n < 1e-12) {
    /* angle / n -> 2/w (1 - n^2 / (3 w^2)) as n -> 0 (series of atan). */
    k = w > 0.0 ? 2.0 / w * (1.0 - n * n / (3.0 * w * w)) : 0.0;
  } else {
    k = 2.0 * atan2(n, w) / n;
  }
  rv[0] = k * v[0];
  rv[1] = k * v[1];
  rv[2] = k * v[2];
}

void att_quat_from_rotvec(const double rv[3], double q[4]) {
  const double a = vec_norm(rv);
  /* sin(a/2)/a -> 1/2 - a^2/48 for small a (error ~ a^4/3840). */
  const double k = a < 1e-6 ? 0.5 - a * a / 48.0 : sin(0.5 * a) / a;
  q[0] = cos(0.5 * a);
  q[1] = k * rv[0];
  q[2] = k * rv[1];
  q[3] = k * rv[2];
}

double att_error_angle(const double q_target[4], const double q[4]) {
  double qc[4], dq[4];
  att_quat_conj(q_target, qc);
  att_quat_mul(qc, q, dq);
  const double n = sqrt(dq[1] * dq[1] + dq[2] * dq[2] + dq[3] * dq[3]);
  return 2.0 * atan2(n, fabs(dq[0])); /* |w|: shortest arc, in [0, pi] */
}
