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

/* Failover joints of each dock (guid.h gd_dock alt_*): from the other port
 * of the same face, port ^ 1, to the same meeting point (the dock's own
 * joints give it: the tip at C + (x - x_folded/2) d with J3 = 0), when
 * this cubesat has that port, no other dock uses it, and the boom reaches
 * (within the reach and the J2 limit); else none. */
static void failover_joints(gd_role *r, const fsw_params *p, int n_ports) {
  const scn_agent *me = scn_find_agent(p->scn, p->id);
  ehs_geom g;
  ehs_geom_for_mass(&g, p->scn->vehicle.ehs_mass_kg);
  const double xf = ehs_x_folded(&g);
  for (int i = 0; i < r->n_docks; i++) {
    gd_dock *d = &r->docks[i];
    d->alt_j2_rad = d->alt_x_m = 0.0;
    const int q = d->port ^ 1;
    int free = q < n_ports && me != NULL;
    for (int j = 0; j < r->n_docks && free; j++) free = r->docks[j].port != q;
    if (!free) continue;
    double Cp[3], Cq[3], a3[3], a2[3], dp[3], R[3][3], w[3];
    veh_ehs_box_centre(&p->scn->vehicle, d->port, Cp);
    veh_ehs_box_centre(&p->scn->vehicle, q, Cq);
    ehs_axes_B(d->port, 0.0, d->j2_rad, a3, a2, dp);
    for (int k = 0; k < 3; k++) w[k] = Cp[k] + (d->x_m - 0.5 * xf) * dp[k] - Cq[k];
    ehs_mount_axes(q, R);
    const double wx = w[0] * R[0][0] + w[1] * R[1][0] + w[2] * R[2][0];
    const double wy = w[0] * R[0][1] + w[1] * R[1][1] + w[2] * R[2][1];
    const double j2 = atan2(wy, wx), x = vec_norm(w) + 0.5 * xf;
    if (x > ehs_reach(&g) || fabs(j2) > EHS_J2_LIMIT_DEG * M_PI / 180.0) continue;
    d->alt_j2_rad = j2;
    d->alt_x_m = x;
  }
}

