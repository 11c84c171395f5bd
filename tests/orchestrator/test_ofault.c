/* test_ofault.c — the orchestrator's side of faults without DDS: what it
 * does on which fault event and its own events (ofault.h), the signals on
 * real child processes (procs.h), the --no-spawn check, the verdict under
 * scheduled and unscheduled losses, the summary's faults[], out_s and
 * telemetry_gaps (report.h, record.h), and the per-tick digest in
 * truth.csv.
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

#include "json_check.h"
#include "summary_text.h"
#include "ofault.h"
#include "procs.h"
#include "progress.h"
#include "record.h"
#include "report.h"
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



/* The whole of one event as main.c hands it over (ofault_handle): decided,
 * done on real processes, and the orchestrator's event recorded; nothing
 * recorded for what was not done. */
static void handle_in_full(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  char exe[64], args[64], text[512];
  SD_CHECK(sleeper(exe, args) == 0);
  const int log = open("/dev/null", O_WRONLY);
  const procs_params p = {.world_exe = "/bin/false", .agent_exe = exe, .domain = 50, .tag = "sd-test",
                          .log_fd = log};
  procs_set ps;
  SD_CHECK(procs_init(&ps, 3) == PROCS_OK);
  SD_CHECK(procs_start_agent(&ps, &p, 2) == PROCS_OK && procs_start_agent(&ps, &p, 3) == PROCS_OK);
  SD_CHECK(lines_of(args, 2, text, sizeof text) == 2);
  recorder r = {0};
  static const struct {
    int64_t tick;
    const char *kind;
    int32_t agent;
    const char *detail;
    int code;
    const char *done; /* the orchestrator's event, NULL none */
  } ev[] = {
    {50, "fault_injected", 2, "fault=2 kind=drop", OFAULT_OK, NULL},
    {100, "fault_injected", 3, "fault=0 kind=kill", OFAULT_OK, "agent_killed"},
    {200, "fault_injected", 2, "fault=1 kind=hang", OFAULT_OK, "agent_stopped"},
    {210, "fault_injected", 2, "fault=7 kind=hang", OFAULT_EINDEX, NULL},
    {250, "fault_cleared", 2, "fault=1 kind=hang", OFAULT_OK, "agent_continued"},
    {400, "fault_cleared", 3, "fault=0 kind=kill", OFAULT_OK, "agent_restarted"},
    {500, "fault_injected", 1, "fault=3 kind=kill", OFAULT_ENOPROC, NULL}, /* agent 1 has no process here */
  };
  for (size_t i = 0; i < sizeof ev / sizeof ev[0]; i++) {
    const swarm_Event e = {.tick = ev[i].tick, .t_ns = ev[i].tick * 100000000LL, .kind = (char *)ev[i].kind,
                           .agent = ev[i].agent, .port = -1, .peer_port = -1, .detail = (char *)ev[i].detail};
    char buf[32];
    swarm_Event done;
    const size_t n0 = r.n_ev;
    const int code = ofault_handle(&s, &ps, &p, &r, &e, &done, buf, sizeof buf);
    SD_CHECK(code == ev[i].code);
    SD_CHECK(ev[i].done ? done.kind && !strcmp(done.kind, ev[i].done) && r.n_ev == n0 + 1
                        : !done.kind && r.n_ev == n0);
    if (ev[i].done && r.n_ev == n0 + 1)
      SD_CHECK(r.ev[n0].tick == ev[i].tick && r.ev[n0].agent == ev[i].agent && !strcmp(r.ev[n0].kind, ev[i].done));
    if (i == 1) { /* agent 3's process is gone */
      for (double t0 = now_s(); !ps.c[1].exited && now_s() - t0 < 5.0; usleep(5000)) procs_step(&ps);
      SD_CHECK(ps.c[1].exited && WIFSIGNALED(ps.c[1].status) && WTERMSIG(ps.c[1].status) == SIGKILL);
    }
    if (i == 2) SD_CHECK(wait_state(ps.c[0].pid, 1));
    if (i == 4) SD_CHECK(wait_state(ps.c[0].pid, 0));
  }
  SD_CHECK(ps.n == 3 && ps.c[2].id == 3 && procs_find_agent(&ps, 3) == 2); /* the restart */
  rec_sort(&r);
  char *csv = csv_text(&r, &s, "events.csv");
  SD_CHECK(csv && !strcmp(csv, "t_s,tick,kind,agent,port,peer_agent,peer_port,detail\n"
                                "10,100,agent_killed,3,-1,0,-1,fault=0\n20,200,agent_stopped,2,-1,0,-1,fault=1\n"
                                "25,250,agent_continued,2,-1,0,-1,fault=1\n40,400,agent_restarted,3,-1,0,-1,fault=0\n"));
  free(csv);
  procs_stop(&ps, 3.0);
  /* started elsewhere (no children): decided, nothing done or recorded */
  procs_set none;
  SD_CHECK(procs_init(&none, 1) == PROCS_OK);
  const swarm_Event e = {.tick = 100, .kind = "fault_injected", .agent = 3, .detail = "fault=0 kind=kill"};
  char buf[32];
  swarm_Event done;
  const size_t n0 = r.n_ev;
  SD_CHECK(ofault_handle(&s, &none, &p, &r, &e, &done, buf, sizeof buf) == OFAULT_OK && !done.kind && r.n_ev == n0);
  procs_fini(&none);
  procs_fini(&ps);
  rec_free(&r);
  close(log);
  remove(exe);
  remove(args);
}

