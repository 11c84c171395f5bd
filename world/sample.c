/* sample.c — each cubesat's Sensors and Truth in world terms (sample.h). */
#include "sample.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"

const char *sample_strerror(int err) {
  switch (err) {
#define SAMPLE_STR_(name, val, str) \
  case name:                        \
    return str;
    SAMPLE_ERRNO_MAP(SAMPLE_STR_)
#undef SAMPLE_STR_
  }
  return err == 0 ? "ok" : "unknown sample error";
}

int sample_init(sample *s, const sample_params *p) {
  if (s == NULL || p == NULL || (p->n > 0 && p->agent == NULL)) return SAMPLE_EINVAL;
  memset(s, 0, sizeof *s);
  s->sens = calloc(p->n > 0 ? p->n : 1, sizeof *s->sens);
  s->targets = calloc(p->n * (1 + VEH_MAX_EHS_PORTS) + 1, sizeof *s->targets);
  if (s->sens == NULL || s->targets == NULL) {
    sample_fini(s);
    snprintf(s->why, sizeof s->why, "sensors: out of memory");
    return SAMPLE_ENOMEM;
  }
  s->sens_tick = -1;
  for (size_t i = 0; i < p->n; i++) {
    const int r = sens_init(&s->sens[i], &p->sp, p->seed, p->agent[i].id);
    if (r < 0) {
      snprintf(s->why, sizeof s->why, "agent %d: sensors: %s", p->agent[i].id, sens_strerror(r));
      sample_fini(s);
      return SAMPLE_ESENSORS;
    }
    s->n = i + 1;
  }
  return 0;
}

void sample_fini(sample *s) {
  if (s == NULL) return;
  for (size_t i = 0; i < s->n && s->sens != NULL; i++) sens_fini(&s->sens[i]); /* the ones initialised */
  free(s->sens);
  free(s->targets);
  s->sens = NULL;
  s->targets = NULL;
  s->n = 0;
}

void sample_lvlh_state(const sample_params *p, const phys_world *phys, size_t i,
                       phys_body_state *st) {
  phys_body_state b;
  phys_get_state(phys, i, &b);
  const double t = phys_time_s(phys);
  *st = b;
  orbit_r_L_from_I(&p->orbit, t, b.r, st->r);
  orbit_v_L_from_I(&p->orbit, t, b.r, b.v, st->v);
  orbit_q_LB_from_IB(&p->orbit, t, b.q, st->q);
  orbit_r_L_from_I(&p->orbit, t, b.r_com, st->r_com);
  orbit_v_L_from_I(&p->orbit, t, b.r_com, b.v_com, st->v_com);
}

/* A point of the simulation frame in LVLH. */
static void lvlh_point(const sample_params *p, const phys_world *phys, const double p_I[3],
                       double p_L[3]) {
  orbit_r_L_from_I(&p->orbit, phys_time_s(phys), p_I, p_L);
}

/* The end-effector camera of pose es in LVLH (sensors.h cam_ehs_L,
 * cam_ehs_dir_L): at the tip's contact point, the point its TIP target is
 * seen at, looking out along the boom, the tip link's axis d (the contact
 * point is C + (x - x_folded/2) d, so d points from the box centre C to the
 * tip; folded, J2 = 0, it is the face normal). */
static void ehs_camera(const sample_params *p, const phys_world *phys, const phys_ehs_state *es,
                       double c_L[3], double u_L[3]) {
  double R_LI[3][3];
  lvlh_point(p, phys, es->tip_W, c_L);
  orbit_R_LI(&p->orbit, phys_time_s(phys), R_LI);
  for (int r = 0; r < 3; r++)
    u_L[r] = R_LI[r][0] * es->tip_axis_W[0] + R_LI[r][1] * es->tip_axis_W[1] +
             R_LI[r][2] * es->tip_axis_W[2];
}

/* Every bus and end effector in LVLH, what the cameras can see. */
static void collect_targets(sample *s, const sample_params *p, const phys_world *phys) {
  int n = 0;
  for (size_t i = 0; i < p->n; i++) {
    phys_body_state st;
    sample_lvlh_state(p, phys, i, &st);
    sens_target *t = &s->targets[n++];
    t->owner = p->agent[i].id;
    t->kind = SENS_TARGET_BUS;
    t->port = -1;
    memcpy(t->p_L, st.r, sizeof t->p_L);
    for (int k = 0; k < p->agent[i].n_ehs; k++) {
      phys_ehs_state es;
      phys_get_ehs_pose(phys, i, k, &es);
      t = &s->targets[n++];
      t->owner = p->agent[i].id;
      t->kind = SENS_TARGET_TIP;
      t->port = k;
      lvlh_point(p, phys, es.tip_W, t->p_L);
    }
  }
  s->n_targets = n;
}

