/* swarmdock-world — owns truth: steps the multibody system and runs the
 * lockstep tick protocol of DESIGN.md section 2.
 *
 *   parse the command line -> open DDS -> receive the Scenario -> build the
 *   bodies -> wait for the recorder and for every agent -> tick loop ->
 *   announce the end -> wait for acknowledgements -> close.
 *
 * Tick k (lockstep, latency L = command_latency_ticks):
 *   publish Link(k - 1) (k > 0: every live agent's AgentStatus of k - 1,
 *   the inter-satellite link relayed; only when the scenario's agents read
 *   it, link_needed), then Sensors(k) of every agent;
 *   L = 0: collect Command(k) and AgentStatus(k) from every live agent,
 *          step tick k with the commands;
 *   L = 1: step tick k with Command(k - 1) (safe at k = 0) while the agents
 *          compute Command(k), then collect Command(k) and AgentStatus(k);
 *   publish Truth(k + 1).
 * Sensors(k + 1) is published only once Command(k) is in, so no agent can
 * miss a tick (Sensors is keep-last 1) and no command is overwritten before
 * it is applied.  Commands are applied in agent-id order.
 * An agent is lost when its liveliness lapses or it misses the tick
 * timeout; it rejoins at the first tick for which its command is on time.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "act.h"
#include "dock.h"
#include "magnet.h"
#include "orbit.h"
#include "sensors.h"
#include "att.h"
#include "ehs_act.h"
#include "ehs_geom.h"
#include "phys.h"
#include "scenario.h"
#include "sd_dds.h"

#define EXIT_OK 0
#define EXIT_USAGE 2
#define EXIT_FAILED 3

typedef enum slot_state { SLOT_WAITING = 0, SLOT_LIVE, SLOT_LOST } slot_state;

/* Everything the world knows about one agent. */
typedef struct slot {
  int32_t id;
  slot_state state;
  int ever_lost;
  int64_t cmd_tick;        /* tick of the newest command received, -2 none */
  act_cmd cmd;             /* that command */
  int32_t tasks_done;      /* as reported with it */
  size_t n_tasks;          /* tasks of this agent in the scenario */
  double heard_s;          /* wall time of its newest command */
  dds_instance_handle_t pub; /* writer of its newest command */
  dds_instance_handle_t lost_pub; /* writer, and newest tick, when it was lost: */
  int64_t lost_tick;       /* it rejoins only with a newer writer or tick */
  act_params ap;
  act_state as;
  act_out last_out;        /* actuators over the last physics step */
  act_cmd applied;         /* command in force this tick (safe when lost) */
  dds_entity_t wr_sens;    /* Sensors writer in this agent's partition */
  double thrust_arm_B[3];  /* [m] from the bus body's COM to the thrusters' line of
                              action: the COM of bus + folded EHS (the design point) */
  int n_ehs;               /* EHS ports 0 .. n_ehs-1 */
  ehs_act_cmd ehs_cmd[VEH_MAX_EHS_PORTS];     /* newest request per port */
  ehs_act_cmd ehs_applied[VEH_MAX_EHS_PORTS]; /* in force this tick (braked when safe) */
  ehs_act_state ehs_as[VEH_MAX_EHS_PORTS];
  ehs_act_out ehs_out[VEH_MAX_EHS_PORTS];     /* over the last physics step */
  /* end effectors (magnet.h, dock.h) */
  double coil_cmd_A[VEH_MAX_EHS_PORTS];       /* newest request per port */
  double coil_applied_A[VEH_MAX_EHS_PORTS];   /* in force this tick (0 when safe) */
  mag_coil_state coil[VEH_MAX_EHS_PORTS];
  mag_coil_out coil_out[VEH_MAX_EHS_PORTS];
  double mag_F_W[VEH_MAX_EHS_PORTS][3];       /* [N] magnetic force on the tip, last step */
  int latch_id[VEH_MAX_EHS_PORTS];            /* phys latch, -1 none */
  int32_t latch_peer[VEH_MAX_EHS_PORTS];      /* agent id, 0 none */
  int latch_peer_port[VEH_MAX_EHS_PORTS];
  double latch_load_N[VEH_MAX_EHS_PORTS], latch_max_N[VEH_MAX_EHS_PORTS];
  double latch_slip_s[VEH_MAX_EHS_PORTS];     /* [s] time at the holding limit (dock.h) */
  double latch_impulse_Ns[VEH_MAX_EHS_PORTS]; /* [N s] sum of |load| dt this tick */
  int32_t collisions;      /* contacts with other cubesats that were not captures */
  sens_state sens;         /* this agent's sensors (seeded by scenario seed and id) */
  swarm_AgentStatus status; /* its newest AgentStatus (relayed in Link) */
  int64_t status_tick;     /* its tick, -2 none */
} slot;

typedef struct world {
  scn_scenario scn;
  char *scn_text;
  sdd_ctx dds;
  dds_entity_t rd_cmd, rd_scn, wr_truth, wr_event;
  int link_on;                     /* the agents read the Link: estimated navigation or
                                      a formation role in the scenario (link_needed) */
  dds_entity_t rd_status, wr_link; /* the inter-satellite link: AgentStatus in, Link out */
  swarm_AgentStatus *link_buf;     /* n entries: the Link sample's sequence */
  dds_entity_t ws;
  phys_world *phys;
  orbit_params orbit;   /* the scenario's reference orbit (orbit.h) */
  slot *slots;
  size_t n;
  ehs_geom geom;
  ehs_act_params ehs_ap;   /* same drives on every port */
  int64_t tick;
  int steps_per_tick;
  double loop_wall_s, physics_wall_s;
  /* where the stepping loop's wall time went [s] (the log's last line):
   * physics_wall_s split into the actuators and EHS drives, the magnets,
   * phys_step and after_step; the rest of the loop into Sensors (sampling
   * and writes), waiting for and taking Commands, and Truth */
  double wall_act_s, wall_mag_s, wall_phys_s, wall_after_s;
  double wall_sensors_s, wall_collect_s, wall_truth_s;
  int realtime;
  /* magnets, latches and contacts (magnet.h, dock.h) */
  mag_params mp;
  mag_coil_params cp;
  dock_params dp;
  sens_params sp;
  mag_grid grid;
  void *grid_mem;
  mag_tip *tips;           /* every port of every cubesat, slot order then port */
  size_t *tip_slot;        /* its slot */
  int *tip_port;
  mag_wrench *tip_wr;
  int n_tips;
  uint64_t *touching, *touching_next; /* contact keys of the last step (collision events once) */
  size_t n_touching, n_touching_next, max_touching;
  sens_target *targets;    /* every bus and tip, LVLH, for the cameras */
  int n_targets;
  int64_t sens_tick;       /* tick of the last sensor sample, -1 none */
} world;

#define WAIT_SLICE DDS_MSECS(100) /* so sdd_stop is seen promptly */


/* Sim time of a tick, exact for any control_hz (tick * 1e9 fits int64 for
 * any duration the scenario allows). */
static int64_t t_ns_of(const world *w, int64_t tick) {
  return tick * 1000000000LL / (int64_t)w->scn.control_hz;
}

static void event(world *w, const char *kind, int32_t agent, const char *fmt, ...)
  __attribute__((format(printf, 4, 5)));
static void event(world *w, const char *kind, int32_t agent, const char *fmt, ...) {
  char detail[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(detail, sizeof detail, fmt, ap);
  va_end(ap);
  sdd_event(w->wr_event, w->tick, t_ns_of(w, w->tick), kind, agent, detail);
}

static void lose(world *w, slot *sl, const char *why) {
  sl->state = SLOT_LOST;
  sl->ever_lost = 1;
  sl->lost_pub = sl->pub;
  sl->lost_tick = sl->cmd_tick;
  event(w, "agent_lost", sl->id, "%s", why);
}

/* A lost agent may come back: a restarted one (another writer), or one that
 * was only late (a newer tick from the same writer). */
static int may_rejoin(const slot *sl) {
  return sl->state == SLOT_LOST && (sl->pub != sl->lost_pub || sl->cmd_tick > sl->lost_tick);
}

static slot *slot_of(world *w, int32_t id) {
  size_t i = scn_agent_index(&w->scn, id);
  return i < w->n ? &w->slots[i] : NULL;
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock-world [--domain D] [--tag T] [--realtime] [--help]\n"
          "  Owns truth: waits for the Scenario on DDS domain D (default 0, discovery\n"
          "  tag T), steps the multibody world in lockstep with the agents (or paced\n"
          "  to the wall clock with --realtime) and publishes Sensors, Truth and Event.\n"
          "  Exit: 0 run ended, 2 bad command line, 3 failure (DDS, startup timeout).\n");
}

