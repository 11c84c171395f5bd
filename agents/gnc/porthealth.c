/* porthealth.c — port health from the capture's outcome and the
 * magnetometer (porthealth.h). */
#include "porthealth.h"

#include <math.h>
#include <string.h>

const char *ph_strerror(int err) {
  switch (err) {
#define PH_STR_(name, val, str) \
  case (val): return (str);
    PH_ERRNO_MAP(PH_STR_)
#undef PH_STR_
  default: return "unknown porthealth error";
  }
}

void ph_default_params(ph_params *p) {
  p->near_m = 0.02;
  p->dwell_s = 1.0;
  p->recapture_dwell_s = 30.0;
  p->n_ref = 10;
  p->n_check = 20;
  p->f_fail = 0.5;
  p->min_signal_T = 5e-7;
}

enum { PH_WATCH = 0, PH_REF = 1, PH_WAIT_FOLD = 2, PH_FOLDED = 3 };

static int params_ok(const ph_params *p) {
  return isfinite(p->near_m) && p->near_m > 0.0 && isfinite(p->dwell_s) && p->dwell_s > 0.0 &&
         isfinite(p->recapture_dwell_s) && p->recapture_dwell_s >= p->dwell_s && p->n_ref >= 1 &&
         p->n_ref <= 1000 && p->n_check >= 1 && p->n_check <= 1000 && isfinite(p->f_fail) && p->f_fail > 0.0 &&
         p->f_fail < 1.0 && isfinite(p->min_signal_T) && p->min_signal_T > 0.0;
}

static void port_reset(ph_port *q) {
  memset(q, 0, sizeof *q);
  q->near_t0_ns = -1;
  q->f = NAN;
}

int ph_init(ph_state *s, const ph_params *p) {
  if (s == NULL) return PH_EINVAL;
  memset(s, 0, sizeof *s);
  for (int k = 0; k < PH_MAX_PORTS; k++) port_reset(&s->port[k]);
  if (p == NULL) return PH_EINVAL;
  if (!params_ok(p)) return PH_EPARAMS;
  s->p = *p;
  return PH_OK;
}

const ph_port *ph_port_info(const ph_state *s, int q) {
  return s != NULL && q >= 0 && q < PH_MAX_PORTS ? &s->port[q] : NULL;
}

static void fill_out(const ph_state *s, ph_out *o) {
  for (int k = 0; k < PH_MAX_PORTS; k++) {
    o->check[k] = s->port[k].check;
    o->failed_mask |= s->port[k].failed << k;
  }
}

/* The field of port k's magnet alone as measured: the measurement less the
 * Earth field and every other own magnet's model field. */
static void own_field(const ph_in *in, int k, double c[3]) {
  for (int a = 0; a < 3; a++) {
    c[a] = in->mag_B_T[a] - in->earth_B_T[a];
    for (int j = 0; j < in->n_ports; j++)
      if (j != k) c[a] -= in->model_B_T[j][a];
  }
}

static void accumulate(ph_port *q, const ph_in *in, int k) {
  double c[3];
  own_field(in, k, c);
  for (int a = 0; a < 3; a++) {
    q->sum_c[a] += c[a];
    q->sum_G[a] += in->model_B_T[k][a];
  }
  q->n++;
}

/* The check's verdict from the two windows' means. */
static void verdict(const ph_state *s, ph_port *q) {
  const double n = (double)q->n;
  double dG[3], dc[3], gg = 0.0, cg = 0.0;
  for (int a = 0; a < 3; a++) {
    dG[a] = q->sum_G[a] / n - q->ref_G[a];
    dc[a] = q->sum_c[a] / n - q->ref_c[a];
    gg += dG[a] * dG[a];
    cg += dc[a] * dG[a];
  }
  q->dG_T = sqrt(gg);
  if (q->dG_T < s->p.min_signal_T) { /* nothing to see: it cannot condemn the port */
    q->f = NAN;
    q->check = PH_CHECK_OK;
    return;
  }
  q->f = cg / gg;
  q->check = q->f < s->p.f_fail ? PH_CHECK_FAILED : PH_CHECK_OK;
  q->failed |= q->check == PH_CHECK_FAILED;
}

