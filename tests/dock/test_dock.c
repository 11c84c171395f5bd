/* Capture, breakaway, release and collision decisions (world/dock.h), and
 * the magnets pulling two end effectors into a capture in the physics
 * (world/phys.h + model/magnet/magnet.h): the tolerances decide, from both sides. */
#include "dock.h"
#include "magnet.h"
#include "phys.h"
#include "sd_test.h"

#include <math.h>
#include <string.h>

/* Two facing tips: a at the origin pointing +x, b at (d, dy, 0) pointing
 * -x (turned by ang about z), b moving at v along -x. Polarity: a is a +x
 * port (+1), b a -x port (-1), permanent magnets only. */
static void facing(double d, double dy, double ang, double v, dock_tip *a, dock_tip *b) {
  memset(a, 0, sizeof *a);
  memset(b, 0, sizeof *b);
  mag_coil_params cp;
  mag_coil_default(&cp);
  a->agent = 1;
  a->port = 0;
  a->u_W[0] = 1.0;
  a->m_Am2 = mag_coil_moment(&cp, +1, 0.0);
  a->m_perm_Am2 = cp.m_perm_Am2;
  b->agent = 2;
  b->port = 2;
  b->p_W[0] = d;
  b->p_W[1] = dy;
  b->u_W[0] = -cos(ang);
  b->u_W[1] = -sin(ang);
  b->v_W[0] = -v;
  b->m_Am2 = mag_coil_moment(&cp, -1, 0.0);
  b->m_perm_Am2 = cp.m_perm_Am2;
}

static void force_on_b(const dock_tip *a, const dock_tip *b, double F[3]) {
  mag_params mp;
  mag_default_params(&mp);
  mag_tip ta = {a->agent, {0}, {0}, a->m_Am2}, tb = {b->agent, {0}, {0}, b->m_Am2};
  memcpy(ta.p_W, a->p_W, sizeof ta.p_W);
  memcpy(ta.u_W, a->u_W, sizeof ta.u_W);
  memcpy(tb.p_W, b->p_W, sizeof tb.p_W);
  memcpy(tb.u_W, b->u_W, sizeof tb.u_W);
  double ta_t[3], tb_t[3];
  SD_CHECK(mag_pair_wrench(&mp, &ta, &tb, F, ta_t, tb_t) == 0);
}

/* Inside every tolerance: capture; each tolerance crossed alone: none. */
static void capture_tolerances(void) {
  dock_params p;
  dock_default_params(&p);
  SD_CHECK(dock_params_validate(&p, NULL) == 0);
  dock_tip a, b;
  dock_check c;
  double F[3];
  facing(0.005, 0.008, 10 * M_PI / 180, 0.02, &a, &b); /* 9.4 mm, 10 deg, 2 cm/s */
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 1);
  printf("inside: %.4f m, %.1f deg, %.3f m/s, attract %d -> capture\n", c.dist_m,
         c.angle_rad * 180 / M_PI, c.speed_mps, c.attract);
  facing(0.012, 0.012, 0.0, 0.0, &a, &b); /* 17 mm > 15 mm */
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0);
  facing(0.005, 0.0, 25 * M_PI / 180, 0.0, &a, &b); /* 25 deg > 20 */
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0);
  facing(0.005, 0.0, 0.0, 0.08, &a, &b); /* 8 cm/s > 5 */
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0);
  /* same polarity (b a +x port too): the magnets repel, no capture */
  facing(0.005, 0.0, 0.0, 0.0, &a, &b);
  b.m_Am2 = -b.m_Am2;
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0 && c.attract == 0);
  /* the same cubesat's own tips never capture */
  facing(0.005, 0.0, 0.0, 0.0, &a, &b);
  b.agent = 1;
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0);
}

/* Breakaway at the holding limit; release when either magnet is cancelled
 * (the coil at mag_coil_cancel_current_A), not when it is only weakened. */
static void breakaway_and_release(void) {
  dock_params p;
  dock_default_params(&p);
  double slip = 0.0;
  SD_CHECK(dock_breakaway(&p, 0.5 * p.hold_N, 0.005, &slip) == 0 && slip == 0.0);
  /* one step at the limit (a capture's impulse) is carried */
  SD_CHECK(dock_breakaway(&p, p.hold_N, 0.005, &slip) == 0);
  SD_CHECK(dock_breakaway(&p, 0.9 * p.hold_N, 0.005, &slip) == 0 && slip == 0.0);
  /* slip_s at the limit breaks it, at any step */
  int steps = 0;
  while (!dock_breakaway(&p, 1.2 * p.hold_N, 0.001, &slip)) steps++;
  SD_CHECK(steps + 1 == 50);
  mag_coil_params cp;
  mag_coil_default(&cp);
  dock_tip a, b;
  facing(0.0, 0.0, 0.0, 0.0, &a, &b);
  SD_CHECK(dock_released(&p, &a, &b) == 0);
  b.m_Am2 = mag_coil_moment(&cp, -1, 0.5 * mag_coil_cancel_current_A(&cp));
  SD_CHECK(dock_released(&p, &a, &b) == 0);
  b.m_Am2 = mag_coil_moment(&cp, -1, mag_coil_cancel_current_A(&cp));
  printf("cancel current %.4f A leaves %.3g A m^2\n", mag_coil_cancel_current_A(&cp), b.m_Am2);
  SD_CHECK(dock_released(&p, &a, &b) == 1);
}

/* A touch between attracting tips close together is a capture in
 * progress, one with a cancelled magnet a release; farther apart, or
 * repelling, it is a collision. */
static void capture_contact_zone(void) {
  dock_params p;
  dock_default_params(&p);
  dock_tip a, b;
  double F[3];
  facing(0.05, 0.0, 0.0, 0.0, &a, &b);
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture_contact(&p, &a, &b, F) == 1);
  facing(0.2, 0.0, 0.0, 0.0, &a, &b);
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture_contact(&p, &a, &b, F) == 0);
  facing(0.05, 0.0, 0.0, 0.0, &a, &b);
  b.m_Am2 = -b.m_Am2;
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture_contact(&p, &a, &b, F) == 0);
  /* a release in progress: b's magnet cancelled, the tips part */
  mag_coil_params cp;
  mag_coil_default(&cp);
  facing(0.002, 0.0, 0.0, 0.0, &a, &b);
  b.m_Am2 = mag_coil_moment(&cp, -1, mag_coil_cancel_current_A(&cp));
  force_on_b(&a, &b, F);
  SD_CHECK(dock_capture_contact(&p, &a, &b, F) == 1);
  /* and no capture again right after: the cancelled magnet does not hold */
  dock_check c;
  SD_CHECK(dock_capture(&p, &a, &b, F, &c) == 0);
}

static void params_validate(void) {
  dock_params p;
  dock_default_params(&p);
  const char *bad = NULL;
  p.capture_zone_m = 0.5 * p.capture_dist_m;
  SD_CHECK(dock_params_validate(&p, &bad) == -1 && bad && !strcmp(bad, "capture_zone_m"));
  dock_default_params(&p);
  p.hold_N = NAN;
  SD_CHECK(dock_params_validate(&p, &bad) == -1 && !strcmp(bad, "hold_N"));
}

SD_TEST_MAIN(SD_CASE(capture_tolerances), SD_CASE(breakaway_and_release),
             SD_CASE(capture_contact_zone), SD_CASE(params_validate))
