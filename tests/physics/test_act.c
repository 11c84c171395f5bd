/* test_act.c — the actuator models without Bullet: world/act.h (thrusters,
 * reaction wheels, accounting) and world/ehs_act.h (the EHS drives: limits,
 * friction, power) against closed forms and hand values.  The cases that
 * need the multibody (wheel_momentum, ehs_act_brake) are in test_phys_body.c
 * and test_phys_ehs.c.
 */
#include "ehs_act.h"
#include "ehs_geom.h"
#include "physics_test.h"

static const double k_q_identity[4] = {1, 0, 0, 0};

static const double k_w_zero[3] = {0, 0, 0};

static void act_saturation(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* within limits: passed through, not saturated */
  act_cmd c = {{0.05, -0.1, 0.0}, {0.2, -0.1, 0.0}};
  act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
  for (int i = 0; i < 3; i++) {
    SD_CHECK(o.force_B[i] == c.force_B[i]);
    SD_CHECK(o.torque_B[i] == c.torque_B[i]);
  }
  SD_CHECK(o.saturated == 0 && s.saturated_s == 0.0);
  /* beyond: per axis, sign kept, other axes untouched */
  act_cmd c2 = {{0.3, -0.5, 0.02}, {-0.9, 0.05, 0.21}};
  act_step(&s, &p, &c2, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.force_B[0] == 0.1 && o.force_B[1] == -0.1 && o.force_B[2] == 0.02);
  SD_CHECK(o.torque_B[0] == -0.2 && o.torque_B[1] == 0.05 && o.torque_B[2] == 0.2);
  SD_CHECK(o.saturated == 1);
  SD_CHECK_NEAR(s.saturated_s, DT, 1e-18);
  SD_CHECK(s.max_force_B[0] == 0.1 && s.max_force_B[1] == 0.1 && s.max_force_B[2] == 0.02);
  SD_CHECK(s.max_torque_B[0] == 0.2 && s.max_torque_B[1] == 0.1 && s.max_torque_B[2] == 0.2);
  /* a single saturated thrust axis counts */
  act_cmd c3 = {{0.0, 0.0, -0.10001}, {0, 0, 0}};
  act_step(&s, &p, &c3, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.saturated == 1 && o.force_B[2] == -0.1);
  SD_CHECK_NEAR(s.saturated_s, 2 * DT, 1e-18);
}

static void act_wheel_capacity(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* dh/dt = -tau_bus: +0.2 N m on the bus drives h_x toward -capacity at
   * 0.2 N m s per second; 0.5 N m s is reached after 2.5 s = 500 steps. */
  act_cmd c = {{0, 0, 0}, {0.2, -0.05, 0.0}};
  int first_cut = -1;
  double applied_x = 0.0; /* \int tau_x dt */
  for (int k = 0; k < 800; k++) {
    act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
    applied_x += o.torque_B[0] * DT;
    if (o.torque_B[0] != 0.2 && first_cut < 0) first_cut = k;
    SD_CHECK(fabs(s.h_B[0]) <= p.wheel_capacity_Nms);
    SD_CHECK(o.torque_B[1] == -0.05); /* y: 0.25 N m s at 5 s, never cut */
  }
  printf("wheel: capacity reached at step %d, h_x = %.17g, h_y = %.17g\n", first_cut, s.h_B[0],
         s.h_B[1]);
  SD_CHECK(s.h_B[0] == -p.wheel_capacity_Nms); /* exactly at capacity */
  SD_CHECK(first_cut >= 499 && first_cut <= 500);
  SD_CHECK(o.torque_B[0] == 0.0 && o.saturated == 1);
  /* bus received exactly what the wheel absorbed */
  SD_CHECK_NEAR(applied_x, p.wheel_capacity_Nms, 1e-12);
  SD_CHECK_NEAR(s.h_B[1], 0.05 * 800 * DT, 1e-12);
  /* torque that unloads the wheel is always delivered */
  act_cmd c2 = {{0, 0, 0}, {-0.2, 0, 0}};
  act_step(&s, &p, &c2, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.torque_B[0] == -0.2 && o.saturated == 0);
  SD_CHECK_NEAR(s.h_B[0], -p.wheel_capacity_Nms + 0.2 * DT, 1e-15);
  /* gyro coupling -w x h */
  const double wb[3] = {0.1, -0.2, 0.3};
  act_cmd c0 = {{0, 0, 0}, {0, 0, 0}};
  act_step(&s, &p, &c0, k_q_identity, wb, DT, &o);
  double g[3];
  t_cross(wb, s.h_B, g);
  for (int i = 0; i < 3; i++) SD_CHECK_NEAR(o.gyro_B[i], -g[i], 1e-18);
}

