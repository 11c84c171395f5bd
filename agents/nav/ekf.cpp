// ekf.cpp — error-state EKF and navigation tiers on Eigen 3 (ekf.h).
//
// Every matrix is fixed-size (stack): no allocation anywhere; debug builds
// also run Eigen's runtime malloc guard.  Every entry point computes into
// locals and writes the state only at the end, so an error leaves it
// untouched; every entry point catches all exceptions.
#ifndef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "ekf.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

#include "att.h"

namespace {

constexpr uint32_t kMagic = 0x454b4631u;  // "EKF1"

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat3x12 = Eigen::Matrix<double, 3, 12>;
using RMat6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
using RMat12 = Eigen::Matrix<double, 12, 12, Eigen::RowMajor>;
using RMat6x3 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;
using RMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

struct NoMallocScope {
  NoMallocScope() { set(false); }
  ~NoMallocScope() { set(true); }
  NoMallocScope(const NoMallocScope &) = delete;
  NoMallocScope &operator=(const NoMallocScope &) = delete;
  static void set(bool allowed) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(allowed);
#else
    (void)allowed;
#endif
  }
};

bool fin(double v) { return std::isfinite(v); }
bool fin3(const double *v) { return fin(v[0]) && fin(v[1]) && fin(v[2]); }
bool finn(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!fin(v[i])) return false;
  return true;
}
bool sigma_ok(double s) { return fin(s) && s > 0.0; }

Mat3 skew(const Vec3 &v) {
  Mat3 m;
  m << 0.0, -v(2), v(1), v(2), 0.0, -v(0), -v(1), v(0), 0.0;
  return m;
}

Mat3 dcm(const double q[4]) {
  double R[3][3];
  att_dcm_from_quat(q, R);
  Mat3 m;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) m(i, j) = R[i][j];
  return m;
}

// exp(M) by scaling and squaring with a Taylor series summed to machine
// precision (terms below 1e-18 of the sum; ||M / 2^s||_1 <= 0.5 gives a
// geometric tail).  Deterministic: a pure function of the bits of M.
template <int N>
Eigen::Matrix<double, N, N> expm(const Eigen::Matrix<double, N, N> &M) {
  using MatN = Eigen::Matrix<double, N, N>;
  const double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int sq = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && sq < 60) {
    scale *= 0.5;
    sq++;
  }
  const MatN A = M * scale;
  MatN sum = MatN::Identity();
  MatN term = MatN::Identity();
  for (int k = 1; k <= 40; k++) {
    term = (term * A) / static_cast<double>(k);
    sum += term;
    if (term.cwiseAbs().maxCoeff() <= 1e-18 * sum.cwiseAbs().maxCoeff()) break;
  }
  for (int i = 0; i < sq; i++) sum = (sum * sum).eval();
  return sum;
}

// CW system matrix of (r, v): r'' = K r + W v + a.
Mat6 cw_A(double n) {
  Mat6 A = Mat6::Zero();
  A.block<3, 3>(0, 3) = Mat3::Identity();
  A(3, 0) = 3.0 * n * n;
  A(5, 2) = -n * n;
  A(3, 4) = 2.0 * n;
  A(4, 3) = -2.0 * n;
  return A;
}

// Translational discretization for (n, dt, qa): Phi = exp(A dt), Gam =
// int_0^dt exp(A s) ds B (B = [0; I], from the augmented exponential of
// [[A, B], [0, 0]] dt), Q = int_0^dt exp(A s) B qa^2 B' exp(A s)' ds by
// Van Loan (1978): exp([[-A, BqB'], [0, A']] dt) = [[., F12], [0, F22]],
// Phi = F22', Q = Phi F12.
void trans_disc(double n, double dt, double qa, Mat6 &Phi, Eigen::Matrix<double, 6, 3> &Gam,
                Mat6 &Q) {
  const Mat6 A = cw_A(n);
  Eigen::Matrix<double, 9, 9> M9 = Eigen::Matrix<double, 9, 9>::Zero();
  M9.block<6, 6>(0, 0) = A * dt;
  M9.block<3, 3>(3, 6) = Mat3::Identity() * dt;
  const Eigen::Matrix<double, 9, 9> E9 = expm<9>(M9);
  Eigen::Matrix<double, 12, 12> V = Eigen::Matrix<double, 12, 12>::Zero();
  V.block<6, 6>(0, 0) = -A * dt;
  V.block<3, 3>(3, 9) = Mat3::Identity() * (qa * qa * dt);
  V.block<6, 6>(6, 6) = A.transpose() * dt;
  const Eigen::Matrix<double, 12, 12> EV = expm<12>(V);
  const Mat6 Phi_v = EV.block<6, 6>(6, 6).transpose();
  Q = Phi_v * EV.block<6, 6>(0, 6);
  Q = (0.5 * (Q + Q.transpose())).eval();
  Phi = E9.block<6, 6>(0, 0);
  Gam = E9.block<6, 3>(0, 6);
}

