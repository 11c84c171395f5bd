/* acodec.c — wire samples and codes <-> the agent's modules (acodec.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "acodec.h"

const char *acodec_strerror(int err) {
  switch (err) {
#define ACODEC_STR_(name, val, str) \
  case name: return str;
    ACODEC_ERRNO_MAP(ACODEC_STR_)
#undef ACODEC_STR_
  }
  return "unknown codec error";
}

/* ---- codes ------------------------------------------------------------- */

static int task_kind(int32_t wire, tsk_kind *k) {
  switch (wire) {
  case swarm_TASK_GOTO: *k = TSK_GOTO; return 0;
  case swarm_TASK_EHS: *k = TSK_EHS; return 0;
  case swarm_TASK_MAGNET: *k = TSK_MAGNET; return 0;
  case swarm_TASK_CAPTURE: *k = TSK_CAPTURE; return 0;
  case swarm_TASK_RELEASE: *k = TSK_RELEASE; return 0;
  default: return -1;
  }
}

/* An unknown profile is trapezoidal, an unknown controller gain-scheduled. */
static traj_profile profile(int32_t wire) {
  return wire == swarm_PROFILE_TRIANGULAR ? TRAJ_TRIANGULAR : TRAJ_TRAPEZOIDAL;
}

static ehs_ctrl_kind controller(int32_t wire) {
  return wire == swarm_CTRL_PID ? EHS_CTRL_PID : wire == swarm_CTRL_MPC ? EHS_CTRL_MPC : EHS_CTRL_GAIN_SCHEDULED;
}

static unsigned joints(int32_t wire) {
  return ((wire & swarm_JOINT_J2) ? TSK_J2 : 0u) | ((wire & swarm_JOINT_J3) ? TSK_J3 : 0u) |
         ((wire & swarm_JOINT_EXTEND) ? TSK_X : 0u);
}

/* An unknown edge type stays unknown (-1): gd_init refuses it. */
static int edge_type(int32_t wire) {
  switch (wire) {
  case swarm_EDGE_TO_PARENT: return GD_EDGE_TREE_CHILD;
  case swarm_EDGE_TO_CHILD: return GD_EDGE_TREE_PARENT;
  case swarm_EDGE_CYCLE: return GD_EDGE_CLOSING;
  default: return -1;
  }
}

/* nav.h nav_vision.kind and .cam; anything else -1, which navigation
 * skips. */
static int32_t target_kind(int32_t wire) {
  return wire == swarm_TARGET_BUS ? NAV_TARGET_BUS : wire == swarm_TARGET_TIP ? NAV_TARGET_TIP : -1;
}

static int32_t camera(int32_t wire) {
  switch (wire) {
  case swarm_CAM_PLUS_X: return NAV_CAM_PLUS_X;
  case swarm_CAM_MINUS_X: return NAV_CAM_MINUS_X;
  case swarm_CAM_EHS0: return NAV_CAM_EHS0;
  case swarm_CAM_EHS1: return NAV_CAM_EHS1;
  case swarm_CAM_EHS2: return NAV_CAM_EHS2;
  case swarm_CAM_EHS3: return NAV_CAM_EHS3;
  default: return -1;
  }
}

int32_t acodec_mode(fsw_mode m) {
  switch (m) {
  case FSW_MODE_IDLE: return swarm_MODE_IDLE;
  case FSW_MODE_GOTO: return swarm_MODE_GOTO;
  case FSW_MODE_FREE_DRIFT: return swarm_MODE_FREE_DRIFT;
  case FSW_MODE_CAPTURE: return swarm_MODE_CAPTURE;
  case FSW_MODE_HOLD: return swarm_MODE_HOLD;
  case FSW_MODE_RELEASE: return swarm_MODE_RELEASE;
  case FSW_MODE_TRANSIT: return swarm_MODE_TRANSIT;
  case FSW_MODE_APPROACH: return swarm_MODE_APPROACH;
  case FSW_MODE_STATION: return swarm_MODE_STATION;
  case FSW_MODE_EXTEND: return swarm_MODE_EXTEND;
  case FSW_MODE_FAILED: return swarm_MODE_FAILED;
  case FSW_MODE_KEEP: return swarm_MODE_KEEP;
  case FSW_MODE_UNKNOWN: break;
  }
  return swarm_MODE_NONE;
}

