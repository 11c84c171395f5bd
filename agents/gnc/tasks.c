/* tasks.c — the task list: channels, references, done/failed bookkeeping
 * (tasks.h). */
#include "tasks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"

static void note(long *list, int *n, long i) {
  if (*n < TSK_MAX_EVENTS) list[(*n)++] = i;
}

void tsk_default_params(tsk_params *p, int n_ports, double x_folded_m, double coil_cancel_A) {
  p->n_ports = n_ports;
  p->x_folded_m = x_folded_m;
  p->coil_cancel_A = coil_cancel_A;
  p->release_clear_m = 0.10;
}

static int is_port_task(tsk_kind k) { return k == TSK_EHS || k == TSK_CAPTURE || k == TSK_RELEASE; }
static int is_coil_task(tsk_kind k) { return k == TSK_MAGNET || k == TSK_CAPTURE || k == TSK_RELEASE; }

static int task_ok(const tsk_task *t, int n_ports) {
  switch (t->kind) {
  case TSK_GOTO: return 1;
  case TSK_EHS: break;
  case TSK_MAGNET:
  case TSK_CAPTURE:
    if (!isfinite(t->current_A)) return 0;
    break;
  case TSK_RELEASE: break;
  default: return 0;
  }
  if (t->port < 0 || t->port >= n_ports || t->port >= TSK_MAX_PORTS) return 0;
  if ((t->kind == TSK_CAPTURE || t->kind == TSK_RELEASE) && t->timeout_ns < 0) return 0;
  return 1;
}

int tsk_init(tsk_state *s, const tsk_params *p, const tsk_task *tasks, size_t n, const double pose0[6]) {
  memset(s, 0, sizeof *s);
  if (p == NULL || (n > 0 && tasks == NULL) || pose0 == NULL || p->n_ports < 0 ||
      p->n_ports > TSK_MAX_PORTS || !isfinite(p->x_folded_m) || !isfinite(p->coil_cancel_A) ||
      !(p->release_clear_m >= 0.0) || !isfinite(p->release_clear_m))
    return -1;
  for (size_t i = 0; i < n; i++)
    if (!task_ok(&tasks[i], p->n_ports)) return -1;
  const size_t m = n ? n : 1;
  s->task = calloc(m, sizeof *s->task);
  s->tp = calloc(m, sizeof *s->tp);
  s->q0 = calloc(m, sizeof *s->q0);
  s->status = calloc(m, 1);
  s->cleared = calloc(m, 1);
  if (!s->task || !s->tp || !s->q0 || !s->status || !s->cleared) {
    tsk_fini(s);
    return -1;
  }
  s->p = *p;
  s->n = n;
  if (n > 0) memcpy(s->task, tasks, n * sizeof *tasks);
  /* Chain the pose and each port's joints: a goto or an ehs task starts
   * where the previous one on its channel ends. */
  double pos[3], q[4], jq[TSK_MAX_PORTS][3];
  memcpy(pos, pose0, sizeof pos);
  att_quat_from_euler(&pose0[3], q);
  s->q_init[0] = 0.0;
  s->q_init[1] = 0.0;
  s->q_init[2] = p->x_folded_m;
  for (int k = 0; k < TSK_MAX_PORTS; k++) memcpy(jq[k], s->q_init, sizeof jq[k]);
  for (size_t i = 0; i < n; i++) {
    const tsk_task *t = &s->task[i];
    if (t->kind == TSK_GOTO) {
      traj_params *tp = &s->tp[i];
      memcpy(tp->p0, pos, sizeof pos);
      memcpy(tp->q0, q, sizeof q);
      memcpy(tp->p1, t->pose, sizeof tp->p1);
      att_quat_from_euler(&t->pose[3], tp->q1);
      tp->t0_ns = t->t0_ns;
      tp->T_ns = t->T_ns;
      tp->profile = t->profile;
      memcpy(pos, tp->p1, sizeof pos);
      memcpy(q, tp->q1, sizeof q);
      continue;
    }
    double *j = jq[t->port];
    memcpy(s->q0[i], j, sizeof s->q0[i]);
    if (t->kind == TSK_EHS) {
      if (t->joints & TSK_J3) j[0] = t->j3_rad;
      if (t->joints & TSK_J2) j[1] = t->j2_rad;
      if (t->joints & TSK_X) j[2] = t->x_m;
    }
  }
  memcpy(s->hold.p0, pose0, sizeof s->hold.p0);
  memcpy(s->hold.p1, pose0, sizeof s->hold.p1);
  att_quat_from_euler(&pose0[3], s->hold.q0);
  memcpy(s->hold.q1, s->hold.q0, sizeof s->hold.q1);
  s->hold.t0_ns = 0;
  s->hold.T_ns = 1;
  s->cur_pose = -1;
  for (int k = 0; k < TSK_MAX_PORTS; k++) s->cur_port[k] = s->cur_coil[k] = -1;
  return 0;
}

