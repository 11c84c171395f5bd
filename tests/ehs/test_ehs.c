/* test_ehs.c — EHS geometry (paper eq. 1, Table I) and joint control tests.
 *
 * Hand values were computed independently with bc(1), e.g.
 *   bc -l <<< 'scale=25; h=sqrt(0.22^2-0.1^2); 0.08+23*h; -23*0.1/h'
 * (the commands are quoted next to each value).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "ehs_ctrl.h"
#include "ehs_geom.h"
#include "ehs_mpc.h"
#include "magnet.h"
#include "sd_test.h"
#include "traj.h"

/* ---------------------------------------------------------------- geometry */

/* Paper eq. 1 at y = 0.1 m:
 *   bc -l <<< 'scale=25; 0.08+23*sqrt(0.22^2-0.1^2)'  -> 4.5870611267210477006830021 */
static void geom_eq1(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_x_of_y(&g, 0.1), 4.5870611267210477006830021, 1e-14);
  /* y = 0: straight links, x = 0.08 + 23 * 0.22 = 5.14 */
  SD_CHECK_NEAR(ehs_x_of_y(&g, 0.0), 5.14, 1e-14);
  /* y = L_L: links across the boom, x = L_E + L_B = 0.08 */
  SD_CHECK_NEAR(ehs_x_of_y(&g, g.L_L), 0.08, 1e-15);
}

/* Inverse at x = 3.0 m:
 *   bc -l <<< 'scale=25; h=(3.0-0.08)/23; sqrt(0.22^2-h^2)' -> .1796720389707360707427467 */
static void geom_inverse(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  double y = -1.0;
  SD_CHECK(ehs_y_of_x(&g, 3.0, &y) == 0);
  SD_CHECK_NEAR(y, .1796720389707360707427467, 1e-14);
  /* round trip across the stroke */
  for (int i = 0; i <= 20; i++) {
    const double yy = g.y_min + (g.y_max - g.y_min) * i / 20.0;
    double yb = -1.0;
    SD_CHECK(ehs_y_of_x(&g, ehs_x_of_y(&g, yy), &yb) == 0);
    SD_CHECK_NEAR(yb, yy, 1e-12);
  }
  /* out of range: below L_E + L_B, beyond 0.08 + 23 L_L = 5.14, NaN */
  SD_CHECK(ehs_y_of_x(&g, 0.07, &y) == -1);
  SD_CHECK(ehs_y_of_x(&g, 5.15, &y) == -1);
  SD_CHECK(ehs_y_of_x(&g, NAN, &y) == -1);
}

/* dx/dy = -23 y / sqrt(L_L^2 - y^2):
 *   bc -l <<< 'scale=25; -23*0.1/sqrt(0.22^2-0.1^2)'            -> -11.7371383508360617205286544
 *   at y_max: bc -l <<< 'scale=25; h=0.11/23; -23*sqrt(0.22^2-h^2)/h'   -> -1057.7499704561565243022221277
 *   at y_min: bc -l <<< 'scale=25; h=4.946/23; -23*sqrt(0.22^2-h^2)/h'  -> -4.9665681477799671077736566 */
static void geom_jacobian(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_dxdy(&g, 0.1), -11.7371383508360617205286544, 1e-12);
  SD_CHECK_NEAR(ehs_dxdy(&g, g.y_max), -1057.7499704561565243022221277, 1e-8);
  SD_CHECK_NEAR(ehs_dxdy(&g, g.y_min), -4.9665681477799671077736566, 1e-11);
  SD_CHECK(ehs_dxdy(&g, 0.0) == 0.0);
}

/* Central difference (x(y+h) - x(y-h)) / 2h, error ~ h^2 x''' / 6 plus
 * rounding ~ eps x / h; relative tolerance 1e-6 holds across the stroke
 * (x''' is largest at y_max: ~ 23 * 3 L_L^2 y / h^5 ~ 1e9, with h = 1e-7
 * the truncation is ~2e-6 absolute against |dx/dy| ~ 1e3). */
static void geom_jacobian_fd(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  for (int i = 0; i <= 50; i++) {
    const double y = g.y_min + (g.y_max - g.y_min) * i / 50.0;
    const double h = 1e-7;
    const double fd = (ehs_x_of_y(&g, y + h) - ehs_x_of_y(&g, y - h)) / (2.0 * h);
    const double an = ehs_dxdy(&g, y);
    SD_CHECK_NEAR(fd, an, 1e-6 * fabs(an) + 1e-6);
    SD_CHECK(an < 0.0);
  }
}

/* Reach 5.026 m at y_min, 2N + 4 = 24 links.
 *   bc -l <<< 'scale=25; h=4.946/23; sqrt(0.22^2-h^2)' -> .0464360038920977643006588 */
static void geom_reach(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_reach(&g), 5.026, 1e-9);
  SD_CHECK_NEAR(ehs_x_of_y(&g, g.y_min), 5.026, 1e-9);
  SD_CHECK_NEAR(g.y_min, .0464360038920977643006588, 1e-13);
  SD_CHECK(2 * g.N + 4 == 24);
  SD_CHECK(g.y_min < g.y_max && g.y_max < g.L_L && g.y_min > 0.0);
}

/* Folded: x = 0.19 m inside the 0.200 m box depth; the 0.44 m links
 * (2 L_L) inside the 0.44454 m box length.
 *   bc -l <<< 'scale=25; h=0.11/23; sqrt(0.22^2-h^2)' -> .2199480089795410542027269 */
static void geom_folded_fits_box(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_x_folded(&g), 0.19, 1e-12);
  SD_CHECK_NEAR(g.y_max, .2199480089795410542027269, 1e-13);
  SD_CHECK(ehs_x_folded(&g) < 0.200);
  SD_CHECK(2.0 * g.L_L < 0.44454);
  SD_CHECK_NEAR(2.0 * g.L_L, 0.44, 1e-15);
}

/* Virtual work: with F_x = F_y / (dx/dy) and xdot = (dx/dy) ydot the power
 * F_x xdot equals F_y ydot at any point of the stroke. */
static void geom_virtual_work(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  const double fy[3] = {40.0, -12.5, 3.0};
  const double yd[3] = {1e-3, -2.5e-4, 4e-5};
  for (int i = 0; i <= 10; i++) {
    const double y = g.y_min + (g.y_max - g.y_min) * i / 10.0;
    for (int j = 0; j < 3; j++) {
      const double fx = ehs_fx_of_fy(&g, y, fy[j]);
      const double xd = ehs_dxdy(&g, y) * yd[j];
      const double p_bar = fy[j] * yd[j];
      SD_CHECK_NEAR(fx * xd, p_bar, 1e-14 * fabs(p_bar));
      /* pushing the bar toward +y (folding) pulls the extension in */
      SD_CHECK(fx * fy[j] < 0.0);
    }
  }
  /* hand value at y = 0.1: 40 / -11.7371383508360617205286544
   *   bc -l <<< 'scale=25; 40/(-23*0.1/sqrt(0.22^2-0.1^2))' -> -3.4079857290896390931440469 */
  SD_CHECK_NEAR(ehs_fx_of_fy(&g, 0.1, 40.0), -3.4079857290896390931440469, 1e-13);
}

/* Table I mass split: 0.60 + 0.30 + 1.20 + 0.31 = 2.41 kg, 0.05 kg per link. */
static void geom_mass(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_mass(&g), 2.41, 1e-12);
  SD_CHECK_NEAR(g.m_links / (2 * g.N + 4), 0.05, 1e-15);
}

/* ------------------------------------------------------------ control model */

#define DEG (3.14159265358979323846 / 180.0)

/* The test's own plant model (independent of ehs_ctrl.c), the world's
 * practical boom: k = EHS_SEGMENTS segments, segment i at (i - 1/2)/k of the
 * extension, the tip with it. */
