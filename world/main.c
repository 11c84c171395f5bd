/* swarmdock-world — owns truth: steps the multibody system in lockstep
 * with the agents (docs/architecture.md, "The tick protocol").
 *
 *   parse the command line -> open DDS -> receive the Scenario -> build the
 *   world (build.h) -> wait for the recorder and for every agent -> tick
 *   loop -> announce the end -> wait for acknowledgements -> close.
 *
 * Tick k (latency L = command_latency_ticks):
 *   publish Link(k - 1) (k > 0, when the agents read it), then Sensors(k)
 *   of every agent;
 *   L = 0: collect Command(k) and AgentStatus(k) from every live agent,
 *          step tick k with the commands;
 *   L = 1: step tick k with Command(k - 1) (safe at k = 0) while the agents
 *          compute Command(k), then collect Command(k) and AgentStatus(k);
 *   publish Truth(k + 1).
 * Sensors(k + 1) is published only once Command(k) is in: no agent misses a
 * tick, no command is overwritten before it is applied.  Who is live and
 * which command applies is the roster's (roster.h), a tick's physics the
 * plant's (plant.h, effect.h), what is told the sampling's (sample.h), the
 * fault schedule's ticks and drops wfault's (wfault.h), the physical
 * faults' models fapply's (fapply.h); this file moves
 * samples between DDS and them (wcodec.h), keeps the delayed samples
 * (Sensors, AgentStatus; commands are the roster's) and holds a tick for an
 * agent due back from a process fault.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "build.h"
#include "wcodec.h"
#include "effect.h"
#include "fapply.h"
#include "plant.h"
#include "roster.h"
#include "sample.h"
#include "scenario.h"
#include "sd_build.h"
#include "sd_dds.h"
#include "wev.h"
#include "wfault.h"
#include "wreplan.h"
#include "wring.h"

enum { EXIT_OK = 0, EXIT_USAGE = 2, EXIT_FAILED = 3 };
typedef struct world {
  scn_scenario scn;
  sdd_ctx dds;
  dds_entity_t rd_cmd, rd_scn, wr_truth, wr_event, ws, rd_status, wr_link; /* Link: status in */
  dds_entity_t *wr_sens;           /* [n] Sensors writer in each agent's partition */
  swarm_AgentStatus *status;       /* [n] each agent's newest AgentStatus (relayed in Link) */
  swarm_AgentStatus *link_buf;     /* [n] the Link sample's sequence */
  wbuild b;                        /* the physics and every module's parameters */
  roster ro;                       /* the modules' states (roster.h, plant.h, ...) */
  plant pl;
  eff ef;
  sample sm;
  wfault wf;                       /* the fault schedule */
  wring sens_past;                 /* each agent's past Sensors under a sensors delay */
  wring status_past;               /* ... AgentStatus under a status delay */
  swarm_AgentStatus *link_last;    /* [n] the status last relayed in a Link (tick -2 none) */
  unsigned char *out_told;         /* [n] its RUN_OUT Sensors is written */
  /* re-plans (wreplan.h): the announcement, the Plans and the acknowledgements */
  wrp_state rp;
  dds_entity_t rd_plan;            /* every agent's Plan (formation only) */
  int32_t *plan_rev;               /* [n] the revision of each agent's newest Plan */
  int32_t *plan_tasks;             /* [n] its task count */
  int32_t *ack_rev;                /* [n] the newest AgentStatus.plan_rev of each agent */
  unsigned char *out_now;          /* [n] this tick's out (wrp_step's input) */
  unsigned char *released;         /* [n] re-planned out, to release when the plan is in force */
  int64_t hold_tick;               /* the due tick held for an agent's return, -1 none */
  double hold_t0_s;                /* [s] wall clock when that hold began */
  int ready;                       /* every module initialised */
  wev_sink sink;                   /* the modules' events onto the Event topic */
  int64_t tick;
  int realtime;
  char scn_build[SD_BUILD_ID_LEN]; /* the orchestrator's build identity (Scenario.build) */
  char refused[384];               /* a process of another build: what and who, "" none */
  int32_t refused_agent;           /* its agent id, 0 the orchestrator */
  /* [s] wall time: the stepping loop, and (beside the physics, pl.wall_s)
   * Sensors (sampling and writes), waiting for and taking Commands, Truth */
  double loop_wall_s, wall_sensors_s, wall_collect_s, wall_truth_s;
} world;

#define WAIT_SLICE DDS_MSECS(100) /* so sdd_stop is seen promptly */

