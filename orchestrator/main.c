/* swarmdock — the orchestrator: `swarmdock run` and `swarmdock check`
 * (docs/architecture.md, "Processes"; the outputs in docs/outputs.md).
 *
 * run:  load the scenario -> make the run directory -> open DDS on the
 *       run's own domain/tag -> publish Scenario and the Plans -> spawn the
 *       world and the agents (unless --no-spawn) -> record Truth and Event
 *       until the world ends the run -> the verdict -> write telemetry,
 *       summary and plots.
 * Ctrl-C stops every process and still writes what was recorded.
 */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "assembly.h"
#include "campaign_cmd.h"
#include "diff.h"
#include "ocodec.h"
#include "ofault.h"
#include "progress.h"
#include "record.h"
#include "report.h"
#include "rundir.h"
#include "scenario.h"
#include "sd_build.h"
#include "sd_dds.h"
#include "share.h"
#include "procs.h"

/* ---- the command line -------------------------------------------------- */

typedef struct options {
  const char *scenario;
  char scenario_path[PATH_MAX]; /* the file `scenario` names (share.h) */
  const char *out;
  int force, no_spawn, realtime, quiet, no_plots;
  int have_seed;
  uint64_t seed;
  uint32_t domain;
} options;

static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock run SCENARIO[.yaml] [--out DIR] [--force] [--seed S] [--domain D]\n"
          "                     [--no-spawn] [--realtime] [--quiet] [--no-plots]\n"
          "       swarmdock check SCENARIO[.yaml]\n"
          "       swarmdock campaign CAMPAIGN[.yaml] [--out DIR] [--jobs J] [--force] [--quiet]\n"
          "       swarmdock diff RUN_A RUN_B [--top N]\n"
          "       swarmdock --help | --version\n"
          "\n"
          "run    runs the scenario: spawns swarmdock-world and one swarmdock-agent per\n"
          "       cubesat (found beside this executable, else on PATH) on DDS domain D\n"
          "       (default 0) with a discovery tag of its own, so parallel runs never mix;\n"
          "       with --no-spawn it waits for a world and agents started elsewhere on\n"
          "       domain D (no tag).  Writes DIR (default runs/<name>-<seed>/, with a\n"
          "       numeric suffix when taken; an existing non-empty --out needs --force).\n"
          "       --no-plots: telemetry and summary only, no figures (benches: gnuplot\n"
          "       over 54 agents takes seconds).\n"
          "       SCENARIO: a file, or the name of a shipped scenario (hexagon-assembly,\n"
          "       dock-pair, ...: share/swarmdock/scenarios/ of the installation) when no\n"
          "       such file is in the current directory; the same for CAMPAIGN.\n"
          "check  validates the scenario and prints it resolved (defaults filled in).\n"
          "campaign  runs a Monte Carlo campaign of runs (swarmdock campaign --help).\n"
          "diff   compares two run directories: the first tick whose state_digests\n"
          "       differ in telemetry/truth.csv, the bodies and the N (default 10)\n"
          "       largest differing quantities there, whether build and scenario\n"
          "       agree; exit 0 identical, 1 they differ (or one is shorter), 2 bad input.\n"
          "\n"
          "--version  this build: version, git commit, schema, build type, libraries.\n"
          "\n"
          "exit:  0 success criteria held, 1 ran but criteria failed (or interrupted),\n"
          "       2 invalid input (one line FILE:LINE: KEY: what was expected),\n"
          "       3 the run itself failed (world died, DDS error, startup timeout).\n");
}

static int parse_u64(const char *s, uint64_t max, uint64_t *out) {
  if (!s || !*s || *s == '-') return -1;
  char *end;
  errno = 0;
  unsigned long long v = strtoull(s, &end, 10);
  if (*end || errno || v > max) return -1;
  *out = v;
  return 0;
}

