/* progress.c — the progress display (progress.h). */
#include "progress.h"

#include <stdlib.h>
#include <string.h>

#include "ocodec.h"
#include "ofault.h"
#include "sensors.h"
#include "vehicle.h"

const char *progress_strerror(int err) {
  switch (err) {
#define PROGRESS_STR_(name, val, str) \
  case (val):                         \
    return (str);
    PROGRESS_ERRNO_MAP(PROGRESS_STR_)
#undef PROGRESS_STR_
  default:
    return "unknown progress error";
  }
}

int progress_init(progress_state *p, const progress_params *pp, const scn_scenario *s) {
  if (!p || !pp || !s) return PROGRESS_EINVAL;
  memset(p, 0, sizeof *p);
  p->last_decile = -1;
  p->live = p->n_agents = s->n_agents;
  p->seen = calloc(s->n_agents ? s->n_agents : 1, 1);
  p->s = s;
  p->active = calloc(s->n_faults ? s->n_faults : 1, 1);
  p->down = calloc(s->n_agents ? s->n_agents : 1, 1);
  return p->seen && p->active && p->down ? PROGRESS_OK : PROGRESS_ENOMEM;
}

void progress_fini(progress_state *p) {
  if (!p) return;
  free(p->seen);
  free(p->active);
  free(p->down);
  p->seen = p->active = p->down = NULL;
}

/* The scenario's fault a fault event names (index and agent checked);
 * its index, or n_faults. */
static size_t fault_of(const progress_state *p, const swarm_Event *e) {
  size_t i;
  char kind[32];
  const size_t n = p->s ? p->s->n_faults : 0;
  if (ofault_parse_detail(e->detail, &i, kind, sizeof kind) != OFAULT_OK || i >= n) return n;
  return p->s->faults[i].agent == e->agent ? i : n;
}

/* Agent's flag in p->down: 1 lost or out, 0 live; the live count follows. */
static void set_down(progress_state *p, int32_t agent, int down) {
  const size_t a = p->s ? scn_agent_index(p->s, agent) : p->n_agents;
  if (a >= p->n_agents || p->down[a] == down) return;
  p->down[a] = (unsigned char)down;
  p->live = down ? p->live - 1 : p->live + 1;
}

static int has_line(const char *kind) {
  static const char *const kinds[] = {"agent_lost",      "agent_rejoined", "command_rejected",
                                      "fault_injected",  "fault_cleared",  "agent_killed",
                                      "agent_stopped",   "agent_restarted", "agent_continued"};
  for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
    if (!strcmp(kind, kinds[i])) return 1;
  return 0;
}

void progress_event(progress_state *p, const progress_params *pp, const swarm_Event *e) {
  const int injected = !strcmp(e->kind, "fault_injected"), cleared = !strcmp(e->kind, "fault_cleared");
  if (injected || cleared) {
    const size_t i = fault_of(p, e);
    if (i < p->s->n_faults) {
      const scn_fault_kind k = p->s->faults[i].kind;
      if (k == SCN_FAULT_KILL || k == SCN_FAULT_HANG) set_down(p, e->agent, injected);
      p->active[i] = (unsigned char)injected;
    }
  }
  if (!strcmp(e->kind, "agent_lost")) set_down(p, e->agent, 1);
  if (!strcmp(e->kind, "agent_rejoined")) set_down(p, e->agent, 0);
  if (!pp->quiet && has_line(e->kind)) {
    if (pp->tty) fputc('\n', pp->out);
    fprintf(pp->out, "[swarmdock] t = %.1f s: %s agent %d: %s\n", (double)e->t_ns * 1e-9, e->kind, e->agent,
            e->detail);
  }
}

/* Latches held, from each agent's newest Truth (rows arrive per agent, not
 * in tick order across agents, until the recorder sorts them at the end),
 * each latch counted once (on its lower-id end) and, for a formation, how
 * many it needs. */
static void latch_count(progress_state *p, const progress_in *in, char *out, size_t n) {
  const recorder *r = in->r;
  const scn_scenario *s = in->s;
  out[0] = 0;
  if (r->n_truth == 0 || s->n_agents == 0 || s->n_agents > p->n_agents) return;
  unsigned char *seen = p->seen;
  memset(seen, 0, s->n_agents);
  size_t n_seen = 0;
  int latches = 0;
  /* a lost agent has no recent row: look no further back than 64 ticks' worth */
  const size_t stop = r->n_truth > 64 * s->n_agents ? r->n_truth - 64 * s->n_agents : 0;
  for (size_t i = r->n_truth; i-- > stop && n_seen < s->n_agents;) {
    const swarm_Truth *t = &r->truth[i];
    const size_t ai = scn_agent_index(s, t->agent);
    if (ai >= s->n_agents || seen[ai]) continue;
    seen[ai] = 1;
    n_seen++;
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) latches += t->latch_peer[k] > t->agent;
  }
  if (in->a && in->a->on)
    snprintf(out, n, "  latches %d/%d", latches, in->a->plan.n_edges);
  else if (latches)
    snprintf(out, n, "  latches %d", latches);
}