/* Sim time of a tick, exact for any control_hz (tick * 1e9 fits int64 for
 * any duration the scenario allows). */
static int64_t t_ns_of(const world *w, int64_t tick) {
  return tick * 1000000000LL / (int64_t)w->scn.control_hz;
}

static void emit(void *ctx, const wev *e) {
  world *w = ctx;
  const char *kind = wcodec_event_kind(e->kind);
  if (e->pair)
    sdd_event_pair(w->wr_event, w->tick, t_ns_of(w, w->tick), kind, e->agent, e->port, e->peer,
                   e->peer_port, e->detail);
  else
    sdd_event(w->wr_event, w->tick, t_ns_of(w, w->tick), kind, e->agent, e->detail);
}

static void warn(const char *line) { fprintf(stderr, "swarmdock-world: %s\n", line); }

static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock-world [--domain D] [--tag T] [--realtime] [--help] [--version]\n"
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
        snprintf(w->scn_build, sizeof w->scn_build, "%s", m->build ? m->build : "");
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

/* The history the delay faults need: per agent with a sensors (status)
 * delay, its last d + 1 Sensors (AgentStatus). */
static int fault_rings(world *w) {
  const size_t n = w->b.n, cap = n > 0 ? n : 1;
  int *ds = calloc(cap, sizeof *ds), *dt = calloc(cap, sizeof *dt);
  w->link_last = calloc(cap, sizeof *w->link_last);
  w->out_told = calloc(cap, sizeof *w->out_told);
  int r = ds && dt && w->link_last && w->out_told ? 0 : -1;
  for (size_t i = 0; r == 0 && i < n; i++) {
    const int d_s = wfault_max_delay_ticks(&w->wf, i, SCN_TOPIC_SENSORS);
    const int d_t = wfault_max_delay_ticks(&w->wf, i, SCN_TOPIC_STATUS);
    ds[i] = d_s > 0 ? d_s + 1 : 0;
    dt[i] = d_t > 0 ? d_t + 1 : 0;
    w->link_last[i].tick = -2;
  }
  if (r == 0) r = wring_init(&w->sens_past, n, ds, sizeof(sample_sens_out));
  if (r == 0) r = wring_init(&w->status_past, n, dt, sizeof(swarm_AgentStatus));
  free(ds);
  free(dt);
  w->hold_tick = -1;
  return r;
}

/* The world from the scenario: the bodies, the modules, a Sensors writer
 * per agent. */
static int start(world *w) {
  char why[256];
  int r = wbuild_init(&w->b, &w->scn, why, sizeof why);
  if (r < 0) {
    fprintf(stderr, "swarmdock-world: build: %s\n", why);
    return -1;
  }
  w->b.roster.realtime = w->realtime;
  const size_t n = w->b.n, cap = n > 0 ? n : 1;
  w->wr_sens = calloc(cap, sizeof *w->wr_sens);
  w->status = calloc(cap, sizeof *w->status);
  w->link_buf = calloc(cap, sizeof *w->link_buf);
  const char *failed = !w->wr_sens || !w->status || !w->link_buf ? "out of memory" : NULL;
  if (!failed && (r = roster_init(&w->ro, &w->b.roster)) < 0) failed = roster_strerror(r);
  if (!failed && (r = plant_init(&w->pl, &w->b.plant)) < 0) failed = plant_strerror(r);
  if (!failed && eff_init(&w->ef, &w->b.effect) < 0) failed = w->ef.why;
  if (!failed && (r = sample_init(&w->sm, &w->b.sample)) < 0) failed = w->sm.why;
  if (!failed && (r = wfault_init(&w->wf, &w->scn)) < 0) failed = wfault_strerror(r);
  if (!failed && fault_rings(w) < 0) failed = "out of memory";
  long pf = failed ? -1 : wfault_first_process(&w->wf);
  if (pf >= 0 && w->realtime) {
    /* the hold that makes a process fault reproducible is lockstep's */
    snprintf(why, sizeof why, "faults[%ld]: a %s fault needs lockstep (--realtime cannot hold a tick for the agent's return)",
             pf, scn_fault_kind_name(w->scn.faults[pf].kind));
    failed = why;
  }
  for (size_t i = 0; !failed && i < n; i++)
    if ((w->wr_sens[i] = sdd_sensors_writer(&w->dds, w->ro.agent[i].id)) < 0) {
      snprintf(why, sizeof why, "agent %d: Sensors writer: %s", w->ro.agent[i].id,
               dds_strretcode(w->wr_sens[i]));
      failed = why;
    }
  if (failed) fprintf(stderr, "swarmdock-world: %s\n", failed);
  w->ready = !failed;
  return failed ? -1 : 0;
}

