/* test_diff.c — `swarmdock diff` (orchestrator/diff.h) on synthetic run
 * directories: a known trajectory written as truth.csv with its per-tick
 * state_digest, and a copy with one planted difference (a tick, a body, a
 * column, a delta), a gap, a shorter run, or a malformed line.  Each case
 * checks that diff finds exactly what was planted.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "diff.h"
#include "sd_test.h"

#define N_AGENTS 3
#define N_TICKS 20

static const char *const HEADER =
    "t_s,tick,agent,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,wx_radps,wy_radps,"
    "wz_radps,roll_rad,pitch_rad,yaw_rad,live,state_digest";
#define N_VALUES 17 /* x_m .. live */
static const char *const VALUE_COLS[N_VALUES] = {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz", "vx_mps", "vy_mps",
                                                 "vz_mps", "wx_radps", "wy_radps", "wz_radps", "roll_rad",
                                                 "pitch_rad", "yaw_rad", "live"};

/* A planted change: at tick `tick` (and every later tick, as a real
 * divergence), agent `agent`'s column `col` (0 = x_m) gets + delta. */
typedef struct plant {
  int64_t tick;
  int32_t agent;
  int col;
  double delta;
} plant;

typedef struct run_spec {
  int64_t ticks;          /* rows for ticks 0 .. ticks-1 */
  int64_t skip_tick;      /* a tick with no rows (-1 none) */
  int32_t skip_agent;     /* an agent missing from skip_agent_tick on (0 none) */
  int64_t skip_agent_tick;
  size_t n_plants;
  plant plants[4];
  int keep_digest;        /* the digest ignores the plants (a quantity it misses) */
  uint64_t seed;
  const char *faults;     /* the scenario's faults: line */
  const char *build;      /* summary.json's build block, NULL none */
} run_spec;

static const run_spec BASE = {.ticks = N_TICKS, .skip_tick = -1, .seed = 1, .faults = "faults: []"};

/* The known trajectory: every value a smooth function of tick and agent. */
static double value(int64_t tick, int32_t agent, int col) {
  const double t = (double)tick * 0.1;
  if (col == 16) return 1.0; /* live */
  return (double)agent * (1.0 + col) + 0.01 * (col + 1) * t + 1e-3 * t * t;
}

static double planted(const run_spec *s, int64_t tick, int32_t agent, int col) {
  double v = value(tick, agent, col);
  for (size_t i = 0; i < s->n_plants; i++)
    if (tick >= s->plants[i].tick && agent == s->plants[i].agent && col == s->plants[i].col) v += s->plants[i].delta;
  return v;
}

/* FNV-1a over the tick's values: a stand-in for the world's digest. */
static uint64_t digest_of(const run_spec *s, int64_t tick) {
  uint64_t h = 1469598103934665603ull;
  for (int32_t a = 1; a <= N_AGENTS; a++)
    for (int c = 0; c < N_VALUES; c++) {
      const double v = s->keep_digest ? value(tick, a, c) : planted(s, tick, a, c);
      const unsigned char *b = (const unsigned char *)&v;
      for (size_t k = 0; k < sizeof v; k++) h = (h ^ b[k]) * 1099511628211ull;
    }
  return h;
}

static char g_root[256];

static void make_dir(const char *p) {
  if (mkdir(p, 0755) != 0 && errno != EEXIST) perror(p);
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  SD_CHECK(f != NULL);
  if (!f) return;
  fputs(text, f);
  fclose(f);
}

