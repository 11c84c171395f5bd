/* test_formation.c — the formation planner (formation.h).
 *
 * Truth models: brute force over all permutations for the assignment, the
 * free-space transfer in closed form (dv = |dr|/T + |dr|/T from rest), the
 * hexagon's and the honeycomb's geometry from first principles (radius,
 * edge lengths, Euler's relation for the degree count), tips from the
 * documented port frames rotated with att.h quaternions, the feasibility
 * numbers worked by hand (comments give the arithmetic), and for the
 * dispersal the first draw worked out here and the shell's volume law.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "ehs_geom.h"
#include "formation.h"
#include "orbit.h"
#include "sd_test.h"

/* ---- helpers --------------------------------------------------------- */

static uint64_t rng_next(uint64_t *s) { /* splitmix64 */
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double rng_unit(uint64_t *s) { return (double)(rng_next(s) >> 11) * 0x1.0p-53; }
static int rng_int(uint64_t *s, int n) { return (int)(rng_next(s) % (uint64_t)n); }

static const double N_500KM = 1.10678e-3; /* [rad/s] mean motion at 500 km (orbit.h) */

/* Minimum over all permutations (Heap's algorithm): the brute-force truth.
 * Returns +inf when every permutation uses a +inf entry. */
static double brute_min(int n, const double *c) {
  int perm[8], cnt[8];
  for (int i = 0; i < n; i++) perm[i] = i, cnt[i] = 0;
  double best = INFINITY;
  for (;;) {
    double s = 0.0;
    for (int i = 0; i < n; i++) s += c[i * n + perm[i]];
    if (s < best) best = s;
    int i = 1;
    while (i < n && cnt[i] >= i) cnt[i++] = 0;
    if (i >= n) break;
    const int j = (i % 2) ? cnt[i] : 0;
    const int t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
    cnt[i]++;
  }
  return best;
}

static int is_permutation(int n, const int *p) {
  int seen[FM_MAX_SLOTS] = {0};
  for (int i = 0; i < n; i++) {
    if (p[i] < 0 || p[i] >= n || seen[p[i]]) return 0;
    seen[p[i]] = 1;
  }
  return 1;
}

static fm_params ring_params(double s) {
  fm_params p;
  fm_params_default(&p);
  p.kind = FM_HEXAGON_RING;
  p.spacing_m = s;
  return p;
}

static fm_params honeycomb_params(int rings, double s) {
  fm_params p;
  fm_params_default(&p);
  p.kind = FM_HONEYCOMB;
  p.rings = rings;
  p.spacing_m = s;
  return p;
}

static double dist3(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return vec_norm(d);
}

/* Box centre of a port from the documented bus and box sizes, not the planner:
 * 0.12315 + 0.1 m along the face normal, +-0.061255 m along y (0, 2: +y). */
static void design_box_centre(int port, double C[3]) {
  C[0] = (port < 2 ? 1.0 : -1.0) * (0.12315 + 0.100);
  C[1] = (port == 0 || port == 2) ? 0.061255 : -0.061255;
  C[2] = 0.0;
}

/* The tip of (slot, port) in LVLH from the joints: x_M = +-x_B (face), y_M =
 * +-y_B (port side), z_M = x_M x y_M; the boom at J2 = J3 = 0 along x_M, J2 a
 * rotation about z_M (quaternion from the rotation vector J2 z_M, att.h);
 * tip = C + (x - x_folded/2) d, then to LVLH with the slot's own rpy. */
static void tip_L(const fm_slot *s, const fm_end *e, double out[3]) {
  ehs_geom g;
  ehs_geom_default(&g);
  const double xf = ehs_x_folded(&g);
  const double xM[3] = {e->port < 2 ? 1.0 : -1.0, 0.0, 0.0};
  const double yM[3] = {0.0, (e->port == 0 || e->port == 2) ? 1.0 : -1.0, 0.0};
  double zM[3], rv[3], q2[4], d[3], C[3], tB[3], q[4], tl[3];
  vec_cross(xM, yM, zM);
  for (int i = 0; i < 3; i++) rv[i] = e->j2_rad * zM[i];
  att_quat_from_rotvec(rv, q2);
  att_rotate(q2, xM, d);
  design_box_centre(e->port, C);
  for (int i = 0; i < 3; i++) tB[i] = C[i] + (e->extension_m - 0.5 * xf) * d[i];
  att_quat_from_euler(s->rpy_rad, q); /* the scenario's pose angles */
  att_rotate(q, tB, tl);
  for (int i = 0; i < 3; i++) out[i] = s->r_L[i] + tl[i];
}

/* Plane normal e_n in LVLH as documented in formation.h. */
static void plane_normal(fm_plane pl, double en[3]) {
  en[0] = en[1] = en[2] = 0.0;
  if (pl == FM_PLANE_XY) en[2] = 1.0;
  else if (pl == FM_PLANE_YZ) en[0] = 1.0;
  else en[1] = -1.0;
}

/* Checks every edge and slot of a plan share: edge length, polarity (the a
 * end on a +x face facing its partner, the b end on a -x face), ports used
 * once, J3 = 0, both tips at the midpoint within 1e-9 m, attitude from the
 * rpy = q, z_B the plane normal. */
static void check_edges_and_tips(const fm_plan *plan, double s, fm_plane pl, double *max_tip_err) {
  double en[3];
  plane_normal(pl, en);
  int used[FM_MAX_SLOTS][FM_PORTS];
  memset(used, 0, sizeof used);
  double worst = 0.0;
  for (int e = 0; e < plan->n_edges; e++) {
    const fm_edge *ed = &plan->edge[e];
    const fm_slot *sa = &plan->slot[ed->a.slot], *sb = &plan->slot[ed->b.slot];
    SD_CHECK_NEAR(dist3(sa->r_L, sb->r_L), s, 1e-9 * s);
    SD_CHECK(ed->a.port == 0 || ed->a.port == 1); /* north-outward */
    SD_CHECK(ed->b.port == 2 || ed->b.port == 3); /* south-outward */
    /* geometric face: the partner lies on the +x side of a, the -x side of b */
    double d_L[3], d_B[3];
    for (int i = 0; i < 3; i++) d_L[i] = sb->r_L[i] - sa->r_L[i];
    att_rotate_inv(sa->q_LB, d_L, d_B);
    SD_CHECK(d_B[0] > 0.0);
    for (int i = 0; i < 3; i++) d_L[i] = -d_L[i];
    att_rotate_inv(sb->q_LB, d_L, d_B);
    SD_CHECK(d_B[0] < 0.0);
    SD_CHECK(!used[ed->a.slot][ed->a.port]);
    SD_CHECK(!used[ed->b.slot][ed->b.port]);
    used[ed->a.slot][ed->a.port] = used[ed->b.slot][ed->b.port] = 1;
    SD_CHECK(plan->slot[ed->a.slot].edge_of_port[ed->a.port] == e);
    SD_CHECK(plan->slot[ed->b.slot].edge_of_port[ed->b.port] == e);
    SD_CHECK(ed->a.j3_rad == 0.0 && ed->b.j3_rad == 0.0);
    SD_CHECK(fabs(ed->a.j2_rad) <= EHS_J2_LIMIT_DEG * M_PI / 180.0);
    SD_CHECK(fabs(ed->b.j2_rad) <= EHS_J2_LIMIT_DEG * M_PI / 180.0);
    double mid[3], ta[3], tb[3];
    for (int i = 0; i < 3; i++) mid[i] = 0.5 * (sa->r_L[i] + sb->r_L[i]);
    tip_L(sa, &ed->a, ta);
    tip_L(sb, &ed->b, tb);
    SD_CHECK(dist3(ta, mid) < 1e-9);
    SD_CHECK(dist3(tb, mid) < 1e-9);
    SD_CHECK(dist3(ed->meet_L, mid) < 1e-12 * (1.0 + s));
    worst = fmax(worst, fmax(dist3(ta, mid), dist3(tb, mid)));
  }
  for (int k = 0; k < plan->n_slots; k++) {
    const fm_slot *sl = &plan->slot[k];
    double q[4], zb[3];
    const double z_B[3] = {0.0, 0.0, 1.0};
    att_quat_from_euler(sl->rpy_rad, q);
    SD_CHECK(att_error_angle(sl->q_LB, q) < 1e-12);
    att_rotate(sl->q_LB, z_B, zb);
    SD_CHECK(dist3(zb, en) < 1e-12);
    int hi = 0, deg = 0;
    for (int p = 0; p < FM_PORTS; p++) {
      SD_CHECK((sl->edge_of_port[p] >= 0) == used[k][p]);
      if (used[k][p]) hi = p + 1, deg++;
    }
    SD_CHECK(sl->ports_needed == hi);
    SD_CHECK(sl->degree == deg);
  }
  if (max_tip_err) *max_tip_err = worst;
}

/* ---- Hungarian against brute force ----------------------------------- */

static void hungarian_brute_force(void) {
  uint64_t seed = 12345;
  fm_hungarian_ws ws;
  double c[64];
  int col[8], col2[8];
  int cases = 0, max_n = 8;
  for (int n = 1; n <= max_n; n++) {
    const int trials = n <= 5 ? 400 : n == 6 ? 150 : n == 7 ? 40 : 12;
    for (int t = 0; t < trials; t++) {
      const int kind = t % 7;
      double a[8], b[8];
      for (int i = 0; i < n; i++) a[i] = rng_unit(&seed) * 10.0, b[i] = rng_unit(&seed) * 10.0;
      for (int i = 0; i < n * n; i++) {
        const int r = i / n, k = i % n;
        switch (kind) {
        case 0: c[i] = rng_unit(&seed) * 100.0; break;               /* generic */
        case 1: c[i] = (double)rng_int(&seed, 3); break;             /* many ties */
        case 2: c[i] = 7.0; break;                                   /* all equal */
        case 3: c[i] = (double)((int)(a[r]) + (int)(b[k])); break;   /* rank one: all optimal */
        case 4: c[i] = rng_int(&seed, 3) == 0 ? INFINITY : (double)rng_int(&seed, 5); break;
        case 5: c[i] = (r == k) ? 1e9 : (double)rng_int(&seed, 100) * 1e-3; break; /* scales */
        default: c[i] = (double)rng_int(&seed, 1000) - 500.0; break; /* negative costs */
        }
      }
      double tot = NAN;
      const int rc = fm_hungarian(n, c, &ws, col, &tot);
      const double truth = brute_min(n, c);
      if (isinf(truth)) {
        SD_CHECK(rc == FM_EPORTS); /* no permutation avoids +inf */
      } else {
        SD_CHECK(rc == FM_OK);
        SD_CHECK(is_permutation(n, col));
        double s = 0.0;
        for (int i = 0; i < n; i++) s += c[i * n + col[i]];
        SD_CHECK(s == tot);
        /* integer-valued kinds are exact; the generic reals to rounding */
        SD_CHECK_NEAR(tot, truth, kind == 0 || kind == 5 ? 1e-9 * (1.0 + fabs(truth)) : 0.0);
        /* deterministic: the same answer again, bit for bit */
        double tot2 = NAN;
        SD_CHECK(fm_hungarian(n, c, &ws, col2, &tot2) == FM_OK);
        SD_CHECK(memcmp(col, col2, (size_t)n * sizeof col[0]) == 0 && tot == tot2);
      }
      cases++;
    }
  }
  printf("hungarian vs brute force: %d matrices, n = 1..%d\n", cases, max_n);
  SD_CHECK(cases > 2000);
}

/* A case where the greedy (each row its cheapest free column) loses: the
 * optimum is the anti-diagonal, 2 + 2 = 4 < greedy 1 + 10 = 11. */
static void hungarian_not_greedy(void) {
  const double c[4] = {1.0, 2.0, 2.0, 10.0};
  fm_hungarian_ws ws;
  int col[2];
  double tot;
  SD_CHECK(fm_hungarian(2, c, &ws, col, &tot) == FM_OK);
  SD_CHECK(col[0] == 1 && col[1] == 0);
  SD_CHECK(tot == 4.0);
}

static void hungarian_errors(void) {
  fm_hungarian_ws ws;
  int col[4];
  double c[4] = {1, 2, 3, 4};
  SD_CHECK(fm_hungarian(0, c, &ws, col, NULL) == FM_EINVAL);
  SD_CHECK(fm_hungarian(2, NULL, &ws, col, NULL) == FM_EINVAL);
  SD_CHECK(fm_hungarian(2, c, NULL, col, NULL) == FM_EINVAL);
  SD_CHECK(fm_hungarian(2, c, &ws, NULL, NULL) == FM_EINVAL);
  SD_CHECK(fm_hungarian(FM_MAX_SLOTS + 1, c, &ws, col, NULL) == FM_ECAPACITY);
  c[2] = NAN;
  SD_CHECK(fm_hungarian(2, c, &ws, col, NULL) == FM_ENONFINITE);
  c[2] = -INFINITY;
  SD_CHECK(fm_hungarian(2, c, &ws, col, NULL) == FM_ENONFINITE);
  const double inf_row[4] = {INFINITY, INFINITY, 1.0, 2.0};
  SD_CHECK(fm_hungarian(2, inf_row, &ws, col, NULL) == FM_EPORTS);
  SD_CHECK(strcmp(fm_strerror(FM_EPORTS), "more links than EHS: no assignment gives every slot "
                                          "the ports it needs") == 0);
  SD_CHECK(strcmp(fm_strerror(12345), "unknown formation error") == 0);
}

/* 64 x 64 with a known optimum: c_ij = |i - j| + 1 has the identity as its
 * unique optimum (total n); a large case that must still be exact. */
static void hungarian_large(void) {
  static double c[FM_MAX_SLOTS * FM_MAX_SLOTS];
  const int n = FM_MAX_SLOTS;
  uint64_t seed = 7;
  int perm[FM_MAX_SLOTS], col[FM_MAX_SLOTS];
  for (int i = 0; i < n; i++) perm[i] = i;
  for (int i = n - 1; i > 0; i--) { /* hide the identity under a column shuffle */
    const int j = rng_int(&seed, i + 1), t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
  }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) c[i * n + perm[j]] = fabs((double)(i - j)) + 1.0;
  fm_hungarian_ws ws;
  double tot;
  SD_CHECK(fm_hungarian(n, c, &ws, col, &tot) == FM_OK);
  SD_CHECK(tot == (double)n);
  for (int i = 0; i < n; i++) SD_CHECK(col[i] == perm[i]);
}

