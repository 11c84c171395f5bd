/* nav.h — navigation of one cubesat: turns the sensor sample of a control
 * tick into the state estimate the controller uses (docs/physics.md,
 * "Navigation with partners"; the filter itself is ekf.h, "Navigation
 * filter"; paper section III).  No DDS here: the agent's main converts the
 * IDL Sensors sample and the partners' AgentStatus into a nav_sample.
 *
 * NAV_TRUTH (`navigation: truth`): the sample's r, v, q, w_B are passed
 * through bit for bit.  NAV_ESTIMATED (`navigation: estimated`), each step:
 *   init       at the first accepted sample: the prior when the sample is at
 *              prior.t_ns, else (a restart) the first fresh GNSS fix and
 *              star-tracker attitude (NAV_ENOINIT until then);
 *   propagate  the EKF to sample.t_ns, the previous gyro reading and a_cmd_B
 *              held over the interval (a missing gyro held for up to
 *              gyro_max_gap_s, then NAV_ENOGYRO; a gap beyond the EKF's
 *              max_dt_s re-initialises the filter);
 *   fuse       the own GNSS (fresh fixes only) and star tracker: the EKF is
 *              the own-sensor estimate the cubesat broadcasts;
 *   fdi        before each GNSS, star-tracker and vision fix is fused, its
 *              innovation against the prediction enters that sensor's
 *              consistency test (fdi.h; vision one channel per partner); a
 *              detected sensor is isolated: its fixes are tested, never
 *              fused, never re-seed, until the test re-admits it; the
 *              step reports each detection and re-admission (out->fdi);
 *   reseed     a star tracker (GNSS) the filter rejected reseed_star_n
 *              (reseed_gnss_n) times in a row is believed over the filter: the
 *              attitude (position and velocity) is re-seeded from it
 *              (ekf_reseed_att / ekf_reseed_pos) and the step says so;
 *   relative   per partner with a usable broadcast, a relative filter fed by
 *              the vision targets of that partner and the capture
 *              pseudo-measurement;
 *   output     r, v per LVLH axis the information-weighted mean of the own
 *              estimate and where each partner's broadcast and relative
 *              filter put this cubesat (never fed back into the EKF); w_B
 *              the gyro minus the estimated bias; the tier (ekf_tier_select;
 *              vision counts while a relative filter has a measurement younger
 *              than rel_max_gap_s).
 * A gated or refused measurement and a broken partner broadcast are skipped
 * and counted; they never fail the step.
 *
 * Frames (docs/physics.md, "Frames and conventions"): LVLH, the bus frame
 * origin; q Hamilton scalar first, LVLH<-B; w_B the body rate w.r.t.
 * inertial, body axes.  Staleness is explicit: a sample not strictly newer
 * than the last accepted one is NAV_ESTALE with valid = 0.  Every error but
 * NAV_ENOGYRO leaves the state unchanged (but for last_ekf_err).
 */
#ifndef SD_NAV_H
#define SD_NAV_H

#include <stdint.h>

#include "ekf.h"
#include "fdi.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define NAV_ERRNO_MAP(X)                                                                      \
  X(NAV_OK, 0, "ok")                                                                          \
  X(NAV_EINVAL, -1, "invalid argument (null pointer, params out of range, or a count)")       \
  X(NAV_ESTALE, -2, "stale sample: sample.t_ns not newer than the last one")                  \
  X(NAV_ENOSAMPLE, -3, "sample not valid (sample.valid == 0)")                                \
  X(NAV_EFUTURE, -4, "sample from the future: sample.t_ns > t_ns")                            \
  X(NAV_ENONFINITE, -5, "sample has a NaN or infinite field")                                 \
  X(NAV_ENOINIT, -6, "estimated: no prior at this time and no fresh GNSS + star sample yet")  \
  X(NAV_ENOGYRO, -7, "estimated: no gyro reading for longer than params.gyro_max_gap_s")      \
  X(NAV_EFILTER, -8, "estimated: the filter failed (nav_state.last_ekf_err has the reason)")

