/* test_orchestrator.c — the orchestrator's modules without DDS: the
 * verdict and exit-code rules, the summary's nav block and nav.png's data
 * (report.h), the progress display (progress.h) and the scenario -> wire
 * encoding (ocodec.h).
 *
 * The recorder is filled with scripted samples as the DDS readers would
 * hand them over; the expected reasons, codes and lines are the rules as
 * docs/outputs.md states them, and the wire values are the IDL's names.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "assembly.h"
#include "ocodec.h"
#include "progress.h"
#include "record.h"
#include "report.h"
#include "scenario.h"
#include "json_check.h"
#include "summary_text.h"
#include "sd_test.h"

/* ---- helpers --------------------------------------------------------- */

#define NO_MODE swarm_MODE_NONE

static void add_event_full(recorder *r, int64_t tick, const char *kind, int32_t agent, int32_t port,
                           int32_t peer, const char *detail, int32_t mode_from, int32_t mode_to) {
  swarm_Event e = {.tick = tick,
                   .t_ns = tick * 100000000LL,
                   .kind = (char *)kind,
                   .agent = agent,
                   .port = port,
                   .peer_agent = peer,
                   .peer_port = -1,
                   .detail = (char *)detail,
                   .mode_from = mode_from,
                   .mode_to = mode_to};
  SD_CHECK(rec_add_event(r, &e) == 0);
}

/* An event as sdd_event writes it: no mode change. */
static void add_event(recorder *r, int64_t tick, const char *kind, int32_t agent, int32_t peer,
                      const char *detail) {
  add_event_full(r, tick, kind, agent, -1, peer, detail, NO_MODE, NO_MODE);
}

/* A guidance mode change as sdd_event_mode writes it. */
static void add_mode(recorder *r, int64_t tick, int32_t agent, int32_t from, int32_t to, const char *detail) {
  add_event_full(r, tick, "mode_change", agent, -1, 0, detail, from, to);
}

static void add_truth(recorder *r, int64_t tick, int32_t agent, int32_t latch_peer0, double loop_wall_s) {
  swarm_Truth t;
  memset(&t, 0, sizeof t);
  t.tick = tick;
  t.t_ns = tick * 100000000LL;
  t.agent = agent;
  t.live = 1;
  t.latch_peer[0] = latch_peer0;
  t.latch_peer_port[0] = latch_peer0 ? 0 : -1;
  t.loop_wall_s = loop_wall_s;
  SD_CHECK(rec_add_truth(r, &t) == 0);
}

/* A scenario of n agents (ids 1..n), duration 100 s; `criteria`: success
 * is all tasks done, with one task. */
static scn_agent agents_[8];
static scn_task task_;
static void scenario(scn_scenario *s, size_t n, int criteria) {
  scn_defaults(s);
  snprintf(s->name, sizeof s->name, "scripted");
  s->duration_s = 100.0;
  memset(agents_, 0, sizeof agents_);
  for (size_t i = 0; i < n; i++) agents_[i].id = (int32_t)i + 1;
  s->agents = agents_;
  s->n_agents = n;
  memset(&task_, 0, sizeof task_);
  task_.agent = 1;
  s->tasks = &task_;
  s->n_tasks = 1;
  s->success_all_tasks_done = criteria;
}

/* A spawned run that ended on its own: the world exited with 0. */
static const report_end ended_ok = {.interrupted = 0, .run_failed = 0, .no_spawn = 0, .world_exit = 0};

static report_verdict judge(const recorder *r, int criteria, const report_end *end) {
  scn_scenario s;
  scenario(&s, 2, criteria);
  report_verdict v;
  memset(&v, 0, sizeof v);
  report_verdict_of(&s, r, NULL, NULL, end, &v);
  return v;
}

#define CHECK_VERDICT(v, want_reason, want_completed, want_code)                                     \
  do {                                                                                               \
    if (strcmp((v).reason, (want_reason)) != 0) {                                                    \
      fprintf(stderr, "%s:%d: reason '%s', expected '%s'\n", __FILE__, __LINE__, (v).reason,          \
              (want_reason));                                                                        \
      sd_test_failed = 1;                                                                            \
    }                                                                                                \
    SD_CHECK((v).completed == (want_completed));                                                     \
    SD_CHECK((v).exit_code == (want_code));                                                          \
  } while (0)

/* ---- the verdict and exit codes (report.h) ----------------------------- */

static void verdict_success(void) {
  recorder r = {0};
  add_event(&r, 0, "agent_joined", 1, 0, "tick 0");
  add_event(&r, 40, "task_done", 1, 0, "task 0");
  add_event(&r, 41, "run_end", 0, 0, "success");
  rec_sort(&r);
  const report_verdict v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "success", 1, REPORT_EXIT_OK);
  rec_free(&r);
}

/* The duration ran out before the criteria held: not completed, exit 1;
 * without criteria, running the duration is the success. */
static void verdict_timeout(void) {
  recorder r = {0};
  add_event(&r, 1000, "run_end", 0, 0, "duration reached");
  rec_sort(&r);
  report_verdict v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "duration reached", 0, REPORT_EXIT_CRITERIA);
  v = judge(&r, 0, &ended_ok);
  CHECK_VERDICT(v, "duration reached", 1, REPORT_EXIT_OK);
  rec_free(&r);
}

/* A failed task leaves the criteria unmet: the world runs the duration. */
static void verdict_task_failed(void) {
  recorder r = {0};
  add_event(&r, 300, "task_failed", 1, 0, "task 2: capture timed out");
  add_event(&r, 1000, "run_end", 0, 0, "duration reached");
  rec_sort(&r);
  const report_verdict v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "duration reached", 0, REPORT_EXIT_CRITERIA);
  rec_free(&r);
}

static void verdict_agent_lost(void) {
  recorder r = {0};
  add_event(&r, 200, "agent_lost", 2, 0, "liveliness lost");
  add_event(&r, 1000, "run_end", 0, 0, "duration reached");
  rec_sort(&r);
  report_verdict v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "agent 2 lost", 0, REPORT_EXIT_CRITERIA);
  /* a lost agent fails the run even when the rest succeeded, criteria or not */
  recorder r2 = {0};
  add_event(&r2, 200, "agent_lost", 2, 0, "tick timeout");
  add_event(&r2, 250, "agent_rejoined", 2, 0, "");
  add_event(&r2, 500, "run_end", 0, 0, "success");
  rec_sort(&r2);
  v = judge(&r2, 0, &ended_ok);
  CHECK_VERDICT(v, "agent 2 lost", 0, REPORT_EXIT_CRITERIA);
  rec_free(&r);
  rec_free(&r2);
}

/* A collision fails the run and names both agents; it is the reason over
 * a lost agent. */
static void verdict_collision(void) {
  recorder r = {0};
  add_event(&r, 120, "collision", 1, 2, "bus 1 / bus 2");
  add_event(&r, 300, "run_end", 0, 0, "success");
  rec_sort(&r);
  report_verdict v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "collision: agent 1 with agent 2", 0, REPORT_EXIT_CRITERIA);
  add_event(&r, 100, "agent_lost", 3, 0, "liveliness lost");
  rec_sort(&r);
  v = judge(&r, 1, &ended_ok);
  CHECK_VERDICT(v, "collision: agent 1 with agent 2", 0, REPORT_EXIT_CRITERIA);
  rec_free(&r);
}

/* Ctrl-C: the world says so (run_end "interrupted"), which neither a lost
 * agent nor a collision overrides; exit 1 even when the world is gone
 * without a word, or when the run itself failed meanwhile. */
