/* test_agent — a scripted stand-in for swarmdock-agent in multi-process
 * tests: it joins like an agent, answers every Sensors sample with a zero
 * command (after its AgentStatus of the tick, as every agent writes it:
 * the world waits for both), and can misbehave on purpose.
 *
 *   test_agent --id K [--domain D] [--tag T] [--sleep-ms M] [--nan-at-tick N]
 *              [--big-at-tick N] [--build-version V]
 * --sleep-ms     wall-clock pause before each answer (paces a lockstep run)
 * --nan-at-tick  answers tick N with a NaN force (must be rejected)
 * --big-at-tick  answers tick N with a torque 20x the limit (must be rejected)
 * --build-version  says hello as its own build but of version V (must be refused)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sd_build.h"
#include "sd_dds.h"

int main(int argc, char **argv) {
  int32_t id = 0;
  unsigned domain = 0;
  const char *tag = "";
  long sleep_ms = 0, nan_at = -1, big_at = -1;
  const char *build_version = NULL;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--id")) id = (int32_t)atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--domain")) domain = (unsigned)atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--tag")) tag = argv[i + 1];
    else if (!strcmp(argv[i], "--sleep-ms")) sleep_ms = atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--nan-at-tick")) nan_at = atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--big-at-tick")) big_at = atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--build-version")) build_version = argv[i + 1];
    else {
      fprintf(stderr, "test_agent: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (id <= 0) {
    fprintf(stderr, "test_agent: --id required\n");
    return 2;
  }
  sdd_ctx d;
  char why[256];
  if (sdd_open(&d, domain, tag, why, sizeof why) < 0) {
    fprintf(stderr, "test_agent: %s\n", why);
    return 3;
  }
  dds_entity_t rd = sdd_sensors_reader(&d, id);
  dds_entity_t wr = sdd_writer(&d, SDD_COMMAND);
  dds_entity_t wr_st = sdd_writer(&d, SDD_AGENT_STATUS);
  dds_entity_t ws = dds_create_waitset(d.participant);
  dds_entity_t rc = dds_create_readcondition(rd, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, rc);
  int64_t last = -1;
  int done = 0;
  while (!done) {
    if (last < 0) {
      swarm_Command hello = {.agent = id, .tick = -1};
      sd_build_id(hello.build, sizeof hello.build);
      if (build_version) { /* "version=X rest" -> "version=V rest" */
        char rest[sizeof hello.build];
        const char *sp = strchr(hello.build, ' ');
        snprintf(rest, sizeof rest, "%s", sp ? sp : "");
        if (snprintf(hello.build, sizeof hello.build, "version=%s%s", build_version, rest) >= (int)sizeof hello.build)
          fprintf(stderr, "test_agent: --build-version: the identity was cut\n");
      }
      swarm_AgentStatus hs = {.agent = id, .tick = -1, .task_index = -1, .q_est_LVLH_B = {1.0, 0.0, 0.0, 0.0}};
      dds_write(wr_st, &hs);
      dds_write(wr, &hello);
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(250));
    void *buf[4] = {NULL};
    dds_sample_info_t si[4];
    int n = dds_take(rd, buf, si, 4, 4);
    for (int i = 0; i < n; i++) {
      const swarm_Sensors *s = buf[i];
      if (!si[i].valid_data || s->run_state != swarm_RUN_RUNNING) {
        done = !si[i].valid_data ? si[i].instance_state != DDS_IST_ALIVE : 1;
        continue;
      }
      if (s->tick <= last) continue;
      last = s->tick;
      if (sleep_ms > 0) dds_sleepfor(DDS_MSECS(sleep_ms));
      swarm_AgentStatus st;
      memset(&st, 0, sizeof st);
      st.agent = id;
      st.tick = s->tick;
      st.t_ns = s->t_ns;
      st.task_index = -1;
      st.q_est_LVLH_B[0] = 1.0;
      dds_write(wr_st, &st);
      swarm_Command c;
      memset(&c, 0, sizeof c);
      c.agent = id;
      c.tick = s->tick;
      c.t_ns = s->t_ns;
      if (s->tick == nan_at) c.force_B[1] = NAN;
      if (s->tick == big_at) c.torque_B[2] = 4.0;
      dds_write(wr, &c);
    }
    if (n > 0) dds_return_loan(rd, buf, n);
  }
  sdd_close(&d);
  return 0;
}
