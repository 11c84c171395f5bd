/* wcodec.h — the world's one mapping between the wire (idl/swarm.idl) and
 * its modules: the wire codes (RUN_*, TARGET_*, CAM_*, the Event kinds)
 * and the samples it reads and writes (Command in; Sensors and Truth out).
 * No other file of the world names a wire code.
 */
#ifndef SD_WCODEC_H
#define SD_WCODEC_H

#include <stdint.h>

#include "roster.h"
#include "sample.h"
#include "sensors.h"
#include "swarm.h"
#include "wev.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sensors.run_state: RUN_ENDED once the run has ended, else RUN_RUNNING. */
uint8_t wcodec_run_state(int ended);
/* VisionTarget.kind of a sens_target_kind, VisionTarget.cam of a sensors.h
 * sens_cam; -1 for anything else. */
int32_t wcodec_target_kind(int32_t sens_kind);
int32_t wcodec_cam(int32_t cam);
/* Event.kind of an event. */
const char *wcodec_event_kind(wev_kind kind);

/* A Command's actuator requests and tasks_done. */
void wcodec_command(const swarm_Command *c, roster_cmd *cmd, int32_t *tasks_done);
/* A cubesat's Sensors sample of tick `tick`; vis holds its vision targets
 * (the sample points into it). */
void wcodec_sensors(swarm_Sensors *m, int32_t agent, int64_t tick, int64_t t_ns, int ended,
                   const sample_sens_out *s, swarm_VisionTarget vis[SENS_VISION_MAX]);
/* A Sensors sample that carries no measurement: every valid flag
 * (truth_valid included) and every value 0, latch_peer_port and tip_dist_m
 * -1 (none).  out 1: run_state RUN_OUT (a process fault took the agent
 * out: not answered); else RUN_RUNNING with dropped 1 (a drop fault took
 * the tick's measurements, or a delay has none to give yet). */
void wcodec_sensors_empty(swarm_Sensors *m, int32_t agent, int64_t tick, int64_t t_ns, int out);
/* A cubesat's Truth sample of tick `tick`. */
void wcodec_truth(swarm_Truth *m, int32_t agent, int64_t tick, int64_t t_ns, int live,
                 const sample_truth_out *t, uint64_t digest, double loop_wall_s, double physics_wall_s);

#ifdef __cplusplus
}
#endif
#endif
