/* test_campaign.c — `swarmdock campaign`'s parts without processes
 * (orchestrator/campaign.h, jsonr.h): the campaign file's error lines, the
 * sweep's expansion and each run's scenario text, the statistics against
 * hand-computed values, a run directory's figures, the tables. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "campaign.h"
#include "jsonr.h"
#include "scenario.h"
#include "sd_test.h"

/* ---- files in a scratch directory ---------------------------------------- */

static char scratch[256];

static const char *tmpdir(void) {
  if (!scratch[0]) {
    snprintf(scratch, sizeof scratch, "%s/sd-camp-XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    if (!mkdtemp(scratch)) {
      perror("mkdtemp");
      exit(1);
    }
  }
  return scratch;
}

static void put(const char *name, const char *text) {
  char p[512];
  snprintf(p, sizeof p, "%s/%s", tmpdir(), name);
  FILE *f = fopen(p, "w");
  SD_CHECK(f != NULL);
  if (!f) return;
  fputs(text, f);
  fclose(f);
}

static const char *at(const char *name) {
  static char p[4][512];
  static int k;
  k = (k + 1) % 4;
  snprintf(p[k], sizeof p[k], "%s/%s", tmpdir(), name);
  return p[k];
}

/* The base scenario: two agents, short, a vehicle key to replace. */
static const char base_yaml[] =
    "name: base\n"
    "seed: 1\n"
    "duration_s: 20\n"
    "orbit: none\n"
    "navigation: truth\n"
    "vehicle: {j1_force_limit_N: 30}\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [2, 0, 0, 0, 0, 0]}\n"
    "tasks:\n"
    "  - {t: 0, agent: 1, goto: {pose: [0.1, 0, 0, 0, 0, 0], duration_s: 10}}\n"
    "success: {all_tasks_done: true}\n";

/* Load campaign text (the base scenario beside it) and check every run;
 * the return code, the error line in err. */
static int load_check(const char *text, char err[CAMP_ERR_LEN], campaign *c) {
  put("base.yaml", base_yaml);
  put("c.yaml", text);
  int r = camp_load(c, at("c.yaml"), err);
  if (r == CAMP_OK) r = camp_check(c, err);
  return r;
}

/* The error of text is one line starting "<dir>/c.yaml:LINE: " + want. */
static void expect_error(const char *text, int line, const char *want) {
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  const int r = load_check(text, err, &c);
  camp_free(&c);
  char prefix[600];
  snprintf(prefix, sizeof prefix, "%s:%d: %s", at("c.yaml"), line, want);
  const int ok = r != CAMP_OK && !strncmp(err, prefix, strlen(prefix)) && !strchr(err, '\n');
  if (!ok) fprintf(stderr, "  campaign:\n%s  error: %s\n  wanted: %s...\n", text, err, prefix);
  SD_CHECK(ok);
}

#define HEAD "name: t\nscenario: base.yaml\nseeds: 2\n"
#define NOMINAL "cases:\n  - {name: nominal, faults: []}\n"