/* ---- set-up ------------------------------------------------------------ */

static int receive_scenario(world *w, double timeout_s) {
  dds_entity_t rc = dds_create_readcondition(w->rd_scn, DDS_ANY_STATE);
  dds_waitset_attach(w->ws, rc, rc);
  double t0 = sdd_now_s();
  int ret = -1;
  while (!sdd_stop && sdd_now_s() - t0 < timeout_s) {
    dds_waitset_wait(w->ws, NULL, 0, DDS_MSECS(200));
    void *buf[1] = {NULL};
    dds_sample_info_t si;
    if (dds_take(w->rd_scn, buf, &si, 1, 1) > 0) {
      const swarm_Scenario *m = buf[0];
      if (si.valid_data && m->version == swarm_SCHEMA_VERSION) {
        char err[SCN_ERR_LEN];
        w->scn_text = strdup(m->yaml);
        if (scn_parse(&w->scn, m->yaml, strlen(m->yaml), "Scenario", err) != SCN_OK) {
          fprintf(stderr, "swarmdock-world: %s\n", err);
          ret = -2;
        } else {
          ret = 0;
        }
      } else if (si.valid_data) {
        fprintf(stderr, "swarmdock-world: Scenario schema %d, this build speaks %d\n", m->version,
                swarm_SCHEMA_VERSION);
        ret = -2;
      }
      dds_return_loan(w->rd_scn, buf, 1);
      if (ret != -1) break;
    }
  }
  dds_waitset_detach(w->ws, rc);
  dds_delete(rc);
  if (ret == -1) fprintf(stderr, "swarmdock-world: no Scenario within %.0f s\n", timeout_s);
  return ret;
}

/* One port's links from the geometry (ehs_geom.h has the conventions). */
static void ehs_spec_of_port(const world *w, int port, phys_ehs_spec *e) {
  memset(e, 0, sizeof *e);
  veh_ehs_box_centre(&w->scn.vehicle, port, e->C_B);
  ehs_mount_axes(port, e->R_BM);
  e->m_housing = w->geom.m_housing;
  e->m_head = w->geom.m_head;
  e->m_links = w->geom.m_links;
  e->m_tip = w->geom.m_tip;
  e->x_folded = ehs_x_folded(&w->geom);
  e->x_max = ehs_reach(&w->geom);
  e->L_E = w->geom.L_E;
  e->segments = EHS_SEGMENTS;
  e->q3_min = -EHS_J3_LIMIT_DEG * M_PI / 180.0;
  e->q3_max = EHS_J3_LIMIT_DEG * M_PI / 180.0;
  e->q2_min = -EHS_J2_LIMIT_DEG * M_PI / 180.0;
  e->q2_max = EHS_J2_LIMIT_DEG * M_PI / 180.0;
  e->x = e->x_folded;
}

/* The end effectors of every cubesat as magnets, and the neighbour grid. */
static int build_magnets(world *w) {
  int n = 0;
  for (size_t i = 0; i < w->n; i++) n += w->slots[i].n_ehs;
  w->n_tips = n;
  /* every pair of foreign tips may be within the cutoff when the swarm is
   * packed (a thruster-only ring at contact: 276 pairs of 24 tips); up to
   * 256 tips all pairs, beyond that 64 per tip (the grid reports ENOSPC) */
  const int cap = n > 0 ? n : 1, max_pairs = cap <= 256 ? cap * (cap - 1) / 2 + 1 : 64 * cap;
  w->tips = calloc((size_t)cap, sizeof *w->tips);
  w->tip_slot = calloc((size_t)cap, sizeof *w->tip_slot);
  w->tip_port = calloc((size_t)cap, sizeof *w->tip_port);
  w->tip_wr = calloc((size_t)cap, sizeof *w->tip_wr);
  w->max_touching = 64 + 16 * w->n;
  w->touching = calloc(w->max_touching, sizeof *w->touching);
  w->touching_next = calloc(w->max_touching, sizeof *w->touching_next);
  w->targets = calloc(w->n * (1 + VEH_MAX_EHS_PORTS) + 1, sizeof *w->targets);
  w->sens_tick = -1;
  const size_t bytes = mag_grid_bytes(cap, max_pairs);
  w->grid_mem = malloc(bytes);
  if (!w->tips || !w->tip_slot || !w->tip_port || !w->tip_wr || !w->touching ||
      !w->touching_next || !w->grid_mem || !w->targets) {
    fprintf(stderr, "swarmdock-world: out of memory\n");
    return -1;
  }
  int r = mag_grid_init(&w->grid, w->grid_mem, bytes, cap, max_pairs, &w->mp);
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: magnets: %s\n", mag_strerror(r));
    return -1;
  }
  int k = 0;
  for (size_t i = 0; i < w->n; i++)
    for (int p = 0; p < w->slots[i].n_ehs; p++, k++) {
      w->tip_slot[k] = i;
      w->tip_port[k] = p;
      w->tips[k].owner = w->slots[i].id;
    }
  return 0;
}

static int build_bodies(world *w) {
  const scn_scenario *s = &w->scn;
  w->steps_per_tick = (int)(s->physics_hz / s->control_hz);
  ehs_geom_for_mass(&w->geom, s->vehicle.ehs_mass_kg);
  mag_default_params(&w->mp);
  mag_coil_default(&w->cp);
  dock_default_params(&w->dp);
  sens_default_params(&w->sp);
  for (size_t k = 0; k < s->n_sensor_keys; k++) /* checked at load */
    sens_param_set(&w->sp, s->sensor_keys[k].name, s->sensor_keys[k].value);
  ehs_act_default_params(&w->ehs_ap, s->vehicle.j1_force_limit_N, s->vehicle.joint_torque_limit_Nm,
                         1.0 / s->physics_hz);
  w->ehs_ap.geom = w->geom;
  int r = orbit_params_init(&w->orbit, s->orbit == SCN_ORBIT_CW ? ORBIT_CW : ORBIT_NONE,
                            s->altitude_km);
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: orbit: %s\n", orbit_strerror(r));
    return -1;
  }
  r = phys_create(&w->phys, 1.0 / s->physics_hz, 10);
  if (r >= 0) r = phys_set_orbit(w->phys, &w->orbit);
  if (r >= 0) r = phys_set_contacts(w->phys, 1);
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: physics: %s\n", phys_strerror(r));
    return -1;
  }
  w->slots = calloc(s->n_agents, sizeof *w->slots);
  w->link_buf = calloc(s->n_agents ? s->n_agents : 1, sizeof *w->link_buf);
  if (!w->slots || !w->link_buf) return -1;
  /* w->n counts the bodies built, so a failure part-way leaves only those */
  for (size_t i = 0; i < s->n_agents; i++) {
    const scn_agent *a = &s->agents[i];
    slot *sl = &w->slots[i];
    sl->id = a->id;
    sl->cmd_tick = -2;
    sl->status_tick = -2;
    sl->n_tasks = scn_count_tasks(s, a->id);
    phys_body_spec b;
    memset(&b, 0, sizeof b);
    /* The bus alone: its EHS are links of the multibody.  The thrusters
     * act through the COM of the folded vehicle. */
    double m_fold, com_fold[3], I_fold[3][3];
    veh_mass_properties(&s->vehicle, a->ehs_ports, &m_fold, com_fold, I_fold);
    veh_mass_properties(&s->vehicle, 0, &b.mass_kg, b.com_B, b.I_B);
    for (int k = 0; k < 3; k++) sl->thrust_arm_B[k] = com_fold[k] - b.com_B[k];
    b.n_ehs = a->ehs_ports;
    for (int p = 0; p < a->ehs_ports; p++) ehs_spec_of_port(w, p, &b.ehs[p]);
    sl->n_ehs = a->ehs_ports;
    for (int k = 0; k < 3; k++) {
      b.half_extents_B[k] = 0.5 * s->vehicle.bus_size_m[k];
      b.r[k] = a->pose[k]; /* at t = 0 the simulation frame is LVLH */
      b.w_B[k] = a->angular_velocity[k];
    }
    orbit_v_I_from_L(&w->orbit, 0.0, a->pose, a->velocity, b.v); /* + w x r */
    att_quat_from_euler(&a->pose[3], b.q);
    r = phys_add_body(w->phys, &b);
    if (r < 0) {
      fprintf(stderr, "swarmdock-world: agent %d: %s\n", a->id, phys_strerror(r));
      return -1;
    }
    sl->ap.mass_kg = b.mass_kg + a->ehs_ports * ehs_mass(&w->geom);
    sl->ap.thrust_max_N = s->vehicle.thrust_max_N;
    sl->ap.torque_max_Nm = s->vehicle.torque_max_Nm;
    sl->ap.wheel_capacity_Nms = s->vehicle.wheel_capacity_Nms;
    sl->ap.isp_s = s->vehicle.isp_s;
    act_reset(&sl->as);
    for (int p = 0; p < sl->n_ehs; p++) {
      ehs_act_reset(&sl->ehs_as[p]);
      sl->ehs_cmd[p].braked = 1;
    }
    for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
      mag_coil_init(&sl->coil[p], &w->cp, 0);
      sl->latch_id[p] = -1;
      sl->latch_peer_port[p] = -1;
    }
    r = sens_init(&sl->sens, &w->sp, s->seed, a->id);
    if (r < 0) {
      fprintf(stderr, "swarmdock-world: agent %d: sensors: %s\n", a->id, sens_strerror(r));
      return -1;
    }
    sl->wr_sens = sdd_sensors_writer(&w->dds, a->id);
    if (sl->wr_sens < 0) {
      fprintf(stderr, "swarmdock-world: agent %d: Sensors writer: %s\n", a->id,
              dds_strretcode(sl->wr_sens));
      return -1;
    }
    w->n = i + 1;
  }
  return build_magnets(w);
}

