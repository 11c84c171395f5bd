/* fsw.c — one cubesat's flight software (fsw.h): setup from the scenario
 * and the plan, and the control tick. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "formest.h"
#include "fsw_priv.h"
#include "orbit.h"
#include "sensors.h"
#include "vec.h"
#include "vehicle.h"

const char *fsw_strerror(int err) {
  switch (err) {
#define FSW_STR_(name, val, str) \
  case name: return str;
    FSW_ERRNO_MAP(FSW_STR_)
#undef FSW_STR_
  }
  return "unknown fsw error";
}

fsw_event *fsw__event(fsw_out *out, fsw_event_kind kind, const char *detail) {
  if (out->n_events >= FSW_MAX_EVENTS) return NULL;
  fsw_event *e = &out->events[out->n_events++];
  memset(e, 0, sizeof *e);
  e->kind = kind;
  e->port = -1;
  e->peer = 0;
  e->peer_port = -1;
  e->mode_from = e->mode_to = FSW_MODE_UNKNOWN;
  snprintf(e->detail, sizeof e->detail, "%s", detail ? detail : "");
  return e;
}

void fsw__diag(fsw_out *out, const char *fmt, ...) {
  if (out->n_diag >= FSW_MAX_DIAG) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(out->diag[out->n_diag++], FSW_TEXT_LEN, fmt, ap);
  va_end(ap);
}

static int is_compliant(tsk_port_mode m) {
  return m == TSK_PORT_CAPTURE || m == TSK_PORT_HOLD || m == TSK_PORT_RELEASE;
}

static const char *port_mode_name(tsk_port_mode m) {
  switch (m) {
  case TSK_PORT_BRAKED: return "braked";
  case TSK_PORT_TRACK: return "track";
  case TSK_PORT_CAPTURE: return "capture";
  case TSK_PORT_HOLD: return "hold";
  case TSK_PORT_RELEASE: return "release";
  }
  return "?";
}

static double clamp(double v, double lim) { return v > lim ? lim : v < -lim ? -lim : v; }

/* ---- setup ------------------------------------------------------------ */

