/* test_sensors.c — tests of model/sensors (sens_).
 *
 * Checks are against the specification, never against the module's own
 * earlier output: hand-computed RNG reference values, closed-form rotations,
 * the geometry of the camera cones, the sigma law, and statistics.
 *
 * Statistical bounds.  For n independent N(mu, sigma^2) samples the sample
 * mean has standard deviation sigma / sqrt(n) and the sample standard
 * deviation s has standard deviation ~ sigma / sqrt(2 (n - 1)); every check
 * allows 5 of those ("5 sigma of the estimator": a false alarm chance of
 * ~6e-7 per check; the seeds are fixed, so a pass is reproducible).  Other
 * estimators state their own variance where they are used.
 *
 * One ctest per case: `test_sensors <case>`.
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "att.h"
#include "sd_test.h"
#include "sensors.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define CAM_X 0.12315 /* [m] half of the 246.3 mm bus width (Table I) */

/* ------------------------------------------------------------------ helpers */

/* Welford running mean / variance. */
typedef struct stat {
  double n, mean, m2;
} stat;

static void st_add(stat *s, double x) {
  s->n += 1.0;
  const double d = x - s->mean;
  s->mean += d / s->n;
  s->m2 += d * (x - s->mean);
}
static double st_std(const stat *s) { return sqrt(s->m2 / (s->n - 1.0)); }

/* mean within 5 sigma/sqrt(n) of mu, std within 5 sigma/sqrt(2(n-1)) of sigma */
static void check_gauss(const char *what, const stat *s, double mu, double sigma) {
  const double bm = 5.0 * sigma / sqrt(s->n), bs = 5.0 * sigma / sqrt(2.0 * (s->n - 1.0));
  const double sd = st_std(s);
  printf("%-22s n=%.0f mean=%+.4e (expect %+.4e +- %.2e)  std=%.5e (expect %.5e +- %.2e)\n", what,
         s->n, s->mean, mu, bm, sd, sigma, bs);
  if (!(fabs(s->mean - mu) <= bm) || !(fabs(sd - sigma) <= bs)) {
    fprintf(stderr, "  ^ %s outside its 5-sigma bounds\n", what);
    sd_test_failed = 1;
  }
}

static void truth_zero(sens_truth *t) {
  memset(t, 0, sizeof *t);
  t->q_LB[0] = 1.0;
  for (int k = 0; k < SENS_MAX_EHS; k++) t->cam_ehs_dir_L[k][0] = 1.0; /* a valid unit vector */
}

/* End-effector cameras of ports 0..n_ehs-1 at b_B (body axes, from the bus
 * origin) looking along u_B (unit), both per port, into t's LVLH fields
 * with t's attitude and position. */
static void truth_cams(sens_truth *t, const double b_B[][3], const double u_B[][3]) {
  double R[3][3];
  att_dcm_from_quat(t->q_LB, R);
  for (int k = 0; k < t->n_ehs; k++)
    for (int a = 0; a < 3; a++) {
      t->cam_ehs_L[k][a] = t->r_L[a] + R[a][0] * b_B[k][0] + R[a][1] * b_B[k][1] + R[a][2] * b_B[k][2];
      t->cam_ehs_dir_L[k][a] = R[a][0] * u_B[k][0] + R[a][1] * u_B[k][1] + R[a][2] * u_B[k][2];
    }
}

/* Every sensor off but `keep` (bit mask of 1 << sens_sensor). */
static void only(sens_params *p, unsigned keep) {
  p->gnss.enabled = (keep >> SENS_GNSS) & 1u;
  p->gyro.enabled = (keep >> SENS_GYRO) & 1u;
  p->star.enabled = (keep >> SENS_STAR) & 1u;
  p->vision.enabled = (keep >> SENS_VISION) & 1u;
  p->mag.enabled = (keep >> SENS_MAG) & 1u;
  p->enc.enabled = (keep >> SENS_ENC) & 1u;
  p->latch.enabled = (keep >> SENS_LATCH) & 1u;
}
#define BIT(s) (1u << (s))

/* FNV-1a over the bits of every field. */
static void h_bytes(uint64_t *h, const void *p, size_t n) {
  const unsigned char *c = p;
  for (size_t i = 0; i < n; i++) {
    *h ^= c[i];
    *h *= UINT64_C(0x100000001b3);
  }
}
static void h_d(uint64_t *h, const double *v, int n) {
  for (int i = 0; i < n; i++) {
    uint64_t b;
    memcpy(&b, &v[i], sizeof b);
    h_bytes(h, &b, sizeof b);
  }
}
static void h_i64(uint64_t *h, int64_t v) { h_bytes(h, &v, sizeof v); }

static uint64_t dig_gnss(const sens_gnss_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_d(&h, o->r_L, 3), h_d(&h, o->v_L, 3);
  return h;
}
static uint64_t dig_gyro(const sens_gyro_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_d(&h, o->w_B, 3);
  return h;
}
static uint64_t dig_star(const sens_star_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_d(&h, o->q_LB, 4);
  return h;
}
static uint64_t dig_vision(const sens_vision_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_i64(&h, o->n), h_i64(&h, o->n_dropped);
  for (int j = 0; j < o->n; j++) {
    const sens_vision_meas *m = &o->m[j];
    h_i64(&h, m->owner), h_i64(&h, m->kind), h_i64(&h, m->port), h_i64(&h, m->cam);
    h_d(&h, m->p_B, 3), h_d(&h, &m->sigma_m, 1);
  }
  return h;
}
static uint64_t dig_mag(const sens_mag_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_d(&h, o->b_B_T, 3);
  return h;
}
static uint64_t dig_enc(const sens_enc_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_i64(&h, o->n_ehs);
  for (int i = 0; i < SENS_MAX_EHS; i++) h_i64(&h, o->port_valid[i]);
  h_d(&h, o->q3_rad, SENS_MAX_EHS), h_d(&h, o->q2_rad, SENS_MAX_EHS), h_d(&h, o->x_m, SENS_MAX_EHS);
  return h;
}
static uint64_t dig_latch(const sens_latch_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->valid), h_i64(&h, o->t_ns), h_i64(&h, o->n_ehs);
  for (int i = 0; i < SENS_MAX_EHS; i++) h_i64(&h, o->latched[i]), h_i64(&h, o->port_valid[i]);
  return h;
}
static uint64_t dig_sensor(const sens_out *o, int i) {
  switch (i) {
  case SENS_GNSS: return dig_gnss(&o->gnss);
  case SENS_GYRO: return dig_gyro(&o->gyro);
  case SENS_STAR: return dig_star(&o->star);
  case SENS_VISION: return dig_vision(&o->vision);
  case SENS_MAG: return dig_mag(&o->mag);
  case SENS_ENC: return dig_enc(&o->enc);
  default: return dig_latch(&o->latch);
  }
}
static uint64_t dig_out(const sens_out *o) {
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  h_i64(&h, o->t_ns);
  for (int i = 0; i < SENS_COUNT; i++) {
    const uint64_t d = dig_sensor(o, i);
    h_bytes(&h, &d, sizeof d);
  }
  return h;
}
static int n_valid(const sens_out *o) {
  return o->gnss.valid + o->gyro.valid + o->star.valid + o->vision.valid + o->mag.valid +
         o->enc.valid + o->latch.valid;
}

/* A moving scene, a pure function of the tick k: own cubesat 1 tumbling
 * slowly, two EHS moving, agent 2 ahead of its +x camera with bus and tips,
 * agent 3 behind its -x camera, and own targets (skipped). */
#define SCENE_NT 7
static void scene(int k, sens_truth *t, sens_target tg[SCENE_NT]) {
  const double ts = 0.1 * k;
  truth_zero(t);
  t->r_L[0] = 1.0 + 0.01 * ts, t->r_L[1] = 2.0, t->r_L[2] = 3.0 - 0.02 * ts;
  t->v_L[0] = 0.01, t->v_L[2] = -0.02;
  const double rv[3] = {0.001 * ts, -0.002 * ts, 0.0015 * ts};
  att_quat_from_rotvec(rv, t->q_LB);
  t->w_B[0] = 0.001, t->w_B[1] = -0.002, t->w_B[2] = 0.0015;
  t->magnets_L_T[0] = 1e-6 * cos(ts), t->magnets_L_T[1] = 2e-6, t->magnets_L_T[2] = -1e-6;
  t->n_ehs = 2;
  for (int i = 0; i < 2; i++) {
    t->ehs_q3_rad[i] = 0.01 * ts * (i + 1);
    t->ehs_q2_rad[i] = 0.02 * ts;
    t->ehs_x_m[i] = 0.19 + 0.03 * ts;
    t->latched[i] = (k / 50 + i) % 2;
  }
  /* the two +x ports' cameras, booms swung 0.3 rad outboard (+-y_B) */
  const double cb[2][3] = {{0.3, 0.1, 0.0}, {0.3, -0.1, 0.0}};
  const double cu[2][3] = {{cos(0.3), sin(0.3), 0.0}, {cos(0.3), -sin(0.3), 0.0}};
  truth_cams(t, cb, cu);
  const sens_target src[SCENE_NT] = {
      {2, SENS_TARGET_BUS, 0, {9.0, 2.3, 3.1}},   {2, SENS_TARGET_TIP, 0, {7.0, 2.4, 3.0}},
      {2, SENS_TARGET_TIP, 1, {7.0, 1.6, 3.0}},   {3, SENS_TARGET_BUS, 0, {-6.0, 2.0, 2.5}},
      {3, SENS_TARGET_TIP, 3, {-4.0, 2.2, 2.9}},  {1, SENS_TARGET_TIP, 0, {3.0, 2.0, 3.0}},
      {4, SENS_TARGET_BUS, 0, {1.0, 30.0, 3.0}}};
  memcpy(tg, src, sizeof src);
  t->targets = tg;
  t->n_targets = SCENE_NT;
}

/* Digest of ticks 0..n-1 of the scene at 10 Hz. */
static uint64_t scene_digest(const sens_params *p, uint64_t seed, int32_t id, int n) {
  sens_state s;
  sens_out o;
  sens_truth t;
  sens_target tg[SCENE_NT];
  uint64_t h = UINT64_C(0xcbf29ce484222325);
  if (sens_init(&s, p, seed, id) != SENS_OK) return 0;
  for (int k = 0; k < n; k++) {
    scene(k, &t, tg);
    if (sens_step(&s, p, &t, &o, (int64_t)k * 100000000) != SENS_OK) return 0;
    const uint64_t d = dig_out(&o);
    h_bytes(&h, &d, sizeof d);
  }
  return h;
}

/* ------------------------------------------------------------------ RNG */

static void rng_reference(void) {
  /* splitmix64 from state 0: first output 0xE220A8397B1DCDAF (Vigna's
   * reference implementation; widely quoted test value). */
  uint64_t x = 0;
  SD_CHECK(sens_splitmix64(&x) == UINT64_C(0xE220A8397B1DCDAF));
  SD_CHECK(x == UINT64_C(0x9E3779B97F4A7C15));
  /* xoshiro256** from s = {1, 2, 3, 4}, by hand from the algorithm:
   * 1st: rotl(2*5, 7)*9 = 1280*9 = 11520; state -> {7, 0, 262146, rotl(6,45)}
   * 2nd: rotl(0, 7)*9 = 0; state -> {7^rotl(6,45), 262149, 262149, 6<<26}
   * 3rd: rotl(262149*5, 7)*9 = 167775360*9 = 1509978240. */
  sens_rng r;
  memset(&r, 0, sizeof r);
  r.s[0] = 1, r.s[1] = 2, r.s[2] = 3, r.s[3] = 4;
  SD_CHECK(sens_rng_u64(&r) == UINT64_C(11520));
  SD_CHECK(sens_rng_u64(&r) == UINT64_C(0));
  SD_CHECK(sens_rng_u64(&r) == UINT64_C(1509978240));
  /* uniforms in [0, 1), 53-bit grid */
  sens_rng_seed(&r, 42, 1, 7);
  double umin = 1.0, umax = 0.0;
  stat su = {0, 0, 0};
  const int n = 200000;
  for (int i = 0; i < n; i++) {
    const double u = sens_rng_uniform(&r);
    SD_CHECK(u >= 0.0 && u < 1.0);
    SD_CHECK(u * 0x1.0p53 == floor(u * 0x1.0p53));
    umin = fmin(umin, u), umax = fmax(umax, u);
    st_add(&su, u);
  }
  /* U(0,1): mean 1/2, std 1/sqrt(12); the sample std's std is sqrt((mu4 - s^4)
   * / (4 n s^2)) with mu4 = 1/80: 0.0745/sqrt(n) */
  const double bs = 5.0 * sqrt((1.0 / 80.0 - 1.0 / 144.0) / (4.0 * n / 12.0));
  printf("uniform: mean=%.6f (0.5 +- %.1e) std=%.6f (%.6f +- %.1e) min=%.2e max=1-%.2e\n",
         su.mean, 5.0 / sqrt(12.0 * n), st_std(&su), 1.0 / sqrt(12.0), bs, umin, 1.0 - umax);
  SD_CHECK_NEAR(su.mean, 0.5, 5.0 / sqrt(12.0 * n));
  SD_CHECK_NEAR(st_std(&su), 1.0 / sqrt(12.0), bs);
}

