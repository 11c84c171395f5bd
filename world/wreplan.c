/* wreplan.c — when the formation is due a re-plan (wreplan.h). */
#include "wreplan.h"

#include <stdlib.h>
#include <string.h>

int wrp_init(wrp_state *s, size_t n, int64_t grace_ticks, int on) {
  memset(s, 0, sizeof *s);
  s->n = n;
  s->grace_ticks = grace_ticks > 0 ? grace_ticks : 0;
  s->on = on;
  s->effect_tick = -1;
  s->out_since = malloc((n ? n : 1) * sizeof *s->out_since);
  s->handled = calloc(n ? n : 1, 1);
  s->due = calloc(n ? n : 1, 1);
  if (!s->out_since || !s->handled || !s->due) return -1;
  for (size_t i = 0; i < n; i++) s->out_since[i] = -1;
  return 0;
}

void wrp_fini(wrp_state *s) {
  free(s->out_since);
  free(s->handled);
  free(s->due);
  memset(s, 0, sizeof *s);
}

int wrp_step(wrp_state *s, int64_t tick, const unsigned char out_now[]) {
  int any = 0;
  for (size_t i = 0; i < s->n; i++) {
    s->due[i] = 0;
    if (!out_now[i]) {
      s->out_since[i] = -1; /* back within the grace: nothing to do */
      continue;
    }
    if (s->out_since[i] < 0) s->out_since[i] = tick;
    if (s->on && !s->handled[i] && tick - s->out_since[i] >= s->grace_ticks) {
      s->due[i] = 1;
      s->handled[i] = 1;
      any = 1;
    }
  }
  if (!any) return 0;
  s->revision++;
  s->effect_tick = tick + 1;
  return 1;
}
