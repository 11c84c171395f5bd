/* ctrl.h — pose controller of one cubesat: position PID per LVLH axis with
 * feed-forward m a_ref; attitude PID per body axis on the rotation-vector
 * error with feed-forward I dw_ref + w x I w.  Outputs are body-frame force
 * and torque commands, each axis kept within the actuator limits (the
 * controller never asks for more than the hardware gives).  Gains, limits
 * and the latched case: docs/physics.md, "Pose control"; formation keeping
 * (ctrl_keep_*): docs/guidance.md, "Formation keeping".
 */
#ifndef SD_CTRL_H
#define SD_CTRL_H

#include "pid.h"
#include "traj.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes of the functions that can fail: 0 ok, negative error. */
#define CTRL_ERRNO_MAP(X)                                                        \
  X(CTRL_OK, 0, "ok")                                                            \
  X(CTRL_EINVAL, -1, "invalid argument (NULL, a count or limit out of range, not finite)")

typedef enum ctrl_err {
#define CTRL_ENUM_(name, val, str) name = (val),
  CTRL_ERRNO_MAP(CTRL_ENUM_)
#undef CTRL_ENUM_
} ctrl_err;

/* Text of a return code; "unknown ctrl error" for anything else. */
const char *ctrl_strerror(int err);

typedef struct ctrl_params {
  double mass_kg;            /* cubesat mass incl. folded EHS */
  double I_B[3][3];          /* [kg m^2] about the COM, body axes */
  double thrust_max_N;       /* per body axis */
  double torque_max_Nm;      /* per body axis */
  pid_params pos;            /* gains per LVLH axis, u in [N] */
  pid_params att;            /* gains per body axis, u in [N m] */
  double n_radps;            /* [rad/s] rate of the LVLH frame about its z (the orbit's mean
                                motion; 0 default, no orbit): the attitude reference is
                                LVLH-relative, the measured rate inertial, so the reference
                                rate gets R_BL (0, 0, n) -- without it the rate loop would
                                pull every bus toward inertial rest, a steady torque kd n that
                                a latched structure's huge inertia turns into wheel momentum */
  double band_k;             /* width of the position loop's noise band in sigmas of the
                                estimate (ctrl_step, "noise band").  Default 2; 0 turns the
                                band off.  Raise it and less propellant goes on the
                                estimate's noise, but the bus may rest further (up to
                                band_k sigma of the PD error) from its reference; >= 0 */
  double band_max_m;         /* [m] the band's widest: the precision the pose being flown
                                needs (fsw.c: the goto's tolerance / (2 sqrt 3)).  Default
                                INFINITY (the estimate's band alone); > 0 */
} ctrl_params;

typedef struct ctrl_state {
  pid_state pos[3], att[3];
} ctrl_state;

/* The measured (or estimated) state of the bus frame origin, and the
 * estimate's 1-sigma per LVLH axis (its covariance's diagonal, square-rooted):
 * 0 for an exact measurement (truth navigation), which leaves the position
 * loop linear and its commands exactly those without the band. */
typedef struct ctrl_meas {
  double r[3], v[3];      /* [m], [m/s] LVLH */
  double q[4];            /* LVLH<-B */
  double w_B[3];          /* [rad/s] body rate w.r.t. inertial, body axes */
  double sigma_r_m[3];    /* [m] 1-sigma of r per LVLH axis, >= 0 */
  double sigma_v_mps[3];  /* [m/s] 1-sigma of v per LVLH axis, >= 0 */
  /* Optionally a second estimate of the same state, judged from other
   * bodies (the formation-relative estimate's partner part, formest.h),
   * weighted w_rel in [0, 1]: the position loop then acts on (1 - w_rel)
   * times its error on (r, v) plus w_rel times its error on (r_rel,
   * v_rel), each error given its own noise band (ctrl_step).  The noises
   * of the two are separate: a band on the second alone answers its
   * noise while the first, unbanded (sigmas 0), still holds what only it
   * knows.  w_rel = 0: none (the other fields unread). */
  double w_rel;
  double r_rel[3], v_rel[3];     /* [m], [m/s] LVLH */
  double sigma_rel_r_m[3];       /* [m] 1-sigma of r_rel per LVLH axis, >= 0 */
  double sigma_rel_v_mps[3];     /* [m/s] the same of v_rel */
} ctrl_meas;

