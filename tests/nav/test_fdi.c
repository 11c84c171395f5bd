/* test_fdi.c — the navigation fault detector (agents/nav/fdi.h) on scripted
 * innovations: the chi-square quantile against tabled values; a bias, a
 * stuck sensor, excess noise and a dropout each detected within a bound
 * derived here; the false-alarm rate of consistent innovations against the
 * chosen probability (Monte Carlo, binomial sigma); isolation (not fused)
 * and re-admission.
 *
 * The detection bounds use Laurent and Massart (2000, Lemma 1): for X ~
 * chi2(k) and x > 0, P(X - k >= 2 sqrt(k x) + 2 x) <= exp(-x), so the upper
 * quantile at p is at most k + 2 sqrt(k L) + 2 L with L = ln(1/p); and
 * P(k - X >= 2 sqrt(k x)) <= exp(-x).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fdi.h"
#include "sd_test.h"

#include "nav_rng.h"

#define SEC 1000000000LL

/* Laurent-Massart bound on the upper chi2(k) quantile at p. */
static double lm_upper(int k, double p) {
  const double L = log(1.0 / p);
  return k + 2.0 * sqrt(k * L) + 2.0 * L;
}

/* One fix of a dof-dimensional channel with S = s2 I. */
static int step_fix(fdi_chan *c, const fdi_params *p, const double *y, double s2, fdi_out *o, int64_t t) {
  double S[FDI_MAX_DOF * FDI_MAX_DOF];
  memset(S, 0, sizeof S);
  for (int i = 0; i < c->dof; i++) S[i * c->dof + i] = s2;
  const fdi_in in = {1, 1, y, S, 0};
  return fdi_step(c, p, &in, o, t);
}

/* ------------------------------------------------------------ quantile */

static void fdi_quantile_table(void) {
  /* Tabled chi-square quantiles (Abramowitz and Stegun, Table 26.8; the
   * EKF gates of ekf.h). */
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(3, 1e-3), 16.266, 1e-3);
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(6, 1e-3), 22.458, 1e-3);
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(10, 0.05), 18.307, 1e-3);
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(30, 0.01), 50.892, 1e-3);
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(100, 1e-3), 149.449, 1e-3);
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(1, 0.5), 0.454936, 1e-5);
  /* chi2(2) is exponential: q = -2 ln p exactly */
  SD_CHECK_NEAR(fdi_chi2_quantile_upper(2, 1e-8), -2.0 * log(1e-8), 1e-7);
  /* within the Laurent-Massart bound, above the mean */
  for (int k = 1; k <= 192; k *= 2) {
    const double q = fdi_chi2_quantile_upper(k, 1e-8);
    SD_CHECK(q <= lm_upper(k, 1e-8) && q > k);
  }
  SD_CHECK(isnan(fdi_chi2_quantile_upper(0, 0.1)));
  SD_CHECK(isnan(fdi_chi2_quantile_upper(3, 0.0)));
}

static void fdi_args(void) {
  fdi_params p;
  fdi_params_default(&p);
  fdi_chan c;
  SD_CHECK(fdi_init(&c, &p, 0) == FDI_EINVAL);
  SD_CHECK(fdi_init(&c, &p, FDI_MAX_DOF + 1) == FDI_EINVAL);
  p.window_n = FDI_MAX_WINDOW + 1;
  SD_CHECK(fdi_init(&c, &p, 3) == FDI_EPARAMS);
  fdi_params_default(&p);
  p.p_fa = 0.0;
  SD_CHECK(fdi_init(&c, &p, 3) == FDI_EPARAMS);
  fdi_params_default(&p);
  p.max_gap_s = NAN;
  SD_CHECK(fdi_init(&c, &p, 3) == FDI_EPARAMS);
  fdi_params_default(&p);
  SD_CHECK(fdi_init(&c, &p, 3) == FDI_OK);
  fdi_out o;
  const double y[3] = {0.1, 0.2, 0.3};
  const double Sbad[9] = {1, 0, 0, 0, -1, 0, 0, 0, 1}; /* not positive definite */
  const fdi_in in = {1, 1, y, Sbad, 0};
  SD_CHECK(fdi_step(&c, &p, &in, &o, 0) == FDI_ECOV);
  SD_CHECK(c.n_fix == 0 && !c.started); /* untouched */
  const double yn[3] = {NAN, 0, 0};
  SD_CHECK(step_fix(&c, &p, yn, 1.0, &o, 0) == FDI_ENONFINITE);
  SD_CHECK(step_fix(&c, &p, y, 1.0, &o, 10) == FDI_OK);
  SD_CHECK(step_fix(&c, &p, y, 1.0, &o, 5) == FDI_ETIME);
}

