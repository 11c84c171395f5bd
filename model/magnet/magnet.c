/* magnet.c — magnetic end effectors: dipole pairs with the near-field cap,
 * the coil's R-L current loop, the hashed-grid neighbour search (magnet.h).
 *
 * Invariants worth keeping:
 *  - Every pair's force and torques satisfy F1 = -F2 and
 *    tau1 + tau2 + r x F2 = 0 exactly in exact arithmetic, also inside the
 *    cap (the moment-arm correction) and under the contact cap (a common
 *    scale factor), so the magnets create neither momentum nor angular
 *    momentum in the world.
 *  - Pairs are produced sorted by (i, j) and every sum runs in that order (the
 *    field in tip order): nothing depends on the hash or the bucket count.
 *  - No allocation: all arrays live in the caller's workspace.
 */
#include "magnet.h"

#include "vec.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define MAG_PI 3.14159265358979323846
#define MAG_R_COINCIDENT_M 1.0e-12 /* below: direction = tip 1's axis */

const char *mag_strerror(int err) {
  switch (err) {
#define MAG_STR_(name, val, str) \
  case (val):                    \
    return (str);
    MAG_ERRNO_MAP(MAG_STR_)
#undef MAG_STR_
  default:
    return "unknown mag error";
  }
}

/* ------------------------------------------------------------ vectors */