// Right Jacobian of SO(3) times dt: int_0^dt exp(-[w x] u) du, i.e. the
// effect on the local attitude after dt of a constant rate error (the bias).
Mat3 jr_dt(const Vec3 &w, double dt) {
  const double a = w.norm();
  const double th = a * dt;
  const Mat3 W = skew(w);
  double c1, c2;  // coefficients of [w x] and [w x]^2
  if (th < 1e-4) {
    // Series: -(dt^2/2 - a^2 dt^4/24), dt^3/6 - a^2 dt^5/120 (error ~ th^4).
    c1 = -(dt * dt / 2.0 - a * a * dt * dt * dt * dt / 24.0);
    c2 = dt * dt * dt / 6.0 - a * a * dt * dt * dt * dt * dt / 120.0;
  } else {
    c1 = -(1.0 - std::cos(th)) / (a * a);
    c2 = (th - std::sin(th)) / (a * a * a);
  }
  return Mat3::Identity() * dt + c1 * W + c2 * W * W;
}

void quat_exp(const Vec3 &phi, double q[4]) {
  const double rv[3] = {phi(0), phi(1), phi(2)};
  att_quat_from_rotvec(rv, q);
}

// q_LB after dt: Exp_L(-w_LI dt) (x) q (x) Exp(w_B dt).
void att_step(const double q[4], const Vec3 &w_B, double n, double dt, double out[4]) {
  double eb[4], el[4], t[4];
  quat_exp(w_B * dt, eb);
  quat_exp(Vec3(0.0, 0.0, -n * dt), el);
  att_quat_mul(q, eb, t);
  att_quat_mul(el, t, out);
  att_quat_normalize(out);
}

bool quat_ok(const double q[4]) {
  if (!finn(q, 4)) return false;
  const double nn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::fabs(nn - 1.0) <= 1e-3;
}

bool live(const ekf_state *s) { return s != nullptr && s->magic == kMagic; }

// Symmetric PSD 3x3 (the target covariance): symmetric within 1e-9 of its
// largest entry, eigenvalues >= -1e-12 of the largest magnitude.
bool cov3_ok(const double *P, Mat3 &out) {
  if (!finn(P, 9)) return false;
  const Eigen::Map<const RMat3> M(P);
  const double mx = M.cwiseAbs().maxCoeff();
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * mx) return false;
  out = 0.5 * (M + M.transpose());
  if (mx == 0.0) return true;
  Eigen::SelfAdjointEigenSolver<Mat3> es(out, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return false;
  const Vec3 ev = es.eigenvalues();
  return ev.minCoeff() >= -1e-12 * ev.cwiseAbs().maxCoeff();
}

int reset_impl(ekf_state *s, const ekf_params *p, const ekf_init_state *x0, bool keep_counts) {
  if (s == nullptr || p == nullptr || x0 == nullptr) return EKF_EINVAL;
  if (ekf_params_check(p) != 0) return EKF_EPARAMS;
  if (!fin3(x0->r_L) || !fin3(x0->v_L) || !fin3(x0->b_B) || !finn(x0->q_LB, 4))
    return EKF_ENONFINITE;
  if (!quat_ok(x0->q_LB)) return EKF_EQUAT;
  uint64_t acc[EKF_MEAS_COUNT], rej[EKF_MEAS_COUNT];
  const bool keep = keep_counts && live(s);
  if (keep) {
    std::memcpy(acc, s->n_accepted, sizeof acc);
    std::memcpy(rej, s->n_rejected, sizeof rej);
  }
  std::memset(s, 0, sizeof *s);
  if (keep) {
    std::memcpy(s->n_accepted, acc, sizeof acc);
    std::memcpy(s->n_rejected, rej, sizeof rej);
  }
  s->magic = kMagic;
  s->t_ns = x0->t_ns;
  for (int i = 0; i < 3; i++) {
    s->r_L[i] = x0->r_L[i];
    s->v_L[i] = x0->v_L[i];
    s->b_B[i] = x0->b_B[i];
  }
  for (int i = 0; i < 4; i++) s->q_LB[i] = x0->q_LB[i];
  att_quat_normalize(s->q_LB);
  const double sg[4] = {p->sigma0_r_m, p->sigma0_v_mps, p->sigma0_att_rad, p->sigma0_bias_radps};
  for (int i = 0; i < 12; i++) s->P[i * 12 + i] = sg[i / 3] * sg[i / 3];
  s->last_nis = 0.0;
  s->last_nis_dof = 0;
  return EKF_OK;
}