fsw_mode acodec_mode_decode(int32_t wire) {
  switch (wire) {
  case swarm_MODE_IDLE: return FSW_MODE_IDLE;
  case swarm_MODE_GOTO: return FSW_MODE_GOTO;
  case swarm_MODE_FREE_DRIFT: return FSW_MODE_FREE_DRIFT;
  case swarm_MODE_CAPTURE: return FSW_MODE_CAPTURE;
  case swarm_MODE_HOLD: return FSW_MODE_HOLD;
  case swarm_MODE_RELEASE: return FSW_MODE_RELEASE;
  case swarm_MODE_TRANSIT: return FSW_MODE_TRANSIT;
  case swarm_MODE_APPROACH: return FSW_MODE_APPROACH;
  case swarm_MODE_STATION: return FSW_MODE_STATION;
  case swarm_MODE_EXTEND: return FSW_MODE_EXTEND;
  case swarm_MODE_FAILED: return FSW_MODE_FAILED;
  case swarm_MODE_KEEP: return FSW_MODE_KEEP;
  default: return FSW_MODE_UNKNOWN;
  }
}

int32_t acodec_nav_tier(nav_mode mode, nav_tier tier) {
  if (mode != NAV_ESTIMATED) return swarm_NAV_TRUTH;
  switch (tier) {
  case NAV_TIER_VISION: return swarm_NAV_VISION;
  case NAV_TIER_CAPTURE: return swarm_NAV_CAPTURE;
  case NAV_TIER_GNSS: break;
  }
  return swarm_NAV_GNSS;
}

/* AgentStatus.actuator_fault_mask: the flight software's bits are the wire's
 * (the detector's channel order, afd.h), checked here once. */
_Static_assert((1 << (3 * AFD_THRUSTER + 0)) == swarm_ACT_FAULT_THRUSTER_X &&
                   (1 << (3 * AFD_THRUSTER + 1)) == swarm_ACT_FAULT_THRUSTER_Y &&
                   (1 << (3 * AFD_THRUSTER + 2)) == swarm_ACT_FAULT_THRUSTER_Z &&
                   (1 << (3 * AFD_WHEEL + 0)) == swarm_ACT_FAULT_WHEEL_X &&
                   (1 << (3 * AFD_WHEEL + 1)) == swarm_ACT_FAULT_WHEEL_Y &&
                   (1 << (3 * AFD_WHEEL + 2)) == swarm_ACT_FAULT_WHEEL_Z && FSW_ACT_OUT == swarm_ACT_FAULT_OUT &&
                   FSW_ACT_THRUSTERS == (swarm_ACT_FAULT_THRUSTER_X | swarm_ACT_FAULT_THRUSTER_Y |
                                         swarm_ACT_FAULT_THRUSTER_Z) &&
                   FSW_ACT_WHEELS == (swarm_ACT_FAULT_WHEEL_X | swarm_ACT_FAULT_WHEEL_Y | swarm_ACT_FAULT_WHEEL_Z),
               "FSW_ACT_* and the IDL's ACT_FAULT_* differ");

const char *acodec_event_kind(fsw_event_kind k) {
  switch (k) {
  case FSW_EV_TASK_STARTED: return "task_started";
  case FSW_EV_TASK_DONE: return "task_done";
  case FSW_EV_TASK_FAILED: return "task_failed";
  case FSW_EV_MODE_CHANGE: return "mode_change";
  case FSW_EV_PLAN: return "plan";
  case FSW_EV_NAV_TIER: return "nav_tier";
  case FSW_EV_NAV_RESEED: return "nav_reseed";
  case FSW_EV_WHEEL_SAT_NEAR: return "wheel_saturation_near";
  case FSW_EV_FDI_DETECTED: return "fdi_detected";
  case FSW_EV_FDI_ISOLATED: return "fdi_isolated";
  case FSW_EV_FDI_READMITTED: return "fdi_readmitted";
  case FSW_EV_PORT_FAILED: return "port_failed";
  case FSW_EV_EDGE_UNMAKEABLE: return "edge_unmakeable";
  case FSW_EV_ACTUATOR_FAULT: return "actuator_fault";
  }
  return "?";
}

/* ---- Plan ---------------------------------------------------------------- */

/* The formation role (the slot and dock tasks) into out->role; no slot and
 * no dock: no role.  A role agent takes no other tasks (its guidance
 * appends them). */
