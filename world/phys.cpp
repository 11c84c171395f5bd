/* phys.cpp — the extern "C" entry points of phys.h over the adapter's
 * state (phys_impl.h): argument checks, the exception boundary, the step
 * sequence, the getters with their caches, the digest.
 *
 * Every entry point checks its arguments (PHYS_EINVAL, PHYS_ESTATE) before
 * it changes anything; what the mechanisms throw (std::bad_alloc, anything
 * from Bullet) is caught here and returned as PHYS_ENOMEM / PHYS_EBULLET.
 * Determinism: one thread, a fixed creation order, no randomness
 * (docs/physics.md, "Determinism").
 */
#include "phys_impl.h"

#include <cmath>
#include <cstring>
#include <new>
#include <stdexcept>
#include <vector>

using namespace phys;

namespace {

/* f() at the C boundary: its result, or the error of what it threw. */
template <class F> int guarded(F &&f) {
  try {
    return f();
  } catch (const std::bad_alloc &) {
    return PHYS_ENOMEM;
  } catch (...) {
    return PHYS_EBULLET;
  }
}

bool valid_body(const phys_world *w, size_t body) { return w && body < w->bodies.size(); }

bool valid_port(const phys_world *w, size_t body, int k) {
  return valid_body(w, body) && k >= 0 && (size_t)k < w->bodies[body]->ehs.size();
}

/* Every port's phys_ehs_state of b into b.ehs_cache, without (ehs_pose)
 * and with (ehs_vel, the links' velocities once for all ports) the tips'
 * velocities: the drives, the magnets and the telemetry need only the
 * first, the capture checks the second. */
void ehs_pose(const Body &b) {
  const btMultiBody &mb = *b.mb;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    phys_ehs_state *out = &b.ehs_cache[k];
    out->q3 = mb.getJointPos(e.l3);
    out->q2 = mb.getJointPos(e.l2);
    out->q3d = mb.getJointVel(e.l3);
    out->q2d = mb.getJointVel(e.l2);
    /* e is the tip's displacement: the sum along its joint chain */
    double ext = 0.0, extd = 0.0;
    for (int j = 0; j < e.n_ext; j++) {
      ext += mb.getJointPos(e.ext0 + j);
      extd += mb.getJointVel(e.ext0 + j);
    }
    out->x = e.x_folded + ext;
    out->xd = extd;
    /* contact point C + (x - x_folded/2) d = the tip link's COM; d is x of
     * the tip's link frame */
    const int tip = e.ext0 + e.n_ext - 1;
    from_bt(mb.localPosToWorld(tip, btVector3(0, 0, 0)), out->tip_W);
    from_bt(mb.localDirToWorld(tip, btVector3(1, 0, 0)), out->tip_axis_W);
  }
}

void ehs_vel(const Body &b) {
  const btMultiBody &mb = *b.mb;
  const int n = mb.getNumLinks();
  btVector3 om[kStackLinks], ve[kStackLinks];
  std::vector<btVector3> ov, vv;
  btVector3 *o = om, *v = ve;
  if (n + 1 > kStackLinks) {
    ov.resize((size_t)n + 1);
    vv.resize((size_t)n + 1);
    o = ov.data();
    v = vv.data();
  }
  mb.compTreeLinkVelocities(o, v);
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    const int tip = e.ext0 + e.n_ext - 1;
    from_bt(mb.localDirToWorld(tip, v[tip + 1]), b.ehs_cache[k].tip_v_W);
  }
}

/* The cached state of port k, with the tip's velocity or (with_v false)
 * with tip_v_W zero. */
int ehs_get(const phys_world *w, size_t body, int k, phys_ehs_state *out, bool with_v) {
  if (!out || !valid_port(w, body, k)) return PHYS_EINVAL;
  return guarded([&] {
    const Body &b = *w->bodies[body];
    if (b.ehs_ver != w->ver) {
      ehs_pose(b);
      b.ehs_ver = w->ver;
    }
    if (with_v && b.ehs_v_ver != w->ver) {
      ehs_vel(b);
      b.ehs_v_ver = w->ver;
    }
    *out = b.ehs_cache[(size_t)k];
    if (!with_v) out->tip_v_W[0] = out->tip_v_W[1] = out->tip_v_W[2] = 0.0;
    return PHYS_OK;
  });
}

} // namespace

