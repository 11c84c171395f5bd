/* ehs_geom.c — scissor boom geometry, paper eq. 1 (ehs_geom.h).
 *
 *   x(y) = L_E + L_B + (2N + 3) h(y),   h(y) = sqrt(L_L^2 - y^2)
 * h is evaluated as sqrt((L_L - y)(L_L + y)): near the folded end y -> L_L
 * the difference L_L^2 - y^2 cancels badly, the factored form does not.
 * The stroke ends are solved from eq. 1's inverse, so x(y_min) and x(y_max)
 * return the documented 5.026 m and 0.19 m to rounding (~1e-15 m).
 */
#include "ehs_geom.h"

#include <assert.h>
#include <math.h>

#define EHS_REACH_M 5.026   /* x(y_min), Table I */
#define EHS_FOLDED_M 0.19   /* x(y_max): 10 mm inside the 0.200 m box depth */

/* 2N + 3: the number of half-link-length projections between bar and tip. */
static double ehs_nproj(const ehs_geom *g) { return (double)(2 * g->N + 3); }

/* sqrt(L_L^2 - y^2) for y in [-L_L, L_L] (clamped at 0 outside). */
static double ehs_h(const ehs_geom *g, double y) {
  const double d = (g->L_L - y) * (g->L_L + y);
  return d > 0.0 ? sqrt(d) : 0.0;
}

void ehs_geom_default(ehs_geom *g) {
  g->N = 10;
  g->L_L = 0.22;
  g->L_B = 0.03;
  g->L_E = 0.05;
  g->m_housing = 0.60;
  g->m_head = 0.30;
  g->m_links = 1.20;
  g->m_tip = 0.31;
  g->y_min = 0.0;
  g->y_max = g->L_L;
  int r1 = ehs_y_of_x(g, EHS_REACH_M, &g->y_min);
  int r2 = ehs_y_of_x(g, EHS_FOLDED_M, &g->y_max);
  assert(r1 == 0 && r2 == 0);
  (void)r1;
  (void)r2;
}

double ehs_x_of_y(const ehs_geom *g, double y) {
  return g->L_E + g->L_B + ehs_nproj(g) * ehs_h(g, y);
}

int ehs_y_of_x(const ehs_geom *g, double x, double *y) {
  const double x0 = g->L_E + g->L_B;
  const double h = (x - x0) / ehs_nproj(g); /* sqrt(L_L^2 - y^2) */
  if (!(h >= 0.0 && h <= g->L_L)) return -1; /* also rejects NaN */
  const double d = (g->L_L - h) * (g->L_L + h);
  *y = d > 0.0 ? sqrt(d) : 0.0;
  return 0;
}

double ehs_dxdy(const ehs_geom *g, double y) {
  const double h = ehs_h(g, y);
  assert(h > 0.0); /* y = L_L: the Jacobian is unbounded (fully folded) */
  return -ehs_nproj(g) * y / h;
}

double ehs_fx_of_fy(const ehs_geom *g, double y, double f_y) {
  /* Virtual work F_x dx = F_y dy.  At y = 0 (straight links, outside the
   * stroke) dx/dy = 0 and the map is singular: the bar has unbounded
   * leverage. */
  return f_y / ehs_dxdy(g, y);
}

double ehs_x_folded(const ehs_geom *g) { return ehs_x_of_y(g, g->y_max); }
double ehs_reach(const ehs_geom *g) { return ehs_x_of_y(g, g->y_min); }
double ehs_mass(const ehs_geom *g) { return g->m_housing + g->m_head + g->m_links + g->m_tip; }

void ehs_mount_axes(int port, double R_BM[3][3]) {
  /* ports 0, 1 on +x, 2, 3 on -x; 0 and 2 toward +y (docs/physics.md, "The vehicle") */
  const double sx = port < 2 ? 1.0 : -1.0, sy = (port == 0 || port == 2) ? 1.0 : -1.0;
  const double xM[3] = {sx, 0.0, 0.0}, yM[3] = {0.0, sy, 0.0};
  const double zM[3] = {xM[1] * yM[2] - xM[2] * yM[1], xM[2] * yM[0] - xM[0] * yM[2],
                        xM[0] * yM[1] - xM[1] * yM[0]};
  for (int r = 0; r < 3; r++) {
    R_BM[r][0] = xM[r];
    R_BM[r][1] = yM[r];
    R_BM[r][2] = zM[r];
  }
}

