/* fsw.h — the flight software of one cubesat: per control tick, the
 * sensors (and the partners' statuses, relayed by the world's Link) in,
 * the actuator command, the status broadcast and the events out.
 *
 * It composes the agent's modules: navigation (nav.h), the task list
 * (tasks.h), the formation guidance (guid.h) with its planner-flown
 * transits (transit.h), the EHS port modes and joint control (ehs_ctrl.h),
 * formation keeping and the bus controller (ctrl.h).  No DDS here and no
 * static state: the agent's main converts samples to and from these
 * structs (agents/acodec.h), and tests drive fsw_step directly.
 *
 *   fsw_init        the scenario and this agent's plan in;
 *   fsw_take_link   each Link sample (the partners' statuses of a tick);
 *   fsw_step        one Sensors sample -> command, status, events;
 *   fsw_fini.
 * Tick k uses each partner's status of tick k - 1 (else its newest of the
 * last FSW_STATUS_RING ticks); a partner absent from the newest Link is
 * lost to the guidance until it is back.
 *
 * Per tick: navigation; the guidance (a formation role) and the tasks give
 * the references; each EHS port's mode (braked, track, or compliant for
 * capture, hold and release) and its joint control, whose reactions on the
 * bus are fed forward to the bus controller; while a port is latched the
 * position integrators are reset and the attitude held at the attitude of
 * the moment the latch was made; a complete structure in KEEP is flown as
 * one body.  The whole composition, with the reasons behind each rule, is
 * in docs/guidance.md, "The agent's flight software"; the status fields in
 * docs/architecture.md, "Topics".
 */
#ifndef SD_FSW_H
#define SD_FSW_H

#include <stddef.h>
#include <stdint.h>

#include "afd.h"
#include "ctrl.h"
#include "ehs_ctrl.h"
#include "ehs_geom.h"
#include "guid.h"
#include "magnet.h"
#include "nav.h"
#include "porthealth.h"
#include "scenario.h"
#include "tasks.h"
#include "transit.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FSW_MAX_PORTS 4      /* EHS ports 0..3 (VEH_MAX_EHS_PORTS) */
#define FSW_STATUS_RING 8    /* ticks of statuses kept per partner */
#define FSW_MAX_EVENTS 64    /* per step; at most 3 x TSK_MAX_EVENTS + GD_MAX_EVENTS +
                                GD_MAX_ACTIONS + 1 + FSW_MAX_PORTS + 1 + 3 navigation
                                + AFD_N_CHAN actuator events = 63 happen */
#define FSW_MAX_DIAG 12      /* diagnostic lines per step (at most 2 + GD_MAX_ACTIONS) */
#define FSW_TEXT_LEN 160     /* an event's detail, a diagnostic line, an error's detail */
#define FSW_WHEEL_WARN 0.8   /* wheel_saturation_near: |h_i| beyond this fraction of the
                                wheel's capacity; said again only after it fell below
                                FSW_WHEEL_REARM */
#define FSW_WHEEL_REARM 0.7
/* AgentStatus.actuator_fault_mask (idl/swarm.idl ACT_FAULT_*): bit c the
 * actuator fault detector's channel c (afd.h: thruster x, y, z, wheel x, y,
 * z); FSW_ACT_OUT: this cubesat cannot finish its part (docs/guidance.md,
 * "Actuator faults") */
#define FSW_ACT_THRUSTERS 0x07
#define FSW_ACT_WHEELS 0x38
#define FSW_ACT_OUT 0x100
/* The thruster test's conditions (fsw.c actuator_watch): the body rate at
 * most FSW_AFD_RATE_MAX [rad/s] (a folded vehicle's centre of mass is a few
 * cm off the bus centre: omega^2 d <= 1e-4 x 0.05 m/s^2, well below a
 * thrust's 3e-3), every boom within FSW_AFD_FOLD_TOL [m] of folded */
#define FSW_AFD_RATE_MAX 0.01
#define FSW_AFD_FOLD_TOL 0.02