static int parse_options(int argc, char **argv, options *o) {
  memset(o, 0, sizeof *o);
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    uint64_t v;
    if (!strcmp(a, "--out") && i + 1 < argc) {
      o->out = argv[++i];
    } else if (!strcmp(a, "--force")) {
      o->force = 1;
    } else if (!strcmp(a, "--seed") && i + 1 < argc) {
      if (parse_u64(argv[++i], UINT64_MAX, &v)) {
        fprintf(stderr, "swarmdock: --seed: expected a non-negative integer, got '%s'\n", argv[i]);
        return -1;
      }
      o->seed = v;
      o->have_seed = 1;
    } else if (!strcmp(a, "--domain") && i + 1 < argc) {
      if (parse_u64(argv[++i], 232, &v)) {
        fprintf(stderr, "swarmdock: --domain: expected an integer 0..232, got '%s'\n", argv[i]);
        return -1;
      }
      o->domain = (uint32_t)v;
    } else if (!strcmp(a, "--no-spawn")) {
      o->no_spawn = 1;
    } else if (!strcmp(a, "--realtime")) {
      o->realtime = 1;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = 1;
    } else if (!strcmp(a, "--no-plots")) {
      o->no_plots = 1;
    } else if (a[0] == '-') {
      fprintf(stderr, "swarmdock: %s: unknown or incomplete option (see --help)\n", a);
      return -1;
    } else if (!o->scenario) {
      o->scenario = a;
    } else {
      fprintf(stderr, "swarmdock: %s: unexpected argument (one scenario only)\n", a);
      return -1;
    }
  }
  if (!o->scenario) {
    fprintf(stderr, "swarmdock: SCENARIO.yaml: required (see --help)\n");
    return -1;
  }
  /* a bare name that is no file here: a shipped scenario of that name */
  char err[SHARE_ERR_LEN];
  const share_params sp = {.kind = "scenarios", .what = "scenario"};
  if (share_resolve(&sp, o->scenario, o->scenario_path, sizeof o->scenario_path, err) != SHARE_OK) {
    fprintf(stderr, "%s\n", err[0] ? err : "swarmdock: SCENARIO.yaml: path too long");
    return -1;
  }
  o->scenario = o->scenario_path;
  return 0;
}

/* ---- the scenario ------------------------------------------------------ */

/* Everything a scenario needs before it runs, after --seed: the dispersal
 * for that seed and the formation planned into tasks (asm_expand), and the
 * resolved text re-parsed as every other process will parse it. */
static int prepare(scn_scenario *s, const char *origin, asm_plan *a, char err[SCN_ERR_LEN]) {
  if (asm_expand(s, origin, a, err) != SCN_OK) return REPORT_EXIT_USAGE;
  char *y = scn_emit(s);
  scn_scenario back;
  const int ok = y && scn_parse(&back, y, strlen(y), "resolved scenario", err) == SCN_OK;
  if (ok) scn_free(&back);
  free(y);
  return ok ? REPORT_EXIT_OK : REPORT_EXIT_FAILED;
}

/* Load, check and prepare the scenario of o (with apply_seed, --seed
 * overrides its own): an exit code, the error line printed. */
static int load(const options *o, int apply_seed, scn_scenario *s, asm_plan **a) {
  char err[SCN_ERR_LEN];
  *a = NULL;
  if (scn_load(s, o->scenario, err) != SCN_OK) {
    fprintf(stderr, "%s\n", err);
    return REPORT_EXIT_USAGE;
  }
  int pc = scn_check_runnable(s, o->scenario, err) == SCN_OK ? REPORT_EXIT_OK : REPORT_EXIT_USAGE;
  /* kill and hang signal processes: only those this run starts */
  if (pc == REPORT_EXIT_OK && scn_check_spawned(s, !o->no_spawn, o->scenario, err) != SCN_OK)
    pc = REPORT_EXIT_USAGE;
  if (pc == REPORT_EXIT_OK && apply_seed && o->have_seed) s->seed = o->seed;
  if (pc == REPORT_EXIT_OK && !(*a = calloc(1, sizeof **a))) {
    snprintf(err, sizeof err, "swarmdock: out of memory");
    pc = REPORT_EXIT_FAILED;
  }
  if (pc == REPORT_EXIT_OK) pc = prepare(s, o->scenario, *a, err);
  if (pc != REPORT_EXIT_OK) {
    fprintf(stderr, "%s\n", err);
    free(*a);
    *a = NULL;
    scn_free(s);
  }
  return pc;
}

static int cmd_check(const options *o) {
  scn_scenario s;
  asm_plan *a;
  const int pc = load(o, 0, &s, &a);
  if (pc != REPORT_EXIT_OK) return pc;
  free(a);
  char *y = scn_emit(&s);
  int ok = y != NULL;
  if (ok) fputs(y, stdout);
  free(y);
  scn_free(&s);
  return ok ? REPORT_EXIT_OK : REPORT_EXIT_FAILED;
}

/* ---- a run ------------------------------------------------------------- */

