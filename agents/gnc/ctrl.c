/* ctrl.c — pose controller of one cubesat (ctrl.h).
 *
 * Position (LVLH axes): F_L,i = PID(e = r_ref - r, e_dot = v_ref - v) + m a_ref,i,
 *   the PD error given a dead zone of the estimate's noise (ctrl_band).
 *   F_B = R_LVLH<-B^T F_L with the measured attitude.
 * Attitude (current body axes): dq = q^-1 (x) q_ref is the rotation from the
 *   current to the reference attitude; e_att = rotvec(dq) [rad], body axes.
 *   The reference rate and acceleration are given in reference body axes and
 *   are rotated into current body axes with dq (v_Bcur = dq (x) v_Bref (x) dq*):
 *   e_dot = dq w_ref - w_B,   tau = PID(e_att, e_dot) + I (dq dw_ref) + w x (I w).
 *   (The transport term -w x w_ref of d/dt(dq w_ref) vanishes at zero error and
 *   is left to the feedback.)
 * Limits: each vector (F_B, tau) is limited per body axis.  When an axis
 *   exceeds its limit the whole vector is scaled uniformly (direction kept),
 *   then clamped (against rounding).  While a vector is being scaled the
 *   integrators of the axes whose output points along their error are frozen
 *   (conditional integration at the vector level; pid.c does the same for
 *   its own per-axis clamp).
 */
#include "ctrl.h"

#include <assert.h>
#include <math.h>
#include <stddef.h>

#include "att.h"

/* Scale v uniformly so that max_i |v_i| <= lim, then clamp; returns the
 * scale applied (1 when no limiting was needed). */
static double ctrl_limit_vec(double v[3], double lim) {
  const double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
  double k = 1.0;
  if (m > lim) {
    k = lim / m;
    for (int i = 0; i < 3; i++) {
      v[i] *= k;
      if (v[i] > lim) v[i] = lim;
      if (v[i] < -lim) v[i] = -lim;
    }
  }
  return k;
}

/* Gain-crossover frequency [rad/s] of the PD loop (kd s + kp) / (I s^2):
 * |kd j w + kp| = I w^2  =>  w^2 = (kd^2 + sqrt(kd^4 + 4 I^2 kp^2)) / (2 I^2). */
static double ctrl_crossover(double kp, double kd, double I) {
  const double kd2 = kd * kd;
  return sqrt((kd2 + sqrt(kd2 * kd2 + 4.0 * I * I * kp * kp)) / (2.0 * I * I));
}

/* Critically damped PID for a double integrator of "inertia" Ig:
 * kp = Ig wn^2, kd = 2 zeta wn Ig, ki = kp wn / 10 (integrator corner a
 * decade below wn, so it costs ~5 deg of phase at crossover). */
static void ctrl_pid_gains(pid_params *g, double Ig, double wn, double zeta, double limit) {
  g->kp = Ig * wn * wn;
  g->kd = 2.0 * zeta * wn * Ig;
  g->ki = g->kp * wn / 10.0;
  g->i_max = 0.2 * limit;
  /* Per-axis clamp of the PID itself: sqrt(3) x the per-body-axis limit.
   * For position it is the largest LVLH component a body-limited force can
   * have; for attitude it leaves the direction-keeping vector scale in
   * ctrl_step to do the limiting except in gross transients. */
  g->u_max = sqrt(3.0) * limit;
}

