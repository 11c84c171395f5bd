/* att.h — attitude helpers (quaternions, Euler angles, rotation vectors;
 * docs/physics.md, "Frames and conventions").
 *
 * Quaternions are Hamilton, scalar first, q = (w, x, y, z), and rotate body
 * vectors into LVLH: v_L = q (x) v_B (x) q*.  Euler angles are [roll, pitch,
 * yaw], intrinsic z-y-x: R_LVLH<-B = Rz(yaw) Ry(pitch) Rx(roll).
 * Pure functions, no state, no allocation.
 */
#ifndef SD_ATT_H
#define SD_ATT_H

#include "vec.h"

#ifdef __cplusplus
extern "C" {
#endif

void att_quat_from_euler(const double rpy[3], double q[4]);
/* Inverse of att_quat_from_euler; pitch in [-pi/2, pi/2]. */
void att_euler_from_quat(const double q[4], double rpy[3]);
void att_quat_mul(const double a[4], const double b[4], double out[4]); /* a (x) b */
void att_quat_conj(const double q[4], double out[4]);
void att_quat_normalize(double q[4]);
/* v_out = q (x) v (x) q*  (body -> LVLH for a body attitude q). */
void att_rotate(const double q[4], const double v[3], double out[3]);
/* v_out = q* (x) v (x) q  (LVLH -> body). */
void att_rotate_inv(const double q[4], const double v[3], double out[3]);
/* Rotation matrix R (row-major) with v_out = R v equal to att_rotate. */
void att_dcm_from_quat(const double q[4], double R[3][3]);
/* Rotation vector (axis * angle, angle in [0, pi]) of q; shortest arc. */
void att_rotvec_from_quat(const double q[4], double rv[3]);
void att_quat_from_rotvec(const double rv[3], double q[4]);
/* Attitude error angle [rad] in [0, pi]: rotation angle of q_target^-1 (x) q. */
double att_error_angle(const double q_target[4], const double q[4]);

#ifdef __cplusplus
}
#endif
#endif
