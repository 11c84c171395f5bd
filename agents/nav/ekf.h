/* ekf.h — error-state (multiplicative) extended Kalman filter of one
 * cubesat's own navigation state, and the selection of the navigation tier
 * (docs/physics.md, "Navigation filter", has the dynamics, their exact
 * discretisation, the measurement models and the tiers; paper section III).
 * C interface of a C++/Eigen adapter (ekf.cpp): no C++ exception crosses
 * it, no allocation anywhere, no DDS.
 *
 * Nominal state (docs/physics.md, "Frames and conventions"):
 *   r_L   [m]      bus frame origin in LVLH
 *   v_L   [m/s]    d/dt r_L relative to the rotating LVLH frame, LVLH axes
 *   q_LB           attitude, Hamilton scalar first, rotates body -> LVLH
 *   b_B   [rad/s]  gyro bias, body axes (gyro reads w_B + b_B + noise)
 * Error state, 12 entries in this order (the covariance P is over it):
 *   dr (0..2, LVLH), dv (3..5, LVLH), dtheta (6..8), db (9..11, body)
 * dtheta is the LOCAL (body-axes) attitude error:
 *   q_true = q_est (x) Exp(dtheta),  Exp(phi) = (cos|phi|/2, sin(|phi|/2) phi/|phi|)
 *
 * Dynamics: CW translation driven by the known commanded thrust
 * acceleration a_cmd_B = f_B / m and white acceleration noise; attitude from
 * the bias-corrected gyro and the LVLH rate.  ekf_propagate holds the gyro
 * reading and a_cmd_B over the interval and discretises exactly (Phi is the
 * exact Jacobian of the discrete map).  The updates (GNSS, star tracker,
 * vision of a partner's target, capture) fuse at the filter's time in Joseph
 * form with the covariance reset of the attitude injection and a chi-square
 * gate on the normalised innovation: a gated measurement changes only the
 * reject counter and last_nis (EKF_EGATE); any other error leaves the state
 * bit for bit untouched.  ekf_tier_select (with hysteresis) names the
 * primary sensor; every valid measurement is fused in every tier.
 */
#ifndef SD_EKF_H
#define SD_EKF_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define EKF_ERRNO_MAP(X)                                                                  \
  X(EKF_OK, 0, "ok")                                                                      \
  X(EKF_EINVAL, -1, "invalid argument (null pointer or state not initialized)")           \
  X(EKF_EPARAMS, -2, "invalid ekf_params (a field out of its documented range)")          \
  X(EKF_ENONFINITE, -3, "input has a NaN or infinite value")                              \
  X(EKF_ESIGMA, -4, "sigma not positive and finite")                                      \
  X(EKF_ECOV, -5, "covariance not symmetric positive (semi)definite")                     \
  X(EKF_EQUAT, -6, "quaternion norm not within 1e-3 of 1")                                \
  X(EKF_ETIME, -7, "t_ns not after the filter time, or interval beyond params.max_dt_s")  \
  X(EKF_EGATE, -8, "measurement rejected: NIS beyond the chi-square gate (counted)")      \
  X(EKF_ENUMERIC, -9, "numerical failure (innovation covariance not PD or non-finite)")   \
  X(EKF_EINTERNAL, -10, "internal error (C++ exception)")                                 \
  X(EKF_ERANGE, -11, "range negative or not finite, or unknown tier")

typedef enum ekf_err {
#define EKF_ENUM_(name, val, str) name = (val),
  EKF_ERRNO_MAP(EKF_ENUM_)
#undef EKF_ENUM_
} ekf_err;

/* Text of a return code; "unknown ekf error" for anything else. */
const char *ekf_strerror(int err);

/* ---------------------------------------------------------------- tiers */

typedef enum nav_tier {
  NAV_TIER_GNSS = 0,    /* far: relative GNSS primary */
  NAV_TIER_VISION = 1,  /* approach: LED vision primary, < 5 cm relative */
  NAV_TIER_CAPTURE = 2  /* final: latched (or tips within capture distance) */
} nav_tier;

typedef struct ekf_tier_params {
  double vision_in_m;   /* [m] enter VISION at range <= this. Default 15 (the cameras'
                           range, model/sensors/sensors.h vision.range_max_m) */
  double vision_out_m;  /* [m] leave VISION at range > this. Default 16 (hysteresis) */
  double capture_in_m;  /* [m] CAPTURE without latch at range <= this (vision valid). Default 0.05 */
  double capture_out_m; /* [m] leave that CAPTURE at range > this. Default 0.075 */
} ekf_tier_params;
/* Requires 0 < capture_in <= capture_out < vision_in <= vision_out. */

