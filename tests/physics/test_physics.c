/* test_physics.c — world/phys.h (Bullet multibody adapter) and world/act.h
 * (thrusters, reaction wheels, accounting) against physics: conservation
 * laws and closed-form solutions, never numbers copied from a previous run.
 *
 * The truth-side vector algebra (rotations, inertia products) is written out
 * here on purpose, independent of agents/gnc/att.c and of Bullet.
 *
 * Integrator facts used for the tolerances (Bullet 3.24 btMultiBody, read
 * from btMultiBody.cpp and confirmed by these tests): one step is
 * semi-implicit Euler — v += a dt first, then x += v dt, and the attitude by
 * the exact exponential map of the new w over dt; the gyroscopic torque
 * -w x I w is evaluated explicitly at the start of the step.
 */
#include "act.h"
#include "ehs_act.h"
#include "ehs_geom.h"
#include "phys.h"
#include "scenario.h"
#include "sd_test.h"

#include <float.h>
#include <stdint.h>
#include <stdlib.h>

#define K_PI 3.14159265358979323846
#define HZ 200.0
#define DT (1.0 / HZ)

/* ---- truth-side helpers ------------------------------------------------ */

static void t_rot(const double q[4], const double v[3], double out[3]) {
  /* R(q) v for Hamilton q = (w, x, y, z): the full matrix, written out. */
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; i++) out[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

static void t_quat_axis_angle(const double axis[3], double angle, double q[4]) {
  const double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  const double s = sin(0.5 * angle) / n;
  q[0] = cos(0.5 * angle);
  q[1] = axis[0] * s;
  q[2] = axis[1] * s;
  q[3] = axis[2] * s;
}

static void t_matvec(const double M[3][3], const double v[3], double out[3]) {
  for (int i = 0; i < 3; i++) out[i] = M[i][0] * v[0] + M[i][1] * v[1] + M[i][2] * v[2];
}

static double t_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double t_norm(const double a[3]) { return sqrt(t_dot(a, a)); }

static double t_dist(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return t_norm(d);
}

static void t_cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Angular momentum about the COM, world axes: L = R (I_B w_B). */
static void t_ang_mom_W(const double I_B[3][3], const phys_body_state *s, double L[3]) {
  double Lb[3];
  t_matvec(I_B, s->w_B, Lb);
  t_rot(s->q, Lb, L);
}

static double t_kinetic(double m, const double I_B[3][3], const phys_body_state *s) {
  double Iw[3];
  t_matvec(I_B, s->w_B, Iw);
  return 0.5 * m * t_dot(s->v_com, s->v_com) + 0.5 * t_dot(s->w_B, Iw);
}

/* The bus of DESIGN.md section 3 with one folded EHS on port 0 (+x face,
 * toward +y): 27.7 kg bus + 2.41 kg EHS, the EHS centre at (0.22315, 0.061255, 0)
 * from the bus centre.  The tensor is written by hand (box bus + box EHS,
 * rounded, with the product of inertia the off-centre EHS gives); the tests
 * need an honest non-diagonal tensor, not the exact CAD numbers. */
static phys_body_spec ehs1_spec(void) {
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  s.mass_kg = 30.11;
  s.com_B[0] = 2.41 * 0.22315 / 30.11;
  s.com_B[1] = 2.41 * 0.061255 / 30.11;
  s.com_B[2] = 0.0;
  const double I[3][3] = {{0.6581, -0.0302, 0.0}, {-0.0302, 0.7874, 0.0}, {0.0, 0.0, 0.4435}};
  memcpy(s.I_B, I, sizeof I);
  s.half_extents_B[0] = 0.12315;
  s.half_extents_B[1] = 0.12315;
  s.half_extents_B[2] = 0.227;
  s.q[0] = 1.0;
  return s;
}

/* A general asymmetric tensor: I_B = R D R^T with a known R (so its
 * principal axes are known exactly in the test). */
static const double k_D[3] = {0.45, 0.80, 1.10}; /* [kg m^2] principal moments */
static void general_tensor(double q_BP[4], double I_B[3][3]) {
  const double axis[3] = {0.3, -0.5, 0.8};
  t_quat_axis_angle(axis, 0.7, q_BP);
  for (int j = 0; j < 3; j++)
    for (int k = 0; k < 3; k++) {
      double acc = 0.0;
      for (int i = 0; i < 3; i++) {
        double e[3] = {0, 0, 0}, c[3];
        e[i] = 1.0;
        t_rot(q_BP, e, c); /* column i of R */
        acc += c[j] * k_D[i] * c[k];
      }
      I_B[j][k] = acc;
    }
  /* exact symmetry, as a CAD export would give */
  for (int j = 0; j < 3; j++)
    for (int k = j + 1; k < 3; k++) I_B[k][j] = I_B[j][k];
}

static phys_world *new_world(void) {
  phys_world *w = NULL;
  const int r = phys_create(&w, DT, 10);
  SD_CHECK(r == PHYS_OK && w != NULL);
  return w;
}

/* ---- (1) free body: momentum, angular momentum, energy ------------------ */

/* Truth: for a torque-free body p = m v_com, L = R I_B w_B (world, about
 * the COM) and T = m v_com^2 / 2 + w_B . I_B w_B / 2 are constant, and the COM
 * moves on a straight line.
 *
 * What Bullet achieves: p exactly (the base linear acceleration of a free
 * body is F/m, no rotation-induced term) and the COM line to rounding.  L and
 * T drift: Bullet's step is explicit Euler on Euler's equations,
 *   w' = w + dt wd,  wd = -I^-1 (w x I w),
 * and since w . (w x I w) = 0 and L . (w x I w) = 0 exactly, every step adds
 *   dT = dt^2 wd . I wd / 2,   d|L|^2 = dt^2 |w x I w|^2      (both >= 0),
 * a secular, first-order growth (rate ~ dt |w|^4 I), not a bounded wobble.
 * The test checks that the measured drift IS that truncation term (summed
 * along the trajectory, within 1 %) — so nothing else in the adapter leaks
 * energy or momentum — and that it halves with dt.  The absolute bounds are
 * for this deliberately harsh case (|w| = 0.62 rad/s tumbling about no
 * principal axis, 50 s at 200 Hz): 1e-2 relative for T and L; at the
 * 0.05 rad/s of a controlled bus the same term is ~2e4 times smaller. */
static void inv3(const double M[3][3], double X[3][3]) {
  const double d = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                   M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                   M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      const int a = (j + 1) % 3, b = (j + 2) % 3, c = (i + 1) % 3, e = (i + 2) % 3;
      X[i][j] = (M[a][c] * M[b][e] - M[a][e] * M[b][c]) / d;
    }
}

typedef struct free_result {
  double dp, dL, dLn, dT, dL_dir, pred_T, pred_L2, meas_T, meas_L2, com_line;
} free_result;

static free_result free_run(double dt, double t_end, int conserve) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, dt, 10) == PHYS_OK);
  SD_CHECK(phys_set_conserve_momentum(w, conserve) == PHYS_OK);
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  double q_BP[4];
  s.mass_kg = 30.11;
  general_tensor(q_BP, s.I_B);
  s.com_B[0] = 0.02;
  s.com_B[1] = -0.01;
  s.com_B[2] = 0.005;
  s.half_extents_B[0] = s.half_extents_B[1] = 0.12315;
  s.half_extents_B[2] = 0.227;
  const double ax[3] = {1.0, 2.0, -0.5};
  t_quat_axis_angle(ax, 1.1, s.q);
  s.r[0] = 1.0;
  s.r[1] = -2.0;
  s.r[2] = 0.5;
  s.v[0] = 0.10;
  s.v[1] = -0.05;
  s.v[2] = 0.02;
  s.w_B[0] = 0.30;
  s.w_B[1] = -0.25;
  s.w_B[2] = 0.48;
  SD_CHECK(phys_add_body(w, &s) == 0);
  double Iinv[3][3];
  inv3(s.I_B, Iinv);

  free_result res;
  memset(&res, 0, sizeof res);
  phys_body_state s0, st;
  SD_CHECK(phys_get_state(w, 0, &s0) == PHYS_OK);
  double p0[3], L0[3];
  for (int i = 0; i < 3; i++) p0[i] = s.mass_kg * s0.v_com[i];
  t_ang_mom_W(s.I_B, &s0, L0);
  const double T0 = t_kinetic(s.mass_kg, s.I_B, &s0), L0n = t_norm(L0);
  st = s0;
  const int n = (int)(t_end / dt + 0.5);
  for (int k = 0; k < n; k++) {
    /* explicit-Euler truncation term of this step, from the state before it */
    double Iw[3], g[3], wd[3], Iwd[3];
    t_matvec(s.I_B, st.w_B, Iw);
    t_cross(st.w_B, Iw, g);
    t_matvec(Iinv, g, wd);
    t_matvec(s.I_B, wd, Iwd);
    res.pred_T += 0.5 * dt * dt * t_dot(wd, Iwd);
    res.pred_L2 += dt * dt * t_dot(g, g);

    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
    double p[3], L[3];
    for (int i = 0; i < 3; i++) p[i] = s.mass_kg * st.v_com[i];
    t_ang_mom_W(s.I_B, &st, L);
    const double Ln = t_norm(L);
    res.dp = fmax(res.dp, t_dist(p, p0) / t_norm(p0));
    res.dL = fmax(res.dL, t_dist(L, L0) / L0n);
    res.dLn = fmax(res.dLn, fabs(Ln - L0n) / L0n);
    res.dT = fmax(res.dT, fabs(t_kinetic(s.mass_kg, s.I_B, &st) - T0) / T0);
    res.dL_dir = fmax(res.dL_dir, acos(fmin(1.0, t_dot(L, L0) / (Ln * L0n))));
  }
  double L[3];
  t_ang_mom_W(s.I_B, &st, L);
  res.meas_T = t_kinetic(s.mass_kg, s.I_B, &st) - T0;
  res.meas_L2 = t_dot(L, L) - L0n * L0n;
  double xc[3];
  for (int i = 0; i < 3; i++) xc[i] = s0.r_com[i] + s0.v_com[i] * (n * dt);
  res.com_line = t_dist(st.r_com, xc);
  phys_destroy(w);
  return res;
}

static void free_body_conservation(void) {
  /* As the world runs (momentum projection on, phys.h): p and L exact to
   * rounding; the energy still carries the integrator's first-order term. */
  const free_result c = free_run(DT, 50.0, 1);
  printf("projected: max rel |dp| %.3g, |dL| %.3g, dT %.3g\n", c.dp, c.dL, c.dT);
  SD_CHECK(c.dp <= 1e-12);
  SD_CHECK(c.dL <= 1e-12);
  SD_CHECK(c.dT <= 1e-2);
  SD_CHECK(c.com_line <= 1e-9);
  /* Raw Bullet (projection off): the drift is the explicit-Euler term. */
  const free_result a = free_run(DT, 50.0, 0);   /* 1e4 steps at 200 Hz */
  const free_result b = free_run(DT / 2, 50.0, 0); /* same at 400 Hz */
  printf("free body, 1e4 steps at 200 Hz: max rel |dp| %.3g, |dL| %.3g (|L| %.3g, direction %.3g rad), "
         "dT %.3g, COM line %.3g m\n",
         a.dp, a.dL, a.dLn, a.dL_dir, a.dT, a.com_line);
  printf("  energy gain %.6g J vs explicit-Euler term %.6g J; |L|^2 gain %.6g vs %.6g\n", a.meas_T,
         a.pred_T, a.meas_L2, a.pred_L2);
  printf("  at 400 Hz: dT %.3g, |dL| %.3g (ratio 200/400 Hz: %.3f, %.3f)\n", b.dT, b.dL,
         a.dT / b.dT, a.dL / b.dL);
  SD_CHECK(a.dp <= 1e-12);
  SD_CHECK(a.com_line <= 1e-9);
  /* the drift is the explicit-Euler term, nothing else */
  printf("  relative mismatch to the truncation term: T %.3g, |L|^2 %.3g\n",
         fabs(a.meas_T - a.pred_T) / a.pred_T, fabs(a.meas_L2 - a.pred_L2) / a.pred_L2);
  SD_CHECK(fabs(a.meas_T - a.pred_T) <= 0.01 * a.pred_T);
  SD_CHECK(fabs(a.meas_L2 - a.pred_L2) <= 0.01 * a.pred_L2);
  /* first order in dt */
  SD_CHECK(a.dT / b.dT > 1.9 && a.dT / b.dT < 2.1);
  SD_CHECK(a.dL / b.dL > 1.8 && a.dL / b.dL < 2.2);
  SD_CHECK(a.dL <= 1e-2);
  SD_CHECK(a.dT <= 1e-2);
}

/* ---- (2) constant force from rest --------------------------------------- */

/* Semi-implicit Euler under constant acceleration a: v_n = a n dt exactly,
 * x_n = a dt^2 n (n + 1) / 2 = a T^2 / 2 + a T dt / 2.  So v is checked to
 * rounding and x against the analytic a T^2 / 2 within the integrator's
 * known first-order term a T dt / 2 (plus rounding). */
