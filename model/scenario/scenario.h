/* scenario.h — the scenario file (docs/scenario.md has every key, its
 * unit, default, range and error) as plain C structs.
 *
 * One parser for every process: the orchestrator loads the YAML file, emits
 * the resolved scenario (defaults filled in) as YAML text, and publishes that
 * text on the Scenario topic; the world and the agents parse the same text
 * with the same code.  No DDS header here.
 *
 * Errors: every function that reads input fills `err` with exactly one line
 * "FILE:LINE: KEY: what was expected" and returns a negative scn_err.
 */
#ifndef SD_SCENARIO_H
#define SD_SCENARIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SCN_ERR_LEN 512
#define SCN_NAME_LEN 64
#define SCN_MAX_DURATION_S 1e7 /* [s] ~116 days of sim time */

/* Return codes: 0 ok, negative error (one table gives enum and strings).
 * SCN_ESCHEMA: an unknown, duplicate or missing key, a wrong type, a value
 * out of range, a failed cross check. */
#define SCN_ERRNO_MAP(X)                                                            \
  X(SCN_OK, 0, "ok")                                                                \
  X(SCN_EIO, -1, "file missing or unreadable")                                      \
  X(SCN_ESYNTAX, -2, "not valid YAML")                                              \
  X(SCN_ESCHEMA, -3, "not a valid scenario")                                        \
  X(SCN_ENOMEM, -4, "out of memory")

typedef enum scn_err {
#define SCN_ENUM_(name, val, str) name = (val),
  SCN_ERRNO_MAP(SCN_ENUM_)
#undef SCN_ENUM_
} scn_err;

typedef enum scn_nav { SCN_NAV_ESTIMATED = 0, SCN_NAV_TRUTH = 1 } scn_nav;
typedef enum scn_orbit { SCN_ORBIT_NONE = 0, SCN_ORBIT_CW = 1 } scn_orbit;
typedef enum scn_profile { SCN_PROFILE_TRAPEZOIDAL = 0, SCN_PROFILE_TRIANGULAR = 1 } scn_profile;
typedef enum scn_task_kind {
  SCN_TASK_GOTO = 0,
  SCN_TASK_EHS = 1,
  SCN_TASK_MAGNET = 2,
  SCN_TASK_CAPTURE = 3,
  SCN_TASK_RELEASE = 4,
  SCN_TASK_SLOT = 5,           /* a formation role (docs/guidance.md): the slot */
  SCN_TASK_DOCK = 6            /* a formation role: one edge at one of the agent's ports */
} scn_task_kind;

#define SCN_CAPTURE_TIMEOUT_S 60.0   /* default capture.timeout_s */
#define SCN_RELEASE_TIMEOUT_S 30.0   /* default release.timeout_s */
typedef enum scn_ehs_ctrl {
  SCN_EHS_GAIN_SCHEDULED = 0, /* default */
  SCN_EHS_PID = 1,
  SCN_EHS_MPC = 2
} scn_ehs_ctrl;


typedef struct scn_agent {
  int32_t id;                  /* unique, positive */
  double pose[6];              /* x y z [m] LVLH, roll pitch yaw [rad] (z-y-x) */
  double velocity[3];          /* [m/s] LVLH, default 0 */
  double angular_velocity[3];  /* [rad/s] body rate w.r.t. inertial, body axes */
  int ehs_ports;               /* 0..4, default 4 */
  bool free_drift;             /* commands nothing */
  bool bus_passive;            /* no thrust, no wheel torque; EHS joints still
                                  controlled (default false) */
} scn_agent;

typedef struct scn_goto {
  double pose[6];              /* target, same convention as scn_agent.pose */
  double duration_s;           /* > 0 */
  scn_profile profile;         /* default trapezoidal */
  double tolerance_m;          /* done tolerance, default 0.05 */
  double tolerance_rad;        /* default 0.01 */
} scn_goto;

/* An EHS task: absolute joint targets of one port, reached together along
 * trapezoidal profiles; a joint left out keeps its position.  Done when the
 * profile has ended and every targeted joint is within tolerance. */
typedef struct scn_ehs {
  int port;                    /* 0..ehs_ports-1 of the agent */
  bool has_j2, has_j3, has_extend;
  double j2_deg, j3_deg;       /* [deg] J2, J3 targets (ehs_geom.h conventions) */
  double extend_m;             /* [m] extension x of eq. 1, in [x_folded, reach] */
  double duration_s;           /* > 0 */
  scn_ehs_ctrl controller;     /* J1 controller */
  double tolerance_m;          /* 0.02 on the extension */
  double tolerance_deg;        /* 0.5 on J2 and J3 */
} scn_ehs;

