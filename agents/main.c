/* swarmdock-agent — one cubesat's flight software on DDS.
 *
 *   parse the command line -> open DDS -> receive the Scenario and this
 *   agent's Plan -> fsw_init -> announce (Command and AgentStatus of tick
 *   -1) -> per Sensors sample: the partners' Link in, fsw_step, its events,
 *   then AgentStatus and Command for that tick -> on run end: close.
 *
 * The flight software is agents/fsw/fsw.h; this file only moves samples
 * between DDS and its structs, through agents/acodec.h.  The partners'
 * statuses come relayed by the world in one Link sample per tick: for a
 * result that does not depend on scheduling, tick k uses each partner's
 * status of tick k - 1, so before answering Sensors(k) the agent waits for
 * Link(k - 1) (written by the world before Sensors(k): it cannot deadlock),
 * up to the tick timeout (docs/architecture.md, "The tick protocol").
 *
 * A RUN_OUT sample (the world took this agent out for a scheduled kill or
 * hang) is not answered and does not end the hello: a fresh process keeps
 * saying hello until a running sample arrives; a continued one answers the
 * first sample newer than the last it answered.  Stopped long enough for
 * the DDS leases to lapse, it waits for the world to be rediscovered
 * instead of ending, and writes that first answer again until the next
 * sample shows it arrived ("Faults in the tick protocol").
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "acodec.h"
#include "fsw.h"
#include "scenario.h"
#include "sd_build.h"
#include "sd_dds.h"

#define EXIT_OK 0
#define EXIT_USAGE 2
#define EXIT_FAILED 3

typedef struct agent {
  int32_t id;
  scn_scenario scn;
  sdd_ctx dds;
  dds_entity_t ws, rd_scn, rd_plan, rd_sens, wr_cmd, wr_status, wr_event;
  dds_entity_t rd_link, ws_link, rc_link; /* the world's Link (the partners' statuses) */
  fsw_params fp;
  fsw_state fsw;
  fsw_in in;                              /* this tick's Sensors */
  fsw_out out;                            /* this tick's command, status, events */
  fsw_peer_status *peers;                 /* a Link's statuses, decoded */
  size_t n_peers_max;
  swarm_AgentStatus last_st;              /* the last answer written (written again after a stop) */
  swarm_Command last_cmd;
} agent;

static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock-agent --id K [--domain D] [--tag T] [--help] [--version]\n"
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
  if (scn_find_agent(&a->scn, a->id) == NULL) {
    fprintf(stderr, "swarmdock-agent %d: not an agent of scenario %s\n", a->id, a->scn.name);
    return -2;
  }
  a->fp.scn = &a->scn;
  a->fp.id = a->id;
  return 0;
}

/* This agent's Plan into the flight software. */
static int use_plan(agent *a, const void *sample) {
  const swarm_Plan *m = sample;
  if (m->agent != a->id) return -1;
  acodec_plan cp;
  char why[256];
  if (acodec_plan_decode(m, a->id, &cp, why, sizeof why) < 0) {
    fprintf(stderr, "swarmdock-agent %d: %s\n", a->id, why);
    return -2;
  }
  const fsw_plan plan = acodec_plan_view(&cp);
  const int rc = fsw_init(&a->fsw, &a->fp, &plan);
  acodec_plan_free(&cp);
  if (rc < 0) {
    fprintf(stderr, "swarmdock-agent %d: %s\n", a->id, fsw_why(&a->fsw));
    return -2;
  }
  return 0;
}

/* A newer revision of this agent's Plan (a re-plan of the formation,
 * docs/architecture.md "Re-planning around an agent that is out"): taken
 * into the flight software, in force from its effect tick, and
 * acknowledged at once by writing the last answer's status again with the
 * new revision (the world holds the effect tick for it). */