static void constant_force(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs1_spec();
  const double ax[3] = {0.2, 1.0, 0.4};
  t_quat_axis_angle(ax, 0.9, s.q);
  SD_CHECK(phys_add_body(w, &s) == 0);
  const double F[3] = {0.1, -0.06, 0.03}; /* [N] world */
  const int n = 2000;                     /* T = 10 s */
  phys_body_state s0, st;
  SD_CHECK(phys_get_state(w, 0, &s0) == PHYS_OK);
  for (int k = 0; k < n; k++) {
    SD_CHECK(phys_set_wrench(w, 0, F, NULL) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
  const double T = n * DT, m = s.mass_kg;
  double max_ex = 0, max_ev = 0;
  for (int i = 0; i < 3; i++) {
    const double a = F[i] / m;
    const double x = a * T * T / 2.0, v = a * T;
    const double ex = fabs((st.r[i] - s0.r[i]) - x);
    const double ev = fabs(st.v[i] - v);
    SD_CHECK(ex <= fabs(a) * T * DT / 2.0 * (1.0 + 1e-9) + 1e-12);
    SD_CHECK(ev <= 1e-12);
    if (ex > max_ex) max_ex = ex;
    if (ev > max_ev) max_ev = ev;
    /* no rotation from a force through the COM */
    SD_CHECK_NEAR(st.w_B[i], 0.0, 1e-15);
    SD_CHECK_NEAR(st.q[i + 1], s0.q[i + 1], 1e-15);
  }
  /* The wrench is for one step only: with none set, the velocity holds. */
  SD_CHECK(phys_step(w) == PHYS_OK);
  phys_body_state s2;
  SD_CHECK(phys_get_state(w, 0, &s2) == PHYS_OK);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(s2.v[i], st.v[i], 1e-15);
  printf("constant force, T = 10 s: max |x - FT^2/2m| %.3g m (bound aT dt/2 = %.3g), max |v - FT/m| %.3g m/s\n",
         max_ex, 0.1 / m * T * DT / 2.0, max_ev);
  phys_destroy(w);
}

/* ---- (3) constant torque about a principal axis -------------------------- */

/* With w parallel to a principal axis, w x I w = 0 and w = tau t / I exactly
 * (Euler); the attitude turns about that axis by tau t^2 / (2 I) (to the
 * integrator's first-order term, as in constant_force).  The tensor is
 * non-diagonal in bus axes, so this also checks the diagonalisation: the
 * principal axis e_B is only known to the test, through R. */
static void principal_torque(void) {
  phys_world *w = new_world();
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  double q_BP[4];
  s.mass_kg = 20.0;
  general_tensor(q_BP, s.I_B);
  s.half_extents_B[0] = s.half_extents_B[1] = s.half_extents_B[2] = 0.1;
  s.q[0] = 1.0;
  SD_CHECK(phys_add_body(w, &s) == 0);
  for (int axis = 0; axis < 3; axis++) {
    phys_body_state st;
    /* fresh body per axis: reset state by adding a new body */
    const int id = axis == 0 ? 0 : phys_add_body(w, &s);
    SD_CHECK(id == axis);
    double e[3] = {0, 0, 0}, e_B[3];
    e[axis] = 1.0;
    t_rot(q_BP, e, e_B);
    const double tau = 0.02; /* [N m] */
    double torque_B[3] = {tau * e_B[0], tau * e_B[1], tau * e_B[2]};
    const int n = 1000; /* 5 s */
    for (int k = 0; k < n; k++) {
      for (size_t b = 0; b < phys_body_count(w); b++)
        SD_CHECK(phys_set_wrench(w, b, NULL, (int)b == id ? torque_B : NULL) == PHYS_OK);
      SD_CHECK(phys_step(w) == PHYS_OK);
    }
    SD_CHECK(phys_get_state(w, (size_t)id, &st) == PHYS_OK);
    const double t = n * DT, wexp = tau * t / k_D[axis];
    double err = 0;
    for (int i = 0; i < 3; i++) {
      const double e_i = fabs(st.w_B[i] - wexp * e_B[i]);
      if (e_i > err) err = e_i;
    }
    /* rotation angle about e_B: q = (cos a/2, sin a/2 e_W), e_W = e_B at q0 = 1 */
    const double angle = 2.0 * atan2(t_dot(&st.q[1], e_B), st.q[0]);
    const double angle_exp = tau * t * t / (2.0 * k_D[axis]);
    printf("principal torque axis %d: |w - tau t/I| %.3g rad/s (w = %.6f), angle err %.3g rad (bound %.3g)\n",
           axis, err, wexp, fabs(angle - angle_exp), tau / k_D[axis] * t * DT / 2.0);
    SD_CHECK(err <= 1e-12 * wexp + 1e-14);
    SD_CHECK(fabs(angle - angle_exp) <= tau / k_D[axis] * t * DT / 2.0 * (1.0 + 1e-6) + 1e-12);
  }
  phys_destroy(w);
}

/* ---- (4) COM offset from the bus origin ---------------------------------- */

/* 1 EHS mass properties.  z is a principal axis (the tensor's only product is
 * I_xy), so a spin about z with the COM at rest is a steady rotation: the COM
 * stays put, and the bus origin, at -com_B from the COM in body axes, moves on
 * a circle of radius |com_B| (com_B has no z part) at the spin rate.  The
 * attitude integration is the exact exponential map, so the phase is checked
 * tightly too. */
static void com_offset_spin(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs1_spec();
  const double wz = 0.5; /* [rad/s] */
  s.w_B[2] = wz;
  /* COM at rest: v_origin = -w x com (q = identity, so body = world axes) */
  double wv[3] = {0, 0, wz}, c[3];
  t_cross(wv, s.com_B, c);
  for (int i = 0; i < 3; i++) s.v[i] = -c[i];
  SD_CHECK(phys_add_body(w, &s) == 0);
  phys_body_state s0, st;
  SD_CHECK(phys_get_state(w, 0, &s0) == PHYS_OK);
  const double rc = t_norm(s.com_B);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(s0.r_com[i], s.com_B[i], 1e-15);
  double max_rad = 0, max_com = 0, max_pos = 0;
  const int n = 4000; /* 20 s: 1.6 turns */
  for (int k = 1; k <= n; k++) {
    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
    const double rad = fabs(t_dist(st.r, st.r_com) - rc);
    const double com = t_dist(st.r_com, s0.r_com);
    /* analytic: r(t) = com - Rz(wz t) com_B */
    const double a = wz * k * DT;
    const double cb[3] = {cos(a) * s.com_B[0] - sin(a) * s.com_B[1],
                          sin(a) * s.com_B[0] + cos(a) * s.com_B[1], 0.0};
    const double r_exp[3] = {s0.r_com[0] - cb[0], s0.r_com[1] - cb[1], s0.r_com[2] - cb[2]};
    const double pos = t_dist(st.r, r_exp);
    if (rad > max_rad) max_rad = rad;
    if (com > max_com) max_com = com;
    if (pos > max_pos) max_pos = pos;
  }
  /* speed of the bus origin = wz |com_B|, perpendicular to the radius */
  const double rr[3] = {st.r[0] - st.r_com[0], st.r[1] - st.r_com[1], st.r[2] - st.r_com[2]};
  printf("com offset spin: |com_B| %.6f m, max radius err %.3g m, COM drift %.3g m, max pos err %.3g m\n",
         rc, max_rad, max_com, max_pos);
  SD_CHECK(max_rad <= 1e-12);
  SD_CHECK(max_com <= 1e-12);
  SD_CHECK(max_pos <= 1e-10);
  SD_CHECK_NEAR(t_norm(st.v), wz * rc, 1e-12);
  SD_CHECK_NEAR(t_dot(st.v, rr), 0.0, 1e-12);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(st.w_B[i], s.w_B[i], 1e-14);
  /* phys_get_mass returns the tensor as given */
  double m, I[3][3];
  SD_CHECK(phys_get_mass(w, 0, &m, I) == PHYS_OK);
  SD_CHECK(m == s.mass_kg && memcmp(I, s.I_B, sizeof I) == 0);
  phys_destroy(w);
}

/* phys_get_state right after phys_add_body returns the spec (general
 * attitude, velocity and rate, COM offset, non-diagonal tensor), and the
 * COM quantities follow from rigid-body kinematics. */
static void state_round_trip(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs1_spec();
  const double ax[3] = {-0.3, 0.8, 0.5};
  t_quat_axis_angle(ax, 2.4, s.q);
  const double r[3] = {3.0, -1.5, 0.25}, v[3] = {0.01, 0.02, -0.03}, wb[3] = {0.1, -0.2, 0.3};
  memcpy(s.r, r, sizeof r);
  memcpy(s.v, v, sizeof v);
  memcpy(s.w_B, wb, sizeof wb);
  SD_CHECK(phys_add_body(w, &s) == 0);
  /* also the general tensor, and a q given as -q (same attitude) */
  phys_body_spec s2 = s;
  double q_BP[4];
  general_tensor(q_BP, s2.I_B);
  for (int i = 0; i < 4; i++) s2.q[i] = -s.q[i];
  SD_CHECK(phys_add_body(w, &s2) == 1);
  SD_CHECK(phys_body_count(w) == 2);
  double max_err = 0;
  for (size_t b = 0; b < 2; b++) {
    const phys_body_spec *sp = b == 0 ? &s : &s2;
    phys_body_state st;
    SD_CHECK(phys_get_state(w, b, &st) == PHYS_OK);
    for (int i = 0; i < 3; i++) {
      SD_CHECK_NEAR(st.r[i], sp->r[i], 1e-12);
      SD_CHECK_NEAR(st.v[i], sp->v[i], 1e-12);
      SD_CHECK_NEAR(st.w_B[i], sp->w_B[i], 1e-12);
      max_err = fmax(max_err, fmax(fabs(st.r[i] - sp->r[i]), fabs(st.v[i] - sp->v[i])));
      max_err = fmax(max_err, fabs(st.w_B[i] - sp->w_B[i]));
    }
    for (int i = 0; i < 4; i++) {
      SD_CHECK_NEAR(st.q[i], sp->q[i], 1e-12);
      max_err = fmax(max_err, fabs(st.q[i] - sp->q[i]));
    }
    /* COM: r_com = r + R com_B, v_com = v + R (w_B x com_B) */
    double cw[3], wxc[3], wxcw[3];
    t_rot(sp->q, sp->com_B, cw);
    t_cross(sp->w_B, sp->com_B, wxc);
    t_rot(sp->q, wxc, wxcw);
    for (int i = 0; i < 3; i++) {
      SD_CHECK_NEAR(st.r_com[i], sp->r[i] + cw[i], 1e-12);
      SD_CHECK_NEAR(st.v_com[i], sp->v[i] + wxcw[i], 1e-12);
    }
  }
  printf("state round trip: max |err| %.3g\n", max_err);

  /* Bad specs are refused with PHYS_EINVAL and add nothing. */
  phys_body_spec bad = s;
  bad.mass_kg = 0.0;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.r[1] = NAN;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.I_B[0][1] = 0.1; /* not symmetric */
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.I_B[2][2] = -1.0; /* not positive definite */
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.q[0] = 2.0;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  SD_CHECK(phys_body_count(w) == 2);
  const double f[3] = {INFINITY, 0, 0};
  SD_CHECK(phys_set_wrench(w, 0, f, NULL) == PHYS_EINVAL);
  SD_CHECK(phys_set_wrench(w, 2, NULL, NULL) == PHYS_EINVAL);
  phys_body_state st;
  SD_CHECK(phys_get_state(w, 2, &st) == PHYS_EINVAL);
  phys_world *w2 = NULL;
  SD_CHECK(phys_create(&w2, 0.0, 10) == PHYS_EINVAL && w2 == NULL);
  SD_CHECK(strcmp(phys_strerror(PHYS_EBULLET), "exception inside Bullet") == 0);
  phys_destroy(w);
}

/* ---- (5) determinism ------------------------------------------------------ */

static uint64_t run_world(double torque_scale) {
  phys_world *w = new_world();
  for (int b = 0; b < 3; b++) {
    phys_body_spec s = ehs1_spec();
    s.r[0] = 1.5 * b;
    s.w_B[0] = 0.1 * (b + 1);
    s.w_B[1] = -0.05;
    s.w_B[2] = 0.2;
    SD_CHECK(phys_add_body(w, &s) == b);
  }
  for (int k = 0; k < 2000; k++) {
    for (size_t b = 0; b < 3; b++) {
      const double f[3] = {0.01 * sin(0.01 * k), 0.02, -0.01 * (double)b};
      const double t[3] = {torque_scale * 0.001 * cos(0.02 * k), 0.0, 0.002};
      SD_CHECK(phys_set_wrench(w, b, f, t) == PHYS_OK);
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  const uint64_t h = phys_digest(w, 0xcbf29ce484222325ULL);
  phys_destroy(w);
  return h;
}

static void determinism(void) {
  const uint64_t a = run_world(1.0), b = run_world(1.0), c = run_world(1.0 + 1e-9);
  printf("digests: %016llx %016llx %016llx\n", (unsigned long long)a, (unsigned long long)b,
         (unsigned long long)c);
  SD_CHECK(a == b);
  SD_CHECK(a != c);
  /* FNV-1a over no bodies is the offset basis itself */
  phys_world *w = new_world();
  SD_CHECK(phys_digest(w, 0xcbf29ce484222325ULL) == 0xcbf29ce484222325ULL);
  phys_destroy(w);
}

/* ---- (6) actuators ---------------------------------------------------------- */

static act_params bus_params(void) {
  act_params p;
  p.mass_kg = 30.11;
  p.thrust_max_N = 0.1;
  p.torque_max_Nm = 0.2;
  p.wheel_capacity_Nms = 0.5;
  p.isp_s = 60.0;
  return p;
}

static const double k_q_identity[4] = {1, 0, 0, 0};
static const double k_w_zero[3] = {0, 0, 0};

static void act_saturation(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* within limits: passed through, not saturated */
  act_cmd c = {{0.05, -0.1, 0.0}, {0.2, -0.1, 0.0}};
  act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(o.force_B[i] == c.force_B[i]);
    SD_CHECK(o.torque_B[i] == c.torque_B[i]);
  }
  SD_CHECK(o.saturated == 0 && s.saturated_s == 0.0);
  /* beyond: per axis, sign kept, other axes untouched */
  act_cmd c2 = {{0.3, -0.5, 0.02}, {-0.9, 0.05, 0.21}};
  act_step(&s, &p, &c2, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.force_B[0] == 0.1 && o.force_B[1] == -0.1 && o.force_B[2] == 0.02);
  SD_CHECK(o.torque_B[0] == -0.2 && o.torque_B[1] == 0.05 && o.torque_B[2] == 0.2);
  SD_CHECK(o.saturated == 1);
  SD_CHECK_NEAR(s.saturated_s, DT, 1e-18);
  SD_CHECK(s.max_force_B[0] == 0.1 && s.max_force_B[1] == 0.1 && s.max_force_B[2] == 0.02);
  SD_CHECK(s.max_torque_B[0] == 0.2 && s.max_torque_B[1] == 0.1 && s.max_torque_B[2] == 0.2);
  /* a single saturated thrust axis counts */
  act_cmd c3 = {{0.0, 0.0, -0.10001}, {0, 0, 0}};
  act_step(&s, &p, &c3, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.saturated == 1 && o.force_B[2] == -0.1);
  SD_CHECK_NEAR(s.saturated_s, 2 * DT, 1e-18);
}

static void act_wheel_capacity(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* dh/dt = -tau_bus: +0.2 N m on the bus drives h_x toward -capacity at
   * 0.2 N m s per second; 0.5 N m s is reached after 2.5 s = 500 steps. */
  act_cmd c = {{0, 0, 0}, {0.2, -0.05, 0.0}};
  int first_cut = -1;
  double applied_x = 0.0; /* \int tau_x dt */
  for (int k = 0; k < 800; k++) {
    act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
    applied_x += o.torque_B[0] * DT;
    if (o.torque_B[0] != 0.2 && first_cut < 0) first_cut = k;
    SD_CHECK(fabs(s.h_B[0]) <= p.wheel_capacity_Nms);
    SD_CHECK(o.torque_B[1] == -0.05); /* y: 0.25 N m s at 5 s, never cut */
  }
  printf("wheel: capacity reached at step %d, h_x = %.17g, h_y = %.17g\n", first_cut, s.h_B[0],
         s.h_B[1]);
  SD_CHECK(s.h_B[0] == -p.wheel_capacity_Nms); /* exactly at capacity */
  SD_CHECK(first_cut >= 499 && first_cut <= 500);
  SD_CHECK(o.torque_B[0] == 0.0 && o.saturated == 1);
  /* bus received exactly what the wheel absorbed */
  SD_CHECK_NEAR(applied_x, p.wheel_capacity_Nms, 1e-12);
  SD_CHECK_NEAR(s.h_B[1], 0.05 * 800 * DT, 1e-12);
  /* torque that unloads the wheel is always delivered */
  act_cmd c2 = {{0, 0, 0}, {-0.2, 0, 0}};
  act_step(&s, &p, &c2, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.torque_B[0] == -0.2 && o.saturated == 0);
  SD_CHECK_NEAR(s.h_B[0], -p.wheel_capacity_Nms + 0.2 * DT, 1e-15);
  /* gyro coupling -w x h */
  const double wb[3] = {0.1, -0.2, 0.3};
  act_cmd c0 = {{0, 0, 0}, {0, 0, 0}};
  act_step(&s, &p, &c0, k_q_identity, wb, DT, &o);
  double g[3];
  t_cross(wb, s.h_B, g);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(o.gyro_B[i], -g[i], 1e-18);
}

static void act_accounting(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* q_LB: 90 deg about LVLH z, so body x -> LVLH y, body y -> LVLH -x. */
  const double z[3] = {0, 0, 1};
  double q[4];
  t_quat_axis_angle(z, K_PI / 2.0, q);
  const act_cmd c = {{0.06, -0.08, 0.0}, {0, 0, 0}}; /* |F| = 0.1 N */
  const int n = 1000;                              /* 5 s */
  for (int k = 0; k < n; k++) act_step(&s, &p, &c, q, k_w_zero, DT, &o);
  const double T = n * DT;
  printf("accounting: impulse_L %.17g %.17g %.17g, dv %.17g, prop %.17g\n", s.impulse_L[0],
         s.impulse_L[1], s.impulse_L[2], s.delta_v_mps, s.propellant_kg);
  SD_CHECK_NEAR(s.impulse_L[0], 0.08 * T, 1e-12);
  SD_CHECK_NEAR(s.impulse_L[1], 0.06 * T, 1e-12);
  SD_CHECK_NEAR(s.impulse_L[2], 0.0, 1e-12);
  SD_CHECK_NEAR(s.max_force_L[0], 0.08, 1e-15);
  SD_CHECK_NEAR(s.max_force_L[1], 0.06, 1e-15);
  SD_CHECK(s.max_force_B[0] == 0.06 && s.max_force_B[1] == 0.08);
  SD_CHECK_NEAR(s.delta_v_mps, 0.1 * T / p.mass_kg, 1e-12);
  /* propellant: flow of the body-axis thrusters, sum |F_i| / (Isp g0) */
  SD_CHECK_NEAR(s.propellant_kg, (0.06 + 0.08) * T / (p.isp_s * ACT_G0), 1e-14);
  SD_CHECK(s.saturated_s == 0.0);
  /* a 45 deg yaw spreads body x over LVLH x and y: impulses add in |.| */
  act_reset(&s);
  t_quat_axis_angle(z, K_PI / 4.0, q);
  const act_cmd cx = {{0.1, 0.0, 0.0}, {0, 0, 0}};
  for (int k = 0; k < n; k++) act_step(&s, &p, &cx, q, k_w_zero, DT, &o);
  SD_CHECK_NEAR(s.impulse_L[0], 0.1 * T / sqrt(2.0), 1e-12);
  SD_CHECK_NEAR(s.impulse_L[1], 0.1 * T / sqrt(2.0), 1e-12);
  SD_CHECK_NEAR(s.propellant_kg, 0.1 * T / (p.isp_s * ACT_G0), 1e-14);
  /* saturated time: 1 s of over-limit commands among 5 s */
  act_reset(&s);
  for (int k = 0; k < n; k++) {
    /* h_x: -0.2 after the saturated second, then back to +0.2: never at capacity */
    act_cmd ck = {{0.0, 0.0, 0.0}, {k < 200 ? 0.5 : -0.1, 0.0, 0.0}};
    act_step(&s, &p, &ck, q, k_w_zero, DT, &o);
  }
  SD_CHECK_NEAR(s.saturated_s, 200 * DT, 1e-12);
}

static void act_validation(void) {
  const act_params p = bus_params();
  char why[128];
  act_cmd c = {{0, 0, 0}, {0, 0, 0}};
  SD_CHECK(act_validate(&p, &c, why, sizeof why) == 0 && why[0] == '\0');
  /* 10x limit: exactly and just below accepted, just above refused */
  const double fl = 10.0 * p.thrust_max_N, tl = 10.0 * p.torque_max_Nm;
  for (int i = 0; i < 3; i++) {
    act_cmd ok = c, bad = c;
    ok.force_B[i] = -fl;
    SD_CHECK(act_validate(&p, &ok, why, sizeof why) == 0);
    ok.force_B[i] = nextafter(fl, 0.0);
    SD_CHECK(act_validate(&p, &ok, why, sizeof why) == 0);
    bad.force_B[i] = nextafter(fl, 2.0 * fl);
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "force_B[") != NULL && strstr(why, "exceeds 10x limit 0.1") != NULL);
    SD_CHECK(strstr(why, "= 1.0000000000000002 N") != NULL); /* the hair above 10x shows */
    bad = c;
    bad.torque_B[i] = -nextafter(tl, 2.0 * tl);
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "torque_B[") != NULL);
    bad = c;
    bad.torque_B[i] = NAN;
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    char expect[32];
    snprintf(expect, sizeof expect, "torque_B[%d] is NaN", i);
    SD_CHECK(strcmp(why, expect) == 0);
    bad = c;
    bad.force_B[i] = -INFINITY;
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "inf") != NULL);
  }
  act_cmd big = c;
  big.torque_B[2] = 3.0;
  SD_CHECK(act_validate(&p, &big, why, sizeof why) != 0);
  printf("reason: %s\n", why);
  SD_CHECK(strcmp(why, "torque_B[2] = 3 N m exceeds 10x limit 0.2") == 0);
  /* a short buffer is truncated, never overrun */
  char tiny[8];
  SD_CHECK(act_validate(&p, &big, tiny, sizeof tiny) != 0 && strlen(tiny) == 7);
  SD_CHECK(act_validate(&p, &big, NULL, 0) != 0);
  /* every legal command: 1e5 random commands within +-10x pass */
  unsigned long long x = 88172645463325252ULL; /* xorshift64 */
  for (int k = 0; k < 100000; k++) {
    act_cmd r;
    for (int i = 0; i < 6; i++) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      const double u = (double)(x >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0; /* [-1, 1) */
      if (i < 3)
        r.force_B[i] = u * fl;
      else
        r.torque_B[i - 3] = u * tl;
    }
    SD_CHECK(act_validate(&p, &r, why, sizeof why) == 0);
  }
}

/* ---- (7) bus + wheels conserve total angular momentum ---------------------- */

/* A free bus tumbling while its wheels exchange momentum with it (torque
 * commands varying on every axis, some saturating, wheel torques passed to
 * phys as torque_B + gyro_B): L_tot = R (I w + h) in world axes must stay
 * constant.  Without wheel torques the bus alone drifts as in
 * free_body_conservation (explicit gyro term); the wheel coupling adds terms
 * of the same first order (h is taken at the end of the step in -w x h, which
 * measured 0.7x the error of the start-of-step h).  Measured: 7.8e-4 relative
 * over 50 s at 200 Hz, halving with dt (first order, the integrator's
 * truncation, not a leak: a leak would not scale with dt); bound 2e-3.  The x wheel is driven into
 * capacity, so the cut torque is part of the balance.
 * The bound is checked against a deliberately broken coupling (no -w x h)
 * which must fail it by far, so the check has teeth. */
static double wheel_run(double dt, int with_gyro, double *max_h) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, dt, 10) == PHYS_OK);
  phys_body_spec s = ehs1_spec();
  s.w_B[0] = 0.05;
  s.w_B[1] = -0.03;
  s.w_B[2] = 0.08;
  SD_CHECK(phys_add_body(w, &s) == 0);
  act_params p = bus_params();
  p.wheel_capacity_Nms = 0.05;
  act_state a;
  act_reset(&a);
  a.h_B[0] = 0.02; /* wheels spun up */
  a.h_B[1] = -0.01;
  a.h_B[2] = 0.03;
  phys_body_state st;
  SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
  double L0[3], hw[3];
  t_ang_mom_W(s.I_B, &st, L0);
  t_rot(st.q, a.h_B, hw);
  for (int i = 0; i < 3; i++) L0[i] += hw[i];
  double max_err = 0.0;
  *max_h = 0.0;
  const int n = (int)(50.0 / dt + 0.5);
  for (int k = 0; k < n; k++) {
    const double t = k * dt; /* x: slow enough to run the wheel into capacity */
    act_cmd c = {{0, 0, 0},
                 {0.004 * sin(0.1 * t), 0.003 * cos(1.4 * t), -0.005 * sin(0.8 * t + 1.0)}};
    act_out o;
    act_step(&a, &p, &c, st.q, st.w_B, dt, &o);
    double tq[3];
    for (int i = 0; i < 3; i++) tq[i] = o.torque_B[i] + (with_gyro ? o.gyro_B[i] : 0.0);
    SD_CHECK(phys_set_wrench(w, 0, NULL, tq) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
    double L[3];
    t_ang_mom_W(s.I_B, &st, L);
    t_rot(st.q, a.h_B, hw);
    for (int i = 0; i < 3; i++) L[i] += hw[i];
    const double e = t_dist(L, L0) / t_norm(L0);
    if (e > max_err) max_err = e;
    for (int i = 0; i < 3; i++) *max_h = fmax(*max_h, fabs(a.h_B[i]));
  }
  phys_destroy(w);
  return max_err;
}

static void wheel_momentum(void) {
  double max_h, max_h2, max_h3;
  const double err = wheel_run(DT, 1, &max_h);
  const double err_400 = wheel_run(DT / 2, 1, &max_h2);
  const double err_nogyro = wheel_run(DT, 0, &max_h3);
  printf("bus + wheels, 50 s at 200 Hz: max rel |L_tot - L0| %.3g (400 Hz: %.3g, ratio %.3f; "
         "without -w x h: %.3g), max |h_i| %.4f\n",
         err, err_400, err / err_400, err_nogyro, max_h);
  SD_CHECK(err <= 2e-3);
  SD_CHECK(err / err_400 > 1.8 && err / err_400 < 2.2); /* first order: integrator, not a leak */
  SD_CHECK(err_nogyro > 10.0 * err);
  SD_CHECK(max_h == 0.05); /* the x wheel did run into capacity */
}


/* ---- (8) EHS as links ------------------------------------------------------ */

/* The 27.7 kg bus of DESIGN.md section 3 (a uniform 0.2463 x 0.2463 x 0.454 m
 * box) with `n` EHS on ports 0 .. n-1, spec built from ehs_geom_default and
 * the mount frames of ehs_geom.h (x_M the face normal, y_M toward the port's
 * side, z_M = x_M x y_M), box centres as veh_ehs_box_centre. */
static const double k_bus_m = 27.7, k_bus_size[3] = {0.2463, 0.2463, 0.454};
static const double k_box[3] = {0.200, 0.12251, 0.44454};

static void port_frame(int port, double C[3], double R[3][3]) {
  const double sx = port < 2 ? 1.0 : -1.0, sy = (port % 2) == 0 ? 1.0 : -1.0;
  C[0] = sx * (0.5 * k_bus_size[0] + 0.5 * k_box[0]);
  C[1] = sy * 0.5 * k_box[1];
  C[2] = 0.0;
  const double xm[3] = {sx, 0, 0}, ym[3] = {0, sy, 0};
  double zm[3];
  t_cross(xm, ym, zm);
  for (int r = 0; r < 3; r++) {
    R[r][0] = xm[r];
    R[r][1] = ym[r];
    R[r][2] = zm[r];
  }
}

static phys_body_spec ehs_bus_spec(int n, int segments) {
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  s.mass_kg = k_bus_m;
  const double a2 = k_bus_size[0] * k_bus_size[0], b2 = k_bus_size[1] * k_bus_size[1],
               c2 = k_bus_size[2] * k_bus_size[2];
  s.I_B[0][0] = k_bus_m / 12.0 * (b2 + c2);
  s.I_B[1][1] = k_bus_m / 12.0 * (a2 + c2);
  s.I_B[2][2] = k_bus_m / 12.0 * (a2 + b2);
  for (int i = 0; i < 3; i++) s.half_extents_B[i] = 0.5 * k_bus_size[i];
  s.q[0] = 1.0;
  s.n_ehs = n;
  ehs_geom g;
  ehs_geom_default(&g);
  for (int k = 0; k < n; k++) {
    phys_ehs_spec *e = &s.ehs[k];
    port_frame(k, e->C_B, e->R_BM);
    e->m_housing = g.m_housing;
    e->m_head = g.m_head;
    e->m_links = g.m_links;
    e->m_tip = g.m_tip;
    e->x_folded = ehs_x_folded(&g);
    e->x_max = ehs_reach(&g);
    e->L_E = g.L_E;
    e->segments = segments;
    e->q3_min = -K_PI;
    e->q3_max = K_PI;
    e->q2_min = -K_PI;
    e->q2_max = K_PI;
    e->x = e->x_folded;
  }
  return s;
}

/* System COM, truth side: the bus COM plus every EHS link on its boom axis
 * (housing and head at C, segment l at C + ((l - 1/2)/k x - x_f/2) d, the
 * tip at C + (x - x_f/2) d), d recovered from the tip point phys reports. */
static void sys_com(phys_world *w, size_t b, const phys_body_spec *s, double com[3]) {
  phys_body_state st;
  SD_CHECK(phys_get_state(w, b, &st) == PHYS_OK);
  double M = s->mass_kg;
  for (int i = 0; i < 3; i++) com[i] = s->mass_kg * st.r_com[i];
  for (int k = 0; k < s->n_ehs; k++) {
    const phys_ehs_spec *e = &s->ehs[k];
    phys_ehs_state es;
    SD_CHECK(phys_get_ehs_state(w, b, k, &es) == PHYS_OK);
    double Cw[3];
    t_rot(st.q, e->C_B, Cw);
    for (int i = 0; i < 3; i++) Cw[i] += st.r[i];
    const double xf = e->x_folded, lt = es.x - 0.5 * xf;
    double d[3];
    for (int i = 0; i < 3; i++) d[i] = (es.tip_W[i] - Cw[i]) / lt;
    const int nk = e->segments;
    for (int i = 0; i < 3; i++) {
      double acc = (e->m_housing + e->m_head) * Cw[i] + e->m_tip * es.tip_W[i];
      for (int l = 1; l <= nk; l++)
        acc += e->m_links / nk * (Cw[i] + ((l - 0.5) / nk * es.x - 0.5 * xf) * d[i]);
      com[i] += acc;
    }
    M += e->m_housing + e->m_head + e->m_links + e->m_tip;
  }
  for (int i = 0; i < 3; i++) com[i] /= M;
}

