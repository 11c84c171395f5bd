/* The world's codec (world/wcodec.h) for what the faults add: a Sensors
 * sample without measurements (a drop: dropped 1, every valid flag 0; an
 * agent out: RUN_OUT) and the fault events' kinds. */
#include <string.h>

#include "sd_test.h"
#include "wcodec.h"

static void wcodec_empty_sensors(void) {
  sample_sens_out full;
  memset(&full, 0, sizeof full);
  full.truth_valid = 1;
  full.r_L[0] = 3.0;
  full.o.gnss.valid = 1;
  full.o.gyro.valid = 1;
  full.ehs_y_m[0] = 0.1;
  swarm_VisionTarget vis[SENS_VISION_MAX];
  swarm_Sensors m;
  wcodec_sensors(&m, 7, 12, 1200000000LL, 0, &full, vis);
  SD_CHECK(m.dropped == 0 && m.run_state == swarm_RUN_RUNNING && m.truth_valid == 1 && m.gnss_valid == 1);

  wcodec_sensors_empty(&m, 7, 12, 1200000000LL, 0);
  SD_CHECK(m.agent == 7 && m.tick == 12 && m.t_ns == 1200000000LL);
  SD_CHECK(m.dropped == 1 && m.run_state == swarm_RUN_RUNNING);
  SD_CHECK(m.truth_valid == 0 && m.gnss_valid == 0 && m.gyro_valid == 0 && m.star_valid == 0 &&
           m.mag_valid == 0 && m.vision._length == 0 && m.vision_dropped == 0);
  SD_CHECK(m.r_LVLH[0] == 0.0 && m.ehs_y_m[0] == 0.0);
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++)
    SD_CHECK(m.latched[p] == 0 && m.latch_peer[p] == 0 && m.latch_peer_port[p] == -1 && m.tip_dist_m[p] == -1.0);

  wcodec_sensors_empty(&m, 7, 13, 1300000000LL, 1);
  SD_CHECK(m.run_state == swarm_RUN_OUT && m.dropped == 0 && m.truth_valid == 0);
}

static void wcodec_fault_kinds(void) {
  SD_CHECK(strcmp(wcodec_event_kind(WEV_FAULT_INJECTED), "fault_injected") == 0);
  SD_CHECK(strcmp(wcodec_event_kind(WEV_FAULT_CLEARED), "fault_cleared") == 0);
  for (int k = 0; k < WEV_N_KINDS; k++) SD_CHECK(strcmp(wcodec_event_kind((wev_kind)k), "unknown") != 0);
}

SD_TEST_MAIN(SD_CASE(wcodec_empty_sensors), SD_CASE(wcodec_fault_kinds))
