/* tasks.c — the task list: channels, references, done bookkeeping. */
#include "tasks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"

static void note(long *list, int *n, long i) {
  if (*n < 8) list[(*n)++] = i;
}

int tsk_init(tsk_state *s, const tsk_task *tasks, size_t n, const double pose0[6], int n_ports,
             double x_folded) {
  memset(s, 0, sizeof *s);
  const size_t m = n ? n : 1;
  s->task = calloc(m, sizeof *s->task);
  s->tp = calloc(m, sizeof *s->tp);
  s->q0 = calloc(m, sizeof *s->q0);
  s->done = calloc(m, 1);
  if (!s->task || !s->tp || !s->q0 || !s->done) {
    tsk_fini(s);
    return -1;
  }
  s->n = n;
  memcpy(s->task, tasks, n * sizeof *tasks);
  /* Chain each channel: a task starts where the previous one on its
   * channel ends. */
  double p[3], q[4], jq[TSK_MAX_PORTS][3];
  memcpy(p, pose0, sizeof p);
  att_quat_from_euler(&pose0[3], q);
  s->q_init[0] = 0.0;
  s->q_init[1] = 0.0;
  s->q_init[2] = x_folded;
  for (int k = 0; k < TSK_MAX_PORTS; k++) memcpy(jq[k], s->q_init, sizeof jq[k]);
  for (size_t i = 0; i < n; i++) {
    const tsk_task *t = &s->task[i];
    if (t->kind == TSK_GOTO) {
      traj_params *tp = &s->tp[i];
      memcpy(tp->p0, p, sizeof p);
      memcpy(tp->q0, q, sizeof q);
      memcpy(tp->p1, t->pose, sizeof tp->p1);
      att_quat_from_euler(&t->pose[3], tp->q1);
      tp->t0_ns = t->t0_ns;
      tp->T_ns = t->T_ns;
      tp->profile = t->profile;
      memcpy(p, tp->p1, sizeof p);
      memcpy(q, tp->q1, sizeof q);
    } else {
      if (t->port < 0 || t->port >= n_ports || t->port >= TSK_MAX_PORTS) {
        tsk_fini(s);
        return -1;
      }
      double *j = jq[t->port];
      memcpy(s->q0[i], j, sizeof s->q0[i]);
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
  for (int k = 0; k < TSK_MAX_PORTS; k++) s->cur_port[k] = -1;
  return 0;
}

void tsk_fini(tsk_state *s) {
  free(s->task);
  free(s->tp);
  free(s->q0);
  free(s->done);
  memset(s, 0, sizeof *s);
}

static void mark_done(tsk_state *s, long i, tsk_events *ev) {
  if (i < 0 || s->done[i]) return;
  s->done[i] = 1;
  s->n_done++;
  note(ev->done, &ev->n_done, i);
}

/* Switch a channel to the newest started task among those matching. */
static void advance(tsk_state *s, long *cur, long newest, tsk_events *ev) {
  if (newest == *cur) return;
  mark_done(s, *cur, ev); /* handed over */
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

void tsk_step(tsk_state *s, int64_t t_ns, const tsk_meas *m, tsk_refs *out, tsk_events *ev) {
  memset(ev, 0, sizeof *ev);
  memset(out, 0, sizeof *out);
  for (int k = 0; k < TSK_MAX_PORTS; k++) out->cur_port[k] = -1;
  long newest_pose = -1, newest_port[TSK_MAX_PORTS] = {-1, -1, -1, -1};
  for (size_t i = 0; i < s->n; i++) {
    if (s->task[i].t0_ns > t_ns) continue;
    if (s->task[i].kind == TSK_GOTO)
      newest_pose = (long)i;
    else
      newest_port[s->task[i].port] = (long)i;
  }
  advance(s, &s->cur_pose, newest_pose, ev);
  for (int k = 0; k < TSK_MAX_PORTS; k++) advance(s, &s->cur_port[k], newest_port[k], ev);

  /* pose */
  const long g = s->cur_pose;
  traj_eval(g >= 0 ? &s->tp[g] : &s->hold, t_ns, &out->pose);
  out->cur_pose = g;
  if (g >= 0 && !s->done[g] && out->pose.done) {
    double d[3] = {out->pose.p[0] - m->r[0], out->pose.p[1] - m->r[1], out->pose.p[2] - m->r[2]};
    if (vec_norm(d) <= s->task[g].tol_m && att_error_angle(out->pose.q, m->q) <= s->task[g].tol_rad)
      mark_done(s, g, ev);
  }
  /* joints */
  for (int k = 0; k < m->n_ports && k < TSK_MAX_PORTS; k++) {
    const long e = s->cur_port[k];
    ehs_ctrl_ref *r = &out->joint[k];
    out->cur_port[k] = e;
    if (e < 0) {
      r->q3 = s->q_init[0];
      r->q2 = s->q_init[1];
      r->x = s->q_init[2];
      out->ctrl[k] = EHS_CTRL_GAIN_SCHEDULED;
      continue;
    }
    const tsk_task *t = &s->task[e];
    joint_ref(s, e, t_ns, r);
    out->ctrl[k] = t->ctrl;
    if (!s->done[e] && t_ns >= t->t0_ns + t->T_ns) {
      const double *j = m->joint[k];
      int ok = 1;
      if ((t->joints & TSK_J3) && fabs(j[0] - t->j3_rad) > t->tol_rad) ok = 0;
      if ((t->joints & TSK_J2) && fabs(j[1] - t->j2_rad) > t->tol_rad) ok = 0;
      if ((t->joints & TSK_X) && fabs(j[2] - t->x_m) > t->tol_m) ok = 0;
      if (ok) mark_done(s, e, ev);
    }
  }
}