/* ---- assignment on CW costs ------------------------------------------ */

static void assign_identity_cw(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  const fm_params pr[2] = {ring_params(10.0), honeycomb_params(2, 10.0)};
  static fm_plan plan;
  static fm_workspace ws;
  uint64_t seed = 99;
  for (int k = 0; k < 2; k++) {
    SD_CHECK(fm_build(&pr[k], &v, &plan, NULL, 0) == FM_OK);
    const int n = plan.n_slots;
    int ports[FM_MAX_SLOTS], slot[FM_MAX_SLOTS], perm[FM_MAX_SLOTS];
    double r[FM_MAX_SLOTS][3], vel[FM_MAX_SLOTS][3];
    for (int i = 0; i < n; i++) perm[i] = i;
    for (int pass = 0; pass < 2; pass++) {
      if (pass == 1) { /* shuffled: agent i starts near slot perm[i] */
        for (int i = n - 1; i > 0; i--) {
          const int j = rng_int(&seed, i + 1), t = perm[i];
          perm[i] = perm[j];
          perm[j] = t;
        }
      }
      for (int i = 0; i < n; i++) {
        ports[i] = 4;
        for (int c = 0; c < 3; c++) {
          r[i][c] = plan.slot[perm[i]].r_L[c] + (rng_unit(&seed) - 0.5) * 1.0; /* within 0.5 m */
          vel[i][c] = (rng_unit(&seed) - 0.5) * 1e-3;
        }
      }
      for (int m = 0; m < 2; m++) {
        const double nr = m == 0 ? 0.0 : N_500KM;
        double dv = -1.0;
        const int rc = fm_assign(&plan, n, ports, (const double(*)[3])r, (const double(*)[3])vel,
                                 600.0, nr, &ws, slot, &dv);
        SD_CHECK(rc == FM_OK);
        for (int i = 0; i < n; i++) SD_CHECK(slot[i] == perm[i]);
        /* the total is the identity's own: sum of its CW transfers */
        double id = 0.0;
        for (int i = 0; i < n; i++) {
          const double *g = plan.slot[perm[i]].r_L;
          const double x0[6] = {r[i][0], r[i][1], r[i][2], vel[i][0], vel[i][1], vel[i][2]};
          const double xf[6] = {g[0], g[1], g[2], 0.0, 0.0, 0.0};
          orbit_cw_transfer tr;
          SD_CHECK(orbit_cw_transfer2(nr, 600.0, x0, xf, &tr) == ORBIT_OK);
          id += tr.dv_total_mps;
        }
        SD_CHECK_NEAR(dv, id, 1e-12 * (double)n);
      }
    }
  }
}

