/* The fault schedule at tick level (world/wfault.h) on hand-built
 * schedules: start and end ticks and their events, the drop draws
 * (deterministic, at their rate), delays, the digest's part. */
#include <math.h>
#include <string.h>

#include "sd_test.h"
#include "wfault.h"

static wev ev[64];
static int n_ev;
static void collect(void *ctx, const wev *e) {
  (void)ctx;
  if (n_ev < 64) ev[n_ev++] = *e;
}
static const wev_sink sink = {collect, NULL};

static scn_agent agents[2];
static scn_fault faults[4];

/* Two agents (10, 20) at 10 Hz, seed 7, the first n of faults[]. */
static scn_scenario scenario(size_t n) {
  scn_scenario s;
  scn_defaults(&s);
  s.seed = 7;
  s.control_hz = 10;
  s.duration_s = 10000.0;
  memset(agents, 0, sizeof agents);
  agents[0].id = 10;
  agents[1].id = 20;
  s.agents = agents;
  s.n_agents = 2;
  s.faults = faults;
  s.n_faults = n;
  return s;
}

static scn_fault fault(scn_fault_kind kind, int32_t agent, double t_s, double duration_s) {
  scn_fault f;
  memset(&f, 0, sizeof f);
  f.kind = kind;
  f.agent = agent;
  f.t_s = t_s;
  f.duration_s = duration_s;
  f.restart_after_s = -1;
  f.port = -1;
  f.axis = -1;
  return f;
}

static int has_prefix(const char *s, const char *p) { return strncmp(s, p, strlen(p)) == 0; }

/* A hang of agent 20 over [1.0 s, 3.0 s), a kill of agent 10 at 3.0 s with
 * restart after 0.5 s: events and changes at their ticks, ends before
 * starts, the process queries. */
static void wfault_ticks_and_events(void) {
  faults[0] = fault(SCN_FAULT_HANG, 20, 1.0, 2.0);
  faults[1] = fault(SCN_FAULT_KILL, 10, 3.0, -1);
  faults[1].restart_after_s = 0.5;
  snprintf(faults[1].name, sizeof faults[1].name, "kill \"ten\"");
  scn_scenario s = scenario(2);
  wfault w;
  SD_CHECK(wfault_init(&w, &s) == 0);
  n_ev = 0;
  for (int64_t k = 0; k < 10; k++) {
    wfault_step(&w, &s, k, &sink);
    SD_CHECK(w.n_changes == 0);
  }
  SD_CHECK(n_ev == 0);
  wfault_step(&w, &s, 10, &sink);
  SD_CHECK(w.n_changes == 1 && w.changes[0].fault == 0 && w.changes[0].agent == 1 && w.changes[0].on == 1);
  SD_CHECK(n_ev == 1 && ev[0].kind == WEV_FAULT_INJECTED && ev[0].agent == 20 && ev[0].port == -1);
  SD_CHECK(has_prefix(ev[0].detail, "fault=0 kind=hang"));
  SD_CHECK(strstr(ev[0].detail, "duration_s=2") != NULL);
  SD_CHECK(wfault_active(&w, 0, 10) && wfault_active(&w, 0, 29) && !wfault_active(&w, 0, 30));
  for (int64_t k = 11; k < 30; k++) wfault_step(&w, &s, k, &sink);
  n_ev = 0;
  wfault_step(&w, &s, 30, &sink); /* the hang ends, the kill starts */
  SD_CHECK(w.n_changes == 2);
  SD_CHECK(w.changes[0].fault == 0 && w.changes[0].on == 0);
  SD_CHECK(w.changes[1].fault == 1 && w.changes[1].agent == 0 && w.changes[1].on == 1);
  SD_CHECK(n_ev == 2 && ev[0].kind == WEV_FAULT_CLEARED && ev[1].kind == WEV_FAULT_INJECTED);
  SD_CHECK(has_prefix(ev[1].detail, "fault=1 kind=kill restart_after_s=0.5"));
  SD_CHECK(strstr(ev[1].detail, "name=\"kill \\\"ten\\\"\"") != NULL);
  int64_t back;
  int restart;
  SD_CHECK(wfault_process(&w, 1, &back, &restart) == 1 && back == 35 && restart == 1);
  SD_CHECK(wfault_process(&w, 0, &back, &restart) == 1 && back == 30 && restart == 0);
  SD_CHECK(wfault_first_process(&w) == 0);
  wfault_fini(&w);

  /* a kill without restart: out for good */
  faults[0] = fault(SCN_FAULT_KILL, 20, 0.0, -1);
  s = scenario(1);
  SD_CHECK(wfault_init(&w, &s) == 0);
  SD_CHECK(wfault_process(&w, 0, &back, &restart) == 1 && back == -1 && restart == 1);
  n_ev = 0;
  wfault_step(&w, &s, 0, &sink);
  SD_CHECK(w.n_changes == 1 && n_ev == 1 && has_prefix(ev[0].detail, "fault=0 kind=kill") &&
           strstr(ev[0].detail, "restart_after_s") == NULL);
  for (int64_t k = 1; k < 1000; k++) {
    wfault_step(&w, &s, k, &sink);
    SD_CHECK(w.n_changes == 0);
  }
  SD_CHECK(wfault_active(&w, 0, 999));
  wfault_fini(&w);

  /* an agent the scenario lacks */
  faults[0] = fault(SCN_FAULT_HANG, 30, 1.0, 1.0);
  s = scenario(1);
  SD_CHECK(wfault_init(&w, &s) == WFAULT_EAGENT);
}

