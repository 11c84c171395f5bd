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
 * Extension model used by J1's design (what the world simulates,
 * phys.h phys_ehs_spec; the bus is held by its own controller and treated
 * as fixed):
 *     m_x xdd = F_x - c_x(y) xd,   F_x = F_y / (dx/dy),  c_x = c_y (dy/dx)^2
 *     m_x = m_links * sum_{i=1..k} ((i - 1/2)/k)^2 / k + m_tip
 * (k scissor segments, segment i moving at (i - 1/2)/k of the extension
 * rate, the tip with it; k = 4: m_x = 0.328125 m_links + m_tip = 0.70375 kg,
 * ~ m_links/3 + m_tip; the head and bar do not move with x).
 * J2 inertia about its axis through C (ehs_ctrl_j2_inertia):
 *     I_j2(x) = m_head (x_f/2)^2 + sum_i (m_links/k) r_i^2 + m_tip (x - x_f/2)^2,
 *     r_i = (i - 1/2)/k x - x_f/2,  x_f = x(y_max)
 * (segments as point masses on the boom axis, the head at the bar).
 * J3 (ehs_ctrl_j3_inertia): the boxes about x_M plus sin^2(q2) I_j2(x).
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
  pid_params j1_pid;         /* EHS_CTRL_PID: on y [m] -> F_y [N]; fixed gains for
                                the bar-coordinate mass m_x (dx/dy)^2 at mid bar
                                stroke, wn_x and zeta_x, ki = kp wn_x / 10 */
  double wn_x, zeta_x;       /* gain-scheduled and MPC bandwidth on x: 0.5 rad/s,
                                0.8 (one tick of latency at 10 Hz leaves ~60 deg of
                                phase margin, ehs_ctrl.c); raise with the rate */
  pid_params j2, j3;         /* on the angle [rad] -> torque [N m]; kp, ki, kd PER
                                UNIT OF INERTIA ([1/s^2], [1/s^3], [1/s]; defaults
                                wn = 0.5 rad/s, zeta = 0.8: kp = wn^2, kd = 2 zeta wn,
                                ki = wn^3/10), multiplied each tick by the inertia
                                estimate at the measured x (and q2 for J3);
                                i_max, u_max in N m */
  int mpc_horizon;           /* steps (horizon = mpc_horizon / control_hz >= 1 s),
                                <= EHS_CTRL_MPC_MAX_HORIZON; default 15 at 10 Hz */
  int mpc_iterations;        /* fixed QP iteration budget; default 50 */
  /* Added to the first contract (defaults from ehs_ctrl_default_params): */
  int segments;              /* k scissor segments of the model (4, as the world) */
  double c_y;                /* [N s/m] bar friction of the model (0.01, Table I) */
  double c_q;                /* [N m s/rad] J2/J3 friction of the model (0.01) */
  double mpc_w_x, mpc_w_v, mpc_w_a; /* MPC cost weights on the x error, xd error
                                and the extension acceleration deviation from the
                                reference; defaults make the unconstrained MPC the
                                LQR with wn_x, zeta_x (ehs_ctrl.c) */
} ehs_ctrl_params;

#define EHS_CTRL_MPC_MAX_HORIZON 100

/* Return codes: 0 or one of these (negative). */
#define EHS_CTRL_ERRORS(X)                                                  \
  X(EHS_CTRL_ERR_ARG, -1, "bad argument")                                   \
  X(EHS_CTRL_ERR_DT, -2, "dt not positive or not the MPC's 1/control_hz")   \
  X(EHS_CTRL_ERR_MEAS, -3, "measurement non-finite or y outside (0, L_L)")  \
  X(EHS_CTRL_ERR_REF, -4, "reference non-finite")                           \
  X(EHS_CTRL_ERR_NOMEM, -5, "out of memory")                                \
  X(EHS_CTRL_ERR_MPC, -6, "MPC solver error")                               \
  X(EHS_CTRL_ERR_HORIZON, -7, "MPC horizon shorter than 1 s or too long")
typedef enum ehs_ctrl_ret {
  EHS_CTRL_OK = 0,
#define EHS_CTRL_ENUM_(name, value, text) name = value,
  EHS_CTRL_ERRORS(EHS_CTRL_ENUM_)
#undef EHS_CTRL_ENUM_
} ehs_ctrl_ret;
const char *ehs_ctrl_strerror(int r);

/* A joint task: from the start positions to the targets along one
 * synchronised profile (traj_profile_eval), duration T_ns from t0_ns. */
typedef struct ehs_ctrl_task {
  double q3_0, q2_0, x_0;    /* [rad, rad, m] at the task's start */
  double q3_1, q2_1, x_1;    /* targets */
  int64_t t0_ns, T_ns;       /* T_ns > 0 */
  int profile;               /* traj_profile (TRAJ_TRAPEZOIDAL = 0) */
} ehs_ctrl_task;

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
/* J3 inertia estimate about x_M at extension x and J2 angle q2 [kg m^2]. */
double ehs_ctrl_j3_inertia(const ehs_geom *g, double x, double q2);
/* Effective mass of the extension with k segments [kg] (0.70375 for the
 * default geometry and k = 4). */
double ehs_ctrl_x_mass(const ehs_geom *g, int segments);
/* Reference of a task at t_ns (before t0: the start at rest, after: the
 * targets at rest). */
void ehs_ctrl_ref_eval(const ehs_ctrl_task *task, int64_t t_ns, ehs_ctrl_ref *out);
/* One control tick.  dt [s] > 0 (for EHS_CTRL_MPC within 1 % of
 * 1/control_hz, the model's step).  The MPC extrapolates the reference over
 * its horizon at constant acceleration (velocity never reversing sign);
 * ehs_ctrl_step_preview gives it the true future reference instead.
 * On error the outputs are zero. */
int ehs_ctrl_step(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *ref,
                  const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out);
/* As ehs_ctrl_step with the reference previewed: preview[j] at t + j/control_hz,
 * j = 0..n_preview-1 (preview[0] the reference now).  The MPC uses
 * preview[1..mpc_horizon] (the last one repeated when n_preview is short);
 * the other kinds use preview[0] only.  n_preview >= 1. */
int ehs_ctrl_step_preview(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *preview,
                          int n_preview, const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out);
void ehs_ctrl_fini(ehs_ctrl_state *s);

#ifdef __cplusplus
}
#endif
#endif
