/* wfault.c — the fault schedule at tick level (wfault.h). */
#include "wfault.h"

#include <assert.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *wfault_strerror(int err) {
  switch (err) {
#define WFAULT_STR_(name, val, str) \
  case name:                        \
    return str;
    WFAULT_ERRNO_MAP(WFAULT_STR_)
#undef WFAULT_STR_
  }
  return err == 0 ? "ok" : "unknown wfault error";
}

int wfault_init(wfault *s, const scn_scenario *scn) {
  if (s == NULL || scn == NULL || (scn->n_faults > 0 && scn->faults == NULL)) return WFAULT_EINVAL;
  memset(s, 0, sizeof *s);
  s->tick = -1;
  const size_t cap = scn->n_faults > 0 ? scn->n_faults : 1;
  s->f = calloc(cap, sizeof *s->f);
  s->changes = calloc(2 * cap, sizeof *s->changes); /* a fault at most ends or starts */
  if (s->f == NULL || s->changes == NULL) {
    wfault_fini(s);
    return WFAULT_ENOMEM;
  }
  s->n = scn->n_faults;
  for (size_t i = 0; i < s->n; i++) {
    const scn_fault *f = &scn->faults[i];
    wfault_entry *e = &s->f[i];
    e->agent = scn_agent_index(scn, f->agent);
    if (e->agent >= scn->n_agents) {
      wfault_fini(s);
      return WFAULT_EAGENT;
    }
    e->kind = f->kind;
    e->topic = f->topic;
    e->rate = f->rate;
    e->ticks = f->ticks;
    e->start_tick = scn_fault_start_tick(scn, f);
    e->end_tick = scn_fault_end_tick(scn, f);
    sens_rng_seed(&e->rng, scn->seed, f->agent, WFAULT_STREAM_BASE + (uint64_t)i);
  }
  return 0;
}

void wfault_fini(wfault *s) {
  if (s == NULL) return;
  free(s->f);
  free(s->changes);
  memset(s, 0, sizeof *s);
  s->tick = -1;
}

int wfault_active(const wfault *s, size_t i, int64_t t) {
  const wfault_entry *e = &s->f[i];
  return t >= e->start_tick && (e->end_tick < 0 || t < e->end_tick);
}

/* ---- the events' detail ------------------------------------------------------ */

typedef struct text {
  char *p;
  size_t n, len;
} text;