static void file_errors(void) {
  expect_error("name: t\nscenario: base.yaml\nseeds: 2\n" NOMINAL "bogus: 1\n", 6, "bogus: unknown key (expected one of");
  expect_error("name: t\nscenario: base.yaml\nseeds: 2\n", 1, "cases: required key missing");
  expect_error("name: a b\nscenario: base.yaml\nseeds: 2\n" NOMINAL, 1, "name: expected a name");
  expect_error("name: t\nscenario: base.yaml\nseeds: 0\n" NOMINAL, 3, "seeds: expected an integer 1-10000");
  expect_error("name: t\nscenario: base.yaml\nseeds: 1.5\n" NOMINAL, 3, "seeds: expected an integer 1-10000");
  expect_error("name: t\nscenario: base.yaml\nseeds: [1, 2,\n  2]\n" NOMINAL, 4, "seeds[2]: expected a seed not already listed");
  expect_error("name: t\nscenario: base.yaml\nseeds: [1, -2]\n" NOMINAL, 3, "seeds[1]: expected a non-negative integer");
  expect_error(HEAD "cases: []\n", 4, "cases: expected a non-empty list");
  expect_error(HEAD "cases:\n  - {name: a, faults: []}\n  - {name: a, faults: []}\n", 6,
               "cases[1].name: expected a name not already used");
  expect_error(HEAD "cases:\n  - {name: a}\n", 5, "cases[0].faults: required key missing");
  expect_error(HEAD "cases:\n  - {name: a, faults: 3}\n", 5, "cases[0].faults: expected a list of faults");
  expect_error(HEAD "cases:\n  - {name: a, faults: [], colour: red}\n", 5, "cases[0].colour: unknown key");
  expect_error(HEAD NOMINAL "override: {faults: []}\n", 6, "override.faults: expected a key other than faults");
  expect_error(HEAD NOMINAL "override: {seed: 3}\n", 6, "override.seed: expected a key other than seed");
  expect_error(HEAD NOMINAL "override: [1]\n", 6, "override: expected a mapping");
  expect_error(HEAD NOMINAL "sweep: {duration_s: 5}\n", 6, "sweep.duration_s: expected a list of 1-100 values");
  expect_error(HEAD NOMINAL "sweep: {a..b: [1]}\n", 6, "sweep.a..b: expected a scenario key or a dotted key path");
  expect_error(HEAD NOMINAL "sweep: {duration_s: [[1]]}\n", 6, "sweep.duration_s: expected scalar values");
  expect_error(HEAD NOMINAL "sweep: {duration_s: [5, \"5\"]}\n", 6, "sweep: expected values that give distinct");
  /* values the base scenario refuses: the campaign file's line, its key path */
  expect_error(HEAD NOMINAL "override:\n  duration_s: -5\n", 7, "override.duration_s: ");
  expect_error(HEAD "cases:\n  - {name: a, faults: []}\n  - name: b\n    faults: []\n    override: {navigation: sideways}\n",
               8, "cases[1].override.navigation: ");
  expect_error(HEAD NOMINAL "sweep:\n  vehicle.j1_force_limit_N: [20,\n    -1]\n", 8, "sweep.vehicle.j1_force_limit_N[1]: ");
  expect_error(HEAD NOMINAL "sweep: {duration_s.x: [1]}\n", 6, "sweep.duration_s.x[0]: expected a key path through");
  expect_error(HEAD NOMINAL "sweep:\n  agents[5].ehs_ports: [1]\n", 7, "sweep.agents[5].ehs_ports[0]: expected a key path to an element");
  expect_error(HEAD "cases:\n  - name: k\n    faults:\n      - {t: 5, kind: bogus, agent: 1}\n", 7, "cases[0].faults");
}

/* Errors in a case's faults (the scenario parser's, docs/scenario.md,
 * Faults) at the campaign's line and key path; a line the message names
 * re-addressed to the file it came from. */
static void fault_errors(void) {
  expect_error(HEAD "cases:\n  - {name: nominal, faults: []}\n  - name: k\n    faults:\n"
                    "      - {t: 5, kind: kill, agent: 1}\n      - {t: 5, kind: kill, agent: 9}\n",
               9, "cases[1].faults[1].agent: expected the id of an agent in agents, got 9");
  char want[700];
  snprintf(want, sizeof want,
           "cases[0].faults[0].sensor: expected magnetometer or latches under navigation: truth "
           "(line 5 of %s;",
           at("base.yaml"));
  expect_error(HEAD "cases:\n  - name: g\n    faults:\n"
                    "      - {t: 1, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [1, 0, 0]}\n",
               7, want);
  /* the same case on estimated navigation (its own override) is valid */
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  const int r = load_check(HEAD "cases:\n  - name: g\n    override: {navigation: estimated}\n    faults:\n"
                                "      - {t: 1, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [1, 0, 0]}\n",
                           err, &c);
  SD_CHECK(r == CAMP_OK);
  if (r) fprintf(stderr, "%s\n", err);
  camp_free(&c);
}

