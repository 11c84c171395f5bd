/* orbit.c — CW relative dynamics, gravity-gradient torque, I <-> LVLH
 * frames, CW state transition and two-impulse targeting (orbit.h).
 *
 * Why the field is exact CW.  Two-body gravity about the chief at R (|R| = a)
 * linearised in the offset r: g(R + r) - g(R) = -mu/a^3 [r - 3 (o.r) o] with
 * o = R/a = (cos nt, sin nt, 0) in I and mu/a^3 = n^2.  Seen from L, which
 * rotates at omega = n z, r_L'' = R_LI a_I - 2 omega x v_L - omega x (omega x
 * r_L) = (3n^2 x + 2n y', -2n x', -n^2 z): the CW equations, with no further
 * approximation.  So an inertial integration of this field must match the CW
 * closed form up to its own truncation and round-off (tests/orbit).
 *
 * Numerics of the closed form.  1 - cos(nt) is computed as 2 sin^2(nt/2) and
 * sin(nt)/n, (1-cos nt)/n directly, so small n t loses no digits and n = 0
 * is the exact free-space limit (straight lines) rather than 0/0.
 */
#include "orbit.h"

#include "att.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

const char *orbit_strerror(int err) {
  switch (err) {
#define ORBIT_STR_(name, val, str) \
  case (val):                      \
    return (str);
    ORBIT_ERRNO_MAP(ORBIT_STR_)
#undef ORBIT_STR_
  default:
    return "unknown orbit error";
  }
}

/* ---- small helpers ------------------------------------------------------- */

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }
static int finite4(const double v[4]) { return finite3(v) && isfinite(v[3]); }
static int finite6(const double v[6]) { return finite3(v) && finite3(v + 3); }

static int unit_quat(const double q[4]) {
  double nn = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return fabs(sqrt(nn) - 1.0) <= ORBIT_UNIT_TOL;
}

/* The params a function may use: a known model and, for cw, a finite n >= 0
 * (hand-filled params are accepted if consistent enough to compute with). */
static int check_params(const orbit_params *p) {
  if (p == NULL) return ORBIT_EINVAL;
  if (p->model != ORBIT_NONE && p->model != ORBIT_CW) return ORBIT_EMODEL;
  if (p->model == ORBIT_CW && !(isfinite(p->n_radps) && p->n_radps >= 0.0)) return ORBIT_EMOTION;
  return ORBIT_OK;
}

/* Rotation angle of L w.r.t. I about z at t: n t (0 for none). */
static double angle(const orbit_params *p, double t_s) {
  return p->model == ORBIT_CW ? p->n_radps * t_s : 0.0;
}

/* ---- params -------------------------------------------------------------- */

static void fill(orbit_params *p, orbit_model model, double altitude_km) {
  p->model = model;
  p->altitude_km = altitude_km;
  p->mu_m3ps2 = ORBIT_MU_M3PS2;
  p->r_earth_m = ORBIT_R_EARTH_M;
  p->a_m = ORBIT_R_EARTH_M + altitude_km * 1e3;
  p->n_radps = model == ORBIT_CW ? sqrt(p->mu_m3ps2 / (p->a_m * p->a_m * p->a_m)) : 0.0;
}

void orbit_default_params(orbit_params *p) {
  if (p == NULL) return;
  fill(p, ORBIT_NONE, 500.0);
}

int orbit_params_init(orbit_params *p, orbit_model model, double altitude_km) {
  if (p == NULL) return ORBIT_EINVAL;
  if (model != ORBIT_NONE && model != ORBIT_CW) return ORBIT_EMODEL;
  if (!isfinite(altitude_km) || altitude_km < ORBIT_ALT_MIN_KM || altitude_km > ORBIT_ALT_MAX_KM)
    return ORBIT_EALTITUDE;
  fill(p, model, altitude_km);
  return ORBIT_OK;
}

double orbit_period_s(const orbit_params *p) {
  if (check_params(p) != ORBIT_OK) return NAN;
  if (p->model == ORBIT_NONE || p->n_radps == 0.0) return INFINITY;
  return 2.0 * M_PI / p->n_radps;
}

/* ---- reference orbit and frames ----------------------------------------- */

