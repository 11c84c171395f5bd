/* test_porthealth.c — port health (agents/gnc/porthealth.h) on scripted
 * inputs: a capture's outcome from the tip proximity and the latch switch,
 * and the magnetometer check of the port's magnet, against what the
 * scripted magnets are (dead, weak, healthy).  One ctest per case:
 * `test_porthealth <case>`.
 */
#include <math.h>
#include <string.h>

#include "porthealth.h"
#include "sd_test.h"

#define TICK_NS 100000000LL /* 10 Hz */

/* The scripted cubesat: port 0 captures; the model fields of its four
 * folded magnets at the magnetometer (their shape: on the +x and -x faces,
 * +-y), port 0 deployed (metres out: ~nothing); the Earth field. */
static const double G_FOLD[4][3] = {
    {4.7e-6, 1.2e-6, 0.0}, {4.7e-6, -1.2e-6, 0.0}, {4.6e-6, -1.1e-6, 0.0}, {4.6e-6, 1.1e-6, 0.0}};
static const double G0_OUT[3] = {1.3e-9, 0.2e-9, 0.0};
static const double EARTH[3] = {0.0, 3.0e-6, 3.0e-5};

typedef struct script {
  double f0;        /* port 0's magnet: its moment's fraction (1 healthy, 0 dead) */
  double bias_T[3]; /* magnetometer bias */
  int folded0;      /* port 0's boom folded */
} script;

/* One tick's input: port 0 capturing (or not), the partner's tip at d. */
static void input(const script *sc, int64_t k, int capture, int latched, double d, ph_in *in) {
  memset(in, 0, sizeof *in);
  in->t_ns = k * TICK_NS;
  in->n_ports = 4;
  for (int q = 0; q < 4; q++) {
    in->tip_dist_m[q] = -1.0;
    in->folded[q] = q != 0 || sc->folded0;
    for (int a = 0; a < 3; a++) in->model_B_T[q][a] = q == 0 && !sc->folded0 ? G0_OUT[a] : G_FOLD[q][a];
  }
  in->capture[0] = capture;
  in->engaged[0] = capture || latched;
  in->latched[0] = latched;
  in->tip_dist_m[0] = d;
  in->mag_valid = 1;
  for (int a = 0; a < 3; a++) {
    in->earth_B_T[a] = EARTH[a];
    /* deterministic noise of 100 nT amplitude */
    const double noise = 1e-7 * sin(0.7 * (double)k + 1.3 * a);
    in->mag_B_T[a] = EARTH[a] + sc->bias_T[a] + noise + sc->f0 * in->model_B_T[0][a];
    for (int q = 1; q < 4; q++) in->mag_B_T[a] += in->model_B_T[q][a];
  }
}

/* A capture whose tips close to d_stop at 2.6 cm/s (the compliant creep)
 * and stay there, never latching; then the boom folds over 150 s.  Returns
 * the tick of the no-attraction outcome (-1 none) and leaves s after the
 * check. */
static int64_t capture_then_fold(ph_state *s, script *sc, double d_stop, ph_out *o, int64_t *verdict_k) {
  int64_t k = 0, outcome = -1;
  *verdict_k = -1;
  double d = 0.1;
  ph_in in;
  for (; k < 600 && outcome < 0; k++) { /* capturing, up to 60 s */
    d = fmax(d_stop, d - 0.0026);
    input(sc, k, 1, 0, d, &in);
    SD_CHECK(ph_step(s, &in, o) == PH_OK);
    if (o->no_attraction[0]) outcome = k;
  }
  for (; k < outcome + 1500; k++) { /* retracting: the capture has ended */
    input(sc, k, 0, 0, -1.0, &in);
    SD_CHECK(ph_step(s, &in, o) == PH_OK);
    SD_CHECK(o->check[0] == PH_CHECK_PENDING);
  }
  sc->folded0 = 1;
  for (int64_t end = k + 100; k < end; k++) {
    input(sc, k, 0, 0, -1.0, &in);
    SD_CHECK(ph_step(s, &in, o) == PH_OK);
    if (o->verdict[0]) *verdict_k = k;
  }
  return outcome;
}

/* A dead magnet: the tips sit 15 mm apart unlatched, the outcome after
 * dwell_s (not before), and the folded boom's field is missing: FAILED. */
static void ph_dead_magnet(void) {
  ph_params p;
  ph_default_params(&p);
  ph_state s;
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {0.0, {0, 0, 0}, 0};
  ph_out o;
  int64_t vk;
  const int64_t k = capture_then_fold(&s, &sc, 0.015, &o, &vk);
  /* d = 0.1 - 0.0026 (k + 1) reaches 20 mm at tick 30; dwell_s (10 ticks) later */
  SD_CHECK(k == 40);
  SD_CHECK(vk >= 0 && vk < k + 1500 + p.n_check);
  SD_CHECK(o.check[0] == PH_CHECK_FAILED && o.failed_mask == 1);
  const ph_port *pi = ph_port_info(&s, 0);
  SD_CHECK(fabs(pi->f) < 0.05);
  SD_CHECK_NEAR(pi->near_min_m, 0.015, 1e-12);
  SD_CHECK(pi->dwell_s >= p.dwell_s);
  /* the other ports are untouched */
  for (int q = 1; q < 4; q++) SD_CHECK(o.check[q] == PH_CHECK_NONE);
}

/* A weak magnet (a twentieth: below the tenth that captures) under a 2 uT
 * magnetometer bias: the fraction measured, FAILED. */
