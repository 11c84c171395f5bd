/* Tests of the multi-stage motion planner (agents/gnc/planner.h).
 *
 * Truths used here, all computed in this file independently of the planner:
 *  - the Euclidean distance (FMM in free space) and the exact geodesic
 *    around a sphere (tangent + great-circle arc + tangent);
 *  - the closed-form Clohessy-Wiltshire solution with a zero-order-hold
 *    input, and from it the discrete controllability Gramian, whose soft-
 *    terminal minimum-energy cost 1/2 d' (W + Qf^-1)^-1 d is the exact
 *    optimum of the unconstrained LQ problem;
 *  - the thrust-limited minimum-energy rest-to-rest transfer of a double
 *    integrator (Pontryagin: u = sat(c (T/2 - t)), in closed form);
 *  - brute-force sampling of the planned trajectory against the map.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "planner.h"
#include "sd_test.h"

static pl_result g_res, g_res2; /* ~30 kB each: static, not on the stack */

/* ---- independent CW model ------------------------------------------------ */

/* sin x / x, (1 - cos x) / x^2, (x - sin x) / x^3 (series near 0). */
static double t_f1(double x) { return fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : sin(x) / x; }
static double t_f2(double x) {
  double s;
  if (fabs(x) < 1e-4) return 0.5 - x * x / 24.0;
  s = sin(0.5 * x);
  return 2.0 * s * s / (x * x);
}
static double t_f3(double x) {
  double x2 = x * x;
  if (fabs(x) < 0.1) return 1.0 / 6.0 - x2 / 120.0 + x2 * x2 / 5040.0;
  return (x - sin(x)) / (x2 * x);
}

/* Discrete CW over t with ZOH input: x+ = A x + B u (closed form: the
 * Clohessy-Wiltshire state transition matrix and its integral). */
static void cw_AB(double n, double t, double A[6][6], double B[6][3]) {
  double a = n * t, c = cos(a), F1 = t_f1(a), F2 = t_f2(a), F3 = t_f3(a);
  double t2 = t * t, t3 = t2 * t;
  memset(A, 0, sizeof(double) * 36);
  memset(B, 0, sizeof(double) * 18);
  A[0][0] = 1.0 + 3.0 * a * a * F2; A[0][3] = t * F1; A[0][4] = 2.0 * n * t2 * F2;
  A[1][0] = -6.0 * a * a * a * F3; A[1][1] = 1.0; A[1][3] = -2.0 * n * t2 * F2;
  A[1][4] = t * (4.0 * F1 - 3.0);
  A[2][2] = c; A[2][5] = t * F1;
  A[3][0] = 3.0 * n * n * t * F1; A[3][3] = c; A[3][4] = 2.0 * n * t * F1;
  A[4][0] = -6.0 * n * a * a * F2; A[4][3] = -2.0 * n * t * F1; A[4][4] = 4.0 * c - 3.0;
  A[5][2] = -n * n * t * F1; A[5][5] = c;
  B[0][0] = t2 * F2; B[0][1] = 2.0 * n * t3 * F3;
  B[1][0] = -2.0 * n * t3 * F3; B[1][1] = t2 * (4.0 * F2 - 1.5);
  B[2][2] = t2 * F2;
  B[3][0] = t * F1; B[3][1] = 2.0 * n * t2 * F2;
  B[4][0] = -2.0 * n * t2 * F2; B[4][1] = t * (4.0 * F1 - 3.0);
  B[5][2] = t * F1;
}

static void cw_prop(double n, double t, const double x[6], const double u[3], double y[6]) {
  double A[6][6], B[6][3];
  cw_AB(n, t, A, B);
  for (int i = 0; i < 6; i++) {
    y[i] = 0.0;
    for (int j = 0; j < 6; j++) y[i] += A[i][j] * x[j];
    for (int j = 0; j < 3; j++) y[i] += B[i][j] * u[j];
  }
}

/* Solve M z = r (6x6, Gauss-Jordan with partial pivoting). */
static int solve6(double M[6][6], double r[6], double z[6]) {
  double a[6][7];
  for (int i = 0; i < 6; i++) {
    for (int j = 0; j < 6; j++) a[i][j] = M[i][j];
    a[i][6] = r[i];
  }
  for (int c = 0; c < 6; c++) {
    int piv = c;
    for (int i = c + 1; i < 6; i++)
      if (fabs(a[i][c]) > fabs(a[piv][c])) piv = i;
    if (a[piv][c] == 0.0) return -1;
    for (int j = 0; j < 7; j++) {
      double tmp = a[c][j];
      a[c][j] = a[piv][j];
      a[piv][j] = tmp;
    }
    for (int i = 0; i < 6; i++) {
      if (i == c) continue;
      double f = a[i][c] / a[c][c];
      for (int j = c; j < 7; j++) a[i][j] -= f * a[c][j];
    }
  }
  for (int i = 0; i < 6; i++) z[i] = a[i][6] / a[i][i];
  return 0;
}

/* ---- geometry ------------------------------------------------------------ */

static double dist3(const double a[3], const double b[3]) {
  double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return sqrt(dx * dx + dy * dy + dz * dz);
}

static double core_dist(const pl_obstacle *o, const double p[3]) {
  if (o->kind == PL_SPHERE) return dist3(o->a, p);
  double ab[3], ap[3], L2 = 0.0, t = 0.0, q[3];
  for (int i = 0; i < 3; i++) {
    ab[i] = o->b[i] - o->a[i];
    ap[i] = p[i] - o->a[i];
    L2 += ab[i] * ab[i];
    t += ap[i] * ab[i];
  }
  t = L2 > 0.0 ? t / L2 : 0.0;
  if (t < 0.0) t = 0.0;
  if (t > 1.0) t = 1.0;
  for (int i = 0; i < 3; i++) q[i] = o->a[i] + t * ab[i];
  return dist3(q, p);
}

