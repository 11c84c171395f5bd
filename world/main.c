/* swarmdock-world — owns truth: steps the multibody system and runs the
 * lockstep tick protocol of DESIGN.md section 2.
 *
 *   parse the command line -> open DDS -> receive the Scenario -> build the
 *   bodies -> wait for the recorder and for every agent -> tick loop ->
 *   announce the end -> wait for acknowledgements -> close.
 *
 * Tick k (lockstep, latency L = command_latency_ticks):
 *   publish Sensors(k) of every agent;
 *   L = 0: collect Command(k) from every live agent, step tick k with it;
 *   L = 1: step tick k with Command(k - 1) (safe at k = 0) while the agents
 *          compute Command(k), then collect Command(k);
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
#include "orbit.h"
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
  ehs_act_cmd ehs_cmd[SCN_MAX_EHS_PORTS];     /* newest request per port */
  ehs_act_cmd ehs_applied[SCN_MAX_EHS_PORTS]; /* in force this tick (braked when safe) */
  ehs_act_state ehs_as[SCN_MAX_EHS_PORTS];
  ehs_act_out ehs_out[SCN_MAX_EHS_PORTS];     /* over the last physics step */
} slot;

typedef struct world {
  scn_scenario scn;
  char *scn_text;
  sdd_ctx dds;
  dds_entity_t rd_cmd, rd_scn, wr_truth, wr_event;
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
  int realtime;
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
  scn_ehs_box_centre(&w->scn.vehicle, port, e->C_B);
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

static int build_bodies(world *w) {
  const scn_scenario *s = &w->scn;
  w->steps_per_tick = (int)(s->physics_hz / s->control_hz);
  ehs_geom_for_mass(&w->geom, s->vehicle.ehs_mass_kg);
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
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: physics: %s\n", phys_strerror(r));
    return -1;
  }
  w->slots = calloc(s->n_agents, sizeof *w->slots);
  if (!w->slots) return -1;
  /* w->n counts the bodies built, so a failure part-way leaves only those */
  for (size_t i = 0; i < s->n_agents; i++) {
    const scn_agent *a = &s->agents[i];
    slot *sl = &w->slots[i];
    sl->id = a->id;
    sl->cmd_tick = -2;
    sl->n_tasks = scn_count_tasks(s, a->id);
    phys_body_spec b;
    memset(&b, 0, sizeof b);
    /* The bus alone: its EHS are links of the multibody.  The thrusters
     * act through the COM of the folded vehicle. */
    double m_fold, com_fold[3], I_fold[3][3];
    scn_mass_properties(&s->vehicle, a->ehs_ports, &m_fold, com_fold, I_fold);
    scn_mass_properties(&s->vehicle, 0, &b.mass_kg, b.com_B, b.I_B);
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
    sl->wr_sens = sdd_sensors_writer(&w->dds, a->id);
    if (sl->wr_sens < 0) {
      fprintf(stderr, "swarmdock-world: agent %d: Sensors writer: %s\n", a->id,
              dds_strretcode(sl->wr_sens));
      return -1;
    }
    w->n = i + 1;
  }
  return 0;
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
      for (int p = 0; p < SCN_MAX_EHS_PORTS; p++) {
        sl->ehs_cmd[p].braked = c->ehs_braked[p] != 0;
        sl->ehs_cmd[p].f_y_N = c->ehs_f_y_N[p];
        sl->ehs_cmd[p].tau2_Nm = c->ehs_tau2_Nm[p];
        sl->ehs_cmd[p].tau3_Nm = c->ehs_tau3_Nm[p];
      }
    }
    dds_return_loan(w->rd_cmd, buf, n);
  }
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

static int all_have(const world *w, int64_t need) {
  for (size_t i = 0; i < w->n; i++)
    if (w->slots[i].state == SLOT_LIVE && w->slots[i].cmd_tick < need) return 0;
  return 1;
}

/* Lockstep: block until every live agent has its command for tick `need`
 * (or is declared lost). Returns -1 when interrupted. */
