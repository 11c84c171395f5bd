/* swarmdock — the orchestrator: `swarmdock run` and `swarmdock check`
 * (DESIGN.md section 4).
 *
 * run:  load the scenario -> make the run directory -> open DDS on the
 *       run's own domain/tag -> publish Scenario and the Plans -> spawn the
 *       world and the agents (unless --no-spawn) -> record Truth and Event
 *       until the world ends the run -> write telemetry, summary and plots.
 * Ctrl-C stops every process and still writes what was recorded.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "assembly.h"
#include "codec.h"
#include "progress.h"
#include "record.h"
#include "report.h"
#include "scenario.h"
#include "sd_dds.h"

extern char **environ;

#define EXIT_OK 0
#define EXIT_CRITERIA 1
#define EXIT_USAGE 2
#define EXIT_FAILED 3

typedef struct options {
  const char *scenario;
  const char *out;
  int force, no_spawn, realtime, quiet, no_plots;
  int have_seed;
  uint64_t seed;
  uint32_t domain;
} options;

typedef struct child {
  pid_t pid;
  int32_t id;      /* 0 = the world */
  int status;      /* waitpid status once exited */
  int exited;
} child;




static void usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock run SCENARIO.yaml [--out DIR] [--force] [--seed S] [--domain D]\n"
          "                     [--no-spawn] [--realtime] [--quiet] [--no-plots]\n"
          "       swarmdock check SCENARIO.yaml\n"
          "       swarmdock --help\n"
          "\n"
          "run    runs the scenario: spawns swarmdock-world and one swarmdock-agent per\n"
          "       cubesat (found beside this executable, else on PATH) on DDS domain D\n"
          "       (default 0) with a discovery tag of its own, so parallel runs never mix;\n"
          "       with --no-spawn it waits for a world and agents started elsewhere on\n"
          "       domain D (no tag).  Writes DIR (default runs/<name>-<seed>/, with a\n"
          "       numeric suffix when taken; an existing non-empty --out needs --force).\n"
          "       --no-plots: telemetry and summary only, no figures (benches: gnuplot\n"
          "       over 54 agents takes seconds).\n"
          "check  validates the scenario and prints it resolved (defaults filled in).\n"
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
  return 0;
}

/* ---- the run directory ------------------------------------------------- */

static int mkdir_p(const char *path) {
  char tmp[PATH_MAX];
  if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp) return -ENAMETOOLONG;
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -errno;
    *p = '/';
  }
  if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -errno;
  return 0;
}

static int dir_has_entries(const char *path) {
  DIR *d = opendir(path);
  if (!d) return errno == ENOENT ? 0 : 1;
  struct dirent *e;
  int n = 0;
  while ((e = readdir(d)) != NULL)
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
  closedir(d);
  return n > 0;
}

static int make_run_dir(const options *o, const scn_scenario *s, char *dir, size_t len) {
  if (o->out) {
    struct stat st;
    if (stat(o->out, &st) == 0 && !S_ISDIR(st.st_mode)) {
      fprintf(stderr, "swarmdock: --out: %s exists and is not a directory\n", o->out);
      return -1;
    }
    if (!o->force && dir_has_entries(o->out)) {
      fprintf(stderr, "swarmdock: --out: %s is not empty (use --force to write into it)\n", o->out);
      return -1;
    }
    snprintf(dir, len, "%s", o->out);
  } else {
    /* the final mkdir claims the name, so parallel runs never share one */
    if (mkdir_p("runs") != 0) {
      fprintf(stderr, "swarmdock: runs: cannot create (%s)\n", strerror(errno));
      return -1;
    }
    snprintf(dir, len, "runs/%s-%llu", s->name, (unsigned long long)s->seed);
    for (int k = 1; mkdir(dir, 0777) != 0; k++) {
      if (errno != EEXIST) {
        fprintf(stderr, "swarmdock: %s: cannot create (%s)\n", dir, strerror(errno));
        return -1;
      }
      snprintf(dir, len, "runs/%s-%llu-%d", s->name, (unsigned long long)s->seed, k);
    }
  }
  char sub[PATH_MAX];
  int r = mkdir_p(dir);
  snprintf(sub, sizeof sub, "%s/telemetry", dir);
  if (r == 0) r = mkdir_p(sub);
  snprintf(sub, sizeof sub, "%s/plots", dir);
  if (r == 0) r = mkdir_p(sub);
  if (r != 0) {
    fprintf(stderr, "swarmdock: --out: cannot create %s (%s)\n", dir, strerror(-r));
    return -1;
  }
  return 0;
}

