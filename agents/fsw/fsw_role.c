/* fsw_role.c — the formation role of the flight software (fsw.h): guid.h
 * decides, this executes its actions (a planner-flown transit, tasks
 * appended to the task list) and feeds back how they went. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "att.h"
#include "vec.h"
#include "fsw_priv.h"

fsw_mode fsw__mode_of_gd(int m) {
  switch (m) {
  case GD_IDLE: return FSW_MODE_IDLE;
  case GD_CAPTURE: return FSW_MODE_CAPTURE;
  case GD_HOLD: return FSW_MODE_HOLD;
  case GD_UNDOCK: return FSW_MODE_RELEASE;
  case GD_TRANSIT: return FSW_MODE_TRANSIT;
  case GD_APPROACH: return FSW_MODE_APPROACH;
  case GD_STATION: return FSW_MODE_STATION;
  case GD_EXTEND: return FSW_MODE_EXTEND;
  case GD_FAILED: return FSW_MODE_FAILED;
  case GD_KEEP: return FSW_MODE_KEEP;
  default: return FSW_MODE_UNKNOWN;
  }
}

/* A partner's broadcast mode as guid reads it: only whether it is at its
 * slot matters there, and a task-driven or unknown mode is not. */
static int gd_of_mode(fsw_mode m) {
  switch (m) {
  case FSW_MODE_CAPTURE: return GD_CAPTURE;
  case FSW_MODE_HOLD: return GD_HOLD;
  case FSW_MODE_RELEASE: return GD_UNDOCK;
  case FSW_MODE_TRANSIT: return GD_TRANSIT;
  case FSW_MODE_APPROACH: return GD_APPROACH;
  case FSW_MODE_STATION: return GD_STATION;
  case FSW_MODE_EXTEND: return GD_EXTEND;
  case FSW_MODE_FAILED: return GD_FAILED;
  case FSW_MODE_KEEP: return GD_KEEP;
  default: return GD_IDLE;
  }
}

/* The others as obstacles of the transit (transit.h tr_obstacles_from),
 * nearest first: as many as the map holds (PL_MAX_OBSTACLES; a far one
 * left out is replanned around when it comes near).  A partner gone from
 * the Link stays one where it drifts (fsw__partner_last_known). */
static int role_obstacles(const fsw_state *s, int64_t k, const double me[3], pl_obstacle *obs, int *n_obs) {
  tr_partner tp[GD_MAX_PARTNERS];
  double d2[GD_MAX_PARTNERS];
  int n = 0;
  for (size_t i = 0; i < s->n_partners && n < GD_MAX_PARTNERS; i++) {
    const fsw_status_rec *r = fsw__partner_status(&s->partners[i], k);
    fsw_status_rec drift;
    if (r == NULL && fsw__partner_last_known(s, &s->partners[i], k, &drift)) r = &drift;
    if (r == NULL || !r->nav_ok) continue;
    tr_partner o;
    memset(&o, 0, sizeof o);
    o.valid = 1;
    memcpy(o.r_LVLH, r->r, sizeof o.r_LVLH);
    memcpy(o.q_LVLH_B, r->q, sizeof o.q_LVLH_B);
    o.n_ports = s->partners[i].n_ports;
    memcpy(o.tip_LVLH, r->tip, sizeof o.tip_LVLH);
    const double dd = (r->r[0] - me[0]) * (r->r[0] - me[0]) + (r->r[1] - me[1]) * (r->r[1] - me[1]) +
                      (r->r[2] - me[2]) * (r->r[2] - me[2]);
    int j = n++; /* insertion by distance (ties: agent order) */
    while (j > 0 && d2[j - 1] > dd) {
      tp[j] = tp[j - 1];
      d2[j] = d2[j - 1];
      j--;
    }
    tp[j] = o;
    d2[j] = dd;
  }
  int rc;
  while ((rc = tr_obstacles_from(&s->trp, tp, n, obs, PL_MAX_OBSTACLES, n_obs)) == TR_ETOOMANY && n > 0) n--;
  return rc;
}