// The generic update (Joseph form, attitude reset, gate).  y = z - h(x),
// H its Jacobian, R the noise covariance.  Writes s only at the end.
template <int M>
int update_impl(ekf_state *s, const ekf_params *p, ekf_meas kind,
                const Eigen::Matrix<double, M, 1> &y, const Eigen::Matrix<double, M, 12> &H,
                const Eigen::Matrix<double, M, M> &R) {
  using MatM = Eigen::Matrix<double, M, M>;
  using MatMx12 = Eigen::Matrix<double, M, 12>;
  const Mat12 P = Eigen::Map<const RMat12>(s->P);
  const MatMx12 HP = H * P;
  MatM S = HP * H.transpose() + R;
  S = (0.5 * (S + S.transpose())).eval();
  Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) return EKF_ENUMERIC;
  const double nis = y.dot(llt.solve(y));
  if (!fin(nis)) return EKF_ENUMERIC;
  const double gate = M == 6 ? p->gate_6dof : p->gate_3dof;
  if (nis > gate) {
    s->n_rejected[kind]++;
    s->last_nis = nis;
    s->last_nis_dof = M;
    return EKF_EGATE;
  }
  // K = P H' S^-1, so K' = S^-1 H P (S symmetric).
  const Eigen::Matrix<double, 12, M> K = llt.solve(HP).transpose();
  const Vec12 dx = K * y;
  const Mat12 IKH = Mat12::Identity() - K * H;
  Mat12 Pn = IKH * P * IKH.transpose() + K * R * K.transpose();
  // Inject: q = q (x) Exp(dtheta); covariance of the new error, G P G'
  // with G = I - [dtheta/2 x] on the attitude block.
  const Vec3 dth = dx.segment<3>(6);
  Mat12 G = Mat12::Identity();
  G.block<3, 3>(6, 6) -= 0.5 * skew(dth);
  Pn = (G * Pn * G.transpose()).eval();
  Pn = (0.5 * (Pn + Pn.transpose())).eval();
  double dq[4], qn[4];
  quat_exp(dth, dq);
  att_quat_mul(s->q_LB, dq, qn);
  att_quat_normalize(qn);
  double r[3], v[3], b[3];
  for (int i = 0; i < 3; i++) {
    r[i] = s->r_L[i] + dx(i);
    v[i] = s->v_L[i] + dx(3 + i);
    b[i] = s->b_B[i] + dx(9 + i);
  }
  if (!Pn.allFinite() || !fin3(r) || !fin3(v) || !fin3(b) || !finn(qn, 4)) return EKF_ENUMERIC;
  for (int i = 0; i < 12; i++)
    if (!(Pn(i, i) > 0.0)) return EKF_ENUMERIC;
  // Commit.
  for (int i = 0; i < 3; i++) {
    s->r_L[i] = r[i];
    s->v_L[i] = v[i];
    s->b_B[i] = b[i];
  }
  for (int i = 0; i < 4; i++) s->q_LB[i] = qn[i];
  Eigen::Map<RMat12>(s->P) = Pn;
  s->n_accepted[kind]++;
  s->last_nis = nis;
  s->last_nis_dof = M;
  return EKF_OK;
}

// Vision / capture: z_B = R_BL (p_t - r) - c_B.
void vision_model(const ekf_state *s, const double p_t[3], const double c_B[3], Vec3 &h,
                  Mat3x12 &H, Mat3 &R_LB) {
  R_LB = dcm(s->q_LB);
  const Vec3 d(p_t[0] - s->r_L[0], p_t[1] - s->r_L[1], p_t[2] - s->r_L[2]);
  const Vec3 u = R_LB.transpose() * d;
  h = u - Vec3(c_B[0], c_B[1], c_B[2]);
  // R_true' = (I - [dth x]) R_hat', so h_true = h - R_BL dr + [u x] dth.
  H.setZero();
  H.block<3, 3>(0, 0) = -R_LB.transpose();
  H.block<3, 3>(0, 6) = skew(u);
}

int vision_impl(ekf_state *s, const ekf_params *p, ekf_meas kind, const double z_B[3],
                const double p_t[3], const double P_t[9], const double c_B[3], double sigma) {
  if (!live(s) || p == nullptr || z_B == nullptr || p_t == nullptr || P_t == nullptr ||
      c_B == nullptr)
    return EKF_EINVAL;
  if (ekf_params_check(p) != 0) return EKF_EPARAMS;
  if (!fin3(z_B) || !fin3(p_t) || !fin3(c_B) || !finn(P_t, 9) || std::isnan(sigma))
    return EKF_ENONFINITE;
  if (!sigma_ok(sigma)) return EKF_ESIGMA;
  Mat3 Pt;
  if (!cov3_ok(P_t, Pt)) return EKF_ECOV;
  Vec3 h;
  Mat3x12 H;
  Mat3 R_LB;
  vision_model(s, p_t, c_B, h, H, R_LB);
  const Vec3 y = Vec3(z_B[0], z_B[1], z_B[2]) - h;
  const Mat3 R = sigma * sigma * Mat3::Identity() + R_LB.transpose() * Pt * R_LB;
  return update_impl<3>(s, p, kind, y, H, R);
}

}  // namespace

