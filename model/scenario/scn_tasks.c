/* scn_tasks.c — the scenario's `tasks:` section (scn__tasks.h): each
 * action's keys, defaults and ranges, and the cross checks against the
 * agents (ports, partners, polarity, order in time). */
#include "scn__tasks.h"
#include "scn__names.h"

#include "ehs_geom.h"
#include "magnet.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Slack [m] on the EHS stroke ends: ehs_geom.c solves them from eq. 1, so the
 * documented 5.026 m and 0.19 m may come back a few ulps inside. */
#define SCN_EHS_STROKE_SLACK_M 1e-9

static void goto_defaults(scn_goto *g) {
  memset(g, 0, sizeof *g);
  g->profile = SCN_PROFILE_TRAPEZOIDAL;
  g->tolerance_m = 0.05;
  g->tolerance_rad = 0.01;
}

static void ehs_defaults(scn_ehs *e) {
  memset(e, 0, sizeof *e);
  e->has_j2 = e->has_j3 = e->has_extend = false;
  e->controller = SCN_EHS_GAIN_SCHEDULED;
  e->tolerance_m = 0.02;
  e->tolerance_deg = 0.5;
}

static void capture_defaults(scn_capture *c) {
  memset(c, 0, sizeof *c);
  c->partner_port = -1;
  c->current_A = 0.0;
  c->timeout_s = SCN_CAPTURE_TIMEOUT_S;
}

static void release_defaults(scn_release *r) {
  memset(r, 0, sizeof *r);
  r->timeout_s = SCN_RELEASE_TIMEOUT_S;
}

/* The default coil's limits (magnet.h): the one definition of the coil. */
static double coil_i_max_A(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  return cp.i_max_A;
}

static double coil_cancel_current_A(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  return mag_coil_cancel_current_A(&cp);
}

/* +1 (+x face), -1 (-x face), 0 for no such port. */
static int port_polarity(int port) {
  int pol = 0;
  return mag_port_polarity(port, &pol) == MAG_OK ? pol : 0;
}

static scn_err parse_goto(scn_yaml *c, const yaml_node_t *n, const char *path, scn_goto *g) {
  static const char *const keys[] = {"pose", "duration_s", "profile", "tolerance_m", "tolerance_rad"};
  static const scn_yaml_keyset ks = {keys, 5, 5};
  static const char *const profiles[] = {"trapezoidal", "triangular"};
  yaml_node_t *v[5];
  char kp[SCN_YAML_PATH_LEN];
  goto_defaults(g);
  TRY(scn_yaml_keys(c, n, path, "a mapping {pose, duration_s, ...}", &ks, v));
  SUB(kp, path, "pose");
  if (v[0] != NULL) TRY(scn_yaml_vec(c, v[0], kp, 6, g->pose));
  SUB(kp, path, "duration_s");
  if (v[1] != NULL) TRY(scn_yaml_num(c, v[1], kp, SCN_YAML_POS, &g->duration_s));
  SUB(kp, path, "profile");
  if (v[2] != NULL) {
    int p = 0;
    TRY(scn_yaml_enum(c, v[2], kp, profiles, 2, &p));
    g->profile = p == 1 ? SCN_PROFILE_TRIANGULAR : SCN_PROFILE_TRAPEZOIDAL;
  }
  SUB(kp, path, "tolerance_m");
  if (v[3] != NULL) TRY(scn_yaml_num(c, v[3], kp, SCN_YAML_POS, &g->tolerance_m));
  SUB(kp, path, "tolerance_rad");
  if (v[4] != NULL) TRY(scn_yaml_num(c, v[4], kp, SCN_YAML_POS, &g->tolerance_rad));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "pose");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "duration_s");
  return SCN_OK;
}

/* A joint angle target [deg] within +-limit. */
static scn_err get_joint_deg(scn_yaml *c, const yaml_node_t *n, const char *path, double limit, double *out) {
  char got[SCN_YAML_GOT_LEN];
  TRY(scn_yaml_num(c, n, path, SCN_YAML_ANY, out));
  if (fabs(*out) > limit)
    return FAIL(c, n, path, "expected a number from %g to %g, got %s", -limit, limit, GOT(n, got));
  return SCN_OK;
}

