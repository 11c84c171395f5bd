/* tasks.h — the agent's task list (guidance): which task is in force on
 * each channel (the pose; each EHS port's joints; each port's coil), its
 * reference, and when it is done or has failed (docs/guidance.md, "Tasks":
 * channels, profiles, the done/failed table, port modes, coil currents).
 * No DDS here: the agent main converts Plan samples into tsk_task and feeds
 * measurements in.
 *
 * On each channel the newest task whose start time has passed is in force
 * (ties: the later one in the plan).  A goto or an ehs task starts from the
 * previous task's target on its channel (the initial pose, or the folded
 * EHS at J2 = J3 = 0; capture and release leave that chain alone), so its
 * reference is a function of the plan and sim time only and a restarted
 * agent picks up the same one.  Each task ends once, done or failed, with
 * one event; a superseded goto or ehs task is done (a hand-over), a
 * superseded capture or release has failed; a failed task is never counted
 * in n_done.
 *
 * Port joints (tsk_port_mode): braked without a task, TRACK for an ehs task,
 * CAPTURE or RELEASE while one is in force, then HOLD while the port is
 * latched, else braked; CAPTURE, HOLD and RELEASE are compliant (ehs_ctrl.h,
 * compliant mode).  The port coil current (Command.coil_i_A) follows the
 * coil channel's task; after a release it keeps cancelling until no foreign
 * tip is within release_clear_m.
 */
#ifndef SD_TASKS_H
#define SD_TASKS_H

#include <stddef.h>
#include <stdint.h>

#include "ehs_ctrl.h"
#include "traj.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TSK_MAX_PORTS 4
#define TSK_J2 1u /* tsk_task.joints bits */
#define TSK_J3 2u
#define TSK_X 4u
#define TSK_MAX_EVENTS 8 /* per step and kind; more are not reported (never in practice) */

/* Task kinds (the agent codec maps Task.kind). */
typedef enum tsk_kind {
  TSK_GOTO = 0,
  TSK_EHS = 1,
  TSK_MAGNET = 2,
  TSK_CAPTURE = 3,
  TSK_RELEASE = 4
} tsk_kind;

typedef struct tsk_task {
  tsk_kind kind;
  int64_t t0_ns, T_ns;     /* start and duration [ns] (goto, ehs) */
  double tol_m, tol_rad;   /* done tolerances (position or extension; angles) */
  double pose[6];          /* goto target: x y z [m] LVLH, roll pitch yaw [rad] */
  traj_profile profile;    /* goto profile */
  int port;                /* ehs, magnet, capture, release: port 0..3 */
  unsigned joints;         /* ehs: TSK_J2 | TSK_J3 | TSK_X targeted */
  double j2_rad, j3_rad, x_m; /* ehs targets */
  ehs_ctrl_kind ctrl;      /* ehs: J1 controller */
  int32_t partner;         /* capture: partner agent id, 0 = any */
  int partner_port;        /* capture: the partner's port, -1 = any */
  double current_A;        /* magnet, capture: coil current [A] (finite; the agent checks i_max) */
  int64_t timeout_ns;      /* capture, release: [ns] after t0 the task fails, 0 = never */
} tsk_task;

typedef struct tsk_params {
  int n_ports;             /* EHS ports of the cubesat, 0..4 */
  double x_folded_m;       /* [m] folded extension (ehs_x_folded), the joints' start */
  double coil_cancel_A;    /* [A] release current: mag_coil_cancel_current_A of the coil
                              (-1.274 A for mag_coil_default) */
  double release_clear_m;  /* [m] 0.10: after a release the coil keeps cancelling until the
                              proximity sensor reads no foreign tip within this distance (two
                              permanent magnets pull 3.8 mN at 10 cm, 61 mN at 5 cm) */
} tsk_params;

/* The documented defaults for the given cubesat and coil. */
void tsk_default_params(tsk_params *p, int n_ports, double x_folded_m, double coil_cancel_A);

typedef enum tsk_status { TSK_PENDING = 0, TSK_DONE = 1, TSK_FAILED = 2 } tsk_status;

