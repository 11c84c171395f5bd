/* test_gnc.c — unit and closed-loop tests of model/math att and agents/gnc (traj, pid,
 * ctrl) and agents/nav.  Every check is against an analytic truth (hand-built
 * rotation matrices, closed-form profile values, kinematics by finite
 * differences, a rigid-body truth model), never against the module's own
 * output.  One ctest per case: `test_gnc <case>`.
 */
#include <stdint.h>

#include "att.h"
#include "ctrl.h"
#include "nav.h"
#include "pid.h"
#include "sd_test.h"
#include "traj.h"
#include "vec.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ helpers */

static void mat_mul(const double A[3][3], const double B[3][3], double C[3][3]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) C[i][j] = A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j];
}

static void mat_vec(const double A[3][3], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2];
}

static void rot_x(double a, double R[3][3]) {
  const double c = cos(a), s = sin(a);
  const double M[3][3] = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
  memcpy(R, M, sizeof M);
}
static void rot_y(double a, double R[3][3]) {
  const double c = cos(a), s = sin(a);
  const double M[3][3] = {{c, 0, s}, {0, 1, 0}, {-s, 0, c}};
  memcpy(R, M, sizeof M);
}
static void rot_z(double a, double R[3][3]) {
  const double c = cos(a), s = sin(a);
  const double M[3][3] = {{c, -s, 0}, {s, c, 0}, {0, 0, 1}};
  memcpy(R, M, sizeof M);
}

/* R_LVLH<-B = Rz(yaw) Ry(pitch) Rx(roll), built from elementary matrices. */
static void hand_dcm(const double rpy[3], double R[3][3]) {
  double X[3][3], Y[3][3], Z[3][3], ZY[3][3];
  rot_x(rpy[0], X);
  rot_y(rpy[1], Y);
  rot_z(rpy[2], Z);
  mat_mul(Z, Y, ZY);
  mat_mul(ZY, X, R);
}

static void check_mat_near(const double A[3][3], const double B[3][3], double tol) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) SD_CHECK_NEAR(A[i][j], B[i][j], tol);
}

/* Unit quaternion of an angle about a unit axis (analytic). */
static void axis_angle_quat(const double n[3], double a, double q[4]) {
  q[0] = cos(0.5 * a);
  q[1] = n[0] * sin(0.5 * a);
  q[2] = n[1] * sin(0.5 * a);
  q[3] = n[2] * sin(0.5 * a);
}

static void unit(double v[3]) {
  const double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  v[0] /= n;
  v[1] /= n;
  v[2] /= n;
}

/* Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG, Knuth MMIX). */
static double lcg(uint64_t *st) {
  *st = *st * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*st >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0;
}

static const double euler_cases[][3] = {
    {0.0, 0.0, 0.0},
    {M_PI / 8, -M_PI / 4, M_PI / 8}, /* the paper's attitude target */
    {0.3, 0.0, 0.0},
    {0.0, 0.3, 0.0},
    {0.0, 0.0, 0.3},
    {-2.5, 1.2, 3.0},
    {1.0, -1.5, -2.0},
    {3.1, 0.7, -0.4},
    {-0.2, 1.55, 0.9},
};
#define N_EULER (sizeof euler_cases / sizeof euler_cases[0])

/* -------------------------------------------------------------------- att */

static void att_euler_to_quat(void) {
  for (size_t k = 0; k < N_EULER; k++) {
    double q[4], R[3][3], H[3][3];
    att_quat_from_euler(euler_cases[k], q);
    SD_CHECK_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-15);
    att_dcm_from_quat(q, R);
    hand_dcm(euler_cases[k], H);
    check_mat_near(R, H, 1e-15);
  }
  /* Elementary rotations: +90 deg yaw maps body x onto LVLH y. */
  const double yaw90[3] = {0, 0, M_PI / 2}, ex[3] = {1, 0, 0};
  double q[4], v[3];
  att_quat_from_euler(yaw90, q);
  att_rotate(q, ex, v);
  SD_CHECK_NEAR(v[0], 0.0, 1e-15);
  SD_CHECK_NEAR(v[1], 1.0, 1e-15);
  SD_CHECK_NEAR(v[2], 0.0, 1e-15);
  /* Scalar first: identity is (1, 0, 0, 0). */
  const double zero[3] = {0, 0, 0};
  att_quat_from_euler(zero, q);
  SD_CHECK(q[0] == 1.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0);
}

static void att_euler_roundtrip(void) {
  for (size_t k = 0; k < N_EULER; k++) {
    double q[4], rpy[3];
    att_quat_from_euler(euler_cases[k], q);
    att_euler_from_quat(q, rpy);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rpy[i], euler_cases[k][i], 1e-12);
    /* and back: -q gives the same angles */
    const double mq[4] = {-q[0], -q[1], -q[2], -q[3]};
    att_euler_from_quat(mq, rpy);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rpy[i], euler_cases[k][i], 1e-12);
  }
  uint64_t st = 12345;
  for (int k = 0; k < 1000; k++) {
    const double e[3] = {M_PI * lcg(&st), 0.5 * M_PI * 0.999 * lcg(&st), M_PI * lcg(&st)};
    double q[4], rpy[3];
    att_quat_from_euler(e, q);
    att_euler_from_quat(q, rpy);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rpy[i], e[i], 1e-10);
  }
  /* Gimbal lock: angles are not unique; the recovered triple must give the
   * same rotation, pitch must be +-pi/2. */
  const double locks[][3] = {{0.4, M_PI / 2, -0.7}, {-1.0, -M_PI / 2, 2.0}, {0.3, M_PI / 2 - 1e-12, 0.2}};
  for (size_t k = 0; k < sizeof locks / sizeof locks[0]; k++) {
    double q[4], rpy[3], R0[3][3], R1[3][3];
    att_quat_from_euler(locks[k], q);
    att_euler_from_quat(q, rpy);
    SD_CHECK_NEAR(fabs(rpy[1]), M_PI / 2, 1e-7);
    hand_dcm(locks[k], R0);
    hand_dcm(rpy, R1);
    check_mat_near(R0, R1, 1e-9);
  }
}

static void att_rotate_dcm(void) {
  uint64_t st = 99;
  for (int k = 0; k < 200; k++) {
    double q[4] = {lcg(&st), lcg(&st), lcg(&st), lcg(&st)};
    att_quat_normalize(q);
    SD_CHECK_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-15);
    const double v[3] = {3 * lcg(&st), 3 * lcg(&st), 3 * lcg(&st)};
    double R[3][3], Rv[3], rv[3], back[3];
    att_dcm_from_quat(q, R);
    mat_vec(R, v, Rv);
    att_rotate(q, v, rv);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rv[i], Rv[i], 1e-14);
    /* against the sandwich product q (x) (0, v) (x) q* */
    const double pv[4] = {0, v[0], v[1], v[2]};
    double qc[4], t[4], s[4];
    att_quat_conj(q, qc);
    att_quat_mul(q, pv, t);
    att_quat_mul(t, qc, s);
    SD_CHECK_NEAR(s[0], 0.0, 1e-14);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rv[i], s[i + 1], 1e-14);
    /* inverse: R^T */
    att_rotate_inv(q, v, back);
    for (int i = 0; i < 3; i++)
      SD_CHECK_NEAR(back[i], R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2], 1e-14);
    /* composition: R(a (x) b) = R(a) R(b) */
    double b[4] = {lcg(&st), lcg(&st), lcg(&st), lcg(&st)}, ab[4], Rb[3][3], Rab[3][3], RaRb[3][3];
    att_quat_normalize(b);
    att_quat_mul(q, b, ab);
    att_dcm_from_quat(b, Rb);
    att_dcm_from_quat(ab, Rab);
    mat_mul(R, Rb, RaRb);
    check_mat_near(Rab, RaRb, 1e-14);
  }
  /* DCM is orthonormal and matches the hand matrices of elementary rotations. */
  const double n_z[3] = {0, 0, 1}, n_x[3] = {1, 0, 0}, n_y[3] = {0, 1, 0};
  double q[4], R[3][3], H[3][3];
  axis_angle_quat(n_z, 0.7, q);
  att_dcm_from_quat(q, R);
  rot_z(0.7, H);
  check_mat_near(R, H, 1e-15);
  axis_angle_quat(n_x, -1.1, q);
  att_dcm_from_quat(q, R);
  rot_x(-1.1, H);
  check_mat_near(R, H, 1e-15);
  axis_angle_quat(n_y, 2.9, q);
  att_dcm_from_quat(q, R);
  rot_y(2.9, H);
  check_mat_near(R, H, 1e-15);
  /* vector helpers */
  const double a[3] = {1, 2, 3}, bb[3] = {-4, 5, 0.5};
  double c[3];
  vec_cross(a, bb, c);
  SD_CHECK_NEAR(c[0], 2 * 0.5 - 3 * 5, 0);
  SD_CHECK_NEAR(c[1], 3 * -4 - 1 * 0.5, 0);
  SD_CHECK_NEAR(c[2], 1 * 5 - 2 * -4, 0);
  SD_CHECK_NEAR(vec_dot(a, bb), -4 + 10 + 1.5, 0);
  SD_CHECK_NEAR(vec_norm(a), sqrt(14.0), 1e-15);
}

static void att_rotvec_roundtrip(void) {
  double axes[3][3] = {{1, 2, -3}, {0, 0, 1}, {-1, 0.5, 0.2}};
  const double angles[] = {0.0, 1e-14, 1e-10, 1e-7, 1e-6, 1.0001e-6, 1e-3, 0.5, 2.0,
                           M_PI - 1e-3, M_PI - 1e-8, M_PI};
  for (int a = 0; a < 3; a++) {
    unit(axes[a]);
    for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
      const double ang = angles[k];
      const double rv[3] = {ang * axes[a][0], ang * axes[a][1], ang * axes[a][2]};
      double q[4], qa[4], back[3];
      att_quat_from_rotvec(rv, q);
      axis_angle_quat(axes[a], ang, qa);
      for (int i = 0; i < 4; i++) SD_CHECK_NEAR(q[i], qa[i], 4e-16);
      att_rotvec_from_quat(qa, back);
      if (ang < M_PI) {
        for (int i = 0; i < 3; i++) SD_CHECK_NEAR(back[i], rv[i], 1e-14 + 1e-12 * ang);
      } else { /* exactly pi: +axis or -axis are both right */
        SD_CHECK_NEAR(vec_norm(back), M_PI, 1e-14);
        SD_CHECK_NEAR(fabs(vec_dot(back, axes[a])), M_PI, 1e-14);
      }
      /* q and -q are the same rotation: same shortest-arc rotation vector */
      const double mq[4] = {-qa[0], -qa[1], -qa[2], -qa[3]};
      double back2[3];
      att_rotvec_from_quat(mq, back2);
      if (ang < M_PI)
        for (int i = 0; i < 3; i++) SD_CHECK_NEAR(back2[i], rv[i], 1e-14 + 1e-12 * ang);
    }
  }
  /* Beyond pi the shortest arc is 2 pi - a about the opposite axis. */
  double n[3] = {0.3, -0.4, 0.5};
  unit(n);
  double q[4], rv[3];
  axis_angle_quat(n, 4.0, q);
  att_rotvec_from_quat(q, rv);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rv[i], -(2 * M_PI - 4.0) * n[i], 1e-14);
}

static void att_error_angle_known(void) {
  double n[3] = {1, -2, 0.5};
  unit(n);
  const double angles[] = {0.0, 1e-9, 1e-4, 0.01, 0.3, 1.0, 2.5, M_PI - 1e-6};
  uint64_t st = 7;
  for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
    double qt[4] = {lcg(&st), lcg(&st), lcg(&st), lcg(&st)};
    att_quat_normalize(qt);
    double dq[4], q[4], q2[4];
    axis_angle_quat(n, angles[k], dq);
    att_quat_mul(qt, dq, q); /* q = q_t (x) dq: error angle = angle of dq */
    SD_CHECK_NEAR(att_error_angle(qt, q), angles[k], 1e-8 + 1e-12);
    att_quat_mul(dq, qt, q2); /* rotated in the other frame: same angle */
    SD_CHECK_NEAR(att_error_angle(qt, q2), angles[k], 1e-8);
    const double mq[4] = {-q[0], -q[1], -q[2], -q[3]};
    SD_CHECK_NEAR(att_error_angle(qt, mq), angles[k], 1e-8);
  }
  /* small angles to full relative precision about the identity target */
  const double id[4] = {1, 0, 0, 0};
  double q[4];
  axis_angle_quat(n, 1e-9, q);
  SD_CHECK_NEAR(att_error_angle(id, q), 1e-9, 1e-22);
  /* beyond pi: shortest arc */
  axis_angle_quat(n, 5.0, q);
  SD_CHECK_NEAR(att_error_angle(id, q), 2 * M_PI - 5.0, 1e-14);
  /* paper target vs identity: angle of Rz Ry Rx, trace formula */
  double R[3][3];
  hand_dcm(euler_cases[1], R);
  double qp[4];
  att_quat_from_euler(euler_cases[1], qp);
  SD_CHECK_NEAR(att_error_angle(id, qp), acos(0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0)), 1e-14);
}

