/* test_nav.c — the navigation module (agents/nav/nav.h): truth pass-through
 * and the estimated mode, tested against a truth simulation written here:
 * two (or one) cubesats on Clohessy–Wiltshire relative orbits with thrust,
 * held LVLH-fixed, with the sensors of model/sensors/sensors.h (GNSS 0.5 m / 0.05
 * m/s at 1 Hz, gyro 1e-4 rad/s per 10 Hz sample plus a bias, star tracker
 * 5e-5 rad at 5 Hz, LED vision 1 cm (r / 5 m)^2 at 10 Hz), each navigating
 * on its own sensors and the other's broadcast of the previous tick (what
 * the agent process does with AgentStatus), each holding its pose with a PD
 * loop on its own estimate.  Checks are against the simulated truth:
 * relative and absolute errors, normalised estimation error squared (Bar-
 * Shalom, Li, Kirubarajan 2001, 5.4), the documented init/staleness rules.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "nav.h"
#include "sd_test.h"

#define N_ORBIT 1.107e-3  /* [rad/s] mean motion at 500 km (model/orbit/orbit.h) */
#define DT_NS 100000000LL /* 10 Hz control tick */
#define DT_S 0.1
#define MASS_KG 30.11     /* bus + one folded EHS (Table I) */

/* ------------------------------------------------------------ helpers */

#include "nav_rng.h"

