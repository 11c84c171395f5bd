/* bench_roundtrip — the bare DDS round trip that the lockstep tick is
 * measured against (deploy/bench.sh): one "world" publishes a Sensors
 * sample per agent, N agent processes answer each with a Command, the
 * world waits for all N, repeat.  Same topics, QoS and configuration as
 * swarmdock (sd_dds), no physics, no GNC, no recording.
 *
 *   bench_roundtrip --agents N --rounds R [--domain D]
 * Prints: agents, rounds, median and p90 round trip [us].
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sd_dds.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int pong(uint32_t domain, const char *tag, int32_t id) {
  sdd_ctx d;
  char why[256];
  if (sdd_open(&d, domain, tag, why, sizeof why) < 0) return 3;
  dds_entity_t rd = sdd_sensors_reader(&d, id);
  dds_entity_t wr = sdd_writer(&d, SDD_COMMAND);
  dds_entity_t ws = dds_create_waitset(d.participant);
  dds_entity_t rc = dds_create_readcondition(rd, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, rc);
  int64_t last = -2;
  for (;;) {
    if (last == -2) {
      swarm_Command hello = {.agent = id, .tick = -1};
      dds_write(wr, &hello);
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    void *buf[4] = {NULL};
    dds_sample_info_t si[4];
    int n = dds_take(rd, buf, si, 4, 4);
    int stop = 0;
    for (int i = 0; i < n; i++) {
      const swarm_Sensors *s = buf[i];
      if (!si[i].valid_data || s->run_state) {
        stop = 1;
        continue;
      }
      if (s->tick <= last) continue;
      last = s->tick;
      swarm_Command c = {.agent = id, .tick = s->tick, .t_ns = s->t_ns};
      dds_write(wr, &c);
    }
    if (n > 0) dds_return_loan(rd, buf, n);
    if (stop) break;
  }
  sdd_close(&d);
  return 0;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  int n = 1, rounds = 2000;
  uint32_t domain = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--agents")) n = atoi(argv[i + 1]);
    else if (!strcmp(argv[i], "--rounds")) rounds = atoi(argv[i + 1]);
    else if (!strcmp(argv[i], "--domain")) domain = (uint32_t)atoi(argv[i + 1]);
    else {
      fprintf(stderr, "bench_roundtrip: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (n < 1 || rounds < 10) {
    fprintf(stderr, "bench_roundtrip: --agents >= 1, --rounds >= 10\n");
    return 2;
  }
  char tag[SDD_TAG_LEN];
  snprintf(tag, sizeof tag, "rt-%d", (int)getpid());
  pid_t *kids = calloc((size_t)n, sizeof *kids);
  for (int i = 0; i < n; i++) {
    kids[i] = fork();
    if (kids[i] == 0) _exit(pong(domain, tag, i + 1));
  }
  sdd_ctx d;
  char why[256];
  if (sdd_open(&d, domain, tag, why, sizeof why) < 0) {
    fprintf(stderr, "bench_roundtrip: %s\n", why);
    return 3;
  }
  dds_entity_t *wr = calloc((size_t)n, sizeof *wr);
  for (int i = 0; i < n; i++) wr[i] = sdd_sensors_writer(&d, i + 1);
  dds_entity_t rd = sdd_reader(&d, SDD_COMMAND);
  dds_entity_t ws = dds_create_waitset(d.participant);
  dds_entity_t rc = dds_create_readcondition(rd, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, rc);
  int64_t *got = calloc((size_t)n, sizeof *got);
  for (int i = 0; i < n; i++) got[i] = -2;
  /* join: a hello from everyone */
  for (int joined = 0; joined < n;) {
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    void *buf[64] = {NULL};
    dds_sample_info_t si[64];
    int k;
    while ((k = dds_take(rd, buf, si, 64, 64)) > 0) {
      for (int i = 0; i < k; i++) {
        const swarm_Command *c = buf[i];
        if (si[i].valid_data && c->agent >= 1 && c->agent <= n && got[c->agent - 1] == -2) {
          got[c->agent - 1] = -1;
          joined++;
        }
      }
      dds_return_loan(rd, buf, k);
    }
  }
  double *rt = calloc((size_t)rounds, sizeof *rt);
  for (int r = 0; r < rounds; r++) {
    double t0 = now_s();
    for (int i = 0; i < n; i++) {
      swarm_Sensors s;
      memset(&s, 0, sizeof s);
      s.agent = i + 1;
      s.tick = r;
      dds_write(wr[i], &s);
    }
    int have = 0;
    while (have < n) {
      dds_waitset_wait(ws, NULL, 0, DDS_SECS(10));
      void *buf[64] = {NULL};
      dds_sample_info_t si[64];
      int k;
      while ((k = dds_take(rd, buf, si, 64, 64)) > 0) {
        for (int i = 0; i < k; i++) {
          const swarm_Command *c = buf[i];
          if (si[i].valid_data && c->tick == r && c->agent >= 1 && c->agent <= n && got[c->agent - 1] < r) {
            got[c->agent - 1] = r;
            have++;
          }
        }
        dds_return_loan(rd, buf, k);
      }
    }
    rt[r] = (now_s() - t0) * 1e6;
  }
  for (int i = 0; i < n; i++) {
    swarm_Sensors s;
    memset(&s, 0, sizeof s);
    s.agent = i + 1;
    s.tick = rounds;
    s.run_state = swarm_RUN_ENDED;
    dds_write(wr[i], &s);
    dds_wait_for_acks(wr[i], DDS_SECS(5));
  }
  for (int i = 0; i < n; i++) waitpid(kids[i], NULL, 0);
  qsort(rt, (size_t)rounds, sizeof *rt, cmp);
  printf("agents %d rounds %d median_us %.1f p90_us %.1f\n", n, rounds, rt[rounds / 2], rt[rounds * 9 / 10]);
  sdd_close(&d);
  free(rt);
  free(got);
  free(wr);
  free(kids);
  return 0;
}
