/* test_fsw.c — the agent's flight software (agents/fsw/fsw.h) driven
 * directly on scripted sensors and partner statuses, no DDS.
 *
 * The expectations come from the design and the physics, never from the
 * flight software's own output: the bus controller's gains from their
 * definition (ctrl.h: position wn 0.05 rad/s, critically damped, ki =
 * kp wn / 10), the drives' reactions on the bus from eq. 1's virtual work
 * and the EHS geometry (ehs_geom.h), the keeping law from ctrl.h
 * (w = 2 pi / 600 s, zeta = 1), the port modes and the guidance's modes
 * from tasks.h and guid.h.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "ehs_geom.h"
#include "fsw.h"
#include "fsw_priv.h" /* fsw__gate_partner */
#include "sd_test.h"
#include "vec.h"
#include "vehicle.h"

#define TICK_NS 100000000LL /* control_hz 10 */
#define DT_S 0.1

/* ---- rigs ------------------------------------------------------------------ */

static scn_scenario parse(const char *yaml) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  if (scn_parse(&s, yaml, strlen(yaml), "test", err) != SCN_OK) {
    fprintf(stderr, "scenario: %s\n", err);
    abort();
  }
  return s;
}

/* Cubesat 1 with one EHS port at the origin, and cubesat 2 beside it; no orbit. */
static const char *const ONE =
    "name: fsw-one\nseed: 1\nduration_s: 100\nnavigation: truth\n"
    "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [10, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
    "tasks:\n  - {t: 0, agent: 2, goto: {pose: [10, 0, 0, 0, 0, 0], duration_s: 10}}\n";

static ehs_geom geom_of(const scn_scenario *s) {
  ehs_geom g;
  ehs_geom_for_mass(&g, s->vehicle.ehs_mass_kg);
  return g;
}

static double y_of_x(const ehs_geom *g, double x) {
  double y = 0.0;
  if (ehs_y_of_x(g, x, &y) != 0) abort();
  return y;
}

static double folded_mass(const scn_scenario *s, int ports) {
  double m, com[3], I[3][3];
  veh_mass_properties(&s->vehicle, ports, &m, com, I);
  return m;
}

/* Sensors at `pose` (x y z roll pitch yaw), at rest, every port's joints
 * at J3 = J2 = 0 and extension x_m, nothing latched. */
static void sensors(fsw_in *in, int64_t tick, const double pose[6], const ehs_geom *g, double x_m) {
  memset(in, 0, sizeof *in);
  in->tick = tick;
  in->t_ns = tick * TICK_NS;
  memcpy(in->r_LVLH, pose, 3 * sizeof(double));
  att_quat_from_euler(pose + 3, in->q_LVLH_B);
  for (int p = 0; p < FSW_MAX_PORTS; p++) {
    in->ehs_y_m[p] = y_of_x(g, x_m);
    in->latch_peer_port[p] = -1;
    in->tip_dist_m[p] = -1.0;
  }
}

static fsw_state *new_fsw(const fsw_params *p, const tsk_task *tasks, size_t n, const gd_role *role) {
  fsw_state *s = malloc(sizeof *s);
  const fsw_plan plan = {.tasks = tasks, .n_tasks = n, .role = role};
  const int rc = fsw_init(s, p, &plan);
  if (rc != FSW_OK) {
    fprintf(stderr, "fsw_init: %s (%s)\n", fsw_strerror(rc), fsw_why(s));
    abort();
  }
  return s;
}

static void del_fsw(fsw_state *s) {
  fsw_fini(s);
  free(s);
}

static tsk_task capture_task(int port, int32_t partner, int partner_port, double current_A) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.kind = TSK_CAPTURE;
  t.port = port;
  t.partner = partner;
  t.partner_port = partner_port;
  t.current_A = current_A;
  return t;
}

/* ---- latched hold ------------------------------------------------------------ */

/* A cubesat latched after its capture holds: the port compliant (not
 * braked, no effort at the anchor), the coil at the capture's current, the
 * position loop without integral action (the force the same every tick,
 * kp + ki dt times the offset), the attitude held where it was when the
 * latch was made (no torque although the pose's yaw is 0.05 rad off the
 * plan).  Without the latch the same offsets give a restoring torque and a
 * force that grows with the integral. */
static void latched_hold(void) {
  scn_scenario scn = parse(ONE);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 1};
  const double m = folded_mass(&scn, 1);
  const double wn = 0.05, kp = m * wn * wn, ki = kp * wn / 10.0; /* ctrl.h */
  const double dx = 0.01; /* [m] the bus 1 cm off its reference along x */
  const double pose[6] = {dx, 0, 0, 0, 0, 0.05};
  for (int latched = 0; latched <= 1; latched++) {
    const tsk_task cap = capture_task(0, 2, 2, 0.5);
    fsw_state *s = new_fsw(&p, latched ? &cap : NULL, latched ? 1 : 0, NULL);
    static fsw_out out;
    double f2 = 0.0, f_last = 0.0, t52 = 0.0;
    const int n = 100;
    for (int k = 0; k < n; k++) {
      fsw_in in;
      double at[6];
      memcpy(at, pose, sizeof at);
      if (latched && k >= 50) at[5] += 0.01; /* the latched structure turned by 0.01 rad */
      sensors(&in, k, at, &g, 1.0);
      if (latched) {
        in.latched[0] = 1;
        in.latch_peer[0] = 2;
        in.latch_peer_port[0] = 2;
      }
      SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
      const fsw_command *c = &out.cmd;
      for (int i = 0; i < 3; i++) {
        SD_CHECK(fabs(c->force_B[i]) <= scn.vehicle.thrust_max_N);
        SD_CHECK(fabs(c->torque_B[i]) <= scn.vehicle.torque_max_Nm);
      }
      if (k < 2) continue; /* the capture ends at the first tick; hold from then on */
      double f_L[3]; /* the thrust in LVLH: the position loop's axes */
      att_rotate(in.q_LVLH_B, c->force_B, f_L);
      if (k == 2) f2 = f_L[0];
      f_last = f_L[0];
      SD_CHECK_NEAR(f_L[1], 0.0, 1e-15);
      SD_CHECK_NEAR(f_L[2], 0.0, 1e-15);
      if (latched) {
        SD_CHECK(out.status.mode == FSW_MODE_HOLD);
        SD_CHECK(out.status.task_index == 0);
        SD_CHECK(out.status.latched_mask == 1);
        SD_CHECK(c->ehs_braked[0] == 0); /* compliant, never braked against the latch */
        SD_CHECK_NEAR(c->ehs_f_y_N[0], 0.0, 1e-12); /* at the anchor, at rest: no effort */
        SD_CHECK_NEAR(c->ehs_tau2_Nm[0], 0.0, 1e-12);
        SD_CHECK_NEAR(c->ehs_tau3_Nm[0], 0.0, 1e-12);
        SD_CHECK_NEAR(c->coil_i_A[0], 0.5, 0.0);
        if (k < 50) { /* the yaw of the moment of the latch is the reference: no torque */
          for (int i = 0; i < 3; i++) SD_CHECK_NEAR(c->torque_B[i], 0.0, 1e-12);
        } else { /* back toward it, without integral action: the same torque every tick */
          SD_CHECK(c->torque_B[2] < -1e-4);
          if (k == 52) t52 = c->torque_B[2];
          if (k > 52) SD_CHECK_NEAR(c->torque_B[2], t52, 1e-15);
        }
        /* P plus one tick of integral, every tick */
        SD_CHECK_NEAR(f_L[0], -(kp + ki * DT_S) * dx, 1e-12 * kp * dx);
      } else {
        SD_CHECK(out.status.mode == FSW_MODE_IDLE);
        SD_CHECK(c->ehs_braked[0] == 1);
        SD_CHECK(c->torque_B[2] < -1e-3); /* back toward yaw 0 */
      }
    }
    if (latched)
      SD_CHECK_NEAR(f_last, f2, 1e-15); /* no integral action */
    else /* the integral grows by dx dt a tick */
      SD_CHECK_NEAR(f_last - f2, -ki * (n - 3) * DT_S * dx, 1e-3 * ki * (n - 3) * DT_S * dx);
    del_fsw(s);
  }
  /* far off the reference the latched bus is still bounded by the thrusters */
  {
    const tsk_task cap = capture_task(0, 2, 2, 0.5);
    fsw_state *s = new_fsw(&p, &cap, 1, NULL);
    static fsw_out out;
    const double far[6] = {10.0, -10.0, 5.0, 0, 0, 0.5};
    for (int k = 0; k < 20; k++) {
      fsw_in in;
      sensors(&in, k, far, &g, 1.0);
      in.latched[0] = 1;
      in.latch_peer[0] = 2;
      in.latch_peer_port[0] = 2;
      SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
      for (int i = 0; i < 3; i++) {
        SD_CHECK(fabs(out.cmd.force_B[i]) <= scn.vehicle.thrust_max_N);
        SD_CHECK(fabs(out.cmd.torque_B[i]) <= scn.vehicle.torque_max_Nm);
      }
    }
    SD_CHECK(out.status.mode == FSW_MODE_HOLD);
    del_fsw(s);
  }
  scn_free(&scn);
}

/* ---- the reaction feed-forward --------------------------------------------- */