void ctrl_default_params(ctrl_params *p, double mass_kg, const double I_B[3][3],
                         double thrust_max_N, double torque_max_Nm, double control_hz) {
  assert(mass_kg > 0.0 && thrust_max_N > 0.0 && torque_max_Nm > 0.0 && control_hz > 0.0);
  p->mass_kg = mass_kg;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) p->I_B[i][j] = I_B[i][j];
  p->thrust_max_N = thrust_max_N;
  p->torque_max_Nm = torque_max_Nm;
  p->n_radps = 0.0;
  p->band_k = 2.0;
  p->band_max_m = INFINITY;

  /* Attitude gains use the LARGEST diagonal inertia: the axes of smaller
   * inertia then see a higher natural frequency wn sqrt(Imax/Ii) and a higher
   * damping zeta sqrt(Imax/Ii) (over-damped), never less than the design. */
  double I_max = I_B[0][0], I_min = I_B[0][0];
  for (int i = 1; i < 3; i++) {
    I_max = fmax(I_max, I_B[i][i]);
    I_min = fmin(I_min, I_B[i][i]);
  }
  assert(I_min > 0.0);

  /* Design: wn_p = 0.05 rad/s, wn_a = 0.3 rad/s, zeta = 1.
   *
   * Stability at control_hz = 10 with one tick of command latency: the loop
   * sees a pure delay of one tick (0.1 s) plus the zero-order hold's half
   * sample (0.05 s), tau_d = 1.5 / control_hz = 0.15 s, i.e. a phase loss
   * of w_c tau_d at the crossover w_c.  Without delay the PD on 1/(I s^2)
   * has w_c = 2.06 wn and atan(2 * 2.06) = 76.3 deg of phase margin; the
   * integrator a decade below costs ~0-5 deg more.  Numerically, with the
   * delay (L(s) = (kd s + kp + ki/s) e^(-s tau_d) / (I s^2)):
   *   position, m = 37.3 kg (bus + 4 EHS): w_c = 0.10 rad/s, delay loss
   *     0.9 deg, PM = 75 deg;
   *   attitude, bus + 4 folded EHS, I = 0.82 / 1.29 / 0.84 kg m^2 (gains on
   *     1.29): w_c = 0.95 / 0.61 / 0.93 rad/s, loss 8 / 5 / 8 deg,
   *     PM = 73 / 71 / 73 deg;
   *   attitude, bare bus, I = 0.62 / 0.62 / 0.28 kg m^2: w_c = 0.61 / 0.61 /
   *     1.32 rad/s, PM = 71 / 71 / 72 deg.
   * All are far from the 30-45 deg where a delayed loop starts to ring, and
   * w_c is < 1/20 of the 31 rad/s Nyquist frequency, so the continuous
   * design holds for the sampled loop.  (Cross-check: the closed-loop test
   * of tests/gnc with one tick of latency only goes into a limit cycle when
   * wn_a is raised to ~4 rad/s, where this analysis predicts the margin is
   * gone.)
   *
   * For a low control rate the bandwidth is reduced so that the delay phase
   * loss at the fastest axis stays <= 0.35 rad (20 deg): w_c scales linearly
   * with wn at fixed zeta.  At 10 Hz it binds only for Imax/Imin > 3.9
   * (w_c / wn = sqrt(2 r^2 + r sqrt(4 r^2 + 1)), r = Imax/Imin; bare bus:
   * r = 2.2, 0.20 rad). */
  const double zeta = 1.0;
  const double tau_d = 1.5 / control_hz; /* [s] latency tick + ZOH half-sample */
  const double max_loss = 0.35;          /* [rad] */
  double wn_p = 0.05, wn_a = 0.3;        /* [rad/s] */

  const double wc_p = ctrl_crossover(mass_kg * wn_p * wn_p, 2.0 * zeta * wn_p * mass_kg, mass_kg);
  if (wc_p * tau_d > max_loss) wn_p *= max_loss / (wc_p * tau_d);
  const double wc_a = ctrl_crossover(I_max * wn_a * wn_a, 2.0 * zeta * wn_a * I_max, I_min);
  if (wc_a * tau_d > max_loss) wn_a *= max_loss / (wc_a * tau_d);

  ctrl_pid_gains(&p->pos, mass_kg, wn_p, zeta, thrust_max_N);
  ctrl_pid_gains(&p->att, I_max, wn_a, zeta, torque_max_Nm);
}