extern "C" {

/* ---- the world ---------------------------------------------------------- */

int phys_create(phys_world **out, double dt_s, int solver_iterations) {
  if (!out) return PHYS_EINVAL;
  *out = nullptr;
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || solver_iterations < 1) return PHYS_EINVAL;
  return guarded([&] {
    *out = new phys_world(dt_s, solver_iterations);
    return PHYS_OK;
  });
}

void phys_destroy(phys_world *w) {
  try {
    delete w;
  } catch (...) {
    /* nothing sensible to do while tearing down */
  }
}

int phys_add_body(phys_world *w, const phys_body_spec *spec) {
  if (!w || !spec) return PHYS_EINVAL;
  const int r = guarded([&] { return add_body(w, spec); });
  /* a failure part-way leaves no empty slot behind */
  if (r < 0 && !w->bodies.empty() && !w->bodies.back()) w->bodies.pop_back();
  return r;
}

size_t phys_body_count(const phys_world *w) { return w ? w->bodies.size() : 0; }

int phys_set_orbit(phys_world *w, const orbit_params *p) {
  if (!w || !p) return PHYS_EINVAL;
  if (p->model != ORBIT_NONE && (!std::isfinite(p->n_radps) || p->n_radps <= 0.0)) return PHYS_EINVAL;
  if (w->steps != 0 || w->orbit.model != ORBIT_NONE) return PHYS_EINVAL; /* once, before stepping */
  return guarded([&] {
    w->orbit = *p;
    w->ver++;
    if (p->model != ORBIT_NONE)
      for (auto &bp : w->bodies) orbit_half_kick(w, *bp);
    w->ver++;
    w->after.clear(); /* measured afresh */
    return PHYS_OK;
  });
}

double phys_time_s(const phys_world *w) { return w ? (double)w->steps * w->dt_s : 0.0; }

int phys_set_conserve_momentum(phys_world *w, int on) {
  if (!w) return PHYS_EINVAL;
  w->conserve = on != 0;
  w->after.clear(); /* measured afresh at the next step */
  return PHYS_OK;
}

int phys_set_contacts(phys_world *w, int on) {
  if (!w || !w->bodies.empty()) return PHYS_ESTATE;
  w->contact_mask = on ? (int)btBroadphaseProxy::AllFilter : 0;
  return PHYS_OK;
}

/* ---- loads and the step ------------------------------------------------- */

int phys_set_wrench(phys_world *w, size_t body, const double force_W_N[3], const double torque_B_Nm[3]) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  static const double zero[3] = {0, 0, 0};
  if (!force_W_N) force_W_N = zero;
  if (!torque_B_Nm) torque_B_Nm = zero;
  if (!finite3(force_W_N) || !finite3(torque_B_Nm)) return PHYS_EINVAL;
  Body &b = *w->bodies[body];
  b.force_W = to_bt(force_W_N);
  b.torque_B = to_bt(torque_B_Nm);
  return PHYS_OK;
}

int phys_add_tip_wrench(phys_world *w, size_t body, int k, const double F_W_N[3],
                        const double tau_W_Nm[3]) {
  if (!F_W_N || !tau_W_Nm || !valid_port(w, body, k)) return PHYS_EINVAL;
  if (!finite3(F_W_N) || !finite3(tau_W_Nm)) return PHYS_EINVAL;
  EhsLinks &e = w->bodies[body]->ehs[(size_t)k];
  e.tip_F += to_bt(F_W_N);
  e.tip_tau += to_bt(tau_W_Nm);
  e.tip_set = true;
  return PHYS_OK;
}

int phys_set_ehs_effort(phys_world *w, size_t body, int k, double tau3_Nm, double tau2_Nm,
                        double f_x_N) {
  if (!valid_port(w, body, k)) return PHYS_EINVAL;
  if (!std::isfinite(tau3_Nm) || !std::isfinite(tau2_Nm) || !std::isfinite(f_x_N)) return PHYS_EINVAL;
  EhsLinks &e = w->bodies[body]->ehs[(size_t)k];
  e.tau3 = tau3_Nm;
  e.tau2 = tau2_Nm;
  e.f_x = f_x_N;
  return PHYS_OK;
}