/* A port tracking an EHS task mid-profile: whatever the joint controllers
 * command (F_y on the bar, tau2, tau3), the bus at its reference gets
 * exactly the force and torque that cancel the drives' reactions on it:
 * F = F_x d and T = tau2 a2 + tau3 a3 + (C - COM) x F_x d, with F_x from
 * the virtual work of eq. 1 (F_x dx = F_y dy, dx/dy by a central
 * difference of x(y)).  The bus, thrust and wheel torque included, then
 * feels no net force or torque from moving its boom. */
static void reaction_feedforward(void) {
  scn_scenario scn = parse(ONE);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 1};
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.kind = TSK_EHS;
  t.T_ns = 200 * 1000000000LL; /* slow: the joints stay near the reference */
  t.port = 0;
  t.joints = TSK_J2 | TSK_J3 | TSK_X;
  t.j2_rad = 0.4;
  t.j3_rad = -0.3;
  t.x_m = 2.5;
  t.ctrl = EHS_CTRL_GAIN_SCHEDULED;
  t.tol_m = 0.02;
  t.tol_rad = 0.01;
  fsw_state *s = new_fsw(&p, &t, 1, NULL);
  static fsw_out out;
  const double pose[6] = {0, 0, 0, 0, 0, 0};
  double com[3], I[3][3], m, C[3];
  veh_mass_properties(&scn.vehicle, 1, &m, com, I);
  veh_ehs_box_centre(&scn.vehicle, 0, C);
  int checked = 0;
  for (int64_t k = 0; k <= 100; k += 10) { /* 0 .. 10 s: joints lagging the reference */
    fsw_in in;
    sensors(&in, k, pose, &g, 1.0);
    in.ehs_q3_rad[0] = -0.01 * (double)k / 10.0;
    in.ehs_q2_rad[0] = 0.02 * (double)k / 10.0;
    in.ehs_y_m[0] = y_of_x(&g, ehs_x_folded(&g) + 0.01 + 0.002 * (double)k / 10.0);
    in.ehs_q2d_radps[0] = 0.01;
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    const fsw_command *c = &out.cmd;
    SD_CHECK(c->ehs_braked[0] == 0);
    if (k == 0) continue;
    SD_CHECK(c->ehs_f_y_N[0] != 0.0 && c->ehs_tau2_Nm[0] != 0.0 && c->ehs_tau3_Nm[0] != 0.0);
    const double y = in.ehs_y_m[0], h = 1e-7;
    const double dxdy = (ehs_x_of_y(&g, y + h) - ehs_x_of_y(&g, y - h)) / (2.0 * h);
    const double f_x = c->ehs_f_y_N[0] / dxdy;
    double a3[3], a2[3], d[3], arm[3], fd[3], mf[3];
    ehs_axes_B(0, in.ehs_q3_rad[0], in.ehs_q2_rad[0], a3, a2, d);
    for (int i = 0; i < 3; i++) {
      arm[i] = C[i] - com[i];
      fd[i] = f_x * d[i];
    }
    vec_cross(arm, fd, mf);
    for (int i = 0; i < 3; i++) {
      const double F = fd[i], T = c->ehs_tau2_Nm[0] * a2[i] + c->ehs_tau3_Nm[0] * a3[i] + mf[i];
      SD_CHECK(fabs(F) < scn.vehicle.thrust_max_N && fabs(T) < scn.vehicle.torque_max_Nm); /* not clamped */
      SD_CHECK_NEAR(c->force_B[i], F, 1e-6 * fabs(f_x) + 1e-15);
      SD_CHECK_NEAR(c->torque_B[i], T, 1e-6 * (fabs(f_x) + fabs(c->ehs_tau2_Nm[0]) + fabs(c->ehs_tau3_Nm[0])));
    }
    checked++;
  }
  SD_CHECK(checked == 10);
  del_fsw(s);
  /* a braked port (no task): nothing to cancel, the bus at rest commands nothing */
  s = new_fsw(&p, NULL, 0, NULL);
  fsw_in in;
  sensors(&in, 0, pose, &g, 1.0);
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
  SD_CHECK(out.cmd.ehs_braked[0] == 1);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(out.cmd.force_B[i] == 0.0);
    SD_CHECK(out.cmd.torque_B[i] == 0.0);
  }
  del_fsw(s);
  scn_free(&scn);
}

/* ---- a pair in lockstep (formation roles, partner statuses) ---------------- */

/* Two cubesats 10 m apart, each at its slot, one edge between agent 1's
 * port 0 and agent 2's port 2; the root (1) keeps the structure once
 * complete. */
static const char *const PAIR =
    "name: fsw-pair\nseed: 1\nduration_s: 2000\nnavigation: truth\n"
    "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [10, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
    "tasks:\n"
    "  - {t: 0, agent: 1, slot: {pose: [0, 0, 0, 0, 0, 0], transit_s: 60, approach_m: 0, root: true, keep: true}}\n"
    "  - {t: 0, agent: 2, slot: {pose: [10, 0, 0, 0, 0, 0], transit_s: 60, approach_m: 0, keep: true}}\n"
    "  - {t: 0, agent: 1, dock: {port: 0, partner: 2, partner_port: 2, type: tree-parent, j2_deg: 0, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100}}\n"
    "  - {t: 0, agent: 2, dock: {port: 2, partner: 1, partner_port: 0, type: tree-child, j2_deg: 0, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100}}\n";

/* Agent id's role from the scenario's slot and dock tasks (what the
 * orchestrator's Plan and the agent's codec make of them). */
static gd_role role_of(const scn_scenario *s, int32_t id) {
  gd_role r;
  memset(&r, 0, sizeof r);
  r.id = id;
  r.undock_ns = -1;
  for (size_t i = 0; i < s->n_tasks; i++) {
    const scn_task *t = &s->tasks[i];
    if (t->agent != id) continue;
    if (t->kind == SCN_TASK_SLOT) {
      r.t0_ns = llround(t->t_s * 1e9);
      memcpy(r.slot, t->slot.pose, sizeof r.slot);
      memcpy(r.approach_dir, t->slot.approach_dir, sizeof r.approach_dir);
      r.approach_m = t->slot.approach_m;
      r.transit_s = t->slot.transit_s;
      r.root = t->slot.root;
      r.keep = t->slot.keep;
    } else if (t->kind == SCN_TASK_DOCK) {
      gd_dock *d = &r.docks[r.n_docks++];
      d->port = t->dock.port;
      d->partner_id = t->dock.partner;
      d->partner_port = t->dock.partner_port;
      d->type = t->dock.type == SCN_DOCK_TREE_CHILD ? GD_EDGE_TREE_CHILD
                : t->dock.type == SCN_DOCK_TREE_PARENT ? GD_EDGE_TREE_PARENT
                                                       : GD_EDGE_CLOSING;
      d->j2_rad = t->dock.j2_deg * M_PI / 180.0;
      d->x_m = t->dock.extend_m;
      d->deploy_s = t->dock.deploy_s;
      d->capture_timeout_s = t->dock.timeout_s;
      d->current_A = t->dock.current_A;
    }
  }
  return r;
}

typedef struct pair {
  scn_scenario scn;
  ehs_geom g;
  fsw_params p[2];
  fsw_state *s[2];
  fsw_out out[2];
  fsw_peer_status last[2]; /* the statuses of the last tick stepped (the world's Link) */
  int64_t last_tick;
} pair;

static void pair_init(pair *w, const char *yaml, int roles, const tsk_task *tasks1, size_t n1,
                      const tsk_task *tasks2, size_t n2) {
  memset(w, 0, sizeof *w);
  w->scn = parse(yaml);
  w->g = geom_of(&w->scn);
  w->last_tick = -1;
  for (int i = 0; i < 2; i++) {
    w->p[i].scn = &w->scn;
    w->p[i].id = i + 1;
    const gd_role r = role_of(&w->scn, i + 1);
    w->s[i] = new_fsw(&w->p[i], i == 0 ? tasks1 : tasks2, i == 0 ? n1 : n2, roles ? &r : NULL);
  }
}

static void pair_fini(pair *w) {
  for (int i = 0; i < 2; i++) del_fsw(w->s[i]);
  scn_free(&w->scn);
}

static fsw_peer_status peer_of(const fsw_status *st, int32_t id, const fsw_in *in) {
  fsw_peer_status b;
  memset(&b, 0, sizeof b);
  b.agent = id;
  b.tick = in->tick;
  b.t_ns = in->t_ns;
  b.mode = st->mode;
  b.nav_truth = st->nav == NAV_TRUTH;
  memcpy(b.r_LVLH, st->r_est_LVLH, sizeof b.r_LVLH);
  memcpy(b.v_LVLH, st->v_est_LVLH, sizeof b.v_LVLH);
  memcpy(b.q_LVLH_B, st->q_est_LVLH_B, sizeof b.q_LVLH_B);
  memcpy(b.P_diag, st->P_diag, sizeof b.P_diag);
  memcpy(b.tip_LVLH, st->tip_est_LVLH, sizeof b.tip_LVLH);
  memcpy(b.wheel_h_B, st->wheel_h_B, sizeof b.wheel_h_B);
  b.latched_mask = st->latched_mask;
  b.joined = st->joined;
  return b;
}

/* One tick of both: the Link of the previous tick stepped in, then each
 * steps on its sensors. */