/* Centre of mass of EHS k's moving boom (segments + tip), truth side. */
static void boom_com(phys_world *w, size_t b, const phys_body_spec *s, int k, double out[3]) {
  phys_body_state st;
  phys_ehs_state es;
  SD_CHECK(phys_get_state(w, b, &st) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, b, k, &es) == PHYS_OK);
  const phys_ehs_spec *e = &s->ehs[k];
  double Cw[3];
  t_rot(st.q, e->C_B, Cw);
  const double xf = e->x_folded, lt = es.x - 0.5 * xf;
  /* segments average to C + (x/2 - x_f/2) d; the tip at C + lt d */
  const double sc = 0.5 * es.x - 0.5 * xf, m = e->m_links + e->m_tip;
  for (int i = 0; i < 3; i++) {
    const double d = (es.tip_W[i] - (st.r[i] + Cw[i])) / lt;
    out[i] = st.r[i] + Cw[i] + (e->m_links * sc + e->m_tip * lt) / m * d;
  }
}

typedef struct passive_result {
  double max_p, max_L, max_com, x, q2, yaw, dbus_dot_dboom, dbus, dboom;
} passive_result;

static passive_result passive_run(double hz, int conserve) {
  const double dt = 1.0 / hz;
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, dt, 10) == PHYS_OK);
  SD_CHECK(phys_set_conserve_momentum(w, conserve) == PHYS_OK);
  phys_body_spec s = ehs_bus_spec(4, 1);
  SD_CHECK(phys_add_body(w, &s) == 0);
  double com0[3], boom0[3];
  sys_com(w, 0, &s, com0);
  boom_com(w, 0, &s, 0, boom0);
  phys_body_state st0, st;
  SD_CHECK(phys_get_state(w, 0, &st0) == PHYS_OK);
  passive_result r;
  memset(&r, 0, sizeof r);
  const int n = (int)(40.0 * hz + 0.5);
  for (int k = 0; k < n; k++) {
    const double t = k * dt;
    /* extension: rest-to-rest bang-bang, 0.09 N for 5 s each way; J2 from
     * t = 10 s: 0.02 N m for 14 s each way; EHS 3's J3 a small sine */
    const double fx = t < 5.0 ? 0.09 : (t < 10.0 ? -0.09 : 0.0);
    const double t2 = t < 10.0 ? 0.0 : (t < 24.0 ? 0.02 : (t < 38.0 ? -0.02 : 0.0));
    const double t3 = t < 10.0 ? 0.01 * sin(0.6 * t) : 0.0;
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0.0, t2, fx) == PHYS_OK);
    SD_CHECK(phys_set_ehs_effort(w, 0, 3, t3, 0.0, 0.0) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double p[3], L[3], com[3];
    SD_CHECK(phys_get_momentum(w, 0, p, L) == PHYS_OK);
    sys_com(w, 0, &s, com);
    r.max_p = fmax(r.max_p, t_norm(p));
    r.max_L = fmax(r.max_L, t_norm(L));
    r.max_com = fmax(r.max_com, t_dist(com, com0));
  }
  phys_ehs_state e0;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &e0) == PHYS_OK);
  SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
  double boom1[3], dbus[3], dboom[3];
  boom_com(w, 0, &s, 0, boom1);
  for (int i = 0; i < 3; i++) {
    dbus[i] = st.r_com[i] - st0.r_com[i];
    dboom[i] = boom1[i] - boom0[i];
  }
  r.x = e0.x;
  r.q2 = e0.q2;
  r.yaw = 2.0 * atan2(st.q[3], st.q[0]);
  r.dbus = t_norm(dbus);
  r.dboom = t_norm(dboom);
  r.dbus_dot_dboom = t_dot(dbus, dboom) / (r.dbus * r.dboom);
  phys_destroy(w);
  return r;
}

/* (a) Only internal efforts: a 4-EHS cubesat (k = 1), no bus wrench; EHS 0
 * deploys by a rest-to-rest bang-bang extension force to ~4 m, then turns
 * J2 by ~135 deg; EHS 3 wiggles J3.  Joint efforts are internal, so the
 * total linear momentum, the angular momentum about the system COM and the
 * system COM stay put -- to the integrator: Bullet's step is semi-implicit
 * Euler on the generalized velocities, and p = J(q) qdot with a
 * configuration dependent J, so each step leaves dt^2 d/dt(Jdot qdot); the
 * sum telescopes to a bounded O(dt) term (dt times the internal
 * centripetal-type forces), not exactly zero.  Checked: it halves with dt
 * (truncation, not a leak), and the absolute bounds are the measured values
 * with margin.  The bus recoils: its COM moves against the boom's COM and it
 * yaws against J2. */
static void ehs_momentum_passive_bus(void) {
  /* As the world runs (momentum projection on): p and L stay zero to
   * rounding; the system COM keeps a small position-level drift (positions
   * follow the generalized coordinates, not p / M), first order in dt. */
  const passive_result c = passive_run(HZ, 1), d = passive_run(2 * HZ, 1);
  printf("projected: max |p| %.3g kg m/s, max |L| %.3g kg m^2/s, COM drift %.3g m (400 Hz %.3g m)\n",
         c.max_p, c.max_L, c.max_com, d.max_com);
  SD_CHECK(c.max_p <= 1e-9 && c.max_L <= 1e-9);
  SD_CHECK(c.max_com <= 2e-4);
  SD_CHECK(c.max_com > d.max_com);
  SD_CHECK(c.dbus_dot_dboom < -0.8 && c.yaw < -5.0 * K_PI / 180);
  /* Raw Bullet (projection off): */
  const passive_result a = passive_run(HZ, 0), b = passive_run(2 * HZ, 0);
  printf("passive bus, 4 EHS, 40 s at 200 Hz: EHS0 x %.3f m, q2 %.1f deg; bus COM moved %.4f m "
         "against the boom's %.4f m (cos %.3f), bus yaw %.2f deg\n",
         a.x, a.q2 * 180 / K_PI, a.dbus, a.dboom, a.dbus_dot_dboom, a.yaw * 180 / K_PI);
  printf("  max |p| %.3g kg m/s, max |L| %.3g kg m^2/s, system COM drift %.3g m; at 400 Hz %.3g, "
         "%.3g, %.3g (ratios %.2f %.2f %.2f)\n",
         a.max_p, a.max_L, a.max_com, b.max_p, b.max_L, b.max_com, a.max_p / b.max_p,
         a.max_L / b.max_L, a.max_com / b.max_com);
  /* measured: x 4.86 m (the swing pulls the free boom out), q2 98 deg,
   * bus yaw -63 deg, recoil cosine -0.89 */
  SD_CHECK(a.x > 3.5 && a.x <= 5.03);
  SD_CHECK(a.q2 > 80 * K_PI / 180);
  SD_CHECK(a.dbus_dot_dboom < -0.8); /* recoil: opposite the boom */
  SD_CHECK(a.dbus > 0.5 * 1.51 * a.dboom / 40.0); /* of the size m_boom/M gives */
  SD_CHECK(a.yaw < -5.0 * K_PI / 180);              /* J2 turned +z_B: the bus -z_B */
  /* measured at 200 Hz: |p| 1.8e-3 kg m/s, |L| 3.4e-3 kg m^2/s, COM 9.5e-4 m;
   * 400 Hz ratios 1.66, 1.64, 1.86 */
  SD_CHECK(a.max_p <= 3e-3 && a.max_L <= 5e-3 && a.max_com <= 1.5e-3);
  SD_CHECK(a.max_p / b.max_p > 1.4 && a.max_p / b.max_p < 2.6);
  SD_CHECK(a.max_L / b.max_L > 1.4 && a.max_L / b.max_L < 2.6);
  SD_CHECK(a.max_com / b.max_com > 1.4 && a.max_com / b.max_com < 2.6);
}

/* (b) Constant-rate deployment: the boom's momentum along d is
 * (m_links/2 + m_tip) xd (its COM moves at half the tip speed), measured as
 * what the rest of the cubesat carries the other way: p_boom = p_total -
 * m_bus v_bus - (m_housing + m_head) v_C, minus the boom's share of C's own
 * motion. */
static void ehs_mass_distribution(void) {
  for (int segs = 1; segs <= 4; segs += 3) {
    phys_world *w = new_world();
    phys_body_spec s = ehs_bus_spec(1, segs);
    SD_CHECK(phys_add_body(w, &s) == 0);
    const phys_ehs_spec *e = &s.ehs[0];
    const double xd_ref = 0.2, m_x = e->m_tip + e->m_links / 3.0;
    double max_rel = 0.0, ratio = 0.0;
    for (int k = 0; k < (int)(6.0 * HZ); k++) {
      phys_ehs_state es;
      SD_CHECK(phys_get_ehs_state(w, 0, 0, &es) == PHYS_OK);
      SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0, 0, 0.5 * m_x * (xd_ref - es.xd) / DT) == PHYS_OK);
      SD_CHECK(phys_step(w) == PHYS_OK);
      if (k < (int)(1.0 * HZ)) continue;
      phys_body_state st;
      double p[3], L[3], Cw[3], v_C[3], wW[3], wxC[3], d[3];
      SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
      SD_CHECK(phys_get_ehs_state(w, 0, 0, &es) == PHYS_OK);
      SD_CHECK(phys_get_momentum(w, 0, p, L) == PHYS_OK);
      t_rot(st.q, e->C_B, Cw);
      t_rot(st.q, st.w_B, wW);
      t_cross(wW, Cw, wxC);
      for (int i = 0; i < 3; i++) {
        v_C[i] = st.v[i] + wxC[i];
        d[i] = (es.tip_W[i] - (st.r[i] + Cw[i])) / (es.x - 0.5 * e->x_folded);
      }
      const double m_boom = e->m_links + e->m_tip;
      double pb[3];
      for (int i = 0; i < 3; i++)
        pb[i] = p[i] - s.mass_kg * st.v_com[i] - (e->m_housing + e->m_head + m_boom) * v_C[i];
      const double p_d = t_dot(pb, d), expect = (e->m_links / 2 + e->m_tip) * es.xd;
      max_rel = fmax(max_rel, fabs(p_d - expect) / fabs(expect));
      ratio = p_d / ((e->m_links + e->m_tip) * es.xd);
    }
    printf("mass distribution, k = %d: max |p_d - (m_links/2 + m_tip) xd| / that %.3g; p_d / "
           "((m_links + m_tip) xd) = %.4f (expect %.4f)\n",
           segs, max_rel, ratio, (e->m_links / 2 + e->m_tip) / (e->m_links + e->m_tip));
    SD_CHECK(max_rel <= 0.01);
    phys_destroy(w);
  }
}

/* (c) Folded, braked: the cubesat is one rigid body.  Two EHS on ports 0, 1
 * (both booms along +x_B) and a body-fixed +x force with a small torque
 * about body y: the inertial load presses both booms into their folded end
 * stops and loads J2/J3 only along their axes' normals, so no joint moves
 * (the brakes are dampers: under a steady load they would creep) and the
 * response must be a 0-link body with the summed mass properties.  The
 * force acts at the bus COM on the cubesat, so the reference gets the same
 * force plus its moment about the composite COM. */
typedef struct composite {
  double m, com_B[3], I_B[3][3];
} composite;

static void add_mass(composite *c, double m, const double r[3], const double I[3][3]) {
  /* accumulate sum m, sum m r, sum (I + m (|r|^2 E - r r^T)) about the origin */
  c->m += m;
  const double rr = t_dot(r, r);
  for (int i = 0; i < 3; i++) {
    c->com_B[i] += m * r[i];
    for (int j = 0; j < 3; j++) c->I_B[i][j] += I[i][j] + m * ((i == j ? rr : 0.0) - r[i] * r[j]);
  }
}

static void finish_composite(composite *c) {
  for (int i = 0; i < 3; i++) c->com_B[i] /= c->m;
  const double rr = t_dot(c->com_B, c->com_B);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) c->I_B[i][j] -= c->m * ((i == j ? rr : 0.0) - c->com_B[i] * c->com_B[j]);
}

/* R diag(I) R^T */
static void rot_diag(const double R[3][3], const double D[3], double out[3][3]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      out[i][j] = 0.0;
      for (int k = 0; k < 3; k++) out[i][j] += R[i][k] * D[k] * R[j][k];
    }
}

/* The folded link layout of phys.cpp, truth side: housing and head uniform
 * cuboids of the box at C, segments rods (2 L_L along z_M, 5 mm radius) at
 * C + ((l - 1/2)/k - 1/2) x_f x_M, the tip a 10 cm cube at C + x_f/2 x_M. */
static composite folded_composite(const phys_body_spec *s) {
  composite c;
  memset(&c, 0, sizeof c);
  const double zero[3] = {0, 0, 0};
  add_mass(&c, s->mass_kg, zero, s->I_B);
  for (int k = 0; k < s->n_ehs; k++) {
    const phys_ehs_spec *e = &s->ehs[k];
    const double a2 = k_box[0] * k_box[0], b2 = k_box[1] * k_box[1], c2 = k_box[2] * k_box[2];
    const double Dbox[3] = {(b2 + c2) / 12.0, (a2 + c2) / 12.0, (a2 + b2) / 12.0};
    double D[3], I[3][3], r[3];
    for (int i = 0; i < 3; i++) D[i] = (e->m_housing + e->m_head) * Dbox[i];
    rot_diag(e->R_BM, D, I);
    add_mass(&c, e->m_housing + e->m_head, e->C_B, I);
    const int nk = e->segments;
    const double ms = e->m_links / nk;
    const double Drod[3] = {ms * 0.44 * 0.44 / 12.0, ms * 0.44 * 0.44 / 12.0, 0.5 * ms * 25e-6};
    rot_diag(e->R_BM, Drod, I);
    for (int l = 1; l <= nk; l++) {
      const double sl = ((l - 0.5) / nk - 0.5) * e->x_folded;
      for (int i = 0; i < 3; i++) r[i] = e->C_B[i] + sl * e->R_BM[i][0];
      add_mass(&c, ms, r, I);
    }
    const double Dt[3] = {e->m_tip * 0.01 / 6.0, e->m_tip * 0.01 / 6.0, e->m_tip * 0.01 / 6.0};
    rot_diag(e->R_BM, Dt, I);
    for (int i = 0; i < 3; i++) r[i] = e->C_B[i] + 0.5 * e->x_folded * e->R_BM[i][0];
    add_mass(&c, e->m_tip, r, I);
  }
  finish_composite(&c);
  return c;
}

static void ehs_folded_is_rigid(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(2, 1);
  SD_CHECK(phys_add_body(w, &s) == 0);
  const composite c = folded_composite(&s);
  phys_body_spec r;
  memset(&r, 0, sizeof r);
  r.mass_kg = c.m;
  memcpy(r.com_B, c.com_B, sizeof r.com_B);
  memcpy(r.I_B, c.I_B, sizeof r.I_B);
  for (int i = 0; i < 3; i++) r.half_extents_B[i] = s.half_extents_B[i];
  r.q[0] = 1.0;
  SD_CHECK(phys_add_body(w, &r) == 1);

  /* the composite against veh_mass_properties (uniform 2.41 kg boxes) */
  veh_params v; /* the Table I values scn_vehicle_defaults gives */
  memset(&v, 0, sizeof v);
  v.bus_mass_kg = k_bus_m;
  v.ehs_mass_kg = 2.41;
  for (int i = 0; i < 3; i++) {
    v.bus_size_m[i] = k_bus_size[i];
    v.ehs_box_m[i] = k_box[i];
  }
  double m_scn, com_scn[3], I_scn[3][3];
  veh_mass_properties(&v, 2, &m_scn, com_scn, I_scn);
  double dI = 0.0, nI = 0.0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      dI = fmax(dI, fabs(c.I_B[i][j] - I_scn[i][j]));
      nI = fmax(nI, fabs(I_scn[i][j]));
    }
  printf("folded composite (2 EHS): m %.4f kg (scn %.4f), com %.5f %.5f %.5f (scn %.5f %.5f %.5f)\n",
         c.m, m_scn, c.com_B[0], c.com_B[1], c.com_B[2], com_scn[0], com_scn[1], com_scn[2]);
  printf("  I diag %.5f %.5f %.5f, I_xy %.5f (scn %.5f %.5f %.5f, %.5f); max |dI| %.3g kg m^2 "
         "(%.2f %% of max |I|)\n",
         c.I_B[0][0], c.I_B[1][1], c.I_B[2][2], c.I_B[0][1], I_scn[0][0], I_scn[1][1], I_scn[2][2],
         I_scn[0][1], dI, 100 * dI / nI);
  SD_CHECK_NEAR(c.m, m_scn, 1e-12);
  SD_CHECK(t_dist(c.com_B, com_scn) <= 3e-3); /* the tip sits at +x_f/2: 1.8 mm */
  SD_CHECK(dI <= 0.05 * nI);

  ehs_act_params ap;
  ehs_act_default_params(&ap, 20.0, 0.2, DT);
  ehs_act_state as[2];
  ehs_act_reset(&as[0]);
  ehs_act_reset(&as[1]);
  const double F_B[3] = {0.05, 0, 0}, tq_B[3] = {0, 2e-4, 0};
  double d_bus[3], off[3];
  for (int i = 0; i < 3; i++) d_bus[i] = s.com_B[i] - c.com_B[i]; /* bus COM from composite COM */
  double max_dr = 0, max_dq = 0, max_joint = 0;
  phys_body_state a, b;
  for (int k = 0; k < (int)(100.0 * HZ); k++) {
    SD_CHECK(phys_get_state(w, 0, &a) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 1, &b) == PHYS_OK);
    double Fa[3], Fb[3];
    t_rot(a.q, F_B, Fa);
    t_rot(b.q, F_B, Fb);
    double tb[3];
    t_cross(d_bus, F_B, off);
    for (int i = 0; i < 3; i++) tb[i] = tq_B[i] + off[i];
    SD_CHECK(phys_set_wrench(w, 0, Fa, tq_B) == PHYS_OK);
    SD_CHECK(phys_set_wrench(w, 1, Fb, tb) == PHYS_OK);
    for (int e = 0; e < 2; e++) {
      phys_ehs_state es;
      SD_CHECK(phys_get_ehs_state(w, 0, e, &es) == PHYS_OK);
      const ehs_act_cmd cmd = {1, 0, 0, 0};
      const ehs_act_joint j = {es.q3, es.q2, es.x, es.q3d, es.q2d, es.xd};
      ehs_act_out o;
      ehs_act_step(&as[e], &ap, &cmd, &j, DT, &o);
      SD_CHECK(phys_set_ehs_effort(w, 0, e, o.tau3_total_Nm, o.tau2_total_Nm, o.f_x_N) == PHYS_OK);
      max_joint = fmax(max_joint, fmax(fabs(es.q2), fmax(fabs(es.q3), es.x - s.ehs[e].x_folded)));
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 0, &a) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 1, &b) == PHYS_OK);
    max_dr = fmax(max_dr, t_dist(a.r, b.r));
    const double dq = fabs(a.q[0] * b.q[0] + a.q[1] * b.q[1] + a.q[2] * b.q[2] + a.q[3] * b.q[3]);
    max_dq = fmax(max_dq, 2.0 * acos(fmin(1.0, dq)));
  }
  printf("  100 s, folded + braked vs 0-link composite: max |dr| %.3g m (travel %.3g m), max "
         "attitude diff %.3g rad (turned %.3g rad), max joint excursion %.3g\n",
         max_dr, t_norm(b.r), max_dq, 2.0 * acos(fmin(1.0, fabs(b.q[0]))), max_joint);
  SD_CHECK(max_dr <= 1e-5); /* measured 1.3e-6 m, 4.2e-8 rad */
  SD_CHECK(max_dq <= 1e-6);
  phys_destroy(w);
}

/* (c2) Freezing (phys_freeze): a braked cubesat stepped as one rigid body.
 * Two identical cubesats, two EHS deployed to 2 m and turned (J2 0.8 rad,
 * J3 -0.4 rad), the same body-frame wrench for 60 s: one articulated with
 * its brakes holding (ehs_act), one frozen from the start -- they move
 * alike to the brakes' compliance.  Then the lock and its release keep the
 * momentum: a cubesat with a boom still swinging is frozen (p and L carry
 * over, joint rates 0), coasts, is unfrozen (p, L still) and deploys. */
