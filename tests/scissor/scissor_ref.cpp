/* scissor_ref.cpp — the 24-link scissor boom reference (scissor_ref.h).
 *
 * Geometry (boom frame: origin O = the bar's reference point on the boom
 * axis, +x along the boom, +y lateral in the scissor plane, joints about z).
 * Pair i = 1 .. N+2 (N = 10 intermediate pairs, plus the first and the last,
 * 2N+4 = 24 links of length 2 L_L) is an X of links A_i and B_i pinned at
 * their centres c_i on the axis; h = sqrt(L_L^2 - y^2) is the axial
 * projection of a half link:
 *
 *     bar (prismatic along y at x = 0; y = its coordinate)
 *      |
 *  +y  F===o A1 inner          o B1 outer = A2 inner    ...  o B12 outer - SB
 *      |     `.            .'     `.            .'             |
 *   0  O-------`-- P1 (X) '----------`-- c2 (X) ---- ... c12 --T------* contact
 *      |     .'   pivot    `.     .'            `.             |      point
 *  -y  |   o B1 inner          o A1 outer = B2 inner ...  o A12 outer - SA
 *      |<-L_B->|<--h-->|<------ 2h ------>|  ...  |<--h-->|<-L_E->|
 *     x=0     L_B (A1's and B1's inner ends are at L_B - h: behind the
 *                  bar once h > L_B; F slides along the bar to follow)
 *
 *  * The bar is a prismatic link of the bus moving along y at axial x = 0
 *    (O).  A follower F slides along the bar (prismatic along x) and is
 *    pinned to the inner end of A_1: the bar sets that end's lateral
 *    position, y = the bar coordinate = the lateral displacement of the
 *    inner link ends (B_1's inner end sits at -y by symmetry).
 *  * The first pair is the lever: A_1 and B_1 pivot at their centres on
 *    the bus at P1 = (L_B, 0) ("the first link pivots at L_B").  Its inner
 *    halves point back toward the bar, its outer halves start the boom:
 *    the first pair contributes ONE half-link projection h ahead of P1.
 *  * Pairs 2 .. N+2 (the N intermediate pairs and the last pair) are full
 *    X's, 2h each: B_{i+1}'s inner end is pinned to A_i's outer end (tree
 *    joint), A_{i+1} to B_{i+1} at the centre c_{i+1} = c_i + 2h (tree
 *    joint), A_{i+1}'s inner end to B_i's outer end (loop closure).
 *  * A gear between A_1 and B_1 at P1 (q_A1 = -q_B1, first_pair_gear)
 *    keeps the boom symmetric locally; without it only the tip slots
 *    below do, through 24 links, and PGS converges far too slowly.
 *  * The end effector T slides on the boom axis (prismatic along x from
 *    the bus: an ideal guide that only removes T's lateral and rotation
 *    null modes); two slot followers SA, SB on T (prismatic along y) are
 *    pinned to the outer ends of A_{N+2} and B_{N+2} at axial L_B + 23h;
 *    requiring both outer ends on T's slot line also makes the boom
 *    symmetric (the angles of A and B about P1 opposite), which the single
 *    bar alone would not.  The contact point is L_E ahead of the slot line.
 *
 *  So the contact point is at L_E + L_B + (1 + 2(N+1)) h from the bar:
 *      x(y) = L_E + L_B + (2N + 3) sqrt(L_L^2 - y^2)          (paper eq. 1)
 *  — one half projection for the first pair (the lever), two for each of
 *  the N intermediate pairs and two for the last pair.
 *
 * Multibody tree (29 links): bar, F (on bar), T, SA, SB (on T), A1, B1 (on
 * the bus at P1), then B2 (on A1's outer end), A2 (on B2's centre), B3 (on
 * A2's outer end), ... A12.  Point-to-point closures: F-A1 inner end, the
 * N+1 = 11 closures A_{i+1} inner end - B_i outer end, SA-A12 outer end,
 * SB-B12 outer end (14).  Every link has a collider with mask 0 (without
 * link colliders the point constraints are silently ignored: docs/physics.md,
 * "Bullet pitfalls the code relies on").
 *
 * Masses: links 0.05 kg slender rods (I = m (2 L_L)^2 / 12 across); the
 * end effector m_tip split as T = m_tip - 2 m_slot and SA, SB m_slot each
 * (all at the slot line, so it moves as one body along x); bar and F small
 * (they belong to m_head in the practical model; the bar's lateral motion
 * is the only off-axis momentum of the whole model).
 *
 * Solver (documented defaults, scissor_ref_params): dt 1 ms, 100 PGS
 * iterations, ERP 0.2 on every constraint (Baumgarte, split impulse off so
 * position correction is part of the velocity solve), CFM 0 (rigid pins:
 * the loops are kinematically consistent, no redundancy except the planar
 * z rows which are identically satisfied).  The bar servo is a
 * btMultiBodyJointMotor (implicit, so stable at any gain) with target
 * velocity ydot_ref + (y_ref - y)/tau, force-limited to bar_f_max.  By
 * default (lever_drive) that motor sits on A_1's pivot, commanded to
 * -phi(y_ref) = -asin(y_ref/L_L): the same internal actuation seen from the
 * bus, but well conditioned near the folded end, where dx/dy ~ 10^3 and a
 * motor on y itself leaves the PGS solve unconverged (x errors of 2-20 mm
 * at x = 0.5-1.5 m, measured).  The bar is then passive and y is read off it.
 */
