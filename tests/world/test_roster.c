/* The world's roster (world/roster.h) on scripted sequences of Command
 * and AgentStatus samples: joining, loss after the tick timeout or of the
 * liveliness, rejoining, and which command the actuators get each tick. */
#include <math.h>
#include <string.h>

#include "roster.h"
#include "sd_test.h"

/* ---- a scripted world ----------------------------------------------------- */

static wev ev[64];
static int n_ev;
static void collect(void *ctx, const wev *e) {
  (void)ctx;
  if (n_ev < 64) ev[n_ev++] = *e;
}
static const wev_sink sink = {collect, NULL};

/* Events collected so far of kind k, of agent a (0: any). */
static int count(wev_kind k, int32_t a) {
  int c = 0;
  for (int i = 0; i < n_ev; i++) c += ev[i].kind == k && (a == 0 || ev[i].agent == a);
  return c;
}
static const wev *last(void) { return n_ev > 0 ? &ev[n_ev - 1] : NULL; }

static roster_agent_params agents[3];
static roster_params params(size_t n, int link_on, int realtime) {
  roster_params p;
  memset(&p, 0, sizeof p);
  for (size_t i = 0; i < n; i++) {
    agents[i].id = (int32_t)(10 * (i + 1)); /* 10, 20, 30 */
    agents[i].n_tasks = i + 1;
    agents[i].ap = (act_params){30.0, 0.1, 0.2, 0.5, 65.0};
  }
  p.n = n;
  p.agent = agents;
  ehs_act_default_params(&p.ehs_ap, 20.0, 0.2, 0.005);
  p.coil_i_max_A = 1.6;
  p.link_on = link_on;
  p.realtime = realtime;
  p.tick_timeout_s = 1.0;
  p.success_all_tasks = 1;
  return p;
}

/* A command of agent id for tick from writer, received at now_s; force_x
 * its thrust along x, coil its coil 0 request. */
static void command(roster *s, const roster_params *p, int32_t id, int64_t tick, uint64_t writer,
                    double now_s, double force_x, double coil) {
  roster_sample in;
  memset(&in, 0, sizeof in);
  in.agent = id;
  in.valid = 1;
  in.alive = 1;
  in.tick = tick;
  in.writer = writer;
  in.now_s = now_s;
  in.cmd.act.force_B[0] = force_x;
  for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) in.cmd.ehs[k].braked = k != 1;
  in.cmd.ehs[1].f_y_N = 1.0; /* port 1 driven */
  in.cmd.coil_A[0] = coil;
  in.tasks_done = 0;
  roster_command(s, p, &in, &sink);
}

/* Two agents joined with their hellos (writers 1 and 2). */
static void joined_pair(roster *s, roster_params *p, int link_on, int realtime) {
  *p = params(2, link_on, realtime);
  SD_CHECK(roster_init(s, p) == 0);
  command(s, p, 10, -1, 1, 0.0, 0, 0);
  command(s, p, 20, -1, 2, 0.0, 0, 0);
  if (link_on) {
    SD_CHECK(roster_status(s, 10, 1, -1) == 0);
    SD_CHECK(roster_status(s, 20, 1, -1) == 1);
  }
  SD_CHECK(roster_join(s, p) == 1);
  roster_start(s, 0.0);
  n_ev = 0;
}

static int is_safe(const roster_cmd *c) {
  int safe = 1;
  for (int k = 0; k < 3; k++) safe &= c->act.force_B[k] == 0.0 && c->act.torque_B[k] == 0.0;
  for (int k = 0; k < VEH_MAX_EHS_PORTS; k++)
    safe &= c->ehs[k].braked == 1 && c->ehs[k].f_y_N == 0.0 && c->coil_A[k] == 0.0;
  return safe;
}

/* ---- joining ---------------------------------------------------------------- */

/* Every agent joins with its hello (tick -1), none before; each gets one
 * agent_joined "tick 0". */