#define K_SEG EHS_SEGMENTS
static double plant_m_x(const ehs_geom *g) {
  double sum = 0.0;
  for (int i = 1; i <= K_SEG; i++) sum += ((i - 0.5) / K_SEG) * ((i - 0.5) / K_SEG);
  return g->m_links * sum / K_SEG + g->m_tip;
}
static double plant_I2(const ehs_geom *g, double x) {
  const double f = 0.5 * 0.19;
  double I = g->m_head * f * f + g->m_tip * (x - f) * (x - f);
  for (int i = 1; i <= K_SEG; i++) {
    const double r = (i - 0.5) / K_SEG * x - f;
    I += g->m_links / K_SEG * r * r;
  }
  return I;
}
static double plant_I3(const ehs_geom *g, double x, double q2) {
  const double box = (g->m_housing + g->m_head) * (0.12251 * 0.12251 + 0.44454 * 0.44454) / 12.0;
  return box + sin(q2) * sin(q2) * plant_I2(g, x);
}

/* m_x for k = 4: 1.2 * 0.328125 + 0.31:
 *   bc -l <<< 'scale=20; 1.2*(0.125^2+0.375^2+0.625^2+0.875^2)/4+0.31' -> .70375
 * I_j2(4.5), I_j2(0.19) for the world's k = 1 (f = x_f/2 = 0.095):
 *   bc -l <<< 'f=0.095; x=4.5; 0.3*f^2 + 1.2*(x/2-f)^2 + 0.31*(x-f)^2'  -> 11.59078525
 *   same with x=0.19                                                     -> .00550525 */
static void ctrl_model_mass_inertia(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  SD_CHECK_NEAR(ehs_ctrl_x_mass(&g, 4), 0.70375, 1e-15);
  SD_CHECK(EHS_SEGMENTS == 1); /* the hand values below are for k = 1 */
  SD_CHECK_NEAR(plant_m_x(&g), 1.2 * 0.25 + 0.31, 1e-15);
  SD_CHECK_NEAR(ehs_ctrl_x_mass(&g, 1), 1.2 * 0.25 + 0.31, 1e-15);
  /* k -> infinity: m_links / 3 + m_tip */
  SD_CHECK_NEAR(ehs_ctrl_x_mass(&g, 1000), 0.4 + 0.31, 1e-6);
  SD_CHECK_NEAR(ehs_ctrl_j2_inertia(&g, 4.5), 11.59078525, 1e-9);
  SD_CHECK_NEAR(ehs_ctrl_j2_inertia(&g, 0.19), 0.00550525, 1e-12);
  SD_CHECK_NEAR(ehs_ctrl_j3_inertia(&g, 4.5, 90.0 * DEG), plant_I3(&g, 4.5, 90.0 * DEG), 1e-12);
  SD_CHECK_NEAR(ehs_ctrl_j3_inertia(&g, 4.5, 0.0), plant_I3(&g, 0.3, 0.0), 1e-15);
}

/* Trapezoid (traj.h): at T/2, s = 1/2 and ds/dt = 1.5/T; at T/6 (acceleration
 * phase) s = 4.5/2 (1/6)^2 = 1/16, d2s/dt2 = 4.5/T^2. */
static void ctrl_ref_eval(void) {
  const ehs_ctrl_task task = {.q3_0 = 0.0, .q2_0 = 0.0, .x_0 = 0.19, .q3_1 = 0.0,
                              .q2_1 = 135.0 * DEG, .x_1 = 4.5, .t0_ns = 0,
                              .T_ns = 120000000000LL, .profile = TRAJ_TRAPEZOIDAL};
  ehs_ctrl_ref r;
  ehs_ctrl_ref_eval(&task, 60000000000LL, &r);
  SD_CHECK_NEAR(r.x, 0.19 + 0.5 * 4.31, 1e-12);
  SD_CHECK_NEAR(r.xd, 1.5 / 120.0 * 4.31, 1e-12);
  SD_CHECK_NEAR(r.q2, 0.5 * 135.0 * DEG, 1e-12);
  ehs_ctrl_ref_eval(&task, 20000000000LL, &r);
  SD_CHECK_NEAR(r.x, 0.19 + 4.31 / 16.0, 1e-12);
  SD_CHECK_NEAR(r.xdd, 4.5 / (120.0 * 120.0) * 4.31, 1e-15);
  ehs_ctrl_ref_eval(&task, 200000000000LL, &r);
  SD_CHECK_NEAR(r.x, 4.5, 1e-15);
  SD_CHECK(r.xd == 0.0 && r.xdd == 0.0);
}

/* ------------------------------------------------------- closed-loop deploy */

typedef struct sim_cfg {
  ehs_ctrl_kind kind;
  double f_y_limit;      /* [N] controller limit and plant saturation */
  double x1, q2_1;       /* targets */
  double T, settle;      /* [s] profile duration, settle after it */
  int preview;           /* MPC: 1 = step_preview, 0 = ehs_ctrl_step */
  int check_mpc_qp;      /* compare the MPC's cost with the clipped unconstrained */
} sim_cfg;

typedef struct sim_result {
  double rms_err, max_err, rms_fy, max_fy, max_tau2, max_tau3;
  double x_end, q2_end, q3_end;
  double max_u_seq;      /* largest |u_j| over the MPC's sequences */
  double worst_cost_excess; /* max of (J_mpc - J_clipped) / (1 + |J_clipped|) */
  int errors, steps;
} sim_result;

typedef struct plant {
  double x, xd, q2, q2d, q3, q3d;
} plant;

#define C_Y 0.01 /* [N s/m] bar friction (Table I) */
#define C_Q 0.01 /* [N m s/rad] J2/J3 friction */

static void plant_deriv(const ehs_geom *g, const plant *s, double f_y, double tau2, double tau3,
                        plant *d) {
  double y = 0.0;
  const int r = ehs_y_of_x(g, s->x, &y);
  SD_CHECK(r == 0);
  const double dydx = 1.0 / ehs_dxdy(g, y);
  d->x = s->xd;
  d->xd = (f_y * dydx - C_Y * dydx * dydx * s->xd) / plant_m_x(g);
  d->q2 = s->q2d;
  d->q2d = (tau2 - C_Q * s->q2d) / plant_I2(g, s->x);
  d->q3 = s->q3d;
  d->q3d = (tau3 - C_Q * s->q3d) / plant_I3(g, s->x, s->q2);
}

static void plant_axpy(plant *o, const plant *a, double h, const plant *d) {
  o->x = a->x + h * d->x;
  o->xd = a->xd + h * d->xd;
  o->q2 = a->q2 + h * d->q2;
  o->q2d = a->q2d + h * d->q2d;
  o->q3 = a->q3 + h * d->q3;
  o->q3d = a->q3d + h * d->q3d;
}

/* RK4, then the stroke's hard stops (inelastic). */
static void plant_rk4(const ehs_geom *g, plant *s, double f_y, double tau2, double tau3, double h) {
  plant k1, k2, k3, k4, t;
  plant_deriv(g, s, f_y, tau2, tau3, &k1);
  plant_axpy(&t, s, 0.5 * h, &k1);
  plant_deriv(g, &t, f_y, tau2, tau3, &k2);
  plant_axpy(&t, s, 0.5 * h, &k2);
  plant_deriv(g, &t, f_y, tau2, tau3, &k3);
  plant_axpy(&t, s, h, &k3);
  plant_deriv(g, &t, f_y, tau2, tau3, &k4);
  s->x += h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x);
  s->xd += h / 6.0 * (k1.xd + 2.0 * k2.xd + 2.0 * k3.xd + k4.xd);
  s->q2 += h / 6.0 * (k1.q2 + 2.0 * k2.q2 + 2.0 * k3.q2 + k4.q2);
  s->q2d += h / 6.0 * (k1.q2d + 2.0 * k2.q2d + 2.0 * k3.q2d + k4.q2d);
  s->q3 += h / 6.0 * (k1.q3 + 2.0 * k2.q3 + 2.0 * k3.q3 + k4.q3);
  s->q3d += h / 6.0 * (k1.q3d + 2.0 * k2.q3d + 2.0 * k3.q3d + k4.q3d);
  const double lo = ehs_x_folded(g), hi = ehs_reach(g);
  if (s->x < lo) {
    s->x = lo;
    if (s->xd < 0.0) s->xd = 0.0;
  }
  if (s->x > hi) {
    s->x = hi;
    if (s->xd > 0.0) s->xd = 0.0;
  }
}