#include "scissor_ref.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyMLCPConstraintSolver.h>
#include <BulletDynamics/MLCPSolvers/btDantzigSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>

#include <cmath>
#include <memory>
#include <new>
#include <vector>

static_assert(sizeof(btScalar) == 8, "Bullet must be built with BT_USE_DOUBLE_PRECISION");

namespace {

/* Link indices (parents before children, as btMultiBody requires). */
constexpr int kBar = 0, kFollower = 1, kTip = 2, kSlotA = 3, kSlotB = 4, kFirst = 5;

struct Pin {
  int link_a, link_b;
  btVector3 pa, pb; /* pivots in the links' COM frames */
  btMultiBodyPoint2Point *c;
};

}  // namespace

struct scissor_ref {
  scissor_ref_params p;
  int n_pairs = 0, n_links = 0;
  std::unique_ptr<btDefaultCollisionConfiguration> cfg;
  std::unique_ptr<btCollisionDispatcher> disp;
  std::unique_ptr<btDbvtBroadphase> bp;
  std::unique_ptr<btDantzigSolver> lcp;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btBoxShape> bus_shape;
  std::unique_ptr<btSphereShape> link_shape;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> cons;
  std::vector<Pin> pins;
  btMultiBodyJointMotor *motor = nullptr;
  int motor_link = kBar;
  bool servo_on = false;
  double y_ref = 0, yd_ref = 0, f_bar = 0, t = 0;

  int linkA(int i) const { return kFirst + 2 * (i - 1) + (i == 1 ? 0 : 1); } /* pair i, 1-based */
  int linkB(int i) const { return kFirst + 2 * (i - 1) + (i == 1 ? 1 : 0); }
};

extern "C" void scissor_ref_default_params(scissor_ref_params *p, const ehs_geom *g) {
  *p = scissor_ref_params{};
  p->g = *g;
  p->floating_base = 0;
  p->m_bus = 27.7;
  p->bus_size[0] = 0.2463;
  p->bus_size[1] = 0.2463;
  p->bus_size[2] = 0.454;
  p->y0 = g->y_max;
  p->m_bar = 0.01;
  p->m_follower = 0.005;
  p->m_slot = 0.005;
  p->dt = 1e-3;
  p->solver_iterations = 100;
  p->erp = 0.2;
  p->cfm = 0;
  p->use_mlcp = 0;
  p->first_pair_gear = 1;
  p->slot_b_pin = 1;
  p->lever_drive = 1;
  p->bar_f_max = 1e3;
  p->servo_tau = 0.01;
}

