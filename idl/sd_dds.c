/* sd_dds.c — topics, QoS and configuration of the swarmdock wire contract. */
#include "sd_dds.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct topic_desc {
  const char *name;
  const dds_topic_descriptor_t *desc;
  enum { H_LAST1, H_ALL, H_RECORDED } history; /* H_RECORDED: writers keep the last
                                                   SDD_RECORDED_DEPTH per instance (a
                                                   recorder behind by less gets every
                                                   sample; one stuck reader can never
                                                   block the writer), readers the last
                                                   one (sdd_recorder_reader: all) */
  int transient_local;
  int lease; /* liveliness lease on writers */
} topic_desc;

/* The topic table (docs/architecture.md, "Topics"). */
static const topic_desc topics[SDD_N_TOPICS] = {
  [SDD_SCENARIO] = {"swarmdock/Scenario", &swarm_Scenario_desc, H_LAST1, 1, 0},
  [SDD_PLAN] = {"swarmdock/Plan", &swarm_Plan_desc, H_LAST1, 1, 0},
  [SDD_SENSORS] = {"swarmdock/Sensors", &swarm_Sensors_desc, H_LAST1, 1, 0},
  [SDD_COMMAND] = {"swarmdock/Command", &swarm_Command_desc, H_LAST1, 0, 1},
  [SDD_AGENT_STATUS] = {"swarmdock/AgentStatus", &swarm_AgentStatus_desc, H_RECORDED, 0, 1},
  [SDD_TRUTH] = {"swarmdock/Truth", &swarm_Truth_desc, H_ALL, 0, 0},
  [SDD_EVENT] = {"swarmdock/Event", &swarm_Event_desc, H_ALL, 0, 0},
  [SDD_LINK] = {"swarmdock/Link", &swarm_Link_desc, H_LAST1, 1, 0},
};

const char *sdd_topic_name(sdd_topic_id t) { return topics[t].name; }

/* Loopback only, unicast discovery, up to 120 participants per host (the
 * default index limit of 9 and index `none` without multicast both break
 * discovery: docs/physics.md, "Cyclone DDS pitfalls the code relies on"). */
static const char config_fmt[] =
  "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\">"
  "<General><Interfaces><NetworkInterface name=\"lo\" multicast=\"false\"/></Interfaces>"
  "<AllowMulticast>false</AllowMulticast></General>"
  "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
  "<MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>"
  "<Peers><Peer address=\"127.0.0.1\"/></Peers>%s</Discovery>"
  "</Domain></CycloneDDS>";

static int tag_ok(const char *tag) {
  for (const char *p = tag; *p; p++) {
    char ch = *p;
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
          ch == '-' || ch == '_' || ch == '.'))
      return 0;
  }
  return strlen(tag) < SDD_TAG_LEN;
}

int sdd_open(sdd_ctx *c, uint32_t domain, const char *tag, char *why, size_t why_len) {
  memset(c, 0, sizeof *c);
  c->liveliness_s = 1.0;
  if (domain > 232) {
    snprintf(why, why_len, "--domain: expected 0..232, got %u", domain);
    return DDS_RETCODE_BAD_PARAMETER;
  }
  if (!tag_ok(tag)) {
    snprintf(why, why_len, "--tag: expected [A-Za-z0-9_.-], under %d characters", SDD_TAG_LEN);
    return DDS_RETCODE_BAD_PARAMETER;
  }
  const char *uri = getenv("CYCLONEDDS_URI");
  dds_entity_t dom = 0;
  if (uri == NULL || uri[0] == '\0' || tag[0] != '\0') {
    /* A tag is part of the configuration: with CYCLONEDDS_URI set too, the
     * user's files come first and our inline tag last (comma-separated
     * configurations are merged in order). */
    char tagxml[SDD_TAG_LEN + 32] = "";
    if (tag[0] != '\0') snprintf(tagxml, sizeof tagxml, "<Tag>%s</Tag>", tag);
    char cfg[2048];
    if (uri != NULL && uri[0] != '\0')
      snprintf(cfg, sizeof cfg, "%s,<Discovery>%s</Discovery>", uri, tagxml);
    else
      snprintf(cfg, sizeof cfg, config_fmt, tagxml);
    dom = dds_create_domain((dds_domainid_t)domain, cfg);
    if (dom < 0) {
      snprintf(why, why_len, "dds_create_domain(%u): %s", domain, dds_strretcode(dom));
      return dom;
    }
  }
  c->participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (c->participant < 0) {
    int r = c->participant;
    snprintf(why, why_len, "dds_create_participant(%u): %s", domain, dds_strretcode(r));
    if (dom > 0) dds_delete(dom);
    c->participant = 0;
    return r;
  }
  for (int t = 0; t < SDD_N_TOPICS; t++) {
    c->topic[t] = dds_create_topic(c->participant, topics[t].desc, topics[t].name, NULL, NULL);
    if (c->topic[t] < 0) {
      int r = c->topic[t];
      snprintf(why, why_len, "dds_create_topic(%s): %s", topics[t].name, dds_strretcode(r));
      sdd_close(c);
      return r;
    }
  }
  return 0;
}