int tsk_append(tsk_state *s, const tsk_task *t, const double start_pose[6]) {
  if (s == NULL || t == NULL || s->task == NULL || !task_ok(t, s->p.n_ports)) return -1;
  if (t->kind == TSK_GOTO && start_pose == NULL) return -1;
  for (size_t i = 0; i < s->n; i++) /* plan order is start order */
    if (s->task[i].t0_ns > t->t0_ns) return -1;
  const size_t m = s->n + 1;
  tsk_task *task = realloc(s->task, m * sizeof *task);
  if (task) s->task = task;
  traj_params *tp = realloc(s->tp, m * sizeof *tp);
  if (tp) s->tp = tp;
  double(*q0)[3] = realloc(s->q0, m * sizeof *q0);
  if (q0) s->q0 = q0;
  unsigned char *status = realloc(s->status, m);
  if (status) s->status = status;
  unsigned char *cleared = realloc(s->cleared, m);
  if (cleared) s->cleared = cleared;
  if (!task || !tp || !q0 || !status || !cleared) return -1; /* the list is unchanged */
  const size_t i = s->n;
  s->task[i] = *t;
  memset(&s->tp[i], 0, sizeof s->tp[i]);
  s->status[i] = TSK_PENDING;
  s->cleared[i] = 0;
  if (t->kind == TSK_GOTO) {
    traj_params *g = &s->tp[i];
    memcpy(g->p0, start_pose, sizeof g->p0);
    att_quat_from_euler(&start_pose[3], g->q0);
    memcpy(g->p1, t->pose, sizeof g->p1);
    att_quat_from_euler(&t->pose[3], g->q1);
    g->t0_ns = t->t0_ns;
    g->T_ns = t->T_ns;
    g->profile = t->profile;
  } else {
    /* the port's joint chain: where its last ehs task ends */
    memcpy(s->q0[i], s->q_init, sizeof s->q0[i]);
    for (size_t k = i; k-- > 0;)
      if (s->task[k].kind == TSK_EHS && s->task[k].port == t->port) {
        const tsk_task *e = &s->task[k];
        memcpy(s->q0[i], s->q0[k], sizeof s->q0[i]);
        if (e->joints & TSK_J3) s->q0[i][0] = e->j3_rad;
        if (e->joints & TSK_J2) s->q0[i][1] = e->j2_rad;
        if (e->joints & TSK_X) s->q0[i][2] = e->x_m;
        break;
      }
  }
  s->n = m;
  return (int)i;
}

void tsk_fini(tsk_state *s) {
  free(s->task);
  free(s->tp);
  free(s->q0);
  free(s->status);
  free(s->cleared);
  memset(s, 0, sizeof *s);
}

static void mark_done(tsk_state *s, long i, tsk_events *ev) {
  if (i < 0 || s->status[i] != TSK_PENDING) return;
  s->status[i] = TSK_DONE;
  s->n_done++;
  note(ev->done, &ev->n_done, i);
}

static void mark_failed(tsk_state *s, long i, tsk_events *ev) {
  if (i < 0 || s->status[i] != TSK_PENDING) return;
  s->status[i] = TSK_FAILED;
  s->n_failed++;
  note(ev->failed, &ev->n_failed, i);
}

/* Switch the pose or a port's joint channel to the newest started task.
 * The one it replaces hands over: done, unless it is a capture or release
 * still pending, which has failed (tasks.h). */
