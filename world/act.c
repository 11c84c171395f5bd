/* act.c — thruster and reaction-wheel saturation and accounting (act.h).
 *
 * Order inside act_step: the request per axis (the command, or a faulted
 * actuator's 0 or stuck value); saturate the thrust per body axis; saturate the
 * wheel torque per body axis; cut the wheel torque that would take |h_i|
 * beyond capacity (so h_i ends exactly at capacity); integrate h; compute the
 * gyroscopic coupling; accumulate the accounting.
 *
 * Wheel sign: out->torque_B is the torque the wheels put on the bus, and the
 * wheels absorb its opposite, dh/dt = -torque_B, so d/dt (L_bus + h) = 0 in
 * the absence of other torques.  In the rotating body frame the bus also sees
 * -w x h (act.h); with the bus's own -w x I w term (Bullet's gyro term) this
 * is Euler's equation of bus + wheels:  I dw/dt = -w x (I w + h) - dh/dt.
 */
#include "act.h"

#include "att.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void act_reset(act_state *s) { memset(s, 0, sizeof *s); }

int act_set_fault(act_state *s, int unit, int axis, int mode, double value_N_or_Nm) {
  if (s == NULL || unit < ACT_THRUSTER || unit > ACT_WHEEL || axis < 0 || axis > 2 ||
      mode < ACT_FAULT_OK || mode > ACT_FAULT_STUCK || !isfinite(value_N_or_Nm))
    return -1;
  s->fault[unit][axis] = mode;
  s->fault_value[unit][axis] = mode == ACT_FAULT_STUCK ? value_N_or_Nm : 0.0;
  return 0;
}

/* What an actuator of one axis is asked for: the command, or its fault's. */
static double faulted(const act_state *s, int unit, int axis, double cmd) {
  switch (s->fault[unit][axis]) {
  case ACT_FAULT_DEAD: return 0.0;
  case ACT_FAULT_STUCK: return s->fault_value[unit][axis];
  default: return cmd;
  }
}

/* Shortest %g form that reads back as the same double ("0.2", not
 * "0.20000000000000001"; a value a hair above a limit still shows it). */
static void fmt_exact(char *buf, size_t len, double x) {
  for (int prec = 6; prec <= 17; prec++) {
    snprintf(buf, len, "%.*g", prec, x);
    if (strtod(buf, NULL) == x) return;
  }
}

/* One component: 0 if acceptable, else writes the reason. */
static int check_component(const char *name, int i, double x, double limit, const char *unit,
                           char *why, unsigned len) {
  if (isnan(x)) {
    if (why && len) snprintf(why, len, "%s[%d] is NaN", name, i);
    return -1;
  }
  if (isinf(x)) {
    if (why && len) snprintf(why, len, "%s[%d] is %sinf", name, i, x < 0 ? "-" : "");
    return -1;
  }
  if (fabs(x) > 10.0 * limit) {
    if (why && len) {
      char xs[32], ls[32];
      fmt_exact(xs, sizeof xs, x);
      fmt_exact(ls, sizeof ls, limit);
      snprintf(why, len, "%s[%d] = %s %s exceeds 10x limit %s", name, i, xs, unit, ls);
    }
    return -1;
  }
  return 0;
}

int act_validate(const act_params *p, const act_cmd *cmd, char *why, unsigned len) {
  if (why && len) why[0] = '\0';
  if (!p || !cmd) {
    if (why && len) snprintf(why, len, "%s is NULL", !p ? "params" : "command");
    return -1;
  }
  for (int i = 0; i < 3; i++)
    if (check_component("force_B", i, cmd->force_B[i], p->thrust_max_N, "N", why, len)) return -1;
  for (int i = 0; i < 3; i++)
    if (check_component("torque_B", i, cmd->torque_B[i], p->torque_max_Nm, "N m", why, len))
      return -1;
  return 0;
}

void act_step(act_state *s, const act_params *p, const act_cmd *cmd, const double q_LB[4],
              const double w_B[3], double dt, act_out *out) {
  int sat = 0;
  for (int i = 0; i < 3; i++) {
    /* Thrusters: one pair per axis, |F_i| <= thrust_max. */
    const double f_req = faulted(s, ACT_THRUSTER, i, cmd->force_B[i]);
    const double f = clampd(f_req, -p->thrust_max_N, p->thrust_max_N);
    if (f != f_req) sat = 1;
    out->force_B[i] = f;

    /* Wheels: |tau_i| <= torque_max, then |h_i| <= capacity.  A wheel already
     * beyond capacity (only possible from a caller-set h_B) may still unload. */
    const double tau_req = faulted(s, ACT_WHEEL, i, cmd->torque_B[i]);
    double tau = clampd(tau_req, -p->torque_max_Nm, p->torque_max_Nm);
    if (tau != tau_req) sat = 1;
    const double h0 = s->h_B[i];
    double h1 = h0 - tau * dt;
    const double cap = fmax(p->wheel_capacity_Nms, fabs(h0));
    if (h1 > cap || h1 < -cap) {
      h1 = clampd(h1, -cap, cap);
      tau = dt > 0.0 ? (h0 - h1) / dt : 0.0; /* the torque the wheel can still give */
      sat = 1;
    }
    s->h_B[i] = h1;
    out->torque_B[i] = tau;
  }
  /* Gyroscopic coupling -w x h with the wheel momentum at the end of the
   * step (see test physics.wheel_momentum for why not the start). */
  const double *h = s->h_B;
  out->gyro_B[0] = -(w_B[1] * h[2] - w_B[2] * h[1]);
  out->gyro_B[1] = -(w_B[2] * h[0] - w_B[0] * h[2]);
  out->gyro_B[2] = -(w_B[0] * h[1] - w_B[1] * h[0]);
  out->saturated = sat;

  /* Accounting (docs/outputs.md, `summary.json`). */
  double f_L[3];
  att_rotate(q_LB, out->force_B, f_L); /* body -> LVLH */
  double f2 = 0.0, body_sum = 0.0;
  for (int i = 0; i < 3; i++) {
    const double fl = fabs(f_L[i]), fb = fabs(out->force_B[i]), tb = fabs(out->torque_B[i]);
    s->impulse_L[i] += fl * dt;
    if (fl > s->max_force_L[i]) s->max_force_L[i] = fl;
    if (fb > s->max_force_B[i]) s->max_force_B[i] = fb;
    if (tb > s->max_torque_B[i]) s->max_torque_B[i] = tb;
    f2 += out->force_B[i] * out->force_B[i];
    body_sum += fb;
  }
  if (p->mass_kg > 0.0) s->delta_v_mps += sqrt(f2) / p->mass_kg * dt;
  /* Propellant: each thruster pair fires along a body axis, so the flow is
   * the sum of the body-axis |F_i| (not of the LVLH components). */
  if (p->isp_s > 0.0) s->propellant_kg += body_sum * dt / (p->isp_s * ACT_G0);
  if (sat) s->saturated_s += dt;
}