/* The scenario error of an entirely missing base file is its own line. */
static void file_missing_scenario(void) {
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  put("m.yaml", "name: t\nscenario: nowhere.yaml\nseeds: 2\n" NOMINAL);
  SD_CHECK(camp_load(&c, at("m.yaml"), err) == CAMP_EFILE);
  char want[600];
  snprintf(want, sizeof want, "%s:0: file: cannot read", at("nowhere.yaml"));
  SD_CHECK(!strncmp(err, want, strlen(want)));
  camp_free(&c);
}

static void sweep_expansion(void) {
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  const int r = load_check(HEAD
                           "cases:\n"
                           "  - {name: nominal, faults: []}\n"
                           "  - {name: long, faults: [], override: {duration_s: 30}}\n"
                           "override: {navigation: truth}\n"
                           "sweep:\n"
                           "  vehicle.j1_force_limit_N: [20, 40]\n"
                           "  agents[1].ehs_ports: [0, 1, 2]\n",
                           err, &c);
  SD_CHECK(r == CAMP_OK);
  if (r) fprintf(stderr, "%s\n", err);
  SD_CHECK(c.n_cases == 12 && c.n_seeds == 2 && c.seeds[0] == 1 && c.seeds[1] == 2);
  if (c.n_cases != 12) {
    camp_free(&c);
    return;
  }
  SD_CHECK(!strcmp(c.cases[0].name, "nominal+vehicle.j1_force_limit_N=20+agents[1].ehs_ports=0"));
  /* the key paths' text is the campaign's own; the values vary fastest last */
  SD_CHECK(strstr(c.cases[1].name, "=20+") && strstr(c.cases[1].name, "ehs_ports=1"));
  SD_CHECK(strstr(c.cases[3].name, "=40+") && strstr(c.cases[3].name, "ehs_ports=0"));
  SD_CHECK(!strncmp(c.cases[6].name, "long+", 5) && c.cases[6].entry == 1);
  /* each combination in the scenario it builds */
  for (size_t i = 0; i < c.n_cases; i++) {
    char *y = NULL;
    SD_CHECK(camp_build(&c, i, 7, &y, err) == CAMP_OK);
    scn_scenario s;
    char serr[SCN_ERR_LEN];
    const int ok = y && scn_parse(&s, y, strlen(y), "built", serr) == SCN_OK;
    SD_CHECK(ok);
    if (!ok) {
      fprintf(stderr, "%s\n%s\n", serr, y ? y : "");
      free(y);
      continue;
    }
    SD_CHECK(s.seed == 7);
    SD_CHECK(s.duration_s == (i < 6 ? 20.0 : 30.0));
    SD_CHECK(s.vehicle.j1_force_limit_N == ((i % 6) < 3 ? 20.0 : 40.0));
    SD_CHECK(s.n_agents == 2 && s.agents[1].ehs_ports == (int)(i % 3));
    SD_CHECK(s.agents[0].ehs_ports == 1 && s.n_tasks == 1);
    scn_free(&s);
    free(y);
  }
  camp_free(&c);
}

/* A key the base lacks is inserted (a nested one with its mappings); a
 * fault case's faults go into the text as written (the parser decides). */
