/* formation.c — the formation planner (formation.h has the model, the
 * rules and the conventions). */
#include "formation.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "att.h"
#include "ehs_geom.h"
#include "orbit.h"

const char *fm_strerror(int err) {
  switch (err) {
#define FM_STR_(name, val, str) \
  case (val):                   \
    return (str);
    FM_ERRNO_MAP(FM_STR_)
#undef FM_STR_
  default:
    return "unknown formation error";
  }
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(int code, char *err, size_t err_len, const char *fmt, ...) {
  if (err != NULL && err_len > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, err_len, fmt, ap);
    va_end(ap);
  }
  return code;
}

void fm_params_default(fm_params *p) {
  if (p == NULL) return;
  memset(p, 0, sizeof *p);
  p->kind = FM_NONE;
  p->rings = 1;
  p->spacing_m = FM_SPACING_M;
  p->plane = FM_PLANE_XY;
  p->margin_m = FM_MARGIN_M;
  p->edge_tol_m = FM_EDGE_TOL_M;
}

void fm_vehicle_default(fm_vehicle *v) {
  if (v == NULL) return;
  ehs_geom g;
  ehs_geom_default(&g);
  v->bus_x_m = 0.2463;  /* Table I, 246.3 mm */
  v->bus_y_m = 0.2463;
  v->box_x_m = 0.200;   /* Table I folded box: 200 mm out of the face */
  v->box_y_m = 0.12251; /* 122.51 mm along y */
  v->reach_m = ehs_reach(&g);
  v->x_folded_m = ehs_x_folded(&g);
  v->j2_limit_deg = EHS_J2_LIMIT_DEG;
}

int fm_kind_parse(const char *s, fm_kind *out) {
  if (s == NULL || out == NULL) return FM_EKIND;
  if (strcmp(s, "hexagon-ring") == 0) *out = FM_HEXAGON_RING;
  else if (strcmp(s, "honeycomb") == 0) *out = FM_HONEYCOMB;
  else if (strcmp(s, "none") == 0) *out = FM_NONE;
  else return FM_EKIND;
  return FM_OK;
}

int fm_plane_parse(const char *s, fm_plane *out) {
  if (s == NULL || out == NULL) return FM_EPLANE;
  if (strcmp(s, "xy") == 0) *out = FM_PLANE_XY;
  else if (strcmp(s, "yz") == 0) *out = FM_PLANE_YZ;
  else if (strcmp(s, "xz") == 0) *out = FM_PLANE_XZ;
  else return FM_EPLANE;
  return FM_OK;
}

const char *fm_kind_name(fm_kind k) {
  switch (k) {
  case FM_HEXAGON_RING: return "hexagon-ring";
  case FM_HONEYCOMB: return "honeycomb";
  default: return "none";
  }
}

const char *fm_plane_name(fm_plane p) {
  switch (p) {
  case FM_PLANE_YZ: return "yz";
  case FM_PLANE_XZ: return "xz";
  default: return "xy";
  }
}

/* ---- geometry -------------------------------------------------------- */

/* Plane basis (formation.h): e_u, e_v, e_n = e_u x e_v in L axes. */
static void plane_basis(fm_plane pl, double eu[3], double ev[3], double en[3]) {
  memset(eu, 0, 3 * sizeof(double));
  memset(ev, 0, 3 * sizeof(double));
  switch (pl) {
  case FM_PLANE_YZ: eu[1] = 1.0; ev[2] = 1.0; break;
  case FM_PLANE_XZ: eu[0] = 1.0; ev[2] = 1.0; break;
  default: eu[0] = 1.0; ev[1] = 1.0; break;
  }
  vec_cross(eu, ev, en);
}

/* Unit quaternion of the rotation matrix R (columns = body axes in L),
 * Shepperd's method: take the largest of 4 w^2, 4 x^2, 4 y^2, 4 z^2 as the
 * pivot so the square root is never of a small number. */
static void quat_from_dcm(const double R[3][3], double q[4]) {
  const double tr = R[0][0] + R[1][1] + R[2][2];
  if (tr >= R[0][0] && tr >= R[1][1] && tr >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + tr);
    q[0] = 0.25 * s;
    q[1] = (R[2][1] - R[1][2]) / s;
    q[2] = (R[0][2] - R[2][0]) / s;
    q[3] = (R[1][0] - R[0][1]) / s;
  } else if (R[0][0] >= R[1][1] && R[0][0] >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + R[0][0] - R[1][1] - R[2][2]);
    q[0] = (R[2][1] - R[1][2]) / s;
    q[1] = 0.25 * s;
    q[2] = (R[0][1] + R[1][0]) / s;
    q[3] = (R[0][2] + R[2][0]) / s;
  } else if (R[1][1] >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + R[1][1] - R[0][0] - R[2][2]);
    q[0] = (R[0][2] - R[2][0]) / s;
    q[1] = (R[0][1] + R[1][0]) / s;
    q[2] = 0.25 * s;
    q[3] = (R[1][2] + R[2][1]) / s;
  } else {
    const double s = 2.0 * sqrt(1.0 + R[2][2] - R[0][0] - R[1][1]);
    q[0] = (R[1][0] - R[0][1]) / s;
    q[1] = (R[0][2] + R[2][0]) / s;
    q[2] = (R[1][2] + R[2][1]) / s;
    q[3] = 0.25 * s;
  }
  if (q[0] < 0.0) { /* one sign for a given attitude: w >= 0 */
    for (int i = 0; i < 4; i++) q[i] = -q[i];
  }
  att_quat_normalize(q);
}

