/* phys_fixture.h — the cubesats the physics adapter's tests (test_phys_*.c)
 * build: the 1-EHS bus with an honest non-diagonal tensor, the 27.7 kg bus
 * with n EHS as links from ehs_geom_default, a pair of cubesats with booms
 * deployed tip to tip; and what several of them measure.
 */
#ifndef SD_PHYS_FIXTURE_H
#define SD_PHYS_FIXTURE_H

#include "ehs_geom.h"
#include "phys.h"
#include "physics_test.h"

/* The bus (docs/physics.md, "The vehicle") with one folded EHS on port 0
 * (+x face, toward +y): 27.7 kg bus + 2.41 kg EHS, the EHS centre at
 * (0.22315, 0.061255, 0) from the bus centre.  The tensor is written by hand (box bus + box EHS,
 * rounded, with the product of inertia the off-centre EHS gives); the tests
 * need an honest non-diagonal tensor, not the exact CAD numbers. */
static inline phys_body_spec ehs1_spec(void) {
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  s.mass_kg = 30.11;
  s.com_B[0] = 2.41 * 0.22315 / 30.11;
  s.com_B[1] = 2.41 * 0.061255 / 30.11;
  s.com_B[2] = 0.0;
  const double I[3][3] = {{0.6581, -0.0302, 0.0}, {-0.0302, 0.7874, 0.0}, {0.0, 0.0, 0.4435}};
  memcpy(s.I_B, I, sizeof I);
  s.half_extents_B[0] = 0.12315;
  s.half_extents_B[1] = 0.12315;
  s.half_extents_B[2] = 0.227;
  s.q[0] = 1.0;
  return s;
}

static inline phys_world *new_world(void) {
  phys_world *w = NULL;
  const int r = phys_create(&w, DT, 10);
  SD_CHECK(r == PHYS_OK && w != NULL);
  return w;
}

/* The 27.7 kg bus (docs/physics.md, "The vehicle"; a uniform 0.2463 x
 * 0.2463 x 0.454 m box) with `n` EHS on ports 0 .. n-1, spec built from ehs_geom_default and
 * the mount frames of ehs_geom.h (x_M the face normal, y_M toward the port's
 * side, z_M = x_M x y_M), box centres as veh_ehs_box_centre. */
static const double k_bus_m = 27.7, k_bus_size[3] = {0.2463, 0.2463, 0.454};
static const double k_box[3] = {0.200, 0.12251, 0.44454};

static inline void port_frame(int port, double C[3], double R[3][3]) {
  const double sx = port < 2 ? 1.0 : -1.0, sy = (port % 2) == 0 ? 1.0 : -1.0;
  C[0] = sx * (0.5 * k_bus_size[0] + 0.5 * k_box[0]);
  C[1] = sy * 0.5 * k_box[1];
  C[2] = 0.0;
  const double xm[3] = {sx, 0, 0}, ym[3] = {0, sy, 0};
  double zm[3];
  t_cross(xm, ym, zm);
  for (int r = 0; r < 3; r++) {
    R[r][0] = xm[r];
    R[r][1] = ym[r];
    R[r][2] = zm[r];
  }
}

static inline phys_body_spec ehs_bus_spec(int n, int segments) {
  phys_body_spec s;
  memset(&s, 0, sizeof s);
  s.mass_kg = k_bus_m;
  const double a2 = k_bus_size[0] * k_bus_size[0], b2 = k_bus_size[1] * k_bus_size[1],
               c2 = k_bus_size[2] * k_bus_size[2];
  s.I_B[0][0] = k_bus_m / 12.0 * (b2 + c2);
  s.I_B[1][1] = k_bus_m / 12.0 * (a2 + c2);
  s.I_B[2][2] = k_bus_m / 12.0 * (a2 + b2);
  for (int i = 0; i < 3; i++) s.half_extents_B[i] = 0.5 * k_bus_size[i];
  s.q[0] = 1.0;
  s.n_ehs = n;
  ehs_geom g;
  ehs_geom_default(&g);
  for (int k = 0; k < n; k++) {
    phys_ehs_spec *e = &s.ehs[k];
    port_frame(k, e->C_B, e->R_BM);
    e->m_housing = g.m_housing;
    e->m_head = g.m_head;
    e->m_links = g.m_links;
    e->m_tip = g.m_tip;
    e->x_folded = ehs_x_folded(&g);
    e->x_max = ehs_reach(&g);
    e->L_E = g.L_E;
    e->segments = segments;
    e->q3_min = -K_PI;
    e->q3_max = K_PI;
    e->q2_min = -K_PI;
    e->q2_max = K_PI;
    e->x = e->x_folded;
  }
  return s;
}

/* Total linear momentum and angular momentum about the world origin of
 * bodies 0 .. n-1: H_O = sum (L_k about its COM + c_k x p_k). */
static inline void pair_momentum(phys_world *w, size_t n, double P[3], double H[3]) {
  memset(P, 0, 3 * sizeof P[0]);
  memset(H, 0, 3 * sizeof H[0]);
  for (size_t k = 0; k < n; k++) {
    double p[3], L[3], c[3], cxp[3];
    SD_CHECK(phys_get_momentum(w, k, p, L) == PHYS_OK);
    SD_CHECK(phys_get_com(w, k, c) == PHYS_OK);
    t_cross(c, p, cxp);
    for (int i = 0; i < 3; i++) {
      P[i] += p[i];
      H[i] += L[i] + cxp[i];
    }
  }
}

/* Two cubesats on the x axis, boom 0 of a (a_ports EHS) and boom 2 of b
 * (three EHS) deployed to 2 m toward each other, the tips 5 cm apart and
 * closing at 2 cm/s; contacts on or off. */
static inline phys_world *tip_to_tip_pair(int contacts, int a_ports) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, contacts) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(a_ports, 1), b = ehs_bus_spec(3, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach) + 0.05;
  b.v[0] = -0.02;
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  return w;
}

#endif
