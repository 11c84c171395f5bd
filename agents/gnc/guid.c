/* guid.c — formation guidance mode machine (guid.h).
 *
 * Invariants kept here:
 *   - a dock takes at most one measurement-driven transition per step, and
 *     a dock moved by the undock trigger takes none in that step, so at most
 *     one action per dock and step (plus one pose action): GD_MAX_ACTIONS and
 *     GD_MAX_EVENTS are never reached (asserted by the bounds in note_*);
 *   - HOLD means "latched to the partner at this step's measurement": every
 *     step in HOLD re-checks the latch (breakaway);
 *   - a port task report is used only for the dock's newest action (seq), so
 *     an old task's DONE never completes a new one.
 */
#include "guid.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

const char *gd_strerror(int err) {
  switch (err) {
#define GD_STR_(name, val, str) \
  case (val):                   \
    return (str);
    GD_ERRNO_MAP(GD_STR_)
#undef GD_STR_
  default:
    return "unknown guid error";
  }
}

void gd_default_params(gd_params *p) {
  p->settle_s = 20.0;
  p->station_tol_m = 0.05;
  p->station_tol_mps = 0.005;
  p->station_k_sigma = 3.0;
  p->station_k_sample = 6.0;
  p->station_max_sigma_m = 0.25;
  p->capture_k_sigma = 3.0;
  p->capture_env_m = 0.015;
  p->capture_env_mps = 0.05;
  p->capture_env_rad = 20.0 * M_PI / 180.0;
  p->capture_margin = 0.5;
  p->approach_s = 120.0;
  p->min_transit_s = 60.0;
  p->transit_max_sigma_mps = 0.01;
  p->transit_wait_max_s = 60.0;
  p->max_retries = 1;
  p->resume_slot_m = 0.5;
  p->resume_fold_m = 0.02;
  p->resume_fold_rad = 0.5 * M_PI / 180.0;
}

