/* scenario.c — the scenario file's sections (scenario.h): defaults, the
 * section parsers on the typed reader (scn__yaml.h), scn_parse, scn_load.
 *
 * The walk is driven by the schema, never by the input: it goes at most four
 * mappings deep, so deep or cyclic input cannot make it recurse.
 *
 * Order of checks (which error is reported when there are several): the keys
 * of a mapping first (unknown, duplicate, non-scalar), then its values in
 * schema order, then missing required keys, then the cross-field checks
 * (physics_hz vs control_hz, task agents, EHS ports of the task's agent,
 * task order, then the faults' checks: scn_faults.c).
 */
#include "scenario.h"
#include "scn__faults.h"
#include "scn__names.h"
#include "scn__tasks.h"
#include "scn__yaml.h"

#include "orbit.h"   /* ORBIT_ALT_MIN_KM, ORBIT_ALT_MAX_KM */
#include "sensors.h" /* the `sensors:` names and ranges */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- defaults (docs/scenario.md, paper Table I) ------------------------- */

void scn_vehicle_defaults(veh_params *v) {
  memset(v, 0, sizeof *v);
  v->bus_mass_kg = 27.7;
  v->bus_size_m[0] = 0.2463;
  v->bus_size_m[1] = 0.2463;
  v->bus_size_m[2] = 0.454;
  v->ehs_mass_kg = 2.41;
  v->ehs_box_m[0] = 0.200;
  v->ehs_box_m[1] = 0.12251;
  v->ehs_box_m[2] = 0.44454;
  v->thrust_max_N = 0.1;
  v->torque_max_Nm = 0.2;
  v->wheel_capacity_Nms = 0.5;
  v->isp_s = 65.0;
  v->j1_force_limit_N = 20.0;
  v->joint_torque_limit_Nm = 0.2;
}

void scn_defaults(scn_scenario *s) {
  memset(s, 0, sizeof *s);
  s->seed = 0;
  s->duration_s = 0.0; /* required: no default */
  s->physics_hz = 200;
  s->control_hz = 10;
  s->command_latency_ticks = 1;
  s->orbit = SCN_ORBIT_NONE;
  s->altitude_km = 500.0;
  s->navigation = SCN_NAV_ESTIMATED;
  scn_vehicle_defaults(&s->vehicle);
  s->formation.kind = SCN_FORMATION_NONE;
  s->formation.rings = 1;
  s->formation.spacing_m = 10.0;
  s->formation.transit_s = 400.0;
  s->formation.deploy_s = 150.0;
  s->formation.capture_timeout_s = 120.0;
  s->formation.standoff_m = 0.07;
  s->formation.grace_s = 60.0;
  s->formation.contact_m = 1.0;
  s->formation.keep = true;
  s->timeouts.startup_s = 60.0;
  s->timeouts.tick_s = 10.0;
  s->timeouts.liveliness_s = 1.0;
  s->n_agents = 0;
  s->agents = NULL;
  s->n_tasks = 0;
  s->tasks = NULL;
  s->success_all_tasks_done = true;
}

static void agent_defaults(scn_agent *a) {
  memset(a, 0, sizeof *a);
  a->ehs_ports = VEH_MAX_EHS_PORTS;
  a->free_drift = false;
  a->bus_passive = false;
}

/* ---- spellings (scn__names.h) ---------------------------------------------- */

const char *const scn_dock_type_names[3] = {"tree-child", "tree-parent", "closing"};
const char *const scn_formation_kind_names[3] = {"none", "hexagon-ring", "honeycomb"};
const char *const scn_plane_names[3] = {"xy", "yz", "xz"};
const char *const scn_ehs_ctrl_names[3] = {"pid", "gain-scheduled", "mpc"};
const scn_ehs_ctrl scn_ehs_ctrl_kinds[3] = {SCN_EHS_PID, SCN_EHS_GAIN_SCHEDULED, SCN_EHS_MPC};

const char *scn_ehs_ctrl_name(scn_ehs_ctrl k) {
  for (size_t i = 0; i < sizeof scn_ehs_ctrl_kinds / sizeof scn_ehs_ctrl_kinds[0]; i++)
    if (scn_ehs_ctrl_kinds[i] == k) return scn_ehs_ctrl_names[i];
  return scn_ehs_ctrl_names[1]; /* not reached for a valid struct */
}

void scn_free(scn_scenario *s) {
  if (s == NULL) return;
  free(s->agents);
  free(s->tasks);
  free(s->faults);
  s->agents = NULL;
  s->tasks = NULL;
  s->faults = NULL;
  s->n_agents = 0;
  s->n_tasks = 0;
  s->n_faults = 0;
}