/* A run directory `name` under the test's root; its path into dir. */
static void make_run(const char *name, const run_spec *s, char *dir, size_t n) {
  if (!g_root[0]) {
    snprintf(g_root, sizeof g_root, "%s/sd_test_diff_XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    SD_CHECK(mkdtemp(g_root) != NULL);
  }
  snprintf(dir, n, "%s/%s", g_root, name);
  make_dir(dir);
  char p[512];
  snprintf(p, sizeof p, "%s/telemetry", dir);
  make_dir(p);
  snprintf(p, sizeof p, "%s/telemetry/truth.csv", dir);
  FILE *f = fopen(p, "w");
  SD_CHECK(f != NULL);
  if (!f) return;
  fprintf(f, "%s\n", HEADER);
  for (int64_t k = 0; k < s->ticks; k++) {
    if (k == s->skip_tick) continue;
    const uint64_t d = digest_of(s, k);
    for (int32_t a = 1; a <= N_AGENTS; a++) {
      if (a == s->skip_agent && k >= s->skip_agent_tick) continue;
      fprintf(f, "%.17g,%" PRId64 ",%d", (double)k * 0.1, k, a);
      for (int c = 0; c < N_VALUES; c++) {
        if (c == 16) fprintf(f, ",%d", (int)planted(s, k, a, c));
        else fprintf(f, ",%.17g", planted(s, k, a, c));
      }
      fprintf(f, ",%016" PRIx64 "\n", d);
    }
  }
  fclose(f);
  char text[2048];
  snprintf(p, sizeof p, "%s/summary.json", dir);
  snprintf(text, sizeof text,
           "{\n  \"schema\": 1,\n  \"scenario\": \"synthetic\",\n  \"seed\": %" PRIu64 ",\n%s%s%s"
           "  \"completed\": true,\n  \"agents\": [{\"id\": 1, \"ehs\": []}],\n  \"faults\": []\n}\n",
           s->seed, s->build ? "  \"build\": " : "", s->build ? s->build : "", s->build ? ",\n" : "");
  write_file(p, text);
  snprintf(p, sizeof p, "%s/scenario.yaml", dir);
  snprintf(text, sizeof text,
           "name: synthetic\nseed: %" PRIu64 "\nduration_s: 2\nagents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n%s\n",
           s->seed, s->faults);
  write_file(p, text);
}

static void truth_path(const char *dir, char *p, size_t n) { snprintf(p, n, "%s/telemetry/truth.csv", dir); }

static void cleanup(void) {
  if (!g_root[0]) return;
  char cmd[400];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_root);
  if (system(cmd) != 0) fprintf(stderr, "cannot remove %s\n", g_root);
  g_root[0] = '\0';
}

/* diff_runs' report of a and b into text; its return value. */
static int report(const char *a, const char *b, char *text, size_t n) {
  char err[DIFF_ERR_LEN];
  FILE *f = tmpfile();
  SD_CHECK(f != NULL);
  const diff_params p = {.top_n = 5};
  const int r = diff_runs(&p, a, b, f, err);
  rewind(f);
  const size_t k = fread(text, 1, n - 1, f);
  text[k] = '\0';
  fclose(f);
  if (r < 0) snprintf(text, n, "%s", err);
  return r;
}

/* ---- cases ---------------------------------------------------------------- */

static void identical_runs(void) {
  char a[300], b[300], pa[400], pb[400], err[DIFF_ERR_LEN], text[8192];
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &BASE, b, sizeof b);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.part == DIFF_SAME);
  SD_CHECK(r.ticks == N_TICKS);
  SD_CHECK(r.tick == -1);
  SD_CHECK(r.n_cols_common == N_VALUES);
  diff_truth_free(&r);
  SD_CHECK(report(a, b, text, sizeof text) == 0);
  SD_CHECK(strstr(text, "identical: 20 ticks") != NULL);
  SD_CHECK(strstr(text, "scenario.yaml the same") != NULL);
  SD_CHECK(strstr(text, "build:    not recorded") != NULL);
  cleanup();
}

/* One body's one column at tick k: that tick, that body, that column, that
 * delta; the other bodies the same. */