/* One step: the loads (phys_load.cpp), Bullet's step, the contacts, the
 * momentum projection, the reduced models' articulated followers, the
 * latches' loads. */
int phys_step(phys_world *w) {
  if (!w) return PHYS_EINVAL;
  w->ver++; /* every cached state goes stale, whatever happens below */
  return guarded([&] {
    /* What each cubesat's momentum must be after the step: before (the
     * last projection's target, or measured for a body new since), plus
     * the external impulse of its Load. */
    if (w->conserve)
      for (size_t k = w->after.size(); k < w->bodies.size(); k++)
        w->after.push_back(momentum_of(*w->bodies[k]->mb));
    const double t = (double)w->steps * w->dt_s;
    orbit_field field;
    if (w->orbit.model != ORBIT_NONE && orbit_field_at(&w->orbit, t, &field) != ORBIT_OK)
      throw std::runtime_error("orbit field");
    apply_loads(w, field);
    /* maxSubSteps = 0: exactly one internal step of dt (docs/physics.md,
     * "Bullet pitfalls the code relies on"; btDiscreteDynamicsWorld::
     * stepSimulation, "variable timestep" branch). */
    const int n = w->world.stepSimulation(w->dt_s, 0, w->dt_s);
    if (n != 1) return PHYS_EBULLET;
    w->steps++;
    collect_contacts(w);
    if (w->conserve) conserve_groups(w);
    for (auto &bp : w->bodies)
      if (bp->red) sync_reduced(*bp);
    read_latch_loads(w);
    w->ver++;
    return PHYS_OK;
  });
}

/* ---- freezing ----------------------------------------------------------- */

int phys_freeze(phys_world *w, size_t body) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  return guarded([&] { return set_frozen(w, body, ~0u); });
}

int phys_unfreeze(phys_world *w, size_t body) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  return guarded([&] { return set_frozen(w, body, 0u); });
}

int phys_freeze_ports(phys_world *w, size_t body, unsigned mask) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  if (mask >> w->bodies[body]->ehs.size()) return PHYS_EINVAL;
  return guarded([&] { return set_frozen(w, body, mask); });
}

int phys_frozen_ports(const phys_world *w, size_t body, unsigned *mask) {
  if (!mask || !valid_body(w, body)) return PHYS_EINVAL;
  *mask = w->bodies[body]->frozen_mask;
  return PHYS_OK;
}

int phys_is_frozen(const phys_world *w, size_t body) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  return w->bodies[body]->all_frozen() ? 1 : 0;
}

/* ---- latches and contacts ----------------------------------------------- */

int phys_latch(phys_world *w, size_t a, int ka, size_t b, int kb, double F_hold_N) {
  if (!valid_body(w, a) || !valid_body(w, b) || a == b) return PHYS_EINVAL;
  if (!valid_port(w, a, ka) || !valid_port(w, b, kb)) return PHYS_EINVAL;
  if (!std::isfinite(F_hold_N) || F_hold_N <= 0.0) return PHYS_EINVAL;
  if (w->bodies[a]->ehs[(size_t)ka].a3 < 0 || w->bodies[b]->ehs[(size_t)kb].a3 < 0)
    return PHYS_ESTATE; /* port frozen */
  for (const Latch &l : w->latches)
    if (l.c && ((l.a == a && l.ka == ka) || (l.b == a && l.kb == ka) || (l.a == b && l.ka == kb) ||
                (l.b == b && l.kb == kb)))
      return PHYS_ESTATE; /* a port holds one latch */
  return guarded([&] { return latch_add(w, a, ka, b, kb, F_hold_N); });
}

int phys_unlatch(phys_world *w, int id) {
  if (!w || id < 0 || (size_t)id >= w->latches.size() || !w->latches[(size_t)id].c) return PHYS_EINVAL;
  return guarded([&] {
    latch_remove(w, id);
    return PHYS_OK;
  });
}

