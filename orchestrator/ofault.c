/* ofault.c — the orchestrator's side of the fault schedule (ofault.h). */
#include "ofault.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sensors.h"

const char *ofault_strerror(int err) {
  switch (err) {
#define OFAULT_STR_(name, val, str) \
  case (val):                       \
    return (str);
    OFAULT_ERRNO_MAP(OFAULT_STR_)
#undef OFAULT_STR_
  default:
    return "unknown fault error";
  }
}

static const char EV_INJECTED[] = "fault_injected", EV_CLEARED[] = "fault_cleared", EV_LOST[] = "agent_lost";

int ofault_parse_detail(const char *detail, size_t *index, char *kind, size_t kind_len) {
  if (!detail || !index || !kind || kind_len == 0) return OFAULT_EINVAL;
  if (strncmp(detail, "fault=", 6) != 0) return OFAULT_EDETAIL;
  const char *p = detail + 6;
  if (*p < '0' || *p > '9') return OFAULT_EDETAIL;
  size_t i = 0;
  for (; *p >= '0' && *p <= '9'; p++) {
    if (i > (SIZE_MAX - 9) / 10) return OFAULT_EDETAIL;
    i = i * 10 + (size_t)(*p - '0');
  }
  if (strncmp(p, " kind=", 6) != 0) return OFAULT_EDETAIL;
  p += 6;
  const size_t n = strcspn(p, " \t");
  if (n == 0 || n >= kind_len) return OFAULT_EDETAIL;
  memcpy(kind, p, n);
  kind[n] = '\0';
  *index = i;
  return OFAULT_OK;
}

/* The scenario entry a fault event names, checked: OFAULT_OK with *f set. */
static int entry_of(const scn_scenario *s, int32_t agent, const char *detail, size_t *index,
                    const scn_fault **f) {
  char kind[32];
  const int r = ofault_parse_detail(detail, index, kind, sizeof kind);
  if (r != OFAULT_OK) return r;
  if (*index >= s->n_faults) return OFAULT_EINDEX;
  *f = &s->faults[*index];
  const char *want = scn_fault_kind_name((int)(*f)->kind);
  if (!want || strcmp(want, kind) != 0 || (*f)->agent != agent) return OFAULT_EMISMATCH;
  return OFAULT_OK;
}

static int is_process(const scn_fault *f) { return f->kind == SCN_FAULT_KILL || f->kind == SCN_FAULT_HANG; }

int ofault_decide(const scn_scenario *s, const char *ev_kind, int32_t agent, const char *detail,
                  ofault_action *out) {
  if (!s || !ev_kind || !out) return OFAULT_EINVAL;
  memset(out, 0, sizeof *out);
  const int injected = strcmp(ev_kind, EV_INJECTED) == 0;
  if (!injected && strcmp(ev_kind, EV_CLEARED) != 0) return OFAULT_OK;
  size_t i;
  const scn_fault *f;
  const int r = entry_of(s, agent, detail, &i, &f);
  if (r != OFAULT_OK) return r;
  if (!is_process(f)) return OFAULT_OK;
  const int kill = f->kind == SCN_FAULT_KILL;
  if (!injected && kill && !(f->restart_after_s > 0.0)) return OFAULT_EMISMATCH; /* never cleared */
  out->act = injected ? (kill ? OFAULT_KILL : OFAULT_STOP) : (kill ? OFAULT_RESTART : OFAULT_CONT);
  out->agent = agent;
  out->fault = i;
  return OFAULT_OK;
}

const char *ofault_event_kind(ofault_act act) {
  switch (act) {
  case OFAULT_KILL: return "agent_killed";
  case OFAULT_STOP: return "agent_stopped";
  case OFAULT_RESTART: return "agent_restarted";
  case OFAULT_CONT: return "agent_continued";
  case OFAULT_NONE: break;
  }
  return NULL;
}

