/* ehs_ctrl.h — joint control of one EHS port in the agent (paper section
 * III: "the extensible joint is non-linear ... MPC and gain scheduling").
 *
 * Reference: absolute joint targets (q3, q2, extension x) reached along
 * synchronised trapezoidal profiles (traj.h's profile) from the joint
 * positions at the task's start.  J2 and J3: PID on the joint angle with
 * feed-forward of the reference acceleration times the joint's inertia
 * estimate.  J1 (the bar force F_y), one of:
 *   EHS_CTRL_PID             PID on the bar position y (fixed gains, the
 *                            baseline the paper says cannot cope);
 *   EHS_CTRL_GAIN_SCHEDULED  PD + feed-forward on the extension x, the
 *                            resulting F_x mapped to F_y through eq. 1's
 *                            Jacobian at the current y (F_y = F_x dx/dy):
 *                            the gains are scheduled along the stroke;
 *   EHS_CTRL_MPC             a QP every tick over a horizon of at least 1 s
 *                            on the extension dynamics linearised along
 *                            the reference, with |F_y| <= limit as a
 *                            constraint (C++/Eigen adapter, fixed
 *                            iteration budget, never a wall-clock limit).
 * Extension model used by J1's design: m_x xdd = F_x - c_x xd with
 * m_x = m_links (k^2 ... ) ~ m_links/3 + m_tip + m_head(0): see ehs_ctrl.c.
 */
#ifndef SD_EHS_CTRL_H
#define SD_EHS_CTRL_H

#include <stdint.h>

#include "ehs_geom.h"
#include "pid.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ehs_ctrl_kind {
  EHS_CTRL_PID = 0,
  EHS_CTRL_GAIN_SCHEDULED = 1,
  EHS_CTRL_MPC = 2
} ehs_ctrl_kind;

typedef struct ehs_ctrl_params {
  ehs_geom geom;
  ehs_ctrl_kind kind;
  double f_y_max_N;          /* bar force limit */
  double tau_max_Nm;         /* J2/J3 limit */
  double control_hz;
  /* gains: filled by ehs_ctrl_default_params, documented there */
  pid_params j1_pid;         /* EHS_CTRL_PID: on y [m] -> F_y [N] */
  double wn_x, zeta_x;       /* gain-scheduled and MPC bandwidth on x */
  pid_params j2, j3;         /* on the angle [rad] -> torque [N m] */
  int mpc_horizon;           /* steps (horizon = mpc_horizon / control_hz >= 1 s) */
  int mpc_iterations;        /* fixed QP iteration budget */
} ehs_ctrl_params;

typedef struct ehs_ctrl_ref {
  double q3, q2, x;          /* [rad, rad, m] */
  double q3d, q2d, xd;
  double q3dd, q2dd, xdd;
} ehs_ctrl_ref;

typedef struct ehs_ctrl_meas {
  double q3, q2, y;          /* encoders: J3, J2 [rad], bar [m] */
  double q3d, q2d, yd;
} ehs_ctrl_meas;

typedef struct ehs_ctrl_out {
  double f_y_N, tau2_Nm, tau3_Nm;  /* within the limits */
  double mpc_cost;                  /* MPC only: final QP objective */
} ehs_ctrl_out;

typedef struct ehs_ctrl_state {
  pid_state j1, j2, j3;
  void *mpc;                 /* the MPC's workspace (allocated by init) */
} ehs_ctrl_state;

void ehs_ctrl_default_params(ehs_ctrl_params *p, const ehs_geom *g, ehs_ctrl_kind kind,
                             double f_y_max_N, double tau_max_Nm, double control_hz);
/* Allocates the MPC workspace when kind == EHS_CTRL_MPC; 0 or negative. */
int ehs_ctrl_init(ehs_ctrl_state *s, const ehs_ctrl_params *p);
void ehs_ctrl_reset(ehs_ctrl_state *s);
/* J2 inertia estimate about its axis at extension x [kg m^2] (for the
 * feed-forward and J2's gains). */
double ehs_ctrl_j2_inertia(const ehs_geom *g, double x);
int ehs_ctrl_step(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *ref,
                  const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out);
void ehs_ctrl_fini(ehs_ctrl_state *s);

#ifdef __cplusplus
}
#endif
#endif
