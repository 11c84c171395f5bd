/* sensors.c — sensor models of one cubesat (sensors.h).
 *
 * Order inside sens_step: check params, time and truth (an error leaves the
 * state untouched and every output invalid); then, per sensor in enum order,
 * decide whether it samples this step (its period), draw its noise (the same
 * count whatever the fault, so the streams never shift), form the
 * measurement with the BIAS / NOISE faults folded in, and finally apply
 * STUCK (repeat the last emitted output) or DROPOUT (nothing emitted).
 */
#include "sensors.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "att.h"

const char *sens_strerror(int err) {
  switch (err) {
#define SENS_STR_(name, val, str) \
  case (val):                     \
    return (str);
    SENS_ERRNO_MAP(SENS_STR_)
#undef SENS_STR_
  default:
    return "unknown sens error";
  }
}

/* ---- names ---------------------------------------------------------------- */
static const char *const sens_sensor_names[SENS_COUNT] = {
    "gnss", "gyro", "star_tracker", "vision", "magnetometer", "encoders", "latches"};
static const char *const sens_fault_names[] = {"ok", "bias", "noise", "stuck", "dropout"};
#define SENS_N_FAULT_MODES 5

const char *sens_sensor_name(int sensor) {
  return (sensor >= 0 && sensor < SENS_COUNT) ? sens_sensor_names[sensor] : NULL;
}

int sens_sensor_from_name(const char *name) {
  if (name == NULL) return SENS_EINVAL;
  for (int i = 0; i < SENS_COUNT; i++)
    if (strcmp(name, sens_sensor_names[i]) == 0) return i;
  return SENS_EINVAL;
}

const char *sens_fault_name(int mode) {
  return (mode >= 0 && mode < SENS_N_FAULT_MODES) ? sens_fault_names[mode] : NULL;
}

int sens_fault_from_name(const char *name) {
  if (name == NULL) return SENS_EINVAL;
  for (int i = 0; i < SENS_N_FAULT_MODES; i++)
    if (strcmp(name, sens_fault_names[i]) == 0) return i;
  return SENS_EINVAL;
}

/* ---- RNG: splitmix64 seeding, xoshiro256**, Marsaglia polar ---------------- */
uint64_t sens_splitmix64(uint64_t *x) {
  uint64_t z = (*x += UINT64_C(0x9E3779B97F4A7C15));
  z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
  z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
  return z ^ (z >> 31);
}

static uint64_t sens_mix(uint64_t z) { return sens_splitmix64(&z); }

void sens_rng_seed(sens_rng *r, uint64_t seed, int32_t agent_id, uint64_t stream) {
  uint64_t k = sens_mix(seed);
  k = sens_mix(k ^ (uint64_t)(uint32_t)agent_id);
  k = sens_mix(k ^ stream);
  for (int i = 0; i < 4; i++) r->s[i] = sens_splitmix64(&k);
  /* splitmix64 is a bijection of its counter, so four successive outputs
   * are never all zero; keep the invariant explicit anyway */
  if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0) r->s[0] = 1;
  r->cached = 0.0;
  r->have_cached = 0;
}

