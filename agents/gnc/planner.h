/* planner.h — multi-stage warm-started motion planner of one cubesat's bus
 * (paper section "GNC", Paz-Delgado et al. 2023, "multi-stage warm started
 * optimal motion planning").  C interface of a C++17 adapter (planner*.cpp:
 * Eigen + OctoMap); no DDS.  Stages, costs and numerics: docs/guidance.md,
 * "Planner".
 *
 * Problem: the bus's translational motion in LVLH under the CW equations with
 * the thrust acceleration u (x'' = 3n^2 x + 2n y' + u_x, y'' = -2n x' + u_y,
 * z'' = -n^2 z + u_z), from a start to a goal state (p [m], v [m/s]) in a
 * fixed time T with N steps of dt = T / N, u held over each step (zero-order
 * hold, as the world applies a command), |u_i| <= u_max per LVLH axis, out
 * of the obstacles (other buses: spheres; deployed booms: capsules).  The
 * bus only: the EHS joints are planned and limited apart (ehs_ctrl.h).
 *
 * Stages (pl_plan, PL_WARM_3STAGE): 1. Fast Marching on the map's voxels
 * gives a path and initial controls; 2. SLQ (iLQR) on the exact discrete CW
 * model tracks it, unconstrained; 3. the same regulator on the effort and
 * terminal cost with the thrust box (control-limited DDP) and the keep-out
 * (augmented Lagrangian), warm-started from stage 2.  PL_COLD_STAGE3 runs
 * stage 3 alone from zero controls.  Budgets are iteration counts; wall
 * times are reported, never used to stop.  pl_check then checks the plan on
 * the map, independently of the optimiser.  success = stage 3 converged
 * (inner solve converged, keep-out violation <= ko_tol_m), thrust within the
 * box, terminal errors within goal_tol_m / goal_tol_mps, pl_check clean.
 *
 * Memory: pl_map owns its OcTree; pl_plan allocates its working memory per
 * call (a planning call, not a control step); pl_result is caller-allocated
 * (~30 kB).  Same map, params and inputs => bit-identical pl_result except
 * the *_time_s fields.  No C++ exception crosses this interface.
 */
#ifndef SD_PLANNER_H
#define SD_PLANNER_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define PL_ERRNO_MAP(X)                                                                         \
  X(PL_OK, 0, "ok")                                                                             \
  X(PL_EINVAL, -1, "invalid argument (null pointer, count, mode or value out of range)")        \
  X(PL_ENONFINITE, -2, "NaN or infinite input")                                                 \
  X(PL_EPARAMS, -3, "params out of range (pl_params_check)")                                    \
  X(PL_EMAPPARAMS, -4, "params.cell_m / margin_m differ from the map's")                        \
  X(PL_ENOMEM, -5, "allocation failed")                                                         \
  X(PL_ERANGE, -6, "position outside the map's key range (+-32768 cells)")                      \
  X(PL_ESTART, -7, "start inside an obstacle's keep-out radius")                                \
  X(PL_EGOAL, -8, "goal inside an obstacle's keep-out radius")                                  \
  X(PL_EGRID, -9, "FMM grid larger than params.fmm_max_cells")                                  \
  X(PL_ENOPATH, -10, "stage 1: the goal is not reachable from the start on the grid")           \
  X(PL_ENUMERIC, -11, "regulator: non-finite value")                                            \
  X(PL_ECOLLISION, -12, "check: the trajectory enters an occupied voxel")                       \
  X(PL_EDYNAMICS, -13, "check: consecutive knots do not obey the CW model")                     \
  X(PL_EINTERNAL, -14, "internal error (C++ exception)")

typedef enum pl_err {
#define PL_ENUM_(name, val, str) name = (val),
  PL_ERRNO_MAP(PL_ENUM_)
#undef PL_ENUM_
} pl_err;

/* Text of a return code; "unknown planner error" for anything else. */
const char *pl_strerror(int err);

#define PL_MAX_N 400        /* most steps N of a plan */
#define PL_MAX_OBSTACLES 64 /* most obstacles in a map */
#define PL_MAX_PATH 4096    /* most points of a stage-1 path (pl_fmm) */

/* Bus half-diagonal of 246.3 x 246.3 x 454 mm (paper Table I) [m].  With the
 * four folded EHS boxes (200 mm out of the +-x faces) the envelope is
 * PL_BUS_FOLDED_RADIUS_M; the default margin's 0.5 m covers the difference. */
