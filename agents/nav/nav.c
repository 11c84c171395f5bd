/* nav.c — navigation module (nav.h): truth pass-through and the estimated
 * mode on the EKF of ekf.h. */
#include "nav.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "att.h"

const char *nav_strerror(int err) {
  switch (err) {
#define NAV_STR_(name, val, str) \
  case (val):                    \
    return (str);
    NAV_ERRNO_MAP(NAV_STR_)
#undef NAV_STR_
  default:
    return "unknown nav error";
  }
}

const char *nav_sensor_name(nav_sensor s) {
  switch (s) {
  case NAV_SENSOR_GNSS: return "gnss";
  case NAV_SENSOR_STAR: return "star";
  case NAV_SENSOR_VISION: return "vision";
  }
  return "unknown";
}

void nav_params_default(nav_params *p, nav_mode mode, double n_radps, double dt_s) {
  memset(p, 0, sizeof *p);
  p->mode = mode;
  ekf_params_default(&p->ekf);
  p->ekf.n_radps = n_radps;
  /* The world applies the commanded thrust exactly (world/act.c): what the
   * filter does not model is the EHS drives' and the magnets' and latches'
   * loads on the bus (docs/physics.md, "Navigation with partners", process
   * noise; the trade-off measured in docs/validation.md). */
  p->ekf.accel_noise = 1e-4;
  /* sensors.h: 1e-4 rad/s white noise per gyro sample, one sample per
   * control tick -> density sigma sqrt(dt) (angle random walk). */
  if (dt_s > 0.0 && isfinite(dt_s)) p->ekf.gyro_noise = 1e-4 * sqrt(dt_s);
  p->prior.valid = 0;
  p->prior.q[0] = 1.0;
  static const double cam_x = 0.12315; /* sensors.h vision.cam_x_m */
  p->cam_B[0][0] = cam_x;
  p->cam_B[1][0] = -cam_x;
  p->partner_max_age_s = 0.5;
  p->gyro_max_gap_s = 0.5;
  p->use_gnss_velocity = 1;
  p->rel_accel_noise = 2e-3;
  p->rel_sigma0_v_mps = 0.05;
  p->rel_max_gap_s = 1.0;
  p->gyro_timing_s = 5e-3;
  p->reseed_star_n = 5;
  p->reseed_gnss_n = 3;
  /* docs/physics.md, "Navigation fault detection and isolation": the
   * windows and p_fa, and why the star tracker's fixes are capped */
  p->fdi_enable = 1;
  fdi_params_default(&p->fdi_gnss);
  p->fdi_gnss.window_n = 10;
  p->fdi_gnss.max_gap_s = 3.5;
  fdi_params_default(&p->fdi_star);
  p->fdi_star.window_n = 25;
  p->fdi_star.max_gap_s = 1.5;
  p->fdi_star.nis_cap = p->ekf.gate_3dof;
  p->fdi_star.isolate = 0;
  fdi_params_default(&p->fdi_vision);
  p->fdi_vision.window_n = 20;
  p->fdi_vision.max_gap_s = 2.0;
  p->fdi_vision.nis_cap = p->ekf.gate_3dof;
  p->fdi_vision_expect_s = 10.0;
  p->fdi_vision_floor_m = 2e-3;
}

void nav_reset(nav_state *s) {
  memset(s, 0, sizeof *s);
  s->last_t_ns = 0;
  s->have_last = 0;
  s->ekf_ready = 0;
  s->gnss_t_ns = -1;
  s->tier = NAV_TIER_GNSS;
}

static int fin3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }
static int fin4(const double v[4]) { return fin3(v) && isfinite(v[3]); }

static int params_ok(const nav_params *p) {
  if (p->mode == NAV_TRUTH) return 1;
  if (p->mode != NAV_ESTIMATED) return 0;
  if (ekf_params_check(&p->ekf) != EKF_OK) return 0;
  if (!fin3(p->cam_B[0]) || !fin3(p->cam_B[1])) return 0;
  if (!(isfinite(p->partner_max_age_s) && p->partner_max_age_s > 0.0)) return 0;
  if (!(isfinite(p->gyro_max_gap_s) && p->gyro_max_gap_s >= 0.0)) return 0;
  if (!(isfinite(p->rel_accel_noise) && p->rel_accel_noise > 0.0)) return 0;
  if (!(isfinite(p->rel_sigma0_v_mps) && p->rel_sigma0_v_mps > 0.0)) return 0;
  if (!(isfinite(p->rel_max_gap_s) && p->rel_max_gap_s > 0.0)) return 0;
  if (!(isfinite(p->gyro_timing_s) && p->gyro_timing_s >= 0.0)) return 0;
  if (p->reseed_star_n < 0 || p->reseed_gnss_n < 0) return 0;
  if (p->fdi_enable != 0 && p->fdi_enable != 1) return 0;
  if (p->fdi_enable && (fdi_params_check(&p->fdi_gnss) != FDI_OK || fdi_params_check(&p->fdi_star) != FDI_OK ||
                        fdi_params_check(&p->fdi_vision) != FDI_OK))
    return 0;
  if (p->fdi_enable && !(isfinite(p->fdi_vision_expect_s) && p->fdi_vision_expect_s > 0.0)) return 0;
  if (p->fdi_enable && !(isfinite(p->fdi_vision_floor_m) && p->fdi_vision_floor_m >= 0.0)) return 0;
  if (p->prior.valid) {
    if (!fin3(p->prior.r) || !fin3(p->prior.v) || !fin4(p->prior.q)) return 0;
    const double nq = sqrt(p->prior.q[0] * p->prior.q[0] + p->prior.q[1] * p->prior.q[1] +
                           p->prior.q[2] * p->prior.q[2] + p->prior.q[3] * p->prior.q[3]);
    if (fabs(nq - 1.0) > 1e-3) return 0;
  }
  return 1;
}

