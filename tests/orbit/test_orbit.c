/* test_orbit.c — orbit module (orbit.h) against physics: known orbit
 * figures, an inertial RK4 integration of the field, the CW ODE and its
 * invariants, the forced CW propagation against an RK4 integration and
 * closed forms, frame kinematics by finite differences, point-mass brute
 * force for the gravity-gradient torque and exact inverse-square gravity for
 * the field, and hand-solved CW transfers.
 */
#include "orbit.h"
#include "sd_test.h"

#include <float.h>
#include <stdint.h>

/* ---- independent helpers (not the module's) ------------------------------ */

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double nrm3(const double a[3]) { return sqrt(dot3(a, a)); }
static void crs3(const double a[3], const double b[3], double o[3]) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}
static double dist3(const double a[3], const double b[3]) {
  double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return nrm3(d);
}
/* rotation matrix (v_out = R v) of a unit Hamilton quaternion (w, x, y, z) */
static void dcm(const double q[4], double R[3][3]) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0][0] = w * w + x * x - y * y - z * z;
  R[0][1] = 2 * (x * y - w * z);
  R[0][2] = 2 * (x * z + w * y);
  R[1][0] = 2 * (x * y + w * z);
  R[1][1] = w * w - x * x + y * y - z * z;
  R[1][2] = 2 * (y * z - w * x);
  R[2][0] = 2 * (x * z - w * y);
  R[2][1] = 2 * (y * z + w * x);
  R[2][2] = w * w - x * x - y * y + z * z;
}
static void matvec(const double R[3][3], const double v[3], double o[3]) {
  for (int i = 0; i < 3; i++) o[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}
static void axis_angle(const double ax[3], double ang, double q[4]) {
  double k = nrm3(ax), s = sin(0.5 * ang);
  q[0] = cos(0.5 * ang);
  for (int i = 0; i < 3; i++) q[1 + i] = s * ax[i] / k;
}
/* deterministic uniform in [-1, 1) (splitmix64, explicit seed) */
static double urand(uint64_t *st) {
  uint64_t z = (*st += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * 0x1.0p-52 - 1.0;
}

static orbit_params cw500(void) {
  orbit_params p;
  int r = orbit_params_init(&p, ORBIT_CW, 500.0);
  SD_CHECK(r == ORBIT_OK);
  return p;
}

/* ---- parameters ---------------------------------------------------------- */

/* n and period at 500 km against the known 1.107e-3 rad/s and 94.6 min (the
 * figures are quoted to 4 and 3 digits: half a unit of the last digit); and
 * the constants against an independent fact: at the GEO altitude 35786 km
 * the period is one sidereal day, 86164.09 s. */
static void mean_motion_500km(void) {
  orbit_params p = cw500();
  double T = orbit_period_s(&p);
  printf("500 km: a = %.3f km, n = %.6e rad/s, T = %.3f s = %.4f min\n", p.a_m * 1e-3, p.n_radps, T,
         T / 60.0);
  SD_CHECK_NEAR(p.n_radps, 1.107e-3, 0.0005e-3);
  SD_CHECK_NEAR(T / 60.0, 94.6, 0.05);
  SD_CHECK_NEAR(p.a_m, 6878137.0, 1e-6);
  SD_CHECK(p.mu_m3ps2 == 3.986004418e14 && p.r_earth_m == 6378137.0);
  orbit_params g;
  SD_CHECK(orbit_params_init(&g, ORBIT_CW, 35786.0) == ORBIT_OK);
  printf("GEO 35786 km: T = %.2f s (sidereal day 86164.09 s)\n", orbit_period_s(&g));
  SD_CHECK_NEAR(orbit_period_s(&g), 86164.09, 2.0); /* GEO altitude quoted to 1 km: dT = 3.1 s/km */
  /* model none: no motion, infinite period */
  orbit_params z;
  SD_CHECK(orbit_params_init(&z, ORBIT_NONE, 500.0) == ORBIT_OK);
  SD_CHECK(z.n_radps == 0.0 && isinf(orbit_period_s(&z)));
  orbit_default_params(&z);
  SD_CHECK(z.model == ORBIT_NONE && z.altitude_km == 500.0 && z.n_radps == 0.0);
}

static void params_errors(void) {
  orbit_params p = cw500(), q = p;
  SD_CHECK(orbit_params_init(NULL, ORBIT_CW, 500.0) == ORBIT_EINVAL);
  SD_CHECK(orbit_params_init(&q, (orbit_model)7, 500.0) == ORBIT_EMODEL);
  const double bad[] = {NAN, INFINITY, -INFINITY, 0.0, -500.0, 149.9, 40000.1, 1e9};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    SD_CHECK(orbit_params_init(&q, ORBIT_CW, bad[i]) == ORBIT_EALTITUDE);
    SD_CHECK(orbit_params_init(&q, ORBIT_NONE, bad[i]) == ORBIT_EALTITUDE);
  }
  SD_CHECK(memcmp(&p, &q, sizeof p) == 0); /* left unchanged on error */
  SD_CHECK(orbit_params_init(&q, ORBIT_CW, 150.0) == ORBIT_OK);
  SD_CHECK(orbit_params_init(&q, ORBIT_CW, 40000.0) == ORBIT_OK);
  SD_CHECK(isnan(orbit_period_s(NULL)));
  SD_CHECK(strcmp(orbit_strerror(ORBIT_EALTITUDE), "altitude_km not finite or outside [150, 40000] km") == 0);
  SD_CHECK(strcmp(orbit_strerror(ORBIT_OK), "ok") == 0);
  SD_CHECK(strcmp(orbit_strerror(-999), "unknown orbit error") == 0);
}

/* ---- inertial RK4 against the CW closed form ------------------------------ */

static void deriv(const orbit_params *p, double t, const double s[6], double d[6]) {
  double a[3];
  int r = orbit_accel_I(p, t, s, a);
  (void)r;
  d[0] = s[3];
  d[1] = s[4];
  d[2] = s[5];
  d[3] = a[0];
  d[4] = a[1];
  d[5] = a[2];
}

/* Integrate from the LVLH state x0 (converted to I at t = 0) for `steps`
 * RK4 steps of h, convert back to LVLH at the end. */
static void rk4_inertial(const orbit_params *p, const double x0[6], double h, long steps,
                         double x_L[6]) {
  double s[6], k1[6], k2[6], k3[6], k4[6], tmp[6];
  SD_CHECK(orbit_r_I_from_L(p, 0.0, x0, s) == ORBIT_OK);
  SD_CHECK(orbit_v_I_from_L(p, 0.0, x0, x0 + 3, s + 3) == ORBIT_OK);
  for (long k = 0; k < steps; k++) {
    double t = (double)k * h;
    deriv(p, t, s, k1);
    for (int i = 0; i < 6; i++) tmp[i] = s[i] + 0.5 * h * k1[i];
    deriv(p, t + 0.5 * h, tmp, k2);
    for (int i = 0; i < 6; i++) tmp[i] = s[i] + 0.5 * h * k2[i];
    deriv(p, t + 0.5 * h, tmp, k3);
    for (int i = 0; i < 6; i++) tmp[i] = s[i] + h * k3[i];
    deriv(p, t + h, tmp, k4);
    for (int i = 0; i < 6; i++) s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  double T = (double)steps * h;
  SD_CHECK(orbit_r_L_from_I(p, T, s, x_L) == ORBIT_OK);
  SD_CHECK(orbit_v_L_from_I(p, T, s, s + 3, x_L + 3) == ORBIT_OK);
}

/* One orbit, several initial conditions, h = T/6000 (~0.95 s).
 * Bound: the field is linear, so inertial RK4 + exact frame changes differ
 * from the exact CW solution only by RK4 truncation and round-off.  In I the
 * motion has frequencies up to 2n (LVLH modes 0 and n seen from a frame
 * turning at n), so RK4's global error is about T (2n h)^4 (2n) h / 120 |x|
 * / h = (2n T / 120) (2n h)^4 |x| = 0.10 * 2.3e-11 * |x| = 2.4e-12 |x|: with
 * |x| <= 4 km (the radial offset drifts 12 pi x0 = 3.8 km) 1e-8 m;
 * round-off over 6000 steps is <= 6000 eps |x| = 5e-9 m.  So 1e-7 m
 * (position) and 1e-10 m/s (velocity: the same times n ~ 1e-3) leave a ~7x
 * margin.  The test must also see the integrator: with h 20x coarser the
 * error must rise by ~20^4 (4th order). */
static void rk4_vs_cw(void) {
  orbit_params p = cw500();
  double n = p.n_radps, T = orbit_period_s(&p);
  const double ics[][6] = {
      {100.0, 0.0, 0.0, 0.0, 0.0, 0.0},          /* radial offset: drifts */
      {0.0, 200.0, 0.0, 0.0, 0.0, 0.0},          /* along-track: stays */
      {50.0, 0.0, 0.0, 0.0, -2.0 * n * 50.0, 0.0}, /* 2:1 ellipse */
      {0.0, 0.0, 30.0, 0.0, 0.0, 0.02},          /* cross-track */
      {-20.0, 35.0, 12.0, 0.01, -0.03, 0.005},   /* general */
      {3.0, -4.0, 5.0, 0.1, 0.05, -0.07},        /* fast relative motion */
  };
  const long steps = 6000;
  double worst_r = 0.0, worst_v = 0.0;
  for (size_t c = 0; c < sizeof ics / sizeof ics[0]; c++) {
    double rk[6], cw[6];
    rk4_inertial(&p, ics[c], T / (double)steps, steps, rk);
    SD_CHECK(orbit_cw_propagate(n, T, ics[c], cw) == ORBIT_OK);
    double er = dist3(rk, cw), ev = dist3(rk + 3, cw + 3);
    printf("ic %zu: |r_cw| = %9.3f m, |dr| = %.3e m, |dv| = %.3e m/s\n", c, nrm3(cw), er, ev);
    if (er > worst_r) worst_r = er;
    if (ev > worst_v) worst_v = ev;
    SD_CHECK(er <= 1e-7);
    SD_CHECK(ev <= 1e-10);
  }
  printf("worst over one orbit, h = %.3f s: %.3e m, %.3e m/s\n", T / (double)steps, worst_r, worst_v);
  /* the comparison sees the integrator: 4th-order convergence */
  double e1, e2, rk[6], cw[6];
  SD_CHECK(orbit_cw_propagate(n, T, ics[4], cw) == ORBIT_OK);
  rk4_inertial(&p, ics[4], T / 150.0, 150, rk);
  e1 = dist3(rk, cw);
  rk4_inertial(&p, ics[4], T / 300.0, 300, rk);
  e2 = dist3(rk, cw);
  printf("h = T/150: %.3e m, h = T/300: %.3e m, ratio %.2f (4th order: 16)\n", e1, e2, e1 / e2);
  SD_CHECK(e1 > 1e-6); /* coarse steps are visibly wrong */
  SD_CHECK(e1 / e2 > 14.0 && e1 / e2 < 18.0);
}

/* ---- CW closed form --------------------------------------------------------- */

/* The closed form satisfies the CW ODE: velocities = d/dt positions, and
 * x'' - 3n^2 x - 2n y' = 0, y'' + 2n x' = 0, z'' + n^2 z = 0 by central
 * differences.  This state oscillates with amplitude A ~ 230 m about a
 * guiding centre drifting along-track (|x| <= ~1.2 km over the times used;
 * the drift is linear in t and drops out of the differences).  h = 0.5 s:
 * first difference truncation h^2/6 n^3 A = 1.3e-8 m/s, round-off
 * eps |x| / h = 3e-13; second difference truncation h^2/12 n^4 A = 7e-12
 * m/s^2, round-off 4 eps |x| / h^2 = 4e-12; the ODE's terms are
 * n^2 A ~ 3e-4 m/s^2. */
static void cw_ode_fd(void) {
  double n = cw500().n_radps, h = 0.5;
  const double x0[6] = {-20.0, 35.0, 12.0, 0.01, -0.03, 0.005};
  double worst_res = 0.0, worst_v = 0.0;
  for (int k = 0; k <= 20; k++) {
    double t = 317.0 * k - 1000.0; /* includes t < 0 */
    double xm[6], xc[6], xp[6];
    SD_CHECK(orbit_cw_propagate(n, t - h, x0, xm) == ORBIT_OK);
    SD_CHECK(orbit_cw_propagate(n, t, x0, xc) == ORBIT_OK);
    SD_CHECK(orbit_cw_propagate(n, t + h, x0, xp) == ORBIT_OK);
    double d1[3], d2[3];
    for (int i = 0; i < 3; i++) {
      d1[i] = (xp[i] - xm[i]) / (2.0 * h);
      d2[i] = (xp[i] - 2.0 * xc[i] + xm[i]) / (h * h);
      double ev = fabs(d1[i] - xc[3 + i]);
      if (ev > worst_v) worst_v = ev;
      SD_CHECK(ev <= 5e-8);
    }
    double res[3] = {d2[0] - 3.0 * n * n * xc[0] - 2.0 * n * xc[4], d2[1] + 2.0 * n * xc[3],
                     d2[2] + n * n * xc[2]};
    for (int i = 0; i < 3; i++) {
      if (fabs(res[i]) > worst_res) worst_res = fabs(res[i]);
      SD_CHECK(fabs(res[i]) <= 5e-11);
    }
    /* the module's apparent acceleration is the same ODE */
    double a[3];
    SD_CHECK(orbit_cw_accel_L(n, xc, xc + 3, a) == ORBIT_OK);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(a[i], d2[i], 5e-11);
  }
  printf("ODE residual max %.3e m/s^2, |v - dr/dt| max %.3e m/s (terms ~ %.1e m/s^2)\n", worst_res,
         worst_v, n * n * 230.0);
}

/* Invariants: Phi(0) = 1, det Phi = 1 (trace-free system), the group law
 * Phi(a+b) = Phi(b) Phi(a) and Phi(-t) Phi(t) = 1, and the conserved
 * quantities of the CW equations along a propagation: vy + 2n x (integral of
 * y'' + 2n x' = 0) and the Jacobi integral E = |v|^2/2 - 3/2 n^2 x^2 +
 * 1/2 n^2 z^2. */
static double det6(double A[6][6]) {
  double M[6][6], d = 1.0;
  memcpy(M, A, sizeof M);
  for (int c = 0; c < 6; c++) {
    int piv = c;
    for (int r = c + 1; r < 6; r++)
      if (fabs(M[r][c]) > fabs(M[piv][c])) piv = r;
    if (piv != c) {
      for (int k = 0; k < 6; k++) {
        double t = M[c][k];
        M[c][k] = M[piv][k];
        M[piv][k] = t;
      }
      d = -d;
    }
    d *= M[c][c];
    for (int r = c + 1; r < 6; r++) {
      double f = M[r][c] / M[c][c];
      for (int k = c; k < 6; k++) M[r][k] -= f * M[c][k];
    }
  }
  return d;
}

static void cw_invariants(void) {
  double n = cw500().n_radps;
  double P0[6][6], Pa[6][6], Pb[6][6], Pab[6][6], Pm[6][6];
  SD_CHECK(orbit_cw_stm(n, 0.0, P0) == ORBIT_OK);
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) SD_CHECK(P0[i][j] == (i == j ? 1.0 : 0.0));
  const double ta = 1234.5, tb = 3210.0;
  SD_CHECK(orbit_cw_stm(n, ta, Pa) == ORBIT_OK);
  SD_CHECK(orbit_cw_stm(n, tb, Pb) == ORBIT_OK);
  SD_CHECK(orbit_cw_stm(n, ta + tb, Pab) == ORBIT_OK);
  SD_CHECK(orbit_cw_stm(n, -ta, Pm) == ORBIT_OK);
  double worst = 0.0;
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      double ba = 0.0, inv = 0.0;
      for (int k = 0; k < 6; k++) {
        ba += Pb[i][k] * Pa[k][j];
        inv += Pm[i][k] * Pa[k][j];
      }
      /* scale: entries up to ~T (s/m units) -> relative 1e-12 */
      double sc = 1.0 + fabs(Pab[i][j]);
      if (fabs(ba - Pab[i][j]) / sc > worst) worst = fabs(ba - Pab[i][j]) / sc;
      SD_CHECK(fabs(ba - Pab[i][j]) <= 1e-12 * sc);
      SD_CHECK(fabs(inv - (i == j ? 1.0 : 0.0)) <= 1e-12 * (1.0 + fabs(Pa[i][j]) * fabs(Pm[i][j])));
    }
  double dA = det6(Pa), dAB = det6(Pab);
  printf("group law max rel err %.3e, det Phi(%.1f) - 1 = %.3e, det Phi(%.1f) - 1 = %.3e\n", worst, ta,
         dA - 1.0, ta + tb, dAB - 1.0);
  SD_CHECK_NEAR(dA, 1.0, 1e-9);
  SD_CHECK_NEAR(dAB, 1.0, 1e-9);

  const double x0[6] = {-20.0, 35.0, 12.0, 0.01, -0.03, 0.005};
  double c0 = x0[4] + 2.0 * n * x0[0];
  double E0 = 0.5 * (x0[3] * x0[3] + x0[4] * x0[4] + x0[5] * x0[5]) - 1.5 * n * n * x0[0] * x0[0] +
              0.5 * n * n * x0[2] * x0[2];
  for (int k = 1; k <= 50; k++) {
    double x[6];
    SD_CHECK(orbit_cw_propagate(n, 397.0 * k, x0, x) == ORBIT_OK);
    double c = x[4] + 2.0 * n * x[0];
    double E = 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - 1.5 * n * n * x[0] * x[0] +
               0.5 * n * n * x[2] * x[2];
    SD_CHECK_NEAR(c, c0, 1e-15);
    SD_CHECK_NEAR(E, E0, 1e-16); /* E0 ~ 5e-4 m^2/s^2 */
  }
}