void sdd_close(sdd_ctx *c) {
  if (c->participant > 0) {
    /* Deleting the domain handle (the participant's parent) also works when
     * the domain was implicit. */
    dds_entity_t dom = dds_get_parent(c->participant);
    dds_delete(c->participant);
    if (dom > 0) dds_delete(dom);
  }
  c->participant = 0;
}

static dds_qos_t *make_qos(const topic_desc *d, int writer, int recorder, double lease_s) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  if (d->history == H_ALL || (d->history == H_RECORDED && recorder)) {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(q, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else if (d->history == H_RECORDED && writer) {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, SDD_RECORDED_DEPTH);
  } else {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  }
  dds_qset_durability(q, d->transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (d->lease && writer)
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, (dds_duration_t)(lease_s * 1e9));
  /* An unregistered instance reads as NOT_ALIVE_NO_WRITERS, not DISPOSED
   * (docs/physics.md, "Cyclone DDS pitfalls the code relies on"), so a
   * graceful exit and a death look alike to readers. */
  if (writer) dds_qset_writer_data_lifecycle(q, false);
  return q;
}

/* A reader or writer of topic t under `parent` (participant, publisher or
 * subscriber) with the contract QoS. */
static dds_entity_t endpoint(const sdd_ctx *c, dds_entity_t parent, sdd_topic_id t, int writer, int recorder) {
  dds_qos_t *q = make_qos(&topics[t], writer, recorder, c->liveliness_s);
  dds_entity_t e = writer ? dds_create_writer(parent, c->topic[t], q, NULL)
                          : dds_create_reader(parent, c->topic[t], q, NULL);
  dds_delete_qos(q);
  return e;
}

dds_entity_t sdd_writer(const sdd_ctx *c, sdd_topic_id t) { return endpoint(c, c->participant, t, 1, 0); }

dds_entity_t sdd_reader(const sdd_ctx *c, sdd_topic_id t) { return endpoint(c, c->participant, t, 0, 0); }

dds_entity_t sdd_recorder_reader(const sdd_ctx *c, sdd_topic_id t) { return endpoint(c, c->participant, t, 0, 1); }

/* Sensors endpoint in agent `agent`'s partition (0: all agents). */
static dds_entity_t sensors_endpoint(const sdd_ctx *c, int32_t agent, int writer) {
  char part[48];
  if (agent > 0)
    snprintf(part, sizeof part, "swarmdock.agent.%d", agent);
  else
    snprintf(part, sizeof part, "swarmdock.agent.*");
  dds_qos_t *pq = dds_create_qos();
  dds_qset_partition1(pq, part);
  dds_entity_t parent = writer ? dds_create_publisher(c->participant, pq, NULL)
                               : dds_create_subscriber(c->participant, pq, NULL);
  dds_delete_qos(pq);
  return parent < 0 ? parent : endpoint(c, parent, SDD_SENSORS, writer, 0);
}

dds_entity_t sdd_sensors_writer(const sdd_ctx *c, int32_t agent) { return sensors_endpoint(c, agent, 1); }

dds_entity_t sdd_sensors_reader(const sdd_ctx *c, int32_t agent) { return sensors_endpoint(c, agent, 0); }

volatile sig_atomic_t sdd_stop;

static void on_stop_signal(int sig) {
  (void)sig;
  sdd_stop = 1;
}

void sdd_catch_stop(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
}

double sdd_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

uint32_t sdd_wait_matched_readers(dds_entity_t wr, uint32_t n, double timeout_s) {
  dds_publication_matched_status_t st;
  const double t0 = sdd_now_s();
  for (;;) {
    if (dds_get_publication_matched_status(wr, &st) < 0) return 0;
    if (st.current_count >= n) return st.current_count;
    if (sdd_now_s() - t0 >= timeout_s || sdd_stop) return st.current_count;
    dds_sleepfor(DDS_MSECS(5));
  }
}

int sdd_event(dds_entity_t wr, int64_t tick, int64_t t_ns, const char *kind, int32_t agent,
              const char *detail) {
  return sdd_event_pair(wr, tick, t_ns, kind, agent, -1, 0, -1, detail);
}

int sdd_event_pair(dds_entity_t wr, int64_t tick, int64_t t_ns, const char *kind, int32_t agent,
                   int32_t port, int32_t peer_agent, int32_t peer_port, const char *detail) {
  swarm_Event e;
  memset(&e, 0, sizeof e);
  e.tick = tick;
  e.t_ns = t_ns;
  e.kind = (char *)kind;
  e.agent = agent;
  e.port = port;
  e.peer_agent = peer_agent;
  e.peer_port = peer_port;
  e.detail = (char *)(detail ? detail : "");
  e.mode_from = swarm_MODE_NONE;
  e.mode_to = swarm_MODE_NONE;
  return dds_write(wr, &e);
}

int sdd_event_mode(dds_entity_t wr, int64_t tick, int64_t t_ns, int32_t agent, int32_t mode_from,
                   int32_t mode_to, const char *detail) {
  swarm_Event e;
  memset(&e, 0, sizeof e);
  e.tick = tick;
  e.t_ns = t_ns;
  e.kind = (char *)"mode_change";
  e.agent = agent;
  e.port = -1;
  e.peer_agent = 0;
  e.peer_port = -1;
  e.detail = (char *)(detail ? detail : "");
  e.mode_from = mode_from;
  e.mode_to = mode_to;
  return dds_write(wr, &e);
}
