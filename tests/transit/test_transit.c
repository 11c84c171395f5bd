/* test_transit.c — planner-flown transits (agents/gnc/transit.h).
 *
 * The references are checked against physics, not against the module's own
 * numbers: an independent RK4 integration of the Clohessy-Wiltshire
 * equations (docs/physics.md, Orbit and gravity gradient), the CW force balance of a
 * body at rest, the obstacles' geometry (distance to each core computed
 * here), and the closed-form discrete minimum-effort transfer in free space.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sd_test.h"
#include "transit.h"

#define N_ORBIT 1.107e-3 /* [rad/s] 500 km */
#define TICK_NS 100000000LL /* 10 Hz control tick */

static tr_state g_s, g_s2;

/* ---- independent physics ---------------------------------------------------- */

/* CW with thrust acceleration u (docs/physics.md, Orbit and gravity gradient). */
static void cw_f(double n, const double x[6], const double u[3], double d[6]) {
  d[0] = x[3];
  d[1] = x[4];
  d[2] = x[5];
  d[3] = 3.0 * n * n * x[0] + 2.0 * n * x[4] + u[0];
  d[4] = -2.0 * n * x[3] + u[1];
  d[5] = -n * n * x[2] + u[2];
}

static void rk4(double n, double h, const double u[3], double x[6]) {
  double k1[6], k2[6], k3[6], k4[6], y[6];
  cw_f(n, x, u, k1);
  for (int i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k1[i];
  cw_f(n, y, u, k2);
  for (int i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k2[i];
  cw_f(n, y, u, k3);
  for (int i = 0; i < 6; i++) y[i] = x[i] + h * k3[i];
  cw_f(n, y, u, k4);
  for (int i = 0; i < 6; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static double dist3(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

/* Distance of p from the core of o (point, or segment a-b). */
static double core_dist(const pl_obstacle *o, const double p[3]) {
  if (o->kind == PL_SPHERE) return dist3(p, o->a);
  double ab[3], ap[3], l2 = 0.0, s = 0.0;
  for (int i = 0; i < 3; i++) {
    ab[i] = o->b[i] - o->a[i];
    ap[i] = p[i] - o->a[i];
    l2 += ab[i] * ab[i];
    s += ap[i] * ab[i];
  }
  s = l2 > 0.0 ? s / l2 : 0.0;
  if (s < 0.0) s = 0.0;
  if (s > 1.0) s = 1.0;
  double c[3];
  for (int i = 0; i < 3; i++) c[i] = o->a[i] + s * ab[i];
  return dist3(p, c);
}

/* Distance of p from the segment a-b (for the straight-line checks). */
static double seg_dist(const double a[3], const double b[3], const double p[3]) {
  pl_obstacle o = {PL_CAPSULE, {a[0], a[1], a[2]}, {b[0], b[1], b[2]}, 0.0};
  return core_dist(&o, p);
}

/* RK4 of the plan flown from its knot 0 with u_k held over step k (h = dt /
 * sub); x_end the state at T. */
static void rk4_plan(const pl_result *r, int sub, double x_end[6]) {
  double x[6];
  memcpy(x, r->x[0], sizeof x);
  for (int k = 0; k < r->n; k++)
    for (int j = 0; j < sub; j++) rk4(r->n_radps, r->dt_s / sub, r->u[k], x);
  memcpy(x_end, x, sizeof x);
}

/* Smallest clearance of the sampled reference (every tick) from the
 * obstacles, core distance minus radius minus extra. */
static double min_clearance(const tr_state *s, int64_t t0, int64_t t1, const pl_obstacle *obs,
                            int n, double extra, double *t_at) {
  double worst = INFINITY;
  for (int64_t t = t0; t <= t1; t += TICK_NS) {
    traj_ref r;
    if (tr_ref(s, t, &r) != 0) return -INFINITY;
    for (int j = 0; j < n; j++) {
      const double c = core_dist(&obs[j], r.p) - obs[j].radius_m - extra;
      if (c < worst) {
        worst = c;
        if (t_at) *t_at = (double)(t - t0) * 1e-9;
      }
    }
  }
  return worst;
}

static int ref_finite(const traj_ref *r) {
  for (int i = 0; i < 3; i++)
    if (!isfinite(r->p[i]) || !isfinite(r->v[i]) || !isfinite(r->a[i])) return 0;
  return 1;
}

/* ---- cases ---------------------------------------------------------------- */

static void ref_matches_cw(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {2.0, -3.0, 1.0, 0.01, -0.005, 0.002};
  const double xg[6] = {-4.0, 25.0, 3.0, 0.0, 0.0, 0.0};
  /* one bus off to the side, so the plan bends */
  const pl_obstacle ob = {PL_SPHERE, {-2.0, 11.0, 2.5}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const int64_t t0 = 123456789;
  const int e = tr_start(&g_s, &p, t0, x0, xg, 400.0, NULL, &ob, 1);
  SD_CHECK(e == 0);
  const pl_result *r = tr_plan(&g_s);
  SD_CHECK(r != NULL);
  if (r == NULL) return;
  SD_CHECK(r->n == 100 && r->dt_s == 4.0);
  SD_CHECK(memcmp(r->x[0], x0, sizeof x0) == 0);

  /* Knots exactly. */
  double kmax = 0.0;
  for (int k = 0; k < r->n; k++) {
    traj_ref ref;
    SD_CHECK(tr_ref(&g_s, t0 + (int64_t)k * 4000000000LL, &ref) == 0);
    for (int i = 0; i < 3; i++) {
      kmax = fmax(kmax, fabs(ref.p[i] - r->x[k][i]));
      kmax = fmax(kmax, fabs(ref.v[i] - r->x[k][3 + i]));
      SD_CHECK(ref.a[i] == r->u[k][i]);
    }
    SD_CHECK(ref.done == 0);
  }
  /* The last knot, just before the end (propagated over dt - 1 ns). */
  traj_ref last;
  SD_CHECK(tr_ref(&g_s, t0 + 400000000000LL - 1, &last) == 0);
  double kend = 0.0;
  for (int i = 0; i < 3; i++) kend = fmax(kend, fabs(last.p[i] - r->x[r->n][i]));
  printf("knots: max |ref - knot| = %.3g (p, v); last knot %.3g m (1 ns before)\n", kmax, kend);
  SD_CHECK(kmax <= 1e-9);
  SD_CHECK(kend <= 1e-9 + 1e-9 * 0.1); /* 1 ns of motion at < 0.1 m/s */

  /* Between the knots: RK4 of the CW equations (h = 0.02 s) from x0 with the
   * plan's u, compared at every 0.1 s tick. */
  double x[6];
  memcpy(x, x0, sizeof x);
  double ep = 0.0, ev = 0.0;
  int bad_a = 0;
  const int sub = 5; /* RK4 steps per tick */
  for (int tick = 0; tick < 4000; tick++) {
    traj_ref ref;
    SD_CHECK(tr_ref(&g_s, t0 + (int64_t)tick * TICK_NS, &ref) == 0);
    for (int i = 0; i < 3; i++) {
      ep = fmax(ep, fabs(ref.p[i] - x[i]));
      ev = fmax(ev, fabs(ref.v[i] - x[3 + i]));
    }
    const int k = tick / 40; /* 40 ticks per 4 s step */
    for (int i = 0; i < 3; i++)
      if (ref.a[i] != r->u[k][i]) bad_a++;
    for (int j = 0; j < sub; j++) rk4(N_ORBIT, 0.1 / sub, r->u[k], x);
  }
  double eg = dist3(x, xg), egv = sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
  printf("RK4 vs ref over 4000 ticks: max |dp| %.3g m, |dv| %.3g m/s; RK4 end: %.3g m, %.3g m/s "
         "from the goal\n",
         ep, ev, eg, egv);
  SD_CHECK(bad_a == 0);
  SD_CHECK(ep <= 1e-8);
  SD_CHECK(ev <= 1e-10);
  SD_CHECK(eg <= p.pl.goal_tol_m);
  SD_CHECK(egv <= p.pl.goal_tol_mps);
  tr_fini(&g_s);
}

static void free_space_rest_to_rest(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {5.0, -10.0, 2.0, 0, 0, 0};
  const double xg[6] = {-3.0, 12.0, -1.0, 0, 0, 0};
  const double qh[4] = {0.5, 0.5, 0.5, 0.5};
  const int64_t t0 = 5000000000LL, T_ns = 300000000000LL;
  SD_CHECK(tr_start(&g_s, &p, t0, x0, xg, 300.0, qh, NULL, 0) == 0);
  tr_info inf;
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  SD_CHECK(inf.have_plan == 1 && inf.fallback == TR_FB_NONE && inf.plan_success == 1);
  SD_CHECK(inf.n_steps == 75); /* ceil(300 / 4) */
  const pl_result *r = tr_plan(&g_s);
  SD_CHECK(r != NULL);
  if (r == NULL) return;

  /* Thrust box and the attitude hold over the whole plan. */
  double amax = 0.0;
  for (int64_t t = t0; t < t0 + T_ns; t += TICK_NS) {
    traj_ref ref;
    SD_CHECK(tr_ref(&g_s, t, &ref) == 0);
    for (int i = 0; i < 3; i++) amax = fmax(amax, fabs(ref.a[i]));
    if (t == t0) {
      SD_CHECK(memcmp(ref.q, qh, sizeof qh) == 0);
      SD_CHECK(ref.w_B[0] == 0.0 && ref.dw_B[2] == 0.0);
    }
  }
  SD_CHECK(amax <= p.pl.u_max_mps2 * (1.0 + 1e-12));

  /* Arrival under the true dynamics: RK4 of the plan. */
  double xe[6];
  rk4_plan(r, 100, xe);
  const double ep = dist3(xe, xg), ev = sqrt(xe[3] * xe[3] + xe[4] * xe[4] + xe[5] * xe[5]);
  traj_ref before, end, after;
  SD_CHECK(tr_ref(&g_s, t0 + T_ns - 1, &before) == 0);
  SD_CHECK(tr_ref(&g_s, t0 + T_ns, &end) == 0);
  SD_CHECK(tr_ref(&g_s, t0 + T_ns + 1000000000000LL, &after) == 0);
  printf("arrival (RK4 of the plan): %.3g m, %.3g m/s; ref 1 ns before the end %.3g m; max |a| "
         "%.4g of %.4g m/s^2\n",
         ep, ev, dist3(before.p, xg), amax, p.pl.u_max_mps2);
  SD_CHECK(ep <= p.pl.goal_tol_m && ev <= p.pl.goal_tol_mps);
  SD_CHECK(before.done == 0 && dist3(before.p, xg) <= p.pl.goal_tol_m);
  SD_CHECK(end.done == 1 && after.done == 1);
  SD_CHECK(memcmp(end.p, xg, sizeof end.p) == 0 && end.v[0] == 0.0 && end.v[1] == 0.0 &&
           end.v[2] == 0.0);

  /* Hold: the CW force balance at rest, x'' = 3n^2 x + u_x = 0, y'' = u_y = 0,
   * z'' = -n^2 z + u_z = 0 ... */
  double d[6], xr[6] = {after.p[0], after.p[1], after.p[2], 0, 0, 0};
  cw_f(N_ORBIT, xr, after.a, d);
  printf("hold: a = (%.6g, %.6g, %.6g) m/s^2, residual (%.3g, %.3g, %.3g)\n", after.a[0],
         after.a[1], after.a[2], d[3], d[4], d[5]);
  SD_CHECK(fabs(d[3]) <= 1e-18 && fabs(d[4]) <= 1e-18 && fabs(d[5]) <= 1e-18);
  /* ... and holding it for 1000 s (RK4) keeps the bus there; without it the
   * bus drifts by 3/2 n^2 x t^2 ~ 2.8 m radially. */
  double xh[6];
  memcpy(xh, xr, sizeof xh);
  for (int j = 0; j < 10000; j++) rk4(N_ORBIT, 0.1, after.a, xh);
  printf("hold for 1000 s: drift %.3g m\n", dist3(xh, xg));
  SD_CHECK(dist3(xh, xg) <= 1e-9);
  tr_fini(&g_s);
}

/* tr_obstacles_from against the geometry of Table I and ehs_geom.h. */
static void obstacles_from_partners(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  /* The folded tip lies in its box: between the bus face (x = 0.12315 m)
   * and the box's outer face (0.32315 m), within the box's y half. */
  for (int port = 0; port < 4; port++) {
    const double sx = port < 2 ? 1.0 : -1.0, sy = port % 2 == 0 ? 1.0 : -1.0;
    const double *f = p.tip_folded_B[port];
    SD_CHECK(sx * f[0] > 0.12315 && sx * f[0] < 0.32315);
    SD_CHECK(sy * f[1] > 0.0 && sy * f[1] < 0.12251);
    SD_CHECK(f[2] == 0.0);
    SD_CHECK(sqrt(f[0] * f[0] + f[1] * f[1]) < PL_BUS_FOLDED_RADIUS_M);
  }
  printf("folded tip port 0: (%.5f, %.5f, %.5f) m body\n", p.tip_folded_B[0][0],
         p.tip_folded_B[0][1], p.tip_folded_B[0][2]);

  /* Partner A yawed +90 deg (body x -> LVLH y): port 0 folded, port 1
   * extended 2 m, port 2 moved 0.2 m toward the bus centre (not deployed),
   * port 3 moved 0.35 m along z (deployed). */
  tr_partner pt[3];
  memset(pt, 0, sizeof pt);
  const double c = sqrt(0.5);
  pt[0].valid = 1;
  pt[0].r_LVLH[0] = 10.0;
  pt[0].r_LVLH[1] = -2.0;
  pt[0].r_LVLH[2] = 1.0;
  pt[0].q_LVLH_B[0] = c;
  pt[0].q_LVLH_B[3] = c;
  pt[0].n_ports = 4;
  for (int port = 0; port < 4; port++) {
    const double *f = p.tip_folded_B[port];
    const double fl[3] = {-f[1], f[0], f[2]}; /* Rz(90 deg) f */
    for (int i = 0; i < 3; i++) pt[0].tip_LVLH[port][i] = pt[0].r_LVLH[i] + fl[i];
  }
  pt[0].tip_LVLH[1][1] += 2.0;
  {
    double toward[3];
    for (int i = 0; i < 3; i++) toward[i] = pt[0].r_LVLH[i] - pt[0].tip_LVLH[2][i];
    const double l = sqrt(toward[0] * toward[0] + toward[1] * toward[1] + toward[2] * toward[2]);
    for (int i = 0; i < 3; i++) pt[0].tip_LVLH[2][i] += 0.2 * toward[i] / l;
  }
  pt[0].tip_LVLH[3][2] += 0.35;
  /* B: no valid estimate (NaN fields, must be ignored). */
  pt[1].valid = 0;
  pt[1].r_LVLH[0] = NAN;
  pt[1].n_ports = 99;
  /* C: no EHS. */
  pt[2].valid = 1;
  pt[2].r_LVLH[1] = 7.0;
  pt[2].q_LVLH_B[0] = 2.0; /* not normalised: fine */

  pl_obstacle obs[8];
  int n = -1;
  SD_CHECK(tr_obstacles_from(&p, pt, 3, obs, 8, &n) == 0);
  SD_CHECK(n == 4);
  if (n != 4) return;
  SD_CHECK(obs[0].kind == PL_SPHERE && obs[0].radius_m == PL_BUS_FOLDED_RADIUS_M);
  SD_CHECK(memcmp(obs[0].a, pt[0].r_LVLH, sizeof obs[0].a) == 0);
  SD_CHECK(obs[1].kind == PL_CAPSULE && obs[1].radius_m == 0.05);
  SD_CHECK(memcmp(obs[1].a, pt[0].r_LVLH, sizeof obs[1].a) == 0);
  SD_CHECK(memcmp(obs[1].b, pt[0].tip_LVLH[1], sizeof obs[1].b) == 0);
  SD_CHECK(obs[2].kind == PL_CAPSULE && memcmp(obs[2].b, pt[0].tip_LVLH[3], sizeof obs[2].b) == 0);
  SD_CHECK(obs[3].kind == PL_SPHERE && obs[3].a[1] == 7.0);
  /* The same tips with the attitude ignored (identity) would be far from
   * the folded positions: every port deployed. */
  tr_partner wrong = pt[0];
  wrong.q_LVLH_B[0] = 1.0;
  wrong.q_LVLH_B[3] = 0.0;
  SD_CHECK(tr_obstacles_from(&p, &wrong, 1, obs, 8, &n) == 0 && n == 5);
  /* Too small an output. */
  SD_CHECK(tr_obstacles_from(&p, pt, 3, obs, 3, &n) == TR_ETOOMANY && n == 4);
  /* NaN in a valid partner, zero quaternion, bad counts. */
  tr_partner bad = pt[0];
  bad.tip_LVLH[3][0] = INFINITY;
  SD_CHECK(tr_obstacles_from(&p, &bad, 1, obs, 8, &n) == TR_ENONFINITE);
  bad = pt[0];
  memset(bad.q_LVLH_B, 0, sizeof bad.q_LVLH_B);
  SD_CHECK(tr_obstacles_from(&p, &bad, 1, obs, 8, &n) == TR_EINVAL);
  bad = pt[0];
  bad.n_ports = 5;
  SD_CHECK(tr_obstacles_from(&p, &bad, 1, obs, 8, &n) == TR_EINVAL);
  SD_CHECK(tr_obstacles_from(&p, pt, -1, obs, 8, &n) == TR_EINVAL);
  SD_CHECK(tr_obstacles_from(&p, NULL, 1, obs, 8, &n) == TR_EINVAL);
  SD_CHECK(tr_obstacles_from(&p, pt, 3, obs, 8, NULL) == TR_EINVAL);
  SD_CHECK(tr_obstacles_from(NULL, pt, 3, obs, 8, &n) == TR_EINVAL);
}

/* Five partner buses and two deployed booms across the straight line. */
static int swarm(const tr_params *p, pl_obstacle *obs, int cap) {
  static const double bus[5][3] = {
      {0.3, 5.0, 0.2}, {-0.5, 10.0, -0.4}, {2.0, 15.0, 0.0}, {0.4, 20.0, 0.3}, {0.0, 25.0, -2.0}};
  tr_partner pt[6];
  memset(pt, 0, sizeof pt);
  for (int j = 0; j < 5; j++) {
    pt[j].valid = 1;
    memcpy(pt[j].r_LVLH, bus[j], sizeof bus[j]);
    pt[j].q_LVLH_B[0] = 1.0;
    pt[j].n_ports = 2;
    for (int port = 0; port < 2; port++)
      for (int i = 0; i < 3; i++) pt[j].tip_LVLH[port][i] = bus[j][i] + p->tip_folded_B[port][i];
  }
  /* boom of partner 3 across the line in -x (J2 swung), of partner 5 up in +z */
  pt[2].tip_LVLH[1][0] = -2.0;
  pt[2].tip_LVLH[1][1] = 15.0;
  pt[2].tip_LVLH[1][2] = 0.0;
  pt[4].tip_LVLH[0][0] = 0.0;
  pt[4].tip_LVLH[0][1] = 25.0;
  pt[4].tip_LVLH[0][2] = 2.0;
  pt[5].valid = 0; /* a partner with no estimate */
  int n = 0;
  return tr_obstacles_from(p, pt, 6, obs, cap, &n) == 0 ? n : -1;
}

static void keepout_with_swarm(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  pl_obstacle obs[PL_MAX_OBSTACLES];
  const int n = swarm(&p, obs, PL_MAX_OBSTACLES);
  SD_CHECK(n == 7);
  if (n != 7) return;
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {0, 30.0, 0, 0, 0, 0};
  const double r_ko = p.pl.margin_m + sqrt(3.0) * p.pl.cell_m + p.pl.clearance_m;
  /* The straight line crosses every obstacle's keep-out. */
  int crossed = 0;
  for (int j = 0; j < n; j++) {
    double dmin = INFINITY;
    for (int s = 0; s <= 3000; s++) {
      const double q[3] = {0.0, 30.0 * s / 3000.0, 0.0};
      dmin = fmin(dmin, core_dist(&obs[j], q));
    }
    if (dmin < obs[j].radius_m + r_ko) crossed++;
  }
  SD_CHECK(crossed == n);
  const int64_t t0 = 0, T_ns = 600000000000LL;
  const int e = tr_start(&g_s, &p, t0, x0, xg, 600.0, NULL, obs, n);
  tr_info inf;
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  printf("swarm: %d obstacles, %d crossed by the straight line; tr_start %d (%s), fallback %d, "
         "pl_err %d, %.3f s planning, keep-out violation (tr_info) %.3g m\n",
         n, crossed, e, tr_strerror(e), inf.fallback, inf.pl_err, inf.last_plan_time_s,
         inf.keepout_violation_m);
  SD_CHECK(e == 0 && inf.fallback == TR_FB_NONE && inf.check_err == 0);
  /* Sampled reference against the geometry: never inside radius + margin
   * (the map's inflated obstacle: the own bus + 0.5 m from the partner's
   * body), nor inside the planner's keep-out less the clearance that absorbs
   * the motion between its constrained instants (planner.h). */
  double ta = 0.0, tb = 0.0;
  const double c1 = min_clearance(&g_s, t0, t0 + T_ns, obs, n, p.pl.margin_m, &ta);
  const double c2 = min_clearance(&g_s, t0, t0 + T_ns, obs, n,
                                  p.pl.margin_m + sqrt(3.0) * p.pl.cell_m, &tb);
  printf("min clearance beyond radius + margin %.3f m (t = %.1f s); beyond radius + margin + "
         "sqrt(3) cell %.4f m (t = %.1f s)\n",
         c1, ta, c2, tb);
  SD_CHECK(c1 > 0.0);
  SD_CHECK(c2 >= -p.pl.ko_tol_m);
  traj_ref end;
  SD_CHECK(tr_ref(&g_s, t0 + T_ns - 1, &end) == 0 && dist3(end.p, xg) <= p.pl.goal_tol_m);
  tr_fini(&g_s);
}

static void replan_on_moving_obstacle(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {0, 30.0, 0, 0, 0, 0};
  pl_obstacle ob = {PL_SPHERE, {8.0, 15.0, 0.0}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const int64_t t0 = 1000000000LL, T_ns = 400000000000LL;
  SD_CHECK(tr_start(&g_s, &p, t0, x0, xg, 400.0, NULL, &ob, 1) == 0);
  tr_info i0, inf;
  SD_CHECK(tr_get_info(&g_s, &i0) == 0);
  const int64_t t1 = t0 + 100000000000LL;
  traj_ref now;
  SD_CHECK(tr_ref(&g_s, t1, &now) == 0);
  const double x_now[6] = {now.p[0], now.p[1], now.p[2], now.v[0], now.v[1], now.v[2]};

  /* (a) a small move: nothing. */
  ob.a[0] = 8.5;
  SD_CHECK(tr_update(&g_s, &p, t1, x_now, &ob, 1) == 0);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  SD_CHECK(inf.map_version == i0.map_version && inf.n_rebuilds == 0 && inf.n_checks == 0);

  /* (b) far away from the path: rebuilt, checked clean, no replan. */
  ob.a[0] = 25.0;
  SD_CHECK(tr_update(&g_s, &p, t1, x_now, &ob, 1) == 0);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  SD_CHECK(inf.map_version == i0.map_version + 1 && inf.n_rebuilds == 1 && inf.n_checks == 1);
  SD_CHECK(inf.n_replans == 0 && inf.check_err == 0);
  SD_CHECK(tr_plan_t0_ns(&g_s) == t0);
  /* the same again: nothing more */
  SD_CHECK(tr_update(&g_s, &p, t1 + TICK_NS, x_now, &ob, 1) == 0);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0 && inf.n_checks == 1 && inf.n_rebuilds == 1);

  /* (c) onto the remaining path, where the bus would be at 250 s. */
  traj_ref ahead;
  SD_CHECK(tr_ref(&g_s, t0 + 250000000000LL, &ahead) == 0);
  memcpy(ob.a, ahead.p, sizeof ob.a);
  const int e = tr_update(&g_s, &p, t1, x_now, &ob, 1);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  printf("moved onto the path at (%.2f, %.2f, %.2f): tr_update %d, replans %d, T %.1f s, "
         "plan success %d, check %d, %.3f s planning\n",
         ob.a[0], ob.a[1], ob.a[2], e, inf.n_replans, inf.T_s, inf.plan_success, inf.check_err,
         inf.last_plan_time_s);
  SD_CHECK(e == 1);
  SD_CHECK(inf.n_replans == 1 && inf.fallback == TR_FB_NONE && inf.plan_success == 1);
  SD_CHECK(inf.check_err == PL_OK); /* the new plan's pl_check on the new map */
  SD_CHECK(inf.map_version == i0.map_version + 2);
  const pl_result *r = tr_plan(&g_s);
  SD_CHECK(r != NULL);
  if (r == NULL) return;
  SD_CHECK(tr_plan_t0_ns(&g_s) == t1);
  SD_CHECK(memcmp(r->x[0], x_now, sizeof x_now) == 0);
  SD_CHECK(inf.T_s == 300.0); /* the remaining time, > min_T_s */
  /* The new plan is clean: geometry, sampled every tick, and it arrives. */
  const double cl = min_clearance(&g_s, t1, t0 + T_ns, &ob, 1, p.pl.margin_m, NULL);
  traj_ref end;
  SD_CHECK(tr_ref(&g_s, t0 + T_ns - 1, &end) == 0);
  printf("new plan: clearance beyond radius + margin %.3f m; arrival %.3g m\n", cl,
         dist3(end.p, xg));
  SD_CHECK(cl > 0.0);
  SD_CHECK(dist3(end.p, xg) <= p.pl.goal_tol_m);
  /* and the old path went through the obstacle's centre */
  SD_CHECK(core_dist(&ob, ahead.p) == 0.0);
  tr_fini(&g_s);
}

static void replan_budget(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {0, 30.0, 0, 0, 0, 0};
  pl_obstacle ob = {PL_SPHERE, {25.0, 15.0, 0.0}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const int64_t t0 = 0;
  tr_params p1 = p;
  p1.max_replans = 1;
  SD_CHECK(tr_start(&g_s, &p1, t0, x0, xg, 400.0, NULL, &ob, 1) == 0);
  for (int round = 0; round < 2; round++) {
    const int64_t t = t0 + (100 + 50 * round) * 1000000000LL;
    traj_ref now, ahead;
    SD_CHECK(tr_ref(&g_s, t, &now) == 0);
    SD_CHECK(tr_ref(&g_s, t + 150000000000LL, &ahead) == 0);
    const double x_now[6] = {now.p[0], now.p[1], now.p[2], now.v[0], now.v[1], now.v[2]};
    memcpy(ob.a, ahead.p, sizeof ob.a);
    const int e = tr_update(&g_s, &p1, t, x_now, &ob, 1);
    tr_info inf;
    SD_CHECK(tr_get_info(&g_s, &inf) == 0);
    printf("round %d: tr_update %d (%s), replans %d, refused %d\n", round, e,
           e == 1 ? "replanned" : tr_strerror(e), inf.n_replans, inf.n_refused);
    if (round == 0) {
      SD_CHECK(e == 1 && inf.n_replans == 1 && tr_plan_t0_ns(&g_s) == t);
    } else {
      SD_CHECK(e == TR_EBUDGET && inf.n_replans == 1 && inf.n_refused == 1);
      SD_CHECK(tr_plan_t0_ns(&g_s) == t0 + 100000000000LL); /* the old plan stays */
      /* with replans left the same call replans */
      SD_CHECK(tr_update(&g_s, &p, t, x_now, &ob, 1) == 1);
    }
  }
  /* max_replans = 0 */
  tr_params p0 = p;
  p0.max_replans = 0;
  ob.a[0] = 25.0;
  SD_CHECK(tr_start(&g_s, &p0, t0, x0, xg, 400.0, NULL, &ob, 1) == 0);
  traj_ref now, ahead;
  SD_CHECK(tr_ref(&g_s, t0 + 100000000000LL, &now) == 0);
  SD_CHECK(tr_ref(&g_s, t0 + 250000000000LL, &ahead) == 0);
  const double x_now[6] = {now.p[0], now.p[1], now.p[2], now.v[0], now.v[1], now.v[2]};
  memcpy(ob.a, ahead.p, sizeof ob.a);
  SD_CHECK(tr_update(&g_s, &p0, t0 + 100000000000LL, x_now, &ob, 1) == TR_EBUDGET);
  tr_fini(&g_s);
}

static void fallback(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {2.0, 20.0, -1.0, 0, 0, 0};
  /* A bus 1 m from the goal: the goal is inside its keep-out (2.17 m). */
  pl_obstacle ob = {PL_SPHERE, {3.0, 20.0, -1.0}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const int64_t t0 = 0, T_ns = 300000000000LL;
  int e = tr_start(&g_s, &p, t0, x0, xg, 300.0, NULL, &ob, 1);
  tr_info inf;
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  printf("goal in keep-out: tr_start %d (%s), pl_err %d (%s), fallback %d, fb_err %d, check %d, "
         "keep-out violation %.3f m, goal err %.3g m\n",
         e, tr_strerror(e), inf.pl_err, pl_strerror(inf.pl_err), inf.fallback, inf.fb_err,
         inf.check_err, inf.keepout_violation_m, inf.goal_err_m);
  SD_CHECK(e == TR_EFALLBACK);
  SD_CHECK(inf.pl_err == PL_EGOAL && inf.fallback == TR_FB_FREE && inf.have_plan == 1);
  /* It ends inside the inflated obstacle: the path approaches the bus all
   * the way to the goal, 1 m from its centre, so the deepest point is the
   * goal: radius + margin - 1 m. */
  SD_CHECK(inf.check_err == PL_ECOLLISION);
  SD_CHECK_NEAR(inf.keepout_violation_m, PL_BUS_FOLDED_RADIUS_M + p.pl.margin_m - 1.0,
                p.pl.goal_tol_m);
  int finite = 1;
  for (int64_t t = t0; t <= t0 + T_ns + 10 * TICK_NS; t += TICK_NS) {
    traj_ref r;
    SD_CHECK(tr_ref(&g_s, t, &r) == 0);
    finite &= ref_finite(&r);
  }
  SD_CHECK(finite);
  const pl_result *r = tr_plan(&g_s);
  double xe[6];
  rk4_plan(r, 100, xe);
  traj_ref end;
  SD_CHECK(tr_ref(&g_s, t0 + T_ns, &end) == 0);
  printf("fallback: RK4 end %.3g m, %.3g m/s from the goal\n", dist3(xe, xg),
         sqrt(xe[3] * xe[3] + xe[4] * xe[4] + xe[5] * xe[5]));
  SD_CHECK(dist3(xe, xg) <= p.pl.goal_tol_m);
  SD_CHECK(end.done == 1 && memcmp(end.p, xg, sizeof end.p) == 0);

  /* Start inside a keep-out. */
  pl_obstacle ob2 = {PL_SPHERE, {0.5, 0.5, 0.0}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const double xg2[6] = {-5.0, 20.0, 0, 0, 0, 0};
  e = tr_start(&g_s, &p, t0, x0, xg2, 300.0, NULL, &ob2, 1);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  SD_CHECK(e == TR_EFALLBACK && inf.pl_err == PL_ESTART && inf.fallback == TR_FB_FREE);

  /* A replan 10 s before the end, an obstacle onto the last of the path: the
   * goal is then in its keep-out (fallback), and the replan takes min_T_s. */
  ob2.a[0] = 30.0;
  SD_CHECK(tr_start(&g_s, &p, t0, x0, xg2, 300.0, NULL, &ob2, 1) == 0);
  const int64_t t = t0 + 290000000000LL;
  traj_ref now, ahead;
  SD_CHECK(tr_ref(&g_s, t, &now) == 0);
  SD_CHECK(tr_ref(&g_s, t + 5000000000LL, &ahead) == 0);
  const double x_now[6] = {now.p[0], now.p[1], now.p[2], now.v[0], now.v[1], now.v[2]};
  pl_obstacle ob3 = ob2;
  memcpy(ob3.a, ahead.p, sizeof ob3.a);
  ob3.a[2] += 1.0; /* x_now 1 m + the last 5 s of motion away: inside the keep-out too */
  e = tr_update(&g_s, &p, t, x_now, &ob3, 1);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0);
  printf("late replan: tr_update %d (%s), pl_err %d, fallback %d, T %.1f s\n", e, tr_strerror(e),
         inf.pl_err, inf.fallback, inf.T_s);
  SD_CHECK(e == TR_EFALLBACK && inf.fallback == TR_FB_FREE && inf.n_replans == 1);
  SD_CHECK(inf.T_s == p.min_T_s);
  SD_CHECK(tr_plan_t0_ns(&g_s) == t);
  traj_ref fin;
  SD_CHECK(tr_ref(&g_s, t + 30000000000LL, &fin) == 0 && fin.done == 1);
  SD_CHECK(tr_ref(&g_s, t + 30000000000LL - 1, &fin) == 0 && fin.done == 0);
  tr_fini(&g_s);
}

/* In free space the fallback is the straight rest-to-rest minimum-effort
 * transfer.  With u held over N steps of dt (n = 0: three decoupled double
 * integrators), minimising sum |u_k|^2 subject to its end state p_N, v_N
 * (Lagrange) gives per axis u_k = a + b m_k, m_k = k + 1/2, with
 *   v_N - v_0 = dt sum u_k,   p_N - p_0 - v_0 T = dt^2 sum u_k (N - m_k).
 * The planner's terminal weights make its end state only approximately the
 * goal, but its controls are the exact minimum-effort ones for the end state
 * they reach: so a, b are solved here from the plan's own end state, and the
 * end state is separately within goal_tol of the goal.  Straightness: each
 * axis's u is proportional to its displacement, so the path stays on the
 * segment to round-off. */
static void fallback_straight_free_space(void) {
  tr_params p;
  tr_default_params(&p, 0.0, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_init(&g_s, &p) == 0);
  const double x0[6] = {1.0, 2.0, -1.0, 0, 0, 0}, xg[6] = {13.0, -7.0, 5.0, 0, 0, 0};
  pl_obstacle ob = {PL_SPHERE, {13.0, -6.0, 5.5}, {0, 0, 0}, PL_BUS_FOLDED_RADIUS_M};
  const double T = 300.0;
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, T, NULL, &ob, 1) == TR_EFALLBACK);
  tr_info inf;
  SD_CHECK(tr_get_info(&g_s, &inf) == 0 && inf.fallback == TR_FB_FREE && inf.pl_err == PL_EGOAL);
  const pl_result *r = tr_plan(&g_s);
  if (r == NULL) return;
  const int N = r->n;
  const double dt = r->dt_s;
  double s1 = 0.0, sm = 0.0, snm = 0.0, smnm = 0.0;
  for (int k = 0; k < N; k++) {
    const double m = k + 0.5;
    s1 += 1.0;
    sm += m;
    snm += N - m;
    smnm += m * (N - m);
  }
  double eu = 0.0, umax = 0.0;
  for (int i = 0; i < 3; i++) {
    const double V = (r->x[N][3 + i] - x0[3 + i]) / dt;
    const double D = (r->x[N][i] - x0[i] - x0[3 + i] * T) / (dt * dt);
    /* [s1 sm; snm smnm] [a; b] = [V; D] */
    const double det = s1 * smnm - sm * snm;
    const double a = (V * smnm - sm * D) / det, b = (s1 * D - snm * V) / det;
    for (int k = 0; k < N; k++) {
      const double u_ref = a + b * (k + 0.5);
      eu = fmax(eu, fabs(r->u[k][i] - u_ref));
      umax = fmax(umax, fabs(u_ref));
    }
  }
  double dline = 0.0;
  for (int64_t t = 0; t <= (int64_t)(T * 1e9); t += TICK_NS) {
    traj_ref ref;
    SD_CHECK(tr_ref(&g_s, t, &ref) == 0);
    dline = fmax(dline, seg_dist(x0, xg, ref.p));
  }
  const double eg = dist3(r->x[N], xg);
  printf("free-space fallback: N %d, |u - closed form| %.3g of %.3g m/s^2; ref off the line "
         "%.3g m; end %.3g m from the goal\n",
         N, eu, umax, dline, eg);
  SD_CHECK(eu <= 1e-9 * umax);
  SD_CHECK(dline <= 1e-9);
  SD_CHECK(eg <= p.pl.goal_tol_m);
  tr_fini(&g_s);
}

static void bad_inputs(void) {
  tr_params p, q;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  SD_CHECK(tr_params_check(&p) == 0);
  SD_CHECK(tr_params_check(NULL) == TR_EINVAL);
  q = p; q.replan_move_m = NAN; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.replan_move_m = 0.0; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.boom_radius_m = -1.0; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.max_replans = -1; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.min_T_s = INFINITY; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.dt_s = 0.0; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.n_steps_max = PL_MAX_N + 1; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.n_steps_min = 0; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.pl.n_radps = NAN; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  q = p; q.tip_folded_B[2][1] = NAN; SD_CHECK(tr_params_check(&q) == TR_EPARAMS);
  SD_CHECK(tr_init(NULL, &p) == TR_EINVAL);
  q = p; q.pl.cell_m = -1.0;
  SD_CHECK(tr_init(&g_s, &q) == TR_EPARAMS);
  tr_fini(&g_s); /* after a failed init: fine */
  tr_fini(NULL);
  SD_CHECK(tr_init(&g_s, &p) == 0);

  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {0, 10.0, 0, 0, 0, 0};
  traj_ref ref;
  SD_CHECK(tr_ref(&g_s, 0, &ref) == TR_ENOPLAN);
  SD_CHECK(tr_update(&g_s, &p, 0, x0, NULL, 0) == TR_ENOPLAN);
  SD_CHECK(tr_plan(&g_s) == NULL);
  SD_CHECK(tr_start(NULL, &p, 0, x0, xg, 100.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, NULL, 0, x0, xg, 100.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, NULL, xg, 100.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, NULL, 100.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 0.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, -10.0, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 2e6, NULL, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, NAN, NULL, NULL, 0) == TR_ENONFINITE);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, INFINITY, NULL, NULL, 0) == TR_ENONFINITE);
  double bad[6] = {0, NAN, 0, 0, 0, 0};
  SD_CHECK(tr_start(&g_s, &p, 0, bad, xg, 100.0, NULL, NULL, 0) == TR_ENONFINITE);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, bad, 100.0, NULL, NULL, 0) == TR_ENONFINITE);
  const double moving[6] = {0, 10.0, 0, 0.1, 0, 0};
  SD_CHECK(tr_start(&g_s, &p, 0, x0, moving, 100.0, NULL, NULL, 0) == TR_EINVAL);
  const double qz[4] = {0, 0, 0, 0}, qn[4] = {1, NAN, 0, 0};
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, qz, NULL, 0) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, qn, NULL, 0) == TR_ENONFINITE);
  pl_obstacle ob = {PL_SPHERE, {5.0, 5.0, 0.0}, {0, 0, 0}, NAN};
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, NULL, &ob, 1) == TR_ENONFINITE);
  ob.radius_m = 0.4;
  ob.kind = 7;
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, NULL, &ob, 1) == TR_EINVAL);
  ob.kind = PL_SPHERE;
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, NULL, NULL, 1) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, NULL, &ob, PL_MAX_OBSTACLES + 1) == TR_EINVAL);
  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 100.0, NULL, &ob, -1) == TR_EINVAL);
  q = p; q.pl.cell_m = 0.25; /* not the map's */
  SD_CHECK(tr_start(&g_s, &q, 0, x0, xg, 100.0, NULL, &ob, 1) == TR_EPARAMS);
  SD_CHECK(tr_ref(&g_s, 0, &ref) == TR_ENOPLAN); /* nothing of that changed anything */

  SD_CHECK(tr_start(&g_s, &p, 0, x0, xg, 200.0, NULL, &ob, 1) == 0);
  SD_CHECK(tr_ref(NULL, 0, &ref) == TR_EINVAL);
  SD_CHECK(tr_ref(&g_s, 0, NULL) == TR_EINVAL);
  SD_CHECK(tr_update(NULL, &p, 0, x0, &ob, 1) == TR_EINVAL);
  SD_CHECK(tr_update(&g_s, NULL, 0, x0, &ob, 1) == TR_EINVAL);
  SD_CHECK(tr_update(&g_s, &p, 0, NULL, &ob, 1) == TR_EINVAL);
  SD_CHECK(tr_update(&g_s, &p, 0, bad, &ob, 1) == TR_ENONFINITE);
  SD_CHECK(tr_update(&g_s, &q, 0, x0, &ob, 1) == TR_EPARAMS);
  pl_obstacle obn = ob;
  obn.a[1] = INFINITY;
  SD_CHECK(tr_update(&g_s, &p, 0, x0, &obn, 1) == TR_ENONFINITE);
  SD_CHECK(tr_update(&g_s, &p, 0, x0, NULL, 1) == TR_EINVAL);
  tr_info inf;
  SD_CHECK(tr_get_info(&g_s, NULL) == TR_EINVAL);
  SD_CHECK(tr_get_info(&g_s, &inf) == 0 && inf.n_rebuilds == 0 && inf.have_plan == 1);
  SD_CHECK(strcmp(tr_strerror(TR_EBUDGET), "unknown transit error") != 0);
  SD_CHECK(strcmp(tr_strerror(12345), "unknown transit error") == 0);
  tr_reset(&g_s);
  SD_CHECK(tr_ref(&g_s, 0, &ref) == TR_ENOPLAN);
  tr_fini(&g_s);
}