/* ---- the recorded run of the schedule ---------------------------------- */

static void add_event(recorder *r, int64_t tick, const char *kind, int32_t agent, int32_t port,
                      const char *detail) {
  swarm_Event e = {.tick = tick, .t_ns = tick * 100000000LL, .kind = (char *)kind, .agent = agent,
                   .port = port, .peer_agent = 0, .peer_port = -1, .detail = (char *)detail,
                   .mode_from = swarm_MODE_NONE, .mode_to = swarm_MODE_NONE};
  SD_CHECK(rec_add_event(r, &e) == 0);
}

/* The schedule as the world and the orchestrator record it, to run_end at
 * tick `end` ("success"), with every body's Truth of ticks 0 .. end:
 * agent 2's commands dropped over ticks 50 .. 150; agent 3 killed at 100,
 * back at 400; agent 2 stopped at 200, back at 250; agent 1 killed for
 * good at 500.  Fault 4 (t 1 s) never happened in this recording. */
static void scripted_run(recorder *r, scn_scenario *s, int64_t end) {
  scenario(s, 3);
  schedule(s);
  for (int32_t a = 1; a <= 3; a++) add_event(r, 0, "agent_joined", a, -1, "tick 0");
  add_event(r, 50, "fault_injected", 2, -1, "fault=2 kind=drop topic=command rate=0.5 duration_s=10");
  add_event(r, 100, "agent_killed", 3, -1, "fault=0");
  add_event(r, 100, "fault_injected", 3, -1, "fault=0 kind=kill restart_after_s=30 name=\"kill \\\"three\\\"\"");
  add_event(r, 150, "fault_cleared", 2, -1, "fault=2 kind=drop");
  add_event(r, 200, "fault_injected", 2, -1, "fault=1 kind=hang duration_s=5");
  add_event(r, 200, "agent_stopped", 2, -1, "fault=1");
  add_event(r, 250, "fault_cleared", 2, -1, "fault=1 kind=hang");
  add_event(r, 250, "agent_continued", 2, -1, "fault=1");
  add_event(r, 250, "agent_rejoined", 2, -1, "command for tick 250");
  add_event(r, 400, "fault_cleared", 3, -1, "fault=0 kind=kill");
  add_event(r, 400, "agent_restarted", 3, -1, "fault=0");
  add_event(r, 400, "agent_rejoined", 3, -1, "command for tick 400");
  add_event(r, 500, "fault_injected", 1, -1, "fault=3 kind=kill");
  add_event(r, 500, "agent_killed", 1, -1, "fault=3");
  add_event(r, end, "run_end", 0, -1, "success");
  for (int64_t k = 0; k <= end; k++)
    for (int32_t a = 3; a >= 1; a--) add_truth(r, k, a, (uint64_t)k);
}