namespace {

btVector3 box_inertia(double m, double a, double b, double c) {
  return btVector3(m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b));
}

/* Joint positions of the assembled boom at bar position y. */
void assemble(scissor_ref *s, double y) {
  const ehs_geom &g = s->p.g;
  const double h = std::sqrt((g.L_L - y) * (g.L_L + y));
  const double phi = std::atan2(y, h); /* B links at +phi from the axis, A at -phi */
  btMultiBody *mb = s->mb.get();
  mb->setJointPos(kBar, y);
  mb->setJointPos(kFollower, g.L_B - h);
  mb->setJointPos(kTip, g.L_B + (2 * s->n_pairs - 1) * h);
  mb->setJointPos(kSlotA, -y);
  mb->setJointPos(kSlotB, y);
  mb->setJointPos(s->linkA(1), -phi);
  mb->setJointPos(s->linkB(1), phi);
  for (int i = 2; i <= s->n_pairs; i++) {
    mb->setJointPos(s->linkB(i), 2 * phi);
    mb->setJointPos(s->linkA(i), -2 * phi);
  }
  for (int l = 0; l < s->n_links; l++) mb->setJointVel(l, 0);
  mb->setBaseVel(btVector3(0, 0, 0));
  mb->setBaseOmega(btVector3(0, 0, 0));
}

void update_transforms(scissor_ref *s) {
  btAlignedObjectArray<btQuaternion> q;
  btAlignedObjectArray<btVector3> m;
  s->mb->forwardKinematics(q, m);
  s->mb->updateCollisionObjectWorldTransforms(q, m);
}

}  // namespace