int orbit_radial_I(const orbit_params *p, double t_s, double o_I[3]) {
  int r = check_params(p);
  if (r) return r;
  if (o_I == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  double th = angle(p, t_s);
  o_I[0] = cos(th);
  o_I[1] = sin(th);
  o_I[2] = 0.0;
  return ORBIT_OK;
}

int orbit_R_LI(const orbit_params *p, double t_s, double R_LI[3][3]) {
  int r = check_params(p);
  if (r) return r;
  if (R_LI == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  double th = angle(p, t_s), c = cos(th), s = sin(th);
  /* R_LI = Rz(-n t) */
  R_LI[0][0] = c;
  R_LI[0][1] = s;
  R_LI[0][2] = 0.0;
  R_LI[1][0] = -s;
  R_LI[1][1] = c;
  R_LI[1][2] = 0.0;
  R_LI[2][0] = 0.0;
  R_LI[2][1] = 0.0;
  R_LI[2][2] = 1.0;
  return ORBIT_OK;
}

int orbit_q_LI(const orbit_params *p, double t_s, double q_LI[4]) {
  int r = check_params(p);
  if (r) return r;
  if (q_LI == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  double h = 0.5 * angle(p, t_s);
  q_LI[0] = cos(h);
  q_LI[1] = 0.0;
  q_LI[2] = 0.0;
  q_LI[3] = -sin(h);
  return ORBIT_OK;
}

int orbit_accel_I(const orbit_params *p, double t_s, const double r_I[3], double a_I[3]) {
  int r = check_params(p);
  if (r) return r;
  if (r_I == NULL || a_I == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s) || !finite3(r_I)) return ORBIT_ENONFINITE;
  orbit_field f;
  orbit_field_at(p, t_s, &f);
  orbit_field_accel(&f, r_I, a_I);
  return ORBIT_OK;
}

static int check_inertia(const double I_B[3][3]) {
  double scale = 0.0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      if (!isfinite(I_B[i][j])) return 0;
      if (fabs(I_B[i][j]) > scale) scale = fabs(I_B[i][j]);
    }
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++)
      if (fabs(I_B[i][j] - I_B[j][i]) > 1e-9 * scale) return 0;
  return 1;
}

/* tau_B = 3 n^2 o_B x (I_B o_B): the linear field integrated over the body,
 * int rho x (-n^2 [rho - 3 (o.rho) o]) dm = 3 n^2 (J o) x o with
 * J = int rho rho^T dm = tr(J) 1 - I_B, i.e. 3 n^2 o x (I_B o). */
static void gg(double n, const double o_B[3], const double I_B[3][3], double tau_B[3]) {
  double Io[3];
  for (int i = 0; i < 3; i++) Io[i] = I_B[i][0] * o_B[0] + I_B[i][1] * o_B[1] + I_B[i][2] * o_B[2];
  vec_cross(o_B, Io, tau_B);
  double k = 3.0 * n * n;
  for (int i = 0; i < 3; i++) tau_B[i] *= k;
}

int orbit_gg_torque_R(const orbit_params *p, double t_s, const double R_IB[3][3],
                      const double I_B[3][3], double tau_B[3]) {
  int r = check_params(p);
  if (r) return r;
  if (R_IB == NULL || I_B == NULL || tau_B == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  for (int i = 0; i < 3; i++)
    if (!finite3(R_IB[i])) return ORBIT_ENONFINITE;
  if (!check_inertia(I_B)) return ORBIT_EINERTIA;
  /* orthonormal, right-handed */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double d = R_IB[0][i] * R_IB[0][j] + R_IB[1][i] * R_IB[1][j] + R_IB[2][i] * R_IB[2][j];
      if (fabs(d - (i == j ? 1.0 : 0.0)) > ORBIT_UNIT_TOL) return ORBIT_EQUAT;
    }
  double col0[3] = {R_IB[0][0], R_IB[1][0], R_IB[2][0]}, col1[3] = {R_IB[0][1], R_IB[1][1], R_IB[2][1]};
  double c01[3];
  vec_cross(col0, col1, c01);
  if (c01[0] * R_IB[0][2] + c01[1] * R_IB[1][2] + c01[2] * R_IB[2][2] < 0.0) return ORBIT_EQUAT;
  orbit_field f;
  orbit_field_at(p, t_s, &f);
  orbit_field_gg_torque(&f, R_IB, I_B, tau_B);
  return ORBIT_OK;
}

