/* assembly.c — formation -> plan -> tasks, and completion (assembly.h). */
#include "assembly.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "orbit.h"
#include "replan.h"

/* The transits end at the approach points (docs/guidance.md: slot + approach_m
 * outward; the approach flies the rest straight in): the planner keeps
 * every bus ~1.2 m clear of every other (the transit's folded radius +
 * margin), so neighbouring approach points need about twice that between
 * them.  At the 10 m spacing the slots themselves are (approach_m 0); the
 * thruster-only ring at 1 m needs them drawn 3 m out. */
#define APPROACH_CLEAR_M 4.0

static void fm_from_scn(const scn_scenario *s, fm_params *p, fm_vehicle *v) {
  fm_params_default(p);
  p->kind = s->formation.kind == SCN_FORMATION_HONEYCOMB ? FM_HONEYCOMB : FM_HEXAGON_RING;
  p->rings = s->formation.rings;
  p->spacing_m = s->formation.spacing_m;
  p->plane = (fm_plane)s->formation.plane;
  memcpy(p->centre_L, s->formation.centre, sizeof p->centre_L);
  fm_vehicle_default(v);
  v->bus_x_m = s->vehicle.bus_size_m[0];
  v->bus_y_m = s->vehicle.bus_size_m[1];
  v->box_x_m = s->vehicle.ehs_box_m[0];
  v->box_y_m = s->vehicle.ehs_box_m[1];
}

static scn_task *add_task(scn_scenario *s, size_t *cap) {
  if (s->n_tasks == *cap) {
    size_t nc = *cap ? 2 * *cap : 16;
    scn_task *t = realloc(s->tasks, nc * sizeof *t);
    if (!t) return NULL;
    s->tasks = t;
    *cap = nc;
  }
  scn_task *t = &s->tasks[s->n_tasks++];
  memset(t, 0, sizeof *t);
  return t;
}

/* Both ends of the docking of order step st: one dock task each (the guidance
 * makes it when its turn comes: the tree edges as the structure reaches
 * them, the closing edges once both ends are in the structure). */
static int edge_tasks(scn_scenario *s, size_t *cap, const asm_plan *a, const int *agent_of_slot,
                      const fm_step *st) {
  const scn_formation *f = &s->formation;
  const fm_edge *e = &a->plan.edge[st->edge];
  const fm_end *end[2] = {&e->a, &e->b};
  for (int k = 0; k < 2; k++) {
    const fm_end *me = end[k], *other = end[1 - k];
    const scn_agent *ag = &s->agents[agent_of_slot[me->slot]];
    const scn_agent *peer = &s->agents[agent_of_slot[other->slot]];
    scn_task *t = add_task(s, cap);
    if (!t) return -1;
    t->t_s = 0.0;
    t->agent = ag->id;
    t->kind = SCN_TASK_DOCK;
    t->dock.port = me->port;
    t->dock.partner = peer->id;
    t->dock.partner_port = other->port;
    t->dock.type = st->joiner_slot < 0         ? SCN_DOCK_CLOSING
                   : st->joiner_slot == me->slot ? SCN_DOCK_TREE_CHILD
                                                 : SCN_DOCK_TREE_PARENT;
    t->dock.j2_deg = me->j2_rad * 180.0 / M_PI;
    /* stop short of the meeting point: the capture closes the gap */
    t->dock.extend_m = me->extension_m - f->standoff_m;
    t->dock.deploy_s = f->deploy_s;
    t->dock.timeout_s = f->capture_timeout_s;
    t->dock.current_A = 0.0;
  }
  return 0;
}

static int slot_tasks(scn_scenario *s, size_t *cap, const asm_plan *a, int root, const int *keep_slot,
                      double t0_s);
static int dock_tasks(scn_scenario *s, size_t *cap, const asm_plan *a, const int *agent_of_slot,
                      const fm_step *order, int n);

/* The dispersed start positions (scn_dispersal) for s->seed, written over
 * the agents' given positions; attitudes and velocities stay as given. */
