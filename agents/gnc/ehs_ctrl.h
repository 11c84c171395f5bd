/* ehs_ctrl.h — joint control of one EHS port in the agent (docs/physics.md,
 * "EHS joint control" and "Compliant ports for capture and hold"; paper
 * section III: "the extensible joint is non-linear ... MPC and gain
 * scheduling").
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
 *                            Jacobian at the current y (F_y = F_x dx/dy);
 *   EHS_CTRL_MPC             a QP every tick over a horizon of at least 1 s
 *                            on the extension dynamics linearised along the
 *                            reference, |F_y| <= limit as a constraint
 *                            (C++/Eigen adapter, fixed iteration budget).
 * Extension model of J1's design (the world's boom, phys.h phys_ehs_spec;
 * the bus is held by its own controller and treated as fixed):
 *     m_x xdd = F_x - c_x(y) xd,   F_x = F_y / (dx/dy),  c_x = c_y (dy/dx)^2
 *     m_x = m_links * sum_{i=1..k} ((i - 1/2)/k)^2 / k + m_tip
 * with k scissor segments, segment i moving at (i - 1/2)/k of the extension
 * rate; the world's k = EHS_SEGMENTS = 1 gives m_x = m_links/4 + m_tip =
 * 0.61 kg (the head and bar do not move with x).  The joint inertias
 * (ehs_geom.h ehs_j2_inertia_k, ehs_j3_inertia_k) take the segments as point
 * masses on the boom axis and the head at the bar; J3 adds the boxes about
 * x_M to sin^2(q2) I_j2(x).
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
  /* The plant model (defaults from ehs_ctrl_default_params): */
  int segments;              /* k scissor segments of the model (EHS_SEGMENTS = 1, as the
                                world) */
  double c_y;                /* [N s/m] bar friction of the model (0.01, Table I) */
  double c_q;                /* [N m s/rad] J2/J3 friction of the model (0.01) */
  double mpc_w_x, mpc_w_v, mpc_w_a; /* MPC cost weights on the x error, xd error
                                and the extension acceleration deviation from the
                                reference; defaults make the unconstrained MPC the
                                LQR with wn_x, zeta_x (ehs_ctrl.c) */
} ehs_ctrl_params;

#define EHS_CTRL_MPC_MAX_HORIZON 100

/* Return codes: 0 or one of these (negative). */
#define EHS_CTRL_ERRNO_MAP(X)                                                  \
  X(EHS_CTRL_EINVAL, -1, "bad argument")                                   \
  X(EHS_CTRL_EDT, -2, "dt not positive or not the MPC's 1/control_hz")   \
  X(EHS_CTRL_EMEAS, -3, "measurement non-finite or y outside (0, L_L)")  \
  X(EHS_CTRL_EREF, -4, "reference non-finite")                           \
  X(EHS_CTRL_ENOMEM, -5, "out of memory")                                \
  X(EHS_CTRL_EMPC, -6, "MPC solver error")                               \
  X(EHS_CTRL_EHORIZON, -7, "MPC horizon shorter than 1 s or too long")
typedef enum ehs_ctrl_err {
  EHS_CTRL_OK = 0,
#define EHS_CTRL_ENUM_(name, value, text) name = value,
  EHS_CTRL_ERRNO_MAP(EHS_CTRL_ENUM_)
#undef EHS_CTRL_ENUM_
} ehs_ctrl_err;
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
/* Effective mass of the extension with k segments [kg] (0.61 for the
 * default geometry and the world's k = 1, 0.70375 for k = 4). */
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

/* ---- compliant mode: capture and hold ----------------------------------
 * (docs/physics.md, "Compliant ports for capture and hold").  While a
 * capture is in force, and afterwards while the port is latched, the port
 * is neither position-controlled nor braked, so a closing latch does not
 * fight position loops:
 *   J1, force control on the extension x (paper eq. 1):
 *       F_x = f_pre - c_x xd,     F_y = F_x dx/dy  (virtual work, at the
 *       measured y),  |F_y| <= f_y_max_N  (clamped)
 *     a small preload toward the partner tip ahead of the boom plus damping
 *     on the extension rate; latched, no preload but a spring about the
 *     hold anchor x_a, taken at the extension of the first latched step and
 *     then carried toward x_hold_target_m (a formation dock's meeting
 *     point) at x_hold_rate_mps:
 *       F_x = -k_x (x - x_a) - c_x xd
 *     (its force is not cancelled on the bus: it holds the edge's length
 *     against the buses' position loops, which hold it on their own
 *     estimates).  Without a magnet in
 *     reach the tip creeps out at f_pre / c_x (1.3 cm/s by default, below
 *     the world's ~5 cm/s latch limit).
 *   J2, J3, impedance about the anchor angles (the joints at the first step
 *   after ehs_ctrl_comp_reset, i.e. when compliance started):
 *       tau = -k (q - q_anchor) - c qd,  k = wn_q^2 I(x), c = d_q I(x),
 *       |tau| <= tau_max_Nm,  I = ehs_j2_inertia_k / ehs_j3_inertia_k at the
 *     measured x (and q2): the same slow, overdamped dynamics
 *     (s^2 + d_q s + wn_q^2) at any extension.
 * The gains are set against the magnets' pull (~0.06 N at 5 cm, ~1 N at the
 * 2.5 cm near-field cap, magnet.h): the preload a third of the pull at
 * 5 cm, the J2 stiffness at the tip under 1/10 of it, the damping the
 * fastest non-oscillating decay a 10 Hz loop with one tick of latency holds
 * (d dt = 1/4).  ehs_ctrl.c works the numbers.
 */