/* *port_node: the node of `port`, for the cross check against the agent's
 * ehs_ports once the agents are known. */
static scn_err parse_ehs(scn_yaml *c, const yaml_node_t *n, const char *path, scn_ehs *e,
                         const yaml_node_t **port_node) {
  static const char *const keys[] = {"port",       "j2_deg",     "j3_deg",      "extend_m",
                                     "duration_s", "controller", "tolerance_m", "tolerance_deg"};
  static const scn_yaml_keyset ks = {keys, 8, 8};
  yaml_node_t *v[8];
  char kp[SCN_YAML_PATH_LEN];
  char got[SCN_YAML_GOT_LEN];
  uint64_t u = 0;
  ehs_defaults(e);
  TRY(scn_yaml_keys(c, n, path, "a mapping {port, j2_deg, j3_deg, extend_m, duration_s, ...}", &ks, v));
  SUB(kp, path, "port");
  if (v[0] != NULL) {
    TRY(scn_yaml_uint(c, v[0], kp, 0, VEH_MAX_EHS_PORTS - 1, "a port from 0 to 3", &u));
    e->port = (int)u;
  }
  SUB(kp, path, "j2_deg");
  if (v[1] != NULL) {
    TRY(get_joint_deg(c, v[1], kp, EHS_J2_LIMIT_DEG, &e->j2_deg));
    e->has_j2 = true;
  }
  SUB(kp, path, "j3_deg");
  if (v[2] != NULL) {
    TRY(get_joint_deg(c, v[2], kp, EHS_J3_LIMIT_DEG, &e->j3_deg));
    e->has_j3 = true;
  }
  SUB(kp, path, "extend_m");
  if (v[3] != NULL) {
    ehs_geom g;
    ehs_geom_default(&g);
    const double reach = ehs_reach(&g), folded = ehs_x_folded(&g);
    TRY(scn_yaml_num(c, v[3], kp, SCN_YAML_ANY, &e->extend_m));
    if (e->extend_m > reach + SCN_EHS_STROKE_SLACK_M)
      return FAIL(c, v[3], kp, "expected at most the reach %g m, got %s", reach, GOT(v[3], got));
    if (e->extend_m < folded - SCN_EHS_STROKE_SLACK_M)
      return FAIL(c, v[3], kp, "expected at least the folded extension %g m, got %s", folded, GOT(v[3], got));
    e->has_extend = true;
  }
  SUB(kp, path, "duration_s");
  if (v[4] != NULL) TRY(scn_yaml_num(c, v[4], kp, SCN_YAML_POS, &e->duration_s));
  SUB(kp, path, "controller");
  if (v[5] != NULL) {
    int k = 0;
    TRY(scn_yaml_enum(c, v[5], kp, scn_ehs_ctrl_names, 3, &k));
    e->controller = scn_ehs_ctrl_kinds[k];
  }
  SUB(kp, path, "tolerance_m");
  if (v[6] != NULL) TRY(scn_yaml_num(c, v[6], kp, SCN_YAML_POS, &e->tolerance_m));
  SUB(kp, path, "tolerance_deg");
  if (v[7] != NULL) TRY(scn_yaml_num(c, v[7], kp, SCN_YAML_POS, &e->tolerance_deg));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "port");
  if (v[4] == NULL) return scn_yaml_missing(c, n, path, "duration_s");
  if (!e->has_j2 && !e->has_j3 && !e->has_extend)
    return FAIL(c, n, path, "expected at least one joint target (j2_deg, j3_deg or extend_m)");
  *port_node = v[0];
  return SCN_OK;
}

static scn_err get_port(scn_yaml *c, const yaml_node_t *n, const char *path, int *port) {
  uint64_t u = 0;
  TRY(scn_yaml_uint(c, n, path, 0, VEH_MAX_EHS_PORTS - 1, "a port from 0 to 3", &u));
  *port = (int)u;
  return SCN_OK;
}

