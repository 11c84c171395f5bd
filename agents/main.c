/* swarmdock-agent — the flight software of one cubesat.
 *
 *   parse the command line -> open DDS -> receive the Scenario and this
 *   agent's Plan -> init navigation and control -> announce (Command tick -1)
 *   -> per Sensors sample: navigation, guidance (the task's reference),
 *   control -> Command and AgentStatus for that tick -> on run end: close.
 *
 * Guidance is the task list (gnc/tasks.h): gotos drive the pose, EHS
 * tasks the joints of their port, magnet / capture / release tasks the
 * port's coil; the bus controller (gnc/ctrl.h) holds or moves the pose
 * while the EHS controllers (gnc/ehs_ctrl.h) move the joints.  References
 * are functions of the plan and sim time only, so a restarted agent picks
 * up the same ones.
 *
 * EHS ports, per tick (tasks.h tsk_port_mode):
 *   braked   no task, or a capture/release ended and not latched: brakes on;
 *   track    an ehs task: position control with its J1 controller;
 *   capture, hold, release: COMPLIANT (ehs_ctrl.h compliant mode: J1 force
 *            control with a 0.02 N preload toward extension and damping,
 *            J2/J3 soft impedance about the joints at the moment compliance
 *            started), so the magnets pull the tips together and a latch
 *            never fights a position loop or a brake.  The anchor is taken
 *            on entering compliance and kept through capture -> hold.
 * In every mode the drives' reactions are fed forward to the bus
 * controller, which keeps holding its pose (goto / hold) as usual.
 * Coil current per port (Command.coil_i_A) from the magnet / capture /
 * release tasks (0 A without one: the permanent magnet only); a release
 * commands mag_coil_cancel_current_A of the coil (world/magnet.h).  A
 * capture or release that fails sends a task_failed event; it is never
 * counted in tasks_done, so the run cannot meet `all_tasks_done`.
 *
 * Navigation (nav/nav.h): `navigation: truth` passes the world's truth
 * through; `navigation: estimated` runs the EKF on the measured sensors, and
 * guidance, the task logic and the bus controller all run on its estimate
 * (the joint encoders are read as they are in both modes).  Its inputs
 * besides the own Sensors sample:
 *   the commanded thrust acceleration over the last interval: the net bus
 *     force of the command the world applied then (tick k - 1 - latency:
 *     the thrust minus the EHS reaction feed-forward, which cancels the
 *     drives' reaction on the bus) over the folded mass;
 *   the partners' broadcasts: every other agent's AgentStatus (estimate,
 *     P_diag, tip_est_LVLH), relayed by the world in one Link sample (the
 *     inter-satellite link: idl/swarm.idl) -- N messages a tick instead of
 *     every agent's status to every other.  For a result that does not
 *     depend on scheduling, tick k always uses each partner's status of
 *     tick k - 1: each agent writes its status of k - 1 before its command,
 *     the world waits for both and writes Link(k - 1) before Sensors(k),
 *     and the agent waits for that Link (it cannot deadlock: it is written
 *     before the Sensors the agent is answering).  The agent keeps the last
 *     few ticks per partner and tip velocities come from the statuses of
 *     k - 1 and k - 2.  A partner absent from the newest Link (lost) is not
 *     used by the guidance until it is back; navigation takes its newest
 *     status of the last STATUS_RING ticks and ages it out itself.
 * AgentStatus carries the cubesat's own-sensor estimate (r_est, v_est,
 * q_est; nav.h: the partners fuse it as information independent of their
 * own, so it never contains theirs), nav_tier (0 truth, 1 GNSS, 2 vision,
 * 3 capture), P_diag (all zero: no valid estimate this tick) and
 * tip_est_LVLH of the ports the cubesat has (from that estimate and the
 * encoders through ehs_geom: tip at C + (x - x_folded/2) d); pos_error_m
 * is that of the fused estimate the controller holds.
 *
 * AgentStatus.mode: 0 idle / holding the initial pose, 1 goto (a goto in
 * force, arrived or not), 2 free drift, 3 capture (a port capturing),
 * 4 hold (a port latched and compliant), 5 release (a port releasing);
 * when ports differ the first of release, capture, hold wins, and any of
 * them wins over goto.  task_index: the task behind the mode (the goto for
 * 0/1, the port's task for 3/4/5, -1 none).
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "att.h"
#include "ctrl.h"
#include "ehs_ctrl.h"
#include "ehs_geom.h"
#include "guid.h"
#include "magnet.h"
#include "nav.h"
#include "orbit.h"
#include "scenario.h"
#include "sd_dds.h"
#include "tasks.h"
#include "transit.h"

#define EXIT_OK 0
#define EXIT_USAGE 2
#define EXIT_FAILED 3

/* A partner's AgentStatus of one tick, as nav needs it. */
typedef struct status_rec {
  int64_t tick;              /* -1 empty */
  int64_t t_ns;              /* [ns] */
  int nav_ok;                /* P_diag of the position > 0: a valid estimate */
  double r[3], v[3], P_r[3], P_v[3]; /* [m], [m/s], [m^2], [m^2/s^2] LVLH */
  double q[4];               /* attitude estimate LVLH<-B */
  double tip[VEH_MAX_EHS_PORTS][3]; /* [m] LVLH */
  int mode;                  /* AgentStatus.mode */
  int joined;                /* AgentStatus.joined */
  int32_t latched_mask;      /* AgentStatus.latched_mask */
} status_rec;

#define STATUS_RING 8 /* ticks kept per partner */

typedef struct partner_track {
  int32_t id;
  int n_ports;               /* its EHS ports (scenario) */
  double mass_kg;            /* its folded mass (scenario) */
  status_rec ring[STATUS_RING]; /* by tick % STATUS_RING */
  int alive;                 /* in the newest Link (or none received yet) */
} partner_track;

typedef struct agent {
  int32_t id;
  scn_scenario scn;
  const scn_agent *me;
  sdd_ctx dds;
  dds_entity_t ws, rd_scn, rd_plan, rd_sens, wr_cmd, wr_status, wr_event;
  tsk_state tasks;
  nav_params np;
  nav_state ns;
  ctrl_params cp;
  ctrl_state cs;
  ehs_geom geom;
  int n_ports;
  double arm_B[VEH_MAX_EHS_PORTS][3]; /* [m] thrust point (folded COM) to each port's
                                         joint centre C, body axes */
  ehs_ctrl_params ep[VEH_MAX_EHS_PORTS][3]; /* per port, per J1 controller kind */
  ehs_ctrl_state es[VEH_MAX_EHS_PORTS][3];
  ehs_ctrl_comp_params cp_comp;              /* compliant mode (capture, hold, release) */
  ehs_ctrl_comp_state cs_comp[VEH_MAX_EHS_PORTS];
  tsk_port_mode port_mode[VEH_MAX_EHS_PORTS]; /* of the previous tick */
  mag_coil_params coil;                      /* the end effectors' coil (mag_coil_default) */
  double dt_s;
  double mass_kg;                            /* folded mass (veh_mass_properties) */
  double box_C_B[VEH_MAX_EHS_PORTS][3];      /* [m] each port's joint centre C from the bus origin */
  /* estimated navigation */
  int estimated;
  dds_entity_t rd_link, ws_link, rc_link; /* the world's Link (the partners' statuses) */
  int64_t link_tick;                      /* tick of the newest Link taken, -1 none */
  partner_track *partners;                   /* every other agent of the scenario */
  size_t n_partners;
  nav_partner *nav_partners;                 /* this tick's broadcasts for nav */
  nav_sample nav_in;                         /* this tick's navigation input */
  struct {
    int64_t tick;                            /* -1 empty */
    double f_net_B[3];                       /* [N] net commanded bus force */
  } cmd_hist[4];                             /* by tick % 4 */
  /* formation role (guid.h): the guidance decides, the tasks and the
   * transit execute */
  int has_role;
  gd_role role;
  gd_params gp;
  gd_state gs;
  gd_out go;                                 /* this tick's guidance output */
  int structure_edges;                       /* docks of the whole scenario / 2 */
  tr_params trp;
  tr_state tr;
  int tr_ready;                              /* tr_init done */
  int transit_on;                            /* the transit's plan is the pose reference */
  int64_t transit_goto_end_ns;               /* [ns] no plan at all: when the straight goto
                                                standing in for the transit ends (0 none) */
  double transit_goal[6];                    /* its goal pose (the approach goto's start) */
  long approach_task;                        /* tsk index of the approach goto, -1 none */
  long port_task[VEH_MAX_EHS_PORTS];         /* tsk index of the task of guid's newest action per port */
  uint32_t port_seq[VEH_MAX_EHS_PORTS];      /* that action's seq */
  int station_reached;                       /* STATION seen once (the slot task done) */
  ctrl_keep_params kp;
  int keep_on;                               /* flying the structure as one body */
  double keep_ref[3];                        /* [m] LVLH its centre of mass's reference */
  double keep_d[3];                          /* [m] LVLH this bus from that centre when keeping began */
  int32_t latched_mask;                      /* this tick's latch switches */
  int32_t anchor_mask;                       /* the latches the attitude anchor was taken with */
  double anchor_q[4];                        /* attitude reference while latched (LVLH<-B) */
  tsk_refs last_ref;                         /* the previous tick's references */
  int have_ref;
  int last_nav_err;                          /* reported once per change */
} agent;




