/* test_formest.c — the formation-relative estimate (agents/gnc/formest.h)
 * against its closed forms: the mix itself, and a pair of buses held by
 * the same PD loop on it, whose separation and common position at rest
 * are those formest.c derives.  One ctest per case: `test_formest <case>`.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "formest.h"
#include "sd_test.h"

static void formest_no_partner(void) {
  double r[3] = {1, 2, 3}, v[3] = {0.1, 0.2, 0.3};
  SD_CHECK(fe_mix(0.2, NULL, 0, r, v) == 0);
  SD_CHECK(r[0] == 1 && r[1] == 2 && r[2] == 3 && v[0] == 0.1 && v[1] == 0.2 && v[2] == 0.3);
  fe_partner p = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  SD_CHECK(fe_mix(-0.1, &p, 1, r, v) == -1);
  SD_CHECK(fe_mix(1.1, &p, 1, r, v) == -1);
  SD_CHECK(fe_mix(NAN, &p, 1, r, v) == -1);
  SD_CHECK(fe_mix(0.5, NULL, 1, r, v) == -1);
  SD_CHECK(r[0] == 1 && v[2] == 0.3); /* refused: untouched */
}

/* Partners exactly on their slots, measured exactly: the mix is the truth
 * plus w times the own estimate's error, whatever the number of partners. */
static void formest_exact_partners(void) {
  const double truth[3] = {10.0, -4.0, 0.5}, err[3] = {0.12, -0.07, 0.03}, w = 0.2;
  const double slots[3][3] = {{20, -4, 0.5}, {15, 4.66, 0.5}, {5, 4.66, 0.5}};
  for (int n = 1; n <= 3; n++) {
    fe_partner p[3];
    for (int j = 0; j < n; j++)
      for (int i = 0; i < 3; i++) {
        p[j].slot_L[i] = slots[j][i];
        p[j].rho_L[i] = slots[j][i] - truth[i];
        p[j].rhod_L[i] = 0.0;
      }
    double r[3], v[3] = {0.01, 0, 0};
    for (int i = 0; i < 3; i++) r[i] = truth[i] + err[i];
    SD_CHECK(fe_mix(w, p, n, r, v) == 0);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(r[i], truth[i] + w * err[i], 1e-12);
    SD_CHECK_NEAR(v[0], w * 0.01, 1e-15);
  }
}

/* Two unit masses, slots 10 m apart, each held by the same PD (wn, zeta =
 * 1) on its formation-relative estimate; their own estimates carry
 * constant errors e_i, e_j, the relative measurement is exact.  At rest:
 * separation off by w / (2 - w) (e_i - e_j), common position off by the
 * mean error (formest.c); w = 1 is each on its own estimate. */
static double pair_rest(double w, const double ei[3], const double ej[3], double sep_err[3], double sum_err[3]) {
  const double wn = 0.05, kp = wn * wn, kd = 2.0 * wn, dt = 0.1;
  const double si[3] = {0, 0, 0}, sj[3] = {10, 0, 0};
  double ri[3] = {0.3, -0.2, 0.1}, rj[3] = {10.2, 0.1, -0.1}, vi[3] = {0, 0, 0}, vj[3] = {0, 0, 0};
  double vmax = 0.0;
  for (int k = 0; k < 40000; k++) { /* 4000 s: 30 time constants of the slowest mode */
    fe_partner pi, pj;
    for (int a = 0; a < 3; a++) {
      pi.slot_L[a] = sj[a], pi.rho_L[a] = rj[a] - ri[a], pi.rhod_L[a] = vj[a] - vi[a];
      pj.slot_L[a] = si[a], pj.rho_L[a] = ri[a] - rj[a], pj.rhod_L[a] = vi[a] - vj[a];
    }
    double xi[3], ui[3], xj[3], uj[3];
    for (int a = 0; a < 3; a++) xi[a] = ri[a] + ei[a], ui[a] = vi[a], xj[a] = rj[a] + ej[a], uj[a] = vj[a];
    fe_mix(w, &pi, 1, xi, ui);
    fe_mix(w, &pj, 1, xj, uj);
    for (int a = 0; a < 3; a++) {
      const double fi = kp * (si[a] - xi[a]) - kd * ui[a], fj = kp * (sj[a] - xj[a]) - kd * uj[a];
      vi[a] += fi * dt, vj[a] += fj * dt;
      ri[a] += vi[a] * dt, rj[a] += vj[a] * dt;
    }
    if (k == 39999) vmax = fmax(fmax(fabs(vi[0]), fabs(vj[0])), fmax(fabs(vi[1]), fabs(vj[1])));
  }
  for (int a = 0; a < 3; a++) {
    const double A = si[a] - ri[a], B = sj[a] - rj[a];
    sep_err[a] = A - B;
    sum_err[a] = A + B;
  }
  return vmax;
}

