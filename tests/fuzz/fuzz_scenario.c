/* fuzz_scenario.c — libFuzzer target over the scenario parser (scenario.h)
 * on arbitrary bytes.
 *
 * Beyond "no crash, no leak, no undefined behaviour" (ASan, UBSan,
 * LeakSanitizer) it checks the parser's two promises:
 *  - a refused text gives one error line "ORIGIN:LINE: ..." (no newline);
 *  - an accepted one round-trips: scn_parse(scn_emit(s)) parses again,
 *    holds the same values (the top-level keys, the vehicle, every agent,
 *    every task's time, agent and kind, every fault's every field: a lossy
 *    emitter would be a fixed point of the text alone) and emits the same
 *    text; scn_check_runnable answers either way.
 * A broken promise aborts, which libFuzzer reports as a crash with its
 * input.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"

#define ORIGIN "fuzz"

static void fail(const char *what, const char *detail) {
  fprintf(stderr, "fuzz_scenario: %s: %s\n", what, detail ? detail : "(null)");
  abort();
}

/* One error line naming its origin and a line number. */
static void check_error_line(const char *err) {
  const size_t n = strlen(err);
  if (n == 0) fail("refused without an error line", "");
  if (strchr(err, '\n')) fail("error of more than one line", err);
  if (n >= SCN_ERR_LEN) fail("error line not terminated", err);
  if (strncmp(err, ORIGIN ":", sizeof ORIGIN) != 0) fail("error line without its origin", err);
  const char *p = err + sizeof ORIGIN;
  if (*p < '0' || *p > '9') fail("error line without a line number", err);
}

/* The same double, bit for bit (-0 is not 0; a NaN is its payload). */
static int same_d(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static void same_values(const scn_scenario *a, const scn_scenario *b) {
#define SAME(cond)                                   \
  do {                                               \
    if (!(cond)) fail("round trip changed", #cond);  \
  } while (0)
  SAME(!strcmp(a->name, b->name) && a->seed == b->seed && same_d(a->duration_s, b->duration_s));
  SAME(a->physics_hz == b->physics_hz && a->control_hz == b->control_hz);
  SAME(a->command_latency_ticks == b->command_latency_ticks && a->orbit == b->orbit);
  SAME(same_d(a->altitude_km, b->altitude_km) && a->navigation == b->navigation);
  SAME(same_d(a->vehicle.bus_mass_kg, b->vehicle.bus_mass_kg) && same_d(a->vehicle.ehs_mass_kg, b->vehicle.ehs_mass_kg));
  SAME(same_d(a->vehicle.thrust_max_N, b->vehicle.thrust_max_N) &&
       same_d(a->vehicle.torque_max_Nm, b->vehicle.torque_max_Nm));
  SAME(same_d(a->vehicle.wheel_capacity_Nms, b->vehicle.wheel_capacity_Nms) && same_d(a->vehicle.isp_s, b->vehicle.isp_s));
  SAME(same_d(a->vehicle.j1_force_limit_N, b->vehicle.j1_force_limit_N) &&
       same_d(a->vehicle.joint_torque_limit_Nm, b->vehicle.joint_torque_limit_Nm));
  SAME(same_d(a->timeouts.startup_s, b->timeouts.startup_s) && same_d(a->timeouts.tick_s, b->timeouts.tick_s) &&
       same_d(a->timeouts.liveliness_s, b->timeouts.liveliness_s));
  SAME(a->success_all_tasks_done == b->success_all_tasks_done);
  SAME(a->n_agents == b->n_agents && a->n_tasks == b->n_tasks && a->n_faults == b->n_faults);
  for (size_t i = 0; i < a->n_agents; i++) {
    const scn_agent *x = &a->agents[i], *y = &b->agents[i];
    SAME(x->id == y->id && x->ehs_ports == y->ehs_ports && x->free_drift == y->free_drift &&
         x->bus_passive == y->bus_passive);
    for (int k = 0; k < 6; k++) SAME(same_d(x->pose[k], y->pose[k]));
    for (int k = 0; k < 3; k++)
      SAME(same_d(x->velocity[k], y->velocity[k]) && same_d(x->angular_velocity[k], y->angular_velocity[k]));
  }
  for (size_t i = 0; i < a->n_tasks; i++)
    SAME(same_d(a->tasks[i].t_s, b->tasks[i].t_s) && a->tasks[i].agent == b->tasks[i].agent &&
         a->tasks[i].kind == b->tasks[i].kind);
  for (size_t i = 0; i < a->n_faults; i++) {
    const scn_fault *x = &a->faults[i], *y = &b->faults[i];
    SAME(!strcmp(x->name, y->name) && same_d(x->t_s, y->t_s) && x->kind == y->kind && x->agent == y->agent);
    SAME(same_d(x->duration_s, y->duration_s) && same_d(x->restart_after_s, y->restart_after_s));
    SAME(x->topic == y->topic && same_d(x->rate, y->rate) && x->ticks == y->ticks && x->sensor == y->sensor);
    SAME(x->port == y->port && x->mode == y->mode && x->actuator == y->actuator && x->axis == y->axis);
    SAME(x->n_value == y->n_value && same_d(x->inhibit_s, y->inhibit_s));
    for (int k = 0; k < x->n_value && k < 3; k++) SAME(same_d(x->value[k], y->value[k]));
  }
#undef SAME
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  const scn_err r = scn_parse(&s, (const char *)data, size, ORIGIN, err);
  if (r != SCN_OK) {
    if (r == SCN_ENOMEM) return 0;
    check_error_line(err);
    return 0;
  }
  char rerr[SCN_ERR_LEN];
  (void)scn_check_runnable(&s, ORIGIN, rerr);
  char *y = scn_emit(&s);
  if (!y) fail("scn_emit", "returned NULL");
  scn_scenario back;
  if (scn_parse(&back, y, strlen(y), ORIGIN, err) != SCN_OK) {
    fprintf(stderr, "%s\n--- emitted text:\n%s\n", err, y);
    fail("the emitted scenario does not parse", err);
  }
  same_values(&s, &back);
  char *y2 = scn_emit(&back);
  if (!y2) fail("scn_emit", "returned NULL");
  if (strcmp(y, y2) != 0) {
    fprintf(stderr, "--- first emit:\n%s\n--- second emit:\n%s\n", y, y2);
    fail("scn_parse(scn_emit(s)) does not reproduce s", "the two emits differ");
  }
  free(y2);
  free(y);
  scn_free(&back);
  scn_free(&s);
  return 0;
}
