/* formest.h — the formation-relative estimate (docs/guidance.md, "The
 * formation-relative estimate"): where a cubesat is, judged mostly by the
 * partners it measures relative to itself.
 *
 * With partner j's bus origin relative to the own one, rho_j (a relative
 * filter: vision, or the capture pseudo-measurement once latched) and j's
 * slot s_j, s_j - rho_j is where this bus is if j sits on its slot.  Over
 * the n partners given,
 *     r = w r_own + (1 - w) mean_j (s_j - rho_j),
 *     v = w v_own + (1 - w) mean_j (-rhodot_j)     (slots at rest in LVLH),
 * 0 <= w <= 1 the weight of the own (absolute) estimate; n = 0 leaves r, v
 * at the own estimate.  Two partners each on its own estimate settle with
 * their separation off by the difference of their estimates' errors; fed
 * this instead, a pair held by the same linear loop on each side settles
 * with its separation off by w / (2 - w) of that difference, its common
 * position held on the own estimates at sqrt(w) of the loop's bandwidth
 * (formest.c works it). */
#ifndef SD_FORMEST_H
#define SD_FORMEST_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fe_partner {
  double slot_L[3];  /* [m] the partner's slot, LVLH */
  double rho_L[3];   /* [m] its bus origin minus the own one, LVLH */
  double rhod_L[3];  /* [m/s] the rate of rho_L */
} fe_partner;

/* r, v: in, the own estimate; out, the formation-relative one.  w outside
 * [0, 1] or non-finite, or n < 0: returns -1 and leaves r, v; else 0. */
int fe_mix(double w, const fe_partner *p, int n, double r_L[3], double v_L[3]);

/* The mix's standard deviations per LVLH axis, its terms taken as
 * independent (the slots exact): sigma_r^2 = w^2 P_own + ((1 - w) / n)^2
 * sum_j sigma_rho_j^2, and the same for v.  P_own_diag[6]: the own
 * estimate's variances (r x y z, v x y z); sr_L[j], sv_L[j]: partner j's
 * relative filter's sigmas.  n = 0 gives the own sigmas.  Bad w or n, or a
 * NULL with n > 0: -1, nothing written; else 0. */
int fe_mix_sigma(double w, const double (*sr_L)[3], const double (*sv_L)[3], int n, const double P_own_diag[6],
                 double sigma_r_m[3], double sigma_v_mps[3]);

#ifdef __cplusplus
}
#endif
#endif