static void ph_weak_magnet_biased(void) {
  ph_params p;
  ph_default_params(&p);
  ph_state s;
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {0.05, {2e-6, -2e-6, 1e-6}, 0};
  ph_out o;
  int64_t vk;
  SD_CHECK(capture_then_fold(&s, &sc, 0.014, &o, &vk) > 0);
  SD_CHECK(o.check[0] == PH_CHECK_FAILED && (o.failed_mask & 1));
  SD_CHECK_NEAR(ph_port_info(&s, 0)->f, 0.05, 0.03);
}

/* A healthy magnet whose capture did not latch (misaligned): the outcome
 * comes, the check finds the magnet there: OK, not failed. */
static void ph_healthy_no_latch(void) {
  ph_params p;
  ph_default_params(&p);
  ph_state s;
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {1.0, {0, 0, 0}, 0};
  ph_out o;
  int64_t vk;
  SD_CHECK(capture_then_fold(&s, &sc, 0.016, &o, &vk) > 0);
  SD_CHECK(vk > 0 && o.check[0] == PH_CHECK_OK && o.failed_mask == 0);
  SD_CHECK_NEAR(ph_port_info(&s, 0)->f, 1.0, 0.05);
}

/* A healthy capture that is merely slow: the tips creep in at 1 mm/s,
 * linger just outside near_m for a minute, then come in and latch within
 * 0.3 s (as two healthy magnets do at 2 cm): never an outcome, never a
 * check, never failed. */
static void ph_healthy_slow(void) {
  ph_params p;
  ph_default_params(&p);
  ph_state s;
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {1.0, {0, 0, 0}, 0};
  ph_out o;
  ph_in in;
  double d = 0.3;
  int64_t k = 0;
  for (; d > 0.025; k++) { /* 1 mm/s */
    d -= 0.0001;
    input(&sc, k, 1, 0, d, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK && !o.no_attraction[0]);
  }
  for (int64_t end = k + 600; k < end; k++) { /* a minute at 2.5 cm */
    input(&sc, k, 1, 0, 0.025, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK && !o.no_attraction[0]);
  }
  for (int j = 0; j < 3; j++, k++) { /* in, pulled, within 0.3 s */
    input(&sc, k, 1, 0, 0.019 - 0.003 * j, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK && !o.no_attraction[0]);
  }
  for (int64_t end = k + 300; k < end; k++) { /* latched */
    input(&sc, k, 0, 1, 0.0135, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK && !o.no_attraction[0]);
  }
  SD_CHECK(o.check[0] == PH_CHECK_NONE && o.failed_mask == 0);
}

/* A latch lost while held (a spurious release): the tips stay touching
 * unlatched while the cause lasts; no outcome before recapture_dwell_s,
 * one after it. */
static void ph_recapture_dwell(void) {
  ph_params p;
  ph_default_params(&p);
  ph_state s;
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {1.0, {0, 0, 0}, 0};
  ph_out o;
  ph_in in;
  int64_t k = 0;
  for (; k < 50; k++) { /* latched, in hold */
    input(&sc, k, 0, 1, 0.0135, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK);
  }
  input(&sc, k++, 0, 0, 0.0135, &in); /* the latch opens: hold still in force */
  in.engaged[0] = 1;
  SD_CHECK(ph_step(&s, &in, &o) == PH_OK);
  const int64_t k0 = k;
  int64_t outcome = -1;
  for (; k < k0 + 400 && outcome < 0; k++) { /* capturing again, touching */
    input(&sc, k, 1, 0, 0.0135, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK);
    if (o.no_attraction[0]) outcome = k;
  }
  SD_CHECK(outcome == k0 + (int64_t)(p.recapture_dwell_s * 10.0));
  /* a new engagement (retracted, captured afresh) uses the short dwell again */
  for (; k < outcome + 50; k++) {
    input(&sc, k, 0, 0, -1.0, &in);
    SD_CHECK(ph_step(&s, &in, &o) == PH_OK);
  }
  SD_CHECK(!s.port[0].was_latched);
}

/* Bad parameters and stale times are refused. */
static void ph_refusals(void) {
  ph_params p;
  ph_state s;
  ph_default_params(&p);
  p.f_fail = 1.0;
  SD_CHECK(ph_init(&s, &p) == PH_EPARAMS);
  ph_default_params(&p);
  p.recapture_dwell_s = 0.5;
  SD_CHECK(ph_init(&s, &p) == PH_EPARAMS);
  ph_default_params(&p);
  p.near_m = NAN;
  SD_CHECK(ph_init(&s, &p) == PH_EPARAMS);
  SD_CHECK(ph_init(&s, NULL) == PH_EINVAL);
  ph_default_params(&p);
  SD_CHECK(ph_init(&s, &p) == PH_OK);
  script sc = {1.0, {0, 0, 0}, 1};
  ph_in in;
  ph_out o;
  input(&sc, 5, 0, 0, -1.0, &in);
  SD_CHECK(ph_step(&s, &in, &o) == PH_OK);
  SD_CHECK(ph_step(&s, &in, &o) == PH_ESTALE);
  in.t_ns += TICK_NS;
  in.n_ports = 5;
  SD_CHECK(ph_step(&s, &in, &o) == PH_EINVAL);
  SD_CHECK(ph_step(&s, NULL, &o) == PH_EINVAL);
  SD_CHECK(strcmp(ph_strerror(PH_ESTALE), "in.t_ns not newer than the last step's") == 0);
}

SD_TEST_MAIN(SD_CASE(ph_dead_magnet), SD_CASE(ph_weak_magnet_biased), SD_CASE(ph_healthy_no_latch),
             SD_CASE(ph_healthy_slow), SD_CASE(ph_recapture_dwell), SD_CASE(ph_refusals))