static void rng_gauss(void) {
  sens_rng r;
  sens_rng_seed(&r, 12345, 3, 1);
  const int n = 1000000;
  double m1 = 0, m2 = 0, m4 = 0, in1 = 0, lag = 0, prev = 0;
  for (int i = 0; i < n; i++) {
    const double z = sens_rng_gauss(&r);
    m1 += z, m2 += z * z, m4 += z * z * z * z;
    in1 += fabs(z) < 1.0;
    lag += z * prev; /* pairs from one polar draw must be uncorrelated too */
    prev = z;
  }
  m1 /= n, m2 /= n, m4 /= n, in1 /= n, lag /= n;
  /* N(0,1): E z = 0 (sd 1/sqrt n), E z^2 = 1 (sd sqrt(2/n)), E z^4 = 3 (sd
   * sqrt(96/n): E z^8 = 105), P(|z|<1) = erf(1/sqrt 2) (binomial sd),
   * E z_i z_{i+1} = 0 (sd 1/sqrt n) */
  const double p1 = erf(1.0 / sqrt(2.0));
  printf("gauss n=%d: mean=%+.2e var=%.5f kurt=%.4f P(|z|<1)=%.5f (%.5f) lag1=%+.2e\n", n, m1, m2,
         m4, in1, p1, lag);
  SD_CHECK_NEAR(m1, 0.0, 5.0 / sqrt(n));
  SD_CHECK_NEAR(m2, 1.0, 5.0 * sqrt(2.0 / n));
  SD_CHECK_NEAR(m4, 3.0, 5.0 * sqrt(96.0 / n));
  SD_CHECK_NEAR(in1, p1, 5.0 * sqrt(p1 * (1.0 - p1) / n));
  SD_CHECK_NEAR(lag, 0.0, 5.0 / sqrt(n));
}

/* ------------------------------------------------------------------ determinism */

static void determinism(void) {
  sens_params p;
  sens_default_params(&p);
  const uint64_t a = scene_digest(&p, 7, 1, 300), b = scene_digest(&p, 7, 1, 300);
  const uint64_t c = scene_digest(&p, 7, 2, 300), d = scene_digest(&p, 8, 1, 300);
  printf("digest seed 7 agent 1: %016" PRIx64 " / again %016" PRIx64 "; agent 2 %016" PRIx64
         "; seed 8 %016" PRIx64 "\n",
         a, b, c, d);
  SD_CHECK(a != 0 && a == b);
  SD_CHECK(a != c && a != d && c != d);

  /* streams differ between sensors and agents: the first deviates */
  sens_rng r1, r2, r3;
  sens_rng_seed(&r1, 7, 1, SENS_STREAM_BASE + SENS_GNSS);
  sens_rng_seed(&r2, 7, 1, SENS_STREAM_BASE + SENS_GYRO);
  sens_rng_seed(&r3, 7, 2, SENS_STREAM_BASE + SENS_GNSS);
  const uint64_t x1 = sens_rng_u64(&r1), x2 = sens_rng_u64(&r2), x3 = sens_rng_u64(&r3);
  SD_CHECK(x1 != x2 && x1 != x3 && x2 != x3);

  /* one sensor's noise does not depend on the others being enabled or
   * faulted: every sensor alone gives bit-identical outputs to the run with
   * all on and another sensor faulted (noise x4), over 300 ticks */
  sens_state all, one;
  sens_out oa, oo;
  sens_truth t;
  sens_target tg[SCENE_NT];
  for (int i = 0; i < SENS_COUNT; i++) {
    const int other = i == SENS_VISION ? SENS_GNSS : SENS_VISION;
    sens_params q = p;
    only(&q, BIT(i));
    SD_CHECK(sens_init(&all, &p, 7, 1) == SENS_OK);
    SD_CHECK(sens_set_fault(&all, other, SENS_FAULT_NOISE, 4.0) == SENS_OK);
    SD_CHECK(sens_init(&one, &q, 7, 1) == SENS_OK);
    int same = 1, nv = 0;
    for (int k = 0; k < 300; k++) {
      scene(k, &t, tg);
      sens_step(&all, &p, &t, &oa, (int64_t)k * 100000000);
      sens_step(&one, &q, &t, &oo, (int64_t)k * 100000000);
      same &= dig_sensor(&oa, i) == dig_sensor(&oo, i);
      nv += n_valid(&oo);
    }
    printf("%-13s alone == all on, %s faulted: %s (%d valid samples)\n", sens_sensor_name(i),
           sens_sensor_name(other), same ? "yes" : "NO", nv);
    SD_CHECK(same && nv > 0);
  }
}

/* Helper (not a ctest): prints the scene digest, for determinism_processes. */
static void digest_print(void) {
  sens_params p;
  sens_default_params(&p);
  printf("digest %016" PRIx64 "\n", scene_digest(&p, 99, 5, 400));
}

static void determinism_processes(void) {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  SD_CHECK(n > 0);
  if (n <= 0) return;
  exe[n] = '\0';
  sens_params p;
  sens_default_params(&p);
  const uint64_t here = scene_digest(&p, 99, 5, 400);
  for (int run = 0; run < 2; run++) {
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "'%s' digest_print", exe);
    FILE *f = popen(cmd, "r");
    SD_CHECK(f != NULL);
    if (f == NULL) return;
    uint64_t there = 0;
    const int got = fscanf(f, "digest %" SCNx64, &there);
    const int rc = pclose(f);
    printf("process %d: digest %016" PRIx64 ", this process %016" PRIx64 "\n", run, there, here);
    SD_CHECK(got == 1 && rc == 0);
    SD_CHECK(there == here && here != 0);
  }
}

/* ------------------------------------------------------------------ statistics */

static void gnss_stats(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_GNSS));
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  const double r[3] = {100.0, -50.0, 3.0}, v[3] = {0.1, 0.2, -0.3};
  memcpy(t.r_L, r, sizeof r), memcpy(t.v_L, v, sizeof v);
  SD_CHECK(sens_init(&s, &p, 1, 1) == SENS_OK);
  stat sr[3] = {{0}}, sv[3] = {{0}};
  double cxy = 0, crv = 0;
  const int n = 20000;
  for (int k = 0; k < n; k++) {
    SD_CHECK(sens_step(&s, &p, &t, &o, (int64_t)k * 1000000000) == SENS_OK);
    SD_CHECK(o.gnss.valid == 1);
    for (int a = 0; a < 3; a++) st_add(&sr[a], o.gnss.r_L[a] - r[a]), st_add(&sv[a], o.gnss.v_L[a] - v[a]);
    cxy += (o.gnss.r_L[0] - r[0]) * (o.gnss.r_L[1] - r[1]) / (0.5 * 0.5);
    crv += (o.gnss.r_L[2] - r[2]) * (o.gnss.v_L[2] - v[2]) / (0.5 * 0.05);
  }
  const char *nr[3] = {"gnss.r_x [m]", "gnss.r_y [m]", "gnss.r_z [m]"};
  const char *nv[3] = {"gnss.v_x [m/s]", "gnss.v_y [m/s]", "gnss.v_z [m/s]"};
  for (int a = 0; a < 3; a++) check_gauss(nr[a], &sr[a], 0.0, 0.5), check_gauss(nv[a], &sv[a], 0.0, 0.05);
  /* normalised cross-correlations: 0 with sd 1/sqrt(n) */
  printf("gnss corr(rx, ry)=%+.2e corr(rz, vz)=%+.2e (0 +- %.1e)\n", cxy / n, crv / n, 5.0 / sqrt(n));
  SD_CHECK_NEAR(cxy / n, 0.0, 5.0 / sqrt(n));
  SD_CHECK_NEAR(crv / n, 0.0, 5.0 / sqrt(n));
}

static void gyro_stats(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_GYRO));
  p.gyro.bias_rw_radps_rts = 0.0;
  const double w[3] = {0.01, -0.02, 0.005};
  sens_truth t;
  truth_zero(&t);
  memcpy(t.w_B, w, sizeof w);
  sens_out o;

  /* turn-on bias across 4000 agents, white noise off: b0 ~ N(0, 1e-4^2),
   * constant in time without a walk */
  sens_params pb = p;
  pb.gyro.sigma_radps = 0.0;
  stat sb[3] = {{0}};
  const int na = 4000;
  for (int id = 1; id <= na; id++) {
    sens_state s;
    sens_init(&s, &pb, 11, id);
    double first[3];
    for (int k = 0; k < 5; k++) {
      sens_step(&s, &pb, &t, &o, (int64_t)k * 100000000);
      for (int a = 0; a < 3; a++) {
        if (k == 0) first[a] = o.gyro.w_B[a];
        SD_CHECK(o.gyro.w_B[a] == first[a]);
      }
    }
    for (int a = 0; a < 3; a++) st_add(&sb[a], first[a] - w[a]);
  }
  const char *nb[3] = {"gyro.b0_x [rad/s]", "gyro.b0_y [rad/s]", "gyro.b0_z [rad/s]"};
  for (int a = 0; a < 3; a++) check_gauss(nb[a], &sb[a], 0.0, 1e-4);

  /* white noise of one agent: minus its bias, which the noise-free twin
   * (same seed: same b0, the same draws) reads exactly */
  sens_state s, twin;
  sens_init(&s, &p, 11, 1);
  sens_init(&twin, &pb, 11, 1);
  sens_out ot;
  stat sw[3] = {{0}};
  const int n = 20000;
  for (int k = 0; k < n; k++) {
    sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
    sens_step(&twin, &pb, &t, &ot, (int64_t)k * 100000000);
    SD_CHECK(o.gyro.valid && o.gyro.t_ns == (int64_t)k * 100000000);
    for (int a = 0; a < 3; a++) st_add(&sw[a], o.gyro.w_B[a] - ot.gyro.w_B[a]);
  }
  const char *nw[3] = {"gyro.white_x [rad/s]", "gyro.white_y [rad/s]", "gyro.white_z [rad/s]"};
  for (int a = 0; a < 3; a++) check_gauss(nw[a], &sw[a], 0.0, 1e-4);
}

static void gyro_bias_walk(void) {
  /* b(t) = b0 + walk: with b0 = 0 and no white noise the output minus the
   * rate is the walk; Var = q^2 (t - t_first) must grow linearly (std as
   * sqrt t), increments independent.  2000 agents, 10 Hz, to 40 s. */
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_GYRO));
  p.gyro.sigma_radps = 0.0;
  p.gyro.bias0_sigma_radps = 0.0;
  const double q = 1e-5; /* [rad/s/sqrt(s)] */
  p.gyro.bias_rw_radps_rts = q;
  sens_truth t;
  truth_zero(&t);
  t.w_B[2] = 0.1;
  const int na = 2000;
  const double T1 = 10.0, T2 = 40.0;
  stat s1 = {0, 0, 0}, s2 = {0, 0, 0};
  double cov = 0;
  for (int id = 1; id <= na; id++) {
    sens_state s;
    sens_out o;
    sens_init(&s, &p, 5, id);
    double b1 = 0, b2 = 0;
    for (int k = 0; k <= 400; k++) {
      sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
      if (k == 0) SD_CHECK(o.gyro.w_B[0] == 0.0 && o.gyro.w_B[2] == 0.1); /* no walk yet */
      if (k == 100) b1 = o.gyro.w_B[0];
      if (k == 400) b2 = o.gyro.w_B[0];
    }
    st_add(&s1, b1), st_add(&s2, b2);
    cov += b1 * (b2 - b1);
  }
  check_gauss("gyro.walk(10 s)", &s1, 0.0, q * sqrt(T1));
  check_gauss("gyro.walk(40 s)", &s2, 0.0, q * sqrt(T2));
  /* E[b1 (b2 - b1)] = 0, sd q^2 sqrt(T1 (T2 - T1)) / sqrt(n) */
  const double sdc = q * q * sqrt(T1 * (T2 - T1)) / sqrt(na);
  printf("gyro.walk std ratio 40 s / 10 s = %.4f (sqrt 4 = 2); cov(b10, b40-b10) = %+.3e (0 +- %.1e)\n",
         st_std(&s2) / st_std(&s1), cov / na, 5.0 * sdc);
  SD_CHECK_NEAR(cov / na, 0.0, 5.0 * sdc);
}

static void star_stats(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_STAR));
  p.star.period_s = 0.0;
  sens_truth t;
  truth_zero(&t);
  const double rpy[3] = {0.3, -1.1, 2.5};
  att_quat_from_euler(rpy, t.q_LB);
  sens_state s;
  sens_out o;
  sens_init(&s, &p, 3, 2);
  stat se[3] = {{0}};
  const int n = 20000;
  double qc[4], dq[4], rv[3];
  att_quat_conj(t.q_LB, qc);
  for (int k = 0; k < n; k++) {
    sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
    const double *m = o.star.q_LB;
    SD_CHECK_NEAR(m[0] * m[0] + m[1] * m[1] + m[2] * m[2] + m[3] * m[3], 1.0, 1e-14);
    SD_CHECK(m[0] * t.q_LB[0] + m[1] * t.q_LB[1] + m[2] * t.q_LB[2] + m[3] * t.q_LB[3] > 0.99);
    att_quat_mul(qc, m, dq); /* body-frame error: q^-1 (x) q_meas */
    att_rotvec_from_quat(dq, rv);
    for (int a = 0; a < 3; a++) st_add(&se[a], rv[a]);
  }
  const char *ne[3] = {"star.dtheta_x [rad]", "star.dtheta_y [rad]", "star.dtheta_z [rad]"};
  for (int a = 0; a < 3; a++) check_gauss(ne[a], &se[a], 0.0, 5e-5);
}

/* ------------------------------------------------------------------ rates */

