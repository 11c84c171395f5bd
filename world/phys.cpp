/* phys.cpp — Bullet (double precision) multibody adapter behind phys.h.
 *
 * Frames.  B: bus frame, origin at the bus geometric centre (DESIGN.md
 * section 3).  P: principal frame of the rigid base, origin at the COM,
 * axes the eigenvectors of I_B.  Bullet's btMultiBody stores only a diagonal
 * base inertia, so the base is built in P; every body keeps q_BP (P -> B)
 * and com_B, and this file converts between the bus frame the callers see and
 * Bullet's base:
 *   q_WP  = q_WB (x) q_BP                  (Bullet stores q_PW = q_WP^-1)
 *   r_com = r + R_WB com_B
 *   v_com = v + w_W x (R_WB com_B)          (rigid body, w_W = R_WB w_B)
 * and back, with v = v_com + w_W x (r - r_com).
 *
 * Determinism: one thread, a fixed creation order, no randomness; the
 * principal axes come from a fixed Jacobi iteration (below), so identical
 * specs give identical bases bit for bit.
 *
 * Exceptions (std::bad_alloc, anything from Bullet) are caught at every
 * extern "C" entry and returned as PHYS_ERR_NOMEM / PHYS_ERR_BULLET.
 */
#include "phys.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

static_assert(sizeof(btScalar) == 8, "swarmdock needs Bullet built with BT_USE_DOUBLE_PRECISION");

