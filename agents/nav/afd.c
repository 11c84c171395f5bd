/* afd.c — actuator fault detection (afd.h): per actuator axis, the
 * commanded against the measured effect over a sliding window. */
#include "afd.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fdi.h"

const char *afd_strerror(int err) {
  switch (err) {
#define AFD_STR_(name, val, str) \
  case (val):                    \
    return (str);
    AFD_ERRNO_MAP(AFD_STR_)
#undef AFD_STR_
  default:
    return "unknown afd error";
  }
}

const char *afd_actuator_name(int chan) { return chan / 3 == AFD_WHEEL ? "wheel" : "thruster"; }

void afd_params_default(afd_params *p) {
  memset(p, 0, sizeof *p);
  p->thr.window_n = 200;
  p->thr.sigma = 1e-3;
  p->thr.s_dead = 1e-5;
  p->whl.window_n = 100;
  p->whl.sigma = 1e-6;
  p->whl.s_dead = 1e-5;
  p->p_fa = 1e-9;
  p->p_line = 1e-3;
}

static int kind_ok(const afd_kind_params *k) {
  return k->window_n >= 8 && k->window_n <= AFD_MAX_WINDOW && k->sigma > 0.0 && isfinite(k->sigma) &&
         k->s_dead >= 0.0 && isfinite(k->s_dead);
}

int afd_params_check(const afd_params *p) {
  if (p == NULL || !kind_ok(&p->thr) || !kind_ok(&p->whl)) return AFD_EPARAMS;
  if (!(p->p_fa > 0.0 && p->p_fa < 0.5) || !(p->p_line > 0.0 && p->p_line < 0.5)) return AFD_EPARAMS;
  return AFD_OK;
}

int afd_init(afd_state *s, const afd_params *p) {
  if (s == NULL || p == NULL) return AFD_EINVAL;
  if (afd_params_check(p) != AFD_OK) return AFD_EPARAMS;
  memset(s, 0, sizeof *s);
  for (int k = 0; k < 2; k++) {
    const int N = k == AFD_WHEEL ? p->whl.window_n : p->thr.window_n;
    s->n_min[k] = N / 4 > 5 ? N / 4 : 5;
    for (int n = s->n_min[k]; n <= N; n++) {
      s->thr0[k][n] = fdi_chi2_quantile_upper(n - 1, p->p_fa);
      s->thr1[k][n] = fdi_chi2_quantile_upper(n - 2, p->p_line);
    }
  }
  return AFD_OK;
}

void afd_fini(afd_state *s) { (void)s; /* nothing owned */ }

/* The test of the last n samples of the window (afd.h): S0 of z = y - U
 * about its mean, S1 of y about its least-squares line in t, the line's
 * slope.  Two passes (means first): the levels carry arbitrary offsets. */
static void chan_test(const afd_chan *c, const afd_kind_params *kp, int kind, const afd_state *s, int chan, int n,
                      afd_det *d) {
  const int N = kp->window_n;
  double mt = 0.0, mu = 0.0, my = 0.0;
  for (int i = 0; i < n; i++) {
    const int j = (c->head - n + i + N) % N;
    mt += c->t[j];
    mu += c->u[j];
    my += c->y[j];
  }
  mt /= n;
  mu /= n;
  my /= n;
  double stt = 0.0, sty = 0.0, stu = 0.0, syy = 0.0, szz = 0.0;
  for (int i = 0; i < n; i++) {
    const int j = (c->head - n + i + N) % N;
    const double dt = c->t[j] - mt, dy = c->y[j] - my, du = c->u[j] - mu, dz = dy - du;
    stt += dt * dt;
    sty += dt * dy;
    stu += dt * du;
    syy += dy * dy;
    szz += dz * dz;
  }
  const double s2 = kp->sigma * kp->sigma;
  memset(d, 0, sizeof *d);
  d->chan = chan;
  d->n = n;
  d->stat = szz / s2;
  d->thr = s->thr0[kind][n];
  d->line_thr = s->thr1[kind][n];
  if (stt > 0.0) {
    d->out_rate = sty / stt;
    d->out_sigma = kp->sigma / sqrt(stt);
    d->cmd_rate = stu / stt;
    d->line = fmax(syy - sty * sty / stt, 0.0) / s2;
  } else {
    d->line = syy / s2;
  }
  d->stuck = fabs(d->out_rate) > fmax(3.0 * d->out_sigma, kp->s_dead);
}

/* 1 when the last n samples are the command late by L = 1 .. AFD_MAX_LAG
 * steps for some L: S0 of y - U(k - L) within q(n - 1, 1 - p_fa). */
static int late_response(const afd_chan *c, const afd_kind_params *kp, const afd_state *s, int kind, int n) {
  const int N = kp->window_n;
  for (int L = 0; L < AFD_MAX_LAG; L++) {
    double mz = 0.0;
    for (int i = 0; i < n; i++) {
      const int j = (c->head - n + i + N) % N;
      mz += c->y[j] - c->ul[j][L];
    }
    mz /= n;
    double szz = 0.0;
    for (int i = 0; i < n; i++) {
      const int j = (c->head - n + i + N) % N;
      const double dz = c->y[j] - c->ul[j][L] - mz;
      szz += dz * dz;
    }
    if (szz / (kp->sigma * kp->sigma) <= s->thr0[kind][n]) return 1;
  }
  return 0;
}

