/* test_ofault.c — the orchestrator's side of faults without DDS: what it
 * does on which fault event and its own events (ofault.h), the signals on
 * real child processes (procs.h), the --no-spawn check, and the per-tick
 * digest in truth.csv (record.h).
 *
 * The recorder is filled with scripted samples as the DDS readers would
 * hand them over; the expectations are the rules of docs/outputs.md and
 * docs/architecture.md ("Faults in the tick protocol").
 */
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "ofault.h"
#include "procs.h"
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


/* The scripted schedule: 0 kill agent 3 restarted after 30 s, 1 hang agent
 * 2 for 5 s, 2 drop of agent 2's commands, 3 kill agent 1 for good, 4 a
 * thruster x axis of agent 1 dead. */
static scn_fault faults_[5];
static void schedule(scn_scenario *s) {
  memset(faults_, 0, sizeof faults_);
  for (size_t i = 0; i < 5; i++) {
    faults_[i].duration_s = faults_[i].restart_after_s = -1.0;
    faults_[i].port = faults_[i].axis = -1;
    faults_[i].line = (uint32_t)(10 + i);
  }
  faults_[0] = (scn_fault){.t_s = 10.0, .kind = SCN_FAULT_KILL, .agent = 3, .duration_s = -1.0,
                           .restart_after_s = 30.0, .port = -1, .axis = -1, .line = 10};
  faults_[1].t_s = 20.0, faults_[1].kind = SCN_FAULT_HANG, faults_[1].agent = 2, faults_[1].duration_s = 5.0;
  faults_[2].t_s = 5.0, faults_[2].kind = SCN_FAULT_DROP, faults_[2].agent = 2, faults_[2].topic = SCN_TOPIC_COMMAND;
  faults_[2].rate = 0.5, faults_[2].duration_s = 10.0;
  faults_[3].t_s = 50.0, faults_[3].kind = SCN_FAULT_KILL, faults_[3].agent = 1;
  faults_[4].t_s = 1.0, faults_[4].kind = SCN_FAULT_ACTUATOR, faults_[4].agent = 1;
  faults_[4].actuator = SCN_ACT_THRUSTER, faults_[4].axis = 0, faults_[4].mode = SCN_FMODE_DEAD;
  snprintf(faults_[0].name, sizeof faults_[0].name, "kill \"three\"");
  s->faults = faults_;
  s->n_faults = 5;
}

static ofault_action decide(const scn_scenario *s, const char *kind, int32_t agent, const char *detail,
                            int want_code) {
  ofault_action a;
  memset(&a, 0xff, sizeof a);
  const int r = ofault_decide(s, kind, agent, detail, &a);
  if (r != want_code) {
    fprintf(stderr, "ofault_decide(%s, %d, %s) = %d (%s), expected %d\n", kind, agent, detail, r,
            ofault_strerror(r), want_code);
    sd_test_failed = 1;
  }
  return a;
}

/* ---- what the orchestrator does on which event (ofault_decide) -------- */

static void decide_process_faults(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  ofault_action a = decide(&s, "fault_injected", 3, "fault=0 kind=kill restart_after_s=30", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_KILL && a.agent == 3 && a.fault == 0);
  a = decide(&s, "fault_cleared", 3, "fault=0 kind=kill", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_RESTART && a.agent == 3 && a.fault == 0);
  a = decide(&s, "fault_injected", 2, "fault=1 kind=hang duration_s=5", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_STOP && a.agent == 2 && a.fault == 1);
  a = decide(&s, "fault_cleared", 2, "fault=1 kind=hang", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_CONT && a.agent == 2 && a.fault == 1);
  a = decide(&s, "fault_injected", 1, "fault=3 kind=kill", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_KILL && a.agent == 1 && a.fault == 3);
  SD_CHECK(!strcmp(ofault_event_kind(OFAULT_KILL), "agent_killed") &&
           !strcmp(ofault_event_kind(OFAULT_STOP), "agent_stopped") &&
           !strcmp(ofault_event_kind(OFAULT_RESTART), "agent_restarted") &&
           !strcmp(ofault_event_kind(OFAULT_CONT), "agent_continued") && ofault_event_kind(OFAULT_NONE) == NULL);
}