typedef struct ctrl_out {
  double force_B[3];      /* [N] body axes, |.| <= thrust_max_N per axis */
  double torque_B[3];     /* [N m] body axes, |.| <= torque_max_Nm per axis */
} ctrl_out;

/* Default gains for a bus of the given mass and inertia at control rate hz:
 * position natural frequency 0.05 rad/s (mass), attitude 0.3 rad/s (largest
 * diagonal inertia), critically damped, ki = kp wn / 10, |ki integral| <= 20 %
 * of the limit; the PID's own clamp u_max = sqrt(3) x the per-axis limit (the
 * direction-keeping vector limit in ctrl_step does the limiting).  Stable with
 * one tick of command latency at 10 Hz (ctrl.c has the phase-margin argument);
 * at low control_hz the bandwidth is reduced to keep the delay phase loss
 * <= 20 deg.  The noise band: band_k = 2, band_max_m = INFINITY. */
void ctrl_default_params(ctrl_params *p, double mass_kg, const double I_B[3][3],
                         double thrust_max_N, double torque_max_Nm, double control_hz);
void ctrl_reset(ctrl_state *s);
/* One control step.  Position: the PD error s = e + (kd/kp) e_dot of each
 * LVLH axis is given a dead zone of band_k times its sigma from the
 * estimate's (sigma_r, sigma_v), at most band_max_m; the loop acts on the
 * part of s beyond it (docs/physics.md, "Pose control").  Zero sigmas: the
 * linear PID. */
void ctrl_step(ctrl_state *s, const ctrl_params *p, const traj_ref *ref,
               const ctrl_meas *m, double dt, ctrl_out *out);

/* Formation keeping of a latched structure flown as one body (guid.h KEEP;
 * docs/guidance.md, "Formation keeping").  Every member i applies its own mass times
 *     a_i = a_c + w^2 (c + d_i - r_i) + 2 zeta w (cd - v_i)
 *     a_c = -w^2 (c - c_ref) - 2 zeta w cd - (3 n^2 c_x + 2 n cd_y, -2 n cd_x, -n^2 c_z)
 * with c, cd the structure's centre of mass [m, m/s LVLH] (all members'
 * broadcasts), r_i, v_i the member's own estimate and d_i = r_i - c when
 * keeping began.  a_c is the same for every member, so the latches carry
 * no load from it: it holds the centre at c_ref at rest in
 * Clohessy-Wiltshire relative motion (docs/physics.md, "Orbit and gravity
 * gradient"), its last term
 * cancelling the CW terms of c (none at an along-track c_ref at rest).
 * The second and third terms sum to zero over the members (sum m_i d_i =
 * 0): a pure torque with the structure's lever arms, holding its
 * orientation in LVLH as it was when keeping began -- a bus's wheels are
 * designed for the bus's inertia, 10^4 times smaller than a 10 m ring's.
 * For a rigid structure on its template both vanish. */
typedef struct ctrl_keep_params {
  double w_radps;  /* [rad/s] natural frequency of both loops.  Default 2 pi / 600 s (a tenth
                      of the orbit's period at 500 km: slow, so the thrusters only take out
                      what the assembly left in the structure's motion) */
  double zeta;     /* damping ratio.  Default 1 */
  double n_radps;  /* [rad/s] mean motion of the reference orbit, >= 0 (0: free space) */
  /* momentum dumping (ctrl_keep_dump_torque, ctrl_keep_alloc) */
  double dump_T_s;     /* [s] time constant of the dumping law tau = -H / T.  Default 60 s.
                          Where the keeping template and the wheels disagree on the attitude by
                          dth the momentum settles at T K_t dth (K_t the template's stiffness,
                          docs/guidance.md): shorter holds less; below about 15 s (a 10 m ring
                          of 37 kg members) the loop of wheels, template and dumping loses its
                          damping */
  double dump_f_max_N; /* [N] largest dumping force of one member (2-norm, so within every body
                          axis's limit).  Default 0.01 N; the flight software sets a tenth of
                          the vehicle's per-axis thrust */
  double share_T_s;    /* [s] time constant of the sharing law (ctrl_keep_share_torque).
                          Default 200 s */
  double dump_sv_min;  /* smallest eigenvalue of the structure's lever-arm matrix J (below),
                          relative to its largest, that still takes torque: about a direction
                          the members cannot turn the structure (their line, for a pair) no
                          torque is asked.  Default 1e-6 */
} ctrl_keep_params;