static int decode_role(const swarm_Plan *m, int32_t id, acodec_plan *out, char *why, size_t why_len) {
  gd_role *r = &out->role;
  memset(r, 0, sizeof *r);
  r->id = id;
  r->undock_ns = -1;
  int slots = 0, others = 0;
  for (uint32_t i = 0; i < m->tasks._length; i++) {
    const swarm_Task *w = &m->tasks._buffer[i];
    if (w->kind == swarm_TASK_SLOT) {
      slots++;
      r->t0_ns = w->t_ns;
      memcpy(r->slot, w->pose, sizeof r->slot);
      memcpy(r->approach_dir, w->approach_dir, sizeof r->approach_dir);
      r->approach_m = w->tolerance_m;
      r->transit_s = 1e-9 * (double)w->duration_ns;
      r->root = (w->flags & swarm_SLOT_ROOT) != 0;
      r->keep = (w->flags & swarm_SLOT_KEEP) != 0;
      r->undock_ns = w->undock_ns;
    } else if (w->kind == swarm_TASK_DOCK) {
      if (r->n_docks == GD_MAX_DOCKS) {
        snprintf(why, why_len, "Plan has more than %d dock tasks", GD_MAX_DOCKS);
        return ACODEC_EDOCKS;
      }
      gd_dock *d = &r->docks[r->n_docks++];
      d->port = w->port;
      d->partner_id = w->partner;
      d->partner_port = w->partner_port;
      d->type = edge_type(w->edge_type);
      d->j2_rad = w->j2_rad;
      d->x_m = w->extend_m;
      d->deploy_s = 1e-9 * (double)w->duration_ns;
      d->capture_timeout_s = 1e-9 * (double)w->timeout_ns;
      d->current_A = w->current_A;
    } else {
      others++;
    }
  }
  if (slots == 0 && r->n_docks == 0) return ACODEC_OK;
  if (slots != 1 || others > 0) {
    snprintf(why, why_len,
             "Plan: a formation role needs exactly one slot task and no other tasks than docks "
             "(got %d slots, %d others)",
             slots, others);
    return ACODEC_EROLE;
  }
  out->has_role = 1;
  return ACODEC_OK;
}

int acodec_plan_decode(const swarm_Plan *m, int32_t id, acodec_plan *out, char *why, size_t why_len) {
  if (m == NULL || out == NULL || why == NULL) return ACODEC_EINVAL;
  memset(out, 0, sizeof *out);
  why[0] = 0;
  int rc = decode_role(m, id, out, why, why_len);
  if (rc < 0) return rc;
  const size_t n_all = m->tasks._length;
  tsk_task *t = calloc(n_all ? n_all : 1, sizeof *t);
  if (t == NULL) {
    snprintf(why, why_len, "%s", acodec_strerror(ACODEC_ENOMEM));
    return ACODEC_ENOMEM;
  }
  size_t n = 0;
  for (size_t i = 0; i < n_all; i++) {
    const swarm_Task *w = &m->tasks._buffer[i];
    if (w->kind == swarm_TASK_SLOT || w->kind == swarm_TASK_DOCK) continue; /* the role's */
    if (task_kind(w->kind, &t[n].kind) < 0) {
      snprintf(why, why_len, "Plan task %zu has an unknown kind %d", i, (int)w->kind);
      free(t);
      return ACODEC_EKIND;
    }
    t[n].t0_ns = w->t_ns;
    t[n].T_ns = w->duration_ns;
    t[n].tol_m = w->tolerance_m;
    t[n].tol_rad = w->tolerance_rad;
    memcpy(t[n].pose, w->pose, sizeof t[n].pose);
    t[n].profile = profile(w->profile);
    t[n].port = w->port;
    t[n].joints = joints(w->joints);
    t[n].j2_rad = w->j2_rad;
    t[n].j3_rad = w->j3_rad;
    t[n].x_m = w->extend_m;
    t[n].ctrl = controller(w->controller);
    t[n].partner = w->partner;
    t[n].partner_port = w->partner_port;
    t[n].current_A = w->current_A;
    t[n].timeout_ns = w->timeout_ns;
    n++;
  }
  out->tasks = t;
  out->n_tasks = n;
  out->revision = m->revision;
  out->effect_tick = m->effect_tick;
  out->structure_edges = m->structure_edges;
  const size_t nm = m->members._length;
  out->members = calloc(nm ? nm : 1, sizeof *out->members);
  if (out->members == NULL) {
    free(t);
    out->tasks = NULL;
    snprintf(why, why_len, "%s", acodec_strerror(ACODEC_ENOMEM));
    return ACODEC_ENOMEM;
  }
  for (size_t i = 0; i < nm; i++) out->members[i] = m->members._buffer[i];
  out->n_members = nm;
  out->member_slot_L = NULL;
  if (nm > 0 && m->member_slot_L._length == 3 * nm) {
    out->member_slot_L = calloc(nm, sizeof *out->member_slot_L);
    if (out->member_slot_L == NULL) {
      free(t);
      free(out->members);
      out->tasks = NULL;
      out->members = NULL;
      snprintf(why, why_len, "%s", acodec_strerror(ACODEC_ENOMEM));
      return ACODEC_ENOMEM;
    }
    for (size_t i = 0; i < nm; i++)
      for (int k = 0; k < 3; k++) out->member_slot_L[i][k] = m->member_slot_L._buffer[3 * i + (size_t)k];
  }
  return ACODEC_OK;
}

