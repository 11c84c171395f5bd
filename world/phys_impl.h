/* phys_impl.h — PRIVATE to the Bullet adapter (world/phys*.cpp; and
 * tests/bench/bench_bare.cpp, which steps the adapter's bodies with a bare
 * Bullet loop).  Not an interface: callers use phys.h.
 *
 * The adapter's state (phys_world, one Body per cubesat, its EHS links,
 * latches) and the functions its files share, in namespace phys:
 *   phys.cpp           the extern "C" entry points of phys.h: argument
 *                      checks, the exception boundary, the step sequence,
 *                      the getters and their caches, the digest;
 *   phys_build.cpp     a cubesat as a btMultiBody: principal axes, EHS
 *                      links, colliders, gears and end stops;
 *   phys_load.cpp      the loads of a step: wrenches, tip wrenches, joint
 *                      efforts, the orbit field;
 *   phys_momentum.cpp  momenta of a multibody and the momentum projection;
 *   phys_freeze.cpp    port freezing (the reduced model of a cubesat);
 *   phys_contact.cpp   contacts and latches.
 * Functions here may throw (std::bad_alloc, anything from Bullet); only
 * phys.cpp's entry points catch.  Frames and the mechanisms: docs/physics.md
 * ("The boom in the world", "Momentum projection", "Port freezing").
 */
#ifndef SD_PHYS_IMPL_H
#define SD_PHYS_IMPL_H

#include "orbit.h"
#include "phys.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

static_assert(sizeof(btScalar) == 8, "swarmdock needs Bullet built with BT_USE_DOUBLE_PRECISION");

