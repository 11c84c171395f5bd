/* test_guid.c — the formation guidance mode machine (agents/gnc/guid.h) on
 * scripted inputs.
 *
 * The scripted world (sim_*): every agent's pose follows its last pose
 * action exactly (a transit jumps to its goal when its time is over, an
 * approach moves linearly onto the slot in its duration), an EHS task is
 * DONE when its duration is over, a capture FAILS at its timeout unless
 * both ends of its edge are capturing, in which case the latch appears
 * latch_delay ticks after the later of the two captures started; a release
 * unlatches its edge unlatch_delay ticks after it started.  The agents run
 * in lockstep: at tick k each guid sees the world after tick k's update and
 * the others' outputs of tick k - 1 as their broadcasts.  The checks come
 * from the rules of guid.h (the spec), never from guid's own output.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "guid.h"
#include "sd_test.h"

#define TICK_NS 100000000LL /* 10 Hz control */
#define MAXA 6
#define MAXE 6

static int64_t ns_of(double s) { return llround(s * 1e9); }

static gd_params test_params(void) {
  gd_params p;
  gd_default_params(&p);
  p.settle_s = 2.0;
  p.approach_s = 10.0;
  p.min_transit_s = 5.0;
  return p;
}

static gd_dock mk_dock(int port, int32_t partner, int partner_port, int type) {
  gd_dock d;
  memset(&d, 0, sizeof d);
  d.port = port;
  d.partner_id = partner;
  d.partner_port = partner_port;
  d.type = type;
  d.j2_rad = 2.356;
  d.x_m = 1.1;
  d.deploy_s = 5.0;
  d.capture_timeout_s = 20.0;
  d.current_A = 0.8;
  return d;
}

static gd_role base_role(int32_t id) {
  gd_role r;
  memset(&r, 0, sizeof r);
  r.id = id;
  r.t0_ns = 0;
  r.slot[0] = 10.0;
  r.slot[5] = 0.5;
  r.approach_dir[0] = 1.0;
  r.approach_m = 2.0;
  r.transit_s = 30.0;
  r.undock_ns = -1;
  return r;
}

/* ---- single-agent driving on hand-written measurements ------------------ */

typedef struct drv {
  gd_state g;
  gd_meas m;
  gd_out o;
  int64_t tick;
} drv;

static int drv_step(drv *d) {
  d->m.t_ns = d->tick * TICK_NS;
  d->tick++;
  return gd_step(&d->g, &d->m, &d->o);
}

static const gd_action *find_action(const gd_out *o, int kind) {
  for (int i = 0; i < o->n_actions; i++)
    if (o->actions[i].kind == kind) return &o->actions[i];
  return NULL;
}

static int has_dock_event(const gd_out *o, int dock, int from, int to) {
  for (int i = 0; i < o->n_events; i++)
    if (o->events[i].kind == GD_EV_DOCK && o->events[i].dock == dock && o->events[i].from == from &&
        o->events[i].to == to)
      return 1;
  return 0;
}

static int has_mode_event(const gd_out *o, int from, int to) {
  for (int i = 0; i < o->n_events; i++)
    if (o->events[i].kind == GD_EV_MODE && o->events[i].from == from && o->events[i].to == to) return 1;
  return 0;
}

/* Transit, approach (at the slot, at rest), settle: returns at the first
 * step that is not APPROACH any more; -1 if it never gets there. */
static int drive_to_station(drv *d) {
  const gd_role *r = &d->g.role;
  for (int k = 0; k < 100000; k++) {
    if (d->g.mode == GD_TRANSIT) d->m.transit_done = 1;
    if (d->g.mode == GD_APPROACH) {
      d->m.approach_done = 1;
      memcpy(d->m.r, r->slot, sizeof d->m.r);
      memset(d->m.v, 0, sizeof d->m.v);
    }
    if (drv_step(d) != 0) return -1;
    if (d->g.mode != GD_IDLE && d->g.mode != GD_TRANSIT && d->g.mode != GD_APPROACH) return 0;
  }
  return -1;
}

static void set_partner(gd_meas *m, int i, int32_t id, int valid, int mode, int joined) {
  m->partners[i].id = id;
  m->partners[i].valid = valid;
  m->partners[i].mode = mode;
  m->partners[i].joined = joined;
  if (m->n_partners < i + 1) m->n_partners = i + 1;
}

/* Report the task of action a on its port. */
static void report(gd_meas *m, const gd_action *a, int status) {
  m->port_seq[a->port] = a->seq;
  m->port_task[a->port] = status;
}

/* ---- transit and approach actions --------------------------------------- */

static void transit_action(void) {
  const gd_params p = test_params();
  const double lates_s[3] = {0.0, 12.5, 29.0}; /* on time; late; later than transit_s - min_transit_s */
  for (int c = 0; c < 3; c++) {
    gd_role r = base_role(3);
    r.t0_ns = ns_of(5.0);
    r.slot[0] = 4.0;
    r.slot[1] = -2.0;
    r.slot[2] = 1.0;
    r.slot[3] = 0.1;
    r.slot[4] = -0.2;
    r.slot[5] = 0.3;
    r.approach_dir[0] = 0.6;
    r.approach_dir[1] = 0.8;
    r.approach_dir[2] = 0.0;
    r.approach_m = 2.5;
    drv d;
    memset(&d, 0, sizeof d);
    SD_CHECK(gd_init(&d.g, &p, &r) == 0);
    d.m.transit_done = 1; /* a stale flag must not skip the transit */
    const int64_t first = (r.t0_ns + ns_of(lates_s[c])) / TICK_NS;
    for (; d.tick < r.t0_ns / TICK_NS;) {
      SD_CHECK(drv_step(&d) == 0);
      SD_CHECK(d.o.mode == GD_IDLE && d.o.n_actions == 0 && d.o.n_events == 0);
    }
    d.tick = first;
    SD_CHECK(drv_step(&d) == 0);
    SD_CHECK(d.o.mode == GD_TRANSIT);
    SD_CHECK(d.o.n_events == 1 && has_mode_event(&d.o, GD_IDLE, GD_TRANSIT));
    SD_CHECK(d.o.n_actions == 1);
    const gd_action *a = find_action(&d.o, GD_ACT_TRANSIT);
    SD_CHECK(a != NULL);
    if (a == NULL) continue;
    SD_CHECK_NEAR(a->pose[0], 4.0 + 2.5 * 0.6, 1e-12);
    SD_CHECK_NEAR(a->pose[1], -2.0 + 2.5 * 0.8, 1e-12);
    SD_CHECK_NEAR(a->pose[2], 1.0, 1e-12);
    SD_CHECK(a->pose[3] == 0.1 && a->pose[4] == -0.2 && a->pose[5] == 0.3);
    const double T_expect = lates_s[c] <= 30.0 - 5.0 ? 30.0 - lates_s[c] : 5.0;
    SD_CHECK_NEAR(a->T_s, T_expect, 1e-9);
    SD_CHECK(a->dock == -1 && a->port == -1 && a->seq == 1);
    printf("transit started %.1f s late: T = %.3f s (expected %.3f)\n", lates_s[c], a->T_s, T_expect);
    /* transit_done -> approach: the slot, approach_s */
    SD_CHECK(drv_step(&d) == 0);
    SD_CHECK(d.o.mode == GD_APPROACH && has_mode_event(&d.o, GD_TRANSIT, GD_APPROACH) && d.o.n_events == 1);
    a = find_action(&d.o, GD_ACT_APPROACH);
    SD_CHECK(a != NULL && d.o.n_actions == 1);
    if (a == NULL) continue;
    for (int k = 0; k < 6; k++) SD_CHECK(a->pose[k] == r.slot[k]);
    SD_CHECK(a->T_s == p.approach_s && a->seq == 2);
  }
}

/* The transit waits for the estimate's velocity: with sigma_v (3-d) above
 * transit_max_sigma_mps (default 1 cm/s) it stays IDLE; it starts at the
 * first tick sigma_v is within it (equal included), or transit_wait_max_s
 * (default 60 s) after t0 whatever sigma_v is, and the wait comes off its
 * time (the arrival stays t0 + transit_s). */
static void transit_waits_for_velocity(void) {
  gd_params p = test_params();
  SD_CHECK(p.transit_max_sigma_mps == 0.01 && p.transit_wait_max_s == 60.0); /* the defaults */
  { /* the defaults: never within, so it starts 60 s after t0; sigma_v exactly at the gate starts at once */
    for (int at = 0; at <= 1; at++) {
      gd_role r = base_role(3);
      r.t0_ns = ns_of(5.0);
      r.transit_s = 300.0;
      drv d;
      memset(&d, 0, sizeof d);
      SD_CHECK(gd_init(&d.g, &p, &r) == 0);
      /* at: one axis at the gate's figure (sqrt(0.01^2) = 0.01 to the
       * last bit); else just above it */
      d.m.P_v[0] = at ? 0.01 * 0.01 : 0.0101 * 0.0101;
      double start_s = -1.0;
      for (d.tick = 0; d.tick <= 1000 && start_s < 0.0;) {
        const double t = (double)d.tick * TICK_NS * 1e-9;
        SD_CHECK(drv_step(&d) == 0);
        if (find_action(&d.o, GD_ACT_TRANSIT) != NULL) start_s = t;
      }
      printf("transit, sigma_v %s the default gate: started at %.1f s\n", at ? "at" : "above", start_s);
      SD_CHECK_NEAR(start_s, at ? 5.0 : 65.0, 1e-9);
    }
  }
  p.transit_wait_max_s = 20.0;
  const double conv_s[2] = {7.0, 1e9}; /* sigma_v within the gate at 7 s; never */
  for (int c = 0; c < 2; c++) {
    gd_role r = base_role(3);
    r.t0_ns = ns_of(5.0);
    drv d;
    memset(&d, 0, sizeof d);
    SD_CHECK(gd_init(&d.g, &p, &r) == 0);
    const double start_s = c == 0 ? 5.0 + 7.0 : 5.0 + 20.0;
    int started = 0;
    for (d.tick = 0; d.tick <= 300 && !started;) {
      const double t = (double)d.tick * TICK_NS * 1e-9, since = t - 5.0;
      /* 0.006^2 per axis: sigma_v = 0.0104 > 0.01; then 0.005^2: 0.0087 */
      const double sv_axis = since >= conv_s[c] - 1e-9 ? 0.005 : 0.006;
      for (int k = 0; k < 3; k++) d.m.P_v[k] = sv_axis * sv_axis;
      SD_CHECK(drv_step(&d) == 0);
      const gd_action *a = find_action(&d.o, GD_ACT_TRANSIT);
      if (a == NULL) {
        SD_CHECK(d.o.mode == GD_IDLE);
        continue;
      }
      started = 1;
      SD_CHECK_NEAR(t, start_s, 1e-9);
      SD_CHECK_NEAR(a->T_s, r.transit_s - (start_s - 5.0), 1e-9);
    }
    SD_CHECK(started);
  }
  p.transit_max_sigma_mps = 0.0;
  gd_state g;
  gd_role r = base_role(3);
  SD_CHECK(gd_init(&g, &p, &r) == GD_EPARAMS);
  p.transit_max_sigma_mps = 0.01;
  p.transit_wait_max_s = -1.0;
  SD_CHECK(gd_init(&g, &p, &r) == GD_EPARAMS);
}

/* ---- settle: the full settle_s, restarted by one sample out -------------- */

/* Steps an APPROACH agent with approach_done from tick `from`, position
 * offset dx (x axis) and speed vx at the ticks listed in bad[] (others in
 * tolerance); returns the tick at which it reached STATION, -1 never. */
static int64_t settle_run(const gd_params *p, int64_t done_tick, const int64_t *bad, int n_bad, double bad_dx,
                          double bad_vx, int64_t *approach_tick) {
  gd_role r = base_role(5);
  r.keep = 1;
  drv d;
  memset(&d, 0, sizeof d);
  if (gd_init(&d.g, p, &r) != 0) return -2;
  SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_TRANSIT);
  d.m.transit_done = 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_APPROACH);
  *approach_tick = d.tick - 1;
  for (int k = 0; k < 5000; k++) {
    const int64_t t = d.tick;
    d.m.approach_done = t >= done_tick;
    memcpy(d.m.r, r.slot, sizeof d.m.r);
    d.m.r[1] += 0.03; /* in tolerance (0.03 < 0.05) */
    d.m.v[0] = 0.004;  /* in tolerance */
    for (int b = 0; b < n_bad; b++)
      if (bad[b] == t) {
        d.m.r[0] += bad_dx;
        d.m.v[0] = bad_vx;
      }
    if (drv_step(&d) != 0) return -3;
    if (d.o.mode == GD_STATION) {
      SD_CHECK(has_mode_event(&d.o, GD_APPROACH, GD_STATION) && d.o.n_events == 1 && d.o.n_actions == 0);
      /* no docks: STATION is the end, never KEEP, nothing happens any more */
      int quiet = 1;
      for (int j = 0; j < 1000; j++) {
        d.m.r[0] += 1.0; /* even far off the slot: no going back */
        if (drv_step(&d) != 0 || d.o.mode != GD_STATION || d.o.n_events || d.o.n_actions) quiet = 0;
      }
      SD_CHECK(quiet);
      return t;
    }
  }
  return -1;
}