extern "C" {

const char *ekf_strerror(int err) {
  switch (err) {
#define EKF_STR_(name, val, str) \
  case (val):                    \
    return (str);
    EKF_ERRNO_MAP(EKF_STR_)
#undef EKF_STR_
    default:
      return "unknown ekf error";
  }
}

void ekf_tier_params_default(ekf_tier_params *tp) {
  if (tp == nullptr) return;
  tp->vision_in_m = 15.0;
  tp->vision_out_m = 16.0;
  tp->capture_in_m = 0.05;
  tp->capture_out_m = 0.075;
}

static int tier_params_ok(const ekf_tier_params *tp) {
  return fin(tp->vision_in_m) && fin(tp->vision_out_m) && fin(tp->capture_in_m) &&
         fin(tp->capture_out_m) && tp->capture_in_m > 0.0 &&
         tp->capture_in_m <= tp->capture_out_m && tp->capture_out_m < tp->vision_in_m &&
         tp->vision_in_m <= tp->vision_out_m;
}

int ekf_tier_select(const ekf_tier_params *tp, nav_tier prev, double range_m, int vision_valid,
                    int latch_closed, nav_tier *out) {
  if (tp == nullptr || out == nullptr) return EKF_EINVAL;
  if (!tier_params_ok(tp)) return EKF_EPARAMS;
  if (prev != NAV_TIER_GNSS && prev != NAV_TIER_VISION && prev != NAV_TIER_CAPTURE)
    return EKF_ERANGE;
  if (!fin(range_m) || range_m < 0.0) return EKF_ERANGE;
  nav_tier t;
  if (latch_closed) {
    t = NAV_TIER_CAPTURE;
  } else if (!vision_valid) {
    t = NAV_TIER_GNSS;
  } else if (range_m <= tp->capture_in_m ||
             (prev == NAV_TIER_CAPTURE && range_m <= tp->capture_out_m)) {
    t = NAV_TIER_CAPTURE;
  } else if (range_m <= tp->vision_in_m ||
             (prev != NAV_TIER_GNSS && range_m <= tp->vision_out_m)) {
    t = NAV_TIER_VISION;
  } else {
    t = NAV_TIER_GNSS;
  }
  *out = t;
  return EKF_OK;
}

const char *ekf_tier_name(nav_tier t) {
  switch (t) {
    case NAV_TIER_GNSS:
      return "gnss";
    case NAV_TIER_VISION:
      return "vision";
    case NAV_TIER_CAPTURE:
      return "capture";
    default:
      return "unknown";
  }
}

void ekf_params_default(ekf_params *p) {
  if (p == nullptr) return;
  p->n_radps = 0.0;
  p->accel_noise = 1e-3;
  p->gyro_noise = 1e-5 * std::sqrt(0.1);
  p->gyro_bias_rw = 1e-6;
  p->sigma0_r_m = 0.5;
  p->sigma0_v_mps = 0.05;
  p->sigma0_att_rad = 1e-3;
  p->sigma0_bias_radps = 1e-4;
  p->max_dt_s = 1.0;
  p->gate_3dof = 16.266;  // chi2(3) 99.9 % quantile
  p->gate_6dof = 22.458;  // chi2(6) 99.9 % quantile
  p->sigma_gnss_r_m = 0.5;
  p->sigma_gnss_v_mps = 0.05;
  p->sigma_star_rad = 5e-5;
  p->vision_sigma_ref_m = 0.01;
  p->vision_range_ref_m = 5.0;
  p->sigma_capture_m = 1e-3;
  ekf_tier_params_default(&p->tier);
}

int ekf_params_check(const ekf_params *p) {
  if (p == nullptr) return EKF_EINVAL;
  const double nonneg[4] = {p->n_radps, p->accel_noise, p->gyro_noise, p->gyro_bias_rw};
  for (double v : nonneg)
    if (!fin(v) || v < 0.0) return EKF_EPARAMS;
  const double pos[11] = {p->sigma0_r_m,        p->sigma0_v_mps,     p->sigma0_att_rad,
                          p->sigma0_bias_radps,  p->max_dt_s,         p->sigma_gnss_r_m,
                          p->sigma_gnss_v_mps,   p->sigma_star_rad,   p->vision_sigma_ref_m,
                          p->vision_range_ref_m, p->sigma_capture_m};
  for (double v : pos)
    if (!sigma_ok(v)) return EKF_EPARAMS;
  if (std::isnan(p->gate_3dof) || !(p->gate_3dof > 0.0)) return EKF_EPARAMS;
  if (std::isnan(p->gate_6dof) || !(p->gate_6dof > 0.0)) return EKF_EPARAMS;
  if (!tier_params_ok(&p->tier)) return EKF_EPARAMS;
  return EKF_OK;
}

double ekf_vision_sigma_m(const ekf_params *p, double rho_m) {
  if (ekf_params_check(p) != 0 || !fin(rho_m) || rho_m < 0.0) return NAN;
  const double k = rho_m / p->vision_range_ref_m;
  return p->vision_sigma_ref_m * k * k;
}

int ekf_init(ekf_state *s, const ekf_params *p, const ekf_init_state *x0) {
  try {
    NoMallocScope guard;
    return reset_impl(s, p, x0, false);
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_reset(ekf_state *s, const ekf_params *p, const ekf_init_state *x0) {
  try {
    NoMallocScope guard;
    return reset_impl(s, p, x0, true);
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

void ekf_fini(ekf_state *s) {
  if (s != nullptr) s->magic = 0;
}

int ekf_set_cov(ekf_state *s, const double P[144]) {
  try {
    NoMallocScope guard;
    if (!live(s) || P == nullptr) return EKF_EINVAL;
    if (!finn(P, 144)) return EKF_ENONFINITE;
    const Eigen::Map<const RMat12> M(P);
    const double mx = M.cwiseAbs().maxCoeff();
    if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * mx) return EKF_ECOV;
    const Mat12 Ps = 0.5 * (M + M.transpose());
    Eigen::LLT<Mat12> llt(Ps);
    if (llt.info() != Eigen::Success) return EKF_ECOV;
    Eigen::Map<RMat12>(s->P) = Ps;
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_add_att_noise(ekf_state *s, double var_rad2) {
  try {
    NoMallocScope guard;
    if (!live(s) || !fin(var_rad2) || var_rad2 < 0.0) return EKF_EINVAL;
    Eigen::Map<RMat12> P(s->P);
    for (int i = 6; i < 9; i++) P(i, i) += var_rad2;
    if (!P.allFinite()) return EKF_ENUMERIC;
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

namespace {
// The states [i0, i0 + n) get the diagonal covariance var[], uncorrelated
// with the others (a principal block of a positive definite P stays so).
void reseed_block(ekf_state *s, int i0, int n, const double *var) {
  Eigen::Map<RMat12> P(s->P);
  for (int i = i0; i < i0 + n; i++) {
    P.row(i).setZero();
    P.col(i).setZero();
    P(i, i) = var[i - i0];
  }
}
}  // namespace

namespace {
// The checks of a measured attitude q_LB with its sigma (ekf_update_star,
// ekf_reseed_att): EKF_OK or the first error in the documented order.
int attitude_args(const ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad) {
  if (!live(s) || p == nullptr || q_LB == nullptr) return EKF_EINVAL;
  if (ekf_params_check(p) != 0) return EKF_EPARAMS;
  if (!finn(q_LB, 4) || std::isnan(sigma_rad)) return EKF_ENONFINITE;
  if (!sigma_ok(sigma_rad)) return EKF_ESIGMA;
  if (!quat_ok(q_LB)) return EKF_EQUAT;
  return EKF_OK;
}
}  // namespace

int ekf_reseed_att(ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad) {
  try {
    NoMallocScope guard;
    const int bad = attitude_args(s, p, q_LB, sigma_rad);
    if (bad != EKF_OK) return bad;
    double q[4] = {q_LB[0], q_LB[1], q_LB[2], q_LB[3]};
    att_quat_normalize(q);
    for (int i = 0; i < 4; i++) s->q_LB[i] = q[i];
    const double va = sigma_rad * sigma_rad, vb = p->sigma0_bias_radps * p->sigma0_bias_radps;
    const double var[6] = {va, va, va, vb, vb, vb};
    reseed_block(s, 6, 6, var);
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_reseed_pos(ekf_state *s, const ekf_params *p, const double r_L[3], const double v_L[3],
                   double sigma_r_m, double sigma_v_mps) {
  try {
    NoMallocScope guard;
    if (!live(s) || p == nullptr || r_L == nullptr || v_L == nullptr) return EKF_EINVAL;
    if (ekf_params_check(p) != 0) return EKF_EPARAMS;
    if (!fin3(r_L) || !fin3(v_L) || std::isnan(sigma_r_m) || std::isnan(sigma_v_mps)) return EKF_ENONFINITE;
    if (!sigma_ok(sigma_r_m) || !sigma_ok(sigma_v_mps)) return EKF_ESIGMA;
    for (int i = 0; i < 3; i++) {
      s->r_L[i] = r_L[i];
      s->v_L[i] = v_L[i];
    }
    const double vr = sigma_r_m * sigma_r_m, vv = sigma_v_mps * sigma_v_mps;
    const double var[6] = {vr, vr, vr, vv, vv, vv};
    reseed_block(s, 0, 6, var);
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_propagate(ekf_state *s, const ekf_params *p, const double w_meas_B[3],
                  const double a_cmd_B[3], int64_t t_ns) {
  try {
    NoMallocScope guard;
    if (!live(s) || p == nullptr || w_meas_B == nullptr || a_cmd_B == nullptr) return EKF_EINVAL;
    if (ekf_params_check(p) != 0) return EKF_EPARAMS;
    if (!fin3(w_meas_B) || !fin3(a_cmd_B)) return EKF_ENONFINITE;
    if (t_ns <= s->t_ns) return EKF_ETIME;
    const double dt = static_cast<double>(t_ns - s->t_ns) * 1e-9;
    if (!(dt <= p->max_dt_s)) return EKF_ETIME;
    const double n = p->n_radps;

    // The translational discretization, cached (committed with the rest).
    const bool refill = !s->cache_valid || s->cache_n != n || s->cache_dt != dt ||
                        s->cache_qa != p->accel_noise;
    Mat6 Phi_tt, Q_tt;
    Eigen::Matrix<double, 6, 3> Gam;
    if (refill) {
      trans_disc(n, dt, p->accel_noise, Phi_tt, Gam, Q_tt);
    } else {
      Phi_tt = Eigen::Map<const RMat6>(s->Phi_tt);
      Gam = Eigen::Map<const RMat6x3>(s->Gam_t);
      Q_tt = Eigen::Map<const RMat6>(s->Q_tt);
    }

    // Nominal.  Rate w.r.t. inertial, body axes (held over dt).
    const Vec3 w(w_meas_B[0] - s->b_B[0], w_meas_B[1] - s->b_B[1], w_meas_B[2] - s->b_B[2]);
    const Vec3 aB(a_cmd_B[0], a_cmd_B[1], a_cmd_B[2]);
    double q_mid[4], q_new[4];
    att_step(s->q_LB, w, n, 0.5 * dt, q_mid);
    att_step(s->q_LB, w, n, dt, q_new);
    const Mat3 R_mid = dcm(q_mid);
    const Vec3 aL = R_mid * aB;
    Eigen::Matrix<double, 6, 1> x;
    x << s->r_L[0], s->r_L[1], s->r_L[2], s->v_L[0], s->v_L[1], s->v_L[2];
    const Eigen::Matrix<double, 6, 1> xn = Phi_tt * x + Gam * aL;

    // Phi: the exact Jacobian of that discrete map (ekf.h).  The attitude
    // error at mid-interval is Th_h dth - Ps_h db, and a_L's error
    // -R_mid [a_B x] dth_mid enters through Gam.
    double eb[4], ebh[4];
    quat_exp(w * dt, eb);
    quat_exp(w * (0.5 * dt), ebh);
    const Mat3 Th_f = dcm(eb).transpose();   // exp(-[w x] dt)
    const Mat3 Th_h = dcm(ebh).transpose();  // exp(-[w x] dt/2)
    const Mat3 Ps_f = jr_dt(w, dt);
    const Mat3 Ps_h = jr_dt(w, 0.5 * dt);
    const Mat3 C = -R_mid * skew(aB);
    Mat12 Phi = Mat12::Zero();
    Phi.block<6, 6>(0, 0) = Phi_tt;
    Phi.block<6, 3>(0, 6) = Gam * C * Th_h;
    Phi.block<6, 3>(0, 9) = -(Gam * C * Ps_h);
    Phi.block<3, 3>(6, 6) = Th_f;
    Phi.block<3, 3>(6, 9) = -Ps_f;
    Phi.block<3, 3>(9, 9) = Mat3::Identity();

    // Q_d (ekf.h): translation exact; attitude gyro noise exact; the bias
    // random walk to leading order in |w| dt.
    const double g2 = p->gyro_noise * p->gyro_noise;
    const double b2 = p->gyro_bias_rw * p->gyro_bias_rw;
    Mat12 Qd = Mat12::Zero();
    Qd.block<6, 6>(0, 0) = Q_tt;
    Qd.block<3, 3>(6, 6) = (g2 * dt + b2 * dt * dt * dt / 3.0) * Mat3::Identity();
    Qd.block<3, 3>(6, 9) = (-b2 * dt * dt / 2.0) * Mat3::Identity();
    Qd.block<3, 3>(9, 6) = (-b2 * dt * dt / 2.0) * Mat3::Identity();
    Qd.block<3, 3>(9, 9) = (b2 * dt) * Mat3::Identity();

    const Mat12 P = Eigen::Map<const RMat12>(s->P);
    Mat12 Pn = Phi * P * Phi.transpose() + Qd;
    Pn = (0.5 * (Pn + Pn.transpose())).eval();
    if (!Pn.allFinite() || !xn.allFinite() || !finn(q_new, 4)) return EKF_ENUMERIC;

    for (int i = 0; i < 3; i++) {
      s->r_L[i] = xn(i);
      s->v_L[i] = xn(3 + i);
      s->w_B[i] = w(i);
    }
    for (int i = 0; i < 4; i++) s->q_LB[i] = q_new[i];
    Eigen::Map<RMat12>(s->P) = Pn;
    s->t_ns = t_ns;
    if (refill) {
      Eigen::Map<RMat6>(s->Phi_tt) = Phi_tt;
      Eigen::Map<RMat6x3>(s->Gam_t) = Gam;
      Eigen::Map<RMat6>(s->Q_tt) = Q_tt;
      s->cache_n = n;
      s->cache_dt = dt;
      s->cache_qa = p->accel_noise;
      s->cache_valid = 1;
    }
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

}  // extern "C"
namespace {
// The measurement models, one place for the filter's update and the fault
// test's innovation: checks the arguments, builds y = z - h(x), H and R,
// and hands them to f(y, H, R).
template <class F>
int gnss_model(const ekf_state *s, const ekf_params *p, const double r_L[3], double sigma_r_m, const double *v_L,
               double sigma_v_mps, F &&f) {
  if (!live(s) || p == nullptr || r_L == nullptr) return EKF_EINVAL;
  if (ekf_params_check(p) != 0) return EKF_EPARAMS;
  if (!fin3(r_L) || std::isnan(sigma_r_m) || (v_L != nullptr && (!fin3(v_L) || std::isnan(sigma_v_mps))))
    return EKF_ENONFINITE;
  if (!sigma_ok(sigma_r_m) || (v_L != nullptr && !sigma_ok(sigma_v_mps))) return EKF_ESIGMA;
  if (v_L == nullptr) {
    const Vec3 y(r_L[0] - s->r_L[0], r_L[1] - s->r_L[1], r_L[2] - s->r_L[2]);
    Mat3x12 H = Mat3x12::Zero();
    H.block<3, 3>(0, 0) = Mat3::Identity();
    const Mat3 R = sigma_r_m * sigma_r_m * Mat3::Identity();
    return f(y, H, R);
  }
  Eigen::Matrix<double, 6, 1> y;
  y << r_L[0] - s->r_L[0], r_L[1] - s->r_L[1], r_L[2] - s->r_L[2], v_L[0] - s->v_L[0], v_L[1] - s->v_L[1],
      v_L[2] - s->v_L[2];
  Eigen::Matrix<double, 6, 12> H = Eigen::Matrix<double, 6, 12>::Zero();
  H.block<6, 6>(0, 0) = Mat6::Identity();
  Mat6 R = Mat6::Zero();
  R.block<3, 3>(0, 0) = sigma_r_m * sigma_r_m * Mat3::Identity();
  R.block<3, 3>(3, 3) = sigma_v_mps * sigma_v_mps * Mat3::Identity();
  return f(y, H, R);
}

// y = Log(q_hat^-1 (x) q_meas) = dtheta + nu (shortest arc).
template <class F>
int star_model(const ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad, F &&f) {
  const int bad = attitude_args(s, p, q_LB, sigma_rad);
  if (bad != EKF_OK) return bad;
  double qm[4] = {q_LB[0], q_LB[1], q_LB[2], q_LB[3]};
  att_quat_normalize(qm);
  double qc[4], dq[4], rv[3];
  att_quat_conj(s->q_LB, qc);
  att_quat_mul(qc, qm, dq);
  att_rotvec_from_quat(dq, rv);
  const Vec3 y(rv[0], rv[1], rv[2]);
  Mat3x12 H = Mat3x12::Zero();
  H.block<3, 3>(0, 6) = Mat3::Identity();
  const Mat3 R = sigma_rad * sigma_rad * Mat3::Identity();
  return f(y, H, R);
}

// The innovation y and its covariance S = H P H' + R of a measurement,
// the state untouched (ekf_innov_gnss, ekf_innov_star).
template <int M>
int innov_impl(const ekf_state *s, const Eigen::Matrix<double, M, 1> &y, const Eigen::Matrix<double, M, 12> &H,
               const Eigen::Matrix<double, M, M> &R, double *y_out, double *S_out) {
  const Mat12 P = Eigen::Map<const RMat12>(s->P);
  Eigen::Matrix<double, M, M> S = H * P * H.transpose() + R;
  S = (0.5 * (S + S.transpose())).eval();
  for (int i = 0; i < M; i++) {
    y_out[i] = y(i);
    for (int j = 0; j < M; j++) S_out[i * M + j] = S(i, j);
  }
  return EKF_OK;
}
}  // namespace
extern "C" {

int ekf_update_gnss(ekf_state *s, const ekf_params *p, const double r_L[3], double sigma_r_m,
                    const double *v_L, double sigma_v_mps) {
  try {
    NoMallocScope guard;
    return gnss_model(s, p, r_L, sigma_r_m, v_L, sigma_v_mps, [&](const auto &y, const auto &H, const auto &R) {
      return update_impl(s, p, EKF_MEAS_GNSS, y, H, R);
    });
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_innov_gnss(const ekf_state *s, const ekf_params *p, const double r_L[3], double sigma_r_m,
                   const double *v_L, double sigma_v_mps, double *y, double *S) {
  try {
    NoMallocScope guard;
    if (y == nullptr || S == nullptr) return EKF_EINVAL;
    return gnss_model(s, p, r_L, sigma_r_m, v_L, sigma_v_mps,
                      [&](const auto &yy, const auto &H, const auto &R) { return innov_impl(s, yy, H, R, y, S); });
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_innov_star(const ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad, double y[3],
                   double S[9]) {
  try {
    NoMallocScope guard;
    if (y == nullptr || S == nullptr) return EKF_EINVAL;
    return star_model(s, p, q_LB, sigma_rad,
                      [&](const auto &yy, const auto &H, const auto &R) { return innov_impl(s, yy, H, R, y, S); });
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_update_star(ekf_state *s, const ekf_params *p, const double q_LB[4], double sigma_rad) {
  try {
    NoMallocScope guard;
    return star_model(s, p, q_LB, sigma_rad, [&](const auto &y, const auto &H, const auto &R) {
      return update_impl(s, p, EKF_MEAS_STAR, y, H, R);
    });
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_update_vision(ekf_state *s, const ekf_params *p, const double z_B[3],
                      const double p_target_L[3], const double P_target_L[9], const double cam_B[3],
                      double sigma_m) {
  try {
    NoMallocScope guard;
    return vision_impl(s, p, EKF_MEAS_VISION, z_B, p_target_L, P_target_L, cam_B, sigma_m);
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_update_capture(ekf_state *s, const ekf_params *p, const double p_tip_L[3],
                       const double P_tip_L[9], const double tip_B[3], double sigma_m) {
  try {
    NoMallocScope guard;
    static const double zero[3] = {0.0, 0.0, 0.0};
    return vision_impl(s, p, EKF_MEAS_CAPTURE, zero, p_tip_L, P_tip_L, tip_B, sigma_m);
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_vision_predict(const ekf_state *s, const double p_target_L[3], const double cam_B[3],
                       double h_B[3], double *H) {
  try {
    NoMallocScope guard;
    if (!live(s) || p_target_L == nullptr || cam_B == nullptr || h_B == nullptr)
      return EKF_EINVAL;
    if (!fin3(p_target_L) || !fin3(cam_B)) return EKF_ENONFINITE;
    Vec3 h;
    Mat3x12 Hm;
    Mat3 R_LB;
    vision_model(s, p_target_L, cam_B, h, Hm, R_LB);
    for (int i = 0; i < 3; i++) h_B[i] = h(i);
    if (H != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 12, Eigen::RowMajor>> Hout(H);
      Hout = Hm;
    }
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_point_L(const ekf_state *s, const double c_B[3], double p_L[3], double *P_L) {
  try {
    NoMallocScope guard;
    if (!live(s) || c_B == nullptr || p_L == nullptr) return EKF_EINVAL;
    if (!fin3(c_B)) return EKF_ENONFINITE;
    const Mat3 R = dcm(s->q_LB);
    const Vec3 c(c_B[0], c_B[1], c_B[2]);
    const Vec3 pt = Vec3(s->r_L[0], s->r_L[1], s->r_L[2]) + R * c;
    if (P_L != nullptr) {
      Mat3x12 J = Mat3x12::Zero();
      J.block<3, 3>(0, 0) = Mat3::Identity();
      J.block<3, 3>(0, 6) = -R * skew(c);
      const Mat12 P = Eigen::Map<const RMat12>(s->P);
      Mat3 Pp = J * P * J.transpose();
      Pp = (0.5 * (Pp + Pp.transpose())).eval();
      Eigen::Map<RMat3> Pout(P_L);
      Pout = Pp;
    }
    for (int i = 0; i < 3; i++) p_L[i] = pt(i);
    return EKF_OK;
  } catch (...) {
    return EKF_EINTERNAL;
  }
}

int ekf_get_estimate(const ekf_state *s, ekf_estimate *out) {
  if (!live(s) || out == nullptr) return EKF_EINVAL;
  for (int i = 0; i < 3; i++) {
    out->r_L[i] = s->r_L[i];
    out->v_L[i] = s->v_L[i];
    out->b_B[i] = s->b_B[i];
    out->w_B[i] = s->w_B[i];
  }
  for (int i = 0; i < 4; i++) out->q_LB[i] = s->q_LB[i];
  for (int i = 0; i < 12; i++) out->sigma[i] = std::sqrt(s->P[i * 12 + i]);
  out->t_ns = s->t_ns;
  return EKF_OK;
}

int ekf_get_cov(const ekf_state *s, double P[144]) {
  if (!live(s) || P == nullptr) return EKF_EINVAL;
  std::memcpy(P, s->P, sizeof s->P);
  return EKF_OK;
}

}  // extern "C"
