/* test_tasks.c — the agent's task list (agents/gnc/tasks.h): channels,
 * chaining, references, done/failed bookkeeping, port modes and coil
 * currents, against hand-worked cases. */
#include <math.h>
#include <string.h>

#include "att.h"
#include "sd_test.h"
#include "tasks.h"

#define S (1000000000LL)

static tsk_task goto_task(double t0, double T, double x) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.kind = TSK_GOTO;
  t.t0_ns = (int64_t)(t0 * S);
  t.T_ns = (int64_t)(T * S);
  t.tol_m = 0.05;
  t.tol_rad = 0.01;
  t.pose[0] = x;
  t.profile = TRAJ_TRAPEZOIDAL;
  return t;
}

static tsk_task ehs_task(double t0, double T, int port, unsigned joints, double j2, double x) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.kind = TSK_EHS;
  t.t0_ns = (int64_t)(t0 * S);
  t.T_ns = (int64_t)(T * S);
  t.tol_m = 0.02;
  t.tol_rad = 0.5 * M_PI / 180.0;
  t.port = port;
  t.joints = joints;
  t.j2_rad = j2;
  t.x_m = x;
  t.ctrl = EHS_CTRL_MPC;
  return t;
}

#define CANCEL_A (-0.8 / 0.628) /* mag_coil_default's cancel current (agent passes it in) */

static const tsk_params *par(int n_ports) {
  static tsk_params p;
  tsk_default_params(&p, n_ports, 0.19, CANCEL_A);
  return &p;
}

static void meas_at(tsk_meas *m, const tsk_refs *r) {
  memcpy(m->r, r->pose.p, sizeof m->r);
  memcpy(m->q, r->pose.q, sizeof m->q);
}

/* Two gotos chain: the second starts from the first's target. */
static void gotos_chain(void) {
  const double pose0[6] = {1, 0, 0, 0, 0, 0};
  tsk_task t[2] = {goto_task(0, 10, 3), goto_task(20, 10, 7)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(0), t, 2, pose0) == 0);
  tsk_meas m;
  memset(&m, 0, sizeof m);
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 0, &m, &r, &ev);
  SD_CHECK(ev.n_started == 1 && ev.started[0] == 0);
  SD_CHECK_NEAR(r.pose.p[0], 1.0, 1e-12);
  tsk_step(&s, 5 * S, &m, &r, &ev);
  SD_CHECK_NEAR(r.pose.p[0], 2.0, 1e-12); /* midpoint of 1 -> 3 */
  /* at the end, measured on target: done once */
  tsk_step(&s, 10 * S, &m, &r, &ev);
  meas_at(&m, &r);
  tsk_step(&s, 10 * S + 1, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 0 && s.n_done == 1);
  tsk_step(&s, 11 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 0 && s.n_done == 1);
  /* second leg from 3 to 7 */
  tsk_step(&s, 25 * S, &m, &r, &ev);
  SD_CHECK(ev.n_started == 1 && ev.started[0] == 1);
  SD_CHECK_NEAR(r.pose.p[0], 5.0, 1e-12);
  tsk_fini(&s);
}

/* Off target at the end: not done; a newer goto supersedes it (done). */
static void goto_tolerance_and_supersede(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[2] = {goto_task(0, 10, 1), goto_task(30, 10, 2)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(0), t, 2, pose0) == 0);
  tsk_meas m;
  memset(&m, 0, sizeof m);
  m.q[0] = 1;
  m.r[0] = 0.94; /* 6 cm short of 1 m */
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 0, &m, &r, &ev);
  tsk_step(&s, 20 * S, &m, &r, &ev);
  SD_CHECK(s.n_done == 0);
  m.r[0] = 0.96; /* within 5 cm */
  tsk_step(&s, 21 * S, &m, &r, &ev);
  SD_CHECK(s.n_done == 1);
  tsk_fini(&s);
  /* superseded before done */
  SD_CHECK(tsk_init(&s, par(0), t, 2, pose0) == 0);
  m.r[0] = 0.0;
  tsk_step(&s, 0, &m, &r, &ev);
  tsk_step(&s, 30 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 0 && ev.n_started == 1 && ev.started[0] == 1);
  tsk_fini(&s);
}

/* EHS references: trapezoid in every targeted joint from the folded start;
 * an untargeted joint keeps its position; ports are independent. */