static void join_waits_for_every_hello(void) {
  roster s;
  const roster_params p = params(3, 0, 0);
  SD_CHECK(roster_init(&s, &p) == 0);
  n_ev = 0;
  SD_CHECK(roster_join(&s, &p) == 0);
  command(&s, &p, 10, -1, 1, 0.0, 0, 0);
  command(&s, &p, 30, -1, 3, 0.0, 0, 0);
  SD_CHECK(roster_join(&s, &p) == 0);
  SD_CHECK(s.agent[0].state == ROSTER_LIVE && s.agent[1].state == ROSTER_WAITING &&
           s.agent[2].state == ROSTER_LIVE);
  command(&s, &p, 20, -1, 2, 0.0, 0, 0);
  SD_CHECK(roster_join(&s, &p) == 1);
  SD_CHECK(n_ev == 0); /* joining itself is silent */
  roster_joined(&s, &sink);
  SD_CHECK(count(WEV_AGENT_JOINED, 0) == 3);
  SD_CHECK(n_ev == 3 && ev[0].agent == 10 && ev[1].agent == 20 && ev[2].agent == 30);
  SD_CHECK(strcmp(ev[0].detail, "tick 0") == 0 && !ev[0].pair);
  roster_fini(&s);
}

/* With the link the hello AgentStatus of every agent is waited for too. */
static void join_with_link_waits_for_statuses(void) {
  roster s;
  const roster_params p = params(2, 1, 0);
  SD_CHECK(roster_init(&s, &p) == 0);
  command(&s, &p, 10, -1, 1, 0.0, 0, 0);
  command(&s, &p, 20, -1, 2, 0.0, 0, 0);
  SD_CHECK(roster_join(&s, &p) == 0);
  SD_CHECK(roster_status(&s, 10, 1, -1) == 0);
  SD_CHECK(roster_join(&s, &p) == 0);
  SD_CHECK(roster_status(&s, 20, 0, -1) == -1); /* no data */
  SD_CHECK(roster_status(&s, 20, 1, -2) == -1); /* before the hello */
  SD_CHECK(roster_join(&s, &p) == 0);
  SD_CHECK(roster_status(&s, 20, 1, -1) == 1);
  SD_CHECK(roster_join(&s, &p) == 1);
  roster_fini(&s);
}

/* Statuses: only a newer tick of a known agent is kept. */
static void status_newest_only(void) {
  roster s;
  const roster_params p = params(2, 1, 0);
  SD_CHECK(roster_init(&s, &p) == 0);
  SD_CHECK(roster_status(&s, 99, 1, 0) == -1);
  SD_CHECK(roster_status(&s, 20, 1, 5) == 1 && s.agent[1].status_tick == 5);
  SD_CHECK(roster_status(&s, 20, 1, 5) == -1);
  SD_CHECK(roster_status(&s, 20, 1, 4) == -1 && s.agent[1].status_tick == 5);
  SD_CHECK(roster_status(&s, 20, 1, 6) == 1 && s.agent[1].status_tick == 6);
  roster_fini(&s);
}

/* ---- commands in ------------------------------------------------------------ */

/* A stranger's command is rejected; an older tick from the same writer is
 * a stale duplicate, from another writer (a restart) it is taken; the
 * hello always is. */
static void commands_stale_and_strangers(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  command(&s, &p, 99, 0, 9, 0.0, 0, 0);
  SD_CHECK(count(WEV_COMMAND_REJECTED, 99) == 1 && strcmp(last()->detail, "unknown agent id 99") == 0);
  command(&s, &p, 10, 5, 1, 0.0, 0.01, 0);
  command(&s, &p, 10, 4, 1, 0.0, 0.02, 0);
  SD_CHECK(s.agent[0].cmd_tick == 5 && s.agent[0].cmd.act.force_B[0] == 0.01);
  command(&s, &p, 10, -1, 1, 0.0, 0.03, 0);
  SD_CHECK(s.agent[0].cmd_tick == -1);
  command(&s, &p, 10, 5, 1, 0.0, 0, 0);
  command(&s, &p, 10, 3, 7, 0.0, 0.04, 0);
  SD_CHECK(s.agent[0].cmd_tick == 3 && s.agent[0].writer == 7 && s.agent[0].cmd.act.force_B[0] == 0.04);
  SD_CHECK(n_ev == 1);
  roster_fini(&s);
}

/* A not-alive instance loses a live agent ("liveliness lost"), not a
 * waiting one, and never twice. */