/* A timeout [s]: > 0, within the range of sim time. */
static scn_err get_timeout(scn_yaml *c, const yaml_node_t *n, const char *path, double *out) {
  char got[SCN_YAML_GOT_LEN];
  TRY(scn_yaml_num(c, n, path, SCN_YAML_POS, out));
  if (*out > SCN_MAX_DURATION_S)
    return FAIL(c, n, path, "expected a number > 0 and <= %.0f, got %s", SCN_MAX_DURATION_S, GOT(n, got));
  return SCN_OK;
}

static scn_err parse_magnet(scn_yaml *c, const yaml_node_t *n, const char *path, scn_magnet *mg,
                            scn_tasks_nodes *tn) {
  static const char *const keys[] = {"port", "current_A"};
  static const scn_yaml_keyset ks = {keys, 2, 2};
  yaml_node_t *v[2];
  char kp[SCN_YAML_PATH_LEN];
  char got[SCN_YAML_GOT_LEN];
  memset(mg, 0, sizeof *mg);
  TRY(scn_yaml_keys(c, n, path, "a mapping {port, current_A}", &ks, v));
  SUB(kp, path, "port");
  if (v[0] != NULL) TRY(get_port(c, v[0], kp, &mg->port));
  SUB(kp, path, "current_A");
  if (v[1] != NULL) {
    TRY(scn_yaml_num(c, v[1], kp, SCN_YAML_ANY, &mg->current_A));
    if (fabs(mg->current_A) > coil_i_max_A())
      return FAIL(c, v[1], kp, "expected a current from %g to %g A (the coil's i_max), got %s",
                  -coil_i_max_A(), coil_i_max_A(), GOT(v[1], got));
  }
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "port");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "current_A");
  tn->port = v[0];
  return SCN_OK;
}

static scn_err parse_capture(scn_yaml *c, const yaml_node_t *n, const char *path, scn_capture *cp,
                             scn_tasks_nodes *tn) {
  static const char *const keys[] = {"port", "partner", "partner_port", "current_A", "timeout_s"};
  static const scn_yaml_keyset ks = {keys, 5, 5};
  yaml_node_t *v[5];
  char kp[SCN_YAML_PATH_LEN];
  char got[SCN_YAML_GOT_LEN];
  uint64_t u = 0;
  capture_defaults(cp);
  TRY(scn_yaml_keys(c, n, path, "a mapping {port, partner, partner_port, current_A, timeout_s}", &ks, v));
  SUB(kp, path, "port");
  if (v[0] != NULL) TRY(get_port(c, v[0], kp, &cp->port));
  SUB(kp, path, "partner");
  if (v[1] != NULL) {
    TRY(scn_yaml_uint(c, v[1], kp, 1, INT32_MAX, "an agent id (a positive integer)", &u));
    cp->partner = (int32_t)u;
  }
  SUB(kp, path, "partner_port");
  if (v[2] != NULL) TRY(get_port(c, v[2], kp, &cp->partner_port));
  SUB(kp, path, "current_A");
  if (v[3] != NULL) {
    /* Above the cancel current the tip's moment keeps the sign that makes
     * the gendered pair attract (magnet.h). */
    const double cancel = coil_cancel_current_A();
    TRY(scn_yaml_num(c, v[3], kp, SCN_YAML_ANY, &cp->current_A));
    if (!(cp->current_A > cancel) || cp->current_A > coil_i_max_A())
      return FAIL(c, v[3], kp,
                  "expected a current above the cancel current %.5g A (which leaves no magnet to "
                  "capture with) and at most %g A (the coil's i_max), got %s",
                  cancel, coil_i_max_A(), GOT(v[3], got));
  }
  SUB(kp, path, "timeout_s");
  if (v[4] != NULL) TRY(get_timeout(c, v[4], kp, &cp->timeout_s));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "port");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "partner");
  tn->port = v[0];
  tn->partner = v[1];
  tn->partner_port = v[2];
  return SCN_OK;
}

static scn_err parse_release(scn_yaml *c, const yaml_node_t *n, const char *path, scn_release *rl,
                             scn_tasks_nodes *tn) {
  static const char *const keys[] = {"port", "timeout_s"};
  static const scn_yaml_keyset ks = {keys, 2, 2};
  yaml_node_t *v[2];
  char kp[SCN_YAML_PATH_LEN];
  release_defaults(rl);
  TRY(scn_yaml_keys(c, n, path, "a mapping {port, timeout_s}", &ks, v));
  SUB(kp, path, "port");
  if (v[0] != NULL) TRY(get_port(c, v[0], kp, &rl->port));
  SUB(kp, path, "timeout_s");
  if (v[1] != NULL) TRY(get_timeout(c, v[1], kp, &rl->timeout_s));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "port");
  tn->port = v[0];
  return SCN_OK;
}

