/* orbit.h — relative motion about a circular reference orbit: the CW field
 * and gravity-gradient torque, the I <-> LVLH frames, the CW propagations and
 * two-impulse targeting (docs/physics.md, "Orbit": frames, derivation,
 * constants).
 *
 * Scenario key `orbit: none | {model: cw, altitude_km}` (default none; with
 * cw, altitude 500 km).  cw: Clohessy-Wiltshire (Hill) relative motion plus
 * the gravity-gradient torque; none: free space, every conversion the
 * identity (bit for bit).
 *
 * Frames.  I: non-rotating, centred on the chief, aligned with LVLH at t = 0
 * (the world simulates in I).  L: LVLH, x radial out, y along-track, z orbit
 * normal, turning about z at +n: R_IL(t) = Rz(n t), o_I(t) = (cos nt, sin nt,
 * 0) the chief's radial unit vector.  Velocities in L are d/dt of the LVLH
 * position: r_L = R_LI r_I, v_L = R_LI (v_I - omega x r_I), omega = n z; at
 * t = 0 positions and attitudes coincide but velocities do not (scenario
 * velocities are LVLH: orbit_v_I_from_L).  Attitudes q_LB = q_LI (x) q_IB
 * (Hamilton, scalar first); the body rate (gyro) is the same in both.
 *
 * Dynamics: a_I(r_I, t) = -n^2 [r_I - 3 (o_I . r_I) o_I], in L the CW
 * equations x'' - 3n^2 x - 2n y' = f_x/m, y'' + 2n x' = f_y/m,
 * z'' + n^2 z = f_z/m; torque about the centre of mass tau_B = 3 n^2 o_B x
 * (I_B o_B).  n = sqrt(mu / a^3), a = R_E + altitude (500 km: n =
 * 1.10678e-3 rad/s, period 94.62 min).
 *
 * Pure functions of (params, time, inputs): no orbit_state, no step.  Time
 * is sim time in seconds (t_s = t_ns * 1e-9).  Outputs may alias inputs.  No
 * allocation.  The checked functions return 0 or a negative orbit_err and
 * leave the outputs unchanged on error.
 */
#ifndef SD_ORBIT_H
#define SD_ORBIT_H

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define ORBIT_ERRNO_MAP(X)                                                          \
  X(ORBIT_OK, 0, "ok")                                                              \
  X(ORBIT_EINVAL, -1, "invalid argument (null pointer)")                            \
  X(ORBIT_EMODEL, -2, "unknown orbit model (expected none or cw)")                  \
  X(ORBIT_EALTITUDE, -3, "altitude_km not finite or outside [150, 40000] km")       \
  X(ORBIT_ENONFINITE, -4, "an input is NaN or infinite")                            \
  X(ORBIT_EMOTION, -5, "mean motion n not finite and >= 0")                         \
  X(ORBIT_EQUAT, -6, "attitude not a unit quaternion / rotation matrix (1e-6)")     \
  X(ORBIT_EINERTIA, -7, "inertia tensor not finite and symmetric")                  \
  X(ORBIT_ETIME, -8, "transfer time T_s not finite and > 0")                        \
  X(ORBIT_ESINGULAR, -9, "CW transfer singular at this T (n T a multiple of pi or 2 pi)")

typedef enum orbit_err {
#define ORBIT_ENUM_(name, val, str) name = (val),
  ORBIT_ERRNO_MAP(ORBIT_ENUM_)
#undef ORBIT_ENUM_
} orbit_err;

/* Text of a return code; "unknown orbit error" for anything else. */
const char *orbit_strerror(int err);

#define ORBIT_MU_M3PS2 3.986004418e14 /* [m^3/s^2] WGS 84 Earth GM incl. atmosphere (NIMA
                                         TR8350.2 table 3.1; = IERS Conventions 2010) */
#define ORBIT_R_EARTH_M 6378137.0     /* [m] WGS 84 / GRS 80 equatorial radius */
/* Accepted altitudes [km]: below ~150 km drag ends a circular orbit within
 * hours; 40000 km is just above GEO (35786 km).  The scenario parser may
 * include these to check `orbit.altitude_km` with the same bounds. */