extern "C" int scissor_ref_create(scissor_ref **out, const scissor_ref_params *pp) {
  *out = nullptr;
  const ehs_geom &g = pp->g;
  if (g.N < 0 || !(g.L_L > 0) || !(pp->dt > 0) || !(pp->m_bus > 0) || pp->solver_iterations < 1 ||
      !(pp->y0 > 0 && pp->y0 < g.L_L) || !(g.m_tip > 2 * pp->m_slot))
    return -1;
  try {
    auto s = std::make_unique<scissor_ref>();
    s->p = *pp;
    s->n_pairs = g.N + 2;
    s->n_links = kFirst + 2 * s->n_pairs;
    s->cfg = std::make_unique<btDefaultCollisionConfiguration>();
    s->disp = std::make_unique<btCollisionDispatcher>(s->cfg.get());
    s->bp = std::make_unique<btDbvtBroadphase>();
    if (pp->use_mlcp) {
      s->lcp = std::make_unique<btDantzigSolver>();
      s->solver = std::make_unique<btMultiBodyMLCPConstraintSolver>(s->lcp.get());
    } else {
      s->solver = std::make_unique<btMultiBodyConstraintSolver>();
    }
    s->world = std::make_unique<btMultiBodyDynamicsWorld>(s->disp.get(), s->bp.get(), s->solver.get(),
                                                           s->cfg.get());
    s->world->setGravity(btVector3(0, 0, 0));
    btContactSolverInfo &si = s->world->getSolverInfo();
    si.m_numIterations = pp->solver_iterations;
    si.m_erp = pp->erp;
    si.m_erp2 = pp->erp;
    si.m_globalCfm = pp->cfm;
    si.m_splitImpulse = 0;

    const double *bs = pp->bus_size;
    s->mb = std::make_unique<btMultiBody>(s->n_links, pp->m_bus, box_inertia(pp->m_bus, bs[0], bs[1], bs[2]),
                                          pp->floating_base ? false : true, false);
    btMultiBody *mb = s->mb.get();
    const btQuaternion I = btQuaternion::getIdentity();
    const btVector3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1), zero(0, 0, 0);
    const btVector3 O(pp->bar_origin_B[0], pp->bar_origin_B[1], pp->bar_origin_B[2]);
    const double L = g.L_L, m_link = g.m_links / (2 * s->n_pairs);
    /* slender rod along its local x: radius 5 mm */
    const btVector3 I_rod(m_link * 0.005 * 0.005 / 2, m_link * 4 * L * L / 12, m_link * 4 * L * L / 12);
    const btVector3 I_small(1e-6, 1e-6, 1e-6);
    const double m_T = g.m_tip - 2 * pp->m_slot;

    /* Prismatic links: COM = parent COM + e + q axis (rotParentToThis = I). */
    mb->setupPrismatic(kBar, pp->m_bar, box_inertia(pp->m_bar, 0.01, 0.01, 0.05), -1, I, ey, O, zero, true);
    mb->setupPrismatic(kFollower, pp->m_follower, I_small, kBar, I, ex, zero, zero, true);
    mb->setupPrismatic(kTip, m_T, box_inertia(m_T, 0.05, 0.05, 0.05), -1, I, ex, O, zero, true);
    mb->setupPrismatic(kSlotA, pp->m_slot, I_small, kTip, I, ey, zero, zero, true);
    mb->setupPrismatic(kSlotB, pp->m_slot, I_small, kTip, I, ey, zero, zero, true);
    /* First pair: both pivot at their centres on the bus at P1 = O + L_B x. */
    const btVector3 P1 = O + btVector3(g.L_B, 0, 0);
    mb->setupRevolute(s->linkA(1), m_link, I_rod, -1, I, ez, P1, zero, true);
    mb->setupRevolute(s->linkB(1), m_link, I_rod, -1, I, ez, P1, zero, true);
    for (int i = 2; i <= s->n_pairs; i++) {
      /* B_i's inner end on A_{i-1}'s outer end; A_i on B_i's centre. */
      mb->setupRevolute(s->linkB(i), m_link, I_rod, s->linkA(i - 1), I, ez, btVector3(L, 0, 0), btVector3(L, 0, 0),
                        true);
      mb->setupRevolute(s->linkA(i), m_link, I_rod, s->linkB(i), I, ez, zero, zero, true);
    }
    mb->finalizeMultiDof();
    mb->setLinearDamping(0);
    mb->setAngularDamping(0);
    mb->setCanSleep(false);
    mb->setHasSelfCollision(false);
    mb->setMaxCoordinateVelocity(1e4);
    mb->setBaseWorldTransform(btTransform(I, zero));
    assemble(s.get(), pp->y0);

    /* Colliders (mask 0: never collide, but required for the constraints). */
    s->bus_shape = std::make_unique<btBoxShape>(btVector3(bs[0] / 2, bs[1] / 2, bs[2] / 2));
    s->link_shape = std::make_unique<btSphereShape>(0.005);
    {
      auto c = std::make_unique<btMultiBodyLinkCollider>(mb, -1);
      c->setCollisionShape(s->bus_shape.get());
      c->setActivationState(DISABLE_DEACTIVATION);
      mb->setBaseCollider(c.get());
      s->cols.push_back(std::move(c));
    }
    for (int l = 0; l < s->n_links; l++) {
      auto c = std::make_unique<btMultiBodyLinkCollider>(mb, l);
      c->setCollisionShape(s->link_shape.get());
      c->setActivationState(DISABLE_DEACTIVATION);
      mb->getLink(l).m_collider = c.get();
      s->cols.push_back(std::move(c));
    }
    update_transforms(s.get());
    s->world->addMultiBody(mb);
    for (auto &c : s->cols) s->world->addCollisionObject(c.get(), 1, 0);

    /* Loop closures. */
    const btVector3 inner(-L, 0, 0), outer(L, 0, 0);
    s->pins.push_back({kFollower, s->linkA(1), zero, inner, nullptr});
    for (int i = 2; i <= s->n_pairs; i++) s->pins.push_back({s->linkA(i), s->linkB(i - 1), inner, outer, nullptr});
    s->pins.push_back({kSlotA, s->linkA(s->n_pairs), zero, outer, nullptr});
    if (pp->slot_b_pin) s->pins.push_back({kSlotB, s->linkB(s->n_pairs), zero, outer, nullptr});
    for (Pin &pin : s->pins) {
      auto c = std::make_unique<btMultiBodyPoint2Point>(mb, pin.link_a, mb, pin.link_b, pin.pa, pin.pb);
      c->setMaxAppliedImpulse(1e6);
      pin.c = c.get();
      s->world->addMultiBodyConstraint(c.get());
      s->cons.push_back(std::move(c));
    }
    if (pp->first_pair_gear) {
      /* q_A1 + q_B1 = 0: the first pair's gear segments. */
      auto gc = std::make_unique<btMultiBodyGearConstraint>(mb, s->linkA(1), mb, s->linkB(1), zero, zero,
                                                            btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
      gc->setGearRatio(1);
      gc->setErp(pp->erp);
      gc->setMaxAppliedImpulse(1e6);
      s->world->addMultiBodyConstraint(gc.get());
      s->cons.push_back(std::move(gc));
    }
    {
      s->motor_link = pp->lever_drive ? s->linkA(1) : kBar;
      auto m = std::make_unique<btMultiBodyJointMotor>(mb, s->motor_link, 0, btScalar(0), btScalar(0));
      s->motor = m.get();
      s->world->addMultiBodyConstraint(m.get());
      s->cons.push_back(std::move(m));
    }
    s->y_ref = pp->y0;
    /* The assembly must close exactly (sign conventions checked here). */
    if (scissor_ref_max_pin_error(s.get()) > 1e-9) return -1;
    *out = s.release();
    return 0;
  } catch (...) {
    return -1;
  }
}