/* Slot attitude: x_B = xb (unit, in the plane), z_B = en, y_B = z_B x x_B. */
static void set_attitude(fm_slot *s, const double xb[3], const double en[3]) {
  double yb[3], R[3][3];
  vec_cross(en, xb, yb);
  for (int r = 0; r < 3; r++) {
    R[r][0] = xb[r];
    R[r][1] = yb[r];
    R[r][2] = en[r];
  }
  quat_from_dcm(R, s->q_LB);
  att_euler_from_quat(s->q_LB, s->rpy_rad);
}

/* EHS box centre of port p in bus axes (formation.h, veh_ehs_box_centre). */
static void box_centre_B(const fm_vehicle *v, int port, double c[3]) {
  const double sx = port < 2 ? 1.0 : -1.0, sy = (port % 2) == 0 ? 1.0 : -1.0;
  c[0] = sx * (0.5 * v->bus_x_m + 0.5 * v->box_x_m);
  c[1] = sy * 0.5 * v->box_y_m;
  c[2] = 0.0;
}

/* Hexagon ring: slot k at angle 60k deg, x_B along the ccw tangent. */
static void build_ring(const fm_params *p, fm_plan *plan) {
  double eu[3], ev[3], en[3];
  plane_basis(p->plane, eu, ev, en);
  plan->n_slots = 6;
  plan->n_edges = 6;
  for (int k = 0; k < 6; k++) {
    fm_slot *s = &plan->slot[k];
    const double th = (double)k * M_PI / 3.0;
    const double c = cos(th), sn = sin(th);
    double xb[3];
    for (int i = 0; i < 3; i++) {
      s->r_L[i] = p->centre_L[i] + p->spacing_m * (c * eu[i] + sn * ev[i]);
      xb[i] = -sn * eu[i] + c * ev[i];
    }
    set_attitude(s, xb, en);
    s->lattice_class = 0;
    plan->edge[k].a.slot = k;
    plan->edge[k].b.slot = (k + 1) % 6;
  }
}

/* Honeycomb: vertices in the integer coordinates U = 2u/s, V = 2v/(s sqrt 3)
 * (u, v along e_u, e_v from the centre), exact, so duplicates of a corner
 * shared by up to three hexagons compare equal.  Hexagon (q, r) (axial
 * coordinates of the hexagon lattice, centre at u = 1.5 s q, v = sqrt3 s
 * (q/2 + r)) has its centre at U = 3q, V = q + 2r and corner k (angle 60k
 * deg) at offset (2 cos 60k, (2/sqrt3) sin 60k) = dU[k], dV[k]. */
typedef struct hc_vertex {
  int U, V, cls;
} hc_vertex;

static int hc_find(const hc_vertex *vx, int n, int U, int V) {
  for (int i = 0; i < n; i++)
    if (vx[i].U == U && vx[i].V == V) return i;
  return -1;
}

/* Angle of (U, V) from e_u in [0, 2 pi). */
static double hc_angle(int U, int V) {
  double a = atan2(sqrt(3.0) * (double)V, (double)U);
  if (a < 0.0) a += 2.0 * M_PI;
  return a;
}

/* Sort key order: distance from the centre, then angle. */
static int hc_less(const hc_vertex *a, const hc_vertex *b) {
  const int ra = a->U * a->U + 3 * a->V * a->V, rb = b->U * b->U + 3 * b->V * b->V;
  if (ra != rb) return ra < rb;
  return hc_angle(a->U, a->V) < hc_angle(b->U, b->V);
}