/* ---- commands and statuses -------------------------------------------- */

/* One build per run (determinism assumes it): a process of another build
 * than the world's, the orchestrator (0) or an agent's hello, is refused:
 * the first one is kept in w->refused. */
static void check_build(world *w, int32_t agent, const char *build) {
  char why[160];
  if (w->refused[0] || sd_build_same(build, why, sizeof why)) return;
  char who[32] = "the orchestrator";
  if (agent) snprintf(who, sizeof who, "agent %d", agent);
  snprintf(w->refused, sizeof w->refused, "%s is of another build than the world (%s): one build per run", who, why);
  w->refused_agent = agent;
}

/* Every pending Command sample into the roster (newest per agent, deaths,
 * strangers); a hello of another build is refused (check_build) instead. */
static void take_commands(world *w) {
  enum { MAXS = 64 };
  void *buf[MAXS] = {NULL};
  dds_sample_info_t si[MAXS];
  int n;
  while ((n = dds_take(w->rd_cmd, buf, si, MAXS, MAXS)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_Command *c = buf[i];
      roster_sample in;
      memset(&in, 0, sizeof in);
      in.agent = c->agent;
      in.valid = si[i].valid_data;
      in.alive = si[i].instance_state == DDS_IST_ALIVE;
      in.tick = c->tick;
      in.writer = si[i].publication_handle;
      in.now_s = sdd_now_s();
      if (in.valid && c->tick == -1) {
        check_build(w, c->agent, c->build);
        if (w->refused[0]) continue;
      }
      if (in.valid) wcodec_command(c, &in.cmd, &in.tasks_done);
      roster_command(&w->ro, &w->b.roster, &in, &w->sink);
    }
    dds_return_loan(w->rd_cmd, buf, n);
  }
}

/* Every pending AgentStatus: the newest per agent (for Link). */
static void take_statuses(world *w) {
  if (!w->b.roster.link_on) return;
  enum { MAXS = 64 };
  void *buf[MAXS] = {NULL};
  dds_sample_info_t si[MAXS];
  int n;
  while ((n = dds_take(w->rd_status, buf, si, MAXS, MAXS)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_AgentStatus *m = buf[i];
      /* a plan's acknowledgement, whatever the tick (it comes as the last
       * status written again) */
      const size_t ai = si[i].valid_data ? roster_index(&w->ro, m->agent) : w->ro.n;
      if (ai < w->ro.n && w->ack_rev && m->plan_rev > w->ack_rev[ai]) w->ack_rev[ai] = m->plan_rev;
      const long k = roster_status(&w->ro, m->agent, si[i].valid_data, m->tick);
      if (k < 0) continue;
      w->status[k] = *m;
      wring_put(&w->status_past, (size_t)k, m->tick, m);
    }
    dds_return_loan(w->rd_status, buf, n);
  }
}

/* Link of tick k (before Sensors of k + 1): every live agent's status of
 * tick k, in agent-id order (idl/swarm.idl); in realtime mode each one's
 * newest instead (the agents' ticks lag as they may). */
static void publish_link(world *w, int64_t k) {
  if (!w->b.roster.link_on) return;
  take_statuses(w);
  swarm_Link m;
  memset(&m, 0, sizeof m);
  m.tick = k;
  m.t_ns = t_ns_of(w, k);
  uint32_t n = 0;
  for (size_t i = 0; i < w->ro.n; i++) {
    const roster_agent *a = &w->ro.agent[i];
    if (a->state != ROSTER_LIVE) continue;
    const swarm_AgentStatus *st = NULL;
    const int d = wfault_delay_ticks_at(&w->wf, i, SCN_TOPIC_STATUS, k);
    if (d > 0) /* its status of tick k - d, absent when there is none */
      st = wring_get(&w->status_past, i, k - d);
    else if (a->status_tick == k || (w->realtime && a->status_tick >= 0))
      st = &w->status[i];
    /* dropped: the partners keep what they had, the status last relayed */
    if (st != NULL && wfault_dropped_at(&w->wf, i, SCN_TOPIC_STATUS, k))
      st = w->link_last[i].tick >= 0 ? &w->link_last[i] : NULL;
    if (st == NULL) continue;
    w->link_buf[n++] = *st;
    w->link_last[i] = *st;
  }
  m.status._buffer = w->link_buf;
  m.status._length = n;
  m.status._maximum = n;
  m.status._release = false;
  dds_write(w->wr_link, &m);
}