/* ------------------------------------------------------------------- traj */

static void profile_checks(traj_profile prof, double vpk, double apk, const double *bounds, int nb) {
  const int64_t t0 = 7000000001LL; /* [ns] an odd start time */
  const int64_t T = 500000000000LL;  /* 500 s */
  const double Ts = 500.0;
  double s, sd, sdd;
  traj_profile_eval(prof, t0, T, t0 - 1000000000LL, &s, &sd, &sdd);
  SD_CHECK(s == 0.0 && sd == 0.0 && sdd == 0.0);
  traj_profile_eval(prof, t0, T, t0, &s, &sd, &sdd);
  SD_CHECK_NEAR(s, 0.0, 0);
  SD_CHECK_NEAR(sd, 0.0, 0);
  traj_profile_eval(prof, t0, T, t0 + T, &s, &sd, &sdd);
  SD_CHECK_NEAR(s, 1.0, 0);
  SD_CHECK_NEAR(sd, 0.0, 0);
  traj_profile_eval(prof, t0, T, t0 + 2 * T, &s, &sd, &sdd);
  SD_CHECK(s == 1.0 && sd == 0.0 && sdd == 0.0);
  /* peak speed at mid-time, accelerations */
  traj_profile_eval(prof, t0, T, t0 + T / 2, &s, &sd, &sdd);
  SD_CHECK_NEAR(s, 0.5, 1e-12);
  SD_CHECK_NEAR(sd, vpk / Ts, 1e-15);
  traj_profile_eval(prof, t0, T, t0 + T / 10, &s, &sd, &sdd);
  SD_CHECK_NEAR(sdd, apk / (Ts * Ts), 1e-18);
  SD_CHECK_NEAR(s, 0.5 * apk * 0.01, 1e-12); /* s = a t^2 / 2 at t = T/10 */
  traj_profile_eval(prof, t0, T, t0 + T - T / 10, &s, &sd, &sdd);
  SD_CHECK_NEAR(sdd, -apk / (Ts * Ts), 1e-18);
  SD_CHECK_NEAR(s, 1.0 - 0.5 * apk * 0.01, 1e-12);
  /* continuity of s and ds across each phase boundary (+-1 ns: s moves by
   * at most 2 ns * vpk / T, sd by 2 ns * apk / T^2) */
  for (int b = 0; b < nb; b++) {
    const int64_t tb = t0 + (int64_t)(bounds[b] * (double)T);
    double s1, sd1, sdd1, s2, sd2, sdd2;
    traj_profile_eval(prof, t0, T, tb - 1, &s1, &sd1, &sdd1);
    traj_profile_eval(prof, t0, T, tb + 1, &s2, &sd2, &sdd2);
    SD_CHECK_NEAR(s1, s2, 2e-9 * vpk / Ts + 1e-15);
    SD_CHECK_NEAR(sd1, sd2, 2e-9 * apk / (Ts * Ts) + 1e-17);
    SD_CHECK(fabs(sdd1 - sdd2) <= 2.0 * apk / (Ts * Ts)); /* sdd may jump, by at most 2a */
  }
  /* numeric integration (trapezoid rule, 1 ms) of sdd gives sd, of sd gives s */
  const int64_t h = 1000000LL;
  double prev_s, prev_sd, prev_sdd;
  traj_profile_eval(prof, t0, T, t0, &prev_s, &prev_sd, &prev_sdd);
  double int_sd = 0.0, int_s = 0.0, max_e_sd = 0.0, max_e_s = 0.0;
  for (int64_t t = t0 + h; t <= t0 + T; t += h) {
    traj_profile_eval(prof, t0, T, t, &s, &sd, &sdd);
    int_sd += 0.5 * (prev_sdd + sdd) * 1e-3;
    int_s += 0.5 * (prev_sd + sd) * 1e-3;
    max_e_sd = fmax(max_e_sd, fabs(int_sd - sd));
    max_e_s = fmax(max_e_s, fabs(int_s - s));
    prev_sd = sd;
    prev_sdd = sdd;
    SD_CHECK(s >= 0.0 && s <= 1.0 && sd >= 0.0 && sd <= vpk / Ts + 1e-15);
  }
  /* Trapezoid rule error: exact for the piecewise-linear sd except at the
   * sdd jumps (<= a h per jump); O(h^2) for s. */
  SD_CHECK(max_e_sd < 4 * apk / (Ts * Ts) * 1e-3);
  SD_CHECK(max_e_s < 1e-8);
  SD_CHECK_NEAR(int_s, 1.0, 1e-8);
  SD_CHECK_NEAR(int_sd, 0.0, 2 * apk / (Ts * Ts) * 1e-3);
}

static void traj_trapezoid(void) {
  const double b[] = {1.0 / 3.0, 2.0 / 3.0};
  profile_checks(TRAJ_TRAPEZOIDAL, 1.5, 4.5, b, 2);
  /* the phase values: s(T/3) = 1/4, s(2T/3) = 3/4, cruise at 1.5/T */
  double s, sd, sdd;
  traj_profile_eval(TRAJ_TRAPEZOIDAL, 0, 300000000000LL, 100000000000LL, &s, &sd, &sdd);
  SD_CHECK_NEAR(s, 0.25, 1e-14);
  SD_CHECK_NEAR(sd, 1.5 / 300.0, 1e-16);
  SD_CHECK_NEAR(sdd, 0.0, 0);
  traj_profile_eval(TRAJ_TRAPEZOIDAL, 0, 300000000000LL, 200000000000LL, &s, &sd, &sdd);
  SD_CHECK_NEAR(s, 0.75, 1e-14);
  SD_CHECK_NEAR(sd, 1.5 / 300.0, 1e-16);
}

static void traj_triangle(void) {
  const double b[] = {0.5};
  profile_checks(TRAJ_TRIANGULAR, 2.0, 4.0, b, 1);
}

static void make_paper_traj(traj_params *tp, traj_profile prof) {
  const double rpy1[3] = {M_PI / 8, -M_PI / 4, M_PI / 8}, rpy0[3] = {0, 0, 0};
  tp->p0[0] = tp->p0[1] = tp->p0[2] = 0.0;
  tp->p1[0] = 25.0;
  tp->p1[1] = 25.0;
  tp->p1[2] = -10.0;
  att_quat_from_euler(rpy0, tp->q0);
  att_quat_from_euler(rpy1, tp->q1);
  tp->t0_ns = 0;
  tp->T_ns = 500000000000LL;
  tp->profile = prof;
}

static void traj_position(void) {
  for (int pr = 0; pr < 2; pr++) {
    traj_params tp;
    make_paper_traj(&tp, (traj_profile)pr);
    tp.p0[0] = 1.0;
    tp.p0[1] = -2.0;
    tp.p0[2] = 3.0;
    tp.t0_ns = 20000000000LL;
    traj_ref r;
    traj_eval(&tp, tp.t0_ns + tp.T_ns / 2, &r);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(r.p[i], 0.5 * (tp.p0[i] + tp.p1[i]), 1e-12);
    const double vpk = pr == 0 ? 1.5 : 2.0;
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(r.v[i], vpk * (tp.p1[i] - tp.p0[i]) / 500.0, 1e-14);
    SD_CHECK(r.done == 0);
    traj_eval(&tp, 0, &r); /* before t0: start pose at rest */
    for (int i = 0; i < 3; i++) {
      SD_CHECK(r.p[i] == tp.p0[i] && r.v[i] == 0.0 && r.a[i] == 0.0);
      SD_CHECK(r.w_B[i] == 0.0 && r.dw_B[i] == 0.0);
    }
    for (int i = 0; i < 4; i++) SD_CHECK_NEAR(r.q[i], tp.q0[i], 1e-16);
    traj_eval(&tp, tp.t0_ns + tp.T_ns, &r); /* end: exactly p1, at rest, done */
    for (int i = 0; i < 3; i++) SD_CHECK(r.p[i] == tp.p1[i] && r.v[i] == 0.0 && r.a[i] == 0.0);
    SD_CHECK(r.done == 1);
    /* straight line: every point is on the segment, a = apk d / T^2 */
    const double apk = pr == 0 ? 4.5 : 4.0;
    traj_eval(&tp, tp.t0_ns + tp.T_ns / 7, &r);
    double d[3], e[3], c[3];
    for (int i = 0; i < 3; i++) {
      d[i] = tp.p1[i] - tp.p0[i];
      e[i] = r.p[i] - tp.p0[i];
      SD_CHECK_NEAR(r.a[i], apk * d[i] / (500.0 * 500.0), 1e-15);
    }
    vec_cross(d, e, c);
    SD_CHECK_NEAR(vec_norm(c), 0.0, 1e-10);
  }
}

static void traj_attitude(void) {
  for (int pr = 0; pr < 2; pr++) {
    traj_params tp;
    make_paper_traj(&tp, (traj_profile)pr);
    traj_ref r;
    const double total = att_error_angle(tp.q0, tp.q1);
    SD_CHECK(total > 0.5);
    /* at the end: q1 (same rotation; sign continuous) */
    traj_eval(&tp, tp.T_ns, &r);
    SD_CHECK_NEAR(att_error_angle(tp.q1, r.q), 0.0, 1e-12);
    for (int i = 0; i < 4; i++) SD_CHECK_NEAR(fabs(r.q[i]), fabs(tp.q1[i]), 1e-15);
    /* just before the end the slerp is within a hair of q1 too */
    traj_eval(&tp, tp.T_ns - 1, &r);
    for (int i = 0; i < 4; i++) SD_CHECK_NEAR(r.q[i], tp.q1[i], 1e-12);
    /* angle from q0 at time t = s(t) * total; angle to q1 = (1 - s) total */
    for (int k = 0; k <= 50; k++) {
      const int64_t t = tp.T_ns / 50 * k;
      double s, sd, sdd;
      traj_profile_eval(tp.profile, tp.t0_ns, tp.T_ns, t, &s, &sd, &sdd);
      traj_eval(&tp, t, &r);
      SD_CHECK_NEAR(att_error_angle(tp.q0, r.q), s * total, 1e-12);
      SD_CHECK_NEAR(att_error_angle(tp.q1, r.q), (1.0 - s) * total, 1e-12);
      SD_CHECK_NEAR(vec_norm(r.w_B), sd * total, 1e-15);
      SD_CHECK_NEAR(vec_norm(r.dw_B), fabs(sdd) * total, 1e-15);
    }
    /* kinematics by finite differences: w_B = 2 vec(q^-1 dq/dt),
     * dw_B = dw/dt (constant axis); at times away from the phase
     * boundaries, where sdd jumps. */
    const int64_t ts[] = {tp.T_ns / 5, tp.T_ns * 9 / 20, tp.T_ns * 4 / 5};
    for (int k = 0; k < 3; k++) {
      const int64_t h = 10000000LL; /* 10 ms */
      traj_ref rm, rp;
      traj_eval(&tp, ts[k], &r);
      traj_eval(&tp, ts[k] - h, &rm);
      traj_eval(&tp, ts[k] + h, &rp);
      double qd[4], qc[4], w[4];
      for (int i = 0; i < 4; i++) qd[i] = (rp.q[i] - rm.q[i]) / 0.02;
      att_quat_conj(r.q, qc);
      att_quat_mul(qc, qd, w);
      for (int i = 0; i < 3; i++) {
        SD_CHECK_NEAR(2.0 * w[i + 1], r.w_B[i], 1e-10);
        SD_CHECK_NEAR((rp.w_B[i] - rm.w_B[i]) / 0.02, r.dw_B[i], 1e-12);
      }
    }
    /* shortest arc: -q1 is the same target and gives the same path */
    traj_params tn = tp;
    for (int i = 0; i < 4; i++) tn.q1[i] = -tp.q1[i];
    traj_ref rn;
    traj_eval(&tp, tp.T_ns / 3, &r);
    traj_eval(&tn, tp.T_ns / 3, &rn);
    SD_CHECK_NEAR(att_error_angle(r.q, rn.q), 0.0, 1e-12);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(rn.w_B[i], r.w_B[i], 1e-15);
  }
  /* a target 4 rad away about n is reached the short way (2 pi - 4 about -n) */
  traj_params tp;
  make_paper_traj(&tp, TRAJ_TRAPEZOIDAL);
  double n[3] = {0, 0, 1};
  const double id[4] = {1, 0, 0, 0};
  memcpy(tp.q0, id, sizeof id);
  axis_angle_quat(n, 4.0, tp.q1);
  traj_ref r;
  traj_eval(&tp, tp.T_ns / 2, &r);
  SD_CHECK_NEAR(r.w_B[2], -(2 * M_PI - 4.0) * 1.5 / 500.0, 1e-15);
  SD_CHECK_NEAR(att_error_angle(id, r.q), 0.5 * (2 * M_PI - 4.0), 1e-12);
}

/* -------------------------------------------------------------------- pid */