int nav_init(nav_state *s, const nav_params *p) {
  if (s == NULL || p == NULL) return NAV_EINVAL;
  if (!params_ok(p)) return NAV_EINVAL;
  nav_reset(s);
  return NAV_OK;
}

void nav_fini(nav_state *s) { (void)s; /* nothing owned */ }

int nav_rel_sigma(const nav_state *s, const nav_params *p, int32_t id, double sigma_r_m[3],
                  double sigma_v_mps[3]) {
  if (s == NULL || p == NULL || sigma_r_m == NULL || sigma_v_mps == NULL || id <= 0) return 0;
  for (int i = 0; i < NAV_MAX_PARTNERS; i++) {
    const nav_rel *rl = &s->rel[i];
    if (rl->id != id) continue;
    if (1e-9 * (double)(s->last_t_ns - rl->last_meas_ns) > p->rel_max_gap_s) return 0;
    for (int j = 0; j < 3; j++) {
      sigma_r_m[j] = sqrt(rl->P[j][0]);
      sigma_v_mps[j] = sqrt(rl->P[j][2]);
    }
    return 1;
  }
  return 0;
}

int nav_rel_state(const nav_state *s, const nav_params *p, int32_t id, double r_m[3], double v_mps[3]) {
  double sr[3], sv[3];
  if (!nav_rel_sigma(s, p, id, sr, sv) || r_m == NULL || v_mps == NULL) return 0;
  for (int i = 0; i < NAV_MAX_PARTNERS; i++) {
    const nav_rel *rl = &s->rel[i];
    if (rl->id != id) continue;
    for (int j = 0; j < 3; j++) {
      r_m[j] = rl->x[j][0];
      v_mps[j] = rl->x[j][1];
    }
    return 1;
  }
  return 0;
}

/* Fields of the own sample that the mode reads: finite, counts in range. */
static int sample_counts_ok(const nav_sample *in, const nav_params *p) {
  if (in->n_ports < 0 || in->n_ports > NAV_MAX_PORTS) return 0;
  if (p->mode == NAV_ESTIMATED) {
    if (in->n_vision < 0 || in->n_vision > NAV_MAX_VISION) return 0;
    if (in->n_partners < 0 || in->n_partners > NAV_MAX_PARTNERS) return 0;
    if (in->n_partners > 0 && in->partners == NULL) return 0;
  }
  return 1;
}

static int sample_finite(const nav_sample *in, const nav_params *p) {
  for (int k = 0; k < in->n_ports; k++)
    if (!fin3(in->tip_B[k])) return 0;
  if (p->mode == NAV_TRUTH) return fin3(in->r) && fin3(in->v) && fin3(in->w_B) && fin4(in->q);
  if (in->gnss_valid && !(fin3(in->gnss_r) && fin3(in->gnss_v))) return 0;
  if (in->gyro_valid && !fin3(in->gyro_B)) return 0;
  if (in->star_valid && !fin4(in->star_q)) return 0;
  if (!fin3(in->a_cmd_B)) return 0;
  for (int k = 0; k < in->n_vision; k++)
    if (!fin3(in->vision[k].p_B) || !isfinite(in->vision[k].sigma_m)) return 0;
  return 1;
}

/* A partner broadcast usable at t_ns (nav.h): 1, 0 too old / not yet, -1 broken. */
static int partner_usable(const nav_params *p, const nav_partner *b, int64_t t_ns) {
  if (b->id <= 0 || !fin3(b->r_L) || !fin3(b->v_L) || !fin3(b->P_r_diag) || !fin3(b->P_v_diag)) return -1;
  for (int i = 0; i < 3; i++)
    if (!(b->P_r_diag[i] > 0.0) || !(b->P_v_diag[i] > 0.0)) return -1;
  for (int k = 0; k < NAV_MAX_PORTS; k++)
    if ((b->tip_mask >> k) & 1u)
      if (!fin3(b->tip_L[k]) || !fin3(b->tip_v_L[k])) return -1;
  const double age_s = 1e-9 * (double)(t_ns - b->t_ns);
  if (age_s < 0.0 || age_s > p->partner_max_age_s) return 0;
  return 1;
}

/* The usable broadcast of agent `id`, else NULL. */
static const nav_partner *find_partner(const nav_sample *in, const unsigned char *ok, int32_t id) {
  for (int i = 0; i < in->n_partners; i++)
    if (ok[i] && in->partners[i].id == id) return &in->partners[i];
  return NULL;
}

/* Camera cam's position from the bus origin, body axes (nav.h nav_cam): a
 * face camera's from the parameters, an end-effector camera's the own tip
 * from the encoders.  0 for a camera this cubesat does not have. */
static int cam_pos_B(const nav_params *p, const nav_sample *in, int32_t cam, double c_B[3]) {
  const double *c = NULL;
  if (cam == NAV_CAM_PLUS_X || cam == NAV_CAM_MINUS_X) c = p->cam_B[cam];
  else if (cam >= NAV_CAM_EHS0 && cam - NAV_CAM_EHS0 < in->n_ports) c = in->tip_B[cam - NAV_CAM_EHS0];
  if (c == NULL) return 0;
  memcpy(c_B, c, 3 * sizeof *c_B);
  return 1;
}

