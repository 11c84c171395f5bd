/* ctrl.h — pose controller of one cubesat: position PID per LVLH axis with
 * feed-forward m a_ref; attitude PID per body axis on the rotation-vector
 * error with feed-forward I dw_ref + w x I w.  Outputs are body-frame force
 * and torque commands, each axis kept within the actuator limits (the
 * controller never asks for more than the hardware gives).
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
} ctrl_params;

typedef struct ctrl_state {
  pid_state pos[3], att[3];
} ctrl_state;

/* The measured (or estimated) state of the bus frame origin. */
typedef struct ctrl_meas {
  double r[3], v[3];      /* [m], [m/s] LVLH */
  double q[4];            /* LVLH<-B */
  double w_B[3];          /* [rad/s] body rate w.r.t. inertial, body axes */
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
 * <= 20 deg. */
void ctrl_default_params(ctrl_params *p, double mass_kg, const double I_B[3][3],
                         double thrust_max_N, double torque_max_Nm, double control_hz);
void ctrl_reset(ctrl_state *s);
void ctrl_step(ctrl_state *s, const ctrl_params *p, const traj_ref *ref,
               const ctrl_meas *m, double dt, ctrl_out *out);

#ifdef __cplusplus
}
#endif
#endif