static void rates(void) {
  sens_params p;
  sens_default_params(&p);
  sens_state s;
  sens_out o;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&s, &p, 1, 1);
  int cnt[SENS_COUNT] = {0};
  int64_t last_gnss = -1;
  /* 10 Hz control ticks for 100 s */
  for (int k = 0; k <= 1000; k++) {
    const int64_t tk = (int64_t)k * 100000000;
    scene(k, &t, tg);
    SD_CHECK(sens_step(&s, &p, &t, &o, tk) == SENS_OK);
    SD_CHECK(o.t_ns == tk);
    const int v[SENS_COUNT] = {o.gnss.valid, o.gyro.valid, o.star.valid, o.vision.valid,
                               o.mag.valid, o.enc.valid, o.latch.valid};
    const int64_t st[SENS_COUNT] = {o.gnss.t_ns, o.gyro.t_ns, o.star.t_ns, o.vision.t_ns,
                                    o.mag.t_ns, o.enc.t_ns, o.latch.t_ns};
    for (int i = 0; i < SENS_COUNT; i++) {
      cnt[i] += v[i];
      SD_CHECK(v[i] ? st[i] == tk : st[i] == 0); /* own stamp = the truth's time */
    }
    SD_CHECK(o.gnss.valid == (k % 10 == 0)); /* exactly on the whole seconds */
    SD_CHECK(o.star.valid == (k % 2 == 0));  /* 5 Hz */
    if (o.gnss.valid) {
      if (last_gnss >= 0) SD_CHECK(tk - last_gnss == 1000000000);
      last_gnss = tk;
    } else {
      /* no sample: zeros, never the last value */
      SD_CHECK(o.gnss.r_L[0] == 0.0 && o.gnss.r_L[1] == 0.0 && o.gnss.v_L[2] == 0.0);
    }
  }
  printf("10 Hz ticks, 0..100 s: gnss %d star %d gyro %d vision %d mag %d enc %d latch %d samples\n",
         cnt[0], cnt[2], cnt[1], cnt[3], cnt[4], cnt[5], cnt[6]);
  SD_CHECK(cnt[SENS_GNSS] == 101 && cnt[SENS_STAR] == 501);
  SD_CHECK(cnt[SENS_GYRO] == 1001 && cnt[SENS_VISION] == 1001 && cnt[SENS_MAG] == 1001);
  SD_CHECK(cnt[SENS_ENC] == 1001 && cnt[SENS_LATCH] == 1001);

  /* ticks not aligned with the period (dt = 1/3 s): one GNSS sample per
   * second, on the first tick at or after each whole second */
  sens_init(&s, &p, 1, 1);
  const int64_t dt = 333333333;
  int ng = 0;
  for (int k = 0; k <= 300; k++) {
    const int64_t tk = (int64_t)k * dt;
    scene(k, &t, tg);
    sens_step(&s, &p, &t, &o, tk);
    if (o.gnss.valid) {
      SD_CHECK(o.gnss.t_ns == tk);
      SD_CHECK(tk >= (int64_t)ng * 1000000000 && tk - (int64_t)ng * 1000000000 < dt);
      ng++;
    }
  }
  printf("1/3 s ticks, 0..%.9f s: %d gnss samples (one per whole second 0..99)\n", 300.0 * (double)dt * 1e-9, ng);
  SD_CHECK(ng == 100);
}

static void time_errors(void) {
  sens_params p;
  sens_default_params(&p);
  sens_state s, twin;
  sens_out o, ot;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&s, &p, 2, 1);
  sens_init(&twin, &p, 2, 1);
  scene(0, &t, tg);
  SD_CHECK(sens_step(&s, &p, &t, &o, -1) == SENS_ETIME); /* negative */
  SD_CHECK(n_valid(&o) == 0);
  SD_CHECK(sens_step(&s, &p, &t, &o, 0) == SENS_OK);
  sens_step(&twin, &p, &t, &ot, 0);
  SD_CHECK(sens_step(&s, &p, &t, &o, 0) == SENS_ETIME); /* the same tick again */
  SD_CHECK(n_valid(&o) == 0 && o.t_ns == 0);
  scene(1, &t, tg);
  SD_CHECK(sens_step(&s, &p, &t, &o, 100000000) == SENS_OK);
  sens_step(&twin, &p, &t, &ot, 100000000);
  SD_CHECK(sens_step(&s, &p, &t, &o, 50000000) == SENS_ETIME); /* older */
  SD_CHECK(n_valid(&o) == 0);
  /* the rejected steps left no trace: bit-identical to the twin */
  int same = 1;
  for (int k = 2; k < 40; k++) {
    scene(k, &t, tg);
    sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
    sens_step(&twin, &p, &t, &ot, (int64_t)k * 100000000);
    same &= dig_out(&o) == dig_out(&ot);
  }
  SD_CHECK(same);
  printf("negative, repeated, older t_ns rejected (%s); state untouched: %s\n",
         sens_strerror(SENS_ETIME), same ? "yes" : "no");
}

/* ------------------------------------------------------------------ vision */

/* Vision alone, every step, noise off unless asked; own bus at r0 with q. */
static void vision_setup(sens_params *p, int noisy) {
  sens_default_params(p);
  only(p, BIT(SENS_VISION));
  p->vision.period_s = 0.0;
  if (!noisy) p->vision.sigma_ref_m = 0.0;
}

/* The single target `tg` seen from own pose (r0, q): count and first meas. */
static int see(const sens_params *p, const double r0[3], const double q[4], sens_target tg,
               sens_vision_meas *m) {
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  memcpy(t.r_L, r0, 3 * sizeof(double));
  memcpy(t.q_LB, q, 4 * sizeof(double));
  t.targets = &tg;
  t.n_targets = 1;
  sens_init(&s, p, 1, 1);
  if (sens_step(&s, p, &t, &o, 0) != SENS_OK || !o.vision.valid) return -1;
  if (m != NULL && o.vision.n > 0) *m = o.vision.m[0];
  return o.vision.n;
}

static void vision_range(void) {
  sens_params p;
  vision_setup(&p, 0);
  const double r0[3] = {1.0, 2.0, 3.0}, q0[4] = {1, 0, 0, 0};
  sens_vision_meas m;
  sens_target tg = {2, SENS_TARGET_TIP, 1, {0, 0, 0}};
  /* +x camera at r0 + (CAM_X, 0, 0): 14.99 m seen, 15.01 m not */
  tg.p_L[0] = r0[0] + CAM_X + 14.99, tg.p_L[1] = r0[1], tg.p_L[2] = r0[2];
  SD_CHECK(see(&p, r0, q0, tg, &m) == 1);
  SD_CHECK(m.owner == 2 && m.kind == SENS_TARGET_TIP && m.port == 1 && m.cam == SENS_CAM_PLUS_X);
  SD_CHECK_NEAR(m.p_B[0], 14.99, 1e-12);
  SD_CHECK_NEAR(m.p_B[1], 0.0, 1e-12);
  SD_CHECK_NEAR(m.p_B[2], 0.0, 1e-12);
  tg.p_L[0] = r0[0] + CAM_X + 15.01;
  SD_CHECK(see(&p, r0, q0, tg, NULL) == 0);
  /* the range counts from the camera, not the bus centre: 15.05 m from the
   * centre is 14.927 m from the camera */
  tg.p_L[0] = r0[0] + 15.05;
  SD_CHECK(see(&p, r0, q0, tg, &m) == 1);
  SD_CHECK_NEAR(m.p_B[0], 15.05 - CAM_X, 1e-12);
  tg.p_L[0] = r0[0] + 15.2; /* 15.077 m from the camera */
  SD_CHECK(see(&p, r0, q0, tg, NULL) == 0);
  /* -x camera, bus target: 14.99 m seen (port reported -1), 15.01 m not */
  sens_target tb = {3, SENS_TARGET_BUS, 2, {r0[0] - CAM_X - 14.99, r0[1], r0[2]}};
  SD_CHECK(see(&p, r0, q0, tb, &m) == 1);
  SD_CHECK(m.cam == SENS_CAM_MINUS_X && m.port == -1 && m.kind == SENS_TARGET_BUS);
  SD_CHECK_NEAR(m.p_B[0], -14.99, 1e-12);
  tb.p_L[0] = r0[0] - CAM_X - 15.01;
  SD_CHECK(see(&p, r0, q0, tb, NULL) == 0);
  /* rotated: 90 deg about z puts +x_B along +y_L; the camera follows */
  const double qz[4] = {cos(M_PI / 4), 0, 0, sin(M_PI / 4)};
  tg.p_L[0] = r0[0], tg.p_L[1] = r0[1] + CAM_X + 10.0, tg.p_L[2] = r0[2] + 0.5;
  SD_CHECK(see(&p, r0, qz, tg, &m) == 1);
  SD_CHECK(m.cam == SENS_CAM_PLUS_X);
  SD_CHECK_NEAR(m.p_B[0], 10.0, 1e-12);
  SD_CHECK_NEAR(m.p_B[1], 0.0, 1e-12);
  SD_CHECK_NEAR(m.p_B[2], 0.5, 1e-12);
  tg.p_L[0] = r0[0] + 10.0, tg.p_L[1] = r0[1], tg.p_L[2] = r0[2]; /* along -y_B now */
  SD_CHECK(see(&p, r0, qz, tg, NULL) == 0);
  /* own targets are never reported */
  sens_target own = {1, SENS_TARGET_TIP, 0, {r0[0] + 3.0, r0[1], r0[2]}};
  SD_CHECK(see(&p, r0, q0, own, NULL) == 0);
  printf("range gate: 14.99 m seen, 15.01 m not (both cameras); range from the camera; "
         "rotated camera follows the body; own targets skipped\n");
}

static void vision_cone(void) {
  sens_params p;
  vision_setup(&p, 0);
  const double r0[3] = {-4.0, 1.0, 0.5};
  const double rpy[3] = {0.4, -0.3, 1.2};
  double q[4], R[3][3];
  att_quat_from_euler(rpy, q);
  att_dcm_from_quat(q, R);
  const double cam0_B[3] = {CAM_X, 0, 0};
  /* target at 10 m from camera 0 along a direction at `ang` from +x_B in the
   * plane at azimuth `az` about x_B */
  const double angs[4] = {29.9, 30.1, 0.0, 100.0};
  const int expect[4] = {1, 0, 1, 0};
  const double azs[3] = {0.0, 90.0, 225.0};
  for (int ia = 0; ia < 3; ia++) {
    for (int j = 0; j < 4; j++) {
      const double a = angs[j] * M_PI / 180.0, az = azs[ia] * M_PI / 180.0;
      const double d_B[3] = {10.0 * cos(a), 10.0 * sin(a) * cos(az), 10.0 * sin(a) * sin(az)};
      double pB[3], pL[3];
      for (int k = 0; k < 3; k++) pB[k] = cam0_B[k] + d_B[k];
      for (int k = 0; k < 3; k++) pL[k] = r0[k] + R[k][0] * pB[0] + R[k][1] * pB[1] + R[k][2] * pB[2];
      sens_target tg = {6, SENS_TARGET_TIP, 0, {pL[0], pL[1], pL[2]}};
      sens_vision_meas m;
      const int n = see(&p, r0, q, tg, &m);
      printf("  half angle %5.1f deg, azimuth %5.1f deg: %s\n", angs[j], azs[ia], n ? "seen" : "not seen");
      SD_CHECK(n == expect[j]);
      if (n == 1) {
        SD_CHECK(m.cam == SENS_CAM_PLUS_X);
        for (int k = 0; k < 3; k++) SD_CHECK_NEAR(m.p_B[k], d_B[k], 1e-12);
      }
    }
  }
  /* directly behind camera 0 (1 m): not camera 0's; camera 1 sees it at
   * 1 - 2 CAM_X ahead */
  double pL[3];
  const double pB[3] = {CAM_X - 1.0, 0, 0};
  for (int k = 0; k < 3; k++) pL[k] = r0[k] + R[k][0] * pB[0] + R[k][1] * pB[1] + R[k][2] * pB[2];
  sens_target tg = {6, SENS_TARGET_BUS, 0, {pL[0], pL[1], pL[2]}};
  sens_vision_meas m;
  SD_CHECK(see(&p, r0, q, tg, &m) == 1);
  SD_CHECK(m.cam == SENS_CAM_MINUS_X);
  SD_CHECK_NEAR(m.p_B[0], -(1.0 - 2.0 * CAM_X), 1e-12);
  SD_CHECK_NEAR(m.p_B[1], 0.0, 1e-12);
}

/* The end-effector cameras: port 1's boom swung 40 deg outboard (toward
 * -y_B) from a rotated bus; a target on the boom axis is seen by that
 * camera alone (3 m: the face camera's cone, 30 deg about +x_B, misses it),
 * p_B = the camera-to-target vector in body axes; 40 deg off the axis it is
 * not; a boom folded (looking along the face normal +x_B) sees what lies
 * ahead of the face; own targets are skipped even at the camera; a partner
 * tip 3 cm ahead of the tip is seen; ports >= n_ehs have no camera. */
