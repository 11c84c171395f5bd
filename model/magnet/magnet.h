/* magnet.h — the magnetic end effectors of the EHS tips: a permanent magnet
 * plus a coaxial coil per tip, the capped dipole pair model and the
 * neighbour search (docs/physics.md, "Magnets and coils", has the
 * equations, the near-field cap, the polarity convention, the coil circuit
 * and the default coil's design).  Pure C11: no Bullet, no DDS.  The world
 * calls mag_step every physics step with the tip magnets of all cubesats and
 * applies the forces and torques to the tip links, and mag_coil_step for
 * each tip's coil.
 *
 * Units SI throughout: m, N, N m, A, A m^2, T, V, ohm, H, s, W, J.
 * Vectors "_W" are in one common world frame (any inertial or swarm frame:
 * the model is frame-free, only position differences and directions enter).
 *
 * Pair (r = p2 - p1): the dipole force F2 on 2 (F1 = -F2) and torques tau1,
 * tau2 with tau1 + tau2 + r x F2 = 0; below r_cap_m the values at r_cap_m
 * (torques corrected to keep that balance), then |F2| capped at f_contact_N.
 * Tip: m_W = polarity (m_perm + k_coil i) u_W, u_W the outward boom axis,
 * polarity +1 for ports 0, 1 and -1 for ports 2, 3 (a +x-face tip facing a
 * -x-face tip attracts).  Coil: L di/dt = V - R i with V held over a step
 * and chosen so the current follows a first-order response of tau_loop_s at
 * the step instants; |i_cmd| > i_max is an error here (the world clamps
 * before calling); unpowered, the bridge freewheels (V = 0).
 * Neighbour search: all pairs of tips of different owners within r_cut_m on
 * a hashed uniform grid, sorted by (i, j) and summed in that order, so the
 * results do not depend on the hash.
 *
 * Errors: 0 ok, negative MAG_E* (the X-macro table below, mag_strerror).
 * No allocation anywhere: the caller provides the grid's memory.
 * Deterministic: no randomness; same inputs -> bit-identical outputs.
 */
#ifndef SD_MAGNET_H
#define SD_MAGNET_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MAG_MU0 1.25663706212e-6 /* [N/A^2] vacuum permeability, CODATA 2018 */
#define MAG_POS_MAX_M 1.0e9      /* [m] |coordinate| limit of tips and field points */
#define MAG_R_CUT_MIN_M 1.0e-3   /* [m] smallest accepted r_cut_m */
#define MAG_AXIS_TOL 1.0e-6      /* | |u| - 1 | accepted for a unit axis */
#define MAG_CELL_MARGIN 1.0e-3   /* grid cell = r_cut_m (1 + MAG_CELL_MARGIN) */

#define MAG_ERRNO_MAP(X)                                                               \
  X(MAG_OK, 0, "ok")                                                                   \
  X(MAG_EINVAL, -1, "invalid argument (null pointer, n < 0 or n > max_tips)")          \
  X(MAG_ENONFINITE, -2, "NaN or infinite input")                                       \
  X(MAG_ERANGE, -3, "input out of range (|i_cmd| > i_max, |position| > 1e9 m, r = 0)") \
  X(MAG_EAXIS, -4, "tip axis is not a unit vector")                                    \
  X(MAG_EPARAMS, -5, "invalid parameters")                                             \
  X(MAG_ENOMEM, -6, "grid workspace too small for max_tips / max_pairs")               \
  X(MAG_ENOSPC, -7, "more pairs than the grid's max_pairs")                            \
  X(MAG_ESTALE, -8, "grid not built from these tips (call mag_pairs/mag_step first)")  \
  X(MAG_ETIME, -9, "time not increasing (t_ns <= last t_ns)")                          \
  X(MAG_EPORT, -10, "port out of range 0..3")

typedef enum mag_err {
#define MAG_ENUM_(name, val, str) name = (val),
  MAG_ERRNO_MAP(MAG_ENUM_)
#undef MAG_ENUM_
} mag_err;

/* Text of a return code; "unknown mag error" for anything else. */
const char *mag_strerror(int err);

/* ---------------------------------------------------------------- dipoles */

/* Pure dipole field B [T] of moment m [A m^2] at offset r [m] from it.
 * MAG_ERANGE for r = 0, MAG_ENONFINITE for NaN/inf. */
int mag_dipole_field(const double m_Am2[3], const double r_m[3], double B_T[3]);
/* Pure dipole pair (no cap): r = p2 - p1; force on 2 (F1 = -F2) [N],
 * torques on 1 and 2 [N m].  Any output pointer may be NULL. */
int mag_dipole_pair(const double m1_Am2[3], const double m2_Am2[3], const double r_m[3],
                    double F2_N[3], double tau1_Nm[3], double tau2_Nm[3]);
