/* The world's end effectors (world/effect.h) in the Bullet physics: the
 * magnets' pull on every tip is the pair model summed over the foreign tips
 * within the cutoff (magnet.h); two tips capture when within every
 * tolerance of dock.h and not otherwise, and the latch is made on both
 * sides; a latch breaks away when pulled beyond its holding force and
 * carries the load the momentum balance gives below it; a cancelled magnet
 * releases it; a collision is counted once when two parts start touching. */
#include <math.h>
#include <string.h>

#include "att.h"
#include "build.h"
#include "effect.h"
#include "plant.h"
#include "sd_test.h"

#define HZ 100.0

static wev ev[256];
static int n_ev;
static void collect(void *ctx, const wev *e) {
  (void)ctx;
  if (n_ev < 256) ev[n_ev++] = *e;
}
static const wev_sink sink = {collect, NULL};
static int count(wev_kind k) {
  int c = 0;
  for (int i = 0; i < n_ev; i++) c += ev[i].kind == k;
  return c;
}

/* Cubesat 1 (port 0, +x face) facing cubesat 2 (ports 0..2; port 2 on its
 * -x face) tip to tip: opposite polarities attract (magnet.h). */
static const char pair_yaml[] =
    "name: pair\n"
    "seed: 1\n"
    "duration_s: 10\n"
    "physics_hz: 100\n"
    "control_hz: 10\n"
    "navigation: truth\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [4, 0, 0, 0, 0, 0], ehs_ports: 3}\n";

/* Two buses without EHS, 5.4 cm apart along x. */
static const char buses_yaml[] =
    "name: buses\n"
    "seed: 1\n"
    "duration_s: 10\n"
    "physics_hz: 100\n"
    "control_hz: 10\n"
    "navigation: truth\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}\n"
    "  - {id: 2, pose: [0.3, 0, 0, 0, 0, 0], ehs_ports: 0}\n";

typedef struct bench {
  scn_scenario scn;
  ehs_geom g;
  orbit_params orbit;
  phys_world *phys;
  eff ef;
  eff_params p;
  eff_agent_params ap[2];
  double coil_A[2][VEH_MAX_EHS_PORTS];
  int64_t t_ns;
} bench;

/* The pair with both booms at extension x_m (< 0: full), 2's tip gap_m from 1's along
 * 1's boom axis, 2 yawed by yaw_rad and moving at v_mps toward 1.  With
 * gap_m < 0 the scenario's own poses (buses_yaml). */
static void bench_make(bench *b, const char *yaml, double x_m, double gap_m, double yaw_rad,
                       double v_mps) {
  memset(b, 0, sizeof *b);
  char err[SCN_ERR_LEN];
  SD_CHECK(scn_parse(&b->scn, yaml, strlen(yaml), "bench", err) == SCN_OK);
  ehs_geom_for_mass(&b->g, b->scn.vehicle.ehs_mass_kg);
  SD_CHECK(orbit_params_init(&b->orbit, ORBIT_NONE, 500.0) == 0);
  phys_body_spec s[2];
  double arm[3];
  for (size_t i = 0; i < 2; i++) {
    wbuild_body_spec(&b->scn, &b->g, &b->orbit, i, &s[i], arm);
    for (int k = 0; k < s[i].n_ehs; k++) s[i].ehs[k].x = x_m < 0.0 ? ehs_reach(&b->g) : x_m;
  }
  if (gap_m >= 0.0) {
    const double yaw[3] = {0, 0, yaw_rad};
    att_quat_from_euler(yaw, s[1].q);
    /* where the tips are with both bodies at the origin */
    phys_world *scratch = NULL;
    SD_CHECK(phys_create(&scratch, 1.0 / HZ, 10) == 0);
    phys_body_spec s0 = s[0], s1 = s[1];
    memset(s1.r, 0, sizeof s1.r);
    SD_CHECK(phys_add_body(scratch, &s0) == 0 && phys_add_body(scratch, &s1) == 1);
    phys_ehs_state ta, tb;
    SD_CHECK(phys_get_ehs_pose(scratch, 0, 0, &ta) == 0 && phys_get_ehs_pose(scratch, 1, 2, &tb) == 0);
    phys_destroy(scratch);
    for (int k = 0; k < 3; k++) s[1].r[k] = ta.tip_W[k] + gap_m * ta.tip_axis_W[k] - tb.tip_W[k];
  }
  s[1].v[0] = -v_mps;
  SD_CHECK(phys_create(&b->phys, 1.0 / HZ, 10) == 0);
  SD_CHECK(phys_set_contacts(b->phys, 1) == 0);
  SD_CHECK(phys_add_body(b->phys, &s[0]) == 0 && phys_add_body(b->phys, &s[1]) == 1);
  for (size_t i = 0; i < 2; i++) {
    b->ap[i].id = b->scn.agents[i].id;
    b->ap[i].n_ehs = b->scn.agents[i].ehs_ports;
  }
  b->p.n = 2;
  b->p.agent = b->ap;
  mag_default_params(&b->p.mp);
  mag_coil_default(&b->p.cp);
  dock_default_params(&b->p.dp);
  b->p.physics_hz = HZ;
  SD_CHECK(eff_init(&b->ef, &b->p) == 0);
  n_ev = 0;
}