static void vision_ehs_cameras(void) {
  sens_params p;
  vision_setup(&p, 0);
  const double r0[3] = {2.0, -1.0, 0.5}, rpy[3] = {0.3, -0.2, 0.9};
  double q[4], R[3][3];
  att_quat_from_euler(rpy, q);
  att_dcm_from_quat(q, R);
  const double a40 = 40.0 * M_PI / 180.0; /* J2 of port 1 */
  const double cb[2][3] = {{0.35, 0.06, 0.0}, {0.35, -0.06, 0.0}};
  const double cu[2][3] = {{1.0, 0.0, 0.0}, {cos(a40), -sin(a40), 0.0}}; /* port 0 folded */
  sens_truth t;
  truth_zero(&t);
  memcpy(t.r_L, r0, sizeof r0);
  memcpy(t.q_LB, q, sizeof q);
  t.n_ehs = 2;
  truth_cams(&t, cb, cu);
  /* a point at range rr from port k's camera at angle ang (from its axis,
   * in the x-y plane of the body, toward -y_B for ang > 0) */
  double pts[5][3];
  const struct { int k; double ang_deg, rr; } at[5] = {
      {1, 0.0, 3.0}, {1, 40.0, 3.0}, {0, 0.0, 6.0}, {0, 0.0, 0.0}, {1, 0.0, 0.03}};
  for (int i = 0; i < 5; i++) {
    const double base = atan2(cu[at[i].k][1], cu[at[i].k][0]) - at[i].ang_deg * M_PI / 180.0;
    const double dB[3] = {at[i].rr * cos(base), at[i].rr * sin(base), 0.0};
    double pB[3];
    for (int a = 0; a < 3; a++) pB[a] = cb[at[i].k][a] + dB[a];
    for (int a = 0; a < 3; a++) pts[i][a] = r0[a] + R[a][0] * pB[0] + R[a][1] * pB[1] + R[a][2] * pB[2];
  }
  sens_target tg[5] = {{2, SENS_TARGET_BUS, 0, {0}},
                       {3, SENS_TARGET_BUS, 0, {0}},
                       {4, SENS_TARGET_TIP, 2, {0}},
                       {1, SENS_TARGET_TIP, 0, {0}},  /* own tip, at port 0's camera */
                       {5, SENS_TARGET_TIP, 3, {0}}}; /* partner tip 3 cm ahead of port 1's */
  for (int i = 0; i < 5; i++) memcpy(tg[i].p_L, pts[i], sizeof pts[i]);
  t.targets = tg;
  t.n_targets = 5;
  sens_state s;
  sens_out o;
  SD_CHECK(sens_init(&s, &p, 1, 1) == SENS_OK);
  SD_CHECK(sens_step(&s, &p, &t, &o, 0) == SENS_OK && o.vision.valid);
  int seen[6][SENS_N_CAMS];
  memset(seen, 0, sizeof seen);
  for (int j = 0; j < o.vision.n; j++) {
    const sens_vision_meas *m = &o.vision.m[j];
    SD_CHECK(m->owner >= 1 && m->owner <= 5 && m->cam >= 0 && m->cam < SENS_N_CAMS);
    if (m->owner < 1 || m->owner > 5 || m->cam < 0 || m->cam >= SENS_N_CAMS) continue;
    seen[m->owner][m->cam]++;
    printf("  owner %d kind %d seen by camera %d at %.3f m\n", m->owner, m->kind, m->cam,
           sqrt(m->p_B[0] * m->p_B[0] + m->p_B[1] * m->p_B[1] + m->p_B[2] * m->p_B[2]));
    if (m->cam == SENS_CAM_EHS0 || m->cam == SENS_CAM_EHS1) { /* camera -> target, body axes */
      static const int pt_of_owner[6] = {-1, 3, 0, 1, 2, 4};
      const int k = m->cam - SENS_CAM_EHS0, i = pt_of_owner[m->owner];
      for (int a = 0; a < 3; a++) {
        const double d_L[3] = {pts[i][0] - t.cam_ehs_L[k][0], pts[i][1] - t.cam_ehs_L[k][1],
                               pts[i][2] - t.cam_ehs_L[k][2]};
        SD_CHECK_NEAR(m->p_B[a], R[0][a] * d_L[0] + R[1][a] * d_L[1] + R[2][a] * d_L[2], 1e-12);
      }
    }
  }
  /* on the deployed boom's axis: its camera, not the face camera's cone */
  SD_CHECK(seen[2][SENS_CAM_EHS1] == 1 && seen[2][SENS_CAM_PLUS_X] == 0 && seen[2][SENS_CAM_EHS0] == 0);
  /* 40 deg off the boom (80 deg off +x_B): no camera */
  for (int c = 0; c < SENS_N_CAMS; c++) SD_CHECK(seen[3][c] == 0);
  /* ahead of the folded boom: its camera (along the face normal) and the face camera, not
   * the deployed one (41 deg off its axis) */
  SD_CHECK(seen[4][SENS_CAM_EHS0] == 1 && seen[4][SENS_CAM_PLUS_X] == 1 && seen[4][SENS_CAM_EHS1] == 0);
  /* own target: never */
  for (int c = 0; c < SENS_N_CAMS; c++) SD_CHECK(seen[1][c] == 0);
  /* the partner's tip 3 cm ahead of the tip */
  SD_CHECK(seen[5][SENS_CAM_EHS1] == 1);
  SD_CHECK(o.vision.m[0].owner == 5 && o.vision.m[0].cam == SENS_CAM_EHS1);
  SD_CHECK_NEAR(o.vision.m[0].p_B[0], 0.03 * cos(a40), 1e-12);
  SD_CHECK_NEAR(o.vision.m[0].p_B[1], -0.03 * sin(a40), 1e-12);
  /* one port: the camera of port 1 is gone (its truth fields ignored) */
  t.n_ehs = 1;
  SD_CHECK(sens_step(&s, &p, &t, &o, 1) == SENS_OK);
  int n_ehs0 = 0;
  for (int j = 0; j < o.vision.n; j++) {
    SD_CHECK(o.vision.m[j].cam != SENS_CAM_EHS1);
    n_ehs0 += o.vision.m[j].cam == SENS_CAM_EHS0;
  }
  SD_CHECK(o.vision.n > 0 && n_ehs0 == 1); /* owner 4 by the folded boom's camera */
  /* a camera direction not unit is refused */
  t.n_ehs = 2;
  t.cam_ehs_dir_L[1][0] *= 1.01;
  SD_CHECK(sens_step(&s, &p, &t, &o, 2) == SENS_ETRUTH);
  printf("end-effector cameras: on the boom axis seen by it, 40 deg off not, folded looks along "
         "the face normal, own skipped, a tip 3 cm ahead seen, ports >= n_ehs none\n");
}

static void vision_sigma_law(void) {
  sens_params p;
  vision_setup(&p, 1);
  const double r0[3] = {0, 0, 0}, q0[4] = {1, 0, 0, 0};
  /* reported sigma = 1 cm (r / 5 m)^2, r from the camera */
  const double rs[5] = {1.0, 2.5, 5.0, 10.0, 14.9};
  for (int i = 0; i < 5; i++) {
    /* direction (0.96, 0.28, 0): 16.3 deg off the boresight */
    sens_target tg = {2, SENS_TARGET_BUS, 0, {CAM_X + rs[i] * 0.96, rs[i] * 0.28, 0.0}};
    sens_vision_meas m;
    SD_CHECK(see(&p, r0, q0, tg, &m) == 1);
    const double expect = 0.01 * (rs[i] / 5.0) * (rs[i] / 5.0);
    printf("  r = %5.2f m: sigma = %.6e m (1 cm (r/5)^2 = %.6e)\n", rs[i], m.sigma_m, expect);
    SD_CHECK_NEAR(m.sigma_m, expect, 1e-15 * expect);
  }
  /* statistics at 2 m (1.6 mm) and 10 m (4 cm), on a rotated bus */
  const double rpy[3] = {-0.7, 0.2, 0.9};
  double q[4], R[3][3];
  att_quat_from_euler(rpy, q);
  att_dcm_from_quat(q, R);
  const double rr[2] = {2.0, 10.0};
  for (int i = 0; i < 2; i++) {
    const double d_B[3] = {-rr[i] * 0.9, rr[i] * 0.3, rr[i] * sqrt(1.0 - 0.81 - 0.09)}; /* cam 1 */
    const double pB[3] = {-CAM_X + d_B[0], d_B[1], d_B[2]};
    sens_target tg = {4, SENS_TARGET_TIP, 3, {0, 0, 0}};
    const double rown[3] = {2.0, -3.0, 1.0};
    for (int k = 0; k < 3; k++) tg.p_L[k] = rown[k] + R[k][0] * pB[0] + R[k][1] * pB[1] + R[k][2] * pB[2];
    sens_state s;
    sens_out o;
    sens_truth t;
    truth_zero(&t);
    memcpy(t.r_L, rown, sizeof rown), memcpy(t.q_LB, q, sizeof q);
    t.targets = &tg, t.n_targets = 1;
    sens_init(&s, &p, 21, 1);
    stat se[3] = {{0}};
    const int n = 20000;
    for (int k = 0; k < n; k++) {
      sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
      SD_CHECK(o.vision.valid && o.vision.n == 1 && o.vision.m[0].cam == SENS_CAM_MINUS_X);
      for (int a = 0; a < 3; a++) st_add(&se[a], o.vision.m[0].p_B[a] - d_B[a]);
    }
    const double sig = 0.01 * (rr[i] / 5.0) * (rr[i] / 5.0);
    char name[64];
    for (int a = 0; a < 3; a++) {
      snprintf(name, sizeof name, "vision r=%.0fm axis %d", rr[i], a);
      check_gauss(name, &se[a], 0.0, sig);
    }
  }
}

static void vision_max_targets(void) {
  sens_params p;
  vision_setup(&p, 0);
  const double r0[3] = {0, 0, 0}, q0[4] = {1, 0, 0, 0};
  /* 24 targets of agents 2..25 in the +x cone at ranges 2, 2.5, ... 13.5 m,
   * given in a scrambled order, plus 3 at one point (a tie), plus own ones */
  sens_target tg[32];
  int n = 0;
  for (int j = 0; j < 24; j++) {
    const int jj = (j * 7) % 24; /* 7 is prime to 24: a permutation */
    const double r = 2.0 + 0.5 * jj;
    sens_target x = {2 + jj, SENS_TARGET_BUS, 0, {CAM_X + r * 0.96, r * 0.28, 0.0}}; /* 16 deg off */
    tg[n++] = x;
  }
  const double tie[3] = {CAM_X + 2.2, 0.0, 0.3};
  const sens_target t3[3] = {{9, SENS_TARGET_TIP, 1, {tie[0], tie[1], tie[2]}},
                             {9, SENS_TARGET_BUS, 0, {tie[0], tie[1], tie[2]}},
                             {7, SENS_TARGET_TIP, 2, {tie[0], tie[1], tie[2]}}};
  for (int j = 0; j < 3; j++) tg[n++] = t3[j];
  const sens_target own = {1, SENS_TARGET_BUS, 0, {CAM_X + 1.0, 0, 0}};
  tg[n++] = own;
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  memcpy(t.r_L, r0, sizeof r0), memcpy(t.q_LB, q0, sizeof q0);
  t.targets = tg, t.n_targets = n;
  sens_init(&s, &p, 1, 1);
  SD_CHECK(sens_step(&s, &p, &t, &o, 0) == SENS_OK);
  printf("27 visible + 1 own: n=%d dropped=%d; order:", o.vision.n, o.vision.n_dropped);
  for (int j = 0; j < o.vision.n; j++) printf(" %d%c%d", o.vision.m[j].owner, o.vision.m[j].kind ? 't' : 'b', o.vision.m[j].port);
  printf("\n");
  SD_CHECK(o.vision.n == 16 && o.vision.n_dropped == 11);
  /* ranges 2.0 (agent 2), then the tie at |(2.2, 0, 0.3)| = 2.2204 m ordered
   * agent 7 tip, agent 9 bus, agent 9 tip, then 2.5 m (agent 3) ... */
  SD_CHECK(o.vision.m[0].owner == 2);
  SD_CHECK(o.vision.m[1].owner == 7 && o.vision.m[1].kind == SENS_TARGET_TIP && o.vision.m[1].port == 2);
  SD_CHECK(o.vision.m[2].owner == 9 && o.vision.m[2].kind == SENS_TARGET_BUS && o.vision.m[2].port == -1);
  SD_CHECK(o.vision.m[3].owner == 9 && o.vision.m[3].kind == SENS_TARGET_TIP && o.vision.m[3].port == 1);
  for (int j = 4; j < 16; j++) SD_CHECK(o.vision.m[j].owner == 3 + (j - 4)); /* 2.5 .. 8.0 m */
  for (int j = 1; j < 16; j++) SD_CHECK(vec_norm(o.vision.m[j].p_B) >= vec_norm(o.vision.m[j - 1].p_B));
  /* a smaller cap and zero */
  p.vision.max_targets = 3;
  sens_init(&s, &p, 1, 1);
  sens_step(&s, &p, &t, &o, 0);
  SD_CHECK(o.vision.n == 3 && o.vision.n_dropped == 24 && o.vision.m[2].owner == 9);
  p.vision.max_targets = 0;
  sens_init(&s, &p, 1, 1);
  sens_step(&s, &p, &t, &o, 0);
  SD_CHECK(o.vision.valid == 1 && o.vision.n == 0 && o.vision.n_dropped == 27);
}

/* ------------------------------------------------------------------ magnetometer */