static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock-agent --id K [--domain D] [--tag T] [--help]\n"
          "  The GNC of cubesat K: waits for the Scenario and its Plan on DDS domain D\n"
          "  (default 0, discovery tag T), answers every Sensors sample with a Command\n"
          "  and an AgentStatus, and exits when the world ends the run.\n"
          "  Exit: 0 run ended, 2 bad command line, 3 failure (DDS, no scenario).\n");
}

/* Keep only this agent's Plan samples in the reader cache (its Sensors
 * arrive in its own partition). */
static bool mine_plan(const void *sample, void *arg) {
  return ((const swarm_Plan *)sample)->agent == *(const int32_t *)arg;
}

/* Block until one valid sample is taken from `rd` (transient-local
 * topics: the newest is delivered on match). */
static int take_one(agent *a, dds_entity_t rd, double timeout_s, int (*use)(agent *, const void *)) {
  dds_entity_t rc = dds_create_readcondition(rd, DDS_ANY_STATE);
  dds_waitset_attach(a->ws, rc, rc);
  double t0 = sdd_now_s();
  int ret = -1;
  while (ret == -1 && !sdd_stop && sdd_now_s() - t0 < timeout_s) {
    dds_waitset_wait(a->ws, NULL, 0, DDS_MSECS(200));
    void *buf[1] = {NULL};
    dds_sample_info_t si;
    while (ret == -1 && dds_take(rd, buf, &si, 1, 1) > 0) {
      if (si.valid_data) ret = use(a, buf[0]);
      dds_return_loan(rd, buf, 1);
    }
  }
  dds_waitset_detach(a->ws, rc);
  dds_delete(rc);
  return ret;
}

static int use_scenario(agent *a, const void *sample) {
  const swarm_Scenario *m = sample;
  char err[SCN_ERR_LEN];
  if (m->version != swarm_SCHEMA_VERSION) {
    fprintf(stderr, "swarmdock-agent %d: Scenario schema %d, this build speaks %d\n", a->id,
            m->version, swarm_SCHEMA_VERSION);
    return -2;
  }
  if (scn_parse(&a->scn, m->yaml, strlen(m->yaml), "Scenario", err) != SCN_OK) {
    fprintf(stderr, "swarmdock-agent %d: %s\n", a->id, err);
    return -2;
  }
  a->me = scn_find_agent(&a->scn, a->id);
  if (a->me == NULL) {
    fprintf(stderr, "swarmdock-agent %d: not an agent of scenario %s\n", a->id, a->scn.name);
    return -2;
  }
  return 0;
}

#define ROLE_SLOT 5 /* swarm::Task kinds of a formation role (idl/swarm.idl) */
#define ROLE_DOCK 6

/* The formation role in the Plan (slot and dock tasks) into a->role; no
 * slot: no role.  A role agent takes no other tasks (its guidance appends
 * them).  0, or -1 with the error line. */
static int use_role(agent *a, const swarm_Plan *m) {
  gd_role *r = &a->role;
  memset(r, 0, sizeof *r);
  r->id = a->id;
  r->undock_ns = -1;
  int slots = 0, others = 0;
  for (uint32_t i = 0; i < m->tasks._length; i++) {
    const swarm_Task *w = &m->tasks._buffer[i];
    if (w->kind == ROLE_SLOT) {
      slots++;
      r->t0_ns = w->t_ns;
      memcpy(r->slot, w->pose, sizeof r->slot);
      memcpy(r->approach_dir, w->approach_dir, sizeof r->approach_dir);
      r->approach_m = w->tolerance_m;
      r->transit_s = 1e-9 * (double)w->duration_ns;
      r->root = (w->flags & 1) != 0;
      r->keep = (w->flags & 2) != 0;
      r->undock_ns = w->undock_ns;
    } else if (w->kind == ROLE_DOCK) {
      if (r->n_docks == GD_MAX_DOCKS) {
        fprintf(stderr, "swarmdock-agent %d: Plan has more than %d dock tasks\n", a->id, GD_MAX_DOCKS);
        return -1;
      }
      gd_dock *d = &r->docks[r->n_docks++];
      d->port = w->port;
      d->partner_id = w->partner;
      d->partner_port = w->partner_port;
      d->type = w->edge_type;
      d->j2_rad = w->j2_rad;
      d->x_m = w->extend_m;
      d->deploy_s = 1e-9 * (double)w->duration_ns;
      d->capture_timeout_s = 1e-9 * (double)w->timeout_ns;
      d->current_A = w->current_A;
    } else {
      others++;
    }
  }
  if (slots == 0 && r->n_docks == 0) return 0;
  if (slots != 1 || others > 0) {
    fprintf(stderr, "swarmdock-agent %d: Plan: a formation role needs exactly one slot task and no other "
                    "tasks than docks (got %d slots, %d others)\n", a->id, slots, others);
    return -1;
  }
  gd_default_params(&a->gp);
  const int rc = gd_init(&a->gs, &a->gp, r);
  if (rc < 0) {
    fprintf(stderr, "swarmdock-agent %d: Plan: formation role: %s\n", a->id, gd_strerror(rc));
    return -1;
  }
  a->has_role = 1;
  /* the whole structure's edges: every dock of the resolved scenario is one end */
  size_t ends = 0;
  for (size_t i = 0; i < a->scn.n_tasks; i++) ends += a->scn.tasks[i].kind == SCN_TASK_DOCK;
  a->structure_edges = (int)(ends / 2);
  return 0;
}

static int use_plan(agent *a, const void *sample) {
  const swarm_Plan *m = sample;
  if (m->agent != a->id) return -1;
  const size_t n_all = m->tasks._length;
  tsk_task *t = calloc(n_all ? n_all : 1, sizeof *t);
  if (!t) return -2;
  mag_coil_default(&a->coil);
  if (use_role(a, m) < 0) {
    free(t);
    return -2;
  }
  size_t n = 0;
  for (size_t i = 0; i < n_all; i++) {
    const swarm_Task *w = &m->tasks._buffer[i];
    if (w->kind == ROLE_SLOT || w->kind == ROLE_DOCK) continue; /* the role's (use_role) */
    if (w->kind < TSK_GOTO || w->kind > TSK_RELEASE) {
      fprintf(stderr, "swarmdock-agent %d: Plan task %zu has an unknown kind %d\n", a->id, i, (int)w->kind);
      free(t);
      return -2;
    }
    if (w->kind == TSK_MAGNET || w->kind == TSK_CAPTURE) {
      /* the coil's strict limit (magnet.h): the scenario refused this at load */
      const mag_coil_cmd cc = {.powered = 1, .i_cmd_A = w->current_A};
      char why[128];
      if (mag_coil_validate(&a->coil, &cc, why, sizeof why) != MAG_OK) {
        fprintf(stderr, "swarmdock-agent %d: Plan task %zu: %s\n", a->id, i, why);
        free(t);
        return -2;
      }
    }
    t[n].kind = (tsk_kind)w->kind;
    t[n].t0_ns = w->t_ns;
    t[n].T_ns = w->duration_ns;
    t[n].tol_m = w->tolerance_m;
    t[n].tol_rad = w->tolerance_rad;
    memcpy(t[n].pose, w->pose, sizeof t[n].pose);
    t[n].profile = w->profile == 1 ? TRAJ_TRIANGULAR : TRAJ_TRAPEZOIDAL;
    t[n].port = w->port;
    t[n].joints = (unsigned)w->joints;
    t[n].j2_rad = w->j2_rad;
    t[n].j3_rad = w->j3_rad;
    t[n].x_m = w->extend_m;
    t[n].ctrl = w->controller == 1 ? EHS_CTRL_PID : w->controller == 2 ? EHS_CTRL_MPC : EHS_CTRL_GAIN_SCHEDULED;
    t[n].partner = w->partner;
    t[n].partner_port = w->partner_port;
    t[n].current_A = w->current_A;
    t[n].timeout_ns = w->timeout_ns;
    n++;
  }
  ehs_geom_for_mass(&a->geom, a->scn.vehicle.ehs_mass_kg);
  tsk_params tp;
  tsk_default_params(&tp, a->me->ehs_ports, ehs_x_folded(&a->geom), mag_coil_cancel_current_A(&a->coil));
  int r = tsk_init(&a->tasks, &tp, t, n, a->me->pose);
  free(t);
  if (r < 0) {
    fprintf(stderr, "swarmdock-agent %d: Plan has a task this cubesat cannot run (a port it lacks, "
                    "a bad current or timeout)\n", a->id);
    return -2;
  }
  return 0;
}