static void bench_free(bench *b) {
  eff_fini(&b->ef);
  phys_destroy(b->phys);
  scn_free(&b->scn);
}

/* One physics step, with force F_x_N on cubesat 2's COM along +x. */
static int bench_step(bench *b, double F_x_N) {
  b->t_ns += (int64_t)(1e9 / HZ);
  const double F[3] = {F_x_N, 0, 0}, tau[3] = {0, 0, 0};
  if (F_x_N != 0.0) SD_CHECK(phys_set_wrench(b->phys, 1, F, tau) == 0);
  int r = eff_magnets(&b->ef, &b->p, b->phys, (const double(*)[VEH_MAX_EHS_PORTS])b->coil_A, b->t_ns);
  if (r == 0) r = phys_step(b->phys);
  if (r == 0) r = eff_after_step(&b->ef, &b->p, b->phys, &sink);
  SD_CHECK(r == 0);
  return r;
}

static double tip_dist(const bench *b) {
  dock_tip ta, tb;
  eff_tip_now(&b->ef, &b->p, b->phys, eff_tip_index(&b->ef, 0, 0), &ta, 0);
  eff_tip_now(&b->ef, &b->p, b->phys, eff_tip_index(&b->ef, 1, 2), &tb, 0);
  double d2 = 0.0;
  for (int k = 0; k < 3; k++) d2 += (ta.p_W[k] - tb.p_W[k]) * (ta.p_W[k] - tb.p_W[k]);
  return sqrt(d2);
}

static int latched_pair(const bench *b) {
  const eff_port *a = &b->ef.agent[0].port[0], *c = &b->ef.agent[1].port[2];
  return a->latch_id >= 0 && a->latch_id == c->latch_id && a->latch_peer == 2 &&
         a->latch_peer_port == 2 && c->latch_peer == 1 && c->latch_peer_port == 0 &&
         b->ef.agent[0].latched == 0x1u && b->ef.agent[1].latched == 0x4u;
}

static int unlatched(const bench *b) {
  for (int i = 0; i < 2; i++)
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) {
      const eff_port *x = &b->ef.agent[i].port[k];
      if (x->latch_id != -1 || x->latch_peer != 0 || x->latch_peer_port != -1) return 0;
    }
  return b->ef.agent[0].latched == 0 && b->ef.agent[1].latched == 0;
}

/* ---- magnets ------------------------------------------------------------- */

/* Each tip's force is minus the sum of the pair model's force over every
 * foreign tip within the cutoff (own tips never pair); the tip table is
 * every port of every cubesat in order. */
static void magnets_sum_foreign_pairs(void) {
  bench b;
  bench_make(&b, pair_yaml, 1.0, 0.02, 0.0, 0.0);
  SD_CHECK(b.ef.n_tips == 4);
  SD_CHECK(b.ef.tip_agent[0] == 0 && b.ef.tip_port[0] == 0 && b.ef.tips[0].owner == 1);
  for (int k = 1; k < 4; k++) SD_CHECK(b.ef.tip_agent[k] == 1 && b.ef.tip_port[k] == k - 1 && b.ef.tips[k].owner == 2);
  b.t_ns = (int64_t)(1e9 / HZ);
  SD_CHECK(eff_magnets(&b.ef, &b.p, b.phys, (const double(*)[VEH_MAX_EHS_PORTS])b.coil_A, b.t_ns) == 0);
  mag_tip t[4];
  for (int k = 0; k < 4; k++) {
    dock_tip d;
    eff_tip_now(&b.ef, &b.p, b.phys, k, &d, 0);
    int pol;
    SD_CHECK(mag_port_polarity(d.port, &pol) == 0);
    SD_CHECK(d.m_Am2 == pol * b.p.cp.m_perm_Am2); /* coils off: the permanent magnets */
    t[k].owner = d.agent;
    for (int i = 0; i < 3; i++) t[k].p_W[i] = d.p_W[i] - EFF_MAG_DEPTH_M * d.u_W[i];
    memcpy(t[k].u_W, d.u_W, sizeof t[k].u_W);
    t[k].m_Am2 = d.m_Am2;
  }
  double F[4][3] = {{0}};
  int within = 0;
  for (int j = 1; j < 4; j++) {
    double r2 = 0.0;
    for (int i = 0; i < 3; i++) r2 += (t[j].p_W[i] - t[0].p_W[i]) * (t[j].p_W[i] - t[0].p_W[i]);
    if (sqrt(r2) >= b.p.mp.r_cut_m) continue;
    within++;
    double Fb[3], ta[3], tb[3];
    SD_CHECK(mag_pair_wrench(&b.p.mp, &t[0], &t[j], Fb, ta, tb) == 0);
    for (int i = 0; i < 3; i++) {
      F[j][i] += Fb[i];
      F[0][i] -= Fb[i];
    }
  }
  SD_CHECK(within >= 1);
  double Fmax = 0.0;
  for (int k = 0; k < 4; k++)
    for (int i = 0; i < 3; i++) {
      const double got = b.ef.agent[b.ef.tip_agent[k]].port[b.ef.tip_port[k]].mag_F_W[i];
      SD_CHECK_NEAR(got, F[k][i], 1e-12 * (1.0 + fabs(F[k][i])));
      Fmax = fmax(Fmax, fabs(got));
    }
  SD_CHECK(F[0][0] > 0.1); /* 2 cm: the pair pulls 1's tip toward 2 with ~1 N */
  printf("tip forces [N]: %.4g %.4g %.4g %.4g (x), %d foreign tip(s) within the cutoff\n", F[0][0],
         F[1][0], F[2][0], F[3][0], within);
  bench_free(&b);
}