/* The world's faults and every other event: nothing to do. */
static void decide_nothing(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  ofault_action a = decide(&s, "fault_injected", 2, "fault=2 kind=drop topic=command rate=0.5", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_NONE);
  a = decide(&s, "fault_cleared", 2, "fault=2 kind=drop", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_NONE);
  a = decide(&s, "fault_injected", 1, "fault=4 kind=actuator", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_NONE);
  a = decide(&s, "agent_lost", 3, "fault=0 kind=kill", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_NONE);
  a = decide(&s, "agent_rejoined", 3, "command for tick 400", OFAULT_OK);
  SD_CHECK(a.act == OFAULT_NONE);
}

/* A fault event that does not match the scenario acts on nothing. */
static void decide_refusals(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  static const struct {
    const char *kind;
    int32_t agent;
    const char *detail;
    int code;
  } bad[] = {
    {"fault_injected", 3, "fault=5 kind=kill", OFAULT_EINDEX},
    {"fault_injected", 3, "fault=99999999999999999999999 kind=kill", OFAULT_EDETAIL},
    {"fault_injected", 3, "kind=kill fault=0", OFAULT_EDETAIL},
    {"fault_injected", 3, "fault= kind=kill", OFAULT_EDETAIL},
    {"fault_injected", 3, "fault=0kind=kill", OFAULT_EDETAIL},
    {"fault_injected", 3, "fault=0 kind=", OFAULT_EDETAIL},
    {"fault_injected", 3, "", OFAULT_EDETAIL},
    {"fault_injected", 3, "fault=0 kind=hang", OFAULT_EMISMATCH},   /* the entry is a kill */
    {"fault_injected", 2, "fault=0 kind=kill", OFAULT_EMISMATCH},   /* of agent 3 */
    {"fault_cleared", 1, "fault=3 kind=kill", OFAULT_EMISMATCH},    /* no restart_after_s: never cleared */
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ofault_action a = decide(&s, bad[i].kind, bad[i].agent, bad[i].detail, bad[i].code);
    SD_CHECK(a.act == OFAULT_NONE);
  }
  size_t i;
  char kind[8];
  SD_CHECK(ofault_parse_detail("fault=12 kind=sensor name=\"x y\"", &i, kind, sizeof kind) == OFAULT_OK);
  SD_CHECK(i == 12 && !strcmp(kind, "sensor"));
  SD_CHECK(ofault_parse_detail("fault=1 kind=actuator", &i, kind, sizeof kind) == OFAULT_EDETAIL); /* too long */
}

/* The orchestrator's own event: the fault event's tick and time, its
 * kind and agent, no port or peer, detail fault=I: no pid, no wall time. */
static void orchestrator_event(void) {
  const ofault_action a = {.act = OFAULT_RESTART, .agent = 3, .fault = 12};
  char buf[32];
  swarm_Event e;
  ofault_event(&a, 400, 40000000000LL, buf, sizeof buf, &e);
  SD_CHECK(e.tick == 400 && e.t_ns == 40000000000LL && !strcmp(e.kind, "agent_restarted"));
  SD_CHECK(e.agent == 3 && e.port == -1 && e.peer_agent == 0 && e.peer_port == -1);
  SD_CHECK(!strcmp(e.detail, "fault=12") && e.mode_from == swarm_MODE_NONE && e.mode_to == swarm_MODE_NONE);
}

/* events.csv holds the world's fault event and the orchestrator's in one
 * order whatever order they arrived in. */