static void settle_full(void) {
  gd_params p;
  gd_default_params(&p); /* settle_s 20: 200 ticks */
  const int64_t S = 200;
  int64_t ta;
  /* approach_done from tick 300 on, in tolerance all along (also before it,
   * which must not count): STATION after exactly settle_s */
  const int64_t done = 300;
  int64_t st = settle_run(&p, done, NULL, 0, 0, 0, &ta);
  printf("settle: approach at tick %lld, done at %lld, station at %lld (expected %lld)\n", (long long)ta,
         (long long)done, (long long)st, (long long)(done + S));
  SD_CHECK(st == done + S);
  /* one position sample out (|dr| = 0.0524 > 0.05) at 150 ticks into the run:
   * the count restarts at the next sample */
  const int64_t bad1[1] = {done + 150};
  st = settle_run(&p, done, bad1, 1, 0.043, 0.004, &ta);
  printf("settle: one position sample out at %lld: station at %lld (expected %lld)\n", (long long)bad1[0],
         (long long)st, (long long)(bad1[0] + 1 + S));
  SD_CHECK(st == bad1[0] + 1 + S);
  /* one velocity sample out (0.0051 > 0.005) at the last tick before the
   * transition would have happened */
  const int64_t bad2[1] = {done + S};
  st = settle_run(&p, done, bad2, 1, 0.0, 0.0051, &ta);
  printf("settle: one velocity sample out at %lld: station at %lld (expected %lld)\n", (long long)bad2[0],
         (long long)st, (long long)(bad2[0] + 1 + S));
  SD_CHECK(st == bad2[0] + 1 + S);
  /* settle_s 0: the first in-tolerance sample with approach_done */
  p.settle_s = 0.0;
  st = settle_run(&p, done, NULL, 0, 0, 0, &ta);
  SD_CHECK(st == done);
}

/* ---- settle on a noisy estimate: the covariance-derived test ------------ */

/* A fixed-seed 64-bit LCG (Knuth's MMIX constants) and an Irwin-Hall
 * normal (12 uniforms - 6: mean 0, variance 1, within +-6): deterministic
 * and free of libm, so every platform draws the same noise. */
typedef struct lcg {
  uint64_t x;
} lcg;

static double lcg_uniform(lcg *g) {
  g->x = g->x * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(g->x >> 11) * (1.0 / 9007199254740992.0); /* [0, 1) from the top 53 bits */
}

static double lcg_normal(lcg *g) {
  double s = 0.0;
  for (int i = 0; i < 12; i++) s += lcg_uniform(g);
  return s - 6.0;
}

/* The estimates of a cubesat truly at slot + offset[], at rest: the truth
 * plus white noise of sig_r [m] and sig_v [m/s] per axis, n ticks from a
 * seed (r - slot, v). */
typedef struct noisy_sample {
  double dr[3], v[3];
} noisy_sample;

static void noisy_samples(uint64_t seed, const double offset[3], double sig_r, double sig_v, int64_t n,
                          noisy_sample *sm) {
  lcg g = {seed};
  for (int64_t t = 0; t < n; t++)
    for (int k = 0; k < 3; k++) {
      sm[t].dr[k] = offset[k] + sig_r * lcg_normal(&g);
      sm[t].v[k] = sig_v * lcg_normal(&g);
    }
}

/* An APPROACH agent (approach done from its first tick) fed sm[0 .. n-1]
 * as its estimates, reporting variances rep_r^2, rep_v^2 per axis: the
 * tick (index into sm) at which it reached STATION, -1 none. */
static int64_t settle_on(const gd_params *p, const noisy_sample *sm, int64_t n, double rep_r, double rep_v) {
  gd_role r = base_role(5);
  drv d;
  memset(&d, 0, sizeof d);
  if (gd_init(&d.g, p, &r) != 0) return -2;
  if (drv_step(&d) != 0 || d.o.mode != GD_TRANSIT) return -2;
  d.m.transit_done = 1;
  if (drv_step(&d) != 0 || d.o.mode != GD_APPROACH) return -2;
  d.m.approach_done = 1;
  for (int k = 0; k < 3; k++) {
    d.m.P_r[k] = rep_r * rep_r;
    d.m.P_v[k] = rep_v * rep_v;
  }
  for (int64_t t = 0; t < n; t++) {
    for (int k = 0; k < 3; k++) {
      d.m.r[k] = r.slot[k] + sm[t].dr[k];
      d.m.v[k] = sm[t].v[k];
    }
    if (drv_step(&d) != 0) return -3;
    if (d.o.mode == GD_STATION) return t;
  }
  return -1;
}

static int64_t noisy_settle(const gd_params *p, uint64_t seed, const double offset[3], double sig_r, double sig_v,
                            double rep_r, double rep_v, int64_t n, noisy_sample *sm) {
  noisy_samples(seed, offset, sig_r, sig_v, n, sm);
  return settle_on(p, sm, n, rep_r, rep_v);
}

/* The fixed rule (every tick within station_tol_m, station_tol_mps for
 * settle_s, counted from the first in-tolerance tick, one out restarts) on
 * recorded samples: the tick it settles, -1 none. */
static int64_t fixed_rule(const gd_params *p, const noisy_sample *sm, int64_t n) {
  const int64_t S = llround(p->settle_s * 10.0); /* 10 Hz */
  int64_t t0 = -1;
  for (int64_t t = 0; t < n; t++) {
    double dr2 = 0.0, v2 = 0.0;
    for (int k = 0; k < 3; k++) {
      dr2 += sm[t].dr[k] * sm[t].dr[k];
      v2 += sm[t].v[k] * sm[t].v[k];
    }
    if (!(sqrt(dr2) <= p->station_tol_m && sqrt(v2) <= p->station_tol_mps)) {
      t0 = -1;
      continue;
    }
    if (t0 < 0) t0 = t;
    if (t - t0 >= S) return t;
  }
  return -1;
}

static void settle_noisy(void) {
  gd_params p;
  gd_default_params(&p); /* settle 20 s = 200 ticks, 5 cm, 5 mm/s, k 3 and 6 */
  const int64_t S = 200, N = 6000;
  static noisy_sample sm[6000];
  const double at_slot[3] = {0.0, 0.0, 0.0};
  /* truly at the slot, relative-GNSS-like noise (0.07 m, 4 mm/s per axis)
   * and its honest variances: STATION after the full window, every seed */
  int worst = 0;
  for (uint64_t seed = 1; seed <= 20; seed++) {
    const int64_t st = noisy_settle(&p, seed, at_slot, 0.07, 0.004, 0.07, 0.004, N, sm);
    SD_CHECK(st == S); /* the first window: no tick is beyond 6 sigma, its mean within 3 */
    if (st > worst) worst = (int)st;
    /* the fixed rule on the very same estimates never settles */
    SD_CHECK(fixed_rule(&p, sm, N) == -1);
  }
  printf("settle noisy: at the slot, sigma 0.07 m: station after %d ticks at worst (20 seeds); the fixed "
         "5 cm rule: never in %lld ticks\n", worst, (long long)N);
  /* the same estimates without their variances (the fixed test): never */
  SD_CHECK(noisy_settle(&p, 1, at_slot, 0.07, 0.004, 0.0, 0.0, N, sm) == -1);
  /* truly 0.5 m off (> 5 cm + 3 sigma_r = 0.41 m), same noise: never */
  const double off[3] = {0.5, 0.0, 0.0};
  const double off_diag[3] = {0.3, -0.3, 0.2}; /* |.| 0.469 m */
  for (uint64_t seed = 1; seed <= 5; seed++) {
    SD_CHECK(noisy_settle(&p, seed, off, 0.07, 0.004, 0.07, 0.004, N, sm) == -1);
    SD_CHECK(noisy_settle(&p, seed, off_diag, 0.07, 0.004, 0.07, 0.004, N, sm) == -1);
  }
  /* the bands exactly, noise-free, reported sigma 0.07 m per axis (sigma_r
   * 0.07 sqrt 3): a steady offset just inside 5 cm + 3 sigma_r settles after
   * the window; just outside, every tick is inside 6 sigma but the window's
   * mean is not: never */
  const double sr = 0.07 * sqrt(3.0), band3 = 0.05 + 3.0 * sr;
  const double in3[3] = {band3 - 1e-3, 0.0, 0.0}, out3[3] = {band3 + 1e-3, 0.0, 0.0};
  SD_CHECK(noisy_settle(&p, 1, in3, 0.0, 0.0, 0.07, 0.004, N, sm) == S);
  SD_CHECK(noisy_settle(&p, 1, out3, 0.0, 0.0, 0.07, 0.004, N, sm) == -1);
  /* the velocity band the same way: |v| mean just outside 5 mm/s + 3 sigma_v */
  {
    gd_role r = base_role(5);
    drv d;
    memset(&d, 0, sizeof d);
    SD_CHECK(gd_init(&d.g, &p, &r) == 0);
    SD_CHECK(drv_step(&d) == 0);
    d.m.transit_done = 1;
    SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_APPROACH);
    d.m.approach_done = 1;
    memcpy(d.m.r, r.slot, sizeof d.m.r);
    for (int k = 0; k < 3; k++) d.m.P_v[k] = 0.004 * 0.004;
    d.m.v[1] = 0.005 + 3.0 * 0.004 * sqrt(3.0) + 1e-4;
    int settled = 0;
    for (int k = 0; k < 2000; k++) {
      SD_CHECK(drv_step(&d) == 0);
      settled |= d.o.mode == GD_STATION;
    }
    SD_CHECK(!settled);
  }
}

/* One outlier tick (beyond 6 sigma) restarts the window, one inside does
 * not; a sigma_r above station_max_sigma_m never settles. */
static void settle_outlier(void) {
  gd_params p;
  gd_default_params(&p);
  const int64_t S = 200;
  const double sig = 0.07, sr = sig * sqrt(3.0);
  for (int c = 0; c < 4; c++) {
    gd_role r = base_role(5);
    drv d;
    memset(&d, 0, sizeof d);
    SD_CHECK(gd_init(&d.g, &p, &r) == 0);
    SD_CHECK(drv_step(&d) == 0);
    d.m.transit_done = 1;
    SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_APPROACH);
    d.m.approach_done = 1;
    const double rep = c == 3 ? 0.25 / sqrt(3.0) * 1.001 : sig; /* c 3: sigma_r just over the cap */
    for (int k = 0; k < 3; k++) d.m.P_r[k] = rep * rep;
    const int64_t bad = 100;
    int64_t st = -1;
    for (int64_t t = 0; t < 1000 && st < 0; t++) {
      memcpy(d.m.r, r.slot, sizeof d.m.r);
      d.m.v[0] = 0.0;
      if (t == bad && c == 0) d.m.r[2] += 0.05 + 5.9 * sr; /* inside 6 sigma: kept */
      if (t == bad && c == 1) d.m.r[2] += 0.05 + 6.1 * sr; /* beyond: restart */
      if (t == bad && c == 2) d.m.v[0] = 0.0051;          /* no velocity variance: the fixed 5 mm/s */
      SD_CHECK(drv_step(&d) == 0);
      if (d.o.mode == GD_STATION) st = t;
    }
    const int64_t expect = c == 0 ? S : c == 3 ? -1 : bad + 1 + S;
    printf("settle outlier case %d: station at %lld (expected %lld)\n", c, (long long)st, (long long)expect);
    SD_CHECK(st == expect);
  }
}

/* With zero variances the settle tick is that of the fixed rule, tick for
 * tick, on noisy estimates that go in and out of the 5 cm / 5 mm/s ball. */
static void settle_zero_variance(void) {
  gd_params p;
  gd_default_params(&p);
  p.settle_s = 5.0; /* 50 ticks; the noise below leaves about 7 % of the ticks out of tolerance */
  static noisy_sample sm[20000];
  int n_settled = 0, n_late = 0;
  for (uint64_t seed = 1; seed <= 40; seed++) {
    const int64_t st = noisy_settle(&p, seed, (const double[3]){0.0, 0.0, 0.0}, 0.016, 0.0014, 0.0, 0.0, 20000, sm);
    SD_CHECK(st == fixed_rule(&p, sm, 20000));
    n_settled += st >= 0;
    n_late += st > 50; /* restarted at least once */
  }
  printf("settle zero variance: 40 noisy runs, %d settled (%d after restarts), each on the fixed rule's tick\n",
         n_settled, n_late);
  SD_CHECK(n_settled >= 20 && n_late >= 20);
}

/* ---- the turn rule, every combination ------------------------------------ */

static int spec_at_slot(int mode) {
  return mode == GD_STATION || mode == GD_EXTEND || mode == GD_CAPTURE || mode == GD_HOLD || mode == GD_KEEP;
}