/* ---- captures ------------------------------------------------------------- */

/* Tips at rest, aligned, attracting: a capture (and its latch, on both
 * sides) exactly when the contact points are within capture_dist_m. */
static void capture_within_distance(void) {
  const double gaps[] = {0.005, 0.012, 0.018, 0.030};
  for (int g = 0; g < 4; g++) {
    bench b;
    bench_make(&b, pair_yaml, 1.0, gaps[g], 0.0, 0.0);
    bench_step(&b, 0.0);
    const double d = tip_dist(&b);
    const int expect = d <= b.p.dp.capture_dist_m;
    printf("gap %.3f m: distance after the step %.4f m, %d event(s)\n", gaps[g], d, n_ev);
    SD_CHECK(expect == (gaps[g] < 0.015));
    SD_CHECK(count(WEV_CAPTURE) == expect && count(WEV_LATCH) == expect && n_ev == 2 * expect);
    SD_CHECK(expect ? latched_pair(&b) : unlatched(&b));
    if (expect) {
      SD_CHECK(ev[0].kind == WEV_CAPTURE && ev[0].pair && ev[0].agent == 1 && ev[0].port == 0 &&
               ev[0].peer == 2 && ev[0].peer_port == 2);
      SD_CHECK(strncmp(ev[0].detail, "distance ", 9) == 0 && ev[1].kind == WEV_LATCH);
      SD_CHECK(strcmp(ev[1].detail, "holding 20 N") == 0);
      /* latched, the tips touch as they may: no collision */
      for (int k = 0; k < 50; k++) bench_step(&b, 0.0);
      SD_CHECK(n_ev == 2 && latched_pair(&b) && b.ef.agent[0].collisions == 0);
    }
    bench_free(&b);
  }
}

/* The tolerances measured on the physics after the step: contact points
 * within capture_dist_m, boom axes anti-parallel within capture_angle_rad,
 * relative speed below capture_speed_mps, magnets attracting. */
static int within_tolerances(const bench *b) {
  phys_ehs_state ea, eb;
  SD_CHECK(phys_get_ehs_state(b->phys, 0, 0, &ea) == 0 && phys_get_ehs_state(b->phys, 1, 2, &eb) == 0);
  double d2 = 0.0, v2 = 0.0, dot = 0.0;
  for (int k = 0; k < 3; k++) {
    d2 += (ea.tip_W[k] - eb.tip_W[k]) * (ea.tip_W[k] - eb.tip_W[k]);
    v2 += (ea.tip_v_W[k] - eb.tip_v_W[k]) * (ea.tip_v_W[k] - eb.tip_v_W[k]);
    dot -= ea.tip_axis_W[k] * eb.tip_axis_W[k];
  }
  const double m_a = mag_coil_moment(&b->p.cp, +1, b->ef.agent[0].port[0].coil.i_A),
               m_b = mag_coil_moment(&b->p.cp, -1, b->ef.agent[1].port[2].coil.i_A);
  printf("  distance %.4f m, misalignment %.1f deg, relative speed %.4f m/s, moments %.3f %.3f\n",
         sqrt(d2), acos(fmin(1.0, dot)) * 180.0 / M_PI, sqrt(v2), m_a, m_b);
  /* facing axes: opposite signed moments along them attract */
  return sqrt(d2) <= b->p.dp.capture_dist_m && acos(fmin(1.0, dot)) <= b->p.dp.capture_angle_rad &&
         sqrt(v2) < b->p.dp.capture_speed_mps && m_a * m_b < 0.0;
}

/* Misaligned beyond capture_angle_rad, closing faster than
 * capture_speed_mps, or repelling: no capture; within every tolerance:
 * capture (the decision agrees with the tolerances measured). */
static void capture_tolerances(void) {
  struct {
    double yaw_deg, v_mps, coil_b_A;
    int capture;
  } c[] = {{0, 0, 0, 1}, {10, 0, 0, 1}, {30, 0, 0, 0}, {0, 0.10, 0, 0}, {0, 0, -1.6, 0}};
  for (int i = 0; i < 5; i++) {
    bench b;
    bench_make(&b, pair_yaml, 1.0, 0.008, c[i].yaw_deg * M_PI / 180.0, c[i].v_mps);
    b.coil_A[1][2] = c[i].coil_b_A;
    b.ef.agent[1].port[2].coil.i_A = c[i].coil_b_A; /* already there: reversed, it repels */
    bench_step(&b, 0.0);
    printf("yaw %.0f deg, %.2f m/s, coil %.1f A: %d capture(s)\n", c[i].yaw_deg, c[i].v_mps,
           c[i].coil_b_A, count(WEV_CAPTURE));
    SD_CHECK(within_tolerances(&b) == c[i].capture);
    SD_CHECK(count(WEV_CAPTURE) == c[i].capture);
    SD_CHECK(c[i].capture ? latched_pair(&b) : unlatched(&b));
    bench_free(&b);
  }
}

