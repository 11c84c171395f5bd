/* scissor_ref.h — full-fidelity reference of one EHS scissor boom, for
 * validation tests only (never used by the simulator).
 *
 * One btMultiBody (Bullet, double precision): the base is the bus (a box,
 * floating or fixed), its links are the actuation bar, the 24 scissor links
 * and the end effector, closed by btMultiBodyPoint2Point constraints.  It
 * is slow (~0.3 ms per 1 kHz step) and only near-static accurate; the
 * practical model (world/phys.h: coupled prismatic segments + tip) is what
 * the simulator runs.  This model checks it.
 *
 * Geometry (boom frame: origin O = the bar's reference point on the boom
 * axis, +x along the boom, +y lateral in the scissor plane, joints about z).
 * Pair i = 1 .. N+2 (N = 10 intermediate pairs, plus the first and the last,
 * 2N+4 = 24 links of length 2 L_L) is an X of links A_i and B_i pinned at
 * their centres c_i on the axis; h = sqrt(L_L^2 - y^2) is the axial
 * projection of a half link:
 *
 *     bar (prismatic along y at x = 0; y = its coordinate)
 *      |
 *  +y  F===o A1 inner          o B1 outer = A2 inner    ...  o B12 outer - SB
 *      |     `.            .'     `.            .'             |
 *   0  O-------`-- P1 (X) '----------`-- c2 (X) ---- ... c12 --T------* contact
 *      |     .'   pivot    `.     .'            `.             |      point
 *  -y  |   o B1 inner          o A1 outer = B2 inner ...  o A12 outer - SA
 *      |<-L_B->|<--h-->|<------ 2h ------>|  ...  |<--h-->|<-L_E->|
 *     x=0     L_B (A1's and B1's inner ends are at L_B - h: behind the
 *                  bar once h > L_B; F slides along the bar to follow)
 *
 *  * The bar is a prismatic link of the bus moving along y at axial x = 0
 *    (O).  A follower F slides along the bar (prismatic along x) and is
 *    pinned to the inner end of A_1: the bar sets that end's lateral
 *    position, y = the bar coordinate = the lateral displacement of the
 *    inner link ends (B_1's inner end sits at -y by symmetry).
 *  * The first pair is the lever: A_1 and B_1 pivot at their centres on
 *    the bus at P1 = (L_B, 0) ("the first link pivots at L_B").  Its inner
 *    halves point back toward the bar, its outer halves start the boom:
 *    the first pair contributes ONE half-link projection h ahead of P1.
 *  * Pairs 2 .. N+2 (the N intermediate pairs and the last pair) are full
 *    X's, 2h each: B_{i+1}'s inner end is pinned to A_i's outer end (tree
 *    joint), A_{i+1} to B_{i+1} at the centre c_{i+1} = c_i + 2h (tree
 *    joint), A_{i+1}'s inner end to B_i's outer end (loop closure).
 *  * A gear between A_1 and B_1 at P1 (q_A1 = -q_B1, first_pair_gear)
 *    keeps the boom symmetric locally; without it only the tip slots
 *    below do, through 24 links, and PGS converges far too slowly.
 *  * The end effector T slides on the boom axis (prismatic along x from
 *    the bus: an ideal guide that only removes T's lateral and rotation
 *    null modes); two slot followers SA, SB on T (prismatic along y) are
 *    pinned to the outer ends of A_{N+2} and B_{N+2} at axial L_B + 23h;
 *    requiring both outer ends on T's slot line also makes the boom
 *    symmetric (the angles of A and B about P1 opposite), which the single
 *    bar alone would not.  The contact point is L_E ahead of the slot line.
 *
 *  So the contact point is at L_E + L_B + (1 + 2(N+1)) h from the bar:
 *      x(y) = L_E + L_B + (2N + 3) sqrt(L_L^2 - y^2)          (paper eq. 1)
 *  — one half projection for the first pair (the lever), two for each of
 *  the N intermediate pairs and two for the last pair.
 *
 * Multibody tree (29 links): bar, F (on bar), T, SA, SB (on T), A1, B1 (on
 * the bus at P1), then B2 (on A1's outer end), A2 (on B2's centre), B3 (on
 * A2's outer end), ... A12.  Point-to-point closures: F-A1 inner end, the
 * N+1 = 11 closures A_{i+1} inner end - B_i outer end, SA-A12 outer end,
 * SB-B12 outer end (14).  Every link has a collider with mask 0 (without
 * link colliders the point constraints are silently ignored, NOTES.md).
 *
 * Masses: links 0.05 kg slender rods (I = m (2 L_L)^2 / 12 across); the
 * end effector m_tip split as T = m_tip - 2 m_slot and SA, SB m_slot each
 * (all at the slot line, so it moves as one body along x); bar and F small
 * (they belong to m_head in the practical model; the bar's lateral motion
 * is the only off-axis momentum of the whole model).
 *
 * Solver (documented defaults, scissor_ref_params): dt 1 ms, 100 PGS
 * iterations, ERP 0.2 on every constraint (Baumgarte, split impulse off so
 * position correction is part of the velocity solve), CFM 0 (rigid pins:
 * the loops are kinematically consistent, no redundancy except the planar
 * z rows which are identically satisfied).  The bar servo is a
 * btMultiBodyJointMotor (implicit, so stable at any gain) with target
 * velocity ydot_ref + (y_ref - y)/tau, force-limited to bar_f_max.  By
 * default (lever_drive) that motor sits on A_1's pivot, commanded to
 * -phi(y_ref) = -asin(y_ref/L_L): the same internal actuation seen from the
 * bus, but well conditioned near the folded end, where dx/dy ~ 10^3 and a
 * motor on y itself leaves the PGS solve unconverged (x errors of 2-20 mm
 * at x = 0.5-1.5 m, measured).  The bar is then passive and y is read off it.
 *
 * Placement: the boom frame sits in the bus frame at O = bar_origin_B with
 * axes x_B, y_B, z_B (the practical model with R_BM = I puts its bar at
 * C_B - (x_folded/2) x_B: pass that as bar_origin_B to compare).
 */