int orbit_field_at(const orbit_params *p, double t_s, orbit_field *f) {
  int r = check_params(p);
  if (r) return r;
  if (f == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  f->cw = p->model == ORBIT_CW;
  f->n_radps = p->n_radps;
  double th = p->n_radps * t_s;
  f->o_I[0] = cos(th);
  f->o_I[1] = sin(th);
  f->o_I[2] = 0.0;
  return ORBIT_OK;
}

void orbit_field_accel(const orbit_field *f, const double r_I[3], double a_I[3]) {
  if (!f->cw) {
    a_I[0] = a_I[1] = a_I[2] = 0.0;
    return;
  }
  /* a = -n^2 [r - 3 (o.r) o] in the orbit plane, -n^2 z out of it */
  const double *o = f->o_I;
  double n2 = f->n_radps * f->n_radps;
  double k = 3.0 * (o[0] * r_I[0] + o[1] * r_I[1]); /* 3 (o.r) */
  double a0 = -n2 * (r_I[0] - k * o[0]);
  double a1 = -n2 * (r_I[1] - k * o[1]);
  double a2 = -n2 * r_I[2];
  a_I[0] = a0;
  a_I[1] = a1;
  a_I[2] = a2;
}

void orbit_field_gg_torque(const orbit_field *f, const double R_IB[3][3], const double I_B[3][3],
                           double tau_B[3]) {
  if (!f->cw) {
    tau_B[0] = tau_B[1] = tau_B[2] = 0.0;
    return;
  }
  const double *o_I = f->o_I;
  double o_B[3];
  for (int i = 0; i < 3; i++) o_B[i] = R_IB[0][i] * o_I[0] + R_IB[1][i] * o_I[1] + R_IB[2][i] * o_I[2];
  gg(f->n_radps, o_B, I_B, tau_B);
}

int orbit_gg_torque_q(const orbit_params *p, double t_s, const double q_IB[4],
                      const double I_B[3][3], double tau_B[3]) {
  int r = check_params(p);
  if (r) return r;
  if (q_IB == NULL || I_B == NULL || tau_B == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s) || !finite4(q_IB)) return ORBIT_ENONFINITE;
  if (!unit_quat(q_IB)) return ORBIT_EQUAT;
  if (!check_inertia(I_B)) return ORBIT_EINERTIA;
  if (p->model == ORBIT_NONE) {
    tau_B[0] = tau_B[1] = tau_B[2] = 0.0;
    return ORBIT_OK;
  }
  /* o_B = q* (x) o_I (x) q, through the quaternion's rotation matrix R_IB
   * (its transpose applied to o_I). */
  double R[3][3];
  att_dcm_from_quat(q_IB, R);
  double th = p->n_radps * t_s, o_I[3] = {cos(th), sin(th), 0.0}, o_B[3];
  for (int i = 0; i < 3; i++) o_B[i] = R[0][i] * o_I[0] + R[1][i] * o_I[1] + R[2][i] * o_I[2];
  gg(p->n_radps, o_B, I_B, tau_B);
  return ORBIT_OK;
}

/* v_out = Rz(th) v (th = +n t: L -> I; th = -n t: I -> L). */
static void rotz(double c, double s, const double v[3], double out[3]) {
  double x = c * v[0] - s * v[1];
  double y = s * v[0] + c * v[1];
  out[0] = x;
  out[1] = y;
  out[2] = v[2];
}

static int frame_args(const orbit_params *p, double t_s, const double *a, const double *b,
                      const double *out) {
  int r = check_params(p);
  if (r) return r;
  if (a == NULL || out == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s) || !finite3(a) || (b != NULL && !finite3(b))) return ORBIT_ENONFINITE;
  return ORBIT_OK;
}

static void copy3(const double in[3], double out[3]) {
  if (in != out) memmove(out, in, 3 * sizeof in[0]);
}

int orbit_r_L_from_I(const orbit_params *p, double t_s, const double r_I[3], double r_L[3]) {
  int r = frame_args(p, t_s, r_I, NULL, r_L);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    copy3(r_I, r_L);
    return ORBIT_OK;
  }
  double th = p->n_radps * t_s;
  rotz(cos(th), -sin(th), r_I, r_L);
  return ORBIT_OK;
}