static uint64_t rotl64(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t sens_rng_u64(sens_rng *r) {
  uint64_t *s = r->s;
  const uint64_t result = rotl64(s[1] * 5, 7) * 9;
  const uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl64(s[3], 45);
  return result;
}

double sens_rng_uniform(sens_rng *r) {
  return (double)(sens_rng_u64(r) >> 11) * 0x1.0p-53;
}

double sens_rng_gauss(sens_rng *r) {
  if (r->have_cached) {
    r->have_cached = 0;
    return r->cached;
  }
  double u, v, q;
  do {
    u = 2.0 * sens_rng_uniform(r) - 1.0;
    v = 2.0 * sens_rng_uniform(r) - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  const double f = sqrt(-2.0 * log(q) / q);
  r->cached = v * f;
  r->have_cached = 1;
  return u * f;
}

/* ---- parameters ------------------------------------------------------------ */
void sens_default_params(sens_params *p) {
  memset(p, 0, sizeof *p);
  p->gnss.enabled = 1;
  p->gnss.period_s = 1.0;
  p->gnss.sigma_r_m = 0.5;
  p->gnss.sigma_v_mps = 0.05;

  p->gyro.enabled = 1;
  p->gyro.period_s = 0.0;
  p->gyro.sigma_radps = 1e-4;
  p->gyro.bias0_sigma_radps = 1e-4;
  p->gyro.bias_rw_radps_rts = 1e-6;

  p->star.enabled = 1;
  p->star.period_s = 0.2;
  p->star.sigma_rad = 5e-5;

  p->vision.enabled = 1;
  p->vision.period_s = 0.1;
  p->vision.range_max_m = 15.0;
  p->vision.fov_deg = 60.0;
  p->vision.cam_x_m = 0.5 * 0.2463;
  p->vision.sigma_ref_m = 0.01;
  p->vision.r_ref_m = 5.0;
  p->vision.sigma_exp = 2.0;
  p->vision.max_targets = SENS_VISION_MAX;

  p->mag.enabled = 1;
  p->mag.period_s = 0.1;
  p->mag.sigma_T = 1e-7;
  p->mag.earth_L_T[0] = 0.0;
  p->mag.earth_L_T[1] = 0.0;
  p->mag.earth_L_T[2] = 3e-5;

  p->enc.enabled = 1;
  p->enc.period_s = 0.0;
  p->enc.res_q3_rad = 2.0 * M_PI / 16384.0;
  p->enc.res_q2_rad = 2.0 * M_PI / 16384.0;
  p->enc.res_x_m = 1e-3;

  p->latch.enabled = 1;
  p->latch.period_s = 0.0;
}

#define SENS_PERIOD_MAX_S 1e6

static int bad_(const char **bad_field, const char *name) {
  if (bad_field != NULL) *bad_field = name;
  return SENS_EPARAM;
}

/* the helpers return 1 when the value is acceptable */
static int ok_flag(int v) { return v == 0 || v == 1; }
static int ok_period(double v) { return isfinite(v) && v >= 0.0 && v <= SENS_PERIOD_MAX_S; }
static int ok_sigma(double v) { return isfinite(v) && v >= 0.0; }
static int ok_pos(double v) { return isfinite(v) && v > 0.0; }
static int ok_vec3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

/* first failing check names its field */
#define SENS_REQ(cond, name)                     \
  do {                                           \
    if (!(cond)) return bad_(bad_field, (name)); \
  } while (0)

int sens_validate_params(const sens_params *p, const char **bad_field) {
  if (p == NULL) return SENS_EINVAL;
  SENS_REQ(ok_flag(p->gnss.enabled), "gnss.enabled");
  SENS_REQ(ok_period(p->gnss.period_s), "gnss.period_s");
  SENS_REQ(ok_sigma(p->gnss.sigma_r_m), "gnss.sigma_r_m");
  SENS_REQ(ok_sigma(p->gnss.sigma_v_mps), "gnss.sigma_v_mps");

  SENS_REQ(ok_flag(p->gyro.enabled), "gyro.enabled");
  SENS_REQ(ok_period(p->gyro.period_s), "gyro.period_s");
  SENS_REQ(ok_sigma(p->gyro.sigma_radps), "gyro.sigma_radps");
  SENS_REQ(ok_sigma(p->gyro.bias0_sigma_radps), "gyro.bias0_sigma_radps");
  SENS_REQ(ok_sigma(p->gyro.bias_rw_radps_rts), "gyro.bias_rw_radps_rts");

  SENS_REQ(ok_flag(p->star.enabled), "star_tracker.enabled");
  SENS_REQ(ok_period(p->star.period_s), "star_tracker.period_s");
  SENS_REQ(ok_sigma(p->star.sigma_rad), "star_tracker.sigma_rad");

  SENS_REQ(ok_flag(p->vision.enabled), "vision.enabled");
  SENS_REQ(ok_period(p->vision.period_s), "vision.period_s");
  SENS_REQ(ok_pos(p->vision.range_max_m), "vision.range_max_m");
  SENS_REQ(ok_pos(p->vision.fov_deg) && p->vision.fov_deg < 180.0, "vision.fov_deg");
  SENS_REQ(ok_sigma(p->vision.cam_x_m), "vision.cam_x_m");
  SENS_REQ(ok_sigma(p->vision.sigma_ref_m), "vision.sigma_ref_m");
  SENS_REQ(ok_pos(p->vision.r_ref_m), "vision.r_ref_m");
  SENS_REQ(ok_sigma(p->vision.sigma_exp) && p->vision.sigma_exp <= 10.0, "vision.sigma_exp");
  SENS_REQ(p->vision.max_targets >= 0 && p->vision.max_targets <= SENS_VISION_MAX,
           "vision.max_targets");

  SENS_REQ(ok_flag(p->mag.enabled), "magnetometer.enabled");
  SENS_REQ(ok_period(p->mag.period_s), "magnetometer.period_s");
  SENS_REQ(ok_sigma(p->mag.sigma_T), "magnetometer.sigma_T");
  SENS_REQ(ok_vec3(p->mag.earth_L_T), "magnetometer.earth_L_T");
  SENS_REQ(ok_vec3(p->mag.pos_B_m), "magnetometer.pos_B_m");

  SENS_REQ(ok_flag(p->enc.enabled), "encoders.enabled");
  SENS_REQ(ok_period(p->enc.period_s), "encoders.period_s");
  SENS_REQ(ok_pos(p->enc.res_q3_rad), "encoders.res_q3_rad");
  SENS_REQ(ok_pos(p->enc.res_q2_rad), "encoders.res_q2_rad");
  SENS_REQ(ok_pos(p->enc.res_x_m), "encoders.res_x_m");

  SENS_REQ(ok_flag(p->latch.enabled), "latches.enabled");
  SENS_REQ(ok_period(p->latch.period_s), "latches.period_s");
  return SENS_OK;
}

/* ---- init / reset / faults -------------------------------------------------- */
int sens_init(sens_state *s, const sens_params *p, uint64_t seed, int32_t agent_id) {
  if (s == NULL || p == NULL) return SENS_EINVAL;
  const int rc = sens_validate_params(p, NULL);
  if (rc != SENS_OK) return rc;
  if (agent_id <= 0) return SENS_EID;
  memset(s, 0, sizeof *s);
  s->seed = seed;
  s->agent_id = agent_id;
  for (int i = 0; i < SENS_COUNT; i++) {
    sens_rng_seed(&s->rng[i], seed, agent_id, SENS_STREAM_BASE + (uint64_t)i);
    s->last_k[i] = -1;
    s->fault[i] = SENS_FAULT_OK;
  }
  /* turn-on bias: the first three deviates of the gyro stream */
  for (int i = 0; i < 3; i++)
    s->gyro_bias_B[i] = p->gyro.bias0_sigma_radps * sens_rng_gauss(&s->rng[SENS_GYRO]);
  return SENS_OK;
}

int sens_reset(sens_state *s, const sens_params *p) {
  if (s == NULL) return SENS_EINVAL;
  return sens_init(s, p, s->seed, s->agent_id);
}

int sens_set_fault_vec(sens_state *s, int sensor, int port, int mode, const double value[3]) {
  if (s == NULL || sensor < 0 || sensor >= SENS_COUNT || mode < 0 || mode >= SENS_N_FAULT_MODES)
    return SENS_EINVAL;
  if (port < -1 || port >= SENS_MAX_EHS || (port >= 0 && sensor != SENS_ENC && sensor != SENS_LATCH))
    return SENS_EINVAL;
  double v[3] = {0.0, 0.0, 0.0}; /* ok, stuck, dropout take no value */
  if (mode == SENS_FAULT_BIAS || mode == SENS_FAULT_NOISE) {
    if (value == NULL) return SENS_EINVAL;
    const int n = mode == SENS_FAULT_BIAS ? 3 : 1;
    for (int a = 0; a < n; a++) {
      if (!isfinite(value[a])) return SENS_ENONFINITE;
      v[a] = value[a];
    }
    if (sensor == SENS_LATCH) return SENS_EFAULT; /* a switch has no bias or noise */
    if (mode == SENS_FAULT_NOISE && v[0] < 0.0) return SENS_EFAULT;
  }
  if (port < 0) {
    s->fault[sensor] = mode;
    memcpy(s->fault_value[sensor], v, sizeof v);
  } else {
    const int j = sensor == SENS_ENC ? 0 : 1;
    s->port_fault[j][port] = mode;
    memcpy(s->port_value[j][port], v, sizeof v);
  }
  return SENS_OK;
}

int sens_set_fault(sens_state *s, int sensor, int mode, double value) {
  const double v[3] = {value, value, value};
  return sens_set_fault_vec(s, sensor, -1, mode, v);
}

void sens_fini(sens_state *s) { (void)s; /* nothing owned */ }

/* ---- digest (FNV-1a 64, as the world's) --------------------------------- */
static uint64_t dg_bytes(uint64_t h, const void *p, size_t n) {
  const unsigned char *c = (const unsigned char *)p;
  for (size_t i = 0; i < n; i++) {
    h ^= c[i];
    h *= UINT64_C(0x100000001b3);
  }
  return h;
}
static uint64_t dg_double(uint64_t h, double x) { return dg_bytes(h, &x, sizeof x); }
static uint64_t dg_i64(uint64_t h, int64_t x) {
  unsigned char b[8];
  for (int i = 0; i < 8; i++) b[i] = (unsigned char)((uint64_t)x >> (8 * i));
  return dg_bytes(h, b, sizeof b);
}

static uint64_t dg_vec(uint64_t h, const double *v, int n) {
  for (int a = 0; a < n; a++) h = dg_double(h, v[a]);
  return h;
}

/* What a STUCK sensor repeats (its last emitted output). */
static uint64_t dg_emitted(uint64_t h, const sens_state *s, int i) {
  const sens_out *e = &s->emitted;
  switch (i) {
  case SENS_GNSS:
    return dg_vec(dg_vec(dg_i64(h, e->gnss.t_ns), e->gnss.r_L, 3), e->gnss.v_L, 3);
  case SENS_GYRO:
    return dg_vec(dg_i64(h, e->gyro.t_ns), e->gyro.w_B, 3);
  case SENS_STAR:
    return dg_vec(dg_i64(h, e->star.t_ns), e->star.q_LB, 4);
  case SENS_VISION:
    h = dg_i64(dg_i64(dg_i64(h, e->vision.t_ns), e->vision.n), e->vision.n_dropped);
    for (int j = 0; j < e->vision.n; j++) {
      const sens_vision_meas *m = &e->vision.m[j];
      h = dg_i64(dg_i64(dg_i64(dg_i64(h, m->owner), m->kind), m->port), m->cam);
      h = dg_double(dg_vec(h, m->p_B, 3), m->sigma_m);
    }
    return h;
  case SENS_MAG:
    return dg_vec(dg_i64(h, e->mag.t_ns), e->mag.b_B_T, 3);
  case SENS_ENC:
    h = dg_i64(h, e->enc.t_ns);
    for (int q = 0; q < SENS_MAX_EHS; q++) {
      h = dg_i64(h, e->enc.port_valid[q]);
      h = dg_double(dg_double(dg_double(h, e->enc.q3_rad[q]), e->enc.q2_rad[q]), e->enc.x_m[q]);
    }
    return h;
  default:
    h = dg_i64(h, e->latch.t_ns);
    for (int q = 0; q < SENS_MAX_EHS; q++) h = dg_i64(dg_i64(h, e->latch.port_valid[q]), e->latch.latched[q]);
    return h;
  }
}

uint64_t sens_digest(const sens_state *s, uint64_t h) {
  h = dg_i64(h, s->have_step);
  h = dg_i64(h, s->last_t_ns);
  for (int i = 0; i < SENS_COUNT; i++) {
    const sens_rng *r = &s->rng[i];
    for (int k = 0; k < 4; k++) h = dg_i64(h, (int64_t)r->s[k]);
    h = dg_i64(h, r->have_cached);
    if (r->have_cached) h = dg_double(h, r->cached);
    h = dg_i64(h, s->last_k[i]);
    h = dg_i64(h, s->have_emitted[i]);
  }
  for (int k = 0; k < 3; k++) h = dg_double(h, s->gyro_bias_B[k]);
  h = dg_i64(h, s->gyro_bias_t_ns);
  h = dg_i64(h, s->gyro_bias_started);
  for (int i = 0; i < SENS_COUNT; i++) {
    if (s->fault[i] == SENS_FAULT_OK) continue;
    h = dg_i64(h, i);
    h = dg_i64(h, s->fault[i]);
    for (int a = 0; a < 3; a++) h = dg_double(h, s->fault_value[i][a]);
    if (s->fault[i] == SENS_FAULT_STUCK) h = dg_emitted(h, s, i);
  }
  for (int j = 0; j < 2; j++)
    for (int q = 0; q < SENS_MAX_EHS; q++) {
      if (s->port_fault[j][q] == SENS_FAULT_OK) continue;
      h = dg_i64(h, 100 + 10 * j + q);
      h = dg_i64(h, s->port_fault[j][q]);
      for (int a = 0; a < 3; a++) h = dg_double(h, s->port_value[j][q][a]);
      if (s->port_fault[j][q] != SENS_FAULT_STUCK) continue;
      h = dg_i64(h, s->have_port_emitted[j][q]);
      if (j == 0)
        for (int a = 0; a < 3; a++) h = dg_double(h, s->enc_port_last[q][a]);
      else
        h = dg_i64(h, s->latch_port_last[q]);
    }
  return h;
}

/* ---- step helpers ------------------------------------------------------------ */
static int64_t period_ns(double period_s) { return (int64_t)llround(period_s * 1e9); }

/* Whether sensor i samples at t (t strictly increasing between calls). */
static int due(sens_state *s, int i, double period_s, int64_t t_ns) {
  const int64_t P = period_ns(period_s);
  const int64_t k = P > 0 ? t_ns / P : t_ns;
  if (k == s->last_k[i]) return 0;
  s->last_k[i] = k;
  return 1;
}

static int check_truth(const sens_truth *in) {
  if (!ok_vec3(in->r_L) || !ok_vec3(in->v_L) || !ok_vec3(in->w_B) || !ok_vec3(in->magnets_L_T))
    return SENS_ENONFINITE;
  for (int i = 0; i < 4; i++)
    if (!isfinite(in->q_LB[i])) return SENS_ENONFINITE;
  const double qn = sqrt(in->q_LB[0] * in->q_LB[0] + in->q_LB[1] * in->q_LB[1] +
                         in->q_LB[2] * in->q_LB[2] + in->q_LB[3] * in->q_LB[3]);
  if (!(fabs(qn - 1.0) <= 1e-6)) return SENS_ETRUTH;
  if (in->n_ehs < 0 || in->n_ehs > SENS_MAX_EHS) return SENS_ETRUTH;
  for (int i = 0; i < in->n_ehs; i++) {
    if (!isfinite(in->ehs_q3_rad[i]) || !isfinite(in->ehs_q2_rad[i]) || !isfinite(in->ehs_x_m[i]))
      return SENS_ENONFINITE;
    if (in->latched[i] != 0 && in->latched[i] != 1) return SENS_ETRUTH;
    if (!ok_vec3(in->cam_ehs_L[i]) || !ok_vec3(in->cam_ehs_dir_L[i])) return SENS_ENONFINITE;
    if (!(fabs(vec_norm(in->cam_ehs_dir_L[i]) - 1.0) <= 1e-6)) return SENS_ETRUTH;
  }
  if (in->n_targets < 0 || (in->n_targets > 0 && in->targets == NULL)) return SENS_ETRUTH;
  for (int j = 0; j < in->n_targets; j++) {
    const sens_target *tg = &in->targets[j];
    if (!ok_vec3(tg->p_L)) return SENS_ENONFINITE;
    if (tg->kind != SENS_TARGET_BUS && tg->kind != SENS_TARGET_TIP) return SENS_ETRUTH;
    if (tg->kind == SENS_TARGET_TIP && (tg->port < 0 || tg->port >= SENS_MAX_EHS))
      return SENS_ETRUTH;
  }
  return SENS_OK;
}

/* fault-dependent factors for the measurement itself */
static double noise_factor(const sens_state *s, int i) {
  return s->fault[i] == SENS_FAULT_NOISE ? s->fault_value[i][0] : 1.0;
}
/* component a of the whole sensor's bias */
static double bias_of(const sens_state *s, int i, int a) {
  return s->fault[i] == SENS_FAULT_BIAS ? s->fault_value[i][a] : 0.0;
}

/* Vision ordering: nearest first; ties by owner, kind, port, camera. */
static int vis_less(double ra, const sens_vision_meas *a, double rb, const sens_vision_meas *b) {
  if (ra != rb) return ra < rb;
  if (a->owner != b->owner) return a->owner < b->owner;
  if (a->kind != b->kind) return a->kind < b->kind;
  if (a->port != b->port) return a->port < b->port;
  return a->cam < b->cam;
}

/* Camera cam's position pc_L (LVLH) and unit look direction u_B (body
 * axes: a face camera's is exactly +-x_B); 0 for an end-effector camera of
 * a port not present. */
static int cam_pose(const sens_vision_params *vp, const sens_truth *in, const double R[3][3],
                    int cam, double pc_L[3], double u_B[3]) {
  if (cam == SENS_CAM_PLUS_X || cam == SENS_CAM_MINUS_X) {
    const double sgn = cam == SENS_CAM_PLUS_X ? 1.0 : -1.0;
    /* r_L + R_LB (sgn cam_x, 0, 0) */
    for (int a = 0; a < 3; a++) pc_L[a] = in->r_L[a] + R[a][0] * sgn * vp->cam_x_m;
    u_B[0] = sgn, u_B[1] = 0.0, u_B[2] = 0.0;
    return 1;
  }
  const int port = cam - SENS_CAM_EHS0;
  if (port < 0 || port >= in->n_ehs) return 0;
  const double *u_L = in->cam_ehs_dir_L[port];
  const double n = vec_norm(u_L);
  for (int a = 0; a < 3; a++) {
    pc_L[a] = in->cam_ehs_L[port][a];
    u_B[a] = (R[0][a] * u_L[0] + R[1][a] * u_L[1] + R[2][a] * u_L[2]) / n; /* R_BL u_L */
  }
  return 1;
}

/* Visible targets into o->m (truth p_B, sorted, at most kmax), the rest
 * counted in n_dropped; r[] gets each kept one's range. */
static void vision_select(const sens_state *s, const sens_vision_params *vp, const sens_truth *in,
                          const double R[3][3], sens_vision_out *o, double r[SENS_VISION_MAX]) {
  const int kmax = vp->max_targets;
  const double cos_half = cos(0.5 * vp->fov_deg * M_PI / 180.0);
  o->n = 0;
  o->n_dropped = 0;
  for (int cam = 0; cam < SENS_N_CAMS; cam++) {
    double pc[3], u[3];
    if (!cam_pose(vp, in, R, cam, pc, u)) continue;
    for (int j = 0; j < in->n_targets; j++) {
      const sens_target *tg = &in->targets[j];
      if (tg->owner == s->agent_id) continue;
      const double d_L[3] = {tg->p_L[0] - pc[0], tg->p_L[1] - pc[1], tg->p_L[2] - pc[2]};
      double d_B[3]; /* R_BL d_L = R^T d_L */
      for (int a = 0; a < 3; a++) d_B[a] = R[0][a] * d_L[0] + R[1][a] * d_L[1] + R[2][a] * d_L[2];
      const double rr = vec_norm(d_B);
      if (!(rr > 0.0 && rr <= vp->range_max_m)) continue;
      if (!(u[0] * d_B[0] + u[1] * d_B[1] + u[2] * d_B[2] >= rr * cos_half)) continue; /* outside the cone */
      sens_vision_meas m;
      memset(&m, 0, sizeof m);
      m.owner = tg->owner;
      m.kind = tg->kind;
      m.port = tg->kind == SENS_TARGET_TIP ? tg->port : -1;
      m.cam = cam;
      for (int a = 0; a < 3; a++) m.p_B[a] = d_B[a];
      /* insertion into the sorted top-kmax list */
      if (o->n == kmax && (kmax == 0 || !vis_less(rr, &m, r[kmax - 1], &o->m[kmax - 1]))) {
        o->n_dropped++;
        continue;
      }
      if (o->n == kmax) {
        o->n--; /* the farthest kept one is evicted */
        o->n_dropped++;
      }
      int pos = o->n;
      while (pos > 0 && vis_less(rr, &m, r[pos - 1], &o->m[pos - 1])) {
        o->m[pos] = o->m[pos - 1];
        r[pos] = r[pos - 1];
        pos--;
      }
      o->m[pos] = m;
      r[pos] = rr;
      o->n++;
    }
  }
}

static double quantise(double v, double res) { return res * round(v / res); }

/* STUCK / DROPOUT / normal emission of one sensor's fresh measurement
 * `fresh` (size n) into `dst`, remembering it in `last`. */
static void emit(sens_state *s, int i, void *dst, void *last, const void *fresh, size_t n) {
  if (s->fault[i] == SENS_FAULT_DROPOUT) return; /* dst stays zero, valid = 0 */
  if (s->fault[i] == SENS_FAULT_STUCK) {
    if (s->have_emitted[i]) memcpy(dst, last, n); /* old values, old stamp, valid = 1 */
    return;
  }
  memcpy(dst, fresh, n);
  memcpy(last, fresh, n);
  s->have_emitted[i] = 1;
}

int sens_step(sens_state *s, const sens_params *p, const sens_truth *in, sens_out *out,
              int64_t t_ns) {
  if (out == NULL) return SENS_EINVAL;
  memset(out, 0, sizeof *out); /* every error path: nothing valid */
  if (s == NULL || p == NULL || in == NULL) return SENS_EINVAL;
  int rc = sens_validate_params(p, NULL);
  if (rc != SENS_OK) return rc;
  if (t_ns < 0 || (s->have_step && t_ns <= s->last_t_ns)) return SENS_ETIME;
  rc = check_truth(in);
  if (rc != SENS_OK) return rc;

  s->have_step = 1;
  s->last_t_ns = t_ns;
  out->t_ns = t_ns;

  double q[4] = {in->q_LB[0], in->q_LB[1], in->q_LB[2], in->q_LB[3]};
  att_quat_normalize(q);
  double R[3][3]; /* R_LB, row-major: v_L = R v_B */
  att_dcm_from_quat(q, R);

  /* GNSS */
  if (p->gnss.enabled && due(s, SENS_GNSS, p->gnss.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_GNSS];
    const double k = noise_factor(s, SENS_GNSS);
    sens_gnss_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    for (int a = 0; a < 3; a++)
      m.r_L[a] = in->r_L[a] + k * p->gnss.sigma_r_m * sens_rng_gauss(g) + bias_of(s, SENS_GNSS, a);
    for (int a = 0; a < 3; a++) m.v_L[a] = in->v_L[a] + k * p->gnss.sigma_v_mps * sens_rng_gauss(g);
    emit(s, SENS_GNSS, &out->gnss, &s->emitted.gnss, &m, sizeof m);
  }

  /* GYRO: bias walk from the previous gyro sample, then white noise */
  if (p->gyro.enabled && due(s, SENS_GYRO, p->gyro.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_GYRO];
    double dt = 0.0;
    if (s->gyro_bias_started) dt = (double)(t_ns - s->gyro_bias_t_ns) * 1e-9;
    s->gyro_bias_started = 1;
    s->gyro_bias_t_ns = t_ns;
    const double walk = p->gyro.bias_rw_radps_rts * sqrt(dt);
    for (int a = 0; a < 3; a++) s->gyro_bias_B[a] += walk * sens_rng_gauss(g);
    const double k = noise_factor(s, SENS_GYRO);
    sens_gyro_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    for (int a = 0; a < 3; a++)
      m.w_B[a] = in->w_B[a] + s->gyro_bias_B[a] + k * p->gyro.sigma_radps * sens_rng_gauss(g) +
                 bias_of(s, SENS_GYRO, a);
    emit(s, SENS_GYRO, &out->gyro, &s->emitted.gyro, &m, sizeof m);
  }

  /* STAR TRACKER: q (x) exp(dtheta_B / 2) */
  if (p->star.enabled && due(s, SENS_STAR, p->star.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_STAR];
    const double k = noise_factor(s, SENS_STAR);
    double dth[3], dq[4];
    for (int a = 0; a < 3; a++) dth[a] = k * p->star.sigma_rad * sens_rng_gauss(g) + bias_of(s, SENS_STAR, a);
    att_quat_from_rotvec(dth, dq);
    sens_star_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    att_quat_mul(q, dq, m.q_LB);
    att_quat_normalize(m.q_LB);
    emit(s, SENS_STAR, &out->star, &s->emitted.star, &m, sizeof m);
  }

  /* VISION */
  if (p->vision.enabled && due(s, SENS_VISION, p->vision.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_VISION];
    const sens_vision_params *vp = &p->vision;
    const double k = noise_factor(s, SENS_VISION);
    sens_vision_out *m = &out->vision; /* built in place; STUCK overwrites it below */
    double r[SENS_VISION_MAX];
    vision_select(s, vp, in, R, m, r);
    for (int j = 0; j < m->n; j++) {
      const double sigma = vp->sigma_ref_m * pow(r[j] / vp->r_ref_m, vp->sigma_exp);
      m->m[j].sigma_m = sigma;
      for (int a = 0; a < 3; a++) m->m[j].p_B[a] += k * sigma * sens_rng_gauss(g) + bias_of(s, SENS_VISION, a);
    }
    m->valid = 1;
    m->t_ns = t_ns;
    if (s->fault[SENS_VISION] == SENS_FAULT_DROPOUT) {
      memset(m, 0, sizeof *m);
    } else if (s->fault[SENS_VISION] == SENS_FAULT_STUCK) {
      if (s->have_emitted[SENS_VISION]) *m = s->emitted.vision;
      else memset(m, 0, sizeof *m);
    } else {
      s->emitted.vision = *m;
      s->have_emitted[SENS_VISION] = 1;
    }
  }

  /* MAGNETOMETER: R_BL (B_earth + B_magnets) */
  if (p->mag.enabled && due(s, SENS_MAG, p->mag.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_MAG];
    const double k = noise_factor(s, SENS_MAG);
    const double bl[3] = {p->mag.earth_L_T[0] + in->magnets_L_T[0],
                          p->mag.earth_L_T[1] + in->magnets_L_T[1],
                          p->mag.earth_L_T[2] + in->magnets_L_T[2]};
    sens_mag_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    for (int a = 0; a < 3; a++)
      m.b_B_T[a] = R[0][a] * bl[0] + R[1][a] * bl[1] + R[2][a] * bl[2] +
                   k * p->mag.sigma_T * sens_rng_gauss(g) + bias_of(s, SENS_MAG, a);
    emit(s, SENS_MAG, &out->mag, &s->emitted.mag, &m, sizeof m);
  }

  /* ENCODERS: quantised; noise only under the NOISE fault (value counts rms) */
  if (p->enc.enabled && due(s, SENS_ENC, p->enc.period_s, t_ns)) {
    sens_rng *g = &s->rng[SENS_ENC];
    const double kw = s->fault[SENS_ENC] == SENS_FAULT_NOISE ? s->fault_value[SENS_ENC][0] : 0.0;
    const sens_enc_params *ep = &p->enc;
    sens_enc_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    m.n_ehs = in->n_ehs;
    for (int i = 0; i < in->n_ehs; i++) {
      const double n3 = sens_rng_gauss(g), n2 = sens_rng_gauss(g), nx = sens_rng_gauss(g);
      const int pf = s->port_fault[0][i];
      const double *pv = s->port_value[0][i];
      /* bias (J1 x, J2, J3): the port's plus the sensor's; noise: the port's, else the sensor's */
      const double k = pf == SENS_FAULT_NOISE ? pv[0] : kw;
      double b[3];
      for (int a = 0; a < 3; a++) b[a] = (pf == SENS_FAULT_BIAS ? pv[a] : 0.0) + bias_of(s, SENS_ENC, a);
      m.q3_rad[i] = quantise(in->ehs_q3_rad[i] + b[2] + k * ep->res_q3_rad * n3, ep->res_q3_rad);
      m.q2_rad[i] = quantise(in->ehs_q2_rad[i] + b[1] + k * ep->res_q2_rad * n2, ep->res_q2_rad);
      m.x_m[i] = quantise(in->ehs_x_m[i] + b[0] + k * ep->res_x_m * nx, ep->res_x_m);
      m.port_valid[i] = 1;
      if (pf == SENS_FAULT_DROPOUT || (pf == SENS_FAULT_STUCK && !s->have_port_emitted[0][i])) {
        m.port_valid[i] = 0;
        m.q3_rad[i] = m.q2_rad[i] = m.x_m[i] = 0.0;
      } else if (pf == SENS_FAULT_STUCK) {
        m.q3_rad[i] = s->enc_port_last[i][0];
        m.q2_rad[i] = s->enc_port_last[i][1];
        m.x_m[i] = s->enc_port_last[i][2];
      } else {
        s->enc_port_last[i][0] = m.q3_rad[i];
        s->enc_port_last[i][1] = m.q2_rad[i];
        s->enc_port_last[i][2] = m.x_m[i];
        s->have_port_emitted[0][i] = 1;
      }
    }
    emit(s, SENS_ENC, &out->enc, &s->emitted.enc, &m, sizeof m);
  }

  /* LATCH SWITCHES: passed through */
  if (p->latch.enabled && due(s, SENS_LATCH, p->latch.period_s, t_ns)) {
    sens_latch_out m;
    memset(&m, 0, sizeof m);
    m.valid = 1;
    m.t_ns = t_ns;
    m.n_ehs = in->n_ehs;
    for (int i = 0; i < in->n_ehs; i++) {
      const int pf = s->port_fault[1][i];
      m.port_valid[i] = 1;
      m.latched[i] = in->latched[i];
      if (pf == SENS_FAULT_DROPOUT || (pf == SENS_FAULT_STUCK && !s->have_port_emitted[1][i])) {
        m.port_valid[i] = 0;
        m.latched[i] = 0;
      } else if (pf == SENS_FAULT_STUCK) {
        m.latched[i] = s->latch_port_last[i];
      } else {
        s->latch_port_last[i] = m.latched[i];
        s->have_port_emitted[1][i] = 1;
      }
    }
    emit(s, SENS_LATCH, &out->latch, &s->emitted.latch, &m, sizeof m);
  }
  return SENS_OK;
}

/* ---- scenario keys (sens_param_set) ----------------------------------- */

typedef struct sens_field {
  const char *name;
  size_t off;
  int is_int;
} sens_field;

#define SF_D(sec, f) {#sec "." #f, offsetof(sens_params, sec.f), 0}
#define SF_I(sec, f) {#sec "." #f, offsetof(sens_params, sec.f), 1}
#define SF_DN(name, sec, f) {name "." #f, offsetof(sens_params, sec.f), 0}
#define SF_IN(name, sec, f) {name "." #f, offsetof(sens_params, sec.f), 1}
static const sens_field k_fields[] = {
    SF_I(gnss, enabled), SF_D(gnss, period_s), SF_D(gnss, sigma_r_m), SF_D(gnss, sigma_v_mps),
    SF_I(gyro, enabled), SF_D(gyro, period_s), SF_D(gyro, sigma_radps),
    SF_D(gyro, bias0_sigma_radps), SF_D(gyro, bias_rw_radps_rts),
    SF_IN("star_tracker", star, enabled), SF_DN("star_tracker", star, period_s),
    SF_DN("star_tracker", star, sigma_rad),
    SF_I(vision, enabled), SF_D(vision, period_s), SF_D(vision, range_max_m), SF_D(vision, fov_deg),
    SF_D(vision, cam_x_m), SF_D(vision, sigma_ref_m), SF_D(vision, r_ref_m), SF_D(vision, sigma_exp),
    SF_I(vision, max_targets),
    SF_IN("magnetometer", mag, enabled), SF_DN("magnetometer", mag, period_s),
    SF_DN("magnetometer", mag, sigma_T),
    SF_IN("encoders", enc, enabled), SF_DN("encoders", enc, period_s), SF_DN("encoders", enc, res_q3_rad),
    SF_DN("encoders", enc, res_q2_rad), SF_DN("encoders", enc, res_x_m),
    SF_IN("latches", latch, enabled), SF_DN("latches", latch, period_s),
};

const char *sens_param_name(size_t i) {
  return i < sizeof k_fields / sizeof k_fields[0] ? k_fields[i].name : NULL;
}

int sens_param_set(sens_params *p, const char *name, double value) {
  if (!p || !name || !isfinite(value)) return SENS_EPARAM;
  for (size_t i = 0; i < sizeof k_fields / sizeof k_fields[0]; i++) {
    if (strcmp(k_fields[i].name, name) != 0) continue;
    char *base = (char *)p + k_fields[i].off;
    if (k_fields[i].is_int) {
      if (value != floor(value) || fabs(value) > 1e6) return SENS_EPARAM;
      *(int *)(void *)base = (int)value;
    } else {
      *(double *)(void *)base = value;
    }
    return SENS_OK;
  }
  return SENS_EPARAM;
}