static int build_honeycomb(const fm_params *p, fm_plan *plan) {
  static const int dU[6] = {2, 1, -1, -2, -1, 1}, dV[6] = {0, 1, 1, 0, -1, -1};
  const int R = p->rings;
  hc_vertex vx[FM_MAX_SLOTS];
  int n = 0, ne = 0;
  int ea[FM_MAX_EDGES], eb[FM_MAX_EDGES];

  /* vertices (deduplicated) */
  for (int q = -(R - 1); q <= R - 1; q++) {
    for (int r = -(R - 1); r <= R - 1; r++) {
      if ((abs(q) + abs(r) + abs(q + r)) / 2 > R - 1) continue;
      for (int k = 0; k < 6; k++) {
        const int U = 3 * q + dU[k], V = q + 2 * r + dV[k];
        const int i = hc_find(vx, n, U, V);
        if (i >= 0) {
          if (vx[i].cls != (k & 1)) return FM_EINVAL; /* bipartite invariant broken */
          continue;
        }
        if (n >= FM_MAX_SLOTS) return FM_ECAPACITY;
        vx[n].U = U;
        vx[n].V = V;
        vx[n].cls = k & 1; /* corners 0, 2, 4 are class A, 1, 3, 5 class B */
        n++;
      }
    }
  }
  /* slot numbering: insertion sort by (distance, angle), stable */
  for (int i = 1; i < n; i++) {
    hc_vertex t = vx[i];
    int j = i - 1;
    while (j >= 0 && hc_less(&t, &vx[j])) {
      vx[j + 1] = vx[j];
      j--;
    }
    vx[j + 1] = t;
  }
  /* edges: the hexagons' sides, deduplicated, in hexagon order */
  for (int q = -(R - 1); q <= R - 1; q++) {
    for (int r = -(R - 1); r <= R - 1; r++) {
      if ((abs(q) + abs(r) + abs(q + r)) / 2 > R - 1) continue;
      for (int k = 0; k < 6; k++) {
        const int k1 = (k + 1) % 6;
        int i = hc_find(vx, n, 3 * q + dU[k], q + 2 * r + dV[k]);
        int j = hc_find(vx, n, 3 * q + dU[k1], q + 2 * r + dV[k1]);
        if (i < 0 || j < 0) return FM_EINVAL;
        if (i > j) {
          const int t = i;
          i = j;
          j = t;
        }
        int dup = 0;
        for (int e = 0; e < ne; e++) dup |= (ea[e] == i && eb[e] == j);
        if (dup) continue;
        if (ne >= FM_MAX_EDGES) return FM_ECAPACITY;
        ea[ne] = i;
        eb[ne] = j;
        ne++;
      }
    }
  }
  /* edge numbering: by (lower slot, higher slot) so it follows the slots */
  for (int i = 1; i < ne; i++) {
    const int ta = ea[i], tb = eb[i];
    int j = i - 1;
    while (j >= 0 && (ea[j] > ta || (ea[j] == ta && eb[j] > tb))) {
      ea[j + 1] = ea[j];
      eb[j + 1] = eb[j];
      j--;
    }
    ea[j + 1] = ta;
    eb[j + 1] = tb;
  }

  double eu[3], ev[3], en[3];
  plane_basis(p->plane, eu, ev, en);
  plan->n_slots = n;
  plan->n_edges = ne;
  const double hu = 0.5 * p->spacing_m, hv = 0.5 * sqrt(3.0) * p->spacing_m;
  for (int i = 0; i < n; i++) {
    fm_slot *s = &plan->slot[i];
    for (int c = 0; c < 3; c++)
      s->r_L[c] = p->centre_L[c] + hu * (double)vx[i].U * eu[c] + hv * (double)vx[i].V * ev[c];
    set_attitude(s, eu, en);
    s->lattice_class = vx[i].cls;
  }
  for (int e = 0; e < ne; e++) {
    plan->edge[e].a.slot = ea[e];
    plan->edge[e].b.slot = eb[e];
  }
  return FM_OK;
}

/* Unit direction, in bus axes of slot s, toward slot o. */
static void dir_to_B(const fm_plan *plan, int s, int o, double e_B[3]) {
  double d_L[3];
  for (int c = 0; c < 3; c++) d_L[c] = plan->slot[o].r_L[c] - plan->slot[s].r_L[c];
  att_rotate_inv(plan->slot[s].q_LB, d_L, e_B);
  const double nrm = vec_norm(e_B);
  for (int c = 0; c < 3; c++) e_B[c] /= nrm;
}

/* Ports at every slot (rule in formation.h), then each edge's ends put in
 * (+x face, -x face) order.  Before this, edge[e].a/.b.slot hold the two
 * slots in any order. */