/* x' A^-1 x for a symmetric positive definite 3 x 3 A (Cramer). */
static double quad3_inv(const double A[3][3], const double x[3]) {
  const double c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1];
  const double c01 = A[1][2] * A[2][0] - A[1][0] * A[2][2];
  const double c02 = A[1][0] * A[2][1] - A[1][1] * A[2][0];
  const double det = A[0][0] * c00 + A[0][1] * c01 + A[0][2] * c02;
  const double inv[3][3] = {
      {c00 / det, (A[0][2] * A[2][1] - A[0][1] * A[2][2]) / det, (A[0][1] * A[1][2] - A[0][2] * A[1][1]) / det},
      {c01 / det, (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det, (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / det},
      {c02 / det, (A[0][1] * A[2][0] - A[0][0] * A[2][1]) / det, (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det}};
  double s = 0.0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) s += x[i] * inv[i][j] * x[j];
  return s;
}

/* ------------------------------------------------- truth simulation */

/* CW acceleration of (r, v) plus a constant a (docs/physics.md, "Orbit and
 * gravity gradient"). */
static void cw_deriv(const double x[6], const double a[3], double d[6]) {
  const double n = N_ORBIT;
  d[0] = x[3];
  d[1] = x[4];
  d[2] = x[5];
  d[3] = 3.0 * n * n * x[0] + 2.0 * n * x[4] + a[0];
  d[4] = -2.0 * n * x[3] + a[1];
  d[5] = -n * n * x[2] + a[2];
}

static void rk4(double x[6], const double a[3], double h) {
  double k1[6], k2[6], k3[6], k4[6], t[6];
  cw_deriv(x, a, k1);
  for (int i = 0; i < 6; i++) t[i] = x[i] + 0.5 * h * k1[i];
  cw_deriv(t, a, k2);
  for (int i = 0; i < 6; i++) t[i] = x[i] + 0.5 * h * k2[i];
  cw_deriv(t, a, k3);
  for (int i = 0; i < 6; i++) t[i] = x[i] + h * k3[i];
  cw_deriv(t, a, k4);
  for (int i = 0; i < 6; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

#define MAX_SATS 3

/* One simulated cubesat: truth, sensors, navigation, a PD hold. */
typedef struct sat {
  int32_t id;
  double x[6];      /* truth r, v (LVLH) */
  double q[4];      /* truth attitude LVLH<-B: held fixed in LVLH (ideal attitude control) */
  double b[3];      /* [rad/s] gyro bias */
  double ref[3];    /* [m] position held */
  double tip_B[3];  /* [m] one EHS tip, body axes */
  double f_B[3];    /* [N] command applied over the current tick */
  double a_prev_B[3]; /* [m/s^2] accel commanded over the tick that just ended */
  nav_params np;
  nav_state ns;
  nav_estimate e;
  int rc;
  rng R;
  int control;      /* 1: PD hold on the estimate, 0: free drift */
  nav_partner bc;   /* its broadcast of the last tick (AgentStatus) */
  int bc_valid;
} sat;

static void sat_init(sat *s, int32_t id, const double pose[6], uint64_t seed, int control) {
  memset(s, 0, sizeof *s);
  s->id = id;
  memcpy(s->x, pose, 3 * sizeof(double));
  memcpy(s->ref, pose, 3 * sizeof(double));
  att_quat_from_euler(pose + 3, s->q);
  rng_seed(&s->R, seed * 1000003u + (uint64_t)id);
  for (int i = 0; i < 3; i++) s->b[i] = 1e-4 * rng_normal(&s->R); /* sensors.h bias0 */
  /* the tip of a port-0 EHS extended 4.8 m along +x_B (ehs_geom.h: C at
   * 0.22315 m, tip at C + (x - x_folded / 2) d) */
  s->tip_B[0] = 0.22315 + 4.8 - 0.095;
  s->control = control;
  nav_params_default(&s->np, NAV_ESTIMATED, N_ORBIT, DT_S);
  s->np.prior.valid = 1;
  memcpy(s->np.prior.r, pose, 3 * sizeof(double));
  memcpy(s->np.prior.q, s->q, sizeof s->q);
  s->np.prior.t_ns = 0;
  SD_CHECK(nav_init(&s->ns, &s->np) == NAV_OK);
}

/* Body rate of a body held fixed in LVLH: the LVLH rate (0, 0, n) in body axes. */
static void sat_rate_B(const sat *s, double w[3]) {
  const double wl[3] = {0.0, 0.0, N_ORBIT};
  att_rotate_inv(s->q, wl, w);
}

/* Vision of point p_L by camera cam of s: p_B = R_BL (p - (r + R c)) + noise,
 * sigma 1 cm (rho / 5 m)^2; 1 when in the 60 deg cone within 15 m. */
static int see(sat *s, const double p_L[3], int cam, nav_vision *m) {
  const double c_B[3] = {cam == 0 ? 0.12315 : -0.12315, 0.0, 0.0};
  double c_L[3], d[3], u[3];
  att_rotate(s->q, c_B, c_L);
  for (int i = 0; i < 3; i++) d[i] = p_L[i] - (s->x[i] + c_L[i]);
  att_rotate_inv(s->q, d, u);
  const double rho = vec_norm(u);
  const double along = cam == 0 ? u[0] : -u[0];
  if (!(rho > 0.0 && rho <= 15.0 && along >= cos(M_PI / 6.0) * rho)) return 0;
  const double sg = 0.01 * (rho / 5.0) * (rho / 5.0);
  m->cam = cam;
  m->sigma_m = sg;
  for (int i = 0; i < 3; i++) m->p_B[i] = u[i] + sg * rng_normal(&s->R);
  return 1;
}

/* The sample of tick k of sat i among n (partners' broadcasts of k - 1). */
static void sat_sample(sat *all, int n, int i, int64_t k, nav_sample *in, nav_partner *pb) {
  sat *s = &all[i];
  memset(in, 0, sizeof *in);
  in->t_ns = k * DT_NS;
  in->valid = 1;
  in->n_ports = 1;
  memcpy(in->tip_B[0], s->tip_B, sizeof s->tip_B);
  if (k % 10 == 0) {
    in->gnss_valid = 1;
    in->gnss_t_ns = in->t_ns;
    for (int j = 0; j < 3; j++) {
      in->gnss_r[j] = s->x[j] + 0.5 * rng_normal(&s->R);
      in->gnss_v[j] = s->x[3 + j] + 0.05 * rng_normal(&s->R);
    }
  }
  double w[3];
  sat_rate_B(s, w);
  in->gyro_valid = 1;
  for (int j = 0; j < 3; j++) in->gyro_B[j] = w[j] + s->b[j] + 1e-4 * rng_normal(&s->R);
  if (k % 2 == 0) {
    double nu[3], dq[4];
    for (int j = 0; j < 3; j++) nu[j] = 5e-5 * rng_normal(&s->R);
    att_quat_from_rotvec(nu, dq);
    att_quat_mul(s->q, dq, in->star_q);
    in->star_valid = 1;
  }
  memcpy(in->a_cmd_B, s->a_prev_B, sizeof in->a_cmd_B);
  in->dock_port = -1;
  int np = 0;
  for (int j = 0; j < n; j++) {
    if (j == i) continue;
    sat *o = &all[j];
    /* vision of its bus and its tip, by either camera */
    double tip_L[3], d[3];
    att_rotate(o->q, o->tip_B, d);
    for (int c = 0; c < 3; c++) tip_L[c] = o->x[c] + d[c];
    for (int cam = 0; cam < 2 && in->n_vision < NAV_MAX_VISION - 1; cam++) {
      nav_vision *m = &in->vision[in->n_vision];
      if (see(s, o->x, cam, m)) {
        m->owner = o->id;
        m->kind = NAV_TARGET_BUS;
        m->port = -1;
        in->n_vision++;
      }
      m = &in->vision[in->n_vision];
      if (see(s, tip_L, cam, m)) {
        m->owner = o->id;
        m->kind = NAV_TARGET_TIP;
        m->port = 0;
        in->n_vision++;
      }
    }
    if (o->bc_valid) pb[np++] = o->bc;
  }
  in->partners = pb;
  in->n_partners = np;
}

/* After nav: the broadcast (AgentStatus) and the PD hold on the estimate
 * (wn 0.05 rad/s, critically damped: ctrl.c's position design). */
static void sat_after_nav(sat *s, int64_t k, const nav_partner *prev_bc, int had_prev) {
  memset(s->f_B, 0, sizeof s->f_B);
  s->bc_valid = 0;
  if (s->rc != NAV_OK) return;
  nav_partner *b = &s->bc;
  memset(b, 0, sizeof *b);
  b->id = s->id;
  b->t_ns = k * DT_NS;
  for (int j = 0; j < 3; j++) {
    b->r_L[j] = s->e.r_own[j];
    b->v_L[j] = s->e.v_own[j];
    b->P_r_diag[j] = s->e.P_diag[j];
    b->P_v_diag[j] = s->e.P_diag[3 + j];
    b->tip_L[0][j] = s->e.tip_L[0][j];
    /* the tip's velocity: the bus's plus the rate of its offset from the bus
     * (a finite difference of the offset, smooth, unlike one of the tip
     * itself, which jumps with every GNSS update of the bus) */
    b->tip_v_L[0][j] = s->e.v_own[j];
    if (had_prev) b->tip_v_L[0][j] += ((s->e.tip_L[0][j] - s->e.r_own[j]) - (prev_bc->tip_L[0][j] - prev_bc->r_L[j])) / DT_S;
  }
  b->tip_mask = 1u;
  s->bc_valid = 1;
  if (!s->control) return;
  const double wn = 0.05;
  double F_L[3];
  for (int j = 0; j < 3; j++) {
    F_L[j] = MASS_KG * (wn * wn * (s->ref[j] - s->e.r[j]) - 2.0 * wn * s->e.v[j]);
    F_L[j] = fmax(-0.1, fmin(0.1, F_L[j]));
  }
  att_rotate_inv(s->e.q, F_L, s->f_B);
  for (int j = 0; j < 3; j++) s->f_B[j] = fmax(-0.1, fmin(0.1, s->f_B[j]));
}

/* Truth over one tick with s->f_B applied (10 substeps). */
static void sat_truth_step(sat *s) {
  double a_L[3], a_B[3];
  for (int j = 0; j < 3; j++) a_B[j] = s->f_B[j] / MASS_KG;
  att_rotate(s->q, a_B, a_L);
  for (int m = 0; m < 10; m++) rk4(s->x, a_L, DT_S / 10.0);
  memcpy(s->a_prev_B, a_B, sizeof a_B);
  for (int j = 0; j < 3; j++) s->b[j] += 1e-6 * sqrt(DT_S) * rng_normal(&s->R); /* bias walk */
}

typedef struct pair_opts {
  double sep_m;      /* [m] bus separation along-track */
  double T_s;        /* [s] run length */
  double settle_s;   /* [s] statistics from here on */
  int control;       /* 1: both hold their poses (PD on the estimate), 0: free drift */
  int solo;          /* 1: no broadcasts reach the other (own sensors only) */
  double tip_x_m;    /* [m] tip offset along the boom (|tip_B x|): 4.928 is the 4.80 m boom */
  int dock;          /* 1: each names its port 0 and the other's port 0 as the dock (capture in force) */
  int latched;       /* 1: the two tips are latched (needs sep = 2 tip_x, free drift) */
  /* a vision fault of sat 1 (index 0) over [fault_t0_s, fault_t1_s): */
  double vis_bias_m; /* [m] added to every camera-to-target vector's x_B */
  int vis_drop;      /* 1: no vision targets at all */
  double fault_t0_s, fault_t1_s;
} pair_opts;

typedef struct pair_stats {
  double rel_rms, rel_max;  /* [m] |(r2 - r1)_est - (r2 - r1)_true| after settling */
  double relv_rms;          /* [m/s] the same for the velocity */
  double tip_rms, tip_max;  /* [m] tip-to-tip relative error of the fused estimates */
  double abs_max;           /* [m] worst |r_est - r| of either sat, after settling */
  double abs_rms;
  double nees_fused;        /* mean NEES of r (3 dof, P_fused_diag) over sats and ticks */
  double nees_own;          /* mean NEES of the own-sensor EKF position (3 dof, its full P block) */
  double nees_rel_r, nees_rel_v; /* relative filters: mean NEES per axis (1 = consistent) */
  double hold_rms;          /* [m] true separation error vs the references' */
  long n_rel_used, n_gated, n_capture, n_ticks;
  nav_tier tier_last[2];    /* tiers at the end */
  double range_last[2];     /* [m] the ranges they were chosen on */
  long n_vision_fused;      /* vision targets fused by the relative filters */
  long n_fdi;               /* fault detections and re-admissions (consistent sensors: 0) */
  long k_vis_det, k_vis_read; /* sat 1's first vision detection and re-admission after it, -1 none */
  int vis_cause;            /* the detection's fdi_cause */
  long n_vis_isolated;      /* sat 1's vision targets tested, not fused */
  int fail;                 /* a nav_step error */
} pair_stats;

static void tip_true_L(const sat *s, double t[3]) {
  double d[3];
  att_rotate(s->q, s->tip_B, d);
  for (int j = 0; j < 3; j++) t[j] = s->x[j] + d[j];
}

/* Two sats sep_m apart along-track facing each other (yaw 90 deg: +x_B of
 * sat 1 and -x_B of sat 2 along the line), each with one tip toward the
 * other; statistics after settle_s. */
static void run_pair(uint64_t seed, const pair_opts *o, pair_stats *st) {
  static sat S[2];
  const double p1[6] = {0.0, -0.5 * o->sep_m, 0.0, 0.0, 0.0, M_PI / 2};
  const double p2[6] = {0.0, 0.5 * o->sep_m, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S[0], 1, p1, seed, o->control);
  sat_init(&S[1], 2, p2, seed, o->control);
  S[0].tip_B[0] = o->tip_x_m;
  S[1].tip_B[0] = -o->tip_x_m; /* an EHS on sat 2's -x face */
  memset(st, 0, sizeof *st);
  st->k_vis_det = st->k_vis_read = -1;
  const int64_t steps = (int64_t)llround(o->T_s / DT_S);
  double s_rel = 0, s_relv = 0, s_tip = 0, s_abs = 0, s_nf = 0, s_no = 0, s_rr = 0, s_rv = 0, s_hold = 0;
  long n = 0, nr = 0;
  for (int64_t k = 0; k < steps; k++) {
    nav_sample in[2];
    nav_partner pb[2][2];
    for (int i = 0; i < 2; i++) {
      sat_sample(S, 2, i, k, &in[i], pb[i]);
      if (o->solo) in[i].n_partners = 0;
      if (i == 0 && (double)k * DT_S >= o->fault_t0_s && (double)k * DT_S < o->fault_t1_s) {
        if (o->vis_drop) in[i].n_vision = 0;
        for (int m = 0; m < in[i].n_vision; m++) in[i].vision[m].p_B[0] += o->vis_bias_m;
      }
      if (o->dock) {
        in[i].dock_port = 0;
        in[i].dock_partner = S[1 - i].id;
        in[i].dock_partner_port = 0;
      }
      if (o->latched) {
        in[i].latched[0] = 1;
        in[i].latch_peer[0] = S[1 - i].id;
        in[i].latch_peer_port[0] = 0;
      }
    }
    for (int i = 0; i < 2; i++) {
      const nav_partner prev = S[i].bc;
      const int had = S[i].bc_valid;
      S[i].rc = nav_step(&S[i].ns, &S[i].np, &in[i], &S[i].e, in[i].t_ns);
      if (S[i].rc != NAV_OK) st->fail = 1;
      st->n_rel_used += S[i].e.n_rel_used;
      st->n_gated += S[i].e.n_gated;
      st->n_capture += S[i].e.capture_fused;
      st->tier_last[i] = S[i].ns.tier;
      st->range_last[i] = S[i].e.range_m;
      st->n_vision_fused += S[i].e.n_vision_fused;
      st->n_fdi += S[i].e.n_fdi + S[i].e.n_fdi_dropped;
      for (int q = 0; q < S[i].e.n_fdi && i == 0; q++) {
        const nav_fdi_event *f = &S[i].e.fdi[q];
        if (f->sensor != NAV_SENSOR_VISION || f->partner != S[1].id) continue;
        if (f->event == FDI_EV_DETECTED && st->k_vis_det < 0) {
          st->k_vis_det = (long)k;
          st->vis_cause = f->cause;
        }
        if (f->event == FDI_EV_READMITTED && st->k_vis_det >= 0 && st->k_vis_read < 0) st->k_vis_read = (long)k;
      }
      if (i == 0) st->n_vis_isolated += S[i].e.n_vision_isolated;
      sat_after_nav(&S[i], k, &prev, had);
    }
    st->n_ticks++;
    if ((double)k * DT_S >= o->settle_s && S[0].rc == NAV_OK && S[1].rc == NAV_OK) {
      double er = 0, ev = 0, et = 0, hold = 0, t0[3], t1[3], e0[3], e1[3];
      tip_true_L(&S[0], t0);
      tip_true_L(&S[1], t1);
      att_rotate(S[0].e.q, S[0].tip_B, e0); /* tips on the fused estimates: what the controllers steer */
      att_rotate(S[1].e.q, S[1].tip_B, e1);
      for (int j = 0; j < 3; j++) {
        const double d = (S[1].e.r[j] - S[0].e.r[j]) - (S[1].x[j] - S[0].x[j]);
        const double dv = (S[1].e.v[j] - S[0].e.v[j]) - (S[1].x[3 + j] - S[0].x[3 + j]);
        const double dt = ((S[1].e.r[j] + e1[j]) - (S[0].e.r[j] + e0[j])) - (t1[j] - t0[j]);
        const double dh = (S[1].x[j] - S[0].x[j]) - (S[1].ref[j] - S[0].ref[j]);
        er += d * d;
        ev += dv * dv;
        et += dt * dt;
        hold += dh * dh;
      }
      s_rel += er;
      s_relv += ev;
      s_tip += et;
      s_hold += hold;
      st->rel_max = fmax(st->rel_max, sqrt(er));
      st->tip_max = fmax(st->tip_max, sqrt(et));
      for (int i = 0; i < 2; i++) {
        const sat *a = &S[i], *b = &S[1 - i];
        double e[3], eo[3], Pf[3][3], Po[3][3];
        for (int j = 0; j < 3; j++) {
          e[j] = a->e.r[j] - a->x[j];
          eo[j] = a->e.r_own[j] - a->x[j];
        }
        for (int r = 0; r < 3; r++)
          for (int c = 0; c < 3; c++) {
            Pf[r][c] = r == c ? a->e.P_fused_diag[r] : 0.0;
            Po[r][c] = a->ns.ekf.P[r * 12 + c];
          }
        s_nf += quad3_inv(Pf, e);
        s_no += quad3_inv(Po, eo);
        const double ae = vec_norm(e);
        s_abs += ae * ae;
        st->abs_max = fmax(st->abs_max, ae);
        for (int m = 0; m < NAV_MAX_PARTNERS; m++) {
          const nav_rel *rl = &a->ns.rel[m];
          if (rl->id != b->id) continue;
          for (int j = 0; j < 3; j++) {
            const double d = rl->x[j][0] - (b->x[j] - a->x[j]);
            const double dv = rl->x[j][1] - (b->x[3 + j] - a->x[3 + j]);
            s_rr += d * d / rl->P[j][0];
            s_rv += dv * dv / rl->P[j][2];
          }
          nr++;
        }
      }
      n++;
    }
    for (int i = 0; i < 2; i++) sat_truth_step(&S[i]);
  }
  if (n > 0) {
    const double dn = (double)n;
    st->rel_rms = sqrt(s_rel / dn);
    st->relv_rms = sqrt(s_relv / dn);
    st->tip_rms = sqrt(s_tip / dn);
    st->abs_rms = sqrt(s_abs / (2.0 * dn));
    st->nees_fused = s_nf / (2.0 * dn);
    st->nees_own = s_no / (2.0 * dn);
    st->hold_rms = sqrt(s_hold / dn);
  }
  if (nr > 0) {
    st->nees_rel_r = s_rr / (3.0 * (double)nr);
    st->nees_rel_v = s_rv / (3.0 * (double)nr);
  }
}

/* Over seeds 1..n: rms of the rms figures, max of the maxima, mean NEES. */
static void run_seeds(int seeds, const pair_opts *o, pair_stats *all) {
  memset(all, 0, sizeof *all);
  double rel2 = 0, relv2 = 0, tip2 = 0, abs2 = 0, hold2 = 0;
  for (int sd = 1; sd <= seeds; sd++) {
    pair_stats st;
    run_pair((uint64_t)sd, o, &st);
    all->fail |= st.fail;
    rel2 += st.rel_rms * st.rel_rms;
    relv2 += st.relv_rms * st.relv_rms;
    tip2 += st.tip_rms * st.tip_rms;
    abs2 += st.abs_rms * st.abs_rms;
    hold2 += st.hold_rms * st.hold_rms;
    all->nees_fused += st.nees_fused / seeds;
    all->nees_own += st.nees_own / seeds;
    all->nees_rel_r += st.nees_rel_r / seeds;
    all->nees_rel_v += st.nees_rel_v / seeds;
    all->rel_max = fmax(all->rel_max, st.rel_max);
    all->tip_max = fmax(all->tip_max, st.tip_max);
    all->abs_max = fmax(all->abs_max, st.abs_max);
    all->n_rel_used += st.n_rel_used;
    all->n_gated += st.n_gated;
    all->n_capture += st.n_capture;
    all->n_fdi += st.n_fdi;
    all->n_ticks += st.n_ticks;
    all->tier_last[0] = st.tier_last[0];
    all->tier_last[1] = st.tier_last[1];
  }
  all->rel_rms = sqrt(rel2 / seeds);
  all->relv_rms = sqrt(relv2 / seeds);
  all->tip_rms = sqrt(tip2 / seeds);
  all->abs_rms = sqrt(abs2 / seeds);
  all->hold_rms = sqrt(hold2 / seeds);
}

static void print_stats(const char *name, const pair_stats *st) {
  printf("%s: relative error rms %.4f m (max %.4f), velocity rms %.5f m/s; tip-to-tip rms %.4f m (max %.4f); "
         "absolute error rms %.3f m (max %.3f); mean NEES (3 = consistent): fused %.2f, own EKF %.2f; relative "
         "filters NEES per axis (1 = consistent): position %.2f, velocity %.2f; true separation vs the "
         "references rms %.4f m; partner terms %ld, gated %ld of %ld sat-ticks, capture fixes %ld\n",
         name, st->rel_rms, st->rel_max, st->relv_rms, st->tip_rms, st->tip_max, st->abs_rms, st->abs_max,
         st->nees_fused, st->nees_own, st->nees_rel_r, st->nees_rel_v, st->hold_rms, st->n_rel_used, st->n_gated,
         2 * st->n_ticks, st->n_capture);
}

/* -------------------------------------------------------------- cases */

/* Two cubesats 10 m apart holding their poses on their fused estimates
 * with their 4.80 m booms out, tips 14 cm apart (the dock-pair geometry
 * before the capture), 10 seeds of 600 s.  Requirements: the tips'
 * relative error well inside the ~2 cm the compliant capture forgives and
 * the approach tier's 5 cm (ekf.h; docs/physics.md, "Navigation filter");
 * the absolute error at the GNSS level and consistent (a drift of the
 * pair's common position, the failure of fusing the partner's estimate into
 * the own filter, would fail both the bound and the NEES). */
static void est_pair_hold(void) {
  const pair_opts o = {10.0, 600.0, 60.0, 1, 0, 4.928, 0, 0, 0.0, 0, 0.0, 0.0};
  pair_stats all;
  run_seeds(10, &o, &all);
  print_stats("est_pair_hold (10 seeds x 600 s, 10 m, holding on the estimate)", &all);
  SD_CHECK(!all.fail);
  SD_CHECK(all.tip_rms < 0.01);
  SD_CHECK(all.tip_max < 0.03);
  SD_CHECK(all.relv_rms < 0.005);
  /* Each holds its fused estimate with a PD loop (wn 0.05 rad/s, zeta 1):
   * a differential velocity error dv that persists over the loop's time
   * constant holds the separation off by 2 zeta dv / wn, on top of the
   * relative position error; the separation stays within that, and within
   * 5 cm (4.0 cm at the shipped process noise, 1.6 cm at 1e-3:
   * docs/validation.md, "Formation assembly on estimated navigation"). */
  SD_CHECK(all.hold_rms < 2.0 * 1.0 * all.relv_rms / 0.05 + all.rel_rms);
  SD_CHECK(all.hold_rms < 0.05);
  SD_CHECK(all.abs_max < 1.0);
  /* chi-square(3) mean NEES, 2 sats x 10 seeds of strongly correlated
   * samples: a consistent filter gives ~3; accept [1.5, 4.5] */
  SD_CHECK(all.nees_fused > 1.5 && all.nees_fused < 4.5);
  SD_CHECK(all.nees_own > 1.5 && all.nees_own < 4.5);
  SD_CHECK(all.nees_rel_r > 0.5 && all.nees_rel_r < 1.5);
  SD_CHECK(all.nees_rel_v > 0.1 && all.nees_rel_v < 1.5); /* conservative: rel_accel_noise covers a partner thrusting hard */
  /* ~0.1 % of the vision samples beyond the 99.9 % gate, a few per run */
  SD_CHECK(all.n_gated < all.n_ticks / 50);
  /* consistent sensors: no fault detection (p_fa 1e-8 per window test) */
  SD_CHECK(all.n_fdi == 0);
}

/* The same pair on its own sensors only (no broadcasts): the relative error
 * is then that of two independent GNSS-level estimates, and each estimate
 * alone is consistent.  Shows what the relative filters buy. */
static void est_pair_solo(void) {
  const pair_opts o = {10.0, 600.0, 60.0, 1, 1, 4.928, 0, 0, 0.0, 0, 0.0, 0.0};
  pair_stats all;
  run_seeds(10, &o, &all);
  print_stats("est_pair_solo (own sensors only)", &all);
  SD_CHECK(!all.fail);
  SD_CHECK(all.n_rel_used == 0);
  SD_CHECK(all.nees_own > 1.5 && all.nees_own < 4.5);
  SD_CHECK(all.rel_rms > 0.1); /* GNSS-level: ~0.25 m */
  SD_CHECK(all.n_fdi == 0);
}

/* Latched tips (the capture pseudo-measurement, 1 mm) on two free-drifting
 * cubesats at the CW along-track equilibrium whose tips coincide: the tip
 * relative error drops to the millimetre, the tier is CAPTURE. */
static void est_pair_latched(void) {
  const pair_opts o = {10.0, 120.0, 20.0, 0, 0, 5.0, 1, 1, 0.0, 0, 0.0, 0.0};
  pair_stats all;
  run_seeds(5, &o, &all);
  print_stats("est_pair_latched (5 seeds x 120 s)", &all);
  SD_CHECK(!all.fail);
  SD_CHECK(all.n_capture > 0);
  SD_CHECK(all.tip_rms < 0.002);
  SD_CHECK(all.n_fdi == 0);
  SD_CHECK(all.tier_last[0] == NAV_TIER_CAPTURE && all.tier_last[1] == NAV_TIER_CAPTURE);
}

/* Tier on the range that matters (docs/physics.md, "Navigation with
 * partners"): bus to bus without a capture in force, 10 m with vision ->
 * VISION (within 15 m); 18 m apart the tips still see each other (12.9 m)
 * but the bus range is beyond 15 m -> GNSS; with a capture in force the tips
 * 14 cm apart -> VISION, 2 cm apart -> CAPTURE (tips within 5 cm with vision
 * valid) although the buses are 10 m apart. */
static void est_tier_range(void) {
  pair_opts o = {10.0, 30.0, 10.0, 0, 0, 4.928, 0, 0, 0.0, 0, 0.0, 0.0};
  pair_stats st;
  run_pair(3, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.n_vision_fused > 0);
  SD_CHECK(st.tier_last[0] == NAV_TIER_VISION && st.tier_last[1] == NAV_TIER_VISION);
  SD_CHECK(fabs(st.range_last[0] - 10.0) < 0.1 && fabs(st.range_last[1] - 10.0) < 0.1);
  const double r10 = st.range_last[0];
  o.sep_m = 18.0;
  run_pair(3, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.n_vision_fused > 0); /* vision valid: the range decides */
  SD_CHECK(st.tier_last[0] == NAV_TIER_GNSS && st.tier_last[1] == NAV_TIER_GNSS);
  SD_CHECK(fabs(st.range_last[0] - 18.0) < 0.1);
  const double r18 = st.range_last[0];
  o.sep_m = 10.0;
  o.dock = 1;
  run_pair(3, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.tier_last[0] == NAV_TIER_VISION && st.tier_last[1] == NAV_TIER_VISION);
  SD_CHECK(fabs(st.range_last[0] - 0.144) < 0.02);
  const double rt = st.range_last[0];
  o.tip_x_m = 4.99;
  run_pair(3, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.tier_last[0] == NAV_TIER_CAPTURE && st.tier_last[1] == NAV_TIER_CAPTURE);
  SD_CHECK(fabs(st.range_last[0] - 0.02) < 0.01);
  printf("est_tier_range: bus range 10 m (estimated %.3f) -> vision; 18 m (%.3f, tips seen) -> gnss; capture in "
         "force, tips 0.144 m apart (%.3f) -> vision, 0.02 m apart (%.4f) -> %s\n",
         r10, r18, rt, st.range_last[0], ekf_tier_name(st.tier_last[0]));
}

/* NAV_TRUTH passes truth through bit for bit; its tips are r + R tip_B;
 * staleness, future, invalid and non-finite samples are refused. */
static void truth_passthrough(void) {
  nav_params p;
  nav_params_default(&p, NAV_TRUTH, 0.0, DT_S);
  nav_state s;
  SD_CHECK(nav_init(&s, &p) == NAV_OK);
  nav_sample in;
  memset(&in, 0, sizeof in);
  const double rpy[3] = {0.1, -0.2, 0.3};
  att_quat_from_euler(rpy, in.q);
  const double r[3] = {1.0 / 3.0, -2.5e-7, 7.0}, v[3] = {0.1, -0.2, 1e-9}, w[3] = {1e-3, -2e-3, 3e-3};
  memcpy(in.r, r, sizeof r);
  memcpy(in.v, v, sizeof v);
  memcpy(in.w_B, w, sizeof w);
  in.n_ports = 1;
  in.tip_B[0][0] = 5.0;
  in.tip_B[0][2] = 0.1;
  in.t_ns = DT_NS;
  in.valid = 1;
  nav_estimate e;
  SD_CHECK(nav_step(&s, &p, &in, &e, DT_NS) == NAV_OK && e.valid);
  SD_CHECK(memcmp(e.r, in.r, sizeof e.r) == 0 && memcmp(e.v, in.v, sizeof e.v) == 0);
  SD_CHECK(memcmp(e.q, in.q, sizeof e.q) == 0 && memcmp(e.w_B, in.w_B, sizeof e.w_B) == 0);
  SD_CHECK(memcmp(e.r_own, in.r, sizeof e.r) == 0);
  double d[3];
  att_rotate(in.q, in.tip_B[0], d);
  for (int j = 0; j < 3; j++) SD_CHECK_NEAR(e.tip_L[0][j], r[j] + d[j], 1e-15);
  for (int j = 0; j < 12; j++) SD_CHECK(e.P_diag[j] == 0.0);
  SD_CHECK(nav_step(&s, &p, &in, &e, DT_NS) == NAV_ESTALE && !e.valid); /* the same tick again */
  in.t_ns = 3 * DT_NS;
  SD_CHECK(nav_step(&s, &p, &in, &e, 2 * DT_NS) == NAV_EFUTURE && !e.valid);
  in.valid = 0;
  SD_CHECK(nav_step(&s, &p, &in, &e, 3 * DT_NS) == NAV_ENOSAMPLE);
  in.valid = 1;
  in.v[1] = NAN;
  SD_CHECK(nav_step(&s, &p, &in, &e, 3 * DT_NS) == NAV_ENONFINITE);
  in.v[1] = v[1];
  in.tip_B[0][1] = INFINITY;
  SD_CHECK(nav_step(&s, &p, &in, &e, 3 * DT_NS) == NAV_ENONFINITE);
  in.tip_B[0][1] = 0.0;
  SD_CHECK(nav_step(&s, &p, &in, &e, 3 * DT_NS) == NAV_OK && e.valid);
}

/* One sat's sample at tick k (own sensors, no partner). */
static void solo_sample(sat *s, int64_t k, nav_sample *in) {
  nav_partner pb[1];
  sat_sample(s, 1, 0, k, in, pb);
}

/* Init: the prior at prior.t_ns (with this tick's GNSS and star fused into
 * it); after a restart (no prior at that time) nothing until a fresh GNSS
 * fix and a star attitude, then exactly them. */
static void est_init_rules(void) {
  static sat S;
  const double pose[6] = {1.0, -5.0, 0.5, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 11, 0);
  nav_sample in;
  solo_sample(&S, 0, &in);
  SD_CHECK(in.gnss_valid && in.star_valid);
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, 0) == NAV_OK);
  /* prior mean moved toward the GNSS fix by sigma0^2 / (sigma0^2 + sigma^2) = 1/2 */
  for (int j = 0; j < 3; j++) SD_CHECK_NEAR(S.e.r_own[j], 0.5 * (pose[j] + in.gnss_r[j]), 1e-9);
  SD_CHECK(S.e.gnss_fused && S.e.star_fused && S.ns.n_init == 1);
  /* a restart at 100 s: the prior is of t = 0, not of now */
  nav_reset(&S.ns);
  solo_sample(&S, 1001, &in); /* tick 1001: no GNSS (1 Hz) */
  SD_CHECK(!in.gnss_valid);
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_ENOINIT && !S.e.valid);
  solo_sample(&S, 1010, &in); /* GNSS and star tracker */
  SD_CHECK(in.gnss_valid && in.star_valid);
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK && S.e.valid);
  SD_CHECK(memcmp(S.e.r_own, in.gnss_r, sizeof in.gnss_r) == 0 && memcmp(S.e.v_own, in.gnss_v, sizeof in.gnss_v) == 0);
  SD_CHECK(memcmp(S.e.r, in.gnss_r, sizeof in.gnss_r) == 0);
  SD_CHECK(!S.e.gnss_fused && !S.e.star_fused); /* they are the mean, not fused again */
  SD_CHECK_NEAR(S.e.P_diag[0], S.np.ekf.sigma0_r_m * S.np.ekf.sigma0_r_m, 1e-15);
  SD_CHECK(S.ns.n_init == 1);
}

