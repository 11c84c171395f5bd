/* campaign_run.c — a campaign's runs as child processes (campaign.h,
 * camp_run): each `swarmdock run` of one (case, seed), at most `jobs` at
 * once, in its own process group so a Ctrl-C at the terminal reaches the
 * campaign alone, which then stops each run with SIGTERM (a run stops its
 * world and agents and still writes its directory). */
#include "campaign.h"
#include "rundir.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define CAMP_STOP_GRACE_S 60.0 /* [s] after SIGTERM, SIGKILL */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

uint32_t camp_domain_of(uint32_t base, size_t n_agents, unsigned j) {
  const size_t per = CAMP_PARTICIPANTS_PER_DOMAIN / (n_agents + 2);
  return base + (uint32_t)(j / (per ? per : 1));
}

static void run_dir(const camp_run_params *p, const campaign *c, size_t i, size_t k, char *out, size_t len) {
  snprintf(out, len, "%s/%s/seed-%llu", p->dir, c->cases[i].name, (unsigned long long)c->seeds[k]);
}

/* Every run's directory with its input.yaml. */
static int write_inputs(const campaign *c, const camp_run_params *p, char err[CAMP_ERR_LEN]) {
  for (size_t i = 0; i < c->n_cases; i++)
    for (size_t k = 0; k < c->n_seeds; k++) {
      char dir[PATH_MAX - 16], path[PATH_MAX];
      run_dir(p, c, i, k, dir, sizeof dir);
      char *y;
      int r = camp_build(c, i, c->seeds[k], &y, err);
      if (r) return r;
      int e = rundir_mkdir_p(dir);
      FILE *f = NULL;
      if (e == 0) {
        snprintf(path, sizeof path, "%s/input.yaml", dir);
        f = fopen(path, "w");
        if (!f) e = -errno;
      }
      if (f) {
        if (fputs(y, f) < 0) e = -errno;
        if (fclose(f) != 0 && !e) e = -errno;
      }
      snprintf(path, sizeof path, "%s/summary.json", dir); /* a previous campaign's (--force) */
      if (!e && unlink(path) != 0 && errno != ENOENT) e = -errno;
      free(y);
      if (e) {
        snprintf(err, CAMP_ERR_LEN, "swarmdock: %.900s: cannot write (%s)", dir, strerror(-e));
        return CAMP_EIO;
      }
    }
  return CAMP_OK;
}

typedef struct slot {
  pid_t pid;
  size_t index;   /* into results: case * n_seeds + seed index */
  double t0_s;
} slot;

/* Start run index idx in job slot j; its pid, or -1. */
static pid_t start(const campaign *c, const camp_run_params *p, size_t idx, unsigned j) {
  const size_t i = idx / c->n_seeds, k = idx % c->n_seeds;
  char dir[PATH_MAX - 16], in[PATH_MAX], out[PATH_MAX], dom[16];
  run_dir(p, c, i, k, dir, sizeof dir);
  snprintf(in, sizeof in, "%s/input.yaml", dir);
  snprintf(out, sizeof out, "%s/output.txt", dir);
  snprintf(dom, sizeof dom, "%u", camp_domain_of(p->domain, c->n_agents, j));
  char *argv[] = {"swarmdock", "run", in, "--out", dir, "--force", "--quiet", "--domain", dom,
                  p->no_plots ? "--no-plots" : NULL, NULL};
  if (p->log) fflush(p->log);
  if (p->progress) fflush(p->progress);
  const int fd = open(out, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    /* only async-signal-safe calls from here */
    setpgid(0, 0);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    const int nul = open("/dev/null", O_RDONLY);
    if (nul >= 0) dup2(nul, 0);
    dup2(fd, 1);
    dup2(fd, 2);
    execv(p->exe, argv);
    _exit(127);
  }
  close(fd);
  if (pid > 0) setpgid(pid, pid); /* either side may win the race; both set the same group */
  return pid;
}

