/* fsw_link.c — the partners' statuses (fsw.h): every Link's statuses into
 * a ring of the last FSW_STATUS_RING ticks per partner, and what navigation
 * and guidance take from them at a tick. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "orbit.h"
#include "fsw_priv.h"
#include "vehicle.h"

int fsw__partners_init(fsw_state *s, const fsw_params *p) {
  const scn_scenario *scn = p->scn;
  s->n_partners = scn->n_agents - 1;
  s->partners = calloc(s->n_partners ? s->n_partners : 1, sizeof *s->partners);
  s->nav_partners = calloc(s->n_partners ? s->n_partners : 1, sizeof *s->nav_partners);
  if (s->partners == NULL || s->nav_partners == NULL) return FSW_ENOMEM;
  size_t j = 0;
  for (size_t i = 0; i < scn->n_agents; i++) {
    const scn_agent *o = &scn->agents[i];
    if (o->id == s->id) continue;
    fsw_partner *pt = &s->partners[j++];
    pt->id = o->id;
    pt->n_ports = o->ehs_ports;
    double com[3], I[3][3];
    veh_mass_properties(&scn->vehicle, o->ehs_ports, &pt->mass_kg, com, I);
    pt->alive = 1;
    for (int k = 0; k < FSW_STATUS_RING; k++) pt->ring[k].tick = -1;
    pt->last.tick = -1;
    for (size_t t = 0; t < scn->n_tasks; t++)
      if (scn->tasks[t].kind == SCN_TASK_SLOT && scn->tasks[t].agent == o->id) {
        pt->has_slot = 1;
        memcpy(pt->slot_L, scn->tasks[t].slot.pose, sizeof pt->slot_L);
      }
  }
  s->link_tick = -1;
  return FSW_OK;
}

static fsw_partner *partner_of(fsw_state *s, int32_t id) {
  for (size_t i = 0; i < s->n_partners; i++)
    if (s->partners[i].id == id) return &s->partners[i];
  return NULL;
}

static void store_status(fsw_partner *pt, const fsw_peer_status *m) {
  if (m->tick < 0) return;
  fsw_status_rec *r = &pt->ring[m->tick % FSW_STATUS_RING];
  if (r->tick > m->tick) return; /* older than what the slot holds */
  r->tick = m->tick;
  r->t_ns = m->t_ns;
  /* a valid estimate: a covariance, or the truth (navigation: truth) */
  r->nav_ok = m->nav_truth || (m->P_diag[0] > 0.0 && m->P_diag[1] > 0.0 && m->P_diag[2] > 0.0);
  for (int i = 0; i < 3; i++) {
    r->r[i] = m->r_LVLH[i];
    r->v[i] = m->v_LVLH[i];
    r->P_r[i] = m->P_diag[i];
    r->P_v[i] = m->P_diag[3 + i];
    r->P_att[i] = m->P_diag[6 + i];
  }
  memcpy(r->q, m->q_LVLH_B, sizeof r->q);
  memcpy(r->tip, m->tip_LVLH, sizeof r->tip);
  memcpy(r->h_B, m->wheel_h_B, sizeof r->h_B);
  r->mode = m->mode;
  r->joined = m->joined;
  r->latched_mask = m->latched_mask;
  r->failed_port_mask = m->failed_port_mask;
  r->lost_edge_mask = m->lost_edge_mask;
  r->act_mask = m->actuator_fault_mask;
  if (r->tick > pt->last.tick) pt->last = *r;
}

/* The statuses into the partners' rings; a partner absent from the newest
 * Link is gone (lost, or its status was late) until it reappears. */
int fsw_take_link(fsw_state *s, const fsw_params *p, const fsw_link *link) {
  if (s == NULL || p == NULL || link == NULL || (link->n_status > 0 && link->status == NULL)) return FSW_EINVAL;
  if (link->n_status < 0) return FSW_ECOUNT;
  if (!s->uses_link || link->tick <= s->link_tick) return 0;
  s->link_tick = link->tick;
  for (size_t k = 0; k < s->n_partners; k++) s->partners[k].alive = 0;
  for (int k = 0; k < link->n_status; k++) {
    if (link->status[k].agent == s->id) s->link_self_tick = link->tick; /* the world has us live */
    fsw_partner *pt = partner_of(s, link->status[k].agent);
    if (pt == NULL) continue; /* the own echo, or not of this scenario */
    store_status(pt, &link->status[k]);
    pt->alive = 1;
  }
  return 1;
}

static const fsw_status_rec *ring_get(const fsw_partner *pt, int64_t tick) {
  const fsw_status_rec *r = tick >= 0 ? &pt->ring[tick % FSW_STATUS_RING] : NULL;
  return r != NULL && r->tick == tick ? r : NULL;
}