static void turn_rule(void) {
  const gd_params p = test_params();
  static const int modes[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 99, -1};
  const int n_modes = (int)(sizeof modes / sizeof modes[0]);
  int n_cases = 0, n_turned = 0;
  for (int type = 0; type < 3; type++)
    for (int self_joined = 0; self_joined < 2; self_joined++) {
      if (type == GD_EDGE_TREE_CHILD && self_joined) continue; /* a child joins through this very dock */
      for (int valid = 0; valid < 2; valid++)
        for (int pj = 0; pj < 2; pj++)
          for (int mi = 0; mi < n_modes; mi++) {
            gd_role r = base_role(1);
            r.root = self_joined;
            r.docks[0] = mk_dock(0, 2, 1, type);
            r.n_docks = 1;
            if (!self_joined && type != GD_EDGE_TREE_CHILD) {
              /* a non-root needs a parent; this one (agent 9) is never heard of */
              r.docks[1] = mk_dock(1, 9, 0, GD_EDGE_TREE_CHILD);
              r.n_docks = 2;
            }
            drv d;
            memset(&d, 0, sizeof d);
            SD_CHECK(gd_init(&d.g, &p, &r) == 0);
            set_partner(&d.m, 0, 2, valid, modes[mi], pj);
            set_partner(&d.m, 1, 7, 1, GD_STATION, 1); /* someone else, ready: must not matter */
            /* no EXTEND before this cubesat is at its slot */
            int early = 0;
            for (int k = 0; k < 100000 && d.g.mode != GD_STATION && d.g.mode != GD_EXTEND; k++) {
              if (d.g.mode == GD_TRANSIT) d.m.transit_done = 1;
              if (d.g.mode == GD_APPROACH) {
                d.m.approach_done = 1;
                memcpy(d.m.r, r.slot, sizeof d.m.r);
              }
              SD_CHECK(drv_step(&d) == 0);
              if (d.o.mode != GD_STATION && d.o.mode != GD_EXTEND && find_action(&d.o, GD_ACT_EXTEND)) early = 1;
            }
            SD_CHECK(!early);
            /* the first step at the slot decides, and so does every later one */
            const int rule = type == GD_EDGE_TREE_CHILD    ? pj
                             : type == GD_EDGE_TREE_PARENT ? self_joined
                                                           : self_joined && pj;
            const int expect = valid && spec_at_slot(modes[mi]) && rule;
            const gd_action *a = find_action(&d.o, GD_ACT_EXTEND);
            const int turned = a != NULL && a->dock == 0;
            SD_CHECK(turned == expect);
            SD_CHECK(d.o.mode == (expect ? GD_EXTEND : GD_STATION));
            SD_CHECK(gd_joined(&d.g) == self_joined);
            if (turned) {
              SD_CHECK(a->port == 0 && a->j2_rad == 2.356 && a->x_m == 1.1 && a->T_s == 5.0);
              SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_WAIT, GD_DOCK_EXTEND));
              SD_CHECK(has_mode_event(&d.o, GD_APPROACH, GD_STATION) && has_mode_event(&d.o, GD_STATION, GD_EXTEND));
            } else {
              for (int k = 0; k < 50; k++) {
                SD_CHECK(drv_step(&d) == 0);
                SD_CHECK(d.o.n_actions == 0 && d.o.n_events == 0 && d.o.mode == GD_STATION);
              }
            }
            if (r.n_docks == 2) SD_CHECK(d.o.dock[1] == GD_DOCK_WAIT);
            n_cases++;
            n_turned += turned;
          }
    }
  printf("turn rule: %d cases, %d turned\n", n_cases, n_turned);
  SD_CHECK(n_cases == 5 * 2 * 2 * 14);
}

/* ---- capture failures and retries ---------------------------------------- */

/* A child at its slot whose parent (agent 2) is ready: its EXTEND. */
static void child_at_station(drv *d, const gd_params *p, int keep) {
  gd_role r = base_role(1);
  r.keep = keep;
  r.docks[0] = mk_dock(2, 2, 1, GD_EDGE_TREE_CHILD);
  r.n_docks = 1;
  memset(d, 0, sizeof *d);
  SD_CHECK(gd_init(&d->g, p, &r) == 0);
  set_partner(&d->m, 0, 2, 1, GD_HOLD, 1);
  SD_CHECK(drive_to_station(d) == 0);
  SD_CHECK(d->o.mode == GD_EXTEND && find_action(&d->o, GD_ACT_EXTEND) != NULL);
}

static void capture_retry(void) {
  static const int retries[3] = {0, 1, 3};
  for (int c = 0; c < 3; c++) {
    gd_params p = test_params();
    p.max_retries = retries[c];
    drv d;
    child_at_station(&d, &p, 0);
    gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
    int n_capture = 0, n_retract = 0, n_extend = 1;
    for (int attempt = 0; attempt <= retries[c]; attempt++) {
      /* deployment running; a DONE of an older action on the port is stale */
      report(&d.m, &ext, GD_TASK_RUNNING);
      for (int k = 0; k < 10; k++) {
        SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.mode == GD_EXTEND);
      }
      d.m.port_seq[2] = ext.seq - 1;
      d.m.port_task[2] = GD_TASK_DONE;
      SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_EXTEND);
      report(&d.m, &ext, GD_TASK_DONE);
      SD_CHECK(drv_step(&d) == 0);
      const gd_action *a = find_action(&d.o, GD_ACT_CAPTURE);
      SD_CHECK(a != NULL && d.o.n_actions == 1);
      if (a == NULL) return;
      SD_CHECK(a->port == 2 && a->partner == 2 && a->partner_port == 1 && a->current_A == 0.8 &&
               a->timeout_s == 20.0);
      SD_CHECK(d.o.mode == GD_CAPTURE && has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_CAPTURE));
      const gd_action cap = *a;
      n_capture++;
      /* the deployment's DONE is still reported (old seq): ignored */
      for (int k = 0; k < 20; k++) SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.mode == GD_CAPTURE);
      report(&d.m, &cap, GD_TASK_FAILED); /* the timeout */
      SD_CHECK(drv_step(&d) == 0);
      if (attempt == retries[c]) {
        SD_CHECK(d.o.n_actions == 0);
        SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_CAPTURE, GD_DOCK_FAILED));
        SD_CHECK(has_mode_event(&d.o, GD_CAPTURE, GD_FAILED) && d.o.mode == GD_FAILED);
        break;
      }
      a = find_action(&d.o, GD_ACT_RETRACT);
      SD_CHECK(a != NULL && d.o.n_actions == 1);
      if (a == NULL) return;
      SD_CHECK(a->port == 2 && a->T_s == 5.0 && a->j2_rad == 0.0 && a->x_m == 0.0);
      SD_CHECK(d.o.dock[0] == GD_DOCK_RETRACT && d.o.mode == GD_CAPTURE); /* a retry: still capturing */
      n_retract++;
      const gd_action ret = *a;
      for (int k = 0; k < 5; k++) SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0);
      report(&d.m, &ret, GD_TASK_DONE);
      SD_CHECK(drv_step(&d) == 0);
      /* folded again: WAIT, and the turn rule still holds: EXTEND at once */
      SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_RETRACT, GD_DOCK_WAIT));
      SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_WAIT, GD_DOCK_EXTEND));
      a = find_action(&d.o, GD_ACT_EXTEND);
      SD_CHECK(a != NULL && d.o.n_actions == 1 && d.o.mode == GD_EXTEND);
      if (a == NULL) return;
      ext = *a;
      n_extend++;
    }
    /* final: nothing more happens, whatever is measured */
    d.m.latched[2] = 1;
    d.m.latch_peer[2] = 2;
    d.m.latch_peer_port[2] = 1;
    for (int k = 0; k < 100; k++)
      SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_FAILED && d.o.n_actions == 0 && d.o.n_events == 0);
    printf("max_retries %d: %d deployments, %d captures, %d retractions, then failed\n", retries[c], n_extend,
           n_capture, n_retract);
    SD_CHECK(n_capture == retries[c] + 1 && n_retract == retries[c] && n_extend == retries[c] + 1);
  }
}

/* ---- the capture gate ----------------------------------------------------- */

static int has_gate_event(const gd_out *o, int dock, int from, int to) {
  for (int i = 0; i < o->n_events; i++)
    if (o->events[i].kind == GD_EV_GATE && o->events[i].dock == dock && o->events[i].from == from &&
        o->events[i].to == to)
      return 1;
  return 0;
}

/* The relative estimate of partner entry 0: sigma norms sr [m], sv [m/s]
 * spread evenly over the axes; none < 0: no relative estimate. */
static void set_rel(gd_meas *m, double sr, double sv) {
  gd_partner *pa = &m->partners[0];
  pa->rel_none = sr < 0.0;
  for (int k = 0; k < 3; k++) {
    pa->rel_sigma_r_m[k] = sr < 0.0 ? 0.0 : sr / sqrt(3.0);
    pa->rel_sigma_v_mps[k] = sv < 0.0 ? 0.0 : sv / sqrt(3.0);
  }
}

/* A deployed dock waits in EXTEND, boom held, while 3 sigma of the relative
 * estimate exceeds half the envelope (7.5 mm, 2.5 cm/s), and captures once
 * it does not. */
static void capture_gate(void) {
  const gd_params p = test_params();
  /* sigma_r, sigma_v of the wait, and what opens it */
  static const double wait_r[4] = {0.02, 0.002, -1.0, 0.0025 + 1e-6};
  static const double wait_v[4] = {0.0, 0.0085, -1.0, 0.0};
  for (int c = 0; c < 4; c++) {
    drv d;
    child_at_station(&d, &p, 0);
    const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
    set_rel(&d.m, wait_r[c], wait_v[c]);
    report(&d.m, &ext, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0);
    SD_CHECK(d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_EXTEND && d.o.mode == GD_EXTEND);
    SD_CHECK(d.o.n_events == 1 && has_gate_event(&d.o, 0, GD_GATE_OPEN, GD_GATE_CLOSED));
    const double ks_r = d.o.n_events ? d.o.events[0].k_sigma_r_m : 0.0;
    SD_CHECK(c == 2 ? ks_r == -1.0 : fabs(ks_r - 3.0 * wait_r[c]) < 1e-12);
    /* waiting: no action, no event, for less than the capture timeout (20 s) */
    int quiet = 1;
    for (int k = 0; k < 150; k++)
      if (drv_step(&d) != 0 || d.o.n_actions || d.o.n_events || d.o.dock[0] != GD_DOCK_EXTEND ||
          d.o.mode != GD_EXTEND)
        quiet = 0;
    SD_CHECK(quiet);
    /* 2 mm, 2 mm/s: 3 sigma 6 mm <= 7.5 mm, 6 mm/s <= 25 mm/s: open */
    set_rel(&d.m, 0.002, 0.002);
    SD_CHECK(drv_step(&d) == 0);
    const gd_action *a = find_action(&d.o, GD_ACT_CAPTURE);
    SD_CHECK(a != NULL && d.o.n_actions == 1 && d.o.dock[0] == GD_DOCK_CAPTURE && d.o.mode == GD_CAPTURE);
    SD_CHECK(d.o.n_events >= 2 && d.o.events[0].kind == GD_EV_GATE && d.o.events[0].to == GD_GATE_OPEN &&
             has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_CAPTURE));
  }
  /* open on the first look (sigma_r just inside the bound, truth's zeros):
   * capture at once, no gate event */
  static const double open_r[2] = {0.0024, 0.0};
  for (int c = 0; c < 2; c++) {
    drv d;
    child_at_station(&d, &p, 0);
    const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
    set_rel(&d.m, open_r[c], 0.0);
    report(&d.m, &ext, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0);
    SD_CHECK(find_action(&d.o, GD_ACT_CAPTURE) != NULL && d.o.dock[0] == GD_DOCK_CAPTURE);
    SD_CHECK(d.o.n_events == 2 && !has_gate_event(&d.o, 0, GD_GATE_CLOSED, GD_GATE_OPEN));
  }
  /* the partner's port latched already: capture whatever the gate */
  {
    drv d;
    child_at_station(&d, &p, 0);
    set_rel(&d.m, -1.0, -1.0);
    d.m.latched[2] = 1;
    d.m.latch_peer[2] = 2;
    d.m.latch_peer_port[2] = 1;
    SD_CHECK(drv_step(&d) == 0 && find_action(&d.o, GD_ACT_CAPTURE) != NULL);
  }
  printf("capture gate: held at 2 cm, 8.5 mm/s, none and 2.5 mm; open at 2 mm\n");
}

/* The gate judges the tips, not the buses: with an exact bus-to-bus
 * estimate, each tip's arm L turned by an attitude known to sigma adds
 * L sigma to the tips' relative position (own port 2, partner's port 1),
 * and the two attitudes' sigmas make the misalignment's, held to half the
 * 20 deg.  Closed: own arm 5 m at 1 mrad (3 x 5 mm = 15 mm > 7.5 mm); the
 * partner's 5 m at 1 mrad; no arms but 0.1 rad (3 x 0.1 rad = 17 deg > 10),
 * the own attitude's, or the partner's alone;
 * open: both arms at 0.2 mrad (3 sqrt(2) 1 mm = 4.2 mm); no arms, both
 * attitudes at sigma 8 deg / (3 sqrt 2): 3 sigma of the misalignment 8 deg,
 * within half the default envelope's 20 deg. */
static void capture_gate_tips(void) {
  const gd_params p = test_params();
  SD_CHECK(p.capture_env_rad == 20.0 * M_PI / 180.0 && p.capture_k_sigma == 3.0 && p.capture_margin == 0.5);
  const double s8 = 8.0 * M_PI / 180.0 / (3.0 * sqrt(2.0));
  for (int c = 0; c < 6; c++) {
    drv d;
    child_at_station(&d, &p, 0);
    const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
    set_rel(&d.m, 0.0, 0.0);
    gd_partner *pa = &d.m.partners[0];
    const double arm_o = c == 0 || c == 3 ? 5.0 : 0.0, arm_p = c == 1 || c == 3 ? 5.0 : 0.0;
    const double sig_o = c == 0 ? 1e-3 : c == 2 ? 0.1 : c == 3 ? 2e-4 : c == 5 ? s8 : 0.0;
    const double sig_p = c == 1 ? 1e-3 : c == 3 ? 2e-4 : c == 4 ? 0.1 : c == 5 ? s8 : 0.0;
    d.m.tip_arm_m[2] = arm_o;
    d.m.tip_arm_m[0] = 9.0; /* another port's arm: not this dock's */
    d.m.att_var_rad2 = sig_o * sig_o;
    pa->tip_arm_m[1] = arm_p;
    pa->tip_arm_m[2] = 9.0;
    pa->att_var_rad2 = sig_p * sig_p;
    report(&d.m, &ext, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0);
    const int open = find_action(&d.o, GD_ACT_CAPTURE) != NULL;
    SD_CHECK(open == (c == 3 || c == 5));
    if (c < 2) {
      SD_CHECK(has_gate_event(&d.o, 0, GD_GATE_OPEN, GD_GATE_CLOSED));
      SD_CHECK_NEAR(d.o.events[0].k_sigma_r_m, 3.0 * 5.0 * 1e-3, 1e-12);
    }
  }
  gd_state g;
  gd_params q = p;
  q.capture_env_rad = 0.0;
  gd_role r = base_role(3);
  SD_CHECK(gd_init(&g, &q, &r) == GD_EPARAMS);
  drv d;
  child_at_station(&d, &p, 0);
  d.m.att_var_rad2 = -1e-6;
  SD_CHECK(drv_step(&d) == GD_EMEAS);
}