static scn_err parse_slot(scn_yaml *c, const yaml_node_t *n, const char *path, scn_slot *sl) {
  static const char *const keys[] = {"pose", "transit_s", "approach_m", "approach_dir", "root", "keep", "undock_t"};
  static const scn_yaml_keyset ks = {keys, 7, 7};
  yaml_node_t *v[7];
  char kp[SCN_YAML_PATH_LEN];
  memset(sl, 0, sizeof *sl);
  sl->approach_m = 3.0;
  sl->approach_dir[0] = 1.0;
  sl->undock_t_s = -1.0;
  TRY(scn_yaml_keys(c, n, path,
                    "a mapping {pose, transit_s, approach_m, approach_dir, root, keep, undock_t}", &ks, v));
  SUB(kp, path, "pose");
  if (v[0] != NULL) TRY(scn_yaml_vec(c, v[0], kp, 6, sl->pose));
  SUB(kp, path, "transit_s");
  if (v[1] != NULL) TRY(get_timeout(c, v[1], kp, &sl->transit_s));
  SUB(kp, path, "approach_m");
  if (v[2] != NULL) TRY(scn_yaml_num(c, v[2], kp, SCN_YAML_NONNEG, &sl->approach_m));
  SUB(kp, path, "approach_dir");
  if (v[3] != NULL) {
    TRY(scn_yaml_vec(c, v[3], kp, 3, sl->approach_dir));
    const double l = sqrt(sl->approach_dir[0] * sl->approach_dir[0] + sl->approach_dir[1] * sl->approach_dir[1] +
                          sl->approach_dir[2] * sl->approach_dir[2]);
    if (fabs(l - 1.0) > 1e-6) return FAIL(c, v[3], kp, "expected a unit vector, got one of length %.9g", l);
  }
  SUB(kp, path, "root");
  if (v[4] != NULL) TRY(scn_yaml_bool(c, v[4], kp, &sl->root));
  SUB(kp, path, "keep");
  if (v[5] != NULL) TRY(scn_yaml_bool(c, v[5], kp, &sl->keep));
  SUB(kp, path, "undock_t");
  if (v[6] != NULL) TRY(scn_yaml_num(c, v[6], kp, SCN_YAML_NONNEG, &sl->undock_t_s));
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "pose");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "transit_s");
  return SCN_OK;
}

