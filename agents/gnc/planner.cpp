// planner.cpp — the multi-stage warm-started motion planner (planner.h):
// FMM over an OctoMap grid, SLQ unconstrained, SLQ constrained (control-
// limited DDP + augmented Lagrangian keep-out), and the independent check.
//
// Every extern "C" entry point catches all exceptions.  No state is global;
// working memory lives in std::vectors local to each call.
#include "planner.h"

#include "orbit.h"

#include <octomap/OcTree.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

constexpr double kInf = std::numeric_limits<double>::infinity();

bool fin(double v) { return std::isfinite(v); }
bool finn(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!fin(v[i])) return false;
  return true;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---- geometry -------------------------------------------------------------

// Distance from p to the obstacle core (a point, or the segment a-b) and the
// unit vector from the closest core point to p (a fixed perpendicular when p
// is on the core, so the result is a pure function of the inputs).
double core_distance(int kind, const Vec3 &a, const Vec3 &b, const Vec3 &p, Vec3 *nrm) {
  Vec3 q = a;
  Vec3 ab = Vec3::Zero();
  if (kind == PL_CAPSULE) {
    ab = b - a;
    const double L2 = ab.squaredNorm();
    if (L2 > 0.0) {
      const double t = std::min(1.0, std::max(0.0, (p - a).dot(ab) / L2));
      q = a + t * ab;
    }
  }
  const Vec3 d = p - q;
  const double r = d.norm();
  if (nrm != nullptr) {
    if (r > 1e-12) {
      *nrm = d / r;
    } else {
      Vec3 n = ab.cross(Vec3::UnitZ());
      if (n.norm() < 1e-9 * (ab.norm() + 1.0)) n = ab.cross(Vec3::UnitX());
      if (n.norm() < 1e-12) n = Vec3::UnitZ();
      *nrm = n.normalized();
    }
  }
  return r;
}

// Keep-out obstacle of the optimiser: core and radius r_ko (planner.h).
struct KoObs {
  int kind;
  Vec3 a, b;
  double r_ko;
};

// ---- CW model -------------------------------------------------------------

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

}  // namespace

// ---- map ------------------------------------------------------------------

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

namespace {

bool key_of(const octomap::OcTree &tree, const double p[3], octomap::OcTreeKey &key) {
  if (!finn(p, 3)) return false;
  return tree.coordToKeyChecked(p[0], p[1], p[2], key);
}

bool obstacle_ok(const pl_obstacle &o) {
  if (o.kind != PL_SPHERE && o.kind != PL_CAPSULE) return false;
  if (!finn(o.a, 3) || !fin(o.radius_m) || o.radius_m < 0.0 || o.radius_m > 1e3) return false;
  if (o.kind == PL_CAPSULE && !finn(o.b, 3)) return false;
  for (int i = 0; i < 3; i++) {
    if (std::fabs(o.a[i]) > 1e5) return false;
    if (o.kind == PL_CAPSULE && std::fabs(o.b[i]) > 1e5) return false;
  }
  return true;
}

bool same_obstacle(const pl_obstacle &x, const pl_obstacle &y) {
  if (x.kind != y.kind || x.radius_m != y.radius_m) return false;
  for (int i = 0; i < 3; i++) {
    if (x.a[i] != y.a[i]) return false;
    if (x.kind == PL_CAPSULE && x.b[i] != y.b[i]) return false;
  }
  return true;
}

// Rasterise the obstacles (planner.h "Map"): a voxel is occupied when its
// centre is within radius + margin + h_d of the core.
int build_tree(octomap::OcTree &tree, double cell, double margin,
               const std::vector<pl_obstacle> &obs, long *n_occ) {
  tree.clear();
  const double hd = 0.5 * std::sqrt(3.0) * cell;
  const float occ = tree.getClampingThresMaxLog();
  for (const pl_obstacle &o : obs) {
    const Vec3 a(o.a[0], o.a[1], o.a[2]);
    const Vec3 b = o.kind == PL_CAPSULE ? Vec3(o.b[0], o.b[1], o.b[2]) : a;
    const double R = o.radius_m + margin + hd;
    const double lo[3] = {std::min(a(0), b(0)) - R, std::min(a(1), b(1)) - R,
                          std::min(a(2), b(2)) - R};
    const double hi[3] = {std::max(a(0), b(0)) + R, std::max(a(1), b(1)) + R,
                          std::max(a(2), b(2)) + R};
    octomap::OcTreeKey klo, khi;
    if (!key_of(tree, lo, klo) || !key_of(tree, hi, khi)) return PL_ERANGE;
    for (unsigned kx = klo[0]; kx <= khi[0]; kx++)
      for (unsigned ky = klo[1]; ky <= khi[1]; ky++)
        for (unsigned kz = klo[2]; kz <= khi[2]; kz++) {
          const octomap::OcTreeKey key((octomap::key_type)kx, (octomap::key_type)ky,
                                       (octomap::key_type)kz);
          const Vec3 c(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]), tree.keyToCoord(key[2]));
          if (core_distance(o.kind, a, b, c, nullptr) <= R + 1e-9) tree.setNodeValue(key, occ, true);
        }
  }
  tree.updateInnerOccupancy();
  long n = 0;
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const long side = 1L << (depth - it.getDepth());
    n += side * side * side;
  }
  *n_occ = n;
  return PL_OK;
}