static void pid_pure_p(void) {
  const pid_params p = {.kp = 2.5, .ki = 0.0, .kd = 0.0, .i_max = 0.0, .u_max = 100.0};
  pid_state s;
  pid_reset(&s);
  SD_CHECK_NEAR(pid_step(&s, &p, 1.2, 7.0, 0.0, 0.1), 3.0, 1e-15);
  SD_CHECK_NEAR(pid_step(&s, &p, -2.0, 0.0, 0.5, 0.1), -4.5, 1e-15); /* + feed-forward */
  SD_CHECK(s.saturated == 0);
  const pid_params pd = {.kp = 2.0, .ki = 0.0, .kd = 3.0, .i_max = 0.0, .u_max = 100.0};
  SD_CHECK_NEAR(pid_step(&s, &pd, 1.0, -0.5, 0.25, 0.1), 2.0 - 1.5 + 0.25, 1e-15);
}

static void pid_integral(void) {
  const pid_params p = {.kp = 0.0, .ki = 0.5, .kd = 0.0, .i_max = 10.0, .u_max = 100.0};
  pid_state s;
  pid_reset(&s);
  double u = 0.0;
  for (int k = 1; k <= 40; k++) {
    u = pid_step(&s, &p, 2.0, 0.0, 0.0, 0.1);
    SD_CHECK_NEAR(s.integral, 2.0 * 0.1 * k, 1e-12);
    SD_CHECK_NEAR(u, 0.5 * 2.0 * 0.1 * k, 1e-12); /* ki * e * t */
  }
  /* integral bound: |ki * integral| <= i_max = 10 -> integral <= 20 */
  for (int k = 0; k < 1000; k++) u = pid_step(&s, &p, 2.0, 0.0, 0.0, 0.1);
  SD_CHECK_NEAR(u, 10.0, 1e-12);
  SD_CHECK_NEAR(s.integral, 20.0, 1e-12);
  SD_CHECK(s.saturated == 0);
  /* and it unwinds with a negative error */
  u = pid_step(&s, &p, -1.0, 0.0, 0.0, 0.1);
  SD_CHECK_NEAR(s.integral, 19.9, 1e-12);
  pid_reset(&s);
  SD_CHECK(s.integral == 0.0 && s.saturated == 0);
}

static void pid_antiwindup(void) {
  const pid_params p = {.kp = 1.0, .ki = 1.0, .kd = 0.0, .i_max = 100.0, .u_max = 2.0};
  pid_state s;
  pid_reset(&s);
  /* e = 1 for 1 s: u = 1 + t, reaches the limit 2 at t = 1 s */
  for (int k = 0; k < 10; k++) pid_step(&s, &p, 1.0, 0.0, 0.0, 0.1);
  SD_CHECK_NEAR(s.integral, 1.0, 1e-12);
  SD_CHECK(s.saturated == 0);
  /* a large error saturates: the integrator is frozen, not wound up */
  for (int k = 0; k < 100; k++) {
    const double u = pid_step(&s, &p, 5.0, 0.0, 0.0, 0.1);
    SD_CHECK_NEAR(u, 2.0, 0);
    SD_CHECK(s.saturated == 1);
    SD_CHECK_NEAR(s.integral, 1.0, 1e-12);
  }
  /* saturated against the error (feed-forward pushes the other way): the
   * integrator still unwinds */
  const double u = pid_step(&s, &p, -0.5, 0.0, 10.0, 0.1);
  SD_CHECK_NEAR(u, 2.0, 0);
  SD_CHECK_NEAR(s.integral, 0.95, 1e-12);
  /* the error reverses: the output leaves the limit at once (no windup to
   * unwind): u = kp e + ki I = -0.5 + 0.9 */
  SD_CHECK_NEAR(pid_step(&s, &p, -0.5, 0.0, 0.0, 0.1), 0.4, 1e-12);
  SD_CHECK(s.saturated == 0);
}

static void pid_output_clamp(void) {
  const pid_params p = {.kp = 10.0, .ki = 0.0, .kd = 1.0, .i_max = 0.0, .u_max = 0.1};
  pid_state s;
  pid_reset(&s);
  SD_CHECK_NEAR(pid_step(&s, &p, 1.0, 0.0, 0.0, 0.1), 0.1, 0);
  SD_CHECK(s.saturated == 1);
  SD_CHECK_NEAR(pid_step(&s, &p, -1.0, 0.0, 0.0, 0.1), -0.1, 0);
  SD_CHECK(s.saturated == 1);
  SD_CHECK_NEAR(pid_step(&s, &p, 0.0, 0.0, -3.0, 0.1), -0.1, 0); /* ff is clamped too */
  SD_CHECK_NEAR(pid_step(&s, &p, 0.0, 0.05, 0.0, 0.1), 0.05, 1e-16);
  SD_CHECK(s.saturated == 0);
}

/* ------------------------------------------------------------------- ctrl */

/* Bus (docs/physics.md, "The vehicle"; paper Table I) with four folded EHS: a box of 27.7 kg,
 * 246.3 x 246.3 x 454 mm, plus four 2.41 kg boxes 200 (x) x 122.51 (y) x
 * 444.54 (z) mm on the +-x faces, centred at y = +-61.25 mm. */
static void bus_inertia(double *mass, double I[3][3]) {
  const double mb = 27.7, a = 0.2463, c = 0.454;
  const double me = 2.41, ex = 0.2, ey = 0.12251, ez = 0.44454;
  double Ixx = mb / 12 * (a * a + c * c), Iyy = Ixx, Izz = mb / 12 * (2 * a * a);
  const double px = a / 2 + ex / 2, py = ey / 2;
  Ixx += 4 * (me / 12 * (ey * ey + ez * ez) + me * py * py);
  Iyy += 4 * (me / 12 * (ex * ex + ez * ez) + me * px * px);
  Izz += 4 * (me / 12 * (ex * ex + ey * ey) + me * (px * px + py * py));
  *mass = mb + 4 * me;
  memset(I, 0, sizeof(double[3][3]));
  I[0][0] = Ixx;
  I[1][1] = Iyy;
  I[2][2] = Izz;
  /* a small product of inertia (harness, propellant offset) so the full
   * Euler equations are exercised */
  I[0][1] = I[1][0] = 0.01;
  I[0][2] = I[2][0] = -0.005;
}

static void ctrl_gains(void) {
  double m, I[3][3];
  bus_inertia(&m, I);
  ctrl_params p;
  ctrl_default_params(&p, m, I, 0.1, 0.2, 10.0);
  /* closed loop s^3 + (kd/m) s^2 + (kp/m) s + ki/m of a double integrator:
   * critically damped at wn (2 wn, wn^2), integrator wn^3/10 */
  const double wp = 0.05, wa = 0.3;
  SD_CHECK_NEAR(p.pos.kd / m, 2 * wp, 1e-15);
  SD_CHECK_NEAR(p.pos.kp / m, wp * wp, 1e-15);
  SD_CHECK_NEAR(p.pos.ki / m, wp * wp * wp / 10, 1e-15);
  const double Imax = fmax(I[0][0], fmax(I[1][1], I[2][2]));
  SD_CHECK_NEAR(p.att.kd / Imax, 2 * wa, 1e-15);
  SD_CHECK_NEAR(p.att.kp / Imax, wa * wa, 1e-15);
  SD_CHECK_NEAR(p.att.ki / Imax, wa * wa * wa / 10, 1e-15);
  SD_CHECK_NEAR(p.pos.i_max, 0.02, 1e-15);
  SD_CHECK_NEAR(p.att.i_max, 0.04, 1e-15);
  SD_CHECK(p.mass_kg == m && p.thrust_max_N == 0.1 && p.torque_max_Nm == 0.2);
  /* a slow controller gets a lower bandwidth, never a higher one */
  ctrl_params slow;
  ctrl_default_params(&slow, m, I, 0.1, 0.2, 1.0);
  SD_CHECK(slow.att.kp < p.att.kp && slow.pos.kp <= p.pos.kp);
}

static void ctrl_limits(void) {
  double m, I[3][3];
  bus_inertia(&m, I);
  ctrl_params p;
  ctrl_default_params(&p, m, I, 0.1, 0.2, 10.0);
  ctrl_state s;
  ctrl_reset(&s);
  traj_ref ref;
  memset(&ref, 0, sizeof ref);
  ctrl_meas me;
  memset(&me, 0, sizeof me);
  /* position error that needs more than 0.1 N on a body axis */
  ref.p[0] = 1.5;
  ref.p[1] = -0.9;
  ref.p[2] = 0.6;
  const double rpy[3] = {0.2, -0.3, 0.5};
  att_quat_from_euler(rpy, me.q);
  /* attitude error e_att = rotvec(q^-1 q_ref) = ea, rates 0.5 rad/s */
  const double ea[3] = {0.4, -0.6, 0.3};
  double dq[4];
  att_quat_from_rotvec(ea, dq);
  att_quat_mul(me.q, dq, ref.q);
  me.w_B[0] = 0.5;
  me.w_B[1] = 0.2;
  me.w_B[2] = -0.3;
  ctrl_out out;
  ctrl_step(&s, &p, &ref, &me, 0.1, &out);

  /* unlimited force by hand: kp e (zero rates, no integral while saturated),
   * rotated into body axes with R^T */
  double R[3][3], hand_dcm_r[3][3];
  hand_dcm(rpy, hand_dcm_r);
  memcpy(R, hand_dcm_r, sizeof R);
  double FL[3], FB[3];
  for (int i = 0; i < 3; i++) FL[i] = p.pos.kp * ref.p[i];
  for (int i = 0; i < 3; i++) FB[i] = R[0][i] * FL[0] + R[1][i] * FL[1] + R[2][i] * FL[2];
  double mx = fmax(fabs(FB[0]), fmax(fabs(FB[1]), fabs(FB[2])));
  SD_CHECK(mx > 0.1); /* the case does need limiting */
  double top = 0.0;
  for (int i = 0; i < 3; i++) {
    SD_CHECK(fabs(out.force_B[i]) <= 0.1);
    SD_CHECK_NEAR(out.force_B[i], FB[i] * 0.1 / mx, 1e-15); /* direction kept */
    top = fmax(top, fabs(out.force_B[i]));
    SD_CHECK(s.pos[i].saturated == 1);
    SD_CHECK(s.pos[i].integral == 0.0); /* frozen while limited */
  }
  SD_CHECK_NEAR(top, 0.1, 1e-15);

  /* unlimited torque by hand: kp ea + kd (0 - w) + w x I w */
  double Iw[3], gyro[3], tau[3];
  mat_vec((const double(*)[3])I, me.w_B, Iw);
  vec_cross(me.w_B, Iw, gyro);
  /* the axes whose output opposes their error keep integrating (one step:
   * integral = e dt); the others are frozen at 0 */
  for (int i = 0; i < 3; i++) {
    tau[i] = p.att.kp * ea[i] - p.att.kd * me.w_B[i] + gyro[i];
    if (tau[i] * ea[i] < 0) tau[i] += p.att.ki * ea[i] * 0.1;
  }
  mx = fmax(fabs(tau[0]), fmax(fabs(tau[1]), fabs(tau[2])));
  SD_CHECK(mx > 0.2);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(fabs(out.torque_B[i]) <= 0.2);
    SD_CHECK_NEAR(out.torque_B[i], tau[i] * 0.2 / mx, 1e-14);
  }
  /* the axes where the output opposes the error keep integrating */
  for (int i = 0; i < 3; i++)
    if (tau[i] * ea[i] < 0) SD_CHECK_NEAR(s.att[i].integral, ea[i] * 0.1, 1e-15);
    else SD_CHECK(s.att[i].integral == 0.0);

  /* at the reference: no command, no saturation */
  ctrl_reset(&s);
  for (int i = 0; i < 3; i++) {
    me.r[i] = ref.p[i];
    me.w_B[i] = 0.0;
  }
  memcpy(me.q, ref.q, sizeof me.q);
  ctrl_step(&s, &p, &ref, &me, 0.1, &out);
  for (int i = 0; i < 3; i++) {
    SD_CHECK_NEAR(out.force_B[i], 0.0, 1e-15);
    SD_CHECK_NEAR(out.torque_B[i], 0.0, 1e-15);
  }
}

/* Truth model: point mass in free space (orbit none: LVLH inertial) and a
 * rigid body with the full Euler equations, force and torque in body axes,
 * held constant over the RK4 step. */
typedef struct plant {
  double x[13]; /* r[3] [m] LVLH, v[3] [m/s], q[4] LVLH<-B, w[3] [rad/s] body */
} plant;

typedef struct plant_in {
  double m, I[3][3], Iinv[3][3], F_B[3], tau_B[3], F_dist_L[3], tau_dist_B[3];
} plant_in;

