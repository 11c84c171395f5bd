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
#include "replan.h"
#include "record.h"
#include "scenario.h"

#define ASM_MAX_REPLANS 16 /* re-plans recorded for the summary (later ones still made) */

/* One re-plan as made (asm_replan). */
typedef struct asm_replan_rec {
  int revision;
  int64_t state_tick, effect_tick; /* the agreed tick, the tick it took effect at */
  int n_out;
  int32_t out_id[FM_MAX_AGENTS];   /* the agents out it was made for */
  int n_filled;                    /* slots a spare took: */
  int filled_slot[FM_MAX_SLOTS];
  int32_t filled_id[FM_MAX_SLOTS];
  double filled_dv_mps[FM_MAX_SLOTS]; /* [m/s] that spare's two-impulse CW delta-v */
  int n_missing, n_edges;          /* after it: slots not in the structure, edges planned */
} asm_replan_rec;

typedef struct asm_plan {
  int on;                          /* a formation was planned */
  fm_plan plan;
  int n_agents;                    /* the scenario's */
  int slot_of_agent[FM_MAX_AGENTS]; /* scenario agent order -> slot in force, -1 none (a spare,
                                      or left without one by a re-plan) */
  double dv_planned_mps;           /* total two-impulse CW delta-v of the first assignment */
  /* the plan in force: the first, or the newest re-plan's */
  int revision;                    /* 0 the first plan */
  int root_slot;
  unsigned char edge_on[FM_MAX_EDGES]; /* the edges planned */
  int n_missing;                   /* slots not in the structure (given up), in slot order */
  int missing_slot[FM_MAX_SLOTS];
  unsigned char released[FM_MAX_AGENTS]; /* out at a re-plan: no longer counted for success */
  int n_replans;                   /* re-plans made (the first ASM_MAX_REPLANS recorded) */
  asm_replan_rec replan[ASM_MAX_REPLANS];
} asm_plan;

/* Resolve the formation for s->seed: draw the dispersed start positions
 * (`dispersal:`, fm_disperse) over the agents' poses, then plan
 * s->formation (none: out->on = 0) from those positions and, unless it is
 * already planned, append the tasks.  origin names the file in the error
 * line ("FILE:LINE: formation...: what", "FILE:LINE: dispersal: ...").
 * SCN_OK, SCN_ESCHEMA or SCN_ENOMEM. */
scn_err asm_expand(scn_scenario *s, const char *origin, asm_plan *out, char err[SCN_ERR_LEN]);

/* The formation re-planned around the agents out (out[i] nonzero, agent
 * index i, scenario order) at the agreed tick state_tick, from the state
 * then (r_L, v_L [m], [m/s] LVLH per agent; edge_latched[e] nonzero for a
 * planned edge whose latch is made), taking effect at effect_tick
 * (replan.h has the rules): a->* becomes the new plan in force and s's
 * slot and dock tasks are written anew for it (a spare given a slot starts
 * its role at the effect tick's time; every other keeps its slot task; an
 * agent left without a slot keeps its slot task without docks, an agent
 * out has none).  SCN_OK, SCN_ESCHEMA (the re-planner refused it: err) or
 * SCN_ENOMEM. */
scn_err asm_replan(asm_plan *a, scn_scenario *s, const unsigned char out[], const double r_L[][3],
                   const double v_L[][3], const unsigned char edge_latched[], int64_t state_tick,
                   int64_t effect_tick, char err[SCN_ERR_LEN]);

/* Agent ids holding a slot in the plan in force into ids[] (scenario
 * order), their count. */
int asm_members(const asm_plan *a, const scn_scenario *s, int32_t ids[]);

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
