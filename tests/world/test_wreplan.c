/* When a re-plan is due (world/wreplan.h): an agent out for grace ticks in
 * a row is announced once, at the tick its grace ends (the agreed tick D,
 * effect D + 1), with the revision counting the announcements; one back
 * within its grace is forgotten; two whose graces end at one tick share
 * one re-plan; nothing is ever due when re-plans are off. */
#include <string.h>

#include "sd_test.h"
#include "wreplan.h"

static void wreplan_grace(void) {
  wrp_state s;
  SD_CHECK(wrp_init(&s, 3, 100, 1) == 0);
  unsigned char out[3] = {0, 0, 0};
  int due = 0;
  for (int64_t t = 0; t < 50; t++) due += wrp_step(&s, t, out);
  SD_CHECK(due == 0 && s.revision == 0 && s.effect_tick == -1);
  /* agent 1 out at 50 for 60 ticks: back within its grace, forgotten */
  out[1] = 1;
  for (int64_t t = 50; t < 110; t++) due += wrp_step(&s, t, out);
  out[1] = 0;
  for (int64_t t = 110; t < 120; t++) due += wrp_step(&s, t, out);
  SD_CHECK(due == 0);
  /* out again at 120: due at 220 (out for 100 ticks), once */
  out[1] = 1;
  for (int64_t t = 120; t < 400; t++) {
    const int d = wrp_step(&s, t, out);
    if (d) {
      SD_CHECK(t == 220 && s.revision == 1 && s.effect_tick == 221);
      SD_CHECK(s.due[1] && !s.due[0] && !s.due[2]);
    }
    due += d;
  }
  SD_CHECK(due == 1);
  /* agents 0 and 2 out at the same tick: one re-plan for both */
  out[0] = out[2] = 1;
  due = 0;
  for (int64_t t = 400; t < 600; t++) {
    const int d = wrp_step(&s, t, out);
    if (d) SD_CHECK(t == 500 && s.revision == 2 && s.due[0] && s.due[2] && !s.due[1]);
    due += d;
  }
  SD_CHECK(due == 1 && s.effect_tick == 501);
  wrp_fini(&s);
  /* off: never due */
  SD_CHECK(wrp_init(&s, 1, 0, 0) == 0);
  out[0] = 1;
  for (int64_t t = 0; t < 10; t++) SD_CHECK(wrp_step(&s, t, out) == 0);
  wrp_fini(&s);
}

SD_TEST_MAIN(SD_CASE(wreplan_grace))
