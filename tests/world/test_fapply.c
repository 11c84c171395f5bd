/* The physical faults switched in the world's models (world/fapply.h) on a
 * world built from a scenario (build.h) and stepped by the plant: each
 * fault reaches its model and acts as the physics says (a dead thruster
 * axis pushes nothing while commanded, a stuck wheel's torque turns the
 * bus and loads the wheel, a GNSS bias shifts the measurement by its
 * vector, a faulted drive's port is not frozen), off restores, and what is
 * not a physical fault or names a target the agent lacks is refused with
 * its key. */
#include <math.h>
#include <string.h>

#include "build.h"
#include "fapply.h"
#include "sd_test.h"

#define TICK_NS 100000000LL /* 10 Hz */

/* Agent 1 without EHS (its thrust through its COM), agent 2 with two
 * ports, 5 m apart: no magnet pairs. */
static const char yaml[] =
    "name: fapply\n"
    "seed: 3\n"
    "duration_s: 60\n"
    "physics_hz: 100\n"
    "control_hz: 10\n"
    "navigation: estimated\n"
    "agents:\n"
    "  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}\n"
    "  - {id: 2, pose: [5, 0, 0, 0, 0, 0], ehs_ports: 2}\n";

static wev ev[64];
static int n_ev;
static void collect(void *ctx, const wev *e) {
  (void)ctx;
  if (n_ev < 64) ev[n_ev++] = *e;
}
static const wev_sink sink = {collect, NULL};

typedef struct rig {
  scn_scenario scn;
  wbuild b;
  plant pl;
  eff ef;
  sample sm;
  fapply_world fw;
  roster_cmd cmd[2];
  int64_t tick;
} rig;

static void rig_make(rig *r) {
  memset(r, 0, sizeof *r);
  char err[SCN_ERR_LEN], why[256];
  SD_CHECK(scn_parse(&r->scn, yaml, strlen(yaml), "fapply.yaml", err) == SCN_OK);
  SD_CHECK(wbuild_init(&r->b, &r->scn, why, sizeof why) == 0);
  SD_CHECK(plant_init(&r->pl, &r->b.plant) == 0);
  SD_CHECK(eff_init(&r->ef, &r->b.effect) == 0);
  SD_CHECK(sample_init(&r->sm, &r->b.sample) == 0);
  for (int i = 0; i < 2; i++)
    for (int k = 0; k < VEH_MAX_EHS_PORTS; k++) r->cmd[i].ehs[k].braked = 1; /* safe */
  const fapply_world fw = {&r->pl, &r->ef, &r->b.effect, &r->sm, r->b.phys, &sink};
  r->fw = fw;
  n_ev = 0;
}

static void rig_free(rig *r) {
  sample_fini(&r->sm);
  eff_fini(&r->ef);
  plant_fini(&r->pl);
  wbuild_fini(&r->b);
  scn_free(&r->scn);
}

static void rig_tick(rig *r) {
  const plant_in in = {r->b.phys, r->cmd, &r->ef, &r->b.effect, r->tick * TICK_NS, (r->tick + 1) * TICK_NS};
  const plant_out out = {&sink, NULL};
  SD_CHECK(plant_step(&r->pl, &r->b.plant, &in, &out) == 0);
  r->tick++;
}

static sample_truth_out truth_of(rig *r, size_t i) {
  const sample_in in = {r->b.phys, &r->ef, &r->pl, r->tick, r->tick * TICK_NS};
  sample_truth_out t;
  sample_truth(&r->sm, &r->b.sample, &in, i, &t);
  return t;
}

static scn_fault fault(scn_fault_kind kind) {
  scn_fault f;
  memset(&f, 0, sizeof f);
  f.kind = kind;
  f.agent = 1;
  f.duration_s = -1.0;
  f.restart_after_s = -1.0;
  f.port = -1;
  f.axis = -1;
  f.inhibit_s = SCN_RELEASE_INHIBIT_S;
  return f;
}

/* Thruster y dead while (0.05, 0.05, 0.05) N is commanded: Truth's force_B
 * has 0 on y, the bus keeps its y velocity (exactly: nothing else pushes
 * it) while x and z gain F t / m, the propellant counts two axes; off, the
 * y thrust is back. */
