/* nav_rng.h — the seeded Gaussian stream of the navigation tests
 * (test_ekf.c, test_nav.c): splitmix64 (Steele, Lea, Flood 2014) +
 * Box-Muller; portable, the same numbers everywhere. */
#ifndef SD_NAV_RNG_H
#define SD_NAV_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct rng {
  uint64_t s;
  int have;
  double spare;
} rng;

static void rng_seed(rng *r, uint64_t seed) {
  r->s = seed;
  r->have = 0;
  r->spare = 0.0;
}

static uint64_t rng_u64(rng *r) {
  uint64_t z = (r->s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* Uniform in (0, 1). */
static double rng_unif(rng *r) { return ((double)(rng_u64(r) >> 11) + 0.5) * 0x1.0p-53; }

static double rng_normal(rng *r) {
  if (r->have) {
    r->have = 0;
    return r->spare;
  }
  const double u1 = rng_unif(r), u2 = rng_unif(r);
  const double m = sqrt(-2.0 * log(u1));
  r->spare = m * sin(2.0 * M_PI * u2);
  r->have = 1;
  return m * cos(2.0 * M_PI * u2);
}

#endif