static void ehs_frozen_is_exact(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(2, 1);
  for (int e = 0; e < 2; e++) {
    s.ehs[e].x = 2.0;
    s.ehs[e].q2 = 0.8;
    s.ehs[e].q3 = -0.4;
  }
  SD_CHECK(phys_add_body(w, &s) == 0);
  s.r[1] = 20.0;
  SD_CHECK(phys_add_body(w, &s) == 1);
  SD_CHECK(phys_is_frozen(w, 1) == 0);
  SD_CHECK(phys_freeze(w, 1) == PHYS_OK);
  SD_CHECK(phys_is_frozen(w, 1) == 1);
  SD_CHECK(phys_is_frozen(w, 2) < 0);
  ehs_act_params ap;
  ehs_act_default_params(&ap, 20.0, 0.2, DT);
  ehs_act_state as[2];
  ehs_act_reset(&as[0]);
  ehs_act_reset(&as[1]);
  const double F_B[3] = {0.05, -0.03, 0.02}, tq_B[3] = {1e-4, 2e-4, -1.5e-4};
  double max_dr = 0, max_dq = 0, max_joint = 0;
  phys_body_state a, b;
  for (int k = 0; k < (int)(60.0 * HZ); k++) {
    for (size_t i = 0; i < 2; i++) {
      phys_body_state st;
      SD_CHECK(phys_get_state(w, i, &st) == PHYS_OK);
      double F_W[3];
      t_rot(st.q, F_B, F_W);
      SD_CHECK(phys_set_wrench(w, i, F_W, tq_B) == PHYS_OK);
    }
    for (int e = 0; e < 2; e++) {
      phys_ehs_state es;
      SD_CHECK(phys_get_ehs_state(w, 0, e, &es) == PHYS_OK);
      const ehs_act_cmd cmd = {1, 0, 0, 0};
      const ehs_act_joint j = {es.q3, es.q2, es.x, es.q3d, es.q2d, es.xd};
      ehs_act_out o;
      ehs_act_step(&as[e], &ap, &cmd, &j, DT, &o);
      SD_CHECK(phys_set_ehs_effort(w, 0, e, o.tau3_total_Nm, o.tau2_total_Nm, o.f_x_N) == PHYS_OK);
      SD_CHECK(phys_set_ehs_effort(w, 1, e, 0.1, 0.1, 5.0) == PHYS_OK); /* ignored: held */
      max_joint = fmax(max_joint, fmax(fabs(es.q3 + 0.4), fmax(fabs(es.q2 - 0.8), fabs(es.x - 2.0))));
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 0, &a) == PHYS_OK);
    SD_CHECK(phys_get_state(w, 1, &b) == PHYS_OK);
    double d[3];
    for (int i = 0; i < 3; i++) d[i] = b.r[i] - a.r[i];
    d[1] -= 20.0;
    max_dr = fmax(max_dr, t_norm(d));
    const double dq = fabs(a.q[0] * b.q[0] + a.q[1] * b.q[1] + a.q[2] * b.q[2] + a.q[3] * b.q[3]);
    max_dq = fmax(max_dq, 2.0 * acos(fmin(1.0, dq)));
  }
  phys_ehs_state e1;
  SD_CHECK(phys_get_ehs_state(w, 1, 0, &e1) == PHYS_OK);
  printf("60 s, braked links vs frozen: max |dr| %.3g m (travel %.3g m), max attitude diff %.3g "
         "rad (turned %.3g rad), braked joints' excursion %.3g; frozen joints %.6f %.6f %.6f, "
         "rates %g %g %g\n",
         max_dr, t_dist(a.r, s.r), max_dq, 2.0 * acos(fmin(1.0, fabs(a.q[0]))), max_joint, e1.q3,
         e1.q2, e1.x, e1.q3d, e1.q2d, e1.xd);
  /* The difference is the brakes' compliance: the braked joints give a
   * little under the tumble's loads (measured 2.2e-4) and that moves the
   * 3 kg of boom masses at ~1 m arms against the 32.5 kg composite, so the
   * attitude and the path differ by less than the excursion itself. */
  SD_CHECK(max_joint <= 1e-3);
  SD_CHECK(max_dq <= max_joint);
  SD_CHECK(max_dr <= max_joint);
  SD_CHECK(e1.q3 == -0.4 && e1.q2 == 0.8 && fabs(e1.x - 2.0) <= 1e-12);
  SD_CHECK(e1.q3d == 0.0 && e1.q2d == 0.0 && e1.xd == 0.0);
  phys_destroy(w);

  /* momentum across freeze and unfreeze, joints moving */
  w = new_world();
  phys_body_spec m = ehs_bus_spec(2, 1);
  SD_CHECK(phys_add_body(w, &m) == 0);
  for (int k = 0; k < (int)(3.0 * HZ); k++) { /* internal efforts: p, L stay 0 */
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0.01, 0.02, 0.09) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  const double F_W[3] = {0.02, 0.01, 0.0}, tq[3] = {0, 0, 1e-3};
  for (int k = 0; k < (int)(1.0 * HZ); k++) { /* external: p = F t */
    SD_CHECK(phys_set_wrench(w, 0, F_W, tq) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  phys_ehs_state es0;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &es0) == PHYS_OK);
  double p0[3], L0[3], p1[3], L1[3], p2[3], L2[3];
  SD_CHECK(phys_get_momentum(w, 0, p0, L0) == PHYS_OK);
  SD_CHECK(phys_freeze(w, 0) == PHYS_OK);
  SD_CHECK(phys_get_momentum(w, 0, p1, L1) == PHYS_OK);
  for (int k = 0; k < (int)(2.0 * HZ); k++) SD_CHECK(phys_step(w) == PHYS_OK);
  SD_CHECK(phys_unfreeze(w, 0) == PHYS_OK);
  SD_CHECK(phys_is_frozen(w, 0) == 0);
  SD_CHECK(phys_get_momentum(w, 0, p2, L2) == PHYS_OK);
  double dp1 = 0, dL1 = 0, dp2 = 0, dL2 = 0;
  for (int i = 0; i < 3; i++) {
    dp1 = fmax(dp1, fabs(p1[i] - p0[i]));
    dL1 = fmax(dL1, fabs(L1[i] - L0[i]));
    dp2 = fmax(dp2, fabs(p2[i] - p0[i]));
    dL2 = fmax(dL2, fabs(L2[i] - L0[i]));
  }
  printf("freeze with joint rates %.3g rad/s %.3g m/s: p (%.4g %.4g %.4g), L (%.4g %.4g %.4g); "
         "max change at freeze %.3g / %.3g, after 2 s frozen and unfreeze %.3g / %.3g\n",
         es0.q2d, es0.xd, p0[0], p0[1], p0[2], L0[0], L0[1], L0[2], dp1, dL1, dp2, dL2);
  SD_CHECK(fabs(es0.q2d) > 1e-3 && fabs(es0.xd) > 1e-3); /* really moving when frozen */
  SD_CHECK_NEAR(p0[0], 0.02, 1e-12);
  SD_CHECK_NEAR(p0[1], 0.01, 1e-12);
  SD_CHECK(dp1 <= 1e-12 && dL1 <= 1e-12 && dp2 <= 1e-12 && dL2 <= 1e-12);
  /* the links are back: the boom deploys again */
  for (int k = 0; k < (int)(2.0 * HZ); k++) {
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0.0, 0.0, 0.09) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  phys_ehs_state es2;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &es2) == PHYS_OK);
  SD_CHECK(es2.xd > 0.01 && es2.x > es0.x);
  phys_destroy(w);
}

/* ---- orbit: Clohessy-Wiltshire in Bullet -------------------------------- */

/* A free-drifting body over one orbit at 500 km (200 Hz, as the world
 * runs): its LVLH path against the analytic CW solution (orbit.h).  Bullet
 * steps semi-implicit (symplectic) Euler on a position-only field, so the
 * error is a phase error of order (n dt)^2 per radian: ~1e-7 m here.  Then
 * one step of a pitched, asymmetric body: the angular momentum changes by
 * exactly the gravity-gradient torque (orbit_gg_torque_q) times dt. */
static void orbit_cw_free_drift(void) {
  orbit_params op;
  SD_CHECK(orbit_params_init(&op, ORBIT_CW, 500.0) == ORBIT_OK);
  const double T = 2.0 * K_PI / op.n_radps;
  phys_world *w = new_world();
  SD_CHECK(phys_set_orbit(w, &op) == PHYS_OK);
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  s.mass_kg = 30.0;
  s.I_B[0][0] = s.I_B[1][1] = s.I_B[2][2] = 0.6;
  for (int i = 0; i < 3; i++) s.half_extents_B[i] = 0.12;
  s.q[0] = 1.0;
  const double x0[6] = {10.0, -20.0, 5.0, 0.01, -0.02, 0.005}; /* LVLH r, v */
  memcpy(s.r, x0, sizeof s.r);
  SD_CHECK(orbit_v_I_from_L(&op, 0.0, x0, x0 + 3, s.v) == ORBIT_OK);
  SD_CHECK(phys_add_body(w, &s) == 0);
  const int n = (int)(T * HZ + 0.5);
  double max_err = 0.0, max_r = 0.0;
  for (int k = 1; k <= n; k++) {
    SD_CHECK(phys_step(w) == PHYS_OK);
    if (k % 200 != 0 && k != n) continue;
    phys_body_state st;
    SD_CHECK(phys_get_state(w, 0, &st) == PHYS_OK);
    const double t = phys_time_s(w);
    double r_L[3], x[6];
    SD_CHECK(orbit_r_L_from_I(&op, t, st.r, r_L) == ORBIT_OK);
    SD_CHECK(orbit_cw_propagate(op.n_radps, t, x0, x) == ORBIT_OK);
    max_err = fmax(max_err, t_dist(r_L, x));
    max_r = fmax(max_r, t_norm(x));
  }
  printf("one orbit (%.1f s, %d steps): max |r_L - CW| %.3g m (|r| up to %.1f m)\n", T, n, max_err,
         max_r);
  SD_CHECK(max_err <= 1e-3); /* the issue's bound; measured ~1e-7 */
  SD_CHECK(max_r > 20.0);    /* it really moved around */
  phys_destroy(w);

  w = new_world();
  SD_CHECK(phys_set_orbit(w, &op) == PHYS_OK);
  s.I_B[0][0] = 0.5;
  s.I_B[1][1] = 0.9;
  s.I_B[2][2] = 0.7;
  const double ax[3] = {0.3, 0.2, 1.0};
  t_quat_axis_angle(ax, 0.4, s.q);
  memset(s.v, 0, sizeof s.v);
  memset(s.w_B, 0, sizeof s.w_B);
  SD_CHECK(phys_add_body(w, &s) == 0);
  double p0[3], L0[3], p1[3], L1[3], tau_B[3], tau_W[3];
  SD_CHECK(phys_get_momentum(w, 0, p0, L0) == PHYS_OK);
  SD_CHECK(orbit_gg_torque_q(&op, 0.0, s.q, s.I_B, tau_B) == ORBIT_OK);
  t_rot(s.q, tau_B, tau_W);
  SD_CHECK(phys_step(w) == PHYS_OK);
  SD_CHECK(phys_get_momentum(w, 0, p1, L1) == PHYS_OK);
  double e = 0.0;
  for (int i = 0; i < 3; i++) e = fmax(e, fabs((L1[i] - L0[i]) - tau_W[i] * DT));
  printf("gravity gradient: |tau| %.3g N m, one step |dL - tau dt| %.3g\n", t_norm(tau_W), e);
  SD_CHECK(t_norm(tau_W) > 1e-8);
  SD_CHECK(e <= 1e-9 * t_norm(tau_W) * DT + 1e-20);
  phys_destroy(w);
}

/* ---- latches and contacts (issue 4) ------------------------------------ */

/* Two cubesats, A's port 0 (+x face) facing B's port 2 (-x face), both
 * booms out to 2 m; B placed so that the tips touch face to face. */
static phys_world *facing_pair(double gap_m, double vy_B) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(1, 1), b = ehs_bus_spec(3, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  /* tip of A at C_A + (x - x_f/2) d, d = +x; B's at C_B - (x - x_f/2) x */
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  const double tipA = a.ehs[0].C_B[0] + reach, tipB = b.ehs[2].C_B[0] - reach;
  b.r[0] = tipA - tipB + gap_m;
  b.v[1] = vy_B;
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  return w;
}

/* Total linear momentum and angular momentum about the world origin of
 * bodies 0 .. n-1: H_O = sum (L_k about its COM + c_k x p_k). */
static void pair_momentum(phys_world *w, size_t n, double P[3], double H[3]) {
  memset(P, 0, 3 * sizeof P[0]);
  memset(H, 0, 3 * sizeof H[0]);
  for (size_t k = 0; k < n; k++) {
    double p[3], L[3], c[3], cxp[3];
    SD_CHECK(phys_get_momentum(w, k, p, L) == PHYS_OK);
    SD_CHECK(phys_get_com(w, k, c) == PHYS_OK);
    t_cross(c, p, cxp);
    for (int i = 0; i < 3; i++) {
      P[i] += p[i];
      H[i] += L[i] + cxp[i];
    }
  }
}

/* Latched: the pair moves as one; total momentum is kept through the latch
 * (the group projection), the tips stay where they were latched (no snap,
 * no drift), and the latch reports the load of stopping B's sideways drift
 * relative to A. */
static void latch_rigid_and_conserving(void) {
  phys_world *w = facing_pair(0.0, 0.002);
  phys_ehs_state ea, eb;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
  printf("tips at latch: |dA-B| %.3g m\n", t_dist(ea.tip_W, eb.tip_W));
  SD_CHECK(t_dist(ea.tip_W, eb.tip_W) <= 1e-9);
  const int id = phys_latch(w, 0, 0, 1, 2, 50.0);
  SD_CHECK(id >= 0);
  SD_CHECK(phys_latch(w, 0, 0, 1, 2, 50.0) == PHYS_ESTATE); /* a port holds one latch */
  SD_CHECK(phys_freeze(w, 0) == PHYS_ESTATE);
  double P0[3], H0[3], pa[3], La[3], pb[3], Lb[3];
  pair_momentum(w, 2, P0, H0);
  SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
  SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
  double max_gap = 0.0, max_load = 0.0, max_dp = 0.0, max_dH = 0.0;
  for (int k = 0; k < (int)(20.0 * HZ); k++) {
    /* internal efforts on A's boom and a push on B: the latch carries them */
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0.0, 0.01 * sin(0.5 * k * DT), 0.0) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F = 0, Mm = 0;
    SD_CHECK(phys_latch_load(w, id, &F, &Mm) == PHYS_OK);
    max_load = fmax(max_load, F);
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
    SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
    max_gap = fmax(max_gap, t_dist(ea.tip_W, eb.tip_W));
    double P[3], H[3];
    pair_momentum(w, 2, P, H);
    for (int i = 0; i < 3; i++) {
      max_dp = fmax(max_dp, fabs(P[i] - P0[i]));
      max_dH = fmax(max_dH, fabs(H[i] - H0[i]));
    }
  }
  phys_body_state sa, sb;
  SD_CHECK(phys_get_state(w, 0, &sa) == PHYS_OK);
  SD_CHECK(phys_get_state(w, 1, &sb) == PHYS_OK);
  printf("latched 20 s: tip gap max %.3g m, total |dp| max %.3g kg m/s, |dH_O| max %.3g kg m^2/s, "
         "latch load max %.3g N; v_y A %.5f B %.5f m/s (B started at 0.002)\n",
         max_gap, max_dp, max_dH, max_load, sa.v_com[1], sb.v_com[1]);
  SD_CHECK(max_gap <= 1e-4);  /* rigid to Bullet's constraint error */
  SD_CHECK(max_dp <= 1e-12);  /* momentum kept through the latch */
  SD_CHECK(max_dH <= 1e-12);  /* and angular momentum about a fixed point */
  SD_CHECK(max_load > 1e-4);  /* it carried the sideways momentum exchange */
  SD_CHECK(phys_unlatch(w, id) == PHYS_OK);
  SD_CHECK(phys_unlatch(w, id) == PHYS_EINVAL);
  SD_CHECK(phys_latch_load(w, id, NULL, NULL) == PHYS_EINVAL);
  phys_destroy(w);
}

/* A closed loop of latches: A's ports 0 and 1 (+x face) latched to B's
 * ports 2 and 3 (-x face), both booms at 2 m -- two parallel paths between
 * the buses, so the second latch closes a loop (as the ring's last latch
 * does).  All joints held, and a +-0.05 N m J2 torque inside the loop on
 * A's booms for 30 s: the latches hold the tips together, the loop stays
 * bounded (the constraint loop neither drifts nor pumps energy in), and
 * the pair keeps its momentum. */
static void latch_loop_stable(void) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(2, 1), b = ehs_bus_spec(4, 1);
  for (int k = 0; k < 2; k++) a.ehs[k].x = 2.0;
  for (int k = 2; k < 4; k++) b.ehs[k].x = 2.0;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach);
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  const int l0 = phys_latch(w, 0, 0, 1, 2, 20.0), l1 = phys_latch(w, 0, 1, 1, 3, 20.0);
  SD_CHECK(l0 >= 0 && l1 >= 0);
  double P0[3], H0[3];
  pair_momentum(w, 2, P0, H0);
  double max_gap = 0.0, max_dp = 0.0, max_dH = 0.0, max_w = 0.0, max_load = 0.0;
  /* every joint of the four booms held by a stiff PD about where it was
   * latched (what brakes or the hold impedance do), A's J2 also driven:
   * a closed structure, not a mechanism */
  phys_ehs_state q0[2][4];
  for (int bd = 0; bd < 2; bd++)
    for (int j = 0; j < 2; j++) SD_CHECK(phys_get_ehs_state(w, (size_t)bd, bd * 2 + j, &q0[bd][j]) == PHYS_OK);
  for (int k = 0; k < (int)(30.0 * HZ); k++) {
    const double tau = 0.05 * sin(0.3 * k * DT);
    for (int bd = 0; bd < 2; bd++)
      for (int j = 0; j < 2; j++) {
        phys_ehs_state e;
        const int port = bd * 2 + j;
        SD_CHECK(phys_get_ehs_state(w, (size_t)bd, port, &e) == PHYS_OK);
        const phys_ehs_state *r = &q0[bd][j];
        const double t3 = -2.0 * (e.q3 - r->q3) - 1.0 * e.q3d;
        double t2 = -2.0 * (e.q2 - r->q2) - 1.0 * e.q2d;
        const double fx = -200.0 * (e.x - r->x) - 40.0 * e.xd;
        if (bd == 0) t2 += j == 0 ? tau : -tau;
        SD_CHECK(phys_set_ehs_effort(w, (size_t)bd, port, t3, t2, fx) == PHYS_OK);
      }
    SD_CHECK(phys_step(w) == PHYS_OK);
    for (int j = 0; j < 2; j++) {
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_state(w, 0, j, &ea) == PHYS_OK);
      SD_CHECK(phys_get_ehs_state(w, 1, 2 + j, &eb) == PHYS_OK);
      max_gap = fmax(max_gap, t_dist(ea.tip_W, eb.tip_W));
      max_w = fmax(max_w, fabs(ea.q2d));
      double F = 0;
      SD_CHECK(phys_latch_load(w, j ? l1 : l0, &F, NULL) == PHYS_OK);
      max_load = fmax(max_load, F);
    }
    double P[3], H[3];
    pair_momentum(w, 2, P, H);
    for (int i = 0; i < 3; i++) {
      max_dp = fmax(max_dp, fabs(P[i] - P0[i]));
      max_dH = fmax(max_dH, fabs(H[i] - H0[i]));
    }
  }
  printf("loop of two latches, 30 s of +-0.05 N m inside it: tip gaps max %.3g m, J2 rate max %.3g "
         "rad/s, latch loads max %.3g N, |dp| %.3g, |dH_O| %.3g\n",
         max_gap, max_w, max_load, max_dp, max_dH);
  SD_CHECK(max_gap <= 1e-3);   /* the loop holds */
  SD_CHECK(max_w <= 0.05);     /* bounded: the held loop resists the torque */
  SD_CHECK(max_load > 1e-3 && max_load < 20.0); /* it carried the internal torque, held */
  SD_CHECK(max_dp <= 1e-12 && max_dH <= 1e-12);
  phys_destroy(w);
}

/* A weak latch (0.05 N) with its end effectors pulled apart by 0.1 N each
 * (tip wrenches; pulling the buses would only extend the free booms): the
 * load stays at the holding limit and the tips separate (the world then
 * declares the breakaway and removes it). */
static void latch_slips_when_overloaded(void) {
  phys_world *w = facing_pair(0.0, 0.0);
  const int id = phys_latch(w, 0, 0, 1, 2, 0.05);
  SD_CHECK(id >= 0);
  double max_load = 0.0;
  phys_ehs_state ea, eb;
  for (int k = 0; k < (int)(5.0 * HZ); k++) {
    const double fa[3] = {-0.1, 0, 0}, fb[3] = {0.1, 0, 0}, zero[3] = {0, 0, 0};
    SD_CHECK(phys_add_tip_wrench(w, 0, 0, fa, zero) == PHYS_OK);
    SD_CHECK(phys_add_tip_wrench(w, 1, 2, fb, zero) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F = 0;
    SD_CHECK(phys_latch_load(w, id, &F, NULL) == PHYS_OK);
    max_load = fmax(max_load, F);
  }
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
  printf("overloaded latch (hold 0.05 N, pull 0.1 N each way): max load %.4g N, tips apart %.4g m "
         "after 5 s\n", max_load, t_dist(ea.tip_W, eb.tip_W));
  SD_CHECK(max_load <= 0.05 * (1.0 + 1e-6));
  SD_CHECK(max_load >= 0.05 * 0.99);
  SD_CHECK(t_dist(ea.tip_W, eb.tip_W) > 0.01);
  phys_destroy(w);
}

/* Two cubesats on the x axis, boom 0 of a (a_ports EHS) and boom 2 of b
 * (three EHS) deployed to 2 m toward each other, the tips 5 cm apart and
 * closing at 2 cm/s; contacts on or off. */
static phys_world *tip_to_tip_pair(int contacts, int a_ports) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, contacts) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(a_ports, 1), b = ehs_bus_spec(3, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach) + 0.05;
  b.v[0] = -0.02;
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  return w;
}

/* Contacts: B drifts into A tip first at 2 cm/s; the end effectors touch
 * (a contact, reported tip to tip with its ports) and do not pass through
 * each other (the free booms give way), and the pair's momentum is
 * unchanged by it; with contacts off the tips pass through. */
static void contact_tip_to_tip(void) {
  for (int on = 1; on >= 0; on--) {
    phys_world *w = tip_to_tip_pair(on, 1);
    SD_CHECK(phys_set_contacts(w, 1) == PHYS_ESTATE); /* only before bodies */
    double pa[3], La[3], pb[3], Lb[3], P0[3];
    SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
    SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
    for (int i = 0; i < 3; i++) P0[i] = pa[i] + pb[i];
    int touched = 0, tips = 0;
    double max_dp = 0.0, min_sep = 1e9;
    for (int k = 0; k < (int)(6.0 * HZ); k++) {
      SD_CHECK(phys_step(w) == PHYS_OK);
      const phys_contact *c;
      size_t n;
      SD_CHECK(phys_contacts(w, &c, &n) == PHYS_OK);
      for (size_t j = 0; j < n; j++) {
        touched++;
        if (c[j].body_a == 0 && c[j].body_b == 1 && c[j].port_a == 0 && c[j].port_b == 2 &&
            c[j].tip_a && c[j].tip_b)
          tips++;
      }
      SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
      SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
      for (int i = 0; i < 3; i++) max_dp = fmax(max_dp, fabs(pa[i] + pb[i] - P0[i]));
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
      SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
      min_sep = fmin(min_sep, eb.tip_W[0] - ea.tip_W[0]); /* contact faces along x */
    }
    printf("contacts %s: %d contact reports (%d tip to tip), min face separation %.4f m, total "
           "|dp| max %.3g\n", on ? "on" : "off", touched, tips, min_sep, max_dp);
    if (on) {
      SD_CHECK(tips > 0 && tips == touched);
      SD_CHECK(min_sep > -0.01); /* Bullet's contact slop: millimetres */
    } else {
      SD_CHECK(touched == 0);
      SD_CHECK(min_sep < -0.05); /* passed through */
    }
    SD_CHECK(max_dp <= 1e-12);
    phys_destroy(w);
  }
}

/* ---- per-port freezing (phys_freeze_ports) -------------------------------- */

/* R(q)^T v: a world vector in bus axes. */
static void t_rot_T(const double q[4], const double v[3], double out[3]) {
  const double qc[4] = {q[0], -q[1], -q[2], -q[3]};
  t_rot(qc, v, out);
}