static void pair_step(pair *w, fsw_in in[2]) {
  if (w->last_tick >= 0) {
    const fsw_link link = {w->last_tick, 2, w->last};
    for (int i = 0; i < 2; i++) SD_CHECK(fsw_take_link(w->s[i], &w->p[i], &link) == 1);
  }
  for (int i = 0; i < 2; i++) {
    SD_CHECK(fsw_step(w->s[i], &w->p[i], &in[i], &w->out[i]) == FSW_OK);
    w->last[i] = peer_of(&w->out[i].status, i + 1, &in[i]);
  }
  w->last_tick = in[0].tick;
}

static int has_event(const fsw_out *o, fsw_event_kind kind, const char *prefix) {
  for (int i = 0; i < o->n_events; i++)
    if (o->events[i].kind == kind && strncmp(o->events[i].detail, prefix, strlen(prefix)) == 0) return 1;
  return 0;
}

/* The scripted world of the pair: each bus exactly at its slot plus
 * off[i] along y, at rest; the docking ports latched to each other from
 * tick latch_tick on. */
static void pair_sensors(const pair *w, fsw_in in[2], int64_t k, int64_t latch_tick, const double off[2]) {
  static const double slot[2][6] = {{0, 0, 0, 0, 0, 0}, {10, 0, 0, 0, 0, 0}};
  static const int port[2] = {0, 2};
  for (int i = 0; i < 2; i++) {
    double pose[6];
    memcpy(pose, slot[i], sizeof pose);
    pose[1] += off[i];
    sensors(&in[i], k, pose, &w->g, ehs_x_folded(&w->g));
    if (latch_tick >= 0 && k >= latch_tick) {
      in[i].latched[port[i]] = 1;
      in[i].latch_peer[port[i]] = 2 - i;
      in[i].latch_peer_port[port[i]] = port[1 - i];
    }
  }
}

/* Run the pair's assembly to KEEP: transit (60 s), approach (120 s),
 * settle (20 s), then the dock: extend, latch (scripted as soon as the
 * booms start out), capture, hold, keep.  Time jumps between the phases
 * (the sample times only need to increase).  Returns the tick keeping
 * began, -1 if it never did; records every output when rec != NULL. */
static int64_t pair_assemble(pair *w, fsw_out *rec, int *n_rec, int max_rec) {
  static const int64_t phases[][2] = {{0, 3}, {601, 604}, {1812, 1815}, {2016, 2070}};
  const double off[2] = {0, 0};
  int64_t latch_tick = -1, keep_tick = -1;
  int saw_extend = 0;
  for (size_t ph = 0; ph < sizeof phases / sizeof phases[0] && keep_tick < 0; ph++)
    for (int64_t k = phases[ph][0]; k <= phases[ph][1] && keep_tick < 0; k++) {
      fsw_in in[2];
      pair_sensors(w, in, k, latch_tick, off);
      pair_step(w, in);
      for (int i = 0; i < 2; i++) {
        if (rec != NULL && *n_rec < max_rec) memcpy(&rec[(*n_rec)++], &w->out[i], sizeof *rec);
        for (int e = 0; e < w->out[i].n_events; e++) {
          const fsw_event *ev = &w->out[i].events[e];
          if (ev->guidance && ev->mode_from == FSW_MODE_STATION && ev->mode_to == FSW_MODE_EXTEND) saw_extend++;
        }
      }
      if (latch_tick < 0 && w->out[0].status.mode == FSW_MODE_EXTEND && w->out[1].status.mode == FSW_MODE_EXTEND)
        latch_tick = k + 1;
      if (has_event(&w->out[0], FSW_EV_MODE_CHANGE, "keeping the structure")) keep_tick = k;
    }
  SD_CHECK(saw_extend == 2); /* each: "station -> extend", with the modes in the event */
  return keep_tick;
}

/* Formation keeping (ctrl.h ctrl_keep_member_accel): once the pair is
 * complete and both report KEEP, each bus's thrust is its mass times
 *   a_i = -w^2 (c - c_ref) - 2 zeta w cd + w^2 (c + d_i - r_i) + 2 zeta w (cd - v_i)
 * (no orbit): the whole structure moved by dy is pulled back at -w^2 dy on
 * every member; members moved against each other about a fixed centre of
 * mass get -w^2 dy_i each, summing to no net force.  The latched booms are
 * braked (the structure rigid, nothing to feed forward). */
static void formation_keeping(void) {
  static pair w;
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  const int64_t k0 = pair_assemble(&w, NULL, NULL, 0);
  SD_CHECK(k0 > 0);
  if (k0 <= 0) {
    pair_fini(&w);
    return;
  }
  const double m[2] = {folded_mass(&w.scn, 1), folded_mass(&w.scn, 3)};
  const double wk = 2.0 * M_PI / 600.0;
  /* (a) the whole structure 0.1 m along +y; (b) about its fixed centre */
  const double dy = 0.1;
  const double offs[2][2] = {{dy, dy}, {dy, -dy * m[0] / m[1]}};
  int64_t k = k0 + 1;
  for (int c = 0; c < 2; c++) {
    for (int j = 0; j < 3; j++, k++) { /* the partner's shifted status arrives a tick later */
      fsw_in in[2];
      pair_sensors(&w, in, k, 0, offs[c]);
      pair_step(&w, in);
    }
    double sum_f = 0.0;
    for (int i = 0; i < 2; i++) {
      const fsw_out *o = &w.out[i];
      SD_CHECK(o->status.mode == FSW_MODE_KEEP);
      SD_CHECK(o->cmd.ehs_braked[i == 0 ? 0 : 2] == 1);
      const double want = (c == 0 ? -wk * wk * dy : -wk * wk * offs[c][i]) * m[i];
      SD_CHECK_NEAR(o->cmd.force_B[1], want, 1e-9 * fabs(want));
      SD_CHECK_NEAR(o->cmd.force_B[0], 0.0, 1e-12);
      SD_CHECK_NEAR(o->cmd.force_B[2], 0.0, 1e-12);
      sum_f += o->cmd.force_B[1];
    }
    if (c == 1) SD_CHECK_NEAR(sum_f, 0.0, 1e-12);
  }
  pair_fini(&w);
}

/* Momentum dumping and sharing in keeping (ctrl.h ctrl_keep_dump_torque,
 * ctrl_keep_alloc, ctrl_keep_share_torque): the kept pair on its slots (no template thrust), its
 * buses' wheels holding h_1 = (0.1, 0, 0.15), h_2 = (0.2, 0, 0.25) N m s
 * (body = LVLH here).  Once both broadcasts carry them, each member
 * thrusts its share of tau = -H / T: about z (the pair along x, 10 m
 * apart) F_y = -/+ tau_z / 10 m on members 1 / 2, opposite and summing to
 * zero; about x, the pair's own line, nothing can be made and nothing is
 * asked.  Each bus's wheel torque moves its momentum toward the mean. */
static void keeping_dump(void) {
  static pair w;
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  const int64_t k0 = pair_assemble(&w, NULL, NULL, 0);
  SD_CHECK(k0 > 0);
  if (k0 <= 0) {
    pair_fini(&w);
    return;
  }
  const double h[2][3] = {{0.1, 0.0, 0.15}, {0.2, 0.0, 0.25}}, off[2] = {0, 0};
  const double tau_z = -(h[0][2] + h[1][2]) / w.s[0]->kp.dump_T_s;
  for (int64_t k = k0 + 1; k <= k0 + 3; k++) {
    fsw_in in[2];
    pair_sensors(&w, in, k, 0, off);
    for (int i = 0; i < 2; i++) memcpy(in[i].wheel_h_B, h[i], sizeof in[i].wheel_h_B);
    pair_step(&w, in);
    for (int i = 0; i < 2; i++) SD_CHECK(w.out[i].status.wheel_h_B[2] == h[i][2]);
    if (k == k0 + 1) /* the broadcasts of the tick before carry no momentum yet */
      for (int i = 0; i < 2; i++) SD_CHECK(fabs(w.out[i].cmd.force_B[1]) < 1e-12);
  }
  printf("dumping: tau_z %.4e N m, forces %.4e, %.4e N\n", tau_z, w.out[0].cmd.force_B[1], w.out[1].cmd.force_B[1]);
  SD_CHECK_NEAR(w.out[0].cmd.force_B[1], -tau_z / 10.0, 1e-9 * fabs(tau_z));
  SD_CHECK_NEAR(w.out[1].cmd.force_B[1], tau_z / 10.0, 1e-9 * fabs(tau_z));
  /* sharing: each bus's wheel torque toward the mean, (h_i - H / 2) / T_share
   * on the bus (at rest on its anchor, no other torque) */
  const double Ts = w.s[0]->kp.share_T_s;
  for (int i = 0; i < 2; i++) {
    SD_CHECK(fabs(w.out[i].cmd.force_B[0]) < 1e-12);
    SD_CHECK(fabs(w.out[i].cmd.force_B[2]) < 1e-12);
    SD_CHECK(w.out[i].status.mode == FSW_MODE_KEEP);
    for (int j = 0; j < 3; j++) {
      const double want = (h[i][j] - 0.5 * (h[0][j] + h[1][j])) / Ts;
      SD_CHECK_NEAR(w.out[i].cmd.torque_B[j], want, 1e-12);
    }
  }
  SD_CHECK(w.out[0].cmd.torque_B[2] < -1e-5); /* the fuller wheel's share is not zero */
  pair_fini(&w);
}

/* wheel_saturation_near: a free cubesat's wheel beyond FSW_WHEEL_WARN of
 * its capacity is said once (not between FSW_WHEEL_REARM and it), again
 * only after every wheel was back below FSW_WHEEL_REARM. */
