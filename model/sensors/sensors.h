/* sensors.h — the sensor models of one cubesat (docs/physics.md, "Sensors",
 * has each sensor's model and defaults, the rates, the noise streams and
 * the faults; paper section III).  The world calls sens_step once per
 * control tick per agent with that agent's truth and the truth of the
 * others, and copies sens_out into the agent's DDS Sensors sample.  No DDS
 * here; no allocation after sens_init.
 *
 * Frames (docs/physics.md, "Frames and conventions"): positions and
 * velocities of the bus frame origin in LVLH (velocity relative to the
 * rotating frame, LVLH axes); q_LB rotates body vectors into LVLH, Hamilton,
 * scalar first; w_B is the body rate w.r.t. inertial space in body axes;
 * R_BL = R_LB^T.  Time: integer nanoseconds of sim time.
 *
 * Sensors (sens_sensor): GNSS (relative: the own bus origin r_L, v_L), GYRO
 * (w_B + a random-walk bias + white noise), STAR (q_LB (x) exp(dtheta_B/2)),
 * VISION (LED-pattern cameras: two at the +-x_B face centres looking along
 * +-x_B, and one on every end effector looking out along its boom, whose
 * pose the caller passes in LVLH (cam_ehs_L, cam_ehs_dir_L: this module
 * knows no vehicle geometry); the camera-to-target vectors, body axes, of
 * the other cubesats' buses and tips within cone and range, nearest first,
 * no occlusion; one target seen by two cameras is reported by each), MAG
 * (a constant Earth field
 * plus the caller's magnets_L_T), ENC (J3, J2 and the extension, quantised),
 * LATCH (passed through).
 *
 * Rates: a sensor with period P > 0 samples on the step whose t_ns enters a
 * new period (floor(t_ns / P) changes; the first step always samples); P = 0
 * samples every step.  A step without a sample gives valid = 0: a stale
 * value is never reused.  Noise: every sensor draws from its own stream
 * (seed, agent id, SENS_STREAM_BASE + sensor), the same count of numbers on
 * each sample whatever its fault, so enabling, faulting or retuning one
 * never changes another's noise; same seed and inputs -> bit-identical
 * outputs in any process.
 */
#ifndef SD_SENSORS_H
#define SD_SENSORS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define SENS_ERRNO_MAP(X)                                                                  \
  X(SENS_OK, 0, "ok")                                                                      \
  X(SENS_EINVAL, -1, "invalid argument (null pointer, sensor or fault mode out of range)") \
  X(SENS_EPARAM, -2, "invalid sensor parameter (bad_field names it)")                      \
  X(SENS_ETIME, -3, "t_ns negative or not newer than the previous step")                   \
  X(SENS_ENONFINITE, -4, "truth or fault value has a NaN or infinite field")               \
  X(SENS_ETRUTH, -5, "truth out of range (q_LB or a camera direction not unit, n_ehs, "  \
                     "latched, target kind, port or count)")                               \
  X(SENS_EFAULT, -6, "fault not applicable (latch bias or noise) or noise factor < 0")     \
  X(SENS_EID, -7, "agent id not positive")

typedef enum sens_err {
#define SENS_ENUM_(name, val, str) name = (val),
  SENS_ERRNO_MAP(SENS_ENUM_)
#undef SENS_ENUM_
} sens_err;

/* Text of a return code; "unknown sens error" for anything else. */
const char *sens_strerror(int err);

/* ---- deterministic random numbers ------------------------------------------
 * xoshiro256** 1.0 (Blackman & Vigna, 2018) seeded by splitmix64 (Steele,
 * Lea & Flood, 2014; the seeding Vigna recommends).  Seeding of a stream:
 *   k = mix(seed); k = mix(k ^ (uint64)agent_id); k = mix(k ^ stream);
 *   s[0..3] = four successive splitmix64 outputs from state k,
 * with mix(z) = one splitmix64 step from state z (add 0x9E3779B97F4A7C15,
 * then the two xor-shift-multiply rounds).  Uniforms take the top 53 bits:
 * u = (x >> 11) * 2^-53 in [0, 1).  Gaussians: Marsaglia's polar method
 * (u, v uniform in [-1, 1), reject s = u^2 + v^2 outside (0, 1), return
 * u sqrt(-2 ln s / s) and cache v sqrt(-2 ln s / s) for the next call).
 * Uses only integer arithmetic, IEEE sqrt and libm log (so bit-identical
 * wherever the world runs with the same libm). */
