/* summary_text.h — a recording's summary.json as text, for the summary
 * tests (report_summary into a fresh directory, read back, removed).
 * Test-only. */
#ifndef SD_SUMMARY_TEXT_H
#define SD_SUMMARY_TEXT_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "record.h"
#include "report.h"
#include "scenario.h"

/* The summary of recording r of scenario s, the run ended with `reason`
 * and completed; malloc'd text (the caller frees it), NULL on failure. */
static char *summary_text(const scn_scenario *s, const recorder *r, const char *reason) {
  char dir[] = "/tmp/sd_test_summary_XXXXXX";
  if (!mkdtemp(dir)) return NULL;
  const report_run run = {.reason = reason, .completed = 1};
  char path[sizeof dir + 32];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  char *text = NULL;
  if (report_summary(dir, s, r, &run) == 0) {
    FILE *f = fopen(path, "r");
    if (f) {
      text = calloc(1, 1 << 22);
      if (text) fread(text, 1, (1 << 22) - 1, f);
      fclose(f);
    }
  }
  remove(path);
  rmdir(dir);
  return text;
}

#endif