/* An agent due back at tick `due` is awaited: the hold of that tick
 * began now unless it began before.  -2 (with one line naming the agent)
 * once the hold has lasted timeouts.startup_s, else 0. */
static int hold(world *w, size_t i, const char *what) {
  const roster_agent *a = &w->ro.agent[i];
  const double now = sdd_now_s(), limit = w->scn.timeouts.startup_s;
  if (w->hold_tick != a->back_tick) {
    w->hold_tick = a->back_tick;
    w->hold_t0_s = now;
  }
  if (now - w->hold_t0_s <= limit) return 0;
  fprintf(stderr, "swarmdock-world: agent %d not back within %.0f s at tick %" PRId64 ": %s\n", a->id,
          limit, a->back_tick, what);
  return -2;
}

/* Every Plan sample: each agent's newest revision and its task count. */
static void take_plans(world *w) {
  void *buf[8] = {NULL};
  dds_sample_info_t si[8];
  int n;
  while ((n = dds_take(w->rd_plan, buf, si, 8, 8)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_Plan *m = buf[i];
      const size_t k = si[i].valid_data ? roster_index(&w->ro, m->agent) : w->ro.n;
      if (k >= w->ro.n || m->revision < w->plan_rev[k]) continue;
      w->plan_rev[k] = m->revision;
      w->plan_tasks[k] = (int32_t)m->tasks._length;
    }
    dds_return_loan(w->rd_plan, buf, n);
  }
}

/* The tick's out agents into the re-plan watch (wreplan.h); a re-plan due
 * is announced (replan_due) at this tick.  Out: lost, or taken out by a
 * process fault.  An agent whose status says it cannot finish is the same
 * input (it would be set here). */
static void replan_watch(world *w) {
  if (!w->rp.on) return;
  for (size_t i = 0; i < w->ro.n; i++) {
    const roster_agent_state st = w->ro.agent[i].state;
    w->out_now[i] = st == ROSTER_LOST || st == ROSTER_OUT;
  }
  if (!wrp_step(&w->rp, w->tick, w->out_now)) return;
  char ids[200] = "";
  size_t len = 0;
  for (size_t i = 0; i < w->ro.n && len + 16 < sizeof ids; i++) {
    if (!w->rp.due[i]) continue;
    w->released[i] = 1;
    len += (size_t)snprintf(ids + len, sizeof ids - len, "%s%d", len ? "," : "", w->ro.agent[i].id);
  }
  wev_emitf(&w->sink, WEV_REPLAN_DUE, 0, "revision=%d state_tick=%" PRId64 " effect_tick=%" PRId64 " out=%s",
            (int)w->rp.revision, w->tick, w->rp.effect_tick, ids);
}

/* Before the effect tick's Link and Sensors: hold until the orchestrator's
 * Plans of the revision are in and every live agent has acknowledged it
 * (AgentStatus.plan_rev), so every agent flies it from the same tick; then
 * the agents re-planned out are released and the task counts are the new
 * plan's.  0, -1 interrupted, -2 not acknowledged within
 * timeouts.startup_s (one line names the agent). */
static int hold_replan(world *w) {
  if (!w->rp.on || w->rp.effect_tick != w->tick) return 0;
  const int32_t rev = w->rp.revision;
  const double t0 = sdd_now_s(), limit = w->scn.timeouts.startup_s;
  for (;;) {
    take_commands(w);
    take_statuses(w);
    take_plans(w);
    size_t missing = w->ro.n;
    const char *what = "";
    for (size_t i = 0; i < w->ro.n && missing == w->ro.n; i++) {
      if (w->plan_rev[i] < rev) {
        missing = i;
        what = "no Plan of the revision from the orchestrator";
      } else if (w->ro.agent[i].state == ROSTER_LIVE && w->ack_rev[i] < rev) {
        missing = i;
        what = "no acknowledgement in its AgentStatus";
      }
    }
    if (missing == w->ro.n) break;
    if (sdd_stop) return -1;
    if (sdd_now_s() - t0 > limit) {
      fprintf(stderr, "swarmdock-world: re-plan revision %d not in force within %.0f s at tick %" PRId64
              ": agent %d: %s\n", (int)rev, limit, w->tick, w->ro.agent[missing].id, what);
      return -2;
    }
    dds_waitset_wait(w->ws, NULL, 0, DDS_MSECS(20));
  }
  size_t live = 0;
  for (size_t i = 0; i < w->ro.n; i++) {
    w->b.roster_agent[i].n_tasks = (size_t)w->plan_tasks[i];
    if (w->released[i]) roster_release(&w->ro, i);
    live += w->ro.agent[i].state == ROSTER_LIVE;
  }
  wev_emitf(&w->sink, WEV_REPLAN_IN_FORCE, 0, "revision=%d acknowledged by %zu live agents", (int)rev, live);
  return 0;
}