static void ehs_reference(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  const double j2 = 135.0 * M_PI / 180.0;
  tsk_task t[2] = {ehs_task(0, 120, 0, TSK_J2 | TSK_X, j2, 4.5), ehs_task(10, 60, 1, TSK_X, 0, 2.0)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(2), t, 2, pose0) == 0);
  tsk_meas m;
  memset(&m, 0, sizeof m);
  m.n_ports = 2;
  m.q[0] = 1;
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 60 * S, &m, &r, &ev);
  SD_CHECK(ev.n_started == 2);
  SD_CHECK_NEAR(r.joint[0].q2, 0.5 * j2, 1e-12);
  SD_CHECK_NEAR(r.joint[0].x, 0.19 + 0.5 * (4.5 - 0.19), 1e-12);
  SD_CHECK_NEAR(r.joint[0].q3, 0.0, 0.0);
  /* cruise speed of a 1/3-1/3-1/3 trapezoid: 1.5 d / T */
  SD_CHECK_NEAR(r.joint[0].xd, 1.5 * (4.5 - 0.19) / 120.0, 1e-12);
  SD_CHECK_NEAR(r.joint[0].xdd, 0.0, 1e-15);
  SD_CHECK(r.ctrl[0] == EHS_CTRL_MPC);
  /* port 1 at t = 60 s: 50 s into 60 s, deceleration phase:
   * s = 1 - (9/4)(1 - 5/6)^2 = 0.9375 */
  SD_CHECK_NEAR(r.joint[1].x, 0.19 + 0.9375 * (2.0 - 0.19), 1e-12);
  SD_CHECK(r.joint[1].xdd < 0);
  SD_CHECK_NEAR(r.joint[1].q2, 0.0, 0.0);
  /* done: profile over and joints within 2 cm / 0.5 deg */
  m.joint[0][1] = j2 + 0.4 * M_PI / 180.0;
  m.joint[0][2] = 4.5 - 0.019;
  m.joint[1][2] = 2.03; /* 3 cm off */
  tsk_step(&s, 121 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 0);
  SD_CHECK(s.n_done == 1);
  tsk_fini(&s);
}

static void ehs_bad_port(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t = ehs_task(0, 10, 1, TSK_X, 0, 1.0);
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(1), &t, 1, pose0) == -1);
}


static tsk_task port_task(tsk_kind kind, double t0, int port, double current_A, double timeout_s) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.kind = kind;
  t.t0_ns = (int64_t)(t0 * S);
  t.port = port;
  t.current_A = current_A;
  t.timeout_ns = (int64_t)(timeout_s * S);
  t.partner_port = -1;
  return t;
}

static tsk_task capture_task(double t0, int port, int32_t partner, int partner_port, double i_A,
                             double timeout_s) {
  tsk_task t = port_task(TSK_CAPTURE, t0, port, i_A, timeout_s);
  t.partner = partner;
  t.partner_port = partner_port;
  return t;
}

static void meas_ports(tsk_meas *m, int n) {
  memset(m, 0, sizeof *m);
  m->q[0] = 1;
  m->n_ports = n;
  for (int k = 0; k < TSK_MAX_PORTS; k++) {
    m->latch_peer_port[k] = -1;
    m->tip_dist_m[k] = -1.0;
    m->joint[k][2] = 0.19;
  }
}

static void latch(tsk_meas *m, int port, int32_t peer, int peer_port) {
  m->latched[port] = peer != 0;
  m->latch_peer[port] = peer;
  m->latch_peer_port[port] = peer != 0 ? peer_port : -1;
}

/* Capture: compliant with its coil current from its start, done only on a
 * latch to the partner's port; then hold while latched, braked after a
 * breakaway; the coil keeps the capture's current. */
