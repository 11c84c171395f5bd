/* wfault.h — the scenario's fault schedule at tick level (docs/architecture.md,
 * "Faults in the tick protocol").
 *
 * Once per tick, before anything of the tick is published, wfault_step
 * tells which faults start and end (their fault_injected / fault_cleared
 * events, and s->changes for whoever applies them: the roster for process
 * faults, the models for sensor, actuator, magnet and release faults) and
 * draws the tick's message drops: one uniform draw per tick per active
 * drop fault, from the stream seeded by (seed, agent id, WFAULT_STREAM_BASE
 * + fault index) (model/sensors' sens_rng), whatever else happens, so the
 * same schedule gives the same drops in any run.  A fault is active from
 * scn_fault_start_tick up to, not including, scn_fault_end_tick (-1: until
 * the end of the run).
 *
 * The queries answer for the tick of the last wfault_step; the _at forms
 * for an earlier tick (a sample applied or relayed after its own tick: a
 * command under latency or delay, a status in the next tick's Link), up to
 * WFAULT_HISTORY ticks back.  No DDS, no allocation but in wfault_init.
 */
#ifndef SD_WFAULT_H
#define SD_WFAULT_H

#include <stddef.h>
#include <stdint.h>

#include "scenario.h"
#include "sensors.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WFAULT_ERRNO_MAP(X)                                        \
  X(WFAULT_EINVAL, -1, "invalid argument")                         \
  X(WFAULT_ENOMEM, -2, "out of memory")                            \
  X(WFAULT_EAGENT, -3, "a fault names an agent not in the scenario")

typedef enum wfault_err {
#define WFAULT_ENUM_(name, val, str) name = (val),
  WFAULT_ERRNO_MAP(WFAULT_ENUM_)
#undef WFAULT_ENUM_
} wfault_err;

const char *wfault_strerror(int err);

/* Stream id of fault i's drop draws: WFAULT_STREAM_BASE + i ("FALT" in
 * ASCII, shifted), apart from the sensors' SENS_STREAM_BASE. */
#define WFAULT_STREAM_BASE UINT64_C(0x46414C5400000000)
/* Ticks of drop decisions kept for the _at queries: above the longest
 * delay (100 ticks) plus the command latency. */
#define WFAULT_HISTORY 128

/* One fault starting (on 1) or ending (on 0) this tick. */
typedef struct wfault_change {
  size_t fault; /* index in scn->faults */
  size_t agent; /* roster index (scenario order) */
  int on;
} wfault_change;

typedef struct wfault_entry {
  size_t agent;             /* roster index of the fault's agent */
  scn_fault_kind kind;
  scn_fault_topic topic;    /* drop, delay */
  double rate;              /* drop */
  int ticks;                /* delay */
  int64_t start_tick;       /* scn_fault_start_tick */
  int64_t end_tick;         /* scn_fault_end_tick, -1 never */
  sens_rng rng;             /* drop: its draws */
  uint8_t drop[WFAULT_HISTORY]; /* drop: the decision of tick t at t % WFAULT_HISTORY */
} wfault_entry;

typedef struct wfault {
  size_t n;                 /* scn->n_faults */
  wfault_entry *f;          /* [n] */
  wfault_change *changes;   /* [n_changes] this tick's: ends before starts, each in fault order */
  size_t n_changes;
  int64_t tick;             /* of the last wfault_step, -1 none */
} wfault;

/* The schedule of scn (its faults' ticks and streams).  0, WFAULT_EINVAL,
 * WFAULT_ENOMEM or WFAULT_EAGENT. */
int wfault_init(wfault *s, const scn_scenario *scn);
void wfault_fini(wfault *s);

/* Tick `tick` (each tick once, in order, from 0): the events of the faults
 * that end and start at it (fault_cleared, then fault_injected; agent and
 * port the fault's, detail "fault=I kind=K key=value ... name=\"...\""),
 * s->changes, and the tick's drop draws. */
void wfault_step(wfault *s, const scn_scenario *scn, int64_t tick, const wev_sink *out);

/* Fault i is active at tick t. */
int wfault_active(const wfault *s, size_t i, int64_t t);
/* This tick's sample of agent (roster index) on topic t is dropped. */
int wfault_dropped(const wfault *s, size_t agent, scn_fault_topic t);
/* ... the sample of tick `tick` (at most WFAULT_HISTORY - 1 ticks back, not
 * after the last step; 0 outside). */
int wfault_dropped_at(const wfault *s, size_t agent, scn_fault_topic t, int64_t tick);
/* The delay of agent's samples on topic t this tick [ticks], 0 none. */
int wfault_delay_ticks(const wfault *s, size_t agent, scn_fault_topic t);
int wfault_delay_ticks_at(const wfault *s, size_t agent, scn_fault_topic t, int64_t tick);
/* The most ticks any delay fault of agent on topic t takes (0 none): the
 * depth of the history a caller keeps for it. */
int wfault_max_delay_ticks(const wfault *s, size_t agent, scn_fault_topic t);
/* h mixed (FNV-1a) with the index of every active fault, in order; h
 * unchanged when none is active (a fault-free digest stays as it was). */
uint64_t wfault_digest(const wfault *s, uint64_t h);

/* Process faults (kill, hang): the fault is one (i < s->n); *back_tick its
 * end (the tick the agent is due back), -1 never (a kill without
 * restart_after_s: out for good); *restart 1 for a kill (a fresh process
 * comes back), 0 for a hang (the same process, continued). */
int wfault_process(const wfault *s, size_t i, int64_t *back_tick, int *restart);
/* The index of the first process fault, -1 none. */
long wfault_first_process(const wfault *s);

#ifdef __cplusplus
}
#endif
#endif
