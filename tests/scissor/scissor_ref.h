/* scissor_ref.h — full-fidelity reference of one EHS scissor boom, for
 * validation tests only (never used by the simulator).
 *
 * One btMultiBody (Bullet, double precision): the base is the bus (a box,
 * floating or fixed), its links are the actuation bar, the 24 scissor links
 * and the end effector, closed by btMultiBodyPoint2Point constraints.  It
 * is slow (~0.3 ms per 1 kHz step) and only near-static accurate; the
 * practical model (world/phys.h: coupled prismatic segments + tip) is what
 * the simulator runs.  This model checks it (docs/physics.md, "The boom in
 * the world"; its contact point follows paper eq. 1, "EHS geometry and
 * paper eq. 1").  scissor_ref.cpp describes the linkage, the multibody
 * tree, the masses and the solver settings.
 *
 * Boom frame: origin O = the bar's reference point on the boom axis, +x
 * along the boom, +y lateral in the scissor plane, joints about z; the bar
 * coordinate y is the lateral displacement of the inner link ends.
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