/* ---- faults: ticks and names ---------------------------------------------- */

_Static_assert((int)SCN_FMODE_BIAS == (int)SENS_FAULT_BIAS && (int)SCN_FMODE_NOISE == (int)SENS_FAULT_NOISE &&
                   (int)SCN_FMODE_STUCK == (int)SENS_FAULT_STUCK &&
                   (int)SCN_FMODE_DROPOUT == (int)SENS_FAULT_DROPOUT,
               "the sensor fault modes are sens_fault_mode's");

/* The first tick k with k / hz >= t_s, exact for t_s a multiple of 1/hz
 * written in decimal (1e-9 s of slack against the rounding of t_s * hz). */
static int64_t tick_at_or_after(double t_s, uint32_t hz) {
  return (int64_t)ceil(t_s * (double)hz - 1e-9 * (double)hz);
}

int64_t scn_fault_start_tick(const scn_scenario *s, const scn_fault *f) {
  return tick_at_or_after(f->t_s, s->control_hz);
}

int64_t scn_fault_end_tick(const scn_scenario *s, const scn_fault *f) {
  if (f->kind == SCN_FAULT_RELEASE) { /* it lasts as long as its inhibit, at least a tick */
    const int64_t d = llround(f->inhibit_s * (double)s->control_hz);
    return scn_fault_start_tick(s, f) + (d > 0 ? d : 1);
  }
  const double d = f->kind == SCN_FAULT_KILL ? f->restart_after_s : f->duration_s;
  if (d < 0) return -1;
  return scn_fault_start_tick(s, f) + llround(d * (double)s->control_hz);
}

bool scn_link_on(const scn_scenario *s) {
  if (s->navigation == SCN_NAV_ESTIMATED || s->formation.kind != SCN_FORMATION_NONE) return true;
  for (size_t i = 0; i < s->n_tasks; i++)
    if (s->tasks[i].kind == SCN_TASK_SLOT) return true;
  return false;
}

static const char *name_at(const char *const *names, size_t n, int i) {
  return i >= 0 && (size_t)i < n ? names[i] : NULL;
}

const char *scn_fault_kind_name(int kind) {
  static const char *const n[] = {"kill",   "hang",     "drop",   "delay",
                                  "sensor", "actuator", "magnet", "release"};
  return name_at(n, sizeof n / sizeof n[0], kind);
}

const char *scn_fault_topic_name(int topic) {
  static const char *const n[] = {"command", "sensors", "status"};
  return name_at(n, sizeof n / sizeof n[0], topic);
}

const char *scn_fault_actuator_name(int actuator) {
  static const char *const n[] = {"thruster", "wheel", "ehs_j1", "ehs_j2", "ehs_j3"};
  return name_at(n, sizeof n / sizeof n[0], actuator);
}

const char *scn_fault_mode_name(int mode) {
  static const char *const n[] = {"none", "bias", "noise", "stuck",
                                  "dropout", "dead", "weak", "stuck_on"};
  return name_at(n, sizeof n / sizeof n[0], mode);
}

const char *scn_strerror(int err) {
  switch (err) {
#define SCN_STR_(name, val, str) \
  case (val):                    \
    return (str);
    SCN_ERRNO_MAP(SCN_STR_)
#undef SCN_STR_
  default:
    return "unknown scenario error";
  }
}

const scn_agent *scn_find_agent(const scn_scenario *s, int32_t id) {
  size_t i = scn_agent_index(s, id);
  return i < s->n_agents ? &s->agents[i] : NULL;
}

int scn_is_spare(const scn_scenario *s, int32_t id) {
  if (s == NULL || s->formation.kind == SCN_FORMATION_NONE) return 0;
  for (size_t i = 0; i < s->formation.n_spares; i++)
    if (s->formation.spares[i] == id) return 1;
  return 0;
}

size_t scn_agent_index(const scn_scenario *s, int32_t id) {
  /* Linear: a hand-built struct need not be sorted, and swarms are small. */
  for (size_t i = 0; i < s->n_agents; i++)
    if (s->agents[i].id == id) return i;
  return s->n_agents;
}

size_t scn_count_tasks(const scn_scenario *s, int32_t agent) {
  size_t n = 0;
  for (size_t i = 0; i < s->n_tasks; i++)
    if (s->tasks[i].agent == agent) n++;
  return n;
}

/* ---- sections ------------------------------------------------------------ */