int map_occupied_key(const octomap::OcTree &tree, const octomap::OcTreeKey &key) {
  const octomap::OcTreeNode *node = tree.search(key);
  return (node != nullptr && tree.isNodeOccupied(node)) ? 1 : 0;
}

// ---- stage 1: Fast Marching ------------------------------------------------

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

// First-order upwind Eikonal update from the KNOWN neighbours (Sethian 1996).
double eikonal(const Grid &g, int i, int j, int k) {
  double a[3] = {std::min(g.val(i - 1, j, k), g.val(i + 1, j, k)),
                 std::min(g.val(i, j - 1, k), g.val(i, j + 1, k)),
                 std::min(g.val(i, j, k - 1), g.val(i, j, k + 1))};
  std::sort(a, a + 3);
  if (!(a[0] < kInf)) return kInf;
  const double h = g.h;
  double T = a[0] + h;
  if (T > a[1]) {
    const double d = a[0] - a[1];
    T = 0.5 * (a[0] + a[1] + std::sqrt(std::max(0.0, 2.0 * h * h - d * d)));
    if (T > a[2]) {
      const double s = a[0] + a[1] + a[2];
      const double q = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
      T = (s + std::sqrt(std::max(0.0, s * s - 3.0 * (q - h * h)))) / 3.0;
    }
  }
  return T;
}

// Interpolated arrival and its gradient at p.  Corners that are not KNOWN
// (blocked, unreached, outside) take the largest finite corner + h, so the
// gradient points away from them.  Returns false when no corner is finite.
bool interp(const Grid &g, const Vec3 &p, double *T, Vec3 *grad) {
  const Vec3 f = (p - g.origin) / g.h;
  const int i0 = (int)std::floor(f(0)), j0 = (int)std::floor(f(1)), k0 = (int)std::floor(f(2));
  const double tx = f(0) - i0, ty = f(1) - j0, tz = f(2) - k0;
  double v[2][2][2];
  double vmax = -kInf;
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++)
      for (int c = 0; c < 2; c++) {
        v[a][b][c] = g.val(i0 + a, j0 + b, k0 + c);
        if (v[a][b][c] < kInf) vmax = std::max(vmax, v[a][b][c]);
      }
  if (!(vmax > -kInf)) return false;
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++)
      for (int c = 0; c < 2; c++)
        if (!(v[a][b][c] < kInf)) v[a][b][c] = vmax + g.h;
  const double c00 = v[0][0][0] * (1 - tx) + v[1][0][0] * tx;
  const double c10 = v[0][1][0] * (1 - tx) + v[1][1][0] * tx;
  const double c01 = v[0][0][1] * (1 - tx) + v[1][0][1] * tx;
  const double c11 = v[0][1][1] * (1 - tx) + v[1][1][1] * tx;
  const double c0 = c00 * (1 - ty) + c10 * ty, c1 = c01 * (1 - ty) + c11 * ty;
  *T = c0 * (1 - tz) + c1 * tz;
  if (grad != nullptr) {
    const double dx = (1 - ty) * (1 - tz) * (v[1][0][0] - v[0][0][0]) +
                      ty * (1 - tz) * (v[1][1][0] - v[0][1][0]) +
                      (1 - ty) * tz * (v[1][0][1] - v[0][0][1]) + ty * tz * (v[1][1][1] - v[0][1][1]);
    const double dy = (1 - tz) * (c10 - c00) + tz * (c11 - c01);
    const double dz = c1 - c0;
    *grad = Vec3(dx, dy, dz) / g.h;
  }
  return true;
}