static double sat(double v, double lim) { return v > lim ? lim : (v < -lim ? -lim : v); }

/* Plant at 1 kHz, controller at 10 Hz, the command of tick k applied from
 * tick k+1 (one tick of latency), bar force saturated in the plant. */
static void sim_run(const sim_cfg *c, sim_result *res) {
  ehs_geom g;
  ehs_geom_default(&g);
  ehs_ctrl_params p;
  ehs_ctrl_default_params(&p, &g, c->kind, c->f_y_limit, 0.2, 10.0);
  ehs_ctrl_state st;
  memset(res, 0, sizeof *res);
  const int ri = ehs_ctrl_init(&st, &p);
  SD_CHECK(ri == 0);
  if (ri != 0) {
    res->errors = 1;
    return;
  }
  const ehs_ctrl_task task = {.q3_0 = 0.0, .q2_0 = 0.0, .x_0 = ehs_x_folded(&g), .q3_1 = 0.0,
                              .q2_1 = c->q2_1, .x_1 = c->x1, .t0_ns = 0,
                              .T_ns = (int64_t)(c->T * 1e9 + 0.5), .profile = TRAJ_TRAPEZOIDAL};
  plant s = {.x = ehs_x_folded(&g)};
  const int per_tick = 100; /* 1 kHz plant steps per 10 Hz tick */
  const int n_ticks = (int)((c->T + c->settle) * 10.0 + 0.5);
  const double h = 1e-3, dt = 0.1;
  double applied_fy = 0.0, applied_t2 = 0.0, applied_t3 = 0.0;
  double se = 0.0, sf = 0.0;
  long n_e = 0;
  ehs_ctrl_ref preview[EHS_CTRL_MPC_MAX_HORIZON + 1];
  double useq[EHS_CTRL_MPC_MAX_HORIZON], uunc[EHS_CTRL_MPC_MAX_HORIZON];
  for (int k = 0; k < n_ticks; k++) {
    const int64_t t_ns = (int64_t)k * 100000000LL;
    double y = 0.0;
    SD_CHECK(ehs_y_of_x(&g, s.x, &y) == 0);
    const ehs_ctrl_meas m = {.q3 = s.q3, .q2 = s.q2, .y = y, .q3d = s.q3d, .q2d = s.q2d,
                             .yd = s.xd / ehs_dxdy(&g, y)};
    for (int j = 0; j <= p.mpc_horizon; j++)
      ehs_ctrl_ref_eval(&task, t_ns + (int64_t)j * 100000000LL, &preview[j]);
    ehs_ctrl_out out;
    int r;
    if (c->kind == EHS_CTRL_MPC && !c->preview)
      r = ehs_ctrl_step(&st, &p, &preview[0], &m, dt, &out);
    else
      r = ehs_ctrl_step_preview(&st, &p, preview, p.mpc_horizon + 1, &m, dt, &out);
    if (r != 0) res->errors++;
    res->max_fy = fmax(res->max_fy, fabs(out.f_y_N));
    res->max_tau2 = fmax(res->max_tau2, fabs(out.tau2_Nm));
    res->max_tau3 = fmax(res->max_tau3, fabs(out.tau3_Nm));
    sf += out.f_y_N * out.f_y_N;
    if (c->kind == EHS_CTRL_MPC && c->check_mpc_qp) {
      const ehs_mpc *mpc = (const ehs_mpc *)st.mpc;
      const int H = ehs_mpc_horizon(mpc);
      SD_CHECK(ehs_mpc_last_solution(mpc, useq) == 0);
      SD_CHECK(ehs_mpc_last_unconstrained(mpc, uunc) == 0);
      for (int j = 0; j < H; j++) {
        res->max_u_seq = fmax(res->max_u_seq, fabs(useq[j]));
        uunc[j] = sat(uunc[j], c->f_y_limit);
      }
      double J_sol = 0.0, J_clip = 0.0;
      SD_CHECK(ehs_mpc_objective(mpc, useq, &J_sol) == 0);
      SD_CHECK(ehs_mpc_objective(mpc, uunc, &J_clip) == 0);
      SD_CHECK_NEAR(J_sol, out.mpc_cost, 1e-9 * (1.0 + fabs(J_sol)));
      res->worst_cost_excess =
          fmax(res->worst_cost_excess, (out.mpc_cost - J_clip) / (1.0 + fabs(J_clip)));
    }
    for (int i = 0; i < per_tick; i++) {
      ehs_ctrl_ref rr;
      ehs_ctrl_ref_eval(&task, t_ns + (int64_t)i * 1000000LL, &rr);
      const double e = rr.x - s.x;
      se += e * e;
      n_e++;
      res->max_err = fmax(res->max_err, fabs(e));
      plant_rk4(&g, &s, sat(applied_fy, 40.0), applied_t2, applied_t3, h);
    }
    /* latency: this tick's command acts from the next tick on */
    applied_fy = out.f_y_N;
    applied_t2 = out.tau2_Nm;
    applied_t3 = out.tau3_Nm;
  }
  res->rms_err = sqrt(se / (double)n_e);
  res->rms_fy = sqrt(sf / (double)n_ticks);
  res->x_end = s.x;
  res->q2_end = s.q2;
  res->q3_end = s.q3;
  res->steps = n_ticks;
  ehs_ctrl_fini(&st);
}

/* The paper's deployment: folded to 4.5 m, J2 0 -> 135 deg, 120 s trapezoid,
 * 20 s settle, J1 limited to 40 N, J2/J3 to 0.2 N m. */
static void deploy(ehs_ctrl_kind kind, int preview, int assert_tol, sim_result *r) {
  const sim_cfg c = {.kind = kind, .f_y_limit = 40.0, .x1 = 4.5, .q2_1 = 135.0 * DEG,
                     .T = 120.0, .settle = 20.0, .preview = preview, .check_mpc_qp = 0};
  sim_run(&c, r);
  SD_CHECK(r->errors == 0);
  SD_CHECK(r->max_fy <= 40.0);
  SD_CHECK(r->max_tau2 <= 0.2 && r->max_tau3 <= 0.2);
  SD_CHECK(isfinite(r->rms_err) && isfinite(r->x_end));
  if (assert_tol) {
    SD_CHECK_NEAR(r->x_end, 4.5, 0.02);
    SD_CHECK_NEAR(r->q2_end, 135.0 * DEG, 0.5 * DEG);
    SD_CHECK_NEAR(r->q3_end, 0.0, 0.5 * DEG);
  }
}

static void print_row(const char *name, const sim_result *r) {
  printf("| %-26s | %12.4f | %12.4f | %12.3f | %12.3f | %9.4f | %8.3f |\n", name, r->rms_err * 100.0,
         r->max_err * 100.0, r->rms_fy, r->max_fy, r->x_end, r->q2_end / DEG);
}

/* The baseline is expected to track badly (fixed gains on a plant whose
 * gain changes ~200x along the stroke): it must still converge, to a loose
 * bound, and J2/J3 (PID on the angle) must be as good as with the others. */
static void ctrl_deploy_pid(void) {
  sim_result r;
  deploy(EHS_CTRL_PID, 1, 0, &r);
  print_row("PID on y (fixed gains)", &r);
  SD_CHECK_NEAR(r.x_end, 4.5, 0.2);
  SD_CHECK_NEAR(r.q2_end, 135.0 * DEG, 0.5 * DEG);
  SD_CHECK(r.max_err > 0.1); /* the nonlinearity shows: > 10 cm at some point */
}
static void ctrl_deploy_gain_scheduled(void) {
  sim_result r;
  deploy(EHS_CTRL_GAIN_SCHEDULED, 1, 1, &r);
  print_row("gain scheduled", &r);
}
static void ctrl_deploy_mpc(void) {
  sim_result r;
  deploy(EHS_CTRL_MPC, 1, 1, &r);
  print_row("MPC (preview)", &r);
}
static void ctrl_deploy_mpc_extrapolated(void) {
  sim_result r;
  deploy(EHS_CTRL_MPC, 0, 1, &r);
  print_row("MPC (extrapolated ref)", &r);
}