/* ---- commands ---------------------------------------------------------- */

/* Take every pending Command sample: store the newest per agent, notice
 * deaths (NOT_ALIVE instance) and strangers. */
static void take_commands(world *w) {
  enum { MAXS = 64 };
  void *buf[MAXS] = {NULL};
  dds_sample_info_t si[MAXS];
  int n;
  while ((n = dds_take(w->rd_cmd, buf, si, MAXS, MAXS)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_Command *c = buf[i];
      slot *sl = slot_of(w, c->agent);
      if (sl == NULL) {
        if (si[i].valid_data) event(w, "command_rejected", c->agent, "unknown agent id %d", c->agent);
        continue;
      }
      if (!si[i].valid_data) {
        if (si[i].instance_state != DDS_IST_ALIVE && sl->state == SLOT_LIVE) lose(w, sl, "liveliness lost");
        continue;
      }
      if (c->tick < sl->cmd_tick && c->tick != -1 && si[i].publication_handle == sl->pub)
        continue; /* stale duplicate */
      sl->cmd_tick = c->tick;
      sl->pub = si[i].publication_handle;
      sl->heard_s = sdd_now_s();
      for (int k = 0; k < 3; k++) {
        sl->cmd.force_B[k] = c->force_B[k];
        sl->cmd.torque_B[k] = c->torque_B[k];
      }
      sl->tasks_done = c->tasks_done;
      for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
        sl->ehs_cmd[p].braked = c->ehs_braked[p] != 0;
        sl->ehs_cmd[p].f_y_N = c->ehs_f_y_N[p];
        sl->ehs_cmd[p].tau2_Nm = c->ehs_tau2_Nm[p];
        sl->ehs_cmd[p].tau3_Nm = c->ehs_tau3_Nm[p];
        sl->coil_cmd_A[p] = c->coil_i_A[p];
      }
    }
    dds_return_loan(w->rd_cmd, buf, n);
  }
}

/* Agents read their partners' statuses (agents/main.c) when they navigate
 * on their sensors or fly a formation role (a slot task): only then does
 * the world relay them, and wait for them. */
static int link_needed(const scn_scenario *s) {
  if (s->navigation == SCN_NAV_ESTIMATED) return 1;
  for (size_t i = 0; i < s->n_tasks; i++)
    if (s->tasks[i].kind == SCN_TASK_SLOT) return 1;
  return 0;
}

/* Take every pending AgentStatus: the newest per agent (for Link). */
static void take_statuses(world *w) {
  if (!w->link_on) return;
  enum { MAXS = 64 };
  void *buf[MAXS] = {NULL};
  dds_sample_info_t si[MAXS];
  int n;
  while ((n = dds_take(w->rd_status, buf, si, MAXS, MAXS)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_AgentStatus *m = buf[i];
      slot *sl = slot_of(w, m->agent);
      if (sl == NULL || !si[i].valid_data || m->tick < -1) continue; /* -1: the hello */
      if (m->tick <= sl->status_tick) continue; /* not newer (a restarted agent goes on) */
      sl->status = *m;
      sl->status_tick = m->tick;
    }
    dds_return_loan(w->rd_status, buf, n);
  }
}

/* Link of tick k (before Sensors of k + 1): every live agent's status of
 * tick k, in agent-id order (idl/swarm.idl); in realtime mode each one's
 * newest instead (the agents' ticks lag as they may). */
static void publish_link(world *w, int64_t k) {
  if (!w->link_on) return;
  take_statuses(w);
  swarm_Link m;
  memset(&m, 0, sizeof m);
  m.tick = k;
  m.t_ns = t_ns_of(w, k);
  uint32_t n = 0;
  for (size_t i = 0; i < w->n; i++) {
    const slot *sl = &w->slots[i];
    if (sl->state == SLOT_LIVE && (sl->status_tick == k || (w->realtime && sl->status_tick >= 0)))
      w->link_buf[n++] = sl->status;
  }
  m.status._buffer = w->link_buf;
  m.status._length = n;
  m.status._maximum = n;
  m.status._release = false;
  dds_write(w->wr_link, &m);
}

/* A lost agent whose command for tick `need` is here rejoins now; it is
 * never waited for before that. */
static void promote_rejoined(world *w, int64_t need) {
  for (size_t i = 0; i < w->n; i++) {
    slot *sl = &w->slots[i];
    if (may_rejoin(sl) && sl->cmd_tick == need) {
      sl->state = SLOT_LIVE;
      event(w, "agent_rejoined", sl->id, "command for tick %" PRId64, need);
    }
  }
}

/* Every live agent's command for `need` is here, and its status (which it
 * writes before the command: the Link waits for it as long as for the
 * command, no longer). */
static int all_have(const world *w, int64_t need) {
  for (size_t i = 0; i < w->n; i++) {
    const slot *sl = &w->slots[i];
    if (sl->state == SLOT_LIVE && (sl->cmd_tick < need || (w->link_on && sl->status_tick < need))) return 0;
  }
  return 1;
}

/* Lockstep: block until every live agent has its command for tick `need`
 * (or is declared lost). Returns -1 when interrupted. */
static int collect_lockstep(world *w, int64_t need, double tick_timeout_s) {
  double t0 = sdd_now_s();
  for (;;) {
    take_commands(w);
    take_statuses(w);
    promote_rejoined(w, need);
    if (all_have(w, need)) return 0;
    if (sdd_stop) return -1;
    double waited = sdd_now_s() - t0;
    if (waited >= tick_timeout_s) {
      for (size_t i = 0; i < w->n; i++) {
        slot *sl = &w->slots[i];
        if (sl->state == SLOT_LIVE && sl->cmd_tick < need) {
          char why[96];
          snprintf(why, sizeof why, "tick timeout: no command for tick %" PRId64 " in %.1f s", need,
                   tick_timeout_s);
          lose(w, sl, why);
        } else if (sl->state == SLOT_LIVE && w->link_on && sl->status_tick < need) {
          /* its partners would miss it from the Link: as good as silent */
          char why[96];
          snprintf(why, sizeof why, "tick timeout: no AgentStatus for tick %" PRId64 " in %.1f s", need,
                   tick_timeout_s);
          lose(w, sl, why);
        }
      }
      return 0;
    }
    dds_duration_t left = (dds_duration_t)((tick_timeout_s - waited) * 1e9) + 1;
    dds_waitset_wait(w->ws, NULL, 0, left < WAIT_SLICE ? left : WAIT_SLICE);
  }
}

/* Realtime: wait until the wall clock reaches `deadline`, keeping the newest
 * commands; silence longer than the tick timeout loses an agent, and a lost
 * agent heard again rejoins. */
static int collect_realtime(world *w, double deadline, double tick_timeout_s) {
  for (;;) {
    take_commands(w);
    take_statuses(w); /* (else their read condition keeps the wait from waiting) */
    double t = sdd_now_s();
    for (size_t i = 0; i < w->n; i++) {
      slot *sl = &w->slots[i];
      int silent = t - sl->heard_s > tick_timeout_s;
      if (may_rejoin(sl) && !silent && sl->cmd_tick >= 0) {
        sl->state = SLOT_LIVE;
        event(w, "agent_rejoined", sl->id, "command for tick %" PRId64, sl->cmd_tick);
      } else if (sl->state == SLOT_LIVE && silent) {
        char why[64];
        snprintf(why, sizeof why, "tick timeout: silent for %.1f s", tick_timeout_s);
        lose(w, sl, why);
      }
    }
    if (sdd_stop) return -1;
    if (t >= deadline) return 0;
    dds_duration_t left = (dds_duration_t)((deadline - t) * 1e9) + 1;
    dds_waitset_wait(w->ws, NULL, 0, left < WAIT_SLICE ? left : WAIT_SLICE);
  }
}