static void verdict_interrupted(void) {
  const report_end intr = {.interrupted = 1, .world_exit = 0};
  recorder r = {0};
  add_event(&r, 30, "agent_lost", 2, 0, "liveliness lost");
  add_event(&r, 31, "collision", 1, 2, "");
  add_event(&r, 32, "run_end", 0, 0, "interrupted");
  rec_sort(&r);
  report_verdict v = judge(&r, 1, &intr);
  CHECK_VERDICT(v, "interrupted", 0, REPORT_EXIT_CRITERIA);
  recorder none = {0};
  const report_end intr_killed = {.interrupted = 1, .world_exit = -1};
  v = judge(&none, 1, &intr_killed);
  CHECK_VERDICT(v, "interrupted", 0, REPORT_EXIT_CRITERIA);
  const report_end intr_failed = {.interrupted = 1, .run_failed = 1, .world_exit = -1};
  v = judge(&r, 1, &intr_failed);
  CHECK_VERDICT(v, "interrupted", 0, REPORT_EXIT_CRITERIA);
  rec_free(&r);
}

/* The run itself failed: exit 3 — the world died without run_end, ended
 * with an error or could not start, or the orchestrator failed. */
static void verdict_run_failed(void) {
  recorder none = {0};
  const report_end died = {.world_exit = -1};
  report_verdict v = judge(&none, 1, &died);
  CHECK_VERDICT(v, "world ended without run_end", 0, REPORT_EXIT_FAILED);

  recorder r = {0};
  add_event(&r, 50, "run_end", 0, 0, "physics failure");
  rec_sort(&r);
  const report_end world_failed = {.world_exit = 3};
  v = judge(&r, 1, &world_failed);
  CHECK_VERDICT(v, "physics failure", 0, REPORT_EXIT_FAILED);

  recorder st = {0};
  add_event(&st, 0, "run_end", 0, 0, "startup failed");
  rec_sort(&st);
  v = judge(&st, 1, &ended_ok);
  CHECK_VERDICT(v, "startup failed", 0, REPORT_EXIT_FAILED);

  /* a success the orchestrator could not follow to the end (no data, a
   * recorder out of memory) is reported as it was, but exits 3 */
  recorder ok = {0};
  add_event(&ok, 40, "run_end", 0, 0, "success");
  rec_sort(&ok);
  const report_end orch_failed = {.run_failed = 1, .world_exit = 0};
  v = judge(&ok, 1, &orch_failed);
  CHECK_VERDICT(v, "success", 1, REPORT_EXIT_FAILED);
  /* a world that exits non-zero after a success fails the run too */
  const report_end bad_exit = {.world_exit = 1};
  v = judge(&ok, 1, &bad_exit);
  CHECK_VERDICT(v, "success", 0, REPORT_EXIT_FAILED);
  rec_free(&r);
  rec_free(&st);
  rec_free(&ok);
}

/* --no-spawn: the world's exit is unknown; run_end alone decides. */
static void verdict_no_spawn(void) {
  const report_end ns = {.no_spawn = 1, .world_exit = -1};
  recorder ok = {0};
  add_event(&ok, 40, "run_end", 0, 0, "success");
  rec_sort(&ok);
  report_verdict v = judge(&ok, 1, &ns);
  CHECK_VERDICT(v, "success", 1, REPORT_EXIT_OK);
  recorder none = {0};
  v = judge(&none, 1, &ns);
  CHECK_VERDICT(v, "world ended without run_end", 0, REPORT_EXIT_FAILED);
  rec_free(&ok);
}

/* A formation run succeeds only with the formation complete; the reason
 * then says how far it got.  Another reason stays as it is. */
static void verdict_formation(void) {
  scn_scenario s;
  scenario(&s, 6, 1);
  asm_plan *a = calloc(1, sizeof *a);
  SD_CHECK(a != NULL);
  if (!a) return;
  a->on = 1;
  asm_status fm = {.complete = 0, .complete_at_s = -1.0, .edges = 6, .edges_latched = 5, .max_edge_error_m = 0.125};
  recorder r = {0};
  add_event(&r, 900, "run_end", 0, 0, "success");
  rec_sort(&r);
  report_verdict v;
  report_verdict_of(&s, &r, a, &fm, &ended_ok, &v);
  CHECK_VERDICT(v, "formation incomplete: 5 of 6 latches, edge error 0.125 m", 0, REPORT_EXIT_CRITERIA);
  fm.complete = 1;
  fm.edges_latched = 6;
  report_verdict_of(&s, &r, a, &fm, &ended_ok, &v);
  CHECK_VERDICT(v, "success", 1, REPORT_EXIT_OK);
  /* no formation planned: the status does not matter */
  fm.complete = 0;
  a->on = 0;
  report_verdict_of(&s, &r, a, &fm, &ended_ok, &v);
  CHECK_VERDICT(v, "success", 1, REPORT_EXIT_OK);
  a->on = 1;
  recorder d = {0};
  add_event(&d, 25000, "run_end", 0, 0, "duration reached");
  rec_sort(&d);
  report_verdict_of(&s, &d, a, &fm, &ended_ok, &v);
  CHECK_VERDICT(v, "duration reached", 0, REPORT_EXIT_CRITERIA);
  rec_free(&r);
  rec_free(&d);
  free(a);
}

/* ---- the progress display (progress.h) --------------------------------- */

typedef struct capture {
  char *text;
  size_t len;
  FILE *f;
} capture;

static void capture_open(capture *c) {
  memset(c, 0, sizeof *c);
  c->f = open_memstream(&c->text, &c->len);
  SD_CHECK(c->f != NULL);
}

static const char *capture_text(capture *c) {
  fflush(c->f);
  return c->text ? c->text : "";
}

static void capture_close(capture *c) {
  fclose(c->f);
  free(c->text);
}

#define CHECK_TEXT(got, want)                                                                       \
  do {                                                                                              \
    const char *g_ = (got), *w_ = (want);                                                           \
    if (strcmp(g_, w_) != 0) {                                                                      \
      fprintf(stderr, "%s:%d: text\n  '%s'\nexpected\n  '%s'\n", __FILE__, __LINE__, g_, w_);        \
      sd_test_failed = 1;                                                                           \
    }                                                                                               \
  } while (0)

/* Six agents of a hexagon (6 planned latches): agents 1 and 2 latched to
 * each other and 3 to 4, in their newest Truth. */
static void hexagon_truth(recorder *r, int64_t tick) {
  add_truth(r, tick - 1, 1, 0, 1.0); /* older rows: superseded */
  add_truth(r, tick - 1, 3, 0, 1.0);
  add_truth(r, tick, 1, 2, 1.0);
  add_truth(r, tick, 2, 1, 1.0);
  add_truth(r, tick, 3, 4, 1.0);
  add_truth(r, tick, 4, 3, 1.0);
  add_truth(r, tick, 5, 0, 1.0);
  add_truth(r, tick, 6, 0, 2.5); /* the last row: t = 50 s over 2.5 s of loop: 20x */
}

/* The modes come from each agent's newest guidance mode change (mode_to),
 * never from the text: port and dock changes and other events carry
 * MODE_NONE and are passed over, whatever their detail says. */