/* One task event; a port task names its port (and a capture its partner). */
static void task_event(agent *a, const swarm_Sensors *s, const char *kind, long i, const char *why) {
  char detail[96];
  const tsk_task *t = &a->tasks.task[i];
  snprintf(detail, sizeof detail, "task %ld%s%s", i, why ? ": " : "", why ? why : "");
  if (t->kind == TSK_GOTO)
    sdd_event(a->wr_event, s->tick, s->t_ns, kind, a->id, detail);
  else if (t->kind == TSK_CAPTURE)
    sdd_event_pair(a->wr_event, s->tick, s->t_ns, kind, a->id, t->port, t->partner, t->partner_port, detail);
  else
    sdd_event_pair(a->wr_event, s->tick, s->t_ns, kind, a->id, t->port, 0, -1, detail);
}

static void events(agent *a, const swarm_Sensors *s, const tsk_events *ev) {
  for (int i = 0; i < ev->n_started; i++) task_event(a, s, "task_started", ev->started[i], NULL);
  for (int i = 0; i < ev->n_done; i++) task_event(a, s, "task_done", ev->done[i], NULL);
  for (int i = 0; i < ev->n_failed; i++) {
    const long k = ev->failed[i];
    const tsk_task *t = &a->tasks.task[k];
    const int late = t->timeout_ns > 0 && s->t_ns - t->t0_ns >= t->timeout_ns;
    const char *why = t->kind == TSK_CAPTURE ? (late ? "no latch before the timeout" : "superseded before the latch")
                                             : (late ? "still latched at the timeout" : "superseded before the unlatch");
    task_event(a, s, "task_failed", k, why);
  }
}

static const char *port_mode_name(tsk_port_mode m) {
  switch (m) {
  case TSK_PORT_BRAKED: return "braked";
  case TSK_PORT_TRACK: return "track";
  case TSK_PORT_CAPTURE: return "capture";
  case TSK_PORT_HOLD: return "hold";
  case TSK_PORT_RELEASE: return "release";
  }
  return "?";
}

static int is_compliant(tsk_port_mode m) {
  return m == TSK_PORT_CAPTURE || m == TSK_PORT_HOLD || m == TSK_PORT_RELEASE;
}

/* AgentStatus.mode and task_index (file comment). */
static void status_mode(const agent *a, const tsk_refs *ref, int32_t *mode, int32_t *task) {
  static const tsk_port_mode order[3] = {TSK_PORT_RELEASE, TSK_PORT_CAPTURE, TSK_PORT_HOLD};
  static const int32_t code[3] = {5, 3, 4};
  *task = (int32_t)ref->cur_pose;
  if (a->me->free_drift) {
    *mode = 2;
    return;
  }
  for (int o = 0; o < 3; o++)
    for (int p = 0; p < a->n_ports; p++)
      if (ref->port_mode[p] == order[o]) {
        *mode = code[o];
        *task = (int32_t)ref->cur_port[p];
        return;
      }
  *mode = ref->cur_pose >= 0 ? 1 : 0;
}

static double clamp(double v, double lim) { return v > lim ? lim : v < -lim ? -lim : v; }

/* ---- partners' AgentStatus (estimated navigation) ----------------------- */

static partner_track *partner_of(agent *a, int32_t id) {
  for (size_t i = 0; i < a->n_partners; i++)
    if (a->partners[i].id == id) return &a->partners[i];
  return NULL;
}

static void store_status(agent *a, const swarm_AgentStatus *m) {
  partner_track *pt = partner_of(a, m->agent);
  if (pt == NULL || m->tick < 0) return; /* own echo, or not of this scenario */
  status_rec *r = &pt->ring[m->tick % STATUS_RING];
  if (r->tick > m->tick) return; /* older than what the slot holds */
  r->tick = m->tick;
  r->t_ns = m->t_ns;
  /* a valid estimate: a covariance, or the truth (navigation: truth) */
  r->nav_ok = m->nav_tier == NAV_TIER_CODE_TRUTH || (m->P_diag[0] > 0.0 && m->P_diag[1] > 0.0 && m->P_diag[2] > 0.0);
  for (int i = 0; i < 3; i++) {
    r->r[i] = m->r_est_LVLH[i];
    r->v[i] = m->v_est_LVLH[i];
    r->P_r[i] = m->P_diag[i];
    r->P_v[i] = m->P_diag[3 + i];
  }
  memcpy(r->q, m->q_est_LVLH_B, sizeof r->q);
  memcpy(r->tip, m->tip_est_LVLH, sizeof r->tip);
  r->mode = m->mode;
  r->joined = m->joined;
  r->latched_mask = m->latched_mask;
}

/* Take every Link sample the reader holds: its statuses into the partners'
 * rings; a partner absent from the newest Link is gone (lost, or its
 * status was late) until it reappears. */
static void drain_link(agent *a) {
  void *buf[8] = {NULL};
  dds_sample_info_t si[8];
  int n;
  while ((n = dds_take(a->rd_link, buf, si, 8, 8)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_Link *m = buf[i];
      if (!si[i].valid_data || m->tick <= a->link_tick) continue;
      a->link_tick = m->tick;
      for (size_t k = 0; k < a->n_partners; k++) a->partners[k].alive = 0;
      for (uint32_t k = 0; k < m->status._length; k++) {
        partner_track *pt = partner_of(a, m->status._buffer[k].agent);
        if (pt == NULL) continue; /* the own echo */
        store_status(a, &m->status._buffer[k]);
        pt->alive = 1;
      }
    }
    dds_return_loan(a->rd_link, buf, n);
  }
}

/* Wait for the world's Link of tick k - 1 (written before Sensors of k, so
 * it is all but always in already); after the tick timeout, go on with
 * what there is. */
static void sync_partners(agent *a, int64_t k) {
  drain_link(a);
  if (k < 1 || a->link_tick >= k - 1) return;
  const double t0 = sdd_now_s();
  while (a->link_tick < k - 1 && !sdd_stop) {
    if (sdd_now_s() - t0 > a->scn.timeouts.tick_s) {
      fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": no Link of tick %" PRId64 " within %g s; using what came\n",
              a->id, k, k - 1, a->scn.timeouts.tick_s);
      return;
    }
    dds_waitset_wait(a->ws_link, NULL, 0, DDS_MSECS(20));
    drain_link(a);
  }
}

static const status_rec *ring_get(const partner_track *pt, int64_t tick) {
  const status_rec *r = tick >= 0 ? &pt->ring[tick % STATUS_RING] : NULL;
  return r != NULL && r->tick == tick ? r : NULL;
}

/* The partners' broadcasts for tick k: each one's status of tick k - 1, else
 * its newest before k - 1 (nav ages it out when too old). */
