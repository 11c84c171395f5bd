/* test_phys_contact.c — world/phys.h's latches and contacts: a latched pair
 * moves as one and keeps its momentum, a latch slips beyond its hold force,
 * a loop of latches stays stable, end effectors touch and do not pass
 * through each other.
 */
#include "phys_fixture.h"

/* Two cubesats, A's port 0 (+x face) facing B's port 2 (-x face), both
 * booms out to 2 m; B placed so that the tips touch face to face. */
static phys_world *facing_pair(double gap_m, double vy_B) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(1, 1), b = ehs_bus_spec(3, 1);
  a.ehs[0].x = 2.0;
  b.ehs[2].x = 2.0;
  /* tip of A at C_A + (x - x_f/2) d, d = +x; B's at C_B - (x - x_f/2) x */
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  const double tipA = a.ehs[0].C_B[0] + reach, tipB = b.ehs[2].C_B[0] - reach;
  b.r[0] = tipA - tipB + gap_m;
  b.v[1] = vy_B;
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  return w;
}

/* Latched: the pair moves as one; total momentum is kept through the latch
 * (the group projection), the tips stay where they were latched (no snap,
 * no drift), and the latch reports the load of stopping B's sideways drift
 * relative to A. */
static void latch_rigid_and_conserving(void) {
  phys_world *w = facing_pair(0.0, 0.002);
  phys_ehs_state ea, eb;
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
  printf("tips at latch: |dA-B| %.3g m\n", t_dist(ea.tip_W, eb.tip_W));
  SD_CHECK(t_dist(ea.tip_W, eb.tip_W) <= 1e-9);
  const int id = phys_latch(w, 0, 0, 1, 2, 50.0);
  SD_CHECK(id >= 0);
  SD_CHECK(phys_latch(w, 0, 0, 1, 2, 50.0) == PHYS_ESTATE); /* a port holds one latch */
  SD_CHECK(phys_freeze(w, 0) == PHYS_ESTATE);
  double P0[3], H0[3], pa[3], La[3], pb[3], Lb[3];
  pair_momentum(w, 2, P0, H0);
  SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
  SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
  double max_gap = 0.0, max_load = 0.0, max_dp = 0.0, max_dH = 0.0;
  for (int k = 0; k < (int)(20.0 * HZ); k++) {
    /* internal efforts on A's boom and a push on B: the latch carries them */
    SD_CHECK(phys_set_ehs_effort(w, 0, 0, 0.0, 0.01 * sin(0.5 * k * DT), 0.0) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F = 0, Mm = 0;
    SD_CHECK(phys_latch_load(w, id, &F, &Mm) == PHYS_OK);
    max_load = fmax(max_load, F);
    SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
    SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
    max_gap = fmax(max_gap, t_dist(ea.tip_W, eb.tip_W));
    double P[3], H[3];
    pair_momentum(w, 2, P, H);
    for (int i = 0; i < 3; i++) {
      max_dp = fmax(max_dp, fabs(P[i] - P0[i]));
      max_dH = fmax(max_dH, fabs(H[i] - H0[i]));
    }
  }
  phys_body_state sa, sb;
  SD_CHECK(phys_get_state(w, 0, &sa) == PHYS_OK);
  SD_CHECK(phys_get_state(w, 1, &sb) == PHYS_OK);
  printf("latched 20 s: tip gap max %.3g m, total |dp| max %.3g kg m/s, |dH_O| max %.3g kg m^2/s, "
         "latch load max %.3g N; v_y A %.5f B %.5f m/s (B started at 0.002)\n",
         max_gap, max_dp, max_dH, max_load, sa.v_com[1], sb.v_com[1]);
  SD_CHECK(max_gap <= 1e-4);  /* rigid to Bullet's constraint error */
  SD_CHECK(max_dp <= 1e-12);  /* momentum kept through the latch */
  SD_CHECK(max_dH <= 1e-12);  /* and angular momentum about a fixed point */
  SD_CHECK(max_load > 1e-4);  /* it carried the sideways momentum exchange */
  SD_CHECK(phys_unlatch(w, id) == PHYS_OK);
  SD_CHECK(phys_unlatch(w, id) == PHYS_EINVAL);
  SD_CHECK(phys_latch_load(w, id, NULL, NULL) == PHYS_EINVAL);
  phys_destroy(w);
}

/* A closed loop of latches: A's ports 0 and 1 (+x face) latched to B's
 * ports 2 and 3 (-x face), both booms at 2 m -- two parallel paths between
 * the buses, so the second latch closes a loop (as the ring's last latch
 * does).  All joints held, and a +-0.05 N m J2 torque inside the loop on
 * A's booms for 30 s: the latches hold the tips together, the loop stays
 * bounded (the constraint loop neither drifts nor pumps energy in), and
 * the pair keeps its momentum. */
static void latch_loop_stable(void) {
  phys_world *w = NULL;
  SD_CHECK(phys_create(&w, DT, 10) == PHYS_OK);
  SD_CHECK(phys_set_contacts(w, 1) == PHYS_OK);
  phys_body_spec a = ehs_bus_spec(2, 1), b = ehs_bus_spec(4, 1);
  for (int k = 0; k < 2; k++) a.ehs[k].x = 2.0;
  for (int k = 2; k < 4; k++) b.ehs[k].x = 2.0;
  const double reach = 2.0 - 0.5 * a.ehs[0].x_folded;
  b.r[0] = a.ehs[0].C_B[0] + reach - (b.ehs[2].C_B[0] - reach);
  SD_CHECK(phys_add_body(w, &a) == 0);
  SD_CHECK(phys_add_body(w, &b) == 1);
  const int l0 = phys_latch(w, 0, 0, 1, 2, 20.0), l1 = phys_latch(w, 0, 1, 1, 3, 20.0);
  SD_CHECK(l0 >= 0 && l1 >= 0);
  double P0[3], H0[3];
  pair_momentum(w, 2, P0, H0);
  double max_gap = 0.0, max_dp = 0.0, max_dH = 0.0, max_w = 0.0, max_load = 0.0;
  /* every joint of the four booms held by a stiff PD about where it was
   * latched (what brakes or the hold impedance do), A's J2 also driven:
   * a closed structure, not a mechanism */
  phys_ehs_state q0[2][4];
  for (int bd = 0; bd < 2; bd++)
    for (int j = 0; j < 2; j++) SD_CHECK(phys_get_ehs_state(w, (size_t)bd, bd * 2 + j, &q0[bd][j]) == PHYS_OK);
  for (int k = 0; k < (int)(30.0 * HZ); k++) {
    const double tau = 0.05 * sin(0.3 * k * DT);
    for (int bd = 0; bd < 2; bd++)
      for (int j = 0; j < 2; j++) {
        phys_ehs_state e;
        const int port = bd * 2 + j;
        SD_CHECK(phys_get_ehs_state(w, (size_t)bd, port, &e) == PHYS_OK);
        const phys_ehs_state *r = &q0[bd][j];
        const double t3 = -2.0 * (e.q3 - r->q3) - 1.0 * e.q3d;
        double t2 = -2.0 * (e.q2 - r->q2) - 1.0 * e.q2d;
        const double fx = -200.0 * (e.x - r->x) - 40.0 * e.xd;
        if (bd == 0) t2 += j == 0 ? tau : -tau;
        SD_CHECK(phys_set_ehs_effort(w, (size_t)bd, port, t3, t2, fx) == PHYS_OK);
      }
    SD_CHECK(phys_step(w) == PHYS_OK);
    for (int j = 0; j < 2; j++) {
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_state(w, 0, j, &ea) == PHYS_OK);
      SD_CHECK(phys_get_ehs_state(w, 1, 2 + j, &eb) == PHYS_OK);
      max_gap = fmax(max_gap, t_dist(ea.tip_W, eb.tip_W));
      max_w = fmax(max_w, fabs(ea.q2d));
      double F = 0;
      SD_CHECK(phys_latch_load(w, j ? l1 : l0, &F, NULL) == PHYS_OK);
      max_load = fmax(max_load, F);
    }
    double P[3], H[3];
    pair_momentum(w, 2, P, H);
    for (int i = 0; i < 3; i++) {
      max_dp = fmax(max_dp, fabs(P[i] - P0[i]));
      max_dH = fmax(max_dH, fabs(H[i] - H0[i]));
    }
  }
  printf("loop of two latches, 30 s of +-0.05 N m inside it: tip gaps max %.3g m, J2 rate max %.3g "
         "rad/s, latch loads max %.3g N, |dp| %.3g, |dH_O| %.3g\n",
         max_gap, max_w, max_load, max_dp, max_dH);
  SD_CHECK(max_gap <= 1e-3);   /* the loop holds */
  SD_CHECK(max_w <= 0.05);     /* bounded: the held loop resists the torque */
  SD_CHECK(max_load > 1e-3 && max_load < 20.0); /* it carried the internal torque, held */
  SD_CHECK(max_dp <= 1e-12 && max_dH <= 1e-12);
  phys_destroy(w);
}

