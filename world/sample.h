/* sample.h — what the world tells: each cubesat's Sensors (its true state
 * with navigation truth, its sensors' measurements, its EHS joints,
 * latches, coils and tip proximity) and its Truth (state, actuators and
 * their accounting, EHS, coils, magnets, latch loads), in LVLH, from the
 * physics, the actuators (plant.h) and the end effectors (effect.h)
 * (docs/physics.md, "Sensors"; docs/outputs.md, "Telemetry").
 *
 * The sensors measure once per tick (sensors.h, seeded by the scenario's
 * seed and the agent id); the cameras see every bus and end effector.
 * Plain structs out: the world's codec (wcodec.h) makes the samples.  No
 * DDS, no allocation but in sample_init.
 */
#ifndef SD_SAMPLE_H
#define SD_SAMPLE_H

#include <stddef.h>
#include <stdint.h>

#include "effect.h"
#include "ehs_geom.h"
#include "magnet.h"
#include "orbit.h"
#include "phys.h"
#include "plant.h"
#include "sensors.h"
#include "vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SAMPLE_ERRNO_MAP(X)                        \
  X(SAMPLE_EINVAL, -1, "invalid argument")         \
  X(SAMPLE_ENOMEM, -2, "out of memory")            \
  X(SAMPLE_ESENSORS, -3, "sensor model failed")

typedef enum sample_err {
#define SAMPLE_ENUM_(name, val, str) name = (val),
  SAMPLE_ERRNO_MAP(SAMPLE_ENUM_)
#undef SAMPLE_ENUM_
} sample_err;

const char *sample_strerror(int err);

/* [m] a foreign tip nearer than this to an own tip is reported (the
 * magnets' neighbour pairs reach 1.25 m). */
#define SAMPLE_PROXIMITY_M 0.5

typedef struct sample_agent_params {
  int32_t id;
  int n_ehs;
} sample_agent_params;

typedef struct sample_params {
  size_t n;                 /* cubesats = physics bodies, in order */
  const sample_agent_params *agent; /* [n] */
  sens_params sp;           /* the sensor models */
  uint64_t seed;            /* the scenario's seed */
  orbit_params orbit;       /* the simulation frame's orbit, for LVLH */
  ehs_geom geom;            /* eq. 1, for the bar's y */
  mag_params mp;            /* the magnets' field at the magnetometer */
  int nav_truth;            /* 1: the Sensors carry the true state */
  double control_hz;        /* [Hz] ticks per second */
} sample_params;

typedef struct sample {
  size_t n;
  sens_state *sens;         /* [n] each cubesat's sensors */
  sens_target *targets;     /* every bus and tip, LVLH, for the cameras */
  int n_targets;
  int64_t sens_tick;        /* tick of the last measurement, -1 none */
  char why[160];            /* after an error: what failed, one line */
} sample;

/* Every cubesat's sensors seeded.  0, SAMPLE_EINVAL, SAMPLE_ENOMEM or
 * SAMPLE_ESENSORS (s->why names the agent). */
int sample_init(sample *s, const sample_params *p);
void sample_fini(sample *s);

typedef struct sample_in {
  const phys_world *phys;
  eff *effect;              /* its magnets' grid is the field's workspace */
  const plant *plant;
  int64_t tick;             /* the tick sampled (the sensors measure once per tick) */
  int64_t t_ns;             /* [ns] its sim time */
} sample_in;

/* One cubesat's Sensors. */
typedef struct sample_sens_out {
  int truth_valid;          /* 1: the four below are the truth, else 0 */
  double r_L[3], v_L[3], q_LB[4], w_B[3];
  double ehs_q3_rad[VEH_MAX_EHS_PORTS], ehs_q2_rad[VEH_MAX_EHS_PORTS], ehs_y_m[VEH_MAX_EHS_PORTS];
  double ehs_q3d_radps[VEH_MAX_EHS_PORTS], ehs_q2d_radps[VEH_MAX_EHS_PORTS],
      ehs_yd_mps[VEH_MAX_EHS_PORTS];
  double wheel_h_B[3];      /* [N m s] the wheels' momentum (tachometers: read every tick) */
  int measured;             /* 1: the sensors measured; what follows is valid, else 0 */
  sens_out o;
  int latched[VEH_MAX_EHS_PORTS];          /* the latch switches (sensors.h) */
  int32_t latch_peer[VEH_MAX_EHS_PORTS];   /* 0 none */
  int32_t latch_peer_port[VEH_MAX_EHS_PORTS]; /* -1 none */
  double coil_i_A[VEH_MAX_EHS_PORTS];
  double tip_dist_m[VEH_MAX_EHS_PORTS];    /* nearest foreign tip within
                                              SAMPLE_PROXIMITY_M, -1 none */
} sample_sens_out;

/* The tick's Sensors begin: 1 when the sensors measure (the first call for
 * this tick: the cameras' targets are collected), 0 for a repeat (the
 * run_end sample measures nothing). */
int sample_begin(sample *s, const sample_params *p, const sample_in *in);
/* Cubesat i's Sensors; `measure` as sample_begin returned.  0, or
 * SAMPLE_ESENSORS (s->why) with out->measured 0: nothing valid this tick
 * (explicit, never the last value). */
int sample_sensors(sample *s, const sample_params *p, const sample_in *in, size_t i, int measure,
                   sample_sens_out *out);

typedef struct sample_truth_port {
  double q3_rad, q2_rad, x_m, y_m, xd_mps;
  double tip_L[3];          /* [m] contact point, LVLH */
  ehs_act_out drive;        /* over the last physics step */
  ehs_act_state drive_acc;  /* its accounting (maxima, energy) */
  double coil_i_A, coil_energy_J;
  double mag_force_L[3];    /* [N] magnetic force on the tip, LVLH */
  int32_t latch_peer;       /* 0 none */
  int32_t latch_peer_port;  /* -1 none */
  double latch_load_N;      /* [N] the tick's mean load (impulse x control_hz) */
  double latch_max_load_N;  /* [N] largest single step so far */
} sample_truth_port;

/* One cubesat's Truth. */
typedef struct sample_truth_out {
  double r_L[3], v_L[3], q_LB[4], w_B[3];
  double force_B[3], torque_B[3];  /* applied over the last physics step */
  double force_L[3];
  act_state acc;            /* the thrusters' and wheels' accounting */
  int n_ehs;
  sample_truth_port port[VEH_MAX_EHS_PORTS]; /* beyond n_ehs: zero, latch_peer_port -1 */
  int32_t collisions;
} sample_truth_out;

/* Cubesat i's Truth (read the tick's latch impulses; eff_tick_reset after
 * the tick's Truth). */
void sample_truth(const sample *s, const sample_params *p, const sample_in *in, size_t i,
                     sample_truth_out *out);

/* Append every cubesat's sensor state (sens_digest) to a 64-bit FNV-1a
 * hash (the state_digest, docs/physics.md "Determinism"). */
uint64_t sample_digest(const sample *s, uint64_t h);

/* Cubesat i's state in LVLH from the simulation frame (inertial, centred
 * on the chief; LVLH itself with orbit none). */
void sample_lvlh_state(const sample_params *p, const phys_world *phys, size_t i,
                       phys_body_state *st);

#ifdef __cplusplus
}
#endif
#endif
