/* test_scissor.c — the 24-link scissor reference (scissor_ref.h) against
 * paper eq. 1 and against the practical boom model of world/phys.h.
 *
 *   ref_static_eq1          the reference at rest along the stroke: x = eq. 1
 *   practical_static        practical vs reference tip position at rest
 *   slow_deployment_impulse bus reaction impulse of a slow deployment, both
 */
#include "ehs_geom.h"
#include "phys.h"
#include "scissor_ref.h"
#include "sd_test.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

/* Mount of the compared EHS (phys.h): box centre on the +x_B face, R_BM = I. */
static const double kCB[3] = {0.22315, 0.061255, 0.0};
static const double kPi = 3.14159265358979323846;
static const double kBus = 27.7;
static const double kBusSize[3] = {0.2463, 0.2463, 0.454};

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Rest-to-rest quintic from a to b over [0, T]: position, rate, accel. */
static void quintic(double a, double b, double T, double t, double *x, double *xd, double *xdd) {
  double s = t / T;
  if (s < 0) s = 0;
  if (s > 1) s = 1;
  const double d = b - a;
  *x = a + d * (10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s);
  *xd = d / T * (30 * s * s - 60 * s * s * s + 30 * s * s * s * s);
  *xdd = d / (T * T) * (60 * s - 180 * s * s + 120 * s * s * s);
  if (t < 0 || t > T) *xd = *xdd = 0;
}

/* Bar servo reference for an extension reference (x, xd). */
static void bar_ref(const ehs_geom *g, double x, double xd, double *y, double *yd) {
  if (ehs_y_of_x(g, x, y) != 0) *y = g->y_max;
  *yd = xd / ehs_dxdy(g, *y);
}

static void ref_params(scissor_ref_params *p, const ehs_geom *g, int floating, double y0) {
  scissor_ref_default_params(p, g);
  p->floating_base = floating;
  /* Everything rigid with the bus in the practical model (bus, housing,
   * head) minus the bar and follower, which are links here. */
  p->m_bus = kBus + g->m_housing + g->m_head - p->m_bar - p->m_follower;
  for (int i = 0; i < 3; i++) p->bus_size[i] = kBusSize[i];
  const double xf = ehs_x_folded(g);
  p->bar_origin_B[0] = kCB[0] - xf / 2;
  p->bar_origin_B[1] = kCB[1];
  p->bar_origin_B[2] = kCB[2];
  p->y0 = y0;
}

/* The practical model: one cubesat, one EHS at kCB, R_BM = I. */
static int practical_create(phys_world **w, const ehs_geom *g, double x0) {
  if (phys_create(w, 1e-3, 10) != 0) return -1;
  phys_body_spec b;
  memset(&b, 0, sizeof b);
  b.mass_kg = kBus;
  b.I_B[0][0] = kBus / 12 * (kBusSize[1] * kBusSize[1] + kBusSize[2] * kBusSize[2]);
  b.I_B[1][1] = kBus / 12 * (kBusSize[0] * kBusSize[0] + kBusSize[2] * kBusSize[2]);
  b.I_B[2][2] = kBus / 12 * (kBusSize[0] * kBusSize[0] + kBusSize[1] * kBusSize[1]);
  for (int i = 0; i < 3; i++) b.half_extents_B[i] = kBusSize[i] / 2;
  b.q[0] = 1;
  b.n_ehs = 1;
  phys_ehs_spec *e = &b.ehs[0];
  for (int i = 0; i < 3; i++) {
    e->C_B[i] = kCB[i];
    e->R_BM[i][i] = 1;
  }
  e->m_housing = g->m_housing;
  e->m_head = g->m_head;
  e->m_links = g->m_links;
  e->m_tip = g->m_tip;
  e->x_folded = ehs_x_folded(g);
  e->x_max = ehs_reach(g);
  e->L_E = g->L_E;
  e->segments = EHS_SEGMENTS; /* the shipped practical model */
  e->q3_min = -kPi;
  e->q3_max = kPi;
  e->q2_min = -EHS_J2_LIMIT_DEG * kPi / 180;
  e->q2_max = EHS_J2_LIMIT_DEG * kPi / 180;
  e->x = x0;
  if (phys_add_body(*w, &b) != 0) return -1;
  return 0;
}