static scn_err parse_name(scn_yaml *c, const yaml_node_t *n, char out[SCN_NAME_LEN]) {
  char got[SCN_YAML_GOT_LEN];
  const char *want = "expected a name of 1 to 63 characters from A-Z a-z 0-9 _ . -";
  if (n->type != YAML_SCALAR_NODE || scn_yaml_is_null(n)) return FAIL(c, n, "name", "%s, got %s", want, GOT(n, got));
  size_t len = n->data.scalar.length;
  const unsigned char *t = n->data.scalar.value;
  bool ok = len > 0 && len < SCN_NAME_LEN;
  for (size_t i = 0; ok && i < len; i++) {
    unsigned char ch = t[i];
    ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
         ch == '_' || ch == '.' || ch == '-';
  }
  if (!ok) return FAIL(c, n, "name", "%s, got %s", want, GOT(n, got));
  memcpy(out, t, len);
  out[len] = '\0';
  return SCN_OK;
}

static scn_err parse_orbit(scn_yaml *c, const yaml_node_t *n, scn_scenario *s) {
  static const char *const keys[] = {"model", "altitude_km"};
  static const scn_yaml_keyset ks = {keys, 2, 2};
  static const char *const models[] = {"none", "cw"};
  const char *want = "none or a mapping {model: cw, altitude_km}";
  char got[SCN_YAML_GOT_LEN];
  if (n->type == YAML_SCALAR_NODE) {
    if (!scn_yaml_scalar_is(n, "none")) return FAIL(c, n, "orbit", "expected %s, got %s", want, GOT(n, got));
    s->orbit = SCN_ORBIT_NONE;
    return SCN_OK;
  }
  yaml_node_t *v[2];
  char kp[SCN_YAML_PATH_LEN];
  TRY(scn_yaml_keys(c, n, "orbit", want, &ks, v));
  if (v[0] == NULL) return scn_yaml_missing(c, n, "orbit", "model");
  int m = 0;
  TRY(scn_yaml_enum(c, v[0], "orbit.model", models, 2, &m));
  s->orbit = m == 1 ? SCN_ORBIT_CW : SCN_ORBIT_NONE;
  SUB(kp, "orbit", "altitude_km");
  if (v[1] != NULL) {
    TRY(scn_yaml_num(c, v[1], kp, SCN_YAML_POS, &s->altitude_km));
    if (s->altitude_km < ORBIT_ALT_MIN_KM || s->altitude_km > ORBIT_ALT_MAX_KM)
      return FAIL(c, v[1], kp, "expected %g..%g km, got %g", ORBIT_ALT_MIN_KM, ORBIT_ALT_MAX_KM,
                  s->altitude_km);
  }
  return SCN_OK;
}

static scn_err parse_vehicle(scn_yaml *c, const yaml_node_t *n, veh_params *veh) {
  static const char *const keys[] = {"bus_mass_kg",    "ehs_mass_kg",        "thrust_max_N",
                                     "torque_max_Nm",  "wheel_capacity_Nms", "isp_s",
                                     "j1_force_limit_N", "joint_torque_limit_Nm"};
  static const scn_yaml_keyset ks = {keys, 8, 8};
  double *dst[8] = {&veh->bus_mass_kg,   &veh->ehs_mass_kg,        &veh->thrust_max_N,
                    &veh->torque_max_Nm, &veh->wheel_capacity_Nms, &veh->isp_s,
                    &veh->j1_force_limit_N, &veh->joint_torque_limit_Nm};
  yaml_node_t *v[8];
  TRY(scn_yaml_keys(c, n, "vehicle", "a mapping of vehicle parameters", &ks, v));
  for (size_t i = 0; i < 8; i++) {
    char kp[SCN_YAML_PATH_LEN];
    SUB(kp, "vehicle", keys[i]);
    if (v[i] != NULL) TRY(scn_yaml_num(c, v[i], kp, SCN_YAML_POS, dst[i]));
  }
  return SCN_OK;
}

static scn_err parse_timeouts(scn_yaml *c, const yaml_node_t *n, scn_timeouts *to) {
  static const char *const keys[] = {"startup_s", "tick_s", "liveliness_s"};
  static const scn_yaml_keyset ks = {keys, 3, 3};
  double *dst[3] = {&to->startup_s, &to->tick_s, &to->liveliness_s};
  yaml_node_t *v[3];
  TRY(scn_yaml_keys(c, n, "timeouts", "a mapping {startup_s, tick_s, liveliness_s}", &ks, v));
  for (size_t i = 0; i < 3; i++) {
    char kp[SCN_YAML_PATH_LEN];
    SUB(kp, "timeouts", keys[i]);
    if (v[i] != NULL) TRY(scn_yaml_num(c, v[i], kp, SCN_YAML_POS, dst[i]));
  }
  return SCN_OK;
}

