/* fuzz_command.c — libFuzzer target over the world's command validation:
 * arbitrary swarm_Command field values through the world's codec
 * (wcodec_command) into the roster (roster_command, roster_choose and the
 * other phases of the tick protocol), then the chosen commands through the
 * actuator models (act_step, ehs_act_step).
 *
 * The input is a program: a few bytes of configuration (agents, link,
 * realtime, limits), then operations, each an opcode byte and its operands
 * (a Command sample's every field, an AgentStatus, a phase of the tick).
 * Where the roster has its fault interface (ROSTER_CMD_RING), operations
 * take agents out (kill, hang), bring them back and set command drops and
 * delays too.
 * Beyond the sanitizers it checks what docs/architecture.md ("Lost,
 * rejoined, rejected, safe") promises: a command in force is either the
 * safe one or finite and within 10x every limit (coils saturated to
 * i_max); an agent that is not live gets the safe command; what the
 * actuators then apply is finite and within the limits; every event's
 * detail is one terminated line.  A broken promise aborts (a crash to
 * libFuzzer, with its input).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "act.h"
#include "ehs_act.h"
#include "roster.h"
#include "swarm.h"
#include "wcodec.h"
#include "wev.h"

#define MAX_AGENTS 4
#define MAX_OPS 512

/* The roster's fault interface (process faults, command drop and delay),
 * where this roster has it: ROSTER_CMD_RING comes with it. */
#ifdef ROSTER_CMD_RING
#define N_OPCODES 12
#else
#define N_OPCODES 8
#endif

static void fail(const char *what, int agent) {
  fprintf(stderr, "fuzz_command: agent %d: %s\n", agent, what);
  abort();
}

/* ---- the input as a stream (zeros once exhausted) ---------------------- */

typedef struct rd {
  const uint8_t *p;
  size_t n;
} rd;

static void take(rd *r, void *out, size_t k) {
  const size_t m = k < r->n ? k : r->n;
  memcpy(out, r->p, m);
  memset((uint8_t *)out + m, 0, k - m);
  r->p += m;
  r->n -= m;
}
static uint8_t u8(rd *r) {
  uint8_t v;
  take(r, &v, 1);
  return v;
}
static int64_t i64(rd *r) {
  int64_t v;
  take(r, &v, sizeof v);
  return v;
}
static int32_t i32(rd *r) {
  int32_t v;
  take(r, &v, sizeof v);
  return v;
}

/* A double: its raw bits (NaN payloads, infinities, subnormals), one of
 * the edge values, or a multiple of a limit (around 1x and 10x, where the
 * rules change). */
static double f64(rd *r, double limit) {
  static const double edge[] = {0.0, -0.0, 1.0, -1.0, NAN, -NAN, INFINITY, -INFINITY, DBL_MAX,
                                -DBL_MAX, DBL_MIN, -DBL_MIN, 5e-324, 1e300, -1e300};
  const uint8_t tag = u8(r);
  switch (tag & 3) {
  case 0: {
    double v;
    take(r, &v, sizeof v);
    return v;
  }
  case 1: return edge[u8(r) % (sizeof edge / sizeof edge[0])];
  case 2: return limit * (double)(int8_t)u8(r) / 8.0; /* -16x .. +16x in eighths */
  default: {
    /* just inside and outside 10x, 1x */
    const double k = (tag & 4) ? 10.0 : 1.0, s = (tag & 8) ? -1.0 : 1.0;
    return s * ((tag & 16) ? nextafter(k * limit, INFINITY) : k * limit);
  }
  }
}

/* A tick near the one the world needs, or raw. */
static int64_t tick_near(rd *r, int64_t need) {
  const uint8_t t = u8(r);
  if (t < 240) return need + (int8_t)(t - 120) / 8;
  return t == 255 ? i64(r) : -1 - (t - 240);
}

/* ---- the events ------------------------------------------------------- */

static void on_event(void *ctx, const wev *e) {
  (void)ctx;
  if ((unsigned)e->kind >= WEV_N_KINDS) fail("event of no kind", e->agent);
  if (!strcmp(wcodec_event_kind(e->kind), "unknown")) fail("event kind without a wire name", e->agent);
  if (!memchr(e->detail, '\0', sizeof e->detail)) fail("event detail not terminated", e->agent);
  if (strchr(e->detail, '\n')) fail("event detail of more than one line", e->agent);
}

/* ---- the checks after roster_choose ------------------------------------ */