typedef struct sens_rng {
  uint64_t s[4];      /* xoshiro256** state, never all zero */
  double cached;      /* second polar deviate */
  int have_cached;    /* 1 when `cached` is pending */
} sens_rng;

/* One splitmix64 step: advances *x, returns the output. */
uint64_t sens_splitmix64(uint64_t *x);
void sens_rng_seed(sens_rng *r, uint64_t seed, int32_t agent_id, uint64_t stream);
uint64_t sens_rng_u64(sens_rng *r);   /* xoshiro256** next() */
double sens_rng_uniform(sens_rng *r); /* [0, 1) */
double sens_rng_gauss(sens_rng *r);   /* N(0, 1) */

/* ---- sensors and faults ---------------------------------------------------- */
typedef enum sens_sensor {
  SENS_GNSS = 0,
  SENS_GYRO = 1,
  SENS_STAR = 2,
  SENS_VISION = 3,
  SENS_MAG = 4,
  SENS_ENC = 5,
  SENS_LATCH = 6,
  SENS_COUNT = 7
} sens_sensor;

/* Stream id of sensor i: SENS_STREAM_BASE + i ("SENS" in ASCII, shifted),
 * apart from the streams other modules draw from. */
#define SENS_STREAM_BASE UINT64_C(0x53454E5300000000)

typedef enum sens_fault_mode {
  SENS_FAULT_OK = 0,
  SENS_FAULT_BIAS = 1,
  SENS_FAULT_NOISE = 2,
  SENS_FAULT_STUCK = 3,
  SENS_FAULT_DROPOUT = 4
} sens_fault_mode;

/* Names as the scenario writes them ("gnss", "gyro", "star_tracker",
 * "vision", "magnetometer", "encoders", "latches"; "ok", "bias", "noise",
 * "stuck", "dropout"); NULL / negative (SENS_EINVAL) when unknown. */
const char *sens_sensor_name(int sensor);
int sens_sensor_from_name(const char *name);
const char *sens_fault_name(int mode);
int sens_fault_from_name(const char *name);

#define SENS_MAX_EHS 4      /* ports 0..3 */
#define SENS_VISION_MAX 16  /* capacity of a vision sample */

/* ---- parameters: scenario keys, defaults from sens_default_params ---------
 * A period is in [0, 1e6] s (0: every step), a sigma finite and >= 0, an
 * `enabled` 0 or 1. */
typedef struct sens_gnss_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 1.0 (1 Hz) */
  double sigma_r_m;     /* [m] 0.5 per LVLH axis (paper ref. Giralo & D'Amico 2019:
                           relative GNSS in LEO reaches 0.5 m) */
  double sigma_v_mps;   /* [m/s] 0.05 per LVLH axis (our choice: position-grade receiver) */
} sens_gnss_params;

typedef struct sens_gyro_params {
  int enabled;             /* 1 */
  double period_s;         /* [s] 0: every control tick */
  double sigma_radps;      /* [rad/s] 1e-4 per axis per sample (angle random walk
                              3.2e-5 rad/sqrt(s) = 0.11 deg/sqrt(h) sampled at 10 Hz; MEMS) */
  double bias0_sigma_radps; /* [rad/s] 1e-4 per axis (~20 deg/h turn-on bias) */
  double bias_rw_radps_rts; /* [rad/s/sqrt(s)] 1e-6 bias random walk density (bias grows by
                               6e-5 rad/s rms in an hour) */
} sens_gyro_params;

typedef struct sens_star_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 0.2 (5 Hz) */
  double sigma_rad;     /* [rad] 5e-5 per body axis (~10 arcsec, CubeSat star tracker) */
} sens_star_params;

typedef struct sens_vision_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 0.1 (10 Hz, the default control rate) */
  double range_max_m;   /* [m] 15, > 0 */
  double fov_deg;       /* [deg] 60, full cone angle, in (0, 180) */
  double cam_x_m;       /* [m] 0.12315 >= 0: camera offset along +-x_B, the face centre
                           (bus 246.3 mm across, Table I) */
  double sigma_ref_m;   /* [m] 0.01 >= 0: sigma at r_ref_m (paper ref. Pirat et al. 2018:
                           ~1 cm) */
  double r_ref_m;       /* [m] 5, > 0 */
  double sigma_exp;     /* 2, in [0, 10]: sigma = sigma_ref (r / r_ref)^sigma_exp */
  int max_targets;      /* 16, in [0, SENS_VISION_MAX] */
} sens_vision_params;