static void wheel_saturation_near(void) {
  scn_scenario scn = parse(ONE);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 1};
  fsw_state *s = new_fsw(&p, NULL, 0, NULL);
  static fsw_out out;
  const double cap = scn.vehicle.wheel_capacity_Nms, pose[6] = {0, 0, 0, 0, 0, 0};
  const double hy[] = {0.5 * cap, (FSW_WHEEL_REARM + 0.05) * cap, (FSW_WHEEL_WARN + 0.02) * cap, (FSW_WHEEL_WARN + 0.05) * cap,
                       (FSW_WHEEL_REARM + 0.05) * cap, (FSW_WHEEL_WARN + 0.1) * cap, (FSW_WHEEL_REARM - 0.05) * cap,
                       -(FSW_WHEEL_WARN + 0.02) * cap};
  const int want[] = {0, 0, 1, 0, 0, 0, 0, 1};
  for (int k = 0; k < (int)(sizeof hy / sizeof hy[0]); k++) {
    fsw_in in;
    sensors(&in, k, pose, &g, 1.0);
    in.wheel_h_B[1] = hy[k];
    in.wheel_h_B[0] = 0.1 * cap;
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    int n = 0;
    for (int e = 0; e < out.n_events; e++)
      if (out.events[e].kind == FSW_EV_WHEEL_SAT_NEAR) {
        n++;
        SD_CHECK(strncmp(out.events[e].detail, "wheel y at", 10) == 0);
        SD_CHECK(strstr(out.events[e].detail, "no dumping") != NULL);
      }
    SD_CHECK(n == want[k]);
  }
  del_fsw(s);
  scn_free(&scn);
}

/* ---- determinism --------------------------------------------------------------- */

/* A simple deterministic noise for the measured sensors. */
static double noise(uint64_t *x) {
  *x = *x * 6364136223846793005ULL + 1442695040888963407ULL;
  return ((double)(*x >> 11) / 9007199254740992.0 - 0.5);
}

/* Estimated navigation of a latched pair on noisy GNSS (1 Hz), gyro and
 * star tracker, the partners' statuses through the Link, for 300 ticks. */
static void run_estimated(fsw_out *rec, int max_rec) {
  static const char *const est =
      "name: fsw-est\nseed: 1\nduration_s: 100\nnavigation: estimated\n"
      "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
      "  - {id: 2, pose: [10, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
      "tasks:\n  - {t: 0, agent: 2, goto: {pose: [10, 0, 0, 0, 0, 0], duration_s: 10}}\n";
  static pair w;
  const tsk_task c1 = capture_task(0, 2, 2, 0.5), c2 = capture_task(2, 1, 0, 0.5);
  pair_init(&w, est, 0, &c1, 1, &c2, 1);
  uint64_t x = 7;
  int n = 0;
  for (int64_t k = 0; k < 300; k++) {
    fsw_in in[2];
    const double off[2] = {0.0, 0.0};
    pair_sensors(&w, in, k, 50, off);
    for (int i = 0; i < 2; i++) {
      in[i].gyro_valid = 1;
      for (int j = 0; j < 3; j++) in[i].gyro_B[j] = 1e-4 * noise(&x);
      in[i].star_valid = 1;
      memcpy(in[i].star_q_LVLH_B, in[i].q_LVLH_B, sizeof in[i].star_q_LVLH_B);
      if (k % 10 == 0) {
        in[i].gnss_valid = 1;
        in[i].gnss_t_ns = in[i].t_ns;
        for (int j = 0; j < 3; j++) {
          in[i].gnss_r_LVLH[j] = in[i].r_LVLH[j] + 0.5 * noise(&x);
          in[i].gnss_v_LVLH[j] = 0.05 * noise(&x);
        }
      }
      memset(in[i].r_LVLH, 0, sizeof in[i].r_LVLH); /* no truth in estimated navigation */
    }
    pair_step(&w, in);
    for (int i = 0; i < 2 && n < max_rec; i++) memcpy(&rec[n++], &w.out[i], sizeof *rec);
  }
  for (int i = 0; i < 2; i++) {
    SD_CHECK(w.out[i].status.P_diag[0] > 0.0); /* a valid estimate, broadcast */
    SD_CHECK(w.out[i].status.nav == NAV_ESTIMATED);
    SD_CHECK(w.out[i].status.mode == FSW_MODE_HOLD);
  }
  pair_fini(&w);
}

/* The same inputs twice give the same outputs bit for bit: estimated
 * navigation with partners, and the formation roles' assembly (the
 * planner-flown transit included). */
static void determinism(void) {
  enum { N = 600 };
  fsw_out *a = calloc(N, sizeof *a), *b = calloc(N, sizeof *b);
  run_estimated(a, N);
  run_estimated(b, N);
  SD_CHECK(memcmp(a, b, N * sizeof *a) == 0);
  memset(a, 0, N * sizeof *a);
  memset(b, 0, N * sizeof *b);
  static pair w;
  int na = 0, nb = 0;
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  const int64_t ka = pair_assemble(&w, a, &na, N);
  pair_fini(&w);
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  const int64_t kb = pair_assemble(&w, b, &nb, N);
  pair_fini(&w);
  SD_CHECK(ka > 0 && ka == kb && na == nb && na > 20);
  SD_CHECK(memcmp(a, b, (size_t)na * sizeof *a) == 0);
  free(a);
  free(b);
}

/* ---- navigation events ------------------------------------------------------ */

/* Count the events of `kind` in o. */
static int n_kind(const fsw_out *o, fsw_event_kind kind) {
  int n = 0;
  for (int i = 0; i < o->n_events; i++) n += o->events[i].kind == kind;
  return n;
}

/* nav_tier (docs/outputs.md, event kinds): in estimated navigation each
 * tier hand-over of the status is one event "A -> B: sigma S m, range R m"
 * with A the tier before, B the status' tier, S > 0 the estimate's sigma, R
 * the status' nav_range_m (%.3g); no event without a hand-over.  The latched
 * pair of run_estimated hands over to capture at the latch.  In truth
 * navigation (the assembly, latch included) no nav_tier or nav_reseed. */
static void nav_events(void) {
  enum { N = 600 };
  fsw_out *rec = calloc(N, sizeof *rec);
  run_estimated(rec, N);
  nav_tier last[2] = {NAV_TIER_GNSS, NAV_TIER_GNSS};
  int n_handover = 0, to_capture = 0;
  for (int k = 0; k < N; k++) {
    const fsw_out *o = &rec[k];
    const int i = k % 2;
    const nav_tier t = o->status.nav_tier;
    SD_CHECK(n_kind(o, FSW_EV_NAV_RESEED) == 0); /* consistent sensors: never */
    if (t == last[i]) {
      SD_CHECK(n_kind(o, FSW_EV_NAV_TIER) == 0);
      continue;
    }
    n_handover++;
    to_capture += t == NAV_TIER_CAPTURE;
    SD_CHECK(n_kind(o, FSW_EV_NAV_TIER) == 1);
    for (int e = 0; e < o->n_events; e++) {
      if (o->events[e].kind != FSW_EV_NAV_TIER) continue;
      char a[16], b[16], r_txt[32], want_r[32];
      double sig = -1.0;
      const int nf = sscanf(o->events[e].detail, "%15s -> %15[^:]: sigma %lf m, range %31s m", a, b, &sig, r_txt);
      SD_CHECK(nf == 4);
      if (nf != 4) {
        fprintf(stderr, "nav_tier detail: '%s'\n", o->events[e].detail);
        continue;
      }
      SD_CHECK(strcmp(a, ekf_tier_name(last[i])) == 0 && strcmp(b, ekf_tier_name(t)) == 0);
      SD_CHECK(isfinite(sig) && sig > 0.0 && sig < 1.0);
      snprintf(want_r, sizeof want_r, "%.3g", o->status.nav_range_m);
      SD_CHECK(strcmp(r_txt, want_r) == 0);
      printf("nav_events: agent %d tick %d: nav_tier \"%s\"\n", i + 1, k / 2, o->events[e].detail);
    }
    last[i] = t;
  }
  SD_CHECK(n_handover >= 2 && to_capture == 2); /* each of the pair at the latch */
  /* truth navigation */
  memset(rec, 0, N * sizeof *rec);
  static pair w;
  int n = 0;
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  SD_CHECK(pair_assemble(&w, rec, &n, N) > 0);
  pair_fini(&w);
  int n_nav = 0;
  for (int k = 0; k < n; k++) {
    SD_CHECK(rec[k].status.nav == NAV_TRUTH);
    n_nav += n_kind(&rec[k], FSW_EV_NAV_TIER) + n_kind(&rec[k], FSW_EV_NAV_RESEED);
  }
  SD_CHECK(n > 20 && n_nav == 0);
  printf("nav_events: %d hand-overs in estimated navigation, each one nav_tier event; truth: %d outputs, none\n",
         n_handover, n);
  free(rec);
}

/* ---- bad input ------------------------------------------------------------------- */

