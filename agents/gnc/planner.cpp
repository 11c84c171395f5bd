// planner.cpp — the multi-stage warm-started motion planner (planner.h):
// the pipeline (stage 1 planner_fmm.cpp, stages 2 and 3 planner_slq.cpp, on
// the map of planner_map.cpp) and the independent check.
//
// Every extern "C" entry point catches all exceptions.  No state is global;
// working memory lives in std::vectors local to each call.
#include <algorithm>
#include <cstring>
#include <new>

#include "orbit.h"
#include "planner_impl.h"

namespace pl_impl {

int params_ok(const pl_params *p) {
  if (p == nullptr) return PL_EINVAL;
  const double dv[] = {p->cell_m, p->margin_m, p->fmm_pad_m, p->n_radps, p->u_max_mps2,
                       p->w_u, p->w_track, p->w_pf, p->w_vf, p->rho0, p->rho_growth,
                       p->rho_max, p->clearance_m, p->ko_tol_m, p->tol_rel, p->goal_tol_m,
                       p->goal_tol_mps};
  for (double v : dv)
    if (!fin(v)) return PL_EPARAMS;
  if (!(p->cell_m >= 0.01 && p->cell_m <= 10.0)) return PL_EPARAMS;
  if (!(p->margin_m >= 0.0 && p->margin_m <= 100.0)) return PL_EPARAMS;
  if (!(p->fmm_pad_m >= 0.0 && p->fmm_pad_m <= 1e4)) return PL_EPARAMS;
  if (p->fmm_dilate_cells < 0 || p->fmm_dilate_cells > 4) return PL_EPARAMS;
  if (p->fmm_max_cells < 27 || p->fmm_max_cells > 200000000L) return PL_EPARAMS;
  if (!(p->n_radps >= 0.0 && p->n_radps <= 0.01)) return PL_EPARAMS;
  if (!(p->u_max_mps2 > 0.0 && p->u_max_mps2 <= 100.0)) return PL_EPARAMS;
  if (p->n_steps < 1 || p->n_steps > PL_MAX_N) return PL_EPARAMS;
  if (!(p->w_u > 0.0) || p->w_track < 0.0 || !(p->w_pf > 0.0) || !(p->w_vf > 0.0))
    return PL_EPARAMS;
  if (p->s2_max_iter < 1 || p->s2_max_iter > 100000) return PL_EPARAMS;
  if (p->s3_max_iter < 1 || p->s3_max_iter > 100000) return PL_EPARAMS;
  if (p->s3_max_outer < 1 || p->s3_max_outer > 1000) return PL_EPARAMS;
  if (!(p->rho0 > 0.0) || !(p->rho_growth > 1.0) || !(p->rho_max >= p->rho0)) return PL_EPARAMS;
  if (!(p->clearance_m >= 0.0) || p->ko_subsamples < 0 || p->ko_subsamples > 8) return PL_EPARAMS;
  if (!(p->ko_tol_m > 0.0) || !(p->tol_rel > 0.0 && p->tol_rel < 1.0)) return PL_EPARAMS;
  if (!(p->goal_tol_m > 0.0) || !(p->goal_tol_mps > 0.0)) return PL_EPARAMS;
  if (p->check_samples < 1 || p->check_samples > 1000) return PL_EPARAMS;
  return PL_OK;
}

}  // namespace pl_impl