/* The position loop's noise band (docs/physics.md, "Pose control").
 *
 * The loop flies on an estimate x^ = x + n, and a linear loop answers the
 * estimate's error n as it answers a real one: with the filter's error
 * wandering at or below the loop's 0.05 rad/s (GNSS at 1 Hz, filtered: a
 * few cm to 0.1 m and mm/s, correlated over tens of seconds) the bus is
 * moved along n at a cost of about m |n''| -- thrust spent moving a bus that
 * was where it should be.  Lowering the bandwidth only scales that (w_c^2)
 * and weakens the loop against real errors everywhere.  Instead the loop
 * keeps its design and acts only on what the estimate can tell from noise.
 * The PD error of an axis,
 *     s = e + T e_dot,   T = kd / kp = 2 zeta / wn  (40 s),
 * is what the P and D terms act on (F = kp s).  Its noise from the
 * estimate's sigmas is at most sigma_r + T sigma_v (the r-v covariance is
 * not passed; |P_rv| <= sigma_r sigma_v bounds it), so the band is
 *     b = min(band_k (sigma_r + T sigma_v), band_max_m)
 * and the loop acts on the excess of s over it, s' = sign(s) max(|s| - b, 0)
 * (e and e_dot scaled together by s'/s).  Inside the band a rate the
 * estimate can still tell, |e_dot| > band_k sigma_v, is damped (kd times
 * its excess), so a bus never coasts through the band faster than the rate
 * noise.  Hence:
 * * a bus at rest on its reference holds still whatever its estimate says
 *   within the band (the feed-forward m a_ref still flies the reference);
 *   for a Gaussian s of sigma_s the thrust is kp E(|s| - b)+, a fraction
 *   (phi(k) - k Q(k)) / phi(0) of the linear loop's: <= 0.021 at k = 2;
 * * a real offset beyond the band decays as designed (the linear loop
 *   shifted by b) until s enters the band; the bus ends within b of its
 *   reference, possibly at the far edge after coasting through at no more
 *   than band_k sigma_v -- what an estimate of those sigmas can say anyway;
 * * stability: the dead zone's describing function N(A) is in [0, 1], so
 *   the loop gain only falls; the PD on 1/(m s^2) with the delay crosses
 *   -180 deg only at ~10 rad/s, where its gain is 0.01: no limit cycle.
 *   With the integrator the loop would be conditionally stable (-180 deg at
 *   wn / sqrt(20), gain 20: a small N rings), and an integral charged
 *   outside the band would keep pushing inside it (a 1 m offset charges 2
 *   / wn = 40 m s, 19 mN).  So while the band is on the position integrator
 *   is held at zero: a steady disturbance d is held by P, d / kp beyond the
 *   band (1 cm per mN at 37 kg);
 * * zero sigmas (truth): the band is skipped, the commands are the linear
 *   loop's bit for bit. */
static int ctrl_band(const ctrl_params *p, double sigma_r, double sigma_v, double *e, double *ed) {
  if (p->band_k <= 0.0 || (sigma_r <= 0.0 && sigma_v <= 0.0)) return 0;
  const double T = p->pos.kp > 0.0 ? p->pos.kd / p->pos.kp : 0.0; /* [s] */
  const double b = fmin(p->band_k * (sigma_r + T * sigma_v), p->band_max_m); /* [m] */
  const double sa = fabs(*e + T * *ed);
  if (sa > b) {
    const double g = 1.0 - b / sa;
    *e *= g;
    *ed *= g;
  } else { /* inside: only a rate beyond its own noise band, damped */
    const double bv = p->band_k * sigma_v, a = fabs(*ed);
    *e = 0.0;
    *ed = a > bv ? *ed * (1.0 - bv / a) : 0.0;
  }
  return 1;
}

void ctrl_reset(ctrl_state *s) {
  for (int i = 0; i < 3; i++) {
    pid_reset(&s->pos[i]);
    pid_reset(&s->att[i]);
  }
}