typedef enum tsk_port_mode {
  TSK_PORT_BRAKED = 0,     /* joints braked */
  TSK_PORT_TRACK = 1,      /* an ehs task: position control of joint[k] */
  TSK_PORT_CAPTURE = 2,    /* compliant: a capture in force, not yet latched */
  TSK_PORT_HOLD = 3,       /* compliant: latched after a capture or release ended */
  TSK_PORT_RELEASE = 4     /* compliant: a release in force, still latched */
} tsk_port_mode;

typedef struct tsk_state {
  tsk_params p;
  tsk_task *task;          /* copies, in plan order */
  traj_params *tp;         /* per task: goto profile (pose channel) */
  double (*q0)[3];         /* per task: joint chain at its start (q3, q2, x) */
  unsigned char *status;   /* per task: tsk_status */
  unsigned char *cleared;  /* per release task: the tip was clear after it was done */
  size_t n;
  traj_params hold;        /* pose reference before any goto */
  double q_init[3];        /* joints before any EHS task: 0, 0, x_folded */
  long cur_pose;           /* index of the goto in force, -1 none */
  long cur_port[TSK_MAX_PORTS]; /* ehs / capture / release in force per port, -1 none */
  long cur_coil[TSK_MAX_PORTS]; /* magnet / capture / release in force per port, -1 none */
  size_t n_done, n_failed;
} tsk_state;

/* What happened this step (task indices). */
typedef struct tsk_events {
  int n_started, n_done, n_failed;
  long started[TSK_MAX_EVENTS], done[TSK_MAX_EVENTS], failed[TSK_MAX_EVENTS];
} tsk_events;

typedef struct tsk_meas {
  double r[3], q[4];                  /* pose estimate: LVLH position, attitude */
  double joint[TSK_MAX_PORTS][3];     /* measured q3, q2 [rad], x [m] per port */
  int n_ports;
  /* latch switches and proximity (Sensors), per port */
  int latched[TSK_MAX_PORTS];         /* nonzero: the end effector is latched */
  int32_t latch_peer[TSK_MAX_PORTS];  /* agent id latched to (0 none) */
  int latch_peer_port[TSK_MAX_PORTS]; /* its port (-1 none) */
  double tip_dist_m[TSK_MAX_PORTS];   /* [m] nearest foreign tip, -1 none within 0.5 m */
} tsk_meas;

typedef struct tsk_refs {
  traj_ref pose;                      /* pose reference */
  ehs_ctrl_ref joint[TSK_MAX_PORTS];  /* joint references (TRACK; else the chain at rest) */
  ehs_ctrl_kind ctrl[TSK_MAX_PORTS];  /* controller of the ehs task in force */
  tsk_port_mode port_mode[TSK_MAX_PORTS];
  double coil_A[TSK_MAX_PORTS];       /* [A] coil current command */
  long cur_pose;                      /* task in force on the pose, -1 none */
  long cur_port[TSK_MAX_PORTS];       /* task in force on each port's joints, -1 none */
  long cur_coil[TSK_MAX_PORTS];       /* task in force on each port's coil, -1 none */
} tsk_refs;

/* Copies the tasks; 0 or -1 (no memory, bad params, an unknown kind, a
 * task on a port >= n_ports, a non-finite current, a negative timeout). */
int tsk_init(tsk_state *s, const tsk_params *p, const tsk_task *tasks, size_t n, const double pose0[6]);
/* Append one task (the guidance's, guid.h) after those of the plan: its
 * t0_ns must not be before any listed task's start (plan order is start
 * order).  A goto starts from start_pose (x y z [m] LVLH, roll pitch yaw
 * [rad]; required for a goto, ignored otherwise: the guidance knows where
 * the pose is, e.g. at the end of a planner-flown transit); an ehs task
 * from where the port's last ehs task ends (else the folded chain).
 * Returns the new task's index, or -1 (bad task, out of order, no memory:
 * the list is unchanged).  Allocates: a planning call, not one per tick. */
int tsk_append(tsk_state *s, const tsk_task *t, const double start_pose[6]);
void tsk_fini(tsk_state *s);
void tsk_step(tsk_state *s, int64_t t_ns, const tsk_meas *m, tsk_refs *out, tsk_events *ev);

#ifdef __cplusplus
}
#endif
#endif