typedef struct run {
  const options *o;
  scn_scenario s;
  asm_plan *assembly;
  char dir[PATH_MAX - 64];
  FILE *log;
  char *yaml;                   /* the resolved scenario as published */
  char tag[SDD_TAG_LEN];        /* the run's discovery tag, "" with --no-spawn */
  sdd_ctx dds;
  int dds_open;
  dds_entity_t rd_truth, rd_event, rd_status;
  procs_set kids;               /* kids.c[0] the world, once spawned */
  procs_params sp;              /* their command lines (a restart repeats an agent's) */
  char world_exe[PATH_MAX], agent_exe[PATH_MAX];
  recorder rec;
  progress_params pp;
  progress_state pg;
  double t_start_s, t_first_s;  /* [s] wall clock at the start, at the first Truth (< 0 none) */
  int failed;                   /* the run itself failed (publish, spawn, memory, silence) */
  int world_code;               /* the world's exit code, -1 unknown */
  dds_entity_t wr_plan;         /* the Plans (a re-plan writes them again) */
  /* a re-plan announced by the world (replan_due), made once Truth of its
   * agreed tick is in */
  int replan_pending;
  int32_t replan_rev;
  int64_t replan_state_tick, replan_effect_tick;
  unsigned char replan_out[FM_MAX_AGENTS];
} run;

/* Each agent's Plan of the plan in force: revision 0 the first (the
 * scenario's tasks say its edges and members), else that re-plan's
 * revision, effect tick, edges and members. */
static int publish_plans(run *R, int32_t revision, int64_t tick, int64_t effect_tick) {
  const scn_scenario *s = &R->s;
  swarm_Task *tasks = calloc(s->n_tasks ? s->n_tasks : 1, sizeof *tasks);
  int32_t *members = calloc(s->n_agents ? s->n_agents : 1, sizeof *members);
  if (!tasks || !members) {
    free(tasks);
    free(members);
    return -1;
  }
  const asm_plan *a = R->assembly;
  const int n_members = revision > 0 ? asm_members(a, s, members) : 0;
  double *slot_L = calloc(3 * (size_t)(n_members ? n_members : 1), sizeof *slot_L);
  if (!slot_L) {
    free(tasks);
    free(members);
    return -1;
  }
  for (int k = 0; k < n_members; k++) /* each member's slot: its slot task's position */
    for (size_t t = 0; t < s->n_tasks; t++)
      if (s->tasks[t].kind == SCN_TASK_SLOT && s->tasks[t].agent == members[k])
        memcpy(slot_L + 3 * k, s->tasks[t].slot.pose, 3 * sizeof *slot_L);
  int edges = 0;
  for (int e = 0; revision > 0 && e < a->plan.n_edges; e++) edges += a->edge_on[e];
  int ret = 0;
  for (size_t i = 0; i < s->n_agents && ret == 0; i++) {
    swarm_Plan p;
    const int r = ocodec_plan(s, s->agents[i].id, tasks, s->n_tasks, &p);
    if (r != OCODEC_OK) {
      fprintf(stderr, "swarmdock: agent %d's plan: %s\n", s->agents[i].id, ocodec_strerror(r));
      ret = -1;
      break;
    }
    if (revision > 0) {
      p.revision = revision;
      p.tick = tick;
      p.t_ns = tick * 1000000000LL / (int64_t)s->control_hz;
      p.effect_tick = effect_tick;
      p.structure_edges = edges;
      p.members._buffer = members;
      p.members._length = p.members._maximum = (uint32_t)n_members;
      p.members._release = false;
      p.member_slot_L._buffer = slot_L;
      p.member_slot_L._length = p.member_slot_L._maximum = (uint32_t)(3 * n_members);
      p.member_slot_L._release = false;
    }
    if (dds_write(R->wr_plan, &p) < 0) ret = -1;
  }
  free(tasks);
  free(members);
  free(slot_L);
  return ret;
}

/* Scenario (transient-local: late joiners get it) and each agent's Plan. */
static int publish_setup(run *R) {
  const scn_scenario *s = &R->s;
  dds_entity_t wr_scn = sdd_writer(&R->dds, SDD_SCENARIO);
  R->wr_plan = sdd_writer(&R->dds, SDD_PLAN);
  if (wr_scn < 0 || R->wr_plan < 0) return -1;
  char build[SD_BUILD_ID_LEN];
  swarm_Scenario m = {.version = swarm_SCHEMA_VERSION, .name = (char *)s->name, .seed = s->seed, .yaml = R->yaml,
                      .build = sd_build_id(build, sizeof build)};
  if (dds_write(wr_scn, &m) < 0) return -1;
  return publish_plans(R, 0, -1, -1);
}

/* The world's replan_due ("revision=R state_tick=D effect_tick=E out=ID,..."):
 * the re-plan is made once every agent's Truth of tick D is in. */
