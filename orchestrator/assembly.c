/* assembly.c — formation -> plan -> tasks, and completion (assembly.h). */
#include "assembly.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "orbit.h"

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
  int ports[FM_MAX_SLOTS];
  const int n = (int)s->n_agents;
  for (int i = 0; i < n && i < FM_MAX_SLOTS; i++) ports[i] = s->agents[i].ehs_ports;
  char msg[SCN_ERR_LEN - 64];
  if (n > FM_MAX_SLOTS || fm_validate(&p, &v, n, ports, msg, sizeof msg) != 0) {
    if (n > FM_MAX_SLOTS) snprintf(msg, sizeof msg, "formation: more than %d agents", FM_MAX_SLOTS);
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
  for (int i = 0; i < n; i++) {
    memcpy(r[i], s->agents[i].pose, sizeof r[i]);
    memcpy(vel[i], s->agents[i].velocity, sizeof vel[i]);
  }
  orbit_params op;
  orbit_default_params(&op);
  if (s->orbit == SCN_ORBIT_CW) orbit_params_init(&op, ORBIT_CW, s->altitude_km);
  const int ra = fm_assign(&out->plan, n, ports, (const double(*)[3])r, (const double(*)[3])vel,
                           s->formation.transit_s, op.n_radps, ws, out->slot_of_agent,
                           &out->dv_planned_mps);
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
  for (int i = 0; i < n; i++) agent_of_slot[out->slot_of_agent[i]] = i;
  size_t cap = s->n_tasks;
  /* thruster-only: the same slots drawn in to contact_m spacing */
  const double scale = f->thruster_only ? f->contact_m / f->spacing_m : 1.0;
  const int root = out->plan.n_edges > 0 ? out->plan.order[0].anchor_slot : -1;
  for (int i = 0; i < n; i++) { /* the slot: transit, approach, station (docs/guidance.md) */
    const fm_slot *sl = &out->plan.slot[out->slot_of_agent[i]];
    scn_task *t = add_task(s, &cap);
    if (!t) goto nomem;
    t->t_s = 0.0;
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
    t->slot.root = !f->thruster_only && out->slot_of_agent[i] == root;
    t->slot.keep = !f->thruster_only && f->keep;
    t->slot.undock_t_s = -1.0;
  }
  if (!f->thruster_only)
    for (int j = 0; j < out->plan.n_edges; j++)
      if (edge_tasks(s, &cap, out, agent_of_slot, &out->plan.order[j])) goto nomem;
  s->formation.planned = true;
  return SCN_OK;
nomem:
  snprintf(err, SCN_ERR_LEN, "%s:%u: formation: out of memory", origin, line);
  return SCN_ENOMEM;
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
      if (ai >= s->n_agents) continue;
      const fm_slot *sl = &a->plan.slot[a->slot_of_agent[ai]];
      double d2 = 0.0;
      for (int k = 0; k < 3; k++) {
        const double e = r->truth[j].r_LVLH[k] - (f->centre[k] + scale * (sl->r_L[k] - f->centre[k]));
        d2 += e * e;
      }
      worst = fmax(worst, sqrt(d2));
      seen++;
    }
    const int c = seen == s->n_agents && worst <= tol;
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
  out->edges = a->plan.n_edges;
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
    const int c = fm_complete(&a->plan, n, a->slot_of_agent, lt, nl, (const double(*)[3])pos,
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