static void inv3(const double A[3][3], double B[3][3]) {
  const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  B[0][0] = (A[1][1] * A[2][2] - A[1][2] * A[2][1]) / det;
  B[0][1] = (A[0][2] * A[2][1] - A[0][1] * A[2][2]) / det;
  B[0][2] = (A[0][1] * A[1][2] - A[0][2] * A[1][1]) / det;
  B[1][0] = (A[1][2] * A[2][0] - A[1][0] * A[2][2]) / det;
  B[1][1] = (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det;
  B[1][2] = (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / det;
  B[2][0] = (A[1][0] * A[2][1] - A[1][1] * A[2][0]) / det;
  B[2][1] = (A[0][1] * A[2][0] - A[0][0] * A[2][1]) / det;
  B[2][2] = (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det;
}

static void plant_deriv(const plant_in *in, const double x[13], double dx[13]) {
  const double *q = x + 6, *w = x + 10;
  double R[3][3], FL[3];
  /* DCM of q by hand (body -> LVLH), independent of att_rotate */
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  const double nq = qw * qw + qx * qx + qy * qy + qz * qz;
  R[0][0] = (qw * qw + qx * qx - qy * qy - qz * qz) / nq;
  R[0][1] = 2 * (qx * qy - qw * qz) / nq;
  R[0][2] = 2 * (qx * qz + qw * qy) / nq;
  R[1][0] = 2 * (qx * qy + qw * qz) / nq;
  R[1][1] = (qw * qw - qx * qx + qy * qy - qz * qz) / nq;
  R[1][2] = 2 * (qy * qz - qw * qx) / nq;
  R[2][0] = 2 * (qx * qz - qw * qy) / nq;
  R[2][1] = 2 * (qy * qz + qw * qx) / nq;
  R[2][2] = (qw * qw - qx * qx - qy * qy + qz * qz) / nq;
  mat_vec((const double(*)[3])R, in->F_B, FL);
  for (int i = 0; i < 3; i++) {
    dx[i] = x[3 + i];
    dx[3 + i] = (FL[i] + in->F_dist_L[i]) / in->m;
  }
  /* qdot = 1/2 q (x) (0, w) */
  dx[6] = 0.5 * (-qx * w[0] - qy * w[1] - qz * w[2]);
  dx[7] = 0.5 * (qw * w[0] + qy * w[2] - qz * w[1]);
  dx[8] = 0.5 * (qw * w[1] + qz * w[0] - qx * w[2]);
  dx[9] = 0.5 * (qw * w[2] + qx * w[1] - qy * w[0]);
  /* I dw = tau - w x I w */
  double Iw[3], t[3];
  mat_vec((const double(*)[3])in->I, w, Iw);
  t[0] = in->tau_B[0] + in->tau_dist_B[0] - (w[1] * Iw[2] - w[2] * Iw[1]);
  t[1] = in->tau_B[1] + in->tau_dist_B[1] - (w[2] * Iw[0] - w[0] * Iw[2]);
  t[2] = in->tau_B[2] + in->tau_dist_B[2] - (w[0] * Iw[1] - w[1] * Iw[0]);
  mat_vec((const double(*)[3])in->Iinv, t, dx + 10);
}

static void plant_rk4(plant *pl, const plant_in *in, double h) {
  double k1[13], k2[13], k3[13], k4[13], y[13];
  plant_deriv(in, pl->x, k1);
  for (int i = 0; i < 13; i++) y[i] = pl->x[i] + 0.5 * h * k1[i];
  plant_deriv(in, y, k2);
  for (int i = 0; i < 13; i++) y[i] = pl->x[i] + 0.5 * h * k2[i];
  plant_deriv(in, y, k3);
  for (int i = 0; i < 13; i++) y[i] = pl->x[i] + h * k3[i];
  plant_deriv(in, y, k4);
  for (int i = 0; i < 13; i++) pl->x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  att_quat_normalize(pl->x + 6);
}

typedef struct loop_result {
  double pos_err_end_m, att_err_end_rad;   /* at t0 + T (profile end) */
  double pos_err_hold_m, att_err_hold_rad; /* at the end of the hold */
  double max_track_pos_m, max_track_att_rad;
  double max_F_B[3], max_tau_B[3];         /* max |.| per body axis of commands */
  double impulse_L[3];                     /* int |F_i| dt, LVLH, applied */
  int saturated_ticks, nav_errors;
} loop_result;

/* Closed loop at control_hz = 10 with one tick of command latency: the
 * command computed from the sample of tick k is applied over tick k + 1. */
static void run_loop(const traj_params *tp, int64_t t_end_ns, const double F_dist_L[3],
                     const double tau_dist_B[3], const plant *init, loop_result *res) {
  plant_in in;
  bus_inertia(&in.m, in.I);
  inv3((const double(*)[3])in.I, in.Iinv);
  memcpy(in.F_dist_L, F_dist_L, sizeof in.F_dist_L);
  memcpy(in.tau_dist_B, tau_dist_B, sizeof in.tau_dist_B);
  ctrl_params cp;
  ctrl_default_params(&cp, in.m, (const double(*)[3])in.I, 0.1, 0.2, 10.0);
  ctrl_state cs;
  ctrl_reset(&cs);
  nav_params np = {.mode = NAV_TRUTH};
  nav_state ns;
  SD_CHECK(nav_init(&ns, &np) == 0);

  plant pl;
  memset(&pl, 0, sizeof pl);
  memcpy(pl.x, tp->p0, sizeof tp->p0);
  memcpy(pl.x + 6, tp->q0, sizeof tp->q0);
  if (init != NULL) pl = *init; /* else: at the start pose, at rest */

  memset(res, 0, sizeof *res);
  double pending_F[3] = {0, 0, 0}, pending_tau[3] = {0, 0, 0}; /* latency buffer */
  const int64_t tick = 100000000LL; /* 10 Hz */
  const int sub = 50;               /* RK4 steps of 2 ms per tick */
  const double h = 0.1 / sub;
  for (int64_t t = 0; t <= t_end_ns; t += tick) {
    /* world: the sensor sample of tick k (truth) */
    nav_sample smp;
    memcpy(smp.r, pl.x, sizeof smp.r);
    memcpy(smp.v, pl.x + 3, sizeof smp.v);
    memcpy(smp.q, pl.x + 6, sizeof smp.q);
    memcpy(smp.w_B, pl.x + 10, sizeof smp.w_B);
    smp.t_ns = t;
    smp.valid = 1;
    /* agent: nav -> guidance -> control */
    nav_estimate est;
    if (nav_step(&ns, &np, &smp, &est, t) != 0 || !est.valid) res->nav_errors++;
    traj_ref ref;
    traj_eval(tp, t, &ref);
    ctrl_meas me;
    memset(&me, 0, sizeof me);
    memcpy(me.r, est.r, sizeof me.r);
    memcpy(me.v, est.v, sizeof me.v);
    memcpy(me.q, est.q, sizeof me.q);
    memcpy(me.w_B, est.w_B, sizeof me.w_B);
    memset(me.sigma_r_m, 0, sizeof me.sigma_r_m); /* exact: the linear loop */
    memset(me.sigma_v_mps, 0, sizeof me.sigma_v_mps);
    ctrl_out out;
    ctrl_step(&cs, &cp, &ref, &me, 0.1, &out);
    for (int i = 0; i < 3; i++) {
      res->max_F_B[i] = fmax(res->max_F_B[i], fabs(out.force_B[i]));
      res->max_tau_B[i] = fmax(res->max_tau_B[i], fabs(out.torque_B[i]));
      if (cs.pos[i].saturated || cs.att[i].saturated) res->saturated_ticks++;
    }
    /* errors against the reference of this tick */
    double dp[3];
    for (int i = 0; i < 3; i++) dp[i] = ref.p[i] - pl.x[i];
    const double ep = vec_norm(dp), ea = att_error_angle(ref.q, pl.x + 6);
    res->max_track_pos_m = fmax(res->max_track_pos_m, ep);
    res->max_track_att_rad = fmax(res->max_track_att_rad, ea);
    if (t == tp->t0_ns + tp->T_ns) {
      res->pos_err_end_m = ep;
      res->att_err_end_rad = ea;
    }
    res->pos_err_hold_m = ep;
    res->att_err_hold_rad = ea;
    if (t == t_end_ns) break;
    /* world: step tick k with the command of tick k - 1 */
    memcpy(in.F_B, pending_F, sizeof in.F_B);
    memcpy(in.tau_B, pending_tau, sizeof in.tau_B);
    for (int k = 0; k < sub; k++) {
      /* applied LVLH force with the true attitude, for the impulse */
      double R[3][3], FL[3];
      att_dcm_from_quat(pl.x + 6, R);
      mat_vec((const double(*)[3])R, in.F_B, FL);
      plant_rk4(&pl, &in, h);
      double R2[3][3], FL2[3];
      att_dcm_from_quat(pl.x + 6, R2);
      mat_vec((const double(*)[3])R2, in.F_B, FL2);
      for (int i = 0; i < 3; i++) res->impulse_L[i] += 0.5 * (fabs(FL[i]) + fabs(FL2[i])) * h;
    }
    memcpy(pending_F, out.force_B, sizeof pending_F);
    memcpy(pending_tau, out.torque_B, sizeof pending_tau);
  }
  nav_fini(&ns);
}

static void closed_loop_case(traj_profile prof, double vpk) {
  traj_params tp;
  make_paper_traj(&tp, prof); /* (0,0,0,0,0,0) -> (25, 25, -10 m, pi/8, -pi/4, pi/8) in 500 s */
  const double zero[3] = {0, 0, 0};
  loop_result r;
  run_loop(&tp, tp.T_ns + 100000000000LL, zero, zero, NULL, &r);
  printf("profile %d: end err %.3e m %.3e rad; hold err %.3e m %.3e rad; max track %.3e m %.3e rad\n",
         (int)prof, r.pos_err_end_m, r.att_err_end_rad, r.pos_err_hold_m, r.att_err_hold_rad,
         r.max_track_pos_m, r.max_track_att_rad);
  printf("  max |F_B| %.4g %.4g %.4g N, max |tau_B| %.4g %.4g %.4g N m, saturated ticks %d\n",
         r.max_F_B[0], r.max_F_B[1], r.max_F_B[2], r.max_tau_B[0], r.max_tau_B[1], r.max_tau_B[2],
         r.saturated_ticks);
  SD_CHECK(r.nav_errors == 0);
  SD_CHECK(r.pos_err_end_m < 0.05);
  SD_CHECK(r.att_err_end_rad < 0.01);
  SD_CHECK(r.pos_err_hold_m < 0.05);
  SD_CHECK(r.att_err_hold_rad < 0.01);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(r.max_F_B[i] <= 0.1);
    SD_CHECK(r.max_tau_B[i] <= 0.2);
  }
  SD_CHECK(r.saturated_ticks == 0); /* a clean run */

  /* Rest-to-rest impulse: m int |a_ref| dt = 2 m v_peak (accelerate, then
   * brake), per LVLH axis.  First of the reference itself (1 ms midpoint
   * rule), then of the applied closed-loop force (within 2 %). */
  double m, I[3][3];
  bus_inertia(&m, I);
  const double d[3] = {25.0, 25.0, -10.0};
  for (int i = 0; i < 3; i++) {
    const double expect = 2.0 * m * vpk * fabs(d[i]) / 500.0; /* [N s] */
    double jref = 0.0;
    for (int64_t t = 500000; t < tp.T_ns; t += 1000000) {
      traj_ref ref;
      traj_eval(&tp, t, &ref);
      jref += m * fabs(ref.a[i]) * 1e-3;
    }
    printf("  axis %d: impulse 2 m v_peak %.5f N s, reference %.5f, closed loop %.5f\n", i, expect,
           jref, r.impulse_L[i]);
    /* midpoint rule: exact except in the ms cells holding a phase boundary */
    SD_CHECK_NEAR(jref, expect, 4 * m * 4.5 * fabs(d[i]) / (500.0 * 500.0) * 1e-3);
    SD_CHECK_NEAR(r.impulse_L[i], expect, 0.02 * expect);
  }
}

static void ctrl_closed_loop_trapezoid(void) { closed_loop_case(TRAJ_TRAPEZOIDAL, 1.5); }
static void ctrl_closed_loop_triangle(void) { closed_loop_case(TRAJ_TRIANGULAR, 2.0); }

/* Hold a pose against a constant disturbance switched on at t = 0: the
 * integrators remove the static error |F|/kp (6.6 cm for 6.2 mN) that a PD
 * alone would leave, and the transient stays below it. */
static void ctrl_hold_disturbance(void) {
  traj_params tp;
  make_paper_traj(&tp, TRAJ_TRAPEZOIDAL);
  memcpy(tp.p1, tp.p0, sizeof tp.p0);
  memcpy(tp.q1, tp.q0, sizeof tp.q0);
  tp.T_ns = 1000000000LL;
  const double Fd[3] = {0.005, -0.003, 0.002}, td[3] = {0.001, -0.002, 0.0015};
  loop_result r;
  run_loop(&tp, 3000000000000LL, Fd, td, NULL, &r);
  printf("hold: final err %.3e m %.3e rad; max %.3e m %.3e rad\n", r.pos_err_hold_m,
         r.att_err_hold_rad, r.max_track_pos_m, r.max_track_att_rad);
  SD_CHECK(r.pos_err_hold_m < 1e-3);
  SD_CHECK(r.att_err_hold_rad < 1e-4);
  double m, I[3][3];
  bus_inertia(&m, I);
  const double Imax = fmax(I[0][0], fmax(I[1][1], I[2][2]));
  SD_CHECK(r.max_track_pos_m < vec_norm(Fd) / (m * 0.05 * 0.05));
  SD_CHECK(r.max_track_att_rad < vec_norm(td) / (Imax * 0.3 * 0.3));
  for (int i = 0; i < 3; i++) {
    SD_CHECK(r.max_F_B[i] <= 0.1);
    SD_CHECK(r.max_tau_B[i] <= 0.2);
  }
}

/* The attitude reference is LVLH-relative, the measured rate inertial: a
 * bus exactly at its reference attitude and turning with the LVLH frame
 * (w_B = R_BL (0, 0, n), the orbit rate) needs no torque but the
 * gyroscopic feed-forward w x I w.  With n_radps left 0 the rate loop sees
 * an error n and asks for the steady torque kd n that drained a latched
 * ring's wheels (agents/main.c). */
/* ---- the position loop's noise band (ctrl.h, ctrl_band in ctrl.c) ----
 * A cubesat (point mass in free space, attitude held at identity, so F_B =
 * F_L) flown on a scripted estimate: per axis a constant-velocity Kalman
 * filter of 1 Hz position fixes (sigma 0.5 m, relative GNSS) predicted at 10
 * Hz with the commanded acceleration, as the agent's filter does; the
 * controller gets the filter's r, v and the square roots of its variances. */
static double band_gauss(uint64_t *s) { /* xorshift64* + Box-Muller */
  double u[2];
  for (int k = 0; k < 2; k++) {
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    u[k] = ((double)((*s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
  }
  return sqrt(-2.0 * log(u[0])) * cos(2.0 * M_PI * u[1]);
}

typedef struct band_run {
  double impulse_Ns;    /* sum over the axes of \int |F| dt */
  double max_err_m;     /* largest |r - r_ref| of the truth, any axis */
  double err_m[3];      /* truth r - r_ref at the end */
  double overshoot_m;   /* largest excursion past the reference, against the offset r0 */
  double integral_abs;  /* largest |integral| of the position PIDs */
  double v_end_mps[3];  /* truth velocity at the end */
  double v_cross_mps;   /* largest |v| of the truth crossing its reference */
} band_run;

/* noisy: fly on the filter; else the estimate is the truth with the
 * declared sigmas sr, sv (a real offset the estimate is sure of). */
static void band_fly(double band_k, double band_max_m, int noisy, const double r0[3], double sr, double sv,
                     double T_s, band_run *res) {
  double m, I[3][3];
  bus_inertia(&m, I);
  ctrl_params cp;
  ctrl_default_params(&cp, m, I, 0.1, 0.2, 10.0);
  cp.band_k = band_k;
  cp.band_max_m = band_max_m;
  ctrl_state cs;
  ctrl_reset(&cs);
  traj_ref ref;
  memset(&ref, 0, sizeof ref);
  ref.q[0] = 1.0;
  const double dt = 0.1, sig_fix = 0.5, q_acc = 1e-4; /* [s], [m], [m/s^2/sqrt(Hz)] */
  double r[3], v[3] = {0, 0, 0}, x[3][2], P[3][3];   /* truth; filter x (r, v), P (rr, rv, vv) */
  uint64_t seed = 0x9E3779B97F4A7C15ULL;
  for (int i = 0; i < 3; i++) {
    r[i] = r0[i];
    x[i][0] = r[i] + (noisy ? 0.35 * band_gauss(&seed) : 0.0);
    x[i][1] = 0.0;
    P[i][0] = 0.35 * 0.35;
    P[i][1] = 0.0;
    P[i][2] = 0.035 * 0.035;
  }
  memset(res, 0, sizeof *res);
  const long n = lround(T_s / dt);
  for (long k = 0; k < n; k++) {
    if (noisy && k % 10 == 0)
      for (int i = 0; i < 3; i++) { /* a fix: Kalman update */
        const double z = r[i] + sig_fix * band_gauss(&seed), S = P[i][0] + sig_fix * sig_fix;
        const double K0 = P[i][0] / S, K1 = P[i][1] / S, y = z - x[i][0];
        x[i][0] += K0 * y;
        x[i][1] += K1 * y;
        const double p00 = P[i][0], p01 = P[i][1];
        P[i][0] -= K0 * p00;
        P[i][1] -= K0 * p01;
        P[i][2] -= K1 * p01;
      }
    ctrl_meas me;
    memset(&me, 0, sizeof me);
    me.q[0] = 1.0;
    for (int i = 0; i < 3; i++) {
      me.r[i] = noisy ? x[i][0] : r[i];
      me.v[i] = noisy ? x[i][1] : v[i];
      me.sigma_r_m[i] = noisy ? sqrt(P[i][0]) : sr;
      me.sigma_v_mps[i] = noisy ? sqrt(P[i][2]) : sv;
    }
    ctrl_out out;
    ctrl_step(&cs, &cp, &ref, &me, dt, &out);
    for (int i = 0; i < 3; i++) {
      const double a = out.force_B[i] / m;
      res->impulse_Ns += fabs(out.force_B[i]) * dt;
      res->integral_abs = fmax(res->integral_abs, fabs(cs.pos[i].integral));
      const double r_before = r[i];
      r[i] += v[i] * dt + 0.5 * a * dt * dt; /* truth: exact under a constant force */
      if (r[i] * r_before < 0.0) res->v_cross_mps = fmax(res->v_cross_mps, fabs(v[i]));
      v[i] += a * dt;
      /* filter: predict with the commanded acceleration, white acceleration noise */
      x[i][0] += x[i][1] * dt + 0.5 * a * dt * dt;
      x[i][1] += a * dt;
      const double q2 = q_acc * q_acc;
      P[i][0] += 2.0 * dt * P[i][1] + dt * dt * P[i][2] + q2 * dt * dt * dt / 3.0;
      P[i][1] += dt * P[i][2] + q2 * dt * dt / 2.0;
      P[i][2] += q2 * dt;
      res->max_err_m = fmax(res->max_err_m, fabs(r[i]));
      if (r0[i] != 0.0) res->overshoot_m = fmax(res->overshoot_m, r0[i] > 0.0 ? -r[i] : r[i]);
    }
  }
  for (int i = 0; i < 3; i++) {
    res->err_m[i] = r[i];
    res->v_end_mps[i] = v[i];
  }
}

/* A cubesat at rest on its reference, flown on a noisy estimate (its
 * initial error 0.35 m, then the filter's 0.07 m and 1 mm/s): the linear
 * loop follows the estimate's error; with the band only the excess of the
 * PD error over band_k (sigma_r + T sigma_v) is answered.  For a Gaussian
 * error s of sigma_s that excess is E(|s| - b)+ / E|s| = (phi(k) - k Q(k)) /
 * phi(0) of the linear thrust (k = b / sigma_s; phi, Q the normal density
 * and tail): <= 0.21 at k >= 1, <= 0.021 at k >= 2, as b >= band_k sigma_s
 * whatever the r-v correlation.  The closed loop adds the coasting a band
 * allows (a drift below band_k sigma_v is not answered), so the bounds
 * asserted are 0.5 and 0.2 of the linear loop's impulse, and falling with
 * band_k.  The bus holds still: its truth stays within the band plus the
 * filter's error of its reference, below the 0.5 m of one fix. */
static void ctrl_band_noise(void) {
  const double r0[3] = {0, 0, 0};
  band_run lin, b1, b2;
  band_fly(0.0, INFINITY, 1, r0, 0, 0, 1200.0, &lin);
  band_fly(1.0, INFINITY, 1, r0, 0, 0, 1200.0, &b1);
  band_fly(2.0, INFINITY, 1, r0, 0, 0, 1200.0, &b2);
  printf("noise band, bus at rest on a 1 Hz / 0.5 m estimate for 1200 s: impulse %.4f N s linear, "
         "%.4f at k = 1 (%.3f), %.4f at k = 2 (%.3f); truth max offset %.3f / %.3f / %.3f m\n",
         lin.impulse_Ns, b1.impulse_Ns, b1.impulse_Ns / lin.impulse_Ns, b2.impulse_Ns,
         b2.impulse_Ns / lin.impulse_Ns, lin.max_err_m, b1.max_err_m, b2.max_err_m);
  SD_CHECK(lin.impulse_Ns > 0.0);
  SD_CHECK(b1.impulse_Ns <= 0.5 * lin.impulse_Ns);
  SD_CHECK(b2.impulse_Ns <= 0.2 * lin.impulse_Ns);
  SD_CHECK(b2.impulse_Ns < b1.impulse_Ns);
  SD_CHECK(b1.max_err_m < 0.5 && b2.max_err_m < 0.5);
  SD_CHECK(b1.integral_abs == 0.0 && b2.integral_abs == 0.0); /* PD while the band is on */
}

/* A real offset beyond the band, the estimate exact but declaring sigmas
 * sr, sv: corrected into the band |e| <= b = k (sr + T sv), T = kd / kp,
 * and at rest there (to the band's rate k sv); never carried past the
 * reference by more than the band (inside it the rate beyond k sv is still
 * damped, so it coasts through at most at k sv and is caught at the far
 * edge).  band_max_m caps b.  The linear loop (k = 0) takes it to the
 * reference. */
static void ctrl_band_offset(void) {
  const double r0[3] = {1.0, -0.6, 0.3}, sr = 0.05, sv = 0.001, T = 2.0 / 0.05;
  band_run b, lin;
  band_fly(2.0, INFINITY, 0, r0, sr, sv, 800.0, &b);
  band_fly(0.0, INFINITY, 0, r0, sr, sv, 800.0, &lin);
  const double band = 2.0 * (sr + T * sv);
  printf("noise band, offset (1, -0.6, 0.3) m: ends at (%.4f, %.4f, %.4f) m, (%.2e, %.2e, %.2e) m/s, band "
         "%.4f m; past the reference by %.4f m at %.2e m/s; linear ends %.2e m\n",
         b.err_m[0], b.err_m[1], b.err_m[2], b.v_end_mps[0], b.v_end_mps[1], b.v_end_mps[2], band, b.overshoot_m, b.v_cross_mps,
         fabs(lin.err_m[0]));
  for (int i = 0; i < 3; i++) {
    SD_CHECK(fabs(b.err_m[i]) <= band * (1.0 + 1e-6));
    SD_CHECK(fabs(b.v_end_mps[i]) <= 2.0 * sv * (1.0 + 1e-6));
    SD_CHECK(fabs(lin.err_m[i]) < 1e-2);
  }
  SD_CHECK(b.overshoot_m <= band * (1.0 + 1e-6));
  SD_CHECK(b.v_cross_mps <= 1.05 * 2.0 * sv); /* through the band at the rate noise, not faster */
  band_run c; /* sigmas ten times larger: a band of 3.6 m (the offset not answered), capped at 5 cm */
  band_fly(2.0, 0.05, 0, r0, 10.0 * sr, 10.0 * sv, 800.0, &c);
  for (int i = 0; i < 3; i++) SD_CHECK(fabs(c.err_m[i]) <= 0.05 * (1.0 + 1e-6));
}

/* Truth navigation: zero sigmas leave the loop linear, bit for bit: the
 * same commands and states with the band on (k = 1) as with it off. */
static void ctrl_band_truth_exact(void) {
  double m, I[3][3];
  bus_inertia(&m, I);
  ctrl_params on, off;
  ctrl_default_params(&on, m, I, 0.1, 0.2, 10.0);
  off = on;
  off.band_k = 0.0;
  SD_CHECK(on.band_k > 0.0);
  ctrl_state s_on, s_off;
  ctrl_reset(&s_on);
  ctrl_reset(&s_off);
  uint64_t seed = 12345;
  for (int k = 0; k < 2000; k++) {
    traj_ref ref;
    memset(&ref, 0, sizeof ref);
    ctrl_meas me;
    memset(&me, 0, sizeof me);
    double rv[3];
    for (int i = 0; i < 3; i++) {
      ref.p[i] = 0.5 * band_gauss(&seed);
      ref.v[i] = 0.01 * band_gauss(&seed);
      ref.a[i] = 1e-4 * band_gauss(&seed);
      me.r[i] = ref.p[i] + 0.2 * band_gauss(&seed);
      me.v[i] = 0.01 * band_gauss(&seed);
      me.w_B[i] = 0.01 * band_gauss(&seed);
      rv[i] = 0.1 * band_gauss(&seed);
    }
    att_quat_from_rotvec(rv, me.q);
    ref.q[0] = 1.0;
    ctrl_out o_on, o_off;
    ctrl_step(&s_on, &on, &ref, &me, 0.1, &o_on);
    ctrl_step(&s_off, &off, &ref, &me, 0.1, &o_off);
    SD_CHECK(memcmp(&o_on, &o_off, sizeof o_on) == 0);
    for (int i = 0; i < 3; i++) {
      SD_CHECK(memcmp(&s_on.pos[i].integral, &s_off.pos[i].integral, sizeof(double)) == 0);
      SD_CHECK(s_on.pos[i].saturated == s_off.pos[i].saturated);
      SD_CHECK(memcmp(&s_on.att[i].integral, &s_off.att[i].integral, sizeof(double)) == 0);
    }
  }
}

/* The two-part measurement (ctrl_meas.w_rel): with zero sigmas it is the
 * linear loop on the mix (1 - w) r + w r_rel bit for bit in force; with a
 * band on the second part alone, a common offset X of both parts (within
 * that band) is still answered by the first, F = -kp (1 - w) X per axis
 * (the PD, integrator held: the band is on), where a band on the mix would
 * answer nothing; noise of the second part within its band, the first
 * exact at the reference, commands nothing, also where only the band's
 * velocity part (2 T sigma_v) holds it (15 cm > 2 sigma_r = 10 cm). */
static void ctrl_band_split(void) {
  double mass, I[3][3];
  bus_inertia(&mass, I);
  ctrl_params p;
  ctrl_default_params(&p, mass, I, 0.1, 0.2, 10.0);
  const double w = 0.8;
  ctrl_state s2, s1;
  ctrl_reset(&s2);
  ctrl_reset(&s1);
  uint64_t seed = 777;
  for (int k = 0; k < 500; k++) { /* (a) */
    traj_ref ref;
    memset(&ref, 0, sizeof ref);
    ref.q[0] = 1.0;
    ctrl_meas two, mix;
    memset(&two, 0, sizeof two);
    memset(&mix, 0, sizeof mix);
    two.q[0] = mix.q[0] = 1.0;
    two.w_rel = w;
    for (int i = 0; i < 3; i++) {
      ref.p[i] = 0.3 * band_gauss(&seed);
      two.r[i] = ref.p[i] + 0.1 * band_gauss(&seed);
      two.v[i] = 0.01 * band_gauss(&seed);
      two.r_rel[i] = ref.p[i] + 0.1 * band_gauss(&seed);
      two.v_rel[i] = 0.01 * band_gauss(&seed);
      mix.r[i] = (1.0 - w) * two.r[i] + w * two.r_rel[i];
      mix.v[i] = (1.0 - w) * two.v[i] + w * two.v_rel[i];
    }
    ctrl_out o2, o1;
    ctrl_step(&s2, &p, &ref, &two, 0.1, &o2);
    ctrl_step(&s1, &p, &ref, &mix, 0.1, &o1);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(o2.force_B[i], o1.force_B[i], 1e-12);
  }
  const double X[3] = {0.04, -0.03, 0.02};
  /* (e)'s offsets: beyond 2 sigma_r (10 cm), within 2 (sigma_r + T sigma_v)
   * (18 cm): inside the band only through its velocity term */
  const double Y[3] = {0.15, -0.15, 0.12};
  for (int c = 0; c < 4; c++) { /* (b) the common offset, (c) the second part's noise, (d) the
                                   first part banded, the second not: the PD on w e_rel, (e) the
                                   second part's noise within the band's velocity term */
    ctrl_state st;
    ctrl_reset(&st);
    traj_ref ref;
    memset(&ref, 0, sizeof ref);
    ref.q[0] = 1.0;
    ctrl_meas m;
    memset(&m, 0, sizeof m);
    m.q[0] = 1.0;
    m.w_rel = w;
    for (int i = 0; i < 3; i++) {
      m.r[i] = c == 1 || c == 3 ? 0.0 : X[i];
      m.r_rel[i] = c == 0 ? X[i] : c == 3 ? Y[i] : 0.5 * X[i];
      m.sigma_rel_r_m[i] = c == 2 ? 0.0 : 0.05; /* band 2 (5 cm + 40 s x 1 mm/s) = 18 cm > |X| */
      m.sigma_rel_v_mps[i] = c == 2 ? 0.0 : 0.001;
      m.sigma_r_m[i] = c == 2 ? 0.05 : 0.0;
      m.sigma_v_mps[i] = c == 2 ? 0.001 : 0.0;
    }
    ctrl_out o;
    ctrl_step(&st, &p, &ref, &m, 0.1, &o);
    for (int i = 0; i < 3; i++) {
      const double F = c == 0 ? -p.pos.kp * (1.0 - w) * X[i] : c == 1 || c == 3 ? 0.0 : -p.pos.kp * w * 0.5 * X[i];
      SD_CHECK_NEAR(o.force_B[i], F, 1e-12);
      SD_CHECK(st.pos[i].integral == 0.0);
    }
  }
}

static void ctrl_lvlh_rate(void) {
  double m, I[3][3];
  bus_inertia(&m, I);
  ctrl_params p;
  ctrl_default_params(&p, m, I, 0.1, 0.2, 10.0);
  const double n = 1.107e-3, rpy[3] = {0.1, -0.2, 0.5236};
  traj_ref ref;
  memset(&ref, 0, sizeof ref);
  att_quat_from_euler(rpy, ref.q);
  ctrl_meas me;
  memset(&me, 0, sizeof me);
  memcpy(me.q, ref.q, sizeof me.q);
  const double wL[3] = {0.0, 0.0, n};
  att_rotate_inv(ref.q, wL, me.w_B);
  double Iw[3], gyro[3];
  for (int i = 0; i < 3; i++) Iw[i] = I[i][0] * me.w_B[0] + I[i][1] * me.w_B[1] + I[i][2] * me.w_B[2];
  vec_cross(me.w_B, Iw, gyro);
  ctrl_state s;
  ctrl_out o;
  p.n_radps = n;
  ctrl_reset(&s);
  ctrl_step(&s, &p, &ref, &me, 0.1, &o);
  double err = 0.0, bias = 0.0;
  for (int i = 0; i < 3; i++) err = fmax(err, fabs(o.torque_B[i] - gyro[i]));
  p.n_radps = 0.0;
  ctrl_reset(&s);
  ctrl_step(&s, &p, &ref, &me, 0.1, &o);
  for (int i = 0; i < 3; i++) bias = fmax(bias, fabs(o.torque_B[i] - gyro[i]));
  printf("LVLH-fixed hold: torque beyond w x Iw %.3e N m with the frame rate, %.3e N m without (kd n = %.3e)\n",
         err, bias, p.att.kd * n);
  SD_CHECK(err < 1e-15);
  SD_CHECK(bias > 0.5 * p.att.kd * n); /* the bias the frame rate removes */
}

/* The structure-keeping law (ctrl_keep_accel) in Clohessy-Wiltshire
 * motion: at rest on its reference the thrust exactly cancels the CW terms
 * (none on the along-track axis); from an offset and a drift the closed
 * loop (CW integrated by RK4 with the law's acceleration) settles on the
 * reference, a second-order loop of natural frequency w and damping zeta. */
static void cw_rhs(const ctrl_keep_params *kp, const double ref[3], const double x[6], double dx[6]) {
  double a[3];
  ctrl_keep_accel(kp, x, x + 3, ref, a);
  const double n = kp->n_radps;
  dx[0] = x[3];
  dx[1] = x[4];
  dx[2] = x[5];
  dx[3] = 3 * n * n * x[0] + 2 * n * x[4] + a[0];
  dx[4] = -2 * n * x[3] + a[1];
  dx[5] = -n * n * x[2] + a[2];
}

static void ctrl_keep_cw(void) {
  ctrl_keep_params kp;
  const double n = 1.107e-3;
  ctrl_keep_default_params(&kp, n);
  const double c_y[3] = {0, 7, 0}, c_x[3] = {4, 0, -2}, zero[3] = {0, 0, 0};
  double a[3];
  ctrl_keep_accel(&kp, c_y, zero, c_y, a);
  SD_CHECK(a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0);
  ctrl_keep_accel(&kp, c_x, zero, c_x, a);
  SD_CHECK_NEAR(a[0], -3 * n * n * 4, 1e-18);
  SD_CHECK_NEAR(a[2], n * n * -2, 1e-18);
  double x[6] = {1.0, -2.0, 0.5, 1e-3, -2e-3, 5e-4};
  const double ref[3] = {0.3, 0.2, -0.1}, h = 1.0;
  for (int k = 0; k < 6000; k++) {
    double k1[6], k2[6], k3[6], k4[6], t[6];
    cw_rhs(&kp, ref, x, k1);
    for (int i = 0; i < 6; i++) t[i] = x[i] + 0.5 * h * k1[i];
    cw_rhs(&kp, ref, t, k2);
    for (int i = 0; i < 6; i++) t[i] = x[i] + 0.5 * h * k2[i];
    cw_rhs(&kp, ref, t, k3);
    for (int i = 0; i < 6; i++) t[i] = x[i] + h * k3[i];
    cw_rhs(&kp, ref, t, k4);
    for (int i = 0; i < 6; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  const double e = sqrt((x[0] - ref[0]) * (x[0] - ref[0]) + (x[1] - ref[1]) * (x[1] - ref[1]) +
                        (x[2] - ref[2]) * (x[2] - ref[2]));
  /* a critically damped loop from ~2.3 m decays as (1 + w t) e^(-w t):
   * after 6000 s (w t = 62.8) far below a micrometre */
  printf("keep law: error %.3e m, speed %.3e m/s after 6000 s\n", e, sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]));
  SD_CHECK(e < 1e-6);
  /* the members' template terms: no net force, a torque against a turn of
   * the structure (three equal members of a triangle turned 0.01 rad about z) */
  const double d[3][3] = {{10, 0, 0}, {-5, 8.660254037844386, 0}, {-5, -8.660254037844386, 0}};
  const double cc[3] = {0, 0, 0}, th = 0.01;
  double F[3] = {0, 0, 0}, Tz = 0.0, a_c[3];
  ctrl_keep_accel(&kp, cc, zero, cc, a_c);
  for (int i = 0; i < 3; i++) {
    const double r[3] = {cos(th) * d[i][0] - sin(th) * d[i][1], sin(th) * d[i][0] + cos(th) * d[i][1], 0};
    double ai[3];
    ctrl_keep_member_accel(&kp, cc, zero, cc, r, zero, d[i], ai);
    for (int j = 0; j < 3; j++) F[j] += ai[j] - a_c[j];
    Tz += r[0] * ai[1] - r[1] * ai[0];
  }
  SD_CHECK(fabs(F[0]) < 1e-15 && fabs(F[1]) < 1e-15 && fabs(F[2]) < 1e-15);
  /* small-angle torque per unit mass: -w^2 th sum |d|^2 */
  SD_CHECK_NEAR(Tz, -kp.w_radps * kp.w_radps * th * 300.0, 1e-3 * kp.w_radps * kp.w_radps * th * 300.0);
}

/* ---- momentum dumping: the allocation and the law (ctrl_keep_alloc,
 * ctrl_keep_dump_torque) ---- */

/* sum F_i and sum r_i x F_i about the origin of r */
static void alloc_sums(const double (*r)[3], const double (*F)[3], int n, double f[3], double t[3]) {
  f[0] = f[1] = f[2] = t[0] = t[1] = t[2] = 0.0;
  for (int i = 0; i < n; i++) {
    double m[3];
    vec_cross(r[i], F[i], m);
    for (int k = 0; k < 3; k++) {
      f[k] += F[i][k];
      t[k] += m[k];
    }
  }
}

/* A regular hexagon of radius R in the xy plane about an arbitrary point
 * (the torque of a zero-sum set is the same about every point):
 * J = diag(3R^2, 3R^2, 6R^2), so a torque about z is F_i = tau_z/(6R^2)
 * z x e_i (tangential, |F_i| = tau_z/(6R)) and one about x is F_i =
 * tau_x/(3R^2) (0, 0, e_y) (out of plane, by the lever arm); any other set
 * with the same sums has a larger norm (a radial squeeze added to the
 * least-norm set is orthogonal to it). */
static void ctrl_keep_alloc_hexagon(void) {
  ctrl_keep_params kp;
  ctrl_keep_default_params(&kp, 1.107e-3);
  kp.dump_f_max_N = 1.0; /* no limiting here */
  const double R = 10.0, o[3] = {3.0, -7.0, 2.0};
  double r[6][3], F[6][3], f[3], t[3], made[3];
  for (int i = 0; i < 6; i++) {
    r[i][0] = o[0] + R * cos(i * M_PI / 3);
    r[i][1] = o[1] + R * sin(i * M_PI / 3);
    r[i][2] = o[2];
  }
  const double tz[3] = {0, 0, 3e-3};
  SD_CHECK(ctrl_keep_alloc(&kp, (const double(*)[3])r, 6, tz, F, made) == CTRL_OK);
  for (int i = 0; i < 6; i++) {
    const double e[3] = {r[i][0] - o[0], r[i][1] - o[1], 0};
    SD_CHECK_NEAR(F[i][0], -tz[2] / (6 * R * R) * e[1], 1e-15);
    SD_CHECK_NEAR(F[i][1], tz[2] / (6 * R * R) * e[0], 1e-15);
    SD_CHECK_NEAR(F[i][2], 0.0, 1e-18);
    SD_CHECK_NEAR(vec_norm(F[i]), tz[2] / (6 * R), 1e-15);
  }
  const double tx[3] = {-2e-3, 0, 0};
  SD_CHECK(ctrl_keep_alloc(&kp, (const double(*)[3])r, 6, tx, F, made) == CTRL_OK);
  for (int i = 0; i < 6; i++) {
    SD_CHECK_NEAR(F[i][0], 0.0, 1e-18);
    SD_CHECK_NEAR(F[i][1], 0.0, 1e-18);
    SD_CHECK_NEAR(F[i][2], tx[0] / (3 * R * R) * (r[i][1] - o[1]), 1e-15);
  }
  /* a general torque: the sums as asked, about the origin of r and as made */
  const double tg[3] = {1e-3, -2e-3, 4e-3};
  SD_CHECK(ctrl_keep_alloc(&kp, (const double(*)[3])r, 6, tg, F, made) == CTRL_OK);
  alloc_sums((const double(*)[3])r, (const double(*)[3])F, 6, f, t);
  printf("hexagon allocation: |sum F| %.3e N, torque error %.3e N m\n", vec_norm(f),
         sqrt((t[0] - tg[0]) * (t[0] - tg[0]) + (t[1] - tg[1]) * (t[1] - tg[1]) + (t[2] - tg[2]) * (t[2] - tg[2])));
  for (int k = 0; k < 3; k++) {
    SD_CHECK(fabs(f[k]) < 1e-16);
    SD_CHECK_NEAR(t[k], tg[k], 1e-15);
    SD_CHECK_NEAR(made[k], tg[k], 1e-15);
  }
  /* least norm: orthogonal to a radial squeeze (sum 0, no torque) */
  double dot = 0.0;
  for (int i = 0; i < 6; i++) dot += F[i][0] * (r[i][0] - o[0]) + F[i][1] * (r[i][1] - o[1]);
  SD_CHECK(fabs(dot) < 1e-15);
}

/* A member out (its thrusters dead or stuck): the forces of the live
 * members make the structure's net force and torque as asked, the member
 * out gets none, and the set is the least-norm one (F_i = F/5 + mu x e_i:
 * orthogonal to any zero-sum, torque-free change of the live members).
 * The takeover as the flight software uses it: the six members' nominal
 * forces f_i, member 2's share given to the others, make the same net
 * force and torque as all six.  Every member live with no net force: the
 * forces are ctrl_keep_alloc's bit for bit. */
static void ctrl_keep_alloc_member_out(void) {
  ctrl_keep_params kp;
  ctrl_keep_default_params(&kp, 1.107e-3);
  const double R = 10.0, o[3] = {3.0, -7.0, 2.0};
  double r[6][3], f[6][3];
  for (int i = 0; i < 6; i++) {
    r[i][0] = o[0] + R * cos(i * M_PI / 3);
    r[i][1] = o[1] + R * sin(i * M_PI / 3) + 0.1 * i; /* a slightly irregular ring */
    r[i][2] = o[2] + 0.05 * (i % 2);
    for (int k = 0; k < 3; k++) f[i][k] = 1e-3 * sin(1.0 + i + 2.0 * k); /* nominal forces [N] */
  }
  int live[6] = {1, 1, 0, 1, 1, 1};
  /* the share of member 2: its force, and its torque about the origin */
  double F2[3], tau2[3], F[6][3], Fm[3], tm[3];
  memcpy(F2, f[2], sizeof F2);
  vec_cross(r[2], f[2], tau2);
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, live, 6, F2, tau2, 0.1, F, Fm, tm) == CTRL_OK);
  double sf[3], st[3];
  alloc_sums((const double(*)[3])r, (const double(*)[3])F, 6, sf, st);
  for (int k = 0; k < 3; k++) {
    SD_CHECK(F[2][k] == 0.0);
    SD_CHECK_NEAR(sf[k], F2[k], 1e-17);
    SD_CHECK_NEAR(st[k], tau2[k], 1e-15);
    SD_CHECK_NEAR(Fm[k], F2[k], 1e-17);
    SD_CHECK_NEAR(tm[k], tau2[k], 1e-15);
  }
  /* least norm: orthogonal to a radial squeeze of the live members about
   * their centroid (sum 0, no torque) */
  double g[3] = {0, 0, 0}, dot = 0.0;
  for (int i = 0; i < 6; i++)
    for (int k = 0; k < 3 && live[i]; k++) g[k] += r[i][k] / 5.0;
  for (int i = 0; i < 6; i++)
    if (live[i]) dot += F[i][0] * (r[i][0] - g[0]) + F[i][1] * (r[i][1] - g[1]) + F[i][2] * (r[i][2] - g[2]);
  SD_CHECK(fabs(dot) < 1e-15);
  /* the structure's wrench with member 2 out, its share taken over */
  double all_f[3], all_t[3], out_f[3], out_t[3], g2[6][3];
  alloc_sums((const double(*)[3])r, (const double(*)[3])f, 6, all_f, all_t);
  for (int i = 0; i < 6; i++)
    for (int k = 0; k < 3; k++) g2[i][k] = live[i] ? f[i][k] + F[i][k] : 0.0;
  alloc_sums((const double(*)[3])r, (const double(*)[3])g2, 6, out_f, out_t);
  printf("member 2 out: net force %.3e N (all six %.3e), torque error %.3e N m\n", vec_norm(out_f), vec_norm(all_f),
         sqrt((out_t[0] - all_t[0]) * (out_t[0] - all_t[0]) + (out_t[1] - all_t[1]) * (out_t[1] - all_t[1]) +
              (out_t[2] - all_t[2]) * (out_t[2] - all_t[2])));
  for (int k = 0; k < 3; k++) {
    SD_CHECK_NEAR(out_f[k], all_f[k], 1e-17);
    SD_CHECK_NEAR(out_t[k], all_t[k], 1e-15);
  }
  /* the limit scales every live force by one factor, the one out stays 0 */
  double Fs[6][3];
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, live, 6, F2, tau2, 1e-5, Fs, Fm, NULL) == CTRL_OK);
  double big = 0.0;
  for (int i = 0; i < 6; i++) big = fmax(big, vec_norm(Fs[i]));
  SD_CHECK_NEAR(big, 1e-5, 1e-20);
  for (int k = 0; k < 3; k++) SD_CHECK(Fs[2][k] == 0.0);
  const double kfac = Fs[0][0] / F[0][0];
  for (int i = 0; i < 6; i++)
    for (int k = 0; k < 3; k++) SD_CHECK_NEAR(Fs[i][k], kfac * F[i][k], 1e-19);
  /* two out: a pair left takes all (it cannot turn the structure about its own line) */
  int pair[6] = {1, 0, 0, 1, 0, 0};
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, pair, 6, F2, tau2, 0.1, F, Fm, NULL) == CTRL_OK);
  for (int k = 0; k < 3; k++) SD_CHECK_NEAR(Fm[k], F2[k], 1e-17);
  /* every member live, no net force: ctrl_keep_alloc bit for bit */
  int all[6] = {1, 1, 1, 1, 1, 1};
  const double zero[3] = {0, 0, 0}, tq[3] = {1e-3, -2e-3, 4e-3};
  double Fa[6][3], Fb[6][3];
  kp.dump_f_max_N = 2e-4;
  SD_CHECK(ctrl_keep_alloc(&kp, (const double(*)[3])r, 6, tq, Fa, NULL) == CTRL_OK);
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, all, 6, zero, tq, kp.dump_f_max_N, Fb, NULL, NULL) ==
           CTRL_OK);
  SD_CHECK(memcmp(Fa, Fb, sizeof Fa) == 0);
  /* no member live, no mask: refused */
  int none[6] = {0, 0, 0, 0, 0, 0};
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, none, 6, F2, tau2, 0.1, F, NULL, NULL) == CTRL_EINVAL);
  SD_CHECK(ctrl_keep_alloc_live(&kp, (const double(*)[3])r, NULL, 6, F2, tau2, 0.1, F, NULL, NULL) == CTRL_EINVAL);
}