static void take_plans(agent *a, int64_t last) {
  void *buf[1] = {NULL};
  dds_sample_info_t si;
  while (dds_take(a->rd_plan, buf, &si, 1, 1) > 0) {
    const swarm_Plan *m = buf[0];
    if (si.valid_data && m->agent == a->id && m->revision > fsw_plan_revision(&a->fsw)) {
      acodec_plan cp;
      char why[256];
      if (acodec_plan_decode(m, a->id, &cp, why, sizeof why) < 0) {
        fprintf(stderr, "swarmdock-agent %d: Plan revision %d: %s\n", a->id, (int)m->revision, why);
      } else {
        const fsw_plan plan = acodec_plan_view(&cp);
        const int rc = fsw_set_plan(&a->fsw, &a->fp, &plan);
        if (rc < 0)
          fprintf(stderr, "swarmdock-agent %d: Plan revision %d: %s (%s)\n", a->id, (int)m->revision,
                  fsw_strerror(rc), fsw_why(&a->fsw));
        acodec_plan_free(&cp);
      }
      if (last >= 0 && fsw_uses_link(&a->fsw)) {
        a->last_st.plan_rev = fsw_plan_revision(&a->fsw);
        dds_write(a->wr_status, &a->last_st);
      }
    }
    dds_return_loan(a->rd_plan, buf, 1);
  }
}

/* ---- the partners' statuses -------------------------------------------- */

/* The Link reader (transient-local: a reader matched late still gets the
 * newest) and room for one Link's statuses.  0, or -1. */
static int setup_link(agent *a) {
  if (!fsw_uses_link(&a->fsw)) return 0;
  a->n_peers_max = a->scn.n_agents;
  a->peers = calloc(a->n_peers_max ? a->n_peers_max : 1, sizeof *a->peers);
  if (a->peers == NULL) return -1;
  a->rd_link = sdd_reader(&a->dds, SDD_LINK);
  if (a->rd_link < 0) return -1;
  a->ws_link = dds_create_waitset(a->dds.participant);
  a->rc_link = dds_create_readcondition(a->rd_link, DDS_ANY_STATE);
  dds_waitset_attach(a->ws_link, a->rc_link, a->rc_link);
  return 0;
}

/* The Link samples the reader holds into the flight software, in order,
 * but none older than `want` (the tick k - 1 that tick k uses): in lockstep
 * no Link newer than it exists yet and every agent takes exactly Link(k - 1)
 * each tick; after a gap (a hang, a restart) the samples still in flight
 * would otherwise be taken or not depending on timing. */
static void drain_link(agent *a, int64_t want) {
  void *buf[8] = {NULL};
  dds_sample_info_t si[8];
  int n;
  while ((n = dds_take(a->rd_link, buf, si, 8, 8)) > 0) {
    for (int i = 0; i < n; i++) {
      const swarm_Link *m = buf[i];
      if (!si[i].valid_data || m->tick <= fsw_link_tick(&a->fsw) || m->tick < want) continue;
      if (m->status._length > a->n_peers_max) {
        fsw_peer_status *p = realloc(a->peers, m->status._length * sizeof *p);
        if (p == NULL) {
          fprintf(stderr, "swarmdock-agent %d: Link of tick %" PRId64 ": out of memory\n", a->id, m->tick);
          continue;
        }
        a->peers = p;
        a->n_peers_max = m->status._length;
      }
      for (uint32_t k = 0; k < m->status._length; k++) acodec_status_decode(&m->status._buffer[k], &a->peers[k]);
      const fsw_link link = {m->tick, (int)m->status._length, a->peers};
      fsw_take_link(&a->fsw, &a->fp, &link);
    }
    dds_return_loan(a->rd_link, buf, n);
  }
}

/* Wait for the world's Link of tick k - 1 (written before Sensors of k, so
 * it is all but always in already); after the tick timeout, go on with
 * what there is. */
static void sync_partners(agent *a, int64_t k) {
  drain_link(a, k - 1);
  if (k < 1 || fsw_link_tick(&a->fsw) >= k - 1) return;
  const double t0 = sdd_now_s();
  while (fsw_link_tick(&a->fsw) < k - 1 && !sdd_stop) {
    if (sdd_now_s() - t0 > a->scn.timeouts.tick_s) {
      fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": no Link of tick %" PRId64 " within %g s; using what came\n",
              a->id, k, k - 1, a->scn.timeouts.tick_s);
      return;
    }
    dds_waitset_wait(a->ws_link, NULL, 0, DDS_MSECS(20));
    drain_link(a, k - 1);
  }
}

/* ---- the tick -------------------------------------------------------------- */