static int all_finite(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

static int pos_finite(double x) { return isfinite(x) && x > 0.0; }

static int params_ok(const gd_params *p) {
  return isfinite(p->settle_s) && p->settle_s >= 0.0 && p->settle_s <= 1e6 && pos_finite(p->station_tol_m) &&
         pos_finite(p->station_tol_mps) && isfinite(p->station_k_sigma) && p->station_k_sigma >= 0.0 &&
         p->station_k_sigma <= 100.0 && isfinite(p->station_k_sample) &&
         p->station_k_sample >= p->station_k_sigma && p->station_k_sample <= 100.0 &&
         pos_finite(p->station_max_sigma_m) && pos_finite(p->capture_k_sigma) && p->capture_k_sigma <= 100.0 &&
         pos_finite(p->capture_env_m) && pos_finite(p->capture_env_mps) && pos_finite(p->capture_env_rad) && pos_finite(p->capture_margin) &&
         p->capture_margin <= 1.0 && pos_finite(p->approach_s) && pos_finite(p->min_transit_s) &&
         pos_finite(p->transit_max_sigma_mps) && isfinite(p->transit_wait_max_s) && p->transit_wait_max_s >= 0.0 &&
         p->max_retries >= 0 && p->max_retries <= 1000 && isfinite(p->resume_slot_m) && p->resume_slot_m >= 0.0 &&
         pos_finite(p->resume_fold_m) && pos_finite(p->resume_fold_rad);
}

/* Variances are finite and >= 0. */
static int var_ok(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!(isfinite(v[i]) && v[i] >= 0.0)) return 0;
  return 1;
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static int role_check(const gd_role *r) {
  if (r->id <= 0 || (r->root != 0 && r->root != 1) || (r->keep != 0 && r->keep != 1)) return GD_EFLAG;
  if (r->t0_ns < 0 || !(r->undock_ns == -1 || r->undock_ns >= r->t0_ns)) return GD_ETIME;
  if (!all_finite(r->slot, 6)) return GD_ESLOT;
  if (!all_finite(r->approach_dir, 3)) return GD_EDIR;
  const double n = sqrt(r->approach_dir[0] * r->approach_dir[0] + r->approach_dir[1] * r->approach_dir[1] +
                        r->approach_dir[2] * r->approach_dir[2]);
  if (!(fabs(n - 1.0) <= 1e-6)) return GD_EDIR;
  if (!isfinite(r->approach_m) || r->approach_m < 0.0 || !pos_finite(r->transit_s)) return GD_ERANGE;
  if (r->n_docks < 0 || r->n_docks > GD_MAX_DOCKS) return GD_ENDOCKS;
  int n_child = 0;
  for (int i = 0; i < r->n_docks; i++) {
    const gd_dock *d = &r->docks[i];
    if (d->port < 0 || d->port >= GD_MAX_PORTS) return GD_EPORT;
    for (int j = 0; j < i; j++)
      if (r->docks[j].port == d->port) return GD_EDUPPORT;
    if (d->partner_id <= 0 || d->partner_id == r->id || d->partner_port < 0 || d->partner_port >= GD_MAX_PORTS)
      return GD_EPARTNER;
    for (int j = 0; j < i; j++)
      if (r->docks[j].partner_id == d->partner_id && r->docks[j].partner_port == d->partner_port)
        return GD_EPARTNER;
    if (d->type != GD_EDGE_TREE_CHILD && d->type != GD_EDGE_TREE_PARENT && d->type != GD_EDGE_CLOSING)
      return GD_ETYPE;
    if (!isfinite(d->j2_rad) || !isfinite(d->current_A) || !pos_finite(d->x_m) || !pos_finite(d->deploy_s) ||
        !pos_finite(d->capture_timeout_s) || !isfinite(d->alt_j2_rad) || !isfinite(d->alt_x_m) || d->alt_x_m < 0.0)
      return GD_EDOCK;
    n_child += d->type == GD_EDGE_TREE_CHILD;
  }
  if (r->root ? n_child != 0 : (r->n_docks > 0 && n_child != 1)) return GD_ETREE;
  return GD_OK;
}

void gd_reset(gd_state *s) {
  if (s == NULL) return;
  s->mode = GD_IDLE;
  s->joined = s->has_role && s->role.root;
  s->undocking = 0;
  s->stepped = 0;
  s->last_t_ns = 0;
  s->settle_t0_ns = -1;
  s->settle_n = 0;
  for (int k = 0; k < 3; k++) s->settle_dr[k] = s->settle_v[k] = 0.0;
  s->settle_sr = s->settle_sv = 0.0;
  s->seq = 0;
  s->failed_mask = 0;
  for (int i = 0; i < GD_MAX_DOCKS; i++) {
    s->dock[i].state = GD_DOCK_WAIT;
    s->dock[i].retry = 0;
    s->dock[i].failures = 0;
    s->dock[i].seq = 0;
    s->dock[i].gate_t0_ns = -1;
    s->dock[i].port = i < s->role.n_docks ? s->role.docks[i].port : 0;
    s->dock[i].partner_port = i < s->role.n_docks ? s->role.docks[i].partner_port : 0;
    s->dock[i].suspect = 0;
    s->dock[i].lost = 0;
  }
}

int gd_init(gd_state *s, const gd_params *p, const gd_role *role) {
  if (s == NULL) return GD_EINVAL;
  memset(s, 0, sizeof *s);
  int e = GD_OK;
  if (p == NULL)
    e = GD_EINVAL;
  else if (!params_ok(p))
    e = GD_EPARAMS;
  else if (role != NULL)
    e = role_check(role);
  if (e != GD_OK) {
    gd_reset(s);
    return e;
  }
  /* member by member, so the padding at the end of gd_params stays the zero
   * of the memset (gd_state: memcmp-comparable) */
  s->p.settle_s = p->settle_s;
  s->p.station_tol_m = p->station_tol_m;
  s->p.station_tol_mps = p->station_tol_mps;
  s->p.station_k_sigma = p->station_k_sigma;
  s->p.station_k_sample = p->station_k_sample;
  s->p.station_max_sigma_m = p->station_max_sigma_m;
  s->p.capture_k_sigma = p->capture_k_sigma;
  s->p.capture_env_m = p->capture_env_m;
  s->p.capture_env_mps = p->capture_env_mps;
  s->p.capture_env_rad = p->capture_env_rad;
  s->p.capture_margin = p->capture_margin;
  s->p.approach_s = p->approach_s;
  s->p.min_transit_s = p->min_transit_s;
  s->p.transit_max_sigma_mps = p->transit_max_sigma_mps;
  s->p.transit_wait_max_s = p->transit_wait_max_s;
  s->p.max_retries = p->max_retries;
  s->p.resume_slot_m = p->resume_slot_m;
  s->p.resume_fold_m = p->resume_fold_m;
  s->p.resume_fold_rad = p->resume_fold_rad;
  if (role != NULL) {
    s->role = *role;
    s->has_role = 1;
  }
  s->settle_ns = llround(p->settle_s * 1e9);
  gd_reset(s);
  return GD_OK;
}

int gd_joined(const gd_state *s) { return s != NULL && s->joined; }

/* ---- one step ------------------------------------------------------------ */

typedef struct step_ctx {
  gd_state *s;
  const gd_meas *m;
  gd_out *o;
  gd_action sink; /* where an action beyond GD_MAX_ACTIONS would go (never: at most 1 pose + 1 per dock) */
} step_ctx;

static void note_mode(step_ctx *c, int to) {
  if (c->s->mode == to) return;
  assert(c->o->n_events < GD_MAX_EVENTS);
  if (c->o->n_events < GD_MAX_EVENTS) {
    gd_event *e = &c->o->events[c->o->n_events++];
    e->kind = GD_EV_MODE;
    e->from = c->s->mode;
    e->to = to;
    e->dock = -1;
    e->port = -1;
    e->partner = 0;
    e->t_ns = c->m->t_ns;
  }
  c->s->mode = to;
}

/* A new event of dock i (GD_EV_DOCK or GD_EV_GATE), NULL when full (never:
 * GD_MAX_EVENTS bounds a step's events). */
static gd_event *dock_event(step_ctx *c, int i, int kind, int from, int to) {
  assert(c->o->n_events < GD_MAX_EVENTS);
  if (c->o->n_events >= GD_MAX_EVENTS) return NULL;
  gd_event *e = &c->o->events[c->o->n_events++];
  e->kind = kind;
  e->from = from;
  e->to = to;
  e->dock = i;
  e->port = c->s->dock[i].port;
  e->partner = c->s->role.docks[i].partner_id;
  e->t_ns = c->m->t_ns;
  return e;
}

static void set_dock(step_ctx *c, int i, int to) {
  gd_dock_rt *d = &c->s->dock[i];
  if (d->state == to) return;
  dock_event(c, i, GD_EV_DOCK, d->state, to);
  d->state = to;
  d->gate_t0_ns = -1; /* a wait at the gate belongs to one EXTEND */
}

/* A capture gate event of dock i (gd_gate from -> to) with the relative
 * estimate's k sigma (-1: none). */
static void note_gate(step_ctx *c, int i, int from, int to, double ks_r_m, double ks_v_mps) {
  gd_event *e = dock_event(c, i, GD_EV_GATE, from, to);
  if (e == NULL) return;
  e->k_sigma_r_m = ks_r_m;
  e->k_sigma_v_mps = ks_v_mps;
}

/* A new action, numbered; dock -1 for the pose actions. */
static gd_action *note_action(step_ctx *c, int kind, int dock) {
  assert(c->o->n_actions < GD_MAX_ACTIONS);
  if (c->o->n_actions >= GD_MAX_ACTIONS) return &c->sink;
  gd_action *a = &c->o->actions[c->o->n_actions++];
  if (++c->s->seq == 0) c->s->seq = 1;
  a->kind = kind;
  a->seq = c->s->seq;
  a->dock = dock;
  a->port = -1;
  a->partner_port = -1;
  if (dock >= 0) {
    a->port = c->s->dock[dock].port;
    c->s->dock[dock].seq = a->seq;
  }
  return a;
}

static gd_action *act_extend(step_ctx *c, int i) {
  const gd_dock *g = &c->s->role.docks[i];
  const int moved = c->s->dock[i].port != g->port; /* failed over: the other port's joints */
  gd_action *a = note_action(c, GD_ACT_EXTEND, i);
  a->j2_rad = moved ? g->alt_j2_rad : g->j2_rad;
  a->x_m = moved ? g->alt_x_m : g->x_m;
  a->T_s = g->deploy_s;
  return a;
}

static void act_capture(step_ctx *c, int i) {
  const gd_dock *g = &c->s->role.docks[i];
  gd_action *a = note_action(c, GD_ACT_CAPTURE, i);
  a->partner = g->partner_id;
  a->partner_port = c->s->dock[i].partner_port;
  a->current_A = g->current_A;
  a->timeout_s = g->capture_timeout_s;
}

static void act_release(step_ctx *c, int i) {
  gd_action *a = note_action(c, GD_ACT_RELEASE, i);
  a->timeout_s = c->s->role.docks[i].capture_timeout_s;
}

static void act_retract(step_ctx *c, int i) {
  gd_action *a = note_action(c, GD_ACT_RETRACT, i);
  a->T_s = c->s->role.docks[i].deploy_s; /* j2_rad = x_m = 0: folded */
}

/* The status of the task behind dock i's newest action (guid.h, gd_meas.port_task). */
static int task_of(const step_ctx *c, int i) {
  const gd_dock_rt *d = &c->s->dock[i];
  const int p = d->port;
  if (d->seq == 0 || c->m->port_seq[p] != d->seq) return GD_TASK_RUNNING;
  return c->m->port_task[p] == GD_TASK_NONE ? GD_TASK_RUNNING : c->m->port_task[p];
}

/* One failed capture (timeout, or latched to someone else). */
static void capture_failed(step_ctx *c, int i, int wrong_latch) {
  gd_dock_rt *d = &c->s->dock[i];
  if (++d->failures > c->s->p.max_retries) {
    set_dock(c, i, GD_DOCK_FAILED);
    return;
  }
  d->retry = 1;
  if (wrong_latch) {
    set_dock(c, i, GD_DOCK_RELEASE);
    act_release(c, i);
  } else {
    set_dock(c, i, GD_DOCK_RETRACT);
    act_retract(c, i);
  }
}

/* A latch lost without a release: capture again (the boom is still out). */
static void latch_lost(step_ctx *c, int i) {
  gd_dock_rt *d = &c->s->dock[i];
  if (++d->failures > c->s->p.max_retries) {
    set_dock(c, i, GD_DOCK_FAILED);
    return;
  }
  set_dock(c, i, GD_DOCK_CAPTURE);
  act_capture(c, i);
}

static const gd_partner *find_partner(const gd_meas *m, int32_t id);

/* The capture gate of dock i: 1 open.  The tips' relative position is the
 * buses' (the relative filter) plus each tip's arm turned by its bus's
 * attitude, so its sigma is sqrt(|sigma_rel|^2 + L_own^2 var_own +
 * L_partner^2 var_partner) with the attitude variances summed over the
 * axes (an upper bound: only the two axes across an arm move its tip); the
 * misalignment's is sqrt(var_own + var_partner).  ks_r_m, ks_v_mps:
 * capture_k_sigma times the tips' position sigma and the buses' velocity
 * one, -1 when there is no relative estimate (no entry for the partner, or
 * its relative filter does not run).  Zero sigmas (truth navigation)
 * always open it. */
static int gate_open(const step_ctx *c, int i, double *ks_r_m, double *ks_v_mps) {
  const gd_params *p = &c->s->p;
  const gd_dock *g = &c->s->role.docks[i];
  const gd_partner *pa = find_partner(c->m, g->partner_id);
  if (pa == NULL || pa->rel_none) {
    *ks_r_m = *ks_v_mps = -1.0;
    return 0;
  }
  const double sr = norm3(pa->rel_sigma_r_m), lo = c->m->tip_arm_m[c->s->dock[i].port],
               lp = pa->tip_arm_m[c->s->dock[i].partner_port];
  const double var_tip = sr * sr + lo * lo * c->m->att_var_rad2 + lp * lp * pa->att_var_rad2;
  const double ks_ang = p->capture_k_sigma * sqrt(c->m->att_var_rad2 + pa->att_var_rad2);
  *ks_r_m = p->capture_k_sigma * sqrt(var_tip);
  *ks_v_mps = p->capture_k_sigma * norm3(pa->rel_sigma_v_mps);
  return *ks_r_m <= p->capture_margin * p->capture_env_m && *ks_v_mps <= p->capture_margin * p->capture_env_mps &&
         ks_ang <= p->capture_margin * p->capture_env_rad;
}

/* A deployed dock i in EXTEND (deployment done, not latched): CAPTURE when
 * the gate is open, else wait with the boom held (no action); a wait of
 * capture_timeout_s is a failed capture. */
static void deployed(step_ctx *c, int i) {
  gd_dock_rt *d = &c->s->dock[i];
  double ks_r, ks_v;
  const int open = gate_open(c, i, &ks_r, &ks_v);
  if (open) {
    if (d->gate_t0_ns >= 0) note_gate(c, i, GD_GATE_CLOSED, GD_GATE_OPEN, ks_r, ks_v);
    set_dock(c, i, GD_DOCK_CAPTURE);
    act_capture(c, i);
    return;
  }
  if (d->gate_t0_ns < 0) {
    d->gate_t0_ns = c->m->t_ns;
    note_gate(c, i, GD_GATE_OPEN, GD_GATE_CLOSED, ks_r, ks_v);
  }
  const int64_t waited_ns = c->m->t_ns - d->gate_t0_ns;
  if ((double)waited_ns * 1e-9 >= c->s->role.docks[i].capture_timeout_s) {
    note_gate(c, i, GD_GATE_CLOSED, GD_GATE_TIMEOUT, ks_r, ks_v);
    capture_failed(c, i, 0);
  }
}

/* A failover event of dock i: from its failed port to port `to`, -1 none. */
static void note_failover(step_ctx *c, int i, int from, int to) {
  gd_event *e = dock_event(c, i, GD_EV_FAILOVER, from, to);
  if (e != NULL) e->port = from;
}

/* Dock i's port failed its check (folded, after a retraction): the retry
 * moves to the other port of the same face when the role has its joints,
 * that port has not failed and no other dock uses it; else the edge cannot
 * be made (LOST). */
static void failover(step_ctx *c, int i) {
  gd_state *s = c->s;
  const gd_dock *g = &s->role.docks[i];
  gd_dock_rt *d = &s->dock[i];
  const int p = d->port, q = g->port ^ 1;
  int free = p == g->port && g->alt_x_m > 0.0 && !((s->failed_mask >> q) & 1);
  for (int j = 0; j < s->role.n_docks && free; j++) free = j == i || s->dock[j].port != q;
  d->suspect = 0;
  d->retry = 0;
  if (free) {
    note_failover(c, i, p, q);
    d->port = q;
    set_dock(c, i, GD_DOCK_WAIT);
  } else {
    note_failover(c, i, p, -1);
    d->lost = 1;
    set_dock(c, i, GD_DOCK_LOST);
  }
}

/* The partner's port for dock i from its broadcast: the planned one, the
 * other of its face when the partner says the planned one failed; 1 when
 * the partner says the edge cannot be made. */
static int partner_port_update(step_ctx *c, int i) {
  const gd_dock *g = &c->s->role.docks[i];
  gd_dock_rt *d = &c->s->dock[i];
  const gd_partner *pa = find_partner(c->m, g->partner_id);
  if (pa == NULL || !pa->valid) return 0;
  const int pp = g->partner_port;
  if ((pa->lost_edge_mask >> pp) & 1) return 1;
  if (d->state != GD_DOCK_HOLD) d->partner_port = (pa->failed_port_mask >> pp) & 1 ? pp ^ 1 : pp;
  return 0;
}

static void dock_measure(step_ctx *c, int i) {
  const gd_dock *g = &c->s->role.docks[i];
  gd_dock_rt *d = &c->s->dock[i];
  const int p = d->port;
  const int latched = c->m->latched[p] != 0;
  const int right = latched && c->m->latch_peer[p] == g->partner_id && c->m->latch_peer_port[p] == d->partner_port;
  const int task = task_of(c, i);
  if (c->m->port_check[p] == GD_CHECK_FAILED) c->s->failed_mask |= 1 << p;
  /* the other end cannot make the edge: fold and give it up */
  if (partner_port_update(c, i) && !d->lost && !latched) {
    if (d->state == GD_DOCK_WAIT) {
      d->lost = 1;
      set_dock(c, i, GD_DOCK_LOST);
      return;
    }
    if (d->state == GD_DOCK_EXTEND || d->state == GD_DOCK_CAPTURE) {
      d->lost = 1;
      d->retry = 0;
      set_dock(c, i, GD_DOCK_RETRACT);
      act_retract(c, i);
      return;
    }
    d->lost = d->state == GD_DOCK_RETRACT; /* a retraction in progress ends in LOST */
  }
  switch (d->state) {
  case GD_DOCK_EXTEND:
    if (latched) { /* caught already: the capture task takes it from here */
      set_dock(c, i, GD_DOCK_CAPTURE);
      act_capture(c, i);
    } else if (task == GD_TASK_DONE) {
      deployed(c, i);
    } else if (task == GD_TASK_FAILED) {
      set_dock(c, i, GD_DOCK_FAILED);
    }
    break;
  case GD_DOCK_CAPTURE:
    if (right)
      set_dock(c, i, GD_DOCK_HOLD);
    else if (latched)
      capture_failed(c, i, 1);
    else if (c->m->no_attraction[p]) { /* aligned, in range, no pull: back off, check the port */
      d->suspect = 1; /* counted once the check has found which end failed, if neither */
      d->retry = 1;
      set_dock(c, i, GD_DOCK_RETRACT);
      act_retract(c, i);
    } else if (task == GD_TASK_FAILED)
      capture_failed(c, i, 0);
    else if (task == GD_TASK_DONE)
      latch_lost(c, i); /* latched and lost again between two steps */
    break;
  case GD_DOCK_HOLD:
    if (!latched) latch_lost(c, i);
    break;
  case GD_DOCK_RELEASE:
    if (!latched) {
      set_dock(c, i, GD_DOCK_RETRACT);
      act_retract(c, i);
    } else if (task == GD_TASK_FAILED) {
      set_dock(c, i, GD_DOCK_FAILED);
    }
    break;
  case GD_DOCK_RETRACT:
    if (task == GD_TASK_DONE && d->lost) {
      d->retry = 0;
      set_dock(c, i, GD_DOCK_LOST);
    } else if (task == GD_TASK_DONE && d->retry && d->suspect) {
      /* folded: the port's magnetometer check decides the retry's port */
      const int ck = c->m->port_check[p];
      if (ck == GD_CHECK_FAILED) {
        failover(c, i); /* the port's failure, not the edge's: not counted */
      } else if (ck == GD_CHECK_OK) {
        /* the partner's port found failed (its broadcast moved it): its
         * failure, not counted either; else a failed capture like any */
        const int theirs = d->partner_port != g->partner_port;
        d->suspect = 0;
        d->retry = 0;
        if (!theirs && ++d->failures > c->s->p.max_retries)
          set_dock(c, i, GD_DOCK_FAILED);
        else
          set_dock(c, i, GD_DOCK_WAIT);
      }
    } else if (task == GD_TASK_DONE) {
      set_dock(c, i, d->retry ? GD_DOCK_WAIT : GD_DOCK_DONE);
      d->retry = 0;
    } else if (task == GD_TASK_FAILED) {
      set_dock(c, i, GD_DOCK_FAILED);
    }
    break;
  default: /* WAIT, DONE, FAILED, LOST: nothing measured moves them */
    break;
  }
}

/* The undock trigger; touched[i] = 1 for the docks it moved. */
static void undock(step_ctx *c, int touched[GD_MAX_DOCKS]) {
  c->s->undocking = 1;
  for (int i = 0; i < c->s->role.n_docks; i++) {
    gd_dock_rt *d = &c->s->dock[i];
    switch (d->state) {
    case GD_DOCK_HOLD:
      set_dock(c, i, GD_DOCK_RELEASE);
      act_release(c, i);
      touched[i] = 1;
      break;
    case GD_DOCK_EXTEND:
    case GD_DOCK_CAPTURE:
      set_dock(c, i, GD_DOCK_RETRACT);
      act_retract(c, i);
      touched[i] = 1;
      break;
    case GD_DOCK_WAIT:
      set_dock(c, i, GD_DOCK_DONE);
      touched[i] = 1;
      break;
    case GD_DOCK_RELEASE:
    case GD_DOCK_RETRACT:
      d->retry = 0; /* the retry becomes the undock: on to DONE */
      break;
    default:
      break;
    }
  }
}

static const gd_partner *find_partner(const gd_meas *m, int32_t id) {
  for (int i = 0; i < m->n_partners; i++)
    if (m->partners[i].id == id) return &m->partners[i];
  return NULL;
}

/* A mode of a cubesat at its slot, not undocking nor failed. */
static int at_slot(int mode) {
  return mode == GD_STATION || mode == GD_EXTEND || mode == GD_CAPTURE || mode == GD_HOLD || mode == GD_KEEP;
}

static int compute_joined(const gd_state *s) {
  if (!s->has_role) return 0;
  if (s->role.root) return 1;
  for (int i = 0; i < s->role.n_docks; i++)
    if (s->role.docks[i].type == GD_EDGE_TREE_CHILD && s->dock[i].state == GD_DOCK_HOLD) return 1;
  return 0;
}

static int turn(const step_ctx *c, int i) {
  const gd_dock *g = &c->s->role.docks[i];
  const gd_partner *pa = find_partner(c->m, g->partner_id);
  if (pa == NULL || !pa->valid || !at_slot(pa->mode)) return 0;
  const int pj = pa->joined != 0;
  switch (g->type) {
  case GD_EDGE_TREE_CHILD: return pj;
  case GD_EDGE_TREE_PARENT: return c->s->joined;
  case GD_EDGE_CLOSING: return c->s->joined && pj;
  default: return 0;
  }
}

static int summary(const step_ctx *c) {
  const gd_state *s = c->s;
  const int n = s->role.n_docks;
  int n_ext = 0, n_cap = 0, n_und = 0, n_hold = 0;
  for (int i = 0; i < n; i++) {
    const gd_dock_rt *d = &s->dock[i];
    switch (d->state) {
    case GD_DOCK_FAILED: return GD_FAILED;
    case GD_DOCK_EXTEND: n_ext++; break;
    case GD_DOCK_CAPTURE: n_cap++; break;
    case GD_DOCK_RELEASE:
    case GD_DOCK_RETRACT:
      if (d->retry)
        n_cap++;
      else
        n_und++;
      break;
    case GD_DOCK_HOLD: n_hold++; break;
    default: break; /* WAIT, DONE */
    }
  }
  if (n_ext) return GD_EXTEND;
  if (n_cap) return GD_CAPTURE;
  if (n_und) return GD_UNDOCK;
  if (n > 0 && n_hold == n) {
    if (!s->role.keep || !c->m->structure_complete) return GD_HOLD;
    for (int i = 0; i < n; i++) {
      const gd_partner *pa = find_partner(c->m, s->role.docks[i].partner_id);
      if (pa == NULL || !pa->valid || !pa->joined) return GD_HOLD;
    }
    return GD_KEEP;
  }
  if (n_hold) return GD_HOLD;
  return GD_STATION;
}

static int meas_ok(const gd_meas *m) {
  if (!all_finite(m->r, 3) || !all_finite(m->v, 3)) return 0;
  if (!var_ok(m->P_r, 3) || !var_ok(m->P_v, 3)) return 0;
  if (!var_ok(&m->att_var_rad2, 1) || !var_ok(m->tip_arm_m, GD_MAX_PORTS)) return 0;
  if (m->n_partners < 0 || m->n_partners > GD_MAX_PARTNERS) return 0;
  for (int i = 0; i < m->n_partners; i++)
    if (!m->partners[i].rel_none &&
        (!var_ok(m->partners[i].rel_sigma_r_m, 3) || !var_ok(m->partners[i].rel_sigma_v_mps, 3) ||
         !var_ok(&m->partners[i].att_var_rad2, 1) || !var_ok(m->partners[i].tip_arm_m, GD_MAX_PORTS)))
      return 0;
  for (int p = 0; p < GD_MAX_PORTS; p++)
    if (m->port_task[p] < GD_TASK_NONE || m->port_task[p] > GD_TASK_FAILED) return 0;
  return 1;
}

static void fill_out(const gd_state *s, gd_out *o) {
  o->mode = s->mode;
  o->joined = s->joined;
  o->failed_port_mask = s->failed_mask;
  o->lost_edge_mask = 0;
  for (int i = 0; i < GD_MAX_DOCKS; i++) {
    const int on = i < s->role.n_docks;
    o->dock[i] = on ? s->dock[i].state : GD_DOCK_WAIT;
    o->dock_port[i] = on ? s->dock[i].port : -1;
    if (on && s->dock[i].state == GD_DOCK_LOST) o->lost_edge_mask |= 1 << s->role.docks[i].port;
  }
}

/* The transit starts when the estimate's velocity is known well enough to
 * plan from, or when it has waited its longest (gd_params); the arrival
 * time stays the role's (the wait comes off the transit's time). */
static int transit_may_start(const gd_state *s, const gd_meas *m) {
  const double sv = sqrt(m->P_v[0] + m->P_v[1] + m->P_v[2]);
  const double waited_s = (double)(m->t_ns - s->role.t0_ns) * 1e-9;
  return sv <= s->p.transit_max_sigma_mps || waited_s >= s->p.transit_wait_max_s;
}

static void pose_phase(step_ctx *c) {
  gd_state *s = c->s;
  const gd_role *r = &s->role;
  const gd_meas *m = c->m;
  switch (s->mode) {
  case GD_IDLE:
    if (m->t_ns >= r->t0_ns && transit_may_start(s, m)) {
      note_mode(c, GD_TRANSIT);
      gd_action *a = note_action(c, GD_ACT_TRANSIT, -1);
      for (int k = 0; k < 3; k++) {
        a->pose[k] = r->slot[k] + r->approach_m * r->approach_dir[k];
        a->pose[3 + k] = r->slot[3 + k];
      }
      const double late_s = (double)(m->t_ns - r->t0_ns) * 1e-9;
      a->T_s = fmax(r->transit_s - late_s, s->p.min_transit_s);
    }
    break;
  case GD_TRANSIT:
    if (m->transit_done) {
      note_mode(c, GD_APPROACH);
      gd_action *a = note_action(c, GD_ACT_APPROACH, -1);
      memcpy(a->pose, r->slot, sizeof a->pose);
      a->T_s = s->p.approach_s;
    }
    break;
  case GD_APPROACH: {
    /* docs/guidance.md, "The mode machine": every sample of the window
     * within tol + station_k_sample sigma, their mean within tol +
     * station_k_sigma mean sigma.  With zero variances the first is the
     * fixed test and implies the second (a mean of points in a ball lies in
     * it), which is then not evaluated: truth navigation settles on the
     * same tick as with the fixed test. */
    double dr[3], dr2 = 0.0, v2 = 0.0;
    for (int k = 0; k < 3; k++) {
      dr[k] = m->r[k] - r->slot[k];
      dr2 += dr[k] * dr[k];
      v2 += m->v[k] * m->v[k];
    }
    const double sr = sqrt(m->P_r[0] + m->P_r[1] + m->P_r[2]);
    const double sv = sqrt(m->P_v[0] + m->P_v[1] + m->P_v[2]);
    const int in_tol = sqrt(dr2) <= s->p.station_tol_m + s->p.station_k_sample * sr &&
                       sqrt(v2) <= s->p.station_tol_mps + s->p.station_k_sample * sv &&
                       sr <= s->p.station_max_sigma_m;
    if (!m->approach_done || !in_tol) {
      s->settle_t0_ns = -1;
      break;
    }
    if (s->settle_t0_ns < 0) {
      s->settle_t0_ns = m->t_ns;
      s->settle_n = 0;
      for (int k = 0; k < 3; k++) s->settle_dr[k] = s->settle_v[k] = 0.0;
      s->settle_sr = s->settle_sv = 0.0;
    }
    s->settle_n++;
    for (int k = 0; k < 3; k++) {
      s->settle_dr[k] += dr[k];
      s->settle_v[k] += m->v[k];
    }
    s->settle_sr += sr;
    s->settle_sv += sv;
    if (m->t_ns - s->settle_t0_ns < s->settle_ns) break;
    if (s->settle_sr > 0.0 || s->settle_sv > 0.0) {
      const double n = (double)s->settle_n;
      double mr[3], mv[3];
      for (int k = 0; k < 3; k++) {
        mr[k] = s->settle_dr[k] / n;
        mv[k] = s->settle_v[k] / n;
      }
      if (!(norm3(mr) <= s->p.station_tol_m + s->p.station_k_sigma * s->settle_sr / n &&
            norm3(mv) <= s->p.station_tol_mps + s->p.station_k_sigma * s->settle_sv / n)) {
        s->settle_t0_ns = -1; /* the window's mean is off: a new window from the next sample */
        break;
      }
    }
    note_mode(c, GD_STATION);
    break;
  }
  default: break;
  }
}

static void dock_phase(step_ctx *c) {
  gd_state *s = c->s;
  const gd_role *r = &s->role;
  int touched[GD_MAX_DOCKS] = {0};
  if (!s->undocking && r->undock_ns >= 0 && c->m->t_ns >= r->undock_ns) undock(c, touched);
  for (int i = 0; i < r->n_docks; i++)
    if (!touched[i]) dock_measure(c, i);
  s->joined = compute_joined(s);
  if (!s->undocking && at_slot(s->mode))
    for (int i = 0; i < r->n_docks; i++)
      if (s->dock[i].state == GD_DOCK_WAIT && turn(c, i)) {
        set_dock(c, i, GD_DOCK_EXTEND);
        act_extend(c, i);
      }
  note_mode(c, summary(c));
}

int gd_step(gd_state *s, const gd_meas *m, gd_out *out) {
  if (s == NULL || m == NULL || out == NULL) return GD_EINVAL;
  memset(out, 0, sizeof *out);
  fill_out(s, out);
  if (!meas_ok(m)) return GD_EMEAS;
  if (s->stepped && m->t_ns <= s->last_t_ns) return GD_ESTALE;
  s->stepped = 1;
  s->last_t_ns = m->t_ns;
  if (!s->has_role || s->mode == GD_FAILED) return GD_OK;
  step_ctx c;
  memset(&c, 0, sizeof c);
  c.s = s;
  c.m = m;
  c.o = out;
  pose_phase(&c);
  if (s->mode != GD_IDLE && s->mode != GD_TRANSIT && s->mode != GD_APPROACH) dock_phase(&c);
  fill_out(s, out);
  return GD_OK;
}

/* ---- resuming after a restart ------------------------------------------- */

static int found_ok(const gd_found *f) {
  return all_finite(f->j2_rad, GD_MAX_PORTS) && all_finite(f->x_m, GD_MAX_PORTS) && isfinite(f->x_folded_m);
}

/* Port p's boom is out of the folded chain. */
static int deployed_boom(const gd_state *s, const gd_found *f, int p) {
  return f->x_m[p] - f->x_folded_m > s->p.resume_fold_m || fabs(f->j2_rad[p]) > s->p.resume_fold_rad;
}

/* The share of dock i's deployment still to go, 0..1: the larger of the
 * extension's and J2's (the deployment moves every joint on one profile). */
static double deploy_left(const gd_state *s, const gd_found *f, int i) {
  const gd_dock *g = &s->role.docks[i];
  double left = 0.0;
  const double span_x = g->x_m - f->x_folded_m;
  if (fabs(span_x) > 1e-9) left = fmax(left, fabs(g->x_m - f->x_m[g->port]) / fabs(span_x));
  if (fabs(g->j2_rad) > 1e-9) left = fmax(left, fabs(g->j2_rad - f->j2_rad[g->port]) / fabs(g->j2_rad));
  return fmin(left, 1.0);
}

int gd_resume(gd_state *s, const gd_meas *m, const gd_found *f, gd_out *out) {
  if (s == NULL || m == NULL || f == NULL || out == NULL) return GD_EINVAL;
  memset(out, 0, sizeof *out);
  fill_out(s, out);
  if (!meas_ok(m)) return GD_EMEAS;
  if (s->stepped || !found_ok(f)) return GD_ERESUME;
  s->stepped = 1;
  s->last_t_ns = m->t_ns;
  if (!s->has_role) return GD_OK;
  step_ctx c;
  memset(&c, 0, sizeof c);
  c.s = s;
  c.m = m;
  c.o = out;
  const gd_role *r = &s->role;
  /* what the cubesat finds: per dock, latched (to whom) or deployed */
  int at_slot_found = 0;
  for (int i = 0; i < r->n_docks; i++) {
    const int p = r->docks[i].port;
    at_slot_found |= m->latched[p] != 0 || deployed_boom(s, f, p) ||
                     (r->docks[i].alt_x_m > 0.0 && m->latched[p ^ 1] != 0);
  }
  double d2 = 0.0;
  for (int k = 0; k < 3; k++) d2 += (m->r[k] - r->slot[k]) * (m->r[k] - r->slot[k]);
  const int near = sqrt(d2) <= r->approach_m + s->p.resume_slot_m;
  if (m->t_ns < r->t0_ns || (!at_slot_found && !near)) {
    pose_phase(&c); /* nothing found of the role's progress: gd_step's start */
    fill_out(s, out);
    return GD_OK;
  }
  gd_action *a;
  if (!at_slot_found) { /* on the approach leg: the approach, from where it is */
    note_mode(&c, GD_APPROACH);
    a = note_action(&c, GD_ACT_APPROACH, -1);
    memcpy(a->pose, r->slot, sizeof a->pose);
    a->T_s = s->p.approach_s;
    fill_out(s, out);
    return GD_OK;
  }
  note_mode(&c, GD_STATION);
  a = note_action(&c, GD_ACT_APPROACH, -1); /* the pose reference: the slot, from where it is */
  memcpy(a->pose, r->slot, sizeof a->pose);
  a->T_s = s->p.approach_s;
  for (int i = 0; i < r->n_docks; i++) {
    const gd_dock *g = &r->docks[i];
    const int q = g->port ^ 1;
    /* a failover made before the restart: the other port of the face holds the partner */
    if (!m->latched[g->port] && g->alt_x_m > 0.0 && m->latched[q] && m->latch_peer[q] == g->partner_id)
      s->dock[i].port = q;
    const int p = s->dock[i].port;
    partner_port_update(&c, i);
    if (m->latched[p]) { /* right: hold; wrong: capture, which sees the wrong latch next */
      const int right = m->latch_peer[p] == g->partner_id &&
                        (m->latch_peer_port[p] == g->partner_port || m->latch_peer_port[p] == s->dock[i].partner_port);
      if (right) s->dock[i].partner_port = m->latch_peer_port[p];
      set_dock(&c, i, right ? GD_DOCK_HOLD : GD_DOCK_CAPTURE);
      act_capture(&c, i);
    } else if (deployed_boom(s, f, p)) { /* the capture again, from the boom as it is */
      set_dock(&c, i, GD_DOCK_EXTEND);
      act_extend(&c, i)->T_s = g->deploy_s * fmax(deploy_left(s, f, i), 0.1);
    }
  }
  s->joined = compute_joined(s);
  for (int i = 0; i < r->n_docks; i++)
    if (s->dock[i].state == GD_DOCK_WAIT && turn(&c, i)) {
      set_dock(&c, i, GD_DOCK_EXTEND);
      act_extend(&c, i);
    }
  note_mode(&c, summary(&c));
  fill_out(s, out);
  return GD_OK;
}

/* ---- names ------------------------------------------------------------- */

const char *gd_mode_name(int mode) {
  switch (mode) {
  case GD_IDLE: return "idle";
  case GD_CAPTURE: return "capture";
  case GD_HOLD: return "hold";
  case GD_UNDOCK: return "undock";
  case GD_TRANSIT: return "transit";
  case GD_APPROACH: return "approach";
  case GD_STATION: return "station";
  case GD_EXTEND: return "extend";
  case GD_FAILED: return "failed";
  case GD_KEEP: return "keep";
  default: return "?";
  }
}

const char *gd_dock_state_name(int st) {
  switch (st) {
  case GD_DOCK_WAIT: return "wait";
  case GD_DOCK_EXTEND: return "extend";
  case GD_DOCK_CAPTURE: return "capture";
  case GD_DOCK_HOLD: return "hold";
  case GD_DOCK_RELEASE: return "release";
  case GD_DOCK_RETRACT: return "retract";
  case GD_DOCK_DONE: return "done";
  case GD_DOCK_FAILED: return "failed";
  case GD_DOCK_LOST: return "lost";
  default: return "?";
  }
}

const char *gd_action_name(int kind) {
  switch (kind) {
  case GD_ACT_TRANSIT: return "transit";
  case GD_ACT_APPROACH: return "approach";
  case GD_ACT_EXTEND: return "extend";
  case GD_ACT_CAPTURE: return "capture";
  case GD_ACT_RELEASE: return "release";
  case GD_ACT_RETRACT: return "retract";
  default: return "?";
  }
}

int gd_event_text(const gd_event *e, char *buf, size_t len) {
  if (e == NULL || (buf == NULL && len > 0)) return GD_EINVAL;
  if (e->kind == GD_EV_DOCK)
    return snprintf(buf, len, "dock %d port %d partner %d: %s -> %s", e->dock, e->port, (int)e->partner,
                    gd_dock_state_name(e->from), gd_dock_state_name(e->to));
  if (e->kind == GD_EV_FAILOVER) {
    if (e->to < 0)
      return snprintf(buf, len,
                      "dock %d port %d partner %d: port %d failed, no other port of its face: the edge "
                      "cannot be made",
                      e->dock, e->port, (int)e->partner, e->from);
    return snprintf(buf, len, "dock %d port %d partner %d: port %d failed, the capture retried on port %d", e->dock,
                    e->port, (int)e->partner, e->from, e->to);
  }
  if (e->kind == GD_EV_GATE) {
    const char *what = e->to == GD_GATE_CLOSED  ? "closed"
                       : e->to == GD_GATE_OPEN  ? "open"
                                                : "timed out";
    const char *then = e->to == GD_GATE_CLOSED ? ", boom held" : e->to == GD_GATE_OPEN ? ", capture" : "";
    if (e->k_sigma_r_m < 0.0)
      return snprintf(buf, len, "dock %d port %d partner %d: capture gate %s (no relative estimate)%s", e->dock,
                      e->port, (int)e->partner, what, then);
    return snprintf(buf, len, "dock %d port %d partner %d: capture gate %s (relative k sigma %.4f m %.4f m/s)%s",
                    e->dock, e->port, (int)e->partner, what, e->k_sigma_r_m, e->k_sigma_v_mps, then);
  }
  return snprintf(buf, len, "%s -> %s", gd_mode_name(e->from), gd_mode_name(e->to));
}

int gd_rerole(gd_state *s, const gd_role *role) {
  if (s == NULL || role == NULL || !s->has_role) return GD_EINVAL;
  const int e = role_check(role);
  if (e != GD_OK) return e;
  gd_dock_rt rt[GD_MAX_DOCKS];
  for (int d = 0; d < role->n_docks; d++) {
    /* a new dock starts as gd_init starts one: on the role's ports */
    rt[d] = (gd_dock_rt){GD_DOCK_WAIT, 0, 0, 0, -1, role->docks[d].port, role->docks[d].partner_port, 0, 0};
    for (int k = 0; k < s->role.n_docks; k++)
      if (s->role.docks[k].port == role->docks[d].port &&
          s->role.docks[k].partner_port == role->docks[d].partner_port)
        rt[d] = s->dock[k];
  }
  for (int d = role->n_docks; d < GD_MAX_DOCKS; d++) rt[d] = (gd_dock_rt){GD_DOCK_WAIT, 0, 0, 0, -1, 0, 0, 0, 0};
  s->role = *role;
  memcpy(s->dock, rt, sizeof s->dock);
  s->joined = compute_joined(s);
  return GD_OK;
}