/* Return codes: 0 ok (fsw_take_link: 1 taken), negative error. */
#define FSW_ERRNO_MAP(X)                                                                       \
  X(FSW_OK, 0, "ok")                                                                           \
  X(FSW_EINVAL, -1, "invalid argument (null pointer, or params not those of fsw_init)")        \
  X(FSW_EAGENT, -2, "the agent id is not an agent of the scenario")                            \
  X(FSW_EROLE, -3, "the formation role is invalid (guid.h gd_init)")                           \
  X(FSW_ECOIL, -4, "a magnet or capture task's current is beyond the coil's limit")            \
  X(FSW_EPLAN, -5, "a task this cubesat cannot run (a port it lacks, a bad current or timeout)") \
  X(FSW_ESETUP, -6, "a module refused its parameters (orbit, navigation, transit, EHS control)") \
  X(FSW_ENOMEM, -7, "out of memory")                                                           \
  X(FSW_ESTALE, -8, "sample not newer than the last one stepped")                              \
  X(FSW_ECOUNT, -9, "a count out of range (vision targets, link statuses)")

typedef enum fsw_err {
#define FSW_ENUM_(name, val, str) name = (val),
  FSW_ERRNO_MAP(FSW_ENUM_)
#undef FSW_ENUM_
} fsw_err;

/* Text of a return code; "unknown fsw error" for anything else. */
const char *fsw_strerror(int err);

/* The cubesat's mode as broadcast: task-driven (idle .. release) or the
 * formation guidance's (guid.h gd_mode; release is also its undock). */
typedef enum fsw_mode {
  FSW_MODE_IDLE,       /* idle / holding the initial pose */
  FSW_MODE_GOTO,       /* a goto in force, arrived or not */
  FSW_MODE_FREE_DRIFT,
  FSW_MODE_CAPTURE,    /* a port capturing (guid: a dock capturing) */
  FSW_MODE_HOLD,       /* a port latched and compliant (guid: docks latched) */
  FSW_MODE_RELEASE,    /* a port releasing (guid: undocking) */
  FSW_MODE_TRANSIT,
  FSW_MODE_APPROACH,
  FSW_MODE_STATION,
  FSW_MODE_EXTEND,
  FSW_MODE_FAILED,
  FSW_MODE_KEEP,
  FSW_MODE_UNKNOWN     /* a partner's mode this build does not know */
} fsw_mode;

/* What the flight software is: the resolved scenario and which agent. */
typedef struct fsw_params {
  const scn_scenario *scn; /* outlives the state; every step gets the same */
  int32_t id;              /* this cubesat's agent id */
} fsw_params;

/* This agent's plan: its task list, or a formation role (no tasks then:
 * the guidance appends them). */
typedef struct fsw_plan {
  const tsk_task *tasks;   /* copied by fsw_init */
  size_t n_tasks;
  const gd_role *role;     /* NULL: no role */
  /* a re-plan's (Plan.revision ..; all zero / NULL: the first plan, members
   * and edges read from the scenario's slot and dock tasks) */
  int32_t revision;        /* 0 the first plan */
  int64_t effect_tick;     /* the tick it takes effect at (fsw_set_plan) */
  int structure_edges;     /* the formation's planned edges; <= 0 with no members: the scenario's */
  const int32_t *members;  /* agent ids holding a slot; NULL: the scenario's slot tasks */
  size_t n_members;
  const double (*member_slot_L)[3]; /* [m] LVLH each member's slot (NULL: the scenario's) */
} fsw_plan;

/* One Sensors sample (frames and units: idl/swarm.idl Sensors). */
typedef struct fsw_in {
  int64_t tick;                          /* control tick k, newer than the last stepped */
  int64_t t_ns;                          /* [ns] sim time */
  int dropped;                           /* 1: no measurement this tick (a drop fault): what
                                            follows is ignored; the step runs on the last
                                            sample's encoders, latches and proximity, truth
                                            navigation on its pose propagated (fsw_step) */
  double r_LVLH[3], v_LVLH[3];           /* [m], [m/s] truth (navigation: truth) */
  double q_LVLH_B[4];                    /* LVLH<-B */
  double omega_B[3];                     /* [rad/s] */
  double ehs_q3_rad[FSW_MAX_PORTS], ehs_q2_rad[FSW_MAX_PORTS], ehs_y_m[FSW_MAX_PORTS];
  double ehs_q3d_radps[FSW_MAX_PORTS], ehs_q2d_radps[FSW_MAX_PORTS], ehs_yd_mps[FSW_MAX_PORTS];
  int gnss_valid;                        /* the measured sensors (navigation: estimated) */
  int64_t gnss_t_ns;                     /* [ns] */
  double gnss_r_LVLH[3], gnss_v_LVLH[3]; /* [m], [m/s] */
  int gyro_valid;
  double gyro_B[3];                      /* [rad/s] */
  int star_valid;
  double star_q_LVLH_B[4];
  int n_vision;                          /* 0..NAV_MAX_VISION */
  nav_vision vision[NAV_MAX_VISION];
  int latched[FSW_MAX_PORTS];            /* latch switches */
  int32_t latch_peer[FSW_MAX_PORTS];     /* agent latched to, 0 none */
  int32_t latch_peer_port[FSW_MAX_PORTS]; /* its port, -1 none */
  double tip_dist_m[FSW_MAX_PORTS];      /* [m] proximity sensor, -1 none within 0.5 m */
  double wheel_h_B[3];                   /* [N m s] the wheels' momentum (tachometers) */
  int mag_valid;                         /* a magnetometer sample this tick */
  double mag_B_T[3];                     /* [T] magnetometer, body axes (Earth + magnets near) */
  double coil_i_A[FSW_MAX_PORTS];        /* [A] each coil's measured current */
} fsw_in;