/* The agents' guidance modes (each agent's newest mode change), counted:
 * "  modes 4 station 2 extend"; empty without any. */
static void mode_count(const progress_in *in, char *out, size_t n) {
  const recorder *r = in->r;
  const scn_scenario *s = in->s;
  int count[OCODEC_N_SHOWN_MODES] = {0};
  out[0] = 0;
  for (size_t i = 0; i < s->n_agents; i++) {
    for (size_t k = r->n_ev; k-- > 0;) {
      const rec_event *e = &r->ev[k];
      if (e->agent != s->agents[i].id || !ocodec_is_mode(e->mode_to) || strcmp(e->kind, "mode_change"))
        continue;
      for (int m = 0; m < OCODEC_N_SHOWN_MODES; m++)
        if (e->mode_to == ocodec_shown_modes[m]) count[m]++;
      break;
    }
  }
  size_t off = 0;
  for (int m = 0; m < OCODEC_N_SHOWN_MODES && off < n; m++) {
    if (!count[m]) continue;
    const int w = snprintf(out + off, n - off, "%s%d %s", off ? " " : "  modes ", count[m],
                           ocodec_mode_name(ocodec_shown_modes[m]));
    if (w < 0) break;
    off += (size_t)w;
  }
}

/* The active faults in index order: "  faults: kill a3, drop/command a2"
 * (kind, "/" what it hits when the kind hits several things, the agent,
 * and the port of a magnet or release); what does not fit in n ends as
 * ", +K more"; "" without any. */
static void fault_list(const progress_state *p, char *out, size_t n) {
  out[0] = 0;
  size_t total = 0, shown = 0, off = 0;
  for (size_t i = 0; p->s && i < p->s->n_faults; i++) total += p->active[i] != 0;
  for (size_t i = 0; p->s && i < p->s->n_faults && total; i++) {
    if (!p->active[i]) continue;
    const scn_fault *f = &p->s->faults[i];
    const char *what = NULL;
    if (f->kind == SCN_FAULT_DROP || f->kind == SCN_FAULT_DELAY) what = scn_fault_topic_name((int)f->topic);
    if (f->kind == SCN_FAULT_SENSOR) what = sens_sensor_name(f->sensor);
    if (f->kind == SCN_FAULT_ACTUATOR) what = scn_fault_actuator_name((int)f->actuator);
    char one[96];
    const int port = f->kind == SCN_FAULT_MAGNET || f->kind == SCN_FAULT_RELEASE;
    snprintf(one, sizeof one, "%s%s%s%s a%d", shown ? ", " : "  faults: ", scn_fault_kind_name((int)f->kind),
             what ? "/" : "", what ? what : "", f->agent);
    if (port) snprintf(one + strlen(one), sizeof one - strlen(one), " p%d", f->port);
    char more[32];
    snprintf(more, sizeof more, ", +%zu more", total - shown - 1);
    /* room for this one, and for the "+K more" after it unless it is the last */
    if (off + strlen(one) + (shown + 1 < total ? strlen(more) : 0) >= n) {
      if (shown) snprintf(out + off, n - off, ", +%zu more", total - shown);
      return;
    }
    memcpy(out + off, one, strlen(one) + 1);
    off += strlen(one);
    shown++;
  }
}

void progress_detail(progress_state *p, const progress_in *in, char *out, size_t len) {
  latch_count(p, in, out, len);
  size_t used = strlen(out);
  if (in->a && in->a->on) mode_count(in, out + used, len - used);
  used = strlen(out);
  fault_list(p, out + used, len - used);
}

void progress_step(progress_state *p, const progress_params *pp, const progress_in *in) {
  const recorder *r = in->r;
  const scn_scenario *s = in->s;
  const swarm_Truth *t = r->n_truth ? &r->truth[r->n_truth - 1] : NULL;
  if (pp->quiet || !t) return;
  char lat[320];
  progress_detail(p, in, lat, sizeof lat);
  const double sim = (double)t->t_ns * 1e-9;
  const double rtf = t->loop_wall_s > 0 ? sim / t->loop_wall_s : 0.0;
  const double now = in->wall_s;
  if (pp->tty) {
    if (!in->final && now - p->last_print_s < 0.2) return;
    p->last_print_s = now;
    fprintf(pp->out,
            "\r[swarmdock] t = %7.1f / %.0f s  tick %6lld  agents live %zu/%zu%s  %6.0fx real time  %5.1f s", sim,
            s->duration_s, (long long)t->tick, p->live, s->n_agents, lat, rtf, now - in->t_start_wall_s);
    if (in->final) fputc('\n', pp->out);
  } else {
    int dec = (int)(10.0 * sim / s->duration_s);
    if (dec <= p->last_decile && !in->final) return;
    p->last_decile = dec;
    fprintf(pp->out, "[swarmdock] t = %.1f / %.0f s, tick %lld, agents live %zu/%zu%s, %.0fx real time\n", sim,
            s->duration_s, (long long)t->tick, p->live, s->n_agents, lat, rtf);
  }
}