/* `magnet: {port, current_A}`: set the coil current of a port (done at once;
 * it holds until the port's next magnet, capture or release task). */
typedef struct scn_magnet {
  int port;                    /* 0..ehs_ports-1 of the agent */
  double current_A;            /* [A] |current_A| <= the coil's i_max (magnet.h); + strengthens the
                                  permanent magnet, the cancel current (-1.27 A) cancels it */
} scn_magnet;

/* `capture: {port, partner, partner_port, current_A, timeout_s}`: the port
 * goes compliant with its coil at current_A until it is latched to the
 * partner (and to partner_port when given); fails after timeout_s. */
typedef struct scn_capture {
  int port;                    /* 0..ehs_ports-1 of the agent */
  int32_t partner;             /* another agent's id (required) */
  int partner_port;            /* a port of the partner of the opposite polarity; -1 = any
                                  (the key left out) */
  double current_A;            /* [A] 0: the permanent magnet only (default); above the cancel
                                  current, at most the coil's i_max (magnet.h) */
  double timeout_s;            /* [s] 60, > 0 */
} scn_capture;

/* `release: {port, timeout_s}`: the coil to the cancel current until the
 * port is unlatched; fails after timeout_s. */
typedef struct scn_release {
  int port;                    /* 0..ehs_ports-1 of the agent */
  double timeout_s;            /* [s] 30, > 0 */
} scn_release;

/* `slot: {pose, transit_s, approach_m, approach_dir, root, keep, undock_t}`:
 * the agent's place in a formation, flown by its guidance (docs/guidance.md):
 * transit on the motion planner's plan to the approach point (approach_m
 * out along approach_dir from the slot), approach, station keeping, then
 * its docks; the orchestrator writes these from `formation:`. */
typedef struct scn_slot {
  double pose[6];              /* [m, rad] LVLH x y z, roll pitch yaw of the slot */
  double transit_s;            /* [s] > 0: the transit's time */
  double approach_m;           /* [m] >= 0: 3, the standoff of the approach point */
  double approach_dir[3];      /* unit vector LVLH (1, 0, 0) */
  bool root;                   /* false: the docking tree's root (joined from the start) */
  bool keep;                   /* false: fly the structure as one body once complete */
  double undock_t_s;           /* [s] sim time to undock, -1 never (the key left out) */
} scn_slot;

typedef enum scn_dock_type {
  SCN_DOCK_TREE_CHILD = 0,     /* tree-child: the partner is my parent in the docking tree */
  SCN_DOCK_TREE_PARENT = 1,    /* tree-parent: I am the partner's parent */
  SCN_DOCK_CLOSING = 2         /* closing: the edge closes a cycle */
} scn_dock_type;

/* `dock: {port, partner, partner_port, type, j2_deg, extend_m, deploy_s,
 * timeout_s, current_A}`: one formation edge at `port`, made by the guidance
 * when its turn comes (docs/guidance.md): deploy toward the meeting point,
 * capture. */
typedef struct scn_dock {
  int port;                    /* 0..ehs_ports-1 */
  int32_t partner;             /* another agent's id */
  int partner_port;            /* its port, of opposite polarity */
  scn_dock_type type;
  double j2_deg;               /* [deg] J2 toward the partner */
  double extend_m;             /* [m] extension of the deployment (stops short of the meeting
                                  point by the formation's standoff) */
  double deploy_s;             /* [s] > 0 */
  double timeout_s;            /* [s] > 0 the capture's timeout */
  double current_A;            /* [A] the capture's coil current, 0 */
} scn_dock;

typedef struct scn_task {
  double t_s;                  /* start time [s] of sim time, >= 0 */
  int32_t agent;               /* an id of `agents` */
  scn_task_kind kind;
  scn_goto go;                 /* kind == SCN_TASK_GOTO */
  scn_ehs ehs;                 /* kind == SCN_TASK_EHS */
  scn_magnet mag;              /* kind == SCN_TASK_MAGNET */
  scn_capture cap;             /* kind == SCN_TASK_CAPTURE */
  scn_release rel;             /* kind == SCN_TASK_RELEASE */
  scn_slot slot;               /* kind == SCN_TASK_SLOT */
  scn_dock dock;               /* kind == SCN_TASK_DOCK */
} scn_task;

