/* bench_phys.c — wall-clock cost of one phys_step for 1, 6 and 24 bodies,
 * and per cubesat for six cubesats with four EHS links each, folded and
 * deployed, and folded frozen ("ehs4 folded|deployed|frozen us_per_sat X";
 * compare bench_bare).
 *
 * Each body is the 1-EHS bus, tumbling, with a fresh wrench every step (as the
 * world does).  For each body count: 5 runs of 2000 steps after 200 warm-up
 * steps; prints the median microseconds per step.  Usage:
 *   bench_phys [steps]          (default 2000)
 * Output, one line per count:  "bodies N  us_per_step X  us_per_body Y".
 * Not a ctest (timing is machine dependent); deploy/bench.sh runs it.
 */
#define _POSIX_C_SOURCE 200809L
#include "phys.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double run(int nbodies, int steps) {
  phys_world *w = NULL;
  if (phys_create(&w, 1.0 / 200.0, 10) != PHYS_OK) return -1.0;
  for (int b = 0; b < nbodies; b++) {
    phys_body_spec s;
    memset(&s, 0, sizeof s);
    s.mass_kg = 30.11;
    s.com_B[0] = 2.41 * 0.22315 / 30.11;
    s.com_B[1] = 2.41 * 0.061255 / 30.11;
    const double I[3][3] = {{0.6581, -0.0302, 0.0}, {-0.0302, 0.7874, 0.0}, {0.0, 0.0, 0.4435}};
    memcpy(s.I_B, I, sizeof I);
    s.half_extents_B[0] = s.half_extents_B[1] = 0.12315;
    s.half_extents_B[2] = 0.227;
    s.q[0] = 1.0;
    s.r[0] = 1.5 * (b % 6);
    s.r[1] = 1.5 * (double)(b / 6);
    s.w_B[0] = 0.01 * (b + 1);
    s.w_B[2] = 0.02;
    if (phys_add_body(w, &s) != b) return -1.0;
  }
  const double f[3] = {0.01, -0.02, 0.0}, t[3] = {0.001, 0.0, -0.002};
  double t0 = 0.0;
  for (int k = 0; k < 200 + steps; k++) {
    if (k == 200) t0 = now_s();
    for (int b = 0; b < nbodies; b++) phys_set_wrench(w, (size_t)b, f, t);
    if (phys_step(w) != PHYS_OK) return -1.0;
  }
  const double us = (now_s() - t0) * 1e6 / steps;
  phys_destroy(w);
  return us;
}

/* Six cubesats with four EHS each (k = SEGS env, default 1), folded,
 * deployed (x = 4 m, J2 = 1 rad) or folded and frozen (phys_freeze, as the
 * world steps a cubesat whose brakes all hold), with a wrench and all
 * twelve joint efforts set every step as the world does.  Median of 5
 * runs, per cubesat. */
enum { EHS_FOLDED, EHS_DEPLOYED, EHS_FROZEN };
static const char *const k_ehs_mode[] = {"folded", "deployed", "frozen"};
static double run_ehs(int mode, int steps) {
  const int deployed = mode == EHS_DEPLOYED;
  phys_world *w = NULL;
  if (phys_create(&w, 1.0 / 200.0, 10) != PHYS_OK) return -1.0;
  const int nb = 6;
  /* ehs_geom_default's values (Table I), written out so this program needs
   * only sd_world */
  const double m_housing = 0.60, m_head = 0.30, m_links = 1.20, m_tip = 0.31;
  const double x_folded = 0.19, reach = 5.026, L_E = 0.05;
  const char *segs = getenv("SEGS");
  for (int b = 0; b < nb; b++) {
    phys_body_spec s;
    memset(&s, 0, sizeof s);
    s.mass_kg = 27.7;
    s.I_B[0][0] = s.I_B[1][1] = 27.7 / 12.0 * (0.2463 * 0.2463 + 0.454 * 0.454);
    s.I_B[2][2] = 27.7 / 12.0 * 2.0 * 0.2463 * 0.2463;
    s.half_extents_B[0] = s.half_extents_B[1] = 0.12315;
    s.half_extents_B[2] = 0.227;
    s.q[0] = 1.0;
    s.r[0] = 12.0 * (b % 6);
    s.r[1] = 12.0 * (double)(b / 6);
    s.w_B[2] = 0.01 * (b + 1);
    s.n_ehs = 4;
    for (int k = 0; k < 4; k++) {
      phys_ehs_spec *e = &s.ehs[k];
      const double sx = k < 2 ? 1.0 : -1.0, sy = (k % 2) == 0 ? 1.0 : -1.0;
      e->C_B[0] = sx * (0.12315 + 0.1);
      e->C_B[1] = sy * 0.061255;
      e->R_BM[0][0] = sx;
      e->R_BM[1][1] = sy;
      e->R_BM[2][2] = sx * sy;
      e->m_housing = m_housing;
      e->m_head = m_head;
      e->m_links = m_links;
      e->m_tip = m_tip;
      e->x_folded = x_folded;
      e->x_max = reach;
      e->L_E = L_E;
      e->segments = segs ? atoi(segs) : 1;
      e->q3_min = e->q2_min = -3.0;
      e->q3_max = e->q2_max = 3.0;
      e->q2 = deployed ? 1.0 : 0.0;
      e->x = deployed ? 4.0 : e->x_folded;
    }
    if (phys_add_body(w, &s) != b) return -1.0;
    if (mode == EHS_FROZEN && phys_freeze(w, (size_t)b) != PHYS_OK) return -1.0;
  }
  const double f[3] = {0.01, -0.02, 0.0}, t[3] = {0.001, 0.0, -0.002};
  double t0 = 0.0;
  for (int k = 0; k < 200 + steps; k++) {
    if (k == 200) t0 = now_s();
    for (int b = 0; b < nb; b++) {
      phys_set_wrench(w, (size_t)b, f, t);
      for (int e = 0; e < 4; e++) phys_set_ehs_effort(w, (size_t)b, e, 1e-4, -1e-4, 0.0);
    }
    if (phys_step(w) != PHYS_OK) return -1.0;
  }
  const double us = (now_s() - t0) * 1e6 / steps / nb;
  phys_destroy(w);
  return us;
}

int main(int argc, char **argv) {
  const int steps = argc > 1 ? atoi(argv[1]) : 2000;
  if (steps <= 0) {
    fprintf(stderr, "usage: bench_phys [steps]\n");
    return 2;
  }
  static const int counts[3] = {1, 6, 24};
  for (int c = 0; c < 3; c++) {
    double r[5];
    for (int i = 0; i < 5; i++) {
      r[i] = run(counts[c], steps);
      if (r[i] < 0.0) {
        fprintf(stderr, "bench_phys: phys error\n");
        return 1;
      }
    }
    qsort(r, 5, sizeof r[0], cmp_double);
    printf("bodies %2d  us_per_step %8.3f  us_per_body %7.3f\n", counts[c], r[2], r[2] / counts[c]);
  }
  for (int mode = EHS_FOLDED; mode <= EHS_FROZEN; mode++) {
    double r[5];
    for (int i = 0; i < 5; i++) {
      r[i] = run_ehs(mode, steps);
      if (r[i] < 0.0) {
        fprintf(stderr, "bench_phys: phys error\n");
        return 1;
      }
    }
    qsort(r, 5, sizeof r[0], cmp_double);
    printf("ehs4 %-8s  us_per_sat %7.3f\n", k_ehs_mode[mode], r[2]);
  }
  return 0;
}