/* Free space from rest: each agent's two impulses are |dr|/T each (start
 * and stop), so the cost matrix is 2 |r_i - slot_j| / T in closed form. */
static void assign_free_space_closed_form(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  fm_params p = ring_params(10.0);
  static fm_plan plan;
  static fm_workspace ws;
  SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
  uint64_t seed = 5;
  double r[6][3], vel[6][3] = {{0}};
  int ports[6] = {4, 4, 4, 4, 4, 4}, slot[6];
  for (int i = 0; i < 6; i++)
    for (int c = 0; c < 3; c++) r[i][c] = (rng_unit(&seed) - 0.5) * 60.0;
  const double T = 300.0;
  double dv;
  SD_CHECK(fm_assign(&plan, 6, ports, (const double(*)[3])r, (const double(*)[3])vel, T, 0.0, &ws,
                     slot, &dv) == FM_OK);
  double c[36];
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      c[i * 6 + j] = 2.0 * dist3(r[i], plan.slot[j].r_L) / T;
      SD_CHECK_NEAR(ws.cost[i * 6 + j], c[i * 6 + j], 1e-12);
    }
  SD_CHECK_NEAR(dv, brute_min(6, c), 1e-12);
  printf("free space ring, 6 agents in a 60 m box, T = %g s: total dv %.6f m/s\n", T, dv);
}

/* CW costs, random starts with velocities: Hungarian total = brute force over
 * all 720 permutations of orbit_cw_transfer2 costs; with port limits
 * (honeycomb R = 1: class A slots need 4 ports, B slots 2). */
static void assign_cw_brute_force(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  static fm_workspace ws;
  uint64_t seed = 2024;
  int worse_greedy = 0;
  for (int trial = 0; trial < 40; trial++) {
    fm_params p = (trial % 2) ? honeycomb_params(1, 10.0) : ring_params(8.0);
    p.plane = (fm_plane)(trial % 3);
    p.centre_L[1] = 20.0 * (double)(trial % 5);
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
    double r[6][3], vel[6][3], c[36];
    int ports[6], slot[6];
    for (int i = 0; i < 6; i++) {
      /* honeycomb R = 1 needs 4, 3, 4, 2, 3, 3 ports (slots 0..5): 2 agents
       * with 4, 3 with 3, 1 with 2 just fit */
      ports[i] = (trial % 2) ? (i < 2 ? 4 : i < 5 ? 3 : 2) : 3;
      for (int k = 0; k < 3; k++) {
        r[i][k] = p.centre_L[k] + (rng_unit(&seed) - 0.5) * 80.0;
        vel[i][k] = (rng_unit(&seed) - 0.5) * 0.05;
      }
    }
    const double T = 900.0;
    for (int i = 0; i < 6; i++) {
      const double x0[6] = {r[i][0], r[i][1], r[i][2], vel[i][0], vel[i][1], vel[i][2]};
      for (int j = 0; j < 6; j++) {
        const double xf[6] = {plan.slot[j].r_L[0], plan.slot[j].r_L[1], plan.slot[j].r_L[2], 0, 0, 0};
        orbit_cw_transfer tr;
        SD_CHECK(orbit_cw_transfer2(N_500KM, T, x0, xf, &tr) == ORBIT_OK);
        c[i * 6 + j] = ports[i] >= plan.slot[j].ports_needed ? tr.dv_total_mps : INFINITY;
      }
    }
    double dv = NAN;
    const int rc = fm_assign(&plan, 6, ports, (const double(*)[3])r, (const double(*)[3])vel, T,
                             N_500KM, &ws, slot, &dv);
    SD_CHECK(rc == FM_OK);
    if (rc != FM_OK) {
      fprintf(stderr, "trial %d: %s\n", trial, fm_strerror(rc));
      continue;
    }
    SD_CHECK(is_permutation(6, slot));
    for (int i = 0; i < 6; i++) SD_CHECK(ports[i] >= plan.slot[slot[i]].ports_needed);
    SD_CHECK_NEAR(dv, brute_min(6, c), 1e-12 * (1.0 + dv));
    /* greedy in agent order, for the record: never better, often worse */
    int taken[6] = {0};
    double g = 0.0;
    for (int i = 0; i < 6; i++) {
      int bj = -1;
      for (int j = 0; j < 6; j++)
        if (!taken[j] && (bj < 0 || c[i * 6 + j] < c[i * 6 + bj])) bj = j;
      taken[bj] = 1;
      g += c[i * 6 + bj];
    }
    SD_CHECK(g >= dv - 1e-12);
    worse_greedy += g > dv * (1.0 + 1e-9);
  }
  printf("CW assignment = brute force on 40 cases; greedy worse in %d\n", worse_greedy);
}