namespace phys {

/* Generalised-velocity clamp.  Bullet's default (100) is applied to every
 * coordinate velocity, base linear velocity included (docs/physics.md,
 * "Bullet pitfalls the code relies on"); ours are metres per second in a
 * swarm-centred frame, so 1e4 is never reached. */
constexpr double kMaxCoordinateVelocity = 1e4;
constexpr int kMaxSegments = 16;
/* Stack room for the links of one cubesat (base + up to 4 EHS of <= 8). */
constexpr int kStackLinks = 1 + PHYS_MAX_EHS * 8;

/* A link collider that also honours a list of objects it must not touch
 * (a latched pair of end effectors): Bullet's btMultiBodyLinkCollider
 * overrides checkCollideWithOverride for self-collision and so never
 * consults btCollisionObject's own ignore list -- latched tips kept their
 * contact, which fought the latch (a load growing as 1/dt). */
struct LinkCollider : btMultiBodyLinkCollider {
  std::vector<const btCollisionObject *> ignore;
  LinkCollider(btMultiBody *mb, int link) : btMultiBodyLinkCollider(mb, link) {}
  bool checkCollideWithOverride(const btCollisionObject *co) const override {
    for (const btCollisionObject *o : ignore)
      if (o == co) return false;
    return btMultiBodyLinkCollider::checkCollideWithOverride(co);
  }
};

/* The links of one EHS (phys.h, ehs_geom.h).  Link indices into the body's
 * btMultiBody; the extension chain is ext0 .. ext0 + n_ext - 1: k scissor
 * segments then the tip, joint j moving c_j e with c = (1/(2k), 1/k, ...,
 * 1/k, 1/(2k)). */
struct EhsLinks {
  int l3 = -1, l2 = -1, ext0 = -1, n_ext = 0;
  /* The port's J3 link in the multibody in the world (the port's links are
   * a3, a3 + 1 and a3 + 2 .. a3 + 1 + n_ext there, as l3, l2, ext0 .. are
   * in mb): l3 while mb is in the world, its index in Body::red while
   * another port is frozen, -1 while this one is (phys_freeze_ports). */
  int a3 = -1;
  double x_folded = 0, x_max = 0;
  double tau3 = 0, tau2 = 0, f_x = 0; /* pending efforts for the next step */
  double w[kMaxSegments + 1] = {};    /* share of f_x on chain joint j (phys_build.cpp) */
  btVector3 tip_F{0, 0, 0}, tip_tau{0, 0, 0}; /* pending tip wrench (world), phys_add_tip_wrench */
  bool tip_set = false;
};

/* Bus-frame pose and velocity of a body, from Bullet's base state. */
struct BusState {
  btQuaternion q_WB;
  btVector3 r, v, w_B, r_com, v_com;
};

/* One cubesat: the base is the bus, the EHS are links. */
struct Body {
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btBoxShape> box;             /* bus box, in B */
  std::unique_ptr<btCompoundShape> base_shape; /* the box placed in P */
  std::unique_ptr<LinkCollider> base_col;
  double mass_kg = 0;
  double I_B[3][3] = {};   /* as given */
  btVector3 com_B;         /* [m] */
  btQuaternion q_BP;       /* P -> B */
  btVector3 force_W;       /* pending wrench for the next step */
  btVector3 torque_B;
  std::vector<EhsLinks> ehs;
  std::vector<std::unique_ptr<btCollisionShape>> link_shapes;
  std::vector<std::unique_ptr<LinkCollider>> link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  /* Frozen ports (phys_freeze_ports): while any port is frozen the cubesat
   * is stepped as `red`, a multibody whose base is the bus with the frozen
   * EHS as one rigid composite (the composite mass properties of their
   * configuration at freezing) and whose links are the other ports' own;
   * `mb` is out of the world and follows red (sync_reduced), so every
   * getter reads mb either way.  With every port frozen red is one rigid
   * body without links (phys_freeze). */
  unsigned frozen_mask = 0;                     /* bit k: port k frozen */
  std::unique_ptr<btMultiBody> red;
  std::unique_ptr<btCompoundShape> red_shape;   /* bus box + frozen ports' parts, in R */
  std::unique_ptr<LinkCollider> red_col;
  std::vector<std::unique_ptr<LinkCollider>> red_link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> red_constraints;
  std::vector<int> red_child_link; /* mb link of each child of red_shape, -1 the bus box */
  std::vector<int> red_to_mb;      /* mb link of each red link */
  btQuaternion q_RP;       /* mb's base frame P in red's base frame R */
  btVector3 r_RP;          /* [m] mb's base origin (the bus COM) in R */
  std::vector<phys_ehs_spec> specs; /* as given: red's links are built from them */
  btMultiBody &active() { return red ? *red : *mb; }
  const btMultiBody &active() const { return red ? *red : *mb; }
  bool all_frozen() const { return red && !ehs.empty() && frozen_mask == (1u << ehs.size()) - 1u; }
  /* What phys_get_state and phys_get_ehs_state return, kept while the
   * world's state version (phys_world::ver) is the one they were computed
   * at: the world reads every port several times per step (drives,
   * magnets, captures, Sensors, Truth), and each read walked the chain and
   * computed every link's velocity.  Same function of the same state, so
   * bit-identical to recomputing. */
  mutable uint64_t bus_ver = 0, ehs_ver = 0, ehs_v_ver = 0; /* 0: never valid; ehs_v_ver
                                                  for the tips' velocities */
  mutable BusState bus_cache;
  mutable std::vector<phys_ehs_state> ehs_cache;
};

/* Linear momentum p, angular momentum L about the system COM c, total mass
 * M and the locked inertia about c (I_c) of one multibody, world frame. */
struct Momentum {
  btVector3 p, L, c;
  btMatrix3x3 I_c;
  double M;
};

/* External load on one cubesat over a step: total force and moment about
 * the world origin, both held at the start configuration as Bullet holds
 * them (a mid-step moment arm makes a rotating, pushed body drift by |arm|
 * |F| w dt per step; tests/physics ehs_folded_is_rigid). */
struct Load {
  btVector3 F{0, 0, 0}, M_O{0, 0, 0};
};

/* A rigid latch between two end effectors (phys_latch). */
struct Latch {
  size_t a = 0, b = 0;
  int ka = -1, kb = -1;
  double F_hold = 0.0;                             /* [N] */
  std::unique_ptr<btMultiBodyFixedConstraint> c;   /* null once released */
  btVector3 pivot_b;                               /* in b's tip link frame (a's: its origin) */
  btMatrix3x3 frame_b;                             /* a's tip axes in b's tip link frame */
  double load_N = 0.0, moment_Nm = 0.0;            /* last step */
};

/* ---- small conversions -------------------------------------------------- */

inline bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

inline btVector3 to_bt(const double v[3]) { return btVector3(v[0], v[1], v[2]); }

inline void from_bt(const btVector3 &v, double out[3]) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

/* Scalar-first (w, x, y, z) <-> btQuaternion(x, y, z, w). */
inline btQuaternion quat_to_bt(const double q[4]) { return btQuaternion(q[1], q[2], q[3], q[0]); }

inline void quat_from_bt(const btQuaternion &q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

} // namespace phys

struct phys_world {
  double dt_s;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world;
  std::vector<std::unique_ptr<phys::Body>> bodies; /* stable addresses for Bullet */
  bool conserve = true;                      /* momentum projection, phys_set_conserve_momentum */
  std::vector<phys::Momentum> after;         /* each body's momentum after the last projected step */
  std::vector<phys::Load> loads;             /* this step's external loads, per body */
  orbit_params orbit;                        /* model none unless phys_set_orbit */
  int64_t steps = 0;                         /* steps taken: time = steps dt */
  std::vector<phys::Latch> latches;          /* id = index; released ones stay, empty */
  std::vector<phys_contact> contacts;        /* the last step's, phys_contacts */
  int contact_mask = 0;                      /* collision mask of every collider */
  uint64_t ver = 1;                          /* state version: bumped by every change of any
                                                body's pose, twist or joints (Body caches) */

