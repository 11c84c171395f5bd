/* test_ofault.c — the orchestrator's side of faults without DDS: the
 * per-tick digest in truth.csv and the telemetry gaps (record.h).
 *
 * The recorder is filled with scripted samples as the DDS readers would
 * hand them over; the expectations are the rules of docs/outputs.md and
 * docs/architecture.md ("Faults in the tick protocol").
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "record.h"
#include "scenario.h"
#include "sd_test.h"

/* ---- helpers --------------------------------------------------------- */

static scn_agent agents_[8];

/* n agents (ids 1..n), 10 Hz, 100 s, no tasks, no faults. */
static void scenario(scn_scenario *s, size_t n) {
  scn_defaults(s);
  snprintf(s->name, sizeof s->name, "scripted");
  s->duration_s = 100.0;
  s->control_hz = 10;
  memset(agents_, 0, sizeof agents_);
  for (size_t i = 0; i < n; i++) agents_[i].id = (int32_t)i + 1, agents_[i].ehs_ports = 0;
  s->agents = agents_;
  s->n_agents = n;
}

static void add_truth(recorder *r, int64_t tick, int32_t agent, uint64_t digest) {
  swarm_Truth t;
  memset(&t, 0, sizeof t);
  t.tick = tick;
  t.t_ns = tick * 100000000LL;
  t.agent = agent;
  t.live = 1;
  t.q_LVLH_B[0] = 1.0;
  t.state_digest = digest;
  SD_CHECK(rec_add_truth(r, &t) == 0);
}

/* The text of telemetry/NAME after rec_write_csv into a fresh directory
 * (the caller frees it), NULL on failure. */
static char *csv_text(const recorder *r, const scn_scenario *s, const char *name) {
  char dir[] = "/tmp/sd_test_ofault_XXXXXX";
  if (!mkdtemp(dir)) return NULL;
  char *text = NULL;
  char path[sizeof dir + 32];
  if (rec_write_csv(r, dir, s) == 0) {
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "r");
    if (f) {
      text = calloc(1, 1 << 20);
      if (text) fread(text, 1, (1 << 20) - 1, f);
      fclose(f);
    }
  }
  static const char *const files[] = {"truth.csv", "actuators.csv", "ehs.csv", "events.csv", "nav.csv"};
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, files[i]);
    remove(path);
  }
  rmdir(dir);
  return text;
}

/* ---- truth.csv's state_digest ---------------------------------------- */

/* The last column, 16 hex digits, the tick's digest on each body's row;
 * `live` stays the 20th column. */
static void truth_csv_state_digest(void) {
  recorder r = {0};
  scn_scenario s;
  scenario(&s, 2);
  add_truth(&r, 0, 2, 0x00000000000000abULL);
  add_truth(&r, 0, 1, 0x00000000000000abULL);
  add_truth(&r, 1, 1, 0xfedcba9876543210ULL);
  add_truth(&r, 1, 2, 0xfedcba9876543210ULL);
  rec_sort(&r);
  char *t = csv_text(&r, &s, "truth.csv");
  SD_CHECK(t != NULL);
  if (t) {
    const char *nl = strchr(t, '\n');
    SD_CHECK(nl && nl - t > 18 && strncmp(nl - 18, ",live,state_digest", 18) == 0);
    int rows = 0;
    for (const char *p = nl; p && p[1]; p = strchr(p + 1, '\n')) {
      char line[1024];
      const char *e = strchr(p + 1, '\n');
      const size_t len = e ? (size_t)(e - p - 1) : strlen(p + 1);
      SD_CHECK(len < sizeof line);
      memcpy(line, p + 1, len);
      line[len] = 0;
      long long tick = -1;
      int col = 1;
      const char *live = NULL, *last = line;
      for (char *c = line; *c; c++)
        if (*c == ',') {
          col++;
          if (col == 20) live = c + 1;
          last = c + 1;
        }
      sscanf(line, "%*[^,],%lld", &tick);
      SD_CHECK(col == 21);
      SD_CHECK(live && live[0] == '1' && live[1] == ',');
      SD_CHECK(strcmp(last, tick == 0 ? "00000000000000ab" : "fedcba9876543210") == 0);
      rows++;
    }
    SD_CHECK(rows == 4);
  }
  free(t);
  rec_free(&r);
}

SD_TEST_MAIN(SD_CASE(truth_csv_state_digest))
