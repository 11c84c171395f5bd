/* bench_planner — the planner alone over seeded random swarm cases:
 * three-stage warm-started (PL_WARM_3STAGE) against stage 3 cold-started
 * (PL_COLD_STAGE3), the claim of [paz2023multi] that warm starting is
 * faster and succeeds more often.
 *
 *   bench_planner [--cases N] [--seed S] [--T SECONDS] [--steps N] [--only K] [--verbose]
 * (--only K: case K of the N alone, for debugging)
 *
 * A case (all from the seed, splitmix64): start uniform in a 40 m box, goal
 * 10-40 m away in a uniform direction, both at rest; 3-12 obstacles "from
 * the swarm": other buses (spheres of PL_BUS_RADIUS_M) within 2 m of the
 * straight line, half of them with one or two deployed booms (capsules of
 * 0.06 m radius, 1-5 m long, along +-x or +-y LVLH from the bus); no
 * obstacle's keep-out radius may hold the start or the goal.  Transfer time
 * T = 400 s, default params (planner.h) otherwise.
 * Success = pl_plan returned 0 and result.success (stage 3 converged,
 * violations within tolerance, terminal error within tolerance, pl_check
 * clean).  Time = pl_plan's wall time (reported by the library, never used
 * to stop).  Cost = J of the final trajectory.  Prints a Markdown table.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "planner.h"

static uint64_t rng_next(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double rng_uni(uint64_t *s, double lo, double hi) {
  return lo + (hi - lo) * ((double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0));
}

static double core_dist(const pl_obstacle *o, const double p[3]) {
  double ab[3], L2 = 0.0, t = 0.0, d2 = 0.0;
  if (o->kind == PL_SPHERE) {
    for (int i = 0; i < 3; i++) d2 += (p[i] - o->a[i]) * (p[i] - o->a[i]);
    return sqrt(d2);
  }
  for (int i = 0; i < 3; i++) {
    ab[i] = o->b[i] - o->a[i];
    L2 += ab[i] * ab[i];
    t += (p[i] - o->a[i]) * ab[i];
  }
  t = L2 > 0.0 ? t / L2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  for (int i = 0; i < 3; i++) {
    double q = o->a[i] + t * ab[i] - p[i];
    d2 += q * q;
  }
  return sqrt(d2);
}

typedef struct bench_case {
  double x0[6], xg[6];
  pl_obstacle obs[12];
  int nobs;
} bench_case;

static void make_case(uint64_t *s, const pl_params *p, bench_case *c) {
  double dir[3], nrm = 0.0, L = rng_uni(s, 10.0, 40.0);
  memset(c, 0, sizeof *c);
  for (;;) {
    nrm = 0.0;
    for (int i = 0; i < 3; i++) {
      dir[i] = rng_uni(s, -1.0, 1.0);
      nrm += dir[i] * dir[i];
    }
    if (nrm > 1e-2 && nrm <= 1.0) break;
  }
  nrm = sqrt(nrm);
  for (int i = 0; i < 3; i++) {
    dir[i] /= nrm;
    c->x0[i] = rng_uni(s, -20.0, 20.0);
    c->xg[i] = c->x0[i] + L * dir[i];
  }
  const int want = 3 + (int)(rng_next(s) % 10); /* 3..12 */
  const double extra = p->margin_m + sqrt(3.0) * p->cell_m + p->clearance_m + 0.3;
  int tries = 0;
  while (c->nobs < want && tries++ < 500) {
    double t = rng_uni(s, 0.15, 0.85), o[3];
    for (int i = 0; i < 3; i++) o[i] = c->x0[i] + t * (c->xg[i] - c->x0[i]) + rng_uni(s, -2.0, 2.0);
    pl_obstacle bus = {PL_SPHERE, {o[0], o[1], o[2]}, {0, 0, 0}, PL_BUS_RADIUS_M};
    pl_obstacle add[3];
    int nadd = 0;
    add[nadd++] = bus;
    if (rng_next(s) % 2) {
      int nb = 1 + (int)(rng_next(s) % 2);
      for (int b = 0; b < nb; b++) {
        int axis = (int)(rng_next(s) % 2); /* x or y LVLH */
        double sg = (rng_next(s) % 2) ? 1.0 : -1.0, len = rng_uni(s, 1.0, 5.0);
        pl_obstacle boom = {PL_CAPSULE, {o[0], o[1], o[2]}, {o[0], o[1], o[2]}, 0.06};
        boom.a[axis] += sg * 0.35; /* from the EHS box on the face */
        boom.b[axis] += sg * (0.35 + len);
        add[nadd++] = boom;
      }
    }
    int ok = c->nobs + nadd <= want || c->nobs == 0;
    for (int k = 0; k < nadd && ok; k++) {
      double rk = add[k].radius_m + extra;
      if (core_dist(&add[k], c->x0) <= rk || core_dist(&add[k], c->xg) <= rk) ok = 0;
    }
    if (!ok || c->nobs + nadd > 12) continue;
    for (int k = 0; k < nadd; k++) c->obs[c->nobs++] = add[k];
  }
}