/* Geodesic around a sphere of radius R from A to B with |A-C| = a,
 * |B-C| = b and angle ACB = ang, when the segment AB meets the sphere. */
static double sphere_geodesic(double R, double a, double b, double ang) {
  return sqrt(a * a - R * R) + sqrt(b * b - R * R) + R * (ang - acos(R / a) - acos(R / b));
}

/* Brute force over the trajectory of r: `per_step` instants per step by the
 * closed-form CW propagation of this file.  Counts instants in an occupied
 * voxel (pl_map_occupied) and returns the smallest margin
 * ||p - core|| - (radius + margin) over the obstacles. */
static double brute_force(const pl_map *m, const pl_result *r, const pl_obstacle *obs, int nobs,
                          double margin, int per_step, long *n_occupied) {
  double worst = INFINITY;
  *n_occupied = 0;
  for (int k = 0; k < r->n; k++)
    for (int s = 0; s <= per_step; s++) {
      double y[6];
      if (s == per_step && k + 1 < r->n) continue;
      cw_prop(r->n_radps, r->dt_s * s / per_step, r->x[k], r->u[k], y);
      int occ = pl_map_occupied(m, y);
      SD_CHECK(occ == 0 || occ == 1);
      if (occ == 1) (*n_occupied)++;
      for (int o = 0; o < nobs; o++) {
        double c = core_dist(&obs[o], y) - (obs[o].radius_m + margin);
        if (c < worst) worst = c;
      }
    }
  return worst;
}

/* Deterministic generator (splitmix64). */
static uint64_t rng_next(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double rng_uni(uint64_t *s, double lo, double hi) {
  return lo + (hi - lo) * ((double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0));
}

/* ---- stage 1 -------------------------------------------------------------- */

/* FMM arrival distances in free space against the Euclidean distance d.
 * d is convex, so its one-sided differences never exceed its gradient: d is
 * a subsolution of the monotone upwind scheme, hence T >= d everywhere.
 * The first-order scheme's error for a point source grows as h log(1/h)
 * (checked against h (1 + ln(R/h)), a conservative constant on that rate),
 * and halving h must shrink it (first order with the log factor: a ratio of
 * about 0.55-0.65, checked < 0.75). */
static void fmm_free_space(void) {
  double err[2];
  const double start[3] = {-10.1, -7.3, 4.9}, goal[3] = {0.03, 0.02, -0.04};
  const double dsg = dist3(start, goal);
  for (int pass = 0; pass < 2; pass++) {
    pl_params p;
    pl_map *m = NULL;
    pl_fmm_out o;
    double h = pass == 0 ? 0.5 : 0.25, emin = INFINITY, emax = -INFINITY, rmax = 0.0;
    long n_fin = 0;
    pl_default_params(&p);
    p.cell_m = h;
    p.fmm_pad_m = 3.0;
    SD_CHECK(pl_map_create(&m, &p) == 0);
    SD_CHECK(pl_fmm(m, &p, start, goal, NULL, 0, NULL, 0, &o) == 0);
    long nc = (long)o.nx * o.ny * o.nz;
    double *T = malloc(sizeof(double) * (size_t)nc);
    SD_CHECK(T != NULL);
    SD_CHECK(pl_fmm(m, &p, start, goal, T, 1, NULL, 0, &o) == PL_EGRID);
    SD_CHECK(pl_fmm(m, &p, start, goal, T, nc, NULL, 0, &o) == 0);
    for (int k = 0; k < o.nz; k++)
      for (int j = 0; j < o.ny; j++)
        for (int i = 0; i < o.nx; i++) {
          double c[3] = {o.origin[0] + i * h, o.origin[1] + j * h, o.origin[2] + k * h};
          double d = dist3(c, goal), t = T[((long)k * o.ny + j) * o.nx + i], e = t - d;
          pl_obstacle seg = {PL_CAPSULE, {start[0], start[1], start[2]},
                             {goal[0], goal[1], goal[2]}, 0.0};
          /* The domain (cells within pad of the segment) is convex: its
           * geodesics are straight and every cell in it is reached. */
          if (core_dist(&seg, c) <= p.fmm_pad_m) SD_CHECK(isfinite(t));
          if (!isfinite(t)) continue;
          n_fin++;
          if (e < emin) emin = e;
          if (e > emax) emax = e;
          if (d > rmax) rmax = d;
        }
    printf("fmm free space h=%.3f m: %ld cells (%ld in the domain), arrival - distance in "
           "[%.3g, %.3g] m (bound %.3g), path %.4f m vs straight %.4f m\n",
           h, nc, n_fin, emin, emax, h * (1.0 + log(rmax / h)), o.path_len_m, dsg);
    SD_CHECK(emin >= -1e-9);
    SD_CHECK(emax <= h * (1.0 + log(rmax / h)));
    /* The gradient-descent path follows the straight line to within a cell. */
    SD_CHECK(o.path_len_m >= dsg - 1e-9 && o.path_len_m <= dsg + h);
    err[pass] = emax;
    free(T);
    pl_map_destroy(m);
  }
  printf("fmm free space: error ratio h/2 : h = %.3f\n", err[1] / err[0]);
  SD_CHECK(err[1] < 0.75 * err[0]);
}

/* The FMM path around a sphere on the straight line against the exact
 * geodesic.  The map's occupied voxels contain the ball of radius
 * r + margin and lie inside the ball of r + margin + sqrt(3) h, so the
 * path must be at least the geodesic around the first (minus a cell of
 * corner cutting) and at most the geodesic around the second plus a few
 * cells (first-order FMM error); and it must converge as h halves. */
static void fmm_sphere_geodesic(void) {
  const double c[3] = {0.1, 0.05, -0.02}, r = 3.0;
  const double start[3] = {-6.9, 0.05, -0.02}, goal[3] = {7.1, 0.05, -0.02};
  double excess[2];
  for (int pass = 0; pass < 2; pass++) {
    pl_params p;
    pl_map *m = NULL;
    pl_fmm_out o;
    static double path[PL_MAX_PATH][3];
    const double h = pass == 0 ? 0.5 : 0.25;
    pl_obstacle ob = {PL_SPHERE, {c[0], c[1], c[2]}, {0, 0, 0}, r};
    pl_default_params(&p);
    p.cell_m = h;
    p.fmm_dilate_cells = 0;
    SD_CHECK(pl_map_create(&m, &p) == 0);
    SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == 0);
    SD_CHECK(pl_fmm(m, &p, start, goal, NULL, 0, path, PL_MAX_PATH, &o) == 0);
    const double Rin = r + p.margin_m, Rout = Rin + sqrt(3.0) * h;
    const double a = dist3(start, c), b = dist3(goal, c);
    const double gin = sphere_geodesic(Rin, a, b, M_PI), gout = sphere_geodesic(Rout, a, b, M_PI);
    double dmin = INFINITY;
    for (int i = 0; i < o.n_path && i < PL_MAX_PATH; i++) {
      double d = dist3(path[i], c);
      if (d < dmin) dmin = d;
    }
    printf("fmm sphere h=%.2f m: path %.4f m, arrival %.4f m, geodesic r+margin %.4f m, "
           "r+margin+sqrt3 h %.4f m, straight %.4f m, closest %.3f m (r+margin %.3f)\n",
           h, o.path_len_m, o.start_arrival_m, gin, gout, dist3(start, goal), dmin, Rin);
    SD_CHECK(o.n_path <= PL_MAX_PATH);
    SD_CHECK(o.path_len_m >= gin - h);
    SD_CHECK(o.path_len_m <= gout + 3.0 * h);
    SD_CHECK(o.start_arrival_m >= gin - h && o.start_arrival_m <= gout + 3.0 * h);
    SD_CHECK(dmin >= Rin - h);
    excess[pass] = o.path_len_m - gin;
    pl_map_destroy(m);
  }
  SD_CHECK(excess[1] < excess[0]);
}