/* ---- forced CW (orbit_cw_propagate_forced) ------------------------------- */

/* RK4 of the forced CW equations in LVLH, x'' = 3n^2 x + 2n y' + u_x,
 * y'' = -2n x' + u_y, z'' = -n^2 z + u_z, written out here (not the
 * module's), steps of h (h < 0 integrates backwards). */
static void cw_forced_rhs(double n, const double u[3], const double x[6], double d[6]) {
  d[0] = x[3];
  d[1] = x[4];
  d[2] = x[5];
  d[3] = 3.0 * n * n * x[0] + 2.0 * n * x[4] + u[0];
  d[4] = -2.0 * n * x[3] + u[1];
  d[5] = -n * n * x[2] + u[2];
}
static void rk4_cw_forced(double n, const double u[3], const double x0[6], double h, long steps,
                          double x[6]) {
  memcpy(x, x0, 6 * sizeof x[0]);
  for (long k = 0; k < steps; k++) {
    double k1[6], k2[6], k3[6], k4[6], y[6];
    cw_forced_rhs(n, u, x, k1);
    for (int i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k1[i];
    cw_forced_rhs(n, u, y, k2);
    for (int i = 0; i < 6; i++) y[i] = x[i] + 0.5 * h * k2[i];
    cw_forced_rhs(n, u, y, k3);
    for (int i = 0; i < 6; i++) y[i] = x[i] + h * k3[i];
    cw_forced_rhs(n, u, y, k4);
    for (int i = 0; i < 6; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

/* The forced closed form against RK4, at times that take every branch of
 * its series (n t < 1e-4: all three; < 0.1: (a - sin a)/a^3 only; beyond:
 * none), backwards too, and n = 0.  Bound: the motion's frequencies are n
 * and 0 (plus the polynomial response to u, which RK4 integrates exactly),
 * so RK4's global error is about t n^5 h^4 / 120 |x| = 1e-17 |x| at
 * t = 3000 s, h = 0.5 s: nothing; round-off over |t| / h <= 6000 steps is
 * <= 6000 eps |x| ~ 1.3e-12 |x|.  So 2e-11 of the state's scale (positions;
 * velocities likewise) leaves a ~15x margin.  The series (error below
 * a^4/120 relative at the switch, 1e-18) cannot be told apart by RK4: the
 * bit-for-bit case below pins the branches. */
static void cw_forced_vs_rk4(void) {
  const double n500 = cw500().n_radps;
  const double ics[][6] = {
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {-20.0, 35.0, 12.0, 0.01, -0.03, 0.005},
      {3.0, -4.0, 5.0, 0.1, 0.05, -0.07},
  };
  const double us[][3] = {{0.0, 0.0, 0.0}, {2.678e-3, 0.0, 0.0}, {0.0, -2.678e-3, 0.0},
                          {1.5e-3, -2.0e-3, 2.5e-3}};
  const double ts[] = {0.04, 1.0, 50.0, 400.0, 3000.0, -300.0};
  const double ns[] = {n500, 0.0};
  double worst = 0.0;
  for (size_t in = 0; in < 2; in++)
    for (size_t c = 0; c < sizeof ics / sizeof ics[0]; c++)
      for (size_t iu = 0; iu < sizeof us / sizeof us[0]; iu++)
        for (size_t it = 0; it < sizeof ts / sizeof ts[0]; it++) {
          const double n = ns[in], t = ts[it];
          const long steps = (long)ceil(fabs(t) / 0.5);
          double rk[6], cf[6];
          rk4_cw_forced(n, us[iu], ics[c], t / (double)steps, steps, rk);
          orbit_cw_propagate_forced(n, t, ics[c], us[iu], cf);
          const double sr = 1.0 + nrm3(rk), sv = 1e-3 + nrm3(rk + 3);
          const double er = dist3(rk, cf) / sr, ev = dist3(rk + 3, cf + 3) / sv;
          if (er > worst) worst = er;
          if (ev > worst) worst = ev;
          SD_CHECK(er <= 2e-11);
          SD_CHECK(ev <= 2e-11);
        }
  printf("forced CW vs RK4 (h = 0.5 s): worst relative error %.3e\n", worst);
}

/* Special cases with their own closed forms. */
static void cw_forced_special_cases(void) {
  const double n = cw500().n_radps;
  double x[6];
  /* u = 0: the unforced CW solution (the module's state transition matrix,
   * written differently: equal to round-off) */
  const double x0[6] = {-20.0, 35.0, 12.0, 0.01, -0.03, 0.005}, zero[3] = {0.0, 0.0, 0.0};
  for (int k = -5; k <= 20; k++) {
    double ref[6], t = 317.0 * k;
    SD_CHECK(orbit_cw_propagate(n, t, x0, ref) == ORBIT_OK);
    orbit_cw_propagate_forced(n, t, x0, zero, x);
    for (int i = 0; i < 6; i++) SD_CHECK_NEAR(x[i], ref[i], 1e-12 * (1.0 + fabs(ref[i])));
  }
  /* n = 0: the double integrator x0 + v t + u t^2 / 2 */
  const double f0[6] = {1.0, 2.0, 3.0, 0.5, -0.25, 0.125}, fu[3] = {0.25, -0.5, 1.0};
  orbit_cw_propagate_forced(0.0, 4.0, f0, fu, x);
  SD_CHECK(x[0] == 5.0 && x[1] == -3.0 && x[2] == 11.5 && x[3] == 1.5 && x[4] == -2.25 &&
           x[5] == 4.125);
  /* from rest at the chief, thrust u_y along-track only:
   * x = 2 u_y / n^2 (n t - sin n t), y = u_y (4 (1 - cos n t) / n^2 - 3/2 t^2),
   * vx = 2 u_y (1 - cos n t) / n, vy = u_y (4 sin n t / n - 3 t) */
  const double r0[6] = {0, 0, 0, 0, 0, 0}, uy[3] = {0.0, 1e-3, 0.0};
  for (int k = 1; k <= 12; k++) {
    const double t = 250.0 * k, a = n * t, u = uy[1];
    orbit_cw_propagate_forced(n, t, r0, uy, x);
    SD_CHECK_NEAR(x[0], 2.0 * u / (n * n) * (a - sin(a)), 1e-9);
    SD_CHECK_NEAR(x[1], u * (4.0 * (1.0 - cos(a)) / (n * n) - 1.5 * t * t), 1e-8);
    SD_CHECK_NEAR(x[3], 2.0 * u * (1.0 - cos(a)) / n, 1e-12);
    SD_CHECK_NEAR(x[4], u * (4.0 * sin(a) / n - 3.0 * t), 1e-12);
    SD_CHECK(x[2] == 0.0 && x[5] == 0.0);
  }
  /* the thrust that holds a point at rest, u = (-3 n^2 x, 0, n^2 z), holds it */
  const double h0[6] = {12.0, -7.0, 4.0, 0.0, 0.0, 0.0};
  const double hu[3] = {-3.0 * n * n * h0[0], 0.0, n * n * h0[2]};
  for (int k = 0; k <= 20; k++) {
    orbit_cw_propagate_forced(n, 300.0 * k, h0, hu, x);
    SD_CHECK(dist3(x, h0) <= 1e-9 && nrm3(x + 3) <= 1e-12);
  }
  /* x_out may alias x0 */
  double y[6];
  memcpy(y, x0, sizeof y);
  orbit_cw_propagate_forced(n, 100.0, y, fu, y);
  orbit_cw_propagate_forced(n, 100.0, x0, fu, x);
  SD_CHECK(memcmp(x, y, sizeof x) == 0);
}

/* The forced propagation as the planner's check and the transit's reference
 * had it, each a copy of this (kept here as the reference): the module's
 * must give the same bits, so plans and references do not move. */
static double ref_f1(double x) { return fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : sin(x) / x; }
static double ref_f2(double x) {
  if (fabs(x) < 1e-4) return 0.5 - x * x / 24.0;
  const double s = sin(0.5 * x);
  return 2.0 * s * s / (x * x);
}
static double ref_f3(double x) {
  const double x2 = x * x;
  if (fabs(x) < 0.1) return 1.0 / 6.0 - x2 / 120.0 + x2 * x2 / 5040.0 - x2 * x2 * x2 / 362880.0;
  return (x - sin(x)) / (x2 * x);
}
static void ref_cw_prop(double n, double t, const double x0[6], const double u[3], double x[6]) {
  const double a = n * t;
  const double c = cos(a);
  const double F1 = ref_f1(a), F2 = ref_f2(a), F3 = ref_f3(a);
  const double t2 = t * t, t3 = t2 * t;
  const double X = x0[0], Y = x0[1], Z = x0[2], VX = x0[3], VY = x0[4], VZ = x0[5];
  x[0] = (1.0 + 3.0 * a * a * F2) * X + t * F1 * VX + 2.0 * n * t2 * F2 * VY + t2 * F2 * u[0] +
         2.0 * n * t3 * F3 * u[1];
  x[1] = -6.0 * a * a * a * F3 * X + Y - 2.0 * n * t2 * F2 * VX + t * (4.0 * F1 - 3.0) * VY -
         2.0 * n * t3 * F3 * u[0] + t2 * (4.0 * F2 - 1.5) * u[1];
  x[2] = c * Z + t * F1 * VZ + t2 * F2 * u[2];
  x[3] = 3.0 * n * n * t * F1 * X + c * VX + 2.0 * n * t * F1 * VY + t * F1 * u[0] +
         2.0 * n * t2 * F2 * u[1];
  x[4] = -6.0 * n * a * a * F2 * X - 2.0 * n * t * F1 * VX + (4.0 * c - 3.0) * VY -
         2.0 * n * t2 * F2 * u[0] + t * (4.0 * F1 - 3.0) * u[1];
  x[5] = -n * n * t * F1 * Z + c * VZ + t * F1 * u[2];
}

static void cw_forced_bit_identical(void) {
  const double n500 = cw500().n_radps;
  uint64_t st = 0x5eed0f0c;
  long cases = 0, differ = 0;
  int branch[3] = {0, 0, 0};
  for (int k = 0; k < 200000; k++) {
    double x0[6], u[3], a[6], b[6];
    for (int i = 0; i < 3; i++) {
      x0[i] = 60.0 * urand(&st);
      x0[3 + i] = 0.05 * urand(&st);
      u[i] = 3e-3 * urand(&st);
    }
    /* times on a log scale from 1e-6 s to 1e4 s, both signs, so that n t
     * falls on each side of the series switches 1e-4 and 0.1 */
    const double t = (urand(&st) < 0.0 ? -1.0 : 1.0) * pow(10.0, 5.0 * urand(&st) - 1.0);
    const double n = k % 8 == 0 ? 0.0 : (k % 8 == 1 ? 1e-3 * fabs(urand(&st)) : n500);
    const double at = fabs(n * t);
    branch[at < 1e-4 ? 0 : (at < 0.1 ? 1 : 2)]++;
    ref_cw_prop(n, t, x0, u, a);
    orbit_cw_propagate_forced(n, t, x0, u, b);
    cases++;
    if (memcmp(a, b, sizeof a) != 0 && differ++ == 0)
      printf("first difference at n = %.17g, t = %.17g\n", n, t);
  }
  printf("%ld of %ld cases differ (n t < 1e-4: %d, < 0.1: %d, beyond: %d)\n", differ, cases,
         branch[0], branch[1], branch[2]);
  SD_CHECK(differ == 0);
  SD_CHECK(branch[0] > 1000 && branch[1] > 1000 && branch[2] > 1000);
}

/* Known special cases of the CW solution. */
static void cw_special_cases(void) {
  double n = cw500().n_radps, T = 2.0 * M_PI / n;
  double x[6];
  /* a pure along-track offset is an equilibrium */
  const double a0[6] = {0.0, 250.0, 0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k <= 40; k++) {
    SD_CHECK(orbit_cw_propagate(n, 0.1 * T * k, a0, x) == ORBIT_OK);
    SD_CHECK(x[0] == 0.0 && x[1] == 250.0 && x[2] == 0.0 && x[3] == 0.0 && x[4] == 0.0 && x[5] == 0.0);
  }
  /* radial offset with the drift-free vy = -2 n x0: closed 2:1 ellipse
   * x = x0 cos nt, y = -2 x0 sin nt, centred on the chief */
  const double x0 = 40.0, e0[6] = {x0, 0.0, 0.0, 0.0, -2.0 * n * x0, 0.0};
  double worst = 0.0;
  for (int k = 0; k <= 64; k++) {
    double t = T * k / 64.0;
    SD_CHECK(orbit_cw_propagate(n, t, e0, x) == ORBIT_OK);
    double u = x[0] / x0, w = x[1] / (2.0 * x0);
    if (fabs(u * u + w * w - 1.0) > worst) worst = fabs(u * u + w * w - 1.0);
    SD_CHECK_NEAR(u * u + w * w, 1.0, 1e-13);
    SD_CHECK_NEAR(x[0], x0 * cos(n * t), 1e-12);
    SD_CHECK_NEAR(x[1], -2.0 * x0 * sin(n * t), 1e-12);
  }
  SD_CHECK(orbit_cw_propagate(n, T, e0, x) == ORBIT_OK);
  printf("2:1 ellipse: max |(x/x0)^2 + (y/2x0)^2 - 1| = %.3e; after one orbit |dr| = %.3e m\n", worst,
         dist3(x, e0));
  SD_CHECK(dist3(x, e0) <= 1e-11 && dist3(x + 3, e0 + 3) <= 1e-15);
  /* radial offset at rest relative to LVLH: along-track drift -12 pi x0 per
   * orbit (guiding centre 4 x0 drifting at -3/2 n * 4 x0), x back to x0 */
  const double d0[6] = {10.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  SD_CHECK(orbit_cw_propagate(n, T, d0, x) == ORBIT_OK);
  printf("radial 10 m at rest: y after one orbit %.9f m (-12 pi x0 = %.9f)\n", x[1], -12.0 * M_PI * 10.0);
  SD_CHECK_NEAR(x[1], -12.0 * M_PI * 10.0, 1e-10);
  SD_CHECK_NEAR(x[0], 10.0, 1e-12);
  /* cross-track: harmonic at n, decoupled from the plane */
  const double z0[6] = {0.0, 0.0, 5.0, 0.0, 0.0, 0.01};
  for (int k = 0; k <= 16; k++) {
    double t = T * k / 16.0;
    SD_CHECK(orbit_cw_propagate(n, t, z0, x) == ORBIT_OK);
    SD_CHECK_NEAR(x[2], 5.0 * cos(n * t) + 0.01 / n * sin(n * t), 1e-12);
    SD_CHECK(x[0] == 0.0 && x[1] == 0.0);
  }
  SD_CHECK(orbit_cw_propagate(n, 0.5 * T, z0, x) == ORBIT_OK);
  SD_CHECK_NEAR(x[2], -5.0, 1e-12);
  SD_CHECK_NEAR(x[5], -0.01, 1e-15);
  /* n = 0: free space, straight lines, exactly */
  const double f0[6] = {1.0, 2.0, 3.0, 0.5, -0.25, 0.125};
  SD_CHECK(orbit_cw_propagate(0.0, 8.0, f0, x) == ORBIT_OK);
  SD_CHECK(x[0] == 5.0 && x[1] == 0.0 && x[2] == 4.0 && x[3] == 0.5 && x[4] == -0.25 && x[5] == 0.125);
  /* tiny n t loses no digits: agrees with the free-space limit + O(n) */
  SD_CHECK(orbit_cw_propagate(1e-12, 8.0, f0, x) == ORBIT_OK);
  SD_CHECK_NEAR(x[0], 5.0, 1e-10);
  SD_CHECK_NEAR(x[1], 0.0, 1e-10);
  /* aliasing */
  double y[6];
  memcpy(y, f0, sizeof y);
  SD_CHECK(orbit_cw_propagate(n, 100.0, y, y) == ORBIT_OK);
  SD_CHECK(orbit_cw_propagate(n, 100.0, f0, x) == ORBIT_OK);
  SD_CHECK(memcmp(x, y, sizeof x) == 0);
}

/* ---- frames ----------------------------------------------------------------- */

/* Round trips to round-off (a rotation and its transpose in floating point:
 * a few ulps of |v|), identity at t = 0 for position and attitude (velocity
 * then differs by exactly -omega x r), identity bit for bit with model none,
 * and same input -> same bits. */
static void frames_roundtrip(void) {
  orbit_params p = cw500(), z;
  SD_CHECK(orbit_params_init(&z, ORBIT_NONE, 500.0) == ORBIT_OK);
  uint64_t seed = 42;
  double worst_r = 0.0, worst_v = 0.0, worst_q = 0.0;
  for (int k = 0; k < 200; k++) {
    double t = 1e4 * (urand(&seed) + 1.0) * (k % 2 ? 10.0 : 1.0); /* up to 2e5 s */
    double r[3], v[3], ax[3], q[4];
    for (int i = 0; i < 3; i++) {
      r[i] = 500.0 * urand(&seed);
      v[i] = 0.5 * urand(&seed);
      ax[i] = urand(&seed);
    }
    axis_angle(ax, 3.0 * urand(&seed), q);
    double rL[3], vL[3], qL[4], r2[3], v2[3], q2[4];
    SD_CHECK(orbit_r_L_from_I(&p, t, r, rL) == ORBIT_OK);
    SD_CHECK(orbit_v_L_from_I(&p, t, r, v, vL) == ORBIT_OK);
    SD_CHECK(orbit_q_LB_from_IB(&p, t, q, qL) == ORBIT_OK);
    SD_CHECK(orbit_r_I_from_L(&p, t, rL, r2) == ORBIT_OK);
    SD_CHECK(orbit_v_I_from_L(&p, t, rL, vL, v2) == ORBIT_OK);
    SD_CHECK(orbit_q_IB_from_LB(&p, t, qL, q2) == ORBIT_OK);
    double er = dist3(r, r2) / nrm3(r), ev = dist3(v, v2) / (nrm3(v) + p.n_radps * nrm3(r));
    double eq = 0.0;
    for (int i = 0; i < 4; i++) eq = fmax(eq, fabs(q[i] - q2[i]));
    worst_r = fmax(worst_r, er);
    worst_v = fmax(worst_v, ev);
    worst_q = fmax(worst_q, eq);
    SD_CHECK(er <= 8 * DBL_EPSILON && ev <= 8 * DBL_EPSILON && eq <= 8 * DBL_EPSILON);
    /* |r| and |q| preserved */
    SD_CHECK_NEAR(nrm3(rL), nrm3(r), 4 * DBL_EPSILON * nrm3(r));
    /* model none: identity, bit for bit */
    double a[3], b[3], c4[4];
    SD_CHECK(orbit_r_L_from_I(&z, t, r, a) == ORBIT_OK && memcmp(a, r, sizeof a) == 0);
    SD_CHECK(orbit_v_L_from_I(&z, t, r, v, b) == ORBIT_OK && memcmp(b, v, sizeof b) == 0);
    SD_CHECK(orbit_q_LB_from_IB(&z, t, q, c4) == ORBIT_OK && memcmp(c4, q, sizeof c4) == 0);
    SD_CHECK(orbit_r_I_from_L(&z, t, r, a) == ORBIT_OK && memcmp(a, r, sizeof a) == 0);
    SD_CHECK(orbit_v_I_from_L(&z, t, r, v, b) == ORBIT_OK && memcmp(b, v, sizeof b) == 0);
    SD_CHECK(orbit_q_IB_from_LB(&z, t, q, c4) == ORBIT_OK && memcmp(c4, q, sizeof c4) == 0);
    /* t = 0 with cw: position and attitude identity bit for bit; velocity
     * v - omega x r, omega = n z */
    SD_CHECK(orbit_r_L_from_I(&p, 0.0, r, a) == ORBIT_OK && memcmp(a, r, sizeof a) == 0);
    SD_CHECK(orbit_q_LB_from_IB(&p, 0.0, q, c4) == ORBIT_OK && memcmp(c4, q, sizeof c4) == 0);
    SD_CHECK(orbit_v_L_from_I(&p, 0.0, r, v, b) == ORBIT_OK);
    SD_CHECK(b[0] == v[0] + p.n_radps * r[1] && b[1] == v[1] - p.n_radps * r[0] && b[2] == v[2]);
    /* deterministic: same input, same bits */
    SD_CHECK(orbit_r_L_from_I(&p, t, r, a) == ORBIT_OK && memcmp(a, rL, sizeof a) == 0);
    /* in place */
    memcpy(a, r, sizeof a);
    SD_CHECK(orbit_r_L_from_I(&p, t, a, a) == ORBIT_OK && memcmp(a, rL, sizeof a) == 0);
    memcpy(c4, q, sizeof c4);
    SD_CHECK(orbit_q_LB_from_IB(&p, t, c4, c4) == ORBIT_OK && memcmp(c4, qL, sizeof c4) == 0);
  }
  printf("round trips (200 states, t <= 2e5 s): r %.2e, v %.2e (relative), q %.2e\n", worst_r, worst_v,
         worst_q);
}

/* The conversions are the kinematics of a frame turning at +n about z:
 * L's x axis is o_I(t) (the chief's radial direction, 1/4 orbit later it
 * points along the initial along-track axis), R_LI and q_LI agree, the
 * attitude conversion is the position conversion applied to body axes, and
 * v_L is the numerical derivative of r_L(t) along a moving point. */
static void frames_kinematics(void) {
  orbit_params p = cw500();
  double n = p.n_radps, T = orbit_period_s(&p);
  double o[3], R[3][3], q[4], Rq[3][3];
  SD_CHECK(orbit_radial_I(&p, 0.25 * T, o) == ORBIT_OK);
  SD_CHECK_NEAR(o[0], 0.0, 1e-15);
  SD_CHECK_NEAR(o[1], 1.0, 1e-15);
  for (int k = 0; k < 12; k++) {
    double t = 611.0 * k;
    SD_CHECK(orbit_radial_I(&p, t, o) == ORBIT_OK);
    SD_CHECK(orbit_R_LI(&p, t, R) == ORBIT_OK);
    SD_CHECK(orbit_q_LI(&p, t, q) == ORBIT_OK);
    dcm(q, Rq);
    double oL[3], ex[3] = {1.0, 0.0, 0.0};
    matvec(R, o, oL);
    for (int i = 0; i < 3; i++) {
      SD_CHECK_NEAR(oL[i], ex[i], 1e-15); /* radial is L's x */
      for (int j = 0; j < 3; j++) SD_CHECK_NEAR(R[i][j], Rq[i][j], 1e-15);
    }
    /* attitude vs position conversion: R_LB v_B = R_LI (R_IB v_B) */
    double ax[3] = {0.3, -1.0, 0.7}, qIB[4], qLB[4], RIB[3][3], RLB[3][3];
    axis_angle(ax, 0.4 + 0.3 * k, qIB);
    SD_CHECK(orbit_q_LB_from_IB(&p, t, qIB, qLB) == ORBIT_OK);
    dcm(qIB, RIB);
    dcm(qLB, RLB);
    for (int b = 0; b < 3; b++) {
      double eb[3] = {b == 0, b == 1, b == 2}, vI[3], vL1[3], vL2[3];
      matvec(RIB, eb, vI);
      SD_CHECK(orbit_r_L_from_I(&p, t, vI, vL1) == ORBIT_OK);
      matvec(RLB, eb, vL2);
      SD_CHECK(dist3(vL1, vL2) <= 1e-15);
    }
  }
  /* velocity = d/dt of the position conversion, for a point moving in I
   * r_I(t) = r0 + v0 t + a0 t^2 / 2 (both directions) */
  const double r0[3] = {120.0, -80.0, 30.0}, v0[3] = {0.05, 0.11, -0.02}, a0[3] = {1e-4, -2e-4, 3e-5};
  const double h = 0.25;
  double worst = 0.0, worst_ratio = 0.0;
  for (int k = 0; k < 10; k++) {
    double t = 777.0 * k, rm[3], rp[3], rc[3], vc[3], rLm[3], rLp[3], rLc[3], vL[3];
    for (int i = 0; i < 3; i++) {
      rm[i] = r0[i] + v0[i] * (t - h) + 0.5 * a0[i] * (t - h) * (t - h);
      rp[i] = r0[i] + v0[i] * (t + h) + 0.5 * a0[i] * (t + h) * (t + h);
      rc[i] = r0[i] + v0[i] * t + 0.5 * a0[i] * t * t;
      vc[i] = v0[i] + a0[i] * t;
    }
    SD_CHECK(orbit_r_L_from_I(&p, t - h, rm, rLm) == ORBIT_OK);
    SD_CHECK(orbit_r_L_from_I(&p, t + h, rp, rLp) == ORBIT_OK);
    SD_CHECK(orbit_r_L_from_I(&p, t, rc, rLc) == ORBIT_OK);
    SD_CHECK(orbit_v_L_from_I(&p, t, rc, vc, vL) == ORBIT_OK);
    /* central difference error <= h^2/6 max|r_L'''| (+ round-off
     * 2 eps |r| / 2h); r_L = Rz(-nt) r_I(t) with |d^k Rz/dt^k v| = n^k |v|:
     * |r_L'''| <= n^3 |r| + 3 n^2 |v| + 3 n |a|  (r_I''' = 0).  10% for the
     * change of the bound across +-h. */
    double bound = 1.1 * h * h / 6.0 *
                       (p.n_radps * p.n_radps * p.n_radps * nrm3(rc) + 3.0 * n * n * nrm3(vc) +
                        3.0 * n * nrm3(a0)) +
                   2.0 * DBL_EPSILON * nrm3(rc) / h;
    for (int i = 0; i < 3; i++) {
      double fd = (rLp[i] - rLm[i]) / (2.0 * h);
      worst = fmax(worst, fabs(fd - vL[i]));
      worst_ratio = fmax(worst_ratio, fabs(fd - vL[i]) / bound);
      SD_CHECK(fabs(fd - vL[i]) <= bound);
    }
    /* and the inverse: v_I from L is d/dt of r_I(t) = R_IL r_L(t) */
    double vI[3];
    SD_CHECK(orbit_v_I_from_L(&p, t, rLc, vL, vI) == ORBIT_OK);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(vI[i], vc[i], 1e-15);
  }
  printf("|v_L - d r_L/dt (central, h = 0.25 s)| max %.3e m/s, at most %.2f of its bound\n", worst,
         worst_ratio);
}

/* The module's inertial field seen from L is its CW acceleration:
 * r_L'' = R_LI a_I - 2 omega x v_L - omega x (omega x r_L) (omega const);
 * and the field is the linearisation of exact inverse-square gravity about
 * the chief: g(R + r) - g(R) = a_I(r) + O(|r|^2 n^2 / a), so halving r cuts
 * the mismatch 4x. */
static void field_vs_gravity(void) {
  orbit_params p = cw500();
  double n = p.n_radps, w[3] = {0.0, 0.0, p.n_radps};
  for (int k = 0; k < 10; k++) {
    double t = 523.0 * k, rI[3] = {80.0 - 9.0 * k, 33.0 + 4.0 * k, -15.0}, vI[3] = {0.02, -0.07, 0.01};
    double aI[3], rL[3], vL[3], aL[3], R[3][3], aL2[3], wv[3], wr[3], wwr[3];
    SD_CHECK(orbit_accel_I(&p, t, rI, aI) == ORBIT_OK);
    SD_CHECK(orbit_r_L_from_I(&p, t, rI, rL) == ORBIT_OK);
    SD_CHECK(orbit_v_L_from_I(&p, t, rI, vI, vL) == ORBIT_OK);
    SD_CHECK(orbit_cw_accel_L(n, rL, vL, aL) == ORBIT_OK);
    SD_CHECK(orbit_R_LI(&p, t, R) == ORBIT_OK);
    matvec(R, aI, aL2);
    crs3(w, vL, wv);
    crs3(w, rL, wr);
    crs3(w, wr, wwr);
    for (int i = 0; i < 3; i++) {
      aL2[i] += -2.0 * wv[i] - wwr[i];
      SD_CHECK_NEAR(aL[i], aL2[i], 1e-18); /* |a| ~ 1e-4 */
    }
  }
  /* against exact two-body gravity, chief at R = a o(t) */
  double errs[2];
  for (int j = 0; j < 2; j++) {
    double sc = j == 0 ? 1000.0 : 500.0, t = 1700.0, o[3], aI[3];
    double r[3] = {0.6 * sc, -0.7 * sc, 0.4 * sc};
    SD_CHECK(orbit_radial_I(&p, t, o) == ORBIT_OK);
    SD_CHECK(orbit_accel_I(&p, t, r, aI) == ORBIT_OK);
    double Rc[3], Rb[3], d[3];
    for (int i = 0; i < 3; i++) {
      Rc[i] = p.a_m * o[i];
      Rb[i] = Rc[i] + r[i];
    }
    double nc = nrm3(Rc), nb = nrm3(Rb);
    for (int i = 0; i < 3; i++)
      d[i] = -p.mu_m3ps2 * Rb[i] / (nb * nb * nb) + p.mu_m3ps2 * Rc[i] / (nc * nc * nc) - aI[i];
    errs[j] = nrm3(d) / nrm3(aI);
    printf("|r| = %6.1f m: |a_exact - a_cw| / |a_cw| = %.3e (|r|/a = %.1e)\n", nrm3(r), errs[j],
           nrm3(r) / p.a_m);
    SD_CHECK(errs[j] <= 3.0 * nrm3(r) / p.a_m); /* second order: ~ (3/2..3) |r|/a */
  }
  SD_CHECK(errs[0] / errs[1] > 1.9 && errs[0] / errs[1] < 2.1); /* relative error O(r): ratio 2 */
  /* model none: no field */
  orbit_params z;
  orbit_default_params(&z);
  double a[3], r1[3] = {1e3, 2e3, 3e3};
  SD_CHECK(orbit_accel_I(&z, 100.0, r1, a) == ORBIT_OK && a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0);
}

/* ---- gravity-gradient torque ------------------------------------------------ */

/* Zero when a principal axis points along the radial, whichever it is, at
 * any t; and for model none. */
static void gg_torque_aligned(void) {
  orbit_params p = cw500(), z;
  orbit_default_params(&z);
  const double I[3][3] = {{0.4, 0.0, 0.0}, {0.0, 0.5, 0.0}, {0.0, 0.0, 0.2}};
  /* body axes = LVLH axes rotated by 90 deg about each LVLH axis: radial
   * along body x, -z/+y, ... */
  const double rots[][4] = {{0, 0, 0, 1.0}, {1, 0, 0, 1.0}, {0, 1, 0, 1.0}, {0, 0, 1, 1.0},
                            {1, 0, 0, 0.3}};
  for (int k = 0; k < 6; k++) {
    double t = 913.0 * k;
    for (size_t j = 0; j < sizeof rots / sizeof rots[0]; j++) {
      double ax[3] = {rots[j][0], rots[j][1], rots[j][2]}, qLB[4] = {1, 0, 0, 0}, qIB[4], tau[3];
      if (nrm3(ax) > 0.0) axis_angle(ax, j == 4 ? 0.3 : M_PI / 2.0, qLB); /* j = 4: roll about radial */
      SD_CHECK(orbit_q_IB_from_LB(&p, t, qLB, qIB) == ORBIT_OK);
      SD_CHECK(orbit_gg_torque_q(&p, t, qIB, I, tau) == ORBIT_OK);
      SD_CHECK(nrm3(tau) <= 1e-21); /* vs 3 n^2 dI ~ 1e-6 N m */
      SD_CHECK(orbit_gg_torque_q(&z, t, qIB, I, tau) == ORBIT_OK && nrm3(tau) == 0.0);
    }
  }
}

/* Pitch (about the orbit normal z_L) by theta: tau_B = (0, 0, 3 n^2 (Ix - Iy)
 * sin th cos th) — the classic pitch law (with Iz - Iy in texts whose pitch
 * axis is named differently); about the along-track y_L: tau_y = 3 n^2
 * (Ix - Iz) sin cos.  With the minimum-inertia axis radial the torque
 * restores (the gravity-gradient stable attitude).  R and q versions agree. */
static void gg_torque_pitch(void) {
  orbit_params p = cw500();
  double n = p.n_radps;
  const double Ix = 0.2, Iy = 0.5, Iz = 0.45;
  const double I[3][3] = {{Ix, 0.0, 0.0}, {0.0, Iy, 0.0}, {0.0, 0.0, Iz}};
  double peak = 0.0;
  for (int k = -6; k <= 6; k++) {
    double th = 0.25 * k, t = 400.0 + 100.0 * k;
    const double zax[3] = {0, 0, 1}, yax[3] = {0, 1, 0};
    double qLB[4], qIB[4], tau[3], tauR[3], R[3][3];
    axis_angle(zax, th, qLB);
    SD_CHECK(orbit_q_IB_from_LB(&p, t, qLB, qIB) == ORBIT_OK);
    SD_CHECK(orbit_gg_torque_q(&p, t, qIB, I, tau) == ORBIT_OK);
    double want = 3.0 * n * n * (Ix - Iy) * sin(th) * cos(th);
    SD_CHECK_NEAR(tau[0], 0.0, 1e-20);
    SD_CHECK_NEAR(tau[1], 0.0, 1e-20);
    SD_CHECK_NEAR(tau[2], want, 1e-12 * fabs(3.0 * n * n * (Iy - Ix)));
    if (k != 0) SD_CHECK(tau[2] * th < 0.0); /* restoring */
    peak = fmax(peak, fabs(tau[2]));
    dcm(qIB, R);
    SD_CHECK(orbit_gg_torque_R(&p, t, R, I, tauR) == ORBIT_OK);
    for (int i = 0; i < 3; i++) SD_CHECK_NEAR(tauR[i], tau[i], 1e-20);
    axis_angle(yax, th, qLB);
    SD_CHECK(orbit_q_IB_from_LB(&p, t, qLB, qIB) == ORBIT_OK);
    SD_CHECK(orbit_gg_torque_q(&p, t, qIB, I, tau) == ORBIT_OK);
    SD_CHECK_NEAR(tau[0], 0.0, 1e-20);
    SD_CHECK_NEAR(tau[1], 3.0 * n * n * (Ix - Iz) * sin(th) * cos(th), 1e-12 * fabs(3.0 * n * n * (Iz - Ix)));
    SD_CHECK_NEAR(tau[2], 0.0, 1e-20);
  }
  printf("pitch law: peak |tau_z| = %.4e N m (3/2 n^2 |Ix - Iy| = %.4e)\n", peak,
         1.5 * n * n * fabs(Ix - Iy));
}

/* orbit_field_at + orbit_field_accel / orbit_field_gg_torque (the world's
 * per-step field, evaluated once for every link; orbit_accel_I and
 * orbit_gg_torque_R are their checked wrappers, so the physics cases above
 * test this arithmetic): bit for bit with the wrappers over many times,
 * positions and attitudes (a guard against the two paths drifting apart),
 * zero for model none, argument errors. */
static void field_cached_is_exact(void) {
  orbit_params p = cw500();
  const double I[3][3] = {{0.9, 0.02, -0.01}, {0.02, 0.8, 0.03}, {-0.01, 0.03, 0.5}};
  uint64_t x = 0x9e3779b97f4a7c15ULL;
  int n = 0;
  for (int k = 0; k < 200; k++) {
    const double t = 37.3 * k - 500.0;
    orbit_field f;
    SD_CHECK(orbit_field_at(&p, t, &f) == ORBIT_OK);
    for (int j = 0; j < 20; j++) {
      double r[3], ax[3], q[4], R[3][3];
      for (int i = 0; i < 3; i++) {
        x = x * 6364136223846793005ULL + 1442695040888963407ULL;
        r[i] = 200.0 * ((double)(x >> 11) / 9007199254740992.0 - 0.5);
        ax[i] = r[i] + 0.1;
      }
      const double nax = nrm3(ax);
      for (int i = 0; i < 3; i++) ax[i] /= nax;
      axis_angle(ax, 0.37 * j + 0.01 * k, q);
      dcm(q, R);
      double a1[3], a2[3], t1[3], t2[3];
      SD_CHECK(orbit_accel_I(&p, t, r, a1) == ORBIT_OK);
      orbit_field_accel(&f, r, a2);
      SD_CHECK(orbit_gg_torque_R(&p, t, R, I, t1) == ORBIT_OK);
      orbit_field_gg_torque(&f, R, I, t2);
      for (int i = 0; i < 3; i++) SD_CHECK(a1[i] == a2[i] && t1[i] == t2[i]);
      n++;
    }
  }
  orbit_params z = p;
  z.model = ORBIT_NONE;
  orbit_field f0;
  SD_CHECK(orbit_field_at(&z, 10.0, &f0) == ORBIT_OK);
  const double r1[3] = {5, -3, 2};
  const double R1[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double a[3], tq[3];
  orbit_field_accel(&f0, r1, a);
  orbit_field_gg_torque(&f0, R1, I, tq);
  SD_CHECK(a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0 && tq[0] == 0.0 && tq[1] == 0.0 && tq[2] == 0.0);
  SD_CHECK(orbit_field_at(&p, NAN, &f0) == ORBIT_ENONFINITE);
  SD_CHECK(orbit_field_at(&p, 0.0, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_field_at(NULL, 0.0, &f0) == ORBIT_EINVAL);
  printf("cached field: %d cases bit-identical to orbit_accel_I and orbit_gg_torque_R\n", n);
}

/* Brute force: a rigid cloud of point masses (COM at the origin, full
 * inertia tensor with products), torque sum rho_i x m_i g(R + rho_i) with
 * (a) exact inverse-square gravity: agrees to O(|rho|/a) ~ 1e-6, and (b)
 * the module's own linear field a_I: agrees to round-off (the torque is that
 * field's exact moment, so the world's force and torque are one model). */
static void gg_torque_brute_force(void) {
  orbit_params p = cw500();
  uint64_t seed = 7;
  enum { NM = 8 };
  double m[NM], rho_B[NM][3], com[3] = {0, 0, 0}, M = 0.0;
  for (int i = 0; i < NM; i++) {
    m[i] = 1.0 + urand(&seed) * 0.8;
    for (int j = 0; j < 3; j++) rho_B[i][j] = 0.3 * urand(&seed) + (j == 2 ? 0.2 * (i % 2 ? 1 : -1) : 0.0);
    M += m[i];
    for (int j = 0; j < 3; j++) com[j] += m[i] * rho_B[i][j];
  }
  double I[3][3] = {{0}};
  for (int i = 0; i < NM; i++) {
    for (int j = 0; j < 3; j++) rho_B[i][j] -= com[j] / M;
  }
  for (int i = 0; i < NM; i++) {
    double rr = dot3(rho_B[i], rho_B[i]);
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) I[a][b] += m[i] * ((a == b ? rr : 0.0) - rho_B[i][a] * rho_B[i][b]);
  }
  double worst_exact = 0.0, worst_lin = 0.0;
  for (int k = 0; k < 8; k++) {
    double t = 701.0 * k, ax[3] = {urand(&seed), urand(&seed), urand(&seed)}, q[4], R[3][3];
    axis_angle(ax, 2.5 * urand(&seed), q);
    dcm(q, R);
    double c_I[3] = {40.0 * urand(&seed), 40.0 * urand(&seed), 40.0 * urand(&seed)}; /* body COM in I */
    double o[3], Rc[3];
    SD_CHECK(orbit_radial_I(&p, t, o) == ORBIT_OK);
    for (int j = 0; j < 3; j++) Rc[j] = p.a_m * o[j];
    double tau_ex_I[3] = {0, 0, 0}, tau_lin_I[3] = {0, 0, 0};
    double acom[3];
    SD_CHECK(orbit_accel_I(&p, t, c_I, acom) == ORBIT_OK);
    for (int i = 0; i < NM; i++) {
      double rI[3], pos[3], g[3], aI[3], tq[3];
      matvec(R, rho_B[i], rI);
      /* exact: g(Rc + c + rho); the uniform part g(Rc + c) gives no moment
       * about the COM (sum m rho = 0), subtracting it only saves digits */
      double Rb[3], Rcc[3];
      for (int j = 0; j < 3; j++) {
        Rcc[j] = Rc[j] + c_I[j];
        Rb[j] = Rcc[j] + rI[j];
      }
      double nb = nrm3(Rb), ncc = nrm3(Rcc);
      for (int j = 0; j < 3; j++)
        g[j] = m[i] * (-p.mu_m3ps2 * Rb[j] / (nb * nb * nb) + p.mu_m3ps2 * Rcc[j] / (ncc * ncc * ncc));
      crs3(rI, g, tq);
      for (int j = 0; j < 3; j++) tau_ex_I[j] += tq[j];
      /* the module's linear field at the point mass */
      for (int j = 0; j < 3; j++) pos[j] = c_I[j] + rI[j];
      SD_CHECK(orbit_accel_I(&p, t, pos, aI) == ORBIT_OK);
      for (int j = 0; j < 3; j++) aI[j] = m[i] * (aI[j] - acom[j]);
      crs3(rI, aI, tq);
      for (int j = 0; j < 3; j++) tau_lin_I[j] += tq[j];
    }
    double tau_B[3], tau_I[3];
    SD_CHECK(orbit_gg_torque_q(&p, t, q, I, tau_B) == ORBIT_OK);
    matvec(R, tau_B, tau_I);
    double s = nrm3(tau_I);
    double e_ex = dist3(tau_I, tau_ex_I) / s, e_lin = dist3(tau_I, tau_lin_I) / s;
    worst_exact = fmax(worst_exact, e_ex);
    worst_lin = fmax(worst_lin, e_lin);
    /* exact gravity: the body's own offset from the chief (|c| ~ 40 m)
     * tilts its radial by |c|/a ~ 6e-6 rad; plus O(|rho|/a) */
    SD_CHECK(e_ex <= 1e-4);
    SD_CHECK(e_lin <= 1e-9);
  }
  printf("GG torque vs point masses: exact gravity rel err %.3e, module field %.3e\n", worst_exact,
         worst_lin);
}

/* ---- two-impulse CW transfer ------------------------------------------------ */

/* Hand case, quarter orbit (c = 0, s = 1): from rest at the chief to an
 * along-track offset dy and a cross-track offset dz at rest.
 *   in plane: [1 2; -2 4-3pi/2] (n dv) = (0, dy)  ->  dvy = k =
 *     n dy / (8 - 3pi/2), dvx = -2k; arrival v = (2k, k) -> dv1 = (-2k, -k)
 *   out of plane: (1/n) dvz = dz -> dvz = n dz; arrival vz = 0 -> dv1z = 0
 *   total = sqrt(5 k^2 + (n dz)^2) + sqrt(5) k.
 * Free space (n = 0): dv0 = d/T, dv1 = -d/T. */
static void transfer_hand(void) {
  double n = cw500().n_radps, T = 0.5 * M_PI / n;
  const double dy = 100.0, dz = 50.0;
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xf[6] = {0, dy, dz, 0, 0, 0};
  orbit_cw_transfer tr;
  SD_CHECK(orbit_cw_transfer2(n, T, x0, xf, &tr) == ORBIT_OK);
  double k = n * dy / (8.0 - 1.5 * M_PI);
  double want0[3] = {-2.0 * k, k, n * dz}, want1[3] = {-2.0 * k, -k, 0.0};
  for (int i = 0; i < 3; i++) {
    SD_CHECK_NEAR(tr.dv0_L[i], want0[i], 1e-15);
    SD_CHECK_NEAR(tr.dv1_L[i], want1[i], 1e-15);
  }
  double tot = sqrt(5.0 * k * k + n * n * dz * dz) + sqrt(5.0) * k;
  printf("quarter-orbit transfer dy = 100 m, dz = 50 m (T = %.1f s): dv = %.6e m/s (hand %.6e)\n", T,
         tr.dv_total_mps, tot);
  SD_CHECK_NEAR(tr.dv_total_mps, tot, 1e-15);
  /* free space */
  const double a0[6] = {1, 2, 3, 0.1, 0, 0}, af[6] = {11, 2, -7, 0, 0.2, 0};
  SD_CHECK(orbit_cw_transfer2(0.0, 100.0, a0, af, &tr) == ORBIT_OK);
  double w0[3] = {0.1 - 0.1, 0.0, -0.1}, w1[3] = {-0.1, 0.2, 0.1};
  for (int i = 0; i < 3; i++) {
    SD_CHECK_NEAR(tr.dv0_L[i], w0[i], 1e-16);
    SD_CHECK_NEAR(tr.dv1_L[i], w1[i], 1e-16);
  }
  /* CW with n T << 1 tends to free space (differences O(n T) relative) */
  orbit_cw_transfer fs, cw;
  SD_CHECK(orbit_cw_transfer2(0.0, 10.0, a0, af, &fs) == ORBIT_OK);
  SD_CHECK(orbit_cw_transfer2(n, 10.0, a0, af, &cw) == ORBIT_OK);
  SD_CHECK(fabs(cw.dv_total_mps - fs.dv_total_mps) <= 5.0 * n * 10.0 * fs.dv_total_mps);
  SD_CHECK(fabs(cw.dv_total_mps - fs.dv_total_mps) > 0.0);
}

/* Applying dv0, propagating T, applying dv1 lands on the target state, for
 * seeded random boundary states and times (not multiples of half an orbit);
 * a planar problem at a half orbit (out-of-plane singular, but all its
 * values zero) works; singular T are refused. */
static void transfer_lands(void) {
  double n = cw500().n_radps, P = 2.0 * M_PI / n;
  uint64_t seed = 2024;
  double worst = 0.0;
  for (int k = 0; k < 50; k++) {
    double x0[6], xf[6], T = P * (0.05 + 0.4 * (urand(&seed) + 1.0)); /* 0.05 .. 0.85 orbit */
    if (fabs(T - 0.5 * P) < 0.02 * P) T += 0.05 * P;
    for (int i = 0; i < 3; i++) {
      x0[i] = 100.0 * urand(&seed);
      xf[i] = 100.0 * urand(&seed);
      x0[3 + i] = 0.05 * urand(&seed);
      xf[3 + i] = 0.05 * urand(&seed);
    }
    orbit_cw_transfer tr;
    SD_CHECK(orbit_cw_transfer2(n, T, x0, xf, &tr) == ORBIT_OK);
    double s[6];
    memcpy(s, x0, sizeof s);
    for (int i = 0; i < 3; i++) s[3 + i] += tr.dv0_L[i];
    SD_CHECK(orbit_cw_propagate(n, T, s, s) == ORBIT_OK);
    for (int i = 0; i < 3; i++) s[3 + i] += tr.dv1_L[i];
    double er = dist3(s, xf), ev = dist3(s + 3, xf + 3);
    worst = fmax(worst, er);
    SD_CHECK(er <= 1e-9 && ev <= 1e-12);
    SD_CHECK_NEAR(tr.dv_total_mps, nrm3(tr.dv0_L) + nrm3(tr.dv1_L), 1e-15);
  }
  printf("50 random transfers: max miss %.3e m\n", worst);
  /* half orbit, in-plane problem */
  const double a0[6] = {0, -50, 0, 0, 0, 0}, af[6] = {0, 50, 0, 0, 0, 0};
  orbit_cw_transfer tr;
  SD_CHECK(orbit_cw_transfer2(n, 0.5 * P, a0, af, &tr) == ORBIT_OK);
  SD_CHECK(tr.dv0_L[2] == 0.0 && tr.dv1_L[2] == 0.0);
  /* half orbit with cross-track values, and a whole orbit: singular */
  const double b0[6] = {0, -50, 5, 0, 0, 0};
  SD_CHECK(orbit_cw_transfer2(n, 0.5 * P, b0, af, &tr) == ORBIT_ESINGULAR);
  SD_CHECK(orbit_cw_transfer2(n, P, a0, af, &tr) == ORBIT_ESINGULAR);
  SD_CHECK(orbit_cw_transfer2(n, 2.0 * P, a0, af, &tr) == ORBIT_ESINGULAR);
}

/* ---- bad input ---------------------------------------------------------------- */

static void errors(void) {
  orbit_params p = cw500(), bad = p;
  double v[3] = {1, 2, 3}, w[3] = {0, 0, 0}, q[4] = {1, 0, 0, 0}, out[4] = {9, 9, 9, 9};
  double I[3][3] = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}}, R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double x6[6] = {1, 2, 3, 0, 0, 0}, y6[6], Phi[6][6];
  orbit_cw_transfer tr;
  /* null pointers */
  SD_CHECK(orbit_accel_I(NULL, 0, v, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_accel_I(&p, 0, NULL, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_accel_I(&p, 0, v, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_r_L_from_I(&p, 0, v, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_v_L_from_I(&p, 0, v, NULL, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_v_I_from_L(&p, 0, NULL, v, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_q_LB_from_IB(&p, 0, NULL, out) == ORBIT_EINVAL);
  SD_CHECK(orbit_q_IB_from_LB(&p, 0, q, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_gg_torque_q(&p, 0, q, NULL, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_gg_torque_R(&p, 0, NULL, I, w) == ORBIT_EINVAL);
  SD_CHECK(orbit_radial_I(&p, 0, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_R_LI(&p, 0, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_q_LI(&p, 0, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_cw_propagate(1e-3, 1, NULL, y6) == ORBIT_EINVAL);
  SD_CHECK(orbit_cw_stm(1e-3, 1, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_cw_transfer2(1e-3, 1, x6, x6, NULL) == ORBIT_EINVAL);
  SD_CHECK(orbit_cw_accel_L(1e-3, v, NULL, w) == ORBIT_EINVAL);
  /* bad params */
  bad.model = (orbit_model)3;
  SD_CHECK(orbit_accel_I(&bad, 0, v, w) == ORBIT_EMODEL);
  bad = p;
  bad.n_radps = NAN;
  SD_CHECK(orbit_r_L_from_I(&bad, 0, v, w) == ORBIT_EMOTION);
  bad.n_radps = -1e-3;
  SD_CHECK(orbit_q_LI(&bad, 0, q) == ORBIT_EMOTION);
  /* NaN / inf inputs */
  const double nf[] = {NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 3; k++) {
    double vb[3] = {1, nf[k], 3}, qb[4] = {nf[k], 0, 0, 0}, xb[6] = {0, 0, 0, 0, 0, nf[k]};
    double Ib[3][3] = {{1, 0, 0}, {0, nf[k], 0}, {0, 0, 3}}, Rb[3][3] = {{1, 0, 0}, {0, nf[k], 0}, {0, 0, 1}};
    SD_CHECK(orbit_accel_I(&p, nf[k], v, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_accel_I(&p, 0, vb, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_radial_I(&p, nf[k], w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_R_LI(&p, nf[k], R) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_r_L_from_I(&p, 0, vb, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_r_I_from_L(&p, nf[k], v, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_v_L_from_I(&p, 0, v, vb, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_v_I_from_L(&p, 0, vb, v, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_q_LB_from_IB(&p, 0, qb, out) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_q_IB_from_LB(&p, nf[k], q, out) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_gg_torque_q(&p, 0, qb, I, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_gg_torque_q(&p, 0, q, Ib, w) == ORBIT_EINERTIA);
    SD_CHECK(orbit_gg_torque_R(&p, 0, Rb, I, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_propagate(1e-3, nf[k], x6, y6) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_propagate(1e-3, 1.0, xb, y6) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_propagate(nf[k], 1.0, x6, y6) == ORBIT_EMOTION);
    SD_CHECK(orbit_cw_stm(1e-3, nf[k], Phi) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_accel_L(1e-3, vb, v, w) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_transfer2(1e-3, 100.0, xb, x6, &tr) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_transfer2(1e-3, 100.0, x6, xb, &tr) == ORBIT_ENONFINITE);
    SD_CHECK(orbit_cw_transfer2(1e-3, nf[k], x6, x6, &tr) == ORBIT_ETIME);
  }
  SD_CHECK(memcmp(out, (double[4]){9, 9, 9, 9}, sizeof out) == 0); /* untouched on error */
  /* non-unit attitude, bad inertia, bad rotation, bad n and T */
  double q2[4] = {1.001, 0, 0, 0}, Ia[3][3] = {{1, 0.1, 0}, {0, 2, 0}, {0, 0, 3}};
  double Rs[3][3] = {{1.01, 0, 0}, {0, 1, 0}, {0, 0, 1}}, Rm[3][3] = {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  SD_CHECK(orbit_q_LB_from_IB(&p, 0, q2, out) == ORBIT_EQUAT);
  SD_CHECK(orbit_q_IB_from_LB(&p, 0, q2, out) == ORBIT_EQUAT);
  SD_CHECK(orbit_gg_torque_q(&p, 0, q2, I, w) == ORBIT_EQUAT);
  SD_CHECK(orbit_gg_torque_q(&p, 0, q, Ia, w) == ORBIT_EINERTIA);
  SD_CHECK(orbit_gg_torque_R(&p, 0, Rs, I, w) == ORBIT_EQUAT);
  SD_CHECK(orbit_gg_torque_R(&p, 0, Rm, I, w) == ORBIT_EQUAT); /* reflection */
  SD_CHECK(orbit_cw_propagate(-1e-3, 1.0, x6, y6) == ORBIT_EMOTION);
  SD_CHECK(orbit_cw_stm(-1e-3, 1.0, Phi) == ORBIT_EMOTION);
  SD_CHECK(orbit_cw_transfer2(1e-3, 0.0, x6, x6, &tr) == ORBIT_ETIME);
  SD_CHECK(orbit_cw_transfer2(1e-3, -5.0, x6, x6, &tr) == ORBIT_ETIME);
  SD_CHECK(orbit_cw_transfer2(-1e-3, 5.0, x6, x6, &tr) == ORBIT_EMOTION);
}

SD_TEST_MAIN(SD_CASE(mean_motion_500km), SD_CASE(params_errors), SD_CASE(rk4_vs_cw),
             SD_CASE(cw_ode_fd), SD_CASE(cw_invariants), SD_CASE(cw_special_cases),
             SD_CASE(cw_forced_vs_rk4), SD_CASE(cw_forced_special_cases), SD_CASE(cw_forced_bit_identical),
             SD_CASE(frames_roundtrip), SD_CASE(frames_kinematics), SD_CASE(field_vs_gravity),
             SD_CASE(gg_torque_aligned), SD_CASE(gg_torque_pitch), SD_CASE(gg_torque_brute_force), SD_CASE(field_cached_is_exact),
             SD_CASE(transfer_hand), SD_CASE(transfer_lands), SD_CASE(errors))