namespace {

/* Generalised-velocity clamp.  Bullet's default (100) is applied to every
 * coordinate velocity, base linear velocity included (NOTES.md); ours are
 * metres per second in a swarm-centred frame, so 1e4 is never reached. */
constexpr double kMaxCoordinateVelocity = 1e4;

/* One cubesat.  Links (EHS joints) will be added to `mb` later; everything
 * about the base frame lives here so the link code only adds members. */
struct Body {
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btBoxShape> box;             /* bus box, in B */
  std::unique_ptr<btCompoundShape> base_shape; /* the box placed in P */
  std::unique_ptr<btMultiBodyLinkCollider> base_col;
  double mass_kg = 0;
  double I_B[3][3] = {};   /* as given */
  btVector3 com_B;         /* [m] */
  btQuaternion q_BP;       /* P -> B */
  btVector3 force_W;       /* pending wrench for the next step */
  btVector3 torque_B;
};

/* Cyclic Jacobi eigen-decomposition of a symmetric 3x3 matrix (Numerical
 * Recipes 11.1 rotations).  V's columns are the eigenvectors, lam the
 * eigenvalues.  A diagonal input is returned untouched (V = identity
 * exactly), and near-diagonal inputs only rotate a little, so the columns stay
 * close to the input axes. */
void jacobi3(const double A_in[3][3], double V[3][3], double lam[3]) {
  double A[3][3];
  std::memcpy(A, A_in, sizeof A);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) V[i][j] = (i == j) ? 1.0 : 0.0;
  static const int P[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < 64; sweep++) {
    const double off = std::fabs(A[0][1]) + std::fabs(A[0][2]) + std::fabs(A[1][2]);
    const double diag = std::fabs(A[0][0]) + std::fabs(A[1][1]) + std::fabs(A[2][2]);
    if (off == 0.0 || off <= 1e-18 * diag) break;
    for (const auto &pq : P) {
      const int p = pq[0], q = pq[1];
      const double apq = A[p][q];
      if (apq == 0.0) continue;
      const double theta = (A[q][q] - A[p][p]) / (2.0 * apq);
      double t;
      if (std::fabs(theta) > 1e150)
        t = 0.5 / theta;
      else
        t = (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
      const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
      /* A <- J^T A J, V <- V J with J = identity except
       * J[p][p] = J[q][q] = c, J[p][q] = s, J[q][p] = -s. */
      for (int k = 0; k < 3; k++) { /* columns: A J */
        const double akp = A[k][p], akq = A[k][q];
        A[k][p] = c * akp - s * akq;
        A[k][q] = s * akp + c * akq;
      }
      for (int k = 0; k < 3; k++) { /* rows: J^T (A J) */
        const double apk = A[p][k], aqk = A[q][k];
        A[p][k] = c * apk - s * aqk;
        A[q][k] = s * apk + c * aqk;
      }
      A[p][q] = A[q][p] = 0.0;
      for (int k = 0; k < 3; k++) {
        const double vkp = V[k][p], vkq = V[k][q];
        V[k][p] = c * vkp - s * vkq;
        V[k][q] = s * vkp + c * vkq;
      }
    }
  }
  for (int i = 0; i < 3; i++) lam[i] = A[i][i];
}

/* Canonical principal frame: assign the eigenvectors to the bus axes they are
 * closest to (the permutation maximising sum |V(i, perm i)|, first one on a
 * tie), make V(0,0), V(1,1) >= 0 and the frame right-handed (flip column 2).
 * Same input, same frame; a diagonal tensor gives P = B exactly.  This plays
 * the role of "sort the eigenvalues" while keeping q_BP near identity. */
void canonical_axes(double V[3][3], double lam[3]) {
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  int best = 0;
  double best_score = -1.0;
  for (int k = 0; k < 6; k++) {
    double score = 0.0;
    for (int i = 0; i < 3; i++) score += std::fabs(V[i][perms[k][i]]);
    if (score > best_score) {
      best_score = score;
      best = k;
    }
  }
  double W[3][3], l[3];
  for (int i = 0; i < 3; i++) {
    const int src = perms[best][i];
    l[i] = lam[src];
    for (int r = 0; r < 3; r++) W[r][i] = V[r][src];
  }
  for (int i = 0; i < 2; i++)
    if (W[i][i] < 0.0)
      for (int r = 0; r < 3; r++) W[r][i] = -W[r][i];
  const double det = W[0][0] * (W[1][1] * W[2][2] - W[1][2] * W[2][1]) -
                     W[0][1] * (W[1][0] * W[2][2] - W[1][2] * W[2][0]) +
                     W[0][2] * (W[1][0] * W[2][1] - W[1][1] * W[2][0]);
  if (det < 0.0)
    for (int r = 0; r < 3; r++) W[r][2] = -W[r][2];
  std::memcpy(V, W, sizeof W);
  std::memcpy(lam, l, sizeof l);
}

bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

btVector3 to_bt(const double v[3]) { return btVector3(v[0], v[1], v[2]); }

void from_bt(const btVector3 &v, double out[3]) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

/* Scalar-first (w, x, y, z) <-> btQuaternion(x, y, z, w). */
btQuaternion quat_to_bt(const double q[4]) { return btQuaternion(q[1], q[2], q[3], q[0]); }

void quat_from_bt(const btQuaternion &q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

/* Bus-frame pose and velocity of a body, from Bullet's base state. */
struct BusState {
  btQuaternion q_WB;
  btVector3 r, v, w_B, r_com, v_com;
};

BusState bus_state(const Body &b) {
  const btMultiBody &mb = *b.mb;
  BusState s;
  /* m_baseQuat is q_PW; q_WB = q_WP (x) q_BP^-1 = (q_BP (x) q_PW)^-1. */
  s.q_WB = (b.q_BP * mb.getWorldToBaseRot()).inverse();
  s.r_com = mb.getBasePos();
  s.v_com = mb.getBaseVel();
  const btVector3 w_W = mb.getBaseOmega();
  const btVector3 com_W = quatRotate(s.q_WB, b.com_B);
  s.r = s.r_com - com_W;
  s.v = s.v_com - w_W.cross(com_W);
  s.w_B = quatRotate(s.q_WB.inverse(), w_W);
  return s;
}

} // namespace

struct phys_world {
  double dt_s;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world;
  std::vector<std::unique_ptr<Body>> bodies; /* stable addresses for Bullet */

  phys_world(double dt, int iterations)
      : dt_s(dt), dispatcher(&collision_config),
        world(&dispatcher, &broadphase, &solver, &collision_config) {
    world.setGravity(btVector3(0, 0, 0));
    world.getSolverInfo().m_numIterations = iterations;
  }
  ~phys_world() {
    /* Bullet objects reference each other: detach from the world first. */
    for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) {
      Body &b = **it;
      if (b.base_col) world.removeCollisionObject(b.base_col.get());
      if (b.mb) world.removeMultiBody(b.mb.get());
    }
    bodies.clear();
  }
  phys_world(const phys_world &) = delete;
  phys_world &operator=(const phys_world &) = delete;
};