// Binary min-heap of cell indices keyed by T (ties by index, so the march
// order is a pure function of the grid), with decrease-key: each cell is in
// the heap at most once.
class IndexedHeap {
 public:
  IndexedHeap(const std::vector<double> &T, long n) : T_(T), pos_((size_t)n, -1) {}
  bool empty() const { return h_.empty(); }
  void push_or_decrease(long c) {
    int32_t p = pos_[(size_t)c];
    if (p < 0) {
      h_.push_back(c);
      p = (int32_t)(h_.size() - 1);
      pos_[(size_t)c] = p;
    }
    up(p);
  }
  long pop() {
    const long top = h_[0];
    pos_[(size_t)top] = -1;
    const long last = h_.back();
    h_.pop_back();
    if (!h_.empty()) {
      h_[0] = last;
      pos_[(size_t)last] = 0;
      down(0);
    }
    return top;
  }

 private:
  bool less(long a, long b) const {
    const double ta = T_[(size_t)a], tb = T_[(size_t)b];
    return ta < tb || (ta == tb && a < b);
  }
  void place(int32_t i, long c) {
    h_[(size_t)i] = c;
    pos_[(size_t)c] = i;
  }
  void up(int32_t i) {
    const long c = h_[(size_t)i];
    while (i > 0) {
      const int32_t par = (i - 1) / 2;
      if (!less(c, h_[(size_t)par])) break;
      place(i, h_[(size_t)par]);
      i = par;
    }
    place(i, c);
  }
  void down(int32_t i) {
    const long c = h_[(size_t)i];
    const int32_t n = (int32_t)h_.size();
    for (;;) {
      int32_t l = 2 * i + 1;
      if (l >= n) break;
      if (l + 1 < n && less(h_[(size_t)l + 1], h_[(size_t)l])) l++;
      if (!less(h_[(size_t)l], c)) break;
      place(i, h_[(size_t)l]);
      i = l;
    }
    place(i, c);
  }
  const std::vector<double> &T_;
  std::vector<int32_t> pos_;
  std::vector<long> h_;
};

struct FmmResult {
  std::vector<Vec3> path;
  double path_len = 0.0;
  double start_arrival = kInf;
  long n_blocked = 0;
};

