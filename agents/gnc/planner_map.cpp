// planner_map.cpp — the planner's map (planner.h, pl_map_*): the obstacles
// rasterised into an OcTree, and the obstacle geometry the other stages share.
#include <algorithm>
#include <new>

#include "planner_impl.h"

namespace pl_impl {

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

bool key_of(const octomap::OcTree &tree, const double p[3], octomap::OcTreeKey &key) {
  if (!finn(p, 3)) return false;
  return tree.coordToKeyChecked(p[0], p[1], p[2], key);
}

int map_occupied_key(const octomap::OcTree &tree, const octomap::OcTreeKey &key) {
  const octomap::OcTreeNode *node = tree.search(key);
  return (node != nullptr && tree.isNodeOccupied(node)) ? 1 : 0;
}

}  // namespace pl_impl

namespace {

using namespace pl_impl;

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

// Rasterise the obstacles (planner.h, map): a voxel is occupied when its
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

}  // namespace

extern "C" {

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

}  // extern "C"