static void on_replan_due(run *R, const swarm_Event *e) {
  if (strcmp(e->kind, "replan_due") != 0 || !R->assembly || !R->assembly->on) return;
  int rev = 0;
  long long d = 0, eff = 0;
  int used = 0;
  if (sscanf(e->detail, "revision=%d state_tick=%lld effect_tick=%lld out=%n", &rev, &d, &eff, &used) != 3 || !used) {
    fprintf(stderr, "swarmdock: replan_due: unreadable detail '%s'\n", e->detail);
    R->failed = 1;
    return;
  }
  memset(R->replan_out, 0, sizeof R->replan_out);
  for (const char *q = e->detail + used; *q;) {
    char *end;
    const long id = strtol(q, &end, 10);
    if (end == q) break;
    const size_t i = scn_agent_index(&R->s, (int32_t)id);
    if (i < R->s.n_agents && i < FM_MAX_AGENTS) R->replan_out[i] = 1;
    q = *end == ',' ? end + 1 : end;
  }
  /* an agent out at an earlier re-plan stays out of the formation */
  for (size_t i = 0; i < R->s.n_agents && i < FM_MAX_AGENTS; i++) R->replan_out[i] |= R->assembly->released[i];
  R->replan_pending = 1;
  R->replan_rev = rev;
  R->replan_state_tick = d;
  R->replan_effect_tick = eff;
}

/* The Truth of (tick, agent) recorded so far (the recorder sorts only at
 * the end: the newest first, where the tick just announced is). */
static const swarm_Truth *truth_of(const recorder *r, int64_t tick, int32_t agent) {
  for (size_t i = r->n_truth; i-- > 0;)
    if (r->truth[i].tick == tick && r->truth[i].agent == agent) return &r->truth[i];
  return NULL;
}

/* The pending re-plan once Truth of its agreed tick is in: from that
 * state (positions, velocities, the latches made) the plan replaced
 * (asm_replan), the Plans written, and the orchestrator's replan event at
 * the agreed tick saying what it gave. */
static void make_replan(run *R) {
  if (!R->replan_pending) return;
  scn_scenario *s = &R->s;
  const int64_t d = R->replan_state_tick;
  size_t have = 0;
  for (size_t i = 0; i < s->n_agents; i++) have += truth_of(&R->rec, d, s->agents[i].id) != NULL;
  if (have < s->n_agents) return;
  R->replan_pending = 0;
  asm_plan *a = R->assembly;
  double (*r)[3] = calloc(s->n_agents, sizeof *r), (*v)[3] = calloc(s->n_agents, sizeof *v);
  unsigned char latched[FM_MAX_EDGES] = {0};
  if (!r || !v) {
    free(r);
    free(v);
    R->failed = 1;
    return;
  }
  for (size_t i = 0; i < s->n_agents; i++) {
    const swarm_Truth *tr = truth_of(&R->rec, d, s->agents[i].id);
    memcpy(r[i], tr->r_LVLH, sizeof r[i]);
    memcpy(v[i], tr->v_LVLH, sizeof v[i]);
  }
  /* a planned edge is latched when its two agents' ports hold each other */
  for (int e = 0; e < a->plan.n_edges; e++) {
    const fm_edge *ed = &a->plan.edge[e];
    int ia = -1;
    for (int i = 0; i < a->n_agents; i++)
      if (a->slot_of_agent[i] == ed->a.slot) ia = i;
    int ib = -1;
    for (int i = 0; i < a->n_agents; i++)
      if (a->slot_of_agent[i] == ed->b.slot) ib = i;
    if (ia < 0 || ib < 0) continue;
    const swarm_Truth *ta = truth_of(&R->rec, d, s->agents[ia].id);
    /* on the planned ports or the other port of the same face (port failover) */
    for (int pa = ed->a.port & ~1; pa <= (ed->a.port | 1) && !latched[e]; pa++)
      latched[e] = ta->latch_peer[pa] == s->agents[ib].id && (ta->latch_peer_port[pa] < 2) == (ed->b.port < 2);
  }
  char err[SCN_ERR_LEN];
  const scn_err rc = asm_replan(a, s, R->replan_out, (const double(*)[3])r, (const double(*)[3])v, latched, d,
                                R->replan_effect_tick, err);
  free(r);
  free(v);
  if (rc != SCN_OK) {
    fprintf(stderr, "%sswarmdock: %s\n", R->pp.tty ? "\n" : "", err);
    fprintf(R->log, "%s\n", err);
    R->failed = 1;
    return;
  }
  if (a->revision != R->replan_rev)
    fprintf(R->log, "re-plan: the world announced revision %d, this is revision %d\n", (int)R->replan_rev, a->revision);
  if (publish_plans(R, a->revision, d, R->replan_effect_tick) != 0) {
    fprintf(stderr, "swarmdock: re-plan: cannot publish the Plans\n");
    R->failed = 1;
    return;
  }
  /* the orchestrator's event: what the re-plan gave */
  const asm_replan_rec *rr = &a->replan[a->n_replans <= ASM_MAX_REPLANS ? a->n_replans - 1 : ASM_MAX_REPLANS - 1];
  char detail[512];
  size_t len = (size_t)snprintf(detail, sizeof detail, "revision=%d effect_tick=%lld", a->revision,
                                (long long)R->replan_effect_tick);
  for (int k = 0; k < rr->n_filled && len < sizeof detail; k++)
    len += (size_t)snprintf(detail + len, sizeof detail - len, " slot %d to spare %d (dv %.4f m/s)",
                            rr->filled_slot[k], (int)rr->filled_id[k], rr->filled_dv_mps[k]);
  if (len < sizeof detail)
    len += (size_t)snprintf(detail + len, sizeof detail - len, "; edges %d, missing slots", rr->n_edges);
  for (int k = 0; k < a->n_missing && len < sizeof detail; k++)
    len += (size_t)snprintf(detail + len, sizeof detail - len, " %d", a->missing_slot[k]);
  if (a->n_missing == 0 && len < sizeof detail) snprintf(detail + len, sizeof detail - len, " none");
  swarm_Event oe;
  memset(&oe, 0, sizeof oe);
  oe.tick = d;
  oe.t_ns = d * 1000000000LL / (int64_t)s->control_hz;
  oe.kind = "replan";
  oe.detail = detail;
  oe.port = -1;
  oe.peer_port = -1;
  ocodec_event_not_mode(&oe);
  if (rec_add_event(&R->rec, &oe) != 0) R->failed = 1;
  progress_event(&R->pg, &R->pp, &oe);
  fprintf(R->log, "event t=%.3f tick=%lld %s agent=0 %s\n", (double)oe.t_ns * 1e-9, (long long)oe.tick, oe.kind,
          oe.detail);
}