static int gather_partners(agent *a, int64_t k) {
  int n = 0;
  for (size_t i = 0; i < a->n_partners && n < NAV_MAX_PARTNERS; i++) {
    const partner_track *pt = &a->partners[i];
    const status_rec *r = NULL;
    for (int64_t t = k - 1; t >= k - STATUS_RING && t >= 0 && r == NULL; t--) r = ring_get(pt, t);
    if (r == NULL || !r->nav_ok) continue;
    nav_partner *b = &a->nav_partners[n++];
    memset(b, 0, sizeof *b);
    b->id = pt->id;
    b->t_ns = r->t_ns;
    memcpy(b->r_L, r->r, sizeof b->r_L);
    memcpy(b->v_L, r->v, sizeof b->v_L);
    memcpy(b->P_r_diag, r->P_r, sizeof b->P_r_diag);
    memcpy(b->P_v_diag, r->P_v, sizeof b->P_v_diag);
    const status_rec *r0 = ring_get(pt, r->tick - 1); /* for the tips' velocities */
    const double dt = r0 != NULL ? 1e-9 * (double)(r->t_ns - r0->t_ns) : 0.0;
    for (int p = 0; p < pt->n_ports && p < NAV_MAX_PORTS; p++) {
      b->tip_mask |= 1u << p;
      memcpy(b->tip_L[p], r->tip[p], sizeof b->tip_L[p]);
      /* the tip's velocity: the bus's plus the rate of the tip's offset from
       * the bus (smooth, unlike a difference of the tip itself, which jumps
       * with every GNSS update of the bus estimate) */
      for (int j = 0; j < 3; j++) b->tip_v_L[p][j] = r->v[j];
      if (r0 != NULL && r0->nav_ok && dt > 0.0)
        for (int j = 0; j < 3; j++)
          b->tip_v_L[p][j] += ((r->tip[p][j] - r->r[j]) - (r0->tip[p][j] - r0->r[j])) / dt;
    }
  }
  return n;
}

/* Own tip of port p from the bus origin, body axes, from the encoders
 * (ehs_geom.h: the contact point at C + (x - x_folded/2) d). */
static void tip_B_of(const agent *a, const swarm_Sensors *s, int p, double tip[3]) {
  double a3[3], a2[3], d[3];
  ehs_axes_B(p, s->ehs_q3_rad[p], s->ehs_q2_rad[p], a3, a2, d);
  const double l = ehs_x_of_y(&a->geom, s->ehs_y_m[p]) - 0.5 * ehs_x_folded(&a->geom);
  for (int i = 0; i < 3; i++) tip[i] = a->box_C_B[p][i] + l * d[i];
}

/* The docking port (a compliant port of the previous tick) and its partner. */
static void dock_target(const agent *a, const swarm_Sensors *s, nav_sample *ns) {
  ns->dock_port = -1;
  ns->dock_partner = 0;
  ns->dock_partner_port = -1;
  if (!a->have_ref) return;
  for (int p = 0; p < a->n_ports; p++) {
    const tsk_port_mode m = a->last_ref.port_mode[p];
    if (m != TSK_PORT_CAPTURE && m != TSK_PORT_HOLD && m != TSK_PORT_RELEASE) continue;
    ns->dock_port = p;
    if (s->latched[p] && s->latch_peer[p] > 0) {
      ns->dock_partner = s->latch_peer[p];
      ns->dock_partner_port = s->latch_peer_port[p];
    } else {
      const long ti = a->last_ref.cur_port[p];
      if (ti >= 0 && (size_t)ti < a->tasks.n && a->tasks.task[ti].kind == TSK_CAPTURE) {
        ns->dock_partner = a->tasks.task[ti].partner;
        ns->dock_partner_port = a->tasks.task[ti].partner_port;
      }
    }
    return;
  }
}

/* The navigation sample of this tick. */
static void nav_input(agent *a, const swarm_Sensors *s, nav_sample *ns) {
  memset(ns, 0, sizeof *ns);
  ns->t_ns = s->t_ns;
  ns->valid = 1;
  memcpy(ns->r, s->r_LVLH, sizeof ns->r);
  memcpy(ns->v, s->v_LVLH, sizeof ns->v);
  memcpy(ns->q, s->q_LVLH_B, sizeof ns->q);
  memcpy(ns->w_B, s->omega_B, sizeof ns->w_B);
  ns->n_ports = a->n_ports;
  for (int p = 0; p < a->n_ports; p++) tip_B_of(a, s, p, ns->tip_B[p]);
  if (!a->estimated) return;
  ns->gnss_valid = s->gnss_valid;
  ns->gnss_t_ns = s->gnss_t_ns;
  memcpy(ns->gnss_r, s->gnss_r_LVLH, sizeof ns->gnss_r);
  memcpy(ns->gnss_v, s->gnss_v_LVLH, sizeof ns->gnss_v);
  ns->gyro_valid = s->gyro_valid;
  memcpy(ns->gyro_B, s->gyro_B, sizeof ns->gyro_B);
  ns->star_valid = s->star_valid;
  memcpy(ns->star_q, s->star_q_LVLH_B, sizeof ns->star_q);
  const uint32_t nv = s->vision._length < NAV_MAX_VISION ? s->vision._length : NAV_MAX_VISION;
  ns->n_vision = (int)nv;
  for (uint32_t k = 0; k < nv; k++) {
    const swarm_VisionTarget *t = &s->vision._buffer[k];
    nav_vision *m = &ns->vision[k];
    m->owner = t->owner;
    m->kind = t->kind;
    m->port = t->port;
    m->cam = t->cam;
    memcpy(m->p_B, t->p_B, sizeof m->p_B);
    m->sigma_m = t->sigma_m;
  }
  /* the command the world applied over (k - 1, k]: that of tick k - 1 - latency */
  const int64_t kc = s->tick - 1 - (int64_t)a->scn.command_latency_ticks;
  if (kc >= 0 && a->cmd_hist[kc % 4].tick == kc)
    for (int i = 0; i < 3; i++) ns->a_cmd_B[i] = a->cmd_hist[kc % 4].f_net_B[i] / a->mass_kg;
  for (int p = 0; p < a->n_ports; p++) {
    ns->latched[p] = s->latched[p] != 0;
    ns->latch_peer[p] = s->latch_peer[p];
    ns->latch_peer_port[p] = s->latch_peer_port[p];
  }
  dock_target(a, s, ns);
  sync_partners(a, s->tick);
  ns->n_partners = gather_partners(a, s->tick);
  ns->partners = a->nav_partners;
}

/* ---- formation role (guid.h; transit.h) ------------------------------- */

/* A partner's broadcast for tick k: of tick k - 1, else its newest before
 * (as gather_partners); NULL none or gone. */
static const status_rec *partner_status(const partner_track *pt, int64_t k) {
  if (!pt->alive) return NULL;
  for (int64_t t = k - 1; t >= k - STATUS_RING && t >= 0; t--) {
    const status_rec *r = ring_get(pt, t);
    if (r != NULL) return r;
  }
  return NULL;
}

/* The others as obstacles of the transit (transit.h tr_obstacles_from),
 * nearest first: as many as the map holds (PL_MAX_OBSTACLES; a far one
 * left out is replanned around when it comes near). */
static int role_obstacles(agent *a, int64_t k, const double me[3], pl_obstacle *obs, int *n_obs) {
  tr_partner tp[GD_MAX_PARTNERS];
  double d2[GD_MAX_PARTNERS];
  int n = 0;
  for (size_t i = 0; i < a->n_partners && n < GD_MAX_PARTNERS; i++) {
    const status_rec *r = partner_status(&a->partners[i], k);
    if (r == NULL || !r->nav_ok) continue;
    tr_partner o;
    memset(&o, 0, sizeof o);
    o.valid = 1;
    memcpy(o.r_LVLH, r->r, sizeof o.r_LVLH);
    memcpy(o.q_LVLH_B, r->q, sizeof o.q_LVLH_B);
    o.n_ports = a->partners[i].n_ports;
    memcpy(o.tip_LVLH, r->tip, sizeof o.tip_LVLH);
    const double dd = (r->r[0] - me[0]) * (r->r[0] - me[0]) + (r->r[1] - me[1]) * (r->r[1] - me[1]) +
                      (r->r[2] - me[2]) * (r->r[2] - me[2]);
    int j = n++; /* insertion by distance (ties: agent order) */
    while (j > 0 && d2[j - 1] > dd) {
      tp[j] = tp[j - 1];
      d2[j] = d2[j - 1];
      j--;
    }
    tp[j] = o;
    d2[j] = dd;
  }
  int rc;
  while ((rc = tr_obstacles_from(&a->trp, tp, n, obs, PL_MAX_OBSTACLES, n_obs)) == TR_ETOOMANY && n > 0) n--;
  return rc;
}

/* The centre of mass of the whole formation (every agent's broadcast of
 * tick k - 1 and the own estimate) and whether the structure is complete:
 * every agent joined and latched, and as many latches as the formation
 * has edges.  0, or -1 when an agent's broadcast is missing. */
