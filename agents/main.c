/* swarmdock-agent — the flight software of one cubesat.
 *
 *   parse the command line -> open DDS -> receive the Scenario and this
 *   agent's Plan -> init navigation and control -> announce (Command tick -1)
 *   -> per Sensors sample: navigation, guidance (the task's reference),
 *   control -> Command and AgentStatus for that tick -> on run end: close.
 *
 * Guidance here is the task list: each goto is a synchronised trapezoidal
 * or triangular profile (traj.h) from the previous target (or the initial
 * pose) to its target, starting at its t.  The reference is a function of
 * sim time and the plan only, so a restarted agent picks up the same
 * reference.  A goto is done when its profile has ended and the pose is
 * within its tolerances; with no task the agent holds its initial pose.
 */
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "att.h"
#include "ctrl.h"
#include "nav.h"
#include "scenario.h"
#include "sd_dds.h"
#include "traj.h"

#define EXIT_OK 0
#define EXIT_USAGE 2
#define EXIT_FAILED 3

/* One goto of the plan with its precomputed profile. */
typedef struct leg {
  traj_params tp;
  double tol_m, tol_rad;
} leg;

typedef struct agent {
  int32_t id;
  scn_scenario scn;
  const scn_agent *me;
  sdd_ctx dds;
  dds_entity_t ws, rd_scn, rd_plan, rd_sens, wr_cmd, wr_status, wr_event;
  leg *legs;
  size_t n_legs;
  size_t tasks_done;       /* legs [0, tasks_done) are done */
  long current;            /* leg in progress, -1 none */
  traj_params hold;        /* reference when no leg has started */
  nav_params np;
  nav_state ns;
  ctrl_params cp;
  ctrl_state cs;
  double dt_s;
} agent;

static volatile sig_atomic_t g_stop;
static dds_entity_t g_stop_gc;