#define ORBIT_ALT_MIN_KM 150.0
#define ORBIT_ALT_MAX_KM 40000.0
/* Tolerance of |q| - 1 and of R^T R - 1 for attitude inputs. */
#define ORBIT_UNIT_TOL 1e-6
/* orbit_cw_transfer: a plane's targeting matrix is singular when its
 * determinant, normalised by its free-space value (T^2 in plane, T out of
 * plane), is below this (dv would be >~1e9 times the free-space dv). */
#define ORBIT_CW_SINGULAR_TOL 1e-9

typedef enum orbit_model {
  ORBIT_NONE = 0, /* free space: LVLH is inertial, no field, no torque (default) */
  ORBIT_CW = 1    /* Clohessy-Wiltshire + gravity-gradient torque */
} orbit_model;

typedef struct orbit_params {
  orbit_model model;    /* default ORBIT_NONE */
  double altitude_km;   /* [km] circular reference orbit above R_E; default 500 */
  double mu_m3ps2;      /* [m^3/s^2] ORBIT_MU_M3PS2 */
  double r_earth_m;     /* [m] ORBIT_R_EARTH_M */
  double a_m;           /* [m] orbit radius R_E + altitude (derived) */
  double n_radps;       /* [rad/s] mean motion sqrt(mu/a^3); 0 with ORBIT_NONE (derived) */
} orbit_params;

/* Model none, altitude 500 km (a_m filled, n_radps 0). */
void orbit_default_params(orbit_params *p);
/* Fill p for `orbit: {model, altitude_km}`.  ORBIT_EMODEL, ORBIT_EALTITUDE
 * (not finite, or outside [ORBIT_ALT_MIN_KM, ORBIT_ALT_MAX_KM]; checked for
 * both models so a scenario means the same whatever the model), ORBIT_EINVAL. */
int orbit_params_init(orbit_params *p, orbit_model model, double altitude_km);
/* Period 2 pi / n [s]; +inf for model none; NaN for p == NULL. */
double orbit_period_s(const orbit_params *p);

/* ---- reference orbit and frames (all take params + t_s) ---------------- */

/* Chief's radial unit vector in I at t: (cos nt, sin nt, 0); (1,0,0) for none. */
int orbit_radial_I(const orbit_params *p, double t_s, double o_I[3]);
/* R_LI(t) (row-major; v_L = R_LI v_I) and q_LI(t) (Hamilton, w first). */
int orbit_R_LI(const orbit_params *p, double t_s, double R_LI[3][3]);
int orbit_q_LI(const orbit_params *p, double t_s, double q_LI[4]);

/* Field acceleration [m/s^2] in I at r_I [m] (I): -n^2 [r - 3 (o.r) o];
 * zero for model none.  Per body/link, at its centre of mass, every step. */
int orbit_accel_I(const orbit_params *p, double t_s, const double r_I[3], double a_I[3]);

/* Gravity-gradient torque [N m] about the centre of mass, body axes:
 * tau_B = 3 n^2 o_B x (I_B o_B), o_B = R_IB^T o_I(t); I_B [kg m^2] about the
 * COM in body axes (symmetric).  q_IB / R_IB rotate body vectors into I
 * (R_IB row-major).  Zero for model none. */
int orbit_gg_torque_q(const orbit_params *p, double t_s, const double q_IB[4],
                      const double I_B[3][3], double tau_B[3]);
int orbit_gg_torque_R(const orbit_params *p, double t_s, const double R_IB[3][3],
                      const double I_B[3][3], double tau_B[3]);

/* The field at one time for many bodies (the world's every link, every
 * step): orbit_field_at evaluates o_I(t) once; orbit_field_accel and
 * orbit_field_gg_torque then give bit for bit what orbit_accel_I and
 * orbit_gg_torque_R give at that time (zero for model none), without the
 * per-call cos/sin and argument checks -- the caller's inputs must be
 * finite, R_IB a rotation and I_B symmetric (what those check). */
typedef struct orbit_field {
  int cw;            /* 1: model cw; 0: none (zero field) */
  double n_radps;    /* [rad/s] mean motion */
  double o_I[3];     /* the chief's radial unit vector in I at t */
} orbit_field;
int orbit_field_at(const orbit_params *p, double t_s, orbit_field *f);
void orbit_field_accel(const orbit_field *f, const double r_I[3], double a_I[3]);
void orbit_field_gg_torque(const orbit_field *f, const double R_IB[3][3], const double I_B[3][3],
                           double tau_B[3]);