static void planted_first_difference(void) {
  char a[300], b[300], pa[400], pb[400], err[DIFF_ERR_LEN], text[8192];
  run_spec sb = BASE;
  const int64_t k = 7;
  const int col = 8; /* vy_mps */
  sb.n_plants = 1;
  sb.plants[0] = (plant){.tick = k, .agent = 2, .col = col, .delta = 3e-9};
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.part == DIFF_DIGEST);
  SD_CHECK(r.tick == k);
  SD_CHECK(r.ticks == k);
  SD_CHECK_NEAR(r.t_s, 0.7, 1e-12);
  SD_CHECK(r.digest_a == digest_of(&BASE, k) && r.digest_b == digest_of(&sb, k));
  SD_CHECK(r.n_bodies == N_AGENTS);
  for (size_t i = 0; i < r.n_bodies; i++) {
    SD_CHECK(r.bodies[i].agent == (int32_t)i + 1 && r.bodies[i].in_a && r.bodies[i].in_b);
    SD_CHECK(r.bodies[i].n_differ == (r.bodies[i].agent == 2 ? 1u : 0u));
  }
  SD_CHECK(r.n_q == 1);
  if (r.n_q == 1) {
    const double va = value(k, 2, col), vb = va + 3e-9;
    SD_CHECK(r.q[0].agent == 2);
    SD_CHECK(!strcmp(r.q[0].column, VALUE_COLS[col]));
    SD_CHECK(r.q[0].a == va && r.q[0].b == vb);
    SD_CHECK(r.q[0].abs_diff == fabs(vb - va));
    SD_CHECK_NEAR(r.q[0].abs_diff, 3e-9, 1e-15);
    SD_CHECK(r.q[0].rel_diff == fabs(vb - va) / fabs(vb));
    SD_CHECK_NEAR(r.q[0].rel_diff, 3e-9 / fabs(vb), 1e-16);
  }
  diff_truth_free(&r);
  SD_CHECK(report(a, b, text, sizeof text) == 1);
  SD_CHECK(strstr(text, "first difference at tick 7 (t = 0.7 s): state_digest differs") != NULL);
  SD_CHECK(strstr(text, "agent 2 1 of 17 quantities differ") != NULL);
  SD_CHECK(strstr(text, "vy_mps") != NULL);
  SD_CHECK(strstr(text, "the runs differ") != NULL);
  cleanup();
}

/* Several at one tick: every one found, the largest first; an earlier
 * smaller one in another body is the parting tick. */
static void largest_first(void) {
  char a[300], b[300], pa[400], pb[400], err[DIFF_ERR_LEN];
  run_spec sb = BASE;
  sb.n_plants = 3;
  sb.plants[0] = (plant){.tick = 12, .agent = 1, .col = 0, .delta = 1e-6};
  sb.plants[1] = (plant){.tick = 12, .agent = 3, .col = 5, .delta = -2e-3};
  sb.plants[2] = (plant){.tick = 12, .agent = 3, .col = 14, .delta = 5e-5};
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.tick == 12 && r.n_q == 3);
  if (r.n_q == 3) {
    SD_CHECK(r.q[0].agent == 3 && !strcmp(r.q[0].column, "qy"));
    SD_CHECK(r.q[1].agent == 3 && !strcmp(r.q[1].column, "pitch_rad"));
    SD_CHECK(r.q[2].agent == 1 && !strcmp(r.q[2].column, "x_m"));
    SD_CHECK_NEAR(r.q[0].abs_diff, 2e-3, 1e-12);
    SD_CHECK(r.q[0].b < r.q[0].a);
  }
  SD_CHECK(r.bodies[0].n_differ == 1 && r.bodies[1].n_differ == 0 && r.bodies[2].n_differ == 2);
  diff_truth_free(&r);
  cleanup();
}

/* Equal digests, a differing row: diff says the digest misses it. */
static void rows_differ_digest_equal(void) {
  char a[300], b[300], pa[400], pb[400], err[DIFF_ERR_LEN], text[8192];
  run_spec sb = BASE;
  sb.keep_digest = 1;
  sb.n_plants = 1;
  sb.plants[0] = (plant){.tick = 4, .agent = 3, .col = 16, .delta = -1.0}; /* live 1 -> 0 */
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.part == DIFF_ROWS && r.tick == 4 && r.digest_a == r.digest_b);
  SD_CHECK(r.n_q == 1 && r.q[0].agent == 3 && !strcmp(r.q[0].column, "live"));
  diff_truth_free(&r);
  SD_CHECK(report(a, b, text, sizeof text) == 1);
  SD_CHECK(strstr(text, "state_digest equal but rows differ") != NULL);
  cleanup();
}

