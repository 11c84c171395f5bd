/* guid.h — formation guidance of one cubesat: the mode machine that runs its
 * part in a formation assembly (docs/guidance.md, "Formation roles", "The
 * mode machine", "Dock states" and "The turn rule" have every transition).
 *
 * guid decides, the agent executes: each tick gd_step takes the cubesat's
 * estimate and its partners' broadcasts of the previous tick and returns
 * ACTIONS (a transit, an approach goto, an EHS deployment, a capture, a
 * release, a retraction) and EVENTS (every mode and dock state transition,
 * in step order).  It never computes a reference: the agent turns actions
 * into planner calls or tasks (tasks.h) and reports back, per port, the
 * status of the task behind its newest action with that action's seq.  No
 * DDS and no malloc; gd_step is a pure function of the state and its inputs,
 * so the same inputs give bit-identical outputs.
 *
 * ROLE (gd_role, from the orchestrator's formation planner): the slot (pose,
 * transit time, approach standoff and direction, root, keep, undock time)
 * and one DOCK per formation edge at this cubesat, typed TREE_CHILD (the
 * partner is my parent in the docking tree), TREE_PARENT (I am its parent)
 * or CLOSING (the edge closes a cycle); both ends of an edge have a dock.
 *
 * Modes: IDLE -> TRANSIT -> APPROACH -> STATION, then the summary of the
 * docks (EXTEND, CAPTURE, HOLD, KEEP, UNDOCK; FAILED is final).  Docks:
 * WAIT -> EXTEND -> CAPTURE -> HOLD, a failed capture retried through
 * RELEASE/RETRACT back to WAIT, an undock through RELEASE/RETRACT to DONE.
 *
 * Frames and units (docs/physics.md, "Frames and conventions"): positions
 * LVLH [m] of the bus frame origin, velocities relative to the rotating LVLH
 * frame [m/s], pose angles intrinsic z-y-x roll pitch yaw [rad]; times
 * integer sim ns, durations s.
 */
#ifndef SD_GUID_H
#define SD_GUID_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GD_MAX_DOCKS 4     /* docks per role (one per EHS port) */
#define GD_MAX_PORTS 4     /* EHS ports 0..3 (swarm::MAX_EHS) */
#define GD_MAX_PARTNERS 64 /* partner broadcasts per gd_meas */
#define GD_MAX_ACTIONS 8   /* per step; at most 1 pose + 1 per dock happen */
#define GD_MAX_EVENTS 16   /* per step; at most 2 mode + 3 per dock happen (a dock's
                              gate and state events, a state event and its turn, or a
                              failover, its WAIT and its turn) */

/* Return codes: 0 ok, negative error (one table gives enum and strings). */
#define GD_ERRNO_MAP(X)                                                                            \
  X(GD_OK, 0, "ok")                                                                                \
  X(GD_EINVAL, -1, "invalid argument (null pointer)")                                              \
  X(GD_EPARAMS, -2, "params out of range (settle_s, tolerances, sigma factors and caps, "          \
                    "capture envelope and margin, approach_s, min_transit_s, max_retries, "        \
                    "resume_*, transit_max_sigma_mps, "                                            \
                    "transit_wait_max_s)")                                                         \
  X(GD_ETIME, -3, "role times: t0_ns < 0, or undock_ns neither -1 nor >= t0_ns")                   \
  X(GD_ESLOT, -4, "role slot pose not finite")                                                     \
  X(GD_EDIR, -5, "role approach_dir not finite or not a unit vector")                              \
  X(GD_ERANGE, -6, "role approach_m (finite, >= 0) or transit_s (finite, > 0) out of range")       \
  X(GD_EFLAG, -7, "role id <= 0, or root / keep not 0 or 1")                                       \
  X(GD_ENDOCKS, -8, "role n_docks not in 0..GD_MAX_DOCKS")                                         \
  X(GD_EPORT, -9, "dock port not in 0..GD_MAX_PORTS-1")                                            \
  X(GD_EDUPPORT, -10, "two docks on the same port")                                                \
  X(GD_EPARTNER, -11, "dock partner: id <= 0 or own id, partner_port not in 0..3, or the same "    \
                      "partner port twice")                                                        \
  X(GD_ETYPE, -12, "dock type not TREE_CHILD, TREE_PARENT or CLOSING")                             \
  X(GD_EDOCK, -13, "dock numbers: j2_rad, current_A, alt_j2_rad not finite, alt_x_m not finite "  \
                   "and >= 0, or x_m, deploy_s, capture_timeout_s not finite and > 0")            \
  X(GD_ETREE, -14, "docking tree: a root with a TREE_CHILD dock, or a non-root with docks but "    \
                   "not exactly one TREE_CHILD dock (it could never join)")                        \
  X(GD_EMEAS, -15, "meas: r or v not finite, a variance or relative sigma not finite and >= 0, "  \
                   "n_partners out of range, or a port_task code unknown")                         \
  X(GD_ESTALE, -16, "meas.t_ns not newer than the previous step's")                               \
  X(GD_ERESUME, -17, "gd_resume: not the first step, or found joints not finite")

