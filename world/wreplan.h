/* wreplan.h — when the formation is due a re-plan (docs/architecture.md,
 * "Re-planning around an agent that is out"): the world watches which
 * agents are out at each tick and, for an agent out for grace ticks in a
 * row, announces a re-plan at that tick (the agreed tick D, whose state the
 * re-plan is made from) taking effect at D + 1 (the effect tick), which the
 * world then holds until every live agent has acknowledged the revision.
 *
 * "Out" is the caller's input, not a list of causes: today the world passes
 * an agent lost (liveliness, tick timeout) or taken out by a process fault
 * (a kill or a hang), and an agent whose status says it cannot finish can
 * be passed the same way.  An agent re-planned out stays out of the
 * formation if it comes back (the Plan then gives it no slot).  No DDS, no
 * allocation but in wrp_init; the same inputs give the same announcements.
 */
#ifndef SD_WREPLAN_H
#define SD_WREPLAN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wrp_state {
  size_t n;                /* agents, scenario order */
  int64_t grace_ticks;     /* round(formation.grace_s * control_hz), >= 0 */
  int on;                  /* a formation: re-plans are made */
  int64_t *out_since;      /* [n] the first tick of its current time out, -1 in */
  unsigned char *handled;  /* [n] re-planned out */
  unsigned char *due;      /* [n] in the re-plan announced by the last wrp_step that returned 1 */
  int32_t revision;        /* the newest revision announced, 0 none */
  int64_t effect_tick;     /* its effect tick, -1 none */
} wrp_state;

/* n agents; grace_ticks; on (0: never due).  0, or -1 out of memory. */
int wrp_init(wrp_state *s, size_t n, int64_t grace_ticks, int on);
void wrp_fini(wrp_state *s);

/* The tick's observation (out_now[i] nonzero: agent i out at `tick`).  1
 * when a re-plan is due at this tick: s->revision is its revision,
 * s->effect_tick = tick + 1, s->due[] the agents it is for (out for
 * grace_ticks, not re-planned out before); 0 otherwise. */
int wrp_step(wrp_state *s, int64_t tick, const unsigned char out_now[]);

#ifdef __cplusplus
}
#endif
#endif
