// planner_fmm.cpp — stage 1 of the planner (planner.h, pl_fmm): the Fast
// Marching Method on the map's voxels and the path traced down its arrival
// field.
#include <algorithm>
#include <cstring>
#include <new>

#include "planner_impl.h"

namespace {

using namespace pl_impl;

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

}  // namespace

namespace pl_impl {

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

  // Path: gradient descent from the start (docs/guidance.md, "Planner", stage 1).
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

}  // namespace pl_impl

extern "C" {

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