void ehs_axes_B(int port, double q3, double q2, double a3_B[3], double a2_B[3], double d_B[3]) {
  double R[3][3];
  ehs_mount_axes(port, R);
  const double c3 = cos(q3), s3 = sin(q3), c2 = cos(q2), s2 = sin(q2);
  const double a3[3] = {1.0, 0.0, 0.0}, a2[3] = {0.0, -s3, c3}, d[3] = {c2, s2 * c3, s2 * s3};
  for (int r = 0; r < 3; r++) {
    a3_B[r] = R[r][0] * a3[0] + R[r][1] * a3[1] + R[r][2] * a3[2];
    a2_B[r] = R[r][0] * a2[0] + R[r][1] * a2[1] + R[r][2] * a2[2];
    d_B[r] = R[r][0] * d[0] + R[r][1] * d[1] + R[r][2] * d[2];
  }
}

double ehs_x_mass_k(const ehs_geom *g, int segments) {
  assert(segments >= 1);
  const double k = (double)segments;
  double sum = 0.0;
  for (int i = 1; i <= segments; i++) {
    const double f = ((double)i - 0.5) / k;
    sum += f * f;
  }
  return g->m_links * sum / k + g->m_tip;
}

double ehs_x_mass(const ehs_geom *g) { return ehs_x_mass_k(g, EHS_SEGMENTS); }

double ehs_j2_inertia_k(const ehs_geom *g, double x, int segments) {
  assert(segments >= 1);
  const double k = (double)segments;
  const double h = 0.5 * ehs_x_folded(g);
  double I = g->m_head * h * h + g->m_tip * (x - h) * (x - h);
  for (int i = 1; i <= segments; i++) {
    const double r = ((double)i - 0.5) / k * x - h;
    I += g->m_links / k * r * r;
  }
  return I;
}

double ehs_j2_inertia(const ehs_geom *g, double x) { return ehs_j2_inertia_k(g, x, EHS_SEGMENTS); }

double ehs_j3_box_inertia(const ehs_geom *g) {
  const double w = 0.12251, l = 0.44454; /* [m] folded box face, Table I */
  return (g->m_housing + g->m_head) * (w * w + l * l) / 12.0;
}

double ehs_j3_inertia_k(const ehs_geom *g, double x, double q2, int segments) {
  const double s2 = sin(q2);
  return ehs_j3_box_inertia(g) + s2 * s2 * ehs_j2_inertia_k(g, x, segments);
}

double ehs_j3_inertia(const ehs_geom *g, double x, double q2) {
  return ehs_j3_inertia_k(g, x, q2, EHS_SEGMENTS);
}

void ehs_geom_for_mass(ehs_geom *g, double ehs_mass_kg) {
  ehs_geom_default(g);
  const double k = ehs_mass_kg / ehs_mass(g);
  g->m_housing *= k;
  g->m_head *= k;
  g->m_links *= k;
  g->m_tip *= k;
}

void ehs_bar_state(const ehs_geom *g, double x, double xd, double *y, double *yd) {
  const double lo = ehs_x_of_y(g, g->y_max), hi = ehs_x_of_y(g, g->y_min);
  const double xc = !(x >= lo) ? lo : x > hi ? hi : x; /* NaN -> folded */
  double v = g->y_max;
  if (ehs_y_of_x(g, xc, &v) != 0) v = g->y_max;
  if (v < g->y_min) v = g->y_min;
  if (v > g->y_max) v = g->y_max;
  *y = v;
  *yd = isfinite(xd) ? xd / ehs_dxdy(g, v) : 0.0;
}