/* Contact pull B^2 A / (2 mu0) of two identical coaxial cylinders of moment
 * m [A m^2], diameter d [m], length l [m], face to face (docs/physics.md, "Magnets and coils").
 * 40.96 N for (0.8, 0.01, 0.01); NaN for non-positive or non-finite input. */
double mag_contact_pull_N(double m_Am2, double d_m, double l_m);

/* ------------------------------------------------------------ the model */

typedef struct mag_params {
  double r_cut_m;     /* [m] 1.25: pair and field cutoff (the neighbour search); >= 1e-3.
                         Raise it for stronger magnets or a finer magnetometer model. */
  double r_cap_m;     /* [m] 0.025: below it the dipole values at r_cap (2.5 magnet
                         diameters); 0 < r_cap < r_cut */
  double f_contact_N; /* [N] 41: cap on |F| of one pair (the contact pull) */
} mag_params;

/* The defaults above. */
void mag_default_params(mag_params *p);
/* 0 or MAG_EPARAMS (non-finite, r_cut < 1e-3, r_cap <= 0 or >= r_cut,
 * f_contact <= 0). */
int mag_params_validate(const mag_params *p);

/* One end-effector magnet as the world sees it this step. */
typedef struct mag_tip {
  int32_t owner;   /* cubesat (agent) id: tips of one owner never pair */
  double p_W[3];   /* [m] magnet centre, world; |coordinate| <= 1e9 */
  double u_W[3];   /* unit outward boom axis, world (| |u| - 1 | <= 1e-6) */
  double m_Am2;    /* [A m^2] signed moment along u_W (mag_coil_moment) */
} mag_tip;

/* Capped pair model (above) between tips a (= 1) and b (= 2),
 * r = p_b - p_a, owners ignored: force on b (on a: -F_b) [N], torques [N m].
 * Validates both tips like mag_step. */
int mag_pair_wrench(const mag_params *p, const mag_tip *a, const mag_tip *b, double F_b_N[3],
                    double tau_a_Nm[3], double tau_b_Nm[3]);

/* Per-tip result of mag_step: apply f_W at the magnet centre p_W. */
typedef struct mag_wrench {
  double f_W[3];   /* [N] world */
  double tau_W[3]; /* [N m] world */
} mag_wrench;

/* A pair of tips within the cutoff, i < j (indices into the tips array). */
typedef struct mag_pair {
  int i, j;
  double d_m;      /* [m] |p_j - p_i| */
} mag_pair;

/* Workspace of the neighbour search: caller-allocated, opaque.  Not
 * thread-safe (mag_field_at uses its scratch). */
typedef struct mag_grid {
  int max_tips, max_pairs;
  double r_cut_m;        /* [m] from the params given to mag_grid_init */
  double cell_m;         /* [m] r_cut_m (1 + MAG_CELL_MARGIN) */
  int n;                 /* tips of the last build, -1 before the first */
  const mag_tip *tips;   /* the array of the last build (identity only) */
  uint32_t n_buckets;
  int64_t *cell;         /* [3 max_tips] cell of each tip */
  uint32_t *bucket;      /* [max_tips] bucket of each tip */
  int *start;            /* [n_buckets + 1] bucket starts in order[] */
  int *order;            /* [max_tips] tips by bucket, then index */
  int *scratch;          /* [max_tips] candidates of one tip */
  mag_pair *pairs;       /* [max_pairs] */
  int n_pairs;           /* pairs of the last build */
  int n_pairs_needed;    /* after MAG_ENOSPC: how many there were */
  int err_tip;           /* index of the offending tip after an input error, else -1 */
} mag_grid;

/* Bytes of memory mag_grid_init needs (max_tips >= 1, max_pairs >= 0);
 * 0 if the size would overflow.  A docked swarm has ~1-3 pairs per tip;
 * max_pairs = 8 max_tips is generous. */
size_t mag_grid_bytes(int max_tips, int max_pairs);
/* Set g up on mem[bytes] (8-byte aligned, lives as long as g).  0,
 * MAG_EINVAL, MAG_EPARAMS or MAG_ENOMEM (bytes < mag_grid_bytes). */
int mag_grid_init(mag_grid *g, void *mem, size_t bytes, int max_tips, int max_pairs,
                  const mag_params *p);
void mag_grid_fini(mag_grid *g);

/* Build the grid from tips[0..n) and find the pairs (above);
 * *pairs (may be NULL) points into the workspace, valid until the next
 * build.  Errors: MAG_EINVAL, MAG_EPARAMS (p->r_cut_m differs from the
 * grid's), MAG_ENONFINITE / MAG_ERANGE / MAG_EAXIS (g->err_tip names the
 * tip), MAG_ENOSPC (g->n_pairs_needed; the grid is unusable until rebuilt).
 * After an error *n_pairs = 0 and the grid is marked unbuilt. */
int mag_pairs(mag_grid *g, const mag_params *p, const mag_tip *tips, int n,
              const mag_pair **pairs, int *n_pairs);