void ctrl_keep_default_params(ctrl_keep_params *p, double n_radps);
/* The centre's thrust acceleration a_c [m/s^2] LVLH (above). */
void ctrl_keep_accel(const ctrl_keep_params *p, const double c[3], const double cd[3], const double c_ref[3],
                     double a_L[3]);
/* A member's thrust acceleration a_i [m/s^2] LVLH (above): a_c plus the
 * template terms for its estimate r, v [m, m/s] and its place d [m]. */
void ctrl_keep_member_accel(const ctrl_keep_params *p, const double c[3], const double cd[3],
                            const double c_ref[3], const double r[3], const double v[3], const double d[3],
                            double a_L[3]);

/* Momentum dumping of a kept structure (docs/guidance.md, "Formation
 * keeping").  The wheels of the members hold the structure's attitude, so
 * an external torque on the structure goes into their sum H [N m s]
 * (LVLH): dH/dt = tau.  The dumping law asks tau = -H / dump_T_s; the
 * members' thrusters, at lever arms from the structure's centre, make it
 * as forces that sum to zero (no net force: the centre's motion is not
 * disturbed). */
void ctrl_keep_dump_torque(const ctrl_keep_params *p, const double H_L[3], double tau_L[3]);

/* Sharing the momentum among the members: the buses' attitude loops also
 * trade momentum through the structure (each holds its own anchor, and the
 * latched ring flexes), so one wheel can fill while another empties and
 * their sum stays.  Each member adds to its attitude torque
 *     tau_i = (h_i - H / n) / share_T_s      [N m] LVLH
 * (h_i its wheels' momentum in LVLH, H the members' sum): the wheel then
 * takes dh_i/dt = -tau_i toward the mean, and sum tau_i = 0, so the
 * structure feels no net torque from it. */
void ctrl_keep_share_torque(const ctrl_keep_params *p, const double h_L[3], const double H_L[3], int n,
                            double tau_L[3]);

/* The least-norm allocation of a torque tau [N m] over n >= 1 members at
 * r[i] [m] (any common origin; LVLH): the forces F[i] [N] minimising
 * sum |F_i|^2 subject to sum F_i = 0 and sum r_i x F_i = tau.  Its solution
 * is F_i = mu x e_i with e_i = r_i - (mean of the r_i) and J mu = tau,
 * J = sum (|e_i|^2 I - e_i e_i^T) (the members' lever-arm matrix, unit
 * masses about their centroid); a zero-sum force set makes the same torque
 * about every point, so only the members' relative geometry matters.
 * About an eigenvector of J with an eigenvalue below dump_sv_min of the
 * largest the members cannot turn the structure: that part of tau is not
 * asked.  When a member's |F_i| would exceed dump_f_max_N every force is
 * scaled by the same factor (the sums keep their shape and the torque its
 * direction).  The torque made is tau_out (NULL: not wanted); the function
 * is a pure function of its inputs, so every member that computes it from
 * the same broadcasts gets the same forces bit for bit.  0, or CTRL_EINVAL
 * (a NULL array, n < 1, a non-finite input, dump_f_max_N <= 0). */
int ctrl_keep_alloc(const ctrl_keep_params *p, const double (*r)[3], int n, const double tau[3], double (*F)[3],
                    double tau_out[3]);

/* The same allocation over the live members only (live[i] != 0; the others
 * get F_i = 0: a member whose thrusters are dead or stuck), with a net
 * force: the least-norm F_i with sum F_i = F_net [N] and sum r_i x F_i = tau
 * [N m] about the origin of r.  Its solution is F_i = F_net / n_live +
 * mu x e_i, e_i about the live members' centroid g and J mu = tau - g x
 * F_net (the net force shared evenly, the torque about g as above).  The
 * forces are scaled by one factor when a member's |F_i| would exceed
 * f_max_N.  F_out and tau_out (NULL: not wanted) the force and the torque
 * about the origin made.  0, or CTRL_EINVAL (as above, live or F_net NULL,
 * no live member, f_max_N <= 0).  With every member live and F_net zero the
 * forces are ctrl_keep_alloc's at f_max_N = dump_f_max_N. */
int ctrl_keep_alloc_live(const ctrl_keep_params *p, const double (*r)[3], const int *live, int n,
                         const double F_net[3], const double tau[3], double f_max_N, double (*F)[3], double F_out[3],
                         double tau_out[3]);

#ifdef __cplusplus
}
#endif
#endif