typedef struct scn_timeouts {
  double startup_s;            /* 60: all agents must join before tick 0 */
  double tick_s;               /* 10: an agent silent this long (wall clock) is lost */
  double liveliness_s;         /* 1: DDS liveliness lease of agent writers */
} scn_timeouts;

#define SCN_MAX_SPARES 16 /* formation.spares: at most this many */

typedef enum scn_formation_kind {
  SCN_FORMATION_NONE = 0,
  SCN_FORMATION_HEXAGON_RING = 1,
  SCN_FORMATION_HONEYCOMB = 2
} scn_formation_kind;

/* `formation:` (the formation planner, formation.h, plans it).  The
 * orchestrator expands a formation into the agents' role tasks (a slot task
 * each, a dock task at each end of every edge) before it publishes the
 * scenario, and marks it `planned: true` so nothing expands it twice. */
typedef struct scn_formation {
  scn_formation_kind kind;     /* none */
  int rings;                   /* honeycomb: 1..3 (6, 24, 54 cubesats); ring: 1 */
  double spacing_m;            /* [m] 10: bus centre to centre */
  int plane;                   /* 0 xy, 1 yz, 2 xz (LVLH) */
  double centre[3];            /* [m] LVLH, (0, 0, 0) */
  double transit_s;            /* [s] 400: time to fly to the slots */
  double deploy_s;             /* [s] 150: time to deploy the booms toward a partner */
  double capture_timeout_s;    /* [s] 120 */
  double standoff_m;           /* [m] 0.07: each boom stops this short of the meeting point;
                                  the capture closes the gap */
  bool thruster_only;          /* false; true: the thruster-only comparison -- the same slots
                                  scaled to bus-to-bus contact (contact_m), flown by thrusters
                                  alone with the booms folded: slots only, no docks (with
                                  contact_m = spacing_m: the unlatched hexagon held on its
                                  slots by thrusters, the formation-keeping comparison) */
  bool keep;                   /* true: once complete the structure is flown as one body
                                  (docs/guidance.md, keeping: attitude control and the structure's centre of
                                  mass); false: every bus keeps holding its slot on thrusters */
  double contact_m;            /* [m] 1.0: that ring's spacing, the closest the folded cubesats
                                  hold without touching (at 0.75 m two neighbours' folded EHS
                                  boxes touched; the planner's footprint bound is 0.692 m) */
  bool planned;                /* false: tasks already generated from it */
  double grace_s;              /* [s] 60: an agent out (lost, killed for good, unable to finish)
                                  for this long has the formation re-planned around it
                                  (docs/architecture.md, Re-planning); >= 0 */
  size_t n_spares;             /* 0..SCN_MAX_SPARES */
  int32_t spares[SCN_MAX_SPARES]; /* agent ids that start without a slot and hold their pose,
                                  in the order given; each an agent of the scenario, once */
  uint32_t line;               /* source line of the key (errors), 0 = absent */
} scn_formation;

/* `dispersal: {min_m, max_m}`: the agents' initial positions are drawn
 * (from the seed, deterministic) in the spherical shell min_m..max_m around
 * the formation centre, at least 3 m apart; their attitudes and velocities
 * stay as given.  The parser only reads the key: the orchestrator draws the
 * positions when it resolves the formation (fm_disperse, formation.h) and
 * writes them into the resolved scenario. */
typedef struct scn_dispersal {
  bool on;
  double min_m, max_m;         /* [m] 0 <= min < max <= 1e5 */
  uint32_t line;               /* source line of the key (errors), 0 = absent */
} scn_dispersal;

/* `sensors: {SENSOR: {FIELD: number}}` overrides of sensors.h's
 * defaults (sens_param_set names, e.g. "gnss.sigma_r_m"), in file order;
 * checked at load against the sensor models' ranges. */
#define SCN_MAX_SENSOR_KEYS 48
typedef struct scn_sensor_key {
  char name[64];
  double value;
} scn_sensor_key;

/* `faults:` (docs/scenario.md, "Faults"): the deterministic fault schedule.
 * Each entry starts at the first control tick at or after t_s
 * (scn_fault_start_tick) and clears by itself at scn_fault_end_tick. */