static int structure_state(agent *a, int64_t k, const nav_estimate *e, double c[3], double cd[3], int *complete) {
  double m = a->mass_kg;
  int ports = 0, joined = gd_joined(&a->gs);
  for (int i = 0; i < 3; i++) {
    c[i] = a->mass_kg * e->r[i];
    cd[i] = a->mass_kg * e->v[i];
  }
  for (int p = 0; p < a->n_ports; p++) ports += (a->latched_mask >> p) & 1;
  for (size_t j = 0; j < a->n_partners; j++) {
    const partner_track *pt = &a->partners[j];
    const status_rec *r = partner_status(pt, k);
    if (r == NULL || !r->nav_ok) return -1;
    for (int i = 0; i < 3; i++) {
      c[i] += pt->mass_kg * r->r[i];
      cd[i] += pt->mass_kg * r->v[i];
    }
    m += pt->mass_kg;
    joined &= r->joined != 0;
    for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) ports += (r->latched_mask >> p) & 1;
  }
  for (int i = 0; i < 3; i++) {
    c[i] /= m;
    cd[i] /= m;
  }
  *complete = joined && a->structure_edges > 0 && ports == 2 * a->structure_edges;
  return 0;
}

static gd_task_status port_task_status(const agent *a, int p) {
  const long i = a->port_task[p];
  if (i < 0) return GD_TASK_NONE;
  switch (a->tasks.status[i]) {
  case TSK_DONE: return GD_TASK_DONE;
  case TSK_FAILED: return GD_TASK_FAILED;
  default: return GD_TASK_RUNNING;
  }
}

static void role_plan_event(agent *a, const swarm_Sensors *s, int rc, int n_obs) {
  tr_info ti;
  tr_get_info(&a->tr, &ti);
  char d[160];
  /* no wall time here: the events of a seed are the same in every run */
  snprintf(d, sizeof d, "%s: %s, %d steps over %.0f s, %d obstacles, clearance %.2f m, goal error %.3g m%s%s",
           rc == 1 || rc == 0 ? "planned" : tr_strerror(rc),
           ti.fallback == TR_FB_NONE ? "three-stage" : ti.fallback == TR_FB_UNCONVERGED ? "unconverged stage 3 (fallback)" : "free-space fallback",
           ti.n_steps, ti.T_s, n_obs, -ti.keepout_violation_m, ti.goal_err_m,
           ti.pl_err ? ", planner: " : "", ti.pl_err ? pl_strerror(ti.pl_err) : "");
  sdd_event(a->wr_event, s->tick, s->t_ns, "plan", a->id, d);
}

/* Append one task for a guidance action at this tick; its index or -1. */
static long role_task(agent *a, const swarm_Sensors *s, const gd_action *ac) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.t0_ns = s->t_ns;
  t.port = ac->port;
  t.partner_port = -1;
  switch (ac->kind) {
  case GD_ACT_APPROACH:
    t.kind = TSK_GOTO;
    t.T_ns = (int64_t)llround(ac->T_s * 1e9);
    memcpy(t.pose, ac->pose, sizeof t.pose);
    t.profile = TRAJ_TRAPEZOIDAL;
    t.tol_m = a->gp.station_tol_m;
    t.tol_rad = 0.01;
    t.port = 0;
    return tsk_append(&a->tasks, &t, a->transit_goal);
  case GD_ACT_EXTEND:
  case GD_ACT_RETRACT:
    t.kind = TSK_EHS;
    t.T_ns = (int64_t)llround(ac->T_s * 1e9);
    t.joints = TSK_J2 | TSK_J3 | TSK_X;
    t.j2_rad = ac->kind == GD_ACT_EXTEND ? ac->j2_rad : 0.0;
    t.x_m = ac->kind == GD_ACT_EXTEND ? ac->x_m : ehs_x_folded(&a->geom);
    t.ctrl = EHS_CTRL_GAIN_SCHEDULED;
    t.tol_m = 0.02;
    t.tol_rad = 0.5 * M_PI / 180.0;
    return tsk_append(&a->tasks, &t, NULL);
  case GD_ACT_CAPTURE:
    t.kind = TSK_CAPTURE;
    t.partner = ac->partner;
    t.partner_port = ac->partner_port;
    t.current_A = ac->current_A;
    t.timeout_ns = (int64_t)llround(ac->timeout_s * 1e9);
    return tsk_append(&a->tasks, &t, NULL);
  case GD_ACT_RELEASE:
    t.kind = TSK_RELEASE;
    t.timeout_ns = (int64_t)llround(ac->timeout_s * 1e9);
    return tsk_append(&a->tasks, &t, NULL);
  default: return -1;
  }
}

/* The guidance of this tick: measurements and partners in, actions
 * executed (a transit planned, tasks appended), events out. */
static void role_step(agent *a, const swarm_Sensors *s, const nav_estimate *e) {
  static gd_meas gm; /* large (the partners); one agent per process */
  memset(&gm, 0, sizeof gm);
  gm.t_ns = s->t_ns;
  memcpy(gm.r, e->r, sizeof gm.r);
  memcpy(gm.v, e->v, sizeof gm.v);
  if (a->transit_on) {
    traj_ref tref;
    gm.transit_done = tr_ref(&a->tr, s->t_ns, &tref) == 0 && tref.done;
  } else if (a->transit_goto_end_ns > 0) { /* the straight goto instead of a plan */
    gm.transit_done = s->t_ns >= a->transit_goto_end_ns;
  }
  if (a->approach_task >= 0) {
    const tsk_task *g = &a->tasks.task[a->approach_task];
    gm.approach_done = s->t_ns >= g->t0_ns + g->T_ns;
  }
  for (int p = 0; p < a->n_ports && p < GD_MAX_PORTS; p++) {
    gm.latched[p] = s->latched[p] != 0;
    gm.latch_peer[p] = s->latch_peer[p];
    gm.latch_peer_port[p] = s->latch_peer_port[p];
    gm.port_task[p] = port_task_status(a, p);
    gm.port_seq[p] = a->port_seq[p];
  }
  for (size_t i = 0; i < a->n_partners && gm.n_partners < GD_MAX_PARTNERS; i++) {
    const status_rec *r = partner_status(&a->partners[i], s->tick);
    gd_partner *g = &gm.partners[gm.n_partners++];
    g->id = a->partners[i].id;
    g->valid = r != NULL;
    g->mode = r != NULL ? r->mode : 0;
    g->joined = r != NULL && r->joined;
  }
  if (a->role.keep) {
    double c[3], cd[3];
    int complete = 0;
    gm.structure_complete = structure_state(a, s->tick, e, c, cd, &complete) == 0 && complete;
  }
  gd_out *go = &a->go;
  const int rc = gd_step(&a->gs, &gm, go);
  if (rc < 0) {
    fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": guidance: %s\n", a->id, s->tick, gd_strerror(rc));
    return;
  }
  for (int i = 0; i < go->n_events; i++) {
    const gd_event *ev = &go->events[i];
    char d[96];
    gd_event_text(ev, d, sizeof d);
    if (ev->kind == GD_EV_DOCK)
      sdd_event_pair(a->wr_event, s->tick, s->t_ns, "mode_change", a->id, ev->port, ev->partner, -1, d);
    else
      sdd_event(a->wr_event, s->tick, s->t_ns, "mode_change", a->id, d);
  }
  if (go->mode == GD_STATION) a->station_reached = 1;
  for (int i = 0; i < go->n_actions; i++) {
    const gd_action *ac = &go->actions[i];
    if (ac->kind == GD_ACT_TRANSIT) {
      pl_obstacle obs[PL_MAX_OBSTACLES];
      int n_obs = 0;
      if (role_obstacles(a, s->tick, e->r, obs, &n_obs) < 0) n_obs = 0;
      const double x0[6] = {e->r[0], e->r[1], e->r[2], e->v[0], e->v[1], e->v[2]};
      const double goal[6] = {ac->pose[0], ac->pose[1], ac->pose[2], 0, 0, 0};
      double q[4];
      att_quat_from_euler(ac->pose + 3, q);
      const int tr = tr_start(&a->tr, &a->trp, s->t_ns, x0, goal, ac->T_s, q, obs, n_obs);
      memcpy(a->transit_goal, ac->pose, sizeof a->transit_goal);
      a->transit_on = tr == 0 || tr == TR_EFALLBACK;
      role_plan_event(a, s, tr, n_obs);
      if (!a->transit_on) { /* no plan at all: a straight goto to the approach point, from
                               the hold reference (the initial pose), as the transit */
        gd_action g = *ac;
        g.kind = GD_ACT_APPROACH;
        memcpy(a->transit_goal, a->me->pose, sizeof a->transit_goal);
        a->approach_task = role_task(a, s, &g);
        memcpy(a->transit_goal, ac->pose, sizeof a->transit_goal);
        a->transit_goto_end_ns = s->t_ns + (int64_t)llround(ac->T_s * 1e9);
      }
      continue;
    }
    const long ti = role_task(a, s, ac);
    if (ti < 0) {
      fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": guidance %s: the task list refused it\n", a->id,
              s->tick, gd_action_name(ac->kind));
      continue;
    }
    if (ac->kind == GD_ACT_APPROACH) {
      a->transit_on = 0;
      a->transit_goto_end_ns = 0;
      a->approach_task = ti;
    } else if (ac->port >= 0 && ac->port < VEH_MAX_EHS_PORTS) {
      a->port_task[ac->port] = ti;
      a->port_seq[ac->port] = ac->seq;
    }
  }
  /* the transit follows the swarm: replanned when the map changes */
  if (a->transit_on) {
    pl_obstacle obs[PL_MAX_OBSTACLES];
    int n_obs = 0;
    const double x[6] = {e->r[0], e->r[1], e->r[2], e->v[0], e->v[1], e->v[2]};
    if (role_obstacles(a, s->tick, e->r, obs, &n_obs) == 0) {
      const int ur = tr_update(&a->tr, &a->trp, s->t_ns, x, obs, n_obs);
      if (ur == 1 || ur == TR_EFALLBACK || ur == TR_EBUDGET) role_plan_event(a, s, ur, n_obs);
    }
  }
}

