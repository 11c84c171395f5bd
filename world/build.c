/* build.c — the world from the scenario (build.h). */
#include "build.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"

const char *wbuild_strerror(int err) {
  switch (err) {
#define WBUILD_STR_(name, val, str) \
  case name:                        \
    return str;
    WBUILD_ERRNO_MAP(WBUILD_STR_)
#undef WBUILD_STR_
  }
  return err == 0 ? "ok" : "unknown build error";
}

void wbuild_ehs_spec(const veh_params *v, const ehs_geom *g, int port, phys_ehs_spec *e) {
  memset(e, 0, sizeof *e);
  veh_ehs_box_centre(v, port, e->C_B);
  ehs_mount_axes(port, e->R_BM);
  e->m_housing = g->m_housing;
  e->m_head = g->m_head;
  e->m_links = g->m_links;
  e->m_tip = g->m_tip;
  e->x_folded = ehs_x_folded(g);
  e->x_max = ehs_reach(g);
  e->L_E = g->L_E;
  e->segments = EHS_SEGMENTS;
  e->q3_min = -EHS_J3_LIMIT_DEG * M_PI / 180.0;
  e->q3_max = EHS_J3_LIMIT_DEG * M_PI / 180.0;
  e->q2_min = -EHS_J2_LIMIT_DEG * M_PI / 180.0;
  e->q2_max = EHS_J2_LIMIT_DEG * M_PI / 180.0;
  e->x = e->x_folded;
}

void wbuild_body_spec(const scn_scenario *s, const ehs_geom *g, const orbit_params *orbit,
                      size_t i, phys_body_spec *b, double thrust_arm_B[3]) {
  const scn_agent *a = &s->agents[i];
  memset(b, 0, sizeof *b);
  /* The bus alone: its EHS are links of the multibody.  The thrusters act
   * through the COM of the folded vehicle. */
  double m_fold, com_fold[3], I_fold[3][3];
  veh_mass_properties(&s->vehicle, a->ehs_ports, &m_fold, com_fold, I_fold);
  veh_mass_properties(&s->vehicle, 0, &b->mass_kg, b->com_B, b->I_B);
  for (int k = 0; k < 3; k++) thrust_arm_B[k] = com_fold[k] - b->com_B[k];
  b->n_ehs = a->ehs_ports;
  for (int p = 0; p < a->ehs_ports; p++) wbuild_ehs_spec(&s->vehicle, g, p, &b->ehs[p]);
  for (int k = 0; k < 3; k++) {
    b->half_extents_B[k] = 0.5 * s->vehicle.bus_size_m[k];
    b->r[k] = a->pose[k]; /* at t = 0 the simulation frame is LVLH */
    b->w_B[k] = a->angular_velocity[k];
  }
  orbit_v_I_from_L(orbit, 0.0, a->pose, a->velocity, b->v); /* + w x r */
  att_quat_from_euler(&a->pose[3], b->q);
}

/* The models' parameters, from their defaults and the scenario. */
static int build_params(wbuild *b, const scn_scenario *s, char *why, size_t why_len) {
  ehs_geom_for_mass(&b->geom, s->vehicle.ehs_mass_kg);
  eff_params *e = &b->effect;
  mag_default_params(&e->mp);
  mag_coil_default(&e->cp);
  dock_default_params(&e->dp);
  e->physics_hz = s->physics_hz;
  e->n = s->n_agents;
  e->agent = b->effect_agent;
  sample_params *sm = &b->sample;
  sens_default_params(&sm->sp);
  for (size_t k = 0; k < s->n_sensor_keys; k++) /* checked at load */
    sens_param_set(&sm->sp, s->sensor_keys[k].name, s->sensor_keys[k].value);
  sm->seed = s->seed;
  sm->geom = b->geom;
  sm->mp = e->mp;
  sm->nav_truth = s->navigation == SCN_NAV_TRUTH;
  sm->control_hz = s->control_hz;
  sm->n = s->n_agents;
  sm->agent = b->sample_agent;
  plant_params *pl = &b->plant;
  pl->steps_per_tick = (int)(s->physics_hz / s->control_hz);
  ehs_act_default_params(&pl->ehs_ap, s->vehicle.j1_force_limit_N, s->vehicle.joint_torque_limit_Nm,
                         1.0 / s->physics_hz);
  pl->ehs_ap.geom = b->geom;
  pl->physics_hz = s->physics_hz;
  pl->n = s->n_agents;
  pl->agent = b->plant_agent;
  const int r = orbit_params_init(&pl->orbit, s->orbit == SCN_ORBIT_CW ? ORBIT_CW : ORBIT_NONE,
                                  s->altitude_km);
  if (r < 0) {
    snprintf(why, why_len, "orbit: %s", orbit_strerror(r));
    return WBUILD_EORBIT;
  }
  sm->orbit = pl->orbit;
  roster_params *ro = &b->roster;
  ro->n = s->n_agents;
  ro->agent = b->roster_agent;
  ro->ehs_ap = pl->ehs_ap;
  ro->coil_i_max_A = e->cp.i_max_A;
  ro->link_on = scn_link_on(s);
  ro->realtime = 0;
  ro->tick_timeout_s = s->timeouts.tick_s;
  ro->success_all_tasks = s->success_all_tasks_done && s->n_tasks != 0;
  return 0;
}

