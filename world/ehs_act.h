/* ehs_act.h — the EHS joint actuators of one port and their accounting.
 *
 * J1: the bar drive, force F_y along the bar, |F_y| <= j1_force_limit_N,
 *     mapped to the extension by virtual work (ehs_geom.h):
 *     F_x = F_y / (dx/dy); friction -c_y y_dot on the bar (0.01 N s/m),
 *     i.e. -c_y (dy/dx)^2 x_dot along the extension.
 * J2, J3: torque |tau| <= joint_torque_limit_Nm, friction -c q_dot
 *     (0.01 N m s/rad).
 * Braked (safe: docs/architecture.md, "Lost, rejoined, rejected, safe"): the drives stop the joints and hold
 *     them where they stopped, with the effort they have: a critically damped
 *     position hold (-K_p (q - q_hold) - K_d q_dot) on each joint, gains from
 *     the joint's inertia and the physics step (explicit efforts: K_d <=
 *     0.5 m / dt), the extension's hold mapped to the bar (F_y = F_x dx/dy)
 *     and every drive saturated at its limit, so a hold slips only when the
 *     load beats the drive (near the folded end the bar holds at most
 *     F_y,max / |dx/dy| ~ 0.02 N along the boom).
 * Faults (ehs_act_set_fault; docs/physics.md, "EHS drives, friction and
 *     brakes"): a drive dead gives no effort at all, commanded or braked
 *     (the brake is the drive's own hold): its joint is free but for its
 *     friction; a drive stuck holds its value (clamped to its limit)
 *     whatever is commanded, braked included.  A faulted port never freezes
 *     (ehs_act_faulted; plant.h).
 * Accounting per port: max |F_y|, |tau2|, |tau3|; mechanical power of the
 *     three drives P = F_y y_dot + tau2 q2_dot + tau3 q3_dot; its peak |P|
 *     and energy \int |P| dt (what a power budget must supply: braking
 *     work is not recovered).
 */
#ifndef SD_EHS_ACT_H
#define SD_EHS_ACT_H

#include "act.h"
#include "ehs_geom.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ehs_act_params {
  ehs_geom geom;
  double f_y_max_N;          /* J1 bar force limit (vehicle.j1_force_limit_N) */
  double tau_max_Nm;         /* J2/J3 torque limit (vehicle.joint_torque_limit_Nm) */
  double c_y;                /* [N s/m] 0.01 bar friction */
  double c_q;                /* [N m s/rad] 0.01 J2/J3 friction */
  double dt_s;               /* physics step the brake gains are made for */
} ehs_act_params;

typedef struct ehs_act_state {
  int holding;               /* braked: hold[] is where the joints stopped */
  double hold[3];            /* q3, q2 [rad], x [m] */
  double max_f_y_N, max_tau2_Nm, max_tau3_Nm;
  double max_power_W, energy_J;
  double saturated_s;        /* time with a drive at its limit */
  int32_t fault[3];          /* [ehs_drive]: act_fault_mode */
  double fault_value[3];     /* a stuck drive's effort: J1 F_y [N], J2, J3 [N m] */
} ehs_act_state;

/* The drives of a port (ehs_act_set_fault). */
typedef enum ehs_drive {
  EHS_DRIVE_J1 = 0,          /* the bar drive, F_y */
  EHS_DRIVE_J2 = 1,
  EHS_DRIVE_J3 = 2
} ehs_drive;

typedef struct ehs_act_cmd {
  int braked;                /* 1: hold the joints (safe) */
  double f_y_N, tau2_Nm, tau3_Nm; /* requests */
} ehs_act_cmd;

/* Joint state as the world measures it (phys_ehs_state). */
typedef struct ehs_act_joint {
  double q3, q2, x, q3d, q2d, xd;
} ehs_act_joint;

typedef struct ehs_act_out {
  double f_y_N, tau2_Nm, tau3_Nm;  /* applied drive efforts (after limits) */
  double f_x_N;                    /* generalized force along the extension incl. friction */
  double tau2_total_Nm, tau3_total_Nm; /* drive + friction, to phys_set_ehs_effort */
  double power_W;                  /* drive mechanical power this step */
  int saturated;
} ehs_act_out;

void ehs_act_default_params(ehs_act_params *p, double f_y_max_N, double tau_max_Nm, double dt_s);
void ehs_act_reset(ehs_act_state *s);
/* The fault of one drive from the next step on (ACT_FAULT_OK clears it):
 * ACT_FAULT_DEAD or ACT_FAULT_STUCK with value in N (J1) or N m.  0, or -1
 * for a drive or mode out of range or a value not finite. */
int ehs_act_set_fault(ehs_act_state *s, int drive, int mode, double value);
/* 1 when any drive of the port has a fault in force. */
int ehs_act_faulted(const ehs_act_state *s);
/* A request the world must refuse (docs/architecture.md, "Lost, rejoined, rejected, safe"): NaN/inf, or beyond
 * 10x a limit, in any of the n ports' efforts.  0 when acceptable, else a
 * one-line reason ("ehs[0].f_y_N is NaN") in why[len]. */
int ehs_act_validate(const ehs_act_params *p, const ehs_act_cmd *cmd, int n, char *why, unsigned len);
void ehs_act_step(ehs_act_state *s, const ehs_act_params *p, const ehs_act_cmd *cmd,
                  const ehs_act_joint *j, double dt, ehs_act_out *out);

#ifdef __cplusplus
}
#endif
#endif