int phys_latch_load(const phys_world *w, int id, double *force_N, double *moment_Nm) {
  if (!w || id < 0 || (size_t)id >= w->latches.size() || !w->latches[(size_t)id].c) return PHYS_EINVAL;
  const Latch &l = w->latches[(size_t)id];
  if (force_N) *force_N = l.load_N;
  if (moment_Nm) *moment_Nm = l.moment_Nm;
  return PHYS_OK;
}

int phys_contacts(const phys_world *w, const phys_contact **out, size_t *n) {
  if (!w || !out || !n) return PHYS_EINVAL;
  *out = w->contacts.data();
  *n = w->contacts.size();
  return PHYS_OK;
}

/* ---- getters ------------------------------------------------------------ */

int phys_get_state(const phys_world *w, size_t body, phys_body_state *out) {
  if (!out || !valid_body(w, body)) return PHYS_EINVAL;
  return guarded([&] {
    const Body &b = *w->bodies[body];
    if (b.bus_ver != w->ver) {
      b.bus_cache = bus_state(b);
      b.bus_ver = w->ver;
    }
    const BusState &s = b.bus_cache;
    from_bt(s.r, out->r);
    quat_from_bt(s.q_WB, out->q);
    from_bt(s.v, out->v);
    from_bt(s.w_B, out->w_B);
    from_bt(s.r_com, out->r_com);
    from_bt(s.v_com, out->v_com);
    return PHYS_OK;
  });
}

int phys_get_mass(const phys_world *w, size_t body, double *mass_kg, double I_B[3][3]) {
  if (!valid_body(w, body)) return PHYS_EINVAL;
  const Body &b = *w->bodies[body];
  if (mass_kg) *mass_kg = b.mass_kg;
  if (I_B) std::memcpy(I_B, b.I_B, sizeof b.I_B);
  return PHYS_OK;
}

int phys_get_ehs_state(const phys_world *w, size_t body, int k, phys_ehs_state *out) {
  return ehs_get(w, body, k, out, true);
}

int phys_get_ehs_pose(const phys_world *w, size_t body, int k, phys_ehs_state *out) {
  return ehs_get(w, body, k, out, false);
}

int phys_get_com(const phys_world *w, size_t body, double c_W_m[3]) {
  if (!c_W_m || !valid_body(w, body)) return PHYS_EINVAL;
  return guarded([&] {
    from_bt(momentum_of(*w->bodies[body]->mb).c, c_W_m);
    return PHYS_OK;
  });
}

int phys_get_momentum(const phys_world *w, size_t body, double p_W_Ns[3], double L_W_Nms[3]) {
  if (!p_W_Ns || !L_W_Nms || !valid_body(w, body)) return PHYS_EINVAL;
  return guarded([&] {
    const Momentum m = momentum_of(*w->bodies[body]->mb);
    from_bt(m.p, p_W_Ns);
    from_bt(m.L, L_W_Nms);
    return PHYS_OK;
  });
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
  const auto mixi = [&h](int64_t x) { /* 8 little-endian bytes */
    for (int i = 0; i < 8; i++) {
      h ^= (unsigned char)((uint64_t)x >> (8 * i));
      h *= 0x100000001b3ULL;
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
      const btMultiBody &mb = *bp->mb;
      for (int i = 0; i < mb.getNumLinks(); i++) {
        mix(mb.getJointPos(i));
        mix(mb.getJointVel(i));
      }
      /* frozen ports: the same pose steps otherwise (a rigid part, not links) */
      mixi(bp->frozen_mask);
    }
    /* the latches in force: who holds whom, how hard, at which relative pose */
    for (const auto &l : w->latches) {
      if (!l.c) continue;
      mixi((int64_t)l.a);
      mixi(l.ka);
      mixi((int64_t)l.b);
      mixi(l.kb);
      mix(l.F_hold);
      for (int i = 0; i < 3; i++) mix(l.pivot_b[i]);
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) mix(l.frame_b[r][c]);
    }
  } catch (...) {
    /* bus_state allocates nothing; keep the boundary exception-free anyway */
  }
  return h;
}

const char *phys_strerror(int r) {
  switch (r) {
#define PHYS_STR_(name, val, str) \
  case name: return str;
    PHYS_ERRNO_MAP(PHYS_STR_)
#undef PHYS_STR_
  default: return "unknown phys error";
  }
}

} /* extern "C" */
