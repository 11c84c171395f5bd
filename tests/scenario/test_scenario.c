/* test_scenario.c — the scenario parser (docs/scenario.md) and the
 * cubesat mass properties (vehicle.h).
 *
 * Error cases check the exact one-line message "FILE:LINE: KEY: expected".
 * Mass properties are checked against the uniform-cuboid and parallel-axis
 * formulas written out here, independently of vehicle.c.
 */
#include "formation.h"
#include "magnet.h"
#include "scenario.h"
#include "sd_test.h"
#include "sensors.h" /* SENS_GNSS ... */

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define ORIGIN "scen.yaml"
#define PI 3.14159265358979323846 /* M_PI is not C11 */

static scn_err parse_str(scn_scenario *s, const char *yaml, char err[SCN_ERR_LEN]) {
  return scn_parse(s, yaml, strlen(yaml), ORIGIN, err);
}

/* ---- a full scenario -------------------------------------------------- */

static const char full_yaml[] =
    "# every key given\n"
    "name: full-test_1.0\n"
    "seed: 18446744073709551615\n"
    "duration_s: 123.5\n"
    "physics_hz: 400\n"
    "control_hz: 20\n"
    "command_latency_ticks: 0\n"
    "orbit: {model: cw, altitude_km: 450}\n"
    "navigation: truth\n"
    "vehicle:\n"
    "  bus_mass_kg: 30\n"
    "  ehs_mass_kg: 2.5\n"
    "  thrust_max_N: 0.2\n"
    "  torque_max_Nm: 0.3\n"
    "  wheel_capacity_Nms: 0.75\n"
    "  isp_s: 70\n"
    "  j1_force_limit_N: 40\n"
    "  joint_torque_limit_Nm: 0.25\n"
    "timeouts: {startup_s: 30, tick_s: 5.5, liveliness_s: 0.5}\n"
    "agents:\n"
    "  - id: 7\n"
    "    pose: [1, 2, 3, 0.1, -0.2, 0.3]\n"
    "    velocity: [0.01, -0.02, 3e-3]\n"
    "    angular_velocity: [0, 0, 1.5E-2]\n"
    "    ehs_ports: 2\n"
    "    free_drift: true\n"
    "  - {id: 2, pose: [-5, 0, 0, 0, 0, 3.14159]}\n"
    "  - {id: 40, pose: [0, 10, 0, 0, 0, 0], ehs_ports: 0}\n"
    "tasks:\n"
    "  - {t: 5, agent: 2, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 50}}\n"
    "  - t: 0\n"
    "    agent: 7\n"
    "    goto:\n"
    "      pose: [25, 25, -10, 0.39269908169872414, -0.78539816339744828, 0.39269908169872414]\n"
    "      duration_s: 500\n"
    "      profile: triangular\n"
    "      tolerance_m: 0.1\n"
    "      tolerance_rad: 0.02\n"
    "  - {t: 5, agent: 2, goto: {pose: [1, 1, 1, 0, 0, 0], duration_s: 10, profile: trapezoidal}}\n"
    "formation: none\n"
    "faults: []\n"
    "success: {all_tasks_done: false}\n";