static void formest_pair_at_rest(void) {
  const double ei[3] = {0.08, -0.05, 0.03}, ej[3] = {-0.04, 0.06, -0.02};
  const double ws[3] = {0.2, 0.5, 1.0};
  for (int k = 0; k < 3; k++) {
    const double w = ws[k];
    double sep[3], sum[3];
    const double vmax = pair_rest(w, ei, ej, sep, sum);
    SD_CHECK(vmax < 1e-9); /* at rest */
    for (int a = 0; a < 3; a++) {
      SD_CHECK_NEAR(sep[a], w / (2.0 - w) * (ei[a] - ej[a]), 1e-9);
      SD_CHECK_NEAR(sum[a], ei[a] + ej[a], 1e-9);
    }
  }
}

/* The mix's sigmas against the mix itself: independent Gaussian errors of
 * the own estimate and of each partner's relative filter, pushed through
 * fe_mix (partners on their slots), give per axis an empirical standard
 * deviation within 2 % of fe_mix_sigma's over 40000 draws (the sampling
 * error of a std is 1/sqrt(2N) = 0.35 %); n = 0 is the own sigma. */
static uint64_t lcg_state = 88172645463325252ULL;
static double uniform01(void) {
  lcg_state ^= lcg_state << 13;
  lcg_state ^= lcg_state >> 7;
  lcg_state ^= lcg_state << 17;
  return ((double)(lcg_state >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2.0 * log(uniform01())) * cos(2.0 * M_PI * uniform01()); }

static void formest_mix_sigma(void) {
  const double w = 0.2, P_own[6] = {0.07 * 0.07, 0.05 * 0.05, 0.09 * 0.09, 1e-6, 4e-6, 9e-6};
  const double sr[3][3] = {{0.01, 0.02, 0.015}, {0.03, 0.01, 0.02}, {0.005, 0.04, 0.01}};
  const double sv[3][3] = {{1e-3, 2e-3, 1e-3}, {3e-3, 1e-3, 2e-3}, {2e-3, 2e-3, 4e-3}};
  for (int n = 0; n <= 3; n++) {
    double sig_r[3], sig_v[3];
    SD_CHECK(fe_mix_sigma(w, sr, sv, n, P_own, sig_r, sig_v) == 0);
    const int N = 40000;
    double m2r[3] = {0, 0, 0}, m2v[3] = {0, 0, 0};
    for (int k = 0; k < N; k++) {
      fe_partner p[3];
      double r[3], v[3];
      for (int i = 0; i < 3; i++) {
        r[i] = sqrt(P_own[i]) * gauss(); /* truth at 0: the own error */
        v[i] = sqrt(P_own[3 + i]) * gauss();
      }
      for (int j = 0; j < n; j++)
        for (int i = 0; i < 3; i++) { /* slot s_j, truth rho = s_j: measured with error */
          p[j].slot_L[i] = 10.0 * (j + 1);
          p[j].rho_L[i] = p[j].slot_L[i] + sr[j][i] * gauss();
          p[j].rhod_L[i] = sv[j][i] * gauss();
        }
      SD_CHECK(fe_mix(w, p, n, r, v) == 0);
      for (int i = 0; i < 3; i++) {
        m2r[i] += r[i] * r[i];
        m2v[i] += v[i] * v[i];
      }
    }
    for (int i = 0; i < 3; i++) {
      SD_CHECK_NEAR(sqrt(m2r[i] / N) / sig_r[i], 1.0, 0.02);
      SD_CHECK_NEAR(sqrt(m2v[i] / N) / sig_v[i], 1.0, 0.02);
    }
    if (n == 0) SD_CHECK(sig_r[1] == 0.05 && sig_v[2] == 3e-3);
  }
  double a[3], b[3];
  SD_CHECK(fe_mix_sigma(1.5, sr, sv, 1, P_own, a, b) == -1);
  SD_CHECK(fe_mix_sigma(w, NULL, sv, 1, P_own, a, b) == -1);
  SD_CHECK(fe_mix_sigma(w, sr, sv, -1, P_own, a, b) == -1);
}

SD_TEST_MAIN(SD_CASE(formest_no_partner), SD_CASE(formest_exact_partners), SD_CASE(formest_pair_at_rest), SD_CASE(formest_mix_sigma))