/* ---- processes --------------------------------------------------------- */

/* Our sibling executable if present, else the bare name (PATH). */
static void find_exe(const char *name, char *out, size_t len) {
  char self[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    if (slash) {
      *slash = '\0';
      if (snprintf(out, len, "%s/%s", self, name) < (int)len && access(out, X_OK) == 0) return;
    }
  }
  snprintf(out, len, "%s", name);
}

static pid_t spawn(char *const argv[], int log_fd) {
  posix_spawn_file_actions_t fa;
  posix_spawnattr_t at;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 1);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 2);
  posix_spawnattr_init(&at);
  /* Own process group: Ctrl-C reaches the orchestrator, which stops the
   * children in order (world first, so it can announce the end). */
  posix_spawnattr_setpgroup(&at, 0);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  posix_spawnattr_setsigdefault(&at, &def);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  pid_t pid;
  int r = posix_spawnp(&pid, argv[0], &fa, &at, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  return r == 0 ? pid : -1;
}

static void reap(child *c, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (c[i].exited || c[i].pid <= 0) continue;
    int st;
    pid_t p = waitpid(c[i].pid, &st, WNOHANG);
    if (p == c[i].pid) {
      c[i].exited = 1;
      c[i].status = st;
    }
  }
}

/* SIGTERM, wait up to grace_s, then SIGKILL. */
static void stop_children(child *c, size_t n, double grace_s) {
  for (size_t i = 0; i < n; i++)
    if (c[i].pid > 0 && !c[i].exited) kill(c[i].pid, SIGTERM);
  double t0 = sdd_now_s();
  for (;;) {
    reap(c, n);
    size_t alive = 0;
    for (size_t i = 0; i < n; i++) alive += c[i].pid > 0 && !c[i].exited;
    if (alive == 0) return;
    if (sdd_now_s() - t0 > grace_s) break;
    usleep(20000);
  }
  for (size_t i = 0; i < n; i++)
    if (c[i].pid > 0 && !c[i].exited) kill(c[i].pid, SIGKILL);
  for (size_t i = 0; i < n; i++)
    if (c[i].pid > 0 && !c[i].exited) {
      waitpid(c[i].pid, &c[i].status, 0);
      c[i].exited = 1;
    }
}

/* ---- DDS --------------------------------------------------------------- */

static int publish_setup(const sdd_ctx *d, const scn_scenario *s, char *yaml, dds_entity_t *wr_scn,
                         dds_entity_t *wr_plan) {
  *wr_scn = sdd_writer(d, SDD_SCENARIO);
  *wr_plan = sdd_writer(d, SDD_PLAN);
  if (*wr_scn < 0 || *wr_plan < 0) return -1;
  swarm_Scenario m = {.version = swarm_SCHEMA_VERSION, .name = (char *)s->name, .seed = s->seed, .yaml = yaml};
  if (dds_write(*wr_scn, &m) < 0) return -1;
  swarm_Task *tasks = calloc(s->n_tasks ? s->n_tasks : 1, sizeof *tasks);
  if (!tasks) return -1;
  int ret = 0;
  for (size_t i = 0; i < s->n_agents && ret == 0; i++) {
    swarm_Plan p;
    const int r = codec_plan(s, s->agents[i].id, tasks, s->n_tasks, &p);
    if (r != CODEC_OK) {
      fprintf(stderr, "swarmdock: agent %d's plan: %s\n", s->agents[i].id, codec_strerror(r));
      ret = -1;
    } else if (dds_write(*wr_plan, &p) < 0) {
      ret = -1;
    }
  }
  free(tasks);
  return ret;
}