static void thruster_dead_in_flight(void) {
  rig r;
  rig_make(&r);
  scn_fault f = fault(SCN_FAULT_ACTUATOR);
  f.actuator = SCN_ACT_THRUSTER;
  f.axis = 1;
  f.mode = SCN_FMODE_DEAD;
  char why[160];
  SD_CHECK(fapply_set(&r.fw, 0, &f, 1, 0, why, sizeof why) == 0);
  for (int a = 0; a < 3; a++) r.cmd[0].act.force_B[a] = 0.05;
  for (int k = 0; k < 20; k++) rig_tick(&r);
  sample_truth_out t = truth_of(&r, 0);
  const double m = r.b.plant.agent[0].ap.mass_kg, T = 2.0;
  printf("y dead, 0.05 N commanded on each axis: force_B (%g, %g, %g) N, v_L (%.6g, %.3g, %.6g) m/s "
         "(F t/m = %.6g), propellant %.4g g\n", t.force_B[0], t.force_B[1], t.force_B[2], t.v_L[0], t.v_L[1],
         t.v_L[2], 0.05 * T / m, 1e3 * t.acc.propellant_kg);
  SD_CHECK(t.force_B[0] == 0.05 && t.force_B[1] == 0.0 && t.force_B[2] == 0.05);
  SD_CHECK(t.v_L[1] == 0.0);
  SD_CHECK_NEAR(t.v_L[0], 0.05 * T / m, 1e-9);
  SD_CHECK_NEAR(t.v_L[2], 0.05 * T / m, 1e-9);
  SD_CHECK_NEAR(t.acc.propellant_kg, 0.1 * T / (r.b.plant.agent[0].ap.isp_s * ACT_G0), 1e-12);
  SD_CHECK(fapply_set(&r.fw, 0, &f, 0, r.tick * TICK_NS, why, sizeof why) == 0);
  rig_tick(&r);
  t = truth_of(&r, 0);
  SD_CHECK(t.force_B[1] == 0.05 && t.v_L[1] > 0.0);
  rig_free(&r);
}

/* Wheel z stuck at 0.01 N m, nothing commanded: the wheel's momentum is
 * -0.01 t and the bus's angular momentum +0.01 t (their sum conserved). */
static void wheel_stuck_turns_the_bus(void) {
  rig r;
  rig_make(&r);
  scn_fault f = fault(SCN_FAULT_ACTUATOR);
  f.actuator = SCN_ACT_WHEEL;
  f.axis = 2;
  f.mode = SCN_FMODE_STUCK;
  f.value[0] = 0.01;
  f.n_value = 1;
  char why[160];
  SD_CHECK(fapply_set(&r.fw, 0, &f, 1, 0, why, sizeof why) == 0);
  for (int k = 0; k < 30; k++) rig_tick(&r);
  const sample_truth_out t = truth_of(&r, 0);
  double p[3], L[3];
  SD_CHECK(phys_get_momentum(r.b.phys, 0, p, L) == 0);
  printf("wheel z stuck at 0.01 N m for 3 s: torque_B %.3g N m, h_z %.6g N m s, bus L_z %.6g N m s, "
         "w_z %.4g rad/s\n", t.torque_B[2], t.acc.h_B[2], L[2], t.w_B[2]);
  SD_CHECK(t.torque_B[2] == 0.01);
  SD_CHECK_NEAR(t.acc.h_B[2], -0.03, 1e-12);
  SD_CHECK_NEAR(L[2], 0.03, 1e-9);
  SD_CHECK(t.w_B[2] > 0.0 && t.torque_B[0] == 0.0);
  rig_free(&r);
}

/* A GNSS bias shifts the measurement by its vector (against a fault-free
 * twin of the same seed, same draws); one number is every component. */