/* ---- stage 2: LQ against the Gramian ------------------------------------ */

static void lq_gramian(void) {
  pl_params p;
  pl_map *m = NULL;
  const double x0[6] = {10.0, -20.0, 3.0, 0.01, 0.0, -0.005};
  const double xg[6] = {0.0, 5.0, 0.0, 0.0, 0.0, 0.0};
  const double T = 600.0;
  pl_default_params(&p);
  p.n_steps = 60;
  p.w_track = 0.0;     /* stage 2 is then the pure soft-terminal min-energy problem */
  p.u_max_mps2 = 1.0;  /* far above the optimum's peak: stage 3 unconstrained too */
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_plan(m, &p, x0, xg, T, PL_WARM_3STAGE, &g_res) == 0);

  /* Closed form: W = sum_k A^(N-1-k) B R^-1 B' A'^(N-1-k), R = w_u dt I,
   * d = x_g - A^N x_0, J* = 1/2 d' (W + Qf^-1)^-1 d. */
  const int N = p.n_steps;
  const double dt = T / N, n = p.n_radps;
  double A[6][6], B[6][3], W[6][6] = {{0}}, Phi[6][6], d[6], z[6], Jstar = 0.0, Jhard = 0.0;
  cw_AB(n, dt, A, B);
  /* M_j = A^j B; W = sum_j M_j M_j' / (w_u dt). */
  double M[6][3];
  memcpy(M, B, sizeof M);
  for (int j = 0; j < N; j++) {
    for (int r = 0; r < 6; r++)
      for (int c = 0; c < 6; c++)
        for (int i = 0; i < 3; i++) W[r][c] += M[r][i] * M[c][i] / (p.w_u * dt);
    double Mn[6][3] = {{0}};
    for (int r = 0; r < 6; r++)
      for (int i = 0; i < 3; i++)
        for (int q = 0; q < 6; q++) Mn[r][i] += A[r][q] * M[q][i];
    memcpy(M, Mn, sizeof M);
  }
  /* Phi = A^N */
  memset(Phi, 0, sizeof Phi);
  for (int i = 0; i < 6; i++) Phi[i][i] = 1.0;
  for (int j = 0; j < N; j++) {
    double P2[6][6] = {{0}};
    for (int r = 0; r < 6; r++)
      for (int c = 0; c < 6; c++)
        for (int q = 0; q < 6; q++) P2[r][c] += A[r][q] * Phi[q][c];
    memcpy(Phi, P2, sizeof Phi);
  }
  for (int r = 0; r < 6; r++) {
    d[r] = xg[r];
    for (int c = 0; c < 6; c++) d[r] -= Phi[r][c] * x0[c];
  }
  double Wq[6][6];
  memcpy(Wq, W, sizeof Wq);
  for (int i = 0; i < 3; i++) {
    Wq[i][i] += 1.0 / p.w_pf;
    Wq[3 + i][3 + i] += 1.0 / p.w_vf;
  }
  SD_CHECK(solve6(Wq, d, z) == 0);
  for (int i = 0; i < 6; i++) Jstar += 0.5 * d[i] * z[i];
  memcpy(Wq, W, sizeof Wq);
  SD_CHECK(solve6(Wq, d, z) == 0);
  for (int i = 0; i < 6; i++) Jhard += 0.5 * d[i] * z[i];

  printf("lq: stage 2 J2 = %.12e in %d iteration(s) (%d passes), Gramian J* = %.12e, "
         "rel diff %.2e; hard-terminal 1/2 d'W^-1 d = %.12e; stage 3 J = %.12e (%d it); "
         "goal err %.2e m %.2e m/s\n",
         g_res.stage[1].cost, g_res.stage[1].iterations, g_res.stage[1].passes, Jstar,
         fabs(g_res.stage[1].cost - Jstar) / Jstar, Jhard, g_res.cost, g_res.stage[2].iterations,
         g_res.goal_err_m, g_res.goal_err_mps);
  SD_CHECK(fabs(g_res.stage[1].cost - Jstar) <= 1e-6 * Jstar);
  SD_CHECK(g_res.stage[1].iterations == 1);
  SD_CHECK(fabs(g_res.cost - Jstar) <= 1e-6 * Jstar);
  SD_CHECK(Jhard >= Jstar && Jhard <= Jstar * (1.0 + 1e-3));
  SD_CHECK(g_res.success == 1);
  SD_CHECK(g_res.check_err == 0);

  /* Cold stage 3 (zero controls, box never active) lands on the same optimum. */
  SD_CHECK(pl_plan(m, &p, x0, xg, T, PL_COLD_STAGE3, &g_res2) == 0);
  printf("lq: cold stage 3 J = %.12e in %d iteration(s)\n", g_res2.cost, g_res2.stage[2].iterations);
  SD_CHECK(fabs(g_res2.cost - Jstar) <= 1e-6 * Jstar);
  SD_CHECK(g_res2.stage[2].iterations == 1);
  SD_CHECK(g_res2.stage[0].ran == 0 && g_res2.stage[1].ran == 0);
  pl_map_destroy(m);
}

