/* test_replan.c — the formation re-planner (replan.h).
 *
 * Truth models: the free-space two-impulse delta-v from rest in closed form
 * (|dr|/T + |dr|/T), the spare picked by hand from that; the connected
 * parts of the formation graph without the missing slot found here by
 * union-find (not the re-planner's breadth-first search); the docking
 * order checked as a tree grown from the root (every anchor already in,
 * every joiner new, the closing edges between slots already in).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "formation.h"
#include "replan.h"
#include "sd_test.h"

static fm_plan g_plan;

static const fm_plan *build(fm_kind kind, int rings) {
  fm_params p;
  fm_params_default(&p);
  p.kind = kind;
  p.rings = rings;
  p.spacing_m = 10.0;
  fm_vehicle v;
  fm_vehicle_default(&v);
  char err[256];
  SD_CHECK(fm_build(&p, &v, &g_plan, err, sizeof err) == 0);
  return &g_plan;
}

/* Agents 0..n_slots-1 on their slots (agent i at slot i, at rest), then
 * the spares at the given positions. */
typedef struct setup {
  int n;
  int slot_of_agent[FM_MAX_AGENTS], ports[FM_MAX_AGENTS];
  unsigned char out[FM_MAX_AGENTS];
  double r[FM_MAX_AGENTS][3], v[FM_MAX_AGENTS][3];
  fm_replan_in in;
} setup;

static void setup_make(setup *u, const fm_plan *plan, int n_spares, const double spare_r[][3]) {
  memset(u, 0, sizeof *u);
  u->n = plan->n_slots + n_spares;
  for (int i = 0; i < u->n; i++) {
    u->ports[i] = 4;
    if (i < plan->n_slots) {
      u->slot_of_agent[i] = i;
      memcpy(u->r[i], plan->slot[i].r_L, sizeof u->r[i]);
    } else {
      u->slot_of_agent[i] = -1;
      memcpy(u->r[i], spare_r[i - plan->n_slots], sizeof u->r[i]);
    }
  }
  u->in.n_agents = u->n;
  u->in.slot_of_agent = u->slot_of_agent;
  u->in.out = u->out;
  u->in.ehs_ports = u->ports;
  u->in.r_L = (const double(*)[3])u->r;
  u->in.v_L = (const double(*)[3])u->v;
  u->in.root_slot = -1;
  u->in.T_s = 500.0;
  u->in.n_radps = 0.0; /* free space: delta-v 2 |dr| / T from rest to rest */
}

/* The order is a docking tree grown from the root over exactly the planned
 * edges, tree edges first, then edges between slots already in. */
static void check_order(const fm_plan *plan, const fm_replan_out *o) {
  unsigned char in[FM_MAX_SLOTS] = {0}, used[FM_MAX_EDGES] = {0};
  int n_on = 0, e_on = 0;
  for (int s = 0; s < plan->n_slots; s++) n_on += o->slot_on[s];
  for (int e = 0; e < plan->n_edges; e++) e_on += o->edge_on[e];
  SD_CHECK(o->n_order == e_on);
  SD_CHECK(o->n_tree == n_on - 1);
  SD_CHECK(o->root_slot >= 0 && o->slot_on[o->root_slot]);
  in[o->root_slot] = 1;
  for (int k = 0; k < o->n_order; k++) {
    const fm_step *st = &o->order[k];
    SD_CHECK(o->edge_on[st->edge] && !used[st->edge]);
    used[st->edge] = 1;
    const int a = plan->edge[st->edge].a.slot, b = plan->edge[st->edge].b.slot;
    if (k < o->n_tree) {
      SD_CHECK(st->joiner_slot >= 0 && !in[st->joiner_slot] && in[st->anchor_slot]);
      SD_CHECK((st->anchor_slot == a && st->joiner_slot == b) || (st->anchor_slot == b && st->joiner_slot == a));
      in[st->joiner_slot] = 1;
    } else {
      SD_CHECK(st->joiner_slot == -1 && in[a] && in[b]);
    }
  }
  for (int s = 0; s < plan->n_slots; s++) SD_CHECK(in[s] == o->slot_on[s]);
}

/* ---- the spare ------------------------------------------------------- */

/* Slot 2 out, two spares: the nearer one (least delta-v, 2 |dr| / T in free
 * space) takes it and the ring is whole again; then the nearer one lacks
 * the ports the slot needs and the farther one takes it. */
