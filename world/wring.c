/* wring.c — the delay faults' samples of the last ticks (wring.h). */
#include "wring.h"

#include <stdlib.h>
#include <string.h>

int wring_init(wring *r, size_t n, const int *depth, size_t elem) {
  if (r == NULL || (n > 0 && depth == NULL) || elem == 0) return -1;
  memset(r, 0, sizeof *r);
  const size_t cap = n > 0 ? n : 1;
  r->depth = calloc(cap, sizeof *r->depth);
  r->off = calloc(cap, sizeof *r->off);
  if (r->depth == NULL || r->off == NULL) {
    wring_fini(r);
    return -1;
  }
  size_t slots = 0;
  for (size_t i = 0; i < n; i++) {
    if (depth[i] < 0) {
      wring_fini(r);
      return -1;
    }
    r->depth[i] = depth[i];
    r->off[i] = slots;
    slots += (size_t)depth[i];
  }
  r->tick = malloc((slots > 0 ? slots : 1) * sizeof *r->tick);
  r->data = calloc(slots > 0 ? slots : 1, elem);
  if (r->tick == NULL || r->data == NULL) {
    wring_fini(r);
    return -1;
  }
  for (size_t k = 0; k < slots; k++) r->tick[k] = -1;
  r->n = n;
  r->elem = elem;
  return 0;
}

void wring_fini(wring *r) {
  if (r == NULL) return;
  free(r->depth);
  free(r->off);
  free(r->tick);
  free(r->data);
  memset(r, 0, sizeof *r);
}

static size_t slot_of(const wring *r, size_t i, int64_t tick) {
  return r->off[i] + (size_t)(tick % r->depth[i]);
}

void wring_put(wring *r, size_t i, int64_t tick, const void *sample) {
  if (i >= r->n || r->depth[i] == 0 || tick < 0) return;
  const size_t k = slot_of(r, i, tick);
  r->tick[k] = tick;
  memcpy(r->data + k * r->elem, sample, r->elem);
}

const void *wring_get(const wring *r, size_t i, int64_t tick) {
  if (i >= r->n || r->depth[i] == 0 || tick < 0) return NULL;
  const size_t k = slot_of(r, i, tick);
  return r->tick[k] == tick ? r->data + k * r->elem : NULL;
}
