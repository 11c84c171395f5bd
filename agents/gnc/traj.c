/* traj.c — synchronised rest-to-rest pose trajectories (see traj.h).
 *
 * One normalised profile s(t) in [0, 1] drives every axis, so all axes start
 * and stop together.  Position: p = p0 + s (p1 - p0).  Attitude: with
 * dq = q0^-1 (x) q1 taken on the shortest arc and theta = rotvec(dq) =
 * axis * angle (start body axes), q(t) = q0 (x) exp(s theta).  Because the
 * axis is constant, the body rate is w_B = theta * ds/dt, the same vector in
 * the start and in the current reference body axes (a rotation leaves its own
 * axis fixed), and dw_B = theta * d2s/dt2.
 */
#include "traj.h"

#include <assert.h>
#include <math.h>

#include "att.h"

void traj_profile_eval(traj_profile prof, int64_t t0_ns, int64_t T_ns, int64_t t_ns,
                       double *s, double *sd, double *sdd) {
  assert(T_ns > 0);
  if (t_ns <= t0_ns) { /* before the start: at rest at s = 0 */
    *s = 0.0;
    *sd = 0.0;
    *sdd = 0.0;
    return;
  }
  if (t_ns - t0_ns >= T_ns) { /* ended: at rest at s = 1 */
    *s = 1.0;
    *sd = 0.0;
    *sdd = 0.0;
    return;
  }
  /* Elapsed and total time in s; integer ns difference first, so long runs
   * keep their resolution. */
  const double T = (double)T_ns * 1e-9;
  const double t = (double)(t_ns - t0_ns) * 1e-9;
  const double r = T - t; /* time to go, > 0 */
  if (prof == TRAJ_TRIANGULAR) {
    /* a = 4/T^2 for T/2, then -4/T^2: s(T/2) = 1/2, peak ds = 2/T. */
    const double a = 4.0 / (T * T);
    if (2 * (t_ns - t0_ns) < T_ns) {
      *s = 0.5 * a * t * t;
      *sd = a * t;
      *sdd = a;
    } else {
      *s = 1.0 - 0.5 * a * r * r; /* mirror image: exact s -> 1 at the end */
      *sd = a * r;
      *sdd = -a;
    }
    return;
  }
  /* Trapezoidal 1/3-1/3-1/3: a = 4.5/T^2 for T/3 reaches ds = 1.5/T and
   * s(T/3) = 1/4; cruise to s(2T/3) = 3/4; mirror-image deceleration.
   * Phase tests on integer ns (3 (t - t0) vs T) so the boundaries do not
   * depend on rounding. */
  const double a = 4.5 / (T * T);
  const double vmax = 1.5 / T;
  const int64_t e3 = 3 * (t_ns - t0_ns);
  if (e3 < T_ns) {
    *s = 0.5 * a * t * t;
    *sd = a * t;
    *sdd = a;
  } else if (e3 < 2 * T_ns) {
    *s = 0.25 + vmax * (t - T / 3.0);
    *sd = vmax;
    *sdd = 0.0;
  } else {
    *s = 1.0 - 0.5 * a * r * r;
    *sd = a * r;
    *sdd = -a;
  }
}

void traj_eval(const traj_params *p, int64_t t_ns, traj_ref *out) {
  double s, sd, sdd;
  traj_profile_eval(p->profile, p->t0_ns, p->T_ns, t_ns, &s, &sd, &sdd);
  for (int i = 0; i < 3; i++) {
    const double d = p->p1[i] - p->p0[i]; /* [m] LVLH */
    out->p[i] = s >= 1.0 ? p->p1[i] : p->p0[i] + s * d;
    out->v[i] = sd * d;
    out->a[i] = sdd * d;
  }

  double q0[4] = {p->q0[0], p->q0[1], p->q0[2], p->q0[3]};
  double q1[4] = {p->q1[0], p->q1[1], p->q1[2], p->q1[3]};
  att_quat_normalize(q0);
  att_quat_normalize(q1);
  double q0c[4], dq[4], theta[3];
  att_quat_conj(q0, q0c);
  att_quat_mul(q0c, q1, dq);
  att_rotvec_from_quat(dq, theta); /* shortest arc, start body axes [rad] */

  if (s >= 1.0) {
    /* End pose exactly; sign chosen continuous with q0 (x) exp(theta),
     * which is q1 when dq.w >= 0 and -q1 otherwise (same rotation). */
    const double sg = dq[0] < 0.0 ? -1.0 : 1.0;
    for (int i = 0; i < 4; i++) out->q[i] = sg * q1[i];
  } else {
    const double th_s[3] = {s * theta[0], s * theta[1], s * theta[2]};
    double e[4];
    att_quat_from_rotvec(th_s, e);
    att_quat_mul(q0, e, out->q);
    att_quat_normalize(out->q);
  }
  for (int i = 0; i < 3; i++) {
    out->w_B[i] = theta[i] * sd;   /* [rad/s] */
    out->dw_B[i] = theta[i] * sdd; /* [rad/s^2] */
  }
  out->done = (t_ns - p->t0_ns) >= p->T_ns;
}