/* B stops early: where it ends, how far A goes; exit 1. */
static void one_run_shorter(void) {
  char a[300], b[300], pa[400], pb[400], err[DIFF_ERR_LEN], text[8192];
  run_spec sb = BASE;
  sb.ticks = 15;
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.part == DIFF_SHORTER && r.ticks == 15 && r.tick == 15);
  SD_CHECK(r.last_a == N_TICKS - 1 && r.last_b == 14);
  diff_truth_free(&r);
  SD_CHECK(report(a, b, text, sizeof text) == 1);
  SD_CHECK(strstr(text, "equal for 15 ticks, then B ends after tick 14; A goes on from tick 15") != NULL);
  /* and the other way round */
  SD_CHECK(report(b, a, text, sizeof text) == 1);
  SD_CHECK(strstr(text, "then A ends after tick 14; B goes on from tick 15") != NULL);
  cleanup();
}

/* A tick missing from B (a telemetry gap), a body missing from B. */
static void gaps(void) {
  char a[300], b[300], c[300], pa[400], pb[400], pc[400], err[DIFF_ERR_LEN];
  run_spec sb = BASE, sc = BASE;
  sb.skip_tick = 5;
  sc.skip_agent = 3;
  sc.skip_agent_tick = 9;
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  make_run("c", &sc, c, sizeof c);
  truth_path(a, pa, sizeof pa);
  truth_path(b, pb, sizeof pb);
  truth_path(c, pc, sizeof pc);
  diff_truth r;
  SD_CHECK(diff_truth_files(pa, pb, &r, err) == 0);
  SD_CHECK(r.part == DIFF_TICK && r.tick == 5 && r.has_tick_a && !r.has_tick_b && r.ticks == 5);
  SD_CHECK(r.n_bodies == N_AGENTS && r.bodies[0].in_a && !r.bodies[0].in_b);
  diff_truth_free(&r);
  /* agent 3's rows end at tick 9; the digest still covers it, so the
   * digests agree and the rows differ */
  SD_CHECK(diff_truth_files(pa, pc, &r, err) == 0);
  SD_CHECK(r.part == DIFF_ROWS && r.tick == 9);
  SD_CHECK(r.n_bodies == N_AGENTS && r.bodies[2].agent == 3 && r.bodies[2].in_a && !r.bodies[2].in_b);
  SD_CHECK(r.n_q == 0);
  diff_truth_free(&r);
  cleanup();
}

/* build block and scenario: said before the truth. */
static void build_and_scenario(void) {
  char a[300], b[300], c[300], d[300], text[8192];
  run_spec sa = BASE, sb = BASE, sc = BASE, sd = BASE;
  sa.build = "{\"id\": \"version=0.1.0 commit=abc1234\", \"version\": \"0.1.0\", \"commit\": \"abc1234\", "
             "\"modified\": \"no\", \"build_type\": \"Release\", \"host\": \"h1\"}";
  sb.build = "{\"id\":\"version=0.1.0 commit=abc1234\",\"version\":\"0.1.0\",\"commit\":\"abc1234\","
             "\"modified\":\"no\",\"build_type\":\"Release\",\"host\":\"h2\"}";
  sc.build = "{\"id\": \"version=0.1.0 commit=fff0000\", \"version\": \"0.1.0\", \"commit\": \"fff0000\", "
             "\"modified\": \"no\", \"build_type\": \"Release\", \"host\": \"h1\"}";
  sc.seed = 2;
  sd.faults = "faults:\n  - {t: 1, kind: kill, agent: 1}";
  make_run("a", &sa, a, sizeof a);
  make_run("b", &sb, b, sizeof b);
  make_run("c", &sc, c, sizeof c);
  make_run("d", &sd, d, sizeof d);
  SD_CHECK(report(a, b, text, sizeof text) == 0);
  SD_CHECK(strstr(text, "build:    the same: 0.1.0 Release, commit abc1234, modified no; host h1 vs h2\n") != NULL);
  SD_CHECK(report(a, c, text, sizeof text) == 0); /* the truth is the same: only the notes differ */
  SD_CHECK(strstr(text, "build:    DIFFERENT: commit abc1234 vs fff0000; host h1\n") != NULL);
  SD_CHECK(strstr(text, "seed 1, B \"synthetic\" seed 2") != NULL);
  SD_CHECK(strstr(text, "scenario.yaml differs in: seed (1 vs 2)") != NULL);
  SD_CHECK(report(a, d, text, sizeof text) == 0);
  SD_CHECK(strstr(text, "build:    not recorded (none in B's summary.json)") != NULL);
  SD_CHECK(strstr(text, "scenario.yaml differs in: faults\n") != NULL);
  cleanup();
}

