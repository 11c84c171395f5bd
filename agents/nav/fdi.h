/* fdi.h — navigation fault detection and isolation of one sensor channel
 * (docs/physics.md, "Navigation fault detection and isolation"): a
 * consistency test on the innovations a Kalman filter forms for that
 * sensor.  Pure: no DDS, no static state, no allocation.
 *
 * A channel is one sensor of fixed dimension dof (GNSS position and
 * velocity 6, the star tracker 3, the vision of one partner 3).  Each fix
 * gives an innovation y = z - h(x) against the filter's prediction and its
 * covariance S = H P H' + R; its normalised innovation squared
 *   e_k = y' S^-1 y  ~ chi2(dof)
 * for a consistent sensor, independent from fix to fix (the innovation
 * sequence of an optimal filter is white).  The window statistic is the sum
 * of the last n <= N of them, ~ chi2(n dof), tested against its quantile at
 * 1 - p_fa:
 *   admitted:  sum > q(n dof, 1 - p_fa)             -> detected (cause NIS),
 *              isolated from that fix on;
 *              no fix for longer than max_gap_s while one is expected
 *                                                   -> detected (cause DROPOUT);
 *   isolated:  its fixes are still tested, never fused; once N of them have
 *              come since the isolation and the window sum is
 *              <= q(N dof, p_readmit)               -> re-admitted.
 * A bias adds |b|^2_S to every e_k, excess noise scales them by the factor
 * squared, a stuck sensor's innovation grows as the state moves away from
 * the frozen value: each raises the sum.  p_fa is per window test; a
 * sliding test makes one each fix, so over M fixes at most M p_fa false
 * alarms are expected.
 */
#ifndef SD_FDI_H
#define SD_FDI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FDI_ERRNO_MAP(X)                                                                 \
  X(FDI_OK, 0, "ok")                                                                     \
  X(FDI_EINVAL, -1, "invalid argument (null pointer, dof out of 1..FDI_MAX_DOF)")        \
  X(FDI_EPARAMS, -2, "invalid fdi_params (a field out of its documented range)")         \
  X(FDI_ENONFINITE, -3, "innovation or covariance not finite")                           \
  X(FDI_ECOV, -4, "innovation covariance not symmetric positive definite")               \
  X(FDI_ETIME, -5, "t_ns earlier than the channel's last step")

typedef enum fdi_err {
#define FDI_ENUM_(name, val, str) name = (val),
  FDI_ERRNO_MAP(FDI_ENUM_)
#undef FDI_ENUM_
} fdi_err;

/* Text of a return code; "unknown fdi error" for anything else. */
const char *fdi_strerror(int err);

#define FDI_MAX_DOF 6     /* largest innovation (GNSS position + velocity) */
#define FDI_MAX_WINDOW 32 /* longest window N */

typedef struct fdi_params {
  int window_n;       /* N, fixes per window, 1..FDI_MAX_WINDOW.  Longer windows see smaller
                         biases (the excess grows as n, the sum's spread as sqrt(n)) and take
                         longer to see a large one only when test_partial is 0.  Default 10 */
  double p_fa;        /* false-alarm probability of one window test, (0, 0.5).  Default 1e-8
                         (nav.h says why) */
  double p_readmit;   /* an isolated channel is re-admitted when its full window's sum is at
                         most the chi2 quantile at this probability, (0, 1).  Default 0.5 (the
                         median: a consistent sensor passes a window one time in two; a
                         sensor still biased by more than ~ 1 / sqrt(N) sigma rarely) */
  double max_gap_s;   /* [s] dropout: longer than this without a fix while fixes are expected.
                         > 0; +inf: no dropout test.  Default 3.5 (3 missed 1 Hz fixes) */
  double nis_cap;     /* each fix enters the sum as min(e_k, nis_cap): a sensor whose refusals
                         the filter answers otherwise (a re-seed) weighs no more than the
                         gate per fix.  > 0; +inf: no cap.  Default +inf */
  int isolate;        /* 1: a detected channel is isolated until re-admitted.  0: a detection
                         is reported and the window emptied, the channel stays admitted: for
                         a sensor whose test cannot tell its fault from another sensor's.
                         Default 1 */
  int test_partial;   /* 1: windows of n < N fixes (after the start, an isolation or a
                         re-admission) are tested too, against q(n dof): a large fault is
                         seen at its first fix.  0: full windows only.  Default 1 */
} fdi_params;

