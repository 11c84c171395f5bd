/* traj.h — rest-to-rest trajectory generator for a pose (position + attitude).
 *
 * Position moves along the straight line from p0 to p1; attitude rotates
 * about the fixed axis of q0^-1 (x) q1 (slerp, shortest arc).  Both follow
 * the same normalised profile s(t) in [0, 1] over [t0, t0 + T], so all axes
 * start and stop together (synchronised):
 *   trapezoidal: constant acceleration for T/3, cruise for T/3, constant
 *                deceleration for T/3 (peak speed 1.5 d/T, acceleration 4.5 d/T^2);
 *   triangular:  acceleration for T/2, deceleration for T/2 (peak 2 d/T, 4 d/T^2).
 * Before t0 the reference is the start pose at rest, after t0 + T the end pose
 * (docs/guidance.md, "Tasks", profiles).
 */
#ifndef SD_TRAJ_H
#define SD_TRAJ_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum traj_profile { TRAJ_TRAPEZOIDAL = 0, TRAJ_TRIANGULAR = 1 } traj_profile;

typedef struct traj_params {
  double p0[3], p1[3];   /* [m] LVLH, start and end */
  double q0[4], q1[4];   /* attitude LVLH<-B, start and end */
  int64_t t0_ns;         /* start [ns of sim time] */
  int64_t T_ns;          /* duration [ns] > 0 */
  traj_profile profile;
} traj_params;

typedef struct traj_ref {
  double p[3], v[3], a[3];       /* [m], [m/s], [m/s^2] LVLH */
  double q[4];                   /* attitude LVLH<-B */
  double w_B[3], dw_B[3];        /* [rad/s], [rad/s^2] reference body rate and its
                                    derivative, body axes (of the reference attitude) */
  int done;                      /* 1 once t >= t0 + T */
} traj_ref;

/* Normalised profile: s, ds/dt [1/s], d2s/dt2 [1/s^2] at time t_ns. */
void traj_profile_eval(traj_profile prof, int64_t t0_ns, int64_t T_ns, int64_t t_ns,
                       double *s, double *sd, double *sdd);
void traj_eval(const traj_params *p, int64_t t_ns, traj_ref *out);

#ifdef __cplusplus
}
#endif
#endif
