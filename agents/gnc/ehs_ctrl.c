/* ehs_ctrl.c — joint control of one EHS port (ehs_ctrl.h; docs/physics.md,
 * "EHS joint control", has the loop margins and the MPC's weights).
 *
 * Plant (ehs_ctrl.h): m_x xdd = F_y / (dx/dy) - c_y (dy/dx)^2 xd, x = x(y)
 * (paper eq. 1).  In the bar coordinate the same plant has the mass
 * m_y = m_x (dx/dy)^2, which grows from 15 kg at y_min to 6.8e5 kg at y_max
 * (|dx/dy| 5 ... 1058): a fixed-gain loop on y has a bandwidth that varies
 * by a factor ~200 along the stroke.  Hence:
 *
 * EHS_CTRL_PID (baseline, "cannot cope"): PID on e_y = y(x_ref) - y with
 *   fixed gains for m_y at mid bar stroke y_mid = (y_min + y_max)/2
 *   (kp = m_y wn^2, kd = 2 zeta wn m_y, ki = m_y wn^3 / 10), no Jacobian, no
 *   feed-forward.  Near the folded end the loop is ~60x slower than designed,
 *   near y_min ~3.5x faster.
 * EHS_CTRL_GAIN_SCHEDULED: feedback linearisation through eq. 1's Jacobian,
 *   F_x = m_x (xdd_ref + 2 zeta wn (xd_ref - xd) + wn^2 (x_ref - x)) + c_x xd,
 *   F_y = F_x dx/dy at the measured y; x, xd from y, yd by eq. 1.  The loop
 *   seen by the error is then the double integrator with the PD above,
 *   whatever the stroke position (wn = 0.5 rad/s, zeta = 0.8: ~63 deg of
 *   phase margin with one tick of latency).  pid.h does the clamp with the
 *   bar limit mapped to the extension, |F_x| <= F_y,max / |dx/dy|.
 * EHS_CTRL_MPC: ehs_mpc.h, the QP in the drive acceleration z_j = b_j u_j,
 *   b_j = 1/(m_x dx/dy): b_0 at the measured y (the input acts now, as in the
 *   gain-scheduled law), b_j (j >= 1) at y(x_ref_j) along the reference.
 *   The weights make the unconstrained MPC the LQR with the poles of the
 *   gain-scheduled law, so the horizon only has to be long enough to see
 *   the constraints coming (1.5 s by default).
 * J2, J3: PID on the angle, gains per unit of inertia scaled each tick by
 *   I_j2(x) (I_j3(x, q2)) at the measured state, feed-forward
 *   I qdd_ref + c_q qd_ref: the error dynamics are s^2 + 2 zeta wn s + wn^2
 *   (plus the slow integral) at any extension, with the same margins.
 */
#include "ehs_ctrl.h"

#include <assert.h>
#include <math.h>
#include <stddef.h>

#include "ehs_mpc.h"
#include "traj.h"

/* EHS folded box (Table I, 122.51 x 444.54 x 200 mm): the cross-section
 * about x_M, for the small J3 inertia of housing and head. */

const char *ehs_ctrl_strerror(int r) {
  switch (r) {
    case EHS_CTRL_OK:
      return "ok";
#define EHS_CTRL_STR_(name, value, text) \
  case name:                             \
    return text;
      EHS_CTRL_ERRNO_MAP(EHS_CTRL_STR_)
#undef EHS_CTRL_STR_
    default:
      return "unknown error";
  }
}

static double ehs_clamp(double v, double lim) { return v > lim ? lim : (v < -lim ? -lim : v); }

/* A revolute joint: PID on the angle with gains per unit inertia scaled by
 * the inertia estimate I, feed-forward I qdd_ref + c qd_ref (friction). */
static double joint_pid(pid_state *st, const pid_params *per_unit, double I, double tau_max, double c,
                        double q_ref, double qd_ref, double qdd_ref, double q, double qd, double dt) {
  pid_params pp = *per_unit;
  pp.kp *= I;
  pp.ki *= I;
  pp.kd *= I;
  pp.u_max = fmin(pp.u_max, tau_max);
  return pid_step(st, &pp, q_ref - q, qd_ref - qd, I * qdd_ref + c * qd_ref, dt);
}