static scn_err disperse(scn_scenario *s, const char *origin, char err[SCN_ERR_LEN]) {
  const scn_dispersal *d = &s->dispersal;
  if (!d->on || s->n_agents == 0) return SCN_OK;
  const unsigned line = d->line ? d->line : 1;
  const int n = (int)s->n_agents;
  fm_dispersal p = {d->min_m, d->max_m, {s->formation.centre[0], s->formation.centre[1], s->formation.centre[2]}};
  double (*r)[3] = calloc((size_t)n, sizeof *r);
  if (!r) {
    snprintf(err, SCN_ERR_LEN, "%s:%u: dispersal: out of memory", origin, line);
    return SCN_ENOMEM;
  }
  const int rc = fm_disperse(&p, s->seed, n, r);
  if (rc == FM_OK)
    for (int i = 0; i < n; i++) memcpy(s->agents[i].pose, r[i], sizeof r[i]);
  free(r);
  if (rc == FM_ENOROOM) {
    snprintf(err, SCN_ERR_LEN, "%s:%u: dispersal: %zu agents do not fit %g m apart in %g..%g m", origin, line,
             s->n_agents, FM_DISPERSE_CLEAR_M, d->min_m, d->max_m);
    return SCN_ESCHEMA;
  }
  if (rc != FM_OK) {
    snprintf(err, SCN_ERR_LEN, "%s:%u: dispersal: %s", origin, line, fm_strerror(rc));
    return SCN_ESCHEMA;
  }
  return SCN_OK;
}

scn_err asm_expand(scn_scenario *s, const char *origin, asm_plan *out, char err[SCN_ERR_LEN]) {
  memset(out, 0, sizeof *out);
  const scn_err rd = disperse(s, origin, err);
  if (rd != SCN_OK) return rd;
  if (s->formation.kind == SCN_FORMATION_NONE) return SCN_OK;
  const unsigned line = s->formation.line ? s->formation.line : 1;
  fm_params p;
  fm_vehicle v;
  fm_from_scn(s, &p, &v);
  /* the agents with a slot: all but the spares (formation.spares), in
   * scenario order; idx[k] is the k-th one's scenario index */
  int ports[FM_MAX_AGENTS], idx[FM_MAX_AGENTS];
  const int n_all = (int)s->n_agents;
  int n = 0;
  for (int i = 0; i < n_all && i < FM_MAX_AGENTS; i++) {
    if (scn_is_spare(s, s->agents[i].id)) continue;
    idx[n] = i;
    ports[n++] = s->agents[i].ehs_ports;
  }
  const int n_spares = (int)s->formation.n_spares;
  char msg[SCN_ERR_LEN - 64];
  if (n_all > FM_MAX_AGENTS || n > FM_MAX_SLOTS || fm_validate(&p, &v, n, ports, msg, sizeof msg) != 0) {
    if (n_all > FM_MAX_AGENTS || n > FM_MAX_SLOTS)
      snprintf(msg, sizeof msg, "formation: more than %d agents (%d with a slot)", FM_MAX_AGENTS, FM_MAX_SLOTS);
    else if (n_spares > 0 && n != (p.kind == FM_HONEYCOMB ? 6 * p.rings * p.rings : 6))
      snprintf(msg, sizeof msg, "formation: the formation has %d slots but the scenario has %d agents besides its %d spares",
               (p.kind == FM_HONEYCOMB ? 6 * p.rings * p.rings : 6), n, n_spares);
    snprintf(err, SCN_ERR_LEN, "%s:%u: %s", origin, line, msg);
    return SCN_ESCHEMA;
  }
  if (fm_build(&p, &v, &out->plan, msg, sizeof msg) != 0) {
    snprintf(err, SCN_ERR_LEN, "%s:%u: %s", origin, line, msg);
    return SCN_ESCHEMA;
  }
  double (*r)[3] = calloc((size_t)n, sizeof *r), (*vel)[3] = calloc((size_t)n, sizeof *vel);
  fm_workspace *ws = malloc(sizeof *ws);
  if (!r || !vel || !ws) {
    free(r);
    free(vel);
    free(ws);
    snprintf(err, SCN_ERR_LEN, "%s:%u: formation: out of memory", origin, line);
    return SCN_ENOMEM;
  }
  for (int k = 0; k < n; k++) {
    memcpy(r[k], s->agents[idx[k]].pose, sizeof r[k]);
    memcpy(vel[k], s->agents[idx[k]].velocity, sizeof vel[k]);
  }
  orbit_params op;
  orbit_default_params(&op);
  if (s->orbit == SCN_ORBIT_CW) orbit_params_init(&op, ORBIT_CW, s->altitude_km);
  int slot_of[FM_MAX_SLOTS];
  const int ra = fm_assign(&out->plan, n, ports, (const double(*)[3])r, (const double(*)[3])vel,
                           s->formation.transit_s, op.n_radps, ws, slot_of, &out->dv_planned_mps);
  out->n_agents = n_all;
  for (int i = 0; i < n_all; i++) out->slot_of_agent[i] = -1;
  for (int k = 0; k < n && ra == 0; k++) out->slot_of_agent[idx[k]] = slot_of[k];
  for (int e = 0; e < out->plan.n_edges; e++) out->edge_on[e] = 1;
  out->root_slot = out->plan.n_edges > 0 ? out->plan.order[0].anchor_slot : -1;
  free(r);
  free(vel);
  free(ws);
  if (ra != 0) {
    snprintf(err, SCN_ERR_LEN, "%s:%u: formation: no assignment (%s)", origin, line, fm_strerror(ra));
    return SCN_ESCHEMA;
  }
  out->on = 1;
  const scn_formation *f = &s->formation;
  if (f->planned) return SCN_OK;

  int agent_of_slot[FM_MAX_SLOTS];
  for (int i = 0; i < n_all; i++)
    if (out->slot_of_agent[i] >= 0) agent_of_slot[out->slot_of_agent[i]] = i;
  size_t cap = s->n_tasks;
  if (slot_tasks(s, &cap, out, out->root_slot, NULL, 0.0) || dock_tasks(s, &cap, out, agent_of_slot, out->plan.order, out->plan.n_edges))
    goto nomem;
  s->formation.planned = true;
  return SCN_OK;
nomem:
  snprintf(err, SCN_ERR_LEN, "%s:%u: formation: out of memory", origin, line);
  return SCN_ENOMEM;
}

