/* scn_faults.c — the scenario's `faults:` section (scn__faults.h): each
 * kind's keys, defaults and ranges, and the cross checks once the whole
 * document is known (agents, ports, duration_s, control_hz, the vehicle's
 * limits, navigation, overlaps).  docs/scenario.md, "faults", is the
 * reference of every key and error.
 *
 * Order of checks in one entry: its keys against every fault key (unknown,
 * duplicate), then `kind` (missing or unknown), then the keys against the
 * kind's own, then a missing `sensor` or `actuator` (the other keys depend
 * on it), then the values in key-table order, then the missing required
 * keys; the cross checks follow once the whole document is read. */
#include "scn__faults.h"
#include "scn__tasks.h" /* scn_bad_port */

#include "sensors.h" /* the sensor names */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every key a fault may have, in the order values are read and emitted. */
enum {
  F_T, F_KIND, F_AGENT, F_DURATION, F_NAME, F_RESTART, F_TOPIC, F_RATE, F_TICKS,
  F_SENSOR, F_ACTUATOR, F_AXIS, F_PORT, F_MODE, F_VALUE, F_INHIBIT, F_COUNT
};
static const char *const fkeys[F_COUNT] = {
    "t",      "kind",     "agent", "duration_s", "name", "restart_after_s", "topic", "rate",
    "ticks",  "sensor",   "actuator", "axis",   "port", "mode",            "value", "inhibit_s"};

#define B(k) (1u << (k))
#define COMMON (B(F_T) | B(F_KIND) | B(F_AGENT) | B(F_NAME))

/* The keys each kind accepts (scn_fault_kind order).  A kill lasts until
 * restart_after_s (its own duration); a release is an event whose
 * aftermath is inhibit_s: neither takes duration_s. */
static const unsigned kind_keys[SCN_FAULT_KIND_COUNT] = {
    [SCN_FAULT_KILL] = COMMON | B(F_RESTART),
    [SCN_FAULT_HANG] = COMMON | B(F_DURATION),
    [SCN_FAULT_DROP] = COMMON | B(F_DURATION) | B(F_TOPIC) | B(F_RATE),
    [SCN_FAULT_DELAY] = COMMON | B(F_DURATION) | B(F_TOPIC) | B(F_TICKS),
    [SCN_FAULT_SENSOR] = COMMON | B(F_DURATION) | B(F_SENSOR) | B(F_PORT) | B(F_MODE) | B(F_VALUE),
    [SCN_FAULT_ACTUATOR] = COMMON | B(F_DURATION) | B(F_ACTUATOR) | B(F_AXIS) | B(F_PORT) | B(F_MODE) | B(F_VALUE),
    [SCN_FAULT_MAGNET] = COMMON | B(F_DURATION) | B(F_PORT) | B(F_MODE) | B(F_VALUE),
    [SCN_FAULT_RELEASE] = COMMON | B(F_PORT) | B(F_INHIBIT)};

/* Required whatever the other keys say (conditional ones: parse_fault). */
#define REQ (B(F_T) | B(F_KIND) | B(F_AGENT))
static const unsigned kind_required[SCN_FAULT_KIND_COUNT] = {
    [SCN_FAULT_KILL] = REQ,
    [SCN_FAULT_HANG] = REQ | B(F_DURATION),
    [SCN_FAULT_DROP] = REQ | B(F_TOPIC) | B(F_RATE),
    [SCN_FAULT_DELAY] = REQ | B(F_TOPIC) | B(F_TICKS),
    [SCN_FAULT_SENSOR] = REQ | B(F_SENSOR) | B(F_MODE),
    [SCN_FAULT_ACTUATOR] = REQ | B(F_ACTUATOR) | B(F_MODE),
    [SCN_FAULT_MAGNET] = REQ | B(F_PORT) | B(F_MODE),
    [SCN_FAULT_RELEASE] = REQ | B(F_PORT)};

