/* The world built from a scenario (world/build.h): each body's mass
 * properties are veh_mass_properties' (the bus alone in the base, bus and
 * folded EHS in total), it starts at the scenario's pose and velocity with
 * its ports folded on the faces the vehicle puts them, the magnets are its
 * ports with their polarities, and the modules' parameters are the
 * scenario's. */
#include <math.h>
#include <string.h>

#include "att.h"
#include "build.h"
#include "sd_test.h"

static const char yaml[] =
    "name: build\n"
    "seed: 5\n"
    "duration_s: 20\n"
    "physics_hz: 200\n"
    "control_hz: 20\n"
    "orbit: {model: cw, altitude_km: 500}\n"
    "navigation: truth\n"
    "vehicle: {bus_mass_kg: 25, ehs_mass_kg: 2.0}\n"
    "timeouts: {tick_s: 4}\n"
    "sensors: {gnss: {sigma_r_m: 2.0}}\n"
    "agents:\n"
    "  - {id: 3, pose: [1, 2, 3, 0.1, -0.2, 0.3], velocity: [0.01, -0.02, 0.03], "
    "angular_velocity: [0.001, 0.002, -0.003], ehs_ports: 0}\n"
    "  - {id: 5, pose: [-4, 0, 1, 0, 0, 1.5], ehs_ports: 1}\n"
    "  - {id: 9, pose: [0, 6, 0, 0, 0.5, 0], ehs_ports: 4}\n"
    "tasks:\n"
    "  - {t: 0, agent: 5, goto: {pose: [-4, 1, 1, 0, 0, 1.5], duration_s: 10}}\n"
    "  - {t: 12, agent: 5, goto: {pose: [-4, 0, 1, 0, 0, 1.5], duration_s: 5}}\n"
    "  - {t: 0, agent: 9, goto: {pose: [0, 6, 1, 0, 0.5, 0], duration_s: 10}}\n";

static void built(scn_scenario *s, wbuild *b, const char *text) {
  char err[SCN_ERR_LEN], why[256];
  memset(b, 0, sizeof *b);
  const int r = scn_parse(s, text, strlen(text), "build.yaml", err);
  if (r != SCN_OK) fprintf(stderr, "%s\n", err);
  SD_CHECK(r == SCN_OK);
  SD_CHECK(wbuild_init(b, s, why, sizeof why) == 0);
  SD_CHECK(b->n == s->n_agents && phys_body_count(b->phys) == s->n_agents);
}

/* The base carries the bus alone, exactly; the whole multibody (its
 * momentum over its velocity, moving without rotation) bus and folded EHS;
 * the thrust acts through the folded vehicle's COM. */
static void masses_are_the_vehicles(void) {
  scn_scenario s;
  wbuild b;
  static const char still[] =
      "name: still\nseed: 1\nduration_s: 1\nnavigation: truth\n"
      "agents:\n"
      "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], velocity: [0.1, 0, 0], ehs_ports: 0}\n"
      "  - {id: 2, pose: [5, 0, 0, 0.3, 0.2, 0.1], velocity: [0.1, 0, 0], ehs_ports: 2}\n"
      "  - {id: 3, pose: [0, 5, 0, 0, 0, 0], velocity: [0.1, 0, 0], ehs_ports: 4}\n";
  built(&s, &b, still);
  for (size_t i = 0; i < b.n; i++) {
    const int n_ehs = s.agents[i].ehs_ports;
    double m_bus, c_bus[3], I_bus[3][3], m_all, c_all[3], I_all[3][3], m, I[3][3];
    veh_mass_properties(&s.vehicle, 0, &m_bus, c_bus, I_bus);
    veh_mass_properties(&s.vehicle, n_ehs, &m_all, c_all, I_all);
    SD_CHECK(phys_get_mass(b.phys, i, &m, I) == 0);
    SD_CHECK(m == m_bus);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) SD_CHECK(I[r][c] == I_bus[r][c]);
    double p[3], L[3];
    SD_CHECK(phys_get_momentum(b.phys, i, p, L) == 0);
    SD_CHECK_NEAR(p[0] / 0.1, m_all, 1e-12 * m_all);
    SD_CHECK_NEAR(b.plant_agent[i].ap.mass_kg, m_all, 1e-12 * m_all);
    for (int k = 0; k < 3; k++) SD_CHECK(b.plant_agent[i].thrust_arm_B[k] == c_all[k] - c_bus[k]);
    printf("agent %d: bus %.4f kg, with %d EHS %.4f kg (momentum %.12g kg), arm x %.4f m\n",
           s.agents[i].id, m_bus, n_ehs, m_all, p[0] / 0.1, b.plant_agent[i].thrust_arm_B[0]);
  }
  SD_CHECK(b.plant_agent[0].thrust_arm_B[0] == 0.0);
  SD_CHECK(fabs(b.plant_agent[1].thrust_arm_B[0]) > 1e-3); /* two ports on +x: COM moved */
  wbuild_fini(&b);
  scn_free(&s);
}

