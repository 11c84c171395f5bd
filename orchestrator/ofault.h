/* ofault.h — the orchestrator's side of the fault schedule
 * (docs/architecture.md, "Faults in the tick protocol"; docs/outputs.md).
 *
 * The world applies every fault at its tick and announces it with the
 * events fault_injected and fault_cleared, whose detail starts
 * "fault=I kind=K" (I the index in the scenario's faults).  For a process
 * fault (kill, hang) the orchestrator then acts on the agent's process:
 *
 *   fault_injected kill  -> SIGKILL           event agent_killed
 *   fault_injected hang  -> SIGSTOP           event agent_stopped
 *   fault_cleared  kill  -> a fresh process   event agent_restarted
 *   fault_cleared  hang  -> SIGCONT           event agent_continued
 *
 * ofault_decide is the pure decision (event -> action), ofault_apply does
 * it on the process set, ofault_event is the orchestrator's own event of
 * it: at the fault event's tick, with no wall time or pid in it, so the
 * recording stays the same run after run.  After the run, the fault
 * events give the summary's faults[] (ofault_list), each agent's time out
 * (ofault_out_s) and which losses were scheduled (ofault_out_at).  Under
 * the protocol an agent is back exactly at its fault's fault_cleared (the
 * world holds that tick until it has rejoined, or ends the run there), so
 * the time out is read from the fault events alone.
 * No DDS.
 */
#ifndef SD_OFAULT_H
#define SD_OFAULT_H

#include <stddef.h>
#include <stdint.h>

#include "procs.h"
#include "record.h"
#include "scenario.h"
#include "swarm.h"

#define OFAULT_ERRNO_MAP(X)                                                                         \
  X(OFAULT_OK, 0, "ok")                                                                             \
  X(OFAULT_EINVAL, -1, "invalid argument (null pointer)")                                           \
  X(OFAULT_EDETAIL, -2, "fault event detail does not start with fault=I kind=K")                    \
  X(OFAULT_EINDEX, -3, "fault event names no fault of the scenario")                                \
  X(OFAULT_EMISMATCH, -4, "fault event does not match its scenario entry (kind, agent or restart)") \
  X(OFAULT_ENOPROC, -5, "the agent has no running process")                                         \
  X(OFAULT_ESTART, -6, "cannot start the agent's process")                                          \
  X(OFAULT_ENOMEM, -8, "out of memory (the recorder)")

typedef enum ofault_err {
#define OFAULT_ENUM_(name, val, str) name = (val),
  OFAULT_ERRNO_MAP(OFAULT_ENUM_)
#undef OFAULT_ENUM_
} ofault_err;

/* Text of a return code; "unknown fault error" for anything else. */
const char *ofault_strerror(int err);

/* What the orchestrator does to an agent's process. */
typedef enum ofault_act {
  OFAULT_NONE = 0,     /* nothing: another event, or a fault the world handles alone */
  OFAULT_KILL = 1,     /* SIGKILL */
  OFAULT_STOP = 2,     /* SIGSTOP */
  OFAULT_RESTART = 3,  /* start a fresh process with the same command line */
  OFAULT_CONT = 4      /* SIGCONT */
} ofault_act;

typedef struct ofault_action {
  ofault_act act;
  int32_t agent;       /* the fault's agent */
  size_t fault;        /* its index in the scenario's faults */
} ofault_action;

/* "fault=I kind=K ..." -> *index = I and kind = K (at most kind_len - 1
 * characters; K ends at a blank or the end).  OFAULT_EDETAIL otherwise. */
int ofault_parse_detail(const char *detail, size_t *index, char *kind, size_t kind_len);

/* The action for one event (kind ev_kind, of `agent`, with `detail`):
 * OFAULT_NONE, with OFAULT_OK, for any event but fault_injected and
 * fault_cleared and for faults other than kill and hang.  A fault event is
 * checked against its entry in s: EDETAIL, EINDEX, or EMISMATCH (another
 * kind or agent, or the clearing of a kill without restart_after_s), each
 * with out->act OFAULT_NONE. */
int ofault_decide(const scn_scenario *s, const char *ev_kind, int32_t agent, const char *detail,
                  ofault_action *out);

/* The orchestrator's event kind of an action: "agent_killed",
 * "agent_stopped", "agent_restarted", "agent_continued"; NULL for NONE. */
const char *ofault_event_kind(ofault_act act);

/* The orchestrator's event of action a taken on the fault event of
 * (tick, t_ns): that tick and time, a's kind and agent, no port or peer,
 * detail "fault=I" (written into buf, which *out then refers to). */
void ofault_event(const ofault_action *a, int64_t tick, int64_t t_ns, char *buf, size_t len,
                  swarm_Event *out);

/* Do a on the process set (p: the command lines, for a restart):
 * OFAULT_ENOPROC when the agent has no running process to signal,
 * OFAULT_ESTART when the fresh one cannot be started. */
int ofault_apply(procs_set *ps, const procs_params *p, const ofault_action *a);

/* One event as it arrives, in full: ofault_decide; when it asks for an
 * action and ps holds children (a spawned run), ofault_apply; then the
 * orchestrator's own event (ofault_event) added to r and copied to *done
 * (its detail in buf).  done->kind is NULL when nothing was done.
 * OFAULT_OK; the decision's or the action's error, with nothing recorded;
 * OFAULT_ENOMEM when r cannot take the event (the action was done). */
int ofault_handle(const scn_scenario *s, procs_set *ps, const procs_params *p, recorder *r,
                  const swarm_Event *e, swarm_Event *done, char *buf, size_t len);


/* One fault as it happened, from its events (r sorted). */
typedef struct ofault_entry {
  size_t fault;                 /* index in s->faults */
  const rec_event *injected;    /* its fault_injected */
  const rec_event *cleared;     /* its fault_cleared, NULL when never cleared */
} ofault_entry;

/* Every fault_injected event of r that names a fault of s, into
 * out[0..cap) by (tick, index); the number there was (which may exceed
 * cap). */
size_t ofault_list(const scn_scenario *s, const recorder *r, ofault_entry *out, size_t cap);

/* What fault f hits, as the summary writes it: the topic of drop and
 * delay ("command"); the sensor ("gnss", "latches port 2"); the actuator
 * with its axis or port ("thruster x", "ehs_j2 port 1"); "port P" for
 * magnet and release; "process" for kill and hang. */
void ofault_target(const scn_fault *f, char *buf, size_t len);

/* [s] sim time `agent` was out by process faults (kill, hang): from each
 * fault_injected to its fault_cleared (the world holds that tick until the
 * agent is back, or ends the run there), else to the end of the run
 * (rec_end_tick); overlapping spans counted once.  r sorted. */
double ofault_out_s(const scn_scenario *s, const recorder *r, int32_t agent);

/* 1 when `agent` is out by a process fault at `tick` (its fault_injected at
 * or before, its fault_cleared, if any, at or after), else 0.  A loss then
 * is scheduled, not a failure. */
int ofault_out_at(const scn_scenario *s, const recorder *r, int32_t agent, int64_t tick);

/* 1 when `agent` was killed by a fault without restart_after_s (injected):
 * out for good, it no longer counts for the success criteria. */
int ofault_out_for_good(const scn_scenario *s, const recorder *r, int32_t agent);

/* The first agent_lost of an agent that was not out by a process fault at
 * that tick; NULL when none (r sorted). */
const rec_event *ofault_unscheduled_loss(const scn_scenario *s, const recorder *r);

#endif
