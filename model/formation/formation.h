/* formation.h — the formation planner: slots, optimal agent -> slot
 * assignment, EHS port pairing, docking order, completion, and the seeded
 * dispersal of the start positions.  Pure C11, no DDS, no allocation (every
 * buffer is the caller's).  The keys are docs/scenario.md's `formation:` and
 * `dispersal:`; the geometry, the rules and the algorithms in full are in
 * docs/scenario.md, Formation.
 *
 * Frames.  L = LVLH.  The formation plane has the orthonormal basis
 * (e_u, e_v, e_n = e_u x e_v) in L axes: xy (+x, +y, +z), yz (+y, +z, +x),
 * xz (+x, +z, -y).  Every slot's bus has z_B = e_n, so the four EHS mounts
 * and every boom lie in the plane: J3 = 0 everywhere and J2 alone points
 * each boom (a positive J2 swings it outboard, toward its port's side).
 *
 * Kinds.  FM_HEXAGON_RING: 6 slots on a circle of radius spacing_m.
 * FM_HONEYCOMB: the vertices of the 1, 7, 19 hexagons within R - 1 steps of
 * the central one (6 R^2 slots, 9 R^2 - 3 R edges).  Slot 0, nearest the
 * centre, is the docking root.  Every edge joins a +x-face port (0, 1,
 * north-outward) to a -x-face port (2, 3, south-outward); both booms meet
 * at the midpoint of the two bus centres.
 *
 * fm_build and fm_validate refuse a plan that breaks a rule (reach, fold,
 * footprint, J2 limit, two links per face, ports, count) with one line
 * naming the key; fm_assign minimises the total two-impulse CW delta-v
 * exactly (Hungarian, ties broken deterministically); fm_order docks
 * breadth-first from slot 0, the cycle-closing edges last; fm_complete:
 * every planned latch made and every edge within tol_m of spacing_m.
 */
#ifndef SD_FORMATION_H
#define SD_FORMATION_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define FM_ERRNO_MAP(X)                                                                         \
  X(FM_OK, 0, "ok")                                                                             \
  X(FM_EINVAL, -1, "invalid argument (null pointer, bad count or index, vehicle geometry)")     \
  X(FM_EKIND, -2, "formation.kind not hexagon-ring or honeycomb")                               \
  X(FM_ERINGS, -3, "formation.rings out of range")                                              \
  X(FM_ESPACING, -4, "formation.spacing_m not finite and > 0")                                  \
  X(FM_EREACH, -5, "formation.spacing_m outside what the booms can bridge")                     \
  X(FM_EPLANE, -6, "formation.plane not xy, yz or xz")                                          \
  X(FM_ECENTRE, -7, "formation.centre not three finite numbers")                                \
  X(FM_EMARGIN, -8, "formation.margin_m or edge_tol_m not finite and in range")                 \
  X(FM_EJ2, -9, "a boom needs J2 beyond its limit")                                             \
  X(FM_EFACE, -10, "more than 2 links on one face")                                             \
  X(FM_ECOUNT, -11, "the number of agents differs from the number of slots")                    \
  X(FM_EPORTS, -12, "more links than EHS: no assignment gives every slot the ports it needs")   \
  X(FM_ENONFINITE, -13, "an input is NaN or infinite")                                          \
  X(FM_ETRANSFER, -14, "CW transfer failed (T_s not > 0, n < 0, or singular at this T)")        \
  X(FM_ECAPACITY, -15, "more than FM_MAX_SLOTS agents or slots")                            \
  X(FM_EDISPERSAL, -16, "dispersal: min_m, max_m or the centre not finite with 0 <= min_m < max_m") \
  X(FM_ENOROOM, -17, "dispersal: the agents do not fit FM_DISPERSE_CLEAR_M apart in the shell")

typedef enum fm_err {
#define FM_ENUM_(name, val, str) name = (val),
  FM_ERRNO_MAP(FM_ENUM_)
#undef FM_ENUM_
} fm_err;

/* Text of a return code; "unknown formation error" for anything else. */
const char *fm_strerror(int err);