static void advance(tsk_state *s, long *cur, long newest, tsk_events *ev) {
  if (newest == *cur) return;
  if (*cur >= 0) {
    const tsk_kind k = s->task[*cur].kind;
    if (k == TSK_CAPTURE || k == TSK_RELEASE)
      mark_failed(s, *cur, ev);
    else
      mark_done(s, *cur, ev);
  }
  *cur = newest;
  note(ev->started, &ev->n_started, newest);
}

/* Joint reference of an EHS task at t: every joint on the same
 * trapezoidal profile from its start to its target. */
static void joint_ref(const tsk_state *s, long i, int64_t t_ns, ehs_ctrl_ref *r) {
  const tsk_task *t = &s->task[i];
  double sp, sd, sdd;
  traj_profile_eval(TRAJ_TRAPEZOIDAL, t->t0_ns, t->T_ns, t_ns, &sp, &sd, &sdd);
  const double *a = s->q0[i];
  const double b[3] = {(t->joints & TSK_J3) ? t->j3_rad : a[0], (t->joints & TSK_J2) ? t->j2_rad : a[1],
                       (t->joints & TSK_X) ? t->x_m : a[2]};
  r->q3 = a[0] + sp * (b[0] - a[0]);
  r->q2 = a[1] + sp * (b[1] - a[1]);
  r->x = a[2] + sp * (b[2] - a[2]);
  r->q3d = sd * (b[0] - a[0]);
  r->q2d = sd * (b[1] - a[1]);
  r->xd = sd * (b[2] - a[2]);
  r->q3dd = sdd * (b[0] - a[0]);
  r->q2dd = sdd * (b[1] - a[1]);
  r->xdd = sdd * (b[2] - a[2]);
}

static void rest_ref(const double q[3], ehs_ctrl_ref *r) {
  memset(r, 0, sizeof *r);
  r->q3 = q[0];
  r->q2 = q[1];
  r->x = q[2];
}

static int latched_to(const tsk_task *t, const tsk_meas *m, int k) {
  if (!m->latched[k]) return 0;
  if (t->partner != 0 && m->latch_peer[k] != t->partner) return 0;
  if (t->partner_port >= 0 && m->latch_peer_port[k] != t->partner_port) return 0;
  return 1;
}

static int timed_out(const tsk_task *t, int64_t t_ns) {
  return t->timeout_ns > 0 && t_ns - t->t0_ns >= t->timeout_ns;
}

/* The joints of port k: mode, reference, done/failed of a capture or release. */
static void port_step(tsk_state *s, int k, int64_t t_ns, const tsk_meas *m, tsk_refs *out, tsk_events *ev) {
  const long e = s->cur_port[k];
  ehs_ctrl_ref *r = &out->joint[k];
  out->cur_port[k] = e;
  out->ctrl[k] = EHS_CTRL_GAIN_SCHEDULED;
  if (e < 0) {
    rest_ref(s->q_init, r);
    out->port_mode[k] = TSK_PORT_BRAKED;
    return;
  }
  const tsk_task *t = &s->task[e];
  if (t->kind == TSK_EHS) {
    joint_ref(s, e, t_ns, r);
    out->ctrl[k] = t->ctrl;
    out->port_mode[k] = TSK_PORT_TRACK;
    if (s->status[e] == TSK_PENDING && t_ns >= t->t0_ns + t->T_ns) {
      const double *j = m->joint[k];
      int ok = 1;
      if ((t->joints & TSK_J3) && fabs(j[0] - t->j3_rad) > t->tol_rad) ok = 0;
      if ((t->joints & TSK_J2) && fabs(j[1] - t->j2_rad) > t->tol_rad) ok = 0;
      if ((t->joints & TSK_X) && fabs(j[2] - t->x_m) > t->tol_m) ok = 0;
      if (ok) mark_done(s, e, ev);
    }
    return;
  }
  rest_ref(s->q0[e], r);
  if (s->status[e] == TSK_PENDING) {
    /* the latch state first: a latch seen at the timeout's tick counts */
    if (t->kind == TSK_CAPTURE ? latched_to(t, m, k) : !m->latched[k])
      mark_done(s, e, ev);
    else if (timed_out(t, t_ns))
      mark_failed(s, e, ev);
  }
  if (s->status[e] == TSK_PENDING)
    out->port_mode[k] = t->kind == TSK_CAPTURE ? TSK_PORT_CAPTURE : TSK_PORT_RELEASE;
  else
    out->port_mode[k] = m->latched[k] ? TSK_PORT_HOLD : TSK_PORT_BRAKED;
}