static void full_scenario(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = parse_str(&s, full_yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(strcmp(s.name, "full-test_1.0") == 0);
  SD_CHECK(s.seed == UINT64_MAX);
  SD_CHECK(s.duration_s == 123.5);
  SD_CHECK(s.physics_hz == 400);
  SD_CHECK(s.control_hz == 20);
  SD_CHECK(s.command_latency_ticks == 0);
  SD_CHECK(s.orbit == SCN_ORBIT_CW);
  SD_CHECK(s.altitude_km == 450.0);
  SD_CHECK(s.navigation == SCN_NAV_TRUTH);
  SD_CHECK(s.vehicle.bus_mass_kg == 30.0);
  SD_CHECK(s.vehicle.ehs_mass_kg == 2.5);
  SD_CHECK(s.vehicle.thrust_max_N == 0.2);
  SD_CHECK(s.vehicle.torque_max_Nm == 0.3);
  SD_CHECK(s.vehicle.wheel_capacity_Nms == 0.75);
  SD_CHECK(s.vehicle.isp_s == 70.0);
  SD_CHECK(s.vehicle.j1_force_limit_N == 40.0);
  SD_CHECK(s.vehicle.joint_torque_limit_Nm == 0.25);
  SD_CHECK(s.vehicle.bus_size_m[2] == 0.454); /* not a scenario key: default */
  SD_CHECK(s.vehicle.ehs_box_m[1] == 0.12251);
  SD_CHECK(s.timeouts.startup_s == 30.0);
  SD_CHECK(s.timeouts.tick_s == 5.5);
  SD_CHECK(s.timeouts.liveliness_s == 0.5);

  /* Agents sorted by id. */
  SD_CHECK(s.n_agents == 3);
  if (s.n_agents == 3) {
    SD_CHECK(s.agents[0].id == 2 && s.agents[1].id == 7 && s.agents[2].id == 40);
    const scn_agent *a = &s.agents[1];
    const double pose[6] = {1, 2, 3, 0.1, -0.2, 0.3};
    for (int i = 0; i < 6; i++) SD_CHECK(a->pose[i] == pose[i]);
    SD_CHECK(a->velocity[0] == 0.01 && a->velocity[1] == -0.02 && a->velocity[2] == 3e-3);
    SD_CHECK(a->angular_velocity[0] == 0.0 && a->angular_velocity[2] == 1.5e-2);
    SD_CHECK(a->ehs_ports == 2);
    SD_CHECK(a->free_drift);
    SD_CHECK(s.agents[0].pose[0] == -5.0 && s.agents[0].pose[5] == 3.14159);
    SD_CHECK(s.agents[0].ehs_ports == 4 && !s.agents[0].free_drift);
    SD_CHECK(s.agents[2].ehs_ports == 0);
  }

  /* Tasks in file order. */
  SD_CHECK(s.n_tasks == 3);
  if (s.n_tasks == 3) {
    SD_CHECK(s.tasks[0].agent == 2 && s.tasks[0].t_s == 5.0);
    SD_CHECK(s.tasks[0].kind == SCN_TASK_GOTO);
    SD_CHECK(s.tasks[0].go.duration_s == 50.0);
    SD_CHECK(s.tasks[0].go.profile == SCN_PROFILE_TRAPEZOIDAL);
    SD_CHECK(s.tasks[0].go.tolerance_m == 0.05 && s.tasks[0].go.tolerance_rad == 0.01);
    const scn_goto *g = &s.tasks[1].go;
    SD_CHECK(s.tasks[1].agent == 7 && s.tasks[1].t_s == 0.0);
    SD_CHECK(g->pose[0] == 25.0 && g->pose[1] == 25.0 && g->pose[2] == -10.0);
    SD_CHECK(g->pose[3] == PI / 8 && g->pose[4] == -PI / 4 && g->pose[5] == PI / 8);
    SD_CHECK(g->duration_s == 500.0);
    SD_CHECK(g->profile == SCN_PROFILE_TRIANGULAR);
    SD_CHECK(g->tolerance_m == 0.1 && g->tolerance_rad == 0.02);
    SD_CHECK(s.tasks[2].agent == 2 && s.tasks[2].go.pose[0] == 1.0);
  }
  SD_CHECK(!s.success_all_tasks_done);

  /* Lookups. */
  SD_CHECK(scn_find_agent(&s, 7) == &s.agents[1]);
  SD_CHECK(scn_find_agent(&s, 3) == NULL);
  SD_CHECK(scn_agent_index(&s, 40) == 2);
  SD_CHECK(scn_agent_index(&s, 41) == s.n_agents);
  SD_CHECK(scn_count_tasks(&s, 2) == 2);
  SD_CHECK(scn_count_tasks(&s, 7) == 1);
  SD_CHECK(scn_count_tasks(&s, 40) == 0);
  scn_free(&s);
  SD_CHECK(s.agents == NULL && s.n_agents == 0 && s.tasks == NULL && s.n_tasks == 0);
  scn_free(&s); /* twice is harmless */
}

/* ---- defaults ---------------------------------------------------------- */

static void defaults(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  const char *yaml =
      "name: d\n"
      "seed: 0\n"
      "duration_s: 1\n"
      "agents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]\n";
  scn_err r = parse_str(&s, yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(strcmp(s.name, "d") == 0);
  SD_CHECK(s.seed == 0);
  SD_CHECK(s.duration_s == 1.0);
  SD_CHECK(s.physics_hz == 200);
  SD_CHECK(s.control_hz == 10);
  SD_CHECK(s.command_latency_ticks == 1);
  SD_CHECK(s.orbit == SCN_ORBIT_NONE);
  SD_CHECK(s.altitude_km == 500.0);
  SD_CHECK(s.navigation == SCN_NAV_ESTIMATED);
  SD_CHECK(s.vehicle.bus_mass_kg == 27.7);
  SD_CHECK(s.vehicle.ehs_mass_kg == 2.41);
  SD_CHECK(s.vehicle.thrust_max_N == 0.1);
  SD_CHECK(s.vehicle.torque_max_Nm == 0.2);
  SD_CHECK(s.vehicle.wheel_capacity_Nms == 0.5);
  SD_CHECK(s.vehicle.isp_s == 65.0);
  SD_CHECK(s.vehicle.j1_force_limit_N == 20.0);
  SD_CHECK(s.vehicle.joint_torque_limit_Nm == 0.2);
  SD_CHECK(s.vehicle.bus_size_m[0] == 0.2463 && s.vehicle.bus_size_m[1] == 0.2463 &&
           s.vehicle.bus_size_m[2] == 0.454);
  SD_CHECK(s.vehicle.ehs_box_m[0] == 0.200 && s.vehicle.ehs_box_m[1] == 0.12251 &&
           s.vehicle.ehs_box_m[2] == 0.44454);
  SD_CHECK(s.timeouts.startup_s == 60.0);
  SD_CHECK(s.timeouts.tick_s == 10.0);
  SD_CHECK(s.timeouts.liveliness_s == 1.0);
  SD_CHECK(s.n_agents == 1);
  if (s.n_agents == 1) {
    const scn_agent *a = &s.agents[0];
    SD_CHECK(a->id == 3);
    for (int i = 0; i < 3; i++) SD_CHECK(a->velocity[i] == 0.0 && a->angular_velocity[i] == 0.0);
    SD_CHECK(a->ehs_ports == 4);
    SD_CHECK(!a->free_drift);
    SD_CHECK(!a->bus_passive);
  }
  SD_CHECK(s.n_tasks == 0 && s.tasks == NULL);
  SD_CHECK(s.success_all_tasks_done);
  scn_free(&s);

  /* success: {} means no criteria; orbit cw without altitude takes 500 km;
   * a goto's optional keys take their defaults. */
  yaml = "name: d\nseed: 0\nduration_s: 1\norbit: {model: cw}\nsuccess: {}\n"
         "agents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]\n"
         "tasks: [{agent: 3, goto: {pose: [1, 0, 0, 0, 0, 0], duration_s: 2}}]\n";
  r = parse_str(&s, yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r == SCN_OK) {
    SD_CHECK(!s.success_all_tasks_done);
    SD_CHECK(s.orbit == SCN_ORBIT_CW && s.altitude_km == 500.0);
    SD_CHECK(s.n_tasks == 1 && s.tasks[0].t_s == 0.0);
    SD_CHECK(s.tasks[0].go.profile == SCN_PROFILE_TRAPEZOIDAL);
    SD_CHECK(s.tasks[0].go.tolerance_m == 0.05 && s.tasks[0].go.tolerance_rad == 0.01);
  }
  scn_free(&s);

  /* scn_defaults itself. */
  scn_defaults(&s);
  SD_CHECK(s.n_agents == 0 && s.agents == NULL && s.physics_hz == 200 && s.success_all_tasks_done);
  veh_params v;
  scn_vehicle_defaults(&v);
  SD_CHECK(v.bus_mass_kg == 27.7 && v.isp_s == 65.0 && v.ehs_box_m[0] == 0.2);
}

/* ---- EHS tasks and bus_passive ---------------------------------------- */

static const char ehs_yaml[] =
    "name: ehs\n"
    "seed: 2\n"
    "duration_s: 400\n"
    "navigation: truth\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [3, 0, 0, 0, 0, 0], ehs_ports: 4, bus_passive: true}\n"
    "tasks:\n"
    "  # a deployment within the EHS limits\n"
    "  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 135, extend_m: 4.5, duration_s: 120}}\n"
    "  - t: 10\n"
    "    agent: 2\n"
    "    ehs:\n"
    "      port: 3\n"
    "      j2_deg: -45.5\n"
    "      j3_deg: 90\n"
    "      extend_m: 2.25\n"
    "      duration_s: 30\n"
    "      controller: mpc\n"
    "      tolerance_m: 0.01\n"
    "      tolerance_deg: 0.25\n"
    "  - {t: 50, agent: 2, ehs: {port: 1, j3_deg: -180, duration_s: 5, controller: pid}}\n"
    "  - {t: 60, agent: 2, goto: {pose: [3, 1, 0, 0, 0, 0], duration_s: 20}}\n"
    "  - {t: 90, agent: 1, ehs: {port: 0, extend_m: 0.19, j2_deg: 170, duration_s: 100, "
    "controller: gain-scheduled}}\n"
    "  - {t: 200, agent: 1, ehs: {port: 0, extend_m: 5.026, duration_s: 1}}\n";

static void ehs_tasks(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = parse_str(&s, ehs_yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(s.n_agents == 2 && s.n_tasks == 6);
  if (s.n_agents != 2 || s.n_tasks != 6) {
    scn_free(&s);
    return;
  }
  SD_CHECK(!s.agents[0].bus_passive && s.agents[1].bus_passive);
  SD_CHECK(!s.agents[1].free_drift);

  /* Defaults: controller gain-scheduled, 2 cm, 0.5 deg; j3 left out. */
  const scn_ehs *e = &s.tasks[0].ehs;
  SD_CHECK(s.tasks[0].kind == SCN_TASK_EHS && s.tasks[0].agent == 1 && s.tasks[0].t_s == 0.0);
  SD_CHECK(e->port == 0);
  SD_CHECK(e->has_j2 && e->j2_deg == 135.0);
  SD_CHECK(!e->has_j3 && e->j3_deg == 0.0);
  SD_CHECK(e->has_extend && e->extend_m == 4.5);
  SD_CHECK(e->duration_s == 120.0);
  SD_CHECK(e->controller == SCN_EHS_GAIN_SCHEDULED);
  SD_CHECK(e->tolerance_m == 0.02 && e->tolerance_deg == 0.5);

  /* Every key given. */
  e = &s.tasks[1].ehs;
  SD_CHECK(s.tasks[1].kind == SCN_TASK_EHS && s.tasks[1].agent == 2 && s.tasks[1].t_s == 10.0);
  SD_CHECK(e->port == 3);
  SD_CHECK(e->has_j2 && e->j2_deg == -45.5);
  SD_CHECK(e->has_j3 && e->j3_deg == 90.0);
  SD_CHECK(e->has_extend && e->extend_m == 2.25);
  SD_CHECK(e->duration_s == 30.0);
  SD_CHECK(e->controller == SCN_EHS_MPC);
  SD_CHECK(e->tolerance_m == 0.01 && e->tolerance_deg == 0.25);

  /* One joint only; the J3 range end. */
  e = &s.tasks[2].ehs;
  SD_CHECK(s.tasks[2].kind == SCN_TASK_EHS && e->port == 1);
  SD_CHECK(!e->has_j2 && !e->has_extend && e->has_j3 && e->j3_deg == -180.0);
  SD_CHECK(e->controller == SCN_EHS_PID);

  /* A goto between EHS tasks of the same agent. */
  SD_CHECK(s.tasks[3].kind == SCN_TASK_GOTO && s.tasks[3].go.pose[1] == 1.0);
  SD_CHECK(s.tasks[3].go.duration_s == 20.0);

  /* Stroke and J2 range ends are accepted. */
  e = &s.tasks[4].ehs;
  SD_CHECK(e->has_extend && e->extend_m == 0.19 && e->has_j2 && e->j2_deg == 170.0 && !e->has_j3);
  SD_CHECK(e->controller == SCN_EHS_GAIN_SCHEDULED);
  SD_CHECK(s.tasks[5].ehs.has_extend && s.tasks[5].ehs.extend_m == 5.026);
  SD_CHECK(scn_count_tasks(&s, 1) == 3 && scn_count_tasks(&s, 2) == 3);
  scn_free(&s);

  /* The emitted text writes only the joints given, and bus_passive on every agent. */
  r = parse_str(&s, ehs_yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) return;
  char *text = scn_emit(&s);
  SD_CHECK(text != NULL);
  if (text != NULL) {
    static const char want[] =
        "tasks:\n"
        "  - t: 0\n"
        "    agent: 1\n"
        "    ehs:\n"
        "      port: 0\n"
        "      j2_deg: 135\n"
        "      extend_m: 4.5\n"
        "      duration_s: 120\n"
        "      controller: gain-scheduled\n"
        "      tolerance_m: 0.02\n"
        "      tolerance_deg: 0.5\n"
        "  - t: 10\n";
    SD_CHECK(strstr(text, want) != NULL);
    SD_CHECK(strstr(text, "      j3_deg: -180\n      duration_s: 5\n      controller: pid\n") != NULL);
    size_t n_bp = 0;
    for (const char *q = text; (q = strstr(q, "    bus_passive: ")) != NULL; q++) n_bp++;
    SD_CHECK(n_bp == 2);
    SD_CHECK(strstr(text, "    free_drift: false\n    bus_passive: true\n") != NULL);
    if (strstr(text, want) == NULL) fprintf(stderr, "--- emitted:\n%s", text);
    free(text);
  }
  scn_free(&s);
}

/* ---- magnet, capture, release ----------------------------------------- */

static const char dock_yaml[] =
    "name: dock\n"
    "seed: 4\n"
    "duration_s: 300\n"
    "navigation: truth\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "  - {id: 2, pose: [3, 0, 0, 0, 0, 3.14159], ehs_ports: 3}\n"
    "  - {id: 5, pose: [0, 3, 0, 0, 0, 0], ehs_ports: 2}\n"
    "tasks:\n"
    "  - {t: 0, agent: 1, magnet: {port: 0, current_A: -1.6}}\n"
    "  - t: 5\n"
    "    agent: 1\n"
    "    capture:\n"
    "      port: 0\n"
    "      partner: 2\n"
    "      partner_port: 2\n"
    "      current_A: 1.6\n"
    "      timeout_s: 120.5\n"
    "  - {t: 5, agent: 2, capture: {port: 2, partner: 1}}\n"
    "  - {t: 200, agent: 1, release: {port: 0}}\n"
    "  - {t: 200, agent: 2, release: {port: 2, timeout_s: 1e-3}}\n"
    "  - {t: 210, agent: 5, magnet: {port: 1, current_A: 0.30000000000000004}}\n"
    "  # just above the cancel current -1.27388...: allowed\n"
    "  - {t: 210, agent: 5, capture: {port: 1, partner: 2, current_A: -1.2738}}\n";

static void dock_tasks(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = parse_str(&s, dock_yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(s.n_tasks == 7);
  if (s.n_tasks != 7) {
    scn_free(&s);
    return;
  }
  const scn_task *t = s.tasks;
  SD_CHECK(t[0].kind == SCN_TASK_MAGNET && t[0].agent == 1 && t[0].mag.port == 0 && t[0].mag.current_A == -1.6);
  SD_CHECK(t[1].kind == SCN_TASK_CAPTURE && t[1].t_s == 5.0 && t[1].cap.port == 0 && t[1].cap.partner == 2);
  SD_CHECK(t[1].cap.partner_port == 2 && t[1].cap.current_A == 1.6 && t[1].cap.timeout_s == 120.5);
  /* defaults: any port of the partner, the permanent magnet only, 60 s */
  SD_CHECK(t[2].kind == SCN_TASK_CAPTURE && t[2].cap.port == 2 && t[2].cap.partner == 1);
  SD_CHECK(t[2].cap.partner_port == -1 && t[2].cap.current_A == 0.0 && t[2].cap.timeout_s == 60.0);
  SD_CHECK(t[3].kind == SCN_TASK_RELEASE && t[3].rel.port == 0 && t[3].rel.timeout_s == 30.0);
  SD_CHECK(t[4].kind == SCN_TASK_RELEASE && t[4].rel.port == 2 && t[4].rel.timeout_s == 1e-3);
  SD_CHECK(t[5].kind == SCN_TASK_MAGNET && t[5].mag.current_A == 0.30000000000000004);
  SD_CHECK(t[6].kind == SCN_TASK_CAPTURE && t[6].cap.current_A == -1.2738 && t[6].cap.partner_port == -1);
  SD_CHECK(scn_count_tasks(&s, 1) == 3 && scn_count_tasks(&s, 2) == 2 && scn_count_tasks(&s, 5) == 2);
  char *text = scn_emit(&s);
  SD_CHECK(text != NULL);
  if (text != NULL) {
    static const char want[] =
        "tasks:\n"
        "  - t: 0\n"
        "    agent: 1\n"
        "    magnet:\n"
        "      port: 0\n"
        "      current_A: -1.6\n"
        "  - t: 5\n"
        "    agent: 1\n"
        "    capture:\n"
        "      port: 0\n"
        "      partner: 2\n"
        "      partner_port: 2\n"
        "      current_A: 1.6\n"
        "      timeout_s: 120.5\n"
        "  - t: 5\n"
        "    agent: 2\n"
        "    capture:\n"
        "      port: 2\n"
        "      partner: 1\n"
        "      current_A: 0\n"
        "      timeout_s: 60\n"
        "  - t: 200\n"
        "    agent: 1\n"
        "    release:\n"
        "      port: 0\n"
        "      timeout_s: 30\n"
        "  - t: 200\n"
        "    agent: 2\n"
        "    release:\n"
        "      port: 2\n"
        "      timeout_s: 0.001\n";
    SD_CHECK(strstr(text, want) != NULL);
    if (strstr(text, want) == NULL) fprintf(stderr, "--- emitted:\n%s", text);
    SD_CHECK(strstr(text, "      current_A: 0.30000000000000004\n") != NULL);
    free(text);
  }
  scn_free(&s);
}

/* The coil the scenario's current limits come from (magnet.h, the one
 * definition; the limits themselves are checked by the error cases): the
 * cancel current is -m_perm / k_coil; opposite polarities attract. */
static int pol_of(int port) {
  int pol = 0;
  SD_CHECK(mag_port_polarity(port, &pol) == MAG_OK);
  return pol;
}

static void coil_constants(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  SD_CHECK_NEAR(mag_coil_cancel_current_A(&cp), -1.2738853503184713, 1e-15);
  int pol = 0;
  SD_CHECK(mag_port_polarity(-1, &pol) == MAG_EPORT);
  SD_CHECK(mag_port_polarity(4, &pol) == MAG_EPORT);
  mag_params mp;
  mag_default_params(&mp);
  for (int a = 0; a < 4; a++)
    for (int b = 0; b < 4; b++) {
      const mag_tip ta = {.owner = 1, .p_W = {0, 0, 0}, .u_W = {1, 0, 0},
                          .m_Am2 = mag_coil_moment(&cp, pol_of(a), 0.0)};
      const mag_tip tb = {.owner = 2, .p_W = {0.1, 0, 0}, .u_W = {-1, 0, 0},
                          .m_Am2 = mag_coil_moment(&cp, pol_of(b), 0.0)};
      double F[3], t1[3], t2[3];
      SD_CHECK(mag_pair_wrench(&mp, &ta, &tb, F, t1, t2) == 0);
      SD_CHECK((F[0] < 0.0) == (pol_of(a) != pol_of(b))); /* b pulled toward a */
    }
}

/* ---- faults ------------------------------------------------------------ */

/* Every kind, each with its defaults (agent 2 has one port). */
static const char faults_yaml[] =
    "name: f\nseed: 1\nduration_s: 100\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n"
    "  - {id: 2, pose: [5, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
    "faults:\n"
    "  - {t: 10, kind: kill, agent: 1}\n"                                                     /* 8 */
    "  - {t: 20, kind: kill, agent: 2, restart_after_s: 30, name: \"kill 2, restart: 30 s\"}\n"
    "  - {t: 60, kind: hang, agent: 2, duration_s: 5}\n"
    "  - {t: 0, kind: drop, agent: 1, topic: command, rate: 0.25, duration_s: 3}\n"
    "  - {t: 1.05, kind: delay, agent: 1, topic: status, ticks: 3}\n"
    "  - {t: 2, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [1, -2, 0.5]}\n"
    "  - {t: 2, kind: sensor, agent: 1, sensor: gyro, mode: noise, value: 3, duration_s: 10}\n"
    "  - {t: 2, kind: sensor, agent: 2, sensor: latches, port: 0, mode: stuck}\n"
    "  - {t: 2, kind: sensor, agent: 1, sensor: latches, port: 3, mode: dropout}\n"
    "  - {t: 3, kind: actuator, agent: 1, actuator: thruster, axis: y, mode: dead}\n"
    "  - {t: 3, kind: actuator, agent: 1, actuator: wheel, axis: z, mode: stuck, value: -0.2}\n"
    "  - {t: 3, kind: actuator, agent: 2, actuator: ehs_j1, port: 0, mode: stuck, value: 20}\n"
    "  - {t: 4, kind: magnet, agent: 1, port: 2, mode: weak, value: 0.5}\n"
    "  - t: 4\n"                                                                               /* 21 */
    "    kind: magnet\n"
    "    agent: 1\n"
    "    port: 1\n"
    "    mode: stuck_on\n"
    "  - {t: 5, kind: release, agent: 1, port: 0}\n"                                          /* 26 */
    "  - {t: 5, kind: release, agent: 2, port: 0, inhibit_s: 0, name: 'tip 0'}\n";

static void faults_kinds(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = parse_str(&s, faults_yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(s.n_faults == 16);
  if (s.n_faults != 16) return;
  const scn_fault *f = s.faults;
  /* what no kind sets, every kind leaves neutral */
  for (size_t i = 0; i < s.n_faults; i++) {
    SD_CHECK(f[i].kind != SCN_FAULT_KILL || (f[i].duration_s == -1.0 && f[i].port == -1));
    SD_CHECK(f[i].kind == SCN_FAULT_SENSOR || f[i].sensor == -1);
    SD_CHECK(f[i].kind == SCN_FAULT_ACTUATOR || f[i].axis == -1);
    SD_CHECK(f[i].kind == SCN_FAULT_RELEASE || f[i].inhibit_s == 0.0);
    SD_CHECK(f[i].kind == SCN_FAULT_DROP || f[i].rate == 0.0);
    SD_CHECK(f[i].kind == SCN_FAULT_DELAY || f[i].ticks == 0);
  }
  SD_CHECK(f[0].kind == SCN_FAULT_KILL && f[0].t_s == 10.0 && f[0].agent == 1 && f[0].restart_after_s == -1.0 &&
           f[0].name[0] == '\0' && f[0].line == 8 && f[0].mode == SCN_FMODE_NONE && f[0].n_value == 0);
  SD_CHECK(f[1].kind == SCN_FAULT_KILL && f[1].restart_after_s == 30.0 && !strcmp(f[1].name, "kill 2, restart: 30 s"));
  SD_CHECK(f[2].kind == SCN_FAULT_HANG && f[2].duration_s == 5.0 && f[2].agent == 2);
  SD_CHECK(f[3].kind == SCN_FAULT_DROP && f[3].topic == SCN_TOPIC_COMMAND && f[3].rate == 0.25 && f[3].duration_s == 3.0);
  SD_CHECK(f[4].kind == SCN_FAULT_DELAY && f[4].topic == SCN_TOPIC_STATUS && f[4].ticks == 3 && f[4].duration_s == -1.0);
  SD_CHECK(f[5].kind == SCN_FAULT_SENSOR && f[5].sensor == SENS_GNSS && f[5].mode == SCN_FMODE_BIAS &&
           f[5].n_value == 3 && f[5].value[0] == 1.0 && f[5].value[1] == -2.0 && f[5].value[2] == 0.5 &&
           f[5].port == -1 && f[5].duration_s == -1.0);
  SD_CHECK(f[6].sensor == SENS_GYRO && f[6].mode == SCN_FMODE_NOISE && f[6].n_value == 1 && f[6].value[0] == 3.0 &&
           f[6].duration_s == 10.0);
  SD_CHECK(f[7].sensor == SENS_LATCH && f[7].agent == 2 && f[7].port == 0 && f[7].mode == SCN_FMODE_STUCK &&
           f[7].n_value == 0);
  SD_CHECK(f[8].sensor == SENS_LATCH && f[8].port == 3 && f[8].mode == SCN_FMODE_DROPOUT);
  SD_CHECK(f[9].kind == SCN_FAULT_ACTUATOR && f[9].actuator == SCN_ACT_THRUSTER && f[9].axis == 1 &&
           f[9].mode == SCN_FMODE_DEAD && f[9].port == -1 && f[9].n_value == 0);
  SD_CHECK(f[10].actuator == SCN_ACT_WHEEL && f[10].axis == 2 && f[10].mode == SCN_FMODE_STUCK &&
           f[10].n_value == 1 && f[10].value[0] == -0.2);
  SD_CHECK(f[11].actuator == SCN_ACT_EHS_J1 && f[11].axis == -1 && f[11].port == 0 && f[11].value[0] == 20.0);
  SD_CHECK(f[12].kind == SCN_FAULT_MAGNET && f[12].port == 2 && f[12].mode == SCN_FMODE_WEAK && f[12].value[0] == 0.5);
  SD_CHECK(f[13].kind == SCN_FAULT_MAGNET && f[13].port == 1 && f[13].mode == SCN_FMODE_STUCK_ON &&
           f[13].n_value == 0 && f[13].line == 21);
  SD_CHECK(f[14].kind == SCN_FAULT_RELEASE && f[14].port == 0 && f[14].inhibit_s == SCN_RELEASE_INHIBIT_S &&
           SCN_RELEASE_INHIBIT_S == 10.0 && f[14].duration_s == -1.0 && f[14].line == 26);
  SD_CHECK(f[15].kind == SCN_FAULT_RELEASE && f[15].inhibit_s == 0.0 && !strcmp(f[15].name, "tip 0"));
  /* a scenario without the key has none */
  scn_scenario d;
  SD_CHECK(parse_str(&d, "name: d\nseed: 0\nduration_s: 1\nagents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]\n", err) ==
               SCN_OK &&
           d.n_faults == 0 && d.faults == NULL);
  scn_free(&d);
  scn_free(&s);
  SD_CHECK(s.faults == NULL && s.n_faults == 0);
}

/* Accepted at the edges: a fault that starts at the tick the previous one
 * on its target ends, the same tick on other targets, the magnetometer
 * and latches under navigation truth, the last tick before
 * duration_s, the limits themselves. */
static void faults_edges(void) {
  static const char *const ok[] = {
      "  - {t: 0, kind: drop, agent: 1, topic: command, rate: 0.5, duration_s: 3}\n"
      "  - {t: 2.95, kind: drop, agent: 1, topic: command, rate: 1}\n"     /* tick 30: where the first ends */
      "  - {t: 0, kind: drop, agent: 1, topic: sensors, rate: 1}\n"        /* another topic */
      "  - {t: 0, kind: delay, agent: 1, topic: command, ticks: 100}\n"    /* another kind */
      "  - {t: 0, kind: drop, agent: 2, topic: command, rate: 1e-9}\n",    /* another agent */
      "  - {t: 1, kind: kill, agent: 2, restart_after_s: 3}\n"
      "  - {t: 4.1, kind: hang, agent: 2, duration_s: 0.05}\n"             /* the tick after the restart
                                                                                tick 40, which is held */
      "  - {t: 9.9, kind: kill, agent: 2}\n",                              /* tick 99, the last */
      "  - {t: 1, kind: sensor, agent: 1, sensor: magnetometer, mode: noise, value: 0}\n"
      "  - {t: 1, kind: sensor, agent: 2, sensor: latches, port: 0, mode: dropout}\n"
      "  - {t: 1, kind: sensor, agent: 2, sensor: latches, port: 1, mode: stuck}\n"
      "  - {t: 1, kind: sensor, agent: 2, sensor: magnetometer, mode: bias, value: [1e-6, 0, 0]}\n"
      "navigation: truth\nsensors: {gnss: {enabled: 0}, latches: {enabled: 1}}\n",
      "  - {t: 1, kind: actuator, agent: 2, actuator: thruster, axis: x, mode: stuck, value: -0.1}\n"
      "  - {t: 1, kind: actuator, agent: 2, actuator: thruster, axis: y, mode: stuck, value: 0.1}\n"
      "  - {t: 1, kind: actuator, agent: 2, actuator: ehs_j2, port: 1, mode: stuck, value: 0.2}\n"
      "  - {t: 1, kind: actuator, agent: 2, actuator: ehs_j3, port: 1, mode: dead}\n"
      "  - {t: 1, kind: magnet, agent: 2, port: 1, mode: weak, value: 0}\n"
      "  - {t: 1, kind: magnet, agent: 2, port: 0, mode: weak, value: 1}\n"
      "  - {t: 1, kind: release, agent: 1, port: 0, inhibit_s: 0}\n"
      "  - {t: 1.1, kind: release, agent: 1, port: 0, inhibit_s: 0}\n"   /* a release holds one tick */
      "  - {t: 3, kind: release, agent: 1, port: 0}\n",
  };
  for (size_t k = 0; k < sizeof ok / sizeof ok[0]; k++) {
    char text[2048];
    snprintf(text, sizeof text, "name: t\nseed: 1\nduration_s: 10\nagents:\n"
             "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
             "  - {id: 2, pose: [1, 0, 0, 0, 0, 0], ehs_ports: 2}\nfaults:\n%s", ok[k]);
    scn_scenario s;
    char err[SCN_ERR_LEN];
    const scn_err r = parse_str(&s, text, err);
    SD_CHECK(r == SCN_OK);
    if (r != SCN_OK) fprintf(stderr, "edge case %zu: %s\n", k, err);
    scn_free(&s);
  }
}

/* Start and end ticks (scenario.h): the first control tick at or after t,
 * whether t falls on a tick or between two. */
static void faults_ticks(void) {
  scn_scenario s;
  scn_fault f;
  scn_defaults(&s);
  memset(&f, 0, sizeof f);
  f.duration_s = -1.0;
  f.restart_after_s = -1.0;
  f.kind = SCN_FAULT_DROP;
  const struct {
    uint32_t hz;
    double t_s;
    int64_t tick;
  } st[] = {{10, 0.0, 0},   {10, 0.3, 3},     {10, 0.31, 4},     {10, 0.2999, 3}, {10, 2.95, 30},
            {10, 1e5, 1000000}, {20, 0.05, 1}, {20, 0.051, 2},   {20, 0.1 + 0.2, 6}, {1, 0.5, 1},
            {1, 7.0, 7},    {200, 1.0 / 3.0, 67}};
  for (size_t i = 0; i < sizeof st / sizeof st[0]; i++) {
    s.control_hz = st[i].hz;
    f.t_s = st[i].t_s;
    const int64_t k = scn_fault_start_tick(&s, &f);
    SD_CHECK(k == st[i].tick);
    if (k != st[i].tick) fprintf(stderr, "t %.17g at %u Hz: tick %lld, want %lld\n", st[i].t_s, st[i].hz,
                                 (long long)k, (long long)st[i].tick);
    /* the definition: the first k with k / hz >= t (to the slack of t's decimal form) */
    SD_CHECK((double)k / st[i].hz >= st[i].t_s - 1e-9 && (k == 0 || (double)(k - 1) / st[i].hz < st[i].t_s));
  }
  s.control_hz = 10;
  f.t_s = 0.31; /* tick 4 */
  SD_CHECK(scn_fault_end_tick(&s, &f) == -1); /* a lasting fault */
  f.duration_s = 0.5;
  SD_CHECK(scn_fault_end_tick(&s, &f) == 9);
  f.kind = SCN_FAULT_KILL; /* a kill ends at its restart, whatever duration_s holds */
  SD_CHECK(scn_fault_end_tick(&s, &f) == -1);
  f.restart_after_s = 30.0;
  SD_CHECK(scn_fault_end_tick(&s, &f) == 304);
  f.kind = SCN_FAULT_HANG;
  SD_CHECK(scn_fault_end_tick(&s, &f) == 9);
  /* the names */
  SD_CHECK(!strcmp(scn_fault_kind_name(SCN_FAULT_RELEASE), "release") && scn_fault_kind_name(8) == NULL &&
           scn_fault_kind_name(-1) == NULL);
  SD_CHECK(!strcmp(scn_fault_topic_name(SCN_TOPIC_STATUS), "status") && scn_fault_topic_name(3) == NULL);
  SD_CHECK(!strcmp(scn_fault_actuator_name(SCN_ACT_EHS_J3), "ehs_j3") && scn_fault_actuator_name(5) == NULL);
  SD_CHECK(!strcmp(scn_fault_mode_name(SCN_FMODE_STUCK_ON), "stuck_on") && scn_fault_mode_name(8) == NULL);
}

/* A kill or hang needs processes the orchestrator started. */
static void faults_spawned(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  const char *yaml = "name: t\nseed: 1\nduration_s: 10\nagents: [{id: 1, pose: [0, 0, 0, 0, 0, 0]}]\n"
                     "faults:\n"
                     "  - {t: 1, kind: drop, agent: 1, topic: command, rate: 1}\n"
                     "  - t: 2\n"
                     "    kind: hang\n"
                     "    agent: 1\n"
                     "    duration_s: 1\n"
                     "  - {t: 5, kind: kill, agent: 1}\n";
  SD_CHECK(parse_str(&s, yaml, err) == SCN_OK);
  SD_CHECK(scn_check_spawned(&s, 1, "scen.yaml", err) == SCN_OK);
  memset(err, 'X', sizeof err);
  SD_CHECK(scn_check_spawned(&s, 0, "scen.yaml", err) == SCN_ESCHEMA);
  const char *want = "scen.yaml:7: faults[1].kind: expected no kill or hang in a --no-spawn run (the orchestrator "
                     "signals only the processes it started), got kind hang";
  SD_CHECK(!strcmp(err, want));
  if (strcmp(err, want) != 0) fprintf(stderr, "got \"%s\"\n", err);
  /* the same run without process faults */
  s.n_faults = 1;
  SD_CHECK(scn_check_spawned(&s, 0, "scen.yaml", err) == SCN_OK);
  s.n_faults = 3;
  scn_free(&s);
}

/* ---- round trip -------------------------------------------------------- */

static int same_vehicle(const veh_params *a, const veh_params *b) {
  int ok = a->bus_mass_kg == b->bus_mass_kg && a->ehs_mass_kg == b->ehs_mass_kg &&
           a->thrust_max_N == b->thrust_max_N && a->torque_max_Nm == b->torque_max_Nm &&
           a->wheel_capacity_Nms == b->wheel_capacity_Nms && a->isp_s == b->isp_s &&
           a->j1_force_limit_N == b->j1_force_limit_N &&
           a->joint_torque_limit_Nm == b->joint_torque_limit_Nm;
  for (int i = 0; i < 3; i++) ok = ok && a->bus_size_m[i] == b->bus_size_m[i] && a->ehs_box_m[i] == b->ehs_box_m[i];
  return ok;
}

/* Every field but the source line. */
static int same_fault(const scn_fault *x, const scn_fault *y) {
  int ok = !strcmp(x->name, y->name) && x->t_s == y->t_s && x->kind == y->kind && x->agent == y->agent &&
           x->duration_s == y->duration_s && x->restart_after_s == y->restart_after_s && x->topic == y->topic &&
           x->rate == y->rate && x->ticks == y->ticks && x->sensor == y->sensor && x->port == y->port &&
           x->mode == y->mode && x->actuator == y->actuator && x->axis == y->axis && x->n_value == y->n_value &&
           x->inhibit_s == y->inhibit_s;
  for (int k = 0; k < 3; k++) ok = ok && x->value[k] == y->value[k];
  return ok;
}

static int same_scenario(const scn_scenario *a, const scn_scenario *b) {
  int ok = strcmp(a->name, b->name) == 0 && a->seed == b->seed && a->duration_s == b->duration_s &&
           a->physics_hz == b->physics_hz && a->control_hz == b->control_hz &&
           a->command_latency_ticks == b->command_latency_ticks && a->orbit == b->orbit &&
           a->altitude_km == b->altitude_km && a->navigation == b->navigation &&
           same_vehicle(&a->vehicle, &b->vehicle) && a->timeouts.startup_s == b->timeouts.startup_s &&
           a->timeouts.tick_s == b->timeouts.tick_s &&
           a->timeouts.liveliness_s == b->timeouts.liveliness_s && a->n_agents == b->n_agents &&
           a->n_tasks == b->n_tasks && a->success_all_tasks_done == b->success_all_tasks_done &&
           a->n_faults == b->n_faults;
  for (size_t i = 0; ok && i < a->n_faults; i++) ok = same_fault(&a->faults[i], &b->faults[i]);
  for (size_t i = 0; ok && i < a->n_agents; i++) {
    const scn_agent *x = &a->agents[i], *y = &b->agents[i];
    ok = x->id == y->id && x->ehs_ports == y->ehs_ports && x->free_drift == y->free_drift &&
         x->bus_passive == y->bus_passive;
    for (int k = 0; k < 6; k++) ok = ok && x->pose[k] == y->pose[k];
    for (int k = 0; k < 3; k++)
      ok = ok && x->velocity[k] == y->velocity[k] && x->angular_velocity[k] == y->angular_velocity[k];
  }
  for (size_t i = 0; ok && i < a->n_tasks; i++) {
    const scn_task *x = &a->tasks[i], *y = &b->tasks[i];
    ok = x->t_s == y->t_s && x->agent == y->agent && x->kind == y->kind;
    if (ok && x->kind == SCN_TASK_GOTO) {
      ok = x->go.duration_s == y->go.duration_s && x->go.profile == y->go.profile &&
           x->go.tolerance_m == y->go.tolerance_m && x->go.tolerance_rad == y->go.tolerance_rad;
      for (int k = 0; k < 6; k++) ok = ok && x->go.pose[k] == y->go.pose[k];
    } else if (ok && x->kind == SCN_TASK_MAGNET) {
      ok = x->mag.port == y->mag.port && x->mag.current_A == y->mag.current_A;
    } else if (ok && x->kind == SCN_TASK_CAPTURE) {
      ok = x->cap.port == y->cap.port && x->cap.partner == y->cap.partner &&
           x->cap.partner_port == y->cap.partner_port && x->cap.current_A == y->cap.current_A &&
           x->cap.timeout_s == y->cap.timeout_s;
    } else if (ok && x->kind == SCN_TASK_RELEASE) {
      ok = x->rel.port == y->rel.port && x->rel.timeout_s == y->rel.timeout_s;
    } else if (ok) {
      /* A joint left out has no target: its value is not part of the task. */
      const scn_ehs *e = &x->ehs, *f = &y->ehs;
      ok = e->port == f->port && e->has_j2 == f->has_j2 && e->has_j3 == f->has_j3 &&
           e->has_extend == f->has_extend && (!e->has_j2 || e->j2_deg == f->j2_deg) &&
           (!e->has_j3 || e->j3_deg == f->j3_deg) && (!e->has_extend || e->extend_m == f->extend_m) &&
           e->duration_s == f->duration_s && e->controller == f->controller &&
           e->tolerance_m == f->tolerance_m && e->tolerance_deg == f->tolerance_deg;
    }
  }
  return ok;
}

/* ---- formation, dispersal, sensors ------------------------------------ */

static const char *const k_fds =
    "name: f\nseed: 3\nduration_s: 100\nnavigation: truth\n"
    "formation: {kind: hexagon-ring, spacing_m: 9.5, plane: yz, centre: [1, 2, 3]}\n"
    "dispersal: {min_m: 15, max_m: 40}\n"
    "sensors:\n  gnss: {sigma_r_m: 0.3, period_s: 2}\n  vision: {range_max_m: 12, max_targets: 8}\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}\n"
    "  - {id: 3, pose: [0, 0, 0, 0, 0, 0]}\n";

static void formation_keys(void) {
  scn_scenario a, b;
  char err[SCN_ERR_LEN];
  SD_CHECK(parse_str(&a, k_fds, err) == SCN_OK);
  SD_CHECK(a.formation.kind == SCN_FORMATION_HEXAGON_RING && a.formation.spacing_m == 9.5);
  SD_CHECK(a.formation.plane == 1 && a.formation.centre[2] == 3.0 && !a.formation.planned);
  SD_CHECK(a.n_sensor_keys == 4 && !strcmp(a.sensor_keys[3].name, "vision.max_targets"));
  /* dispersal: the parser reads the key; the positions are drawn when the
   * formation is resolved (fm_disperse), so the given poses stay */
  SD_CHECK(a.dispersal.on && a.dispersal.min_m == 15.0 && a.dispersal.max_m == 40.0 && a.dispersal.line == 6);
  for (size_t i = 0; i < a.n_agents; i++)
    for (int k = 0; k < 6; k++) SD_CHECK(a.agents[i].pose[k] == 0.0);
  char *t1 = scn_emit(&a);
  SD_CHECK(t1 && scn_parse(&b, t1, strlen(t1), "emitted", err) == SCN_OK);
  char *t2 = t1 ? scn_emit(&b) : NULL;
  SD_CHECK(t2 && !strcmp(t1, t2)); /* the round trip is a fixed point */
  SD_CHECK(t1 && strstr(t1, "dispersal:\n  min_m: 15\n  max_m: 40\n") != NULL);
  SD_CHECK(b.dispersal.on && b.dispersal.min_m == 15.0 && b.dispersal.max_m == 40.0);
  free(t1);
  free(t2);
  scn_free(&a);
  scn_free(&b);
  /* refusals with their lines */
  static const struct {
    const char *from, *to, *want;
  } bad[] = {
      {"range_max_m: 12", "rang: 12", "t:9: sensors.vision.rang: unknown sensor parameter"},
      {"range_max_m: 12", "range_max_m: -1", "t:8: sensors: vision.range_max_m out of its range"},
      {"max_targets: 8", "max_targets: 8.5", "t:9: sensors.vision.max_targets: unknown sensor"},
      {"kind: hexagon-ring", "kind: ring", "t:5: formation.kind: expected one of"},
      {"max_m: 40", "max_m: 10", "t:6: dispersal.max_m: expected more than min_m (15), got 10"},
      {"kind: hexagon-ring,", "kind: honeycomb,", "t:5: formation.rings: required key missing"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    char text[2048];
    const char *at = strstr(k_fds, bad[k].from);
    SD_CHECK(at != NULL);
    if (!at) continue;
    snprintf(text, sizeof text, "%.*s%s%s", (int)(at - k_fds), k_fds, bad[k].to, at + strlen(bad[k].from));
    scn_scenario s;
    const scn_err r = scn_parse(&s, text, strlen(text), "t", err);
    SD_CHECK(r == SCN_ESCHEMA);
    SD_CHECK(strncmp(err, bad[k].want, strlen(bad[k].want)) == 0);
    if (strncmp(err, bad[k].want, strlen(bad[k].want)) != 0)
      fprintf(stderr, "case %zu: got \"%s\", want \"%s...\"\n", k, err, bad[k].want);
    scn_free(&s);
  }
}

/* formation.grace_s and formation.spares: the defaults (60 s, none), the
 * values read and emitted back, and each bad value refused with its line,
 * key and what was expected. */
static void formation_spares_keys(void) {
  static const char *const base =
      "name: f\nseed: 3\nduration_s: 100\nnavigation: truth\n"
      "formation: {kind: hexagon-ring, grace_s: 12.5, spares: [3, 1]}\n"
      "agents:\n"
      "  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}\n"
      "  - {id: 3, pose: [0, 0, 0, 0, 0, 0]}\n";
  scn_scenario a, b, d;
  char err[SCN_ERR_LEN];
  SD_CHECK(parse_str(&d, k_fds, err) == SCN_OK);
  SD_CHECK(d.formation.grace_s == 60.0 && d.formation.n_spares == 0 && !scn_is_spare(&d, 1));
  scn_free(&d);
  SD_CHECK(parse_str(&a, base, err) == SCN_OK);
  SD_CHECK(a.formation.grace_s == 12.5 && a.formation.n_spares == 2);
  SD_CHECK(a.formation.spares[0] == 3 && a.formation.spares[1] == 1); /* the order given */
  SD_CHECK(scn_is_spare(&a, 3) && scn_is_spare(&a, 1) && !scn_is_spare(&a, 2));
  char *t1 = scn_emit(&a);
  SD_CHECK(t1 && strstr(t1, "  grace_s: 12.5\n  spares: [3, 1]\n") != NULL);
  SD_CHECK(t1 && scn_parse(&b, t1, strlen(t1), "emitted", err) == SCN_OK);
  SD_CHECK(t1 && b.formation.n_spares == 2 && b.formation.spares[0] == 3 && b.formation.grace_s == 12.5);
  free(t1);
  scn_free(&a);
  scn_free(&b);
  static const struct {
    const char *from, *to, *want;
  } bad[] = {
      {"grace_s: 12.5", "grace_s: -1", "t:5: formation.grace_s: expected"},
      {"grace_s: 12.5", "grace_s: soon", "t:5: formation.grace_s: expected"},
      {"grace_s: 12.5", "grace_s: 1e8", "t:5: formation.grace_s: expected a number of seconds 0..10000000, got 1e+08"},
      {"spares: [3, 1]", "spares: 3", "t:5: formation.spares: expected a sequence of agent ids, e.g. [7], got"},
      {"spares: [3, 1]", "spares: [3, 9]", "t:5: formation.spares[1]: expected the id of an agent of the scenario, got 9"},
      {"spares: [3, 1]", "spares: [3, 3]", "t:5: formation.spares[1]: expected each spare once, got 3 again"},
      {"spares: [3, 1]", "spares: [0]", "t:5: formation.spares[0]: expected an agent id"},
      {"spares: [3, 1]", "spares: [x]", "t:5: formation.spares[0]: expected an agent id"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    char text[2048];
    const char *at = strstr(base, bad[k].from);
    SD_CHECK(at != NULL);
    if (!at) continue;
    snprintf(text, sizeof text, "%.*s%s%s", (int)(at - base), base, bad[k].to, at + strlen(bad[k].from));
    scn_scenario s;
    const scn_err r = scn_parse(&s, text, strlen(text), "t", err);
    SD_CHECK(r == SCN_ESCHEMA);
    SD_CHECK(strncmp(err, bad[k].want, strlen(bad[k].want)) == 0);
    if (strncmp(err, bad[k].want, strlen(bad[k].want)) != 0)
      fprintf(stderr, "case %zu: got \"%s\", want \"%s...\"\n", k, err, bad[k].want);
    scn_free(&s);
  }
}

/* The resolved scenario carries the drawn positions: written over the
 * poses (as the orchestrator does, fm_disperse) they come back from the
 * emitted text bit for bit, and parsing does not draw them again. */
static void dispersal_resolved(void) {
  scn_scenario a, b;
  char err[SCN_ERR_LEN];
  SD_CHECK(parse_str(&a, k_fds, err) == SCN_OK);
  if (a.n_agents != 3) return;
  const fm_dispersal p = {a.dispersal.min_m, a.dispersal.max_m,
                          {a.formation.centre[0], a.formation.centre[1], a.formation.centre[2]}};
  double r[3][3];
  SD_CHECK(fm_disperse(&p, a.seed, 3, r) == FM_OK);
  for (int i = 0; i < 3; i++) memcpy(a.agents[i].pose, r[i], sizeof r[i]);
  char *t1 = scn_emit(&a);
  SD_CHECK(t1 && scn_parse(&b, t1, strlen(t1), "emitted", err) == SCN_OK);
  for (size_t i = 0; t1 && i < 3; i++)
    for (int k = 0; k < 6; k++) SD_CHECK(b.agents[i].pose[k] == a.agents[i].pose[k]);
  char *t2 = t1 ? scn_emit(&b) : NULL;
  SD_CHECK(t2 && !strcmp(t1, t2));
  free(t1);
  free(t2);
  scn_free(&a);
  scn_free(&b);
}

/* The formation role tasks (slot, dock): parsed, emitted, re-parsed to a
 * fixed point, and refused with their lines. */
static const char *const k_roles =
    "name: r\nseed: 1\nduration_s: 100\n"
    "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}\n  - {id: 2, pose: [5, 0, 0, 0, 0, 0], ehs_ports: 4}\n"
    "tasks:\n"
    "  - {t: 0, agent: 1, slot: {pose: [1, 2, 3, 0, 0, 0.5], transit_s: 300, approach_dir: [0, 1, 0], root: true}}\n"
    "  - {t: 0, agent: 1, dock: {port: 0, partner: 2, partner_port: 2, type: tree-parent, j2_deg: 10, extend_m: 2.0, deploy_s: 100}}\n"
    "  - {t: 0, agent: 2, slot: {pose: [4, 2, 3, 0, 0, 0], transit_s: 300, keep: true, undock_t: 900}}\n"
    "  - {t: 0, agent: 2, dock: {port: 2, partner: 1, partner_port: 0, type: tree-child, j2_deg: -10, extend_m: 2.0, deploy_s: 100, timeout_s: 80}}\n";

static void role_tasks(void) {
  scn_scenario a, b;
  char err[SCN_ERR_LEN];
  SD_CHECK(parse_str(&a, k_roles, err) == SCN_OK);
  if (a.n_tasks != 4) {
    fprintf(stderr, "%s\n", err);
    SD_CHECK(a.n_tasks == 4);
    return;
  }
  SD_CHECK(a.n_tasks == 4 && a.tasks[0].kind == SCN_TASK_SLOT && a.tasks[1].kind == SCN_TASK_DOCK);
  SD_CHECK(a.tasks[0].slot.root && !a.tasks[0].slot.keep && a.tasks[0].slot.undock_t_s == -1.0);
  SD_CHECK(a.tasks[0].slot.approach_m == 3.0 && a.tasks[0].slot.approach_dir[1] == 1.0);
  SD_CHECK(a.tasks[2].slot.keep && a.tasks[2].slot.undock_t_s == 900.0 && a.tasks[2].slot.approach_dir[0] == 1.0);
  SD_CHECK(a.tasks[1].dock.type == SCN_DOCK_TREE_PARENT && a.tasks[1].dock.partner == 2 &&
           a.tasks[1].dock.timeout_s == SCN_CAPTURE_TIMEOUT_S);
  SD_CHECK(a.tasks[3].dock.type == SCN_DOCK_TREE_CHILD && a.tasks[3].dock.timeout_s == 80.0);
  char *t1 = scn_emit(&a);
  SD_CHECK(t1 && scn_parse(&b, t1, strlen(t1), "emitted", err) == SCN_OK);
  char *t2 = t1 ? scn_emit(&b) : NULL;
  SD_CHECK(t2 && !strcmp(t1, t2));
  free(t1);
  free(t2);
  scn_free(&a);
  scn_free(&b);
  static const struct {
    const char *from, *to, *want;
  } bad[] = {
      {"approach_dir: [0, 1, 0]", "approach_dir: [0, 2, 0]", "t:8: tasks[0].slot.approach_dir: expected a unit vector"},
      {"transit_s: 300, approach", "approach", "t:8: tasks[0].slot.transit_s: required key missing"},
      {"partner: 2, partner_port: 2", "partner: 2, partner_port: 1", "t:9: tasks[1].dock.partner_port: expected a port of opposite polarity"},
      {"partner: 2, partner_port: 2", "partner: 7, partner_port: 2", "t:9: tasks[1].dock.partner: expected the id of an agent"},
      {"type: tree-parent", "type: parent", "t:9: tasks[1].dock.type: expected one of tree-child, tree-parent, closing"},
      {"extend_m: 2.0, deploy_s: 100}}\n  - {t: 0, agent: 2, slot", "extend_m: 9, deploy_s: 100}}\n  - {t: 0, agent: 2, slot",
       "t:9: tasks[1].dock.extend_m: expected an extension from the folded"},
      {"dock: {port: 0,", "dock: {port: 3,", "t:9: tasks[1].dock.partner_port: expected a port of opposite polarity"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    char text[2048];
    const char *at = strstr(k_roles, bad[k].from);
    SD_CHECK(at != NULL);
    if (!at) continue;
    snprintf(text, sizeof text, "%.*s%s%s", (int)(at - k_roles), k_roles, bad[k].to, at + strlen(bad[k].from));
    scn_scenario s;
    const scn_err r = scn_parse(&s, text, strlen(text), "t", err);
    SD_CHECK(r == SCN_ESCHEMA);
    SD_CHECK(strncmp(err, bad[k].want, strlen(bad[k].want)) == 0);
    if (strncmp(err, bad[k].want, strlen(bad[k].want)) != 0)
      fprintf(stderr, "case %zu: got \"%s\", want \"%s...\"\n", k, err, bad[k].want);
    scn_free(&s);
  }
}

static void round_trip_one(const char *yaml) {
  scn_scenario a, b, c;
  char err[SCN_ERR_LEN];
  scn_err r = parse_str(&a, yaml, err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  char *text = scn_emit(&a);
  SD_CHECK(text != NULL);
  if (text == NULL) {
    scn_free(&a);
    return;
  }
  SD_CHECK(strncmp(text, "# resolved scenario (swarmdock schema 1)\n", 41) == 0);
  r = scn_parse(&b, text, strlen(text), "emitted", err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) fprintf(stderr, "error: %s\n--- emitted:\n%s", err, text);
  SD_CHECK(same_scenario(&a, &b));
  /* Emitting again gives the same text: the output is stable. */
  char *text2 = scn_emit(&b);
  SD_CHECK(text2 != NULL && strcmp(text, text2) == 0);
  /* And the emitted text is a fixed point through a third parse. */
  r = scn_parse(&c, text2 != NULL ? text2 : "", text2 != NULL ? strlen(text2) : 0, "emitted", err);
  SD_CHECK(r == SCN_OK && same_scenario(&a, &c));
  free(text);
  free(text2);
  scn_free(&a);
  scn_free(&b);
  scn_free(&c);
}

static void round_trip(void) {
  round_trip_one(full_yaml);
  round_trip_one("name: d\nseed: 0\nduration_s: 1\nagents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]\n");
  /* Awkward doubles: 17 significant digits, tiny, huge, negative zero. */
  round_trip_one("name: x\nseed: 42\nduration_s: 0.1\nnavigation: estimated\nsuccess: {}\n"
                 "orbit: {model: none, altitude_km: 321.123456789}\n"
                 "agents:\n"
                 "  - {id: 1, pose: [0.30000000000000004, 1e-300, -1.7976931348623157e308, "
                 "2.2250738585072014e-308, -0.0, 0.1]}\n"
                 "  - {id: 2147483647, pose: [1, 2, 3, 4, 5, 6], velocity: [1e-17, 2, 3]}\n"
                 "tasks:\n"
                 "  - {t: 1e5, agent: 1, goto: {pose: [1, 2, 3, 4, 5, 6], duration_s: 1e-9}}\n"
                 "  - {t: 1e5, agent: 1, goto: {pose: [1, 2, 3, 4, 5, 6], duration_s: 3, "
                 "tolerance_m: 0.123456789012345678, profile: triangular}}\n");
  round_trip_one(ehs_yaml);
  /* EHS targets at the ends of their ranges, awkward doubles, -0. */
  round_trip_one("name: e\nseed: 3\nduration_s: 10\n"
                 "agents: [{id: 9, pose: [0, 0, 0, 0, 0, 0], bus_passive: true, free_drift: true}]\n"
                 "tasks:\n"
                 "  - {agent: 9, ehs: {port: 3, j2_deg: -170, j3_deg: 180, extend_m: 5.026, duration_s: 1e-3}}\n"
                 "  - {agent: 9, ehs: {port: 0, j3_deg: -0.0, duration_s: 0.30000000000000004, "
                 "tolerance_deg: 0.123456789012345678}}\n"
                 "  - {agent: 9, ehs: {port: 2, extend_m: 0.19, duration_s: 7, controller: mpc}}\n");

  round_trip_one(dock_yaml);
  round_trip_one(faults_yaml);

  /* A struct built by hand (not by the parser) also survives. */
  scn_scenario s, back;
  char err[SCN_ERR_LEN];
  scn_agent ag;
  memset(&ag, 0, sizeof ag);
  scn_defaults(&s);
  snprintf(s.name, sizeof s.name, "hand");
  s.seed = 9;
  s.duration_s = 1.0 / 3.0;
  s.orbit = SCN_ORBIT_CW;
  s.altitude_km = 400.0;
  s.vehicle.isp_s = 70.123;
  ag.id = 5;
  ag.pose[3] = PI / 8;
  ag.ehs_ports = 3;
  ag.bus_passive = true;
  s.n_agents = 1;
  s.agents = &ag;
  /* An EHS task: the joint without has_* is not written, whatever it holds. */
  scn_task tk;
  memset(&tk, 0, sizeof tk);
  tk.t_s = 2.5;
  tk.agent = 5;
  tk.kind = SCN_TASK_EHS;
  tk.ehs.port = 2;
  tk.ehs.has_j2 = true;
  tk.ehs.j2_deg = 180.0 / 7.0;
  tk.ehs.j3_deg = 99.0; /* no target */
  tk.ehs.has_extend = true;
  tk.ehs.extend_m = 1.0 / 3.0;
  tk.ehs.duration_s = 60.0;
  tk.ehs.controller = SCN_EHS_PID;
  tk.ehs.tolerance_m = 0.01;
  tk.ehs.tolerance_deg = 0.25;
  /* and a capture without partner_port, awkward doubles */
  scn_task tks[3];
  tks[0] = tk;
  memset(&tks[1], 0, sizeof tks[1]);
  tks[1].t_s = 2.5;
  tks[1].agent = 5;
  tks[1].kind = SCN_TASK_CAPTURE;
  tks[1].cap.port = 0;
  tks[1].cap.partner = 6;
  tks[1].cap.partner_port = -1;
  tks[1].cap.current_A = 1.0 / 3.0;
  tks[1].cap.timeout_s = 0.1;
  memset(&tks[2], 0, sizeof tks[2]);
  tks[2].t_s = 1e3 / 7.0;
  tks[2].agent = 6;
  tks[2].kind = SCN_TASK_RELEASE;
  tks[2].rel.port = 3;
  tks[2].rel.timeout_s = 2.0 / 3.0;
  scn_agent ags[2];
  ags[0] = ag;
  memset(&ags[1], 0, sizeof ags[1]);
  ags[1].id = 6;
  ags[1].ehs_ports = 4;
  s.n_agents = 2;
  s.agents = ags;
  s.n_tasks = 3;
  s.tasks = tks;
  char *text = scn_emit(&s);
  SD_CHECK(text != NULL);
  if (text != NULL) {
    scn_err r = scn_parse(&back, text, strlen(text), "emitted", err);
    SD_CHECK(r == SCN_OK);
    if (r != SCN_OK) fprintf(stderr, "error: %s\n%s", err, text);
    SD_CHECK(same_scenario(&s, &back));
    SD_CHECK(r != SCN_OK || (back.n_tasks == 3 && !back.tasks[0].ehs.has_j3 && back.tasks[0].ehs.j3_deg == 0.0));
    SD_CHECK(r != SCN_OK || back.tasks[1].cap.partner_port == -1);
    SD_CHECK(strstr(text, "j3_deg") == NULL);
    SD_CHECK(strstr(text, "partner_port") == NULL);
    SD_CHECK(strstr(text, "    ehs:\n      port: 2\n") != NULL);
    SD_CHECK(strstr(text, "      controller: pid\n") != NULL);
    SD_CHECK(strstr(text, "    bus_passive: true\n") != NULL);
    scn_free(&back);
    free(text);
  }
}

/* Faults built by hand, awkward doubles: every key comes back exactly, and
 * the emitted text is a fixed point. */
static void faults_round_trip(void) {
  scn_scenario s, back;
  char err[SCN_ERR_LEN];
  SD_CHECK(parse_str(&s, "name: h\nseed: 2\nduration_s: 1000\nnavigation: estimated\n"
                         "agents: [{id: 1, pose: [0, 0, 0, 0, 0, 0]}, {id: 2, pose: [1, 0, 0, 0, 0, 0]}]\n",
                     err) == SCN_OK);
  scn_fault f[8];
  for (int i = 0; i < 8; i++) {
    memset(&f[i], 0, sizeof f[i]);
    f[i].duration_s = f[i].restart_after_s = -1.0;
    f[i].sensor = f[i].port = f[i].axis = -1;
    f[i].agent = 1 + i % 2;
    f[i].t_s = (double)i / 3.0;
  }
  f[0].kind = SCN_FAULT_KILL;
  f[0].restart_after_s = 1e3 / 7.0;
  snprintf(f[0].name, sizeof f[0].name, "\xce\xa9 kill: {a, b} # not a comment");
  f[1].kind = SCN_FAULT_DROP;
  f[1].topic = SCN_TOPIC_SENSORS;
  f[1].rate = 1.0 / 3.0;
  f[1].duration_s = 2.0 / 3.0;
  f[2].kind = SCN_FAULT_SENSOR;
  f[2].sensor = SENS_STAR;
  f[2].mode = SCN_FMODE_BIAS;
  f[2].n_value = 3;
  f[2].value[0] = 1.0 / 3.0;
  f[2].value[1] = -1e-300;
  f[2].value[2] = 2.2250738585072014e-308;
  f[3].kind = SCN_FAULT_SENSOR;
  f[3].sensor = SENS_VISION;
  f[3].mode = SCN_FMODE_NOISE;
  f[3].n_value = 1;
  f[3].value[0] = 0.1;
  f[3].duration_s = 0.30000000000000004;
  f[4].kind = SCN_FAULT_ACTUATOR;
  f[4].actuator = SCN_ACT_EHS_J2;
  f[4].port = 3;
  f[4].mode = SCN_FMODE_STUCK;
  f[4].n_value = 1;
  f[4].value[0] = -0.2 / 3.0;
  f[5].kind = SCN_FAULT_MAGNET;
  f[5].port = 2;
  f[5].mode = SCN_FMODE_WEAK;
  f[5].n_value = 1;
  f[5].value[0] = 1.0 / 7.0;
  f[6].kind = SCN_FAULT_RELEASE;
  f[6].port = 1;
  f[6].inhibit_s = 1.0 / 3.0;
  f[7].kind = SCN_FAULT_DELAY;
  f[7].topic = SCN_TOPIC_COMMAND;
  f[7].ticks = 100;
  f[7].duration_s = 999.0;
  s.faults = f;
  s.n_faults = 8;
  char *t1 = scn_emit(&s);
  SD_CHECK(t1 != NULL);
  const scn_err r = t1 ? scn_parse(&back, t1, strlen(t1), "emitted", err) : SCN_ENOMEM;
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) fprintf(stderr, "error: %s\n%s", err, t1 ? t1 : "");
  SD_CHECK(r != SCN_OK || same_scenario(&s, &back));
  char *t2 = r == SCN_OK ? scn_emit(&back) : NULL;
  SD_CHECK(t2 && !strcmp(t1, t2));
  /* the optional keys only when set */
  SD_CHECK(t1 && strstr(t1, "    kind: kill\n    agent: 1\n    restart_after_s: 142.85714285714286\n    name: \"") != NULL);
  SD_CHECK(t1 && strstr(t1, "    kind: release\n    agent: 1\n    port: 1\n    inhibit_s: 0.3333333333333333\n  - ") != NULL);
  free(t1);
  free(t2);
  if (r == SCN_OK) scn_free(&back);
  s.faults = NULL;
  s.n_faults = 0;
  scn_free(&s);
}

/* ---- the shipped scenario --------------------------------------------- */

static void paper_trajectory(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = scn_load(&s, SCN_SCENARIO_DIR "/paper-trajectory.yaml", err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(strcmp(s.name, "paper-trajectory") == 0);
  SD_CHECK(s.seed == 1 && s.duration_s == 600.0 && s.physics_hz == 200 && s.control_hz == 10);
  SD_CHECK(s.command_latency_ticks == 1 && s.orbit == SCN_ORBIT_NONE && s.navigation == SCN_NAV_TRUTH);
  SD_CHECK(s.n_agents == 1 && s.n_tasks == 1);
  if (s.n_agents == 1 && s.n_tasks == 1) {
    SD_CHECK(s.agents[0].id == 1 && s.agents[0].ehs_ports == 1);
    const scn_goto *g = &s.tasks[0].go;
    SD_CHECK(s.tasks[0].agent == 1 && s.tasks[0].t_s == 0.0);
    SD_CHECK(g->pose[0] == 25.0 && g->pose[1] == 25.0 && g->pose[2] == -10.0);
    SD_CHECK(g->pose[3] == PI / 8 && g->pose[4] == -PI / 4 && g->pose[5] == PI / 8);
    SD_CHECK(g->duration_s == 500.0 && g->profile == SCN_PROFILE_TRAPEZOIDAL);
    /* The paper says "36.7523 m"; the straight line is 36.7423 m (a typo). */
    SD_CHECK_NEAR(sqrt(g->pose[0] * g->pose[0] + g->pose[1] * g->pose[1] + g->pose[2] * g->pose[2]),
                  36.7423, 1e-4);
  }
  SD_CHECK(s.success_all_tasks_done);
  scn_free(&s);
}

static void paper_ehs_deploy(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = scn_load(&s, SCN_SCENARIO_DIR "/paper-ehs-deploy.yaml", err);
  SD_CHECK(r == SCN_OK);
  if (r != SCN_OK) {
    fprintf(stderr, "error: %s\n", err);
    return;
  }
  SD_CHECK(strcmp(s.name, "paper-ehs-deploy") == 0);
  SD_CHECK(s.seed == 1 && s.duration_s == 300.0 && s.physics_hz == 200 && s.control_hz == 10);
  SD_CHECK(s.command_latency_ticks == 1 && s.orbit == SCN_ORBIT_NONE && s.navigation == SCN_NAV_TRUTH);
  SD_CHECK(scn_check_runnable(&s, "paper-ehs-deploy.yaml", err) == SCN_OK);
  /* The paper's run limited J1 at 40 N; everything else is Table I. */
  SD_CHECK(s.vehicle.j1_force_limit_N == 40.0);
  SD_CHECK(s.vehicle.joint_torque_limit_Nm == 0.2 && s.vehicle.bus_mass_kg == 27.7);
  SD_CHECK(s.n_agents == 1 && s.n_tasks == 1);
  if (s.n_agents == 1 && s.n_tasks == 1) {
    const scn_agent *a = &s.agents[0];
    SD_CHECK(a->id == 1 && a->ehs_ports == 1 && !a->free_drift && !a->bus_passive);
    for (int k = 0; k < 6; k++) SD_CHECK(a->pose[k] == 0.0);
    for (int k = 0; k < 3; k++) SD_CHECK(a->velocity[k] == 0.0 && a->angular_velocity[k] == 0.0);
    const scn_task *t = &s.tasks[0];
    SD_CHECK(t->kind == SCN_TASK_EHS && t->agent == 1 && t->t_s == 0.0);
    SD_CHECK(t->ehs.port == 0);
    SD_CHECK(t->ehs.has_j2 && t->ehs.j2_deg == 135.0);
    SD_CHECK(t->ehs.has_j3 && t->ehs.j3_deg == 0.0);
    SD_CHECK(t->ehs.has_extend && t->ehs.extend_m == 4.5);
    SD_CHECK(t->ehs.duration_s == 120.0 && t->ehs.controller == SCN_EHS_GAIN_SCHEDULED);
    SD_CHECK(t->ehs.tolerance_m == 0.02 && t->ehs.tolerance_deg == 0.5);
    SD_CHECK(t->ehs.duration_s < s.duration_s);
  }
  SD_CHECK(s.success_all_tasks_done);
  scn_free(&s);
}

/* ---- errors -------------------------------------------------------------- */

typedef struct err_case {
  const char *yaml;
  scn_err ret;
  const char *err;
} err_case;

#define HEAD "name: t\nseed: 1\nduration_s: 10\n" /* lines 1-3 */
#define AGENT1 "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n"
/* lines 4-6: agent 1 with port 0 (+x face), agent 2 with ports 0, 1 (+x face only) */
#define AGENTS2                                                                                    \
  "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"                                 \
  "  - {id: 2, pose: [1, 0, 0, 0, 0, 0], ehs_ports: 2}\n"
/* lines 4-7: the same and agent 3 with all four ports */
#define AGENTS3 AGENTS2 "  - {id: 3, pose: [2, 0, 0, 0, 0, 0]}\n"

static const err_case schema_cases[] = {
    /* unknown key, deep */
    {HEAD AGENT1
     "tasks:\n"
     "  - t: 0\n"
     "    agent: 1\n"
     "    goto:\n"
     "      pose: [1, 0, 0, 0, 0, 0]\n"
     "      duration_s: 5\n"
     "      colour: red\n",
     SCN_ESCHEMA,
     "scen.yaml:12: tasks[0].goto.colour: unknown key (expected one of pose, duration_s, profile, "
     "tolerance_m, tolerance_rad)"},
    /* unknown key, top level */
    {HEAD "speed: 3\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: speed: unknown key (expected one of name, seed, duration_s, physics_hz, control_hz, "
     "command_latency_ticks, orbit, navigation, vehicle, timeouts, agents, tasks, formation, faults, "
     "success, dispersal, sensors)"},
    /* not a scenario key: geometry is fixed */
    {HEAD "vehicle: {bus_size_m: [1, 1, 1]}\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: vehicle.bus_size_m: unknown key (expected one of bus_mass_kg, ehs_mass_kg, thrust_max_N, "
     "torque_max_Nm, wheel_capacity_Nms, isp_s, j1_force_limit_N, joint_torque_limit_Nm)"},
    /* wrong types */
    {"name: t\nseed: abc\nduration_s: 10\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:2: seed: expected a non-negative integer, got abc"},
    {"name: t\nseed: 1\nduration_s: \"10\"\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:3: duration_s: expected a number > 0, got \"10\""},
    {HEAD "agents: {id: 1}\n", SCN_ESCHEMA,
     "scen.yaml:4: agents: expected a non-empty sequence of agents, got a mapping"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, x, 0, 0, 0]}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].pose[2]: expected a number, got x"},
    {HEAD "agents:\n  - {id: 1, pose: {x: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].pose: expected a sequence of 6 numbers, got a mapping"},
    {HEAD "physics_hz: 2.5e2\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: physics_hz: expected a positive integer (at most 100000), got 2.5e2"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], free_drift: yes}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].free_drift: expected true or false, got yes"},
    {HEAD "timeouts: [1, 2, 3]\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: timeouts: expected a mapping {startup_s, tick_s, liveliness_s}, got a sequence"},
    {"name: t\nseed:\nduration_s: 10\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:2: seed: expected a non-negative integer, got null"},
    /* pose with 5 numbers */
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - id: 2\n    pose: [1, 2, 3, 4, 5]\n",
     SCN_ESCHEMA, "scen.yaml:7: agents[1].pose: expected a sequence of 6 numbers, got 5"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], velocity: [1, 2]}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].velocity: expected a sequence of 3 numbers, got 2"},
    /* duplicate id */
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}\n"
          "  - {pose: [0, 0, 0, 0, 0, 0],\n     id: 1}\n",
     SCN_ESCHEMA, "scen.yaml:8: agents[2].id: duplicate agent id 1 (also agents[0])"},
    /* duplicate key */
    {"name: t\nseed: 1\nseed: 2\nduration_s: 10\n" AGENT1, SCN_ESCHEMA, "scen.yaml:3: seed: duplicate key"},
    /* missing required keys */
    {"name: t\nseed: 1\n" AGENT1, SCN_ESCHEMA, "scen.yaml:1: duration_s: required key missing"},
    {"# comment\nseed: 1\nduration_s: 10\n" AGENT1, SCN_ESCHEMA, "scen.yaml:2: name: required key missing"},
    {HEAD, SCN_ESCHEMA, "scen.yaml:1: agents: required key missing"},
    {HEAD "agents:\n  - {id: 1}\n", SCN_ESCHEMA, "scen.yaml:5: agents[0].pose: required key missing"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0]}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].goto.duration_s: required key missing"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0]: expected one action key (goto, ehs, magnet, capture, release, slot or dock)"},
    /* out of range */
    {"name: t\nseed: 1\nduration_s: -5\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:3: duration_s: expected a number > 0, got -5"},
    {"name: t\nseed: 1\nduration_s: 0\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:3: duration_s: expected a number > 0, got 0"},
    {HEAD "physics_hz: 125\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: physics_hz: expected a positive integer multiple of control_hz (10), got 125"},
    {HEAD "control_hz: 30\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: control_hz: expected a divisor of physics_hz (200), got 30"},
    {HEAD "physics_hz: 200000\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: physics_hz: expected a positive integer (at most 100000), got 200000"},
    {HEAD "command_latency_ticks: 2\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: command_latency_ticks: expected 0 or 1, got 2"},
    {HEAD "agents:\n  - {id: 0, pose: [0, 0, 0, 0, 0, 0]}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].id: expected a positive integer (at most 2147483647), got 0"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 5}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].ehs_ports: expected an integer from 0 to 4, got 5"},
    {HEAD "timeouts:\n  tick_s: -1\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:5: timeouts.tick_s: expected a number > 0, got -1"},
    {HEAD "orbit: {model: cw, altitude_km: 0}\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: orbit.altitude_km: expected a number > 0, got 0"},
    {HEAD AGENT1 "tasks:\n  - {t: -1, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].t: expected a number >= 0, got -1"},
    {HEAD "agents: []\n", SCN_ESCHEMA,
     "scen.yaml:4: agents: expected a non-empty sequence of agents, got an empty one"},
    {"name: \"my run\"\nseed: 1\nduration_s: 10\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:1: name: expected a name of 1 to 63 characters from A-Z a-z 0-9 _ . -, got \"my run\""},
    {"name: a234567890123456789012345678901234567890123456789012345678901234\nseed: 1\nduration_s: 10\n" AGENT1,
     SCN_ESCHEMA,
     "scen.yaml:1: name: expected a name of 1 to 63 characters from A-Z a-z 0-9 _ . -, got "
     "a2345678901234567890123456789012345678901234..."},
    /* non-finite and overflowing numbers */
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, .nan, 0, 0, 0]}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].pose[2]: expected a finite number, got .nan"},
    {"name: t\nseed: 1\nduration_s: .inf\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:3: duration_s: expected a finite number > 0, got .inf"},
    {"name: t\nseed: 1\nduration_s: 1e999\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:3: duration_s: expected a number > 0, got 1e999 (out of range)"},
    {"name: t\nseed: 18446744073709551616\nduration_s: 10\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:2: seed: expected a non-negative integer, got 18446744073709551616 (out of range)"},
    {"name: t\nseed: -1\nduration_s: 10\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:2: seed: expected a non-negative integer, got -1"},
    {HEAD "agents:\n  - {id: 2147483648, pose: [0, 0, 0, 0, 0, 0]}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].id: expected a positive integer (at most 2147483647), got 2147483648"},
    /* bad enums */
    {HEAD "navigation: perfect\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: navigation: expected one of estimated, truth, got perfect"},
    {HEAD AGENT1 "tasks:\n  - {agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1, profile: cubic}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].goto.profile: expected one of trapezoidal, triangular, got cubic"},
    {HEAD "orbit: kepler\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: orbit: expected none or a mapping {model: cw, altitude_km}, got kepler"},
    {HEAD "orbit: {model: j2}\n" AGENT1, SCN_ESCHEMA,
     "scen.yaml:4: orbit.model: expected one of none, cw, got j2"},
    /* tasks */
    {HEAD AGENT1 "tasks:\n  - {agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n"
                 "  - {agent: 7, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n",
     SCN_ESCHEMA, "scen.yaml:8: tasks[1].agent: expected the id of an agent in agents, got 7"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, docking: {}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].docking: unknown key (expected one of t, agent, goto, ehs, magnet, capture, release, slot, dock)"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, dock: {}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].dock.port: required key missing"},
    /* EHS tasks (the valid ones are in ehs_tasks) */
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {j2_deg: 135, extend_m: 4.5, duration_s: 120}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].ehs.port: required key missing"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}\n"
          "tasks:\n"
          "  - t: 0\n"
          "    agent: 1\n"
          "    ehs: {port: 2, j2_deg: 135, duration_s: 120}\n",
     SCN_ESCHEMA, "scen.yaml:9: tasks[0].ehs.port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 2"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {id: 5, pose: [1, 0, 0, 0, 0, 0], ehs_ports: 0}\n"
          "tasks:\n"
          "  - {t: 0, agent: 1, ehs: {port: 3, j3_deg: 10, duration_s: 1}}\n"
          "  - {t: 0, agent: 5, ehs: {port: 0, j3_deg: 10, duration_s: 1}}\n",
     SCN_ESCHEMA, "scen.yaml:9: tasks[1].ehs.port: expected a port of agent 5 (it has ehs_ports: 0, no EHS), got 0"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 4, j2_deg: 135, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.port: expected a port from 0 to 3, got 4"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: -1, j2_deg: 135, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.port: expected a port from 0 to 3, got -1"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, extend_m: 5.2, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.extend_m: expected at most the reach 5.026 m, got 5.2"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, extend_m: 0.1, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.extend_m: expected at least the folded extension 0.19 m, got 0.1"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 200, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.j2_deg: expected a number from -170 to 170, got 200"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j3_deg: -180.5, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.j3_deg: expected a number from -180 to 180, got -180.5"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j3_deg: .inf, duration_s: 120}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.j3_deg: expected a finite number, got .inf"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 90, duration_s: 120, controller: lqr}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].ehs.controller: expected one of pid, gain-scheduled, mpc, got lqr"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, duration_s: 120, controller: pid}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs: expected at least one joint target (j2_deg, j3_deg or extend_m)"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 90}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.duration_s: required key missing"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 90, duration_s: 0}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.duration_s: expected a number > 0, got 0"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 90, duration_s: 1, tolerance_deg: -1}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].ehs.tolerance_deg: expected a number > 0, got -1"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: {port: 0, j1_deg: 90, duration_s: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs.j1_deg: unknown key (expected one of port, j2_deg, j3_deg, extend_m, duration_s, "
     "controller, tolerance_m, tolerance_deg)"},
    {HEAD AGENT1 "tasks:\n  - {t: 0, agent: 1, ehs: [0, 135]}\n", SCN_ESCHEMA,
     "scen.yaml:7: tasks[0].ehs: expected a mapping {port, j2_deg, j3_deg, extend_m, duration_s, ...}, got a sequence"},
    {HEAD AGENT1
     "tasks:\n"
     "  - t: 0\n"
     "    agent: 1\n"
     "    goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}\n"
     "    ehs: {port: 0, j2_deg: 90, duration_s: 1}\n",
     SCN_ESCHEMA,
     "scen.yaml:7: tasks[0]: expected one action key (goto, ehs, magnet, capture, release, slot or dock), got 2 (goto, ehs)"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], bus_passive: 3}\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[0].bus_passive: expected true or false, got 3"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}\n"
          "tasks:\n"
          "  - {t: 10, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n"
          "  - {t: 5, agent: 2, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n"
          "  - {t: 9.5, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}\n",
     SCN_ESCHEMA,
     "scen.yaml:10: tasks[2].t: expected t >= 10 (tasks[0], the previous task of agent 1), got 9.5"},
    {HEAD AGENT1 "tasks: {t: 0}\n", SCN_ESCHEMA, "scen.yaml:6: tasks: expected a sequence of tasks, got a mapping"},
    {HEAD AGENT1 "formation: {kind: hexagon-ring, rings: 2}\n", SCN_ESCHEMA,
     "scen.yaml:6: formation.rings: expected 1 for a hexagon-ring (rings is the honeycomb's), got 2"},
    {HEAD AGENT1 "success: {all_tasks_done: true, formation_complete: true}\n", SCN_ESCHEMA,
     "scen.yaml:6: success.formation_complete: unknown key (expected one of all_tasks_done)"},
    {HEAD AGENT1 "success: true\n", SCN_ESCHEMA,
     "scen.yaml:6: success: expected a mapping {all_tasks_done: true|false}, got true"},
    /* aliases resolve: the same agent twice is a duplicate id (at its anchor) */
    {HEAD "agents:\n  - &a {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - *a\n", SCN_ESCHEMA,
     "scen.yaml:5: agents[1].id: duplicate agent id 1 (also agents[0])"},
    /* a cycle through an alias is just a wrong type */
    {HEAD "agents: &a [*a]\n", SCN_ESCHEMA,
     "scen.yaml:4: agents[0]: expected a mapping {id, pose, ...}, got a sequence"},
    /* merge keys are not supported: "<<" is an unknown key */
    {HEAD "agents:\n  - &a {id: 1, pose: [0, 0, 0, 0, 0, 0]}\n  - {<<: *a, id: 2}\n", SCN_ESCHEMA,
     "scen.yaml:6: agents[1].<<: unknown key (expected one of id, pose, velocity, angular_velocity, "
     "ehs_ports, free_drift, bus_passive)"},
    /* a non-scalar key */
    {HEAD AGENT1 "? [a, b]\n: 1\n", SCN_ESCHEMA, "scen.yaml:6: (root): expected a plain key, got a sequence"},
    /* magnet, capture, release (the valid ones are in dock_tasks) */
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0, current_A: 2}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.current_A: expected a current from -1.6 to 1.6 A (the coil's i_max), got 2"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0, current_A: -1.6000001}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.current_A: expected a current from -1.6 to 1.6 A (the coil's i_max), got "
     "-1.6000001"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0, current_A: .nan}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.current_A: expected a finite number, got .nan"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {current_A: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.port: required key missing"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.current_A: required key missing"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0, current_A: 1, coil: 2}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.coil: unknown key (expected one of port, current_A)"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 1, current_A: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].magnet.port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 1"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {partner: 2}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.port: required key missing"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner: required key missing"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 2, capture: {port: 2, partner: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.port: expected a port of agent 2 (0..1, it has ehs_ports: 2), got 2"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0, partner: 9}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner: expected the id of an agent in agents, got 9"},
    /* the partner's own line, in a block mapping */
    {HEAD AGENTS2 "tasks:\n  - t: 0\n    agent: 1\n    capture:\n      port: 0\n      partner: 1\n", SCN_ESCHEMA,
     "scen.yaml:12: tasks[0].capture.partner: expected the id of another agent (not the task's own agent 1), got 1"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0, partner: 2, partner_port: 2}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner_port: expected a port of agent 2 (0..1, it has ehs_ports: 2), got 2"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0, partner: 2, partner_port: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner_port: expected a port of opposite polarity to port 0 (ports 0, 1 "
     "attract ports 2, 3; like ports repel), got 1"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 2, capture: {port: 1, partner: 3, partner_port: 0}}\n", SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.partner_port: expected a port of opposite polarity to port 1 (ports 0, 1 "
     "attract ports 2, 3; like ports repel), got 0"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 3, partner: 2, partner_port: 1}}\n"
                  "  - {t: 0, agent: 2, capture: {port: 0, partner: 3, partner_port: 2}}\n"
                  "  - {t: 1, agent: 3, capture: {port: 2, partner: 1, partner_port: 0}}\n"
                  "  - {t: 2, agent: 3, capture: {port: 2, partner: 3}}\n", SCN_ESCHEMA,
     "scen.yaml:12: tasks[3].capture.partner: expected the id of another agent (not the task's own agent 3), got 3"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0, partner: 2}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner: expected an agent with a port of opposite polarity to port 0 "
     "(ports 0, 1 attract ports 2, 3; agent 2 has ehs_ports: 2), got 2"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, capture: {port: 0, partner: 2, partner_port: 4}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].capture.partner_port: expected a port from 0 to 3, got 4"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 0, partner: 2, current_A: -1.3}}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.current_A: expected a current above the cancel current -1.2739 A (which "
     "leaves no magnet to capture with) and at most 1.6 A (the coil's i_max), got -1.3"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 0, partner: 2, current_A: 1.7}}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.current_A: expected a current above the cancel current -1.2739 A (which "
     "leaves no magnet to capture with) and at most 1.6 A (the coil's i_max), got 1.7"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 0, partner: 2, timeout_s: 0}}\n", SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.timeout_s: expected a number > 0, got 0"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 0, partner: 2, timeout_s: 1e8}}\n", SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.timeout_s: expected a number > 0 and <= 10000000, got 1e8"},
    {HEAD AGENTS3 "tasks:\n  - {t: 0, agent: 3, capture: {port: 0, partner: 2, speed: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:9: tasks[0].capture.speed: unknown key (expected one of port, partner, partner_port, current_A, "
     "timeout_s)"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, release: {timeout_s: 3}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].release.port: required key missing"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, release: {port: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].release.port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 1"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, release: {port: 0, timeout_s: -1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].release.timeout_s: expected a number > 0, got -1"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, release: {port: 0, current_A: 1}}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].release.current_A: unknown key (expected one of port, timeout_s)"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, release: [0]}\n", SCN_ESCHEMA,
     "scen.yaml:8: tasks[0].release: expected a mapping {port, timeout_s}, got a sequence"},
    {HEAD AGENTS2 "tasks:\n  - {t: 0, agent: 1, magnet: {port: 0, current_A: 1}, release: {port: 0}}\n",
     SCN_ESCHEMA,
     "scen.yaml:8: tasks[0]: expected one action key (goto, ehs, magnet, capture, release, slot or dock), got 2 (magnet, "
     "release)"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}\n"
          "tasks:\n  - {t: 0, agent: 1, release: {port: 0}}\n",
     SCN_ESCHEMA, "scen.yaml:7: tasks[0].release.port: expected a port of agent 1 (it has ehs_ports: 0, no EHS), got 0"},
};