static const char *const axis_names[3] = {"x", "y", "z"};
static const scn_fault_mode sensor_modes[] = {SCN_FMODE_BIAS, SCN_FMODE_NOISE, SCN_FMODE_STUCK,
                                              SCN_FMODE_DROPOUT};
static const scn_fault_mode actuator_modes[] = {SCN_FMODE_DEAD, SCN_FMODE_STUCK};
static const scn_fault_mode magnet_modes[] = {SCN_FMODE_DEAD, SCN_FMODE_WEAK, SCN_FMODE_STUCK_ON};

static void fault_defaults(scn_fault *f) {
  memset(f, 0, sizeof *f);
  f->duration_s = -1.0;
  f->restart_after_s = -1.0;
  f->topic = SCN_TOPIC_COMMAND;
  f->sensor = -1;
  f->port = -1;
  f->mode = SCN_FMODE_NONE;
  f->actuator = SCN_ACT_THRUSTER;
  f->axis = -1;
}

/* Of the sensors a fault may name (not the encoders: parse_fault), only
 * the latch switches are per port. */
static bool sensor_has_port(int sensor) { return sensor == SENS_LATCH; }
static bool actuator_has_axis(scn_fault_actuator a) { return a == SCN_ACT_THRUSTER || a == SCN_ACT_WHEEL; }

/* `mode`: one of the names of modes[count], the kind's own. */
static scn_err get_mode(scn_yaml *c, const yaml_node_t *n, const char *kp, const scn_fault_mode *modes,
                        size_t count, scn_fault_mode *out) {
  const char *names[4];
  for (size_t i = 0; i < count; i++) names[i] = scn_fault_mode_name(modes[i]);
  int k = 0;
  TRY(scn_yaml_enum(c, n, kp, names, count, &k));
  *out = modes[k];
  return SCN_OK;
}

/* A duration [s] > 0 within the range of sim time. */
static scn_err get_span(scn_yaml *c, const yaml_node_t *n, const char *kp, scn_yaml_range r, double *out) {
  char got[SCN_YAML_GOT_LEN];
  TRY(scn_yaml_num(c, n, kp, r, out));
  if (*out > SCN_MAX_DURATION_S)
    return FAIL(c, n, kp, "expected a number %s and <= %.0f, got %s", r == SCN_YAML_POS ? "> 0" : ">= 0",
                SCN_MAX_DURATION_S, GOT(n, got));
  return SCN_OK;
}

/* `name`: free text carried into the outputs (events, summary.json), so one
 * line that needs no escaping there. */
static scn_err get_name(scn_yaml *c, const yaml_node_t *n, const char *kp, char out[SCN_FAULT_NAME_LEN]) {
  char got[SCN_YAML_GOT_LEN];
  bool ok = n->type == YAML_SCALAR_NODE && !scn_yaml_is_null(n) && n->data.scalar.length > 0 &&
            n->data.scalar.length < SCN_FAULT_NAME_LEN;
  for (size_t i = 0; ok && i < n->data.scalar.length; i++) {
    const unsigned char ch = n->data.scalar.value[i];
    ok = ch >= 0x20 && ch != 0x7f && ch != '"' && ch != '\\';
  }
  if (!ok)
    return FAIL(c, n, kp, "expected a text of 1 to %d bytes without control characters, \" or \\, got %s",
                SCN_FAULT_NAME_LEN - 1, GOT(n, got));
  memcpy(out, n->data.scalar.value, n->data.scalar.length);
  out[n->data.scalar.length] = '\0';
  return SCN_OK;
}

/* A key of another kind: "unknown key for kind K (expected one of K's keys)". */
static scn_err foreign_key(scn_yaml *c, yaml_node_t *const *v, const char *path, scn_fault_kind kind) {
  for (int k = 0; k < F_COUNT; k++) {
    if (v[k] == NULL || (kind_keys[kind] & B(k))) continue;
    char list[256], kp[SCN_YAML_PATH_LEN];
    size_t off = 0;
    list[0] = '\0';
    for (int q = 0; q < F_COUNT; q++)
      if (kind_keys[kind] & B(q)) {
        int w = snprintf(list + off, sizeof list - off, "%s%s", off ? ", " : "", fkeys[q]);
        if (w > 0 && (size_t)w < sizeof list - off) off += (size_t)w;
      }
    SUB(kp, path, fkeys[k]);
    /* at the line of its value (scn_yaml_keys keeps no key nodes) */
    return FAIL(c, v[k], kp, "unknown key for kind %s (expected one of %s)", scn_fault_kind_name((int)kind),
                list);
  }
  return SCN_OK;
}