int sample_begin(sample *s, const sample_params *p, const sample_in *in) {
  /* the sensors measure once per tick (the run_end sample repeats none) */
  const int measure = in->tick > s->sens_tick;
  if (measure) collect_targets(s, p, in->phys);
  s->sens_tick = in->tick;
  return measure;
}

/* Cubesat i's sensors this tick (sensors.h): the truth st (LVLH), the
 * magnets' field at its magnetometer, its end-effector cameras, the targets
 * around, its latch switches, coil currents and tip proximity. */
static int measure(sample *s, const sample_params *p, const sample_in *in, size_t i,
                   const phys_body_state *st, sample_sens_out *m) {
  const eff *e = in->effect;
  const eff_agent *ea = &e->agent[i];
  const int n_ehs = p->agent[i].n_ehs;
  const double t = phys_time_s(in->phys);
  sens_truth tr;
  memset(&tr, 0, sizeof tr);
  memcpy(tr.r_L, st->r, sizeof tr.r_L);
  memcpy(tr.v_L, st->v, sizeof tr.v_L);
  memcpy(tr.q_LB, st->q, sizeof tr.q_LB);
  memcpy(tr.w_B, st->w_B, sizeof tr.w_B);
  /* the field of every magnet near the magnetometer (own ones included:
   * the paper's stated drawback), LVLH axes */
  if (e->n_tips > 0) {
    phys_body_state si;
    phys_get_state(in->phys, i, &si);
    double off_W[3], x_W[3], B_W[3] = {0, 0, 0}, R_LI[3][3];
    att_rotate(si.q, p->sp.mag.pos_B_m, off_W);
    for (int k = 0; k < 3; k++) x_W[k] = si.r[k] + off_W[k];
    mag_field_at(&in->effect->grid, &p->mp, e->tips, e->n_tips, x_W, B_W);
    orbit_R_LI(&p->orbit, t, R_LI);
    for (int r = 0; r < 3; r++)
      tr.magnets_L_T[r] = R_LI[r][0] * B_W[0] + R_LI[r][1] * B_W[1] + R_LI[r][2] * B_W[2];
  }
  tr.n_ehs = n_ehs;
  for (int k = 0; k < n_ehs; k++) {
    phys_ehs_state es;
    phys_get_ehs_pose(in->phys, i, k, &es);
    tr.ehs_q3_rad[k] = es.q3;
    tr.ehs_q2_rad[k] = es.q2;
    tr.ehs_x_m[k] = es.x;
    tr.latched[k] = ea->port[k].latch_id >= 0;
    ehs_camera(p, in->phys, &es, tr.cam_ehs_L[k], tr.cam_ehs_dir_L[k]);
  }
  tr.targets = s->targets;
  tr.n_targets = s->n_targets;
  const int r = sens_step(&s->sens[i], &p->sp, &tr, &m->o, in->t_ns);
  if (r < 0) {
    memset(&m->o, 0, sizeof m->o);
    snprintf(s->why, sizeof s->why, "agent %d sensors: %s", p->agent[i].id, sens_strerror(r));
    return SAMPLE_ESENSORS;
  }
  m->measured = 1;
  for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) {
    /* a switch dropped out (a port fault) reads open: the wire has no flag per port */
    m->latched[k] = k < n_ehs && m->o.latch.valid && m->o.latch.port_valid[k] && m->o.latch.latched[k];
    m->latch_peer[k] = ea->port[k].latch_peer;
    m->latch_peer_port[k] = ea->port[k].latch_peer_port;
    m->coil_i_A[k] = ea->port[k].coil.i_A;
    m->tip_dist_m[k] = -1.0;
  }
  /* proximity: the nearest foreign tip near each own tip */
  for (int j = 0; j < e->grid.n_pairs; j++) {
    const mag_pair *pr = &e->grid.pairs[j];
    if (pr->d_m > SAMPLE_PROXIMITY_M) continue;
    const int own = e->tip_agent[pr->i] == i ? pr->i : e->tip_agent[pr->j] == i ? pr->j : -1;
    if (own < 0) continue;
    double *d = &m->tip_dist_m[e->tip_port[own]];
    if (*d < 0.0 || pr->d_m < *d) *d = pr->d_m;
  }
  return 0;
}