static report_verdict judge(const scn_scenario *s, const recorder *r) {
  const report_end ok = {.world_exit = 0};
  report_verdict v;
  memset(&v, 0, sizeof v);
  report_verdict_of(s, r, NULL, NULL, &ok, &v);
  return v;
}

/* Time out per agent: from each process fault's injection to its
 * clearing (the tick the world holds until the agent is back), or to the
 * end; a message fault is no time out. */
static void out_s_per_agent(void) {
  recorder r = {0};
  scn_scenario s;
  scripted_run(&r, &s, 600);
  rec_sort(&r);
  SD_CHECK_NEAR(ofault_out_s(&s, &r, 3), 30.0, 1e-12);  /* ticks 100 .. 400 */
  SD_CHECK_NEAR(ofault_out_s(&s, &r, 2), 5.0, 1e-12);   /* 200 .. 250; the drop not */
  SD_CHECK_NEAR(ofault_out_s(&s, &r, 1), 10.0, 1e-12);  /* 500 .. the end, 600 */
  SD_CHECK(ofault_out_at(&s, &r, 3, 100) && ofault_out_at(&s, &r, 3, 399) && ofault_out_at(&s, &r, 3, 400));
  SD_CHECK(!ofault_out_at(&s, &r, 3, 99) && !ofault_out_at(&s, &r, 3, 401));
  SD_CHECK(!ofault_out_at(&s, &r, 2, 100) && ofault_out_at(&s, &r, 2, 220) && !ofault_out_at(&s, &r, 2, 300));
  SD_CHECK(ofault_out_at(&s, &r, 1, 599) && !ofault_out_at(&s, &r, 1, 499));
  SD_CHECK(ofault_out_for_good(&s, &r, 1) && !ofault_out_for_good(&s, &r, 3) && !ofault_out_for_good(&s, &r, 2));
  rec_free(&r);
  /* a restart that never came back (the run ended at the held tick): out to the end */
  memset(&r, 0, sizeof r);
  scenario(&s, 3);
  schedule(&s);
  add_event(&r, 40, "agent_lost", 3, -1, "liveliness lost"); /* before the fault: not out */
  add_event(&r, 50, "agent_rejoined", 3, -1, "command for tick 50");
  add_event(&r, 100, "fault_injected", 3, -1, "fault=0 kind=kill");
  add_event(&r, 400, "fault_cleared", 3, -1, "fault=0 kind=kill");
  add_event(&r, 400, "run_end", 0, -1, "startup failed");
  for (int64_t k = 0; k <= 400; k++) add_truth(&r, k, 3, 0);
  rec_sort(&r);
  SD_CHECK_NEAR(ofault_out_s(&s, &r, 3), 30.0, 1e-12);
  SD_CHECK(ofault_out_at(&s, &r, 3, 400) && !ofault_out_at(&s, &r, 3, 40));
  rec_free(&r);
  /* overlapping process faults of one agent count once: a kill over
   * 100 .. 400 and a hang (an extra entry) over 300 .. 450 are 35 s out */
  memset(&r, 0, sizeof r);
  scenario(&s, 3);
  schedule(&s);
  scn_fault more[6];
  memcpy(more, faults_, sizeof faults_);
  more[5] = faults_[1];
  more[5].agent = 3;
  s.faults = more;
  s.n_faults = 6;
  add_event(&r, 100, "fault_injected", 3, -1, "fault=0 kind=kill");
  add_event(&r, 300, "fault_injected", 3, -1, "fault=5 kind=hang");
  add_event(&r, 400, "fault_cleared", 3, -1, "fault=0 kind=kill");
  add_event(&r, 400, "agent_rejoined", 3, -1, "command for tick 400");
  add_event(&r, 450, "fault_cleared", 3, -1, "fault=5 kind=hang");
  add_event(&r, 450, "agent_rejoined", 3, -1, "command for tick 450");
  add_event(&r, 600, "run_end", 0, -1, "success");
  rec_sort(&r);
  SD_CHECK_NEAR(ofault_out_s(&s, &r, 3), 35.0, 1e-12);
  rec_free(&r);
}

/* A scheduled fault is not a failure: the run of the schedule succeeds,
 * also when the world reports a faulted agent lost while it is out. */
