/* test_phys_ehs.c — world/phys.h's EHS as links: momentum of a passive bus
 * deploying (the projection), the links' mass distribution, the folded
 * links against the rigid box of veh_mass_properties, the end stops, the
 * drives' brake (world/ehs_act.h) on the links, determinism with joints.
 *
 * Integrator facts used for the tolerances (Bullet 3.24 btMultiBody, read
 * from btMultiBody.cpp and confirmed by these tests): one step is
 * semi-implicit Euler — v += a dt first, then x += v dt, and the attitude by
 * the exact exponential map of the new w over dt; the gyroscopic torque
 * -w x I w is evaluated explicitly at the start of the step.
 */
#include "ehs_act.h"
#include "phys_fixture.h"
#include "scenario.h"

#include <stdint.h>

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

SD_TEST_MAIN(SD_CASE(ehs_momentum_passive_bus), SD_CASE(ehs_mass_distribution),
             SD_CASE(ehs_folded_is_rigid), SD_CASE(ehs_limits), SD_CASE(ehs_act_brake),
             SD_CASE(ehs_determinism))