static int finite3(const double a[3]) {
  return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

/* ------------------------------------------------------------ dipoles */

/* Field of m at distance d along the unit direction rh (from the dipole). */
static void field_dir(const double m[3], const double rh[3], double d, double B[3]) {
  const double k = MAG_MU0 / (4.0 * MAG_PI * d * d * d);
  const double a = vec_dot(m, rh);
  for (int c = 0; c < 3; c++) B[c] = k * (3.0 * a * rh[c] - m[c]);
}

/* The pure dipole pair at distance d along rh (from 1 to 2). */
static void pair_dir(const double m1[3], const double m2[3], const double rh[3], double d,
                     double F2[3], double tau1[3], double tau2[3]) {
  const double a1 = vec_dot(m1, rh), a2 = vec_dot(m2, rh), a12 = vec_dot(m1, m2);
  const double kf = 3.0 * MAG_MU0 / (4.0 * MAG_PI * d * d * d * d);
  for (int c = 0; c < 3; c++)
    F2[c] = kf * (a1 * m2[c] + a2 * m1[c] + (a12 - 5.0 * a1 * a2) * rh[c]);
  double B1[3], B2[3];
  field_dir(m1, rh, d, B1); /* field of 1 at 2 */
  field_dir(m2, rh, d, B2); /* field of 2 at 1: (m2.rh) rh is even in rh */
  vec_cross(m2, B1, tau2);
  vec_cross(m1, B2, tau1);
}

int mag_dipole_field(const double m_Am2[3], const double r_m[3], double B_T[3]) {
  if (!m_Am2 || !r_m || !B_T) return MAG_EINVAL;
  if (!finite3(m_Am2) || !finite3(r_m)) return MAG_ENONFINITE;
  const double d = vec_norm(r_m);
  if (!(d > 0.0) || !isfinite(d)) return MAG_ERANGE;
  const double rh[3] = {r_m[0] / d, r_m[1] / d, r_m[2] / d};
  field_dir(m_Am2, rh, d, B_T);
  return MAG_OK;
}

int mag_dipole_pair(const double m1_Am2[3], const double m2_Am2[3], const double r_m[3],
                    double F2_N[3], double tau1_Nm[3], double tau2_Nm[3]) {
  if (!m1_Am2 || !m2_Am2 || !r_m) return MAG_EINVAL;
  if (!finite3(m1_Am2) || !finite3(m2_Am2) || !finite3(r_m)) return MAG_ENONFINITE;
  const double d = vec_norm(r_m);
  if (!(d > 0.0) || !isfinite(d)) return MAG_ERANGE;
  const double rh[3] = {r_m[0] / d, r_m[1] / d, r_m[2] / d};
  double F[3], t1[3], t2[3];
  pair_dir(m1_Am2, m2_Am2, rh, d, F, t1, t2);
  if (F2_N) memcpy(F2_N, F, sizeof F);
  if (tau1_Nm) memcpy(tau1_Nm, t1, sizeof t1);
  if (tau2_Nm) memcpy(tau2_Nm, t2, sizeof t2);
  return MAG_OK;
}

double mag_contact_pull_N(double m_Am2, double d_m, double l_m) {
  if (!(m_Am2 > 0.0) || !(d_m > 0.0) || !(l_m > 0.0) || !isfinite(m_Am2) || !isfinite(d_m) ||
      !isfinite(l_m))
    return NAN;
  const double a = 0.5 * d_m, A = MAG_PI * a * a;
  const double Br = MAG_MU0 * m_Am2 / (A * l_m);  /* uniform magnetisation M = m / V */
  const double B = Br * l_m / sqrt(a * a + l_m * l_m); /* interface of two in contact */
  return B * B * A / (2.0 * MAG_MU0);
}

/* ------------------------------------------------------------ the model */

void mag_default_params(mag_params *p) {
  if (!p) return;
  p->r_cut_m = 1.25;
  p->r_cap_m = 0.025;
  p->f_contact_N = 41.0;
}

int mag_params_validate(const mag_params *p) {
  if (!p) return MAG_EINVAL;
  if (!isfinite(p->r_cut_m) || !isfinite(p->r_cap_m) || !isfinite(p->f_contact_N))
    return MAG_EPARAMS;
  if (!(p->r_cut_m >= MAG_R_CUT_MIN_M) || !(p->r_cap_m > 0.0) || !(p->r_cap_m < p->r_cut_m) ||
      !(p->f_contact_N > 0.0))
    return MAG_EPARAMS;
  return MAG_OK;
}

static int tip_check(const mag_tip *t) {
  if (!finite3(t->p_W) || !finite3(t->u_W) || !isfinite(t->m_Am2)) return MAG_ENONFINITE;
  for (int c = 0; c < 3; c++)
    if (fabs(t->p_W[c]) > MAG_POS_MAX_M) return MAG_ERANGE;
  if (!(fabs(vec_norm(t->u_W) - 1.0) <= MAG_AXIS_TOL)) return MAG_EAXIS;
  return MAG_OK;
}

/* The capped pair (magnet.h item 1); tips already checked. */
static void pair_capped(const mag_params *p, const mag_tip *a, const mag_tip *b, double F[3],
                        double ta[3], double tb[3]) {
  const double r[3] = {b->p_W[0] - a->p_W[0], b->p_W[1] - a->p_W[1], b->p_W[2] - a->p_W[2]};
  const double d = vec_norm(r);
  double rh[3];
  if (d < MAG_R_COINCIDENT_M) {
    memcpy(rh, a->u_W, sizeof rh);
  } else {
    for (int c = 0; c < 3; c++) rh[c] = r[c] / d;
  }
  const double m1[3] = {a->m_Am2 * a->u_W[0], a->m_Am2 * a->u_W[1], a->m_Am2 * a->u_W[2]};
  const double m2[3] = {b->m_Am2 * b->u_W[0], b->m_Am2 * b->u_W[1], b->m_Am2 * b->u_W[2]};
  const double dc = d < p->r_cap_m ? p->r_cap_m : d;
  pair_dir(m1, m2, rh, dc, F, ta, tb);
  if (d < p->r_cap_m) {
    /* tau1 + tau2 = -(dc rh) x F at the cap distance; the forces act at the
     * true distance d, so add (dc - d) rh x F, half to each magnet, to keep
     * tau1 + tau2 + r x F = 0.  Zero at d = r_cap: continuous. */
    const double arm[3] = {0.5 * (dc - d) * rh[0], 0.5 * (dc - d) * rh[1],
                           0.5 * (dc - d) * rh[2]};
    double corr[3];
    vec_cross(arm, F, corr);
    for (int c = 0; c < 3; c++) {
      ta[c] += corr[c];
      tb[c] += corr[c];
    }
  }
  const double fm = vec_norm(F);
  if (fm > p->f_contact_N) {
    const double s = p->f_contact_N / fm; /* one factor for all three keeps both laws */
    for (int c = 0; c < 3; c++) {
      F[c] *= s;
      ta[c] *= s;
      tb[c] *= s;
    }
  }
}

int mag_pair_wrench(const mag_params *p, const mag_tip *a, const mag_tip *b, double F_b_N[3],
                    double tau_a_Nm[3], double tau_b_Nm[3]) {
  if (!p || !a || !b || !F_b_N || !tau_a_Nm || !tau_b_Nm) return MAG_EINVAL;
  if (mag_params_validate(p) != MAG_OK) return MAG_EPARAMS;
  int rc = tip_check(a);
  if (rc == MAG_OK) rc = tip_check(b);
  if (rc != MAG_OK) return rc;
  pair_capped(p, a, b, F_b_N, tau_a_Nm, tau_b_Nm);
  return MAG_OK;
}

/* Field of one tip at x, capped (magnet.h, mag_field_at). */
static void tip_field_capped(const mag_params *p, const mag_tip *t, const double x[3],
                             double B[3]) {
  const double r[3] = {x[0] - t->p_W[0], x[1] - t->p_W[1], x[2] - t->p_W[2]};
  const double d = vec_norm(r);
  double rh[3];
  if (d < MAG_R_COINCIDENT_M) {
    memcpy(rh, t->u_W, sizeof rh);
  } else {
    for (int c = 0; c < 3; c++) rh[c] = r[c] / d;
  }
  const double m[3] = {t->m_Am2 * t->u_W[0], t->m_Am2 * t->u_W[1], t->m_Am2 * t->u_W[2]};
  field_dir(m, rh, d < p->r_cap_m ? p->r_cap_m : d, B);
}

/* ------------------------------------------------------------ the grid */

#define MAG_MAX_TIPS_LIMIT (1 << 26)

static uint32_t buckets_for(int n) {
  uint32_t nb = 16;
  while (nb < 2u * (uint32_t)n) nb <<= 1;
  return nb;
}

static size_t align8(size_t x) { return (x + 7u) & ~(size_t)7u; }

typedef struct layout {
  size_t cell, bucket, start, order, scratch, pairs, total;
} layout;

static int layout_of(int max_tips, int max_pairs, layout *L) {
  if (max_tips < 1 || max_tips > MAG_MAX_TIPS_LIMIT || max_pairs < 0 ||
      max_pairs > MAG_MAX_TIPS_LIMIT * 8)
    return -1;
  const size_t nt = (size_t)max_tips, nb = (size_t)buckets_for(max_tips);
  size_t o = 0;
  L->cell = o;
  o = align8(o + 3 * nt * sizeof(int64_t));
  L->bucket = o;
  o = align8(o + nt * sizeof(uint32_t));
  L->start = o;
  o = align8(o + (nb + 1) * sizeof(int));
  L->order = o;
  o = align8(o + nt * sizeof(int));
  L->scratch = o;
  o = align8(o + nt * sizeof(int));
  L->pairs = o;
  o = align8(o + (size_t)max_pairs * sizeof(mag_pair));
  L->total = o;
  return 0;
}

size_t mag_grid_bytes(int max_tips, int max_pairs) {
  layout L;
  return layout_of(max_tips, max_pairs, &L) == 0 ? L.total : 0;
}

int mag_grid_init(mag_grid *g, void *mem, size_t bytes, int max_tips, int max_pairs,
                  const mag_params *p) {
  if (!g || !mem || !p) return MAG_EINVAL;
  layout L;
  if (layout_of(max_tips, max_pairs, &L) != 0) return MAG_EINVAL;
  if (((uintptr_t)mem & 7u) != 0) return MAG_EINVAL;
  if (mag_params_validate(p) != MAG_OK) return MAG_EPARAMS;
  if (bytes < L.total) return MAG_ENOMEM;
  unsigned char *base = (unsigned char *)mem;
  memset(g, 0, sizeof *g);
  g->max_tips = max_tips;
  g->max_pairs = max_pairs;
  g->r_cut_m = p->r_cut_m;
  g->cell_m = p->r_cut_m * (1.0 + MAG_CELL_MARGIN);
  g->n = -1;
  g->tips = NULL;
  g->cell = (int64_t *)(void *)(base + L.cell);
  g->bucket = (uint32_t *)(void *)(base + L.bucket);
  g->start = (int *)(void *)(base + L.start);
  g->order = (int *)(void *)(base + L.order);
  g->scratch = (int *)(void *)(base + L.scratch);
  g->pairs = (mag_pair *)(void *)(base + L.pairs);
  g->err_tip = -1;
  return MAG_OK;
}

void mag_grid_fini(mag_grid *g) {
  if (g) g->n = -1; /* the memory is the caller's */
}

/* Cell coordinate of x: |x| <= 1e9 m and cell >= 1e-3 m keep |x / cell| <=
 * 1e12 < 2^40, so the quotient's rounding (< 2^-13 cell) and that of a
 * coordinate difference stay well inside the 1e-3 cell margin. */
static int64_t cell_of(double x, double cell) { return (int64_t)floor(x / cell); }

/* A deterministic mix of the three cell integers (splitmix64 finaliser). */
static uint32_t cell_hash(int64_t x, int64_t y, int64_t z) {
  uint64_t h = (uint64_t)x * 0x9E3779B97F4A7C15ull;
  h ^= (uint64_t)y * 0xC2B2AE3D27D4EB4Full;
  h = (h << 31) | (h >> 33);
  h ^= (uint64_t)z * 0x165667B19E3779F9ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return (uint32_t)(h >> 32);
}

/* |p_j - p_i|^2 in the documented order. */
static double dist2(const double a[3], const double b[3]) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  return (dx * dx + dy * dy) + dz * dz;
}

