// ehs_mpc.cpp — condensed LTV MPC of the EHS extension on Eigen 3 (ehs_mpc.h).
//
// Condensing: with e_j = s_j - r_j stacked over j = 1..H (2H rows),
//     e = f + Gam z,   f = Phi s0 + Gam d - r,
// Gam's block (j, i < j) = A^(j-1-i) B = [dt^2 (j - i - 1/2); dt].  Then
//     J(z) = (Gam z + f)' Qb (Gam z + f) + dt w_a |z - a_t|^2,  a_t = a_ref - d
//          = 1/2 z' Hs z + g' z + c0
//     Hs = 2 (Gam' Qb Gam + dt w_a I),  g = 2 (Gam' Qb f - dt w_a a_t),
//     c0 = f' Qb f + dt w_a |a_t|^2
// with Qb = blockdiag(dt diag(w_x, w_v) for j < H, P for j = H).  Hs is
// fixed (the LTV gains b_j only scale the box, ehs_mpc.h), so Gam, Gam' Qb,
// Hs, Hs^-1 and L = lambda_max(Hs) are computed once in create.
//
// No allocation in ehs_mpc_solve: every vector lives in the workspace,
// products are written with noalias() into it.  Debug builds check that
// with Eigen's runtime malloc guard (EIGEN_RUNTIME_NO_MALLOC).
#ifndef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "ehs_mpc.h"

#include <Eigen/Dense>
#include <cmath>
#include <new>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Guard for the no-allocation invariant of the solve (debug builds only).
struct NoMallocScope {
  NoMallocScope() { set(false); }
  ~NoMallocScope() { set(true); }
  NoMallocScope(const NoMallocScope &) = delete;
  NoMallocScope &operator=(const NoMallocScope &) = delete;
  static void set(bool allowed) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(allowed);
#else
    (void)allowed;
#endif
  }
};

// 1/2 x'Hx + g'x, with tmp = H x as scratch.
double qp_objective(const MatrixXd &H, const VectorXd &g, const VectorXd &x, VectorXd &tmp) {
  tmp.noalias() = H * x;
  return 0.5 * x.dot(tmp) + g.dot(x);
}

// FISTA (Beck & Teboulle 2009) on the box lo <= x <= hi with step 1/L and
// the gradient restart of O'Donoghue & Candes (2015): when the momentum
// points uphill ((y - x_new).(x_new - x_old) > 0) it is dropped.  x holds the
// (feasible) start and returns the last iterate; xo, y, grad are scratch.
void fista(const MatrixXd &H, const VectorXd &g, const VectorXd &lo, const VectorXd &hi, double L,
           int iterations, VectorXd &x, VectorXd &xo, VectorXd &y, VectorXd &grad) {
  const double step = 1.0 / L;
  y = x;
  double t = 1.0;
  for (int k = 0; k < iterations; k++) {
    grad.noalias() = H * y;
    grad += g;
    xo = x;
    x = (y - step * grad).cwiseMax(lo).cwiseMin(hi);
    if ((y - x).dot(x - xo) > 0.0) {
      t = 1.0;
      y = x;
      continue;
    }
    const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    y = x + ((t - 1.0) / tn) * (x - xo);
    t = tn;
  }
}

bool is_fin(double v) { return std::isfinite(v); }

}  // namespace

struct ehs_mpc {
  int H = 0, iterations = 0;
  double dt = 0.0, wa_dt = 0.0, L = 0.0;
  MatrixXd Gam;   // 2H x H
  MatrixXd Qb;    // 2H x 2H
  MatrixXd GtQ;   // H x 2H: Gam' Qb
  MatrixXd Hs;    // H x H
  MatrixXd Hinv;  // H x H
  VectorXd f, Qf;                     // 2H
  VectorXd g, a_t, dv, b, lo, hi;     // H
  VectorXd z, zprev, zunc, zw, xo, y, grad, tmp;  // H
  double c0 = 0.0, u_max = 0.0;
  bool warm = false, solved = false;
};