static void progress_modes_from_mode_to(void) {
  scn_scenario s;
  scenario(&s, 6, 1);
  asm_plan *a = calloc(1, sizeof *a);
  SD_CHECK(a != NULL);
  if (!a) return;
  a->on = 1;
  a->plan.n_edges = 6;
  recorder r = {0};
  hexagon_truth(&r, 500);
  /* agent 1: transit -> approach -> station, then a port change and a dock change */
  add_mode(&r, 10, 1, swarm_MODE_IDLE, swarm_MODE_TRANSIT, "idle -> transit");
  add_mode(&r, 200, 1, swarm_MODE_TRANSIT, swarm_MODE_APPROACH, "transit -> approach");
  add_mode(&r, 300, 1, swarm_MODE_APPROACH, swarm_MODE_STATION, "approach -> station");
  add_event_full(&r, 310, "mode_change", 1, 0, 0, "port 0: braked -> track", NO_MODE, NO_MODE);
  add_event_full(&r, 320, "mode_change", 1, 0, 2, "dock 0 port 0 partner 2: wait -> extend", NO_MODE, NO_MODE);
  /* agent 2: station; its text says otherwise (the text is not read) */
  add_mode(&r, 300, 2, swarm_MODE_APPROACH, swarm_MODE_STATION, "approach -> hold");
  /* agent 3: extend, then an event whose text looks like a mode change */
  add_mode(&r, 350, 3, swarm_MODE_STATION, swarm_MODE_EXTEND, "station -> extend");
  add_event(&r, 360, "mode_change", 3, 0, "extend -> failed");
  add_event(&r, 370, "task_done", 3, 0, "task 4");
  /* agent 4: hold; agent 5: undock (MODE_RELEASE) */
  add_mode(&r, 400, 4, swarm_MODE_CAPTURE, swarm_MODE_HOLD, "capture -> hold");
  add_mode(&r, 450, 5, swarm_MODE_HOLD, swarm_MODE_RELEASE, "hold -> undock");
  /* agent 6: back to idle, which the display does not count (it hides the older keep) */
  add_mode(&r, 100, 6, swarm_MODE_HOLD, swarm_MODE_KEEP, "hold -> keep");
  add_mode(&r, 420, 6, swarm_MODE_KEEP, swarm_MODE_IDLE, "keep -> idle");
  /* a mode change of an agent not in the scenario */
  add_mode(&r, 420, 9, swarm_MODE_IDLE, swarm_MODE_TRANSIT, "idle -> transit");

  const progress_params pp = {.out = NULL, .tty = 0, .quiet = 0};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  const progress_in in = {.s = &s, .r = &r, .a = a, .wall_s = 10.0, .t_start_wall_s = 0.0, .final = 0};
  char d[160];
  progress_detail(&p, &in, d, sizeof d);
  CHECK_TEXT(d, "  latches 2/6  modes 2 station 1 extend 1 hold 1 undock");

  /* every shown mode in the display's order */
  recorder all = {0};
  hexagon_truth(&all, 500);
  const int32_t order[6] = {swarm_MODE_FAILED, swarm_MODE_KEEP, swarm_MODE_CAPTURE,
                            swarm_MODE_APPROACH, swarm_MODE_TRANSIT, swarm_MODE_STATION};
  for (int i = 0; i < 6; i++) add_mode(&all, 100, i + 1, swarm_MODE_IDLE, order[i], "");
  const progress_in in_all = {.s = &s, .r = &all, .a = a, .wall_s = 10.0};
  progress_detail(&p, &in_all, d, sizeof d);
  CHECK_TEXT(d, "  latches 2/6  modes 1 transit 1 approach 1 station 1 capture 1 keep 1 failed");

  /* no mode change at all: latches only */
  recorder quiet = {0};
  hexagon_truth(&quiet, 500);
  const progress_in in_q = {.s = &s, .r = &quiet, .a = a, .wall_s = 10.0};
  progress_detail(&p, &in_q, d, sizeof d);
  CHECK_TEXT(d, "  latches 2/6");
  progress_fini(&p);
  rec_free(&r);
  rec_free(&all);
  rec_free(&quiet);
  free(a);
}

/* Without a formation: the latches when there are any, no modes. */
static void progress_no_formation(void) {
  scn_scenario s;
  scenario(&s, 6, 1);
  recorder r = {0};
  hexagon_truth(&r, 500);
  add_mode(&r, 100, 1, swarm_MODE_IDLE, swarm_MODE_TRANSIT, "idle -> transit");
  const progress_params pp = {.out = NULL};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  asm_plan off;
  memset(&off, 0, sizeof off);
  char d[160];
  const progress_in in = {.s = &s, .r = &r, .a = &off};
  progress_detail(&p, &in, d, sizeof d);
  CHECK_TEXT(d, "  latches 2");
  recorder none = {0};
  add_truth(&none, 5, 1, 0, 1.0);
  const progress_in in0 = {.s = &s, .r = &none, .a = NULL};
  progress_detail(&p, &in0, d, sizeof d);
  CHECK_TEXT(d, "");
  progress_fini(&p);
  rec_free(&r);
  rec_free(&none);
}

/* Not a terminal: a line per tenth of the duration, and the final line. */
static void progress_lines(void) {
  scn_scenario s;
  scenario(&s, 6, 1);
  asm_plan *a = calloc(1, sizeof *a);
  SD_CHECK(a != NULL);
  if (!a) return;
  a->on = 1;
  a->plan.n_edges = 6;
  capture c;
  capture_open(&c);
  const progress_params pp = {.out = c.f, .tty = 0, .quiet = 0};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  recorder r = {0};
  progress_in in = {.s = &s, .r = &r, .a = a, .wall_s = 1.0, .t_start_wall_s = 0.0};
  progress_step(&p, &pp, &in); /* nothing recorded yet: nothing printed */
  CHECK_TEXT(capture_text(&c), "");
  hexagon_truth(&r, 500); /* t = 50 s */
  add_mode(&r, 400, 1, swarm_MODE_CAPTURE, swarm_MODE_HOLD, "capture -> hold");
  progress_step(&p, &pp, &in);
  progress_step(&p, &pp, &in); /* the same tenth: once */
  CHECK_TEXT(capture_text(&c),
             "[swarmdock] t = 50.0 / 100 s, tick 500, agents live 6/6  latches 2/6  modes 1 hold, 20x real time\n");
  /* an agent lost: its own line, and one agent fewer live */
  swarm_Event lost = {.tick = 520, .t_ns = 52000000000LL, .kind = "agent_lost", .agent = 5, .detail = "liveliness lost",
                      .mode_from = NO_MODE, .mode_to = NO_MODE};
  progress_event(&p, &pp, &lost);
  in.final = 1;
  progress_step(&p, &pp, &in);
  CHECK_TEXT(capture_text(&c),
             "[swarmdock] t = 50.0 / 100 s, tick 500, agents live 6/6  latches 2/6  modes 1 hold, 20x real time\n"
             "[swarmdock] t = 52.0 s: agent_lost agent 5: liveliness lost\n"
             "[swarmdock] t = 50.0 / 100 s, tick 500, agents live 5/6  latches 2/6  modes 1 hold, 20x real time\n");
  progress_fini(&p);
  capture_close(&c);
  rec_free(&r);
  free(a);
}

/* A terminal: one line redrawn (\r) at most every 0.2 s, with the wall
 * time since the start; the final line ends it. */