static scn_err parse_agent(scn_yaml *c, const yaml_node_t *n, const char *path, scn_agent *a,
                           const yaml_node_t **id_node) {
  static const char *const keys[] = {"id",        "pose",       "velocity",   "angular_velocity",
                                     "ehs_ports", "free_drift", "bus_passive"};
  static const scn_yaml_keyset ks = {keys, 7, 7};
  yaml_node_t *v[7];
  char kp[SCN_YAML_PATH_LEN];
  uint64_t u = 0;
  agent_defaults(a);
  TRY(scn_yaml_keys(c, n, path, "a mapping {id, pose, ...}", &ks, v));
  SUB(kp, path, "id");
  if (v[0] != NULL) {
    TRY(scn_yaml_uint(c, v[0], kp, 1, INT32_MAX, "a positive integer (at most 2147483647)", &u));
    a->id = (int32_t)u;
  }
  SUB(kp, path, "pose");
  if (v[1] != NULL) TRY(scn_yaml_vec(c, v[1], kp, 6, a->pose));
  SUB(kp, path, "velocity");
  if (v[2] != NULL) TRY(scn_yaml_vec(c, v[2], kp, 3, a->velocity));
  SUB(kp, path, "angular_velocity");
  if (v[3] != NULL) TRY(scn_yaml_vec(c, v[3], kp, 3, a->angular_velocity));
  SUB(kp, path, "ehs_ports");
  if (v[4] != NULL) {
    TRY(scn_yaml_uint(c, v[4], kp, 0, VEH_MAX_EHS_PORTS, "an integer from 0 to 4", &u));
    a->ehs_ports = (int)u;
  }
  SUB(kp, path, "free_drift");
  if (v[5] != NULL) TRY(scn_yaml_bool(c, v[5], kp, &a->free_drift));
  SUB(kp, path, "bus_passive");
  if (v[6] != NULL) TRY(scn_yaml_bool(c, v[6], kp, &a->bus_passive));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "id");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "pose");
  *id_node = v[0];
  return SCN_OK;
}

static int cmp_agent(const void *pa, const void *pb) {
  const scn_agent *a = pa, *b = pb;
  return (a->id > b->id) - (a->id < b->id);
}

static scn_err parse_agents(scn_yaml *c, const yaml_node_t *n, scn_scenario *s) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type != YAML_SEQUENCE_NODE)
    return FAIL(c, n, "agents", "expected a non-empty sequence of agents, got %s", GOT(n, got));
  size_t count = scn_yaml_seq_len(n);
  if (count == 0) return FAIL(c, n, "agents", "expected a non-empty sequence of agents, got an empty one");
  s->agents = calloc(count, sizeof *s->agents);
  if (s->agents == NULL) return SCN_ENOMEM;
  s->n_agents = count;
  for (size_t i = 0; i < count; i++) {
    yaml_node_t *e = scn_yaml_node(c, n->data.sequence.items.start[i]);
    char ip[SCN_YAML_PATH_LEN];
    const yaml_node_t *id_node = NULL;
    scn_yaml_path_index(ip, "agents", i);
    if (e == NULL) return FAIL(c, n, ip, "malformed sequence");
    TRY(parse_agent(c, e, ip, &s->agents[i], &id_node));
    for (size_t j = 0; j < i; j++)
      if (s->agents[j].id == s->agents[i].id) {
        char kp[SCN_YAML_PATH_LEN];
        SUB(kp, ip, "id");
        return FAIL(c, id_node, kp, "duplicate agent id %d (also agents[%zu])", (int)s->agents[i].id, j);
      }
  }
  qsort(s->agents, count, sizeof *s->agents, cmp_agent);
  return SCN_OK;
}

/* formation.spares: a sequence of agent ids of the scenario, each once. */
static scn_err parse_spares(scn_yaml *c, const yaml_node_t *n, const scn_scenario *s, scn_formation *f) {
  char got[SCN_YAML_GOT_LEN];
  const char *want = "a sequence of agent ids, e.g. [7]";
  if (n->type != YAML_SEQUENCE_NODE) return FAIL(c, n, "formation.spares", "expected %s, got %s", want, GOT(n, got));
  f->n_spares = 0;
  for (yaml_node_item_t *it = n->data.sequence.items.start; it < n->data.sequence.items.top; it++) {
    const yaml_node_t *e = scn_yaml_node(c, *it);
    if (e == NULL) return FAIL(c, n, "formation.spares", "malformed sequence");
    char kp[SCN_YAML_PATH_LEN];
    snprintf(kp, sizeof kp, "formation.spares[%zu]", f->n_spares);
    if (f->n_spares == SCN_MAX_SPARES)
      return FAIL(c, e, kp, "expected at most %d spares, got more", SCN_MAX_SPARES);
    uint64_t u = 0;
    TRY(scn_yaml_uint(c, e, kp, 1, INT32_MAX, "an agent id", &u));
    const int32_t id = (int32_t)u;
    if (scn_agent_index(s, id) >= s->n_agents)
      return FAIL(c, e, kp, "expected the id of an agent of the scenario, got %d", (int)id);
    for (size_t j = 0; j < f->n_spares; j++)
      if (f->spares[j] == id) return FAIL(c, e, kp, "expected each spare once, got %d again", (int)id);
    f->spares[f->n_spares++] = id;
  }
  return SCN_OK;
}

