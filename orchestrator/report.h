/* report.h — the run directory's summary.json and plots (DESIGN.md section 5). */
#ifndef SD_REPORT_H
#define SD_REPORT_H

#include "record.h"
#include "scenario.h"

#include "assembly.h"

typedef struct report_run {
  const asm_plan *assembly;     /* the formation plan (on = 0: none) */
  const asm_status *formation;  /* and its state after the run */
  const char *reason;      /* one line: success, duration reached, agent 2 lost, ... */
  int completed;           /* success criteria held */
  double wall_time_s;      /* the whole run */
  double startup_s;        /* start until tick 0 */
} report_run;

/* Final errors of `agent` against its last goto target (else its initial
 * pose), from the newest Truth sample; -1 when it has none. */
int report_final_errors(const scn_scenario *s, const recorder *r, int32_t agent, double *pos_m,
                        double *att_rad);
/* Write summary.json into dir; 0 or -errno. */
int report_summary(const char *dir, const scn_scenario *s, const recorder *r, const report_run *run);
/* plots/ PNGs with gnuplot from small data files it writes there from r's
 * Truth samples (plots/ *.dat, at most 2000 rows per agent and series; the
 * script plots/plots.gp is kept, runnable from dir).  r sorted (rec_sort),
 * n_truth > 0.  0, or -1 when a file cannot be written or gnuplot failed
 * (the reason goes to `log`). */
int report_plots(const char *dir, const scn_scenario *s, const recorder *r, FILE *log);

#endif
