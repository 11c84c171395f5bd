/* phys_load.cpp — the loads of one step (phys_impl.h): the bus wrenches,
 * the tip wrenches, the EHS joint efforts and the orbit's field, applied to
 * the model of each cubesat in the world and accounted per cubesat (Load:
 * what the momentum projection restores to).  Bullet holds every load over
 * the step at the start configuration and clears it after the step.
 * Orbit: docs/physics.md, "Orbit and gravity gradient".
 */
#include "phys_impl.h"

#include <stdexcept>
#include <vector>

namespace phys {

namespace {

/* Apply force F [N] and torque tau [N m] (world) at point at (world) on
 * link `link` of the model in the world (-1 the base; the bus COM for the
 * bus wrench), and account them in ld.  With frozen ports, a load on the
 * base (or on a frozen port: link -1) goes to red's base at its COM with
 * the force's moment. */
void apply_load(Body &b, int link, const btVector3 &at, const btVector3 &F,
                       const btVector3 &tau, Load &ld) {
  ld.F += F;
  ld.M_O += at.cross(F) + tau;
  if (b.red) {
    btMultiBody &r = *b.red;
    if (link < 0) {
      r.addBaseForce(F);
      r.addBaseTorque(tau + (at - r.getBasePos()).cross(F));
    } else {
      r.addLinkForce(link, F);
      r.addLinkTorque(link, tau);
    }
  } else if (link < 0) {
    b.mb->addBaseForce(F);
    b.mb->addBaseTorque(tau);
  } else {
    b.mb->addLinkForce(link, F);
    b.mb->addLinkTorque(link, tau);
  }
}

/* The orbit's field on every body and link of the model in the world at
 * its COM (a is linear in r, so red's base, a rigid composite, gets M a(c)
 * and the gravity-gradient torque of its composite inertia: the same as
 * the sum over its parts). */
void apply_orbit(const orbit_field &f, Body &b, Load &ld) {
  const auto one = [&](int link, double m, const btMatrix3x3 &R, const btVector3 &I,
                       const btVector3 &r) {
    double r_I[3], a_I[3], R_IB[3][3], I_B[3][3] = {{I.x(), 0, 0}, {0, I.y(), 0}, {0, 0, I.z()}},
                                                   tau_B[3];
    from_bt(r, r_I);
    if (!finite3(r_I)) throw std::runtime_error("orbit field: position not finite");
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) R_IB[i][j] = R[i][j];
    /* orbit_accel_I and orbit_gg_torque_R bit for bit (the field's
     * direction once per step); Bullet's rotations are orthonormal */
    orbit_field_accel(&f, r_I, a_I);
    orbit_field_gg_torque(&f, R_IB, I_B, tau_B);
    apply_load(b, link, r, m * to_bt(a_I), R * to_bt(tau_B), ld);
  };
  const btMultiBody &mb = b.active();
  const int n = mb.getNumLinks();
  btVector3 pos[kStackLinks];
  btMatrix3x3 rot[kStackLinks];
  std::vector<btVector3> pv;
  std::vector<btMatrix3x3> rv;
  btVector3 *po = pos;
  btMatrix3x3 *R = rot;
  if (n + 1 > kStackLinks) {
    pv.resize((size_t)n + 1);
    rv.resize((size_t)n + 1);
    po = pv.data();
    R = rv.data();
  }
  link_frames(mb, R, po);
  for (int i = -1; i < n; i++)
    one(i, i < 0 ? mb.getBaseMass() : mb.getLinkMass(i), R[i + 1],
        i < 0 ? mb.getBaseInertia() : mb.getLinkInertia(i), po[i + 1]);
}

} // namespace

void apply_loads(phys_world *w, const orbit_field &field) {
  w->loads.assign(w->bodies.size(), Load{});
  for (size_t k = 0; k < w->bodies.size(); k++) {
    Body &b = *w->bodies[k];
    Load &ld = w->loads[k];
    /* Bullet wants forces and torques in world axes at the COM, and
     * clears them after every stepSimulation call.  The bus wrench acts
     * at the bus COM (mb's base, which sync_reduced keeps in step). */
    const btQuaternion q_WB = (b.q_BP * b.mb->getWorldToBaseRot()).inverse();
    apply_load(b, -1, b.mb->getBasePos(), b.force_W, quatRotate(q_WB, b.torque_B), ld);
    b.force_W.setZero();
    b.torque_B.setZero();
    for (EhsLinks &e : b.ehs) {
      if (!e.tip_set) continue;
      const int tip = e.ext0 + e.n_ext - 1;
      apply_load(b, e.a3 < 0 ? -1 : tip_of(e, e.a3), b.mb->localPosToWorld(tip, btVector3(0, 0, 0)),
                 e.tip_F, e.tip_tau, ld);
      e.tip_F.setZero();
      e.tip_tau.setZero();
      e.tip_set = false;
    }
    if (w->orbit.model != ORBIT_NONE) apply_orbit(field, b, ld);
    btMultiBody &am = b.active();
    for (EhsLinks &e : b.ehs) {
      /* joint efforts are internal: Bullet applies each equal and opposite
       * to the link and its parent; a frozen port's joints are held, its
       * efforts do nothing */
      if (e.a3 >= 0) {
        am.addJointTorque(e.a3, e.tau3);
        am.addJointTorque(e.a3 + 1, e.tau2);
        for (int j = 0; j < e.n_ext; j++) am.addJointTorque(e.a3 + 2 + j, e.w[j] * e.f_x);
      }
      e.tau3 = e.tau2 = e.f_x = 0.0;
    }
  }
}

/* Bullet's step is leapfrog for a position-only field: v(k+1) = v(k) +
 * a(r(k)) dt, r(k+1) = r(k) + v(k+1) dt, with the stored velocity a
 * half-step one.  Starting it from the synchronous velocity leaves a
 * constant a dt/2 offset that drifts along-track (1.1 mm per orbit at 10 m
 * and 200 Hz, tests/physics orbit_cw_free_drift); the standard start is a
 * half kick back, v(-1/2) = v(0) - a(r(0)) dt/2 (about 3e-8 m/s here). */
void orbit_half_kick(phys_world *w, Body &b) {
  const double t = (double)w->steps * w->dt_s;
  btMultiBody &mb = b.active();
  const Momentum m = momentum_of(*b.mb);
  double c[3], a[3];
  from_bt(m.c, c);
  if (orbit_accel_I(&w->orbit, t, c, a) != ORBIT_OK) throw std::runtime_error("orbit field");
  mb.setBaseVel(mb.getBaseVel() - 0.5 * w->dt_s * to_bt(a));
  if (b.red) sync_reduced(b);
}

} // namespace phys