static void verdict_scheduled(void) {
  recorder r = {0};
  scn_scenario s;
  scripted_run(&r, &s, 600);
  add_event(&r, 101, "agent_lost", 3, -1, "liveliness lost");
  add_event(&r, 520, "agent_lost", 1, -1, "liveliness lost");
  rec_sort(&r);
  const report_verdict v = judge(&s, &r);
  SD_CHECK(!strcmp(v.reason, "success") && v.completed && v.exit_code == REPORT_EXIT_OK);
  rec_free(&r);
}

/* An unscheduled loss still fails the run: before a fault, after the
 * agent is back, of an agent without process faults. */
static void verdict_unscheduled(void) {
  static const struct {
    int64_t tick;
    int32_t agent;
    const char *reason;
  } loss[] = {{99, 3, "agent 3 lost"}, {300, 2, "agent 2 lost"}, {401, 3, "agent 3 lost"}, {499, 1, "agent 1 lost"}};
  for (size_t i = 0; i < sizeof loss / sizeof loss[0]; i++) {
    recorder r = {0};
    scn_scenario s;
    scripted_run(&r, &s, 600);
    add_event(&r, 150, "agent_lost", 3, -1, "liveliness lost"); /* scheduled: not the reason */
    add_event(&r, loss[i].tick, "agent_lost", loss[i].agent, -1, "tick timeout: no command for tick K in 5 s");
    rec_sort(&r);
    const report_verdict v = judge(&s, &r);
    if (strcmp(v.reason, loss[i].reason)) fprintf(stderr, "reason '%s', expected '%s'\n", v.reason, loss[i].reason);
    SD_CHECK(!strcmp(v.reason, loss[i].reason) && !v.completed && v.exit_code == REPORT_EXIT_CRITERIA);
    rec_free(&r);
  }
}

/* The tasks of an agent killed for good do not count: with its tasks the
 * only ones, duration reached completes the run as without criteria. */
static void verdict_out_for_good(void) {
  scn_task tasks[2];
  memset(tasks, 0, sizeof tasks);
  tasks[0].agent = 1;
  tasks[1].agent = 2;
  for (int with_task_2 = 0; with_task_2 < 2; with_task_2++) {
    for (int killed = 0; killed < 2; killed++) {
      recorder r = {0};
      scn_scenario s;
      scenario(&s, 3);
      schedule(&s);
      s.tasks = tasks;
      s.n_tasks = with_task_2 ? 2 : 1;
      s.success_all_tasks_done = true;
      if (killed) add_event(&r, 500, "fault_injected", 1, -1, "fault=3 kind=kill");
      add_event(&r, 1000, "run_end", 0, -1, "duration reached");
      rec_sort(&r);
      const report_verdict v = judge(&s, &r);
      const int want = killed && !with_task_2;
      SD_CHECK(!strcmp(v.reason, "duration reached"));
      SD_CHECK(v.completed == want && v.exit_code == (want ? REPORT_EXIT_OK : REPORT_EXIT_CRITERIA));
      rec_free(&r);
    }
  }
  /* a kill with a restart leaves the criteria as they were */
  recorder r = {0};
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  tasks[0].agent = 3;
  s.tasks = tasks;
  s.n_tasks = 1;
  s.success_all_tasks_done = true;
  add_event(&r, 100, "fault_injected", 3, -1, "fault=0 kind=kill");
  add_event(&r, 1000, "run_end", 0, -1, "duration reached");
  rec_sort(&r);
  const report_verdict v = judge(&s, &r);
  SD_CHECK(!v.completed && v.exit_code == REPORT_EXIT_CRITERIA);
  rec_free(&r);
}

/* faults[]: one entry per injected fault by (tick, index), its name, kind,
 * agent, port and target from its scenario entry and events, cleared_t_s
 * null while never cleared; out_s per agent; schema 3. */