/* A sample of a port in its check (boom folded). */
static void folded_sample(ph_state *s, const ph_in *in, int k, ph_out *o) {
  ph_port *q = &s->port[k];
  if (!in->folded[k]) { /* unfolded before the end: wait for the fold again */
    q->phase = PH_WAIT_FOLD;
    return;
  }
  if (!in->mag_valid) return;
  accumulate(q, in, k);
  if (q->n >= s->p.n_check) {
    verdict(s, q);
    o->verdict[k] = 1;
    q->phase = PH_WATCH;
  }
}

static void step_port(ph_state *s, const ph_in *in, int k, ph_out *o) {
  ph_port *q = &s->port[k];
  if (in->latched[k]) q->was_latched = 1;
  else if (!in->engaged[k]) q->was_latched = 0; /* the port's engagement is over */
  switch (q->phase) {
  case PH_WATCH: {
    const double d = in->tip_dist_m[k];
    if (!in->capture[k] || in->latched[k] || !(d >= 0.0 && d <= s->p.near_m)) {
      q->near_t0_ns = -1;
      break;
    }
    if (q->near_t0_ns < 0) {
      q->near_t0_ns = in->t_ns;
      q->near_min_m = d;
    }
    q->near_min_m = fmin(q->near_min_m, d);
    const double dwell = 1e-9 * (double)(in->t_ns - q->near_t0_ns);
    if (dwell >= (q->was_latched ? s->p.recapture_dwell_s : s->p.dwell_s)) {
      o->no_attraction[k] = 1;
      q->dwell_s = dwell;
      q->near_t0_ns = -1;
      q->check = PH_CHECK_PENDING;
      q->phase = PH_REF;
      q->n = 0;
      memset(q->sum_c, 0, sizeof q->sum_c);
      memset(q->sum_G, 0, sizeof q->sum_G);
    }
    break;
  }
  case PH_REF:
    if (in->latched[k]) { /* it latched after all: nothing to check */
      q->phase = PH_WATCH;
      q->check = PH_CHECK_NONE;
      break;
    }
    if (!in->mag_valid) break;
    accumulate(q, in, k);
    if (q->n >= s->p.n_ref) {
      for (int a = 0; a < 3; a++) {
        q->ref_c[a] = q->sum_c[a] / (double)q->n;
        q->ref_G[a] = q->sum_G[a] / (double)q->n;
      }
      q->phase = PH_WAIT_FOLD;
    }
    break;
  case PH_WAIT_FOLD:
    if (!in->folded[k]) break;
    q->phase = PH_FOLDED;
    q->n = 0;
    memset(q->sum_c, 0, sizeof q->sum_c);
    memset(q->sum_G, 0, sizeof q->sum_G);
    folded_sample(s, in, k, o); /* this folded tick's sample counts */
    break;
  case PH_FOLDED:
    folded_sample(s, in, k, o);
    break;
  default: break;
  }
}

int ph_step(ph_state *s, const ph_in *in, ph_out *out) {
  if (out == NULL) return PH_EINVAL;
  memset(out, 0, sizeof *out);
  if (s == NULL) return PH_EINVAL;
  if (in == NULL || in->n_ports < 0 || in->n_ports > PH_MAX_PORTS) {
    fill_out(s, out);
    return PH_EINVAL;
  }
  if (s->stepped && in->t_ns <= s->last_t_ns) {
    fill_out(s, out);
    return PH_ESTALE;
  }
  s->stepped = 1;
  s->last_t_ns = in->t_ns;
  for (int k = 0; k < in->n_ports; k++) step_port(s, in, k, out);
  fill_out(s, out);
  return PH_OK;
}
