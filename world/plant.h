/* plant.h — one tick of the world's physics: the thrusters and wheels
 * (act.h), the EHS drives with port freezing (ehs_act.h), the end
 * effectors (effect.h) and the Bullet step (phys.h), physics_hz /
 * control_hz steps of it (docs/physics.md, "The physics step" and "Port
 * freezing").
 *
 * Each step, in agent order: the actuators under the command in force
 * (roster.h) give the bus's force and torque (thrust through the folded
 * vehicle's centre of mass, the design point) and each EHS port's joint
 * efforts; a braked port at rest that is not latched and has no drive
 * fault (ehs_act.h) is frozen (a rigid
 * part of the bus: exact and far cheaper), a port commanded to move is
 * unfrozen first.  Then the magnets, the step, and the effectors'
 * decisions.  Where the wall time went is kept for the world's log.  No
 * DDS, no allocation but in plant_init.
 */
#ifndef SD_PLANT_H
#define SD_PLANT_H

#include <stddef.h>
#include <stdint.h>

#include "act.h"
#include "effect.h"
#include "ehs_act.h"
#include "orbit.h"
#include "phys.h"
#include "roster.h"
#include "vehicle.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PLANT_ERRNO_MAP(X)                          \
  X(PLANT_EINVAL, -1, "invalid argument")           \
  X(PLANT_ENOMEM, -2, "out of memory")              \
  X(PLANT_EPHYS, -3, "physics step failed")         \
  X(PLANT_EEFFECT, -4, "end effectors failed")

typedef enum plant_err {
#define PLANT_ENUM_(name, val, str) name = (val),
  PLANT_ERRNO_MAP(PLANT_ENUM_)
#undef PLANT_ENUM_
} plant_err;

const char *plant_strerror(int err);

/* [rad/s], [m/s]: joint rates below which a braked port is at rest (frozen). */
#define PLANT_FREEZE_RATE 1e-5

typedef struct plant_agent_params {
  act_params ap;            /* thrusters and wheels */
  double thrust_arm_B[3];   /* [m] bus body's COM -> the thrusters' line of action: the
                               COM of bus + folded EHS (the design point) */
  int n_ehs;                /* EHS ports 0 .. n_ehs-1 */
} plant_agent_params;

typedef struct plant_params {
  size_t n;                 /* cubesats = physics bodies, in order */
  const plant_agent_params *agent; /* [n] */
  ehs_act_params ehs_ap;    /* the same drives on every port */
  orbit_params orbit;       /* the simulation frame's orbit (LVLH attitude for the accounting) */
  int steps_per_tick;       /* physics_hz / control_hz */
  double physics_hz;        /* [Hz] */
} plant_params;

typedef struct plant_agent {
  act_state as;
  act_out last_out;                           /* over the last physics step */
  ehs_act_state ehs_as[VEH_MAX_EHS_PORTS];
  ehs_act_out ehs_out[VEH_MAX_EHS_PORTS];     /* over the last physics step */
} plant_agent;

typedef struct plant {
  size_t n;
  plant_agent *agent;       /* [n] */
  double (*coil_A)[VEH_MAX_EHS_PORTS]; /* [n] the coils' requests of the tick */
  /* [s] wall time: all steps, and their actuators and drives, magnets,
   * phys_step and effector decisions */
  double wall_s, wall_act_s, wall_mag_s, wall_phys_s, wall_after_s;
  char why[200];            /* after an error: what failed, one line */
} plant;

/* 0, PLANT_EINVAL or PLANT_ENOMEM. */
int plant_init(plant *s, const plant_params *p);
void plant_fini(plant *s);

typedef struct plant_in {
  phys_world *phys;
  const roster_cmd *cmd;    /* [n] the commands in force (roster.h applied) */
  eff *effect;              /* the end effectors (their state moves with the step) */
  const eff_params *effect_params;
  int64_t t_ns, t_end_ns;   /* [ns] sim time of the tick and of the next: the step's span */
} plant_in;

typedef struct plant_out {
  const wev_sink *events;   /* the effectors' events */
  void (*warn)(const char *line); /* a port that could not freeze (may be NULL) */
} plant_out;

/* Step the tick from in->t_ns to in->t_end_ns.  0, PLANT_EPHYS or PLANT_EEFFECT (s->why says what).
 * A port that cannot freeze stays as it was (exact too, only slower): a
 * warning, not an error. */
int plant_step(plant *s, const plant_params *p, const plant_in *in, const plant_out *out);

/* Append the state that decides the actuators' future to a 64-bit FNV-1a
 * hash (the state_digest, docs/physics.md "Determinism"): every wheel's
 * momentum and every EHS drive's brake (holding, hold point), agent order. */
uint64_t plant_digest(const plant *s, uint64_t h);

#ifdef __cplusplus
}
#endif
#endif