typedef enum gd_err {
#define GD_ENUM_(name, val, str) name = (val),
  GD_ERRNO_MAP(GD_ENUM_)
#undef GD_ENUM_
} gd_err;

/* Text of a return code; "unknown guid error" for anything else. */
const char *gd_strerror(int err);

/* Agent modes of a formation role (the agent codec maps them to
 * AgentStatus.mode; goto and free drift belong to task-driven agents and are
 * never produced here). */
typedef enum gd_mode {
  GD_IDLE = 0,     /* before the role starts (t < t0), or no role */
  GD_CAPTURE = 3,  /* a dock capturing (or between two attempts) */
  GD_HOLD = 4,     /* docks latched, the structure not (known) complete */
  GD_UNDOCK = 5,   /* releasing / retracting for good */
  GD_TRANSIT = 6,  /* flying to the approach point */
  GD_APPROACH = 7, /* approach goto to the slot, then settling */
  GD_STATION = 8,  /* at the slot, no dock started (or all done) */
  GD_EXTEND = 9,   /* a dock deploying its EHS */
  GD_FAILED = 10,  /* a dock failed for good (final) */
  GD_KEEP = 11     /* the structure complete, flown as one body (role.keep) */
} gd_mode;

typedef enum gd_dock_state {
  GD_DOCK_WAIT = 0,    /* waiting for its turn */
  GD_DOCK_EXTEND = 1,  /* EHS deployment toward the meeting point */
  GD_DOCK_CAPTURE = 2, /* compliant, coil on, until latched to the partner */
  GD_DOCK_HOLD = 3,    /* latched to the partner */
  GD_DOCK_RELEASE = 4, /* cancel current until unlatched */
  GD_DOCK_RETRACT = 5, /* folding the boom */
  GD_DOCK_DONE = 6,    /* undocked and folded */
  GD_DOCK_FAILED = 7,  /* failed for good */
  GD_DOCK_LOST = 8     /* the edge cannot be made: its port failed at one end and that end
                          has no other port of the same face for it (final, folded; the
                          mode summary counts it as done, the structure is never complete
                          without it: the signal a re-planner acts on) */
} gd_dock_state;

/* Formation edge type at this end (the agent codec maps Task.edge_type). */
typedef enum gd_edge_type {
  GD_EDGE_TREE_CHILD = 0,  /* tree edge, the partner is my parent */
  GD_EDGE_TREE_PARENT = 1, /* tree edge, I am the partner's parent */
  GD_EDGE_CLOSING = 2      /* an edge closing a cycle of the formation graph */
} gd_edge_type;

/* Status of the task behind a port's newest action (from tasks.h). */
typedef enum gd_task_status {
  GD_TASK_NONE = 0,    /* no task started for it yet */
  GD_TASK_RUNNING = 1, /* started, not ended (tsk_status PENDING) */
  GD_TASK_DONE = 2,    /* tsk_status DONE */
  GD_TASK_FAILED = 3   /* tsk_status FAILED */
} gd_task_status;