/* A partner's status broadcast (idl/swarm.idl AgentStatus). */
typedef struct fsw_peer_status {
  int32_t agent;
  int64_t tick, t_ns;                    /* [ns] */
  fsw_mode mode;
  int nav_truth;                         /* its navigation passes truth through */
  double r_LVLH[3], v_LVLH[3];           /* [m], [m/s] its own-sensor estimate */
  double q_LVLH_B[4];
  double P_diag[12];                     /* all zero: no valid estimate (unless nav_truth) */
  double tip_LVLH[FSW_MAX_PORTS][3];     /* [m] */
  double wheel_h_B[3];                   /* [N m s] its wheels' momentum, its body axes */
  int32_t latched_mask;
  int joined;
  int32_t failed_port_mask;              /* bit p: its port p's end effector failed */
  int32_t lost_edge_mask;                /* bit p: the edge planned on its port p cannot be made */
  int32_t actuator_fault_mask;           /* FSW_ACT_* bits */
} fsw_peer_status;

/* One Link sample: the statuses of one tick (any order; own and unknown
 * ids are skipped). */
typedef struct fsw_link {
  int64_t tick;
  int n_status;
  const fsw_peer_status *status;
} fsw_link;

/* The actuator command of a tick. */
typedef struct fsw_command {
  double force_B[3];                     /* [N] within thrust_max_N per axis */
  double torque_B[3];                    /* [N m] within torque_max_Nm per axis */
  int32_t tasks_done;
  double ehs_f_y_N[FSW_MAX_PORTS], ehs_tau2_Nm[FSW_MAX_PORTS], ehs_tau3_Nm[FSW_MAX_PORTS];
  int ehs_braked[FSW_MAX_PORTS];         /* 1: the port's brakes hold its joints */
  double coil_i_A[FSW_MAX_PORTS];        /* [A] */
} fsw_command;

/* The status broadcast of a tick (idl/swarm.idl AgentStatus). */
typedef struct fsw_status {
  fsw_mode mode;
  int32_t task_index;                    /* the task behind the mode, -1 none */
  int32_t tasks_done;
  double r_est_LVLH[3], v_est_LVLH[3], q_est_LVLH_B[4]; /* own-sensor estimate; 0 when none */
  double pos_error_m, att_error_rad;     /* of the fused estimate to the reference */
  nav_mode nav;                          /* with nav_tier: AgentStatus.nav_tier */
  nav_tier nav_tier;                     /* estimated navigation's tier */
  double P_diag[12];
  int nav_valid;                         /* this step's estimate is valid (else the nav fields are 0) */
  double r_nav_LVLH[3], v_nav_LVLH[3];   /* the estimate control flies on (nav_estimate r, v) */
  double P_nav_diag[6];                  /* its variances (nav_estimate P_fused_diag) */
  double nav_range_m;                    /* nav_estimate range_m, -1 none */
  double tip_est_LVLH[FSW_MAX_PORTS][3]; /* [m] */
  double wheel_h_B[3];                   /* [N m s] the wheels' momentum (fsw_in's) */
  int32_t latched_mask;                  /* bit p: port p latched */
  int joined;                            /* part of the structure (guid.h) */
  int32_t failed_port_mask;              /* bit p: port p's end effector found failed
                                            (porthealth.h): its edge moves to p ^ 1 ... */
  int32_t lost_edge_mask;                /* ... unless bit p here: the edge planned on port p
                                            cannot be made (docs/guidance.md, "Port failover") */
  int32_t actuator_fault_mask;           /* FSW_ACT_* bits: the actuators found dead or stuck,
                                            and whether this cubesat cannot finish */
  int32_t plan_rev;                      /* the newest plan revision taken (fsw_set_plan) */
} fsw_status;

