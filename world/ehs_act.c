/* ehs_act.c — EHS joint drives of one port: saturation, friction, brake,
 * accounting (ehs_act.h).
 *
 * Order inside ehs_act_step: the bar position y from the measured extension
 * (inverse of paper eq. 1, x clamped into the stroke so a hair past an end
 * stop still maps); the bar rate y_dot = x_dot / (dx/dy); the requests
 * (cmd, or the brake's -K q_dot when braked; a faulted drive's 0 or stuck
 * value instead); saturation per drive; the
 * generalized efforts handed to the physics (drive + friction); the
 * accounting.
 *
 * Friction.  On the bar -c_y y_dot; by virtual work (F_x dx = F_y dy) it
 * acts on the extension as F_x = -c_y y_dot / (dx/dy) = -c_y (dy/dx)^2 x_dot,
 * so its power F_x x_dot equals the bar's -c_y y_dot^2 exactly.  On J2/J3
 * -c_q q_dot.
 *
 * Brake.  Bullet applies joint efforts explicitly (from the state at the
 * start of the step): a damping effort -K_d q_dot on a coordinate of
 * effective mass m gives q_dot <- (1 - K_d dt / m) q_dot, monotone for
 * K_d <= m / dt; we take K_d = 0.5 m / dt with m a lower bound of the
 * joint's effective mass (below) and K_p = K_d^2 / (4 m), critically damped
 * at that mass (over-damped above it).  Efforts saturate at the drive
 * limits, so the hold slips only under a load the drive cannot take.
 */
#include "ehs_act.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Clamp to [-lim, lim]; a NaN request becomes 0 (never passed on). */
static double sat(double x, double lim, int *saturated) {
  if (isnan(x)) return 0.0;
  if (x > lim) {
    *saturated = 1;
    return lim;
  }
  if (x < -lim) {
    *saturated = 1;
    return -lim;
  }
  return x;
}

void ehs_act_default_params(ehs_act_params *p, double f_y_max_N, double tau_max_Nm, double dt_s) {
  memset(p, 0, sizeof *p);
  ehs_geom_default(&p->geom);
  p->f_y_max_N = f_y_max_N;
  p->tau_max_Nm = tau_max_Nm;
  p->c_y = 0.01;
  p->c_q = 0.01;
  p->dt_s = dt_s;
}

void ehs_act_reset(ehs_act_state *s) { memset(s, 0, sizeof *s); }

int ehs_act_set_fault(ehs_act_state *s, int drive, int mode, double value) {
  if (s == NULL || drive < EHS_DRIVE_J1 || drive > EHS_DRIVE_J3 || mode < ACT_FAULT_OK ||
      mode > ACT_FAULT_STUCK || !isfinite(value))
    return -1;
  s->fault[drive] = mode;
  s->fault_value[drive] = mode == ACT_FAULT_STUCK ? value : 0.0;
  return 0;
}

int ehs_act_faulted(const ehs_act_state *s) {
  return s->fault[0] != ACT_FAULT_OK || s->fault[1] != ACT_FAULT_OK || s->fault[2] != ACT_FAULT_OK;
}

/* A drive's request under its fault: 0 dead, the value stuck. */
static double drive_req(const ehs_act_state *s, int drive, double req) {
  switch (s->fault[drive]) {
  case ACT_FAULT_DEAD: return 0.0;
  case ACT_FAULT_STUCK: return s->fault_value[drive];
  default: return req;
  }
}