static void orchestrator_event_order(void) {
  scn_scenario s;
  scenario(&s, 3);
  char *text[2] = {NULL, NULL};
  for (int pass = 0; pass < 2; pass++) {
    recorder r = {0};
    swarm_Event w = {.tick = 100, .t_ns = 10000000000LL, .kind = "fault_injected", .agent = 3, .port = -1,
                     .peer_port = -1, .detail = "fault=0 kind=kill"};
    const ofault_action a = {.act = OFAULT_KILL, .agent = 3, .fault = 0};
    char buf[32];
    swarm_Event o;
    ofault_event(&a, w.tick, w.t_ns, buf, sizeof buf, &o);
    SD_CHECK(rec_add_event(&r, pass ? &o : &w) == 0);
    SD_CHECK(rec_add_event(&r, pass ? &w : &o) == 0);
    rec_sort(&r);
    text[pass] = csv_text(&r, &s, "events.csv");
    rec_free(&r);
  }
  SD_CHECK(text[0] && text[1] && !strcmp(text[0], text[1]));
  SD_CHECK(text[0] && strstr(text[0], "\n10,100,agent_killed,3,-1,0,-1,fault=0\n10,100,fault_injected,3,-1,0,-1,"
                                     "fault=0 kind=kill\n") != NULL);
  free(text[0]);
  free(text[1]);
}

/* ---- the --no-spawn check --------------------------------------------- */

static void check_spawned(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  char err[SCN_ERR_LEN] = "";
  SD_CHECK(ofault_check_spawned(&s, 1, "x.yaml", err) == OFAULT_OK);
  SD_CHECK(ofault_check_spawned(&s, 0, "x.yaml", err) == OFAULT_ESPAWN);
  SD_CHECK(!strncmp(err, "x.yaml:10: faults[0].kind: kill ", 32) && strchr(err, '\n') == NULL);
  s.faults = &faults_[1]; /* hang first */
  s.n_faults = 4;
  SD_CHECK(ofault_check_spawned(&s, 0, "x.yaml", err) == OFAULT_ESPAWN);
  SD_CHECK(!strncmp(err, "x.yaml:11: faults[0].kind: hang ", 32));
  s.faults = &faults_[2]; /* drop, kill, actuator */
  s.n_faults = 1;
  SD_CHECK(ofault_check_spawned(&s, 0, "x.yaml", err) == OFAULT_OK);
  s.faults = &faults_[4];
  SD_CHECK(ofault_check_spawned(&s, 0, "x.yaml", err) == OFAULT_OK);
}

/* ---- the signals on real processes (ofault_apply, procs.h) ------------- */