static scn_err parse_fault(scn_yaml *c, const yaml_node_t *n, const char *path, scn_fault *f,
                           scn_faults_nodes *fn) {
  static const scn_yaml_keyset ks = {fkeys, F_COUNT, F_COUNT};
  /* the spellings of scenario.h's and sensors.h's name functions */
  const char *kinds[SCN_FAULT_KIND_COUNT], *topics[3], *actuators[5], *sensors[SENS_COUNT];
  for (int i = 0; i < SCN_FAULT_KIND_COUNT; i++) kinds[i] = scn_fault_kind_name(i);
  for (int i = 0; i < 3; i++) topics[i] = scn_fault_topic_name(i);
  for (int i = 0; i < 5; i++) actuators[i] = scn_fault_actuator_name(i);
  for (int i = 0; i < SENS_COUNT; i++) sensors[i] = sens_sensor_name(i);
  yaml_node_t *v[F_COUNT];
  char kp[SCN_YAML_PATH_LEN];
  char got[SCN_YAML_GOT_LEN];
  uint64_t u = 0;
  int k = 0;
  fault_defaults(f);
  memset(fn, 0, sizeof *fn);
  fn->entry = n;
  f->line = (uint32_t)scn_yaml_line(n);
  TRY(scn_yaml_keys(c, n, path, "a mapping {t, kind, agent, ...}", &ks, v));
  SUB(kp, path, "kind");
  if (v[F_KIND] == NULL) return scn_yaml_missing(c, n, path, "kind");
  TRY(scn_yaml_enum(c, v[F_KIND], kp, kinds, SCN_FAULT_KIND_COUNT, &k));
  f->kind = (scn_fault_kind)k;
  TRY(foreign_key(c, v, path, f->kind));
  /* the keys the others depend on */
  if (f->kind == SCN_FAULT_SENSOR && v[F_SENSOR] == NULL) return scn_yaml_missing(c, n, path, "sensor");
  if (f->kind == SCN_FAULT_ACTUATOR && v[F_ACTUATOR] == NULL) return scn_yaml_missing(c, n, path, "actuator");

  SUB(kp, path, "t");
  if (v[F_T] != NULL) TRY(scn_yaml_num(c, v[F_T], kp, SCN_YAML_NONNEG, &f->t_s));
  SUB(kp, path, "agent");
  if (v[F_AGENT] != NULL) {
    TRY(scn_yaml_uint(c, v[F_AGENT], kp, 1, INT32_MAX, "an agent id (a positive integer)", &u));
    f->agent = (int32_t)u;
  }
  SUB(kp, path, "duration_s");
  if (v[F_DURATION] != NULL) TRY(get_span(c, v[F_DURATION], kp, SCN_YAML_POS, &f->duration_s));
  SUB(kp, path, "name");
  if (v[F_NAME] != NULL) TRY(get_name(c, v[F_NAME], kp, f->name));
  SUB(kp, path, "restart_after_s");
  if (v[F_RESTART] != NULL) TRY(get_span(c, v[F_RESTART], kp, SCN_YAML_POS, &f->restart_after_s));
  SUB(kp, path, "topic");
  if (v[F_TOPIC] != NULL) {
    TRY(scn_yaml_enum(c, v[F_TOPIC], kp, topics, 3, &k));
    f->topic = (scn_fault_topic)k;
  }
  SUB(kp, path, "rate");
  if (v[F_RATE] != NULL) {
    TRY(scn_yaml_num(c, v[F_RATE], kp, SCN_YAML_ANY, &f->rate));
    if (!(f->rate > 0.0 && f->rate <= 1.0))
      return FAIL(c, v[F_RATE], kp, "expected a probability in (0, 1], got %s", GOT(v[F_RATE], got));
  }
  SUB(kp, path, "ticks");
  if (v[F_TICKS] != NULL) {
    char want[64];
    snprintf(want, sizeof want, "an integer from 1 to %d (control ticks)", SCN_MAX_FAULT_DELAY_TICKS);
    TRY(scn_yaml_uint(c, v[F_TICKS], kp, 1, SCN_MAX_FAULT_DELAY_TICKS, want, &u));
    f->ticks = (int)u;
  }
  SUB(kp, path, "sensor");
  if (v[F_SENSOR] != NULL) {
    /* The Sensors sample carries the world's joint states, not the encoder
     * model's output (docs/physics.md, "Sensors"): a fault there would
     * change nothing an agent sees, so the encoders are no fault's sensor. */
    if (scn_yaml_scalar_is(v[F_SENSOR], sensors[SENS_ENC]))
      return FAIL(c, v[F_SENSOR], kp, "expected gnss, gyro, star_tracker, vision, magnetometer or latches "
                  "(an encoder fault would change nothing: Sensors carries the joint states, not the "
                  "encoder model's output), got encoders");
    const char *names[SENS_COUNT - 1];
    int ids[SENS_COUNT - 1], n_names = 0;
    for (int i = 0; i < SENS_COUNT; i++)
      if (i != SENS_ENC) names[n_names] = sensors[i], ids[n_names++] = i;
    TRY(scn_yaml_enum(c, v[F_SENSOR], kp, names, (size_t)n_names, &k));
    f->sensor = ids[k];
  }
  SUB(kp, path, "actuator");
  if (v[F_ACTUATOR] != NULL) {
    TRY(scn_yaml_enum(c, v[F_ACTUATOR], kp, actuators, 5, &k));
    f->actuator = (scn_fault_actuator)k;
  }
  SUB(kp, path, "axis");
  if (v[F_AXIS] != NULL) {
    if (!actuator_has_axis(f->actuator))
      return FAIL(c, v[F_AXIS], kp, "expected no axis for actuator %s (an EHS joint is chosen by port)",
                  actuators[f->actuator]);
    TRY(scn_yaml_enum(c, v[F_AXIS], kp, axis_names, 3, &f->axis));
  }
  SUB(kp, path, "port");
  if (v[F_PORT] != NULL) {
    if (f->kind == SCN_FAULT_SENSOR && !sensor_has_port(f->sensor))
      return FAIL(c, v[F_PORT], kp, "expected no port for sensor %s (only latches have ports)",
                  sensors[f->sensor]);
    if (f->kind == SCN_FAULT_ACTUATOR && actuator_has_axis(f->actuator))
      return FAIL(c, v[F_PORT], kp, "expected no port for actuator %s (a bus actuator is chosen by axis)",
                  actuators[f->actuator]);
    TRY(scn_yaml_uint(c, v[F_PORT], kp, 0, VEH_MAX_EHS_PORTS - 1, "a port from 0 to 3", &u));
    f->port = (int)u;
  }
  SUB(kp, path, "mode");
  if (v[F_MODE] != NULL) {
    if (f->kind == SCN_FAULT_SENSOR) {
      TRY(get_mode(c, v[F_MODE], kp, sensor_modes, 4, &f->mode));
      if (f->sensor == SENS_LATCH && (f->mode == SCN_FMODE_BIAS || f->mode == SCN_FMODE_NOISE))
        return FAIL(c, v[F_MODE], kp, "expected stuck or dropout for latches (a switch has no bias or noise), "
                    "got %s", GOT(v[F_MODE], got));
    } else if (f->kind == SCN_FAULT_ACTUATOR) {
      TRY(get_mode(c, v[F_MODE], kp, actuator_modes, 2, &f->mode));
    } else {
      TRY(get_mode(c, v[F_MODE], kp, magnet_modes, 3, &f->mode));
    }
  }
  /* The modes that take a value: sensor bias (3 numbers) and noise, actuator
   * stuck, magnet weak. */
  const bool vec = f->kind == SCN_FAULT_SENSOR && f->mode == SCN_FMODE_BIAS;
  const bool takes_value = vec || (f->kind == SCN_FAULT_SENSOR && f->mode == SCN_FMODE_NOISE) ||
                           (f->kind == SCN_FAULT_ACTUATOR && f->mode == SCN_FMODE_STUCK) ||
                           (f->kind == SCN_FAULT_MAGNET && f->mode == SCN_FMODE_WEAK);
  SUB(kp, path, "value");
  if (v[F_VALUE] != NULL) {
    const char *which = f->kind == SCN_FAULT_SENSOR     ? "only bias and noise take one"
                        : f->kind == SCN_FAULT_ACTUATOR ? "only stuck takes one"
                                                        : "only weak takes one";
    if (v[F_MODE] == NULL) return scn_yaml_missing(c, n, path, "mode");
    if (!takes_value)
      return FAIL(c, v[F_VALUE], kp, "expected no value for mode %s (%s)", scn_fault_mode_name(f->mode), which);
    if (vec) {
      TRY(scn_yaml_vec(c, v[F_VALUE], kp, 3, f->value));
      f->n_value = 3;
    } else {
      const scn_yaml_range r = f->kind == SCN_FAULT_ACTUATOR ? SCN_YAML_ANY : SCN_YAML_NONNEG;
      TRY(scn_yaml_num(c, v[F_VALUE], kp, r, &f->value[0]));
      if (f->kind == SCN_FAULT_MAGNET && f->value[0] > 1.0)
        return FAIL(c, v[F_VALUE], kp, "expected a factor from 0 to 1, got %s", GOT(v[F_VALUE], got));
      f->n_value = 1;
    }
  }
  SUB(kp, path, "inhibit_s");
  if (f->kind == SCN_FAULT_RELEASE) f->inhibit_s = SCN_RELEASE_INHIBIT_S;
  if (v[F_INHIBIT] != NULL) TRY(get_span(c, v[F_INHIBIT], kp, SCN_YAML_NONNEG, &f->inhibit_s));

  for (int q = 0; q < F_COUNT; q++)
    if ((kind_required[f->kind] & B(q)) && v[q] == NULL) return scn_yaml_missing(c, n, path, fkeys[q]);
  if (f->kind == SCN_FAULT_SENSOR && sensor_has_port(f->sensor) && v[F_PORT] == NULL)
    return scn_yaml_missing(c, n, path, "port");
  if (f->kind == SCN_FAULT_ACTUATOR && actuator_has_axis(f->actuator) && v[F_AXIS] == NULL)
    return scn_yaml_missing(c, n, path, "axis");
  if (f->kind == SCN_FAULT_ACTUATOR && !actuator_has_axis(f->actuator) && v[F_PORT] == NULL)
    return scn_yaml_missing(c, n, path, "port");
  if (takes_value && v[F_VALUE] == NULL) return scn_yaml_missing(c, n, path, "value");

  fn->t = v[F_T];
  fn->agent = v[F_AGENT];
  fn->duration = v[F_DURATION];
  fn->restart = v[F_RESTART];
  fn->topic = v[F_TOPIC];
  fn->sensor = v[F_SENSOR];
  fn->port = v[F_PORT];
  fn->value = v[F_VALUE];
  fn->inhibit = v[F_INHIBIT];
  return SCN_OK;
}