static void sort_ints(int *v, int n) {
  for (int k = 1; k < n; k++) {
    const int x = v[k];
    int m = k - 1;
    while (m >= 0 && v[m] > x) {
      v[m + 1] = v[m];
      m--;
    }
    v[m + 1] = x;
  }
}

static void grid_unbuild(mag_grid *g) {
  g->n = -1;
  g->tips = NULL;
  g->n_pairs = 0;
}

int mag_pairs(mag_grid *g, const mag_params *p, const mag_tip *tips, int n,
              const mag_pair **pairs, int *n_pairs) {
  if (pairs) *pairs = NULL;
  if (n_pairs) *n_pairs = 0;
  if (!g) return MAG_EINVAL;
  grid_unbuild(g);
  if (!p || n < 0 || (n > 0 && !tips) || n > g->max_tips) return MAG_EINVAL;
  g->err_tip = -1;
  g->n_pairs_needed = 0;
  if (mag_params_validate(p) != MAG_OK || p->r_cut_m != g->r_cut_m) return MAG_EPARAMS;
  for (int k = 0; k < n; k++) {
    const int rc = tip_check(&tips[k]);
    if (rc != MAG_OK) {
      g->err_tip = k;
      return rc;
    }
  }

  /* counting sort of the tips into buckets, stable in tip index */
  const uint32_t nb = buckets_for(n > 0 ? n : 1), mask = nb - 1u;
  g->n_buckets = nb;
  memset(g->start, 0, (nb + 1u) * sizeof(int));
  for (int k = 0; k < n; k++) {
    int64_t *c = &g->cell[3 * k];
    for (int a = 0; a < 3; a++) c[a] = cell_of(tips[k].p_W[a], g->cell_m);
    g->bucket[k] = cell_hash(c[0], c[1], c[2]) & mask;
    g->start[g->bucket[k] + 1u]++;
  }
  for (uint32_t b = 0; b < nb; b++) g->start[b + 1u] += g->start[b];
  for (int k = 0; k < n; k++) g->order[g->start[g->bucket[k]]++] = k;
  for (uint32_t b = nb; b > 0; b--) g->start[b] = g->start[b - 1u];
  g->start[0] = 0;

  /* each tip scans its 27 neighbour cells for higher-indexed partners */
  const double rc2 = p->r_cut_m * p->r_cut_m;
  int np = 0;
  for (int i = 0; i < n; i++) {
    const int64_t *ci = &g->cell[3 * i];
    int nc = 0;
    for (int dx = -1; dx <= 1; dx++)
      for (int dy = -1; dy <= 1; dy++)
        for (int dz = -1; dz <= 1; dz++) {
          const int64_t cx = ci[0] + dx, cy = ci[1] + dy, cz = ci[2] + dz;
          const uint32_t b = cell_hash(cx, cy, cz) & mask;
          for (int k = g->start[b]; k < g->start[b + 1u]; k++) {
            const int j = g->order[k];
            if (j <= i) continue;
            const int64_t *cj = &g->cell[3 * j];
            if (cj[0] != cx || cj[1] != cy || cj[2] != cz) continue; /* hash collision */
            if (tips[j].owner == tips[i].owner) continue;
            if (dist2(tips[i].p_W, tips[j].p_W) < rc2) g->scratch[nc++] = j;
          }
        }
    sort_ints(g->scratch, nc);
    for (int k = 0; k < nc; k++, np++) {
      if (np >= g->max_pairs) continue; /* count on to report the need */
      const int j = g->scratch[k];
      g->pairs[np].i = i;
      g->pairs[np].j = j;
      g->pairs[np].d_m = sqrt(dist2(tips[i].p_W, tips[j].p_W));
    }
  }
  if (np > g->max_pairs) {
    g->n_pairs_needed = np;
    return MAG_ENOSPC;
  }
  g->n = n;
  g->tips = tips;
  g->n_pairs = np;
  if (pairs) *pairs = g->pairs;
  if (n_pairs) *n_pairs = np;
  return MAG_OK;
}