void ekf_tier_params_default(ekf_tier_params *tp);

/* Next tier from the previous one (NAV_TIER_GNSS at start):
 *   latch_closed                                  -> CAPTURE
 *   else !vision_valid                            -> GNSS
 *   else range <= capture_in, or prev == CAPTURE and range <= capture_out
 *                                                 -> CAPTURE
 *   else range <= vision_in, or prev != GNSS and range <= vision_out
 *                                                 -> VISION
 *   else                                          -> GNSS
 * range_m [m] >= 0.  Returns 0, EKF_EINVAL (null), EKF_EPARAMS, or
 * EKF_ERANGE (range NaN/inf/negative, prev unknown); *out untouched on error. */
int ekf_tier_select(const ekf_tier_params *tp, nav_tier prev, double range_m, int vision_valid,
                    int latch_closed, nav_tier *out);
/* "gnss", "vision", "capture"; "unknown" otherwise. */
const char *ekf_tier_name(nav_tier t);

/* --------------------------------------------------------------- filter */

typedef struct ekf_params {
  double n_radps;          /* [rad/s] mean motion; 0 = free space (orbit: none).
                              1.107e-3 at 500 km.  Default 0 */
  double accel_noise;      /* [m/s^2/sqrt(Hz)] white acceleration density: thrust
                              magnitude/direction errors (a few % of 3.6 mm/s^2),
                              EHS reactions of slow joint motion, unmodelled forces.
                              Default 1e-3; raise it for fast boom motion */
  double gyro_noise;       /* [rad/s/sqrt(Hz)] gyro white noise density (angle random
                              walk).  Default 3.162e-6 = 1e-5 rad/s per sample at
                              10 Hz times sqrt(0.1 s); nav_params_default matches it to
                              the sensor model's 1e-4 rad/s per sample */
  double gyro_bias_rw;     /* [rad/s/sqrt(s)] gyro bias random walk. Default 1e-6 */
  double sigma0_r_m;       /* [m] initial position sigma per axis. Default 0.5 (one GNSS fix) */
  double sigma0_v_mps;     /* [m/s] initial velocity sigma. Default 0.05 (GNSS velocity) */
  double sigma0_att_rad;   /* [rad] initial attitude sigma per axis. Default 1e-3 */
  double sigma0_bias_radps;/* [rad/s] initial gyro bias sigma. Default 1e-4 */
  double max_dt_s;         /* [s] longest propagation interval accepted (the gyro is
                              held over it). Default 1.0 */
  double gate_3dof;        /* NIS gate of 3-dof measurements: chi2 99.9 % = 16.266.
                              +inf disables the gate */
  double gate_6dof;        /* NIS gate of GNSS position + velocity: 22.458 */
  /* Sensor sigmas for the caller (the updates take sigma explicitly): */
  double sigma_gnss_r_m;   /* [m] 0.5 (the sensor model's) */
  double sigma_gnss_v_mps; /* [m/s] 0.05 */
  double sigma_star_rad;   /* [rad] per axis, 5e-5 */
  double vision_sigma_ref_m;  /* [m] vision sigma at vision_range_ref_m: 0.01 */
  double vision_range_ref_m;  /* [m] 5.0: sigma = ref (rho / range_ref)^2 */
  double sigma_capture_m;  /* [m] capture pseudo-measurement, 1e-3 */
  ekf_tier_params tier;    /* ekf_tier_params_default */
} ekf_params;

/* Fills the defaults above. */
void ekf_params_default(ekf_params *p);
/* 0 or EKF_EPARAMS: rates/densities finite >= 0, sigmas and max_dt finite
 * > 0, gates > 0 (inf allowed), tier ordered. Every function checks it. */
int ekf_params_check(const ekf_params *p);

/* Vision sigma per axis [m] at range rho [m]: ref (rho / range_ref)^2
 * (by default 1 cm (rho / 5 m)^2, the sensor model's).  NaN for a bad p or rho < 0. */
double ekf_vision_sigma_m(const ekf_params *p, double rho_m);

typedef enum ekf_meas {
  EKF_MEAS_GNSS = 0,
  EKF_MEAS_STAR = 1,
  EKF_MEAS_VISION = 2,
  EKF_MEAS_CAPTURE = 3,
  EKF_MEAS_COUNT = 4
} ekf_meas;