static const err_case yaml_cases[] = {
    /* syntax errors: libyaml's problem and line */
    {"name: t\nseed: [1, 2\nduration_s: 10\n", SCN_ESYNTAX,
     "scen.yaml:3: yaml: did not find expected ',' or ']'"},
    {"name: t\nseed: 1\n  duration_s: 10\n", SCN_ESYNTAX,
     "scen.yaml:3: yaml: mapping values are not allowed in this context"},
    {HEAD "agents:\n\t- {id: 1}\n", SCN_ESYNTAX, "scen.yaml:5: yaml: found character that cannot start any token"},
    {HEAD "agents: *nothing\n", SCN_ESYNTAX, "scen.yaml:4: yaml: found undefined alias"},
    /* not a mapping at all */
    {"", SCN_ESCHEMA, "scen.yaml:1: (root): expected a mapping of scenario keys, got an empty document"},
    {"# only a comment\n", SCN_ESCHEMA,
     "scen.yaml:1: (root): expected a mapping of scenario keys, got an empty document"},
    {"hello\n", SCN_ESCHEMA, "scen.yaml:1: (root): expected a mapping of scenario keys, got hello"},
    {"- 1\n- 2\n", SCN_ESCHEMA, "scen.yaml:1: (root): expected a mapping of scenario keys, got a sequence"},
    /* a second document */
    {HEAD AGENT1 "---\nname: u\n", SCN_ESYNTAX, "scen.yaml:6: yaml: expected a single document, found a second one"},
    {HEAD AGENT1 "---\n", SCN_ESYNTAX, "scen.yaml:6: yaml: expected a single document, found a second one"},
    /* a newline inside a quoted key stays out of the one-line message */
    {HEAD AGENT1 "\"bad\\nkey\": 1\n", SCN_ESCHEMA,
     "scen.yaml:6: bad?key: unknown key (expected one of name, seed, duration_s, physics_hz, control_hz, "
     "command_latency_ticks, orbit, navigation, vehicle, timeouts, agents, tasks, formation, faults, "
     "success, dispersal, sensors)"},
};