scn_err scn_faults_parse(scn_yaml *c, const yaml_node_t *n, scn_scenario *s, scn_faults_nodes **nodes) {
  char got[SCN_YAML_GOT_LEN];
  *nodes = NULL;
  if (n->type != YAML_SEQUENCE_NODE)
    return FAIL(c, n, "faults", "expected a sequence of faults, got %s", GOT(n, got));
  const size_t count = scn_yaml_seq_len(n);
  if (count > SCN_MAX_FAULTS)
    return FAIL(c, n, "faults", "expected at most %d faults, got %zu", SCN_MAX_FAULTS, count);
  if (count == 0) return SCN_OK;
  s->faults = calloc(count, sizeof *s->faults);
  *nodes = calloc(count, sizeof **nodes);
  if (s->faults == NULL || *nodes == NULL) return SCN_ENOMEM;
  s->n_faults = count;
  for (size_t i = 0; i < count; i++) {
    yaml_node_t *e = scn_yaml_node(c, n->data.sequence.items.start[i]);
    char ip[SCN_YAML_PATH_LEN];
    scn_yaml_path_index(ip, "faults", i);
    if (e == NULL) return FAIL(c, n, ip, "malformed sequence");
    TRY(parse_fault(c, e, ip, &s->faults[i], &(*nodes)[i]));
  }
  return SCN_OK;
}