/* Beyond dump_f_max_N every force is scaled by one factor: the largest
 * member force is the limit, the sums keep their shape (no net force, the
 * torque along the one asked, scaled); an irregular, non-planar set of
 * five members of unequal spread. */
static void ctrl_keep_alloc_limits(void) {
  ctrl_keep_params kp;
  ctrl_keep_default_params(&kp, 0.0);
  kp.dump_f_max_N = 0.01;
  const double r[5][3] = {{12, 1, 0.5}, {-4, 9, -1}, {-7, -6, 0}, {2, -11, 2}, {0.5, 0.3, -3}};
  const double tau[3] = {0.5, -0.3, 0.8}; /* far beyond what 10 mN at ~10 m make */
  double F[5][3], f[3], t[3], made[3];
  SD_CHECK(ctrl_keep_alloc(&kp, r, 5, tau, F, made) == CTRL_OK);
  double f_big = 0.0;
  for (int i = 0; i < 5; i++) f_big = fmax(f_big, vec_norm(F[i]));
  alloc_sums(r, (const double(*)[3])F, 5, f, t);
  const double k = vec_dot(t, tau) / vec_dot(tau, tau);
  printf("limited allocation: largest force %.6f N (limit %.3f), torque %.4f of the asked\n", f_big, kp.dump_f_max_N, k);
  SD_CHECK_NEAR(f_big, kp.dump_f_max_N, 1e-15);
  SD_CHECK(k > 0.0 && k < 1.0);
  for (int j = 0; j < 3; j++) {
    SD_CHECK(fabs(f[j]) < 1e-16);
    SD_CHECK_NEAR(t[j], k * tau[j], 1e-14);
    SD_CHECK_NEAR(made[j], t[j], 1e-14);
  }
  /* within the limit: the torque in full */
  const double small[3] = {1e-4, -5e-5, 2e-4};
  SD_CHECK(ctrl_keep_alloc(&kp, r, 5, small, F, made) == CTRL_OK);
  alloc_sums(r, (const double(*)[3])F, 5, f, t);
  for (int j = 0; j < 3; j++) SD_CHECK_NEAR(t[j], small[j], 1e-16);
}

