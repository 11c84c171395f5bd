/* test_phys_body.c — world/phys.h for rigid cubesats: a free body's
 * momenta and energy, constant force and torque, the COM offset from the
 * bus origin, the state round trip and bad specs, determinism, bus plus
 * wheels (world/act.h), and the CW orbit field; against conservation laws
 * and closed-form solutions, never numbers copied from a previous run.
 *
 * Integrator facts used for the tolerances (Bullet 3.24 btMultiBody, read
 * from btMultiBody.cpp and confirmed by these tests): one step is
 * semi-implicit Euler — v += a dt first, then x += v dt, and the attitude by
 * the exact exponential map of the new w over dt; the gyroscopic torque
 * -w x I w is evaluated explicitly at the start of the step.
 */
#include "phys_fixture.h"

#include <stdint.h>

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
  SD_CHECK(max_err <= 1e-3); /* 1 mm over an orbit; measured ~1e-7 */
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

SD_TEST_MAIN(SD_CASE(free_body_conservation), SD_CASE(constant_force), SD_CASE(principal_torque),
             SD_CASE(com_offset_spin), SD_CASE(state_round_trip), SD_CASE(determinism),
             SD_CASE(wheel_momentum), SD_CASE(orbit_cw_free_drift))
