/* bench_bare.cpp — the "bare Bullet loop" beside bench_phys: the very same
 * btMultiBody bodies, links, colliders and constraints (built by the
 * adapter, sd_world; its private phys_impl.h gives the Bullet world),
 * stepped by a plain loop of btMultiBodyDynamicsWorld::stepSimulation
 * without the adapter's per-step work (loads, contacts, momentum
 * projection).
 * Usage: bench_bare [steps]; prints "bare ehs4 folded|deployed us_per_sat X".
 * Not a ctest. */
#include "phys_impl.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ehs_geom.h"

static phys_body_spec sat_spec(int b, bool deployed) {
  phys_body_spec s;
  std::memset(&s, 0, sizeof s);
  s.mass_kg = 27.7;
  s.I_B[0][0] = s.I_B[1][1] = 27.7 / 12.0 * (0.2463 * 0.2463 + 0.454 * 0.454);
  s.I_B[2][2] = 27.7 / 12.0 * 2.0 * 0.2463 * 0.2463;
  s.half_extents_B[0] = s.half_extents_B[1] = 0.12315;
  s.half_extents_B[2] = 0.227;
  s.q[0] = 1.0;
  s.r[0] = 12.0 * (b % 6);
  s.r[1] = 12.0 * (b / 6);
  s.w_B[2] = 0.01 * (b + 1);
  s.n_ehs = 4;
  ehs_geom g;
  ehs_geom_default(&g);
  for (int k = 0; k < 4; k++) {
    phys_ehs_spec &e = s.ehs[k];
    const double sx = k < 2 ? 1.0 : -1.0, sy = (k % 2) == 0 ? 1.0 : -1.0;
    e.C_B[0] = sx * (0.12315 + 0.1);
    e.C_B[1] = sy * 0.061255;
    e.R_BM[0][0] = sx;
    e.R_BM[1][1] = sy;
    e.R_BM[2][2] = sx * sy;
    e.m_housing = g.m_housing;
    e.m_head = g.m_head;
    e.m_links = g.m_links;
    e.m_tip = g.m_tip;
    e.x_folded = ehs_x_folded(&g);
    e.x_max = ehs_reach(&g);
    e.L_E = g.L_E;
    e.segments = std::getenv("SEGS") ? std::atoi(std::getenv("SEGS")) : 1;
    e.q3_min = e.q2_min = -3.0;
    e.q3_max = e.q2_max = 3.0;
    e.q2 = deployed ? 1.0 : 0.0;
    e.x = deployed ? 4.0 : e.x_folded;
  }
  return s;
}

int main(int argc, char **argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 2000;
  if (steps <= 0) return 2;
  for (int dep = 0; dep < 2; dep++) {
    double r[5];
    for (int run = 0; run < 5; run++) {
      phys_world *w = nullptr;
      if (phys_create(&w, 1.0 / 200.0, 10) != PHYS_OK) return 1;
      const int nb = 6;
      for (int b = 0; b < nb; b++) {
        const phys_body_spec s = sat_spec(b, dep != 0);
        if (phys_add_body(w, &s) != b) return 1;
      }
      for (int k = 0; k < 200; k++) w->world.stepSimulation(w->dt_s, 0, w->dt_s);
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < steps; k++) w->world.stepSimulation(w->dt_s, 0, w->dt_s);
      const auto t1 = std::chrono::steady_clock::now();
      r[run] = std::chrono::duration<double, std::micro>(t1 - t0).count() / steps / nb;
      phys_destroy(w);
    }
    std::sort(r, r + 5);
    std::printf("bare ehs4 %-8s us_per_sat %7.3f\n", dep ? "deployed" : "folded", r[2]);
  }
  return 0;
}
