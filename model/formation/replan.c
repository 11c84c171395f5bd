/* replan.c — the formation re-planned around agents that are out (replan.h). */
#include "replan.h"

#include <math.h>
#include <string.h>

#include "orbit.h"

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

int fm_order_part(const fm_plan *plan, const unsigned char slot_on[], const unsigned char edge_on[],
                  int root, fm_step order[], int *n_order, int *n_tree) {
  if (plan == NULL || slot_on == NULL || edge_on == NULL || order == NULL) return FM_EINVAL;
  const int n = plan->n_slots, ne = plan->n_edges;
  if (n < 1 || n > FM_MAX_SLOTS || ne < 0 || ne > FM_MAX_EDGES) return FM_EINVAL;
  if (root < 0 || root >= n || !slot_on[root]) return FM_EINVAL;
  int disc[FM_MAX_SLOTS], queue[FM_MAX_SLOTS];
  unsigned char done[FM_MAX_EDGES];
  int wanted = 0, n_slots_on = 0;
  for (int e = 0; e < ne; e++) {
    const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
    if (a < 0 || a >= n || b < 0 || b >= n || a == b) return FM_EINVAL;
    if (edge_on[e] && (!slot_on[a] || !slot_on[b])) return FM_EINVAL;
    done[e] = !edge_on[e];
    wanted += edge_on[e] != 0;
  }
  for (int s = 0; s < n; s++) {
    disc[s] = -1;
    n_slots_on += slot_on[s] != 0;
  }
  int head = 0, tail = 0, k = 0, found = 1;
  disc[root] = 0;
  queue[tail++] = root;
  while (head < tail) {
    const int s = queue[head++];
    for (int e = 0; e < ne; e++) {
      if (!edge_on[e]) continue;
      const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
      const int o = a == s ? b : b == s ? a : -1;
      if (o < 0 || disc[o] >= 0) continue;
      disc[o] = found++;
      queue[tail++] = o;
      done[e] = 1;
      order[k++] = (fm_step){e, s, o};
    }
  }
  if (found != n_slots_on) return FM_EINVAL; /* the part is not connected */
  const int nt = k;
  while (k < wanted) { /* cycle-closing edges by the later discovery of their ends, then index */
    const int best = fm__closing_edge(plan, done, disc);
    done[best] = 1;
    order[k++] = (fm_step){best, plan->edge[best].a.slot, -1};
  }
  if (n_order != NULL) *n_order = k;
  if (n_tree != NULL) *n_tree = nt;
  return FM_OK;
}

/* The connected parts of slot_on over edge_on: comp[s] the part's label
 * (its lowest slot), -1 off. */
static void components(const fm_plan *plan, const unsigned char slot_on[], const unsigned char edge_on[],
                       int comp[]) {
  const int n = plan->n_slots;
  for (int s = 0; s < n; s++) comp[s] = -1;
  int queue[FM_MAX_SLOTS];
  for (int s0 = 0; s0 < n; s0++) {
    if (!slot_on[s0] || comp[s0] >= 0) continue;
    int head = 0, tail = 0;
    comp[s0] = s0;
    queue[tail++] = s0;
    while (head < tail) {
      const int s = queue[head++];
      for (int e = 0; e < plan->n_edges; e++) {
        if (!edge_on[e]) continue;
        const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
        const int o = a == s ? b : b == s ? a : -1;
        if (o < 0 || comp[o] >= 0) continue;
        comp[o] = s0;
        queue[tail++] = o;
      }
    }
  }
}