// Stage 1.  full: march the whole grid (else stop once the start is reached).
int fmm_run(const pl_map &m, const pl_params &p, const Vec3 &start, const Vec3 &goal, bool full,
            Grid &g, FmmResult &out) {
  const octomap::OcTree &tree = m.tree();
  const double h = m.cell_m;
  double lo[3], hi[3];
  for (int a = 0; a < 3; a++) {
    lo[a] = std::min(start(a), goal(a)) - p.fmm_pad_m;
    hi[a] = std::max(start(a), goal(a)) + p.fmm_pad_m;
  }
  octomap::OcTreeKey klo, khi;
  if (!key_of(tree, lo, klo) || !key_of(tree, hi, khi)) return PL_ERANGE;
  g.nx = (int)khi[0] - (int)klo[0] + 1;
  g.ny = (int)khi[1] - (int)klo[1] + 1;
  g.nz = (int)khi[2] - (int)klo[2] + 1;
  const double nc = (double)g.nx * g.ny * g.nz;
  if (nc > (double)p.fmm_max_cells) return PL_EGRID;
  g.ncell = (long)g.nx * g.ny * g.nz;
  g.h = h;
  g.k0 = klo;
  g.origin = Vec3(tree.keyToCoord(klo[0]), tree.keyToCoord(klo[1]), tree.keyToCoord(klo[2]));
  g.T.assign((size_t)g.ncell, kInf);
  g.st.assign((size_t)g.ncell, kFar);

  // Occupied voxels of the OcTree inside the box (leaves may be pruned
  // blocks of 2^level voxels a side).
  std::vector<uint8_t> raw((size_t)g.ncell, 0);
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const unsigned level = depth - it.getDepth();
    const octomap::OcTreeKey kb = it.getIndexKey();
    const int side = 1 << level;
    for (int dz = 0; dz < side; dz++)
      for (int dy = 0; dy < side; dy++)
        for (int dx = 0; dx < side; dx++) {
          const int i = (int)kb[0] + dx - (int)klo[0], j = (int)kb[1] + dy - (int)klo[1],
                    k = (int)kb[2] + dz - (int)klo[2];
          if (g.inside(i, j, k)) raw[(size_t)g.idx(i, j, k)] = 1;
        }
  }
  std::vector<uint8_t> blk(raw);
  for (int it = 0; it < p.fmm_dilate_cells; it++) {
    std::vector<uint8_t> nb(blk);
    for (int k = 0; k < g.nz; k++)
      for (int j = 0; j < g.ny; j++)
        for (int i = 0; i < g.nx; i++) {
          if (!blk[(size_t)g.idx(i, j, k)]) continue;
          for (int c = -1; c <= 1; c++)
            for (int b = -1; b <= 1; b++)
              for (int a = -1; a <= 1; a++)
                if (g.inside(i + a, j + b, k + c)) nb[(size_t)g.idx(i + a, j + b, k + c)] = 1;
        }
    blk.swap(nb);
  }
  int cs[3], cg[3];
  g.cell_of(start, cs);
  g.cell_of(goal, cg);
  if (!g.inside(cs[0], cs[1], cs[2]) || !g.inside(cg[0], cg[1], cg[2])) return PL_EINTERNAL;
  if (raw[(size_t)g.idx(cs[0], cs[1], cs[2])]) return PL_ESTART;
  if (raw[(size_t)g.idx(cg[0], cg[1], cg[2])]) return PL_EGOAL;
  // Dilation never closes the start or the goal: free their neighbourhood
  // of cells that are blocked by dilation only.
  const int rr = p.fmm_dilate_cells + 1;
  for (const int *c0 : {cs, cg})
    for (int c = -rr; c <= rr; c++)
      for (int b = -rr; b <= rr; b++)
        for (int a = -rr; a <= rr; a++) {
          const int i = c0[0] + a, j = c0[1] + b, k = c0[2] + c;
          if (g.inside(i, j, k) && !raw[(size_t)g.idx(i, j, k)]) blk[(size_t)g.idx(i, j, k)] = 0;
        }
  long nblk = 0;
  for (long c = 0; c < g.ncell; c++)
    if (blk[(size_t)c]) {
      g.st[(size_t)c] = kBlocked;
      nblk++;
    }
  out.n_blocked = nblk;
  // The domain: cells within fmm_pad_m (+ 2 cells) of the segment start-goal.
  const double rdom = p.fmm_pad_m + 2.0 * h;
  for (int k = 0; k < g.nz; k++)
    for (int j = 0; j < g.ny; j++)
      for (int i = 0; i < g.nx; i++) {
        const long c = g.idx(i, j, k);
        if (g.st[(size_t)c] == kFar &&
            core_distance(PL_CAPSULE, start, goal, g.centre(i, j, k), nullptr) > rdom)
          g.st[(size_t)c] = kBlocked;
      }
  raw.clear();
  raw.shrink_to_fit();
  blk.clear();
  blk.shrink_to_fit();

  // Source: the goal's 27 cells with their exact distance.
  IndexedHeap heap(g.T, g.ncell);
  auto relax = [&](int i, int j, int k) {
    static const int nb6[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (const auto &d : nb6) {
      const int a = i + d[0], b = j + d[1], c = k + d[2];
      if (!g.inside(a, b, c)) continue;
      const long n = g.idx(a, b, c);
      const uint8_t s = g.st[(size_t)n];
      if (s == kKnown || s == kBlocked) continue;
      const double t = eikonal(g, a, b, c);
      if (t < g.T[(size_t)n]) {
        g.T[(size_t)n] = t;
        g.st[(size_t)n] = kTrial;
        heap.push_or_decrease(n);
      }
    }
  };
  std::vector<long> seeds;
  for (int c = -1; c <= 1; c++)
    for (int b = -1; b <= 1; b++)
      for (int a = -1; a <= 1; a++) {
        const int i = cg[0] + a, j = cg[1] + b, k = cg[2] + c;
        if (!g.inside(i, j, k)) continue;
        const long n = g.idx(i, j, k);
        if (g.st[(size_t)n] == kBlocked) continue;
        g.T[(size_t)n] = (g.centre(i, j, k) - goal).norm();
        g.st[(size_t)n] = kKnown;
        seeds.push_back(n);
      }
  for (long n : seeds) {
    const int i = (int)(n % g.nx), j = (int)((n / g.nx) % g.ny), k = (int)(n / ((long)g.nx * g.ny));
    relax(i, j, k);
  }
  const long cstart = g.idx(cs[0], cs[1], cs[2]);
  double stop_at = kInf;
  while (!heap.empty()) {
    const long n = heap.pop();
    const double t = g.T[(size_t)n];
    if (t > stop_at) break;
    g.st[(size_t)n] = kKnown;
    if (n == cstart && !full) stop_at = t + 3.0 * h;
    const int i = (int)(n % g.nx), j = (int)((n / g.nx) % g.ny), k = (int)(n / ((long)g.nx * g.ny));
    relax(i, j, k);
  }
  // Values still tentative are not arrival times.
  for (long c = 0; c < g.ncell; c++)
    if (g.st[(size_t)c] != kKnown) g.T[(size_t)c] = kInf;

  // Path: gradient descent from the start (planner.h stage 1).
  double Tc;
  Vec3 grad;
  if (!interp(g, start, &Tc, nullptr) || g.val(cs[0], cs[1], cs[2]) == kInf) return PL_ENOPATH;
  out.start_arrival = Tc;
  const double step = 0.25 * h;
  std::vector<Vec3> &path = out.path;
  path.clear();
  path.push_back(start);
  Vec3 x = start;
  const long max_it = (long)(8.0 * Tc / step) + 1000;
  bool reached = false;
  for (long it = 0; it < max_it; it++) {
    if ((x - goal).norm() <= h) {
      reached = true;
      break;
    }
    Vec3 q;
    double Tq = kInf;
    bool ok = false;
    if (interp(g, x, &Tc, &grad) && grad.norm() > 1e-12) {
      q = x - step * grad.normalized();
      ok = interp(g, q, &Tq, nullptr) && Tq < Tc - 0.01 * step;
    }
    if (!ok) {
      // Steepest KNOWN 26-neighbour of the current cell.
      int c[3];
      g.cell_of(x, c);
      double best = std::min(Tc, g.val(c[0], c[1], c[2]));
      int bi = -1, bj = 0, bk = 0;
      for (int dk = -1; dk <= 1; dk++)
        for (int dj = -1; dj <= 1; dj++)
          for (int di = -1; di <= 1; di++) {
            const double v = g.val(c[0] + di, c[1] + dj, c[2] + dk);
            if (v < best) {
              best = v;
              bi = c[0] + di;
              bj = c[1] + dj;
              bk = c[2] + dk;
            }
          }
      if (bi < 0) return PL_ENOPATH;
      q = g.centre(bi, bj, bk);
      Tq = best;
    }
    x = q;
    Tc = Tq;
    path.push_back(x);
  }
  if (!reached) return PL_ENOPATH;
  path.push_back(goal);
  // Light smoothing (three [1/4 1/2 1/4] passes, ends fixed).
  for (int pass = 0; pass < 3; pass++) {
    std::vector<Vec3> s(path);
    for (size_t i = 1; i + 1 < path.size(); i++)
      s[i] = 0.25 * path[i - 1] + 0.5 * path[i] + 0.25 * path[i + 1];
    path.swap(s);
  }
  double L = 0.0;
  for (size_t i = 1; i < path.size(); i++) L += (path[i] - path[i - 1]).norm();
  out.path_len = L;
  return PL_OK;
}