/* I -> L and back.  Velocity conversions need the position too. */
int orbit_r_L_from_I(const orbit_params *p, double t_s, const double r_I[3], double r_L[3]);
int orbit_v_L_from_I(const orbit_params *p, double t_s, const double r_I[3], const double v_I[3],
                     double v_L[3]);
int orbit_q_LB_from_IB(const orbit_params *p, double t_s, const double q_IB[4], double q_LB[4]);
int orbit_r_I_from_L(const orbit_params *p, double t_s, const double r_L[3], double r_I[3]);
int orbit_v_I_from_L(const orbit_params *p, double t_s, const double r_L[3], const double v_L[3],
                     double v_I[3]);
int orbit_q_IB_from_LB(const orbit_params *p, double t_s, const double q_LB[4], double q_IB[4]);

/* ---- CW relative motion in LVLH (for tests, guidance and planning) -----
 * State x = (x, y, z, vx, vy, vz) [m, m/s] in L; n [rad/s] >= 0 (n = 0 is
 * free space: straight lines).  t may be negative (backwards). */

/* Unforced apparent acceleration in L: (3n^2 x + 2n vy, -2n vx, -n^2 z). */
int orbit_cw_accel_L(double n_radps, const double r_L[3], const double v_L[3], double a_L[3]);
/* State transition matrix (row-major), x(t) = Phi(t) x(0), closed form:
 *   x = (4-3c) x0 + s/n vx0 + 2(1-c)/n vy0
 *   y = 6(s - nt) x0 + y0 - 2(1-c)/n vx0 + (4s - 3nt)/n vy0
 *   z = c z0 + s/n vz0
 *   vx = 3n s x0 + c vx0 + 2s vy0,  vy = -6n(1-c) x0 - 2s vx0 + (4c-3) vy0
 *   vz = -n s z0 + c vz0            (c = cos nt, s = sin nt). */
int orbit_cw_stm(double n_radps, double t_s, double Phi[6][6]);
/* x_out = Phi(t) x0 (x_out may alias x0). */
int orbit_cw_propagate(double n_radps, double t_s, const double x0[6], double x_out[6]);
/* Forced CW: x_out = x(t) from x0 with the thrust acceleration u_mps2 [m/s^2]
 * (L) held constant over t, x'' = 3n^2 x + 2n y' + u_x, y'' = -2n x' + u_y,
 * z'' = -n^2 z + u_z: the state transition matrix above and its integral
 * against u, written with sin(a)/a, (1 - cos a)/a^2, (a - sin a)/a^3
 * (a = n t, series near 0) so that n = 0 is the double integrator.  The one
 * zero-order-hold propagation of the planner's check and the transit's
 * reference.  Unchecked, like orbit_field_accel (called for every sample of
 * a plan): n_radps >= 0 and finite inputs are the caller's to ensure; a
 * non-finite input gives a non-finite output.  x_out may alias x0. */
void orbit_cw_propagate_forced(double n_radps, double t_s, const double x0[6],
                               const double u_mps2[3], double x_out[6]);

/* Two-impulse CW transfer from x0 to xf in time T_s: dv0 at t = 0, dv1 at T.
 * Phi_rv dv0' = r_f - Phi_rr r_0 (v0' = v0 + dv0), dv1 = v_f - (Phi_vr r_0 +
 * Phi_vv v0').  In-plane (x, y) and out-of-plane (z) planes are solved
 * apart; a plane whose matrix is singular (n T = 2 pi k in plane, n T = pi k
 * out of plane) gives ORBIT_ESINGULAR, unless all four of its boundary
 * values (position and velocity at both ends) are exactly zero, when its dv
 * is zero.  It is the unique two-impulse solution for this T, not a
 * fuel-optimal one over T. */
typedef struct orbit_cw_transfer {
  double dv0_L[3];     /* [m/s] impulse at t = 0, LVLH */
  double dv1_L[3];     /* [m/s] impulse at t = T, LVLH */
  double dv_total_mps; /* [m/s] |dv0| + |dv1| */
} orbit_cw_transfer;
int orbit_cw_transfer2(double n_radps, double T_s, const double x0[6], const double xf[6],
                       orbit_cw_transfer *out);

#ifdef __cplusplus
}
#endif
#endif