/* Coil current requests: finite and within 10x i_max (saturated to i_max
 * when applied). */
static int coil_validate(const world *w, const double i_A[VEH_MAX_EHS_PORTS], char *why, size_t n) {
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++)
    if (!isfinite(i_A[p]) || fabs(i_A[p]) > 10.0 * w->cp.i_max_A) {
      snprintf(why, n, "coil_i_A[%d] is %g (limit %g A, rejected beyond 10x)", p, i_A[p],
               w->cp.i_max_A);
      return -1;
    }
  return 0;
}

/* Decide what each actuator gets this tick, in agent-id order: the agent's
 * command for `need` if live, valid and on time; safe otherwise. */
static void choose_commands(world *w, int64_t need) {
  for (size_t i = 0; i < w->n; i++) {
    slot *sl = &w->slots[i];
    memset(&sl->applied, 0, sizeof sl->applied);
    for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
      memset(&sl->ehs_applied[p], 0, sizeof sl->ehs_applied[p]);
      sl->ehs_applied[p].braked = 1;
      sl->coil_applied_A[p] = 0.0; /* safe: the permanent magnet alone */
    }
    if (sl->state != SLOT_LIVE || need < 0) continue;
    if (!w->realtime && sl->cmd_tick != need) continue;
    if (w->realtime && sl->cmd_tick < w->tick - 10) continue; /* stale: safe */
    char why[160];
    if (act_validate(&sl->ap, &sl->cmd, why, sizeof why) != 0 ||
        ehs_act_validate(&w->ehs_ap, sl->ehs_cmd, VEH_MAX_EHS_PORTS, why, sizeof why) != 0 ||
        coil_validate(w, sl->coil_cmd_A, why, sizeof why) != 0) {
      event(w, "command_rejected", sl->id, "tick %" PRId64 ": %s", sl->cmd_tick, why);
      continue;
    }
    sl->applied = sl->cmd;
    memcpy(sl->ehs_applied, sl->ehs_cmd, sizeof sl->ehs_applied);
    /* like every actuator (DESIGN.md section 2): saturated up to 10x the
     * limit, rejected beyond (coil_validate) */
    for (int p = 0; p < VEH_MAX_EHS_PORTS; p++)
      sl->coil_applied_A[p] = fmax(-w->cp.i_max_A, fmin(w->cp.i_max_A, sl->coil_cmd_A[p]));
  }
}

/* ---- frames ------------------------------------------------------------ */

/* Cubesat i's state in LVLH (DESIGN.md section 3) from the simulation
 * frame (inertial, centred on the chief; LVLH itself with orbit none). */
static void lvlh_state(const world *w, size_t i, phys_body_state *st) {
  phys_body_state s;
  phys_get_state(w->phys, i, &s);
  const double t = phys_time_s(w->phys);
  *st = s;
  orbit_r_L_from_I(&w->orbit, t, s.r, st->r);
  orbit_v_L_from_I(&w->orbit, t, s.r, s.v, st->v);
  orbit_q_LB_from_IB(&w->orbit, t, s.q, st->q);
  orbit_r_L_from_I(&w->orbit, t, s.r_com, st->r_com);
  orbit_v_L_from_I(&w->orbit, t, s.r_com, s.v_com, st->v_com);
}

/* A point of the simulation frame in LVLH. */
static void lvlh_point(const world *w, const double p_I[3], double p_L[3]) {
  orbit_r_L_from_I(&w->orbit, phys_time_s(w->phys), p_I, p_L);
}

/* ---- publishing -------------------------------------------------------- */

/* Every bus and end effector in LVLH, what the cameras can see. */
static void collect_targets(world *w) {
  int n = 0;
  for (size_t i = 0; i < w->n; i++) {
    phys_body_state st;
    lvlh_state(w, i, &st);
    sens_target *t = &w->targets[n++];
    t->owner = w->slots[i].id;
    t->kind = SENS_TARGET_BUS;
    t->port = -1;
    memcpy(t->p_L, st.r, sizeof t->p_L);
    for (int p = 0; p < w->slots[i].n_ehs; p++) {
      phys_ehs_state es;
      phys_get_ehs_pose(w->phys, i, p, &es);
      t = &w->targets[n++];
      t->owner = w->slots[i].id;
      t->kind = SENS_TARGET_TIP;
      t->port = p;
      lvlh_point(w, es.tip_W, t->p_L);
    }
  }
  w->n_targets = n;
}

/* Cubesat i's measured sensors this tick (sensors.h) into its sample: the
 * truth st (LVLH), the magnets' field at its magnetometer, the targets
 * around, its latch switches, coil currents and tip proximity. */
static void fill_sensors(world *w, size_t i, const phys_body_state *st, swarm_Sensors *m,
                         swarm_VisionTarget vis[SENS_VISION_MAX]) {
  slot *sl = &w->slots[i];
  const double t = phys_time_s(w->phys);
  sens_truth in;
  memset(&in, 0, sizeof in);
  memcpy(in.r_L, st->r, sizeof in.r_L);
  memcpy(in.v_L, st->v, sizeof in.v_L);
  memcpy(in.q_LB, st->q, sizeof in.q_LB);
  memcpy(in.w_B, st->w_B, sizeof in.w_B);
  /* the field of every magnet near the magnetometer (own ones included:
   * the paper's stated drawback), LVLH axes */
  if (w->n_tips > 0) {
    phys_body_state si;
    phys_get_state(w->phys, i, &si);
    double off_W[3], x_W[3], B_W[3] = {0, 0, 0}, R_LI[3][3];
    att_rotate(si.q, w->sp.mag.pos_B_m, off_W);
    for (int k = 0; k < 3; k++) x_W[k] = si.r[k] + off_W[k];
    mag_field_at(&w->grid, &w->mp, w->tips, w->n_tips, x_W, B_W);
    orbit_R_LI(&w->orbit, t, R_LI);
    for (int r = 0; r < 3; r++)
      in.magnets_L_T[r] = R_LI[r][0] * B_W[0] + R_LI[r][1] * B_W[1] + R_LI[r][2] * B_W[2];
  }
  in.n_ehs = sl->n_ehs;
  for (int p = 0; p < sl->n_ehs; p++) {
    phys_ehs_state es;
    phys_get_ehs_pose(w->phys, i, p, &es);
    in.ehs_q3_rad[p] = es.q3;
    in.ehs_q2_rad[p] = es.q2;
    in.ehs_x_m[p] = es.x;
    in.latched[p] = sl->latch_id[p] >= 0;
  }
  in.targets = w->targets;
  in.n_targets = w->n_targets;
  sens_out o;
  const int r = sens_step(&sl->sens, &w->sp, &in, &o, t_ns_of(w, w->tick));
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: agent %d sensors: %s\n", sl->id, sens_strerror(r));
    return; /* nothing valid this tick (explicit, never the last value) */
  }
  m->gnss_valid = (uint8_t)o.gnss.valid;
  m->gnss_t_ns = o.gnss.t_ns;
  memcpy(m->gnss_r_LVLH, o.gnss.r_L, sizeof m->gnss_r_LVLH);
  memcpy(m->gnss_v_LVLH, o.gnss.v_L, sizeof m->gnss_v_LVLH);
  m->gyro_valid = (uint8_t)o.gyro.valid;
  memcpy(m->gyro_B, o.gyro.w_B, sizeof m->gyro_B);
  m->star_valid = (uint8_t)o.star.valid;
  memcpy(m->star_q_LVLH_B, o.star.q_LB, sizeof m->star_q_LVLH_B);
  m->mag_valid = (uint8_t)o.mag.valid;
  memcpy(m->mag_B_T, o.mag.b_B_T, sizeof m->mag_B_T);
  const int nv = o.vision.valid ? o.vision.n : 0;
  for (int k = 0; k < nv; k++) {
    vis[k].owner = o.vision.m[k].owner;
    vis[k].kind = o.vision.m[k].kind;
    vis[k].port = o.vision.m[k].port;
    vis[k].cam = o.vision.m[k].cam;
    memcpy(vis[k].p_B, o.vision.m[k].p_B, sizeof vis[k].p_B);
    vis[k].sigma_m = o.vision.m[k].sigma_m;
  }
  m->vision._buffer = vis;
  m->vision._length = m->vision._maximum = (uint32_t)nv;
  m->vision._release = false;
  m->vision_dropped = o.vision.valid ? o.vision.n_dropped : 0;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    m->latched[p] = p < sl->n_ehs && o.latch.valid && o.latch.latched[p];
    m->latch_peer[p] = sl->latch_peer[p];
    m->latch_peer_port[p] = sl->latch_peer_port[p];
    m->coil_i_A[p] = sl->coil[p].i_A;
    m->tip_dist_m[p] = -1.0;
  }
  /* proximity: the nearest foreign tip within 0.5 m of each own tip (the
   * magnets' neighbour pairs reach 1.25 m) */
  for (int j = 0; j < w->grid.n_pairs; j++) {
    const mag_pair *pr = &w->grid.pairs[j];
    if (pr->d_m > 0.5) continue;
    const int own = w->tip_slot[pr->i] == i ? pr->i : w->tip_slot[pr->j] == i ? pr->j : -1;
    if (own < 0) continue;
    double *d = &m->tip_dist_m[w->tip_port[own]];
    if (*d < 0.0 || pr->d_m < *d) *d = pr->d_m;
  }
}