static void show_progress(progress_state *pg, const progress_params *pp, const scn_scenario *s,
                          const recorder *r, const asm_plan *a, double t_start, int final) {
  const progress_in in = {.s = s, .r = r, .a = a, .wall_s = sdd_now_s(), .t_start_wall_s = t_start, .final = final};
  progress_step(pg, pp, &in);
}

/* Truth samples recorded for `tick` (one per agent when it is complete). */
static size_t truth_at(const recorder *r, int64_t tick) {
  size_t n = 0;
  for (size_t i = r->n_truth; i-- > 0;)
    if (r->truth[i].tick == tick) n++;
  return n;
}

/* Everything a scenario needs before it runs, after --seed: the dispersal
 * for that seed, the formation planned into tasks (assembly.h), and the
 * resolved text re-parsed as every other process will parse it. */
static int prepare(scn_scenario *s, const char *origin, asm_plan *a, char err[SCN_ERR_LEN]) {
  if (scn_apply_dispersal(s, err) != SCN_OK) return EXIT_USAGE;
  if (asm_expand(s, origin, a, err) != SCN_OK) return EXIT_USAGE;
  char *y = scn_emit(s);
  scn_scenario back;
  const int ok = y && scn_parse(&back, y, strlen(y), "resolved scenario", err) == SCN_OK;
  if (ok) scn_free(&back);
  free(y);
  return ok ? EXIT_OK : EXIT_FAILED;
}

static int cmd_check(const char *path) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  if (scn_load(&s, path, err) != SCN_OK) {
    fprintf(stderr, "%s\n", err);
    return EXIT_USAGE;
  }
  asm_plan *a = calloc(1, sizeof *a);
  int pc = a ? EXIT_OK : EXIT_FAILED;
  if (pc == EXIT_OK && scn_check_runnable(&s, path, err) != SCN_OK) pc = EXIT_USAGE;
  if (pc == EXIT_OK) pc = prepare(&s, path, a, err);
  free(a);
  if (pc != EXIT_OK) {
    fprintf(stderr, "%s\n", err);
    scn_free(&s);
    return pc;
  }
  char *y = scn_emit(&s);
  int ok = y != NULL;
  if (ok) fputs(y, stdout);
  free(y);
  scn_free(&s);
  return ok ? EXIT_OK : EXIT_FAILED;
}