/* The NIS of a correlated S is y' S^-1 y: 2 x 2 in closed form, 3 x 3
 * against Cramer's rule. */
static void fdi_nis_correlated(void) {
  fdi_params p;
  fdi_params_default(&p);
  fdi_chan c;
  SD_CHECK(fdi_init(&c, &p, 2) == FDI_OK);
  const double S[4] = {4.0, 1.0, 1.0, 2.0}; /* det 7, inverse (1/7) [2 -1; -1 4] */
  const double y[2] = {1.0, 2.0};
  const fdi_in in = {1, 1, y, S, 0};
  fdi_out o;
  SD_CHECK(fdi_step(&c, &p, &in, &o, 0) == FDI_OK);
  SD_CHECK_NEAR(o.nis, (2.0 * 1 - 2.0 * 1 * 2 + 4.0 * 4) / 7.0, 1e-12);
  SD_CHECK(o.fuse == 1 && o.event == FDI_EV_NONE);
  const double A[3][3] = {{4.0, 1.0, 0.5}, {1.0, 3.0, 0.2}, {0.5, 0.2, 2.0}};
  const double S3[9] = {4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0}, y3[3] = {1.0, -2.0, 0.5};
  /* x = A^-1 y by Cramer: x_i = det(A with column i replaced by y) / det A */
  double det = 0.0, x[3];
  for (int col = -1; col < 3; col++) {
    double M[3][3];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) M[i][j] = j == col ? y3[i] : A[i][j];
    const double d = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    if (col < 0) det = d;
    else x[col] = d / det;
  }
  SD_CHECK(fdi_init(&c, &p, 3) == FDI_OK);
  const fdi_in in3 = {1, 1, y3, S3, 0};
  SD_CHECK(fdi_step(&c, &p, &in3, &o, 0) == FDI_OK);
  SD_CHECK_NEAR(o.nis, y3[0] * x[0] + y3[1] * x[1] + y3[2] * x[2], 1e-12);
}

/* ------------------------------------------------------------- faults */

/* A bias of b sigma per axis on a consistent 3-dof channel without noise
 * (scripted innovation y = b sigma): every fix adds 3 b^2 to the sum, so
 * the window of n fixes is detected once 3 n b^2 > q(3 n), at the latest at
 * the first n with 3 n b^2 > lm_upper(3 n); and not while 3 n b^2 <= 3 n
 * (the quantile exceeds the mean). */
static void fdi_bias_bound(void) {
  const double bs[] = {0.9, 1.5, 2.0, 3.0, 10.0};
  fdi_params p;
  fdi_params_default(&p);
  for (size_t k = 0; k < sizeof bs / sizeof bs[0]; k++) {
    const double b = bs[k], sig = 0.5;
    fdi_chan c;
    SD_CHECK(fdi_init(&c, &p, 3) == FDI_OK);
    int bound = 0; /* derived: first n <= N with 3 n b^2 > lm_upper(3 n) */
    for (int n = 1; n <= p.window_n && !bound; n++)
      if (3.0 * n * b * b > lm_upper(3 * n, p.p_fa)) bound = n;
    int detected = 0;
    for (int n = 1; n <= p.window_n && !detected; n++) {
      const double y[3] = {b * sig, b * sig, b * sig};
      fdi_out o;
      SD_CHECK(step_fix(&c, &p, y, sig * sig, &o, n * SEC) == FDI_OK);
      if (o.event == FDI_EV_DETECTED) {
        detected = n;
        SD_CHECK(o.cause == FDI_CAUSE_NIS && o.fuse == 0 && c.isolated);
        SD_CHECK(o.stat > o.thr);
      }
    }
    if (b <= 1.0) SD_CHECK(detected == 0);
    if (bound > 0) SD_CHECK(detected > 0 && detected <= bound);
    if (b >= 10.0) SD_CHECK(detected == 1); /* a large bias at its first fix */
  }
}