static scn_err parse_dock(scn_yaml *c, const yaml_node_t *n, const char *path, scn_dock *d, scn_tasks_nodes *tn) {
  static const char *const keys[] = {"port",     "partner",  "partner_port", "type",     "j2_deg",
                                     "extend_m", "deploy_s", "timeout_s",    "current_A"};
  static const scn_yaml_keyset ks = {keys, 9, 9};
  yaml_node_t *v[9];
  char kp[SCN_YAML_PATH_LEN];
  char got[SCN_YAML_GOT_LEN];
  uint64_t u = 0;
  memset(d, 0, sizeof *d);
  d->timeout_s = SCN_CAPTURE_TIMEOUT_S;
  TRY(scn_yaml_keys(c, n, path,
                    "a mapping {port, partner, partner_port, type, j2_deg, extend_m, deploy_s, ...}", &ks, v));
  SUB(kp, path, "port");
  if (v[0] != NULL) TRY(get_port(c, v[0], kp, &d->port));
  SUB(kp, path, "partner");
  if (v[1] != NULL) {
    TRY(scn_yaml_uint(c, v[1], kp, 1, INT32_MAX, "an agent id (a positive integer)", &u));
    d->partner = (int32_t)u;
  }
  SUB(kp, path, "partner_port");
  if (v[2] != NULL) TRY(get_port(c, v[2], kp, &d->partner_port));
  SUB(kp, path, "type");
  if (v[3] != NULL) {
    int k = 0;
    TRY(scn_yaml_enum(c, v[3], kp, scn_dock_type_names, 3, &k));
    d->type = (scn_dock_type)k;
  }
  SUB(kp, path, "j2_deg");
  if (v[4] != NULL) TRY(get_joint_deg(c, v[4], kp, EHS_J2_LIMIT_DEG, &d->j2_deg));
  SUB(kp, path, "extend_m");
  if (v[5] != NULL) {
    ehs_geom g;
    ehs_geom_default(&g);
    const double reach = ehs_reach(&g), folded = ehs_x_folded(&g);
    TRY(scn_yaml_num(c, v[5], kp, SCN_YAML_ANY, &d->extend_m));
    if (d->extend_m > reach + SCN_EHS_STROKE_SLACK_M || d->extend_m < folded - SCN_EHS_STROKE_SLACK_M)
      return FAIL(c, v[5], kp, "expected an extension from the folded %g m to the reach %g m, got %s", folded,
                  reach, GOT(v[5], got));
  }
  SUB(kp, path, "deploy_s");
  if (v[6] != NULL) TRY(get_timeout(c, v[6], kp, &d->deploy_s));
  SUB(kp, path, "timeout_s");
  if (v[7] != NULL) TRY(get_timeout(c, v[7], kp, &d->timeout_s));
  SUB(kp, path, "current_A");
  if (v[8] != NULL) {
    const double cancel = coil_cancel_current_A();
    TRY(scn_yaml_num(c, v[8], kp, SCN_YAML_ANY, &d->current_A));
    if (!(d->current_A > cancel) || d->current_A > coil_i_max_A())
      return FAIL(c, v[8], kp, "expected a current above the cancel current %.5g A and at most %g A, got %s",
                  cancel, coil_i_max_A(), GOT(v[8], got));
  }
  if (v[0] == NULL) return scn_yaml_missing(c, n, path, "port");
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "partner");
  if (v[2] == NULL) return scn_yaml_missing(c, n, path, "partner_port");
  if (v[3] == NULL) return scn_yaml_missing(c, n, path, "type");
  if (v[5] == NULL) return scn_yaml_missing(c, n, path, "extend_m");
  if (v[6] == NULL) return scn_yaml_missing(c, n, path, "deploy_s");
  tn->port = v[0];
  tn->partner = v[1];
  tn->partner_port = v[2];
  return SCN_OK;
}

#define SCN_ACTIONS "goto, ehs, magnet, capture, release, slot or dock"