/* Each body where the scenario puts it (LVLH is the simulation frame at
 * t = 0), its EHS folded, J2 = J3 = 0, on the faces: ports 0, 1 on +x,
 * 2, 3 on -x, 0 and 2 toward +y; no more ports than the scenario says. */
static void poses_and_ports_as_the_scenario(void) {
  scn_scenario s;
  wbuild b;
  built(&s, &b, yaml);
  for (size_t i = 0; i < b.n; i++) {
    const scn_agent *a = &s.agents[i];
    phys_body_state st;
    SD_CHECK(phys_get_state(b.phys, i, &st) == 0);
    /* the body handed to the physics: LVLH pose, inertial velocity (+ w x r) */
    phys_body_spec spec;
    double q[4], v[3], arm[3];
    wbuild_body_spec(&s, &b.geom, &b.plant.orbit, i, &spec, arm);
    att_quat_from_euler(&a->pose[3], q);
    orbit_v_I_from_L(&b.plant.orbit, 0.0, a->pose, a->velocity, v);
    SD_CHECK(spec.n_ehs == a->ehs_ports && memcmp(spec.q, q, sizeof q) == 0);
    for (int k = 0; k < 3; k++)
      SD_CHECK(spec.r[k] == a->pose[k] && spec.v[k] == v[k] && spec.w_B[k] == a->angular_velocity[k] &&
               spec.half_extents_B[k] == 0.5 * s.vehicle.bus_size_m[k]);
    /* and where the physics has it (its velocity as the multibody's twist) */
    for (int k = 0; k < 3; k++) {
      SD_CHECK_NEAR(st.r[k], a->pose[k], 1e-12);
      SD_CHECK_NEAR(st.v[k], v[k], 1e-7);
      SD_CHECK_NEAR(st.w_B[k], a->angular_velocity[k], 1e-12);
    }
    for (int k = 0; k < 4; k++) SD_CHECK_NEAR(st.q[k], q[k], 1e-12);
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) {
      phys_ehs_state es;
      const int r = phys_get_ehs_pose(b.phys, i, k, &es);
      SD_CHECK((r == 0) == (k < a->ehs_ports));
      if (r != 0) continue;
      SD_CHECK_NEAR(es.x, ehs_x_folded(&b.geom), 1e-12);
      SD_CHECK_NEAR(es.q2, 0.0, 1e-12);
      SD_CHECK_NEAR(es.q3, 0.0, 1e-12);
      /* the tip in body axes */
      double d_W[3], d_B[3];
      const double qc[4] = {st.q[0], -st.q[1], -st.q[2], -st.q[3]};
      for (int j = 0; j < 3; j++) d_W[j] = es.tip_W[j] - st.r[j];
      att_rotate(qc, d_W, d_B);
      SD_CHECK(k < 2 ? d_B[0] > 0.5 * s.vehicle.bus_size_m[0] : d_B[0] < -0.5 * s.vehicle.bus_size_m[0]);
      SD_CHECK(k % 2 == 0 ? d_B[1] > 0.0 : d_B[1] < 0.0);
    }
  }
  wbuild_fini(&b);
  scn_free(&s);
}

/* One magnet per port of every cubesat, in agent then port order, each
 * with its port's polarity (permanent magnets alone at the start). */