int fsw__structure_state(const fsw_state *s, int64_t k, const nav_estimate *e, double c[3], double cd[3],
                         int *complete) {
  double m = s->mass_kg;
  int ports = 0, joined = gd_joined(&s->gs);
  for (int i = 0; i < 3; i++) {
    c[i] = s->mass_kg * e->r[i];
    cd[i] = s->mass_kg * e->v[i];
  }
  for (int p = 0; p < s->n_ports; p++) ports += (s->latched_mask >> p) & 1;
  for (size_t j = 0; j < s->n_partners; j++) {
    const fsw_partner *pt = &s->partners[j];
    if (!pt->has_slot) continue; /* a spare, or an agent the formation was re-planned without */
    const fsw_status_rec *r = fsw__partner_status(pt, k);
    if (r == NULL || !r->nav_ok) return -1;
    for (int i = 0; i < 3; i++) {
      c[i] += pt->mass_kg * r->r[i];
      cd[i] += pt->mass_kg * r->v[i];
    }
    m += pt->mass_kg;
    joined &= r->joined != 0;
    for (int p = 0; p < FSW_MAX_PORTS; p++) ports += (r->latched_mask >> p) & 1;
  }
  for (int i = 0; i < 3; i++) {
    c[i] /= m;
    cd[i] /= m;
  }
  *complete = joined && s->structure_edges > 0 && ports == 2 * s->structure_edges;
  return 0;
}

static gd_task_status port_task_status(const fsw_state *s, int p) {
  const long i = s->port_task[p];
  if (i < 0) return GD_TASK_NONE;
  switch (s->tasks.status[i]) {
  case TSK_DONE: return GD_TASK_DONE;
  case TSK_FAILED: return GD_TASK_FAILED;
  default: return GD_TASK_RUNNING;
  }
}

static void plan_event(const fsw_state *s, fsw_out *out, int rc, int n_obs) {
  tr_info ti;
  tr_get_info(&s->tr, &ti);
  char d[FSW_TEXT_LEN];
  /* no wall time here: the events of a seed are the same in every run */
  snprintf(d, sizeof d, "%s: %s, %d steps over %.0f s, %d obstacles, clearance %.2f m, goal error %.3g m%s%s",
           rc == 1 || rc == 0 ? "planned" : tr_strerror(rc),
           ti.fallback == TR_FB_NONE ? "three-stage" : ti.fallback == TR_FB_UNCONVERGED ? "unconverged stage 3 (fallback)" : "free-space fallback",
           ti.n_steps, ti.T_s, n_obs, -ti.keepout_violation_m, ti.goal_err_m,
           ti.pl_err ? ", planner: " : "", ti.pl_err ? pl_strerror(ti.pl_err) : "");
  fsw__event(out, FSW_EV_PLAN, d);
}

/* Append one task for a guidance action at this tick; its index or -1. */
static long role_task(fsw_state *s, const fsw_in *in, const gd_action *ac) {
  tsk_task t;
  memset(&t, 0, sizeof t);
  t.t0_ns = in->t_ns;
  t.port = ac->port;
  t.partner_port = -1;
  switch (ac->kind) {
  case GD_ACT_APPROACH:
    t.kind = TSK_GOTO;
    t.T_ns = (int64_t)llround(ac->T_s * 1e9);
    memcpy(t.pose, ac->pose, sizeof t.pose);
    t.profile = TRAJ_TRAPEZOIDAL;
    t.tol_m = s->gp.station_tol_m;
    t.tol_rad = 0.01;
    t.port = 0;
    return tsk_append(&s->tasks, &t, s->transit_goal);
  case GD_ACT_EXTEND:
  case GD_ACT_RETRACT:
    t.kind = TSK_EHS;
    t.T_ns = (int64_t)llround(ac->T_s * 1e9);
    t.joints = TSK_J2 | TSK_J3 | TSK_X;
    t.j2_rad = ac->kind == GD_ACT_EXTEND ? ac->j2_rad : 0.0;
    t.x_m = ac->kind == GD_ACT_EXTEND ? ac->x_m : ehs_x_folded(&s->geom);
    t.ctrl = EHS_CTRL_GAIN_SCHEDULED;
    t.tol_m = 0.02;
    t.tol_rad = 0.5 * M_PI / 180.0;
    return tsk_append(&s->tasks, &t, NULL);
  case GD_ACT_CAPTURE:
    t.kind = TSK_CAPTURE;
    t.partner = ac->partner;
    t.partner_port = ac->partner_port;
    t.current_A = ac->current_A;
    t.timeout_ns = (int64_t)llround(ac->timeout_s * 1e9);
    return tsk_append(&s->tasks, &t, NULL);
  case GD_ACT_RELEASE:
    t.kind = TSK_RELEASE;
    t.timeout_ns = (int64_t)llround(ac->timeout_s * 1e9);
    return tsk_append(&s->tasks, &t, NULL);
  default: return -1;
  }
}