static void build_inserts_and_faults(void) {
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  put("base.yaml", base_yaml);
  put("c.yaml", HEAD
      "cases:\n"
      "  - name: kill-2\n"
      "    faults: [{t: 5, kind: kill, agent: 2, restart_after_s: 3, name: \"bus 2 reboot\"}]\n"
      "override: {timeouts.startup_s: 33, command_latency_ticks: 0}\n");
  SD_CHECK(camp_load(&c, at("c.yaml"), err) == CAMP_OK);
  char *y = NULL;
  SD_CHECK(c.n_cases == 1 && camp_build(&c, 0, 12345678901234ULL, &y, err) == CAMP_OK);
  if (y) {
    SD_CHECK(strstr(y, "kind: kill") && strstr(y, "agent: 2") && strstr(y, "restart_after_s: 3"));
    SD_CHECK(strstr(y, "\"bus 2 reboot\""));
    SD_CHECK(strstr(y, "seed: 12345678901234\n"));
    SD_CHECK(strstr(y, "command_latency_ticks: 0\n"));
    SD_CHECK(strstr(y, "timeouts:\n  startup_s: 33\n"));
    SD_CHECK(!strncmp(y, "# swarmdock campaign t", 22));
    /* the rest of the base untouched */
    SD_CHECK(strstr(y, "vehicle: {j1_force_limit_N: 30}"));
    SD_CHECK(strstr(y, "- {id: 2, pose: [2, 0, 0, 0, 0, 0]}"));
    free(y);
  }
  camp_free(&c);
}

/* ---- statistics ---------------------------------------------------------- */

static void wilson_interval(void) {
  double lo, hi;
  /* 8 of 10 at 95 %: [0.4902, 0.9433] (Wilson 1927; Newcombe 1998, table I) */
  camp_wilson(8, 10, CAMP_Z95, &lo, &hi);
  SD_CHECK_NEAR(lo, 0.4902, 1e-4);
  SD_CHECK_NEAR(hi, 0.9433, 1e-4);
  /* 0 of 10: [0, z^2/(n + z^2)] = [0, 0.2775] */
  camp_wilson(0, 10, CAMP_Z95, &lo, &hi);
  SD_CHECK_NEAR(lo, 0.0, 1e-12);
  SD_CHECK_NEAR(hi, 3.8414588206941236 / (10 + 3.8414588206941236), 1e-12);
  /* 10 of 10: the mirror */
  camp_wilson(10, 10, CAMP_Z95, &lo, &hi);
  SD_CHECK_NEAR(lo, 10 / (10 + 3.8414588206941236), 1e-12);
  SD_CHECK_NEAR(hi, 1.0, 1e-12);
  /* 1 of 2, z = 1: centre 0.5, half width sqrt(1/8 + 1/16) / 1.5 */
  camp_wilson(1, 2, 1.0, &lo, &hi);
  SD_CHECK_NEAR(hi - 0.5, sqrt(0.1875) / 1.5, 1e-12);
  SD_CHECK_NEAR(0.5 - lo, sqrt(0.1875) / 1.5, 1e-12);
  camp_wilson(0, 0, CAMP_Z95, &lo, &hi);
  SD_CHECK(lo == 0.0 && hi == 1.0);
}

static void quantiles(void) {
  const double x4[] = {1, 2, 3, 4};
  SD_CHECK_NEAR(camp_quantile(x4, 4, 0.5), 2.5, 1e-15);
  SD_CHECK_NEAR(camp_quantile(x4, 4, 0.95), 3.85, 1e-12); /* h = 2.85 */
  SD_CHECK_NEAR(camp_quantile(x4, 4, 0.0), 1.0, 0);
  SD_CHECK_NEAR(camp_quantile(x4, 4, 1.0), 4.0, 0);
  const double x5[] = {10, 20, 30, 40, 100};
  SD_CHECK_NEAR(camp_quantile(x5, 5, 0.5), 30.0, 0);
  SD_CHECK_NEAR(camp_quantile(x5, 5, 0.95), 88.0, 1e-12); /* h = 3.8: 40 + 0.8 * 60 */
  double x20[20];
  for (int i = 0; i < 20; i++) x20[i] = i + 1;
  SD_CHECK_NEAR(camp_quantile(x20, 20, 0.95), 19.05, 1e-12); /* h = 18.05 */
  const double one = 7;
  SD_CHECK_NEAR(camp_quantile(&one, 1, 0.95), 7.0, 0);
  SD_CHECK(isnan(camp_quantile(NULL, 0, 0.5)));
}

