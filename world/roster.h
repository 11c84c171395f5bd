/* roster.h — which agents take part in the tick, and which command each
 * one's actuators get (docs/architecture.md, "Lost, rejoined, rejected,
 * safe").
 *
 * An agent is waiting (not joined yet), live or lost.  It joins with its
 * hello command (tick -1) before tick 0; it is lost when its liveliness
 * lapses or it misses the tick timeout; a lost agent rejoins at the first
 * tick for which its command is on time, from a new writer (restarted) or
 * a newer tick of the same writer (it was only late).  Each tick every
 * agent's actuators get its command for that tick if it is live, on time
 * and within the limits, and the safe command otherwise (no thrust, no
 * wheel torque, EHS braked, coils unpowered).
 *
 * A scheduled process fault (kill, hang: wfault.h) takes an agent out:
 * safe as if lost, not live, nothing of it waited for or applied, its
 * liveliness loss no news.  When the fault ends the agent is due back at
 * that tick, which is held for it (the caller bounds the hold): a killed
 * one by a hello from a writer other than the killed process's before its
 * Sensors go out, then its command for the tick; a hung one by its command
 * for the tick.  Message faults on commands (a drop, a delay) are set per
 * tick by the caller (roster_cmd_faults) and change only which command
 * roster_choose applies.
 *
 * The world's main feeds every Command and AgentStatus sample in and asks
 * in each phase of the tick protocol (joining, lockstep, realtime, choosing);
 * every decision is emitted as an event (wev.h).  No DDS, no allocation but
 * in roster_init.
 */
#ifndef SD_ROSTER_H
#define SD_ROSTER_H

#include <stddef.h>
#include <stdint.h>

#include "act.h"
#include "ehs_act.h"
#include "vehicle.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ROSTER_ERRNO_MAP(X)                   \
  X(ROSTER_EINVAL, -1, "invalid argument")    \
  X(ROSTER_ENOMEM, -2, "out of memory")

typedef enum roster_err {
#define ROSTER_ENUM_(name, val, str) name = (val),
  ROSTER_ERRNO_MAP(ROSTER_ENUM_)
#undef ROSTER_ENUM_
} roster_err;

const char *roster_strerror(int err);

/* A realtime command older than this many ticks is stale: safe instead. */
#define ROSTER_STALE_TICKS 10

/* Commands kept per agent for a command delay (at most 100 ticks, plus
 * the latency). */
#define ROSTER_CMD_RING 128

/* OUT: taken out by a process fault; DUE: that fault has ended and the
 * agent is due back at back_tick. */
typedef enum roster_agent_state {
  ROSTER_WAITING = 0,
  ROSTER_LIVE,
  ROSTER_LOST,
  ROSTER_OUT,
  ROSTER_DUE
} roster_agent_state;

/* What one agent asks of its actuators (a Command's payload). */
typedef struct roster_cmd {
  act_cmd act;                          /* thrusters and wheels */
  ehs_act_cmd ehs[VEH_MAX_EHS_PORTS];   /* EHS drives */
  double coil_A[VEH_MAX_EHS_PORTS];     /* [A] coil current requests */
} roster_cmd;

typedef struct roster_agent_params {
  int32_t id;
  size_t n_tasks;                       /* its tasks in the scenario */
  act_params ap;                        /* its thrusters' and wheels' limits */
} roster_agent_params;

typedef struct roster_params {
  size_t n;                             /* agents, in scenario order */
  const roster_agent_params *agent;     /* [n] */
  ehs_act_params ehs_ap;                /* the EHS drives' limits */
  double coil_i_max_A;                  /* [A] coil limit: saturated to it, rejected beyond 10x */
  int link_on;                          /* agents read the Link: wait for their AgentStatus too */
  int realtime;                         /* paced to the wall clock (--realtime) */
  double tick_timeout_s;                /* [s] silence that loses an agent */
  int success_all_tasks;                /* the scenario's success: every agent's tasks done */
} roster_params;

/* Everything the roster knows of one agent. */
typedef struct roster_agent {
  int32_t id;
  roster_agent_state state;
  int64_t cmd_tick;        /* tick of the newest command, -2 none, -1 the hello */
  roster_cmd cmd;          /* that command */
  int32_t tasks_done;      /* as reported with it */
  double heard_s;          /* [s] wall clock at its newest command */
  uint64_t writer;         /* writer of its newest command */
  uint64_t lost_writer;    /* writer, and newest tick, when it was lost: */
  int64_t lost_tick;       /* it rejoins only with a newer writer or tick */
  int64_t status_tick;     /* tick of its newest AgentStatus, -2 none, -1 the hello */
  /* process faults (OUT, DUE) */
  long out_fault;          /* the fault that took it out, -1 none */
  int64_t back_tick;       /* the tick it is due back, -1 never (out for good) */
  int back_restart;        /* 1: a fresh process comes back (kill), 0: the same (hang) */
  uint64_t out_writer;     /* the writer of its commands when it was taken out */
  /* this tick's command faults (roster_cmd_faults) */
  int cmd_delay_ticks;     /* the command applied is that of `need` minus this */
  int cmd_dropped;         /* the command applied is lost: safe */
  int released;            /* re-planned out of the formation (roster_release) */
} roster_agent;

typedef struct roster_cmd_slot {
  int64_t tick;            /* -1 empty */
  roster_cmd cmd;
} roster_cmd_slot;

