/* sd_dds.h — the one place where topic names, QoS and the DDS configuration
 * of swarmdock are decided (docs/architecture.md, "Topics" and "DDS
 * configuration").  Every process uses it.
 *
 * Configuration: unless CYCLONEDDS_URI is set, each participant's domain is
 * created with the loopback-only configuration below (unicast to 127.0.0.1,
 * participant index auto up to 120 per host, no multicast).  A discovery tag
 * (may be empty) keeps parallel runs on one domain apart: peers with another
 * tag never match.
 */
#ifndef SD_DDS_H
#define SD_DDS_H

#include <dds/dds.h>
#include <signal.h>

#include "swarm.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SDD_TAG_LEN 64

typedef enum sdd_topic_id {
  SDD_SCENARIO = 0,
  SDD_PLAN,
  SDD_SENSORS,
  SDD_COMMAND,
  SDD_AGENT_STATUS,
  SDD_TRUTH,
  SDD_EVENT,
  SDD_LINK,
  SDD_N_TOPICS
} sdd_topic_id;

typedef struct sdd_ctx {
  dds_entity_t participant;
  dds_entity_t topic[SDD_N_TOPICS];
  double liveliness_s;     /* lease of Command / AgentStatus writers */
} sdd_ctx;

/* Create the participant on `domain` (0..232) with discovery tag `tag`
 * ("" for none) and all topics.  Returns 0 or a negative DDS return code;
 * `why` gets one line on failure. */
int sdd_open(sdd_ctx *c, uint32_t domain, const char *tag, char *why, size_t why_len);
/* Deletes the participant and everything in it. */
void sdd_close(sdd_ctx *c);

/* Reader / writer of a topic with the contract QoS.  Liveliness lease is
 * c->liveliness_s (default 1 s) on Command and AgentStatus writers. */
dds_entity_t sdd_writer(const sdd_ctx *c, sdd_topic_id t);
dds_entity_t sdd_reader(const sdd_ctx *c, sdd_topic_id t);
/* A reader that keeps every sample (keep-all, unlimited): the recorder's, of
 * Truth, Event and AgentStatus (whose writers keep the last
 * SDD_RECORDED_DEPTH per agent for it; other AgentStatus readers keep the
 * last one). */
#define SDD_RECORDED_DEPTH 100 /* 10 s of control ticks at 10 Hz, ~60 kB per agent: below
                                   Cyclone's unacknowledged-data watermark, so a stuck
                                   reader never blocks an agent */
dds_entity_t sdd_recorder_reader(const sdd_ctx *c, sdd_topic_id t);
const char *sdd_topic_name(sdd_topic_id t);

/* Sensors of agent `agent` travel in that agent's own partition
 * ("swarmdock.agent.<id>"), so each sample goes to its one agent and not to
 * all N (no N^2 fan-out per tick).  Topic, type, key and QoS are those of
 * the contract; a reader that wants every agent's Sensors uses agent 0
 * (partition "swarmdock.agent.*"). */
dds_entity_t sdd_sensors_writer(const sdd_ctx *c, int32_t agent);
dds_entity_t sdd_sensors_reader(const sdd_ctx *c, int32_t agent);

/* Wait until writer `wr` matches at least `n` readers, or timeout.
 * Returns the number matched. */
uint32_t sdd_wait_matched_readers(dds_entity_t wr, uint32_t n, double timeout_s);

/* Process plumbing shared by the three mains.  sdd_stop is set by SIGINT
 * and SIGTERM once sdd_catch_stop() ran (the handler only sets the flag:
 * DDS calls are not async-signal-safe, so every wait is sliced short). */
extern volatile sig_atomic_t sdd_stop;
void sdd_catch_stop(void);
double sdd_now_s(void); /* [s] monotonic wall clock */

/* Publish one Event (kind, detail copied; mode_from / mode_to MODE_NONE). */
int sdd_event(dds_entity_t wr, int64_t tick, int64_t t_ns, const char *kind, int32_t agent,
              const char *detail);
/* The same with the EHS port and a peer (capture, latch, collision, ...):
 * port / peer_port -1 and peer_agent 0 for none. */
int sdd_event_pair(dds_entity_t wr, int64_t tick, int64_t t_ns, const char *kind, int32_t agent,
                   int32_t port, int32_t peer_agent, int32_t peer_port, const char *detail);
/* A mode_change of the agent's guidance mode: from, to are MODE_* codes. */
int sdd_event_mode(dds_entity_t wr, int64_t tick, int64_t t_ns, int32_t agent, int32_t mode_from,
                   int32_t mode_to, const char *detail);

#ifdef __cplusplus
}
#endif
#endif
