/* plant.c — one tick of the world's physics (plant.h). */
#include "plant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "att.h"
#include "vec.h"
#include "wdigest.h"

const char *plant_strerror(int err) {
  switch (err) {
#define PLANT_STR_(name, val, str) \
  case name:                       \
    return str;
    PLANT_ERRNO_MAP(PLANT_STR_)
#undef PLANT_STR_
  }
  return err == 0 ? "ok" : "unknown plant error";
}

/* [s] monotonic wall clock (the wall-time split only). */
static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int plant_init(plant *s, const plant_params *p) {
  if (s == NULL || p == NULL || (p->n > 0 && p->agent == NULL)) return PLANT_EINVAL;
  memset(s, 0, sizeof *s);
  const size_t n = p->n > 0 ? p->n : 1;
  s->agent = calloc(n, sizeof *s->agent);
  s->coil_A = calloc(n, sizeof *s->coil_A);
  if (s->agent == NULL || s->coil_A == NULL) {
    plant_fini(s);
    return PLANT_ENOMEM;
  }
  s->n = p->n;
  for (size_t i = 0; i < s->n; i++) {
    act_reset(&s->agent[i].as);
    for (int k = 0; k < p->agent[i].n_ehs; k++) ehs_act_reset(&s->agent[i].ehs_as[k]);
  }
  return 0;
}

void plant_fini(plant *s) {
  if (s == NULL) return;
  free(s->agent);
  free(s->coil_A);
  memset(s, 0, sizeof *s);
}

/* The EHS drives of cubesat i for one physics step.  A port whose brake
 * holds (braked and at rest) and that is not latched is frozen: stepped
 * as a rigid part of the bus (phys_freeze_ports); a port commanded to
 * move is unfrozen first.  All ports frozen, the cubesat is one rigid
 * body. */
static void step_ehs(plant *s, const plant_params *p, const plant_in *in, const plant_out *out,
                     size_t i, double dt) {
  plant_agent *sl = &s->agent[i];
  const int n_ehs = p->agent[i].n_ehs;
  if (n_ehs == 0) return;
  const ehs_act_cmd *cmd = in->cmd[i].ehs;
  const unsigned latched = in->effect->agent[i].latched;
  phys_ehs_state es[VEH_MAX_EHS_PORTS];
  unsigned want = 0, was = 0;
  phys_frozen_ports(in->phys, i, &was);
  for (int k = 0; k < n_ehs; k++) {
    phys_get_ehs_pose(in->phys, i, k, &es[k]);
    const int at_rest = fabs(es[k].q3d) < PLANT_FREEZE_RATE && fabs(es[k].q2d) < PLANT_FREEZE_RATE &&
                        fabs(es[k].xd) < PLANT_FREEZE_RATE;
    /* a faulted drive does not hold as the brake does (dead: free; stuck:
     * its effort acts), so its port stays on its links */
    if (cmd[k].braked && at_rest && !((latched >> k) & 1u) && !ehs_act_faulted(&sl->ehs_as[k]))
      want |= 1u << k;
  }
  if (want != was) {
    const int r = phys_freeze_ports(in->phys, i, want);
    if (r < 0 && out->warn) { /* stays as it was, which is exact too, only slower */
      char line[160];
      snprintf(line, sizeof line, "agent %d: freezing ports 0x%x: %s",
               in->effect->agent[i].id, want, phys_strerror(r));
      out->warn(line);
    }
    phys_frozen_ports(in->phys, i, &was); /* the joints read as before: a port unfrozen
                                             starts at rest, the others keep their rates */
  }
  for (int k = 0; k < n_ehs; k++) {
    if ((was >> k) & 1u) { /* held: no drive acts */
      memset(&sl->ehs_out[k], 0, sizeof sl->ehs_out[k]);
      continue;
    }
    const ehs_act_joint j = {es[k].q3, es[k].q2, es[k].x, es[k].q3d, es[k].q2d, es[k].xd};
    ehs_act_step(&sl->ehs_as[k], &p->ehs_ap, &cmd[k], &j, dt, &sl->ehs_out[k]);
    const ehs_act_out *o = &sl->ehs_out[k];
    phys_set_ehs_effort(in->phys, i, k, o->tau3_total_Nm, o->tau2_total_Nm, o->f_x_N);
  }
}

