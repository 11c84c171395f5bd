/* roster.c — the agents' states and the commands in force (roster.h). */
#include "roster.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *roster_strerror(int err) {
  switch (err) {
#define ROSTER_STR_(name, val, str) \
  case name:                        \
    return str;
    ROSTER_ERRNO_MAP(ROSTER_STR_)
#undef ROSTER_STR_
  }
  return err == 0 ? "ok" : "unknown roster error";
}

/* The safe command: nothing thrusts or turns, every EHS braked, the coils
 * off (the permanent magnets alone). */
static void safe_cmd(roster_cmd *c) {
  memset(c, 0, sizeof *c);
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) c->ehs[p].braked = 1;
}

int roster_init(roster *s, const roster_params *p) {
  if (s == NULL || p == NULL || (p->n > 0 && p->agent == NULL)) return ROSTER_EINVAL;
  memset(s, 0, sizeof *s);
  const size_t n = p->n > 0 ? p->n : 1;
  s->agent = calloc(n, sizeof *s->agent);
  s->applied = calloc(n, sizeof *s->applied);
  s->ring = calloc(n * ROSTER_CMD_RING, sizeof *s->ring);
  if (s->agent == NULL || s->applied == NULL || s->ring == NULL) {
    roster_fini(s);
    return ROSTER_ENOMEM;
  }
  s->n = p->n;
  for (size_t i = 0; i < s->n; i++) {
    roster_agent *a = &s->agent[i];
    a->id = p->agent[i].id;
    a->state = ROSTER_WAITING;
    a->cmd_tick = -2;
    a->status_tick = -2;
    a->out_fault = -1;
    a->back_tick = -1;
    for (size_t k = 0; k < ROSTER_CMD_RING; k++) s->ring[i * ROSTER_CMD_RING + k].tick = -1;
    safe_cmd(&a->cmd); /* until its first command */
    safe_cmd(&s->applied[i]);
  }
  return 0;
}

void roster_fini(roster *s) {
  if (s == NULL) return;
  free(s->agent);
  free(s->applied);
  free(s->ring);
  s->agent = NULL;
  s->applied = NULL;
  s->ring = NULL;
  s->n = 0;
}

size_t roster_index(const roster *s, int32_t id) {
  for (size_t i = 0; i < s->n; i++)
    if (s->agent[i].id == id) return i;
  return s->n;
}

static void lose(roster_agent *a, const wev_sink *out, const char *why) {
  a->state = ROSTER_LOST;
  a->lost_writer = a->writer;
  a->lost_tick = a->cmd_tick;
  wev_emitf(out, WEV_AGENT_LOST, a->id, "%s", why);
}

/* A lost agent may come back: a restarted one (another writer), or one
 * that was only late (a newer tick from the same writer). */
static int may_rejoin(const roster_agent *a) {
  return a->state == ROSTER_LOST && (a->writer != a->lost_writer || a->cmd_tick > a->lost_tick);
}

static int is_out(const roster_agent *a) { return a->state == ROSTER_OUT || a->state == ROSTER_DUE; }

/* A sample of writer w for tick t (a command's, or a status's with w 0)
 * that brings an agent out or due back in: a fresh process's hello (a
 * kill's, from another writer than the killed one), or a sample for its
 * due tick or later. */
static int brings_back(const roster_agent *a, uint64_t w, int has_writer, int64_t t) {
  if (!a->back_restart && t == -1) return 0;
  if (a->back_restart && has_writer && w == a->out_writer) return 0;
  if (t == -1) return 1;
  return a->state == ROSTER_DUE && t >= a->back_tick;
}

static roster_cmd_slot *slot_of(roster *s, size_t i, int64_t tick) {
  return &s->ring[i * ROSTER_CMD_RING + (size_t)(tick % ROSTER_CMD_RING)];
}

void roster_command(roster *s, const roster_params *p, const roster_sample *in,
                    const wev_sink *out) {
  (void)p;
  const size_t i = roster_index(s, in->agent);
  if (i >= s->n) {
    if (in->valid) wev_emitf(out, WEV_COMMAND_REJECTED, in->agent, "unknown agent id %d", in->agent);
    return;
  }
  roster_agent *a = &s->agent[i];
  if (!in->valid) {
    if (!in->alive && a->state == ROSTER_LIVE) lose(a, out, "liveliness lost");
    return;
  }
  if (is_out(a) && !brings_back(a, in->writer, 1, in->tick)) return;
  if (in->tick < a->cmd_tick && in->tick != -1 && in->writer == a->writer) return; /* stale duplicate */
  if (in->tick >= 0) {
    roster_cmd_slot *sl = slot_of(s, i, in->tick);
    sl->tick = in->tick;
    sl->cmd = in->cmd;
  }
  a->cmd_tick = in->tick;
  a->writer = in->writer;
  a->heard_s = in->now_s;
  a->cmd = in->cmd;
  a->tasks_done = in->tasks_done;
}