/* Drops: decided only while active, at the rate (binomial bound), the
 * same sequence twice, another for another fault index or agent, the
 * history for earlier ticks. */
static void wfault_drop_draws(void) {
  enum { N = 20000 };
  const double rate = 0.3;
  faults[0] = fault(SCN_FAULT_DELAY, 10, 0.0, 1.0); /* index 0: shifts the drop to index 1 */
  faults[0].topic = SCN_TOPIC_SENSORS;
  faults[0].ticks = 3;
  faults[1] = fault(SCN_FAULT_DROP, 10, 1.0, (double)N / 10.0);
  faults[1].topic = SCN_TOPIC_COMMAND;
  faults[1].rate = rate;
  faults[2] = fault(SCN_FAULT_DROP, 20, 1.0, (double)N / 10.0); /* the same on agent 20 */
  faults[2].topic = SCN_TOPIC_COMMAND;
  faults[2].rate = rate;
  scn_scenario s = scenario(3);
  wfault a, b;
  SD_CHECK(wfault_init(&a, &s) == 0 && wfault_init(&b, &s) == 0);
  static unsigned char seq[N + 20];
  int dropped = 0, differ = 0, other_topic = 0, hist_ok = 1;
  for (int64_t k = 0; k < N + 20; k++) {
    wfault_step(&a, &s, k, NULL);
    wfault_step(&b, &s, k, NULL);
    const int d = wfault_dropped(&a, 0, SCN_TOPIC_COMMAND);
    seq[k] = (unsigned char)d;
    SD_CHECK(d == wfault_dropped(&b, 0, SCN_TOPIC_COMMAND));
    if (k < 10 || k >= N + 10) SD_CHECK(d == 0);
    dropped += d;
    differ += d != wfault_dropped(&a, 1, SCN_TOPIC_COMMAND);
    other_topic += wfault_dropped(&a, 0, SCN_TOPIC_SENSORS) + wfault_dropped(&a, 0, SCN_TOPIC_STATUS);
    for (int64_t j = k - WFAULT_HISTORY + 1; j <= k; j += 17)
      if (j >= 0 && wfault_dropped_at(&a, 0, SCN_TOPIC_COMMAND, j) != seq[j]) hist_ok = 0;
  }
  SD_CHECK(hist_ok);
  SD_CHECK(wfault_dropped_at(&a, 0, SCN_TOPIC_COMMAND, a.tick - WFAULT_HISTORY) == 0);
  SD_CHECK(wfault_dropped_at(&a, 0, SCN_TOPIC_COMMAND, a.tick + 1) == 0);
  const double mean = N * rate, sd = sqrt(N * rate * (1.0 - rate));
  SD_CHECK(fabs((double)dropped - mean) < 5.0 * sd);
  /* two independent streams at 0.3 differ on 2 p (1 - p) = 42 % of ticks */
  SD_CHECK(fabs((double)differ - 0.42 * N) < 5.0 * sqrt(N * 0.42 * 0.58));
  SD_CHECK(other_topic == 0);
  wfault_fini(&a);
  wfault_fini(&b);

  /* rate 1: every active tick */
  faults[0] = fault(SCN_FAULT_DROP, 20, 0.5, 1.0);
  faults[0].topic = SCN_TOPIC_STATUS;
  faults[0].rate = 1.0;
  s = scenario(1);
  SD_CHECK(wfault_init(&a, &s) == 0);
  int n = 0;
  for (int64_t k = 0; k < 40; k++) {
    wfault_step(&a, &s, k, NULL);
    n += wfault_dropped(&a, 1, SCN_TOPIC_STATUS);
    SD_CHECK(wfault_dropped(&a, 1, SCN_TOPIC_STATUS) == (k >= 5 && k < 15));
  }
  SD_CHECK(n == 10);
  wfault_fini(&a);
}