/* Caller-allocated. Fields may be read (documented units); write them only
 * through the functions. */
typedef struct ekf_state {
  uint32_t magic;          /* set by ekf_init */
  int64_t t_ns;            /* [ns sim time] time of the estimate */
  double r_L[3];           /* [m] */
  double v_L[3];           /* [m/s] */
  double q_LB[4];          /* unit, LVLH<-B */
  double b_B[3];           /* [rad/s] gyro bias */
  double w_B[3];           /* [rad/s] bias-corrected gyro rate of the last propagation
                              (body w.r.t. inertial); 0 before the first */
  double P[144];           /* error-state covariance, row-major 12 x 12 (order above) */
  /* Accounting. */
  uint64_t n_accepted[EKF_MEAS_COUNT]; /* fused measurements per kind */
  uint64_t n_rejected[EKF_MEAS_COUNT]; /* gated (EKF_EGATE) per kind */
  double last_nis;         /* NIS of the last update that reached the gate (fused or not) */
  int last_nis_dof;        /* its degrees of freedom (3 or 6) */
  /* Cache of the translational discretization, a pure function of the key
   * (n, dt, accel_noise): recomputed when the key changes. */
  int cache_valid;
  double cache_n, cache_dt, cache_qa;
  double Phi_tt[36];       /* exp(A dt), row-major 6 x 6 */
  double Gam_t[18];        /* int_0^dt exp(A s) ds [0; I], 6 x 3 */
  double Q_tt[36];         /* translational Q_d, 6 x 6 */
} ekf_state;

typedef struct ekf_init_state {
  double r_L[3];           /* [m] */
  double v_L[3];           /* [m/s] */
  double q_LB[4];          /* |q| within 1e-3 of 1 (normalized) */
  double b_B[3];           /* [rad/s] usually 0 */
  int64_t t_ns;            /* [ns] time of this state */
} ekf_init_state;

/* Initialize s at x0 with the diagonal covariance of params.sigma0_*.
 * Returns 0, EKF_EINVAL, EKF_EPARAMS, EKF_ENONFINITE, EKF_EQUAT. */
int ekf_init(ekf_state *s, const ekf_params *p, const ekf_init_state *x0);
/* As ekf_init, but the accounting (counters) is kept: a restart. */
int ekf_reset(ekf_state *s, const ekf_params *p, const ekf_init_state *x0);
void ekf_fini(ekf_state *s);

/* Replace the covariance (row-major 12 x 12, symmetric within 1e-9
 * relative, positive definite).  0, EKF_EINVAL, EKF_ENONFINITE, EKF_ECOV. */
int ekf_set_cov(ekf_state *s, const double P[144]);

/* Add var_rad2 [rad^2] to each attitude-error variance: rotation the
 * propagation could not model (nav.h, params.gyro_timing_s).  0, EKF_EINVAL
 * (var not both finite and >= 0), EKF_ENUMERIC. */
int ekf_add_att_noise(ekf_state *s, double var_rad2);

/* Re-seeds after a sensor the filter kept rejecting (nav.h "reseed"): the
 * states named take the measured values, their covariance becomes diagonal
 * (the sigmas given) and uncorrelated with the other states, which keep
 * theirs.  ekf_reseed_att: attitude q_LB (normalised) with sigma_rad, and
 * the gyro bias covariance back to params.sigma0_bias_radps (its estimate
 * kept).  ekf_reseed_pos: position r_L with sigma_r_m, velocity v_L with
 * sigma_v_mps.  0, EKF_EINVAL, EKF_EPARAMS, EKF_ENONFINITE, EKF_ESIGMA,
 * EKF_EQUAT. */
int ekf_reseed_att(ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad);
int ekf_reseed_pos(ekf_state *s, const ekf_params *p, const double r_L[3], const double v_L[3],
                   double sigma_r_m, double sigma_v_mps);

/* Propagate from s->t_ns to t_ns with the gyro reading w_meas_B [rad/s]
 * and the commanded acceleration a_cmd_B = f_B / m [m/s^2] (the thrust the
 * actuators will apply, i.e. after saturation, over the vehicle's current
 * mass) held over the interval.  0 < t_ns - s->t_ns <= max_dt_s, else EKF_ETIME.  Also
 * EKF_EINVAL, EKF_EPARAMS, EKF_ENONFINITE, EKF_ENUMERIC. */
int ekf_propagate(ekf_state *s, const ekf_params *p, const double w_meas_B[3],
                  const double a_cmd_B[3], int64_t t_ns);