static void check_cases(const err_case *cases, size_t n) {
  for (size_t i = 0; i < n; i++) {
    scn_scenario s;
    char err[SCN_ERR_LEN];
    memset(err, 'X', sizeof err);
    scn_err r = parse_str(&s, cases[i].yaml, err);
    if (r != cases[i].ret || strcmp(err, cases[i].err) != 0) {
      fprintf(stderr, "case %zu: got %d \"%s\"\n   expected %d \"%s\"\n", i, (int)r, err, (int)cases[i].ret,
              cases[i].err);
      sd_test_failed = 1;
    }
    /* On error the struct holds no memory and is safe to free. */
    SD_CHECK(s.agents == NULL && s.tasks == NULL && s.faults == NULL && s.n_agents == 0 && s.n_tasks == 0 &&
             s.n_faults == 0);
    scn_free(&s);
  }
}

static void errors_schema(void) { check_cases(schema_cases, sizeof schema_cases / sizeof schema_cases[0]); }

static void errors_yaml(void) { check_cases(yaml_cases, sizeof yaml_cases / sizeof yaml_cases[0]); }

static void errors_file(void) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = scn_load(&s, "no-such-dir/scen.yaml", err);
  SD_CHECK(r == SCN_EIO);
  SD_CHECK(strcmp(err, "no-such-dir/scen.yaml:0: file: cannot read (No such file or directory)") == 0);
  if (strcmp(err, "no-such-dir/scen.yaml:0: file: cannot read (No such file or directory)") != 0)
    fprintf(stderr, "got \"%s\"\n", err);
  scn_free(&s);

  r = scn_load(&s, SCN_SCENARIO_DIR, err);
  SD_CHECK(r == SCN_EIO);
  SD_CHECK(strcmp(err, SCN_SCENARIO_DIR ":0: file: cannot read (Is a directory)") == 0);
  scn_free(&s);

  /* Errors from a file name the file. */
  r = scn_load(&s, SCN_TEST_DATA_DIR "/bad-latency.yaml", err);
  SD_CHECK(r == SCN_ESCHEMA);
  SD_CHECK(strcmp(err, SCN_TEST_DATA_DIR "/bad-latency.yaml:6: command_latency_ticks: expected 0 or 1, got 2") == 0);
  if (r != SCN_ESCHEMA) fprintf(stderr, "got \"%s\"\n", err);
  scn_free(&s);

  SD_CHECK(strcmp(scn_strerror(SCN_OK), "ok") == 0);
  SD_CHECK(strlen(scn_strerror(SCN_EIO)) > 0 && strlen(scn_strerror(SCN_ESCHEMA)) > 0);
  SD_CHECK(strcmp(scn_strerror(-99), "unknown scenario error") == 0);
  SD_CHECK(strcmp(scn_strerror(SCN_ESYNTAX), "not valid YAML") == 0 && strcmp(scn_strerror(SCN_ENOMEM), "out of memory") == 0);
}