static void progress_tty(void) {
  scn_scenario s;
  scenario(&s, 1, 1);
  capture c;
  capture_open(&c);
  const progress_params pp = {.out = c.f, .tty = 1, .quiet = 0};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  recorder r = {0};
  add_truth(&r, 125, 1, 0, 2.5);
  progress_in in = {.s = &s, .r = &r, .a = NULL, .wall_s = 3.0, .t_start_wall_s = 1.0};
  progress_step(&p, &pp, &in);
  in.wall_s = 3.1; /* within 0.2 s: not redrawn */
  progress_step(&p, &pp, &in);
  const char *line = "\r[swarmdock] t =    12.5 / 100 s  tick    125  agents live 1/1       5x real time    2.0 s";
  CHECK_TEXT(capture_text(&c), line);
  in.final = 1; /* the final line is drawn whatever the interval */
  progress_step(&p, &pp, &in);
  char want[512];
  snprintf(want, sizeof want, "%s%s\n", line,
           "\r[swarmdock] t =    12.5 / 100 s  tick    125  agents live 1/1       5x real time    2.1 s");
  CHECK_TEXT(capture_text(&c), want);
  progress_fini(&p);
  capture_close(&c);
  rec_free(&r);
}

/* Lost, rejoined and refused commands get a line (a fresh one on a
 * terminal); --quiet prints nothing but still counts who is live. */
static void progress_events(void) {
  scn_scenario s;
  scenario(&s, 3, 1);
  capture c;
  capture_open(&c);
  progress_params pp = {.out = c.f, .tty = 1, .quiet = 0};
  progress_state p;
  SD_CHECK(progress_init(&p, &pp, &s) == PROGRESS_OK);
  SD_CHECK(p.live == 3);
  swarm_Event e = {.tick = 10, .t_ns = 1000000000LL, .kind = "agent_lost", .agent = 2, .detail = "tick timeout",
                   .mode_from = NO_MODE, .mode_to = NO_MODE};
  progress_event(&p, &pp, &e);
  SD_CHECK(p.live == 2);
  e.kind = "agent_rejoined";
  e.detail = "";
  progress_event(&p, &pp, &e);
  SD_CHECK(p.live == 3);
  e.kind = "command_rejected";
  e.detail = "NaN in force_B";
  progress_event(&p, &pp, &e);
  e.kind = "task_done"; /* not shown */
  progress_event(&p, &pp, &e);
  static const char shown[] = "\n[swarmdock] t = 1.0 s: agent_lost agent 2: tick timeout\n"
                              "\n[swarmdock] t = 1.0 s: agent_rejoined agent 2: \n"
                              "\n[swarmdock] t = 1.0 s: command_rejected agent 2: NaN in force_B\n";
  CHECK_TEXT(capture_text(&c), shown);
  pp.quiet = 1;
  e.kind = "agent_lost";
  for (int i = 0; i < 4; i++) progress_event(&p, &pp, &e); /* an agent lost once however often told */
  SD_CHECK(p.live == 2);
  for (int32_t a = 1; a <= 4; a++) { /* agent 4 is not in the scenario */
    e.agent = a;
    progress_event(&p, &pp, &e);
  }
  SD_CHECK(p.live == 0);
  recorder r = {0};
  add_truth(&r, 10, 1, 0, 1.0);
  const progress_in in = {.s = &s, .r = &r, .final = 1};
  progress_step(&p, &pp, &in);
  CHECK_TEXT(capture_text(&c), shown);
  progress_fini(&p);
  capture_close(&c);
  rec_free(&r);
}

/* ---- the task encoding (ocodec.h) --------------------------------------- */

static scn_task task(scn_task_kind kind) {
  scn_task t;
  memset(&t, 0, sizeof t);
  t.kind = kind;
  t.agent = 1;
  t.t_s = 2.5;
  return t;
}

static swarm_Task encode(const scn_task *t) {
  swarm_Task o;
  memset(&o, 0x5a, sizeof o); /* ocodec_task clears what it does not set */
  SD_CHECK(ocodec_task(t, &o) == OCODEC_OK);
  return o;
}

/* Every scenario task kind to its own wire kind. */
static void ocodec_every_kind(void) {
  static const struct {
    scn_task_kind scn;
    int32_t wire;
  } kinds[] = {{SCN_TASK_GOTO, swarm_TASK_GOTO},       {SCN_TASK_EHS, swarm_TASK_EHS},
               {SCN_TASK_MAGNET, swarm_TASK_MAGNET},   {SCN_TASK_CAPTURE, swarm_TASK_CAPTURE},
               {SCN_TASK_RELEASE, swarm_TASK_RELEASE}, {SCN_TASK_SLOT, swarm_TASK_SLOT},
               {SCN_TASK_DOCK, swarm_TASK_DOCK}};
  for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
    const scn_task t = task(kinds[i].scn);
    const swarm_Task o = encode(&t);
    SD_CHECK(o.kind == kinds[i].wire);
    SD_CHECK(o.t_ns == 2500000000LL);
  }
  scn_task bad = task(SCN_TASK_GOTO);
  bad.kind = (scn_task_kind)7;
  swarm_Task o;
  SD_CHECK(ocodec_task(&bad, &o) == OCODEC_EKIND);
  SD_CHECK(ocodec_task(NULL, &o) == OCODEC_EINVAL);
  SD_CHECK(strcmp(ocodec_strerror(OCODEC_EKIND), "unknown task kind") == 0);
}

static void ocodec_goto(void) {
  scn_task t = task(SCN_TASK_GOTO);
  const double pose[6] = {1, -2, 3, 0.1, -0.2, 0.3};
  memcpy(t.go.pose, pose, sizeof pose);
  t.go.duration_s = 150.0;
  t.go.tolerance_m = 0.05;
  t.go.tolerance_rad = 0.01;
  t.go.profile = SCN_PROFILE_TRAPEZOIDAL;
  swarm_Task o = encode(&t);
  SD_CHECK(o.kind == swarm_TASK_GOTO);
  SD_CHECK(o.profile == swarm_PROFILE_TRAPEZOIDAL);
  SD_CHECK(o.duration_ns == 150000000000LL);
  SD_CHECK(memcmp(o.pose, pose, sizeof pose) == 0);
  SD_CHECK(o.tolerance_m == 0.05 && o.tolerance_rad == 0.01);
  SD_CHECK(o.partner_port == -1 && o.port == 0 && o.partner == 0);
  t.go.profile = SCN_PROFILE_TRIANGULAR;
  o = encode(&t);
  SD_CHECK(o.profile == swarm_PROFILE_TRIANGULAR);
}

/* The joints targeted as JOINT_ bits, the controller as CTRL_, angles in rad. */
static void ocodec_ehs(void) {
  scn_task t = task(SCN_TASK_EHS);
  t.ehs.port = 2;
  t.ehs.j2_deg = 135.0;
  t.ehs.j3_deg = -90.0;
  t.ehs.extend_m = 4.5;
  t.ehs.duration_s = 120.0;
  t.ehs.tolerance_m = 0.02;
  t.ehs.tolerance_deg = 0.5;
  for (int bits = 0; bits < 8; bits++) {
    t.ehs.has_j2 = bits & 1;
    t.ehs.has_j3 = (bits & 2) != 0;
    t.ehs.has_extend = (bits & 4) != 0;
    const swarm_Task o = encode(&t);
    SD_CHECK(((o.joints & swarm_JOINT_J2) != 0) == t.ehs.has_j2);
    SD_CHECK(((o.joints & swarm_JOINT_J3) != 0) == t.ehs.has_j3);
    SD_CHECK(((o.joints & swarm_JOINT_EXTEND) != 0) == t.ehs.has_extend);
    SD_CHECK((o.joints & ~(swarm_JOINT_J2 | swarm_JOINT_J3 | swarm_JOINT_EXTEND)) == 0);
  }
  static const struct {
    scn_ehs_ctrl scn;
    int32_t wire;
  } ctrl[] = {{SCN_EHS_GAIN_SCHEDULED, swarm_CTRL_GAIN_SCHEDULED}, {SCN_EHS_PID, swarm_CTRL_PID},
              {SCN_EHS_MPC, swarm_CTRL_MPC}};
  for (size_t i = 0; i < 3; i++) {
    t.ehs.controller = ctrl[i].scn;
    const swarm_Task o = encode(&t);
    SD_CHECK(o.controller == ctrl[i].wire);
    SD_CHECK(o.kind == swarm_TASK_EHS && o.port == 2);
    SD_CHECK_NEAR(o.j2_rad, 0.75 * M_PI, 1e-15);
    SD_CHECK_NEAR(o.j3_rad, -0.5 * M_PI, 1e-15);
    SD_CHECK_NEAR(o.tolerance_rad, M_PI / 360.0, 1e-18);
    SD_CHECK(o.extend_m == 4.5 && o.tolerance_m == 0.02 && o.duration_ns == 120000000000LL);
  }
}