/* Before a tick's Sensors: an agent due back from a kill says hello from
 * its fresh process first (a Sensors sample written before its reader
 * matched would still reach it, but its answer could be lost).  0, -1
 * interrupted, -2 not back within timeouts.startup_s. */
static int hold_restarts(world *w) {
  for (;;) {
    take_commands(w);
    take_statuses(w);
    if (w->refused[0]) return -3;
    const size_t i = roster_awaited_hello(&w->ro, &w->b.roster);
    if (i >= w->ro.n) return 0;
    if (sdd_stop) return -1;
    if (hold(w, i, "no hello from a restarted process") < 0) return -2;
    dds_waitset_wait(w->ws, NULL, 0, WAIT_SLICE);
  }
}

/* Lockstep: block until every live agent has its command for tick `need`
 * (or is declared lost) and every agent due back by `need` is back.
 * Returns -1 when interrupted, -2 when an agent due back is not back within
 * timeouts.startup_s. */
static int collect_lockstep(world *w, int64_t need, double tick_timeout_s) {
  double t0 = sdd_now_s();
  for (;;) {
    take_commands(w);
    take_statuses(w);
    if (roster_lockstep(&w->ro, &w->b.roster, need, &w->sink)) return 0;
    if (sdd_stop) return -1;
    double waited = sdd_now_s() - t0;
    if (waited >= tick_timeout_s) {
      roster_timeout(&w->ro, &w->b.roster, need, &w->sink);
      const size_t i = roster_awaited(&w->ro, &w->b.roster, need);
      if (i >= w->ro.n) return 0;
      if (hold(w, i, w->ro.agent[i].back_restart ? "no command from the restarted process"
                                                 : "no command after the hang") < 0)
        return -2;
    }
    dds_duration_t left = (dds_duration_t)((tick_timeout_s - waited) * 1e9) + 1;
    dds_waitset_wait(w->ws, NULL, 0, left > 0 && left < WAIT_SLICE ? left : WAIT_SLICE);
  }
}

/* Realtime: wait until the wall clock reaches `deadline`, keeping the newest
 * commands (the roster loses the silent and takes back the heard). */
static int collect_realtime(world *w, double deadline) {
  for (;;) {
    take_commands(w);
    take_statuses(w); /* (else their read condition keeps the wait from waiting) */
    double t = sdd_now_s();
    roster_realtime(&w->ro, &w->b.roster, t, &w->sink);
    if (sdd_stop) return -1;
    if (t >= deadline) return 0;
    dds_duration_t left = (dds_duration_t)((deadline - t) * 1e9) + 1;
    dds_waitset_wait(w->ws, NULL, 0, left < WAIT_SLICE ? left : WAIT_SLICE);
  }
}

/* ---- publishing and stepping ------------------------------------------- */

/* Every agent's Sensors of the tick (ended: the RUN_ENDED ones).  The
 * sensors sample every agent every tick, whatever its faults, so no fault
 * shifts any noise stream.  An agent out gets one RUN_OUT sample, then
 * none; a dropped sample carries no measurement; a delayed one those of
 * its tick minus the delay (none before tick 0). */