extern "C" {

int phys_create(phys_world **out, double dt_s, int solver_iterations) {
  if (!out) return PHYS_ERR_ARG;
  *out = nullptr;
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || solver_iterations < 1) return PHYS_ERR_ARG;
  try {
    *out = new phys_world(dt_s, solver_iterations);
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

void phys_destroy(phys_world *w) {
  try {
    delete w;
  } catch (...) {
    /* nothing sensible to do while tearing down */
  }
}

int phys_add_body(phys_world *w, const phys_body_spec *spec) {
  if (!w || !spec) return PHYS_ERR_ARG;
  /* --- validate ---------------------------------------------------------- */
  if (!std::isfinite(spec->mass_kg) || spec->mass_kg <= 0.0) return PHYS_ERR_ARG;
  if (!finite3(spec->com_B) || !finite3(spec->half_extents_B) || !finite3(spec->r) ||
      !finite3(spec->v) || !finite3(spec->w_B))
    return PHYS_ERR_ARG;
  for (int i = 0; i < 3; i++) {
    if (!(spec->half_extents_B[i] > 0.0)) return PHYS_ERR_ARG;
    if (!finite3(spec->I_B[i])) return PHYS_ERR_ARG;
  }
  double tr = spec->I_B[0][0] + spec->I_B[1][1] + spec->I_B[2][2];
  if (!(tr > 0.0)) return PHYS_ERR_ARG;
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++)
      if (std::fabs(spec->I_B[i][j] - spec->I_B[j][i]) > 1e-12 * tr) return PHYS_ERR_ARG;
  const double qn = std::sqrt(spec->q[0] * spec->q[0] + spec->q[1] * spec->q[1] +
                              spec->q[2] * spec->q[2] + spec->q[3] * spec->q[3]);
  if (!std::isfinite(qn) || std::fabs(qn - 1.0) > 1e-6) return PHYS_ERR_ARG;

  /* Symmetrise exactly (upper triangle wins) and diagonalise. */
  double I[3][3], V[3][3], lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i][j] = (j >= i) ? spec->I_B[i][j] : spec->I_B[j][i];
  jacobi3(I, V, lam);
  canonical_axes(V, lam);
  for (int i = 0; i < 3; i++)
    if (!(lam[i] > 0.0)) return PHYS_ERR_ARG; /* not positive definite */

  try {
    auto b = std::make_unique<Body>();
    b->mass_kg = spec->mass_kg;
    std::memcpy(b->I_B, spec->I_B, sizeof b->I_B);
    b->com_B = to_bt(spec->com_B);
    const btMatrix3x3 R_BP(V[0][0], V[0][1], V[0][2], V[1][0], V[1][1], V[1][2], V[2][0], V[2][1],
                           V[2][2]);
    R_BP.getRotation(b->q_BP);
    b->q_BP.normalize();
    b->force_W.setZero();
    b->torque_B.setZero();

    btQuaternion q_WB = quat_to_bt(spec->q);
    q_WB /= qn;
    const btQuaternion q_WP = q_WB * b->q_BP;
    const btVector3 w_W = quatRotate(q_WB, to_bt(spec->w_B));
    const btVector3 com_W = quatRotate(q_WB, b->com_B);

    /* Floating base, 0 links for now; canSleep = false. */
    b->mb = std::make_unique<btMultiBody>(0, spec->mass_kg, btVector3(lam[0], lam[1], lam[2]),
                                          false, false);
    btMultiBody &mb = *b->mb;
    mb.finalizeMultiDof();
    mb.setBasePos(to_bt(spec->r) + com_W);
    mb.setWorldToBaseRot(q_WP.inverse());
    mb.setBaseVel(to_bt(spec->v) + w_W.cross(com_W));
    mb.setBaseOmega(w_W);
    mb.setLinearDamping(0.0);
    mb.setAngularDamping(0.0);
    mb.setCanSleep(false);
    mb.setUseGyroTerm(true);
    mb.setMaxCoordinateVelocity(kMaxCoordinateVelocity);
    mb.setHasSelfCollision(false);

    /* Collider: required or joint motors are ignored (NOTES.md).  The bus box
     * is axis-aligned in B and centred on the bus origin, i.e. at
     * -R_PB com_B in P.  Mask 0: it never collides until contacts arrive. */
    b->box = std::make_unique<btBoxShape>(to_bt(spec->half_extents_B));
    b->base_shape = std::make_unique<btCompoundShape>(false, 1);
    const btQuaternion q_PB = b->q_BP.inverse();
    b->base_shape->addChildShape(btTransform(q_PB, quatRotate(q_PB, -b->com_B)), b->box.get());
    b->base_col = std::make_unique<btMultiBodyLinkCollider>(&mb, -1);
    btMultiBodyLinkCollider &col = *b->base_col;
    col.setCollisionShape(b->base_shape.get());
    col.setWorldTransform(mb.getBaseWorldTransform());
    col.setActivationState(DISABLE_DEACTIVATION);
    mb.setBaseCollider(&col);

    w->bodies.push_back(nullptr); /* may throw: before touching the world */
    w->world.addMultiBody(&mb);
    w->world.addCollisionObject(&col, btBroadphaseProxy::DefaultFilter, 0);
    w->bodies.back() = std::move(b);
    return (int)(w->bodies.size() - 1);
  } catch (const std::bad_alloc &) {
    if (!w->bodies.empty() && !w->bodies.back()) w->bodies.pop_back();
    return PHYS_ERR_NOMEM;
  } catch (...) {
    if (!w->bodies.empty() && !w->bodies.back()) w->bodies.pop_back();
    return PHYS_ERR_BULLET;
  }
}