/* Extension PD + feed-forward on the practical model, J2 and J3 held at 0. */
static void practical_drive(phys_world *w, double x, double xd, double xdd) {
  phys_ehs_state es;
  phys_get_ehs_state(w, 0, 0, &es);
  const double m_ff = 0.70; /* ~ sum m_i c_i^2 + m_tip of the 4-segment boom */
  const double kp = 70.0, kd = 14.0;
  const double f = m_ff * xdd + kp * (x - es.x) + kd * (xd - es.xd);
  const double tau3 = -50.0 * es.q3 - 2.0 * es.q3d, tau2 = -50.0 * es.q2 - 2.0 * es.q2d;
  phys_set_ehs_effort(w, 0, 0, tau3, tau2, f);
}

/* World point to the bus frame. */
static void world_to_bus(const phys_body_state *s, const double p_W[3], double p_B[3]) {
  const double w = s->q[0], x = s->q[1], y = s->q[2], z = s->q[3];
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  double d[3];
  for (int i = 0; i < 3; i++) d[i] = p_W[i] - s->r[i];
  for (int i = 0; i < 3; i++) p_B[i] = R[0][i] * d[0] + R[1][i] * d[1] + R[2][i] * d[2];
}

/* Stations along the stroke: the folded end, four inside, the reach. */
#define N_STATIONS 6
static double station_x(const ehs_geom *g, int i) {
  static const double xs[N_STATIONS] = {0.0, 0.5, 1.5, 3.0, 4.5, 0.0};
  if (i == 0) return ehs_x_folded(g);
  if (i == N_STATIONS - 1) return ehs_reach(g);
  return xs[i];
}
#define T_MOVE 3.0
#define T_SETTLE 2.0

/* (1) The reference at rest reproduces eq. 1. */
static void ref_static_eq1(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  scissor_ref_params p;
  ref_params(&p, &g, 0, g.y_max);
  scissor_ref *s;
  SD_CHECK(scissor_ref_create(&s, &p) == 0);
  if (!s) return;
  double worst = 0, steps = 0, wall = 0;
  for (int k = 0; k < N_STATIONS; k++) {
    const double xa = k ? station_x(&g, k - 1) : station_x(&g, 0), xb = station_x(&g, k);
    const double t0 = scissor_ref_time(s);
    const double t1 = t0 + (k ? T_MOVE : 0) + T_SETTLE;
    const double w0 = now_s();
    while (scissor_ref_time(s) < t1 - 1e-9) {
      double x, xd, xdd, y, yd;
      quintic(xa, xb, T_MOVE, scissor_ref_time(s) - t0, &x, &xd, &xdd);
      if (!k) x = xb, xd = 0;
      bar_ref(&g, x, xd, &y, &yd);
      scissor_ref_set_bar_servo(s, y, yd);
      scissor_ref_step(s);
      steps++;
    }
    wall += now_s() - w0;
    const double y = scissor_ref_y(s), x = scissor_ref_x(s);
    const double err = x - ehs_x_of_y(&g, y);
    printf("station %d: y = %.6f m, x_ref = %.5f m, eq.1(y) = %.5f m, error %+.3f mm, target x %.4f (%+.3f mm), "
           "pin error %.3f mm\n",
           k, y, x, ehs_x_of_y(&g, y), 1e3 * err, xb, 1e3 * (x - xb), 1e3 * scissor_ref_max_pin_error(s));
    if (fabs(err) > worst) worst = fabs(err);
    SD_CHECK_NEAR(x, ehs_x_of_y(&g, y), 1e-3);
    SD_CHECK_NEAR(x, xb, 2e-3); /* the servo reached the station */
  }
  printf("worst |x - eq.1| = %.3f mm; %.0f steps, %.1f us per step\n", 1e3 * worst, steps, 1e6 * wall / steps);
  scissor_ref_destroy(s);
}

/* (2) Practical model and reference held at the same extensions: tip
 * positions relative to the bus agree. */