static void assign_errors(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  fm_params p = ring_params(10.0);
  static fm_plan plan;
  static fm_workspace ws;
  SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
  double r[6][3] = {{0}}, vel[6][3] = {{0}};
  int ports[6] = {4, 4, 4, 4, 4, 4}, slot[6];
  for (int i = 0; i < 6; i++) r[i][0] = (double)i;
  const double(*rc)[3] = (const double(*)[3])r, (*vc)[3] = (const double(*)[3])vel;
  SD_CHECK(fm_assign(&plan, 5, ports, rc, vc, 600, 0, &ws, slot, NULL) == FM_ECOUNT);
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 0.0, 0, &ws, slot, NULL) == FM_ETRANSFER);
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 600, -1e-3, &ws, slot, NULL) == FM_ETRANSFER);
  /* n T = 2 pi: the in-plane CW targeting is singular */
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 2.0 * M_PI / N_500KM, N_500KM, &ws, slot, NULL) ==
           FM_ETRANSFER);
  SD_CHECK(fm_assign(NULL, 6, ports, rc, vc, 600, 0, &ws, slot, NULL) == FM_EINVAL);
  r[2][1] = NAN;
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 600, 0, &ws, slot, NULL) == FM_ENONFINITE);
  r[2][1] = 0.0;
  ports[3] = 2; /* the ring needs port 2 everywhere */
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 600, 0, &ws, slot, NULL) == FM_EPORTS);
  ports[3] = 5;
  SD_CHECK(fm_assign(&plan, 6, ports, rc, vc, 600, 0, &ws, slot, NULL) == FM_EINVAL);
}

/* ---- geometry -------------------------------------------------------- */

static void hexagon_geometry(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  double worst = 0.0;
  for (int pl = 0; pl < 3; pl++) {
    fm_params p = ring_params(10.0);
    p.plane = (fm_plane)pl;
    p.centre_L[0] = 3.0, p.centre_L[1] = -40.0, p.centre_L[2] = 7.5;
    char err[256];
    SD_CHECK(fm_build(&p, &v, &plan, err, sizeof err) == FM_OK);
    SD_CHECK(plan.n_slots == 6 && plan.n_edges == 6);
    double en[3];
    plane_normal(p.plane, en);
    for (int k = 0; k < 6; k++) {
      const fm_slot *s = &plan.slot[k];
      double d[3];
      for (int i = 0; i < 3; i++) d[i] = s->r_L[i] - p.centre_L[i];
      SD_CHECK_NEAR(vec_norm(d), 10.0, 1e-12); /* circumradius = side */
      SD_CHECK_NEAR(vec_dot(d, en), 0.0, 1e-12); /* in the plane */
      SD_CHECK(s->degree == 2 && s->ports_needed == 3);
      SD_CHECK(s->edge_of_port[0] >= 0 && s->edge_of_port[2] >= 0);
      SD_CHECK(s->edge_of_port[1] < 0 && s->edge_of_port[3] < 0);
      /* neighbours k +- 1 at the side length, the others farther */
      for (int j = 0; j < 6; j++) {
        if (j == k) continue;
        const int adj = (j == (k + 1) % 6) || (k == (j + 1) % 6);
        const double dd = dist3(s->r_L, plan.slot[j].r_L);
        if (adj) SD_CHECK_NEAR(dd, 10.0, 1e-12);
        else SD_CHECK(dd > 17.0); /* 10 sqrt 3 or 20 */
      }
    }
    /* every edge joins ring neighbours, J2 near +30.7 deg: the boom from
     * C = (0.22315, 0.061255) to M = 5 (cos 30, sin 30) is at
     * atan2(2.5 - 0.061255, 4.330127 - 0.22315) = 30.70 deg */
    for (int e = 0; e < 6; e++) {
      const fm_edge *ed = &plan.edge[e];
      const int a = ed->a.slot, b = ed->b.slot;
      SD_CHECK((a + 1) % 6 == b || (b + 1) % 6 == a);
      SD_CHECK_NEAR(ed->a.j2_rad * 180.0 / M_PI, 30.7020679724474, 1e-9);
      SD_CHECK_NEAR(ed->b.j2_rad * 180.0 / M_PI, 30.7020679724474, 1e-9);
    }
    double w;
    check_edges_and_tips(&plan, 10.0, p.plane, &w);
    worst = fmax(worst, w);
  }
  printf("hexagon ring: 6 slots at 10 m, J2 = %.4f deg, extension %.6f m, tip error %.2e m\n",
         plan.edge[0].a.j2_rad * 180.0 / M_PI, plan.edge[0].a.extension_m, worst);
}

static void honeycomb_geometry(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  for (int R = 1; R <= 3; R++) {
    for (int pl = 0; pl < 3; pl++) {
      fm_params p = honeycomb_params(R, 10.0);
      p.plane = (fm_plane)pl;
      p.centre_L[0] = -12.0, p.centre_L[1] = 5.0, p.centre_L[2] = 1.0;
      char err[256] = "";
      const int rc = fm_build(&p, &v, &plan, err, sizeof err);
      SD_CHECK(rc == FM_OK);
      if (rc != FM_OK) {
        fprintf(stderr, "%s\n", err);
        continue;
      }
      const int n = plan.n_slots, ne = plan.n_edges;
      SD_CHECK(n == 6 * R * R);          /* 6, 24, 54 */
      SD_CHECK(ne == 9 * R * R - 3 * R); /* 6, 30, 72 */
      /* every pair at exactly the spacing is an edge and vice versa; no pair
       * closer than the spacing (brute force over all pairs) */
      int close = 0;
      double dmin = INFINITY;
      for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
          const double d = dist3(plan.slot[i].r_L, plan.slot[j].r_L);
          dmin = fmin(dmin, d);
          if (fabs(d - 10.0) < 1e-9) {
            close++;
            int found = 0;
            for (int e = 0; e < ne; e++)
              found |= (plan.edge[e].a.slot == i && plan.edge[e].b.slot == j) ||
                       (plan.edge[e].a.slot == j && plan.edge[e].b.slot == i);
            SD_CHECK(found);
          }
        }
      SD_CHECK(close == ne);
      SD_CHECK_NEAR(dmin, 10.0, 1e-9);
      /* degrees: 2 or 3; Euler/handshake: #deg3 = 2E - 2V = 6R^2 - 6R */
      int d2 = 0, d3 = 0;
      double cen[3] = {0, 0, 0};
      for (int i = 0; i < n; i++) {
        const fm_slot *s = &plan.slot[i];
        SD_CHECK(s->degree == 2 || s->degree == 3);
        d2 += s->degree == 2;
        d3 += s->degree == 3;
        for (int c = 0; c < 3; c++) cen[c] += s->r_L[c] / (double)n;
        SD_CHECK(s->ports_needed <= FM_PORTS);
        /* same attitude everywhere: x_B = e_u */
        SD_CHECK(att_error_angle(s->q_LB, plan.slot[0].q_LB) < 1e-12);
        if (s->degree == 3) SD_CHECK(s->ports_needed == (s->lattice_class == 0 ? 4 : 3));
      }
      SD_CHECK(d3 == 6 * R * R - 6 * R && d2 == 6 * R);
      SD_CHECK(dist3(cen, p.centre_L) < 1e-9);
      /* bipartite, and a class-A end's +x port edge runs along +x_B */
      for (int e = 0; e < ne; e++) {
        const fm_edge *ed = &plan.edge[e];
        const fm_slot *sa = &plan.slot[ed->a.slot], *sb = &plan.slot[ed->b.slot];
        SD_CHECK(sa->lattice_class != sb->lattice_class);
        if (sa->lattice_class == 0) {
          double d_L[3], d_B[3];
          for (int c = 0; c < 3; c++) d_L[c] = (sb->r_L[c] - sa->r_L[c]) / 10.0;
          att_rotate_inv(sa->q_LB, d_L, d_B);
          SD_CHECK_NEAR(d_B[0], 1.0, 1e-12);
          SD_CHECK(ed->a.port == 0 && ed->b.port == 2);
          /* J2 = atan2(0 - 0.061255, 5 - 0.22315) on both ends (hand) */
          SD_CHECK_NEAR(ed->a.j2_rad, atan2(-0.061255, 5.0 - 0.22315), 1e-12);
          SD_CHECK_NEAR(ed->b.j2_rad, atan2(-0.061255, 5.0 - 0.22315), 1e-12);
        } else { /* B's +x ports at +-60 deg, A's -x ports at +-60 deg off -x_B:
                  * M_B - C_B = 5 (cos 60, sin 60) - (0.22315, 0.061255) in the
                  * mount frame -> J2 = atan2(4.330127 - 0.061255, 2.5 - 0.22315)
                  * = 61.93 deg on both ends */
          const double j2 = atan2(5.0 * sqrt(3.0) / 2.0 - 0.061255, 2.5 - 0.22315);
          SD_CHECK_NEAR(ed->a.j2_rad, j2, 1e-12);
          SD_CHECK_NEAR(ed->b.j2_rad, j2, 1e-12);
        }
      }
      /* root: slot 0 nearest the centre */
      for (int i = 0; i < n; i++)
        SD_CHECK(dist3(plan.slot[0].r_L, p.centre_L) <= dist3(plan.slot[i].r_L, p.centre_L) + 1e-12);
      double w;
      check_edges_and_tips(&plan, 10.0, p.plane, &w);
      printf("honeycomb R=%d plane %s: %d slots, %d edges, degree 2/3: %d/%d, tip error %.2e m\n",
             R, fm_plane_name(p.plane), n, ne, d2, d3, w);
    }
  }
}

