/* afd.h — actuator fault detection: a dead or stuck thruster pair or
 * reaction wheel found from its commanded against its measured effect
 * (docs/physics.md, "Actuator fault detection").  Pure: no DDS, no static
 * state, no allocation.
 *
 * Six channels, one per actuator axis: thruster pairs x, y, z (body), then
 * wheels x, y, z.  Each step the caller gives, per channel, the commanded
 * effect since the last step du (a thruster: the velocity change its
 * commanded force makes along its body axis, F dt / m [m/s]; a wheel: the
 * momentum change its commanded torque makes, -tau dt [N m s]) and, when
 * there is one, the measured level y of the same quantity (the measured
 * velocity along the axis less the modelled gravity, accumulated; the wheel's
 * tachometer).  With U the commanded effect accumulated, a responding
 * actuator gives
 *     H0:  z = y - U = c + e,           e white, N(0, sigma^2) per sample,
 * and a dead or stuck one (its output constant whatever is commanded)
 *     H1:  y = c + s t + e              (s the output [unit/s]: 0 when dead).
 * Over the window of the last n <= N samples:
 *     S0 = sum (z - mean z)^2 / sigma^2      ~ chi2(n - 1) under H0,
 *     S1 = the residual of y's least-squares line / sigma^2 ~ chi2(n - 2) under H1.
 * A channel is detected when S0 > q(n - 1, 1 - p_fa) (the response is not
 * the commanded one: the false-alarm probability of one test is p_fa) and
 * S1 <= q(n - 2, 1 - p_line) (the output is constant: what a dead or stuck
 * actuator does, and what a lost command or measurement does not -- those
 * follow the command in part) and the response is not the command late by
 * L = 1 .. AFD_MAX_LAG steps (S0 of y - U(k - L) > q(n - 1, 1 - p_fa) for
 * every L: a command or a sample delayed, whose level over a short window
 * is as straight as a stuck actuator's when the command changes slowly)
 * and no other wheel's S0 passes its threshold at that step (a lost or
 * late command or sample hits every actuator at once; the wheels are
 * measured finely and always commanded); then the fitted s is its output
 * (dead when |s| is within the noise of the fit or below s_dead).  A
 * response later than AFD_MAX_LAG steps can be taken for a stuck one.
 * A detected channel stays detected (no re-admission).  Each step tests the
 * whole window and its newest half, quarter, ... down to n_min = max(N/4,
 * 5) samples, each against its own n: a fault that began within the window
 * is seen once the part after its onset passes, without waiting for the
 * samples before it to leave (a healthy actuator's level is no line).  So
 * a step makes at most 3 tests: its false-alarm probability is at most
 * 3 p_fa.  stat and thr in afd_out are the whole window's.
 */
#ifndef SD_AFD_H
#define SD_AFD_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AFD_ERRNO_MAP(X)                                                                 \
  X(AFD_OK, 0, "ok")                                                                     \
  X(AFD_EINVAL, -1, "invalid argument (null pointer)")                                   \
  X(AFD_EPARAMS, -2, "invalid afd_params (a field out of its documented range)")         \
  X(AFD_ENONFINITE, -3, "a commanded effect, level or time not finite")                  \
  X(AFD_ETIME, -4, "t_s earlier than the last step's")

typedef enum afd_err {
#define AFD_ENUM_(name, val, str) name = (val),
  AFD_ERRNO_MAP(AFD_ENUM_)
#undef AFD_ENUM_
} afd_err;

/* Text of a return code; "unknown afd error" for anything else. */
const char *afd_strerror(int err);

#define AFD_MAX_WINDOW 256 /* longest window N */
#define AFD_MAX_LAG 8      /* steps: a response this late is a late one, not a fault */
#define AFD_N_CHAN 6       /* thruster x, y, z, wheel x, y, z */
#define AFD_THRUSTER 0     /* channel = 3 * actuator + body axis */
#define AFD_WHEEL 1

/* One actuator kind's test. */
typedef struct afd_kind_params {
  int window_n;   /* N, samples per window, 8..AFD_MAX_WINDOW.  A longer window sees a smaller
                     missing effect (S0 grows as u^2 n^3 for a constant command u) */
  double sigma;   /* > 0, the measured level's white noise, 1 sigma [m/s or N m s] */
  double s_dead;  /* >= 0 [unit/s]: a fitted output below this is "dead" */
} afd_kind_params;

