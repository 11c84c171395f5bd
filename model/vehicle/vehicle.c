/* vehicle.c — mass properties of one cubesat (docs/physics.md, "The vehicle").
 *
 * The bus is a uniform cuboid of bus_mass_kg, bus_size_m[0..2] along body
 * x, y, z, centred at the body origin (the bus's geometric centre).  Each
 * folded EHS is a uniform cuboid of ehs_mass_kg, ehs_box_m[0] standing out of
 * the bus face along body x, ehs_box_m[1] along y, ehs_box_m[2] along z,
 * centred on the face in z.  Ports 0 and 1 sit on the +x face, 2 and 3 on the
 * -x face; 0 and 2 toward +y, side by side with 1 and 3:
 *
 *        +y
 *         ^      [2]|      |[0]
 *         |      [3]|  bus |[1]        (looking down body z)
 *         +--> +x
 *
 * A cubesat carries ports 0 .. ehs_ports-1.  The inertia about the composite
 * COM is the sum over boxes of the box's own inertia plus the parallel-axis
 * term m (|d|^2 E - d d^T), d = box centre - COM, products included.
 */
#include "vehicle.h"

#include <string.h>

void veh_ehs_box_centre(const veh_params *v, int port, double c_B[3]) {
  if (port < 0 || port >= VEH_MAX_EHS_PORTS) {
    c_B[0] = c_B[1] = c_B[2] = 0.0; /* no such port: documented as the origin */
    return;
  }
  const double sx = port < 2 ? 1.0 : -1.0;          /* 0, 1: +x face; 2, 3: -x face */
  const double sy = (port % 2) == 0 ? 1.0 : -1.0;    /* 0, 2: toward +y */
  c_B[0] = sx * (0.5 * v->bus_size_m[0] + 0.5 * v->ehs_box_m[0]);
  c_B[1] = sy * 0.5 * v->ehs_box_m[1];
  c_B[2] = 0.0;
}

/* Inertia of a uniform cuboid of mass m and edges a, b, c (x, y, z) about its
 * centre: diag(m/12 (b^2 + c^2), m/12 (a^2 + c^2), m/12 (a^2 + b^2)). */
static void cuboid_inertia(double m, const double e[3], double I[3][3]) {
  memset(I, 0, 9 * sizeof(double));
  I[0][0] = m / 12.0 * (e[1] * e[1] + e[2] * e[2]);
  I[1][1] = m / 12.0 * (e[0] * e[0] + e[2] * e[2]);
  I[2][2] = m / 12.0 * (e[0] * e[0] + e[1] * e[1]);
}

void veh_mass_properties(const veh_params *v, int ehs_ports, double *mass, double com_B[3],
                         double I_B[3][3]) {
  enum { MAX_BODIES = 1 + VEH_MAX_EHS_PORTS };
  double m[MAX_BODIES], c[MAX_BODIES][3];
  double Ic[MAX_BODIES][3][3];
  int n = 0;

  if (ehs_ports < 0) ehs_ports = 0;
  if (ehs_ports > VEH_MAX_EHS_PORTS) ehs_ports = VEH_MAX_EHS_PORTS;

  m[n] = v->bus_mass_kg;
  c[n][0] = c[n][1] = c[n][2] = 0.0;
  cuboid_inertia(v->bus_mass_kg, v->bus_size_m, Ic[n]);
  n++;
  for (int p = 0; p < ehs_ports; p++, n++) {
    m[n] = v->ehs_mass_kg;
    veh_ehs_box_centre(v, p, c[n]);
    cuboid_inertia(v->ehs_mass_kg, v->ehs_box_m, Ic[n]);
  }

  double M = 0.0, com[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < n; i++) {
    M += m[i];
    for (int k = 0; k < 3; k++) com[k] += m[i] * c[i][k];
  }
  for (int k = 0; k < 3; k++) com[k] = M > 0.0 ? com[k] / M : 0.0;

  double I[3][3] = {{0.0}};
  for (int i = 0; i < n; i++) {
    double d[3] = {c[i][0] - com[0], c[i][1] - com[1], c[i][2] - com[2]};
    double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int r = 0; r < 3; r++)
      for (int k = 0; k < 3; k++)
        I[r][k] += Ic[i][r][k] + m[i] * ((r == k ? dd : 0.0) - d[r] * d[k]);
  }

  *mass = M;
  for (int k = 0; k < 3; k++) com_B[k] = com[k];
  memcpy(I_B, I, sizeof I);
}