static void capture_done_on_latch(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[1] = {capture_task(10, 1, 2, 2, 0.5, 60)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(2), t, 1, pose0) == 0);
  tsk_meas m;
  meas_ports(&m, 2);
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 5 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[1] == TSK_PORT_BRAKED && r.coil_A[1] == 0.0 && ev.n_started == 0);
  tsk_step(&s, 10 * S, &m, &r, &ev);
  SD_CHECK(ev.n_started == 1 && ev.started[0] == 0);
  SD_CHECK(r.port_mode[1] == TSK_PORT_CAPTURE && r.coil_A[1] == 0.5);
  SD_CHECK(r.port_mode[0] == TSK_PORT_BRAKED && r.coil_A[0] == 0.0);
  SD_CHECK(r.cur_port[1] == 0 && r.cur_coil[1] == 0);
  latch(&m, 1, 3, 2); /* the wrong agent */
  tsk_step(&s, 20 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 0 && r.port_mode[1] == TSK_PORT_CAPTURE);
  latch(&m, 1, 2, 3); /* the right agent, the wrong port */
  tsk_step(&s, 21 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 0 && r.port_mode[1] == TSK_PORT_CAPTURE);
  latch(&m, 0, 2, 2); /* the right peer on another port of ours */
  tsk_step(&s, 22 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 0 && r.port_mode[1] == TSK_PORT_CAPTURE);
  latch(&m, 0, 0, -1);
  latch(&m, 1, 2, 2);
  tsk_step(&s, 23 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 0 && s.n_done == 1 && s.n_failed == 0);
  SD_CHECK(r.port_mode[1] == TSK_PORT_HOLD && r.coil_A[1] == 0.5);
  /* long after the timeout: held, never failed */
  tsk_step(&s, 500 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 0 && ev.n_failed == 0 && r.port_mode[1] == TSK_PORT_HOLD);
  latch(&m, 1, 0, -1); /* breakaway */
  tsk_step(&s, 501 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[1] == TSK_PORT_BRAKED && s.n_done == 1);
  tsk_fini(&s);
  /* partner 0 / partner_port -1: any latch will do; latched already at the
   * start: done at once */
  t[0] = capture_task(0, 0, 0, -1, 0.0, 60);
  SD_CHECK(tsk_init(&s, par(1), t, 1, pose0) == 0);
  meas_ports(&m, 1);
  latch(&m, 0, 7, 3);
  tsk_step(&s, 0, &m, &r, &ev);
  SD_CHECK(ev.n_started == 1 && ev.n_done == 1 && r.port_mode[0] == TSK_PORT_HOLD && r.coil_A[0] == 0.0);
  tsk_fini(&s);
}

/* Capture timeout: pending until t0 + timeout, failed then (event, not
 * counted done), coil back to 0 A, port braked; a latch seen at the
 * timeout's tick still counts. */
static void capture_failed_on_timeout(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[1] = {capture_task(10, 0, 2, -1, 1.6, 60)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(1), t, 1, pose0) == 0);
  tsk_meas m;
  meas_ports(&m, 1);
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 10 * S, &m, &r, &ev);
  tsk_step(&s, 70 * S - 1, &m, &r, &ev);
  SD_CHECK(ev.n_failed == 0 && r.port_mode[0] == TSK_PORT_CAPTURE && r.coil_A[0] == 1.6);
  tsk_step(&s, 70 * S, &m, &r, &ev);
  SD_CHECK(ev.n_failed == 1 && ev.failed[0] == 0 && ev.n_done == 0);
  SD_CHECK(s.n_failed == 1 && s.n_done == 0 && s.status[0] == TSK_FAILED);
  SD_CHECK(r.port_mode[0] == TSK_PORT_BRAKED && r.coil_A[0] == 0.0);
  tsk_step(&s, 80 * S, &m, &r, &ev);
  SD_CHECK(ev.n_failed == 0 && s.n_failed == 1); /* once */
  /* a latch arriving later is held (compliant), the task stays failed */
  latch(&m, 0, 2, 2);
  tsk_step(&s, 90 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[0] == TSK_PORT_HOLD && s.n_done == 0 && ev.n_done == 0);
  tsk_fini(&s);
  SD_CHECK(tsk_init(&s, par(1), t, 1, pose0) == 0);
  meas_ports(&m, 1);
  latch(&m, 0, 2, 2);
  tsk_step(&s, 70 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.n_failed == 0);
  tsk_fini(&s);
  /* timeout 0: never fails */
  t[0] = capture_task(0, 0, 2, -1, 0.0, 0);
  SD_CHECK(tsk_init(&s, par(1), t, 1, pose0) == 0);
  meas_ports(&m, 1);
  tsk_step(&s, 1000000 * S, &m, &r, &ev);
  SD_CHECK(ev.n_failed == 0 && r.port_mode[0] == TSK_PORT_CAPTURE);
  tsk_fini(&s);
}

/* Release after a capture: compliant with the coil cancelling while still
 * latched; done on the unlatch, then braked; the coil keeps cancelling
 * until the tip is clear (> 0.10 m, or no foreign tip in range), then 0 A
 * for good.  A retract ehs task afterwards tracks from the chain. */
