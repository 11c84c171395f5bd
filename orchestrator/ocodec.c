/* ocodec.c — scenario values to wire codes (ocodec.h). */
#include "ocodec.h"

#include <math.h>
#include <string.h>

const char *ocodec_strerror(int err) {
  switch (err) {
#define OCODEC_STR_(name, val, str) \
  case (val):                      \
    return (str);
    OCODEC_ERRNO_MAP(OCODEC_STR_)
#undef OCODEC_STR_
  default:
    return "unknown codec error";
  }
}

static int64_t ns_of(double s) { return (int64_t)llround(s * 1e9); }

static int32_t profile_code(scn_profile p) {
  return p == SCN_PROFILE_TRIANGULAR ? swarm_PROFILE_TRIANGULAR : swarm_PROFILE_TRAPEZOIDAL;
}

static int32_t controller_code(scn_ehs_ctrl c) {
  return c == SCN_EHS_PID ? swarm_CTRL_PID : c == SCN_EHS_MPC ? swarm_CTRL_MPC : swarm_CTRL_GAIN_SCHEDULED;
}

static int edge_code(scn_dock_type t, int32_t *out) {
  switch (t) {
  case SCN_DOCK_TREE_CHILD: *out = swarm_EDGE_TO_PARENT; return OCODEC_OK;
  case SCN_DOCK_TREE_PARENT: *out = swarm_EDGE_TO_CHILD; return OCODEC_OK;
  case SCN_DOCK_CLOSING: *out = swarm_EDGE_CYCLE; return OCODEC_OK;
  }
  return OCODEC_EEDGE;
}

int ocodec_task(const scn_task *t, swarm_Task *o) {
  if (!t || !o) return OCODEC_EINVAL;
  memset(o, 0, sizeof *o);
  o->partner_port = -1; /* none / any, except a capture's given port */
  o->t_ns = ns_of(t->t_s);
  switch (t->kind) {
  case SCN_TASK_GOTO:
    o->kind = swarm_TASK_GOTO;
    memcpy(o->pose, t->go.pose, sizeof o->pose);
    o->duration_ns = ns_of(t->go.duration_s);
    o->profile = profile_code(t->go.profile);
    o->tolerance_m = t->go.tolerance_m;
    o->tolerance_rad = t->go.tolerance_rad;
    return OCODEC_OK;
  case SCN_TASK_MAGNET:
    o->kind = swarm_TASK_MAGNET;
    o->port = t->mag.port;
    o->current_A = t->mag.current_A;
    return OCODEC_OK;
  case SCN_TASK_CAPTURE:
    o->kind = swarm_TASK_CAPTURE;
    o->port = t->cap.port;
    o->partner = t->cap.partner;
    o->partner_port = t->cap.partner_port;
    o->current_A = t->cap.current_A;
    o->timeout_ns = ns_of(t->cap.timeout_s);
    return OCODEC_OK;
  case SCN_TASK_RELEASE:
    o->kind = swarm_TASK_RELEASE;
    o->port = t->rel.port;
    o->timeout_ns = ns_of(t->rel.timeout_s);
    return OCODEC_OK;
  case SCN_TASK_SLOT: {
    const scn_slot *sl = &t->slot;
    o->kind = swarm_TASK_SLOT;
    memcpy(o->pose, sl->pose, sizeof o->pose);
    o->duration_ns = ns_of(sl->transit_s);
    o->tolerance_m = sl->approach_m;
    memcpy(o->approach_dir, sl->approach_dir, sizeof o->approach_dir);
    o->flags = (sl->root ? swarm_SLOT_ROOT : 0) | (sl->keep ? swarm_SLOT_KEEP : 0);
    o->undock_ns = sl->undock_t_s >= 0.0 ? ns_of(sl->undock_t_s) : -1;
    return OCODEC_OK;
  }
  case SCN_TASK_DOCK: {
    const scn_dock *dk = &t->dock;
    o->kind = swarm_TASK_DOCK;
    o->port = dk->port;
    o->partner = dk->partner;
    o->partner_port = dk->partner_port;
    if (edge_code(dk->type, &o->edge_type) != OCODEC_OK) return OCODEC_EEDGE;
    o->j2_rad = dk->j2_deg * M_PI / 180.0;
    o->extend_m = dk->extend_m;
    o->duration_ns = ns_of(dk->deploy_s);
    o->timeout_ns = ns_of(dk->timeout_s);
    o->current_A = dk->current_A;
    return OCODEC_OK;
  }
  case SCN_TASK_EHS: {
    const scn_ehs *e = &t->ehs;
    o->kind = swarm_TASK_EHS;
    o->duration_ns = ns_of(e->duration_s);
    o->tolerance_m = e->tolerance_m;
    o->tolerance_rad = e->tolerance_deg * M_PI / 180.0;
    o->port = e->port;
    o->joints = (e->has_j2 ? swarm_JOINT_J2 : 0) | (e->has_j3 ? swarm_JOINT_J3 : 0) |
                (e->has_extend ? swarm_JOINT_EXTEND : 0);
    o->j2_rad = e->j2_deg * M_PI / 180.0;
    o->j3_rad = e->j3_deg * M_PI / 180.0;
    o->extend_m = e->extend_m;
    o->controller = controller_code(e->controller);
    return OCODEC_OK;
  }
  }
  return OCODEC_EKIND;
}

