/* magnet.h — the magnetic end effectors of the EHS tips (DESIGN.md section
 * 3, "End effectors"; NOTES.md "Physics references").  Pure C11: no Bullet,
 * no DDS.  The world calls mag_step every physics step with the tip magnets
 * of all cubesats and applies the forces and torques to the tip links.
 *
 * Units SI throughout: m, N, N m, A, A m^2, T, V, ohm, H, s, W, J.
 * Vectors "_W" are in one common world frame (any inertial or swarm frame:
 * the model is frame-free, only position differences and directions enter).
 *
 * 1. Dipole physics.  mu0 = MAG_MU0 (CODATA 2018).  For r = p2 - p1,
 *    rh = r / |r|:
 *      B1(r)  = mu0 / (4 pi |r|^3) [3 (m1.rh) rh - m1]               field of 1 at 2
 *      F2     = 3 mu0 / (4 pi |r|^4) [(m1.rh) m2 + (m2.rh) m1 + (m1.m2) rh
 *                                      - 5 (m1.rh)(m2.rh) rh]        force on 2
 *      F1     = -F2
 *      tau2   = m2 x B1(r),  tau1 = m1 x B2(-r)                      torques
 *    The torques are not equal and opposite; angular momentum about any
 *    common point is conserved: tau1 + tau2 + r x F2 = 0 (forces applied at
 *    the magnet centres).  F2 = -grad_p2 U, U = -m2.B1.
 *    Coaxial (m1, m2 along rh, same sense): F = 3 mu0 m1 m2 / (2 pi r^4),
 *    attracting (6 mN for 1 A m^2 each at 10 cm); side by side (both
 *    perpendicular to rh, parallel): 3 mu0 m1 m2 / (4 pi r^4), repelling.
 *
 *    Near field (mag_params).  The dipole model holds only beyond 2-3 magnet
 *    diameters.  For |r| < r_cap_m the pair's force and torques are the
 *    dipole values at distance r_cap_m along the current direction rh
 *    (continuous at r_cap_m, bounded), with the torques corrected by
 *    +1/2 (r_cap_m - |r|) rh x F2 each, so that tau1 + tau2 + r x F2 = 0
 *    still holds exactly (without it the cap would create angular momentum).
 *    Then, at any distance, if |F2| > f_contact_N, F2 and both torques are
 *    scaled by f_contact_N / |F2| (keeps F1 = -F2 and the balance).
 *    f_contact_N is the contact pull of the two magnets face to face,
 *    F = B^2 A / (2 mu0) (Maxwell stress over the pole face A), with B the
 *    on-axis field at the interface of two identical coaxial cylinders
 *    (radius a, length l, remanence Br = mu0 m / (pi a^2 l)) in contact:
 *    B = Br l / sqrt(a^2 + l^2) (mag_contact_pull_N).  Default magnet
 *    10 x 10 mm NdFeB, m = 0.8 A m^2: Br = 1.28 T, B = 1.145 T,
 *    A = 78.5 mm^2, F_contact = 40.96 N -> 41 N.  With the default
 *    r_cap_m = 25 mm (2.5 diameters) the capped pull of two permanent
 *    magnets is 0.98 N, 5.0 N with both coils boosting at i_max: the contact
 *    cap binds only for a smaller r_cap_m (the dipole pull at 10 mm, faces
 *    touching, i.e. centres one magnet length apart, would be 38 N,
 *    consistent with the 41 N).  At |r| < 1e-12 m
 *    (coincident magnets) rh is taken as tip 1's axis u1.
 *
 * 2. One end effector (mag_coil_*): a permanent magnet of moment m_perm_Am2
 *    plus a coaxial coil of moment k_coil * i.  Its moment vector is
 *        m_W = polarity (m_perm_Am2 + k_coil i) u_W             (mag_coil_moment)
 *    u_W the tip's outward boom axis, polarity = +1 or -1 per port.  A
 *    positive current strengthens the tip's own magnet, whatever its
 *    polarity; i = -m_perm / k_coil cancels it (the paper's undocking).
 *
 *    Polarity convention (mag_port_polarity): two tips facing each other
 *    have outward axes u_b = -u_a = -rh.  If both moments pointed outward,
 *    m_a = m rh and m_b = -m rh, the bracket of F2 is (-1 - 1 - 1 + 5) m^2 rh:
 *    F_b = +3 mu0 m^2 / (2 pi r^4) rh, they REPEL as strongly as parallel
 *    ones attract; a moment along the boom axis maps to its opposite under
 *    any half-turn, so it cannot be androgynous.  The tips are therefore
 *    gendered by face: ports 0 and 1 (+x face) have their north pole
 *    outward (polarity +1), ports 2 and 3 (-x face) their south pole
 *    outward (polarity -1).  A +x-face tip facing
 *    a -x-face tip then has parallel coaxial moments and attracts; two tips
 *    of the same face kind repel (a formation plans +x-to--x dockings, as in
 *    a ring where every cubesat's +x face looks at the next one).
 *
 *    Coil circuit: L di/dt = V - R i, |V| <= v_max_V.  The agent commands a
 *    current |i_cmd| <= i_max_A.  The internal current loop holds V constant
 *    over each step (zero-order hold) and picks it so that, unsaturated, the
 *    current follows a first-order response of time constant tau_loop_s
 *    exactly at the step instants:
 *        a = exp(-dt R / L),  g = (1 - exp(-dt / tau_loop)) / (1 - a)
 *        V = clamp(R (i + g (i_cmd - i)), -v_max_V, v_max_V)
 *        i <- V / R + (i - V / R) a               (exact R-L solution)
 *    so i_cmd - i shrinks by exp(-dt / tau_loop) per step (tau_loop = 0:
 *    dead-beat, one step); when V saturates the current follows the R-L
 *    exponential towards +-v_max_V / R.  Unpowered (safe, DESIGN.md section
 *    2): the bridge freewheels, V = 0, the current decays with L / R.
 *    Energy per step, exact for the exponential: resistive
 *    E_R = int R i^2 dt (what heats the coil; the power to report), supply
 *    E_V = int V i dt = E_R + L (i1^2 - i0^2) / 2.
 *
 *    Default coil (mag_coil_default): 500 turns of AWG 22 copper on a 40 mm
 *    mean diameter, 20 mm long, 10 mm deep, around the magnet:
 *      k_coil = N pi d^2 / 4 = 0.628 A m^2/A; i_cancel = 0.8 / 0.628 = 1.27 A
 *      i_max = 1.6 A (cancel + 26 %; boost to 1.80 A m^2); R = 3.3 ohm
 *      (62.8 m at 52.9 mohm/m, 20 C); L = 7.9 mH (Wheeler multilayer
 *      31.6 N^2 r^2 / (6 r + 9 l + 10 c) uH, r l c in m), L/R = 2.4 ms;
 *      v_max = 8 V (2S battery bus, >= R i_max = 5.3 V); tau_loop = 20 ms.
 *      Cancelling costs R i^2 = 5.4 W, full current 8.4 W.
 *    Strict limit: |i_cmd| > i_max is an error here, never clamped.  Where
 *    DESIGN.md section 2 wants a command beyond a limit saturated (up to
 *    10x, rejected beyond), the world clamps before calling and counts
 *    the saturated time itself; mag_coil_validate is the strict check.
 *
 * 3. Neighbour search (mag_grid): all pairs (i, j), i < j, of tips of
 *    different owners with |p_j - p_i|^2 < r_cut_m^2, evaluated exactly as
 *    (dx*dx + dy*dy) + dz*dz with d = p_j - p_i.  A uniform grid of cell
 *    r_cut_m (1 + 1e-3) (the margin absorbs the rounding of p / cell, so
 *    no pair closer than r_cut_m falls two cells apart) hashed into
 *    2^k >= 2 n buckets; each tip scans its 27 neighbour cells.  Cost
 *    O(n + pairs) for a swarm spread out in space (the partners of one tip
 *    are insertion-sorted: O(k^2) for k tips within one cutoff sphere).  Pairs are output sorted
 *    by (i, j), and forces summed in that order: results do not depend on
 *    the hash, the workspace size or max_tips.  Tips of the same owner never
 *    pair: the cubesat's structure carries their mutual forces (for two
 *    folded tips of one face, 0.12 m apart side by side, ~1 mN).
 *    Default r_cut_m = 1.25 m: there the coaxial pull of two default tips at
 *    full boost (1.80 A m^2 each) is 0.80 uN (it falls below 1 uN at
 *    1.18 m; two permanent magnets: 0.16 uN).  Beyond the cutoff a tip's
 *    field is at most mu0 2 m / (4 pi r^3) = 82 nT (185 nT boosted), the
 *    truncation error of mag_field_at.  For scale: a folded tip 0.35 m from
 *    the bus centre puts ~3.7 uT there (on its axis), a tenth of the
 *    Earth's field in LEO — the magnetometer drawback the paper names.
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
 * m [A m^2], diameter d [m], length l [m], face to face (header, item 1).
 * 40.96 N for (0.8, 0.01, 0.01); NaN for non-positive or non-finite input. */