static void gnss_bias_vector(void) {
  rig r, o;
  rig_make(&r);
  rig_make(&o);
  scn_fault f = fault(SCN_FAULT_SENSOR);
  f.sensor = SENS_GNSS;
  f.mode = SCN_FMODE_BIAS;
  f.value[0] = 1.0, f.value[1] = -2.0, f.value[2] = 0.5;
  f.n_value = 3;
  char why[160];
  SD_CHECK(fapply_set(&r.fw, 1, &f, 1, 0, why, sizeof why) == 0);
  for (int pass = 0; pass < 2; pass++) {
    const sample_in in = {r.b.phys, &r.ef, &r.pl, r.tick, r.tick * TICK_NS};
    const sample_in io = {o.b.phys, &o.ef, &o.pl, o.tick, o.tick * TICK_NS};
    sample_sens_out sr, so;
    SD_CHECK(sample_sensors(&r.sm, &r.b.sample, &in, 1, sample_begin(&r.sm, &r.b.sample, &in), &sr) == 0);
    SD_CHECK(sample_sensors(&o.sm, &o.b.sample, &io, 1, sample_begin(&o.sm, &o.b.sample, &io), &so) == 0);
    SD_CHECK(sr.o.gnss.valid && so.o.gnss.valid);
    const double d[3] = {sr.o.gnss.r_L[0] - so.o.gnss.r_L[0], sr.o.gnss.r_L[1] - so.o.gnss.r_L[1],
                         sr.o.gnss.r_L[2] - so.o.gnss.r_L[2]};
    printf("GNSS bias %s: measurement - twin's = (%.12g, %.12g, %.12g) m\n", pass ? "0.7" : "(1, -2, 0.5)", d[0],
           d[1], d[2]);
    for (int a = 0; a < 3; a++) SD_CHECK_NEAR(d[a], pass ? 0.7 : f.value[a], 1e-12);
    SD_CHECK(sr.o.gnss.v_L[0] == so.o.gnss.v_L[0]);
    /* the next GNSS sample a second later; the single-number bias */
    f.value[0] = 0.7, f.n_value = 1;
    SD_CHECK(fapply_set(&r.fw, 1, &f, 1, 0, why, sizeof why) == 0);
    r.tick += 10, o.tick += 10;
  }
  SD_CHECK(fapply_set(&r.fw, 1, &f, 0, 0, why, sizeof why) == 0);
  SD_CHECK(r.sm.sens[1].fault[SENS_GNSS] == SENS_FAULT_OK);
  rig_free(&r);
  rig_free(&o);
}

/* Braked ports at rest freeze; one with a faulted drive (J2 dead: no brake
 * holds it) stays on its links, and freezes again once the fault is off. */
static void faulted_drive_not_frozen(void) {
  rig r;
  rig_make(&r);
  scn_fault f = fault(SCN_FAULT_ACTUATOR);
  f.agent = 2;
  f.actuator = SCN_ACT_EHS_J2;
  f.port = 1;
  f.mode = SCN_FMODE_DEAD;
  char why[160];
  SD_CHECK(fapply_set(&r.fw, 1, &f, 1, 0, why, sizeof why) == 0);
  SD_CHECK(r.pl.agent[1].ehs_as[1].fault[EHS_DRIVE_J2] == ACT_FAULT_DEAD);
  rig_tick(&r);
  unsigned m = 0;
  SD_CHECK(phys_frozen_ports(r.b.phys, 1, &m) == 0);
  printf("J2 of port 1 dead: frozen ports 0x%x", m);
  SD_CHECK(m == 0x1u);
  SD_CHECK(fapply_set(&r.fw, 1, &f, 0, r.tick * TICK_NS, why, sizeof why) == 0);
  rig_tick(&r);
  SD_CHECK(phys_frozen_ports(r.b.phys, 1, &m) == 0);
  printf(", cleared: 0x%x\n", m);
  SD_CHECK(m == 0x3u);
  rig_free(&r);
}

/* The magnet and release faults reach the end effectors; a release of a
 * port holding no latch opens nothing. */
