/* campaign.h — `swarmdock campaign` (docs/campaign.md): a Monte Carlo
 * campaign of one scenario over seeds, fault cases and parameter sweeps.
 *
 * camp_load reads the campaign file (strictly: unknown keys, types and
 * ranges are errors, one line "FILE:LINE: KEY: what was expected, got
 * what") and the base scenario as a YAML document, and expands the cases
 * (each `cases:` entry times each combination of the `sweep:` values).
 * camp_build makes one run's scenario text: the base document with the
 * top-level `override:`, the case's own `override:`, the sweep's values, the
 * case's `faults:` and the seed put in, emitted as YAML.  camp_check builds
 * every (case, seed) and validates it as `swarmdock run` would (scn_parse,
 * scn_check_runnable, asm_expand); an error names the campaign file's line
 * when the offending value came from it, else the base scenario's.
 *
 * The results part reads a finished run's directory (summary.json,
 * telemetry/events.csv) and writes the campaign's tables and plots.  No DDS,
 * no processes (campaign_run.c starts the runs).
 */
#ifndef SD_CAMPAIGN_H
#define SD_CAMPAIGN_H

#include <limits.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "scenario.h"

#define CAMP_ERR_LEN 1024     /* one error line (a scenario's, re-addressed, fits) */
#define CAMP_NAME_LEN 192     /* a case's name, sweep values included */
#define CAMP_MAX_SEEDS 10000  /* `seeds: N` at most, and the length of a seed list */
#define CAMP_MAX_CASES 1000   /* cases after the sweep's expansion */
#define CAMP_MAX_RUNS 100000  /* cases x seeds */
#define CAMP_MAX_SWEEP_VALUES 100

#define CAMP_ERRNO_MAP(X)                                          \
  X(CAMP_OK, 0, "ok")                                              \
  X(CAMP_EINVAL, -1, "invalid argument (null pointer)")            \
  X(CAMP_ENOMEM, -2, "out of memory")                              \
  X(CAMP_EFILE, -3, "invalid campaign file")                       \
  X(CAMP_ESCENARIO, -4, "a run's scenario is invalid")             \
  X(CAMP_EIO, -5, "cannot read or write a file")

typedef enum camp_err {
#define CAMP_ENUM_(name, val, str) name = (val),
  CAMP_ERRNO_MAP(CAMP_ENUM_)
#undef CAMP_ENUM_
} camp_err;

/* Text of a return code; "unknown campaign error" for anything else. */
const char *camp_strerror(int err);

/* One case: a `cases:` entry under one combination of the sweep's values. */
typedef struct camp_case {
  char name[CAMP_NAME_LEN]; /* the entry's name, then "+KEY=VALUE" per sweep key */
  size_t entry;             /* index in the file's cases: */
  size_t combo;             /* the sweep combination (mixed radix, first key slowest); 0 without */
} camp_case;

struct camp__priv;

typedef struct campaign {
  char name[SCN_NAME_LEN];
  char path[PATH_MAX];          /* the campaign file, as given */
  char scenario[PATH_MAX];      /* the base scenario (relative to the campaign file's folder) */
  size_t n_seeds;
  uint64_t *seeds;              /* in the file's order */
  size_t n_cases;
  camp_case *cases;             /* entries in file order, each with its combinations */
  size_t n_agents;              /* the base scenario's (the DDS participants of a run: + 2) */
  struct camp__priv *priv;      /* the two YAML documents and the parsed keys */
} campaign;

/* Read and check the campaign file at path and load the base scenario (it
 * must pass scn_load: its own error line otherwise).  CAMP_OK, CAMP_EFILE
 * (err holds the line), CAMP_EIO, CAMP_ENOMEM.  camp_free in every case. */
int camp_load(campaign *c, const char *path, char err[CAMP_ERR_LEN]);
void camp_free(campaign *c);

/* The scenario text of case i with seed (malloc'd into *yaml): a comment
 * line naming the campaign, the case and the seed, then the document.
 * CAMP_OK, CAMP_ESCENARIO (a key path the base scenario cannot take, err
 * names the campaign file's line), CAMP_ENOMEM. */
int camp_build(const campaign *c, size_t i, uint64_t seed, char **yaml, char err[CAMP_ERR_LEN]);

/* Build and validate every (case, seed) in order; the first error is the
 * one line in err (CAMP_ESCENARIO).  CAMP_OK, CAMP_ENOMEM. */
int camp_check(const campaign *c, char err[CAMP_ERR_LEN]);

/* ---- results ----------------------------------------------------------- */

#define CAMP_REASON_LEN 160

/* One run's outcome, from its run directory. */
typedef struct camp_result {
  int state;                 /* CAMP_RUN_* */
  int exit_code;             /* the run's exit code, -1 killed by a signal */
  int have_summary;          /* summary.json was read */
  int completed;
  char reason[CAMP_REASON_LEN];
  double completion_time_s;  /* [s] formation.complete_at_s with a formation, else sim_time_s; NAN not completed */
  double propellant_kg;      /* [kg] summed over the agents */
  double delta_v_mps;        /* [m/s] summed over the agents */
  double max_latch_load_N;   /* [N] largest latches[].peak_load_N, NAN without a latch */
  int collisions;            /* collision events (telemetry/events.csv) */
  int agents_lost;           /* agents[] with lost true */
  long telemetry_gaps;       /* summary telemetry_gaps, -1 absent */
  char digest[17];           /* state_digest, "" none */
  double wall_time_s;        /* [s] the campaign's wall clock around the run's process */
} camp_result;