#define PL_BUS_RADIUS_M 0.2861
#define PL_BUS_FOLDED_RADIUS_M 0.4130
/* Default thrust acceleration limit [m/s^2]: 0.1 N per axis (Table I) over
 * 37.34 kg, the bus with four EHS (27.7 + 4 x 2.41 kg; the heavier mass
 * gives the smaller, safe acceleration). */
#define PL_U_MAX_DEFAULT_MPS2 (0.1 / 37.34)

typedef enum pl_obstacle_kind {
  PL_SPHERE = 0, /* a point core a: another bus (radius PL_BUS_RADIUS_M) */
  PL_CAPSULE = 1 /* a segment core a-b: a deployed boom */
} pl_obstacle_kind;

typedef struct pl_obstacle {
  int kind;        /* pl_obstacle_kind */
  double a[3];     /* [m] LVLH: sphere centre, or capsule segment start */
  double b[3];     /* [m] LVLH: capsule segment end (ignored for a sphere) */
  double radius_m; /* [m] >= 0 the body's own radius about its core; the map adds margin_m */
} pl_obstacle;

typedef enum pl_mode {
  PL_WARM_3STAGE = 0, /* FMM -> SLQ unconstrained -> SLQ constrained, each warm-starting the next */
  PL_COLD_STAGE3 = 1  /* stage 3 alone, from zero controls */
} pl_mode;

typedef struct pl_params {
  /* map and stage 1 */
  double cell_m;         /* [m] voxel and FMM cell edge.  Default 0.5: a 40 m plan's grid
                            is ~3e5 cells; halve it for tight gaps (8x the cells) */
  double margin_m;       /* [m] inflation added to every obstacle radius.  Default
                            PL_BUS_RADIUS_M + 0.5 = 0.7861 (own bus + 0.5 m) */
  double fmm_pad_m;      /* [m] the FMM domain: cells within this (+ 2 cells) of the segment
                            start-goal, the widest detour stage 1 can make.  Default 6 */
  int fmm_dilate_cells;  /* occupied cells dilated by this many cells (26-neighbourhood) for
                            stage 1 only, so its path keeps about the keep-out radius.
                            Default 1; 0..4 */
  long fmm_max_cells;    /* most cells of the FMM grid (the domain's bounding box; ~30 bytes
                            each).  Default 2000000 */
  /* dynamics */
  double n_radps;        /* [rad/s] mean motion of the reference orbit, >= 0.
                            Default 1.107e-3 (500 km, orbit.h); 0 = free space */
  double u_max_mps2;     /* [m/s^2] per-axis thrust acceleration limit.
                            Default PL_U_MAX_DEFAULT_MPS2 = 2.678e-3 */
  int n_steps;           /* N, 1..PL_MAX_N; dt = T / N.  Default 100 (T = 400 s: dt = 4 s) */
  /* cost J2 (stage 2) and J (stage 3): docs/guidance.md, "Planner" */
  double w_u;            /* [-] control effort weight.  Default 1 */
  double w_track;        /* [1/s^4] stage-2 tracking of the stage-1 path.  Default 1e-4 */
  double w_pf;           /* [1/s^3] terminal position weight.  Default 10 (a terminal
                            error ~1e-5 m for efforts ~1e-3 m^2/s^3) */
  double w_vf;           /* [1/s] terminal velocity weight.  Default 1e4 */
  /* budgets (iterations: one backward + one forward pass with line search) */
  int s2_max_iter;       /* stage 2.  Default 10 (it needs 1) */
  int s3_max_iter;       /* stage 3, all inner iterations together.  Default 300 */
  int s3_max_outer;      /* stage 3 multiplier updates.  Default 12 */
  /* stage 3 augmented Lagrangian */
  double rho0;           /* [-] initial penalty, in units of J_s = 1/2 u_max^2 T per m^2.
                            Default 1 */
  double rho_growth;     /* > 1.  Default 10 */
  double rho_max;        /* [-] same units as rho0.  Default 1e9 */
  double clearance_m;    /* [m] added to the keep-out radius: absorbs the motion between the
                            sampled instants.  Default 0.1 */
  int ko_subsamples;     /* keep-out instants inside each step besides the knots, 0..8.
                            Default 1 (the midpoint) */
  double ko_tol_m;       /* [m] largest keep-out violation of a converged plan.  Default 1e-3 */
  double tol_rel;        /* inner convergence: expected cost decrease below tol_rel |J|.
                            Default 1e-7: the keep-out
                            valleys are flat, a tighter tolerance buys ~1e-8 of J for
                            hundreds of iterations */
  double goal_tol_m;     /* [m] terminal position error of a successful plan.  Default 0.01 */
  double goal_tol_mps;   /* [m/s] terminal velocity error of a successful plan.  Default 1e-3 */
  int check_samples;     /* pl_check instants per step (>= 1).  Default 10 */
} pl_params;

