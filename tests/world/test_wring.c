/* The delay faults' samples of the last ticks (world/wring.h): a sample
 * is found by its tick while its slot is not overwritten, never before
 * tick 0, never for an agent without slots. */
#include <string.h>

#include "sd_test.h"
#include "wring.h"

static void wring_ticks(void) {
  wring r;
  const int depth[3] = {4, 0, 101};
  SD_CHECK(wring_init(&r, 3, depth, sizeof(double)) == 0);
  for (int64_t t = 0; t < 300; t++) {
    const double v0 = (double)t, v2 = 1000.0 + (double)t;
    wring_put(&r, 0, t, &v0);
    wring_put(&r, 1, t, &v0);
    wring_put(&r, 2, t, &v2);
    /* the last depth ticks are there, the one before is overwritten */
    for (int64_t d = 0; d < 4 && d <= t; d++) {
      const double *p = wring_get(&r, 0, t - d);
      SD_CHECK(p != NULL && *p == (double)(t - d));
    }
    if (t >= 4) SD_CHECK(wring_get(&r, 0, t - 4) == NULL);
    if (t >= 100) {
      const double *p = wring_get(&r, 2, t - 100); /* a delay of 100 ticks */
      SD_CHECK(p != NULL && *p == 1000.0 + (double)(t - 100));
    }
    SD_CHECK(wring_get(&r, 1, t) == NULL);
    SD_CHECK(wring_get(&r, 0, t + 1) == NULL);
  }
  SD_CHECK(wring_get(&r, 0, -1) == NULL && wring_get(&r, 3, 299) == NULL);
  const double neg = 5.0;
  wring_put(&r, 0, -1, &neg); /* before tick 0: nothing kept */
  SD_CHECK(wring_get(&r, 0, 299) != NULL && *(const double *)wring_get(&r, 0, 299) == 299.0);
  wring_fini(&r);
  const int bad[1] = {-1};
  SD_CHECK(wring_init(&r, 1, bad, sizeof(double)) == -1);
}

SD_TEST_MAIN(SD_CASE(wring_ticks))