/* The coil of port k (after port_step: statuses of this step known). */
static void coil_step(tsk_state *s, int k, const tsk_meas *m, tsk_refs *out) {
  const long c = s->cur_coil[k];
  out->cur_coil[k] = c;
  out->coil_A[k] = 0.0;
  if (c < 0) return;
  const tsk_task *t = &s->task[c];
  switch (t->kind) {
  case TSK_MAGNET: out->coil_A[k] = t->current_A; break;
  case TSK_CAPTURE: out->coil_A[k] = s->status[c] == TSK_FAILED ? 0.0 : t->current_A; break;
  case TSK_RELEASE:
    if (s->status[c] == TSK_DONE && !s->cleared[c]) {
      const double d = m->tip_dist_m[k];
      if (d < 0.0 || d > s->p.release_clear_m) s->cleared[c] = 1; /* NaN: not clear */
    }
    out->coil_A[k] = (s->status[c] == TSK_PENDING || (s->status[c] == TSK_DONE && !s->cleared[c]))
                         ? s->p.coil_cancel_A
                         : 0.0;
    break;
  default: break;
  }
}

void tsk_step(tsk_state *s, int64_t t_ns, const tsk_meas *m, tsk_refs *out, tsk_events *ev) {
  memset(ev, 0, sizeof *ev);
  memset(out, 0, sizeof *out);
  for (int k = 0; k < TSK_MAX_PORTS; k++) out->cur_port[k] = out->cur_coil[k] = -1;
  long newest_pose = -1, newest_port[TSK_MAX_PORTS] = {-1, -1, -1, -1};
  long newest_coil[TSK_MAX_PORTS] = {-1, -1, -1, -1};
  for (size_t i = 0; i < s->n; i++) {
    const tsk_task *t = &s->task[i];
    if (t->t0_ns > t_ns) continue;
    if (t->kind == TSK_GOTO) newest_pose = (long)i;
    if (is_port_task(t->kind)) newest_port[t->port] = (long)i;
    if (is_coil_task(t->kind)) newest_coil[t->port] = (long)i;
  }
  advance(s, &s->cur_pose, newest_pose, ev);
  for (int k = 0; k < TSK_MAX_PORTS; k++) {
    advance(s, &s->cur_port[k], newest_port[k], ev);
    /* The coil channel: a magnet task starts and is done at once; capture
     * and release are reported by their joint channel. */
    if (newest_coil[k] != s->cur_coil[k]) {
      s->cur_coil[k] = newest_coil[k];
      if (newest_coil[k] >= 0 && s->task[newest_coil[k]].kind == TSK_MAGNET) {
        note(ev->started, &ev->n_started, newest_coil[k]);
        mark_done(s, newest_coil[k], ev);
      }
    }
  }

  /* pose */
  const long g = s->cur_pose;
  traj_eval(g >= 0 ? &s->tp[g] : &s->hold, t_ns, &out->pose);
  out->cur_pose = g;
  if (g >= 0 && s->status[g] == TSK_PENDING && out->pose.done) {
    double d[3] = {out->pose.p[0] - m->r[0], out->pose.p[1] - m->r[1], out->pose.p[2] - m->r[2]};
    if (vec_norm(d) <= s->task[g].tol_m && att_error_angle(out->pose.q, m->q) <= s->task[g].tol_rad)
      mark_done(s, g, ev);
  }
  /* ports: joints, then coils */
  for (int k = 0; k < m->n_ports && k < s->p.n_ports && k < TSK_MAX_PORTS; k++) {
    port_step(s, k, t_ns, m, out, ev);
    coil_step(s, k, m, out);
  }
}