typedef struct sens_mag_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 0.1 (10 Hz) */
  double sigma_T;       /* [T] 1e-7 per axis (100 nT, CubeSat MEMS magnetometer) */
  double earth_L_T[3];  /* [T] (0, 0, 3e-5): 30 uT along +z_LVLH (orbit normal), the
                           horizontal field at the magnetic equator seen from a prograde
                           equatorial orbit; constant, finite */
  double pos_B_m[3];    /* [m] (0, 0, 0): where the caller evaluates magnets_L_T; not
                           used by this module; finite */
} sens_mag_params;

typedef struct sens_enc_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 0: every control tick */
  double res_q3_rad;    /* [rad] 2 pi / 2^14 = 3.835e-4 (14-bit absolute encoder); > 0 */
  double res_q2_rad;    /* [rad] 2 pi / 2^14; > 0 */
  double res_x_m;       /* [m] 1e-3: extension; a 1 um bar encoder near the folded end,
                           where |dx/dy| ~ 10^3 (ehs_geom.h); > 0 */
} sens_enc_params;

typedef struct sens_latch_params {
  int enabled;          /* 1 */
  double period_s;      /* [s] 0: every control tick */
} sens_latch_params;

typedef struct sens_params {
  sens_gnss_params gnss;
  sens_gyro_params gyro;
  sens_star_params star;
  sens_vision_params vision;
  sens_mag_params mag;
  sens_enc_params enc;
  sens_latch_params latch;
} sens_params;

void sens_default_params(sens_params *p);
/* 0, or SENS_EPARAM with *bad_field (if bad_field is not NULL) set to the
 * static name of the first bad field, as "gyro.bias_rw_radps_rts" or
 * "mag.earth_L_T" (the scenario key path); SENS_EINVAL for p == NULL. */
int sens_validate_params(const sens_params *p, const char **bad_field);

/* Scenario key `sensors: {SENSOR: {FIELD: number, ...}, ...}`: set the
 * field `SENSOR.FIELD` of p (the names of the structs above: gnss,
 * gyro, star_tracker, vision, magnetometer, encoders, latches, and their
 * scalar fields, e.g. "gnss.sigma_r_m", "vision.range_max_m",
 * "gyro.enabled" 0 or 1).  SENS_EPARAM for an unknown name or a value not
 * representable (an int field given 1.5); ranges are sens_validate_params'. */
int sens_param_set(sens_params *p, const char *name, double value);
/* The i-th name sens_param_set knows, NULL past the last (error messages). */
const char *sens_param_name(size_t i);

/* ---- truth in --------------------------------------------------------------- */
typedef enum sens_target_kind {
  SENS_TARGET_BUS = 0,  /* a cubesat's bus (its LED pattern) */
  SENS_TARGET_TIP = 1   /* an EHS end effector */
} sens_target_kind;

/* The cameras (sens_vision_meas.cam).  The face cameras acquire far out;
 * an end-effector camera sits at its tip's contact point (the TIP target's
 * point) and looks along the boom (from the box centre to the tip; folded,
 * the face normal), so a boom deployed toward its meeting point has the
 * partner's end effector and bus on its axis.  Same cone, range and noise
 * as the face cameras. */
typedef enum sens_cam {
  SENS_CAM_PLUS_X = 0,  /* at the +x_B face centre, looking along +x_B */
  SENS_CAM_MINUS_X = 1, /* at the -x_B face centre, looking along -x_B */
  SENS_CAM_EHS0 = 2,    /* on port 0's end effector (port p: SENS_CAM_EHS0 + p) */
  SENS_CAM_EHS1 = 3,
  SENS_CAM_EHS2 = 4,
  SENS_CAM_EHS3 = 5,
  SENS_N_CAMS = 6
} sens_cam;

typedef struct sens_target {
  int32_t owner;        /* agent id of the cubesat carrying it */
  int32_t kind;         /* sens_target_kind */
  int32_t port;         /* EHS port 0..3 for a tip; ignored for a bus (reported -1) */
  double p_L[3];        /* [m] its position, LVLH */
} sens_target;

