/* phys_contact.cpp — contacts between cubesats and latches between end
 * effectors (phys_impl.h; docs/physics.md, "Capture, latches, breakaway and
 * collisions").
 *
 * A latch is a btMultiBodyFixedConstraint between two tip links at their
 * relative pose when made, its impulse clamped at F_hold dt (beyond it the
 * latch slips); the two end effectors stop colliding with each other.
 * Contacts are read from Bullet's manifolds after each step, one per
 * touching pair of parts, sorted for a deterministic report.
 */
#include "phys_impl.h"

#include <algorithm>
#include <memory>
#include <vector>

namespace phys {

/* The collider of port k's end effector in the model in the world (the
 * port must not be frozen). */
LinkCollider *tip_collider(Body &b, size_t k) {
  const EhsLinks &e = b.ehs[k];
  return static_cast<LinkCollider *>(b.active().getLink(tip_of(e, e.a3)).m_collider);
}

/* A latch's constraint between the end effectors' links la of A and lb of
 * B, at the relative pose it was made at (the tip link frames are the same
 * physical frames in mb and in red). */
std::unique_ptr<btMultiBodyFixedConstraint> latch_constraint(btMultiBody *A, int la, btMultiBody *B,
                                                             int lb, const Latch &l, double dt) {
  auto c = std::make_unique<btMultiBodyFixedConstraint>(A, la, B, lb, btVector3(0, 0, 0), l.pivot_b,
                                                       btMatrix3x3::getIdentity(), l.frame_b);
  c->setMaxAppliedImpulse(l.F_hold * dt);
  return c;
}

/* Let two colliders touch or not; dropping their pairs (and so their
 * contact manifolds) either way. */
void set_touch(phys_world *w, LinkCollider &a, LinkCollider &b, bool touch) {
  for (LinkCollider *c : {&a, &b}) {
    LinkCollider *o = c == &a ? &b : &a;
    auto &v = c->ignore;
    v.erase(std::remove(v.begin(), v.end(), o), v.end());
    if (!touch) v.push_back(o);
    if (c->getBroadphaseHandle())
      w->world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(
          c->getBroadphaseHandle(), w->world.getDispatcher());
  }
}

int latch_add(phys_world *w, size_t a, int ka, size_t b, int kb, double F_hold_N) {
  Body &A = *w->bodies[a], &B = *w->bodies[b];
  /* the tips' links in the models in the world (mb, or red while other
   * ports are frozen) */
  const EhsLinks &ea = A.ehs[(size_t)ka], &eb = B.ehs[(size_t)kb];
  const int la = tip_of(ea, ea.a3), lb = tip_of(eb, eb.a3);
  /* at the present relative pose (no snap): pivot at A's contact point,
   * frames aligned as they are */
  const btTransform TA = link_world_transform(A.active(), la), TB = link_world_transform(B.active(), lb);
  Latch l;
  l.a = a;
  l.b = b;
  l.ka = ka;
  l.kb = kb;
  l.F_hold = F_hold_N;
  l.pivot_b = TB.inverse() * TA.getOrigin();
  l.frame_b = TB.getBasis().transpose() * TA.getBasis();
  l.c = latch_constraint(&A.active(), la, &B.active(), lb, l, w->dt_s);
  w->latches.push_back(std::move(l));
  w->world.addMultiBodyConstraint(w->latches.back().c.get());
  /* the two end effectors no longer collide with each other (and their
   * contact manifolds go: the pairs come back at the next broadphase) */
  set_touch(w, *tip_collider(A, (size_t)ka), *tip_collider(B, (size_t)kb), false);
  return (int)(w->latches.size() - 1);
}

void latch_remove(phys_world *w, int id) {
  Latch &l = w->latches[(size_t)id];
  w->world.removeMultiBodyConstraint(l.c.get());
  l.c.reset();
  set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
            true);
}

void read_latch_loads(phys_world *w) {
  for (Latch &l : w->latches) {
    if (!l.c) continue;
    btVector3 f(0, 0, 0), m(0, 0, 0);
    for (int i = 0; i < 3; i++) f[i] = l.c->getAppliedImpulse(i);
    for (int i = 0; i < 3; i++) m[i] = l.c->getAppliedImpulse(3 + i);
    l.load_N = f.length() / w->dt_s;
    l.moment_Nm = m.length() / w->dt_s;
  }
}

namespace {

/* Which cubesat and which part a collider is: user index = body; a link
 * collider names its link (red's through red_to_mb); a child of red's base
 * compound names it through red_child_link. */
void part_of(const phys_world *w, const btCollisionObject *o, int child, size_t *body, int *port,
             int *tip) {
  *body = (size_t)o->getUserIndex();
  *port = -1;
  *tip = 0;
  const Body &b = *w->bodies[*body];
  int link = -1;
  if (const auto *lc = btMultiBodyLinkCollider::upcast(o)) {
    if (lc->m_link >= 0)
      link = b.red && lc->m_multiBody == b.red.get() ? b.red_to_mb[(size_t)lc->m_link] : lc->m_link;
    else if (b.red && child >= 0 && (size_t)child < b.red_child_link.size())
      link = b.red_child_link[(size_t)child];
  }
  if (link < 0) return;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    if (link >= e.l3 && link < e.ext0 + e.n_ext) {
      *port = (int)k;
      *tip = link == e.ext0 + e.n_ext - 1;
    }
  }
}

} // namespace

/* The contacts of the step just taken (Bullet's manifolds: collision
 * detection runs at the start of each step), deepest point per manifold. */
void collect_contacts(phys_world *w) {
  w->contacts.clear();
  btDispatcher *d = w->world.getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); m++) {
    const btPersistentManifold *mf = d->getManifoldByIndexInternal(m);
    int best = -1;
    for (int j = 0; j < mf->getNumContacts(); j++)
      if (mf->getContactPoint(j).getDistance() <= 0.0 &&
          (best < 0 || mf->getContactPoint(j).getDistance() < mf->getContactPoint(best).getDistance()))
        best = j;
    if (best < 0) continue;
    const btManifoldPoint &pt = mf->getContactPoint(best);
    phys_contact c;
    part_of(w, mf->getBody0(), pt.m_index0, &c.body_a, &c.port_a, &c.tip_a);
    part_of(w, mf->getBody1(), pt.m_index1, &c.body_b, &c.port_b, &c.tip_b);
    if (c.body_a == c.body_b) continue;
    if (c.body_a > c.body_b) { /* canonical order */
      std::swap(c.body_a, c.body_b);
      std::swap(c.port_a, c.port_b);
      std::swap(c.tip_a, c.tip_b);
    }
    from_bt(0.5 * (pt.getPositionWorldOnA() + pt.getPositionWorldOnB()), c.p_W);
    c.depth_m = -pt.getDistance();
    c.impulse_Ns = pt.getAppliedImpulse();
    w->contacts.push_back(c);
  }
  /* manifold order depends on the broadphase's pair cache: sort for a
   * deterministic report */
  std::sort(w->contacts.begin(), w->contacts.end(), [](const phys_contact &x, const phys_contact &y) {
    if (x.body_a != y.body_a) return x.body_a < y.body_a;
    if (x.body_b != y.body_b) return x.body_b < y.body_b;
    if (x.port_a != y.port_a) return x.port_a < y.port_a;
    if (x.port_b != y.port_b) return x.port_b < y.port_b;
    return x.depth_m > y.depth_m;
  });
}

} // namespace phys