/* ---- faults: errors ------------------------------------------------------ */

/* lines 1-6 HEAD AGENTS2 (agent 1: port 0; agent 2: ports 0, 1), 7 `faults:`, 8 the entry */
#define FAULT1(entry) HEAD AGENTS2 "faults:\n  - " entry "\n"
#define FAULT_KEYS                                                                                 \
  "t, kind, agent, duration_s, name, restart_after_s, topic, rate, ticks, sensor, actuator, axis, " \
  "port, mode, value, inhibit_s"
#define E8 "scen.yaml:8: faults[0]."

static const err_case fault_cases[] = {
    /* the section and the entry */
    {HEAD AGENTS2 "faults: {t: 1}\n", SCN_ESCHEMA, "scen.yaml:7: faults: expected a sequence of faults, got a mapping"},
    {HEAD AGENTS2 "faults:\n  - [1, kill]\n", SCN_ESCHEMA,
     "scen.yaml:8: faults[0]: expected a mapping {t, kind, agent, ...}, got a sequence"},
    {FAULT1("{t: 1, kind: kill, agent: 1, colour: red}"), SCN_ESCHEMA,
     E8 "colour: unknown key (expected one of " FAULT_KEYS ")"},
    {FAULT1("{t: 1, kind: kill, agent: 1, t: 2}"), SCN_ESCHEMA, E8 "t: duplicate key"},
    /* kind */
    {FAULT1("{t: 1, kind: crash, agent: 1}"), SCN_ESCHEMA,
     E8 "kind: expected one of kill, hang, drop, delay, sensor, actuator, magnet, release, got crash"},
    {FAULT1("{t: 1, agent: 1}"), SCN_ESCHEMA, E8 "kind: required key missing"},
    /* a key of another kind */
    {FAULT1("{t: 1, kind: kill, agent: 1, rate: 0.5}"), SCN_ESCHEMA,
     E8 "rate: unknown key for kind kill (expected one of t, kind, agent, name, restart_after_s)"},
    {FAULT1("{t: 1, kind: kill, agent: 1, duration_s: 5}"), SCN_ESCHEMA,
     E8 "duration_s: unknown key for kind kill (expected one of t, kind, agent, name, restart_after_s)"},
    {FAULT1("{t: 1, kind: release, agent: 1, port: 0, duration_s: 5}"), SCN_ESCHEMA,
     E8 "duration_s: unknown key for kind release (expected one of t, kind, agent, name, port, inhibit_s)"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 0.5, ticks: 2}"), SCN_ESCHEMA,
     E8 "ticks: unknown key for kind drop (expected one of t, kind, agent, duration_s, name, topic, rate)"},
    {FAULT1("{t: 1, kind: hang, agent: 1, duration_s: 1, restart_after_s: 2}"), SCN_ESCHEMA,
     E8 "restart_after_s: unknown key for kind hang (expected one of t, kind, agent, duration_s, name)"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: dead, sensor: gnss}"), SCN_ESCHEMA,
     E8 "sensor: unknown key for kind magnet (expected one of t, kind, agent, duration_s, name, port, mode, value)"},
    /* common keys */
    {FAULT1("{kind: kill, agent: 1}"), SCN_ESCHEMA, E8 "t: required key missing"},
    {FAULT1("{t: 1, kind: kill}"), SCN_ESCHEMA, E8 "agent: required key missing"},
    {FAULT1("{t: -1, kind: kill, agent: 1}"), SCN_ESCHEMA, E8 "t: expected a number >= 0, got -1"},
    {FAULT1("{t: 10, kind: kill, agent: 1}"), SCN_ESCHEMA, E8 "t: expected a time before duration_s (10 s), got 10"},
    {FAULT1("{t: 9.95, kind: kill, agent: 1}"), SCN_ESCHEMA,
     E8 "t: expected a time whose first control tick comes before duration_s (10 s, tick 100), got 9.95 (tick 100)"},
    {FAULT1("{t: 1, kind: kill, agent: 9}"), SCN_ESCHEMA, E8 "agent: expected the id of an agent in agents, got 9"},
    {FAULT1("{t: 1, kind: kill, agent: 0}"), SCN_ESCHEMA, E8 "agent: expected an agent id (a positive integer), got 0"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 1, duration_s: 0}"), SCN_ESCHEMA,
     E8 "duration_s: expected a number > 0, got 0"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 1, duration_s: -2}"), SCN_ESCHEMA,
     E8 "duration_s: expected a number > 0, got -2"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 1, duration_s: 0.04}"), SCN_ESCHEMA,
     E8 "duration_s: expected at least one control tick (>= 0.05 s at control_hz 10), got 0.04"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 1, duration_s: 1e8}"), SCN_ESCHEMA,
     E8 "duration_s: expected a number > 0 and <= 10000000, got 1e8"},
    {FAULT1("{t: 1, kind: kill, agent: 1, name: \"\"}"), SCN_ESCHEMA,
     E8 "name: expected a text of 1 to 127 bytes without control characters, \" or \\, got \"\""},
    {FAULT1("{t: 1, kind: kill, agent: 1, name: 'say \"hi\"'}"), SCN_ESCHEMA,
     E8 "name: expected a text of 1 to 127 bytes without control characters, \" or \\, got \"say \"hi\"\""},
    {FAULT1("{t: 1, kind: kill, agent: 1, name: [a]}"), SCN_ESCHEMA,
     E8 "name: expected a text of 1 to 127 bytes without control characters, \" or \\, got a sequence"},
    /* kill, hang */
    {FAULT1("{t: 1, kind: kill, agent: 1, restart_after_s: 0}"), SCN_ESCHEMA,
     E8 "restart_after_s: expected a number > 0, got 0"},
    {FAULT1("{t: 1, kind: kill, agent: 1, restart_after_s: -5}"), SCN_ESCHEMA,
     E8 "restart_after_s: expected a number > 0, got -5"},
    {FAULT1("{t: 1, kind: kill, agent: 1, restart_after_s: 0.01}"), SCN_ESCHEMA,
     E8 "restart_after_s: expected at least one control tick (>= 0.05 s at control_hz 10), got 0.01"},
    {FAULT1("{t: 1, kind: hang, agent: 1}"), SCN_ESCHEMA, E8 "duration_s: required key missing"},
    /* drop, delay */
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 0}"), SCN_ESCHEMA,
     E8 "rate: expected a probability in (0, 1], got 0"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: 1.01}"), SCN_ESCHEMA,
     E8 "rate: expected a probability in (0, 1], got 1.01"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: command, rate: -0.5}"), SCN_ESCHEMA,
     E8 "rate: expected a probability in (0, 1], got -0.5"},
    {FAULT1("{t: 1, kind: drop, agent: 1, topic: status}"), SCN_ESCHEMA, E8 "rate: required key missing"},
    {FAULT1("{t: 1, kind: delay, agent: 1, ticks: 1}"), SCN_ESCHEMA, E8 "topic: required key missing"},
    {FAULT1("{t: 1, kind: delay, agent: 1, topic: link, ticks: 1}"), SCN_ESCHEMA,
     E8 "topic: expected one of command, sensors, status, got link"},
    {FAULT1("{t: 1, kind: delay, agent: 1, topic: command, ticks: 0}"), SCN_ESCHEMA,
     E8 "ticks: expected an integer from 1 to 100 (control ticks), got 0"},
    {FAULT1("{t: 1, kind: delay, agent: 1, topic: command, ticks: 101}"), SCN_ESCHEMA,
     E8 "ticks: expected an integer from 1 to 100 (control ticks), got 101"},
    {FAULT1("{t: 1, kind: delay, agent: 1, topic: command, ticks: 1.5}"), SCN_ESCHEMA,
     E8 "ticks: expected an integer from 1 to 100 (control ticks), got 1.5"},
    {FAULT1("{t: 1, kind: delay, agent: 1, topic: command}"), SCN_ESCHEMA, E8 "ticks: required key missing"},
    /* sensor */
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: lidar, mode: dropout}"), SCN_ESCHEMA,
     E8 "sensor: expected one of gnss, gyro, star_tracker, vision, magnetometer, latches, got lidar"},
    /* the encoders: their model's output is not on the wire */
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: encoders, port: 0, mode: stuck}"), SCN_ESCHEMA,
     E8 "sensor: expected gnss, gyro, star_tracker, vision, magnetometer or latches (an encoder fault would change "
        "nothing: Sensors carries the joint states, not the encoder model's output), got encoders"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: 'encoders', mode: bias, value: [0.01, 0, 0]}"), SCN_ESCHEMA,
     E8 "sensor: expected gnss, gyro, star_tracker, vision, magnetometer or latches (an encoder fault would change "
        "nothing: Sensors carries the joint states, not the encoder model's output), got encoders"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, port: 0, mode: dropout}"), SCN_ESCHEMA, E8 "sensor: required key missing"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss}"), SCN_ESCHEMA, E8 "mode: required key missing"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gyro, value: 1}"), SCN_ESCHEMA, E8 "mode: required key missing"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss, mode: drift}"), SCN_ESCHEMA,
     E8 "mode: expected one of bias, noise, stuck, dropout, got drift"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss, port: 0, mode: dropout}"), SCN_ESCHEMA,
     E8 "port: expected no port for sensor gnss (only latches have ports)"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: magnetometer, port: 0, mode: stuck}"), SCN_ESCHEMA,
     E8 "port: expected no port for sensor magnetometer (only latches have ports)"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: latches, mode: stuck}"), SCN_ESCHEMA,
     E8 "port: required key missing"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: latches, port: 1, mode: stuck}"), SCN_ESCHEMA,
     E8 "port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 1"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: latches, port: 0, mode: bias, value: [1, 0, 0]}"), SCN_ESCHEMA,
     E8 "mode: expected stuck or dropout for latches (a switch has no bias or noise), got bias"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: latches, port: 0, mode: noise, value: 2}"), SCN_ESCHEMA,
     E8 "mode: expected stuck or dropout for latches (a switch has no bias or noise), got noise"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss, mode: bias}"), SCN_ESCHEMA, E8 "value: required key missing"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: 1}"), SCN_ESCHEMA,
     E8 "value: expected a sequence of 3 numbers, got 1"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [1, 2]}"), SCN_ESCHEMA,
     E8 "value: expected a sequence of 3 numbers, got 2"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: vision, mode: bias, value: [1, .inf, 0]}"), SCN_ESCHEMA,
     E8 "value[1]: expected a finite number, got .inf"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gyro, mode: noise, value: -1}"), SCN_ESCHEMA,
     E8 "value: expected a number >= 0, got -1"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gyro, mode: noise, value: [1, 1, 1]}"), SCN_ESCHEMA,
     E8 "value: expected a number >= 0, got a sequence"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gyro, mode: stuck, value: 1}"), SCN_ESCHEMA,
     E8 "value: expected no value for mode stuck (only bias and noise take one)"},
    {FAULT1("{t: 1, kind: sensor, agent: 1, sensor: gyro, mode: dropout, value: 1}"), SCN_ESCHEMA,
     E8 "value: expected no value for mode dropout (only bias and noise take one)"},
    /* navigation may come after faults: the check waits for the whole document */
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: sensor, agent: 1, sensor: star_tracker, mode: dropout}\n"
                  "navigation: truth\n",
     SCN_ESCHEMA,
     E8 "sensor: expected magnetometer or latches under navigation: truth (line 9; the agents get the "
        "truth in place of gnss, gyro, star_tracker and vision), got star_tracker"},
    {HEAD "navigation: truth\n" AGENTS2 "faults:\n  - {t: 1, kind: sensor, agent: 1, sensor: gnss, mode: stuck}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[0].sensor: expected magnetometer or latches under navigation: truth (line 4; "
     "the agents get the truth in place of gnss, gyro, star_tracker and vision), got gnss"},
    /* a sensor turned off: after the faults in the file */
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: sensor, agent: 2, sensor: latches, port: 1, mode: stuck}\n"
                  "sensors: {latches: {enabled: 0}}\n",
     SCN_ESCHEMA,
     E8 "sensor: expected an enabled sensor (sensors.latches.enabled is 0: a fault would change nothing), got "
        "latches"},
    /* refused whatever the sensors say: the reason is the wire, not the switch */
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: sensor, agent: 2, sensor: encoders, port: 1, mode: stuck}\n"
                  "sensors: {encoders: {enabled: 1}}\n",
     SCN_ESCHEMA,
     E8 "sensor: expected gnss, gyro, star_tracker, vision, magnetometer or latches (an encoder fault would change "
        "nothing: Sensors carries the joint states, not the encoder model's output), got encoders"},
    /* actuator */
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: jet, axis: x, mode: dead}"), SCN_ESCHEMA,
     E8 "actuator: expected one of thruster, wheel, ehs_j1, ehs_j2, ehs_j3, got jet"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, axis: x, mode: dead}"), SCN_ESCHEMA, E8 "actuator: required key missing"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: ehs_j1, axis: x, port: 0, mode: dead}"), SCN_ESCHEMA,
     E8 "axis: expected no axis for actuator ehs_j1 (an EHS joint is chosen by port)"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: thruster, axis: x, port: 0, mode: dead}"), SCN_ESCHEMA,
     E8 "port: expected no port for actuator thruster (a bus actuator is chosen by axis)"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, mode: dead}"), SCN_ESCHEMA, E8 "axis: required key missing"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: ehs_j2, mode: dead}"), SCN_ESCHEMA, E8 "port: required key missing"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: ehs_j2, port: 1, mode: dead}"), SCN_ESCHEMA,
     E8 "port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 1"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: w, mode: dead}"), SCN_ESCHEMA,
     E8 "axis: expected one of x, y, z, got w"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: x, mode: weak, value: 0.5}"), SCN_ESCHEMA,
     E8 "mode: expected one of dead, stuck, got weak"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: x, mode: dead, value: 0.1}"), SCN_ESCHEMA,
     E8 "value: expected no value for mode dead (only stuck takes one)"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: x, mode: stuck}"), SCN_ESCHEMA,
     E8 "value: required key missing"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: thruster, axis: x, mode: stuck, value: 0.2}"), SCN_ESCHEMA,
     E8 "value: expected a force from -0.1 to 0.1 N (vehicle.thrust_max_N), got 0.2"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: x, mode: stuck, value: -0.25}"), SCN_ESCHEMA,
     E8 "value: expected a torque from -0.2 to 0.2 N m (vehicle.torque_max_Nm), got -0.25"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: ehs_j1, port: 0, mode: stuck, value: 21}"), SCN_ESCHEMA,
     E8 "value: expected a force from -20 to 20 N (vehicle.j1_force_limit_N), got 21"},
    /* the limit is the scenario's vehicle's, not the default */
    {HEAD "vehicle: {joint_torque_limit_Nm: 0.1}\n" AGENTS2
          "faults:\n  - {t: 1, kind: actuator, agent: 1, actuator: ehs_j3, port: 0, mode: stuck, value: 0.15}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[0].value: expected a torque from -0.1 to 0.1 N m (vehicle.joint_torque_limit_Nm), got 0.15"},
    {FAULT1("{t: 1, kind: actuator, agent: 1, actuator: wheel, axis: x, mode: stuck, value: .nan}"), SCN_ESCHEMA,
     E8 "value: expected a finite number, got .nan"},
    /* magnet */
    {FAULT1("{t: 1, kind: magnet, agent: 1, mode: dead}"), SCN_ESCHEMA, E8 "port: required key missing"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 1, mode: dead}"), SCN_ESCHEMA,
     E8 "port: expected a port of agent 1 (0..0, it has ehs_ports: 1), got 1"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 4, mode: dead}"), SCN_ESCHEMA,
     E8 "port: expected a port from 0 to 3, got 4"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: stuck}"), SCN_ESCHEMA,
     E8 "mode: expected one of dead, weak, stuck_on, got stuck"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: weak}"), SCN_ESCHEMA, E8 "value: required key missing"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: weak, value: 1.5}"), SCN_ESCHEMA,
     E8 "value: expected a factor from 0 to 1, got 1.5"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: weak, value: -0.1}"), SCN_ESCHEMA,
     E8 "value: expected a number >= 0, got -0.1"},
    {FAULT1("{t: 1, kind: magnet, agent: 1, port: 0, mode: stuck_on, value: 1}"), SCN_ESCHEMA,
     E8 "value: expected no value for mode stuck_on (only weak takes one)"},
    /* release */
    {FAULT1("{t: 1, kind: release, agent: 1}"), SCN_ESCHEMA, E8 "port: required key missing"},
    {FAULT1("{t: 1, kind: release, agent: 1, port: 0, inhibit_s: -1}"), SCN_ESCHEMA,
     E8 "inhibit_s: expected a number >= 0, got -1"},
    {HEAD "agents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}\nfaults:\n"
          "  - {t: 1, kind: release, agent: 1, port: 0}\n",
     SCN_ESCHEMA, "scen.yaml:7: faults[0].port: expected a port of agent 1 (it has ehs_ports: 0, no EHS), got 0"},
    /* overlaps: the later entry in the file is named, at its t */
    {HEAD AGENTS2 "faults:\n  - {t: 0, kind: drop, agent: 1, topic: command, rate: 0.5, duration_s: 3}\n"
                  "  - {t: 2.9, kind: drop, agent: 1, topic: command, rate: 1}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (drop of agent 1 on topic command, ticks [0, 30)), "
     "got ticks [29, end)"},
    /* "until the end" reaches a later fault, whatever the file order */
    {HEAD AGENTS2 "faults:\n  - {t: 5, kind: sensor, agent: 2, sensor: gnss, mode: bias, value: [1, 0, 0], duration_s: 1}\n"
                  "  - {t: 1, kind: sensor, agent: 2, sensor: gnss, mode: dropout}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (sensor of agent 2 on sensor gnss, ticks [50, 60)), "
     "got ticks [10, end)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: sensor, agent: 2, sensor: latches, port: 1, mode: stuck, duration_s: 1}\n"
                  "  - {t: 1.5, kind: sensor, agent: 2, sensor: latches, port: 1, mode: dropout}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (sensor of agent 2 on sensor latches port 1, "
     "ticks [10, 20)), got ticks [15, end)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: actuator, agent: 2, actuator: thruster, axis: z, mode: dead}\n"
                  "  - {t: 2, kind: actuator, agent: 2, actuator: thruster, axis: z, mode: stuck, value: 0}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (actuator of agent 2 on actuator thruster axis z, "
     "ticks [10, end)), got ticks [20, end)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: actuator, agent: 2, actuator: ehs_j1, port: 1, mode: dead}\n"
                  "  - {t: 2, kind: actuator, agent: 2, actuator: ehs_j1, port: 1, mode: dead}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (actuator of agent 2 on actuator ehs_j1 port 1, "
     "ticks [10, end)), got ticks [20, end)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: magnet, agent: 2, port: 1, mode: dead, duration_s: 2}\n"
                  "  - {t: 0, kind: magnet, agent: 2, port: 1, mode: stuck_on, duration_s: 1.05}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (magnet of agent 2 on port 1, ticks [10, 30)), "
     "got ticks [0, 11)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: release, agent: 1, port: 0}\n"
                  "  - {t: 5, kind: release, agent: 1, port: 0}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (release of agent 1 on port 0, ticks [10, 110)), "
     "got ticks [50, 150)"},
    /* a release holds its port for one tick at least */
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: release, agent: 2, port: 1, inhibit_s: 0}\n"
                  "  - {t: 1, kind: release, agent: 2, port: 1, inhibit_s: 0}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (release of agent 2 on port 1, ticks [10, 11)), "
     "got ticks [10, 11)"},
    /* kill and hang act on one process */
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: kill, agent: 2, restart_after_s: 3}\n"
                  "  - {t: 3.9, kind: hang, agent: 2, duration_s: 1}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (kill of agent 2 on its process (kill or hang), "
     "ticks [10, 41)), got ticks [39, 50)"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: kill, agent: 2, restart_after_s: 3}\n"
                  "  - {t: 4, kind: hang, agent: 2, duration_s: 1}\n", /* on the held restart tick */
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (kill of agent 2 on its process (kill or hang), "
     "ticks [10, 41)), got ticks [40, 51)"},
    {HEAD AGENTS2 "faults:\n  - {t: 9, kind: kill, agent: 2, restart_after_s: 1}\n",
     SCN_ESCHEMA,
     "scen.yaml:8: faults[0].restart_after_s: expected the agent back before duration_s (10 s, tick 100), got tick "
     "100 (leave restart_after_s out: killed for good)"},
    {HEAD AGENTS2 "faults:\n  - {t: 5, kind: hang, agent: 2, duration_s: 6}\n",
     SCN_ESCHEMA,
     "scen.yaml:8: faults[0].duration_s: expected the agent back before duration_s (10 s, tick 100), got tick 110"},
    {HEAD AGENTS2 "faults:\n  - {t: 5, kind: drop, agent: 2, topic: status, rate: 1}\nnavigation: truth\n",
     SCN_ESCHEMA,
     "scen.yaml:8: faults[0].topic: expected command or sensors (no inter-satellite link: navigation truth and no "
     "formation, so no status is relayed), got status"},
    {HEAD AGENTS2 "faults:\n  - {t: 1, kind: kill, agent: 2}\n  - {t: 9, kind: kill, agent: 2, restart_after_s: 0.5}\n",
     SCN_ESCHEMA,
     "scen.yaml:9: faults[1].t: expected no overlap with faults[0] (kill of agent 2 on its process (kill or hang), "
     "ticks [10, end)), got ticks [90, 96)"},
};