static camp_result done(int exit_code, int completed, double t, double prop) {
  camp_result r;
  memset(&r, 0, sizeof r);
  r.state = CAMP_RUN_DONE;
  r.exit_code = exit_code;
  r.have_summary = exit_code != 3;
  r.completed = completed;
  snprintf(r.reason, sizeof r.reason, "%s", completed ? "success" : "formation incomplete: 5 of 6 latches, x");
  r.completion_time_s = completed ? t : NAN;
  r.propellant_kg = prop;
  r.delta_v_mps = r.max_latch_load_N = NAN;
  r.telemetry_gaps = -1;
  return r;
}

static void stats_per_case(void) {
  camp_result r[6] = {done(0, 1, 100, 0.01), done(0, 1, 300, 0.03), done(1, 0, 0, 0.05),
                      done(3, 0, 0, NAN),    done(0, 1, 200, 0.02)};
  r[5] = done(0, 1, 999, 9); /* stopped by Ctrl-C: not counted */
  r[5].state = CAMP_RUN_PENDING;
  camp_stats s;
  SD_CHECK(camp_stats_of(r, 6, &s) == CAMP_OK);
  SD_CHECK(s.runs == 4 && s.not_run == 1 && s.successes == 3);
  SD_CHECK_NEAR(s.rate, 0.75, 1e-15);
  SD_CHECK(s.n_time == 3 && s.n_prop == 4);
  SD_CHECK_NEAR(s.time_median_s, 200, 1e-12);
  SD_CHECK_NEAR(s.time_p95_s, 290, 1e-9); /* h = 1.9 */
  SD_CHECK_NEAR(s.prop_median_kg, 0.025, 1e-15);
  SD_CHECK_NEAR(s.prop_p95_kg, 0.047, 1e-12); /* h = 2.85: 0.03 + 0.85 * 0.02 */
}

/* ---- a run directory ------------------------------------------------------ */

static void read_run_dir(void) {
  char d[512], t[600];
  snprintf(d, sizeof d, "%s/run", tmpdir());
  mkdir(d, 0777);
  snprintf(t, sizeof t, "%s/telemetry", d);
  mkdir(t, 0777);
  put("run/summary.json",
      "{\"schema\": 2, \"completed\": true, \"reason\": \"success\", \"sim_time_s\": 900.5,\n"
      " \"state_digest\": \"0123456789abcdef\", \"telemetry_gaps\": 0,\n"
      " \"agents\": [{\"id\": 1, \"delta_v_mps\": 0.5, \"propellant_kg\": 0.25, \"lost\": false},\n"
      "            {\"id\": 2, \"delta_v_mps\": 1.5, \"propellant_kg\": 0.75, \"lost\": true},\n"
      "            {\"id\": 3, \"lost\": false}],\n"
      " \"latches\": [{\"peak_load_N\": 1.5}, {\"peak_load_N\": 2.5}, {\"peak_load_N\": null}],\n"
      " \"formation\": {\"kind\": \"hexagon-ring\", \"complete\": true, \"complete_at_s\": 812.25},\n"
      " \"faults\": []}\n");
  put("run/telemetry/events.csv",
      "t_s,tick,kind,agent,port,peer_agent,peer_port,detail\n"
      "1,10,collision,1,-1,2,-1,\"bus, bus\"\n"
      "2,20,capture,1,0,2,2,x\n"
      "3,30,collision,2,0,3,-1,y\n");
  camp_result r;
  memset(&r, 0, sizeof r);
  r.exit_code = 0;
  SD_CHECK(camp_read_run(d, &r) == CAMP_OK);
  SD_CHECK(r.have_summary && r.completed && !strcmp(r.reason, "success"));
  SD_CHECK_NEAR(r.completion_time_s, 812.25, 0); /* the formation's, not the run's end */
  SD_CHECK_NEAR(r.propellant_kg, 1.0, 1e-15);
  SD_CHECK_NEAR(r.delta_v_mps, 2.0, 1e-15);
  SD_CHECK_NEAR(r.max_latch_load_N, 2.5, 0);
  SD_CHECK(r.agents_lost == 1 && r.collisions == 2 && r.telemetry_gaps == 0);
  SD_CHECK(!strcmp(r.digest, "0123456789abcdef"));
  /* schema 1 (no telemetry_gaps), no formation, not completed */
  put("run/summary.json",
      "{\"schema\": 1, \"completed\": false, \"reason\": \"agent 2 lost\", \"sim_time_s\": 50,\n"
      " \"agents\": [], \"latches\": [], \"formation\": {\"kind\": \"none\", \"complete_at_s\": null}}");
  SD_CHECK(camp_read_run(d, &r) == CAMP_OK);
  SD_CHECK(r.telemetry_gaps == -1 && !r.completed && isnan(r.completion_time_s) && isnan(r.max_latch_load_N));
  SD_CHECK(isnan(r.propellant_kg) && !strcmp(r.reason, "agent 2 lost"));
  /* a task run completes at its end */
  put("run/summary.json",
      "{\"completed\": true, \"reason\": \"success\", \"sim_time_s\": 50.5, \"formation\": {\"kind\": \"none\"}}");
  SD_CHECK(camp_read_run(d, &r) == CAMP_OK && r.completion_time_s == 50.5);
  /* broken JSON: no summary */
  put("run/summary.json", "{\"completed\": true,");
  SD_CHECK(camp_read_run(d, &r) == CAMP_EIO && !r.have_summary);
  r.exit_code = 1;
  SD_CHECK(camp_run_failed(&r));
}