static void ocodec_magnet_capture_release(void) {
  scn_task t = task(SCN_TASK_MAGNET);
  t.mag.port = 3;
  t.mag.current_A = -1.27;
  swarm_Task o = encode(&t);
  SD_CHECK(o.kind == swarm_TASK_MAGNET && o.port == 3 && o.current_A == -1.27 && o.partner_port == -1);

  t = task(SCN_TASK_CAPTURE);
  t.cap.port = 0;
  t.cap.partner = 2;
  t.cap.partner_port = 2;
  t.cap.current_A = 0.5;
  t.cap.timeout_s = 120.0;
  o = encode(&t);
  SD_CHECK(o.kind == swarm_TASK_CAPTURE && o.port == 0 && o.partner == 2 && o.partner_port == 2);
  SD_CHECK(o.current_A == 0.5 && o.timeout_ns == 120000000000LL);
  t.cap.partner_port = -1; /* any */
  o = encode(&t);
  SD_CHECK(o.partner_port == -1);

  t = task(SCN_TASK_RELEASE);
  t.rel.port = 1;
  t.rel.timeout_s = 30.0;
  o = encode(&t);
  SD_CHECK(o.kind == swarm_TASK_RELEASE && o.port == 1 && o.timeout_ns == 30000000000LL && o.partner_port == -1);
}

/* root and keep as SLOT_ bits; the undock time in ns, -1 for never. */
static void ocodec_slot(void) {
  scn_task t = task(SCN_TASK_SLOT);
  const double pose[6] = {10, 0, 0, 0, 0, M_PI / 3};
  memcpy(t.slot.pose, pose, sizeof pose);
  t.slot.transit_s = 600.0;
  t.slot.approach_m = 3.0;
  t.slot.approach_dir[0] = 1.0;
  t.slot.undock_t_s = -1.0;
  for (int bits = 0; bits < 4; bits++) {
    t.slot.root = bits & 1;
    t.slot.keep = (bits & 2) != 0;
    const swarm_Task o = encode(&t);
    SD_CHECK(((o.flags & swarm_SLOT_ROOT) != 0) == t.slot.root);
    SD_CHECK(((o.flags & swarm_SLOT_KEEP) != 0) == t.slot.keep);
    SD_CHECK((o.flags & ~(swarm_SLOT_ROOT | swarm_SLOT_KEEP)) == 0);
    SD_CHECK(o.undock_ns == -1);
    SD_CHECK(o.duration_ns == 600000000000LL && o.tolerance_m == 3.0 && o.approach_dir[0] == 1.0);
    SD_CHECK(memcmp(o.pose, pose, sizeof pose) == 0);
  }
  t.slot.undock_t_s = 1800.25;
  const swarm_Task o = encode(&t);
  SD_CHECK(o.undock_ns == 1800250000000LL);
}

/* The dock's place in the docking tree as EDGE_. */
static void ocodec_dock(void) {
  static const struct {
    scn_dock_type scn;
    int32_t wire;
  } types[] = {{SCN_DOCK_TREE_CHILD, swarm_EDGE_TO_PARENT},
               {SCN_DOCK_TREE_PARENT, swarm_EDGE_TO_CHILD},
               {SCN_DOCK_CLOSING, swarm_EDGE_CYCLE}};
  scn_task t = task(SCN_TASK_DOCK);
  t.dock.port = 1;
  t.dock.partner = 4;
  t.dock.partner_port = 3;
  t.dock.j2_deg = -30.0;
  t.dock.extend_m = 3.2;
  t.dock.deploy_s = 120.0;
  t.dock.timeout_s = 90.0;
  t.dock.current_A = 0.25;
  for (size_t i = 0; i < 3; i++) {
    t.dock.type = types[i].scn;
    const swarm_Task o = encode(&t);
    SD_CHECK(o.kind == swarm_TASK_DOCK && o.edge_type == types[i].wire);
    SD_CHECK(o.port == 1 && o.partner == 4 && o.partner_port == 3);
    SD_CHECK_NEAR(o.j2_rad, -M_PI / 6.0, 1e-15);
    SD_CHECK(o.extend_m == 3.2 && o.current_A == 0.25);
    SD_CHECK(o.duration_ns == 120000000000LL && o.timeout_ns == 90000000000LL);
  }
  t.dock.type = (scn_dock_type)3;
  swarm_Task o;
  SD_CHECK(ocodec_task(&t, &o) == OCODEC_EEDGE);
}

/* A scenario's text with every task kind, parsed as every process parses
 * it, into one agent's Plan: its tasks only, in order, as the wire says. */
static void ocodec_plan_from_yaml(void) {
  static const char yaml[] =
      "name: every-kind\nseed: 1\nduration_s: 100\n"
      "agents:\n"
      "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}\n"
      "  - {id: 2, pose: [10, 0, 0, 0, 0, 0], ehs_ports: 4}\n"
      "tasks:\n"
      "  - {t: 0, agent: 1, goto: {pose: [1, 0, 0, 0, 0, 0], duration_s: 20, profile: triangular}}\n"
      "  - {t: 0, agent: 2, goto: {pose: [11, 0, 0, 0, 0, 0], duration_s: 20}}\n"
      "  - {t: 1, agent: 1, ehs: {port: 1, j2_deg: 90, extend_m: 3.0, duration_s: 30, controller: mpc}}\n"
      "  - {t: 2, agent: 1, magnet: {port: 1, current_A: 0.5}}\n"
      "  - {t: 3, agent: 1, capture: {port: 1, partner: 2, partner_port: 2, timeout_s: 60}}\n"
      "  - {t: 4, agent: 1, release: {port: 1, timeout_s: 30}}\n"
      "  - {t: 5, agent: 1, slot: {pose: [0, 0, 0, 0, 0, 0], transit_s: 50, approach_m: 3, "
      "approach_dir: [1, 0, 0], root: true, keep: true, undock_t: 90}}\n"
      "  - {t: 6, agent: 1, dock: {port: 0, partner: 2, partner_port: 2, type: closing, j2_deg: 0, "
      "extend_m: 4, deploy_s: 60, timeout_s: 30}}\n";
  scn_scenario s;
  char err[SCN_ERR_LEN];
  const scn_err pr = scn_parse(&s, yaml, strlen(yaml), "every-kind", err);
  if (pr != SCN_OK) fprintf(stderr, "%s\n", err);
  SD_CHECK(pr == SCN_OK);
  if (pr != SCN_OK) return;
  swarm_Task buf[8];
  swarm_Plan p;
  SD_CHECK(ocodec_plan(&s, 1, buf, 8, &p) == OCODEC_OK);
  SD_CHECK(p.agent == 1 && p.version == swarm_SCHEMA_VERSION && p.tick == -1);
  SD_CHECK(p.tasks._length == 7 && p.tasks._buffer == buf && !p.tasks._release);
  if (p.tasks._length == 7) {
    const swarm_Task *k = buf;
    SD_CHECK(k[0].kind == swarm_TASK_GOTO && k[0].profile == swarm_PROFILE_TRIANGULAR);
    SD_CHECK(k[1].kind == swarm_TASK_EHS && k[1].controller == swarm_CTRL_MPC && k[1].port == 1);
    SD_CHECK(k[1].joints == (swarm_JOINT_J2 | swarm_JOINT_EXTEND));
    SD_CHECK_NEAR(k[1].j2_rad, M_PI / 2, 1e-15);
    SD_CHECK(k[2].kind == swarm_TASK_MAGNET && k[2].current_A == 0.5);
    SD_CHECK(k[3].kind == swarm_TASK_CAPTURE && k[3].partner == 2 && k[3].partner_port == 2);
    SD_CHECK(k[4].kind == swarm_TASK_RELEASE && k[4].timeout_ns == 30000000000LL);
    SD_CHECK(k[5].kind == swarm_TASK_SLOT && k[5].flags == (swarm_SLOT_ROOT | swarm_SLOT_KEEP));
    SD_CHECK(k[5].undock_ns == 90000000000LL);
    SD_CHECK(k[6].kind == swarm_TASK_DOCK && k[6].edge_type == swarm_EDGE_CYCLE);
    for (int i = 0; i < 7; i++) SD_CHECK(k[i].t_ns == (int64_t)i * 1000000000LL);
  }
  SD_CHECK(ocodec_plan(&s, 2, buf, 8, &p) == OCODEC_OK);
  SD_CHECK(p.agent == 2 && p.tasks._length == 1 && buf[0].kind == swarm_TASK_GOTO &&
           buf[0].profile == swarm_PROFILE_TRAPEZOIDAL);
  SD_CHECK(ocodec_plan(&s, 3, buf, 8, &p) == OCODEC_OK && p.tasks._length == 0);
  SD_CHECK(ocodec_plan(&s, 1, buf, 6, &p) == OCODEC_ESPACE);
  scn_free(&s);
}