extern "C" {

int ehs_mpc_create(ehs_mpc **out, const ehs_mpc_config *cfg) {
  if (out == nullptr) return EHS_MPC_EINVAL;
  *out = nullptr;
  if (cfg == nullptr || cfg->horizon < 1 || cfg->iterations < 1 || !(cfg->dt > 0.0) ||
      !is_fin(cfg->dt) || !(cfg->w_x >= 0.0) || !(cfg->w_v >= 0.0) || !(cfg->w_a > 0.0) ||
      !is_fin(cfg->w_x + cfg->w_v + cfg->w_a + cfg->p_xx + cfg->p_xv + cfg->p_vv) ||
      cfg->p_xx < 0.0 || cfg->p_vv < 0.0 || cfg->p_xv * cfg->p_xv > cfg->p_xx * cfg->p_vv)
    return EHS_MPC_EINVAL;
  ehs_mpc *m = nullptr;
  try {
    m = new ehs_mpc;
    const int H = cfg->horizon;
    const double dt = cfg->dt;
    m->H = H;
    m->iterations = cfg->iterations;
    m->dt = dt;
    m->wa_dt = dt * cfg->w_a;

    m->Gam = MatrixXd::Zero(2 * H, H);
    for (int j = 1; j <= H; j++)
      for (int i = 0; i < j; i++) {
        m->Gam(2 * (j - 1), i) = dt * dt * (j - i - 0.5);
        m->Gam(2 * (j - 1) + 1, i) = dt;
      }
    m->Qb = MatrixXd::Zero(2 * H, 2 * H);
    for (int j = 1; j < H; j++) {
      m->Qb(2 * (j - 1), 2 * (j - 1)) = dt * cfg->w_x;
      m->Qb(2 * (j - 1) + 1, 2 * (j - 1) + 1) = dt * cfg->w_v;
    }
    const int t = 2 * (H - 1);
    m->Qb(t, t) = cfg->p_xx;
    m->Qb(t, t + 1) = cfg->p_xv;
    m->Qb(t + 1, t) = cfg->p_xv;
    m->Qb(t + 1, t + 1) = cfg->p_vv;

    m->GtQ = m->Gam.transpose() * m->Qb;
    m->Hs = 2.0 * (m->GtQ * m->Gam + m->wa_dt * MatrixXd::Identity(H, H));
    m->Hs = 0.5 * (m->Hs + m->Hs.transpose()).eval();  // exactly symmetric
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(m->Hs, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > 0.0)) {
      delete m;
      return EHS_MPC_ENUMERIC;
    }
    m->L = es.eigenvalues()(H - 1);
    m->Hinv = m->Hs.llt().solve(MatrixXd::Identity(H, H));

    m->f = VectorXd::Zero(2 * H);
    m->Qf = VectorXd::Zero(2 * H);
    for (VectorXd *v : {&m->g, &m->a_t, &m->dv, &m->b, &m->lo, &m->hi, &m->z, &m->zprev,
                        &m->zunc, &m->zw, &m->xo, &m->y, &m->grad, &m->tmp})
      *v = VectorXd::Zero(H);
    *out = m;
    return EHS_MPC_OK;
  } catch (const std::bad_alloc &) {
    delete m;
    return EHS_MPC_ENOMEM;
  } catch (...) {
    delete m;
    return EHS_MPC_EINTERNAL;
  }
}

void ehs_mpc_destroy(ehs_mpc *m) {
  try {
    delete m;
  } catch (...) {
  }
}

void ehs_mpc_reset(ehs_mpc *m) {
  if (m != nullptr) {
    m->warm = false;
    m->solved = false;
  }
}

int ehs_mpc_horizon(const ehs_mpc *m) { return m != nullptr ? m->H : EHS_MPC_EINVAL; }

int ehs_mpc_solve(ehs_mpc *m, const ehs_mpc_problem *pb, ehs_mpc_result *res) {
  if (m == nullptr || pb == nullptr || res == nullptr || pb->x_ref == nullptr ||
      pb->v_ref == nullptr || pb->a_ref == nullptr || pb->b == nullptr)
    return EHS_MPC_EINVAL;
  if (!is_fin(pb->x0) || !is_fin(pb->v0) || !(pb->u_max > 0.0) || !is_fin(pb->u_max))
    return EHS_MPC_EINVAL;
  try {
    NoMallocScope no_malloc;
    const int H = m->H;
    const double dt = m->dt;
    for (int j = 0; j < H; j++) {
      const double dj = pb->d != nullptr ? pb->d[j] : 0.0;
      if (!is_fin(pb->x_ref[j]) || !is_fin(pb->v_ref[j]) || !is_fin(pb->a_ref[j]) ||
          !is_fin(dj) || !is_fin(pb->b[j]) || pb->b[j] == 0.0)
        return EHS_MPC_EINVAL;
      m->dv(j) = dj;
      m->a_t(j) = pb->a_ref[j] - dj;
      m->b(j) = pb->b[j];
      m->hi(j) = std::fabs(pb->b[j]) * pb->u_max;
      m->lo(j) = -m->hi(j);
      m->f(2 * j) = pb->x0 + (j + 1) * dt * pb->v0 - pb->x_ref[j];
      m->f(2 * j + 1) = pb->v0 - pb->v_ref[j];
    }
    m->f.noalias() += m->Gam * m->dv;
    m->g.noalias() = m->GtQ * m->f;
    m->g -= m->wa_dt * m->a_t;
    m->g *= 2.0;
    m->Qf.noalias() = m->Qb * m->f;
    m->c0 = m->f.dot(m->Qf) + m->wa_dt * m->a_t.squaredNorm();

    // Start: the clipped unconstrained minimiser, or the previous solution
    // shifted by one step, whichever has the lower objective.
    m->zunc.noalias() = m->Hinv * m->g;  // (-(A*b) would evaluate into a temporary)
    m->zunc = -m->zunc;
    m->z = m->zunc.cwiseMax(m->lo).cwiseMin(m->hi);
    double j_start = qp_objective(m->Hs, m->g, m->z, m->tmp);
    if (m->warm) {
      for (int j = 0; j + 1 < H; j++) m->zw(j) = m->zprev(j + 1);
      m->zw(H - 1) = m->zprev(H - 1);
      m->zw = m->zw.cwiseMax(m->lo).cwiseMin(m->hi);
      const double j_w = qp_objective(m->Hs, m->g, m->zw, m->tmp);
      if (j_w < j_start) {
        m->z = m->zw;
        j_start = j_w;
      }
    }
    m->zw = m->z;  // keep the start: FISTA is not monotone
    fista(m->Hs, m->g, m->lo, m->hi, m->L, m->iterations, m->z, m->xo, m->y, m->grad);
    double j_end = qp_objective(m->Hs, m->g, m->z, m->tmp);
    if (!(j_end <= j_start)) {
      m->z = m->zw;
      j_end = j_start;
    }
    if (!is_fin(j_end)) return EHS_MPC_ENUMERIC;
    m->zprev = m->z;
    m->u_max = pb->u_max;
    m->warm = true;
    m->solved = true;

    double u0 = m->z(0) / m->b(0);
    if (u0 > pb->u_max) u0 = pb->u_max;  // rounding of (|b| u_max) / b
    if (u0 < -pb->u_max) u0 = -pb->u_max;
    res->u0 = u0;
    res->cost = j_end + m->c0;
    res->iterations = m->iterations;
    return EHS_MPC_OK;
  } catch (const std::bad_alloc &) {
    return EHS_MPC_ENOMEM;
  } catch (...) {
    return EHS_MPC_EINTERNAL;
  }
}