/* A port's end-effector check (porthealth.h ph_check, the same values). */
typedef enum gd_port_check {
  GD_CHECK_NONE = 0,    /* none running */
  GD_CHECK_PENDING = 1, /* its capture found no attraction; the magnetometer check runs */
  GD_CHECK_OK = 2,      /* the port's magnet is there */
  GD_CHECK_FAILED = 3   /* the port's end effector is dead or weak */
} gd_port_check;

typedef enum gd_action_kind {
  GD_ACT_TRANSIT = 1,  /* fly to pose[] (at rest) in T_s: the transit planner */
  GD_ACT_APPROACH = 2, /* goto pose[] (at rest) in T_s */
  GD_ACT_EXTEND = 3,   /* ehs task on port: J2 to j2_rad, extension to x_m, in T_s (J3 kept) */
  GD_ACT_CAPTURE = 4,  /* capture task on port: partner/partner_port, coil current_A,
                          fails after timeout_s */
  GD_ACT_RELEASE = 5,  /* release task on port, fails after timeout_s (the dock's
                          capture_timeout_s) */
  GD_ACT_RETRACT = 6   /* ehs task on port: fold the boom (J2 = J3 = 0, the folded
                          extension, which the agent knows: ehs_x_folded) in T_s */
} gd_action_kind;

typedef enum gd_event_kind {
  GD_EV_MODE = 1, /* from/to are gd_mode */
  GD_EV_DOCK = 2, /* from/to are gd_dock_state */
  GD_EV_GATE = 3, /* from/to are gd_gate: a deployed dock's capture gate (guid.h, gd_params) */
  GD_EV_FAILOVER = 4 /* from: the dock's failed port; to: the port it is retried on, -1 none
                        (the edge cannot be made: the dock goes to LOST) */
} gd_event_kind;

/* The capture gate of a dock in EXTEND whose deployment is done: OPEN, it
 * goes on to CAPTURE; CLOSED (the relative estimate to its partner too
 * coarse for the capture envelope), it waits with the boom held.  Events:
 * OPEN -> CLOSED (the wait starts), CLOSED -> OPEN (it ends, CAPTURE next),
 * CLOSED -> TIMEOUT (capture_timeout_s of waiting: a failed capture). */
typedef enum gd_gate {
  GD_GATE_OPEN = 0,
  GD_GATE_CLOSED = 1,
  GD_GATE_TIMEOUT = 2
} gd_gate;

