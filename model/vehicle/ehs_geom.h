/* ehs_geom.h — geometry of the extensible hook system (paper section II,
 * eq. 1, Table I), shared by the world and the agents (docs/physics.md, "EHS
 * geometry and paper eq. 1" and "EHS mount frames and joints").
 *
 * The scissor boom: N pairs of intermediate links plus the first and last
 * pair, 2N + 4 = 24 links of length 2 L_L.  The actuation bar moves the
 * inner link ends by y (J1); the end-effector contact point is then at
 *     x(y) = L_E + L_B + (2N + 3) sqrt(L_L^2 - y^2)          (paper eq. 1)
 * from the bar.  y = L_L would be fully folded (links across the boom),
 * y = 0 fully straight; the stroke [y_min, y_max] keeps away from both:
 * at y_max the folded boom fits its box, at y_min the reach is 5.026 m.
 * Extension decreases as y grows: dx/dy < 0.
 *
 * Virtual work maps the bar force F_y (along +y) to the force along the
 * extension: F_x dx = F_y dy, so F_x = F_y / (dx/dy).  Near y_max the bar has
 * almost no authority (|dx/dy| ~ 10^3), near y_min the most.
 *
 * Mount and joints (per port, the mount frame M: x_M the face's outward
 * normal, y_M in the face plane toward the port's side (+y_B for ports 0
 * and 2, -y_B for 1 and 3), z_M = x_M x y_M):
 *   J3 rotates the whole EHS about x_M through the box centre C;
 *   J2 rotates the boom about the J3-rotated z_M through C; positive J2
 *      swings the boom from x_M toward y_M (outboard, around the bus edge);
 *   J1 extends the boom along its axis d: the bar sits at C - (x_folded/2) d,
 *      the end effector contact point at C + (x - x_folded/2) d.
 * All zero: the boom folded in its box, pointing along the face normal.
 */
#ifndef SD_EHS_GEOM_H
#define SD_EHS_GEOM_H

#ifdef __cplusplus
extern "C" {
#endif

/* Joint ranges: J2 swings the boom up to 170 deg either way from the face
 * normal (135 deg passes the bus edge, paper section IV-B); J3 turns a full
 * half-turn either way. */
#define EHS_J2_LIMIT_DEG 170.0
#define EHS_J3_LIMIT_DEG 180.0

/* The practical boom's scissor mass in the world: EHS_SEGMENTS segments
 * (phys_ehs_spec.segments; docs/physics.md, "The boom in the world").  1 =
 * one mid-link at half the extension plus the tip: its linear momentum is
 * exact, (m_links/2 + m_tip) xdot; its rotational inertia counts the links
 * as m x^2/4 instead of m x^2/3.  More segments need gear constraints
 * between them, which the solver keeps only to ~8 cm against an end stop
 * at 10 iterations (tests/physics). */
#define EHS_SEGMENTS 1

typedef struct ehs_geom {
  int N;              /* 10: pairs of intermediate links (24 links) */
  double L_L;         /* [m] 0.22: half link length (links 0.44 m fit the 0.44454 m box) */
  double L_B;         /* [m] 0.03: actuation bar to the first link */
  double L_E;         /* [m] 0.05: last link to the end-effector contact point */
  double y_min;       /* [m] stroke end, deployed: x(y_min) = 5.026 m */
  double y_max;       /* [m] stroke end, folded: x(y_max) = 0.19 m (10 mm inside the
                         0.200 m box depth) */
  /* Mass split of the 2.41 kg EHS (Table I): */
  double m_housing;   /* [kg] 0.60: J3 stage and housing (turns with J3) */
  double m_head;      /* [kg] 0.30: J2 stage, bar and its drive (turns with J2) */
  double m_links;     /* [kg] 1.20: the 24 links, 0.05 kg each, spread along the boom */
  double m_tip;       /* [kg] 0.31: end effector (permanent + electro magnet) */
} ehs_geom;

/* The documented parameter set above; y_min and y_max solved from the reach
 * and the folded length. */
void ehs_geom_default(ehs_geom *g);
/* The default set with its four masses scaled to total ehs_mass_kg
 * (vehicle.ehs_mass_kg; 2.41 leaves it as it is). */
void ehs_geom_for_mass(ehs_geom *g, double ehs_mass_kg);
/* Bar state from the extension: x clamped into the stroke, y = y(x) and
 * ydot = xdot / (dx/dy) there (never NaN or infinite). */
void ehs_bar_state(const ehs_geom *g, double x, double xd, double *y, double *yd);
/* Paper eq. 1 [m]; y in [0, L_L]. */
double ehs_x_of_y(const ehs_geom *g, double y);
/* Inverse of eq. 1 on y in [0, L_L]: y = sqrt(L_L^2 - ((x - L_E - L_B)/(2N+3))^2).
 * Returns 0, or -1 when x is outside [L_E + L_B, L_E + L_B + (2N+3) L_L]. */
int ehs_y_of_x(const ehs_geom *g, double x, double *y);
/* dx/dy = -(2N+3) y / sqrt(L_L^2 - y^2)  (< 0 for y > 0). */
double ehs_dxdy(const ehs_geom *g, double y);
/* F_x = F_y / (dx/dy): extension force from a bar force [N]. */
double ehs_fx_of_fy(const ehs_geom *g, double y, double f_y);
double ehs_x_folded(const ehs_geom *g); /* x(y_max) [m] */
double ehs_reach(const ehs_geom *g);    /* x(y_min) [m], 5.026 */
double ehs_mass(const ehs_geom *g);     /* [kg] total, 2.41 */
/* Inertia [kg m^2] about the J2 axis of the practical boom (point
 * segments at (i - 1/2)/k of the extension, the head at the bar, the tip)
 * at extension x; the _k forms for any segment count k >= 1, the plain
 * ones for the world's EHS_SEGMENTS. */
double ehs_j2_inertia_k(const ehs_geom *g, double x, int segments);
double ehs_j2_inertia(const ehs_geom *g, double x);
/* J3's own part: housing and head as a cuboid of the folded box's 122.51 x
 * 444.54 mm face (Table I) turning about x_M [kg m^2]. */
double ehs_j3_box_inertia(const ehs_geom *g);
/* Inertia about J3 at extension x and J2 angle q2: box + sin^2 q2 I_j2(x). */
double ehs_j3_inertia_k(const ehs_geom *g, double x, double q2, int segments);
double ehs_j3_inertia(const ehs_geom *g, double x, double q2);
/* Effective mass [kg] of the extension coordinate x: m_links sum_i
 * ((i - 1/2)/k)^2 / k + m_tip. */
double ehs_x_mass_k(const ehs_geom *g, int segments);
double ehs_x_mass(const ehs_geom *g);
/* Mount frame of port 0..3 (above): columns x_M, y_M, z_M in bus axes. */
void ehs_mount_axes(int port, double R_BM[3][3]);
/* Joint axes and boom direction in bus axes at joint angles q3, q2:
 * a3 = x_M, a2 = Rx(q3) z_M, d = Rx(q3) (cos q2 x_M + sin q2 y_M). */
void ehs_axes_B(int port, double q3, double q2, double a3_B[3], double a2_B[3], double d_B[3]);

#ifdef __cplusplus
}
#endif
#endif