/* The role's checks and the whole structure's edge count. */
static int setup_role(fsw_state *s, const fsw_params *p, const gd_role *role) {
  s->role = *role;
  const scn_agent *me = &p->scn->agents[s->me];
  failover_joints(&s->role, p, me->ehs_ports);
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

/* A spare of the scenario's formation (formation.spares). */
static int is_spare(const scn_scenario *scn, int32_t id) {
  if (scn->formation.kind == SCN_FORMATION_NONE) return 0;
  for (size_t i = 0; i < scn->formation.n_spares; i++)
    if (scn->formation.spares[i] == id) return 1;
  return 0;
}

/* A plan revision's role, edges and members into s->next_* (checked). */
static int take_revision(fsw_state *s, const fsw_plan *plan) {
  if (plan->n_tasks > 0) return fail(s, FSW_EPLAN, "Plan revision %d: a formation plan carries no tasks", (int)plan->revision);
  if (plan->role != NULL) {
    gd_state chk;
    gd_params gp;
    gd_default_params(&gp);
    const int rc = gd_init(&chk, &gp, plan->role);
    if (rc < 0) return fail(s, FSW_EROLE, "Plan revision %d: formation role: %s", (int)plan->revision, gd_strerror(rc));
  }
  s->next_has_role = plan->role != NULL;
  if (plan->role != NULL) s->next_role = *plan->role;
  s->next_structure_edges = plan->structure_edges;
  for (size_t j = 0; j < s->n_partners; j++) {
    s->next_member[j] = 0;
    memcpy(s->next_slot_L[j], s->partners[j].slot_L, sizeof s->next_slot_L[j]);
    for (size_t k = 0; k < plan->n_members && plan->members != NULL; k++)
      if (plan->members[k] == s->partners[j].id) {
        s->next_member[j] = 1;
        if (plan->member_slot_L != NULL) memcpy(s->next_slot_L[j], plan->member_slot_L[k], sizeof s->next_slot_L[j]);
      }
  }
  s->next_effect_tick = plan->effect_tick;
  s->next_pending = 1;
  s->plan_rev = plan->revision;
  return FSW_OK;
}

int fsw_set_plan(fsw_state *s, const fsw_params *p, const fsw_plan *plan) {
  if (s == NULL || p == NULL || plan == NULL || p->scn == NULL || p->id != s->id || s->next_member == NULL)
    return FSW_EINVAL;
  if (plan->revision <= s->plan_rev) return FSW_ESTALE;
  return take_revision(s, plan);
}

int32_t fsw_plan_revision(const fsw_state *s) { return s != NULL ? s->plan_rev : 0; }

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
  /* the scenario's sensor models (keys checked at load): fault detection's
   * dropout tests at the rates they give (3.5 fix periods of GNSS, 7.5 of
   * the star tracker: the defaults at 1 Hz and 5 Hz; a disabled sensor is
   * never expected), and the magnetometer's Earth field and place for the
   * port checks (either navigation) */
  sens_params sp;
  sens_default_params(&sp);
  for (size_t k = 0; k < scn->n_sensor_keys; k++)
    (void)sens_param_set(&sp, scn->sensor_keys[k].name, scn->sensor_keys[k].value);
  memcpy(s->mag_earth_L_T, sp.mag.earth_L_T, sizeof s->mag_earth_L_T);
  memcpy(s->mag_pos_B_m, sp.mag.pos_B_m, sizeof s->mag_pos_B_m);
  /* actuator fault detection: a thruster's level is the measured velocity
   * (truth every tick; estimated, each GNSS fix: its noise, a window of 200
   * s), a wheel's its tachometer */
  afd_params_default(&s->ap);
  if (estimated) {
    const double per = fmax(sp.gnss.period_s, s->dt_s);
    s->ap.thr.window_n = (int)fmin(AFD_MAX_WINDOW, fmax(8.0, floor(200.0 / per)));
    s->ap.thr.sigma = sp.gnss.sigma_v_mps > 0.0 ? sp.gnss.sigma_v_mps : s->ap.thr.sigma;
  }
  if (afd_init(&s->as, &s->ap) < 0) return fail(s, FSW_ESETUP, "actuator fault detection: bad parameters");
  for (int k = 0; k < 4; k++) s->act_hist[k].tick = -1;
  if (estimated) {
    s->np.fdi_gnss.max_gap_s = sp.gnss.enabled ? 3.5 * fmax(sp.gnss.period_s, s->dt_s) : INFINITY;
    s->np.fdi_star.max_gap_s = sp.star.enabled ? 7.5 * fmax(sp.star.period_s, s->dt_s) : INFINITY;
    if (!sp.vision.enabled) s->np.fdi_vision.max_gap_s = INFINITY;
  }
  ph_default_params(&s->php);
  if (ph_init(&s->phs, &s->php) < 0) return fail(s, FSW_ESETUP, "port health: bad parameters");
  if (nav_init(&s->ns, &s->np) < 0) return fail(s, FSW_ESETUP, "navigation: bad parameters");
  /* formation role: the transit planner and the keeping law */
  s->approach_task = -1;
  for (int q = 0; q < FSW_MAX_PORTS; q++) s->port_task[q] = -1;
  ctrl_keep_default_params(&s->kp, n_radps);
  s->kp.dump_f_max_N = 0.1 * scn->vehicle.thrust_max_N;
  s->own.tick = -1;
  if (s->has_role || s->spare) {
    s->dump_r = calloc(scn->n_agents, sizeof *s->dump_r);
    s->dump_F = calloc(scn->n_agents, sizeof *s->dump_F);
    s->keep_dm = calloc(scn->n_agents, sizeof *s->keep_dm);
    s->take_F = calloc(scn->n_agents, sizeof *s->take_F);
    s->keep_live = calloc(scn->n_agents, sizeof *s->keep_live);
    if (s->dump_r == NULL || s->dump_F == NULL || s->keep_dm == NULL || s->take_F == NULL || s->keep_live == NULL)
      return fail(s, FSW_ENOMEM, "%s", fsw_strerror(FSW_ENOMEM));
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
  s->uses_link = estimated || s->has_role || s->spare;
  return s->uses_link ? fsw__partners_init(s, p) : FSW_OK;
}

int fsw_init(fsw_state *s, const fsw_params *p, const fsw_plan *plan) {
  if (s == NULL) return FSW_EINVAL;
  memset(s, 0, sizeof *s);
  s->link_tick = -1;
  s->link_self_tick = -1;
  s->act_gap_tick = -1;
  if (p == NULL || p->scn == NULL || plan == NULL || (plan->n_tasks > 0 && plan->tasks == NULL))
    return fail(s, FSW_EINVAL, "%s", fsw_strerror(FSW_EINVAL));
  s->id = p->id;
  const scn_agent *me = scn_find_agent(p->scn, p->id);
  if (me == NULL) return fail(s, FSW_EAGENT, "not an agent of scenario %s", p->scn->name);
  s->me = (size_t)(me - p->scn->agents);
  mag_coil_default(&s->coil);
  /* a formation's agent: a role, or a spare that may be given one */
  s->spare = plan->role == NULL && is_spare(p->scn, p->id);
  int rc = plan->role != NULL ? setup_role(s, p, plan->role) : FSW_OK;
  if (rc == FSW_OK) rc = setup_tasks(s, p, plan);
  if (rc == FSW_OK) rc = setup_control(s, p);
  if (rc == FSW_OK && (s->has_role || s->spare)) {
    s->spare |= plan->revision > 0 && !s->has_role; /* left without a slot by a re-plan */
    s->next_member = calloc(s->n_partners ? s->n_partners : 1, 1);
    s->next_slot_L = calloc(s->n_partners ? s->n_partners : 1, sizeof *s->next_slot_L);
    if (s->next_member == NULL || s->next_slot_L == NULL) rc = FSW_ENOMEM;
  }
  /* a re-plan's plan in force from the start (a process started after it):
   * its edges and members, the role already set up */
  if (rc == FSW_OK && plan->revision > 0 && s->next_member != NULL) {
    rc = take_revision(s, plan);
    s->next_pending = 0;
    fsw__apply_members(s);
    s->plan_rev_in_force = plan->revision;
  }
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
  free(s->keep_dm);
  free(s->take_F);
  free(s->keep_live);
  s->keep_live = NULL;
  s->dump_r = s->dump_F = s->keep_dm = s->take_F = NULL;
  afd_fini(&s->as);
  free(s->next_member);
  free(s->next_slot_L);
  s->next_member = NULL;
  s->next_slot_L = NULL;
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

/* The members whose thrusters respond, as broadcast at tick t, into
 * s->keep_live (scenario order, as fsw__members_at); the count of those
 * whose do not. */
static int keep_live(fsw_state *s, const fsw_params *p, int64_t t, int n) {
  int out = 0;
  for (int i = 0; i < n; i++) {
    double m_kg;
    const fsw_status_rec *r = fsw__member_at(s, p, (size_t)i, t, &m_kg);
    s->keep_live[i] = r == NULL || !(r->act_mask & FSW_ACT_THRUSTERS);
    out += !s->keep_live[i];
  }
  return out;
}

/* A kept structure with members out of thrust (a thruster bit in their
 * broadcast mask): the others take over their shares.  Member j's share
 * is the keeping force m_j a_j it would apply (ctrl_keep_member_accel, from
 * its broadcast r_j, v_j and its place when keeping began); their sum and
 * its torque are allocated over the live members (ctrl_keep_alloc_live),
 * each adding its own to f_L [N] LVLH; a member out applies nothing
 * (f_L = 0).  From the broadcasts of tick t, so every live member computes
 * the same set.  0 when every member's thrusters respond (f_L untouched:
 * the nominal law bit for bit), 1 else. */
static int keep_share(fsw_state *s, const fsw_params *p, int64_t t, int n, int mine, const double com[3],
                      const double comd[3], double f_L[3]) {
  if (keep_live(s, p, t, n) == 0) return 0;
  memset(s->take_F[mine], 0, sizeof s->take_F[mine]);
  if (!s->keep_live[mine]) {
    f_L[0] = f_L[1] = f_L[2] = 0.0;
    return 1;
  }
  double F[3] = {0, 0, 0}, tau[3] = {0, 0, 0};
  for (int j = 0; j < n; j++) {
    if (s->keep_live[j]) continue;
    double m_kg, a[3];
    const fsw_status_rec *r = fsw__member_at(s, p, (size_t)j, t, &m_kg);
    if (r == NULL) continue;
    ctrl_keep_member_accel(&s->kp, com, comd, s->keep_ref, r->r, r->v, s->keep_dm[j], a);
    const double fj[3] = {m_kg * a[0], m_kg * a[1], m_kg * a[2]};
    double rx[3];
    vec_cross(r->r, fj, rx);
    for (int k = 0; k < 3; k++) {
      F[k] += fj[k];
      tau[k] += rx[k];
    }
  }
  if (ctrl_keep_alloc_live(&s->kp, (const double(*)[3])s->dump_r, s->keep_live, n, F, tau, s->cp.thrust_max_N,
                           s->take_F, NULL, NULL) == CTRL_OK)
    for (int k = 0; k < 3; k++) f_L[k] += s->take_F[mine][k];
  return 1;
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
    /* every member's place, for a share taken over (keep_share) */
    for (size_t i = 0; i < p->scn->n_agents; i++) {
      double m_kg;
      const fsw_status_rec *r = fsw__member_at(s, p, i, in->tick - 1, &m_kg);
      for (int k = 0; k < 3; k++) s->keep_dm[i][k] = i == s->me ? s->keep_d[k] : r != NULL ? r->r[k] - com[k] : 0.0;
    }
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
  const int shared = n > 0 && keep_share(s, p, in->tick - 1, n, mine, com, comd, f_L);
  if (n > 0) {
    ctrl_keep_dump_torque(&s->kp, H_L, tau_L);
    if (shared) {
      /* the dumping over the members whose thrusters respond */
      const double Fz[3] = {0, 0, 0};
      if (ctrl_keep_alloc_live(&s->kp, (const double(*)[3])s->dump_r, s->keep_live, n, Fz, tau_L, s->kp.dump_f_max_N,
                               s->dump_F, NULL, NULL) == CTRL_OK)
        memcpy(s->dump_F_L, s->dump_F[mine], sizeof s->dump_F_L);
    } else if (ctrl_keep_alloc(&s->kp, (const double(*)[3])s->dump_r, n, tau_L, s->dump_F, NULL) == CTRL_OK) {
      memcpy(s->dump_F_L, s->dump_F[mine], sizeof s->dump_F_L);
    }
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

/* The partner's tip this close to a capturing port's (tip proximity): the
 * tips touch.  Below the capture envelope (15 mm), so a healthy capture
 * has latched before it. */
#define FSW_TOUCH_M 0.02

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
    /* a capture again after a latch of this port was lost (a breakaway, a
     * spurious release) with the partner's tip still touching: braked, so
     * the two buses' attitude loops hold the tips where the latch had them
     * until the magnets latch again (compliant, the two booms turned and
     * twisted the open chain's buses against each other through the touching
     * tips: every wheel of the ring saturated within 20 s) */
    if (ref->port_mode[q] == TSK_PORT_CAPTURE && s->phs.port[q].was_latched && in->tip_dist_m[q] >= 0.0 &&
        in->tip_dist_m[q] <= FSW_TOUCH_M)
      continue;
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

/* The magnet's depth behind its tip's contact face, along the boom axis
 * (docs/physics.md, "Magnets and coils"), and the distance beyond which the
 * world's field model leaves a magnet out (its neighbour cutoff). */
#define FSW_MAG_DEPTH_M 0.006
#define FSW_MAG_CUTOFF_M 1.25

/* The field [T] at the magnetometer, body axes, of port q's magnet as a
 * healthy one: its pose from the encoders, its moment polarity (m_perm + k i)
 * along the boom axis with the measured coil current. */
static void own_magnet_field(const fsw_state *s, const fsw_in *in, int q, double B[3]) {
  double a3[3], a2[3], d[3], tip[3], m[3], r[3];
  B[0] = B[1] = B[2] = 0.0;
  int pol = 1;
  if (mag_port_polarity(q, &pol) != MAG_OK) return;
  ehs_axes_B(q, in->ehs_q3_rad[q], in->ehs_q2_rad[q], a3, a2, d);
  tip_B_of(s, in, q, tip);
  const double mm = mag_coil_moment(&s->coil, pol, in->coil_i_A[q]);
  for (int i = 0; i < 3; i++) {
    m[i] = mm * d[i];
    r[i] = s->mag_pos_B_m[i] - (tip[i] - FSW_MAG_DEPTH_M * d[i]);
  }
  if (vec_norm(r) >= FSW_MAG_CUTOFF_M) return;
  if (mag_dipole_field(m, r, B) != MAG_OK) B[0] = B[1] = B[2] = 0.0;
}

/* Port health of this tick (porthealth.h): each capture's outcome from the
 * tip proximity and the latch switches, each check from the magnetometer;
 * the outcomes and verdicts as events with their evidence. */
static void port_health(fsw_state *s, const fsw_in *in, const nav_estimate *e, fsw_out *out) {
  ph_in hi;
  memset(&hi, 0, sizeof hi);
  hi.t_ns = in->t_ns;
  hi.n_ports = s->n_ports;
  const double xf = ehs_x_folded(&s->geom);
  for (int q = 0; q < s->n_ports; q++) {
    hi.capture[q] = s->have_ref && s->last_ref.port_mode[q] == TSK_PORT_CAPTURE;
    hi.engaged[q] = s->have_ref && is_compliant(s->last_ref.port_mode[q]);
    hi.latched[q] = in->latched[q] != 0;
    hi.tip_dist_m[q] = in->tip_dist_m[q];
    hi.folded[q] = fabs(ehs_x_of_y(&s->geom, in->ehs_y_m[q]) - xf) <= s->gp.resume_fold_m &&
                   fabs(in->ehs_q2_rad[q]) <= s->gp.resume_fold_rad;
    own_magnet_field(s, in, q, hi.model_B_T[q]);
  }
  hi.mag_valid = in->mag_valid && !in->dropped;
  memcpy(hi.mag_B_T, in->mag_B_T, sizeof hi.mag_B_T);
  att_rotate_inv(e->q, s->mag_earth_L_T, hi.earth_B_T);
  if (ph_step(&s->phs, &hi, &s->pho) < 0) return;
  char d[FSW_TEXT_LEN];
  for (int q = 0; q < s->n_ports; q++) {
    const ph_port *pi = ph_port_info(&s->phs, q);
    fsw_event *x = NULL;
    if (s->pho.no_attraction[q]) {
      snprintf(d, sizeof d, "port %d: capture with no attraction (the partner's tip within %.4f m for %.1f s, no latch): its magnet checked once folded",
               q, pi->near_min_m, pi->dwell_s);
      x = fsw__event(out, FSW_EV_MODE_CHANGE, d);
    } else if (s->pho.verdict[q] && s->pho.check[q] == PH_CHECK_FAILED) {
      snprintf(d, sizeof d, "port %d: no attraction at capture (tip within %.4f m for %.1f s); magnetometer: moment %.3f of a healthy one (field change %.3g of %.3g T)",
               q, pi->near_min_m, pi->dwell_s, pi->f, pi->f * pi->dG_T, pi->dG_T);
      x = fsw__event(out, FSW_EV_PORT_FAILED, d);
    } else if (s->pho.verdict[q]) {
      snprintf(d, sizeof d, "port %d: magnetometer check ok: moment %.3f of a healthy one (expected field change %.3g T)", q,
               pi->f, pi->dG_T);
      x = fsw__event(out, FSW_EV_MODE_CHANGE, d);
    }
    if (x != NULL) x->port = q;
  }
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
  if (s->has_role && !me->free_drift) port_health(s, in, e, out);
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
      /* resumed latched on a coarse estimate: no thrust (fsw_role.c); out
       * by an actuator fault: none either (actuator_watch) */
      c->force_B[i] = s->resume_wait || (s->act_mask & FSW_ACT_OUT) ? 0.0
                                                                    : clamp(o.force_B[i] + ff_f[i], s->cp.thrust_max_N);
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

/* Whether a cubesat with the actuator of channel c (afd.h) dead or stuck
 * can still finish its part (docs/guidance.md, "Actuator faults"), with
 * the reason.  A thruster: only latched in a formation (the structure
 * takes over its share) or with nothing left to do; free with something
 * left it cannot control its position along that axis: not to fly to its
 * slot or goto, nor to hold its slot until its turn (CW gravity moves a
 * slot off the along-track line away at 3 n^2 x: the hexagon's agent 2,
 * dead in y at its slot, drifted 156 m).  A wheel: only latched (the
 * structure's other wheels hold the attitude through the braked booms)
 * or with nothing left to do: a free bus has no other torque about that
 * axis (its thrusters act through its centre of mass), and a capture
 * needs the attitude. */
static int can_finish(const fsw_state *s, int c, char *why, size_t n) {
  const int left = s->has_role ? s->go.mode != GD_KEEP && s->go.mode != GD_FAILED : s->tasks.n_done < s->tasks.n;
  const char ax = "xyz"[c % 3];
  if (c / 3 == AFD_WHEEL) {
    if (s->latched_mask || !left) {
      snprintf(why, n, "goes on: %s", s->latched_mask ? "the structure holds the attitude" : "tasks done");
      return 1;
    }
    snprintf(why, n, "out: free, no torque about body %c but its wheel", ax);
    return 0;
  }
  if (!left || (s->has_role && s->latched_mask)) {
    snprintf(why, n, "goes on: %s", left ? "latched, the others take its thrust" : "tasks done");
    return 1;
  }
  snprintf(why, n, "out: %s without body %c thrust", s->has_role ? "its slot to reach or hold" : "tasks left", ax);
  return 0;
}

/* Actuator fault detection (afd.h; docs/physics.md, "Actuator fault
 * detection") on this tick's sample, before the command of this tick: each
 * thruster pair's and wheel's commanded effect over the last tick (the
 * command of tick k - 1 - L, as navigation takes it) against the measured
 * one.  A thruster's level is the measured velocity (truth, or each GNSS
 * fix) less the CW gravity's share, in body axes; it is tested only while
 * nothing else pushes the bus (every port braked, no coil on, no latch, no
 * foreign tip within 0.5 m) and the bus's velocity is the vehicle's centre
 * of mass's (every boom folded, the body rate below FSW_AFD_RATE_MAX: with
 * a boom out the vehicle's centre of mass sits up to 0.2 m from the bus,
 * which then swings about it as it turns): else its window is emptied.  A wheel's level
 * is its tachometer, away from its capacity (where the world cuts the
 * torque).  A detection is an actuator_fault event; a thruster on a
 * cubesat that cannot finish makes it out (FSW_ACT_OUT: no thrust). */
static void actuator_watch(fsw_state *s, const fsw_params *p, const fsw_in *in, int measured, int nav_ok,
                           const nav_estimate *e, fsw_out *out) {
  afd_in ai;
  memset(&ai, 0, sizeof ai);
  ai.t_s = 1e-9 * (double)in->t_ns;
  const int64_t kc = in->tick - 1 - (int64_t)p->scn->command_latency_ticks;
  /* The world applies safe actuators (nothing) to an agent it holds lost or
   * whose command it rejected or a fault dropped; the first it says by
   * leaving the own status out of the Link: the effect is unknown over
   * the next ticks (L + 2, the command of the missing tick applied L
   * later).  A dropped or rejected command is not said: its tick looks
   * like every actuator dead at once, which the line test refuses. */
  if (s->uses_link && s->link_self_tick < in->tick - 1) s->act_gap_tick = in->tick;
  const int gap = s->act_gap_tick >= 0 && in->tick - s->act_gap_tick <= 2 + (int64_t)p->scn->command_latency_ticks;
  const int known = !gap && kc >= 0 && s->act_hist[kc % 4].tick == kc;
  const double dt = s->dt_s;
  if (known)
    for (int i = 0; i < 3; i++) {
      ai.du[i] = s->act_hist[kc % 4].force_B[i] * dt / s->mass_kg;
      ai.du[3 + i] = -s->act_hist[kc % 4].torque_B[i] * dt;
    }
  /* thrusters */
  int free_bus = known && s->act_hist[kc % 4].thr_free && nav_ok && measured &&
                 vec_norm(e->w_B) <= FSW_AFD_RATE_MAX;
  const double x_fold = ehs_x_folded(&s->geom) + FSW_AFD_FOLD_TOL;
  for (int q = 0; q < s->n_ports && free_bus; q++)
    free_bus = !in->latched[q] && !(in->tip_dist_m[q] >= 0.0) && ehs_x_of_y(&s->geom, in->ehs_y_m[q]) <= x_fold;
  const int truth = s->np.mode != NAV_ESTIMATED;
  const int have_v = measured && (truth || (in->gnss_valid && (!s->act_have_v || in->gnss_t_ns != s->act_v_t_ns)));
  if (!free_bus) {
    for (int i = 0; i < 3; i++) ai.pause[i] = 1;
    s->act_have_v = 0;
  } else if (have_v) {
    const double *v = truth ? in->v_LVLH : in->gnss_v_LVLH;
    if (s->act_have_v && s->act_free_prev) {
      double dv[3], dv_B[3];
      for (int i = 0; i < 3; i++) dv[i] = v[i] - s->act_v_prev[i] - s->act_cw[i];
      att_rotate_inv(e->q, dv, dv_B);
      for (int i = 0; i < 3; i++) s->act_lvl[i] += dv_B[i];
    }
    for (int i = 0; i < 3; i++) {
      ai.have[i] = 1;
      ai.y[i] = s->act_lvl[i];
      s->act_v_prev[i] = v[i];
      s->act_cw[i] = 0.0;
    }
    s->act_have_v = 1;
    s->act_v_t_ns = truth ? in->t_ns : in->gnss_t_ns;
  }
  s->act_free_prev = free_bus;
  if (free_bus && s->act_have_v) { /* CW gravity over the next tick, from this tick's estimate */
    const double n = s->cp.n_radps;
    const double a[3] = {3.0 * n * n * e->r[0] + 2.0 * n * e->v[1], -2.0 * n * e->v[0], -n * n * e->r[2]};
    for (int i = 0; i < 3; i++) s->act_cw[i] += a[i] * dt;
  }
  /* wheels */
  const double cap = p->scn->vehicle.wheel_capacity_Nms;
  for (int i = 0; i < 3; i++) {
    const int near_cap = fabs(in->wheel_h_B[i]) >= 0.999 * cap || (s->act_have_h && fabs(s->act_h_prev[i]) >= 0.999 * cap);
    if (!known || (measured && near_cap)) ai.pause[3 + i] = 1;
    else if (measured) {
      ai.have[3 + i] = 1;
      ai.y[3 + i] = in->wheel_h_B[i];
    }
  }
  if (measured) {
    memcpy(s->act_h_prev, in->wheel_h_B, sizeof s->act_h_prev);
    s->act_have_h = 1;
  }
  afd_out ao;
  if (afd_step(&s->as, &s->ap, &ai, &ao) != AFD_OK) return; /* a non-finite sample: nothing tested */
  for (int k = 0; k < ao.n_det; k++) {
    const afd_det *d = &ao.det[k];
    const int c = d->chan, wheel = c / 3 == AFD_WHEEL;
    /* the output held: a thruster's force [N], a wheel's torque on the bus [N m] (-dh/dt) */
    const double held = wheel ? -d->out_rate : d->out_rate * s->mass_kg;
    const double cmd = wheel ? -d->cmd_rate : d->cmd_rate * s->mass_kg;
    char why[57], det[FSW_TEXT_LEN];
    const int goes_on = can_finish(s, c, why, sizeof why);
    s->act_mask |= 1 << c;
    if (!goes_on) s->act_mask |= FSW_ACT_OUT;
    char mode[24];
    if (d->stuck) snprintf(mode, sizeof mode, "stuck at %.3g %s", held, wheel ? "N m" : "N");
    else snprintf(mode, sizeof mode, "dead");
    snprintf(det, sizeof det, "%s %c %s: S %.4g > %.4g, n %d, commanded %.3g; %s", afd_actuator_name(c),
             "xyz"[c % 3], mode, d->stat, d->thr, d->n, cmd, why);
    fsw__event(out, FSW_EV_ACTUATOR_FAULT, det);
  }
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

  /* a plan revision whose tick has come (the world held that tick until
   * every live agent had it, so every one applies it at the same tick) */
  if (s->next_pending && in->tick >= s->next_effect_tick) fsw__role_replan(s, p, in, out);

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
  actuator_watch(s, p, in, !in_raw->dropped, nav_ok, &e, out);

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
  st->plan_rev = s->plan_rev;
  if (s->has_role) {
    st->mode = fsw__mode_of_gd(s->go.mode);
    st->joined = gd_joined(&s->gs) != 0;
    st->failed_port_mask = s->pho.failed_mask | s->go.failed_port_mask;
    st->lost_edge_mask = s->go.lost_edge_mask;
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
  st->actuator_fault_mask = s->act_mask;
  /* the command as sent, for the actuator test of the tick it is applied over */
  s->act_hist[in->tick % 4].tick = in->tick;
  memcpy(s->act_hist[in->tick % 4].force_B, c->force_B, sizeof c->force_B);
  memcpy(s->act_hist[in->tick % 4].torque_B, c->torque_B, sizeof c->torque_B);
  int thr_free = 1;
  for (int q = 0; q < s->n_ports; q++) thr_free &= c->ehs_braked[q] && c->coil_i_A[q] == 0.0;
  s->act_hist[in->tick % 4].thr_free = thr_free;
  memcpy(st->wheel_h_B, in->wheel_h_B, sizeof st->wheel_h_B);
  /* the own broadcast as the partners take it (fsw_link.c store_status) */
  s->own.tick = in->tick;
  s->own.t_ns = in->t_ns;
  s->own.nav_ok = nav_ok;
  memcpy(s->own.r, st->r_est_LVLH, sizeof s->own.r);
  memcpy(s->own.v, st->v_est_LVLH, sizeof s->own.v);
  memcpy(s->own.q, st->q_est_LVLH_B, sizeof s->own.q);
  memcpy(s->own.h_B, st->wheel_h_B, sizeof s->own.h_B);
  s->own.act_mask = s->act_mask;
  return FSW_OK;
}
