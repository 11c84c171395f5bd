/* effect.h — the end effectors in the world: the coils and magnets, and
 * the capture, latch, breakaway, release and collision decisions
 * (docs/physics.md, "Magnets and coils" and "Capture, latches, breakaway
 * and collisions").
 *
 * Before each physics step eff_magnets steps every coil to the step's end
 * and puts the magnets' forces and torques on the tips (magnet.h); after
 * it eff_after_step reads the latches' loads, breaks away or releases
 * latches (dock.h), latches tips that capture, and counts the contacts
 * between cubesats that are not captures as collisions, each once when
 * the two parts start touching.  Every decision is an event (wev.h).  The
 * physics is the Bullet adapter (phys.h); no DDS, no allocation but in
 * eff_init.
 */
#ifndef SD_EFFECT_H
#define SD_EFFECT_H

#include <stddef.h>
#include <stdint.h>

#include "dock.h"
#include "magnet.h"
#include "phys.h"
#include "vehicle.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EFF_ERRNO_MAP(X)                                             \
  X(EFF_EINVAL, -1, "invalid argument")                              \
  X(EFF_ENOMEM, -2, "out of memory")                                 \
  X(EFF_ECOIL, -3, "coil step failed")                               \
  X(EFF_EMAGNET, -4, "magnet model failed")                          \
  X(EFF_EPHYS, -5, "physics refused a tip wrench or a latch")

typedef enum eff_err {
#define EFF_ENUM_(name, val, str) name = (val),
  EFF_ERRNO_MAP(EFF_ENUM_)
#undef EFF_ENUM_
} eff_err;

const char *eff_strerror(int err);

/* The magnets sit behind the end effector's contact face: half a magnet
 * length (magnet.h's 10 mm NdFeB cylinder) plus a 1 mm face, so two
 * touching faces put the magnet centres 12 mm apart (the dipole model is
 * capped there anyway, magnet.h r_cap 25 mm). */
#define EFF_MAG_DEPTH_M 0.006

typedef struct eff_agent_params {
  int32_t id;
  int n_ehs;                /* ports 0 .. n_ehs-1; body i of the physics */
} eff_agent_params;

typedef struct eff_params {
  size_t n;                 /* cubesats = physics bodies, in order */
  const eff_agent_params *agent; /* [n] */
  mag_params mp;            /* the magnets' pair model */
  mag_coil_params cp;       /* every port's coil */
  dock_params dp;           /* capture and latch tolerances */
  double physics_hz;        /* [Hz] steps per second */
} eff_params;

/* A magnet fault of one end effector (eff_set_magnet_fault). */
typedef enum eff_mag_fault {
  EFF_MAG_OK = 0,
  EFF_MAG_DEAD = 1,     /* no moment at all: neither its permanent magnet nor its coil */
  EFF_MAG_WEAK = 2,     /* its whole moment scaled by the fault's factor in [0, 1] */
  EFF_MAG_STUCK_ON = 3  /* the coil driven to +i_max whatever is requested */
} eff_mag_fault;

/* One port's end effector. */
typedef struct eff_port {
  mag_coil_state coil;
  mag_coil_out coil_out;
  double mag_F_W[3];        /* [N] magnetic force on the tip, last step, world */
  int latch_id;             /* phys latch, -1 none */
  int32_t latch_peer;       /* agent id, 0 none */
  int latch_peer_port;      /* -1 none */
  double latch_load_N;      /* [N] load of the last step */
  double latch_max_N;       /* [N] largest single-step load so far */
  double latch_slip_s;      /* [s] time at the holding limit (dock.h) */
  double latch_impulse_Ns;  /* [N s] sum of |load| dt since eff_tick_reset */
  int32_t mag_fault;        /* eff_mag_fault */
  double mag_scale;         /* the moment's factor under the fault (dead 0, weak its value) */
  int32_t inhibit_peer;     /* agent id this port may not capture with (a release fault), 0 none */
  int inhibit_peer_port;    /* its port, -1 none */
  int64_t inhibit_until_ns; /* [ns] no capture of the two before this time */
} eff_port;