/* A bias on top of white noise after a consistent stretch: the window is
 * full of chi2(3) fixes when the bias starts, the sum's excess grows by
 * 3 b^2 per fix, so within n fixes of the onset the expected sum exceeds
 * lm_upper(3 N) once 3 N + 3 n b^2 >= lm_upper(3N) + 4 sqrt(6 N) (a margin
 * of 4 sigma of the sum); every draw must detect by 2 n. */
static void fdi_bias_noisy(void) {
  fdi_params p;
  fdi_params_default(&p);
  const int N = p.window_n;
  const double b = 2.0;
  int n_bound = 1;
  while (3.0 * N + 3.0 * n_bound * b * b < lm_upper(3 * N, p.p_fa) + 4.0 * sqrt(6.0 * N)) n_bound++;
  SD_CHECK(n_bound <= N);
  rng r;
  rng_seed(&r, 7);
  int worst = 0;
  for (int draw = 0; draw < 200; draw++) {
    fdi_chan c;
    fdi_init(&c, &p, 3);
    int64_t t = 0;
    int det = 0;
    for (int k = 0; k < N + 2 * n_bound && !det; k++) {
      const int onset = k >= N;
      double y[3];
      for (int i = 0; i < 3; i++) y[i] = rng_normal(&r) + (onset ? b : 0.0);
      fdi_out o;
      step_fix(&c, &p, y, 1.0, &o, t += SEC);
      if (o.event == FDI_EV_DETECTED) {
        det = 1;
        SD_CHECK(onset); /* no alarm before it (p_fa 1e-8) */
        if (k - N + 1 > worst) worst = k - N + 1;
      }
    }
    SD_CHECK(det);
  }
  SD_CHECK(worst <= 2 * n_bound);
}

/* A stuck sensor on a moving state: the innovation grows by v sigma per fix
 * (y_k = k v sigma), sum_{i<=n} (i v)^2 = v^2 n (n+1)(2n+1)/6 per axis; the
 * detection comes at the latest at the first n where that exceeds
 * lm_upper(dof n). */
static void fdi_stuck_bound(void) {
  fdi_params p;
  fdi_params_default(&p);
  const double v = 0.5; /* sigma per fix */
  int bound = 0;
  for (int n = 1; n <= p.window_n && !bound; n++)
    if (3.0 * v * v * n * (n + 1) * (2 * n + 1) / 6.0 > lm_upper(3 * n, p.p_fa)) bound = n;
  SD_CHECK(bound > 0);
  fdi_chan c;
  fdi_init(&c, &p, 3);
  int detected = 0;
  for (int n = 1; n <= p.window_n && !detected; n++) {
    const double y[3] = {n * v, n * v, n * v};
    fdi_out o;
    step_fix(&c, &p, y, 1.0, &o, n * SEC);
    if (o.event == FDI_EV_DETECTED) detected = n;
  }
  SD_CHECK(detected > 0 && detected <= bound);
}

/* Excess noise f sigma: each NIS is f^2 chi2(3), a full window f^2
 * chi2(3 N).  It misses the full window's test only if chi2(3N) <
 * lm_upper(3N) / f^2; with d = 3N - lm_upper(3N) / f^2 > 0 that is
 * P(3N - X > d) <= exp(-d^2 / (12 N)) (Laurent-Massart, lower tail).  Over
 * M draws the misses must stay within M times that plus 3 binomial sigma. */
static void fdi_noise_bound(void) {
  fdi_params p;
  fdi_params_default(&p);
  p.test_partial = 0; /* the full window's test alone */
  const int N = p.window_n, M = 2000;
  const double f = 3.0;
  const double d = 3.0 * N - lm_upper(3 * N, p.p_fa) / (f * f);
  SD_CHECK(d > 0.0);
  const double pm = exp(-d * d / (12.0 * N));
  rng r;
  rng_seed(&r, 11);
  int miss = 0;
  for (int draw = 0; draw < M; draw++) {
    fdi_chan c;
    fdi_init(&c, &p, 3);
    int det = 0;
    for (int k = 1; k <= N; k++) {
      double y[3];
      for (int i = 0; i < 3; i++) y[i] = f * rng_normal(&r);
      fdi_out o;
      step_fix(&c, &p, y, 1.0, &o, k * SEC);
      if (o.event == FDI_EV_DETECTED) det = k;
    }
    SD_CHECK(det == 0 || det == N); /* full windows only */
    miss += det == 0;
  }
  SD_CHECK(miss <= M * pm + 3.0 * sqrt(M * pm * (1.0 - pm)) + 1.0);
}