/* A weak latch (0.05 N) with its end effectors pulled apart by 0.1 N each
 * (tip wrenches; pulling the buses would only extend the free booms): the
 * load stays at the holding limit and the tips separate (the world then
 * declares the breakaway and removes it). */
static void latch_slips_when_overloaded(void) {
  phys_world *w = facing_pair(0.0, 0.0);
  const int id = phys_latch(w, 0, 0, 1, 2, 0.05);
  SD_CHECK(id >= 0);
  double max_load = 0.0;
  phys_ehs_state ea, eb;
  for (int k = 0; k < (int)(5.0 * HZ); k++) {
    const double fa[3] = {-0.1, 0, 0}, fb[3] = {0.1, 0, 0}, zero[3] = {0, 0, 0};
    SD_CHECK(phys_add_tip_wrench(w, 0, 0, fa, zero) == PHYS_OK);
    SD_CHECK(phys_add_tip_wrench(w, 1, 2, fb, zero) == PHYS_OK);
    SD_CHECK(phys_step(w) == PHYS_OK);
    double F = 0;
    SD_CHECK(phys_latch_load(w, id, &F, NULL) == PHYS_OK);
    max_load = fmax(max_load, F);
  }
  SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
  SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
  printf("overloaded latch (hold 0.05 N, pull 0.1 N each way): max load %.4g N, tips apart %.4g m "
         "after 5 s\n", max_load, t_dist(ea.tip_W, eb.tip_W));
  SD_CHECK(max_load <= 0.05 * (1.0 + 1e-6));
  SD_CHECK(max_load >= 0.05 * 0.99);
  SD_CHECK(t_dist(ea.tip_W, eb.tip_W) > 0.01);
  phys_destroy(w);
}