static void practical_static(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  scissor_ref_params p;
  ref_params(&p, &g, 0, g.y_max);
  scissor_ref *s;
  SD_CHECK(scissor_ref_create(&s, &p) == 0);
  phys_world *w = NULL;
  SD_CHECK(practical_create(&w, &g, ehs_x_folded(&g)) == 0);
  if (!s || !w) return;
  double worst = 0;
  for (int k = 0; k < N_STATIONS; k++) {
    const double xa = k ? station_x(&g, k - 1) : station_x(&g, 0), xb = station_x(&g, k);
    const double t0 = scissor_ref_time(s);
    const double t1 = t0 + (k ? T_MOVE : 0) + T_SETTLE;
    while (scissor_ref_time(s) < t1 - 1e-9) {
      double x, xd, xdd, y, yd;
      quintic(xa, xb, T_MOVE, scissor_ref_time(s) - t0, &x, &xd, &xdd);
      if (!k) x = xb, xd = xdd = 0;
      bar_ref(&g, x, xd, &y, &yd);
      scissor_ref_set_bar_servo(s, y, yd);
      scissor_ref_step(s);
      practical_drive(w, x, xd, xdd);
      phys_step(w);
    }
    double tr[3], tp[3];
    scissor_ref_tip_B(s, tr);
    phys_body_state bs;
    phys_ehs_state es;
    phys_get_state(w, 0, &bs);
    phys_get_ehs_state(w, 0, 0, &es);
    world_to_bus(&bs, es.tip_W, tp);
    const double d = sqrt((tr[0] - tp[0]) * (tr[0] - tp[0]) + (tr[1] - tp[1]) * (tr[1] - tp[1]) +
                          (tr[2] - tp[2]) * (tr[2] - tp[2]));
    printf("station %d (x %.4f m): tip_B ref (%.5f %.5f %.5f), practical (%.5f %.5f %.5f) x_prac %.5f; "
           "|diff| %.3f mm\n",
           k, xb, tr[0], tr[1], tr[2], tp[0], tp[1], tp[2], es.x, 1e3 * d);
    if (d > worst) worst = d;
    SD_CHECK(d <= 1e-3);
  }
  printf("worst tip distance %.3f mm\n", 1e3 * worst);
  phys_destroy(w);
  scissor_ref_destroy(s);
}

/* (3) Slow rest-to-rest deployment, free-floating bus, no external force:
 * the bus reaction impulse \int |F_bus,i| dt of both models. */