static int cmp_d(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}
static double median(double *v, int n) {
  if (n <= 0) return NAN;
  qsort(v, (size_t)n, sizeof *v, cmp_d);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
static double pct(double *v, int n, double q) {
  if (n <= 0) return NAN;
  qsort(v, (size_t)n, sizeof *v, cmp_d);
  int i = (int)ceil(q * n) - 1;
  return v[i < 0 ? 0 : (i >= n ? n - 1 : i)];
}

static pl_result g_res;

int main(int argc, char **argv) {
  int cases = 100, verbose = 0, steps = -1, only = -1;
  uint64_t seed = 1;
  double T = 400.0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--cases") && i + 1 < argc)
      cases = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = strtoull(argv[++i], NULL, 10);
    else if (!strcmp(argv[i], "--T") && i + 1 < argc)
      T = atof(argv[++i]);
    else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
      steps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--only") && i + 1 < argc)
      only = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--verbose"))
      verbose = 1;
    else {
      fprintf(stderr, "usage: bench_planner [--cases N] [--seed S] [--T SECONDS] [--steps N] [--only K] [--verbose]\n");
      return strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  if (cases < 1 || cases > 100000 || !(T > 0.0)) {
    fprintf(stderr, "bench_planner: bad --cases or --T\n");
    return 2;
  }
  pl_params p;
  pl_default_params(&p);
  if (steps > 0) p.n_steps = steps;
  pl_map *map = NULL;
  int e = pl_map_create(&map, &p);
  if (e != 0) {
    fprintf(stderr, "bench_planner: %s\n", pl_strerror(e));
    return 3;
  }
  double *tm[2], *cost[2], *dv[2], *it[2], *ratio_t, *ratio_c, *t1[2], *t23[2];
  int cheaper = 0, dearer = 0;
  int nok[2] = {0, 0}, nerr[2] = {0, 0}, nconv_fail[2] = {0, 0}, ncheck[2] = {0, 0}, both = 0;
  int only_warm = 0, only_cold = 0;
  double *tall[2];
  for (int m = 0; m < 2; m++) {
    tm[m] = calloc((size_t)cases, sizeof(double));
    tall[m] = calloc((size_t)cases, sizeof(double));
    cost[m] = calloc((size_t)cases, sizeof(double));
    dv[m] = calloc((size_t)cases, sizeof(double));
    it[m] = calloc((size_t)cases, sizeof(double));
    t1[m] = calloc((size_t)cases, sizeof(double));
    t23[m] = calloc((size_t)cases, sizeof(double));
  }
  ratio_t = calloc((size_t)cases, sizeof(double));
  ratio_c = calloc((size_t)cases, sizeof(double));
  long obs_total = 0;
  uint64_t s = seed;
  for (int c = 0; c < cases; c++) {
    bench_case bc;
    make_case(&s, &p, &bc);
    if (only >= 0 && c != only) continue;
    obs_total += bc.nobs;
    e = pl_map_set_obstacles(map, bc.obs, bc.nobs);
    if (e != 0) {
      fprintf(stderr, "bench_planner: case %d: %s\n", c, pl_strerror(e));
      return 3;
    }
    int ok[2];
    double t_case[2], c_case[2];
    for (int m = 0; m < 2; m++) {
      e = pl_plan(map, &p, bc.x0, bc.xg, T, m, &g_res);
      ok[m] = e == 0 && g_res.success;
      t_case[m] = g_res.total_time_s;
      c_case[m] = g_res.cost;
      tall[m][c] = g_res.total_time_s * 1e3;
      if (e != 0)
        nerr[m]++;
      else if (!g_res.converged)
        nconv_fail[m]++;
      else if (g_res.check_err != 0)
        ncheck[m]++;
      if (ok[m]) {
        tm[m][nok[m]] = g_res.total_time_s * 1e3;
        cost[m][nok[m]] = g_res.cost;
        dv[m][nok[m]] = g_res.delta_v_mps;
        it[m][nok[m]] = g_res.stage[1].passes + g_res.stage[2].passes;
        t1[m][nok[m]] = g_res.stage[0].time_s * 1e3;
        t23[m][nok[m]] = (g_res.stage[1].time_s + g_res.stage[2].time_s) * 1e3;
        nok[m]++;
      }
      if (verbose)
        printf("case %3d %-5s obs %2d ret %3d success %d conv %d check %d passes %3d+%3d outer %2d "
               "time %7.1f ms cost %.4e ko %+.1e goal %.1e\n",
               c, m == 0 ? "warm" : "cold", bc.nobs, e, ok[m], g_res.converged, g_res.check_err,
               g_res.stage[1].passes, g_res.stage[2].passes, g_res.stage[2].outer,
               g_res.total_time_s * 1e3, g_res.cost, g_res.keepout_violation_m, g_res.goal_err_m);
    }
    if (ok[0] && ok[1]) {
      ratio_t[both] = t_case[0] / t_case[1];
      ratio_c[both] = c_case[0] / c_case[1];
      if (ratio_c[both] < 0.99) cheaper++;
      if (ratio_c[both] > 1.01) dearer++;
      both++;
    } else if (ok[0]) {
      only_warm++;
    } else if (ok[1]) {
      only_cold++;
    }
  }
  printf("\nPlanner bench: %d seeded cases (seed %llu), T = %.0f s, N = %d, cell %.2f m, "
         "%.1f obstacles per case on average\n\n",
         cases, (unsigned long long)seed, T, p.n_steps, p.cell_m, (double)obs_total / cases);
  printf("| mode | success | errors | not converged | check failed | median time [ms] | "
         "median stage 1 / stages 2+3 [ms] | p90 time [ms] (all cases) | median cost [m^2/s^3] | "
         "median dv [m/s] | median regulator passes |\n");
  printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int m = 0; m < 2; m++) {
    double t_med = median(tm[m], nok[m]);
    double t90 = pct(tall[m], cases, 0.9);
    double c_med = median(cost[m], nok[m]);
    double dv_med = median(dv[m], nok[m]);
    double it_med = median(it[m], nok[m]);
    double t1_med = median(t1[m], nok[m]), t23_med = median(t23[m], nok[m]);
    printf("| %s | %d/%d (%.0f%%) | %d | %d | %d | %.1f | %.1f / %.1f | %.1f | %.4e | %.4f | %.0f |\n",
           m == 0 ? "warm 3-stage" : "cold stage 3", nok[m], cases, 100.0 * nok[m] / cases, nerr[m],
           nconv_fail[m], ncheck[m], t_med, t1_med, t23_med, t90, c_med, dv_med, it_med);
  }
  printf("\nBoth succeeded on %d cases: median time ratio warm/cold %.3f, median cost ratio "
         "warm/cold %.4f (warm cheaper by > 1%% on %d, dearer by > 1%% on %d); only warm "
         "succeeded %d, only cold %d.\n",
         both, median(ratio_t, both), median(ratio_c, both), cheaper, dearer, only_warm, only_cold);
  for (int m = 0; m < 2; m++) {
    free(tm[m]);
    free(tall[m]);
    free(cost[m]);
    free(dv[m]);
    free(it[m]);
    free(t1[m]);
    free(t23[m]);
  }
  free(ratio_t);
  free(ratio_c);
  pl_map_destroy(map);
  return 0;
}
