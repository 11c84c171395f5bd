/* transit.c — planner-flown transits (transit.h). */
#include "transit.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "ehs_geom.h"
#include "orbit.h"

const char *tr_strerror(int err) {
  switch (err) {
#define TR_STR_(name, val, str) \
  case (val):                   \
    return (str);
    TR_ERRNO_MAP(TR_STR_)
#undef TR_STR_
    default:
      return "unknown transit error";
  }
}

static int tr_finite(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* ---- params --------------------------------------------------------------- */

void tr_default_params(tr_params *p, double n_radps, double u_max_mps2) {
  if (p == NULL) return;
  memset(p, 0, sizeof *p);
  pl_default_params(&p->pl);
  p->pl.n_radps = n_radps;
  p->pl.u_max_mps2 = u_max_mps2;
  p->dt_s = 4.0;
  p->n_steps_min = 10;
  p->n_steps_max = 100;
  p->replan_move_m = 1.0;
  p->boom_radius_m = 0.05;
  p->deploy_tip_m = 0.3;
  p->max_replans = 20;
  p->min_T_s = 30.0;
  /* Folded tip (ehs_geom.h: the contact point at C + (x - x_folded/2) d with
   * x = x_folded, d = x_M): C + x_folded/2 x_M.  C as the orchestrator's
   * veh_ehs_box_centre with the Table I sizes (bus 246.3 mm along x, box
   * 200 mm out of the face, 122.51 mm along y). */
  ehs_geom g;
  ehs_geom_default(&g);
  const double half_fold = 0.5 * ehs_x_folded(&g);
  const double bus_x = 0.2463, box_x = 0.200, box_y = 0.12251;
  for (int port = 0; port < TR_MAX_PORTS; port++) {
    const double sx = port < 2 ? 1.0 : -1.0, sy = (port % 2) == 0 ? 1.0 : -1.0;
    p->tip_folded_B[port][0] = sx * (0.5 * bus_x + 0.5 * box_x + half_fold);
    p->tip_folded_B[port][1] = sy * 0.5 * box_y;
    p->tip_folded_B[port][2] = 0.0;
  }
}

int tr_params_check(const tr_params *p) {
  if (p == NULL) return TR_EINVAL;
  if (pl_params_check(&p->pl) != PL_OK) return TR_EPARAMS;
  if (!(isfinite(p->dt_s) && p->dt_s > 0.0)) return TR_EPARAMS;
  if (p->n_steps_min < 1 || p->n_steps_max < p->n_steps_min || p->n_steps_max > PL_MAX_N)
    return TR_EPARAMS;
  if (!(isfinite(p->replan_move_m) && p->replan_move_m > 0.0)) return TR_EPARAMS;
  if (!(isfinite(p->boom_radius_m) && p->boom_radius_m >= 0.0 && p->boom_radius_m <= 10.0))
    return TR_EPARAMS;
  if (!(isfinite(p->deploy_tip_m) && p->deploy_tip_m > 0.0)) return TR_EPARAMS;
  if (!tr_finite(&p->tip_folded_B[0][0], 3 * TR_MAX_PORTS)) return TR_EPARAMS;
  if (p->max_replans < 0) return TR_EPARAMS;
  if (!(isfinite(p->min_T_s) && p->min_T_s > 0.0 && p->min_T_s <= 1e6)) return TR_EPARAMS;
  return TR_OK;
}

/* ---- obstacles ------------------------------------------------------------ */

int tr_obstacles_from(const tr_params *p, const tr_partner *partners, int n_partners,
                      pl_obstacle *obs, int cap, int *n_obs) {
  if (p == NULL || n_obs == NULL || n_partners < 0 || cap < 0 ||
      (n_partners > 0 && partners == NULL) || (cap > 0 && obs == NULL))
    return TR_EINVAL;
  *n_obs = 0;
  if (tr_params_check(p) != TR_OK) return TR_EPARAMS;
  const int lim = cap < PL_MAX_OBSTACLES ? cap : PL_MAX_OBSTACLES;
  /* Validate everything first: on error nothing is written. */
  for (int i = 0; i < n_partners; i++) {
    const tr_partner *q = &partners[i];
    if (!q->valid) continue;
    if (q->n_ports < 0 || q->n_ports > TR_MAX_PORTS) return TR_EINVAL;
    if (!tr_finite(q->r_LVLH, 3) || !tr_finite(q->q_LVLH_B, 4) ||
        !tr_finite(&q->tip_LVLH[0][0], 3 * q->n_ports))
      return TR_ENONFINITE;
    const double qn = sqrt(q->q_LVLH_B[0] * q->q_LVLH_B[0] + q->q_LVLH_B[1] * q->q_LVLH_B[1] +
                           q->q_LVLH_B[2] * q->q_LVLH_B[2] + q->q_LVLH_B[3] * q->q_LVLH_B[3]);
    if (!(qn > 1e-6)) return TR_EINVAL;
  }
  int k = 0;
  for (int i = 0; i < n_partners; i++) {
    const tr_partner *q = &partners[i];
    if (!q->valid) continue;
    if (k < lim) {
      pl_obstacle *o = &obs[k];
      memset(o, 0, sizeof *o);
      o->kind = PL_SPHERE;
      memcpy(o->a, q->r_LVLH, sizeof o->a);
      o->radius_m = PL_BUS_FOLDED_RADIUS_M;
    }
    k++;
    double qq[4];
    memcpy(qq, q->q_LVLH_B, sizeof qq);
    att_quat_normalize(qq);
    for (int port = 0; port < q->n_ports; port++) {
      double f[3], d_fold[3], d_bus[3];
      att_rotate(qq, p->tip_folded_B[port], f); /* body -> LVLH */
      for (int j = 0; j < 3; j++) {
        d_fold[j] = q->tip_LVLH[port][j] - (q->r_LVLH[j] + f[j]);
        d_bus[j] = q->tip_LVLH[port][j] - q->r_LVLH[j];
      }
      if (!(vec_norm(d_fold) > p->deploy_tip_m || vec_norm(d_bus) > PL_BUS_FOLDED_RADIUS_M))
        continue;
      if (k < lim) {
        pl_obstacle *o = &obs[k];
        memset(o, 0, sizeof *o);
        o->kind = PL_CAPSULE;
        memcpy(o->a, q->r_LVLH, sizeof o->a);
        memcpy(o->b, q->tip_LVLH[port], sizeof o->b);
        o->radius_m = p->boom_radius_m;
      }
      k++;
    }
  }
  *n_obs = k;
  return k > lim ? TR_ETOOMANY : TR_OK;
}

/* ---- CW closed form ------------------------------------------------------- */

/* Distance of p from an obstacle's core (point or segment a-b). */
static double tr_core_dist(const pl_obstacle *o, const double p[3]) {
  double d[3];
  if (o->kind == PL_CAPSULE) {
    double ab[3], ap[3];
    for (int i = 0; i < 3; i++) {
      ab[i] = o->b[i] - o->a[i];
      ap[i] = p[i] - o->a[i];
    }
    const double l2 = vec_dot(ab, ab);
    double s = l2 > 0.0 ? vec_dot(ap, ab) / l2 : 0.0;
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    for (int i = 0; i < 3; i++) d[i] = ap[i] - s * ab[i];
  } else {
    for (int i = 0; i < 3; i++) d[i] = p[i] - o->a[i];
  }
  return vec_norm(d);
}

/* max over S instants per step of r + margin - |p - core| (transit.h). */
static double tr_keepout(const pl_result *r, const pl_obstacle *obs, int n_obs, double margin,
                         int S) {
  double worst = -INFINITY;
  if (n_obs == 0) return worst;
  for (int k = 0; k <= r->n; k++) {
    const int ns = k < r->n ? S : 1;
    for (int s = 0; s < ns; s++) {
      double x[6];
      if (k < r->n)
        orbit_cw_propagate_forced(r->n_radps, r->dt_s * s / S, r->x[k], r->u[k], x);
      else
        memcpy(x, r->x[k], sizeof x);
      for (int j = 0; j < n_obs; j++) {
        const double v = obs[j].radius_m + margin - tr_core_dist(&obs[j], x);
        if (v > worst) worst = v;
      }
    }
  }
  return worst;
}

/* ---- state ---------------------------------------------------------------- */

static void tr_clear(tr_state *s) {
  s->cur = 0;
  memset(s->goal, 0, sizeof s->goal);
  s->q_hold[0] = 1.0;
  s->q_hold[1] = s->q_hold[2] = s->q_hold[3] = 0.0;
  s->t0_ns = s->t_end_ns = 0;
  s->n_map_obs = 0;
  s->checked_version = 0;
  memset(&s->info, 0, sizeof s->info);
  s->info.check_err = PL_OK;
  s->info.keepout_violation_m = -INFINITY;
}

int tr_init(tr_state *s, const tr_params *params) {
  if (s == NULL) return TR_EINVAL;
  memset(s, 0, sizeof *s);
  tr_clear(s);
  const int e = tr_params_check(params);
  if (e != TR_OK) return e;
  s->cell_m = params->pl.cell_m;
  s->margin_m = params->pl.margin_m;
  s->res[0] = malloc(sizeof(pl_result));
  s->res[1] = malloc(sizeof(pl_result));
  int em = (s->res[0] == NULL || s->res[1] == NULL) ? PL_ENOMEM : PL_OK;
  if (em == PL_OK) em = pl_map_create(&s->map, &params->pl);
  if (em == PL_OK) em = pl_map_create(&s->free_map, &params->pl);
  if (em != PL_OK) {
    tr_fini(s);
    return em == PL_ENOMEM ? TR_ENOMEM : TR_EPARAMS;
  }
  memset(s->res[0], 0, sizeof(pl_result));
  memset(s->res[1], 0, sizeof(pl_result));
  return TR_OK;
}

void tr_reset(tr_state *s) {
  if (s == NULL) return;
  if (s->map != NULL) (void)pl_map_set_obstacles(s->map, NULL, 0);
  tr_clear(s);
  s->info.map_version = pl_map_version(s->map);
}

void tr_fini(tr_state *s) {
  if (s == NULL) return;
  pl_map_destroy(s->map);
  pl_map_destroy(s->free_map);
  free(s->res[0]);
  free(s->res[1]);
  s->map = s->free_map = NULL;
  s->res[0] = s->res[1] = NULL;
  s->info.have_plan = 0;
}

static int tr_ready(const tr_state *s, const tr_params *p) {
  if (s == NULL || p == NULL) return TR_EINVAL;
  if (s->map == NULL || s->free_map == NULL || s->res[0] == NULL || s->res[1] == NULL)
    return TR_EINVAL;
  if (tr_params_check(p) != TR_OK) return TR_EPARAMS;
  if (p->pl.cell_m != s->cell_m || p->pl.margin_m != s->margin_m) return TR_EPARAMS;
  return TR_OK;
}

/* Obstacle list valid for pl_map_set_obstacles. */
static int tr_check_obs(const pl_obstacle *obs, int n) {
  if (n < 0 || n > PL_MAX_OBSTACLES || (n > 0 && obs == NULL)) return TR_EINVAL;
  for (int i = 0; i < n; i++) {
    if (obs[i].kind != PL_SPHERE && obs[i].kind != PL_CAPSULE) return TR_EINVAL;
    if (!tr_finite(obs[i].a, 3) || !isfinite(obs[i].radius_m) ||
        (obs[i].kind == PL_CAPSULE && !tr_finite(obs[i].b, 3)))
      return TR_ENONFINITE;
    if (obs[i].radius_m < 0.0) return TR_EINVAL;
  }
  return TR_OK;
}

static int tr_map_err(int e) {
  switch (e) {
    case PL_OK: return TR_OK;
    case PL_ENONFINITE: return TR_ENONFINITE;
    case PL_ENOMEM: return TR_ENOMEM;
    default: return TR_EINVAL;
  }
}

static int tr_n_steps(const tr_params *p, double T) {
  const double q = ceil(T / p->dt_s);
  if (!(q < (double)p->n_steps_max)) return p->n_steps_max;
  const int n = (int)q;
  return n < p->n_steps_min ? p->n_steps_min : n;
}

static int64_t tr_ns_of(double T_s) { return (int64_t)llround(T_s * 1e9); }

/* Plan from x0 to s->goal in T into the scratch buffer res[1 - cur] with the
 * fallback policy of transit.h; on 0 or TR_EFALLBACK the new plan is flown
 * from t_ns.  TR_EPLANNER leaves the plan flown as it was. */
static int tr_plan_now(tr_state *s, const tr_params *p, int64_t t_ns, const double x0[6],
                       double T) {
  pl_result *r = s->res[1 - s->cur];
  pl_params pp = p->pl;
  pp.n_steps = tr_n_steps(p, T);
  tr_info *inf = &s->info;
  const int e = pl_plan(s->map, &pp, x0, s->goal, T, PL_WARM_3STAGE, r);
  inf->pl_err = e;
  inf->plan_success = e == PL_OK && r->success;
  inf->fb_err = PL_OK;
  inf->last_plan_time_s = r->total_time_s;
  int fb;
  if (e == PL_OK && r->success) {
    fb = TR_FB_NONE;
  } else if (e == PL_OK && r->check_err == PL_OK && r->thrust_violation <= 1e-9 &&
             r->goal_err_m <= pp.goal_tol_m && r->goal_err_mps <= pp.goal_tol_mps) {
    fb = TR_FB_UNCONVERGED;
  } else if (e == PL_EINVAL || e == PL_ENONFINITE || e == PL_EPARAMS || e == PL_EMAPPARAMS) {
    return TR_EPLANNER; /* inputs were checked: not expected */
  } else {
    const int e2 = pl_plan(s->free_map, &pp, x0, s->goal, T, PL_COLD_STAGE3, r);
    inf->fb_err = e2;
    inf->last_plan_time_s += r->total_time_s;
    if (e2 != PL_OK) return TR_EPLANNER;
    fb = TR_FB_FREE;
  }
  /* Fly it. */
  s->cur = 1 - s->cur;
  s->t0_ns = t_ns;
  s->t_end_ns = t_ns + tr_ns_of(T);
  s->checked_version = pl_map_version(s->map);
  inf->have_plan = 1;
  inf->fallback = fb;
  inf->check_err = fb == TR_FB_FREE ? pl_check(s->map, r, pp.check_samples, NULL) : r->check_err;
  inf->keepout_violation_m = tr_keepout(r, s->map_obs, s->n_map_obs, s->margin_m, pp.check_samples);
  inf->goal_err_m = r->goal_err_m;
  inf->goal_err_mps = r->goal_err_mps;
  inf->n_steps = r->n;
  inf->T_s = r->T_s;
  inf->map_version = pl_map_version(s->map);
  inf->plan_map_version = inf->map_version;
  inf->goal_blocked = 0;
  return fb == TR_FB_NONE ? TR_OK : TR_EFALLBACK;
}

int tr_start(tr_state *s, const tr_params *params, int64_t t_ns, const double x0[6],
             const double goal[6], double T_s, const double q_hold[4], const pl_obstacle *obs,
             int n) {
  int e = tr_ready(s, params);
  if (e != TR_OK) return e;
  if (x0 == NULL || goal == NULL) return TR_EINVAL;
  if (!tr_finite(x0, 6) || !tr_finite(goal, 6) || !isfinite(T_s)) return TR_ENONFINITE;
  if (q_hold != NULL && !tr_finite(q_hold, 4)) return TR_ENONFINITE;
  if (goal[3] != 0.0 || goal[4] != 0.0 || goal[5] != 0.0) return TR_EINVAL;
  const int N = tr_n_steps(params, T_s > 0.0 ? T_s : 1.0);
  if (!(T_s > 0.0 && T_s <= 1e6 && T_s / N >= 1e-3)) return TR_EINVAL;
  for (int i = 0; i < 6; i++)
    if (fabs(x0[i]) > 1e5 || fabs(goal[i]) > 1e5) return TR_EINVAL;
  double qh[4] = {1.0, 0.0, 0.0, 0.0};
  if (q_hold != NULL) {
    memcpy(qh, q_hold, sizeof qh);
    if (!(vec_norm(qh + 1) > 0.0 || qh[0] != 0.0)) return TR_EINVAL;
    att_quat_normalize(qh);
  }
  e = tr_check_obs(obs, n);
  if (e != TR_OK) return e;
  e = pl_map_set_obstacles(s->map, obs, n);
  if (e != PL_OK) return tr_map_err(e);
  if (n > 0) memcpy(s->map_obs, obs, sizeof(pl_obstacle) * (size_t)n);
  s->n_map_obs = n;

  /* A new transit. */
  memcpy(s->goal, goal, sizeof s->goal);
  memcpy(s->q_hold, qh, sizeof qh);
  s->info.n_replans = s->info.n_refused = s->info.n_rebuilds = s->info.n_checks = 0;
  s->info.have_plan = 0;
  s->info.map_version = pl_map_version(s->map);
  e = tr_plan_now(s, params, t_ns, x0, T_s);
  if (e == TR_EPLANNER) s->info.have_plan = 0;
  return e;
}

int tr_ref(const tr_state *s, int64_t t_ns, traj_ref *out) {
  if (s == NULL || out == NULL || s->res[0] == NULL || s->res[1] == NULL) return TR_EINVAL;
  if (!s->info.have_plan) return TR_ENOPLAN;
  const pl_result *r = s->res[s->cur];
  const double n = r->n_radps;
  memcpy(out->q, s->q_hold, sizeof out->q);
  for (int i = 0; i < 3; i++) out->w_B[i] = out->dw_B[i] = 0.0;
  if (t_ns >= s->t_end_ns) {
    /* The goal at rest and the thrust that holds it (transit.h). */
    memcpy(out->p, s->goal, sizeof out->p);
    out->v[0] = out->v[1] = out->v[2] = 0.0;
    out->a[0] = -3.0 * n * n * s->goal[0];
    out->a[1] = 0.0;
    out->a[2] = n * n * s->goal[2];
    out->done = 1;
    return TR_OK;
  }
  double tau = t_ns > s->t0_ns ? (double)(t_ns - s->t0_ns) * 1e-9 : 0.0; /* [s] */
  int k = (int)floor(tau / r->dt_s);
  if (k > r->n - 1) k = r->n - 1;
  if (k < 0) k = 0;
  tau -= k * r->dt_s;
  if (tau < 0.0) tau = 0.0;
  double x[6];
  orbit_cw_propagate_forced(n, tau, r->x[k], r->u[k], x);
  memcpy(out->p, x, sizeof out->p);
  memcpy(out->v, x + 3, sizeof out->v);
  memcpy(out->a, r->u[k], sizeof out->a);
  out->done = 0;
  assert(tr_finite(out->p, 3) && tr_finite(out->v, 3) && tr_finite(out->a, 3));
  return TR_OK;
}

/* Largest displacement of o from m (end points and radius), or INFINITY when
 * the kinds differ. */
static double tr_moved(const pl_obstacle *o, const pl_obstacle *m) {
  if (o->kind != m->kind) return INFINITY;
  double da[3], db[3];
  for (int i = 0; i < 3; i++) {
    da[i] = o->a[i] - m->a[i];
    db[i] = o->b[i] - m->b[i];
  }
  double d = vec_norm(da);
  if (o->kind == PL_CAPSULE) {
    const double e = vec_norm(db);
    if (e > d) d = e;
  }
  const double dr = fabs(o->radius_m - m->radius_m);
  return dr > d ? dr : d;
}

int tr_update(tr_state *s, const tr_params *params, int64_t t_ns, const double x_now[6],
              const pl_obstacle *obs, int n) {
  int e = tr_ready(s, params);
  if (e != TR_OK) return e;
  if (x_now == NULL) return TR_EINVAL;
  if (!tr_finite(x_now, 6)) return TR_ENONFINITE;
  e = tr_check_obs(obs, n);
  if (e != TR_OK) return e;
  if (!s->info.have_plan) return TR_ENOPLAN;
  tr_info *inf = &s->info;

  /* 1. Rebuild the map when the swarm moved. */
  int rebuild = n != s->n_map_obs;
  for (int i = 0; i < n && !rebuild; i++)
    rebuild = !(tr_moved(&obs[i], &s->map_obs[i]) <= params->replan_move_m);
  if (rebuild) {
    e = pl_map_set_obstacles(s->map, obs, n);
    if (e != PL_OK) return tr_map_err(e);
    if (n > 0) memcpy(s->map_obs, obs, sizeof(pl_obstacle) * (size_t)n);
    s->n_map_obs = n;
    inf->n_rebuilds++;
    inf->map_version = pl_map_version(s->map);
  }
  if (pl_map_version(s->map) == s->checked_version) return 0;

  /* 2. After the end: nothing to replan. */
  const pl_result *r = s->res[s->cur];
  if (t_ns >= s->t_end_ns) {
    inf->goal_blocked = pl_map_occupied(s->map, s->goal) == 1;
    s->checked_version = inf->plan_map_version = pl_map_version(s->map);
    return 0;
  }

  /* 3. The remaining plan from knot k (at or before t) on the new map. */
  double tau = t_ns > s->t0_ns ? (double)(t_ns - s->t0_ns) * 1e-9 : 0.0;
  int k = (int)floor(tau / r->dt_s);
  if (k > r->n - 1) k = r->n - 1;
  if (k < 0) k = 0;
  pl_result *q = s->res[1 - s->cur];
  q->n = r->n - k;
  q->dt_s = r->dt_s;
  q->T_s = r->dt_s * q->n;
  q->n_radps = r->n_radps;
  q->u_max_mps2 = r->u_max_mps2;
  memcpy(q->x[0], r->x[k], sizeof(double) * 6 * (size_t)(q->n + 1));
  memcpy(q->u[0], r->u[k], sizeof(double) * 3 * (size_t)q->n);
  const int ce = pl_check(s->map, q, params->pl.check_samples, NULL);
  inf->n_checks++;
  inf->check_err = ce;
  inf->keepout_violation_m =
      tr_keepout(q, s->map_obs, s->n_map_obs, s->margin_m, params->pl.check_samples);
  if (ce == PL_OK) {
    s->checked_version = inf->plan_map_version = pl_map_version(s->map);
    return 0;
  }

  /* 4. Replan from x_now (a check that could not be made, e.g. PL_ERANGE,
   * counts as a collision). */
  if (inf->n_replans >= params->max_replans) {
    inf->n_refused++;
    return TR_EBUDGET;
  }
  double T = (double)(s->t_end_ns - t_ns) * 1e-9;
  if (T < params->min_T_s) T = params->min_T_s;
  inf->n_replans++;
  e = tr_plan_now(s, params, t_ns, x_now, T);
  if (e == TR_OK) return 1;
  return e;
}

int tr_get_info(const tr_state *s, tr_info *info) {
  if (s == NULL || info == NULL) return TR_EINVAL;
  *info = s->info;
  return TR_OK;
}

const pl_result *tr_plan(const tr_state *s) {
  if (s == NULL || !s->info.have_plan || s->res[s->cur] == NULL) return NULL;
  return s->res[s->cur];
}

int64_t tr_plan_t0_ns(const tr_state *s) {
  return (s == NULL || !s->info.have_plan) ? 0 : s->t0_ns;
}