static void act_accounting(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  /* q_LB: 90 deg about LVLH z, so body x -> LVLH y, body y -> LVLH -x. */
  const double z[3] = {0, 0, 1};
  double q[4];
  t_quat_axis_angle(z, K_PI / 2.0, q);
  const act_cmd c = {{0.06, -0.08, 0.0}, {0, 0, 0}}; /* |F| = 0.1 N */
  const int n = 1000;                              /* 5 s */
  for (int k = 0; k < n; k++) act_step(&s, &p, &c, q, k_w_zero, DT, &o);
  const double T = n * DT;
  printf("accounting: impulse_L %.17g %.17g %.17g, dv %.17g, prop %.17g\n", s.impulse_L[0],
         s.impulse_L[1], s.impulse_L[2], s.delta_v_mps, s.propellant_kg);
  SD_CHECK_NEAR(s.impulse_L[0], 0.08 * T, 1e-12);
  SD_CHECK_NEAR(s.impulse_L[1], 0.06 * T, 1e-12);
  SD_CHECK_NEAR(s.impulse_L[2], 0.0, 1e-12);
  SD_CHECK_NEAR(s.max_force_L[0], 0.08, 1e-15);
  SD_CHECK_NEAR(s.max_force_L[1], 0.06, 1e-15);
  SD_CHECK(s.max_force_B[0] == 0.06 && s.max_force_B[1] == 0.08);
  SD_CHECK_NEAR(s.delta_v_mps, 0.1 * T / p.mass_kg, 1e-12);
  /* propellant: flow of the body-axis thrusters, sum |F_i| / (Isp g0) */
  SD_CHECK_NEAR(s.propellant_kg, (0.06 + 0.08) * T / (p.isp_s * ACT_G0), 1e-14);
  SD_CHECK(s.saturated_s == 0.0);
  /* a 45 deg yaw spreads body x over LVLH x and y: impulses add in |.| */
  act_reset(&s);
  t_quat_axis_angle(z, K_PI / 4.0, q);
  const act_cmd cx = {{0.1, 0.0, 0.0}, {0, 0, 0}};
  for (int k = 0; k < n; k++) act_step(&s, &p, &cx, q, k_w_zero, DT, &o);
  SD_CHECK_NEAR(s.impulse_L[0], 0.1 * T / sqrt(2.0), 1e-12);
  SD_CHECK_NEAR(s.impulse_L[1], 0.1 * T / sqrt(2.0), 1e-12);
  SD_CHECK_NEAR(s.propellant_kg, 0.1 * T / (p.isp_s * ACT_G0), 1e-14);
  /* saturated time: 1 s of over-limit commands among 5 s */
  act_reset(&s);
  for (int k = 0; k < n; k++) {
    /* h_x: -0.2 after the saturated second, then back to +0.2: never at capacity */
    act_cmd ck = {{0.0, 0.0, 0.0}, {k < 200 ? 0.5 : -0.1, 0.0, 0.0}};
    act_step(&s, &p, &ck, q, k_w_zero, DT, &o);
  }
  SD_CHECK_NEAR(s.saturated_s, 200 * DT, 1e-12);
}

