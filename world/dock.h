/* dock.h — when two end effectors capture, when a latch breaks away or is
 * released, and which contacts are collisions (docs/physics.md, "Capture,
 * latches, breakaway and collisions").  Pure decisions on plain tip states: the world gathers the
 * states from the physics and the magnets, asks here, and makes or removes
 * the latch (phys_latch / phys_unlatch).  No Bullet, no DDS.
 *
 * Capture: two tips of different cubesats whose magnets attract (both above
 * twice the release threshold), whose
 * contact points are within capture_dist_m, whose boom axes face each
 * other within capture_angle_rad and whose contact points move relative to
 * each other slower than capture_speed_mps.  The latch then holds up to
 * hold_N; a latch carrying hold_N (it slips: Bullet clamps the impulse)
 * for slip_s breaks away; a latch one of whose magnets is cancelled (|m| below
 * release_frac of the permanent moment: the electromagnet reversed, the
 * paper's undocking) is released.  Every contact between two cubesats that
 * is not between the two tips of a latch, of a capture in progress
 * (magnets attracting, within capture_zone_m) or of a release in progress
 * (one magnet cancelled, within capture_zone_m) is a collision.
 */
#ifndef SD_DOCK_H
#define SD_DOCK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dock_params {
  double capture_dist_m;    /* [m] 0.015: contact points this close (faces touching) */
  double capture_angle_rad; /* [rad] 20 deg: boom axes anti-parallel within this */
  double capture_speed_mps; /* [m/s] 0.05: relative speed of the contact points below this */
  double capture_zone_m;    /* [m] 0.10: attracting tips this close touch as a capture, not a
                               collision */
  double hold_N;            /* [N] 20: latch holding force (a mechanical latch; the
                               magnets' own pull at contact is ~1-5 N, magnet.h) */
  double slip_s;            /* [s] 0.05: a latch at its holding limit this long breaks
                               away (the impulse of a capture itself is carried: one
                               step at the limit is dt-dependent, a sustained load is not) */
  double release_frac;      /* 0.05: a magnet below this fraction of its permanent
                               moment no longer holds the latch */
} dock_params;

void dock_default_params(dock_params *p);
/* 0 ok, -1 with *bad naming the first field out of range. */
int dock_params_validate(const dock_params *p, const char **bad);

/* One end effector. */
typedef struct dock_tip {
  int32_t agent;       /* owner */
  int port;            /* 0..3 */
  double p_W[3];       /* [m] contact point, world */
  double depth_m;      /* [m] magnet centre behind the contact face, along -u */
  double u_W[3];       /* outward boom axis (unit), world */
  double v_W[3];       /* [m/s] velocity of the contact point, world */
  double m_Am2;        /* [A m^2] signed moment along u (magnet.h mag_coil_moment) */
  double m_perm_Am2;   /* [A m^2] the permanent magnet's moment magnitude */
} dock_tip;

typedef struct dock_check {
  double dist_m;       /* |p_a - p_b| */
  double angle_rad;    /* angle between u_a and -u_b */
  double speed_mps;    /* |v_a - v_b| */
  int attract;         /* the magnetic force on b points toward a */
} dock_check;

/* Fills *c; returns 1 when a and b capture (every tolerance met, magnets
 * attracting, different owners), 0 otherwise.  F_on_b_N: the magnetic
 * force of a on b (magnet.h mag_pair_wrench), world. */
int dock_capture(const dock_params *p, const dock_tip *a, const dock_tip *b,
                 const double F_on_b_N[3], dock_check *c);
/* 1 when a and b are within capture_dist_m of each other (dock_capture's
 * distance test, the same arithmetic): a pair out of range cannot capture,
 * whatever its velocities (the caller may skip computing them). */
int dock_in_range(const dock_params *p, const dock_tip *a, const dock_tip *b);
/* 1: the latch carrying load_N over a step of dt_s breaks away: it has been
 * at its holding limit (slipping) for slip_s; *slip_s is the caller's
 * per-latch accumulator (0 at latching). */
int dock_breakaway(const dock_params *p, double load_N, double dt_s, double *slip_s);
/* 1: the latch between a and b is released (one magnet cancelled). */
int dock_released(const dock_params *p, const dock_tip *a, const dock_tip *b);
/* 1: a contact between tips a and b within capture_zone_m is part of a
 * capture (they attract) or of a release (one magnet cancelled), not a
 * collision. */
int dock_capture_contact(const dock_params *p, const dock_tip *a, const dock_tip *b,
                         const double F_on_b_N[3]);

#ifdef __cplusplus
}
#endif
#endif