void fdi_params_default(fdi_params *p);
/* 0 or FDI_EPARAMS. */
int fdi_params_check(const fdi_params *p);

/* Upper quantile of the chi-square distribution: x with P(X > x) = p_upper
 * for X ~ chi2(k), k >= 1, 0 < p_upper < 1 (NaN otherwise).  Bisection on
 * the regularised incomplete gamma function to 1e-10 relative. */
double fdi_chi2_quantile_upper(int k, double p_upper);

typedef enum fdi_cause {
  FDI_CAUSE_NONE = 0,
  FDI_CAUSE_NIS = 1,    /* the window sum above its threshold */
  FDI_CAUSE_DROPOUT = 2 /* no fix for longer than max_gap_s */
} fdi_cause;
/* "none", "nis", "dropout". */
const char *fdi_cause_name(fdi_cause c);

typedef enum fdi_event {
  FDI_EV_NONE = 0,
  FDI_EV_DETECTED = 1,  /* detected at this step (out->cause says why), isolated from it on
                           when params.isolate */
  FDI_EV_READMITTED = 2 /* consistent again: admitted from this fix on */
} fdi_event;

/* Caller-allocated; fields may be read, written only through the functions. */
typedef struct fdi_chan {
  int dof;                      /* innovation dimension, 1..FDI_MAX_DOF */
  double thr[FDI_MAX_WINDOW];   /* thr[n - 1]: detection threshold of a window of n fixes,
                                   q(n dof, 1 - p_fa) (a cap only lowers the sum: the false-
                                   alarm probability stays <= p_fa) */
  double thr_readmit;           /* q(N dof, p_readmit) */
  double nis[FDI_MAX_WINDOW];   /* the window: ring of the last n_win fixes' (capped) NIS */
  int head;                     /* next slot of the ring */
  int n_win;                    /* fixes in the window, 0..N */
  int isolated;                 /* 1: not to be fused */
  fdi_cause cause;              /* of the current isolation, NONE when admitted */
  int started;                  /* 1 after the first step */
  int64_t t_ns;                 /* [ns] time of the last step */
  int64_t last_fix_ns;          /* [ns] time of the last fix (the first step before any) */
  uint64_t n_fix, n_detected, n_readmitted;
} fdi_chan;

/* What one step of a channel is given. */
typedef struct fdi_in {
  int have_fix;        /* 1: a fix this step, with y and S; both NULL: a fix with no
                         prediction to test it against (it restarts the dropout clock,
                         is not tested; fuse = admitted) */
  int expected;        /* 1: a fix is expected by now (the dropout clock counts) */
  const double *y;     /* [dof] innovation z - h(x) (the sensor's units) */
  const double *S;     /* [dof x dof] row-major, its covariance H P H' + R */
  int paused;          /* 1 (with have_fix 0): the step's fix is known lost on the way (a
                         dropped sample), not missed by the sensor: the dropout clock
                         does not run over it */
} fdi_in;

typedef struct fdi_out {
  fdi_event event;     /* what changed at this step */
  fdi_cause cause;     /* of a detection */
  int fuse;            /* 1: this step's fix may be fused (the channel is admitted after it) */
  double nis;          /* this fix's y' S^-1 y (uncapped), 0 without a fix */
  double stat;         /* the window sum tested at this fix, or the gap [s] of a dropout */
  double thr;          /* the threshold it was tested against (the gap's: max_gap_s) */
  int n;               /* fixes in that window */
} fdi_out;

/* Channel of dimension dof, admitted, empty window; thresholds from p.
 * 0, FDI_EINVAL, FDI_EPARAMS. */
int fdi_init(fdi_chan *c, const fdi_params *p, int dof);
/* Empty the window, keep the status and the counters: the filter the
 * innovations were formed against was replaced (a re-seed). */
void fdi_clear_window(fdi_chan *c);
/* One step at t_ns [ns] (non-decreasing).  Errors leave *c untouched. */
int fdi_step(fdi_chan *c, const fdi_params *p, const fdi_in *in, fdi_out *out, int64_t t_ns);
void fdi_fini(fdi_chan *c);

#ifdef __cplusplus
}
#endif
#endif
