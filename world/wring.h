/* wring.h — each agent's samples of its last ticks, for the delay faults
 * (docs/architecture.md, "Faults in the tick protocol"): a ring of `depth`
 * slots per agent, a sample of tick t in slot t % depth, so a delay of d
 * ticks needs depth d + 1.  Plain bytes of a fixed size (a Sensors sample
 * as sampled, an AgentStatus as received).  No DDS, no allocation but in
 * wring_init.
 */
#ifndef SD_WRING_H
#define SD_WRING_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wring {
  size_t n;                /* agents */
  size_t elem;             /* [bytes] one sample */
  int *depth;              /* [n] slots, 0: nothing kept for that agent */
  size_t *off;             /* [n] its first slot */
  int64_t *tick;           /* [slots] the tick a slot holds, -1 empty */
  unsigned char *data;     /* [slots * elem] */
} wring;

/* n agents, depth[i] slots for agent i, samples of elem bytes.  0, or -1
 * (out of memory, or an argument out of range). */
int wring_init(wring *r, size_t n, const int *depth, size_t elem);
void wring_fini(wring *r);
/* Agent i's sample of tick `tick` (>= 0) kept; nothing for an agent
 * without slots. */
void wring_put(wring *r, size_t i, int64_t tick, const void *sample);
/* Agent i's sample of tick `tick`, NULL when not kept (never put, before
 * tick 0, or overwritten by a newer tick). */
const void *wring_get(const wring *r, size_t i, int64_t tick);

#ifdef __cplusplus
}
#endif
#endif