static int pair_ports(fm_plan *plan, char *err, size_t err_len) {
  /* end_port[e][0/1]: port of edge e at its .a / .b slot */
  int end_port[FM_MAX_EDGES][2];
  for (int s = 0; s < plan->n_slots; s++) {
    fm_slot *sl = &plan->slot[s];
    int face_e[2][3], face_side[2][3], nf[2] = {0, 0};
    double face_y[2][3];
    sl->degree = 0;
    for (int p = 0; p < FM_PORTS; p++) sl->edge_of_port[p] = -1;
    for (int e = 0; e < plan->n_edges; e++) {
      int side;
      if (plan->edge[e].a.slot == s) side = 0;
      else if (plan->edge[e].b.slot == s) side = 1;
      else continue;
      const int o = side == 0 ? plan->edge[e].b.slot : plan->edge[e].a.slot;
      double eB[3];
      dir_to_B(plan, s, o, eB);
      if (!(fabs(eB[0]) > 1e-9)) {
        return fail(FM_EFACE, err, err_len,
                    "formation: slot %d: an edge runs along its face (no face points at it)", s);
      }
      const int f = eB[0] > 0.0 ? 0 : 1; /* 0: +x face, 1: -x face */
      if (nf[f] >= 2) {
        return fail(FM_EFACE, err, err_len,
                    "formation: slot %d needs 3 links on its %cx face, which carries 2 EHS", s,
                    f == 0 ? '+' : '-');
      }
      face_e[f][nf[f]] = e;
      face_side[f][nf[f]] = side;
      face_y[f][nf[f]] = eB[1];
      nf[f]++;
      sl->degree++;
    }
    for (int f = 0; f < 2; f++) {
      const int base = f == 0 ? 0 : 2; /* +y port of the face; base + 1 is the -y port */
      if (nf[f] == 1) {
        const int port = face_y[f][0] < -1e-12 ? base + 1 : base;
        end_port[face_e[f][0]][face_side[f][0]] = port;
      } else if (nf[f] == 2) {
        const int hi = face_y[f][0] >= face_y[f][1] ? 0 : 1; /* further toward +y_B */
        end_port[face_e[f][hi]][face_side[f][hi]] = base;
        end_port[face_e[f][1 - hi]][face_side[f][1 - hi]] = base + 1;
      }
    }
  }
  for (int e = 0; e < plan->n_edges; e++) {
    fm_edge *ed = &plan->edge[e];
    ed->a.port = end_port[e][0];
    ed->b.port = end_port[e][1];
    if (ed->a.port >= 2 && ed->b.port < 2) { /* put the +x-face end first */
      const fm_end t = ed->a;
      ed->a = ed->b;
      ed->b = t;
    }
    /* polarity (magnet.h): a north-outward port against a south-outward one */
    if (!(ed->a.port < 2 && ed->b.port >= 2)) {
      return fail(FM_EFACE, err, err_len,
                  "formation: edge %d joins slot %d port %d to slot %d port %d: both on %cx faces, "
                  "the magnets repel (every link must join a +x-face port to a -x-face port)",
                  e, ed->a.slot, ed->a.port, ed->b.slot, ed->b.port, ed->a.port < 2 ? '+' : '-');
    }
    plan->slot[ed->a.slot].edge_of_port[ed->a.port] = e;
    plan->slot[ed->b.slot].edge_of_port[ed->b.port] = e;
  }
  for (int s = 0; s < plan->n_slots; s++) {
    fm_slot *sl = &plan->slot[s];
    sl->ports_needed = 0;
    for (int p = 0; p < FM_PORTS; p++)
      if (sl->edge_of_port[p] >= 0) sl->ports_needed = p + 1;
  }
  return FM_OK;
}

/* Joints of one end: the boom from C to the meeting point (formation.h). */
static void end_joints(const fm_plan *plan, const fm_vehicle *v, const double meet_L[3],
                       fm_end *end) {
  const fm_slot *s = &plan->slot[end->slot];
  double d_L[3], M_B[3], C_B[3], w[3];
  for (int c = 0; c < 3; c++) d_L[c] = meet_L[c] - s->r_L[c];
  att_rotate_inv(s->q_LB, d_L, M_B);
  box_centre_B(v, end->port, C_B);
  for (int c = 0; c < 3; c++) w[c] = M_B[c] - C_B[c];
  double R_BM[3][3];
  ehs_mount_axes(end->port, R_BM);
  const double wx = w[0] * R_BM[0][0] + w[1] * R_BM[1][0] + w[2] * R_BM[2][0]; /* w . x_M */
  const double wy = w[0] * R_BM[0][1] + w[1] * R_BM[1][1] + w[2] * R_BM[2][1]; /* w . y_M */
  const double len = vec_norm(w);
  end->j2_rad = atan2(wy, wx);
  end->j3_rad = 0.0;
  end->extension_m = len + 0.5 * v->x_folded_m;
  for (int c = 0; c < 3; c++) {
    end->dir_B[c] = w[c] / len;
    end->tip_B[c] = M_B[c];
  }
}

/* Spacing at which an end along unit e (bus axes) from box centre C needs
 * |(s/2) e - C| = L: s = 2 (e.C + sqrt((e.C)^2 - |C|^2 + L^2)) (larger root);
 * 0 when no s > 0 reaches L (C is farther than L from the whole ray). */
static double spacing_for(const double e[3], const double C[3], double L) {
  const double ec = vec_dot(e, C), disc = ec * ec - vec_dot(C, C) + L * L;
  if (disc < 0.0) return 0.0;
  const double s = 2.0 * (ec + sqrt(disc));
  return s > 0.0 ? s : 0.0;
}

static int finite3(const double a[3]) { return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]); }

static int vehicle_ok(const fm_vehicle *v) {
  const double f[7] = {v->bus_x_m,   v->bus_y_m,      v->box_x_m,       v->box_y_m,
                       v->reach_m,   v->x_folded_m,   v->j2_limit_deg};
  for (int i = 0; i < 7; i++)
    if (!isfinite(f[i]) || !(f[i] > 0.0)) return 0;
  return v->reach_m > v->x_folded_m && v->j2_limit_deg <= 180.0;
}