/* The world, then one agent per cubesat, their output into log.txt. */
static int spawn_all(run *R) {
  procs_find_exe("swarmdock-world", R->world_exe, sizeof R->world_exe);
  procs_find_exe("swarmdock-agent", R->agent_exe, sizeof R->agent_exe);
  int32_t *ids = calloc(R->s.n_agents ? R->s.n_agents : 1, sizeof *ids);
  int r = ids ? PROCS_OK : PROCS_ENOMEM;
  for (size_t i = 0; ids && i < R->s.n_agents; i++) ids[i] = R->s.agents[i].id;
  R->sp = (procs_params){.world_exe = R->world_exe, .agent_exe = R->agent_exe, .domain = R->o->domain,
                         .tag = R->tag, .realtime = R->o->realtime, .log_fd = fileno(R->log)};
  if (r == PROCS_OK) r = procs_start_swarm(&R->kids, &R->sp, ids, R->s.n_agents);
  free(ids);
  if (r != PROCS_OK)
    fprintf(stderr, "swarmdock: cannot start %s / %s (%s)\n", R->world_exe, R->agent_exe, strerror(errno));
  return r;
}

/* A fault event of the world: for a process fault, the agent's process
 * killed, stopped, restarted or continued, and the orchestrator's own
 * event of it recorded at the fault's tick (ofault.h).  A restart that
 * cannot start is not waited for here: the world's hold for it runs out
 * and ends the run (startup failed). */
static void on_fault(run *R, const swarm_Event *e) {
  char detail[32];
  swarm_Event oe;
  const int r = ofault_handle(&R->s, &R->kids, &R->sp, &R->rec, e, &oe, detail, sizeof detail);
  if (r == OFAULT_ENOMEM) R->failed = 1;
  if (r != OFAULT_OK) {
    fprintf(stderr, "%sswarmdock: %s at tick %lld, agent %d (%s): %s\n", R->pp.tty ? "\n" : "", e->kind,
            (long long)e->tick, e->agent, e->detail, ofault_strerror(r));
    fprintf(R->log, "%s at tick %lld, agent %d (%s): %s\n", e->kind, (long long)e->tick, e->agent, e->detail,
            ofault_strerror(r));
    return;
  }
  if (!oe.kind) return;
  progress_event(&R->pg, &R->pp, &oe);
  fprintf(R->log, "event t=%.3f tick=%lld %s agent=%d %s\n", (double)oe.t_ns * 1e-9, (long long)oe.tick, oe.kind,
          oe.agent, oe.detail);
}

/* Take every waiting Truth, AgentStatus and Event sample into the recorder; while
 * recording (live) each event also goes to the log and the progress
 * display, and a recorder out of memory fails the run.  1 if any came. */