/* The names the progress display shows, one per shown mode, none for
 * MODE_NONE. */
static void ocodec_mode_names(void) {
  static const char *const want[OCODEC_N_SHOWN_MODES] = {"transit", "approach", "station", "extend", "capture",
                                                        "hold",    "keep",     "undock",  "failed"};
  for (int i = 0; i < OCODEC_N_SHOWN_MODES; i++) {
    const char *n = ocodec_mode_name(ocodec_shown_modes[i]);
    SD_CHECK(n != NULL && strcmp(n, want[i]) == 0);
  }
  SD_CHECK(ocodec_shown_modes[0] == swarm_MODE_TRANSIT && ocodec_shown_modes[7] == swarm_MODE_RELEASE);
  SD_CHECK(ocodec_mode_name(swarm_MODE_NONE) == NULL);
  SD_CHECK(ocodec_mode_name(swarm_MODE_IDLE) != NULL);
}

/* ---- the summary's nav block (report.h) -------------------------------- */

/* A Truth at (tick, 0, 0) m with the identity attitude. */
static void add_truth_at(recorder *r, int64_t tick, int32_t agent) {
  swarm_Truth t;
  memset(&t, 0, sizeof t);
  t.tick = tick;
  t.t_ns = tick * 100000000LL;
  t.agent = agent;
  t.live = 1;
  t.r_LVLH[0] = (double)tick;
  t.q_LVLH_B[0] = 1.0;
  SD_CHECK(rec_add_truth(r, &t) == 0);
}

/* The AgentStatus of (tick, agent) in `tier`: the estimate off the truth of
 * add_truth_at by e [m], its position variances P [m^2], its attitude
 * turned by theta [rad] about z from the true one. */
static void add_nav(recorder *r, int64_t tick, int32_t agent, int32_t tier, const double e[3],
                    const double P[3], double theta) {
  swarm_AgentStatus m;
  memset(&m, 0, sizeof m);
  m.tick = tick;
  m.t_ns = tick * 100000000LL;
  m.agent = agent;
  m.mode = swarm_MODE_APPROACH;
  m.nav_tier = tier;
  m.r_nav_LVLH[0] = (double)tick + e[0];
  m.r_nav_LVLH[1] = e[1];
  m.r_nav_LVLH[2] = e[2];
  for (int k = 0; k < 3; k++) m.P_nav_diag[k] = P[k];
  m.q_est_LVLH_B[0] = cos(theta / 2);
  m.q_est_LVLH_B[3] = sin(theta / 2);
  m.nav_range_m = -1.0;
  m.nav_valid = true;
  SD_CHECK(rec_add_status(r, &m) == 0);
}

/* A status without a valid estimate (nav_valid 0) and a hello (tick -1)
 * are not recorded. */
static void nav_invalid_skipped(void) {
  static recorder r;
  memset(&r, 0, sizeof r);
  swarm_AgentStatus m;
  memset(&m, 0, sizeof m);
  m.agent = 1;
  m.tick = 5;
  m.nav_tier = swarm_NAV_GNSS;
  SD_CHECK(rec_add_status(&r, &m) == 0 && r.n_nav == 0);
  m.nav_valid = true;
  m.tick = -1;
  SD_CHECK(rec_add_status(&r, &m) == 0 && r.n_nav == 0);
  m.tick = 5;
  SD_CHECK(rec_add_status(&r, &m) == 0 && r.n_nav == 1);
  rec_free(&r);
}

/* A scripted run at 10 Hz: agent 1 in gnss for ticks 0..13, vision
 * 14..17, capture 18..20 (tick 20 without a Truth); agent 2 two gnss
 * estimates; agent 3 one vision estimate with zero variances; an estimate
 * of an agent the scenario does not have (7).  Errors and variances per
 * tick (the largest of a tier never its last):
 *   gnss even ticks  e (0, 0, 1.2), |e| 1.2, P (0.32, 0.32, 0.36): NEES 4, trace/3 = 1/3, theta 0.03;
 *   gnss odd ticks   e (0.3, 0.4, 0), |e| 0.5, P (0.09, 0.16, 0.5): NEES 1 + 1 + 0 = 2, trace/3 = 0.25,
 *                    theta 0.01;
 *   vision           e (0, 0.03, 0), P 1e-4 each: NEES 9, sigma 0.01; theta 0.004 at 14, else 0.002;
 *   capture 18       e (0.004, 0, 0), P 1e-6 each: NEES 16;  19: e (0.01, 0, 0): NEES 100.
 * So agent 1: 20 samples, NEES sorted 2 x7, 4 x7, 9 x4, 16, 100: mean
 * 194/20, 95th percentile (the 19th) 16.  Agent 2: e (0.1, 0, 0) and
 * (0.5, 0, 0), P 0.01 each: NEES 1 and 25, mean 13, 95th percentile (the
 * 2nd) 25. */