static void act_validation(void) {
  const act_params p = bus_params();
  char why[128];
  act_cmd c = {{0, 0, 0}, {0, 0, 0}};
  SD_CHECK(act_validate(&p, &c, why, sizeof why) == 0 && why[0] == '\0');
  /* 10x limit: exactly and just below accepted, just above refused */
  const double fl = 10.0 * p.thrust_max_N, tl = 10.0 * p.torque_max_Nm;
  for (int i = 0; i < 3; i++) {
    act_cmd ok = c, bad = c;
    ok.force_B[i] = -fl;
    SD_CHECK(act_validate(&p, &ok, why, sizeof why) == 0);
    ok.force_B[i] = nextafter(fl, 0.0);
    SD_CHECK(act_validate(&p, &ok, why, sizeof why) == 0);
    bad.force_B[i] = nextafter(fl, 2.0 * fl);
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "force_B[") != NULL && strstr(why, "exceeds 10x limit 0.1") != NULL);
    SD_CHECK(strstr(why, "= 1.0000000000000002 N") != NULL); /* the hair above 10x shows */
    bad = c;
    bad.torque_B[i] = -nextafter(tl, 2.0 * tl);
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "torque_B[") != NULL);
    bad = c;
    bad.torque_B[i] = NAN;
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    char expect[32];
    snprintf(expect, sizeof expect, "torque_B[%d] is NaN", i);
    SD_CHECK(strcmp(why, expect) == 0);
    bad = c;
    bad.force_B[i] = -INFINITY;
    SD_CHECK(act_validate(&p, &bad, why, sizeof why) != 0);
    SD_CHECK(strstr(why, "inf") != NULL);
  }
  act_cmd big = c;
  big.torque_B[2] = 3.0;
  SD_CHECK(act_validate(&p, &big, why, sizeof why) != 0);
  printf("reason: %s\n", why);
  SD_CHECK(strcmp(why, "torque_B[2] = 3 N m exceeds 10x limit 0.2") == 0);
  /* a short buffer is truncated, never overrun */
  char tiny[8];
  SD_CHECK(act_validate(&p, &big, tiny, sizeof tiny) != 0 && strlen(tiny) == 7);
  SD_CHECK(act_validate(&p, &big, NULL, 0) != 0);
  /* every legal command: 1e5 random commands within +-10x pass */
  unsigned long long x = 88172645463325252ULL; /* xorshift64 */
  for (int k = 0; k < 100000; k++) {
    act_cmd r;
    for (int i = 0; i < 6; i++) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      const double u = (double)(x >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0; /* [-1, 1) */
      if (i < 3)
        r.force_B[i] = u * fl;
      else
        r.torque_B[i - 3] = u * tl;
    }
    SD_CHECK(act_validate(&p, &r, why, sizeof why) == 0);
  }
}

static ehs_act_joint joint_at(double x, double xd, double q2d, double q3d) {
  ehs_act_joint j = {0.0, 0.0, x, q3d, q2d, xd};
  return j;
}