int orbit_r_I_from_L(const orbit_params *p, double t_s, const double r_L[3], double r_I[3]) {
  int r = frame_args(p, t_s, r_L, NULL, r_I);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    copy3(r_L, r_I);
    return ORBIT_OK;
  }
  double th = p->n_radps * t_s;
  rotz(cos(th), sin(th), r_L, r_I);
  return ORBIT_OK;
}

/* v_L = R_LI (v_I - omega x r_I), omega x r = n (-r_y, r_x, 0). */
int orbit_v_L_from_I(const orbit_params *p, double t_s, const double r_I[3], const double v_I[3],
                     double v_L[3]) {
  if (v_I == NULL) return ORBIT_EINVAL;
  int r = frame_args(p, t_s, r_I, v_I, v_L);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    copy3(v_I, v_L);
    return ORBIT_OK;
  }
  double n = p->n_radps, th = n * t_s;
  double rel[3] = {v_I[0] + n * r_I[1], v_I[1] - n * r_I[0], v_I[2]};
  rotz(cos(th), -sin(th), rel, v_L);
  return ORBIT_OK;
}

/* v_I = R_IL v_L + omega x r_I, with r_I = R_IL r_L (omega x commutes with
 * Rz: omega x (R_IL r_L) = R_IL (omega x r_L)). */
int orbit_v_I_from_L(const orbit_params *p, double t_s, const double r_L[3], const double v_L[3],
                     double v_I[3]) {
  if (v_L == NULL) return ORBIT_EINVAL;
  int r = frame_args(p, t_s, r_L, v_L, v_I);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    copy3(v_L, v_I);
    return ORBIT_OK;
  }
  double n = p->n_radps, th = n * t_s;
  double rel[3] = {v_L[0] - n * r_L[1], v_L[1] + n * r_L[0], v_L[2]};
  rotz(cos(th), sin(th), rel, v_I);
  return ORBIT_OK;
}

static int quat_args(const orbit_params *p, double t_s, const double q[4], const double *out) {
  int r = check_params(p);
  if (r) return r;
  if (q == NULL || out == NULL) return ORBIT_EINVAL;
  if (!isfinite(t_s) || !finite4(q)) return ORBIT_ENONFINITE;
  if (!unit_quat(q)) return ORBIT_EQUAT;
  return ORBIT_OK;
}

int orbit_q_LB_from_IB(const orbit_params *p, double t_s, const double q_IB[4], double q_LB[4]) {
  int r = quat_args(p, t_s, q_IB, q_LB);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    if (q_IB != q_LB) memmove(q_LB, q_IB, 4 * sizeof q_IB[0]);
    return ORBIT_OK;
  }
  double h = 0.5 * p->n_radps * t_s, q_LI[4] = {cos(h), 0.0, 0.0, -sin(h)};
  att_quat_mul(q_LI, q_IB, q_LB);
  return ORBIT_OK;
}

int orbit_q_IB_from_LB(const orbit_params *p, double t_s, const double q_LB[4], double q_IB[4]) {
  int r = quat_args(p, t_s, q_LB, q_IB);
  if (r) return r;
  if (p->model == ORBIT_NONE) {
    if (q_IB != q_LB) memmove(q_IB, q_LB, 4 * sizeof q_LB[0]);
    return ORBIT_OK;
  }
  double h = 0.5 * p->n_radps * t_s, q_IL[4] = {cos(h), 0.0, 0.0, sin(h)};
  att_quat_mul(q_IL, q_LB, q_IB);
  return ORBIT_OK;
}

/* ---- CW in LVLH ---------------------------------------------------------- */

static int check_n(double n) { return isfinite(n) && n >= 0.0; }

int orbit_cw_accel_L(double n_radps, const double r_L[3], const double v_L[3], double a_L[3]) {
  if (r_L == NULL || v_L == NULL || a_L == NULL) return ORBIT_EINVAL;
  if (!check_n(n_radps)) return ORBIT_EMOTION;
  if (!finite3(r_L) || !finite3(v_L)) return ORBIT_ENONFINITE;
  double n = n_radps;
  double ax = 3.0 * n * n * r_L[0] + 2.0 * n * v_L[1];
  double ay = -2.0 * n * v_L[0];
  double az = -n * n * r_L[2];
  a_L[0] = ax;
  a_L[1] = ay;
  a_L[2] = az;
  return ORBIT_OK;
}

/* The closed-form pieces at n, t: c, s, 1-c, sin(nt)/n, (1-cos nt)/n, with
 * the n -> 0 limits exact. */
