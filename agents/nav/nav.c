/* nav.c — navigation module (nav.h).  Only NAV_TRUTH for now. */
#include "nav.h"

#include <math.h>
#include <stddef.h>

const char *nav_strerror(int err) {
  switch (err) {
#define NAV_STR_(name, val, str) \
  case (val):                    \
    return (str);
    NAV_ERRNO_MAP(NAV_STR_)
#undef NAV_STR_
  default:
    return "unknown nav error";
  }
}

void nav_reset(nav_state *s) {
  s->last_t_ns = 0;
  s->have_last = 0;
}

int nav_init(nav_state *s, const nav_params *p) {
  if (s == NULL || p == NULL) return NAV_EINVAL;
  if (p->mode != NAV_TRUTH) return NAV_EINVAL;
  nav_reset(s);
  return NAV_OK;
}

void nav_fini(nav_state *s) { (void)s; /* nothing owned */ }

static int nav_sample_finite(const nav_sample *in) {
  for (int i = 0; i < 3; i++)
    if (!isfinite(in->r[i]) || !isfinite(in->v[i]) || !isfinite(in->w_B[i])) return 0;
  for (int i = 0; i < 4; i++)
    if (!isfinite(in->q[i])) return 0;
  return 1;
}

int nav_step(nav_state *s, const nav_params *p, const nav_sample *in, nav_estimate *out,
             int64_t t_ns) {
  if (out == NULL) return NAV_EINVAL;
  out->valid = 0; /* every error path leaves an explicitly invalid estimate */
  if (s == NULL || p == NULL || in == NULL) return NAV_EINVAL;
  if (p->mode != NAV_TRUTH) return NAV_EINVAL;
  if (!in->valid) return NAV_ENOSAMPLE;
  /* Strictly newer: the same tick again would be the last value reused. */
  if (s->have_last && in->t_ns <= s->last_t_ns) return NAV_ESTALE;
  if (in->t_ns > t_ns) return NAV_EFUTURE;
  if (!nav_sample_finite(in)) return NAV_ENONFINITE;

  /* NAV_TRUTH: the sample is truth; pass it through bit for bit. */
  for (int i = 0; i < 3; i++) {
    out->r[i] = in->r[i];
    out->v[i] = in->v[i];
    out->w_B[i] = in->w_B[i];
  }
  for (int i = 0; i < 4; i++) out->q[i] = in->q[i];
  out->t_ns = in->t_ns;
  out->valid = 1;
  s->last_t_ns = in->t_ns;
  s->have_last = 1;
  return NAV_OK;
}
