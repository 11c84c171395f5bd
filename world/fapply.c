/* fapply.c — one physical fault onto its model (fapply.h). */
#include "fapply.h"

#include <stdarg.h>
#include <stdio.h>

#include "act.h"
#include "ehs_act.h"
#include "sensors.h"

const char *fapply_strerror(int err) {
  switch (err) {
#define FAPPLY_STR_(name, val, str) \
  case name:                        \
    return str;
    FAPPLY_ERRNO_MAP(FAPPLY_STR_)
#undef FAPPLY_STR_
  }
  return err == 0 ? "ok" : "unknown fapply error";
}

static int fail(int err, char *why, size_t len, const char *fmt, ...) {
  if (why != NULL && len > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, len, fmt, ap);
    va_end(ap);
  }
  return err;
}

/* The fault's EHS port on agent i: 0 or FAPPLY_ETARGET. */
static int check_port(const fapply_world *w, size_t i, const scn_fault *f, char *why, size_t len) {
  const eff_agent *a = &w->effect->agent[i];
  if (f->port < 0 || f->port >= a->n_ehs)
    return fail(FAPPLY_ETARGET, why, len, "faults: port %d: agent %d has EHS ports 0..%d", f->port, a->id,
                a->n_ehs - 1);
  return 0;
}

static int sensor_fault(const fapply_world *w, size_t i, const scn_fault *f, int on, char *why,
                        size_t len) {
  if (f->sensor < 0 || f->sensor >= SENS_COUNT)
    return fail(FAPPLY_ETARGET, why, len, "faults: sensor: %d is not a sensor", f->sensor);
  const int port_sensor = f->sensor == SENS_ENC || f->sensor == SENS_LATCH;
  if (port_sensor) {
    const int r = check_port(w, i, f, why, len);
    if (r < 0) return r;
  }
  const int port = port_sensor ? f->port : -1;
  double v[3] = {0.0, 0.0, 0.0};
  if (f->mode == SCN_FMODE_BIAS && f->n_value == 1) v[0] = v[1] = v[2] = f->value[0];
  else
    for (int a = 0; a < 3 && a < f->n_value; a++) v[a] = f->value[a];
  /* the scenario's sensor modes are sens_fault_mode's (scenario.h) */
  const int mode = on ? (int)f->mode : SENS_FAULT_OK;
  const int r = sens_set_fault_vec(&w->sample->sens[i], f->sensor, port, mode, v);
  if (r < 0)
    return fail(r == SENS_EINVAL ? FAPPLY_ETARGET : FAPPLY_EMODEL, why, len, "faults: %s %s: %s",
                sens_sensor_name(f->sensor) ? sens_sensor_name(f->sensor) : "sensor",
                scn_fault_mode_name(f->mode) ? scn_fault_mode_name(f->mode) : "mode", sens_strerror(r));
  return 0;
}

static int actuator_fault(const fapply_world *w, size_t i, const scn_fault *f, int on, char *why,
                          size_t len) {
  int mode = ACT_FAULT_OK;
  if (on) {
    if (f->mode == SCN_FMODE_DEAD) mode = ACT_FAULT_DEAD;
    else if (f->mode == SCN_FMODE_STUCK) mode = ACT_FAULT_STUCK;
    else
      return fail(FAPPLY_EMODEL, why, len, "faults: mode: %s is not an actuator mode (dead, stuck)",
                  scn_fault_mode_name(f->mode) ? scn_fault_mode_name(f->mode) : "?");
  }
  const double value = mode == ACT_FAULT_STUCK ? f->value[0] : 0.0;
  plant_agent *pa = &w->plant->agent[i];
  int r;
  switch (f->actuator) {
  case SCN_ACT_THRUSTER:
  case SCN_ACT_WHEEL:
    if (f->axis < 0 || f->axis > 2)
      return fail(FAPPLY_ETARGET, why, len, "faults: axis: %d is not x, y or z", f->axis);
    r = act_set_fault(&pa->as, f->actuator == SCN_ACT_THRUSTER ? ACT_THRUSTER : ACT_WHEEL, f->axis, mode, value);
    break;
  case SCN_ACT_EHS_J1:
  case SCN_ACT_EHS_J2:
  case SCN_ACT_EHS_J3:
    if ((r = check_port(w, i, f, why, len)) < 0) return r;
    r = ehs_act_set_fault(&pa->ehs_as[f->port],
                          f->actuator == SCN_ACT_EHS_J1   ? EHS_DRIVE_J1
                          : f->actuator == SCN_ACT_EHS_J2 ? EHS_DRIVE_J2
                                                          : EHS_DRIVE_J3,
                          mode, value);
    break;
  default:
    return fail(FAPPLY_ETARGET, why, len, "faults: actuator: %d is not an actuator", (int)f->actuator);
  }
  if (r < 0) return fail(FAPPLY_EMODEL, why, len, "faults: value: %.17g is not a finite output", value);
  return 0;
}