static void json_reader(void) {
  const char *t = "{\"a\": [1, -2.5e3, true, null], \"s\": \"x\\\"y\\\\z\\u0041\\n\", \"o\": {}}";
  jsonr j;
  SD_CHECK(jsonr_parse(&j, t, strlen(t)) == JSONR_OK);
  const jsonr_node *a = jsonr_get(&j, jsonr_root(&j), "a");
  const jsonr_node *e = jsonr_first(&j, a);
  SD_CHECK(jsonr_num(e, 0) == 1);
  e = jsonr_next(&j, e);
  SD_CHECK(jsonr_num(e, 0) == -2500);
  e = jsonr_next(&j, e);
  SD_CHECK(jsonr_bool(e, -1) == 1);
  e = jsonr_next(&j, e);
  SD_CHECK(e && e->type == JSONR_NULL && jsonr_next(&j, e) == NULL);
  char s[32];
  SD_CHECK(!strcmp(jsonr_str(&j, jsonr_get(&j, jsonr_root(&j), "s"), s, sizeof s), "x\"y\\zA\n"));
  SD_CHECK(jsonr_first(&j, jsonr_get(&j, jsonr_root(&j), "o")) == NULL);
  SD_CHECK(jsonr_get(&j, jsonr_root(&j), "missing") == NULL);
  jsonr_free(&j);
  const char *bad[] = {"", "{", "[1,]", "{\"a\" 1}", "01", "1.", "\"\\x\"", "[1] 2", "tru", "{\"a\":1,}"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    const int r = jsonr_parse(&j, bad[i], strlen(bad[i]));
    SD_CHECK(r == JSONR_ESYNTAX);
    if (r == JSONR_OK) jsonr_free(&j);
  }
  char deep[200];
  memset(deep, '[', sizeof deep);
  SD_CHECK(jsonr_parse(&j, deep, sizeof deep) == JSONR_EDEPTH);
}

/* ---- the tables ------------------------------------------------------------ */