static void release_done_on_unlatch(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[4] = {ehs_task(0, 20, 0, TSK_X, 0, 2.0), capture_task(30, 0, 2, 2, 0.0, 60),
                   port_task(TSK_RELEASE, 100, 0, 0.0, 30), ehs_task(110, 20, 0, TSK_X, 0, 0.19)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(1), t, 4, pose0) == 0);
  tsk_meas m;
  meas_ports(&m, 1);
  tsk_refs r;
  tsk_events ev;
  m.joint[0][2] = 2.0;
  tsk_step(&s, 25 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[0] == TSK_PORT_TRACK && s.n_done == 1);
  latch(&m, 0, 2, 2);
  m.tip_dist_m[0] = 0.01;
  tsk_step(&s, 40 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[0] == TSK_PORT_HOLD && s.n_done == 2);
  tsk_step(&s, 100 * S, &m, &r, &ev);
  SD_CHECK(ev.n_started == 1 && ev.started[0] == 2 && ev.n_done == 0 && ev.n_failed == 0);
  SD_CHECK(r.port_mode[0] == TSK_PORT_RELEASE && r.coil_A[0] == CANCEL_A);
  SD_CHECK_NEAR(r.coil_A[0], -1.2738853503184713, 1e-15);
  tsk_step(&s, 101 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[0] == TSK_PORT_RELEASE && ev.n_done == 0);
  latch(&m, 0, 0, -1);
  tsk_step(&s, 102 * S, &m, &r, &ev);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 2 && s.n_done == 3);
  SD_CHECK(r.port_mode[0] == TSK_PORT_BRAKED && r.coil_A[0] == CANCEL_A); /* tip 1 cm away */
  m.tip_dist_m[0] = 0.10;
  tsk_step(&s, 103 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == CANCEL_A); /* not beyond 0.10 m yet */
  m.tip_dist_m[0] = NAN;
  tsk_step(&s, 104 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == CANCEL_A); /* a NaN distance is not clear */
  /* the retract: the coil channel is still the release's */
  m.tip_dist_m[0] = 0.05;
  tsk_step(&s, 110 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[0] == TSK_PORT_TRACK && r.coil_A[0] == CANCEL_A && r.cur_coil[0] == 2);
  SD_CHECK(s.status[2] == TSK_DONE); /* handed over after it was done: stays done */
  SD_CHECK_NEAR(r.joint[0].x, 2.0, 1e-12); /* the chain: from the last ehs target */
  m.tip_dist_m[0] = 0.11;
  tsk_step(&s, 111 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == 0.0);
  m.tip_dist_m[0] = 0.02; /* back near something: stays off */
  tsk_step(&s, 112 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == 0.0);
  SD_CHECK(s.n_failed == 0);
  tsk_fini(&s);
  /* the proximity sensor seeing nothing (-1) is clear */
  tsk_task t2[1] = {port_task(TSK_RELEASE, 0, 0, 0.0, 30)};
  SD_CHECK(tsk_init(&s, par(1), t2, 1, pose0) == 0);
  meas_ports(&m, 1);
  tsk_step(&s, 0, &m, &r, &ev); /* not latched: done at once */
  SD_CHECK(ev.n_done == 1 && r.coil_A[0] == 0.0 && r.port_mode[0] == TSK_PORT_BRAKED);
  tsk_fini(&s);
}

/* A release that never sees the unlatch fails at its timeout: coil off,
 * still latched, so held compliant. */
static void release_failed_on_timeout(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[1] = {port_task(TSK_RELEASE, 5, 2, 0.0, 30)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(3), t, 1, pose0) == 0);
  tsk_meas m;
  meas_ports(&m, 3);
  latch(&m, 2, 4, 0);
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 34 * S, &m, &r, &ev);
  SD_CHECK(r.port_mode[2] == TSK_PORT_RELEASE && r.coil_A[2] == CANCEL_A);
  tsk_step(&s, 35 * S, &m, &r, &ev);
  SD_CHECK(ev.n_failed == 1 && ev.failed[0] == 0 && s.n_done == 0);
  SD_CHECK(r.port_mode[2] == TSK_PORT_HOLD && r.coil_A[2] == 0.0);
  tsk_fini(&s);
}

/* Magnet tasks: done at once, the coil channel only (the joints keep their
 * ehs task); the newest coil task wins; ports independent.  A capture or
 * release superseded on its joints before it is done has failed; an ehs
 * task handed over counts done. */