static int cmd_run(const options *o) {
  const double t_start = sdd_now_s();
  scn_scenario s;
  char err[SCN_ERR_LEN];
  if (scn_load(&s, o->scenario, err) != SCN_OK) {
    fprintf(stderr, "%s\n", err);
    return EXIT_USAGE;
  }
  if (scn_check_runnable(&s, o->scenario, err) != SCN_OK) {
    fprintf(stderr, "%s\n", err);
    scn_free(&s);
    return EXIT_USAGE;
  }
  if (o->have_seed) s.seed = o->seed;
  asm_plan *assembly = calloc(1, sizeof *assembly);
  int pc = assembly ? prepare(&s, o->scenario, assembly, err) : EXIT_FAILED;
  if (pc != EXIT_OK) {
    fprintf(stderr, "%s\n", assembly ? err : "swarmdock: out of memory");
    free(assembly);
    scn_free(&s);
    return pc;
  }
  char dir[PATH_MAX - 64];
  if (make_run_dir(o, &s, dir, sizeof dir) != 0) {
    free(assembly);
    scn_free(&s);
    return EXIT_USAGE;
  }
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/log.txt", dir);
  FILE *log = fopen(path, "w");
  char *yaml = scn_emit(&s);
  snprintf(path, sizeof path, "%s/scenario.yaml", dir);
  FILE *fy = fopen(path, "w");
  if (!log || !yaml || !fy || fputs(yaml, fy) < 0 || fclose(fy) != 0) {
    fprintf(stderr, "swarmdock: %s: cannot write the run directory (%s)\n", dir, strerror(errno));
    if (log) fclose(log);
    free(yaml);
    free(assembly);
    scn_free(&s);
    return EXIT_FAILED;
  }
  setvbuf(log, NULL, _IOLBF, 0);
  fprintf(log, "swarmdock run %s -> %s (seed %llu, domain %u)\n", o->scenario, dir,
          (unsigned long long)s.seed, o->domain);

  /* The run's own discovery tag: parallel runs on one domain never match. */
  char tag[SDD_TAG_LEN] = "";
  if (!o->no_spawn) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    snprintf(tag, sizeof tag, "sd-%d-%lx", (int)getpid(), (unsigned long)ts.tv_nsec);
  }
  sdd_ctx d;
  char why[256] = "out of memory";
  int code = EXIT_FAILED;
  const char *reason = "run failed";
  child *kids = calloc(s.n_agents + 1, sizeof *kids);
  recorder rec;
  memset(&rec, 0, sizeof rec);
  const progress_params pp = {.out = stderr, .tty = isatty(2), .quiet = o->quiet};
  progress_state pg;
  memset(&pg, 0, sizeof pg);
  if (!kids || progress_init(&pg, &pp, &s) != PROGRESS_OK || sdd_open(&d, o->domain, tag, why, sizeof why) < 0) {
    fprintf(stderr, "swarmdock: %s\n", why);
    fprintf(log, "%s\n", why);
    fclose(log);
    progress_fini(&pg);
    free(kids);
    free(yaml);
    free(assembly);
    scn_free(&s);
    return EXIT_FAILED;
  }
  sdd_catch_stop();

  dds_entity_t rd_truth = sdd_reader(&d, SDD_TRUTH);
  dds_entity_t rd_event = sdd_reader(&d, SDD_EVENT);
  /* The recorder polls (every 50 ms) rather than waking on every sample:
   * the readers are keep-all with unlimited resources, so nothing is lost
   * or blocked meanwhile, and the world and agents keep the CPU. */
  dds_entity_t wr_scn, wr_plan;
  int failed = publish_setup(&d, &s, yaml, &wr_scn, &wr_plan) != 0;
  if (failed) fprintf(stderr, "swarmdock: cannot publish the scenario\n");

  size_t nk = 0;
  if (!failed && !o->no_spawn) {
    char world_exe[PATH_MAX], agent_exe[PATH_MAX], dom[16], idb[16];
    find_exe("swarmdock-world", world_exe, sizeof world_exe);
    find_exe("swarmdock-agent", agent_exe, sizeof agent_exe);
    snprintf(dom, sizeof dom, "%u", o->domain);
    char *wargv[] = {world_exe, "--domain", dom, "--tag", tag, o->realtime ? "--realtime" : NULL, NULL};
    kids[nk].id = 0;
    kids[nk].pid = spawn(wargv, fileno(log));
    if (kids[nk++].pid < 0) failed = 1;
    for (size_t i = 0; i < s.n_agents && !failed; i++) {
      snprintf(idb, sizeof idb, "%d", s.agents[i].id);
      char *aargv[] = {agent_exe, "--id", idb, "--domain", dom, "--tag", tag, NULL};
      kids[nk].id = s.agents[i].id;
      kids[nk].pid = spawn(aargv, fileno(log));
      if (kids[nk++].pid < 0) failed = 1;
    }
    if (failed) fprintf(stderr, "swarmdock: cannot start %s / %s (%s)\n", world_exe, agent_exe, strerror(errno));
  }

  /* Record until the world has ended the run (and, when spawned, exited). */
  const double silence_s = s.timeouts.startup_s + s.timeouts.tick_s + 30.0;
  double heard = sdd_now_s(), t_first = -1.0;
  const rec_event *end_ev = NULL;
  int64_t end_tick = -1; /* tick of run_end, once seen */
  double end_seen_s = 0.0;
  int world_gone = 0, world_code = -1, stopping = 0;
  void *buf[256] = {NULL};
  dds_sample_info_t si[256];
  while (!failed) {
    dds_sleepfor(DDS_MSECS(50)); /* the recorder polls (above) */
    int n, got = 0;
    while ((n = dds_take(rd_truth, buf, si, 256, 256)) > 0) {
      for (int i = 0; i < n; i++)
        if (si[i].valid_data && rec_add_truth(&rec, buf[i]) != 0) failed = 1;
      dds_return_loan(rd_truth, buf, n);
      got = 1;
    }
    while ((n = dds_take(rd_event, buf, si, 256, 256)) > 0) {
      for (int i = 0; i < n; i++) {
        if (!si[i].valid_data) continue;
        const swarm_Event *e = buf[i];
        if (rec_add_event(&rec, e) != 0) failed = 1;
        progress_event(&pg, &pp, e);
        fprintf(log, "event t=%.3f tick=%lld %s agent=%d %s\n", (double)e->t_ns * 1e-9,
                (long long)e->tick, e->kind, e->agent, e->detail);
      }
      dds_return_loan(rd_event, buf, n);
      got = 1;
    }
    if (got) heard = sdd_now_s();
    if (rec.n_truth && t_first < 0) t_first = sdd_now_s();
    show_progress(&pg, &pp, &s, &rec, assembly, t_start, 0);
    if (end_tick < 0 && (end_ev = rec_find_event(&rec, "run_end")) != NULL) {
      end_tick = end_ev->tick;
      end_seen_s = sdd_now_s();
    }
    reap(kids, nk);
    if (nk && kids[0].exited && !world_gone) {
      world_gone = 1;
      world_code = WIFEXITED(kids[0].status) ? WEXITSTATUS(kids[0].status) : -1;
      continue; /* one more pass: the world waited for our acks before exiting */
    }
    if (world_gone) break;
    /* --no-spawn: Truth and Event are separate writers, so run_end can
     * overtake the last Truth samples: wait for the final tick of every
     * agent (5 s at most). */
    if (o->no_spawn && end_tick >= 0 &&
        (truth_at(&rec, end_tick) >= s.n_agents || sdd_now_s() - end_seen_s > 5.0))
      break;
    if (sdd_stop && !stopping) {
      /* Ctrl-C: the world announces the end and waits for our acks. */
      stopping = 1;
      if (nk) kill(kids[0].pid, SIGTERM);
      else break;
    }
    if (sdd_now_s() - heard > silence_s) {
      fprintf(stderr, "\nswarmdock: no data from the world for %.0f s: giving up\n", silence_s);
      fprintf(log, "no data from the world for %.0f s\n", silence_s);
      failed = 1;
    }
  }
  /* Drain what is left. */
  int n;
  while ((n = dds_take(rd_truth, buf, si, 256, 256)) > 0) {
    for (int i = 0; i < n; i++)
      if (si[i].valid_data) rec_add_truth(&rec, buf[i]);
    dds_return_loan(rd_truth, buf, n);
  }
  while ((n = dds_take(rd_event, buf, si, 256, 256)) > 0) {
    for (int i = 0; i < n; i++)
      if (si[i].valid_data) rec_add_event(&rec, buf[i]);
    dds_return_loan(rd_event, buf, n);
  }
  rec_sort(&rec);
  if (nk) stop_children(kids, nk, 3.0);
  if (nk && !world_gone && kids[0].exited)
    world_code = WIFEXITED(kids[0].status) ? WEXITSTATUS(kids[0].status) : -1;
  show_progress(&pg, &pp, &s, &rec, assembly, t_start, 1);

  /* Verdict: the world's reason, overridden by a lost agent. */
  end_ev = rec_find_event(&rec, "run_end");
  reason = end_ev ? end_ev->detail : sdd_stop ? "interrupted" : "world ended without run_end";
  const rec_event *lost = rec_find_event(&rec, "agent_lost");
  char lost_reason[64];
  if (lost && end_ev && strcmp(reason, "interrupted")) {
    snprintf(lost_reason, sizeof lost_reason, "agent %d lost", lost->agent);
    reason = lost_reason;
  }
  /* every contact that is not a capture fails the run (DESIGN.md section 3) */
  const rec_event *col = rec_find_event(&rec, "collision");
  char col_reason[96];
  if (col && end_ev && strcmp(reason, "interrupted")) {
    snprintf(col_reason, sizeof col_reason, "collision: agent %d with agent %d", col->agent,
             col->peer_agent);
    reason = col_reason;
  }
  const int criteria = s.success_all_tasks_done && s.n_tasks > 0;
  const int world_ok = o->no_spawn ? end_ev != NULL : world_code == 0;
  /* a formation run completes only with the formation complete */
  asm_status fst;
  asm_status_of(assembly, &s, &rec, &fst);
  char fm_reason[96];
  if (assembly->on && !fst.complete && !strcmp(reason, "success")) {
    snprintf(fm_reason, sizeof fm_reason, "formation incomplete: %d of %d latches, edge error %.3g m",
             fst.edges_latched, fst.edges, fst.max_edge_error_m);
    reason = fm_reason;
  }
  report_run run = {
    .assembly = assembly,
    .formation = &fst,
    .reason = reason,
    .completed = world_ok && !lost && !col &&
                 (!strcmp(reason, "success") || (!criteria && !strcmp(reason, "duration reached"))),
    .wall_time_s = sdd_now_s() - t_start,
    .startup_s = t_first > 0 ? t_first - t_start : 0.0,
  };
  if (failed || !world_ok || (end_ev && !strcmp(end_ev->detail, "startup failed")))
    code = sdd_stop ? EXIT_CRITERIA : EXIT_FAILED;
  else
    code = run.completed ? EXIT_OK : EXIT_CRITERIA;
  if (!end_ev && sdd_stop) code = EXIT_CRITERIA;

  snprintf(path, sizeof path, "%s/telemetry", dir);
  int wr = rec_write_csv(&rec, path, &s);
  if (wr == 0) wr = report_summary(dir, &s, &rec, &run);
  if (wr != 0) {
    fprintf(stderr, "swarmdock: %s: cannot write outputs (%s)\n", dir, strerror(-wr));
    code = EXIT_FAILED;
  } else if (!o->no_plots && rec.n_truth && report_plots(dir, &s, &rec, log) != 0) {
    fprintf(stderr, "swarmdock: plots failed (see %s/log.txt)\n", dir);
  }
  fprintf(log, "reason: %s; completed: %s; exit %d\n", reason, run.completed ? "true" : "false", code);
  if (!o->quiet) fprintf(stderr, "[swarmdock] %s: %s\n", reason, run.completed ? "completed" : "not completed");
  printf("%s\n", dir);

  progress_fini(&pg);
  rec_free(&rec);
  sdd_close(&d);
  fclose(log);
  free(kids);
  free(yaml);
  free(assembly);
  scn_free(&s);
  return code;
}

int main(int argc, char **argv) {
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? EXIT_USAGE : EXIT_OK;
  }
  options o;
  if (!strcmp(argv[1], "run") || !strcmp(argv[1], "check")) {
    for (int i = 2; i < argc; i++)
      if (!strcmp(argv[i], "--help")) {
        usage(stdout);
        return EXIT_OK;
      }
    if (parse_options(argc, argv, &o) != 0) return EXIT_USAGE;
    return argv[1][0] == 'r' ? cmd_run(&o) : cmd_check(o.scenario);
  }
  fprintf(stderr, "swarmdock: %s: unknown command (expected run or check; see --help)\n", argv[1]);
  return EXIT_USAGE;
}