/* Partner point extrapolated to t_ns: p + v (t_ns - t_b). */
static void extrapolate(const double p[3], const double v[3], int64_t t_b, int64_t t_ns, double out[3]) {
  const double dt = 1e-9 * (double)(t_ns - t_b);
  for (int i = 0; i < 3; i++) out[i] = p[i] + v[i] * dt;
}

static double dist3(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return vec_norm(d);
}

/* Own tips in LVLH from a pose (both modes). */
static void own_tips(const double r[3], const double q[4], const nav_sample *in, nav_estimate *out) {
  memset(out->tip_L, 0, sizeof out->tip_L);
  for (int k = 0; k < in->n_ports; k++) {
    double d[3];
    att_rotate(q, in->tip_B[k], d);
    for (int i = 0; i < 3; i++) out->tip_L[k][i] = r[i] + d[i];
  }
}

static void clear_out(nav_estimate *out) {
  memset(out, 0, sizeof *out);
  out->valid = 0;
  out->range_m = -1.0;
}

static int step_truth(nav_state *s, const nav_sample *in, nav_estimate *out) {
  /* NAV_TRUTH: the sample is truth; pass it through bit for bit. */
  for (int i = 0; i < 3; i++) {
    out->r[i] = in->r[i];
    out->v[i] = in->v[i];
    out->w_B[i] = in->w_B[i];
  }
  for (int i = 0; i < 4; i++) out->q[i] = in->q[i];
  memcpy(out->r_own, in->r, sizeof out->r_own);
  memcpy(out->v_own, in->v, sizeof out->v_own);
  out->t_ns = in->t_ns;
  own_tips(in->r, in->q, in, out);
  out->valid = 1;
  s->last_t_ns = in->t_ns;
  s->have_last = 1;
  return NAV_OK;
}

/* Initial state of the filter for this sample, or NAV_ENOINIT.
 * *from_sensors = 1 when GNSS and star tracker became the mean (they are
 * then not fused again). */
static int initial_state(const nav_params *p, const nav_sample *in, ekf_init_state *x0, int *from_sensors) {
  memset(x0, 0, sizeof *x0);
  x0->t_ns = in->t_ns;
  if (p->prior.valid && in->t_ns == p->prior.t_ns) {
    memcpy(x0->r_L, p->prior.r, sizeof x0->r_L);
    memcpy(x0->v_L, p->prior.v, sizeof x0->v_L);
    memcpy(x0->q_LB, p->prior.q, sizeof x0->q_LB);
    *from_sensors = 0;
    return NAV_OK;
  }
  if (in->gnss_valid && in->gnss_t_ns == in->t_ns && in->star_valid) {
    memcpy(x0->r_L, in->gnss_r, sizeof x0->r_L);
    memcpy(x0->v_L, in->gnss_v, sizeof x0->v_L);
    memcpy(x0->q_LB, in->star_q, sizeof x0->q_LB);
    att_quat_normalize(x0->q_LB);
    *from_sensors = 1;
    return NAV_OK;
  }
  return NAV_ENOINIT;
}

/* ---- relative filters (nav.h "fuse") ---------------------------------- */

/* The slot of partner id: its own, else a free one (id 0), else NULL. */
static nav_rel *rel_slot(nav_rel *rel, int32_t id) {
  nav_rel *free_slot = NULL;
  for (int i = 0; i < NAV_MAX_PARTNERS; i++) {
    if (rel[i].id == id) return &rel[i];
    if (rel[i].id == 0 && free_slot == NULL) free_slot = &rel[i];
  }
  return free_slot;
}

/* The running filter of partner id, else NULL. */
static const nav_rel *rel_find(const nav_rel *rel, int32_t id) {
  for (int i = 0; i < NAV_MAX_PARTNERS; i++)
    if (id > 0 && rel[i].id == id) return &rel[i];
  return NULL;
}

/* Per LVLH axis: constant velocity driven by the known relative
 * acceleration a = -a_own (the partner's is unknown: white noise of
 * params.rel_accel_noise).  CW terms are left out: over the filter's
 * memory (a few s) they are < 4e-5 m/s^2 at 10 m, 0.3 mm. */
static void rel_propagate(nav_rel *rl, const nav_params *p, const double a_own_L[3], int64_t t_ns) {
  const double dt = 1e-9 * (double)(t_ns - rl->t_ns);
  if (!(dt > 0.0)) return;
  const double q = p->rel_accel_noise * p->rel_accel_noise;
  for (int j = 0; j < 3; j++) {
    const double a = -a_own_L[j];
    double *x = rl->x[j], *P = rl->P[j]; /* P: p00, p01, p11 */
    x[0] += x[1] * dt + 0.5 * a * dt * dt;
    x[1] += a * dt;
    const double p00 = P[0] + 2.0 * dt * P[1] + dt * dt * P[2] + q * dt * dt * dt / 3.0;
    const double p01 = P[1] + dt * P[2] + q * dt * dt / 2.0;
    const double p11 = P[2] + q * dt;
    P[0] = p00;
    P[1] = p01;
    P[2] = p11;
  }
  rl->t_ns = t_ns;
}

/* One relative-position measurement rho [m] (partner bus origin - own bus
 * origin, LVLH, isotropic sigma [m]).  Starts the filter when it is not
 * running: rho, and the broadcast minus the own velocity.  Returns 0 fused,
 * EKF_EGATE (3-dof NIS beyond ekf gate_3dof: not fused). */