int fsw__gather_partners(fsw_state *s, int64_t k) {
  int n = 0;
  for (size_t i = 0; i < s->n_partners && n < NAV_MAX_PARTNERS; i++) {
    const fsw_partner *pt = &s->partners[i];
    const fsw_status_rec *r = NULL;
    for (int64_t t = k - 1; t >= k - FSW_STATUS_RING && t >= 0 && r == NULL; t--) r = ring_get(pt, t);
    if (r == NULL || !r->nav_ok) continue;
    nav_partner *b = &s->nav_partners[n++];
    memset(b, 0, sizeof *b);
    b->id = pt->id;
    b->t_ns = r->t_ns;
    memcpy(b->r_L, r->r, sizeof b->r_L);
    memcpy(b->v_L, r->v, sizeof b->v_L);
    memcpy(b->P_r_diag, r->P_r, sizeof b->P_r_diag);
    memcpy(b->P_v_diag, r->P_v, sizeof b->P_v_diag);
    const fsw_status_rec *r0 = ring_get(pt, r->tick - 1); /* for the tips' velocities */
    const double dt = r0 != NULL ? 1e-9 * (double)(r->t_ns - r0->t_ns) : 0.0;
    for (int p = 0; p < pt->n_ports && p < NAV_MAX_PORTS; p++) {
      b->tip_mask |= 1u << p;
      memcpy(b->tip_L[p], r->tip[p], sizeof b->tip_L[p]);
      /* the tip's velocity: the bus's plus the rate of the tip's offset from
       * the bus (smooth, unlike a difference of the tip itself, which jumps
       * with every GNSS update of the bus estimate) */
      for (int j = 0; j < 3; j++) b->tip_v_L[p][j] = r->v[j];
      if (r0 != NULL && r0->nav_ok && dt > 0.0)
        for (int j = 0; j < 3; j++)
          b->tip_v_L[p][j] += ((r->tip[p][j] - r->r[j]) - (r0->tip[p][j] - r0->r[j])) / dt;
    }
  }
  return n;
}

const fsw_status_rec *fsw__partner_status(const fsw_partner *pt, int64_t k) {
  if (!pt->alive) return NULL;
  for (int64_t t = k - 1; t >= k - FSW_STATUS_RING && t >= 0; t--) {
    const fsw_status_rec *r = ring_get(pt, t);
    if (r != NULL) return r;
  }
  return NULL;
}

int fsw__partner_last_known(const fsw_state *s, const fsw_partner *pt, int64_t k, fsw_status_rec *out) {
  if (pt->alive || pt->last.tick < 0 || !pt->last.nav_ok || k - 1 <= pt->last.tick) return 0;
  /* the free drift of a cubesat whose actuators are safe: the unforced CW
   * solution from its last broadcast to the time of tick k - 1 (the tick a
   * live partner's newest status would be of); attitude and tips' offsets
   * held */
  const double dt_s = (double)(k - 1 - pt->last.tick) * s->dt_s;
  double x0[6], x[6];
  for (int i = 0; i < 3; i++) {
    x0[i] = pt->last.r[i];
    x0[3 + i] = pt->last.v[i];
  }
  if (orbit_cw_propagate(s->trp.pl.n_radps, dt_s, x0, x) != 0) return 0;
  *out = pt->last;
  out->tick = k - 1;
  out->t_ns = pt->last.t_ns + (int64_t)llround(dt_s * 1e9);
  for (int i = 0; i < 3; i++) {
    out->r[i] = x[i];
    out->v[i] = x[3 + i];
    for (int p = 0; p < FSW_MAX_PORTS; p++) out->tip[p][i] += x[i] - x0[i];
  }
  return 1;
}

int fsw__members_at(const fsw_state *s, const fsw_params *p, int64_t t, double (*r)[3], double H_L[3], int *mine,
                    double h_mine_L[3]) {
  H_L[0] = H_L[1] = H_L[2] = 0.0;
  int n = 0;
  for (size_t i = 0; i < p->scn->n_agents; i++) {
    const fsw_status_rec *m = NULL;
    if (i == s->me) {
      m = &s->own;
      *mine = n;
    } else {
      int member = 1;
      for (size_t j = 0; j < s->n_partners; j++)
        if (s->partners[j].id == p->scn->agents[i].id) member = s->partners[j].has_slot;
      if (!member) continue; /* not in the structure: a spare, or left out by a re-plan */
      for (size_t j = 0; j < s->n_partners && m == NULL; j++)
        if (s->partners[j].id == p->scn->agents[i].id && s->partners[j].alive) m = ring_get(&s->partners[j], t);
    }
    if (m == NULL || m->tick != t || !m->nav_ok) return -1;
    /* a non-finite wheel or attitude (a broken broadcast, a bad tachometer)
     * is a member missing this tick: no dumping, rather than NaN torques */
    for (int k = 0; k < 3; k++)
      if (!isfinite(m->h_B[k]) || !isfinite(m->r[k])) return -1;
    for (int k = 0; k < 4; k++)
      if (!isfinite(m->q[k])) return -1;
    double h_L[3];
    att_rotate(m->q, m->h_B, h_L);
    if (i == s->me) memcpy(h_mine_L, h_L, 3 * sizeof *h_L);
    for (int k = 0; k < 3; k++) {
      r[n][k] = m->r[k];
      H_L[k] += h_L[k];
    }
    n++;
  }
  return n;
}

const fsw_status_rec *fsw__member_at(const fsw_state *s, const fsw_params *p, size_t i, int64_t t, double *mass_kg) {
  if (i >= p->scn->n_agents) return NULL;
  if (i == s->me) {
    *mass_kg = s->mass_kg;
    return s->own.tick == t ? &s->own : NULL;
  }
  for (size_t j = 0; j < s->n_partners; j++)
    if (s->partners[j].id == p->scn->agents[i].id) {
      *mass_kg = s->partners[j].mass_kg;
      return s->partners[j].alive ? ring_get(&s->partners[j], t) : NULL;
    }
  return NULL;
}