static void coil_commands(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_task t[6] = {ehs_task(0, 10, 0, TSK_X, 0, 1.0), port_task(TSK_MAGNET, 5, 0, 1.2, 0),
                   port_task(TSK_MAGNET, 10, 1, -0.5, 0), capture_task(20, 0, 2, -1, 0.3, 60),
                   port_task(TSK_MAGNET, 25, 0, 0.0, 0), ehs_task(30, 10, 0, TSK_X, 0, 0.19)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, par(2), t, 6, pose0) == 0);
  tsk_meas m;
  meas_ports(&m, 2);
  tsk_refs r;
  tsk_events ev;
  tsk_step(&s, 5 * S, &m, &r, &ev);
  SD_CHECK(ev.n_started == 2 && ev.n_done == 1 && ev.done[0] == 1); /* ehs 0 and magnet 1 start */
  SD_CHECK(r.coil_A[0] == 1.2 && r.coil_A[1] == 0.0 && r.port_mode[0] == TSK_PORT_TRACK);
  SD_CHECK(r.cur_port[0] == 0 && r.cur_coil[0] == 1);
  tsk_step(&s, 10 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == 1.2 && r.coil_A[1] == -0.5 && r.port_mode[1] == TSK_PORT_BRAKED);
  SD_CHECK(ev.n_done == 1 && ev.done[0] == 2);
  tsk_step(&s, 20 * S, &m, &r, &ev); /* the capture: the ehs task handed over (done) */
  SD_CHECK(s.status[0] == TSK_DONE && r.port_mode[0] == TSK_PORT_CAPTURE && r.coil_A[0] == 0.3);
  tsk_step(&s, 25 * S, &m, &r, &ev); /* a magnet task overrides the capture's coil only */
  SD_CHECK(r.port_mode[0] == TSK_PORT_CAPTURE && r.coil_A[0] == 0.0 && s.status[3] == TSK_PENDING);
  tsk_step(&s, 30 * S, &m, &r, &ev); /* an ehs task supersedes the pending capture: failed */
  SD_CHECK(ev.n_failed == 1 && ev.failed[0] == 3 && s.status[3] == TSK_FAILED);
  SD_CHECK(r.port_mode[0] == TSK_PORT_TRACK && r.coil_A[0] == 0.0 && r.coil_A[1] == -0.5);
  SD_CHECK(s.n_done == 4 && s.n_failed == 1); /* ehs 0, magnets 1, 2, 4 */
  tsk_fini(&s);
  /* restarted late: only the newest task per channel starts */
  SD_CHECK(tsk_init(&s, par(2), t, 6, pose0) == 0);
  tsk_step(&s, 26 * S, &m, &r, &ev);
  SD_CHECK(r.coil_A[0] == 0.0 && r.coil_A[1] == -0.5 && r.port_mode[0] == TSK_PORT_CAPTURE);
  tsk_fini(&s);
}

/* tsk_init refuses what it cannot run. */
static void init_refusals(void) {
  const double pose0[6] = {0, 0, 0, 0, 0, 0};
  tsk_state s;
  tsk_task t = port_task(TSK_MAGNET, 0, 1, 0.5, 0);
  SD_CHECK(tsk_init(&s, par(2), &t, 1, pose0) == 0);
  tsk_fini(&s);
  SD_CHECK(tsk_init(&s, par(1), &t, 1, pose0) == -1); /* port 1 of a 1-port cubesat */
  t.current_A = NAN;
  SD_CHECK(tsk_init(&s, par(2), &t, 1, pose0) == -1);
  t = capture_task(0, 0, 2, -1, INFINITY, 60);
  SD_CHECK(tsk_init(&s, par(1), &t, 1, pose0) == -1);
  t = port_task(TSK_RELEASE, 0, 3, 0.0, -1);
  SD_CHECK(tsk_init(&s, par(4), &t, 1, pose0) == -1);
  t = port_task(TSK_RELEASE, 0, 4, 0.0, 1);
  SD_CHECK(tsk_init(&s, par(4), &t, 1, pose0) == -1);
  t = port_task((tsk_kind)7, 0, 0, 0.0, 1);
  SD_CHECK(tsk_init(&s, par(4), &t, 1, pose0) == -1);
  t = port_task(TSK_RELEASE, 0, 0, 0.0, 1);
  SD_CHECK(tsk_init(&s, NULL, &t, 1, pose0) == -1);
  tsk_params p = *par(1);
  p.coil_cancel_A = NAN;
  SD_CHECK(tsk_init(&s, &p, &t, 1, pose0) == -1);
  p = *par(5);
  SD_CHECK(tsk_init(&s, &p, &t, 1, pose0) == -1);
}

SD_TEST_MAIN(SD_CASE(gotos_chain), SD_CASE(goto_tolerance_and_supersede), SD_CASE(ehs_reference),
             SD_CASE(ehs_bad_port), SD_CASE(capture_done_on_latch), SD_CASE(capture_failed_on_timeout),
             SD_CASE(release_done_on_unlatch), SD_CASE(release_failed_on_timeout), SD_CASE(coil_commands),
             SD_CASE(init_refusals))