/* ---- latches ------------------------------------------------------------- */

/* Latched at full extension (the booms' stops carry the pull), 2 pulled
 * along +x by F.  Below the holding force the latch holds, and its load
 * over the pull is what moves 1 (the momentum balance: 1's momentum gained
 * = the latch's impulse + the magnets' on its tip; about F m_1 / (m_1 +
 * m_2) on average); beyond it, it slips and breaks away after slip_s, on
 * both sides at once. */
static void breakaway_over_the_limit(void) {
  const double forces[] = {10.0, 60.0};
  for (int f = 0; f < 2; f++) {
    bench b;
    bench_make(&b, pair_yaml, -1.0, 0.005, 0.0, 0.0);
    bench_step(&b, 0.0);
    SD_CHECK(latched_pair(&b));
    double m1, m2, c[3], I[3][3], p0[3], p1[3], L[3];
    veh_mass_properties(&b.scn.vehicle, 1, &m1, c, I);
    veh_mass_properties(&b.scn.vehicle, 3, &m2, c, I);
    const double share = forces[f] * m1 / (m1 + m2);
    SD_CHECK(phys_get_momentum(b.phys, 0, p0, L) == 0);
    const double J0 = b.ef.agent[0].port[0].latch_impulse_Ns;
    double J_mag = 0.0;
    int broke_at = -1, k = 0;
    for (; k < 100 && broke_at < 0; k++) {
      bench_step(&b, forces[f]);
      J_mag += b.ef.agent[0].port[0].mag_F_W[0] / HZ;
      if (count(WEV_BREAKAWAY)) broke_at = k;
      SD_CHECK(b.ef.agent[1].port[2].latch_load_N == b.ef.agent[0].port[0].latch_load_N);
    }
    SD_CHECK(phys_get_momentum(b.phys, 0, p1, L) == 0);
    const double J = b.ef.agent[0].port[0].latch_impulse_Ns - J0;
    printf("pull %.0f N: share %.3f N, latch impulse %.4f N s (mean %.3f N), 1's momentum %.4f less "
           "the magnets' %.4f N s, breakaway at step %d\n", forces[f], share, J, J * HZ / k,
           p1[0] - p0[0], J_mag, broke_at);
    if (share < b.p.dp.hold_N) {
      SD_CHECK(broke_at < 0 && latched_pair(&b));
      SD_CHECK_NEAR(J, p1[0] - p0[0] - J_mag, 0.01 * J);
      SD_CHECK(J * HZ / k < share && J * HZ / k > 0.5 * share);
      SD_CHECK(b.ef.agent[1].port[2].latch_impulse_Ns == b.ef.agent[0].port[0].latch_impulse_Ns);
    } else {
      SD_CHECK(broke_at >= (int)(b.p.dp.slip_s * HZ) - 1 && broke_at < 50);
      SD_CHECK(unlatched(&b) && count(WEV_BREAKAWAY) == 1);
      const wev *e = &ev[n_ev - 1];
      SD_CHECK(e->kind == WEV_BREAKAWAY && e->agent == 1 && e->port == 0 && e->peer == 2 &&
               e->peer_port == 2 && strstr(e->detail, "holding limit") != NULL);
      SD_CHECK(b.ef.agent[0].port[0].latch_max_N >= b.p.dp.hold_N * 0.99);
    }
    bench_free(&b);
  }
}

/* A latched cubesat's coil driven to the cancel current: once the magnet
 * is down to release_frac of the permanent one the latch lets go (not at
 * once: the coil's current loop takes its time), no collision. */
static void unlatch_when_cancelled(void) {
  bench b;
  bench_make(&b, pair_yaml, 1.0, 0.005, 0.0, 0.0);
  bench_step(&b, 0.0);
  SD_CHECK(latched_pair(&b));
  b.coil_A[0][0] = mag_coil_cancel_current_A(&b.p.cp);
  int at = -1;
  for (int k = 0; k < 100 && at < 0; k++) {
    bench_step(&b, 0.0);
    if (count(WEV_UNLATCH)) at = k;
  }
  dock_tip t;
  eff_tip_now(&b.ef, &b.p, b.phys, 0, &t, 0);
  printf("cancelled: unlatched after %d steps, moment %.3g A m^2\n", at + 1, t.m_Am2);
  SD_CHECK(at >= 2 && unlatched(&b));
  SD_CHECK(fabs(t.m_Am2) < b.p.dp.release_frac * b.p.cp.m_perm_Am2);
  for (int k = 0; k < 30; k++) bench_step(&b, 0.0);
  SD_CHECK(count(WEV_COLLISION) == 0 && count(WEV_UNLATCH) == 1 && count(WEV_CAPTURE) == 1);
  bench_free(&b);
}

/* ---- collisions ----------------------------------------------------------- */

/* Tips that touch closing too fast to capture: attracting, a capture in
 * progress (no collision); one magnet reversed (repelling), a collision. */