size_t phys_body_count(const phys_world *w) { return w ? w->bodies.size() : 0; }

int phys_set_wrench(phys_world *w, size_t body, const double force_W[3], const double torque_B[3]) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  static const double zero[3] = {0, 0, 0};
  if (!force_W) force_W = zero;
  if (!torque_B) torque_B = zero;
  if (!finite3(force_W) || !finite3(torque_B)) return PHYS_ERR_ARG;
  Body &b = *w->bodies[body];
  b.force_W = to_bt(force_W);
  b.torque_B = to_bt(torque_B);
  return PHYS_OK;
}

int phys_step(phys_world *w) {
  if (!w) return PHYS_ERR_ARG;
  try {
    for (auto &bp : w->bodies) {
      Body &b = *bp;
      /* Bullet wants both in world axes at the COM, and clears them after
       * every stepSimulation call. */
      const btQuaternion q_WB = (b.q_BP * b.mb->getWorldToBaseRot()).inverse();
      b.mb->addBaseForce(b.force_W);
      b.mb->addBaseTorque(quatRotate(q_WB, b.torque_B));
      b.force_W.setZero();
      b.torque_B.setZero();
    }
    /* maxSubSteps = 0: exactly one internal step of dt (NOTES.md; see
     * btDiscreteDynamicsWorld::stepSimulation, "variable timestep" branch). */
    const int n = w->world.stepSimulation(w->dt_s, 0, w->dt_s);
    if (n != 1) return PHYS_ERR_BULLET;
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_get_state(const phys_world *w, size_t body, phys_body_state *out) {
  if (!w || !out || body >= w->bodies.size()) return PHYS_ERR_ARG;
  try {
    const BusState s = bus_state(*w->bodies[body]);
    from_bt(s.r, out->r);
    quat_from_bt(s.q_WB, out->q);
    from_bt(s.v, out->v);
    from_bt(s.w_B, out->w_B);
    from_bt(s.r_com, out->r_com);
    from_bt(s.v_com, out->v_com);
    return PHYS_OK;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_get_mass(const phys_world *w, size_t body, double *mass_kg, double I_B[3][3]) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  const Body &b = *w->bodies[body];
  if (mass_kg) *mass_kg = b.mass_kg;
  if (I_B) std::memcpy(I_B, b.I_B, sizeof b.I_B);
  return PHYS_OK;
}

uint64_t phys_digest(const phys_world *w, uint64_t h) {
  if (!w) return h;
  const auto mix = [&h](double x) {
    unsigned char bytes[sizeof x];
    std::memcpy(bytes, &x, sizeof x);
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 0x100000001b3ULL; /* FNV-1a 64 prime */
    }
  };
  try {
    for (const auto &bp : w->bodies) {
      const BusState s = bus_state(*bp);
      double q[4];
      quat_from_bt(s.q_WB, q);
      for (int i = 0; i < 3; i++) mix(s.r[i]);
      for (int i = 0; i < 4; i++) mix(q[i]);
      for (int i = 0; i < 3; i++) mix(s.v[i]);
      for (int i = 0; i < 3; i++) mix(s.w_B[i]);
    }
  } catch (...) {
    /* bus_state allocates nothing; keep the boundary exception-free anyway */
  }
  return h;
}

const char *phys_strerror(int r) {
  switch (r) {
  case PHYS_OK: return "ok";
  case PHYS_ERR_ARG: return "bad argument";
  case PHYS_ERR_NOMEM: return "out of memory";
  case PHYS_ERR_BULLET: return "exception inside Bullet";
  default: return "unknown phys error";
  }
}

} /* extern "C" */