/* Stale and missing samples: a GNSS fix with an old stamp (a stuck
 * receiver) is not fused; a missing gyro holds the last reading up to
 * gyro_max_gap_s, then NAV_ENOGYRO; a gap beyond max_dt_s restarts the
 * filter from the next fresh GNSS + star sample. */
static void est_stale_and_gaps(void) {
  static sat S;
  const double pose[6] = {0.0, -5.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 5, 0);
  nav_sample in;
  int64_t k = 0;
  for (; k <= 20; k++) {
    solo_sample(&S, k, &in);
    SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK);
    sat_truth_step(&S);
  }
  /* tick 21: a "valid" fix stamped at tick 20 */
  solo_sample(&S, k, &in);
  in.gnss_valid = 1;
  in.gnss_t_ns = 20 * DT_NS;
  in.gnss_r[0] = 100.0; /* would be gated anyway; must not even be tried */
  const uint64_t acc = S.ns.ekf.n_accepted[EKF_MEAS_GNSS], rej = S.ns.ekf.n_rejected[EKF_MEAS_GNSS];
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK);
  SD_CHECK(S.e.gnss_stale && !S.e.gnss_fused);
  SD_CHECK(S.ns.ekf.n_accepted[EKF_MEAS_GNSS] == acc && S.ns.ekf.n_rejected[EKF_MEAS_GNSS] == rej);
  sat_truth_step(&S);
  k++;
  /* gyro dropout: held for 5 ticks (0.5 s), then NAV_ENOGYRO */
  int held = 0, nogyro = 0;
  for (int i = 0; i < 8; i++, k++) {
    solo_sample(&S, k, &in);
    in.gyro_valid = 0;
    const int rc = nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns);
    if (rc == NAV_OK && S.e.valid && S.e.gyro_held) held++;
    if (rc == NAV_ENOGYRO && !S.e.valid) nogyro++;
    sat_truth_step(&S);
  }
  SD_CHECK(held == 5 && nogyro == 3);
  solo_sample(&S, k, &in);
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK && S.e.valid && !S.e.gyro_held);
  k++;
  /* a 2 s gap (beyond max_dt_s = 1 s): restart at the next GNSS + star tick */
  k += 20;
  solo_sample(&S, k, &in);
  const int rc = nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns);
  if (in.gnss_valid) {
    SD_CHECK(rc == NAV_OK);
  } else {
    SD_CHECK(rc == NAV_ENOINIT);
    while (!in.gnss_valid) solo_sample(&S, ++k, &in);
    SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK);
  }
  SD_CHECK(S.ns.n_init == 2);
  printf("est_stale_and_gaps: stuck GNSS stamp not fused; gyro held %d ticks then %d x ENOGYRO; a 2 s gap "
         "re-initialised the filter (%llu inits)\n", held, nogyro, (unsigned long long)S.ns.n_init);
}