typedef enum scn_fault_kind {
  SCN_FAULT_KILL = 0,          /* SIGKILL the agent's process; restart_after_s: a fresh one rejoins */
  SCN_FAULT_HANG = 1,          /* SIGSTOP, SIGCONT after duration_s (required) */
  SCN_FAULT_DROP = 2,          /* that agent's samples on `topic` lost with probability `rate` */
  SCN_FAULT_DELAY = 3,         /* ... on `topic` take effect `ticks` control ticks late */
  SCN_FAULT_SENSOR = 4,        /* a sensor model's fault mode (sensors.h) */
  SCN_FAULT_ACTUATOR = 5,      /* a thruster or wheel axis, or an EHS joint drive, dead or stuck */
  SCN_FAULT_MAGNET = 6,        /* a port's end-effector magnet dead, weak or its coil stuck on */
  SCN_FAULT_RELEASE = 7,       /* the port's latch opens; no capture between the two for inhibit_s */
  SCN_FAULT_KIND_COUNT = 8
} scn_fault_kind;

typedef enum scn_fault_topic {
  SCN_TOPIC_COMMAND = 0,
  SCN_TOPIC_SENSORS = 1,
  SCN_TOPIC_STATUS = 2
} scn_fault_topic;

typedef enum scn_fault_actuator {
  SCN_ACT_THRUSTER = 0,        /* with `axis` */
  SCN_ACT_WHEEL = 1,           /* with `axis` */
  SCN_ACT_EHS_J1 = 2,          /* with `port`: the bar drive */
  SCN_ACT_EHS_J2 = 3,
  SCN_ACT_EHS_J3 = 4
} scn_fault_actuator;

/* `mode` of sensor, actuator and magnet faults (one list; each kind accepts
 * its own: sensor bias|noise|stuck|dropout, actuator dead|stuck, magnet
 * dead|weak|stuck_on).  The sensor modes equal sens_fault_mode's. */
typedef enum scn_fault_mode {
  SCN_FMODE_NONE = 0,          /* kinds without a mode */
  SCN_FMODE_BIAS = 1,
  SCN_FMODE_NOISE = 2,
  SCN_FMODE_STUCK = 3,
  SCN_FMODE_DROPOUT = 4,
  SCN_FMODE_DEAD = 5,
  SCN_FMODE_WEAK = 6,
  SCN_FMODE_STUCK_ON = 7
} scn_fault_mode;

#define SCN_FAULT_NAME_LEN 128
#define SCN_MAX_FAULTS 256
#define SCN_RELEASE_INHIBIT_S 10.0 /* default release fault inhibit_s */
#define SCN_MAX_FAULT_DELAY_TICKS 100 /* the largest delay fault's ticks (what a delay
                                         buffer must hold) */

typedef struct scn_fault {
  char name[SCN_FAULT_NAME_LEN]; /* free text carried into the outputs, "" none */
  double t_s;                  /* [s] sim time it starts, 0 <= t_s < duration_s */
  scn_fault_kind kind;
  int32_t agent;               /* an id of `agents` */
  double duration_s;           /* [s] > 0; -1 absent: until the end (not a key of kill, which
                                  lasts until restart_after_s, nor of release: always -1) */
  double restart_after_s;      /* [s] kill: > 0, a fresh process rejoins after it; -1 never */
  scn_fault_topic topic;       /* drop, delay (other kinds: 0) */
  double rate;                 /* drop: (0, 1] (other kinds: 0) */
  int ticks;                   /* delay: 1..SCN_MAX_FAULT_DELAY_TICKS (other kinds: 0) */
  int sensor;                  /* sensor: sens_sensor (SENS_GNSS ...); -1 other kinds */
  int port;                    /* sensor (latches), actuator (EHS), magnet, release;
                                  -1 none */
  scn_fault_mode mode;
  scn_fault_actuator actuator; /* actuator (other kinds: 0) */
  int axis;                    /* actuator thruster, wheel: 0 x, 1 y, 2 z (body); -1 none */
  double value[3];             /* sensor bias: the vector (n_value components, the sensor's
                                  own units and axes, docs/scenario.md "faults"); sensor noise:
                                  value[0] the factor >= 0; actuator stuck: value[0] in N or
                                  N m, |value| within the vehicle's limit; magnet weak:
                                  value[0] in [0, 1]; 0 when unused */
  int n_value;                 /* components given, 0 none */
  double inhibit_s;            /* release: [s] >= 0, default SCN_RELEASE_INHIBIT_S (other
                                  kinds: 0) */
  uint32_t line;               /* source line of the entry (errors) */
} scn_fault;