static scn_err parse_task(scn_yaml *c, const yaml_node_t *n, const char *path, scn_task *tk, scn_tasks_nodes *tn) {
  static const char *const keys[] = {"t", "agent", "goto", "ehs", "magnet", "capture", "release", "slot", "dock"};
  static const scn_yaml_keyset ks = {keys, 9, 9};
  static const scn_task_kind kinds[] = {SCN_TASK_GOTO,    SCN_TASK_EHS,     SCN_TASK_MAGNET, SCN_TASK_CAPTURE,
                                        SCN_TASK_RELEASE, SCN_TASK_SLOT, SCN_TASK_DOCK};
  yaml_node_t *v[9];
  char kp[SCN_YAML_PATH_LEN];
  uint64_t u = 0;
  memset(tk, 0, sizeof *tk);
  memset(tn, 0, sizeof *tn);
  tk->kind = SCN_TASK_GOTO;
  goto_defaults(&tk->go);
  ehs_defaults(&tk->ehs);
  capture_defaults(&tk->cap);
  release_defaults(&tk->rel);
  TRY(scn_yaml_keys(c, n, path,
                    "a mapping {t, agent, goto | ehs | magnet | capture | release | slot | dock}", &ks, v));
  SUB(kp, path, "t");
  if (v[0] != NULL) TRY(scn_yaml_num(c, v[0], kp, SCN_YAML_NONNEG, &tk->t_s));
  SUB(kp, path, "agent");
  if (v[1] != NULL) {
    TRY(scn_yaml_uint(c, v[1], kp, 1, INT32_MAX, "an agent id (a positive integer)", &u));
    tk->agent = (int32_t)u;
  }
  SUB(kp, path, "goto");
  if (v[2] != NULL) TRY(parse_goto(c, v[2], kp, &tk->go));
  SUB(kp, path, "ehs");
  if (v[3] != NULL) TRY(parse_ehs(c, v[3], kp, &tk->ehs, &tn->port));
  SUB(kp, path, "magnet");
  if (v[4] != NULL) TRY(parse_magnet(c, v[4], kp, &tk->mag, tn));
  SUB(kp, path, "capture");
  if (v[5] != NULL) TRY(parse_capture(c, v[5], kp, &tk->cap, tn));
  SUB(kp, path, "release");
  if (v[6] != NULL) TRY(parse_release(c, v[6], kp, &tk->rel, tn));
  SUB(kp, path, "slot");
  if (v[7] != NULL) TRY(parse_slot(c, v[7], kp, &tk->slot));
  SUB(kp, path, "dock");
  if (v[8] != NULL) TRY(parse_dock(c, v[8], kp, &tk->dock, tn));
  if (v[1] == NULL) return scn_yaml_missing(c, n, path, "agent");
  size_t n_actions = 0;
  char given[64];
  size_t off = 0;
  given[0] = '\0';
  for (size_t i = 2; i < 9; i++)
    if (v[i] != NULL) {
      int w = snprintf(given + off, sizeof given - off, "%s%s", n_actions ? ", " : "", keys[i]);
      if (w > 0 && (size_t)w < sizeof given - off) off += (size_t)w;
      n_actions++;
      tk->kind = kinds[i - 2];
      tn->action = keys[i];
    }
  if (n_actions == 0) return FAIL(c, n, path, "expected one action key (" SCN_ACTIONS ")");
  if (n_actions > 1)
    return FAIL(c, n, path, "expected one action key (" SCN_ACTIONS "), got %zu (%s)", n_actions, given);
  tn->agent = v[1];
  tn->t = v[0] != NULL ? v[0] : n;
  return SCN_OK;
}

/* The port of a task that has one, else -1. */
static int task_port(const scn_task *t) {
  switch (t->kind) {
  case SCN_TASK_EHS: return t->ehs.port;
  case SCN_TASK_MAGNET: return t->mag.port;
  case SCN_TASK_CAPTURE: return t->cap.port;
  case SCN_TASK_RELEASE: return t->rel.port;
  case SCN_TASK_DOCK: return t->dock.port;
  case SCN_TASK_GOTO:
  case SCN_TASK_SLOT: break;
  }
  return -1;
}

scn_err scn_bad_port(scn_yaml *c, const yaml_node_t *node, const char *kp, const scn_agent *a, int port) {
  if (a->ehs_ports == 0)
    return FAIL(c, node, kp, "expected a port of agent %d (it has ehs_ports: 0, no EHS), got %d", (int)a->id,
                port);
  return FAIL(c, node, kp, "expected a port of agent %d (0..%d, it has ehs_ports: %d), got %d", (int)a->id,
              a->ehs_ports - 1, a->ehs_ports, port);
}

/* Capture and dock cross checks (action "capture" or "dock"): the partner
 * is another agent, its port exists, and the two tips are of opposite
 * polarity (they attract). */
static scn_err check_partner(scn_yaml *c, const scn_scenario *s, const scn_task *t, const scn_tasks_nodes *tn,
                             const char *ip, const char *action, int port, int32_t partner, int partner_port) {
  char kp[SCN_YAML_PATH_LEN], ap[SCN_YAML_PATH_LEN];
  const scn_agent *b = scn_find_agent(s, partner);
  SUB(ap, ip, action);
  SUB(kp, ap, "partner");
  if (partner == t->agent)
    return FAIL(c, tn->partner, kp, "expected the id of another agent (not the task's own agent %d), got %d",
                (int)t->agent, (int)partner);
  if (b == NULL) return FAIL(c, tn->partner, kp, "expected the id of an agent in agents, got %d", (int)partner);
  const int pol = port_polarity(port);
  if (partner_port >= 0) {
    SUB(kp, ap, "partner_port");
    if (partner_port >= b->ehs_ports) return scn_bad_port(c, tn->partner_port, kp, b, partner_port);
    if (port_polarity(partner_port) == pol)
      return FAIL(c, tn->partner_port, kp,
                  "expected a port of opposite polarity to port %d (ports 0, 1 attract ports 2, 3; "
                  "like ports repel), got %d",
                  port, partner_port);
    return SCN_OK;
  }
  for (int q = 0; q < b->ehs_ports; q++)
    if (port_polarity(q) != pol) return SCN_OK;
  return FAIL(c, tn->partner, kp,
              "expected an agent with a port of opposite polarity to port %d (ports 0, 1 attract ports "
              "2, 3; agent %d has ehs_ports: %d), got %d",
              port, (int)b->id, b->ehs_ports, (int)partner);
}