static void add(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void add(text *t, const char *fmt, ...) {
  if (t->len >= t->n) return;
  va_list ap;
  va_start(ap, fmt);
  const int w = vsnprintf(t->p + t->len, t->n - t->len, fmt, ap);
  va_end(ap);
  if (w > 0) t->len += (size_t)w;
  if (t->len > t->n) t->len = t->n;
}

static const char *axis_name(int axis) {
  static const char *const n[] = {"x", "y", "z"};
  return axis >= 0 && axis < 3 ? n[axis] : "none";
}

/* "fault=I kind=K" and the kind's parameters, then name="..." (with " and
 * \ escaped) when it has one. */
static void detail(const scn_fault *f, size_t i, char *buf, size_t n) {
  text t = {buf, n, 0};
  buf[0] = '\0';
  const char *kind = scn_fault_kind_name(f->kind);
  add(&t, "fault=%zu kind=%s", i, kind ? kind : "unknown");
  switch (f->kind) {
  case SCN_FAULT_KILL:
    if (f->restart_after_s >= 0) add(&t, " restart_after_s=%.15g", f->restart_after_s);
    break;
  case SCN_FAULT_HANG: break;
  case SCN_FAULT_DROP:
    add(&t, " topic=%s rate=%.15g", scn_fault_topic_name(f->topic), f->rate);
    break;
  case SCN_FAULT_DELAY:
    add(&t, " topic=%s ticks=%d", scn_fault_topic_name(f->topic), f->ticks);
    break;
  case SCN_FAULT_SENSOR: {
    const char *sn = sens_sensor_name(f->sensor);
    add(&t, " sensor=%s", sn ? sn : "unknown");
    break;
  }
  case SCN_FAULT_ACTUATOR:
    add(&t, " actuator=%s", scn_fault_actuator_name(f->actuator));
    if (f->axis >= 0) add(&t, " axis=%s", axis_name(f->axis));
    break;
  case SCN_FAULT_MAGNET: break;
  case SCN_FAULT_RELEASE: add(&t, " inhibit_s=%.15g", f->inhibit_s); break;
  case SCN_FAULT_KIND_COUNT: break;
  }
  if (f->port >= 0) add(&t, " port=%d", f->port);
  if (f->mode != SCN_FMODE_NONE) add(&t, " mode=%s", scn_fault_mode_name(f->mode));
  if (f->n_value > 0) {
    add(&t, " value=");
    for (int k = 0; k < f->n_value && k < 3; k++) add(&t, "%s%.15g", k ? "," : "", f->value[k]);
  }
  if (f->duration_s >= 0) add(&t, " duration_s=%.15g", f->duration_s);
  if (f->name[0] != '\0') {
    add(&t, " name=\"");
    for (const char *c = f->name; *c; c++) add(&t, "%s%c", (*c == '"' || *c == '\\') ? "\\" : "", *c);
    add(&t, "\"");
  }
}

static void announce(const scn_fault *f, size_t i, wev_kind kind, const wev_sink *out) {
  char d[WEV_DETAIL_LEN];
  detail(f, i, d, sizeof d);
  wev_emit_port(out, kind, f->agent, f->port, "%s", d);
}

/* ---- the tick ---------------------------------------------------------------- */

void wfault_step(wfault *s, const scn_scenario *scn, int64_t tick, const wev_sink *out) {
  assert(tick > s->tick);
  s->tick = tick;
  s->n_changes = 0;
  for (size_t i = 0; i < s->n; i++)
    if (s->f[i].end_tick == tick) {
      announce(&scn->faults[i], i, WEV_FAULT_CLEARED, out);
      s->changes[s->n_changes++] = (wfault_change){i, s->f[i].agent, 0};
    }
  for (size_t i = 0; i < s->n; i++)
    if (s->f[i].start_tick == tick) {
      announce(&scn->faults[i], i, WEV_FAULT_INJECTED, out);
      s->changes[s->n_changes++] = (wfault_change){i, s->f[i].agent, 1};
    }
  for (size_t i = 0; i < s->n; i++) {
    wfault_entry *e = &s->f[i];
    if (e->kind != SCN_FAULT_DROP || !wfault_active(s, i, tick)) continue;
    e->drop[tick % WFAULT_HISTORY] = (uint8_t)(sens_rng_uniform(&e->rng) < e->rate);
  }
}

int wfault_dropped_at(const wfault *s, size_t agent, scn_fault_topic t, int64_t tick) {
  if (tick < 0 || tick > s->tick || tick <= s->tick - WFAULT_HISTORY) return 0;
  for (size_t i = 0; i < s->n; i++) {
    const wfault_entry *e = &s->f[i];
    if (e->kind == SCN_FAULT_DROP && e->agent == agent && e->topic == t && wfault_active(s, i, tick) &&
        e->drop[tick % WFAULT_HISTORY])
      return 1;
  }
  return 0;
}

int wfault_dropped(const wfault *s, size_t agent, scn_fault_topic t) {
  return wfault_dropped_at(s, agent, t, s->tick);
}

int wfault_delay_ticks_at(const wfault *s, size_t agent, scn_fault_topic t, int64_t tick) {
  int d = 0;
  for (size_t i = 0; i < s->n; i++) {
    const wfault_entry *e = &s->f[i];
    if (e->kind == SCN_FAULT_DELAY && e->agent == agent && e->topic == t && wfault_active(s, i, tick) &&
        e->ticks > d)
      d = e->ticks;
  }
  return d;
}

int wfault_delay_ticks(const wfault *s, size_t agent, scn_fault_topic t) {
  return wfault_delay_ticks_at(s, agent, t, s->tick);
}

int wfault_max_delay_ticks(const wfault *s, size_t agent, scn_fault_topic t) {
  int d = 0;
  for (size_t i = 0; i < s->n; i++) {
    const wfault_entry *e = &s->f[i];
    if (e->kind == SCN_FAULT_DELAY && e->agent == agent && e->topic == t && e->ticks > d) d = e->ticks;
  }
  return d;
}

uint64_t wfault_digest(const wfault *s, uint64_t h) {
  for (size_t i = 0; i < s->n; i++) {
    if (!wfault_active(s, i, s->tick)) continue;
    uint64_t v = (uint64_t)i;
    for (int b = 0; b < 8; b++) {
      h ^= (v >> (8 * b)) & 0xffu;
      h *= 1099511628211ULL; /* FNV-1a 64 prime */
    }
  }
  return h;
}

int wfault_process(const wfault *s, size_t i, int64_t *back_tick, int *restart) {
  if (i >= s->n) return 0;
  const wfault_entry *e = &s->f[i];
  if (e->kind != SCN_FAULT_KILL && e->kind != SCN_FAULT_HANG) return 0;
  if (back_tick) *back_tick = e->end_tick;
  if (restart) *restart = e->kind == SCN_FAULT_KILL;
  return 1;
}

long wfault_first_process(const wfault *s) {
  for (size_t i = 0; i < s->n; i++)
    if (s->f[i].kind == SCN_FAULT_KILL || s->f[i].kind == SCN_FAULT_HANG) return (long)i;
  return -1;
}