int ehs_mpc_last_solution(const ehs_mpc *m, double *u) {
  if (m == nullptr || u == nullptr || !m->solved) return EHS_MPC_EINVAL;
  for (int j = 0; j < m->H; j++) {
    const double lim = m->u_max;  // |z_j| <= |b_j| u_max, up to rounding of the division
    const double v = m->z(j) / m->b(j);
    u[j] = v > lim ? lim : (v < -lim ? -lim : v);
  }
  return EHS_MPC_OK;
}

int ehs_mpc_last_unconstrained(const ehs_mpc *m, double *u) {
  if (m == nullptr || u == nullptr || !m->solved) return EHS_MPC_EINVAL;
  for (int j = 0; j < m->H; j++) u[j] = m->zunc(j) / m->b(j);
  return EHS_MPC_OK;
}

int ehs_mpc_objective(const ehs_mpc *m, const double *u, double *J) {
  if (m == nullptr || u == nullptr || J == nullptr || !m->solved) return EHS_MPC_EINVAL;
  try {
    VectorXd z(m->H), tmp(m->H);
    for (int j = 0; j < m->H; j++) z(j) = m->b(j) * u[j];
    *J = qp_objective(m->Hs, m->g, z, tmp) + m->c0;
    return EHS_MPC_OK;
  } catch (const std::bad_alloc &) {
    return EHS_MPC_ENOMEM;
  } catch (...) {
    return EHS_MPC_EINTERNAL;
  }
}

int ehs_mpc_box_qp(int n, const double *H, const double *g, const double *lo, const double *hi,
                   int iterations, double *x, double *obj) {
  if (n < 1 || H == nullptr || g == nullptr || lo == nullptr || hi == nullptr || x == nullptr ||
      iterations < 1)
    return EHS_MPC_EINVAL;
  try {
    MatrixXd Hm(n, n);
    VectorXd gv(n), lv(n), hv(n), xv(n), xo(n), y(n), grad(n);
    for (int i = 0; i < n; i++) {
      for (int k = 0; k < n; k++) Hm(i, k) = H[i * n + k];
      gv(i) = g[i];
      lv(i) = lo[i];
      hv(i) = hi[i];
      if (!(lo[i] <= hi[i]) || !is_fin(g[i])) return EHS_MPC_EINVAL;
      xv(i) = x[i];
    }
    if (!Hm.allFinite()) return EHS_MPC_EINVAL;
    Hm = (0.5 * (Hm + Hm.transpose())).eval();
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(Hm, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > 0.0)) return EHS_MPC_ENUMERIC;
    const double L = es.eigenvalues()(n - 1);
    xv = xv.cwiseMax(lv).cwiseMin(hv);
    fista(Hm, gv, lv, hv, L, iterations, xv, xo, y, grad);
    for (int i = 0; i < n; i++) x[i] = xv(i);
    if (obj != nullptr) *obj = qp_objective(Hm, gv, xv, grad);
    return EHS_MPC_OK;
  } catch (const std::bad_alloc &) {
    return EHS_MPC_ENOMEM;
  } catch (...) {
    return EHS_MPC_EINTERNAL;
  }
}

}  // extern "C"

extern "C" const char *ehs_mpc_strerror(int r) {
  switch (r) {
  case EHS_MPC_OK: return "ok";
#define EHS_MPC_STR_(name, value, text) \
  case name: return text;
    EHS_MPC_ERRNO_MAP(EHS_MPC_STR_)
#undef EHS_MPC_STR_
  }
  return "unknown EHS MPC error";
}