/* ---- stage 3: thrust limit ----------------------------------------------- */

/* Free space (n = 0), a 1-D rest-to-rest move of d in T whose unconstrained
 * optimum peaks at 6 d / T^2 > U.  The thrust-limited optimum is
 * u(t) = sat_U(c (T/2 - t)); with s1 = U / c: d = U (T^2/4 - s1^2/3) and
 * J = int 1/2 u^2 dt = U^2 (T/2 - 2 s1 / 3).  The discrete ZOH plan is a
 * feasible control of the continuous problem, so J_plan >= J (up to the
 * soft terminal's tiny miss), and it can represent the continuous optimum
 * to first order in dt / T. */
static void thrust_limit(void) {
  pl_params p;
  pl_map *m = NULL;
  const double D = 6.0, T = 100.0;
  const double x0[6] = {0, 0, 0, 0, 0, 0}, xg[6] = {D, 0, 0, 0, 0, 0};
  pl_default_params(&p);
  p.n_radps = 0.0;
  p.n_steps = 100;
  const double U = p.u_max_mps2;
  SD_CHECK(6.0 * D / (T * T) > 1.2 * U); /* the unconstrained optimum violates the box */
  SD_CHECK(D < U * T * T / 4.0);         /* and the transfer is feasible */
  const double s1 = sqrt(3.0 * (T * T / 4.0 - D / U));
  const double Jc = U * U * (T / 2.0 - 2.0 * s1 / 3.0);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  for (int mode = 0; mode < 2; mode++) {
    SD_CHECK(pl_plan(m, &p, x0, xg, T, mode, &g_res) == 0);
    const double dt = g_res.dt_s;
    double dev = 0.0;
    for (int k = 0; k < g_res.n; k++) {
      double tm = (k + 0.5) * dt, us = (U / s1) * (T / 2.0 - tm);
      if (us > U) us = U;
      if (us < -U) us = -U;
      if (fabs(g_res.u[k][0] - us) > dev) dev = fabs(g_res.u[k][0] - us);
    }
    printf("thrust limit (%s): max|u| = %.9e (U = %.9e), effort %.9e vs continuous optimum "
           "%.9e (rel %+.2e), max |u_k - u*(t_k+dt/2)| = %.3f U, %d it, %d outer, goal err "
           "%.2e m\n",
           mode == 0 ? "warm" : "cold", g_res.max_u_mps2, U, g_res.effort, Jc,
           (g_res.effort - Jc) / Jc, dev / U, g_res.stage[2].iterations, g_res.stage[2].outer,
           g_res.goal_err_m);
    SD_CHECK(g_res.max_u_mps2 <= U * (1.0 + 1e-6));
    SD_CHECK(g_res.thrust_violation <= 1e-6);
    SD_CHECK(g_res.success == 1);
    SD_CHECK(g_res.effort >= Jc * (1.0 - 1e-4));
    SD_CHECK(g_res.effort <= Jc * (1.0 + 2.0 * dt / T));
    SD_CHECK(dev <= 0.1 * U);
  }
  pl_map_destroy(m);
}

/* ---- stage 3: keep-out ---------------------------------------------------- */

