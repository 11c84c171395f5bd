/* physics_test.h — shared by the physics and actuator tests, no Bullet:
 * the step they run at and the truth-side vector algebra (rotations,
 * products), written out here on purpose, independent of model/math and of
 * Bullet; the thruster and wheel parameters of one bus.
 */
#ifndef SD_PHYSICS_TEST_H
#define SD_PHYSICS_TEST_H

#include "act.h"
#include "sd_test.h"

#include <math.h>
#include <string.h>

#define K_PI 3.14159265358979323846
#define HZ 200.0          /* the physics step the tests run at (the world's default) */
#define DT (1.0 / HZ)

static inline void t_rot(const double q[4], const double v[3], double out[3]) {
  /* R(q) v for Hamilton q = (w, x, y, z): the full matrix, written out. */
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; i++) out[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

static inline void t_quat_axis_angle(const double axis[3], double angle, double q[4]) {
  const double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  const double s = sin(0.5 * angle) / n;
  q[0] = cos(0.5 * angle);
  q[1] = axis[0] * s;
  q[2] = axis[1] * s;
  q[3] = axis[2] * s;
}

static inline void t_matvec(const double M[3][3], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = M[i][0] * v[0] + M[i][1] * v[1] + M[i][2] * v[2];
}

static inline double t_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double t_norm(const double a[3]) { return sqrt(t_dot(a, a)); }

static inline double t_dist(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return t_norm(d);
}

static inline void t_cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

static inline act_params bus_params(void) {
  act_params p;
  p.mass_kg = 30.11;
  p.thrust_max_N = 0.1;
  p.torque_max_Nm = 0.2;
  p.wheel_capacity_Nms = 0.5;
  p.isp_s = 60.0;
  return p;
}

#endif