static void mag_rotation(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_MAG));
  p.mag.period_s = 0.0;
  p.mag.sigma_T = 0.0;
  const double e[3] = {1e-5, 2e-5, 3e-5}, bm[3] = {0.5e-5, 0.0, -1e-5};
  memcpy(p.mag.earth_L_T, e, sizeof e);
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  memcpy(t.magnets_L_T, bm, sizeof bm);
  /* identity: B_B = B_earth + B_magnets */
  sens_init(&s, &p, 1, 1);
  sens_step(&s, &p, &t, &o, 0);
  for (int a = 0; a < 3; a++) SD_CHECK_NEAR(o.mag.b_B_T[a], e[a] + bm[a], 1e-19);
  /* 90 deg about z: x_B = y_L, y_B = -x_L, so B_B = (B_y, -B_x, B_z) of the
   * LVLH total (1.5, 2, 2) e-5 -> (2, -1.5, 2) e-5 */
  const double qz[4] = {cos(M_PI / 4), 0, 0, sin(M_PI / 4)};
  memcpy(t.q_LB, qz, sizeof qz);
  sens_step(&s, &p, &t, &o, 1);
  SD_CHECK_NEAR(o.mag.b_B_T[0], 2e-5, 1e-19);
  SD_CHECK_NEAR(o.mag.b_B_T[1], -1.5e-5, 1e-19);
  SD_CHECK_NEAR(o.mag.b_B_T[2], 2e-5, 1e-19);
  /* 120 deg about (1,1,1): x_B = y_L, y_B = z_L, z_B = x_L -> (B_y, B_z, B_x) */
  const double q3[4] = {0.5, 0.5, 0.5, 0.5};
  memcpy(t.q_LB, q3, sizeof q3);
  sens_step(&s, &p, &t, &o, 2);
  printf("mag, 120 deg about (1,1,1): b_B = (%.6e, %.6e, %.6e) T, expect (2e-5, 2e-5, 1.5e-5)\n",
         o.mag.b_B_T[0], o.mag.b_B_T[1], o.mag.b_B_T[2]);
  SD_CHECK_NEAR(o.mag.b_B_T[0], 2e-5, 1e-19);
  SD_CHECK_NEAR(o.mag.b_B_T[1], 2e-5, 1e-19);
  SD_CHECK_NEAR(o.mag.b_B_T[2], 1.5e-5, 1e-19);
  /* the caller's field alone (Earth field zero) and the default Earth field
   * (30 uT along +z_L) alone: |b_B| preserved at any attitude */
  const double rpy[3] = {1.0, 0.5, -2.0};
  att_quat_from_euler(rpy, t.q_LB);
  sens_params pd;
  sens_default_params(&pd);
  only(&pd, BIT(SENS_MAG));
  pd.mag.period_s = 0.0, pd.mag.sigma_T = 0.0;
  memset(t.magnets_L_T, 0, sizeof t.magnets_L_T);
  sens_init(&s, &pd, 1, 1);
  sens_step(&s, &pd, &t, &o, 0);
  double R[3][3];
  att_dcm_from_quat(t.q_LB, R);
  /* b_B . (R^T e_z) = 30 uT: the field lies along the body image of z_L */
  SD_CHECK_NEAR(o.mag.b_B_T[0] * R[2][0] + o.mag.b_B_T[1] * R[2][1] + o.mag.b_B_T[2] * R[2][2], 3e-5, 1e-19);
  SD_CHECK_NEAR(vec_norm(o.mag.b_B_T), 3e-5, 1e-19);

  /* noise: default 100 nT per axis */
  p.mag.sigma_T = 1e-7;
  memcpy(t.magnets_L_T, bm, sizeof bm);
  memcpy(t.q_LB, q3, sizeof q3);
  sens_init(&s, &p, 17, 3);
  const double expect[3] = {2e-5, 2e-5, 1.5e-5};
  stat sb[3] = {{0}};
  for (int k = 0; k < 20000; k++) {
    sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
    for (int a = 0; a < 3; a++) st_add(&sb[a], o.mag.b_B_T[a] - expect[a]);
  }
  const char *nb[3] = {"mag.noise_x [T]", "mag.noise_y [T]", "mag.noise_z [T]"};
  for (int a = 0; a < 3; a++) check_gauss(nb[a], &sb[a], 0.0, 1e-7);
}

/* ------------------------------------------------------------------ encoders, latches */

static void encoders_latches(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_ENC) | BIT(SENS_LATCH));
  const double r3 = 2.0 * M_PI / 16384.0, rx = 1e-3;
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  sens_init(&s, &p, 1, 1);
  sens_rng g;
  sens_rng_seed(&g, 1234, 1, 1);
  stat e3 = {0, 0, 0}, ex = {0, 0, 0};
  const int n = 20000;
  for (int k = 0; k < n; k++) {
    t.n_ehs = 4;
    for (int i = 0; i < 4; i++) {
      t.ehs_q3_rad[i] = M_PI * (2.0 * sens_rng_uniform(&g) - 1.0);
      t.ehs_q2_rad[i] = 2.9 * (2.0 * sens_rng_uniform(&g) - 1.0);
      t.ehs_x_m[i] = 0.19 + 4.8 * sens_rng_uniform(&g);
      t.latched[i] = (k >> i) & 1;
    }
    sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
    SD_CHECK(o.enc.valid && o.enc.n_ehs == 4 && o.latch.valid && o.latch.n_ehs == 4);
    for (int i = 0; i < 4; i++) {
      const double d3 = o.enc.q3_rad[i] - t.ehs_q3_rad[i], d2 = o.enc.q2_rad[i] - t.ehs_q2_rad[i];
      const double dx = o.enc.x_m[i] - t.ehs_x_m[i];
      /* on the grid, within half a count */
      SD_CHECK(fabs(d3) <= 0.5 * r3 * (1 + 1e-9) && fabs(d2) <= 0.5 * r3 * (1 + 1e-9));
      SD_CHECK(fabs(dx) <= 0.5 * rx * (1 + 1e-9));
      SD_CHECK_NEAR(o.enc.q3_rad[i] / r3, floor(o.enc.q3_rad[i] / r3 + 0.5), 1e-6);
      SD_CHECK_NEAR(o.enc.x_m[i] / rx, floor(o.enc.x_m[i] / rx + 0.5), 1e-6);
      SD_CHECK(o.latch.latched[i] == t.latched[i]);
      st_add(&e3, d3 / r3), st_add(&ex, dx / rx);
    }
  }
  /* quantisation error in counts ~ U(-1/2, 1/2): mean 0 (sd 1/sqrt(12 n)),
   * std 1/sqrt(12) (sd of s: sqrt((1/80 - 1/144) / (4 n / 12))) */
  const double N = e3.n, bs = 5.0 * sqrt((1.0 / 80.0 - 1.0 / 144.0) / (4.0 * N / 12.0));
  printf("enc q3 error [counts] mean=%+.2e std=%.5f; x error mean=%+.2e std=%.5f (1/sqrt 12 = %.5f +- %.1e)\n",
         e3.mean, st_std(&e3), ex.mean, st_std(&ex), 1.0 / sqrt(12.0), bs);
  SD_CHECK_NEAR(e3.mean, 0.0, 5.0 / sqrt(12.0 * N));
  SD_CHECK_NEAR(ex.mean, 0.0, 5.0 / sqrt(12.0 * N));
  SD_CHECK_NEAR(st_std(&e3), 1.0 / sqrt(12.0), bs);
  SD_CHECK_NEAR(st_std(&ex), 1.0 / sqrt(12.0), bs);
  /* exact grid values pass unchanged; ports beyond n_ehs are zero */
  t.n_ehs = 2;
  t.ehs_q3_rad[0] = 100 * r3, t.ehs_q2_rad[0] = -7 * r3, t.ehs_x_m[0] = 4.5;
  t.ehs_q3_rad[1] = 0.4 * r3, t.ehs_q2_rad[1] = 0.6 * r3, t.ehs_x_m[1] = 0.1904;
  t.latched[0] = 1, t.latched[1] = 0;
  sens_step(&s, &p, &t, &o, (int64_t)n * 100000000);
  SD_CHECK_NEAR(o.enc.q3_rad[0], 100 * r3, 1e-15);
  SD_CHECK_NEAR(o.enc.q2_rad[0], -7 * r3, 1e-15);
  SD_CHECK_NEAR(o.enc.x_m[0], 4.5, 1e-15);
  SD_CHECK(o.enc.q3_rad[1] == 0.0);
  SD_CHECK_NEAR(o.enc.q2_rad[1], r3, 1e-15);
  SD_CHECK_NEAR(o.enc.x_m[1], 0.190, 1e-15);
  SD_CHECK(o.enc.n_ehs == 2 && o.latch.latched[0] == 1 && o.latch.latched[1] == 0);
  SD_CHECK(o.enc.q3_rad[2] == 0.0 && o.enc.x_m[3] == 0.0 && o.latch.latched[2] == 0 && o.latch.latched[3] == 0);
}

/* ------------------------------------------------------------------ faults */

/* Run the scene with a fault on `sensor` from tick k0 to k1 (exclusive) in
 * one state and none in a twin of the same seed; call `cmp` every tick. */
typedef void (*cmp_fn)(int k, int faulted, const sens_out *f, const sens_out *ok, const sens_truth *t,
                       void *ctx);
static void fault_run(const sens_params *p, int sensor, int mode, double value, int k0, int k1, int n,
                      cmp_fn cmp, void *ctx) {
  sens_state sf, so;
  sens_out of, oo;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&sf, p, 31, 1);
  sens_init(&so, p, 31, 1);
  for (int k = 0; k < n; k++) {
    if (k == k0) SD_CHECK(sens_set_fault(&sf, sensor, mode, value) == SENS_OK);
    if (k == k1) SD_CHECK(sens_set_fault(&sf, sensor, SENS_FAULT_OK, 0.0) == SENS_OK);
    scene(k, &t, tg);
    SD_CHECK(sens_step(&sf, p, &t, &of, (int64_t)k * 100000000) == SENS_OK);
    SD_CHECK(sens_step(&so, p, &t, &oo, (int64_t)k * 100000000) == SENS_OK);
    cmp(k, k >= k0 && k < k1, &of, &oo, &t, ctx);
  }
}

typedef struct bias_ctx {
  int sensor;
  double b;
  int checked, same_after;
} bias_ctx;

static void cmp_bias(int k, int faulted, const sens_out *f, const sens_out *o, const sens_truth *t, void *ctx) {
  bias_ctx *c = ctx;
  (void)k, (void)t;
  if (!faulted) {
    c->same_after &= dig_sensor(f, c->sensor) == dig_sensor(o, c->sensor);
    return;
  }
  const double b = c->b, tol = 1e-9 * fabs(b);
  switch (c->sensor) {
  case SENS_GNSS:
    if (!o->gnss.valid) return;
    for (int a = 0; a < 3; a++) {
      SD_CHECK_NEAR(f->gnss.r_L[a] - o->gnss.r_L[a], b, tol);
      SD_CHECK(f->gnss.v_L[a] == o->gnss.v_L[a]);
    }
    break;
  case SENS_GYRO:
    for (int a = 0; a < 3; a++) SD_CHECK_NEAR(f->gyro.w_B[a] - o->gyro.w_B[a], b, tol);
    break;
  case SENS_VISION:
    SD_CHECK(f->vision.n == o->vision.n && f->vision.n > 0);
    for (int j = 0; j < f->vision.n; j++) {
      SD_CHECK(f->vision.m[j].sigma_m == o->vision.m[j].sigma_m);
      for (int a = 0; a < 3; a++) SD_CHECK_NEAR(f->vision.m[j].p_B[a] - o->vision.m[j].p_B[a], b, 1e-12);
    }
    break;
  case SENS_MAG:
    if (!o->mag.valid) return;
    for (int a = 0; a < 3; a++) SD_CHECK_NEAR(f->mag.b_B_T[a] - o->mag.b_B_T[a], b, tol + 1e-20);
    break;
  case SENS_ENC:
    for (int i = 0; i < t->n_ehs; i++) {
      SD_CHECK_NEAR(f->enc.q3_rad[i] - o->enc.q3_rad[i], b, 1e-12);
      SD_CHECK_NEAR(f->enc.q2_rad[i] - o->enc.q2_rad[i], b, 1e-12);
      SD_CHECK_NEAR(f->enc.x_m[i] - o->enc.x_m[i], b, 1e-12);
    }
    break;
  default:
    break;
  }
  c->checked++;
}

static void fault_bias(void) {
  sens_params p;
  sens_default_params(&p);
  const int sensors[5] = {SENS_GNSS, SENS_GYRO, SENS_VISION, SENS_MAG, SENS_ENC};
  const double r3 = 2.0 * M_PI / 16384.0;
  const double vals[5] = {2.0, 3e-3, 0.05, 4e-6, 5 * r3}; /* ENC: 5 counts (an exact shift) */
  for (int i = 0; i < 5; i++) {
    bias_ctx c = {sensors[i], vals[i], 0, 1};
    if (sensors[i] == SENS_ENC) {
      /* the same shift on q3, q2 [rad] and x [m]: 5 counts of x too */
      sens_params pe = p;
      pe.enc.res_x_m = r3;
      fault_run(&pe, sensors[i], SENS_FAULT_BIAS, vals[i], 20, 60, 90, cmp_bias, &c);
    } else {
      fault_run(&p, sensors[i], SENS_FAULT_BIAS, vals[i], 20, 60, 90, cmp_bias, &c);
    }
    printf("bias %-12s %+.3e: %d faulted samples offset exactly; outside the fault == twin: %s\n",
           sens_sensor_name(sensors[i]), vals[i], c.checked, c.same_after ? "yes" : "NO");
    SD_CHECK(c.checked > 0 && c.same_after);
  }
  /* star tracker, noise off: the error rotation is (b, b, b) in body axes */
  sens_params ps = p;
  only(&ps, BIT(SENS_STAR));
  ps.star.sigma_rad = 0.0;
  sens_state s;
  sens_out o;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&s, &ps, 1, 1);
  SD_CHECK(sens_set_fault(&s, SENS_STAR, SENS_FAULT_BIAS, 1e-3) == SENS_OK);
  scene(13, &t, tg);
  sens_step(&s, &ps, &t, &o, 0);
  double qc[4], dq[4], rv[3];
  att_quat_conj(t.q_LB, qc);
  att_quat_mul(qc, o.star.q_LB, dq);
  att_rotvec_from_quat(dq, rv);
  printf("bias star_tracker 1e-3 rad: error rotation vector (%.9e, %.9e, %.9e)\n", rv[0], rv[1], rv[2]);
  for (int a = 0; a < 3; a++) SD_CHECK_NEAR(rv[a], 1e-3, 1e-12);
  /* latch switches take no bias and no noise */
  SD_CHECK(sens_set_fault(&s, SENS_LATCH, SENS_FAULT_BIAS, 1.0) == SENS_EFAULT);
  SD_CHECK(sens_set_fault(&s, SENS_LATCH, SENS_FAULT_NOISE, 2.0) == SENS_EFAULT);
}