static void nav_script(recorder *r, scn_scenario *s) {
  scenario(s, 3, 0);
  s->control_hz = 10;
  s->navigation = SCN_NAV_ESTIMATED;
  static const double e_even[3] = {0.0, 0.0, 1.2}, P_even[3] = {0.32, 0.32, 0.36};
  static const double e_odd[3] = {0.3, 0.4, 0.0}, P_odd[3] = {0.09, 0.16, 0.5};
  static const double e_vis[3] = {0.0, 0.03, 0.0}, P_vis[3] = {1e-4, 1e-4, 1e-4};
  static const double e_c0[3] = {0.004, 0.0, 0.0}, e_c1[3] = {0.01, 0.0, 0.0}, P_cap[3] = {1e-6, 1e-6, 1e-6};
  static const double e_2a[3] = {0.1, 0.0, 0.0}, e_2b[3] = {0.5, 0.0, 0.0}, P_2[3] = {0.01, 0.01, 0.01};
  static const double zero[3] = {0.0, 0.0, 0.0};
  /* added out of order: the recorder sorts */
  for (int64_t k = 20; k >= 0; k--) {
    if (k < 20) add_truth_at(r, k, 1);
    add_truth_at(r, k, 2);
    add_truth_at(r, k, 3);
    if (k < 14) add_nav(r, k, 1, swarm_NAV_GNSS, k % 2 ? e_odd : e_even, k % 2 ? P_odd : P_even,
                        k % 2 ? 0.01 : 0.03);
    else if (k < 18) add_nav(r, k, 1, swarm_NAV_VISION, e_vis, P_vis, k == 14 ? 0.004 : 0.002);
    else add_nav(r, k, 1, swarm_NAV_CAPTURE, k == 18 ? e_c0 : e_c1, P_cap, 0.0);
  }
  add_nav(r, 7, 2, swarm_NAV_GNSS, e_2b, P_2, 0.0);
  add_nav(r, 6, 2, swarm_NAV_GNSS, e_2a, P_2, 0.0);
  add_nav(r, 5, 3, swarm_NAV_VISION, e_vis, zero, 0.0);
  add_nav(r, 5, 7, swarm_NAV_GNSS, e_odd, P_odd, 0.0);
  rec_sort(r);
}

static void nav_stats_per_tier(void) {
  recorder r = {0};
  scn_scenario s;
  nav_script(&r, &s);
  report_nav nav[3];
  SD_CHECK(report_nav_of(&s, &r, nav) == 0);
  const report_nav *a = &nav[0];
  SD_CHECK(a->samples == 20 && a->nees_n == 20);
  SD_CHECK_NEAR(a->nees_pos_mean, 194.0 / 20.0, 1e-9); /* e from r = tick + e: ~1e-15 m off */
  SD_CHECK_NEAR(a->nees_pos_p95, 16.0, 1e-9);
  const report_nav_tier *g = &a->tier[swarm_NAV_GNSS], *v = &a->tier[swarm_NAV_VISION],
                        *c = &a->tier[swarm_NAV_CAPTURE];
  SD_CHECK(g->ticks == 14 && g->n == 14);
  SD_CHECK_NEAR(g->pos_rms_m, sqrt((0.25 + 1.44) / 2), 1e-12);
  SD_CHECK_NEAR(g->pos_max_m, 1.2, 1e-12);
  SD_CHECK_NEAR(g->att_rms_rad, sqrt((0.01 * 0.01 + 0.03 * 0.03) / 2), 1e-12);
  SD_CHECK_NEAR(g->att_max_rad, 0.03, 1e-12);
  SD_CHECK_NEAR(g->sigma_pos_rms_m, sqrt((0.25 + 1.0 / 3.0) / 2), 1e-12);
  SD_CHECK(v->ticks == 4 && v->n == 4);
  SD_CHECK_NEAR(v->pos_rms_m, 0.03, 1e-12);
  SD_CHECK_NEAR(v->pos_max_m, 0.03, 1e-12);
  SD_CHECK_NEAR(v->att_rms_rad, sqrt((0.004 * 0.004 + 3 * 0.002 * 0.002) / 4), 1e-12);
  SD_CHECK_NEAR(v->att_max_rad, 0.004, 1e-12);
  SD_CHECK_NEAR(v->sigma_pos_rms_m, 0.01, 1e-12);
  SD_CHECK(c->ticks == 3 && c->n == 2); /* tick 20 has no Truth: time, not statistics */
  SD_CHECK_NEAR(c->pos_rms_m, sqrt((1.6e-5 + 1e-4) / 2), 1e-12);
  SD_CHECK_NEAR(c->pos_max_m, 0.01, 1e-12);
  SD_CHECK_NEAR(c->att_max_rad, 0.0, 1e-12);
  SD_CHECK_NEAR(c->sigma_pos_rms_m, 1e-3, 1e-12);
  SD_CHECK(a->tier[swarm_NAV_TRUTH].ticks == 0 && isnan(a->tier[swarm_NAV_TRUTH].pos_rms_m));
  /* agent 2: its own NEES samples, not agent 1's */
  SD_CHECK(nav[1].samples == 2 && nav[1].nees_n == 2);
  SD_CHECK_NEAR(nav[1].nees_pos_mean, 13.0, 1e-9);
  SD_CHECK_NEAR(nav[1].nees_pos_p95, 25.0, 1e-9);
  SD_CHECK_NEAR(nav[1].tier[swarm_NAV_GNSS].pos_max_m, 0.5, 1e-12);
  /* agent 3: compared, but no NEES without variances; agent 7 counted nowhere */
  SD_CHECK(nav[2].samples == 1 && nav[2].nees_n == 0);
  SD_CHECK(isnan(nav[2].nees_pos_mean) && isnan(nav[2].nees_pos_p95));
  SD_CHECK(nav[2].tier[swarm_NAV_VISION].ticks == 1 && nav[2].tier[swarm_NAV_GNSS].ticks == 0);
  SD_CHECK_NEAR(nav[2].tier[swarm_NAV_VISION].pos_rms_m, 0.03, 1e-12);
  rec_free(&r);
}

static void json_checker_checks(void) { /* the checker itself */
  SD_CHECK(json_valid("{\"a\": [1, -2.5e-3, null, true, \"x\\\"y\"], \"b\": {}}"));
  SD_CHECK(!json_valid("{\"a\": nan}"));
  SD_CHECK(!json_valid("{\"a\": inf}"));
  SD_CHECK(!json_valid("{\"a\": 1,}"));
  SD_CHECK(!json_valid("{\"a\": 1} x"));
  SD_CHECK(!json_valid("[1 2]"));
}

/* The number after `key` in text, searched from `from`; NAN when absent. */
static double json_num_after(const char *from, const char *key) {
  const char *p = from ? strstr(from, key) : NULL;
  return p ? strtod(p + strlen(key), NULL) : NAN;
}

static void nav_summary_estimated(void) {
  recorder r = {0};
  scn_scenario s;
  nav_script(&r, &s);
  char *text = summary_text(&s, &r, "duration reached");
  SD_CHECK(text != NULL);
  if (!text) return;
  SD_CHECK(json_valid(text));
  const char *a1 = strstr(text, "\"nav\": {\"mode\": \"estimated\", \"samples\": 20, ");
  SD_CHECK(a1 != NULL);
  SD_CHECK_NEAR(json_num_after(a1, "\"nees_pos_mean\": "), 194.0 / 20.0, 1e-9);
  SD_CHECK_NEAR(json_num_after(a1, "\"nees_pos_p95\": "), 16.0, 1e-9);
  /* the tiers visited, in code order, with their time [s] = ticks / control_hz */
  const char *g = a1 ? strstr(a1, "\"gnss\": {") : NULL, *v = g ? strstr(g, "\"vision\": {") : NULL,
             *c = v ? strstr(v, "\"capture\": {") : NULL;
  SD_CHECK(g && v && c);
  SD_CHECK_NEAR(json_num_after(g, "\"time_s\": "), 1.4, 1e-12);
  SD_CHECK_NEAR(json_num_after(g, "\"pos_rms_m\": "), sqrt((0.25 + 1.44) / 2), 1e-12);
  SD_CHECK_NEAR(json_num_after(g, "\"att_max_rad\": "), 0.03, 1e-12);
  SD_CHECK_NEAR(json_num_after(v, "\"time_s\": "), 0.4, 1e-12);
  SD_CHECK_NEAR(json_num_after(c, "\"time_s\": "), 0.3, 1e-12);
  SD_CHECK_NEAR(json_num_after(c, "\"sigma_pos_rms_m\": "), 1e-3, 1e-12);
  /* agent 3: no NEES (null), its one tier only */
  const char *a3 = strstr(text, "\"nav\": {\"mode\": \"estimated\", \"samples\": 1, \"nees_pos_mean\": null, "
                                "\"nees_pos_p95\": null, \"tiers\": {");
  SD_CHECK(a3 != NULL && a3 > a1);
  SD_CHECK(a3 && strstr(a3, "\"gnss\"") == NULL && strstr(a3, "\"vision\": {\"time_s\": 0.1") != NULL);
  SD_CHECK(strstr(text, "\"truth\":") == NULL);
  free(text);
  rec_free(&r);
}