static void touching_tips_attracting_or_not(void) {
  for (int repel = 0; repel < 2; repel++) {
    bench b;
    bench_make(&b, pair_yaml, 1.0, 0.008, 0.0, 0.3);
    b.coil_A[1][2] = b.ef.agent[1].port[2].coil.i_A = repel ? -1.6 : 0.0;
    int tip_contacts = 0, before_capture = 1, touched_free = 0;
    for (int k = 0; k < 30; k++) {
      bench_step(&b, 0.0);
      before_capture &= count(WEV_CAPTURE) == 0;
      const phys_contact *c;
      size_t n = 0;
      SD_CHECK(phys_contacts(b.phys, &c, &n) == 0);
      for (size_t j = 0; j < n; j++) tip_contacts += c[j].tip_a && c[j].tip_b;
      touched_free |= n > 0 && before_capture;
    }
    printf("%s: %d tip contacts (before a capture: %d), %d collision(s), %d capture(s)\n",
           repel ? "repelling" : "attracting", tip_contacts, touched_free, count(WEV_COLLISION),
           count(WEV_CAPTURE));
    SD_CHECK(tip_contacts > 0 && touched_free);
    SD_CHECK(count(WEV_COLLISION) == repel);
    bench_free(&b);
  }
}

/* Two buses pushed into each other, pulled apart, pushed again: one
 * collision each time they start touching (not each step they touch),
 * counted on both. */
static void collision_counted_once_per_touch(void) {
  bench b;
  bench_make(&b, buses_yaml, 0.0, -1.0, 0.0, 0.0);
  int touching_steps = 0, starts = 0, was = 0;
  for (int phase = 0; phase < 3; phase++) {
    const double F = phase == 1 ? 2.0 : -2.0; /* on 2 along x: toward 1, away, toward */
    for (int k = 0; k < (phase == 1 ? 150 : 400); k++) {
      bench_step(&b, F);
      const phys_contact *c;
      size_t n = 0;
      SD_CHECK(phys_contacts(b.phys, &c, &n) == 0);
      touching_steps += n > 0;
      starts += n > 0 && !was;
      was = n > 0;
    }
    printf("phase %d: %d collision(s), %d touches, %d steps touching\n", phase, count(WEV_COLLISION),
           starts, touching_steps);
    SD_CHECK(count(WEV_COLLISION) == starts);
  }
  SD_CHECK(starts >= 2 && touching_steps > starts);
  SD_CHECK(b.ef.agent[0].collisions == starts && b.ef.agent[1].collisions == starts);
  const wev *e = &ev[0];
  SD_CHECK(e->pair && e->agent == 1 && e->port == -1 && e->peer == 2 && e->peer_port == -1);
  SD_CHECK(strncmp(e->detail, "bus against bus at ", 19) == 0);
  bench_free(&b);
}

/* ---- the state digest ------------------------------------------------------ */

/* The bits of every body's pose, twist and joints (what the digest hashed
 * before it covered latches and frozen ports), to show that two states
 * differ only in what is tested. */
static int same_motion(const phys_world *a, const phys_world *b) {
  for (size_t i = 0; i < 2; i++) {
    phys_body_state sa, sb;
    SD_CHECK(phys_get_state(a, i, &sa) == 0 && phys_get_state(b, i, &sb) == 0);
    if (memcmp(sa.r, sb.r, sizeof sa.r) || memcmp(sa.q, sb.q, sizeof sa.q) ||
        memcmp(sa.v, sb.v, sizeof sa.v) || memcmp(sa.w_B, sb.w_B, sizeof sa.w_B))
      return 0;
    for (int k = 0; k < (i == 0 ? 1 : 3); k++) {
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_state(a, i, k, &ea) == 0 && phys_get_ehs_state(b, i, k, &eb) == 0);
      if (ea.q3 != eb.q3 || ea.q2 != eb.q2 || ea.x != eb.x || ea.q3d != eb.q3d ||
          ea.q2d != eb.q2d || ea.xd != eb.xd)
        return 0;
    }
  }
  return 1;
}

/* Two worlds alike in every pose, twist and joint but one latch: the
 * physics' digest and the end effectors' both differ; and so when only a
 * latch's slip timer differs. */
static void digest_covers_latches(void) {
  bench a, b;
  bench_make(&a, pair_yaml, 1.0, 0.005, 0.0, 0.0);
  bench_make(&b, pair_yaml, 1.0, 0.005, 0.0, 0.0);
  bench_step(&a, 0.0);
  bench_step(&b, 0.0);
  SD_CHECK(latched_pair(&a) && latched_pair(&b));
  SD_CHECK(phys_digest(a.phys, 1) == phys_digest(b.phys, 1) && eff_digest(&a.ef, 1) == eff_digest(&b.ef, 1));
  /* b lets go of the latch (no step: nothing moves) */
  SD_CHECK(phys_unlatch(b.phys, b.ef.agent[0].port[0].latch_id) == 0);
  SD_CHECK(same_motion(a.phys, b.phys));
  SD_CHECK(phys_digest(a.phys, 1) != phys_digest(b.phys, 1));
  for (int i = 0; i < 2; i++)
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) {
      eff_port *x = &b.ef.agent[i].port[k];
      x->latch_id = -1, x->latch_peer = 0, x->latch_peer_port = -1;
    }
  b.ef.agent[0].latched = b.ef.agent[1].latched = 0;
  SD_CHECK(eff_digest(&a.ef, 1) != eff_digest(&b.ef, 1));
  /* a latch a step nearer breaking away */
  const uint64_t h = eff_digest(&a.ef, 1);
  a.ef.agent[0].port[0].latch_slip_s += 0.01;
  SD_CHECK(eff_digest(&a.ef, 1) != h);
  printf("latched vs not: phys digests %016llx %016llx\n", (unsigned long long)phys_digest(a.phys, 1),
         (unsigned long long)phys_digest(b.phys, 1));
  bench_free(&a);
  bench_free(&b);
}

