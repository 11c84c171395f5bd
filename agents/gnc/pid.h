/* pid.h — one-axis PID with derivative on measurement-free error rate input,
 * integrator clamping (anti-windup) and output saturation.
 *
 *   u = kp e + ki \int e dt + kd e_dot,   |u| <= u_max
 * The caller passes the error rate e_dot (e.g. from a velocity estimate),
 * so no numerical differentiation is needed.  The integrator freezes while
 * the output is saturated in the direction of the error (conditional
 * integration), and is clamped to |ki * integral| <= i_max.
 */
#ifndef SD_PID_H
#define SD_PID_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pid_params {
  double kp, ki, kd;   /* gains, units of u per unit of e, e*s, e/s */
  double i_max;        /* >= 0, bound on |ki * integral| [units of u] */
  double u_max;        /* > 0, output bound [units of u] */
} pid_params;

typedef struct pid_state {
  double integral;     /* \int e dt */
  int saturated;       /* 1 when the last output was clamped */
} pid_state;

void pid_reset(pid_state *s);
/* dt [s] > 0; u_ff is a feed-forward added before saturation. */
double pid_step(pid_state *s, const pid_params *p, double e, double e_dot, double u_ff, double dt);

#ifdef __cplusplus
}
#endif
#endif