/* Tasks done of a role: the slot once at station, each dock latched. */
static int32_t role_tasks_done(const agent *a) {
  int32_t n = a->station_reached;
  for (int d = 0; d < a->role.n_docks; d++)
    n += a->go.dock[d] == GD_DOCK_HOLD || a->go.dock[d] == GD_DOCK_DONE;
  return n;
}

static void tick(agent *a, const swarm_Sensors *s) {
  nav_input(a, s, &a->nav_in);
  if (a->has_role && !a->estimated) sync_partners(a, s->tick); /* the guidance's partners */
  nav_estimate e;
  const int nav_rc = nav_step(&a->ns, &a->np, &a->nav_in, &e, s->t_ns);
  const int nav_ok = nav_rc >= 0 && e.valid;
  if (nav_rc != a->last_nav_err) {
    fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": navigation: %s\n", a->id, s->tick, nav_strerror(nav_rc));
    a->last_nav_err = nav_rc;
  }

  swarm_Command c;
  memset(&c, 0, sizeof c);
  c.agent = a->id;
  c.tick = s->tick;
  c.t_ns = s->t_ns;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) c.ehs_braked[p] = 1;
  tsk_refs ref;
  memset(&ref, 0, sizeof ref);
  if (nav_ok) {
    /* guidance */
    tsk_meas tm;
    memset(&tm, 0, sizeof tm);
    memcpy(tm.r, e.r, sizeof tm.r);
    memcpy(tm.q, e.q, sizeof tm.q);
    tm.n_ports = a->n_ports;
    for (int p = 0; p < a->n_ports; p++) {
      tm.joint[p][0] = s->ehs_q3_rad[p];
      tm.joint[p][1] = s->ehs_q2_rad[p];
      tm.joint[p][2] = ehs_x_of_y(&a->geom, s->ehs_y_m[p]);
      tm.latched[p] = s->latched[p] != 0;
      tm.latch_peer[p] = s->latch_peer[p];
      tm.latch_peer_port[p] = s->latch_peer_port[p];
      tm.tip_dist_m[p] = s->tip_dist_m[p];
    }
    a->latched_mask = 0;
    for (int p = 0; p < a->n_ports; p++) a->latched_mask |= (s->latched[p] != 0) << p;
    if (a->has_role) role_step(a, s, &e);
    tsk_events ev;
    tsk_step(&a->tasks, s->t_ns, &tm, &ref, &ev);
    events(a, s, &ev);
    if (a->transit_on) { /* the transit's plan is the pose reference */
      traj_ref tref;
      if (tr_ref(&a->tr, s->t_ns, &tref) == 0) ref.pose = tref;
    }
    for (int p = 0; p < a->n_ports; p++) {
      if (ref.port_mode[p] != a->port_mode[p]) {
        char detail[48];
        snprintf(detail, sizeof detail, "port %d: %s -> %s", p, port_mode_name(a->port_mode[p]),
                 port_mode_name(ref.port_mode[p]));
        sdd_event_pair(a->wr_event, s->tick, s->t_ns, "mode_change", a->id, p, 0, -1, detail);
        /* entering compliance: anchor J2/J3 at the joints of this tick */
        if (is_compliant(ref.port_mode[p]) && !is_compliant(a->port_mode[p])) ehs_ctrl_comp_reset(&a->cs_comp[p]);
        /* back to position control after compliance: no integrator left
         * over from the ehs task before the capture */
        if (ref.port_mode[p] == TSK_PORT_TRACK && is_compliant(a->port_mode[p]))
          for (int k = 0; k < 3; k++) ehs_ctrl_reset(&a->es[p][k]);
      }
      a->port_mode[p] = ref.port_mode[p];
      if (!a->me->free_drift) c.coil_i_A[p] = ref.coil_A[p];
    }
    /* Formation keeping (guid KEEP, the structure complete): the structure
     * is flown as one body -- its latched booms braked (a rigid structure:
     * no drive pushes through a latch, nothing for the thrusters to feed
     * forward), the thrusters on its centre of mass and orientation
     * (ctrl_keep_member_accel), each bus its attitude as it was then. */
    double keep_f_B[3];
    int keep = 0;
    if (a->has_role && a->go.mode == GD_KEEP) {
      double com[3], comd[3];
      int complete = 0;
      if (structure_state(a, s->tick, &e, com, comd, &complete) == 0 && complete) {
        if (!a->keep_on) {
          memcpy(a->keep_ref, com, sizeof a->keep_ref);
          for (int i = 0; i < 3; i++) a->keep_d[i] = e.r[i] - com[i];
          /* the attitude anchored at the same instant as the template: the
           * wheels and the thrusters then agree on where the structure is */
          memcpy(a->anchor_q, e.q, sizeof a->anchor_q);
          memcpy(ref.pose.q, e.q, sizeof ref.pose.q);
          char d[96];
          snprintf(d, sizeof d, "keeping the structure: centre of mass held at (%.3f, %.3f, %.3f) m", com[0], com[1],
                   com[2]);
          sdd_event(a->wr_event, s->tick, s->t_ns, "mode_change", a->id, d);
        }
        a->keep_on = keep = 1;
        double acc[3], f_L[3];
        ctrl_keep_member_accel(&a->kp, com, comd, a->keep_ref, e.r, e.v, a->keep_d, acc);
        for (int i = 0; i < 3; i++) f_L[i] = a->mass_kg * acc[i];
        att_rotate_inv(e.q, f_L, keep_f_B);
      }
    }
    /* control: each EHS port, then the bus, which also cancels the drives'
     * reactions on it (-tau2 a2, -tau3 a3, -F_x d at C), as commanded (the
     * world applies them saturated and with friction: the feedback takes
     * the rest) */
    double ff_f[3] = {0, 0, 0}, ff_t[3] = {0, 0, 0};
    for (int p = 0; p < a->n_ports && !a->me->free_drift; p++) {
      if (ref.port_mode[p] == TSK_PORT_BRAKED) continue; /* no task, or released: braked */
      if (keep && ref.port_mode[p] == TSK_PORT_HOLD) continue; /* the structure kept rigid */
      const int k = (int)ref.ctrl[p];
      const ehs_ctrl_meas jm = {s->ehs_q3_rad[p], s->ehs_q2_rad[p], s->ehs_y_m[p],
                                s->ehs_q3d_radps[p], s->ehs_q2d_radps[p], s->ehs_yd_mps[p]};
      ehs_ctrl_out jo;
      a->cs_comp[p].latched = ref.port_mode[p] == TSK_PORT_HOLD;
      const int jr = is_compliant(ref.port_mode[p])
                         ? ehs_ctrl_comp_step(&a->cs_comp[p], &a->cp_comp, &jm, a->dt_s, &jo)
                         : ehs_ctrl_step(&a->es[p][k], &a->ep[p][k], &ref.joint[p], &jm, a->dt_s, &jo);
      if (jr < 0) continue; /* a bad encoder sample: braked this tick */
      c.ehs_braked[p] = 0;
      c.ehs_f_y_N[p] = jo.f_y_N;
      c.ehs_tau2_Nm[p] = jo.tau2_Nm;
      c.ehs_tau3_Nm[p] = jo.tau3_Nm;
      double a3[3], a2[3], d[3];
      ehs_axes_B(p, jm.q3, jm.q2, a3, a2, d);
      const double f_x = ehs_fx_of_fy(&a->geom, jm.y, jo.f_y_N);
      double fd[3] = {f_x * d[0], f_x * d[1], f_x * d[2]}, m_f[3];
      vec_cross(a->arm_B[p], fd, m_f); /* the reaction -F_x d acts at C, not at the COM */
      for (int i = 0; i < 3; i++) {
        ff_t[i] += jo.tau2_Nm * a2[i] + jo.tau3_Nm * a3[i] + m_f[i];
        ff_f[i] += fd[i];
      }
    }
    double f_net[3] = {0, 0, 0};
    /* Latched (a port in hold): the latches, not the thrusters, remove
     * steady position errors -- with integral action the buses of a ring
     * pushed against each other through the latches at the integrators'
     * clamp (20 mN each) for as long as they held.  The P-D loops stay (an
     * unfinished chain still needs them against the CW tides). */
    int latched = 0;
    for (int p = 0; p < a->n_ports; p++) latched |= ref.port_mode[p] == TSK_PORT_HOLD;
    if (latched)
      for (int i = 0; i < 3; i++) pid_reset(&a->cs.pos[i]);
    /* Latched, the attitude too: a latch fixes the tips' relative attitude
     * and the boom is torsionally rigid, so two latched buses holding
     * slightly different references (the capture latches at the pose it
     * finds) fought through it -- the integrators ramping up until the
     * wheels saturated (0.5 N m s in ~150 s) and the ring tumbled.  So the
     * reference is re-anchored at the attitude of the moment a latch is
     * made (consistent with the structure as latched) and held without
     * integral action. */
    if (latched) {
      if (a->latched_mask != a->anchor_mask) {
        memcpy(a->anchor_q, e.q, sizeof a->anchor_q);
        a->anchor_mask = a->latched_mask;
      }
      memcpy(ref.pose.q, a->anchor_q, sizeof ref.pose.q);
      memset(ref.pose.w_B, 0, sizeof ref.pose.w_B);
      memset(ref.pose.dw_B, 0, sizeof ref.pose.dw_B);
      for (int i = 0; i < 3; i++) pid_reset(&a->cs.att[i]);
    } else {
      a->anchor_mask = 0;
    }
    if (!a->me->free_drift && !a->me->bus_passive) {
      ctrl_meas m;
      memcpy(m.r, e.r, sizeof m.r);
      memcpy(m.v, e.v, sizeof m.v);
      memcpy(m.q, e.q, sizeof m.q);
      memcpy(m.w_B, e.w_B, sizeof m.w_B);
      ctrl_out o;
      ctrl_step(&a->cs, &a->cp, &ref.pose, &m, a->dt_s, &o);
      if (keep) memcpy(o.force_B, keep_f_B, sizeof o.force_B);
      for (int i = 0; i < 3; i++) {
        c.force_B[i] = clamp(o.force_B[i] + ff_f[i], a->cp.thrust_max_N);
        c.torque_B[i] = clamp(o.torque_B[i] + ff_t[i], a->cp.torque_max_Nm);
        f_net[i] = c.force_B[i] - ff_f[i]; /* the feed-forward cancels the drives' reaction */
      }
    }
    a->cmd_hist[s->tick % 4].tick = s->tick;
    memcpy(a->cmd_hist[s->tick % 4].f_net_B, f_net, sizeof f_net);
    a->last_ref = ref;
    a->have_ref = 1;
  }
  c.tasks_done = a->has_role ? role_tasks_done(a) : (int32_t)a->tasks.n_done;

  swarm_AgentStatus st;
  memset(&st, 0, sizeof st);
  st.agent = a->id;
  st.tick = s->tick;
  st.t_ns = s->t_ns;
  status_mode(a, &ref, &st.mode, &st.task_index);
  st.tasks_done = c.tasks_done;
  st.latched_mask = a->latched_mask;
  if (a->has_role) {
    st.mode = a->go.mode;
    st.joined = gd_joined(&a->gs) != 0;
  }
  if (nav_ok) {
    /* the own-sensor estimate (nav.h): what partners can fuse as independent */
    memcpy(st.r_est_LVLH, e.r_own, sizeof st.r_est_LVLH);
    memcpy(st.v_est_LVLH, e.v_own, sizeof st.v_est_LVLH);
    memcpy(st.q_est_LVLH_B, e.q, sizeof st.q_est_LVLH_B);
    double dp[3] = {ref.pose.p[0] - e.r[0], ref.pose.p[1] - e.r[1], ref.pose.p[2] - e.r[2]};
    st.pos_error_m = vec_norm(dp);
    st.att_error_rad = att_error_angle(ref.pose.q, e.q);
    memcpy(st.P_diag, e.P_diag, sizeof st.P_diag);
    for (int p = 0; p < a->n_ports; p++) memcpy(st.tip_est_LVLH[p], e.tip_L[p], sizeof st.tip_est_LVLH[p]);
  }
  st.nav_tier = a->estimated ? (nav_ok ? e.tier_code : 1 + (int32_t)a->ns.tier) : NAV_TIER_CODE_TRUTH;
  /* the status first: the world relays it in the Link before the next
   * Sensors, and waits for both */
  dds_write(a->wr_status, &st);
  dds_write(a->wr_cmd, &c);
}