/* A restart in the middle of the role (docs/guidance.md, "Resuming after a
 * restart"): the first sample later than the start (a fresh process is
 * given the tick it rejoins at), or the sensors show the role's progress
 * (a port latched, a boom out of the folded chain).  Fills s->found. */
static int resumed(fsw_state *s, const fsw_in *in) {
  gd_found *f = &s->found;
  memset(f, 0, sizeof *f);
  f->x_folded_m = ehs_x_folded(&s->geom);
  int seen = s->first_tick > 0;
  for (int q = 0; q < GD_MAX_PORTS; q++) {
    f->x_m[q] = f->x_folded_m;
    if (q >= s->n_ports) continue;
    f->j2_rad[q] = in->ehs_q2_rad[q];
    f->x_m[q] = ehs_x_of_y(&s->geom, in->ehs_y_m[q]);
    seen |= in->latched[q] != 0 || f->x_m[q] - f->x_folded_m > s->gp.resume_fold_m ||
            fabs(f->j2_rad[q]) > s->gp.resume_fold_rad;
  }
  return seen;
}

/* The estimate is good enough to fly a latched cubesat on: the settling
 * test's bounds on its uncertainty (3-d RMS velocity sigma within
 * station_tol_mps, position sigma within station_max_sigma_m; guid.h).  A
 * filter started at a restart from one GNSS fix has a velocity off by
 * centimetres per second, which the velocity loop would turn into thrust at
 * the limit, pushing on the latches, for the few ticks it takes to settle. */
static int estimate_good(const fsw_state *s, const nav_estimate *e) {
  const double *P = e->P_fused_diag;
  return sqrt(P[3] + P[4] + P[5]) <= s->gp.station_tol_mps && sqrt(P[0] + P[1] + P[2]) <= s->gp.station_max_sigma_m;
}

/* After gd_resume, before its actions run: the event that says what was
 * found; each deployed boom's joint chain seeded at its measured joints
 * (an ehs task that has ended as it starts, so the next ehs task on the
 * port -- an extension, a retraction -- starts where the boom is, not from
 * the folded chain); a goto of the pose starts where the cubesat is. */
static void resume_setup(fsw_state *s, const fsw_in *in, const nav_estimate *e, fsw_out *out) {
  const gd_found *f = &s->found;
  char lat[32] = "", dep[32] = "";
  for (int q = 0; q < s->n_ports; q++) {
    const int deployed =
        f->x_m[q] - f->x_folded_m > s->gp.resume_fold_m || fabs(f->j2_rad[q]) > s->gp.resume_fold_rad;
    if (in->latched[q]) snprintf(lat + strlen(lat), sizeof lat - strlen(lat), " %d", q);
    if (deployed) snprintf(dep + strlen(dep), sizeof dep - strlen(dep), " %d", q);
    if (!deployed) continue;
    tsk_task t;
    memset(&t, 0, sizeof t);
    t.kind = TSK_EHS;
    t.t0_ns = in->t_ns - 1;
    t.T_ns = 1;
    t.port = q;
    t.partner_port = -1;
    t.joints = TSK_J2 | TSK_J3 | TSK_X;
    t.j3_rad = in->ehs_q3_rad[q];
    t.j2_rad = f->j2_rad[q];
    t.x_m = f->x_m[q];
    t.ctrl = EHS_CTRL_GAIN_SCHEDULED;
    t.tol_m = 0.02;
    t.tol_rad = 0.5 * M_PI / 180.0;
    if (tsk_append(&s->tasks, &t, NULL) < 0) fsw__diag(out, "resume: port %d: the task list refused the seed", q);
  }
  s->resume_wait = lat[0] != '\0' && !estimate_good(s, e); /* latched: no thrust until it is */
  memcpy(s->transit_goal, e->r, 3 * sizeof(double));
  att_euler_from_quat(e->q, s->transit_goal + 3);
  char d[FSW_TEXT_LEN];
  snprintf(d, sizeof d, "resumed at tick %lld (first sample tick %lld): latched ports%s, deployed ports%s: %s",
           (long long)in->tick, (long long)s->first_tick, lat[0] ? lat : " none", dep[0] ? dep : " none",
           gd_mode_name(s->go.mode));
  fsw__event(out, FSW_EV_MODE_CHANGE, d);
}