static void bad_input(void) {
  scn_scenario scn = parse(ONE);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 1};
  fsw_state *s = malloc(sizeof *s);
  const fsw_plan none = {.tasks = NULL};
  /* init */
  SD_CHECK(fsw_init(NULL, &p, &none) == FSW_EINVAL);
  SD_CHECK(fsw_init(s, NULL, &none) == FSW_EINVAL);
  fsw_fini(s);
  const fsw_params p9 = {&scn, 9};
  SD_CHECK(fsw_init(s, &p9, &none) == FSW_EAGENT && strstr(fsw_why(s), "fsw-one") != NULL);
  fsw_fini(s);
  tsk_task t = capture_task(1, 2, 2, 0.5); /* port 1: the cubesat has port 0 only */
  fsw_plan plan = {.tasks = &t, .n_tasks = 1};
  SD_CHECK(fsw_init(s, &p, &plan) == FSW_EPLAN && fsw_why(s)[0] != 0);
  fsw_fini(s);
  t = capture_task(0, 2, 2, 100.0); /* far beyond the coil's limit */
  SD_CHECK(fsw_init(s, &p, &plan) == FSW_ECOIL && strstr(fsw_why(s), "Plan task 0") != NULL);
  fsw_fini(s);
  gd_role r;
  memset(&r, 0, sizeof r);
  r.id = 1;
  r.transit_s = 10; /* approach_dir (0, 0, 0): not a unit vector */
  const fsw_plan bad_role = {.role = &r};
  SD_CHECK(fsw_init(s, &p, &bad_role) == FSW_EROLE && strstr(fsw_why(s), "formation role") != NULL);
  fsw_fini(s);
  /* step */
  SD_CHECK(fsw_init(s, &p, &none) == FSW_OK);
  static fsw_out out, ref_out;
  fsw_in in;
  const double pose[6] = {0.01, 0, 0, 0, 0, 0};
  sensors(&in, 0, pose, &g, 1.0);
  SD_CHECK(fsw_step(s, &p, &in, NULL) == FSW_EINVAL);
  SD_CHECK(fsw_step(NULL, &p, &in, &out) == FSW_EINVAL);
  SD_CHECK(fsw_step(s, &p9, &in, &out) == FSW_EINVAL);
  in.n_vision = NAV_MAX_VISION + 1;
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_ECOUNT);
  in.n_vision = 0;
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_ESTALE); /* the same tick again */
  SD_CHECK(out.cmd.force_B[0] == 0.0 && out.n_events == 0);
  in.tick = -1;
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_ESTALE);
  /* the refused steps left no trace: the next tick is that of a fresh run */
  sensors(&in, 1, pose, &g, 1.0);
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
  fsw_state *s2 = new_fsw(&p, NULL, 0, NULL);
  sensors(&in, 0, pose, &g, 1.0);
  SD_CHECK(fsw_step(s2, &p, &in, &ref_out) == FSW_OK);
  sensors(&in, 1, pose, &g, 1.0);
  SD_CHECK(fsw_step(s2, &p, &in, &ref_out) == FSW_OK);
  SD_CHECK(memcmp(&out, &ref_out, sizeof out) == 0);
  del_fsw(s2);
  /* a NaN sensor is navigation's to refuse: every port braked, no thrust,
   * one diagnostic line */
  sensors(&in, 2, pose, &g, 1.0);
  in.r_LVLH[1] = NAN;
  SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
  SD_CHECK(out.n_diag == 1 && strstr(out.diag[0], "navigation") != NULL);
  for (int i = 0; i < 3; i++) SD_CHECK(out.cmd.force_B[i] == 0.0 && out.cmd.torque_B[i] == 0.0);
  for (int q = 0; q < FSW_MAX_PORTS; q++) SD_CHECK(out.cmd.ehs_braked[q] == 1);
  /* Link: truth navigation and no role take none */
  const fsw_link empty = {0, 0, NULL};
  SD_CHECK(fsw_uses_link(s) == 0 && fsw_take_link(s, &p, &empty) == 0);
  const fsw_link neg = {1, -1, NULL};
  SD_CHECK(fsw_take_link(s, &p, &neg) == FSW_ECOUNT);
  const fsw_link null_status = {1, 2, NULL};
  SD_CHECK(fsw_take_link(s, &p, &null_status) == FSW_EINVAL);
  fsw_fini(s);
  free(s);
  /* a Link not newer than the newest taken is ignored */
  static pair w;
  pair_init(&w, PAIR, 1, NULL, 0, NULL, 0);
  fsw_peer_status st[1];
  memset(st, 0, sizeof st);
  st[0].agent = 2;
  st[0].tick = 5;
  const fsw_link l5 = {5, 1, st}, l4 = {4, 1, st};
  SD_CHECK(fsw_uses_link(w.s[0]) == 1);
  SD_CHECK(fsw_take_link(w.s[0], &w.p[0], &l5) == 1 && fsw_link_tick(w.s[0]) == 5);
  SD_CHECK(fsw_take_link(w.s[0], &w.p[0], &l5) == 0 && fsw_take_link(w.s[0], &w.p[0], &l4) == 0);
  pair_fini(&w);
  SD_CHECK(strcmp(fsw_strerror(FSW_ESTALE), "sample not newer than the last one stepped") == 0);
  SD_CHECK(strcmp(fsw_strerror(12345), "unknown fsw error") == 0);
  scn_free(&scn);
}

/* ---- a dropped Sensors sample ---------------------------------------------- */

/* A dropped sample (a drop fault: no measurement, every value 0) runs the
 * step on the last sample with measurements: in truth navigation its pose
 * propagated at its velocity, so under uniform motion the command equals
 * that of the true sample of the tick (two drops in a row included), and
 * the tips (from the encoders held) are those of the true sample.  Before
 * any measurement there is no estimate: no thrust. */
static void dropped_sample(void) {
  scn_scenario scn = parse(ONE);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 1};
  fsw_state *a = new_fsw(&p, NULL, 0, NULL), *b = new_fsw(&p, NULL, 0, NULL);
  static fsw_out oa, ob;
  const double v = 0.002; /* [m/s] along x, uniform */
  for (int64_t k = 0; k < 30; k++) {
    fsw_in in, drop;
    const double pose[6] = {0.01 + v * DT_S * (double)k, 0, 0, 0, 0, 0};
    sensors(&in, k, pose, &g, 1.0);
    in.v_LVLH[0] = v;
    memset(&drop, 0, sizeof drop);
    drop.tick = k;
    drop.t_ns = in.t_ns;
    drop.dropped = 1;
    SD_CHECK(fsw_step(a, &p, &in, &oa) == FSW_OK);
    SD_CHECK(fsw_step(b, &p, k == 20 || k == 21 ? &drop : &in, &ob) == FSW_OK);
    for (int i = 0; i < 3; i++) {
      SD_CHECK_NEAR(ob.cmd.force_B[i], oa.cmd.force_B[i], 1e-9 * fabs(oa.cmd.force_B[0]) + 1e-15);
      SD_CHECK_NEAR(ob.cmd.torque_B[i], oa.cmd.torque_B[i], 1e-15);
      SD_CHECK_NEAR(ob.status.tip_est_LVLH[0][i], oa.status.tip_est_LVLH[0][i], 1e-12);
    }
    SD_CHECK(ob.status.nav_valid == 1);
  }
  SD_CHECK(fabs(oa.cmd.force_B[0]) > 1e-6); /* the restoring force is there to compare */
  del_fsw(a);
  del_fsw(b);

  fsw_state *c = new_fsw(&p, NULL, 0, NULL);
  fsw_in drop;
  memset(&drop, 0, sizeof drop);
  drop.dropped = 1;
  SD_CHECK(fsw_step(c, &p, &drop, &oa) == FSW_OK);
  SD_CHECK(oa.status.nav_valid == 0 && vec_norm(oa.cmd.force_B) == 0.0 && oa.cmd.ehs_braked[0] == 1);
  del_fsw(c);
  scn_free(&scn);
}

/* ---- resuming after a restart ---------------------------------------------- */

/* A chain of three at their slots, 10 m apart along x: 1 (the root) port
 * 0 to 2's port 2, 2's port 0 to 3's port 2; the booms deploy to 4.8 m
 * at J2 5 deg.  Agent 2, the one restarted, has a tree-child dock (to 1)
 * and a tree-parent one (to 3). */
static const char *const CHAIN =
    "name: fsw-chain\nseed: 1\nduration_s: 3000\nnavigation: truth\n"
    "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
    "  - {id: 2, pose: [10, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
    "  - {id: 3, pose: [20, 0, 0, 0, 0, 0], ehs_ports: 3}\n"
    "tasks:\n"
    "  - {t: 0, agent: 1, slot: {pose: [0, 0, 0, 0, 0, 0], transit_s: 300, approach_m: 0, root: true}}\n"
    "  - {t: 0, agent: 2, slot: {pose: [10, 0, 0, 0, 0, 0], transit_s: 300, approach_m: 0}}\n"
    "  - {t: 0, agent: 3, slot: {pose: [20, 0, 0, 0, 0, 0], transit_s: 300, approach_m: 0}}\n"
    "  - {t: 0, agent: 1, dock: {port: 0, partner: 2, partner_port: 2, type: tree-parent, j2_deg: 5, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100, current_A: 0.5}}\n"
    "  - {t: 0, agent: 2, dock: {port: 2, partner: 1, partner_port: 0, type: tree-child, j2_deg: 5, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100, current_A: 0.5}}\n"
    "  - {t: 0, agent: 2, dock: {port: 0, partner: 3, partner_port: 2, type: tree-parent, j2_deg: 5, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100, current_A: 0.5}}\n"
    "  - {t: 0, agent: 3, dock: {port: 2, partner: 2, partner_port: 0, type: tree-child, j2_deg: 5, "
    "extend_m: 4.8, deploy_s: 100, timeout_s: 100, current_A: 0.5}}\n";