typedef enum fsw_event_kind {
  FSW_EV_TASK_STARTED,
  FSW_EV_TASK_DONE,
  FSW_EV_TASK_FAILED,
  FSW_EV_MODE_CHANGE,                    /* a guidance mode, dock state or port mode change,
                                            or the start of formation keeping */
  FSW_EV_PLAN,                           /* a transit planned or replanned */
  FSW_EV_NAV_TIER,                       /* estimated navigation changed its tier */
  FSW_EV_NAV_RESEED,                     /* a sensor the filter kept rejecting re-seeded it */
  FSW_EV_WHEEL_SAT_NEAR,                 /* a wheel's momentum beyond FSW_WHEEL_WARN of its
                                            capacity where nothing dumps it */
  FSW_EV_FDI_DETECTED,                   /* a navigation sensor failed its consistency test */
  FSW_EV_FDI_ISOLATED,                   /* ... and is no longer fused (what navigation falls
                                            back on) */
  FSW_EV_FDI_READMITTED,                 /* an isolated sensor consistent again, fused again */
  FSW_EV_PORT_FAILED,                    /* a port's end effector found dead or weak */
  FSW_EV_EDGE_UNMAKEABLE,                /* an edge whose port failed with no other port of its
                                            face: it cannot be made */
  FSW_EV_ACTUATOR_FAULT                  /* a thruster pair or wheel found dead or stuck (afd.h),
                                            and what the cubesat does about it */
} fsw_event_kind;

typedef struct fsw_event {
  fsw_event_kind kind;
  int port;                              /* EHS port, -1 none */
  int32_t peer;                          /* peer agent, 0 none */
  int peer_port;                         /* -1 none */
  int guidance;                          /* 1: the guidance mode changed from mode_from to mode_to */
  fsw_mode mode_from, mode_to;
  char detail[FSW_TEXT_LEN];
} fsw_event;

typedef struct fsw_out {
  fsw_command cmd;
  fsw_status status;
  int n_events;                          /* in the order they happened */
  fsw_event events[FSW_MAX_EVENTS];
  int n_diag;                            /* lines for the log: a navigation error (once per
                                            change), a guidance error, a refused action */
  char diag[FSW_MAX_DIAG][FSW_TEXT_LEN];
} fsw_out;

/* ---- state (caller-allocated; read only through the functions) ------- */

typedef struct fsw_status_rec {          /* a partner's status of one tick */
  int64_t tick;                          /* -1 empty */
  int64_t t_ns;
  int nav_ok;                            /* a valid estimate (a covariance, or truth) */
  double r[3], v[3], P_r[3], P_v[3], q[4];
  double P_att[3];                       /* [rad^2] its attitude error's variances (body axes) */
  double tip[FSW_MAX_PORTS][3];
  double h_B[3];                         /* [N m s] wheels' momentum, its body axes */
  fsw_mode mode;
  int joined;
  int32_t latched_mask;
  int32_t failed_port_mask, lost_edge_mask;
  int32_t act_mask;                      /* its actuator_fault_mask */
} fsw_status_rec;

typedef struct fsw_partner {
  int32_t id;
  int n_ports;                           /* its EHS ports (scenario) */
  double mass_kg;                        /* its folded mass (scenario) */
  fsw_status_rec ring[FSW_STATUS_RING];  /* by tick % FSW_STATUS_RING */
  int alive;                             /* in the newest Link (or none taken yet) */
  int has_slot;                          /* 1: the resolved scenario gives it a formation slot */
  double slot_L[3];                      /* [m] that slot's position, LVLH */
  fsw_status_rec last;                   /* its newest status ever taken (tick -1 none): a
                                            partner gone from the Link stays an obstacle,
                                            propagated (CW) from it (fsw__partner_last_known) */
} fsw_partner;