static void summary_faults(void) {
  recorder r = {0};
  scn_scenario s;
  scripted_run(&r, &s, 600);
  rec_sort(&r);
  char *t = summary_text(&s, &r, "success");
  SD_CHECK(t != NULL);
  if (!t) return;
  SD_CHECK(json_valid(t));
  SD_CHECK(strstr(t, "\"schema\": 3,") != NULL);
  const char *f = strstr(t, "\"faults\": [");
  SD_CHECK(f != NULL);
  static const char *const want[] = {
    "{\"name\": \"\", \"t_s\": 5, \"kind\": \"drop\", \"agent\": 2, \"port\": -1, \"target\": \"command\", "
    "\"cleared_t_s\": 15, \"detail\": \"fault=2 kind=drop topic=command rate=0.5 duration_s=10\"}",
    "{\"name\": \"kill \\\"three\\\"\", \"t_s\": 10, \"kind\": \"kill\", \"agent\": 3, \"port\": -1, "
    "\"target\": \"process\", \"cleared_t_s\": 40, \"detail\": \"fault=0 kind=kill restart_after_s=30 "
    "name=\\\"kill \\\\\\\"three\\\\\\\"\\\"\"}",
    "{\"name\": \"\", \"t_s\": 20, \"kind\": \"hang\", \"agent\": 2, \"port\": -1, \"target\": \"process\", "
    "\"cleared_t_s\": 25, \"detail\": \"fault=1 kind=hang duration_s=5\"}",
    "{\"name\": \"\", \"t_s\": 50, \"kind\": \"kill\", \"agent\": 1, \"port\": -1, \"target\": \"process\", "
    "\"cleared_t_s\": null, \"detail\": \"fault=3 kind=kill\"}"};
  const char *p = f;
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
    const char *q = p ? strstr(p, want[i]) : NULL;
    if (!q) fprintf(stderr, "faults[%zu] missing or out of order: %s\nin: %s\n", i, want[i], f ? f : "");
    SD_CHECK(q != NULL);
    p = q ? q + strlen(want[i]) : NULL;
  }
  SD_CHECK(p && !strcmp(p, "\n  ]\n}\n")); /* nothing more: fault 4 never happened */
  SD_CHECK(strstr(t, "{\"id\": 1, ") && strstr(strstr(t, "{\"id\": 1, "), "\"lost\": false, \"out_s\": 10, "));
  SD_CHECK(strstr(t, "{\"id\": 2, ") && strstr(strstr(t, "{\"id\": 2, "), "\"lost\": false, \"out_s\": 5, "));
  SD_CHECK(strstr(t, "{\"id\": 3, ") && strstr(strstr(t, "{\"id\": 3, "), "\"lost\": false, \"out_s\": 30, "));
  SD_CHECK(strstr(t, "\"telemetry_gaps\": 0,") != NULL);
  free(t);
  rec_free(&r);
  /* without faults: an empty list, out_s 0 */
  memset(&r, 0, sizeof r);
  scenario(&s, 1);
  add_truth(&r, 0, 1, 0);
  add_event(&r, 0, "run_end", 0, -1, "duration reached");
  rec_sort(&r);
  t = summary_text(&s, &r, "success");
  SD_CHECK(t && json_valid(t) && strstr(t, "\"faults\": []\n}\n") && strstr(t, "\"out_s\": 0, "));
  free(t);
  rec_free(&r);
}

/* Target names: what each kind hits. */
static void fault_targets(void) {
  scn_fault f;
  char b[64];
  memset(&f, 0, sizeof f);
  f.port = f.axis = -1;
  f.kind = SCN_FAULT_DELAY, f.topic = SCN_TOPIC_STATUS;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "status"));
  f.kind = SCN_FAULT_SENSOR, f.sensor = 0;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "gnss"));
  f.sensor = 6, f.port = 2; /* SENS_LATCH */
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "latches port 2"));
  f.kind = SCN_FAULT_ACTUATOR, f.actuator = SCN_ACT_WHEEL, f.axis = 2, f.port = -1;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "wheel z"));
  f.actuator = SCN_ACT_EHS_J2, f.axis = -1, f.port = 1;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "ehs_j2 port 1"));
  f.kind = SCN_FAULT_MAGNET, f.port = 3;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "port 3"));
  f.kind = SCN_FAULT_RELEASE;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "port 3"));
  f.kind = SCN_FAULT_HANG;
  ofault_target(&f, b, sizeof b);
  SD_CHECK(!strcmp(b, "process"));
}