/* Vector-level anti-windup: after the vector u was found to need a scale
 * k < 1, freeze the integrator of each axis whose output points along its
 * error (restore the value before this step) and take that step's integral
 * contribution back out of u, so the output is the one of a frozen
 * integrator.  Returns 1 when u changed (it then has to be limited again). */
static int ctrl_freeze(pid_state pid[3], const pid_params *g, const double saved[3],
                       const double e[3], double u[3], double k) {
  if (k >= 1.0) return 0;
  int changed = 0;
  for (int i = 0; i < 3; i++) {
    pid[i].saturated = 1;
    if (u[i] * e[i] > 0.0 && pid[i].integral != saved[i]) {
      u[i] -= g->ki * (pid[i].integral - saved[i]);
      pid[i].integral = saved[i];
      changed = 1;
    }
  }
  return changed;
}

#ifndef NDEBUG
static int ctrl_finite(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}
#endif

void ctrl_step(ctrl_state *s, const ctrl_params *p, const traj_ref *ref,
               const ctrl_meas *m, double dt, ctrl_out *out) {
  assert(dt > 0.0);
  assert(ctrl_finite(m->r, 3) && ctrl_finite(m->v, 3) && ctrl_finite(m->q, 4) &&
         ctrl_finite(m->w_B, 3));
  assert(ctrl_finite(m->sigma_r_m, 3) && ctrl_finite(m->sigma_v_mps, 3) && p->band_k >= 0.0 && p->band_max_m > 0.0);
  assert(m->w_rel >= 0.0 && m->w_rel <= 1.0);
  assert(m->w_rel == 0.0 || (ctrl_finite(m->r_rel, 3) && ctrl_finite(m->v_rel, 3) &&
                             ctrl_finite(m->sigma_rel_r_m, 3) && ctrl_finite(m->sigma_rel_v_mps, 3)));
  assert(ctrl_finite(ref->p, 3) && ctrl_finite(ref->v, 3) && ctrl_finite(ref->a, 3) &&
         ctrl_finite(ref->q, 4) && ctrl_finite(ref->w_B, 3) && ctrl_finite(ref->dw_B, 3));

  double q[4] = {m->q[0], m->q[1], m->q[2], m->q[3]};
  att_quat_normalize(q);

  /* ---- position, LVLH axes ---- */
  double e_p[3], F_L[3], saved_p[3];
  for (int i = 0; i < 3; i++) {
    saved_p[i] = s->pos[i].integral;
    e_p[i] = ref->p[i] - m->r[i];                         /* [m] */
    double ed = ref->v[i] - m->v[i];                      /* [m/s] */
    const double ff = p->mass_kg * ref->a[i];             /* [N] */
    int banded = ctrl_band(p, m->sigma_r_m[i], m->sigma_v_mps[i], &e_p[i], &ed);
    if (m->w_rel > 0.0) { /* the second estimate's error, its own band (ctrl_meas) */
      double e_r = ref->p[i] - m->r_rel[i], ed_r = ref->v[i] - m->v_rel[i];
      banded |= ctrl_band(p, m->sigma_rel_r_m[i], m->sigma_rel_v_mps[i], &e_r, &ed_r);
      e_p[i] = (1.0 - m->w_rel) * e_p[i] + m->w_rel * e_r;
      ed = (1.0 - m->w_rel) * ed + m->w_rel * ed_r;
    }
    if (banded) {
      pid_params pd = p->pos; /* the band's PD: no integral action (ctrl_band) */
      pd.ki = 0.0;
      s->pos[i].integral = saved_p[i] = 0.0;
      F_L[i] = pid_step(&s->pos[i], &pd, e_p[i], ed, ff, dt);
      s->pos[i].integral = 0.0;
    } else {
      F_L[i] = pid_step(&s->pos[i], &p->pos, e_p[i], ed, ff, dt);
    }
  }
  att_rotate_inv(q, F_L, out->force_B); /* LVLH -> body, measured attitude */
  /* A uniform scale of F_B is the same uniform scale of F_L, so the sign
   * test of the freeze can be made on the LVLH components. */
  const double kf = ctrl_limit_vec(out->force_B, p->thrust_max_N);
  if (ctrl_freeze(s->pos, &p->pos, saved_p, e_p, F_L, kf)) {
    att_rotate_inv(q, F_L, out->force_B);
    (void)ctrl_limit_vec(out->force_B, p->thrust_max_N);
  }

  /* ---- attitude, current body axes ---- */
  double qc[4], dq[4], e_a[3], w_ref[3], dw_ref[3];
  att_quat_conj(q, qc);
  att_quat_mul(qc, ref->q, dq);          /* current -> reference, body axes */
  att_rotvec_from_quat(dq, e_a);         /* [rad], shortest arc */
  double w_rel[3] = {ref->w_B[0], ref->w_B[1], ref->w_B[2]};
  if (p->n_radps != 0.0) { /* + the LVLH frame's rate, in the reference's body axes */
    const double wL[3] = {0.0, 0.0, p->n_radps};
    double wB[3];
    att_rotate_inv(ref->q, wL, wB);
    for (int i = 0; i < 3; i++) w_rel[i] += wB[i];
  }
  att_rotate(dq, w_rel, w_ref);          /* reference body -> current body */
  att_rotate(dq, ref->dw_B, dw_ref);

  double Iw[3], gyro[3], Idw[3];
  for (int i = 0; i < 3; i++) {
    Iw[i] = p->I_B[i][0] * m->w_B[0] + p->I_B[i][1] * m->w_B[1] + p->I_B[i][2] * m->w_B[2];
    Idw[i] = p->I_B[i][0] * dw_ref[0] + p->I_B[i][1] * dw_ref[1] + p->I_B[i][2] * dw_ref[2];
  }
  vec_cross(m->w_B, Iw, gyro); /* w x (I w) [N m] */

  double saved_a[3];
  for (int i = 0; i < 3; i++) {
    saved_a[i] = s->att[i].integral;
    const double ed = w_ref[i] - m->w_B[i]; /* [rad/s] */
    out->torque_B[i] = pid_step(&s->att[i], &p->att, e_a[i], ed, Idw[i] + gyro[i], dt);
  }
  double tau[3] = {out->torque_B[0], out->torque_B[1], out->torque_B[2]};
  const double kt = ctrl_limit_vec(out->torque_B, p->torque_max_Nm);
  if (ctrl_freeze(s->att, &p->att, saved_a, e_a, tau, kt)) {
    for (int i = 0; i < 3; i++) out->torque_B[i] = tau[i];
    (void)ctrl_limit_vec(out->torque_B, p->torque_max_Nm);
  }
}