/* ---- cross checks ----------------------------------------------------------- */

/* The ticks [*a, *b) a fault holds its target, *b = INT64_MAX until the
 * end; a release holds its port for its inhibit, at least its own tick. */
static void span_ticks(const scn_scenario *s, const scn_fault *f, int64_t *a, int64_t *b) {
  *a = scn_fault_start_tick(s, f);
  const int64_t e = scn_fault_end_tick(s, f);
  /* a process fault holds its end tick too: the world waits there for the
   * agent to be back, so another one cannot start on it */
  const int process = f->kind == SCN_FAULT_KILL || f->kind == SCN_FAULT_HANG;
  *b = e < 0 ? INT64_MAX : e + (process ? 1 : 0);
}

/* kill and hang both act on the agent's process: one target, one class. */
static int overlap_class(scn_fault_kind k) { return k == SCN_FAULT_HANG ? (int)SCN_FAULT_KILL : (int)k; }

static bool same_target(const scn_fault *x, const scn_fault *y) {
  if (x->agent != y->agent || overlap_class(x->kind) != overlap_class(y->kind)) return false;
  switch (x->kind) {
  case SCN_FAULT_DROP:
  case SCN_FAULT_DELAY: return x->topic == y->topic;
  case SCN_FAULT_SENSOR: return x->sensor == y->sensor && x->port == y->port;
  case SCN_FAULT_ACTUATOR: return x->actuator == y->actuator && x->axis == y->axis && x->port == y->port;
  case SCN_FAULT_MAGNET:
  case SCN_FAULT_RELEASE: return x->port == y->port;
  case SCN_FAULT_KILL:
  case SCN_FAULT_HANG:
  case SCN_FAULT_KIND_COUNT: break;
  }
  return true;
}