#ifndef SD_SCISSOR_REF_H
#define SD_SCISSOR_REF_H

#include "ehs_geom.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct scissor_ref scissor_ref;

typedef struct scissor_ref_params {
  ehs_geom g;               /* N, L_L, L_B, L_E, link and tip masses */
  int floating_base;        /* 0: the bus is fixed (statics), 1: free floating */
  double m_bus;             /* [kg] base mass (bus and whatever is rigid with it) */
  double bus_size[3];       /* [m] bus box full sizes (inertia, collider) */
  double bar_origin_B[3];   /* [m] O in the bus frame (bus origin = base COM) */
  double y0;                /* [m] initial bar position (assembled exactly) */
  double m_bar, m_follower, m_slot; /* [kg] small bodies (see header) */
  double dt;                /* [s] step, 1e-3 */
  int solver_iterations;    /* 100 */
  double erp, cfm;          /* 0.2, 0 */
  int use_mlcp;             /* 1: direct (Dantzig) MLCP solve, 0: PGS (default) */
  int first_pair_gear;      /* 1: gear q_A1 = -q_B1 (symmetry enforced locally) */
  int lever_drive;          /* 1: the servo drives the first pair's pivot to phi(y_ref)
                               (bar passive), 0: a motor on the bar itself */
  int slot_b_pin;           /* 1: pin SB to B12 too (symmetry also from the tip) */
  double bar_f_max;         /* [N] servo force limit, 1e3 */
  double servo_tau;         /* [s] servo position time constant, 0.01 */
} scissor_ref_params;

/* Defaults above from g (ehs_geom_default): bus 27.7 kg, 246.3 x 246.3 x
 * 454 mm, fixed, O at the origin, y0 = g->y_max. */
void scissor_ref_default_params(scissor_ref_params *p, const ehs_geom *g);
/* 0, or -1 on bad parameters or a Bullet exception. */
int scissor_ref_create(scissor_ref **out, const scissor_ref_params *p);
void scissor_ref_destroy(scissor_ref *s);

/* Bar position servo (stays on until scissor_ref_set_bar_force). */
void scissor_ref_set_bar_servo(scissor_ref *s, double y_ref, double ydot_ref);
/* Bar force along +y for the next step only; switches the servo off. */
void scissor_ref_set_bar_force(scissor_ref *s, double f_y);
void scissor_ref_step(scissor_ref *s);

double scissor_ref_time(const scissor_ref *s);
double scissor_ref_y(const scissor_ref *s);     /* [m] bar coordinate */
double scissor_ref_ydot(const scissor_ref *s);
/* [m] contact point distance from the bar point O along the boom axis,
 * from the simulated bodies (eq. 1 only as far as the model realises it). */
double scissor_ref_x(const scissor_ref *s);
/* [m] contact point in the bus frame. */
void scissor_ref_tip_B(const scissor_ref *s, double tip_B[3]);
/* Base (bus) COM velocity [m/s] and angular velocity [rad/s], world. */
void scissor_ref_bus_velocity(const scissor_ref *s, double v_W[3], double w_W[3]);
/* Base linear momentum m_bus v (world) and the whole multibody's. */
void scissor_ref_bus_momentum(const scissor_ref *s, double p_W[3]);
void scissor_ref_total_momentum(const scissor_ref *s, double p_W[3]);
/* [m] largest point-to-point constraint violation now. */
double scissor_ref_max_pin_error(const scissor_ref *s);
/* [N] bar force the servo applied in the last step. */
double scissor_ref_bar_force(const scissor_ref *s);

#ifdef __cplusplus
}
#endif
#endif