typedef struct afd_params {
  afd_kind_params thr, whl;  /* thrusters, wheels (defaults: afd_params_default) */
  double p_fa;    /* false-alarm probability of one window test, (0, 0.5).  Default 1e-9 */
  double p_line;  /* a dead or stuck actuator's line is refused with this probability,
                     (0, 0.5).  Default 1e-3 */
} afd_params;

/* Defaults: thrusters N = 200, sigma 1e-3 m/s (a level measured every tick
 * that is exact but for the unmodelled: truth navigation); wheels N = 100,
 * sigma 1e-6 N m s (the tachometer's resolution); s_dead 1e-5 m/s^2 and
 * 1e-5 N m; p_fa 1e-9, p_line 1e-3.  The flight software sets the
 * thrusters' N and sigma for estimated navigation (GNSS velocity). */
void afd_params_default(afd_params *p);
/* 0 or AFD_EPARAMS. */
int afd_params_check(const afd_params *p);

typedef struct afd_chan {
  double t[AFD_MAX_WINDOW], u[AFD_MAX_WINDOW], y[AFD_MAX_WINDOW]; /* ring of samples */
  double ul[AFD_MAX_WINDOW][AFD_MAX_LAG]; /* U at 1 .. AFD_MAX_LAG steps before each sample's */
  int head, n;
  double U;                   /* the commanded effect accumulated */
  double Uh[AFD_MAX_LAG + 1]; /* U of the last steps, by step % (AFD_MAX_LAG + 1) */
  int detected;               /* 1: dead or stuck (stays) */
} afd_chan;

typedef struct afd_state {
  afd_chan ch[AFD_N_CHAN];
  int n_min[2];                          /* shortest window tested, per kind */
  double thr0[2][AFD_MAX_WINDOW + 1];    /* q(n - 1, 1 - p_fa) by n, per kind */
  double thr1[2][AFD_MAX_WINDOW + 1];    /* q(n - 2, 1 - p_line) by n */
  int started;
  int64_t k;                             /* steps taken */
  double t_s;                            /* [s] time of the last step */
  int mask;                              /* bit c: channel c detected */
} afd_state;

typedef struct afd_in {
  double t_s;                  /* [s] time of the levels, non-decreasing */
  double du[AFD_N_CHAN];       /* the commanded effect since the last step */
  int have[AFD_N_CHAN];        /* 1: y[c] is a measured level at t_s */
  double y[AFD_N_CHAN];        /* the measured level (any constant offset) */
  int pause[AFD_N_CHAN];       /* 1: the channel's model does not hold over this step (an
                                  unmeasured force or torque: a latch, a boom moving, a wheel
                                  at its capacity): its window is emptied, nothing tested */
} afd_in;

typedef struct afd_det {       /* a detection */
  int chan;                    /* 0..5 */
  double stat, thr;            /* S0 and its threshold q(n - 1, 1 - p_fa) */
  double line, line_thr;       /* S1 and q(n - 2, 1 - p_line) */
  int n;                       /* samples in the window */
  double out_rate;             /* the fitted output s [m/s^2 or N m s / s], from the samples
                                  after the onset (the window split where z before and y's
                                  line after fit best) */
  double out_sigma;            /* its 1 sigma */
  double onset_t_s;            /* [s] the first sample after that split: the fault's onset */
  double cmd_rate;             /* the mean commanded rate over the window */
  int stuck;                   /* 0 dead (|s| <= max(3 out_sigma, s_dead)), 1 stuck at s */
} afd_det;

typedef struct afd_out {
  int n_det;                   /* detections of this step */
  afd_det det[AFD_N_CHAN];
  double stat[AFD_N_CHAN];     /* each channel's S0 of this step (0 untested) */
  double thr[AFD_N_CHAN];      /* its threshold (0 untested) */
  int mask;                    /* bit c: channel c detected (this step or before) */
} afd_out;

/* Every channel responding, empty windows.  0, AFD_EINVAL, AFD_EPARAMS. */
int afd_init(afd_state *s, const afd_params *p);
/* One step.  Errors leave *s untouched. */
int afd_step(afd_state *s, const afd_params *p, const afd_in *in, afd_out *out);
void afd_fini(afd_state *s);

/* "thruster" or "wheel"; "xyz"[c % 3] is the axis. */
const char *afd_actuator_name(int chan);

#ifdef __cplusplus
}
#endif
#endif