/* "topic command", "sensor latches port 1", ... for messages. */
static void describe_target(const scn_fault *f, char *out, size_t len) {
  switch (f->kind) {
  case SCN_FAULT_DROP:
  case SCN_FAULT_DELAY: snprintf(out, len, "topic %s", scn_fault_topic_name((int)f->topic)); return;
  case SCN_FAULT_SENSOR:
    if (f->port >= 0)
      snprintf(out, len, "sensor %s port %d", sens_sensor_name(f->sensor), f->port);
    else
      snprintf(out, len, "sensor %s", sens_sensor_name(f->sensor));
    return;
  case SCN_FAULT_ACTUATOR:
    if (f->axis >= 0)
      snprintf(out, len, "actuator %s axis %s", scn_fault_actuator_name((int)f->actuator), axis_names[f->axis]);
    else
      snprintf(out, len, "actuator %s port %d", scn_fault_actuator_name((int)f->actuator), f->port);
    return;
  case SCN_FAULT_MAGNET:
  case SCN_FAULT_RELEASE: snprintf(out, len, "port %d", f->port); return;
  case SCN_FAULT_KILL:
  case SCN_FAULT_HANG:
  case SCN_FAULT_KIND_COUNT: break;
  }
  snprintf(out, len, "its process (kill or hang)");
}