static void ehs_act_saturation(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  const ehs_act_joint j = joint_at(2.0, 0.0, 0.0, 0.0);
  ehs_act_cmd c = {0, 15.0, -0.1, 0.2};
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  SD_CHECK(o.f_y_N == 15.0 && o.tau2_Nm == -0.1 && o.tau3_Nm == 0.2 && o.saturated == 0);
  double y;
  SD_CHECK(ehs_y_of_x(&p.geom, 2.0, &y) == 0);
  SD_CHECK_NEAR(o.f_x_N, 15.0 / ehs_dxdy(&p.geom, y), 1e-12);
  ehs_act_cmd c2 = {0, -35.0, 0.5, -0.21};
  ehs_act_step(&s, &p, &c2, &j, DT, &o);
  SD_CHECK(o.f_y_N == -20.0 && o.tau2_Nm == 0.2 && o.tau3_Nm == -0.2 && o.saturated == 1);
  SD_CHECK_NEAR(o.f_x_N, -20.0 / ehs_dxdy(&p.geom, y), 1e-12);
  SD_CHECK_NEAR(s.saturated_s, DT, 1e-18);
  char why[96];
  ehs_act_cmd v2[2] = {{0, 20.0, 0.2, -0.2}, {0, 0.0, -2.0, 0.0}};
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) == 0);
  v2[1].tau2_Nm = -2.0000001;
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) != 0 && strstr(why, "ehs[1].tau2_Nm") != NULL);
  v2[1].tau2_Nm = 0.0;
  v2[0].f_y_N = NAN;
  SD_CHECK(ehs_act_validate(&p, v2, 2, why, sizeof why) != 0 && strcmp(why, "ehs[0].f_y_N is NaN") == 0);
  ehs_act_cmd c3 = {0, NAN, 0.0, 0.0};
  ehs_act_step(&s, &p, &c3, &j, DT, &o);
  SD_CHECK(o.f_y_N == 0.0);
  /* the bar's authority: 20 N gives F_x = 20/|dx/dy|, tiny folded, large deployed */
  const ehs_act_joint jf = joint_at(ehs_x_folded(&p.geom), 0, 0, 0),
                      jd = joint_at(ehs_reach(&p.geom), 0, 0, 0);
  ehs_act_cmd cf = {0, -20.0, 0, 0};
  ehs_act_step(&s, &p, &cf, &jf, DT, &o);
  const double fx_f = o.f_x_N;
  ehs_act_step(&s, &p, &cf, &jd, DT, &o);
  printf("ehs_act: -20 N bar force gives F_x %.4g N folded, %.4g N deployed\n", fx_f, o.f_x_N);
  SD_CHECK(fx_f > 0.0 && fx_f < 0.05 && o.f_x_N > 3.0); /* -F_y (bar inward) extends */
}

static void ehs_act_friction_power(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  double max_err = 0.0;
  for (int i = 0; i < 50; i++) {
    const double x = 0.2 + 4.8 * i / 49.0, xd = 0.3 * sin(1.0 + i), q2d = 0.2 * cos(i), q3d = -0.1;
    const ehs_act_joint j = joint_at(x, xd, q2d, q3d);
    const ehs_act_cmd c = {0, 0.0, 0.0, 0.0};
    ehs_act_step(&s, &p, &c, &j, DT, &o);
    double y;
    SD_CHECK(ehs_y_of_x(&p.geom, x, &y) == 0);
    const double yd = xd / ehs_dxdy(&p.geom, y);
    /* friction power on the extension = on the bar: -c_y y_dot^2 */
    const double P_x = o.f_x_N * xd, P_y = -p.c_y * yd * yd;
    max_err = fmax(max_err, fabs(P_x - P_y) / fmax(fabs(P_y), 1e-300));
    SD_CHECK(P_x <= 0.0);
    SD_CHECK_NEAR(o.tau2_total_Nm, -0.01 * q2d, 1e-15);
    SD_CHECK_NEAR(o.tau3_total_Nm, -0.01 * q3d, 1e-15);
    SD_CHECK(o.power_W == 0.0); /* no drive effort: no drive power */
  }
  printf("ehs_act friction: max rel |F_x xd - (-c_y yd^2)| %.3g\n", max_err);
  SD_CHECK(max_err <= 1e-12);
}