static void tick(agent *a, const swarm_Sensors *s) {
  if (fsw_uses_link(&a->fsw)) sync_partners(a, s->tick);
  acodec_sensors_decode(s, &a->in);
  const int rc = fsw_step(&a->fsw, &a->fp, &a->in, &a->out);
  if (rc < 0) {
    /* still answer, safely (no thrust, no torque, ports braked, coils off),
     * or the world would wait the tick timeout and count this agent lost */
    fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": flight software: %s\n", a->id, s->tick,
            fsw_strerror(rc));
    memset(&a->out.cmd, 0, sizeof a->out.cmd);
    for (int p = 0; p < FSW_MAX_PORTS; p++) a->out.cmd.ehs_braked[p] = 1;
    a->out.n_events = 0;
    a->out.n_diag = 0;
  }
  const fsw_out *o = &a->out;
  for (int i = 0; i < o->n_diag; i++)
    fprintf(stderr, "swarmdock-agent %d: tick %" PRId64 ": %s\n", a->id, s->tick, o->diag[i]);
  for (int i = 0; i < o->n_events; i++) {
    const fsw_event *e = &o->events[i];
    if (e->guidance)
      sdd_event_mode(a->wr_event, s->tick, s->t_ns, a->id, acodec_mode(e->mode_from), acodec_mode(e->mode_to),
                     e->detail);
    else
      sdd_event_pair(a->wr_event, s->tick, s->t_ns, acodec_event_kind(e->kind), a->id, e->port, e->peer,
                     e->peer_port, e->detail);
  }
  swarm_AgentStatus st;
  swarm_Command c;
  acodec_status_encode(a->id, s->tick, s->t_ns, &o->status, &st);
  acodec_command_encode(a->id, s->tick, s->t_ns, &o->cmd, &c);
  /* the status first: the world relays it in the Link before the next
   * Sensors, and waits for both */
  dds_write(a->wr_status, &st);
  dds_write(a->wr_cmd, &c);
  a->last_st = st;
  a->last_cmd = c;
}

/* [s] One turn of the loop longer than this: the process was stopped (a
 * hang's SIGSTOP), long enough for the world's DDS lease on it to lapse. */
#define STOPPED_TURN_S 5.0

/* Answer every Sensors sample until the world ends the run. */
static int loop(agent *a) {
  dds_entity_t rc = dds_create_readcondition(a->rd_sens, DDS_ANY_STATE);
  dds_waitset_attach(a->ws, rc, rc);
  dds_entity_t rcp = dds_create_readcondition(a->rd_plan, DDS_ANY_STATE);
  dds_waitset_attach(a->ws, rcp, rcp);
  int64_t last = -1;
  double turn_s = sdd_now_s(), stopped_s = -1.0; /* [s] wall clock: this turn, the last stop */
  double resent_s = 0.0;                         /* [s] the last answer written again */
  int answered = 0;                              /* samples answered since the last stop */
  while (!sdd_stop) {
    if (last < 0) {
      /* Announce until the first sample: Command is volatile, so a hello
       * written before the world's reader matched would be lost.  The world
       * counts agents by the id in this command; it relays the Link only
       * once it has an AgentStatus from every agent (then no status is lost
       * to discovery). */
      swarm_Command hello;
      swarm_AgentStatus st;
      acodec_hello(a->id, &hello, &st);
      st.plan_rev = fsw_plan_revision(&a->fsw);
      sd_build_id(hello.build, sizeof hello.build); /* the world refuses another build */
      dds_write(a->wr_status, &st);
      dds_write(a->wr_cmd, &hello);
    }
    dds_waitset_wait(a->ws, NULL, 0, last < 0 ? DDS_MSECS(250) : DDS_MSECS(200));
    const double now = sdd_now_s();
    if (now - turn_s > STOPPED_TURN_S) {
      stopped_s = now;
      answered = 0;
    }
    turn_s = now;
    take_plans(a, last);
    void *buf[4] = {NULL};
    dds_sample_info_t si[4];
    int n = dds_take(a->rd_sens, buf, si, 4, 4);
    int ended = 0;
    for (int i = 0; i < n; i++) {
      const swarm_Sensors *s = buf[i];
      if (!si[i].valid_data) {
        /* the world is gone, unless this process was stopped: then the
         * world's lease on it lapsed and rediscovery brings the instance
         * back (the world holds its tick for it), within startup_s */
        if (si[i].instance_state != DDS_IST_ALIVE &&
            (stopped_s < 0.0 || sdd_now_s() - stopped_s > a->scn.timeouts.startup_s))
          ended = 1;
        continue;
      }
      if (acodec_run_ended(s)) {
        ended = 1;
        continue;
      }
      if (acodec_run_out(s)) continue; /* out by a process fault: no answer, no first sample */
      if (s->tick <= last) continue;
      last = s->tick;
      tick(a, s);
      answered++;
    }
    if (n > 0) dds_return_loan(a->rd_sens, buf, n);
    if (ended) break;
    /* After a stop long enough for the world's lease on this process to
     * lapse, the first answer may be written before rediscovery matched the
     * world's readers again, and lost (volatile): until the next sample
     * shows the world has it, write it again every second (the world takes
     * a repeat of a tick as the same answer). */
    if (stopped_s >= 0.0 && answered == 1 && sdd_now_s() - resent_s > 1.0 &&
        sdd_now_s() - stopped_s < a->scn.timeouts.startup_s) {
      if (fsw_uses_link(&a->fsw)) dds_write(a->wr_status, &a->last_st);
      dds_write(a->wr_cmd, &a->last_cmd);
      resent_s = sdd_now_s();
    }
  }
  dds_waitset_detach(a->ws, rc);
  dds_delete(rc);
  dds_waitset_detach(a->ws, rcp);
  dds_delete(rcp);
  return 0;
}

