/* effect.c — coils, magnets, captures, latches and collisions (effect.h). */
#include "effect.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wdigest.h"

const char *eff_strerror(int err) {
  switch (err) {
#define EFF_STR_(name, val, str) \
  case name:                     \
    return str;
    EFF_ERRNO_MAP(EFF_STR_)
#undef EFF_STR_
  }
  return err == 0 ? "ok" : "unknown effect error";
}

int eff_init(eff *s, const eff_params *p) {
  if (s == NULL || p == NULL || (p->n > 0 && p->agent == NULL)) return EFF_EINVAL;
  memset(s, 0, sizeof *s);
  int n = 0;
  for (size_t i = 0; i < p->n; i++) n += p->agent[i].n_ehs;
  /* every pair of foreign tips may be within the cutoff when the swarm is
   * packed (a thruster-only ring at contact: 276 pairs of 24 tips); up to
   * 256 tips all pairs, beyond that 64 per tip (the grid reports ENOSPC) */
  const int cap = n > 0 ? n : 1, max_pairs = cap <= 256 ? cap * (cap - 1) / 2 + 1 : 64 * cap;
  s->agent = calloc(p->n > 0 ? p->n : 1, sizeof *s->agent);
  s->tips = calloc((size_t)cap, sizeof *s->tips);
  s->tip_agent = calloc((size_t)cap, sizeof *s->tip_agent);
  s->tip_port = calloc((size_t)cap, sizeof *s->tip_port);
  s->tip_wr = calloc((size_t)cap, sizeof *s->tip_wr);
  s->max_touching = 64 + 16 * p->n;
  s->touching = calloc(s->max_touching, sizeof *s->touching);
  s->touching_next = calloc(s->max_touching, sizeof *s->touching_next);
  const size_t bytes = mag_grid_bytes(cap, max_pairs);
  s->grid_mem = bytes > 0 ? malloc(bytes) : NULL;
  if (!s->agent || !s->tips || !s->tip_agent || !s->tip_port || !s->tip_wr || !s->touching ||
      !s->touching_next || !s->grid_mem) {
    free(s->grid_mem); /* the grid was not set up: eff_fini must not finish it */
    s->grid_mem = NULL;
    eff_fini(s);
    snprintf(s->why, sizeof s->why, "end effectors: out of memory");
    return EFF_ENOMEM;
  }
  int r = mag_grid_init(&s->grid, s->grid_mem, bytes, cap, max_pairs, &p->mp);
  if (r < 0) {
    free(s->grid_mem); /* the grid was not set up: eff_fini must not finish it */
    s->grid_mem = NULL;
    eff_fini(s);
    snprintf(s->why, sizeof s->why, "magnets: %s", mag_strerror(r));
    return EFF_EMAGNET;
  }
  s->n = p->n;
  s->n_tips = n;
  int k = 0;
  for (size_t i = 0; i < p->n; i++) {
    eff_agent *a = &s->agent[i];
    a->id = p->agent[i].id;
    a->n_ehs = p->agent[i].n_ehs;
    for (int q = 0; q < VEH_MAX_EHS_PORTS; q++) {
      mag_coil_init(&a->port[q].coil, &p->cp, 0);
      a->port[q].latch_id = -1;
      a->port[q].latch_peer_port = -1;
      a->port[q].mag_scale = 1.0;
      a->port[q].inhibit_peer_port = -1;
    }
    for (int q = 0; q < a->n_ehs; q++, k++) {
      s->tip_agent[k] = i;
      s->tip_port[k] = q;
      s->tips[k].owner = a->id;
    }
  }
  return 0;
}

void eff_fini(eff *s) {
  if (s == NULL) return;
  if (s->grid_mem) mag_grid_fini(&s->grid);
  if (s->agent)
    for (size_t i = 0; i < s->n; i++)
      for (int q = 0; q < VEH_MAX_EHS_PORTS; q++) mag_coil_fini(&s->agent[i].port[q].coil);
  free(s->agent);
  free(s->tips);
  free(s->tip_agent);
  free(s->tip_port);
  free(s->tip_wr);
  free(s->touching);
  free(s->touching_next);
  free(s->grid_mem);
  memset(s, 0, sizeof *s);
}

static size_t agent_index(const eff *s, int32_t id) {
  for (size_t i = 0; i < s->n; i++)
    if (s->agent[i].id == id) return i;
  return s->n;
}

