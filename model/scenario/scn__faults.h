/* scn__faults.h — private to sd_scenario: the `faults:` section
 * (scn_faults.c), which scn_parse reads after the agents and checks once the
 * whole document is known (navigation may come after faults in the file). */
#ifndef SD_SCN__FAULTS_H
#define SD_SCN__FAULTS_H

#include "scenario.h"
#include "scn__yaml.h"

/* Source nodes of one fault, for the cross checks (NULL where the fault has
 * no such key). */
typedef struct scn_faults_nodes {
  const yaml_node_t *entry;      /* the fault's mapping */
  const yaml_node_t *t, *agent, *duration, *restart, *topic, *sensor, *port, *value, *inhibit;
} scn_faults_nodes;

/* Parse `faults:` (a sequence) into s->faults, s->n_faults: each entry's
 * keys (those of its kind only), values, ranges and required keys.  *nodes
 * (calloc'd; the caller frees it, also on error) gets each fault's nodes. */
scn_err scn_faults_parse(scn_yaml *c, const yaml_node_t *n, scn_scenario *s, scn_faults_nodes **nodes);
/* The cross checks once the whole document is read, fault by fault in file
 * order: the agent exists, t before duration_s, durations of at least one
 * control tick, the port is one of the agent's, an actuator's stuck value
 * within the vehicle's limit, no navigation-sensor fault under navigation
 * truth, no fault of a disabled sensor, a process fault's agent back
 * before the run ends, a status fault only with the Link, no overlap with an earlier fault of the same kind on the same
 * target. */
scn_err scn_faults_check(scn_yaml *c, const scn_scenario *s, const scn_faults_nodes *nodes);

#endif