#define FM_MAX_SLOTS 64     /* workspace size: honeycomb R = 3 has 54 slots */
#define FM_MAX_EDGES 96     /* >= 3 FM_MAX_SLOTS / 2; R = 3 has 72 edges */
#define FM_MAX_RINGS 3      /* honeycomb rings accepted: 1..3 (R = 4 needs 96 slots) */
#define FM_PORTS 4          /* EHS ports per cubesat (VEH_MAX_EHS_PORTS) */
#define FM_SPACING_M 10.0   /* default spacing_m */
#define FM_MARGIN_M 0.02    /* default margin_m: reach kept in reserve */
#define FM_EDGE_TOL_M 0.05  /* default edge_tol_m: completion tolerance */

typedef enum fm_kind {
  FM_NONE = 0,          /* `formation: none` (default): no formation */
  FM_HEXAGON_RING = 1,  /* `hexagon-ring` */
  FM_HONEYCOMB = 2      /* `honeycomb` */
} fm_kind;

typedef enum fm_plane {
  FM_PLANE_XY = 0,      /* default */
  FM_PLANE_YZ = 1,
  FM_PLANE_XZ = 2
} fm_plane;

/* The `formation:` key.  Read-only, shared. */
typedef struct fm_params {
  fm_kind kind;         /* default FM_NONE */
  int rings;            /* honeycomb rings 1..FM_MAX_RINGS; hexagon-ring: must be 1; default 1 */
  double spacing_m;     /* [m] bus centre to bus centre on every edge; default 10 */
  fm_plane plane;       /* LVLH plane of the formation; default xy */
  double centre_L[3];   /* [m] LVLH, the formation's centre (ring centre / central
                           hexagon's centre); default 0 0 0 */
  double margin_m;      /* [m] >= 0, reach and fold margin of the rules; default 0.02.
                           Raise it to keep extension in reserve for capture. */
  double edge_tol_m;    /* [m] > 0, completion tolerance on every edge length; default 0.05 */
} fm_params;

/* The EHS and bus geometry the rules use (scenario-wide: the `vehicle` key
 * and ehs_geom.h).  fm_vehicle_default gives the Table I / ehs_geom values. */
typedef struct fm_vehicle {
  double bus_x_m;       /* [m] 0.2463 bus size along x_B (veh_params.bus_size_m[0]) */
  double bus_y_m;       /* [m] 0.2463 along y_B (bus_size_m[1]) */
  double box_x_m;       /* [m] 0.200 folded EHS box out of the face (ehs_box_m[0]) */
  double box_y_m;       /* [m] 0.12251 box along y_B (ehs_box_m[1]) */
  double reach_m;       /* [m] 5.026 maximum extension x (ehs_reach) */
  double x_folded_m;    /* [m] 0.19 folded extension x (ehs_x_folded) */
  double j2_limit_deg;  /* [deg] 170 (EHS_J2_LIMIT_DEG) */
} fm_vehicle;

/* One end of an edge: a slot's EHS port and its joints at the meeting. */
typedef struct fm_end {
  int slot;             /* slot index */
  int port;             /* 0..3 */
  double j2_rad;        /* [rad] J2 (sign convention above) */
  double j3_rad;        /* [rad] J3, always 0 (booms in the plane) */
  double extension_m;   /* [m] eq. 1's x: the contact point reaches the meeting point */
  double dir_B[3];      /* boom direction d (unit), bus axes */
  double tip_B[3];      /* [m] meeting point, bus axes from the bus centre */
} fm_end;

typedef struct fm_edge {
  fm_end a;             /* the +x-face end (port 0 or 1, north-outward) */
  fm_end b;             /* the -x-face end (port 2 or 3, south-outward) */
  double meet_L[3];     /* [m] LVLH meeting point = midpoint of the two slots */
} fm_edge;

typedef struct fm_slot {
  double r_L[3];        /* [m] bus centre, LVLH */
  double q_LB[4];       /* attitude, Hamilton scalar first, body -> LVLH */
  double rpy_rad[3];    /* [rad] the same as scenario pose angles: intrinsic z-y-x,
                           R_LB = Rz(yaw) Ry(pitch) Rx(roll) (att.h) */
  int lattice_class;    /* honeycomb: 0 = A, 1 = B; ring: 0 */
  int degree;           /* 2 or 3 */
  int ports_needed;     /* 1 + highest port used: the agent needs ehs_ports >= this */
  int edge_of_port[FM_PORTS]; /* edge index using port p, -1 if unused */
} fm_slot;