typedef struct noise_ctx {
  double k;
  int checked, same_after;
} noise_ctx;

/* GNSS error = measurement - truth; the faulted error is k times the twin's
 * (same draws); outside the fault the outputs are the twin's, bit for bit */
static void cmp_noise_gnss(int kk, int faulted, const sens_out *f, const sens_out *o, const sens_truth *t,
                           void *ctx) {
  noise_ctx *c = ctx;
  (void)kk;
  if (!faulted) {
    c->same_after &= dig_out(f) == dig_out(o);
    return;
  }
  if (!o->gnss.valid) return;
  for (int a = 0; a < 3; a++) {
    SD_CHECK_NEAR(f->gnss.r_L[a] - t->r_L[a], c->k * (o->gnss.r_L[a] - t->r_L[a]), 1e-12);
    SD_CHECK_NEAR(f->gnss.v_L[a] - t->v_L[a], c->k * (o->gnss.v_L[a] - t->v_L[a]), 1e-13);
  }
  c->checked++;
}

static void fault_noise(void) {
  sens_params p;
  sens_default_params(&p);
  p.gyro.bias0_sigma_radps = 0.0, p.gyro.bias_rw_radps_rts = 0.0;
  /* all sensors faulted together with factor 3 */
  sens_state sf, so, sz;
  sens_out of, oo, oz;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_params pz = p; /* noise-free twin: the truth of every measurement */
  pz.gnss.sigma_r_m = pz.gnss.sigma_v_mps = 0.0;
  pz.gyro.sigma_radps = 0.0;
  pz.star.sigma_rad = 0.0;
  pz.vision.sigma_ref_m = 0.0;
  pz.mag.sigma_T = 0.0;
  sens_init(&sf, &p, 31, 1), sens_init(&so, &p, 31, 1), sens_init(&sz, &pz, 31, 1);
  for (int i = 0; i < SENS_LATCH; i++) SD_CHECK(sens_set_fault(&sf, i, SENS_FAULT_NOISE, 3.0) == SENS_OK);
  double worst = 0.0;
  for (int k = 0; k < 60; k++) {
    scene(k, &t, tg);
    const int64_t tk = (int64_t)k * 100000000;
    sens_step(&sf, &p, &t, &of, tk), sens_step(&so, &p, &t, &oo, tk), sens_step(&sz, &pz, &t, &oz, tk);
    /* against the noise-free twin (same seed, sigma 0: the truth of each
     * measurement, camera geometry included); in view: agent 2's bus and two
     * tips by the +x camera and both end-effector cameras (9), agent 3's bus
     * and tip by the -x camera (2) */
    if (oo.gnss.valid)
      for (int a = 0; a < 3; a++) {
        SD_CHECK_NEAR(of.gnss.r_L[a] - oz.gnss.r_L[a], 3.0 * (oo.gnss.r_L[a] - oz.gnss.r_L[a]), 1e-12);
        SD_CHECK_NEAR(of.gnss.v_L[a] - oz.gnss.v_L[a], 3.0 * (oo.gnss.v_L[a] - oz.gnss.v_L[a]), 1e-13);
      }
    /* gyro: bias0 and walk are off, so w - w_true is the white noise */
    for (int a = 0; a < 3; a++)
      SD_CHECK_NEAR(of.gyro.w_B[a] - t.w_B[a], 3.0 * (oo.gyro.w_B[a] - t.w_B[a]), 1e-15);
    SD_CHECK(of.vision.n == oz.vision.n && oo.vision.n == oz.vision.n && of.vision.n == 11);
    for (int j = 0; j < of.vision.n; j++) {
      SD_CHECK(of.vision.m[j].sigma_m == oo.vision.m[j].sigma_m); /* nominal, not scaled */
      for (int a = 0; a < 3; a++) {
        const double ef = of.vision.m[j].p_B[a] - oz.vision.m[j].p_B[a];
        const double eo = oo.vision.m[j].p_B[a] - oz.vision.m[j].p_B[a];
        SD_CHECK_NEAR(ef, 3.0 * eo, 1e-12);
        worst = fmax(worst, fabs(ef - 3.0 * eo));
      }
    }
    if (oo.mag.valid)
      for (int a = 0; a < 3; a++)
        SD_CHECK_NEAR(of.mag.b_B_T[a] - oz.mag.b_B_T[a], 3.0 * (oo.mag.b_B_T[a] - oz.mag.b_B_T[a]), 1e-19);
    if (oo.star.valid) {
      double qc[4], d1[4], d2[4], r1[3], r2[3];
      att_quat_conj(t.q_LB, qc);
      att_quat_mul(qc, of.star.q_LB, d1), att_quat_mul(qc, oo.star.q_LB, d2);
      att_rotvec_from_quat(d1, r1), att_rotvec_from_quat(d2, r2);
      for (int a = 0; a < 3; a++) SD_CHECK_NEAR(r1[a], 3.0 * r2[a], 1e-11);
    }
  }
  printf("noise x3 on gnss/gyro/star/vision/mag: errors exactly 3x the twin's (vision worst %.1e m), "
         "reported vision sigma nominal\n", worst);

  /* clearing restores the twin, bit for bit (streams went on underneath) */
  noise_ctx c2 = {3.0, 0, 1};
  fault_run(&p, SENS_GNSS, SENS_FAULT_NOISE, 3.0, 10, 40, 80, cmp_noise_gnss, &c2);
  SD_CHECK(c2.same_after && c2.checked == 3);

  /* encoders: value 2 = 2 counts rms of white noise before quantisation;
   * a quantised N(mu, sigma^2) with sigma >= 1 count has variance
   * sigma^2 + 1/12 counts^2 (Sheppard's correction; error ~ e^{-2 pi^2 sigma^2}) */
  sens_params pe;
  sens_default_params(&pe);
  only(&pe, BIT(SENS_ENC));
  sens_state s;
  sens_out o;
  truth_zero(&t);
  t.n_ehs = 1;
  const double r3 = 2.0 * M_PI / 16384.0;
  t.ehs_q3_rad[0] = 1000.3 * r3, t.ehs_q2_rad[0] = -20.7 * r3, t.ehs_x_m[0] = 2.0004;
  sens_init(&s, &pe, 9, 1);
  SD_CHECK(sens_set_fault(&s, SENS_ENC, SENS_FAULT_NOISE, 2.0) == SENS_OK);
  stat e3 = {0, 0, 0}, ex = {0, 0, 0};
  for (int k = 0; k < 20000; k++) {
    sens_step(&s, &pe, &t, &o, (int64_t)k * 100000000);
    st_add(&e3, (o.enc.q3_rad[0] - t.ehs_q3_rad[0]) / r3);
    st_add(&ex, (o.enc.x_m[0] - t.ehs_x_m[0]) / 1e-3);
  }
  const double sq = sqrt(4.0 + 1.0 / 12.0);
  check_gauss("enc noise x2 q3 [counts]", &e3, 0.0, sq);
  check_gauss("enc noise x2 x [counts]", &ex, 0.0, sq);
}

typedef struct stuck_ctx {
  int sensor;
  int k0;
  uint64_t before;      /* digest of the last valid output before the fault */
  int64_t before_t;
  int repeats, same_after;
} stuck_ctx;

static int64_t t_of(const sens_out *o, int i) {
  switch (i) {
  case SENS_GNSS: return o->gnss.valid ? o->gnss.t_ns : -1;
  case SENS_GYRO: return o->gyro.valid ? o->gyro.t_ns : -1;
  case SENS_STAR: return o->star.valid ? o->star.t_ns : -1;
  case SENS_VISION: return o->vision.valid ? o->vision.t_ns : -1;
  case SENS_MAG: return o->mag.valid ? o->mag.t_ns : -1;
  case SENS_ENC: return o->enc.valid ? o->enc.t_ns : -1;
  default: return o->latch.valid ? o->latch.t_ns : -1;
  }
}

static void cmp_stuck(int k, int faulted, const sens_out *f, const sens_out *o, const sens_truth *t, void *ctx) {
  stuck_ctx *c = ctx;
  (void)t;
  const int i = c->sensor;
  if (!faulted) {
    c->same_after &= dig_sensor(f, i) == dig_sensor(o, i);
    if (k < c->k0 && t_of(o, i) >= 0) c->before = dig_sensor(o, i), c->before_t = t_of(o, i);
    return;
  }
  if (t_of(o, i) < 0) {
    SD_CHECK(t_of(f, i) < 0); /* no sample tick: nothing, as without the fault */
    return;
  }
  /* a sample tick: the old output again, valid, old stamp */
  SD_CHECK(t_of(f, i) == c->before_t && t_of(f, i) < (int64_t)k * 100000000);
  SD_CHECK(dig_sensor(f, i) == c->before);
  c->repeats++;
}

static void fault_stuck(void) {
  sens_params p;
  sens_default_params(&p);
  for (int i = 0; i < SENS_COUNT; i++) {
    stuck_ctx c = {i, 25, 0, -1, 0, 1};
    fault_run(&p, i, SENS_FAULT_STUCK, 0.0, 25, 75, 100, cmp_stuck, &c);
    printf("stuck %-12s: %d repeats of the t=%.1f s output, valid with the old stamp; after == twin: %s\n",
           sens_sensor_name(i), c.repeats, (double)c.before_t * 1e-9, c.same_after ? "yes" : "NO");
    SD_CHECK(c.repeats >= 5 && c.same_after);
  }
  /* latch stuck while the switch closes: still reads open */
  sens_params pl = p;
  only(&pl, BIT(SENS_LATCH));
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  t.n_ehs = 1;
  sens_init(&s, &pl, 1, 1);
  sens_step(&s, &pl, &t, &o, 0);
  sens_set_fault(&s, SENS_LATCH, SENS_FAULT_STUCK, 0.0);
  t.latched[0] = 1;
  sens_step(&s, &pl, &t, &o, 100);
  SD_CHECK(o.latch.valid == 1 && o.latch.latched[0] == 0 && o.latch.t_ns == 0);
  /* stuck before any output: nothing to repeat, not valid */
  sens_init(&s, &pl, 1, 1);
  sens_set_fault(&s, SENS_LATCH, SENS_FAULT_STUCK, 0.0);
  sens_step(&s, &pl, &t, &o, 0);
  SD_CHECK(o.latch.valid == 0);
  sens_params pv = p;
  only(&pv, BIT(SENS_VISION));
  sens_init(&s, &pv, 1, 1);
  sens_set_fault(&s, SENS_VISION, SENS_FAULT_STUCK, 0.0);
  sens_target tg[SCENE_NT];
  scene(0, &t, tg);
  sens_step(&s, &pv, &t, &o, 0);
  SD_CHECK(o.vision.valid == 0 && o.vision.n == 0);
}

typedef struct drop_ctx {
  int sensor;
  int dropped, same_after;
} drop_ctx;

static void cmp_drop(int k, int faulted, const sens_out *f, const sens_out *o, const sens_truth *t, void *ctx) {
  drop_ctx *c = ctx;
  (void)k, (void)t;
  if (!faulted) {
    c->same_after &= dig_sensor(f, c->sensor) == dig_sensor(o, c->sensor);
    return;
  }
  SD_CHECK(t_of(f, c->sensor) < 0);
  /* the other sensors are untouched */
  for (int i = 0; i < SENS_COUNT; i++)
    if (i != c->sensor) SD_CHECK(dig_sensor(f, i) == dig_sensor(o, i));
  c->dropped += t_of(o, c->sensor) >= 0;
}

static void fault_dropout(void) {
  sens_params p;
  sens_default_params(&p);
  for (int i = 0; i < SENS_COUNT; i++) {
    drop_ctx c = {i, 0, 1};
    fault_run(&p, i, SENS_FAULT_DROPOUT, 0.0, 25, 75, 100, cmp_drop, &c);
    printf("dropout %-12s: %d samples not valid; others untouched; after == twin: %s\n",
           sens_sensor_name(i), c.dropped, c.same_after ? "yes" : "NO");
    SD_CHECK(c.dropped >= 5 && c.same_after);
  }
}

static void fault_errors(void) {
  sens_params p;
  sens_default_params(&p);
  sens_state s;
  sens_init(&s, &p, 1, 1);
  SD_CHECK(sens_set_fault(NULL, SENS_GNSS, SENS_FAULT_BIAS, 1.0) == SENS_EINVAL);
  SD_CHECK(sens_set_fault(&s, -1, SENS_FAULT_BIAS, 1.0) == SENS_EINVAL);
  SD_CHECK(sens_set_fault(&s, SENS_COUNT, SENS_FAULT_BIAS, 1.0) == SENS_EINVAL);
  SD_CHECK(sens_set_fault(&s, SENS_GNSS, -1, 1.0) == SENS_EINVAL);
  SD_CHECK(sens_set_fault(&s, SENS_GNSS, 5, 1.0) == SENS_EINVAL);
  SD_CHECK(sens_set_fault(&s, SENS_GNSS, SENS_FAULT_BIAS, NAN) == SENS_ENONFINITE);
  SD_CHECK(sens_set_fault(&s, SENS_GYRO, SENS_FAULT_NOISE, INFINITY) == SENS_ENONFINITE);
  SD_CHECK(sens_set_fault(&s, SENS_GYRO, SENS_FAULT_NOISE, -1.0) == SENS_EFAULT);
  SD_CHECK(sens_set_fault(&s, SENS_LATCH, SENS_FAULT_BIAS, 1.0) == SENS_EFAULT);
  SD_CHECK(sens_set_fault(&s, SENS_LATCH, SENS_FAULT_DROPOUT, 0.0) == SENS_OK);
  SD_CHECK(sens_set_fault(&s, SENS_GYRO, SENS_FAULT_NOISE, 0.0) == SENS_OK);
  /* names for the scenario parser */
  for (int i = 0; i < SENS_COUNT; i++) SD_CHECK(sens_sensor_from_name(sens_sensor_name(i)) == i);
  for (int m = 0; m <= SENS_FAULT_DROPOUT; m++) SD_CHECK(sens_fault_from_name(sens_fault_name(m)) == m);
  SD_CHECK(sens_sensor_from_name("lidar") == SENS_EINVAL && sens_fault_from_name("melt") == SENS_EINVAL);
  SD_CHECK(sens_fault_from_name("bias") == SENS_FAULT_BIAS && sens_sensor_from_name("star_tracker") == SENS_STAR);
  SD_CHECK(sens_sensor_name(7) == NULL && sens_fault_name(5) == NULL);
  SD_CHECK(strcmp(sens_strerror(SENS_EFAULT), "unknown sens error") != 0);
  SD_CHECK(strcmp(sens_strerror(-99), "unknown sens error") == 0);
}