static void errors_faults(void) { check_cases(fault_cases, sizeof fault_cases / sizeof fault_cases[0]); }

/* More than SCN_MAX_FAULTS entries. */
static void faults_too_many(void) {
  const size_t n = SCN_MAX_FAULTS + 1;
  char *text = malloc(64 * n + 256);
  SD_CHECK(text != NULL);
  if (text == NULL) return;
  size_t k = (size_t)sprintf(text, HEAD AGENT1 "faults:\n");
  for (size_t i = 0; i < n; i++) k += (size_t)sprintf(text + k, "  - {t: 1, kind: kill, agent: 1}\n");
  scn_scenario s;
  char err[SCN_ERR_LEN];
  SD_CHECK(scn_parse(&s, text, k, ORIGIN, err) == SCN_ESCHEMA);
  SD_CHECK(!strcmp(err, "scen.yaml:7: faults: expected at most 256 faults, got 257"));
  if (strcmp(err, "scen.yaml:7: faults: expected at most 256 faults, got 257") != 0) fprintf(stderr, "got \"%s\"\n", err);
  SD_CHECK(s.faults == NULL && s.n_faults == 0);
  free(text);
}

/* Never crash, always one line: every prefix of a valid scenario, every
 * single-byte mutation of it, odd bytes, deep nesting. */