/* Thrusters and wheels of cubesat i for one physics step: the bus's
 * wrench, thrust acting through the folded vehicle's COM. */
static void step_bus(plant *s, const plant_params *p, const plant_in *in, size_t i, double dt) {
  plant_agent *sl = &s->agent[i];
  phys_body_state st, st_L; /* simulation frame; LVLH for the accounting */
  phys_get_state(in->phys, i, &st);
  orbit_q_LB_from_IB(&p->orbit, phys_time_s(in->phys), st.q, st_L.q);
  act_step(&sl->as, &p->agent[i].ap, &in->cmd[i].act, st_L.q, st.w_B, dt, &sl->last_out);
  double f_W[3], tau_B[3];
  att_rotate(st.q, sl->last_out.force_B, f_W);
  double arm[3];
  vec_cross(p->agent[i].thrust_arm_B, sl->last_out.force_B, arm);
  for (int k = 0; k < 3; k++) tau_B[k] = sl->last_out.torque_B[k] + sl->last_out.gyro_B[k] + arm[k];
  phys_set_wrench(in->phys, i, f_W, tau_B);
}

int plant_step(plant *s, const plant_params *p, const plant_in *in, const plant_out *out) {
  const double dt = 1.0 / p->physics_hz;
  for (size_t i = 0; i < s->n; i++) memcpy(s->coil_A[i], in->cmd[i].coil_A, sizeof s->coil_A[i]);
  double t0 = now_s(), ta = t0;
  for (int k = 0; k < p->steps_per_tick; k++) {
    for (size_t i = 0; i < s->n; i++) {
      step_bus(s, p, in, i, dt);
      step_ehs(s, p, in, out, i, dt);
    }
    const int64_t t_end_ns = in->t_ns + (in->t_end_ns - in->t_ns) * (k + 1) / p->steps_per_tick;
    double tb = now_s();
    s->wall_act_s += tb - ta;
    int r = eff_magnets(in->effect, in->effect_params, in->phys,
                        (const double(*)[VEH_MAX_EHS_PORTS])s->coil_A, t_end_ns);
    ta = now_s();
    s->wall_mag_s += ta - tb;
    if (r < 0) {
      snprintf(s->why, sizeof s->why, "end effectors: %s", in->effect->why);
      return PLANT_EEFFECT;
    }
    r = phys_step(in->phys);
    tb = now_s();
    s->wall_phys_s += tb - ta;
    if (r < 0) {
      snprintf(s->why, sizeof s->why, "physics step: %s", phys_strerror(r));
      return PLANT_EPHYS;
    }
    r = eff_after_step(in->effect, in->effect_params, in->phys, out->events);
    ta = now_s();
    s->wall_after_s += ta - tb;
    if (r < 0) {
      snprintf(s->why, sizeof s->why, "end effectors: %s", in->effect->why);
      return PLANT_EEFFECT;
    }
  }
  s->wall_s += ta - t0;
  return 0;
}

uint64_t plant_digest(const plant *s, uint64_t h) {
  for (size_t i = 0; i < s->n; i++) {
    const plant_agent *a = &s->agent[i];
    for (int k = 0; k < 3; k++) h = wdigest_double(h, a->as.h_B[k]);
    for (int q = 0; q < VEH_MAX_EHS_PORTS; q++) {
      const ehs_act_state *e = &a->ehs_as[q];
      h = wdigest_i64(h, e->holding);
      for (int k = 0; k < 3; k++) h = wdigest_double(h, e->hold[k]);
    }
    /* the faults in force only: a run without faults hashes none */
    for (int u = 0; u < 2; u++)
      for (int k = 0; k < 3; k++)
        if (a->as.fault[u][k] != ACT_FAULT_OK) {
          h = wdigest_i64(h, 10 * u + k);
          h = wdigest_i64(h, a->as.fault[u][k]);
          h = wdigest_double(h, a->as.fault_value[u][k]);
        }
    for (int q = 0; q < VEH_MAX_EHS_PORTS; q++)
      for (int d = 0; d < 3; d++)
        if (a->ehs_as[q].fault[d] != ACT_FAULT_OK) {
          h = wdigest_i64(h, 100 + 10 * q + d);
          h = wdigest_i64(h, a->ehs_as[q].fault[d]);
          h = wdigest_double(h, a->ehs_as[q].fault_value[d]);
        }
  }
  return h;
}