void ofault_event(const ofault_action *a, int64_t tick, int64_t t_ns, char *buf, size_t len,
                  swarm_Event *out) {
  snprintf(buf, len, "fault=%zu", a->fault);
  memset(out, 0, sizeof *out);
  out->tick = tick;
  out->t_ns = t_ns;
  out->kind = (char *)ofault_event_kind(a->act);
  out->agent = a->agent;
  out->port = -1;
  out->peer_agent = 0;
  out->peer_port = -1;
  out->detail = buf;
  out->mode_from = swarm_MODE_NONE;
  out->mode_to = swarm_MODE_NONE;
}

int ofault_apply(procs_set *ps, const procs_params *p, const ofault_action *a) {
  if (!ps || !a || (a->act == OFAULT_RESTART && !p)) return OFAULT_EINVAL;
  switch (a->act) {
  case OFAULT_NONE: return OFAULT_OK;
  case OFAULT_KILL: return procs_signal_agent(ps, a->agent, SIGKILL) == PROCS_OK ? OFAULT_OK : OFAULT_ENOPROC;
  case OFAULT_STOP: return procs_signal_agent(ps, a->agent, SIGSTOP) == PROCS_OK ? OFAULT_OK : OFAULT_ENOPROC;
  case OFAULT_CONT: return procs_signal_agent(ps, a->agent, SIGCONT) == PROCS_OK ? OFAULT_OK : OFAULT_ENOPROC;
  case OFAULT_RESTART: return procs_start_agent(ps, p, a->agent) == PROCS_OK ? OFAULT_OK : OFAULT_ESTART;
  }
  return OFAULT_EINVAL;
}

int ofault_handle(const scn_scenario *s, procs_set *ps, const procs_params *p, recorder *r,
                  const swarm_Event *e, swarm_Event *done, char *buf, size_t len) {
  if (!s || !ps || !r || !e || !done || !buf) return OFAULT_EINVAL;
  memset(done, 0, sizeof *done);
  ofault_action a;
  int ret = ofault_decide(s, e->kind, e->agent, e->detail, &a);
  if (ret != OFAULT_OK || a.act == OFAULT_NONE || ps->n == 0) return ret;
  if ((ret = ofault_apply(ps, p, &a)) != OFAULT_OK) return ret;
  ofault_event(&a, e->tick, e->t_ns, buf, len, done);
  return rec_add_event(r, done) == 0 ? OFAULT_OK : OFAULT_ENOMEM;
}

/* The fault_cleared of the fault_injected r->ev[k] (same agent and fault
 * index: each fault is injected once); NULL when none. */
static const rec_event *cleared_of(const recorder *r, size_t k, size_t index) {
  for (size_t j = 0; j < r->n_ev; j++) {
    const rec_event *e = &r->ev[j];
    size_t i;
    char kind[32];
    if (!strcmp(e->kind, EV_CLEARED) && e->agent == r->ev[k].agent &&
        ofault_parse_detail(e->detail, &i, kind, sizeof kind) == OFAULT_OK && i == index)
      return e;
  }
  return NULL;
}

/* r->ev[k] as a fault_injected naming a fault of s: its index, else -1. */
static int injected_index(const scn_scenario *s, const recorder *r, size_t k, size_t *index) {
  const rec_event *e = &r->ev[k];
  const scn_fault *f;
  if (strcmp(e->kind, EV_INJECTED) != 0) return -1;
  return entry_of(s, e->agent, e->detail, index, &f) == OFAULT_OK ? 0 : -1;
}

size_t ofault_list(const scn_scenario *s, const recorder *r, ofault_entry *out, size_t cap) {
  size_t n = 0;
  for (size_t k = 0; k < r->n_ev; k++) {
    size_t i;
    if (injected_index(s, r, k, &i) != 0) continue;
    if (n < cap) {
      ofault_entry e = {.fault = i, .injected = &r->ev[k], .cleared = cleared_of(r, k, i)};
      size_t j = n; /* insertion by (tick, index); the events come in tick order */
      while (j > 0 && out[j - 1].injected->tick == e.injected->tick && out[j - 1].fault > e.fault) {
        out[j] = out[j - 1];
        j--;
      }
      out[j] = e;
    }
    n++;
  }
  return n;
}