static void keepout_sphere_on_line(void) {
  pl_params p;
  pl_map *m = NULL;
  const double x0[6] = {0.0, -15.0, 0.0, 0, 0, 0}, xg[6] = {0.0, 15.0, 0.0, 0, 0, 0};
  pl_obstacle obs[2] = {{PL_SPHERE, {0.0, 0.0, 0.0}, {0, 0, 0}, PL_BUS_RADIUS_M},
                        {PL_CAPSULE, {0.3, 0.0, 0.0}, {4.0, 0.0, 0.0}, 0.06}};
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_map_set_obstacles(m, obs, 2) == 0);
  /* The straight line between start and goal crosses the bus. */
  SD_CHECK(core_dist(&obs[0], (const double[3]){0, 0, 0}) == 0.0);
  for (int mode = 0; mode < 2; mode++) {
    long nocc = 0;
    pl_violation v;
    int e = pl_plan(m, &p, x0, xg, 400.0, mode, &g_res);
    SD_CHECK(e == 0);
    double worst = brute_force(m, &g_res, obs, 2, p.margin_m, 50, &nocc);
    printf("keep-out (%s): success %d, conv %d, stage-3 %d it %d outer, cost %.4e, dv %.4f m/s, "
           "keep-out violation %.2e m, brute force: %ld occupied samples, min clearance to the "
           "inflated shape %.3f m, check %d\n",
           mode == 0 ? "warm" : "cold", g_res.success, g_res.converged, g_res.stage[2].iterations,
           g_res.stage[2].outer, g_res.cost, g_res.delta_v_mps, g_res.keepout_violation_m, nocc,
           worst, g_res.check_err);
    if (mode == PL_WARM_3STAGE) SD_CHECK(g_res.success == 1);
    if (g_res.success) {
      SD_CHECK(pl_check(m, &g_res, 10, &v) == 0);
      SD_CHECK(nocc == 0);
      SD_CHECK(worst > 0.0);
      SD_CHECK(g_res.keepout_violation_m <= p.ko_tol_m);
      SD_CHECK(g_res.max_u_mps2 <= p.u_max_mps2);
    }
  }
  pl_map_destroy(m);
}

/* Random swarms as in the bench: every successful plan is clean under a
 * brute-force sampling of 50 instants a step (pl_map_occupied and the
 * distance to every inflated shape), and most cases succeed. */
static void random_swarm_paths_clean(void) {
  pl_params p;
  pl_map *m = NULL;
  uint64_t seed = 12345;
  int ok = 0, cases = 8;
  pl_default_params(&p);
  p.n_steps = 80;
  SD_CHECK(pl_map_create(&m, &p) == 0);
  for (int c = 0; c < cases; c++) {
    double x0[6] = {0}, xg[6] = {0}, dir[3], L = rng_uni(&seed, 10.0, 40.0), nrm = 0.0;
    for (int i = 0; i < 3; i++) {
      dir[i] = rng_uni(&seed, -1.0, 1.0);
      nrm += dir[i] * dir[i];
    }
    nrm = sqrt(nrm);
    for (int i = 0; i < 3; i++) {
      x0[i] = rng_uni(&seed, -20.0, 20.0);
      xg[i] = x0[i] + L * dir[i] / nrm;
    }
    pl_obstacle obs[12];
    int nobs = 0, tries = 0;
    int want = 3 + (int)(rng_next(&seed) % 4);
    while (nobs < want && tries++ < 200) {
      double t = rng_uni(&seed, 0.15, 0.85), o[3];
      for (int i = 0; i < 3; i++) o[i] = x0[i] + t * (xg[i] - x0[i]) + rng_uni(&seed, -1.5, 1.5);
      pl_obstacle ob = {PL_SPHERE, {o[0], o[1], o[2]}, {0, 0, 0}, PL_BUS_RADIUS_M};
      if (rng_next(&seed) % 2) {
        ob.kind = PL_CAPSULE;
        ob.radius_m = 0.06;
        double ax = (rng_next(&seed) % 2) ? 1.0 : -1.0, len = rng_uni(&seed, 1.0, 5.0);
        ob.b[0] = o[0] + ax * len;
        ob.b[1] = o[1];
        ob.b[2] = o[2];
      }
      double rk = ob.radius_m + p.margin_m + sqrt(3.0) * p.cell_m + p.clearance_m + 0.5;
      if (core_dist(&ob, x0) <= rk || core_dist(&ob, xg) <= rk) continue;
      obs[nobs++] = ob;
    }
    SD_CHECK(pl_map_set_obstacles(m, obs, nobs) == 0);
    int e = pl_plan(m, &p, x0, xg, 400.0, PL_WARM_3STAGE, &g_res);
    long nocc = 0;
    double worst = e == 0 ? brute_force(m, &g_res, obs, nobs, p.margin_m, 50, &nocc) : NAN;
    printf("random %d: %.1f m, %d obstacles: ret %d success %d, %d it, min clearance %.3f m, "
           "%ld occupied samples\n",
           c, L, nobs, e, e == 0 && g_res.success, g_res.stage[2].iterations, worst, nocc);
    if (e == 0 && g_res.success) {
      ok++;
      SD_CHECK(nocc == 0);
      SD_CHECK(worst > 0.0);
    }
  }
  printf("random: %d / %d succeeded\n", ok, cases);
  SD_CHECK(ok >= cases / 2);
  pl_map_destroy(m);
}

/* ---- map, check, replanning --------------------------------------------- */

/* The map's inflation: every point within radius + margin of a core is in an
 * occupied voxel, every point farther than radius + margin + sqrt(3) cell is
 * free (brute force over a grid of points finer than the voxels). */