/* "1h02m", "4m05s", "12s". */
static void fmt_dur(double s, char *out, size_t len) {
  if (!isfinite(s) || s < 0) s = 0;
  const long t = (long)(s + 0.5);
  if (t >= 3600) snprintf(out, len, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else if (t >= 60) snprintf(out, len, "%ldm%02lds", t / 60, t % 60);
  else snprintf(out, len, "%lds", t);
}

int camp_run(const campaign *c, const camp_run_params *p, camp_result *res, int *interrupted,
             char err[CAMP_ERR_LEN]) {
  if (!c || !p || !p->exe || !p->dir || !res || !interrupted || !err || p->jobs == 0) return CAMP_EINVAL;
  *interrupted = 0;
  const size_t total = c->n_cases * c->n_seeds;
  for (size_t i = 0; i < total; i++) {
    memset(&res[i], 0, sizeof res[i]);
    res[i].state = CAMP_RUN_PENDING;
    res[i].exit_code = -1;
    res[i].telemetry_gaps = -1;
    res[i].completion_time_s = res[i].propellant_kg = res[i].delta_v_mps = res[i].max_latch_load_N = NAN;
  }
  int r = write_inputs(c, p, err);
  if (r) return r;
  slot *sl = calloc(p->jobs, sizeof *sl);
  if (!sl) return CAMP_ENOMEM;
  size_t next = 0, running = 0, done = 0, failed = 0, not_run = 0;
  const double t_start = now_s();
  double t_stop = -1.0;
  while (next < total || running > 0) {
    const int stopping = p->stop && *p->stop;
    if (stopping && t_stop < 0) {
      t_stop = now_s();
      *interrupted = next < total || running > 0;
      for (unsigned j = 0; j < p->jobs; j++)
        if (sl[j].pid > 0) kill(sl[j].pid, SIGTERM);
      if (p->progress) fprintf(p->progress, "\n[campaign] stopping %zu running run(s)\n", running);
    }
    if (stopping && t_stop >= 0 && now_s() - t_stop > CAMP_STOP_GRACE_S)
      for (unsigned j = 0; j < p->jobs; j++)
        if (sl[j].pid > 0) kill(sl[j].pid, SIGKILL);
    /* started seed by seed: run order (seed k, case i) -> results index i * n_seeds + k */
    while (!stopping && running < p->jobs && next < total) {
      const size_t idx = (next % c->n_cases) * c->n_seeds + next / c->n_cases;
      unsigned j = 0;
      while (sl[j].pid > 0) j++;
      const pid_t pid = start(c, p, idx, j);
      next++;
      if (pid < 0) {
        res[idx].state = CAMP_RUN_DONE; /* could not be started: not run */
        res[idx].exit_code = -1;
        not_run++;
        done++;
        if (p->log) fprintf(p->log, "cannot start %s seed %llu: %s\n", c->cases[idx / c->n_seeds].name,
                            (unsigned long long)c->seeds[idx % c->n_seeds], strerror(errno));
        continue;
      }
      sl[j] = (slot){pid, idx, now_s()};
      running++;
      if (p->log)
        fprintf(p->log, "start %s seed %llu (pid %d)\n", c->cases[idx / c->n_seeds].name,
                (unsigned long long)c->seeds[idx % c->n_seeds], (int)pid);
    }
    int st;
    const pid_t pid = waitpid(-1, &st, WNOHANG);
    if (pid <= 0) {
      if (pid < 0 && errno == ECHILD) break; /* nothing left (should not happen with running > 0) */
      struct timespec ts = {0, 50 * 1000 * 1000};
      nanosleep(&ts, NULL);
      continue;
    }
    unsigned j = 0;
    while (j < p->jobs && sl[j].pid != pid) j++;
    if (j == p->jobs) continue; /* not one of ours */
    const size_t idx = sl[j].index, i = idx / c->n_seeds, k = idx % c->n_seeds;
    camp_result *rr = &res[idx];
    rr->exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    rr->wall_time_s = now_s() - sl[j].t0_s;
    sl[j].pid = 0;
    running--;
    char dir[PATH_MAX - 16];
    run_dir(p, c, i, k, dir, sizeof dir);
    camp_read_run(dir, rr);
    /* stopped by us: not a result (unless it had ended by itself) */
    const int stopped = t_stop >= 0 && (!rr->have_summary || !strcmp(rr->reason, "interrupted") || rr->exit_code < 0);
    rr->state = stopped ? CAMP_RUN_PENDING : CAMP_RUN_DONE;
    if (p->log)
      fprintf(p->log, "end %s seed %llu: exit %d, %s%s\n", c->cases[i].name, (unsigned long long)c->seeds[k],
              rr->exit_code, rr->have_summary ? rr->reason : "no summary.json", stopped ? " (stopped)" : "");
    if (stopped) continue;
    done++;
    if (camp_run_failed(rr)) not_run++;
    else if (!rr->completed) failed++;
    if (p->progress) {
      const double el = now_s() - t_start;
      char e[32], left[32];
      fmt_dur(el, e, sizeof e);
      fmt_dur(el / (double)done * (double)(total - done), left, sizeof left);
      fprintf(p->progress, "[campaign] %zu/%zu runs done, %zu failed, %zu not run, %s elapsed, ~%s left  (%s seed %llu: exit %d, %s)\n",
              done, total, failed, not_run, e, left, c->cases[i].name, (unsigned long long)c->seeds[k],
              rr->exit_code, rr->have_summary ? rr->reason : "no summary.json");
    }
  }
  free(sl);
  return CAMP_OK;
}