static int rel_measure(nav_rel *rl, const nav_params *p, const nav_partner *b, const double v_own_L[3],
                       const double rho[3], double sigma_m, int64_t t_ns) {
  const double R = sigma_m * sigma_m;
  if (rl->id != b->id) {
    rl->id = b->id;
    rl->t_ns = t_ns;
    for (int j = 0; j < 3; j++) {
      rl->x[j][0] = rho[j];
      rl->x[j][1] = b->v_L[j] - v_own_L[j];
      rl->P[j][0] = R;
      rl->P[j][1] = 0.0;
      rl->P[j][2] = p->rel_sigma0_v_mps * p->rel_sigma0_v_mps;
    }
    rl->last_meas_ns = t_ns;
    rl->start_ns = t_ns;
    return 0;
  }
  double nis = 0.0;
  for (int j = 0; j < 3; j++) {
    const double y = rho[j] - rl->x[j][0];
    nis += y * y / (rl->P[j][0] + R);
  }
  if (!(nis <= p->ekf.gate_3dof)) return EKF_EGATE;
  for (int j = 0; j < 3; j++) {
    double *x = rl->x[j], *P = rl->P[j];
    const double S = P[0] + R, y = rho[j] - x[0];
    const double k0 = P[0] / S, k1 = P[1] / S;
    x[0] += k0 * y;
    x[1] += k1 * y;
    /* Joseph form of the scalar update: P' = (I - K H) P (I - K H)' + K R K' */
    const double p00 = (1.0 - k0) * (1.0 - k0) * P[0] + k0 * k0 * R;
    const double p01 = (1.0 - k0) * (P[1] - k1 * P[0]) + k0 * k1 * R;
    const double p11 = P[2] - 2.0 * k1 * P[1] + k1 * k1 * P[0] + k1 * k1 * R;
    P[0] = p00;
    P[1] = p01;
    P[2] = p11;
  }
  rl->last_meas_ns = t_ns;
  return 0;
}

/* The range the tier is chosen on (nav.h "tier"), -1 when none: from the
 * relative filters where they run (tip offsets from the broadcasts and the
 * encoders), else from the broadcasts and the own estimate. */
static double tier_range(const nav_sample *in, const unsigned char *ok, const nav_rel *rel, const double q_LB[4],
                         const double r_own[3]) {
  if (in->dock_port >= 0 && in->dock_port < in->n_ports && in->dock_partner > 0) {
    const nav_partner *b = find_partner(in, ok, in->dock_partner);
    const nav_rel *rl = b != NULL ? rel_find(rel, b->id) : NULL;
    if (b != NULL && rl != NULL) {
      const double dtb = 1e-9 * (double)(in->t_ns - b->t_ns);
      double own[3], best = -1.0;
      att_rotate(q_LB, in->tip_B[in->dock_port], own);
      for (int k = 0; k < NAV_MAX_PORTS; k++) {
        if (!((b->tip_mask >> k) & 1u)) continue;
        if (in->dock_partner_port >= 0 && k != in->dock_partner_port) continue;
        double d[3];
        for (int j = 0; j < 3; j++)
          d[j] = rl->x[j][0] + (b->tip_L[k][j] - b->r_L[j]) + (b->tip_v_L[k][j] - b->v_L[j]) * dtb - own[j];
        const double dn = vec_norm(d);
        if (best < 0.0 || dn < best) best = dn;
      }
      if (best >= 0.0) return best;
    }
  }
  double best = -1.0;
  for (int i = 0; i < in->n_partners; i++) {
    if (!ok[i]) continue;
    const nav_partner *b = &in->partners[i];
    const nav_rel *rl = rel_find(rel, b->id);
    double d;
    if (rl != NULL) {
      const double x[3] = {rl->x[0][0], rl->x[1][0], rl->x[2][0]};
      d = vec_norm(x);
    } else {
      double bp[3];
      extrapolate(b->r_L, b->v_L, b->t_ns, in->t_ns, bp);
      d = dist3(r_own, bp);
    }
    if (best < 0.0 || d < best) best = d;
  }
  return best;
}

/* Count an update's result into out (skips never fail the step). */
static void count_update(nav_state *s, nav_estimate *out, int rc) {
  if (rc == EKF_EGATE) out->n_gated++;
  else if (rc != EKF_OK) s->last_ekf_err = rc;
}

/* J = -R_LB(q) [u x] (3 x 3): how an attitude error d theta (body axes)
 * moves the body vector u rotated into LVLH. */
static void att_vision_jac(const double q_LB[4], const double u_B[3], double J[3][3]) {
  const double ux[3][3] = {{0.0, -u_B[2], u_B[1]}, {u_B[2], 0.0, -u_B[0]}, {-u_B[1], u_B[0], 0.0}};
  for (int c = 0; c < 3; c++) {
    const double col[3] = {ux[0][c], ux[1][c], ux[2][c]};
    double rc[3];
    att_rotate(q_LB, col, rc);
    for (int a = 0; a < 3; a++) J[a][c] = -rc[a];
  }
}

/* One step of a fault-detection channel (nav.h "fdi"), initialised at its
 * first use; a detection or re-admission goes to out->fdi.  Returns 1 when
 * the fix may be fused: admitted, or the channel could not test it (a
 * covariance the test refuses never blocks navigation). */
