/* record.c — the recorder's storage and its CSV files. */
#include "record.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "ocodec.h"

static int grow(void **p, size_t *cap, size_t need, size_t elem) {
  if (need <= *cap) return 0;
  size_t c = *cap ? *cap * 2 : 1024;
  while (c < need) c *= 2;
  void *q = realloc(*p, c * elem);
  if (!q) return -ENOMEM;
  *p = q;
  *cap = c;
  return 0;
}

int rec_add_truth(recorder *r, const swarm_Truth *t) {
  if (grow((void **)&r->truth, &r->cap_truth, r->n_truth + 1, sizeof *r->truth)) return -ENOMEM;
  r->truth[r->n_truth++] = *t; /* Truth has no pointers: a plain copy */
  return 0;
}

int rec_add_event(recorder *r, const swarm_Event *e) {
  if (grow((void **)&r->ev, &r->cap_ev, r->n_ev + 1, sizeof *r->ev)) return -ENOMEM;
  rec_event *d = &r->ev[r->n_ev];
  d->tick = e->tick;
  d->t_ns = e->t_ns;
  d->kind = strdup(e->kind ? e->kind : "");
  d->detail = strdup(e->detail ? e->detail : "");
  if (!d->kind || !d->detail) {
    free(d->kind);
    free(d->detail);
    return -ENOMEM;
  }
  d->agent = e->agent;
  d->port = e->port;
  d->peer_agent = e->peer_agent;
  d->peer_port = e->peer_port;
  d->mode_from = e->mode_from;
  d->mode_to = e->mode_to;
  d->seq = r->n_ev++;
  return 0;
}

int rec_add_status(recorder *r, const swarm_AgentStatus *m) {
  if (m->tick < 0 || !m->nav_valid) return 0;
  if (grow((void **)&r->nav, &r->cap_nav, r->n_nav + 1, sizeof *r->nav)) return -ENOMEM;
  rec_nav *d = &r->nav[r->n_nav++];
  d->tick = m->tick;
  d->t_ns = m->t_ns;
  d->agent = m->agent;
  d->mode = m->mode;
  d->tier = m->nav_tier;
  memcpy(d->r, m->r_nav_LVLH, sizeof d->r);
  memcpy(d->v, m->v_nav_LVLH, sizeof d->v);
  memcpy(d->P, m->P_nav_diag, sizeof d->P);
  memcpy(d->q, m->q_est_LVLH_B, sizeof d->q);
  for (int k = 0; k < 3; k++) d->P_att[k] = m->P_diag[6 + k];
  d->range_m = m->nav_range_m;
  return 0;
}

static int cmp_truth(const void *pa, const void *pb) {
  const swarm_Truth *a = pa, *b = pb;
  if (a->tick != b->tick) return a->tick < b->tick ? -1 : 1;
  return (a->agent > b->agent) - (a->agent < b->agent);
}

/* Tick order; within a tick an order that does not depend on arrival
 * (world and agents publish concurrently): agent, kind, detail, then
 * arrival only among identical events. */
static int cmp_event(const void *pa, const void *pb) {
  const rec_event *a = pa, *b = pb;
  if (a->tick != b->tick) return a->tick < b->tick ? -1 : 1;
  if (a->agent != b->agent) return a->agent < b->agent ? -1 : 1;
  int c = strcmp(a->kind, b->kind);
  if (c == 0) c = strcmp(a->detail, b->detail);
  if (c != 0) return c;
  return (a->seq > b->seq) - (a->seq < b->seq);
}

static int cmp_nav(const void *pa, const void *pb) {
  const rec_nav *a = pa, *b = pb;
  if (a->tick != b->tick) return a->tick < b->tick ? -1 : 1;
  return (a->agent > b->agent) - (a->agent < b->agent);
}

void rec_sort(recorder *r) {
  if (r->n_truth) qsort(r->truth, r->n_truth, sizeof *r->truth, cmp_truth);
  if (r->n_nav) qsort(r->nav, r->n_nav, sizeof *r->nav, cmp_nav);
  if (r->n_ev) qsort(r->ev, r->n_ev, sizeof *r->ev, cmp_event);
}

const swarm_Truth *rec_last_truth(const recorder *r, int32_t agent) {
  for (size_t i = r->n_truth; i-- > 0;)
    if (r->truth[i].agent == agent) return &r->truth[i];
  return NULL;
}

const swarm_Truth *rec_truth_at(const recorder *r, int64_t tick, int32_t agent) {
  size_t lo = 0, hi = r->n_truth;
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    const swarm_Truth *t = &r->truth[mid];
    if (t->tick < tick || (t->tick == tick && t->agent < agent)) lo = mid + 1;
    else hi = mid;
  }
  if (lo < r->n_truth && r->truth[lo].tick == tick && r->truth[lo].agent == agent) return &r->truth[lo];
  return NULL;
}

const rec_event *rec_find_event(const recorder *r, const char *kind) {
  for (size_t i = 0; i < r->n_ev; i++)
    if (strcmp(r->ev[i].kind, kind) == 0) return &r->ev[i];
  return NULL;
}