int mag_step(mag_grid *g, const mag_params *p, const mag_tip *tips, int n, mag_wrench *out) {
  if (!g || n < 0 || n > g->max_tips || (!out && n > 0)) {
    if (g) grid_unbuild(g);
    return MAG_EINVAL;
  }
  if (n > 0) memset(out, 0, (size_t)n * sizeof *out); /* n is known to fit now */
  const mag_pair *pr = NULL;
  int np = 0;
  const int rc = mag_pairs(g, p, tips, n, &pr, &np);
  if (rc != MAG_OK) return rc;
  for (int k = 0; k < np; k++) {
    const int i = pr[k].i, j = pr[k].j;
    double F[3], ti[3], tj[3];
    pair_capped(p, &tips[i], &tips[j], F, ti, tj);
    for (int c = 0; c < 3; c++) {
      out[i].f_W[c] -= F[c];
      out[j].f_W[c] += F[c];
      out[i].tau_W[c] += ti[c];
      out[j].tau_W[c] += tj[c];
    }
  }
  return MAG_OK;
}

int mag_field_at(mag_grid *g, const mag_params *p, const mag_tip *tips, int n,
                 const double x_W[3], double B_W_T[3]) {
  if (!g || !p || !x_W || !B_W_T) return MAG_EINVAL;
  B_W_T[0] = B_W_T[1] = B_W_T[2] = 0.0;
  if (mag_params_validate(p) != MAG_OK || p->r_cut_m != g->r_cut_m) return MAG_EPARAMS;
  if (g->n < 0 || g->n != n || g->tips != tips) return MAG_ESTALE;
  if (!finite3(x_W)) return MAG_ENONFINITE;
  for (int c = 0; c < 3; c++)
    if (fabs(x_W[c]) > MAG_POS_MAX_M) return MAG_ERANGE;
  const double rc2 = p->r_cut_m * p->r_cut_m;
  const uint32_t mask = g->n_buckets - 1u;
  int64_t cx0[3];
  for (int a = 0; a < 3; a++) cx0[a] = cell_of(x_W[a], g->cell_m);
  int nc = 0;
  for (int dx = -1; dx <= 1; dx++)
    for (int dy = -1; dy <= 1; dy++)
      for (int dz = -1; dz <= 1; dz++) {
        const int64_t cx = cx0[0] + dx, cy = cx0[1] + dy, cz = cx0[2] + dz;
        const uint32_t b = cell_hash(cx, cy, cz) & mask;
        for (int k = g->start[b]; k < g->start[b + 1u]; k++) {
          const int j = g->order[k];
          const int64_t *cj = &g->cell[3 * j];
          if (cj[0] != cx || cj[1] != cy || cj[2] != cz) continue;
          if (dist2(tips[j].p_W, x_W) < rc2) g->scratch[nc++] = j;
        }
      }
  sort_ints(g->scratch, nc);
  for (int k = 0; k < nc; k++) {
    double B[3];
    tip_field_capped(p, &tips[g->scratch[k]], x_W, B);
    for (int c = 0; c < 3; c++) B_W_T[c] += B[c];
  }
  return MAG_OK;
}