/* A dropout: fixes every second, then none while expected; detected at the
 * first step whose gap exceeds max_gap_s (steps at 10 Hz: within one step),
 * never while fixes are not expected. */
static void fdi_dropout_bound(void) {
  fdi_params p;
  fdi_params_default(&p);
  fdi_chan c;
  fdi_init(&c, &p, 3);
  const double y[3] = {0.1, -0.2, 0.3};
  fdi_out o;
  for (int k = 0; k <= 10; k++) step_fix(&c, &p, y, 1.0, &o, k * SEC);
  SD_CHECK(!c.isolated);
  const int64_t t_last = 10 * SEC, tick = SEC / 10;
  /* not expected: no alarm however long */
  fdi_in none = {0, 0, NULL, NULL, 0};
  for (int64_t t = t_last + tick; t <= t_last + 20 * SEC; t += tick) {
    SD_CHECK(fdi_step(&c, &p, &none, &o, t) == FDI_OK);
    SD_CHECK(o.event == FDI_EV_NONE);
  }
  fdi_init(&c, &p, 3);
  for (int k = 0; k <= 10; k++) step_fix(&c, &p, y, 1.0, &o, k * SEC);
  none.expected = 1;
  int64_t t_det = -1;
  for (int64_t t = t_last + tick; t <= t_last + 20 * SEC && t_det < 0; t += tick) {
    fdi_step(&c, &p, &none, &o, t);
    if (o.event == FDI_EV_DETECTED) {
      t_det = t;
      SD_CHECK(o.cause == FDI_CAUSE_DROPOUT && c.isolated);
      SD_CHECK(o.stat > o.thr && o.thr == p.max_gap_s);
    }
  }
  SD_CHECK(t_det > 0);
  SD_CHECK(1e-9 * (double)(t_det - t_last) > p.max_gap_s);
  SD_CHECK(1e-9 * (double)(t_det - t_last) <= p.max_gap_s + 1e-9 * (double)tick + 1e-9);
}

/* ---------------------------------------------------- false alarms */

/* Consistent innovations (y = L w, w ~ N(0, I), S = L L' correlated): the
 * full window's test alarms with probability p_fa.  M independent windows
 * give a binomial count: within 4 sigma of M p_fa.  Checked at two window
 * lengths and dimensions, and the first fix's partial test alone. */
static void fdi_false_alarm_rate(void) {
  const struct {
    int dof, N;
    double p_fa;
    int partial;
  } cs[] = {{3, 10, 0.01, 0}, {6, 5, 0.05, 0}, {3, 1, 0.02, 1}};
  rng r;
  rng_seed(&r, 3);
  for (size_t k = 0; k < sizeof cs / sizeof cs[0]; k++) {
    fdi_params p;
    fdi_params_default(&p);
    p.window_n = cs[k].N;
    p.p_fa = cs[k].p_fa;
    p.test_partial = cs[k].partial;
    const int dof = cs[k].dof, M = 20000;
    /* S = L L' with L lower triangular, 1 on the diagonal, 0.5 below */
    double L[FDI_MAX_DOF][FDI_MAX_DOF] = {{0}}, S[FDI_MAX_DOF * FDI_MAX_DOF];
    for (int i = 0; i < dof; i++)
      for (int j = 0; j <= i; j++) L[i][j] = i == j ? 1.0 : 0.5;
    for (int i = 0; i < dof; i++)
      for (int j = 0; j < dof; j++) {
        double s = 0.0;
        for (int m = 0; m < dof; m++) s += L[i][m] * L[j][m];
        S[i * dof + j] = s;
      }
    int alarms = 0;
    for (int draw = 0; draw < M; draw++) {
      fdi_chan c;
      fdi_init(&c, &p, dof);
      for (int n = 1; n <= p.window_n; n++) {
        double w[FDI_MAX_DOF], y[FDI_MAX_DOF];
        for (int i = 0; i < dof; i++) w[i] = rng_normal(&r);
        for (int i = 0; i < dof; i++) {
          y[i] = 0.0;
          for (int m = 0; m <= i; m++) y[i] += L[i][m] * w[m];
        }
        const fdi_in in = {1, 1, y, S, 0};
        fdi_out o;
        SD_CHECK(fdi_step(&c, &p, &in, &o, n * SEC) == FDI_OK);
        if (o.event == FDI_EV_DETECTED) alarms++;
      }
    }
    const double mu = M * p.p_fa, sd = sqrt(M * p.p_fa * (1.0 - p.p_fa));
    if (!(fabs(alarms - mu) <= 4.0 * sd))
      fprintf(stderr, "case %zu: %d alarms in %d windows, expected %.1f +- %.1f\n", k, alarms, M, mu, sd);
    SD_CHECK(fabs(alarms - mu) <= 4.0 * sd);
  }
}

