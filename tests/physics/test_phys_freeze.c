/* test_phys_freeze.c — world/phys.h's freezing (phys_freeze,
 * phys_freeze_ports): a frozen cubesat or port against the same one braked
 * (ehs_act), in free space and in orbit; momentum across the locks, with
 * latches and contacts; the argument checks; determinism.
 */
#include "ehs_act.h"
#include "phys_fixture.h"

#include <float.h>
#include <stdint.h>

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

SD_TEST_MAIN(SD_CASE(ehs_frozen_is_exact), SD_CASE(ehs_port_frozen_is_exact),
             SD_CASE(ehs_port_frozen_in_orbit), SD_CASE(ehs_freeze_ports_momentum),
             SD_CASE(ehs_freeze_ports_latched), SD_CASE(ehs_freeze_ports_args),
             SD_CASE(ehs_freeze_ports_determinism), SD_CASE(ehs_freeze_ports_contacts))