int fm_build(const fm_params *p, const fm_vehicle *v, fm_plan *plan, char err[], size_t err_len) {
  if (err != NULL && err_len > 0) err[0] = '\0';
  if (p == NULL || v == NULL || plan == NULL) {
    return fail(FM_EINVAL, err, err_len, "formation: invalid argument (null pointer)");
  }
  if (!vehicle_ok(v)) {
    return fail(FM_EINVAL, err, err_len,
                "vehicle: EHS and bus geometry must be finite and > 0, reach > x_folded, "
                "J2 limit <= 180 deg");
  }
  if (p->kind != FM_HEXAGON_RING && p->kind != FM_HONEYCOMB) {
    return fail(FM_EKIND, err, err_len, "formation.kind: expected hexagon-ring or honeycomb");
  }
  if (p->kind == FM_HEXAGON_RING && p->rings != 1) {
    return fail(FM_ERINGS, err, err_len,
                "formation.rings: a hexagon-ring has 1 ring (got %d); use kind honeycomb for more",
                p->rings);
  }
  if (p->kind == FM_HONEYCOMB && (p->rings < 1 || p->rings > FM_MAX_RINGS)) {
    return fail(FM_ERINGS, err, err_len,
                "formation.rings: expected 1..%d rings of hexagons (6, 24, 54 cubesats), got %d",
                FM_MAX_RINGS, p->rings);
  }
  if (!isfinite(p->spacing_m) || !(p->spacing_m > 0.0)) {
    return fail(FM_ESPACING, err, err_len,
                "formation.spacing_m: expected a finite number > 0 [m], got %g", p->spacing_m);
  }
  if (p->plane != FM_PLANE_XY && p->plane != FM_PLANE_YZ && p->plane != FM_PLANE_XZ) {
    return fail(FM_EPLANE, err, err_len, "formation.plane: expected xy, yz or xz");
  }
  if (!finite3(p->centre_L)) {
    return fail(FM_ECENTRE, err, err_len, "formation.centre: expected three finite numbers [m] LVLH");
  }
  const double L_max = v->reach_m - p->margin_m - 0.5 * v->x_folded_m;
  if (!isfinite(p->margin_m) || !(p->margin_m >= 0.0) || !(L_max > 0.0)) {
    return fail(FM_EMARGIN, err, err_len,
                "formation.margin_m: expected a finite number >= 0 [m] below the reach, got %g",
                p->margin_m);
  }
  if (!isfinite(p->edge_tol_m) || !(p->edge_tol_m > 0.0)) {
    return fail(FM_EMARGIN, err, err_len,
                "formation.edge_tol_m: expected a finite number > 0 [m], got %g", p->edge_tol_m);
  }

  memset(plan, 0, sizeof *plan);
  plan->params = *p;
  if (p->kind == FM_HEXAGON_RING) {
    build_ring(p, plan);
  } else {
    const int r = build_honeycomb(p, plan);
    if (r != FM_OK) return fail(r, err, err_len, "formation: internal lattice error (%s)", fm_strerror(r));
  }
  int r = pair_ports(plan, err, err_len);
  if (r != FM_OK) return r;

  /* joints, and the reach rules (closed forms, formation.h) */
  const double L_min = 0.5 * v->x_folded_m + p->margin_m;
  const double hx = 0.5 * v->bus_x_m + v->box_x_m;
  const double hy = fmax(0.5 * v->bus_y_m, v->box_y_m);
  double s_max = INFINITY, s_min = 2.0 * sqrt(hx * hx + hy * hy);
  double ext_max = 0.0, ext_min = INFINITY, j2_worst = 0.0;
  for (int e = 0; e < plan->n_edges; e++) {
    fm_edge *ed = &plan->edge[e];
    for (int c = 0; c < 3; c++)
      ed->meet_L[c] = 0.5 * (plan->slot[ed->a.slot].r_L[c] + plan->slot[ed->b.slot].r_L[c]);
    fm_end *ends[2] = {&ed->a, &ed->b};
    for (int k = 0; k < 2; k++) {
      fm_end *en = ends[k];
      end_joints(plan, v, ed->meet_L, en);
      double dir[3], C[3];
      dir_to_B(plan, en->slot, ends[1 - k]->slot, dir);
      box_centre_B(v, en->port, C);
      s_max = fmin(s_max, spacing_for(dir, C, L_max));
      s_min = fmax(s_min, spacing_for(dir, C, L_min));
      ext_max = fmax(ext_max, en->extension_m);
      ext_min = fmin(ext_min, en->extension_m);
      if (fabs(en->j2_rad) > fabs(j2_worst)) j2_worst = en->j2_rad;
    }
  }
  plan->max_spacing_m = s_max;
  plan->min_spacing_m = s_min;
  if (ext_max > v->reach_m - p->margin_m) {
    return fail(FM_EREACH, err, err_len,
                "formation.spacing_m: %g m cannot be bridged: the booms must extend %.3f m but each "
                "reaches %.3f m from its mount (rule: |meeting point - EHS box centre| + "
                "x_folded/2 <= reach - margin = %.3f m; a %s bridges at most %.3f m)",
                p->spacing_m, ext_max, v->reach_m, v->reach_m - p->margin_m, fm_kind_name(p->kind),
                s_max);
  }
  if (p->spacing_m < 2.0 * sqrt(hx * hx + hy * hy) || ext_min < v->x_folded_m + p->margin_m) {
    return fail(FM_EREACH, err, err_len,
                "formation.spacing_m: %g m is too small: neighbours need at least %.3f m (rule: "
                "spacing_m >= twice the bus + folded EHS footprint radius %.3f m, and every "
                "extension >= x_folded + margin = %.3f m)",
                p->spacing_m, s_min, sqrt(hx * hx + hy * hy), v->x_folded_m + p->margin_m);
  }
  if (fabs(j2_worst) * 180.0 / M_PI > v->j2_limit_deg) {
    return fail(FM_EJ2, err, err_len,
                "formation: a boom needs J2 = %.1f deg, beyond the +-%.0f deg limit",
                j2_worst * 180.0 / M_PI, v->j2_limit_deg);
  }
  r = fm_order(plan, plan->order, &plan->n_tree);
  if (r != FM_OK) return fail(r, err, err_len, "formation: the lattice is not connected");
  return FM_OK;
}