static int plan_uses(const agent *a, int port, ehs_ctrl_kind k) {
  for (size_t i = 0; i < a->tasks.n; i++)
    if (a->tasks.task[i].kind == TSK_EHS && a->tasks.task[i].port == port && a->tasks.task[i].ctrl == k)
      return 1;
  return 0;
}

static int setup_control(agent *a) {
  const scn_scenario *s = &a->scn;
  double mass, com[3], I[3][3];
  veh_mass_properties(&s->vehicle, a->me->ehs_ports, &mass, com, I); /* folded */
  a->dt_s = 1.0 / s->control_hz;
  a->mass_kg = mass;
  /* navigation (file comment) */
  a->estimated = s->navigation == SCN_NAV_ESTIMATED;
  /* the reference orbit's mean motion (0 for orbit none), as the world's */
  orbit_params op;
  if (orbit_params_init(&op, s->orbit == SCN_ORBIT_CW ? ORBIT_CW : ORBIT_NONE, s->altitude_km) != ORBIT_OK)
    return -1;
  const double n_radps = op.n_radps;
  nav_params_default(&a->np, a->estimated ? NAV_ESTIMATED : NAV_TRUTH, n_radps, a->dt_s);
  if (a->estimated) {
    /* the honest prior: the scenario's initial pose, trusted only to the
     * filter's initial sigmas (nav.h "init") */
    a->np.prior.valid = 1;
    memcpy(a->np.prior.r, a->me->pose, sizeof a->np.prior.r);
    memcpy(a->np.prior.v, a->me->velocity, sizeof a->np.prior.v);
    att_quat_from_euler(a->me->pose + 3, a->np.prior.q);
    a->np.prior.t_ns = 0;
  }
  if (nav_init(&a->ns, &a->np) < 0) return -1;
  /* formation role: the transit planner and the keeping law */
  a->approach_task = -1;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) a->port_task[p] = -1;
  ctrl_keep_default_params(&a->kp, n_radps);
  if (a->has_role) {
    /* half the per-axis thrust: the body axes are not LVLH's, and the
     * feedback needs the rest */
    tr_default_params(&a->trp, n_radps, 0.5 * s->vehicle.thrust_max_N / mass);
    if (tr_init(&a->tr, &a->trp) < 0) return -1;
    a->tr_ready = 1;
  }
  a->last_nav_err = 0;
  for (int k = 0; k < 4; k++) a->cmd_hist[k].tick = -1;
  ctrl_default_params(&a->cp, mass, I, s->vehicle.thrust_max_N, s->vehicle.torque_max_Nm,
                      (double)s->control_hz);
  a->cp.n_radps = n_radps; /* the attitude reference turns with LVLH */
  ctrl_reset(&a->cs);
  /* EHS joint controllers: one per port and J1 kind; the MPC's workspace
   * only where the plan asks for it. */
  a->n_ports = a->me->ehs_ports;
  for (int p = 0; p < a->n_ports; p++) {
    double C[3];
    veh_ehs_box_centre(&s->vehicle, p, C);
    for (int i = 0; i < 3; i++) {
      a->arm_B[p][i] = C[i] - com[i];
      a->box_C_B[p][i] = C[i];
    }
  }
  for (int p = 0; p < a->n_ports; p++)
    for (int k = 0; k < 3; k++) {
      ehs_ctrl_default_params(&a->ep[p][k], &a->geom, (ehs_ctrl_kind)k, s->vehicle.j1_force_limit_N,
                              s->vehicle.joint_torque_limit_Nm, (double)s->control_hz);
      if (k == EHS_CTRL_MPC && !plan_uses(a, p, EHS_CTRL_MPC)) a->ep[p][k].kind = EHS_CTRL_GAIN_SCHEDULED;
      if (ehs_ctrl_init(&a->es[p][k], &a->ep[p][k]) < 0) return -1;
    }
  ehs_ctrl_comp_default_params(&a->cp_comp, &a->geom, s->vehicle.j1_force_limit_N,
                               s->vehicle.joint_torque_limit_Nm, (double)s->control_hz);
  for (int p = 0; p < a->n_ports; p++) {
    if (ehs_ctrl_comp_init(&a->cs_comp[p], &a->cp_comp) < 0) return -1;
    a->port_mode[p] = TSK_PORT_BRAKED;
  }
  return 0;
}

