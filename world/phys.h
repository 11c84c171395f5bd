/* phys.h — C interface to the Bullet (double precision) multibody world.
 *
 * Zero gravity, no damping, no sleeping, one thread: same inputs in the same
 * order give bit-identical results.  Every cubesat is a floating btMultiBody
 * whose base is its bus and whose links are its EHS.  The base is created in
 * its principal axes at the COM; this module converts to and from the bus
 * frame (origin at the bus geometric centre), so callers only ever see
 * bus-frame poses (docs/physics.md, "Frames and conventions", "The boom in
 * the world").
 *
 * Simulation frame: inertial, centred on the swarm (LVLH at t = 0 when there
 * is no orbit).  All functions return 0 or a negative phys_err
 * (PHYS_ERRNO_MAP); C++ exceptions never cross this boundary.  Mechanisms:
 * docs/physics.md, "The physics step", "Momentum projection", "Port
 * freezing", "Capture, latches, breakaway and collisions".
 */
#ifndef SD_PHYS_H
#define SD_PHYS_H

#include <stddef.h>
#include <stdint.h>

#include "orbit.h"

#ifdef __cplusplus
extern "C" {
#endif

/* EINVAL: a bad argument (index, non-finite, non-positive mass, a spec out
 * of range); ESTATE: not in this state (frozen, latched, port already
 * latched). */
#define PHYS_ERRNO_MAP(X)                                                           \
  X(PHYS_OK, 0, "ok")                                                               \
  X(PHYS_EINVAL, -1, "bad argument")                                                \
  X(PHYS_ENOMEM, -2, "out of memory")                                               \
  X(PHYS_EBULLET, -3, "exception inside Bullet")                                    \
  X(PHYS_ESTATE, -4, "not in that state (frozen, latched, or the port is latched)")

typedef enum phys_err {
#define PHYS_ENUM_(name, val, str) name = (val),
  PHYS_ERRNO_MAP(PHYS_ENUM_)
#undef PHYS_ENUM_
} phys_err;

/* Text of a return code; "unknown phys error" for anything else. */
const char *phys_strerror(int r);

typedef struct phys_world phys_world;

#define PHYS_MAX_EHS 4

/* One EHS as links of its cubesat's multibody (ehs_geom.h has the joint
 * conventions): J3 revolute about x_M through the box centre C, J2 revolute
 * about the J3-rotated z_M through C, then the extension along the boom
 * axis d as `segments` scissor segments and the tip, all prismatic and
 * coupled so that, with e = x - x_folded, scissor segment i (1..k) moves
 * (i - 1/2)/k e and the tip e (docs/physics.md, "The boom in the world").
 * At e = 0 every link's centre of mass lies on the boom axis inside the
 * folded box. */
typedef struct phys_ehs_spec {
  double C_B[3];            /* [m] box centre (joint origin) in the bus frame */
  double R_BM[3][3];        /* mount axes in bus axes: columns x_M, y_M, z_M */
  double m_housing, m_head, m_links, m_tip; /* [kg] ehs_geom.h mass split */
  double x_folded, x_max;   /* [m] extension at the stroke ends (eq. 1) */
  double L_E;               /* [m] tip offset, for the segments' span (ehs_geom) */
  int segments;             /* k >= 1 scissor segments (4 is plenty) */
  double q3_min, q3_max;    /* [rad] J3 limits */
  double q2_min, q2_max;    /* [rad] J2 limits */
  double q3, q2, x;         /* initial joint positions [rad, rad, m] */
} phys_ehs_spec;

typedef struct phys_ehs_state {
  double q3, q2, x;         /* [rad], [rad], [m] extension (eq. 1's x) */
  double q3d, q2d, xd;      /* their rates */
  double tip_W[3];          /* [m] end-effector contact point, world */
  double tip_axis_W[3];     /* boom axis at the tip, outward (unit), world */
  double tip_v_W[3];        /* [m/s] velocity of the contact point, world */
} phys_ehs_state;

typedef struct phys_body_spec {
  double mass_kg;
  double com_B[3];        /* [m] COM from the bus frame origin, body axes */
  double I_B[3][3];       /* [kg m^2] about the COM, body axes (symmetric) */
  double half_extents_B[3]; /* [m] bus box half sizes (collider, no contacts yet) */
  double r[3];            /* [m] bus frame origin, world */
  double q[4];            /* bus attitude world<-B (w, x, y, z) */
  double v[3];            /* [m/s] velocity of the bus frame origin, world */
  double w_B[3];          /* [rad/s] angular velocity, body axes */
  int n_ehs;              /* EHS as links (0..4); mass_kg, com_B and I_B then
                             describe the bus alone, without them */
  phys_ehs_spec ehs[PHYS_MAX_EHS];
} phys_body_spec;

typedef struct phys_body_state {
  double r[3], q[4], v[3], w_B[3];   /* as in phys_body_spec, bus frame origin */
  double r_com[3], v_com[3];         /* [m], [m/s] COM, world */
} phys_body_state;

/* solver_iterations: Bullet constraint solver iterations (10 is plenty). */
int phys_create(phys_world **out, double dt_s, int solver_iterations);
void phys_destroy(phys_world *w);
/* Add a body; returns its index (0, 1, ... in call order) or a negative error. */
int phys_add_body(phys_world *w, const phys_body_spec *spec);
size_t phys_body_count(const phys_world *w);
/* Wrench for the next step only, applied at the COM: force world frame [N],
 * torque body axes [N m]; NULL is zero.  Cleared by phys_step. */
int phys_set_wrench(phys_world *w, size_t body, const double force_W_N[3],
                    const double torque_B_Nm[3]);
/* One step of dt_s. */
int phys_step(phys_world *w);
/* Orbit (orbit.h): with model cw the world frame is the non-rotating frame
 * centred on the chief, aligned with LVLH at t = 0, and every step adds the
 * CW field to every body and link at its COM and the gravity-gradient
 * torque of its inertia (docs/physics.md, "Orbit and gravity gradient").
 * Once, before the first step.  Default none (free space).  Time is steps
 * taken x dt_s from 0 (phys_time_s). */
int phys_set_orbit(phys_world *w, const orbit_params *p);
double phys_time_s(const phys_world *w);
/* A wrench on the end effector (the tip link) of EHS k for the next step:
 * force [N] at the tip's contact point and torque [N m], world axes (the
 * magnets).  Adds to what is pending; cleared by phys_step.  Applied to the
 * rigid body at that point while frozen. */
int phys_add_tip_wrench(phys_world *w, size_t body, int k, const double F_W_N[3],
                        const double tau_W_Nm[3]);
/* Momentum projection (default on): after each step every cubesat's (or
 * every latched or touching group's) linear momentum and angular momentum
 * are restored to what the external load implies, through the base twist
 * only (docs/physics.md, "Momentum projection").  Off gives raw Bullet,
 * for the tests that measure its drift. */
int phys_set_conserve_momentum(phys_world *w, int on);
/* Freezing (the braked EHS as rigid parts; docs/physics.md, "Port
 * freezing").  phys_freeze_ports holds every joint of the ports in `mask`
 * (bit k: port k; call when their brakes hold) and steps them as one rigid
 * body with the bus, with the composite mass properties of their present
 * configuration; their links leave the solver.  Momentum-preserving (the
 * frozen joints' rates become 0).  While frozen, a port's
 * phys_set_ehs_effort is accepted and does nothing, a tip wrench goes to
 * the rigid part at the tip, and every getter reads as usual.  Unfreezing
 * returns the links at the same pose and twist, joint rates 0.  A latched
 * port cannot freeze (PHYS_ESTATE); the other ports of a latched cubesat
 * can.  A mask with bits beyond the body's ports is PHYS_EINVAL (on a body
 * without EHS, any mask but 0; mask 0 there is a no-op).  phys_freeze /
 * phys_unfreeze are the mask of every port / none (phys_freeze:
 * PHYS_ESTATE when any port is latched). */
int phys_freeze_ports(phys_world *w, size_t body, unsigned mask);
int phys_frozen_ports(const phys_world *w, size_t body, unsigned *mask);
int phys_freeze(phys_world *w, size_t body);
int phys_unfreeze(phys_world *w, size_t body);
/* Latches (docs/physics.md, "Capture, latches, breakaway and collisions"):
 * a rigid joint between the end effectors of EHS ka of body a and kb of
 * body b at their present relative pose (a btMultiBodyFixedConstraint
 * between the two tip links, no snap), carrying
 * at most F_hold_N (Bullet clamps the constraint impulse: beyond it the
 * latch slips; read phys_latch_load and unlatch for a breakaway).  The two
 * end effectors stop colliding with each other.  Both ports must be
 * unfrozen (PHYS_ESTATE; the other ports may be frozen, and may freeze
 * and unfreeze while it holds), a port holds one latch.  Returns the latch
 * id (>= 0).  Latched and touching cubesats are momentum-projected as one
 * group. */
int phys_latch(phys_world *w, size_t a, int ka, size_t b, int kb, double F_hold_N);
int phys_unlatch(phys_world *w, int latch);
/* Force [N] and moment [N m] the latch carried in the last step. */
int phys_latch_load(const phys_world *w, int latch, double *force_N, double *moment_Nm);

/* Contacts on or off (default off: bodies pass through each other); before
 * the first phys_add_body, else PHYS_ESTATE. */
int phys_set_contacts(phys_world *w, int on);
/* Contacts between different cubesats found in the last step (bus boxes,
 * EHS boxes, boom links and end effectors all collide; a cubesat's own
 * parts never), one per touching pair of parts, deepest point, sorted. */
typedef struct phys_contact {
  size_t body_a, body_b;   /* body_a < body_b */
  int port_a, port_b;      /* EHS port of the part, -1 the bus */
  int tip_a, tip_b;        /* 1: the part is that port's end effector */
  double p_W[3];           /* [m] contact point, world */
  double depth_m;          /* [m] penetration (>= 0) */
  double impulse_Ns;       /* [N s] normal impulse of the step */
} phys_contact;
/* The array stays valid until the next phys_step. */
int phys_contacts(const phys_world *w, const phys_contact **out, size_t *n);

/* 1 frozen (every port: phys_freeze), 0 not, negative on a bad index. */
int phys_is_frozen(const phys_world *w, size_t body);
int phys_get_state(const phys_world *w, size_t body, phys_body_state *out);
/* Joint efforts on EHS `k` of `body` for the next step only: torques about
 * the J3 and J2 axes [N m] and the force along the extension [N] (the
 * caller maps the bar force by virtual work).  Internal: applied equal and
 * opposite to the links and their parents.  Cleared by phys_step. */
int phys_set_ehs_effort(phys_world *w, size_t body, int k, double tau3_Nm, double tau2_Nm,
                        double f_x_N);
int phys_get_ehs_state(const phys_world *w, size_t body, int k, phys_ehs_state *out);
/* The same without the tip's velocity (tip_v_W reads 0): the joints and the
 * tip's pose, without computing every link's velocity -- what the drives,
 * the magnets and the telemetry need, at about half the cost.  Both read a
 * cache kept until the state next changes (a step, freezing), so repeated
 * reads cost a copy. */
int phys_get_ehs_pose(const phys_world *w, size_t body, int k, phys_ehs_state *out);
/* Total linear momentum [kg m/s] (world) and angular momentum about the
 * system centre of mass [kg m^2/s] (world) of one cubesat with its links. */
int phys_get_momentum(const phys_world *w, size_t body, double p_W_Ns[3], double L_W_Nms[3]);
/* Centre of mass [m] of one cubesat with its links (system COM), world. */
int phys_get_com(const phys_world *w, size_t body, double c_W_m[3]);
/* Mass properties as given at creation. */
int phys_get_mass(const phys_world *w, size_t body, double *mass_kg, double I_B[3][3]);
/* Append the raw bits of every body's base pose and velocity, every joint
 * position and velocity and its frozen-port mask, in body order, then of
 * every latch in force (bodies, ports, holding force, relative pose), to a
 * 64-bit FNV-1a hash (the first part of the state_digest: docs/physics.md,
 * "Determinism"). */
uint64_t phys_digest(const phys_world *w, uint64_t h);

#ifdef __cplusplus
}
#endif
#endif