int64_t rec_end_tick(const recorder *r) {
  int64_t end = r->n_truth ? r->truth[r->n_truth - 1].tick : -1; /* sorted by tick */
  const rec_event *e = rec_find_event(r, "run_end");
  if (e && e->tick > end && strcmp(e->detail, "startup failed") != 0) end = e->tick;
  return end;
}

size_t rec_telemetry_gaps(const recorder *r, const scn_scenario *s) {
  const int64_t end = rec_end_tick(r);
  if (end < 0) return 0;
  size_t have = 0;
  for (size_t i = 0; i < r->n_truth; i++) {
    const swarm_Truth *t = &r->truth[i];
    if (i > 0 && t->tick == r->truth[i - 1].tick && t->agent == r->truth[i - 1].agent) continue;
    have += t->tick >= 0 && t->tick <= end && scn_agent_index(s, t->agent) < s->n_agents;
  }
  return (size_t)(end + 1) * s->n_agents - have;
}

void rec_nav_error(const rec_nav *n, const swarm_Truth *t, rec_nav_err *out) {
  double e2 = 0.0, nees = 0.0;
  int nees_ok = 1;
  for (int k = 0; k < 3; k++) {
    out->e[k] = n->r[k] - t->r_LVLH[k];
    e2 += out->e[k] * out->e[k];
    if (n->P[k] > 0.0) nees += out->e[k] * out->e[k] / n->P[k];
    else nees_ok = 0;
  }
  out->pos_m = sqrt(e2);
  out->att_rad = att_error_angle(t->q_LVLH_B, n->q);
  out->nees_pos = nees_ok ? nees : NAN;
}

static FILE *open_in(const char *dir, const char *name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return fopen(path, "w");
}

/* CSV field: quoted when it holds a comma, quote or newline. */
static void csv_str(FILE *f, const char *s) {
  if (strpbrk(s, ",\"\n\r") == NULL) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
  }
  fputc('"', f);
}

#define G17 "%.17g"

/* telemetry/nav.csv: each estimate beside the truth of its tick
 * (docs/outputs.md, "nav.csv"). */
static void write_nav(const recorder *r, FILE *f) {
  fprintf(f, "t_s,tick,agent,mode,tier,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sx_m,sy_m,sz_m,svx_mps,svy_mps,"
             "svz_mps,satt_x_rad,satt_y_rad,satt_z_rad,range_m,ex_m,ey_m,ez_m,pos_err_m,att_err_rad,"
             "nees_pos\n");
  for (size_t i = 0; i < r->n_nav; i++) {
    const rec_nav *n = &r->nav[i];
    const char *mode = ocodec_mode_name(n->mode), *tier = ocodec_tier_name(n->tier);
    fprintf(f, G17 ",%lld,%d,", (double)n->t_ns * 1e-9, (long long)n->tick, n->agent);
    if (mode) fprintf(f, "%s,", mode);
    else fprintf(f, "%d,", n->mode);
    if (tier) fprintf(f, "%s", tier);
    else fprintf(f, "%d", n->tier);
    for (int k = 0; k < 3; k++) fprintf(f, "," G17, n->r[k]);
    for (int k = 0; k < 3; k++) fprintf(f, "," G17, n->v[k]);
    for (int k = 0; k < 6; k++) fprintf(f, "," G17, sqrt(fmax(n->P[k], 0.0)));
    for (int k = 0; k < 3; k++) fprintf(f, "," G17, sqrt(fmax(n->P_att[k], 0.0)));
    fprintf(f, "," G17, n->range_m);
    const swarm_Truth *t = rec_truth_at(r, n->tick, n->agent);
    if (t == NULL) {
      fputs(",,,,,,\n", f);
      continue;
    }
    rec_nav_err err;
    rec_nav_error(n, t, &err);
    for (int k = 0; k < 3; k++) fprintf(f, "," G17, err.e[k]);
    fprintf(f, "," G17 "," G17 ",", err.pos_m, err.att_rad);
    if (!isnan(err.nees_pos)) fprintf(f, G17, err.nees_pos);
    fputc('\n', f);
  }
}