typedef struct ehs_ctrl_comp_params {
  ehs_geom geom;             /* the boom (ehs_geom_for_mass) */
  int segments;              /* k scissor segments of the mass model (EHS_SEGMENTS, as the world) */
  double f_y_max_N;          /* [N] bar force limit (vehicle.j1_force_limit_N, 20) */
  double tau_max_Nm;         /* [N m] J2/J3 limit (vehicle.joint_torque_limit_Nm, 0.2) */
  double preload_x_N;        /* [N] 0.02: force along +extension (toward the tip); 0 for none.
                                Within ~0.2 m of folded the bar cannot deliver it (|dx/dy| ~ 10^3):
                                clamped at f_y_max_N */
  double c_x_Nspm;           /* [N s/m] extension damping: (control_hz / 4) m_x = 1.53 at 10 Hz
                                (d dt = 1/4, above); lower it for a faster creep, never above
                                control_hz m_x */
  double wn_q_radps;         /* [rad/s] 0.2: J2/J3 stiffness per unit inertia, k = wn_q^2 I(x) */
  double d_q_per_s;          /* [1/s] control_hz / 4 = 2.5: J2/J3 damping per unit inertia,
                                c = d_q I(x) (d dt = 1/4) */
  double hold_inertia_kgm2;  /* [kg m^2] 0.3: while latched the boom's far end is held, so a J2/J3
                                torque turns the bus against the boom, not the boom: the joint
                                sees about the bus's inertia (0.28-0.9 kg m^2 about its axes),
                                far below the free boom's I(x) (12 kg m^2 at 4.9 m), and gains
                                scaled by I(x) would be ~40x too high with one tick of latency
                                (a limit cycle at the 0.2 N m limit).  Latched, I = min(I(x),
                                this): take the bus's smallest moment */
  double k_x_hold_Npm;       /* [N/m] 1.0: latched, the extension's stiffness about the hold
                                anchor (state x_hold_m) */
  double x_hold_rate_mps;    /* [m/s] 0.005: the anchor's speed from the extension the latch was
                                made at toward x_hold_target_m (a 3 cm difference in 6 s,
                                no step in the spring's force) */
} ehs_ctrl_comp_params;

typedef struct ehs_ctrl_comp_state {
  int anchored;              /* 0 after reset: the next step takes the anchor */
  double q3_anchor_rad;      /* [rad] J3 when compliance started */
  double q2_anchor_rad;      /* [rad] J2 when compliance started */
  int latched;               /* set by the caller: the port's end effector is latched (hold):
                                no J1 preload, J2/J3 gains on hold_inertia_kgm2 */
  int x_held;                /* 1 once the extension's hold anchor is taken (first latched step) */
  double x_hold_m;           /* [m] the hold anchor: the extension at that step, then moving
                                toward x_hold_target_m at x_hold_rate_mps */
  double x_hold_target_m;    /* [m] set by the caller: where the latched extension belongs (a
                                formation edge: the meeting point's extension, so the edge
                                gets its planned length whatever the buses' spacing was at
                                the capture), clamped to the boom's travel [ehs_x_folded,
                                ehs_reach]; NAN: stay at the latch's extension */
} ehs_ctrl_comp_state;

/* The defaults above for geometry g, the vehicle's limits and control rate. */
void ehs_ctrl_comp_default_params(ehs_ctrl_comp_params *p, const ehs_geom *g, double f_y_max_N,
                                  double tau_max_Nm, double control_hz);
/* 0 or EHS_CTRL_EINVAL: limits not > 0, gains negative or non-finite,
 * a bad geometry. */
int ehs_ctrl_comp_params_validate(const ehs_ctrl_comp_params *p);
/* Validates p, then resets s.  0 or EHS_CTRL_EINVAL. */
int ehs_ctrl_comp_init(ehs_ctrl_comp_state *s, const ehs_ctrl_comp_params *p);
/* Forget the anchor: the next step anchors at the measured joints. */
void ehs_ctrl_comp_reset(ehs_ctrl_comp_state *s);
/* One control tick of the compliant law (above).  dt [s] > 0 (the law is
 * static; dt is checked like the other modes').  Errors (outputs zero, the
 * anchor untouched): EHS_CTRL_EINVAL, EHS_CTRL_EDT, EHS_CTRL_EMEAS
 * (non-finite, y outside (0, L_L)).  out->mpc_cost = 0. */
int ehs_ctrl_comp_step(ehs_ctrl_comp_state *s, const ehs_ctrl_comp_params *p,
                       const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out);

#ifdef __cplusplus
}
#endif
#endif