/* The reach rule's closed form (hand): ring, e = (cos 30, sin 30), C =
 * (0.22315, 0.061255): e.C = 0.223880, |C|^2 = 0.053549, L = 5.026 - 0.02 -
 * 0.095 = 4.911 -> s_max = 2 (e.C + sqrt((e.C)^2 - |C|^2 + L^2)) =
 * 10.269065 m.  Honeycomb: the 60 deg side edges, e.C = 0.164622 ->
 * 10.145860 m.  Just inside builds, just outside is refused. */
static void reach_limit(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  const double smax[2] = {10.269064624745313, 10.145859988949548};
  for (int k = 0; k < 2; k++) {
    fm_params p = k == 0 ? ring_params(10.0) : honeycomb_params(3, 10.0);
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
    SD_CHECK_NEAR(plan.max_spacing_m, smax[k], 1e-9);
    SD_CHECK_NEAR(plan.min_spacing_m, 0.691641077438291, 1e-9); /* 2 hypot(0.32315, 0.12315) */
    p.spacing_m = smax[k] - 1e-6;
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
    double ext = 0.0;
    for (int e = 0; e < plan.n_edges; e++)
      ext = fmax(ext, fmax(plan.edge[e].a.extension_m, plan.edge[e].b.extension_m));
    SD_CHECK(ext <= 5.006 && ext > 5.006 - 1e-5);
    p.spacing_m = smax[k] + 1e-6;
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_EREACH);
    p.spacing_m = 0.6916;
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_EREACH);
    p.spacing_m = 0.6917;
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
    printf("%s: spacing_m in [%.6f, %.6f] m\n", fm_kind_name(p.kind), plan.min_spacing_m,
           plan.max_spacing_m);
  }
}

/* ---- docking order --------------------------------------------------- */

static void order_connected(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  for (int k = 0; k < 4; k++) {
    fm_params p = k == 0 ? ring_params(10.0) : honeycomb_params(k, 10.0);
    SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
    const int n = plan.n_slots, ne = plan.n_edges;
    fm_step ord[FM_MAX_EDGES];
    int nt = -1;
    SD_CHECK(fm_order(&plan, ord, &nt) == FM_OK);
    SD_CHECK(memcmp(ord, plan.order, (size_t)ne * sizeof ord[0]) == 0 && nt == plan.n_tree);
    SD_CHECK(nt == n - 1); /* a spanning tree */
    int in[FM_MAX_SLOTS] = {0}, seen[FM_MAX_EDGES] = {0};
    in[0] = 1; /* the root */
    for (int i = 0; i < ne; i++) {
      const fm_step *st = &ord[i];
      SD_CHECK(st->edge >= 0 && st->edge < ne && !seen[st->edge]);
      seen[st->edge] = 1;
      const int a = plan.edge[st->edge].a.slot, b = plan.edge[st->edge].b.slot;
      if (i < nt) { /* grows the structure by one slot, attached to it */
        SD_CHECK(st->joiner_slot >= 0);
        SD_CHECK(in[st->anchor_slot] && !in[st->joiner_slot]);
        SD_CHECK((a == st->anchor_slot && b == st->joiner_slot) ||
                 (b == st->anchor_slot && a == st->joiner_slot));
        in[st->joiner_slot] = 1;
      } else { /* closes a cycle: both ends already in, after every tree edge */
        SD_CHECK(st->joiner_slot == -1);
        SD_CHECK(in[a] && in[b]);
      }
    }
    for (int s = 0; s < n; s++) SD_CHECK(in[s]);
    if (k == 0) { /* the ring: the closing edge last, opposite the root (slots 3-4) */
      SD_CHECK(ne - nt == 1);
      const int a = plan.edge[ord[5].edge].a.slot, b = plan.edge[ord[5].edge].b.slot;
      SD_CHECK((a == 3 && b == 4) || (a == 4 && b == 3));
    }
    printf("%s R=%d: %d tree dockings, then %d cycle-closing\n", fm_kind_name(p.kind), p.rings, nt,
           ne - nt);
  }
}

/* ---- completion ------------------------------------------------------ */