/* Each agent's slot task in agent order (the slot: transit, approach,
 * station; docs/guidance.md): of the agents the plan gives a slot, and of
 * those in keep_slot[] (NULL none) at the slot given there; a spare given
 * its slot now (started[i]) starts at t0_s, every other at 0. */
static int slot_tasks_at(scn_scenario *s, size_t *cap, const asm_plan *a, int root, const int *keep_slot,
                         const unsigned char *started, double t0_s) {
  const scn_formation *f = &s->formation;
  /* thruster-only: the same slots drawn in to contact_m spacing */
  const double scale = f->thruster_only ? f->contact_m / f->spacing_m : 1.0;
  for (int i = 0; i < a->n_agents; i++) {
    const int slot = a->slot_of_agent[i] >= 0 ? a->slot_of_agent[i] : keep_slot != NULL ? keep_slot[i] : -1;
    if (slot < 0) continue;
    const fm_slot *sl = &a->plan.slot[slot];
    scn_task *t = add_task(s, cap);
    if (!t) return -1;
    t->t_s = started != NULL && started[i] ? t0_s : 0.0;
    t->agent = s->agents[i].id;
    t->kind = SCN_TASK_SLOT;
    double out_dir[3], l = 0.0;
    for (int k = 0; k < 3; k++) {
      t->slot.pose[k] = f->centre[k] + scale * (sl->r_L[k] - f->centre[k]);
      out_dir[k] = sl->r_L[k] - f->centre[k];
      l += out_dir[k] * out_dir[k];
    }
    memcpy(t->slot.pose + 3, sl->rpy_rad, 3 * sizeof(double));
    t->slot.transit_s = f->transit_s;
    t->slot.approach_m = fmax(0.0, APPROACH_CLEAR_M - scale * f->spacing_m);
    l = sqrt(l);
    for (int k = 0; k < 3; k++) t->slot.approach_dir[k] = l > 1e-9 ? out_dir[k] / l : (k == 0 ? 1.0 : 0.0);
    if (l > 1e-9) { /* exactly unit, as the parser checks */
      const double m = sqrt(t->slot.approach_dir[0] * t->slot.approach_dir[0] +
                            t->slot.approach_dir[1] * t->slot.approach_dir[1] +
                            t->slot.approach_dir[2] * t->slot.approach_dir[2]);
      for (int k = 0; k < 3; k++) t->slot.approach_dir[k] /= m;
    }
    t->slot.root = !f->thruster_only && a->slot_of_agent[i] == root;
    t->slot.keep = !f->thruster_only && f->keep;
    t->slot.undock_t_s = -1.0;
  }
  return 0;
}

static int slot_tasks(scn_scenario *s, size_t *cap, const asm_plan *a, int root, const int *keep_slot,
                      double t0_s) {
  return slot_tasks_at(s, cap, a, root, keep_slot, NULL, t0_s);
}

/* Both ends' dock tasks of each step of order[0..n) (none thruster-only). */
static int dock_tasks(scn_scenario *s, size_t *cap, const asm_plan *a, const int *agent_of_slot,
                      const fm_step *order, int n) {
  if (s->formation.thruster_only) return 0;
  for (int j = 0; j < n; j++)
    if (edge_tasks(s, cap, a, agent_of_slot, &order[j])) return -1;
  return 0;
}

