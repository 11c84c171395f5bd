/* test_tasks.c — the agent's task list (agents/gnc/tasks.h): channels,
 * chaining, references and done bookkeeping, against hand-worked cases. */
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

static void meas_at(tsk_meas *m, const tsk_refs *r) {
  memcpy(m->r, r->pose.p, sizeof m->r);
  memcpy(m->q, r->pose.q, sizeof m->q);
}

/* Two gotos chain: the second starts from the first's target. */
static void gotos_chain(void) {
  const double pose0[6] = {1, 0, 0, 0, 0, 0};
  tsk_task t[2] = {goto_task(0, 10, 3), goto_task(20, 10, 7)};
  tsk_state s;
  SD_CHECK(tsk_init(&s, t, 2, pose0, 0, 0.19) == 0);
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
  SD_CHECK(tsk_init(&s, t, 2, pose0, 0, 0.19) == 0);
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
  SD_CHECK(tsk_init(&s, t, 2, pose0, 0, 0.19) == 0);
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
  SD_CHECK(tsk_init(&s, t, 2, pose0, 2, 0.19) == 0);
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
  SD_CHECK(tsk_init(&s, &t, 1, pose0, 1, 0.19) == -1);
}

SD_TEST_MAIN(SD_CASE(gotos_chain), SD_CASE(goto_tolerance_and_supersede), SD_CASE(ehs_reference),
             SD_CASE(ehs_bad_port))