/* One docking of the order. */
typedef struct fm_step {
  int edge;             /* edge index */
  int anchor_slot;      /* a slot already in the structure */
  int joiner_slot;      /* the slot this latch brings in; -1 when it closes a cycle */
} fm_step;

typedef struct fm_plan {
  fm_params params;     /* as given */
  int n_slots;          /* 6, 24, 54 */
  int n_edges;          /* 6, 30, 72 */
  fm_slot slot[FM_MAX_SLOTS];
  fm_edge edge[FM_MAX_EDGES];
  fm_step order[FM_MAX_EDGES]; /* fm_order: n_edges steps */
  int n_tree;           /* order[0 .. n_tree-1] are tree edges, the rest close cycles */
  double max_spacing_m; /* [m] largest spacing the reach rule allows for this kind */
  double min_spacing_m; /* [m] smallest spacing the footprint and fold rules allow */
} fm_plan;

/* Defaults above (kind FM_NONE). */
void fm_params_default(fm_params *p);
/* Table I / ehs_geom_default values. */
void fm_vehicle_default(fm_vehicle *v);

/* Scenario words: "hexagon-ring", "honeycomb", "none"; "xy", "yz", "xz".
 * Parsers return 0 or FM_EKIND / FM_EPLANE (also for NULL). */
int fm_kind_parse(const char *s, fm_kind *out);
int fm_plane_parse(const char *s, fm_plane *out);
const char *fm_kind_name(fm_kind k);    /* "none" for anything unknown */
const char *fm_plane_name(fm_plane p);  /* "xy" for anything unknown */

/* Slots, edges, ports, joints and docking order of params on vehicle v,
 * checking the geometric rules above (not the agents).  err (may be NULL)
 * gets one line naming the key, e.g.
 *   "formation.spacing_m: 11 m cannot be bridged: the booms must extend
 *    5.371 m but each reaches 5.026 m from its mount (rule: |meeting point -
 *    EHS box centre| + x_folded/2 <= reach - margin = 5.006 m; a
 *    hexagon-ring bridges at most 10.269 m)".
 * 0 or FM_EINVAL, FM_EKIND (also FM_NONE), FM_ERINGS, FM_ESPACING, FM_EPLANE,
 * FM_ECENTRE, FM_EMARGIN, FM_EREACH, FM_EJ2, FM_EFACE.  plan is written
 * whole on success, unspecified on error. */
int fm_build(const fm_params *p, const fm_vehicle *v, fm_plan *plan, char err[], size_t err_len);

/* fm_build's checks plus the agents': "formation: the formation has 24
 * slots but the scenario has 6 agents" (FM_ECOUNT), "formation: more links
 * than EHS: ..." (FM_EPORTS).  ehs_ports[i] in 0..4 is agent i's (scenario
 * order).  The one-line message goes to err (may be NULL). */
int fm_validate(const fm_params *p, const fm_vehicle *v, int n_agents, const int ehs_ports[],
                char err[], size_t err_len);

/* Docking order of plan's edges (breadth-first from slot 0, cycle-closing
 * edges last; see above) into order[plan->n_edges]; *n_tree (may be NULL)
 * the count of tree edges.  fm_build already fills plan->order. 0 or
 * FM_EINVAL (bad plan, disconnected). */
int fm_order(const fm_plan *plan, fm_step order[], int *n_tree);

/* ---- assignment ------------------------------------------------------ */

/* Hungarian workspace (caller memory, any content; 1-based internally). */
typedef struct fm_hungarian_ws {
  double u[FM_MAX_SLOTS + 1], v[FM_MAX_SLOTS + 1], minv[FM_MAX_SLOTS + 1];
  int p[FM_MAX_SLOTS + 1], way[FM_MAX_SLOTS + 1];
  unsigned char used[FM_MAX_SLOTS + 1];
} fm_hungarian_ws;

/* Minimum-cost perfect matching of rows to columns: cost[i * n + j] (row i,
 * column j, finite or +inf = forbidden), 1 <= n <= FM_MAX_SLOTS.
 * col_of_row[i] gets row i's column, *total (may be NULL) the sum of
 * cost[i * n + col_of_row[i]] in row order.  0, FM_EINVAL, FM_ECAPACITY,
 * FM_ENONFINITE (NaN or -inf), FM_EPORTS (no matching avoids +inf). */