static void complete_cases(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan plan;
  fm_params p = ring_params(10.0);
  SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
  const int slot_of_agent[6] = {3, 0, 5, 1, 4, 2};
  int agent_of[6];
  for (int i = 0; i < 6; i++) agent_of[slot_of_agent[i]] = i;
  double r[6][3];
  for (int i = 0; i < 6; i++) memcpy(r[i], plan.slot[slot_of_agent[i]].r_L, sizeof r[i]);
  fm_latch L[8];
  for (int e = 0; e < 6; e++) {
    const fm_edge *ed = &plan.edge[e];
    fm_latch l = {agent_of[ed->a.slot], ed->a.port, agent_of[ed->b.slot], ed->b.port};
    if (e % 2) { /* either way round */
      fm_latch t = {l.agent_b, l.port_b, l.agent_a, l.port_a};
      l = t;
    }
    L[e] = l;
  }
  const double(*rc)[3] = (const double(*)[3])r;
  fm_status st;
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, L, 6, rc, 0.05, &st) == 1);
  SD_CHECK(st.complete == 1 && st.edges == 6 && st.edges_latched == 6 && st.edges_in_tol == 6);
  SD_CHECK(st.max_edge_error_m < 1e-12);
  /* an extra latch that is not planned is ignored */
  L[6] = (fm_latch){0, 1, 1, 3};
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, L, 7, rc, 0.05, &st) == 1);
  /* one latch missing */
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, L + 1, 5, rc, 0.05, &st) == 0);
  SD_CHECK(st.edges_latched == 5 && st.complete == 0);
  /* right agents, a port of the wrong face */
  fm_latch bad[6];
  memcpy(bad, L, sizeof bad);
  bad[2].port_a = bad[2].port_a ^ 2;
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, bad, 6, rc, 0.05, &st) == 0);
  SD_CHECK(st.edges_latched == 5);
  /* the other port of the planned face (a port failover) makes the edge */
  memcpy(bad, L, sizeof bad);
  bad[2].port_a = bad[2].port_a ^ 1;
  bad[4].port_b = bad[4].port_b ^ 1;
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, bad, 6, rc, 0.05, &st) == 1);
  SD_CHECK(st.edges_latched == 6);
  /* agent 0 (slot 3) moved radially out by d: its two edges become
   * sqrt((s + d)^2 + s^2 - 2 s (s + d) cos 60) = sqrt(s^2 + s d + d^2) long */
  const double s = 10.0;
  for (int k = 0; k < 2; k++) {
    const double d = k == 0 ? 0.04 : 0.06;
    double rr[6][3];
    memcpy(rr, r, sizeof rr);
    for (int c = 0; c < 3; c++) rr[0][c] += d * plan.slot[3].r_L[c] / s; /* centre at 0 */
    const double expect = sqrt(s * s + s * d + d * d) - s; /* 0.0200 / 0.0300 m */
    const int rcode = fm_complete(&plan, 6, slot_of_agent, L, 6, (const double(*)[3])rr, 0.025, &st);
    SD_CHECK_NEAR(st.max_edge_error_m, expect, 1e-12);
    SD_CHECK(rcode == (k == 0 ? 1 : 0));
    SD_CHECK(st.edges_in_tol == (k == 0 ? 6 : 4));
    SD_CHECK(st.worst_edge == plan.slot[3].edge_of_port[0] || st.worst_edge == plan.slot[3].edge_of_port[2]);
  }
  /* errors */
  const int not_perm[6] = {0, 0, 1, 2, 3, 4};
  SD_CHECK(fm_complete(&plan, 6, not_perm, L, 6, rc, 0.05, &st) == FM_EINVAL);
  SD_CHECK(fm_complete(&plan, 5, slot_of_agent, L, 6, rc, 0.05, &st) == FM_ECOUNT);
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, L, 6, rc, NAN, &st) == FM_EINVAL);
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, NULL, 6, rc, 0.05, &st) == FM_EINVAL);
  r[4][2] = INFINITY;
  SD_CHECK(fm_complete(&plan, 6, slot_of_agent, L, 6, rc, 0.05, &st) == FM_ENONFINITE);
}

/* ---- refusals (exact text) ------------------------------------------- */

static void check_text(int rc, int want_rc, const char *err, const char *want) {
  SD_CHECK(rc == want_rc);
  if (strcmp(err, want) != 0) {
    fprintf(stderr, "got:      %s\nexpected: %s\n", err, want);
    SD_CHECK(strcmp(err, want) == 0);
  }
}

/* Ring at 11 m: M = 5.5 (cos 30, sin 30) = (4.763140, 2.75), C = (0.22315,
 * 0.061255): |M - C| = hypot(4.539990, 2.688745) = 5.276444, + 0.095 =
 * 5.371 m > 5.006 m.  Honeycomb at 10.2 m: the side edges, M = 5.1 (-0.5,
 * 0.866025) from C = (-0.22315, 0.061255): 4.938055 + 0.095 = 5.033 m. */
static void refuse_spacing(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  char err[512];
  int ports[54];
  for (int i = 0; i < 54; i++) ports[i] = 4;
  fm_params p = ring_params(11.0);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EREACH, err,
             "formation.spacing_m: 11 m cannot be bridged: the booms must extend 5.371 m but each "
             "reaches 5.026 m from its mount (rule: |meeting point - EHS box centre| + x_folded/2 "
             "<= reach - margin = 5.006 m; a hexagon-ring bridges at most 10.269 m)");
  printf("%s\n", err);
  p = honeycomb_params(2, 10.2);
  check_text(fm_validate(&p, &v, 24, ports, err, sizeof err), FM_EREACH, err,
             "formation.spacing_m: 10.2 m cannot be bridged: the booms must extend 5.033 m but each "
             "reaches 5.026 m from its mount (rule: |meeting point - EHS box centre| + x_folded/2 "
             "<= reach - margin = 5.006 m; a honeycomb bridges at most 10.146 m)");
  p = ring_params(0.5);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EREACH, err,
             "formation.spacing_m: 0.5 m is too small: neighbours need at least 0.692 m (rule: "
             "spacing_m >= twice the bus + folded EHS footprint radius 0.346 m, and every extension "
             ">= x_folded + margin = 0.210 m)");
  printf("%s\n", err);
}

/* Ring: every slot links on ports 0 and 2 -> needs ehs_ports 3.  Honeycomb
 * R = 2: the class-A slots use port 3; of the 12 class-A vertices the
 * degree-3 ones (6) and the boundary ones missing the 120 deg edge need 4. */
static void refuse_ports(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  char err[512];
  int ports[24];
  for (int i = 0; i < 24; i++) ports[i] = 2;
  fm_params p = ring_params(10.0);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EPORTS, err,
             "formation: more links than EHS: 6 slots need ehs_ports >= 3 (e.g. slot 0 links on "
             "ports 0, 2) but 0 of the 6 agents have that many");
  printf("%s\n", err);
  ports[4] = 3;
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EPORTS, err,
             "formation: more links than EHS: 6 slots need ehs_ports >= 3 (e.g. slot 0 links on "
             "ports 0, 2) but 1 of the 6 agents have that many");
  for (int i = 0; i < 6; i++) ports[i] = 3;
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_OK);
  SD_CHECK(err[0] == '\0');

  /* honeycomb R = 2 with all agents at 3 ports: count the slots needing 4
   * from the lattice (a slot needs 4 iff it links on port 3) */
  static fm_plan plan;
  p = honeycomb_params(2, 10.0);
  SD_CHECK(fm_build(&p, &v, &plan, NULL, 0) == FM_OK);
  int need4 = 0, first = -1;
  for (int s = 0; s < 24; s++)
    if (plan.slot[s].edge_of_port[3] >= 0) {
      need4++;
      if (first < 0) first = s;
    }
  SD_CHECK(need4 > 0 && first == 0); /* slot 0 is class A on the e_u axis, inner: ports 0, 2, 3 */
  for (int i = 0; i < 24; i++) ports[i] = 3;
  char want[512];
  snprintf(want, sizeof want,
           "formation: more links than EHS: %d slots need ehs_ports >= 4 (e.g. slot 0 links on "
           "ports 0, 2, 3) but 0 of the 24 agents have that many",
           need4);
  check_text(fm_validate(&p, &v, 24, ports, err, sizeof err), FM_EPORTS, err, want);
  printf("%s\n", err);
  for (int i = 0; i < need4; i++) ports[23 - i] = 4; /* exactly enough, at the end */
  SD_CHECK(fm_validate(&p, &v, 24, ports, err, sizeof err) == FM_OK);
  /* and the assignment honours them even when the 4-port agents start far away */
  static fm_workspace ws;
  double r[24][3], vel[24][3] = {{0}};
  int slot[24];
  for (int i = 0; i < 24; i++) memcpy(r[i], plan.slot[i].r_L, sizeof r[i]);
  double dv;
  SD_CHECK(fm_assign(&plan, 24, ports, (const double(*)[3])r, (const double(*)[3])vel, 600, 0, &ws,
                     slot, &dv) == FM_OK);
  for (int i = 0; i < 24; i++) SD_CHECK(ports[i] >= plan.slot[slot[i]].ports_needed);
  ports[23] = 3;
  SD_CHECK(fm_validate(&p, &v, 24, ports, err, sizeof err) == FM_EPORTS);
  SD_CHECK(fm_assign(&plan, 24, ports, (const double(*)[3])r, (const double(*)[3])vel, 600, 0, &ws,
                     slot, &dv) == FM_EPORTS);
}