static void publish_sensors(world *w, int ended) {
  const sample_in in = {w->b.phys, &w->ef, &w->pl, w->tick, t_ns_of(w, w->tick)};
  const int measure = sample_begin(&w->sm, &w->b.sample, &in);
  for (size_t i = 0; i < w->ro.n; i++) {
    sample_sens_out s;
    if (sample_sensors(&w->sm, &w->b.sample, &in, i, measure, &s) < 0)
      fprintf(stderr, "swarmdock-world: %s\n", w->sm.why);
    swarm_Sensors m;
    swarm_VisionTarget vis[SENS_VISION_MAX];
    const int32_t id = w->ro.agent[i].id;
    const int64_t t_ns = t_ns_of(w, w->tick);
    if (ended) {
      wcodec_sensors(&m, id, w->tick, t_ns, 1, &s, vis);
      dds_write(w->wr_sens[i], &m);
      continue;
    }
    wring_put(&w->sens_past, i, w->tick, &s);
    if (w->ro.agent[i].state == ROSTER_OUT) {
      if (!w->out_told[i]) {
        wcodec_sensors_empty(&m, id, w->tick, t_ns, 1);
        dds_write(w->wr_sens[i], &m);
        w->out_told[i] = 1;
      }
      continue;
    }
    w->out_told[i] = 0;
    const sample_sens_out *use = &s;
    const int d = wfault_delay_ticks(&w->wf, i, SCN_TOPIC_SENSORS);
    if (d > 0) use = wring_get(&w->sens_past, i, w->tick - d);
    if (use == NULL || wfault_dropped(&w->wf, i, SCN_TOPIC_SENSORS))
      wcodec_sensors_empty(&m, id, w->tick, t_ns, 0);
    else
      wcodec_sensors(&m, id, w->tick, t_ns, 0, use, vis);
    dds_write(w->wr_sens[i], &m);
  }
}

static void publish_truth(world *w) { /* once per tick (it ends the tick's latch impulses) */
  const uint64_t digest = wfault_digest(
      &w->wf, sample_digest(&w->sm, eff_digest(&w->ef, plant_digest(&w->pl, phys_digest(
                                                            w->b.phys, 1469598103934665603ULL)))));
  const sample_in in = {w->b.phys, &w->ef, &w->pl, w->tick, t_ns_of(w, w->tick)};
  for (size_t i = 0; i < w->ro.n; i++) {
    sample_truth_out t;
    sample_truth(&w->sm, &w->b.sample, &in, i, &t);
    swarm_Truth m;
    wcodec_truth(&m, w->ro.agent[i].id, w->tick, t_ns_of(w, w->tick),
                w->ro.agent[i].state == ROSTER_LIVE, &t, digest, w->loop_wall_s, w->pl.wall_s);
    dds_write(w->wr_truth, &m);
  }
  eff_tick_reset(&w->ef);
}

