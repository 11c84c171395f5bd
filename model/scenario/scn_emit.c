/* scn_emit.c — the resolved scenario as YAML text (scn_emit, scenario.h):
 * every key written, defaults filled in, doubles in the shortest form that
 * reads back exactly, so scn_parse(scn_emit(s)) reproduces s. */
#include "scenario.h"
#include "scn__names.h"
#include "sensors.h" /* sens_sensor_name */

#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct sbuf {
  char *p;
  size_t len, cap;
  bool bad; /* out of memory: the result is NULL */
} sbuf;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void put(sbuf *b, const char *fmt, ...) {
  if (b->bad) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
    va_end(ap);
    if (w < 0) {
      b->bad = true;
      return;
    }
    if ((size_t)w < b->cap - b->len) {
      b->len += (size_t)w;
      return;
    }
    size_t ncap = b->cap * 2;
    while (ncap - b->len <= (size_t)w) ncap *= 2;
    char *np = realloc(b->p, ncap);
    if (np == NULL) {
      b->bad = true;
      return;
    }
    b->p = np;
    b->cap = ncap;
  }
}

/* The shortest of %.15g, %.16g, %.17g that reads back as the same double:
 * exact like %.17g, but 0.1 stays "0.1". */
static void fmt_num(char out[40], double v) {
  if (!isfinite(v)) {
    snprintf(out, 40, "%s", isnan(v) ? ".nan" : (v > 0 ? ".inf" : "-.inf"));
    return;
  }
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(out, 40, "%.*g", prec, v);
    if (strtod(out, NULL) == v) return;
  }
}

static void put_num(sbuf *b, double v) {
  char t[40];
  fmt_num(t, v);
  put(b, "%s", t);
}

static void put_vec(sbuf *b, const double *v, size_t n) {
  put(b, "[");
  for (size_t i = 0; i < n; i++) {
    if (i) put(b, ", ");
    put_num(b, v[i]);
  }
  put(b, "]");
}

static void put_kv_num(sbuf *b, const char *indent, const char *key, double v) {
  put(b, "%s%s: ", indent, key);
  put_num(b, v);
  put(b, "\n");
}

/* A name of an enumerated value; "?" out of range (a struct built by hand:
 * the parser refuses it). */
static const char *nm(const char *name) { return name != NULL ? name : "?"; }

/* One fault: every key its kind has (docs/scenario.md, "faults"); the
 * optional duration_s, restart_after_s and name only when set. */
static void put_fault(sbuf *b, const scn_fault *f) {
  static const char *const axes[3] = {"x", "y", "z"};
  put(b, "  - t: ");
  put_num(b, f->t_s);
  put(b, "\n    kind: %s\n    agent: %d\n", nm(scn_fault_kind_name((int)f->kind)), (int)f->agent);
  switch (f->kind) {
  case SCN_FAULT_KILL:
    if (f->restart_after_s >= 0.0) put_kv_num(b, "    ", "restart_after_s", f->restart_after_s);
    break;
  case SCN_FAULT_HANG: break;
  case SCN_FAULT_DROP:
  case SCN_FAULT_DELAY:
    put(b, "    topic: %s\n", nm(scn_fault_topic_name((int)f->topic)));
    if (f->kind == SCN_FAULT_DROP)
      put_kv_num(b, "    ", "rate", f->rate);
    else
      put(b, "    ticks: %d\n", f->ticks);
    break;
  case SCN_FAULT_SENSOR:
    put(b, "    sensor: %s\n", nm(sens_sensor_name(f->sensor)));
    if (f->port >= 0) put(b, "    port: %d\n", f->port);
    break;
  case SCN_FAULT_ACTUATOR:
    put(b, "    actuator: %s\n", nm(scn_fault_actuator_name((int)f->actuator)));
    if (f->axis >= 0 && f->axis < 3) put(b, "    axis: %s\n", axes[f->axis]);
    if (f->port >= 0) put(b, "    port: %d\n", f->port);
    break;
  case SCN_FAULT_MAGNET:
  case SCN_FAULT_RELEASE:
  case SCN_FAULT_KIND_COUNT: put(b, "    port: %d\n", f->port); break;
  }
  if (f->kind == SCN_FAULT_SENSOR || f->kind == SCN_FAULT_ACTUATOR || f->kind == SCN_FAULT_MAGNET) {
    put(b, "    mode: %s\n", nm(scn_fault_mode_name((int)f->mode)));
    if (f->n_value == 3) {
      put(b, "    value: ");
      put_vec(b, f->value, 3);
      put(b, "\n");
    } else if (f->n_value == 1) {
      put_kv_num(b, "    ", "value", f->value[0]);
    }
  }
  if (f->kind == SCN_FAULT_RELEASE) put_kv_num(b, "    ", "inhibit_s", f->inhibit_s);
  if (f->kind != SCN_FAULT_KILL && f->kind != SCN_FAULT_RELEASE && f->duration_s >= 0.0)
    put_kv_num(b, "    ", "duration_s", f->duration_s);
  if (f->name[0] != '\0') put(b, "    name: \"%s\"\n", f->name);
}

