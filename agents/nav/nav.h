/* nav.h — navigation of one cubesat: turns the sensor sample of a control
 * tick into the state estimate the controller uses (DESIGN.md section 3,
 * "Navigation").  No DDS here (STYLE.md): the agent's main converts the IDL
 * Sensors sample into a nav_sample.
 *
 * Modes:
 *   NAV_TRUTH  `navigation: truth` (the paper's own simplification): the
 *              sample is truth and is passed through unchanged.
 * (The estimated mode, relative GNSS / LED vision with a filter, is added by
 * a later issue as another enum value.)
 *
 * Frames: positions and velocities of the bus frame origin in LVLH (velocity
 * relative to the rotating frame, LVLH axes); q Hamilton scalar first,
 * LVLH<-B; w_B body rate w.r.t. inertial, body axes (what a gyro reads).
 *
 * Staleness is explicit (STYLE.md "Errors"): every accepted sample must be
 * strictly newer than the last accepted one.  A sample that is not newer
 * (older, or the same tick again) is rejected with NAV_ESTALE and the output
 * has valid = 0 — the last value is never silently reused.
 */
#ifndef SD_NAV_H
#define SD_NAV_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define NAV_ERRNO_MAP(X)                                                       \
  X(NAV_OK, 0, "ok")                                                           \
  X(NAV_EINVAL, -1, "invalid argument (null pointer or params.mode)")          \
  X(NAV_ESTALE, -2, "stale sample: sample.t_ns not newer than the last one")   \
  X(NAV_ENOSAMPLE, -3, "sample not valid (sample.valid == 0)")                 \
  X(NAV_EFUTURE, -4, "sample from the future: sample.t_ns > t_ns")             \
  X(NAV_ENONFINITE, -5, "sample has a NaN or infinite field")

typedef enum nav_err {
#define NAV_ENUM_(name, val, str) name = (val),
  NAV_ERRNO_MAP(NAV_ENUM_)
#undef NAV_ENUM_
} nav_err;

/* Text of a return code; "unknown nav error" for anything else. */
const char *nav_strerror(int err);

typedef enum nav_mode {
  NAV_TRUTH = 0 /* pass truth through (scenario `navigation: truth`) */
} nav_mode;

typedef struct nav_params {
  nav_mode mode; /* default NAV_TRUTH */
} nav_params;

/* One sensor sample of one control tick. */
typedef struct nav_sample {
  double r[3];     /* [m] position of the bus frame origin, LVLH */
  double v[3];     /* [m/s] d/dt of r relative to LVLH, LVLH axes */
  double q[4];     /* attitude LVLH<-B, Hamilton (w, x, y, z) */
  double w_B[3];   /* [rad/s] body rate w.r.t. inertial, body axes */
  int64_t t_ns;    /* [ns of sim time] when the sample was taken */
  int valid;       /* 1 when the fields hold a measurement, else 0 */
} nav_sample;

/* The estimate handed to guidance and control. */
typedef struct nav_estimate {
  double r[3];     /* [m] LVLH */
  double v[3];     /* [m/s] LVLH */
  double q[4];     /* LVLH<-B */
  double w_B[3];   /* [rad/s] body axes */
  int64_t t_ns;    /* [ns of sim time] time the estimate refers to */
  int valid;       /* 1 when usable; 0 after any error of nav_step */
} nav_estimate;

/* Caller-allocated; treat as opaque. */
typedef struct nav_state {
  int64_t last_t_ns; /* [ns] time of the last accepted sample */
  int have_last;     /* 0 until a sample was accepted */
} nav_state;

/* 0, or NAV_EINVAL for a null pointer or an unsupported params->mode. */
int nav_init(nav_state *s, const nav_params *p);
/* Forget the sample history (e.g. after a restart); the next valid sample
 * of any time is accepted. */
void nav_reset(nav_state *s);
/* Estimate at sim time t_ns [ns] from `in`.  Returns 0 and out->valid = 1,
 * or a negative nav_err with out->valid = 0 and the state unchanged:
 * NAV_ENOSAMPLE, NAV_ESTALE (in->t_ns <= last accepted), NAV_EFUTURE
 * (in->t_ns > t_ns), NAV_ENONFINITE, NAV_EINVAL.  No allocation. */
int nav_step(nav_state *s, const nav_params *p, const nav_sample *in, nav_estimate *out,
             int64_t t_ns);
void nav_fini(nav_state *s);

#ifdef __cplusplus
}
#endif
#endif
