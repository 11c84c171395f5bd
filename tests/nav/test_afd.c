/* test_afd.c — the actuator fault detector (agents/nav/afd.h) on scripted
 * commands and measured levels: a dead and a stuck thruster pair, a dead
 * and a stuck wheel, each detected on its own channel only, within the
 * delay the test's statistic gives, with the output it held; no detection
 * on a responding actuator in noise, and the window test's false-alarm rate
 * against its probability over many independent windows (binomial sigma);
 * a measurement late by a few samples, and commands lost at random (the
 * message faults), refused by the line test; a pause empties the window.
 *
 * A dead actuator commanded at a constant rate u gives z = c - u t, so over
 * n samples dt apart S0 = u^2 dt^2 n (n^2 - 1) / 12 / sigma^2 (the spread
 * of t about its mean), the detection at the first n where that passes
 * q(n - 1, 1 - p_fa).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "afd.h"
#include "fdi.h"
#include "sd_test.h"

#include "nav_rng.h"

#define DT 0.1

/* The scripted bus: per channel a command rate (per s, the commanded
 * effect's rate), the output a channel really gives (the command, or the
 * fault's), the measured level with white noise. */
typedef struct script {
  afd_state s;
  afd_params p;
  double level[AFD_N_CHAN]; /* the true level */
  rng r;
  int64_t k;
} script;

static void script_init(script *sc, uint64_t seed) {
  memset(sc, 0, sizeof *sc);
  afd_params_default(&sc->p);
  SD_CHECK(afd_init(&sc->s, &sc->p) == AFD_OK);
  rng_seed(&sc->r, seed);
}

/* The commanded rate of channel c at step k: varied, so a responding
 * actuator's level is no straight line. */
static double cmd_rate(int c, int64_t k, double amp) {
  const double t = (double)k * DT;
  return amp * (0.6 + 0.4 * sin(0.7 * t + c) + 0.3 * cos(2.3 * t + 2 * c));
}

/* One step: out_rate[c] NAN = the actuator responds, else it outputs that
 * rate whatever is commanded. */
static void script_step(script *sc, const double amp[AFD_N_CHAN], const double out_rate[AFD_N_CHAN], afd_out *o) {
  afd_in in;
  memset(&in, 0, sizeof in);
  in.t_s = (double)sc->k * DT;
  for (int c = 0; c < AFD_N_CHAN; c++) {
    const double sig = c / 3 == AFD_WHEEL ? sc->p.whl.sigma : sc->p.thr.sigma;
    const double u = cmd_rate(c, sc->k, amp[c]);
    in.du[c] = u * DT;
    sc->level[c] += (isnan(out_rate[c]) ? u : out_rate[c]) * DT;
    in.have[c] = 1;
    in.y[c] = sc->level[c] + sig * rng_normal(&sc->r);
  }
  SD_CHECK(afd_step(&sc->s, &sc->p, &in, o) == AFD_OK);
  sc->k++;
}

/* Fly k_fault steps healthy, then channel c faulty (output out, NAN none);
 * returns the steps from the fault to its detection (-1 none), with the
 * detection; any detection of another channel fails. */
static int64_t fly_fault(int c, double out, double amp_c, uint64_t seed, afd_det *det) {
  script sc;
  script_init(&sc, seed);
  double amp[AFD_N_CHAN], rate[AFD_N_CHAN];
  for (int j = 0; j < AFD_N_CHAN; j++) {
    amp[j] = j / 3 == AFD_WHEEL ? 2e-4 : 2e-3; /* N m, m/s^2 */
    rate[j] = NAN;
  }
  amp[c] = amp_c;
  const int64_t k_fault = 500;
  for (int64_t k = 0; k < 5000; k++) {
    if (k == k_fault) rate[c] = out;
    afd_out o;
    script_step(&sc, amp, rate, &o);
    for (int i = 0; i < o.n_det; i++) {
      SD_CHECK(o.det[i].chan == c);
      SD_CHECK(k >= k_fault);
      if (o.det[i].chan == c && k >= k_fault) {
        *det = o.det[i];
        return k - k_fault;
      }
    }
  }
  return -1;
}

/* The first window length n at which a dead channel commanded at about
 * rate u passes the test (above), for a bound on the delay. */