typedef enum nav_err {
#define NAV_ENUM_(name, val, str) name = (val),
  NAV_ERRNO_MAP(NAV_ENUM_)
#undef NAV_ENUM_
} nav_err;

/* Text of a return code; "unknown nav error" for anything else. */
const char *nav_strerror(int err);

typedef enum nav_mode {
  NAV_TRUTH = 0,    /* pass truth through (scenario `navigation: truth`) */
  NAV_ESTIMATED = 1 /* EKF on the measured sensors (`navigation: estimated`) */
} nav_mode;

#define NAV_MAX_PORTS 4   /* EHS ports 0..3 (swarm::MAX_EHS) */
#define NAV_MAX_VISION 16 /* vision targets per sample (swarm::MAX_VISION) */
#define NAV_MAX_PARTNERS 64 /* partner broadcasts per sample */
#define NAV_FDI_MAX_VISION 16 /* partners whose vision is monitored (the first seen; the rest
                                 are fused unmonitored) */
#define NAV_MAX_FDI_EVENTS 8  /* fault-detection events reported per step (the rest counted) */

/* The sensors the fault detection tests (nav_fdi_event.sensor). */
typedef enum nav_sensor {
  NAV_SENSOR_GNSS = 0,
  NAV_SENSOR_STAR = 1,
  NAV_SENSOR_VISION = 2 /* of one partner (nav_fdi_event.partner) */
} nav_sensor;
/* "gnss", "star", "vision"; "unknown" otherwise. */
const char *nav_sensor_name(nav_sensor s);

/* What a vision measurement is of (nav_vision.kind). */
typedef enum nav_target_kind {
  NAV_TARGET_BUS = 0, /* the partner's bus origin */
  NAV_TARGET_TIP = 1  /* one of its end-effector tips */
} nav_target_kind;

/* The cameras (nav_vision.cam).  A face camera sits at nav_params.cam_B[cam];
 * an end-effector camera NAV_CAM_EHS0 + p at the own tip of port p,
 * nav_sample.tip_B[p] (skipped when p >= n_ports). */
typedef enum nav_cam {
  NAV_CAM_PLUS_X = 0,  /* at the +x_B face */
  NAV_CAM_MINUS_X = 1, /* at the -x_B face */
  NAV_CAM_EHS0 = 2,    /* on port 0's end effector, looking along its boom */
  NAV_CAM_EHS1 = 3,
  NAV_CAM_EHS2 = 4,
  NAV_CAM_EHS3 = 5
} nav_cam;

/* The prior of NAV_ESTIMATED ("init" above). */
typedef struct nav_prior {
  int valid;       /* 1: use it for a start at t_ns.  Default 0 */
  double r[3];     /* [m] LVLH (scenario agent pose x y z) */
  double v[3];     /* [m/s] LVLH (scenario agent velocity) */
  double q[4];     /* LVLH<-B (scenario pose angles), |q| within 1e-3 of 1 */
  int64_t t_ns;    /* [ns] time of the prior: 0, the run's start */
} nav_prior;