void eff_tip_now(const eff *s, const eff_params *p, const phys_world *phys, int k, dock_tip *d,
                 int with_v) {
  const eff_agent *a = &s->agent[s->tip_agent[k]];
  const int q = s->tip_port[k];
  phys_ehs_state es;
  if (with_v)
    phys_get_ehs_state(phys, s->tip_agent[k], q, &es);
  else
    phys_get_ehs_pose(phys, s->tip_agent[k], q, &es);
  int pol = 1;
  mag_port_polarity(q, &pol);
  d->agent = a->id;
  d->port = q;
  memcpy(d->p_W, es.tip_W, sizeof d->p_W);
  memcpy(d->u_W, es.tip_axis_W, sizeof d->u_W);
  d->depth_m = EFF_MAG_DEPTH_M;
  memcpy(d->v_W, es.tip_v_W, sizeof d->v_W);
  d->m_Am2 = mag_coil_moment(&p->cp, pol, a->port[q].coil.i_A);
  if (a->port[q].mag_fault == EFF_MAG_DEAD || a->port[q].mag_fault == EFF_MAG_WEAK)
    d->m_Am2 *= a->port[q].mag_scale;
  d->m_perm_Am2 = p->cp.m_perm_Am2;
}

int eff_tip_index(const eff *s, size_t i, int k) {
  for (int j = 0; j < s->n_tips; j++)
    if (s->tip_agent[j] == i && s->tip_port[j] == k) return j;
  return -1;
}

int eff_magnets(eff *s, const eff_params *p, phys_world *phys,
                const double (*coil_A)[VEH_MAX_EHS_PORTS], int64_t t_end_ns) {
  for (size_t i = 0; i < s->n; i++) {
    eff_agent *a = &s->agent[i];
    for (int q = 0; q < a->n_ehs; q++) {
      const mag_coil_cmd cmd = {1, a->port[q].mag_fault == EFF_MAG_STUCK_ON ? p->cp.i_max_A : coil_A[i][q]};
      int r = mag_coil_step(&a->port[q].coil, &p->cp, &cmd, t_end_ns, &a->port[q].coil_out);
      if (r < 0) {
        snprintf(s->why, sizeof s->why, "agent %d port %d coil: %s", a->id, q, mag_strerror(r));
        return EFF_ECOIL;
      }
    }
  }
  s->t_ns = t_end_ns;
  if (s->n_tips == 0) return 0;
  for (int k = 0; k < s->n_tips; k++) {
    dock_tip d;
    eff_tip_now(s, p, phys, k, &d, 0);
    mag_tip *t = &s->tips[k];
    for (int i = 0; i < 3; i++) t->p_W[i] = d.p_W[i] - d.depth_m * d.u_W[i]; /* magnet centre */
    memcpy(t->u_W, d.u_W, sizeof t->u_W);
    t->m_Am2 = d.m_Am2;
  }
  int r = mag_step(&s->grid, &p->mp, s->tips, s->n_tips, s->tip_wr);
  if (r < 0) {
    snprintf(s->why, sizeof s->why, "magnets: %s (tip %d)", mag_strerror(r), s->grid.err_tip);
    return EFF_EMAGNET;
  }
  for (int k = 0; k < s->n_tips; k++) {
    eff_agent *a = &s->agent[s->tip_agent[k]];
    const mag_wrench *wr = &s->tip_wr[k];
    memcpy(a->port[s->tip_port[k]].mag_F_W, wr->f_W, sizeof wr->f_W);
    /* most tips have no foreign tip within the cutoff: an exact zero adds
     * nothing (and costs a walk down the boom) */
    if (wr->f_W[0] == 0.0 && wr->f_W[1] == 0.0 && wr->f_W[2] == 0.0 && wr->tau_W[0] == 0.0 &&
        wr->tau_W[1] == 0.0 && wr->tau_W[2] == 0.0)
      continue;
    r = phys_add_tip_wrench(phys, s->tip_agent[k], s->tip_port[k], wr->f_W, wr->tau_W);
    if (r < 0) {
      snprintf(s->why, sizeof s->why, "agent %d port %d magnet wrench: %s", a->id, s->tip_port[k],
               phys_strerror(r));
      return EFF_EPHYS;
    }
  }
  return 0;
}

/* The magnetic force of a on b [N, world] where they are now (the step's
 * wrenches were computed before it). */