static scn_err parse_formation(scn_yaml *c, const yaml_node_t *n, const scn_scenario *s, scn_formation *f) {
  static const char *const keys[] = {"kind",       "rings",     "spacing_m",         "plane",
                                     "centre",     "transit_s", "deploy_s",          "capture_timeout_s",
                                     "standoff_m", "planned",   "thruster_only",     "contact_m",
                                     "keep",       "grace_s",   "spares"};
  static const scn_yaml_keyset ks = {keys, 15, 15};
  const char *want = "none or a mapping {kind, spacing_m, plane, centre, ...}";
  char got[SCN_YAML_GOT_LEN];
  f->line = (uint32_t)n->start_mark.line + 1;
  if (n->type == YAML_SCALAR_NODE) {
    if (!scn_yaml_scalar_is(n, "none")) return FAIL(c, n, "formation", "expected %s, got %s", want, GOT(n, got));
    f->kind = SCN_FORMATION_NONE;
    return SCN_OK;
  }
  yaml_node_t *v[15];
  char kp[SCN_YAML_PATH_LEN];
  TRY(scn_yaml_keys(c, n, "formation", want, &ks, v));
  if (v[0] == NULL) return scn_yaml_missing(c, n, "formation", "kind");
  int k = 0;
  TRY(scn_yaml_enum(c, v[0], "formation.kind", scn_formation_kind_names, 3, &k));
  f->kind = (scn_formation_kind)k;
  if (v[1] != NULL) {
    uint64_t u = 0;
    TRY(scn_yaml_uint(c, v[1], "formation.rings", 1, 3, "an integer 1..3", &u));
    f->rings = (int)u;
    if (f->kind != SCN_FORMATION_HONEYCOMB && f->rings != 1)
      return FAIL(c, v[1], "formation.rings", "expected 1 for a %s (rings is the honeycomb's), got %d",
                  scn_formation_kind_names[k], f->rings);
  } else if (f->kind == SCN_FORMATION_HONEYCOMB) {
    return scn_yaml_missing(c, n, "formation", "rings");
  }
  double *num[] = {&f->spacing_m, &f->transit_s, &f->deploy_s, &f->capture_timeout_s, &f->standoff_m};
  const int idx[] = {2, 5, 6, 7, 8};
  for (int i = 0; i < 5; i++) {
    if (v[idx[i]] == NULL) continue;
    SUB(kp, "formation", keys[idx[i]]);
    TRY(scn_yaml_num(c, v[idx[i]], kp, idx[i] == 8 ? SCN_YAML_NONNEG : SCN_YAML_POS, num[i]));
  }
  if (v[3] != NULL) TRY(scn_yaml_enum(c, v[3], "formation.plane", scn_plane_names, 3, &f->plane));
  if (v[4] != NULL) TRY(scn_yaml_vec(c, v[4], "formation.centre", 3, f->centre));
  if (v[9] != NULL) TRY(scn_yaml_bool(c, v[9], "formation.planned", &f->planned));
  if (v[10] != NULL) TRY(scn_yaml_bool(c, v[10], "formation.thruster_only", &f->thruster_only));
  if (v[11] != NULL) TRY(scn_yaml_num(c, v[11], "formation.contact_m", SCN_YAML_POS, &f->contact_m));
  if (v[12] != NULL) TRY(scn_yaml_bool(c, v[12], "formation.keep", &f->keep));
  if (v[13] != NULL) {
    TRY(scn_yaml_num(c, v[13], "formation.grace_s", SCN_YAML_NONNEG, &f->grace_s));
    if (f->grace_s > SCN_MAX_DURATION_S)
      return FAIL(c, v[13], "formation.grace_s", "expected a number of seconds 0..%.0f, got %g", SCN_MAX_DURATION_S,
                  f->grace_s);
  }
  if (v[14] != NULL) TRY(parse_spares(c, v[14], s, f));
  return SCN_OK;
}

/* `sensors:` (scn_sensor_key): every name known to sensors.h, every
 * value in its range (the sensor models' own check, on the defaults with
 * the overrides applied). */