#define RESUME_J2 (5.0 * M_PI / 180.0)
#define RESUME_X 4.8
/* a latched boom's extension: the meeting point's (extend_m plus the
 * default formation.standoff_m 0.07), where the hold spring's anchor is */
#define RESUME_X_MEET (RESUME_X + 0.07)

/* Agent 2's sample at tick k: at `pose`, at rest; each port deployed
 * (J2 5 deg, 4.8 m) when dep[q], else folded; latched to its dock's
 * partner when lat[q], a deployed one then at the meeting point. */
static void chain_sensors(fsw_in *in, int64_t k, const double pose[6], const ehs_geom *g, const int dep[3],
                          const int lat[3]) {
  sensors(in, k, pose, g, ehs_x_folded(g));
  for (int q = 0; q < 3; q++) {
    if (dep[q]) {
      in->ehs_q2_rad[q] = RESUME_J2;
      in->ehs_y_m[q] = y_of_x(g, lat[q] ? RESUME_X_MEET : RESUME_X);
    }
    if (lat[q]) {
      in->latched[q] = 1;
      in->latch_peer[q] = q == 0 ? 3 : 1;
      in->latch_peer_port[q] = q == 0 ? 2 : 0;
    }
  }
}

/* The Link of tick k - 1 as agent 2 gets it: 1 and 3 at their slots in
 * modes m1, m3 (3 joined when it holds), with latch masks l1, l3. */
static void chain_link(fsw_state *s, const fsw_params *p, int64_t k, fsw_mode m1, fsw_mode m3, int32_t l1,
                       int32_t l3) {
  fsw_peer_status st[2];
  memset(st, 0, sizeof st);
  for (int i = 0; i < 2; i++) {
    st[i].agent = i == 0 ? 1 : 3;
    st[i].tick = k - 1;
    st[i].t_ns = (k - 1) * TICK_NS;
    st[i].mode = i == 0 ? m1 : m3;
    st[i].nav_truth = 1;
    st[i].r_LVLH[0] = i == 0 ? 0.0 : 20.0;
    st[i].q_LVLH_B[0] = 1.0;
    st[i].latched_mask = i == 0 ? l1 : l3;
    st[i].joined = i == 0 ? 1 : m3 == FSW_MODE_HOLD;
  }
  const fsw_link link = {k - 1, 2, st};
  SD_CHECK(fsw_take_link(s, p, &link) == 1);
}

/* Events of o whose detail contains `text`. */
static int n_text(const fsw_out *o, const char *text) {
  int n = 0;
  for (int i = 0; i < o->n_events; i++) n += strstr(o->events[i].detail, text) != NULL;
  return n;
}

/* Restarted while latched (docs/guidance.md, "Resuming after a restart"):
 * agent 2's first sample, at 1000 s, has both its ports latched to their
 * partners, both booms out, the bus 1 cm and 0.02 rad of yaw off its slot,
 * its partners in hold.  From that first tick on it holds (mode hold,
 * joined through its tree-child dock, both docks and the slot done), with
 * no transit (no plan, no transit or approach mode): the latched ports
 * compliant at the joints found (no drive effort, the coil at the dock's
 * current), the attitude held where it was found (no wheel torque), the
 * position reference starting where the bus is (a thrust far below the
 * limit: at most the P term on the 1 cm it is off). */
static void resume_latched(void) {
  scn_scenario scn = parse(CHAIN);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  fsw_state *s = new_fsw(&p, NULL, 0, &role);
  static fsw_out out;
  const double m = folded_mass(&scn, 3), kp = m * 0.05 * 0.05; /* ctrl.h: wn 0.05 rad/s */
  const double pose[6] = {10.01, 0.0, 0.0, 0.0, 0.0, 0.02};
  const int dep[3] = {1, 0, 1}, lat[3] = {1, 0, 1};
  const int64_t K = 10000;
  int resumed = 0;
  for (int64_t k = K; k < K + 100; k++) {
    chain_link(s, &p, k, FSW_MODE_HOLD, FSW_MODE_HOLD, 1, 4);
    fsw_in in;
    chain_sensors(&in, k, pose, &g, dep, lat);
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    resumed += n_text(&out, "resumed at tick");
    SD_CHECK(n_kind(&out, FSW_EV_PLAN) == 0);
    SD_CHECK(n_text(&out, "-> transit") == 0 && n_text(&out, "-> approach") == 0);
    if (k == K) SD_CHECK(n_text(&out, ": wait -> hold") == 2);
    SD_CHECK(out.status.mode == FSW_MODE_HOLD);
    SD_CHECK(out.status.joined == 1);
    SD_CHECK(out.cmd.tasks_done == 3);
    const fsw_command *c = &out.cmd;
    for (int q = 0; q <= 2; q += 2) {
      SD_CHECK(c->ehs_braked[q] == 0);
      SD_CHECK_NEAR(c->ehs_f_y_N[q], 0.0, 1e-12);
      SD_CHECK_NEAR(c->ehs_tau2_Nm[q], 0.0, 1e-12);
      SD_CHECK_NEAR(c->ehs_tau3_Nm[q], 0.0, 1e-12);
      SD_CHECK_NEAR(c->coil_i_A[q], 0.5, 0.0);
    }
    SD_CHECK(c->ehs_braked[1] == 1);
    SD_CHECK(vec_norm(c->force_B) <= kp * 0.01 * 1.01);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(c->torque_B[i], 0.0, 1e-12);
  }
  SD_CHECK(resumed == 1);
  del_fsw(s);
  scn_free(&scn);
}

/* The latched booms' hold anchor: restarted latched with both booms at
 * extend_m (4.80 m), short of their meeting point (4.87 m, RESUME_X_MEET),
 * each port's extension force is the hold spring's, F_x = -k_x (x - a)
 * (ehs_ctrl.h: k_x_hold_Npm 1 N/m, at rest so no damping), with the anchor
 * a taken at the latch's extension and carried toward the meeting point at
 * x_hold_rate_mps 5 mm/s, 0.5 mm a tick at 10 Hz, then held there.  A
 * scripted capture (an ehs-level task, no role: no meeting point) keeps
 * its anchor at the latch's extension: the boom pushed 3 cm out after the
 * latch is pulled back by k_x 3 cm. */