static void pair_force(const eff_params *p, const dock_tip *a, const dock_tip *b, double F_b[3]) {
  mag_tip ma, mb;
  ma.owner = a->agent;
  mb.owner = b->agent;
  for (int i = 0; i < 3; i++) {
    ma.p_W[i] = a->p_W[i] - a->depth_m * a->u_W[i];
    mb.p_W[i] = b->p_W[i] - b->depth_m * b->u_W[i];
  }
  memcpy(ma.u_W, a->u_W, sizeof ma.u_W);
  memcpy(mb.u_W, b->u_W, sizeof mb.u_W);
  ma.m_Am2 = a->m_Am2;
  mb.m_Am2 = b->m_Am2;
  double ta[3], tb[3];
  if (mag_pair_wrench(&p->mp, &ma, &mb, F_b, ta, tb) < 0) F_b[0] = F_b[1] = F_b[2] = 0.0;
}

static void clear_latch(eff_agent *a, int q) {
  a->port[q].latch_id = -1;
  a->port[q].latch_peer = 0;
  a->port[q].latch_peer_port = -1;
  a->latched &= ~(1u << q);
}

static void drop_latch(eff *s, phys_world *phys, size_t i, int q) {
  eff_agent *a = &s->agent[i];
  const size_t j = agent_index(s, a->port[q].latch_peer);
  const int pq = a->port[q].latch_peer_port;
  phys_unlatch(phys, a->port[q].latch_id);
  clear_latch(a, q);
  if (j < s->n && pq >= 0) clear_latch(&s->agent[j], pq);
}

/* Latches in force: their loads, and those that broke away or were
 * released. */
static void check_latches(eff *s, const eff_params *p, phys_world *phys, const wev_sink *out) {
  for (size_t a = 0; a < s->n; a++) {
    eff_agent *sa = &s->agent[a];
    for (int pa = 0; pa < sa->n_ehs; pa++) {
      if (sa->port[pa].latch_id < 0) continue;
      const size_t b = agent_index(s, sa->port[pa].latch_peer);
      eff_agent *sb = &s->agent[b];
      const int pb = sa->port[pa].latch_peer_port;
      if (b < a) continue; /* each latch once, from its lower agent */
      eff_port *xa = &sa->port[pa], *xb = &sb->port[pb];
      double F = 0.0, M = 0.0;
      phys_latch_load(phys, xa->latch_id, &F, &M);
      xa->latch_load_N = xb->latch_load_N = F;
      xa->latch_impulse_Ns += F / p->physics_hz;
      xb->latch_impulse_Ns += F / p->physics_hz;
      xa->latch_max_N = fmax(xa->latch_max_N, F);
      xb->latch_max_N = fmax(xb->latch_max_N, F);
      dock_tip ta, tb;
      eff_tip_now(s, p, phys, eff_tip_index(s, a, pa), &ta, 0);
      eff_tip_now(s, p, phys, eff_tip_index(s, b, pb), &tb, 0);
      if (dock_breakaway(&p->dp, F, 1.0 / p->physics_hz, &xa->latch_slip_s)) {
        drop_latch(s, phys, a, pa);
        wev_emit_pair(out, WEV_BREAKAWAY, sa->id, pa, sb->id, pb,
                      "load %.3g N at the %.3g N holding limit (moment %.3g N m)", F, p->dp.hold_N, M);
      } else if (dock_released(&p->dp, &ta, &tb)) {
        const int faulted = xa->mag_fault != EFF_MAG_OK || xb->mag_fault != EFF_MAG_OK;
        drop_latch(s, phys, a, pa);
        wev_emit_pair(out, WEV_UNLATCH, sa->id, pa, sb->id, pb, "magnet %s (moments %.3g, %.3g A m^2)",
                      faulted ? "fault" : "cancelled", ta.m_Am2, tb.m_Am2);
      }
    }
  }
}

/* Captures: tip pairs within the magnets' cutoff (the grid's last build)
 * that meet every tolerance are latched. */