static void ehs_act_accounting(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s;
  ehs_act_reset(&s);
  ehs_act_out o;
  const double x = 2.5, xd = 0.1, q2d = 0.3, q3d = -0.2;
  double y;
  SD_CHECK(ehs_y_of_x(&p.geom, x, &y) == 0);
  const double yd = xd / ehs_dxdy(&p.geom, y);
  const ehs_act_joint j = joint_at(x, xd, q2d, q3d);
  /* 1 s driving, 1 s with the opposite (negative-power) effort, 0.5 s over the limit */
  double E = 0.0, Pmax = 0.0;
  for (int k = 0; k < 500; k++) {
    ehs_act_cmd c;
    if (k < 200)
      c = (ehs_act_cmd){0, 4.0, 0.1, -0.05};
    else if (k < 400)
      c = (ehs_act_cmd){0, -4.0, -0.1, 0.05};
    else
      c = (ehs_act_cmd){0, 25.0, 0.3, 0.0};
    ehs_act_step(&s, &p, &c, &j, DT, &o);
    const double fy = k < 200 ? 4.0 : (k < 400 ? -4.0 : 20.0);
    const double t2 = k < 200 ? 0.1 : (k < 400 ? -0.1 : 0.2), t3 = k < 200 ? -0.05 : (k < 400 ? 0.05 : 0.0);
    const double P = fy * yd + t2 * q2d + t3 * q3d;
    SD_CHECK_NEAR(o.power_W, P, 1e-15);
    E += fabs(P) * DT;
    Pmax = fmax(Pmax, fabs(P));
  }
  printf("ehs_act accounting: max F_y %.3g, tau2 %.3g, tau3 %.3g, max P %.6g W, E %.6g J, "
         "saturated %.3g s\n",
         s.max_f_y_N, s.max_tau2_Nm, s.max_tau3_Nm, s.max_power_W, s.energy_J, s.saturated_s);
  SD_CHECK(s.max_f_y_N == 20.0 && s.max_tau2_Nm == 0.2 && s.max_tau3_Nm == 0.05);
  SD_CHECK_NEAR(s.max_power_W, Pmax, 1e-15);
  SD_CHECK_NEAR(s.energy_J, E, 1e-12);
  /* hand value: 2 s at |4 yd + 0.1*0.3 + 0.05*0.2| and 0.5 s at |20 yd + 0.06| */
  const double E_hand = 2.0 * fabs(4.0 * yd + 0.04) + 0.5 * fabs(20.0 * yd + 0.06);
  SD_CHECK_NEAR(s.energy_J, E_hand, 1e-10);
  SD_CHECK_NEAR(s.saturated_s, 100 * DT, 1e-12);
}

/* A dead thruster axis outputs nothing while commanded (the others as
 * commanded), and the propellant counts what is output; a stuck one holds
 * its value whatever is commanded, beyond its limit clamped and counted
 * saturated; cleared, the command again. */