void acodec_plan_free(acodec_plan *p) {
  if (p == NULL) return;
  free(p->tasks);
  free(p->members);
  free(p->member_slot_L);
  p->tasks = NULL;
  p->members = NULL;
  p->member_slot_L = NULL;
  p->n_tasks = 0;
  p->n_members = 0;
}

fsw_plan acodec_plan_view(const acodec_plan *p) {
  const fsw_plan v = {p->tasks, p->n_tasks, p->has_role ? &p->role : NULL, p->revision, p->effect_tick,
                      p->structure_edges, p->members, p->n_members,
                      (const double(*)[3])p->member_slot_L};
  return v;
}

/* ---- Sensors, AgentStatus, Command ---------------------------------------- */

void acodec_sensors_decode(const swarm_Sensors *m, fsw_in *o) {
  memset(o, 0, sizeof *o);
  o->tick = m->tick;
  o->t_ns = m->t_ns;
  o->dropped = m->dropped != 0;
  memcpy(o->r_LVLH, m->r_LVLH, sizeof o->r_LVLH);
  memcpy(o->v_LVLH, m->v_LVLH, sizeof o->v_LVLH);
  memcpy(o->q_LVLH_B, m->q_LVLH_B, sizeof o->q_LVLH_B);
  memcpy(o->omega_B, m->omega_B, sizeof o->omega_B);
  for (int p = 0; p < FSW_MAX_PORTS; p++) {
    o->ehs_q3_rad[p] = m->ehs_q3_rad[p];
    o->ehs_q2_rad[p] = m->ehs_q2_rad[p];
    o->ehs_y_m[p] = m->ehs_y_m[p];
    o->ehs_q3d_radps[p] = m->ehs_q3d_radps[p];
    o->ehs_q2d_radps[p] = m->ehs_q2d_radps[p];
    o->ehs_yd_mps[p] = m->ehs_yd_mps[p];
    o->latched[p] = m->latched[p] != 0;
    o->latch_peer[p] = m->latch_peer[p];
    o->latch_peer_port[p] = m->latch_peer_port[p];
    o->tip_dist_m[p] = m->tip_dist_m[p];
    o->coil_i_A[p] = m->coil_i_A[p];
  }
  o->mag_valid = m->mag_valid != 0;
  memcpy(o->mag_B_T, m->mag_B_T, sizeof o->mag_B_T);
  memcpy(o->wheel_h_B, m->wheel_h_B, sizeof o->wheel_h_B);
  o->gnss_valid = m->gnss_valid;
  o->gnss_t_ns = m->gnss_t_ns;
  memcpy(o->gnss_r_LVLH, m->gnss_r_LVLH, sizeof o->gnss_r_LVLH);
  memcpy(o->gnss_v_LVLH, m->gnss_v_LVLH, sizeof o->gnss_v_LVLH);
  o->gyro_valid = m->gyro_valid;
  memcpy(o->gyro_B, m->gyro_B, sizeof o->gyro_B);
  o->star_valid = m->star_valid;
  memcpy(o->star_q_LVLH_B, m->star_q_LVLH_B, sizeof o->star_q_LVLH_B);
  const uint32_t nv = m->vision._length < NAV_MAX_VISION ? m->vision._length : NAV_MAX_VISION;
  o->n_vision = (int)nv;
  for (uint32_t k = 0; k < nv; k++) {
    const swarm_VisionTarget *t = &m->vision._buffer[k];
    nav_vision *v = &o->vision[k];
    v->owner = t->owner;
    v->kind = target_kind(t->kind);
    v->port = t->port;
    v->cam = camera(t->cam);
    memcpy(v->p_B, t->p_B, sizeof v->p_B);
    v->sigma_m = t->sigma_m;
  }
}

int acodec_run_ended(const swarm_Sensors *m) {
  return m->run_state != swarm_RUN_RUNNING && m->run_state != swarm_RUN_OUT;
}

int acodec_run_out(const swarm_Sensors *m) { return m->run_state == swarm_RUN_OUT; }