/* The output of a detected window: its samples split where the fit is best
 * -- before, z constant (the actuator responded); after, y on a line (it
 * held its output) -- and the line after the split (at least 3 samples)
 * gives the output s and its sigma (the whole window's line would mix in
 * the samples before the onset).  Once per detection: O(n^2). */
static void refine_output(const afd_chan *c, const afd_kind_params *kp, afd_det *d) {
  const int n = d->n, N = kp->window_n;
  double best = INFINITY;
  int best_j = 0;
  for (int j = 0; j + 3 <= n; j++) {
    double sz = 0.0, szz = 0.0, st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0, syy = 0.0;
    for (int i = 0; i < n; i++) {
      const int k = (c->head - n + i + N) % N;
      const double t = c->t[k] - c->t[(c->head - 1 + N) % N], y = c->y[k], z = y - c->u[k];
      if (i < j) {
        sz += z;
        szz += z * z;
      } else {
        st += t;
        sy += y;
        stt += t * t;
        sty += t * y;
        syy += y * y;
      }
    }
    const double m = n - j, vt = stt - st * st / m, cty = sty - st * sy / m, vy = syy - sy * sy / m;
    const double sse = (j > 0 ? szz - sz * sz / j : 0.0) + (vt > 0.0 ? vy - cty * cty / vt : vy);
    if (sse < best) {
      best = sse;
      best_j = j;
      d->out_rate = vt > 0.0 ? cty / vt : 0.0;
      d->out_sigma = vt > 0.0 ? kp->sigma / sqrt(vt) : INFINITY;
    }
  }
  d->onset_t_s = c->t[(c->head - n + best_j + N) % N];
  d->stuck = fabs(d->out_rate) > fmax(3.0 * d->out_sigma, kp->s_dead);
}

int afd_step(afd_state *s, const afd_params *p, const afd_in *in, afd_out *out) {
  if (s == NULL || p == NULL || in == NULL || out == NULL) return AFD_EINVAL;
  memset(out, 0, sizeof *out);
  if (!isfinite(in->t_s)) return AFD_ENONFINITE;
  for (int c = 0; c < AFD_N_CHAN; c++)
    if (!isfinite(in->du[c]) || (in->have[c] && !isfinite(in->y[c]))) return AFD_ENONFINITE;
  if (s->started && in->t_s < s->t_s) return AFD_ETIME;
  s->started = 1;
  s->t_s = in->t_s;
  afd_det cand[AFD_N_CHAN];
  int n_cand = 0;
  for (int c = 0; c < AFD_N_CHAN; c++) {
    afd_chan *ch = &s->ch[c];
    const int kind = c / 3;
    const afd_kind_params *kp = kind == AFD_WHEEL ? &p->whl : &p->thr;
    ch->U += in->du[c];
    ch->Uh[s->k % (AFD_MAX_LAG + 1)] = ch->U;
    if (in->pause[c]) {
      ch->n = 0;
      ch->head = 0;
      continue;
    }
    if (!in->have[c]) continue;
    const int N = kp->window_n;
    ch->t[ch->head] = in->t_s;
    ch->u[ch->head] = ch->U;
    ch->y[ch->head] = in->y[c];
    for (int L = 1; L <= AFD_MAX_LAG; L++) /* before the first step: U was 0 */
      ch->ul[ch->head][L - 1] = s->k >= L ? ch->Uh[(s->k - L) % (AFD_MAX_LAG + 1)] : 0.0;
    ch->head = (ch->head + 1) % N;
    if (ch->n < N) ch->n++;
    if (ch->detected || ch->n < s->n_min[kind]) continue;
    /* the whole window, then its newest half, quarter, ... down to n_min:
     * a fault that began within the window is seen once the newest part
     * after it passes, not only when the window has flushed the samples
     * before it (at most 1 + log2(N / n_min) tests a step) */
    for (int m = ch->n; m >= s->n_min[kind]; m /= 2) {
      afd_det d;
      chan_test(ch, kp, kind, s, c, m, &d);
      if (m == ch->n) {
        out->stat[c] = d.stat;
        out->thr[c] = d.thr;
      }
      if (d.stat > d.thr && d.line <= d.line_thr && !late_response(ch, kp, s, kind, m)) {
        cand[n_cand++] = d;
        break;
      }
    }
  }
  /* A lost or late command or sample hits every actuator at once, a dead
   * or stuck one a single axis: a candidate stands only while every other
   * wheel tested this step responds as commanded (the wheels are measured
   * to the tachometer's resolution and the attitude loop always commands
   * them). */
  for (int i = 0; i < n_cand; i++) {
    const int c = cand[i].chan;
    int vetoed = 0;
    for (int w = 3 * AFD_WHEEL; w < 3 * AFD_WHEEL + 3; w++)
      vetoed |= w != c && out->thr[w] > 0.0 && out->stat[w] > out->thr[w];
    if (vetoed) continue;
    s->ch[c].detected = 1;
    s->mask |= 1 << c;
    refine_output(&s->ch[c], c / 3 == AFD_WHEEL ? &p->whl : &p->thr, &cand[i]);
    out->det[out->n_det++] = cand[i];
  }
  out->mask = s->mask;
  s->k++;
  return AFD_OK;
}
