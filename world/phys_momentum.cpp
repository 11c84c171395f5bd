/* phys_momentum.cpp — momenta of a multibody and the momentum projection
 * (phys_impl.h; docs/physics.md, "Momentum projection").
 *
 * Bullet's semi-implicit step conserves neither linear nor angular momentum
 * once joints move (a first-order drift); after each step every cubesat, or
 * every group of cubesats joined by a latch or a contact, gets back the
 * momentum its external impulse implies through a rigid twist change of its
 * base(s), joint rates untouched.
 */
#include "phys_impl.h"

#include <vector>

namespace phys {

/* Every link frame of mb in world, index 0 the base and i + 1 link i, in
 * one forward pass (what localPosToWorld and localDirToWorld do link by
 * link, walking the chain each time): R_Wi = R_Wp R_pi, r_i = r_p + R_Wi
 * rvec_i (Bullet keeps rvec_i, parent COM to link COM, in the link's
 * frame).  Parents precede children.  Caller arrays of n_links + 1. */
void link_frames(const btMultiBody &mb, btMatrix3x3 *R, btVector3 *po) {
  R[0] = btMatrix3x3(mb.getWorldToBaseRot().inverse());
  po[0] = mb.getBasePos();
  for (int i = 0; i < mb.getNumLinks(); i++) {
    const int p = mb.getParent(i) + 1;
    R[i + 1] = R[p] * btMatrix3x3(mb.getParentToLocalRot(i).inverse());
    po[i + 1] = po[p] + R[i + 1] * mb.getRVector(i);
  }
}

/* With `in`, only the base and the links i with in[i] (a composite's mass
 * properties and momentum); without, the whole multibody. */
Momentum momentum_of(const btMultiBody &mb, const std::vector<char> *in) {
  const int n = mb.getNumLinks();
  btVector3 omega[kStackLinks], vel[kStackLinks], pos[kStackLinks];
  btMatrix3x3 rot[kStackLinks];
  std::vector<btVector3> ov, vv, pv;
  std::vector<btMatrix3x3> rv;
  btVector3 *om = omega, *ve = vel, *po = pos;
  btMatrix3x3 *R = rot;
  if (n + 1 > kStackLinks) {
    ov.resize((size_t)n + 1);
    vv.resize((size_t)n + 1);
    pv.resize((size_t)n + 1);
    rv.resize((size_t)n + 1);
    om = ov.data();
    ve = vv.data();
    po = pv.data();
    R = rv.data();
  }
  mb.compTreeLinkVelocities(om, ve); /* in each link's frame, at its COM */
  link_frames(mb, R, po);
  Momentum m;
  m.p.setZero();
  m.L.setZero();
  m.c.setZero();
  m.M = 0.0;
  for (int i = -1; i < n; i++) {
    if (in && i >= 0 && !(*in)[(size_t)i]) continue;
    const double mi = i < 0 ? mb.getBaseMass() : mb.getLinkMass(i);
    m.M += mi;
    m.c += mi * po[i + 1];
  }
  m.c /= m.M;
  m.I_c.setValue(0, 0, 0, 0, 0, 0, 0, 0, 0);
  for (int i = -1; i < n; i++) {
    if (in && i >= 0 && !(*in)[(size_t)i]) continue;
    const size_t k = (size_t)(i + 1);
    const btVector3 &I = i < 0 ? mb.getBaseInertia() : mb.getLinkInertia(i);
    const double mi = i < 0 ? mb.getBaseMass() : mb.getLinkMass(i);
    const btVector3 d = po[k] - m.c;
    const btVector3 v = R[k] * ve[k];
    m.p += mi * v;
    m.L += d.cross(mi * v) + R[k] * btVector3(I.x() * om[k].x(), I.y() * om[k].y(), I.z() * om[k].z());
    /* R diag(I) R^T + m (|d|^2 1 - d d^T) */
    const btMatrix3x3 Il = R[k].scaled(I) * R[k].transpose();
    const double dd = d.dot(d);
    for (int r = 0; r < 3; r++)
      for (int q = 0; q < 3; q++) m.I_c[r][q] += Il[r][q] + mi * ((r == q ? dd : 0.0) - d[r] * d[q]);
  }
  return m;
}

namespace {

/* Momentum projection.  Bullet integrates the generalized velocities
 * semi-implicitly: p = J(q) u is conserved by the equations but not by the
 * step (each step leaves O(dt^2), a first-order drift overall, ~2e-3 kg m/s
 * in tests/physics' 40 s deployment at 200 Hz).  After each step we restore
 * the momentum the external impulse implies by changing the base twist
 * only (joint rates untouched): a base change (dw, dv) moves every link by
 * dv + dw x (r_i - r_b), so dL = I_c dw and dp = M dv + dw x M (c - r_b).
 * Exact for an isolated multibody; bodies that touch or latch are
 * projected as one group (conserve_groups). */
Momentum conserve(btMultiBody &mb, const Momentum &m0, const Load &ld, double dt) {
  Momentum m1 = momentum_of(mb);
  const btVector3 rb1 = mb.getBasePos();
  const btVector3 p_target = m0.p + ld.F * dt;
  const btVector3 L_target = m0.L + (ld.M_O - m0.c.cross(ld.F)) * dt;
  const btVector3 dp = p_target - m1.p;
  const btVector3 dL = L_target - m1.L;
  const btVector3 dw = m1.I_c.inverse() * dL;
  const btVector3 dv = (dp - dw.cross(m1.M * (m1.c - rb1))) / m1.M;
  mb.setBaseOmega(mb.getBaseOmega() + dw);
  mb.setBaseVel(mb.getBaseVel() + dv);
  /* positions are untouched, so c and I_c stand; the momentum is now the
   * target (to rounding): the next step's "before" */
  m1.p = p_target;
  m1.L = L_target;
  return m1;
}

} // namespace

/* Momentum projection over groups: cubesats joined by a latch or touching
 * in this step exchange momentum, so each connected group is restored as a
 * whole (its linear momentum and its angular momentum about the world
 * origin, H_O, to before + the external impulse) by one rigid twist change
 * of all its members: every particle gets dv + dw x (r - c_G), so dp = M dv
 * and dH_O = I_G dw + M c_G x dv, which keeps latches and contacts as they
 * are.  A lone cubesat is the group of one (conserve). */
void conserve_groups(phys_world *w) {
  const size_t n = w->bodies.size();
  std::vector<size_t> root(n);
  for (size_t k = 0; k < n; k++) root[k] = k;
  const auto find = [&root](size_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  const auto join = [&](size_t a, size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) root[a > b ? a : b] = a < b ? a : b;
  };
  for (const Latch &l : w->latches)
    if (l.c) join(l.a, l.b);
  for (const phys_contact &c : w->contacts) join(c.body_a, c.body_b);
  std::vector<size_t> size(n, 0);
  for (size_t k = 0; k < n; k++) size[find(k)]++;
  for (size_t k = 0; k < n; k++)
    if (size[find(k)] == 1)
      w->after[k] = conserve(w->bodies[k]->active(), w->after[k], w->loads[k], w->dt_s);
  for (size_t g = 0; g < n; g++) {
    if (find(g) != g || size[g] < 2) continue;
    btVector3 p_t(0, 0, 0), H_t(0, 0, 0), p1(0, 0, 0), H1(0, 0, 0), c(0, 0, 0);
    double M = 0.0;
    std::vector<Momentum> m1;
    std::vector<size_t> mem;
    for (size_t k = 0; k < n; k++) {
      if (find(k) != g) continue;
      const Momentum &m0 = w->after[k];
      p_t += m0.p + w->loads[k].F * w->dt_s;
      H_t += m0.L + m0.c.cross(m0.p) + w->loads[k].M_O * w->dt_s;
      m1.push_back(momentum_of(w->bodies[k]->active()));
      mem.push_back(k);
      const Momentum &m = m1.back();
      p1 += m.p;
      H1 += m.L + m.c.cross(m.p);
      M += m.M;
      c += m.M * m.c;
    }
    c /= M;
    btMatrix3x3 I_G(0, 0, 0, 0, 0, 0, 0, 0, 0);
    for (const Momentum &m : m1) {
      const btVector3 d = m.c - c;
      const double dd = d.dot(d);
      for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) I_G[r][q] += m.I_c[r][q] + m.M * ((r == q ? dd : 0.0) - d[r] * d[q]);
    }
    const btVector3 dv = (p_t - p1) / M;
    const btVector3 dw = I_G.inverse() * ((H_t - H1) - M * c.cross(dv));
    for (size_t k : mem) {
      btMultiBody &mb = w->bodies[k]->active();
      mb.setBaseOmega(mb.getBaseOmega() + dw);
      mb.setBaseVel(mb.getBaseVel() + dv + dw.cross(mb.getBasePos() - c));
      w->after[k] = momentum_of(mb);
    }
  }
}

} // namespace phys