typedef struct cw_terms {
  double c, s, omc, s_n, omc_n, nt;
} cw_terms;

static cw_terms terms(double n, double t) {
  cw_terms k;
  k.nt = n * t;
  k.c = cos(k.nt);
  k.s = sin(k.nt);
  double sh = sin(0.5 * k.nt);
  k.omc = 2.0 * sh * sh;
  if (n > 0.0) {
    k.s_n = k.s / n;
    k.omc_n = k.omc / n;
  } else {
    k.s_n = t;
    k.omc_n = 0.0;
  }
  return k;
}

static void stm(double n, double t, double P[6][6]) {
  cw_terms k = terms(n, t);
  memset(P, 0, 36 * sizeof P[0][0]);
  /* positions */
  P[0][0] = 1.0 + 3.0 * k.omc; /* 4 - 3c */
  P[0][3] = k.s_n;
  P[0][4] = 2.0 * k.omc_n;
  P[1][0] = 6.0 * (k.s - k.nt);
  P[1][1] = 1.0;
  P[1][3] = -2.0 * k.omc_n;
  P[1][4] = 4.0 * k.s_n - 3.0 * t; /* (4s - 3nt)/n */
  P[2][2] = k.c;
  P[2][5] = k.s_n;
  /* velocities */
  P[3][0] = 3.0 * n * k.s;
  P[3][3] = k.c;
  P[3][4] = 2.0 * k.s;
  P[4][0] = -6.0 * n * k.omc;
  P[4][3] = -2.0 * k.s;
  P[4][4] = 1.0 - 4.0 * k.omc; /* 4c - 3 */
  P[5][2] = -n * k.s;
  P[5][5] = k.c;
}

int orbit_cw_stm(double n_radps, double t_s, double Phi[6][6]) {
  if (Phi == NULL) return ORBIT_EINVAL;
  if (!check_n(n_radps)) return ORBIT_EMOTION;
  if (!isfinite(t_s)) return ORBIT_ENONFINITE;
  stm(n_radps, t_s, Phi);
  return ORBIT_OK;
}

static void mul6(const double P[6][6], const double x[6], double out[6]) {
  double y[6];
  for (int i = 0; i < 6; i++) {
    double acc = 0.0;
    for (int j = 0; j < 6; j++) acc += P[i][j] * x[j];
    y[i] = acc;
  }
  memcpy(out, y, sizeof y);
}

int orbit_cw_propagate(double n_radps, double t_s, const double x0[6], double x_out[6]) {
  if (x0 == NULL || x_out == NULL) return ORBIT_EINVAL;
  if (!check_n(n_radps)) return ORBIT_EMOTION;
  if (!isfinite(t_s) || !finite6(x0)) return ORBIT_ENONFINITE;
  double P[6][6];
  stm(n_radps, t_s, P);
  mul6(P, x0, x_out);
  return ORBIT_OK;
}

/* orbit_cw_propagate is not this with u = 0: its STM writes 1 - cos as
 * 2 sin^2(nt/2) and sums Phi x0 from 0.0, the forced form below writes
 * a^2 (1 - cos a)/a^2 and adds no Phi_ij x_j for the zero entries, so the
 * two differ in the last bits; orbit_cw_transfer2 (the formation's transfer
 * costs) and the tests keep the STM. */

/* sin(x)/x, (1 - cos x)/x^2, (x - sin x)/x^3 without cancellation (series
 * near 0). */
static double cw_f1(double x) { return fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : sin(x) / x; }
static double cw_f2(double x) {
  if (fabs(x) < 1e-4) return 0.5 - x * x / 24.0;
  const double s = sin(0.5 * x);
  return 2.0 * s * s / (x * x);
}
static double cw_f3(double x) {
  const double x2 = x * x;
  if (fabs(x) < 0.1) return 1.0 / 6.0 - x2 / 120.0 + x2 * x2 / 5040.0 - x2 * x2 * x2 / 362880.0;
  return (x - sin(x)) / (x2 * x);
}