static int is_safe(const roster_cmd *c) {
  for (int k = 0; k < 3; k++)
    if (c->act.force_B[k] != 0.0 || c->act.torque_B[k] != 0.0) return 0;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++)
    if (!c->ehs[p].braked || c->coil_A[p] != 0.0) return 0;
  return 1;
}

static void check_applied(const roster *s, const roster_params *p, act_state *as,
                          ehs_act_state es[][VEH_MAX_EHS_PORTS], const ehs_act_joint *j) {
  for (size_t i = 0; i < s->n; i++) {
    const roster_cmd *c = &s->applied[i];
    const int id = s->agent[i].id;
    const act_params *ap = &p->agent[i].ap;
    char why[160];
    if (s->agent[i].state != ROSTER_LIVE && !is_safe(c)) fail("not live, yet not the safe command", id);
    if (act_validate(ap, &c->act, why, sizeof why) != 0) fail(why, id);
    if (ehs_act_validate(&p->ehs_ap, c->ehs, VEH_MAX_EHS_PORTS, why, sizeof why) != 0) fail(why, id);
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++)
      if (!isfinite(c->coil_A[k]) || fabs(c->coil_A[k]) > p->coil_i_max_A) fail("coil beyond i_max", id);

    /* what the hardware then applies */
    const double q[4] = {1, 0, 0, 0}, w[3] = {0.01, -0.02, 0.03};
    act_out ao;
    act_step(&as[i], ap, &c->act, q, w, 0.01, &ao);
    for (int k = 0; k < 3; k++) {
      if (!isfinite(ao.force_B[k]) || fabs(ao.force_B[k]) > ap->thrust_max_N) fail("thrust beyond its limit", id);
      if (!isfinite(ao.torque_B[k]) || fabs(ao.torque_B[k]) > ap->torque_max_Nm * (1 + 1e-12))
        fail("wheel torque beyond its limit", id);
      if (!isfinite(ao.gyro_B[k])) fail("gyroscopic torque not finite", id);
      if (fabs(as[i].h_B[k]) > ap->wheel_capacity_Nms * (1 + 1e-12)) fail("wheel beyond capacity", id);
    }
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) {
      ehs_act_out eo;
      ehs_act_step(&es[i][k], &p->ehs_ap, &c->ehs[k], j, 0.01, &eo);
      if (!isfinite(eo.f_y_N) || fabs(eo.f_y_N) > p->ehs_ap.f_y_max_N) fail("J1 force beyond its limit", id);
      if (!isfinite(eo.tau2_Nm) || fabs(eo.tau2_Nm) > p->ehs_ap.tau_max_Nm) fail("J2 torque beyond its limit", id);
      if (!isfinite(eo.tau3_Nm) || fabs(eo.tau3_Nm) > p->ehs_ap.tau_max_Nm) fail("J3 torque beyond its limit", id);
      if (!isfinite(eo.f_x_N) || !isfinite(eo.power_W)) fail("EHS effort or power not finite", id);
    }
  }
}

/* ---- one Command sample from the bytes ---------------------------------- */

