/* progress.h — the run's progress on stderr while it records.
 *
 * On a terminal one line redrawn at most every 0.2 s of wall time, else one
 * line per tenth of the run's duration; both end with a final line:
 *
 *   [swarmdock] t = 213.2 / 700 s, tick 2132, agents live 2/2  latches 1, 129x real time
 *
 * with, for a formation, the latches held of those planned and the
 * agents' guidance modes counted ("  latches 3/6  modes 2 station 1
 * extend"), from each agent's newest mode change (Event.mode_to, a MODE_
 * code) — never from the event's text; and the faults active, each as its
 * kind, what it hits and its agent ("  faults: kill a3, drop/command a2"),
 * from the fault_injected and fault_cleared events.  Agents lost and
 * rejoined, refused commands, faults injected and cleared and the
 * orchestrator's process actions get a line of their own.  An agent is
 * live unless lost (agent_lost, until agent_rejoined) or out by a kill or
 * hang (fault_injected, until its fault_cleared: the world holds that tick
 * until the agent is back).  Fed by the recorder's contents; the
 * wall clock is an input, so a scripted run gives a fixed text.
 */
#ifndef SD_PROGRESS_H
#define SD_PROGRESS_H

#include <stddef.h>
#include <stdio.h>

#include "assembly.h"
#include "record.h"
#include "scenario.h"
#include "swarm.h"

#define PROGRESS_ERRNO_MAP(X)                            \
  X(PROGRESS_OK, 0, "ok")                                \
  X(PROGRESS_EINVAL, -1, "invalid argument (null pointer)") \
  X(PROGRESS_ENOMEM, -2, "out of memory")

typedef enum progress_err {
#define PROGRESS_ENUM_(name, val, str) name = (val),
  PROGRESS_ERRNO_MAP(PROGRESS_ENUM_)
#undef PROGRESS_ENUM_
} progress_err;

/* Text of a return code; "unknown progress error" for anything else. */
const char *progress_strerror(int err);

typedef struct progress_params {
  FILE *out;    /* where the lines go (stderr) */
  int tty;      /* out is a terminal: one redrawn line */
  int quiet;    /* nothing printed (the counts still kept) */
} progress_params;

typedef struct progress_state {
  double last_print_s;     /* [s] wall time of the last redraw (tty) */
  int last_decile;         /* tenth of the run last printed (not a tty) */
  size_t live, n_agents;   /* agents live, of the scenario's */
  unsigned char *seen;     /* n_agents flags: scratch of the latch count */
  unsigned char *down;     /* n_agents flags: lost, or out by a kill or hang */
  const scn_scenario *s;   /* progress_init's (its faults name the active ones) */
  unsigned char *active;   /* s->n_faults flags: injected and not cleared */
} progress_state;

typedef struct progress_in {
  const scn_scenario *s;
  const recorder *r;       /* as recorded so far (unsorted until the end) */
  const asm_plan *a;       /* the formation plan, NULL or on = 0 without one */
  double wall_s;           /* [s] wall clock now (sdd_now_s) */
  double t_start_wall_s;   /* [s] wall clock at the start of the run */
  int final;               /* the last line, printed whatever the interval */
} progress_in;

/* All agents of s live, no fault active; s must outlive p.  PROGRESS_ENOMEM. */
int progress_init(progress_state *p, const progress_params *pp, const scn_scenario *s);
/* One Event as it arrives: the live count, the active faults, and a line
 * of its own for agent_lost, agent_rejoined, command_rejected,
 * fault_injected, fault_cleared and the orchestrator's agent_killed,
 * agent_stopped, agent_restarted and agent_continued. */
void progress_event(progress_state *p, const progress_params *pp, const swarm_Event *e);
/* The progress line, when it is due. */
void progress_step(progress_state *p, const progress_params *pp, const progress_in *in);
/* The latches, modes and faults part of the line ("" when none applies). */
void progress_detail(progress_state *p, const progress_in *in, char *out, size_t len);
void progress_fini(progress_state *p);

#endif