/* A wait of capture_timeout_s at a closed gate is a failed capture: the
 * retry path (retract, wait, extend again), then FAILED beyond max_retries. */
static void capture_gate_timeout(void) {
  gd_params p = test_params();
  p.max_retries = 1;
  drv d;
  child_at_station(&d, &p, 0);
  gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
  set_rel(&d.m, 0.02, 0.0);
  const int64_t T = 200; /* capture_timeout_s 20 s */
  for (int attempt = 0; attempt < 2; attempt++) {
    report(&d.m, &ext, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0 && has_gate_event(&d.o, 0, GD_GATE_OPEN, GD_GATE_CLOSED));
    const int64_t t0 = d.tick - 1;
    int64_t t_out = -1;
    for (int k = 0; k < 1000 && t_out < 0; k++) {
      SD_CHECK(drv_step(&d) == 0);
      if (d.o.dock[0] != GD_DOCK_EXTEND) t_out = d.tick - 1;
    }
    printf("gate timeout, attempt %d: closed at tick %lld, timed out at %lld (expected %lld)\n", attempt,
           (long long)t0, (long long)t_out, (long long)(t0 + T));
    SD_CHECK(t_out == t0 + T);
    SD_CHECK(has_gate_event(&d.o, 0, GD_GATE_CLOSED, GD_GATE_TIMEOUT));
    if (attempt == 1) {
      SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_FAILED) && d.o.mode == GD_FAILED &&
               d.o.n_actions == 0);
      break;
    }
    const gd_action *a = find_action(&d.o, GD_ACT_RETRACT);
    SD_CHECK(a != NULL && d.o.n_actions == 1 && has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_RETRACT));
    SD_CHECK(d.o.mode == GD_CAPTURE); /* a retry */
    if (a == NULL) return;
    report(&d.m, a, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0 && has_dock_event(&d.o, 0, GD_DOCK_RETRACT, GD_DOCK_WAIT) &&
             has_dock_event(&d.o, 0, GD_DOCK_WAIT, GD_DOCK_EXTEND));
    a = find_action(&d.o, GD_ACT_EXTEND);
    SD_CHECK(a != NULL);
    if (a == NULL) return;
    ext = *a;
    /* a new wait counts from its own start, not the first one's */
    for (int k = 0; k < 30; k++) SD_CHECK(drv_step(&d) == 0 && d.o.n_events == 0);
  }
  /* an undock during the wait retracts for good, no gate event */
  gd_role r = base_role(1);
  r.docks[0] = mk_dock(2, 2, 1, GD_EDGE_TREE_CHILD);
  r.n_docks = 1;
  r.undock_ns = ns_of(100.0);
  memset(&d, 0, sizeof d);
  SD_CHECK(gd_init(&d.g, &p, &r) == 0);
  set_partner(&d.m, 0, 2, 1, GD_HOLD, 1);
  SD_CHECK(drive_to_station(&d) == 0);
  ext = *find_action(&d.o, GD_ACT_EXTEND);
  set_rel(&d.m, 0.02, 0.0);
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0 && has_gate_event(&d.o, 0, GD_GATE_OPEN, GD_GATE_CLOSED));
  SD_CHECK(d.tick < 1000 - T);
  d.tick = 1000;
  SD_CHECK(drv_step(&d) == 0 && has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_RETRACT));
  SD_CHECK(find_action(&d.o, GD_ACT_RETRACT) != NULL && d.o.n_events == 2 && d.o.mode == GD_UNDOCK);
}

static void deploy_failed(void) {
  const gd_params p = test_params();
  drv d;
  child_at_station(&d, &p, 0);
  const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
  report(&d.m, &ext, GD_TASK_FAILED);
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_FAILED && d.o.mode == GD_FAILED);
  SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_FAILED) && has_mode_event(&d.o, GD_EXTEND, GD_FAILED));
}

/* Into HOLD: deployment done, capture, latched to (peer, peer_port). */
static gd_action extend_capture(drv *d, int32_t peer, int peer_port) {
  const gd_action ext = *find_action(&d->o, GD_ACT_EXTEND);
  report(&d->m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(d) == 0);
  const gd_action cap = *find_action(&d->o, GD_ACT_CAPTURE);
  report(&d->m, &cap, GD_TASK_RUNNING);
  SD_CHECK(drv_step(d) == 0 && d->o.dock[0] == GD_DOCK_CAPTURE);
  d->m.latched[2] = 1;
  d->m.latch_peer[2] = peer;
  d->m.latch_peer_port[2] = peer_port;
  report(&d->m, &cap, GD_TASK_DONE);
  SD_CHECK(drv_step(d) == 0);
  return cap;
}

static void breakaway(void) {
  const gd_params p = test_params(); /* max_retries 1 */
  drv d;
  child_at_station(&d, &p, 1);
  SD_CHECK(!gd_joined(&d.g));
  extend_capture(&d, 2, 1);
  SD_CHECK(d.o.dock[0] == GD_DOCK_HOLD && has_dock_event(&d.o, 0, GD_DOCK_CAPTURE, GD_DOCK_HOLD));
  SD_CHECK(d.o.joined == 1 && gd_joined(&d.g) == 1);
  /* latched, the parent joined, but the structure not known complete: HOLD */
  SD_CHECK(d.o.mode == GD_HOLD);
  d.m.structure_complete = 1;
  SD_CHECK(drv_step(&d) == 0 && has_mode_event(&d.o, GD_HOLD, GD_KEEP));
  SD_CHECK(d.o.mode == GD_KEEP); /* keep, latched, the parent joined, the structure complete */
  /* the parent stops broadcasting (or is not joined): HOLD, then KEEP again */
  d.m.partners[0].valid = 0;
  SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_HOLD && has_mode_event(&d.o, GD_KEEP, GD_HOLD));
  d.m.partners[0].valid = 1;
  d.m.partners[0].joined = 0;
  SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_HOLD && d.o.n_events == 0);
  d.m.partners[0].joined = 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.mode == GD_KEEP && d.o.n_actions == 0);
  /* breakaway: the latch is lost without a release -> capture again */
  d.m.latched[2] = 0;
  d.m.latch_peer[2] = 0;
  d.m.latch_peer_port[2] = -1;
  SD_CHECK(drv_step(&d) == 0);
  const gd_action *a = find_action(&d.o, GD_ACT_CAPTURE);
  SD_CHECK(a != NULL && d.o.n_actions == 1);
  if (a == NULL) return;
  SD_CHECK(a->port == 2 && a->partner == 2 && a->partner_port == 1 && a->timeout_s == 20.0);
  SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_HOLD, GD_DOCK_CAPTURE) && d.o.mode == GD_CAPTURE);
  SD_CHECK(has_mode_event(&d.o, GD_KEEP, GD_CAPTURE));
  SD_CHECK(d.o.joined == 0);
  const gd_action cap = *a;
  report(&d.m, &cap, GD_TASK_RUNNING);
  SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0);
  d.m.latched[2] = 1;
  d.m.latch_peer[2] = 2;
  d.m.latch_peer_port[2] = 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_HOLD && d.o.joined == 1 && d.o.mode == GD_KEEP);
  /* the second breakaway exhausts max_retries = 1: FAILED */
  d.m.latched[2] = 0;
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_FAILED && d.o.mode == GD_FAILED && d.o.joined == 0);
  printf("breakaway: recaptured once, failed at the second\n");
}

/* ---- port failover -------------------------------------------------------- */

static int has_failover_event(const gd_out *o, int from, int to) {
  for (int i = 0; i < o->n_events; i++)
    if (o->events[i].kind == GD_EV_FAILOVER && o->events[i].from == from && o->events[i].to == to) return 1;
  return 0;
}

/* A child on port 2 (partner 2's port 1) at its slot, in EXTEND; alt: the
 * role has the joints from port 3 (the agent's failover_joints). */
static void failover_station(drv *d, const gd_params *p, int alt) {
  gd_role r = base_role(1);
  r.docks[0] = mk_dock(2, 2, 1, GD_EDGE_TREE_CHILD);
  if (alt) {
    r.docks[0].alt_j2_rad = 2.2;
    r.docks[0].alt_x_m = 1.2;
  }
  r.n_docks = 1;
  memset(d, 0, sizeof *d);
  SD_CHECK(gd_init(&d->g, p, &r) == 0);
  set_partner(&d->m, 0, 2, 1, GD_HOLD, 1);
  SD_CHECK(drive_to_station(d) == 0);
  SD_CHECK(d->o.mode == GD_EXTEND && find_action(&d->o, GD_ACT_EXTEND) != NULL);
}

/* Deployed, capturing on port 2, the capture finds no attraction: the
 * retraction, and the check PENDING until the boom is folded.  Returns the
 * retraction. */
static gd_action no_attraction_retract(drv *d) {
  const gd_action ext = *find_action(&d->o, GD_ACT_EXTEND);
  report(&d->m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(d) == 0);
  const gd_action cap = *find_action(&d->o, GD_ACT_CAPTURE);
  report(&d->m, &cap, GD_TASK_RUNNING);
  SD_CHECK(drv_step(d) == 0 && d->o.dock[0] == GD_DOCK_CAPTURE);
  d->m.no_attraction[2] = 1;
  SD_CHECK(drv_step(d) == 0 && d->o.dock[0] == GD_DOCK_RETRACT);
  d->m.no_attraction[2] = 0;
  d->m.port_check[2] = GD_CHECK_PENDING;
  const gd_action *a = find_action(&d->o, GD_ACT_RETRACT);
  SD_CHECK(a != NULL && a->port == 2);
  const gd_action ret = *a;
  /* folded, the check still running: the dock waits in RETRACT */
  report(&d->m, &ret, GD_TASK_DONE);
  for (int k = 0; k < 5; k++) SD_CHECK(drv_step(d) == 0 && d->o.n_actions == 0 && d->o.dock[0] == GD_DOCK_RETRACT);
  return ret;
}

/* The port's check fails: the retry moves to port 3 with the role's alt
 * joints, the failure not counted (max_retries 0 still retries), the status
 * says port 2 failed; the latch of port 3 to the partner's port 1 holds. */
static void port_failover(void) {
  gd_params p = test_params();
  p.max_retries = 0;
  drv d;
  failover_station(&d, &p, 1);
  no_attraction_retract(&d);
  d.m.port_check[2] = GD_CHECK_FAILED;
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(has_failover_event(&d.o, 2, 3));
  SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_WAIT, GD_DOCK_EXTEND));
  const gd_action *a = find_action(&d.o, GD_ACT_EXTEND);
  SD_CHECK(a != NULL && a->port == 3 && a->j2_rad == 2.2 && a->x_m == 1.2);
  SD_CHECK(d.o.dock_port[0] == 3 && d.o.failed_port_mask == 1 << 2 && d.o.lost_edge_mask == 0);
  char buf[160];
  for (int i = 0; i < d.o.n_events; i++)
    if (d.o.events[i].kind == GD_EV_FAILOVER) {
      gd_event_text(&d.o.events[i], buf, sizeof buf);
      printf("event text: \"%s\"\n", buf);
      SD_CHECK(strstr(buf, "port 2 failed, the capture retried on port 3") != NULL);
    }
  if (a == NULL) return;
  const gd_action ext = *a;
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0);
  a = find_action(&d.o, GD_ACT_CAPTURE);
  SD_CHECK(a != NULL && a->port == 3 && a->partner == 2 && a->partner_port == 1);
  if (a == NULL) return;
  const gd_action cap = *a;
  report(&d.m, &cap, GD_TASK_RUNNING);
  d.m.latched[3] = 1;
  d.m.latch_peer[3] = 2;
  d.m.latch_peer_port[3] = 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_HOLD && d.o.joined == 1);
  SD_CHECK(d.o.failed_port_mask == 1 << 2);
}

/* No other port of the face (no alt joints): the edge cannot be made, the
 * dock LOST (final), the status's lost_edge_mask says so. */
static void port_failover_lost(void) {
  const gd_params p = test_params();
  drv d;
  failover_station(&d, &p, 0);
  no_attraction_retract(&d);
  d.m.port_check[2] = GD_CHECK_FAILED;
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(has_failover_event(&d.o, 2, -1) && d.o.dock[0] == GD_DOCK_LOST);
  SD_CHECK(d.o.lost_edge_mask == 1 << 2 && d.o.failed_port_mask == 1 << 2 && d.o.n_actions == 0);
  for (int k = 0; k < 20; k++) SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_LOST);
}

/* The own port checks OK and the partner's broadcast says its port 1
 * failed: the retry captures its port 0, not counted against max_retries
 * (0); a partner that says the edge cannot be made: LOST here too. */
static void port_failover_partner(void) {
  gd_params p = test_params();
  p.max_retries = 0;
  drv d;
  failover_station(&d, &p, 1);
  no_attraction_retract(&d);
  d.m.partners[0].failed_port_mask = 1 << 1;
  d.m.port_check[2] = GD_CHECK_OK;
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.mode != GD_FAILED && has_dock_event(&d.o, 0, GD_DOCK_RETRACT, GD_DOCK_WAIT));
  const gd_action *a = find_action(&d.o, GD_ACT_EXTEND);
  SD_CHECK(a != NULL && a->port == 2 && a->j2_rad == 2.356); /* its own port, its own joints */
  if (a == NULL) return;
  const gd_action ext = *a;
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0);
  a = find_action(&d.o, GD_ACT_CAPTURE);
  SD_CHECK(a != NULL && a->port == 2 && a->partner_port == 0);
  if (a == NULL) return;
  const gd_action cap = *a;
  report(&d.m, &cap, GD_TASK_RUNNING);
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_CAPTURE);
  /* the partner gives the edge up (its port 1 and no other): retract, LOST */
  d.m.partners[0].lost_edge_mask = 1 << 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_RETRACT);
  a = find_action(&d.o, GD_ACT_RETRACT);
  SD_CHECK(a != NULL);
  if (a == NULL) return;
  const gd_action ret = *a;
  report(&d.m, &ret, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_LOST && d.o.lost_edge_mask == 1 << 2);
}