static void map_inflation(void) {
  pl_params p;
  pl_map *m = NULL;
  pl_map_info info;
  pl_obstacle obs[2] = {{PL_SPHERE, {1.03, -2.2, 0.4}, {0, 0, 0}, PL_BUS_RADIUS_M},
                        {PL_CAPSULE, {-3.0, 1.0, 0.1}, {-0.5, 3.0, -1.0}, 0.06}};
  long n_in = 0, n_out = 0, bad_in = 0, bad_out = 0;
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_map_set_obstacles(m, obs, 2) == 0);
  SD_CHECK(pl_map_get_info(m, &info) == 0);
  for (double x = -6.0; x <= 5.0; x += 0.0731)
    for (double y = -6.0; y <= 6.0; y += 0.0693)
      for (double z = -4.0; z <= 4.0; z += 0.0817) {
        double q[3] = {x, y, z}, dmin = INFINITY;
        for (int o = 0; o < 2; o++) {
          double d = core_dist(&obs[o], q) - obs[o].radius_m - p.margin_m;
          if (d < dmin) dmin = d;
        }
        int occ = pl_map_occupied(m, q);
        if (dmin <= 0.0) {
          n_in++;
          if (occ != 1) bad_in++;
        } else if (dmin > sqrt(3.0) * p.cell_m) {
          n_out++;
          if (occ != 0) bad_out++;
        }
      }
  printf("map: %ld occupied voxels; %ld points inside the inflated shapes (%ld free), %ld beyond "
         "sqrt(3) cell (%ld occupied)\n",
         info.n_occupied, n_in, bad_in, n_out, bad_out);
  SD_CHECK(n_in > 1000 && n_out > 1000);
  SD_CHECK(bad_in == 0 && bad_out == 0);
  SD_CHECK(info.n_obstacles == 2 && info.n_occupied > 0);
  pl_map_destroy(m);
}

static void map_version(void) {
  pl_params p;
  pl_map *m = NULL;
  pl_obstacle a = {PL_SPHERE, {5, 0, 0}, {9, 9, 9}, 0.3}, b = a;
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_map_version(m) == 0);
  SD_CHECK(pl_map_set_obstacles(m, &a, 1) == 0);
  SD_CHECK(pl_map_version(m) == 1);
  b.b[0] = -1.0; /* b is ignored for a sphere: the same set */
  SD_CHECK(pl_map_set_obstacles(m, &b, 1) == 0);
  SD_CHECK(pl_map_version(m) == 1);
  b.a[1] = 0.5;
  SD_CHECK(pl_map_set_obstacles(m, &b, 1) == 0);
  SD_CHECK(pl_map_version(m) == 2);
  SD_CHECK(pl_map_occupied(m, (const double[3]){5, 0.5, 0}) == 1);
  SD_CHECK(pl_map_set_obstacles(m, NULL, 0) == 0);
  SD_CHECK(pl_map_version(m) == 3);
  SD_CHECK(pl_map_occupied(m, (const double[3]){5, 0.5, 0}) == 0);
  /* An invalid set leaves the map unchanged. */
  b.radius_m = NAN;
  SD_CHECK(pl_map_set_obstacles(m, &b, 1) == PL_ENONFINITE);
  SD_CHECK(pl_map_version(m) == 3);
  pl_map_destroy(m);
}

/* A plan made on an empty map collides once a bus appears on it: the map's
 * version changes, the old plan is stale and fails the check, the new plan
 * is clean. */
static void replan_on_map_change(void) {
  pl_params p;
  pl_map *m = NULL;
  pl_violation v;
  const double x0[6] = {-12, 3, 1, 0, 0, 0}, xg[6] = {12, -4, -1, 0, 0, 0};
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_plan(m, &p, x0, xg, 400.0, PL_WARM_3STAGE, &g_res) == 0);
  SD_CHECK(g_res.success == 1);
  SD_CHECK(pl_plan_stale(m, &g_res) == 0);
  int mid = g_res.n / 2;
  pl_obstacle ob = {PL_SPHERE, {g_res.x[mid][0], g_res.x[mid][1], g_res.x[mid][2]}, {0, 0, 0},
                    PL_BUS_RADIUS_M};
  SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == 0);
  SD_CHECK(pl_plan_stale(m, &g_res) == 1);
  SD_CHECK(pl_check(m, &g_res, 10, &v) == PL_ECOLLISION);
  printf("replan: old plan enters a voxel at t = %.1f s (step %d, kind %d)\n", v.t_s, v.step, v.kind);
  SD_CHECK(v.step >= 0 && v.step <= mid);
  SD_CHECK(pl_plan(m, &p, x0, xg, 400.0, PL_WARM_3STAGE, &g_res2) == 0);
  SD_CHECK(g_res2.success == 1);
  SD_CHECK(pl_plan_stale(m, &g_res2) == 0);
  SD_CHECK(pl_check(m, &g_res2, 10, &v) == 0 && v.step == -1);
  pl_map_destroy(m);
}

/* pl_check can fail: a knot moved off the dynamics, and a plan through an
 * obstacle. */
