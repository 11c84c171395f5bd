/* tasks.h — the agent's task list (guidance for now): which task is in
 * force on each channel (the pose; each EHS port), its reference, and when
 * it is done.  No DDS here: the agent main converts Plan samples into
 * tsk_task and feeds estimates in.
 *
 * Channels: gotos drive the pose; EHS tasks drive the joints of their port.
 * On each channel the newest task whose start time has passed is in force;
 * it starts from the previous task's target on that channel (the initial
 * pose, or the folded EHS at J2 = J3 = 0), so the reference is a function of
 * the plan and sim time only and a restarted agent picks up the same one.
 * A task is done when its profile has ended and the targeted quantities are
 * within its tolerances; a task superseded by a newer one on its channel
 * counts as done (it handed over).  Without a task the pose channel holds
 * its start state; a port without a task has no reference (cur_port -1:
 * the agent brakes it, so a folded EHS is a rigid part of the bus).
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

typedef enum tsk_kind { TSK_GOTO = 0, TSK_EHS = 1 } tsk_kind;

typedef struct tsk_task {
  tsk_kind kind;
  int64_t t0_ns, T_ns;     /* start and duration [ns] */
  double tol_m, tol_rad;   /* done tolerances (position or extension; angles) */
  double pose[6];          /* goto target: x y z [m] LVLH, roll pitch yaw [rad] */
  traj_profile profile;    /* goto profile */
  int port;                /* ehs: port 0..3 */
  unsigned joints;         /* ehs: TSK_J2 | TSK_J3 | TSK_X targeted */
  double j2_rad, j3_rad, x_m; /* ehs targets */
  ehs_ctrl_kind ctrl;      /* ehs: J1 controller */
} tsk_task;

typedef struct tsk_state {
  tsk_task *task;          /* copies, in plan order */
  traj_params *tp;         /* per task: goto profile (pose channel) */
  double (*q0)[3];         /* per task: ehs start joints (q3, q2, x) */
  unsigned char *done;     /* per task */
  size_t n;
  traj_params hold;        /* pose reference before any goto */
  double q_init[3];        /* joints before any EHS task: 0, 0, x_folded */
  long cur_pose;           /* index of the goto in force, -1 none */
  long cur_port[TSK_MAX_PORTS];
  size_t n_done;
} tsk_state;

/* What happened this step (task indices). */
typedef struct tsk_events {
  int n_started, n_done;
  long started[8], done[8];
} tsk_events;

typedef struct tsk_meas {
  double r[3], q[4];                  /* pose estimate: LVLH position, attitude */
  double joint[TSK_MAX_PORTS][3];     /* measured q3, q2 [rad], x [m] per port */
  int n_ports;
} tsk_meas;

typedef struct tsk_refs {
  traj_ref pose;                      /* pose reference */
  ehs_ctrl_ref joint[TSK_MAX_PORTS];  /* joint references */
  ehs_ctrl_kind ctrl[TSK_MAX_PORTS];  /* controller of the task in force */
  long cur_pose;                      /* task in force on the pose, -1 none */
  long cur_port[TSK_MAX_PORTS];       /* task in force on each port, -1 none */
} tsk_refs;

/* Copies the tasks (in start order per channel); 0 or -1 (no memory, or a
 * task on a port >= n_ports). */
int tsk_init(tsk_state *s, const tsk_task *tasks, size_t n, const double pose0[6], int n_ports,
             double x_folded);
void tsk_fini(tsk_state *s);
void tsk_step(tsk_state *s, int64_t t_ns, const tsk_meas *m, tsk_refs *out, tsk_events *ev);

#ifdef __cplusplus
}
#endif
#endif