void ofault_target(const scn_fault *f, char *buf, size_t len) {
  static const char axes[] = "xyz";
  const char *name;
  switch (f->kind) {
  case SCN_FAULT_KILL:
  case SCN_FAULT_HANG:
    snprintf(buf, len, "process");
    return;
  case SCN_FAULT_DROP:
  case SCN_FAULT_DELAY:
    name = scn_fault_topic_name((int)f->topic);
    snprintf(buf, len, "%s", name ? name : "?");
    return;
  case SCN_FAULT_SENSOR:
    name = sens_sensor_name(f->sensor);
    if (f->port >= 0) snprintf(buf, len, "%s port %d", name ? name : "?", f->port);
    else snprintf(buf, len, "%s", name ? name : "?");
    return;
  case SCN_FAULT_ACTUATOR:
    name = scn_fault_actuator_name((int)f->actuator);
    if (f->axis >= 0 && f->axis < 3) snprintf(buf, len, "%s %c", name ? name : "?", axes[f->axis]);
    else snprintf(buf, len, "%s port %d", name ? name : "?", f->port);
    return;
  case SCN_FAULT_MAGNET:
  case SCN_FAULT_RELEASE:
    snprintf(buf, len, "port %d", f->port);
    return;
  case SCN_FAULT_KIND_COUNT:
    break;
  }
  snprintf(buf, len, "?");
}

/* Span [from, to] of process fault r->ev[k] of agent: to its
 * fault_cleared, whose tick the world holds until the agent is back (or
 * ends the run at), -1 when never cleared.  0, or -1 when r->ev[k] is not
 * one. */
static int out_span(const scn_scenario *s, const recorder *r, size_t k, int32_t agent, int64_t *from,
                    int64_t *to) {
  size_t i;
  if (r->ev[k].agent != agent || injected_index(s, r, k, &i) != 0 || !is_process(&s->faults[i])) return -1;
  const rec_event *c = cleared_of(r, k, i);
  *from = r->ev[k].tick;
  *to = c ? c->tick : -1;
  return 0;
}

double ofault_out_s(const scn_scenario *s, const recorder *r, int32_t agent) {
  const int64_t end = rec_end_tick(r);
  int64_t covered = -1, ticks = 0; /* ticks before `covered` are counted; spans come by start */
  for (size_t k = 0; k < r->n_ev; k++) {
    int64_t from, to;
    if (out_span(s, r, k, agent, &from, &to) != 0) continue;
    if (to < 0 || to > end) to = end;
    if (from < covered) from = covered;
    if (to > from) ticks += to - from;
    if (to > covered) covered = to;
  }
  return s->control_hz ? (double)ticks / (double)s->control_hz : 0.0;
}

int ofault_out_at(const scn_scenario *s, const recorder *r, int32_t agent, int64_t tick) {
  for (size_t k = 0; k < r->n_ev && r->ev[k].tick <= tick; k++) {
    int64_t from, to;
    if (out_span(s, r, k, agent, &from, &to) == 0 && from <= tick && (to < 0 || tick <= to)) return 1;
  }
  return 0;
}

int ofault_out_for_good(const scn_scenario *s, const recorder *r, int32_t agent) {
  for (size_t k = 0; k < r->n_ev; k++) {
    size_t i;
    if (r->ev[k].agent != agent || injected_index(s, r, k, &i) != 0) continue;
    if (s->faults[i].kind == SCN_FAULT_KILL && !(s->faults[i].restart_after_s > 0.0)) return 1;
  }
  return 0;
}

const rec_event *ofault_unscheduled_loss(const scn_scenario *s, const recorder *r) {
  for (size_t k = 0; k < r->n_ev; k++) {
    const rec_event *e = &r->ev[k];
    if (!strcmp(e->kind, EV_LOST) && !ofault_out_at(s, r, e->agent, e->tick)) return e;
  }
  return NULL;
}