/* An end-effector camera's measurement is fused with the camera at the own
 * tip tip_B[port] from the encoders (nav.h nav_cam): the partner's bus seen
 * by port 0's camera gives the same estimate as the same vector seen by the
 * +x face camera (p_B shifted by tip_B - cam_B); the camera of a port the
 * cubesat does not have is skipped. */
static void est_ehs_camera(void) {
  static sat S[2];
  static nav_state a, b, c;
  const double p1[6] = {0.0, -3.0, 0.0, 0.0, 0.0, M_PI / 2}; /* +x_B along +y_L */
  const double p2[6] = {0.0, 3.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S[0], 1, p1, 21, 0);
  sat_init(&S[1], 2, p2, 21, 0);
  S[1].tip_B[0] = -S[1].tip_B[0]; /* sat 2's EHS on its -x face, toward sat 1 */
  nav_sample in[2];
  nav_partner pb[2][2];
  for (int64_t k = 0; k < 50; k++) {
    for (int i = 0; i < 2; i++) sat_sample(S, 2, i, k, &in[i], pb[i]);
    for (int i = 0; i < 2; i++) {
      const nav_partner prev = S[i].bc;
      const int had = S[i].bc_valid;
      S[i].rc = nav_step(&S[i].ns, &S[i].np, &in[i], &S[i].e, in[i].t_ns);
      SD_CHECK(S[i].rc == NAV_OK);
      sat_after_nav(&S[i], k, &prev, had);
    }
    for (int i = 0; i < 2; i++) sat_truth_step(&S[i]);
  }
  sat_sample(S, 2, 0, 50, &in[0], pb[0]);
  SD_CHECK(in[0].n_partners == 1 && in[0].n_ports == 1);
  /* sat 2's bus from sat 1's tip (4.93 m out along +x_B), exact */
  double tip_L[3], d_L[3];
  nav_vision m;
  memset(&m, 0, sizeof m);
  att_rotate(S[0].q, S[0].tip_B, tip_L);
  for (int j = 0; j < 3; j++) d_L[j] = S[1].x[j] - (S[0].x[j] + tip_L[j]);
  att_rotate_inv(S[0].q, d_L, m.p_B);
  const double rho = vec_norm(m.p_B);
  SD_CHECK(rho > 0.5 && rho < 1.5 && m.p_B[0] > 0.99 * rho); /* on the boom's axis */
  m.owner = 2, m.kind = NAV_TARGET_BUS, m.port = -1, m.cam = NAV_CAM_EHS0;
  m.sigma_m = 0.01 * (rho / 5.0) * (rho / 5.0);
  nav_sample ia = in[0], ib = in[0], ic = in[0];
  ia.n_vision = ib.n_vision = ic.n_vision = 1;
  ia.vision[0] = m;
  ib.vision[0] = m;
  ib.vision[0].cam = NAV_CAM_PLUS_X;
  for (int j = 0; j < 3; j++) ib.vision[0].p_B[j] += S[0].tip_B[j] - S[0].np.cam_B[NAV_CAM_PLUS_X][j];
  ic.vision[0] = m;
  ic.vision[0].cam = NAV_CAM_EHS1; /* port 1: not fitted */
  a = b = c = S[0].ns;
  nav_estimate ea, eb, ec;
  SD_CHECK(nav_step(&a, &S[0].np, &ia, &ea, ia.t_ns) == NAV_OK);
  SD_CHECK(nav_step(&b, &S[0].np, &ib, &eb, ib.t_ns) == NAV_OK);
  SD_CHECK(nav_step(&c, &S[0].np, &ic, &ec, ic.t_ns) == NAV_OK);
  printf("EHS camera: fused %d gated %d skipped %d; face camera twin: fused %d; port 1 camera: "
         "fused %d skipped %d; |r_ehs - r_face| = %.1e m\n", ea.n_vision_fused, ea.n_vision_gated,
         ea.n_vision_skipped, eb.n_vision_fused, ec.n_vision_fused, ec.n_vision_skipped,
         sqrt((ea.r[0] - eb.r[0]) * (ea.r[0] - eb.r[0]) + (ea.r[1] - eb.r[1]) * (ea.r[1] - eb.r[1]) +
              (ea.r[2] - eb.r[2]) * (ea.r[2] - eb.r[2])));
  SD_CHECK(ea.n_vision_fused == 1 && ea.n_vision_skipped == 0 && eb.n_vision_fused == 1);
  for (int j = 0; j < 3; j++) {
    SD_CHECK_NEAR(ea.r[j], eb.r[j], 1e-9);
    SD_CHECK_NEAR(ea.v[j], eb.v[j], 1e-9);
  }
  SD_CHECK(ec.n_vision_fused == 0 && ec.n_vision_gated == 0 && ec.n_vision_skipped == 1);
}

