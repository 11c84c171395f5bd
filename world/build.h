/* build.h — the world from the scenario: the physics bodies, and every
 * world module's parameters (docs/physics.md, "The vehicle" and "The boom
 * in the world").
 *
 * Each agent is a bus body (veh_mass_properties of the bus alone) with its
 * EHS ports as links of its multibody (ehs_geom.h: box centres, mount
 * axes, eq. 1's stroke, joint limits), folded, at its scenario pose and
 * velocity (LVLH at t = 0, the simulation frame's origin on the chief).
 * Its thrusters act through the COM of bus and folded EHS (the design
 * point).  The models' defaults come from their headers, with the
 * scenario's sensor keys applied.  The parameters of the roster, the
 * plant, the end effectors and the sampling are filled here from the
 * scenario; the world's main sets the roster's `realtime` from its command
 * line.  No DDS.
 */
#ifndef SD_WBUILD_H
#define SD_WBUILD_H

#include <stddef.h>

#include "dock.h"
#include "effect.h"
#include "ehs_act.h"
#include "ehs_geom.h"
#include "magnet.h"
#include "orbit.h"
#include "phys.h"
#include "plant.h"
#include "roster.h"
#include "sample.h"
#include "scenario.h"
#include "sensors.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WBUILD_ERRNO_MAP(X)                        \
  X(WBUILD_EINVAL, -1, "invalid argument")         \
  X(WBUILD_ENOMEM, -2, "out of memory")            \
  X(WBUILD_EORBIT, -3, "orbit parameters refused") \
  X(WBUILD_EPHYS, -4, "physics refused a body")

typedef enum wbuild_err {
#define WBUILD_ENUM_(name, val, str) name = (val),
  WBUILD_ERRNO_MAP(WBUILD_ENUM_)
#undef WBUILD_ENUM_
} wbuild_err;

const char *wbuild_strerror(int err);

/* The built world. */
typedef struct wbuild {
  phys_world *phys;         /* one body per agent, in scenario order */
  size_t n;                 /* bodies built (all agents once wbuild_init succeeded) */
  ehs_geom geom;            /* the EHS of the scenario's vehicle */
  roster_params roster;
  plant_params plant;
  eff_params effect;
  sample_params sample;
  /* the per-agent arrays the parameters point to, [n_agents] each */
  roster_agent_params *roster_agent;
  plant_agent_params *plant_agent;
  eff_agent_params *effect_agent;
  sample_agent_params *sample_agent;
} wbuild;

/* Build everything from s (parsed and checked: scn_parse).  0 or a
 * negative wbuild_err with a one-line reason in why[why_len]; on error the
 * bodies built so far remain (b->n), and wbuild_fini releases them. */
int wbuild_init(wbuild *b, const scn_scenario *s, char *why, size_t why_len);
/* Destroys the physics and frees the arrays (b may be half-built). */
void wbuild_fini(wbuild *b);

/* One EHS port of vehicle v as links (folded), geometry g. */
void wbuild_ehs_spec(const veh_params *v, const ehs_geom *g, int port, phys_ehs_spec *e);
/* Agent i's body (bus alone, its ports as links) and the lever arm of its
 * thrust, from its mass properties (veh_mass_properties). */
void wbuild_body_spec(const scn_scenario *s, const ehs_geom *g, const orbit_params *orbit,
                      size_t i, phys_body_spec *spec, double thrust_arm_B[3]);

#ifdef __cplusplus
}
#endif
#endif