static void nav_summary_truth(void) {
  recorder r = {0};
  scn_scenario s;
  nav_script(&r, &s);
  s.navigation = SCN_NAV_TRUTH;
  char *text = summary_text(&s, &r, "duration reached");
  SD_CHECK(text != NULL);
  if (!text) return;
  SD_CHECK(json_valid(text));
  int blocks = 0;
  for (const char *p = text; (p = strstr(p, "\"nav\": {\"mode\": \"truth\"}}")) != NULL; p++) blocks++;
  SD_CHECK(blocks == 3);
  SD_CHECK(strstr(text, "tiers") == NULL && strstr(text, "nees") == NULL);
  free(text);
  rec_free(&r);
}

/* The plot data of nav.png (report_plots; gnuplot's outcome aside) in a
 * fresh run directory: plots/nav.dat into *nav, plots/nav_tiers.dat into
 * *tiers, each NULL when not written. */
static void plot_texts(const scn_scenario *s, const recorder *r, char **nav, char **tiers) {
  char dir[] = "/tmp/sd_test_orch_XXXXXX";
  *nav = *tiers = NULL;
  if (!mkdtemp(dir)) return;
  char path[sizeof dir + 64];
  snprintf(path, sizeof path, "%s/plots", dir);
  FILE *log = tmpfile();
  if (mkdir(path, 0700) == 0 && log) {
    report_plots(dir, s, r, log);
    for (int k = 0; k < 2; k++) {
      snprintf(path, sizeof path, "%s/plots/%s", dir, k ? "nav_tiers.dat" : "nav.dat");
      FILE *f = fopen(path, "r");
      char **text = k ? tiers : nav;
      if (!f) continue;
      *text = calloc(1, 1 << 20);
      if (*text) fread(*text, 1, (1 << 20) - 1, f);
      fclose(f);
    }
  }
  if (log) fclose(log);
  /* the run directory: what report_plots may write */
  static const char *const files[] = {"nav.dat", "nav_tiers.dat", "forces.dat", "torques.dat",
                                      "attitude.dat", "trajectory.dat", "plots.gp", "nav.png",
                                      "forces.png", "torques.png", "attitude.png", "trajectory.png"};
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
    snprintf(path, sizeof path, "%s/plots/%s", dir, files[i]);
    remove(path);
  }
  snprintf(path, sizeof path, "%s/plots", dir);
  rmdir(path);
  rmdir(dir);
}

/* The tier runs of the scripted run: from, to [s], tier code, per agent. */
static void nav_plot_tiers(void) {
  recorder r = {0};
  scn_scenario s;
  nav_script(&r, &s);
  char *nav, *t;
  plot_texts(&s, &r, &nav, &t);
  SD_CHECK(t && strstr(t, "# agent 1\n0 1.4 1\n1.4 1.8 2\n1.8 2 3\n\n\n# agent 2\n0.6 0.7 1\n\n\n"
                          "# agent 3\n0.5 0.5 2\n") != NULL);
  /* nav.dat: agent 1's first estimate (tick 0: |e| 1.2 m, 0.03 rad, gnss), every row kept */
  SD_CHECK(nav && strstr(nav, "# agent 1\n0 1.2 0.03 1\n0.1 0.5 0.01 1\n") != NULL);
  free(nav);
  free(t);
  s.navigation = SCN_NAV_TRUTH; /* nothing to show: no nav files */
  plot_texts(&s, &r, &nav, &t);
  SD_CHECK(nav == NULL && t == NULL);
  free(nav);
  free(t);
  rec_free(&r);
}

/* A tier switching every tick for 4101 ticks: cut to at most 2000 runs
 * (buckets of 3 ticks in the tier most of them were in), contiguous from
 * the first tick to the last. */
static void nav_plot_tiers_chatter(void) {
  recorder r = {0};
  scn_scenario s;
  scenario(&s, 1, 0);
  s.control_hz = 10;
  s.navigation = SCN_NAV_ESTIMATED;
  static const double e[3] = {0.1, 0.0, 0.0}, P[3] = {0.01, 0.01, 0.01};
  for (int64_t k = 0; k <= 4100; k++) {
    add_truth_at(&r, k, 1);
    add_nav(&r, k, 1, k % 2 ? swarm_NAV_VISION : swarm_NAV_GNSS, e, P, 0.0);
  }
  rec_sort(&r);
  char *nav, *t;
  plot_texts(&s, &r, &nav, &t);
  free(nav);
  SD_CHECK(t != NULL);
  size_t rows = 0, cont = 1;
  double from, to, prev_to = 0.0, first = NAN;
  int tier, prev = -2, alt = 1;
  for (const char *p = t ? strstr(t, "# agent 1\n") : NULL; p && (p = strchr(p, '\n')) && p[1];) {
    p++;
    if (sscanf(p, "%lf %lf %d", &from, &to, &tier) != 3) break;
    if (rows == 0) first = from;
    else cont &= fabs(from - prev_to) < 1e-9, alt &= tier != prev;
    prev_to = to, prev = tier, rows++;
  }
  SD_CHECK(rows > 1 && rows <= 2000);
  SD_CHECK(cont && alt); /* contiguous; neighbouring runs differ */
  SD_CHECK_NEAR(first, 0.0, 1e-12);
  SD_CHECK_NEAR(prev_to, 410.0, 1e-9);
  free(t);
  rec_free(&r);
}

SD_TEST_MAIN(SD_CASE(verdict_success), SD_CASE(verdict_timeout), SD_CASE(verdict_task_failed),
             SD_CASE(verdict_agent_lost), SD_CASE(verdict_collision), SD_CASE(verdict_interrupted),
             SD_CASE(verdict_run_failed), SD_CASE(verdict_no_spawn), SD_CASE(verdict_formation),
             SD_CASE(progress_modes_from_mode_to), SD_CASE(progress_no_formation), SD_CASE(progress_lines),
             SD_CASE(progress_tty), SD_CASE(progress_events), SD_CASE(ocodec_every_kind), SD_CASE(ocodec_goto),
             SD_CASE(ocodec_ehs), SD_CASE(ocodec_magnet_capture_release), SD_CASE(ocodec_slot), SD_CASE(ocodec_dock),
             SD_CASE(ocodec_plan_from_yaml), SD_CASE(ocodec_mode_names),
             SD_CASE(nav_stats_per_tier), SD_CASE(nav_invalid_skipped), SD_CASE(json_checker_checks), SD_CASE(nav_summary_estimated),
             SD_CASE(nav_summary_truth), SD_CASE(nav_plot_tiers), SD_CASE(nav_plot_tiers_chatter))
