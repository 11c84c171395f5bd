/* ctrl.h — pose controller of one cubesat: position PID per LVLH axis with
 * feed-forward m a_ref; attitude PID per body axis on the rotation-vector
 * error with feed-forward I dw_ref + w x I w.  Outputs are body-frame force
 * and torque commands, each axis kept within the actuator limits (the
 * controller never asks for more than the hardware gives).  Gains, limits
 * and the latched case: docs/physics.md, "Pose control"; formation keeping
 * (ctrl_keep_*): docs/guidance.md, "Formation keeping".
 */
#ifndef SD_CTRL_H
#define SD_CTRL_H

#include "pid.h"
#include "traj.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ctrl_params {
  double mass_kg;            /* cubesat mass incl. folded EHS */
  double I_B[3][3];          /* [kg m^2] about the COM, body axes */
  double thrust_max_N;       /* per body axis */
  double torque_max_Nm;      /* per body axis */
  pid_params pos;            /* gains per LVLH axis, u in [N] */
  pid_params att;            /* gains per body axis, u in [N m] */
  double n_radps;            /* [rad/s] rate of the LVLH frame about its z (the orbit's mean
                                motion; 0 default, no orbit): the attitude reference is
                                LVLH-relative, the measured rate inertial, so the reference
                                rate gets R_BL (0, 0, n) -- without it the rate loop would
                                pull every bus toward inertial rest, a steady torque kd n that
                                a latched structure's huge inertia turns into wheel momentum */
  double band_k;             /* width of the position loop's noise band in sigmas of the
                                estimate (ctrl_step, "noise band").  Default 2; 0 turns the
                                band off.  Raise it and less propellant goes on the
                                estimate's noise, but the bus may rest further (up to
                                band_k sigma of the PD error) from its reference; >= 0 */
  double band_max_m;         /* [m] the band's widest: the precision the pose being flown
                                needs (fsw.c: the goto's tolerance / (2 sqrt 3)).  Default
                                INFINITY (the estimate's band alone); > 0 */
} ctrl_params;

typedef struct ctrl_state {
  pid_state pos[3], att[3];
} ctrl_state;

/* The measured (or estimated) state of the bus frame origin, and the
 * estimate's 1-sigma per LVLH axis (its covariance's diagonal, square-rooted):
 * 0 for an exact measurement (truth navigation), which leaves the position
 * loop linear and its commands exactly those without the band. */
typedef struct ctrl_meas {
  double r[3], v[3];      /* [m], [m/s] LVLH */
  double q[4];            /* LVLH<-B */
  double w_B[3];          /* [rad/s] body rate w.r.t. inertial, body axes */
  double sigma_r_m[3];    /* [m] 1-sigma of r per LVLH axis, >= 0 */
  double sigma_v_mps[3];  /* [m/s] 1-sigma of v per LVLH axis, >= 0 */
} ctrl_meas;

typedef struct ctrl_out {
  double force_B[3];      /* [N] body axes, |.| <= thrust_max_N per axis */
  double torque_B[3];     /* [N m] body axes, |.| <= torque_max_Nm per axis */
} ctrl_out;

/* Default gains for a bus of the given mass and inertia at control rate hz:
 * position natural frequency 0.05 rad/s (mass), attitude 0.3 rad/s (largest
 * diagonal inertia), critically damped, ki = kp wn / 10, |ki integral| <= 20 %
 * of the limit; the PID's own clamp u_max = sqrt(3) x the per-axis limit (the
 * direction-keeping vector limit in ctrl_step does the limiting).  Stable with
 * one tick of command latency at 10 Hz (ctrl.c has the phase-margin argument);
 * at low control_hz the bandwidth is reduced to keep the delay phase loss
 * <= 20 deg.  The noise band: band_k = 2, band_max_m = INFINITY. */
void ctrl_default_params(ctrl_params *p, double mass_kg, const double I_B[3][3],
                         double thrust_max_N, double torque_max_Nm, double control_hz);
void ctrl_reset(ctrl_state *s);
/* One control step.  Position: the PD error s = e + (kd/kp) e_dot of each
 * LVLH axis is given a dead zone of band_k times its sigma from the
 * estimate's (sigma_r, sigma_v), at most band_max_m; the loop acts on the
 * part of s beyond it (docs/physics.md, "Pose control").  Zero sigmas: the
 * linear PID. */
void ctrl_step(ctrl_state *s, const ctrl_params *p, const traj_ref *ref,
               const ctrl_meas *m, double dt, ctrl_out *out);

/* Formation keeping of a latched structure flown as one body (guid.h KEEP;
 * docs/guidance.md, "Formation keeping").  Every member i applies its own mass times
 *     a_i = a_c + w^2 (c + d_i - r_i) + 2 zeta w (cd - v_i)
 *     a_c = -w^2 (c - c_ref) - 2 zeta w cd - (3 n^2 c_x + 2 n cd_y, -2 n cd_x, -n^2 c_z)
 * with c, cd the structure's centre of mass [m, m/s LVLH] (all members'
 * broadcasts), r_i, v_i the member's own estimate and d_i = r_i - c when
 * keeping began.  a_c is the same for every member, so the latches carry
 * no load from it: it holds the centre at c_ref at rest in
 * Clohessy-Wiltshire relative motion (docs/physics.md, "Orbit and gravity
 * gradient"), its last term
 * cancelling the CW terms of c (none at an along-track c_ref at rest).
 * The second and third terms sum to zero over the members (sum m_i d_i =
 * 0): a pure torque with the structure's lever arms, holding its
 * orientation in LVLH as it was when keeping began -- a bus's wheels are
 * designed for the bus's inertia, 10^4 times smaller than a 10 m ring's.
 * For a rigid structure on its template both vanish. */
typedef struct ctrl_keep_params {
  double w_radps;  /* [rad/s] natural frequency of both loops.  Default 2 pi / 600 s (a tenth
                      of the orbit's period at 500 km: slow, so the thrusters only take out
                      what the assembly left in the structure's motion) */
  double zeta;     /* damping ratio.  Default 1 */
  double n_radps;  /* [rad/s] mean motion of the reference orbit, >= 0 (0: free space) */
} ctrl_keep_params;

void ctrl_keep_default_params(ctrl_keep_params *p, double n_radps);
/* The centre's thrust acceleration a_c [m/s^2] LVLH (above). */
void ctrl_keep_accel(const ctrl_keep_params *p, const double c[3], const double cd[3], const double c_ref[3],
                     double a_L[3]);
/* A member's thrust acceleration a_i [m/s^2] LVLH (above): a_c plus the
 * template terms for its estimate r, v [m, m/s] and its place d [m]. */
void ctrl_keep_member_accel(const ctrl_keep_params *p, const double c[3], const double cd[3],
                            const double c_ref[3], const double r[3], const double v[3], const double d[3],
                            double a_L[3]);

#ifdef __cplusplus
}
#endif
#endif