static void controller_comparison(void) {
  sim_result r[4];
  deploy(EHS_CTRL_PID, 1, 0, &r[0]);
  deploy(EHS_CTRL_GAIN_SCHEDULED, 1, 1, &r[1]);
  deploy(EHS_CTRL_MPC, 1, 1, &r[2]);
  deploy(EHS_CTRL_MPC, 0, 1, &r[3]);
  printf("EHS deployment 0.19 -> 4.5 m, J2 0 -> 135 deg, trapezoid 120 s + 20 s settle,\n"
         "controller 10 Hz with one tick of latency, plant RK4 1 kHz, |F_y| <= 40 N\n");
  printf("| %-26s | %12s | %12s | %12s | %12s | %9s | %8s |\n", "controller (J1)", "RMS err [cm]",
         "max err [cm]", "RMS|F_y| [N]", "max|F_y| [N]", "x_end [m]", "q2 [deg]");
  printf("|----------------------------|--------------|--------------|--------------|--------------|-----------|----------|\n");
  print_row("PID on y (fixed gains)", &r[0]);
  print_row("gain scheduled", &r[1]);
  print_row("MPC (preview)", &r[2]);
  print_row("MPC (extrapolated ref)", &r[3]);
}

/* Too fast for 20 N: 0.19 -> 4.5 m in 10 s needs |F_x| = m_x 4.5 d/T^2
 * = 0.136 N, i.e. |F_y| = 144 N at the folded end (|dx/dy| = 1058). */
static void mpc_constraints_active(void) {
  const sim_cfg c = {.kind = EHS_CTRL_MPC, .f_y_limit = 20.0, .x1 = 4.5, .q2_1 = 0.0,
                     .T = 10.0, .settle = 10.0, .preview = 1, .check_mpc_qp = 1};
  sim_result r;
  sim_run(&c, &r);
  SD_CHECK(r.errors == 0);
  SD_CHECK(r.max_fy <= 20.0);
  SD_CHECK(r.max_u_seq <= 20.0);
  SD_CHECK(r.max_fy == 20.0); /* the constraint was active */
  SD_CHECK(r.worst_cost_excess <= 1e-12);
  printf("fast deployment at 20 N: max |F_y| %.3f N, max err %.3f m, x_end %.4f m, "
         "worst (J_mpc - J_clipped)/(1+|J_clipped|) = %.3g\n",
         r.max_fy, r.max_err, r.x_end, r.worst_cost_excess);
}

/* ------------------------------------------------------------- box QP check */

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;
static double rnd(void) { /* uniform [-1, 1) */
  rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(rng_state >> 11) / 4503599627370496.0 - 1.0;
}

/* Solve A z = b (n <= 4) by Gaussian elimination with partial pivoting. */
static int small_solve(int n, double A[4][4], double b[4], double z[4]) {
  for (int c = 0; c < n; c++) {
    int piv = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
    if (fabs(A[piv][c]) < 1e-300) return -1;
    for (int k = 0; k < n; k++) {
      const double t = A[c][k];
      A[c][k] = A[piv][k];
      A[piv][k] = t;
    }
    const double tb = b[c];
    b[c] = b[piv];
    b[piv] = tb;
    for (int r = c + 1; r < n; r++) {
      const double f = A[r][c] / A[c][c];
      for (int k = c; k < n; k++) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    double v = b[r];
    for (int k = r + 1; k < n; k++) v -= A[r][k] * z[k];
    z[r] = v / A[r][r];
  }
  return 0;
}

static double qp_obj(int n, const double *H, const double *g, const double *x) {
  double J = 0.0;
  for (int i = 0; i < n; i++) {
    J += g[i] * x[i];
    for (int k = 0; k < n; k++) J += 0.5 * x[i] * H[i * n + k] * x[k];
  }
  return J;
}

/* Exhaustive active sets: every variable free, at its lower or at its upper
 * bound (3^n patterns); the best primal-feasible stationary point of the
 * free subspace is the optimum. */
static void qp_exhaustive(int n, const double *H, const double *g, const double *lo,
                          const double *hi, double *best) {
  double J_best = INFINITY;
  int pat_n = 1;
  for (int i = 0; i < n; i++) pat_n *= 3;
  for (int pat = 0; pat < pat_n; pat++) {
    int st[4], free_idx[4], nf = 0, q = pat;
    double x[4];
    for (int i = 0; i < n; i++) {
      st[i] = q % 3;
      q /= 3;
      if (st[i] == 0) free_idx[nf++] = i;
      x[i] = st[i] == 1 ? lo[i] : (st[i] == 2 ? hi[i] : 0.0);
    }
    if (nf > 0) {
      double A[4][4], b[4], z[4];
      for (int a = 0; a < nf; a++) {
        const int i = free_idx[a];
        b[a] = -g[i];
        for (int k = 0; k < n; k++)
          if (st[k] != 0) b[a] -= H[i * n + k] * x[k];
        for (int c = 0; c < nf; c++) A[a][c] = H[i * n + free_idx[c]];
      }
      if (small_solve(nf, A, b, z) != 0) continue;
      int feas = 1;
      for (int a = 0; a < nf; a++) {
        x[free_idx[a]] = z[a];
        if (z[a] < lo[free_idx[a]] - 1e-12 || z[a] > hi[free_idx[a]] + 1e-12) feas = 0;
      }
      if (!feas) continue;
    }
    const double J = qp_obj(n, H, g, x);
    if (J < J_best) {
      J_best = J;
      for (int i = 0; i < n; i++) best[i] = x[i];
    }
  }
}

static void mpc_qp_exhaustive(void) {
  int n_active = 0;
  for (int trial = 0; trial < 300; trial++) {
    const int n = 2 + trial % 3;
    double A[16], H[16], g[4], lo[4], hi[4], x[4] = {0}, xb[4];
    for (int i = 0; i < n * n; i++) A[i] = rnd();
    for (int i = 0; i < n; i++)
      for (int k = 0; k < n; k++) {
        double v = i == k ? 0.05 : 0.0;
        for (int l = 0; l < n; l++) v += A[l * n + i] * A[l * n + k];
        H[i * n + k] = v;
      }
    for (int i = 0; i < n; i++) {
      g[i] = 3.0 * rnd();
      lo[i] = -0.1 - fabs(rnd());
      hi[i] = 0.1 + fabs(rnd());
      x[i] = 2.0 * rnd(); /* warm start anywhere, clipped by the solver */
    }
    double obj = 0.0;
    SD_CHECK(ehs_mpc_box_qp(n, H, g, lo, hi, 5000, x, &obj) == 0);
    qp_exhaustive(n, H, g, lo, hi, xb);
    for (int i = 0; i < n; i++) {
      SD_CHECK_NEAR(x[i], xb[i], 1e-6);
      SD_CHECK(x[i] >= lo[i] && x[i] <= hi[i]);
      if (xb[i] == lo[i] || xb[i] == hi[i]) n_active++;
    }
    SD_CHECK_NEAR(obj, qp_obj(n, H, g, xb), 1e-9 * (1.0 + fabs(obj)));
  }
  SD_CHECK(n_active > 100); /* the random problems do exercise the bounds */
  printf("300 random box QPs (n = 2..4), %d active bounds at the optimum\n", n_active);
}

/* --------------------------------------------------------- limits, errors */

static void ctrl_limits(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  for (int kind = 0; kind < 3; kind++) {
    ehs_ctrl_params p;
    ehs_ctrl_default_params(&p, &g, (ehs_ctrl_kind)kind, 40.0, 0.2, 10.0);
    ehs_ctrl_state st;
    SD_CHECK(ehs_ctrl_init(&st, &p) == 0);
    const double ys[3] = {g.y_min, 0.5 * (g.y_min + g.y_max), g.y_max};
    for (int iy = 0; iy < 3; iy++)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        /* far reference, large acceleration and rate demands */
        const ehs_ctrl_ref ref = {.q3 = sgn * 3.0, .q2 = -sgn * 3.0, .x = sgn > 0 ? 5.0 : 0.2,
                                  .q3d = sgn * 1.0, .q2d = -sgn * 1.0, .xd = sgn * 1.0,
                                  .q3dd = sgn * 100.0, .q2dd = -sgn * 100.0, .xdd = sgn * 100.0};
        const ehs_ctrl_meas m = {.q3 = 0.0, .q2 = 0.0, .y = ys[iy], .q3d = 0.0, .q2d = 0.0,
                                 .yd = 0.0};
        ehs_ctrl_out out;
        for (int k = 0; k < 20; k++) {
          SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.1, &out) == 0);
          SD_CHECK(fabs(out.f_y_N) <= 40.0);
          SD_CHECK(fabs(out.tau2_Nm) <= 0.2 && fabs(out.tau3_Nm) <= 0.2);
        }
        /* extension outward needs F_y < 0 (dx/dy < 0), at the limit (the
         * baseline PID has no feed-forward: only its sign is checked) */
        if (kind != EHS_CTRL_PID)
          SD_CHECK_NEAR(out.f_y_N, -sgn * 40.0, 1e-12);
        else
          SD_CHECK(out.f_y_N * sgn < 0.0);
        SD_CHECK_NEAR(out.tau3_Nm, sgn * 0.2, 1e-15);
        SD_CHECK_NEAR(out.tau2_Nm, -sgn * 0.2, 1e-15);
        ehs_ctrl_reset(&st);
      }
    ehs_ctrl_fini(&st);
    SD_CHECK(st.mpc == NULL);
  }
}