static int fail(fsw_state *s, int err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int fail(fsw_state *s, int err, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(s->why, sizeof s->why, fmt, ap);
  va_end(ap);
  return err;
}

/* The role's checks and the whole structure's edge count. */
static int setup_role(fsw_state *s, const fsw_params *p, const gd_role *role) {
  s->role = *role;
  gd_default_params(&s->gp);
  const int rc = gd_init(&s->gs, &s->gp, &s->role);
  if (rc < 0) return fail(s, FSW_EROLE, "Plan: formation role: %s", gd_strerror(rc));
  s->has_role = 1;
  /* the whole structure's edges: every dock of the resolved scenario is one end */
  size_t ends = 0;
  for (size_t i = 0; i < p->scn->n_tasks; i++) ends += p->scn->tasks[i].kind == SCN_TASK_DOCK;
  s->structure_edges = (int)(ends / 2);
  return FSW_OK;
}

/* The task list: each coil current within the coil's strict limit
 * (magnet.h; the scenario refused it at load), then tsk_init. */
static int setup_tasks(fsw_state *s, const fsw_params *p, const fsw_plan *plan) {
  const scn_agent *me = &p->scn->agents[s->me];
  for (size_t i = 0; i < plan->n_tasks; i++) {
    const tsk_task *t = &plan->tasks[i];
    if (t->kind == TSK_MAGNET || t->kind == TSK_CAPTURE) {
      const mag_coil_cmd cc = {.powered = 1, .i_cmd_A = t->current_A};
      char why[128];
      if (mag_coil_validate(&s->coil, &cc, why, sizeof why) != MAG_OK)
        return fail(s, FSW_ECOIL, "Plan task %zu: %s", i, why);
    }
  }
  ehs_geom_for_mass(&s->geom, p->scn->vehicle.ehs_mass_kg);
  tsk_params tp;
  tsk_default_params(&tp, me->ehs_ports, ehs_x_folded(&s->geom), mag_coil_cancel_current_A(&s->coil));
  if (tsk_init(&s->tasks, &tp, plan->tasks, plan->n_tasks, me->pose) < 0)
    return fail(s, FSW_EPLAN, "Plan has a task this cubesat cannot run (a port it lacks, "
                              "a bad current or timeout)");
  return FSW_OK;
}

static int plan_uses(const fsw_state *s, int port, ehs_ctrl_kind k) {
  for (size_t i = 0; i < s->tasks.n; i++)
    if (s->tasks.task[i].kind == TSK_EHS && s->tasks.task[i].port == port && s->tasks.task[i].ctrl == k) return 1;
  return 0;
}

/* Navigation, the transit, keeping, the bus controller and the EHS joint
 * controllers for this cubesat. */
static int setup_control(fsw_state *s, const fsw_params *p) {
  const scn_scenario *scn = p->scn;
  const scn_agent *me = &scn->agents[s->me];
  double mass, com[3], I[3][3];
  veh_mass_properties(&scn->vehicle, me->ehs_ports, &mass, com, I); /* folded */
  s->dt_s = 1.0 / scn->control_hz;
  s->mass_kg = mass;
  const int estimated = scn->navigation == SCN_NAV_ESTIMATED;
  /* the reference orbit's mean motion (0 for orbit none), as the world's */
  orbit_params op;
  const int orc = orbit_params_init(&op, scn->orbit == SCN_ORBIT_CW ? ORBIT_CW : ORBIT_NONE, scn->altitude_km);
  if (orc != ORBIT_OK) return fail(s, FSW_ESETUP, "orbit: %s", orbit_strerror(orc));
  const double n_radps = op.n_radps;
  nav_params_default(&s->np, estimated ? NAV_ESTIMATED : NAV_TRUTH, n_radps, s->dt_s);
  if (estimated) {
    /* the honest prior: the scenario's initial pose, trusted only to the
     * filter's initial sigmas (nav.h "init") */
    s->np.prior.valid = 1;
    memcpy(s->np.prior.r, me->pose, sizeof s->np.prior.r);
    memcpy(s->np.prior.v, me->velocity, sizeof s->np.prior.v);
    att_quat_from_euler(me->pose + 3, s->np.prior.q);
    s->np.prior.t_ns = 0;
  }
  if (estimated) {
    /* fault detection's dropout tests at the rates this scenario's sensors
     * give (3.5 fix periods of GNSS, 7.5 of the star tracker: the defaults
     * at 1 Hz and 5 Hz); a disabled sensor is never expected */
    sens_params sp;
    sens_default_params(&sp);
    for (size_t k = 0; k < scn->n_sensor_keys; k++) /* checked at load */
      (void)sens_param_set(&sp, scn->sensor_keys[k].name, scn->sensor_keys[k].value);
    s->np.fdi_gnss.max_gap_s = sp.gnss.enabled ? 3.5 * fmax(sp.gnss.period_s, s->dt_s) : INFINITY;
    s->np.fdi_star.max_gap_s = sp.star.enabled ? 7.5 * fmax(sp.star.period_s, s->dt_s) : INFINITY;
    if (!sp.vision.enabled) s->np.fdi_vision.max_gap_s = INFINITY;
  }
  if (nav_init(&s->ns, &s->np) < 0) return fail(s, FSW_ESETUP, "navigation: bad parameters");
  /* formation role: the transit planner and the keeping law */
  s->approach_task = -1;
  for (int q = 0; q < FSW_MAX_PORTS; q++) s->port_task[q] = -1;
  ctrl_keep_default_params(&s->kp, n_radps);
  s->kp.dump_f_max_N = 0.1 * scn->vehicle.thrust_max_N;
  s->own.tick = -1;
  if (s->has_role) {
    s->dump_r = calloc(scn->n_agents, sizeof *s->dump_r);
    s->dump_F = calloc(scn->n_agents, sizeof *s->dump_F);
    if (s->dump_r == NULL || s->dump_F == NULL) return fail(s, FSW_ENOMEM, "%s", fsw_strerror(FSW_ENOMEM));
    /* half the per-axis thrust: the body axes are not LVLH's, and the
     * feedback needs the rest */
    tr_default_params(&s->trp, n_radps, 0.5 * scn->vehicle.thrust_max_N / mass);
    const int tr = tr_init(&s->tr, &s->trp);
    if (tr < 0) return fail(s, FSW_ESETUP, "transit: %s", tr_strerror(tr));
    s->tr_ready = 1;
  }
  s->last_nav_err = 0;
  s->tier_announced = NAV_TIER_GNSS;
  for (int k = 0; k < 4; k++) s->cmd_hist[k].tick = -1;
  ctrl_default_params(&s->cp, mass, I, scn->vehicle.thrust_max_N, scn->vehicle.torque_max_Nm,
                      (double)scn->control_hz);
  s->cp.n_radps = n_radps; /* the attitude reference turns with LVLH */
  ctrl_reset(&s->cs);
  /* EHS joint controllers: one per port and J1 kind; the MPC's workspace
   * only where the plan asks for it. */
  s->n_ports = me->ehs_ports;
  for (int q = 0; q < s->n_ports; q++) {
    double C[3];
    veh_ehs_box_centre(&scn->vehicle, q, C);
    for (int i = 0; i < 3; i++) {
      s->arm_B[q][i] = C[i] - com[i];
      s->box_C_B[q][i] = C[i];
    }
  }
  for (int q = 0; q < s->n_ports; q++)
    for (int k = 0; k < 3; k++) {
      ehs_ctrl_default_params(&s->ep[q][k], &s->geom, (ehs_ctrl_kind)k, scn->vehicle.j1_force_limit_N,
                              scn->vehicle.joint_torque_limit_Nm, (double)scn->control_hz);
      if (k == EHS_CTRL_MPC && !plan_uses(s, q, EHS_CTRL_MPC)) s->ep[q][k].kind = EHS_CTRL_GAIN_SCHEDULED;
      const int er = ehs_ctrl_init(&s->es[q][k], &s->ep[q][k]);
      if (er < 0) return fail(s, FSW_ESETUP, "EHS control port %d: %s", q, ehs_ctrl_strerror(er));
    }
  ehs_ctrl_comp_default_params(&s->cp_comp, &s->geom, scn->vehicle.j1_force_limit_N,
                               scn->vehicle.joint_torque_limit_Nm, (double)scn->control_hz);
  for (int q = 0; q < s->n_ports; q++) {
    if (ehs_ctrl_comp_init(&s->cs_comp[q], &s->cp_comp) < 0)
      return fail(s, FSW_ESETUP, "EHS compliant control: bad parameters");
    s->port_mode[q] = TSK_PORT_BRAKED;
  }
  s->uses_link = estimated || s->has_role;
  return s->uses_link ? fsw__partners_init(s, p) : FSW_OK;
}

int fsw_init(fsw_state *s, const fsw_params *p, const fsw_plan *plan) {
  if (s == NULL) return FSW_EINVAL;
  memset(s, 0, sizeof *s);
  s->link_tick = -1;
  if (p == NULL || p->scn == NULL || plan == NULL || (plan->n_tasks > 0 && plan->tasks == NULL))
    return fail(s, FSW_EINVAL, "%s", fsw_strerror(FSW_EINVAL));
  s->id = p->id;
  const scn_agent *me = scn_find_agent(p->scn, p->id);
  if (me == NULL) return fail(s, FSW_EAGENT, "not an agent of scenario %s", p->scn->name);
  s->me = (size_t)(me - p->scn->agents);
  mag_coil_default(&s->coil);
  int rc = plan->role != NULL ? setup_role(s, p, plan->role) : FSW_OK;
  if (rc == FSW_OK) rc = setup_tasks(s, p, plan);
  if (rc == FSW_OK) rc = setup_control(s, p);
  if (rc == FSW_ENOMEM) fail(s, rc, "%s", fsw_strerror(rc));
  return rc;
}

const char *fsw_why(const fsw_state *s) { return s != NULL ? s->why : ""; }
int fsw_uses_link(const fsw_state *s) { return s != NULL && s->uses_link; }
int64_t fsw_link_tick(const fsw_state *s) { return s != NULL ? s->link_tick : -1; }

void fsw_fini(fsw_state *s) {
  if (s == NULL) return;
  for (int q = 0; q < FSW_MAX_PORTS; q++)
    for (int k = 0; k < 3; k++) ehs_ctrl_fini(&s->es[q][k]);
  nav_fini(&s->ns);
  if (s->tr_ready) tr_fini(&s->tr);
  s->tr_ready = 0;
  free(s->partners);
  free(s->nav_partners);
  free(s->dump_r);
  free(s->dump_F);
  s->dump_r = s->dump_F = NULL;
  s->partners = NULL;
  s->nav_partners = NULL;
  s->n_partners = 0;
  tsk_fini(&s->tasks);
}

/* ---- the tick ------------------------------------------------------------ */

/* One task event; a port task names its port (and a capture its partner). */
static void task_event(const fsw_state *s, fsw_out *out, fsw_event_kind kind, long i, const char *why) {
  char detail[96];
  const tsk_task *t = &s->tasks.task[i];
  snprintf(detail, sizeof detail, "task %ld%s%s", i, why ? ": " : "", why ? why : "");
  fsw_event *e = fsw__event(out, kind, detail);
  if (e == NULL || t->kind == TSK_GOTO) return;
  e->port = t->port;
  if (t->kind == TSK_CAPTURE) {
    e->peer = t->partner;
    e->peer_port = t->partner_port;
  }
}

static void task_events(const fsw_state *s, const fsw_in *in, const tsk_events *ev, fsw_out *out) {
  for (int i = 0; i < ev->n_started; i++) task_event(s, out, FSW_EV_TASK_STARTED, ev->started[i], NULL);
  for (int i = 0; i < ev->n_done; i++) task_event(s, out, FSW_EV_TASK_DONE, ev->done[i], NULL);
  for (int i = 0; i < ev->n_failed; i++) {
    const long k = ev->failed[i];
    const tsk_task *t = &s->tasks.task[k];
    const int late = t->timeout_ns > 0 && in->t_ns - t->t0_ns >= t->timeout_ns;
    const char *why = t->kind == TSK_CAPTURE ? (late ? "no latch before the timeout" : "superseded before the latch")
                                             : (late ? "still latched at the timeout" : "superseded before the unlatch");
    task_event(s, out, FSW_EV_TASK_FAILED, k, why);
  }
}

/* The broadcast mode and task_index of a task-driven cubesat: free drift;
 * else a port releasing, capturing or holding (first of those, over every
 * port), with that port's task; else goto with a goto in force, or idle. */
static void status_mode(const fsw_state *s, const scn_agent *me, const tsk_refs *ref, fsw_mode *mode,
                        int32_t *task) {
  static const tsk_port_mode order[3] = {TSK_PORT_RELEASE, TSK_PORT_CAPTURE, TSK_PORT_HOLD};
  static const fsw_mode as[3] = {FSW_MODE_RELEASE, FSW_MODE_CAPTURE, FSW_MODE_HOLD};
  *task = (int32_t)ref->cur_pose;
  if (me->free_drift) {
    *mode = FSW_MODE_FREE_DRIFT;
    return;
  }
  for (int o = 0; o < 3; o++)
    for (int q = 0; q < s->n_ports; q++)
      if (ref->port_mode[q] == order[o]) {
        *mode = as[o];
        *task = (int32_t)ref->cur_port[q];
        return;
      }
  *mode = ref->cur_pose >= 0 ? FSW_MODE_GOTO : FSW_MODE_IDLE;
}

/* Own tip of port q from the bus origin, body axes, from the encoders
 * (ehs_geom.h: the contact point at C + (x - x_folded/2) d). */
static void tip_B_of(const fsw_state *s, const fsw_in *in, int q, double tip[3]) {
  double a3[3], a2[3], d[3];
  ehs_axes_B(q, in->ehs_q3_rad[q], in->ehs_q2_rad[q], a3, a2, d);
  const double l = ehs_x_of_y(&s->geom, in->ehs_y_m[q]) - 0.5 * ehs_x_folded(&s->geom);
  for (int i = 0; i < 3; i++) tip[i] = s->box_C_B[q][i] + l * d[i];
}

/* The docking port (a compliant port of the previous tick) and its partner. */
static void dock_target(const fsw_state *s, const fsw_in *in, nav_sample *ns) {
  ns->dock_port = -1;
  ns->dock_partner = 0;
  ns->dock_partner_port = -1;
  if (!s->have_ref) return;
  for (int q = 0; q < s->n_ports; q++) {
    if (!is_compliant(s->last_ref.port_mode[q])) continue;
    ns->dock_port = q;
    if (in->latched[q] && in->latch_peer[q] > 0) {
      ns->dock_partner = in->latch_peer[q];
      ns->dock_partner_port = in->latch_peer_port[q];
    } else {
      const long ti = s->last_ref.cur_port[q];
      if (ti >= 0 && (size_t)ti < s->tasks.n && s->tasks.task[ti].kind == TSK_CAPTURE) {
        ns->dock_partner = s->tasks.task[ti].partner;
        ns->dock_partner_port = s->tasks.task[ti].partner_port;
      }
    }
    return;
  }
}

/* The navigation sample of this tick. */
static void nav_input(fsw_state *s, const fsw_params *p, const fsw_in *in, nav_sample *ns) {
  memset(ns, 0, sizeof *ns);
  ns->t_ns = in->t_ns;
  ns->valid = 1;
  ns->dropped = in->dropped != 0;
  memcpy(ns->r, in->r_LVLH, sizeof ns->r);
  memcpy(ns->v, in->v_LVLH, sizeof ns->v);
  memcpy(ns->q, in->q_LVLH_B, sizeof ns->q);
  memcpy(ns->w_B, in->omega_B, sizeof ns->w_B);
  ns->n_ports = s->n_ports;
  for (int q = 0; q < s->n_ports; q++) tip_B_of(s, in, q, ns->tip_B[q]);
  if (s->np.mode != NAV_ESTIMATED) return;
  ns->gnss_valid = in->gnss_valid;
  ns->gnss_t_ns = in->gnss_t_ns;
  memcpy(ns->gnss_r, in->gnss_r_LVLH, sizeof ns->gnss_r);
  memcpy(ns->gnss_v, in->gnss_v_LVLH, sizeof ns->gnss_v);
  ns->gyro_valid = in->gyro_valid;
  memcpy(ns->gyro_B, in->gyro_B, sizeof ns->gyro_B);
  ns->star_valid = in->star_valid;
  memcpy(ns->star_q, in->star_q_LVLH_B, sizeof ns->star_q);
  ns->n_vision = in->n_vision;
  memcpy(ns->vision, in->vision, (size_t)in->n_vision * sizeof ns->vision[0]);
  /* the command the world applied over (k - 1, k]: that of tick k - 1 - latency */
  const int64_t kc = in->tick - 1 - (int64_t)p->scn->command_latency_ticks;
  if (kc >= 0 && s->cmd_hist[kc % 4].tick == kc)
    for (int i = 0; i < 3; i++) ns->a_cmd_B[i] = s->cmd_hist[kc % 4].f_net_B[i] / s->mass_kg;
  for (int q = 0; q < s->n_ports; q++) {
    ns->latched[q] = in->latched[q] != 0;
    ns->latch_peer[q] = in->latch_peer[q];
    ns->latch_peer_port[q] = in->latch_peer_port[q];
  }
  dock_target(s, in, ns);
  ns->n_partners = fsw__gather_partners(s, in->tick);
  ns->partners = s->nav_partners;
}

/* Port modes of this tick: an event per change; entering compliance
 * anchors J2/J3 at the joints of this tick; back to position control after
 * compliance, no integrator is left over from the ehs task before. */
static void port_modes(fsw_state *s, const scn_agent *me, const tsk_refs *ref, fsw_out *out) {
  for (int q = 0; q < s->n_ports; q++) {
    if (ref->port_mode[q] != s->port_mode[q]) {
      char detail[48];
      snprintf(detail, sizeof detail, "port %d: %s -> %s", q, port_mode_name(s->port_mode[q]),
               port_mode_name(ref->port_mode[q]));
      fsw_event *e = fsw__event(out, FSW_EV_MODE_CHANGE, detail);
      if (e != NULL) e->port = q;
      if (is_compliant(ref->port_mode[q]) && !is_compliant(s->port_mode[q])) ehs_ctrl_comp_reset(&s->cs_comp[q]);
      if (ref->port_mode[q] == TSK_PORT_TRACK && is_compliant(s->port_mode[q]))
        for (int k = 0; k < 3; k++) ehs_ctrl_reset(&s->es[q][k]);
    }
    s->port_mode[q] = ref->port_mode[q];
    if (!me->free_drift) out->cmd.coil_i_A[q] = ref->coil_A[q];
  }
}

/* Formation keeping (guid KEEP, the structure complete): the structure is
 * flown as one body -- its latched booms braked (no drive pushes through a
 * latch, nothing to feed forward), the thrusters on its centre of mass and
 * orientation (ctrl_keep_member_accel), each bus its attitude as it was
 * then.  1 keeping, with the thrust keep_f_B [N] body axes. */
static int keeping(fsw_state *s, const fsw_params *p, const fsw_in *in, const nav_estimate *e, tsk_refs *ref,
                   double keep_f_B[3], double keep_t_B[3], fsw_out *out) {
  if (!s->has_role || s->go.mode != GD_KEEP) return 0;
  double com[3], comd[3];
  int complete = 0;
  if (fsw__structure_state(s, in->tick, e, com, comd, &complete) != 0 || !complete) return 0;
  if (!s->keep_on) {
    memcpy(s->keep_ref, com, sizeof s->keep_ref);
    for (int i = 0; i < 3; i++) s->keep_d[i] = e->r[i] - com[i];
    /* the attitude anchored at the same instant as the template: the
     * wheels and the thrusters then agree on where the structure is */
    memcpy(s->anchor_q, e->q, sizeof s->anchor_q);
    memcpy(ref->pose.q, e->q, sizeof ref->pose.q);
    char d[96];
    snprintf(d, sizeof d, "keeping the structure: centre of mass held at (%.3f, %.3f, %.3f) m", com[0], com[1],
             com[2]);
    fsw__event(out, FSW_EV_MODE_CHANGE, d);
  }
  s->keep_on = 1;
  double acc[3], f_L[3];
  ctrl_keep_member_accel(&s->kp, com, comd, s->keep_ref, e->r, e->v, s->keep_d, acc);
  for (int i = 0; i < 3; i++) f_L[i] = s->mass_kg * acc[i];
  /* momentum management from the broadcasts of the last tick (the own as
   * broadcast), so every member computes the same figures: dumping, the
   * torque against the members' summed wheel momentum allocated as forces
   * over them, each applying its own; sharing, a wheel torque toward the
   * members' mean momentum (summing to none) */
  double H_L[3], h_L[3], tau_L[3], share_L[3] = {0, 0, 0};
  int mine = -1;
  const int n = fsw__members_at(s, p, in->tick - 1, s->dump_r, H_L, &mine, h_L);
  memset(s->dump_F_L, 0, sizeof s->dump_F_L);
  if (n > 0) {
    ctrl_keep_dump_torque(&s->kp, H_L, tau_L);
    if (ctrl_keep_alloc(&s->kp, (const double(*)[3])s->dump_r, n, tau_L, s->dump_F, NULL) == CTRL_OK)
      memcpy(s->dump_F_L, s->dump_F[mine], sizeof s->dump_F_L);
    ctrl_keep_share_torque(&s->kp, h_L, H_L, n, share_L);
  }
  for (int i = 0; i < 3; i++) f_L[i] += s->dump_F_L[i];
  att_rotate_inv(e->q, f_L, keep_f_B);
  att_rotate_inv(e->q, share_L, keep_t_B);
  return 1;
}

/* wheel_saturation_near: a wheel beyond FSW_WHEEL_WARN of its capacity,
 * said once until every wheel is back below FSW_WHEEL_REARM.  A free
 * cubesat cannot dump (its thrusters act through its centre of mass); in a
 * kept structure the dumping has not held it. */
static void wheel_watch(fsw_state *s, const fsw_params *p, const fsw_in *in, fsw_out *out) {
  const double cap = p->scn->vehicle.wheel_capacity_Nms;
  if (!(cap > 0.0)) return;
  int axis = 0;
  for (int i = 1; i < 3; i++)
    if (fabs(in->wheel_h_B[i]) > fabs(in->wheel_h_B[axis])) axis = i;
  const double frac = fabs(in->wheel_h_B[axis]) / cap;
  if (frac < FSW_WHEEL_REARM) s->wheel_warned = 0;
  if (frac < FSW_WHEEL_WARN || s->wheel_warned) return;
  s->wheel_warned = 1;
  char d[FSW_TEXT_LEN];
  snprintf(d, sizeof d, "wheel %c at %.3f N m s, %.2f of its capacity %.3g N m s: %s", "xyz"[axis],
           in->wheel_h_B[axis], frac, cap,
           s->keep_on ? "the structure's dumping has not held it"
                      : "no dumping (the thrusters act through the centre of mass)");
  fsw__event(out, FSW_EV_WHEEL_SAT_NEAR, d);
}

/* Each EHS port's joint command; the drives' reactions on the bus
 * (-tau2 a2, -tau3 a3, -F_x d at C) summed into ff_f [N] and ff_t [N m]
 * for the bus controller to cancel, as commanded (the world applies them
 * saturated and with friction: the feedback takes the rest); a latched
 * port's extension force, not cancelled, into hold_f [N] (F_x d: the bus
 * feels -hold_f, which navigation's thrust acceleration takes in). */
/* The extension at which port q's boom meets its formation partner's (a
 * role's dock: its deployment target plus the standoff the capture
 * closes), NAN when no dock of the role is on q (scripted EHS tasks: the
 * hold stays at the latch's extension). */
static double meeting_extension(const fsw_state *s, const scn_scenario *scn, int q) {
  for (int d = 0; s->has_role && d < s->role.n_docks; d++)
    if (s->role.docks[d].port == q) return s->role.docks[d].x_m + scn->formation.standoff_m;
  return NAN;
}

static void joint_control(fsw_state *s, const scn_scenario *scn, const fsw_in *in, const tsk_refs *ref, int keep,
                          double ff_f[3], double ff_t[3], double hold_f[3], fsw_command *c) {
  const scn_agent *me = &scn->agents[s->me];
  for (int q = 0; q < s->n_ports && !me->free_drift; q++) {
    if (ref->port_mode[q] == TSK_PORT_BRAKED) continue; /* no task, or released: braked */
    if (keep && ref->port_mode[q] == TSK_PORT_HOLD) continue; /* the structure kept rigid */
    const int k = (int)ref->ctrl[q];
    const ehs_ctrl_meas jm = {in->ehs_q3_rad[q],    in->ehs_q2_rad[q],    in->ehs_y_m[q],
                              in->ehs_q3d_radps[q], in->ehs_q2d_radps[q], in->ehs_yd_mps[q]};
    ehs_ctrl_out jo;
    s->cs_comp[q].latched = ref->port_mode[q] == TSK_PORT_HOLD;
    s->cs_comp[q].x_hold_target_m = meeting_extension(s, scn, q);
    const int jr = is_compliant(ref->port_mode[q])
                       ? ehs_ctrl_comp_step(&s->cs_comp[q], &s->cp_comp, &jm, s->dt_s, &jo)
                       : ehs_ctrl_step(&s->es[q][k], &s->ep[q][k], &ref->joint[q], &jm, s->dt_s, &jo);
    if (jr < 0) continue; /* a bad encoder sample: braked this tick */
    c->ehs_braked[q] = 0;
    c->ehs_f_y_N[q] = jo.f_y_N;
    c->ehs_tau2_Nm[q] = jo.tau2_Nm;
    c->ehs_tau3_Nm[q] = jo.tau3_Nm;
    double a3[3], a2[3], d[3];
    ehs_axes_B(q, jm.q3, jm.q2, a3, a2, d);
    /* latched, the extension's force acts between this bus and the
     * structure and holds the edge's length: not cancelled */
    const int held = ref->port_mode[q] == TSK_PORT_HOLD;
    const double f_x = ehs_fx_of_fy(&s->geom, jm.y, jo.f_y_N);
    for (int i = 0; i < 3; i++) hold_f[i] += held ? f_x * d[i] : 0.0;
    const double f_ff = held ? 0.0 : f_x;
    double fd[3] = {f_ff * d[0], f_ff * d[1], f_ff * d[2]}, m_f[3];
    vec_cross(s->arm_B[q], fd, m_f); /* the reaction -F_x d acts at C, not at the COM */
    for (int i = 0; i < 3; i++) {
      ff_t[i] += jo.tau2_Nm * a2[i] + jo.tau3_Nm * a3[i] + m_f[i];
      ff_f[i] += fd[i];
    }
  }
}

/* Latched (a port in hold): the latches, not the thrusters, remove steady
 * position errors, so the position integrators are reset (with integral
 * action latched buses pushed against each other through the latches at
 * the integrators' clamp).  The attitude reference is re-anchored at the
 * attitude of the moment a latch is made and held without integral action
 * (two latched buses holding slightly different references fought through
 * the torsionally rigid boom until the wheels saturated). */
static void latched_hold(fsw_state *s, const nav_estimate *e, tsk_refs *ref) {
  int latched = 0;
  for (int q = 0; q < s->n_ports; q++) latched |= ref->port_mode[q] == TSK_PORT_HOLD;
  if (latched)
    for (int i = 0; i < 3; i++) pid_reset(&s->cs.pos[i]);
  if (latched) {
    if (s->latched_mask != s->anchor_mask) {
      memcpy(s->anchor_q, e->q, sizeof s->anchor_q);
      s->anchor_mask = s->latched_mask;
    }
    memcpy(ref->pose.q, s->anchor_q, sizeof ref->pose.q);
    memset(ref->pose.w_B, 0, sizeof ref->pose.w_B);
    memset(ref->pose.dw_B, 0, sizeof ref->pose.dw_B);
    for (int i = 0; i < 3; i++) pid_reset(&s->cs.att[i]);
  } else {
    s->anchor_mask = 0;
  }
}

/* A partner mode at its slot: the slot is where it holds (or its docks). */
static int at_slot(fsw_mode m) {
  return m == FSW_MODE_STATION || m == FSW_MODE_EXTEND || m == FSW_MODE_CAPTURE || m == FSW_MODE_HOLD ||
         m == FSW_MODE_KEEP;
}

/* The formation-relative estimate (formest.h; estimated navigation, a role
 * past its transit) over the dock partners at their slots whose relative
 * filter runs; returns how many it used (0: e untouched).  On their own estimates alone two partners settle with their
 * separation off by the difference of their errors (cm to dm on GNSS): a
 * latched pair's free extension lets it through to the edge, and a closing
 * edge's booms miss by it.  The tasks, the guidance's settling and the bus
 * controller use it; navigation, the broadcast, the transit and keeping keep
 * the own estimate.  Truth navigation has no relative filters: unchanged. */
#define FSW_FORM_W_ABS 0.2
static int formation_estimate(const fsw_state *s, const fsw_in *in, nav_estimate *e, ctrl_meas *part) {
  if (s->np.mode != NAV_ESTIMATED || !s->has_role || s->transit_on) return 0;
  const int gm = s->gs.mode;
  if (gm == GD_IDLE || gm == GD_TRANSIT || gm == GD_UNDOCK || gm == GD_FAILED) return 0;
  fe_partner fp[GD_MAX_DOCKS];
  double sr[GD_MAX_DOCKS][3], sv[GD_MAX_DOCKS][3];
  int n = 0;
  for (int d = 0; d < s->role.n_docks; d++) {
    const int32_t id = s->role.docks[d].partner_id;
    int dup = 0; /* two docks with the same partner count once */
    for (int k = 0; k < d; k++) dup |= s->role.docks[k].partner_id == id;
    const fsw_partner *pt = NULL;
    for (size_t j = 0; j < s->n_partners && !dup; j++)
      if (s->partners[j].id == id) pt = &s->partners[j];
    if (pt == NULL || !pt->has_slot) continue;
    const fsw_status_rec *st = fsw__partner_status(pt, in->tick);
    if (st == NULL || !at_slot(st->mode) || !nav_rel_state(&s->ns, &s->np, id, fp[n].rho_L, fp[n].rhod_L))
      continue;
    (void)nav_rel_sigma(&s->ns, &s->np, id, sr[n], sv[n]); /* runs when the state does (nav.h) */
    memcpy(fp[n].slot_L, pt->slot_L, sizeof fp[n].slot_L);
    n++;
  }
  if (n == 0) return 0;
  /* the partners' part alone (w = 0) and its sigmas, for the controller */
  memcpy(part->r_rel, e->r, sizeof part->r_rel);
  memcpy(part->v_rel, e->v, sizeof part->v_rel);
  (void)fe_mix(0.0, fp, n, part->r_rel, part->v_rel);
  (void)fe_mix_sigma(0.0, sr, sv, n, e->P_fused_diag, part->sigma_rel_r_m, part->sigma_rel_v_mps);
  part->w_rel = 1.0 - FSW_FORM_W_ABS;
  fe_mix(FSW_FORM_W_ABS, fp, n, e->r, e->v);
  return n;
}

/* The noise band's cap for a 3-d position tolerance tol [m]: two
 * neighbours each within tol / (2 sqrt 3) per axis of their poses keep
 * their separation within tol. */
static double pair_band(double tol_m) { return tol_m / (2.0 * sqrt(3.0)); }

/* Guidance and control of a tick with a valid estimate: the references,
 * the port modes, the joints and the bus. */
static void control(fsw_state *s, const fsw_params *p, const fsw_in *in, const nav_estimate *e, tsk_refs *ref,
                    fsw_out *out) {
  const scn_agent *me = &p->scn->agents[s->me];
  fsw_command *c = &out->cmd;
  nav_estimate ef = *e; /* the formation-relative estimate */
  ctrl_meas m;
  memset(&m, 0, sizeof m);
  const int formed = formation_estimate(s, in, &ef, &m) > 0;
  tsk_meas tm;
  memset(&tm, 0, sizeof tm);
  memcpy(tm.r, ef.r, sizeof tm.r);
  memcpy(tm.q, e->q, sizeof tm.q);
  tm.n_ports = s->n_ports;
  for (int q = 0; q < s->n_ports; q++) {
    tm.joint[q][0] = in->ehs_q3_rad[q];
    tm.joint[q][1] = in->ehs_q2_rad[q];
    tm.joint[q][2] = ehs_x_of_y(&s->geom, in->ehs_y_m[q]);
    tm.latched[q] = in->latched[q] != 0;
    tm.latch_peer[q] = in->latch_peer[q];
    tm.latch_peer_port[q] = in->latch_peer_port[q];
    tm.tip_dist_m[q] = in->tip_dist_m[q];
  }
  s->latched_mask = 0;
  for (int q = 0; q < s->n_ports; q++) s->latched_mask |= (in->latched[q] != 0) << q;
  if (s->has_role) fsw__role_step(s, p, in, &ef, out);
  tsk_events ev;
  tsk_step(&s->tasks, in->t_ns, &tm, ref, &ev);
  task_events(s, in, &ev, out);
  if (s->transit_on) { /* the transit's plan is the pose reference */
    traj_ref tref;
    if (tr_ref(&s->tr, in->t_ns, &tref) == 0) ref->pose = tref;
  }
  port_modes(s, me, ref, out);
  double keep_f_B[3], keep_t_B[3] = {0, 0, 0};
  const int keep = keeping(s, p, in, e, ref, keep_f_B, keep_t_B, out);
  double ff_f[3] = {0, 0, 0}, ff_t[3] = {0, 0, 0}, hold_f[3] = {0, 0, 0};
  joint_control(s, p->scn, in, ref, keep, ff_f, ff_t, hold_f, c);
  latched_hold(s, e, ref);
  double f_net[3] = {0, 0, 0};
  if (!me->free_drift && !me->bus_passive) {
    /* On the formation-relative estimate the controller gets its two
     * parts (ctrl_meas): the own estimate at weight w, unbanded, and the
     * partners' part at 1 - w with a band of its own sigmas.  The band
     * answers the relative filters' noise (cm at 10 m by vision) and
     * leaves a pair's separation within it; the own part holds the common
     * position, which only the own estimate knows (a band on the mix
     * would let two partners that see only each other drift together by
     * band / w).  Off it: the own estimate, banded by its sigmas. */
    memcpy(m.r, e->r, sizeof m.r);
    memcpy(m.v, e->v, sizeof m.v);
    memcpy(m.q, e->q, sizeof m.q);
    memcpy(m.w_B, e->w_B, sizeof m.w_B);
    for (int i = 0; i < 3; i++) { /* the noise band (ctrl.h): 0 in truth navigation */
      m.sigma_r_m[i] = formed ? 0.0 : sqrt(e->P_fused_diag[i]);
      m.sigma_v_mps[i] = formed ? 0.0 : sqrt(e->P_fused_diag[3 + i]);
    }
    /* The noise band is never wider than the goto in force allows: two
     * neighbours each within tol / (2 sqrt 3) per axis of their poses keep
     * their separation within the goto's 3-d position tolerance tol.  A
     * transit plan or the initial hold sets none.  On the
     * formation-relative estimate the partners' part's band is never wider
     * than the station's tolerance allows.  Latched on the own
     * estimate it stays as wide as that estimate's sigmas: two latched
     * buses each on its own filter would otherwise push against each
     * other through the latch, each toward where its filter puts its
     * pose (the dock pair's hold: 5 g of its 9.5), while the latch and
     * the booms hold the pair's shape. */
    ctrl_params cp = s->cp;
    if (!s->transit_on && ref->cur_pose >= 0 && s->tasks.task[ref->cur_pose].kind == TSK_GOTO &&
        s->tasks.task[ref->cur_pose].tol_m > 0.0)
      cp.band_max_m = pair_band(s->tasks.task[ref->cur_pose].tol_m);
    /* A transit's end within the cameras' range: the approach that follows
     * asks its tolerance, and in a ring the neighbours sit at the edge of
     * the cameras' cones (30.4 deg of 30 from a folded boom), so a bus
     * wandering through a band sized by the absolute sigmas (~0.2 m) lost
     * sight of its partner for seconds (vision -> GNSS and back). */
    if ((s->transit_on && s->has_role && s->ns.tier != NAV_TIER_GNSS) || formed)
      cp.band_max_m = fmin(cp.band_max_m, pair_band(s->gp.station_tol_m));
    ctrl_out o;
    ctrl_step(&s->cs, &cp, &ref->pose, &m, s->dt_s, &o);
    s->ctrl_m = m;
    s->ctrl_band_max_m = cp.band_max_m;
    if (keep) memcpy(o.force_B, keep_f_B, sizeof o.force_B);
    if (keep)
      for (int i = 0; i < 3; i++) o.torque_B[i] += keep_t_B[i];
    for (int i = 0; i < 3; i++) {
      /* resumed latched on a coarse estimate: no thrust (fsw_role.c) */
      c->force_B[i] = s->resume_wait ? 0.0 : clamp(o.force_B[i] + ff_f[i], s->cp.thrust_max_N);
      c->torque_B[i] = clamp(o.torque_B[i] + ff_t[i], s->cp.torque_max_Nm);
      /* the feed-forward cancels the drives' reaction; a latched
       * extension's is not cancelled and acts on the bus */
      f_net[i] = c->force_B[i] - ff_f[i] - hold_f[i];
    }
  }
  s->cmd_hist[in->tick % 4].tick = in->tick;
  memcpy(s->cmd_hist[in->tick % 4].f_net_B, f_net, sizeof f_net);
  s->last_ref = *ref;
  s->have_ref = 1;
}

/* A navigation fault detection (then isolation) or re-admission as events
 * (docs/outputs.md, "Event kinds"): the sensor, the statistic and its
 * threshold, and what navigation falls back on. */
static void fdi_events(const fsw_state *s, const nav_estimate *e, const nav_fdi_event *f, fsw_out *out) {
  char who[32], d[FSW_TEXT_LEN];
  if (f->sensor == NAV_SENSOR_VISION) snprintf(who, sizeof who, "vision of %d", (int)f->partner);
  else snprintf(who, sizeof who, "%s", nav_sensor_name(f->sensor));
  const fdi_params *fp = f->sensor == NAV_SENSOR_GNSS   ? &s->np.fdi_gnss
                         : f->sensor == NAV_SENSOR_STAR ? &s->np.fdi_star
                                                        : &s->np.fdi_vision;
  fsw_event *ev;
  if (f->event == FDI_EV_READMITTED) {
    snprintf(d, sizeof d, "%s: NIS sum %.4g <= %.4g over %d fixes of %d dof (p %.2g)", who, f->stat, f->thr, f->n,
             f->dof, fp->p_readmit);
    if ((ev = fsw__event(out, FSW_EV_FDI_READMITTED, d)) != NULL) ev->peer = f->partner;
    return;
  }
  if (f->cause == FDI_CAUSE_DROPOUT)
    snprintf(d, sizeof d, "%s: dropout, no fix for %.3g s > %.3g s", who, f->stat, f->thr);
  else
    snprintf(d, sizeof d, "%s: NIS sum %.4g > %.4g over %d fixes of %d dof (p_fa %.2g)", who, f->stat, f->thr, f->n,
             f->dof, fp->p_fa);
  if ((ev = fsw__event(out, FSW_EV_FDI_DETECTED, d)) != NULL) ev->peer = f->partner;
  if (!f->isolated) return; /* detected, still fused (the star tracker: nav.h fdi_star) */
  if (f->sensor == NAV_SENSOR_GNSS)
    snprintf(d, sizeof d, "%s not fused: position on %s", who,
             e->n_rel_used > 0 ? "the partners' relative estimates and propagation" : "propagation alone");
  else
    snprintf(d, sizeof d, "%s not fused: tier falls back from vision when no other partner is seen", who);
  if ((ev = fsw__event(out, FSW_EV_FDI_ISOLATED, d)) != NULL) ev->peer = f->partner;
}

/* A tier hand-over and a re-seed of estimated navigation as events, with
 * the estimate's 1-sigma position (the mean variance of the three axes). */
static void nav_events(fsw_state *s, const nav_estimate *e, fsw_out *out) {
  if (s->np.mode != NAV_ESTIMATED) return;
  const nav_tier before = s->tier_announced;
  s->tier_announced = s->ns.tier;
  const double sig = sqrt((e->P_fused_diag[0] + e->P_fused_diag[1] + e->P_fused_diag[2]) / 3.0);
  char d[FSW_TEXT_LEN];
  if (s->ns.tier != before) {
    snprintf(d, sizeof d, "%s -> %s: sigma %.3g m, range %.3g m", ekf_tier_name(before), ekf_tier_name(s->ns.tier),
             sig, e->range_m);
    fsw__event(out, FSW_EV_NAV_TIER, d);
  }
  if (e->reseeded_att) {
    snprintf(d, sizeof d, "attitude re-seeded from the star tracker after %d rejected fixes", s->np.reseed_star_n);
    fsw__event(out, FSW_EV_NAV_RESEED, d);
  }
  if (e->reseeded_pos) {
    snprintf(d, sizeof d, "position and velocity re-seeded from GNSS after %d rejected fixes", s->np.reseed_gnss_n);
    fsw__event(out, FSW_EV_NAV_RESEED, d);
  }
  for (int i = 0; i < e->n_fdi; i++) fdi_events(s, e, &e->fdi[i], out);
}

/* The sample a dropped one stands for (fsw_step): the last with
 * measurements at this tick, nothing measured, the truth pose propagated
 * (first order; the frame's own rotation, below 1e-4 rad a tick, is
 * neglected).  0 when there is none yet. */
static int held_sample(const fsw_state *s, const fsw_in *in, fsw_in *h) {
  if (!s->have_held) return 0;
  *h = s->held;
  h->tick = in->tick;
  h->t_ns = in->t_ns;
  h->dropped = 1;
  h->gnss_valid = h->gyro_valid = h->star_valid = 0;
  h->n_vision = 0;
  const double dt = 1e-9 * (double)(in->t_ns - s->held.t_ns);
  double rv[3], dq[4];
  for (int i = 0; i < 3; i++) {
    h->r_LVLH[i] += h->v_LVLH[i] * dt;
    rv[i] = h->omega_B[i] * dt;
  }
  att_quat_from_rotvec(rv, dq);
  att_quat_mul(s->held.q_LVLH_B, dq, h->q_LVLH_B);
  att_quat_normalize(h->q_LVLH_B);
  return 1;
}

int fsw_step(fsw_state *s, const fsw_params *p, const fsw_in *in_raw, fsw_out *out) {
  if (out == NULL) return FSW_EINVAL;
  memset(out, 0, sizeof *out);
  if (s == NULL || p == NULL || in_raw == NULL || p->scn == NULL || p->id != s->id ||
      s->me >= p->scn->n_agents || p->scn->agents[s->me].id != s->id)
    return FSW_EINVAL;
  if (s->stepped && in_raw->tick <= s->last_tick) return FSW_ESTALE;
  if (!in_raw->dropped && (in_raw->n_vision < 0 || in_raw->n_vision > NAV_MAX_VISION)) return FSW_ECOUNT;
  if (!s->stepped) s->first_tick = in_raw->tick;
  s->stepped = 1;
  s->last_tick = in_raw->tick;
  const scn_agent *me = &p->scn->agents[s->me];
  /* a dropped sample: the last with measurements stands for it */
  fsw_in h;
  const fsw_in *in = in_raw;
  int no_sample = 0;
  if (in_raw->dropped) {
    if (held_sample(s, in_raw, &h)) {
      in = &h;
    } else {
      h = *in_raw;
      h.n_vision = 0;
      in = &h;
      no_sample = 1;
    }
  } else {
    s->held = *in_raw;
    s->have_held = 1;
  }

  nav_input(s, p, in, &s->nav_in);
  if (no_sample) s->nav_in.valid = 0; /* nothing to navigate on (NAV_ENOSAMPLE) */
  nav_estimate e;
  const int nav_rc = nav_step(&s->ns, &s->np, &s->nav_in, &e, in->t_ns);
  const int nav_ok = nav_rc >= 0 && e.valid;
  if (nav_rc != s->last_nav_err) {
    fsw__diag(out, "navigation: %s", nav_strerror(nav_rc));
    s->last_nav_err = nav_rc;
  }
  if (nav_rc == NAV_OK || nav_rc == NAV_ENOGYRO) nav_events(s, &e, out); /* the step committed */

  fsw_command *c = &out->cmd;
  for (int q = 0; q < FSW_MAX_PORTS; q++) c->ehs_braked[q] = 1;
  tsk_refs ref;
  memset(&ref, 0, sizeof ref); /* no estimate: no reference (task_index 0) */
  if (nav_ok) control(s, p, in, &e, &ref, out);
  if (!no_sample) wheel_watch(s, p, in, out);
  c->tasks_done = s->has_role ? fsw__role_tasks_done(s) : (int32_t)s->tasks.n_done;

  fsw_status *st = &out->status;
  status_mode(s, me, &ref, &st->mode, &st->task_index);
  st->tasks_done = c->tasks_done;
  st->latched_mask = s->latched_mask;
  if (s->has_role) {
    st->mode = fsw__mode_of_gd(s->go.mode);
    st->joined = gd_joined(&s->gs) != 0;
  }
  st->nav_range_m = -1.0;
  if (nav_ok) {
    /* the own-sensor estimate (nav.h): what partners can fuse as independent */
    memcpy(st->r_est_LVLH, e.r_own, sizeof st->r_est_LVLH);
    memcpy(st->v_est_LVLH, e.v_own, sizeof st->v_est_LVLH);
    memcpy(st->q_est_LVLH_B, e.q, sizeof st->q_est_LVLH_B);
    double dp[3] = {ref.pose.p[0] - e.r[0], ref.pose.p[1] - e.r[1], ref.pose.p[2] - e.r[2]};
    st->pos_error_m = vec_norm(dp);
    st->att_error_rad = att_error_angle(ref.pose.q, e.q);
    memcpy(st->P_diag, e.P_diag, sizeof st->P_diag);
    st->nav_valid = 1;
    memcpy(st->r_nav_LVLH, e.r, sizeof st->r_nav_LVLH);
    memcpy(st->v_nav_LVLH, e.v, sizeof st->v_nav_LVLH);
    memcpy(st->P_nav_diag, e.P_fused_diag, sizeof st->P_nav_diag);
    st->nav_range_m = e.range_m;
    for (int q = 0; q < s->n_ports; q++) memcpy(st->tip_est_LVLH[q], e.tip_L[q], sizeof st->tip_est_LVLH[q]);
  }
  /* the tier of the last accepted estimate (nav_state.tier is that of this
   * step's when the step was accepted) */
  st->nav = s->np.mode;
  st->nav_tier = s->ns.tier;
  memcpy(st->wheel_h_B, in->wheel_h_B, sizeof st->wheel_h_B);
  /* the own broadcast as the partners take it (fsw_link.c store_status) */
  s->own.tick = in->tick;
  s->own.t_ns = in->t_ns;
  s->own.nav_ok = nav_ok;
  memcpy(s->own.r, st->r_est_LVLH, sizeof s->own.r);
  memcpy(s->own.v, st->v_est_LVLH, sizeof s->own.v);
  memcpy(s->own.q, st->q_est_LVLH_B, sizeof s->own.q);
  memcpy(s->own.h_B, st->wheel_h_B, sizeof s->own.h_B);
  return FSW_OK;
}