/* The extension's mass and the joint inertias live with the geometry
 * (ehs_geom.h); these keep the controller's names. */
double ehs_ctrl_x_mass(const ehs_geom *g, int segments) { return ehs_x_mass_k(g, segments); }

double ehs_ctrl_j2_inertia(const ehs_geom *g, double x) { return ehs_j2_inertia(g, x); }

double ehs_ctrl_j3_inertia(const ehs_geom *g, double x, double q2) { return ehs_j3_inertia(g, x, q2); }

void ehs_ctrl_ref_eval(const ehs_ctrl_task *task, int64_t t_ns, ehs_ctrl_ref *out) {
  double s, sd, sdd;
  traj_profile_eval((traj_profile)task->profile, task->t0_ns, task->T_ns, t_ns, &s, &sd, &sdd);
  const double d3 = task->q3_1 - task->q3_0, d2 = task->q2_1 - task->q2_0, dx = task->x_1 - task->x_0;
  out->q3 = task->q3_0 + s * d3;
  out->q2 = task->q2_0 + s * d2;
  out->x = task->x_0 + s * dx;
  out->q3d = sd * d3;
  out->q2d = sd * d2;
  out->xd = sd * dx;
  out->q3dd = sdd * d3;
  out->q2dd = sdd * d2;
  out->xdd = sdd * dx;
}

void ehs_ctrl_default_params(ehs_ctrl_params *p, const ehs_geom *g, ehs_ctrl_kind kind,
                             double f_y_max_N, double tau_max_Nm, double control_hz) {
  p->geom = *g;
  p->kind = kind;
  p->f_y_max_N = f_y_max_N;
  p->tau_max_Nm = tau_max_Nm;
  p->control_hz = control_hz;
  p->segments = EHS_SEGMENTS;
  p->c_y = 0.01;
  p->c_q = 0.01;

  /* x loop: wn = 0.5 rad/s, zeta = 0.8 (margins: docs/physics.md, "EHS joint control"). */
  p->wn_x = 0.5;
  p->zeta_x = 0.8;
  const double wn = p->wn_x, z = p->zeta_x;

  /* Baseline PID on y, fixed gains for the bar-coordinate mass at mid bar
   * stroke (about 187 kg for the default geometry). */
  const double y_mid = 0.5 * (g->y_min + g->y_max);
  const double dxdy_mid = ehs_dxdy(g, y_mid);
  const double m_y = ehs_ctrl_x_mass(g, p->segments) * dxdy_mid * dxdy_mid;
  p->j1_pid.kp = m_y * wn * wn;
  p->j1_pid.kd = 2.0 * z * wn * m_y;
  p->j1_pid.ki = m_y * wn * wn * wn / 10.0;
  p->j1_pid.i_max = 0.25 * f_y_max_N;
  p->j1_pid.u_max = f_y_max_N;

  /* J2/J3: gains PER UNIT OF INERTIA (kp [1/s^2], ki [1/s^3], kd [1/s]),
   * multiplied by the inertia estimate every tick; i_max, u_max in N m. */
  const double wq = 0.5, zq = 0.8;
  p->j2.kp = wq * wq;
  p->j2.kd = 2.0 * zq * wq;
  p->j2.ki = wq * wq * wq / 10.0;
  p->j2.i_max = 0.25 * tau_max_Nm;
  p->j2.u_max = tau_max_Nm;
  p->j3 = p->j2;

  /* MPC: 1.5 s horizon, LQR-equivalent weights (docs/physics.md, "EHS joint control"). */
  int h = (int)ceil(1.5 * control_hz - 1e-9);
  if (h < 1) h = 1;
  if (h > EHS_CTRL_MPC_MAX_HORIZON) h = EHS_CTRL_MPC_MAX_HORIZON;
  p->mpc_horizon = h;
  p->mpc_iterations = 50;
  p->mpc_w_a = 1.0;
  p->mpc_w_x = wn * wn * wn * wn;
  p->mpc_w_v = fmax(0.0, wn * wn * (4.0 * z * z - 2.0));
}