static void liveliness_lost(void) {
  roster s;
  roster_params p = params(2, 0, 0);
  SD_CHECK(roster_init(&s, &p) == 0);
  n_ev = 0;
  roster_sample gone = {.agent = 20, .valid = 0, .alive = 0};
  roster_command(&s, &p, &gone, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_WAITING && n_ev == 0);
  roster_fini(&s);
  joined_pair(&s, &p, 0, 0);
  roster_command(&s, &p, &gone, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_LOST);
  roster_command(&s, &p, &gone, &sink);
  SD_CHECK(count(WEV_AGENT_LOST, 20) == 1 && strcmp(ev[0].detail, "liveliness lost") == 0);
  roster_sample disposed = {.agent = 10, .valid = 0, .alive = 1}; /* alive: no loss */
  roster_command(&s, &p, &disposed, &sink);
  SD_CHECK(s.agent[0].state == ROSTER_LIVE && n_ev == 1);
  roster_fini(&s);
}

/* ---- lockstep --------------------------------------------------------------- */

/* Lockstep waits for every live agent's command for the tick; at the
 * timeout the missing one is lost, and then never waited for. */
static void lockstep_loss_after_timeout(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 0, &sink) == 0);
  command(&s, &p, 10, 0, 1, 0.1, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 0, &sink) == 0);
  roster_timeout(&s, &p, 0, &sink);
  SD_CHECK(s.agent[0].state == ROSTER_LIVE && s.agent[1].state == ROSTER_LOST);
  SD_CHECK(n_ev == 1 && ev[0].kind == WEV_AGENT_LOST && ev[0].agent == 20);
  SD_CHECK(strcmp(ev[0].detail, "tick timeout: no command for tick 0 in 1.0 s") == 0);
  SD_CHECK(roster_lockstep(&s, &p, 0, &sink) == 1);
  command(&s, &p, 10, 1, 1, 0.1, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 1, &sink) == 1);
  roster_timeout(&s, &p, 1, &sink); /* nobody left to lose */
  SD_CHECK(n_ev == 1);
  roster_fini(&s);
}

/* With the link, a live agent whose AgentStatus is missing is waited for
 * and lost at the timeout like a silent one. */
static void lockstep_link_status_missing(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 1, 0);
  command(&s, &p, 10, 0, 1, 0, 0, 0);
  command(&s, &p, 20, 0, 2, 0, 0, 0);
  SD_CHECK(roster_status(&s, 10, 1, 0) == 0);
  SD_CHECK(roster_lockstep(&s, &p, 0, &sink) == 0);
  roster_timeout(&s, &p, 0, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_LOST && count(WEV_AGENT_LOST, 20) == 1);
  SD_CHECK(strcmp(last()->detail, "tick timeout: no AgentStatus for tick 0 in 1.0 s") == 0);
  roster_fini(&s);
}

/* A lost agent rejoins at the tick its command is for: a late one with a
 * newer tick from the same writer, a restarted one from a new writer;
 * never with the tick it was lost at from the same writer. */
static void rejoin_newer_tick_or_new_writer(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  command(&s, &p, 10, 0, 1, 0, 0, 0);
  command(&s, &p, 20, 0, 2, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 0, &sink) == 1);
  command(&s, &p, 10, 1, 1, 0, 0, 0);
  roster_timeout(&s, &p, 1, &sink); /* 20 lost at its tick 0 */
  SD_CHECK(s.agent[1].state == ROSTER_LOST);
  command(&s, &p, 20, 0, 2, 0, 0, 0); /* the same again: not newer */
  command(&s, &p, 10, 2, 1, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 2, &sink) == 1 && s.agent[1].state == ROSTER_LOST);
  command(&s, &p, 20, 2, 2, 0, 0, 0); /* late: now for tick 2 (the tick it is for) */
  command(&s, &p, 10, 3, 1, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 3, &sink) == 1 && s.agent[1].state == ROSTER_LOST);
  command(&s, &p, 20, 3, 2, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 3, &sink) == 1 && s.agent[1].state == ROSTER_LIVE);
  SD_CHECK(count(WEV_AGENT_REJOINED, 20) == 1 &&
           strcmp(last()->detail, "command for tick 3") == 0);
  /* lost again, then a restarted process (writer 5) with an old tick */
  command(&s, &p, 10, 4, 1, 0, 0, 0);
  roster_timeout(&s, &p, 4, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_LOST);
  command(&s, &p, 20, 3, 5, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 4, &sink) == 1 && s.agent[1].state == ROSTER_LOST);
  command(&s, &p, 20, 4, 5, 0, 0, 0);
  SD_CHECK(roster_lockstep(&s, &p, 4, &sink) == 1 && s.agent[1].state == ROSTER_LIVE);
  SD_CHECK(count(WEV_AGENT_REJOINED, 20) == 2);
  roster_fini(&s);
}