int fm_replan(const fm_plan *plan, const fm_replan_in *in, fm_replan_out *out) {
  if (plan == NULL || in == NULL || out == NULL || in->slot_of_agent == NULL || in->out == NULL ||
      in->ehs_ports == NULL || in->r_L == NULL || in->v_L == NULL)
    return FM_EINVAL;
  const int n = in->n_agents, ns = plan->n_slots, ne = plan->n_edges;
  if (n < 1 || n > FM_MAX_AGENTS || ns < 1 || ns > FM_MAX_SLOTS || ne < 0 || ne > FM_MAX_EDGES)
    return FM_EINVAL;
  if (!isfinite(in->T_s) || !(in->T_s > 0.0) || !isfinite(in->n_radps) || !(in->n_radps >= 0.0))
    return FM_ENONFINITE;
  memset(out, 0, sizeof *out);
  int agent_of_slot[FM_MAX_SLOTS];
  for (int s = 0; s < ns; s++) agent_of_slot[s] = -1;
  for (int i = 0; i < n; i++) {
    const int s = in->slot_of_agent[i];
    if (s < -1 || s >= ns || (s >= 0 && agent_of_slot[s] >= 0)) return FM_EINVAL;
    if (in->ehs_ports[i] < 0 || in->ehs_ports[i] > FM_PORTS) return FM_EINVAL;
    if (!finite3(in->r_L[i]) || !finite3(in->v_L[i])) return FM_ENONFINITE;
    if (s >= 0) agent_of_slot[s] = i;
    out->slot_of_agent[i] = s;
  }
  unsigned char *slot_on = out->slot_on, *edge_on = out->edge_on;
  for (int s = 0; s < ns; s++) slot_on[s] = agent_of_slot[s] >= 0;
  for (int e = 0; e < ne; e++) edge_on[e] = in->edge_on == NULL || in->edge_on[e];

  /* 1. out agents: passive mass where a planned latch is made, else the slot vacated */
  unsigned char passive[FM_MAX_SLOTS] = {0}, vacant[FM_MAX_SLOTS] = {0};
  for (int s = 0; s < ns; s++) {
    const int i = agent_of_slot[s];
    if (i < 0 || !in->out[i]) continue;
    int latched = 0;
    for (int e = 0; e < ne && in->edge_latched != NULL; e++)
      latched |= edge_on[e] && in->edge_latched[e] && (plan->edge[e].a.slot == s || plan->edge[e].b.slot == s);
    if (latched) {
      passive[s] = 1;
    } else {
      vacant[s] = 1;
      out->slot_of_agent[i] = -1;
      slot_on[s] = 0;
    }
  }
  /* 2. each vacated slot to the able spare of least delta-v */
  for (int s = 0; s < ns; s++) {
    if (!vacant[s]) continue;
    const fm_slot *sl = &plan->slot[s];
    const double xf[6] = {sl->r_L[0], sl->r_L[1], sl->r_L[2], 0.0, 0.0, 0.0};
    int best = -1;
    double best_dv = 0.0;
    for (int i = 0; i < n; i++) {
      if (in->out[i] || out->slot_of_agent[i] >= 0 || in->ehs_ports[i] < sl->ports_needed) continue;
      const double x0[6] = {in->r_L[i][0], in->r_L[i][1], in->r_L[i][2],
                            in->v_L[i][0], in->v_L[i][1], in->v_L[i][2]};
      orbit_cw_transfer tr;
      if (orbit_cw_transfer2(in->n_radps, in->T_s, x0, xf, &tr) != ORBIT_OK) return FM_ETRANSFER;
      if (best < 0 || tr.dv_total_mps < best_dv) {
        best = i;
        best_dv = tr.dv_total_mps;
      }
    }
    if (best < 0) continue;
    out->slot_of_agent[best] = s;
    slot_on[s] = 1;
    out->filled_slot[out->n_filled] = s;
    out->filled_agent[out->n_filled] = best;
    out->filled_dv_mps[out->n_filled++] = best_dv;
  }
  /* 3. the edges still to be planned */
  for (int e = 0; e < ne; e++) {
    const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
    const int latched = in->edge_latched != NULL && in->edge_latched[e];
    if (!slot_on[a] || !slot_on[b] || (in->edge_failed != NULL && in->edge_failed[e]) ||
        ((passive[a] || passive[b]) && !latched))
      edge_on[e] = 0;
  }
  /* 4. the largest connected part */
  int comp[FM_MAX_SLOTS], size[FM_MAX_SLOTS] = {0}, edges[FM_MAX_SLOTS] = {0};
  components(plan, slot_on, edge_on, comp);
  for (int s = 0; s < ns; s++)
    if (comp[s] >= 0) size[comp[s]]++;
  for (int e = 0; e < ne; e++)
    if (edge_on[e]) edges[comp[plan->edge[e].a.slot]]++;
  int keep = -1; /* labels are lowest slots, scanned upward: ties go to the lowest */
  for (int s = 0; s < ns; s++)
    if (size[s] > 0 && (keep < 0 || size[s] > size[keep] || (size[s] == size[keep] && edges[s] > edges[keep])))
      keep = s;
  for (int s = 0; s < ns; s++)
    if (slot_on[s] && comp[s] != keep) {
      slot_on[s] = 0;
      if (agent_of_slot[s] >= 0 && out->slot_of_agent[agent_of_slot[s]] == s) out->slot_of_agent[agent_of_slot[s]] = -1;
      for (int i = 0; i < n; i++) /* a spare placed there in 2 */
        if (out->slot_of_agent[i] == s) out->slot_of_agent[i] = -1;
    }
  for (int e = 0; e < ne; e++)
    if (edge_on[e] && !slot_on[plan->edge[e].a.slot]) edge_on[e] = 0;
  /* a spare whose slot was dropped in 4 is not a fill */
  int nf = 0;
  for (int k = 0; k < out->n_filled; k++)
    if (slot_on[out->filled_slot[k]]) {
      out->filled_slot[nf] = out->filled_slot[k];
      out->filled_agent[nf] = out->filled_agent[k];
      out->filled_dv_mps[nf++] = out->filled_dv_mps[k];
    }
  out->n_filled = nf;
  for (int s = 0; s < ns; s++)
    if (!slot_on[s]) out->missing_slot[out->n_missing++] = s;
  for (int e = 0; e < ne; e++) out->n_edges_off += !edge_on[e];
  /* 5. the docking order */
  int root = in->root_slot >= 0 ? in->root_slot : (ne > 0 ? plan->order[0].anchor_slot : 0);
  if (root < 0 || root >= ns || !slot_on[root]) {
    root = -1;
    for (int s = 0; s < ns && root < 0; s++)
      if (slot_on[s]) root = s;
  }
  out->root_slot = root;
  if (root < 0) return FM_OK; /* nothing left */
  return fm_order_part(plan, slot_on, edge_on, root, out->order, &out->n_order, &out->n_tree);
}