static int fdi_run(fdi_chan *c, const fdi_params *fp, int dof, int have_fix, int expected, const double *y,
                   const double *S, int64_t t_ns, nav_sensor sensor, int32_t partner, int paused,
                   nav_estimate *out) {
  if (c->dof != dof && fdi_init(c, fp, dof) != FDI_OK) return !c->isolated;
  const fdi_in fi = {have_fix, expected, y, S, paused};
  fdi_out fo;
  if (fdi_step(c, fp, &fi, &fo, t_ns) != FDI_OK) return !c->isolated; /* untested: isolation stands */
  if (fo.event != FDI_EV_NONE) {
    if (out->n_fdi < NAV_MAX_FDI_EVENTS) {
      nav_fdi_event *ev = &out->fdi[out->n_fdi++];
      ev->sensor = sensor;
      ev->partner = partner;
      ev->event = fo.event;
      ev->cause = fo.cause;
      ev->stat = fo.stat;
      ev->thr = fo.thr;
      ev->n = fo.n;
      ev->dof = dof;
      ev->isolated = c->isolated;
    } else {
      out->n_fdi_dropped++;
    }
  }
  return fo.fuse;
}

/* The vision channel of partner id: its own, else a free one (NULL when
 * all NAV_FDI_MAX_VISION are taken: that partner is not monitored). */
static fdi_chan *fdi_vis_chan(nav_fdi_state *fd, int32_t id) {
  for (int i = 0; i < NAV_FDI_MAX_VISION; i++)
    if (fd->vis_id[i] == id) return &fd->vis[i];
  for (int i = 0; i < NAV_FDI_MAX_VISION; i++)
    if (fd->vis_id[i] == 0) {
      fd->vis_id[i] = id;
      memset(&fd->vis[i], 0, sizeof fd->vis[i]);
      return &fd->vis[i];
    }
  return NULL;
}

static void fdi_clear_all(nav_fdi_state *fd) {
  fdi_clear_window(&fd->gnss);
  fdi_clear_window(&fd->star);
  for (int i = 0; i < NAV_FDI_MAX_VISION; i++) fdi_clear_window(&fd->vis[i]);
}