static void magnets_as_the_ports(void) {
  scn_scenario s;
  wbuild b;
  built(&s, &b, yaml);
  eff e;
  SD_CHECK(eff_init(&e, &b.effect) == 0);
  SD_CHECK(e.n == 3 && e.n_tips == 5);
  const int owner[5] = {5, 9, 9, 9, 9}, port[5] = {0, 0, 1, 2, 3};
  for (int k = 0; k < e.n_tips; k++) {
    SD_CHECK(e.tips[k].owner == owner[k] && e.tip_port[k] == port[k]);
    SD_CHECK(e.agent[e.tip_agent[k]].id == owner[k]);
    dock_tip d;
    eff_tip_now(&e, &b.effect, b.phys, k, &d, 0);
    phys_ehs_state es;
    SD_CHECK(phys_get_ehs_pose(b.phys, e.tip_agent[k], port[k], &es) == 0);
    SD_CHECK(memcmp(d.p_W, es.tip_W, sizeof d.p_W) == 0);
    SD_CHECK(d.m_Am2 == (port[k] < 2 ? 1.0 : -1.0) * b.effect.cp.m_perm_Am2);
  }
  for (size_t i = 0; i < e.n; i++) {
    SD_CHECK(e.agent[i].n_ehs == s.agents[i].ehs_ports && e.agent[i].latched == 0);
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++)
      SD_CHECK(e.agent[i].port[k].latch_id == -1 && e.agent[i].port[k].coil.i_A == 0.0);
  }
  eff_fini(&e);
  wbuild_fini(&b);
  scn_free(&s);
}

/* The modules' parameters: rates, timeouts, tasks, the success rule, the
 * link, the sensor keys, the actuators' limits. */
static void parameters_from_the_scenario(void) {
  scn_scenario s;
  wbuild b;
  built(&s, &b, yaml);
  SD_CHECK(b.plant.steps_per_tick == 10 && b.plant.physics_hz == 200.0);
  SD_CHECK(b.effect.physics_hz == 200.0 && b.sample.control_hz == 20.0);
  SD_CHECK(b.roster.n == 3 && b.roster.tick_timeout_s == 4.0);
  SD_CHECK(b.roster.agent[0].n_tasks == 0 && b.roster.agent[1].n_tasks == 2 &&
           b.roster.agent[2].n_tasks == 1);
  SD_CHECK(b.roster.success_all_tasks == 1 && b.roster.link_on == 0 && b.roster.realtime == 0);
  SD_CHECK(b.roster.coil_i_max_A == b.effect.cp.i_max_A);
  SD_CHECK(b.roster.ehs_ap.f_y_max_N == s.vehicle.j1_force_limit_N);
  SD_CHECK(b.sample.sp.gnss.sigma_r_m == 2.0 && b.sample.seed == 5 && b.sample.nav_truth == 1);
  SD_CHECK(b.plant.orbit.model == ORBIT_CW && b.sample.orbit.n_radps == b.plant.orbit.n_radps);
  for (size_t i = 0; i < b.n; i++) {
    SD_CHECK(b.roster.agent[i].id == s.agents[i].id && b.effect.agent[i].id == s.agents[i].id &&
             b.sample.agent[i].id == s.agents[i].id);
    SD_CHECK(b.plant.agent[i].ap.thrust_max_N == s.vehicle.thrust_max_N);
    SD_CHECK(b.roster.agent[i].ap.mass_kg == b.plant.agent[i].ap.mass_kg);
  }
  s.navigation = SCN_NAV_ESTIMATED;
  SD_CHECK(scn_link_on(&s) == 1);
  s.navigation = SCN_NAV_TRUTH;
  SD_CHECK(scn_link_on(&s) == 0);
  s.tasks[1].kind = SCN_TASK_SLOT; /* a formation role reads the partners */
  SD_CHECK(scn_link_on(&s) == 1);
  wbuild_fini(&b);
  scn_free(&s);
  /* success: {} -- no success rule */
  char text[sizeof yaml + 32];
  snprintf(text, sizeof text, "%ssuccess: {}\n", yaml);
  built(&s, &b, text);
  SD_CHECK(b.roster.success_all_tasks == 0);
  wbuild_fini(&b);
  scn_free(&s);
}

SD_TEST_MAIN(SD_CASE(masses_are_the_vehicles), SD_CASE(poses_and_ports_as_the_scenario),
             SD_CASE(magnets_as_the_ports), SD_CASE(parameters_from_the_scenario))