static int dead_n(const afd_params *p, int kind, double u) {
  const afd_kind_params *kp = kind == AFD_WHEEL ? &p->whl : &p->thr;
  for (int n = 5; n <= kp->window_n; n++) {
    const double S0 = u * u * DT * DT * n * ((double)n * n - 1.0) / 12.0 / (kp->sigma * kp->sigma);
    if (S0 > fdi_chi2_quantile_upper(n - 1, p->p_fa)) return n;
  }
  return kp->window_n;
}

static void check_fault(int c, double out, double amp, int stuck) {
  afd_det d;
  const int64_t delay = fly_fault(c, out, amp, 1000 + (uint64_t)c, &d);
  afd_params p;
  afd_params_default(&p);
  /* the commanded rate is at least 0.6 - 0.4 - 0.3 = -0.1 ... on average
   * 0.6 amp: the bound is for 0.3 amp (dead) or |out - cmd| >= 0.3 amp
   * (stuck), plus the window's filling of the healthy samples before */
  const int bound = dead_n(&p, c / 3, 0.3 * amp) + (c / 3 == AFD_WHEEL ? p.whl.window_n : p.thr.window_n);
  printf("%s %c %s: detected %lld steps after the fault (bound %d), S %.4g > %.4g, n %d, output %.4g (sigma %.2g)\n",
         afd_actuator_name(c), "xyz"[c % 3], stuck ? "stuck" : "dead", (long long)delay, bound, d.stat, d.thr, d.n,
         d.out_rate, d.out_sigma);
  SD_CHECK(delay >= 0 && delay <= bound);
  SD_CHECK(d.stat > d.thr && d.line <= d.line_thr);
  SD_CHECK(d.stuck == stuck);
  SD_CHECK(fabs(d.out_rate - (stuck ? out : 0.0)) <= 4.0 * d.out_sigma);
  /* the onset: the fault's first sample is at 500 DT; a wheel, measured
   * finely, to the sample; a thruster within the window tested */
  printf("  onset at %.2f s (the fault at %.2f s)\n", d.onset_t_s, 500 * DT);
  if (c / 3 == AFD_WHEEL) SD_CHECK(fabs(d.onset_t_s - 500 * DT) <= 1.01 * DT);
  else SD_CHECK(d.onset_t_s >= (500 - d.n) * DT && d.onset_t_s <= (500.0 + (double)delay) * DT);
}

static void afd_dead_thruster(void) { check_fault(AFD_THRUSTER * 3 + 0, 0.0, 2e-3, 0); }
static void afd_stuck_thruster(void) { check_fault(AFD_THRUSTER * 3 + 1, -1.5e-3, 2e-3, 1); }
static void afd_dead_wheel(void) { check_fault(AFD_WHEEL * 3 + 2, 0.0, 2e-4, 0); }
static void afd_stuck_wheel(void) { check_fault(AFD_WHEEL * 3 + 0, 1e-2, 2e-4, 1); }

/* Every actuator responding: no detection over 10^5 steps at the default
 * p_fa (six channels, ~6 10^5 window tests, 6 10^-4 false alarms expected). */
static void afd_nominal_quiet(void) {
  script sc;
  script_init(&sc, 7);
  double amp[AFD_N_CHAN], rate[AFD_N_CHAN];
  for (int j = 0; j < AFD_N_CHAN; j++) {
    amp[j] = j / 3 == AFD_WHEEL ? 2e-4 : 2e-3;
    rate[j] = NAN;
  }
  int n_det = 0;
  double worst = 0.0;
  for (int64_t k = 0; k < 100000; k++) {
    afd_out o;
    script_step(&sc, amp, rate, &o);
    n_det += o.n_det;
    for (int c = 0; c < AFD_N_CHAN; c++)
      if (o.thr[c] > 0.0) worst = fmax(worst, o.stat[c] / o.thr[c]);
  }
  printf("nominal: %d detections in 1e5 steps, largest S / threshold %.3f\n", n_det, worst);
  SD_CHECK(n_det == 0);
  SD_CHECK(sc.s.mask == 0);
}

/* The window test against its probability: with p_fa 0.01 and windows of
 * N = 20 samples of a responding actuator (a pause between windows makes
 * them independent), the fraction of full windows whose S0 passes the
 * threshold is p_fa within 4 binomial sigma; at p_fa 1e-3 likewise. */