void pl_default_params(pl_params *p);
/* 0 when every field is finite and in range, else PL_EPARAMS (PL_EINVAL for NULL). */
int pl_params_check(const pl_params *p);

/* ---- map ----------------------------------------------------------------
 * The obstacles inflated by margin_m, rasterised into an OcTree of cell_m
 * voxels: a voxel is occupied when its centre lies within radius + margin +
 * cell sqrt(3)/2 of the obstacle's core (point or segment).  So every point
 * within radius + margin of a core lies in an occupied voxel, and a point in
 * an occupied voxel is within radius + margin + sqrt(3) cell of one.  Space
 * outside every obstacle is free (the map is the known swarm, not a sensor's).
 * Replanning: the version grows when the set changes, a result records the
 * version it was planned on (pl_plan_stale; pl_check on the new map tells
 * whether the old plan now collides). */
typedef struct pl_map pl_map;

/* An empty map with p->cell_m and p->margin_m (version 0). */
int pl_map_create(pl_map **out, const pl_params *p);
void pl_map_destroy(pl_map *m); /* NULL is fine */
/* Replace the obstacles by obs[0..n-1] (n 0..PL_MAX_OBSTACLES; obs may be NULL
 * when n == 0) and rebuild the OcTree.  The version grows by one when the set
 * differs from the current one (same set: unchanged).  On error the map is
 * unchanged. */
int pl_map_set_obstacles(pl_map *m, const pl_obstacle *obs, int n);
/* Version (0 for a new map), or 0 for NULL. */
uint64_t pl_map_version(const pl_map *m);
/* Inflated occupancy of the voxel holding p [m] LVLH from the OcTree:
 * 1 occupied, 0 free, or a negative error (PL_ERANGE outside the key range). */
int pl_map_occupied(const pl_map *m, const double p[3]);

typedef struct pl_map_info {
  double cell_m, margin_m;
  int n_obstacles;
  long n_occupied;       /* occupied voxels (OcTree leaves at full depth) */
  uint64_t version;
} pl_map_info;
int pl_map_get_info(const pl_map *m, pl_map_info *info);

/* ---- plan ---------------------------------------------------------------- */
typedef struct pl_stage_stats {
  int ran;               /* 1 when the stage ran */
  int iterations;        /* accepted regulator iterations (stage 1: 0) */
  int passes;            /* backward passes run, the work the budget bounds (>= iterations) */
  int outer;             /* stage 3: multiplier updates */
  int converged;         /* stage 1: path found; 2: converged; 3: converged with the keep-out
                            violation <= ko_tol_m */
  double cost;           /* stage objective at the end (stage 1: path length [m]; 2: J2;
                            3: J) [m^2/s^3] */
  double time_s;         /* [s] wall time, reported only */
} pl_stage_stats;