static int parse_args(agent *a, int argc, char **argv, uint32_t *domain, const char **tag) {
  for (int i = 1; i < argc; i++) {
    char *end;
    if (!strcmp(argv[i], "--help")) {
      usage(stdout);
      return EXIT_OK;
    } else if (!strcmp(argv[i], "--version")) {
      sd_build_print_version(stdout, "swarmdock-agent");
      return EXIT_OK;
    } else if (!strcmp(argv[i], "--id") && i + 1 < argc) {
      errno = 0;
      long v = strtol(argv[++i], &end, 10);
      if (*end || errno || v <= 0 || v > INT32_MAX) {
        fprintf(stderr, "swarmdock-agent: --id: expected a positive integer, got '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
      a->id = (int32_t)v;
    } else if (!strcmp(argv[i], "--domain") && i + 1 < argc) {
      errno = 0;
      unsigned long d = strtoul(argv[++i], &end, 10);
      if (*end || errno || d > 232) {
        fprintf(stderr, "swarmdock-agent: --domain: expected an integer 0..232, got '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
      *domain = (uint32_t)d;
    } else if (!strcmp(argv[i], "--tag") && i + 1 < argc) {
      *tag = argv[++i];
    } else {
      fprintf(stderr, "swarmdock-agent: %s: unknown or incomplete option (see --help)\n", argv[i]);
      return EXIT_USAGE;
    }
  }
  if (a->id == 0) {
    fprintf(stderr, "swarmdock-agent: --id: required (see --help)\n");
    return EXIT_USAGE;
  }
  return -1; /* go on */
}

int main(int argc, char **argv) {
  static agent a; /* large (the flight software's state); one per process */
  uint32_t domain = 0;
  const char *tag = "";
  const int pa = parse_args(&a, argc, argv, &domain, &tag);
  if (pa >= 0) return pa;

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
      take_one(&a, a.rd_plan, a.scn.timeouts.startup_s, use_plan) == 0) {
    /* Writers with a liveliness lease: created once the lease is known. */
    a.dds.liveliness_s = a.scn.timeouts.liveliness_s;
    a.wr_status = sdd_writer(&a.dds, SDD_AGENT_STATUS);
    a.wr_cmd = sdd_writer(&a.dds, SDD_COMMAND);
    if (setup_link(&a) == 0)
      code = loop(&a) == 0 ? EXIT_OK : EXIT_FAILED;
    else if (sdd_stop)
      code = EXIT_OK;
    dds_wait_for_acks(a.wr_event, DDS_SECS(5));
  } else if (!sdd_stop) {
    fprintf(stderr, "swarmdock-agent %d: no usable Scenario/Plan\n", a.id);
  } else {
    code = EXIT_OK;
  }
  fsw_fini(&a.fsw);
  free(a.peers);
  scn_free(&a.scn);
  sdd_close(&a.dds);
  return code;
}