static void refuse_count(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  char err[512];
  int ports[64];
  for (int i = 0; i < 64; i++) ports[i] = 4;
  fm_params p = honeycomb_params(2, 10.0);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_ECOUNT, err,
             "formation: the formation has 24 slots but the scenario has 6 agents");
  printf("%s\n", err);
  p = ring_params(10.0);
  check_text(fm_validate(&p, &v, 7, ports, err, sizeof err), FM_ECOUNT, err,
             "formation: the formation has 6 slots but the scenario has 7 agents");
  p = honeycomb_params(3, 10.0);
  SD_CHECK(fm_validate(&p, &v, 54, ports, err, sizeof err) == FM_OK);
}

static void refuse_params(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  char err[512];
  int ports[6] = {4, 4, 4, 4, 4, 4};
  fm_params p;
  fm_params_default(&p);
  SD_CHECK(p.kind == FM_NONE && p.spacing_m == 10.0 && p.rings == 1 && p.plane == FM_PLANE_XY);
  SD_CHECK(p.margin_m == 0.02 && p.edge_tol_m == 0.05);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EKIND, err,
             "formation.kind: expected hexagon-ring or honeycomb");
  p = ring_params(10.0);
  p.rings = 2;
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_ERINGS, err,
             "formation.rings: a hexagon-ring has 1 ring (got 2); use kind honeycomb for more");
  p = honeycomb_params(4, 10.0);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_ERINGS, err,
             "formation.rings: expected 1..3 rings of hexagons (6, 24, 54 cubesats), got 4");
  p = honeycomb_params(0, 10.0);
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_ERINGS);
  p = ring_params(NAN);
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_ESPACING, err,
             "formation.spacing_m: expected a finite number > 0 [m], got nan");
  p = ring_params(-3.0);
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_ESPACING);
  p = ring_params(INFINITY);
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_ESPACING);
  p = ring_params(10.0);
  p.plane = (fm_plane)7;
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_EPLANE, err,
             "formation.plane: expected xy, yz or xz");
  p = ring_params(10.0);
  p.centre_L[1] = NAN;
  check_text(fm_validate(&p, &v, 6, ports, err, sizeof err), FM_ECENTRE, err,
             "formation.centre: expected three finite numbers [m] LVLH");
  p = ring_params(10.0);
  p.margin_m = -0.01;
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_EMARGIN);
  p.margin_m = 0.02;
  p.edge_tol_m = 0.0;
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_EMARGIN);
  /* a larger margin lowers the limit: margin 0.3 -> 10 m no longer fits */
  p = ring_params(10.0);
  p.margin_m = 0.3;
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_EREACH);
  p = ring_params(10.0);
  ports[2] = 9;
  SD_CHECK(fm_validate(&p, &v, 6, ports, err, sizeof err) == FM_EINVAL);
  SD_CHECK(fm_validate(&p, &v, 6, NULL, err, sizeof err) == FM_EINVAL);
  fm_vehicle bad = v;
  bad.reach_m = NAN;
  SD_CHECK(fm_validate(&p, &bad, 6, ports, err, sizeof err) == FM_EINVAL);
  SD_CHECK(fm_validate(NULL, &v, 6, ports, err, sizeof err) == FM_EINVAL);
  SD_CHECK(fm_validate(&p, &v, 6, ports, NULL, 0) == FM_EINVAL); /* err may be NULL */
  /* names */
  fm_kind k;
  fm_plane pl;
  SD_CHECK(fm_kind_parse("hexagon-ring", &k) == 0 && k == FM_HEXAGON_RING);
  SD_CHECK(fm_kind_parse("honeycomb", &k) == 0 && k == FM_HONEYCOMB);
  SD_CHECK(fm_kind_parse("none", &k) == 0 && k == FM_NONE);
  SD_CHECK(fm_kind_parse("hexagon", &k) == FM_EKIND);
  SD_CHECK(fm_plane_parse("yz", &pl) == 0 && pl == FM_PLANE_YZ);
  SD_CHECK(fm_plane_parse("xz", &pl) == 0 && pl == FM_PLANE_XZ);
  SD_CHECK(fm_plane_parse("zx", &pl) == FM_EPLANE && fm_plane_parse(NULL, &pl) == FM_EPLANE);
  SD_CHECK(strcmp(fm_kind_name(FM_HONEYCOMB), "honeycomb") == 0);
  SD_CHECK(strcmp(fm_plane_name(FM_PLANE_XZ), "xz") == 0);
}

/* Same inputs, bit-identical plan and assignment. */
static void deterministic(void) {
  fm_vehicle v;
  fm_vehicle_default(&v);
  static fm_plan a, b;
  fm_params p = honeycomb_params(3, 9.5);
  p.plane = FM_PLANE_YZ;
  memset(&a, 0xA5, sizeof a);
  memset(&b, 0x5A, sizeof b);
  SD_CHECK(fm_build(&p, &v, &a, NULL, 0) == FM_OK);
  SD_CHECK(fm_build(&p, &v, &b, NULL, 0) == FM_OK);
  SD_CHECK(memcmp(&a, &b, sizeof a) == 0);
  static fm_workspace ws;
  uint64_t seed = 77;
  double r[54][3], vel[54][3];
  int ports[54], s1[54], s2[54];
  for (int i = 0; i < 54; i++) {
    ports[i] = 4;
    for (int c = 0; c < 3; c++) {
      r[i][c] = (rng_unit(&seed) - 0.5) * 100.0;
      vel[i][c] = (rng_unit(&seed) - 0.5) * 0.01;
    }
  }
  double d1, d2;
  SD_CHECK(fm_assign(&a, 54, ports, (const double(*)[3])r, (const double(*)[3])vel, 1200,
                     N_500KM, &ws, s1, &d1) == FM_OK);
  SD_CHECK(fm_assign(&a, 54, ports, (const double(*)[3])r, (const double(*)[3])vel, 1200,
                     N_500KM, &ws, s2, &d2) == FM_OK);
  SD_CHECK(memcmp(s1, s2, sizeof s1) == 0 && d1 == d2);
  SD_CHECK(is_permutation(54, s1));
  printf("honeycomb R=3, 54 agents at random in a 100 m box: total CW dv %.6f m/s\n", d1);
}

/* ---- dispersal ------------------------------------------------------ */

/* Every position in the shell about the centre, every pair at least the
 * clearance apart. */
