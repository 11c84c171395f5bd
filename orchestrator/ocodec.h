/* ocodec.h — the orchestrator's one mapping between its module values and
 * the wire codes of idl/swarm.idl: a scenario task as a swarm_Task (the
 * TASK_, PROFILE_, CTRL_, JOINT_, SLOT_, EDGE_ constants), an agent's plan
 * as a swarm_Plan, and the guidance modes (MODE_) by name for the progress
 * display.  No other file of orchestrator/ spells a wire code.
 * docs/architecture.md, "Topics" gives the fields' meaning.
 */
#ifndef SD_OCODEC_H
#define SD_OCODEC_H

#include <stddef.h>
#include <stdint.h>

#include "scenario.h"
#include "swarm.h"

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define OCODEC_ERRNO_MAP(X)                                            \
  X(OCODEC_OK, 0, "ok")                                                \
  X(OCODEC_EINVAL, -1, "invalid argument (null pointer)")              \
  X(OCODEC_EKIND, -2, "unknown task kind")                             \
  X(OCODEC_EEDGE, -3, "unknown dock type")                             \
  X(OCODEC_ESPACE, -4, "more tasks for the agent than the buffer holds")

typedef enum ocodec_err {
#define OCODEC_ENUM_(name, val, str) name = (val),
  OCODEC_ERRNO_MAP(OCODEC_ENUM_)
#undef OCODEC_ENUM_
} ocodec_err;

/* Text of a return code; "unknown codec error" for anything else. */
const char *ocodec_strerror(int err);

/* One scenario task as the wire's Task: times in ns (rounded), angles in
 * rad, partner_port -1 (none / any) unless the task names one.  *out is
 * cleared first. */
int ocodec_task(const scn_task *t, swarm_Task *out);

/* The Plan of `agent`: its tasks of s in scenario order, encoded into
 * tasks[0..cap) which *out then refers to (tick -1: before tick 0;
 * revision 0, effect_tick -1, structure_edges -1 and no members: the first
 * plan, whose edges and members the scenario's tasks give; a re-plan sets
 * them).  OCODEC_ESPACE when it has more than cap. */
int ocodec_plan(const scn_scenario *s, int32_t agent, swarm_Task *tasks, size_t cap, swarm_Plan *out);

/* An Event that is not a guidance mode change: mode_from, mode_to MODE_NONE. */
void ocodec_event_not_mode(swarm_Event *e);

/* A guidance mode as the progress display names it (agents' guid.h
 * names: "transit", ..., "undock" for MODE_RELEASE); NULL for MODE_NONE
 * and codes it does not know. */
const char *ocodec_mode_name(int32_t mode);

/* A navigation tier (AgentStatus.nav_tier, NAV_*) by name: "truth", "gnss",
 * "vision", "capture"; NULL for codes it does not know. */
const char *ocodec_tier_name(int32_t tier);
#define OCODEC_N_TIERS 4 /* NAV_TRUTH .. NAV_CAPTURE are 0 .. 3 */

/* The modes the progress display counts, in its order. */
#define OCODEC_N_SHOWN_MODES 9
extern const int32_t ocodec_shown_modes[OCODEC_N_SHOWN_MODES];
/* 1 when an Event's mode_to names a guidance mode (a mode_change of the
 * agent's guidance mode), 0 for every other event (MODE_NONE). */
int ocodec_is_mode(int32_t mode_to);

#endif
