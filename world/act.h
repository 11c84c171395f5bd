/* act.h — actuator models of one cubesat and their accounting.
 *
 * Thrusters: one pair per body axis, |F_i| <= thrust_max_N, force through
 * the COM.  Reaction wheels: one per body axis, |tau_i| <= torque_max_Nm,
 * stored momentum |h_i| <= wheel_capacity_Nms; a wheel at capacity delivers
 * no torque that would increase |h_i| further.  The torque on the bus from
 * the wheels is  tau_bus = -dh/dt - w x h  (the gyroscopic coupling of the
 * stored momentum), so bus + wheels conserve angular momentum exactly.
 * A command is held over one control tick; act_step is called every physics
 * step with that step's dt.
 *
 * Accounting (docs/outputs.md, `summary.json`): impulse per LVLH axis, max |F| per LVLH
 * and body axis, max |tau| per body axis, delta-v = \int |F|/m dt,
 * propellant = \sum_i \int |F_i| dt / (Isp g0), time with any axis saturated.
 * Faults (act_set_fault; docs/physics.md, "Thrusters and reaction wheels"):
 * a thruster pair or wheel of one axis dead (outputs 0 whatever is
 * commanded) or stuck (holds a value within its limit whatever is
 * commanded); the accounting counts what is output.
 */
#ifndef SD_ACT_H
#define SD_ACT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ACT_G0 9.80665 /* [m/s^2] standard gravity, for Isp */

typedef struct act_params {
  double mass_kg;
  double thrust_max_N;       /* per body axis */
  double torque_max_Nm;      /* per body axis */
  double wheel_capacity_Nms; /* per body axis */
  double isp_s;
} act_params;

/* Fault modes of an actuator (act_set_fault, ehs_act_set_fault). */
typedef enum act_fault_mode {
  ACT_FAULT_OK = 0,    /* as commanded */
  ACT_FAULT_DEAD = 1,  /* no output whatever is commanded */
  ACT_FAULT_STUCK = 2  /* holds the fault's value whatever is commanded */
} act_fault_mode;

/* The actuators of one axis (act_set_fault). */
typedef enum act_unit {
  ACT_THRUSTER = 0,    /* the thruster pair along the axis */
  ACT_WHEEL = 1        /* the wheel about it */
} act_unit;

typedef struct act_state {
  double h_B[3];             /* [N m s] wheel momentum, body axes */
  double impulse_L[3];       /* [N s] \int |F_i| dt, LVLH axes */
  double max_force_L[3];     /* [N] */
  double max_force_B[3];     /* [N] */
  double max_torque_B[3];    /* [N m] wheel torque on the bus, per body axis */
  double delta_v_mps;
  double propellant_kg;
  double saturated_s;        /* time during which any axis was limited */
  int32_t fault[2][3];       /* [act_unit][body axis]: act_fault_mode */
  double fault_value[2][3];  /* [N] or [N m]: a stuck actuator's output (before its limit) */
} act_state;

typedef struct act_cmd {
  double force_B[3];         /* [N] requested */
  double torque_B[3];        /* [N m] requested torque on the bus */
} act_cmd;

typedef struct act_out {
  double force_B[3];         /* [N] applied thrust */
  double torque_B[3];        /* [N m] applied wheel torque (-dh/dt) */
  double gyro_B[3];          /* [N m] -w x h, also applied to the bus */
  int saturated;             /* 1 if any axis was limited this step */
} act_out;

void act_reset(act_state *s);
/* The fault of one axis's thruster pair or wheel from the next act_step on
 * (ACT_FAULT_OK clears it).  A stuck one outputs value_N_or_Nm clamped to
 * its limit (a wheel still stops at capacity: its speed cannot grow beyond
 * it); a dead one 0 (a dead wheel keeps its momentum).  0, or -1 for a
 * unit, axis or mode out of range or a value not finite. */
int act_set_fault(act_state *s, int unit, int axis, int mode, double value_N_or_Nm);
/* A command the world must refuse (docs/architecture.md, "Lost, rejoined, rejected, safe"): NaN/inf in any
 * component, or any component beyond 10x its limit.  Returns 0 when the
 * command is acceptable, else a static one-line reason ("force_B[1] is NaN",
 * "torque_B[2] = 3 N m exceeds 10x limit 0.2") written into why[len]. */
int act_validate(const act_params *p, const act_cmd *cmd, char *why, unsigned len);
/* Saturate `cmd` as the hardware would, update the wheels and accounting
 * over dt [s].  q_LB: attitude LVLH<-B (for the LVLH impulse); w_B: body rate. */
void act_step(act_state *s, const act_params *p, const act_cmd *cmd, const double q_LB[4],
              const double w_B[3], double dt, act_out *out);

#ifdef __cplusplus
}
#endif
#endif
