/* transit.h — planner-flown transits of one cubesat's bus: from its current
 * state to a goal at rest in a given time on a plan of the multi-stage
 * planner (planner.h, PL_WARM_3STAGE), keeping out of the other cubesats,
 * replanned when the map of the swarm changes (docs/guidance.md,
 * "Transits").  Pure C over planner.h; no DDS: the agent's main turns the
 * partners' AgentStatus into tr_partner, guid decides when a transit starts.
 *
 * Plans.  tr_start and every replan call pl_plan with params.pl and n_steps
 * = ceil(T / dt_s) clamped to [n_steps_min, n_steps_max] (params.pl.n_steps
 * is not used).  When the planner fails, the call returns TR_EFALLBACK
 * (tr_info.pl_err, plan_success) and flies, in this order of preference:
 *   TR_FB_UNCONVERGED  the planner's stage-3 plan when pl_plan returned 0
 *                      and the plan is clean on the map (pl_check), within
 *                      the thrust box and goal_tol: only stage 3's
 *                      convergence failed (keep-out tolerance or budget);
 *   TR_FB_FREE         the minimum-effort thrust-limited CW transfer that
 *                      ignores the obstacles (pl_plan on an empty map,
 *                      PL_COLD_STAGE3): on PL_ESTART, PL_EGOAL, PL_ENOPATH,
 *                      PL_EGRID, an unusable stage-3 plan...; it may cross
 *                      obstacles (tr_info.check_err, keepout_violation_m).
 * When even the empty-map plan fails (an internal error) the call returns
 * TR_EPLANNER and there is no new plan.
 *
 * Memory: tr_init allocates the two maps and two pl_result buffers (~30 kB
 * each: the one flown and the next), tr_fini frees them; tr_ref allocates
 * nothing, tr_start and tr_update only inside the planner's calls.  Same
 * inputs => same plans and bit-identical references; the wall times in
 * tr_info are reported only.  Time: integer nanoseconds of sim time.
 * Frames: LVLH, p [m], v [m/s].
 */
#ifndef SD_TRANSIT_H
#define SD_TRANSIT_H

#include <stdint.h>

#include "planner.h"
#include "traj.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 ok, 1 (tr_update: replanned), negative error (one table
 * gives enum and strings). */
#define TR_ERRNO_MAP(X)                                                                        \
  X(TR_OK, 0, "ok")                                                                            \
  X(TR_EINVAL, -1, "invalid argument (null pointer, count, T_s <= 0, goal not at rest, ...)")  \
  X(TR_ENONFINITE, -2, "NaN or infinite input")                                                \
  X(TR_EPARAMS, -3, "params out of range (tr_params_check), or not the ones of tr_init")       \
  X(TR_ENOMEM, -4, "allocation failed")                                                        \
  X(TR_ENOPLAN, -5, "no plan: tr_start not called, or it failed without a fallback")           \
  X(TR_EFALLBACK, -6, "the planner failed (tr_info.pl_err); flying the fallback plan")         \
  X(TR_EPLANNER, -7, "the planner and the fallback both failed (tr_info.pl_err, fb_err)")      \
  X(TR_EBUDGET, -8, "the plan collides on the new map but max_replans are used up")            \
  X(TR_ETOOMANY, -9, "more obstacles than the output array / PL_MAX_OBSTACLES holds")

typedef enum tr_err {
#define TR_ENUM_(name, val, str) name = (val),
  TR_ERRNO_MAP(TR_ENUM_)
#undef TR_ENUM_
} tr_err;

/* Text of a return code; "unknown transit error" for anything else. */
const char *tr_strerror(int err);

#define TR_MAX_PORTS 4

typedef enum tr_fallback {
  TR_FB_NONE = 0,        /* the planner's successful plan */
  TR_FB_UNCONVERGED = 1, /* the planner's unconverged but clean stage-3 plan (file comment) */
  TR_FB_FREE = 2         /* the minimum-effort transfer ignoring obstacles (file comment) */
} tr_fallback;

typedef struct tr_params {
  pl_params pl;          /* planner params: pl_default_params with n_radps and u_max_mps2
                            set by tr_default_params; n_steps unused (below).  cell_m and
                            margin_m must stay those given to tr_init */
  double dt_s;           /* [s] wished knot spacing: N = ceil(T / dt_s).  Default 4 (the
                            planner's 400 s / 100 steps) */
  int n_steps_min;       /* fewest steps N of a plan, >= 1.  Default 10 */
  int n_steps_max;       /* most steps N, n_steps_min..PL_MAX_N; bounds a plan's work for
                            long T.  Default 100 */
  double replan_move_m;  /* [m] > 0: an obstacle that moved this far from where the map has it
                            rebuilds the map.  Default 1.0 */
  double boom_radius_m;  /* [m] >= 0: a deployed boom's capsule radius.  Default 0.05 (the
                            boom's half-width, with the links' spread) */
  double deploy_tip_m;   /* [m] > 0: a tip this far from its folded position marks the port
                            deployed.  Default 0.3 */
  double tip_folded_B[TR_MAX_PORTS][3]; /* [m] body axes: the folded tip of port 0..3 from
                            the bus origin.  Default: Table I geometry, the box centre
                            (+-(bus/2 + box/2), +-box_y/2, 0) plus x_folded/2 = 0.095 m
                            along the face normal (ehs_geom.h): (+-0.3182, +-0.0613, 0) */
  int max_replans;       /* replans per transit, >= 0.  Default 20 */
  double min_T_s;        /* [s] > 0: a replan never plans a shorter time.  Default 30 */
} tr_params;

