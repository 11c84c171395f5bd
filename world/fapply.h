/* fapply.h — switches one physical fault of the schedule on or off in the
 * world's models (docs/architecture.md, "Faults in the tick protocol";
 * docs/physics.md has each fault's model): a sensor's (sensors.h, through
 * the sampling), a thruster's, wheel's or EHS drive's (act.h, ehs_act.h,
 * through the plant), an end effector's magnet (effect.h) or a release
 * (effect.h).  The schedule (which fault, which tick, on or off) is the
 * caller's; this module only maps a scn_fault onto the model that owns the
 * state.  No DDS, no allocation.
 */
#ifndef SD_FAPPLY_H
#define SD_FAPPLY_H

#include <stddef.h>
#include <stdint.h>

#include "effect.h"
#include "phys.h"
#include "plant.h"
#include "sample.h"
#include "scenario.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FAPPLY_ERRNO_MAP(X)                                                       \
  X(FAPPLY_EINVAL, -1, "invalid argument")                                        \
  X(FAPPLY_EKIND, -2, "not a physical fault (kill, hang, drop, delay)")           \
  X(FAPPLY_ETARGET, -3, "fault target out of range (agent, sensor, port, axis)")  \
  X(FAPPLY_EMODEL, -4, "the model refused the fault (mode or value)")

typedef enum fapply_err {
#define FAPPLY_ENUM_(name, val, str) name = (val),
  FAPPLY_ERRNO_MAP(FAPPLY_ENUM_)
#undef FAPPLY_ENUM_
} fapply_err;

const char *fapply_strerror(int err);

/* The world's models a fault may change (the world's own, all in the same
 * roster order). */
typedef struct fapply_world {
  plant *plant;                   /* thrusters, wheels, EHS drives */
  eff *effect;                    /* magnets, latches */
  const eff_params *effect_params;
  sample *sample;                 /* the sensors */
  phys_world *phys;               /* a release opens its latch here */
  const wev_sink *events;         /* a release's `unlatch` event */
} fapply_world;

/* Switch fault f on (on = 1) or off (on = 0) for roster index `agent` at
 * sim time t_ns (the tick it applies from; a release's inhibit counts from
 * it).  Kinds and what they set:
 *   SCN_FAULT_SENSOR   sens_set_fault_vec(sensor, port for encoders and
 *                      latches else the whole sensor, mode, value): a bias
 *                      of n_value 3 is the vector, of n_value 1 that number
 *                      on every component; noise value[0]; off: ok.
 *   SCN_FAULT_ACTUATOR thruster, wheel: act_set_fault(axis); ehs_j1..j3:
 *                      ehs_act_set_fault on `port`; dead, or stuck at
 *                      value[0] (N, N m); off: ok.
 *   SCN_FAULT_MAGNET   eff_set_magnet_fault(port): dead, weak value[0],
 *                      stuck_on; off: ok.
 *   SCN_FAULT_RELEASE  on: eff_release(port, inhibit_s); off: nothing (the
 *                      inhibit runs on its own clock).
 * Returns 0, or a negative fapply_err with one line in why[why_len]
 * (naming the fault's key: "faults: port 3: agent 2 has EHS ports 0..2"),
 * the models unchanged. */
int fapply_set(const fapply_world *w, size_t agent, const scn_fault *f, int on, int64_t t_ns,
               char *why, size_t why_len);

#ifdef __cplusplus
}
#endif
#endif