namespace {

using namespace pl_impl;

// pl_check on a result whose inputs are checked (planner.h).  Each step is
// propagated by the closed-form forced CW solution (orbit_cw_propagate_forced),
// not by the regulator's cw_discrete, so the check is independent of the
// planner's model.
int check_impl(const pl_map &m, const pl_result &r, int S, pl_violation *first) {
  pl_violation v;
  v.step = -1;
  v.t_s = -1.0;
  v.p[0] = v.p[1] = v.p[2] = 0.0;
  v.kind = -1;
  v.dyn_err_m = 0.0;
  int ret = PL_OK;
  auto occupied = [&m](const double p[3], int *err) {
    octomap::OcTreeKey key;
    if (!key_of(m.tree(), p, key)) {
      *err = PL_ERANGE;
      return 0;
    }
    return map_occupied_key(m.tree(), key);
  };
  for (int k = 0; k < r.n && ret == PL_OK; k++) {
    for (int s = 0; s < S && ret == PL_OK; s++) {
      const double tau = r.dt_s * s / S;
      double xs[6];
      orbit_cw_propagate_forced(r.n_radps, tau, r.x[k], r.u[k], xs);
      double pl[3];
      for (int i = 0; i < 3; i++)
        pl[i] = r.x[k][i] + (r.x[k + 1][i] - r.x[k][i]) * (double)s / (double)S;
      int err = PL_OK;
      const int o1 = occupied(xs, &err);
      const int o2 = err == PL_OK ? occupied(pl, &err) : 0;
      if (err != PL_OK) return err;
      if (o1 || o2) {
        v.step = k;
        v.t_s = k * r.dt_s + tau;
        v.kind = o1 ? 0 : 1;
        std::memcpy(v.p, o1 ? xs : pl, sizeof v.p);
        ret = PL_ECOLLISION;
      }
    }
    if (ret != PL_OK) break;
    double xe[6];
    orbit_cw_propagate_forced(r.n_radps, r.dt_s, r.x[k], r.u[k], xe);
    double ep = 0.0, ev = 0.0, step = 0.0, vs = 0.0;
    for (int i = 0; i < 3; i++) {
      ep = std::max(ep, std::fabs(xe[i] - r.x[k + 1][i]));
      ev = std::max(ev, std::fabs(xe[3 + i] - r.x[k + 1][3 + i]));
      step = std::max(step, std::fabs(r.x[k + 1][i]) + std::fabs(r.x[k][i]));
      vs = std::max(vs, std::fabs(r.x[k + 1][3 + i]) + std::fabs(r.x[k][3 + i]));
    }
    v.dyn_err_m = std::max(v.dyn_err_m, ep);
    if (!(ep <= 1e-6 + 1e-9 * step) || !(ev <= 1e-6 / std::max(r.dt_s, 1.0) + 1e-9 * vs)) {
      v.step = k;
      v.t_s = (k + 1) * r.dt_s;
      v.kind = 2;
      std::memcpy(v.p, r.x[k + 1], sizeof v.p);
      ret = PL_EDYNAMICS;
    }
  }
  if (ret == PL_OK) {
    int err = PL_OK;
    octomap::OcTreeKey key;
    if (!key_of(m.tree(), r.x[r.n], key)) err = PL_ERANGE;
    if (err != PL_OK) return err;
    if (map_occupied_key(m.tree(), key)) {
      v.step = r.n;
      v.t_s = r.T_s;
      v.kind = 0;
      std::memcpy(v.p, r.x[r.n], sizeof v.p);
      ret = PL_ECOLLISION;
    }
  }
  if (first != nullptr) *first = v;
  return ret;
}

int plan_impl(const pl_map &m, const pl_params &p, const double *start, const double *goal,
              double T, int mode, pl_result &res) {
  const double t_begin = now_s();
  const int N = p.n_steps;
  const double dt = T / N;
  res.mode = mode;
  res.n = N;
  res.T_s = T;
  res.dt_s = dt;
  res.n_radps = p.n_radps;
  res.u_max_mps2 = p.u_max_mps2;
  res.map_version = m.version;
  res.check_err = PL_OK;
  res.check_t_s = -1.0;
  res.keepout_violation_m = -kInf;

  // Keep-out obstacles (docs/guidance.md, "Planner", stage 3).
  const double extra = m.margin_m + std::sqrt(3.0) * m.cell_m + p.clearance_m;
  std::vector<KoObs> obs;
  for (const pl_obstacle &o : m.obs) {
    KoObs k;
    k.kind = o.kind;
    k.a = Vec3(o.a[0], o.a[1], o.a[2]);
    k.b = o.kind == PL_CAPSULE ? Vec3(o.b[0], o.b[1], o.b[2]) : k.a;
    k.r_ko = o.radius_m + extra;
    obs.push_back(k);
  }
  const Vec3 ps(start[0], start[1], start[2]), pg(goal[0], goal[1], goal[2]);
  for (const KoObs &o : obs) {
    if (core_distance(o.kind, o.a, o.b, ps, nullptr) <= o.r_ko) return PL_ESTART;
    if (core_distance(o.kind, o.a, o.b, pg, nullptr) <= o.r_ko) return PL_EGOAL;
  }
  {
    octomap::OcTreeKey key;
    if (!key_of(m.tree(), start, key) || !key_of(m.tree(), goal, key)) return PL_ERANGE;
  }

  Slq q;
  q.init(N, dt, p.n_radps, p.ko_subsamples);
  for (int i = 0; i < 6; i++) {
    q.x0(i) = start[i];
    q.xg(i) = goal[i];
  }
  q.wu = p.w_u;
  q.wpf = p.w_pf;
  q.wvf = p.w_vf;
  q.tol_rel = p.tol_rel;
  q.obs = obs;

  std::vector<Vec3> pref;
  if (mode == PL_WARM_3STAGE) {
    // Stage 1.
    const double t0 = now_s();
    Grid g;
    FmmResult fr;
    const int e = fmm_run(m, p, ps, pg, false, g, fr);
    res.fmm_cells = g.ncell;
    res.stage[0].ran = 1;
    res.stage[0].time_s = now_s() - t0;
    if (e != PL_OK) {
      res.total_time_s = now_s() - t_begin;
      return e;
    }
    res.stage[0].converged = 1;
    res.stage[0].cost = fr.path_len;
    res.path_len_m = fr.path_len;
    // Time parametrisation s/L = 3 tau^2 - 2 tau^3 over T.
    const std::vector<Vec3> &P = fr.path;
    std::vector<double> s(P.size(), 0.0);
    for (size_t i = 1; i < P.size(); i++) s[i] = s[i - 1] + (P[i] - P[i - 1]).norm();
    const double L = s.back();
    pref.resize((size_t)N + 1);
    size_t seg = 0;
    for (int k = 0; k <= N; k++) {
      const double tau = (double)k / N;
      const double sk = L * tau * tau * (3.0 - 2.0 * tau);
      while (seg + 2 < P.size() && s[seg + 1] < sk) seg++;
      const double ds = s[seg + 1] - s[seg];
      const double w = ds > 0.0 ? std::min(1.0, std::max(0.0, (sk - s[seg]) / ds)) : 0.0;
      pref[(size_t)k] = P[seg] + w * (P[seg + 1] - P[seg]);
    }
    pref[0] = ps;
    pref[(size_t)N] = pg;
    // Initial controls: finite differences minus the CW terms.
    std::vector<Vec3> vref((size_t)N + 1);
    vref[0] = Vec3(start[3], start[4], start[5]);
    vref[(size_t)N] = Vec3(goal[3], goal[4], goal[5]);
    for (int k = 1; k < N; k++)
      vref[(size_t)k] = (pref[(size_t)k + 1] - pref[(size_t)k - 1]) / (2.0 * dt);
    for (int k = 0; k < N; k++) {
      Vec6 xk;
      xk << pref[(size_t)k], vref[(size_t)k];
      q.u[(size_t)k] = (vref[(size_t)k + 1] - vref[(size_t)k]) / dt - cw_accel(p.n_radps, xk);
    }
    // Stage 2.
    const double t1 = now_s();
    q.pref = &pref;
    q.wtrack = p.w_track;
    q.limited = false;
    q.al = false;
    q.iters = q.passes = 0;
    int conv = 0;
    const int e2 = q.solve(p.s2_max_iter, &conv);
    res.stage[1].ran = 1;
    res.stage[1].time_s = now_s() - t1;
    res.stage[1].iterations = q.iters;
    res.stage[1].passes = q.passes;
    if (e2 != PL_OK) {
      res.total_time_s = now_s() - t_begin;
      return e2;
    }
    double J2, Ja;
    q.cost(q.x, q.u, &J2, &Ja);
    res.stage[1].cost = J2;
    res.stage[1].converged = conv;
    // Project the stage-2 plan into the thrust box with its own feedback
    // (u = clamp(u2 + K (x - x2))): an open-loop clamp would let the state
    // drift off the path wherever the box cuts the controls.
    {
      Vec6 xk = q.x0;
      for (int k = 0; k < N; k++) {
        const Vec3 uk = (q.u[(size_t)k] + q.K[(size_t)k] * (xk - q.x[(size_t)k]))
                            .cwiseMax(-p.u_max_mps2)
                            .cwiseMin(p.u_max_mps2);
        q.un[(size_t)k] = uk;
        xk = q.A * xk + q.B * uk;
      }
      q.u.swap(q.un);
    }
  } else {
    for (int k = 0; k < N; k++) q.u[(size_t)k] = Vec3::Zero();
  }

  // Stage 3.
  const double t3 = now_s();
  q.pref = nullptr;
  q.wtrack = 0.0;
  q.limited = true;
  q.umax = p.u_max_mps2;
  q.iters = q.passes = 0;
  q.al = !obs.empty();
  const double Js = 0.5 * p.u_max_mps2 * p.u_max_mps2 * T;
  q.rho = p.rho0 * Js;
  const size_t nc = (size_t)(N + 1) * (size_t)(p.ko_subsamples + 1) * obs.size();
  q.lam.assign(nc, 0.0);
  std::vector<double> gv(nc, 0.0);
  int conv = 0, outer = 0, converged = 0;
  double prev = kInf;
  for (;;) {
    const int budget = p.s3_max_iter - q.passes;
    if (budget <= 0) break;
    const int e3 = q.solve(budget, &conv);
    if (e3 != PL_OK) {
      res.stage[2].ran = 1;
      res.total_time_s = now_s() - t_begin;
      return e3;
    }
    q.rollout(q.u, q.x);
    const double viol = q.al ? q.violation(q.x, q.u, &gv) : -kInf;
    if (conv && viol <= p.ko_tol_m) {
      converged = 1;
      break;
    }
    if (!q.al || outer >= p.s3_max_outer) break;
    for (size_t i = 0; i < nc; i++) q.lam[i] = std::max(0.0, q.lam[i] + q.rho * gv[i]);
    if (viol > 0.25 * prev) q.rho = std::min(q.rho * p.rho_growth, p.rho_max * Js);
    prev = viol;
    outer++;
  }
  res.stage[2].ran = 1;
  res.stage[2].iterations = q.iters;
  res.stage[2].passes = q.passes;
  res.stage[2].outer = outer;
  res.stage[2].converged = converged;
  res.stage[2].time_s = now_s() - t3;

  // Result.
  for (int k = 0; k <= N; k++)
    for (int i = 0; i < 6; i++) res.x[k][i] = q.x[(size_t)k](i);
  double effort = 0.0, dv = 0.0, umx = 0.0;
  for (int k = 0; k < N; k++) {
    for (int i = 0; i < 3; i++) {
      res.u[k][i] = q.u[(size_t)k](i);
      umx = std::max(umx, std::fabs(res.u[k][i]));
    }
    effort += 0.5 * p.w_u * dt * q.u[(size_t)k].squaredNorm();
    dv += q.u[(size_t)k].norm() * dt;
  }
  if (!q.x[(size_t)N].allFinite()) return PL_ENUMERIC;
  double J, Ja;
  q.cost(q.x, q.u, &J, &Ja);
  res.stage[2].cost = J;
  res.cost = J;
  res.effort = effort;
  res.delta_v_mps = dv;
  res.max_u_mps2 = umx;
  res.thrust_violation = (umx - p.u_max_mps2) / p.u_max_mps2;
  res.keepout_violation_m = obs.empty() ? -kInf : q.violation(q.x, q.u, nullptr);
  const Vec6 e = q.x[(size_t)N] - q.xg;
  res.goal_err_m = e.head<3>().norm();
  res.goal_err_mps = e.tail<3>().norm();
  res.converged = converged;
  pl_violation v;
  res.check_err = check_impl(m, res, p.check_samples, &v);
  res.check_t_s = v.t_s;
  res.success = converged && res.thrust_violation <= 1e-9 &&
                (obs.empty() || res.keepout_violation_m <= p.ko_tol_m) &&
                res.goal_err_m <= p.goal_tol_m && res.goal_err_mps <= p.goal_tol_mps &&
                res.check_err == PL_OK;
  res.total_time_s = now_s() - t_begin;
  return PL_OK;
}

}  // namespace