static void resume_meeting_anchor(void) {
  scn_scenario scn = parse(CHAIN);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  fsw_state *s = new_fsw(&p, NULL, 0, &role);
  static fsw_out out;
  const double pose[6] = {10.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int dep[3] = {1, 0, 1}, lat[3] = {1, 0, 1};
  const double k_x = 1.0, step = 0.005 * DT_S;
  const int64_t K = 10000;
  for (int64_t k = K; k < K + 200; k++) {
    chain_link(s, &p, k, FSW_MODE_HOLD, FSW_MODE_HOLD, 1, 4);
    fsw_in in;
    chain_sensors(&in, k, pose, &g, dep, lat);
    in.ehs_y_m[0] = in.ehs_y_m[2] = y_of_x(&g, RESUME_X); /* latched short of the meeting point */
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    SD_CHECK(out.status.mode == FSW_MODE_HOLD);
    const double a = fmin(RESUME_X + step * (double)(k - K + 1), RESUME_X_MEET);
    for (int q = 0; q <= 2; q += 2) {
      SD_CHECK(out.cmd.ehs_braked[q] == 0);
      const double f_x = ehs_fx_of_fy(&g, in.ehs_y_m[q], out.cmd.ehs_f_y_N[q]);
      if (k == K || k == K + 1 || k == K + 199)
        printf("tick %lld port %d: F_x %.6f N (expected %.6f)\n", (long long)(k - K), q, f_x, -k_x * (RESUME_X - a));
      SD_CHECK_NEAR(f_x, -k_x * (RESUME_X - a), 1e-9);
    }
  }
  del_fsw(s);
  scn_free(&scn);
  /* a scripted capture: the anchor stays at the latch's extension */
  scn = parse(ONE);
  const ehs_geom g1 = geom_of(&scn);
  const fsw_params p1 = {&scn, 1};
  const tsk_task cap = capture_task(0, 2, 2, 0.5);
  s = new_fsw(&p1, &cap, 1, NULL);
  const double at[6] = {0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 60; k++) {
    fsw_in in;
    const double x = k < 10 ? 1.0 : 1.03;
    sensors(&in, k, at, &g1, x);
    in.latched[0] = 1;
    in.latch_peer[0] = 2;
    in.latch_peer_port[0] = 2;
    SD_CHECK(fsw_step(s, &p1, &in, &out) == FSW_OK);
    if (k < 2) continue; /* the capture ends at the first tick; hold from then on */
    SD_CHECK(out.status.mode == FSW_MODE_HOLD && out.cmd.ehs_braked[0] == 0);
    SD_CHECK_NEAR(ehs_fx_of_fy(&g1, in.ehs_y_m[0], out.cmd.ehs_f_y_N[0]), -k_x * (x - 1.0), 1e-9);
  }
  del_fsw(s);
  scn_free(&scn);
}

/* Restarted in transit: the first sample at 100 s, 14 m from the slot,
 * booms folded, nothing latched: a transit planned from where the bus is
 * (its reference there at the first tick) in what is left of the transit
 * time (300 - 100 s); restarted 0.3 m from the slot (the approach leg):
 * the approach goto from where it is, no plan. */
static void resume_transit(void) {
  scn_scenario scn = parse(CHAIN);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  const int none[3] = {0, 0, 0};
  static fsw_out out;
  for (int near = 0; near <= 1; near++) {
    fsw_state *s = new_fsw(&p, NULL, 0, &role);
    const double far[6] = {0.0, 10.0, 0.0, 0.0, 0.0, 0.3}, close[6] = {10.3, 0.0, 0.0, 0.0, 0.0, 0.01};
    const int64_t K = 1000;
    for (int64_t k = K; k < K + 20; k++) {
      chain_link(s, &p, k, FSW_MODE_STATION, FSW_MODE_TRANSIT, 0, 0);
      fsw_in in;
      chain_sensors(&in, k, near ? close : far, &g, none, none);
      SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
      if (k == K) {
        SD_CHECK(n_text(&out, "resumed at tick 1000 (first sample tick 1000)") == 1);
        SD_CHECK(n_text(&out, near ? "idle -> approach" : "idle -> transit") == 1);
        SD_CHECK(n_kind(&out, FSW_EV_PLAN) == (near ? 0 : 1));
        if (!near) SD_CHECK(n_text(&out, "over 200 s") == 1);
        SD_CHECK(out.status.pos_error_m < 1e-6); /* the reference starts where the bus is */
        if (near) SD_CHECK(out.status.att_error_rad < 1e-6); /* (a transit flies the slot's attitude) */
      }
      SD_CHECK(out.status.mode == (near ? FSW_MODE_APPROACH : FSW_MODE_TRANSIT));
      SD_CHECK(out.status.pos_error_m < 0.05);
      for (int i = 0; i < 3; i++) SD_CHECK(fabs(out.cmd.force_B[i]) <= scn.vehicle.thrust_max_N);
    }
    del_fsw(s);
  }
  scn_free(&scn);
}

/* Restarted mid-capture: the first sample at 800 s has the tree-child
 * boom (port 2) out at its deployment and unlatched, the other folded, the
 * root capturing.  The dock extends again, its reference starting at the
 * joints found (no drive effort at the first tick: no yank back to the
 * folded chain), in a tenth of deploy_s as the boom is there already; then
 * captures (coil on), and once the latch is made holds, joins, and its
 * tree-parent dock takes its turn. */
static void resume_capture(void) {
  scn_scenario scn = parse(CHAIN);
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  fsw_state *s = new_fsw(&p, NULL, 0, &role);
  static fsw_out out;
  const double pose[6] = {10.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int dep[3] = {0, 0, 1}, none[3] = {0, 0, 0}, lat[3] = {0, 0, 1};
  const int64_t K = 8000;
  int64_t capture_k = -1, latch_k = -1, turn_k = -1;
  for (int64_t k = K; k < K + 200; k++) {
    chain_link(s, &p, k, FSW_MODE_CAPTURE, FSW_MODE_STATION, 0, 0);
    fsw_in in;
    chain_sensors(&in, k, pose, &g, dep, latch_k >= 0 && k >= latch_k ? lat : none);
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    const fsw_command *c = &out.cmd;
    if (k == K) {
      SD_CHECK(n_text(&out, "dock 0 port 2 partner 1: wait -> extend") == 1);
      SD_CHECK(n_text(&out, "dock 1 port 0") == 0); /* not joined: the tree-parent dock waits */
      SD_CHECK(out.status.mode == FSW_MODE_EXTEND);
      SD_CHECK(c->ehs_braked[2] == 0);
      SD_CHECK_NEAR(c->ehs_f_y_N[2], 0.0, 1e-9);
      SD_CHECK_NEAR(c->ehs_tau2_Nm[2], 0.0, 1e-9);
      SD_CHECK_NEAR(c->ehs_tau3_Nm[2], 0.0, 1e-9);
    }
    if (capture_k < 0 && n_text(&out, "dock 0 port 2 partner 1: extend -> capture")) {
      capture_k = k;
      latch_k = k + 5;
    }
    if (capture_k >= 0 && k > capture_k && (latch_k < 0 || k < latch_k)) {
      SD_CHECK(out.status.mode == FSW_MODE_CAPTURE);
      SD_CHECK_NEAR(c->coil_i_A[2], 0.5, 0.0);
    }
    if (n_text(&out, "dock 1 port 0 partner 3: wait -> extend")) turn_k = k;
  }
  SD_CHECK(capture_k >= K + 100 && capture_k <= K + 102); /* 10 s of extension, then the gate */
  SD_CHECK(turn_k == latch_k);
  SD_CHECK(out.status.joined == 1);
  SD_CHECK(out.status.mode == FSW_MODE_EXTEND); /* the tree-parent dock deploying */
  del_fsw(s);
  scn_free(&scn);
}

/* Agent 2's tip of port q in LVLH at `pose`, from its joints in `in`
 * (the contact point: the box centre plus (x - x_folded / 2) along the
 * boom, ehs_geom.h). */
static void chain_tip(const scn_scenario *scn, const ehs_geom *g, const fsw_in *in, const double pose[6], int q,
                      double tip_L[3]) {
  double a3[3], a2[3], d[3], C[3], tip_B[3];
  ehs_axes_B(q, in->ehs_q3_rad[q], in->ehs_q2_rad[q], a3, a2, d);
  veh_ehs_box_centre(&scn->vehicle, q, C);
  const double l = ehs_x_of_y(g, in->ehs_y_m[q]) - 0.5 * ehs_x_folded(g);
  for (int i = 0; i < 3; i++) tip_B[i] = C[i] + l * d[i];
  att_rotate(in->q_LVLH_B, tip_B, tip_L);
  for (int i = 0; i < 3; i++) tip_L[i] += pose[i];
}

/* CHAIN on estimated navigation (the caller frees it). */
static scn_scenario chain_estimated(void) {
  char *yaml = malloc(strlen(CHAIN) + 16);
  strcpy(yaml, CHAIN);
  char *nv = strstr(yaml, "navigation: truth");
  memcpy(nv, "navigation: estimated", strlen("navigation: estimated"));
  strcpy(nv + strlen("navigation: estimated"), strstr(CHAIN, "navigation: truth") + strlen("navigation: truth"));
  scn_scenario scn = parse(yaml);
  free(yaml);
  return scn;
}

/* Agent 2's tick k of a latched restart at tick K on estimated navigation:
 * the Link of k - 1 (partners 1 and 3 in hold, estimated, their latched
 * tips where agent 2's are), then the sample: the star tracker, and a GNSS
 * fix a second (0.5 m, 0.1 m/s of noise; the first one's vertical velocity
 * 5 cm/s off), no truth. */
static void chain_estimated_in(fsw_state *s, const fsw_params *p, const ehs_geom *g, int64_t k, int64_t K,
                               const double pose[6], uint64_t *x, fsw_in *in) {
  const int dep[3] = {1, 0, 1}, lat[3] = {1, 0, 1};
  chain_sensors(in, k, pose, g, dep, lat);
  fsw_peer_status st[2];
  memset(st, 0, sizeof st);
  for (int i = 0; i < 2; i++) {
    st[i].agent = i == 0 ? 1 : 3;
    st[i].tick = k - 1;
    st[i].t_ns = (k - 1) * TICK_NS;
    st[i].mode = FSW_MODE_HOLD;
    for (int j = 0; j < 12; j++) st[i].P_diag[j] = j < 3 ? 1e-4 : j < 6 ? 1e-6 : 1e-10; /* held, estimated */
    st[i].r_LVLH[0] = i == 0 ? 0.0 : 20.0;
    st[i].q_LVLH_B[0] = 1.0;
    st[i].latched_mask = i == 0 ? 1 : 4;
    st[i].joined = 1;
    chain_tip(p->scn, g, in, pose, i == 0 ? 2 : 0, st[i].tip_LVLH[i == 0 ? 0 : 2]);
  }
  const fsw_link link = {k - 1, 2, st};
  SD_CHECK(fsw_take_link(s, p, &link) == 1);
  in->gyro_valid = 1;
  in->star_valid = 1;
  memcpy(in->star_q_LVLH_B, in->q_LVLH_B, sizeof in->star_q_LVLH_B);
  if (k % 10 == 0) {
    in->gnss_valid = 1;
    in->gnss_t_ns = in->t_ns;
    for (int j = 0; j < 3; j++) {
      in->gnss_r_LVLH[j] = pose[j] + 0.5 * noise(x);
      in->gnss_v_LVLH[j] = 0.1 * noise(x) + (k == K && j == 2 ? -0.05 : 0.0);
    }
  }
  memset(in->r_LVLH, 0, sizeof in->r_LVLH); /* no truth in estimated navigation */
}

/* Restarted while latched on estimated navigation: the filter starts at
 * the first GNSS fix (its velocity noisy by 5 cm/s) and the star tracker;
 * while the estimate's velocity sigma (3-d) is above the settling
 * tolerance (5 mm/s, guid.h station_tol_mps) the cubesat holds, its ports
 * compliant, but commands no thrust (the velocity loop would turn the
 * first fix's error into thrust at the limit against the latches); once it
 * is within, one event says so and the thrust comes back. */
static void resume_latched_estimated(void) {
  scn_scenario scn = chain_estimated();
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  fsw_state *s = new_fsw(&p, NULL, 0, &role);
  static fsw_out out;
  const double pose[6] = {10.01, 0.0, 0.0, 0.0, 0.0, 0.02};
  const int64_t K = 10000;
  uint64_t x = 11;
  int n_wait = 0, n_on = 0, thrust_after = 0;
  for (int64_t k = K; k < K + 300; k++) {
    fsw_in in;
    chain_estimated_in(s, &p, &g, k, K, pose, &x, &in);
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    SD_CHECK(out.status.nav_valid == 1);
    SD_CHECK(out.status.mode == FSW_MODE_HOLD);
    SD_CHECK(out.cmd.ehs_braked[0] == 0 && out.cmd.ehs_braked[2] == 0);
    const double *P = out.status.P_nav_diag;
    const int coarse = sqrt(P[3] + P[4] + P[5]) > 0.005;
    const int on_now = n_text(&out, "resumed: the estimate settled, thrust on");
    n_on += on_now;
    if (n_on == 0) {
      SD_CHECK(coarse);
      SD_CHECK(vec_norm(out.cmd.force_B) == 0.0);
      n_wait++;
    } else {
      if (on_now) SD_CHECK(!coarse); /* turned on at the first tick within the tolerance */
      thrust_after |= vec_norm(out.cmd.force_B) > 0.0;
    }
    for (int i = 0; i < 3; i++) SD_CHECK(fabs(out.cmd.force_B[i]) <= scn.vehicle.thrust_max_N);
  }
  SD_CHECK(n_wait >= 1 && n_on == 1 && thrust_after);
  printf("resumed latched on estimated navigation: %d ticks without thrust\n", n_wait);
  del_fsw(s);
  scn_free(&scn);
}

/* A partner gone from the Link is an obstacle where it drifts: its last
 * status propagated by the unforced CW solution (closed form, Clohessy-
 * Wiltshire with x radial, y along-track: from rest at x0, x(t) = x0 (4 -
 * 3 cos nt), y(t) = 6 x0 (sin nt - nt)), tips moved with the bus; none
 * while it is in the Link or when never heard. */
static void lost_partner_drifts(void) {
  static fsw_state s;
  memset(&s, 0, sizeof s);
  s.dt_s = 0.1;
  s.trp.pl.n_radps = 1.1e-3;
  fsw_partner pt;
  memset(&pt, 0, sizeof pt);
  pt.last.tick = -1;
  fsw_status_rec out;
  SD_CHECK(fsw__partner_last_known(&s, &pt, 100, &out) == 0); /* never heard */
  pt.last.tick = 40;
  pt.last.t_ns = 4000000000LL;
  pt.last.nav_ok = 1;
  pt.last.r[0] = 20.0;
  pt.last.q[0] = 1.0;
  pt.last.tip[1][0] = 20.5;
  pt.alive = 1;
  SD_CHECK(fsw__partner_last_known(&s, &pt, 1041, &out) == 0); /* in the Link */
  pt.alive = 0;
  SD_CHECK(fsw__partner_last_known(&s, &pt, 1041, &out) == 1);
  const double t = 100.0, nt = s.trp.pl.n_radps * t;
  SD_CHECK(out.tick == 1040 && out.t_ns == 104000000000LL);
  SD_CHECK(fabs(out.r[0] - 20.0 * (4.0 - 3.0 * cos(nt))) < 1e-9);
  SD_CHECK(fabs(out.r[1] - 6.0 * 20.0 * (sin(nt) - nt)) < 1e-9);
  SD_CHECK(fabs(out.tip[1][0] - out.r[0] - 0.5) < 1e-9 && fabs(out.tip[1][1] - out.r[1]) < 1e-9);
  SD_CHECK(out.q[0] == 1.0 && out.nav_ok == 1);
}

/* The formation-relative estimate's two parts as the bus controller gets
 * them (fsw.c; ctrl.h ctrl_meas), on the latched restart above with both
 * dock partners (1 and 3) at their slots and their relative filters
 * running (the latches' capture measurement): the own estimate, unbanded
 * (sigmas 0), at 1 - w_rel = 0.2; the partners' part at w_rel = 0.8 with
 * the mix's sigmas of the partners alone (formest.h, w = 0: the root sum
 * of the two relative filters' sigmas over 2); the band capped at what the
 * station's tolerance allows two neighbours (0.05 m / (2 sqrt 3) per
 * axis).  And the capture gate's own attitude variance: the estimate's
 * attitude block, P_diag[6..8] summed. */
static void formation_parts(void) {
  scn_scenario scn = chain_estimated();
  const ehs_geom g = geom_of(&scn);
  const fsw_params p = {&scn, 2};
  const gd_role role = role_of(&scn, 2);
  fsw_state *s = new_fsw(&p, NULL, 0, &role);
  static fsw_out out;
  const double pose[6] = {10.01, 0.0, 0.0, 0.0, 0.0, 0.02};
  const int64_t K = 10000;
  uint64_t x = 11;
  int n_formed = 0;
  const double cap = 0.05 / (2.0 * sqrt(3.0));
  for (int64_t k = K; k < K + 300; k++) {
    fsw_in in;
    chain_estimated_in(s, &p, &g, k, K, pose, &x, &in);
    SD_CHECK(fsw_step(s, &p, &in, &out) == FSW_OK);
    const double *P = out.status.P_diag;
    SD_CHECK(s->gm.att_var_rad2 == P[6] + P[7] + P[8]);
    SD_CHECK(P[6] + P[7] + P[8] != P[3] + P[4] + P[5]);
    double sr[2][3], sv[2][3];
    const int rel = nav_rel_sigma(&s->ns, &s->np, 1, sr[0], sv[0]) && nav_rel_sigma(&s->ns, &s->np, 3, sr[1], sv[1]);
    const ctrl_meas *m = &s->ctrl_m;
    if (!rel || k == K) { /* the first tick: the guidance resumes after the estimate is made */
      SD_CHECK(m->w_rel == 0.0);
      continue;
    }
    n_formed++;
    SD_CHECK_NEAR(m->w_rel, 0.8, 1e-15);
    SD_CHECK_NEAR(s->ctrl_band_max_m, cap, 1e-15);
    for (int i = 0; i < 3; i++) {
      SD_CHECK(m->sigma_r_m[i] == 0.0 && m->sigma_v_mps[i] == 0.0); /* the own part unbanded */
      SD_CHECK_NEAR(m->sigma_rel_r_m[i], 0.5 * sqrt(sr[0][i] * sr[0][i] + sr[1][i] * sr[1][i]), 1e-15);
      SD_CHECK_NEAR(m->sigma_rel_v_mps[i], 0.5 * sqrt(sv[0][i] * sv[0][i] + sv[1][i] * sv[1][i]), 1e-15);
      SD_CHECK(m->sigma_rel_r_m[i] > 0.0);
    }
    if (n_formed == 1)
      printf("formed at tick %lld: band cap %.5f m, partners' sigma_r %.5f %.5f %.5f m\n", (long long)(k - K),
             s->ctrl_band_max_m, m->sigma_rel_r_m[0], m->sigma_rel_r_m[1], m->sigma_rel_r_m[2]);
  }
  printf("%d ticks on the two-part measurement\n", n_formed);
  SD_CHECK(n_formed >= 250);
  del_fsw(s);
  scn_free(&scn);
}

/* ---- the capture gate's view of a partner ---------------------------------- */

/* Estimated navigation: a partner's attitude variance and tips' arms come
 * from its broadcast; with no broadcast (missing, or the partner gone) or
 * one without a valid estimate (nav_ok 0, its covariance zero) its tips are
 * not known, so the gate has no relative estimate of it (rel_none 1, closed;
 * guid.h), even while its relative filter still runs (rel_none 0 before). */
static void gate_partner(void) {
  fsw_status_rec r;
  memset(&r, 0, sizeof r);
  r.nav_ok = 1;
  r.r[0] = 10.0;
  r.P_att[0] = 1e-6;
  r.P_att[1] = 2e-6;
  r.P_att[2] = 4e-6;
  r.tip[0][0] = 13.0; /* port 0: 3 m along x */
  r.tip[1][0] = 10.0;
  r.tip[1][1] = 4.0; /* port 1: 4 m along y */
  r.tip[2][0] = 99.0; /* beyond n_ports: not read */
  for (int c = 0; c < 3; c++) {
    gd_partner g;
    memset(&g, 0, sizeof g);
    g.rel_none = 0; /* the relative filter runs */
    r.nav_ok = c != 1;
    fsw__gate_partner(&g, c == 2 ? NULL : &r, 2);
    if (c == 0) {
      SD_CHECK(g.rel_none == 0);
      SD_CHECK_NEAR(g.att_var_rad2, 7e-6, 1e-18);
      SD_CHECK_NEAR(g.tip_arm_m[0], 3.0, 1e-12);
      SD_CHECK_NEAR(g.tip_arm_m[1], 4.0, 1e-12);
      SD_CHECK(g.tip_arm_m[2] == 0.0);
    } else {
      SD_CHECK(g.rel_none == 1); /* stale / invalid, or missing: closed */
    }
  }
}

SD_TEST_MAIN(SD_CASE(latched_hold), SD_CASE(reaction_feedforward), SD_CASE(formation_keeping),
             SD_CASE(keeping_dump), SD_CASE(wheel_saturation_near),
             SD_CASE(determinism), SD_CASE(nav_events), SD_CASE(bad_input), SD_CASE(dropped_sample),
             SD_CASE(resume_latched), SD_CASE(resume_transit), SD_CASE(resume_capture),
             SD_CASE(resume_latched_estimated), SD_CASE(lost_partner_drifts), SD_CASE(resume_meeting_anchor),
             SD_CASE(gate_partner), SD_CASE(formation_parts))