static int collect_lockstep(world *w, int64_t need, double tick_timeout_s) {
  double t0 = sdd_now_s();
  for (;;) {
    take_commands(w);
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

/* Decide what each actuator gets this tick, in agent-id order: the agent's
 * command for `need` if live, valid and on time; safe otherwise. */
static void choose_commands(world *w, int64_t need) {
  for (size_t i = 0; i < w->n; i++) {
    slot *sl = &w->slots[i];
    memset(&sl->applied, 0, sizeof sl->applied);
    for (int p = 0; p < SCN_MAX_EHS_PORTS; p++) {
      memset(&sl->ehs_applied[p], 0, sizeof sl->ehs_applied[p]);
      sl->ehs_applied[p].braked = 1;
    }
    if (sl->state != SLOT_LIVE || need < 0) continue;
    if (!w->realtime && sl->cmd_tick != need) continue;
    if (w->realtime && sl->cmd_tick < w->tick - 10) continue; /* stale: safe */
    char why[160];
    if (act_validate(&sl->ap, &sl->cmd, why, sizeof why) != 0 ||
        ehs_act_validate(&w->ehs_ap, sl->ehs_cmd, SCN_MAX_EHS_PORTS, why, sizeof why) != 0) {
      event(w, "command_rejected", sl->id, "tick %" PRId64 ": %s", sl->cmd_tick, why);
      continue;
    }
    sl->applied = sl->cmd;
    memcpy(sl->ehs_applied, sl->ehs_cmd, sizeof sl->ehs_applied);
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

static void publish_sensors(world *w, uint8_t run_state) {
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
      phys_get_ehs_state(w->phys, i, p, &es);
      double y, yd;
      ehs_bar_state(&w->geom, es.x, es.xd, &y, &yd);
      m.ehs_q3_rad[p] = es.q3;
      m.ehs_q2_rad[p] = es.q2;
      m.ehs_y_m[p] = y;
      m.ehs_q3d_radps[p] = es.q3d;
      m.ehs_q2d_radps[p] = es.q2d;
      m.ehs_yd_mps[p] = yd;
    }
    dds_write(w->slots[i].wr_sens, &m);
  }
}

static uint64_t state_digest(const world *w) {
  return phys_digest(w->phys, 1469598103934665603ULL);
}

static void publish_truth(world *w) {
  uint64_t digest = state_digest(w);
  for (size_t i = 0; i < w->n; i++) {
    const slot *sl = &w->slots[i];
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
      phys_get_ehs_state(w->phys, i, p, &es);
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
    }
    m.state_digest = digest;
    m.loop_wall_s = w->loop_wall_s;
    m.physics_wall_s = w->physics_wall_s;
    dds_write(w->wr_truth, &m);
  }
}

/* ---- physics ----------------------------------------------------------- */

/* The EHS drives of cubesat i for one physics step.  A cubesat whose
 * brakes all hold (every port braked and at rest) is frozen: stepped as one
 * rigid body, exact for a braked cubesat and far cheaper than its links
 * (phys_freeze); any port commanded to move unfreezes it first. */
#define FREEZE_RATE 1e-5 /* [rad/s], [m/s]: joint rates below which a braked port is at rest */
static void step_ehs(world *w, size_t i, double dt) {
  slot *sl = &w->slots[i];
  if (sl->n_ehs == 0) return;
  int braked = 1, at_rest = 1;
  phys_ehs_state es[SCN_MAX_EHS_PORTS];
  for (int p = 0; p < sl->n_ehs; p++) {
    phys_get_ehs_state(w->phys, i, p, &es[p]);
    braked &= sl->ehs_applied[p].braked != 0;
    at_rest &= fabs(es[p].q3d) < FREEZE_RATE && fabs(es[p].q2d) < FREEZE_RATE &&
               fabs(es[p].xd) < FREEZE_RATE;
  }
  const int r = !braked ? phys_unfreeze(w->phys, i) : (at_rest ? phys_freeze(w->phys, i) : 0);
  if (r < 0) /* stays as it was, which is exact too, only slower */
    fprintf(stderr, "swarmdock-world: agent %d: %s links: %s\n", sl->id,
            braked ? "freezing" : "unfreezing", phys_strerror(r));
  if (phys_is_frozen(w->phys, i) == 1) {
    for (int p = 0; p < sl->n_ehs; p++) memset(&sl->ehs_out[p], 0, sizeof sl->ehs_out[p]);
    return;
  }
  for (int p = 0; p < sl->n_ehs; p++) {
    const ehs_act_joint j = {es[p].q3, es[p].q2, es[p].x, es[p].q3d, es[p].q2d, es[p].xd};
    ehs_act_step(&sl->ehs_as[p], &w->ehs_ap, &sl->ehs_applied[p], &j, dt, &sl->ehs_out[p]);
    const ehs_act_out *o = &sl->ehs_out[p];
    phys_set_ehs_effort(w->phys, i, p, o->tau3_total_Nm, o->tau2_total_Nm, o->f_x_N);
  }
}

static int step_tick(world *w) {
  const double dt = 1.0 / w->scn.physics_hz;
  double t0 = sdd_now_s();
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
    int r = phys_step(w->phys);
    if (r < 0) {
      fprintf(stderr, "swarmdock-world: physics step: %s\n", phys_strerror(r));
      return -1;
    }
  }
  w->physics_wall_s += sdd_now_s() - t0;
  return 0;
}

/* ---- the run ----------------------------------------------------------- */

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
    size_t joined = 0;
    for (size_t i = 0; i < w->n; i++) {
      slot *sl = &w->slots[i];
      if ((sl->state == SLOT_WAITING || may_rejoin(sl)) && sl->cmd_tick >= -1) sl->state = SLOT_LIVE;
      joined += sl->state == SLOT_LIVE;
    }
    if (joined == w->n) break;
    if (sdd_stop) return -1;
    if (sdd_now_s() - t0 > timeout) {
      for (size_t i = 0; i < w->n; i++)
        if (w->slots[i].state != SLOT_LIVE)
          fprintf(stderr, "swarmdock-world: agent %d did not join within %.0f s\n", w->slots[i].id,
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
    publish_sensors(w, 0);
    int r = 0;
    if (w->realtime)
      r = collect_realtime(w, t_loop0 + (double)w->tick / s->control_hz, tick_timeout);
    else if (L == 0)
      r = collect_lockstep(w, w->tick, tick_timeout);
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
    if (!w->realtime && L == 1) r = collect_lockstep(w, w->tick - 1, tick_timeout);
    w->loop_wall_s = sdd_now_s() - t_loop0;
    publish_truth(w);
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
  }
  if (w.phys) phys_destroy(w.phys);
  free(w.slots);
  free(w.scn_text);
  scn_free(&w.scn);
  sdd_close(&w.dds);
  return code;
}
