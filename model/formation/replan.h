/* replan.h — the formation re-planned around agents that are out: the plan
 * in force (formation.h's slots and edges, an agent -> slot map, the edges
 * still planned) and who is out, at one agreed state, give the plan that
 * replaces it.  A pure function (fm_replan): no allocation, no state, the
 * same input gives the same plan bit for bit.  docs/scenario.md, Formation,
 * "Re-planning" has the rules; docs/architecture.md, "Re-planning around an
 * agent that is out" the protocol around it.
 *
 * Rules, in this order:
 *  1. An out agent with a latch made on one of its planned edges stays in
 *     its slot as passive mass (the latch is kept: releasing a cubesat that
 *     cannot fly would leave it drifting against the structure); its
 *     planned edges not latched are given up.  Any other out agent vacates
 *     its slot.
 *  2. Each vacated slot, in slot order, goes to the able spare (an agent
 *     with no slot, not out, with the ports the slot needs) of the least
 *     two-impulse CW delta-v from its state to the slot at rest over T_s
 *     (ties: the earlier agent).  A slot no spare can take is given up.
 *  3. Edges: those planned, between two slots kept, not failed
 *     (edge_failed: an edge that cannot be made, e.g. a port with no
 *     alternative) and not given up in 1.
 *  4. The structure is the largest connected part of what is left (most
 *     slots, then most edges, then the one with the lowest slot); slots
 *     outside it are given up too (their agents keep no docks).
 *  5. Docking order: breadth-first from the root in force if it is kept,
 *     else from the lowest slot of the structure; cycle-closing edges last
 *     (fm_order's rule on the part kept).
 */
#ifndef SD_REPLAN_H
#define SD_REPLAN_H

#include "formation.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FM_MAX_AGENTS (FM_MAX_SLOTS + 16) /* slots plus spares (scenario SCN_MAX_SPARES) */

/* The plan in force and the state at the agreed tick.  Read-only. */
typedef struct fm_replan_in {
  int n_agents;                     /* 1..FM_MAX_AGENTS, scenario order */
  const int *slot_of_agent;         /* [n_agents] slot in force, -1 none (a spare, or given up) */
  const unsigned char *out;         /* [n_agents] nonzero: the agent is out (lost, killed, or it
                                       says it cannot finish: whatever the caller counts as out) */
  const int *ehs_ports;             /* [n_agents] 0..FM_PORTS */
  const double (*r_L)[3];           /* [n_agents] [m] LVLH bus centre at the agreed tick */
  const double (*v_L)[3];           /* [n_agents] [m/s] LVLH */
  const unsigned char *edge_on;     /* [plan n_edges] nonzero: the edge is in the plan in force;
                                       NULL: every edge */
  const unsigned char *edge_latched;/* [plan n_edges] nonzero: its latch is made now; NULL none */
  const unsigned char *edge_failed; /* [plan n_edges] nonzero: the edge cannot be made (given
                                       up whoever holds its slots); NULL none */
  int root_slot;                    /* the docking root in force (-1: the plan's order[0]) */
  double T_s;                       /* [s] > 0 a spare's transit time (delta-v horizon) */
  double n_radps;                   /* [rad/s] >= 0 mean motion (0: free space) */
} fm_replan_in;

/* The plan that replaces it. */
typedef struct fm_replan_out {
  int slot_of_agent[FM_MAX_AGENTS]; /* -1: no slot */
  unsigned char slot_on[FM_MAX_SLOTS]; /* 1: the slot is part of the structure */
  unsigned char edge_on[FM_MAX_EDGES]; /* 1: the edge is planned */
  int root_slot;                    /* the docking root, -1 when nothing is left */
  int n_order, n_tree;              /* order[0 .. n_order-1]: the planned edges, tree edges first */
  fm_step order[FM_MAX_EDGES];
  int n_filled;                     /* slots given to a spare in this re-plan, in slot order: */
  int filled_slot[FM_MAX_SLOTS], filled_agent[FM_MAX_SLOTS];
  double filled_dv_mps[FM_MAX_SLOTS]; /* [m/s] that spare's delta-v to it */
  int n_missing;                    /* slots not in the structure, in slot order */
  int missing_slot[FM_MAX_SLOTS];
  int n_edges_off;                  /* planned edges of the formation not planned any more */
} fm_replan_out;

/* The re-plan (rules above).  0, FM_EINVAL (NULL, counts, a slot index out
 * of range or held twice, ports), FM_ENONFINITE (a state, T_s), FM_ETRANSFER
 * (the CW transfer). */
int fm_replan(const fm_plan *plan, const fm_replan_in *in, fm_replan_out *out);

/* The docking order of the edges edge_on[] over the slots slot_on[] from
 * root: fm_order's rule on that part (breadth-first, cycle-closing edges by
 * the later discovery of their ends, then by index).  order[] gets the
 * planned edges; *n_order, *n_tree (may be NULL) their count and the tree
 * edges'.  0, or FM_EINVAL (root not kept, or the part not connected). */
int fm_order_part(const fm_plan *plan, const unsigned char slot_on[], const unsigned char edge_on[],
                  int root, fm_step order[], int *n_order, int *n_tree);

/* Completion of the part planned: like fm_complete over the edges
 * edge_on[] only, agents by slot_of_agent (-1 no slot; a slot held by at
 * most one agent).  1 complete, 0 not, or FM_EINVAL / FM_ENONFINITE. */
int fm_complete_part(const fm_plan *plan, const unsigned char edge_on[], int n_agents,
                     const int slot_of_agent[], const fm_latch latches[], int n_latches,
                     const double r_L[][3], double tol_m, fm_status *out);

#ifdef __cplusplus
}
#endif
#endif
