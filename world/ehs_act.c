/* ehs_act.c — EHS joint drives of one port: saturation, friction, brake,
 * accounting (ehs_act.h).
 *
 * Order inside ehs_act_step: the bar position y from the measured extension
 * (inverse of paper eq. 1, x clamped into the stroke so a hair past an end
 * stop still maps); the bar rate y_dot = x_dot / (dx/dy); the requests
 * (cmd, or the brake's -K q_dot when braked); saturation per drive; the
 * generalized efforts handed to the physics (drive + friction); the
 * accounting.
 *
 * Friction.  On the bar -c_y y_dot; by virtual work (F_x dx = F_y dy) it
 * acts on the extension as F_x = -c_y y_dot / (dx/dy) = -c_y (dy/dx)^2 x_dot,
 * so its power F_x x_dot equals the bar's -c_y y_dot^2 exactly.  On J2/J3
 * -c_q q_dot.
 *
 * Brake gains.  Bullet applies joint efforts explicitly (from the state at
 * the start of the step), so a damping effort -K q_dot on a coordinate of
 * effective mass m gives q_dot <- (1 - K dt / m) q_dot per step: stable for
 * K < 2 m / dt, monotone (no sign flip) for K <= m / dt.  We take half the
 * monotone bound against a lower bound of the effective mass:
 *   J2/J3: the boom about C with everything folded and the head/housing
 *          ignored, I_min = m_tip (x_f/2)^2 + m_links x_f^2 / 12 (x_f the
 *          folded extension; about 6.4e-3 kg m^2 for Table I), which bounds
 *          J2's folded inertia from below, and J3 carries more;
 *          K_q = 0.5 I_min / dt  (0.64 N m s/rad at 200 Hz);
 *   J1:    the extension's effective mass m_x = m_tip + m_links
 *          (1/3 - 1/(12 k^2)) >= m_tip + m_links / 4 (k = 1 segments, the
 *          smallest), K_x = 0.5 (m_tip + m_links / 4) / dt along x; the
 *          bar's gain K_y acts on x as K_y (dy/dx)^2, largest where |dx/dy|
 *          is smallest (y_min, deployed), so K_y = K_x (dx/dy)^2 at y_min
 *          keeps K_y (dy/dx)^2 <= K_x along the whole stroke.
 * The bus's reaction lowers each effective mass only by the ratio of boom to
 * bus inertia (a few per cent for a 27.7 kg bus); the factor 0.5 covers it.
 * Near the folded end (dy/dx)^2 ~ 1e-6: the bar cannot brake the extension
 * there (NOTES.md, "almost no extension authority"); the end stop does.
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
  const ehs_geom *g = &p->geom;
  const double xf = ehs_x_folded(g);
  const double I_min = g->m_tip * 0.25 * xf * xf + g->m_links * xf * xf / 12.0;
  p->brake_k_q = 0.5 * I_min / dt_s;
  const double m_x_min = g->m_tip + 0.25 * g->m_links;
  const double k_x = 0.5 * m_x_min / dt_s;
  const double dxdy_min = ehs_dxdy(g, g->y_min);
  p->brake_k_y = k_x * dxdy_min * dxdy_min;
}

void ehs_act_reset(ehs_act_state *s) { memset(s, 0, sizeof *s); }

void ehs_act_step(ehs_act_state *s, const ehs_act_params *p, const ehs_act_cmd *cmd,
                  const ehs_act_joint *j, double dt, ehs_act_out *out) {
  const ehs_geom *g = &p->geom;
  /* bar position and Jacobian: x clamped into [x(y_max), x(y_min)] */
  const double x_lo = ehs_x_of_y(g, g->y_max), x_hi = ehs_x_of_y(g, g->y_min);
  const double x = j->x < x_lo ? x_lo : (j->x > x_hi ? x_hi : j->x);
  double y = g->y_max;
  if (ehs_y_of_x(g, x, &y) != 0) y = g->y_max; /* only for a NaN x */
  if (y < g->y_min) y = g->y_min;
  if (y > g->y_max) y = g->y_max;
  const double dxdy = ehs_dxdy(g, y); /* < 0 inside the stroke */
  const double y_dot = j->xd / dxdy;

  double f_req, t2_req, t3_req;
  if (cmd->braked) {
    f_req = -p->brake_k_y * y_dot;
    t2_req = -p->brake_k_q * j->q2d;
    t3_req = -p->brake_k_q * j->q3d;
  } else {
    f_req = cmd->f_y_N;
    t2_req = cmd->tau2_Nm;
    t3_req = cmd->tau3_Nm;
  }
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