typedef struct nav_params {
  nav_mode mode;            /* default NAV_TRUTH */
  /* NAV_ESTIMATED only (ignored by NAV_TRUTH): */
  ekf_params ekf;           /* filter; nav_params_default: ekf_params_default with n_radps
                               and gyro_noise matched to the world's sensor model, and
                               accel_noise 1e-4 (nav.c says why) */
  nav_prior prior;          /* default not valid */
  double cam_B[2][3];       /* [m] camera 0 (+x_B) and 1 (-x_B) from the bus origin:
                               (+-0.12315, 0, 0), the EHS face centres (model/sensors/sensors.h
                               vision.cam_x_m) */
  double partner_max_age_s; /* [s] a partner broadcast older than this is not used.
                               Default 0.5 (5 ticks at 10 Hz); > 0 */
  double gyro_max_gap_s;    /* [s] longest gyro gap bridged by holding the last reading.
                               Default 0.5; >= 0 */
  int use_gnss_velocity;    /* 1: fuse GNSS velocity with the position (6 dof). Default 1 */
  double rel_accel_noise;   /* [m/s^2/sqrt(Hz)] relative filters: white relative acceleration
                               density (the partner's thrust, unmodelled forces on both).
                               Default 2e-3; > 0 */
  double rel_sigma0_v_mps;  /* [m/s] relative filters: initial velocity sigma. Default 0.05
                               (a GNSS velocity); > 0 */
  double rel_max_gap_s;     /* [s] a relative filter without a measurement this long restarts.
                               Default 1.0; > 0 */
  double gyro_timing_s;     /* [s] uncertainty of when within the interval the rate the
                               gyro reports applied (sample latency, the integration of the
                               attitude): the attitude variance gains (gyro_timing_s
                               |w_now - w_last|)^2 per step, so a slew does not leave an
                               attitude error the star tracker's gate then refuses.
                               Default 5e-3; >= 0 */
  int reseed_star_n;        /* star-tracker fixes rejected in a row that re-seed the attitude
                               from the last of them ("reseed").  Default 5 (1 s); 0 never
                               (a sensor that may be biased is never believed over the
                               filter); >= 0 */
  int reseed_gnss_n;        /* GNSS fixes rejected in a row that re-seed position and velocity
                               (the velocity only with use_gnss_velocity; else it is kept with
                               sigma0_v_mps) from the last of them.  Default 3 (3 s); 0 never;
                               >= 0 */
  /* Fault detection and isolation ("fdi"; docs/physics.md, "Navigation fault detection and
   * isolation", has the choice of the windows and of p_fa): */
  int fdi_enable;           /* 1: test, isolate, re-admit; 0: every fix fused as without it.
                               Default 1 */
  fdi_params fdi_gnss;      /* GNSS (6 dof with use_gnss_velocity, else 3): window 10 fixes
                               (10 s), p_fa 1e-8, dropout after 3.5 s without a fresh fix */
  fdi_params fdi_star;      /* star tracker (3 dof): window 25 fixes (5 s), p_fa 1e-8, each fix
                               capped at ekf.gate_3dof (a run of refusals is the re-seed's to
                               answer), dropout after 1.5 s; detected, not isolated (isolate
                               0): its innovations test the gyro as much, and a stuck gyro
                               must not cost the star tracker */
  fdi_params fdi_vision;    /* vision of one partner (3 dof): window 20 fixes, p_fa 1e-8, each
                               fix capped at ekf.gate_3dof; dropout after 2 s without a fix of
                               the dock partner of a capture in force (not latched on that
                               port), seen within fdi_vision_expect_s, its broadcast within the
                               cameras' range (ekf.tier.vision_in_m) */
  double fdi_vision_expect_s; /* [s] see fdi_vision.  Default 10; > 0 */
  double fdi_vision_floor_m;  /* [m] per axis, added in quadrature to a vision target's sigma in
                                 its test (not in the fusion): the camera offsets and tip
                                 targets come from quantised encoders (14-bit joints on booms
                                 of up to 4.8 m, 1 mm extension: ~1 mm per axis over the two
                                 tips, constant while the joints are), which the 0.1 mm sigma
                                 of a target at 0.5 m does not cover.  Default 2e-3; >= 0 */
} nav_params;

/* Defaults above for `mode`, with the filter's mean motion n_radps [rad/s]
 * (0: orbit none) and the gyro density of a gyro sampled every control tick
 * dt_s [s] with 1e-4 rad/s per sample (model/sensors/sensors.h gyro.sigma_radps):
 * gyro_noise = 1e-4 sqrt(dt_s) rad/s/sqrt(Hz). */