typedef struct gd_params {
  double settle_s;        /* [s] time in tolerance after the approach before STATION.
                             Default 20 (200 ticks at 10 Hz).  Raise it when a
                             bus still rings through the tolerance after the approach;
                             0..1e6 */
  double station_tol_m;   /* [m] |r - slot| for STATION with an exact estimate.  Default
                             0.05 (the approach goto's position tolerance); > 0 */
  double station_tol_mps; /* [m/s] |v| for STATION with an exact estimate.  Default 0.005
                             (< 0.1 m of drift over settle_s); > 0 */
  /* The estimate's uncertainty widens the STATION test (docs/guidance.md, "The
   * mode machine"); with zero variances (truth navigation) it is the fixed
   * test above.  sigma_r = sqrt(P_r x + y + z), sigma_v likewise. */
  double station_k_sigma; /* the settle window's mean |r - slot| <= station_tol_m +
                             k mean sigma_r, and the same for |v|.  Default 3: a cubesat
                             at its slot passes unless its estimate is off by more than 3
                             sigma (of the 3-d error's RMS); 0..100 */
  double station_k_sample;/* one sample with |r - slot| > station_tol_m + k sigma_r (or
                             the same for v) restarts the window.  Default 6: only an
                             outlier or a real departure, never the noise; >= station_k_sigma,
                             <= 100 */
  double station_max_sigma_m; /* [m] a sample whose sigma_r exceeds this is out of tolerance
                             (an estimate too coarse to tell).  Default 0.25 (about twice the
                             3-d sigma of a fresh relative-GNSS estimate, 0.5 m per fix
                             filtered); > 0 */
  /* The capture gate (docs/guidance.md, "Dock states"): a deployed dock captures
   * only when k sigma of the relative estimate to its partner (norm of the
   * per-axis sigmas) is within the capture envelope times the margin. */
  double capture_k_sigma; /* Default 3; > 0, <= 100 */
  double capture_env_m;   /* [m] capture envelope, position.  Default 0.015; > 0 */
  double capture_env_mps; /* [m/s] capture envelope, velocity.  Default 0.05; > 0 */
  double capture_env_rad; /* [rad] capture envelope, the end effectors' misalignment.
                             Default 20 deg; > 0 */
  double capture_margin;  /* fraction of the envelope the k sigma may take.  Default 0.5:
                             3 sigma_r <= 7.5 mm, 3 sigma_v <= 2.5 cm/s; (0, 1] */
  double approach_s;      /* [s] approach goto duration.  Default 120 (the paper's
                             deployments take 120 s too); > 0 */
  double min_transit_s;   /* [s] shortest transit when the role starts late.  Default 60;
                             > 0 */
  /* The transit's start waits for the estimate's velocity (docs/guidance.md,
   * "The mode machine"): a plan starts from the estimated state, and an
   * initial velocity wrong by the fresh filter's ~6 cm/s is flown, then
   * undone, as the filter converges.  With zero variances it starts at t0. */
  double transit_max_sigma_mps; /* [m/s] the transit starts once sigma_v (3-d) is within
                             this.  Default 0.01 (the GNSS tier reaches it in ~35 s); > 0 */
  double transit_wait_max_s; /* [s] ... or this long after t0 whatever sigma_v is.  Default
                             60; >= 0 */
  int max_retries;        /* capture retries (failed captures and breakaways) before FAILED.
                             Default 1: two
                             attempts per dock; 0..1000 */
  /* Resuming after a restart (gd_resume). */
  double resume_slot_m;   /* [m] a restarted cubesat with its booms folded and no latch
                             within approach_m + this of its slot approaches from where it
                             is (no transit).  Default 0.5 (ten times the station
                             tolerance: the last of a transit or the approach leg); >= 0 */
  double resume_fold_m;   /* [m] a boom whose extension is this far beyond the folded one
                             is deployed.  Default 0.02 (the ehs task's tolerance); > 0 */
  double resume_fold_rad; /* [rad] or whose |J2| is beyond this.  Default 0.0087 (0.5 deg,
                             the ehs task's angle tolerance); > 0 */
} gd_params;

void gd_default_params(gd_params *p);

/* One formation edge at this cubesat. */
typedef struct gd_dock {
  int port;                /* own EHS port 0..3 */
  int32_t partner_id;      /* the other end's agent id, > 0, not own */
  int partner_port;        /* the other end's port 0..3 */
  int type;                /* gd_edge_type */
  double j2_rad;           /* J2 toward the meeting point [rad] */
  double x_m;              /* boom extension (eq. 1 x) toward the meeting point [m], > 0 */
  double deploy_s;         /* deployment (and retraction) duration [s], > 0 */
  double capture_timeout_s;/* capture (and release) timeout [s], > 0 */
  double current_A;        /* capture coil current [A] (the agent checks the coil limit) */
  /* Failover (docs/guidance.md, "Port failover"): the joints toward the same
   * meeting point from the other port of the same face, port ^ 1.  The agent
   * fills them when it has that port and no other dock uses it; alt_x_m 0:
   * no other port (the edge cannot be made if this port fails). */
  double alt_j2_rad;       /* [rad] */
  double alt_x_m;          /* [m] > 0, or 0 none */
} gd_dock;

typedef struct gd_role {
  /* (fields ordered so the struct has no padding: equal roles are equal bytes) */
  int64_t t0_ns;           /* [ns] sim time the role starts, >= 0 */
  int64_t undock_ns;       /* [ns] sim time to undock, -1 never; else >= t0_ns */
  double slot[6];          /* slot pose: x y z [m] LVLH, roll pitch yaw [rad] */
  double approach_dir[3];  /* unit vector LVLH (|n| within 1e-6 of 1): outward from the
                              formation centre in its plane; the approach point is
                              slot + approach_m approach_dir */
  double approach_m;       /* [m] approach standoff, >= 0 */
  double transit_s;        /* [s] transit duration when started on time, > 0 */
  int32_t id;              /* this cubesat's agent id, > 0 */
  int root;                /* 1: the docking tree's root (joined from the start), else 0 */
  int keep;                /* 1: report KEEP once the structure is complete, else 0 */
  int n_docks;             /* 0..GD_MAX_DOCKS */
  gd_dock docks[GD_MAX_DOCKS];
} gd_role;

