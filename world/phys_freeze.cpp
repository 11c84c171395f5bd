/* phys_freeze.cpp — port freezing (phys_impl.h; docs/physics.md, "Port
 * freezing").
 *
 * A cubesat with frozen ports is stepped as a reduced multibody (Body::red):
 * its base the bus and the frozen EHS as one rigid composite, its links
 * the other ports' own.  The articulated model mb leaves the world and
 * follows red (sync_reduced), so every getter reads mb either way.  The
 * lock is momentum-preserving; unfreezing puts mb back at the same pose and
 * twist, the frozen joints' rates 0.
 */
#include "phys_impl.h"

#include <memory>
#include <vector>

namespace phys {

/* A cubesat with frozen ports: its articulated model follows red.  Base
 * pose and twist from red's base (the frozen joints keep their positions,
 * rates 0), the other ports' joints from their links in red, so every
 * getter reads `mb` whether ports are frozen or not. */
void sync_reduced(Body &b) {
  const btMultiBody &r = *b.red;
  btMultiBody &mb = *b.mb;
  const btQuaternion q_WR = r.getWorldToBaseRot().inverse();
  const btVector3 pos = r.getBasePos() + quatRotate(q_WR, b.r_RP);
  mb.setWorldToBaseRot((q_WR * b.q_RP).inverse());
  mb.setBasePos(pos);
  const btVector3 om = r.getBaseOmega();
  mb.setBaseOmega(om);
  mb.setBaseVel(r.getBaseVel() + om.cross(pos - r.getBasePos()));
  for (int i = 0; i < r.getNumLinks(); i++) {
    mb.setJointPos(b.red_to_mb[(size_t)i], r.getJointPos(i));
    mb.setJointVel(b.red_to_mb[(size_t)i], r.getJointVel(i));
  }
}

namespace {

/* A reduced model of one cubesat (Body::red) for the frozen ports of a
 * mask, built from mb's present state: allocations only, the world is
 * not touched. */
struct Reduced {
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btCompoundShape> shape;
  std::unique_ptr<LinkCollider> col;
  std::vector<std::unique_ptr<LinkCollider>> link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<int> child_link, to_mb, a3;
  btQuaternion q_RP;
  btVector3 r_RP;
};

/* Base: the bus and the frozen ports' links as one rigid body in the
 * principal axes R of their composite inertia, at its COM; links: the
 * other ports', as in mb (setup_port_links from R), at mb's joint
 * positions and rates.  The lock is momentum-preserving: the whole
 * cubesat's linear momentum and angular momentum about its COM, frozen
 * joints' rates included, carry over (through the base twist; with every
 * port frozen, directly: v = p / M, w = I^-1 L). */
void build_reduced(const phys_world *w, size_t body, unsigned mask, Reduced &r) {
  const Body &b = *w->bodies[body];
  const btMultiBody &mb = *b.mb;
  const int n = mb.getNumLinks();
  std::vector<char> in((size_t)n, 0); /* link i frozen */
  int n_active = 0;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    const bool fr = ((mask >> k) & 1u) != 0;
    for (int i = e.l3; i < e.ext0 + e.n_ext; i++) in[(size_t)i] = fr;
    if (!fr) n_active += 2 + e.n_ext;
  }
  const Momentum m = momentum_of(mb); /* joint rates included */
  const Momentum c = n_active == 0 ? m : momentum_of(mb, &in);
  double I[3][3], V[3][3], lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i][j] = 0.5 * (c.I_c[i][j] + c.I_c[j][i]);
  jacobi3(I, V, lam);
  canonical_axes(V, lam);
  const btMatrix3x3 R_WR(V[0][0], V[0][1], V[0][2], V[1][0], V[1][1], V[1][2], V[2][0], V[2][1],
                         V[2][2]);
  btQuaternion q_WR;
  R_WR.getRotation(q_WR);
  q_WR.normalize();
  const btQuaternion q_RW = q_WR.inverse();
  r.q_RP = q_RW * mb.getWorldToBaseRot().inverse();
  r.r_RP = quatRotate(q_RW, mb.getBasePos() - c.c);
  r.mb = std::make_unique<btMultiBody>(n_active, c.M, btVector3(lam[0], lam[1], lam[2]), false, false);
  btMultiBody &red = *r.mb;
  r.a3.assign(b.ehs.size(), -1);
  int link = 0;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    if ((mask >> k) & 1u) continue;
    btQuaternion q_MP;
    btVector3 C_P;
    port_mount(b, b.specs[k], &q_MP, &C_P);
    setup_port_links(red, link, b.specs[k], q_MP * r.q_RP.inverse(), quatRotate(r.q_RP, C_P) + r.r_RP);
    r.a3[k] = link;
    for (int j = 0; j < 2 + e.n_ext; j++) r.to_mb.push_back(e.l3 + j);
    link += 2 + e.n_ext;
  }
  red.finalizeMultiDof();
  for (int i = 0; i < n_active; i++) {
    red.setJointPos(i, mb.getJointPos(r.to_mb[(size_t)i]));
    red.setJointVel(i, mb.getJointVel(r.to_mb[(size_t)i]));
    red.getLink(i).m_jointDamping = 0;
    red.getLink(i).m_jointFriction = 0;
  }
  red.setBasePos(c.c);
  red.setWorldToBaseRot(q_WR.inverse());
  if (n_active == 0) {
    red.setBaseVel(m.p / m.M);
    red.setBaseOmega(m.I_c.inverse() * m.L);
  } else {
    /* the bus's twist, then the frozen joints' share of the momentum
     * through the base (as conserve() does) */
    const btVector3 om = mb.getBaseOmega();
    const btVector3 v = mb.getBaseVel() + om.cross(c.c - mb.getBasePos());
    red.setBaseOmega(om);
    red.setBaseVel(v);
    const Momentum m1 = momentum_of(red);
    const btVector3 dw = m1.I_c.inverse() * (m.L - m1.L);
    const btVector3 dv = ((m.p - m1.p) - dw.cross(m1.M * (m1.c - c.c))) / m1.M;
    red.setBaseOmega(om + dw);
    red.setBaseVel(v + dv);
    red.setHasSelfCollision(false);
  }
  red.setLinearDamping(0.0);
  red.setAngularDamping(0.0);
  red.setCanSleep(false);
  red.setUseGyroTerm(true);
  red.setMaxCoordinateVelocity(kMaxCoordinateVelocity);
  /* base collider: the bus box, where it is, and every frozen link's
   * shape where it is, compounds flattened (a contact names only the
   * innermost child) */
  const BusState bs = bus_state(b);
  r.shape = std::make_unique<btCompoundShape>(false, 1);
  r.shape->addChildShape(btTransform(q_RW * bs.q_WB, quatRotate(q_RW, bs.r - c.c)), b.box.get());
  r.child_link.assign(1, -1);
  const btTransform T_RW = btTransform(q_WR, c.c).inverse();
  for (const auto &lc : b.link_cols) {
    if (!in[(size_t)lc->m_link]) continue;
    const btTransform T = T_RW * link_world_transform(mb, lc->m_link);
    btCollisionShape *cs = lc->getCollisionShape();
    if (cs->isCompound()) {
      auto *cc = static_cast<btCompoundShape *>(cs);
      for (int ch = 0; ch < cc->getNumChildShapes(); ch++) {
        r.shape->addChildShape(T * cc->getChildTransform(ch), cc->getChildShape(ch));
        r.child_link.push_back(lc->m_link);
      }
    } else {
      r.shape->addChildShape(T, cs);
      r.child_link.push_back(lc->m_link);
    }
  }
  r.col = std::make_unique<LinkCollider>(&red, -1);
  r.col->setCollisionShape(r.shape.get());
  r.col->setWorldTransform(red.getBaseWorldTransform());
  r.col->setActivationState(DISABLE_DEACTIVATION);
  r.col->setUserIndex((int)body);
  red.setBaseCollider(r.col.get());
  /* the other ports' links collide as in mb */
  for (int i = 0; i < n_active; i++) {
    r.link_cols.push_back(std::make_unique<LinkCollider>(&red, i));
    LinkCollider &lc = *r.link_cols.back();
    lc.setCollisionShape(mb.getLink(r.to_mb[(size_t)i]).m_collider->getCollisionShape());
    lc.setWorldTransform(link_world_transform(red, i));
    lc.setActivationState(DISABLE_DEACTIVATION);
    lc.setUserIndex((int)body);
    red.getLink(i).m_collider = &lc;
  }
  for (size_t k = 0; k < b.ehs.size(); k++)
    if (r.a3[k] >= 0) make_port_constraints(&red, r.a3[k], b.ehs[k].n_ext, b.specs[k], r.constraints);
}

