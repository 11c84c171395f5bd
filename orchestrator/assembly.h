/* assembly.h — a scenario's `formation:` resolved into start positions, a
 * plan and tasks: asm_expand draws the dispersal (fm_disperse), has the
 * formation planner (formation.h) assign the agents to slots, pair the
 * ports and order the dockings, checks that against the scenario (one error
 * line, exit 2), and appends each agent's role: a slot task and a dock task
 * per edge end, which the agent's guidance runs as a mode machine
 * (docs/guidance.md).  asm_status_of says after the run whether the
 * formation is complete.  No DDS.
 *
 * The tasks are ordinary scenario tasks, written into the resolved scenario
 * the orchestrator publishes (every process sees them; late joiners too,
 * Scenario is transient-local), with `formation.planned: true` so a re-run
 * of that file does not add them again; the drawn positions are written
 * into it too, so no process draws them again (docs/scenario.md, dispersal).
 */
#ifndef SD_ASSEMBLY_H
#define SD_ASSEMBLY_H

#include "formation.h"
#include "record.h"
#include "scenario.h"

typedef struct asm_plan {
  int on;                          /* a formation was planned */
  fm_plan plan;
  int slot_of_agent[FM_MAX_SLOTS]; /* scenario agent order -> slot */
  double dv_planned_mps;           /* total two-impulse CW delta-v of the assignment */
} asm_plan;

/* Resolve the formation for s->seed: draw the dispersed start positions
 * (`dispersal:`, fm_disperse) over the agents' poses, then plan
 * s->formation (none: out->on = 0) from those positions and, unless it is
 * already planned, append the tasks.  origin names the file in the error
 * line ("FILE:LINE: formation...: what", "FILE:LINE: dispersal: ...").
 * SCN_OK, SCN_ESCHEMA or SCN_ENOMEM. */
scn_err asm_expand(scn_scenario *s, const char *origin, asm_plan *out, char err[SCN_ERR_LEN]);

typedef struct asm_status {
  int complete;               /* every planned latch made, every edge within tolerance */
  double complete_at_s;       /* [s] first tick it held, < 0 never */
  int edges, edges_latched;
  double max_edge_error_m;    /* [m] at the end */
  double max_internal_load_N; /* [N] largest tick-mean latch load once complete */
} asm_status;

/* The formation's state from the recorded run (after rec_sort). */
void asm_status_of(const asm_plan *a, const scn_scenario *s, const recorder *r, asm_status *out);

#endif