static int take(run *R, int live) {
  void *buf[256] = {NULL};
  dds_sample_info_t si[256];
  int n, got = 0;
  while ((n = dds_take(R->rd_truth, buf, si, 256, 256)) > 0) {
    for (int i = 0; i < n; i++)
      if (si[i].valid_data && rec_add_truth(&R->rec, buf[i]) != 0 && live) R->failed = 1;
    dds_return_loan(R->rd_truth, buf, n);
    got = 1;
  }
  while ((n = dds_take(R->rd_status, buf, si, 256, 256)) > 0) {
    for (int i = 0; i < n; i++)
      if (si[i].valid_data && rec_add_status(&R->rec, buf[i]) != 0 && live) R->failed = 1;
    dds_return_loan(R->rd_status, buf, n);
    got = 1;
  }
  while ((n = dds_take(R->rd_event, buf, si, 256, 256)) > 0) {
    for (int i = 0; i < n; i++) {
      if (!si[i].valid_data) continue;
      const swarm_Event *e = buf[i];
      if (rec_add_event(&R->rec, e) != 0 && live) R->failed = 1;
      /* a process of another build: the run is refused, said whatever --quiet */
      if (!strcmp(e->kind, "build_refused")) fprintf(stderr, "%sswarmdock: %s\n", R->pp.tty ? "\n" : "", e->detail);
      if (!live) continue;
      progress_event(&R->pg, &R->pp, e);
      fprintf(R->log, "event t=%.3f tick=%lld %s agent=%d %s\n", (double)e->t_ns * 1e-9, (long long)e->tick,
              e->kind, e->agent, e->detail);
      on_fault(R, e);
      on_replan_due(R, e);
    }
    dds_return_loan(R->rd_event, buf, n);
    got = 1;
  }
  return got;
}

static void show(run *R, int final) {
  const progress_in in = {.s = &R->s, .r = &R->rec, .a = R->assembly, .wall_s = sdd_now_s(),
                          .t_start_wall_s = R->t_start_s, .final = final};
  progress_step(&R->pg, &R->pp, &in);
}

/* Truth samples recorded for `tick` (one per agent when it is complete). */
static size_t truth_at(const recorder *r, int64_t tick) {
  size_t n = 0;
  for (size_t i = r->n_truth; i-- > 0;)
    if (r->truth[i].tick == tick) n++;
  return n;
}

/* 1 when an agent live in the newest Truth tick has no AgentStatus of it. */
static int statuses_short(const recorder *r) {
  int64_t last = -1;
  for (size_t i = 0; i < r->n_truth; i++)
    if (r->truth[i].tick > last) last = r->truth[i].tick;
  size_t live = 0, have = 0;
  for (size_t i = 0; i < r->n_truth; i++) live += r->truth[i].tick == last && r->truth[i].live;
  for (size_t i = 0; i < r->n_nav; i++) have += r->nav[i].tick == last;
  return have < live;
}

/* Record until the world has ended the run (and, when spawned, exited),
 * the run fails, or nothing comes for too long; then the rest, sorted,
 * with every child stopped. */
static void record(run *R) {
  const scn_scenario *s = &R->s;
  const double silence_s = s->timeouts.startup_s + s->timeouts.tick_s + 30.0;
  double heard = sdd_now_s(), end_seen_s = 0.0;
  int64_t end_tick = -1; /* tick of run_end, once seen */
  int world_gone = 0, stopping = 0;
  while (!R->failed) {
    /* The recorder polls rather than waking on every sample: the readers
     * are keep-all with unlimited resources, so nothing is lost or blocked
     * meanwhile, and the world and agents keep the CPU. */
    dds_sleepfor(DDS_MSECS(50));
    if (take(R, 1)) heard = sdd_now_s();
    make_replan(R);
    if (R->rec.n_truth && R->t_first_s < 0) R->t_first_s = sdd_now_s();
    show(R, 0);
    const rec_event *end_ev;
    if (end_tick < 0 && (end_ev = rec_find_event(&R->rec, "run_end")) != NULL) {
      end_tick = end_ev->tick;
      end_seen_s = sdd_now_s();
    }
    procs_step(&R->kids);
    if (R->kids.n && R->kids.c[0].exited && !world_gone) {
      world_gone = 1;
      continue; /* one more pass: the world waited for our acks before exiting */
    }
    if (world_gone) break;
    /* --no-spawn: Truth and Event are separate writers, so run_end can
     * overtake the last Truth samples: wait for the final tick of every
     * agent (5 s at most). */
    if (R->o->no_spawn && end_tick >= 0 &&
        (truth_at(&R->rec, end_tick) >= s->n_agents || sdd_now_s() - end_seen_s > 5.0))
      break;
    if (sdd_stop && !stopping) {
      /* Ctrl-C: the world announces the end and waits for our acks. */
      stopping = 1;
      if (R->kids.n) procs_signal_stop(&R->kids, 0);
      else break;
    }
    if (sdd_now_s() - heard > silence_s) {
      fprintf(stderr, "\nswarmdock: no data from the world for %.0f s: giving up\n", silence_s);
      fprintf(R->log, "no data from the world for %.0f s\n", silence_s);
      R->failed = 1;
    }
  }
  take(R, 0);
  /* The agents wrote their last AgentStatus before their last Command, but
   * on another writer than the world's Truth: wait (1 s at most) until
   * every agent live at the last tick has one there. */
  const double t_wait = sdd_now_s();
  while (!R->failed && statuses_short(&R->rec) && sdd_now_s() - t_wait < 1.0) {
    dds_sleepfor(DDS_MSECS(20));
    take(R, 0);
  }
  rec_sort(&R->rec);
  if (R->kids.n) procs_stop(&R->kids, 3.0);
  if (R->kids.n) R->world_code = procs_exit_code(&R->kids, 0);
  show(R, 1);
}