/* ---------------------------------------------------- one end effector */

void mag_coil_default(mag_coil_params *p) {
  if (!p) return;
  p->m_perm_Am2 = 0.8;
  p->magnet_d_m = 0.010;
  p->magnet_l_m = 0.010;
  p->k_coil_Am2_per_A = 0.628;
  p->R_ohm = 3.3;
  p->L_H = 7.9e-3;
  p->v_max_V = 8.0;
  p->i_max_A = 1.6;
  p->tau_loop_s = 0.020;
}

int mag_coil_params_validate(const mag_coil_params *p) {
  if (!p) return MAG_EINVAL;
  const double v[9] = {p->m_perm_Am2, p->magnet_d_m, p->magnet_l_m, p->k_coil_Am2_per_A, p->R_ohm,
                       p->L_H,        p->v_max_V,    p->i_max_A,    p->tau_loop_s};
  for (int k = 0; k < 9; k++)
    if (!isfinite(v[k])) return MAG_EPARAMS;
  if (p->m_perm_Am2 < 0.0 || p->tau_loop_s < 0.0) return MAG_EPARAMS;
  for (int k = 1; k < 8; k++)
    if (!(v[k] > 0.0)) return MAG_EPARAMS;
  if (p->R_ohm * p->i_max_A > p->v_max_V) return MAG_EPARAMS;
  return MAG_OK;
}