typedef struct sens_truth {
  double r_L[3];        /* [m] own bus origin, LVLH */
  double v_L[3];        /* [m/s] its velocity relative to LVLH, LVLH axes */
  double q_LB[4];       /* LVLH<-B, unit within 1e-6 (normalised before use) */
  double w_B[3];        /* [rad/s] body rate w.r.t. inertial, body axes */
  double magnets_L_T[3]; /* [T] field of all magnets at the magnetometer, LVLH axes */
  int n_ehs;            /* EHS ports present, 0..4 (ports 0..n_ehs-1) */
  double ehs_q3_rad[SENS_MAX_EHS]; /* [rad] J3 */
  double ehs_q2_rad[SENS_MAX_EHS]; /* [rad] J2 */
  double ehs_x_m[SENS_MAX_EHS];    /* [m] extension (paper eq. 1) */
  int latched[SENS_MAX_EHS];       /* 0 or 1 */
  double cam_ehs_L[SENS_MAX_EHS][3];     /* [m] end-effector camera of port p < n_ehs:
                                            its position, LVLH (the tip's contact point) */
  double cam_ehs_dir_L[SENS_MAX_EHS][3]; /* its look direction, LVLH, unit within 1e-6
                                            (normalised before use) */
  const sens_target *targets;      /* every candidate target (own ones are skipped) */
  int n_targets;                   /* >= 0; targets may be NULL when 0 */
} sens_truth;

/* ---- measurements out: each with valid and its own time stamp ------------- */
typedef struct sens_gnss_out {
  int valid;
  int64_t t_ns;         /* [ns] when measured */
  double r_L[3];        /* [m] */
  double v_L[3];        /* [m/s] */
} sens_gnss_out;

typedef struct sens_gyro_out {
  int valid;
  int64_t t_ns;
  double w_B[3];        /* [rad/s] */
} sens_gyro_out;

typedef struct sens_star_out {
  int valid;
  int64_t t_ns;
  double q_LB[4];       /* unit, same hemisphere as the truth */
} sens_star_out;

typedef struct sens_vision_meas {
  int32_t owner;        /* target's agent id */
  int32_t kind;         /* sens_target_kind */
  int32_t port;         /* tip port, -1 for a bus */
  int32_t cam;          /* sens_cam */
  double p_B[3];        /* [m] camera -> target, body axes (add the camera's position
                           from the bus origin, body axes: (+-cam_x_m, 0, 0) for a face
                           camera, the tip's contact point for an end-effector camera) */
  double sigma_m;       /* [m] nominal 1-sigma per axis of p_B */
} sens_vision_meas;

typedef struct sens_vision_out {
  int valid;            /* 1: the cameras sampled (n may be 0) */
  int64_t t_ns;
  int n;                /* measurements in m[], nearest first */
  int n_dropped;        /* visible beyond max_targets, not reported */
  sens_vision_meas m[SENS_VISION_MAX];
} sens_vision_out;

typedef struct sens_mag_out {
  int valid;
  int64_t t_ns;
  double b_B_T[3];      /* [T] body axes */
} sens_mag_out;

typedef struct sens_enc_out {
  int valid;
  int64_t t_ns;
  int n_ehs;            /* ports reported (0..n_ehs-1); the rest are 0 */
  int port_valid[SENS_MAX_EHS]; /* 1: port p's values below (fresh or, stuck, old); 0 for a
                                   port dropped out (its values 0) or not reported */
  double q3_rad[SENS_MAX_EHS];
  double q2_rad[SENS_MAX_EHS];
  double x_m[SENS_MAX_EHS];
} sens_enc_out;

typedef struct sens_latch_out {
  int valid;
  int64_t t_ns;
  int n_ehs;
  int port_valid[SENS_MAX_EHS]; /* as sens_enc_out's */
  int latched[SENS_MAX_EHS];
} sens_latch_out;

typedef struct sens_out {
  int64_t t_ns;         /* [ns] the step's time */
  sens_gnss_out gnss;
  sens_gyro_out gyro;
  sens_star_out star;
  sens_vision_out vision;
  sens_mag_out mag;
  sens_enc_out enc;
  sens_latch_out latch;
} sens_out;