enum {
  CAMP_RUN_PENDING = 0,      /* not started (or stopped by Ctrl-C): not in the tables */
  CAMP_RUN_DONE = 1          /* its process exited by itself */
};

/* Fill r (exit_code and wall_time_s kept) from dir/summary.json and
 * dir/telemetry/events.csv; r->have_summary 0 when the summary is missing
 * or unreadable.  Returns CAMP_OK or CAMP_EIO. */
int camp_read_run(const char *dir, camp_result *r);

/* A run that could not be run: exit 3, killed, or no summary. */
int camp_run_failed(const camp_result *r);

/* The q-quantile (0..1) of sorted[0..n) by linear interpolation between
 * the closest ranks: h = (n - 1) q, x[floor h] + (h - floor h)(x[floor h + 1]
 * - x[floor h]) (Hyndman & Fan type 7: the median of an even count is the
 * mean of the middle two).  NAN when n = 0. */
double camp_quantile(const double *sorted, size_t n, double q);

/* The Wilson score interval of k successes in n trials at z (1.96 for
 * 95 %): (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n);
 * [0, 1] when n = 0. */
void camp_wilson(size_t k, size_t n, double z, double *lo, double *hi);
#define CAMP_Z95 1.959963984540054

/* Per case, over its runs in the tables (state DONE). */
typedef struct camp_stats {
  size_t runs;               /* runs that ran (every DONE run not failed) */
  size_t not_run;            /* DONE runs that could not be run (camp_run_failed) */
  size_t successes;          /* completed */
  double rate, lo95, hi95;   /* successes / runs and its Wilson interval */
  size_t n_time, n_prop;     /* samples of the two distributions */
  double time_median_s, time_p95_s; /* completion time over the completed runs */
  double prop_median_kg, prop_p95_kg; /* propellant over the runs that ran */
} camp_stats;

/* Stats of results[0..n). */
int camp_stats_of(const camp_result *results, size_t n, camp_stats *out);

/* dir/campaign.csv, campaign.json, campaign.md from results[case * n_seeds
 * + seed index] (rows of DONE runs only); interrupted marks a campaign
 * stopped by Ctrl-C.  0 or -errno. */
int camp_write_tables(const char *dir, const campaign *c, const camp_result *results, int interrupted);

/* dir/plots/<case>.png per case with gnuplot (data plots/<case>.time.dat and
 * .propellant.dat, script
 * plots/campaign.gp, runnable from dir); gnuplot's output into log.  0, or
 * -1 when a file cannot be written or gnuplot failed. */
int camp_write_plots(const char *dir, const campaign *c, const camp_result *results, FILE *log);

/* ---- running ------------------------------------------------------------ */

typedef struct camp_run_params {
  const char *exe;       /* the swarmdock executable each run is (/proc/self/exe) */
  const char *dir;       /* the campaign directory: runs go to dir/<case>/seed-<n>/ */
  unsigned jobs;         /* runs at once, >= 1 */
  uint32_t domain;       /* the runs' first DDS domain (each run has its own discovery tag);
                            camp_domain_of says which a job slot uses */
  int no_plots;          /* --no-plots to every run */
  FILE *progress;        /* a line per finished run; NULL: quiet */
  FILE *log;             /* dir/campaign.log: a line per run started and ended */
  volatile int *stop;    /* set (by a signal handler) to stop: every running run gets SIGTERM */
} camp_run_params;

/* The DDS domain of job slot j: the runs at once share `base` as long as
 * their participants (agents + 2 each) fit CAMP_PARTICIPANTS_PER_DOMAIN of
 * it, the next ones go to base + 1, ...  (Cyclone's automatic participant
 * index ends at 120 per domain and host: idl/sd_dds.c). */
#define CAMP_PARTICIPANTS_PER_DOMAIN 100
uint32_t camp_domain_of(uint32_t base, size_t n_agents, unsigned j);

/* Write every run's input.yaml (camp_build), then run them, at most
 * p->jobs at once, each `EXE run input.yaml --out RUNDIR --force --quiet
 * --domain D` (camp_domain_of its slot) in its own process group; a
 * previous summary.json in RUNDIR is removed first; results[case * n_seeds + seed
 * index] filled as they end (camp_read_run).  Runs are started seed by
 * seed, every case of a seed before the next seed.  When *p->stop is set,
 * nothing more starts and the running ones get SIGTERM (SIGKILL 60 s
 * later); those stay CAMP_RUN_PENDING and *interrupted is set.  CAMP_OK,
 * CAMP_EIO (an input that cannot be written: err), CAMP_ENOMEM. */
int camp_run(const campaign *c, const camp_run_params *p, camp_result *results, int *interrupted,
             char err[CAMP_ERR_LEN]);

#endif