static void ctrl_errors(void) {
  ehs_geom g;
  ehs_geom_default(&g);
  ehs_ctrl_params p;
  ehs_ctrl_default_params(&p, &g, EHS_CTRL_MPC, 40.0, 0.2, 10.0);
  SD_CHECK(p.mpc_horizon == 15);
  ehs_ctrl_state st;
  SD_CHECK(ehs_ctrl_init(&st, &p) == 0);
  const ehs_ctrl_ref ref = {.x = 1.0};
  ehs_ctrl_meas m = {.y = 0.2};
  ehs_ctrl_out out = {.f_y_N = 1.0};
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.0, &out) == EHS_CTRL_EDT);
  SD_CHECK(out.f_y_N == 0.0);
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.05, &out) == EHS_CTRL_EDT); /* MPC: 1/10 s */
  m.y = g.L_L;
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.1, &out) == EHS_CTRL_EMEAS);
  m.y = NAN;
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.1, &out) == EHS_CTRL_EMEAS);
  m.y = 0.2;
  const ehs_ctrl_ref bad = {.x = NAN};
  SD_CHECK(ehs_ctrl_step(&st, &p, &bad, &m, 0.1, &out) == EHS_CTRL_EREF);
  SD_CHECK(ehs_ctrl_step_preview(&st, &p, &ref, 0, &m, 0.1, &out) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.1, &out) == 0);
  ehs_ctrl_fini(&st);
  p.mpc_horizon = 9; /* 0.9 s at 10 Hz */
  SD_CHECK(ehs_ctrl_init(&st, &p) == EHS_CTRL_EHORIZON);
  SD_CHECK(st.mpc == NULL);
  p.mpc_horizon = 15;
  p.f_y_max_N = -1.0;
  SD_CHECK(ehs_ctrl_init(&st, &p) == EHS_CTRL_EINVAL);
  SD_CHECK(strcmp(ehs_ctrl_strerror(EHS_CTRL_EHORIZON), "MPC horizon shorter than 1 s or too long") == 0);
  SD_CHECK(strcmp(ehs_ctrl_strerror(0), "ok") == 0);
  /* other kinds accept any dt > 0 */
  ehs_ctrl_default_params(&p, &g, EHS_CTRL_GAIN_SCHEDULED, 40.0, 0.2, 10.0);
  SD_CHECK(ehs_ctrl_init(&st, &p) == 0 && st.mpc == NULL);
  SD_CHECK(ehs_ctrl_step(&st, &p, &ref, &m, 0.05, &out) == 0);
  ehs_ctrl_fini(&st);
}


/* ------------------------------------------------------ compliant mode */

/* Default compliance for the default boom, Table I limits, 10 Hz. */
static void comp_setup(ehs_geom *g, ehs_ctrl_comp_params *p, ehs_ctrl_comp_state *st) {
  ehs_geom_default(g);
  ehs_ctrl_comp_default_params(p, g, 20.0, 0.2, 10.0);
  SD_CHECK(ehs_ctrl_comp_init(st, p) == 0);
}

static ehs_ctrl_meas meas_at_x(const ehs_geom *g, double x, double xd) {
  double y = 0.0;
  SD_CHECK(ehs_y_of_x(g, x, &y) == 0);
  const ehs_ctrl_meas m = {.y = y, .yd = xd / ehs_dxdy(g, y)};
  return m;
}

/* Defaults as documented: 0.02 N preload, c_x = (10/4) m_x, d_q = 10/4,
 * wn_q = 0.2.  At rest at the anchor the bar force is the preload mapped by
 * eq. 1's Jacobian, F_y = F_x dx/dy (virtual work F_x dx = F_y dy), toward
 * extension (F_y < 0), until the bar limit clamps it near folded; no torques.
 *   bc -l <<< 'y=sqrt(0.22^2-((2-0.08)/23)^2); -0.02*23*y/sqrt(0.22^2-y^2)' -> -1.1216... */
static void comp_preload_jacobian(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  SD_CHECK(p.preload_x_N == 0.02 && p.wn_q_radps == 0.2 && p.d_q_per_s == 2.5);
  SD_CHECK_NEAR(p.c_x_Nspm, 2.5 * plant_m_x(&g), 1e-15);
  SD_CHECK_NEAR(p.c_x_Nspm, 1.525, 1e-12); /* 2.5 (1.2/4 + 0.31) */
  const double xs[] = {0.5, 1.0, 2.0, 3.0, 4.0, 4.5, ehs_reach(&g)};
  for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
    ehs_ctrl_comp_reset(&st);
    const ehs_ctrl_meas m = meas_at_x(&g, xs[i], 0.0);
    ehs_ctrl_out o;
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
    const double dxdy = ehs_dxdy(&g, m.y);
    SD_CHECK_NEAR(o.f_y_N, 0.02 * dxdy, 1e-15 * fabs(dxdy));
    SD_CHECK(o.f_y_N < 0.0);
    SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), 0.02, 1e-15); /* the documented extension force */
    SD_CHECK(o.tau2_Nm == 0.0 && o.tau3_Nm == 0.0 && o.mpc_cost == 0.0);
  }
  ehs_ctrl_comp_reset(&st);
  ehs_ctrl_meas m = meas_at_x(&g, 2.0, 0.0);
  ehs_ctrl_out o;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(o.f_y_N, -1.1216287643732, 1e-12);
  m = meas_at_x(&g, ehs_reach(&g), 0.0);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(o.f_y_N, -0.02 * 4.966568147779965, 1e-12);
  /* near folded |dx/dy| ~ 10^3: the bar limit clamps (toward extension) */
  m.y = g.y_max;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK(0.02 * fabs(ehs_dxdy(&g, g.y_max)) > 20.0);
  SD_CHECK(o.f_y_N == -20.0);
  printf("preload 0.02 N on x -> bar force %.4f N at reach, %.4f N at 2 m, clamped at -20 N folded\n",
         -0.02 * 4.966568147779965, -1.1216287643732);
}

/* Latched: no preload, a spring of k_x = 1 N/m about the extension of the
 * first latched step, F_x = -k_x (x - x_l) - c_x xd (through eq. 1's
 * Jacobian); the anchor holds while latched and is taken again after an
 * unlatch; unlatched, the preload is back. */
static void comp_hold_spring(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  SD_CHECK(p.k_x_hold_Npm == 1.0);
  ehs_ctrl_out o;
  st.latched = 1;
  ehs_ctrl_meas m = meas_at_x(&g, 4.0, 0.0);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0); /* anchors x_l = 4.0 */
  SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), 0.0, 1e-15);
  const double dx[] = {0.03, -0.05, 0.001};
  for (size_t i = 0; i < 3; i++) {
    m = meas_at_x(&g, 4.0 + dx[i], 0.01);
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
    SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), -1.0 * dx[i] - p.c_x_Nspm * 0.01, 1e-9);
  }
  st.latched = 0; /* unlatched: the preload, the hold anchor forgotten */
  m = meas_at_x(&g, 4.2, 0.0);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), 0.02, 1e-12);
  st.latched = 1; /* latched again at 4.2: the new anchor */
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), 0.0, 1e-12);
  m = meas_at_x(&g, 4.1, 0.0);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), 0.1, 1e-9);
  p.k_x_hold_Npm = -1.0;
  SD_CHECK(ehs_ctrl_comp_params_validate(&p) != 0);
}

