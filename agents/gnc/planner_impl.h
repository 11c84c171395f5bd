// planner_impl.h — private to the planner's C++ files: what the map
// (planner_map.cpp), the Fast Marching stage (planner_fmm.cpp), the
// regulator (planner_slq.cpp) and the pipeline with the check (planner.cpp)
// share.  Nothing outside agents/gnc/planner*.cpp includes it.
#ifndef SD_PLANNER_IMPL_H
#define SD_PLANNER_IMPL_H

#include <octomap/OcTree.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "planner.h"

// The map behind planner.h's opaque handle.
struct pl_map {
  explicit pl_map(double cell, double margin)
      : tp(new octomap::OcTree(cell)), cell_m(cell), margin_m(margin) {}
  const octomap::OcTree &tree() const { return *tp; }
  std::unique_ptr<octomap::OcTree> tp;  // replaced whole by set_obstacles
  double cell_m, margin_m;
  std::vector<pl_obstacle> obs;
  uint64_t version = 0;
  long n_occupied = 0;
};

namespace pl_impl {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool fin(double v) { return std::isfinite(v); }
inline bool finn(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!fin(v[i])) return false;
  return true;
}

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---- geometry (planner_map.cpp) ---------------------------------------------

// Distance from p to the obstacle core (a point, or the segment a-b) and the
// unit vector from the closest core point to p (a fixed perpendicular when p
// is on the core, so the result is a pure function of the inputs).
double core_distance(int kind, const Vec3 &a, const Vec3 &b, const Vec3 &p, Vec3 *nrm);

// Keep-out obstacle of the optimiser: core and radius r_ko (planner.h).
struct KoObs {
  int kind;
  Vec3 a, b;
  double r_ko;
};

// ---- map (planner_map.cpp) --------------------------------------------------

bool key_of(const octomap::OcTree &tree, const double p[3], octomap::OcTreeKey &key);
int map_occupied_key(const octomap::OcTree &tree, const octomap::OcTreeKey &key);

// ---- params (planner.cpp) ---------------------------------------------------

// PL_OK when every field of *p is finite and in range (pl_params_check).
int params_ok(const pl_params *p);

// ---- stage 1: Fast Marching (planner_fmm.cpp) -------------------------------

enum : uint8_t { kFar = 0, kTrial = 1, kKnown = 2, kBlocked = 3 };

struct Grid {
  int nx = 0, ny = 0, nz = 0;
  long ncell = 0;
  double h = 0.0;
  Vec3 origin = Vec3::Zero();  // centre of cell (0,0,0)
  octomap::OcTreeKey k0;
  std::vector<double> T;
  std::vector<uint8_t> st;
  long idx(int i, int j, int k) const { return ((long)k * ny + j) * nx + i; }
  bool inside(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
  }
  Vec3 centre(int i, int j, int k) const { return origin + h * Vec3(i, j, k); }
  void cell_of(const Vec3 &p, int c[3]) const {
    for (int a = 0; a < 3; a++) c[a] = (int)std::floor((p(a) - origin(a)) / h + 0.5);
  }
  // KNOWN value or +inf.
  double val(int i, int j, int k) const {
    if (!inside(i, j, k)) return kInf;
    const long c = idx(i, j, k);
    return st[(size_t)c] == kKnown ? T[(size_t)c] : kInf;
  }
};

struct FmmResult {
  std::vector<Vec3> path;
  double path_len = 0.0;
  double start_arrival = kInf;
  long n_blocked = 0;
};

// Stage 1.  full: march the whole grid (else stop once the start is reached).
int fmm_run(const pl_map &m, const pl_params &p, const Vec3 &start, const Vec3 &goal, bool full,
            Grid &g, FmmResult &out);

// ---- stages 2 and 3: SLQ (planner_slq.cpp) ----------------------------------

// Exact zero-order-hold discretisation over tau: exp([[Ac, Bc]; [0, 0]] tau).
void cw_discrete(double n, double tau, Mat6 &A, Mat63 &B);

// The unforced CW acceleration of the state x (planner.h, problem).
Vec3 cw_accel(double n, const Vec6 &x);

struct Slq {
  // problem
  int N = 0, S = 0;
  double dt = 0.0;
  Mat6 A;
  Mat63 B;
  std::vector<Mat6> As;   // sub-sample transitions (tau_j = j dt / (S + 1))
  std::vector<Mat63> Bs;
  Vec6 x0, xg;
  double wu = 1.0, wtrack = 0.0, wpf = 0.0, wvf = 0.0;
  bool limited = false;
  double umax = kInf;
  const std::vector<Vec3> *pref = nullptr;
  std::vector<KoObs> obs;
  bool al = false;
  double rho = 0.0;
  std::vector<double> lam;  // (N + 1) (S + 1) nobs
  double tol_rel = 1e-9;
  // trajectory
  std::vector<Vec6> x, xn;
  std::vector<Vec3> u, un;
  std::vector<Vec3> kff;
  std::vector<Mat36> K;
  // stats
  int iters = 0, passes = 0;
  int n_withheld = 0;  // axes of the last backward pass without feedback

  // Index in lam of knot k, sub-sample j, obstacle o.
  size_t ci(int k, int j, int o) const;

  void init(int N_, double dt_, double n, int S_);

  Vec3 clampu(const Vec3 &v) const;

  void rollout(const std::vector<Vec3> &uu, std::vector<Vec6> &xx) const;

  // PHR term (1/(2 rho)) (max(0, lam + rho g)^2 - lam^2).
  double phr(double g, double l) const;

  // The keep-out instants (k, jj) and their positions.
  bool constrained(int k, int jj) const;
  Vec3 instant_p(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu, int k, int jj) const;

  // Objective J (without the AL terms), and the AL terms.
  void cost(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu, double *J, double *Jal) const;

  // Largest keep-out violation r_ko - d over the constrained instants.
  double violation(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu,
                   std::vector<double> *g_out) const;

  // AL terms of position p = P (Ax x + Bu u) added to the derivatives (GN).
  void al_terms(const Vec3 &p, int k, int jj, const Mat36 &Px, const Eigen::Matrix3d *Pu, Vec6 &lx,
                Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const;

  // Exact box QP min 1/2 d'Hd + q'd, lo <= d <= hi over the 27 active sets
  // (the feasible face minimiser of least objective is the optimum of a
  // convex QP).  freem[i] = 1 for the free axes of the solution.
  static void box_qp(const Mat3 &H, const Vec3 &q, const Vec3 &lo, const Vec3 &hi, Vec3 &d,
                     int freem[3]);

  // Derivatives of the stage cost of step k (effort, tracking, AL terms of
  // knot k and of the sub-samples of step k; Gauss-Newton for the AL).
  void stage_derivs(int k, Vec6 &lx, Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const;

  // Terminal gradient and Hessian (Gauss-Newton AL terms of knot N).
  void terminal_derivs(Vec6 &Vx, Mat6 &Vxx) const;

  // Backward pass with regularisation mu.  Returns false on a non-finite
  // value or a Quu that is not positive definite.
  bool backward(double mu, bool full_feedback, double *dV1, double *dV2);

  // Inner SLQ loop with at most `budget` backward passes.  Returns 0, or
  // PL_ENUMERIC.  *conv: converged (expected decrease below tolerance, or no
  // step improves any more at the largest regularisation).
  int solve(int budget, int *conv);
};

}  // namespace pl_impl

#endif