// ---- stages 2 and 3: SLQ --------------------------------------------------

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

  size_t ci(int k, int j, int o) const {
    return ((size_t)k * (size_t)(S + 1) + (size_t)j) * obs.size() + (size_t)o;
  }

  void init(int N_, double dt_, double n, int S_) {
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

  Vec3 clampu(const Vec3 &v) const {
    if (!limited) return v;
    return v.cwiseMax(-umax).cwiseMin(umax);
  }

  void rollout(const std::vector<Vec3> &uu, std::vector<Vec6> &xx) const {
    xx[0] = x0;
    for (int k = 0; k < N; k++) xx[(size_t)k + 1] = A * xx[(size_t)k] + B * uu[(size_t)k];
  }

  // PHR term (1/(2 rho)) (max(0, lam + rho g)^2 - lam^2).
  double phr(double g, double l) const {
    const double m = std::max(0.0, l + rho * g);
    return (m * m - l * l) / (2.0 * rho);
  }

  // Objective J (without the AL terms), and the AL terms.
  void cost(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu, double *J, double *Jal) const {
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
          if (jj == 0 && k == 0) continue;
          if (jj > 0 && k == N) continue;
          const Vec3 p = jj == 0 ? Vec3(xx[(size_t)k].head<3>())
                                 : Vec3((As[(size_t)jj - 1] * xx[(size_t)k] +
                                         Bs[(size_t)jj - 1] * uu[(size_t)k]).head<3>());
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
  double violation(const std::vector<Vec6> &xx, const std::vector<Vec3> &uu,
                   std::vector<double> *g_out) const {
    double v = -kInf;
    for (int k = 0; k <= N; k++)
      for (int jj = 0; jj <= S; jj++) {
        if (jj == 0 && k == 0) continue;
        if (jj > 0 && k == N) continue;
        const Vec3 p = jj == 0 ? Vec3(xx[(size_t)k].head<3>())
                               : Vec3((As[(size_t)jj - 1] * xx[(size_t)k] +
                                       Bs[(size_t)jj - 1] * uu[(size_t)k]).head<3>());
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
  void al_terms(const Vec3 &p, int k, int jj, const Mat36 &Px, const Eigen::Matrix3d *Pu, Vec6 &lx,
                Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const {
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
  static void box_qp(const Mat3 &H, const Vec3 &q, const Vec3 &lo, const Vec3 &hi, Vec3 &d,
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
  void stage_derivs(int k, Vec6 &lx, Vec3 &lu, Mat6 &lxx, Mat3 &luu, Mat36 &lux) const {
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
  void terminal_derivs(Vec6 &Vx, Mat6 &Vxx) const {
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
  bool backward(double mu, bool full_feedback, double *dV1, double *dV2) {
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
  int solve(int budget, int *conv) {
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
};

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

  // Keep-out obstacles (planner.h stage 3).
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

int pl_map_create(pl_map **out, const pl_params *p) {
  if (out == nullptr) return PL_EINVAL;
  *out = nullptr;
  try {
    const int e = params_ok(p);
    if (e != PL_OK) return e;
    *out = new pl_map(p->cell_m, p->margin_m);
    return PL_OK;
  } catch (const std::bad_alloc &) {
    return PL_ENOMEM;
  } catch (...) {
    return PL_EINTERNAL;
  }
}

void pl_map_destroy(pl_map *m) {
  try {
    delete m;
  } catch (...) {
  }
}

int pl_map_set_obstacles(pl_map *m, const pl_obstacle *obs, int n) {
  if (m == nullptr || n < 0 || n > PL_MAX_OBSTACLES || (n > 0 && obs == nullptr)) return PL_EINVAL;
  try {
    for (int i = 0; i < n; i++) {
      if (!obstacle_ok(obs[i])) {
        if (!finn(obs[i].a, 3) || !fin(obs[i].radius_m) ||
            (obs[i].kind == PL_CAPSULE && !finn(obs[i].b, 3)))
          return PL_ENONFINITE;
        return PL_EINVAL;
      }
    }
    std::vector<pl_obstacle> v(obs, obs + n);
    for (pl_obstacle &o : v)
      if (o.kind == PL_SPHERE) o.b[0] = o.b[1] = o.b[2] = 0.0;
    bool same = v.size() == m->obs.size();
    for (size_t i = 0; same && i < v.size(); i++) same = same_obstacle(v[i], m->obs[i]);
    if (same) return PL_OK;
    std::unique_ptr<octomap::OcTree> tree(new octomap::OcTree(m->cell_m));
    long nocc = 0;
    const int e = build_tree(*tree, m->cell_m, m->margin_m, v, &nocc);
    if (e != PL_OK) return e;
    m->tp.swap(tree);
    m->obs.swap(v);
    m->n_occupied = nocc;
    m->version++;
    return PL_OK;
  } catch (const std::bad_alloc &) {
    return PL_ENOMEM;
  } catch (...) {
    return PL_EINTERNAL;
  }
}

uint64_t pl_map_version(const pl_map *m) { return m == nullptr ? 0 : m->version; }

int pl_map_occupied(const pl_map *m, const double p[3]) {
  if (m == nullptr || p == nullptr) return PL_EINVAL;
  if (!finn(p, 3)) return PL_ENONFINITE;
  try {
    octomap::OcTreeKey key;
    if (!key_of(m->tree(), p, key)) return PL_ERANGE;
    return map_occupied_key(m->tree(), key);
  } catch (...) {
    return PL_EINTERNAL;
  }
}

int pl_map_get_info(const pl_map *m, pl_map_info *info) {
  if (m == nullptr || info == nullptr) return PL_EINVAL;
  info->cell_m = m->cell_m;
  info->margin_m = m->margin_m;
  info->n_obstacles = (int)m->obs.size();
  info->n_occupied = m->n_occupied;
  info->version = m->version;
  return PL_OK;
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

int pl_fmm(const pl_map *map, const pl_params *p, const double start[3], const double goal[3],
           double *arrival, long arrival_cap, double (*path)[3], int path_cap, pl_fmm_out *out) {
  if (map == nullptr || p == nullptr || start == nullptr || goal == nullptr || out == nullptr)
    return PL_EINVAL;
  if ((arrival != nullptr && arrival_cap < 1) || (path != nullptr && path_cap < 1))
    return PL_EINVAL;
  try {
    std::memset(out, 0, sizeof *out);
    const int e = params_ok(p);
    if (e != PL_OK) return e;
    if (p->cell_m != map->cell_m || p->margin_m != map->margin_m) return PL_EMAPPARAMS;
    if (!finn(start, 3) || !finn(goal, 3)) return PL_ENONFINITE;
    Grid g;
    FmmResult fr;
    const int r = fmm_run(*map, *p, Vec3(start[0], start[1], start[2]),
                          Vec3(goal[0], goal[1], goal[2]), arrival != nullptr, g, fr);
    out->nx = g.nx;
    out->ny = g.ny;
    out->nz = g.nz;
    for (int i = 0; i < 3; i++) out->origin[i] = g.origin(i);
    out->n_blocked = fr.n_blocked;
    out->start_arrival_m = fr.start_arrival;
    out->n_path = (int)fr.path.size();
    out->path_len_m = fr.path_len;
    if (arrival != nullptr && g.ncell > 0) {
      if (arrival_cap < g.ncell) return PL_EGRID;
      std::memcpy(arrival, g.T.data(), sizeof(double) * (size_t)g.ncell);
    }
    if (path != nullptr)
      for (int i = 0; i < (int)fr.path.size() && i < path_cap; i++)
        for (int a = 0; a < 3; a++) path[i][a] = fr.path[(size_t)i](a);
    return r;
  } catch (const std::bad_alloc &) {
    return PL_ENOMEM;
  } catch (...) {
    return PL_EINTERNAL;
  }
}

}  // extern "C"