/* A port frozen at rest steps otherwise but every getter reads the same:
 * the digest still tells the two apart. */
static void digest_covers_frozen_ports(void) {
  bench a, b;
  bench_make(&a, pair_yaml, 1.0, 0.5, 0.0, 0.0);
  bench_make(&b, pair_yaml, 1.0, 0.5, 0.0, 0.0);
  SD_CHECK(phys_digest(a.phys, 1) == phys_digest(b.phys, 1));
  SD_CHECK(phys_freeze_ports(b.phys, 1, 0x2u) == 0);
  unsigned m = 0;
  SD_CHECK(phys_frozen_ports(b.phys, 1, &m) == 0 && m == 0x2u);
  SD_CHECK(same_motion(a.phys, b.phys));
  SD_CHECK(phys_digest(a.phys, 1) != phys_digest(b.phys, 1));
  bench_free(&a);
  bench_free(&b);
}

/* Wheel momentum and a brake's hold point decide the future: each alone
 * changes the actuators' digest. */
static void digest_covers_wheels_and_brakes(void) {
  plant_agent_params ap[1];
  memset(ap, 0, sizeof ap);
  ap[0].n_ehs = 2;
  plant_params pp;
  memset(&pp, 0, sizeof pp);
  pp.n = 1;
  pp.agent = ap;
  plant a, b;
  SD_CHECK(plant_init(&a, &pp) == 0 && plant_init(&b, &pp) == 0);
  SD_CHECK(plant_digest(&a, 1) == plant_digest(&b, 1));
  b.agent[0].as.h_B[2] = 1e-6;
  SD_CHECK(plant_digest(&a, 1) != plant_digest(&b, 1));
  b.agent[0].as.h_B[2] = 0.0;
  SD_CHECK(plant_digest(&a, 1) == plant_digest(&b, 1));
  b.agent[0].ehs_as[1].holding = 1;
  SD_CHECK(plant_digest(&a, 1) != plant_digest(&b, 1));
  a.agent[0].ehs_as[1].holding = 1;
  a.agent[0].ehs_as[1].hold[2] = 0.1;
  SD_CHECK(plant_digest(&a, 1) != plant_digest(&b, 1));
  plant_fini(&a);
  plant_fini(&b);
}

/* ---- faults ---------------------------------------------------------------- */

/* The magnets' wrench of tip k after one eff_magnets at the bench's time. */
static void magnets_now(bench *b) {
  b->t_ns += (int64_t)(1e9 / HZ);
  SD_CHECK(eff_magnets(&b->ef, &b->p, b->phys, (const double(*)[VEH_MAX_EHS_PORTS])b->coil_A, b->t_ns) == 0);
}

/* Dead: the tip exerts and feels no magnetic force or torque (its moment
 * is 0 and the pair model is linear in each moment), so its partner feels
 * only the others; weak: its pair's force scaled by the factor (linear in
 * that one moment), the other pairs unchanged. */