/* Two transits, same inputs (a swarm, then a replan): bit-identical refs. */
#define DET_TICKS 6000
static double g_ref[2][DET_TICKS][9];

static void determinism(void) {
  tr_params p;
  tr_default_params(&p, N_ORBIT, PL_U_MAX_DEFAULT_MPS2);
  tr_state *st[2] = {&g_s, &g_s2};
  int rets[2][2];
  for (int run = 0; run < 2; run++) {
    tr_state *s = st[run];
    SD_CHECK(tr_init(s, &p) == 0);
    pl_obstacle obs[PL_MAX_OBSTACLES];
    const int n = swarm(&p, obs, PL_MAX_OBSTACLES);
    const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {0, 30.0, 0, 0, 0, 0};
    rets[run][0] = tr_start(s, &p, 0, x0, xg, 600.0, NULL, obs, n);
    /* partner 4 drifts onto the path at 300 s */
    const int64_t t1 = 200000000000LL;
    traj_ref now, ahead;
    SD_CHECK(tr_ref(s, t1, &now) == 0);
    SD_CHECK(tr_ref(s, t1 + 100000000000LL, &ahead) == 0);
    const double x_now[6] = {now.p[0], now.p[1], now.p[2], now.v[0], now.v[1], now.v[2]};
    memcpy(obs[5].a, ahead.p, sizeof obs[5].a);
    rets[run][1] = tr_update(s, &p, t1, x_now, obs, n);
    for (int k = 0; k < DET_TICKS; k++) {
      traj_ref r;
      memset(&r, 0, sizeof r);
      SD_CHECK(tr_ref(s, (int64_t)k * TICK_NS, &r) == 0);
      memcpy(&g_ref[run][k][0], r.p, sizeof r.p);
      memcpy(&g_ref[run][k][3], r.v, sizeof r.v);
      memcpy(&g_ref[run][k][6], r.a, sizeof r.a);
    }
  }
  printf("determinism: tr_start %d %d, tr_update %d %d\n", rets[0][0], rets[1][0], rets[0][1],
         rets[1][1]);
  SD_CHECK(rets[0][0] == 0 && rets[1][0] == 0);
  SD_CHECK(rets[0][1] == 1 && rets[1][1] == 1);
  SD_CHECK(memcmp(g_ref[0], g_ref[1], sizeof g_ref[0]) == 0);
  const pl_result *a = tr_plan(&g_s), *b = tr_plan(&g_s2);
  SD_CHECK(a != NULL && b != NULL && memcmp(a->x, b->x, sizeof a->x) == 0 &&
           memcmp(a->u, b->u, sizeof a->u) == 0);
  tr_fini(&g_s);
  tr_fini(&g_s2);
}

SD_TEST_MAIN(SD_CASE(ref_matches_cw), SD_CASE(free_space_rest_to_rest),
             SD_CASE(obstacles_from_partners), SD_CASE(keepout_with_swarm),
             SD_CASE(replan_on_moving_obstacle), SD_CASE(replan_budget), SD_CASE(fallback),
             SD_CASE(fallback_straight_free_space), SD_CASE(bad_inputs), SD_CASE(determinism))