/* Formation keeping (ctrl.h). */
const char *ctrl_strerror(int err) {
  switch (err) {
#define CTRL_STR_(name, val, str) \
  case name: return str;
    CTRL_ERRNO_MAP(CTRL_STR_)
#undef CTRL_STR_
  }
  return "unknown ctrl error";
}

void ctrl_keep_default_params(ctrl_keep_params *p, double n_radps) {
  p->w_radps = 2.0 * M_PI / 600.0;
  p->zeta = 1.0;
  p->n_radps = n_radps;
  p->dump_T_s = 60.0;
  p->dump_f_max_N = 0.01;
  p->dump_sv_min = 1e-6;
  p->share_T_s = 200.0;
}

void ctrl_keep_accel(const ctrl_keep_params *p, const double c[3], const double cd[3], const double c_ref[3],
                     double a_L[3]) {
  const double w2 = p->w_radps * p->w_radps, d = 2.0 * p->zeta * p->w_radps, n = p->n_radps;
  const double cw[3] = {3.0 * n * n * c[0] + 2.0 * n * cd[1], -2.0 * n * cd[0], -n * n * c[2]};
  for (int i = 0; i < 3; i++) a_L[i] = -w2 * (c[i] - c_ref[i]) - d * cd[i] - cw[i];
}