typedef struct eff_agent {
  int32_t id;
  int n_ehs;
  eff_port port[VEH_MAX_EHS_PORTS];
  unsigned latched;         /* bit k: port k latched */
  int32_t collisions;       /* contacts with other cubesats that were not captures */
} eff_agent;

typedef struct eff {
  size_t n;
  eff_agent *agent;         /* [n] */
  /* every port of every cubesat as a magnet, agent order then port */
  int n_tips;
  mag_tip *tips;
  size_t *tip_agent;
  int *tip_port;
  mag_wrench *tip_wr;
  mag_grid grid;            /* pairs within the cutoff, of the last eff_magnets */
  void *grid_mem;
  /* contact keys of the last step (a collision event once) */
  uint64_t *touching, *touching_next;
  size_t n_touching, n_touching_next, max_touching;
  int64_t t_ns;             /* [ns] end of the step of the last eff_magnets */
  char why[160];            /* after an error: what failed, one line */
} eff;

/* Coils at rest (current 0, clock 0), no latch, no contact.  0, EFF_EINVAL,
 * EFF_ENOMEM or EFF_EMAGNET (the magnets' parameters). */
int eff_init(eff *s, const eff_params *p);
void eff_fini(eff *s);

/* Before a physics step ending at t_end_ns: each coil over the step to its
 * request coil_A[i][k] (agent i, port k; saturated by the roster), then the
 * magnets' wrenches on the tips (held over the step, like every load).  0,
 * EFF_ECOIL, EFF_EMAGNET or EFF_EPHYS, with s->why. */
int eff_magnets(eff *s, const eff_params *p, phys_world *phys,
                const double (*coil_A)[VEH_MAX_EHS_PORTS], int64_t t_end_ns);
/* After a physics step: latches that broke away or were released, new
 * captures (and their latches), and contacts that are collisions, each an
 * event.  0 or EFF_EPHYS with s->why. */
int eff_after_step(eff *s, const eff_params *p, phys_world *phys, const wev_sink *out);
/* The magnet fault of agent i's port k from the next step on (EFF_MAG_OK
 * clears it).  DEAD: the tip's moment is 0, so it neither pulls nor is
 * pulled (the pair model is linear in each moment), its field is 0 at
 * every magnetometer, and a latch it holds is released as by a cancelled
 * magnet (dock.h); WEAK: the moment (permanent magnet and coil) times
 * factor in [0, 1]; STUCK_ON: the coil's request is +i_max whatever is
 * commanded (the coil still follows its circuit).  0, or EFF_EINVAL for an
 * agent, port, mode or factor out of range. */
int eff_set_magnet_fault(eff *s, const eff_params *p, size_t i, int k, int mode, double factor);
/* A release fault on agent i's port k at t_ns: its latch, if it holds one,
 * opens now (phys_unlatch, an `unlatch` event saying so) and the two ports
 * may not capture each other before t_ns + inhibit_s (then they may, as
 * any two).  *opened (may be NULL) is 1 when there was a latch.  0,
 * EFF_EINVAL or EFF_EPHYS. */
int eff_release(eff *s, phys_world *phys, size_t i, int k, int64_t t_ns, double inhibit_s,
                const wev_sink *out, int *opened);

/* The tick's latch impulses back to zero (after its telemetry). */
void eff_tick_reset(eff *s);

/* Append the end effectors' state that decides the future to a 64-bit
 * FNV-1a hash (the state_digest, docs/physics.md "Determinism"): per port
 * its coil (current, clock), latch (peer, peer port, slip timer), and its
 * magnet fault and capture inhibit while in force; per agent its latched
 * mask and collision count, agent order; then the parts touching (a
 * collision is counted when a pair starts to touch). */
uint64_t eff_digest(const eff *s, uint64_t h);

/* Tip k of the magnet table as the physics has it now; with_v 0 leaves
 * its velocity v_W zero (only a capture check reads it, and it costs every
 * link's velocity). */
void eff_tip_now(const eff *s, const eff_params *p, const phys_world *phys, int k, dock_tip *d,
                 int with_v);
/* Index of (agent i, port k) in the magnet table, -1 none. */
int eff_tip_index(const eff *s, size_t i, int k);

#ifdef __cplusplus
}
#endif
#endif