static void check_detects(void) {
  pl_params p;
  pl_map *m = NULL;
  pl_violation v;
  const double x0[6] = {0, -10, 0, 0, 0, 0}, xg[6] = {0, 10, 0, 0, 0, 0};
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m, &p) == 0);
  SD_CHECK(pl_plan(m, &p, x0, xg, 300.0, PL_WARM_3STAGE, &g_res) == 0);
  SD_CHECK(pl_check(m, &g_res, 10, &v) == 0);
  SD_CHECK(v.dyn_err_m < 1e-9);
  printf("check: dynamics mismatch of the clean plan %.2e m\n", v.dyn_err_m);
  g_res2 = g_res;
  g_res2.x[37][1] += 1e-4;
  SD_CHECK(pl_check(m, &g_res2, 10, &v) == PL_EDYNAMICS);
  SD_CHECK(v.kind == 2 && v.step == 36);
  /* A bus on the planned path (the plan was made without it). */
  pl_obstacle ob = {PL_SPHERE, {g_res.x[60][0], g_res.x[60][1], g_res.x[60][2]}, {0, 0, 0}, 0.3};
  SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == 0);
  SD_CHECK(pl_check(m, &g_res, 10, &v) == PL_ECOLLISION);
  SD_CHECK(v.step < 60 && v.step > 40);
  SD_CHECK(pl_map_occupied(m, v.p) == 1);
  pl_map_destroy(m);
}

/* ---- determinism and errors ----------------------------------------------- */

static void determinism(void) {
  pl_params p;
  pl_map *m1 = NULL, *m2 = NULL;
  const double x0[6] = {-3, -14, 2, 0.01, 0, 0}, xg[6] = {4, 16, -1, 0, 0, 0};
  pl_obstacle obs[3] = {{PL_SPHERE, {0.2, 0.5, 0.3}, {0, 0, 0}, PL_BUS_RADIUS_M},
                        {PL_CAPSULE, {0.5, 0.5, 0.3}, {4.5, 0.5, 0.3}, 0.06},
                        {PL_SPHERE, {2.0, 8.0, -0.5}, {0, 0, 0}, PL_BUS_RADIUS_M}};
  pl_default_params(&p);
  SD_CHECK(pl_map_create(&m1, &p) == 0);
  SD_CHECK(pl_map_create(&m2, &p) == 0);
  SD_CHECK(pl_map_set_obstacles(m1, obs, 3) == 0);
  SD_CHECK(pl_map_set_obstacles(m2, obs, 3) == 0);
  for (int mode = 0; mode < 2; mode++) {
    SD_CHECK(pl_plan(m1, &p, x0, xg, 400.0, mode, &g_res) == 0);
    SD_CHECK(pl_plan(m2, &p, x0, xg, 400.0, mode, &g_res2) == 0);
    SD_CHECK(memcmp(g_res.x, g_res2.x, sizeof g_res.x) == 0);
    SD_CHECK(memcmp(g_res.u, g_res2.u, sizeof g_res.u) == 0);
    SD_CHECK(memcmp(&g_res.cost, &g_res2.cost, sizeof g_res.cost) == 0);
    SD_CHECK(g_res.stage[2].iterations == g_res2.stage[2].iterations);
    SD_CHECK(g_res.success == g_res2.success);
    printf("determinism (%s): bit-identical, success %d, cost %.6e\n", mode == 0 ? "warm" : "cold",
           g_res.success, g_res.cost);
  }
  pl_map_destroy(m1);
  pl_map_destroy(m2);
}