void ctrl_keep_member_accel(const ctrl_keep_params *p, const double c[3], const double cd[3],
                            const double c_ref[3], const double r[3], const double v[3], const double d[3],
                            double a_L[3]) {
  const double w2 = p->w_radps * p->w_radps, kd = 2.0 * p->zeta * p->w_radps;
  ctrl_keep_accel(p, c, cd, c_ref, a_L);
  for (int i = 0; i < 3; i++) a_L[i] += w2 * (c[i] + d[i] - r[i]) + kd * (cd[i] - v[i]);
}

void ctrl_keep_dump_torque(const ctrl_keep_params *p, const double H_L[3], double tau_L[3]) {
  for (int i = 0; i < 3; i++) tau_L[i] = -H_L[i] / p->dump_T_s;
}

void ctrl_keep_share_torque(const ctrl_keep_params *p, const double h_L[3], const double H_L[3], int n,
                            double tau_L[3]) {
  for (int i = 0; i < 3; i++) tau_L[i] = n > 0 ? (h_L[i] - H_L[i] / (double)n) / p->share_T_s : 0.0;
}

/* Eigen-decomposition of the symmetric 3x3 A (destroyed): cyclic Jacobi
 * rotations in a fixed order until the off-diagonal is negligible, so the
 * result is a pure function of A.  The eigenvalues in lam, the eigenvectors
 * the columns of V. */