static void one_input(const char *text, size_t len) {
  scn_scenario s;
  char err[SCN_ERR_LEN];
  scn_err r = scn_parse(&s, text, len, ORIGIN, err);
  if (r == SCN_OK) {
    SD_CHECK(s.n_agents > 0);
    char *e = scn_emit(&s);
    SD_CHECK(e != NULL);
    free(e);
  } else {
    SD_CHECK(strncmp(err, ORIGIN ":", strlen(ORIGIN ":")) == 0);
    SD_CHECK(strchr(err, '\n') == NULL && strchr(err, '\r') == NULL);
    SD_CHECK(strlen(err) < SCN_ERR_LEN);
  }
  scn_free(&s);
}

static void mutate_all(const char *text) {
  size_t n = strlen(text);
  char *buf = malloc(n + 1);
  SD_CHECK(buf != NULL);
  if (buf == NULL) return;
  for (size_t len = 0; len <= n; len++) one_input(text, len);
  static const char repl[] = {' ', '\n', '\t', ':', '-', '[', ']', '{', '}', ',', '"', '\'', '&', '*',
                              '!', '#', '0', 'x', '\0', '\x7f', '\xff', '?', '|', '>', '%', '@'};
  for (size_t i = 0; i < n; i++) {
    for (size_t k = 0; k < sizeof repl; k++) {
      memcpy(buf, text, n + 1);
      buf[i] = repl[k];
      one_input(buf, n);
    }
  }
  free(buf);
}