/* As fm_complete's: on the planned ports or on the other port of the same
 * face at either end (port failover). */
static int same_face(int p, int q) { return (p < 2) == (q < 2); }
static int latch_is(const fm_latch *l, int ia, int pa, int ib, int pb) {
  return (l->agent_a == ia && same_face(l->port_a, pa) && l->agent_b == ib && same_face(l->port_b, pb)) ||
         (l->agent_a == ib && same_face(l->port_a, pb) && l->agent_b == ia && same_face(l->port_b, pa));
}

int fm_complete_part(const fm_plan *plan, const unsigned char edge_on[], int n_agents,
                     const int slot_of_agent[], const fm_latch latches[], int n_latches,
                     const double r_L[][3], double tol_m, fm_status *out) {
  if (plan == NULL || edge_on == NULL || slot_of_agent == NULL || r_L == NULL || n_latches < 0 ||
      (n_latches > 0 && latches == NULL) || n_agents < 1 || n_agents > FM_MAX_AGENTS)
    return FM_EINVAL;
  if (plan->n_slots < 1 || plan->n_slots > FM_MAX_SLOTS || plan->n_edges > FM_MAX_EDGES) return FM_EINVAL;
  if (!isfinite(tol_m) || !(tol_m > 0.0)) return FM_EINVAL;
  int agent_of_slot[FM_MAX_SLOTS];
  for (int s = 0; s < plan->n_slots; s++) agent_of_slot[s] = -1;
  for (int i = 0; i < n_agents; i++) {
    const int s = slot_of_agent[i];
    if (s < -1 || s >= plan->n_slots || (s >= 0 && agent_of_slot[s] >= 0)) return FM_EINVAL;
    if (s >= 0) agent_of_slot[s] = i;
  }
  fm_status st = {0, 0, 0, 0, 0.0, -1};
  for (int e = 0; e < plan->n_edges; e++) {
    if (!edge_on[e]) continue;
    const fm_edge *ed = &plan->edge[e];
    const int ia = agent_of_slot[ed->a.slot], ib = agent_of_slot[ed->b.slot];
    if (ia < 0 || ib < 0) return FM_EINVAL; /* a planned edge at a slot nobody holds */
    if (!finite3(r_L[ia]) || !finite3(r_L[ib])) return FM_ENONFINITE;
    st.edges++;
    int latched = 0;
    for (int k = 0; k < n_latches && !latched; k++) latched = latch_is(&latches[k], ia, ed->a.port, ib, ed->b.port);
    st.edges_latched += latched;
    double d2 = 0.0;
    for (int c = 0; c < 3; c++) d2 += (r_L[ia][c] - r_L[ib][c]) * (r_L[ia][c] - r_L[ib][c]);
    const double err = fabs(sqrt(d2) - plan->params.spacing_m);
    st.edges_in_tol += err <= tol_m;
    if (st.worst_edge < 0 || err > st.max_edge_error_m) {
      st.max_edge_error_m = err;
      st.worst_edge = e;
    }
  }
  st.complete = st.edges_latched == st.edges && st.edges_in_tol == st.edges;
  if (out != NULL) *out = st;
  return st.complete;
}