/* Per-tip force and torque out[0..n) summed over all pairs within the
 * cutoff (builds the grid: mag_pairs).  On error out[] is all zeros. */
int mag_step(mag_grid *g, const mag_params *p, const mag_tip *tips, int n, mag_wrench *out);
/* Field [T] at x_W [m] of every tip within r_cut_m of it, the point's own
 * cubesat included (the magnetometer's disturbance, paper section II),
 * summed in tip order; within r_cap_m of a tip its field at r_cap_m along
 * the current direction (the tip's axis if coincident).  tips and n must be
 * those of the last successful mag_pairs/mag_step, unchanged since
 * (MAG_ESTALE otherwise). */
int mag_field_at(mag_grid *g, const mag_params *p, const mag_tip *tips, int n,
                 const double x_W[3], double B_W_T[3]);

/* ---------------------------------------------------- one end effector */

typedef struct mag_coil_params {
  double m_perm_Am2;   /* [A m^2] 0.8: permanent magnet (10 x 10 mm NdFeB) */
  double magnet_d_m;   /* [m] 0.010: its diameter (contact pull, r_cap) */
  double magnet_l_m;   /* [m] 0.010: its length */
  double k_coil_Am2_per_A; /* [A m^2/A] 0.628: coil moment per ampere */
  double R_ohm;        /* [ohm] 3.3 */
  double L_H;          /* [H] 7.9e-3 */
  double v_max_V;      /* [V] 8: bridge voltage limit, >= R i_max */
  double i_max_A;      /* [A] 1.6: largest commandable |i_cmd| */
  double tau_loop_s;   /* [s] 0.020: current loop time constant (0: dead-beat) */
} mag_coil_params;

void mag_coil_default(mag_coil_params *p);
/* 0 or MAG_EPARAMS: non-finite, m_perm < 0, any of d, l, k, R, L, v_max,
 * i_max <= 0, tau_loop < 0, or R i_max > v_max (i_max not holdable). */
int mag_coil_params_validate(const mag_coil_params *p);
/* The current that cancels the permanent magnet: -m_perm / k_coil [A]. */
double mag_coil_cancel_current_A(const mag_coil_params *p);
/* Signed moment along the outward axis [A m^2]: polarity (m_perm + k i). */
double mag_coil_moment(const mag_coil_params *p, int polarity, double i_A);
/* The documented gender (above): ports 0, 1 -> +1, 2, 3 -> -1.
 * 0 or MAG_EPORT. */
int mag_port_polarity(int port, int *polarity);

typedef struct mag_coil_cmd {
  int powered;     /* 0: safe, bridge off (V = 0, i_cmd ignored) */
  double i_cmd_A;  /* [A] requested current, |i_cmd| <= i_max */
} mag_coil_cmd;

typedef struct mag_coil_state {
  double i_A;          /* [A] coil current (0 after reset) */
  int64_t t_ns;        /* [ns] sim time of the last step (or the reset) */
  double energy_J;     /* [J] cumulative resistive energy int R i^2 dt */
  double supply_J;     /* [J] cumulative int V i dt (negative: returned) */
  double max_power_W;  /* [W] peak of the per-step mean resistive power */
  double saturated_s;  /* [s] time with |V| at v_max */
} mag_coil_state;

typedef struct mag_coil_out {
  double i_A;          /* [A] current at the end of the step */
  double v_V;          /* [V] voltage held over the step */
  double power_W;      /* [W] mean resistive power over the step, E_R / dt */
  double e_R_J;        /* [J] resistive energy of the step */
  double e_supply_J;   /* [J] supply energy of the step */
  int saturated;       /* 1 if |V| hit v_max */
} mag_coil_out;

/* A command the caller must refuse: 0, MAG_EINVAL (null), MAG_ENONFINITE
 * (i_cmd NaN/inf), MAG_ERANGE (|i_cmd| > i_max).  An unpowered command is
 * always acceptable.  why[len] (may be NULL) gets a one-line reason. */
int mag_coil_validate(const mag_coil_params *p, const mag_coil_cmd *cmd, char *why,
                      size_t len);
/* 0 or MAG_EINVAL / MAG_EPARAMS; then mag_coil_reset(s, t0_ns). */
int mag_coil_init(mag_coil_state *s, const mag_coil_params *p, int64_t t0_ns);
/* Current 0, accounting 0, clock at t0_ns. */
void mag_coil_reset(mag_coil_state *s, int64_t t0_ns);
/* Advance from s->t_ns to t_ns (the coil circuit above).  Errors (state unchanged,
 * *out zeroed): MAG_EINVAL, MAG_ETIME (t_ns <= s->t_ns), the errors of
 * mag_coil_validate.  No allocation. */
int mag_coil_step(mag_coil_state *s, const mag_coil_params *p, const mag_coil_cmd *cmd,
                  int64_t t_ns, mag_coil_out *out);
void mag_coil_fini(mag_coil_state *s);

#ifdef __cplusplus
}
#endif
#endif