/* The verdict, the outputs; the exit code. */
static int finish(run *R) {
  asm_status fst;
  asm_status_of(R->assembly, &R->s, &R->rec, &fst);
  const report_end end = {.interrupted = sdd_stop != 0, .run_failed = R->failed, .no_spawn = R->o->no_spawn,
                          .world_exit = R->world_code};
  report_verdict v;
  report_verdict_of(&R->s, &R->rec, R->assembly, &fst, &end, &v);
  const report_run sum = {
    .assembly = R->assembly,
    .formation = &fst,
    .reason = v.reason,
    .completed = v.completed,
    .wall_time_s = sdd_now_s() - R->t_start_s,
    .startup_s = R->t_first_s > 0 ? R->t_first_s - R->t_start_s : 0.0,
    .scenario_yaml = R->yaml,
  };
  int code = v.exit_code;
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/telemetry", R->dir);
  int wr = rec_write_csv(&R->rec, path, &R->s);
  if (wr == 0) wr = report_summary(R->dir, &R->s, &R->rec, &sum);
  if (wr != 0) {
    fprintf(stderr, "swarmdock: %s: cannot write outputs (%s)\n", R->dir, strerror(-wr));
    code = REPORT_EXIT_FAILED;
  } else if (!R->o->no_plots && R->rec.n_truth && report_plots(R->dir, &R->s, &R->rec, R->log) != 0) {
    fprintf(stderr, "swarmdock: plots failed (see %s/log.txt)\n", R->dir);
  }
  fprintf(R->log, "reason: %s; completed: %s; exit %d\n", v.reason, v.completed ? "true" : "false", code);
  if (!R->o->quiet) fprintf(stderr, "[swarmdock] %s: %s\n", v.reason, v.completed ? "completed" : "not completed");
  printf("%s\n", R->dir);
  return code;
}

static void run_free(run *R) {
  progress_fini(&R->pg);
  rec_free(&R->rec);
  if (R->dds_open) sdd_close(&R->dds);
  procs_fini(&R->kids);
  if (R->log) fclose(R->log);
  free(R->yaml);
  free(R->assembly);
  scn_free(&R->s);
}