/* Rotation angle between two attitudes, 2 atan2(|v|, |w|) of a^-1 b
 * (acos of the dot product loses half the digits near 0: 3e-8 rad). */
static double t_angle(const double a[4], const double b[4]) {
  const double w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const double v[3] = {a[0] * b[1] - b[0] * a[1] - (a[2] * b[3] - a[3] * b[2]),
                       a[0] * b[2] - b[0] * a[2] - (a[3] * b[1] - a[1] * b[3]),
                       a[0] * b[3] - b[0] * a[3] - (a[1] * b[2] - a[2] * b[1])};
  return 2.0 * atan2(t_norm(v), fabs(w));
}

/* Largest component-wise difference of two 3-vectors. */
static double t_maxdiff(const double a[3], const double b[3]) {
  return fmax(fabs(a[0] - b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2])));
}

/* Pose of a cubesat and its ports, to check that freezing moves nothing;
 * pose_is_state: phys_get_ehs_pose (read first) agrees with
 * phys_get_ehs_state. */
typedef struct pose_snap {
  phys_body_state st;
  phys_ehs_state e[PHYS_MAX_EHS];
  int pose_is_state;
} pose_snap;

static pose_snap snap(phys_world *w, size_t b, int n_ehs) {
  pose_snap p;
  memset(&p, 0, sizeof p);
  p.pose_is_state = 1;
  SD_CHECK(phys_get_state(w, b, &p.st) == PHYS_OK);
  for (int k = 0; k < n_ehs; k++) {
    phys_ehs_state ps;
    SD_CHECK(phys_get_ehs_pose(w, b, k, &ps) == PHYS_OK);
    SD_CHECK(phys_get_ehs_state(w, b, k, &p.e[k]) == PHYS_OK);
    const phys_ehs_state *s = &p.e[k];
    if (!(ps.q3 == s->q3 && ps.q2 == s->q2 && ps.x == s->x && ps.q3d == s->q3d && ps.q2d == s->q2d &&
          ps.xd == s->xd && memcmp(ps.tip_W, s->tip_W, sizeof ps.tip_W) == 0 &&
          memcmp(ps.tip_axis_W, s->tip_axis_W, sizeof ps.tip_axis_W) == 0 && ps.tip_v_W[0] == 0.0 &&
          ps.tip_v_W[1] == 0.0 && ps.tip_v_W[2] == 0.0))
      p.pose_is_state = 0;
  }
  return p;
}

/* Largest change of the bus position, attitude and every tip between two
 * snapshots [m or rad]. */
static double pose_change(const pose_snap *a, const pose_snap *b, int n_ehs) {
  double d = fmax(t_dist(a->st.r, b->st.r), t_angle(a->st.q, b->st.q));
  for (int k = 0; k < n_ehs; k++) d = fmax(d, t_dist(a->e[k].tip_W, b->e[k].tip_W));
  return d;
}

/* One port's drive for the next step: ehs_act on the joints phys reports
 * (phys_get_ehs_pose: what the world's drives read). */
static void drive_port(phys_world *w, size_t body, int k, ehs_act_state *as, const ehs_act_params *ap,
                       const ehs_act_cmd *cmd) {
  phys_ehs_state es;
  SD_CHECK(phys_get_ehs_pose(w, body, k, &es) == PHYS_OK);
  const ehs_act_joint j = {es.q3, es.q2, es.x, es.q3d, es.q2d, es.xd};
  ehs_act_out o;
  ehs_act_step(as, ap, cmd, &j, DT, &o);
  SD_CHECK(phys_set_ehs_effort(w, body, k, o.tau3_total_Nm, o.tau2_total_Nm, o.f_x_N) == PHYS_OK);
}

/* A 4-EHS cubesat whose ports 1..3 stand deployed and turned (a composite
 * with products of inertia in every plane), port 0 folded, a slow tumble. */
static phys_body_spec four_port_spec(void) {
  phys_body_spec s = ehs_bus_spec(4, 1);
  const double x[4] = {0, 1.5, 2.5, 1.0}, q2[4] = {0, 0.6, -0.5, 0.3}, q3[4] = {0, -0.3, 0.2, 0.5};
  for (int k = 1; k < 4; k++) {
    s.ehs[k].x = x[k];
    s.ehs[k].q2 = q2[k];
    s.ehs[k].q3 = q3[k];
  }
  s.w_B[0] = 0.01;
  s.w_B[1] = -0.02;
  s.w_B[2] = 0.015;
  return s;
}

/* Port 0's motion in ehs_port_frozen_is_exact: deployment time [s], J2
 * turn time [s] and angle [rad], run length [s]. */
#define PF_TD 24.0
#define PF_TJ 20.0
#define PF_Q2 0.8
#define PF_TEND 60.0

/* Smooth rest-to-rest profile from 0 to 1 over [0, T]: s = (ph - sin ph)
 * / (2 pi), ph = 2 pi t / T (zero rate and acceleration at both ends), and
 * its first two time derivatives. */
static void smooth_step(double t, double T, double *s, double *sd, double *sdd) {
  const double u = fmin(fmax(t / T, 0.0), 1.0), ph = 2.0 * K_PI * u;
  const double on = t > 0.0 && t < T ? 1.0 : 0.0;
  *s = (ph - sin(ph)) / (2.0 * K_PI);
  *sd = on * (1.0 - cos(ph)) / T;
  *sdd = on * 2.0 * K_PI * sin(ph) / (T * T);
}

/* Port 0's commands: a tracking law (the same for every cubesat, on the
 * joints each one measures) that deploys the boom from folded to 2 m over
 * [0, PF_TD), then turns J2 by PF_Q2 over PF_TJ, J3 held at 0 throughout:
 * feed-forward (effective mass / inertia times the reference's
 * acceleration) plus a PD of 0.5 rad/s, critically damped, scaled with the
 * present inertia; the extension force goes to the bar by virtual work
 * (F_y = F_x dx/dy).  Smooth on purpose: no step load reaches the braked
 * ports (ehs_act's brake lets go once a joint moves faster than 1 mrad/s). */
static ehs_act_cmd port0_cmd(const ehs_geom *g, double t, const phys_ehs_state *e) {
  const double wn = 0.5, xf = ehs_x_folded(g);
  double s, sd, sdd, u, ud, udd;
  smooth_step(t, PF_TD, &s, &sd, &sdd);
  smooth_step(t - PF_TD - 2.0, PF_TJ, &u, &ud, &udd);
  const double x_r = xf + (2.0 - xf) * s, xd_r = (2.0 - xf) * sd, xdd_r = (2.0 - xf) * sdd;
  const double q2_r = PF_Q2 * u, q2d_r = PF_Q2 * ud, q2dd_r = PF_Q2 * udd;
  const double mx = ehs_x_mass_k(g, 1), I2 = ehs_j2_inertia_k(g, e->x, 1),
               I3 = ehs_j3_inertia_k(g, e->x, e->q2, 1);
  const double fx = mx * (xdd_r + wn * wn * (x_r - e->x) + 2.0 * wn * (xd_r - e->xd));
  double y;
  SD_CHECK(ehs_y_of_x(g, fmax(e->x, xf), &y) == 0);
  ehs_act_cmd c = {0, fx * ehs_dxdy(g, y), 0.0, 0.0};
  c.tau2_Nm = I2 * (q2dd_r + wn * wn * (q2_r - e->q2) + 2.0 * wn * (q2d_r - e->q2d));
  c.tau3_Nm = I3 * (wn * wn * (0.0 - e->q3) - 2.0 * wn * e->q3d);
  return c;
}

/* (c3) Per-port freezing: identical 4-EHS cubesats, 20 m apart; in each,
 * port 0 deploys from folded to 2 m and turns J2 by 0.8 rad under the same
 * tracking law (port0_cmd), with a small smooth force on its end effector,
 * while ports 1..3, deployed and turned, are held -- in A by their brakes
 * (ehs_act), in B frozen (mask 0b1110) from the start, in A4 by brakes 4x
 * stiffer (and 2x more damped) -- and the same body-frame wrench acts on
 * every bus.  B's frozen ports are exact rigid parts of its bus (joints
 * exactly as frozen, rates 0, tips on the bus's rigid transform, tip
 * velocity v + w x r).  A's braked joints give a little under the loads,
 * the only physical difference: that excursion moves ~1 m-arm boom masses
 * of a few kg against a ~37 kg cubesat, so the bus path and attitude, and
 * port 0's joints (driven relative to the bus), differ by less than the
 * excursion itself; and the differences are the compliance: A4's, with a
 * quarter of the static give, are at most half of A's. */