/* A partner's last broadcast (AgentStatus of the previous tick). */
typedef struct gd_partner {
  int32_t id;              /* agent id; the first entry with a dock's partner id is used */
  int valid;               /* nonzero: a usable broadcast (fresh, from a live agent) */
  int mode;                /* AgentStatus.mode (unknown codes: not at its slot) */
  int joined;              /* AgentStatus.joined */
  int rel_none;            /* nonzero: no relative estimate of this partner (its relative
                              filter does not run, or its broadcast is missing or has no
                              valid estimate): the capture gate is closed.  0 with
                              zero sigmas: an exact one (truth navigation) */
  double rel_sigma_r_m[3]; /* [m] 1-sigma per LVLH axis of the partner's position relative
                              to this cubesat, >= 0 (read when rel_none is 0) */
  double rel_sigma_v_mps[3]; /* [m/s] the same for the relative velocity */
  double att_var_rad2;     /* [rad^2] its attitude error's variance, summed over the axes
                              (its broadcast covariance), >= 0 */
  double tip_arm_m[GD_MAX_PORTS]; /* [m] its bus origin to each of its tips (its broadcast),
                              >= 0 */
  int32_t failed_port_mask; /* AgentStatus.failed_port_mask: bit p its port p failed; the
                               edge planned on that port moves to p ^ 1 ... */
  int32_t lost_edge_mask;   /* ... unless this bit p says it cannot be made */
} gd_partner;

typedef struct gd_meas {
  int64_t t_ns;                        /* [ns] sim time of this tick, newer than the last */
  double r[3], v[3];                   /* [m], [m/s] navigation estimate, LVLH */
  double P_r[3], P_v[3];               /* [m^2], [m^2/s^2] its variances per LVLH axis, >= 0
                                          (0: an exact estimate, truth navigation) */
  double att_var_rad2;                 /* [rad^2] the own attitude error's variance, summed
                                          over the axes, >= 0 */
  double tip_arm_m[GD_MAX_PORTS];      /* [m] the own bus origin to each tip (encoders), >= 0 */
  int transit_done;                    /* nonzero: the transit's plan time is over */
  int approach_done;                   /* nonzero: the approach goto's time is over */
  int latched[GD_MAX_PORTS];           /* nonzero: port p's end effector latched */
  int32_t latch_peer[GD_MAX_PORTS];    /* agent id it is latched to (0 none) */
  int latch_peer_port[GD_MAX_PORTS];   /* that agent's port (-1 none) */
  int port_task[GD_MAX_PORTS];         /* gd_task_status of port p's task; read only when
                                          port_seq[p] is the seq of guid's newest action on
                                          p, else (and for GD_TASK_NONE) taken as RUNNING */
  uint32_t port_seq[GD_MAX_PORTS];     /* seq of the action that task was started for, 0 none */
  int no_attraction[GD_MAX_PORTS];     /* nonzero: port p's capture found no attraction this tick
                                          (porthealth.h): a failed capture whose port is checked */
  int port_check[GD_MAX_PORTS];        /* gd_port_check of port p */
  int structure_complete;              /* nonzero: the whole structure is complete (KEEP needs it:
                                          every cubesat joined, as many latches as edges) */
  int n_partners;                      /* 0..GD_MAX_PARTNERS */
  gd_partner partners[GD_MAX_PARTNERS];
} gd_meas;

