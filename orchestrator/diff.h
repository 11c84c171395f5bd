/* diff.h — where two runs part (`swarmdock diff RUN_A RUN_B`,
 * docs/architecture.md "Command line"): from the two run directories only.
 *
 * telemetry/truth.csv of each is read in step, tick by tick (rows sorted
 * by tick, then agent; docs/outputs.md); the first tick whose
 * `state_digest`s differ (or whose rows differ although the digests agree,
 * or that one run lacks) is where they part, and there every quantity of
 * every body is compared: absolute and relative difference, the largest
 * first.  Beside it, what may explain a difference: the build (a `build`
 * block of summary.json, when the runs have one) and the scenario
 * (summary.json's scenario and seed, the resolved scenario.yaml's
 * top-level keys, faults among them).
 *
 * Streaming: memory holds one tick of each run, whatever the run's length.
 * No DDS.
 */
#ifndef SD_DIFF_H
#define SD_DIFF_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DIFF_ERRNO_MAP(X)                                             \
  X(DIFF_EINPUT, -1, "bad input (a missing file, column or malformed row)") \
  X(DIFF_ENOMEM, -2, "out of memory")

typedef enum diff_err {
#define DIFF_ENUM_(name, val, str) name = (val),
  DIFF_ERRNO_MAP(DIFF_ENUM_)
#undef DIFF_ENUM_
} diff_err;

const char *diff_strerror(int err);

#define DIFF_ERR_LEN 1024  /* one error line "FILE:LINE: what was expected" */
#define DIFF_COL_LEN 48    /* a column name */
#define DIFF_TOP_DEFAULT 10

/* One quantity of one body that differs at the parting tick. */
typedef struct diff_quantity {
  int32_t agent;
  char column[DIFF_COL_LEN];  /* the truth.csv column, e.g. "x_m" */
  double a, b;                /* its values in run A and run B */
  double abs_diff;            /* |b - a|; inf when exactly one is NaN */
  double rel_diff;            /* |b - a| / max(|a|, |b|), 0 when both are 0 */
} diff_quantity;

/* A body at the parting tick. */
typedef struct diff_body {
  int32_t agent;
  int in_a, in_b;             /* it has a row in that run */
  size_t n_differ;            /* quantities that differ (both rows present) */
} diff_body;

typedef enum diff_part {
  DIFF_SAME = 0,              /* every tick of both: digests and rows equal */
  DIFF_DIGEST,                /* a tick whose state_digests differ */
  DIFF_ROWS,                  /* digests equal, rows differ (something the digest misses) */
  DIFF_TICK,                  /* a tick only one run has (a gap in the other) */
  DIFF_SHORTER                /* equal while both ran, one ends first */
} diff_part;

typedef struct diff_truth {
  diff_part part;
  int64_t ticks;              /* ticks compared equal before the parting (all, when same) */
  int64_t tick;               /* the parting tick; -1 when same */
  double t_s;                 /* its t_s (of run A when it has it) */
  uint64_t digest_a, digest_b;
  int has_tick_a, has_tick_b; /* DIFF_TICK: which run has it */
  int64_t last_a, last_b;     /* last tick of each run (DIFF_SHORTER; -1 none) */
  size_t n_bodies;
  diff_body *bodies;          /* [n_bodies] at the parting tick, by agent */
  size_t n_q;
  diff_quantity *q;           /* [n_q] every differing quantity, largest abs_diff first */
  size_t n_cols_a, n_cols_b;  /* value columns compared, and */
  size_t n_cols_common;       /* those in both headers */
} diff_truth;

/* Compare two truth.csv files.  0 (r filled; diff_truth_free after), or
 * DIFF_EINPUT with err "FILE:LINE: what was expected", DIFF_ENOMEM. */
int diff_truth_files(const char *path_a, const char *path_b, diff_truth *r, char err[DIFF_ERR_LEN]);
void diff_truth_free(diff_truth *r);

typedef struct diff_params {
  size_t top_n;               /* quantities listed, largest first (DIFF_TOP_DEFAULT) */
} diff_params;

/* The whole comparison of run directories a and b, the report on out:
 * 0 identical, 1 they differ (the truth parts, or one run is shorter), or
 * a negative diff_err with err set (nothing useful printed). */
int diff_runs(const diff_params *p, const char *dir_a, const char *dir_b, FILE *out,
              char err[DIFF_ERR_LEN]);

#ifdef __cplusplus
}
#endif
#endif