int rec_write_csv(const recorder *r, const char *dir, const scn_scenario *s) {
  FILE *ft = open_in(dir, "truth.csv"), *fa = open_in(dir, "actuators.csv"),
       *fe = open_in(dir, "events.csv"), *fh = open_in(dir, "ehs.csv"), *fn = open_in(dir, "nav.csv");
  int ret = 0;
  if (!ft || !fa || !fe || !fh || !fn) {
    ret = -errno;
    goto out;
  }
  fprintf(ft, "t_s,tick,agent,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,wx_radps,wy_radps,"
              "wz_radps,roll_rad,pitch_rad,yaw_rad,live,state_digest\n");
  fprintf(fa, "t_s,tick,agent,fx_B_N,fy_B_N,fz_B_N,tx_B_Nm,ty_B_Nm,tz_B_Nm,fx_LVLH_N,fy_LVLH_N,"
              "fz_LVLH_N,hx_B_Nms,hy_B_Nms,hz_B_Nms,impulse_x_LVLH_Ns,impulse_y_LVLH_Ns,"
              "impulse_z_LVLH_Ns,delta_v_mps,propellant_kg,saturated_s\n");
  fprintf(fh, "t_s,tick,agent,port,j3_deg,j2_deg,x_m,y_m,xd_mps,f_y_N,f_x_N,tau2_Nm,tau3_Nm,"
              "power_W,energy_J,tip_x_m,tip_y_m,tip_z_m,coil_A,coil_energy_J,mag_fx_N,mag_fy_N,"
              "mag_fz_N,latch_peer,latch_peer_port,latch_load_N\n");
  for (size_t i = 0; i < r->n_truth; i++) {
    const swarm_Truth *t = &r->truth[i];
    const double ts = (double)t->t_ns * 1e-9;
    double rpy[3];
    att_euler_from_quat(t->q_LVLH_B, rpy);
    fprintf(ft, G17 ",%lld,%d", ts, (long long)t->tick, t->agent);
    for (int k = 0; k < 3; k++) fprintf(ft, "," G17, t->r_LVLH[k]);
    for (int k = 0; k < 4; k++) fprintf(ft, "," G17, t->q_LVLH_B[k]);
    for (int k = 0; k < 3; k++) fprintf(ft, "," G17, t->v_LVLH[k]);
    for (int k = 0; k < 3; k++) fprintf(ft, "," G17, t->omega_B[k]);
    for (int k = 0; k < 3; k++) fprintf(ft, "," G17, rpy[k]);
    /* the tick's world digest, last so the columns before keep their places */
    fprintf(ft, ",%d,%016llx\n", t->live ? 1 : 0, (unsigned long long)t->state_digest);
    fprintf(fa, G17 ",%lld,%d", ts, (long long)t->tick, t->agent);
    for (int k = 0; k < 3; k++) fprintf(fa, "," G17, t->force_B[k]);
    for (int k = 0; k < 3; k++) fprintf(fa, "," G17, t->torque_B[k]);
    for (int k = 0; k < 3; k++) fprintf(fa, "," G17, t->force_LVLH[k]);
    for (int k = 0; k < 3; k++) fprintf(fa, "," G17, t->wheel_h_B[k]);
    for (int k = 0; k < 3; k++) fprintf(fa, "," G17, t->impulse_LVLH[k]);
    fprintf(fa, "," G17 "," G17 "," G17 "\n", t->delta_v_mps, t->propellant_kg, t->saturated_s);
    const scn_agent *ag = scn_find_agent(s, t->agent);
    const int np = ag ? ag->ehs_ports : 0;
    for (int p = 0; p < np; p++) {
      fprintf(fh, G17 ",%lld,%d,%d", ts, (long long)t->tick, t->agent, p);
      const double v[] = {t->ehs_q3_rad[p] * 180.0 / M_PI, t->ehs_q2_rad[p] * 180.0 / M_PI, t->ehs_x_m[p],
                          t->ehs_y_m[p], t->ehs_xd_mps[p], t->ehs_f_y_N[p], t->ehs_f_x_N[p],
                          t->ehs_tau2_Nm[p], t->ehs_tau3_Nm[p], t->ehs_power_W[p], t->ehs_energy_J[p],
                          t->ehs_tip_LVLH[p][0], t->ehs_tip_LVLH[p][1], t->ehs_tip_LVLH[p][2],
                          t->coil_i_A[p], t->coil_energy_J[p], t->mag_force_LVLH[p][0],
                          t->mag_force_LVLH[p][1], t->mag_force_LVLH[p][2]};
      for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) fprintf(fh, "," G17, v[k]);
      fprintf(fh, ",%d,%d," G17 "\n", t->latch_peer[p], t->latch_peer_port[p], t->latch_load_N[p]);
    }
  }
  fprintf(fe, "t_s,tick,kind,agent,port,peer_agent,peer_port,detail\n");

  for (size_t i = 0; i < r->n_ev; i++) {
    const rec_event *e = &r->ev[i];
    fprintf(fe, G17 ",%lld,", (double)e->t_ns * 1e-9, (long long)e->tick);
    csv_str(fe, e->kind);
    fprintf(fe, ",%d,%d,%d,%d,", e->agent, e->port, e->peer_agent, e->peer_port);
    csv_str(fe, e->detail);
    fputc('\n', fe);
  }
  write_nav(r, fn);
out:
  if (fn && fclose(fn) && !ret) ret = -errno;
  if (ft && fclose(ft) && !ret) ret = -errno;
  if (fa && fclose(fa) && !ret) ret = -errno;
  if (fe && fclose(fe) && !ret) ret = -errno;
  if (fh && fclose(fh) && !ret) ret = -errno;
  return ret;
}

void rec_free(recorder *r) {
  for (size_t i = 0; i < r->n_ev; i++) {
    free(r->ev[i].kind);
    free(r->ev[i].detail);
  }
  free(r->ev);
  free(r->truth);
  free(r->nav);
  memset(r, 0, sizeof *r);
}