/* Bad input at the API: errors, never a crash; the state untouched. */
static void est_bad_inputs(void) {
  static sat S, T;
  const double pose[6] = {0.0, -5.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 9, 0);
  nav_params bad;
  SD_CHECK(nav_init(NULL, &S.np) == NAV_EINVAL && nav_init(&S.ns, NULL) == NAV_EINVAL);
  bad = S.np;
  bad.mode = (nav_mode)7;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.cam_B[1][2] = NAN;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.prior.q[0] = 2.0;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.rel_accel_noise = 0.0;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.ekf.sigma_gnss_r_m = -1.0;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.gyro_timing_s = -1e-3;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad.gyro_timing_s = NAN;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.reseed_star_n = -1;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.reseed_gnss_n = -1;
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_EINVAL);
  bad = S.np;
  bad.reseed_star_n = bad.reseed_gnss_n = 0; /* re-seeding off is valid */
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_OK);
  bad = S.np;
  bad.gyro_timing_s = 0.0; /* the term off is valid */
  SD_CHECK(nav_init(&T.ns, &bad) == NAV_OK);

  nav_sample in;
  nav_estimate e;
  for (int64_t k = 0; k < 5; k++) {
    solo_sample(&S, k, &in);
    SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_OK);
  }
  solo_sample(&S, 10, &in);
  SD_CHECK(nav_step(NULL, &S.np, &in, &e, in.t_ns) == NAV_EINVAL);
  SD_CHECK(nav_step(&S.ns, &S.np, NULL, &e, in.t_ns) == NAV_EINVAL);
  SD_CHECK(nav_step(&S.ns, &S.np, &in, NULL, in.t_ns) == NAV_EINVAL);
  const nav_state before = S.ns;
  const nav_sample good = in;
  in.gnss_r[1] = NAN;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_ENONFINITE && !e.valid);
  in = good;
  in.vision[0].p_B[0] = INFINITY;
  in.n_vision = 1;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_ENONFINITE);
  in = good;
  in.a_cmd_B[2] = NAN;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_ENONFINITE);
  in = good;
  in.n_vision = NAV_MAX_VISION + 1;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_EINVAL);
  in = good;
  in.n_partners = 1;
  in.partners = NULL;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_EINVAL);
  in = good;
  in.n_ports = 5;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_EINVAL);
  SD_CHECK(memcmp(&before, &S.ns, sizeof before) == 0); /* untouched by every refusal */
  /* broken partner broadcasts (from another process) are skipped, not fatal */
  nav_partner pb[2];
  memset(pb, 0, sizeof pb);
  pb[0].id = 2;
  pb[0].t_ns = good.t_ns - DT_NS;
  pb[0].r_L[1] = NAN;
  pb[0].P_r_diag[0] = pb[0].P_r_diag[1] = pb[0].P_r_diag[2] = 0.01;
  pb[0].P_v_diag[0] = pb[0].P_v_diag[1] = pb[0].P_v_diag[2] = 1e-4;
  pb[1] = pb[0];
  pb[1].id = 3;
  pb[1].r_L[1] = 5.0;
  pb[1].P_r_diag[2] = -1.0;
  in = good;
  in.partners = pb;
  in.n_partners = 2;
  SD_CHECK(nav_step(&S.ns, &S.np, &in, &e, in.t_ns) == NAV_OK && e.valid);
  SD_CHECK(e.n_partner_bad == 2 && e.n_rel_used == 0);
}