int wbuild_init(wbuild *b, const scn_scenario *s, char *why, size_t why_len) {
  if (b == NULL || s == NULL || why == NULL) return WBUILD_EINVAL;
  memset(b, 0, sizeof *b);
  snprintf(why, why_len, "ok");
  const size_t n = s->n_agents > 0 ? s->n_agents : 1;
  b->roster_agent = calloc(n, sizeof *b->roster_agent);
  b->plant_agent = calloc(n, sizeof *b->plant_agent);
  b->effect_agent = calloc(n, sizeof *b->effect_agent);
  b->sample_agent = calloc(n, sizeof *b->sample_agent);
  if (!b->roster_agent || !b->plant_agent || !b->effect_agent || !b->sample_agent) {
    snprintf(why, why_len, "out of memory");
    return WBUILD_ENOMEM;
  }
  int r = build_params(b, s, why, why_len);
  if (r < 0) return r;
  r = phys_create(&b->phys, 1.0 / s->physics_hz, 10);
  if (r >= 0) r = phys_set_orbit(b->phys, &b->plant.orbit);
  if (r >= 0) r = phys_set_contacts(b->phys, 1);
  if (r < 0) {
    snprintf(why, why_len, "physics: %s", phys_strerror(r));
    return WBUILD_EPHYS;
  }
  const double ehs_kg = ehs_mass(&b->geom);
  for (size_t i = 0; i < s->n_agents; i++) {
    const scn_agent *a = &s->agents[i];
    phys_body_spec spec;
    plant_agent_params *pa = &b->plant_agent[i];
    wbuild_body_spec(s, &b->geom, &b->plant.orbit, i, &spec, pa->thrust_arm_B);
    r = phys_add_body(b->phys, &spec);
    if (r < 0) {
      snprintf(why, why_len, "agent %d: %s", a->id, phys_strerror(r));
      return WBUILD_EPHYS;
    }
    pa->n_ehs = a->ehs_ports;
    pa->ap.mass_kg = spec.mass_kg + a->ehs_ports * ehs_kg;
    pa->ap.thrust_max_N = s->vehicle.thrust_max_N;
    pa->ap.torque_max_Nm = s->vehicle.torque_max_Nm;
    pa->ap.wheel_capacity_Nms = s->vehicle.wheel_capacity_Nms;
    pa->ap.isp_s = s->vehicle.isp_s;
    b->roster_agent[i].id = a->id;
    b->roster_agent[i].n_tasks = scn_count_tasks(s, a->id);
    b->roster_agent[i].ap = pa->ap;
    b->effect_agent[i].id = a->id;
    b->effect_agent[i].n_ehs = a->ehs_ports;
    b->sample_agent[i].id = a->id;
    b->sample_agent[i].n_ehs = a->ehs_ports;
    b->n = i + 1;
  }
  return 0;
}

void wbuild_fini(wbuild *b) {
  if (b == NULL) return;
  if (b->phys) phys_destroy(b->phys);
  free(b->roster_agent);
  free(b->plant_agent);
  free(b->effect_agent);
  free(b->sample_agent);
  memset(b, 0, sizeof *b);
}
