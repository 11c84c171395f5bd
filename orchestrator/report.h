/* report.h — a run's verdict and exit code, and the run directory's
 * summary.json and plots (docs/outputs.md, "Summary" and "Exit codes"). */
#ifndef SD_REPORT_H
#define SD_REPORT_H

#include "ocodec.h"
#include "record.h"
#include "scenario.h"

#include "assembly.h"

/* The process's exit codes. */
typedef enum report_exit {
  REPORT_EXIT_OK = 0,       /* the run's success criteria held */
  REPORT_EXIT_CRITERIA = 1, /* it ran, but the criteria failed (or it was interrupted) */
  REPORT_EXIT_USAGE = 2,    /* invalid input: one line FILE:LINE: KEY: what was expected */
  REPORT_EXIT_FAILED = 3    /* the run itself failed: world died, DDS error, startup timeout */
} report_exit;

/* How the run ended, besides what was recorded. */
typedef struct report_end {
  int interrupted;  /* stopped by SIGINT / SIGTERM */
  int run_failed;   /* the orchestrator's own failure: publishing, spawning, memory, no data */
  int no_spawn;     /* world and agents started elsewhere: the world's exit is unknown */
  int world_exit;   /* the spawned world's exit code, -1 unknown (running, killed) */
} report_end;

#define REPORT_REASON_LEN 160

typedef struct report_verdict {
  char reason[REPORT_REASON_LEN]; /* summary.json "reason" */
  int completed;                  /* summary.json "completed" */
  int exit_code;                  /* report_exit */
} report_verdict;

/* The verdict from the recorder's contents (after rec_sort).  The reason
 * is the world's run_end ("success", "duration reached", "interrupted",
 * "startup failed", "physics failure"), or "interrupted" / "world ended
 * without run_end" without one; unless interrupted, a lost agent makes it
 * "agent N lost" and then a collision "collision: agent N with agent M"; a
 * formation that is not complete turns "success" into "formation
 * incomplete: ...".  Completed: the world ended well, no agent lost, no
 * collision, and the reason is success (or duration reached when the
 * scenario has no success criteria).  Scheduled faults fail nothing by
 * themselves: an agent_lost while the agent is out by a kill or hang
 * (ofault_out_at) is no loss, and the tasks of an agent killed for good
 * (ofault_out_for_good) do not count as criteria.  Exit code: FAILED when the run
 * failed, the world did not end well or the startup failed (CRITERIA when
 * interrupted), else OK when completed, else CRITERIA. */
void report_verdict_of(const scn_scenario *s, const recorder *r, const asm_plan *a, const asm_status *fm,
                       const report_end *end, report_verdict *out);

typedef struct report_run {
  const asm_plan *assembly;     /* the formation plan (on = 0: none) */
  const asm_status *formation;  /* and its state after the run */
  const char *reason;      /* one line: success, duration reached, agent 2 lost, ... */
  int completed;           /* success criteria held */
  double wall_time_s;      /* the whole run */
  double startup_s;        /* start until tick 0 */
  const char *scenario_yaml; /* the resolved scenario as written to scenario.yaml (NULL: not hashed) */
} report_run;

/* Final errors of `agent` against its last goto target (else its initial
 * pose), from the newest Truth sample; -1 when it has none. */
int report_final_errors(const scn_scenario *s, const recorder *r, int32_t agent, double *pos_m,
                        double *att_rad);
/* One navigation tier of one agent (the summary's nav.tiers, docs/outputs.md).
 * Errors are of the estimate control flies on (rec_nav r, q) against the
 * Truth of the same tick (rec_nav_error), over the n estimates that have one;
 * every statistic is NAN when n = 0. */
typedef struct report_nav_tier {
  size_t ticks;            /* estimates recorded in the tier (time: ticks / control_hz) */
  size_t n;                /* of which compared against a Truth */
  double pos_rms_m, pos_max_m;     /* [m] RMS and maximum of |r - r_truth| */
  double att_rms_rad, att_max_rad; /* [rad] of the attitude error angle */
  double sigma_pos_rms_m;  /* [m] sqrt(mean(trace(P_r) / 3)): the reported 1-sigma position */
} report_nav_tier;

/* One agent's navigation over the run. */
typedef struct report_nav {
  size_t samples;          /* estimates compared against a Truth, all tiers */
  size_t nees_n;           /* of which with all three position variances > 0 */
  double nees_pos_mean;    /* mean 3-dof position NEES over those (a consistent filter: ~3); NAN when none */
  double nees_pos_p95;     /* its 95th percentile (nearest rank: the ceil(0.95 nees_n)-th smallest) */
  report_nav_tier tier[OCODEC_N_TIERS]; /* by tier code (NAV_*); codes outside are not counted */
} report_nav;

/* out[i] for the scenario's agent i, from r's estimates (r sorted by
 * rec_sort); estimates of agents not in s are skipped.  0, or -ENOMEM. */
int report_nav_of(const scn_scenario *s, const recorder *r, report_nav *out);

/* Write summary.json into dir; 0 or -errno. */
int report_summary(const char *dir, const scn_scenario *s, const recorder *r, const report_run *run);
/* plots/ PNGs with gnuplot from small data files it writes there from r's
 * Truth samples and, with navigation estimated, its estimates (plots/ *.dat,
 * at most 2000 rows per agent and series; the script plots/plots.gp is
 * kept, runnable from dir).  r sorted (rec_sort), n_truth > 0.  0, or -1
 * when a file cannot be written or gnuplot failed (the reason goes to
 * `log`). */
int report_plots(const char *dir, const scn_scenario *s, const recorder *r, FILE *log);

#endif