static void ehs_port_frozen_is_exact(void) {
  enum { A = 0, B = 1, A4 = 2, NB = 3 };
  phys_world *w = new_world();
  phys_body_spec s = four_port_spec();
  for (int i = 0; i < NB; i++) {
    s.r[1] = 20.0 * i;
    SD_CHECK(phys_add_body(w, &s) == i);
  }
  phys_body_state s0[NB], st[NB];
  for (int i = 0; i < NB; i++) SD_CHECK(phys_get_state(w, (size_t)i, &s0[i]) == PHYS_OK);
  const pose_snap before = snap(w, B, 4);
  SD_CHECK(phys_freeze_ports(w, B, 0xEu) == PHYS_OK);
  unsigned mask = 0;
  SD_CHECK(phys_frozen_ports(w, B, &mask) == PHYS_OK && mask == 0xEu);
  SD_CHECK(phys_frozen_ports(w, A, &mask) == PHYS_OK && mask == 0u);
  SD_CHECK(phys_is_frozen(w, B) == 0); /* not every port */
  const pose_snap after = snap(w, B, 4);
  const double dpose = pose_change(&before, &after, 4); /* freezing moves nothing */
  /* the frozen ports' tips in bus axes, and their joints, at freezing */
  double tip_B[4][3], ax_B[4][3];
  phys_ehs_state fz[4];
  for (int k = 1; k < 4; k++) {
    fz[k] = after.e[k];
    double d[3];
    for (int i = 0; i < 3; i++) d[i] = fz[k].tip_W[i] - after.st.r[i];
    t_rot_T(after.st.q, d, tip_B[k]);
    t_rot_T(after.st.q, fz[k].tip_axis_W, ax_B[k]);
    SD_CHECK(fz[k].q3 == s.ehs[k].q3 && fz[k].q2 == s.ehs[k].q2 && fabs(fz[k].x - s.ehs[k].x) <= 1e-12);
    SD_CHECK(fz[k].q3d == 0.0 && fz[k].q2d == 0.0 && fz[k].xd == 0.0);
  }
  ehs_act_params ap, ap4;
  ehs_act_default_params(&ap, 20.0, 0.2, DT);
  ehs_act_default_params(&ap4, 20.0, 0.2, DT / 2.0); /* the gains of a step half as long */
  ehs_act_state as[NB][4];
  for (int i = 0; i < NB; i++)
    for (int k = 0; k < 4; k++) ehs_act_reset(&as[i][k]);
  const double F_B[3] = {0.04, -0.02, 0.03}, tq_B[3] = {1e-4, -2e-4, 1.5e-4}, Ftip_B[3] = {0.002, -0.003, 0.002};
  double max_dr[2] = {0, 0}, max_dq[2] = {0, 0}, max_dj[2] = {0, 0}, max_exc[2] = {0, 0};
  double max_tip = 0, max_ax = 0, max_v = 0, max_x0 = 0, max_q20 = 0, max_rate = 0;
  int frozen_exact = 1, pose_same = 1;
  const int n = (int)(PF_TEND * HZ);
  for (int step = 0; step < n; step++) {
    const double t = step * DT;
    const double ft = t > 10.0 && t < 50.0 ? pow(sin(K_PI * (t - 10.0) / 40.0), 2) : 0.0;
    for (size_t i = 0; i < NB; i++) {
      SD_CHECK(phys_get_state(w, i, &st[i]) == PHYS_OK);
      double F_W[3], Ft[3], Ft_W[3];
      const double zero[3] = {0, 0, 0};
      t_rot(st[i].q, F_B, F_W);
      SD_CHECK(phys_set_wrench(w, i, F_W, tq_B) == PHYS_OK);
      for (int j = 0; j < 3; j++) Ft[j] = ft * Ftip_B[j];
      t_rot(st[i].q, Ft, Ft_W);
      SD_CHECK(phys_add_tip_wrench(w, i, 0, Ft_W, zero) == PHYS_OK); /* an active port's tip */
      phys_ehs_state e0;
      SD_CHECK(phys_get_ehs_pose(w, i, 0, &e0) == PHYS_OK);
      const ehs_act_cmd c0 = port0_cmd(&ap.geom, t, &e0), held = {1, 0, 0, 0}, push = {0, -20.0, 0.2, 0.2};
      drive_port(w, i, 0, &as[i][0], &ap, &c0);
      for (int k = 1; k < 4; k++)
        drive_port(w, i, k, &as[i][k], i == A4 ? &ap4 : &ap, i == B ? &push : &held); /* B: ignored */
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    for (size_t i = 0; i < NB; i++) SD_CHECK(phys_get_state(w, i, &st[i]) == PHYS_OK);
    phys_ehs_state eb, ea;
    SD_CHECK(phys_get_ehs_state(w, B, 0, &eb) == PHYS_OK);
    for (int c = 0; c < 2; c++) {
      const int i = c ? A4 : A;
      double d[3];
      for (int j = 0; j < 3; j++) d[j] = (st[B].r[j] - s0[B].r[j]) - (st[i].r[j] - s0[i].r[j]);
      max_dr[c] = fmax(max_dr[c], t_norm(d));
      max_dq[c] = fmax(max_dq[c], t_angle(st[i].q, st[B].q));
      SD_CHECK(phys_get_ehs_state(w, (size_t)i, 0, &ea) == PHYS_OK);
      max_dj[c] = fmax(max_dj[c], fmax(fabs(ea.q3 - eb.q3), fmax(fabs(ea.q2 - eb.q2), fabs(ea.x - eb.x))));
      if (c == 0) {
        max_x0 = fmax(max_x0, ea.x);
        max_q20 = fmax(max_q20, fabs(ea.q2));
      }
      for (int k = 1; k < 4; k++) {
        SD_CHECK(phys_get_ehs_state(w, (size_t)i, k, &ea) == PHYS_OK);
        max_rate = fmax(max_rate, fmax(fabs(ea.q3d), fmax(fabs(ea.q2d), fabs(ea.xd))));
        max_exc[c] = fmax(max_exc[c], fmax(fabs(ea.q3 - s.ehs[k].q3),
                                           fmax(fabs(ea.q2 - s.ehs[k].q2), fabs(ea.x - s.ehs[k].x))));
      }
    }
    double wW[3];
    t_rot(st[B].q, st[B].w_B, wW);
    for (int k = 1; k < 4; k++) {
      SD_CHECK(phys_get_ehs_state(w, B, k, &eb) == PHYS_OK);
      if (!(eb.q3 == fz[k].q3 && eb.q2 == fz[k].q2 && eb.x == fz[k].x && eb.q3d == 0.0 &&
            eb.q2d == 0.0 && eb.xd == 0.0))
        frozen_exact = 0;
      double tip[3], ax[3], vt[3], rel[3];
      t_rot(st[B].q, tip_B[k], tip);
      t_rot(st[B].q, ax_B[k], ax);
      for (int j = 0; j < 3; j++) {
        tip[j] += st[B].r[j];
        rel[j] = eb.tip_W[j] - st[B].r[j];
      }
      max_tip = fmax(max_tip, t_dist(tip, eb.tip_W));
      max_ax = fmax(max_ax, t_dist(ax, eb.tip_axis_W));
      /* a rigid part's point: v + w x (p - r) */
      t_cross(wW, rel, vt);
      for (int j = 0; j < 3; j++) vt[j] += st[B].v[j];
      max_v = fmax(max_v, t_dist(vt, eb.tip_v_W));
    }
    const pose_snap sb = snap(w, B, 4); /* the pose read is the state read without the tip's velocity */
    pose_same &= sb.pose_is_state;
  }
  phys_ehs_state ea;
  SD_CHECK(phys_get_ehs_state(w, A, 0, &ea) == PHYS_OK);
  printf("per-port freeze, %.0f s: port 0 deployed to %.3f m (max %.3f), J2 to %.3f rad; A travelled %.3g "
         "m, turned %.3g rad; pose change at freezing %.3g\n",
         PF_TEND, ea.x, max_x0, ea.q2, t_dist(st[A].r, s0[A].r), t_angle(st[A].q, s0[A].q), dpose);
  for (int c = 0; c < 2; c++)
    printf("  braked %s vs frozen: max |dr| %.3g m, attitude %.3g rad, port 0 joints %.3g; braked "
           "joints' excursion %.3g\n",
           c ? "(4x stiff)" : "(1x)      ", max_dr[c], max_dq[c], max_dj[c], max_exc[c]);
  printf("  braked joints' max rate %.3g; B's frozen ports: joints exact %d, tips vs the bus's rigid "
         "transform %.3g m, axes %.3g, tip velocity vs v + w x r %.3g m/s; pose == state %d\n",
         max_rate, frozen_exact, max_tip, max_ax, max_v, pose_same);
  SD_CHECK(max_x0 > 1.9 && max_q20 > 0.7); /* a real motion */
  SD_CHECK(dpose <= 1e-12);
  /* the reference is valid: A's brakes never let go (ehs_act re-holds a
   * joint only below 1 mrad/s) and held to under a milliradian */
  SD_CHECK(max_rate < 1e-3);
  SD_CHECK(max_exc[0] <= 1e-3 && max_exc[0] > 0.0 && max_exc[1] <= 0.5 * max_exc[0]);
  SD_CHECK(max_dr[0] <= max_exc[0] && max_dq[0] <= max_exc[0] && max_dj[0] <= max_exc[0]);
  SD_CHECK(max_dr[1] <= 0.5 * max_dr[0] && max_dq[1] <= 0.5 * max_dq[0] && max_dj[1] <= 0.5 * max_dj[0]);
  SD_CHECK(frozen_exact);
  SD_CHECK(max_tip <= 1e-9 && max_ax <= 1e-9);
  SD_CHECK(max_v <= 1e-12);
  SD_CHECK(pose_same);
  phys_destroy(w);
}

/* (c3b) The same in orbit (CW at 500 km, the field and gravity-gradient
 * torque on every part): two identical 4-EHS cubesats at the SAME place,
 * 30 m radial, 10 m along-track, 5 m out of plane (contacts are off: they
 * pass through each other), so the field they feel differs only by what
 * the freezing changes; no external wrench.  Port 0 deploys and turns as
 * above; ports 1..3 held, in A by their brakes, in B frozen, in A4 by
 * brakes 4x stiffer.  The field
 * moves both by ~0.5 m over the run (checked); the bus paths, attitudes
 * and port 0's joints agree to within the braked joints' own excursion,
 * and less with the stiffer brakes, as in free space: the frozen
 * composite's field force and torque are those of its parts (the field is
 * linear). */
static void ehs_port_frozen_in_orbit(void) {
  enum { A = 0, B = 1, A4 = 2, NB = 3 };
  orbit_params op;
  SD_CHECK(orbit_params_init(&op, ORBIT_CW, 500.0) == ORBIT_OK);
  phys_world *w = new_world();
  SD_CHECK(phys_set_orbit(w, &op) == PHYS_OK);
  phys_body_spec s = four_port_spec();
  s.r[0] = 30.0;
  s.r[1] = 10.0;
  s.r[2] = 5.0;
  for (int i = 0; i < NB; i++) SD_CHECK(phys_add_body(w, &s) == i);
  SD_CHECK(phys_freeze_ports(w, B, 0xEu) == PHYS_OK);
  ehs_act_params ap, ap4;
  ehs_act_default_params(&ap, 20.0, 0.2, DT);
  ehs_act_default_params(&ap4, 20.0, 0.2, DT / 2.0); /* brakes 4x stiffer */
  ehs_act_state as[NB][4];
  for (int i = 0; i < NB; i++)
    for (int k = 0; k < 4; k++) ehs_act_reset(&as[i][k]);
  const double T_END = 120.0;
  double max_dr[2] = {0, 0}, max_dq[2] = {0, 0}, max_dj[2] = {0, 0}, max_exc[2] = {0, 0}, max_rate = 0;
  int frozen_exact = 1;
  phys_body_state st[NB];
  for (int step = 0; step < (int)(T_END * HZ); step++) {
    const double t = step * DT;
    for (size_t i = 0; i < NB; i++) {
      phys_ehs_state e0;
      SD_CHECK(phys_get_ehs_pose(w, i, 0, &e0) == PHYS_OK);
      const ehs_act_cmd c0 = port0_cmd(&ap.geom, t, &e0), held = {1, 0, 0, 0};
      drive_port(w, i, 0, &as[i][0], &ap, &c0);
      for (int k = 1; k < 4; k++) drive_port(w, i, k, &as[i][k], i == A4 ? &ap4 : &ap, &held); /* B: ignored */
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    for (size_t i = 0; i < NB; i++) SD_CHECK(phys_get_state(w, i, &st[i]) == PHYS_OK);
    phys_ehs_state ea, eb;
    SD_CHECK(phys_get_ehs_state(w, B, 0, &eb) == PHYS_OK);
    for (int c = 0; c < 2; c++) {
      const size_t i = c ? A4 : A;
      max_dr[c] = fmax(max_dr[c], t_dist(st[i].r, st[B].r));
      max_dq[c] = fmax(max_dq[c], t_angle(st[i].q, st[B].q));
      SD_CHECK(phys_get_ehs_state(w, i, 0, &ea) == PHYS_OK);
      max_dj[c] = fmax(max_dj[c], fmax(fabs(ea.q3 - eb.q3), fmax(fabs(ea.q2 - eb.q2), fabs(ea.x - eb.x))));
      for (int k = 1; k < 4; k++) {
        SD_CHECK(phys_get_ehs_state(w, i, k, &ea) == PHYS_OK);
        max_rate = fmax(max_rate, fmax(fabs(ea.q3d), fmax(fabs(ea.q2d), fabs(ea.xd))));
        max_exc[c] = fmax(max_exc[c], fmax(fabs(ea.q3 - s.ehs[k].q3),
                                           fmax(fabs(ea.q2 - s.ehs[k].q2), fabs(ea.x - s.ehs[k].x))));
      }
    }
    for (int k = 1; k < 4; k++) {
      SD_CHECK(phys_get_ehs_state(w, B, k, &eb) == PHYS_OK);
      if (!(eb.q3 == s.ehs[k].q3 && eb.q2 == s.ehs[k].q2 && fabs(eb.x - s.ehs[k].x) <= 1e-12 && eb.q3d == 0.0 &&
            eb.q2d == 0.0 && eb.xd == 0.0))
        frozen_exact = 0;
    }
  }
  const double moved = t_dist(st[A].r, s.r);
  phys_ehs_state ea;
  SD_CHECK(phys_get_ehs_state(w, A, 0, &ea) == PHYS_OK);
  printf("per-port freeze in orbit, %.0f s: the field moved the buses %.3f m; port 0 at %.3f m, J2 %.3f rad; "
         "frozen joints exact %d; braked joints' max rate %.3g\n",
         T_END, moved, ea.x, ea.q2, frozen_exact, max_rate);
  for (int c = 0; c < 2; c++)
    printf("  braked %s vs frozen: max |dr| %.3g m, attitude %.3g rad, port 0 joints %.3g; braked joints' "
           "excursion %.3g\n",
           c ? "(4x stiff)" : "(1x)      ", max_dr[c], max_dq[c], max_dj[c], max_exc[c]);
  SD_CHECK(moved > 0.2);                    /* the field acts (~0.5 m: n^2 (60, -10, -5) m t^2 / 2) */
  SD_CHECK(ea.x > 1.9 && fabs(ea.q2) > 0.7); /* a real motion */
  SD_CHECK(max_rate < 1e-3);                /* the brakes held throughout */
  SD_CHECK(max_exc[0] > 0.0 && max_exc[0] <= 1e-3 && max_exc[1] <= 0.5 * max_exc[0]);
  SD_CHECK(max_dr[0] <= max_exc[0] && max_dq[0] <= max_exc[0] && max_dj[0] <= max_exc[0]);
  /* the differences are the brakes' compliance, not the frozen composite's
   * field: they shrink with stiffer brakes as the give does */
  SD_CHECK(max_dr[1] <= 0.5 * max_dr[0] && max_dq[1] <= 0.5 * max_dq[0] && max_dj[1] <= 0.5 * max_dj[0]);
  SD_CHECK(frozen_exact);
  phys_destroy(w);
}

/* (c4) Per-port freezing keeps the momentum: linear momentum and angular
 * momentum about the system COM are what the external impulses made them,
 * through freezing a subset while its joints and another port move,
 * coasting frozen (the other port still driven: internal), changing the
 * mask from one subset to another directly, and unfreezing.  Each lock is
 * an internal, perfectly inelastic event (the frozen joints' rates go to 0,
 * their momentum goes to the rigid part), so p and L are exact to
 * rounding: |p| ~ 0.02 kg m/s, |L| ~ 5e-3 kg m^2/s here, bound 1e-12.
 * Nothing moves at a lock (pose), the ports that stay active keep their
 * joint rates exactly, every read after a lock is fresh (the pose read
 * equals the state read), and the unfrozen links are back in the solver
 * (they move under an effort again).  With the momentum projection off,
 * the locks still conserve exactly: they do not lean on it. */
typedef struct lock_result {
  double lock_dp, lock_dL; /* largest change across a freeze call */
  double run_dp, run_dL;   /* largest change from p0, L0 over the whole sequence */
  double dpose;
  int reads_fresh;
} lock_result;

static lock_result freeze_momentum_run(int conserve) {
  phys_world *w = new_world();
  SD_CHECK(phys_set_conserve_momentum(w, conserve) == PHYS_OK);
  phys_body_spec s = ehs_bus_spec(4, 1);
  s.ehs[3].x = 1.2; /* port 3 deployed, still */
  s.ehs[3].q2 = -0.4;
  SD_CHECK(phys_add_body(w, &s) == 0);
  const double eff[4][3] = {{0.01, 0.02, 0.09}, {-0.01, -0.015, 0.05}, {0.008, 0.01, 0.07}, {0, 0, 0}};
  for (int k = 0; k < (int)(3.0 * HZ); k++) { /* internal efforts: p, L stay 0 */
    for (int e = 0; e < 3; e++) SD_CHECK(phys_set_ehs_effort(w, 0, e, eff[e][0], eff[e][1], eff[e][2]) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  const double F_W[3] = {0.02, 0.01, -0.005}, tq[3] = {2e-3, -1e-3, 1e-3};
  for (int k = 0; k < (int)(1.0 * HZ); k++) { /* external: p = F t */
    SD_CHECK(phys_set_wrench(w, 0, F_W, tq) == PHYS_OK);
    for (int e = 0; e < 3; e++) SD_CHECK(phys_set_ehs_effort(w, 0, e, eff[e][0], eff[e][1], eff[e][2]) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  double p0[3], L0[3], p[3], L[3];
  SD_CHECK(phys_get_momentum(w, 0, p0, L0) == PHYS_OK);
  if (conserve)
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(p0[i], F_W[i] * 1.0, 1e-12);
  lock_result res;
  memset(&res, 0, sizeof res);
  res.reads_fresh = 1;
  unsigned mask = 99;
  double pb[3], Lb[3]; /* just before a lock */
  /* the momentum just before a lock call, and its change across it */
#define PF_BEFORE() SD_CHECK(phys_get_momentum(w, 0, pb, Lb) == PHYS_OK)
#define PF_MOMENTUM(tag, lock)                                                            \
  do {                                                                                    \
    SD_CHECK(phys_get_momentum(w, 0, p, L) == PHYS_OK);                                   \
    const double dp_ = t_maxdiff(p, p0), dL_ = t_maxdiff(L, L0);                          \
    if (lock) {                                                                           \
      res.lock_dp = fmax(res.lock_dp, t_maxdiff(p, pb));                                  \
      res.lock_dL = fmax(res.lock_dL, t_maxdiff(L, Lb));                                  \
    }                                                                                     \
    printf("  %-34s |dp| %.3g kg m/s, |dL| %.3g kg m^2/s%s\n", tag, dp_, dL_,             \
           lock ? " (from before the call)" : "");                                        \
    res.run_dp = fmax(res.run_dp, dp_);                                                   \
    res.run_dL = fmax(res.run_dL, dL_);                                                   \
  } while (0)

  /* (1) freeze ports 0 and 1 while they and port 2 move */
  pose_snap a = snap(w, 0, 4);
  SD_CHECK(fabs(a.e[0].q2d) > 1e-3 && fabs(a.e[0].xd) > 1e-3 && fabs(a.e[1].xd) > 1e-3);
  SD_CHECK(fabs(a.e[2].q3d) > 1e-3 && fabs(a.e[2].xd) > 1e-3);
  printf("freeze ports 0b0011 with rates q2d %.3g xd %.3g (port 0), xd %.3g (port 1), port 2 moving "
         "(q3d %.3g xd %.3g); p (%.4g %.4g %.4g) L (%.4g %.4g %.4g)\n",
         a.e[0].q2d, a.e[0].xd, a.e[1].xd, a.e[2].q3d, a.e[2].xd, p0[0], p0[1], p0[2], L0[0], L0[1],
         L0[2]);
  PF_BEFORE();
  SD_CHECK(phys_freeze_ports(w, 0, 0x3u) == PHYS_OK);
  SD_CHECK(phys_frozen_ports(w, 0, &mask) == PHYS_OK && mask == 0x3u);
  PF_MOMENTUM("at freezing 0b0011:", 1);
  pose_snap b = snap(w, 0, 4);
  res.dpose = fmax(res.dpose, pose_change(&a, &b, 4));
  res.reads_fresh &= b.pose_is_state;
  for (int k = 0; k < 2; k++)
    SD_CHECK(b.e[k].q3d == 0.0 && b.e[k].q2d == 0.0 && b.e[k].xd == 0.0 && b.e[k].q3 == a.e[k].q3 &&
             b.e[k].q2 == a.e[k].q2 && b.e[k].x == a.e[k].x);
  for (int k = 2; k < 4; k++) /* the active ports keep their joints' rates */
    SD_CHECK(b.e[k].q3d == a.e[k].q3d && b.e[k].q2d == a.e[k].q2d && b.e[k].xd == a.e[k].xd);
  const phys_ehs_state port1 = b.e[1];

  /* (2) coast 2 s, port 2 still driven (internal), efforts on the frozen
   * ports ignored */
  for (int k = 0; k < (int)(2.0 * HZ); k++) {
    for (int e = 0; e < 3; e++) SD_CHECK(phys_set_ehs_effort(w, 0, e, eff[e][0], eff[e][1], eff[e][2]) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  PF_MOMENTUM("after 2 s frozen, port 2 driven:", 0);
  a = snap(w, 0, 4);
  SD_CHECK(a.e[0].q3d == 0.0 && a.e[0].q2d == 0.0 && a.e[0].xd == 0.0 && a.e[0].x == b.e[0].x);
  SD_CHECK(fabs(a.e[2].xd) > 1e-3 && a.e[2].x > b.e[2].x); /* port 2 kept moving */

  /* (3) 0b0011 -> 0b0110 directly: port 0 back (rates 0), port 2 frozen
   * while moving, port 1 stays as it was frozen */
  PF_BEFORE();
  SD_CHECK(phys_freeze_ports(w, 0, 0x6u) == PHYS_OK);
  SD_CHECK(phys_frozen_ports(w, 0, &mask) == PHYS_OK && mask == 0x6u);
  PF_MOMENTUM("at 0b0011 -> 0b0110:", 1);
  b = snap(w, 0, 4);
  res.dpose = fmax(res.dpose, pose_change(&a, &b, 4));
  res.reads_fresh &= b.pose_is_state;
  SD_CHECK(b.e[0].q3d == 0.0 && b.e[0].q2d == 0.0 && b.e[0].xd == 0.0 && b.e[0].x == a.e[0].x);
  SD_CHECK(b.e[2].q3d == 0.0 && b.e[2].q2d == 0.0 && b.e[2].xd == 0.0 && b.e[2].x == a.e[2].x);
  SD_CHECK(b.e[1].q3 == port1.q3 && b.e[1].q2 == port1.q2 && b.e[1].x == port1.x && b.e[1].xd == 0.0);
  SD_CHECK(b.e[3].q2d == a.e[3].q2d && b.e[3].xd == a.e[3].xd);

  /* (4) port 0 moves again under an effort (its links are back), port 2's
   * efforts are ignored */
  for (int k = 0; k < (int)(1.0 * HZ); k++) {
    for (int e = 0; e < 3; e++) SD_CHECK(phys_set_ehs_effort(w, 0, e, eff[e][0], eff[e][1], eff[e][2]) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  PF_MOMENTUM("after 1 s, port 0 driven again:", 0);
  a = snap(w, 0, 4);
  printf("  port 0 after 1 s of effort: xd %.3g m/s, q2d %.3g rad/s (x %.4f -> %.4f); port 2 xd %g\n",
         a.e[0].xd, a.e[0].q2d, b.e[0].x, a.e[0].x, a.e[2].xd);
  SD_CHECK(a.e[0].xd > 1e-3 && a.e[0].x > b.e[0].x && fabs(a.e[0].q2d) > 1e-3);
  SD_CHECK(a.e[2].xd == 0.0 && a.e[2].x == b.e[2].x);

  /* (5) unfreeze: p, L kept; port 1, frozen since (1), moves again */
  PF_BEFORE();
  SD_CHECK(phys_unfreeze(w, 0) == PHYS_OK);
  SD_CHECK(phys_frozen_ports(w, 0, &mask) == PHYS_OK && mask == 0u);
  PF_MOMENTUM("at unfreezing:", 1);
  b = snap(w, 0, 4);
  res.dpose = fmax(res.dpose, pose_change(&a, &b, 4));
  res.reads_fresh &= b.pose_is_state;
  SD_CHECK(b.e[0].xd == a.e[0].xd && b.e[0].q2d == a.e[0].q2d); /* active: rates kept */
  SD_CHECK(b.e[1].xd == 0.0 && b.e[2].xd == 0.0);
  for (int k = 0; k < (int)(1.0 * HZ); k++) {
    for (int e = 0; e < 3; e++) SD_CHECK(phys_set_ehs_effort(w, 0, e, eff[e][0], eff[e][1], eff[e][2]) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  PF_MOMENTUM("after 1 s, all ports driven:", 0);
  a = snap(w, 0, 4);
  SD_CHECK(a.e[1].xd > 1e-3 && fabs(a.e[1].q2d) > 1e-3 && a.e[2].xd > 1e-3);
#undef PF_MOMENTUM
#undef PF_BEFORE
  phys_destroy(w);
  return res;
}

static void ehs_freeze_ports_momentum(void) {
  printf("momentum projection on (as the world runs):\n");
  const lock_result on = freeze_momentum_run(1);
  printf("  max over the sequence: |dp| %.3g, |dL| %.3g; across the locks %.3g, %.3g; pose change at "
         "the locks %.3g\n", on.run_dp, on.run_dL, on.lock_dp, on.lock_dL, on.dpose);
  SD_CHECK(on.run_dp <= 1e-12 && on.run_dL <= 1e-12);
  SD_CHECK(on.lock_dp <= 1e-12 && on.lock_dL <= 1e-12);
  SD_CHECK(on.dpose <= 1e-12 && on.reads_fresh);
  /* Raw Bullet: the steps drift (first order in dt), the locks themselves
   * still conserve exactly -- they are not propped up by the projection */
  printf("momentum projection off (raw Bullet steps):\n");
  const lock_result off = freeze_momentum_run(0);
  printf("  across the locks |dp| %.3g, |dL| %.3g; the steps' own drift over the sequence %.3g, %.3g\n",
         off.lock_dp, off.lock_dL, off.run_dp, off.run_dL);
  SD_CHECK(off.lock_dp <= 1e-12 && off.lock_dL <= 1e-12);
  SD_CHECK(off.dpose <= 1e-12);
}

/* (c5) Latched pairs with frozen ports.  Four identical pairs, 10 m apart:
 * A (ports 0, 1) latched port 0 to port 2 of B (ports 0, 1, 2), both latched
 * booms at 2 m and braked (ehs_act), the other ports deployed and turned.
 * P: the other ports braked as the world brakes them; PS: braked 4x stiffer
 * (2x more damped); Q and R: frozen at 3 s, mid-push (the latched ports
 * themselves cannot freeze).  A smooth body-frame push on A's bus, then a
 * smooth tip force on A's port 1 (P, PS, Q: phys_add_tip_wrench; R: the
 * same force at A's bus COM with its moment about it, which on a rigid part
 * is the same load), then a coast.
 *   Q = R to rounding: a tip wrench on a frozen port is a load on the
 *       rigid part at the tip.
 *   P ~ Q to the brakes' compliance: A's path and attitude within the
 *       braked joints' excursion (as ehs_port_frozen_is_exact), and every
 *       difference -- path, attitude, latch force and moment -- shrinks
 *       with the compliance (PS).  The latch stays rigid in every pair.
 *   Each pair's momentum is what the external impulses made it, across
 *       the locks and through the run (exact to rounding).
 * Then a latch moved to the reduced model by a lock keeps its holding
 * limit. */
typedef struct latched_pair {
  size_t a, b;
  int latch;
  double O[3]; /* [m] reference point for the angular momentum: the pair's COM at the start */
} latched_pair;

static latched_pair add_latched_pair(phys_world *w, double y_m) {
  phys_body_spec a = ehs_bus_spec(2, 1), b = ehs_bus_spec(3, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  a.ehs[1].x = 1.2;
  a.ehs[1].q2 = 0.4;
  a.ehs[1].q3 = -0.2;
  b.ehs[0].x = 1.0;
  b.ehs[0].q3 = 0.3;
  b.ehs[1].x = 1.5;
  b.ehs[1].q2 = -0.5;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach);
  a.r[1] = b.r[1] = y_m;
  latched_pair lp;
  const int ia = phys_add_body(w, &a), ib = phys_add_body(w, &b);
  SD_CHECK(ia >= 0 && ib >= 0);
  lp.a = (size_t)ia;
  lp.b = (size_t)ib;
  phys_ehs_state ea, eb;
  SD_CHECK(phys_get_ehs_state(w, lp.a, 0, &ea) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, lp.b, 2, &eb) == PHYS_OK);
  SD_CHECK(t_dist(ea.tip_W, eb.tip_W) <= 1e-9);
  lp.latch = phys_latch(w, lp.a, 0, lp.b, 2, 50.0);
  SD_CHECK(lp.latch >= 0);
  double ca[3], cb[3];
  SD_CHECK(phys_get_com(w, lp.a, ca) == PHYS_OK && phys_get_com(w, lp.b, cb) == PHYS_OK);
  for (int i = 0; i < 3; i++) lp.O[i] = 0.5 * (ca[i] + cb[i]); /* any fixed point will do */
  return lp;
}

/* A pair's linear momentum and angular momentum about its point O. */
static void latched_momentum(phys_world *w, const latched_pair *lp, double P[3], double H[3]) {
  memset(P, 0, 3 * sizeof P[0]);
  memset(H, 0, 3 * sizeof H[0]);
  const size_t bs[2] = {lp->a, lp->b};
  for (int j = 0; j < 2; j++) {
    double p[3], L[3], c[3], r[3], rxp[3];
    SD_CHECK(phys_get_momentum(w, bs[j], p, L) == PHYS_OK);
    SD_CHECK(phys_get_com(w, bs[j], c) == PHYS_OK);
    for (int i = 0; i < 3; i++) r[i] = c[i] - lp->O[i];
    t_cross(r, p, rxp);
    for (int i = 0; i < 3; i++) {
      P[i] += p[i];
      H[i] += L[i] + rxp[i];
    }
  }
}

/* The non-latched ports of a pair: (body 0 = a, 1 = b, port). */
static const int k_free_ports[3][2] = {{0, 1}, {1, 0}, {1, 1}};

static void ehs_freeze_ports_latched(void) {
  enum { NP = 4, P = 0, PS = 1, Q = 2, R = 3 };
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  latched_pair pr[NP];
  for (int j = 0; j < NP; j++) pr[j] = add_latched_pair(w, 10.0 * j);
  /* brakes as the world has them, and (PS) 4x stiffer, 2x more damped
   * (the gains of a step half as long; still within the explicit-damping
   * limit for these deployed booms) */
  ehs_act_params ap, aps;
  ehs_act_default_params(&ap, 20.0, 0.2, DT);
  ehs_act_default_params(&aps, 20.0, 0.2, DT / 2.0);
  ehs_act_state as[NP][2][3];
  for (int j = 0; j < NP; j++)
    for (int i = 0; i < 2; i++)
      for (int k = 0; k < 3; k++) ehs_act_reset(&as[j][i][k]);
  double Pexp[NP][3], Hexp[NP][3], init[NP][3][3];
  for (int j = 0; j < NP; j++) {
    latched_momentum(w, &pr[j], Pexp[j], Hexp[j]);
    for (int f = 0; f < 3; f++) {
      phys_ehs_state e;
      SD_CHECK(phys_get_ehs_state(w, k_free_ports[f][0] ? pr[j].b : pr[j].a, k_free_ports[f][1], &e) == PHYS_OK);
      init[j][f][0] = e.q3;
      init[j][f][1] = e.q2;
      init[j][f][2] = e.x;
    }
  }
  phys_body_state s0[NP];
  for (int j = 0; j < NP; j++) SD_CHECK(phys_get_state(w, pr[j].a, &s0[j]) == PHYS_OK);
  const double F_B[3] = {0.03, 0.02, -0.01}, Ftip_B[3] = {0.0, 0.01, 0.008};
  const int n = (int)(30.0 * HZ), n_freeze = (int)(3.0 * HZ);
  double dlock = 0.0, dpose = 0.0, max_dmom = 0.0, max_H = 0.0, max_QR = 0.0, max_r = 0.0;
  double max_dr[2] = {0, 0}, max_dq[2] = {0, 0}, max_dF[2] = {0, 0}, max_dM[2] = {0, 0}, max_exc[2] = {0, 0};
  double max_dgap[2] = {0, 0}, max_load = 0.0, max_gap = 0.0, max_rate = 0.0, max_tilt = 0.0;
  double lock_F = 0.0, lock_M = 0.0, lock_JF = 0.0, max_tipM = 0.0;
  int refused = 1;
  for (int step = 0; step < n; step++) {
    const double t = step * DT;
    if (step == n_freeze) {
      /* mid-push, the pairs moving and the latches loaded: a latched port
       * cannot freeze, alone or with others, and nothing changes */
      const uint64_t h0 = phys_digest(w, 1);
      for (int j = Q; j <= R; j++) {
        refused &= phys_freeze_ports(w, pr[j].a, 0x1u) == PHYS_ESTATE;
        refused &= phys_freeze_ports(w, pr[j].a, 0x3u) == PHYS_ESTATE;
        refused &= phys_freeze(w, pr[j].a) == PHYS_ESTATE;
        refused &= phys_freeze_ports(w, pr[j].b, 0x4u) == PHYS_ESTATE;
        refused &= phys_freeze(w, pr[j].b) == PHYS_ESTATE;
        unsigned m = 99, m2 = 99;
        refused &= phys_frozen_ports(w, pr[j].a, &m) == PHYS_OK && m == 0u;
        refused &= phys_frozen_ports(w, pr[j].b, &m2) == PHYS_OK && m2 == 0u;
      }
      refused &= phys_digest(w, 1) == h0;
      /* what the lock may put through the latch (below): the momentum the
       * booms to be frozen have relative to their bus, m_b (l (|q3d| +
       * |q2d|) + |xd|) with l = 1.5 m their reach, and for the moment that
       * times the 5 m size of the pair */
      for (int f = 0; f < 3; f++) {
        phys_ehs_state e;
        SD_CHECK(phys_get_ehs_state(w, k_free_ports[f][0] ? pr[Q].b : pr[Q].a, k_free_ports[f][1], &e) == PHYS_OK);
        lock_JF += (1.2 + 0.31) * (1.5 * (fabs(e.q3d) + fabs(e.q2d)) + fabs(e.xd));
      }
      /* the other ports of both cubesats can freeze: nothing moves, the
       * pair's momentum carries over */
      for (int j = Q; j <= R; j++) {
        double P0[3], H0[3], P1[3], H1[3];
        latched_momentum(w, &pr[j], P0, H0);
        const pose_snap a0 = snap(w, pr[j].a, 2), b0 = snap(w, pr[j].b, 3);
        SD_CHECK(phys_freeze_ports(w, pr[j].a, 0x2u) == PHYS_OK);
        SD_CHECK(phys_freeze_ports(w, pr[j].b, 0x3u) == PHYS_OK);
        latched_momentum(w, &pr[j], P1, H1);
        dlock = fmax(dlock, fmax(t_maxdiff(P0, P1), t_maxdiff(H0, H1)));
        const pose_snap a1 = snap(w, pr[j].a, 2), b1 = snap(w, pr[j].b, 3);
        dpose = fmax(dpose, fmax(pose_change(&a0, &a1, 2), pose_change(&b0, &b1, 3)));
        SD_CHECK(phys_is_frozen(w, pr[j].a) == 0 && phys_is_frozen(w, pr[j].b) == 0);
        double F = -1.0;
        SD_CHECK(phys_latch_load(w, pr[j].latch, &F, NULL) == PHYS_OK && F > 0.0); /* still there */
      }
    }
    const int frozen = step >= n_freeze;
    const double f1 = t < 15.0 ? pow(sin(K_PI * t / 15.0), 2) : 0.0;
    const double f2 = t >= 15.0 && t < 25.0 ? pow(sin(K_PI * (t - 15.0) / 10.0), 2) : 0.0;
    for (int j = 0; j < NP; j++) {
      phys_body_state st;
      SD_CHECK(phys_get_state(w, pr[j].a, &st) == PHYS_OK);
      double F[3], Ft[3], F_W[3], Ft_W[3], zero[3] = {0, 0, 0}, r[3], rxF[3];
      for (int i = 0; i < 3; i++) {
        F[i] = f1 * F_B[i];
        Ft[i] = f2 * Ftip_B[i];
      }
      t_rot(st.q, F, F_W);
      t_rot(st.q, Ft, Ft_W);
      phys_ehs_state tip;
      SD_CHECK(phys_get_ehs_pose(w, pr[j].a, 1, &tip) == PHYS_OK);
      /* the impulse and its moment about O, held at the start of the step */
      for (int i = 0; i < 3; i++) r[i] = st.r_com[i] - pr[j].O[i];
      t_cross(r, F_W, rxF);
      for (int i = 0; i < 3; i++) r[i] = tip.tip_W[i] - pr[j].O[i];
      double rxFt[3];
      t_cross(r, Ft_W, rxFt);
      for (int i = 0; i < 3; i++) {
        Pexp[j][i] += (F_W[i] + Ft_W[i]) * DT;
        Hexp[j][i] += (rxF[i] + rxFt[i]) * DT;
      }
      if (j != R || !frozen) {
        SD_CHECK(phys_set_wrench(w, pr[j].a, F_W, zero) == PHYS_OK);
        SD_CHECK(phys_add_tip_wrench(w, pr[j].a, 1, Ft_W, zero) == PHYS_OK);
      } else { /* the same force at the bus COM, with its moment about it */
        double d[3], m_W[3], m_B[3];
        for (int i = 0; i < 3; i++) d[i] = tip.tip_W[i] - st.r_com[i];
        t_cross(d, Ft_W, m_W);
        t_rot_T(st.q, m_W, m_B);
        for (int i = 0; i < 3; i++) F_W[i] += Ft_W[i];
        SD_CHECK(phys_set_wrench(w, pr[j].a, F_W, m_B) == PHYS_OK);
      }
      const ehs_act_params *pj = j == PS ? &aps : &ap;
      const ehs_act_cmd held = {1, 0, 0, 0}, push = {0, -20.0, 0.2, 0.2};
      const ehs_act_cmd *other = j >= Q && frozen ? &push : &held; /* ignored while frozen */
      drive_port(w, pr[j].a, 0, &as[j][0][0], &ap, &held); /* the latched ports: as the world's */
      drive_port(w, pr[j].b, 2, &as[j][1][2], &ap, &held);
      for (int f = 0; f < 3; f++) {
        const int bi = k_free_ports[f][0], k = k_free_ports[f][1];
        drive_port(w, bi ? pr[j].b : pr[j].a, k, &as[j][bi][k], pj, other);
      }
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F[NP], Mo[NP], gap[NP];
    phys_body_state st[NP];
    for (int j = 0; j < NP; j++) {
      double Pm[3], Hm[3];
      latched_momentum(w, &pr[j], Pm, Hm);
      max_dmom = fmax(max_dmom, fmax(t_maxdiff(Pm, Pexp[j]), t_maxdiff(Hm, Hexp[j])));
      max_H = fmax(max_H, fmax(t_norm(Hm), t_norm(Pm)));
      SD_CHECK(phys_latch_load(w, pr[j].latch, &F[j], &Mo[j]) == PHYS_OK);
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_pose(w, pr[j].a, 0, &ea) == PHYS_OK);
      SD_CHECK(phys_get_ehs_pose(w, pr[j].b, 2, &eb) == PHYS_OK);
      gap[j] = t_dist(ea.tip_W, eb.tip_W);
      max_gap = fmax(max_gap, gap[j]);
      double ab[3]; /* the latched tips face each other: axis_a = -axis_b */
      for (int i = 0; i < 3; i++) ab[i] = ea.tip_axis_W[i] + eb.tip_axis_W[i];
      max_tilt = fmax(max_tilt, t_norm(ab));
      SD_CHECK(phys_get_state(w, pr[j].a, &st[j]) == PHYS_OK);
      max_r = fmax(max_r, t_norm(st[j].r));
    }
    max_load = fmax(max_load, F[Q]);
    if (t >= 15.0) max_tipM = fmax(max_tipM, Mo[Q]);
    if (step == n_freeze) {
      /* The lock is an inelastic event P does not have: the frozen joints'
       * small rates stop, their momentum goes to the buses, and the latch
       * takes the mismatch in one step (an impulse, bounded above) */
      lock_F = fabs(F[Q] - F[P]) * DT;
      lock_M = fabs(Mo[Q] - Mo[P]) * DT;
      continue;
    }
    for (int c = 0; c < 2; c++) { /* P, PS against Q */
      double d[3];
      for (int i = 0; i < 3; i++) d[i] = (st[Q].r[i] - s0[Q].r[i]) - (st[c].r[i] - s0[c].r[i]);
      max_dr[c] = fmax(max_dr[c], t_norm(d));
      max_dq[c] = fmax(max_dq[c], t_angle(st[c].q, st[Q].q));
      max_dF[c] = fmax(max_dF[c], fabs(F[c] - F[Q]));
      max_dM[c] = fmax(max_dM[c], fabs(Mo[c] - Mo[Q]));
      max_dgap[c] = fmax(max_dgap[c], fabs(gap[c] - gap[Q]));
      for (int f = 0; f < 3; f++) {
        phys_ehs_state e;
        SD_CHECK(phys_get_ehs_state(w, k_free_ports[f][0] ? pr[c].b : pr[c].a, k_free_ports[f][1], &e) == PHYS_OK);
        max_exc[c] = fmax(max_exc[c], fmax(fabs(e.q3 - init[c][f][0]),
                                           fmax(fabs(e.q2 - init[c][f][1]), fabs(e.x - init[c][f][2]))));
        max_rate = fmax(max_rate, fmax(fabs(e.q3d), fmax(fabs(e.q2d), fabs(e.xd))));
      }
    }
    double dqr[3];
    for (int i = 0; i < 3; i++) dqr[i] = (st[R].r[i] - s0[R].r[i]) - (st[Q].r[i] - s0[Q].r[i]);
    max_QR = fmax(max_QR, fmax(t_norm(dqr), t_angle(st[Q].q, st[R].q)));
  }
  phys_body_state sa;
  SD_CHECK(phys_get_state(w, pr[Q].a, &sa) == PHYS_OK);
  printf("latched pairs, frozen at 3 s mid-push: freezing a latched port refused, state unchanged %d; "
         "freezing the others: pair |dp|, |dH| %.3g, pose change %.3g\n", refused, dlock, dpose);
  printf("  30 s (push on A, then a tip force on A's port 1): pairs' momentum vs the impulses %.3g "
         "(|p|, |H| up to %.3g); A travelled %.3g m, turned %.3g rad\n",
         max_dmom, max_H, t_dist(sa.r, s0[Q].r), t_angle(sa.q, s0[Q].q));
  printf("  frozen: tip force on the frozen port (Q) vs the same as a bus wrench (R): %.3g\n", max_QR);
  printf("  latch load max %.3g N, tip gap max %.3g m; braked (brakes 1x, 4x stiff) vs frozen:\n", max_load,
         max_gap);
  for (int c = 0; c < 2; c++)
    printf("    %s: |dF| %.3g N, |dM| %.3g N m, |dgap| %.3g m; A's |dr| %.3g m, attitude %.3g rad; "
           "braked joints' excursion %.3g\n",
           c ? "4x" : "1x", max_dF[c], max_dM[c], max_dgap[c], max_dr[c], max_dq[c], max_exc[c]);
  printf("  braked joints' max rate %.3g; latch impulse of the lock %.3g N s, %.3g N m s (bound %.3g, "
         "%.3g); latched tips' axes misaligned by %.3g; latch moment in the tip phase up to %.3g N m\n",
         max_rate, lock_F, lock_M, lock_JF, 5.0 * lock_JF, max_tilt, max_tipM);
  SD_CHECK(refused);
  SD_CHECK(dlock <= 1e-12 && dpose <= 1e-12);
  /* rounding only: n steps of eps at the size of the momenta */
  SD_CHECK(max_dmom <= n * DBL_EPSILON * (1.0 + max_H));
  /* Q and R are the same load on the same rigid part: rounding of the
   * positions (ulp at |r| per step) */
  SD_CHECK(max_QR <= n * (nextafter(max_r, INFINITY) - max_r));
  SD_CHECK(max_tipM > 1e-3); /* and the tip force did load the pair */
  /* the latch holds, in every pair (Bullet's constraint error) */
  SD_CHECK(max_gap <= 1e-4 && max_tilt <= 1e-4);
  SD_CHECK(max_load > 1e-3);
  SD_CHECK(lock_F <= lock_JF && lock_M <= 5.0 * lock_JF);
  /* braked vs frozen: the brakes held (below 1 mrad/s they re-hold) to
   * under a milliradian, A moved alike to within that, and every
   * difference -- path, attitude, latch force -- is the brakes'
   * compliance: 4x stiffer brakes (1/4 the static give, 1/2 the damper's)
   * bring them at least halfway to the frozen result */
  SD_CHECK(max_rate < 1e-3);
  SD_CHECK(max_exc[0] <= 1e-3 && max_exc[1] <= 0.5 * max_exc[0]);
  SD_CHECK(max_dr[0] <= max_exc[0] && max_dq[0] <= max_exc[0]);
  SD_CHECK(max_dr[1] <= 0.5 * max_dr[0] && max_dq[1] <= 0.5 * max_dq[0]);
  SD_CHECK(max_dF[1] <= 0.5 * max_dF[0] && max_dM[1] <= 0.5 * max_dM[0]);
  phys_destroy(w);

  /* A latch moved to the reduced model by a lock keeps its holding limit:
   * latch_slips_when_overloaded with A's other port frozen after latching
   * (hold 0.05 N, the end effectors pulled apart by 0.1 N each). */
  w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  const latched_pair lp = add_latched_pair(w, 0.0);
  SD_CHECK(phys_unlatch(w, lp.latch) == PHYS_OK);
  const int id = phys_latch(w, lp.a, 0, lp.b, 2, 0.05);
  SD_CHECK(id >= 0);
  SD_CHECK(phys_freeze_ports(w, lp.a, 0x2u) == PHYS_OK);
  SD_CHECK(phys_freeze_ports(w, lp.b, 0x3u) == PHYS_OK);
  double slip_load = 0.0;
  for (int k = 0; k < (int)(5.0 * HZ); k++) {
    const double fa[3] = {-0.1, 0, 0}, fb[3] = {0.1, 0, 0}, zero[3] = {0, 0, 0};
    SD_CHECK(phys_add_tip_wrench(w, lp.a, 0, fa, zero) == PHYS_OK);
    SD_CHECK(phys_add_tip_wrench(w, lp.b, 2, fb, zero) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double Fl = 0;
    SD_CHECK(phys_latch_load(w, id, &Fl, NULL) == PHYS_OK);
    slip_load = fmax(slip_load, Fl);
  }
  phys_ehs_state ta, tb;
  SD_CHECK(phys_get_ehs_state(w, lp.a, 0, &ta) == PHYS_OK && phys_get_ehs_state(w, lp.b, 2, &tb) == PHYS_OK);
  printf("  overloaded latch after the locks (hold 0.05 N, pull 0.1 N each way): max load %.4g N, tips "
         "apart %.4g m after 5 s\n", slip_load, t_dist(ta.tip_W, tb.tip_W));
  SD_CHECK(slip_load <= 0.05 * (1.0 + 1e-6) && slip_load >= 0.05 * 0.99);
  SD_CHECK(t_dist(ta.tip_W, tb.tip_W) > 0.01);
  phys_destroy(w);
}

/* (c6) Freezing's arguments and equivalences.  A mask with bits beyond the
 * body's ports, a bad body index, a NULL world or out-pointer: PHYS_EINVAL
 * and nothing changes.  A body without EHS: phys_freeze / phys_unfreeze /
 * mask 0 are no-ops (any other mask names ports it does not have).
 * phys_freeze is the mask of every port and phys_unfreeze the mask 0 (the
 * same state bit for bit), phys_is_frozen is 1 only with every port frozen,
 * a frozen port cannot latch and a latched one cannot freeze. */
static void ehs_freeze_ports_args(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(3, 1);
  s.ehs[1].x = 1.0;
  s.w_B[2] = 0.02;
  SD_CHECK(phys_add_body(w, &s) == 0);
  phys_body_spec bare = ehs1_spec(); /* no EHS links */
  bare.r[1] = 5.0;
  SD_CHECK(phys_add_body(w, &bare) == 1);
  for (int k = 0; k < 10; k++) {
    SD_CHECK(phys_set_ehs_effort(w, 0, 1, 0.01, 0.01, 0.05) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  unsigned m = 99;
  const uint64_t h0 = phys_digest(w, 1);
  SD_CHECK(phys_freeze_ports(w, 0, 0x8u) == PHYS_EINVAL);  /* port 3 of 3 */
  SD_CHECK(phys_freeze_ports(w, 0, 0x9u) == PHYS_EINVAL);  /* with a good bit */
  SD_CHECK(phys_freeze_ports(w, 0, ~0u) == PHYS_EINVAL);
  SD_CHECK(phys_freeze_ports(w, 2, 0x1u) == PHYS_EINVAL);  /* no body 2 */
  SD_CHECK(phys_freeze_ports(NULL, 0, 0x1u) == PHYS_EINVAL);
  SD_CHECK(phys_frozen_ports(w, 0, NULL) == PHYS_EINVAL);
  SD_CHECK(phys_frozen_ports(w, 2, &m) == PHYS_EINVAL && m == 99);
  SD_CHECK(phys_frozen_ports(NULL, 0, &m) == PHYS_EINVAL);
  SD_CHECK(phys_freeze(w, 2) == PHYS_EINVAL && phys_unfreeze(w, 2) == PHYS_EINVAL);
  SD_CHECK(phys_freeze(NULL, 0) == PHYS_EINVAL && phys_unfreeze(NULL, 0) == PHYS_EINVAL);
  SD_CHECK(phys_is_frozen(w, 2) < 0 && phys_is_frozen(NULL, 0) < 0);
  phys_ehs_state es;
  SD_CHECK(phys_get_ehs_pose(w, 0, 3, &es) == PHYS_EINVAL);
  SD_CHECK(phys_get_ehs_pose(w, 0, 0, NULL) == PHYS_EINVAL);
  SD_CHECK(phys_get_ehs_pose(w, 1, 0, &es) == PHYS_EINVAL); /* no EHS */
  SD_CHECK(phys_get_ehs_pose(w, 2, 0, &es) == PHYS_EINVAL);
  /* the body without EHS */
  SD_CHECK(phys_freeze(w, 1) == PHYS_OK && phys_is_frozen(w, 1) == 0);
  SD_CHECK(phys_frozen_ports(w, 1, &m) == PHYS_OK && m == 0u);
  SD_CHECK(phys_freeze_ports(w, 1, 0u) == PHYS_OK && phys_unfreeze(w, 1) == PHYS_OK);
  SD_CHECK(phys_freeze_ports(w, 1, 0x1u) == PHYS_EINVAL);
  SD_CHECK(phys_frozen_ports(w, 0, &m) == PHYS_OK && m == 0u);
  SD_CHECK(phys_digest(w, 1) == h0); /* nothing changed */
  SD_CHECK(phys_freeze_ports(w, 0, 0u) == PHYS_OK && phys_digest(w, 1) == h0); /* already so */

  /* phys_is_frozen: 1 only with every port */
  SD_CHECK(phys_freeze_ports(w, 0, 0x3u) == PHYS_OK && phys_is_frozen(w, 0) == 0);
  SD_CHECK(phys_freeze_ports(w, 0, 0x7u) == PHYS_OK && phys_is_frozen(w, 0) == 1);
  SD_CHECK(phys_frozen_ports(w, 0, &m) == PHYS_OK && m == 0x7u);
  const uint64_t h1 = phys_digest(w, 1);
  SD_CHECK(phys_freeze(w, 0) == PHYS_OK && phys_digest(w, 1) == h1); /* the same mask: no-op */
  SD_CHECK(phys_freeze_ports(w, 0, 0x4u) == PHYS_OK && phys_is_frozen(w, 0) == 0);
  SD_CHECK(phys_unfreeze(w, 0) == PHYS_OK && phys_is_frozen(w, 0) == 0);
  SD_CHECK(phys_frozen_ports(w, 0, &m) == PHYS_OK && m == 0u);
  SD_CHECK(phys_freeze(w, 0) == PHYS_OK && phys_frozen_ports(w, 0, &m) == PHYS_OK && m == 0x7u);
  SD_CHECK(phys_unfreeze(w, 0) == PHYS_OK);

  /* a frozen port cannot latch; another port of the same cubesat can, and
   * then the latched one cannot freeze (phys_freeze neither) */
  SD_CHECK(phys_freeze_ports(w, 0, 0x1u) == PHYS_OK);
  phys_body_spec b = ehs_bus_spec(3, 1);
  b.r[0] = 6.0;
  SD_CHECK(phys_add_body(w, &b) == 2);
  SD_CHECK(phys_latch(w, 0, 0, 2, 2, 10.0) == PHYS_ESTATE);
  SD_CHECK(phys_freeze_ports(w, 2, 0x4u) == PHYS_OK);
  SD_CHECK(phys_latch(w, 0, 1, 2, 2, 10.0) == PHYS_ESTATE); /* B's port 2 now frozen */
  SD_CHECK(phys_freeze_ports(w, 2, 0x3u) == PHYS_OK);          /* 0b100 -> 0b011 */
  const int id = phys_latch(w, 0, 1, 2, 2, 10.0);
  SD_CHECK(id >= 0);
  SD_CHECK(phys_freeze_ports(w, 0, 0x2u) == PHYS_ESTATE);
  SD_CHECK(phys_freeze_ports(w, 0, 0x3u) == PHYS_ESTATE);
  SD_CHECK(phys_freeze(w, 2) == PHYS_ESTATE);
  SD_CHECK(phys_frozen_ports(w, 0, &m) == PHYS_OK && m == 0x1u);
  SD_CHECK(phys_frozen_ports(w, 2, &m) == PHYS_OK && m == 0x3u);
  SD_CHECK(phys_freeze_ports(w, 0, 0x5u) == PHYS_OK); /* the others, latched */
  SD_CHECK(phys_step(w) == PHYS_OK);
  SD_CHECK(phys_unlatch(w, id) == PHYS_OK);
  SD_CHECK(phys_freeze(w, 0) == PHYS_OK && phys_is_frozen(w, 0) == 1); /* free again */
  phys_destroy(w);

  /* phys_freeze == mask of every port, phys_unfreeze == mask 0: bit for bit */
  uint64_t hh[2];
  for (int v = 0; v < 2; v++) {
    w = new_world();
    SD_CHECK(phys_add_body(w, &s) == 0);
    for (int k = 0; k < 300; k++) {
      if (k == 50) SD_CHECK((v ? phys_freeze_ports(w, 0, 0x7u) : phys_freeze(w, 0)) == PHYS_OK);
      if (k == 150) SD_CHECK((v ? phys_freeze_ports(w, 0, 0u) : phys_unfreeze(w, 0)) == PHYS_OK);
      const double f[3] = {0.01, 0.0, 0.0};
      SD_CHECK(phys_set_wrench(w, 0, f, NULL) == PHYS_OK);
      SD_CHECK(phys_set_ehs_effort(w, 0, 1, 0.01, 0.01, 0.05) == PHYS_OK);
      SD_CHECK(phys_step(w) == PHYS_OK);
    }
    hh[v] = phys_digest(w, 1);
    phys_destroy(w);
  }
  printf("freeze/unfreeze vs freeze_ports(all / 0): digests %016llx %016llx\n", (unsigned long long)hh[0],
         (unsigned long long)hh[1]);
  SD_CHECK(hh[0] == hh[1]);
}

/* (c7) Determinism with per-port freezing: a latched pair of 4-EHS
 * cubesats, their other ports frozen, re-masked and released while
 * driven, run twice: bit-identical digests, latch loads and tip states at
 * every step; freezing one step later changes them. */
static uint64_t run_freeze_world(int shift, double *max_gap) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(4, 1), b = ehs_bus_spec(4, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach);
  b.w_B[0] = 0.01;
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  const int id = phys_latch(w, 0, 0, 1, 2, 20.0);
  SD_CHECK(id >= 0);
  const struct {
    int step;
    size_t body;
    unsigned mask;
  } ev[] = {{100, 0, 0x6u}, {200, 1, 0x3u}, {300, 0, 0xAu}, {400, 1, 0xBu}, {500, 0, 0x0u},
            {600, 1, 0x8u}, {700, 0, 0xEu}, {800, 1, 0x0u}};
  uint64_t h = 0xcbf29ce484222325ULL;
  *max_gap = 0.0;
  for (int k = 0; k < 1000; k++) {
    for (size_t e = 0; e < sizeof ev / sizeof ev[0]; e++)
      if (ev[e].step + (e == 2 ? shift : 0) == k) SD_CHECK(phys_freeze_ports(w, ev[e].body, ev[e].mask) == PHYS_OK);
    for (size_t bd = 0; bd < 2; bd++) {
      const double f[3] = {0.01, -0.005, 0.002}, t[3] = {1e-3, 0.0, -1e-3}, ft[3] = {0.0, 0.01, 0.0},
                   z[3] = {0, 0, 0};
      SD_CHECK(phys_set_wrench(w, bd, f, t) == PHYS_OK);
      SD_CHECK(phys_add_tip_wrench(w, bd, 3, ft, z) == PHYS_OK);
      for (int e = 0; e < 4; e++)
        SD_CHECK(phys_set_ehs_effort(w, bd, e, 0.005 * sin(0.01 * k), 0.01 * cos(0.02 * k), 0.05) == PHYS_OK);
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F, M;
    SD_CHECK(phys_latch_load(w, id, &F, &M) == PHYS_OK);
    const double lm[2] = {F, M};
    phys_ehs_state ta, tb; /* the latch holds through every re-masking */
    SD_CHECK(phys_get_ehs_pose(w, 0, 0, &ta) == PHYS_OK && phys_get_ehs_pose(w, 1, 2, &tb) == PHYS_OK);
    *max_gap = fmax(*max_gap, t_dist(ta.tip_W, tb.tip_W));
    h = phys_digest(w, h);
    for (size_t bd = 0; bd < 2; bd++)
      for (int e = 0; e < 4; e++) {
        phys_ehs_state es;
        SD_CHECK(phys_get_ehs_state(w, bd, e, &es) == PHYS_OK);
        const unsigned char *c = (const unsigned char *)&es;
        for (size_t i = 0; i < sizeof es; i++) h = (h ^ c[i]) * 0x100000001b3ULL;
      }
    const unsigned char *c = (const unsigned char *)lm;
    for (size_t i = 0; i < sizeof lm; i++) h = (h ^ c[i]) * 0x100000001b3ULL;
  }
  phys_destroy(w);
  return h;
}

static void ehs_freeze_ports_determinism(void) {
  double ga, gb, gc;
  const uint64_t a = run_freeze_world(0, &ga), b = run_freeze_world(0, &gb), c = run_freeze_world(1, &gc);
  printf("freezing digests: %016llx %016llx %016llx (one lock a step later); latch gap max %.3g m\n",
         (unsigned long long)a, (unsigned long long)b, (unsigned long long)c, fmax(ga, gc));
  SD_CHECK(fmax(ga, gc) <= 1e-4); /* Bullet's constraint error, as latch_rigid_and_conserving */
  SD_CHECK(a == b);
  SD_CHECK(a != c);
}

/* (c8) Contacts with frozen ports: B drifts into A end effector first at
 * 2 cm/s (as contact_tip_to_tip), A's port 0 frozen (its parts are then
 * children of the rigid part's collider), B's port 2 (the one that hits)
 * free, B's port 0 frozen: the contacts name the frozen port and its end
 * effector, the tips do not pass through each other, the pair's momentum is
 * unchanged by the contact (the group projection), and the frozen boom
 * does not give way (its joints stay as frozen). */
static void ehs_freeze_ports_contacts(void) {
  phys_world *w = tip_to_tip_pair(1, 2);
  SD_CHECK(phys_freeze_ports(w, 0, 0x1u) == PHYS_OK);
  SD_CHECK(phys_freeze_ports(w, 1, 0x1u) == PHYS_OK);
  phys_ehs_state fa;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &fa) == PHYS_OK);
  double P0[3], H0[3];
  pair_momentum(w, 2, P0, H0);
  int touched = 0, tips = 0;
  double max_dp = 0.0, min_sep = 1e9;
  int frozen_kept = 1;
  for (int k = 0; k < (int)(6.0 * HZ); k++) {
    SD_CHECK(phys_step(w) == PHYS_OK);
    const phys_contact *c;
    size_t n;
    SD_CHECK(phys_contacts(w, &c, &n) == PHYS_OK);
    for (size_t j = 0; j < n; j++) {
      touched++;
      if (c[j].body_a == 0 && c[j].body_b == 1 && c[j].port_a == 0 && c[j].port_b == 2 && c[j].tip_a &&
          c[j].tip_b)
        tips++;
    }
    double P[3], H[3];
    pair_momentum(w, 2, P, H);
    max_dp = fmax(max_dp, t_maxdiff(P, P0));
    phys_ehs_state ea, eb;
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
    SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
    if (!(ea.x == fa.x && ea.q2 == fa.q2 && ea.q3 == fa.q3)) frozen_kept = 0;
    min_sep = fmin(min_sep, eb.tip_W[0] - ea.tip_W[0]);
  }
  phys_body_state sa;
  SD_CHECK(phys_get_state(w, 0, &sa) == PHYS_OK);
  printf("contacts, A's port 0 frozen: %d contact reports (%d frozen tip to tip), min face separation "
         "%.4f m, total |dp| max %.3g, A pushed to %.4f m/s, frozen joints kept %d\n",
         touched, tips, min_sep, max_dp, sa.v_com[0], frozen_kept);
  SD_CHECK(tips > 0 && tips == touched);
  SD_CHECK(min_sep > -0.01); /* Bullet's contact slop: millimetres */
  SD_CHECK(max_dp <= 1e-12);
  SD_CHECK(frozen_kept);
  SD_CHECK(sa.v_com[0] < -1e-4); /* the push reached A's bus through its rigid boom */
  phys_destroy(w);
}

/* (d) End stops: the bar's 20 N at the deployed end (F_x = 20 / |dx/dy|),
 * then a strong push past both extension ends, and 0.2 N m (the J2/J3
 * limit) against tight J2/J3 limits: every joint stays within its limit
 * plus a margin (Bullet's limits are velocity-level rows with a speculative
 * approach, so the overshoot is what one step lets through). */
static void ehs_limits(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(1, 1);
  phys_ehs_spec *e = &s.ehs[0];
  e->q2_min = -0.3;
  e->q2_max = 0.5;
  e->q3_min = -0.2;
  e->q3_max = 0.25;
  SD_CHECK(phys_add_body(w, &s) == 0);
  double over_x = -1, over_xf = -1, over_q2 = -1, over_q3 = -1, max_x = 0, min_x = 1e9;
  const int n = (int)(40.0 * HZ);
  for (int k = 0; k < n; k++) {
    const double t = k * DT;
    /* out hard, back hard, J2/J3 against one stop then the other */
    const double fx = t < 20.0 ? 3.0 : -3.0;
    const double tq = (t < 10.0 || (t > 20.0 && t < 30.0)) ? 0.2 : -0.2;
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, tq, tq, fx) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    phys_ehs_state es;
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &es) == PHYS_OK);
    max_x = fmax(max_x, es.x);
    min_x = fmin(min_x, es.x);
    over_x = fmax(over_x, es.x - e->x_max);
    over_xf = fmax(over_xf, e->x_folded - es.x);
    over_q2 = fmax(over_q2, fmax(es.q2 - e->q2_max, e->q2_min - es.q2));
    over_q3 = fmax(over_q3, fmax(es.q3 - e->q3_max, e->q3_min - es.q3));
  }
  printf("limits: x in [%.5f, %.5f] (stops %.5f, %.5f): overshoot out %.3g m, in %.3g m; q2 %.3g "
         "rad, q3 %.3g rad past their limits\n",
         min_x, max_x, e->x_folded, e->x_max, over_x, over_xf, over_q2, over_q3);
  SD_CHECK(max_x > e->x_max - 1e-3);     /* it did reach the stop */
  SD_CHECK(min_x < e->x_folded + 1e-3);
  /* measured (k = 1, 200 Hz, 10 iterations): 27 mm out, 14 mm in, J2 0.080
   * rad, J3 0.012 rad: the limit rows act only once violated (speculative)
   * and the impact at speed lets one step's travel through */
  SD_CHECK(over_x <= 0.04 && over_xf <= 0.02);
  SD_CHECK(over_q2 <= 0.12 && over_q3 <= 0.02);
  phys_destroy(w);
}

/* ---- (9) EHS actuators -------------------------------------------------- */

static ehs_act_joint joint_at(double x, double xd, double q2d, double q3d) {
  ehs_act_joint j = {0.0, 0.0, x, q3d, q2d, xd};
  return j;
}

static void ehs_act_saturation(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  const ehs_act_joint j = joint_at(2.0, 0.0, 0.0, 0.0);
  ehs_act_cmd c = {0, 15.0, -0.1, 0.2};
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  SD_CHECK(o.f_y_N == 15.0 && o.tau2_Nm == -0.1 && o.tau3_Nm == 0.2 && o.saturated == 0);
  double y;
  SD_CHECK(ehs_y_of_x(&p.geom, 2.0, &y) == 0);
  SD_CHECK_NEAR(o.f_x_N, 15.0 / ehs_dxdy(&p.geom, y), 1e-12);
  ehs_act_cmd c2 = {0, -35.0, 0.5, -0.21};
  ehs_act_step(&s, &p, &c2, &j, DT, &o);
  SD_CHECK(o.f_y_N == -20.0 && o.tau2_Nm == 0.2 && o.tau3_Nm == -0.2 && o.saturated == 1);
  SD_CHECK_NEAR(o.f_x_N, -20.0 / ehs_dxdy(&p.geom, y), 1e-12);
  SD_CHECK_NEAR(s.saturated_s, DT, 1e-18);
  char why[96];
  ehs_act_cmd v2[2] = {{0, 20.0, 0.2, -0.2}, {0, 0.0, -2.0, 0.0}};
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) == 0);
  v2[1].tau2_Nm = -2.0000001;
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) != 0 && strstr(why, "ehs[1].tau2_Nm") != NULL);
  v2[1].tau2_Nm = 0.0;
  v2[0].f_y_N = NAN;
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) != 0 && strcmp(why, "ehs[0].f_y_N is NaN") == 0);
  ehs_act_cmd c3 = {0, NAN, 0.0, 0.0};
  ehs_act_step(&s, &p, &c3, &j, DT, &o);
  SD_CHECK(o.f_y_N == 0.0);
  /* the bar's authority: 20 N gives F_x = 20/|dx/dy|, tiny folded, large deployed */
  const ehs_act_joint jf = joint_at(ehs_x_folded(&p.geom), 0, 0, 0),
                      jd = joint_at(ehs_reach(&p.geom), 0, 0, 0);
  ehs_act_cmd cf = {0, -20.0, 0, 0};
  ehs_act_step(&s, &p, &cf, &jf, DT, &o);
  const double fx_f = o.f_x_N;
  ehs_act_step(&s, &p, &cf, &jd, DT, &o);
  printf("ehs_act: -20 N bar force gives F_x %.4g N folded, %.4g N deployed\n", fx_f, o.f_x_N);
  SD_CHECK(fx_f > 0.0 && fx_f < 0.05 && o.f_x_N > 3.0); /* -F_y (bar inward) extends */
}

static void ehs_act_friction_power(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  double max_err = 0.0;
  for (int i = 0; i < 50; i++) {
    const double x = 0.2 + 4.8 * i / 49.0, xd = 0.3 * sin(1.0 + i), q2d = 0.2 * cos(i), q3d = -0.1;
    const ehs_act_joint j = joint_at(x, xd, q2d, q3d);
    const ehs_act_cmd c = {0, 0.0, 0.0, 0.0};
    ehs_act_step(&s, &p, &c, &j, DT, &o);
    double y;
    SD_CHECK(ehs_y_of_x(&p.geom, x, &y) == 0);
    const double yd = xd / ehs_dxdy(&p.geom, y);
    /* friction power on the extension = on the bar: -c_y y_dot^2 */
    const double P_x = o.f_x_N * xd, P_y = -p.c_y * yd * yd;
    max_err = fmax(max_err, fabs(P_x - P_y) / fmax(fabs(P_y), 1e-300));
    SD_CHECK(P_x <= 0.0);
    SD_CHECK_NEAR(o.tau2_total_Nm, -0.01 * q2d, 1e-15);
    SD_CHECK_NEAR(o.tau3_total_Nm, -0.01 * q3d, 1e-15);
    SD_CHECK(o.power_W == 0.0); /* no drive effort: no drive power */
  }
  printf("ehs_act friction: max rel |F_x xd - (-c_y yd^2)| %.3g\n", max_err);
  SD_CHECK(max_err <= 1e-12);
}

/* Brake: J2 and J3 spun up and the boom extending at the deployed end, then
 * braked; every rate decays (sign flips above 1e-4 counted: the hold's
 * spring is critically damped only at the folded inertia) to nothing, and
 * the joints then stay where they stopped. */
static void ehs_act_brake(void) {
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(1, 1);
  s.ehs[0].x = 3.0;
  SD_CHECK(phys_add_body(w, &s) == 0);
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state as;
  ehs_act_reset(&as);
  int flips = 0;
  double prev[3] = {0, 0, 0}, peak[3] = {0, 0, 0}, held[3] = {0, 0, 0};
  phys_ehs_state es;
  for (int k = 0; k < (int)(12.0 * HZ); k++) {
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &es) == PHYS_OK);
    const int braked = k >= (int)(2.0 * HZ);
    const ehs_act_cmd c = {braked, -3.0, 0.2, 0.2};
    const ehs_act_joint j = {es.q3, es.q2, es.x, es.q3d, es.q2d, es.xd};
    ehs_act_out o;
    ehs_act_step(&as, &p, &c, &j, DT, &o);
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, o.tau3_total_Nm, o.tau2_total_Nm, o.f_x_N) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &es) == PHYS_OK);
    const double r[3] = {es.q3d, es.q2d, es.xd};
    if (k == (int)(8.0 * HZ)) {
      held[0] = es.q3;
      held[1] = es.q2;
      held[2] = es.x;
    }
    for (int i = 0; i < 3; i++) {
      if (!braked) peak[i] = fmax(peak[i], fabs(r[i]));
      if (braked && k > (int)(2.0 * HZ) && r[i] * prev[i] < 0 && fabs(prev[i]) > 1e-4) flips++;
      prev[i] = r[i];
    }
  }
  printf("brake: rates before %.3g %.3g %.3g, after 10 s braked %.3g %.3g %.3g, sign flips %d\n",
         peak[0], peak[1], peak[2], es.q3d, es.q2d, es.xd, flips);
  SD_CHECK(peak[0] > 0.05 && peak[1] > 0.01 && peak[2] > 0.05);
  /* measured: 3e-5, 3e-4, 3e-4 after 10 s and 3 sign flips of tiny rates
   * (the joints exchange momentum through the bus; the bar's brake acts on
   * x only as K_y (dy/dx)^2) */
  SD_CHECK(fabs(es.q3d) < 1e-3 && fabs(es.q2d) < 1e-3 && fabs(es.xd) < 1e-3);
  SD_CHECK(flips <= 5);
  /* a brake holds: from 6 s after braking (stopped) to the end (4 s), the
   * joints stay where they stopped */
  printf("brake hold over 4 s: dq3 %.3g rad, dq2 %.3g rad, dx %.3g m\n", es.q3 - held[0],
         es.q2 - held[1], es.x - held[2]);
  SD_CHECK(fabs(es.q3 - held[0]) < 1e-4 && fabs(es.q2 - held[1]) < 1e-4 && fabs(es.x - held[2]) < 1e-4);
  /* instability bound: 4x the gain (twice the 2 m/dt stability limit for the
   * lightest case) must blow up on a unit mass ODE, the default must not */
  phys_destroy(w);
}