/* A hold target: the anchor starts at the latch's extension and moves
 * toward the target at x_hold_rate_mps, never faster, then stays; the
 * spring is -k (x - anchor) throughout. */
static void comp_hold_target(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  SD_CHECK(p.x_hold_rate_mps == 0.005);
  const double dt = 0.1, x_l = 4.03, x_t = 4.00; /* latched 3 cm long */
  st.latched = 1;
  st.x_hold_target_m = x_t;
  const ehs_ctrl_meas m = meas_at_x(&g, x_l, 0.0);
  ehs_ctrl_out o;
  double anchor = x_l;
  for (int k = 1; k <= 100; k++) { /* 6 s to go at 5 mm/s; 10 s stepped */
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, dt, &o) == 0);
    anchor = fmax(x_t, x_l - p.x_hold_rate_mps * dt * k);
    SD_CHECK_NEAR(st.x_hold_m, anchor, 1e-12);
    SD_CHECK_NEAR(ehs_fx_of_fy(&g, m.y, o.f_y_N), -p.k_x_hold_Npm * (x_l - anchor), 1e-9);
  }
  SD_CHECK(st.x_hold_m == x_t); /* reached, held */
  st.x_hold_target_m = NAN; /* no target: the anchor stays where it is */
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, dt, &o) == 0);
  SD_CHECK(st.x_hold_m == x_t);
  /* a target beyond the boom's travel (extend_m 5.0 plus the 0.07 m
   * standoff > the 5.026 m reach; below folded): the anchor stops at the
   * travel's end, where the spring is slack at that end */
  const double ends[2] = {ehs_reach(&g), ehs_x_folded(&g)}, targets[2] = {5.07, 0.05};
  for (int c = 0; c < 2; c++) {
    const double x_c = c == 0 ? 5.0 : 0.25;
    ehs_ctrl_comp_reset(&st);
    st.latched = 1;
    st.x_hold_target_m = targets[c];
    const ehs_ctrl_meas mc = meas_at_x(&g, x_c, 0.0);
    for (int k = 0; k < 200; k++) SD_CHECK(ehs_ctrl_comp_step(&st, &p, &mc, dt, &o) == 0);
    printf("hold target %.3f m: anchor %.4f m (travel end %.4f m)\n", targets[c], st.x_hold_m, ends[c]);
    SD_CHECK_NEAR(st.x_hold_m, ends[c], 1e-12);
    const ehs_ctrl_meas me = meas_at_x(&g, ends[c], 0.0);
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &me, dt, &o) == 0);
    SD_CHECK_NEAR(ehs_fx_of_fy(&g, me.y, o.f_y_N), 0.0, 1e-9);
  }
  p.x_hold_rate_mps = -0.001;
  SD_CHECK(ehs_ctrl_comp_params_validate(&p) != 0);
}

/* Damping opposes the rates, exactly -c_x xd on x (through the Jacobian)
 * and -d_q I qd on J2/J3; the stiffness restores toward the anchor,
 * -wn_q^2 I (q - q_anchor); the drive power of the damping is <= 0. */
static void comp_damping_stiffness(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  const double x = 3.0;
  ehs_ctrl_meas m = meas_at_x(&g, x, 0.0);
  m.q2 = 0.4;
  m.q3 = -0.3;
  ehs_ctrl_out o;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0); /* anchors at (q2, q3) = (0.4, -0.3) */
  SD_CHECK(st.anchored && st.q2_anchor_rad == 0.4 && st.q3_anchor_rad == -0.3);
  const double I2 = plant_I2(&g, x), I3 = plant_I3(&g, x, 0.4);
  const double rates[] = {-0.05, -0.01, 0.003, 0.02};
  for (size_t i = 0; i < 4; i++) {
    const double xd = rates[i];
    ehs_ctrl_meas mi = meas_at_x(&g, x, xd);
    mi.q2 = 0.4;
    mi.q3 = -0.3;
    mi.q2d = 0.2 * rates[i]; /* within the 0.2 N m limit: I2(3 m) = 4.99 kg m^2 */
    mi.q3d = -0.2 * rates[i];
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &mi, 0.1, &o) == 0);
    const double f_x = ehs_fx_of_fy(&g, mi.y, o.f_y_N);
    SD_CHECK_NEAR(f_x - 0.02, -p.c_x_Nspm * xd, 1e-12);
    SD_CHECK((f_x - 0.02) * xd < 0.0);
    /* power into the bar = power into the extension (virtual work) */
    SD_CHECK_NEAR(o.f_y_N * mi.yd, f_x * xd, 1e-15);
    SD_CHECK_NEAR(o.tau2_Nm, -2.5 * I2 * mi.q2d, 1e-12);
    SD_CHECK_NEAR(o.tau3_Nm, -2.5 * I3 * mi.q3d, 1e-12);
    SD_CHECK(o.tau2_Nm * mi.q2d < 0.0 && o.tau3_Nm * mi.q3d < 0.0);
  }
  /* deflected from the anchor, at rest: restoring, wn_q^2 I per radian */
  m.q2 = 0.4 + 0.05;
  m.q3 = -0.3 - 0.1;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(o.tau2_Nm, -0.04 * plant_I2(&g, x) * 0.05, 1e-14);
  SD_CHECK_NEAR(o.tau3_Nm, 0.04 * plant_I3(&g, x, 0.45) * 0.1, 1e-14);
  /* d dt = 1/4 at 10 Hz for both (header) */
  SD_CHECK_NEAR(p.c_x_Nspm / plant_m_x(&g) * 0.1, 0.25, 1e-15);
  SD_CHECK_NEAR(p.d_q_per_s * 0.1, 0.25, 1e-15);
}

/* Limits hold for any rate and deflection, with the right signs. */
static void comp_limits(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  const double ys[3] = {g.y_min, 0.5 * (g.y_min + g.y_max), g.y_max};
  for (int iy = 0; iy < 3; iy++)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      ehs_ctrl_comp_reset(&st);
      ehs_ctrl_meas m = {.y = ys[iy]};
      ehs_ctrl_out o;
      SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0); /* anchor at 0, 0 */
      m.q2 = sgn * 3.0;
      m.q3 = -sgn * 3.0;
      m.q2d = sgn * 2.0;
      m.q3d = -sgn * 2.0;
      m.yd = -sgn * 5.0 / fabs(ehs_dxdy(&g, ys[iy])); /* xd = sgn 5 m/s */
      SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
      SD_CHECK(fabs(o.f_y_N) <= 20.0 && fabs(o.tau2_Nm) <= 0.2 && fabs(o.tau3_Nm) <= 0.2);
      /* xd = 5 sgn: damping 7.6 N on x beats the preload: F_x has -sgn's sign */
      SD_CHECK(ehs_fx_of_fy(&g, m.y, o.f_y_N) * sgn < 0.0);
      /* clamped where the inertia makes the impedance exceed the limit
       * (not folded: I2(0.19 m) = 0.0055 kg m^2) */
      const double x = ehs_x_of_y(&g, ys[iy]);
      const double t2 = -plant_I2(&g, x) * (0.04 * m.q2 + 2.5 * m.q2d);
      const double t3 = -plant_I3(&g, x, m.q2) * (0.04 * m.q3 + 2.5 * m.q3d);
      SD_CHECK_NEAR(o.tau2_Nm, sat(t2, 0.2), 1e-12);
      SD_CHECK_NEAR(o.tau3_Nm, sat(t3, 0.2), 1e-12);
      if (iy < 2) SD_CHECK(o.tau2_Nm == -sgn * 0.2 && o.tau3_Nm == sgn * 0.2);
      SD_CHECK(o.tau2_Nm * sgn < 0.0 && o.tau3_Nm * sgn > 0.0);
    }
  /* the vehicle's limits are the ones used (40 N, 0.1 N m) */
  ehs_ctrl_comp_default_params(&p, &g, 40.0, 0.1, 10.0);
  ehs_ctrl_comp_reset(&st);
  ehs_ctrl_meas m = {.y = g.y_max, .q2d = 10.0};
  ehs_ctrl_out o;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK_NEAR(o.f_y_N, 0.02 * ehs_dxdy(&g, g.y_max), 1e-12); /* -21.2 N: within 40 N */
  SD_CHECK(o.tau2_Nm == -0.1);
}

