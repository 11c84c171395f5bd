/* fdi.c — windowed NIS consistency test of one sensor channel (fdi.h). */
#include "fdi.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

const char *fdi_strerror(int err) {
  switch (err) {
#define FDI_STR_(name, val, str) \
  case (val):                    \
    return (str);
    FDI_ERRNO_MAP(FDI_STR_)
#undef FDI_STR_
  default:
    return "unknown fdi error";
  }
}

const char *fdi_cause_name(fdi_cause c) {
  switch (c) {
  case FDI_CAUSE_NONE: return "none";
  case FDI_CAUSE_NIS: return "nis";
  case FDI_CAUSE_DROPOUT: return "dropout";
  }
  return "none";
}

void fdi_params_default(fdi_params *p) {
  memset(p, 0, sizeof *p);
  p->window_n = 10;
  p->p_fa = 1e-8;
  p->p_readmit = 0.5;
  p->max_gap_s = 3.5;
  p->nis_cap = INFINITY;
  p->test_partial = 1;
  p->isolate = 1;
}

int fdi_params_check(const fdi_params *p) {
  if (p == NULL) return FDI_EPARAMS;
  if (p->window_n < 1 || p->window_n > FDI_MAX_WINDOW) return FDI_EPARAMS;
  if (!(p->p_fa > 0.0 && p->p_fa < 0.5)) return FDI_EPARAMS;
  if (!(p->p_readmit > 0.0 && p->p_readmit < 1.0)) return FDI_EPARAMS;
  if (!(p->max_gap_s > 0.0)) return FDI_EPARAMS; /* +inf allowed, NaN not */
  if (!(p->nis_cap > 0.0)) return FDI_EPARAMS;
  if (p->test_partial != 0 && p->test_partial != 1) return FDI_EPARAMS;
  if (p->isolate != 0 && p->isolate != 1) return FDI_EPARAMS;
  return FDI_OK;
}

/* Regularised upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a), a > 0,
 * x >= 0: the series of P for x < a + 1, else Lentz's continued fraction of
 * Q (Numerical Recipes 6.2), each to 1e-15 relative. */
static double gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  const double lg = lgamma(a), pre = exp(-x + a * log(x) - lg);
  if (x < a + 1.0) {
    double ap = a, del = 1.0 / a, sum = del;
    for (int n = 0; n < 10000; n++) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (fabs(del) < fabs(sum) * 1e-15) break;
    }
    return 1.0 - sum * pre;
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; i++) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (fabs(del - 1.0) < 1e-15) break;
  }
  return pre * h;
}

