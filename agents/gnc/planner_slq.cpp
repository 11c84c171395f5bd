// planner_slq.cpp — stages 2 and 3 of the planner (planner.h): the
// sequential linear-quadratic regulator on the discrete CW model, with the
// control-limited backward pass and the augmented-Lagrangian keep-out.
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>

#include "planner_impl.h"

namespace pl_impl {

// Exact zero-order-hold discretisation over tau: exp([[Ac, Bc]; [0, 0]] tau).
void cw_discrete(double n, double tau, Mat6 &A, Mat63 &B) {
  Mat9 M = Mat9::Zero();
  M.block<3, 3>(0, 3) = Mat3::Identity();
  M(3, 0) = 3.0 * n * n;
  M(5, 2) = -n * n;
  M(3, 4) = 2.0 * n;
  M(4, 3) = -2.0 * n;
  M.block<3, 3>(3, 6) = Mat3::Identity();
  const Mat9 E = (M * tau).exp();
  A = E.block<6, 6>(0, 0);
  B = E.block<6, 3>(0, 6);
}

Vec3 cw_accel(double n, const Vec6 &x) {
  return Vec3(3.0 * n * n * x(0) + 2.0 * n * x(4), -2.0 * n * x(3), -n * n * x(2));
}

size_t Slq::ci(int k, int j, int o) const {
  return ((size_t)k * (size_t)(S + 1) + (size_t)j) * obs.size() + (size_t)o;
}

void Slq::init(int N_, double dt_, double n, int S_) {
  N = N_;
  dt = dt_;
  S = S_;
  cw_discrete(n, dt, A, B);
  As.resize((size_t)S);
  Bs.resize((size_t)S);
  for (int j = 0; j < S; j++) cw_discrete(n, dt * (j + 1) / (S + 1), As[(size_t)j], Bs[(size_t)j]);
  x.assign((size_t)N + 1, Vec6::Zero());
  xn = x;
  u.assign((size_t)N, Vec3::Zero());
  un = u;
  kff.assign((size_t)N, Vec3::Zero());
  K.assign((size_t)N, Mat36::Zero());
}

Vec3 Slq::clampu(const Vec3 &v) const {
  if (!limited) return v;
  return v.cwiseMax(-umax).cwiseMin(umax);
}

void Slq::rollout(const std::vector<Vec3> &uu, std::vector<Vec6> &xx) const {
  xx[0] = x0;
  for (int k = 0; k < N; k++) xx[(size_t)k + 1] = A * xx[(size_t)k] + B * uu[(size_t)k];
}

// PHR term (1/(2 rho)) (max(0, lam + rho g)^2 - lam^2).
double Slq::phr(double g, double l) const {
  const double m = std::max(0.0, l + rho * g);
  return (m * m - l * l) / (2.0 * rho);
}

// Knot k (jj = 0) and the sub-samples jj = 1..S of step k, except knot 0
// (the start) and the sub-samples after knot N.
bool Slq::constrained(int k, int jj) const { return !(jj == 0 && k == 0) && !(jj > 0 && k == N); }

// Position at instant (k, jj): knot k, or sub-sample jj of step k (exact ZOH).
Vec3 Slq::instant_p(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu, int k,
                    int jj) const {
  return jj == 0 ? Vec3(xx[(size_t)k].head<3>())
                 : Vec3((As[(size_t)jj - 1] * xx[(size_t)k] + Bs[(size_t)jj - 1] * uu[(size_t)k])
                            .head<3>());
}

// Objective J (without the AL terms), and the AL terms.
void Slq::cost(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu, double *J,
               double *Jal) const {
  double j = 0.0;
  for (int k = 0; k < N; k++) j += 0.5 * wu * dt * uu[(size_t)k].squaredNorm();
  if (pref != nullptr && wtrack > 0.0)
    for (int k = 1; k < N; k++)
      j += 0.5 * wtrack * dt * (xx[(size_t)k].head<3>() - (*pref)[(size_t)k]).squaredNorm();
  const Vec6 e = xx[(size_t)N] - xg;
  j += 0.5 * wpf * e.head<3>().squaredNorm() + 0.5 * wvf * e.tail<3>().squaredNorm();
  double a = 0.0;
  if (al) {
    for (int k = 0; k <= N; k++)
      for (int jj = 0; jj <= S; jj++) {
        if (!constrained(k, jj)) continue;
        const Vec3 p = instant_p(xx, uu, k, jj);
        for (size_t o = 0; o < obs.size(); o++) {
          const KoObs &ob = obs[o];
          const double g = ob.r_ko - core_distance(ob.kind, ob.a, ob.b, p, nullptr);
          a += phr(g, lam[ci(k, jj, (int)o)]);
        }
      }
  }
  *J = j;
  *Jal = a;
}

// Largest keep-out violation r_ko - d over the constrained instants.
double Slq::violation(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu,
                      std::vector<double> *g_out) const {
  double v = -kInf;
  for (int k = 0; k <= N; k++)
    for (int jj = 0; jj <= S; jj++) {
      if (!constrained(k, jj)) continue;
      const Vec3 p = instant_p(xx, uu, k, jj);
      for (size_t o = 0; o < obs.size(); o++) {
        const KoObs &ob = obs[o];
        const double g = ob.r_ko - core_distance(ob.kind, ob.a, ob.b, p, nullptr);
        if (g_out != nullptr) (*g_out)[ci(k, jj, (int)o)] = g;
        v = std::max(v, g);
      }
    }
  return v;
}

// AL terms of position p = P (Ax x + Bu u) added to the derivatives (GN).
void Slq::al_terms(const Vec3 &p, int k, int jj, const Mat36 &Px, const Eigen::Matrix3d *Pu,
                   Vec6 &lx, Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const {
  for (size_t o = 0; o < obs.size(); o++) {
    const KoObs &ob = obs[o];
    Vec3 nrm;
    const double g = ob.r_ko - core_distance(ob.kind, ob.a, ob.b, p, &nrm);
    const double m = lam[ci(k, jj, (int)o)] + rho * g;
    if (m <= 0.0) continue;
    // dg/dp = -nrm
    const Eigen::Matrix<double, 1, 6> Jx = -nrm.transpose() * Px;
    lx += m * Jx.transpose();
    lxx += rho * Jx.transpose() * Jx;
    if (Pu != nullptr) {
      const Eigen::Matrix<double, 1, 3> Ju = -nrm.transpose() * (*Pu);
      lu += m * Ju.transpose();
      luu += rho * Ju.transpose() * Ju;
      lux += rho * Ju.transpose() * Jx;
    }
  }
}

// Exact box QP min 1/2 d'Hd + q'd, lo <= d <= hi over the 27 active sets
// (the feasible face minimiser of least objective is the optimum of a
// convex QP).  freem[i] = 1 for the free axes of the solution.
void Slq::box_qp(const Mat3 &H, const Vec3 &q, const Vec3 &lo, const Vec3 &hi, Vec3 &d,
                 int freem[3]) {
  double best = kInf;
  d = Vec3::Zero().cwiseMax(lo).cwiseMin(hi);
  freem[0] = freem[1] = freem[2] = 0;
  for (int code = 0; code < 27; code++) {
    int s[3] = {code % 3, (code / 3) % 3, code / 9};  // 0 free, 1 lo, 2 hi
    Vec3 x = Vec3::Zero();
    int F[3], nf = 0;
    for (int i = 0; i < 3; i++) {
      if (s[i] == 0)
        F[nf++] = i;
      else
        x(i) = s[i] == 1 ? lo(i) : hi(i);
    }
    if (nf > 0) {
      Eigen::Matrix3d Hf = Eigen::Matrix3d::Identity();
      Vec3 rhs = Vec3::Zero();
      for (int a = 0; a < nf; a++) {
        rhs(a) = -q(F[a]);
        for (int i = 0; i < 3; i++)
          if (s[i] != 0) rhs(a) -= H(F[a], i) * x(i);
        for (int b = 0; b < nf; b++) Hf(a, b) = H(F[a], F[b]);
      }
      const Vec3 sol = Hf.llt().solve(rhs);
      bool feas = true;
      for (int a = 0; a < nf; a++) {
        const double v = sol(a);
        const int i = F[a];
        const double tol = 1e-12 * (1.0 + std::fabs(lo(i)) + std::fabs(hi(i)));
        if (!(v >= lo(i) - tol && v <= hi(i) + tol)) feas = false;
        x(i) = std::min(hi(i), std::max(lo(i), v));
      }
      if (!feas) continue;
    }
    const double obj = 0.5 * x.dot(H * x) + q.dot(x);
    if (obj < best) {
      best = obj;
      d = x;
      for (int i = 0; i < 3; i++) freem[i] = s[i] == 0;
    }
  }
}

// Derivatives of the stage cost of step k (effort, tracking, AL terms of
// knot k and of the sub-samples of step k; Gauss-Newton for the AL).
void Slq::stage_derivs(int k, Vec6 &lx, Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const {
  const Vec6 &xk = x[(size_t)k];
  const Vec3 &uk = u[(size_t)k];
  const Mat36 P = (Mat36() << Mat3::Identity(), Mat3::Zero()).finished();
  lx = Vec6::Zero();
  lu = wu * dt * uk;
  lxx = Mat6::Zero();
  luu = wu * dt * Mat3::Identity();
  lux = Mat36::Zero();
  if (k > 0 && pref != nullptr && wtrack > 0.0) {
    lx.head<3>() += wtrack * dt * (xk.head<3>() - (*pref)[(size_t)k]);
    lxx.topLeftCorner<3, 3>() += wtrack * dt * Mat3::Identity();
  }
  if (al) {
    if (k > 0) al_terms(xk.head<3>(), k, 0, P, nullptr, lx, lu, lxx, luu, lux);
    for (int jj = 1; jj <= S; jj++) {
      const Mat36 Px = P * As[(size_t)jj - 1];
      const Mat3 Pu = P * Bs[(size_t)jj - 1];
      const Vec3 p = (As[(size_t)jj - 1] * xk + Bs[(size_t)jj - 1] * uk).head<3>();
      al_terms(p, k, jj, Px, &Pu, lx, lu, lxx, luu, lux);
    }
  }
}

// Terminal gradient and Hessian (Gauss-Newton AL terms of knot N).
void Slq::terminal_derivs(Vec6 &Vx, Mat6 &Vxx) const {
  const Vec6 e = x[(size_t)N] - xg;
  Vx << wpf * e.head<3>(), wvf * e.tail<3>();
  Vxx = Mat6::Zero();
  Vxx.diagonal() << wpf, wpf, wpf, wvf, wvf, wvf;
  if (al) {
    const Mat36 P = (Mat36() << Mat3::Identity(), Mat3::Zero()).finished();
    Vec3 du;
    Mat3 duu;
    Mat36 dux;
    al_terms(x[(size_t)N].head<3>(), N, 0, P, nullptr, Vx, du, Vxx, duu, dux);
  }
}

// Backward pass with regularisation mu.  Returns false on a non-finite
// value or a Quu that is not positive definite.
bool Slq::backward(double mu, bool full_feedback, double *dV1, double *dV2) {
  n_withheld = 0;
  Vec6 Vx;
  Mat6 Vxx;
  terminal_derivs(Vx, Vxx);
  double d1 = 0.0, d2 = 0.0;
  for (int k = N - 1; k >= 0; k--) {
    const Vec3 &uk = u[(size_t)k];
    Vec6 lx;
    Vec3 lu;
    Mat6 lxx;
    Mat3 luu;
    Mat36 lux;
    stage_derivs(k, lx, lu, lxx, luu, lux);
    const Vec6 Qx = lx + A.transpose() * Vx;
    const Vec3 Qu = lu + B.transpose() * Vx;
    const Mat6 Qxx = lxx + A.transpose() * Vxx * A;
    Mat3 Quu = luu + B.transpose() * Vxx * B;
    Quu = 0.5 * (Quu + Quu.transpose()).eval();
    const Mat36 Qux = lux + B.transpose() * Vxx * A;
    const Mat3 Qr = Quu + mu * Mat3::Identity();
    Eigen::LLT<Mat3> llt(Qr);
    if (llt.info() != Eigen::Success) return false;
    Vec3 kk;
    Mat36 KK = Mat36::Zero();
    if (!limited) {
      kk = -llt.solve(Qu);
      KK = -llt.solve(Qux);
    } else {
      int fm[3];
      box_qp(Qr, Qu, Vec3::Constant(-umax) - uk, Vec3::Constant(umax) - uk, kk, fm);
      // Feedback only on the free axes whose nominal is inside the box:
      // an axis at the bound that the QP moves inward gets no feedback,
      // so a small forward step never clamps it and the forward pass
      // follows this model to first order (with feedback there, the clamp
      // breaks the model's first-order term and the line search stalls).
      // The value update below is exact for any affine policy k + K dx.
      // This policy is conservative near convergence; full_feedback (all
      // free axes, Tassa et al. 2014) confirms a convergence (solve).
      int F[3], nf = 0;
      for (int i = 0; i < 3; i++)
        if (fm[i]) {
          if (full_feedback || umax - std::fabs(uk(i)) > 1e-9 * umax)
            F[nf++] = i;
          else
            n_withheld++;
        }
      if (nf > 0) {
        // At most 3 x 3 / 3 x 6: fixed storage, no allocation.
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> Hf(nf, nf);
        Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 3, 6> R(nf, 6);
        for (int a = 0; a < nf; a++) {
          for (int b = 0; b < nf; b++) Hf(a, b) = Qr(F[a], F[b]);
          R.row(a) = Qux.row(F[a]);
        }
        const Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 3, 6> Kf = -Hf.llt().solve(R);
        for (int a = 0; a < nf; a++) KK.row(F[a]) = Kf.row(a);
      }
    }
    d1 += kk.dot(Qu);
    d2 += 0.5 * kk.dot(Quu * kk);
    Vx = Qx + KK.transpose() * Quu * kk + KK.transpose() * Qu + Qux.transpose() * kk;
    Vxx = Qxx + KK.transpose() * Quu * KK + KK.transpose() * Qux + Qux.transpose() * KK;
    Vxx = 0.5 * (Vxx + Vxx.transpose()).eval();
    if (!Vx.allFinite() || !Vxx.allFinite()) return false;
    kff[(size_t)k] = kk;
    K[(size_t)k] = KK;
  }
  *dV1 = d1;
  *dV2 = d2;
  return std::isfinite(d1) && std::isfinite(d2);
}

// Inner SLQ loop with at most `budget` backward passes.  Returns 0, or
// PL_ENUMERIC.  *conv: converged (expected decrease below tolerance, or no
// step improves any more at the largest regularisation).
int Slq::solve(int budget, int *conv) {
  *conv = 0;
  double J, Ja;
  for (Vec3 &uk : u) uk = clampu(uk);  // a warm start from outside the box
  rollout(u, x);
  cost(x, u, &J, &Ja);
  double Jt = J + Ja;
  if (!std::isfinite(Jt)) return PL_ENUMERIC;
  const double mu_min = 1e-9 * wu * dt, mu_max = 1e12 * wu * dt;
  double mu = 0.0;
  int used = 0;
  bool full = false;  // this pass with feedback on every free axis
  while (used < budget) {
    double d1, d2;
    used++;
    passes++;
    if (!backward(mu, full, &d1, &d2)) {
      mu = std::max(mu_min, mu * 10.0);
      if (mu > mu_max) return PL_ENUMERIC;
      continue;
    }
    const double expected = -(d1 + d2);
    if (expected <= tol_rel * std::fabs(Jt) + 1e-300) {
      if (!full && n_withheld > 0) {
        full = true;  // confirm with the full-feedback model
        continue;
      }
      *conv = 1;
      break;
    }
    bool accepted = false;
    double alpha = 1.0;
    for (int ls = 0; ls < 12; ls++, alpha *= 0.5) {
      xn[0] = x0;
      for (int k = 0; k < N; k++) {
        const Vec6 dx = xn[(size_t)k] - x[(size_t)k];
        un[(size_t)k] = clampu(u[(size_t)k] + alpha * kff[(size_t)k] + K[(size_t)k] * dx);
        xn[(size_t)k + 1] = A * xn[(size_t)k] + B * un[(size_t)k];
      }
      double Jn, Jna;
      cost(xn, un, &Jn, &Jna);
      const double Jnt = Jn + Jna;
      const double exp_a = -(alpha * d1 + alpha * alpha * d2);
      if (std::isfinite(Jnt) && Jnt < Jt && (Jt - Jnt) >= 1e-4 * exp_a) {
        x.swap(xn);
        u.swap(un);
        Jt = Jnt;
        accepted = true;
        break;
      }
    }
    if (accepted) {
      iters++;
      mu = mu <= mu_min ? 0.0 : mu / 10.0;
      full = false;
    } else if (full) {
      *conv = 1;  // neither model finds a descent: a (local) minimum
      break;
    } else {
      mu = std::max(mu_min, mu * 10.0);
      if (mu > mu_max) {
        *conv = 1;  // no descent left: a (local) minimum
        break;
      }
    }
  }
  return PL_OK;
}

}  // namespace pl_impl