typedef struct fsw_state {
  int32_t id;
  size_t me;                             /* index of this agent in params.scn->agents */
  int n_ports;
  double dt_s;                           /* [s] the control period */
  double mass_kg;                        /* folded mass */
  double arm_B[FSW_MAX_PORTS][3];        /* [m] folded COM to each port's joint centre C */
  double box_C_B[FSW_MAX_PORTS][3];      /* [m] each port's C from the bus origin */
  ehs_geom geom;
  mag_coil_params coil;
  tsk_state tasks;
  nav_params np;
  nav_state ns;
  nav_sample nav_in;
  ctrl_params cp;
  ctrl_state cs;
  ctrl_meas ctrl_m;                      /* the bus controller's measurement of the last tick
                                            (the own and the partners' parts; for tests) */
  double ctrl_band_max_m;                /* [m] the band's cap it was given that tick */
  ehs_ctrl_params ep[FSW_MAX_PORTS][3];  /* per port, per J1 controller kind */
  ehs_ctrl_state es[FSW_MAX_PORTS][3];
  ehs_ctrl_comp_params cp_comp;
  ehs_ctrl_comp_state cs_comp[FSW_MAX_PORTS];
  tsk_port_mode port_mode[FSW_MAX_PORTS]; /* of the previous tick */
  struct {
    int64_t tick;                        /* -1 empty */
    double f_net_B[3];                   /* [N] net commanded bus force */
  } cmd_hist[4];                         /* by tick % 4 */
  /* actuator fault detection (afd.h; docs/physics.md, "Actuator fault detection") */
  afd_params ap;
  afd_state as;
  struct {
    int64_t tick;                        /* -1 empty */
    double force_B[3], torque_B[3];      /* [N], [N m] the command as sent */
    int thr_free;                        /* 1: nothing but the thrusters pushed the bus (every
                                            port braked, no coil on, no latch, no tip near) */
  } act_hist[4];                         /* by tick % 4 */
  int act_have_v;                        /* a velocity measured before (the thrusters' level) */
  int64_t act_v_t_ns;                    /* [ns] its time stamp */
  double act_v_prev[3];                  /* [m/s] LVLH that velocity */
  double act_cw[3];                      /* [m/s] LVLH the modelled gravity's velocity change since */
  double act_lvl[3];                     /* [m/s] body axes the thrusters' measured level */
  int act_free_prev;                     /* the last step's thruster test was not paused */
  double act_h_prev[3];                  /* [N m s] the last tachometer reading */
  int act_have_h;
  int32_t act_mask;                      /* FSW_ACT_* of this cubesat */
  double (*keep_dm)[3];                  /* [n_agents] [m] LVLH every member from the centre of
                                            mass when keeping began (from their broadcasts): a
                                            member out of thrust has its share taken over */
  double (*take_F)[3];                   /* [n_agents] [N] LVLH the shares taken over */
  int *keep_live;                        /* [n_agents] 1: that member's thrusters respond */
  /* partners (estimated navigation or a formation role) */
  int uses_link;
  int64_t link_tick;                     /* the newest Link taken, -1 none */
  int64_t link_self_tick;                /* the newest Link carrying the own status, -1 none */
  int64_t act_gap_tick;                  /* the last tick the world may not have applied our
                                            command (the own status missing from the Link) */
  fsw_partner *partners;
  size_t n_partners;
  nav_partner *nav_partners;
  /* formation role */
  int has_role;
  gd_role role;
  gd_params gp;
  gd_state gs;
  gd_meas gm;
  gd_out go;
  int structure_edges;                   /* docks of the whole scenario / 2 */
  tr_params trp;
  tr_state tr;
  int tr_ready;
  int transit_on;                        /* the transit's plan is the pose reference */
  int64_t transit_goto_end_ns;           /* [ns] no plan: the straight goto's end (0 none) */
  double transit_goal[6];
  long approach_task;                    /* tsk index of the approach goto, -1 none */
  long port_task[FSW_MAX_PORTS];         /* tsk index of guid's newest action per port */
  uint32_t port_seq[FSW_MAX_PORTS];
  int station_reached;
  gd_found found;                        /* the booms as found at a resume (gd_resume) */
  ph_params php;                         /* port health (porthealth.h) */
  ph_state phs;
  ph_out pho;                            /* its output of this tick */
  double mag_earth_L_T[3];               /* [T] the Earth field model (the scenario's
                                            sensors.magnetometer.earth_L_T) */
  double mag_pos_B_m[3];                 /* [m] the magnetometer in the bus (pos_B_m) */
  int resume_wait;                       /* resumed latched: no thrust until the estimate is good */
  int spare;                             /* a formation spare: no slot (yet), holds its pose */
  int32_t plan_rev;                      /* the newest revision taken */
  int32_t plan_rev_in_force;             /* the revision flown */
  int next_pending;                      /* a revision taken, not in force yet: */
  int64_t next_effect_tick;
  int next_has_role;
  gd_role next_role;
  int next_structure_edges;
  unsigned char *next_member;            /* [n_partners] 1: holds a slot in it */
  double (*next_slot_L)[3];              /* [n_partners] [m] LVLH its slot in it (a member) */
  ctrl_keep_params kp;
  int keep_on;
  double keep_ref[3];                    /* [m] LVLH the structure's COM reference */
  double keep_d[3];                      /* [m] LVLH this bus from the COM when keeping began */
  fsw_status_rec own;                    /* the own broadcast of the last tick, as partners
                                            have it (the dumping's common inputs) */
  double (*dump_r)[3];                   /* [n_agents] the members' positions for the dumping */
  double (*dump_F)[3];                   /* [n_agents] their dumping forces */
  double dump_F_L[3];                    /* [N] LVLH the own dumping force of this tick */
  int wheel_warned;                      /* wheel_saturation_near said, not re-armed */
  int32_t latched_mask;
  int32_t anchor_mask;                   /* the latches the attitude anchor was taken with */
  double anchor_q[4];
  tsk_refs last_ref;
  int have_ref;
  int last_nav_err;
  nav_tier tier_announced;               /* the tier of the last nav_tier event (GNSS at start) */
  int stepped;
  int64_t first_tick;                    /* the tick of the first sample (> 0: a restart) */
  int64_t last_tick;
  fsw_in held;                           /* the last sample with measurements (for a dropped one) */
  int have_held;
  char why[FSW_TEXT_LEN];                /* detail of fsw_init's error */
} fsw_state;

