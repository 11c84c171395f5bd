/* campaign_cmd.c — `swarmdock campaign CAMPAIGN.yaml [--out DIR] [--jobs J]
 * [--force] [--quiet] [--domain D] [--no-plots]`: load and check the
 * campaign (every run's scenario before anything starts) -> the campaign
 * directory -> the runs -> the tables and plots (docs/campaign.md). */
#include "campaign_cmd.h"

#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "campaign.h"
#include "rundir.h"
#include "report.h"
#include "share.h"

void campaign_usage(FILE *f) {
  fprintf(f,
          "usage: swarmdock campaign CAMPAIGN.yaml [--out DIR] [--jobs J] [--force] [--quiet]\n"
          "                          [--domain D] [--no-plots] [--check]\n"
          "\n"
          "Runs every case of the campaign file with every seed, each a `swarmdock run` of\n"
          "its own (its own discovery tag, on DDS domain D, default 0, and the next ones\n"
          "when the runs at once need more participants than one holds), at most J at once\n"
          "(default: the number of cores), and tabulates the outcomes into DIR (default\n"
          "runs/campaign-<name>/; a non-empty DIR needs --force): campaign.csv, .json, .md,\n"
          "plots/<case>.png, and DIR/<case>/seed-<n>/ per run.  --no-plots: no per-run\n"
          "figures (the campaign's own are drawn).  --check: validate every run's scenario,\n"
          "list the cases and run nothing.  docs/campaign.md has the file format.\n"
          "\n"
          "exit:  0 every run ran (whatever its verdict), 1 a run could not be run (its\n"
          "       exit 3) or the campaign was interrupted, 2 invalid campaign file or\n"
          "       command line (one line FILE:LINE: KEY: what was expected), 3 the\n"
          "       campaign directory or its tables could not be written.\n");
}

static volatile int camp_stop;

static void on_signal(int sig) {
  (void)sig;
  camp_stop = 1;
}

typedef struct camp_opts {
  const char *file, *out;
  char path[PATH_MAX]; /* the campaign file `file` names (share.h) */
  unsigned jobs;
  uint32_t domain;
  int force, quiet, no_plots, check;
} camp_opts;

static int parse_uint(const char *s, unsigned long long max, unsigned long long *out) {
  if (!s || !*s || *s < '0' || *s > '9') return -1;
  char *end;
  errno = 0;
  const unsigned long long v = strtoull(s, &end, 10);
  if (*end || errno || v > max) return -1;
  *out = v;
  return 0;
}

static int parse_opts(int argc, char **argv, camp_opts *o) {
  memset(o, 0, sizeof *o);
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    unsigned long long v;
    if (!strcmp(a, "--out") && i + 1 < argc) {
      o->out = argv[++i];
    } else if (!strcmp(a, "--jobs") && i + 1 < argc) {
      if (parse_uint(argv[++i], 256, &v) || v == 0) {
        fprintf(stderr, "swarmdock: --jobs: expected an integer 1..256, got '%s'\n", argv[i]);
        return -1;
      }
      o->jobs = (unsigned)v;
    } else if (!strcmp(a, "--domain") && i + 1 < argc) {
      if (parse_uint(argv[++i], 232, &v)) {
        fprintf(stderr, "swarmdock: --domain: expected an integer 0..232, got '%s'\n", argv[i]);
        return -1;
      }
      o->domain = (uint32_t)v;
    } else if (!strcmp(a, "--force")) {
      o->force = 1;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = 1;
    } else if (!strcmp(a, "--no-plots")) {
      o->no_plots = 1;
    } else if (!strcmp(a, "--check")) {
      o->check = 1;
    } else if (a[0] == '-') {
      fprintf(stderr, "swarmdock: %s: unknown or incomplete option (see swarmdock campaign --help)\n", a);
      return -1;
    } else if (!o->file) {
      o->file = a;
    } else {
      fprintf(stderr, "swarmdock: %s: unexpected argument (one campaign file only)\n", a);
      return -1;
    }
  }
  if (!o->file) {
    fprintf(stderr, "swarmdock: CAMPAIGN.yaml: required (see swarmdock campaign --help)\n");
    return -1;
  }
  char err[SHARE_ERR_LEN];
  const share_params sp = {.kind = "campaigns", .what = "campaign"};
  if (share_resolve(&sp, o->file, o->path, sizeof o->path, err) != SHARE_OK) {
    fprintf(stderr, "%s\n", err[0] ? err : "swarmdock: CAMPAIGN.yaml: path too long");
    return -1;
  }
  o->file = o->path;
  if (!o->jobs) {
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    o->jobs = n > 0 ? (unsigned)(n > 256 ? 256 : n) : 1;
  }
  return 0;
}