/* The tips meet before the deployment is over: capture at once (the task
 * is done as soon as it starts, latched), then HOLD. */
static void early_latch(void) {
  const gd_params p = test_params();
  drv d;
  child_at_station(&d, &p, 0);
  const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
  report(&d.m, &ext, GD_TASK_RUNNING);
  SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0);
  d.m.latched[2] = 1;
  d.m.latch_peer[2] = 2;
  d.m.latch_peer_port[2] = 1;
  SD_CHECK(drv_step(&d) == 0);
  const gd_action *a = find_action(&d.o, GD_ACT_CAPTURE);
  SD_CHECK(a != NULL && d.o.n_actions == 1 && d.o.dock[0] == GD_DOCK_CAPTURE);
  SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_EXTEND, GD_DOCK_CAPTURE));
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.dock[0] == GD_DOCK_HOLD && d.o.mode == GD_HOLD && d.o.joined == 1 && d.o.n_actions == 0);
}

/* The capture task reports DONE (it saw the latch) but by this step the
 * latch is gone again: a breakaway guid never saw as HOLD -- capture again,
 * counted as a failure. */
static void capture_done_unlatched(void) {
  const gd_params p = test_params(); /* max_retries 1 */
  drv d;
  child_at_station(&d, &p, 0);
  const gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0);
  const gd_action cap = *find_action(&d.o, GD_ACT_CAPTURE);
  report(&d.m, &cap, GD_TASK_DONE); /* not latched */
  SD_CHECK(drv_step(&d) == 0);
  const gd_action *a = find_action(&d.o, GD_ACT_CAPTURE);
  SD_CHECK(a != NULL && d.o.n_actions == 1 && a->seq == cap.seq + 1);
  SD_CHECK(d.o.dock[0] == GD_DOCK_CAPTURE && d.o.n_events == 0); /* no state change, no event */
  if (a == NULL) return;
  report(&d.m, a, GD_TASK_DONE); /* and again: the retries are exhausted */
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_FAILED && d.o.mode == GD_FAILED);
}

/* joined: the root, or latched to the parent -- a latch to a child does not
 * make a cubesat part of the structure. */
static void joined_rule(void) {
  const gd_params p = test_params();
  gd_role r = base_role(1);
  r.docks[0] = mk_dock(0, 3, 1, GD_EDGE_TREE_PARENT); /* my child 3 */
  r.docks[1] = mk_dock(2, 2, 1, GD_EDGE_TREE_CHILD);  /* my parent 2 */
  r.n_docks = 2;
  drv d;
  memset(&d, 0, sizeof d);
  SD_CHECK(gd_init(&d.g, &p, &r) == 0);
  set_partner(&d.m, 0, 2, 1, GD_HOLD, 1);
  set_partner(&d.m, 1, 3, 1, GD_STATION, 0);
  SD_CHECK(drive_to_station(&d) == 0);
  /* only the dock to the parent turns: I am not joined yet */
  SD_CHECK(d.o.dock[1] == GD_DOCK_EXTEND && d.o.dock[0] == GD_DOCK_WAIT && d.o.joined == 0);
  gd_action ext = *find_action(&d.o, GD_ACT_EXTEND);
  SD_CHECK(ext.dock == 1);
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0);
  const gd_action cap = *find_action(&d.o, GD_ACT_CAPTURE);
  report(&d.m, &cap, GD_TASK_RUNNING);
  d.m.latched[2] = 1;
  d.m.latch_peer[2] = 2;
  d.m.latch_peer_port[2] = 1;
  SD_CHECK(drv_step(&d) == 0);
  /* latched to the parent: joined, and in the same step the child's turn */
  SD_CHECK(d.o.dock[1] == GD_DOCK_HOLD && d.o.joined == 1 && d.o.dock[0] == GD_DOCK_EXTEND);
  ext = *find_action(&d.o, GD_ACT_EXTEND);
  SD_CHECK(ext.dock == 0 && ext.port == 0);
  report(&d.m, &ext, GD_TASK_DONE);
  SD_CHECK(drv_step(&d) == 0);
  const gd_action cap0 = *find_action(&d.o, GD_ACT_CAPTURE);
  report(&d.m, &cap0, GD_TASK_RUNNING);
  d.m.latched[0] = 1;
  d.m.latch_peer[0] = 3;
  d.m.latch_peer_port[0] = 1;
  SD_CHECK(drv_step(&d) == 0 && d.o.dock[0] == GD_DOCK_HOLD && d.o.mode == GD_HOLD && d.o.joined == 1);
  /* the parent latch breaks: no longer joined, though the child still holds */
  d.m.latched[2] = 0;
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.dock[1] == GD_DOCK_CAPTURE && d.o.dock[0] == GD_DOCK_HOLD && d.o.joined == 0);
  SD_CHECK(find_action(&d.o, GD_ACT_CAPTURE) != NULL && d.o.mode == GD_CAPTURE);
}

static void wrong_peer(void) {
  /* latched to another cubesat (3), and to the right one at the wrong port */
  static const int32_t peers[2] = {3, 2};
  static const int ports[2] = {1, 0};
  for (int c = 0; c < 2; c++) {
    gd_params p = test_params();
    p.max_retries = 1;
    drv d;
    child_at_station(&d, &p, 0);
    extend_capture(&d, peers[c], ports[c]);
    /* treated as a failed capture: it first releases the wrong latch */
    const gd_action *a = find_action(&d.o, GD_ACT_RELEASE);
    SD_CHECK(a != NULL && d.o.n_actions == 1);
    if (a == NULL) return;
    SD_CHECK(a->port == 2 && a->timeout_s == 20.0);
    SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_CAPTURE, GD_DOCK_RELEASE) && d.o.mode == GD_CAPTURE);
    SD_CHECK(d.o.joined == 0 && d.o.dock[0] == GD_DOCK_RELEASE);
    const gd_action rel = *a;
    report(&d.m, &rel, GD_TASK_RUNNING);
    SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_RELEASE);
    d.m.latched[2] = 0;
    d.m.latch_peer[2] = 0;
    d.m.latch_peer_port[2] = -1;
    report(&d.m, &rel, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0);
    a = find_action(&d.o, GD_ACT_RETRACT);
    SD_CHECK(a != NULL && has_dock_event(&d.o, 0, GD_DOCK_RELEASE, GD_DOCK_RETRACT) && d.o.mode == GD_CAPTURE);
    if (a == NULL) return;
    report(&d.m, a, GD_TASK_DONE);
    SD_CHECK(drv_step(&d) == 0);
    SD_CHECK(has_dock_event(&d.o, 0, GD_DOCK_RETRACT, GD_DOCK_WAIT) && find_action(&d.o, GD_ACT_EXTEND) != NULL);
    /* the second wrong latch: retries exhausted */
    extend_capture(&d, peers[c], ports[c]);
    SD_CHECK(d.o.n_actions == 0 && d.o.dock[0] == GD_DOCK_FAILED && d.o.mode == GD_FAILED);
  }
  printf("wrong peer / wrong port: released, retracted, retried, failed\n");
}

/* ---- the scripted world: several guids in lockstep ----------------------- */

typedef struct sim_port {
  int kind;           /* gd_action_kind of the newest action, 0 none */
  uint32_t seq;
  int status;         /* gd_task_status */
  int64_t t0_ns, end_ns;
  int latched;
  int32_t peer;
  int peer_port;
} sim_port;

typedef struct sim_agent {
  gd_role role;
  gd_state g;
  gd_out out;
  int has_out;
  double r[3], v[3];
  double goal[3], from[3];
  int64_t transit_end_ns, approach_t0_ns, approach_end_ns;
  int transit_done, approach_done;
  sim_port port[GD_MAX_PORTS];
  int edge_of_dock[GD_MAX_DOCKS];
} sim_agent;

typedef struct sim_edge {
  int a, pa, b, pb; /* agent index and port of each end */
  int parent;       /* agent index of the parent end, -1 closing */
  int latched;
  int64_t latched_ns, extend_ns[2]; /* first latch; first EXTEND at a, b (-1) */
} sim_edge;

typedef struct sim {
  int n, ne, root;
  sim_agent ag[MAXA];
  sim_edge e[MAXE];
  gd_meas m[MAXA];
  gd_params p;
  int64_t tick, t_ns;
  int latch_delay, unlatch_delay; /* [ticks] */
} sim;

static int64_t max64(int64_t a, int64_t b) { return a > b ? a : b; }

static void sim_world(sim *S) {
  const int64_t t = S->t_ns;
  for (int k = 0; k < S->n; k++) {
    sim_agent *A = &S->ag[k];
    if (A->transit_end_ns >= 0 && !A->transit_done && t >= A->transit_end_ns) {
      A->transit_done = 1;
      memcpy(A->r, A->goal, sizeof A->r);
    }
    if (A->approach_end_ns >= 0) {
      if (t >= A->approach_end_ns) {
        A->approach_done = 1;
        memcpy(A->r, A->role.slot, sizeof A->r);
        memset(A->v, 0, sizeof A->v);
      } else {
        const double T = (double)(A->approach_end_ns - A->approach_t0_ns);
        const double f = (double)(t - A->approach_t0_ns) / T;
        for (int i = 0; i < 3; i++) {
          A->r[i] = A->from[i] + f * (A->role.slot[i] - A->from[i]);
          A->v[i] = (A->role.slot[i] - A->from[i]) / (T * 1e-9);
        }
      }
    }
    for (int p = 0; p < GD_MAX_PORTS; p++) {
      sim_port *P = &A->port[p];
      if ((P->kind == GD_ACT_EXTEND || P->kind == GD_ACT_RETRACT) && P->status == GD_TASK_RUNNING &&
          t >= P->end_ns)
        P->status = GD_TASK_DONE;
    }
  }
  for (int j = 0; j < S->ne; j++) {
    sim_edge *E = &S->e[j];
    sim_port *A = &S->ag[E->a].port[E->pa], *B = &S->ag[E->b].port[E->pb];
    if (!E->latched) {
      const int ca = A->kind == GD_ACT_CAPTURE && A->status == GD_TASK_RUNNING;
      const int cb = B->kind == GD_ACT_CAPTURE && B->status == GD_TASK_RUNNING;
      if (ca && cb && t >= max64(A->t0_ns, B->t0_ns) + S->latch_delay * TICK_NS) {
        E->latched = 1;
        if (E->latched_ns < 0) E->latched_ns = t;
        A->latched = B->latched = 1;
        A->peer = S->ag[E->b].role.id;
        A->peer_port = E->pb;
        B->peer = S->ag[E->a].role.id;
        B->peer_port = E->pa;
        A->status = B->status = GD_TASK_DONE;
      }
    } else {
      const int ra = A->kind == GD_ACT_RELEASE && A->status == GD_TASK_RUNNING;
      const int rb = B->kind == GD_ACT_RELEASE && B->status == GD_TASK_RUNNING;
      int64_t t_rel = INT64_MAX;
      if (ra) t_rel = A->t0_ns;
      if (rb && B->t0_ns < t_rel) t_rel = B->t0_ns;
      if ((ra || rb) && t >= t_rel + S->unlatch_delay * TICK_NS) {
        E->latched = 0;
        A->latched = B->latched = 0;
        A->peer = B->peer = 0;
        A->peer_port = B->peer_port = -1;
        if (ra) A->status = GD_TASK_DONE;
        if (rb) B->status = GD_TASK_DONE;
      }
    }
  }
  for (int k = 0; k < S->n; k++)
    for (int p = 0; p < GD_MAX_PORTS; p++) {
      sim_port *P = &S->ag[k].port[p];
      if ((P->kind == GD_ACT_CAPTURE || P->kind == GD_ACT_RELEASE) && P->status == GD_TASK_RUNNING &&
          t >= P->end_ns)
        P->status = GD_TASK_FAILED;
    }
}

static void sim_meas(const sim *S, int k, gd_meas *m) {
  const sim_agent *A = &S->ag[k];
  memset(m, 0, sizeof *m);
  m->t_ns = S->t_ns;
  memcpy(m->r, A->r, sizeof m->r);
  memcpy(m->v, A->v, sizeof m->v);
  m->transit_done = A->transit_done;
  m->approach_done = A->approach_done;
  for (int p = 0; p < GD_MAX_PORTS; p++) {
    m->latched[p] = A->port[p].latched;
    m->latch_peer[p] = A->port[p].peer;
    m->latch_peer_port[p] = A->port[p].peer_port;
    m->port_task[p] = A->port[p].status;
    m->port_seq[p] = A->port[p].seq;
  }
  m->structure_complete = S->ne > 0;
  for (int i = 0; i < S->ne; i++) m->structure_complete &= S->e[i].latched != 0;
  for (int j = 0; j < S->n; j++) {
    if (j == k) continue;
    gd_partner *pa = &m->partners[m->n_partners++];
    pa->id = S->ag[j].role.id;
    pa->valid = S->ag[j].has_out;
    pa->mode = S->ag[j].out.mode;
    pa->joined = S->ag[j].out.joined;
  }
}

static void sim_apply(sim *S, int k) {
  sim_agent *A = &S->ag[k];
  const int64_t t = S->t_ns;
  for (int i = 0; i < A->out.n_actions; i++) {
    const gd_action *a = &A->out.actions[i];
    if (a->kind == GD_ACT_TRANSIT) {
      memcpy(A->goal, a->pose, sizeof A->goal);
      A->transit_end_ns = t + ns_of(a->T_s);
    } else if (a->kind == GD_ACT_APPROACH) {
      memcpy(A->from, A->r, sizeof A->from);
      A->approach_t0_ns = t;
      A->approach_end_ns = t + ns_of(a->T_s);
    } else {
      sim_port *P = &A->port[a->port];
      P->kind = a->kind;
      P->seq = a->seq;
      P->status = GD_TASK_RUNNING;
      P->t0_ns = t;
      P->end_ns = t + ns_of(a->kind == GD_ACT_CAPTURE || a->kind == GD_ACT_RELEASE ? a->timeout_s : a->T_s);
      if (a->kind == GD_ACT_EXTEND) {
        sim_edge *E = &S->e[A->edge_of_dock[a->dock]];
        const int end = E->a == k ? 0 : 1;
        if (E->extend_ns[end] < 0) E->extend_ns[end] = t;
      }
    }
  }
}