int fm_hungarian(int n, const double cost[], fm_hungarian_ws *ws, int col_of_row[],
                 double *total);

typedef struct fm_workspace {
  double cost[FM_MAX_SLOTS * FM_MAX_SLOTS]; /* [m/s] agent x slot delta-v */
  fm_hungarian_ws hungarian;
} fm_workspace;

/* Optimal assignment: agent i (start r_L[i] [m], v_L[i] [m/s], LVLH, bus
 * centre; ehs_ports[i]) -> slot_of_agent[i], minimising the total
 * two-impulse CW delta-v over T_s [s] > 0 at n_radps [rad/s] >= 0 (0: free
 * space).  n_agents must be plan->n_slots.  *total_dv_mps (may be NULL) the
 * optimum [m/s].  0, FM_EINVAL, FM_ECOUNT, FM_ECAPACITY, FM_ENONFINITE,
 * FM_ETRANSFER, FM_EPORTS. */
int fm_assign(const fm_plan *plan, int n_agents, const int ehs_ports[], const double r_L[][3],
              const double v_L[][3], double T_s, double n_radps, fm_workspace *ws,
              int slot_of_agent[], double *total_dv_mps);

/* ---- dispersal ------------------------------------------------------- */

#define FM_DISPERSE_CLEAR_M 3.0 /* [m] least distance between two drawn start positions */
#define FM_DISPERSE_TRIES 10000 /* draws per agent before FM_ENOROOM */

/* The scenario's `dispersal: {min_m, max_m}`: the agents start in a
 * spherical shell about the formation's centre.  Read-only, shared. */
typedef struct fm_dispersal {
  double min_m, max_m; /* [m] 0 <= min_m < max_m: inner and outer radius */
  double centre_L[3];  /* [m] LVLH, the formation's centre (fm_params.centre_L) */
} fm_dispersal;

/* Draw n start positions r_L[i] [m] (LVLH bus centres), a pure function of
 * (p, seed, n): for each agent in turn, draws uniform in the shell
 * (direction uniform on the sphere, r^3 uniform) until one is at least
 * FM_DISPERSE_CLEAR_M from every position drawn before it.  The only
 * randomness is splitmix64 seeded from seed.  0, FM_EINVAL (NULL, n < 0),
 * FM_EDISPERSAL, FM_ENOROOM (an agent found no place in FM_DISPERSE_TRIES
 * draws; r_L is then partly written). */
int fm_disperse(const fm_dispersal *p, uint64_t seed, int n, double r_L[][3]);

/* ---- completion ------------------------------------------------------ */

/* A latch made, between (agent_a, port_a) and (agent_b, port_b), agents by
 * index 0..n_agents-1 (scenario order), either way round. */
typedef struct fm_latch {
  int agent_a, port_a, agent_b, port_b;
} fm_latch;

typedef struct fm_status {
  int complete;            /* 1: every edge latched and within tol */
  int edges;               /* planned edges */
  int edges_latched;       /* planned edges with their latch made */
  int edges_in_tol;        /* edges whose length is within tol */
  double max_edge_error_m; /* [m] max over edges of | |r_a - r_b| - spacing_m | */
  int worst_edge;          /* its edge index */
} fm_status;

/* Formation complete?  slot_of_agent as from fm_assign (a permutation),
 * latches[n_latches] the latches held now (others, not planned, are
 * ignored), r_L[i] agent i's bus centre [m] LVLH, tol_m > 0 (plan
 * params.edge_tol_m, default 5 cm).  Returns 1 complete, 0 not, or a
 * negative error (FM_EINVAL, FM_ECOUNT, FM_ENONFINITE); *out (may be NULL)
 * the details. */
int fm_complete(const fm_plan *plan, int n_agents, const int slot_of_agent[],
                const fm_latch latches[], int n_latches, const double r_L[][3], double tol_m,
                fm_status *out);

/* For fm_order and the re-planner (replan.h) only: the next cycle-closing
 * edge of a docking order, among the edges not done, the one whose
 * later-discovered end (disc: each slot's breadth-first discovery index)
 * was discovered first, then the lowest index; -1 when every edge is done. */
int fm__closing_edge(const fm_plan *plan, const unsigned char done[], const int disc[]);

#ifdef __cplusplus
}
#endif
#endif