static int magnet_fault(const fapply_world *w, size_t i, const scn_fault *f, int on, char *why,
                        size_t len) {
  int r = check_port(w, i, f, why, len);
  if (r < 0) return r;
  int mode = EFF_MAG_OK;
  if (on) {
    if (f->mode == SCN_FMODE_DEAD) mode = EFF_MAG_DEAD;
    else if (f->mode == SCN_FMODE_WEAK) mode = EFF_MAG_WEAK;
    else if (f->mode == SCN_FMODE_STUCK_ON) mode = EFF_MAG_STUCK_ON;
    else
      return fail(FAPPLY_EMODEL, why, len, "faults: mode: %s is not a magnet mode (dead, weak, stuck_on)",
                  scn_fault_mode_name(f->mode) ? scn_fault_mode_name(f->mode) : "?");
  }
  r = eff_set_magnet_fault(w->effect, w->effect_params, i, f->port, mode, f->value[0]);
  if (r < 0) return fail(FAPPLY_EMODEL, why, len, "faults: value: %.17g is not a factor in [0, 1]", f->value[0]);
  return 0;
}

static int release_fault(const fapply_world *w, size_t i, const scn_fault *f, int on, int64_t t_ns,
                         char *why, size_t len) {
  int r = check_port(w, i, f, why, len);
  if (r < 0 || !on) return r; /* off: the inhibit runs on its own clock */
  if (w->phys == NULL) return fail(FAPPLY_EINVAL, why, len, "faults: release: no physics");
  r = eff_release(w->effect, w->phys, i, f->port, t_ns, f->inhibit_s, w->events, NULL);
  if (r == EFF_EINVAL)
    return fail(FAPPLY_EMODEL, why, len, "faults: inhibit_s: %.17g is not a time >= 0", f->inhibit_s);
  if (r < 0) return fail(FAPPLY_EMODEL, why, len, "faults: release: %s", w->effect->why);
  return 0;
}

int fapply_set(const fapply_world *w, size_t agent, const scn_fault *f, int on, int64_t t_ns,
               char *why, size_t why_len) {
  if (why != NULL && why_len > 0) why[0] = '\0';
  if (w == NULL || f == NULL || w->plant == NULL || w->effect == NULL || w->sample == NULL ||
      w->effect_params == NULL)
    return fail(FAPPLY_EINVAL, why, why_len, "faults: invalid argument");
  if (agent >= w->effect->n || agent >= w->plant->n || agent >= w->sample->n)
    return fail(FAPPLY_ETARGET, why, why_len, "faults: agent: roster index %zu of %zu", agent, w->effect->n);
  switch (f->kind) {
  case SCN_FAULT_SENSOR: return sensor_fault(w, agent, f, on, why, why_len);
  case SCN_FAULT_ACTUATOR: return actuator_fault(w, agent, f, on, why, why_len);
  case SCN_FAULT_MAGNET: return magnet_fault(w, agent, f, on, why, why_len);
  case SCN_FAULT_RELEASE: return release_fault(w, agent, f, on, t_ns, why, why_len);
  default:
    return fail(FAPPLY_EKIND, why, why_len, "faults: kind: %s is not a physical fault",
                scn_fault_kind_name(f->kind) ? scn_fault_kind_name(f->kind) : "?");
  }
}