static void spare_least_dv(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  const double *s2 = plan->slot[2].r_L;
  const double spares[2][3] = {{s2[0] + 30.0, s2[1], s2[2]}, {s2[0], s2[1] - 20.0, s2[2]}};
  setup u;
  setup_make(&u, plan, 2, spares);
  u.out[2] = 1;
  fm_replan_out o;
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.n_filled == 1 && o.filled_slot[0] == 2 && o.filled_agent[0] == 7);
  SD_CHECK_NEAR(o.filled_dv_mps[0], 2.0 * 20.0 / 500.0, 1e-9);
  SD_CHECK(o.slot_of_agent[7] == 2 && o.slot_of_agent[2] == -1 && o.slot_of_agent[6] == -1);
  SD_CHECK(o.n_missing == 0 && o.n_edges_off == 0);
  for (int s = 0; s < 6; s++) SD_CHECK(o.slot_on[s]);
  check_order(plan, &o);
  /* the same order as the plan's: the root and the edges are the same */
  SD_CHECK(o.root_slot == plan->order[0].anchor_slot);
  for (int k = 0; k < plan->n_edges; k++) SD_CHECK(o.order[k].edge == plan->order[k].edge);

  u.ports[7] = plan->slot[2].ports_needed - 1; /* the nearer spare lacks a port */
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.n_filled == 1 && o.filled_agent[0] == 6 && o.slot_of_agent[6] == 2);
  SD_CHECK_NEAR(o.filled_dv_mps[0], 2.0 * 30.0 / 500.0, 1e-9);

  u.out[6] = 1; /* a spare that is out is not able either: the slot is given up */
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.n_filled == 0 && o.n_missing == 1 && o.missing_slot[0] == 2);
}

/* Two slots out, one spare: the lower slot is filled first (slot order),
 * the other given up. */
static void spare_slot_order(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  const double spares[1][3] = {{plan->slot[4].r_L[0] + 1.0, plan->slot[4].r_L[1], 0.0}};
  setup u;
  setup_make(&u, plan, 1, spares);
  u.out[1] = u.out[4] = 1;
  fm_replan_out o;
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.n_filled == 1 && o.filled_slot[0] == 1 && o.slot_of_agent[6] == 1);
  SD_CHECK(o.n_missing == 1 && o.missing_slot[0] == 4);
  check_order(plan, &o);
}

/* ---- no spare: the largest connected part ---------------------------- */