void acodec_status_decode(const swarm_AgentStatus *m, fsw_peer_status *o) {
  memset(o, 0, sizeof *o);
  o->agent = m->agent;
  o->tick = m->tick;
  o->t_ns = m->t_ns;
  o->mode = acodec_mode_decode(m->mode);
  o->nav_truth = m->nav_tier == swarm_NAV_TRUTH;
  memcpy(o->r_LVLH, m->r_est_LVLH, sizeof o->r_LVLH);
  memcpy(o->v_LVLH, m->v_est_LVLH, sizeof o->v_LVLH);
  memcpy(o->q_LVLH_B, m->q_est_LVLH_B, sizeof o->q_LVLH_B);
  memcpy(o->P_diag, m->P_diag, sizeof o->P_diag);
  memcpy(o->tip_LVLH, m->tip_est_LVLH, sizeof o->tip_LVLH);
  memcpy(o->wheel_h_B, m->wheel_h_B, sizeof o->wheel_h_B);
  o->latched_mask = m->latched_mask;
  o->joined = m->joined;
  o->failed_port_mask = m->failed_port_mask;
  o->lost_edge_mask = m->lost_edge_mask;
  o->actuator_fault_mask = m->actuator_fault_mask;
}

void acodec_command_encode(int32_t agent, int64_t tick, int64_t t_ns, const fsw_command *c, swarm_Command *m) {
  memset(m, 0, sizeof *m);
  m->agent = agent;
  m->tick = tick;
  m->t_ns = t_ns;
  memcpy(m->force_B, c->force_B, sizeof m->force_B);
  memcpy(m->torque_B, c->torque_B, sizeof m->torque_B);
  m->tasks_done = c->tasks_done;
  for (int p = 0; p < FSW_MAX_PORTS; p++) {
    m->ehs_f_y_N[p] = c->ehs_f_y_N[p];
    m->ehs_tau2_Nm[p] = c->ehs_tau2_Nm[p];
    m->ehs_tau3_Nm[p] = c->ehs_tau3_Nm[p];
    m->ehs_braked[p] = c->ehs_braked[p] != 0;
    m->coil_i_A[p] = c->coil_i_A[p];
  }
}

void acodec_status_encode(int32_t agent, int64_t tick, int64_t t_ns, const fsw_status *s, swarm_AgentStatus *m) {
  memset(m, 0, sizeof *m);
  m->agent = agent;
  m->tick = tick;
  m->t_ns = t_ns;
  m->mode = acodec_mode(s->mode);
  m->task_index = s->task_index;
  m->tasks_done = s->tasks_done;
  memcpy(m->r_est_LVLH, s->r_est_LVLH, sizeof m->r_est_LVLH);
  memcpy(m->v_est_LVLH, s->v_est_LVLH, sizeof m->v_est_LVLH);
  memcpy(m->q_est_LVLH_B, s->q_est_LVLH_B, sizeof m->q_est_LVLH_B);
  m->pos_error_m = s->pos_error_m;
  m->att_error_rad = s->att_error_rad;
  m->nav_tier = acodec_nav_tier(s->nav, s->nav_tier);
  memcpy(m->P_diag, s->P_diag, sizeof m->P_diag);
  memcpy(m->tip_est_LVLH, s->tip_est_LVLH, sizeof m->tip_est_LVLH);
  memcpy(m->wheel_h_B, s->wheel_h_B, sizeof m->wheel_h_B);
  m->nav_valid = s->nav_valid != 0;
  memcpy(m->r_nav_LVLH, s->r_nav_LVLH, sizeof m->r_nav_LVLH);
  memcpy(m->v_nav_LVLH, s->v_nav_LVLH, sizeof m->v_nav_LVLH);
  memcpy(m->P_nav_diag, s->P_nav_diag, sizeof m->P_nav_diag);
  m->nav_range_m = s->nav_range_m;
  m->latched_mask = s->latched_mask;
  m->joined = s->joined != 0;
  m->failed_port_mask = s->failed_port_mask;
  m->lost_edge_mask = s->lost_edge_mask;
  m->actuator_fault_mask = s->actuator_fault_mask;
  m->plan_rev = s->plan_rev;
}

void acodec_hello(int32_t agent, swarm_Command *c, swarm_AgentStatus *st) {
  memset(c, 0, sizeof *c);
  c->agent = agent;
  c->tick = -1;
  memset(st, 0, sizeof *st);
  st->agent = agent;
  st->tick = -1;
  st->mode = swarm_MODE_IDLE;
  st->task_index = -1;
  st->q_est_LVLH_B[0] = 1.0;
  st->nav_tier = swarm_NAV_TRUTH;
  st->nav_range_m = -1.0;
}
