/* test_magnet.c — the magnetic end effectors (model/magnet/magnet.h) against closed
 * forms, conservation laws, finite differences of the interaction energy,
 * the analytic R-L response, and brute force.  One ctest per case. */
#include "magnet.h"

#include <stdint.h>
#include <stdlib.h>

#include "sd_test.h"

#define PI 3.14159265358979323846

/* ------------------------------------------------------------ helpers */

static uint64_t rng_s;
static void rng_seed(uint64_t s) { rng_s = s ? s : 0x9E3779B97F4A7C15ull; }
static double urand(void) { /* [0, 1) xorshift64* */
  rng_s ^= rng_s >> 12;
  rng_s ^= rng_s << 25;
  rng_s ^= rng_s >> 27;
  return (double)((rng_s * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}
static double srand1(void) { return 2.0 * urand() - 1.0; }
static void runit(double u[3]) {
  double n2;
  do {
    u[0] = srand1();
    u[1] = srand1();
    u[2] = srand1();
    n2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  } while (n2 < 0.01 || n2 > 1.0);
  const double n = sqrt(n2);
  for (int c = 0; c < 3; c++) u[c] /= n;
}
static double dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double norm(const double a[3]) { return sqrt(dot(a, a)); }
static void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
static mag_tip tip(int32_t owner, double x, double y, double z, double ux, double uy, double uz,
                   double m) {
  mag_tip t = {owner, {x, y, z}, {ux, uy, uz}, m};
  return t;
}
static mag_tip rtip(int32_t owner, double box, double mmax) {
  mag_tip t;
  t.owner = owner;
  for (int c = 0; c < 3; c++) t.p_W[c] = box * srand1();
  runit(t.u_W);
  t.m_Am2 = mmax * srand1();
  return t;
}

/* A grid on static memory. */
static unsigned char grid_mem[2][1 << 22] __attribute__((aligned(8)));
static void grid_make(mag_grid *g, int which, int max_tips, int max_pairs, const mag_params *p) {
  const size_t need = mag_grid_bytes(max_tips, max_pairs);
  SD_CHECK(need > 0 && need <= sizeof grid_mem[0]);
  SD_CHECK(mag_grid_init(g, grid_mem[which], sizeof grid_mem[which], max_tips, max_pairs, p) == 0);
}

/* ------------------------------------------------------------ closed forms */

/* Coaxial, same sense: F = 3 mu0 m1 m2 / (2 pi r^4), attracting; 6 mN for
 * 1 A m^2 each at 10 cm; no torque.  On-axis field 2 k m. */
static void closed_form_coaxial(void) {
  const double m1[3] = {1, 0, 0}, m2[3] = {1, 0, 0}, r[3] = {0.1, 0, 0};
  double F[3], t1[3], t2[3], B[3];
  SD_CHECK(mag_dipole_pair(m1, m2, r, F, t1, t2) == 0);
  const double F0 = 3.0 * MAG_MU0 / (2.0 * PI * 1e-4);
  printf("coaxial 1 A m^2 at 10 cm: F2 = %.9g N (closed form %.9g)\n", F[0], -F0);
  SD_CHECK_NEAR(F[0], -F0, 1e-15);
  SD_CHECK_NEAR(F[0], -6e-3, 1e-11); /* mu0 = 4 pi 1e-7 (1 + 5.5e-10) */
  SD_CHECK_NEAR(F[1], 0.0, 1e-18);
  SD_CHECK_NEAR(F[2], 0.0, 1e-18);
  for (int c = 0; c < 3; c++) {
    SD_CHECK_NEAR(t1[c], 0.0, 1e-18);
    SD_CHECK_NEAR(t2[c], 0.0, 1e-18);
  }
  SD_CHECK(mag_dipole_field(m1, r, B) == 0);
  SD_CHECK_NEAR(B[0], 2.0 * MAG_MU0 / (4.0 * PI * 1e-3), 1e-18);
  /* any direction: rotate the whole configuration */
  double u[3];
  rng_seed(11);
  runit(u);
  const double d = 0.37, mm1 = 0.8, mm2 = 1.3;
  const double a1[3] = {mm1 * u[0], mm1 * u[1], mm1 * u[2]},
               a2[3] = {mm2 * u[0], mm2 * u[1], mm2 * u[2]}, rr[3] = {d * u[0], d * u[1], d * u[2]};
  SD_CHECK(mag_dipole_pair(a1, a2, rr, F, t1, t2) == 0);
  const double Fd = 3.0 * MAG_MU0 * mm1 * mm2 / (2.0 * PI * d * d * d * d);
  for (int c = 0; c < 3; c++) SD_CHECK_NEAR(F[c], -Fd * u[c], 1e-14 * Fd);
  /* the capped model is the dipole beyond r_cap */
  mag_params p;
  mag_default_params(&p);
  mag_tip ta = tip(1, 0, 0, 0, u[0], u[1], u[2], mm1), tb = tip(2, rr[0], rr[1], rr[2], u[0], u[1], u[2], mm2);
  double Fw[3], ta_[3], tb_[3];
  SD_CHECK(mag_pair_wrench(&p, &ta, &tb, Fw, ta_, tb_) == 0);
  for (int c = 0; c < 3; c++) SD_CHECK_NEAR(Fw[c], F[c], 1e-15 * Fd);
}

/* Side by side (both along z, r along x): F = 3 mu0 m^2/(4 pi r^4), repelling;
 * perpendicular (m1 along r, m2 across): F2 = 3 mu0 m^2/(4 pi r^4) y,
 * tau2 = -2 k m^2 z, tau1 = -k m^2 z with k = mu0/(4 pi r^3). */
static void closed_form_side_by_side(void) {
  const double m = 0.8, d = 0.12;
  const double mz[3] = {0, 0, m}, r[3] = {d, 0, 0};
  double F[3], t1[3], t2[3], B[3];
  SD_CHECK(mag_dipole_pair(mz, mz, r, F, t1, t2) == 0);
  const double Fs = 3.0 * MAG_MU0 * m * m / (4.0 * PI * pow(d, 4));
  printf("side by side 0.8 A m^2 at 12 cm: F2 = %.9g N (closed form %.9g, repelling)\n", F[0], Fs);
  SD_CHECK_NEAR(F[0], Fs, 1e-15 * Fs);
  SD_CHECK_NEAR(F[1], 0.0, 1e-18);
  SD_CHECK_NEAR(F[2], 0.0, 1e-18);
  for (int c = 0; c < 3; c++) SD_CHECK_NEAR(t2[c], 0.0, 1e-18);
  SD_CHECK(mag_dipole_field(mz, r, B) == 0); /* equatorial field -k m */
  const double k = MAG_MU0 / (4.0 * PI * d * d * d);
  SD_CHECK_NEAR(B[2], -k * m, 1e-18);
  /* anti-parallel side by side attracts with the same magnitude */
  const double mmz[3] = {0, 0, -m};
  SD_CHECK(mag_dipole_pair(mz, mmz, r, F, t1, t2) == 0);
  SD_CHECK_NEAR(F[0], -Fs, 1e-15 * Fs);

  const double mx[3] = {m, 0, 0}, my[3] = {0, m, 0};
  SD_CHECK(mag_dipole_pair(mx, my, r, F, t1, t2) == 0);
  printf("perpendicular: F2 = (%.6g, %.6g, %.6g) N, tau1_z = %.6g, tau2_z = %.6g N m\n", F[0],
         F[1], F[2], t1[2], t2[2]);
  SD_CHECK_NEAR(F[0], 0.0, 1e-18);
  SD_CHECK_NEAR(F[1], Fs, 1e-15 * Fs);
  SD_CHECK_NEAR(F[2], 0.0, 1e-18);
  SD_CHECK_NEAR(t2[2], -2.0 * k * m * m, 1e-15 * k * m * m);
  SD_CHECK_NEAR(t1[2], -k * m * m, 1e-15 * k * m * m);
  SD_CHECK_NEAR(t1[2] + t2[2] + d * F[1], 0.0, 1e-15 * k * m * m);
}

/* Newton's third law and angular momentum balance for random pairs, inside
 * and outside the cap and with the contact cap binding, and for a random
 * cloud through mag_step (sum of forces 0, sum of p x f + tau 0). */
static void newton_angular_momentum(void) {
  mag_params p;
  mag_default_params(&p);
  p.r_cap_m = 0.02;
  p.f_contact_N = 2.0; /* binds below ~3 cm for 1.8 A m^2 */
  rng_seed(2);
  double worst_f = 0, worst_l = 0;
  int capped = 0, contact = 0;
  for (int k = 0; k < 20000; k++) {
    mag_tip a = rtip(1, 0.5, 1.8), b;
    double u[3];
    runit(u);
    const double d = k % 3 == 0 ? 0.03 * urand() : 0.5 * urand();
    b = a;
    b.owner = 2;
    runit(b.u_W);
    b.m_Am2 = 1.8 * srand1();
    for (int c = 0; c < 3; c++) b.p_W[c] = a.p_W[c] + d * u[c];
    double Fb[3], ta[3], tb[3], Fa[3], tb2[3], ta2[3];
    SD_CHECK(mag_pair_wrench(&p, &a, &b, Fb, ta, tb) == 0);
    SD_CHECK(mag_pair_wrench(&p, &b, &a, Fa, tb2, ta2) == 0);
    const double r[3] = {b.p_W[0] - a.p_W[0], b.p_W[1] - a.p_W[1], b.p_W[2] - a.p_W[2]};
    const double rn = norm(r);
    double rxF[3];
    cross(r, Fb, rxF);
    const double fs = norm(Fb), ts = norm(ta) + norm(tb) + rn * fs + 1e-300;
    if (rn < p.r_cap_m) capped++;
    if (fabs(fs - p.f_contact_N) < 1e-12) contact++;
    SD_CHECK(fs <= p.f_contact_N * (1.0 + 1e-15));
    for (int c = 0; c < 3; c++) {
      const double ef = fabs(Fa[c] + Fb[c]) / (fs + 1e-300), el = fabs(ta[c] + tb[c] + rxF[c]) / ts;
      if (ef > worst_f) worst_f = ef;
      if (el > worst_l) worst_l = el;
    }
  }
  printf("20000 random pairs (%d inside r_cap, %d at the contact cap): max |F1 + F2|/|F| = %.3g, "
         "max |tau1 + tau2 + r x F2| / scale = %.3g\n",
         capped, contact, worst_f, worst_l);
  SD_CHECK(capped > 1000 && contact > 100);
  SD_CHECK(worst_f < 1e-12);
  SD_CHECK(worst_l < 1e-12);

  /* a cloud: total force and total torque about the origin vanish */
  enum { N = 300 };
  static mag_tip t[N];
  static mag_wrench w[N];
  mag_grid g;
  grid_make(&g, 0, N, 20 * N, &p);
  for (int k = 0; k < N; k++) {
    t[k] = rtip(k % 37, 5.0, 1.8);
    if (k % 2) /* every other tip within 4 cm of the previous one */
      for (int c = 0; c < 3; c++) t[k].p_W[c] = t[k - 1].p_W[c] + 0.023 * srand1();
  }
  SD_CHECK(mag_step(&g, &p, t, N, w) == 0);
  double sf[3] = {0, 0, 0}, sl[3] = {0, 0, 0}, scale_f = 0, scale_l = 0;
  for (int k = 0; k < N; k++) {
    double pxf[3];
    cross(t[k].p_W, w[k].f_W, pxf);
    for (int c = 0; c < 3; c++) {
      sf[c] += w[k].f_W[c];
      sl[c] += pxf[c] + w[k].tau_W[c];
    }
    scale_f += norm(w[k].f_W);
    scale_l += norm(pxf) + norm(w[k].tau_W);
  }
  printf("cloud of %d tips, %d pairs: |sum F| = %.3g N of %.3g, |sum p x F + tau| = %.3g N m of %.3g\n",
         N, g.n_pairs, norm(sf), scale_f, norm(sl), scale_l);
  SD_CHECK(g.n_pairs > 100);
  SD_CHECK(norm(sf) <= 1e-13 * scale_f);
  SD_CHECK(norm(sl) <= 1e-13 * scale_l);
}

/* U = -m2 . B1(p2 - p1): F2 = -grad_p2 U and tau2 . w = -dU/dtheta for m2
 * rotated about w, by central differences. */
static double energy(const double m1[3], const double m2[3], const double r[3]) {
  double B[3];
  SD_CHECK(mag_dipole_field(m1, r, B) == 0);
  return -dot(m2, B);
}
static void rotate(const double v[3], const double w[3], double th, double out[3]) {
  double wxv[3];
  cross(w, v, wxv);
  const double wd = dot(w, v), c = cos(th), s = sin(th);
  for (int k = 0; k < 3; k++) out[k] = v[k] * c + wxv[k] * s + w[k] * wd * (1 - c);
}
static void energy_gradient(void) {
  rng_seed(3);
  double worst_f = 0, worst_t = 0;
  for (int k = 0; k < 200; k++) {
    double m1[3], m2[3], u[3], r[3], w[3];
    runit(m1);
    runit(m2);
    runit(u);
    runit(w);
    const double d = 0.03 + 0.5 * urand();
    for (int c = 0; c < 3; c++) {
      m1[c] *= 0.8;
      m2[c] *= 1.5;
      r[c] = d * u[c];
    }
    double F[3], t1[3], t2[3];
    SD_CHECK(mag_dipole_pair(m1, m2, r, F, t1, t2) == 0);
    const double h = 1e-5 * d;
    for (int c = 0; c < 3; c++) {
      double rp[3] = {r[0], r[1], r[2]}, rm[3] = {r[0], r[1], r[2]};
      rp[c] += h;
      rm[c] -= h;
      const double g = -(energy(m1, m2, rp) - energy(m1, m2, rm)) / (2 * h);
      const double e = fabs(g - F[c]) / norm(F);
      if (e > worst_f) worst_f = e;
    }
    const double th = 1e-5;
    double m2p[3], m2m[3];
    rotate(m2, w, th, m2p);
    rotate(m2, w, -th, m2m);
    const double dUdth = (energy(m1, m2p, r) - energy(m1, m2m, r)) / (2 * th);
    const double et = fabs(-dUdth - dot(t2, w)) / (norm(t2) + 1e-300);
    if (et > worst_t) worst_t = et;
  }
  printf("200 random configurations: max |F + grad U| / |F| = %.3g, max |tau.w + dU/dth| / |tau| = %.3g\n",
         worst_f, worst_t);
  SD_CHECK(worst_f < 1e-7);
  SD_CHECK(worst_t < 1e-7);
}

/* The documented numbers: contact pull, cutoff, capped pull, field at the
 * cutoff — recomputed here from the closed forms and a Biot-Savart
 * integration of the magnetisation current. */
static void coaxial_pull_known(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  mag_params p;
  mag_default_params(&p);
  const double m = cp.m_perm_Am2, a = 0.5 * cp.magnet_d_m, l = cp.magnet_l_m;
  const double M = m / (PI * a * a * l); /* [A/m] magnetisation = surface current */
  /* B at the middle of the 2l-long solenoid the two magnets make in contact:
   * int mu0 M a^2 / (2 (a^2 + z^2)^1.5) dz over [-l, l], Simpson */
  const int S = 2000;
  double s = 0;
  for (int k = 0; k <= S; k++) {
    const double z = -l + 2 * l * k / S;
    const double f = MAG_MU0 * M * a * a / (2 * pow(a * a + z * z, 1.5));
    s += f * (k == 0 || k == S ? 1 : (k % 2 ? 4 : 2));
  }
  const double B = s * (2 * l / S) / 3;
  const double Fc = B * B * PI * a * a / (2 * MAG_MU0);
  const double Fc_mod = mag_contact_pull_N(m, cp.magnet_d_m, l);
  printf("contact: Br = %.4g T, B_interface = %.4g T, pull = %.4g N (module %.4g, default cap %.4g)\n",
         MAG_MU0 * M, B, Fc, Fc_mod, p.f_contact_N);
  SD_CHECK_NEAR(Fc_mod, Fc, 1e-9 * Fc);
  SD_CHECK_NEAR(p.f_contact_N, Fc, 0.5); /* the header's rounded 41 N */

  /* coaxial pull of two default tips facing (gendered) at 5 cm */
  int pa, pb;
  SD_CHECK(mag_port_polarity(0, &pa) == 0 && mag_port_polarity(2, &pb) == 0);
  const double d = 0.05;
  mag_tip ta = tip(1, 0, 0, 0, 1, 0, 0, mag_coil_moment(&cp, pa, 0.0));
  mag_tip tb = tip(2, d, 0, 0, -1, 0, 0, mag_coil_moment(&cp, pb, 0.0));
  double F[3], t1[3], t2[3];
  SD_CHECK(mag_pair_wrench(&p, &ta, &tb, F, t1, t2) == 0);
  const double F5 = 3 * MAG_MU0 * m * m / (2 * PI * pow(d, 4));
  printf("two default tips at 5 cm: pull %.6g N (3 mu0 m^2 / (2 pi r^4) = %.6g N)\n", -F[0], F5);
  SD_CHECK_NEAR(F[0], -F5, 1e-14 * F5);
  /* at r_cap and below: the r_cap value */
  tb.p_W[0] = p.r_cap_m;
  SD_CHECK(mag_pair_wrench(&p, &ta, &tb, F, t1, t2) == 0);
  const double Fcap = 3 * MAG_MU0 * m * m / (2 * PI * pow(p.r_cap_m, 4));
  printf("capped pull at r_cap = %.3g m: %.4g N\n", p.r_cap_m, -F[0]);
  SD_CHECK_NEAR(F[0], -Fcap, 1e-14 * Fcap);
  tb.p_W[0] = 0.011;
  SD_CHECK(mag_pair_wrench(&p, &ta, &tb, F, t1, t2) == 0);
  SD_CHECK_NEAR(F[0], -Fcap, 1e-14 * Fcap);
  /* cutoff: full boost pull below 1 uN at r_cut, above it at 1.15 m */
  const double mb = mag_coil_moment(&cp, 1, cp.i_max_A);
  const double f_cut = 3 * MAG_MU0 * mb * mb / (2 * PI * pow(p.r_cut_m, 4));
  const double r1uN = pow(3 * MAG_MU0 * mb * mb / (2 * PI * 1e-6), 0.25);
  printf("full boost %.4g A m^2: pull at r_cut %.3g m = %.3g uN; 1 uN at %.4g m\n", mb, p.r_cut_m,
         f_cut * 1e6, r1uN);
  SD_CHECK(f_cut < 1e-6 && f_cut > 0.5e-6);
  SD_CHECK(r1uN < p.r_cut_m && r1uN > 1.1);
  ta.m_Am2 = mb;
  tb.m_Am2 = -mb;
  tb.p_W[0] = p.r_cut_m * (1 - 1e-9);
  SD_CHECK(mag_pair_wrench(&p, &ta, &tb, F, t1, t2) == 0);
  SD_CHECK_NEAR(-F[0], f_cut, 1e-6 * f_cut);
}

/* The cap: continuous at r_cap, bounded below it, finite at 0; the contact
 * cap binds exactly when the dipole force exceeds it. */
static void cap_continuous_bounded(void) {
  mag_params p;
  mag_default_params(&p);
  rng_seed(5);
  for (int trial = 0; trial < 50; trial++) {
    mag_tip a = rtip(1, 0.2, 1.8), b = rtip(2, 0.2, 1.8);
    double u[3];
    runit(u);
    double Fi[3], Fo[3], tai[3], tao[3], tbi[3], tbo[3];
    const double rc = p.r_cap_m, eps = 1e-9 * rc;
    for (int c = 0; c < 3; c++) b.p_W[c] = a.p_W[c] + (rc - eps) * u[c];
    SD_CHECK(mag_pair_wrench(&p, &a, &b, Fi, tai, tbi) == 0);
    for (int c = 0; c < 3; c++) b.p_W[c] = a.p_W[c] + (rc + eps) * u[c];
    SD_CHECK(mag_pair_wrench(&p, &a, &b, Fo, tao, tbo) == 0);
    const double sF = norm(Fo) + 1e-30, sT = norm(tao) + norm(tbo) + 1e-30;
    for (int c = 0; c < 3; c++) {
      SD_CHECK(fabs(Fi[c] - Fo[c]) <= 1e-7 * sF);
      SD_CHECK(fabs(tai[c] - tao[c]) <= 1e-7 * sT);
      SD_CHECK(fabs(tbi[c] - tbo[c]) <= 1e-7 * sT);
    }
    /* below r_cap: the force is the r_cap value (same direction) */
    const double fcap = norm(Fo);
    for (int k = 0; k <= 100; k++) {
      const double d = rc * k / 100.0;
      double F[3], ta[3], tb[3];
      for (int c = 0; c < 3; c++) b.p_W[c] = a.p_W[c] + d * u[c];
      SD_CHECK(mag_pair_wrench(&p, &a, &b, F, ta, tb) == 0);
      SD_CHECK(isfinite(norm(F)) && isfinite(norm(ta)) && isfinite(norm(tb)));
      if (k > 0) SD_CHECK_NEAR(norm(F), fcap, 1e-6 * fcap + 1e-300);
      SD_CHECK(norm(F) <= p.f_contact_N);
    }
  }
  /* small r_cap, boosted coaxial pair: the dipole pull at 5 mm is
   * 3 mu0 1.8^2 / (2 pi 0.005^4) ~ 3100 N, capped to f_contact exactly */
  p.r_cap_m = 0.005;
  mag_tip a = tip(1, 0, 0, 0, 1, 0, 0, 1.8), b = tip(2, 0.003, 0, 0, -1, 0, 0, -1.8);
  double F[3], ta[3], tb[3];
  SD_CHECK(mag_pair_wrench(&p, &a, &b, F, ta, tb) == 0);
  printf("boosted pair at 3 mm with r_cap 5 mm: |F| = %.6g N (f_contact %.6g N)\n", norm(F),
         p.f_contact_N);
  SD_CHECK_NEAR(F[0], -p.f_contact_N, 1e-12);
  /* coincident magnets: direction = a's axis, finite */
  b.p_W[0] = 0.0;
  SD_CHECK(mag_pair_wrench(&p, &a, &b, F, ta, tb) == 0);
  SD_CHECK_NEAR(F[0], -p.f_contact_N, 1e-12);
}

/* Facing tips of opposite gender attract; same gender repel; cancelling one
 * permanent magnet with its coil releases (residual = the coil's error). */
static void facing_tips_attract(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  mag_params p;
  mag_default_params(&p);
  int p0, p2, p1;
  SD_CHECK(mag_port_polarity(0, &p0) == 0 && mag_port_polarity(1, &p1) == 0 &&
           mag_port_polarity(2, &p2) == 0);
  SD_CHECK(p0 == 1 && p1 == 1 && p2 == -1);
  const double d = 0.06;
  /* sat 1's port 0 (+x face) tip points +x at sat 2's port 2 (-x face) tip */
  mag_tip t[2] = {tip(1, 0.5, 0, 0, 1, 0, 0, mag_coil_moment(&cp, p0, 0.0)),
                  tip(2, 0.5 + d, 0, 0, -1, 0, 0, mag_coil_moment(&cp, p2, 0.0))};
  mag_wrench w[2];
  mag_grid g;
  grid_make(&g, 0, 8, 8, &p);
  SD_CHECK(mag_step(&g, &p, t, 2, w) == 0);
  const double F0 = 3 * MAG_MU0 * cp.m_perm_Am2 * cp.m_perm_Am2 / (2 * PI * pow(d, 4));
  printf("facing +x/-x tips at %.0f mm: force on 2 = %.6g N (pull %.6g N)\n", d * 1e3, w[1].f_W[0],
         F0);
  SD_CHECK_NEAR(w[1].f_W[0], -F0, 1e-14 * F0); /* toward 1 */
  SD_CHECK_NEAR(w[0].f_W[0], F0, 1e-14 * F0);
  /* same gender (both +x-face tips): repel, same magnitude */
  mag_tip s[2] = {t[0], tip(2, 0.5 + d, 0, 0, -1, 0, 0, mag_coil_moment(&cp, p1, 0.0))};
  SD_CHECK(mag_step(&g, &p, s, 2, w) == 0);
  printf("facing +x/+x tips: force on 2 = %.6g N (repels)\n", w[1].f_W[0]);
  SD_CHECK_NEAR(w[1].f_W[0], F0, 1e-14 * F0);

  /* the exact cancel current: the force vanishes to rounding */
  const double ic = mag_coil_cancel_current_A(&cp);
  SD_CHECK(fabs(ic) <= cp.i_max_A);
  t[1].m_Am2 = mag_coil_moment(&cp, p2, ic);
  SD_CHECK(mag_step(&g, &p, t, 2, w) == 0);
  printf("cancel current %.4f A (i_max %.2f A): residual force %.3g N\n", ic, cp.i_max_A,
         w[1].f_W[0]);
  SD_CHECK(fabs(w[1].f_W[0]) < 1e-14 * F0);
  /* through the coil loop: after t the residual is the coil's error,
   * |F / F0| = |1 + k i(t) / m_perm| = exp(-t / tau_loop) */
  mag_coil_state cs;
  SD_CHECK(mag_coil_init(&cs, &cp, 0) == 0);
  mag_coil_cmd cmd = {1, ic};
  mag_coil_out o;
  const int64_t dt = 5000000; /* 200 Hz */
  for (int k = 1; k <= 40; k++) {
    SD_CHECK(mag_coil_step(&cs, &cp, &cmd, k * dt, &o) == 0);
    t[1].m_Am2 = mag_coil_moment(&cp, p2, o.i_A);
    SD_CHECK(mag_step(&g, &p, t, 2, w) == 0);
    const double ratio = -w[1].f_W[0] / F0, expect = exp(-k * 0.005 / cp.tau_loop_s);
    if (k % 10 == 0)
      printf("  t = %3d ms: i = %.6f A, force ratio %.6g (exp(-t/tau) %.6g), %.3g W\n", k * 5,
             o.i_A, ratio, expect, o.power_W);
    SD_CHECK_NEAR(ratio, expect, 1e-12);
  }
}

/* The coil against the analytic R-L response: loop exponential (exact at
 * any step size), voltage-limited charge V/R (1 - exp(-t R/L)), dead-beat,
 * unpowered decay, the current limit, and the energies. */
static double simpson_e_R(double R, double L, double i0, double v, double dt) {
  const int S = 2000;
  double s = 0;
  for (int k = 0; k <= S; k++) {
    const double t = dt * k / S, i = v / R + (i0 - v / R) * exp(-t * R / L);
    s += R * i * i * (k == 0 || k == S ? 1 : (k % 2 ? 4 : 2));
  }
  return s * (dt / S) / 3;
}
static void coil_step_response(void) {
  mag_coil_params cp;
  mag_coil_default(&cp);
  SD_CHECK(mag_coil_params_validate(&cp) == 0);
  printf("coil: k %.3g A m^2/A, R %.3g ohm, L %.3g mH (L/R %.3g ms), tau_loop %.3g ms, "
         "cancel %.4f A = %.3g W\n",
         cp.k_coil_Am2_per_A, cp.R_ohm, cp.L_H * 1e3, cp.L_H / cp.R_ohm * 1e3,
         cp.tau_loop_s * 1e3, mag_coil_cancel_current_A(&cp),
         cp.R_ohm * pow(mag_coil_cancel_current_A(&cp), 2));
  /* loop exponential at two step sizes */
  const int64_t dts[2] = {5000000, 1000000};
  const double ic = cp.i_max_A;
  for (int q = 0; q < 2; q++) {
    mag_coil_state s;
    mag_coil_out o;
    SD_CHECK(mag_coil_init(&s, &cp, 0) == 0);
    mag_coil_cmd cmd = {1, ic};
    double worst = 0, e_sum = 0;
    for (int64_t t = dts[q]; t <= 200000000; t += dts[q]) {
      const double i0 = s.i_A;
      SD_CHECK(mag_coil_step(&s, &cp, &cmd, t, &o) == 0);
      const double expect = ic * -expm1(-(double)t * 1e-9 / cp.tau_loop_s);
      const double e = fabs(o.i_A - expect);
      if (e > worst) worst = e;
      SD_CHECK(fabs(o.v_V) <= cp.v_max_V && !o.saturated);
      SD_CHECK(fabs(o.i_A) <= cp.i_max_A);
      /* energy: Simpson on the closed-form current inside the step, and
       * supply = resistive + magnetic energy change */
      const double dt = (double)dts[q] * 1e-9;
      SD_CHECK_NEAR(o.e_R_J, simpson_e_R(cp.R_ohm, cp.L_H, i0, o.v_V, dt), 1e-12 * o.e_R_J + 1e-18);
      SD_CHECK_NEAR(o.e_supply_J, o.e_R_J + 0.5 * cp.L_H * (o.i_A * o.i_A - i0 * i0),
                    1e-12 * fabs(o.e_supply_J) + 1e-18);
      e_sum += o.e_R_J;
    }
    printf("step to %.2f A at dt %.0f ms: max |i - i_cmd (1 - exp(-t/tau))| = %.3g A; "
           "i(200 ms) = %.9f A; resistive %.6g J, peak %.4g W\n",
           ic, (double)dts[q] * 1e-6, worst, s.i_A, s.energy_J, s.max_power_W);
    SD_CHECK(worst < 1e-12);
    SD_CHECK_NEAR(s.energy_J, e_sum, 1e-15);
    SD_CHECK(s.max_power_W <= cp.R_ohm * ic * ic * (1 + 1e-12));
  }
  /* voltage-limited: dead-beat loop, 6 V (R i_max = 5.28 V) */
  mag_coil_params cl = cp;
  cl.tau_loop_s = 0.0;
  cl.v_max_V = 6.0;
  SD_CHECK(mag_coil_params_validate(&cl) == 0);
  mag_coil_state s;
  mag_coil_out o;
  SD_CHECK(mag_coil_init(&s, &cl, 1000) == 0);
  for (int dir = -1; dir <= 1; dir += 2) {
    mag_coil_reset(&s, 1000);
    mag_coil_cmd cmd = {1, dir * cl.i_max_A};
    int nsat = 0, reached = 0;
    double worst = 0;
    for (int k = 1; k <= 200; k++) {
      SD_CHECK(mag_coil_step(&s, &cl, &cmd, 1000 + k * 100000, &o) == 0); /* 0.1 ms */
      SD_CHECK(fabs(o.v_V) <= cl.v_max_V && fabs(o.i_A) <= cl.i_max_A * (1 + 1e-15));
      if (o.saturated) {
        SD_CHECK(!reached); /* saturation only at the start */
        nsat++;
        const double expect = dir * cl.v_max_V / cl.R_ohm * -expm1(-k * 1e-4 * cl.R_ohm / cl.L_H);
        const double e = fabs(o.i_A - expect);
        if (e > worst) worst = e;
        SD_CHECK_NEAR(o.v_V, dir * cl.v_max_V, 0.0);
      } else {
        reached = 1;
        SD_CHECK_NEAR(o.i_A, dir * cl.i_max_A, 1e-12); /* dead-beat */
      }
    }
    const double t_sat = cl.L_H / cl.R_ohm * log(1.0 / (1.0 - cl.i_max_A * cl.R_ohm / cl.v_max_V));
    printf("limited %+d: %d saturated steps (R-L charge to i_max in %.3g ms), max |i - V/R (1 - "
           "exp(-tR/L))| = %.3g A, saturated %.3g ms\n",
           dir, nsat, t_sat * 1e3, worst, s.saturated_s * 1e3);
    SD_CHECK(worst < 1e-12);
    SD_CHECK(nsat == (int)ceil(t_sat / 1e-4) - 1 || nsat == (int)ceil(t_sat / 1e-4));
    SD_CHECK(reached);
  }
  /* unpowered: free decay i0 exp(-t R/L), no supply energy */
  const double i0 = s.i_A;
  mag_coil_cmd off = {0, NAN}; /* ignored when unpowered */
  double e_R = 0;
  for (int k = 1; k <= 100; k++) {
    SD_CHECK(mag_coil_step(&s, &cl, &off, s.t_ns + 100000, &o) == 0);
    SD_CHECK_NEAR(o.i_A, i0 * exp(-k * 1e-4 * cl.R_ohm / cl.L_H), 1e-12);
    SD_CHECK(o.v_V == 0.0 && o.e_supply_J == 0.0);
    e_R += o.e_R_J;
  }
  printf("unpowered decay over 10 ms: i %.6g -> %.6g A, heat %.6g J = L (i0^2 - i^2)/2 = %.6g J\n",
         i0, o.i_A, e_R, 0.5 * cl.L_H * (i0 * i0 - o.i_A * o.i_A));
  SD_CHECK_NEAR(e_R, 0.5 * cl.L_H * (i0 * i0 - o.i_A * o.i_A), 1e-12 * e_R);
}

/* Neighbour search against brute force (same criterion, same order) on
 * random clouds, points on cell boundaries, exact-cutoff distances, large
 * offsets, one owner per cluster; forces and field bit-identical to an
 * all-pairs reference summed in the same order. */
static int brute_pairs(const mag_params *p, const mag_tip *t, int n, mag_pair *out, int cap) {
  const double rc2 = p->r_cut_m * p->r_cut_m;
  int np = 0;
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) {
      if (t[i].owner == t[j].owner) continue;
      const double dx = t[j].p_W[0] - t[i].p_W[0], dy = t[j].p_W[1] - t[i].p_W[1],
                   dz = t[j].p_W[2] - t[i].p_W[2];
      if ((dx * dx + dy * dy) + dz * dz < rc2) {
        SD_CHECK(np < cap);
        if (np < cap) {
          out[np].i = i;
          out[np].j = j;
          out[np].d_m = sqrt((dx * dx + dy * dy) + dz * dz);
        }
        np++;
      }
    }
  return np;
}
static int check_cloud(const char *name, mag_grid *g, const mag_params *p, const mag_tip *t, int n) {
  static mag_pair bp[200000];
  static mag_wrench w[4096], wb[4096];
  const mag_pair *gp;
  int ngp;
  SD_CHECK(mag_pairs(g, p, t, n, &gp, &ngp) == 0);
  const int nbp = brute_pairs(p, t, n, bp, 200000);
  int same = ngp == nbp;
  for (int k = 0; same && k < ngp; k++)
    same = gp[k].i == bp[k].i && gp[k].j == bp[k].j && gp[k].d_m == bp[k].d_m;
  printf("%-28s %5d tips: %6d pairs (brute force %6d) %s\n", name, n, ngp, nbp,
         same ? "identical" : "DIFFERENT");
  SD_CHECK(same);
  /* forces: all-pairs reference in (i, j) order */
  SD_CHECK(mag_step(g, p, t, n, w) == 0);
  memset(wb, 0, sizeof wb);
  for (int k = 0; k < nbp; k++) {
    double F[3], ti[3], tj[3];
    SD_CHECK(mag_pair_wrench(p, &t[bp[k].i], &t[bp[k].j], F, ti, tj) == 0);
    for (int c = 0; c < 3; c++) {
      wb[bp[k].i].f_W[c] -= F[c];
      wb[bp[k].j].f_W[c] += F[c];
      wb[bp[k].i].tau_W[c] += ti[c];
      wb[bp[k].j].tau_W[c] += tj[c];
    }
  }
  SD_CHECK(memcmp(w, wb, (size_t)n * sizeof *w) == 0);
  /* field at a few points, including at tips (own tips count) */
  for (int q = 0; q < 20; q++) {
    double x[3], B[3], Bb[3] = {0, 0, 0};
    const mag_tip *near = &t[(q * 7919) % n];
    for (int c = 0; c < 3; c++) x[c] = near->p_W[c] + (q % 4 == 0 ? 0.0 : 0.3 * srand1());
    SD_CHECK(mag_field_at(g, p, t, n, x, B) == 0);
    const double rc2 = p->r_cut_m * p->r_cut_m;
    for (int j = 0; j < n; j++) {
      const double dx = x[0] - t[j].p_W[0], dy = x[1] - t[j].p_W[1], dz = x[2] - t[j].p_W[2];
      const double d2 = (dx * dx + dy * dy) + dz * dz;
      if (!(d2 < rc2)) continue;
      const double d = sqrt(d2);
      double rh[3] = {dx / d, dy / d, dz / d};
      if (d < 1e-12) memcpy(rh, t[j].u_W, sizeof rh);
      const double dc = d < p->r_cap_m ? p->r_cap_m : d;
      const double m[3] = {t[j].m_Am2 * t[j].u_W[0], t[j].m_Am2 * t[j].u_W[1],
                           t[j].m_Am2 * t[j].u_W[2]};
      const double k = MAG_MU0 / (4.0 * PI * dc * dc * dc), a = m[0] * rh[0] + m[1] * rh[1] + m[2] * rh[2];
      for (int c = 0; c < 3; c++) Bb[c] += k * (3.0 * a * rh[c] - m[c]);
    }
    SD_CHECK(memcmp(B, Bb, sizeof B) == 0);
  }
  return ngp;
}
static void pairs_brute_force(void) {
  mag_params p;
  mag_default_params(&p);
  static mag_tip t[4096];
  mag_grid g;
  grid_make(&g, 0, 4096, 200000, &p);
  rng_seed(7);
  /* dense random cloud, random owners */
  for (int k = 0; k < 1500; k++) t[k] = rtip((int32_t)(urand() * 50), 4.0, 1.8);
  SD_CHECK(check_cloud("random cloud", &g, &p, t, 1500) > 1000);
  /* points exactly on cell boundaries and on the r_cut lattice */
  for (int k = 0; k < 1500; k++) {
    t[k] = rtip((int32_t)k, 1.0, 1.0);
    const double step = k % 2 ? g.cell_m : p.r_cut_m;
    for (int c = 0; c < 3; c++) t[k].p_W[c] = step * floor(4.0 * srand1()) * (k % 3 ? 1.0 : 0.5);
  }
  check_cloud("cell / r_cut lattice", &g, &p, t, 1500);
  /* exact-cutoff distances: d = r_cut is out, a hair less is in */
  int n = 0;
  for (int k = 0; k < 200; k++) {
    double u[3];
    runit(u);
    mag_tip a = rtip(2 * k, 30.0, 1.0), b = a;
    b.owner = 2 * k + 1;
    const double d = k % 2 ? p.r_cut_m : p.r_cut_m * (1 - 1e-15);
    for (int c = 0; c < 3; c++) b.p_W[c] = a.p_W[c] + (k % 4 < 2 ? d * u[c] : (c == 0 ? d : 0.0));
    t[n++] = a;
    t[n++] = b;
  }
  check_cloud("exact cutoff distances", &g, &p, t, n);
  /* the tightest pairs (largest double distance still < r_cut) straddling
   * cell boundaries, near the origin and far from it, along an axis and a
   * diagonal: a grid cell smaller than r_cut, or one without a margin for
   * the rounding of p / cell, loses some of them */
  n = 0;
  const double offs[4] = {0.0, 1e3, 1e6, 1e9 - 100.0};
  for (int o = 0; o < 4; o++)
    for (int k = 0; k < 60; k++) {
      const double cm = g.cell_m, base = offs[o] + cm * (double)(k % 7 - 3);
      const double delta = k < 20 ? (double)(k % 5) * 1e-12 * (1.0 + offs[o])
                                  : cm * 1e-4 * (double)(k % 10);
      const int diag = k % 2;
      mag_tip a = tip(2 * n + 1, base - delta, diag ? base - delta : 0.25,
                       3.0 * (k + 60 * o), 1, 0, 0, 1.0), b = a;
      b.owner = a.owner + 1;
      const double s = diag ? p.r_cut_m / sqrt(2.0) : p.r_cut_m;
      b.p_W[0] = a.p_W[0] + s;
      if (diag) b.p_W[1] = a.p_W[1] + s;
      for (int guard = 0; guard < 1000; guard++) { /* step b back until inside */
        const double dx = b.p_W[0] - a.p_W[0], dy = b.p_W[1] - a.p_W[1], dz = b.p_W[2] - a.p_W[2];
        if ((dx * dx + dy * dy) + dz * dz < p.r_cut_m * p.r_cut_m) break;
        b.p_W[0] = nextafter(b.p_W[0], -INFINITY);
        if (diag) b.p_W[1] = nextafter(b.p_W[1], -INFINITY);
      }
      t[n++] = a;
      t[n++] = b;
    }
  SD_CHECK(check_cloud("tight pairs on cell borders", &g, &p, t, n) == n / 2);
  /* a swarm far from the origin, clusters of one owner (no pairs inside) */
  n = 0;
  for (int s = 0; s < 300; s++) {
    const double c0[3] = {1e6 + 3.0 * (s % 10), -2e6 + 3.0 * ((s / 10) % 10), 5e5 + 1.0 * (s / 100)};
    for (int k = 0; k < 4; k++) {
      t[n] = rtip(s, 0.4, 1.0);
      for (int c = 0; c < 3; c++) t[n].p_W[c] += c0[c];
      n++;
    }
  }
  check_cloud("offset 1e6 m, 4 tips per owner", &g, &p, t, n);
  /* everything on one owner: no pairs at all */
  for (int k = 0; k < 500; k++) t[k] = rtip(9, 0.5, 1.0);
  SD_CHECK(check_cloud("one owner", &g, &p, t, 500) == 0);
  /* no tips */
  const mag_pair *gp;
  int ngp = -1;
  SD_CHECK(mag_pairs(&g, &p, t, 0, &gp, &ngp) == 0 && ngp == 0);
}

/* Same inputs -> bit-identical outputs, whatever the workspace size and the
 * number of buckets; the coil too. */
static void determinism(void) {
  mag_params p;
  mag_default_params(&p);
  enum { N = 800 };
  static mag_tip t[N];
  static mag_wrench w1[N], w2[N], w3[N];
  rng_seed(123);
  for (int k = 0; k < N; k++) t[k] = rtip(k / 4, 4.0, 1.8);
  mag_grid g1, g2;
  grid_make(&g1, 0, N, 50 * N, &p);
  grid_make(&g2, 1, 4 * N, 20 * N, &p);
  SD_CHECK(mag_step(&g1, &p, t, N, w1) == 0);
  SD_CHECK(mag_step(&g2, &p, t, N, w2) == 0);
  SD_CHECK(mag_step(&g1, &p, t, N, w3) == 0);
  SD_CHECK(memcmp(w1, w2, sizeof w1) == 0);
  SD_CHECK(memcmp(w1, w3, sizeof w1) == 0);
  /* the first 400 tips through a grid built for them alone */
  SD_CHECK(mag_step(&g2, &p, t, N / 2, w2) == 0);
  const double x[3] = {0.1, 0.2, 0.3};
  double B1[3], B2[3];
  SD_CHECK(mag_step(&g1, &p, t, N, w1) == 0 && mag_field_at(&g1, &p, t, N, x, B1) == 0);
  SD_CHECK(mag_step(&g2, &p, t, N, w2) == 0 && mag_field_at(&g2, &p, t, N, x, B2) == 0);
  SD_CHECK(memcmp(B1, B2, sizeof B1) == 0);
  uint64_t h = 1469598103934665603ull; /* FNV-1a over the output bits */
  const unsigned char *b = (const unsigned char *)w1;
  for (size_t k = 0; k < sizeof w1; k++) h = (h ^ b[k]) * 1099511628211ull;
  printf("%d tips, %d pairs: wrench digest %016llx (two workspaces, repeated: identical)\n", N,
         g1.n_pairs, (unsigned long long)h);
  /* coil */
  mag_coil_params cp;
  mag_coil_default(&cp);
  mag_coil_state s1, s2;
  mag_coil_out o1, o2;
  SD_CHECK(mag_coil_init(&s1, &cp, 0) == 0 && mag_coil_init(&s2, &cp, 0) == 0);
  for (int k = 1; k <= 100; k++) {
    mag_coil_cmd cmd = {k % 17 != 0, 1.5 * sin(0.1 * k)};
    SD_CHECK(mag_coil_step(&s1, &cp, &cmd, k * 5000000, &o1) == 0);
    SD_CHECK(mag_coil_step(&s2, &cp, &cmd, k * 5000000, &o2) == 0);
    SD_CHECK(memcmp(&o1, &o2, sizeof o1) == 0);
  }
  SD_CHECK(memcmp(&s1, &s2, sizeof s1) == 0);
}

/* Every bad input is a negative error, never a crash. */
static void bad_input(void) {
  mag_params p;
  mag_default_params(&p);
  SD_CHECK(mag_params_validate(&p) == 0);
  mag_grid g;
  mag_tip t[4] = {tip(1, 0, 0, 0, 1, 0, 0, 0.8), tip(2, 0.1, 0, 0, -1, 0, 0, -0.8),
                  tip(3, 5, 0, 0, 0, 1, 0, 0.8), tip(4, 5.1, 0, 0, 0, 0, 1, 0.8)};
  mag_wrench w[4];
  double B[3];
  const double x[3] = {0, 0, 0};
  /* params */
  mag_params q = p;
  q.r_cap_m = q.r_cut_m;
  SD_CHECK(mag_params_validate(&q) == MAG_EPARAMS);
  q = p;
  q.r_cut_m = NAN;
  SD_CHECK(mag_params_validate(&q) == MAG_EPARAMS);
  q = p;
  q.f_contact_N = 0;
  SD_CHECK(mag_params_validate(&q) == MAG_EPARAMS);
  q = p;
  q.r_cut_m = 1e-4;
  SD_CHECK(mag_params_validate(&q) == MAG_EPARAMS);
  SD_CHECK(mag_params_validate(NULL) == MAG_EINVAL);
  /* grid setup */
  SD_CHECK(mag_grid_bytes(0, 10) == 0 && mag_grid_bytes(10, -1) == 0);
  SD_CHECK(mag_grid_init(&g, grid_mem[0], 16, 4, 4, &p) == MAG_ENOMEM);
  SD_CHECK(mag_grid_init(&g, grid_mem[0] + 1, sizeof grid_mem[0] - 1, 4, 4, &p) == MAG_EINVAL);
  SD_CHECK(mag_grid_init(&g, NULL, 0, 4, 4, &p) == MAG_EINVAL);
  q.r_cut_m = -1;
  SD_CHECK(mag_grid_init(&g, grid_mem[0], sizeof grid_mem[0], 4, 4, &q) == MAG_EPARAMS);
  grid_make(&g, 0, 4, 1, &p);
  /* field before any build */
  SD_CHECK(mag_field_at(&g, &p, t, 4, x, B) == MAG_ESTALE);
  /* tips */
  SD_CHECK(mag_step(&g, &p, t, 5, w) == MAG_EINVAL);
  SD_CHECK(mag_step(&g, &p, t, -1, w) == MAG_EINVAL);
  SD_CHECK(mag_step(&g, &p, NULL, 4, w) == MAG_EINVAL);
  SD_CHECK(mag_step(&g, &p, t, 4, NULL) == MAG_EINVAL);
  SD_CHECK(mag_step(NULL, &p, t, 4, w) == MAG_EINVAL);
  /* one bad field of tip 2 at a time */
  for (int k = 0; k < 9; k++) {
    mag_tip u[4];
    memcpy(u, t, sizeof u);
    int want = MAG_ENONFINITE;
    switch (k) {
    case 0: u[2].p_W[1] = NAN; break;
    case 1: u[2].p_W[0] = INFINITY; break;
    case 2: u[2].p_W[2] = -2e9; want = MAG_ERANGE; break;
    case 3: u[2].u_W[1] = NAN; break;
    case 4: u[2].u_W[1] = 0.5; want = MAG_EAXIS; break;       /* |u| = 0.5 */
    case 5: u[2].u_W[1] = 0.0; want = MAG_EAXIS; break;       /* u = 0 */
    case 6: u[2].u_W[1] = 1.0 + 1e-5; want = MAG_EAXIS; break;
    case 7: u[2].m_Am2 = -INFINITY; break;
    case 8: u[2].m_Am2 = NAN; break;
    }
    const int rc = mag_step(&g, &p, u, 4, w);
    SD_CHECK(rc == want);
    SD_CHECK(g.err_tip == 2);
    SD_CHECK(w[0].f_W[0] == 0.0 && w[1].f_W[0] == 0.0);
    SD_CHECK(mag_field_at(&g, &p, u, 4, x, B) == MAG_ESTALE);
    double F[3], ta[3], tb[3];
    SD_CHECK(mag_pair_wrench(&p, &u[0], &u[2], F, ta, tb) == want);
  }
  /* params of another cutoff than the grid's */
  q = p;
  q.r_cut_m = 2.0;
  SD_CHECK(mag_step(&g, &q, t, 4, w) == MAG_EPARAMS);
  /* too many pairs: 2 pairs, room for 1 */
  SD_CHECK(mag_step(&g, &p, t, 4, w) == MAG_ENOSPC);
  SD_CHECK(g.n_pairs_needed == 2);
  SD_CHECK(mag_field_at(&g, &p, t, 4, x, B) == MAG_ESTALE);
  grid_make(&g, 0, 4, 2, &p);
  SD_CHECK(mag_step(&g, &p, t, 4, w) == 0 && g.n_pairs == 2);
  SD_CHECK(mag_field_at(&g, &p, t, 4, x, B) == 0);
  SD_CHECK(mag_field_at(&g, &p, t, 3, x, B) == MAG_ESTALE);
  const double xn[3] = {0, NAN, 0}, xr[3] = {0, 0, -1e10};
  SD_CHECK(mag_field_at(&g, &p, t, 4, xn, B) == MAG_ENONFINITE);
  SD_CHECK(mag_field_at(&g, &p, t, 4, xr, B) == MAG_ERANGE);
  /* pure dipoles */
  const double m[3] = {1, 0, 0}, r0[3] = {0, 0, 0}, rn[3] = {NAN, 0, 0};
  double F[3];
  SD_CHECK(mag_dipole_field(m, r0, B) == MAG_ERANGE);
  SD_CHECK(mag_dipole_field(m, rn, B) == MAG_ENONFINITE);
  SD_CHECK(mag_dipole_pair(m, m, r0, F, NULL, NULL) == MAG_ERANGE);
  SD_CHECK(isnan(mag_contact_pull_N(-1, 0.01, 0.01)));
  /* coil */
  mag_coil_params cp;
  mag_coil_default(&cp);
  mag_coil_state s;
  mag_coil_out o;
  char why[96];
  SD_CHECK(mag_coil_init(&s, &cp, 100) == 0);
  const double bad_i[3] = {NAN, INFINITY, -INFINITY};
  for (int k = 0; k < 3; k++) {
    mag_coil_cmd c = {1, bad_i[k]};
    SD_CHECK(mag_coil_validate(&cp, &c, why, sizeof why) == MAG_ENONFINITE);
    printf("rejected: %s\n", why);
    SD_CHECK(mag_coil_step(&s, &cp, &c, 200, &o) == MAG_ENONFINITE);
  }
  mag_coil_cmd c = {1, -cp.i_max_A * 1.0001};
  SD_CHECK(mag_coil_validate(&cp, &c, why, sizeof why) == MAG_ERANGE);
  printf("rejected: %s\n", why);
  SD_CHECK(mag_coil_step(&s, &cp, &c, 200, &o) == MAG_ERANGE);
  SD_CHECK(s.t_ns == 100 && s.i_A == 0.0); /* unchanged */
  c.i_cmd_A = cp.i_max_A;                  /* the limit itself is fine */
  SD_CHECK(mag_coil_validate(&cp, &c, NULL, 0) == 0);
  SD_CHECK(mag_coil_step(&s, &cp, &c, 100, &o) == MAG_ETIME);
  SD_CHECK(mag_coil_step(&s, &cp, &c, 50, &o) == MAG_ETIME);
  SD_CHECK(mag_coil_step(&s, &cp, &c, 200, &o) == 0);
  SD_CHECK(mag_coil_step(NULL, &cp, &c, 300, &o) == MAG_EINVAL);
  SD_CHECK(mag_coil_step(&s, &cp, NULL, 300, &o) == MAG_EINVAL);
  mag_coil_params cb = cp;
  cb.v_max_V = cb.R_ohm * cb.i_max_A * 0.99; /* i_max not holdable */
  SD_CHECK(mag_coil_params_validate(&cb) == MAG_EPARAMS);
  SD_CHECK(mag_coil_step(&s, &cb, &c, 300, &o) == MAG_EPARAMS);
  cb = cp;
  cb.L_H = NAN;
  SD_CHECK(mag_coil_init(&s, &cb, 0) == MAG_EPARAMS);
  cb = cp;
  cb.tau_loop_s = -1;
  SD_CHECK(mag_coil_params_validate(&cb) == MAG_EPARAMS);
  int pol;
  SD_CHECK(mag_port_polarity(4, &pol) == MAG_EPORT && mag_port_polarity(-1, &pol) == MAG_EPORT);
  SD_CHECK(mag_port_polarity(0, NULL) == MAG_EINVAL);
  SD_CHECK(strcmp(mag_strerror(MAG_ENOSPC), "more pairs than the grid's max_pairs") == 0);
  SD_CHECK(strcmp(mag_strerror(12345), "unknown mag error") == 0);
}

SD_TEST_MAIN(SD_CASE(closed_form_coaxial), SD_CASE(closed_form_side_by_side),
             SD_CASE(newton_angular_momentum), SD_CASE(energy_gradient),
             SD_CASE(coaxial_pull_known), SD_CASE(cap_continuous_bounded),
             SD_CASE(facing_tips_attract), SD_CASE(coil_step_response),
             SD_CASE(pairs_brute_force), SD_CASE(determinism), SD_CASE(bad_input))