/* Replace line `line` (1 = header) of a's truth.csv by `text`. */
static void edit_line(const char *dir, int line, const char *text) {
  char p[400], q[420];
  truth_path(dir, p, sizeof p);
  snprintf(q, sizeof q, "%s.new", p);
  FILE *in = fopen(p, "r"), *out = fopen(q, "w");
  SD_CHECK(in && out);
  if (!in || !out) return;
  char buf[4096];
  for (int n = 1; fgets(buf, sizeof buf, in); n++) fputs(n == line ? text : buf, out);
  fclose(in);
  fclose(out);
  SD_CHECK(rename(q, p) == 0);
}

/* Each bad input: DIFF_EINPUT, one line "FILE:LINE: what was expected". */
static void expect_bad(const char *a, const char *b, const char *file, int line, const char *what) {
  char err[DIFF_ERR_LEN], want[600];
  FILE *f = tmpfile();
  const int r = diff_runs(NULL, a, b, f, err);
  fclose(f);
  snprintf(want, sizeof want, "%s:%d: ", file, line);
  const int ok = r == DIFF_EINPUT && !strncmp(err, want, strlen(want)) && strstr(err, what) && !strchr(err, '\n');
  if (!ok) fprintf(stderr, "  got %d '%s', expected '%s%s'\n", r, err, want, what);
  SD_CHECK(ok);
}

static void bad_inputs(void) {
  char a[300], b[300], pb[400], nodir[320];
  make_run("a", &BASE, a, sizeof a);
  make_run("b", &BASE, b, sizeof b);
  truth_path(b, pb, sizeof pb);
  snprintf(nodir, sizeof nodir, "%s/none", g_root);
  expect_bad(a, nodir, nodir, 0, "expected a run directory");
  /* a run directory without telemetry */
  char empty[320];
  snprintf(empty, sizeof empty, "%s/empty", g_root);
  make_dir(empty);
  char pe[400];
  truth_path(empty, pe, sizeof pe);
  expect_bad(empty, a, pe, 0, "expected a readable file");
  struct {
    int line;
    const char *text;
    int at;          /* the line the error names */
    const char *what;
  } bad[] = {
      {1, "t_s,tick,agent,x_m\n", 1, "expected a column 'state_digest' in the header"},
      {1, "t_s,agent,x_m,state_digest\n", 1, "expected a column 'tick' in the header"},
      {5, "0.1,1,1,2\n", 5, "expected 21 fields (as the header), got 4"},
      {6, "0.1,1,2,2,abc,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000\n", 6, "y_m: expected a number, got 'abc'"},
      {6, "0.1,1,2,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,00000000zz000000\n", 6,
       "state_digest: expected 16 hex digits, got '00000000zz000000'"},
      {6, "0.1,x,2,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000\n", 6, "tick: expected a non-negative integer"},
      {8, "0.1,0,2,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000\n", 8, "tick: expected rows in tick order"},
      {6, "0.1,1,1,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000\n", 6,
       "agent: expected each agent once per tick in increasing order"},
      {6, "0.1,1,2,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000\n", 6,
       "state_digest: expected the tick's one digest"},
      {6, "0.1,1,2,2,2,2,1,0,0,0,0,0,0,0,0,0,0,0,0,1,0000000000000000,7\n", 6, "got more: 22"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    make_run("b", &BASE, b, sizeof b); /* fresh */
    /* rows: line 2 tick 0 agent 1, 3 (0,2), 4 (0,3), 5 (1,1), 6 (1,2), 7 (1,3), 8 (2,1) */
    if (bad[i].at == 8) edit_line(b, 8, bad[i].text);
    else edit_line(b, bad[i].line, bad[i].text);
    expect_bad(a, b, pb, bad[i].at, bad[i].what);
  }
  /* an empty file */
  write_file(pb, "");
  expect_bad(a, b, pb, 1, "expected a header row");
  cleanup();
}

SD_TEST_MAIN(SD_CASE(identical_runs), SD_CASE(planted_first_difference), SD_CASE(largest_first),
             SD_CASE(rows_differ_digest_equal), SD_CASE(one_run_shorter), SD_CASE(gaps), SD_CASE(build_and_scenario),
             SD_CASE(bad_inputs))