static void ctrl_sym_eig3(double A[3][3], double lam[3], double V[3][3]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) V[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 50; sweep++) {
    const double off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
    const double diag = A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (int p = 0; p < 2; p++)
      for (int q = p + 1; q < 3; q++) {
        if (A[p][q] == 0.0) continue;
        /* the rotation that zeroes A[p][q] (Golub & Van Loan, Algorithm 8.4.1) */
        const double th = (A[q][q] - A[p][p]) / (2.0 * A[p][q]);
        const double t = (th >= 0.0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
        const double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; k++) { /* A <- A G */
          const double akp = A[k][p], akq = A[k][q];
          A[k][p] = c * akp - s * akq;
          A[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; k++) { /* A <- G^T A */
          const double apk = A[p][k], aqk = A[q][k];
          A[p][k] = c * apk - s * aqk;
          A[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; k++) { /* V <- V G */
          const double vkp = V[k][p], vkq = V[k][q];
          V[k][p] = c * vkp - s * vkq;
          V[k][q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < 3; i++) lam[i] = A[i][i];
}

/* The allocation over the live members (ctrl.h ctrl_keep_alloc_live);
 * F_net NULL: the zero-sum set of ctrl_keep_alloc, its torque out about the
 * centroid (the same for every point).  f_max_N the largest |F_i|. */
static int keep_alloc(const ctrl_keep_params *p, const double (*r)[3], const int *live, int n, const double F_net[3],
                      const double tau[3], double f_max_N, double (*F)[3], double F_out[3], double tau_out[3]) {
  if (p == NULL || r == NULL || tau == NULL || F == NULL || n < 1 || !(f_max_N > 0.0) || !isfinite(f_max_N) ||
      !(p->dump_sv_min >= 0.0))
    return CTRL_EINVAL;
  for (int k = 0; k < 3; k++)
    if (!isfinite(tau[k]) || (F_net != NULL && !isfinite(F_net[k]))) return CTRL_EINVAL;
  double g[3] = {0, 0, 0};
  int n_live = 0;
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++)
      if (!isfinite(r[i][k])) return CTRL_EINVAL;
    if (live != NULL && !live[i]) continue;
    n_live++;
    for (int k = 0; k < 3; k++) g[k] += r[i][k];
  }
  if (n_live < 1) return CTRL_EINVAL;
  for (int k = 0; k < 3; k++) g[k] /= (double)n_live;
  /* J = sum (|e|^2 I - e e^T) about the centroid */
  double J[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < n; i++) {
    if (live != NULL && !live[i]) continue;
    const double e[3] = {r[i][0] - g[0], r[i][1] - g[1], r[i][2] - g[2]};
    const double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) J[a][b] += (a == b ? e2 : 0.0) - e[a] * e[b];
  }
  /* the torque about the centroid: a net force F_net at g makes g x F_net of tau */
  double tg[3] = {tau[0], tau[1], tau[2]};
  if (F_net != NULL) {
    tg[0] -= g[1] * F_net[2] - g[2] * F_net[1];
    tg[1] -= g[2] * F_net[0] - g[0] * F_net[2];
    tg[2] -= g[0] * F_net[1] - g[1] * F_net[0];
  }
  double lam[3], V[3][3];
  ctrl_sym_eig3(J, lam, V);
  const double lmax = fmax(lam[0], fmax(lam[1], lam[2]));
  /* mu = J^+ tau over the eigenvalues that take torque */
  double mu[3] = {0, 0, 0};
  for (int j = 0; j < 3; j++) {
    if (!(lmax > 0.0) || lam[j] <= p->dump_sv_min * lmax) continue;
    const double c = (V[0][j] * tg[0] + V[1][j] * tg[1] + V[2][j] * tg[2]) / lam[j];
    for (int k = 0; k < 3; k++) mu[k] += c * V[k][j];
  }
  double fmax_seen = 0.0;
  for (int i = 0; i < n; i++) {
    if (live != NULL && !live[i]) {
      F[i][0] = F[i][1] = F[i][2] = 0.0;
      continue;
    }
    const double e[3] = {r[i][0] - g[0], r[i][1] - g[1], r[i][2] - g[2]};
    F[i][0] = mu[1] * e[2] - mu[2] * e[1];
    F[i][1] = mu[2] * e[0] - mu[0] * e[2];
    F[i][2] = mu[0] * e[1] - mu[1] * e[0];
    if (F_net != NULL)
      for (int k = 0; k < 3; k++) F[i][k] += F_net[k] / (double)n_live;
    fmax_seen = fmax(fmax_seen, sqrt(F[i][0] * F[i][0] + F[i][1] * F[i][1] + F[i][2] * F[i][2]));
  }
  const double k = fmax_seen > f_max_N ? f_max_N / fmax_seen : 1.0;
  if (k < 1.0)
    for (int i = 0; i < n; i++)
      for (int j = 0; j < 3; j++) F[i][j] *= k;
  if (F_out != NULL) {
    F_out[0] = F_out[1] = F_out[2] = 0.0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < 3; j++) F_out[j] += F[i][j];
  }
  if (tau_out != NULL) {
    tau_out[0] = tau_out[1] = tau_out[2] = 0.0;
    for (int i = 0; i < n; i++) {
      /* zero-sum: about the centroid; else about the origin of r */
      const double e[3] = {r[i][0] - (F_net != NULL ? 0.0 : g[0]), r[i][1] - (F_net != NULL ? 0.0 : g[1]),
                           r[i][2] - (F_net != NULL ? 0.0 : g[2])};
      tau_out[0] += e[1] * F[i][2] - e[2] * F[i][1];
      tau_out[1] += e[2] * F[i][0] - e[0] * F[i][2];
      tau_out[2] += e[0] * F[i][1] - e[1] * F[i][0];
    }
  }
  return CTRL_OK;
}

int ctrl_keep_alloc(const ctrl_keep_params *p, const double (*r)[3], int n, const double tau[3], double (*F)[3],
                    double tau_out[3]) {
  if (p == NULL) return CTRL_EINVAL;
  return keep_alloc(p, r, NULL, n, NULL, tau, p->dump_f_max_N, F, NULL, tau_out);
}

int ctrl_keep_alloc_live(const ctrl_keep_params *p, const double (*r)[3], const int *live, int n,
                         const double F_net[3], const double tau[3], double f_max_N, double (*F)[3], double F_out[3],
                         double tau_out[3]) {
  if (live == NULL || F_net == NULL) return CTRL_EINVAL;
  return keep_alloc(p, r, live, n, F_net, tau, f_max_N, F, F_out, tau_out);
}