static int step_estimated(nav_state *s, const nav_params *p, const nav_sample *in, nav_estimate *out) {
  /* Work on a copy: every error before the commit leaves *s untouched. */
  ekf_state f;
  int ready = s->ekf_ready;
  if (ready) f = s->ekf;
  nav_rel rel[NAV_MAX_PARTNERS];
  memcpy(rel, s->rel, sizeof rel);
  int from_sensors = 0, rc = 0, ret = NAV_OK;
  int64_t gnss_t = s->gnss_t_ns;
  int star_run = s->star_rejected_run, gnss_run = s->gnss_rejected_run;
  nav_fdi_state fdw = s->fdi, *fd = &fdw; /* "fdi", committed with the rest */

  if (ready) {
    /* propagate with the previous gyro reading held (nav.h "propagate") */
    const int64_t dt_ns = in->t_ns - f.t_ns;
    if (1e-9 * (double)dt_ns > p->ekf.max_dt_s) ready = 0; /* a long gap: start again */
  }
  if (ready) {
    /* the rate over (last sample, this sample]: the mean of the two gyro
     * readings when both exist (exact for a rate linear in time: a wheel
     * torque held over the tick), else the last one held */
    double w[3] = {0.0, 0.0, 0.0};
    if (s->have_gyro) memcpy(w, s->gyro_B, sizeof w);
    if (s->have_gyro && in->gyro_valid)
      for (int i = 0; i < 3; i++) w[i] = 0.5 * (s->gyro_B[i] + in->gyro_B[i]);
    rc = ekf_propagate(&f, &p->ekf, w, in->a_cmd_B, in->t_ns);
    if (rc == EKF_OK && s->have_gyro && in->gyro_valid) {
      double dw2 = 0.0;
      for (int i = 0; i < 3; i++) dw2 += (in->gyro_B[i] - s->gyro_B[i]) * (in->gyro_B[i] - s->gyro_B[i]);
      rc = ekf_add_att_noise(&f, p->gyro_timing_s * p->gyro_timing_s * dw2);
    }
    if (rc != EKF_OK) {
      s->last_ekf_err = rc;
      return NAV_EFILTER;
    }
    if (!in->gyro_valid) {
      out->gyro_held = 1;
      if (!s->have_gyro || 1e-9 * (double)(in->t_ns - s->gyro_t_ns) > p->gyro_max_gap_s) ret = NAV_ENOGYRO;
    }
  } else {
    ekf_init_state x0;
    const int r = initial_state(p, in, &x0, &from_sensors);
    if (r != NAV_OK) return r;
    rc = ekf_init(&f, &p->ekf, &x0);
    if (rc != EKF_OK) {
      s->last_ekf_err = rc;
      return NAV_EFILTER;
    }
    if (from_sensors) gnss_t = in->gnss_t_ns;
    star_run = gnss_run = 0;
    fdi_clear_all(fd); /* the innovations so far were against the filter dropped */
    if (!in->gyro_valid) ret = NAV_ENOGYRO; /* no rate to control on yet */
  }

  /* partner broadcasts usable at this time */
  unsigned char ok[NAV_MAX_PARTNERS];
  for (int i = 0; i < in->n_partners; i++) {
    const int u = partner_usable(p, &in->partners[i], in->t_ns);
    ok[i] = u > 0;
    if (u < 0) out->n_partner_bad++;
  }

  /* the own term of the fused output: the prior of this step (nav.h
   * "output"), the posterior at the first step */
  double r_pri[3], v_pri[3], Pr_pri[3], Pv_pri[3];
  int have_pri = ready;
  for (int j = 0; j < 3 && ready; j++) {
    r_pri[j] = f.r_L[j];
    v_pri[j] = f.v_L[j];
    Pr_pri[j] = f.P[j * 12 + j];
    Pv_pri[j] = f.P[(3 + j) * 12 + 3 + j];
  }

  /* GNSS: fresh fixes only, tested first ("fdi") */
  int gnss_fix = 0;
  if (in->gnss_valid && !from_sensors) {
    if (in->gnss_t_ns == in->t_ns && in->gnss_t_ns > gnss_t) {
      const double *gnss_v = p->use_gnss_velocity ? in->gnss_v : NULL;
      int fuse = 1;
      gnss_fix = 1;
      if (p->fdi_enable) {
        double y[6], S[36];
        if (ekf_innov_gnss(&f, &p->ekf, in->gnss_r, p->ekf.sigma_gnss_r_m, gnss_v, p->ekf.sigma_gnss_v_mps, y, S) ==
            EKF_OK)
          fuse = fdi_run(&fd->gnss, &p->fdi_gnss, gnss_v != NULL ? 6 : 3, 1, 1, y, S, in->t_ns, NAV_SENSOR_GNSS, 0, 0, out);
      }
      rc = fuse ? ekf_update_gnss(&f, &p->ekf, in->gnss_r, p->ekf.sigma_gnss_r_m, gnss_v, p->ekf.sigma_gnss_v_mps)
                : EKF_OK;
      count_update(s, out, rc);
      if (rc == EKF_OK && fuse) out->gnss_fused = 1;
      gnss_run = rc == EKF_EGATE ? gnss_run + 1 : 0; /* an isolated sensor never re-seeds */
      if (p->reseed_gnss_n > 0 && gnss_run >= p->reseed_gnss_n) { /* "reseed": the receiver over the filter */
        /* without GNSS velocity the velocity is kept, with its initial sigma */
        const int gv = p->use_gnss_velocity;
        rc = ekf_reseed_pos(&f, &p->ekf, in->gnss_r, gv ? in->gnss_v : f.v_L,
                            p->ekf.sigma_gnss_r_m, gv ? p->ekf.sigma_gnss_v_mps : p->ekf.sigma0_v_mps);
        if (rc != EKF_OK) {
          s->last_ekf_err = rc;
          return NAV_EFILTER;
        }
        out->reseeded_pos = 1;
        gnss_run = 0;
        fdi_clear_window(&fd->gnss);
      }
      gnss_t = in->gnss_t_ns; /* consumed (fused, gated or isolated) */
    } else {
      out->gnss_stale = 1; /* a stuck receiver repeats its stamp: a dropout to the test */
    }
  }
  if (p->fdi_enable && !gnss_fix && !from_sensors)
    (void)fdi_run(&fd->gnss, &p->fdi_gnss, p->use_gnss_velocity ? 6 : 3, 0, 1, NULL, NULL, in->t_ns,
                  NAV_SENSOR_GNSS, 0, in->dropped, out);
  if (in->star_valid && !from_sensors) {
    int fuse = 1;
    if (p->fdi_enable) {
      double y[3], S[9];
      if (ekf_innov_star(&f, &p->ekf, in->star_q, p->ekf.sigma_star_rad, y, S) == EKF_OK)
        fuse = fdi_run(&fd->star, &p->fdi_star, 3, 1, 1, y, S, in->t_ns, NAV_SENSOR_STAR, 0, 0, out);
    }
    rc = fuse ? ekf_update_star(&f, &p->ekf, in->star_q, p->ekf.sigma_star_rad) : EKF_OK;
    count_update(s, out, rc);
    out->star_fused = rc == EKF_OK && fuse;
    star_run = rc == EKF_EGATE ? star_run + 1 : 0;
    if (p->reseed_star_n > 0 && star_run >= p->reseed_star_n) {
      rc = ekf_reseed_att(&f, &p->ekf, in->star_q, p->ekf.sigma_star_rad);
      if (rc != EKF_OK) {
        s->last_ekf_err = rc;
        return NAV_EFILTER;
      }
      out->reseeded_att = 1;
      star_run = 0;
      fdi_clear_window(&fd->star); /* its innovations were against the attitude replaced */
    }
  } else if (p->fdi_enable && !from_sensors) {
    (void)fdi_run(&fd->star, &p->fdi_star, 3, 0, 1, NULL, NULL, in->t_ns, NAV_SENSOR_STAR, 0, in->dropped, out);
  }
  /* the own-sensor estimate (what the cubesat broadcasts) */
  ekf_estimate e;
  if (ekf_get_estimate(&f, &e) != EKF_OK) return NAV_EFILTER;
  memcpy(out->r_own, e.r_L, sizeof out->r_own);
  memcpy(out->v_own, e.v_L, sizeof out->v_own);
  memcpy(out->q, e.q_LB, sizeof out->q);
  if (in->gyro_valid)
    for (int i = 0; i < 3; i++) out->w_B[i] = in->gyro_B[i] - e.b_B[i];
  else if (s->have_gyro)
    for (int i = 0; i < 3; i++) out->w_B[i] = s->gyro_B[i] - e.b_B[i];
  for (int i = 0; i < 12; i++) out->P_diag[i] = f.P[i * 12 + i];
  out->t_ns = in->t_ns;
  own_tips(out->r_own, out->q, in, out);

  /* vision and capture: the relative filter of each partner (nav.h "fuse") */
  int latch_closed = 0;
  for (int k = 0; k < in->n_ports; k++) latch_closed |= in->latched[k] != 0;
  for (int k = 0; k < in->n_vision; k++) {
    const nav_vision *m = &in->vision[k];
    double c_B[3];
    if (!cam_pos_B(p, in, m->cam, c_B) || !(m->sigma_m > 0.0) || find_partner(in, ok, m->owner) == NULL)
      out->n_vision_skipped++;
  }
  double a_L[3]; /* own commanded acceleration, LVLH */
  att_rotate(e.q_LB, in->a_cmd_B, a_L);
  /* fused estimate: information-weighted per axis (nav.h "output") */
  double ir[3], iv[3], sr[3], sv[3];
  for (int j = 0; j < 3; j++) {
    ir[j] = 1.0 / (have_pri ? Pr_pri[j] : out->P_diag[j]);
    iv[j] = 1.0 / (have_pri ? Pv_pri[j] : out->P_diag[3 + j]);
    sr[j] = ir[j] * (have_pri ? r_pri[j] : e.r_L[j]);
    sv[j] = iv[j] * (have_pri ? v_pri[j] : e.v_L[j]);
  }
  for (int i = 0; i < in->n_partners; i++) {
    if (!ok[i]) continue;
    const nav_partner *b = &in->partners[i];
    nav_rel *rl = rel_slot(rel, b->id);
    if (rl == NULL) continue; /* no slot free (more partners than NAV_MAX_PARTNERS in view) */
    if (rl->id == b->id && 1e-9 * (double)(in->t_ns - rl->last_meas_ns) > p->rel_max_gap_s) rl->id = 0;
    if (rl->id == b->id) rel_propagate(rl, p, a_L, in->t_ns);
    const double dtb = 1e-9 * (double)(in->t_ns - b->t_ns);
    /* capture: a latched own tip sits on the partner's tip */
    for (int k = 0; k < in->n_ports; k++) {
      const int32_t q = in->latch_peer_port[k];
      if (!in->latched[k] || in->latch_peer[k] != b->id || q < 0 || q >= NAV_MAX_PORTS || !((b->tip_mask >> q) & 1u))
        continue;
      double rho[3], t_L[3];
      att_rotate(e.q_LB, in->tip_B[k], t_L);
      for (int j = 0; j < 3; j++)
        rho[j] = t_L[j] - ((b->tip_L[q][j] - b->r_L[j]) + (b->tip_v_L[q][j] - b->v_L[j]) * dtb);
      const int r = rel_measure(rl, p, b, e.v_L, rho, p->ekf.sigma_capture_m, in->t_ns);
      if (r == 0) out->capture_fused = 1;
      else out->n_gated++;
    }
    /* vision targets of this partner, each tested first ("fdi"): against the
     * relative filter while it runs, else (isolated) against the broadcast */
    fdi_chan *vc = p->fdi_enable ? fdi_vis_chan(fd, b->id) : NULL;
    int seen = 0;
    for (int k = 0; k < in->n_vision; k++) {
      const nav_vision *m = &in->vision[k];
      double c_B[3];
      if (m->owner != b->id || !cam_pos_B(p, in, m->cam, c_B) || !(m->sigma_m > 0.0)) continue;
      double off[3] = {0.0, 0.0, 0.0}; /* target point - partner bus origin, LVLH */
      if (m->kind == NAV_TARGET_TIP) {
        if (m->port < 0 || m->port >= NAV_MAX_PORTS || !((b->tip_mask >> m->port) & 1u)) {
          out->n_vision_skipped++;
          continue;
        }
        for (int j = 0; j < 3; j++)
          off[j] = (b->tip_L[m->port][j] - b->r_L[j]) + (b->tip_v_L[m->port][j] - b->v_L[j]) * dtb;
      } else if (m->kind != NAV_TARGET_BUS) {
        out->n_vision_skipped++;
        continue;
      }
      double zc[3], zL[3], rho[3];
      for (int j = 0; j < 3; j++) zc[j] = m->p_B[j] + c_B[j];
      att_rotate(e.q_LB, zc, zL);
      for (int j = 0; j < 3; j++) rho[j] = zL[j] - off[j];
      seen = 1;
      if (vc != NULL) {
        /* S: the prediction's and the camera's variances, and the own
         * attitude error rotating the measured vector u = z + c into LVLH:
         * d rho = -R_LB [u x] d theta, so J P_tt J' with J = -R_LB [u x]
         * (the relative filter leaves it out: it is what vision measures
         * well, and its gate absorbs a slew's error; the test must not) */
        double y[3], S[9], J[3][3];
        att_vision_jac(e.q_LB, zc, J);
        for (int a = 0; a < 3; a++)
          for (int c = 0; c < 3; c++) {
            double v = 0.0;
            for (int u = 0; u < 3; u++)
              for (int w = 0; w < 3; w++) v += J[a][u] * f.P[(6 + u) * 12 + 6 + w] * J[c][w];
            S[3 * a + c] = v;
          }
        const double R = m->sigma_m * m->sigma_m + p->fdi_vision_floor_m * p->fdi_vision_floor_m;
        int have = 0;
        if (rl->id == b->id && 1e-9 * (double)(in->t_ns - rl->start_ns) >= p->rel_max_gap_s) {
          /* (in its first rel_max_gap_s a filter's own start-up guess,
           * rel_sigma0_v_mps, rules its innovations: not tested) */
          for (int j = 0; j < 3; j++) {
            y[j] = rho[j] - rl->x[j][0];
            S[4 * j] += rl->P[j][0] + R;
          }
          have = 1;
        } else if (vc->isolated) {
          for (int j = 0; j < 3; j++) {
            y[j] = rho[j] - (b->r_L[j] + b->v_L[j] * dtb - e.r_L[j]);
            S[4 * j] += b->P_r_diag[j] + out->P_diag[j] + R;
          }
          have = 1;
        }
        if (!fdi_run(vc, &p->fdi_vision, 3, 1, 1, have ? y : NULL, have ? S : NULL, in->t_ns, NAV_SENSOR_VISION,
                     b->id, 0, out)) {
          out->n_vision_isolated++;
          continue;
        }
      }
      if (rel_measure(rl, p, b, e.v_L, rho, m->sigma_m, in->t_ns) == 0) {
        out->n_vision_fused++;
      } else {
        out->n_vision_gated++;
        out->n_gated++;
      }
    }
    if (vc != NULL && !seen) {
      /* a dropout: the dock partner of a capture in force (its boom points
       * the camera at it) not seen, though seen lately and within range;
       * any other partner may leave the cones as the booms and the bus move */
      double bp[3];
      extrapolate(b->r_L, b->v_L, b->t_ns, in->t_ns, bp);
      const int docking = in->dock_port >= 0 && in->dock_port < in->n_ports && in->dock_partner == b->id &&
                          !in->latched[in->dock_port];
      const int expected = docking && vc->n_fix > 0 &&
                           1e-9 * (double)(in->t_ns - vc->last_fix_ns) <= p->fdi_vision_expect_s &&
                           dist3(bp, e.r_L) <= p->ekf.tier.vision_in_m;
      (void)fdi_run(vc, &p->fdi_vision, 3, 0, expected, NULL, NULL, in->t_ns, NAV_SENSOR_VISION, b->id, in->dropped,
                    out);
    }
    if (rl->id != b->id) continue; /* not running */
    /* where the partner's own estimate and the relative filter put us */
    for (int j = 0; j < 3; j++) {
      const double r_imp = b->r_L[j] + b->v_L[j] * dtb - rl->x[j][0];
      const double v_imp = b->v_L[j] - rl->x[j][1];
      const double wr = 1.0 / (b->P_r_diag[j] + rl->P[j][0]), wv = 1.0 / (b->P_v_diag[j] + rl->P[j][2]);
      ir[j] += wr;
      sr[j] += wr * r_imp;
      iv[j] += wv;
      sv[j] += wv * v_imp;
    }
    out->n_rel_used++;
  }
  for (int j = 0; j < 3; j++) {
    out->r[j] = sr[j] / ir[j];
    out->v[j] = sv[j] / iv[j];
    out->P_fused_diag[j] = 1.0 / ir[j];
    out->P_fused_diag[3 + j] = 1.0 / iv[j];
  }

  /* tier on the range that matters */
  const double range = tier_range(in, ok, rel, e.q_LB, e.r_L);
  out->range_m = range;
  nav_tier tier;
  /* vision counts while a relative filter runs on a measurement younger
   * than rel_max_gap_s: a missed frame is no hand-over (hysteresis in time) */
  int vision_recent = 0;
  for (int i = 0; i < NAV_MAX_PARTNERS; i++)
    if (rel[i].id > 0 && 1e-9 * (double)(in->t_ns - rel[i].last_meas_ns) <= p->rel_max_gap_s) vision_recent = 1;
  if (ekf_tier_select(&p->ekf.tier, s->tier, range >= 0.0 ? range : 1e9, vision_recent, latch_closed, &tier) !=
      EKF_OK)
    tier = NAV_TIER_GNSS;

  /* commit */
  s->ekf = f;
  memcpy(s->rel, rel, sizeof s->rel);
  s->ekf_ready = 1;
  if (!ready) s->n_init++;
  s->gnss_t_ns = gnss_t;
  s->star_rejected_run = star_run;
  s->gnss_rejected_run = gnss_run;
  s->n_reseed_att += (uint64_t)out->reseeded_att;
  s->n_reseed_pos += (uint64_t)out->reseeded_pos;
  s->tier = tier;
  s->fdi = fdw;
  out->gnss_isolated = fdw.gnss.isolated;
  out->star_isolated = fdw.star.isolated;
  if (in->gyro_valid) {
    memcpy(s->gyro_B, in->gyro_B, sizeof s->gyro_B);
    s->gyro_t_ns = in->t_ns;
    s->have_gyro = 1;
  }
  s->last_t_ns = in->t_ns;
  s->have_last = 1;
  out->valid = ret == NAV_OK;
  return ret;
}

int nav_step(nav_state *s, const nav_params *p, const nav_sample *in, nav_estimate *out,
             int64_t t_ns) {
  if (out == NULL) return NAV_EINVAL;
  clear_out(out); /* every error path leaves an explicitly invalid estimate */
  if (s == NULL || p == NULL || in == NULL) return NAV_EINVAL;
  if (p->mode != NAV_TRUTH && p->mode != NAV_ESTIMATED) return NAV_EINVAL;
  if (!in->valid) return NAV_ENOSAMPLE;
  /* Strictly newer: the same tick again would be the last value reused. */
  if (s->have_last && in->t_ns <= s->last_t_ns) return NAV_ESTALE;
  if (in->t_ns > t_ns) return NAV_EFUTURE;
  if (!sample_counts_ok(in, p)) return NAV_EINVAL;
  if (!sample_finite(in, p)) return NAV_ENONFINITE;
  if (p->mode == NAV_TRUTH) return step_truth(s, in, out);
  const int r = step_estimated(s, p, in, out);
  if (r != NAV_OK && r != NAV_ENOGYRO) clear_out(out);
  return r;
}