/* Defaults above, with pl.n_radps = n_radps [rad/s] (>= 0; 0 free space) and
 * pl.u_max_mps2 = u_max_mps2 [m/s^2] (the bus's thrust over its mass). */
void tr_default_params(tr_params *p, double n_radps, double u_max_mps2);
/* 0 when every field is finite and in range (pl_params_check included),
 * TR_EPARAMS otherwise, TR_EINVAL for NULL. */
int tr_params_check(const tr_params *p);

/* A partner as the agent knows it from its AgentStatus. */
typedef struct tr_partner {
  int valid;                  /* 0: no valid estimate: ignored (nothing else is read) */
  double r_LVLH[3];           /* [m] its bus origin */
  double q_LVLH_B[4];         /* its attitude, LVLH<-B (Hamilton, scalar first; normalised here) */
  int n_ports;                /* EHS ports it has, 0..4 (ports 0..n_ports-1) */
  double tip_LVLH[TR_MAX_PORTS][3]; /* [m] its end-effector points (tip_est_LVLH) */
} tr_partner;

/* The obstacles of partners[0..n_partners-1] into obs[0..cap-1]: every
 * partner with a valid estimate is a sphere of PL_BUS_FOLDED_RADIUS_M about
 * its bus origin (the bus with its folded EHS boxes); each of its ports whose
 * end effector is deployed gets a capsule of boom_radius_m from the bus
 * origin to the tip.  A port is deployed when its tip lies farther than
 * deploy_tip_m from where the folded tip would be (r + R(q) tip_folded_B),
 * or outside the bus sphere.  Partners without a valid estimate are left out
 * (the caller decides what "valid" means).  A snapshot: a partner's motion
 * is not predicted; tr_update replans when it has moved.
 * In partner order, each partner's sphere first then its deployed ports in
 * port order; *n_obs their count.  Returns 0, TR_ETOOMANY when more than
 * min(cap, PL_MAX_OBSTACLES) would be needed (*n_obs = the count needed,
 * nothing written beyond cap), TR_ENONFINITE for a valid partner with a
 * non-finite field, TR_EINVAL for NULL, a count out of range or a zero
 * quaternion. */
int tr_obstacles_from(const tr_params *p, const tr_partner *partners, int n_partners,
                      pl_obstacle *obs, int cap, int *n_obs);

/* What happened (the latest call that planned or checked). */
typedef struct tr_info {
  int have_plan;             /* a plan (or fallback) is being flown */
  int fallback;              /* tr_fallback of the plan flown */
  int pl_err;                /* pl_plan's return of the last planning call (0 ok) */
  int plan_success;          /* that call's result.success */
  int fb_err;                /* the fallback's pl_plan return (0 ok or not tried) */
  int check_err;             /* pl_check of the plan flown (the remaining part after a map
                                change) on the map: 0 clean, PL_ECOLLISION, ... */
  double keepout_violation_m;/* [m] max over the plan flown (its remaining part after a map
                                change), at pl.check_samples instants per step, over the
                                map's obstacles, of radius + margin_m - |p - core|: > 0 the
                                bus centre enters an inflated obstacle; -inf without
                                obstacles.  Computed here from the geometry */
  double goal_err_m, goal_err_mps; /* terminal errors of the plan flown */
  double last_plan_time_s;   /* [s] wall time of the last pl_plan (reported only) */
  int n_steps;               /* N of the plan flown */
  double T_s;                /* [s] its duration */
  int n_replans;             /* replans of this transit (tr_update) */
  int n_refused;             /* replans needed but refused (max_replans used up) */
  int n_rebuilds;            /* map rebuilds of this transit (tr_update) */
  int n_checks;              /* remaining-plan checks (tr_update) */
  int goal_blocked;          /* after the end: the goal lies in an occupied voxel of the map */
  uint64_t map_version;      /* the map's version */
  uint64_t plan_map_version; /* the version the plan flown was made on (or last checked on) */
} tr_info;

/* Caller-allocated; tr_init fills it, tr_fini releases it.  Read through
 * tr_get_info / tr_plan; the fields are private. */
