/* scn__tasks.h — private to sd_scenario: the `tasks:` section (scn_tasks.c),
 * which scn_parse reads after the agents and checks once it knows them. */
#ifndef SD_SCN__TASKS_H
#define SD_SCN__TASKS_H

#include "scenario.h"
#include "scn__yaml.h"

/* Source nodes of one task, for the cross checks once the agents are
 * known (NULL where the task has no such key). */
typedef struct scn_tasks_nodes {
  const yaml_node_t *agent, *t;  /* t: the task's mapping when the key is left out */
  const yaml_node_t *port;       /* <action>.port of an EHS, magnet, capture or release task */
  const yaml_node_t *partner, *partner_port; /* capture */
  const char *action;            /* the action key: "goto", "ehs", ... */
} scn_tasks_nodes;

/* Parse `tasks:` (a sequence) into s->tasks, s->n_tasks; *nodes (calloc'd;
 * the caller frees it, also on error) gets each task's source nodes. */
scn_err scn_tasks_parse(scn_yaml *c, const yaml_node_t *n, scn_scenario *s, scn_tasks_nodes **nodes);
/* The cross checks once the agents are known, task by task: the agent
 * exists, the port is one of its ports, a capture's or dock's partner is
 * another agent with a port of opposite polarity, and each agent's tasks
 * start in order. */
scn_err scn_tasks_check(scn_yaml *c, const scn_scenario *s, const scn_tasks_nodes *nodes);

/* "KP: expected a port of agent N (0..M, it has ehs_ports: ...), got P" at
 * node: port `port` is not one of agent a's (tasks and faults). */
scn_err scn_bad_port(scn_yaml *c, const yaml_node_t *node, const char *kp, const scn_agent *a, int port);

#endif