static scn_err parse_sensors(scn_yaml *c, const yaml_node_t *n, scn_scenario *s) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type != YAML_MAPPING_NODE)
    return FAIL(c, n, "sensors", "expected a mapping {SENSOR: {FIELD: number}}, got %s", GOT(n, got));
  sens_params sp;
  sens_default_params(&sp);
  for (yaml_node_pair_t *q = n->data.mapping.pairs.start; q < n->data.mapping.pairs.top; q++) {
    const yaml_node_t *k = scn_yaml_node(c, q->key), *m = scn_yaml_node(c, q->value);
    if (!k || !m || k->type != YAML_SCALAR_NODE) return FAIL(c, n, "sensors", "malformed mapping");
    char sec[32];
    snprintf(sec, sizeof sec, "%.*s", (int)k->data.scalar.length, (const char *)k->data.scalar.value);
    char kp[SCN_YAML_PATH_LEN];
    SUB(kp, "sensors", sec);
    if (m->type != YAML_MAPPING_NODE)
      return FAIL(c, m, kp, "expected a mapping {FIELD: number}, got %s", GOT(m, got));
    for (yaml_node_pair_t *f = m->data.mapping.pairs.start; f < m->data.mapping.pairs.top; f++) {
      const yaml_node_t *fk = scn_yaml_node(c, f->key), *fv = scn_yaml_node(c, f->value);
      if (!fk || !fv || fk->type != YAML_SCALAR_NODE) return FAIL(c, m, kp, "malformed mapping");
      char name[64], fp[SCN_YAML_PATH_LEN];
      snprintf(name, sizeof name, "%s.%.*s", sec, (int)fk->data.scalar.length,
               (const char *)fk->data.scalar.value);
      snprintf(fp, sizeof fp, "sensors.%s", name);
      double val = 0.0;
      TRY(scn_yaml_num(c, fv, fp, SCN_YAML_ANY, &val));
      if (sens_param_set(&sp, name, val) != SENS_OK) {
        char known[512] = "";
        size_t len = 0;
        for (size_t j = 0; sens_param_name(j) && len + 40 < sizeof known; j++)
          len += (size_t)snprintf(known + len, sizeof known - len, "%s%s", j ? ", " : "", sens_param_name(j));
        return FAIL(c, fk, fp, "unknown sensor parameter or not a whole number where one is needed "
                    "(known: %s)", known);
      }
      for (size_t j = 0; j < s->n_sensor_keys; j++)
        if (!strcmp(s->sensor_keys[j].name, name)) return FAIL(c, fk, fp, "duplicate key");
      if (s->n_sensor_keys == SCN_MAX_SENSOR_KEYS)
        return FAIL(c, fk, fp, "more than %d sensor parameters", SCN_MAX_SENSOR_KEYS);
      scn_sensor_key *sk = &s->sensor_keys[s->n_sensor_keys++];
      snprintf(sk->name, sizeof sk->name, "%s", name);
      sk->value = val;
    }
  }
  const char *bad = NULL;
  if (sens_validate_params(&sp, &bad) != SENS_OK)
    return FAIL(c, n, "sensors", "%s out of its range (docs/scenario.md, sensors)", bad ? bad : "a parameter");
  return SCN_OK;
}

static scn_err parse_dispersal(scn_yaml *c, const yaml_node_t *n, scn_dispersal *d) {
  static const char *const keys[] = {"min_m", "max_m"};
  static const scn_yaml_keyset ks = {keys, 2, 2};
  yaml_node_t *v[2];
  TRY(scn_yaml_keys(c, n, "dispersal", "a mapping {min_m, max_m}", &ks, v));
  if (v[0] == NULL) return scn_yaml_missing(c, n, "dispersal", "min_m");
  if (v[1] == NULL) return scn_yaml_missing(c, n, "dispersal", "max_m");
  TRY(scn_yaml_num(c, v[0], "dispersal.min_m", SCN_YAML_NONNEG, &d->min_m));
  TRY(scn_yaml_num(c, v[1], "dispersal.max_m", SCN_YAML_POS, &d->max_m));
  if (!(d->max_m > d->min_m))
    return FAIL(c, v[1], "dispersal.max_m", "expected more than min_m (%g), got %g", d->min_m, d->max_m);
  if (d->max_m > 1e5) return FAIL(c, v[1], "dispersal.max_m", "expected <= 1e5 m, got %g", d->max_m);
  d->on = true;
  d->line = (uint32_t)scn_yaml_line(n);
  return SCN_OK;
}

