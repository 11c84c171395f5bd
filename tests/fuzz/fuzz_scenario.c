/* fuzz_scenario.c — libFuzzer target over the scenario parser (scenario.h)
 * on arbitrary bytes.
 *
 * Beyond "no crash, no leak, no undefined behaviour" (ASan, UBSan,
 * LeakSanitizer) it checks the parser's two promises:
 *  - a refused text gives one error line "ORIGIN:LINE: ..." (no newline);
 *  - an accepted one round-trips: scn_parse(scn_emit(s)) parses again and
 *    emits the same text, and scn_check_runnable answers either way.
 * A broken promise aborts, which libFuzzer reports as a crash with its
 * input.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"

#define ORIGIN "fuzz"

static void fail(const char *what, const char *detail) {
  fprintf(stderr, "fuzz_scenario: %s: %s\n", what, detail ? detail : "(null)");
  abort();
}

/* One error line naming its origin and a line number. */
static void check_error_line(const char *err) {
  const size_t n = strlen(err);
  if (n == 0) fail("refused without an error line", "");
  if (strchr(err, '\n')) fail("error of more than one line", err);
  if (n >= SCN_ERR_LEN) fail("error line not terminated", err);
  if (strncmp(err, ORIGIN ":", sizeof ORIGIN) != 0) fail("error line without its origin", err);
  const char *p = err + sizeof ORIGIN;
  if (*p < '0' || *p > '9') fail("error line without a line number", err);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  const scn_err r = scn_parse(&s, (const char *)data, size, ORIGIN, err);
  if (r != SCN_OK) {
    if (r == SCN_ENOMEM) return 0;
    check_error_line(err);
    return 0;
  }
  char rerr[SCN_ERR_LEN];
  (void)scn_check_runnable(&s, ORIGIN, rerr);
  char *y = scn_emit(&s);
  if (!y) fail("scn_emit", "returned NULL");
  scn_scenario back;
  if (scn_parse(&back, y, strlen(y), ORIGIN, err) != SCN_OK) {
    fprintf(stderr, "%s\n--- emitted text:\n%s\n", err, y);
    fail("the emitted scenario does not parse", err);
  }
  char *y2 = scn_emit(&back);
  if (!y2) fail("scn_emit", "returned NULL");
  if (strcmp(y, y2) != 0) {
    fprintf(stderr, "--- first emit:\n%s\n--- second emit:\n%s\n", y, y2);
    fail("scn_parse(scn_emit(s)) does not reproduce s", "the two emits differ");
  }
  free(y2);
  free(y);
  scn_free(&back);
  scn_free(&s);
  return 0;
}
