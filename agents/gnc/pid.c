/* pid.c — one-axis PID with conditional integration and output clamp (pid.h).
 *
 * Anti-windup: the integrator advances by e dt only when the resulting
 * output is not saturated in the direction of the error (conditional
 * integration: integrating would only push the output further into the
 * limit).  While saturated against the error the integrator still unwinds.
 * Independently |ki * integral| <= i_max always holds.
 */
#include "pid.h"

#include <assert.h>
#include <math.h>

void pid_reset(pid_state *s) {
  s->integral = 0.0;
  s->saturated = 0;
}

/* Clamp the integral so that |ki * integral| <= i_max. */
static double pid_clamp_integral(const pid_params *p, double integral) {
  if (p->ki == 0.0) return integral; /* no integral action: bound irrelevant */
  const double lim = p->i_max / fabs(p->ki);
  if (integral > lim) return lim;
  if (integral < -lim) return -lim;
  return integral;
}

double pid_step(pid_state *s, const pid_params *p, double e, double e_dot, double u_ff, double dt) {
  assert(dt > 0.0);
  assert(p->u_max > 0.0 && p->i_max >= 0.0);
  const double u_pd = p->kp * e + p->kd * e_dot + u_ff;

  const double i_new = pid_clamp_integral(p, s->integral + e * dt);
  double u = u_pd + p->ki * i_new;
  if (fabs(u) > p->u_max && u * e > 0.0) {
    /* Saturated in the direction of the error: freeze the integrator (keep
     * the old value, clamped in case i_max changed). */
    s->integral = pid_clamp_integral(p, s->integral);
    u = u_pd + p->ki * s->integral;
  } else {
    s->integral = i_new;
  }

  s->saturated = fabs(u) > p->u_max;
  if (u > p->u_max) u = p->u_max;
  if (u < -p->u_max) u = -p->u_max;
  return u;
}