static void check_shell(const fm_dispersal *p, int n, const double r[][3]) {
  for (int i = 0; i < n; i++) {
    const double d = dist3(r[i], p->centre_L);
    SD_CHECK(d >= p->min_m - 1e-9 && d <= p->max_m + 1e-9);
    for (int j = 0; j < i; j++) SD_CHECK(dist3(r[i], r[j]) >= FM_DISPERSE_CLEAR_M);
  }
}

/* Seeded: the same seed gives the same positions bit for bit, another seed
 * others; the shell and the clearance hold; the first agent is the first
 * draw of splitmix64 seeded with seed ^ "disperse" (the contract the
 * shipped scenarios' digests rest on), worked out here independently. */
static void disperse_seeded(void) {
  const fm_dispersal p = {15.0, 40.0, {1.0, 2.0, 3.0}};
  double a[6][3], b[6][3], c[6][3];
  memset(b, 0x5A, sizeof b);
  SD_CHECK(fm_disperse(&p, 3, 6, a) == FM_OK);
  SD_CHECK(fm_disperse(&p, 3, 6, b) == FM_OK);
  SD_CHECK(memcmp(a, b, sizeof a) == 0);
  check_shell(&p, 6, (const double(*)[3])a);
  SD_CHECK(fm_disperse(&p, 4, 6, c) == FM_OK);
  check_shell(&p, 6, (const double(*)[3])c);
  int differ = 0;
  for (int i = 0; i < 6; i++)
    for (int k = 0; k < 3; k++) differ += a[i][k] != c[i][k];
  SD_CHECK(differ == 18);
  /* the first draw: z = 2u - 1, phi = 2 pi u, r = cbrt(lo^3 + (hi^3 - lo^3) u) */
  uint64_t x = 3u ^ 0x6469737065727365ull; /* "disperse" in ASCII */
  const double z = 2.0 * rng_unit(&x) - 1.0, ph = 2.0 * 3.14159265358979323846 * rng_unit(&x);
  const double rr = cbrt(15.0 * 15.0 * 15.0 + (40.0 * 40.0 * 40.0 - 15.0 * 15.0 * 15.0) * rng_unit(&x));
  const double rho = sqrt(1.0 - z * z);
  SD_CHECK_NEAR(a[0][0], 1.0 + rr * rho * cos(ph), 1e-12);
  SD_CHECK_NEAR(a[0][1], 2.0 + rr * rho * sin(ph), 1e-12);
  SD_CHECK_NEAR(a[0][2], 3.0 + rr * z, 1e-12);
  /* a prefix of the agents gets the same positions: agent i depends only on those before it */
  double d[3][3];
  SD_CHECK(fm_disperse(&p, 3, 3, d) == FM_OK);
  SD_CHECK(memcmp(a, d, sizeof d) == 0);
}

/* Uniform in the volume of the shell: r^3 uniform, directions uniform (many
 * agents in a shell so large that the clearance hardly ever rejects). */
static void disperse_uniform(void) {
  enum { N = 4000 };
  static double r[N][3];
  const fm_dispersal p = {500.0, 1000.0, {0.0, 0.0, 0.0}};
  SD_CHECK(fm_disperse(&p, 11, N, r) == FM_OK);
  check_shell(&p, N, (const double(*)[3])r);
  const double lo3 = 500.0 * 500.0 * 500.0, hi3 = 1000.0 * 1000.0 * 1000.0;
  double mean_u = 0.0, mean_dir[3] = {0.0, 0.0, 0.0}, mean_zz = 0.0;
  for (int i = 0; i < N; i++) {
    const double d = dist3(r[i], p.centre_L);
    mean_u += (d * d * d - lo3) / (hi3 - lo3) / N; /* uniform on [0, 1]: mean 1/2, sd 0.29/sqrt(N) */
    for (int k = 0; k < 3; k++) mean_dir[k] += r[i][k] / d / N; /* each component mean 0, sd 0.58/sqrt(N) */
    mean_zz += r[i][2] * r[i][2] / (d * d) / N;                 /* 1/3 on the sphere, sd 0.30/sqrt(N) */
  }
  /* 5 standard deviations */
  SD_CHECK_NEAR(mean_u, 0.5, 5 * 0.29 / sqrt(N));
  for (int k = 0; k < 3; k++) SD_CHECK_NEAR(mean_dir[k], 0.0, 5 * 0.58 / sqrt(N));
  SD_CHECK_NEAR(mean_zz, 1.0 / 3.0, 5 * 0.30 / sqrt(N));
}

/* The clearance where it binds: two agents on a thin shell of radius ~1.55 m
 * can only be 3 m apart nearly opposite each other; six cannot at all. */
static void disperse_limits(void) {
  const fm_dispersal thin = {1.5, 1.6, {10.0, -5.0, 2.0}};
  double r[6][3];
  SD_CHECK(fm_disperse(&thin, 1, 2, r) == FM_OK);
  check_shell(&thin, 2, (const double(*)[3])r);
  SD_CHECK(dist3(r[0], r[1]) >= FM_DISPERSE_CLEAR_M && dist3(r[0], r[1]) <= 3.2);
  SD_CHECK(fm_disperse(&thin, 1, 6, r) == FM_ENOROOM);
  const fm_dispersal ball = {0.0, 2.0, {0.0, 0.0, 0.0}}; /* min 0: the whole ball */
  SD_CHECK(fm_disperse(&ball, 5, 1, r) == FM_OK && dist3(r[0], ball.centre_L) <= 2.0);
  SD_CHECK(fm_disperse(&ball, 5, 0, NULL) == FM_OK);
  /* refusals */
  SD_CHECK(fm_disperse(NULL, 5, 1, r) == FM_EINVAL);
  SD_CHECK(fm_disperse(&ball, 5, -1, r) == FM_EINVAL);
  SD_CHECK(fm_disperse(&ball, 5, 1, NULL) == FM_EINVAL);
  const fm_dispersal bad[] = {{2.0, 2.0, {0, 0, 0}}, {3.0, 2.0, {0, 0, 0}}, {-1.0, 2.0, {0, 0, 0}},
                              {0.0, NAN, {0, 0, 0}}, {0.0, INFINITY, {0, 0, 0}}, {0.0, 2.0, {0, NAN, 0}}};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) SD_CHECK(fm_disperse(&bad[k], 5, 1, r) == FM_EDISPERSAL);
  SD_CHECK(strcmp(fm_strerror(FM_ENOROOM), "unknown formation error") != 0);
  SD_CHECK(strcmp(fm_strerror(FM_EDISPERSAL), "unknown formation error") != 0);
}

SD_TEST_MAIN(SD_CASE(hungarian_brute_force), SD_CASE(hungarian_not_greedy), SD_CASE(hungarian_errors),
             SD_CASE(hungarian_large), SD_CASE(assign_identity_cw),
             SD_CASE(assign_free_space_closed_form), SD_CASE(assign_cw_brute_force),
             SD_CASE(assign_errors), SD_CASE(hexagon_geometry), SD_CASE(honeycomb_geometry),
             SD_CASE(reach_limit), SD_CASE(order_connected), SD_CASE(complete_cases),
             SD_CASE(refuse_spacing), SD_CASE(refuse_ports), SD_CASE(refuse_count),
             SD_CASE(refuse_params), SD_CASE(deterministic), SD_CASE(disperse_seeded),
             SD_CASE(disperse_uniform), SD_CASE(disperse_limits))