/* ------------------------------------------------------------------ bad input */

typedef struct bad_case {
  const char *field;
  void (*set)(sens_params *p);
} bad_case;

#define BAD(name, stmt) \
  static void bad_##name(sens_params *p) { stmt; }
BAD(gnss_en, p->gnss.enabled = 2)
BAD(gnss_per, p->gnss.period_s = -0.1)
BAD(gnss_per_nan, p->gnss.period_s = NAN)
BAD(gnss_sr, p->gnss.sigma_r_m = -1)
BAD(gnss_sv, p->gnss.sigma_v_mps = INFINITY)
BAD(gyro_per, p->gyro.period_s = 2e6)
BAD(gyro_s, p->gyro.sigma_radps = NAN)
BAD(gyro_b0, p->gyro.bias0_sigma_radps = -1e-4)
BAD(gyro_rw, p->gyro.bias_rw_radps_rts = NAN)
BAD(star_en, p->star.enabled = -1)
BAD(star_s, p->star.sigma_rad = -5e-5)
BAD(vis_range, p->vision.range_max_m = 0.0)
BAD(vis_fov, p->vision.fov_deg = 180.0)
BAD(vis_fov0, p->vision.fov_deg = 0.0)
BAD(vis_cam, p->vision.cam_x_m = -0.1)
BAD(vis_sref, p->vision.sigma_ref_m = NAN)
BAD(vis_rref, p->vision.r_ref_m = 0.0)
BAD(vis_exp, p->vision.sigma_exp = 11.0)
BAD(vis_max, p->vision.max_targets = 17)
BAD(vis_max_neg, p->vision.max_targets = -1)
BAD(mag_s, p->mag.sigma_T = -1e-7)
BAD(mag_e, p->mag.earth_L_T[1] = NAN)
BAD(mag_pos, p->mag.pos_B_m[2] = INFINITY)
BAD(mag_per, p->mag.period_s = -1)
BAD(enc_r3, p->enc.res_q3_rad = 0.0)
BAD(enc_r2, p->enc.res_q2_rad = NAN)
BAD(enc_rx, p->enc.res_x_m = -1e-3)
BAD(latch_en, p->latch.enabled = 3)
BAD(latch_per, p->latch.period_s = INFINITY)

static void bad_params(void) {
  const bad_case cases[] = {
      {"gnss.enabled", bad_gnss_en}, {"gnss.period_s", bad_gnss_per}, {"gnss.period_s", bad_gnss_per_nan},
      {"gnss.sigma_r_m", bad_gnss_sr}, {"gnss.sigma_v_mps", bad_gnss_sv}, {"gyro.period_s", bad_gyro_per},
      {"gyro.sigma_radps", bad_gyro_s}, {"gyro.bias0_sigma_radps", bad_gyro_b0},
      {"gyro.bias_rw_radps_rts", bad_gyro_rw}, {"star_tracker.enabled", bad_star_en},
      {"star_tracker.sigma_rad", bad_star_s}, {"vision.range_max_m", bad_vis_range},
      {"vision.fov_deg", bad_vis_fov}, {"vision.fov_deg", bad_vis_fov0}, {"vision.cam_x_m", bad_vis_cam},
      {"vision.sigma_ref_m", bad_vis_sref}, {"vision.r_ref_m", bad_vis_rref},
      {"vision.sigma_exp", bad_vis_exp}, {"vision.max_targets", bad_vis_max},
      {"vision.max_targets", bad_vis_max_neg}, {"magnetometer.sigma_T", bad_mag_s},
      {"magnetometer.earth_L_T", bad_mag_e}, {"magnetometer.pos_B_m", bad_mag_pos},
      {"magnetometer.period_s", bad_mag_per}, {"encoders.res_q3_rad", bad_enc_r3},
      {"encoders.res_q2_rad", bad_enc_r2}, {"encoders.res_x_m", bad_enc_rx},
      {"latches.enabled", bad_latch_en}, {"latches.period_s", bad_latch_per}};
  sens_params p;
  sens_default_params(&p);
  const char *bad = "untouched";
  SD_CHECK(sens_validate_params(&p, &bad) == SENS_OK);
  SD_CHECK(strcmp(bad, "untouched") == 0);
  SD_CHECK(sens_validate_params(NULL, &bad) == SENS_EINVAL);
  sens_state s;
  sens_out o;
  sens_truth t;
  truth_zero(&t);
  sens_init(&s, &p, 1, 1);
  int n_ok = 0;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    sens_params q = p;
    cases[i].set(&q);
    bad = NULL;
    const int rc = sens_validate_params(&q, &bad);
    const int ok = rc == SENS_EPARAM && bad != NULL && strcmp(bad, cases[i].field) == 0;
    if (!ok) fprintf(stderr, "case %zu: rc %d field %s, expected %s\n", i, rc, bad ? bad : "(null)", cases[i].field);
    SD_CHECK(ok);
    n_ok += ok;
    sens_state s2;
    SD_CHECK(sens_init(&s2, &q, 1, 1) == SENS_EPARAM);
    SD_CHECK(sens_step(&s, &q, &t, &o, (int64_t)i) == SENS_EPARAM && n_valid(&o) == 0);
  }
  printf("%d/%zu bad parameters rejected with their field name (e.g. \"%s\")\n", n_ok,
         sizeof cases / sizeof cases[0], cases[8].field);
  SD_CHECK(sens_init(&s, &p, 1, 0) == SENS_EID);
  SD_CHECK(sens_init(&s, &p, 1, -3) == SENS_EID);
  SD_CHECK(sens_init(NULL, &p, 1, 1) == SENS_EINVAL);
  SD_CHECK(sens_init(&s, NULL, 1, 1) == SENS_EINVAL);
  SD_CHECK(sens_reset(NULL, &p) == SENS_EINVAL);
}

typedef void (*truth_mut)(sens_truth *t, sens_target *tg);
#define BADT(name, stmt) \
  static void badt_##name(sens_truth *t, sens_target *tg) { (void)t, (void)tg; stmt; }
BADT(r_nan, t->r_L[1] = NAN)
BADT(v_inf, t->v_L[0] = -INFINITY)
BADT(q_nan, t->q_LB[2] = NAN)
BADT(w_nan, t->w_B[2] = NAN)
BADT(mag_nan, t->magnets_L_T[0] = NAN)
BADT(q3_nan, t->ehs_q3_rad[1] = NAN)
BADT(x_inf, t->ehs_x_m[0] = INFINITY)
BADT(tg_nan, tg[3].p_L[2] = NAN)
BADT(q_norm, t->q_LB[0] *= 1.1)
BADT(q_zero, memset(t->q_LB, 0, sizeof t->q_LB))
BADT(n_ehs_hi, t->n_ehs = 5)
BADT(n_ehs_neg, t->n_ehs = -1)
BADT(latched, t->latched[1] = 2)
BADT(kind, tg[0].kind = 2)
BADT(port, tg[1].port = 4)
BADT(port_neg, tg[1].port = -1)
BADT(n_tg, t->n_targets = -2)
BADT(tg_null, t->targets = NULL)

static void bad_truth(void) {
  const struct {
    truth_mut f;
    int rc;
  } cases[] = {{badt_r_nan, SENS_ENONFINITE}, {badt_v_inf, SENS_ENONFINITE}, {badt_q_nan, SENS_ENONFINITE},
               {badt_w_nan, SENS_ENONFINITE}, {badt_mag_nan, SENS_ENONFINITE}, {badt_q3_nan, SENS_ENONFINITE},
               {badt_x_inf, SENS_ENONFINITE}, {badt_tg_nan, SENS_ENONFINITE}, {badt_q_norm, SENS_ETRUTH},
               {badt_q_zero, SENS_ETRUTH},    {badt_n_ehs_hi, SENS_ETRUTH},  {badt_n_ehs_neg, SENS_ETRUTH},
               {badt_latched, SENS_ETRUTH},   {badt_kind, SENS_ETRUTH},      {badt_port, SENS_ETRUTH},
               {badt_port_neg, SENS_ETRUTH},  {badt_n_tg, SENS_ETRUTH},      {badt_tg_null, SENS_ETRUTH}};
  sens_params p;
  sens_default_params(&p);
  sens_state s, twin;
  sens_out o, ot;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&s, &p, 4, 1);
  sens_init(&twin, &p, 4, 1);
  const int n = (int)(sizeof cases / sizeof cases[0]);
  int same = 1;
  for (int k = 0; k < n + 20; k++) {
    const int64_t tk = (int64_t)k * 100000000;
    if (k < n) {
      scene(k, &t, tg);
      cases[k].f(&t, tg);
      const int rc = sens_step(&s, &p, &t, &o, tk);
      if (rc != cases[k].rc) fprintf(stderr, "truth case %d: rc %d (%s), expected %d\n", k, rc, sens_strerror(rc), cases[k].rc);
      SD_CHECK(rc == cases[k].rc);
      SD_CHECK(n_valid(&o) == 0);
    }
    /* the good truth of the same tick is then accepted, as in the twin */
    scene(k, &t, tg);
    SD_CHECK(sens_step(&s, &p, &t, &o, tk) == SENS_OK);
    sens_step(&twin, &p, &t, &ot, tk);
    same &= dig_out(&o) == dig_out(&ot);
  }
  printf("%d bad truths rejected (NaN/inf -> %s; range -> %s); state untouched: %s\n", n,
         sens_strerror(SENS_ENONFINITE), sens_strerror(SENS_ETRUTH), same ? "yes" : "NO");
  SD_CHECK(same);
  SD_CHECK(sens_step(&s, &p, NULL, &o, 1000000000000) == SENS_EINVAL);
  SD_CHECK(sens_step(NULL, &p, &t, &o, 1000000000000) == SENS_EINVAL);
  SD_CHECK(sens_step(&s, &p, &t, NULL, 1000000000000) == SENS_EINVAL);
  /* an unnormalised but unit-within-1e-6 quaternion is accepted */
  scene(0, &t, tg);
  for (int i = 0; i < 4; i++) t.q_LB[i] *= 1.0 + 5e-7;
  SD_CHECK(sens_step(&s, &p, &t, &o, 2000000000000) == SENS_OK);
}

static void reset_repeats(void) {
  sens_params p;
  sens_default_params(&p);
  sens_state s;
  sens_out o;
  sens_truth t;
  sens_target tg[SCENE_NT];
  sens_init(&s, &p, 77, 4);
  uint64_t h1 = 0, h2 = 0;
  for (int pass = 0; pass < 2; pass++) {
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (int k = 0; k < 100; k++) {
      scene(k, &t, tg);
      sens_step(&s, &p, &t, &o, (int64_t)k * 100000000);
      const uint64_t d = dig_out(&o);
      h_bytes(&h, &d, sizeof d);
    }
    if (pass == 0) {
      h1 = h;
      sens_set_fault(&s, SENS_GNSS, SENS_FAULT_DROPOUT, 0.0);
      SD_CHECK(sens_reset(&s, &p) == SENS_OK); /* clears the fault too */
    } else {
      h2 = h;
    }
  }
  printf("reset: second pass digest %016" PRIx64 " == first %016" PRIx64 "\n", h2, h1);
  SD_CHECK(h1 == h2 && h1 == scene_digest(&p, 77, 4, 100));
  sens_fini(&s);
}

/* A bias is a vector: each component shifts its own axis by its own value
 * (the faulted output minus a fault-free twin's, same draws), for every
 * sensor with a bias; cleared, the outputs are the twin's again. */