static int step_tick(world *w) {
  const plant_in in = {w->b.phys, w->ro.applied, &w->ef, &w->b.effect, t_ns_of(w, w->tick),
                       t_ns_of(w, w->tick + 1)};
  const plant_out out = {&w->sink, warn};
  if (plant_step(&w->pl, &w->b.plant, &in, &out) < 0) {
    fprintf(stderr, "swarmdock-world: %s\n", w->pl.why);
    return -1;
  }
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

static int wait_for_agents(world *w) {
  double t0 = sdd_now_s();
  const double timeout = w->scn.timeouts.startup_s;
  check_build(w, 0, w->scn_build);
  for (;;) {
    take_commands(w);
    take_statuses(w);
    if (w->refused[0]) return -3;
    if (roster_join(&w->ro, &w->b.roster)) break;
    if (sdd_stop) return -1;
    if (sdd_now_s() - t0 > timeout) {
      size_t joined = 0;
      for (size_t i = 0; i < w->ro.n; i++) {
        const roster_agent *a = &w->ro.agent[i];
        joined += a->state == ROSTER_LIVE;
        if (a->state != ROSTER_LIVE)
          fprintf(stderr, "swarmdock-world: agent %d did not join within %.0f s\n", a->id, timeout);
      }
      for (size_t i = 0; joined == w->ro.n && i < w->ro.n; i++)
        if (w->ro.agent[i].status_tick < -1)
          fprintf(stderr, "swarmdock-world: agent %d: no AgentStatus within %.0f s\n",
                  w->ro.agent[i].id, timeout);
      return -2;
    }
    dds_waitset_wait(w->ws, NULL, 0, DDS_MSECS(100));
  }
  roster_joined(&w->ro, &w->sink);
  return 0;
}

/* The fault schedule at the tick: its events, the process faults into the
 * roster, the physical faults (sensor, actuator, magnet, release) into the
 * models that own them (fapply.h).  -1 when a model refuses one (the
 * parser checked it: a bug, said in one line). */
static int fault_tick(world *w) {
  wfault_step(&w->wf, &w->scn, w->tick, &w->sink);
  const fapply_world fw = {&w->pl, &w->ef, &w->b.effect, &w->sm, w->b.phys, &w->sink};
  for (size_t c = 0; c < w->wf.n_changes; c++) {
    const wfault_change *ch = &w->wf.changes[c];
    const scn_fault *f = &w->scn.faults[ch->fault];
    int64_t back;
    int restart;
    if (wfault_process(&w->wf, ch->fault, &back, &restart)) {
      if (ch->on)
        roster_out(&w->ro, ch->agent, (long)ch->fault, back, restart);
      else
        roster_back(&w->ro, ch->agent, (long)ch->fault);
    } else if (f->kind == SCN_FAULT_SENSOR || f->kind == SCN_FAULT_ACTUATOR ||
               f->kind == SCN_FAULT_MAGNET || f->kind == SCN_FAULT_RELEASE) {
      char why[256];
      if (fapply_set(&fw, ch->agent, f, ch->on, t_ns_of(w, w->tick), why, sizeof why) < 0) {
        fprintf(stderr, "swarmdock-world: faults[%zu]: %s\n", ch->fault, why);
        return -1;
      }
    }
  }
  replan_watch(w);
  return 0;
}

/* The command faults for the commands of tick `need` (lockstep): a delay
 * takes that of need - d, a drop the command of that tick (its own tick's
 * draw); realtime: this tick's. */
static void command_faults(world *w, int64_t need) {
  if (w->wf.n == 0) return;
  for (size_t i = 0; i < w->ro.n; i++) {
    const int d = wfault_delay_ticks(&w->wf, i, SCN_TOPIC_COMMAND);
    const int dropped = w->realtime ? wfault_dropped(&w->wf, i, SCN_TOPIC_COMMAND)
                                    : wfault_dropped_at(&w->wf, i, SCN_TOPIC_COMMAND, need - d);
    roster_cmd_faults(&w->ro, i, d, dropped);
  }
}

static int run(world *w, const char **reason) {
  const scn_scenario *s = &w->scn;
  const int64_t L = s->command_latency_ticks;
  const int64_t end_tick = (int64_t)llround(s->duration_s * s->control_hz);
  const double tick_timeout = s->timeouts.tick_s;
  const double t_loop0 = sdd_now_s();
  roster_start(&w->ro, t_loop0);
  *reason = "duration reached";
  w->tick = 0;
  if (fault_tick(w) < 0) {
    *reason = "physics failure";
    return -1;
  }
  publish_truth(w);
  int r = 0;
  for (;;) {
    r = hold_restarts(w);
    if (r == 0) r = hold_replan(w);
    if (r < 0) break; /* -1 interrupted, -2 an agent not back or a re-plan not acknowledged */
    double tp = sdd_now_s();
    if (w->tick > 0) publish_link(w, w->tick - 1);
    publish_sensors(w, 0);
    double tq = sdd_now_s();
    w->wall_sensors_s += tq - tp;
    if (w->realtime)
      r = collect_realtime(w, t_loop0 + (double)w->tick / s->control_hz);
    else if (L == 0)
      r = collect_lockstep(w, w->tick, tick_timeout);
    w->wall_collect_s += sdd_now_s() - tq;
    if (r < 0) break;
    if (L == 0 && roster_success(&w->ro, &w->b.roster)) {
      *reason = "success";
      break;
    }
    if (w->tick >= end_tick) break;
    command_faults(w, w->tick - L);
    roster_choose(&w->ro, &w->b.roster, w->tick - L, w->tick, &w->sink);
    if (step_tick(w) < 0) {
      *reason = "physics failure";
      return -1;
    }
    w->tick++;
    /* with L = 1, the answers to Sensors(k - 1) before tick k's faults:
     * an agent a process fault takes out at k answered k - 1 as any live
     * agent (the world waits for it), so its kill or stop, which the
     * orchestrator makes on tick k's fault_injected, cannot land before or
     * after that answer depending on timing */
    tq = sdd_now_s();
    if (!w->realtime && L == 1) r = collect_lockstep(w, w->tick - 1, tick_timeout);
    tp = sdd_now_s();
    w->wall_collect_s += tp - tq;
    if (fault_tick(w) < 0) {
      *reason = "physics failure";
      return -1;
    }
    w->loop_wall_s = tp - t_loop0;
    publish_truth(w);
    w->wall_truth_s += sdd_now_s() - tp;
    if (r < 0) break;
    if (L == 1 && roster_success(&w->ro, &w->b.roster)) {
      *reason = "success";
      break;
    }
  }
  w->loop_wall_s = sdd_now_s() - t_loop0;
  if (r == -2 || r == -3) { /* an agent not back from a process fault within startup_s, or refused */
    *reason = "startup failed";
    return -1;
  }
  if (sdd_stop) *reason = "interrupted";
  return 0;
}

/* The log's last lines: how the run ended and where the loop's wall time
 * went. */
static void report(const world *w, const char *reason) {
  fprintf(stderr, "swarmdock-world: %s at tick %" PRId64 " (%.3f s of sim time, loop %.3f s wall)\n",
          reason, w->tick, (double)t_ns_of(w, w->tick) * 1e-9, w->loop_wall_s);
  if (w->tick <= 0) return;
  const double us = 1e6 / (double)w->tick;
  const plant *p = &w->pl;
  fprintf(stderr,
          "swarmdock-world: loop per tick [us]: %.1f = physics %.1f (actuators %.1f, magnets %.1f, "
          "phys_step %.1f, after_step %.1f) + sensors %.1f + commands %.1f + truth %.1f + other %.1f; "
          "process CPU %.1f\n",
          w->loop_wall_s * us, p->wall_s * us, p->wall_act_s * us, p->wall_mag_s * us,
          p->wall_phys_s * us, p->wall_after_s * us, w->wall_sensors_s * us, w->wall_collect_s * us,
          w->wall_truth_s * us,
          (w->loop_wall_s - p->wall_s - w->wall_sensors_s - w->wall_collect_s - w->wall_truth_s) * us,
          cpu_s() * us);
}

int main(int argc, char **argv) {
  uint32_t domain = 0;
  const char *tag = "";
  world w;
  memset(&w, 0, sizeof w);
  w.sink.emit = emit;
  w.sink.ctx = &w;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help")) {
      usage(stdout);
      return EXIT_OK;
    } else if (!strcmp(argv[i], "--version")) {
      sd_build_print_version(stdout, "swarmdock-world");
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
  if (r == 0 && start(&w) == 0) {
    dds_entity_t rc = dds_create_readcondition(w.rd_cmd, DDS_ANY_STATE);
    dds_waitset_attach(w.ws, rc, rc);
    if (w.scn.formation.kind != SCN_FORMATION_NONE && !w.realtime) {
      /* re-plans: lockstep only (the hold); a formation always has the Link */
      const size_t n = w.ro.n;
      w.plan_rev = calloc(n ? n : 1, sizeof *w.plan_rev);
      w.plan_tasks = calloc(n ? n : 1, sizeof *w.plan_tasks);
      w.ack_rev = calloc(n ? n : 1, sizeof *w.ack_rev);
      w.out_now = calloc(n ? n : 1, 1);
      w.released = calloc(n ? n : 1, 1);
      const int64_t grace = (int64_t)llround(w.scn.formation.grace_s * w.scn.control_hz);
      if (w.plan_rev && w.plan_tasks && w.ack_rev && w.out_now && w.released && wrp_init(&w.rp, n, grace, 1) == 0)
        w.rd_plan = sdd_reader(&w.dds, SDD_PLAN);
      else
        w.rp.on = 0;
    }
    if (w.b.roster.link_on) {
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
  if (w.refused[0]) { /* one line, here and as an event for the orchestrator */
    fprintf(stderr, "swarmdock-world: refused: %s\n", w.refused);
    if (w.b.phys) wev_emitf(&w.sink, WEV_BUILD_REFUSED, w.refused_agent, "%s", w.refused);
  }
  if (w.b.phys) {
    /* The end: agents stop, the recorder gets every sample before we go. */
    if (w.ready) publish_sensors(&w, 1);
    wev_emitf(&w.sink, WEV_RUN_END, 0, "%s", reason);
    dds_wait_for_acks(w.wr_truth, DDS_SECS(10));
    dds_wait_for_acks(w.wr_event, DDS_SECS(10));
    for (size_t i = 0; w.ready && i < w.ro.n; i++) dds_wait_for_acks(w.wr_sens[i], DDS_SECS(2));
    report(&w, reason);
  }
  sample_fini(&w.sm);
  eff_fini(&w.ef);
  plant_fini(&w.pl);
  roster_fini(&w.ro);
  wfault_fini(&w.wf);
  wring_fini(&w.sens_past);
  wring_fini(&w.status_past);
  free(w.link_last);
  free(w.out_told);
  wrp_fini(&w.rp);
  free(w.plan_rev);
  free(w.plan_tasks);
  free(w.ack_rev);
  free(w.out_now);
  free(w.released);
  wbuild_fini(&w.b);
  free(w.wr_sens);
  free(w.status);
  free(w.link_buf);
  scn_free(&w.scn);
  sdd_close(&w.dds);
  return code;
}