/* ------------------------------------------------ isolation, re-admission */

/* Detected -> isolated (fuse 0 on every fix, the test goes on) -> the bias
 * gone, re-admitted after N consistent fixes (not before: it needs a full
 * window), then fused again; a bias that stays keeps it isolated. */
static void fdi_isolate_readmit(void) {
  fdi_params p;
  fdi_params_default(&p);
  const int N = p.window_n;
  fdi_chan c;
  fdi_init(&c, &p, 3);
  fdi_out o;
  int64_t t = 0;
  const double ok[3] = {0.3, -0.5, 0.2}, bad[3] = {20.0, 0.0, 0.0};
  for (int k = 0; k < N; k++) {
    step_fix(&c, &p, ok, 1.0, &o, t += SEC);
    SD_CHECK(o.fuse == 1 && o.event == FDI_EV_NONE);
  }
  step_fix(&c, &p, bad, 1.0, &o, t += SEC);
  SD_CHECK(o.event == FDI_EV_DETECTED && o.fuse == 0 && c.n_detected == 1);
  /* still biased: isolated however long */
  for (int k = 0; k < 3 * N; k++) {
    step_fix(&c, &p, bad, 1.0, &o, t += SEC);
    SD_CHECK(o.fuse == 0 && o.event == FDI_EV_NONE && c.isolated);
  }
  /* consistent again: the window holds N fixes of |y|^2 = 0.38 each, far
   * below the median of chi2(3 N); re-admitted at the N-th, not before */
  int readmit_at = 0;
  for (int k = 1; k <= 2 * N && !readmit_at; k++) {
    step_fix(&c, &p, ok, 1.0, &o, t += SEC);
    if (o.event == FDI_EV_READMITTED) {
      readmit_at = k;
      SD_CHECK(o.fuse == 1 && o.stat <= o.thr);
    } else {
      SD_CHECK(o.fuse == 0);
    }
  }
  SD_CHECK(readmit_at == N);
  SD_CHECK(!c.isolated && c.n_readmitted == 1 && c.cause == FDI_CAUSE_NONE);
  step_fix(&c, &p, ok, 1.0, &o, t += SEC);
  SD_CHECK(o.fuse == 1);
  /* after a dropout the fixes come back consistent: re-admitted after N */
  fdi_in none = {0, 1, NULL, NULL, 0};
  int det = 0;
  for (int k = 0; k < 100 && !det; k++) {
    fdi_step(&c, &p, &none, &o, t += SEC / 10);
    det = o.event == FDI_EV_DETECTED;
  }
  SD_CHECK(det && c.cause == FDI_CAUSE_DROPOUT);
  int back = 0;
  for (int k = 1; k <= N && !back; k++) {
    step_fix(&c, &p, ok, 1.0, &o, t += SEC);
    if (o.event == FDI_EV_READMITTED) back = k;
  }
  SD_CHECK(back == N);
}

/* Lost samples (a drop fault) pause the dropout clock: 1 Hz fixes, then
 * 3 s of steps at 10 Hz whose samples were lost (paused) and 3 s of steps
 * without a fix (missed): no detection with max_gap 3.5 s; the same 6 s
 * all missed is a dropout, detected within a step of max_gap. */