extern "C" void scissor_ref_destroy(scissor_ref *s) {
  if (!s) return;
  for (auto &c : s->cons) s->world->removeMultiBodyConstraint(c.get());
  for (auto &c : s->cols) s->world->removeCollisionObject(c.get());
  s->world->removeMultiBody(s->mb.get());
  s->cons.clear();
  s->cols.clear();
  s->mb.reset();
  s->world.reset();
  delete s;
}

extern "C" void scissor_ref_set_bar_servo(scissor_ref *s, double y_ref, double ydot_ref) {
  s->servo_on = true;
  s->y_ref = y_ref;
  s->yd_ref = ydot_ref;
}

extern "C" void scissor_ref_set_bar_force(scissor_ref *s, double f_y) {
  s->servo_on = false;
  s->f_bar = f_y;
}

extern "C" void scissor_ref_step(scissor_ref *s) {
  btMultiBody *mb = s->mb.get();
  const double dt = s->p.dt;
  if (s->servo_on) {
    const ehs_geom &g = s->p.g;
    double q, vd, fmax = s->p.bar_f_max;
    if (s->motor_link == kBar) {
      q = mb->getJointPos(kBar);
      vd = s->yd_ref + (s->y_ref - q) / s->p.servo_tau;
    } else {
      /* Lever drive: the first pair's A link at -phi(y_ref), phi = asin(y / L_L),
       * dphi/dt = ydot / h; torque limit = bar force limit x L_L. */
      const double yr = s->y_ref, hr = std::sqrt((g.L_L - yr) * (g.L_L + yr));
      q = mb->getJointPos(s->motor_link);
      vd = -s->yd_ref / hr + (-std::atan2(yr, hr) - q) / s->p.servo_tau;
      fmax *= g.L_L;
    }
    /* Velocity servo: kd = 1 makes the motor row's target exactly vd; the
     * position term is folded into vd above (kp = 0). */
    s->motor->setPositionTarget(q, 0);
    s->motor->setVelocityTarget(vd, 1);
    s->motor->setMaxAppliedImpulse(fmax * dt);
  } else {
    s->motor->setMaxAppliedImpulse(0);
    mb->addJointTorque(kBar, s->f_bar);
  }
  s->world->stepSimulation(dt, 0, dt);
  s->f_bar = s->servo_on ? s->motor->getAppliedImpulse(0) / dt : 0;
  s->t += dt;
}