static void describe_span(int64_t a, int64_t b, char *out, size_t len) {
  if (b == INT64_MAX)
    snprintf(out, len, "ticks [%lld, end)", (long long)a);
  else
    snprintf(out, len, "ticks [%lld, %lld)", (long long)a, (long long)b);
}

/* A duration [s] that rounds to no control tick would start and clear at
 * the same tick. */
static scn_err at_least_a_tick(scn_yaml *c, const scn_scenario *s, const yaml_node_t *node, const char *kp,
                               double d_s) {
  char got[SCN_YAML_GOT_LEN];
  if (llround(d_s * (double)s->control_hz) >= 1) return SCN_OK;
  return FAIL(c, node, kp, "expected at least one control tick (>= %g s at control_hz %u), got %s",
              0.5 / (double)s->control_hz, (unsigned)s->control_hz, GOT(node, got));
}

/* The limit of a stuck actuator's output: the vehicle's (scenario.h). */
static scn_err check_stuck_value(scn_yaml *c, const scn_scenario *s, const scn_fault *f, const yaml_node_t *node,
                                 const char *kp) {
  const veh_params *v = &s->vehicle;
  double lim = 0.0;
  const char *what = "a force", *unit = "N", *key = "";
  switch (f->actuator) {
  case SCN_ACT_THRUSTER: lim = v->thrust_max_N, key = "thrust_max_N"; break;
  case SCN_ACT_WHEEL: lim = v->torque_max_Nm, what = "a torque", unit = "N m", key = "torque_max_Nm"; break;
  case SCN_ACT_EHS_J1: lim = v->j1_force_limit_N, key = "j1_force_limit_N"; break;
  case SCN_ACT_EHS_J2:
  case SCN_ACT_EHS_J3:
    lim = v->joint_torque_limit_Nm, what = "a torque", unit = "N m", key = "joint_torque_limit_Nm";
    break;
  }
  char got[SCN_YAML_GOT_LEN];
  if (fabs(f->value[0]) <= lim) return SCN_OK;
  return FAIL(c, node, kp, "expected %s from %g to %g %s (vehicle.%s), got %s", what, -lim, lim, unit, key,
              GOT(node, got));
}

/* `sensors: {NAME: {enabled: 0}}` turned the sensor off (the section names
 * are sens_sensor_name's). */
static bool sensor_disabled(const scn_scenario *s, int sensor) {
  char key[64];
  snprintf(key, sizeof key, "%s.enabled", sens_sensor_name(sensor));
  for (size_t i = 0; i < s->n_sensor_keys; i++)
    if (!strcmp(s->sensor_keys[i].name, key)) return s->sensor_keys[i].value == 0.0;
  return false;
}