typedef struct roster {
  size_t n;
  roster_agent *agent;     /* [n], scenario order */
  roster_cmd *applied;     /* [n] in force this tick (roster_choose): safe or the command */
  roster_cmd_slot *ring;   /* [n * ROSTER_CMD_RING] each agent's commands by tick % ROSTER_CMD_RING */
} roster;

/* Every agent waiting, no command, the safe command applied.  0,
 * ROSTER_EINVAL or ROSTER_ENOMEM. */
int roster_init(roster *s, const roster_params *p);
void roster_fini(roster *s);
/* Index of agent `id`, s->n when unknown. */
size_t roster_index(const roster *s, int32_t id);

/* One Command sample as taken from the wire. */
typedef struct roster_sample {
  int32_t agent;           /* id as sent */
  int valid;               /* 0: no data, an instance-state change only */
  int alive;               /* the instance is alive (0: its writer is gone) */
  int64_t tick;
  uint64_t writer;         /* the writer that sent it */
  double now_s;            /* [s] wall clock at its receipt */
  roster_cmd cmd;
  int32_t tasks_done;
} roster_sample;

/* Store it as the agent's newest command, unless it is a stale duplicate
 * (an older tick from the same writer; the hello, tick -1, never is).  An
 * unknown id is a command_rejected event; a not-alive instance of a live
 * agent loses it (agent_lost "liveliness lost").  Of an agent out or due
 * back only what brings it back is stored: a fresh process's hello (a
 * kill), a command for its due tick or later. */
void roster_command(roster *s, const roster_params *p, const roster_sample *in,
                    const wev_sink *out);
/* An AgentStatus of agent `id` for `tick` (-1 the hello): the agent's
 * index when it is newer than any before (the caller keeps it for the
 * Link), -1 otherwise (unknown, no data, older; of an agent out or due
 * back anything but a fresh process's hello or a status for its due tick
 * or later). */
long roster_status(roster *s, int32_t id, int valid, int64_t tick);

/* Joining, once per poll before tick 0: an agent whose hello is in goes
 * live.  1 once every agent is live (and, with the link, every hello
 * AgentStatus is in), 0 while any is missing. */
int roster_join(roster *s, const roster_params *p);
/* The joining done: one agent_joined per agent. */
void roster_joined(const roster *s, const wev_sink *out);
/* The clock of the realtime silence starts: every agent heard at now_s. */
void roster_start(roster *s, double now_s);

/* Lockstep, once per poll for tick `need`: a lost agent whose command for
 * `need` is in rejoins (agent_rejoined), and so does an agent due back at
 * `need` whose command (and with the link its AgentStatus) is in; then 1
 * when every live agent's command (and with the link its AgentStatus) for
 * `need` is in and no agent due back by `need` is awaited. */
int roster_lockstep(roster *s, const roster_params *p, int64_t need, const wev_sink *out);
/* The tick timeout passed: every live agent still missing its command or
 * its AgentStatus for `need` is lost. */
void roster_timeout(roster *s, const roster_params *p, int64_t need, const wev_sink *out);
/* Realtime, once per poll at wall clock now_s: a lost agent heard within
 * the tick timeout rejoins, a live one silent longer is lost. */
void roster_realtime(roster *s, const roster_params *p, double now_s, const wev_sink *out);

/* The commands in force for tick `tick` (s->applied), in agent order:
 * each live agent's command for `need` (lockstep; realtime: its newest, if
 * no older than ROSTER_STALE_TICKS), valid and within the limits, coil
 * currents saturated to coil_i_max_A; the safe command for every other.
 * An invalid command is a command_rejected event. */
void roster_choose(roster *s, const roster_params *p, int64_t need, int64_t tick,
                   const wev_sink *out);
/* The scenario's success holds: every agent live with all its tasks done,
 * over the agents not out for good (none when all are) and not released
 * while not live. */
int roster_success(const roster *s, const roster_params *p);

/* Agent i re-planned out of the formation: while it is not live it no
 * longer counts for the success (a lost or killed cubesat the re-plan
 * covers does not fail the run). */
void roster_release(roster *s, size_t i);

/* This tick's command faults of agent i, for roster_choose: the command
 * applied is that of `need` - delay_ticks (realtime: d ticks older than
 * its newest), or none (safe) when `dropped`.  Both stay until set again. */
void roster_cmd_faults(roster *s, size_t i, int delay_ticks, int dropped);
/* Agent i taken out by process fault `fault` until back_tick (-1 never);
 * restart 1: a fresh process comes back (kill), 0: the same one (hang).
 * 0, or 1 ignored (it is out already, by another fault). */
int roster_out(roster *s, size_t i, long fault, int64_t back_tick, int restart);
/* Fault `fault` ended: agent i is due back (ROSTER_DUE).  0, or 1 ignored
 * (not out by that fault). */
int roster_back(roster *s, size_t i, long fault);
/* Agent i is out for good (a kill without restart). */
int roster_out_for_good(const roster *s, size_t i);
/* Before a tick's Sensors: the first agent due back from a kill whose
 * fresh process has not said hello yet (a command, and with the link an
 * AgentStatus, of tick -1 from a writer other than the killed one): its
 * Sensors wait for it.  s->n when none. */
size_t roster_awaited_hello(const roster *s, const roster_params *p);
/* The first agent due back by tick `need` whose command (and with the
 * link its AgentStatus) for `need` is not in yet; s->n when none.
 * roster_lockstep waits for these too. */
size_t roster_awaited(const roster *s, const roster_params *p, int64_t need);

#ifdef __cplusplus
}
#endif
#endif