/* ---------------------------------------- scripted hand-overs, slews, re-seeds */

/* Tier hand-over on a scripted range (docs/physics.md, "Navigation filter",
 * tiers; "Navigation with partners", tier range): sat 1 free at the origin
 * facing +y, sat 2 (its boom's tip toward sat 1, seen to ~20 m) moved along
 * y between plateaus by a smooth cosine profile (peak acceleration < 2.5e-3
 * m/s^2), broadcasting its truth.  GNSS -> VISION at the first tick the range
 * is <= 15 m, VISION kept up to 16 m, GNSS at the first tick beyond 16 m;
 * then at 14 m one missed vision frame keeps VISION, vision absent longer
 * than rel_max_gap_s (1 s) hands over to GNSS at the first tick its last
 * measurement is older than that, and vision back hands over again. */
typedef struct handover_rec {
  int n_switch, bad_edge;
  nav_tier tier;
  double prev_range;
} handover_rec;

static void handover_tick(sat *S, int64_t k, double y, double vy, int drop_vision, handover_rec *h) {
  sat *B = &S[1];
  B->x[1] = y;
  B->x[4] = vy;
  nav_partner *b = &B->bc;
  memset(b, 0, sizeof *b);
  b->id = B->id;
  b->t_ns = k * DT_NS;
  memcpy(b->r_L, B->x, sizeof b->r_L);
  memcpy(b->v_L, B->x + 3, sizeof b->v_L);
  for (int j = 0; j < 3; j++) {
    b->P_r_diag[j] = 0.01;
    b->P_v_diag[j] = 1e-4;
    b->tip_v_L[0][j] = B->x[3 + j];
  }
  tip_true_L(B, b->tip_L[0]);
  b->tip_mask = 1u;
  B->bc_valid = 1;
  nav_sample in;
  nav_partner pb[2];
  sat_sample(S, 2, 0, k, &in, pb);
  if (drop_vision) in.n_vision = 0;
  S[0].rc = nav_step(&S[0].ns, &S[0].np, &in, &S[0].e, in.t_ns);
  SD_CHECK(S[0].rc == NAV_OK);
  const nav_tier t = S[0].ns.tier;
  if (t != h->tier) {
    h->n_switch++;
    /* a range hand-over on the edge the documented thresholds name */
    const ekf_tier_params *tp = &S[0].np.ekf.tier;
    if (!drop_vision && t == NAV_TIER_VISION && !(S[0].e.range_m <= tp->vision_in_m && h->prev_range > tp->vision_in_m))
      h->bad_edge++;
    if (!drop_vision && t == NAV_TIER_GNSS && !(S[0].e.range_m > tp->vision_out_m && h->prev_range <= tp->vision_out_m))
      h->bad_edge++;
  }
  h->tier = t;
  h->prev_range = S[0].e.range_m;
  sat_truth_step(&S[0]);
}

static void est_tier_handover(void) {
  static sat S[2];
  const double p1[6] = {0.0, 0.0, 0.0, 0.0, 0.0, M_PI / 2}, p2[6] = {0.0, 17.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S[0], 1, p1, 21, 0);
  sat_init(&S[1], 2, p2, 21, 0);
  S[0].tip_B[0] = 4.928;
  S[1].tip_B[0] = -4.928;
  handover_rec h = {0, 0, NAV_TIER_GNSS, 1e9};
  /* plateaus: range, expected tier at the plateau's end */
  const struct {
    double y;
    nav_tier want;
  } plan[] = {{17.0, NAV_TIER_GNSS},   {15.3, NAV_TIER_GNSS}, {14.7, NAV_TIER_VISION}, {15.7, NAV_TIER_VISION},
              {16.3, NAV_TIER_GNSS},   {15.5, NAV_TIER_GNSS}, {14.0, NAV_TIER_VISION}};
  const int n_plan = (int)(sizeof plan / sizeof plan[0]);
  const int64_t move = 600, hold = 100; /* ticks: 60 s moving, 10 s held */
  int64_t k = 0;
  int ok_plateaus = 0;
  for (int i = 0; i < n_plan; i++) {
    const double y0 = i == 0 ? plan[0].y : plan[i - 1].y, y1 = plan[i].y;
    for (int64_t j = 0; j < (i == 0 ? 0 : move); j++, k++) {
      const double u = M_PI * (double)j / (double)move;
      handover_tick(S, k, y0 + (y1 - y0) * 0.5 * (1.0 - cos(u)), (y1 - y0) * 0.5 * sin(u) * M_PI / ((double)move * DT_S), 0, &h);
    }
    const int sw0 = h.n_switch;
    for (int64_t j = 0; j < hold; j++, k++) handover_tick(S, k, y1, 0.0, 0, &h);
    SD_CHECK(h.n_switch == sw0); /* no chatter while held */
    if (h.tier == plan[i].want) ok_plateaus++;
    else fprintf(stderr, "plateau %.1f m: %s, expected %s\n", y1, ekf_tier_name(h.tier), ekf_tier_name(plan[i].want));
  }
  SD_CHECK(ok_plateaus == n_plan);
  SD_CHECK(h.n_switch == 3 && h.bad_edge == 0);
  /* one missed frame at 14 m */
  handover_tick(S, k++, 14.0, 0.0, 1, &h);
  SD_CHECK(h.tier == NAV_TIER_VISION);
  for (int j = 0; j < 20; j++) handover_tick(S, k++, 14.0, 0.0, 0, &h);
  SD_CHECK(h.tier == NAV_TIER_VISION && h.n_switch == 3);
  /* vision absent: VISION while the last measurement is <= 1 s old (10
   * ticks), GNSS from the 11th tick */
  int ticks_to_gnss = 0;
  for (int j = 1; j <= 15; j++) {
    handover_tick(S, k++, 14.0, 0.0, 1, &h);
    if (h.tier == NAV_TIER_GNSS && ticks_to_gnss == 0) ticks_to_gnss = j;
  }
  SD_CHECK(ticks_to_gnss == 11);
  handover_tick(S, k++, 14.0, 0.0, 0, &h);
  SD_CHECK(h.tier == NAV_TIER_VISION); /* vision back, within 15 m */
  printf("est_tier_handover: %d hand-overs on the scripted range, each on its documented edge (in <= %.0f m, out > "
         "%.0f m); one missed frame kept vision; vision absent -> gnss after %d ticks (rel_max_gap_s %.1f s)\n",
         h.n_switch, S[0].np.ekf.tier.vision_in_m, S[0].np.ekf.tier.vision_out_m, ticks_to_gnss,
         S[0].np.rel_max_gap_s);
}

/* Slew ("propagate"): a rotation about body z (= LVLH z, yaw 90 deg) with a
 * rate ramp 0 -> 0.3 rad/s in 1.5 s, 2 s coasting, ramp down in 1.5 s (an
 * agent's first slew), gyro at 10 Hz (1e-4 rad/s noise), star tracker at
 * 5 Hz, GNSS at 1 Hz.  Truth (a) the exact integral of the rate (piecewise
 * linear: the filter's mean of the two readings is exact for it), (b) the
 * world's semi-implicit Euler in 10 ms substeps (the rate at the end of each
 * substep), which leads the exact integral by 0.5 h dw: 0.5 x 0.01 s x
 * 0.02 rad/s = 1e-4 rad per tick of the ramp (2 sigma of the star tracker),
 * 1.5 mrad (30 sigma) over it.  With gyro_timing_s (default h/2 = 5 ms) the
 * attitude variance grows by that lead squared per tick: the star tracker
 * stays accepted and the error within a few sigma for (a) and (b); without
 * it (b) drives star NIS beyond the 3-dof gate. */
typedef struct slew_stats {
  uint64_t star_rejected, reseeds;
  double nis_max, err_sig_max, lead_end_ramp;
} slew_stats;

static double slew_rate(double t) {
  const double t0 = 5.0, a = 0.2; /* [s], [rad/s^2] */
  if (t <= t0) return 0.0;
  if (t <= t0 + 1.5) return a * (t - t0);
  if (t <= t0 + 3.5) return 0.3;
  if (t <= t0 + 5.0) return 0.3 - a * (t - t0 - 3.5);
  return 0.0;
}

static void run_slew(int semi_implicit, double gyro_timing_s, slew_stats *o) {
  static sat S;
  const double pose[6] = {0.0, 0.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 31, 0);
  S.np.gyro_timing_s = gyro_timing_s;
  SD_CHECK(nav_init(&S.ns, &S.np) == NAV_OK);
  memset(o, 0, sizeof *o);
  double q0[4];
  memcpy(q0, S.q, sizeof q0);
  double th = 0.0, th_exact = 0.0; /* [rad] yaw past the start */
  const double h = 0.01;
  for (int64_t k = 0; k < 200; k++) {
    const double t = (double)k * DT_S;
    nav_sample in;
    solo_sample(&S, k, &in);
    in.gyro_B[2] = N_ORBIT + slew_rate(t) + S.b[2] + 1e-4 * rng_normal(&S.R);
    S.rc = nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns);
    SD_CHECK(S.rc == NAV_OK);
    if (in.star_valid && S.ns.ekf.last_nis_dof == 3) o->nis_max = fmax(o->nis_max, S.ns.ekf.last_nis);
    /* attitude error (estimate -> truth, body axes) against its sigma */
    double qc[4], dq[4], e[3];
    att_quat_conj(S.e.q, qc);
    att_quat_mul(qc, S.q, dq);
    att_rotvec_from_quat(dq, e);
    for (int j = 0; j < 3; j++) o->err_sig_max = fmax(o->err_sig_max, fabs(e[j]) / sqrt(S.e.P_diag[6 + j]));
    /* truth over the tick, 10 substeps */
    for (int m = 0; m < 10; m++) {
      const double ta = t + m * h, tb = ta + h;
      th_exact += 0.5 * h * (slew_rate(ta) + slew_rate(tb));
      th += semi_implicit ? h * slew_rate(tb) : 0.5 * h * (slew_rate(ta) + slew_rate(tb));
    }
    if (k + 1 == 65) o->lead_end_ramp = th - th_exact; /* t = 6.5 s, the end of the ramp up */
    const double rv[3] = {0.0, 0.0, th};
    double dz[4];
    att_quat_from_rotvec(rv, dz);
    att_quat_mul(q0, dz, S.q); /* held in LVLH plus the yaw slew */
    sat_truth_step(&S);
  }
  o->star_rejected = S.ns.ekf.n_rejected[EKF_MEAS_STAR];
  o->reseeds = S.ns.n_reseed_att;
}