void nav_params_default(nav_params *p, nav_mode mode, double n_radps, double dt_s);

/* A vision target of the sample (swarm::VisionTarget). */
typedef struct nav_vision {
  int32_t owner;   /* agent id of the cubesat seen */
  int32_t kind;    /* nav_target_kind; any other value is skipped */
  int32_t port;    /* tip's port 0..3; -1 for a bus */
  int32_t cam;     /* nav_cam; any other value is skipped */
  double p_B[3];   /* [m] measured camera-to-target vector, own body axes */
  double sigma_m;  /* [m] its 1-sigma per axis, > 0 */
} nav_vision;

/* What a partner broadcast (its AgentStatus) for vision and capture. */
typedef struct nav_partner {
  int32_t id;                      /* agent id, > 0 */
  int64_t t_ns;                    /* [ns] time of its estimate */
  double r_L[3];                   /* [m] its bus origin estimate, LVLH */
  double v_L[3];                   /* [m/s] its velocity (extrapolates r_L to the sample) */
  double P_r_diag[3];              /* [m^2] its position variance per LVLH axis (P_diag[0..2]) */
  double P_v_diag[3];              /* [m^2/s^2] its velocity variance per axis (P_diag[3..5]) */
  unsigned tip_mask;               /* bit p: tip_L[p] holds port p's tip */
  double tip_L[NAV_MAX_PORTS][3];  /* [m] its tip estimates, LVLH */
  double tip_v_L[NAV_MAX_PORTS][3];/* [m/s] their velocities (0 when unknown) */
} nav_partner;

/* One sensor sample of one control tick. */
typedef struct nav_sample {
  int64_t t_ns;    /* [ns of sim time] when the sample was taken */
  int valid;       /* 1 when the sample exists, else 0 */
  int dropped;     /* 1: the sample was lost on the way and this is the last one held
                      (no measurement in it): fault detection counts no missed fix */
  /* NAV_TRUTH: truth (ignored by NAV_ESTIMATED) */
  double r[3];     /* [m] position of the bus frame origin, LVLH */
  double v[3];     /* [m/s] d/dt of r relative to LVLH, LVLH axes */
  double q[4];     /* attitude LVLH<-B, Hamilton (w, x, y, z) */
  double w_B[3];   /* [rad/s] body rate w.r.t. inertial, body axes */
  /* Own EHS (both modes: the broadcast tips come from them) */
  int n_ports;                      /* 0..NAV_MAX_PORTS */
  double tip_B[NAV_MAX_PORTS][3];   /* [m] end-effector contact point from the bus origin,
                                       body axes, from the joint encoders (ehs_geom.h:
                                       C + (x - x_folded/2) d) */
  /* NAV_ESTIMATED: the measured sensors (ignored by NAV_TRUTH) */
  int gnss_valid;
  int64_t gnss_t_ns;               /* [ns] when the fix was measured */
  double gnss_r[3];                /* [m] LVLH */
  double gnss_v[3];                /* [m/s] LVLH */
  int gyro_valid;
  double gyro_B[3];                /* [rad/s] body rate + bias + noise */
  int star_valid;
  double star_q[4];                /* LVLH<-B */
  int n_vision;                    /* 0..NAV_MAX_VISION (0 when the cameras did not sample) */
  nav_vision vision[NAV_MAX_VISION];
  double a_cmd_B[3];               /* [m/s^2] thrust acceleration commanded over (previous
                                      sample, this sample], body axes: net force on the bus
                                      / mass */
  int latched[NAV_MAX_PORTS];      /* latch switch per port */
  int32_t latch_peer[NAV_MAX_PORTS];      /* agent latched to, 0 none */
  int32_t latch_peer_port[NAV_MAX_PORTS]; /* its port, -1 none */
  int dock_port;                   /* own port of a capture / hold / release in force, -1 none */
  int32_t dock_partner;            /* its partner agent, 0 none */
  int32_t dock_partner_port;       /* the partner's port, -1 any */
  const nav_partner *partners;     /* the partners' broadcasts (may be NULL when 0) */
  int n_partners;                  /* 0..NAV_MAX_PARTNERS */
} nav_sample;