typedef struct tr_state {
  pl_map *map;                /* the swarm as planned around (owned) */
  pl_map *free_map;           /* empty map of the TR_FB_FREE fallback (owned) */
  pl_result *res[2];          /* owned: res[cur] is flown, the other is scratch */
  int cur;
  double cell_m, margin_m;    /* the maps' (tr_params.pl must match) */
  double goal[6];             /* [m, m/s] LVLH, v = 0 */
  double q_hold[4];           /* reference attitude, LVLH<-B */
  int64_t t0_ns, t_end_ns;    /* [ns] the plan flown starts and ends */
  pl_obstacle map_obs[PL_MAX_OBSTACLES]; /* the obstacles the map was built from */
  int n_map_obs;
  uint64_t checked_version;   /* map version the plan flown is known good/planned on */
  tr_info info;
} tr_state;

/* Allocates the maps (params->pl.cell_m, margin_m) and the result buffers.
 * 0, TR_EINVAL (NULL), TR_EPARAMS, TR_ENOMEM.  On error nothing is held
 * (tr_fini is still safe). */
int tr_init(tr_state *s, const tr_params *params);
/* Drops the plan and the map's obstacles, clears tr_info; keeps the memory. */
void tr_reset(tr_state *s);
/* Frees what tr_init allocated; NULL and a failed tr_init are fine. */
void tr_fini(tr_state *s);

/* Start a transit at t_ns from x0 (p [m], v [m/s] LVLH) to goal (p, v = 0:
 * a transit ends at rest; v != 0 is TR_EINVAL) in T_s seconds (> 0, T_s /
 * n_steps >= 1e-3, <= 1e6), around obs[0..n-1] (n 0..PL_MAX_OBSTACLES; obs
 * may be NULL for n = 0; tr_obstacles_from); q_hold (may be NULL: identity)
 * the attitude of the reference.  Resets the replan counters.  Returns 0
 * (the planner's plan, success), TR_EFALLBACK (a fallback is flown:
 * tr_info), TR_EPLANNER (no plan), or an input error (nothing changed). */
int tr_start(tr_state *s, const tr_params *params, int64_t t_ns, const double x0[6],
             const double goal[6], double T_s, const double q_hold[4], const pl_obstacle *obs,
             int n);

/* The reference at t_ns.  For t in [t0, t0 + T): knot k = floor((t - t0) /
 * dt) of the plan flown, propagated to t with its thrust acceleration u_k
 * held (orbit_cw_propagate_forced, the propagation of pl_check); a = u_k,
 * the THRUST acceleration, which the bus controller (ctrl.h) applies as its
 * feed-forward.  Before t0: knot 0 with a = u_0.  From t0 + T on (done = 1):
 * the goal at rest with the thrust that holds it, u = (-3 n^2 x, 0, n^2 z)
 * (the CW equations with v = 0, a = 0).  Attitude: q_hold with w_B = dw_B =
 * 0, as traj_eval does.  0, TR_EINVAL (NULL), TR_ENOPLAN.  No allocation. */
int tr_ref(const tr_state *s, int64_t t_ns, traj_ref *out);

/* Follow the swarm at t_ns: obs[0..n-1] as now known, x_now the measured
 * state (p, v LVLH; the start of a replan).  The map is rebuilt when the
 * obstacle set changed (count or kind) or an obstacle moved more than
 * replan_move_m from where the map has it (smaller moves are within the
 * plan's keep-out extra, sqrt(3) cell + clearance_m).  After a rebuild the
 * remaining plan is checked on the new map (pl_check, pl.check_samples per
 * step); if it collides, a new plan starts at t_ns from x_now to the same
 * goal in max(t0 + T - t, min_T_s), at most max_replans per transit.  A
 * plan found clean is not checked again until the map changes; one found
 * colliding whose replan was refused or failed is checked again at every
 * call (each failed attempt counts against max_replans).  After the end
 * nothing is replanned (tr_info.goal_blocked flags a blocked goal).
 * Returns 0 nothing replanned
 * (the map may have been rebuilt: tr_info), 1 replanned (a planner's
 * successful plan starting at t_ns from x_now), TR_EFALLBACK (replanned, but
 * flying a fallback), TR_EBUDGET (a collision found and no replans left: the
 * old plan stays), TR_EPLANNER (the old plan stays), TR_ENOPLAN, or an input
 * error (nothing changed). */
int tr_update(tr_state *s, const tr_params *params, int64_t t_ns, const double x_now[6],
              const pl_obstacle *obs, int n);

/* Copies the info; TR_EINVAL for NULL. */
int tr_get_info(const tr_state *s, tr_info *info);
/* The plan flown (knots from t0, see tr_plan_t0_ns), or NULL without one. */
const pl_result *tr_plan(const tr_state *s);
/* [ns] start of the plan flown (0 without one). */
int64_t tr_plan_t0_ns(const tr_state *s);

#ifdef __cplusplus
}
#endif
#endif