static void fdi_dropout_paused(void) {
  fdi_params p;
  fdi_params_default(&p);
  p.max_gap_s = 3.5;
  const double ok[3] = {0.1, -0.2, 0.3};
  for (int lost = 1; lost >= 0; lost--) {
    fdi_chan c;
    fdi_init(&c, &p, 3);
    fdi_out o;
    int64_t t = 0;
    for (int k = 0; k < 5; k++) step_fix(&c, &p, ok, 1.0, &o, t += SEC);
    const int64_t t_fix = t;
    double det_s = -1.0;
    for (int k = 1; k <= 60 && det_s < 0.0; k++) {
      const fdi_in none = {0, 1, NULL, NULL, lost && k <= 30};
      fdi_step(&c, &p, &none, &o, t += SEC / 10);
      if (o.event == FDI_EV_DETECTED) det_s = 1e-9 * (double)(t - t_fix);
    }
    if (lost) {
      SD_CHECK(det_s < 0.0 && c.n_detected == 0);
    } else {
      SD_CHECK(det_s > 3.5 && det_s <= 3.6 && c.cause == FDI_CAUSE_DROPOUT);
    }
  }
}

/* The cap: a fix enters the sum as min(e, nis_cap); a window of refusals
 * at the cap is still detected when N cap > q(N dof), but one fix alone not. */
static void fdi_cap(void) {
  fdi_params p;
  fdi_params_default(&p);
  p.nis_cap = 16.266;
  p.window_n = 25;
  fdi_chan c;
  fdi_init(&c, &p, 3);
  fdi_out o;
  const double big[3] = {1e3, 0.0, 0.0};
  step_fix(&c, &p, big, 1.0, &o, SEC);
  SD_CHECK(o.nis > 1e5 && o.stat == p.nis_cap && o.event == FDI_EV_NONE); /* q(3) at 1e-8 ~ 41 */
  int det = 0;
  for (int k = 2; k <= 25 && !det; k++) {
    step_fix(&c, &p, big, 1.0, &o, k * SEC);
    det = o.event == FDI_EV_DETECTED ? k : 0;
  }
  SD_CHECK(det > 1 && det <= 25);
  /* clearing the window forgets the past fixes */
  fdi_init(&c, &p, 3);
  step_fix(&c, &p, big, 1.0, &o, SEC);
  fdi_clear_window(&c);
  const double ok[3] = {0.1, 0.1, 0.1};
  step_fix(&c, &p, ok, 1.0, &o, 2 * SEC);
  SD_CHECK(o.n == 1 && o.stat < 1.0);
}

/* isolate 0: a detection is reported, the window emptied, the channel
 * stays admitted (fuse 1) and detects again a window later; a dropout is
 * reported once per max_gap_s. */
static void fdi_no_isolate(void) {
  fdi_params p;
  fdi_params_default(&p);
  p.isolate = 0;
  fdi_chan c;
  fdi_init(&c, &p, 3);
  fdi_out o;
  const double bad[3] = {20.0, 0.0, 0.0};
  int n_det = 0;
  for (int k = 1; k <= 3; k++) {
    step_fix(&c, &p, bad, 1.0, &o, k * SEC);
    SD_CHECK(o.fuse == 1 && !c.isolated);
    n_det += o.event == FDI_EV_DETECTED;
  }
  SD_CHECK(n_det == 3 && c.n_detected == 3); /* each fix alone beyond q(3) */
  fdi_in none = {0, 1, NULL, NULL, 0};
  n_det = 0;
  for (int64_t t = 4 * SEC; t <= 4 * SEC + 10 * SEC; t += SEC / 10) {
    fdi_step(&c, &p, &none, &o, t);
    n_det += o.event == FDI_EV_DETECTED;
    SD_CHECK(!c.isolated);
  }
  SD_CHECK(n_det == 3); /* gaps beyond 3.5 s from 3 s: at 6.6, 10.2 and 13.8 s */
}

SD_TEST_MAIN(SD_CASE(fdi_quantile_table), SD_CASE(fdi_args), SD_CASE(fdi_nis_correlated), SD_CASE(fdi_bias_bound),
             SD_CASE(fdi_bias_noisy), SD_CASE(fdi_stuck_bound), SD_CASE(fdi_noise_bound),
             SD_CASE(fdi_dropout_bound), SD_CASE(fdi_false_alarm_rate), SD_CASE(fdi_isolate_readmit),
             SD_CASE(fdi_cap), SD_CASE(fdi_no_isolate), SD_CASE(fdi_dropout_paused))