/* ---- telemetry_gaps: counted from the rows recorded ------------------- */

static void telemetry_gaps(void) {
  recorder r = {0};
  scn_scenario s;
  scripted_run(&r, &s, 600); /* every body every tick, the killed agents' too */
  rec_sort(&r);
  SD_CHECK(rec_telemetry_gaps(&r, &s) == 0);
  rec_free(&r);

  /* one planted missing row, a duplicate of another row (it hides nothing),
   * an agent not in the scenario (not counted) */
  memset(&r, 0, sizeof r);
  scripted_run(&r, &s, 600);
  for (size_t i = 0; i < r.n_truth; i++)
    if (r.truth[i].tick == 300 && r.truth[i].agent == 2) r.truth[i] = r.truth[i - 1]; /* (300, 3) twice */
  add_truth(&r, 300, 9, 0);
  rec_sort(&r);
  SD_CHECK(rec_telemetry_gaps(&r, &s) == 1);
  char *t = summary_text(&s, &r, "success");
  SD_CHECK(t && strstr(t, "\"telemetry_gaps\": 1,"));
  free(t);
  rec_free(&r);

  /* the last tick's rows missing: run_end tells the tick ran */
  memset(&r, 0, sizeof r);
  scripted_run(&r, &s, 600);
  for (size_t i = 0; i < r.n_ev; i++)
    if (!strcmp(r.ev[i].kind, "run_end")) r.ev[i].tick = 601;
  rec_sort(&r);
  SD_CHECK(rec_end_tick(&r) == 601 && rec_telemetry_gaps(&r, &s) == 3);
  rec_free(&r);

  /* no tick ran: no gap */
  memset(&r, 0, sizeof r);
  add_event(&r, 0, "run_end", 0, -1, "startup failed");
  rec_sort(&r);
  SD_CHECK(rec_end_tick(&r) == -1 && rec_telemetry_gaps(&r, &s) == 0);
  rec_free(&r);
  /* nothing at all of a run that ran: every row is a gap */
  memset(&r, 0, sizeof r);
  add_event(&r, 9, "run_end", 0, -1, "duration reached");
  rec_sort(&r);
  SD_CHECK(rec_telemetry_gaps(&r, &s) == 30);
  rec_free(&r);
}


/* ---- the progress line's active faults ---------------------------------- */