static void fault_bias_vector(void) {
  sens_params p;
  sens_default_params(&p);
  const double b[3] = {0.3, -1.1, 2.5}; /* distinct per component */
  const double scale[SENS_COUNT] = {1.0, 1e-3, 1e-4, 0.01, 1e-6, 1e-3, 0.0};
  for (int sensor = SENS_GNSS; sensor <= SENS_MAG; sensor++) {
    double v[3];
    for (int a = 0; a < 3; a++) v[a] = b[a] * scale[sensor];
    sens_params ps = p;
    ps.star.sigma_rad = 0.0; /* the star tracker's rotation composes: check it noise-free */
    sens_state sf, so;
    sens_out of, oo;
    sens_truth t;
    sens_target tg[SCENE_NT];
    sens_init(&sf, &ps, 5, 1), sens_init(&so, &ps, 5, 1);
    int checked = 0, same_after = 1;
    for (int k = 0; k < 40; k++) {
      if (k == 5) SD_CHECK(sens_set_fault_vec(&sf, sensor, -1, SENS_FAULT_BIAS, v) == SENS_OK);
      if (k == 25) SD_CHECK(sens_set_fault_vec(&sf, sensor, -1, SENS_FAULT_OK, NULL) == SENS_OK);
      scene(k, &t, tg);
      const int64_t tk = (int64_t)k * 100000000;
      SD_CHECK(sens_step(&sf, &ps, &t, &of, tk) == SENS_OK && sens_step(&so, &ps, &t, &oo, tk) == SENS_OK);
      if (k < 5 || k >= 25) {
        same_after &= dig_out(&of) == dig_out(&oo);
        continue;
      }
      for (int a = 0; a < 3; a++) {
        const double tol = 1e-12 * (1.0 + fabs(v[a]));
        switch (sensor) {
        case SENS_GNSS:
          if (!oo.gnss.valid) break;
          SD_CHECK_NEAR(of.gnss.r_L[a] - oo.gnss.r_L[a], v[a], tol);
          SD_CHECK(of.gnss.v_L[a] == oo.gnss.v_L[a]);
          checked += a == 0;
          break;
        case SENS_GYRO:
          SD_CHECK_NEAR(of.gyro.w_B[a] - oo.gyro.w_B[a], v[a], tol);
          checked += a == 0;
          break;
        case SENS_STAR: {
          if (!oo.star.valid) break;
          double qc[4], dq[4], rv[3];
          att_quat_conj(t.q_LB, qc);
          att_quat_mul(qc, of.star.q_LB, dq);
          att_rotvec_from_quat(dq, rv);
          SD_CHECK_NEAR(rv[a], v[a], 1e-12);
          checked += a == 0;
          break;
        }
        case SENS_VISION:
          if (!oo.vision.valid) break;
          SD_CHECK(of.vision.n == oo.vision.n && oo.vision.n > 0);
          for (int j = 0; j < of.vision.n; j++)
            SD_CHECK_NEAR(of.vision.m[j].p_B[a] - oo.vision.m[j].p_B[a], v[a], tol);
          checked += a == 0;
          break;
        default:
          if (!oo.mag.valid) break;
          SD_CHECK_NEAR(of.mag.b_B_T[a] - oo.mag.b_B_T[a], v[a], 1e-18);
          checked += a == 0;
          break;
        }
      }
    }
    printf("bias (%.3g, %.3g, %.3g) on %s: %d samples shifted per axis, twin's outputs after clearing: %s\n",
           v[0], v[1], v[2], sens_sensor_name(sensor), checked, same_after ? "yes" : "NO");
    SD_CHECK(checked >= 2 && same_after);
  }
}

/* GNSS bias b with white noise: the mean error over many samples is b
 * within its standard error sigma/sqrt(n) (5 of them), the velocity
 * unbiased; a noise factor f scales the sample sigma to f sigma. */
static void fault_gnss_statistics(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_GNSS));
  sens_truth t;
  truth_zero(&t);
  const double r[3] = {10.0, -20.0, 5.0};
  memcpy(t.r_L, r, sizeof r);
  const double b[3] = {1.5, -0.7, 0.2};
  sens_state s;
  sens_out o;
  sens_init(&s, &p, 3, 2);
  SD_CHECK(sens_set_fault_vec(&s, SENS_GNSS, -1, SENS_FAULT_BIAS, b) == SENS_OK);
  stat sr[3] = {{0}}, sv[3] = {{0}};
  const int n = 20000;
  for (int k = 0; k < n; k++) {
    SD_CHECK(sens_step(&s, &p, &t, &o, (int64_t)k * 1000000000) == SENS_OK && o.gnss.valid);
    for (int a = 0; a < 3; a++) st_add(&sr[a], o.gnss.r_L[a] - r[a]), st_add(&sv[a], o.gnss.v_L[a]);
  }
  const char *nr[3] = {"biased gnss.r_x [m]", "biased gnss.r_y [m]", "biased gnss.r_z [m]"};
  for (int a = 0; a < 3; a++) {
    check_gauss(nr[a], &sr[a], b[a], p.gnss.sigma_r_m);
    check_gauss("biased gnss.v [m/s]", &sv[a], 0.0, p.gnss.sigma_v_mps);
  }
  /* noise factor 2.5 */
  const double f = 2.5;
  sens_init(&s, &p, 4, 2);
  SD_CHECK(sens_set_fault(&s, SENS_GNSS, SENS_FAULT_NOISE, f) == SENS_OK);
  stat nr2[3] = {{0}}, nv2[3] = {{0}};
  for (int k = 0; k < n; k++) {
    SD_CHECK(sens_step(&s, &p, &t, &o, (int64_t)k * 1000000000) == SENS_OK && o.gnss.valid);
    for (int a = 0; a < 3; a++) st_add(&nr2[a], o.gnss.r_L[a] - r[a]), st_add(&nv2[a], o.gnss.v_L[a]);
  }
  for (int a = 0; a < 3; a++) {
    check_gauss("noise x2.5 gnss.r [m]", &nr2[a], 0.0, f * p.gnss.sigma_r_m);
    check_gauss("noise x2.5 gnss.v [m/s]", &nv2[a], 0.0, f * p.gnss.sigma_v_mps);
  }
}

/* Faults of one port of the encoders or latch switches: that port only
 * (the other ports are the twin's), a bias per joint (J1 extension, J2,
 * J3), noise in counts, stuck holding the port's last values in fresh
 * samples, dropout marking the port invalid; cleared, the twin again. */
static void fault_per_port(void) {
  sens_params p;
  sens_default_params(&p);
  only(&p, BIT(SENS_ENC) | BIT(SENS_LATCH));
  const double r3 = p.enc.res_q3_rad, rx = p.enc.res_x_m;
  for (int mode = SENS_FAULT_BIAS; mode <= SENS_FAULT_DROPOUT; mode++) {
    sens_state sf, so;
    sens_out of, oo;
    sens_truth t;
    sens_init(&sf, &p, 8, 1), sens_init(&so, &p, 8, 1);
    const double v[3] = {mode == SENS_FAULT_NOISE ? 3.0 : 7 * rx, -5 * r3, 11 * r3};
    int faulted_ticks = 0, others_same = 1, same_after = 1, port_ok = 1;
    stat e3 = {0, 0, 0};
    const int n = mode == SENS_FAULT_NOISE ? 4000 : 60;
    for (int k = 0; k < n; k++) {
      if (k == 10) {
        SD_CHECK(sens_set_fault_vec(&sf, SENS_ENC, 1, mode, v) == SENS_OK);
        if (mode >= SENS_FAULT_STUCK) SD_CHECK(sens_set_fault_vec(&sf, SENS_LATCH, 1, mode, NULL) == SENS_OK);
      }
      if (k == n - 10) {
        SD_CHECK(sens_set_fault_vec(&sf, SENS_ENC, 1, SENS_FAULT_OK, NULL) == SENS_OK);
        SD_CHECK(sens_set_fault_vec(&sf, SENS_LATCH, 1, SENS_FAULT_OK, NULL) == SENS_OK);
      }
      truth_zero(&t);
      t.n_ehs = 3;
      for (int q = 0; q < 3; q++) {
        /* on the encoders' grids (quantisation exact), moving */
        t.ehs_q3_rad[q] = (100 + k + q) * r3;
        t.ehs_q2_rad[q] = (-40 + 2 * k) * r3;
        t.ehs_x_m[q] = (190 + k) * rx;
        t.latched[q] = (k / 7 + q) % 2;
      }
      const int64_t tk = (int64_t)k * 100000000;
      SD_CHECK(sens_step(&sf, &p, &t, &of, tk) == SENS_OK && sens_step(&so, &p, &t, &oo, tk) == SENS_OK);
      if (k < 10 || k >= n - 10) {
        same_after &= dig_out(&of) == dig_out(&oo);
        continue;
      }
      faulted_ticks++;
      SD_CHECK(of.enc.valid && of.latch.valid && of.enc.t_ns == tk);
      for (int q = 0; q < 3; q += 2) {
        others_same &= of.enc.q3_rad[q] == oo.enc.q3_rad[q] && of.enc.q2_rad[q] == oo.enc.q2_rad[q] &&
                       of.enc.x_m[q] == oo.enc.x_m[q] && of.enc.port_valid[q] == 1 &&
                       of.latch.latched[q] == oo.latch.latched[q] && of.latch.port_valid[q] == 1;
      }
      switch (mode) {
      case SENS_FAULT_BIAS:
        port_ok &= fabs(of.enc.x_m[1] - t.ehs_x_m[1] - v[0]) < 1e-12 &&
                   fabs(of.enc.q2_rad[1] - t.ehs_q2_rad[1] - v[1]) < 1e-12 &&
                   fabs(of.enc.q3_rad[1] - t.ehs_q3_rad[1] - v[2]) < 1e-12;
        break;
      case SENS_FAULT_NOISE:
        st_add(&e3, (of.enc.q3_rad[1] - t.ehs_q3_rad[1]) / r3);
        break;
      case SENS_FAULT_STUCK: /* the values of tick 9, the last fresh ones */
        port_ok &= of.enc.port_valid[1] == 1 && of.enc.q3_rad[1] == (100 + 9 + 1) * r3 &&
                   of.enc.x_m[1] == (190 + 9) * rx && of.latch.latched[1] == (9 / 7 + 1) % 2;
        break;
      default:
        port_ok &= of.enc.port_valid[1] == 0 && of.enc.q3_rad[1] == 0.0 && of.latch.port_valid[1] == 0 &&
                   of.latch.latched[1] == 0;
        break;
      }
    }
    printf("port 1 %s: %d faulted ticks, other ports the twin's: %s, port as expected: %s, twin after: %s\n",
           sens_fault_name(mode), faulted_ticks, others_same ? "yes" : "NO", port_ok ? "yes" : "NO",
           same_after ? "yes" : "NO");
    SD_CHECK(others_same && port_ok && same_after);
    if (mode == SENS_FAULT_NOISE) check_gauss("port 1 noise 3 counts q3", &e3, 0.0, sqrt(9.0 + 1.0 / 12.0));
  }
  /* ports exist only on the encoders and latches */
  sens_state s;
  sens_init(&s, &p, 8, 1);
  const double v[3] = {1, 2, 3};
  SD_CHECK(sens_set_fault_vec(&s, SENS_GNSS, 0, SENS_FAULT_BIAS, v) == SENS_EINVAL);
  SD_CHECK(sens_set_fault_vec(&s, SENS_ENC, SENS_MAX_EHS, SENS_FAULT_BIAS, v) == SENS_EINVAL);
  SD_CHECK(sens_set_fault_vec(&s, SENS_ENC, -2, SENS_FAULT_BIAS, v) == SENS_EINVAL);
  SD_CHECK(sens_set_fault_vec(&s, SENS_ENC, 0, SENS_FAULT_BIAS, NULL) == SENS_EINVAL);
  SD_CHECK(sens_set_fault_vec(&s, SENS_LATCH, 0, SENS_FAULT_BIAS, v) == SENS_EFAULT);
  const double bad[3] = {0, NAN, 0};
  SD_CHECK(sens_set_fault_vec(&s, SENS_ENC, 0, SENS_FAULT_BIAS, bad) == SENS_ENONFINITE);
}

/* The digest covers the faults in force and nothing of a cleared one. */
static void digest_covers_faults(void) {
  sens_params p;
  sens_default_params(&p);
  sens_state a, b;
  sens_init(&a, &p, 1, 1), sens_init(&b, &p, 1, 1);
  SD_CHECK(sens_digest(&a, 1) == sens_digest(&b, 1));
  const double v[3] = {0, 0, 1e-3};
  SD_CHECK(sens_set_fault_vec(&b, SENS_ENC, 2, SENS_FAULT_BIAS, v) == SENS_OK);
  SD_CHECK(sens_digest(&a, 1) != sens_digest(&b, 1));
  const double v2[3] = {0, 0, 2e-3}; /* the same fault, another value */
  SD_CHECK(sens_set_fault_vec(&a, SENS_ENC, 2, SENS_FAULT_BIAS, v2) == SENS_OK);
  SD_CHECK(sens_digest(&a, 1) != sens_digest(&b, 1));
  SD_CHECK(sens_set_fault_vec(&a, SENS_ENC, 2, SENS_FAULT_OK, NULL) == SENS_OK);
  SD_CHECK(sens_set_fault_vec(&b, SENS_ENC, 2, SENS_FAULT_OK, NULL) == SENS_OK);
  SD_CHECK(sens_digest(&a, 1) == sens_digest(&b, 1));
  SD_CHECK(sens_set_fault(&b, SENS_GYRO, SENS_FAULT_NOISE, 2.0) == SENS_OK);
  SD_CHECK(sens_digest(&a, 1) != sens_digest(&b, 1));
  SD_CHECK(sens_set_fault(&b, SENS_GYRO, SENS_FAULT_OK, 0.0) == SENS_OK);
  /* one draw more on a stream */
  sens_rng_gauss(&b.rng[SENS_STAR]);
  SD_CHECK(sens_digest(&a, 1) != sens_digest(&b, 1));
}

SD_TEST_MAIN(SD_CASE(rng_reference), SD_CASE(rng_gauss), SD_CASE(determinism), SD_HELPER(digest_print),
             SD_CASE(determinism_processes), SD_CASE(gnss_stats), SD_CASE(gyro_stats),
             SD_CASE(gyro_bias_walk), SD_CASE(star_stats), SD_CASE(rates), SD_CASE(time_errors),
             SD_CASE(vision_range), SD_CASE(vision_cone), SD_CASE(vision_ehs_cameras),
             SD_CASE(vision_sigma_law),
             SD_CASE(vision_max_targets), SD_CASE(mag_rotation), SD_CASE(encoders_latches),
             SD_CASE(fault_bias), SD_CASE(fault_noise), SD_CASE(fault_stuck), SD_CASE(fault_dropout),
             SD_CASE(fault_errors), SD_CASE(fault_bias_vector), SD_CASE(fault_gnss_statistics),
             SD_CASE(fault_per_port), SD_CASE(digest_covers_faults), SD_CASE(bad_params), SD_CASE(bad_truth), SD_CASE(reset_repeats))