/* One detection or re-admission of the step (nav_estimate.fdi). */
typedef struct nav_fdi_event {
  nav_sensor sensor;
  int32_t partner;  /* vision: the partner's id; else 0 */
  fdi_event event;  /* FDI_EV_DETECTED (and isolated from this step on) or FDI_EV_READMITTED */
  fdi_cause cause;  /* of a detection */
  double stat;      /* the window's NIS sum (a dropout: the gap [s]) */
  double thr;       /* its threshold (detection: q(n dof, 1 - p_fa); re-admission: q(N dof,
                       p_readmit); dropout: max_gap_s) */
  int n, dof;       /* fixes in the window, their dimension */
  int isolated;     /* 1: the sensor is isolated after this event */
} nav_fdi_event;

/* The estimate handed to guidance and control. */
typedef struct nav_estimate {
  double r[3];     /* [m] LVLH */
  double v[3];     /* [m/s] LVLH */
  double q[4];     /* LVLH<-B */
  double w_B[3];   /* [rad/s] body axes (estimated: bias-corrected gyro) */
  int64_t t_ns;    /* [ns of sim time] time the estimate refers to */
  int valid;       /* 1 when usable; 0 after any error of nav_step */
  double P_fused_diag[6];         /* [m^2, m^2/s^2] variances of r, v per axis (0 in truth) */
  /* For the AgentStatus broadcast: the own-sensor estimate ("fuse" above) */
  double r_own[3];                /* [m] LVLH (truth: r) */
  double v_own[3];                /* [m/s] LVLH (truth: v) */
  double P_diag[12];              /* its error-state covariance diagonal (ekf.h order); 0 in truth */
  double tip_L[NAV_MAX_PORTS][3]; /* [m] own tips r_own + R_LB tip_B, LVLH (ports < n_ports) */
  /* What this step did (estimated; 0 in truth): */
  double range_m;                 /* [m] range the tier was chosen on, -1 none */
  int gnss_fused, star_fused, capture_fused; /* 1 when fused this step */
  int gnss_stale;                 /* 1: a GNSS fix was flagged valid but not fresh */
  int n_vision_fused, n_vision_gated; /* vision targets fused / gated by the relative filters */
  int n_vision_skipped;           /* targets without a usable partner broadcast, or bad fields */
  int n_rel_used;                 /* partners whose relative filter entered r, v */
  int n_gated;                    /* measurements of any kind gated (EKF_EGATE) this step */
  int n_partner_bad;              /* partner broadcasts skipped as broken */
  int gyro_held;                  /* 1: no gyro this sample, the last reading was held */
  int reseeded_att, reseeded_pos; /* 1: re-seeded this step ("reseed") */
  int gnss_isolated, star_isolated; /* 1: the sensor is isolated after this step ("fdi") */
  int n_vision_isolated;          /* vision targets tested but not fused (their partner's
                                     vision isolated) */
  int n_fdi;                      /* detections and re-admissions this step, in order */
  nav_fdi_event fdi[NAV_MAX_FDI_EVENTS];
  int n_fdi_dropped;              /* beyond NAV_MAX_FDI_EVENTS */
} nav_estimate;

/* The relative filter of one partner ("relative" above). */
typedef struct nav_rel {
  int32_t id;              /* partner agent id; 0 = slot free / filter not running */
  int64_t t_ns;            /* [ns] time of x */
  int64_t last_meas_ns;    /* [ns] time of the last fused measurement */
  int64_t start_ns;        /* [ns] when it started (its first measurement) */
  double x[3][2];          /* per LVLH axis: relative position [m], velocity [m/s] */
  double P[3][3];          /* per axis: covariance p00 [m^2], p01 [m^2/s], p11 [m^2/s^2] */
} nav_rel;