/* Degenerate geometries: a pair cannot turn about its own line (that part
 * of the torque is not asked, the rest is made in full), a single member
 * cannot turn anything; bad input is refused. */
static void ctrl_keep_alloc_degenerate(void) {
  ctrl_keep_params kp;
  ctrl_keep_default_params(&kp, 0.0);
  const double pr[2][3] = {{1, 2, 3}, {1 + 6, 2 + 8, 3}}; /* 10 m apart along (0.6, 0.8, 0) */
  const double tau[3] = {1e-3, -2e-3, 3e-4};
  double F[2][3], f[3], t[3], made[3];
  SD_CHECK(ctrl_keep_alloc(&kp, pr, 2, tau, F, made) == CTRL_OK);
  alloc_sums(pr, (const double(*)[3])F, 2, f, t);
  const double u[3] = {0.6, 0.8, 0.0}, along = vec_dot(tau, u);
  for (int j = 0; j < 3; j++) {
    SD_CHECK(isfinite(F[0][j]) && isfinite(F[1][j]));
    SD_CHECK(fabs(f[j]) < 1e-17);
    SD_CHECK_NEAR(t[j], tau[j] - along * u[j], 1e-16); /* the part about the line is dropped */
    SD_CHECK_NEAR(made[j], t[j], 1e-16);
  }
  /* analytic: |F| = |tau_perp| / 10 m, perpendicular to the line */
  const double tp[3] = {tau[0] - along * u[0], tau[1] - along * u[1], tau[2]};
  SD_CHECK_NEAR(vec_norm(F[0]), vec_norm(tp) / 10.0, 1e-16);
  SD_CHECK(fabs(vec_dot(F[0], u)) < 1e-18);
  const double one[1][3] = {{4, 5, 6}};
  double F1[1][3];
  SD_CHECK(ctrl_keep_alloc(&kp, one, 1, tau, F1, made) == CTRL_OK);
  SD_CHECK(F1[0][0] == 0.0 && F1[0][1] == 0.0 && F1[0][2] == 0.0 && made[0] == 0.0 && made[2] == 0.0);
  const double bad[3] = {NAN, 0, 0};
  SD_CHECK(ctrl_keep_alloc(&kp, pr, 0, tau, F, made) == CTRL_EINVAL);
  SD_CHECK(ctrl_keep_alloc(&kp, pr, 2, bad, F, made) == CTRL_EINVAL);
  SD_CHECK(ctrl_keep_alloc(&kp, NULL, 2, tau, F, made) == CTRL_EINVAL);
  kp.dump_f_max_N = 0.0;
  SD_CHECK(ctrl_keep_alloc(&kp, pr, 2, tau, F, made) == CTRL_EINVAL);
  SD_CHECK(strcmp(ctrl_strerror(CTRL_EINVAL), ctrl_strerror(CTRL_OK)) != 0);
  SD_CHECK(strcmp(ctrl_strerror(-99), "unknown ctrl error") == 0);
}