/* Estimated navigation or a formation role: the partner table and the
 * Link reader (the partners' statuses, relayed by the world).  Link is
 * transient-local: a reader matched late still gets the newest.  0, or -1. */
static int setup_status_link(agent *a) {
  if (!a->estimated && !a->has_role) return 0;
  a->n_partners = a->scn.n_agents - 1;
  a->partners = calloc(a->n_partners ? a->n_partners : 1, sizeof *a->partners);
  a->nav_partners = calloc(a->n_partners ? a->n_partners : 1, sizeof *a->nav_partners);
  if (a->partners == NULL || a->nav_partners == NULL) return -1;
  size_t j = 0;
  for (size_t i = 0; i < a->scn.n_agents; i++) {
    const scn_agent *o = &a->scn.agents[i];
    if (o->id == a->id) continue;
    partner_track *pt = &a->partners[j++];
    pt->id = o->id;
    pt->n_ports = o->ehs_ports;
    double com[3], I[3][3];
    veh_mass_properties(&a->scn.vehicle, o->ehs_ports, &pt->mass_kg, com, I);
    pt->alive = 1;
    for (int k = 0; k < STATUS_RING; k++) pt->ring[k].tick = -1;
  }
  a->link_tick = -1;
  a->rd_link = sdd_reader(&a->dds, SDD_LINK);
  if (a->rd_link < 0) return -1;
  a->ws_link = dds_create_waitset(a->dds.participant);
  a->rc_link = dds_create_readcondition(a->rd_link, DDS_ANY_STATE);
  dds_waitset_attach(a->ws_link, a->rc_link, a->rc_link);
  return 0;
}

/* Answer every Sensors sample until the world ends the run. */
static int loop(agent *a) {
  dds_entity_t rc = dds_create_readcondition(a->rd_sens, DDS_ANY_STATE);
  dds_waitset_attach(a->ws, rc, rc);
  int64_t last = -1;
  int ret = 0;
  while (!sdd_stop) {
    if (last < 0) {
      /* Announce until the first sample: Command is volatile, so a hello
       * written before the world's reader matched would be lost.  The world
       * counts agents by the id in this command. */
      swarm_Command hello;
      memset(&hello, 0, sizeof hello);
      hello.agent = a->id;
      hello.tick = -1;
      /* and an AgentStatus of tick -1: the world relaying the Link starts
       * only once it has one from every agent (then no status is lost to
       * discovery) */
      swarm_AgentStatus st;
      memset(&st, 0, sizeof st);
      st.agent = a->id;
      st.tick = -1;
      st.task_index = -1;
      st.q_est_LVLH_B[0] = 1.0;
      dds_write(a->wr_status, &st);
      dds_write(a->wr_cmd, &hello);
    }
    dds_waitset_wait(a->ws, NULL, 0, last < 0 ? DDS_MSECS(250) : DDS_MSECS(200));
    void *buf[4] = {NULL};
    dds_sample_info_t si[4];
    int n = dds_take(a->rd_sens, buf, si, 4, 4);
    int ended = 0;
    for (int i = 0; i < n; i++) {
      const swarm_Sensors *s = buf[i];
      if (!si[i].valid_data) {
        if (si[i].instance_state != DDS_IST_ALIVE) ended = 1; /* the world is gone */
        continue;
      }
      if (s->run_state != 0) {
        ended = 1;
        continue;
      }
      if (s->tick <= last) continue;
      last = s->tick;
      tick(a, s);
    }
    if (n > 0) dds_return_loan(a->rd_sens, buf, n);
    if (ended) break;
  }
  dds_waitset_detach(a->ws, rc);
  dds_delete(rc);
  return ret;
}

int main(int argc, char **argv) {
  agent a;
  memset(&a, 0, sizeof a);
  uint32_t domain = 0;
  const char *tag = "";
  for (int i = 1; i < argc; i++) {
    char *end;
    if (!strcmp(argv[i], "--help")) {
      usage(stdout);
      return EXIT_OK;
    } else if (!strcmp(argv[i], "--id") && i + 1 < argc) {
      errno = 0;
      long v = strtol(argv[++i], &end, 10);
      if (*end || errno || v <= 0 || v > INT32_MAX) {
        fprintf(stderr, "swarmdock-agent: --id: expected a positive integer, got '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
      a.id = (int32_t)v;
    } else if (!strcmp(argv[i], "--domain") && i + 1 < argc) {
      errno = 0;
      unsigned long d = strtoul(argv[++i], &end, 10);
      if (*end || errno || d > 232) {
        fprintf(stderr, "swarmdock-agent: --domain: expected an integer 0..232, got '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
      domain = (uint32_t)d;
    } else if (!strcmp(argv[i], "--tag") && i + 1 < argc) {
      tag = argv[++i];
    } else {
      fprintf(stderr, "swarmdock-agent: %s: unknown or incomplete option (see --help)\n", argv[i]);
      return EXIT_USAGE;
    }
  }
  if (a.id == 0) {
    fprintf(stderr, "swarmdock-agent: --id: required (see --help)\n");
    return EXIT_USAGE;
  }

  char why[256];
  if (sdd_open(&a.dds, domain, tag, why, sizeof why) < 0) {
    fprintf(stderr, "swarmdock-agent %d: %s\n", a.id, why);
    return EXIT_FAILED;
  }
  a.ws = dds_create_waitset(a.dds.participant);
  sdd_catch_stop();
  dds_set_topic_filter_and_arg(a.dds.topic[SDD_PLAN], mine_plan, &a.id);
  a.rd_scn = sdd_reader(&a.dds, SDD_SCENARIO);
  a.rd_plan = sdd_reader(&a.dds, SDD_PLAN);
  a.rd_sens = sdd_sensors_reader(&a.dds, a.id);
  a.wr_event = sdd_writer(&a.dds, SDD_EVENT);

  int code = EXIT_FAILED;
  const double startup = 60.0;
  if (take_one(&a, a.rd_scn, startup, use_scenario) == 0 &&
      take_one(&a, a.rd_plan, a.scn.timeouts.startup_s, use_plan) == 0 && setup_control(&a) == 0) {
    /* Writers with a liveliness lease: created once the lease is known. */
    a.dds.liveliness_s = a.scn.timeouts.liveliness_s;
    a.wr_status = sdd_writer(&a.dds, SDD_AGENT_STATUS);
    a.wr_cmd = sdd_writer(&a.dds, SDD_COMMAND);
    if (setup_status_link(&a) == 0)
      code = loop(&a) == 0 ? EXIT_OK : EXIT_FAILED;
    else if (sdd_stop)
      code = EXIT_OK;
    dds_wait_for_acks(a.wr_event, DDS_SECS(5));
  } else if (!sdd_stop) {
    fprintf(stderr, "swarmdock-agent %d: no usable Scenario/Plan\n", a.id);
  } else {
    code = EXIT_OK;
  }
  for (int p = 0; p < a.n_ports; p++)
    for (int k = 0; k < 3; k++) ehs_ctrl_fini(&a.es[p][k]);
  nav_fini(&a.ns);
  if (a.tr_ready) tr_fini(&a.tr);
  free(a.partners);
  free(a.nav_partners);
  tsk_fini(&a.tasks);
  scn_free(&a.scn);
  sdd_close(&a.dds);
  return code;
}