/* Put r (null: mb itself) in the world in place of the cubesat's present
 * model, with `mask` its frozen ports; the latches on it follow. */
void swap_model(phys_world *w, size_t body, Reduced *r, unsigned mask) {
  Body &b = *w->bodies[body];
  w->ver++; /* every cached state goes stale, whatever happens below (an
               allocation failure part-way included) */
  /* the latches' new constraints first: allocating, before the world changes */
  std::vector<size_t> ls;
  std::vector<std::unique_ptr<btMultiBodyFixedConstraint>> nc;
  for (size_t i = 0; i < w->latches.size(); i++) {
    const Latch &l = w->latches[i];
    if (!l.c || (l.a != body && l.b != body)) continue;
    btMultiBody *m[2];
    int tip[2];
    for (int s = 0; s < 2; s++) {
      const size_t bi = s == 0 ? l.a : l.b;
      const size_t k = (size_t)(s == 0 ? l.ka : l.kb);
      Body &x = *w->bodies[bi];
      const EhsLinks &e = x.ehs[k];
      if (bi == body) {
        m[s] = r ? r->mb.get() : x.mb.get();
        tip[s] = tip_of(e, r ? r->a3[k] : e.l3);
      } else {
        m[s] = &x.active();
        tip[s] = tip_of(e, e.a3);
      }
    }
    nc.push_back(latch_constraint(m[0], tip[0], m[1], tip[1], l, w->dt_s));
    ls.push_back(i);
  }
  for (size_t i : ls) {
    Latch &l = w->latches[i];
    w->world.removeMultiBodyConstraint(l.c.get());
    set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
              true);
  }
  btMultiBody &mb = *b.mb;
  if (b.red) {
    for (auto &c : b.red_constraints) w->world.removeMultiBodyConstraint(c.get());
    for (auto &c : b.red_link_cols) w->world.removeCollisionObject(c.get());
    w->world.removeCollisionObject(b.red_col.get());
    w->world.removeMultiBody(b.red.get());
  } else {
    for (auto &c : b.constraints) w->world.removeMultiBodyConstraint(c.get());
    for (auto &c : b.link_cols) w->world.removeCollisionObject(c.get());
    w->world.removeCollisionObject(b.base_col.get());
    w->world.removeMultiBody(&mb);
  }
  /* the frozen ports' joints stop (their momentum went to red's base) */
  for (size_t k = 0; k < b.ehs.size(); k++)
    if ((mask >> k) & 1u)
      for (int i = b.ehs[k].l3; i < b.ehs[k].ext0 + b.ehs[k].n_ext; i++) mb.setJointVel(i, 0.0);
  if (r) {
    b.red = std::move(r->mb);
    b.red_shape = std::move(r->shape);
    b.red_col = std::move(r->col);
    b.red_link_cols = std::move(r->link_cols);
    b.red_constraints = std::move(r->constraints);
    b.red_child_link = std::move(r->child_link);
    b.red_to_mb = std::move(r->to_mb);
    b.q_RP = r->q_RP;
    b.r_RP = r->r_RP;
    w->world.addMultiBody(b.red.get());
    w->world.addCollisionObject(b.red_col.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &lc : b.red_link_cols)
      w->world.addCollisionObject(lc.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &c : b.red_constraints) w->world.addMultiBodyConstraint(c.get());
    for (size_t k = 0; k < b.ehs.size(); k++) b.ehs[k].a3 = r->a3[k];
  } else {
    w->world.addMultiBody(&mb);
    b.base_col->setWorldTransform(mb.getBaseWorldTransform());
    w->world.addCollisionObject(b.base_col.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &lc : b.link_cols) {
      lc->setWorldTransform(link_world_transform(mb, lc->m_link));
      w->world.addCollisionObject(lc.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    }
    for (auto &c : b.constraints) w->world.addMultiBodyConstraint(c.get());
    b.red_constraints.clear();
    b.red_link_cols.clear();
    b.red_col.reset();
    b.red_shape.reset();
    b.red.reset();
    b.red_child_link.clear();
    b.red_to_mb.clear();
    for (EhsLinks &e : b.ehs) e.a3 = e.l3;
  }
  b.frozen_mask = mask;
  if (b.red) sync_reduced(b);
  for (size_t j = 0; j < ls.size(); j++) {
    Latch &l = w->latches[ls[j]];
    l.c = std::move(nc[j]);
    w->world.addMultiBodyConstraint(l.c.get());
    set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
              false);
  }
  w->ver++;
}

} // namespace

/* Freeze exactly the ports of `mask` (phys_freeze_ports). */
int set_frozen(phys_world *w, size_t body, unsigned mask) {
  Body &b = *w->bodies[body];
  if (b.ehs.empty()) return PHYS_OK;
  mask &= (1u << b.ehs.size()) - 1u;
  if (mask == b.frozen_mask) return PHYS_OK;
  for (const Latch &l : w->latches)
    if (l.c && ((l.a == body && ((mask >> l.ka) & 1u)) || (l.b == body && ((mask >> l.kb) & 1u))))
      return PHYS_ESTATE; /* a latched tip cannot freeze */
  if (b.red) {
    sync_reduced(b);
    w->ver++;
  }
  std::unique_ptr<Reduced> r;
  if (mask != 0) {
    r = std::make_unique<Reduced>();
    build_reduced(w, body, mask, *r);
  }
  swap_model(w, body, r.get(), mask);
  return PHYS_OK;
}

} // namespace phys