static scn_err parse_success(scn_yaml *c, const yaml_node_t *n, scn_scenario *s) {
  static const char *const keys[] = {"all_tasks_done"};
  static const scn_yaml_keyset ks = {keys, 1, 1};
  yaml_node_t *v[1];
  TRY(scn_yaml_keys(c, n, "success", "a mapping {all_tasks_done: true|false}", &ks, v));
  /* `success: {}` : no criteria, the run succeeds when it reaches duration_s. */
  s->success_all_tasks_done = false;
  if (v[0] != NULL) TRY(scn_yaml_bool(c, v[0], "success.all_tasks_done", &s->success_all_tasks_done));
  return SCN_OK;
}

/* ---- the whole document --------------------------------------------------- */

enum {
  K_NAME, K_SEED, K_DURATION, K_PHYSICS_HZ, K_CONTROL_HZ, K_LATENCY, K_ORBIT, K_NAVIGATION,
  K_VEHICLE, K_TIMEOUTS, K_AGENTS, K_TASKS, K_FORMATION, K_FAULTS, K_SUCCESS, K_DISPERSAL,
  K_SENSORS, K_COUNT
};

static scn_err parse_root(scn_yaml *c, const yaml_node_t *root, scn_scenario *s) {
  static const char *const keys[K_COUNT] = {
      "name",      "seed",       "duration_s", "physics_hz", "control_hz",
      "command_latency_ticks",   "orbit",      "navigation", "vehicle",
      "timeouts",  "agents",     "tasks",      "formation",  "faults", "success",
      "dispersal", "sensors"};
  static const scn_yaml_keyset ks = {keys, K_COUNT, K_COUNT};
  static const char *const navs[] = {"estimated", "truth"};
  yaml_node_t *v[K_COUNT];
  char got[SCN_YAML_GOT_LEN];
  uint64_t u = 0;

  TRY(scn_yaml_keys(c, root, "", "a mapping of scenario keys", &ks, v));
  if (v[K_NAME] != NULL) TRY(parse_name(c, v[K_NAME], s->name));
  if (v[K_SEED] != NULL) TRY(scn_yaml_uint(c, v[K_SEED], "seed", 0, UINT64_MAX, "a non-negative integer", &s->seed));
  if (v[K_DURATION] != NULL) {
    TRY(scn_yaml_num(c, v[K_DURATION], "duration_s", SCN_YAML_POS, &s->duration_s));
    /* ticks are 64-bit integers of nanoseconds: keep far from overflow */
    if (s->duration_s > SCN_MAX_DURATION_S)
      return FAIL(c, v[K_DURATION], "duration_s", "expected a number > 0 and <= %.0f, got %s",
                  SCN_MAX_DURATION_S, GOT(v[K_DURATION], got));
  }
  if (v[K_PHYSICS_HZ] != NULL) {
    TRY(scn_yaml_uint(c, v[K_PHYSICS_HZ], "physics_hz", 1, 100000, "a positive integer (at most 100000)", &u));
    s->physics_hz = (uint32_t)u;
  }
  if (v[K_CONTROL_HZ] != NULL) {
    TRY(scn_yaml_uint(c, v[K_CONTROL_HZ], "control_hz", 1, 100000, "a positive integer (at most 100000)", &u));
    s->control_hz = (uint32_t)u;
  }
  if (v[K_LATENCY] != NULL) {
    TRY(scn_yaml_uint(c, v[K_LATENCY], "command_latency_ticks", 0, 1, "0 or 1", &u));
    s->command_latency_ticks = (uint32_t)u;
  }
  if (v[K_ORBIT] != NULL) {
    TRY(parse_orbit(c, v[K_ORBIT], s));
    s->line_orbit = (uint32_t)v[K_ORBIT]->start_mark.line + 1;
  }
  if (v[K_NAVIGATION] != NULL) {
    int nav = 0;
    TRY(scn_yaml_enum(c, v[K_NAVIGATION], "navigation", navs, 2, &nav));
    s->navigation = nav == 1 ? SCN_NAV_TRUTH : SCN_NAV_ESTIMATED;
    s->line_navigation = (uint32_t)v[K_NAVIGATION]->start_mark.line + 1;
  }
  if (v[K_VEHICLE] != NULL) TRY(parse_vehicle(c, v[K_VEHICLE], &s->vehicle));
  if (v[K_TIMEOUTS] != NULL) TRY(parse_timeouts(c, v[K_TIMEOUTS], &s->timeouts));
  if (v[K_AGENTS] != NULL) TRY(parse_agents(c, v[K_AGENTS], s));

  scn_tasks_nodes *nodes = NULL;
  scn_faults_nodes *fnodes = NULL;
  scn_err r = SCN_OK;
  if (v[K_TASKS] != NULL && (r = scn_tasks_parse(c, v[K_TASKS], s, &nodes)) != SCN_OK) goto out;
  if (v[K_FORMATION] != NULL && (r = parse_formation(c, v[K_FORMATION], s, &s->formation)) != SCN_OK)
    goto out;
  if (v[K_DISPERSAL] != NULL && (r = parse_dispersal(c, v[K_DISPERSAL], &s->dispersal)) != SCN_OK)
    goto out;
  if (v[K_SENSORS] != NULL && (r = parse_sensors(c, v[K_SENSORS], s)) != SCN_OK) goto out;
  if (v[K_FAULTS] != NULL && (r = scn_faults_parse(c, v[K_FAULTS], s, &fnodes)) != SCN_OK) goto out;
  if (v[K_SUCCESS] != NULL && (r = parse_success(c, v[K_SUCCESS], s)) != SCN_OK) goto out;

  /* Required keys, reported at the line of the top-level mapping. */
  static const int required[] = {K_NAME, K_SEED, K_DURATION, K_AGENTS};
  for (size_t i = 0; i < sizeof required / sizeof required[0]; i++)
    if (v[required[i]] == NULL) {
      r = scn_yaml_missing(c, root, "", keys[required[i]]);
      goto out;
    }

  /* Cross-field checks. */
  if (s->physics_hz % s->control_hz != 0) {
    if (v[K_PHYSICS_HZ] != NULL)
      r = FAIL(c, v[K_PHYSICS_HZ], "physics_hz", "expected a positive integer multiple of control_hz (%u), got %u",
               (unsigned)s->control_hz, (unsigned)s->physics_hz);
    else
      r = FAIL(c, v[K_CONTROL_HZ], "control_hz", "expected a divisor of physics_hz (%u), got %u",
               (unsigned)s->physics_hz, (unsigned)s->control_hz);
    goto out;
  }
  if ((r = scn_tasks_check(c, s, nodes)) != SCN_OK) goto out;
  r = scn_faults_check(c, s, fnodes);
out:
  free(nodes);
  free(fnodes);
  return r;
}