/* Structure membership (truth): connected to the root through latched edges. */
static void sim_structure(const sim *S, int in[MAXA]) {
  for (int k = 0; k < S->n; k++) in[k] = k == S->root;
  for (int pass = 0; pass < S->n; pass++)
    for (int j = 0; j < S->ne; j++)
      if (S->e[j].latched && (in[S->e[j].a] || in[S->e[j].b])) in[S->e[j].a] = in[S->e[j].b] = 1;
}

static int sim_add_edge(sim *S, int a, int pa, int b, int pb, int parent) {
  sim_edge *E = &S->e[S->ne];
  E->a = a;
  E->pa = pa;
  E->b = b;
  E->pb = pb;
  E->parent = parent;
  E->latched = 0;
  E->latched_ns = -1;
  E->extend_ns[0] = E->extend_ns[1] = -1;
  return S->ne++;
}

/* Docks from the edges, then init every guid. */
static int sim_init(sim *S) {
  for (int k = 0; k < S->n; k++) {
    sim_agent *A = &S->ag[k];
    A->role.n_docks = 0;
    for (int j = 0; j < S->ne; j++) {
      const sim_edge *E = &S->e[j];
      if (E->a != k && E->b != k) continue;
      const int me_a = E->a == k;
      const int other = me_a ? E->b : E->a;
      const int type = E->parent < 0 ? GD_EDGE_CLOSING : E->parent == k ? GD_EDGE_TREE_PARENT : GD_EDGE_TREE_CHILD;
      gd_dock d = mk_dock(me_a ? E->pa : E->pb, S->ag[other].role.id, me_a ? E->pb : E->pa, type);
      d.deploy_s = 3.0 + (double)j; /* both ends of an edge alike; edges differ */
      A->edge_of_dock[A->role.n_docks] = j;
      A->role.docks[A->role.n_docks++] = d;
    }
    A->role.root = k == S->root;
    A->transit_end_ns = A->approach_t0_ns = A->approach_end_ns = -1;
    A->has_out = 0;
    for (int p = 0; p < GD_MAX_PORTS; p++) A->port[p].peer_port = -1;
    for (int i = 0; i < 3; i++) A->r[i] = 5.0 * A->role.slot[i] + 3.0;
    const int rc = gd_init(&A->g, &S->p, &A->role);
    if (rc != 0) {
      fprintf(stderr, "sim_init: agent %d: %s\n", k, gd_strerror(rc));
      return rc;
    }
  }
  return 0;
}

static int sim_tick(sim *S) {
  int ok = 1;
  sim_world(S);
  for (int k = 0; k < S->n; k++) sim_meas(S, k, &S->m[k]); /* the others' outputs of tick k - 1 */
  for (int k = 0; k < S->n; k++) ok &= gd_step(&S->ag[k].g, &S->m[k], &S->ag[k].out) == 0;
  for (int k = 0; k < S->n; k++) {
    S->ag[k].has_out = 1;
    sim_apply(S, k);
  }
  S->tick++;
  S->t_ns = S->tick * TICK_NS;
  return ok;
}

/* The hexagon: agents 0..5 around the ring (ids 11..16), edge j from agent
 * j's port 0 to agent j+1's port 1; tree rooted at agent 0: 0-1, 1-2, 2-3,
 * 0-5, 5-4; the closing edge 3-4. */
#define HEX_CLOSING 3
static void hex_setup(sim *S) {
  memset(S, 0, sizeof *S);
  S->p = test_params();
  S->n = 6;
  S->root = 0;
  S->latch_delay = 7;
  S->unlatch_delay = 3;
  static const double transit_s[6] = {40, 22, 34, 26, 30, 24}; /* the root arrives last */
  for (int k = 0; k < 6; k++) {
    gd_role r = base_role(11 + k);
    const double a = (double)k * 3.14159265358979323846 / 3.0;
    r.slot[0] = 1.2 * cos(a);
    r.slot[1] = 1.2 * sin(a);
    r.slot[2] = 0.0;
    r.slot[3] = r.slot[4] = 0.0;
    r.slot[5] = a;
    r.approach_dir[0] = cos(a);
    r.approach_dir[1] = sin(a);
    r.approach_dir[2] = 0.0;
    r.transit_s = transit_s[k];
    r.keep = k != 3; /* agent 3 ends in HOLD */
    S->ag[k].role = r;
  }
  static const int parent[6] = {0, 1, 2, -1, 5, 0};
  for (int j = 0; j < 6; j++) sim_add_edge(S, j, 0, (j + 1) % 6, 1, parent[j]);
}

/* The summary rule of guid.h for the docking phase without undock/retry. */
static int spec_summary(const gd_role *r, const int *dock, const gd_meas *m) {
  int n_ext = 0, n_cap = 0, n_hold = 0;
  for (int i = 0; i < r->n_docks; i++) {
    n_ext += dock[i] == GD_DOCK_EXTEND;
    n_cap += dock[i] == GD_DOCK_CAPTURE;
    n_hold += dock[i] == GD_DOCK_HOLD;
  }
  if (n_ext) return GD_EXTEND;
  if (n_cap) return GD_CAPTURE;
  if (r->n_docks > 0 && n_hold == r->n_docks) {
    int all_joined = 1;
    for (int i = 0; i < r->n_docks; i++) {
      int pj = 0;
      for (int j = 0; j < m->n_partners; j++)
        if (m->partners[j].id == r->docks[i].partner_id) pj = m->partners[j].valid && m->partners[j].joined;
      all_joined &= pj;
    }
    return r->keep && all_joined && m->structure_complete ? GD_KEEP : GD_HOLD;
  }
  return n_hold ? GD_HOLD : GD_STATION;
}

/* Events against the state change of one agent in one step: mode events
 * chain from the previous mode to the new one, each dock's likewise, and
 * nothing changed without an event.  Returns the number of events. */
static int check_event_chain(const sim_agent *A, int prev_mode, const int *prev_dock, int *bad) {
  int cur = prev_mode, cd[GD_MAX_DOCKS];
  memcpy(cd, prev_dock, sizeof cd);
  for (int i = 0; i < A->out.n_events; i++) {
    const gd_event *e = &A->out.events[i];
    if (e->kind == GD_EV_MODE) {
      if (e->from != cur || e->to == e->from || e->dock != -1) *bad = 1;
      cur = e->to;
    } else if (e->kind == GD_EV_DOCK) {
      if (e->dock < 0 || e->dock >= A->role.n_docks || e->from != cd[e->dock] || e->to == e->from ||
          e->port != A->role.docks[e->dock].port || e->partner != A->role.docks[e->dock].partner_id)
        *bad = 1;
      else
        cd[e->dock] = e->to;
    } else {
      *bad = 1;
    }
  }
  if (cur != A->out.mode) *bad = 1;
  for (int i = 0; i < A->role.n_docks; i++)
    if (cd[i] != A->out.dock[i]) *bad = 1;
  return A->out.n_events;
}

static void hexagon(void) {
  static sim S;
  hex_setup(&S);
  SD_CHECK(sim_init(&S) == 0);
  int prev_mode[MAXA], prev_dock[MAXA][GD_MAX_DOCKS];
  int n_mode_ev[MAXA] = {0}, n_dock_ev = 0, n_actions = 0, chain_bad = 0, spec_bad = 0, inv_bad = 0;
  int n_extend_checked = 0, step_ok = 1;
  int saw_station[MAXA] = {0}, saw_approach[MAXA] = {0}, saw_transit[MAXA] = {0};
  for (int k = 0; k < S.n; k++) {
    prev_mode[k] = GD_IDLE;
    for (int i = 0; i < GD_MAX_DOCKS; i++) prev_dock[k][i] = GD_DOCK_WAIT;
  }
  const int64_t n_ticks = 2000; /* 200 s */
  for (int64_t tk = 0; tk < n_ticks; tk++) {
    const int64_t t = S.t_ns;
    step_ok &= sim_tick(&S);
    int in[MAXA];
    sim_structure(&S, in); /* the latches guid saw this tick */
    int n_tree_latched = 0;
    for (int j = 0; j < S.ne; j++) n_tree_latched += S.e[j].parent >= 0 && S.e[j].latched;
    for (int k = 0; k < S.n; k++) {
      const sim_agent *A = &S.ag[k];
      const int ne = check_event_chain(A, prev_mode[k], prev_dock[k], &chain_bad);
      (void)ne;
      for (int i = 0; i < A->out.n_events; i++) {
        const gd_event *e = &A->out.events[i];
        if (e->kind == GD_EV_MODE) {
          n_mode_ev[k]++;
          saw_transit[k] |= e->from == GD_IDLE && e->to == GD_TRANSIT;
          saw_approach[k] |= e->from == GD_TRANSIT && e->to == GD_APPROACH && saw_transit[k];
          saw_station[k] |= e->from == GD_APPROACH && e->to == GD_STATION && saw_approach[k];
        } else {
          n_dock_ev++;
          /* the invariant at the moment an edge extends */
          if (e->to == GD_DOCK_EXTEND) {
            const sim_edge *E = &S.e[A->edge_of_dock[e->dock]];
            n_extend_checked++;
            if (E->parent >= 0 ? !in[E->parent] : !(in[E->a] && in[E->b] && n_tree_latched == 5)) {
              fprintf(stderr, "t = %.1f s: agent %d extends edge %d-%d without its end(s) in the structure\n",
                      (double)t * 1e-9, k, E->a, E->b);
              inv_bad = 1;
            }
          }
        }
      }
      n_actions += A->out.n_actions;
      /* ... and at every step: every edge out (extending or capturing) has
       * its parent end (a closing edge: both ends) in the structure */
      for (int i = 0; i < A->role.n_docks; i++)
        if (A->out.dock[i] == GD_DOCK_EXTEND || A->out.dock[i] == GD_DOCK_CAPTURE) {
          const sim_edge *E = &S.e[A->edge_of_dock[i]];
          if (E->parent >= 0 ? !in[E->parent] : !(in[E->a] && in[E->b])) inv_bad = 1;
        }
      /* the mode is the summary of the docks from STATION on */
      if (A->out.mode != GD_IDLE && A->out.mode != GD_TRANSIT && A->out.mode != GD_APPROACH &&
          A->out.mode != spec_summary(&A->role, A->out.dock, &S.m[k]))
        spec_bad = 1;
      /* joined is the structure membership */
      if (A->out.joined != in[k]) spec_bad = 1;
      prev_mode[k] = A->out.mode;
      memcpy(prev_dock[k], A->out.dock, sizeof prev_dock[k]);
    }
  }
  SD_CHECK(step_ok);
  SD_CHECK(!chain_bad);
  SD_CHECK(!spec_bad);
  SD_CHECK(!inv_bad);
  SD_CHECK(n_extend_checked == 12);
  /* order: the closing edge extends after all five tree latches (a latch
   * at tick k is seen by guid at tick k: an end that joins at k may extend
   * at k, hence >=; the event-time check above is the strict one) */
  int64_t last_tree_latch = -1;
  for (int j = 0; j < S.ne; j++) {
    const sim_edge *E = &S.e[j];
    printf("edge %d-%d (%s): extend at %.1f s / %.1f s, latched at %.1f s\n", E->a, E->b,
           E->parent < 0 ? "closing" : E->parent == E->a ? "parent a" : "parent b", (double)E->extend_ns[0] * 1e-9,
           (double)E->extend_ns[1] * 1e-9, (double)E->latched_ns * 1e-9);
    SD_CHECK(E->latched && E->latched_ns >= 0);
    if (E->parent >= 0) last_tree_latch = max64(last_tree_latch, E->latched_ns);
  }
  const sim_edge *C = &S.e[HEX_CLOSING];
  SD_CHECK(C->extend_ns[0] >= last_tree_latch && C->extend_ns[1] >= last_tree_latch);
  /* a tree edge extends only after its parent's own tree edge latched */
  static const int parent_edge[6] = {-1, 0, 1, -1, 5, -1}; /* edge -> the edge that joins its parent */
  for (int j = 0; j < 6; j++)
    if (parent_edge[j] >= 0) {
      SD_CHECK(S.e[j].extend_ns[0] >= S.e[parent_edge[j]].latched_ns);
      SD_CHECK(S.e[j].extend_ns[1] >= S.e[parent_edge[j]].latched_ns);
    }
  /* final: everyone latched, KEEP where asked, HOLD for agent 3 */
  int n_mode_total = 0;
  for (int k = 0; k < S.n; k++) {
    const sim_agent *A = &S.ag[k];
    SD_CHECK(saw_station[k]);
    SD_CHECK(A->out.mode == (k == 3 ? GD_HOLD : GD_KEEP));
    SD_CHECK(A->out.joined == 1);
    for (int i = 0; i < A->role.n_docks; i++) SD_CHECK(A->out.dock[i] == GD_DOCK_HOLD);
    n_mode_total += n_mode_ev[k];
    printf("agent %d (id %d): %d mode events, final %s\n", k, A->role.id, n_mode_ev[k], gd_mode_name(A->out.mode));
  }
  /* events are exactly the transitions: 3 per dock (wait -> extend ->
   * capture -> hold), and actions 2 per agent + 2 per dock */
  printf("hexagon: %d dock events (expected 36), %d mode events, %d actions (expected 36)\n", n_dock_ev,
         n_mode_total, n_actions);
  SD_CHECK(n_dock_ev == 36);
  SD_CHECK(n_actions == 6 * 2 + 12 * 2);
}