typedef struct gd_action {
  int kind;                /* gd_action_kind */
  uint32_t seq;            /* 1, 2, ...: echo it in gd_meas.port_seq */
  int dock;                /* index into role.docks, -1 for TRANSIT/APPROACH */
  int port;                /* EHS port, -1 for TRANSIT/APPROACH */
  double pose[6];          /* TRANSIT/APPROACH goal: x y z [m] LVLH, roll pitch yaw [rad] */
  double T_s;              /* [s] duration (TRANSIT, APPROACH, EXTEND, RETRACT) */
  double j2_rad, x_m;      /* EXTEND targets (RETRACT: 0, 0 = folded) */
  int32_t partner;         /* CAPTURE: partner id */
  int partner_port;        /* CAPTURE: partner's port */
  double current_A;        /* CAPTURE: coil current [A] */
  double timeout_s;        /* CAPTURE, RELEASE: [s] the task fails after this */
} gd_action;

typedef struct gd_event {
  int kind;                /* gd_event_kind */
  int from, to;            /* gd_mode (GD_EV_MODE) or gd_dock_state (GD_EV_DOCK) */
  int dock, port;          /* GD_EV_DOCK, GD_EV_GATE: dock index and port; -1 for a mode event */
  int32_t partner;         /* GD_EV_DOCK, GD_EV_GATE: partner id; 0 for a mode event */
  int64_t t_ns;            /* [ns] the step's time */
  double k_sigma_r_m;      /* GD_EV_GATE: capture_k_sigma times the relative position sigma
                              [m], -1 no relative estimate; 0 otherwise */
  double k_sigma_v_mps;    /* GD_EV_GATE: the same for the velocity [m/s] */
} gd_event;

typedef struct gd_out {
  int mode;                /* gd_mode after this step */
  int joined;              /* part of the structure (AgentStatus.joined) */
  int dock[GD_MAX_DOCKS];  /* gd_dock_state of each dock after this step */
  int dock_port[GD_MAX_DOCKS]; /* the port each dock uses (its own, or the other of its face
                              after a failover) */
  int32_t failed_port_mask; /* bit p: port p's check said it failed (the docks' view) */
  int32_t lost_edge_mask;  /* bit p: the edge planned on port p cannot be made (its dock LOST,
                              whichever end failed) */
  int n_actions;           /* actions[0 .. n_actions-1] */
  int n_events;            /* events[0 .. n_events-1] */
  gd_action actions[GD_MAX_ACTIONS]; /* in the order to execute */
  gd_event events[GD_MAX_EVENTS];    /* in the order they happened */
} gd_out;

/* Per dock run-time state. */
typedef struct gd_dock_rt {
  int state;               /* gd_dock_state */
  int retry;               /* the RELEASE/RETRACT is a retry: back to WAIT after */
  int failures;            /* failed captures and breakaways so far */
  uint32_t seq;            /* seq of the newest action on this dock's port, 0 none */
  int64_t gate_t0_ns;      /* [ns] EXTEND, deployed: when the capture gate was first found
                              closed, -1 not waiting */
  int port;                /* the port in use: the role's, or port ^ 1 after a failover */
  int partner_port;        /* the partner's port in use (its broadcast's failover) */
  int suspect;             /* the last failed capture found no attraction: the retry waits
                              for the port's check */
  int lost;                /* the edge cannot be made: LOST once folded */
} gd_dock_rt;

/* Caller-allocated; fields readable, written only by gd_*.  No padding but
 * gd_params' tail, which gd_init zeroes: two states in the same situation
 * compare equal with memcmp. */
typedef struct gd_state {
  gd_params p;
  gd_role role;
  int64_t last_t_ns;       /* [ns] time of the last accepted step */
  int64_t settle_ns;       /* [ns] settle_s */
  int64_t settle_t0_ns;    /* [ns] first sample of the current in-tolerance run, -1 none */
  int64_t settle_n;        /* samples in that run */
  double settle_dr[3];     /* [m] their sum of r - slot */
  double settle_v[3];      /* [m/s] their sum of v */
  double settle_sr, settle_sv; /* [m], [m/s] their sum of sigma_r, sigma_v */
  int has_role;            /* 0: no role, IDLE forever */
  int mode;                /* gd_mode */
  int joined;
  int undocking;           /* the undock has been triggered */
  int stepped;             /* a step has been accepted (last_t_ns valid) */
  uint32_t seq;            /* last action seq issued */
  int32_t failed_mask;     /* bit p: port p found failed */
  int32_t spare_;          /* 0 (no padding) */
  gd_dock_rt dock[GD_MAX_DOCKS];
} gd_state;