long roster_status(roster *s, int32_t id, int valid, int64_t tick) {
  const size_t i = roster_index(s, id);
  if (i >= s->n || !valid || tick < -1) return -1; /* -1: the hello */
  roster_agent *a = &s->agent[i];
  if (is_out(a) && !brings_back(a, 0, 0, tick)) return -1;
  if (tick <= a->status_tick) return -1; /* not newer (a restarted agent goes on) */
  a->status_tick = tick;
  return (long)i;
}

int roster_join(roster *s, const roster_params *p) {
  size_t joined = 0, heard = 0;
  for (size_t i = 0; i < s->n; i++) {
    roster_agent *a = &s->agent[i];
    if ((a->state == ROSTER_WAITING || may_rejoin(a)) && a->cmd_tick >= -1) a->state = ROSTER_LIVE;
    joined += a->state == ROSTER_LIVE;
    heard += a->status_tick >= -1;
  }
  /* with the link, every agent's hello AgentStatus too (tick -1, written
   * with each hello command): its status writer then delivers to the
   * world, so no status of tick 0 on is lost to discovery (AgentStatus is
   * volatile) */
  return joined == s->n && (!p->link_on || heard == s->n);
}

void roster_joined(const roster *s, const wev_sink *out) {
  for (size_t i = 0; i < s->n; i++) wev_emitf(out, WEV_AGENT_JOINED, s->agent[i].id, "tick 0");
}

void roster_start(roster *s, double now_s) {
  for (size_t i = 0; i < s->n; i++) s->agent[i].heard_s = now_s;
}

/* Agent a due back by `need` has its command (and status) for it. */
static int back_in(const roster_agent *a, const roster_params *p, int64_t need) {
  return a->cmd_tick >= need && (!p->link_on || a->status_tick >= need);
}

int roster_lockstep(roster *s, const roster_params *p, int64_t need, const wev_sink *out) {
  /* a lost agent whose command for `need` is here rejoins now; it is never
   * waited for before that */
  for (size_t i = 0; i < s->n; i++) {
    roster_agent *a = &s->agent[i];
    if (may_rejoin(a) && a->cmd_tick == need) {
      a->state = ROSTER_LIVE;
      wev_emitf(out, WEV_AGENT_REJOINED, a->id, "command for tick %" PRId64, need);
    } else if (a->state == ROSTER_DUE && a->back_tick <= need && back_in(a, p, need)) {
      a->state = ROSTER_LIVE;
      a->out_fault = -1;
      wev_emitf(out, WEV_AGENT_REJOINED, a->id, "back at tick %" PRId64 " (%s)", need,
                a->back_restart ? "restarted" : "continued");
    }
  }
  if (roster_awaited(s, p, need) < s->n) return 0;
  /* every live agent's command is here, and its status (written before the
   * command: the Link waits for it as long as for the command, no longer) */
  for (size_t i = 0; i < s->n; i++) {
    const roster_agent *a = &s->agent[i];
    if (a->state == ROSTER_LIVE && (a->cmd_tick < need || (p->link_on && a->status_tick < need)))
      return 0;
  }
  return 1;
}

void roster_timeout(roster *s, const roster_params *p, int64_t need, const wev_sink *out) {
  for (size_t i = 0; i < s->n; i++) {
    roster_agent *a = &s->agent[i];
    char why[96];
    if (a->state == ROSTER_LIVE && a->cmd_tick < need) {
      snprintf(why, sizeof why, "tick timeout: no command for tick %" PRId64 " in %.1f s", need,
               p->tick_timeout_s);
      lose(a, out, why);
    } else if (a->state == ROSTER_LIVE && p->link_on && a->status_tick < need) {
      /* its partners would miss it from the Link: as good as silent */
      snprintf(why, sizeof why, "tick timeout: no AgentStatus for tick %" PRId64 " in %.1f s", need,
               p->tick_timeout_s);
      lose(a, out, why);
    }
  }
}

void roster_realtime(roster *s, const roster_params *p, double now_s, const wev_sink *out) {
  for (size_t i = 0; i < s->n; i++) {
    roster_agent *a = &s->agent[i];
    const int silent = now_s - a->heard_s > p->tick_timeout_s;
    if (may_rejoin(a) && !silent && a->cmd_tick >= 0) {
      a->state = ROSTER_LIVE;
      wev_emitf(out, WEV_AGENT_REJOINED, a->id, "command for tick %" PRId64, a->cmd_tick);
    } else if (a->state == ROSTER_LIVE && silent) {
      char why[64];
      snprintf(why, sizeof why, "tick timeout: silent for %.1f s", p->tick_timeout_s);
      lose(a, out, why);
    }
  }
}

/* Coil current requests: finite and within 10x i_max (saturated to i_max
 * when applied). */
static int coil_validate(const roster_params *p, const double i_A[VEH_MAX_EHS_PORTS], char *why,
                         size_t n) {
  for (int k = 0; k < VEH_MAX_EHS_PORTS; k++)
    if (!isfinite(i_A[k]) || fabs(i_A[k]) > 10.0 * p->coil_i_max_A) {
      snprintf(why, n, "coil_i_A[%d] is %g (limit %g A, rejected beyond 10x)", k, i_A[k],
               p->coil_i_max_A);
      return -1;
    }
  return 0;
}