static int uf_find(int *p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

/* The truth: the parts of the graph without slot k (union-find over the
 * edges that avoid k), the largest one's slot and edge counts. */
static void largest_without(const fm_plan *plan, int k, int *slots, int *edges, unsigned char member[]) {
  int par[FM_MAX_SLOTS], cnt[FM_MAX_SLOTS] = {0}, ecnt[FM_MAX_SLOTS] = {0};
  for (int s = 0; s < plan->n_slots; s++) par[s] = s;
  for (int e = 0; e < plan->n_edges; e++) {
    const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
    if (a == k || b == k) continue;
    par[uf_find(par, a)] = uf_find(par, b);
  }
  for (int s = 0; s < plan->n_slots; s++)
    if (s != k) cnt[uf_find(par, s)]++;
  for (int e = 0; e < plan->n_edges; e++) {
    const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
    if (a != k && b != k) ecnt[uf_find(par, a)]++;
  }
  int best = -1;
  for (int s = 0; s < plan->n_slots; s++)
    if (cnt[s] > 0 && (best < 0 || cnt[s] > cnt[best] || (cnt[s] == cnt[best] && ecnt[s] > ecnt[best]))) best = s;
  *slots = cnt[best];
  *edges = ecnt[best];
  for (int s = 0; s < plan->n_slots; s++) member[s] = s != k && uf_find(par, s) == best;
}

static void check_without_each(const fm_plan *plan) {
  for (int k = 0; k < plan->n_slots; k++) {
    setup u;
    setup_make(&u, plan, 0, NULL);
    u.out[k] = 1;
    fm_replan_out o;
    SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
    int slots, edges;
    unsigned char member[FM_MAX_SLOTS];
    largest_without(plan, k, &slots, &edges, member);
    int on = 0, eon = 0;
    for (int s = 0; s < plan->n_slots; s++) {
      on += o.slot_on[s];
      SD_CHECK(o.slot_on[s] == member[s]);
      SD_CHECK(o.slot_of_agent[s] == (member[s] ? s : -1));
    }
    for (int e = 0; e < plan->n_edges; e++) {
      eon += o.edge_on[e];
      if (o.edge_on[e]) SD_CHECK(plan->edge[e].a.slot != k && plan->edge[e].b.slot != k);
    }
    SD_CHECK(on == slots && eon == edges);
    SD_CHECK(o.n_missing == plan->n_slots - slots && o.n_filled == 0);
    SD_CHECK(o.n_edges_off == plan->n_edges - edges);
    check_order(plan, &o);
    /* the root in force stays unless it is the one missing */
    const int root = plan->order[0].anchor_slot;
    if (k != root) SD_CHECK(o.root_slot == root);
  }
}

/* The hexagon ring without any one slot: the open chain of five (5 slots,
 * 4 edges, no cycle to close). */
static void ring_chain_of_five(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  for (int k = 0; k < 6; k++) {
    setup u;
    setup_make(&u, plan, 0, NULL);
    u.out[k] = 1;
    fm_replan_out o;
    SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
    int on = 0, eon = 0;
    for (int s = 0; s < 6; s++) on += o.slot_on[s];
    for (int e = 0; e < 6; e++) eon += o.edge_on[e];
    SD_CHECK(on == 5 && eon == 4 && o.n_tree == 4 && o.n_order == 4);
    SD_CHECK(o.n_missing == 1 && o.missing_slot[0] == k && !o.slot_on[k]);
  }
  check_without_each(plan);
}

/* Two slots out of the ring, no spare: two chains left, the larger kept
 * (slots 1 and 3 out: {4, 5, 0} with 2 edges, not {2}); slots 1 and 4 out:
 * two chains of two, the tie to the one with the lowest slot ({5, 0}).
 * The agent left outside keeps no slot. */
static void ring_two_out_largest_part(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  static const struct {
    int a, b;
    unsigned char on[6];
  } cases[] = {{1, 3, {1, 0, 0, 0, 1, 1}}, {1, 4, {1, 0, 0, 0, 0, 1}}, {3, 1, {1, 0, 0, 0, 1, 1}}};
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    setup u;
    setup_make(&u, plan, 0, NULL);
    u.out[cases[c].a] = u.out[cases[c].b] = 1;
    fm_replan_out o;
    SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
    int on = 0;
    for (int s = 0; s < 6; s++) {
      SD_CHECK(o.slot_on[s] == cases[c].on[s]);
      SD_CHECK(o.slot_of_agent[s] == (cases[c].on[s] ? s : -1));
      on += o.slot_on[s];
    }
    SD_CHECK(o.n_missing == 6 - on && o.n_order == on - 1);
    check_order(plan, &o);
  }
}

/* honeycomb-24 (R = 2: 24 slots, 30 edges) without each slot in turn. */
static void honeycomb24_largest_part(void) {
  const fm_plan *plan = build(FM_HONEYCOMB, 2);
  SD_CHECK(plan->n_slots == 24 && plan->n_edges == 30);
  check_without_each(plan);
}

/* An edge that cannot be made (no one out): the ring opens into a chain of
 * six, the edge's two ends its ends. */
static void edge_failed_opens_ring(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  setup u;
  setup_make(&u, plan, 0, NULL);
  unsigned char failed[FM_MAX_EDGES] = {0};
  const int ef = plan->order[plan->n_edges - 1].edge; /* the closing edge */
  failed[ef] = 1;
  u.in.edge_failed = failed;
  fm_replan_out o;
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.n_missing == 0 && o.n_edges_off == 1 && !o.edge_on[ef] && o.n_order == 5 && o.n_tree == 5);
  check_order(plan, &o);
}

/* An out agent with a latch made stays, passive: its latched edge kept,
 * its other edge given up; no spare takes its slot. */
static void latched_out_is_passive(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  const double spares[1][3] = {{0.0, 0.0, 30.0}};
  setup u;
  setup_make(&u, plan, 1, spares);
  const int k = 3;
  int e_lat = -1, e_other = -1;
  for (int e = 0; e < 6; e++)
    if (plan->edge[e].a.slot == k || plan->edge[e].b.slot == k) {
      if (e_lat < 0) e_lat = e;
      else e_other = e;
    }
  unsigned char lat[FM_MAX_EDGES] = {0};
  lat[e_lat] = 1;
  u.in.edge_latched = lat;
  u.out[k] = 1;
  fm_replan_out o;
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  SD_CHECK(o.slot_on[k] && o.slot_of_agent[k] == k && o.slot_of_agent[6] == -1 && o.n_filled == 0);
  SD_CHECK(o.edge_on[e_lat] && !o.edge_on[e_other] && o.n_missing == 0 && o.n_edges_off == 1);
  check_order(plan, &o);
}

/* ---- determinism, errors --------------------------------------------- */

/* The same input twice gives the same plan byte for byte, and the input is
 * not written. */