int fm_validate(const fm_params *p, const fm_vehicle *v, int n_agents, const int ehs_ports[],
                char err[], size_t err_len) {
  fm_plan plan; /* ~26 kB on the stack; validation runs once, at load */
  int r = fm_build(p, v, &plan, err, err_len);
  if (r != FM_OK) return r;
  if (n_agents != plan.n_slots) {
    return fail(FM_ECOUNT, err, err_len,
                "formation: the formation has %d slots but the scenario has %d agents",
                plan.n_slots, n_agents);
  }
  if (ehs_ports == NULL) return fail(FM_EINVAL, err, err_len, "formation: no ehs_ports given");
  for (int i = 0; i < n_agents; i++) {
    if (ehs_ports[i] < 0 || ehs_ports[i] > FM_PORTS) {
      return fail(FM_EINVAL, err, err_len, "formation: agent %d has ehs_ports %d, expected 0..4",
                  i, ehs_ports[i]);
    }
  }
  /* Hall's condition for the nested sets {agents with >= t ports}. */
  for (int t = FM_PORTS; t >= 1; t--) {
    int need = 0, have = 0, first = -1;
    for (int s = 0; s < plan.n_slots; s++) {
      if (plan.slot[s].ports_needed >= t) {
        if (first < 0) first = s;
        need++;
      }
    }
    for (int i = 0; i < n_agents; i++) have += ehs_ports[i] >= t;
    if (need > have) {
      char ports[32] = "";
      size_t len = 0;
      for (int q = 0; q < FM_PORTS; q++) {
        if (plan.slot[first].edge_of_port[q] < 0) continue;
        len += (size_t)snprintf(ports + len, sizeof ports - len, "%s%d", len ? ", " : "", q);
      }
      return fail(FM_EPORTS, err, err_len,
                  "formation: more links than EHS: %d slot%s need%s ehs_ports >= %d (e.g. slot %d "
                  "links on ports %s) but %d of the %d agents have that many",
                  need, need == 1 ? "" : "s", need == 1 ? "s" : "", t, first, ports, have,
                  n_agents);
    }
  }
  return FM_OK;
}

/* ---- docking order --------------------------------------------------- */

int fm__closing_edge(const fm_plan *plan, const unsigned char done[], const int disc[]) {
  int best = -1, best_key = 0;
  for (int e = 0; e < plan->n_edges; e++) {
    if (done[e]) continue;
    const int da = disc[plan->edge[e].a.slot], db = disc[plan->edge[e].b.slot];
    const int key = da > db ? da : db;
    if (best < 0 || key < best_key) {
      best = e;
      best_key = key;
    }
  }
  return best;
}

int fm_order(const fm_plan *plan, fm_step order[], int *n_tree) {
  if (plan == NULL || order == NULL) return FM_EINVAL;
  const int n = plan->n_slots, ne = plan->n_edges;
  if (n < 1 || n > FM_MAX_SLOTS || ne < 0 || ne > FM_MAX_EDGES) return FM_EINVAL;
  int disc[FM_MAX_SLOTS], queue[FM_MAX_SLOTS], is_tree[FM_MAX_EDGES];
  for (int e = 0; e < ne; e++) {
    const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
    if (a < 0 || a >= n || b < 0 || b >= n || a == b) return FM_EINVAL;
    is_tree[e] = 0;
  }
  for (int s = 0; s < n; s++) disc[s] = -1;
  int head = 0, tail = 0, k = 0, found = 1;
  disc[0] = 0;
  queue[tail++] = 0;
  while (head < tail) {
    const int s = queue[head++];
    for (int e = 0; e < ne; e++) {
      const int a = plan->edge[e].a.slot, b = plan->edge[e].b.slot;
      const int o = a == s ? b : b == s ? a : -1;
      if (o < 0 || disc[o] >= 0) continue;
      disc[o] = found++;
      queue[tail++] = o;
      is_tree[e] = 1;
      order[k].edge = e;
      order[k].anchor_slot = s;
      order[k].joiner_slot = o;
      k++;
    }
  }
  if (found != n) return FM_EINVAL; /* not connected */
  const int nt = k;
  /* cycle-closing edges by the later discovery of their slots, then index
   * (selection by key: ne <= 96, at load time) */
  unsigned char done[FM_MAX_EDGES];
  for (int e = 0; e < ne; e++) done[e] = is_tree[e] != 0;
  while (k < ne) {
    const int best = fm__closing_edge(plan, done, disc);
    done[best] = 1;
    order[k].edge = best;
    order[k].anchor_slot = plan->edge[best].a.slot;
    order[k].joiner_slot = -1;
    k++;
  }
  if (n_tree != NULL) *n_tree = nt;
  return FM_OK;
}