static void magnet_dead_and_weak(void) {
  bench t, d, w;
  bench_make(&t, pair_yaml, 1.0, 0.03, 0.0, 0.0); /* fault-free twin, 3 cm apart: no capture */
  bench_make(&d, pair_yaml, 1.0, 0.03, 0.0, 0.0);
  bench_make(&w, pair_yaml, 1.0, 0.03, 0.0, 0.0);
  const double f = 0.35;
  SD_CHECK(eff_set_magnet_fault(&d.ef, &d.p, 1, 2, EFF_MAG_DEAD, 0.0) == 0);
  SD_CHECK(eff_set_magnet_fault(&w.ef, &w.p, 1, 2, EFF_MAG_WEAK, f) == 0);
  magnets_now(&t), magnets_now(&d), magnets_now(&w);
  const int k12 = eff_tip_index(&t.ef, 1, 2);
  /* the pair (1's port 0, 2's port 2) alone, as the twin has it */
  double Fp[3], ta[3], tb[3];
  SD_CHECK(mag_pair_wrench(&t.p.mp, &t.ef.tips[0], &t.ef.tips[k12], Fp, ta, tb) == 0);
  const double *F0t = t.ef.agent[0].port[0].mag_F_W, *F0d = d.ef.agent[0].port[0].mag_F_W,
               *F0w = w.ef.agent[0].port[0].mag_F_W;
  const double *F2t = t.ef.agent[1].port[2].mag_F_W, *F2d = d.ef.agent[1].port[2].mag_F_W,
               *F2w = w.ef.agent[1].port[2].mag_F_W;
  printf("pair force %.4g N; on 2's port 2: twin %.4g, dead %.4g, weak %.2f %.4g N; on 1's port 0: twin %.4g, "
         "dead %.4g N\n", Fp[0], F2t[0], F2d[0], f, F2w[0], F0t[0], F0d[0]);
  SD_CHECK(fabs(Fp[0]) > 0.01);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(F2d[i] == 0.0 && d.ef.tip_wr[k12].tau_W[i] == 0.0);
    SD_CHECK_NEAR(F0d[i], F0t[i] + Fp[i], 1e-12 * (1.0 + fabs(Fp[i])));    /* F on a = -F_b */
    SD_CHECK_NEAR(F2w[i], f * F2t[i], 1e-12 * (1.0 + fabs(F2t[i])));        /* its one partner */
    SD_CHECK_NEAR(F0w[i], F0t[i] + (1.0 - f) * Fp[i], 1e-12 * (1.0 + fabs(Fp[i])));
    SD_CHECK_NEAR(w.ef.tip_wr[k12].tau_W[i], f * t.ef.tip_wr[k12].tau_W[i], 1e-15);
  }
  /* the others of 2 are untouched by either fault */
  SD_CHECK(memcmp(d.ef.agent[1].port[0].mag_F_W, t.ef.agent[1].port[0].mag_F_W, 3 * sizeof(double)) == 0);
  /* and the field it puts at a magnetometer is 0 */
  const double x_W[3] = {0.5, 0.3, 0.1};
  double Bt[3], Bd[3], Bp[3];
  SD_CHECK(mag_field_at(&t.ef.grid, &t.p.mp, t.ef.tips, t.ef.n_tips, x_W, Bt) == 0);
  SD_CHECK(mag_field_at(&d.ef.grid, &d.p.mp, d.ef.tips, d.ef.n_tips, x_W, Bd) == 0);
  double m_W[3], r[3];
  for (int i = 0; i < 3; i++)
    m_W[i] = t.ef.tips[k12].m_Am2 * t.ef.tips[k12].u_W[i], r[i] = x_W[i] - t.ef.tips[k12].p_W[i];
  SD_CHECK(mag_dipole_field(m_W, r, Bp) == 0);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(Bd[i], Bt[i] - Bp[i], 1e-12 * fabs(Bt[i]) + 1e-18);
  /* the digest tells the faults apart, and a weak magnet's factor */
  const uint64_t hw = eff_digest(&w.ef, 1);
  SD_CHECK(eff_digest(&t.ef, 1) != hw && eff_digest(&d.ef, 1) != hw && eff_digest(&t.ef, 1) != eff_digest(&d.ef, 1));
  SD_CHECK(eff_set_magnet_fault(&w.ef, &w.p, 1, 2, EFF_MAG_WEAK, 0.5) == 0 && eff_digest(&w.ef, 1) != hw);
  SD_CHECK(eff_set_magnet_fault(&w.ef, &w.p, 1, 2, EFF_MAG_OK, 0.0) == 0 && eff_digest(&w.ef, 1) == eff_digest(&t.ef, 1));
  SD_CHECK(eff_set_magnet_fault(&d.ef, &d.p, 1, 2, EFF_MAG_WEAK, 1.5) == EFF_EINVAL);
  SD_CHECK(eff_set_magnet_fault(&d.ef, &d.p, 1, 3, EFF_MAG_DEAD, 0.0) == EFF_EINVAL); /* 2 has ports 0..2 */
  SD_CHECK(eff_set_magnet_fault(&d.ef, &d.p, 2, 0, EFF_MAG_DEAD, 0.0) == EFF_EINVAL);
  bench_free(&t), bench_free(&d), bench_free(&w);
}

/* A latched tip whose magnet dies lets go as a cancelled one would, and a
 * dead tip captures nothing. */
static void magnet_dead_releases(void) {
  bench b;
  bench_make(&b, pair_yaml, 1.0, 0.005, 0.0, 0.0);
  bench_step(&b, 0.0);
  SD_CHECK(latched_pair(&b));
  SD_CHECK(eff_set_magnet_fault(&b.ef, &b.p, 0, 0, EFF_MAG_DEAD, 0.0) == 0);
  for (int k = 0; k < 50; k++) bench_step(&b, 0.0);
  SD_CHECK(unlatched(&b) && count(WEV_UNLATCH) == 1 && count(WEV_CAPTURE) == 1);
  const wev *e = &ev[n_ev - 1];
  for (int i = 0; i < n_ev; i++)
    if (ev[i].kind == WEV_UNLATCH) e = &ev[i];
  SD_CHECK(strncmp(e->detail, "magnet fault", 12) == 0);
  printf("dead magnet while latched: %s\n", e->detail);
  bench_free(&b);
}

/* Stuck on: the coil goes to +i_max whatever is requested (the opposite
 * limit here), along its circuit's response (tau_loop 20 ms). */