static void est_slew(void) {
  slew_stats ex, si, si0, ex0;
  run_slew(0, 5e-3, &ex);
  run_slew(1, 5e-3, &si);
  run_slew(1, 0.0, &si0);
  run_slew(0, 0.0, &ex0);
  const double gate = 16.266;
  printf("est_slew: world lead at the ramp's end %.3e rad (0.5 h dw = 1.5e-3); star NIS max / rejected / max "
         "|error|/sigma: exact truth %.1f / %llu / %.1f, semi-implicit %.1f / %llu / %.1f, semi-implicit without "
         "gyro_timing_s %.1f / %llu / %.1f (re-seeds %llu), exact without %.1f / %llu / %.1f\n",
         si.lead_end_ramp, ex.nis_max, (unsigned long long)ex.star_rejected, ex.err_sig_max, si.nis_max,
         (unsigned long long)si.star_rejected, si.err_sig_max, si0.nis_max, (unsigned long long)si0.star_rejected,
         si0.err_sig_max, (unsigned long long)si0.reseeds, ex0.nis_max, (unsigned long long)ex0.star_rejected,
         ex0.err_sig_max);
  SD_CHECK_NEAR(si.lead_end_ramp, 0.5 * 0.01 * 0.3, 1e-9);
  SD_CHECK(ex.star_rejected <= 1 && ex.err_sig_max < 5.0 && ex.reseeds == 0);
  SD_CHECK(si.star_rejected <= 1 && si.err_sig_max < 5.0 && si.reseeds == 0);
  SD_CHECK(si.nis_max < gate);
  SD_CHECK(si0.nis_max > gate && si0.star_rejected >= 1);
}

/* Lower-triangular Cholesky of a 12 x 12 row-major matrix: 1 when PD. */
static int pd12(const double *P) {
  double L[144];
  memcpy(L, P, sizeof L);
  for (int j = 0; j < 12; j++) {
    double d = L[j * 12 + j];
    for (int m = 0; m < j; m++) d -= L[j * 12 + m] * L[j * 12 + m];
    if (!(d > 0.0)) return 0;
    d = sqrt(d);
    L[j * 12 + j] = d;
    for (int i = j + 1; i < 12; i++) {
      double v = L[i * 12 + j];
      for (int m = 0; m < j; m++) v -= L[i * 12 + m] * L[j * 12 + m];
      L[i * 12 + j] = v / d;
    }
  }
  return 1;
}

/* Re-seed ("reseed"): from 10 s on the star tracker reports the attitude
 * turned by 0.1 rad about body x (the gate refuses it): the reseed_star_n-th
 * refused fix in a row re-seeds the attitude to it (reseeded_att on exactly
 * that step, n_reseed_att 1, its covariance sigma_star^2 and the bias's
 * sigma0 uncorrelated, P PD), after which the shifted tracker is accepted.
 * GNSS likewise: 5 m along x from 10 s, re-seeded (to the fix and its
 * velocity) on the reseed_gnss_n-th refused fix, with the fault detection
 * off: with it the receiver is isolated at its first shifted fix and never
 * re-seeds (est_fdi_gnss_bias).  The star tracker's step is the re-seed's
 * with the detection on: its fixes enter the test capped at the gate, and
 * five of them do not reach its threshold (no detection). */
/* Re-seeding off (reseed_*_n = 0): a star tracker and a GNSS receiver that
 * jumped are refused for good, never believed over the filter. */
static void est_reseed_off(void) {
  static sat S;
  const double pose[6] = {0.0, -5.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 43, 0);
  S.np.reseed_star_n = S.np.reseed_gnss_n = 0;
  S.np.fdi_enable = 0; /* refused for good, not isolated */
  SD_CHECK(nav_init(&S.ns, &S.np) == NAV_OK);
  nav_sample in;
  for (int64_t k = 0; k < 300; k++) {
    solo_sample(&S, k, &in);
    if (k >= 100 && in.star_valid) {
      const double rv[3] = {0.1, 0.0, 0.0};
      double dq[4], qm[4];
      att_quat_from_rotvec(rv, dq);
      att_quat_mul(in.star_q, dq, qm);
      memcpy(in.star_q, qm, sizeof qm);
    }
    if (k >= 100 && in.gnss_valid) in.gnss_r[0] += 5.0;
    SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK && S.e.valid);
    SD_CHECK(!S.e.reseeded_att && !S.e.reseeded_pos);
  }
  SD_CHECK(S.ns.n_reseed_att == 0 && S.ns.n_reseed_pos == 0);
  SD_CHECK(S.ns.ekf.n_rejected[EKF_MEAS_STAR] >= 90 && S.ns.ekf.n_rejected[EKF_MEAS_GNSS] >= 15);
  printf("est_reseed_off: %llu star and %llu GNSS fixes refused, no re-seed\n",
         (unsigned long long)S.ns.ekf.n_rejected[EKF_MEAS_STAR], (unsigned long long)S.ns.ekf.n_rejected[EKF_MEAS_GNSS]);
}

static void est_reseed(void) {
  for (int kind = 0; kind < 2; kind++) {
    static sat S;
    const double pose[6] = {0.0, -5.0, 0.0, 0.0, 0.0, M_PI / 2};
    sat_init(&S, 1, pose, 41 + (uint64_t)kind, 0);
    S.np.fdi_enable = kind == 0;
    const int n_need = kind == 0 ? S.np.reseed_star_n : S.np.reseed_gnss_n;
    int refused = 0, n_flag = 0, flag_ok = 0, after_ok = 0, after_n = 0;
    nav_sample in;
    for (int64_t k = 0; k < 300; k++) {
      solo_sample(&S, k, &in);
      const int jumped = k >= 100;
      if (jumped && kind == 0 && in.star_valid) {
        const double rv[3] = {0.1, 0.0, 0.0};
        double dq[4], qm[4];
        att_quat_from_rotvec(rv, dq);
        att_quat_mul(in.star_q, dq, qm);
        memcpy(in.star_q, qm, sizeof qm);
      }
      if (jumped && kind == 1 && in.gnss_valid) in.gnss_r[0] += 5.0;
      const uint64_t rej0 = S.ns.ekf.n_rejected[kind == 0 ? EKF_MEAS_STAR : EKF_MEAS_GNSS];
      SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK && S.e.valid);
      const int rej = S.ns.ekf.n_rejected[kind == 0 ? EKF_MEAS_STAR : EKF_MEAS_GNSS] > rej0;
      const int fix = kind == 0 ? in.star_valid : in.gnss_valid;
      const int flag = kind == 0 ? S.e.reseeded_att : S.e.reseeded_pos;
      SD_CHECK(kind == 0 ? !S.e.reseeded_pos : !S.e.reseeded_att);
      if (fix) refused = rej ? refused + 1 : 0;
      if (flag) {
        n_flag++;
        if (refused == n_need) {
          flag_ok = 1;
          const int i0 = kind == 0 ? 6 : 0;
          int block_ok = 1;
          for (int i = i0; i < i0 + 6; i++)
            for (int j = 0; j < 12; j++) {
              const double Pij = S.ns.ekf.P[i * 12 + j];
              if (i == j) {
                const double want = kind == 0 ? (i < 9 ? S.np.ekf.sigma_star_rad * S.np.ekf.sigma_star_rad
                                                       : S.np.ekf.sigma0_bias_radps * S.np.ekf.sigma0_bias_radps)
                                              : (i < 3 ? S.np.ekf.sigma_gnss_r_m * S.np.ekf.sigma_gnss_r_m
                                                       : S.np.ekf.sigma_gnss_v_mps * S.np.ekf.sigma_gnss_v_mps);
                block_ok &= Pij == want;
              } else {
                block_ok &= Pij == 0.0 && S.ns.ekf.P[j * 12 + i] == 0.0;
              }
            }
          SD_CHECK(block_ok);
          SD_CHECK(pd12(S.ns.ekf.P));
          if (kind == 0) {
            double n2 = 0.0;
            for (int j = 0; j < 4; j++) n2 += in.star_q[j] * in.star_q[j];
            const double sg = S.e.q[0] * in.star_q[0] >= 0.0 ? 1.0 : -1.0;
            for (int j = 0; j < 4; j++) SD_CHECK_NEAR(S.e.q[j], sg * in.star_q[j] / sqrt(n2), 1e-12);
          } else {
            SD_CHECK(memcmp(S.e.r_own, in.gnss_r, sizeof in.gnss_r) == 0);
            SD_CHECK(memcmp(S.e.v_own, in.gnss_v, sizeof in.gnss_v) == 0);
          }
        }
        refused = 0;
      } else if (n_flag == 1 && fix) {
        after_n++;
        after_ok += !rej; /* the shifted sensor is the filter's now */
      }
      if (!jumped) SD_CHECK(!flag);
    }
    SD_CHECK(n_flag == 1 && flag_ok);
    SD_CHECK((kind == 0 ? S.ns.n_reseed_att : S.ns.n_reseed_pos) == 1);
    SD_CHECK((kind == 0 ? S.ns.n_reseed_pos : S.ns.n_reseed_att) == 0);
    SD_CHECK(after_n > 0 && after_ok >= after_n - 1);
    SD_CHECK(S.ns.fdi.star.n_detected == 0 && S.ns.fdi.gnss.n_detected == 0);
    printf("est_reseed %s: re-seeded once, on the %d-th refused fix in a row; %d of the %d fixes after accepted\n",
           kind == 0 ? "star tracker (0.1 rad)" : "GNSS (5 m)", n_need, after_ok, after_n);
  }
}