static void undock(void) {
  static sim S;
  memset(&S, 0, sizeof S);
  S.p = test_params();
  S.n = 2;
  S.root = 0;
  S.latch_delay = 5;
  S.unlatch_delay = 3;
  for (int k = 0; k < 2; k++) {
    gd_role r = base_role(k == 0 ? 7 : 9);
    r.slot[0] = k == 0 ? -0.6 : 0.6;
    r.approach_dir[0] = k == 0 ? -1.0 : 1.0;
    r.transit_s = 20.0;
    r.keep = 1;
    r.undock_ns = ns_of(80.0);
    S.ag[k].role = r;
  }
  sim_add_edge(&S, 0, 2, 1, 0, 0); /* root's port 2 to the child's port 0 */
  SD_CHECK(sim_init(&S) == 0);
  int prev_mode[2] = {GD_IDLE, GD_IDLE}, prev_dock[2][GD_MAX_DOCKS] = {{0}};
  int chain_bad = 0, n_rel = 0, n_ret = 0;
  int dock_seq[2][16], n_seq[2] = {0, 0}, mode_seq[2][32], n_mseq[2] = {0, 0};
  int64_t release_ns = -1, retract_ns[2] = {-1, -1}, station_ns[2] = {-1, -1};
  for (int64_t tk = 0; tk < 1400; tk++) {
    const int64_t t = S.t_ns;
    SD_CHECK(sim_tick(&S));
    for (int k = 0; k < 2; k++) {
      const sim_agent *A = &S.ag[k];
      check_event_chain(A, prev_mode[k], prev_dock[k], &chain_bad);
      for (int i = 0; i < A->out.n_events; i++) {
        const gd_event *e = &A->out.events[i];
        if (e->kind == GD_EV_DOCK && n_seq[k] < 16) dock_seq[k][n_seq[k]++] = e->to;
        if (e->kind == GD_EV_MODE && n_mseq[k] < 32) mode_seq[k][n_mseq[k]++] = e->to;
        if (e->kind == GD_EV_MODE && e->from == GD_UNDOCK && e->to == GD_STATION) station_ns[k] = t;
      }
      for (int i = 0; i < A->out.n_actions; i++) {
        const gd_action *a = &A->out.actions[i];
        if (a->kind == GD_ACT_RELEASE) {
          n_rel++;
          SD_CHECK(t == ns_of(80.0)); /* the first step at undock_ns */
          SD_CHECK(a->port == A->role.docks[0].port && a->timeout_s == 20.0);
          SD_CHECK(A->out.mode == GD_UNDOCK);
          release_ns = t;
        }
        if (a->kind == GD_ACT_RETRACT) {
          n_ret++;
          retract_ns[k] = t;
          SD_CHECK(a->T_s == A->role.docks[0].deploy_s);
        }
      }
      if (t < ns_of(80.0) && t > ns_of(70.0)) SD_CHECK(A->out.mode == GD_KEEP && A->out.joined == 1);
      prev_mode[k] = A->out.mode;
      memcpy(prev_dock[k], A->out.dock, sizeof prev_dock[k]);
    }
  }
  SD_CHECK(!chain_bad);
  SD_CHECK(n_rel == 2 && n_ret == 2);
  /* unlatched unlatch_delay ticks after the release: then the retractions */
  SD_CHECK(retract_ns[0] == release_ns + 3 * TICK_NS && retract_ns[1] == release_ns + 3 * TICK_NS);
  static const int expect_dock[6] = {GD_DOCK_EXTEND, GD_DOCK_CAPTURE, GD_DOCK_HOLD,
                                     GD_DOCK_RELEASE, GD_DOCK_RETRACT, GD_DOCK_DONE};
  for (int k = 0; k < 2; k++) {
    const sim_agent *A = &S.ag[k];
    SD_CHECK(n_seq[k] == 6);
    for (int i = 0; i < 6 && i < n_seq[k]; i++) SD_CHECK(dock_seq[k][i] == expect_dock[i]);
    SD_CHECK(n_mseq[k] >= 2 && mode_seq[k][n_mseq[k] - 2] == GD_UNDOCK && mode_seq[k][n_mseq[k] - 1] == GD_STATION);
    SD_CHECK(A->out.mode == GD_STATION && A->out.dock[0] == GD_DOCK_DONE);
    /* retraction = deploy_s after its start */
    SD_CHECK(station_ns[k] == retract_ns[k] + ns_of(A->role.docks[0].deploy_s));
    printf("undock agent %d: release at %.1f s, retract at %.1f s, station at %.1f s, joined %d\n", A->role.id,
           (double)release_ns * 1e-9, (double)retract_ns[k] * 1e-9, (double)station_ns[k] * 1e-9, A->out.joined);
  }
  SD_CHECK(S.ag[0].out.joined == 1 && S.ag[1].out.joined == 0); /* the root is always joined */

  /* undock with a dock that never started: wait -> done, STATION stays */
  const gd_params p = test_params();
  gd_role r = base_role(4);
  r.undock_ns = ns_of(40.0);
  r.docks[0] = mk_dock(1, 5, 0, GD_EDGE_TREE_CHILD);
  r.n_docks = 1;
  drv d;
  memset(&d, 0, sizeof d);
  SD_CHECK(gd_init(&d.g, &p, &r) == 0);
  SD_CHECK(drive_to_station(&d) == 0 && d.o.mode == GD_STATION);
  while (d.tick < 400) SD_CHECK(drv_step(&d) == 0 && d.o.n_events == 0);
  SD_CHECK(drv_step(&d) == 0);
  SD_CHECK(d.o.n_events == 1 && has_dock_event(&d.o, 0, GD_DOCK_WAIT, GD_DOCK_DONE) && d.o.mode == GD_STATION);
  /* no dock starts after the undock, even when its partner is ready */
  set_partner(&d.m, 0, 5, 1, GD_STATION, 1);
  for (int k = 0; k < 50; k++) SD_CHECK(drv_step(&d) == 0 && d.o.n_actions == 0 && d.o.n_events == 0);
}

/* ---- bad roles, bad measurements ----------------------------------------- */

