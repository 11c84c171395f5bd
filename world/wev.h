/* wev.h — the world's events as plain structs (docs/outputs.md, "Event
 * kinds").
 *
 * The world's modules decide what happened (an agent lost, a capture, a
 * collision, ...) and hand each event to a sink as it happens; the world's
 * main publishes them on the Event topic, stamped with the tick, in the
 * order they were emitted.  No DDS here: the wire's kind strings are the
 * world's codec's (wcodec.h).
 */
#ifndef SD_WEV_H
#define SD_WEV_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WEV_DETAIL_LEN 256 /* the detail text, truncated to this with its NUL */

typedef enum wev_kind {
  WEV_AGENT_JOINED = 0,  /* every agent at tick 0 */
  WEV_AGENT_LOST,        /* liveliness lost or a tick timeout */
  WEV_AGENT_REJOINED,    /* a lost agent's command is on time again */
  WEV_COMMAND_REJECTED,  /* an unknown agent id, or a command out of the limits */
  WEV_CAPTURE,           /* two end effectors within the capture tolerances */
  WEV_LATCH,             /* the latch made at a capture */
  WEV_BREAKAWAY,         /* a latch pulled beyond its holding force */
  WEV_UNLATCH,           /* a latch released: a magnet cancelled */
  WEV_COLLISION,         /* two cubesats' parts started touching, not a capture */
  WEV_RUN_END,           /* the run ended (agent 0) */
  WEV_FAULT_INJECTED,    /* a scheduled fault starts (wfault.h) */
  WEV_FAULT_CLEARED,     /* ... ends */
  WEV_REPLAN_DUE,        /* a re-plan announced: its agreed and effect ticks, the agents out */
  WEV_REPLAN_IN_FORCE,   /* every live agent acknowledged it: the effect tick goes on */
  WEV_BUILD_REFUSED,     /* a process of another build than the world's (the run ends) */
  WEV_N_KINDS
} wev_kind;

typedef struct wev {
  wev_kind kind;
  int32_t agent;         /* the agent it concerns, 0 none */
  int pair;              /* 1: port, peer and peer_port name the other party */
  int32_t port;          /* EHS port of agent, -1 the bus */
  int32_t peer;          /* the other agent's id */
  int32_t peer_port;     /* its port, -1 the bus */
  char detail[WEV_DETAIL_LEN];
} wev;

/* Where a module's events go: emit(ctx, e) for each, in order; e lives only
 * for the call.  A sink with emit NULL drops them. */
typedef struct wev_sink {
  void (*emit)(void *ctx, const wev *e);
  void *ctx;
} wev_sink;

/* One event of agent `agent` with a printf detail. */
void wev_emitf(const wev_sink *s, wev_kind kind, int32_t agent, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* One event of agent's port (-1 none), no peer. */
void wev_emit_port(const wev_sink *s, wev_kind kind, int32_t agent, int32_t port, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* One event between agent's port and peer's peer_port. */
void wev_emit_pair(const wev_sink *s, wev_kind kind, int32_t agent, int32_t port, int32_t peer,
                   int32_t peer_port, const char *fmt, ...) __attribute__((format(printf, 7, 8)));

#ifdef __cplusplus
}
#endif
#endif