/* Everything from the scenario and the plan (the state need not be
 * zeroed).  0, or FSW_EINVAL, FSW_EAGENT, FSW_EROLE, FSW_ECOIL, FSW_EPLAN,
 * FSW_ESETUP, FSW_ENOMEM with fsw_why() telling which; fsw_fini is safe
 * after either. */
int fsw_init(fsw_state *s, const fsw_params *p, const fsw_plan *plan);
/* A newer plan revision (plan->revision above the newest taken), in force
 * from the first step of a tick >= plan->effect_tick: the role it gives
 * (none, for a cubesat left without a slot: it holds its station at the
 * slot it had, its docks dropped; a spare holds its pose) replaces the role
 * in force in place, each dock kept on the same port with the same partner
 * port keeping its state (docs/guidance.md, A new plan mid-run).  The
 * status carries plan->revision from now on (its acknowledgement).  Only
 * an agent of a formation (a role or a spare) takes one, and a plan of a
 * formation carries no other tasks.  0, or FSW_EINVAL, FSW_ESTALE (not
 * newer), FSW_EROLE (the role refused, fsw_why), FSW_EPLAN (tasks in it). */
int fsw_set_plan(fsw_state *s, const fsw_params *p, const fsw_plan *plan);
/* The newest plan revision taken (0 the first). */
int32_t fsw_plan_revision(const fsw_state *s);
/* One line on the last fsw_init error ("" none). */
const char *fsw_why(const fsw_state *s);
/* 1 when the partners' statuses are used (estimated navigation or a
 * formation role): the caller then feeds every Link sample. */
int fsw_uses_link(const fsw_state *s);
/* The tick of the newest Link taken, -1 none. */
int64_t fsw_link_tick(const fsw_state *s);
/* A Link sample.  1 taken, 0 not newer than the newest taken (ignored),
 * FSW_EINVAL, FSW_ECOUNT. */
int fsw_take_link(fsw_state *s, const fsw_params *p, const fsw_link *link);
/* One control tick.  0, or FSW_EINVAL, FSW_ESTALE (in->tick not newer),
 * FSW_ECOUNT (n_vision) with out zeroed and the state unchanged.  A sensor
 * the navigation refuses (NaN, stale) is not an error: the command then
 * brakes every port and commands no thrust.  A dropped sample (in->dropped)
 * is the last sample with measurements again at this tick, without its
 * measured sensors (estimated navigation predicts), its truth pose (truth
 * navigation) propagated to this tick at that sample's velocity and body
 * rate; before any sample with measurements there is no estimate. */
int fsw_step(fsw_state *s, const fsw_params *p, const fsw_in *in, fsw_out *out);
void fsw_fini(fsw_state *s);

#ifdef __cplusplus
}
#endif
#endif