static int check_captures(eff *s, const eff_params *p, phys_world *phys, const wev_sink *out) {
  const mag_pair *pairs = s->grid.pairs;
  for (int j = 0; j < s->grid.n_pairs; j++) {
    const int ka = pairs[j].i, kb = pairs[j].j;
    const size_t a = s->tip_agent[ka], b = s->tip_agent[kb];
    const int pa = s->tip_port[ka], pb = s->tip_port[kb];
    eff_agent *sa = &s->agent[a], *sb = &s->agent[b];
    if (sa->port[pa].latch_id >= 0 || sb->port[pb].latch_id >= 0) continue;
    const eff_port *ia = &sa->port[pa], *ib = &sb->port[pb];
    if ((ia->inhibit_peer == sb->id && ia->inhibit_peer_port == pb && s->t_ns < ia->inhibit_until_ns) ||
        (ib->inhibit_peer == sa->id && ib->inhibit_peer_port == pa && s->t_ns < ib->inhibit_until_ns))
      continue; /* a release fault's inhibit */
    dock_tip ta, tb;
    eff_tip_now(s, p, phys, ka, &ta, 0);
    eff_tip_now(s, p, phys, kb, &tb, 0);
    if (!dock_in_range(&p->dp, &ta, &tb)) continue; /* dock_capture's first test */
    eff_tip_now(s, p, phys, ka, &ta, 1);
    eff_tip_now(s, p, phys, kb, &tb, 1);
    dock_check c;
    double F_b[3];
    pair_force(p, &ta, &tb, F_b);
    if (!dock_capture(&p->dp, &ta, &tb, F_b, &c)) continue;
    unsigned fa = 0, fb = 0; /* the latching ports may not be frozen */
    phys_frozen_ports(phys, a, &fa);
    phys_frozen_ports(phys, b, &fb);
    if ((fa >> pa) & 1u) phys_freeze_ports(phys, a, fa & ~(1u << pa));
    if ((fb >> pb) & 1u) phys_freeze_ports(phys, b, fb & ~(1u << pb));
    const int id = phys_latch(phys, a, pa, b, pb, p->dp.hold_N);
    if (id < 0) {
      snprintf(s->why, sizeof s->why, "latch of agent %d port %d with agent %d port %d: %s", sa->id,
               pa, sb->id, pb, phys_strerror(id));
      return EFF_EPHYS;
    }
    sa->port[pa].latch_id = sb->port[pb].latch_id = id;
    sa->port[pa].latch_peer = sb->id;
    sb->port[pb].latch_peer = sa->id;
    sa->port[pa].latch_peer_port = pb;
    sb->port[pb].latch_peer_port = pa;
    sa->port[pa].latch_slip_s = 0.0;
    sa->latched |= 1u << pa;
    sb->latched |= 1u << pb;
    wev_emit_pair(out, WEV_CAPTURE, sa->id, pa, sb->id, pb,
                  "distance %.4f m, misalignment %.2f deg, relative speed %.4f m/s", c.dist_m,
                  c.angle_rad * 180.0 / M_PI, c.speed_mps);
    wev_emit_pair(out, WEV_LATCH, sa->id, pa, sb->id, pb, "holding %.3g N", p->dp.hold_N);
  }
  return 0;
}

/* Contacts: a collision is any touch that is not the two tips of a latch
 * or of a capture in progress; one event when a pair of parts starts
 * touching. */
static void check_contacts(eff *s, const eff_params *p, phys_world *phys, const wev_sink *out) {
  const phys_contact *ct;
  size_t nc = 0;
  phys_contacts(phys, &ct, &nc);
  s->n_touching_next = 0;
  for (size_t j = 0; j < nc; j++) {
    const phys_contact *c = &ct[j];
    eff_agent *sa = &s->agent[c->body_a], *sb = &s->agent[c->body_b];
    if (c->tip_a && c->tip_b) {
      const eff_port *xa = &sa->port[c->port_a];
      if (xa->latch_id >= 0 && xa->latch_peer == sb->id && xa->latch_peer_port == c->port_b)
        continue;
      dock_tip ta, tb;
      const int ka = eff_tip_index(s, c->body_a, c->port_a), kb = eff_tip_index(s, c->body_b, c->port_b);
      eff_tip_now(s, p, phys, ka, &ta, 0);
      eff_tip_now(s, p, phys, kb, &tb, 0);
      double F_b[3];
      pair_force(p, &ta, &tb, F_b);
      if (dock_capture_contact(&p->dp, &ta, &tb, F_b)) continue;
    }
    const uint64_t key = ((uint64_t)c->body_a << 40) | ((uint64_t)(c->port_a + 1) << 32) |
                         ((uint64_t)c->body_b << 8) | (uint64_t)(c->port_b + 1);
    int seen = 0, dup = 0;
    for (size_t q = 0; q < s->n_touching; q++) seen |= s->touching[q] == key;
    for (size_t q = 0; q < s->n_touching_next; q++) dup |= s->touching_next[q] == key;
    if (dup) continue; /* another part of the same two (box, head) */
    if (s->n_touching_next < s->max_touching) s->touching_next[s->n_touching_next++] = key;
    if (seen) continue;
    sa->collisions++;
    sb->collisions++;
    wev_emit_pair(out, WEV_COLLISION, sa->id, c->port_a, sb->id, c->port_b,
                  "%s%s against %s%s at (%.3f, %.3f, %.3f) m, depth %.4f m",
                  c->port_a < 0 ? "bus" : "EHS", c->tip_a ? " end effector" : "",
                  c->port_b < 0 ? "bus" : "EHS", c->tip_b ? " end effector" : "", c->p_W[0],
                  c->p_W[1], c->p_W[2], c->depth_m);
  }
  uint64_t *t = s->touching;
  s->touching = s->touching_next;
  s->touching_next = t;
  s->n_touching = s->n_touching_next;
}