double mag_coil_cancel_current_A(const mag_coil_params *p) {
  return -p->m_perm_Am2 / p->k_coil_Am2_per_A;
}

double mag_coil_moment(const mag_coil_params *p, int polarity, double i_A) {
  return (double)polarity * (p->m_perm_Am2 + p->k_coil_Am2_per_A * i_A);
}

int mag_port_polarity(int port, int *polarity) {
  if (!polarity) return MAG_EINVAL;
  if (port < 0 || port > 3) return MAG_EPORT;
  *polarity = port < 2 ? 1 : -1; /* +x face north out, -x face south out */
  return MAG_OK;
}

int mag_coil_validate(const mag_coil_params *p, const mag_coil_cmd *cmd, char *why,
                      size_t len) {
  if (why && len) why[0] = '\0';
  if (!p || !cmd) {
    if (why && len) snprintf(why, len, "null argument");
    return MAG_EINVAL;
  }
  if (!cmd->powered) return MAG_OK;
  const double i = cmd->i_cmd_A;
  if (isnan(i) || isinf(i)) {
    if (why && len)
      snprintf(why, len, "i_cmd_A is %s", isnan(i) ? "NaN" : (i < 0 ? "-inf" : "inf"));
    return MAG_ENONFINITE;
  }
  if (fabs(i) > p->i_max_A) {
    if (why && len)
      snprintf(why, len, "i_cmd_A = %.17g exceeds i_max_A %.17g", i, p->i_max_A);
    return MAG_ERANGE;
  }
  return MAG_OK;
}