/* Realtime: silence longer than the tick timeout loses an agent; heard
 * again (a command of tick >= 0) it rejoins. */
static void realtime_silence_and_return(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 1);
  command(&s, &p, 10, 0, 1, 0.5, 0, 0);
  command(&s, &p, 20, 0, 2, 0.5, 0, 0);
  roster_realtime(&s, &p, 1.4, &sink);
  SD_CHECK(n_ev == 0);
  command(&s, &p, 10, 1, 1, 1.4, 0, 0);
  roster_realtime(&s, &p, 1.6, &sink);
  SD_CHECK(s.agent[0].state == ROSTER_LIVE && s.agent[1].state == ROSTER_LOST);
  SD_CHECK(n_ev == 1 && strcmp(ev[0].detail, "tick timeout: silent for 1.0 s") == 0);
  roster_realtime(&s, &p, 1.7, &sink);
  SD_CHECK(n_ev == 1);
  command(&s, &p, 20, 0, 2, 1.75, 0, 0); /* its last command again: no sign of life */
  roster_realtime(&s, &p, 1.8, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_LOST && n_ev == 1);
  command(&s, &p, 20, 9, 2, 1.8, 0, 0);
  roster_realtime(&s, &p, 1.9, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_LIVE && count(WEV_AGENT_REJOINED, 20) == 1);
  SD_CHECK(strcmp(last()->detail, "command for tick 9") == 0);
  roster_fini(&s);
}

/* ---- which command applies ------------------------------------------------- */

/* Lockstep: the command for exactly `need` of a live agent applies (coil
 * saturated to i_max); a command of another tick, a lost agent and need < 0
 * get the safe command. */