static void deterministic(void) {
  const fm_plan *plan = build(FM_HONEYCOMB, 2);
  const double spares[3][3] = {{40.0, 3.0, 1.0}, {-35.0, 8.0, -2.0}, {5.0, 44.0, 0.5}};
  setup u;
  setup_make(&u, plan, 3, spares);
  u.out[5] = u.out[17] = u.out[25] = 1;
  u.in.n_radps = 1.10678e-3;
  for (int i = 0; i < u.n; i++) u.v[i][0] = 0.001 * i;
  setup copy = u;
  static fm_replan_out a, b;
  memset(&a, 0xA5, sizeof a);
  memset(&b, 0x5A, sizeof b);
  SD_CHECK(fm_replan(plan, &u.in, &a) == 0);
  SD_CHECK(fm_replan(plan, &u.in, &b) == 0);
  SD_CHECK(memcmp(&a, &b, sizeof a) == 0);
  SD_CHECK(memcmp(copy.slot_of_agent, u.slot_of_agent, sizeof u.slot_of_agent) == 0);
  SD_CHECK(memcmp(copy.r, u.r, sizeof u.r) == 0);
  SD_CHECK(a.n_filled == 2 && a.n_missing == 0); /* the out spare (25) fills nothing */
  check_order(plan, &a);
}

static void errors(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  setup u;
  setup_make(&u, plan, 0, NULL);
  fm_replan_out o;
  SD_CHECK(fm_replan(NULL, &u.in, &o) == FM_EINVAL);
  SD_CHECK(fm_replan(plan, NULL, &o) == FM_EINVAL);
  SD_CHECK(fm_replan(plan, &u.in, NULL) == FM_EINVAL);
  u.slot_of_agent[1] = 0; /* slot 0 held twice */
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_EINVAL);
  u.slot_of_agent[1] = 6; /* no such slot */
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_EINVAL);
  u.slot_of_agent[1] = 1;
  u.r[3][1] = NAN;
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_ENONFINITE);
  u.r[3][1] = 0.0;
  u.in.T_s = 0.0;
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_ENONFINITE);
  u.in.T_s = 500.0;
  u.ports[0] = 5;
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_EINVAL);
  u.ports[0] = 4;
  u.in.n_agents = FM_MAX_AGENTS + 1;
  SD_CHECK(fm_replan(plan, &u.in, &o) == FM_EINVAL);
}

/* Completion over the edges planned: the chain of five with its four
 * latches made is complete; the edge to the missing slot is not asked. */
static void complete_part(void) {
  const fm_plan *plan = build(FM_HEXAGON_RING, 1);
  setup u;
  setup_make(&u, plan, 0, NULL);
  u.out[0] = 1;
  fm_replan_out o;
  SD_CHECK(fm_replan(plan, &u.in, &o) == 0);
  fm_latch lt[6];
  int nl = 0;
  for (int e = 0; e < 6; e++)
    if (o.edge_on[e])
      lt[nl++] = (fm_latch){plan->edge[e].a.slot, plan->edge[e].a.port, plan->edge[e].b.slot, plan->edge[e].b.port};
  fm_status st;
  SD_CHECK(fm_complete_part(plan, o.edge_on, 6, o.slot_of_agent, lt, nl, (const double(*)[3])u.r, 0.05, &st) == 1);
  SD_CHECK(st.edges == 4 && st.edges_latched == 4);
  SD_CHECK(fm_complete_part(plan, o.edge_on, 6, o.slot_of_agent, lt, nl - 1, (const double(*)[3])u.r, 0.05, &st) == 0);
  SD_CHECK(st.edges_latched == 3);
  /* a latch on the other port of the planned face counts (port failover);
   * one on the other face does not */
  lt[0].port_a ^= 1;
  SD_CHECK(fm_complete_part(plan, o.edge_on, 6, o.slot_of_agent, lt, nl, (const double(*)[3])u.r, 0.05, &st) == 1);
  lt[0].port_a ^= 2;
  SD_CHECK(fm_complete_part(plan, o.edge_on, 6, o.slot_of_agent, lt, nl, (const double(*)[3])u.r, 0.05, &st) == 0);
}

SD_TEST_MAIN(SD_CASE(spare_least_dv), SD_CASE(spare_slot_order), SD_CASE(ring_chain_of_five), SD_CASE(ring_two_out_largest_part),
             SD_CASE(honeycomb24_largest_part), SD_CASE(edge_failed_opens_ring), SD_CASE(latched_out_is_passive),
             SD_CASE(deterministic), SD_CASE(errors), SD_CASE(complete_part))