/* Thruster-only: complete when every bus is within the edge tolerance of
 * its contact slot (no latches to make). */
static void thruster_only_status(const asm_plan *a, const scn_scenario *s, const recorder *r,
                                 asm_status *out) {
  const scn_formation *f = &s->formation;
  const double scale = f->contact_m / f->spacing_m, tol = a->plan.params.edge_tol_m;
  out->edges = 0;
  size_t i = 0;
  while (i < r->n_truth) {
    const int64_t tick = r->truth[i].tick;
    size_t j = i;
    double worst = 0.0;
    size_t seen = 0;
    for (; j < r->n_truth && r->truth[j].tick == tick; j++) {
      const size_t ai = scn_agent_index(s, r->truth[j].agent);
      if (ai >= s->n_agents || a->slot_of_agent[ai] < 0) continue; /* a spare */
      const fm_slot *sl = &a->plan.slot[a->slot_of_agent[ai]];
      double d2 = 0.0;
      for (int k = 0; k < 3; k++) {
        const double e = r->truth[j].r_LVLH[k] - (f->centre[k] + scale * (sl->r_L[k] - f->centre[k]));
        d2 += e * e;
      }
      worst = fmax(worst, sqrt(d2));
      seen++;
    }
    size_t with_slot = 0;
    for (int k = 0; k < a->n_agents; k++) with_slot += a->slot_of_agent[k] >= 0;
    const int c = seen == with_slot && worst <= tol;
    if (c && out->complete_at_s < 0.0) out->complete_at_s = (double)r->truth[i].t_ns * 1e-9;
    if (j == r->n_truth) {
      out->complete = c;
      out->max_edge_error_m = worst;
    }
    i = j;
  }
}

void asm_status_of(const asm_plan *a, const scn_scenario *s, const recorder *r, asm_status *out) {
  memset(out, 0, sizeof *out);
  out->complete_at_s = -1.0;
  if (!a->on) return;
  if (s->formation.thruster_only) {
    thruster_only_status(a, s, r, out);
    return;
  }
  const int n = (int)s->n_agents;
  out->edges = 0; /* the plan in force's */
  for (int e = 0; e < a->plan.n_edges; e++) out->edges += a->edge_on[e] != 0;
  fm_latch lt[FM_MAX_EDGES * 2];
  double (*pos)[3] = calloc((size_t)n, sizeof *pos);
  if (!pos) return;
  /* walk the ticks (the recorder sorts by tick): the first tick every
   * planned latch is held with every edge in tolerance; the loads from
   * then on; the state at the last tick */
  size_t i = 0;
  while (i < r->n_truth) {
    const int64_t tick = r->truth[i].tick;
    size_t j = i;
    int nl = 0;
    double load = 0.0;
    for (; j < r->n_truth && r->truth[j].tick == tick; j++) {
      const swarm_Truth *t = &r->truth[j];
      const size_t ai = scn_agent_index(s, t->agent);
      if (ai >= s->n_agents) continue;
      memcpy(pos[ai], t->r_LVLH, sizeof pos[ai]);
      for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
        if (t->latch_peer[p] <= 0) continue;
        const size_t bi = scn_agent_index(s, t->latch_peer[p]);
        if (bi >= s->n_agents || nl >= FM_MAX_EDGES * 2) continue;
        lt[nl++] = (fm_latch){(int)ai, p, (int)bi, t->latch_peer_port[p]};
        load = fmax(load, t->latch_load_N[p]);
      }
    }
    fm_status st;
    memset(&st, 0, sizeof st);
    const int c = fm_complete_part(&a->plan, a->edge_on, n, a->slot_of_agent, lt, nl, (const double(*)[3])pos,
                                   a->plan.params.edge_tol_m, &st);
    if (c == 1 && out->complete_at_s < 0.0) out->complete_at_s = (double)r->truth[i].t_ns * 1e-9;
    if (out->complete_at_s >= 0.0) out->max_internal_load_N = fmax(out->max_internal_load_N, load);
    if (j == r->n_truth) { /* the last tick */
      out->complete = c == 1;
      out->edges_latched = st.edges_latched;
      out->max_edge_error_m = st.max_edge_error_m;
    }
    i = j;
  }
  free(pos);
}

int asm_members(const asm_plan *a, const scn_scenario *s, int32_t ids[]) {
  int n = 0;
  for (int i = 0; i < a->n_agents && i < (int)s->n_agents; i++)
    if (a->slot_of_agent[i] >= 0) ids[n++] = s->agents[i].id;
  return n;
}