static void magnet_stuck_on(void) {
  bench b;
  bench_make(&b, pair_yaml, 1.0, 0.5, 0.0, 0.0);
  b.coil_A[0][0] = -b.p.cp.i_max_A;
  SD_CHECK(eff_set_magnet_fault(&b.ef, &b.p, 0, 0, EFF_MAG_STUCK_ON, 0.0) == 0);
  double i1 = 0.0;
  for (int k = 0; k < 100; k++) {
    magnets_now(&b);
    if (k == 1) i1 = b.ef.agent[0].port[0].coil.i_A;
  }
  const double i = b.ef.agent[0].port[0].coil.i_A;
  printf("stuck on, -i_max requested: %.4f A after 20 ms, %.6f A after 1 s (i_max %.2f A)\n", i1, i,
         b.p.cp.i_max_A);
  SD_CHECK(i1 > 0.3 && i1 < b.p.cp.i_max_A); /* on its way, not at once */
  SD_CHECK_NEAR(i, b.p.cp.i_max_A, 1e-9);
  SD_CHECK(b.ef.agent[1].port[2].coil.i_A == 0.0); /* only that port */
  /* cleared: the request again */
  SD_CHECK(eff_set_magnet_fault(&b.ef, &b.p, 0, 0, EFF_MAG_OK, 0.0) == 0);
  for (int k = 0; k < 100; k++) magnets_now(&b);
  SD_CHECK_NEAR(b.ef.agent[0].port[0].coil.i_A, -b.p.cp.i_max_A, 1e-9);
  bench_free(&b);
}

/* Release: the latch opens at once (an unlatch event saying so, both
 * sides), the two tips, still touching and attracting, do not capture
 * before inhibit_s, then do; no collision meanwhile. */
static void release_inhibits_capture(void) {
  bench b;
  bench_make(&b, pair_yaml, 1.0, 0.005, 0.0, 0.0);
  bench_step(&b, 0.0);
  SD_CHECK(latched_pair(&b));
  const double inhibit_s = 0.5;
  int opened = 0;
  const int64_t t0 = b.t_ns;
  const uint64_t h0 = eff_digest(&b.ef, 1);
  SD_CHECK(eff_release(&b.ef, b.phys, 1, 2, t0, inhibit_s, &sink, &opened) == 0 && opened == 1);
  SD_CHECK(unlatched(&b) && count(WEV_UNLATCH) == 1);
  const wev *e = &ev[n_ev - 1];
  printf("release: %s\n", e->detail);
  SD_CHECK(e->kind == WEV_UNLATCH && e->agent == 2 && e->port == 2 && e->peer == 1 && e->peer_port == 0);
  SD_CHECK(strncmp(e->detail, "release fault", 13) == 0);
  SD_CHECK(eff_digest(&b.ef, 1) != h0);
  /* the inhibit alone decides the future: without it, another digest */
  const uint64_t h1 = eff_digest(&b.ef, 1);
  eff_port *xa = &b.ef.agent[0].port[0], *xb = &b.ef.agent[1].port[2];
  const int64_t until = xa->inhibit_until_ns;
  SD_CHECK(xb->inhibit_until_ns == until && until == t0 + (int64_t)llround(inhibit_s * 1e9));
  xa->inhibit_until_ns = xb->inhibit_until_ns = 0; /* none */
  SD_CHECK(eff_digest(&b.ef, 1) != h1);
  xa->inhibit_until_ns = xb->inhibit_until_ns = until + 1; /* one a nanosecond longer */
  SD_CHECK(eff_digest(&b.ef, 1) != h1);
  xa->inhibit_until_ns = xb->inhibit_until_ns = until;
  int captured_at = -1;
  double d_min = 1.0;
  for (int k = 0; k < 100 && captured_at < 0; k++) {
    bench_step(&b, 0.0);
    d_min = fmin(d_min, tip_dist(&b));
    if (count(WEV_CAPTURE) == 2) captured_at = k;
  }
  const double t_cap = (double)(b.t_ns - t0) * 1e-9;
  printf("recaptured %.3f s after the release (inhibit %.2f s), tips within %.4f m meanwhile\n", t_cap,
         inhibit_s, d_min);
  SD_CHECK(captured_at >= 0 && t_cap >= inhibit_s - 1e-9 && t_cap <= inhibit_s + 0.05);
  SD_CHECK(d_min <= b.p.dp.capture_dist_m); /* it could have captured: only the inhibit kept it */
  SD_CHECK(latched_pair(&b) && count(WEV_COLLISION) == 0);
  /* a port that holds no latch: nothing opens */
  SD_CHECK(eff_release(&b.ef, b.phys, 1, 0, b.t_ns, 1.0, &sink, &opened) == 0 && opened == 0);
  SD_CHECK(eff_release(&b.ef, b.phys, 1, 3, b.t_ns, 1.0, &sink, &opened) == EFF_EINVAL);
  bench_free(&b);
}

SD_TEST_MAIN(SD_CASE(magnets_sum_foreign_pairs), SD_CASE(capture_within_distance),
             SD_CASE(capture_tolerances), SD_CASE(breakaway_over_the_limit),
             SD_CASE(unlatch_when_cancelled), SD_CASE(touching_tips_attracting_or_not),
             SD_CASE(collision_counted_once_per_touch),
             SD_CASE(digest_covers_latches), SD_CASE(digest_covers_frozen_ports),
             SD_CASE(digest_covers_wheels_and_brakes), SD_CASE(magnet_dead_and_weak),
             SD_CASE(magnet_dead_releases), SD_CASE(magnet_stuck_on), SD_CASE(release_inhibits_capture))