static void magnet_and_release_reach_the_effectors(void) {
  rig r;
  rig_make(&r);
  scn_fault f = fault(SCN_FAULT_MAGNET);
  f.agent = 2;
  f.port = 1;
  f.mode = SCN_FMODE_WEAK;
  f.value[0] = 0.25;
  f.n_value = 1;
  char why[160];
  SD_CHECK(fapply_set(&r.fw, 1, &f, 1, 0, why, sizeof why) == 0);
  SD_CHECK(r.ef.agent[1].port[1].mag_fault == EFF_MAG_WEAK && r.ef.agent[1].port[1].mag_scale == 0.25);
  SD_CHECK(r.ef.agent[1].port[0].mag_fault == EFF_MAG_OK);
  rig_tick(&r);
  dock_tip d;
  eff_tip_now(&r.ef, &r.b.effect, r.b.phys, eff_tip_index(&r.ef, 1, 1), &d, 0);
  SD_CHECK_NEAR(d.m_Am2, 0.25 * r.b.effect.cp.m_perm_Am2, 1e-15); /* port 1: +x face, polarity +1 */
  SD_CHECK(fapply_set(&r.fw, 1, &f, 0, 0, why, sizeof why) == 0 && r.ef.agent[1].port[1].mag_fault == EFF_MAG_OK);
  scn_fault rel = fault(SCN_FAULT_RELEASE);
  rel.agent = 2;
  rel.port = 0;
  SD_CHECK(fapply_set(&r.fw, 1, &rel, 1, r.tick * TICK_NS, why, sizeof why) == 0 && n_ev == 0);
  SD_CHECK(fapply_set(&r.fw, 1, &rel, 0, r.tick * TICK_NS, why, sizeof why) == 0);
  rig_free(&r);
}

/* Not a physical fault, a port the agent lacks, a mode of another kind, an
 * agent beyond the roster: refused with the key, nothing changed. */
static void refused_with_the_key(void) {
  rig r;
  rig_make(&r);
  char why[160];
  scn_fault k = fault(SCN_FAULT_KILL);
  SD_CHECK(fapply_set(&r.fw, 0, &k, 1, 0, why, sizeof why) == FAPPLY_EKIND);
  printf("%s\n", why);
  SD_CHECK(strcmp(why, "faults: kind: kill is not a physical fault") == 0);
  scn_fault m = fault(SCN_FAULT_MAGNET);
  m.agent = 2, m.port = 2, m.mode = SCN_FMODE_DEAD;
  SD_CHECK(fapply_set(&r.fw, 1, &m, 1, 0, why, sizeof why) == FAPPLY_ETARGET);
  printf("%s\n", why);
  SD_CHECK(strcmp(why, "faults: port 2: agent 2 has EHS ports 0..1") == 0);
  m.port = 0;
  SD_CHECK(fapply_set(&r.fw, 0, &m, 1, 0, why, sizeof why) == FAPPLY_ETARGET); /* agent 1: no EHS */
  SD_CHECK(fapply_set(&r.fw, 2, &m, 1, 0, why, sizeof why) == FAPPLY_ETARGET);
  scn_fault a = fault(SCN_FAULT_ACTUATOR);
  a.actuator = SCN_ACT_THRUSTER, a.axis = 0, a.mode = SCN_FMODE_WEAK;
  SD_CHECK(fapply_set(&r.fw, 0, &a, 1, 0, why, sizeof why) == FAPPLY_EMODEL);
  printf("%s\n", why);
  a.mode = SCN_FMODE_DEAD, a.axis = 3;
  SD_CHECK(fapply_set(&r.fw, 0, &a, 1, 0, why, sizeof why) == FAPPLY_ETARGET);
  SD_CHECK(r.pl.agent[0].as.fault[0][0] == ACT_FAULT_OK && r.ef.agent[1].port[0].mag_fault == EFF_MAG_OK);
  scn_fault s = fault(SCN_FAULT_SENSOR);
  s.sensor = SENS_LATCH, s.port = 0, s.mode = SCN_FMODE_BIAS, s.n_value = 1;
  SD_CHECK(fapply_set(&r.fw, 1, &s, 1, 0, why, sizeof why) == FAPPLY_EMODEL);
  printf("%s\n", why);
  rig_free(&r);
}

SD_TEST_MAIN(SD_CASE(thruster_dead_in_flight), SD_CASE(wheel_stuck_turns_the_bus), SD_CASE(gnss_bias_vector),
             SD_CASE(faulted_drive_not_frozen), SD_CASE(magnet_and_release_reach_the_effectors),
             SD_CASE(refused_with_the_key))