static void publish_sensors(world *w, uint8_t run_state) {
  /* the sensors sample once per tick (the run_end sample repeats none) */
  const int sample = w->tick > w->sens_tick;
  if (sample) collect_targets(w);
  w->sens_tick = w->tick;
  for (size_t i = 0; i < w->n; i++) {
    phys_body_state st;
    lvlh_state(w, i, &st);
    swarm_Sensors m;
    memset(&m, 0, sizeof m);
    m.agent = w->slots[i].id;
    m.tick = w->tick;
    m.t_ns = t_ns_of(w, w->tick);
    m.run_state = run_state;
    memcpy(m.r_LVLH, st.r, sizeof m.r_LVLH);
    memcpy(m.v_LVLH, st.v, sizeof m.v_LVLH);
    memcpy(m.q_LVLH_B, st.q, sizeof m.q_LVLH_B);
    memcpy(m.omega_B, st.w_B, sizeof m.omega_B);
    for (int p = 0; p < w->slots[i].n_ehs; p++) {
      phys_ehs_state es;
      phys_get_ehs_pose(w->phys, i, p, &es);
      double y, yd;
      ehs_bar_state(&w->geom, es.x, es.xd, &y, &yd);
      m.ehs_q3_rad[p] = es.q3;
      m.ehs_q2_rad[p] = es.q2;
      m.ehs_y_m[p] = y;
      m.ehs_q3d_radps[p] = es.q3d;
      m.ehs_q2d_radps[p] = es.q2d;
      m.ehs_yd_mps[p] = yd;
    }
    swarm_VisionTarget vis[SENS_VISION_MAX];
    if (sample) fill_sensors(w, i, &st, &m, vis);
    if (w->scn.navigation == SCN_NAV_TRUTH) {
      m.truth_valid = 1;
    } else { /* the agent navigates on its sensors */
      memset(m.r_LVLH, 0, sizeof m.r_LVLH);
      memset(m.v_LVLH, 0, sizeof m.v_LVLH);
      memset(m.q_LVLH_B, 0, sizeof m.q_LVLH_B);
      memset(m.omega_B, 0, sizeof m.omega_B);
    }
    dds_write(w->slots[i].wr_sens, &m);
  }
}

static uint64_t state_digest(const world *w) {
  return phys_digest(w->phys, 1469598103934665603ULL);
}

static void publish_truth(world *w) { /* once per tick (it resets the tick's latch impulse) */
  uint64_t digest = state_digest(w);
  for (size_t i = 0; i < w->n; i++) {
    slot *sl = &w->slots[i];
    phys_body_state st;
    lvlh_state(w, i, &st);
    swarm_Truth m;
    memset(&m, 0, sizeof m);
    m.agent = sl->id;
    m.tick = w->tick;
    m.t_ns = t_ns_of(w, w->tick);
    m.live = sl->state == SLOT_LIVE;
    memcpy(m.r_LVLH, st.r, sizeof m.r_LVLH);
    memcpy(m.v_LVLH, st.v, sizeof m.v_LVLH);
    memcpy(m.q_LVLH_B, st.q, sizeof m.q_LVLH_B);
    memcpy(m.omega_B, st.w_B, sizeof m.omega_B);
    memcpy(m.force_B, sl->last_out.force_B, sizeof m.force_B);
    memcpy(m.torque_B, sl->last_out.torque_B, sizeof m.torque_B);
    att_rotate(st.q, sl->last_out.force_B, m.force_LVLH);
    memcpy(m.wheel_h_B, sl->as.h_B, sizeof m.wheel_h_B);
    memcpy(m.impulse_LVLH, sl->as.impulse_L, sizeof m.impulse_LVLH);
    memcpy(m.max_force_LVLH, sl->as.max_force_L, sizeof m.max_force_LVLH);
    memcpy(m.max_force_B, sl->as.max_force_B, sizeof m.max_force_B);
    memcpy(m.max_torque_B, sl->as.max_torque_B, sizeof m.max_torque_B);
    m.delta_v_mps = sl->as.delta_v_mps;
    m.propellant_kg = sl->as.propellant_kg;
    m.saturated_s = sl->as.saturated_s;
    for (int p = 0; p < sl->n_ehs; p++) {
      phys_ehs_state es;
      phys_get_ehs_pose(w->phys, i, p, &es);
      const ehs_act_out *o = &sl->ehs_out[p];
      const ehs_act_state *as = &sl->ehs_as[p];
      double y, yd;
      ehs_bar_state(&w->geom, es.x, es.xd, &y, &yd);
      m.ehs_q3_rad[p] = es.q3;
      m.ehs_q2_rad[p] = es.q2;
      m.ehs_x_m[p] = es.x;
      m.ehs_y_m[p] = y;
      m.ehs_xd_mps[p] = es.xd;
      lvlh_point(w, es.tip_W, m.ehs_tip_LVLH[p]);
      m.ehs_f_y_N[p] = o->f_y_N;
      m.ehs_f_x_N[p] = o->f_x_N;
      m.ehs_tau2_Nm[p] = o->tau2_Nm;
      m.ehs_tau3_Nm[p] = o->tau3_Nm;
      m.ehs_power_W[p] = o->power_W;
      m.ehs_max_f_y_N[p] = as->max_f_y_N;
      m.ehs_max_tau2_Nm[p] = as->max_tau2_Nm;
      m.ehs_max_tau3_Nm[p] = as->max_tau3_Nm;
      m.ehs_max_power_W[p] = as->max_power_W;
      m.ehs_energy_J[p] = as->energy_J;
      m.coil_i_A[p] = sl->coil[p].i_A;
      m.coil_energy_J[p] = sl->coil[p].energy_J;
      double R_LI[3][3];
      orbit_R_LI(&w->orbit, phys_time_s(w->phys), R_LI);
      for (int r = 0; r < 3; r++)
        m.mag_force_LVLH[p][r] = R_LI[r][0] * sl->mag_F_W[p][0] + R_LI[r][1] * sl->mag_F_W[p][1] +
                                 R_LI[r][2] * sl->mag_F_W[p][2];
      m.latch_peer[p] = sl->latch_peer[p];
      m.latch_peer_port[p] = sl->latch_peer_port[p];
      /* the tick's mean load: the peak of single steps is the capture's
       * impulse over dt, which depends on dt (latch_max_load_N) */
      m.latch_load_N[p] = sl->latch_impulse_Ns[p] * w->scn.control_hz;
      sl->latch_impulse_Ns[p] = 0.0;
      m.latch_max_load_N[p] = sl->latch_max_N[p];
    }
    for (int p = sl->n_ehs; p < VEH_MAX_EHS_PORTS; p++) m.latch_peer_port[p] = -1;
    m.collisions = sl->collisions;
    m.state_digest = digest;
    m.loop_wall_s = w->loop_wall_s;
    m.physics_wall_s = w->physics_wall_s;
    dds_write(w->wr_truth, &m);
  }
}

/* ---- physics ----------------------------------------------------------- */

/* The EHS drives of cubesat i for one physics step.  A port whose brake
 * holds (braked and at rest) and that is not latched is frozen: stepped
 * as a rigid part of the bus, exact for a braked port and far cheaper than
 * its links (phys_freeze_ports); a port commanded to move is unfrozen
 * first.  All ports frozen, the cubesat is one rigid body. */
