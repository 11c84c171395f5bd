/* formest.c — the formation-relative estimate (formest.h).
 *
 * The pair, per axis, each bus a double integrator under the same PD on
 * its input (k_p, k_d > 0), own estimates r_i + e_i with constant errors
 * e_i, slots s_i, s_j, exact relative measurements rho = r_j - r_i.  With
 * a = s_i - r_i, b = s_j - r_j the slot errors, the inputs' errors are
 *     u_i = w (a - e_i) + (1 - w)(a - b),   u_j = w (b - e_j) + (1 - w)(b - a)
 * and at rest u_i = u_j = 0.  Their difference: (a - b)(2 - w) = w (e_i - e_j),
 * so the separation is off by w / (2 - w) (e_i - e_j) (w = 1: the own
 * estimates alone, off by all of it); their sum: a + b = e_i + e_j, the
 * common position held on the estimates, and the common mode's stiffness
 * is w times the loop's (the relative terms cancel in the sum): sqrt(w) of
 * its bandwidth.  tests/gnc/test_formest.c checks both on the closed loop. */
#include "formest.h"

#include <math.h>
#include <stddef.h>

int fe_mix(double w, const fe_partner *p, int n, double r_L[3], double v_L[3]) {
  if (!isfinite(w) || w < 0.0 || w > 1.0 || n < 0 || (n > 0 && p == NULL)) return -1;
  if (n == 0) return 0;
  double sr[3] = {0, 0, 0}, sv[3] = {0, 0, 0};
  for (int j = 0; j < n; j++)
    for (int i = 0; i < 3; i++) {
      sr[i] += p[j].slot_L[i] - p[j].rho_L[i];
      sv[i] -= p[j].rhod_L[i];
    }
  for (int i = 0; i < 3; i++) {
    r_L[i] = w * r_L[i] + (1.0 - w) * sr[i] / n;
    v_L[i] = w * v_L[i] + (1.0 - w) * sv[i] / n;
  }
  return 0;
}

int fe_mix_sigma(double w, const double (*sr_L)[3], const double (*sv_L)[3], int n, const double P_own_diag[6],
                 double sigma_r_m[3], double sigma_v_mps[3]) {
  if (!isfinite(w) || w < 0.0 || w > 1.0 || n < 0 || P_own_diag == NULL || (n > 0 && (sr_L == NULL || sv_L == NULL)))
    return -1;
  const double wo = n > 0 ? w : 1.0, wp = n > 0 ? (1.0 - w) / n : 0.0;
  for (int i = 0; i < 3; i++) {
    double pr = wo * wo * P_own_diag[i], pv = wo * wo * P_own_diag[3 + i];
    for (int j = 0; j < n; j++) {
      pr += wp * wp * sr_L[j][i] * sr_L[j][i];
      pv += wp * wp * sv_L[j][i] * sv_L[j][i];
    }
    sigma_r_m[i] = sqrt(pr);
    sigma_v_mps[i] = sqrt(pv);
  }
  return 0;
}