void orbit_cw_propagate_forced(double n_radps, double t_s, const double x0[6],
                               const double u_mps2[3], double x_out[6]) {
  const double n = n_radps, t = t_s;
  const double *u = u_mps2;
  const double a = n * t;
  const double c = cos(a);
  const double F1 = cw_f1(a), F2 = cw_f2(a), F3 = cw_f3(a);
  const double t2 = t * t, t3 = t2 * t;
  const double X = x0[0], Y = x0[1], Z = x0[2], VX = x0[3], VY = x0[4], VZ = x0[5];
  double x[6];
  x[0] = (1.0 + 3.0 * a * a * F2) * X + t * F1 * VX + 2.0 * n * t2 * F2 * VY + t2 * F2 * u[0] +
         2.0 * n * t3 * F3 * u[1];
  x[1] = -6.0 * a * a * a * F3 * X + Y - 2.0 * n * t2 * F2 * VX + t * (4.0 * F1 - 3.0) * VY -
         2.0 * n * t3 * F3 * u[0] + t2 * (4.0 * F2 - 1.5) * u[1];
  x[2] = c * Z + t * F1 * VZ + t2 * F2 * u[2];
  x[3] = 3.0 * n * n * t * F1 * X + c * VX + 2.0 * n * t * F1 * VY + t * F1 * u[0] +
         2.0 * n * t2 * F2 * u[1];
  x[4] = -6.0 * n * a * a * F2 * X - 2.0 * n * t * F1 * VX + (4.0 * c - 3.0) * VY -
         2.0 * n * t2 * F2 * u[0] + t * (4.0 * F1 - 3.0) * u[1];
  x[5] = -n * n * t * F1 * Z + c * VZ + t * F1 * u[2];
  memcpy(x_out, x, sizeof x); /* x_out may alias x0 (or u) */
}

int orbit_cw_transfer2(double n_radps, double T_s, const double x0[6], const double xf[6],
                       orbit_cw_transfer *out) {
  if (x0 == NULL || xf == NULL || out == NULL) return ORBIT_EINVAL;
  if (!check_n(n_radps)) return ORBIT_EMOTION;
  if (!isfinite(T_s) || T_s <= 0.0) return ORBIT_ETIME;
  if (!finite6(x0) || !finite6(xf)) return ORBIT_ENONFINITE;
  double P[6][6];
  stm(n_radps, T_s, P);
  double v0n[3]; /* v0 + dv0 */

  /* In plane: [P03 P04; P13 P14] (vx, vy) = (xf, yf) - Phi_rr r0 (Cramer).
   * det = (8 (1-c) - 3 nT s) / n^2 -> T^2 as n T -> 0. */
  {
    double b0 = xf[0] - (P[0][0] * x0[0] + P[0][1] * x0[1]);
    double b1 = xf[1] - (P[1][0] * x0[0] + P[1][1] * x0[1]);
    double det = P[0][3] * P[1][4] - P[0][4] * P[1][3];
    int zero = x0[0] == 0.0 && x0[1] == 0.0 && x0[3] == 0.0 && x0[4] == 0.0 && xf[0] == 0.0 &&
               xf[1] == 0.0 && xf[3] == 0.0 && xf[4] == 0.0;
    if (zero) {
      v0n[0] = v0n[1] = 0.0;
    } else {
      if (!(fabs(det) >= ORBIT_CW_SINGULAR_TOL * T_s * T_s)) return ORBIT_ESINGULAR;
      v0n[0] = (b0 * P[1][4] - P[0][4] * b1) / det;
      v0n[1] = (P[0][3] * b1 - b0 * P[1][3]) / det;
    }
  }
  /* Out of plane: (sin nT / n) vz = zf - cos(nT) z0; det -> T as n T -> 0. */
  {
    int zero = x0[2] == 0.0 && x0[5] == 0.0 && xf[2] == 0.0 && xf[5] == 0.0;
    if (zero) {
      v0n[2] = 0.0;
    } else {
      if (!(fabs(P[2][5]) >= ORBIT_CW_SINGULAR_TOL * T_s)) return ORBIT_ESINGULAR;
      v0n[2] = (xf[2] - P[2][2] * x0[2]) / P[2][5];
    }
  }
  double s0[6] = {x0[0], x0[1], x0[2], v0n[0], v0n[1], v0n[2]}, sT[6];
  mul6(P, s0, sT);
  for (int i = 0; i < 3; i++) {
    out->dv0_L[i] = v0n[i] - x0[3 + i];
    out->dv1_L[i] = xf[3 + i] - sT[3 + i];
  }
  out->dv_total_mps = vec_norm(out->dv0_L) + vec_norm(out->dv1_L);
  return ORBIT_OK;
}