int sample_sensors(sample *s, const sample_params *p, const sample_in *in, size_t i, int measure_now,
                   sample_sens_out *out) {
  memset(out, 0, sizeof *out);
  phys_body_state st;
  sample_lvlh_state(p, in->phys, i, &st);
  for (int k = 0; k < p->agent[i].n_ehs; k++) {
    phys_ehs_state es;
    phys_get_ehs_pose(in->phys, i, k, &es);
    double y, yd;
    ehs_bar_state(&p->geom, es.x, es.xd, &y, &yd);
    out->ehs_q3_rad[k] = es.q3;
    out->ehs_q2_rad[k] = es.q2;
    out->ehs_y_m[k] = y;
    out->ehs_q3d_radps[k] = es.q3d;
    out->ehs_q2d_radps[k] = es.q2d;
    out->ehs_yd_mps[k] = yd;
  }
  memcpy(out->wheel_h_B, in->plant->agent[i].as.h_B, sizeof out->wheel_h_B);
  int r = 0;
  if (measure_now) r = measure(s, p, in, i, &st, out);
  if (p->nav_truth) { /* else the agent navigates on its sensors */
    out->truth_valid = 1;
    memcpy(out->r_L, st.r, sizeof out->r_L);
    memcpy(out->v_L, st.v, sizeof out->v_L);
    memcpy(out->q_LB, st.q, sizeof out->q_LB);
    memcpy(out->w_B, st.w_B, sizeof out->w_B);
  }
  return r;
}

void sample_truth(const sample *s, const sample_params *p, const sample_in *in, size_t i,
                     sample_truth_out *out) {
  (void)s;
  const plant_agent *pa = &in->plant->agent[i];
  const eff_agent *ea = &in->effect->agent[i];
  memset(out, 0, sizeof *out);
  phys_body_state st;
  sample_lvlh_state(p, in->phys, i, &st);
  memcpy(out->r_L, st.r, sizeof out->r_L);
  memcpy(out->v_L, st.v, sizeof out->v_L);
  memcpy(out->q_LB, st.q, sizeof out->q_LB);
  memcpy(out->w_B, st.w_B, sizeof out->w_B);
  memcpy(out->force_B, pa->last_out.force_B, sizeof out->force_B);
  memcpy(out->torque_B, pa->last_out.torque_B, sizeof out->torque_B);
  att_rotate(st.q, pa->last_out.force_B, out->force_L);
  out->acc = pa->as;
  out->n_ehs = p->agent[i].n_ehs;
  for (int k = 0; k < out->n_ehs; k++) {
    sample_truth_port *o = &out->port[k];
    const eff_port *ep = &ea->port[k];
    phys_ehs_state es;
    phys_get_ehs_pose(in->phys, i, k, &es);
    double y, yd;
    ehs_bar_state(&p->geom, es.x, es.xd, &y, &yd);
    o->q3_rad = es.q3;
    o->q2_rad = es.q2;
    o->x_m = es.x;
    o->y_m = y;
    o->xd_mps = es.xd;
    lvlh_point(p, in->phys, es.tip_W, o->tip_L);
    o->drive = pa->ehs_out[k];
    o->drive_acc = pa->ehs_as[k];
    o->coil_i_A = ep->coil.i_A;
    o->coil_energy_J = ep->coil.energy_J;
    double R_LI[3][3];
    orbit_R_LI(&p->orbit, phys_time_s(in->phys), R_LI);
    for (int r = 0; r < 3; r++)
      o->mag_force_L[r] = R_LI[r][0] * ep->mag_F_W[0] + R_LI[r][1] * ep->mag_F_W[1] +
                          R_LI[r][2] * ep->mag_F_W[2];
    o->latch_peer = ep->latch_peer;
    o->latch_peer_port = ep->latch_peer_port;
    /* the tick's mean load: the peak of single steps is the capture's
     * impulse over dt, which depends on dt (latch_max_load_N) */
    o->latch_load_N = ep->latch_impulse_Ns * p->control_hz;
    o->latch_max_load_N = ep->latch_max_N;
  }
  for (int k = out->n_ehs; k < VEH_MAX_EHS_PORTS; k++) out->port[k].latch_peer_port = -1;
  out->collisions = ea->collisions;
}

uint64_t sample_digest(const sample *s, uint64_t h) {
  for (size_t i = 0; i < s->n; i++) h = sens_digest(&s->sens[i], h);
  return h;
}