/* The fault-detection channels ("fdi"); a channel of dof 0 is initialised
 * at its first use. */
typedef struct nav_fdi_state {
  fdi_chan gnss, star;
  int32_t vis_id[NAV_FDI_MAX_VISION]; /* partner of each vision channel, 0 free */
  fdi_chan vis[NAV_FDI_MAX_VISION];
} nav_fdi_state;

/* Caller-allocated; treat as opaque. */
typedef struct nav_state {
  int64_t last_t_ns; /* [ns] time of the last accepted sample */
  int have_last;     /* 0 until a sample was accepted */
  /* NAV_ESTIMATED */
  ekf_state ekf;
  int ekf_ready;            /* 1 once initialised */
  int have_gyro;            /* 1 once a gyro reading was seen */
  double gyro_B[3];         /* [rad/s] the last gyro reading */
  int64_t gyro_t_ns;        /* [ns] its time */
  int64_t gnss_t_ns;        /* [ns] time of the last fused GNSS fix, -1 none */
  nav_tier tier;            /* tier of the last step */
  int last_ekf_err;         /* the EKF's code behind the last NAV_EFILTER / skip */
  uint64_t n_init;          /* filter (re)initialisations */
  int star_rejected_run;    /* star-tracker fixes rejected in a row ("reseed") */
  int gnss_rejected_run;    /* GNSS fixes rejected in a row */
  uint64_t n_reseed_att, n_reseed_pos; /* re-seeds so far */
  nav_rel rel[NAV_MAX_PARTNERS]; /* relative filters, one per partner in view */
  nav_fdi_state fdi;        /* "fdi" */
} nav_state;

/* 0, or NAV_EINVAL for a null pointer or bad params (mode unknown; in
 * estimated mode: ekf_params_check, cameras, ages, prior quaternion). */
int nav_init(nav_state *s, const nav_params *p);
/* Forget the sample history and the filter (e.g. after a restart); the next
 * valid sample of any time is accepted. */
void nav_reset(nav_state *s);
/* Estimate at sim time t_ns [ns] from `in`.  Returns 0 and out->valid = 1,
 * or a negative nav_err with out->valid = 0 and the state unchanged:
 * NAV_ENOSAMPLE, NAV_ESTALE (in->t_ns <= last accepted), NAV_EFUTURE
 * (in->t_ns > t_ns), NAV_ENONFINITE (a field of the own sample; partner
 * broadcasts are screened instead), NAV_EINVAL (null, counts
 * out of range), NAV_ENOINIT, NAV_EFILTER; and NAV_ENOGYRO after
 * propagating ("propagate" above).  No allocation. */
int nav_step(nav_state *s, const nav_params *p, const nav_sample *in, nav_estimate *out,
             int64_t t_ns);
/* The relative filter of partner `id` as of the last step: 1 and the 1-sigma
 * per LVLH axis of the partner's bus origin relative to the own one
 * (sigma_r_m[3] [m], sigma_v_mps[3] [m/s]) when it runs and vision or
 * capture measured it within p->rel_max_gap_s of the last step, else 0 and
 * nothing written. */
int nav_rel_sigma(const nav_state *s, const nav_params *p, int32_t id, double sigma_r_m[3],
                  double sigma_v_mps[3]);
/* The same filter's state: 1 and the partner's bus origin relative to the
 * own one, r_m[3] [m] and v_mps[3] [m/s] LVLH at the last step's time, under
 * the same conditions, else 0 and nothing written. */
int nav_rel_state(const nav_state *s, const nav_params *p, int32_t id, double r_m[3], double v_mps[3]);
void nav_fini(nav_state *s);

#ifdef __cplusplus
}
#endif
#endif