static void command_of(rd *r, const roster *s, const roster_params *p, int64_t need, double now_s,
                       roster_sample *in) {
  swarm_Command c;
  memset(&c, 0, sizeof c);
  const uint8_t who = u8(r);
  c.agent = who < 224 ? s->agent[who % s->n].id : i32(r);
  c.tick = tick_near(r, need);
  c.t_ns = i64(r);
  const act_params *ap = &p->agent[0].ap;
  for (int k = 0; k < 3; k++) c.force_B[k] = f64(r, ap->thrust_max_N);
  for (int k = 0; k < 3; k++) c.torque_B[k] = f64(r, ap->torque_max_Nm);
  c.tasks_done = i32(r);
  for (int k = 0; k < swarm_MAX_EHS; k++) {
    c.ehs_f_y_N[k] = f64(r, p->ehs_ap.f_y_max_N);
    c.ehs_tau2_Nm[k] = f64(r, p->ehs_ap.tau_max_Nm);
    c.ehs_tau3_Nm[k] = f64(r, p->ehs_ap.tau_max_Nm);
    c.ehs_braked[k] = u8(r);
    c.coil_i_A[k] = f64(r, p->coil_i_max_A);
  }
  const uint8_t flags = u8(r);
  memset(in, 0, sizeof *in);
  in->agent = c.agent;
  in->valid = !(flags & 1);
  in->alive = !(flags & 2);
  in->tick = c.tick;
  in->writer = 1 + (flags >> 5); /* a few writers: restarts */
  in->now_s = now_s;
  wcodec_command(&c, &in->cmd, &in->tasks_done);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  rd r = {data, size};
  /* the configuration */
  const uint8_t cfg = u8(&r);
  roster_agent_params ag[MAX_AGENTS];
  roster_params p;
  memset(&p, 0, sizeof p);
  p.n = 1 + cfg % MAX_AGENTS;
  p.link_on = (cfg >> 2) & 1;
  p.realtime = (cfg >> 3) & 1;
  p.success_all_tasks = (cfg >> 4) & 1;
  p.tick_timeout_s = 0.5 + (double)u8(&r) / 16.0;
  p.coil_i_max_A = 1.6 * (1 + u8(&r) % 4);
  ehs_act_default_params(&p.ehs_ap, 20.0 * (1 + u8(&r) % 3), 0.5 * (1 + u8(&r) % 3), 0.001);
  const int32_t first_id = (int32_t)(u8(&r) % 8);
  for (size_t i = 0; i < p.n; i++) {
    memset(&ag[i], 0, sizeof ag[i]);
    ag[i].id = first_id + (int32_t)i + 1;
    ag[i].n_tasks = u8(&r) % 4;
    ag[i].ap = (act_params){.mass_kg = 12.0, .thrust_max_N = 0.5 * (1 + i % 2), .torque_max_Nm = 0.01,
                            .wheel_capacity_Nms = 0.05, .isp_s = 60.0};
  }
  p.agent = ag;

  roster s;
  if (roster_init(&s, &p) != 0) return 0;
  const wev_sink out = {on_event, NULL};
  act_state as[MAX_AGENTS];
  ehs_act_state es[MAX_AGENTS][VEH_MAX_EHS_PORTS];
  for (size_t i = 0; i < MAX_AGENTS; i++) {
    act_reset(&as[i]);
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) ehs_act_reset(&es[i][k]);
  }
  /* a joint state inside the stroke, moving */
  ehs_act_joint j = {.q3 = 0.1, .q2 = 2.0, .x = 0.5 * (ehs_x_folded(&p.ehs_ap.geom) + 1.0),
                     .q3d = 0.01, .q2d = -0.01, .xd = 0.002};

  int64_t need = -1;
  double now_s = 0.0;
  int joined = 0;
  for (int op = 0; op < MAX_OPS && r.n > 0; op++) {
    const uint8_t o = u8(&r);
    switch (o % N_OPCODES) {
    case 0: {
      roster_sample in;
      command_of(&r, &s, &p, need, now_s, &in);
      roster_command(&s, &p, &in, &out);
      break;
    }
    case 1: {
      const uint8_t who = u8(&r);
      const int32_t id = who < 224 ? s.agent[who % s.n].id : i32(&r);
      const long i = roster_status(&s, id, !(who & 1), tick_near(&r, need));
      if (i >= (long)s.n) fail("status index out of range", id);
      break;
    }
    case 2:
      if (!joined && roster_join(&s, &p)) {
        roster_joined(&s, &out);
        roster_start(&s, now_s);
        joined = 1;
        need = 0;
      }
      break;
    case 3: (void)roster_lockstep(&s, &p, need, &out); break;
    case 4: roster_timeout(&s, &p, need, &out); break;
    case 5: roster_realtime(&s, &p, now_s, &out); break;
    case 6:
      roster_choose(&s, &p, need, need, &out);
      check_applied(&s, &p, as, es, &j);
      break;
    case 7:
      /* the next tick, some wall time later */
      need += 1 + (o >> 7);
      now_s += (double)(o >> 3) * 0.05;
      break;
#ifdef ROSTER_CMD_RING
    case 8: {
      /* this tick's command faults of one agent: a delay of 0..100 ticks, a drop */
      const uint8_t b = u8(&r);
      roster_cmd_faults(&s, u8(&r) % s.n, b % 101, (b >> 7) & 1);
      break;
    }
    case 9: {
      /* a process fault takes one out until a tick near this one, or for good */
      const size_t i = u8(&r) % s.n;
      const uint8_t b = u8(&r);
      (void)roster_out(&s, i, b % 4, (b & 8) ? -1 : need + (b >> 4), (b >> 2) & 1);
      break;
    }
    case 10: {
      const size_t i = u8(&r) % s.n;
      (void)roster_back(&s, i, u8(&r) % 4);
      break;
    }
    default:
      if (roster_awaited_hello(&s, &p) > s.n || roster_awaited(&s, &p, need) > s.n)
        fail("awaited index out of range", 0);
      for (size_t i = 0; i < s.n; i++) (void)roster_out_for_good(&s, i);
      break;
#endif
    }
  }
  (void)roster_success(&s, &p);
  roster_fini(&s);
  return 0;
}