static void act_fault_thrusters(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  SD_CHECK(act_set_fault(&s, ACT_THRUSTER, 1, ACT_FAULT_DEAD, 0.0) == 0);
  const act_cmd c = {{0.05, 0.08, -0.03}, {0, 0, 0}};
  const int n = 200;
  for (int k = 0; k < n; k++) {
    act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
    SD_CHECK(o.force_B[0] == 0.05 && o.force_B[1] == 0.0 && o.force_B[2] == -0.03 && o.saturated == 0);
  }
  const double flow = (0.05 + 0.03) * n * DT / (p.isp_s * ACT_G0);
  printf("thruster y dead: force (%g, %g, %g) N commanded (0.05, 0.08, -0.03); propellant %.6g kg = %.6g\n",
         o.force_B[0], o.force_B[1], o.force_B[2], s.propellant_kg, flow);
  SD_CHECK_NEAR(s.propellant_kg, flow, 1e-12 * flow);
  SD_CHECK(s.max_force_B[1] == 0.0 && s.impulse_L[1] == 0.0);
  /* stuck at 0.06 N on x whatever is commanded (nothing, or the opposite) */
  act_reset(&s);
  SD_CHECK(act_set_fault(&s, ACT_THRUSTER, 0, ACT_FAULT_STUCK, 0.06) == 0);
  const act_cmd c0 = {{0, 0, 0}, {0, 0, 0}}, cn = {{-0.1, 0, 0}, {0, 0, 0}};
  for (int k = 0; k < n; k++) {
    act_step(&s, &p, k % 2 ? &c0 : &cn, k_q_identity, k_w_zero, DT, &o);
    SD_CHECK(o.force_B[0] == 0.06 && o.saturated == 0);
  }
  SD_CHECK_NEAR(s.propellant_kg, 0.06 * n * DT / (p.isp_s * ACT_G0), 1e-15);
  SD_CHECK_NEAR(s.delta_v_mps, 0.06 / p.mass_kg * n * DT, 1e-12);
  /* beyond the limit: held at the limit, saturated */
  SD_CHECK(act_set_fault(&s, ACT_THRUSTER, 0, ACT_FAULT_STUCK, -0.5) == 0);
  act_step(&s, &p, &c0, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.force_B[0] == -0.1 && o.saturated == 1);
  /* cleared */
  SD_CHECK(act_set_fault(&s, ACT_THRUSTER, 0, ACT_FAULT_OK, 0.0) == 0);
  act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(o.force_B[0] == 0.05 && o.force_B[1] == 0.08);
  /* bad arguments */
  SD_CHECK(act_set_fault(&s, 2, 0, ACT_FAULT_DEAD, 0.0) < 0 && act_set_fault(&s, ACT_WHEEL, 3, 1, 0.0) < 0);
  SD_CHECK(act_set_fault(&s, ACT_WHEEL, 0, 3, 0.0) < 0 && act_set_fault(&s, ACT_WHEEL, 0, 2, NAN) < 0);
}

/* A stuck wheel holds its torque on the bus whatever is commanded, and its
 * momentum integrates it (dh/dt = -tau) until capacity stops it; a dead
 * wheel gives no torque and keeps its momentum. */
static void act_fault_wheels(void) {
  const act_params p = bus_params();
  act_state s;
  act_reset(&s);
  act_out o;
  const double tau = 0.05;
  SD_CHECK(act_set_fault(&s, ACT_WHEEL, 2, ACT_FAULT_STUCK, tau) == 0);
  const act_cmd c = {{0, 0, 0}, {0.01, 0.0, -0.2}};
  int k = 0, cut_at = -1;
  for (; k < 1200; k++) {
    act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
    if (o.torque_B[2] != tau && cut_at < 0) cut_at = k;
    if (cut_at < 0) SD_CHECK_NEAR(s.h_B[2], -tau * (k + 1) * DT, 1e-12);
    SD_CHECK(o.torque_B[0] == 0.01);
  }
  /* 0.5 N m s at 0.05 N m: 10 s, step 2000 > 1200: never cut */
  printf("wheel z stuck at %.3g N m (commanded -0.2): h_z %.6g N m s after %.1f s (= -tau t %.6g)\n", tau,
         s.h_B[2], k * DT, -tau * k * DT);
  SD_CHECK(cut_at < 0 && s.max_torque_B[2] == tau);
  /* run on to capacity: the torque is cut there, the wheel at -capacity */
  for (; k < 2200; k++) act_step(&s, &p, &c, k_q_identity, k_w_zero, DT, &o);
  SD_CHECK(s.h_B[2] == -p.wheel_capacity_Nms && o.torque_B[2] == 0.0 && o.saturated == 1);
  /* dead: no torque, momentum kept */
  const double h0 = s.h_B[2];
  SD_CHECK(act_set_fault(&s, ACT_WHEEL, 2, ACT_FAULT_DEAD, 0.0) == 0);
  const act_cmd cu = {{0, 0, 0}, {0, 0, -0.1}}; /* would unload */
  for (int j = 0; j < 100; j++) {
    act_step(&s, &p, &cu, k_q_identity, k_w_zero, DT, &o);
    SD_CHECK(o.torque_B[2] == 0.0 && s.h_B[2] == h0);
  }
}

