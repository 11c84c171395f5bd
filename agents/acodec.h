/* acodec.h — the agent's one mapping between the wire (idl/swarm.idl: the
 * samples and their swarm_* codes) and its modules' own structs and enums
 * (fsw.h, tasks.h, guid.h, nav.h).  Every wire code the agent reads or
 * writes is named here and nowhere else in agents/.  No DDS calls: the
 * main takes and writes the samples. */
#ifndef SD_AGENT_CODEC_H
#define SD_AGENT_CODEC_H

#include <stddef.h>
#include <stdint.h>

#include "fsw.h"
#include "swarm.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ACODEC_ERRNO_MAP(X)                                                                    \
  X(ACODEC_OK, 0, "ok")                                                                        \
  X(ACODEC_EINVAL, -1, "invalid argument (null pointer)")                                      \
  X(ACODEC_ENOMEM, -2, "out of memory")                                                        \
  X(ACODEC_EKIND, -3, "a task of an unknown kind")                                             \
  X(ACODEC_EDOCKS, -4, "more dock tasks than a role holds (GD_MAX_DOCKS)")                     \
  X(ACODEC_EROLE, -5, "a formation role needs exactly one slot task and no other tasks than docks")

typedef enum acodec_err {
#define ACODEC_ENUM_(name, val, str) name = (val),
  ACODEC_ERRNO_MAP(ACODEC_ENUM_)
#undef ACODEC_ENUM_
} acodec_err;

/* Text of a return code; "unknown codec error" for anything else. */
const char *acodec_strerror(int err);

/* A Plan as the flight software takes it (fsw.h fsw_plan): the task list,
 * or a formation role (its slot and dock tasks). */
typedef struct acodec_plan {
  tsk_task *tasks;             /* owned (acodec_plan_free) */
  size_t n_tasks;
  int has_role;
  gd_role role;                /* role.id is the agent's */
  int32_t revision;            /* Plan.revision */
  int64_t effect_tick;         /* Plan.effect_tick */
  int structure_edges;         /* Plan.structure_edges */
  int32_t *members;            /* owned: Plan.members */
  size_t n_members;
  double (*member_slot_L)[3];  /* owned: Plan.member_slot_L, n_members of them (NULL: none given) */
} acodec_plan;

/* Decode agent `id`'s Plan.  0, or a negative acodec_err with one line in
 * why (nothing held then). */
int acodec_plan_decode(const swarm_Plan *m, int32_t id, acodec_plan *out, char *why, size_t why_len);
void acodec_plan_free(acodec_plan *p);
/* The fsw_plan view of a decoded plan (valid while it lives). */
fsw_plan acodec_plan_view(const acodec_plan *p);

/* A Sensors sample (vision: the first NAV_MAX_VISION targets). */
void acodec_sensors_decode(const swarm_Sensors *m, fsw_in *out);
/* The run has ended (Sensors.run_state: anything but running or out). */
int acodec_run_ended(const swarm_Sensors *m);
/* This agent is out by a scheduled process fault (RUN_OUT): not answered,
 * and not the first sample (a fresh process goes on saying hello). */
int acodec_run_out(const swarm_Sensors *m);
/* A partner's AgentStatus. */
void acodec_status_decode(const swarm_AgentStatus *m, fsw_peer_status *out);
/* The Command and AgentStatus answering Sensors tick / t_ns. */
void acodec_command_encode(int32_t agent, int64_t tick, int64_t t_ns, const fsw_command *c, swarm_Command *m);
void acodec_status_encode(int32_t agent, int64_t tick, int64_t t_ns, const fsw_status *s, swarm_AgentStatus *m);
/* The announcement before the first Sensors: Command and AgentStatus of
 * tick -1 (no task, identity attitude). */
void acodec_hello(int32_t agent, swarm_Command *c, swarm_AgentStatus *st);

/* Codes: AgentStatus.mode and Event.mode_from / mode_to; nav_tier; the
 * Event kind strings. */
int32_t acodec_mode(fsw_mode m);
fsw_mode acodec_mode_decode(int32_t wire);
int32_t acodec_nav_tier(nav_mode mode, nav_tier tier);
const char *acodec_event_kind(fsw_event_kind k);

#ifdef __cplusplus
}
#endif
#endif