typedef struct scn_scenario {
  char name[SCN_NAME_LEN];     /* [A-Za-z0-9_.-]+ */
  uint64_t seed;
  double duration_s;           /* > 0 */
  uint32_t physics_hz;         /* 200, a multiple of control_hz */
  uint32_t control_hz;         /* 10 */
  uint32_t command_latency_ticks; /* 1 (0 or 1) */
  scn_orbit orbit;             /* none */
  double altitude_km;          /* with orbit cw */
  scn_nav navigation;          /* estimated */
  veh_params vehicle;
  scn_timeouts timeouts;
  size_t n_agents;
  scn_agent *agents;           /* sorted by id */
  size_t n_tasks;
  scn_task *tasks;             /* in file order; per agent sorted by t_s */
  bool success_all_tasks_done; /* default true; `success: {}` makes it false */
  scn_formation formation;
  scn_dispersal dispersal;
  size_t n_sensor_keys;
  scn_sensor_key sensor_keys[SCN_MAX_SENSOR_KEYS];
  size_t n_faults;
  scn_fault *faults;           /* [n_faults] malloc'd, in file order */
  uint32_t line_orbit, line_navigation; /* source lines of those keys, 0 = absent
                                           (for scn_check_runnable's errors) */
} scn_scenario;

/* The defaults of docs/scenario.md (no agents, no tasks). */
void scn_defaults(scn_scenario *s);
void scn_vehicle_defaults(veh_params *v);

/* Parse YAML text; `origin` names the source in error lines. */
scn_err scn_parse(scn_scenario *s, const char *text, size_t len, const char *origin,
                  char err[SCN_ERR_LEN]);
/* Load a file (SCN_EIO with "FILE:0: file: ..." when unreadable). */
scn_err scn_load(scn_scenario *s, const char *path, char err[SCN_ERR_LEN]);
/* Resolved scenario as YAML; scn_parse(scn_emit(s)) reproduces s exactly
 * (each double in the fewest of 15, 16 or 17 significant digits that read
 * back exactly).  Returns malloc'd text. */
char *scn_emit(const scn_scenario *s);
void scn_free(scn_scenario *s);
/* What this build can run beyond what the format accepts: everything the
 * parser accepts runs now (orbit cw, navigation estimated and truth); kept
 * as the one place a future build refuses a key it cannot run yet, with
 * one error line at the key's line (line 1 when the default is the
 * problem). */
scn_err scn_check_runnable(const scn_scenario *s, const char *origin, char err[SCN_ERR_LEN]);
/* What the run's process model allows, which the parser cannot know: with
 * spawned == 0 (a --no-spawn run: the orchestrator cannot signal processes
 * it did not start) a kill or hang fault is refused, SCN_ESCHEMA with
 * "ORIGIN:LINE: faults[i]: expected no kill or hang ..." at the entry's
 * line (scn_fault.line).  SCN_OK otherwise. */
scn_err scn_check_spawned(const scn_scenario *s, int spawned, const char *origin, char err[SCN_ERR_LEN]);

const scn_agent *scn_find_agent(const scn_scenario *s, int32_t id);
size_t scn_agent_index(const scn_scenario *s, int32_t id); /* n_agents if absent */
/* 1 when agent id is one of formation.spares (a formation on), else 0. */
int scn_is_spare(const scn_scenario *s, int32_t id);
size_t scn_count_tasks(const scn_scenario *s, int32_t agent);
/* Text of a return code; "unknown scenario error" for anything else. */
const char *scn_strerror(int err);

/* The world relays the agents' statuses (the Link, docs/architecture.md)
 * when the agents read their partners: navigation estimated, or a
 * formation role (`formation:` or a slot task). */
bool scn_link_on(const scn_scenario *s);

/* The fault's ticks: it starts at the first control tick k with
 * k / control_hz >= t_s; it ends (clears, or for a kill with
 * restart_after_s the restarted agent is due) at start +
 * round(duration_s (kill: restart_after_s) * control_hz) (a release: start
 * + round(inhibit_s * control_hz), at least start + 1), or -1 when it
 * lasts until the end. */
int64_t scn_fault_start_tick(const scn_scenario *s, const scn_fault *f);
int64_t scn_fault_end_tick(const scn_scenario *s, const scn_fault *f);
/* Names as the scenario writes them ("kill", ...; "command", ...; "thruster",
 * ...; "bias", ...); NULL when out of range. */
const char *scn_fault_kind_name(int kind);
const char *scn_fault_topic_name(int topic);
const char *scn_fault_actuator_name(int actuator);
const char *scn_fault_mode_name(int mode);


#ifdef __cplusplus
}
#endif
#endif