/* The dumping law on a scripted structure: a rigid hexagon ring (six
 * 37.3 kg members at 10 m, point masses) flown as in keeping -- every
 * member's thrust from ctrl_keep_member_accel on a template turned by a
 * small angle dth from the attitude its six buses' wheels hold (a PD per
 * bus, the latched hold's), plus, with dumping, its share of the
 * allocation of tau = -H / T.  The two loops disagree, so without dumping
 * the wheels take a steady torque and H grows without bound; with it the
 * structure settles on the wheels' attitude (the wheels' torque then
 * vanishes) and H at T K_t dth, K_t = m w^2 J the template's stiffness
 * (dH/dt = 0 needs the dumping torque to balance the template's). */
static void ctrl_keep_dump_ring(void) {
  ctrl_keep_params kp;
  ctrl_keep_default_params(&kp, 0.0);
  kp.dump_f_max_N = 0.01;
  const int n = 6;
  const double m = 37.3, R = 10.0;
  double d[6][3], F[6][3];
  for (int i = 0; i < n; i++) {
    d[i][0] = R * cos(i * M_PI / 3);
    d[i][1] = R * sin(i * M_PI / 3);
    d[i][2] = 0.0;
  }
  const double J[3] = {3 * R * R, 3 * R * R, 6 * R * R}, I[3] = {m * J[0], m * J[1], m * J[2]};
  const double dth[3] = {0.5e-3, -0.3e-3, 1.2e-3};            /* [rad] template against wheels */
  const double Kw = 0.1, Dw = 0.6, tmax = 0.2, dt = 0.5, t_end = 10000.0; /* per bus */
  const double zero[3] = {0, 0, 0}, w2 = kp.w_radps * kp.w_radps;
  double dt_i[6][3]; /* the template: d turned by dth */
  for (int i = 0; i < n; i++) {
    double c[3];
    vec_cross(dth, d[i], c);
    for (int k = 0; k < 3; k++) dt_i[i][k] = d[i][k] + c[k];
  }
  double H_nodump = 0.0;
  for (int dump = 0; dump < 2; dump++) {
    double th[3] = {0, 0, 0}, w[3] = {0, 0, 0}, H[3] = {0, 0, 0}, fsum_max = 0.0;
    for (int step = 0; step < (int)(t_end / dt); step++) {
      double r[6][3], tau_t[3] = {0, 0, 0};
      for (int i = 0; i < n; i++) {
        double c[3], v[3], a[3], f[3], mi[3];
        vec_cross(th, d[i], c);
        vec_cross(w, d[i], v);
        for (int k = 0; k < 3; k++) r[i][k] = d[i][k] + c[k];
        ctrl_keep_member_accel(&kp, zero, zero, zero, r[i], v, dt_i[i], a);
        for (int k = 0; k < 3; k++) f[k] = m * a[k];
        vec_cross(r[i], f, mi);
        for (int k = 0; k < 3; k++) tau_t[k] += mi[k];
      }
      if (dump) {
        double tau[3], f[3], tau_d[3];
        ctrl_keep_dump_torque(&kp, H, tau);
        SD_CHECK(ctrl_keep_alloc(&kp, (const double(*)[3])r, n, tau, F, NULL) == CTRL_OK);
        alloc_sums((const double(*)[3])r, (const double(*)[3])F, n, f, tau_d);
        fsum_max = fmax(fsum_max, vec_norm(f));
        for (int k = 0; k < 3; k++) tau_t[k] += tau_d[k];
      }
      for (int k = 0; k < 3; k++) {
        const double u = fmax(-tmax, fmin(tmax, -Kw * th[k] - Dw * w[k])); /* each bus's wheel torque on it */
        H[k] -= n * u * dt;
        w[k] += (n * u + tau_t[k]) / I[k] * dt;
        th[k] += w[k] * dt;
      }
    }
    if (!dump) {
      H_nodump = vec_norm(H);
      printf("ring without dumping: |H| %.4f N m s after %.0f s\n", H_nodump, t_end);
      SD_CHECK(H_nodump > 1.0); /* the loops' disagreement piles up in the wheels */
      continue;
    }
    printf("ring with dumping: H (%.4f, %.4f, %.4f) N m s after %.0f s, T K_t dth (%.4f, %.4f, %.4f); "
           "attitude (%.2e, %.2e, %.2e) rad\n",
           H[0], H[1], H[2], t_end, kp.dump_T_s * m * w2 * J[0] * dth[0], kp.dump_T_s * m * w2 * J[1] * dth[1],
           kp.dump_T_s * m * w2 * J[2] * dth[2], th[0], th[1], th[2]);
    SD_CHECK(fsum_max < 1e-15);
    SD_CHECK(vec_norm(H) < 0.5 * H_nodump);
    for (int k = 0; k < 3; k++) {
      const double Hss = kp.dump_T_s * m * w2 * J[k] * dth[k];
      SD_CHECK_NEAR(H[k], Hss, 0.03 * fabs(Hss));
      SD_CHECK(fabs(th[k]) < 0.05 * fabs(dth[k])); /* on the wheels' attitude */
    }
  }
}