extern "C" double scissor_ref_time(const scissor_ref *s) { return s->t; }
extern "C" double scissor_ref_y(const scissor_ref *s) { return s->mb->getJointPos(kBar); }
extern "C" double scissor_ref_ydot(const scissor_ref *s) { return s->mb->getJointVel(kBar); }
extern "C" double scissor_ref_bar_force(const scissor_ref *s) { return s->f_bar; }

namespace {
/* Contact point and bar point, world. */
void tip_and_bar_W(const scissor_ref *s, btVector3 &tip, btVector3 &bar, btVector3 &axis) {
  const btMultiBody *mb = s->mb.get();
  const btVector3 O(s->p.bar_origin_B[0], s->p.bar_origin_B[1], s->p.bar_origin_B[2]);
  bar = mb->localPosToWorld(-1, O);
  axis = mb->localDirToWorld(-1, btVector3(1, 0, 0));
  tip = mb->localPosToWorld(kTip, btVector3(s->p.g.L_E, 0, 0));
}
}  // namespace

extern "C" double scissor_ref_x(const scissor_ref *s) {
  btVector3 tip, bar, axis;
  tip_and_bar_W(s, tip, bar, axis);
  return (tip - bar).dot(axis);
}

extern "C" void scissor_ref_tip_B(const scissor_ref *s, double tip_B[3]) {
  btVector3 tip, bar, axis;
  tip_and_bar_W(s, tip, bar, axis);
  const btVector3 t = s->mb->worldPosToLocal(-1, tip);
  for (int i = 0; i < 3; i++) tip_B[i] = t[i];
}

extern "C" void scissor_ref_bus_velocity(const scissor_ref *s, double v_W[3], double w_W[3]) {
  const btVector3 v = s->mb->getBaseVel(), w = s->mb->getBaseOmega();
  for (int i = 0; i < 3; i++) {
    v_W[i] = v[i];
    w_W[i] = w[i];
  }
}

extern "C" void scissor_ref_bus_momentum(const scissor_ref *s, double p_W[3]) {
  const btVector3 v = s->mb->getBaseVel();
  for (int i = 0; i < 3; i++) p_W[i] = s->p.m_bus * v[i];
}

extern "C" void scissor_ref_total_momentum(const scissor_ref *s, double p_W[3]) {
  /* Sum of m v over base and links; link COM velocities from the spatial
   * velocities Bullet propagates (world frame). */
  const btMultiBody *mb = s->mb.get();
  btVector3 p = s->p.m_bus * mb->getBaseVel();
  std::vector<btVector3> omega(static_cast<size_t>(s->n_links) + 1), vel(omega.size());
  mb->compTreeLinkVelocities(omega.data(), vel.data()); /* COM velocities, link frames */
  for (int l = 0; l < s->n_links; l++)
    p += mb->getLinkMass(l) * mb->localDirToWorld(l, vel[static_cast<size_t>(l) + 1]);
  for (int i = 0; i < 3; i++) p_W[i] = p[i];
}

extern "C" double scissor_ref_max_pin_error(const scissor_ref *s) {
  double e = 0;
  for (const Pin &pin : s->pins) {
    const btVector3 a = s->mb->localPosToWorld(pin.link_a, pin.pa);
    const btVector3 b = s->mb->localPosToWorld(pin.link_b, pin.pb);
    const double d = (a - b).length();
    if (d > e) e = d;
  }
  return e;
}