scn_err scn_faults_check(scn_yaml *c, const scn_scenario *s, const scn_faults_nodes *nodes) {
  char got[SCN_YAML_GOT_LEN];
  for (size_t i = 0; i < s->n_faults; i++) {
    const scn_fault *f = &s->faults[i];
    const scn_faults_nodes *fn = &nodes[i];
    char ip[SCN_YAML_PATH_LEN], kp[SCN_YAML_PATH_LEN];
    scn_yaml_path_index(ip, "faults", i);
    const scn_agent *a = scn_find_agent(s, f->agent);
    if (a == NULL) {
      SUB(kp, ip, "agent");
      return FAIL(c, fn->agent, kp, "expected the id of an agent in agents, got %d", (int)f->agent);
    }
    SUB(kp, ip, "t");
    /* the world's last tick is round(duration_s * control_hz) - 1 */
    const int64_t end = llround(s->duration_s * (double)s->control_hz);
    if (!(f->t_s < s->duration_s))
      return FAIL(c, fn->t, kp, "expected a time before duration_s (%g s), got %s", s->duration_s, GOT(fn->t, got));
    if (scn_fault_start_tick(s, f) >= end)
      return FAIL(c, fn->t, kp,
                  "expected a time whose first control tick comes before duration_s (%g s, tick %lld), got %s "
                  "(tick %lld)",
                  s->duration_s, (long long)end, GOT(fn->t, got), (long long)scn_fault_start_tick(s, f));
    if (fn->duration != NULL) {
      SUB(kp, ip, "duration_s");
      TRY(at_least_a_tick(c, s, fn->duration, kp, f->duration_s));
    }
    if (fn->restart != NULL) {
      SUB(kp, ip, "restart_after_s");
      TRY(at_least_a_tick(c, s, fn->restart, kp, f->restart_after_s));
    }
    /* an agent due back after the run's last tick would never be: its
     * tasks could never be done (a kill for good has no restart_after_s) */
    const int64_t back = scn_fault_end_tick(s, f);
    if ((f->kind == SCN_FAULT_KILL || f->kind == SCN_FAULT_HANG) && back >= end) {
      const bool k = f->kind == SCN_FAULT_KILL;
      SUB(kp, ip, k ? "restart_after_s" : "duration_s");
      return FAIL(c, k ? fn->restart : fn->duration, kp,
                  "expected the agent back before duration_s (%g s, tick %lld), got tick %lld%s",
                  s->duration_s, (long long)end, (long long)back,
                  k ? " (leave restart_after_s out: killed for good)" : "");
    }
    /* statuses travel only on the inter-satellite link (docs/architecture.md) */
    if ((f->kind == SCN_FAULT_DROP || f->kind == SCN_FAULT_DELAY) && f->topic == SCN_TOPIC_STATUS &&
        !scn_link_on(s)) {
      SUB(kp, ip, "topic");
      return FAIL(c, fn->topic, kp,
                  "expected command or sensors (no inter-satellite link: navigation truth and no formation, "
                  "so no status is relayed), got status");
    }
    if (f->port >= a->ehs_ports) {
      SUB(kp, ip, "port");
      return scn_bad_port(c, fn->port, kp, a, f->port);
    }
    if (f->kind == SCN_FAULT_ACTUATOR && f->mode == SCN_FMODE_STUCK) {
      SUB(kp, ip, "value");
      TRY(check_stuck_value(c, s, f, fn->value, kp));
    }
    /* Under navigation truth the agents get the truth in place of the
     * navigation sensors: a fault of one would change nothing. */
    if (f->kind == SCN_FAULT_SENSOR && s->navigation == SCN_NAV_TRUTH &&
        (f->sensor == SENS_GNSS || f->sensor == SENS_GYRO || f->sensor == SENS_STAR || f->sensor == SENS_VISION)) {
      SUB(kp, ip, "sensor");
      return FAIL(c, fn->sensor, kp,
                  "expected magnetometer or latches under navigation: truth (line %u; the agents "
                  "get the truth in place of gnss, gyro, star_tracker and vision), got %s",
                  (unsigned)s->line_navigation, sens_sensor_name(f->sensor));
    }
    if (f->kind == SCN_FAULT_SENSOR && sensor_disabled(s, f->sensor)) {
      SUB(kp, ip, "sensor");
      return FAIL(c, fn->sensor, kp, "expected an enabled sensor (sensors.%s.enabled is 0: a fault would change "
                  "nothing), got %s", sens_sensor_name(f->sensor), sens_sensor_name(f->sensor));
    }
    int64_t a0 = 0, a1 = 0;
    span_ticks(s, f, &a0, &a1);
    for (size_t j = 0; j < i; j++) {
      const scn_fault *g = &s->faults[j];
      int64_t b0 = 0, b1 = 0;
      if (!same_target(f, g)) continue;
      span_ticks(s, g, &b0, &b1);
      if (a0 < b1 && b0 < a1) {
        char tg[96], sa[64], sb[64];
        describe_target(f, tg, sizeof tg);
        describe_span(a0, a1, sa, sizeof sa);
        describe_span(b0, b1, sb, sizeof sb);
        SUB(kp, ip, "t");
        return FAIL(c, fn->t, kp,
                    "expected no overlap with faults[%zu] (%s of agent %d on %s, %s), got %s", j,
                    scn_fault_kind_name((int)g->kind), (int)g->agent, tg, sb, sa);
      }
    }
  }
  return SCN_OK;
}