/* The anchor is taken at the first step after reset and kept until the
 * next reset; errors leave it and zero the outputs. */
static void comp_anchor_errors(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  SD_CHECK(st.anchored == 0);
  ehs_ctrl_meas m = meas_at_x(&g, 2.0, 0.0);
  ehs_ctrl_out o = {.f_y_N = 9.0, .tau2_Nm = 9.0, .tau3_Nm = 9.0};
  /* errors first: nothing anchored */
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.0, &o) == EHS_CTRL_EDT);
  SD_CHECK(o.f_y_N == 0.0 && o.tau2_Nm == 0.0 && o.tau3_Nm == 0.0 && !st.anchored);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, NAN, &o) == EHS_CTRL_EDT);
  ehs_ctrl_meas bad = m;
  bad.q2 = NAN;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &bad, 0.1, &o) == EHS_CTRL_EMEAS && !st.anchored);
  bad = m;
  bad.yd = INFINITY;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &bad, 0.1, &o) == EHS_CTRL_EMEAS);
  bad = m;
  bad.y = g.L_L;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &bad, 0.1, &o) == EHS_CTRL_EMEAS);
  bad.y = 0.0;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &bad, 0.1, &o) == EHS_CTRL_EMEAS);
  SD_CHECK(ehs_ctrl_comp_step(NULL, &p, &m, 0.1, &o) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_step(&st, NULL, &m, 0.1, &o) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, NULL, 0.1, &o) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, NULL) == EHS_CTRL_EINVAL);
  SD_CHECK(!st.anchored);
  /* anchor, then move: torque from the anchor; reset re-anchors */
  m.q2 = 0.2;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK(st.anchored && st.q2_anchor_rad == 0.2 && o.tau2_Nm == 0.0);
  m.q2 = 0.3;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK(st.q2_anchor_rad == 0.2 && o.tau2_Nm < 0.0);
  bad = m;
  bad.q3 = NAN;
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &bad, 0.1, &o) == EHS_CTRL_EMEAS && st.q2_anchor_rad == 0.2);
  ehs_ctrl_comp_reset(&st);
  SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
  SD_CHECK(st.q2_anchor_rad == 0.3 && o.tau2_Nm == 0.0);
  /* bad parameters */
  ehs_ctrl_comp_params q = p;
  q.c_x_Nspm = -1.0;
  SD_CHECK(ehs_ctrl_comp_params_validate(&q) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_init(&st, &q) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_step(&st, &q, &m, 0.1, &o) == EHS_CTRL_EINVAL && o.f_y_N == 0.0);
  q = p;
  q.wn_q_radps = NAN;
  SD_CHECK(ehs_ctrl_comp_params_validate(&q) == EHS_CTRL_EINVAL);
  q = p;
  q.f_y_max_N = 0.0;
  SD_CHECK(ehs_ctrl_comp_params_validate(&q) == EHS_CTRL_EINVAL);
  q = p;
  q.geom.y_min = q.geom.y_max;
  SD_CHECK(ehs_ctrl_comp_params_validate(&q) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_params_validate(NULL) == EHS_CTRL_EINVAL);
  SD_CHECK(ehs_ctrl_comp_init(NULL, &p) == EHS_CTRL_EINVAL);
  q = p;
  q.preload_x_N = 0.0; /* no preload is allowed */
  SD_CHECK(ehs_ctrl_comp_params_validate(&q) == 0);
}

/* One compliant port in closed loop: the test's plant (RK4 at 1 kHz, the
 * command of tick k applied over tick k+1, as the world with
 * command_latency_ticks 1), the law at 10 Hz, with an external force F_ext
 * on the extension and torque tau2_ext on J2 (the magnets' pull). */
typedef struct comp_sim {
  double x, xd, q2, q2d;
} comp_sim;

static void comp_plant(const ehs_geom *g, comp_sim *s, double f_y, double tau2, double F_ext,
                       double tau2_ext, double h) {
  /* J1 (x, xd) and J2 (q2, q2d), the x-dependence of I2 frozen over the
   * 1 ms step (x moves ~1e-5 m). */
  const double I2 = plant_I2(g, s->x), m_x = plant_m_x(g);
  double y = 0.0;
  SD_CHECK(ehs_y_of_x(g, s->x, &y) == 0);
  const double dydx = 1.0 / ehs_dxdy(g, y);
  const double a_x0 = (f_y * dydx + F_ext) / m_x, c_x = C_Y * dydx * dydx / m_x;
  /* exact for constant a0 and linear friction: v' = a0 - c v */
  const double e = exp(-c_x * h);
  const double v1 = a_x0 / c_x + (s->xd - a_x0 / c_x) * e;
  s->x += a_x0 / c_x * h + (s->xd - a_x0 / c_x) * (1.0 - e) / c_x;
  s->xd = v1;
  const double a2 = (tau2 + tau2_ext) / I2, c2 = C_Q / I2, e2 = exp(-c2 * h);
  s->q2 += a2 / c2 * h + (s->q2d - a2 / c2) * (1.0 - e2) / c2;
  s->q2d = a2 / c2 + (s->q2d - a2 / c2) * e2;
}

/* Stability with one tick of latency and the analytic steady states:
 * the extension creeps at f_pre / (c_x + c_y (dy/dx)^2) from any start
 * (here 0.2 m/s outward, and 0.1 m/s inward); J2 under a constant torque
 * settles at tau_ext / (wn_q^2 I2(x)) from the anchor, without overshoot
 * (overdamped, both discrete roots real). */
static void comp_closed_loop(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  const double starts[2] = {0.2, -0.1};
  for (int k = 0; k < 2; k++) {
    comp_sim s = {.x = 2.0, .xd = starts[k]};
    ehs_ctrl_comp_reset(&st);
    double applied = 0.0, max_dv = 0.0;
    for (int tick = 0; tick < 100; tick++) {
      double y = 0.0;
      SD_CHECK(ehs_y_of_x(&g, s.x, &y) == 0);
      const ehs_ctrl_meas m = {.y = y, .yd = s.xd / ehs_dxdy(&g, y)};
      ehs_ctrl_out o;
      SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
      for (int i = 0; i < 100; i++) comp_plant(&g, &s, applied, 0.0, 0.0, 0.0, 1e-3);
      applied = o.f_y_N;
      if (tick > 0) max_dv = fmax(max_dv, fabs(s.xd));
    }
    double y = 0.0;
    SD_CHECK(ehs_y_of_x(&g, s.x, &y) == 0);
    const double cf = C_Y / (ehs_dxdy(&g, y) * ehs_dxdy(&g, y));
    const double v_inf = 0.02 / (p.c_x_Nspm + cf);
    SD_CHECK_NEAR(s.xd, v_inf, 1e-9);
    SD_CHECK(max_dv <= fabs(starts[k]) + 1e-12); /* never faster than at the start */
    printf("extension from %+.2f m/s: creeps at %.6f m/s after 10 s (analytic %.6f)\n", starts[k], s.xd,
           v_inf);
  }
  /* J2 at x = 2 m under 0.05 N m (0.026 N at the 1.9 m lever) */
  p.preload_x_N = 0.0; /* hold x still for this part */
  comp_sim s = {.x = 2.0, .q2 = 0.1};
  ehs_ctrl_comp_reset(&st);
  const double tau_ext = 0.05;
  double applied = 0.0, q_max = 0.0;
  for (int tick = 0; tick < 9000; tick++) {
    double y = 0.0;
    SD_CHECK(ehs_y_of_x(&g, s.x, &y) == 0);
    const ehs_ctrl_meas m = {.y = y, .yd = s.xd / ehs_dxdy(&g, y), .q2 = s.q2, .q2d = s.q2d};
    ehs_ctrl_out o;
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
    for (int i = 0; i < 100; i++) comp_plant(&g, &s, 0.0, applied, 0.0, tau_ext, 1e-3);
    applied = o.tau2_Nm;
    q_max = fmax(q_max, s.q2);
  }
  const double defl = tau_ext / (0.04 * plant_I2(&g, 2.0));
  SD_CHECK_NEAR(s.q2 - 0.1, defl, 1e-5 * defl);
  SD_CHECK(q_max - 0.1 <= defl * (1.0 + 1e-5)); /* no overshoot */
  SD_CHECK_NEAR(s.x, 2.0, 1e-12);
  printf("J2 at 2 m under %.3f N m: deflection %.6f rad after 900 s (analytic %.6f), stiffness %.4f N m/rad\n",
         tau_ext, s.q2 - 0.1, defl, 0.04 * plant_I2(&g, 2.0));
}