/* Fault detection ("fdi") of the own GNSS: from 100 s to 140 s the fixes
 * are shifted 5 m along x.  Each shifted fix adds ~(5 m)^2 / (0.25 + 0.005)
 * m^2 ~ 98 to a full window of mean 60 (10 fixes of 6 dof) whose threshold
 * is q(60, 1 - 1e-8) = 143: detected at the first or the second shifted fix
 * (the first one fused), the receiver isolated: never fused, never re-seeds,
 * the estimate within 1 m of the truth (40 s of propagation after the one
 * shifted fix fused); when the shift ends it is re-admitted once a full window
 * of consistent fixes (window_n) passes the median.  A dropout (no fix
 * from 200 s to 230 s): detected at the first tick more than max_gap_s
 * after the last fix, re-admitted likewise after they return.  No event
 * otherwise. */
static void est_fdi_gnss(void) {
  static sat S;
  const double pose[6] = {0.0, -5.0, 0.0, 0.0, 0.0, M_PI / 2};
  sat_init(&S, 1, pose, 47, 0);
  const int N = S.np.fdi_gnss.window_n;
  nav_sample in;
  int64_t k_det = -1, k_read = -1, k_drop = -1, k_back = -1, last_fix = -1, first_back = -1;
  int n_events = 0, fused_iso = 0;
  double worst = 0.0;
  for (int64_t k = 0; k < 3000; k++) {
    solo_sample(&S, k, &in);
    const int shifted = k >= 1000 && k < 1400, dropped = k >= 2000 && k < 2300;
    if (shifted && in.gnss_valid) in.gnss_r[0] += 5.0;
    if (dropped) in.gnss_valid = 0;
    if (in.gnss_valid && k < 2000) last_fix = k;
    if (in.gnss_valid && k >= 2300 && first_back < 0) first_back = k;
    SD_CHECK(nav_step(&S.ns, &S.np, &in, &S.e, in.t_ns) == NAV_OK && S.e.valid);
    SD_CHECK(!S.e.reseeded_pos && !S.e.reseeded_att);
    for (int i = 0; i < S.e.n_fdi; i++) {
      const nav_fdi_event *f = &S.e.fdi[i];
      n_events++;
      SD_CHECK(f->sensor == NAV_SENSOR_GNSS && f->partner == 0 && f->dof == 6);
      if (f->event == FDI_EV_DETECTED && f->cause == FDI_CAUSE_NIS && k_det < 0) k_det = k;
      if (f->event == FDI_EV_DETECTED && f->cause == FDI_CAUSE_DROPOUT && k_drop < 0) k_drop = k;
      if (f->event == FDI_EV_READMITTED && k_read < 0) k_read = k;
      else if (f->event == FDI_EV_READMITTED && k_drop > 0) k_back = k;
      SD_CHECK(f->event == FDI_EV_READMITTED ? f->stat <= f->thr : f->stat > f->thr);
    }
    if (S.e.gnss_isolated && S.e.gnss_fused) fused_iso++;
    if (S.e.gnss_isolated) {
      double d2 = 0.0;
      for (int j = 0; j < 3; j++) d2 += (S.e.r_own[j] - S.x[j]) * (S.e.r_own[j] - S.x[j]);
      worst = fmax(worst, sqrt(d2));
    }
    sat_truth_step(&S);
  }
  SD_CHECK(k_det == 1000 || k_det == 1010); /* the first or second shifted fix */
  /* at the earliest the N-th consistent fix after the shift (a full window
   * of them); later while the drift of the isolation exceeds its sigma */
  SD_CHECK(k_read >= 1400 + 10 * (N - 1) && k_read < 2000);
  SD_CHECK(fused_iso == 0);
  SD_CHECK(worst < 1.0);
  SD_CHECK(last_fix == 1990 && k_drop > last_fix);
  SD_CHECK(1e-1 * (double)(k_drop - last_fix) > S.np.fdi_gnss.max_gap_s);
  SD_CHECK(1e-1 * (double)(k_drop - last_fix - 1) <= S.np.fdi_gnss.max_gap_s + 1e-9);
  SD_CHECK(k_back >= first_back + 10 * (N - 1) && k_back <= first_back + 10 * (N - 1) + 200);
  SD_CHECK(n_events == 4);
  SD_CHECK(S.ns.n_reseed_pos == 0);
  printf("est_fdi_gnss: 5 m detected at fix %d, re-admitted %.0f s after it ended, worst error while "
         "isolated %.3f m; dropout detected %.1f s after the last fix, re-admitted %.0f s after they returned\n",
         (int)((k_det - 1000) / 10 + 1), 0.1 * (double)(k_read - 1400), worst, 0.1 * (double)(k_drop - last_fix), 0.1 * (double)(k_back - first_back));
}

/* Fault detection of a partner's vision (one channel per partner): sat 1's
 * vision of sat 2, 10 m apart (sigma 4 cm per axis), docking on it (a capture
 * in force: the vision dropout is expected to be tested).
 *  - a 0.2 m bias on x_B from 60 s to 80 s: each biased target adds
 *    min(16.27, ~(0.2 / 0.04)^2) = 16.27 (the cap) to a window of 20
 *    targets of mean 3 and threshold 143: detected once 7 of them came, at
 *    most 20 targets = 10 ticks (two targets, bus and tip, a frame) after
 *    the onset; isolated (targets tested, not fused), re-admitted once the
 *    bias is gone and a window is consistent (within 10 s: against the
 *    broadcast after the relative filter restarted);
 *  - no targets at all from 60 s to 80 s: detected as a dropout after
 *    max_gap_s (2 s) plus a tick, re-admitted within 10 s of their return.
 * Nothing else is detected; sat 2 sees nothing wrong. */
static void est_fdi_vision(void) {
  pair_opts o = {10.0, 120.0, 20.0, 1, 0, 4.928, 1, 0, 0.2, 0, 60.0, 80.0};
  pair_stats st;
  run_pair(5, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.k_vis_det >= 600 && st.k_vis_det <= 610);
  SD_CHECK(st.vis_cause == FDI_CAUSE_NIS);
  SD_CHECK(st.n_vis_isolated > 0);
  SD_CHECK(st.k_vis_read >= 800 && st.k_vis_read <= 900);
  SD_CHECK(st.n_fdi == 2);
  printf("est_fdi_vision: 0.2 m bias detected %.1f s after its onset, re-admitted %.1f s after it ended;",
         0.1 * (double)(st.k_vis_det - 600), 0.1 * (double)(st.k_vis_read - 800));
  o.vis_bias_m = 0.0;
  o.vis_drop = 1;
  run_pair(5, &o, &st);
  SD_CHECK(!st.fail);
  SD_CHECK(st.vis_cause == FDI_CAUSE_DROPOUT);
  /* the last frame at 59.9 s: a gap beyond 2 s first at 62.0 s */
  SD_CHECK(st.k_vis_det >= 620 && st.k_vis_det <= 621);
  SD_CHECK(st.k_vis_read >= 800 && st.k_vis_read <= 900);
  SD_CHECK(st.n_fdi == 2);
  printf(" dropout detected %.1f s after the last frame, re-admitted %.1f s after they returned\n",
         0.1 * (double)(st.k_vis_det - 599), 0.1 * (double)(st.k_vis_read - 800));
}

/* Same seed -> bit-identical estimates. */
static void est_determinism(void) {
  const pair_opts o = {10.0, 60.0, 0.0, 1, 0, 4.928, 0, 0, 0.0, 0, 0.0, 0.0};
  pair_stats a, b;
  run_pair(42, &o, &a);
  run_pair(42, &o, &b);
  SD_CHECK(memcmp(&a, &b, sizeof a) == 0);
}

SD_TEST_MAIN(SD_CASE(est_pair_hold), SD_CASE(est_ehs_camera), SD_CASE(est_pair_solo), SD_CASE(est_pair_latched), SD_CASE(est_tier_range),
             SD_CASE(truth_passthrough), SD_CASE(est_init_rules), SD_CASE(est_stale_and_gaps), SD_CASE(est_bad_inputs),
             SD_CASE(est_tier_handover), SD_CASE(est_slew), SD_CASE(est_reseed), SD_CASE(est_reseed_off), SD_CASE(est_fdi_gnss), SD_CASE(est_fdi_vision), SD_CASE(est_determinism))