/* ---- state: caller-allocated, treat as opaque ------------------------------ */
typedef struct sens_state {
  uint64_t seed;
  int32_t agent_id;
  int have_step;                    /* 0 until the first successful step */
  int64_t last_t_ns;                /* [ns] time of the last successful step */
  sens_rng rng[SENS_COUNT];
  int64_t last_k[SENS_COUNT];       /* period index of the last sample, -1 none */
  int32_t fault[SENS_COUNT];        /* sens_fault_mode of the whole sensor */
  double fault_value[SENS_COUNT][3]; /* its bias vector, or [0] the noise factor */
  /* per-port faults of the encoders and the latch switches (port p) */
  int32_t port_fault[2][SENS_MAX_EHS];   /* [0] encoders, [1] latches: sens_fault_mode */
  double port_value[2][SENS_MAX_EHS][3]; /* encoders: bias (J1 x [m], J2 [rad], J3 [rad]),
                                            or [0] the noise in counts rms */
  int have_port_emitted[2][SENS_MAX_EHS]; /* 1 once port p emitted a fresh value */
  double enc_port_last[SENS_MAX_EHS][3];  /* its last fresh q3, q2, x (port STUCK) */
  int latch_port_last[SENS_MAX_EHS];      /* its last fresh switch (port STUCK) */
  double gyro_bias_B[3];            /* [rad/s] current bias */
  int64_t gyro_bias_t_ns;           /* [ns] time of the bias (the last gyro sample) */
  int gyro_bias_started;
  int have_emitted[SENS_COUNT];     /* 1 once the sensor emitted a valid output */
  sens_out emitted;                 /* last valid output per sensor (for STUCK) */
} sens_state;

/* Validate p, seed every stream from (seed, agent_id, stream) and draw the
 * gyro's initial bias; no faults.  SENS_EINVAL, SENS_EPARAM, SENS_EID. */
int sens_init(sens_state *s, const sens_params *p, uint64_t seed, int32_t agent_id);
/* Back to the state sens_init left (same seed and id; faults cleared). */
int sens_reset(sens_state *s, const sens_params *p);
/* Measure `in` at sim time t_ns.  Returns 0, or a negative sens_err with
 * every out->*.valid = 0 and the state unchanged: SENS_EINVAL, SENS_EPARAM,
 * SENS_ETIME (t_ns < 0 or <= the previous step's), SENS_ENONFINITE,
 * SENS_ETRUTH.  No allocation. */
int sens_step(sens_state *s, const sens_params *p, const sens_truth *in, sens_out *out,
              int64_t t_ns);
/* Set the fault of one sensor, or of one port of the encoders or latch
 * switches, from the next step on (mode SENS_FAULT_OK clears it;
 * docs/physics.md, "Sensors", has each mode per sensor).  port -1: the
 * whole sensor (any sensor); 0..SENS_MAX_EHS-1: that port only (ENC and
 * LATCH only).  BIAS adds the vector value[0..2] in the sensor's own unit
 * and components: GNSS position per LVLH axis, gyro per body axis, star
 * tracker a rotation vector in body axes, vision per body axis of every
 * camera-to-target vector, magnetometer per body axis, encoders (J1
 * extension [m], J2 [rad], J3 [rad]) of every port or of the one port.
 * NOISE multiplies the white-noise sigma by value[0] >= 0 (encoders:
 * value[0] counts rms of white noise), STUCK repeats the last emitted
 * output (whole sensor: with its old t_ns; one port: that port's old
 * values in a fresh sample), DROPOUT gives valid = 0 (one port:
 * port_valid[p] = 0).  A port fault and a whole-sensor fault may be in
 * force together: the port's bias or noise is folded in first, then the
 * sensor's.  value may be NULL for OK, STUCK, DROPOUT.  The streams and the
 * gyro bias walk go on underneath, so a cleared fault leaves the outputs of
 * a fault-free twin.  SENS_EINVAL (sensor, port or mode out of range, value
 * NULL for BIAS or NOISE), SENS_ENONFINITE (value), SENS_EFAULT (LATCH bias
 * or noise, a noise factor < 0). */
int sens_set_fault_vec(sens_state *s, int sensor, int port, int mode, const double value[3]);
/* The whole sensor's fault with one number: a BIAS of value on every
 * component (value, value, value), NOISE factor value; as
 * sens_set_fault_vec(s, sensor, -1, mode, (value, value, value)). */
int sens_set_fault(sens_state *s, int sensor, int mode, double value);
void sens_fini(sens_state *s);
/* Append the state that decides the future outputs to a 64-bit FNV-1a hash
 * (the world's state_digest, docs/physics.md "Determinism"): every
 * stream's state, the sample clocks, the gyro bias and its clock, and the
 * faults in force (only those: without faults the hash is the same
 * whatever faults the build knows). */
uint64_t sens_digest(const sens_state *s, uint64_t h);

#ifdef __cplusplus
}
#endif
#endif