static void fa_rate(double p_fa) {
  afd_params p;
  afd_params_default(&p);
  p.p_fa = p_fa;
  p.thr.window_n = 20;
  afd_state s;
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  rng r;
  rng_seed(&r, 99);
  const int M = 40000;
  int over = 0, tested = 0;
  double t = 0.0;
  for (int w = 0; w < M; w++) {
    for (int i = 0; i <= 20; i++) {
      afd_in in;
      memset(&in, 0, sizeof in);
      in.t_s = (t += DT);
      for (int c = 0; c < AFD_N_CHAN; c++) in.pause[c] = i == 0 || c != 0; /* channel 0 only */
      in.du[0] = 0.5 * DT * sin(2.1 * i); /* varied: its level is no line in any window */
      in.have[0] = i > 0;
      in.y[0] = s.ch[0].U + in.du[0] + p.thr.sigma * rng_normal(&r); /* it responds */
      afd_out o;
      SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_OK);
      if (i == 20) {
        tested += o.thr[0] > 0.0;
        over += o.stat[0] > o.thr[0];
      }
    }
  }
  const double exp_n = p_fa * tested, sig = sqrt(tested * p_fa * (1.0 - p_fa));
  printf("p_fa %.3g: %d of %d full windows over the threshold (expected %.1f +- %.1f)\n", p_fa, over, tested, exp_n,
         sig);
  SD_CHECK(tested == M);
  SD_CHECK(fabs(over - exp_n) <= 4.0 * sig);
}
static void afd_false_alarm_rate(void) {
  fa_rate(1e-2);
  fa_rate(1e-3);
}

/* A level measured three samples late (a sensor delay) and commands lost
 * at random half the time (a command drop): the response is not the
 * commanded one, but no constant output either: no detection. */
static void afd_message_faults_refused(void) {
  afd_params p;
  afd_params_default(&p);
  afd_state s;
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  rng r;
  rng_seed(&r, 5);
  double lvl[AFD_N_CHAN] = {0}, hist[4][AFD_N_CHAN];
  memset(hist, 0, sizeof hist);
  int n_det = 0, over = 0;
  for (int64_t k = 0; k < 6000; k++) {
    afd_in in;
    memset(&in, 0, sizeof in);
    in.t_s = (double)k * DT;
    const int late = k < 3000;            /* first half: 3 samples late */
    const int drop = !late && rng_unif(&r) < 0.5; /* second half: half the commands lost */
    for (int c = 0; c < AFD_N_CHAN; c++) {
      const double sig = c / 3 == AFD_WHEEL ? p.whl.sigma : p.thr.sigma;
      const double u = cmd_rate(c, k, c / 3 == AFD_WHEEL ? 2e-3 : 2e-2);
      in.du[c] = u * DT;
      if (!drop) lvl[c] += u * DT;
      hist[k % 4][c] = lvl[c];
      in.have[c] = k >= 3;
      in.y[c] = (late ? hist[(k + 1) % 4][c] : lvl[c]) + sig * rng_normal(&r);
    }
    afd_out o;
    SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_OK);
    n_det += o.n_det;
    for (int c = 0; c < AFD_N_CHAN; c++) over += o.thr[c] > 0.0 && o.stat[c] > o.thr[c];
  }
  printf("late and lost: %d window tests over the threshold, %d detections\n", over, n_det);
  SD_CHECK(over > 1000); /* the response is inconsistent ... */
  SD_CHECK(n_det == 0);  /* ... but not a dead or stuck actuator */
}

/* A wheel commanded a slowly changing torque whose response comes L = 1 ..
 * AFD_MAX_LAG steps late (a command delay): over a short window its level
 * is as straight as a stuck wheel's and z = y - U moves by L dt times the
 * command's change, so the first two tests pass; the lagged test takes it
 * for a late response.  No detection; with the lagged test off (a lag
 * beyond it) the same script is taken for a stuck wheel, which shows the
 * script is one the lagged test must answer. */