static int ehs_params_ok(const ehs_ctrl_params *p) {
  const ehs_geom *g = &p->geom;
  if (!(p->f_y_max_N > 0.0) || !(p->tau_max_Nm > 0.0) || !(p->control_hz > 0.0)) return 0;
  if (!isfinite(p->f_y_max_N) || !isfinite(p->tau_max_Nm) || !isfinite(p->control_hz)) return 0;
  if (p->segments < 1 || g->N < 0 || !(g->L_L > 0.0)) return 0;
  if (!(g->y_min > 0.0 && g->y_min < g->y_max && g->y_max < g->L_L)) return 0;
  if (!(p->wn_x > 0.0) || !(p->zeta_x > 0.0)) return 0;
  if (!(p->j1_pid.u_max > 0.0) || !(p->j1_pid.i_max >= 0.0)) return 0;
  if (!(p->j2.u_max > 0.0) || !(p->j2.i_max >= 0.0)) return 0;
  if (!(p->j3.u_max > 0.0) || !(p->j3.i_max >= 0.0)) return 0;
  if (p->kind != EHS_CTRL_PID && p->kind != EHS_CTRL_GAIN_SCHEDULED && p->kind != EHS_CTRL_MPC)
    return 0;
  return 1;
}

int ehs_ctrl_init(ehs_ctrl_state *s, const ehs_ctrl_params *p) {
  if (s == NULL || p == NULL) return EHS_CTRL_EINVAL;
  s->mpc = NULL;
  pid_reset(&s->j1);
  pid_reset(&s->j2);
  pid_reset(&s->j3);
  if (!ehs_params_ok(p)) return EHS_CTRL_EINVAL;
  if (p->kind != EHS_CTRL_MPC) return EHS_CTRL_OK;

  if (p->mpc_horizon > EHS_CTRL_MPC_MAX_HORIZON ||
      (double)p->mpc_horizon < p->control_hz * (1.0 - 1e-9))
    return EHS_CTRL_EHORIZON;
  const double wa = p->mpc_w_a, k1 = sqrt(p->mpc_w_x / wa);
  const double k2 = sqrt(2.0 * k1 + p->mpc_w_v / wa);
  ehs_mpc_config cfg = {
      .horizon = p->mpc_horizon,
      .iterations = p->mpc_iterations,
      .dt = 1.0 / p->control_hz,
      .w_x = p->mpc_w_x,
      .w_v = p->mpc_w_v,
      .w_a = wa,
      .p_xx = wa * k1 * k2,
      .p_xv = wa * k1,
      .p_vv = wa * k2,
  };
  ehs_mpc *m = NULL;
  const int r = ehs_mpc_create(&m, &cfg);
  if (r == EHS_MPC_ENOMEM) return EHS_CTRL_ENOMEM;
  if (r != EHS_MPC_OK) return r == EHS_MPC_EINVAL ? EHS_CTRL_EINVAL : EHS_CTRL_EMPC;
  s->mpc = m;
  return EHS_CTRL_OK;
}

void ehs_ctrl_reset(ehs_ctrl_state *s) {
  pid_reset(&s->j1);
  pid_reset(&s->j2);
  pid_reset(&s->j3);
  if (s->mpc != NULL) ehs_mpc_reset((ehs_mpc *)s->mpc);
}

void ehs_ctrl_fini(ehs_ctrl_state *s) {
  if (s == NULL) return;
  ehs_mpc_destroy((ehs_mpc *)s->mpc);
  s->mpc = NULL;
}

static int ehs_ref_ok(const ehs_ctrl_ref *r) {
  return isfinite(r->q3) && isfinite(r->q2) && isfinite(r->x) && isfinite(r->q3d) &&
         isfinite(r->q2d) && isfinite(r->xd) && isfinite(r->q3dd) && isfinite(r->q2dd) &&
         isfinite(r->xdd);
}

/* Reference of the extension tau seconds ahead of r at constant
 * acceleration, the velocity held at zero once it would reverse. */