char *scn_emit(const scn_scenario *s) {
  sbuf b = {malloc(2048), 0, 2048, false};
  if (b.p == NULL) return NULL;
  b.p[0] = '\0';
  const veh_params *v = &s->vehicle;

  put(&b, "# resolved scenario (swarmdock schema 1)\n");
  put(&b, "name: \"%s\"\n", s->name);
  put(&b, "seed: %llu\n", (unsigned long long)s->seed);
  put_kv_num(&b, "", "duration_s", s->duration_s);
  put(&b, "physics_hz: %u\n", (unsigned)s->physics_hz);
  put(&b, "control_hz: %u\n", (unsigned)s->control_hz);
  put(&b, "command_latency_ticks: %u\n", (unsigned)s->command_latency_ticks);
  if (s->orbit == SCN_ORBIT_NONE && s->altitude_km == 500.0) {
    put(&b, "orbit: none\n");
  } else {
    put(&b, "orbit: {model: %s, altitude_km: ", s->orbit == SCN_ORBIT_CW ? "cw" : "none");
    put_num(&b, s->altitude_km);
    put(&b, "}\n");
  }
  put(&b, "navigation: %s\n", s->navigation == SCN_NAV_TRUTH ? "truth" : "estimated");
  put(&b, "vehicle:\n");
  put_kv_num(&b, "  ", "bus_mass_kg", v->bus_mass_kg);
  put_kv_num(&b, "  ", "ehs_mass_kg", v->ehs_mass_kg);
  put_kv_num(&b, "  ", "thrust_max_N", v->thrust_max_N);
  put_kv_num(&b, "  ", "torque_max_Nm", v->torque_max_Nm);
  put_kv_num(&b, "  ", "wheel_capacity_Nms", v->wheel_capacity_Nms);
  put_kv_num(&b, "  ", "isp_s", v->isp_s);
  put_kv_num(&b, "  ", "j1_force_limit_N", v->j1_force_limit_N);
  put_kv_num(&b, "  ", "joint_torque_limit_Nm", v->joint_torque_limit_Nm);
  put(&b, "timeouts:\n");
  put_kv_num(&b, "  ", "startup_s", s->timeouts.startup_s);
  put_kv_num(&b, "  ", "tick_s", s->timeouts.tick_s);
  put_kv_num(&b, "  ", "liveliness_s", s->timeouts.liveliness_s);
  put(&b, "agents:%s\n", s->n_agents == 0 ? " []" : "");
  for (size_t i = 0; i < s->n_agents; i++) {
    const scn_agent *a = &s->agents[i];
    put(&b, "  - id: %d\n    pose: ", (int)a->id);
    put_vec(&b, a->pose, 6);
    put(&b, "\n    velocity: ");
    put_vec(&b, a->velocity, 3);
    put(&b, "\n    angular_velocity: ");
    put_vec(&b, a->angular_velocity, 3);
    put(&b, "\n    ehs_ports: %d\n    free_drift: %s\n    bus_passive: %s\n", a->ehs_ports,
        a->free_drift ? "true" : "false", a->bus_passive ? "true" : "false");
  }
  put(&b, "tasks:%s\n", s->n_tasks == 0 ? " []" : "");
  for (size_t i = 0; i < s->n_tasks; i++) {
    const scn_task *t = &s->tasks[i];
    put(&b, "  - t: ");
    put_num(&b, t->t_s);
    put(&b, "\n    agent: %d\n", (int)t->agent);
    if (t->kind == SCN_TASK_MAGNET) {
      put(&b, "    magnet:\n      port: %d\n", t->mag.port);
      put_kv_num(&b, "      ", "current_A", t->mag.current_A);
      continue;
    }
    if (t->kind == SCN_TASK_CAPTURE) {
      /* partner_port only when given: left out, any port of the partner */
      const scn_capture *cp = &t->cap;
      put(&b, "    capture:\n      port: %d\n      partner: %d\n", cp->port, (int)cp->partner);
      if (cp->partner_port >= 0) put(&b, "      partner_port: %d\n", cp->partner_port);
      put_kv_num(&b, "      ", "current_A", cp->current_A);
      put_kv_num(&b, "      ", "timeout_s", cp->timeout_s);
      continue;
    }
    if (t->kind == SCN_TASK_SLOT) {
      const scn_slot *sl = &t->slot;
      put(&b, "    slot:\n      pose: ");
      put_vec(&b, sl->pose, 6);
      put(&b, "\n");
      put_kv_num(&b, "      ", "transit_s", sl->transit_s);
      put_kv_num(&b, "      ", "approach_m", sl->approach_m);
      put(&b, "      approach_dir: ");
      put_vec(&b, sl->approach_dir, 3);
      put(&b, "\n      root: %s\n      keep: %s\n", sl->root ? "true" : "false", sl->keep ? "true" : "false");
      if (sl->undock_t_s >= 0.0) put_kv_num(&b, "      ", "undock_t", sl->undock_t_s);
      continue;
    }
    if (t->kind == SCN_TASK_DOCK) {
      const scn_dock *d = &t->dock;
      put(&b, "    dock:\n      port: %d\n      partner: %d\n      partner_port: %d\n      type: %s\n", d->port,
          (int)d->partner, d->partner_port, scn_dock_type_names[d->type]);
      put_kv_num(&b, "      ", "j2_deg", d->j2_deg);
      put_kv_num(&b, "      ", "extend_m", d->extend_m);
      put_kv_num(&b, "      ", "deploy_s", d->deploy_s);
      put_kv_num(&b, "      ", "timeout_s", d->timeout_s);
      put_kv_num(&b, "      ", "current_A", d->current_A);
      continue;
    }
    if (t->kind == SCN_TASK_RELEASE) {
      put(&b, "    release:\n      port: %d\n", t->rel.port);
      put_kv_num(&b, "      ", "timeout_s", t->rel.timeout_s);
      continue;
    }
    if (t->kind == SCN_TASK_EHS) {
      /* Only the joints the task moves: a joint left out keeps its position. */
      const scn_ehs *e = &t->ehs;
      put(&b, "    ehs:\n      port: %d\n", e->port);
      if (e->has_j2) put_kv_num(&b, "      ", "j2_deg", e->j2_deg);
      if (e->has_j3) put_kv_num(&b, "      ", "j3_deg", e->j3_deg);
      if (e->has_extend) put_kv_num(&b, "      ", "extend_m", e->extend_m);
      put_kv_num(&b, "      ", "duration_s", e->duration_s);
      put(&b, "      controller: %s\n", scn_ehs_ctrl_name(e->controller));
      put_kv_num(&b, "      ", "tolerance_m", e->tolerance_m);
      put_kv_num(&b, "      ", "tolerance_deg", e->tolerance_deg);
      continue;
    }
    put(&b, "    goto:\n      pose: ");
    put_vec(&b, t->go.pose, 6);
    put(&b, "\n");
    put_kv_num(&b, "      ", "duration_s", t->go.duration_s);
    put(&b, "      profile: %s\n", t->go.profile == SCN_PROFILE_TRIANGULAR ? "triangular" : "trapezoidal");
    put_kv_num(&b, "      ", "tolerance_m", t->go.tolerance_m);
    put_kv_num(&b, "      ", "tolerance_rad", t->go.tolerance_rad);
  }
  const scn_formation *f = &s->formation;
  if (f->kind == SCN_FORMATION_NONE) {
    put(&b, "formation: none\n");
  } else {
    put(&b, "formation:\n  kind: %s\n  rings: %d\n", scn_formation_kind_names[f->kind], f->rings);
    put_kv_num(&b, "  ", "spacing_m", f->spacing_m);
    put(&b, "  plane: %s\n  centre: ", scn_plane_names[f->plane]);
    put_vec(&b, f->centre, 3);
    put(&b, "\n");
    put_kv_num(&b, "  ", "transit_s", f->transit_s);
    put_kv_num(&b, "  ", "deploy_s", f->deploy_s);
    put_kv_num(&b, "  ", "capture_timeout_s", f->capture_timeout_s);
    put_kv_num(&b, "  ", "standoff_m", f->standoff_m);
    put(&b, "  thruster_only: %s\n", f->thruster_only ? "true" : "false");
    put_kv_num(&b, "  ", "contact_m", f->contact_m);
    put(&b, "  keep: %s\n", f->keep ? "true" : "false");
    put_kv_num(&b, "  ", "grace_s", f->grace_s);
    if (f->n_spares) {
      put(&b, "  spares: [");
      for (size_t i = 0; i < f->n_spares; i++) put(&b, "%s%d", i ? ", " : "", (int)f->spares[i]);
      put(&b, "]\n");
    }
    put(&b, "  planned: %s\n", f->planned ? "true" : "false");
  }
  if (s->n_sensor_keys) {
    put(&b, "sensors:\n");
    for (size_t i = 0; i < s->n_sensor_keys; i++) {
      const char *nm = s->sensor_keys[i].name, *dot = strchr(nm, '.');
      const int sec = (int)(dot - nm);
      /* one mapping per sensor: the keys of a section are together */
      if (i == 0 || strncmp(s->sensor_keys[i - 1].name, nm, (size_t)sec + 1) != 0)
        put(&b, "  %.*s:\n", sec, nm);
      put_kv_num(&b, "    ", dot + 1, s->sensor_keys[i].value);
    }
  }
  if (s->dispersal.on) {
    put(&b, "dispersal:\n");
    put_kv_num(&b, "  ", "min_m", s->dispersal.min_m);
    put_kv_num(&b, "  ", "max_m", s->dispersal.max_m);
  }
  put(&b, "faults:%s\n", s->n_faults == 0 ? " []" : "");
  for (size_t i = 0; i < s->n_faults; i++) put_fault(&b, &s->faults[i]);
  put(&b, "success: {all_tasks_done: %s}\n", s->success_all_tasks_done ? "true" : "false");
  if (b.bad) {
    free(b.p);
    return NULL;
  }
  return b.p;
}