int campaign_cmd(int argc, char **argv) {
  for (int i = 2; i < argc; i++)
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      campaign_usage(stdout);
      return REPORT_EXIT_OK;
    }
  camp_opts o;
  if (parse_opts(argc, argv, &o)) return REPORT_EXIT_USAGE;
  campaign c;
  char err[CAMP_ERR_LEN];
  int r = camp_load(&c, o.file, err);
  if (r == CAMP_OK) r = camp_check(&c, err);
  if (r != CAMP_OK) {
    if (r == CAMP_ENOMEM) snprintf(err, sizeof err, "swarmdock: out of memory");
    fprintf(stderr, "%s\n", err);
    camp_free(&c);
    return r == CAMP_ENOMEM ? REPORT_EXIT_FAILED : REPORT_EXIT_USAGE;
  }
  if (o.check) {
    printf("%s: %zu cases x %zu seeds = %zu runs of %s\n", c.name, c.n_cases, c.n_seeds, c.n_cases * c.n_seeds,
           c.scenario);
    for (size_t i = 0; i < c.n_cases; i++) printf("  %s\n", c.cases[i].name);
    camp_free(&c);
    return REPORT_EXIT_OK;
  }

  if (camp_domain_of(o.domain, c.n_agents, o.jobs - 1) > 232) {
    fprintf(stderr, "swarmdock: --domain: %u runs of %zu agents at once need domains %u..%u (at most 232)\n", o.jobs,
            c.n_agents, o.domain, camp_domain_of(o.domain, c.n_agents, o.jobs - 1));
    camp_free(&c);
    return REPORT_EXIT_USAGE;
  }
  char dir[PATH_MAX / 2];
  if (o.out) snprintf(dir, sizeof dir, "%s", o.out);
  else snprintf(dir, sizeof dir, "runs/campaign-%s", c.name);
  struct stat st;
  if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode)) {
    fprintf(stderr, "swarmdock: --out: %s exists and is not a directory\n", dir);
    camp_free(&c);
    return REPORT_EXIT_USAGE;
  }
  if (!o.force && rundir_has_entries(dir)) {
    fprintf(stderr, "swarmdock: --out: %s is not empty (use --force to write into it)\n", dir);
    camp_free(&c);
    return REPORT_EXIT_USAGE;
  }
  char plots[PATH_MAX], logp[PATH_MAX];
  snprintf(plots, sizeof plots, "%s/plots", dir);
  snprintf(logp, sizeof logp, "%s/campaign.log", dir);
  int e = rundir_mkdir_p(plots);
  FILE *log = e ? NULL : fopen(logp, "we"); /* not inherited by the runs */
  if (!log) {
    fprintf(stderr, "swarmdock: %s: cannot create (%s)\n", dir, strerror(e ? -e : errno));
    camp_free(&c);
    return REPORT_EXIT_FAILED;
  }
  setvbuf(log, NULL, _IOLBF, 0);

  char exe[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) snprintf(exe, sizeof exe, "%s", argv[0]);
  else exe[n] = '\0';
  const size_t total = c.n_cases * c.n_seeds;
  fprintf(log, "swarmdock campaign %s -> %s: %zu cases x %zu seeds = %zu runs, %u at once, domains %u..%u\n",
          o.file, dir, c.n_cases, c.n_seeds, total, o.jobs, o.domain, camp_domain_of(o.domain, c.n_agents, o.jobs - 1));
  if (!o.quiet)
    fprintf(stderr, "[campaign] %s: %zu cases x %zu seeds = %zu runs, %u at once -> %s\n", c.name, c.n_cases,
            c.n_seeds, total, o.jobs, dir);

  camp_result *res = calloc(total, sizeof *res);
  struct sigaction sa, old_int, old_term;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const camp_run_params rp = {.exe = exe, .dir = dir, .jobs = o.jobs, .domain = o.domain, .no_plots = o.no_plots,
                              .progress = o.quiet ? NULL : stderr, .log = log, .stop = &camp_stop};
  int interrupted = 0;
  r = res ? camp_run(&c, &rp, res, &interrupted, err) : CAMP_ENOMEM;
  sigaction(SIGINT, &old_int, NULL);
  sigaction(SIGTERM, &old_term, NULL);
  int code = REPORT_EXIT_OK;
  if (r != CAMP_OK) {
    if (r == CAMP_ENOMEM) snprintf(err, sizeof err, "swarmdock: out of memory");
    fprintf(stderr, "%s\n", err);
    fprintf(log, "%s\n", err);
    code = REPORT_EXIT_FAILED;
  } else {
    const int wr = camp_write_tables(dir, &c, res, interrupted);
    if (wr != 0) {
      fprintf(stderr, "swarmdock: %s: cannot write the tables (%s)\n", dir, strerror(-wr));
      code = REPORT_EXIT_FAILED;
    } else if (camp_write_plots(dir, &c, res, log) != 0) {
      fprintf(stderr, "swarmdock: campaign plots failed (see %s)\n", logp);
    }
    size_t not_run = 0;
    for (size_t i = 0; i < total; i++) not_run += res[i].state == CAMP_RUN_DONE && camp_run_failed(&res[i]);
    if (code == REPORT_EXIT_OK && (not_run || interrupted)) code = REPORT_EXIT_CRITERIA;
    fprintf(log, "%s; %zu not run; exit %d\n", interrupted ? "interrupted" : "done", not_run, code);
    if (!o.quiet)
      fprintf(stderr, "[campaign] %s%s\n", interrupted ? "interrupted: the tables hold what finished" : "done",
              not_run ? "; some runs could not be run (see campaign.csv)" : "");
    printf("%s\n", dir);
  }
  fclose(log);
  free(res);
  camp_free(&c);
  return code;
}