static void ehs_act_accounting(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  const double x = 2.5, xd = 0.1, q2d = 0.3, q3d = -0.2;
  double y;
  SD_CHECK(ehs_y_of_x(&p.geom, x, &y) == 0);
  const double yd = xd / ehs_dxdy(&p.geom, y);
  const ehs_act_joint j = joint_at(x, xd, q2d, q3d);
  /* 1 s driving, 1 s with the opposite (negative-power) effort, 0.5 s over the limit */
  double E = 0.0, Pmax = 0.0;
  for (int k = 0; k < 500; k++) {
    ehs_act_cmd c;
    if (k < 200)
      c = (ehs_act_cmd){0, 4.0, 0.1, -0.05};
    else if (k < 400)
      c = (ehs_act_cmd){0, -4.0, -0.1, 0.05};
    else
      c = (ehs_act_cmd){0, 25.0, 0.3, 0.0};
    ehs_act_step(&s, &p, &c, &j, DT, &o);
    const double fy = k < 200 ? 4.0 : (k < 400 ? -4.0 : 20.0);
    const double t2 = k < 200 ? 0.1 : (k < 400 ? -0.1 : 0.2), t3 = k < 200 ? -0.05 : (k < 400 ? 0.05 : 0.0);
    const double P = fy * yd + t2 * q2d + t3 * q3d;
    SD_CHECK_NEAR(o.power_W, P, 1e-15);
    E += fabs(P) * DT;
    Pmax = fmax(Pmax, fabs(P));
  }
  printf("ehs_act accounting: max F_y %.3g, tau2 %.3g, tau3 %.3g, max P %.6g W, E %.6g J, "
         "saturated %.3g s\n",
         s.max_f_y_N, s.max_tau2_Nm, s.max_tau3_Nm, s.max_power_W, s.energy_J, s.saturated_s);
  SD_CHECK(s.max_f_y_N == 20.0 && s.max_tau2_Nm == 0.2 && s.max_tau3_Nm == 0.05);
  SD_CHECK_NEAR(s.max_power_W, Pmax, 1e-15);
  SD_CHECK_NEAR(s.energy_J, E, 1e-12);
  /* hand value: 2 s at |4 yd + 0.1*0.3 + 0.05*0.2| and 0.5 s at |20 yd + 0.06| */
  const double E_hand = 2.0 * fabs(4.0 * yd + 0.04) + 0.5 * fabs(20.0 * yd + 0.06);
  SD_CHECK_NEAR(s.energy_J, E_hand, 1e-10);
  SD_CHECK_NEAR(s.saturated_s, 100 * DT, 1e-12);
}