/* Each tip's arm: the bus origin r to each of the first n tips [m] (at
 * most GD_MAX_PORTS). */
static void tip_arms(const double (*tip)[3], const double r[3], int n, double *arm_m) {
  for (int q = 0; q < n && q < GD_MAX_PORTS; q++) {
    const double d[3] = {tip[q][0] - r[0], tip[q][1] - r[1], tip[q][2] - r[2]};
    arm_m[q] = vec_norm(d);
  }
}

void fsw__gate_partner(gd_partner *g, const fsw_status_rec *r, int n_ports) {
  if (r == NULL || !r->nav_ok) { /* an unseen partner: its tips are not known */
    g->rel_none = 1;
    return;
  }
  g->att_var_rad2 = r->P_att[0] + r->P_att[1] + r->P_att[2];
  tip_arms(r->tip, r->r, n_ports, g->tip_arm_m);
}

void fsw__role_step(fsw_state *s, const fsw_params *p, const fsw_in *in, const nav_estimate *e, fsw_out *out) {
  const scn_agent *me = &p->scn->agents[s->me];
  gd_meas *gm = &s->gm;
  memset(gm, 0, sizeof *gm);
  gm->t_ns = in->t_ns;
  memcpy(gm->r, e->r, sizeof gm->r);
  memcpy(gm->v, e->v, sizeof gm->v);
  memcpy(gm->P_r, e->P_fused_diag, sizeof gm->P_r); /* 0 in truth navigation */
  memcpy(gm->P_v, e->P_fused_diag + 3, sizeof gm->P_v);
  /* for the capture gate's tip-to-tip sigma: the attitude's variance and
   * each tip's arm (encoders); 0 in truth navigation */
  gm->att_var_rad2 = e->P_diag[6] + e->P_diag[7] + e->P_diag[8];
  tip_arms(e->tip_L, e->r_own, s->n_ports, gm->tip_arm_m);
  if (s->transit_on) {
    traj_ref tref;
    gm->transit_done = tr_ref(&s->tr, in->t_ns, &tref) == 0 && tref.done;
  } else if (s->transit_goto_end_ns > 0) { /* the straight goto instead of a plan */
    gm->transit_done = in->t_ns >= s->transit_goto_end_ns;
  }
  if (s->approach_task >= 0) {
    const tsk_task *g = &s->tasks.task[s->approach_task];
    gm->approach_done = in->t_ns >= g->t0_ns + g->T_ns;
  }
  for (int q = 0; q < s->n_ports && q < GD_MAX_PORTS; q++) {
    gm->latched[q] = in->latched[q] != 0;
    gm->latch_peer[q] = in->latch_peer[q];
    gm->latch_peer_port[q] = in->latch_peer_port[q];
    gm->port_task[q] = port_task_status(s, q);
    gm->port_seq[q] = s->port_seq[q];
    gm->no_attraction[q] = s->pho.no_attraction[q];
    gm->port_check[q] = s->pho.check[q]; /* ph_check and gd_port_check share their values */
  }
  for (size_t i = 0; i < s->n_partners && gm->n_partners < GD_MAX_PARTNERS; i++) {
    const fsw_status_rec *r = fsw__partner_status(&s->partners[i], in->tick);
    gd_partner *g = &gm->partners[gm->n_partners++];
    g->id = s->partners[i].id;
    g->valid = r != NULL;
    g->mode = r != NULL ? gd_of_mode(r->mode) : GD_IDLE;
    g->joined = r != NULL && r->joined;
    g->failed_port_mask = r != NULL ? r->failed_port_mask : 0;
    g->lost_edge_mask = r != NULL ? r->lost_edge_mask : 0;
    /* the relative estimate for the capture gate: exact in truth navigation
     * (sigmas 0), else the partner's relative filter if it runs */
    if (s->np.mode != NAV_TRUTH)
      g->rel_none = !nav_rel_sigma(&s->ns, &s->np, g->id, g->rel_sigma_r_m, g->rel_sigma_v_mps);
    if (s->np.mode != NAV_TRUTH) fsw__gate_partner(g, r, s->partners[i].n_ports);
  }
  if (s->role.keep) {
    double c[3], cd[3];
    int complete = 0;
    gm->structure_complete = fsw__structure_state(s, in->tick, e, c, cd, &complete) == 0 && complete;
  }
  gd_out *go = &s->go;
  const int resume = !s->gs.stepped && resumed(s, in);
  const int rc = resume ? gd_resume(&s->gs, gm, &s->found, go) : gd_step(&s->gs, gm, go);
  if (rc < 0) {
    fsw__diag(out, "guidance: %s", gd_strerror(rc));
    return;
  }
  if (resume)
    resume_setup(s, in, e, out);
  else if (s->resume_wait && estimate_good(s, e)) {
    s->resume_wait = 0;
    fsw__event(out, FSW_EV_MODE_CHANGE, "resumed: the estimate settled, thrust on");
  }
  for (int i = 0; i < go->n_events; i++) {
    const gd_event *ev = &go->events[i];
    /* station counts as reached when guidance passed through it, even when
     * a dock's turn moved the summary on to EXTEND in the same step */
    if (ev->kind == GD_EV_MODE && ev->to == GD_STATION) s->station_reached = 1;
    char d[FSW_TEXT_LEN];
    gd_event_text(ev, d, sizeof d);
    const int unmakeable = ev->kind == GD_EV_FAILOVER && ev->to < 0;
    fsw_event *x = fsw__event(out, unmakeable ? FSW_EV_EDGE_UNMAKEABLE : FSW_EV_MODE_CHANGE, d);
    if (x == NULL) continue;
    if (ev->kind == GD_EV_DOCK || ev->kind == GD_EV_GATE || ev->kind == GD_EV_FAILOVER) {
      x->port = ev->port;
      x->peer = ev->partner;
    } else {
      x->guidance = 1;
      x->mode_from = fsw__mode_of_gd(ev->from);
      x->mode_to = fsw__mode_of_gd(ev->to);
    }
  }
  for (int i = 0; i < go->n_actions; i++) {
    const gd_action *ac = &go->actions[i];
    if (ac->kind == GD_ACT_TRANSIT) {
      pl_obstacle obs[PL_MAX_OBSTACLES];
      int n_obs = 0;
      if (role_obstacles(s, in->tick, e->r, obs, &n_obs) < 0) n_obs = 0;
      const double x0[6] = {e->r[0], e->r[1], e->r[2], e->v[0], e->v[1], e->v[2]};
      const double goal[6] = {ac->pose[0], ac->pose[1], ac->pose[2], 0, 0, 0};
      double q[4];
      att_quat_from_euler(ac->pose + 3, q);
      const int tr = tr_start(&s->tr, &s->trp, in->t_ns, x0, goal, ac->T_s, q, obs, n_obs);
      memcpy(s->transit_goal, ac->pose, sizeof s->transit_goal);
      s->transit_on = tr == 0 || tr == TR_EFALLBACK;
      plan_event(s, out, tr, n_obs);
      if (!s->transit_on) { /* no plan at all: a straight goto to the approach point, from
                               the hold reference (the initial pose), as the transit */
        gd_action g = *ac;
        g.kind = GD_ACT_APPROACH;
        memcpy(s->transit_goal, me->pose, sizeof s->transit_goal);
        s->approach_task = role_task(s, in, &g);
        memcpy(s->transit_goal, ac->pose, sizeof s->transit_goal);
        s->transit_goto_end_ns = in->t_ns + (int64_t)llround(ac->T_s * 1e9);
      }
      continue;
    }
    const long ti = role_task(s, in, ac);
    if (ti < 0) {
      fsw__diag(out, "guidance %s: the task list refused it", gd_action_name(ac->kind));
      continue;
    }
    if (ac->kind == GD_ACT_APPROACH) {
      s->transit_on = 0;
      s->transit_goto_end_ns = 0;
      s->approach_task = ti;
    } else if (ac->port >= 0 && ac->port < FSW_MAX_PORTS) {
      s->port_task[ac->port] = ti;
      s->port_seq[ac->port] = ac->seq;
    }
  }
  /* the transit follows the swarm: replanned when the map changes */
  if (s->transit_on) {
    pl_obstacle obs[PL_MAX_OBSTACLES];
    int n_obs = 0;
    const double x[6] = {e->r[0], e->r[1], e->r[2], e->v[0], e->v[1], e->v[2]};
    if (role_obstacles(s, in->tick, e->r, obs, &n_obs) == 0) {
      const int ur = tr_update(&s->tr, &s->trp, in->t_ns, x, obs, n_obs);
      if (ur == 1 || ur == TR_EFALLBACK || ur == TR_EBUDGET) plan_event(s, out, ur, n_obs);
    }
  }
}