/* Checks and copies params and role (role NULL: no role, the cubesat stays
 * IDLE); state IDLE.  0 or a negative gd_err (state then zeroed, IDLE). */
int gd_init(gd_state *s, const gd_params *p, const gd_role *role);
/* Back to the state right after gd_init (same params and role). */
void gd_reset(gd_state *s);
/* One tick (docs/guidance.md, "The turn rule", step order).  0, or GD_EINVAL / GD_EMEAS / GD_ESTALE with the
 * state unchanged and out holding the current mode, no action, no event. */
int gd_step(gd_state *s, const gd_meas *m, gd_out *out);

/* The booms as a restarted cubesat finds them (encoders), for gd_resume. */
typedef struct gd_found {
  double j2_rad[GD_MAX_PORTS]; /* measured J2 of each port [rad] */
  double x_m[GD_MAX_PORTS];    /* measured extension (eq. 1 x) of each port [m] */
  double x_folded_m;           /* the folded extension [m] */
} gd_found;

/* The first step of a cubesat restarted in the middle of its role, in
 * place of gd_step (docs/guidance.md, "Resuming after a restart"): the
 * mode and the docks are rebuilt from what it measures, not from the
 * start.  A dock whose port is latched to its partner's port goes to
 * HOLD (with a CAPTURE action, which the latch completes at once: the
 * port goes straight to the compliant hold); one latched to someone else
 * to CAPTURE (the next step releases it, as for any wrong latch); one
 * whose boom is deployed but unlatched to EXTEND (toward its target, in
 * the share of deploy_s still to go, at least a tenth), which captures
 * again through the gate; a folded one to WAIT.  With any dock latched or
 * deployed the cubesat is at its slot: STATION, then the docks' summary,
 * with an APPROACH action to the slot (the agent starts that goto where
 * the cubesat is).  Else, within approach_m + resume_slot_m of the slot,
 * APPROACH from where it is; else exactly gd_step's start (TRANSIT with
 * the lateness).  Before the role's t0 it is gd_step's start whatever it
 * finds (IDLE).  Failures start at 0 (the count died
 * with the process).  Waiting docks then take their turn as in gd_step.
 * 0, or GD_EINVAL, GD_EMEAS, GD_ERESUME (a step was already taken, or a
 * found value not finite) with the state unchanged. */
int gd_resume(gd_state *s, const gd_meas *m, const gd_found *f, gd_out *out);

/* A new role in the middle of the run (a re-plan of the formation:
 * docs/guidance.md, "A new plan mid-run"), the mode machine kept where it
 * is: same slot pose and times expected (the caller keeps the slot; a new
 * slot is a new role, gd_init).  Each dock of the new role on the same port
 * with the same partner port as a dock of the old keeps that dock's state
 * (its partner id and edge type may change: a spare now at the other end, a
 * tree re-rooted); any other starts in WAIT; the old docks not in it are
 * dropped (their port's task runs out).  joined follows from the docks
 * kept.  0, or GD_EINVAL, or role_check's error with the state unchanged. */
int gd_rerole(gd_state *s, const gd_role *role);

/* Part of the structure (JOINED: the root, or a TREE_CHILD dock in HOLD;
 * docs/guidance.md, "The turn rule"); 0 for NULL. */
int gd_joined(const gd_state *s);

/* Names: "idle", "transit", ... ; "wait", "extend", ... ; "transit", "extend",
 * ...; "?" for an unknown value. */
const char *gd_mode_name(int mode);
const char *gd_dock_state_name(int st);
const char *gd_action_name(int kind);
/* Event text: "transit -> approach", "dock 1 port 2 partner 5: wait ->
 * extend", or for a gate "dock 1 port 2 partner 5: capture gate closed
 * (relative k sigma 0.0210 m 0.0040 m/s), boom held" (also "capture gate
 * open (...)", "capture gate timed out (...)", "(no relative estimate)").
 * Returns snprintf's count, GD_EINVAL for a null event or buffer. */
int gd_event_text(const gd_event *e, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