static void robust(void) {
  mutate_all(full_yaml);
  mutate_all(ehs_yaml);
  mutate_all(dock_yaml);

  /* Deep nesting. */
  size_t depth = 20000;
  char *deep = malloc(2 * depth + 32);
  SD_CHECK(deep != NULL);
  if (deep != NULL) {
    size_t k = 0;
    k += (size_t)sprintf(deep, "agents: ");
    for (size_t i = 0; i < depth; i++) deep[k++] = '[';
    for (size_t i = 0; i < depth; i++) deep[k++] = ']';
    deep[k] = '\0';
    one_input(deep, k);
    free(deep);
  }
  /* Many aliases of one anchor (no expansion blow-up), NUL bytes, NULL text. */
#define ONE(lit) one_input((lit), sizeof(lit) - 1)
  ONE("a: &x [1, 2]\nb: [*x, *x, *x, *x, *x, *x, *x, *x]\n");
  ONE("name: t\0\nseed: 1\n");
  one_input(NULL, 0);
  ONE("\xef\xbb\xbfname: bom\nseed: 1\nduration_s: 1\nagents: [{id: 1, pose: [0,0,0,0,0,0]}]\n");
  ONE("%YAML 1.1\n---\nname: v\nseed: 1\nduration_s: 1\nagents: [{id: 1, pose: [0,0,0,0,0,0]}]\n");
#undef ONE
}

/* The same over a scenario with every fault kind and key (its own case: the
 * mutations of one document take seconds). */
static void robust_faults(void) { mutate_all(faults_yaml); }

/* ---- mass properties ------------------------------------------------------ */

static const double bus_m = 27.7, ehs_m = 2.41;
static const double ba = 0.2463, bb = 0.2463, bc = 0.454;      /* bus edges x y z */
static const double ea = 0.200, eb = 0.12251, ec = 0.44454;     /* EHS box edges x y z */

static void mass_bus_only(void) {
  veh_params v;
  double m, com[3], I[3][3];
  scn_vehicle_defaults(&v);
  veh_mass_properties(&v, 0, &m, com, I);
  SD_CHECK_NEAR(m, 27.7, 1e-12);
  for (int k = 0; k < 3; k++) SD_CHECK_NEAR(com[k], 0.0, 1e-15);
  SD_CHECK_NEAR(I[0][0], bus_m / 12.0 * (bb * bb + bc * bc), 1e-12);
  SD_CHECK_NEAR(I[1][1], bus_m / 12.0 * (ba * ba + bc * bc), 1e-12);
  SD_CHECK_NEAR(I[2][2], bus_m / 12.0 * (ba * ba + bb * bb), 1e-12);
  SD_CHECK_NEAR(I[0][0], 0.615816451083333, 1e-12); /* 27.7/12 (0.2463^2 + 0.454^2) */
  SD_CHECK_NEAR(I[2][2], 0.2800640355, 1e-12);      /* 27.7/12 (2 * 0.2463^2) */
  for (int r = 0; r < 3; r++)
    for (int k = 0; k < 3; k++)
      if (r != k) SD_CHECK(I[r][k] == 0.0);
}

static void ehs_box_centres(void) {
  veh_params v;
  double c[3];
  scn_vehicle_defaults(&v);
  const double cx = 0.12315 + 0.100, cy = 0.061255;
  const double want[4][2] = {{cx, cy}, {cx, -cy}, {-cx, cy}, {-cx, -cy}};
  for (int p = 0; p < 4; p++) {
    veh_ehs_box_centre(&v, p, c);
    SD_CHECK_NEAR(c[0], want[p][0], 1e-15);
    SD_CHECK_NEAR(c[1], want[p][1], 1e-15);
    SD_CHECK(c[2] == 0.0);
  }
  /* From the struct, not literals. */
  v.bus_size_m[0] = 1.0;
  v.ehs_box_m[0] = 0.5;
  v.ehs_box_m[1] = 0.3;
  veh_ehs_box_centre(&v, 3, c);
  SD_CHECK_NEAR(c[0], -0.75, 1e-15);
  SD_CHECK_NEAR(c[1], -0.15, 1e-15);
}

static void mass_one_ehs(void) {
  veh_params v;
  double m, com[3], I[3][3];
  scn_vehicle_defaults(&v);
  veh_mass_properties(&v, 1, &m, com, I);

  const double M = bus_m + ehs_m; /* 30.11 */
  const double px = 0.22315, py = 0.061255; /* port 0 centre */
  const double cx = ehs_m * px / M, cy = ehs_m * py / M;
  SD_CHECK_NEAR(m, 30.11, 1e-12);
  SD_CHECK_NEAR(com[0], 2.41 * 0.22315 / 30.11, 1e-15);
  SD_CHECK_NEAR(com[1], 2.41 * 0.061255 / 30.11, 1e-15);
  SD_CHECK_NEAR(com[2], 0.0, 1e-15);

  /* Parallel-axis theorem, written out: bus at d_b = -com, EHS at d_e = p - com.
   * I_xx = sum I_own,xx + m (dy^2 + dz^2); I_xy = -sum m dx dy. */
  const double dbx = -cx, dby = -cy;
  const double dex = px - cx, dey = py - cy;
  const double Ixx = bus_m / 12.0 * (bb * bb + bc * bc) + bus_m * (dby * dby) +
                     ehs_m / 12.0 * (eb * eb + ec * ec) + ehs_m * (dey * dey);
  const double Iyy = bus_m / 12.0 * (ba * ba + bc * bc) + bus_m * (dbx * dbx) +
                     ehs_m / 12.0 * (ea * ea + ec * ec) + ehs_m * (dex * dex);
  const double Izz = bus_m / 12.0 * (ba * ba + bb * bb) + bus_m * (dbx * dbx + dby * dby) +
                     ehs_m / 12.0 * (ea * ea + eb * eb) + ehs_m * (dex * dex + dey * dey);
  const double Ixy = -(bus_m * dbx * dby + ehs_m * dex * dey);
  SD_CHECK_NEAR(I[0][0], Ixx, 1e-12);
  SD_CHECK_NEAR(I[1][1], Iyy, 1e-12);
  SD_CHECK_NEAR(I[2][2], Izz, 1e-12);
  SD_CHECK_NEAR(I[0][1], Ixy, 1e-12);
  SD_CHECK_NEAR(I[1][0], Ixy, 1e-12);
  /* Reduced-mass form: I_xy = -mu px py, mu = m_b m_e / M; negative, as both
   * the bus and the box sit on the (-,-) / (+,+) diagonal about the COM. */
  SD_CHECK_NEAR(Ixy, -(bus_m * ehs_m / M) * px * py, 1e-15);
  SD_CHECK(I[0][1] < -1e-3);
  SD_CHECK_NEAR(I[0][2], 0.0, 1e-15);
  SD_CHECK_NEAR(I[1][2], 0.0, 1e-15);
  SD_CHECK_NEAR(I[2][0], 0.0, 1e-15);
  SD_CHECK_NEAR(I[2][1], 0.0, 1e-15);
}

static void mass_four_ehs(void) {
  veh_params v;
  double m, com[3], I[3][3];
  scn_vehicle_defaults(&v);
  veh_mass_properties(&v, 4, &m, com, I);
  SD_CHECK_NEAR(m, 27.7 + 4 * 2.41, 1e-12);
  for (int k = 0; k < 3; k++) SD_CHECK_NEAR(com[k], 0.0, 1e-15);
  const double px = 0.22315, py = 0.061255;
  SD_CHECK_NEAR(I[0][0], bus_m / 12.0 * (bb * bb + bc * bc) + 4 * (ehs_m / 12.0 * (eb * eb + ec * ec) + ehs_m * py * py),
                1e-12);
  SD_CHECK_NEAR(I[1][1], bus_m / 12.0 * (ba * ba + bc * bc) + 4 * (ehs_m / 12.0 * (ea * ea + ec * ec) + ehs_m * px * px),
                1e-12);
  SD_CHECK_NEAR(I[2][2],
                bus_m / 12.0 * (ba * ba + bb * bb) +
                    4 * (ehs_m / 12.0 * (ea * ea + eb * eb) + ehs_m * (px * px + py * py)),
                1e-12);
  for (int r = 0; r < 3; r++)
    for (int k = 0; k < 3; k++)
      if (r != k) SD_CHECK_NEAR(I[r][k], 0.0, 1e-15);

  /* Two EHS on +x (ports 0, 1): COM on the x axis, Ixy cancels. */
  veh_mass_properties(&v, 2, &m, com, I);
  SD_CHECK_NEAR(com[0], 2 * ehs_m * px / (bus_m + 2 * ehs_m), 1e-15);
  SD_CHECK_NEAR(com[1], 0.0, 1e-15);
  SD_CHECK_NEAR(I[0][1], 0.0, 1e-15);
  /* Symmetric tensor for three (no symmetry left in y). */
  veh_mass_properties(&v, 3, &m, com, I);
  SD_CHECK(I[0][1] == I[1][0] && I[0][2] == I[2][0] && I[1][2] == I[2][1]);
  SD_CHECK(fabs(I[0][1]) > 1e-4);
}

SD_TEST_MAIN(SD_CASE(full_scenario), SD_CASE(defaults), SD_CASE(ehs_tasks), SD_CASE(dock_tasks),
             SD_CASE(coil_constants), SD_CASE(formation_keys), SD_CASE(formation_spares_keys), SD_CASE(dispersal_resolved),
             SD_CASE(role_tasks), SD_CASE(round_trip), SD_CASE(faults_kinds), SD_CASE(faults_edges),
             SD_CASE(faults_ticks), SD_CASE(faults_spawned), SD_CASE(faults_round_trip), SD_CASE(errors_faults),
             SD_CASE(faults_too_many),
             SD_CASE(paper_trajectory), SD_CASE(paper_ehs_deploy),
             SD_CASE(errors_schema), SD_CASE(errors_yaml), SD_CASE(errors_file), SD_CASE_T(robust, 90),
             SD_CASE_T(robust_faults, 90),
             SD_CASE(mass_bus_only), SD_CASE(ehs_box_centres), SD_CASE(mass_one_ehs), SD_CASE(mass_four_ehs))