static void ehs_extrapolate(const ehs_ctrl_ref *r, double tau, double *x, double *xd, double *xdd) {
  double t = tau, a = r->xdd;
  if (r->xd * a < 0.0) {
    const double t_stop = -r->xd / a;
    if (t > t_stop) {
      *x = r->x + r->xd * t_stop + 0.5 * a * t_stop * t_stop;
      *xd = 0.0;
      *xdd = 0.0;
      return;
    }
  }
  *x = r->x + r->xd * t + 0.5 * a * t * t;
  *xd = r->xd + a * t;
  *xdd = a;
}

static double ehs_clamp_range(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* The MPC's bar force; preview == NULL: extrapolate from ref. */
static int ehs_j1_mpc(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *ref,
                      const ehs_ctrl_ref *preview, int n_preview, double x, double xd, double dxdy,
                      double *f_y, double *cost) {
  const ehs_geom *g = &p->geom;
  ehs_mpc *mpc = (ehs_mpc *)s->mpc;
  const int H = p->mpc_horizon;
  /* params must be the ones given to init (the workspace's horizon) */
  if (mpc == NULL || ehs_mpc_horizon(mpc) != H || H > EHS_CTRL_MPC_MAX_HORIZON)
    return EHS_CTRL_EINVAL;
  const double m_x = ehs_ctrl_x_mass(g, p->segments);
  const double x_lo = ehs_x_folded(g), x_hi = ehs_reach(g);
  const double h = 1.0 / p->control_hz;
  double xr[EHS_CTRL_MPC_MAX_HORIZON], vr[EHS_CTRL_MPC_MAX_HORIZON];
  double ar[EHS_CTRL_MPC_MAX_HORIZON], dd[EHS_CTRL_MPC_MAX_HORIZON], bb[EHS_CTRL_MPC_MAX_HORIZON];
  for (int j = 0; j <= H; j++) {
    double rx, rv, ra;
    if (preview != NULL) {
      const ehs_ctrl_ref *r = &preview[j < n_preview ? j : n_preview - 1];
      if (!ehs_ref_ok(r)) return EHS_CTRL_EREF;
      rx = r->x;
      rv = r->xd;
      ra = r->xdd;
    } else {
      ehs_extrapolate(ref, j * h, &rx, &rv, &ra);
    }
    rx = ehs_clamp_range(rx, x_lo, x_hi);
    if (j >= 1) {
      xr[j - 1] = rx;
      vr[j - 1] = rv;
    }
    if (j < H) {
      double yj = 0.0, dj = dxdy;
      if (j >= 1) {
        const int ok = ehs_y_of_x(g, rx, &yj);
        assert(ok == 0);
        (void)ok;
        dj = ehs_dxdy(g, yj);
      }
      ar[j] = ra;
      bb[j] = 1.0 / (m_x * dj);
      dd[j] = -p->c_y / (dj * dj) * rv / m_x; /* friction at the reference speed */
    }
  }
  const ehs_mpc_problem pb = {
      .x0 = x, .v0 = xd, .x_ref = xr, .v_ref = vr, .a_ref = ar, .d = dd, .b = bb,
      .u_max = p->f_y_max_N};
  ehs_mpc_result res;
  if (ehs_mpc_solve(mpc, &pb, &res) != EHS_MPC_OK) return EHS_CTRL_EMPC;
  *f_y = res.u0;
  *cost = res.cost;
  return EHS_CTRL_OK;
}

static int ehs_ctrl_core(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *ref,
                         const ehs_ctrl_ref *preview, int n_preview, const ehs_ctrl_meas *m,
                         double dt, ehs_ctrl_out *out) {
  out->f_y_N = 0.0;
  out->tau2_Nm = 0.0;
  out->tau3_Nm = 0.0;
  out->mpc_cost = 0.0;
  if (s == NULL || p == NULL || ref == NULL || m == NULL) return EHS_CTRL_EINVAL;
  if (!(dt > 0.0) || !isfinite(dt)) return EHS_CTRL_EDT;
  if (p->kind == EHS_CTRL_MPC) {
    if (s->mpc == NULL) return EHS_CTRL_EINVAL;
    if (fabs(dt * p->control_hz - 1.0) > 0.01) return EHS_CTRL_EDT;
  }
  const ehs_geom *g = &p->geom;
  if (!isfinite(m->q3) || !isfinite(m->q2) || !isfinite(m->y) || !isfinite(m->q3d) ||
      !isfinite(m->q2d) || !isfinite(m->yd) || !(m->y > 0.0) || !(m->y < g->L_L))
    return EHS_CTRL_EMEAS;
  if (!ehs_ref_ok(ref)) return EHS_CTRL_EREF;

  /* Extension state from the bar encoder (eq. 1 and its Jacobian). */
  const double x = ehs_x_of_y(g, m->y);
  const double dxdy = ehs_dxdy(g, m->y);
  const double xd = dxdy * m->yd;
  const double m_x = ehs_ctrl_x_mass(g, p->segments);
  const double x_ref = ehs_clamp_range(ref->x, ehs_x_folded(g), ehs_reach(g));
  const double fy_max = p->f_y_max_N;

  double f_y = 0.0, cost = 0.0;
  switch (p->kind) {
    case EHS_CTRL_PID: {
      double y_ref = 0.0;
      const int ok = ehs_y_of_x(g, x_ref, &y_ref);
      assert(ok == 0);
      (void)ok;
      const double yd_ref = ref->xd / ehs_dxdy(g, y_ref);
      pid_params pp = p->j1_pid;
      pp.u_max = fmin(pp.u_max, fy_max);
      f_y = pid_step(&s->j1, &pp, y_ref - m->y, yd_ref - m->yd, 0.0, dt);
      break;
    }
    case EHS_CTRL_GAIN_SCHEDULED: {
      const double wn = p->wn_x, z = p->zeta_x;
      const pid_params pp = {.kp = m_x * wn * wn,
                             .ki = 0.0,
                             .kd = 2.0 * z * wn * m_x,
                             .i_max = 0.0,
                             .u_max = fy_max / fabs(dxdy)};
      const double ff = m_x * ref->xdd + p->c_y / (dxdy * dxdy) * xd;
      const double f_x = pid_step(&s->j1, &pp, x_ref - x, ref->xd - xd, ff, dt);
      f_y = f_x * dxdy;
      break;
    }
    case EHS_CTRL_MPC: {
      const int r = ehs_j1_mpc(s, p, ref, preview, n_preview, x, xd, dxdy, &f_y, &cost);
      if (r != EHS_CTRL_OK) return r;
      break;
    }
  }

  /* J2, J3: gains per unit inertia scaled by the estimate (header). */
  const double tau_max = p->tau_max_Nm;
  const double tau2 = joint_pid(&s->j2, &p->j2, ehs_j2_inertia_k(g, x, p->segments), tau_max, p->c_q,
                                ref->q2, ref->q2d, ref->q2dd, m->q2, m->q2d, dt);
  const double tau3 = joint_pid(&s->j3, &p->j3, ehs_j3_inertia_k(g, x, m->q2, p->segments), tau_max,
                                p->c_q, ref->q3, ref->q3d, ref->q3dd, m->q3, m->q3d, dt);

  out->f_y_N = ehs_clamp(f_y, fy_max);
  out->tau2_Nm = ehs_clamp(tau2, tau_max);
  out->tau3_Nm = ehs_clamp(tau3, tau_max);
  out->mpc_cost = cost;
  assert(isfinite(out->f_y_N) && isfinite(out->tau2_Nm) && isfinite(out->tau3_Nm));
  return EHS_CTRL_OK;
}

int ehs_ctrl_step(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *ref,
                  const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out) {
  if (out == NULL) return EHS_CTRL_EINVAL;
  return ehs_ctrl_core(s, p, ref, NULL, 0, m, dt, out);
}

int ehs_ctrl_step_preview(ehs_ctrl_state *s, const ehs_ctrl_params *p, const ehs_ctrl_ref *preview,
                          int n_preview, const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out) {
  if (out == NULL) return EHS_CTRL_EINVAL;
  if (preview == NULL || n_preview < 1) {
    out->f_y_N = out->tau2_Nm = out->tau3_Nm = out->mpc_cost = 0.0;
    return EHS_CTRL_EINVAL;
  }
  return ehs_ctrl_core(s, p, &preview[0], preview, n_preview, m, dt, out);
}

/* ---- compliant mode (ehs_ctrl.h) ------------------------------------------
 *
 * The numbers behind the defaults (default geometry, EHS_SEGMENTS = 1,
 * 10 Hz):
 *   m_x = m_links/4 + m_tip = 0.61 kg, so c_x = (10/4) 0.61 = 1.53 N s/m;
 *   creep speed without a magnet in reach f_pre / c_x = 0.02 / 1.53 =
 *   1.3 cm/s.
 *   Damping with one tick of latency: the command of tick k acts over tick
 *   k+1, v_{k+1} = v_k - (c dt / m) v_{k-1}; z^2 - z + a = 0 has |z| < 1 for
 *   a < 1 and a double root z = 1/2 at a = 1/4 (without latency z = 3/4).
 *   The stiffness adds wn_q^2 dt^2 = 4e-4 to that: negligible.
 *   J2 at x = 2 m: I = 2.09 kg m^2, k = 0.084 N m/rad, c = 5.2 N m s/rad;
 *   the tip, L = 1.9 m from the axis, sees k / L^2 = 0.023 N/m (-> 0.61
 *   wn_q^2 = 0.024 N/m far out): 1.2 mN for 5 cm against the magnets'
 *   61 mN at 5 cm.  The static deflection under the magnets' full capped
 *   pull (1 N at the tip, 1.9 N m, beyond tau_max) would be large: the
 *   tip follows the magnets, which is the point.
 *   Preload: F_y = 0.02 dx/dy = -0.10 N at full reach, -1.1 N at 2 m,
 *   -5.5 N at 0.5 m, beyond 20 N within ~0.2 m of folded (clamped).
 *   Damping through the Jacobian: c_x xd dx/dy, e.g. 21 N at x = 0.5 m and
 *   5 cm/s: saturated near folded, where compliance is not used. */

void ehs_ctrl_comp_default_params(ehs_ctrl_comp_params *p, const ehs_geom *g, double f_y_max_N,
                                  double tau_max_Nm, double control_hz) {
  p->geom = *g;
  p->segments = EHS_SEGMENTS;
  p->f_y_max_N = f_y_max_N;
  p->tau_max_Nm = tau_max_Nm;
  p->preload_x_N = 0.02;
  p->c_x_Nspm = 0.25 * control_hz * ehs_x_mass_k(g, p->segments);
  p->wn_q_radps = 0.2;
  p->d_q_per_s = 0.25 * control_hz;
  p->hold_inertia_kgm2 = 0.3;
  p->k_x_hold_Npm = 1.0;
  p->x_hold_rate_mps = 0.005;
}

int ehs_ctrl_comp_params_validate(const ehs_ctrl_comp_params *p) {
  if (p == NULL) return EHS_CTRL_EINVAL;
  const ehs_geom *g = &p->geom;
  const double v[] = {p->f_y_max_N, p->tau_max_Nm, p->preload_x_N, p->c_x_Nspm, p->wn_q_radps,
                      p->d_q_per_s, p->hold_inertia_kgm2, p->k_x_hold_Npm, p->x_hold_rate_mps, g->L_L, g->y_min, g->y_max};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
    if (!isfinite(v[i])) return EHS_CTRL_EINVAL;
  if (!(p->f_y_max_N > 0.0) || !(p->tau_max_Nm > 0.0)) return EHS_CTRL_EINVAL;
  if (p->preload_x_N < 0.0 || p->c_x_Nspm < 0.0 || p->wn_q_radps < 0.0 || p->d_q_per_s < 0.0 ||
      !(p->hold_inertia_kgm2 > 0.0) || p->k_x_hold_Npm < 0.0 || p->x_hold_rate_mps < 0.0)
    return EHS_CTRL_EINVAL;
  if (p->segments < 1 || g->N < 0 || !(g->L_L > 0.0)) return EHS_CTRL_EINVAL;
  if (!(g->y_min > 0.0 && g->y_min < g->y_max && g->y_max < g->L_L)) return EHS_CTRL_EINVAL;
  return EHS_CTRL_OK;
}

void ehs_ctrl_comp_reset(ehs_ctrl_comp_state *s) {
  s->anchored = 0;
  s->q3_anchor_rad = 0.0;
  s->q2_anchor_rad = 0.0;
  s->latched = 0;
  s->x_held = 0;
  s->x_hold_m = 0.0;
  s->x_hold_target_m = NAN;
}

int ehs_ctrl_comp_init(ehs_ctrl_comp_state *s, const ehs_ctrl_comp_params *p) {
  if (s == NULL) return EHS_CTRL_EINVAL;
  ehs_ctrl_comp_reset(s);
  return ehs_ctrl_comp_params_validate(p);
}

int ehs_ctrl_comp_step(ehs_ctrl_comp_state *s, const ehs_ctrl_comp_params *p,
                       const ehs_ctrl_meas *m, double dt, ehs_ctrl_out *out) {
  if (out == NULL) return EHS_CTRL_EINVAL;
  out->f_y_N = out->tau2_Nm = out->tau3_Nm = out->mpc_cost = 0.0;
  if (s == NULL || m == NULL || ehs_ctrl_comp_params_validate(p) != EHS_CTRL_OK) return EHS_CTRL_EINVAL;
  if (!(dt > 0.0) || !isfinite(dt)) return EHS_CTRL_EDT;
  const ehs_geom *g = &p->geom;
  if (!isfinite(m->q3) || !isfinite(m->q2) || !isfinite(m->y) || !isfinite(m->q3d) ||
      !isfinite(m->q2d) || !isfinite(m->yd) || !(m->y > 0.0) || !(m->y < g->L_L))
    return EHS_CTRL_EMEAS;
  if (!s->anchored) {
    s->anchored = 1;
    s->q3_anchor_rad = m->q3;
    s->q2_anchor_rad = m->q2;
  }
  /* J1: force control on x, mapped to the bar by eq. 1's Jacobian. */
  const double dxdy = ehs_dxdy(g, m->y);
  const double x = ehs_x_of_y(g, m->y), xd = dxdy * m->yd;
  /* latched: no preload (it would only push the two buses apart), but a
   * spring about the hold anchor, which holds the edge's length against
   * the buses' position loops (header): taken at the latch's extension,
   * then carried toward the target at a bounded speed */
  if (!s->latched) s->x_held = 0;
  if (s->latched && !s->x_held) {
    s->x_held = 1;
    s->x_hold_m = x;
  }
  if (s->latched && isfinite(s->x_hold_target_m)) {
    /* the target within the boom's travel: beyond it (a dock's extend_m
     * near the reach plus the standoff) the spring would push all the hold */
    const double target = fmin(fmax(s->x_hold_target_m, ehs_x_folded(g)), ehs_reach(g));
    const double to_go = target - s->x_hold_m, step = p->x_hold_rate_mps * dt;
    s->x_hold_m += fabs(to_go) <= step ? to_go : copysign(step, to_go);
  }
  const double f_x = s->latched ? -p->k_x_hold_Npm * (x - s->x_hold_m) - p->c_x_Nspm * xd
                                : p->preload_x_N - p->c_x_Nspm * xd;
  /* J2, J3: impedance per unit inertia about the anchor. */
  double I2 = ehs_j2_inertia_k(g, x, p->segments);
  double I3 = ehs_j3_inertia_k(g, x, m->q2, p->segments);
  if (s->latched) { /* the joint turns the bus, not the held boom (header) */
    I2 = fmin(I2, p->hold_inertia_kgm2);
    I3 = fmin(I3, p->hold_inertia_kgm2);
  }
  const double k = p->wn_q_radps * p->wn_q_radps, d = p->d_q_per_s;
  const double tau2 = -I2 * (k * (m->q2 - s->q2_anchor_rad) + d * m->q2d);
  const double tau3 = -I3 * (k * (m->q3 - s->q3_anchor_rad) + d * m->q3d);
  out->f_y_N = ehs_clamp(f_x * dxdy, p->f_y_max_N);
  out->tau2_Nm = ehs_clamp(tau2, p->tau_max_Nm);
  out->tau3_Nm = ehs_clamp(tau3, p->tau_max_Nm);
  assert(isfinite(out->f_y_N) && isfinite(out->tau2_Nm) && isfinite(out->tau3_Nm));
  return EHS_CTRL_OK;
}