static void progress_faults(void) {
  scn_scenario s;
  scenario(&s, 3);
  schedule(&s);
  faults_[4].kind = SCN_FAULT_MAGNET, faults_[4].port = 1, faults_[4].mode = SCN_FMODE_DEAD;
  FILE *out = tmpfile();
  SD_CHECK(out != NULL);
  if (!out) return;
  const progress_params pp = {.out = out, .tty = 0, .quiet = 0};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  recorder r = {0};
  add_truth(&r, 100, 1, 0);
  r.truth[0].loop_wall_s = 1.0;
  const progress_in in = {.s = &s, .r = &r, .a = NULL, .wall_s = 1.0, .final = 1};
  char d[320];
  swarm_Event e = {.tick = 50, .t_ns = 5000000000LL, .kind = "fault_injected", .agent = 2, .port = -1,
                   .detail = "fault=2 kind=drop topic=command", .mode_from = swarm_MODE_NONE,
                   .mode_to = swarm_MODE_NONE};
  progress_event(&p, &pp, &e);
  progress_detail(&p, &in, d, sizeof d);
  SD_CHECK(!strcmp(d, "  faults: drop/command a2") && p.live == 3); /* a message fault: still live */
  e = (swarm_Event){.tick = 100, .t_ns = 10000000000LL, .kind = "fault_injected", .agent = 3, .port = -1,
                    .detail = "fault=0 kind=kill"};
  progress_event(&p, &pp, &e);
  e.kind = "agent_killed", e.detail = "fault=0";
  progress_event(&p, &pp, &e);
  e.kind = "agent_lost", e.detail = "liveliness lost"; /* counted at the fault already */
  progress_event(&p, &pp, &e);
  SD_CHECK(p.live == 2);
  e = (swarm_Event){.tick = 100, .kind = "fault_injected", .agent = 1, .port = 1, .detail = "fault=4 kind=magnet"};
  progress_event(&p, &pp, &e);
  e = (swarm_Event){.tick = 100, .kind = "fault_injected", .agent = 1, .detail = "fault=9 kind=kill"}; /* none */
  progress_event(&p, &pp, &e);
  e = (swarm_Event){.tick = 100, .kind = "fault_injected", .agent = 2, .detail = "fault=3 kind=kill"}; /* agent 1's */
  progress_event(&p, &pp, &e);
  progress_detail(&p, &in, d, sizeof d);
  SD_CHECK(!strcmp(d, "  faults: kill a3, drop/command a2, magnet a1 p1") && p.live == 2);
  if (strcmp(d, "  faults: kill a3, drop/command a2, magnet a1 p1")) fprintf(stderr, "got '%s'\n", d);
  progress_detail(&p, &in, d, 40); /* what does not fit is counted */
  SD_CHECK(!strcmp(d, "  faults: kill a3, +2 more"));
  if (strcmp(d, "  faults: kill a3, +2 more")) fprintf(stderr, "got '%s'\n", d);
  progress_step(&p, &pp, &in);
  e = (swarm_Event){.tick = 150, .t_ns = 15000000000LL, .kind = "fault_cleared", .agent = 2,
                    .detail = "fault=2 kind=drop"};
  progress_event(&p, &pp, &e);
  e = (swarm_Event){.tick = 400, .t_ns = 40000000000LL, .kind = "fault_cleared", .agent = 3,
                    .detail = "fault=0 kind=kill"};
  progress_event(&p, &pp, &e);
  SD_CHECK(p.live == 3); /* back at the clearing (the world holds the tick until it is) */
  e.kind = "agent_rejoined", e.detail = "command for tick 400";
  progress_event(&p, &pp, &e);
  progress_detail(&p, &in, d, sizeof d);
  SD_CHECK(!strcmp(d, "  faults: magnet a1 p1") && p.live == 3);
  rewind(out);
  char text[2048] = "";
  text[fread(text, 1, sizeof text - 1, out)] = 0;
  static const char want[] =
    "[swarmdock] t = 5.0 s: fault_injected agent 2: fault=2 kind=drop topic=command\n"
    "[swarmdock] t = 10.0 s: fault_injected agent 3: fault=0 kind=kill\n"
    "[swarmdock] t = 10.0 s: agent_killed agent 3: fault=0\n"
    "[swarmdock] t = 10.0 s: agent_lost agent 3: liveliness lost\n"
    "[swarmdock] t = 0.0 s: fault_injected agent 1: fault=4 kind=magnet\n"
    "[swarmdock] t = 0.0 s: fault_injected agent 1: fault=9 kind=kill\n"
    "[swarmdock] t = 0.0 s: fault_injected agent 2: fault=3 kind=kill\n"
    "[swarmdock] t = 10.0 / 100 s, tick 100, agents live 2/3  faults: kill a3, drop/command a2, magnet a1 p1, "
    "10x real time\n"
    "[swarmdock] t = 15.0 s: fault_cleared agent 2: fault=2 kind=drop\n"
    "[swarmdock] t = 40.0 s: fault_cleared agent 3: fault=0 kind=kill\n"
    "[swarmdock] t = 40.0 s: agent_rejoined agent 3: command for tick 400\n";
  SD_CHECK(!strcmp(text, want));
  if (strcmp(text, want)) fprintf(stderr, "got:\n%s", text);
  progress_fini(&p);
  fclose(out);
  rec_free(&r);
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
             SD_CASE(orchestrator_event), SD_CASE(orchestrator_event_order),
             SD_CASE(signals_on_a_child), SD_CASE(handle_in_full), SD_CASE(out_s_per_agent), SD_CASE(verdict_scheduled),
             SD_CASE(verdict_unscheduled), SD_CASE(verdict_out_for_good), SD_CASE(summary_faults),
             SD_CASE(fault_targets), SD_CASE(telemetry_gaps), SD_CASE(progress_faults),
             SD_CASE(truth_csv_state_digest))