static void choose_lockstep(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  command(&s, &p, 10, 0, 1, 0.0, 0.05, 5.0);
  command(&s, &p, 20, 0, 2, 0.0, 0.07, -1.0);
  roster_choose(&s, &p, -1, 0, &sink); /* latency 1 at tick 0 */
  SD_CHECK(is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  roster_choose(&s, &p, 0, 0, &sink);
  SD_CHECK(s.applied[0].act.force_B[0] == 0.05 && s.applied[1].act.force_B[0] == 0.07);
  SD_CHECK(s.applied[0].coil_A[0] == 1.6 && s.applied[1].coil_A[0] == -1.0); /* saturated */
  SD_CHECK(s.applied[0].ehs[1].braked == 0 && s.applied[0].ehs[1].f_y_N == 1.0 &&
           s.applied[0].ehs[0].braked == 1);
  roster_choose(&s, &p, 1, 1, &sink); /* the commands are for tick 0 */
  SD_CHECK(is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  command(&s, &p, 10, 1, 1, 0.0, 0.05, 0);
  command(&s, &p, 20, 1, 2, 0.0, 0.05, 0);
  roster_sample gone = {.agent = 20, .valid = 0, .alive = 0};
  roster_command(&s, &p, &gone, &sink);
  roster_choose(&s, &p, 1, 1, &sink);
  SD_CHECK(!is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  SD_CHECK(count(WEV_COMMAND_REJECTED, 0) == 0);
  roster_fini(&s);
}

/* Realtime: the newest command applies unless older than the stale limit. */
static void choose_realtime_stale(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 1);
  command(&s, &p, 10, 20, 1, 0.0, 0.05, 0);
  command(&s, &p, 20, 20 - ROSTER_STALE_TICKS - 1, 2, 0.0, 0.05, 0);
  roster_choose(&s, &p, 20, 20, &sink);
  SD_CHECK(!is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  command(&s, &p, 20, 20 - ROSTER_STALE_TICKS, 2, 0.0, 0.05, 0);
  roster_choose(&s, &p, 20, 20, &sink);
  SD_CHECK(!is_safe(&s.applied[1]));
  roster_fini(&s);
}

/* A command out of the limits (NaN thrust, a coil beyond 10x i_max) is
 * rejected with an event naming it, and the safe command applies. */
static void choose_rejects_invalid(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  command(&s, &p, 10, 0, 1, 0.0, NAN, 0);
  command(&s, &p, 20, 0, 2, 0.0, 0.05, 16.5);
  roster_choose(&s, &p, 0, 0, &sink);
  SD_CHECK(is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  SD_CHECK(count(WEV_COMMAND_REJECTED, 10) == 1 && count(WEV_COMMAND_REJECTED, 20) == 1);
  SD_CHECK(strncmp(ev[0].detail, "tick 0: ", 8) == 0);
  SD_CHECK(strcmp(ev[1].detail, "tick 0: coil_i_A[0] is 16.5 (limit 1.6 A, rejected beyond 10x)") == 0);
  command(&s, &p, 20, 1, 2, 0.0, 0.05, 15.9); /* within 10x: saturated */
  command(&s, &p, 10, 1, 1, 0.0, 0.05, 0);
  roster_choose(&s, &p, 1, 1, &sink);
  SD_CHECK(s.applied[1].coil_A[0] == 1.6 && n_ev == 2);
  roster_fini(&s);
}

/* Success: every agent live with all its tasks done (n_tasks 1, 2). */
static void success_needs_all_live_and_done(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  SD_CHECK(!roster_success(&s, &p));
  roster_sample in = {.agent = 10, .valid = 1, .alive = 1, .tick = 0, .writer = 1, .tasks_done = 1};
  roster_command(&s, &p, &in, &sink);
  in.agent = 20, in.writer = 2, in.tasks_done = 1;
  roster_command(&s, &p, &in, &sink);
  SD_CHECK(!roster_success(&s, &p));
  in.tasks_done = 2, in.tick = 1;
  roster_command(&s, &p, &in, &sink);
  SD_CHECK(roster_success(&s, &p));
  p.success_all_tasks = 0;
  SD_CHECK(!roster_success(&s, &p));
  p.success_all_tasks = 1;
  roster_sample gone = {.agent = 10, .valid = 0, .alive = 0};
  roster_command(&s, &p, &gone, &sink);
  SD_CHECK(!roster_success(&s, &p));
  roster_fini(&s);
}

/* ---- process and command faults ----------------------------------------- */

/* Commands and statuses of both agents for ticks 0..k-1 (writers 1, 2),
 * each tick through the lockstep. */
static void lockstep_to(roster *s, const roster_params *p, int64_t k) {
  for (int64_t t = 0; t < k; t++) {
    command(s, p, 10, t, 1, 0.0, 0.01, 0);
    command(s, p, 20, t, 2, 0.0, 0.02, 0);
    if (p->link_on) {
      roster_status(s, 10, 1, t);
      roster_status(s, 20, 1, t);
    }
    SD_CHECK(roster_lockstep(s, p, t, &sink) == 1);
  }
}

/* A hang of agent 20 over ticks [5, 10): out (safe, not waited for, its
 * late samples and its liveliness loss no news), due back at 10, where the
 * lockstep waits for its command and status of tick 10 (not lost after
 * the tick timeout), then it rejoins. */
static void out_hang_hold_rejoin(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 1, 0);
  lockstep_to(&s, &p, 5);
  SD_CHECK(roster_out(&s, 1, 3, 10, 0) == 0 && s.agent[1].state == ROSTER_OUT);
  SD_CHECK(roster_out(&s, 1, 4, 20, 0) == 1 && s.agent[1].out_fault == 3); /* out already */
  SD_CHECK(!roster_out_for_good(&s, 1));
  command(&s, &p, 10, 5, 1, 0.0, 0.01, 0);
  roster_status(&s, 10, 1, 5);
  command(&s, &p, 20, 5, 2, 0.0, 0.02, 0); /* a late answer: ignored */
  SD_CHECK(roster_status(&s, 20, 1, 5) == -1);
  SD_CHECK(s.agent[1].cmd_tick == 4);
  SD_CHECK(roster_lockstep(&s, &p, 5, &sink) == 1);
  roster_choose(&s, &p, 5, 5, &sink);
  SD_CHECK(!is_safe(&s.applied[0]) && is_safe(&s.applied[1]));
  roster_sample gone = {.agent = 20, .valid = 0, .alive = 0};
  roster_command(&s, &p, &gone, &sink);
  roster_timeout(&s, &p, 5, &sink);
  SD_CHECK(count(WEV_AGENT_LOST, 20) == 0 && s.agent[1].state == ROSTER_OUT);
  SD_CHECK(roster_back(&s, 1, 4) == 1 && s.agent[1].state == ROSTER_OUT); /* another fault */
  SD_CHECK(roster_back(&s, 1, 3) == 0 && s.agent[1].state == ROSTER_DUE);
  SD_CHECK(roster_awaited_hello(&s, &p) == 2); /* a hang needs no hello */
  SD_CHECK(roster_awaited(&s, &p, 9) == 2);     /* not before its tick */
  command(&s, &p, 10, 10, 1, 0.0, 0.01, 0);
  roster_status(&s, 10, 1, 10);
  SD_CHECK(roster_lockstep(&s, &p, 10, &sink) == 0 && roster_awaited(&s, &p, 10) == 1);
  roster_timeout(&s, &p, 10, &sink);
  SD_CHECK(s.agent[1].state == ROSTER_DUE && count(WEV_AGENT_LOST, 0) == 0);
  command(&s, &p, 20, 10, 2, 0.0, 0.02, 0);
  SD_CHECK(roster_lockstep(&s, &p, 10, &sink) == 0); /* and its status */
  SD_CHECK(roster_status(&s, 20, 1, 10) == 1);
  SD_CHECK(roster_lockstep(&s, &p, 10, &sink) == 1 && s.agent[1].state == ROSTER_LIVE);
  SD_CHECK(count(WEV_AGENT_REJOINED, 20) == 1 && strcmp(last()->detail, "back at tick 10 (continued)") == 0);
  roster_choose(&s, &p, 10, 10, &sink);
  SD_CHECK(s.applied[1].act.force_B[0] == 0.02);
  roster_fini(&s);
}

/* A kill of agent 20 with a restart due at tick 8: its Sensors wait for a
 * hello (command and, with the link, status) from a writer other than the
 * killed one; then its command for tick 8 from that writer brings it back. */
static void out_kill_restart(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 1, 0);
  lockstep_to(&s, &p, 3);
  SD_CHECK(roster_out(&s, 1, 0, 8, 1) == 0);
  SD_CHECK(roster_back(&s, 1, 0) == 0);
  SD_CHECK(roster_awaited_hello(&s, &p) == 1);
  command(&s, &p, 20, -1, 2, 0.0, 0, 0); /* the killed writer: not a fresh process */
  SD_CHECK(roster_awaited_hello(&s, &p) == 1);
  command(&s, &p, 20, -1, 7, 0.0, 0, 0);
  SD_CHECK(roster_awaited_hello(&s, &p) == 1); /* its status hello too */
  SD_CHECK(roster_status(&s, 20, 1, -1) == 1);
  SD_CHECK(roster_awaited_hello(&s, &p) == 2);
  command(&s, &p, 10, 8, 1, 0.0, 0.01, 0);
  roster_status(&s, 10, 1, 8);
  command(&s, &p, 20, 8, 2, 0.0, 0.03, 0); /* the old writer: ignored */
  SD_CHECK(roster_lockstep(&s, &p, 8, &sink) == 0);
  command(&s, &p, 20, 8, 7, 0.0, 0.02, 0);
  roster_status(&s, 20, 1, 8);
  SD_CHECK(roster_lockstep(&s, &p, 8, &sink) == 1 && s.agent[1].state == ROSTER_LIVE);
  SD_CHECK(strcmp(last()->detail, "back at tick 8 (restarted)") == 0);
  roster_choose(&s, &p, 8, 8, &sink);
  SD_CHECK(s.applied[1].act.force_B[0] == 0.02);
  roster_fini(&s);
}

/* Success over the agents not out for good: a kill without restart no
 * longer counts; an agent out for a while does (it is not live). */
static void success_without_the_killed(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  roster_sample in = {.agent = 10, .valid = 1, .alive = 1, .tick = 0, .writer = 1, .tasks_done = 1};
  roster_command(&s, &p, &in, &sink);
  SD_CHECK(!roster_success(&s, &p));
  SD_CHECK(roster_out(&s, 1, 0, 30, 1) == 0);
  SD_CHECK(!roster_success(&s, &p) && !roster_out_for_good(&s, 1));
  roster_fini(&s);
  joined_pair(&s, &p, 0, 0);
  roster_command(&s, &p, &in, &sink);
  SD_CHECK(roster_out(&s, 1, 0, -1, 1) == 0 && roster_out_for_good(&s, 1));
  SD_CHECK(roster_back(&s, 1, 0) == 1);
  SD_CHECK(roster_success(&s, &p));
  SD_CHECK(roster_out(&s, 0, 1, -1, 1) == 0);
  SD_CHECK(!roster_success(&s, &p)); /* nobody left */
  roster_fini(&s);
}

/* Command faults: a delay of d applies the command of need - d (safe
 * before there is one), in lockstep and (from the newest) in realtime; a
 * drop the safe command, without a rejection. */
static void choose_delay_and_drop(void) {
  roster s;
  roster_params p;
  joined_pair(&s, &p, 0, 0);
  for (int64_t t = 0; t <= 20; t++) {
    command(&s, &p, 10, t, 1, 0.0, 0.001 * (double)t, 0);
    command(&s, &p, 20, t, 2, 0.0, 0.001 * (double)t, 0);
  }
  roster_cmd_faults(&s, 0, 3, 0);
  roster_choose(&s, &p, 20, 20, &sink);
  SD_CHECK(s.applied[0].act.force_B[0] == 0.017 && s.applied[1].act.force_B[0] == 0.020);
  roster_cmd_faults(&s, 0, 100, 0);
  roster_choose(&s, &p, 20, 20, &sink); /* tick -80: none */
  SD_CHECK(is_safe(&s.applied[0]));
  roster_cmd_faults(&s, 0, 0, 1);
  roster_choose(&s, &p, 20, 20, &sink);
  SD_CHECK(is_safe(&s.applied[0]) && !is_safe(&s.applied[1]) && count(WEV_COMMAND_REJECTED, 0) == 0);
  roster_cmd_faults(&s, 0, 0, 0);
  roster_choose(&s, &p, 20, 20, &sink);
  SD_CHECK(s.applied[0].act.force_B[0] == 0.020);
  /* the ring wraps: 130 ticks on, tick 20's slot holds tick 148 */
  for (int64_t t = 21; t <= 150; t++) command(&s, &p, 10, t, 1, 0.0, 0.0001 * (double)t, 0);
  roster_cmd_faults(&s, 0, 2, 0);
  roster_choose(&s, &p, 150, 150, &sink);
  SD_CHECK(s.applied[0].act.force_B[0] == 0.0001 * 148.0);
  roster_fini(&s);

  joined_pair(&s, &p, 0, 1);
  for (int64_t t = 0; t <= 12; t++) command(&s, &p, 10, t, 1, 0.0, 0.001 * (double)t, 0);
  roster_cmd_faults(&s, 0, 4, 0);
  roster_choose(&s, &p, 13, 13, &sink); /* realtime: the newest (12) less 4 */
  SD_CHECK(s.applied[0].act.force_B[0] == 0.008);
  roster_fini(&s);
}

SD_TEST_MAIN(SD_CASE(join_waits_for_every_hello), SD_CASE(join_with_link_waits_for_statuses),
             SD_CASE(status_newest_only), SD_CASE(commands_stale_and_strangers),
             SD_CASE(liveliness_lost), SD_CASE(lockstep_loss_after_timeout),
             SD_CASE(lockstep_link_status_missing), SD_CASE(rejoin_newer_tick_or_new_writer),
             SD_CASE(realtime_silence_and_return), SD_CASE(choose_lockstep),
             SD_CASE(choose_realtime_stale), SD_CASE(choose_rejects_invalid),
             SD_CASE(success_needs_all_live_and_done), SD_CASE(out_hang_hold_rejoin),
             SD_CASE(out_kill_restart), SD_CASE(success_without_the_killed),
             SD_CASE(choose_delay_and_drop))