void mag_coil_reset(mag_coil_state *s, int64_t t0_ns) {
  if (!s) return;
  memset(s, 0, sizeof *s);
  s->t_ns = t0_ns;
}

int mag_coil_init(mag_coil_state *s, const mag_coil_params *p, int64_t t0_ns) {
  if (!s || !p) return MAG_EINVAL;
  if (mag_coil_params_validate(p) != MAG_OK) return MAG_EPARAMS;
  mag_coil_reset(s, t0_ns);
  return MAG_OK;
}

void mag_coil_fini(mag_coil_state *s) { (void)s; /* nothing owned */ }

int mag_coil_step(mag_coil_state *s, const mag_coil_params *p, const mag_coil_cmd *cmd,
                  int64_t t_ns, mag_coil_out *out) {
  if (out) memset(out, 0, sizeof *out);
  if (!s || !p || !cmd || !out) return MAG_EINVAL;
  if (mag_coil_params_validate(p) != MAG_OK) return MAG_EPARAMS;
  const int rc = mag_coil_validate(p, cmd, NULL, 0);
  if (rc != MAG_OK) return rc;
  if (t_ns <= s->t_ns) return MAG_ETIME;
  const double dt = (double)(t_ns - s->t_ns) * 1e-9;
  const double R = p->R_ohm, tau_e = p->L_H / p->R_ohm;
  const double one_m_a = -expm1(-dt / tau_e); /* 1 - a, accurate for small dt */
  const double a = 1.0 - one_m_a;
  const double i0 = s->i_A;
  double v = 0.0;
  int sat = 0;
  if (cmd->powered) {
    /* g makes the error shrink by exp(-dt/tau_loop) per step (magnet.h) */
    const double g = p->tau_loop_s > 0.0 ? -expm1(-dt / p->tau_loop_s) / one_m_a : 1.0 / one_m_a;
    v = R * (i0 + g * (cmd->i_cmd_A - i0));
    if (v > p->v_max_V) {
      v = p->v_max_V;
      sat = 1;
    } else if (v < -p->v_max_V) {
      v = -p->v_max_V;
      sat = 1;
    }
  }
  /* exact solution under constant v: i(t) = i_inf + b exp(-t/tau_e) */
  const double i_inf = v / R, b = i0 - i_inf;
  const double i1 = i_inf + b * a;
  const double one_m_a2 = -expm1(-2.0 * dt / tau_e);
  const double int_i = i_inf * dt + b * tau_e * one_m_a;
  const double int_i2 = i_inf * i_inf * dt + 2.0 * i_inf * b * tau_e * one_m_a +
                        b * b * 0.5 * tau_e * one_m_a2;
  out->i_A = i1;
  out->v_V = v;
  out->e_R_J = R * int_i2;
  out->e_supply_J = v * int_i;
  out->power_W = out->e_R_J / dt;
  out->saturated = sat;
  s->i_A = i1;
  s->t_ns = t_ns;
  s->energy_J += out->e_R_J;
  s->supply_J += out->e_supply_J;
  if (out->power_W > s->max_power_W) s->max_power_W = out->power_W;
  if (sat) s->saturated_s += dt;
  return MAG_OK;
}