/* Coaxial pull [N] of two default tips, a permanent (+x face, port 0) and a
 * partner (-x face, port 2) facing it, centres r apart (model/magnet/magnet.h). */
static double mag_pull(double r, double i_a) {
  mag_params mp;
  mag_coil_params cp;
  mag_default_params(&mp);
  mag_coil_default(&cp);
  int pa = 0, pb = 0;
  SD_CHECK(mag_port_polarity(0, &pa) == 0 && mag_port_polarity(2, &pb) == 0);
  const mag_tip a = {.owner = 1, .p_W = {0, 0, 0}, .u_W = {1, 0, 0}, .m_Am2 = mag_coil_moment(&cp, pa, i_a)};
  const mag_tip b = {.owner = 2, .p_W = {r, 0, 0}, .u_W = {-1, 0, 0}, .m_Am2 = mag_coil_moment(&cp, pb, 0.0)};
  double F_b[3], tau_a[3], tau_b[3];
  SD_CHECK(mag_pair_wrench(&mp, &a, &b, F_b, tau_a, tau_b) == 0);
  return -F_b[0]; /* pull on a toward b, > 0 when attracting */
}

/* The design claim of the gains: against the magnets' pull at 5 cm (the
 * dipole formula 3 mu0 m^2 / (2 pi r^4) = 61 mN) the preload is at most a
 * third, and the J2 spring resists a 5 cm lateral tip offset with under a
 * tenth of it, at any extension (tip lever L = x - x_folded / 2 from J2). */
static void comp_magnet_dominates(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  const double F5 = mag_pull(0.05, 0.0);
  SD_CHECK_NEAR(F5, 3.0 * MAG_MU0 * 0.8 * 0.8 / (2.0 * 3.14159265358979323846 * pow(0.05, 4)), 1e-12);
  SD_CHECK(F5 > 0.06 && F5 < 0.062);
  SD_CHECK(mag_pull(0.025, 0.0) > 0.95); /* the near-field cap, ~1 N */
  SD_CHECK(p.preload_x_N <= F5 / 3.0);
  double worst = 0.0;
  for (double x = 0.5; x <= ehs_reach(&g) + 1e-9; x += 0.25) {
    ehs_ctrl_meas m = meas_at_x(&g, x, 0.0);
    ehs_ctrl_out o0, o1;
    ehs_ctrl_comp_reset(&st);
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o0) == 0);
    const double L = x - 0.5 * ehs_x_folded(&g), dq = 0.05 / L; /* 5 cm at the tip */
    m.q2 += dq;
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o1) == 0);
    const double f_tip = fabs(o1.tau2_Nm - o0.tau2_Nm) / L;
    worst = fmax(worst, f_tip);
    SD_CHECK(f_tip < 0.1 * F5);
  }
  printf("magnet pull at 5 cm %.4f N, at 2.5 cm %.4f N; preload %.3f N; J2 spring at 5 cm lateral <= %.5f N\n",
         F5, mag_pull(0.025, 0.0), p.preload_x_N, worst);
}

/* A capture along the boom: the tip 8 cm from a fixed partner tip (two
 * permanent magnets, coaxial), the boom at 2 m, compliant.  The magnets'
 * work plus the preload's is an upper bound on the kinetic energy at
 * contact (faces touching: centres one magnet length, 10 mm, apart) --
 * damping only removes energy; latency could pump it.  The contact speed
 * is printed: the magnets' last ~1.5 cm at ~1 N take less than one tick. */
static void comp_magnet_capture(void) {
  ehs_geom g;
  ehs_ctrl_comp_params p;
  ehs_ctrl_comp_state st;
  comp_setup(&g, &p, &st);
  const double r0 = 0.08, r_contact = 0.010, x0 = 2.0;
  /* W = int F dr from contact to r0, composite Simpson (the integrand is
   * smooth on either side of the 25 mm cap: split there) */
  double W = 0.0;
  const double edges[3] = {r_contact, 0.025, r0};
  for (int seg = 0; seg < 2; seg++) {
    const int n = 2000;
    const double a = edges[seg], h = (edges[seg + 1] - a) / n;
    double sum = mag_pull(a, 0.0) + mag_pull(edges[seg + 1], 0.0);
    for (int i = 1; i < n; i++) sum += (i % 2 ? 4.0 : 2.0) * mag_pull(a + i * h, 0.0);
    W += sum * h / 3.0;
  }
  const double W_pre = p.preload_x_N * (r0 - r_contact);
  comp_sim s = {.x = x0};
  double applied = 0.0, t = 0.0;
  int contact = 0;
  for (int tick = 0; tick < 600 && !contact; tick++) {
    double y = 0.0;
    SD_CHECK(ehs_y_of_x(&g, s.x, &y) == 0);
    const ehs_ctrl_meas m = {.y = y, .yd = s.xd / ehs_dxdy(&g, y)};
    ehs_ctrl_out o;
    SD_CHECK(ehs_ctrl_comp_step(&st, &p, &m, 0.1, &o) == 0);
    for (int i = 0; i < 1000 && !contact; i++) {
      const double r = r0 - (s.x - x0);
      comp_plant(&g, &s, applied, 0.0, mag_pull(r, 0.0), 0.0, 1e-4);
      t += 1e-4;
      if (r0 - (s.x - x0) <= r_contact) contact = 1;
    }
    applied = o.f_y_N;
  }
  SD_CHECK(contact);
  const double ke = 0.5 * plant_m_x(&g) * s.xd * s.xd;
  SD_CHECK(ke <= W + W_pre);
  SD_CHECK(s.xd > 0.0);
  printf("capture from 8 cm: contact after %.2f s at %.3f m/s (KE %.4f J <= work %.4f J); "
         "the world latches below ~0.05 m/s\n",
         t, s.xd, ke, W + W_pre);
}

SD_TEST_MAIN(SD_CASE(geom_eq1), SD_CASE(geom_inverse), SD_CASE(geom_jacobian),
             SD_CASE(geom_jacobian_fd), SD_CASE(geom_reach), SD_CASE(geom_folded_fits_box),
             SD_CASE(geom_virtual_work), SD_CASE(geom_mass), SD_CASE(ctrl_model_mass_inertia),
             SD_CASE(ctrl_ref_eval), SD_CASE(ctrl_limits), SD_CASE(ctrl_errors),
             SD_CASE(ctrl_deploy_pid), SD_CASE(ctrl_deploy_gain_scheduled),
             SD_CASE(ctrl_deploy_mpc), SD_CASE(ctrl_deploy_mpc_extrapolated),
             SD_CASE(controller_comparison), SD_CASE(mpc_qp_exhaustive),
             SD_CASE(mpc_constraints_active), SD_CASE(comp_preload_jacobian), SD_CASE(comp_hold_spring), SD_CASE(comp_hold_target),
             SD_CASE(comp_damping_stiffness), SD_CASE(comp_limits), SD_CASE(comp_anchor_errors),
             SD_CASE(comp_closed_loop), SD_CASE(comp_magnet_dominates), SD_CASE(comp_magnet_capture))