static void tables(void) {
  campaign c;
  char err[CAMP_ERR_LEN] = "";
  put("base.yaml", base_yaml);
  put("c.yaml", "name: t\nscenario: base.yaml\nseeds: [3, 5]\n"
                "cases:\n  - {name: a, faults: []}\n  - {name: b, faults: []}\n");
  SD_CHECK(camp_load(&c, at("c.yaml"), err) == CAMP_OK);
  camp_result r[4] = {done(0, 1, 100, 0.5), done(1, 0, 0, 0.25), done(3, 0, 0, NAN), done(0, 1, 50, 0.125)};
  r[1].state = CAMP_RUN_PENDING; /* case a, seed 5: stopped by Ctrl-C, not in the tables */
  SD_CHECK(camp_write_tables(tmpdir(), &c, r, 1) == 0);
  size_t len;
  FILE *f = fopen(at("campaign.csv"), "r");
  char line[4][1024];
  int n = 0;
  while (f && n < 4 && fgets(line[n], sizeof line[n], f)) n++;
  if (f) fclose(f);
  SD_CHECK(n == 4); /* the header and the three DONE runs */
  SD_CHECK(!strncmp(line[0], "case,seed,exit_code,completed,reason,completion_time_s,propellant_kg,", 69));
  SD_CHECK(!strcmp(line[1], "a,3,0,true,success,100,0.5,,,0,0,,,0,a/seed-3\n"));
  SD_CHECK(!strncmp(line[2], "b,3,3,,no summary.json,", 23));
  SD_CHECK(!strncmp(line[3], "b,5,0,true,success,50,0.125,", 28));
  /* campaign.json, read back */
  f = fopen(at("campaign.json"), "rb");
  char buf[8192];
  len = f ? fread(buf, 1, sizeof buf, f) : 0;
  if (f) fclose(f);
  jsonr j;
  SD_CHECK(jsonr_parse(&j, buf, len) == JSONR_OK);
  const jsonr_node *root = jsonr_root(&j);
  SD_CHECK(jsonr_bool(jsonr_get(&j, root, "interrupted"), 0) == 1);
  SD_CHECK(jsonr_num(jsonr_get(&j, root, "runs_total"), 0) == 4 && jsonr_num(jsonr_get(&j, root, "runs_done"), 0) == 3);
  const jsonr_node *ca = jsonr_first(&j, jsonr_get(&j, root, "cases"));
  const jsonr_node *cb = jsonr_next(&j, ca);
  SD_CHECK(jsonr_num(jsonr_get(&j, ca, "runs"), -1) == 1 && jsonr_num(jsonr_get(&j, ca, "successes"), -1) == 1);
  SD_CHECK(jsonr_num(jsonr_get(&j, cb, "runs"), -1) == 1 && jsonr_num(jsonr_get(&j, cb, "not_run"), -1) == 1);
  const jsonr_node *ci = jsonr_first(&j, jsonr_get(&j, ca, "success_rate_ci95"));
  SD_CHECK_NEAR(jsonr_num(ci, -1), 1 / (1 + 3.8414588206941236), 1e-12);
  SD_CHECK_NEAR(jsonr_num(jsonr_get(&j, jsonr_get(&j, cb, "completion_time_s"), "median"), -1), 50, 0);
  jsonr_free(&j);
  struct stat st;
  SD_CHECK(stat(at("campaign.md"), &st) == 0 && st.st_size > 100);
  camp_free(&c);
}

/* Runs at once share the base domain while their participants fit. */
static void domains(void) {
  for (unsigned j = 0; j < 12; j++) SD_CHECK(camp_domain_of(60, 6, j) == 60); /* 12 hexagons: 96 participants */
  SD_CHECK(camp_domain_of(60, 6, 12) == 61 && camp_domain_of(60, 6, 24) == 62);
  SD_CHECK(camp_domain_of(60, 54, 0) == 60 && camp_domain_of(60, 54, 1) == 61); /* 56 each: one per domain */
  SD_CHECK(camp_domain_of(60, 500, 3) == 63);
  SD_CHECK(camp_domain_of(0, 1, 32) == 0);
}

SD_TEST_MAIN(SD_CASE(domains), SD_CASE(file_errors), SD_CASE(file_missing_scenario), SD_CASE(fault_errors), SD_CASE(sweep_expansion),
             SD_CASE(build_inserts_and_faults), SD_CASE(wilson_interval), SD_CASE(quantiles),
             SD_CASE(stats_per_case), SD_CASE(read_run_dir), SD_CASE(json_reader), SD_CASE(tables))