/* ---- the section --------------------------------------------------------- */

scn_err scn_tasks_parse(scn_yaml *c, const yaml_node_t *tn, scn_scenario *s, scn_tasks_nodes **nodes) {
  char got[SCN_YAML_GOT_LEN];
  scn_err r = SCN_OK;
  *nodes = NULL;
  if (tn->type != YAML_SEQUENCE_NODE)
    return FAIL(c, tn, "tasks", "expected a sequence of tasks, got %s", GOT(tn, got));
  size_t count = scn_yaml_seq_len(tn);
  if (count > 0) {
    s->tasks = calloc(count, sizeof *s->tasks);
    *nodes = calloc(count, sizeof **nodes);
    if (s->tasks == NULL || *nodes == NULL) return SCN_ENOMEM;
    s->n_tasks = count;
  }
  for (size_t i = 0; i < count && r == SCN_OK; i++) {
    yaml_node_t *e = scn_yaml_node(c, tn->data.sequence.items.start[i]);
    char ip[SCN_YAML_PATH_LEN];
    scn_yaml_path_index(ip, "tasks", i);
    if (e == NULL)
      r = FAIL(c, tn, ip, "malformed sequence");
    else
      r = parse_task(c, e, ip, &s->tasks[i], &(*nodes)[i]);
  }
  return r;
}

scn_err scn_tasks_check(scn_yaml *c, const scn_scenario *s, const scn_tasks_nodes *nodes) {
  scn_err r = SCN_OK;
  for (size_t i = 0; i < s->n_tasks; i++) {
    char kp[SCN_YAML_PATH_LEN], ip[SCN_YAML_PATH_LEN];
    scn_yaml_path_index(ip, "tasks", i);
    const scn_agent *a = scn_find_agent(s, s->tasks[i].agent);
    if (a == NULL) {
      SUB(kp, ip, "agent");
      return FAIL(c, nodes[i].agent, kp, "expected the id of an agent in agents, got %d", (int)s->tasks[i].agent);
    }
    const int port = task_port(&s->tasks[i]);
    if (port >= a->ehs_ports) {
      char ap[SCN_YAML_PATH_LEN];
      SUB(ap, ip, nodes[i].action);
      SUB(kp, ap, "port");
      return scn_bad_port(c, nodes[i].port, kp, a, port);
    }
    const scn_task *ti = &s->tasks[i];
    if (ti->kind == SCN_TASK_CAPTURE &&
        (r = check_partner(c, s, ti, &nodes[i], ip, "capture", ti->cap.port, ti->cap.partner,
                           ti->cap.partner_port)) != SCN_OK)
      return r;
    if (ti->kind == SCN_TASK_DOCK &&
        (r = check_partner(c, s, ti, &nodes[i], ip, "dock", ti->dock.port, ti->dock.partner,
                           ti->dock.partner_port)) != SCN_OK)
      return r;
    /* Per agent, tasks start in order: compare with its previous task. */
    for (size_t j = i; j-- > 0;)
      if (s->tasks[j].agent == s->tasks[i].agent) {
        if (s->tasks[i].t_s < s->tasks[j].t_s) {
          SUB(kp, ip, "t");
          return FAIL(c, nodes[i].t, kp,
                      "expected t >= %.17g (tasks[%zu], the previous task of agent %d), got %.17g",
                      s->tasks[j].t_s, j, (int)s->tasks[i].agent, s->tasks[i].t_s);
        }
        break;
      }
  }
  return SCN_OK;
}