static void bad_roles(void) {
  const gd_params p0 = test_params();
  gd_state s;
  /* a good role with a root, a child, a parent and a closing edge */
  gd_role good = base_role(1);
  good.docks[0] = mk_dock(0, 2, 1, GD_EDGE_TREE_CHILD);
  good.docks[1] = mk_dock(1, 3, 0, GD_EDGE_TREE_PARENT);
  good.docks[2] = mk_dock(2, 4, 3, GD_EDGE_CLOSING);
  good.n_docks = 3;
  SD_CHECK(gd_init(&s, &p0, &good) == GD_OK);
  SD_CHECK(gd_init(&s, &p0, NULL) == GD_OK); /* no role */
  SD_CHECK(gd_init(NULL, &p0, &good) == GD_EINVAL);
  SD_CHECK(gd_init(&s, NULL, &good) == GD_EINVAL);

  int n = 0;
#define EXPECT_P(field, value)                                                           \
  do {                                                                                   \
    gd_params p_ = p0;                                                                   \
    p_.field = value;                                                                    \
    SD_CHECK(gd_init(&s, &p_, &good) == GD_EPARAMS);                                     \
    n++;                                                                                 \
  } while (0)
  EXPECT_P(settle_s, -1.0);
  EXPECT_P(settle_s, NAN);
  EXPECT_P(settle_s, 2e6);
  EXPECT_P(station_tol_m, 0.0);
  EXPECT_P(station_tol_mps, -0.1);
  EXPECT_P(station_tol_mps, INFINITY);
  EXPECT_P(approach_s, NAN);
  EXPECT_P(min_transit_s, 0.0);
  EXPECT_P(max_retries, -1);
  EXPECT_P(max_retries, 1001);
  EXPECT_P(resume_slot_m, -0.1);
  EXPECT_P(resume_fold_m, 0.0);
  EXPECT_P(resume_fold_rad, NAN);
#undef EXPECT_P
#define EXPECT_R(err, stmt)                                                              \
  do {                                                                                   \
    gd_role r = good;                                                                    \
    stmt;                                                                                \
    const int rc_ = gd_init(&s, &p0, &r);                                                \
    if (rc_ != (err))                                                                    \
      fprintf(stderr, "%s: got %d (%s), expected %s\n", #stmt, rc_, gd_strerror(rc_), #err); \
    SD_CHECK(rc_ == (err));                                                              \
    if ((err) != GD_OK) SD_CHECK(s.mode == GD_IDLE && !s.has_role);                      \
    n++;                                                                                 \
  } while (0)
  EXPECT_R(GD_ETIME, r.t0_ns = -1);
  EXPECT_R(GD_ETIME, r.undock_ns = -2);
  EXPECT_R(GD_ETIME, (r.t0_ns = 100, r.undock_ns = 99));
  EXPECT_R(GD_OK, (r.t0_ns = 100, r.undock_ns = 100));
  EXPECT_R(GD_ESLOT, r.slot[2] = NAN);
  EXPECT_R(GD_ESLOT, r.slot[5] = INFINITY);
  EXPECT_R(GD_EDIR, r.approach_dir[1] = 1.0);
  EXPECT_R(GD_EDIR, r.approach_dir[0] = 0.0);
  EXPECT_R(GD_EDIR, r.approach_dir[2] = NAN);
  EXPECT_R(GD_EDIR, r.approach_dir[0] = 1.0 + 1e-5);
  EXPECT_R(GD_ERANGE, r.approach_m = -0.1);
  EXPECT_R(GD_ERANGE, r.approach_m = NAN);
  EXPECT_R(GD_ERANGE, r.transit_s = 0.0);
  EXPECT_R(GD_ERANGE, r.transit_s = INFINITY);
  EXPECT_R(GD_EFLAG, r.id = 0);
  EXPECT_R(GD_EFLAG, r.root = 2);
  EXPECT_R(GD_EFLAG, r.keep = -1);
  EXPECT_R(GD_ENDOCKS, r.n_docks = 5);
  EXPECT_R(GD_ENDOCKS, r.n_docks = -1);
  EXPECT_R(GD_EPORT, r.docks[1].port = 4);
  EXPECT_R(GD_EPORT, r.docks[0].port = -1);
  EXPECT_R(GD_EDUPPORT, r.docks[2].port = 0);
  EXPECT_R(GD_EPARTNER, r.docks[1].partner_id = 0);
  EXPECT_R(GD_EPARTNER, r.docks[1].partner_id = 1); /* itself */
  EXPECT_R(GD_EPARTNER, r.docks[2].partner_port = 4);
  EXPECT_R(GD_EPARTNER, r.docks[2].partner_port = -1);
  EXPECT_R(GD_EPARTNER, (r.docks[2].partner_id = 2, r.docks[2].partner_port = 1)); /* the same edge twice */
  EXPECT_R(GD_OK, (r.docks[2].partner_id = 2, r.docks[2].partner_port = 2));       /* another port of it */
  EXPECT_R(GD_ETYPE, r.docks[1].type = 3);
  EXPECT_R(GD_ETYPE, r.docks[1].type = -1);
  EXPECT_R(GD_EDOCK, r.docks[0].j2_rad = NAN);
  EXPECT_R(GD_EDOCK, r.docks[0].x_m = 0.0);
  EXPECT_R(GD_EDOCK, r.docks[1].deploy_s = INFINITY);
  EXPECT_R(GD_EDOCK, r.docks[2].capture_timeout_s = 0.0);
  EXPECT_R(GD_EDOCK, r.docks[2].current_A = NAN);
  EXPECT_R(GD_ETREE, r.root = 1);                                  /* a root with a parent */
  EXPECT_R(GD_ETREE, r.docks[0].type = GD_EDGE_TREE_PARENT);       /* no parent: never joins */
  EXPECT_R(GD_ETREE, r.docks[1].type = GD_EDGE_TREE_CHILD);        /* two parents */
  EXPECT_R(GD_OK, (r.root = 1, r.docks[0].type = GD_EDGE_CLOSING));
  EXPECT_R(GD_OK, r.n_docks = 0); /* thruster-only comparison: no docks, no parent needed */
#undef EXPECT_R
  printf("bad roles: %d cases\n", n);

  /* measurements */
  SD_CHECK(gd_init(&s, &p0, &good) == GD_OK);
  gd_meas m;
  gd_out o;
  memset(&m, 0, sizeof m);
  m.t_ns = 0;
  SD_CHECK(gd_step(&s, &m, &o) == GD_OK && o.mode == GD_TRANSIT);
  gd_state before = s;
  m.t_ns = TICK_NS;
#define EXPECT_M(err, stmt)                                                              \
  do {                                                                                   \
    gd_meas m_ = m;                                                                      \
    stmt;                                                                                \
    SD_CHECK(gd_step(&s, &m_, &o) == (err));                                             \
    SD_CHECK(memcmp(&s, &before, sizeof s) == 0);                                        \
    SD_CHECK(o.n_actions == 0 && o.n_events == 0 && o.mode == GD_TRANSIT);               \
  } while (0)
  EXPECT_M(GD_EMEAS, m_.r[0] = NAN);
  EXPECT_M(GD_EMEAS, m_.v[2] = INFINITY);
  EXPECT_M(GD_EMEAS, m_.n_partners = GD_MAX_PARTNERS + 1);
  EXPECT_M(GD_EMEAS, m_.n_partners = -1);
  EXPECT_M(GD_EMEAS, m_.port_task[3] = 4);
  EXPECT_M(GD_ESTALE, m_.t_ns = 0);
  EXPECT_M(GD_ESTALE, m_.t_ns = -5);
#undef EXPECT_M
  SD_CHECK(gd_step(NULL, &m, &o) == GD_EINVAL);
  SD_CHECK(gd_step(&s, NULL, &o) == GD_EINVAL);
  SD_CHECK(gd_step(&s, &m, NULL) == GD_EINVAL);
  SD_CHECK(gd_step(&s, &m, &o) == GD_OK);
  /* every code has its text */
  for (int e = 0; e >= GD_ESTALE; e--) SD_CHECK(strcmp(gd_strerror(e), "unknown guid error") != 0);
  SD_CHECK(strcmp(gd_strerror(GD_ERESUME - 1), "unknown guid error") == 0);
  SD_CHECK(strcmp(gd_strerror(1), "unknown guid error") == 0);
  /* no role: IDLE for ever */
  SD_CHECK(gd_init(&s, &p0, NULL) == GD_OK);
  for (int k = 0; k < 10; k++) {
    m.t_ns = k * TICK_NS;
    SD_CHECK(gd_step(&s, &m, &o) == GD_OK && o.mode == GD_IDLE && o.n_actions == 0 && o.n_events == 0);
  }
}

/* ---- determinism --------------------------------------------------------- */

static void determinism(void) {
  static sim A, B;
  hex_setup(&A);
  hex_setup(&B);
  SD_CHECK(sim_init(&A) == 0 && sim_init(&B) == 0);
  int same = 1, n_ev = 0;
  for (int tk = 0; tk < 2000; tk++) {
    SD_CHECK(sim_tick(&A) && sim_tick(&B));
    for (int k = 0; k < A.n; k++) {
      same &= memcmp(&A.ag[k].out, &B.ag[k].out, sizeof A.ag[k].out) == 0;
      n_ev += A.ag[k].out.n_events;
    }
  }
  SD_CHECK(same);
  for (int k = 0; k < A.n; k++) SD_CHECK(memcmp(&A.ag[k].g, &B.ag[k].g, sizeof A.ag[k].g) == 0);
  /* gd_reset gives back the state of gd_init */
  for (int k = 0; k < A.n; k++) {
    gd_state fresh;
    memset(&fresh, 0, sizeof fresh);
    SD_CHECK(gd_init(&fresh, &A.p, &A.ag[k].role) == 0);
    gd_reset(&A.ag[k].g);
    SD_CHECK(memcmp(&fresh, &A.ag[k].g, sizeof fresh) == 0);
  }
  printf("determinism: 2 x 2000 ticks x 6 agents, %d events each, outputs and states bit-identical: %s\n", n_ev,
         same ? "yes" : "no");
}

static void names(void) {
  static const int modes[10] = {GD_IDLE, GD_CAPTURE, GD_HOLD, GD_UNDOCK, GD_TRANSIT,
                                GD_APPROACH, GD_STATION, GD_EXTEND, GD_FAILED, GD_KEEP};
  static const int codes[10] = {0, 3, 4, 5, 6, 7, 8, 9, 10, 11}; /* AgentStatus.mode, idl/swarm.idl */
  for (int i = 0; i < 10; i++) {
    SD_CHECK(modes[i] == codes[i]);
    SD_CHECK(strcmp(gd_mode_name(modes[i]), "?") != 0);
  }
  SD_CHECK(strcmp(gd_mode_name(1), "?") == 0 && strcmp(gd_mode_name(2), "?") == 0);
  for (int i = 0; i < 9; i++) SD_CHECK(strcmp(gd_dock_state_name(i), "?") != 0);
  SD_CHECK(strcmp(gd_dock_state_name(9), "?") == 0);
  for (int i = 1; i <= 6; i++) SD_CHECK(strcmp(gd_action_name(i), "?") != 0);
  SD_CHECK(strcmp(gd_action_name(0), "?") == 0);
  SD_CHECK(GD_EDGE_TREE_CHILD == 0 && GD_EDGE_TREE_PARENT == 1 && GD_EDGE_CLOSING == 2); /* swarm::Task.edge_type */
  char buf[96];
  gd_event e = {GD_EV_MODE, GD_TRANSIT, GD_APPROACH, -1, -1, 0, 0, 0.0, 0.0};
  gd_event_text(&e, buf, sizeof buf);
  SD_CHECK(strcmp(buf, "transit -> approach") == 0);
  gd_event f = {GD_EV_DOCK, GD_DOCK_WAIT, GD_DOCK_EXTEND, 1, 2, 5, 0, 0.0, 0.0};
  gd_event_text(&f, buf, sizeof buf);
  SD_CHECK(strcmp(buf, "dock 1 port 2 partner 5: wait -> extend") == 0);
  printf("event text: \"%s\"\n", buf);
  char big[160];
  gd_event g = {GD_EV_GATE, GD_GATE_OPEN, GD_GATE_CLOSED, 1, 2, 5, 0, 0.021, 0.004};
  gd_event_text(&g, big, sizeof big);
  SD_CHECK(strcmp(big, "dock 1 port 2 partner 5: capture gate closed (relative k sigma 0.0210 m 0.0040 m/s), "
                       "boom held") == 0);
  printf("event text: \"%s\"\n", big);
  g.to = GD_GATE_TIMEOUT;
  g.k_sigma_r_m = g.k_sigma_v_mps = -1.0;
  gd_event_text(&g, big, sizeof big);
  SD_CHECK(strcmp(big, "dock 1 port 2 partner 5: capture gate timed out (no relative estimate)") == 0);
  SD_CHECK(gd_event_text(NULL, buf, sizeof buf) < 0);
}

/* ---- resuming after a restart (gd_resume) ----------------------------------- */

/* A child (dock 0: port 2 to agent 2's port 1) with a tree-parent dock
 * (dock 1: port 0 to agent 3's port 2), its first step at t_s. */
static void resume_setup(drv *d, const gd_params *p, double t_s, gd_found *f) {
  gd_role r = base_role(1);
  r.docks[0] = mk_dock(2, 2, 1, GD_EDGE_TREE_CHILD);
  r.docks[1] = mk_dock(0, 3, 2, GD_EDGE_TREE_PARENT);
  r.n_docks = 2;
  memset(d, 0, sizeof *d);
  SD_CHECK(gd_init(&d->g, p, &r) == 0);
  d->m.t_ns = ns_of(t_s);
  for (int q = 0; q < GD_MAX_PORTS; q++) d->m.latch_peer_port[q] = -1;
  set_partner(&d->m, 0, 2, 1, GD_HOLD, 1);
  set_partner(&d->m, 1, 3, 1, GD_STATION, 0);
  memset(f, 0, sizeof *f);
  f->x_folded_m = 0.19;
  for (int q = 0; q < GD_MAX_PORTS; q++) f->x_m[q] = 0.19;
}

/* docs/guidance.md, "Resuming after a restart": with nothing found and far
 * from the slot (or before the role's start) the first step is gd_step's,
 * state and output bit for bit; on the approach leg (within approach_m +
 * resume_slot_m) the approach goto, beyond it the transit; a port latched
 * to its partner holds (with a capture action), to anyone else captures
 * and is released at the next gd_step; a boom out extends again in the
 * share of deploy_s still to go (at least a tenth), which its partner's
 * dock being deployed does not change; only a first step resumes, and a
 * non-finite joint is refused. */
static void resume(void) {
  const gd_params p = test_params();
  drv a, b;
  gd_found f;
  for (int late = 0; late <= 1; late++) { /* the equivalence, after and before t0 */
    resume_setup(&a, &p, 100.0, &f);
    resume_setup(&b, &p, 100.0, &f);
    if (!late) a.g.role.t0_ns = b.g.role.t0_ns = ns_of(200.0);
    SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0 && gd_step(&b.g, &b.m, &b.o) == 0);
    SD_CHECK(memcmp(&a.g, &b.g, sizeof a.g) == 0 && memcmp(&a.o, &b.o, sizeof a.o) == 0);
    SD_CHECK(a.o.mode == (late ? GD_TRANSIT : GD_IDLE));
  }
  /* before t0 a latch found changes nothing: idle, as at a start */
  resume_setup(&a, &p, 100.0, &f);
  a.g.role.t0_ns = ns_of(200.0);
  a.m.latched[2] = 1;
  a.m.latch_peer[2] = 2;
  a.m.latch_peer_port[2] = 1;
  SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0 && a.o.mode == GD_IDLE && a.o.n_actions == 0);
  /* the approach leg: slot (10, 0, 0), approach_m 2 */
  for (int c = 0; c < 2; c++) {
    resume_setup(&a, &p, 100.0, &f);
    a.m.r[0] = 10.0 + 2.0 + (c == 0 ? 0.45 : 0.55);
    SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0);
    const gd_action *ac = find_action(&a.o, c == 0 ? GD_ACT_APPROACH : GD_ACT_TRANSIT);
    SD_CHECK(ac != NULL && a.o.n_actions == 1 && a.o.mode == (c == 0 ? GD_APPROACH : GD_TRANSIT));
    if (c == 0 && ac != NULL) SD_CHECK(ac->pose[0] == 10.0 && ac->T_s == p.approach_s);
  }
  /* latched: to the partner (hold, joined, the tree-parent dock's turn) */
  resume_setup(&a, &p, 100.0, &f);
  a.m.latched[2] = 1;
  a.m.latch_peer[2] = 2;
  a.m.latch_peer_port[2] = 1;
  f.x_m[2] = 1.1;
  f.j2_rad[2] = 2.356;
  SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0);
  SD_CHECK(has_mode_event(&a.o, GD_IDLE, GD_STATION) && has_dock_event(&a.o, 0, GD_DOCK_WAIT, GD_DOCK_HOLD));
  SD_CHECK(has_dock_event(&a.o, 1, GD_DOCK_WAIT, GD_DOCK_EXTEND) && a.o.joined == 1);
  SD_CHECK(a.o.mode == GD_EXTEND && a.o.n_actions == 3);
  SD_CHECK(a.o.actions[0].kind == GD_ACT_APPROACH && a.o.actions[1].kind == GD_ACT_CAPTURE &&
           a.o.actions[1].port == 2 && a.o.actions[1].partner == 2 && a.o.actions[1].partner_port == 1);
  SD_CHECK(a.o.actions[2].kind == GD_ACT_EXTEND && a.o.actions[2].port == 0 && a.o.actions[2].T_s == 5.0);
  /* ... to someone else: capture, then released as a failed capture */
  resume_setup(&a, &p, 100.0, &f);
  a.m.latched[2] = 1;
  a.m.latch_peer[2] = 3;
  a.m.latch_peer_port[2] = 1;
  SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0);
  SD_CHECK(has_dock_event(&a.o, 0, GD_DOCK_WAIT, GD_DOCK_CAPTURE) && a.o.mode == GD_CAPTURE && a.o.joined == 0);
  a.tick = 1001;
  SD_CHECK(drv_step(&a) == 0);
  SD_CHECK(has_dock_event(&a.o, 0, GD_DOCK_CAPTURE, GD_DOCK_RELEASE) && find_action(&a.o, GD_ACT_RELEASE) != NULL);
  /* deployed: half way (J2 and x), at the target */
  for (int c = 0; c < 2; c++) {
    resume_setup(&a, &p, 100.0, &f);
    const double frac = c == 0 ? 0.5 : 1.0;
    f.x_m[2] = 0.19 + frac * (1.1 - 0.19);
    f.j2_rad[2] = frac * 2.356;
    SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0);
    const gd_action *ac = find_action(&a.o, GD_ACT_EXTEND);
    SD_CHECK(ac != NULL && a.o.mode == GD_EXTEND && has_dock_event(&a.o, 0, GD_DOCK_WAIT, GD_DOCK_EXTEND));
    if (ac != NULL) SD_CHECK_NEAR(ac->T_s, c == 0 ? 2.5 : 0.5, 1e-12);
  }
  /* only J2 off the fold (beyond resume_fold_rad) is deployed too; within it, folded */
  for (int c = 0; c < 2; c++) {
    resume_setup(&a, &p, 100.0, &f);
    a.m.r[0] = 10.0; /* at the slot, folded: the approach, no dock moves */
    f.j2_rad[2] = c == 0 ? 0.5 * p.resume_fold_rad : 2.0 * p.resume_fold_rad;
    SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == 0);
    SD_CHECK(a.o.mode == (c == 0 ? GD_APPROACH : GD_EXTEND));
  }
  /* refused: not a first step; a joint not finite */
  resume_setup(&a, &p, 100.0, &f);
  SD_CHECK(gd_step(&a.g, &a.m, &a.o) == 0);
  a.m.t_ns += TICK_NS;
  gd_state before = a.g;
  SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == GD_ERESUME && memcmp(&before, &a.g, sizeof before) == 0);
  resume_setup(&a, &p, 100.0, &f);
  f.x_m[1] = NAN;
  before = a.g;
  SD_CHECK(gd_resume(&a.g, &a.m, &f, &a.o) == GD_ERESUME && memcmp(&before, &a.g, sizeof before) == 0);
  SD_CHECK(gd_resume(NULL, &a.m, &f, &a.o) == GD_EINVAL);
  printf("resume: gd_step's start when nothing is found, approach leg, hold, wrong latch, redeploy\n");
}

SD_TEST_MAIN(SD_CASE(transit_action), SD_CASE(transit_waits_for_velocity), SD_CASE(settle_full), SD_CASE(settle_noisy), SD_CASE(settle_outlier),
             SD_CASE(settle_zero_variance), SD_CASE(capture_gate), SD_CASE(capture_gate_tips), SD_CASE(capture_gate_timeout), SD_CASE(turn_rule), SD_CASE(capture_retry),
             SD_CASE(deploy_failed), SD_CASE(breakaway), SD_CASE(port_failover), SD_CASE(port_failover_lost),
             SD_CASE(port_failover_partner), SD_CASE(early_latch), SD_CASE(capture_done_unlatched),
             SD_CASE(joined_rule), SD_CASE(wrong_peer), SD_CASE(hexagon), SD_CASE(undock),
             SD_CASE(bad_roles), SD_CASE(determinism), SD_CASE(names), SD_CASE(resume))