int eff_after_step(eff *s, const eff_params *p, phys_world *phys, const wev_sink *out) {
  check_latches(s, p, phys, out);
  const int r = check_captures(s, p, phys, out);
  if (r < 0) return r;
  check_contacts(s, p, phys, out);
  return 0;
}

int eff_set_magnet_fault(eff *s, const eff_params *p, size_t i, int k, int mode, double factor) {
  if (s == NULL || p == NULL || i >= s->n || k < 0 || k >= s->agent[i].n_ehs || mode < EFF_MAG_OK ||
      mode > EFF_MAG_STUCK_ON || (mode == EFF_MAG_WEAK && !(factor >= 0.0 && factor <= 1.0)))
    return EFF_EINVAL;
  eff_port *x = &s->agent[i].port[k];
  x->mag_fault = mode;
  x->mag_scale = mode == EFF_MAG_DEAD ? 0.0 : mode == EFF_MAG_WEAK ? factor : 1.0;
  return 0;
}

int eff_release(eff *s, phys_world *phys, size_t i, int k, int64_t t_ns, double inhibit_s,
                const wev_sink *out, int *opened) {
  if (opened) *opened = 0;
  if (s == NULL || phys == NULL || i >= s->n || k < 0 || k >= s->agent[i].n_ehs ||
      !(inhibit_s >= 0.0 && inhibit_s < 1e9))
    return EFF_EINVAL;
  eff_agent *a = &s->agent[i];
  eff_port *x = &a->port[k];
  if (x->latch_id < 0) return 0; /* nothing to open */
  const int32_t peer = x->latch_peer;
  const int pq = x->latch_peer_port;
  const size_t j = agent_index(s, peer);
  drop_latch(s, phys, i, k);
  const int64_t until = t_ns + (int64_t)llround(inhibit_s * 1e9);
  x->inhibit_peer = peer;
  x->inhibit_peer_port = pq;
  x->inhibit_until_ns = until;
  if (j < s->n && pq >= 0) {
    eff_port *y = &s->agent[j].port[pq];
    y->inhibit_peer = a->id;
    y->inhibit_peer_port = k;
    y->inhibit_until_ns = until;
  }
  if (opened) *opened = 1;
  wev_emit_pair(out, WEV_UNLATCH, a->id, k, peer, pq,
                "release fault: latch opened, no capture of the two for %.3g s", inhibit_s);
  return 0;
}

void eff_tick_reset(eff *s) {
  for (size_t i = 0; i < s->n; i++)
    for (int q = 0; q < VEH_MAX_EHS_PORTS; q++) s->agent[i].port[q].latch_impulse_Ns = 0.0;
}

uint64_t eff_digest(const eff *s, uint64_t h) {
  for (size_t i = 0; i < s->n; i++) {
    const eff_agent *a = &s->agent[i];
    for (int q = 0; q < a->n_ehs; q++) {
      const eff_port *x = &a->port[q];
      h = wdigest_double(h, x->coil.i_A);
      h = wdigest_i64(h, x->coil.t_ns);
      h = wdigest_i64(h, x->latch_id >= 0);
      h = wdigest_i64(h, x->latch_peer);
      h = wdigest_i64(h, x->latch_peer_port);
      h = wdigest_double(h, x->latch_slip_s);
      /* faults and inhibits in force only: a run without faults hashes none */
      if (x->mag_fault != EFF_MAG_OK) {
        h = wdigest_i64(h, 1000 + q);
        h = wdigest_i64(h, x->mag_fault);
        h = wdigest_double(h, x->mag_scale);
      }
      if (x->inhibit_peer != 0 && s->t_ns < x->inhibit_until_ns) {
        h = wdigest_i64(h, 2000 + q);
        h = wdigest_i64(h, x->inhibit_peer);
        h = wdigest_i64(h, x->inhibit_peer_port);
        h = wdigest_i64(h, x->inhibit_until_ns);
      }
    }
    h = wdigest_i64(h, a->latched);
    h = wdigest_i64(h, a->collisions);
  }
  h = wdigest_i64(h, (int64_t)s->n_touching);
  for (size_t q = 0; q < s->n_touching; q++) h = wdigest_i64(h, (int64_t)s->touching[q]);
  return h;
}