/* The command of agent i for tick `want`, NULL when not at hand: its
 * newest; under a delay, an older one from its ring. */
static const roster_cmd *cmd_of(const roster *s, size_t i, int64_t want) {
  const roster_agent *a = &s->agent[i];
  if (a->cmd_tick == want) return &a->cmd;
  if (want < 0 || a->cmd_delay_ticks == 0) return NULL;
  const roster_cmd_slot *sl = &s->ring[i * ROSTER_CMD_RING + (size_t)(want % ROSTER_CMD_RING)];
  return sl->tick == want ? &sl->cmd : NULL;
}

void roster_choose(roster *s, const roster_params *p, int64_t need, int64_t tick,
                   const wev_sink *out) {
  for (size_t i = 0; i < s->n; i++) {
    const roster_agent *a = &s->agent[i];
    roster_cmd *c = &s->applied[i];
    safe_cmd(c);
    if (a->state != ROSTER_LIVE || need < 0) continue;
    /* the command's tick: `need` (realtime: the newest), a delay's ticks
     * earlier */
    const int64_t want = (p->realtime ? a->cmd_tick : need) - a->cmd_delay_ticks;
    if (p->realtime && want < tick - ROSTER_STALE_TICKS) continue; /* stale: safe */
    const roster_cmd *cmd = cmd_of(s, i, want);
    if (cmd == NULL || a->cmd_dropped) continue;
    char why[160];
    if (act_validate(&p->agent[i].ap, &cmd->act, why, sizeof why) != 0 ||
        ehs_act_validate(&p->ehs_ap, cmd->ehs, VEH_MAX_EHS_PORTS, why, sizeof why) != 0 ||
        coil_validate(p, cmd->coil_A, why, sizeof why) != 0) {
      wev_emitf(out, WEV_COMMAND_REJECTED, a->id, "tick %" PRId64 ": %s", want, why);
      continue;
    }
    c->act = cmd->act;
    memcpy(c->ehs, cmd->ehs, sizeof c->ehs);
    /* like every actuator: saturated up to 10x the limit, rejected beyond
     * (coil_validate) */
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++)
      c->coil_A[k] = fmax(-p->coil_i_max_A, fmin(p->coil_i_max_A, cmd->coil_A[k]));
  }
}

int roster_success(const roster *s, const roster_params *p) {
  if (!p->success_all_tasks) return 0;
  size_t counted = 0;
  for (size_t i = 0; i < s->n; i++) {
    const roster_agent *a = &s->agent[i];
    if (roster_out_for_good(s, i) || (a->released && a->state != ROSTER_LIVE)) continue;
    counted++;
    if (a->state != ROSTER_LIVE || a->tasks_done < (int32_t)p->agent[i].n_tasks) return 0;
  }
  return counted > 0 || s->n == 0;
}

/* ---- faults ------------------------------------------------------------------ */

void roster_cmd_faults(roster *s, size_t i, int delay_ticks, int dropped) {
  if (i >= s->n) return;
  s->agent[i].cmd_delay_ticks = delay_ticks > 0 ? delay_ticks : 0;
  s->agent[i].cmd_dropped = dropped != 0;
}

int roster_out(roster *s, size_t i, long fault, int64_t back_tick, int restart) {
  if (i >= s->n) return 1;
  roster_agent *a = &s->agent[i];
  if (is_out(a)) return 1;
  a->state = ROSTER_OUT;
  a->out_fault = fault;
  a->back_tick = back_tick;
  a->back_restart = restart != 0;
  a->out_writer = a->writer;
  /* what comes back is waited for afresh: its status ticks, and for a
   * fresh process no command of the killed one */
  a->status_tick = -2;
  if (a->back_restart)
    for (size_t k = 0; k < ROSTER_CMD_RING; k++) s->ring[i * ROSTER_CMD_RING + k].tick = -1;
  return 0;
}

int roster_back(roster *s, size_t i, long fault) {
  if (i >= s->n) return 1;
  roster_agent *a = &s->agent[i];
  if (a->state != ROSTER_OUT || a->out_fault != fault || a->back_tick < 0) return 1;
  a->state = ROSTER_DUE;
  return 0;
}

void roster_release(roster *s, size_t i) {
  if (i < s->n) s->agent[i].released = 1;
}

int roster_out_for_good(const roster *s, size_t i) {
  const roster_agent *a = &s->agent[i];
  return a->state == ROSTER_OUT && a->back_tick < 0;
}

size_t roster_awaited_hello(const roster *s, const roster_params *p) {
  for (size_t i = 0; i < s->n; i++) {
    const roster_agent *a = &s->agent[i];
    if (a->state != ROSTER_DUE || !a->back_restart) continue;
    const int hello = a->cmd_tick >= -1 && a->writer != a->out_writer;
    if (!hello || (p->link_on && a->status_tick < -1)) return i;
  }
  return s->n;
}

size_t roster_awaited(const roster *s, const roster_params *p, int64_t need) {
  for (size_t i = 0; i < s->n; i++) {
    const roster_agent *a = &s->agent[i];
    if (a->state == ROSTER_DUE && a->back_tick <= need && !back_in(a, p, need)) return i;
  }
  return s->n;
}