static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
  if (g_stop_gc > 0) dds_set_guardcondition(g_stop_gc, true);
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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
  double t0 = now_s();
  int ret = -1;
  while (ret == -1 && !g_stop && now_s() - t0 < timeout_s) {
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

static int use_plan(agent *a, const void *sample) {
  const swarm_Plan *m = sample;
  if (m->agent != a->id) return -1;
  a->n_legs = m->tasks._length;
  a->legs = calloc(a->n_legs ? a->n_legs : 1, sizeof *a->legs);
  if (!a->legs) return -2;
  /* Each leg starts where the previous one ends (the initial pose first). */
  double p[3], q[4];
  memcpy(p, a->me->pose, sizeof p);
  att_quat_from_euler(&a->me->pose[3], q);
  for (size_t i = 0; i < a->n_legs; i++) {
    const swarm_Task *t = &m->tasks._buffer[i];
    leg *l = &a->legs[i];
    memcpy(l->tp.p0, p, sizeof p);
    memcpy(l->tp.q0, q, sizeof q);
    memcpy(l->tp.p1, t->pose, sizeof l->tp.p1);
    att_quat_from_euler(&t->pose[3], l->tp.q1);
    l->tp.t0_ns = t->t_ns;
    l->tp.T_ns = t->duration_ns;
    l->tp.profile = t->profile == 1 ? TRAJ_TRIANGULAR : TRAJ_TRAPEZOIDAL;
    l->tol_m = t->tolerance_m;
    l->tol_rad = t->tolerance_rad;
    memcpy(p, l->tp.p1, sizeof p);
    memcpy(q, l->tp.q1, sizeof q);
  }
  memcpy(a->hold.p0, a->me->pose, sizeof a->hold.p0);
  memcpy(a->hold.p1, a->me->pose, sizeof a->hold.p1);
  att_quat_from_euler(&a->me->pose[3], a->hold.q0);
  memcpy(a->hold.q1, a->hold.q0, sizeof a->hold.q1);
  a->hold.t0_ns = 0;
  a->hold.T_ns = 1;
  a->hold.profile = TRAJ_TRAPEZOIDAL;
  return 0;
}

static void event(agent *a, const swarm_Sensors *s, const char *kind, const char *fmt, size_t task) {
  char detail[96];
  snprintf(detail, sizeof detail, fmt, task);
  sdd_event(a->wr_event, s->tick, s->t_ns, kind, a->id, detail);
}

/* Guidance: the leg in force at t (the newest started), its reference, and
 * the done bookkeeping.  Returns the reference parameters to follow. */
static const traj_params *guidance(agent *a, const swarm_Sensors *s, const nav_estimate *e,
                                   traj_ref *ref) {
  long cur = -1;
  for (size_t i = 0; i < a->n_legs; i++)
    if (a->legs[i].tp.t0_ns <= s->t_ns) cur = (long)i;
  if (cur != a->current) {
    /* A newer leg supersedes the older ones (also after a restart). */
    for (long i = a->current + 1; i <= cur; i++) {
      if (i < cur && (size_t)i >= a->tasks_done) a->tasks_done = (size_t)i + 1;
      event(a, s, "task_started", "task %zu", (size_t)i);
    }
    a->current = cur;
  }
  const traj_params *tp = cur >= 0 ? &a->legs[cur].tp : &a->hold;
  traj_eval(tp, s->t_ns, ref);
  if (cur >= 0 && (size_t)cur >= a->tasks_done && ref->done) {
    double dp[3] = {ref->p[0] - e->r[0], ref->p[1] - e->r[1], ref->p[2] - e->r[2]};
    if (vec_norm(dp) <= a->legs[cur].tol_m && att_error_angle(ref->q, e->q) <= a->legs[cur].tol_rad) {
      a->tasks_done = (size_t)cur + 1;
      event(a, s, "task_done", "task %zu", (size_t)cur);
    }
  }
  return tp;
}

static void tick(agent *a, const swarm_Sensors *s) {
  nav_sample ns;
  memset(&ns, 0, sizeof ns);
  memcpy(ns.r, s->r_LVLH, sizeof ns.r);
  memcpy(ns.v, s->v_LVLH, sizeof ns.v);
  memcpy(ns.q, s->q_LVLH_B, sizeof ns.q);
  memcpy(ns.w_B, s->omega_B, sizeof ns.w_B);
  ns.t_ns = s->t_ns;
  ns.valid = 1;
  nav_estimate e;
  int nav_ok = nav_step(&a->ns, &a->np, &ns, &e, s->t_ns) >= 0 && e.valid;

  swarm_Command c;
  memset(&c, 0, sizeof c);
  c.agent = a->id;
  c.tick = s->tick;
  c.t_ns = s->t_ns;
  traj_ref ref;
  memset(&ref, 0, sizeof ref);
  if (nav_ok) {
    guidance(a, s, &e, &ref);
    if (!a->me->free_drift) {
      ctrl_meas m;
      memcpy(m.r, e.r, sizeof m.r);
      memcpy(m.v, e.v, sizeof m.v);
      memcpy(m.q, e.q, sizeof m.q);
      memcpy(m.w_B, e.w_B, sizeof m.w_B);
      ctrl_out o;
      ctrl_step(&a->cs, &a->cp, &ref, &m, a->dt_s, &o);
      memcpy(c.force_B, o.force_B, sizeof c.force_B);
      memcpy(c.torque_B, o.torque_B, sizeof c.torque_B);
    }
  }
  c.tasks_done = (int32_t)a->tasks_done;
  dds_write(a->wr_cmd, &c);

  swarm_AgentStatus st;
  memset(&st, 0, sizeof st);
  st.agent = a->id;
  st.tick = s->tick;
  st.t_ns = s->t_ns;
  st.mode = a->me->free_drift ? 2 : a->current >= 0 ? 1 : 0;
  st.task_index = (int32_t)a->current;
  st.tasks_done = (int32_t)a->tasks_done;
  if (nav_ok) {
    memcpy(st.r_est_LVLH, e.r, sizeof st.r_est_LVLH);
    memcpy(st.v_est_LVLH, e.v, sizeof st.v_est_LVLH);
    memcpy(st.q_est_LVLH_B, e.q, sizeof st.q_est_LVLH_B);
    double dp[3] = {ref.p[0] - e.r[0], ref.p[1] - e.r[1], ref.p[2] - e.r[2]};
    st.pos_error_m = vec_norm(dp);
    st.att_error_rad = att_error_angle(ref.q, e.q);
  }
  dds_write(a->wr_status, &st);
}

static int setup_control(agent *a) {
  const scn_scenario *s = &a->scn;
  if (s->navigation != SCN_NAV_TRUTH) {
    fprintf(stderr, "swarmdock-agent %d: navigation: only `truth` is implemented\n", a->id);
    return -1;
  }
  a->np.mode = NAV_TRUTH;
  if (nav_init(&a->ns, &a->np) < 0) return -1;
  double mass, com[3], I[3][3];
  scn_mass_properties(&s->vehicle, a->me->ehs_ports, &mass, com, I);
  a->dt_s = 1.0 / s->control_hz;
  ctrl_default_params(&a->cp, mass, I, s->vehicle.thrust_max_N, s->vehicle.torque_max_Nm,
                      (double)s->control_hz);
  ctrl_reset(&a->cs);
  a->current = -1;
  return 0;
}

/* Answer every Sensors sample until the world ends the run. */
static int loop(agent *a) {
  dds_entity_t rc = dds_create_readcondition(a->rd_sens, DDS_ANY_STATE);
  dds_waitset_attach(a->ws, rc, rc);
  int64_t last = -1;
  int ret = 0;
  while (!g_stop) {
    if (last < 0) {
      /* Announce until the first sample: Command is volatile, so a hello
       * written before the world's reader matched would be lost.  The world
       * counts agents by the id in this command. */
      swarm_Command hello;
      memset(&hello, 0, sizeof hello);
      hello.agent = a->id;
      hello.tick = -1;
      dds_write(a->wr_cmd, &hello);
    }
    dds_waitset_wait(a->ws, NULL, 0, last < 0 ? DDS_MSECS(250) : DDS_SECS(1));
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
  g_stop_gc = dds_create_guardcondition(a.dds.participant);
  dds_waitset_attach(a.ws, g_stop_gc, 0);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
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
    code = loop(&a) == 0 ? EXIT_OK : EXIT_FAILED;
    dds_wait_for_acks(a.wr_event, DDS_SECS(5));
  } else if (!g_stop) {
    fprintf(stderr, "swarmdock-agent %d: no usable Scenario/Plan\n", a.id);
  } else {
    code = EXIT_OK;
  }
  nav_fini(&a.ns);
  free(a.legs);
  scn_free(&a.scn);
  sdd_close(&a.dds);
  return code;
}