scn_err asm_replan(asm_plan *a, scn_scenario *s, const unsigned char out[], const double r_L[][3],
                   const double v_L[][3], const unsigned char edge_latched[], int64_t state_tick,
                   int64_t effect_tick, char err[SCN_ERR_LEN]) {
  const int n = a->n_agents;
  int ports[FM_MAX_AGENTS];
  for (int i = 0; i < n; i++) ports[i] = s->agents[i].ehs_ports;
  orbit_params op;
  orbit_default_params(&op);
  if (s->orbit == SCN_ORBIT_CW) orbit_params_init(&op, ORBIT_CW, s->altitude_km);
  const fm_replan_in in = {.n_agents = n, .slot_of_agent = a->slot_of_agent, .out = out, .ehs_ports = ports,
                           .r_L = r_L, .v_L = v_L, .edge_on = a->edge_on, .edge_latched = edge_latched,
                           .edge_failed = NULL, /* a port with no alternative: the entry point */
                           .root_slot = a->root_slot, .T_s = s->formation.transit_s, .n_radps = op.n_radps};
  fm_replan_out *o = malloc(sizeof *o);
  if (o == NULL) {
    snprintf(err, SCN_ERR_LEN, "re-plan: out of memory");
    return SCN_ENOMEM;
  }
  const int rc = fm_replan(&a->plan, &in, o);
  if (rc != 0) {
    snprintf(err, SCN_ERR_LEN, "re-plan at tick %lld: %s", (long long)state_tick, fm_strerror(rc));
    free(o);
    return SCN_ESCHEMA;
  }
  /* an agent left without a slot, still in: its slot task stays, without docks */
  int keep_slot[FM_MAX_AGENTS];
  unsigned char started[FM_MAX_AGENTS] = {0};
  for (int i = 0; i < n; i++) {
    keep_slot[i] = !out[i] && o->slot_of_agent[i] < 0 ? a->slot_of_agent[i] : -1;
    started[i] = o->slot_of_agent[i] >= 0 && a->slot_of_agent[i] < 0;
    if (out[i]) a->released[i] = 1;
  }
  asm_replan_rec rec;
  memset(&rec, 0, sizeof rec);
  rec.revision = a->revision + 1;
  rec.state_tick = state_tick;
  rec.effect_tick = effect_tick;
  for (int i = 0; i < n; i++)
    if (out[i]) rec.out_id[rec.n_out++] = s->agents[i].id;
  for (int k = 0; k < o->n_filled; k++) {
    rec.filled_slot[k] = o->filled_slot[k];
    rec.filled_id[k] = s->agents[o->filled_agent[k]].id;
    rec.filled_dv_mps[k] = o->filled_dv_mps[k];
  }
  rec.n_filled = o->n_filled;
  rec.n_missing = o->n_missing;
  rec.n_edges = o->n_order;
  /* the plan in force */
  a->revision++;
  memcpy(a->slot_of_agent, o->slot_of_agent, sizeof a->slot_of_agent);
  memcpy(a->edge_on, o->edge_on, sizeof a->edge_on);
  a->root_slot = o->root_slot;
  a->n_missing = o->n_missing;
  memcpy(a->missing_slot, o->missing_slot, sizeof a->missing_slot);
  if (a->n_replans < ASM_MAX_REPLANS) a->replan[a->n_replans] = rec;
  a->n_replans++;
  /* the tasks anew: the others as they were, the role tasks of this plan */
  size_t w = 0;
  for (size_t k = 0; k < s->n_tasks; k++)
    if (s->tasks[k].kind != SCN_TASK_SLOT && s->tasks[k].kind != SCN_TASK_DOCK) s->tasks[w++] = s->tasks[k];
  s->n_tasks = w;
  size_t cap = w;
  int agent_of_slot[FM_MAX_SLOTS];
  for (int k = 0; k < FM_MAX_SLOTS; k++) agent_of_slot[k] = -1;
  for (int i = 0; i < n; i++)
    if (a->slot_of_agent[i] >= 0) agent_of_slot[a->slot_of_agent[i]] = i;
  const double t0_s = (double)effect_tick / (double)s->control_hz;
  const int bad = slot_tasks_at(s, &cap, a, a->root_slot, keep_slot, started, t0_s) ||
                  dock_tasks(s, &cap, a, agent_of_slot, o->order, o->n_order);
  free(o);
  if (bad) {
    snprintf(err, SCN_ERR_LEN, "re-plan: out of memory");
    return SCN_ENOMEM;
  }
  return SCN_OK;
}