#define FREEZE_RATE 1e-5 /* [rad/s], [m/s]: joint rates below which a braked port is at rest */
static void step_ehs(world *w, size_t i, double dt) {
  slot *sl = &w->slots[i];
  if (sl->n_ehs == 0) return;
  phys_ehs_state es[VEH_MAX_EHS_PORTS];
  unsigned want = 0, was = 0;
  phys_frozen_ports(w->phys, i, &was);
  for (int p = 0; p < sl->n_ehs; p++) {
    phys_get_ehs_pose(w->phys, i, p, &es[p]);
    const int at_rest = fabs(es[p].q3d) < FREEZE_RATE && fabs(es[p].q2d) < FREEZE_RATE &&
                        fabs(es[p].xd) < FREEZE_RATE;
    if (sl->ehs_applied[p].braked && at_rest && sl->latch_id[p] < 0) want |= 1u << p;
  }
  if (want != was) {
    const int r = phys_freeze_ports(w->phys, i, want);
    if (r < 0) /* stays as it was, which is exact too, only slower */
      fprintf(stderr, "swarmdock-world: agent %d: freezing ports 0x%x: %s\n", sl->id, want,
              phys_strerror(r));
    phys_frozen_ports(w->phys, i, &was); /* the joints read as before: a port unfrozen
                                            starts at rest, the others keep their rates */
  }
  for (int p = 0; p < sl->n_ehs; p++) {
    if ((was >> p) & 1u) { /* held: no drive acts */
      memset(&sl->ehs_out[p], 0, sizeof sl->ehs_out[p]);
      continue;
    }
    const ehs_act_joint j = {es[p].q3, es[p].q2, es[p].x, es[p].q3d, es[p].q2d, es[p].xd};
    ehs_act_step(&sl->ehs_as[p], &w->ehs_ap, &sl->ehs_applied[p], &j, dt, &sl->ehs_out[p]);
    const ehs_act_out *o = &sl->ehs_out[p];
    phys_set_ehs_effort(w->phys, i, p, o->tau3_total_Nm, o->tau2_total_Nm, o->f_x_N);
  }
}

/* ---- end effectors: magnets, latches, contacts -------------------------- */

/* The magnets sit behind the end effector's contact face: half a magnet
 * length (magnet.h's 10 mm NdFeB cylinder) plus a 1 mm face, so two
 * touching faces put the magnet centres 12 mm apart (the dipole model is
 * capped there anyway, magnet.h r_cap 25 mm). */
#define MAG_DEPTH_M 0.006

/* Tip k of the magnet table as the physics has it now; with_v 0 leaves
 * its velocity v_W zero (only a capture check reads it, and it costs every
 * link's velocity). */
static void tip_now(world *w, int k, dock_tip *d, int with_v) {
  const slot *sl = &w->slots[w->tip_slot[k]];
  const int p = w->tip_port[k];
  phys_ehs_state es;
  if (with_v)
    phys_get_ehs_state(w->phys, w->tip_slot[k], p, &es);
  else
    phys_get_ehs_pose(w->phys, w->tip_slot[k], p, &es);
  int pol = 1;
  mag_port_polarity(p, &pol);
  d->agent = sl->id;
  d->port = p;
  memcpy(d->p_W, es.tip_W, sizeof d->p_W);
  memcpy(d->u_W, es.tip_axis_W, sizeof d->u_W);
  d->depth_m = MAG_DEPTH_M;
  memcpy(d->v_W, es.tip_v_W, sizeof d->v_W);
  d->m_Am2 = mag_coil_moment(&w->cp, pol, sl->coil[p].i_A);
  d->m_perm_Am2 = w->cp.m_perm_Am2;
}

/* Before a physics step: each coil over the step to t_end_ns, then the
 * magnets' forces and torques on the tips for the step (held over it, like
 * every load). */
static int step_magnets(world *w, int64_t t_end_ns) {
  for (size_t i = 0; i < w->n; i++) {
    slot *sl = &w->slots[i];
    for (int p = 0; p < sl->n_ehs; p++) {
      const mag_coil_cmd cmd = {1, sl->coil_applied_A[p]};
      int r = mag_coil_step(&sl->coil[p], &w->cp, &cmd, t_end_ns, &sl->coil_out[p]);
      if (r < 0) {
        fprintf(stderr, "swarmdock-world: agent %d port %d coil: %s\n", sl->id, p, mag_strerror(r));
        return PHYS_ERR_ARG;
      }
    }
  }
  if (w->n_tips == 0) return 0;
  for (int k = 0; k < w->n_tips; k++) {
    dock_tip d;
    tip_now(w, k, &d, 0);
    mag_tip *t = &w->tips[k];
    for (int i = 0; i < 3; i++) t->p_W[i] = d.p_W[i] - d.depth_m * d.u_W[i]; /* magnet centre */
    memcpy(t->u_W, d.u_W, sizeof t->u_W);
    t->m_Am2 = d.m_Am2;
  }
  int r = mag_step(&w->grid, &w->mp, w->tips, w->n_tips, w->tip_wr);
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: magnets: %s (tip %d)\n", mag_strerror(r), w->grid.err_tip);
    return PHYS_ERR_ARG;
  }
  for (int k = 0; k < w->n_tips; k++) {
    slot *sl = &w->slots[w->tip_slot[k]];
    const mag_wrench *wr = &w->tip_wr[k];
    memcpy(sl->mag_F_W[w->tip_port[k]], wr->f_W, sizeof sl->mag_F_W[0]);
    /* most tips have no foreign tip within the cutoff: an exact zero adds
     * nothing (and costs a walk down the boom) */
    if (wr->f_W[0] == 0.0 && wr->f_W[1] == 0.0 && wr->f_W[2] == 0.0 && wr->tau_W[0] == 0.0 &&
        wr->tau_W[1] == 0.0 && wr->tau_W[2] == 0.0)
      continue;
    r = phys_add_tip_wrench(w->phys, w->tip_slot[k], w->tip_port[k], wr->f_W, wr->tau_W);
    if (r < 0) return r;
  }
  return 0;
}

/* The magnetic force of a on b [N, world] where they are now (the step's
 * wrenches were computed before it). */
static void pair_force(const world *w, const dock_tip *a, const dock_tip *b, double F_b[3]) {
  mag_tip ma, mb;
  ma.owner = a->agent;
  mb.owner = b->agent;
  for (int i = 0; i < 3; i++) {
    ma.p_W[i] = a->p_W[i] - a->depth_m * a->u_W[i];
    mb.p_W[i] = b->p_W[i] - b->depth_m * b->u_W[i];
  }
  memcpy(ma.u_W, a->u_W, sizeof ma.u_W);
  memcpy(mb.u_W, b->u_W, sizeof mb.u_W);
  ma.m_Am2 = a->m_Am2;
  mb.m_Am2 = b->m_Am2;
  double ta[3], tb[3];
  if (mag_pair_wrench(&w->mp, &ma, &mb, F_b, ta, tb) < 0) F_b[0] = F_b[1] = F_b[2] = 0.0;
}

static int tip_index(const world *w, size_t slot_i, int port) {
  for (int k = 0; k < w->n_tips; k++)
    if (w->tip_slot[k] == slot_i && w->tip_port[k] == port) return k;
  return -1;
}

static void pair_event(world *w, const char *kind, size_t a, int pa, size_t b, int pb,
                       const char *fmt, ...) __attribute__((format(printf, 7, 8)));