/* Delays: their ticks while active, 0 outside, the longest for a topic. */
static void wfault_delays(void) {
  faults[0] = fault(SCN_FAULT_DELAY, 20, 2.0, 1.5);
  faults[0].topic = SCN_TOPIC_COMMAND;
  faults[0].ticks = 7;
  faults[1] = fault(SCN_FAULT_DELAY, 20, 5.0, -1);
  faults[1].topic = SCN_TOPIC_COMMAND;
  faults[1].ticks = 100;
  scn_scenario s = scenario(2);
  wfault w;
  SD_CHECK(wfault_init(&w, &s) == 0);
  for (int64_t k = 0; k < 80; k++) {
    wfault_step(&w, &s, k, NULL);
    const int want = k >= 20 && k < 35 ? 7 : k >= 50 ? 100 : 0;
    SD_CHECK(wfault_delay_ticks(&w, 1, SCN_TOPIC_COMMAND) == want);
    SD_CHECK(wfault_delay_ticks(&w, 1, SCN_TOPIC_SENSORS) == 0);
    SD_CHECK(wfault_delay_ticks(&w, 0, SCN_TOPIC_COMMAND) == 0);
  }
  SD_CHECK(wfault_delay_ticks_at(&w, 1, SCN_TOPIC_COMMAND, 34) == 7);
  SD_CHECK(wfault_delay_ticks_at(&w, 1, SCN_TOPIC_COMMAND, 35) == 0);
  SD_CHECK(wfault_max_delay_ticks(&w, 1, SCN_TOPIC_COMMAND) == 100);
  SD_CHECK(wfault_max_delay_ticks(&w, 1, SCN_TOPIC_STATUS) == 0);
  SD_CHECK(wfault_first_process(&w) == -1);
  wfault_fini(&w);
}

/* The digest: unchanged without an active fault (also with no faults at
 * all), changed by one, and by which one. */
static void wfault_digest_part(void) {
  const uint64_t h0 = 1469598103934665603ULL;
  scn_scenario s = scenario(0);
  wfault w;
  SD_CHECK(wfault_init(&w, &s) == 0);
  wfault_step(&w, &s, 0, NULL);
  SD_CHECK(wfault_digest(&w, h0) == h0);
  wfault_fini(&w);

  faults[0] = fault(SCN_FAULT_HANG, 10, 1.0, 1.0);
  faults[1] = fault(SCN_FAULT_HANG, 20, 1.0, 1.0);
  faults[2] = fault(SCN_FAULT_HANG, 20, 1.5, 0.2);
  s = scenario(3);
  SD_CHECK(wfault_init(&w, &s) == 0);
  uint64_t h[30];
  for (int64_t k = 0; k < 30; k++) {
    wfault_step(&w, &s, k, NULL);
    h[k] = wfault_digest(&w, h0);
  }
  SD_CHECK(h[9] == h0 && h[20] == h0 && h[29] == h0);
  SD_CHECK(h[10] != h0 && h[10] == h[14]);  /* faults 0 and 1 */
  SD_CHECK(h[15] != h[14] && h[15] == h[16]); /* 0, 1 and 2 */
  SD_CHECK(h[17] == h[14]);
  wfault_fini(&w);
}

SD_TEST_MAIN(SD_CASE(wfault_ticks_and_events), SD_CASE(wfault_drop_draws), SD_CASE(wfault_delays),
             SD_CASE(wfault_digest_part))