/* Recovery from an initial pose error with a tumble, with one tick of
 * latency: the loop must settle, without exceeding the limits.  The
 * 0.25 rad/s initial rate needs more than 0.2 N m to stop quickly, so the
 * torque limiter and the vector-level anti-windup are exercised. */
static void ctrl_step_recovery(void) {
  traj_params tp;
  make_paper_traj(&tp, TRAJ_TRAPEZOIDAL);
  memcpy(tp.p1, tp.p0, sizeof tp.p0);
  memcpy(tp.q1, tp.q0, sizeof tp.q0);
  tp.T_ns = 1000000000LL;
  plant init;
  memset(&init, 0, sizeof init);
  init.x[0] = 0.5;
  init.x[1] = -0.3;
  init.x[2] = 0.2;
  init.x[3] = 0.01; /* [m/s] */
  const double rpy[3] = {0.3, -0.2, 0.4};
  att_quat_from_euler(rpy, init.x + 6);
  init.x[10] = 0.25;
  init.x[11] = -0.1;
  init.x[12] = 0.05;
  const double zero[3] = {0, 0, 0};
  loop_result r;
  run_loop(&tp, 1000000000000LL, zero, zero, &init, &r);
  printf("recovery: final err %.3e m %.3e rad; max %.3e m %.3e rad; max |tau_B| %.3g %.3g %.3g N m; "
         "saturated axis-ticks %d\n",
         r.pos_err_hold_m, r.att_err_hold_rad, r.max_track_pos_m, r.max_track_att_rad, r.max_tau_B[0],
         r.max_tau_B[1], r.max_tau_B[2], r.saturated_ticks);
  /* The slowest closed-loop pole of the position PID (roots of s^3 + 2 wn s^2
   * + wn^2 s + wn^3 / 10, wn = 0.05) is -0.0067 rad/s: 1000 s are 6.6 time
   * constants of the integrator tail. */
  SD_CHECK(r.pos_err_hold_m < 5e-3);
  SD_CHECK(r.att_err_hold_rad < 1e-4);
  SD_CHECK(r.saturated_ticks > 0); /* the case does hit the torque limit */
  for (int i = 0; i < 3; i++) {
    SD_CHECK(r.max_F_B[i] <= 0.1);
    SD_CHECK(r.max_tau_B[i] <= 0.2);
  }
}

/* -------------------------------------------------------------------- nav */

static nav_sample mk_sample(int64_t t, double base) {
  nav_sample s;
  for (int i = 0; i < 3; i++) {
    s.r[i] = base + i;
    s.v[i] = 0.1 * base - i;
    s.w_B[i] = 1e-3 * (i + 1) * base;
  }
  const double rpy[3] = {0.1 * base, -0.2, 0.3};
  att_quat_from_euler(rpy, s.q);
  s.t_ns = t;
  s.valid = 1;
  return s;
}

static void nav_truth_passthrough(void) {
  const nav_params p = {.mode = NAV_TRUTH};
  nav_state s;
  SD_CHECK(nav_init(&s, &p) == NAV_OK);
  for (int k = 0; k < 5; k++) {
    const int64_t t = 100000000LL * k;
    const nav_sample in = mk_sample(t, 1.7 * k - 3.0);
    nav_estimate out;
    memset(&out, 0, sizeof out);
    SD_CHECK(nav_step(&s, &p, &in, &out, t + 50000000LL) == 0);
    SD_CHECK(out.valid == 1);
    SD_CHECK(out.t_ns == t);
    for (int i = 0; i < 3; i++)
      SD_CHECK(out.r[i] == in.r[i] && out.v[i] == in.v[i] && out.w_B[i] == in.w_B[i]);
    for (int i = 0; i < 4; i++) SD_CHECK(out.q[i] == in.q[i]);
  }
  nav_fini(&s);
  SD_CHECK(strcmp(nav_strerror(NAV_OK), "ok") == 0);
}

static void nav_stale_rejected(void) {
  const nav_params p = {.mode = NAV_TRUTH};
  nav_state s;
  SD_CHECK(nav_init(&s, &p) == 0);
  nav_estimate out;
  nav_sample a = mk_sample(200000000LL, 1.0);
  SD_CHECK(nav_step(&s, &p, &a, &out, 200000000LL) == 0 && out.valid == 1);
  /* older sample: rejected, explicitly invalid (not the last value) */
  nav_sample old = mk_sample(100000000LL, 2.0);
  out.valid = 1;
  const int rc = nav_step(&s, &p, &old, &out, 300000000LL);
  SD_CHECK(rc < 0);
  SD_CHECK(rc == NAV_ESTALE);
  SD_CHECK(out.valid == 0);
  /* the same tick again is the last value again: rejected too */
  out.valid = 1;
  SD_CHECK(nav_step(&s, &p, &a, &out, 300000000LL) == NAV_ESTALE && out.valid == 0);
  /* a newer one is accepted */
  nav_sample b = mk_sample(300000000LL, 3.0);
  SD_CHECK(nav_step(&s, &p, &b, &out, 300000000LL) == 0 && out.valid == 1 && out.r[0] == b.r[0]);
  /* and the rejected ones did not move the clock: 250 ms is now stale */
  nav_sample c = mk_sample(250000000LL, 4.0);
  SD_CHECK(nav_step(&s, &p, &c, &out, 400000000LL) == NAV_ESTALE && out.valid == 0);
  /* other explicit rejections */
  nav_sample bad = mk_sample(400000000LL, 5.0);
  bad.valid = 0;
  out.valid = 1;
  SD_CHECK(nav_step(&s, &p, &bad, &out, 400000000LL) == NAV_ENOSAMPLE && out.valid == 0);
  bad = mk_sample(500000000LL, 5.0);
  out.valid = 1;
  SD_CHECK(nav_step(&s, &p, &bad, &out, 400000000LL) == NAV_EFUTURE && out.valid == 0);
  bad.r[1] = NAN;
  out.valid = 1;
  SD_CHECK(nav_step(&s, &p, &bad, &out, 600000000LL) == NAV_ENONFINITE && out.valid == 0);
  SD_CHECK(nav_step(&s, &p, NULL, &out, 600000000LL) == NAV_EINVAL && out.valid == 0);
  /* reset forgets the history */
  nav_reset(&s);
  SD_CHECK(nav_step(&s, &p, &old, &out, 600000000LL) == 0 && out.valid == 1);
  /* bad params at init */
  const nav_params q = {.mode = (nav_mode)7};
  SD_CHECK(nav_init(&s, &q) == NAV_EINVAL);
  SD_CHECK(nav_init(NULL, &p) == NAV_EINVAL);
  SD_CHECK(strcmp(nav_strerror(NAV_ESTALE), nav_strerror(NAV_EINVAL)) != 0);
  SD_CHECK(strcmp(nav_strerror(-999), "unknown nav error") == 0);
  nav_fini(&s);
}

SD_TEST_MAIN(SD_CASE(att_euler_to_quat), SD_CASE(att_euler_roundtrip), SD_CASE(att_rotate_dcm),
             SD_CASE(att_rotvec_roundtrip), SD_CASE(att_error_angle_known),
             SD_CASE(traj_trapezoid), SD_CASE(traj_triangle), SD_CASE(traj_position),
             SD_CASE(traj_attitude), SD_CASE(pid_pure_p), SD_CASE(pid_integral),
             SD_CASE(pid_antiwindup), SD_CASE(pid_output_clamp), SD_CASE(ctrl_gains),
             SD_CASE(ctrl_limits), SD_CASE(ctrl_closed_loop_trapezoid),
             SD_CASE(ctrl_closed_loop_triangle), SD_CASE(ctrl_hold_disturbance),
             SD_CASE(ctrl_step_recovery), SD_CASE(ctrl_band_noise), SD_CASE(ctrl_band_offset),
             SD_CASE(ctrl_band_truth_exact), SD_CASE(ctrl_band_split), SD_CASE(ctrl_lvlh_rate), SD_CASE(ctrl_keep_cw),
             SD_CASE(ctrl_keep_alloc_hexagon), SD_CASE(ctrl_keep_alloc_member_out), SD_CASE(ctrl_keep_alloc_limits),
             SD_CASE(ctrl_keep_alloc_degenerate), SD_CASE(ctrl_keep_dump_ring),
             SD_CASE(nav_truth_passthrough), SD_CASE(nav_stale_rejected))