static void bad_inputs(void) {
  pl_params p, q;
  pl_map *m = NULL;
  pl_fmm_out fo;
  const double x0[6] = {0, -10, 0, 0, 0, 0}, xg[6] = {0, 10, 0, 0, 0, 0};
  double bad[6] = {0, -10, 0, 0, 0, 0};
  pl_default_params(&p);
  SD_CHECK(pl_params_check(&p) == 0);
  SD_CHECK(pl_params_check(NULL) == PL_EINVAL);
  SD_CHECK(pl_map_create(NULL, &p) == PL_EINVAL);
  SD_CHECK(pl_map_create(&m, NULL) == PL_EINVAL && m == NULL);
  q = p;
  q.cell_m = NAN;
  SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  SD_CHECK(pl_map_create(&m, &q) == PL_EPARAMS && m == NULL);
  q = p; q.n_steps = PL_MAX_N + 1; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.n_steps = 0; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.u_max_mps2 = 0.0; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.rho_growth = 1.0; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.w_track = -1.0; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.n_radps = INFINITY; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  q = p; q.s3_max_iter = 0; SD_CHECK(pl_params_check(&q) == PL_EPARAMS);
  SD_CHECK(pl_map_create(&m, &p) == 0);

  /* map */
  pl_obstacle ob = {PL_SPHERE, {0, 0, 0}, {0, 0, 0}, 0.3};
  SD_CHECK(pl_map_set_obstacles(NULL, &ob, 1) == PL_EINVAL);
  SD_CHECK(pl_map_set_obstacles(m, NULL, 1) == PL_EINVAL);
  SD_CHECK(pl_map_set_obstacles(m, &ob, -1) == PL_EINVAL);
  SD_CHECK(pl_map_set_obstacles(m, &ob, PL_MAX_OBSTACLES + 1) == PL_EINVAL);
  ob.kind = 7; SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == PL_EINVAL);
  ob.kind = PL_SPHERE; ob.radius_m = -0.1; SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == PL_EINVAL);
  ob.radius_m = 0.3; ob.a[2] = INFINITY; SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == PL_ENONFINITE);
  ob.a[2] = 0.0; ob.kind = PL_CAPSULE; ob.b[0] = NAN;
  SD_CHECK(pl_map_set_obstacles(m, &ob, 1) == PL_ENONFINITE);
  SD_CHECK(pl_map_version(m) == 0);
  SD_CHECK(pl_map_occupied(m, NULL) == PL_EINVAL);
  SD_CHECK(pl_map_occupied(m, (const double[3]){NAN, 0, 0}) == PL_ENONFINITE);
  SD_CHECK(pl_map_occupied(m, (const double[3]){1e6, 0, 0}) == PL_ERANGE);
  SD_CHECK(pl_map_get_info(m, NULL) == PL_EINVAL);
  SD_CHECK(pl_map_version(NULL) == 0);
  pl_map_destroy(NULL);

  /* plan */
  SD_CHECK(pl_plan(NULL, &p, x0, xg, 300.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, NULL, x0, xg, 300.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, NULL, xg, 300.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, NULL, 300.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, xg, 300.0, 0, NULL) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, xg, 300.0, 2, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, xg, 0.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, xg, -5.0, 0, &g_res) == PL_EINVAL);
  SD_CHECK(pl_plan(m, &p, x0, xg, NAN, 0, &g_res) == PL_ENONFINITE);
  bad[3] = NAN;
  SD_CHECK(pl_plan(m, &p, bad, xg, 300.0, 0, &g_res) == PL_ENONFINITE);
  SD_CHECK(pl_plan(m, &p, x0, bad, 300.0, 0, &g_res) == PL_ENONFINITE);
  bad[3] = INFINITY;
  SD_CHECK(pl_plan(m, &p, bad, xg, 300.0, 1, &g_res) == PL_ENONFINITE);
  q = p; q.cell_m = 0.25;
  SD_CHECK(pl_plan(m, &q, x0, xg, 300.0, 0, &g_res) == PL_EMAPPARAMS);
  q = p; q.margin_m = 1.0;
  SD_CHECK(pl_plan(m, &q, x0, xg, 300.0, 0, &g_res) == PL_EMAPPARAMS);
  q = p; q.s3_max_outer = -3;
  SD_CHECK(pl_plan(m, &q, x0, xg, 300.0, 0, &g_res) == PL_EPARAMS);
  /* Start / goal inside a keep-out radius. */
  pl_obstacle near = {PL_SPHERE, {0.5, -10.0, 0.0}, {0, 0, 0}, PL_BUS_RADIUS_M};
  SD_CHECK(pl_map_set_obstacles(m, &near, 1) == 0);
  SD_CHECK(pl_plan(m, &p, x0, xg, 300.0, 0, &g_res) == PL_ESTART);
  SD_CHECK(pl_plan(m, &p, xg, x0, 300.0, 1, &g_res) == PL_EGOAL);
  SD_CHECK(pl_map_set_obstacles(m, NULL, 0) == 0);
  /* Grid too large for the budget. */
  q = p; q.fmm_max_cells = 1000;
  pl_map *mq = NULL;
  SD_CHECK(pl_map_create(&mq, &q) == 0);
  SD_CHECK(pl_plan(mq, &q, x0, xg, 300.0, PL_WARM_3STAGE, &g_res) == PL_EGRID);
  SD_CHECK(g_res.success == 0);
  /* ... which stage 3 alone does not need. */
  SD_CHECK(pl_plan(mq, &q, x0, xg, 300.0, PL_COLD_STAGE3, &g_res) == 0 && g_res.success == 1);
  pl_map_destroy(mq);

  /* check */
  SD_CHECK(pl_plan(m, &p, x0, xg, 300.0, 0, &g_res) == 0);
  SD_CHECK(pl_check(NULL, &g_res, 10, NULL) == PL_EINVAL);
  SD_CHECK(pl_check(m, NULL, 10, NULL) == PL_EINVAL);
  SD_CHECK(pl_check(m, &g_res, 0, NULL) == PL_EINVAL);
  g_res2 = g_res;
  g_res2.n = 0;
  SD_CHECK(pl_check(m, &g_res2, 10, NULL) == PL_EINVAL);
  g_res2 = g_res;
  g_res2.u[3][1] = NAN;
  SD_CHECK(pl_check(m, &g_res2, 10, NULL) == PL_ENONFINITE);
  SD_CHECK(pl_plan_stale(NULL, &g_res) == PL_EINVAL);

  /* fmm */
  SD_CHECK(pl_fmm(m, &p, NULL, xg, NULL, 0, NULL, 0, &fo) == PL_EINVAL);
  SD_CHECK(pl_fmm(m, &p, x0, xg, NULL, 0, NULL, 0, NULL) == PL_EINVAL);
  SD_CHECK(pl_fmm(m, &p, (const double[3]){0, NAN, 0}, xg, NULL, 0, NULL, 0, &fo) == PL_ENONFINITE);
  SD_CHECK(pl_fmm(m, &p, x0, (const double[3]){0, 0, INFINITY}, NULL, 0, NULL, 0, &fo) ==
           PL_ENONFINITE);

  SD_CHECK(strcmp(pl_strerror(PL_ESTART), "start inside an obstacle's keep-out radius") == 0);
  SD_CHECK(strcmp(pl_strerror(12345), "unknown planner error") == 0);
  pl_map_destroy(m);
}

SD_TEST_MAIN(SD_CASE(fmm_free_space), SD_CASE(fmm_sphere_geodesic), SD_CASE(lq_gramian),
             SD_CASE(thrust_limit), SD_CASE(keepout_sphere_on_line),
             SD_CASE(random_swarm_paths_clean), SD_CASE(map_inflation), SD_CASE(map_version),
             SD_CASE(replan_on_map_change), SD_CASE(check_detects), SD_CASE(determinism),
             SD_CASE(bad_inputs))