/* Updates.  Each returns 0 (fused), EKF_EGATE (NIS beyond the gate: not
 * fused, n_rejected and last_nis updated), or, with the state untouched,
 * EKF_EINVAL (null / not initialized), EKF_EPARAMS, EKF_ENONFINITE (NaN/inf
 * in any input), EKF_ESIGMA (sigma <= 0 or inf), EKF_ECOV (target
 * covariance), EKF_EQUAT, EKF_ENUMERIC.  NIS of the fused or gated
 * measurement in s->last_nis (dof s->last_nis_dof). */

/* GNSS position r_L [m] with sigma_r_m per axis; v_L [m/s] may be NULL,
 * else fused with it (6 dof) with sigma_v_mps. */
int ekf_update_gnss(ekf_state *s, const ekf_params *p, const double r_L[3], double sigma_r_m,
                    const double *v_L, double sigma_v_mps);
/* Star tracker q_LB (|q| within 1e-3 of 1), small-angle sigma_rad per axis. */
int ekf_update_star(ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad);
/* The innovation of ekf_update_gnss / ekf_update_star without fusing it:
 * y = z - h(x) and S = H P H' + R (row-major), the state untouched (the
 * fault detection of nav.h tests a sensor with it, fused or not).  GNSS: y
 * [m, m/s] and S of dimension 6 with v_L, 3 without (y[6], S[36] suffice);
 * star: y [rad] the rotation vector Log(q_est^-1 q_meas), S 3 x 3.  0 or the
 * update's argument errors (EKF_EINVAL, EKF_EPARAMS, EKF_ENONFINITE,
 * EKF_ESIGMA, EKF_EQUAT). */
int ekf_innov_gnss(const ekf_state *s, const ekf_params *p, const double r_L[3], double sigma_r_m,
                   const double *v_L, double sigma_v_mps, double *y, double *S);
int ekf_innov_star(const ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad, double y[3],
                   double S[9]);
/* Vision: z_B [m] measured camera-to-target vector in body axes; p_target_L
 * [m] and P_target_L [m^2, row-major 3 x 3, symmetric PSD; zero allowed]
 * the target point's estimate; cam_B [m] camera offset in body axes;
 * sigma_m [m] per axis (ekf_vision_sigma_m of the range). */
int ekf_update_vision(ekf_state *s, const ekf_params *p, const double z_B[3],
                      const double p_target_L[3], const double P_target_L[9], const double cam_B[3],
                      double sigma_m);
/* Capture, only while latched: own tip at tip_B [m, body axes, encoders]
 * coincides with the partner's tip p_tip_L [m] (covariance P_tip_L [m^2]);
 * sigma_m ~ params.sigma_capture_m. */
int ekf_update_capture(ekf_state *s, const ekf_params *p, const double p_tip_L[3],
                       const double P_tip_L[9], const double tip_B[3], double sigma_m);

/* Predicted vision measurement h = R_BL (p_target_L - r_L) - cam_B [m] and
 * its Jacobian H (row-major 3 x 12) w.r.t. the error state: H = [-R_BL, 0,
 * [u x], 0], u = R_BL (p_target_L - r_L).  H may be NULL. */
int ekf_vision_predict(const ekf_state *s, const double p_target_L[3], const double cam_B[3],
                       double h_B[3], double *H);

/* LVLH position p_L = r_L + R_LB c_B [m] of the body-fixed point c_B [m]
 * and its covariance P_L = J P J' [m^2, row-major 3 x 3], J = [I, 0,
 * -R_LB [c_B x], 0] — what a cubesat broadcasts for its partner's vision
 * (LED target) or capture (tip).  P_L may be NULL. */
int ekf_point_L(const ekf_state *s, const double c_B[3], double p_L[3], double *P_L);

typedef struct ekf_estimate {
  double r_L[3], v_L[3];   /* [m], [m/s] */
  double q_LB[4];
  double b_B[3];           /* [rad/s] */
  double w_B[3];           /* [rad/s] bias-corrected gyro rate */
  double sigma[12];        /* sqrt(diag P), error-state order */
  int64_t t_ns;            /* [ns] */
} ekf_estimate;

/* The estimate and its 1-sigma; 0 or EKF_EINVAL. */
int ekf_get_estimate(const ekf_state *s, ekf_estimate *out);
/* The full covariance, row-major 12 x 12; 0 or EKF_EINVAL. */
int ekf_get_cov(const ekf_state *s, double P[144]);

#ifdef __cplusplus
}
#endif
#endif