  phys_world(double dt, int iterations)
      : dt_s(dt), dispatcher(&collision_config),
        world(&dispatcher, &broadphase, &solver, &collision_config) {
    world.setGravity(btVector3(0, 0, 0));
    orbit_default_params(&orbit);
    world.getSolverInfo().m_numIterations = iterations;
  }
  ~phys_world() {
    /* Bullet objects reference each other: detach from the world first. */
    for (auto &l : latches)
      if (l.c) world.removeMultiBodyConstraint(l.c.get());
    latches.clear();
    for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) {
      phys::Body &b = **it;
      if (b.red) {
        for (auto &c : b.red_constraints) world.removeMultiBodyConstraint(c.get());
        for (auto &c : b.red_link_cols) world.removeCollisionObject(c.get());
        world.removeCollisionObject(b.red_col.get());
        world.removeMultiBody(b.red.get());
        continue;
      }
      for (auto &c : b.constraints) world.removeMultiBodyConstraint(c.get());
      for (auto &c : b.link_cols) world.removeCollisionObject(c.get());
      if (b.base_col) world.removeCollisionObject(b.base_col.get());
      if (b.mb) world.removeMultiBody(b.mb.get());
    }
    bodies.clear();
  }
  phys_world(const phys_world &) = delete;
  phys_world &operator=(const phys_world &) = delete;
};

namespace phys {

/* ---- phys_build.cpp ----------------------------------------------------- */

/* Cyclic Jacobi eigen-decomposition of a symmetric 3x3 matrix: V's columns
 * the eigenvectors, lam the eigenvalues (a diagonal input gives V = 1). */
void jacobi3(const double A_in[3][3], double V[3][3], double lam[3]);
/* The eigenvectors assigned to the axes they are closest to, right-handed:
 * same input, same frame; a diagonal tensor gives P = B exactly. */
void canonical_axes(double V[3][3], double lam[3]);
/* The bus-frame state of b from mb's base. */
BusState bus_state(const Body &b);
/* The links of one EHS on m from link l3 on, J3's parent the base: q_MA
 * rotates the base frame's vectors into the mount frame M, C_A is the box
 * centre from the base COM in base axes. */
void setup_port_links(btMultiBody &m, int l3, const phys_ehs_spec &es, const btQuaternion &q_MA,
                      const btVector3 &C_A);
/* The mount frame of es from the base frame P of b (q_MP) and its box
 * centre from the bus COM in P axes (C_P). */
void port_mount(const Body &b, const phys_ehs_spec &es, btQuaternion *q_MP, btVector3 *C_P);
/* Link i's frame in world (its COM and axes). */
btTransform link_world_transform(const btMultiBody &mb, int i);
/* Gears and end stops of the port whose J3 link is l3 on mb. */
void make_port_constraints(btMultiBody *mb, int l3, int n_ext, const phys_ehs_spec &es,
                           std::vector<std::unique_ptr<btMultiBodyConstraint>> &out);
/* phys_add_body after the null checks: the index, or PHYS_EINVAL. */
int add_body(phys_world *w, const phys_body_spec *spec);

/* ---- phys_load.cpp ------------------------------------------------------ */

/* Every body's loads for the next step (the pending wrenches and efforts,
 * cleared; with an orbit, its field at the step's start) into Bullet and
 * w->loads. */
void apply_loads(phys_world *w, const orbit_field &field);
/* The leapfrog start of the orbit's field for a body added or an orbit set. */
void orbit_half_kick(phys_world *w, Body &b);

/* ---- phys_momentum.cpp -------------------------------------------------- */

/* Every link frame of mb in world, index 0 the base and i + 1 link i;
 * caller arrays of n_links + 1. */
void link_frames(const btMultiBody &mb, btMatrix3x3 *R, btVector3 *po);
/* With `in`, only the base and the links i with in[i] (a composite's mass
 * properties and momentum); without, the whole multibody. */
Momentum momentum_of(const btMultiBody &mb, const std::vector<char> *in = nullptr);
/* The momentum projection of the step just taken, group by group. */
void conserve_groups(phys_world *w);

/* ---- phys_freeze.cpp ---------------------------------------------------- */

/* mb follows red (a cubesat with frozen ports). */
void sync_reduced(Body &b);
/* Freeze exactly the ports of `mask` (phys_freeze_ports); PHYS_ESTATE for
 * a latched port. */
int set_frozen(phys_world *w, size_t body, unsigned mask);

/* ---- phys_contact.cpp --------------------------------------------------- */

/* The tip link of port e in a model whose J3 link for it is a3. */
inline int tip_of(const EhsLinks &e, int a3) { return a3 + 1 + e.n_ext; }
/* The collider of port k's end effector in the model in the world. */
LinkCollider *tip_collider(Body &b, size_t k);
/* A latch's constraint between links la of A and lb of B at its pose. */
std::unique_ptr<btMultiBodyFixedConstraint> latch_constraint(btMultiBody *A, int la, btMultiBody *B,
                                                             int lb, const Latch &l, double dt);
/* Let two colliders touch or not. */
void set_touch(phys_world *w, LinkCollider &a, LinkCollider &b, bool touch);
/* phys_latch after its checks: the latch id. */
int latch_add(phys_world *w, size_t a, int ka, size_t b, int kb, double F_hold_N);
/* phys_unlatch after its checks. */
void latch_remove(phys_world *w, int id);
/* The contacts of the step just taken into w->contacts. */
void collect_contacts(phys_world *w);
/* Every latch's load of the step just taken. */
void read_latch_loads(phys_world *w);

} // namespace phys

#endif
