/* bench_magnet.c — cost of mag_step (and of one mag_field_at per cubesat)
 * for 6, 24 and 96 cubesats' worth of tips (4 each), the buses on a
 * hexagonal (triangular) lattice at 10 m spacing, tips folded 0.35 m out of
 * the +-x faces; every other lattice edge along x docked: the left
 * cubesat's port 0 boom extended to 4.98 m, the right one's port 2 to meet
 * it 40 mm apart.  Prints one Markdown table row per case.  Not a test: no
 * timing is asserted anywhere.
 *
 *   bench_magnet [--quick]     --quick: 6 cubesats, a few steps (ctest)
 */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "magnet.h"

enum { MAX_SATS = 96, TIPS_PER_SAT = 4, MAX_TIPS = MAX_SATS * TIPS_PER_SAT };

static unsigned char mem[1 << 20] __attribute__((aligned(8)));
static mag_tip tips[MAX_TIPS];
static mag_wrench out[MAX_TIPS];

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Lattice site k of n: rows of `cols`, odd rows shifted by half a spacing. */
static void site(int k, int cols, double spacing, double c[3]) {
  const int row = k / cols, col = k % cols;
  c[0] = spacing * (col + 0.5 * (row % 2));
  c[1] = spacing * 0.8660254037844386 * row;
  c[2] = 0.0;
}

static int build(int n_sats, const mag_coil_params *cp) {
  int cols = 1;
  while (cols * cols < n_sats) cols++;
  int n = 0;
  for (int s = 0; s < n_sats; s++) {
    double c[3];
    site(s, cols, 10.0, c);
    for (int port = 0; port < TIPS_PER_SAT; port++) {
      int pol;
      if (mag_port_polarity(port, &pol) != 0) return -1;
      const double sx = port < 2 ? 1.0 : -1.0, sy = port % 2 == 0 ? 0.06 : -0.06;
      double reach = 0.35, y = sy;
      const int col = s % cols;
      /* docked edge: s (even column) port 0 with s + 1 port 2 */
      if (port == 0 && col % 2 == 0 && col + 1 < cols && s + 1 < n_sats) reach = 4.98, y = 0.0;
      if (port == 2 && col % 2 == 1) reach = 4.98, y = 0.0;
      mag_tip *t = &tips[n++];
      t->owner = s + 1;
      t->p_W[0] = c[0] + sx * reach;
      t->p_W[1] = c[1] + y;
      t->p_W[2] = c[2];
      t->u_W[0] = sx;
      t->u_W[1] = 0.0;
      t->u_W[2] = 0.0;
      t->m_Am2 = mag_coil_moment(cp, pol, 0.0);
    }
  }
  return n;
}

int main(int argc, char **argv) {
  const int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
  if (argc > 1 && !quick) {
    fprintf(stderr, "usage: bench_magnet [--quick]\n");
    return 2;
  }
  mag_params p;
  mag_default_params(&p);
  mag_coil_params cp;
  mag_coil_default(&cp);
  const int cases[3] = {6, 24, 96};
  const int n_cases = quick ? 1 : 3;
  printf("| cubesats | tips | pairs | us/step | us/pair | ns/tip | field us/query |\n");
  printf("|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int c = 0; c < n_cases; c++) {
    const int n = build(cases[c], &cp);
    mag_grid g;
    const int max_pairs = 8 * MAX_TIPS;
    if (n < 0 || mag_grid_bytes(MAX_TIPS, max_pairs) > sizeof mem ||
        mag_grid_init(&g, mem, sizeof mem, MAX_TIPS, max_pairs, &p) != 0) {
      fprintf(stderr, "bench_magnet: setup failed\n");
      return 1;
    }
    int rc = mag_step(&g, &p, tips, n, out);
    if (rc != 0) {
      fprintf(stderr, "bench_magnet: mag_step: %s\n", mag_strerror(rc));
      return 1;
    }
    const int iters = quick ? 10 : 200000 / n;
    double sink = 0.0;
    const double t0 = now_s();
    for (int k = 0; k < iters; k++) {
      tips[0].p_W[2] = 1e-9 * (k & 1); /* defeat hoisting; stays within the grid's physics */
      rc |= mag_step(&g, &p, tips, n, out);
      sink += out[0].f_W[0];
    }
    const double t1 = now_s();
    /* one magnetometer query per cubesat at its bus centre */
    int cols = 1;
    while (cols * cols < cases[c]) cols++;
    for (int k = 0; k < iters; k++)
      for (int s = 0; s < cases[c]; s++) {
        double x[3], B[3];
        site(s, cols, 10.0, x);
        rc |= mag_field_at(&g, &p, tips, n, x, B);
        sink += B[0];
      }
    const double t2 = now_s();
    if (rc != 0) {
      fprintf(stderr, "bench_magnet: error %s\n", mag_strerror(rc));
      return 1;
    }
    const double us_step = (t1 - t0) / iters * 1e6;
    const double us_q = (t2 - t1) / ((double)iters * cases[c]) * 1e6;
    printf("| %d | %d | %d | %.3f | %.3f | %.1f | %.3f |\n", cases[c], n, g.n_pairs, us_step,
           g.n_pairs ? us_step / g.n_pairs : 0.0, us_step / n * 1e3, us_q);
    if (sink == 12345.678) printf("%g\n", sink); /* keep the work observable */
  }
  return 0;
}
