/* record.h — the recorder: every Truth and Event sample of a run, kept in
 * memory (nothing is dropped: the topics are reliable keep-all) and written
 * as the telemetry CSVs (docs/outputs.md, "Telemetry"). */
#ifndef SD_RECORD_H
#define SD_RECORD_H

#include <stddef.h>
#include <stdint.h>

#include "scenario.h"
#include "swarm.h"

typedef struct rec_event {
  int64_t tick, t_ns;
  char *kind, *detail;
  int32_t agent, port, peer_agent, peer_port;
  int32_t mode_from, mode_to; /* a guidance mode change: MODE_* codes, else MODE_NONE;
                                 kept for the progress display, not written out */
  size_t seq;              /* arrival order, to keep a stable sort */
} rec_event;

/* One agent's navigation estimate of one tick (its AgentStatus). */
typedef struct rec_nav {
  int64_t tick, t_ns;
  int32_t agent;
  int32_t mode, tier;      /* MODE_*, NAV_* */
  double r[3], v[3];       /* [m], [m/s] the estimate control flies on (r_nav_LVLH, v_nav_LVLH) */
  double P[6];             /* [m^2, m^2/s^2] its variances (P_nav_diag) */
  double q[4];             /* attitude estimate LVLH<-B */
  double P_att[3];         /* [rad^2] attitude error variances (P_diag[6..8]) */
  double range_m;          /* [m] the tier's range, -1 none */
} rec_nav;

typedef struct recorder {
  swarm_Truth *truth;      /* all samples, sorted by (tick, agent) by rec_sort */
  size_t n_truth, cap_truth;
  rec_event *ev;           /* sorted by tick by rec_sort */
  size_t n_ev, cap_ev;
  rec_nav *nav;            /* sorted by (tick, agent) by rec_sort */
  size_t n_nav, cap_nav;
} recorder;

/* An estimate's error against the Truth of its tick: telemetry/nav.csv's
 * ex_m .. nees_pos and the summary's nav block compute it here. */
typedef struct rec_nav_err {
  double e[3];     /* [m] r - r_LVLH of the truth, LVLH */
  double pos_m;    /* [m] |e| */
  double att_rad;  /* [rad] att_error_angle(truth q_LVLH_B, q) */
  double nees_pos; /* 3-dof position NEES sum_k e_k^2 / P[k]; NAN unless P[0..2] are all > 0 (truth) */
} rec_nav_err;
void rec_nav_error(const rec_nav *n, const swarm_Truth *t, rec_nav_err *out);

int rec_add_truth(recorder *r, const swarm_Truth *t);
int rec_add_event(recorder *r, const swarm_Event *e);
/* An AgentStatus of a control tick; an agent's hello (tick < 0) and a tick
 * without a valid estimate (nav_valid 0) are skipped. */
int rec_add_status(recorder *r, const swarm_AgentStatus *m);
/* The Truth sample of (tick, agent), NULL if none (after rec_sort). */
const swarm_Truth *rec_truth_at(const recorder *r, int64_t tick, int32_t agent);
void rec_sort(recorder *r);
/* The newest Truth sample of `agent`, NULL if none (after rec_sort). */
const swarm_Truth *rec_last_truth(const recorder *r, int32_t agent);
/* First event of `kind` (after rec_sort), NULL if none. */
const rec_event *rec_find_event(const recorder *r, const char *kind);
/* The last tick the world ran: the newest Truth tick, or run_end's when
 * newer (unless the run failed at startup, when the world ran nothing of
 * that tick); -1 with neither.  After rec_sort. */
int64_t rec_end_tick(const recorder *r);
/* The (tick, agent) rows of Truth missing over ticks 0 .. rec_end_tick for
 * the agents of s: the world writes every body's Truth every tick whatever
 * happens to its agent, so anything but 0 is telemetry lost.  Counted from
 * the rows recorded (sorted by rec_sort), duplicates once. */
size_t rec_telemetry_gaps(const recorder *r, const scn_scenario *s);
/* telemetry/truth.csv, actuators.csv, ehs.csv (each agent's ports from
 * the scenario), events.csv, nav.csv under dir; 0 or -errno. */
int rec_write_csv(const recorder *r, const char *dir, const scn_scenario *s);
void rec_free(recorder *r);

#endif