extern "C" {

const char *pl_strerror(int err) {
  switch (err) {
#define PL_STR_(name, val, str) \
  case (val):                   \
    return (str);
    PL_ERRNO_MAP(PL_STR_)
#undef PL_STR_
    default:
      return "unknown planner error";
  }
}

void pl_default_params(pl_params *p) {
  if (p == nullptr) return;
  std::memset(p, 0, sizeof *p);
  p->cell_m = 0.5;
  p->margin_m = PL_BUS_RADIUS_M + 0.5;
  p->fmm_pad_m = 6.0;
  p->fmm_dilate_cells = 1;
  p->fmm_max_cells = 2000000;
  p->n_radps = 1.107e-3;
  p->u_max_mps2 = PL_U_MAX_DEFAULT_MPS2;
  p->n_steps = 100;
  p->w_u = 1.0;
  p->w_track = 1e-4;
  p->w_pf = 10.0;
  p->w_vf = 1e4;
  p->s2_max_iter = 10;
  p->s3_max_iter = 300;
  p->s3_max_outer = 12;
  p->rho0 = 1.0;
  p->rho_growth = 10.0;
  p->rho_max = 1e9;
  p->clearance_m = 0.1;
  p->ko_subsamples = 1;
  p->ko_tol_m = 1e-3;
  p->tol_rel = 1e-7;
  p->goal_tol_m = 0.01;
  p->goal_tol_mps = 1e-3;
  p->check_samples = 10;
}

int pl_params_check(const pl_params *p) {
  try {
    return params_ok(p);
  } catch (...) {
    return PL_EINTERNAL;
  }
}

int pl_plan(const pl_map *map, const pl_params *p, const double start[6], const double goal[6],
            double T_s, int mode, pl_result *result) {
  if (map == nullptr || p == nullptr || start == nullptr || goal == nullptr || result == nullptr)
    return PL_EINVAL;
  try {
    std::memset(result, 0, sizeof *result);
    result->check_t_s = -1.0;
    const int e = params_ok(p);
    if (e != PL_OK) return e;
    if (p->cell_m != map->cell_m || p->margin_m != map->margin_m) return PL_EMAPPARAMS;
    if (!finn(start, 6) || !finn(goal, 6) || !fin(T_s)) return PL_ENONFINITE;
    if (mode != PL_WARM_3STAGE && mode != PL_COLD_STAGE3) return PL_EINVAL;
    if (!(T_s > 0.0 && T_s <= 1e6 && T_s / p->n_steps >= 1e-3)) return PL_EINVAL;
    for (int i = 0; i < 6; i++)
      if (std::fabs(start[i]) > 1e5 || std::fabs(goal[i]) > 1e5) return PL_EINVAL;
    return plan_impl(*map, *p, start, goal, T_s, mode, *result);
  } catch (const std::bad_alloc &) {
    return PL_ENOMEM;
  } catch (...) {
    return PL_EINTERNAL;
  }
}

int pl_plan_stale(const pl_map *map, const pl_result *result) {
  if (map == nullptr || result == nullptr) return PL_EINVAL;
  return map->version != result->map_version ? 1 : 0;
}

int pl_check(const pl_map *map, const pl_result *result, int samples_per_step,
             pl_violation *first) {
  if (map == nullptr || result == nullptr || samples_per_step < 1 || samples_per_step > 100000)
    return PL_EINVAL;
  if (result->n < 1 || result->n > PL_MAX_N || !(result->dt_s > 0.0) || !fin(result->dt_s) ||
      !fin(result->n_radps) || result->n_radps < 0.0)
    return PL_EINVAL;
  try {
    for (int k = 0; k <= result->n; k++)
      if (!finn(result->x[k], 6) || (k < result->n && !finn(result->u[k], 3)))
        return PL_ENONFINITE;
    return check_impl(*map, *result, samples_per_step, first);
  } catch (...) {
    return PL_EINTERNAL;
  }
}

}  // extern "C"