/* EHS drives: a dead one gives no effort, commanded or braked (the joint
 * is free but for its friction); a stuck one holds its value whatever is
 * commanded, braked included; the other drives of the port unaffected. */
static void ehs_act_fault_drives(void) {
  ehs_act_params p;
  ehs_act_default_params(&p, 20.0, 0.2, DT);
  ehs_act_state s, t;
  ehs_act_reset(&s);
  ehs_act_reset(&t); /* a fault-free twin */
  ehs_act_out o, ot;
  const ehs_act_joint j = joint_at(2.0, 0.01, 0.05, -0.03);
  SD_CHECK(ehs_act_set_fault(&s, EHS_DRIVE_J2, ACT_FAULT_DEAD, 0.0) == 0);
  SD_CHECK(ehs_act_faulted(&s) && !ehs_act_faulted(&t));
  const ehs_act_cmd c = {0, 5.0, 0.1, -0.1}, cb = {1, 0, 0, 0};
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  ehs_act_step(&t, &p, &c, &j, DT, &ot);
  SD_CHECK(o.tau2_Nm == 0.0 && o.tau2_total_Nm == -p.c_q * j.q2d && o.f_y_N == 5.0 && o.tau3_Nm == -0.1);
  ehs_act_step(&s, &p, &cb, &j, DT, &o);
  ehs_act_step(&t, &p, &cb, &j, DT, &ot);
  printf("J2 dead, braked: tau2 %g (twin's brake %.4g), tau3 %.4g = twin's %.4g\n", o.tau2_Nm, ot.tau2_Nm,
         o.tau3_Nm, ot.tau3_Nm);
  SD_CHECK(o.tau2_Nm == 0.0 && ot.tau2_Nm != 0.0 && o.tau3_Nm == ot.tau3_Nm && o.f_y_N == ot.f_y_N);
  /* J1 stuck at -3 N: commanded and braked alike */
  ehs_act_reset(&s);
  SD_CHECK(ehs_act_set_fault(&s, EHS_DRIVE_J1, ACT_FAULT_STUCK, -3.0) == 0);
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  SD_CHECK(o.f_y_N == -3.0 && o.tau2_Nm == 0.1);
  ehs_act_step(&s, &p, &cb, &j, DT, &o);
  SD_CHECK(o.f_y_N == -3.0);
  double y;
  SD_CHECK(ehs_y_of_x(&p.geom, 2.0, &y) == 0);
  SD_CHECK(s.max_f_y_N == 3.0);
  /* J3 stuck beyond its limit: held at the limit, saturated */
  SD_CHECK(ehs_act_set_fault(&s, EHS_DRIVE_J3, ACT_FAULT_STUCK, 1.0) == 0);
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  SD_CHECK(o.tau3_Nm == 0.2 && o.saturated == 1);
  SD_CHECK(ehs_act_set_fault(&s, 3, ACT_FAULT_DEAD, 0.0) < 0 && ehs_act_set_fault(&s, 0, 3, 0.0) < 0);
  /* cleared: a fault-free drive again */
  SD_CHECK(ehs_act_set_fault(&s, EHS_DRIVE_J1, ACT_FAULT_OK, 0.0) == 0 &&
           ehs_act_set_fault(&s, EHS_DRIVE_J3, ACT_FAULT_OK, 0.0) == 0 && !ehs_act_faulted(&s));
  ehs_act_step(&s, &p, &c, &j, DT, &o);
  SD_CHECK(o.f_y_N == 5.0 && o.tau3_Nm == -0.1);
}

SD_TEST_MAIN(SD_CASE(act_saturation), SD_CASE(act_wheel_capacity), SD_CASE(act_accounting),
             SD_CASE(act_validation), SD_CASE(ehs_act_saturation), SD_CASE(ehs_act_friction_power),
             SD_CASE(ehs_act_accounting), SD_CASE(act_fault_thrusters), SD_CASE(act_fault_wheels),
             SD_CASE(ehs_act_fault_drives))