static int cmd_run(const options *o) {
  run *R = calloc(1, sizeof *R);
  if (!R) {
    fprintf(stderr, "swarmdock: out of memory\n");
    return REPORT_EXIT_FAILED;
  }
  R->o = o;
  R->t_start_s = sdd_now_s();
  R->t_first_s = -1.0;
  R->world_code = -1;
  int code = load(o, 1, &R->s, &R->assembly);
  if (code != REPORT_EXIT_OK) {
    free(R);
    return code;
  }

  const rundir_params rp = {.out = o->out, .force = o->force, .name = R->s.name, .seed = R->s.seed};
  char err[RUNDIR_ERR_LEN];
  if (rundir_make(&rp, R->dir, sizeof R->dir, err) != RUNDIR_OK) {
    fprintf(stderr, "%s\n", err);
    code = REPORT_EXIT_USAGE;
    goto out;
  }
  R->yaml = scn_emit(&R->s);
  if (rundir_open(R->dir, R->yaml, &R->log) != RUNDIR_OK) {
    fprintf(stderr, "swarmdock: %s: cannot write the run directory (%s)\n", R->dir, strerror(errno));
    code = REPORT_EXIT_FAILED;
    goto out;
  }
  fprintf(R->log, "swarmdock run %s -> %s (seed %llu, domain %u)\n", o->scenario, R->dir,
          (unsigned long long)R->s.seed, o->domain);

  /* The run's own discovery tag: parallel runs on one domain never match. */
  if (!o->no_spawn) procs_make_tag(R->tag, sizeof R->tag);
  char why[256] = "out of memory";
  R->pp = (progress_params){.out = stderr, .tty = isatty(2), .quiet = o->quiet};
  size_t restarts = 0; /* each kill with restart_after_s starts one process more */
  for (size_t i = 0; i < R->s.n_faults; i++)
    restarts += R->s.faults[i].kind == SCN_FAULT_KILL && R->s.faults[i].restart_after_s > 0.0;
  if (procs_init(&R->kids, R->s.n_agents + 1 + restarts) != PROCS_OK ||
      progress_init(&R->pg, &R->pp, &R->s) != PROGRESS_OK ||
      sdd_open(&R->dds, o->domain, R->tag, why, sizeof why) < 0) {
    fprintf(stderr, "swarmdock: %s\n", why);
    fprintf(R->log, "%s\n", why);
    code = REPORT_EXIT_FAILED;
    goto out;
  }
  R->dds_open = 1;
  sdd_catch_stop();
  R->rd_truth = sdd_recorder_reader(&R->dds, SDD_TRUTH);
  R->rd_event = sdd_recorder_reader(&R->dds, SDD_EVENT);
  R->rd_status = sdd_recorder_reader(&R->dds, SDD_AGENT_STATUS);

  R->failed = publish_setup(R) != 0;
  if (R->failed) fprintf(stderr, "swarmdock: cannot publish the scenario\n");
  if (!R->failed && !o->no_spawn) R->failed = spawn_all(R) != PROCS_OK;
  record(R);
  code = finish(R);
out:
  run_free(R);
  free(R);
  return code;
}

/* ---- diff ---------------------------------------------------------------- */

static int cmd_diff(int argc, char **argv) {
  const char *dir[2] = {NULL, NULL};
  diff_params p = {.top_n = DIFF_TOP_DEFAULT};
  for (int i = 2; i < argc; i++) {
    uint64_t v;
    if (!strcmp(argv[i], "--help")) {
      usage(stdout);
      return REPORT_EXIT_OK;
    } else if (!strcmp(argv[i], "--top") && i + 1 < argc) {
      if (parse_u64(argv[++i], 100000, &v) || v == 0) {
        fprintf(stderr, "swarmdock: --top: expected an integer 1..100000, got '%s'\n", argv[i]);
        return REPORT_EXIT_USAGE;
      }
      p.top_n = (size_t)v;
    } else if (argv[i][0] == '-') {
      fprintf(stderr, "swarmdock: %s: unknown or incomplete option (see --help)\n", argv[i]);
      return REPORT_EXIT_USAGE;
    } else if (!dir[0] || !dir[1]) {
      dir[dir[0] ? 1 : 0] = argv[i];
    } else {
      fprintf(stderr, "swarmdock: %s: unexpected argument (two run directories only)\n", argv[i]);
      return REPORT_EXIT_USAGE;
    }
  }
  if (!dir[1]) {
    fprintf(stderr, "swarmdock: diff: RUN_A RUN_B: two run directories required (see --help)\n");
    return REPORT_EXIT_USAGE;
  }
  char err[DIFF_ERR_LEN];
  const int r = diff_runs(&p, dir[0], dir[1], stdout, err);
  if (r >= 0) return r;
  fprintf(stderr, "%s\n", r == DIFF_EINPUT ? err : diff_strerror(r));
  return r == DIFF_EINPUT ? REPORT_EXIT_USAGE : REPORT_EXIT_FAILED;
}

int main(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? REPORT_EXIT_USAGE : REPORT_EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    sd_build_print_version(stdout, "swarmdock");
    return REPORT_EXIT_OK;
  }
  options o;
  if (!strcmp(argv[1], "run") || !strcmp(argv[1], "check")) {
    for (int i = 2; i < argc; i++)
      if (!strcmp(argv[i], "--help")) {
        usage(stdout);
        return REPORT_EXIT_OK;
      }
    if (parse_options(argc, argv, &o) != 0) return REPORT_EXIT_USAGE;
    return argv[1][0] == 'r' ? cmd_run(&o) : cmd_check(&o);
  }
  if (!strcmp(argv[1], "campaign")) return campaign_cmd(argc, argv);
  if (!strcmp(argv[1], "diff")) return cmd_diff(argc, argv);
  fprintf(stderr, "swarmdock: %s: unknown command (expected run, check, campaign or diff; see --help)\n", argv[1]);
  return REPORT_EXIT_USAGE;
}