static void pair_event(world *w, const char *kind, size_t a, int pa, size_t b, int pb,
                       const char *fmt, ...) {
  char detail[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(detail, sizeof detail, fmt, ap);
  va_end(ap);
  sdd_event_pair(w->wr_event, w->tick, t_ns_of(w, w->tick), kind, w->slots[a].id, pa,
                 w->slots[b].id, pb, detail);
}

static void drop_latch(world *w, size_t a, int pa) {
  slot *sa = &w->slots[a];
  const int32_t peer = sa->latch_peer[pa];
  const int pp = sa->latch_peer_port[pa];
  phys_unlatch(w->phys, sa->latch_id[pa]);
  sa->latch_id[pa] = -1;
  sa->latch_peer[pa] = 0;
  sa->latch_peer_port[pa] = -1;
  slot *sb = slot_of(w, peer);
  if (sb && pp >= 0) {
    sb->latch_id[pp] = -1;
    sb->latch_peer[pp] = 0;
    sb->latch_peer_port[pp] = -1;
  }
}

/* After a physics step: latches that broke away or were released, new
 * captures, and contacts that were collisions. */
static int after_step(world *w) {
  /* latches in force */
  for (size_t a = 0; a < w->n; a++) {
    slot *sa = &w->slots[a];
    for (int pa = 0; pa < sa->n_ehs; pa++) {
      if (sa->latch_id[pa] < 0) continue;
      slot *sb = slot_of(w, sa->latch_peer[pa]);
      const size_t b = (size_t)(sb - w->slots);
      const int pb = sa->latch_peer_port[pa];
      if (b < a) continue; /* each latch once, from its lower slot */
      double F = 0.0, M = 0.0;
      phys_latch_load(w->phys, sa->latch_id[pa], &F, &M);
      sa->latch_load_N[pa] = sb->latch_load_N[pb] = F;
      sa->latch_impulse_Ns[pa] += F / w->scn.physics_hz;
      sb->latch_impulse_Ns[pb] += F / w->scn.physics_hz;
      sa->latch_max_N[pa] = fmax(sa->latch_max_N[pa], F);
      sb->latch_max_N[pb] = fmax(sb->latch_max_N[pb], F);
      dock_tip ta, tb;
      tip_now(w, tip_index(w, a, pa), &ta, 0);
      tip_now(w, tip_index(w, b, pb), &tb, 0);
      if (dock_breakaway(&w->dp, F, 1.0 / w->scn.physics_hz, &sa->latch_slip_s[pa])) {
        drop_latch(w, a, pa);
        pair_event(w, "breakaway", a, pa, b, pb, "load %.3g N at the %.3g N holding limit (moment %.3g N m)",
                   F, w->dp.hold_N, M);
      } else if (dock_released(&w->dp, &ta, &tb)) {
        drop_latch(w, a, pa);
        pair_event(w, "unlatch", a, pa, b, pb, "magnet cancelled (moments %.3g, %.3g A m^2)",
                   ta.m_Am2, tb.m_Am2);
      }
    }
  }
  /* captures: tip pairs within the magnets' cutoff (the grid's last build) */
  const mag_pair *pairs = w->grid.pairs;
  for (int j = 0; j < w->grid.n_pairs; j++) {
    const int ka = pairs[j].i, kb = pairs[j].j;
    const size_t a = w->tip_slot[ka], b = w->tip_slot[kb];
    const int pa = w->tip_port[ka], pb = w->tip_port[kb];
    if (w->slots[a].latch_id[pa] >= 0 || w->slots[b].latch_id[pb] >= 0) continue;
    dock_tip ta, tb;
    tip_now(w, ka, &ta, 0);
    tip_now(w, kb, &tb, 0);
    if (!dock_in_range(&w->dp, &ta, &tb)) continue; /* dock_capture's first test */
    tip_now(w, ka, &ta, 1);
    tip_now(w, kb, &tb, 1);
    dock_check c;
    double F_b[3];
    pair_force(w, &ta, &tb, F_b);
    if (!dock_capture(&w->dp, &ta, &tb, F_b, &c)) continue;
    unsigned fa = 0, fb = 0; /* the latching ports may not be frozen */
    phys_frozen_ports(w->phys, a, &fa);
    phys_frozen_ports(w->phys, b, &fb);
    if ((fa >> pa) & 1u) phys_freeze_ports(w->phys, a, fa & ~(1u << pa));
    if ((fb >> pb) & 1u) phys_freeze_ports(w->phys, b, fb & ~(1u << pb));
    const int id = phys_latch(w->phys, a, pa, b, pb, w->dp.hold_N);
    if (id < 0) return id;
    slot *sa = &w->slots[a], *sb = &w->slots[b];
    sa->latch_id[pa] = sb->latch_id[pb] = id;
    sa->latch_peer[pa] = sb->id;
    sb->latch_peer[pb] = sa->id;
    sa->latch_peer_port[pa] = pb;
    sb->latch_peer_port[pb] = pa;
    sa->latch_slip_s[pa] = 0.0;
    pair_event(w, "capture", a, pa, b, pb,
               "distance %.4f m, misalignment %.2f deg, relative speed %.4f m/s", c.dist_m,
               c.angle_rad * 180.0 / M_PI, c.speed_mps);
    pair_event(w, "latch", a, pa, b, pb, "holding %.3g N", w->dp.hold_N);
  }
  /* contacts: a collision is any touch that is not the two tips of a latch
   * or of a capture in progress; one event when a pair of parts starts
   * touching */
  const phys_contact *ct;
  size_t nc = 0;
  phys_contacts(w->phys, &ct, &nc);
  w->n_touching_next = 0;
  for (size_t j = 0; j < nc; j++) {
    const phys_contact *c = &ct[j];
    if (c->tip_a && c->tip_b) {
      const slot *sa = &w->slots[c->body_a];
      if (sa->latch_id[c->port_a] >= 0 && sa->latch_peer[c->port_a] == w->slots[c->body_b].id &&
          sa->latch_peer_port[c->port_a] == c->port_b)
        continue;
      dock_tip ta, tb;
      const int ka = tip_index(w, c->body_a, c->port_a), kb = tip_index(w, c->body_b, c->port_b);
      tip_now(w, ka, &ta, 0);
      tip_now(w, kb, &tb, 0);
      double F_b[3];
      pair_force(w, &ta, &tb, F_b);
      if (dock_capture_contact(&w->dp, &ta, &tb, F_b)) continue;
    }
    const uint64_t key = ((uint64_t)c->body_a << 40) | ((uint64_t)(c->port_a + 1) << 32) |
                         ((uint64_t)c->body_b << 8) | (uint64_t)(c->port_b + 1);
    int seen = 0, dup = 0;
    for (size_t q = 0; q < w->n_touching; q++) seen |= w->touching[q] == key;
    for (size_t q = 0; q < w->n_touching_next; q++) dup |= w->touching_next[q] == key;
    if (dup) continue; /* another part of the same two (box, head) */
    if (w->n_touching_next < w->max_touching) w->touching_next[w->n_touching_next++] = key;
    if (seen) continue;
    w->slots[c->body_a].collisions++;
    w->slots[c->body_b].collisions++;
    pair_event(w, "collision", c->body_a, c->port_a, c->body_b, c->port_b,
               "%s%s against %s%s at (%.3f, %.3f, %.3f) m, depth %.4f m",
               c->port_a < 0 ? "bus" : "EHS", c->tip_a ? " end effector" : "",
               c->port_b < 0 ? "bus" : "EHS", c->tip_b ? " end effector" : "", c->p_W[0],
               c->p_W[1], c->p_W[2], c->depth_m);
  }
  uint64_t *t = w->touching;
  w->touching = w->touching_next;
  w->touching_next = t;
  w->n_touching = w->n_touching_next;
  return 0;
}

static int step_tick(world *w) {
  const double dt = 1.0 / w->scn.physics_hz;
  double t0 = sdd_now_s(), ta = t0;
  for (int s = 0; s < w->steps_per_tick; s++) {
    for (size_t i = 0; i < w->n; i++) {
      slot *sl = &w->slots[i];
      phys_body_state st, st_L; /* simulation frame; LVLH for the accounting */
      phys_get_state(w->phys, i, &st);
      orbit_q_LB_from_IB(&w->orbit, phys_time_s(w->phys), st.q, st_L.q);
      act_step(&sl->as, &sl->ap, &sl->applied, st_L.q, st.w_B, dt, &sl->last_out);
      double f_W[3], tau_B[3];
      att_rotate(st.q, sl->last_out.force_B, f_W);
      double arm[3];
      vec_cross(sl->thrust_arm_B, sl->last_out.force_B, arm);
      for (int k = 0; k < 3; k++) tau_B[k] = sl->last_out.torque_B[k] + sl->last_out.gyro_B[k] + arm[k];
      phys_set_wrench(w->phys, i, f_W, tau_B);
      step_ehs(w, i, dt);
    }
    const int64_t t_end_ns =
        t_ns_of(w, w->tick) + (t_ns_of(w, w->tick + 1) - t_ns_of(w, w->tick)) * (s + 1) /
                                  w->steps_per_tick;
    double tb = sdd_now_s();
    w->wall_act_s += tb - ta;
    int r = step_magnets(w, t_end_ns);
    ta = sdd_now_s();
    w->wall_mag_s += ta - tb;
    if (r == 0) r = phys_step(w->phys);
    tb = sdd_now_s();
    w->wall_phys_s += tb - ta;
    if (r == 0) r = after_step(w);
    ta = sdd_now_s();
    w->wall_after_s += ta - tb;
    if (r < 0) {
      fprintf(stderr, "swarmdock-world: physics step: %s\n", phys_strerror(r));
      return -1;
    }
  }
  w->physics_wall_s += ta - t0;
  return 0;
}

/* ---- the run ----------------------------------------------------------- */

/* [s] CPU time of this process so far, every thread (DDS's included): what
 * the world costs, whatever else shares the cores. */
static double cpu_s(void) {
  struct timespec ts;
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0) return 0.0;
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int success_holds(const world *w) {
  if (!w->scn.success_all_tasks_done || w->scn.n_tasks == 0) return 0;
  for (size_t i = 0; i < w->n; i++) {
    const slot *sl = &w->slots[i];
    if (sl->state != SLOT_LIVE || sl->tasks_done < (int32_t)sl->n_tasks) return 0;
  }
  return 1;
}

static int wait_for_agents(world *w) {
  double t0 = sdd_now_s();
  const double timeout = w->scn.timeouts.startup_s;
  for (;;) {
    take_commands(w);
    take_statuses(w);
    size_t joined = 0, heard = 0;
    for (size_t i = 0; i < w->n; i++) {
      slot *sl = &w->slots[i];
      if ((sl->state == SLOT_WAITING || may_rejoin(sl)) && sl->cmd_tick >= -1) sl->state = SLOT_LIVE;
      joined += sl->state == SLOT_LIVE;
      heard += sl->status_tick >= -1;
    }
    /* and, for the Link, every agent's hello AgentStatus (tick -1, written
     * with each hello command): its status writer delivers to this reader,
     * so no status of tick 0 on is lost to discovery (AgentStatus is
     * volatile) */
    if (joined == w->n && (!w->link_on || heard == w->n)) break;
    if (sdd_stop) return -1;
    if (sdd_now_s() - t0 > timeout) {
      for (size_t i = 0; i < w->n; i++)
        if (w->slots[i].state != SLOT_LIVE)
          fprintf(stderr, "swarmdock-world: agent %d did not join within %.0f s\n", w->slots[i].id,
                  timeout);
      if (joined == w->n && w->link_on)
        for (size_t i = 0; i < w->n; i++)
          if (w->slots[i].status_tick < -1)
            fprintf(stderr, "swarmdock-world: agent %d: no AgentStatus within %.0f s\n", w->slots[i].id,
                    timeout);
      return -2;
    }
    dds_waitset_wait(w->ws, NULL, 0, DDS_MSECS(100));
  }
  for (size_t i = 0; i < w->n; i++) event(w, "agent_joined", w->slots[i].id, "tick 0");
  return 0;
}

static int run(world *w, const char **reason) {
  const scn_scenario *s = &w->scn;
  const int64_t L = s->command_latency_ticks;
  const int64_t end_tick = (int64_t)llround(s->duration_s * s->control_hz);
  const double tick_timeout = s->timeouts.tick_s;
  const double t_loop0 = sdd_now_s();
  for (size_t i = 0; i < w->n; i++) w->slots[i].heard_s = t_loop0;
  *reason = "duration reached";
  w->tick = 0;
  publish_truth(w);
  for (;;) {
    double tp = sdd_now_s();
    if (w->tick > 0) publish_link(w, w->tick - 1);
    publish_sensors(w, 0);
    double tq = sdd_now_s();
    w->wall_sensors_s += tq - tp;
    int r = 0;
    if (w->realtime)
      r = collect_realtime(w, t_loop0 + (double)w->tick / s->control_hz, tick_timeout);
    else if (L == 0)
      r = collect_lockstep(w, w->tick, tick_timeout);
    w->wall_collect_s += sdd_now_s() - tq;
    if (r < 0) break;
    if (L == 0 && success_holds(w)) {
      *reason = "success";
      break;
    }
    if (w->tick >= end_tick) break;
    choose_commands(w, w->tick - L);
    if (step_tick(w) < 0) {
      *reason = "physics failure";
      return -1;
    }
    w->tick++;
    tq = sdd_now_s();
    if (!w->realtime && L == 1) r = collect_lockstep(w, w->tick - 1, tick_timeout);
    tp = sdd_now_s();
    w->wall_collect_s += tp - tq;
    w->loop_wall_s = tp - t_loop0;
    publish_truth(w);
    w->wall_truth_s += sdd_now_s() - tp;
    if (r < 0) break;
    if (L == 1 && success_holds(w)) {
      *reason = "success";
      break;
    }
  }
  if (sdd_stop) *reason = "interrupted";
  w->loop_wall_s = sdd_now_s() - t_loop0;
  return 0;
}

int main(int argc, char **argv) {
  uint32_t domain = 0;
  const char *tag = "";
  world w;
  memset(&w, 0, sizeof w);
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help")) {
      usage(stdout);
      return EXIT_OK;
    } else if (!strcmp(argv[i], "--domain") && i + 1 < argc) {
      char *end;
      errno = 0;
      unsigned long d = strtoul(argv[++i], &end, 10);
      if (*end || errno || d > 232) {
        fprintf(stderr, "swarmdock-world: --domain: expected an integer 0..232, got '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
      domain = (uint32_t)d;
    } else if (!strcmp(argv[i], "--tag") && i + 1 < argc) {
      tag = argv[++i];
    } else if (!strcmp(argv[i], "--realtime")) {
      w.realtime = 1;
    } else {
      fprintf(stderr, "swarmdock-world: %s: unknown or incomplete option (see --help)\n", argv[i]);
      return EXIT_USAGE;
    }
  }

  char why[256];
  if (sdd_open(&w.dds, domain, tag, why, sizeof why) < 0) {
    fprintf(stderr, "swarmdock-world: %s\n", why);
    return EXIT_FAILED;
  }
  w.ws = dds_create_waitset(w.dds.participant);
  sdd_catch_stop();
  w.rd_scn = sdd_reader(&w.dds, SDD_SCENARIO);
  w.wr_event = sdd_writer(&w.dds, SDD_EVENT);
  w.wr_truth = sdd_writer(&w.dds, SDD_TRUTH);
  w.rd_cmd = sdd_reader(&w.dds, SDD_COMMAND);

  int code = EXIT_FAILED;
  const char *reason = "startup failed";
  int r = receive_scenario(&w, 60.0);
  if (r == 0 && build_bodies(&w) == 0) {
    dds_entity_t rc = dds_create_readcondition(w.rd_cmd, DDS_ANY_STATE);
    dds_waitset_attach(w.ws, rc, rc);
    w.link_on = link_needed(&w.scn);
    if (w.link_on) {
      w.rd_status = sdd_reader(&w.dds, SDD_AGENT_STATUS);
      w.wr_link = sdd_writer(&w.dds, SDD_LINK);
      dds_entity_t rcs = dds_create_readcondition(w.rd_status, DDS_ANY_STATE);
      dds_waitset_attach(w.ws, rcs, rcs);
    }
    /* The recorder must be matched before tick 0 so it loses nothing. */
    double to = w.scn.timeouts.startup_s;
    if (sdd_wait_matched_readers(w.wr_truth, 1, to) < 1 ||
        sdd_wait_matched_readers(w.wr_event, 1, to) < 1) {
      fprintf(stderr, "swarmdock-world: no recorder matched within %.0f s\n", to);
    } else if ((r = wait_for_agents(&w)) == 0) {
      code = run(&w, &reason) == 0 ? EXIT_OK : EXIT_FAILED;
    } else if (r == -1) {
      reason = "interrupted";
      code = EXIT_OK;
    }
  }
  if (w.phys) {
    /* The end: agents stop, the recorder gets every sample before we go. */
    publish_sensors(&w, 1);
    event(&w, "run_end", 0, "%s", reason);
    dds_wait_for_acks(w.wr_truth, DDS_SECS(10));
    dds_wait_for_acks(w.wr_event, DDS_SECS(10));
    for (size_t i = 0; i < w.n; i++) dds_wait_for_acks(w.slots[i].wr_sens, DDS_SECS(2));
    fprintf(stderr, "swarmdock-world: %s at tick %" PRId64 " (%.3f s of sim time, loop %.3f s wall)\n",
            reason, w.tick, (double)t_ns_of(&w, w.tick) * 1e-9, w.loop_wall_s);
    if (w.tick > 0) {
      const double us = 1e6 / (double)w.tick;
      fprintf(stderr,
              "swarmdock-world: loop per tick [us]: %.1f = physics %.1f (actuators %.1f, magnets %.1f, "
              "phys_step %.1f, after_step %.1f) + sensors %.1f + commands %.1f + truth %.1f + other %.1f; "
              "process CPU %.1f\n",
              w.loop_wall_s * us, w.physics_wall_s * us, w.wall_act_s * us, w.wall_mag_s * us,
              w.wall_phys_s * us, w.wall_after_s * us, w.wall_sensors_s * us, w.wall_collect_s * us,
              w.wall_truth_s * us,
              (w.loop_wall_s - w.physics_wall_s - w.wall_sensors_s - w.wall_collect_s - w.wall_truth_s) *
                  us,
              cpu_s() * us);
    }
  }
  if (w.phys) phys_destroy(w.phys);
  free(w.slots);
  free(w.link_buf);
  free(w.scn_text);
  scn_free(&w.scn);
  sdd_close(&w.dds);
  return code;
}