int32_t fsw__role_tasks_done(const fsw_state *s) {
  int32_t n = s->station_reached;
  for (int d = 0; d < s->role.n_docks; d++)
    n += s->go.dock[d] == GD_DOCK_HOLD || s->go.dock[d] == GD_DOCK_DONE;
  return n;
}

void fsw__apply_members(fsw_state *s) {
  for (size_t j = 0; j < s->n_partners; j++) {
    s->partners[j].has_slot = s->next_member[j] != 0;
    /* a spare's slot, known from the plan (its formation-relative estimate
     * and its partners' are made from the slots) */
    if (s->partners[j].has_slot) memcpy(s->partners[j].slot_L, s->next_slot_L[j], sizeof s->partners[j].slot_L);
  }
  if (s->next_structure_edges >= 0) s->structure_edges = s->next_structure_edges;
}

void fsw__role_replan(fsw_state *s, const fsw_params *p, const fsw_in *in, fsw_out *out) {
  (void)p;
  s->next_pending = 0;
  s->plan_rev_in_force = s->plan_rev;
  fsw__apply_members(s);
  char d[FSW_TEXT_LEN];
  int rc = 0;
  if (s->next_has_role && !s->has_role) { /* a spare given a slot: its role starts here */
    s->role = s->next_role;
    gd_default_params(&s->gp);
    rc = gd_init(&s->gs, &s->gp, &s->role);
    if (rc == 0) {
      s->has_role = 1;
      s->spare = 0;
      s->station_reached = 0;
    }
    snprintf(d, sizeof d, "plan revision %d at tick %lld: spare given a slot, %d docks",
             (int)s->plan_rev, (long long)in->tick, s->role.n_docks);
  } else if (s->has_role) { /* the same slot; docks kept, re-typed, dropped or added */
    gd_role r = s->next_has_role ? s->next_role : s->role;
    if (!s->next_has_role) r.n_docks = 0; /* left without a slot: station at the one it had */
    const int before = s->role.n_docks;
    rc = gd_rerole(&s->gs, &r);
    if (rc == 0) s->role = r;
    snprintf(d, sizeof d, "plan revision %d at tick %lld: %d docks (were %d)%s", (int)s->plan_rev,
             (long long)in->tick, s->role.n_docks, before, s->next_has_role ? "" : ", no slot any more");
  } else {
    snprintf(d, sizeof d, "plan revision %d at tick %lld: no slot, holding", (int)s->plan_rev, (long long)in->tick);
  }
  if (rc < 0) {
    fsw__diag(out, "plan revision %d: guidance refused the role: %s", (int)s->plan_rev, gd_strerror(rc));
    return;
  }
  fsw__event(out, FSW_EV_MODE_CHANGE, d);
}