typedef struct pl_result {
  int mode;              /* pl_mode */
  int n;                 /* N */
  double T_s, dt_s;      /* [s] */
  double n_radps;        /* [rad/s] of the plan (pl_check propagates with it) */
  double u_max_mps2;     /* [m/s^2] of the plan */
  double x[PL_MAX_N + 1][6]; /* knots 0..N: p [m], v [m/s] LVLH; x[0] = start */
  double u[PL_MAX_N][3]; /* [m/s^2] LVLH thrust acceleration over step k (ZOH) */
  pl_stage_stats stage[3];
  long fmm_cells;        /* stage-1 grid size */
  double path_len_m;     /* stage-1 path length */
  double cost;           /* J of the final trajectory [m^2/s^3] */
  double effort;         /* sum 1/2 |u_k|^2 dt [m^2/s^3] */
  double delta_v_mps;    /* sum |u_k| dt */
  double max_u_mps2;     /* max |u_k,i| */
  double thrust_violation; /* max (|u_k,i| - u_max) / u_max, <= 0 within the box */
  double keepout_violation_m; /* max over the constrained instants of r_keepout - ||p - core||
                                 (negative: the smallest clearance); -inf without obstacles */
  double goal_err_m, goal_err_mps; /* terminal errors */
  int converged;         /* stage 3 converged */
  int check_err;         /* pl_check's return on the map of the plan */
  double check_t_s;      /* [s] its first violation (-1 when clean) */
  int success;           /* the plan is usable (file comment) */
  uint64_t map_version;  /* version of the map planned on */
  double total_time_s;   /* [s] wall time of pl_plan, reported only */
} pl_result;

/* Plan from start to goal ([p m, v m/s] LVLH) in T_s seconds (dt = T_s / N
 * >= 1e-3 s, T_s <= 1e6 s).  p->cell_m and p->margin_m must be the map's.
 * Returns 0 when stage 3 ran (result->success tells whether the plan is
 * usable), PL_ESTART / PL_EGOAL when start or goal is within a keep-out
 * radius, PL_ENOPATH when stage 1 finds no path (warm mode; result has the
 * stats so far), or another negative error. */
int pl_plan(const pl_map *map, const pl_params *p, const double start[6], const double goal[6],
            double T_s, int mode, pl_result *result);

/* 1 when the map changed since the plan (replan), 0 when not, PL_EINVAL for NULL. */
int pl_plan_stale(const pl_map *map, const pl_result *result);

/* First violation found by pl_check. */
typedef struct pl_violation {
  int step;              /* step k of the violation (-1: none) */
  double t_s;            /* [s] its time */
  double p[3];           /* [m] LVLH the offending point */
  int kind;              /* 0 CW-exact propagation in an occupied voxel, 1 linear
                            interpolation of the knots in one, 2 dynamics mismatch */
  double dyn_err_m;      /* [m] largest |x_{k+1} - propagated x_k| position part */
} pl_violation;

/* Independent check of a plan against the map's OcTree (not the obstacle
 * list): on every step, samples_per_step instants (>= 1; p->check_samples
 * in pl_plan) of (a) the state propagated from knot k with u_k by the
 * closed-form CW solution (not the planner's matrix exponential), and (b)
 * the straight segment between the knots, each queried in the OcTree; and
 * the knot k+1 reproduced by (a) within 1e-6 m + 1e-9 of the step length.
 * Returns 0 clean, PL_ECOLLISION / PL_EDYNAMICS with the first violation in
 * *first (may be NULL), or another negative error. */
int pl_check(const pl_map *map, const pl_result *result, int samples_per_step,
             pl_violation *first);

/* ---- stage 1 alone (tests, diagnostics) ---------------------------------- */
typedef struct pl_fmm_out {
  int nx, ny, nz;        /* grid cells per axis; cell (i,j,k) at index (k ny + j) nx + i */
  double origin[3];      /* [m] LVLH centre of cell (0,0,0); cell edge p->cell_m */
  long n_blocked;        /* cells of speed 0 (occupied, dilated) */
  double start_arrival_m;/* [m] interpolated arrival distance at the start */
  int n_path;            /* points of the path (only the first path_cap are written) */
  double path_len_m;     /* [m] length of the smoothed path */
} pl_fmm_out;

/* Stage 1 from start to goal [m] LVLH.  arrival (may be NULL): the arrival
 * distance [m] of every cell of the domain's bounding box (INFINITY where
 * blocked, outside the domain or unreached), arrival_cap entries (nx ny nz
 * needed: on PL_EGRID *out has the grid size, so the caller can allocate and
 * call again); with it the march runs over the whole grid, without it it
 * stops once the start is reached.  path (may be NULL): up to path_cap points
 * of the smoothed path, start first, goal last.  Returns 0, PL_ENOPATH,
 * PL_EGRID (too many cells, or arrival_cap too small) or another error. */
int pl_fmm(const pl_map *map, const pl_params *p, const double start[3], const double goal[3],
           double *arrival, long arrival_cap, double (*path)[3], int path_cap, pl_fmm_out *out);

#ifdef __cplusplus
}
#endif
#endif