/* The state letter of /proc/PID/stat (R, S, T, Z, ...); 0 when unreadable. */
static char proc_state(pid_t pid) {
  char path[64], buf[512];
  snprintf(path, sizeof path, "/proc/%d/stat", (int)pid);
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  const size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = 0;
  const char *p = strrchr(buf, ')');
  return p && p[1] == ' ' ? p[2] : 0;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wait up to 5 s for pid to be stopped (want 1) or not (0). */
static int wait_state(pid_t pid, int want_stopped) {
  for (double t0 = now_s(); now_s() - t0 < 5.0; usleep(5000)) {
    const char c = proc_state(pid);
    if (c && (c == 'T' || c == 't') == want_stopped) return 1;
  }
  return 0;
}

/* A stand-in agent: a script that appends its command line to args and
 * sleeps. */
static int sleeper(char exe[64], char args[64]) {
  snprintf(exe, 64, "/tmp/sd_test_ofault_agent_%d.sh", (int)getpid());
  snprintf(args, 64, "/tmp/sd_test_ofault_args_%d", (int)getpid());
  remove(args);
  FILE *f = fopen(exe, "w");
  if (!f) return -1;
  fprintf(f, "#!/bin/sh\necho \"$@\" >> %s\nexec sleep 30\n", args);
  fclose(f);
  return chmod(exe, 0700);
}

/* The lines of file `path` once it has n (5 s at most), into buf. */
static int lines_of(const char *path, int n, char *buf, size_t len) {
  for (double t0 = now_s(); now_s() - t0 < 5.0; usleep(5000)) {
    FILE *f = fopen(path, "r");
    if (!f) continue;
    const size_t got = fread(buf, 1, len - 1, f);
    fclose(f);
    buf[got] = 0;
    int lines = 0;
    for (const char *c = buf; *c; c++) lines += *c == '\n';
    if (lines >= n) return lines;
  }
  return -1;
}

static void signals_on_a_child(void) {
  char exe[64], args[64], text[512];
  SD_CHECK(sleeper(exe, args) == 0);
  const int log = open("/dev/null", O_WRONLY);
  const procs_params p = {.world_exe = "/bin/false", .agent_exe = exe, .domain = 50, .tag = "sd-test",
                          .log_fd = log};
  procs_set ps;
  SD_CHECK(procs_init(&ps, 3) == PROCS_OK);
  SD_CHECK(procs_start_agent(&ps, &p, 3) == PROCS_OK);
  const pid_t first = ps.c[0].pid;
  SD_CHECK(ps.n == 1 && ps.c[0].id == 3 && first > 0 && procs_find_agent(&ps, 3) == 0);
  SD_CHECK(lines_of(args, 1, text, sizeof text) == 1); /* the script has run to its exec */
  SD_CHECK(wait_state(first, 0));

  ofault_action a = {.act = OFAULT_STOP, .agent = 3, .fault = 1};
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_OK);
  SD_CHECK(wait_state(first, 1) && ps.c[0].stopped);
  a.act = OFAULT_CONT;
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_OK);
  SD_CHECK(wait_state(first, 0) && !ps.c[0].stopped);

  a.act = OFAULT_KILL;
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_OK);
  SD_CHECK(ps.c[0].killed && procs_find_agent(&ps, 3) == ps.n); /* gone for the next signal */
  for (double t0 = now_s(); !ps.c[0].exited && now_s() - t0 < 5.0; usleep(5000)) procs_step(&ps);
  SD_CHECK(ps.c[0].exited && WIFSIGNALED(ps.c[0].status) && WTERMSIG(ps.c[0].status) == SIGKILL);
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_ENOPROC); /* nothing left to kill */
  a.act = OFAULT_STOP;
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_ENOPROC);

  a.act = OFAULT_RESTART; /* a fresh process with the same command line */
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_OK);
  SD_CHECK(ps.n == 2 && ps.c[1].id == 3 && ps.c[1].pid > 0 && ps.c[1].pid != first);
  SD_CHECK(procs_find_agent(&ps, 3) == 1 && wait_state(ps.c[1].pid, 0));
  /* the restart's command line is the first one's */
  SD_CHECK(lines_of(args, 2, text, sizeof text) == 2);
  SD_CHECK(!strcmp(text, "--id 3 --domain 50 --tag sd-test\n--id 3 --domain 50 --tag sd-test\n"));

  /* the end: a stopped child still stops within the grace time */
  a.act = OFAULT_STOP;
  SD_CHECK(ofault_apply(&ps, &p, &a) == OFAULT_OK && wait_state(ps.c[1].pid, 1));
  const double t0 = now_s();
  procs_stop(&ps, 3.0);
  SD_CHECK(now_s() - t0 < 2.0);
  SD_CHECK(ps.c[1].exited && WIFSIGNALED(ps.c[1].status) && WTERMSIG(ps.c[1].status) == SIGTERM);
  a.act = OFAULT_RESTART; /* a full set */
  procs_set full;
  SD_CHECK(procs_init(&full, 0) == PROCS_OK);
  SD_CHECK(ofault_apply(&full, &p, &a) == OFAULT_ESTART);
  procs_fini(&full);
  procs_fini(&ps);
  close(log);
  remove(exe);
  remove(args);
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

SD_TEST_MAIN(SD_CASE(decide_process_faults), SD_CASE(decide_nothing), SD_CASE(decide_refusals),
             SD_CASE(orchestrator_event), SD_CASE(orchestrator_event_order), SD_CASE(check_spawned),
             SD_CASE(signals_on_a_child), SD_CASE(truth_csv_state_digest))