double fdi_chi2_quantile_upper(int k, double p_upper) {
  if (k < 1 || !(p_upper > 0.0 && p_upper < 1.0)) return NAN;
  const double a = 0.5 * k;
  /* Q(a, x/2) falls from 1 to 0 in x: bracket, then bisect. */
  double lo = 0.0, hi = k + 10.0;
  while (gamma_q(a, 0.5 * hi) > p_upper) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-10 * hi; i++) {
    const double mid = 0.5 * (lo + hi);
    if (gamma_q(a, 0.5 * mid) > p_upper) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

int fdi_init(fdi_chan *c, const fdi_params *p, int dof) {
  if (c == NULL || p == NULL || dof < 1 || dof > FDI_MAX_DOF) return FDI_EINVAL;
  if (fdi_params_check(p) != FDI_OK) return FDI_EPARAMS;
  memset(c, 0, sizeof *c);
  c->dof = dof;
  for (int n = 1; n <= p->window_n; n++) c->thr[n - 1] = fdi_chi2_quantile_upper(n * dof, p->p_fa);
  c->thr_readmit = fdi_chi2_quantile_upper(p->window_n * dof, 1.0 - p->p_readmit);
  c->cause = FDI_CAUSE_NONE;
  return FDI_OK;
}

void fdi_clear_window(fdi_chan *c) {
  if (c == NULL) return;
  c->n_win = 0;
  c->head = 0;
}

void fdi_fini(fdi_chan *c) { (void)c; /* nothing owned */ }

/* y' S^-1 y by Cholesky of the symmetric S (n <= FDI_MAX_DOF); 0 or
 * FDI_ECOV (not symmetric within 1e-9 relative, or not positive definite). */
static int nis_of(int n, const double *y, const double *S, double *nis) {
  double L[FDI_MAX_DOF][FDI_MAX_DOF], z[FDI_MAX_DOF];
  for (int i = 0; i < n; i++)
    for (int j = 0; j < i; j++) {
      const double a = S[i * n + j], b = S[j * n + i];
      if (fabs(a - b) > 1e-9 * (fabs(a) + fabs(b)) + 1e-300) return FDI_ECOV;
    }
  for (int j = 0; j < n; j++) {
    double d = S[j * n + j];
    for (int k = 0; k < j; k++) d -= L[j][k] * L[j][k];
    if (!(d > 0.0)) return FDI_ECOV;
    L[j][j] = sqrt(d);
    for (int i = j + 1; i < n; i++) {
      double s = S[i * n + j];
      for (int k = 0; k < j; k++) s -= L[i][k] * L[j][k];
      L[i][j] = s / L[j][j];
    }
  }
  double e = 0.0; /* |L^-1 y|^2 */
  for (int i = 0; i < n; i++) {
    double s = y[i];
    for (int k = 0; k < i; k++) s -= L[i][k] * z[k];
    z[i] = s / L[i][i];
    e += z[i] * z[i];
  }
  if (!isfinite(e)) return FDI_ENONFINITE;
  *nis = e;
  return FDI_OK;
}

/* The window's sum, added oldest fix first (recomputed, not kept running:
 * no rounding drift over a run). */
static double window_sum(const fdi_chan *c, int N) {
  double s = 0.0;
  for (int i = 0; i < c->n_win; i++) s += c->nis[(c->head - c->n_win + i + N) % N];
  return s;
}

int fdi_step(fdi_chan *c, const fdi_params *p, const fdi_in *in, fdi_out *out, int64_t t_ns) {
  if (out != NULL) memset(out, 0, sizeof *out);
  if (c == NULL || p == NULL || in == NULL || out == NULL || c->dof < 1 || c->dof > FDI_MAX_DOF)
    return FDI_EINVAL;
  if (fdi_params_check(p) != FDI_OK) return FDI_EPARAMS;
  if (c->started && t_ns < c->t_ns) return FDI_ETIME;
  double e = 0.0;
  const int tested = in->have_fix && (in->y != NULL || in->S != NULL);
  if (tested) {
    if (in->y == NULL || in->S == NULL) return FDI_EINVAL;
    const int n = c->dof;
    for (int i = 0; i < n; i++) {
      if (!isfinite(in->y[i])) return FDI_ENONFINITE;
      for (int j = 0; j < n; j++)
        if (!isfinite(in->S[i * n + j])) return FDI_ENONFINITE;
    }
    const int r = nis_of(n, in->y, in->S, &e);
    if (r != FDI_OK) return r;
  }
  /* commit from here on */
  if (!c->started) {
    c->started = 1;
    c->last_fix_ns = t_ns;
  }
  if (!in->have_fix && in->paused && t_ns > c->t_ns && c->t_ns > 0)
    c->last_fix_ns += t_ns - c->t_ns; /* the lost step does not count toward a gap */
  c->t_ns = t_ns;
  const int N = p->window_n;
  if (!in->have_fix) {
    const double gap_s = 1e-9 * (double)(t_ns - c->last_fix_ns);
    if (!c->isolated && in->expected && gap_s > p->max_gap_s) {
      c->isolated = p->isolate;
      c->cause = p->isolate ? FDI_CAUSE_DROPOUT : FDI_CAUSE_NONE;
      c->n_detected++;
      c->last_fix_ns = t_ns; /* not isolated: the next gap counts from here */
      fdi_clear_window(c);
      out->event = FDI_EV_DETECTED;
      out->cause = FDI_CAUSE_DROPOUT;
      out->stat = gap_s;
      out->thr = p->max_gap_s;
    }
    return FDI_OK;
  }
  c->n_fix++;
  c->last_fix_ns = t_ns;
  if (!tested) { /* a fix with nothing to test it against */
    out->fuse = !c->isolated;
    return FDI_OK;
  }
  out->nis = e;
  c->nis[c->head] = e < p->nis_cap ? e : p->nis_cap;
  c->head = (c->head + 1) % N;
  if (c->n_win < N) c->n_win++;
  const double sum = window_sum(c, N);
  out->stat = sum;
  out->n = c->n_win;
  if (!c->isolated) {
    out->thr = c->thr[c->n_win - 1];
    if ((p->test_partial || c->n_win == N) && sum > out->thr) {
      c->isolated = p->isolate;
      c->cause = p->isolate ? FDI_CAUSE_NIS : FDI_CAUSE_NONE;
      c->n_detected++;
      fdi_clear_window(c);
      out->event = FDI_EV_DETECTED;
      out->cause = FDI_CAUSE_NIS;
      out->fuse = !p->isolate;
      return FDI_OK;
    }
    out->fuse = 1;
    return FDI_OK;
  }
  out->thr = c->thr_readmit;
  if (c->n_win == N && sum <= c->thr_readmit) {
    c->isolated = 0;
    c->cause = FDI_CAUSE_NONE;
    c->n_readmitted++;
    fdi_clear_window(c);
    out->event = FDI_EV_READMITTED;
    out->fuse = 1;
  }
  return FDI_OK;
}