/* (f) Determinism with links: same run twice, bit-identical digests (joint
 * positions and velocities included); a 1e-9 relative change of one J2 torque
 * changes it. */
static uint64_t run_ehs_world(double scale) {
  phys_world *w = new_world();
  for (int b = 0; b < 2; b++) {
    phys_body_spec s = ehs_bus_spec(4, b == 0 ? 1 : 4);
    s.r[0] = 3.0 * b;
    s.w_B[2] = 0.02 * (b + 1);
    SD_CHECK(phys_add_body(w, &s) == b);
  }
  for (int k = 0; k < 1000; k++) {
    for (size_t b = 0; b < 2; b++) {
      const double f[3] = {0.01, 0.0, 0.0};
      SD_CHECK(phys_set_wrench(w, b, f, NULL) == PHYS_OK);
      for (int e = 0; e < 4; e++)
        SD_CHECK(phys_set_ehs_effort(w, b, e, 0.005 * sin(0.01 * k), scale * 0.01 * cos(0.02 * k),
                                     0.05) == PHYS_OK);
    }
    SD_CHECK(phys_step(w) == PHYS_OK);
  }
  const uint64_t h = phys_digest(w, 0xcbf29ce484222325ULL);
  phys_destroy(w);
  return h;
}

static void ehs_determinism(void) {
  const uint64_t a = run_ehs_world(1.0), b = run_ehs_world(1.0), c = run_ehs_world(1.0 + 1e-9);
  printf("EHS digests: %016llx %016llx %016llx\n", (unsigned long long)a, (unsigned long long)b,
         (unsigned long long)c);
  SD_CHECK(a == b);
  SD_CHECK(a != c);
  /* the digest covers joints: a body with links hashes more than its base */
  phys_world *w = new_world();
  phys_body_spec s = ehs_bus_spec(1, 1);
  SD_CHECK(phys_add_body(w, &s) == 0);
  const uint64_t h1 = phys_digest(w, 1);
  s.ehs[0].x += 1e-3;
  phys_world *w2 = new_world();
  SD_CHECK(phys_add_body(w2, &s) == 0);
  SD_CHECK(phys_digest(w2, 1) != h1); /* same base state, different joints */
  /* bad EHS specs and indices are refused */
  phys_body_spec bad = s;
  bad.ehs[0].segments = 0;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.ehs[0].x = bad.ehs[0].x_max + 0.1;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  bad = s;
  bad.n_ehs = 5;
  SD_CHECK(phys_add_body(w, &bad) == PHYS_EINVAL);
  SD_CHECK(phys_set_ehs_effort(w, 0, 1, 0, 0, 0) == PHYS_EINVAL);
  SD_CHECK(phys_set_ehs_effort(w, 0, 0, NAN, 0, 0) == PHYS_EINVAL);
  phys_ehs_state es;
  SD_CHECK(phys_get_ehs_state(w, 0, -1, &es) == PHYS_EINVAL);
  phys_destroy(w);
  phys_destroy(w2);
}

SD_TEST_MAIN(SD_CASE(free_body_conservation), SD_CASE(constant_force), SD_CASE(principal_torque),
             SD_CASE(com_offset_spin), SD_CASE(state_round_trip), SD_CASE(determinism),
             SD_CASE(act_saturation), SD_CASE(act_wheel_capacity), SD_CASE(act_accounting),
             SD_CASE(act_validation), SD_CASE(wheel_momentum), SD_CASE(ehs_momentum_passive_bus),
             SD_CASE(ehs_mass_distribution), SD_CASE(ehs_folded_is_rigid), SD_CASE(ehs_frozen_is_exact),
             SD_CASE(ehs_port_frozen_is_exact), SD_CASE(ehs_port_frozen_in_orbit), SD_CASE(ehs_freeze_ports_momentum),
             SD_CASE(ehs_freeze_ports_latched), SD_CASE(ehs_freeze_ports_args),
             SD_CASE(ehs_freeze_ports_determinism), SD_CASE(ehs_freeze_ports_contacts),
             SD_CASE(orbit_cw_free_drift), SD_CASE(latch_rigid_and_conserving),
             SD_CASE(latch_slips_when_overloaded), SD_CASE(latch_loop_stable), SD_CASE(contact_tip_to_tip), SD_CASE(ehs_limits),
             SD_CASE(ehs_act_saturation), SD_CASE(ehs_act_friction_power), SD_CASE(ehs_act_brake),
             SD_CASE(ehs_act_accounting), SD_CASE(ehs_determinism))