#define T_DEPLOY 40.0
#define T_HOLD 1.0
#define X_START 0.25
#define X_END 4.0
#define N_WIN 2
static void slow_deployment_impulse(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  double y0;
  ehs_y_of_x(&g, X_START, &y0);
  scissor_ref_params p;
  ref_params(&p, &g, 1, y0);
  scissor_ref *s;
  SD_CHECK(scissor_ref_create(&s, &p) == 0);
  phys_world *w = NULL;
  SD_CHECK(practical_create(&w, &g, X_START) == 0);
  if (!s || !w) return;
  const double m_rigid_prac = kBus + g.m_housing + g.m_head;
  /* Impulse from the bus velocity sampled every 1 ms and every 100 ms (the
   * second ignores the reference's constraint chatter). */
  static const int win[N_WIN] = {1, 100};
  double J[2][N_WIN][3] = {{{0}}}, vprev[2][N_WIN][3] = {{{0}}};
  double pmax[2] = {0, 0}, xerr_max[2] = {0, 0};
  const long n = (long)lround((T_DEPLOY + 2 * T_HOLD) / 1e-3);
  double wall_ref = 0, wall_prac = 0;
  for (long k = 1; k <= n; k++) {
    const double t = (double)(k - 1) * 1e-3;
    double x, xd, xdd, y, yd;
    quintic(X_START, X_END, T_DEPLOY, t - T_HOLD, &x, &xd, &xdd);
    bar_ref(&g, x, xd, &y, &yd);
    double w0 = now_s();
    scissor_ref_set_bar_servo(s, y, yd);
    scissor_ref_step(s);
    double w1 = now_s();
    practical_drive(w, x, xd, xdd);
    phys_step(w);
    double w2 = now_s();
    wall_ref += w1 - w0;
    wall_prac += w2 - w1;
    double v[2][3], om[3];
    scissor_ref_bus_velocity(s, v[0], om);
    phys_body_state bs;
    phys_get_state(w, 0, &bs);
    for (int i = 0; i < 3; i++) v[1][i] = bs.v[i];
    const double m[2] = {p.m_bus, m_rigid_prac};
    for (int mo = 0; mo < 2; mo++) {
      for (int j = 0; j < N_WIN; j++) {
        if (k % win[j]) continue;
        for (int i = 0; i < 3; i++) {
          J[mo][j][i] += fabs(m[mo] * (v[mo][i] - vprev[mo][j][i]));
          vprev[mo][j][i] = v[mo][i];
        }
      }
      const double pb = fabs(m[mo] * v[mo][0]);
      if (pb > pmax[mo]) pmax[mo] = pb;
    }
    phys_ehs_state es;
    phys_get_ehs_state(w, 0, 0, &es);
    const double xe[2] = {scissor_ref_x(s) - x, es.x - x};
    for (int mo = 0; mo < 2; mo++)
      if (fabs(xe[mo]) > xerr_max[mo]) xerr_max[mo] = fabs(xe[mo]);
  }
  double pr[3], pp[3], Lp[3];
  scissor_ref_total_momentum(s, pr);
  phys_get_momentum(w, 0, pp, Lp);
  printf("deployment %.2f -> %.2f m over %.0f s: tracking |x - x_ref| max ref %.2f mm, practical %.2f mm\n", X_START,
         X_END, T_DEPLOY, 1e3 * xerr_max[0], 1e3 * xerr_max[1]);
  printf("final x: ref %.4f; total momentum ref (%.2e %.2e %.2e), practical (%.2e %.2e %.2e)\n",
         scissor_ref_x(s), pr[0], pr[1], pr[2], pp[0], pp[1], pp[2]);
  printf("peak bus momentum |p_x|: ref %.5f, practical %.5f N s (ratio %.4f)\n", pmax[0], pmax[1],
         pmax[0] / pmax[1]);
  for (int j = 0; j < N_WIN; j++)
    printf("impulse, %3d ms samples [N s]: ref (%.5f %.5f %.5f) practical (%.5f %.5f %.5f)\n", win[j],
           J[0][j][0], J[0][j][1], J[0][j][2], J[1][j][0], J[1][j][1], J[1][j][2]);
  printf("cost: ref %.1f us/step, practical %.1f us/step\n", 1e6 * wall_ref / (double)n,
         1e6 * wall_prac / (double)n);
  /* Per axis, at the 100 ms sampling: significant axes (impulse above the
   * floor, 5 % of the deployment-axis impulse) within 10 %; the others
   * within the floor in absolute terms.  x (the deployment axis) is
   * significant; y is too (the boom axis is 61 mm off the bus COM, so the
   * bus turns and its COM swings laterally, equally in both models); z is 0. */
  const double *Jr = J[0][1], *Jp = J[1][1];
  const double floor_J = 0.05 * Jp[0];
  for (int i = 0; i < 3; i++) {
    const int sig = Jp[i] > floor_J || Jr[i] > floor_J;
    printf("axis %c: ref %.5f, practical %.5f N s, %s, difference %+.2f %%\n", "xyz"[i], Jr[i], Jp[i],
           sig ? "significant" : "below floor", Jp[i] > 0 ? 100 * (Jr[i] - Jp[i]) / Jp[i] : 0.0);
    if (sig)
      SD_CHECK(fabs(Jr[i] - Jp[i]) <= 0.10 * Jp[i]);
    else
      SD_CHECK(fabs(Jr[i] - Jp[i]) <= floor_J);
  }
  SD_CHECK(Jp[0] > 0.1); /* the deployment really happened (~0.3 N s) */
  phys_destroy(w);
  scissor_ref_destroy(s);
}

SD_TEST_MAIN(SD_CASE(ref_static_eq1), SD_CASE(practical_static), SD_CASE(slow_deployment_impulse))