double mag_contact_pull_N(double m_Am2, double d_m, double l_m);

/* ------------------------------------------------------------ the model */

typedef struct mag_params {
  double r_cut_m;     /* [m] 1.25: pair and field cutoff (header, item 3); >= 1e-3.
                         Raise it for stronger magnets or a finer magnetometer model. */
  double r_cap_m;     /* [m] 0.025: below it the dipole values at r_cap (2.5 magnet
                         diameters); 0 < r_cap < r_cut */
  double f_contact_N; /* [N] 41: cap on |F| of one pair (contact pull, header item 1) */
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

/* Capped pair model (header, item 1) between tips a (= 1) and b (= 2),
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

/* Build the grid from tips[0..n) and find the pairs (header, item 3);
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
/* The documented gender (header, item 2): ports 0, 1 -> +1, 2, 3 -> -1.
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
/* Advance from s->t_ns to t_ns (header, item 2).  Errors (state unchanged,
 * *out zeroed): MAG_EINVAL, MAG_ETIME (t_ns <= s->t_ns), the errors of
 * mag_coil_validate.  No allocation. */
int mag_coil_step(mag_coil_state *s, const mag_coil_params *p, const mag_coil_cmd *cmd,
                  int64_t t_ns, mag_coil_out *out);
void mag_coil_fini(mag_coil_state *s);

#ifdef __cplusplus
}
#endif
#endif