/* ---- assignment ------------------------------------------------------ */

/* Hungarian algorithm with row/column potentials (Kuhn 1955, Munkres 1957;
 * the O(n^3) shortest-augmenting-path form): rows are added one at a time;
 * each addition grows a Dijkstra-like tree over the reduced costs
 * c_ij - u_i - v_j >= 0 until it reaches a free column, then augments.  At
 * the end u_i + v_j <= c_ij everywhere with equality on the matching, which
 * proves it optimal (LP duality).  +inf entries are never tight, so they
 * are used only when nothing else is left, which the delta = inf check
 * catches.  Scans go in index order with strict '<': ties resolve to the
 * lowest index, deterministically. */
int fm_hungarian(int n, const double cost[], fm_hungarian_ws *ws, int col_of_row[],
                 double *total) {
  if (cost == NULL || ws == NULL || col_of_row == NULL || n < 1) return FM_EINVAL;
  if (n > FM_MAX_SLOTS) return FM_ECAPACITY;
  for (int i = 0; i < n * n; i++) {
    if (isnan(cost[i]) || cost[i] == -INFINITY) return FM_ENONFINITE;
  }
  double *u = ws->u, *v = ws->v, *minv = ws->minv;
  int *p = ws->p, *way = ws->way;
  unsigned char *used = ws->used;
  for (int j = 0; j <= n; j++) {
    u[j] = v[j] = 0.0;
    p[j] = 0;
    way[j] = 0;
  }
  for (int i = 1; i <= n; i++) {
    p[0] = i;
    int j0 = 0;
    for (int j = 0; j <= n; j++) {
      minv[j] = INFINITY;
      used[j] = 0;
    }
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = INFINITY;
      int j1 = -1;
      for (int j = 1; j <= n; j++) {
        if (used[j]) continue;
        const double cur = cost[(i0 - 1) * n + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      if (j1 < 0 || !isfinite(delta)) return FM_EPORTS; /* only forbidden entries left */
      for (int j = 0; j <= n; j++) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do { /* augment along the tree */
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  double sum = 0.0;
  for (int j = 1; j <= n; j++) col_of_row[p[j] - 1] = j - 1;
  for (int i = 0; i < n; i++) sum += cost[i * n + col_of_row[i]];
  if (!isfinite(sum)) return FM_EPORTS;
  if (total != NULL) *total = sum;
  return FM_OK;
}

int fm_assign(const fm_plan *plan, int n_agents, const int ehs_ports[], const double r_L[][3],
              const double v_L[][3], double T_s, double n_radps, fm_workspace *ws,
              int slot_of_agent[], double *total_dv_mps) {
  if (plan == NULL || ehs_ports == NULL || r_L == NULL || v_L == NULL || ws == NULL ||
      slot_of_agent == NULL)
    return FM_EINVAL;
  if (plan->n_slots < 1 || plan->n_slots > FM_MAX_SLOTS) return FM_EINVAL;
  if (n_agents > FM_MAX_SLOTS) return FM_ECAPACITY;
  if (n_agents != plan->n_slots) return FM_ECOUNT;
  if (!isfinite(T_s) || !(T_s > 0.0) || !isfinite(n_radps) || !(n_radps >= 0.0))
    return FM_ETRANSFER;
  const int n = n_agents;
  for (int i = 0; i < n; i++) {
    if (ehs_ports[i] < 0 || ehs_ports[i] > FM_PORTS) return FM_EINVAL;
    if (!finite3(r_L[i]) || !finite3(v_L[i])) return FM_ENONFINITE;
  }
  for (int i = 0; i < n; i++) {
    const double x0[6] = {r_L[i][0], r_L[i][1], r_L[i][2], v_L[i][0], v_L[i][1], v_L[i][2]};
    for (int j = 0; j < n; j++) {
      const fm_slot *s = &plan->slot[j];
      if (ehs_ports[i] < s->ports_needed) {
        ws->cost[i * n + j] = INFINITY; /* the agent lacks a port this slot links on */
        continue;
      }
      const double xf[6] = {s->r_L[0], s->r_L[1], s->r_L[2], 0.0, 0.0, 0.0};
      orbit_cw_transfer tr;
      if (orbit_cw_transfer2(n_radps, T_s, x0, xf, &tr) != ORBIT_OK) return FM_ETRANSFER;
      ws->cost[i * n + j] = tr.dv_total_mps;
    }
  }
  return fm_hungarian(n, ws->cost, &ws->hungarian, slot_of_agent, total_dv_mps);
}

/* ---- dispersal ------------------------------------------------------- */

/* splitmix64 (Steele et al. 2014), the dispersal's only randomness. */
static uint64_t disp_next(uint64_t *x) {
  uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
static double disp_unit(uint64_t *x) { return (double)(disp_next(x) >> 11) * 0x1.0p-53; }

int fm_disperse(const fm_dispersal *p, uint64_t seed, int n, double r_L[][3]) {
  if (p == NULL || n < 0 || (n > 0 && r_L == NULL)) return FM_EINVAL;
  if (!isfinite(p->min_m) || !isfinite(p->max_m) || !(p->min_m >= 0.0) || !(p->max_m > p->min_m) ||
      !finite3(p->centre_L))
    return FM_EDISPERSAL;
  uint64_t x = seed ^ 0x6469737065727365ULL; /* "disperse" */
  const double lo3 = pow(p->min_m, 3.0), hi3 = pow(p->max_m, 3.0);
  const double clear2 = FM_DISPERSE_CLEAR_M * FM_DISPERSE_CLEAR_M;
  for (int i = 0; i < n; i++) {
    int ok = 0;
    for (int tries = 0; tries < FM_DISPERSE_TRIES && !ok; tries++) {
      /* uniform in the shell: direction uniform on the sphere, r^3 uniform */
      const double zc = 2.0 * disp_unit(&x) - 1.0, ph = 2.0 * M_PI * disp_unit(&x);
      const double r = cbrt(lo3 + (hi3 - lo3) * disp_unit(&x)), rho = sqrt(fmax(0.0, 1.0 - zc * zc));
      double q[3] = {p->centre_L[0] + r * rho * cos(ph), p->centre_L[1] + r * rho * sin(ph),
                     p->centre_L[2] + r * zc};
      ok = 1;
      for (int j = 0; j < i && ok; j++) {
        const double *o = r_L[j];
        const double d2 = (q[0] - o[0]) * (q[0] - o[0]) + (q[1] - o[1]) * (q[1] - o[1]) +
                          (q[2] - o[2]) * (q[2] - o[2]);
        ok = d2 >= clear2;
      }
      if (ok) memcpy(r_L[i], q, sizeof q);
    }
    if (!ok) return FM_ENOROOM;
  }
  return FM_OK;
}

/* ---- completion ------------------------------------------------------ */

/* A latch of the edge (ia, pa) - (ib, pb): between the two agents, on the
 * planned ports or on the other port of the same face at either end (the
 * agents' port failover, docs/guidance.md: two slots share one edge). */
static int same_face(int p, int q) { return (p < 2) == (q < 2); }
static int latch_matches(const fm_latch *l, int ia, int pa, int ib, int pb) {
  return (l->agent_a == ia && same_face(l->port_a, pa) && l->agent_b == ib && same_face(l->port_b, pb)) ||
         (l->agent_a == ib && same_face(l->port_a, pb) && l->agent_b == ia && same_face(l->port_b, pa));
}

int fm_complete(const fm_plan *plan, int n_agents, const int slot_of_agent[],
                const fm_latch latches[], int n_latches, const double r_L[][3], double tol_m,
                fm_status *out) {
  if (plan == NULL || slot_of_agent == NULL || r_L == NULL || n_latches < 0 ||
      (n_latches > 0 && latches == NULL))
    return FM_EINVAL;
  if (plan->n_slots < 1 || plan->n_slots > FM_MAX_SLOTS || plan->n_edges > FM_MAX_EDGES)
    return FM_EINVAL;
  if (n_agents != plan->n_slots) return FM_ECOUNT;
  if (!isfinite(tol_m) || !(tol_m > 0.0)) return FM_EINVAL;
  int agent_of_slot[FM_MAX_SLOTS];
  for (int s = 0; s < n_agents; s++) agent_of_slot[s] = -1;
  for (int i = 0; i < n_agents; i++) {
    const int s = slot_of_agent[i];
    if (s < 0 || s >= n_agents || agent_of_slot[s] >= 0) return FM_EINVAL; /* not a permutation */
    agent_of_slot[s] = i;
    if (!finite3(r_L[i])) return FM_ENONFINITE;
  }
  fm_status st = {0, plan->n_edges, 0, 0, 0.0, -1};
  for (int e = 0; e < plan->n_edges; e++) {
    const fm_edge *ed = &plan->edge[e];
    const int ia = agent_of_slot[ed->a.slot], ib = agent_of_slot[ed->b.slot];
    int latched = 0;
    for (int k = 0; k < n_latches && !latched; k++)
      latched = latch_matches(&latches[k], ia, ed->a.port, ib, ed->b.port);
    st.edges_latched += latched;
    double d[3];
    for (int c = 0; c < 3; c++) d[c] = r_L[ia][c] - r_L[ib][c];
    const double err = fabs(vec_norm(d) - plan->params.spacing_m);
    st.edges_in_tol += err <= tol_m;
    if (st.worst_edge < 0 || err > st.max_edge_error_m) {
      st.max_edge_error_m = err;
      st.worst_edge = e;
    }
  }
  st.complete = st.edges_latched == st.edges && st.edges_in_tol == st.edges;
  if (out != NULL) *out = st;
  return st.complete;
}