scn_err scn_parse(scn_scenario *s, const char *text, size_t len, const char *origin,
                  char err[SCN_ERR_LEN]) {
  scn_scenario tmp;
  scn_yaml_doc d;
  yaml_node_t *root = NULL;

  scn_defaults(&tmp);
  scn_defaults(s);
  err[0] = '\0';
  scn_err r = scn_yaml_open(&d, text, len, origin != NULL ? origin : "scenario", err, &root);
  if (r != SCN_OK) return r;
  if (root == NULL)
    r = scn_yaml_fail(&d.y, 1, "", "expected a mapping of scenario keys, got an empty document");
  else
    r = parse_root(&d.y, root, &tmp);
  if (r == SCN_ENOMEM) {
    snprintf(err, SCN_ERR_LEN, "%s:0: scenario: out of memory", d.y.origin);
    scn_yaml_one_line(err);
  }
  r = scn_yaml_close(&d, r);
  if (r != SCN_OK) {
    scn_free(&tmp);
    return r;
  }
  *s = tmp;
  return SCN_OK;
}

scn_err scn_load(scn_scenario *s, const char *path, char err[SCN_ERR_LEN]) {
  scn_defaults(s);
  err[0] = '\0';
  char *text = NULL;
  size_t len = 0;
  scn_err r = scn_yaml_read_file(path, &text, &len, err);
  if (r != SCN_OK) return r;
  r = scn_parse(s, text, len, path, err);
  free(text);
  return r;
}

scn_err scn_check_runnable(const scn_scenario *s, const char *origin, char err[SCN_ERR_LEN]) {
  /* Everything the format accepts now runs: orbit cw (orbit.h) and
   * navigation estimated (the EKF on the measured sensors) as well as
   * truth. */
  (void)s;
  (void)origin;
  (void)err;
  return SCN_OK;
}

scn_err scn_check_spawned(const scn_scenario *s, int spawned, const char *origin, char err[SCN_ERR_LEN]) {
  if (spawned) return SCN_OK;
  for (size_t i = 0; i < s->n_faults; i++) {
    const scn_fault *f = &s->faults[i];
    if (f->kind != SCN_FAULT_KILL && f->kind != SCN_FAULT_HANG) continue;
    snprintf(err, SCN_ERR_LEN,
             "%s:%u: faults[%zu].kind: expected no kill or hang in a --no-spawn run (the orchestrator signals only "
             "the processes it started), got kind %s",
             origin != NULL ? origin : "scenario", (unsigned)f->line, i, scn_fault_kind_name((int)f->kind));
    scn_yaml_one_line(err);
    return SCN_ESCHEMA;
  }
  return SCN_OK;
}