/* Contacts: B drifts into A tip first at 2 cm/s; the end effectors touch
 * (a contact, reported tip to tip with its ports) and do not pass through
 * each other (the free booms give way), and the pair's momentum is
 * unchanged by it; with contacts off the tips pass through. */
static void contact_tip_to_tip(void) {
  for (int on = 1; on >= 0; on--) {
    phys_world *w = tip_to_tip_pair(on, 1);
    SD_CHECK(phys_set_contacts(w, 1) == PHYS_ESTATE); /* only before bodies */
    double pa[3], La[3], pb[3], Lb[3], P0[3];
    SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
    SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
    for (int i = 0; i < 3; i++) P0[i] = pa[i] + pb[i];
    int touched = 0, tips = 0;
    double max_dp = 0.0, min_sep = 1e9;
    for (int k = 0; k < (int)(6.0 * HZ); k++) {
      SD_CHECK(phys_step(w) == PHYS_OK);
      const phys_contact *c;
      size_t n;
      SD_CHECK(phys_contacts(w, &c, &n) == PHYS_OK);
      for (size_t j = 0; j < n; j++) {
        touched++;
        if (c[j].body_a == 0 && c[j].body_b == 1 && c[j].port_a == 0 && c[j].port_b == 2 &&
            c[j].tip_a && c[j].tip_b)
          tips++;
      }
      SD_CHECK(phys_get_momentum(w, 0, pa, La) == PHYS_OK);
      SD_CHECK(phys_get_momentum(w, 1, pb, Lb) == PHYS_OK);
      for (int i = 0; i < 3; i++) max_dp = fmax(max_dp, fabs(pa[i] + pb[i] - P0[i]));
      phys_ehs_state ea, eb;
      SD_CHECK(phys_get_ehs_state(w, 0, 0, &ea) == PHYS_OK);
      SD_CHECK(phys_get_ehs_state(w, 1, 2, &eb) == PHYS_OK);
      min_sep = fmin(min_sep, eb.tip_W[0] - ea.tip_W[0]); /* contact faces along x */
    }
    printf("contacts %s: %d contact reports (%d tip to tip), min face separation %.4f m, total "
           "|dp| max %.3g\n", on ? "on" : "off", touched, tips, min_sep, max_dp);
    if (on) {
      SD_CHECK(tips > 0 && tips == touched);
      SD_CHECK(min_sep > -0.01); /* Bullet's contact slop: millimetres */
    } else {
      SD_CHECK(touched == 0);
      SD_CHECK(min_sep < -0.05); /* passed through */
    }
    SD_CHECK(max_dp <= 1e-12);
    phys_destroy(w);
  }
}

SD_TEST_MAIN(SD_CASE(latch_rigid_and_conserving), SD_CASE(latch_slips_when_overloaded),
             SD_CASE(latch_loop_stable), SD_CASE(contact_tip_to_tip))