void ehs_act_step(ehs_act_state *s, const ehs_act_params *p, const ehs_act_cmd *cmd,
                  const ehs_act_joint *j, double dt, ehs_act_out *out) {
  const ehs_geom *g = &p->geom;
  /* bar position and Jacobian: x clamped into [x(y_max), x(y_min)] */
  double y, y_dot;
  ehs_bar_state(g, j->x, j->xd, &y, &y_dot);
  const double x = ehs_x_of_y(g, y);
  const double dxdy = ehs_dxdy(g, y); /* < 0 inside the stroke */

  double f_req, t2_req, t3_req;
  if (cmd->braked) {
    /* a brake slips until the joint has (nearly) stopped, then sticks
     * there: the hold point follows a joint still moving faster than
     * 1 mrad/s (1 mm/s) */
    const double q[3] = {j->q3, j->q2, x}, qd[3] = {j->q3d, j->q2d, j->xd};
    /* (a faulted drive holds nothing: its hold point follows the joint, so
     * the brake takes it where it is once the fault clears) */
    static const int drive_of[3] = {EHS_DRIVE_J3, EHS_DRIVE_J2, EHS_DRIVE_J1};
    for (int i = 0; i < 3; i++)
      if (!s->holding || fabs(qd[i]) > 1e-3 || s->fault[drive_of[i]] != ACT_FAULT_OK) s->hold[i] = q[i];
    s->holding = 1;
    /* lower bounds of the effective mass: the extension's m_x; for J2/J3
     * the folded boom about C, I_min = m_tip (x_f/2)^2 + m_links x_f^2/12
     * (the relative coordinate's inertia is the boom's reduced by the
     * bus's, never more than either, so the extended boom's inertia must
     * not be used) */
    const double xf = ehs_x_folded(g);
    const double mx = ehs_x_mass(g), Iq = g->m_tip * 0.25 * xf * xf + g->m_links * xf * xf / 12.0;
    const double kdx = 0.5 * mx / p->dt_s, kdq = 0.5 * Iq / p->dt_s;
    const double kpx = kdx * kdx / (4.0 * mx), kpq = kdq * kdq / (4.0 * Iq);
    f_req = (-kdx * j->xd - kpx * (x - s->hold[2])) * dxdy; /* F_y = F_x dx/dy */
    t2_req = -kdq * j->q2d - kpq * (j->q2 - s->hold[1]);
    t3_req = -kdq * j->q3d - kpq * (j->q3 - s->hold[0]);
  } else {
    s->holding = 0;
    f_req = cmd->f_y_N;
    t2_req = cmd->tau2_Nm;
    t3_req = cmd->tau3_Nm;
  }
  f_req = drive_req(s, EHS_DRIVE_J1, f_req);
  t2_req = drive_req(s, EHS_DRIVE_J2, t2_req);
  t3_req = drive_req(s, EHS_DRIVE_J3, t3_req);
  int saturated = 0;
  out->f_y_N = sat(f_req, p->f_y_max_N, &saturated);
  out->tau2_Nm = sat(t2_req, p->tau_max_Nm, &saturated);
  out->tau3_Nm = sat(t3_req, p->tau_max_Nm, &saturated);
  out->saturated = saturated;

  /* virtual work: F_x = (F_y - c_y y_dot) / (dx/dy) */
  out->f_x_N = (out->f_y_N - p->c_y * y_dot) / dxdy;
  out->tau2_total_Nm = out->tau2_Nm - p->c_q * j->q2d;
  out->tau3_total_Nm = out->tau3_Nm - p->c_q * j->q3d;
  out->power_W = out->f_y_N * y_dot + out->tau2_Nm * j->q2d + out->tau3_Nm * j->q3d;

  s->max_f_y_N = fmax(s->max_f_y_N, fabs(out->f_y_N));
  s->max_tau2_Nm = fmax(s->max_tau2_Nm, fabs(out->tau2_Nm));
  s->max_tau3_Nm = fmax(s->max_tau3_Nm, fabs(out->tau3_Nm));
  s->max_power_W = fmax(s->max_power_W, fabs(out->power_W));
  s->energy_J += fabs(out->power_W) * dt;
  if (saturated) s->saturated_s += dt;
}

/* One effort: 0 if acceptable, else writes the reason. */
static int check_effort(int port, const char *name, double x, double limit, char *why,
                        unsigned len) {
  if (isnan(x) || isinf(x) || fabs(x) > 10.0 * limit) {
    if (why && len) {
      if (isnan(x))
        snprintf(why, len, "ehs[%d].%s is NaN", port, name);
      else if (isinf(x))
        snprintf(why, len, "ehs[%d].%s is %sinf", port, name, x < 0 ? "-" : "");
      else
        snprintf(why, len, "ehs[%d].%s = %.17g exceeds 10x limit %.17g", port, name, x, limit);
    }
    return -1;
  }
  return 0;
}

int ehs_act_validate(const ehs_act_params *p, const ehs_act_cmd *cmd, int n, char *why,
                     unsigned len) {
  if (why && len) why[0] = '\0';
  for (int k = 0; k < n; k++) {
    if (check_effort(k, "f_y_N", cmd[k].f_y_N, p->f_y_max_N, why, len) ||
        check_effort(k, "tau2_Nm", cmd[k].tau2_Nm, p->tau_max_Nm, why, len) ||
        check_effort(k, "tau3_Nm", cmd[k].tau3_Nm, p->tau_max_Nm, why, len))
      return -1;
  }
  return 0;
}