static int late_run(int lag) {
  afd_params p;
  afd_params_default(&p);
  afd_state s;
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  rng r;
  rng_seed(&r, 11 + (uint64_t)lag);
  double U_hist[64] = {0};
  int n_det = 0;
  for (int64_t k = 0; k < 3000; k++) {
    afd_in in;
    memset(&in, 0, sizeof in);
    in.t_s = (double)k * DT;
    const double u = 2e-4 * (1.0 + 0.5 * sin(0.05 * in.t_s)); /* [N m] slowly changing */
    in.du[3] = u * DT;
    in.du[4] = in.du[5] = 0.0;
    for (int c = 3; c < 6; c++) in.have[c] = 1;
    const double U = s.ch[3].U + in.du[3];
    U_hist[k % 64] = U;
    in.y[3] = (k >= lag ? U_hist[(k - lag) % 64] : 0.0) + p.whl.sigma * rng_normal(&r);
    in.y[4] = p.whl.sigma * rng_normal(&r);
    in.y[5] = p.whl.sigma * rng_normal(&r);
    for (int c = 0; c < 3; c++) in.pause[c] = 1;
    afd_out o;
    SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_OK);
    n_det += o.n_det;
  }
  return n_det;
}
static void afd_late_command_refused(void) {
  for (int lag = 1; lag <= AFD_MAX_LAG; lag++) {
    const int n = late_run(lag);
    printf("command %d steps late: %d detections\n", lag, n);
    SD_CHECK(n == 0);
  }
  const int beyond = late_run(4 * AFD_MAX_LAG);
  printf("command %d steps late (beyond AFD_MAX_LAG): %d detections\n", 4 * AFD_MAX_LAG, beyond);
  SD_CHECK(beyond > 0);
}

/* A pause empties the window: a dead stretch cut by pauses into pieces
 * shorter than the shortest window tested is never detected, and after
 * the pauses end it is. */
static void afd_pause_empties(void) {
  afd_params p;
  afd_params_default(&p);
  afd_state s;
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  const int n_min = s.n_min[AFD_THRUSTER];
  int64_t k_det = -1;
  for (int64_t k = 0; k < 2000 && k_det < 0; k++) {
    afd_in in;
    memset(&in, 0, sizeof in);
    in.t_s = (double)k * DT;
    in.du[0] = 0.05 * DT; /* commanded hard, nothing comes: y stays */
    in.have[0] = 1;
    in.pause[0] = k < 1000 && k % (n_min - 1) == 0;
    afd_out o;
    SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_OK);
    if (o.n_det > 0) k_det = k;
  }
  printf("pauses every %d samples: detected at step %lld\n", n_min - 1, (long long)k_det);
  SD_CHECK(k_det >= 1000 && k_det < 1000 + 2 * n_min);
}

static void afd_bad_input(void) {
  afd_params p;
  afd_params_default(&p);
  afd_state s;
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  afd_params q = p;
  q.thr.window_n = AFD_MAX_WINDOW + 1;
  SD_CHECK(afd_init(&s, &q) == AFD_EPARAMS);
  q = p;
  q.whl.sigma = 0.0;
  SD_CHECK(afd_params_check(&q) == AFD_EPARAMS);
  q = p;
  q.p_fa = 0.5;
  SD_CHECK(afd_params_check(&q) == AFD_EPARAMS);
  SD_CHECK(afd_init(NULL, &p) == AFD_EINVAL);
  SD_CHECK(afd_init(&s, &p) == AFD_OK);
  afd_in in;
  afd_out o;
  memset(&in, 0, sizeof in);
  in.t_s = 1.0;
  SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_OK);
  in.t_s = 0.5;
  SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_ETIME);
  in.t_s = 2.0;
  in.du[4] = NAN;
  SD_CHECK(afd_step(&s, &p, &in, &o) == AFD_ENONFINITE);
  SD_CHECK(strcmp(afd_strerror(AFD_ETIME), "t_s earlier than the last step's") == 0);
  SD_CHECK(strcmp(afd_actuator_name(4), "wheel") == 0 && strcmp(afd_actuator_name(2), "thruster") == 0);
}

SD_TEST_MAIN(SD_CASE(afd_dead_thruster), SD_CASE(afd_stuck_thruster), SD_CASE(afd_dead_wheel),
             SD_CASE(afd_stuck_wheel), SD_CASE(afd_nominal_quiet), SD_CASE(afd_false_alarm_rate),
             SD_CASE(afd_message_faults_refused), SD_CASE(afd_late_command_refused),
             SD_CASE(afd_pause_empties), SD_CASE(afd_bad_input))