int ocodec_plan(const scn_scenario *s, int32_t agent, swarm_Task *tasks, size_t cap, swarm_Plan *out) {
  if (!s || !out || (cap && !tasks)) return OCODEC_EINVAL;
  uint32_t n = 0;
  for (size_t j = 0; j < s->n_tasks; j++) {
    if (s->tasks[j].agent != agent) continue;
    if (n >= cap) return OCODEC_ESPACE;
    const int r = ocodec_task(&s->tasks[j], &tasks[n++]);
    if (r != OCODEC_OK) return r;
  }
  memset(out, 0, sizeof *out);
  out->agent = agent;
  out->version = swarm_SCHEMA_VERSION;
  out->tick = -1;
  out->effect_tick = -1;
  out->structure_edges = -1; /* the first plan: the scenario's docks say (ocodec.h) */
  out->tasks._buffer = tasks;
  out->tasks._length = n;
  out->tasks._maximum = n;
  out->tasks._release = false;
  return OCODEC_OK;
}

static const struct {
  int32_t code;
  const char *name;
} mode_names[] = {
  {swarm_MODE_IDLE, "idle"},         {swarm_MODE_GOTO, "goto"},       {swarm_MODE_FREE_DRIFT, "free drift"},
  {swarm_MODE_CAPTURE, "capture"},   {swarm_MODE_HOLD, "hold"},       {swarm_MODE_RELEASE, "undock"},
  {swarm_MODE_TRANSIT, "transit"},   {swarm_MODE_APPROACH, "approach"}, {swarm_MODE_STATION, "station"},
  {swarm_MODE_EXTEND, "extend"},     {swarm_MODE_FAILED, "failed"},   {swarm_MODE_KEEP, "keep"},
};

const char *ocodec_mode_name(int32_t mode) {
  for (size_t i = 0; i < sizeof mode_names / sizeof mode_names[0]; i++)
    if (mode_names[i].code == mode) return mode_names[i].name;
  return NULL;
}

/* The tiers are the codes 0 .. OCODEC_N_TIERS - 1 of the IDL. */
_Static_assert(swarm_NAV_TRUTH == 0 && swarm_NAV_CAPTURE == OCODEC_N_TIERS - 1, "NAV_ codes are 0..3");

const char *ocodec_tier_name(int32_t tier) {
  switch (tier) {
  case swarm_NAV_TRUTH: return "truth";
  case swarm_NAV_GNSS: return "gnss";
  case swarm_NAV_VISION: return "vision";
  case swarm_NAV_CAPTURE: return "capture";
  default: return NULL;
  }
}

const int32_t ocodec_shown_modes[OCODEC_N_SHOWN_MODES] = {
  swarm_MODE_TRANSIT, swarm_MODE_APPROACH, swarm_MODE_STATION, swarm_MODE_EXTEND, swarm_MODE_CAPTURE,
  swarm_MODE_HOLD,    swarm_MODE_KEEP,     swarm_MODE_RELEASE, swarm_MODE_FAILED,
};

int ocodec_is_mode(int32_t mode_to) { return mode_to != swarm_MODE_NONE; }

void ocodec_event_not_mode(swarm_Event *e) {
  if (e == NULL) return;
  e->mode_from = swarm_MODE_NONE;
  e->mode_to = swarm_MODE_NONE;
}
